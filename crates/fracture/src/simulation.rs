//! The quasi-static breaking loop.
//!
//! One [`Simulation`] is one sample: solve the unit-load equilibrium, compute every loaded
//! beam's critical load λ_c, break the beam with the smallest (ties within a relative 1e-9 go
//! to the lowest beam index), drop the clusters that came loose, warm-start the next solve
//! from the last displacement, and stop right after the break that leaves no intact path from
//! the bottom plane to the top plane. Then the crack surface is read off the lower part.
//!
//! # How accurate each solve is (the decision check)
//! The solve only has to pick the right beam and its λ_c. With CG, every iterate that meets
//! the current residual tolerance (first `rel_tol`, [`default_rel_tol`](crate::default_rel_tol))
//! is evaluated: λ_c of all beams, the weakest, and the relative gap to the runner-up. The
//! same CG iteration then continues to a 10-fold smaller residual, and stops when two
//! successive checkpoints pick the same beam with λ_c changed by at most `lambda_tol`
//! (default 1e-6) and by at most 1 % of the gap (of the tie window for ties), or at a
//! residual of 1e-15. Continuing the iteration instead of restarting keeps the Krylov space,
//! so the check costs a few iterations, not a second solve (`docs/benchmarks.md` 5u).
//!
//! Both stages are needed. The first pass alone leaves λ_c errors well above `lambda_tol` at
//! some of the breaks; and with the check the largest λ_c error still grows with L at a fixed
//! `rel_tol`, roughly in proportion to `rel_tol · L^2.5`, so the default falls as `L^-2.5`
//! above L = 16 and keeps λ_c within about 1e-6 of an exact solve (the measured errors:
//! `docs/benchmarks.md` 5i, 5j, 5u and "Figures moved from the type docs", "decision
//! check"). The break sequences equal the direct solver's (`cargo xtask compare`).
//!
//! # Pieces that carry no force
//! A piece joined to the loaded body by a single beam carries no force: in equilibrium that
//! beam's end forces are the only loads on it ([`lattice::HangingPieces`]). Such pieces
//! never break, but they add very soft modes that the multigrid's coarse space does not
//! represent, and late in a run they cost CG iterations. With CG the loop therefore takes
//! them out of the solve as it does floating clusters: it searches for them after every
//! [`HANGING_SEARCH_INTERVAL`]-th break, removes the beams that hold them from the operator
//! (they stay intact in the lattice and in the crack surface) and constrains their nodes;
//! their beams get λ_c = ∞, as the exact solution gives them. The displacements of the body,
//! and so every λ_c that can win, are unchanged; the direct solver keeps the whole lattice,
//! and the break sequences agree (tests, `cargo xtask compare`). It saves CG iterations late
//! in a run, where such pieces are many (`docs/benchmarks.md` 5g).
//!
//! # Resuming a stopped run
//! [`Simulation::resume`] continues a run from the [`RunState`] an [`Observer`] received
//! after some break (its events and displacement): the breaks are replayed without solving
//! and the run goes on with the same events, bit for bit ([`crate::RunState`] says why that
//! is exact).
//!
//! # Periodic sides
//! With [`RunSettings::sides`] periodic (docs/model.md "Model variants") the loop runs on the lattice
//! of the thresholds, whose X and Y beams wrap around; every step above is unchanged: the
//! loading, the intact state (uniform tension) and the first break are those of the open
//! cube, wrap beams get λ_c like all others, and the crack traces are detrended by their mean
//! only ([`trace_boundary`]). The settings' sides must be the thresholds' (a replayed file
//! carries its own), so that a sample cannot silently run on the other lattice.
//!
//! # Torsion of a cylinder
//! On a lattice cut to a cylinder ([`lattice::Geometry::Cylinder`], docs/model.md "Torsion of
//! a cylinder") the loop is the same: the loading is the lattice's
//! ([`BoundaryConditions::for_lattice`]: the top plane twisted, the force the torque), the
//! nodes outside the rod float from the start, its missing beams are slots without a beam, and
//! only the widths are taken over the chords of the disk ([`crack_roughness`]). The geometry
//! comes with the thresholds (their lattice), so a replayed file runs on its own body.
//!
//! # Reference
//! Skjetne, Helle & Hansen (2014), Section 2 (Eq. 1 solved at each stage, Eq. 23 to pick the
//! next beam) and Eq. 25 for the roughness.

