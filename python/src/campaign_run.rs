//! `campaign_run`: a campaign file's samples run into a results directory, as `cargo xtask
//! campaign` runs them (the same runner, so the same sample files, claims, states and resume);
//! `campaign_status`: its status table, as `cargo xtask campaign --status`; `campaign_survey`:
//! the same survey as one dict per sample.

use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use campaign::run::{Checkpoint, Outcome, Progress, Runner, StoppedSample};
use campaign::store::claim::{Claim, Claimant};
use campaign::store::{self, Found, Manifest, SampleRecord, StateFound};
use campaign::{Campaign, CampaignError, SampleId, Selection, Shard};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{guarded, panic_error, to_py};

/// How long the waiting thread sleeps between looks at the run, the signals and the progress.
const POLL: Duration = Duration::from_millis(20);
/// How often, at most, a `tick` reaches the progress callable.
const TICK_EVERY: Duration = Duration::from_millis(250);

/// What the runner reports, sent from its thread to the waiting (Python) thread.
enum Report {
    Finished(SampleId, usize, f64, f64),
    Failed(SampleId, String),
    Elsewhere(SampleId, Option<String>),
    Stopped(StoppedSample),
    Resumed(Checkpoint),
    Saved(Checkpoint),
    Warning(String),
    Tick(u64),
}

/// Passes the runner's reports on (it runs on the runner's own thread).
struct Relay(mpsc::Sender<Report>);

impl Progress for Relay {
    fn finished(&mut self, s: &SampleId, r: &SampleRecord) {
        let (broken, w, wall) = (r.summary.broken, r.summary.w, r.provenance.wall_time_s);
        let _ = self.0.send(Report::Finished(*s, broken, w, wall));
    }
    fn failed(&mut self, s: &SampleId, e: &CampaignError) {
        let _ = self.0.send(Report::Failed(*s, e.chain()));
    }
    fn elsewhere(&mut self, s: &SampleId, claim: Option<&Claim>) {
        let _ = self.0.send(Report::Elsewhere(*s, claim.map(Claim::holder)));
    }
    fn warning(&mut self, message: &str) {
        let _ = self.0.send(Report::Warning(message.to_string()));
    }
    fn stopped(&mut self, stopped: &StoppedSample) {
        let _ = self.0.send(Report::Stopped(*stopped));
    }
    fn resumed(&mut self, at: &Checkpoint) {
        let _ = self.0.send(Report::Resumed(*at));
    }
    fn saved(&mut self, at: &Checkpoint) {
        let _ = self.0.send(Report::Saved(*at));
    }
    fn tick(&mut self, breaks: u64) {
        let _ = self.0.send(Report::Tick(breaks));
    }
}

/// A sample as a dict: `D`, `L`, `index`, `seed`.
fn sample_dict<'py>(py: Python<'py>, s: &SampleId) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("D", s.d)?;
    d.set_item("L", s.l)?;
    d.set_item("index", s.index)?;
    d.set_item("seed", s.seed)?;
    Ok(d)
}

/// A stopped sample as a dict: the sample's keys, `breaks`, `saved`.
fn stopped_dict<'py>(py: Python<'py>, st: &StoppedSample) -> PyResult<Bound<'py, PyDict>> {
    let d = sample_dict(py, &st.sample)?;
    d.set_item("breaks", st.breaks)?;
    d.set_item("saved", st.saved)?;
    Ok(d)
}

/// A checkpoint as a dict: the sample's keys, `breaks`, `wall_time_s`, `cpu_time_s`.
fn checkpoint_dict<'py>(py: Python<'py>, at: &Checkpoint) -> PyResult<Bound<'py, PyDict>> {
    let d = sample_dict(py, &at.sample)?;
    d.set_item("breaks", at.breaks)?;
    d.set_item("wall_time_s", at.wall_time_s)?;
    d.set_item("cpu_time_s", at.cpu_time_s)?;
    Ok(d)
}

