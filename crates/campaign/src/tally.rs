//! Progress of a campaign run: samples done of planned per (D, L), and the time left.
//!
//! The estimate of the time left uses what this run has measured: the mean wall time of the
//! samples finished at a size, or, at a size with none finished yet, the nearest measured
//! size's mean scaled by the cost model L⁷ (L³ breaks, each a solve of L³ unknowns in O(L)
//! iterations); with nothing measured yet there is no estimate. The sum over the samples
//! left is divided by the number of worker threads.

use std::collections::{BTreeMap, HashSet};
use std::fmt::Write;

use crate::spec::SampleId;

/// Key of one (D, L) group: the disorder's bits (so positive D ascending, then negative) and L.
type Group = (u64, usize);

#[derive(Debug, Default, Clone, Copy)]
struct Count {
    done: usize,
    planned: usize,
    /// Samples that failed in this run or were left to another process that claims them
    /// (not done, not left for this run either).
    failed: usize,
    /// Samples finished by this run and the sum of their wall times.
    measured: usize,
    wall: f64,
}

/// Samples done and planned per (D, L), with measured times.
#[derive(Debug)]
pub struct Tally {
    groups: BTreeMap<Group, (f64, Count)>,
    threads: usize,
}

impl Tally {
    /// A tally of the `selected` samples (this shard, these sizes), of which `todo` are left.
    pub fn new(selected: &[SampleId], todo: &[SampleId], threads: usize) -> Self {
        let mut groups: BTreeMap<Group, (f64, Count)> = BTreeMap::new();
        for s in selected {
            groups
                .entry(key(s))
                .or_insert((s.d, Count::default()))
                .1
                .planned += 1;
        }
        let left: HashSet<(Group, usize)> = todo.iter().map(|s| (key(s), s.index)).collect();
        for s in selected
            .iter()
            .filter(|s| !left.contains(&(key(s), s.index)))
        {
            groups.get_mut(&key(s)).expect("selected").1.done += 1;
        }
        Self {
            groups,
            threads: threads.max(1),
        }
    }

    /// Records a finished sample and its wall time (seconds).
    pub fn finished(&mut self, s: &SampleId, wall: f64) {
        if let Some((_, c)) = self.groups.get_mut(&key(s)) {
            c.done += 1;
            c.measured += 1;
            c.wall += wall;
        }
    }

    /// Records a failed sample: it stays not done, and no longer counts as left this run.
    pub fn failed(&mut self, s: &SampleId) {
        if let Some((_, c)) = self.groups.get_mut(&key(s)) {
            c.failed += 1;
        }
    }

    /// Records a sample left to another process that claims it: not done, and no longer
    /// counts as left this run.
    pub fn elsewhere(&mut self, s: &SampleId) {
        self.failed(s);
    }

    /// Estimated seconds until the planned samples are done; `None` before the first sample
    /// of this run finished.
    pub fn seconds_left(&self) -> Option<f64> {
        let measured: Vec<(usize, f64)> = self
            .groups
            .iter()
            .filter(|(_, (_, c))| c.measured > 0)
            .map(|(&(_, l), (_, c))| (l, c.wall / c.measured as f64))
            .collect();
        if measured.is_empty() {
            return None;
        }
        let per_sample = |l: usize| nearest_scaled(measured.iter().copied(), l).expect("non-empty");
        let total: f64 = self
            .groups
            .iter()
            .map(|(&(_, l), (_, c))| (c.planned - c.done - c.failed) as f64 * per_sample(l))
            .sum();
        Some(total / self.threads as f64)
    }

    /// One line: `D = 4: L = 12 80/80, L = 16 12/50 · about 1 h 05 min left`.
    pub fn line(&self) -> String {
        let mut out = String::new();
        let mut last_d: Option<u64> = None;
        for (&(bits, l), (d, c)) in &self.groups {
            if last_d != Some(bits) {
                if last_d.is_some() {
                    out.push_str("; ");
                }
                let _ = write!(out, "D = {d}: ");
                last_d = Some(bits);
            } else {
                out.push_str(", ");
            }
            let _ = write!(out, "L = {l} {}/{}", c.done, c.planned);
        }
        match self.seconds_left() {
            Some(s) => {
                let _ = write!(out, " · about {} left", duration(s));
            }
            None => out.push_str(" · time left: after the first sample"),
        }
        out
    }
}

/// The time per sample at size `l` from `measured` (size, time per sample): that of the
/// measured size nearest to `l` (the first of equally near ones), scaled by the cost model
/// `(l / l')⁷`; `None` when nothing is measured.
pub fn nearest_scaled(measured: impl Iterator<Item = (usize, f64)>, l: usize) -> Option<f64> {
    measured
        .min_by_key(|(lm, _)| lm.abs_diff(l))
        .map(|(lm, t)| t * (l as f64 / lm as f64).powi(7))
}

fn key(s: &SampleId) -> Group {
    (s.d.to_bits(), s.l)
}

/// `42 s`, `17 min`, `3 h 05 min`.
pub fn duration(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min", (s + 30) / 60),
        _ => {
            let m = (s + 30) / 60;
            format!("{} h {:02} min", m / 60, m % 60)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(d: f64, l: usize, index: usize) -> SampleId {
        SampleId {
            d,
            l,
            index,
            seed: index as u64,
        }
    }

    #[test]
    fn counts_per_size_and_estimates_from_measured_times() {
        let selected: Vec<_> = (0..4)
            .map(|i| id(4.0, 8, i))
            .chain((0..2).map(|i| id(4.0, 16, i)))
            .collect();
        // Two samples at L = 8 were done before this run.
        let todo = &selected[2..];
        let mut t = Tally::new(&selected, todo, 1);
        assert_eq!(
            t.line(),
            "D = 4: L = 8 2/4, L = 16 0/2 · time left: after the first sample"
        );
        t.finished(&selected[2], 3.0);
        // One L = 8 sample left at 3 s, two L = 16 samples at 3 s · 2⁷.
        let left = t.seconds_left().unwrap();
        assert!((left - (3.0 + 2.0 * 3.0 * 128.0)).abs() < 1e-9);
        assert_eq!(t.line(), "D = 4: L = 8 3/4, L = 16 0/2 · about 13 min left");
        // Once L = 16 is measured, its own time is used; two threads halve the estimate.
        t.finished(&selected[4], 100.0);
        t.failed(&selected[3]);
        let t2 = Tally { threads: 2, ..t };
        assert!((t2.seconds_left().unwrap() - 50.0).abs() < 1e-9);
    }

    #[test]
    fn disorders_are_listed_apart() {
        let selected = [id(1.0, 4, 0), id(-4.0, 4, 0)];
        let t = Tally::new(&selected, &selected, 2);
        assert!(t.line().starts_with("D = 1: L = 4 0/1; D = -4: L = 4 0/1"));
    }

    #[test]
    fn durations_read_naturally() {
        assert_eq!(duration(42.4), "42 s");
        assert_eq!(duration(17.0 * 60.0 + 10.0), "17 min");
        assert_eq!(duration(3.0 * 3600.0 + 5.0 * 60.0), "3 h 05 min");
    }
}
