//! The status table: what a campaign's results directory holds of the selected samples and
//! what is left, from a [`crate::store::survey`] (plain data in, text out: nothing is read here).
//!
//! The first line counts the samples done and sorts those left into kinds that do not
//! overlap: running in another process (a live claim, [`crate::store::claim`]; how many of
//! them have a saved state is said beside), stopped with a saved state that a run resumes
//! ([`crate::store::state`]), to start (no usable state), and the files a run would redo.
//! Per (D, L) of the selected samples
//! ([`crate::Selection`] selects as for a run): samples done and planned,
//! files that a run would redo (corrupt or foreign), the mean CPU time of a finished sample,
//! the CPU time spent and an estimate of the CPU time left. The estimate at a size uses the
//! mean of its finished samples; at a size with none it scales the nearest measured size of
//! the same disorder by the cost model L⁷ (as the progress line of a run, [`crate::Tally`]),
//! marked `~`. Samples finished (or states saved) before CPU times were recorded count with
//! their wall time, marked `*`.
//!
//! A sample in progress with a saved state counts what its state has spent: in the CPU time
//! spent, and against its own estimate in the time left (what is left of it is the estimate
//! less what it has spent, at least zero). Below the table each such sample is listed with
//! its breaks and CPU time so far, and each state a run would not resume from with why.

use std::collections::BTreeMap;
use std::fmt::{self, Write};
use std::path::Path;

use crate::spec::{Campaign, SampleId};
use crate::store::state::Checkpoint;
use crate::store::{Found, StateFound};
use crate::tally::{duration, nearest_scaled};

/// One (D, L) group.
#[derive(Debug, Default, Clone)]
struct Group {
    d: f64,
    planned: usize,
    done: usize,
    redo: usize,
    /// Sum of the finished samples' CPU (or, where absent, wall) seconds.
    seconds: f64,
    /// Finished samples timed by their wall time.
    wall_only: usize,
    /// CPU (or, where absent, wall) seconds spent by each sample in progress with a saved
    /// state.
    partial: Vec<f64>,
    /// Saved states timed by their wall time.
    partial_wall_only: usize,
}

impl Group {
    fn mean(&self) -> Option<f64> {
        (self.done > 0).then(|| self.seconds / self.done as f64)
    }

    /// The CPU seconds left if a sample costs `per_sample`: the samples not started cost it
    /// whole, a sample in progress what it has not spent of it yet.
    fn left(&self, per_sample: f64) -> f64 {
        let fresh = self.planned - self.done - self.partial.len();
        let started: f64 = self.partial.iter().map(|t| (per_sample - t).max(0.0)).sum();
        fresh as f64 * per_sample + started
    }
}

/// The samples left, by kind; each sample counts in one kind only.
#[derive(Debug, Default)]
struct Left {
    /// With a live claim of another process.
    elsewhere: usize,
    /// Of those, the ones with a saved state.
    elsewhere_saved: usize,
    /// Not claimed, with a saved state a run resumes.
    saved: usize,
    /// Not claimed, no usable state: a run starts them.
    fresh: usize,
    /// Sample files a run would redo (corrupt or foreign): the groups' [`Group::redo`] summed.
    redo: usize,
}

/// `; left: 2 running in another process (claimed, 2 with a saved state), 1 to start`, or nothing
/// when nothing is left.
impl fmt::Display for Left {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        if self.elsewhere > 0 {
            let saved = match self.elsewhere_saved {
                0 => String::new(),
                n => format!(", {n} with a saved state"),
            };
            parts.push(format!(
                "{} running in another process (claimed{saved})",
                self.elsewhere
            ));
        }
        if self.saved > 0 {
            parts.push(format!("{} stopped with a saved state", self.saved));
        }
        if self.fresh > 0 {
            parts.push(format!("{} to start", self.fresh));
        }
        if self.redo > 0 {
            parts.push(format!("{} file(s) a run would redo", self.redo));
        }
        if parts.is_empty() {
            return Ok(());
        }
        write!(f, "; left: {}", parts.join(", "))
    }
}