/// A report as the dict the progress callable gets; its `event` names it.
fn event_dict<'py>(py: Python<'py>, report: &Report) -> PyResult<Bound<'py, PyDict>> {
    let (event, d) = match report {
        Report::Finished(s, broken, w, wall) => {
            let d = sample_dict(py, s)?;
            d.set_item("broken", broken)?;
            d.set_item("w", w)?;
            d.set_item("wall_time_s", wall)?;
            ("finished", d)
        }
        Report::Failed(s, why) => {
            let d = sample_dict(py, s)?;
            d.set_item("error", why)?;
            ("failed", d)
        }
        Report::Elsewhere(s, who) => {
            let d = sample_dict(py, s)?;
            d.set_item("claimed_by", who)?;
            ("elsewhere", d)
        }
        Report::Stopped(st) => ("stopped", stopped_dict(py, st)?),
        Report::Resumed(at) => ("resumed", checkpoint_dict(py, at)?),
        Report::Saved(at) => ("saved", checkpoint_dict(py, at)?),
        Report::Warning(text) => {
            let d = PyDict::new(py);
            d.set_item("message", text)?;
            ("warning", d)
        }
        Report::Tick(breaks) => {
            let d = PyDict::new(py);
            d.set_item("breaks", breaks)?;
            ("tick", d)
        }
    };
    d.set_item("event", event)?;
    Ok(d)
}

/// What a run did, as a dict: `name`, `dir`, `selected` and `already` (samples of the
/// selection, and those finished before this run), `finished`, `failed` (sample dicts with
/// `error`), `stopped` (sample dicts with `breaks` and `saved`), `unstarted`, `elsewhere`
/// (sample dicts with `claimed_by`).
fn outcome_dict<'py>(
    py: Python<'py>,
    campaign: &Campaign,
    dir: &Path,
    selected: usize,
    already: usize,
    outcome: &Outcome,
) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    out.set_item("name", &campaign.name)?;
    out.set_item("dir", dir.display().to_string())?;
    out.set_item("selected", selected)?;
    out.set_item("already", already)?;
    out.set_item("finished", outcome.finished)?;
    let failed = PyList::empty(py);
    for (s, e) in &outcome.failures {
        let d = sample_dict(py, s)?;
        d.set_item("error", e.chain())?;
        failed.append(d)?;
    }
    out.set_item("failed", failed)?;
    let stopped = PyList::empty(py);
    for st in &outcome.stopped {
        stopped.append(stopped_dict(py, st)?)?;
    }
    out.set_item("stopped", stopped)?;
    out.set_item("unstarted", outcome.unstarted)?;
    let elsewhere = PyList::empty(py);
    for (s, claim) in &outcome.elsewhere {
        let d = sample_dict(py, s)?;
        d.set_item("claimed_by", claim.as_ref().map(Claim::holder))?;
        elsewhere.append(d)?;
    }
    out.set_item("elsewhere", elsewhere)?;
    Ok(out)
}

/// The campaign in `file` and the samples that `shard` (index, count) and the sizes
/// `min_size..=max_size` select, refused with the command line's messages.
fn selected(
    file: &Path,
    shard: (usize, usize),
    min_size: Option<usize>,
    max_size: Option<usize>,
) -> PyResult<(Campaign, Vec<SampleId>)> {
    let campaign = Campaign::load(file).map_err(|e| to_py(e.into()))?;
    // the command line's rule and message (`--shard I/N`)
    let shard: Shard = format!("{}/{}", shard.0, shard.1)
        .parse()
        .map_err(PyValueError::new_err)?;
    let selection = Selection {
        shard,
        min_size,
        max_size,
    };
    let mine = selection.select(&campaign).map_err(|e| to_py(e.into()))?;
    Ok((campaign, mine))
}

