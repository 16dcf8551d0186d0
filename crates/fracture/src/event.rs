//! One record per broken beam (docs/model.md `events.jsonl`).

use serde::{Deserialize, Serialize};

/// A broken beam and the state in which it broke.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BreakEvent {
    /// Break number, from 1.
    pub step: usize,
    /// Beam slot.
    pub beam: usize,
    /// Lower end x.
    pub x: usize,
    /// Lower end y.
    pub y: usize,
    /// Lower end z.
    pub z: usize,
    /// Axis 0 = X, 1 = Y, 2 = Z.
    pub axis: usize,
    /// Critical load factor λ_c of the beam.
    pub lambda: f64,
    /// λ_c × the unit-load top force of the state before removal.
    pub force: f64,
    /// Axial force A at λ = 1.
    pub a: f64,
    /// Largest bending moment |M| at λ = 1.
    pub m: f64,
    /// CG iterations of the solve (absent for the direct solver).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub iterations: Option<usize>,
    /// Relative residual of the solve (absent for the direct solver).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub residual: Option<f64>,
    /// How the solve was recovered after conjugate gradients broke down under the
    /// multigrid preconditioner; absent (and left out of the file) when it did not.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub recovery: Option<Recovery>,
}

/// The recovery of a solve whose conjugate gradients broke down (`rᵀz ≤ 0` or `pᵀAp ≤ 0`)
/// under the multigrid preconditioner. The solve still meets its tolerance; the break is
/// as exact as any other, only dearer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Recovery {
    /// The hierarchy was rebuilt from the current matrix and the solve restarted.
    Rebuilt,
    /// It broke down again after the rebuild and the solve was finished with block-Jacobi.
    BlockJacobi,
}

/// What an [`Observer`] sees after each break.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Breaks so far.
    pub broken: usize,
    /// Intact beams left.
    pub intact: usize,
    /// Force at this break.
    pub force: f64,
    /// Load factor of this break.
    pub lambda: f64,
    /// Largest force so far.
    pub peak_force: f64,
    /// Solver iterations of this break's solve (0 for direct).
    pub iterations: usize,
}

/// Whether the run should go on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on breaking.
    Continue,
    /// Stop now; the run ends as interrupted.
    Stop,
}

/// Follows a run break by break (progress bars, logging, early stop, saving its state).
pub trait Observer {
    /// Called after every break with its event (not for the breaks a resumed run replays).
    fn on_break(&mut self, event: &BreakEvent, progress: &Progress) -> Control;

    /// Whether to hand the run's state to [`Observer::on_state`] after this break; asked
    /// after [`Observer::on_break`] for every break that leaves the cube joined. Never, by
    /// default.
    fn wants_state(&mut self, progress: &Progress) -> bool {
        let _ = progress;
        false
    }

    /// The run's state after a break that [`Observer::wants_state`] asked for: its events so
    /// far and the displacement, from which
    /// [`Simulation::resume`](crate::Simulation::resume) continues it exactly
    /// ([`RunState`](crate::RunState) holds them owned).
    fn on_state(&mut self, events: &[BreakEvent], displacement: &[f64]) {
        let _ = (events, displacement);
    }
}

/// An observer that never stops the run.
#[derive(Debug, Default, Clone, Copy)]
pub struct Silent;

impl Observer for Silent {
    fn on_break(&mut self, _: &BreakEvent, _: &Progress) -> Control {
        Control::Continue
    }
}

impl<F: FnMut(&BreakEvent, &Progress) -> Control> Observer for F {
    fn on_break(&mut self, event: &BreakEvent, progress: &Progress) -> Control {
        self(event, progress)
    }
}
