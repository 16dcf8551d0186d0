//! When to rebuild the hierarchy instead of updating it.

/// The rebuild rule for a hierarchy that is updated incrementally
/// ([`Amg::update_rows`](crate::Amg::update_rows)) between solves: rebuild once the CG
/// iteration count has grown past `factor` times its value right after the last rebuild.
///
/// The prolongators are frozen between rebuilds, so they slowly lose touch with a damaged
/// matrix; the coarse operators stay exact. The reference count is the first solve after a
/// rebuild, floored at `min_iterations` so that a very quick first solve does not trigger
/// rebuilds at every step.
///
/// ```
/// use solver::RebuildPolicy;
///
/// let mut policy = RebuildPolicy::new(2.0);
/// assert!(!policy.observe(12)); // first solve after a (re)build: the reference
/// assert!(!policy.observe(20));
/// assert!(policy.observe(25)); // 25 > 2 × 12: rebuild now …
/// policy.rebuilt(); // … and tell the policy
/// assert!(!policy.observe(13));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RebuildPolicy {
    /// Growth factor of the iteration count that triggers a rebuild (e.g. 2).
    pub factor: f64,
    /// Floor of the reference iteration count (default 10).
    pub min_iterations: usize,
    reference: Option<usize>,
}

impl RebuildPolicy {
    /// A policy with growth factor `factor` and `min_iterations = 10`.
    pub fn new(factor: f64) -> Self {
        Self {
            factor,
            min_iterations: 10,
            reference: None,
        }
    }

    /// Records the iteration count of a solve; returns `true` when the hierarchy should be
    /// rebuilt now (then call [`rebuilt`](Self::rebuilt) after rebuilding).
    pub fn observe(&mut self, iterations: usize) -> bool {
        match self.reference {
            None => {
                self.reference = Some(iterations);
                false
            }
            Some(reference) => {
                iterations as f64 > self.factor * reference.max(self.min_iterations) as f64
            }
        }
    }

    /// Forgets the reference count: the next observed solve sets it again.
    pub fn rebuilt(&mut self) {
        self.reference = None;
    }

    /// The current reference iteration count, if set.
    pub fn reference(&self) -> Option<usize> {
        self.reference
    }
}

impl Default for RebuildPolicy {
    fn default() -> Self {
        Self::new(2.0)
    }
}