use beam_fem::{
    BeamParams, BoundaryConditions, ElementStiffness, beam_end_forces, end_forces, load_vector,
    reaction_force, total_displacement,
};
use lattice::{
    BreakOutcome, Connectivity, Geometry, HangingPieces, IntactBeams, Lattice, Sides, lower_part,
};
use rayon::prelude::*;
use roughness::{Boundary, HeightMap, Roughness};
use solver::Checkpoint;

use crate::{
    AxialBending, BreakEvent, Control, FailureCriterion, FractureError, Observer, Progress,
    RunState, SolverSettings, ThresholdSet, engine::Engine, notch_beams,
};

/// Relative window within which two critical loads count as a tie (docs/model.md "Breaking").
pub const TIE_TOLERANCE: f64 = 1e-9;

/// With an iterative solver, pieces hanging by one beam are searched for after every this
/// many breaks (module docs, "Pieces that carry no force"). The search visits the whole
/// lattice, while a piece found a few breaks late only costs the iterations it adds
/// meanwhile, so searching at every break costs more than it saves (`docs/benchmarks.md` 5g).
pub const HANGING_SEARCH_INTERVAL: usize = 4;

/// Everything that defines a run besides the thresholds.
///
/// `Default` suits lattices up to L = 16; for any size, [`RunSettings::for_size`] gives the
/// defaults that keep λ_c to about 1e-6 ([`default_rel_tol`](crate::default_rel_tol)).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct RunSettings {
    /// Beam constants.
    pub params: BeamParams,
    /// Equilibrium solver.
    pub solver: SolverSettings,
    /// Depth of the edge notch removed before loading ([`notch_beams`]); 0 (the default)
    /// for none.
    pub notch: usize,
    /// Side faces (docs/model.md "Model variants"): open (the default, the paper's) or periodic. The
    /// thresholds' lattice must have the same ([`FractureError::SidesMismatch`]).
    pub sides: Sides,
}

impl RunSettings {
    /// The paper's beam constants and [`SolverSettings::for_size`]`(l)`, no notch, open sides.
    pub fn for_size(l: usize) -> Self {
        RunSettings {
            params: BeamParams::default(),
            solver: SolverSettings::for_size(l),
            notch: 0,
            sides: Sides::Open,
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// The cube split in two.
    Split,
    /// The observer asked to stop.
    Interrupted,
}

/// The result of one sample.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// One event per break, in order.
    pub events: Vec<BreakEvent>,
    /// How the run ended.
    pub ending: Ending,
    /// Crack surface `h(x, y)` (only when the cube split).
    pub heights: Option<HeightMap>,
    /// Roughness of the crack surface (only when the cube split).
    pub roughness: Option<Roughness>,
    /// Nodes joined to the bottom plane at the end.
    pub lower_part: Vec<bool>,
}

impl RunResult {
    /// The break with the largest force (the first one on ties).
    pub fn peak(&self) -> Option<&BreakEvent> {
        crate::statistics::peak_index(&self.events).map(|i| &self.events[i])
    }
}

/// One sample: lattice, thresholds, loading, solver.
pub struct Simulation<'a, C: FailureCriterion = AxialBending> {
    lattice: Lattice,
    thresholds: &'a ThresholdSet,
    settings: RunSettings,
    criterion: C,
}

impl<'a> Simulation<'a, AxialBending> {
    /// A sample with the paper's criterion.
    pub fn new(thresholds: &'a ThresholdSet, settings: RunSettings) -> Result<Self, FractureError> {
        Self::with_criterion(thresholds, settings, AxialBending)
    }
}

impl<'a, C: FailureCriterion> Simulation<'a, C> {
    /// A sample with another failure criterion.
    pub fn with_criterion(
        thresholds: &'a ThresholdSet,
        settings: RunSettings,
        criterion: C,
    ) -> Result<Self, FractureError> {
        settings.params.validate()?;
        settings.solver.validate()?;
        let sides = thresholds.lattice().sides();
        if sides != settings.sides {
            return Err(FractureError::SidesMismatch {
                thresholds: sides,
                settings: settings.sides,
            });
        }
        notch_beams(thresholds.lattice(), settings.notch)?;
        if settings.notch != 0 && thresholds.lattice().geometry() != Geometry::Cube {
            return Err(FractureError::BadNotch(
                "the edge notch is a variant of the cube; a cylinder has none".into(),
            ));
        }
        if criterion.uses_shear_torsion() && !thresholds.has_shear_torsion() {
            return Err(FractureError::MissingShearTorsion(criterion.name().into()));
        }
        let l = thresholds.lattice().size();
        if thresholds.lattice().geometry() == Geometry::Cylinder
            && l % 2 == 1
            && !criterion.uses_shear_torsion()
        {
            return Err(FractureError::BadSettings(format!(
                "a cylinder of odd L = {l} has a column on its axis, which can carry the torque \
                 by torsion alone; `{}` does not see torsion, so its last beams would break at \
                 round-off loads (docs/model.md \"Torsion of a cylinder\"): use an even L or a \
                 criterion with torsion (principal, mises)",
                criterion.name()
            )));
        }
        Ok(Self {
            lattice: *thresholds.lattice(),
            thresholds,
            settings,
            criterion,
        })
    }

