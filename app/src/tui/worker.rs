//! Work done off the UI thread: the closed-loop run and the PNG export. Each sends its answer
//! (and the run its progress) to the UI as a [`Msg`] on a channel; the UI never waits on them.

use super::msg::Msg;
use super::results::data::{ResultRow, Results};
use crate::report;
use crate::run::{self, Stopwatch, Watch};
use boresight_core::allocation::AttitudeActuator;
use boresight_core::scenario::{Mission, Scenario};
use boresight_core::sim::{Recorded, Recorder, SimRecord, Simulation};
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
    let mut charts = Charts::new(&scenario);
    let out = run::simulate(Simulation::new(&scenario), &mut charts, &watch, u64::MAX)
        .map_err(|e| e.to_string())?;
    Ok(charts.results(Arc::new(scenario), &out, label, clock.elapsed_s()))
}

/// The charts of a run as it goes: per satellite the pointing error and the norm of the
/// attitude estimation error, at most [`CHART_POINTS`] points each: the largest value of each
/// bucket of consecutive samples, at the bucket's first time.
pub struct Charts {
    bucket: usize,
    instants: usize,
    estimated: bool,
    pointing: Vec<Vec<(f64, f64)>>,
    estimation: Vec<Vec<(f64, f64)>>,
}

/// `log10` of a charted value \[arcsec\], floored at [`LOG_FLOOR_ARCSEC`].
fn log(v: f64) -> f64 {
    v.max(LOG_FLOOR_ARCSEC).log10()
}

impl Charts {
    /// Empty charts for a run of `scenario`.
    pub fn new(scenario: &Scenario) -> Charts {
        let n = scenario.mission().satellites.len();
        Charts {
            bucket: scenario
                .samples_per_satellite()
                .div_ceil(CHART_POINTS)
                .max(1),
            instants: 0,
            estimated: scenario.navigation().is_some(),
            pointing: vec![Vec::new(); n],
            estimation: vec![Vec::new(); n],
        }
    }

    /// The results of `out`, a run of `scenario` charted by these charts, that took `wall_s`.
    pub fn results(
        self,
        scenario: Arc<Scenario>,
        out: &run::Outcome,
        label: String,
        wall_s: f64,
    ) -> Results {
        let spec = scenario.mission();
        let c = &spec.control;
        let wheels = c.attitude && c.attitude_actuator == AttitudeActuator::Wheels;
        let rows = out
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
                wheels: wheels.then(|| {
                    (
                        s.max_wheel_momentum_nms / spec.wheels.max_momentum_nms,
                        s.unload.map(|u| u.episodes),
                    )
                }),
            })
            .collect();
        Results {
            scenario,
            steps: out.steps,
            label,
            complete: out.complete,
            simulated_s: out.simulated_s,
            wall_s,
            pointing: self.pointing,
            estimation: self.estimated.then_some(self.estimation),
            rows,
        }
    }
}

impl Recorder for Charts {
    fn instant(&mut self, samples: &[Recorded<'_>]) {
        let first = self.instants.is_multiple_of(self.bucket);
        self.instants += 1;
        let add = |chart: &mut Vec<(f64, f64)>, t: f64, v: f64| match chart.last_mut() {
            Some(last) if !first => last.1 = last.1.max(v),
            _ => chart.push((t, v)),
        };
        for r in samples {
            let x = r.sample;
            add(
                &mut self.pointing[r.satellite],
                x.t_s,
                log(x.pointing_error_arcsec),
            );
            if self.estimated {
                add(
                    &mut self.estimation[r.satellite],
                    x.t_s,
                    log(x.est_err_b_rad.norm() * ARCSEC_PER_RAD),
                );
            }
        }
    }
}

/// The results of a finished `record` of `scenario` (every sample kept), as the workbench
/// shows them.
pub fn results(
    scenario: Arc<Scenario>,
    record: Arc<SimRecord>,
    label: String,
    complete: bool,
    simulated_s: f64,
    wall_s: f64,
) -> Results {
    let mut charts = Charts::new(&scenario);
    let n = record.series.first().map_or(0, Vec::len);
    for k in 0..n {
        let at: Vec<Recorded> = record
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| Recorded {
                satellite: i,
                sample: &s[k],
                thrusts_n: &[],
            })
            .collect();
        charts.instant(&at);
    }
    let steps = if complete {
        scenario.total_ticks() + 1
    } else {
        (simulated_s / scenario.mission().sim.dt_s).round() as u64 + 1
    };
    let out = run::Outcome {
        summaries: record.summaries.clone(),
        complete,
        simulated_s,
        steps,
    };
    charts.results(scenario, &out, label, wall_s)
}

/// Writes the PNG report of `results` into `dir` on its own thread (the batch report: report.md,
/// PNGs, CSVs, summary.json), simulating the run again as far as it got (a run is deterministic:
/// the same samples).
pub fn spawn_export(dir: PathBuf, results: &Results, tx: Sender<Msg>) {
    let scenario = Arc::clone(&results.scenario);
    let label = results.label.clone();
    let steps = results.steps;
    std::thread::spawn(move || {
        let result = guarded(|| export(&dir, &scenario, &label, steps));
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

/// Runs `scenario` again for `steps` steps and writes its report into `dir`; returns the number
/// of files.
pub fn export(
    dir: &std::path::Path,
    scenario: &Scenario,
    label: &str,
    steps: u64,
) -> Result<usize, String> {
    let clock = Stopwatch::start();
    let written = report::write_report(
        &report::Job {
            mission_file: label,
            scenario,
            out: dir,
            monte_carlo: None,
            steps,
            context: report::Context::Workbench,
            clock: &clock,
        },
        &run::Unwatched,
        &|_| {},
    )
    .map_err(|f| f.message.trim_start_matches("error: ").to_string())?;
    Ok(written.files)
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