/// The status table of the samples of campaign `file` that the selection picks, in the
/// results directory `out` (`cargo xtask campaign --status`: samples done, in progress with a
/// saved state or elsewhere, to redo, and the CPU time spent and left per (D, L)). Reads
/// only; a directory of another campaign hash is refused.
#[pyfunction]
#[pyo3(signature = (file, out, shard=(0, 1), min_size=None, max_size=None))]
pub fn campaign_status(
    file: PathBuf,
    out: PathBuf,
    shard: (usize, usize),
    min_size: Option<usize>,
    max_size: Option<usize>,
) -> PyResult<String> {
    guarded(|| {
        let (campaign, found) = surveyed(&file, &out, shard, min_size, max_size)?;
        Ok(campaign::status::status(&campaign, &out, &found))
    })
}

/// The campaign of `file` and what `out` holds of the samples the selection picks
/// ([`store::survey`]), the manifest checked first (another campaign's directory refused).
fn surveyed(
    file: &Path,
    out: &Path,
    shard: (usize, usize),
    min_size: Option<usize>,
    max_size: Option<usize>,
) -> PyResult<(Campaign, Vec<(SampleId, Found)>)> {
    let (campaign, mine) = selected(file, shard, min_size, max_size)?;
    Manifest::update(&campaign, file, out).map_err(|e| to_py(e.into()))?;
    let claimant = Claimant::this_process();
    let found = store::survey(out, &mine, &campaign.hash(), &campaign.compat, &claimant);
    Ok((campaign, found))
}

/// What the results directory `out` holds of each sample of campaign `file` that the
/// selection picks (the survey behind `campaign_status`), as one dict per sample in the
/// selection's order: `D`, `L`, `index`, `seed`, and `state`, one of
/// - `done`: with `broken`, `w`, `wall_time_s`, `cpu_time_s` (`None` if not recorded);
/// - `saved`: in progress with a saved state a run resumes from, with `breaks`,
///   `wall_time_s`, `cpu_time_s` of its last save;
/// - `not started`: no state, or one a run would not resume from (`unusable_state`: why);
/// - `redo`: a sample file a run would redo (`why`);
///
/// and `claimed_by` (`"HOST pid PID"` of a live claim of another process, else `None`).
/// Reads only; a directory of another campaign hash is refused.
#[pyfunction]
#[pyo3(signature = (file, out, shard=(0, 1), min_size=None, max_size=None))]
pub fn campaign_survey<'py>(
    py: Python<'py>,
    file: PathBuf,
    out: PathBuf,
    shard: (usize, usize),
    min_size: Option<usize>,
    max_size: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    let (_, found) = guarded(|| surveyed(&file, &out, shard, min_size, max_size))?;
    let list = PyList::empty(py);
    for (s, f) in &found {
        // a saved sample's dict is its checkpoint's (with the breaks and times of the save)
        let d = match f {
            Found::Missing {
                state: StateFound::Resumable(at),
                ..
            } => checkpoint_dict(py, at)?,
            _ => sample_dict(py, s)?,
        };
        let (state, claimed) = match f {
            Found::Done(r) => {
                d.set_item("broken", r.summary.broken)?;
                d.set_item("w", r.summary.w)?;
                d.set_item("wall_time_s", r.provenance.wall_time_s)?;
                d.set_item("cpu_time_s", r.provenance.cpu_time_s)?;
                ("done", None)
            }
            Found::Missing { state, claimed } => {
                let state = match state {
                    StateFound::Resumable(_) => "saved",
                    StateFound::Unusable(why) => {
                        d.set_item("unusable_state", why)?;
                        "not started"
                    }
                    StateFound::Absent => "not started",
                };
                (state, claimed.as_ref().map(Claim::holder))
            }
            Found::Invalid(why) => {
                d.set_item("why", why)?;
                ("redo", None)
            }
        };
        d.set_item("state", state)?;
        d.set_item("claimed_by", claimed)?;
        list.append(d)?;
    }
    Ok(list)
}