    /// Breaks beams until the cube splits (or the observer stops the run).
    pub fn run(&self, observer: &mut dyn Observer) -> Result<RunResult, FractureError> {
        self.run_from(None, observer)
    }

    /// Continues a run of this sample (the same thresholds and settings) from a state it
    /// handed out ([`Observer::on_state`]): its breaks are replayed without solving, then the
    /// run goes on as if it had never stopped, with the same events bit for bit
    /// ([`crate::RunState`]). The returned events include the replayed ones; the observer
    /// hears only of the new breaks.
    ///
    /// # Errors
    /// [`FractureError::BadResume`] if the state does not fit this run: no events, steps out
    /// of order, a beam that is not intact when its event breaks it or lies elsewhere, a
    /// displacement of the wrong length, or breaks that split the cube (a finished run).
    /// That the state comes from these very thresholds is the caller's to ensure (it is
    /// not checked beyond the beams' positions).
    pub fn resume(
        &self,
        state: &RunState,
        observer: &mut dyn Observer,
    ) -> Result<RunResult, FractureError> {
        self.run_from(Some(state), observer)
    }

    fn run_from(
        &self,
        resume: Option<&RunState>,
        observer: &mut dyn Observer,
    ) -> Result<RunResult, FractureError> {
        let lat = self.lattice;
        let dofs = lat.dof_count();
        let k = self.settings.params.stiffness();
        let bc = BoundaryConditions::for_lattice(&lat);
        let mut intact = IntactBeams::all(&lat);
        let mut conn = Connectivity::new(&lat);
        // the notch: beams gone before loading, not breaks (the plane c stays joined to the
        // rest laterally, so nothing comes loose)
        for beam in notch_beams(&lat, self.settings.notch)? {
            intact.remove(beam)?;
            if conn.after_break(&lat, &intact, beam) != BreakOutcome::Connected {
                return Err(FractureError::BadNotch(format!(
                    "removing notch beam {beam} disconnected the lattice"
                )));
            }
        }
        let mut hanging = HangingPieces::new(&lat);
        let mut free = bc.free_dofs(conn.floating());
        // nodes out of the solve: floating, or (iterative solver) hanging by one beam
        let mut unloaded = conn.floating().to_vec();
        let mut engine = Engine::new(
            &lat,
            &self.settings.params,
            &intact,
            &free,
            &self.settings.solver,
        )?;
        let (mut b, mut scratch, mut x, mut u) = (
            vec![0.0; dofs],
            vec![0.0; dofs],
            vec![0.0; dofs],
            vec![0.0; dofs],
        );
        for (xi, (&s, &f)) in x.iter_mut().zip(bc.intact_solution().iter().zip(&free)) {
            *xi = if f { s } else { 0.0 };
        }
        if let Some(state) = resume {
            check_state(state, dofs)?;
        }
        let mut lambda_c = vec![f64::INFINITY; lat.slot_count()];
        let mut events = Vec::new();
        let mut peak_force = 0.0_f64;
        let ending = loop {
            let step = events.len() + 1;
            let replayed = resume.and_then(|state| state.events.get(step - 1));
            let (event, iterations) = if let Some(e) = replayed {
                // a resumed run: this break as it was, and what its solve changed
                if e.beam >= lat.slot_count()
                    || !intact.is_intact(e.beam)
                    || lattice::Axis::ALL
                        .get(e.axis)
                        .is_none_or(|&a| lat.beam_coords(e.beam) != (e.x, e.y, e.z, a))
                {
                    return Err(FractureError::BadResume(format!(
                        "break {step} (beam {}) is not an intact beam of this lattice there",
                        e.beam
                    )));
                }
                if e.recovery.is_some() {
                    engine.replay_recovery(&free, step)?;
                }
                (e.clone(), e.iterations.unwrap_or(0))
            } else {
                load_vector(engine.stiffness(), &bc, &free, &mut b, &mut scratch);
                // Decision check (module docs): continue the solve `REFINE_FACTOR`-fold tighter
                // until the weakest beam and its λ_c are stable.
                let refine = self.settings.solver.refinement();
                let mut tol = self.settings.solver.initial_tolerance();
                let mut candidate: Option<(usize, f64, f64)> = None;
                let mut decision: Result<usize, FractureError> =
                    Err(FractureError::NoLoadedBeam(step));
                let stats = engine
                    .solve_checked(&free, &b, &mut x, tol, |x| {
                        total_displacement(x, &bc, &free, &mut u);
                        self.critical_loads(&k, &intact, &unloaded, &u, &mut lambda_c);
                        let Some(beam) = pick_weakest(&lambda_c) else {
                            decision = Err(if lambda_c.iter().any(|l| l.is_nan()) {
                                FractureError::NonFinite(step)
                            } else {
                                FractureError::NoLoadedBeam(step)
                            });
                            return Checkpoint::Stop;
                        };
                        decision = Ok(beam);
                        let Some(refine) = refine else {
                            return Checkpoint::Stop;
                        };
                        match candidate {
                            Some((prev_beam, prev_lambda, prev_gap))
                                if prev_beam == beam
                                    && is_settled(
                                        prev_lambda,
                                        lambda_c[beam],
                                        prev_gap,
                                        refine,
                                    ) =>
                            {
                                return Checkpoint::Stop;
                            }
                            _ if tol <= MIN_TOLERANCE => return Checkpoint::Stop,
                            _ => {}
                        }
                        candidate = Some((beam, lambda_c[beam], runner_up_gap(&lambda_c, beam)));
                        tol = (tol / REFINE_FACTOR).max(MIN_TOLERANCE);
                        Checkpoint::Tighten(tol)
                    })
                    .map_err(|source| FractureError::Solver { step, source })?;
                let beam = decision?;
                let iterations = stats.iterations.unwrap_or(0);
                let unit_force = reaction_force(engine.stiffness(), &bc, &u);
                if !unit_force.is_finite() {
                    return Err(FractureError::NonFinite(step));
                }
                let lambda = lambda_c[beam];
                let forces = beam_end_forces(&lat, &k, &u, beam);
                let (bx, by, bz, axis) = lat.beam_coords(beam);
                let event = BreakEvent {
                    step,
                    beam,
                    x: bx,
                    y: by,
                    z: bz,
                    axis: axis.index(),
                    lambda,
                    force: lambda * unit_force,
                    a: forces.axial(),
                    m: self.criterion.bending_measure(&forces),
                    iterations: stats.iterations,
                    residual: stats.residual,
                    recovery: stats.recovery,
                };
                (event, iterations)
            };
            let beam = event.beam;
            peak_force = peak_force.max(event.force);
            // remove the beam and see what came loose
            intact.remove(beam)?;
            let outcome = conn.after_break(&lat, &intact, beam);
            let newly_floating = match &outcome {
                BreakOutcome::Floating(nodes) => nodes.as_slice(),
                _ => &[],
            };
            let split = outcome == BreakOutcome::Split;
            if !split {
                BoundaryConditions::constrain_nodes(newly_floating, &mut free);
                engine.break_beam(&lat, beam, newly_floating, &free, step)?;
                if engine.takes_out_hanging() && step % HANGING_SEARCH_INTERVAL == 0 {
                    let new = hanging.update(&lat, &intact);
                    if !new.nodes.is_empty() {
                        BoundaryConditions::constrain_nodes(&new.nodes, &mut free);
                        engine.take_out(&lat, &new.bridges, &new.nodes, &free, step)?;
                    }
                    for &n in &new.nodes {
                        unloaded[n] = true;
                        x[6 * n..6 * n + 6].fill(0.0);
                    }
                }
                for &n in newly_floating {
                    unloaded[n] = true;
                    x[6 * n..6 * n + 6].fill(0.0);
                }
                engine.observe_iterations(iterations, &free, step)?;
            }
            if let (Some(state), Some(_)) = (resume, replayed) {
                if split {
                    return Err(FractureError::BadResume(format!(
                        "break {step} splits the cube: the state is of a finished run"
                    )));
                }
                if step == state.events.len() {
                    x.copy_from_slice(&state.displacement);
                }
                events.push(event);
                continue;
            }
            let progress = Progress {
                broken: step,
                intact: intact.count(),
                force: event.force,
                lambda: event.lambda,
                peak_force,
                iterations,
            };
            let control = observer.on_break(&event, &progress);
            events.push(event);
            if split {
                break Ending::Split;
            }
            if observer.wants_state(&progress) {
                observer.on_state(&events, &x);
            }
            if control == Control::Stop {
                break Ending::Interrupted;
            }
        };
        let lower = lower_part(&lat, &intact);
        let (heights, roughness) = if ending == Ending::Split {
            let map = crack_surface(&lat, &lower)?;
            let r = crack_roughness(&lat, &map);
            (Some(map), Some(r))
        } else {
            (None, None)
        };
        Ok(RunResult {
            events,
            ending,
            heights,
            roughness,
            lower_part: lower,
        })
    }
}