/// The status table of the selected samples of `campaign` in `dir` (named in the text), from
/// what [`crate::store::survey`] found of each.
pub fn status(campaign: &Campaign, dir: &Path, found: &[(SampleId, Found)]) -> String {
    // keyed by (disorder bits, L): positive D ascending, then negative, as the run's tally
    let mut groups: BTreeMap<(u64, usize), Group> = BTreeMap::new();
    let mut remaining = Left::default();
    let mut resumable: Vec<&Checkpoint> = Vec::new();
    let mut unusable: Vec<(&SampleId, &str)> = Vec::new();
    for (s, found) in found {
        let g = groups.entry((s.d.to_bits(), s.l)).or_default();
        g.d = s.d;
        g.planned += 1;
        match found {
            Found::Done(r) => {
                g.done += 1;
                match r.provenance.cpu_time_s {
                    Some(t) => g.seconds += t,
                    None => {
                        g.seconds += r.provenance.wall_time_s;
                        g.wall_only += 1;
                    }
                }
            }
            Found::Missing { state, claimed } => {
                let saved = matches!(state, StateFound::Resumable(_));
                match (claimed.is_some(), saved) {
                    (true, _) => {
                        remaining.elsewhere += 1;
                        remaining.elsewhere_saved += usize::from(saved);
                    }
                    (false, true) => remaining.saved += 1,
                    (false, false) => remaining.fresh += 1,
                }
                match state {
                    StateFound::Absent => {}
                    StateFound::Resumable(at) => {
                        g.partial.push(at.spent_s());
                        g.partial_wall_only += usize::from(at.cpu_time_s.is_none());
                        resumable.push(at);
                    }
                    StateFound::Unusable(why) => unusable.push((s, why)),
                }
            }
            Found::Invalid(_) => g.redo += 1,
        }
    }
    let (done, planned, redo) = groups.values().fold((0, 0, 0), |(a, b, c), g| {
        (a + g.done, b + g.planned, c + g.redo)
    });
    remaining.redo = redo;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "campaign {} in {}: {done} of {planned} samples done{remaining}",
        campaign.name,
        dir.display(),
    );
    let _ = writeln!(
        out,
        "{:>6} {:>4} {:>6} {:>8} {:>5} {:>12} {:>14} {:>16}",
        "D", "L", "done", "planned", "redo", "CPU/sample", "CPU so far", "CPU left"
    );
    let mut left_total = 0.0;
    let mut unknown = false;
    let (mut any_scaled, mut any_wall) = (false, false);
    for (&(bits, l), g) in &groups {
        let todo = g.planned - g.done;
        let (per_sample, scaled) = match g.mean() {
            Some(t) => (Some(t), false),
            None => (estimate(&groups, bits, l), true),
        };
        let left = per_sample.map(|t| g.left(t));
        match left {
            Some(s) => left_total += s,
            None if todo > 0 => unknown = true,
            None => {}
        }
        // the mean counts finished samples only, the time spent also the saved states
        let mark = |wall_timed: usize| if wall_timed > 0 { "*" } else { "" };
        let (mark_mean, mark_spent) = (mark(g.wall_only), mark(g.wall_only + g.partial_wall_only));
        any_wall |= !mark_spent.is_empty();
        let left_text = match left {
            _ if todo == 0 => "—".to_string(),
            Some(s) if scaled => {
                any_scaled = true;
                format!("~{}", duration(s))
            }
            Some(s) => duration(s),
            None => "?".to_string(),
        };
        let _ = writeln!(
            out,
            "{:>6} {:>4} {:>6} {:>8} {:>5} {:>12} {:>14} {:>16}",
            g.d,
            l,
            g.done,
            g.planned,
            g.redo,
            g.mean()
                .map_or("—".to_string(), |t| format!("{}{mark_mean}", seconds(t))),
            format!(
                "{}{mark_spent}",
                duration(g.seconds + g.partial.iter().sum::<f64>())
            ),
            left_text
        );
    }
    let _ = writeln!(
        out,
        "CPU time left: {}{} on one thread (divide by the threads or shards that run it)",
        if unknown { "at least " } else { "" },
        duration(left_total)
    );
    if any_scaled {
        out.push_str(
            "~ estimated from the nearest size with finished samples, scaled by (L/L')^7\n",
        );
    }
    if any_wall {
        out.push_str(
            "* includes wall times of samples finished or saved before CPU times were recorded\n",
        );
    }
    if unknown {
        out.push_str("? no finished sample of this disorder yet: no estimate\n");
    }
    if !resumable.is_empty() {
        out.push_str(
            "saved states (where each sample stood at its last save; a run resumes from there):\n",
        );
        for at in resumable {
            let _ = writeln!(out, "  {at}");
        }
    }
    if !unusable.is_empty() {
        out.push_str("saved states a run would not resume from (it starts the sample over):\n");
        for (s, why) in unusable {
            let _ = writeln!(out, "  {s}: {why}");
        }
    }
    out
}

/// The estimated time per sample at size `l` of disorder `bits`, from the finished samples of
/// its other sizes ([`nearest_scaled`]).
fn estimate(groups: &BTreeMap<(u64, usize), Group>, bits: u64, l: usize) -> Option<f64> {
    let measured = groups
        .iter()
        .filter(|((b, _), _)| *b == bits)
        .filter_map(|(&(_, lm), g)| g.mean().map(|t| (lm, t)));
    nearest_scaled(measured, l)
}

/// `0.02 s`, `4.1 s`, `1003 s`.
fn seconds(t: f64) -> String {
    if t < 10.0 {
        format!("{t:.2} s")
    } else {
        format!("{t:.0} s")
    }
}
