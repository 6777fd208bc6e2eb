//! The one run loop behind `--batch`, the workbench's background run and every Monte Carlo run:
//! step a [`Simulation`] to its end or until asked to stop, telling a [`Watch`] how far it got,
//! and time it ([`WallClock`]).
//!
//! **Stopping.** The watch is asked before every step, so Ctrl-C in `--batch`, `Esc` in the
//! workbench and an interrupted Monte Carlo all stop at a step boundary; what was simulated is
//! kept, marked incomplete, and how far it got is the time of its last recorded sample.
//!
//! **Progress** is reported every [`TICKS_PER_UPDATE`] steps and at the end (an update costs
//! far more than a step).

use boresight_core::scenario::Scenario;
use boresight_core::sim::{SimError, SimRecord, Simulation};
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
    /// What was recorded (the whole run when `complete`).
    pub record: SimRecord,
    /// Whether the run reached its end.
    pub complete: bool,
    /// How far it got \[s\]: the duration if complete, else the last recorded sample's time.
    pub simulated_s: f64,
}

/// Runs `scenario` to its end or until `watch` says stop.
pub fn simulate<W: Watch + ?Sized>(scenario: &Scenario, watch: &W) -> Result<Outcome, SimError> {
    let mut sim = Simulation::new(scenario);
    let mut pending = 0;
    while !sim.is_finished() {
        if watch.should_stop() {
            break;
        }
        sim.step()?;
        pending += 1;
        if pending == TICKS_PER_UPDATE {
            watch.advance(pending);
            pending = 0;
        }
    }
    watch.advance(pending);
    let complete = sim.is_finished();
    let record = sim.into_record();
    let simulated_s = if complete {
        scenario.mission().sim.duration_s
    } else {
        record.last_sample_s()
    };
    Ok(Outcome {
        record,
        complete,
        simulated_s,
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