impl<C: FailureCriterion> Simulation<'_, C> {
    /// λ_c of every beam slot (∞ for missing, broken and unloaded beams: in a held plane or
    /// with an `unloaded` end, floating or hanging; wrap beams of periodic sides included), in
    /// parallel over rows of nodes along x; each entry depends only on its own beam, so the
    /// result is thread-independent. The sweep walks the nodes in index order with their
    /// coordinates known, so it needs no index arithmetic per beam, and gives each axis its
    /// own instance of [`end_forces`] (same arithmetic as [`beam_fem::beam_end_forces`]).
    fn critical_loads(
        &self,
        k: &ElementStiffness,
        intact: &IntactBeams,
        unloaded: &[bool],
        u: &[f64],
        lambda_c: &mut [f64],
    ) {
        let l = self.lattice.size();
        let stride = [1, l, l * l];
        let periodic = self.lattice.sides().is_periodic();
        let node =
            |n: usize| -> [f64; 6] { u[6 * n..6 * n + 6].try_into().expect("6 DOFs per node") };
        let rows_per_task = (4096 / (3 * l)).max(1);
        lambda_c
            .par_chunks_mut(3 * l)
            .enumerate()
            .with_min_len(rows_per_task)
            .for_each(|(row, out)| {
                let (y, z) = (row % l, row / l);
                let in_fixed_plane = z == 0 || z + 1 == l;
                let has_upper = [true, y + 1 < l || periodic, z + 1 < l];
                for (x, slots) in out.chunks_exact_mut(3).enumerate() {
                    let lo = row * l + x;
                    let ui = node(lo);
                    // the upper ends; those of wrap beams (periodic sides) one row back
                    let up = [
                        if x + 1 < l { lo + 1 } else { lo + 1 - l },
                        if y + 1 < l { lo + l } else { lo + l - l * l },
                        lo + stride[2],
                    ];
                    for (a, lc) in slots.iter_mut().enumerate() {
                        let b = 3 * lo + a;
                        let exists = if a == 0 {
                            x + 1 < l || periodic
                        } else {
                            has_upper[a]
                        };
                        *lc = if !exists
                            || !intact.is_intact(b)
                            || (a != 2 && in_fixed_plane)
                            || unloaded[lo]
                            || unloaded[up[a]]
                        {
                            f64::INFINITY
                        } else {
                            let t = self
                                .thresholds
                                .get(b)
                                .expect("intact beams have thresholds");
                            let uj = node(up[a]);
                            let f = match a {
                                0 => end_forces(k, 0, &ui, &uj),
                                1 => end_forces(k, 1, &ui, &uj),
                                _ => end_forces(k, 2, &ui, &uj),
                            };
                            self.criterion.critical_load(&f, &t)
                        };
                    }
                }
            });
    }
}

