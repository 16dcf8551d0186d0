//! Stopping `beamfrac run` on SIGINT or SIGTERM.
//!
//! Contract: the signal handler only records which signal came; the run's observer
//! ([`crate::progress::RunObserver`]) reads it after each break and stops the breaking loop
//! there, so the solve under way is finished, never cut. A run stopped before the cube split
//! saves its state (`run.state`, [`crate::saved_run`]), from which `beamfrac run --resume`
//! continues it, and writes no summary and no events file (files are written under a
//! temporary name and renamed when complete, and an unfinished one is removed); it says
//! where it stopped and how to resume, and exits with 128 + the signal's number, the shell's
//! convention (130 for SIGINT, 143 for SIGTERM).
//! A second signal ends the process at once with that status (the temporary file of the
//! events may then remain, under its temporary name only).
//!
//! Why a flag and not the default action: the default kills the process in the middle of a
//! write, and the progress bar leaves the terminal unrestored.

use std::fmt;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::{Context, Result};
use signal_hook::consts::{SIGINT, SIGTERM};

/// The signals that stop a run.
const STOP_SIGNALS: [i32; 2] = [SIGINT, SIGTERM];

/// Which stop signal has come, if any; shared with the handlers.
#[derive(Clone)]
pub struct StopSignal {
    signal: Arc<AtomicUsize>,
}

impl StopSignal {
    /// Installs the handlers of SIGINT and SIGTERM for the rest of the process.
    pub fn install() -> Result<Self> {
        let signal = Arc::new(AtomicUsize::new(0));
        let once = Arc::new(AtomicBool::new(false));
        for sig in STOP_SIGNALS {
            // In order of registration: a second signal exits, the first only records.
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, Arc::clone(&once))
                .and_then(|_| signal_hook::flag::register(sig, Arc::clone(&once)))
                .and_then(|_| {
                    signal_hook::flag::register_usize(sig, Arc::clone(&signal), sig as usize)
                })
                .with_context(|| format!("cannot install the handler of {}", name(sig)))?;
        }
        Ok(Self { signal })
    }

    /// The signal received, if one was.
    pub fn received(&self) -> Option<i32> {
        match self.signal.load(Ordering::SeqCst) {
            0 => None,
            s => Some(s as i32),
        }
    }
}

fn name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}

/// A run stopped by a signal before the cube split: where it stopped.
#[derive(Debug)]
pub struct Interrupted {
    /// The signal's number.
    pub signal: i32,
    /// Breaks done.
    pub breaks: usize,
    /// λ_c of the last break, if there was one.
    pub last_lambda: Option<f64>,
    /// The output directory.
    pub out: std::path::PathBuf,
    /// Whether the state after the last break was saved (`Ok`), or why not.
    pub saved: Result<(), String>,
}

impl Interrupted {
    /// The exit status: 128 + the signal's number.
    pub fn exit_code(&self) -> u8 {
        u8::try_from(128 + self.signal).unwrap_or(u8::MAX)
    }
}

impl fmt::Display for Interrupted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "stopped by {} after {} breaks",
            name(self.signal),
            self.breaks
        )?;
        if let Some(l) = self.last_lambda {
            write!(f, " (last λ_c = {l:.6e})")?;
        }
        write!(f, ", before the cube split")?;
        match &self.saved {
            Ok(()) => write!(
                f,
                ": its state is saved in {}; `beamfrac run --out {} --resume` continues it \
                 (no summary.json or events.jsonl written yet)",
                self.out.join(crate::saved_run::RUN_STATE_FILE).display(),
                self.out.display()
            ),
            Err(e) => write!(
                f,
                ": no summary.json or events.jsonl written (thresholds.json is complete), and \
                 its state could not be saved: {e}"
            ),
        }
    }
}

impl std::error::Error for Interrupted {}
