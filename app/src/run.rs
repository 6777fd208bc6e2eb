//! The one run loop behind `--batch`, the workbench's background run and every Monte Carlo run:
//! step a [`Simulation`] to its end or until asked to stop, telling a [`Watch`] how far it got,
//! and time it ([`WallClock`]).
//!
//! **Stopping.** The watch is asked every [`TICKS_PER_UPDATE`] steps, so Ctrl-C in `--batch`,
//! `Esc` in the workbench and an interrupted Monte Carlo all stop at a step boundary; what was
//! simulated is kept, marked incomplete, and how far it got is the time of its last recorded
//! sample.
//!
//! **Progress** is reported every [`TICKS_PER_UPDATE`] steps (an update costs far more than a
//! step; the satellites of those steps run in parallel).

use boresight_core::sim::{Recorder, SatelliteSummary, SimError, Simulation};
use serde::Serialize;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// Steps between two progress reports from one run.
pub const TICKS_PER_UPDATE: u64 = 500;

/// What a run reports to and asks of whoever started it.
pub trait Watch {
    /// `ticks` more steps are done.
    fn advance(&self, ticks: u64);
    /// Whether the run should stop before its next step.
    fn should_stop(&self) -> bool;
}

/// A run that may have been cut short.
#[derive(Debug)]
pub struct Outcome {
    /// Every simulated satellite's end-of-run figures (so far), in mission order.
    pub summaries: Vec<SatelliteSummary>,
    /// Whether the run reached its end.
    pub complete: bool,
    /// How far it got \[s\]: the duration if complete, else the last recorded sample's time.
    pub simulated_s: f64,
    /// Steps taken (ticks processed).
    pub steps: u64,
}

/// A watch that never stops a run and is told nothing (a replay of a run already watched).
pub struct Unwatched;

impl Watch for Unwatched {
    fn advance(&self, _: u64) {}
    fn should_stop(&self) -> bool {
        false
    }
}

/// Runs `sim` for at most `steps` steps (`u64::MAX`: to its end), or until `watch` says stop,
/// handing its samples to `recorder`.
pub fn simulate<W: Watch + ?Sized>(
    mut sim: Simulation,
    recorder: &mut dyn Recorder,
    watch: &W,
    steps: u64,
) -> Result<Outcome, SimError> {
    let mut done = 0;
    while !sim.is_finished() && done < steps {
        if watch.should_stop() {
            break;
        }
        let n = sim.advance(TICKS_PER_UPDATE.min(steps - done), recorder)?;
        done += n;
        watch.advance(n);
    }
    let complete = sim.is_finished();
    Ok(Outcome {
        summaries: sim.summaries(),
        complete,
        simulated_s: if complete {
            sim.scenario().mission().sim.duration_s
        } else {
            sim.last_sample_s()
        },
        steps: done,
    })
}

/// The wall-clock times of one report: the only figures that differ between two runs of the
/// same mission and seed (`summary.json`'s `wall_clock`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WallClock {
    /// When the work started, seconds since the Unix epoch.
    pub started_unix_s: f64,
    /// Simulating \[s\].
    pub simulation_s: f64,
    /// Writing the report \[s\].
    pub report_s: f64,
    /// Both \[s\].
    pub total_s: f64,
}

/// A stopwatch for a [`WallClock`], started when made.
#[derive(Clone, Copy, Debug)]
pub struct Stopwatch {
    started: Instant,
    started_unix_s: f64,
}

impl Stopwatch {
    /// Starts now.
    pub fn start() -> Stopwatch {
        Stopwatch {
            started: Instant::now(),
            started_unix_s: SystemTime::now()
                .duration_since(UNIX_EPOCH)
                .map_or(0.0, |d| d.as_secs_f64()),
        }
    }

    /// Seconds since the start.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// When the work started, seconds since the Unix epoch.
    pub fn started_unix_s(&self) -> f64 {
        self.started_unix_s
    }

    /// The wall clock now, of work whose simulation took `simulation_s` and whose report took
    /// the time since this stopwatch started less `already_s`.
    pub fn wall_clock(&self, simulation_s: f64, already_s: f64) -> WallClock {
        let report_s = self.elapsed_s() - already_s;
        WallClock {
            started_unix_s: self.started_unix_s,
            simulation_s,
            report_s,
            total_s: simulation_s + report_s,
        }
    }
}