/// Refuses a resume state that cannot be one of a run of `dofs` unknowns: no events, steps
/// out of order, a displacement of another length.
fn check_state(state: &RunState, dofs: usize) -> Result<(), FractureError> {
    if state.events.is_empty() {
        return Err(FractureError::BadResume("the state has no breaks".into()));
    }
    if let Some((i, e)) = state
        .events
        .iter()
        .enumerate()
        .find(|(i, e)| e.step != i + 1)
    {
        return Err(FractureError::BadResume(format!(
            "event {} has step {} (steps must run 1, 2, …)",
            i + 1,
            e.step
        )));
    }
    if state.displacement.len() != dofs {
        return Err(FractureError::BadResume(format!(
            "the displacement has {} entries, the lattice {dofs} DOFs",
            state.displacement.len()
        )));
    }
    Ok(())
}

/// Each refinement of the decision check tightens the CG tolerance by this factor.
const REFINE_FACTOR: f64 = 10.0;
/// No refinement goes below this relative residual (round-off floor of CG).
const MIN_TOLERANCE: f64 = 1e-15;

/// Relative distance from the weakest beam's λ_c to the next smallest one.
fn runner_up_gap(lambda_c: &[f64], beam: usize) -> f64 {
    let l1 = lambda_c[beam];
    let second = lambda_c
        .iter()
        .enumerate()
        .filter(|&(b, _)| b != beam)
        .map(|(_, &l)| l)
        .fold(f64::INFINITY, f64::min);
    (second - l1) / l1
}

