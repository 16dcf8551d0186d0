//! Progress bar on stderr, event streaming, the saves of the run's state and the stop on a
//! signal, as a fracture observer.
//!
//! Where stderr is not a terminal (a batch job's log), the bar draws nothing; there, unless
//! `--quiet`, each save of the state prints a line (`saved: N breaks …`), so that a run of
//! hours shows it is going.

use std::io::{IsTerminal, Write};

use fracture::{BreakEvent, Control, Observer, Progress};
use indicatif::{ProgressBar, ProgressStyle};

use crate::output::{AtomicFile, event_line};
use crate::saved_run::StateSaver;
use crate::stop::StopSignal;

/// Shows progress and streams events to `events.jsonl` (under its temporary name).
pub struct RunObserver {
    bar: Option<ProgressBar>,
    events: AtomicFile,
    error: Option<std::io::Error>,
    stop: Option<StopSignal>,
    saver: StateSaver,
    log_saves: bool,
}

/// What a run's observer leaves: the events file, any write error met on the way, and the
/// state saver (which knows the last state written).
pub struct Observed {
    /// `events.jsonl`, under its temporary name until committed.
    pub events: AtomicFile,
    /// The first error writing the events, if any (the run was stopped by it).
    pub write_error: Option<std::io::Error>,
    /// The saver of the run's state.
    pub saver: StateSaver,
}

impl RunObserver {
    /// Stops the run after the break during which `stop` (if given) received a signal; saves
    /// the run's state with `saver` when it is due and at that stop.
    pub fn new(
        beams: usize,
        events: AtomicFile,
        quiet: bool,
        stop: Option<StopSignal>,
        saver: StateSaver,
    ) -> Self {
        let bar = (!quiet).then(|| {
            let bar = ProgressBar::new(beams as u64);
            bar.set_style(
                ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {pos} beams broken ({per_sec}) {msg}",
                )
                .expect("valid template"),
            );
            bar
        });
        Self {
            bar,
            events,
            error: None,
            stop,
            saver,
            log_saves: !quiet && !std::io::stderr().is_terminal(),
        }
    }

    /// Ends the progress bar and hands over what the run left.
    pub fn finish(self) -> Observed {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        Observed {
            events: self.events,
            write_error: self.error,
            saver: self.saver,
        }
    }

    fn stopping(&self) -> bool {
        self.error.is_some() || self.stop.as_ref().is_some_and(|s| s.received().is_some())
    }
}

impl Observer for RunObserver {
    fn on_break(&mut self, event: &BreakEvent, p: &Progress) -> Control {
        if let Err(e) = self.events.writer().write_all(event_line(event).as_bytes()) {
            self.error = Some(e);
            return Control::Stop;
        }
        if let Some(bar) = &self.bar {
            bar.set_position(p.broken as u64);
            bar.set_message(format!(
                "force {:.4} (peak {:.4}), λ {:.4}, {} CG iterations",
                p.force, p.peak_force, p.lambda, p.iterations
            ));
        }
        if self.stopping() {
            return Control::Stop;
        }
        Control::Continue
    }

    fn wants_state(&mut self, p: &Progress) -> bool {
        let stopping = self.stopping();
        self.saver.due(p.broken, stopping)
    }

    fn on_state(&mut self, events: &[BreakEvent], displacement: &[f64]) {
        let stopping = self.stopping();
        // A failed save on the way is a warning and the run goes on; at a stop, the stop's
        // report says whether the state was saved.
        let text = match self.saver.save(events, displacement) {
            Err(_) if stopping => return,
            Err(e) => format!("warning: cannot save the run's state: {e:#}"),
            Ok(()) if self.log_saves && !stopping => format!(
                "saved: {} breaks, {:.0} s of wall time so far",
                events.len(),
                self.saver.wall_time_s()
            ),
            Ok(()) => return,
        };
        match &self.bar {
            Some(bar) if !self.log_saves => bar.println(text),
            _ => eprintln!("{text}"),
        }
    }
}
