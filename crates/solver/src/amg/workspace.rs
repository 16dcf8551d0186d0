//! The V-cycle's work vectors, allocated once per hierarchy: every level's, and the fine
//! level's in `f32` when the hierarchy has its `f32` copy.

use super::hierarchy::Hierarchy;
use super::smoother::LevelWork;
use super::vcycle_f32::WorkF32;

/// Work vectors of every level, allocated once per hierarchy.
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    pub(super) levels: Vec<LevelWork>,
    /// The fine level's in `f32` (when the hierarchy has its `f32` copy).
    pub(super) fine_f32: Option<WorkF32>,
}

impl Workspace {
    pub(crate) fn new(h: &Hierarchy) -> Self {
        let levels = (0..h.depth())
            .map(|l| {
                let n = h.operator(l).nrows();
                let smoothed = l < h.levels.len();
                let m = if smoothed { n } else { 0 };
                LevelWork {
                    b: vec![0.0; n],
                    x: vec![0.0; n],
                    r: vec![0.0; m],
                    d: vec![0.0; m],
                    q: vec![0.0; if l == 0 { m } else { 0 }],
                }
            })
            .collect();
        Self {
            levels,
            fine_f32: h.fine_f32.as_ref().map(WorkF32::new),
        }
    }

    /// Whether the buffers still fit the hierarchy.
    pub(crate) fn fits(&self, h: &Hierarchy) -> bool {
        self.levels.len() == h.depth()
            && self
                .levels
                .iter()
                .enumerate()
                .all(|(l, w)| w.b.len() == h.operator(l).nrows())
            && match (&self.fine_f32, &h.fine_f32) {
                (Some(w), Some(s)) => w.len() == 6 * s.stride(),
                (None, None) => true,
                _ => false,
            }
    }
}

/// Access to the fine-level vectors for [`Amg::apply`](crate::Amg).
impl Workspace {
    pub(crate) fn fine_rhs(&mut self) -> &mut [f64] {
        &mut self.levels[0].b
    }

    pub(crate) fn fine_solution(&self) -> &[f64] {
        &self.levels[0].x
    }
}