/// Runs the samples of campaign `file` that `shard` (index, count) and the sizes
/// `min_size..=max_size` select and that `out` does not hold finished, `threads` at a time
/// (one sample per thread; default: the available cores), largest first, as `cargo xtask
/// campaign` does: the manifest written or updated (a campaign of another hash refused),
/// finished samples skipped, saved states resumed, claims honoured. `progress`, if given, is
/// called on this thread with a dict per report (`event`: `finished`, `failed`,
/// `elsewhere`, `stopped`, `resumed`, `saved`, `warning`, or `tick` at most every 250 ms with
/// the breaks of this run). The GIL is released while samples run; Ctrl-C (or an exception
/// raised by `progress`) stops the run: every sample in progress saves its state at its next
/// break, no other starts, and the exception is raised once the run has stopped. Returns
/// what the run did (`outcome_dict`), with `interrupted` (whether a stop ended it) and
/// `redone` (the invalid files found, with why: their samples run again).
#[pyfunction]
#[pyo3(signature = (file, out, threads=None, shard=(0, 1), min_size=None, max_size=None, progress=None))]
pub fn campaign_run<'py>(
    py: Python<'py>,
    file: PathBuf,
    out: PathBuf,
    threads: Option<usize>,
    shard: (usize, usize),
    min_size: Option<usize>,
    max_size: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guarded(|| {
        if threads == Some(0) {
            return Err(PyValueError::new_err("threads must be at least 1"));
        }
        let (campaign, mine) = selected(&file, shard, min_size, max_size)?;
        std::fs::create_dir_all(&out).map_err(|e| {
            to_py(anyhow::Error::new(e).context(format!("cannot create {}", out.display())))
        })?;
        if let Some(manifest) =
            Manifest::update(&campaign, &file, &out).map_err(|e| to_py(e.into()))?
        {
            manifest.write(&out).map_err(|e| to_py(e.into()))?;
        }
        let runner = Runner::new(&campaign, &out, env!("CARGO_PKG_VERSION"));
        let plan = runner.plan(&mine).largest_first();
        let todo = plan.todo;
        let already = mine.len() - todo.len();
        let threads = campaign::run::worker_threads(threads, todo.len());
        let mut raised: Option<PyErr> = None;
        let outcome = std::thread::scope(|scope| {
            let (tx, mut rx) = mpsc::channel::<Report>();
            let (runner, todo) = (&runner, &todo);
            let worker = scope.spawn(move || runner.run(todo, threads, &mut Relay(tx)));
            let mut last_tick: Option<Instant> = None;
            loop {
                // the receiver is moved into the GIL-free wait and back (it is not `Sync`)
                let (reports, receiver, over) = py.detach(move || {
                    let mut reports = Vec::new();
                    let over = match rx.recv_timeout(POLL) {
                        Ok(r) => {
                            reports.push(r);
                            reports.extend(rx.try_iter());
                            false
                        }
                        Err(mpsc::RecvTimeoutError::Timeout) => false,
                        Err(mpsc::RecvTimeoutError::Disconnected) => true,
                    };
                    (reports, rx, over)
                });
                rx = receiver;
                if raised.is_none()
                    && let Err(e) = py.check_signals()
                {
                    raised = Some(e);
                    runner.stop.store(true, Ordering::SeqCst);
                }
                for report in &reports {
                    if let Report::Tick(_) = report {
                        if last_tick.is_some_and(|t| t.elapsed() < TICK_EVERY) {
                            continue;
                        }
                        last_tick = Some(Instant::now());
                    }
                    if let (Some(callback), None) = (&progress, raised.as_ref()) {
                        let call = event_dict(py, report).and_then(|d| callback.call1(py, (d,)));
                        if let Err(e) = call {
                            raised = Some(e);
                            runner.stop.store(true, Ordering::SeqCst);
                        }
                    }
                }
                // the runner's sender is gone once it returns (or panicked): all is received
                if over {
                    break worker.join();
                }
            }
        });
        let outcome = outcome.map_err(panic_error)?;
        if let Some(e) = raised {
            return Err(e);
        }
        let result = outcome_dict(py, &campaign, &out, mine.len(), already, &outcome)?;
        result.set_item("interrupted", runner.stop.load(Ordering::SeqCst))?;
        let redone = PyList::empty(py);
        for (path, why) in &plan.redo {
            redone.append((path.display().to_string(), why))?;
        }
        result.set_item("redone", redone)?;
        Ok(result)
    })
}
