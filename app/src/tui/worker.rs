//! Work done off the UI thread: the closed-loop run and the PNG export. Each sends its answer
//! (and the run its progress) to the UI as a [`Msg`] on a channel; the UI never waits on them.

use super::state::{Msg, ResultRow, Results};
use crate::batch;
use boresight_core::sim::{ARCSEC_PER_RAD, Sample, Scenario, ScenarioSpec, SimRecord, Simulation};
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

/// Starts the run of `spec` on its own thread. Setting `cancel` stops it at the next step; it
/// then reports what it simulated so far, marked incomplete.
pub fn spawn_run(spec: ScenarioSpec, label: String, tx: Sender<Msg>, cancel: Arc<AtomicBool>) {
    std::thread::spawn(move || {
        let result = guarded(|| simulate(spec, label, &tx, &cancel));
        // The UI may be gone (quit during a run): nothing to tell then.
        let _ = tx.send(Msg::RunFinished(result.map(Box::new)));
    });
}

fn simulate(
    spec: ScenarioSpec,
    label: String,
    tx: &Sender<Msg>,
    cancel: &AtomicBool,
) -> Result<Results, String> {
    let started = Instant::now();
    let scenario = Scenario::new(spec).map_err(|e| e.to_string())?;
    let mut sim = Simulation::new(&scenario);
    let dt = scenario.spec().sim.dt_s;
    let mut last = Instant::now();
    let mut ticks = 0u64;
    while !sim.is_finished() && !cancel.load(Ordering::Relaxed) {
        sim.step().map_err(|e| e.to_string())?;
        ticks += 1;
        if last.elapsed() >= PROGRESS_EVERY {
            last = Instant::now();
            let _ = tx.send(Msg::RunProgress {
                t_s: ticks as f64 * dt,
            });
        }
    }
    let complete = sim.is_finished();
    let record = sim.into_record();
    let simulated_s = if complete {
        scenario.spec().sim.duration_s
    } else {
        record.last_sample_s()
    };
    Ok(results(
        Arc::new(scenario),
        Arc::new(record),
        label,
        complete,
        simulated_s,
        started.elapsed().as_secs_f64(),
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
    let estimation = scenario.spec().sensors.as_ref().map(|_| {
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
    let started = Instant::now();
    let started_unix_s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    let csv_files = batch::scenario_csv_names(scenario)?;
    let interruption = (!complete).then(|| {
        format!(
            "the run was cancelled in the workbench at t = {simulated_s} s of {} s",
            scenario.spec().sim.duration_s
        )
    });
    let (_, files) = batch::write_report(
        dir,
        &batch::RunResult {
            mission_file: label,
            scenario,
            record,
            csv_files: &csv_files,
            monte_carlo: None,
            interruption: interruption.as_deref(),
            simulated_s,
        },
        || {
            let report_s = started.elapsed().as_secs_f64();
            crate::report::WallClock {
                started_unix_s,
                simulation_s: wall_s,
                report_s,
                total_s: wall_s + report_s,
            }
        },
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
