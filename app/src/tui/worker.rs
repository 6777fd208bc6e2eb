//! Work done off the UI thread: the closed-loop run and the PNG export. Each sends its answer
//! (and the run its progress) to the UI as a [`Msg`] on a channel; the UI never waits on them.

use super::state::{Msg, ResultRow, Results};
use crate::report;
use crate::run::{self, Stopwatch, Watch};
use boresight_core::scenario::{Mission, Scenario};
use boresight_core::sim::{Sample, SimRecord};
use boresight_core::units::ARCSEC_PER_RAD;
use std::cell::Cell;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::time::{Duration, Instant};

/// The most points a chart line keeps (thinned by the largest value in each bucket, so peaks
/// survive).
pub const CHART_POINTS: usize = 600;

/// The smallest value charted on the log axes \[arcsec\]; anything below sits on this floor.
pub const LOG_FLOOR_ARCSEC: f64 = 1e-12;

/// How often a run reports progress.
const PROGRESS_EVERY: Duration = Duration::from_millis(50);

/// Starts the run of `mission` on its own thread. Setting `cancel` stops it at the next step;
/// it then reports what it simulated so far, marked incomplete.
pub fn spawn_run(mission: Mission, label: String, tx: Sender<Msg>, cancel: Arc<AtomicBool>) {
    std::thread::spawn(move || {
        let result = guarded(|| simulate(mission, label, &tx, &cancel));
        // The UI may be gone (quit during a run): nothing to tell then.
        let _ = tx.send(Msg::RunFinished(result.map(Box::new)));
    });
}

/// What the workbench's run reports to and asks of the UI: progress at most every
/// [`PROGRESS_EVERY`], and whether `Esc` cancelled it.
struct UiWatch<'a> {
    tx: &'a Sender<Msg>,
    cancel: &'a AtomicBool,
    dt_s: f64,
    ticks: Cell<u64>,
    last: Cell<Instant>,
}

impl Watch for UiWatch<'_> {
    fn advance(&self, ticks: u64) {
        self.ticks.set(self.ticks.get() + ticks);
        if self.last.get().elapsed() >= PROGRESS_EVERY {
            self.last.set(Instant::now());
            let _ = self.tx.send(Msg::RunProgress {
                t_s: self.ticks.get() as f64 * self.dt_s,
            });
        }
    }

    fn should_stop(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

fn simulate(
    mission: Mission,
    label: String,
    tx: &Sender<Msg>,
    cancel: &AtomicBool,
) -> Result<Results, String> {
    let clock = Stopwatch::start();
    let scenario = Scenario::new(mission).map_err(|e| e.to_string())?;
    let watch = UiWatch {
        tx,
        cancel,
        dt_s: scenario.mission().sim.dt_s,
        ticks: Cell::new(0),
        last: Cell::new(Instant::now()),
    };
    let out = run::simulate(&scenario, &watch).map_err(|e| e.to_string())?;
    Ok(results(
        Arc::new(scenario),
        Arc::new(out.record),
        label,
        out.complete,
        out.simulated_s,
        clock.elapsed_s(),
    ))
}

/// The charts and figures of a run.
pub fn results(
    scenario: Arc<Scenario>,
    record: Arc<SimRecord>,
    label: String,
    complete: bool,
    simulated_s: f64,
    wall_s: f64,
) -> Results {
    let log = |v: f64| v.max(LOG_FLOOR_ARCSEC).log10();
    let pointing = record
        .series
        .iter()
        .map(|s| thin(s, |x| log(x.pointing_error_arcsec)))
        .collect();
    let estimation = scenario.navigation().map(|_| {
        record
            .series
            .iter()
            .map(|s| thin(s, |x| log(x.est_err_b_rad.norm() * ARCSEC_PER_RAD)))
            .collect()
    });
    let rows = record
        .summaries
        .iter()
        .map(|s| ResultRow {
            name: s.name.clone(),
            final_pointing_arcsec: s.final_pointing_error_arcsec,
            final_position_m: s.final_position_error_m,
            settle_s: s.settle_time_s,
            delta_v_m_s: s.delta_v_m_s,
            estimation_rms_arcsec: s
                .estimation
                .as_ref()
                .and_then(|e| e.window.as_ref())
                .map(|w| w.rms_attitude_error_rad.norm() * ARCSEC_PER_RAD),
        })
        .collect();
    Results {
        scenario,
        record,
        label,
        complete,
        simulated_s,
        wall_s,
        pointing,
        estimation,
        rows,
    }
}

/// `(t, value)` of a series, at most [`CHART_POINTS`] of them: the largest value of each bucket
/// of consecutive samples, at the bucket's first time.
fn thin(series: &[Sample], value: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    let bucket = series.len().div_ceil(CHART_POINTS).max(1);
    series
        .chunks(bucket)
        .map(|c| {
            let v = c.iter().map(&value).fold(f64::NEG_INFINITY, f64::max);
            (c[0].t_s, v)
        })
        .collect()
}

/// Writes the PNG report of `results` into `dir` on its own thread (the batch report: report.md,
/// PNGs, CSVs, summary.json).
pub fn spawn_export(dir: PathBuf, results: &Results, tx: Sender<Msg>) {
    let scenario = Arc::clone(&results.scenario);
    let record = Arc::clone(&results.record);
    let label = results.label.clone();
    let (complete, simulated_s, wall_s) = (results.complete, results.simulated_s, results.wall_s);
    std::thread::spawn(move || {
        let result = guarded(|| {
            export(
                &dir,
                &scenario,
                &record,
                &label,
                complete,
                simulated_s,
                wall_s,
            )
        });
        let _ = tx.send(Msg::Exported(result.map(|files| (dir, files))));
    });
}

/// Runs `work`, turning a panic (a bug) into an error the UI shows instead of a worker that
/// never answers. The panic hook set by [`super::run`] leaves the terminal alone for it.
fn guarded<T>(work: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)).unwrap_or_else(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_string());
        Err(format!("internal error (please report it): {what}"))
    })
}

/// Writes the report and returns the number of files.
pub fn export(
    dir: &std::path::Path,
    scenario: &Scenario,
    record: &SimRecord,
    label: &str,
    complete: bool,
    simulated_s: f64,
    wall_s: f64,
) -> Result<usize, String> {
    let clock = Stopwatch::start();
    let csv_files = report::scenario_csv_names(scenario)?;
    let interruption = (!complete).then(|| {
        format!(
            "the run was cancelled in the workbench at t = {simulated_s} s of {} s",
            scenario.mission().sim.duration_s
        )
    });
    let (_, files) = report::write_report(
        dir,
        &report::RunResult {
            mission_file: label,
            scenario,
            record,
            csv_files: &csv_files,
            monte_carlo: None,
            interruption: interruption.as_deref(),
            simulated_s,
        },
        || clock.wall_clock(wall_s, 0.0),
    )?;
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panicking_worker_answers_with_an_error() {
        let r: Result<(), String> = guarded(|| panic!("boom at t = 3 s"));
        let e = r.expect_err("caught");
        assert!(
            e.contains("internal error") && e.contains("boom at t = 3 s"),
            "{e}"
        );
        assert_eq!(guarded(|| Ok(7)), Ok(7));
    }
}