/// Whether λ_c moved by less than `refine` (relative) between two tolerance levels, and by
/// much less than the gap to the runner-up (or, for a tie, than the tie window).
fn is_settled(previous: f64, current: f64, gap: f64, refine: f64) -> bool {
    let change = ((current - previous) / current).abs();
    let margin = if gap <= TIE_TOLERANCE {
        TIE_TOLERANCE
    } else {
        gap
    };
    change <= refine && change <= 0.01 * margin
}

/// Index of the smallest finite λ_c, ties within [`TIE_TOLERANCE`] to the lowest index.
/// `None` when no beam has a finite λ_c or a NaN appeared.
pub fn pick_weakest(lambda_c: &[f64]) -> Option<usize> {
    let mut min = f64::INFINITY;
    for &l in lambda_c {
        if l.is_nan() {
            return None;
        }
        if l < min {
            min = l;
        }
    }
    if !min.is_finite() {
        return None;
    }
    let limit = min * (1.0 + TIE_TOLERANCE);
    lambda_c.iter().position(|&l| l <= limit)
}

/// How the traces of a crack surface are detrended (docs/model.md "Model variants"): their
/// least-squares line removed on a lattice with open sides, only their mean on a periodic one.
pub fn trace_boundary(sides: Sides) -> Boundary {
    match sides {
        Sides::Open => Boundary::Open,
        Sides::Periodic => Boundary::Periodic,
    }
}

/// The widths of a crack surface of `lattice` (docs/model.md "Roughness"): on the cube every
/// X and Y trace, detrended as [`trace_boundary`] says; on a cylinder (docs/model.md "Torsion
/// of a cylinder") only the chords, each trace cut to its run of cylinder columns and its
/// least-squares line removed, chords of fewer than three columns left out (they have no
/// detrended width). The columns outside a cylinder hold only their bottom node, so their
/// height is no measurement and must not enter the widths.
pub fn crack_roughness(lattice: &Lattice, map: &HeightMap) -> Roughness {
    if lattice.geometry() == Geometry::Cube {
        return Roughness::of_traces(map, trace_boundary(lattice.sides()));
    }
    let l = lattice.size();
    let g = lattice.geometry();
    let mean_of_chords = |along_x: bool| {
        let mut sum = 0.0;
        let mut count = 0usize;
        let mut chord = Vec::with_capacity(l);
        for i in 0..l {
            chord.clear();
            for j in 0..l {
                let (x, y) = if along_x { (j, i) } else { (i, j) };
                if g.contains_column(l, x, y) {
                    chord.push(map.get(x, y));
                }
            }
            if chord.len() >= 3 {
                sum += roughness::detrended_variance(&chord);
                count += 1;
            }
        }
        if count == 0 { 0.0 } else { sum / count as f64 }
    };
    Roughness::from_squares(mean_of_chords(true), mean_of_chords(false))
}

/// The mean crack height over the columns of the lattice's body (all of them on the cube, the
/// cylinder's on a cylinder): what the damage profiles' crack plane is rounded from.
pub fn mean_crack_height(lattice: &Lattice, map: &HeightMap) -> f64 {
    let l = lattice.size();
    let g = lattice.geometry();
    if g == Geometry::Cube {
        return map.values().iter().sum::<f64>() / map.len() as f64;
    }
    let (mut sum, mut count) = (0.0, 0usize);
    for x in 0..l {
        for y in 0..l {
            if g.contains_column(l, x, y) {
                sum += map.get(x, y);
                count += 1;
            }
        }
    }
    sum / count as f64
}

/// `h(x, y)`: the largest z of a lower-part node in each column (docs/model.md "Crack surface"); the
/// bottom plane belongs to the lower part, so every column has one.
pub fn crack_surface(lattice: &Lattice, lower: &[bool]) -> Result<HeightMap, FractureError> {
    let l = lattice.size();
    Ok(HeightMap::from_occupancy(l, l, l, |x, y, z| {
        lower[lattice.node(x, y, z)]
    })?)
}
