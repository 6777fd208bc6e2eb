//! `boresight --batch MISSION --monte-carlo N`: N runs of one mission, each from its own seed,
//! in parallel on every core (rayon), reduced to per-run rows and ensemble statistics.
//!
//! **Seeds.** Run `i` (0-based) uses `sim.seed + i` (wrapping), so any run repeats on its own
//! with `--seed`. Run 0 is the mission's own run; its time series and summary are the usual
//! batch files. Within a run every random source derives its own stream from the run's seed
//! (see `boresight_core::rng`), so a run's result does not depend on the thread that ran it.
//!
//! **Statistics** (over every run and satellite):
//! * `anees_attitude`: the mean of the per-run window NEES means. For N runs of S satellites,
//!   a consistent filter's NEES at one instant sums to χ²(3NS); `anees_95_interval` is that
//!   distribution's central 95 % interval divided by NS (Wilson–Hilferty, accurate to 1e-4 of
//!   the value at these degrees of freedom). A time average spreads less than one instant, so
//!   the interval is conservative.
//! * `rms_attitude_error_arcsec`: per body axis, the root of the mean of the runs' squared RMS.
//! * `pointing_error_arcsec_p50_p95_max`: nearest-rank percentiles and the maximum of the
//!   pointing error of every recorded sample at or after `max(estimation_window_start_s,
//!   maneuver_s)`: the pointing a user can count on once the formation is in place.
//!
//! **Bands** ([`ensemble`]): at up to [`TRACE_POINTS`] common instants (every k-th recorded
//! sample), the nearest-rank 5th, 50th and 95th percentiles over the runs of each satellite's
//! pointing error, and over the runs and satellites of the attitude estimation error per body
//! axis, with the filter's RMS σ over the same set times 1.645 as the reference a consistent
//! filter's band edges follow.
//!
//! The statistics go to summary.json's `monte_carlo` object
//! ([`crate::report::MonteCarloSummary`]) and the per-run rows to `monte_carlo.csv`
//! ([`crate::report::runs_csv`]); the bands to the plots ([`crate::plots`]).
//!
//! **Interruption.** Every run polls the Ctrl-C flag between steps. Runs cut short are left out
//! of the statistics and of `monte_carlo.csv`; run 0's record is kept as far as it got.
//!
//! **Limits.** Every run holds its series only until it is reduced (to the window's pointing
//! errors and the band traces); the nominal run's record is kept whole.

use crate::run::{self, Outcome, Watch};
use boresight_core::navigation::EstimationSummary;
use boresight_core::planner::Aim;
use boresight_core::scenario::{PointingWindow, Scenario};
use boresight_core::sim::{
    Block, Recorded, Recorder, Sample, SatelliteSummary, SimError, Simulation,
};
use boresight_core::units::{ARCSEC_PER_RAD, RAD_PER_ARCSEC};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Percentile bands of one quantity over the Monte Carlo runs, at common times.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bands {
    /// Label, e.g. a satellite name or an axis.
    pub label: String,
    /// The 5th, 50th and 95th percentiles (nearest rank) at each time.
    pub p05: Vec<f64>,
    /// Median.
    pub p50: Vec<f64>,
    /// 95th percentile.
    pub p95: Vec<f64>,
    /// A reference curve drawn over the band as ± itself (the filter's mean 1.645σ for the
    /// estimation error: a consistent filter's 5–95 % band lies on it); empty for none.
    pub reference: Vec<f64>,
}

/// The Monte Carlo percentile bands: pointing error per satellite, and attitude estimation
/// error per body axis over every satellite.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Ensemble {
    /// Runs that completed.
    pub runs: usize,
    /// Times of the band points \[s\].
    pub t_s: Vec<f64>,
    /// Pointing error \[arcsec\], one entry per satellite.
    pub pointing_arcsec: Vec<Bands>,
    /// Estimation error \[arcsec\] about body x, y and z; empty without sensors.
    pub estimation_arcsec: Vec<Bands>,
}

/// One satellite of one run, reduced (serialisable for a shard's file, [`crate::shard`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSatellite {
    /// Satellite name.
    pub name: String,
    /// The estimator's figures.
    pub estimation: Option<EstimationSummary>,
    /// Pointing error at the last tick \[arcsec\].
    pub final_pointing_error_arcsec: f64,
    /// Position error at the last tick \[m\].
    pub final_position_error_m: f64,
    /// Recorded pointing errors inside the statistics window \[arcsec\].
    pub pointing_in_window_arcsec: Vec<f64>,
    /// The samples of the pointing budget's other indices in the same window.
    #[serde(default)]
    pub budget: WindowSamples,
    /// At every [`trace_stride`]-th sample: pointing error \[arcsec\], then the attitude
    /// estimation error and the filter's σ about body x, y, z \[arcsec\] (for the bands; single
    /// precision is ample for a plot). Written to a file as doubles, so every bit comes back.
    #[serde(with = "f32_as_f64")]
    pub trace: Vec<[f32; 7]>,
}

/// Single-precision trace points written as doubles: every `f32` is a `f64` exactly, and a
/// double read back at full precision converts back exactly.
mod f32_as_f64 {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(trace: &[[f32; 7]], s: S) -> Result<S::Ok, S::Error> {
        let wide: Vec<[f64; 7]> = trace.iter().map(|p| p.map(f64::from)).collect();
        wide.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f32; 7]>, D::Error> {
        let wide = Vec::<[f64; 7]>::deserialize(d)?;
        Ok(wide.iter().map(|p| p.map(|v| v as f32)).collect())
    }
}

/// The most instants a band has.
pub const TRACE_POINTS: usize = 500;

/// Every how many recorded samples a trace keeps one.
pub fn trace_stride(samples: usize) -> usize {
    samples.div_ceil(TRACE_POINTS).max(1)
}

fn trace_point(x: &Sample) -> [f32; 7] {
    let e = x.est_err_b_rad * ARCSEC_PER_RAD;
    let s = x.sigma_b_rad * ARCSEC_PER_RAD;
    [x.pointing_error_arcsec, e.x, e.y, e.z, s.x, s.y, s.z].map(|v| v as f32)
}

/// One satellite's samples in the pointing window that the budget's indices are checked on
/// (the pointing error itself is kept beside them, see [`RunSatellite`]), for [`crate::budget_report`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WindowSamples {
    /// |δθ| across the boresight \[arcsec\].
    pub ake_arcsec: Vec<f64>,
    /// The relative performance error \[arcsec\] (samples with a full window).
    pub rpe_arcsec: Vec<f64>,
    /// The miss at the target \[m\] (a target at a finite range).
    pub miss_m: Vec<f64>,
}

impl WindowSamples {
    /// Keeps what `x` (a sample inside the pointing window) adds.
    pub fn record(&mut self, x: &Sample) {
        let v = BudgetValues::of(x);
        self.ake_arcsec.push(v.ake_arcsec);
        self.rpe_arcsec.extend(v.rpe_arcsec);
        self.miss_m.extend(v.miss_m);
    }
}

/// What one sample inside the pointing window adds to the budget's indices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BudgetValues {
    /// |δθ| across the boresight \[arcsec\].
    pub ake_arcsec: f64,
    /// The relative performance error \[arcsec\], with a full window.
    pub rpe_arcsec: Option<f64>,
    /// The miss at the target \[m\], for a target at a finite range.
    pub miss_m: Option<f64>,
}

impl BudgetValues {
    /// The values of `x`.
    pub fn of(x: &Sample) -> BudgetValues {
        let e = &x.est_err_b_rad;
        BudgetValues {
            ake_arcsec: e.x.hypot(e.y) * ARCSEC_PER_RAD,
            rpe_arcsec: x.pointing_rpe_arcsec,
            miss_m: match x.target {
                Aim::Point(p) => {
                    Some(x.pointing_error_arcsec * RAD_PER_ARCSEC * (p - x.r_h_m).norm())
                }
                Aim::Direction(_) => None,
            },
        }
    }
}

/// One run, reduced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// 0-based run number.
    pub run: usize,
    /// Its seed.
    pub seed: u64,
    /// Its satellites, in mission order.
    pub satellites: Vec<RunSatellite>,
}

/// Why the ensemble could not be run.
#[derive(Debug, thiserror::Error)]
pub enum MonteCarloError {
    /// A run diverged.
    #[error("run {run} (seed {seed}): {source}")]
    Diverged {
        /// Run number.
        run: usize,
        /// Its seed.
        seed: u64,
        /// Why.
        source: SimError,
    },
}

/// What a run keeps of its samples for the ensemble: per satellite, the pointing errors in the
/// statistics window and the trace points (see [`RunSatellite`]).
struct Reducer {
    window: PointingWindow,
    stride: usize,
    instants: usize,
    satellites: Vec<(Vec<f64>, Vec<[f32; 7]>)>,
    budget: Vec<WindowSamples>,
}

impl Reducer {
    fn new(scenario: &Scenario) -> Reducer {
        let spec = scenario.mission();
        Reducer {
            window: scenario.pointing_window(),
            stride: trace_stride(scenario.samples_per_satellite()),
            instants: 0,
            satellites: vec![(Vec::new(), Vec::new()); spec.satellites.len()],
            budget: vec![WindowSamples::default(); spec.satellites.len()],
        }
    }

    /// The reduced run, with the run's end-of-run figures.
    fn finish(self, run: usize, seed: u64, summaries: &[SatelliteSummary]) -> Run {
        Run {
            run,
            seed,
            satellites: summaries
                .iter()
                .zip(self.satellites)
                .zip(self.budget)
                .map(|((s, (window, trace)), budget)| RunSatellite {
                    name: s.name.clone(),
                    estimation: s.estimation.clone(),
                    final_pointing_error_arcsec: s.final_pointing_error_arcsec,
                    final_position_error_m: s.final_position_error_m,
                    pointing_in_window_arcsec: window,
                    budget,
                    trace,
                })
                .collect(),
        }
    }
}

impl Recorder for Reducer {
    fn instant(&mut self, samples: &[Recorded<'_>]) {
        let traced = self.instants.is_multiple_of(self.stride);
        for ((r, (window, trace)), budget) in samples
            .iter()
            .zip(&mut self.satellites)
            .zip(&mut self.budget)
        {
            let x = r.sample;
            if self.window.contains(x.t_s) {
                window.push(x.pointing_error_arcsec);
                budget.record(x);
            }
            if traced {
                trace.push(trace_point(x));
            }
        }
        self.instants += 1;
    }
}

/// Two recorders fed the same samples.
struct Both<'a>(&'a mut dyn Recorder, &'a mut dyn Recorder);

impl Recorder for Both<'_> {
    fn instant(&mut self, samples: &[Recorded<'_>]) {
        self.0.instant(samples);
        self.1.instant(samples);
    }

    fn block(&mut self, block: &Block<'_>) {
        self.0.block(block);
        self.1.block(block);
    }
}

/// Runs the runs `runs` (0-based numbers, each with seed `sim.seed + i`) of the checked,
/// planned `nominal` scenario in parallel (each a clone with its own seed), telling `watch`
/// how far they got and stopping when it says so; run 0, if among them, also feeds `recorder`.
/// Returns run 0's outcome (if run) and every completed run reduced, in run order.
pub fn run(
    nominal: &Scenario,
    runs: &[usize],
    watch: &(impl Watch + Sync),
    recorder: &mut (dyn Recorder + Send),
) -> Result<(Option<Outcome>, Vec<Run>), MonteCarloError> {
    type One = Result<(Option<Run>, Option<Outcome>), MonteCarloError>;
    let recorder = std::sync::Mutex::new(Some(recorder));
    let results: Vec<One> = runs
        .par_iter()
        .map(|&i| {
            let seed = nominal.mission().sim.seed.wrapping_add(i as u64);
            let scenario = nominal.with_seed(seed);
            let mut reducer = Reducer::new(&scenario);
            let sim = Simulation::new(&scenario);
            let diverged = |source| MonteCarloError::Diverged {
                run: i,
                seed,
                source,
            };
            let out = if i == 0 {
                let nominal_recorder = recorder.lock().unwrap_or_else(|p| p.into_inner()).take();
                match nominal_recorder {
                    Some(r) => run::simulate(sim, &mut Both(&mut reducer, r), watch, u64::MAX),
                    None => run::simulate(sim, &mut reducer, watch, u64::MAX),
                }
            } else {
                run::simulate(sim, &mut reducer, watch, u64::MAX)
            }
            .map_err(diverged)?;
            let reduced = out
                .complete
                .then(|| reducer.finish(i, seed, &out.summaries));
            Ok((reduced, (i == 0).then_some(out)))
        })
        .collect();
    let mut nominal = None;
    let mut done = Vec::with_capacity(runs.len());
    for r in results {
        let (reduced, outcome) = r?;
        if outcome.is_some() {
            nominal = outcome;
        }
        done.extend(reduced);
    }
    Ok((nominal, done))
}

/// The percentile bands of the completed runs (see the module docs) for the satellites
/// `shown` (indices in the mission); `None` with fewer than two runs.
pub fn ensemble(scenario: &Scenario, runs: &[Run], shown: &[usize]) -> Option<Ensemble> {
    if runs.len() < 2 {
        return None;
    }
    let spec = scenario.mission();
    let schedule = scenario.schedule();
    let stride = trace_stride(scenario.samples_per_satellite()) as u64;
    let t_s: Vec<f64> = (0..scenario.samples_per_satellite() as u64)
        .step_by(stride as usize)
        .map(|k| (k * schedule.output_ticks) as f64 * spec.sim.dt_s)
        .collect();
    let n = runs
        .iter()
        .flat_map(|r| &r.satellites)
        .map(|s| s.trace.len())
        .min()
        .unwrap_or(0)
        .min(t_s.len());
    let t_s = t_s[..n].to_vec();
    let bands = |label: String,
                 values: &dyn Fn(usize) -> Vec<f64>,
                 sigma: Option<&dyn Fn(usize) -> f64>| {
        let mut b = Bands {
            label,
            ..Bands::default()
        };
        for k in 0..n {
            let mut v = values(k);
            v.sort_by(f64::total_cmp);
            b.p05.push(nearest_rank(&v, 0.05).unwrap_or(0.0));
            b.p50.push(nearest_rank(&v, 0.5).unwrap_or(0.0));
            b.p95.push(nearest_rank(&v, 0.95).unwrap_or(0.0));
            if let Some(s) = sigma {
                b.reference.push(Z_95 * s(k));
            }
        }
        b
    };
    let pointing = shown
        .iter()
        .map(|&i| {
            bands(
                spec.satellites[i].name.clone(),
                &|k| {
                    runs.iter()
                        .map(|r| f64::from(r.satellites[i].trace[k][0]))
                        .collect()
                },
                None,
            )
        })
        .collect();
    let estimation = if spec.sensors.is_some() {
        ["x", "y", "z"]
            .iter()
            .enumerate()
            .map(|(a, axis)| {
                let all = |k: usize, col: usize| -> Vec<f64> {
                    runs.iter()
                        .flat_map(|r| &r.satellites)
                        .map(|s| f64::from(s.trace[k][col]))
                        .collect()
                };
                let rms = |k: usize| {
                    let v = all(k, 4 + a);
                    (v.iter().map(|s| s * s).sum::<f64>() / v.len().max(1) as f64).sqrt()
                };
                bands(axis.to_string(), &|k| all(k, 1 + a), Some(&rms))
            })
            .collect()
    } else {
        Vec::new()
    };
    Some(Ensemble {
        runs: runs.len(),
        t_s,
        pointing_arcsec: pointing,
        estimation_arcsec: estimation,
    })
}

/// The 95 % point of the standard normal distribution: a zero-mean Gaussian lies within ±Z_95 σ
/// 90 % of the time, so its 5th and 95th percentiles are ∓Z_95 σ.
const Z_95: f64 = 1.644_853_626_951_472_2;

/// The `p`-quantile (0 < p ≤ 1) of the χ² distribution with `k` degrees of freedom by the
/// Wilson–Hilferty approximation, with `z` its standard normal quantile.
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// The 97.5 % point of the standard normal distribution.
const Z_975: f64 = 1.959_963_984_540_054;

/// The nearest-rank `p`-quantile (0 < p ≤ 1) of `sorted` (ascending); `None` if empty.
pub fn nearest_rank(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = (p * sorted.len() as f64).ceil().max(1.0) as usize;
    sorted.get(rank - 1).copied()
}

/// The ensemble statistics of the completed runs (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Statistics {
    /// Mean of the runs' window NEES means; `None` without a window.
    pub anees_attitude: Option<f64>,
    /// A consistent filter's central 95 % interval of [`Statistics::anees_attitude`].
    pub anees_95_interval: Option<[f64; 2]>,
    /// RMS attitude error per body axis over the runs \[arcsec\].
    pub rms_attitude_error_arcsec: Option<[f64; 3]>,
    /// Pointing error p50, p95 and maximum in the pointing window \[arcsec\]; `None` if the
    /// window holds no sample.
    pub pointing_error_arcsec_p50_p95_max: Option<[f64; 3]>,
}

/// The [`Statistics`] of the completed `runs`: statistics that have no data (no sensors, an
/// empty window) are `None`.
pub fn statistics(runs: &[Run]) -> Statistics {
    let windows: Vec<_> = runs
        .iter()
        .flat_map(|r| &r.satellites)
        .filter_map(|s| s.estimation.as_ref().and_then(|e| e.window.as_ref()))
        .collect();
    let n = windows.len();
    let anees = (n > 0).then(|| windows.iter().map(|w| w.nees_mean).sum::<f64>() / n as f64);
    let rms = (n > 0).then(|| {
        let mut acc = [0.0; 3];
        for w in &windows {
            for (a, v) in acc.iter_mut().zip(w.rms_attitude_error_rad.iter()) {
                *a += v * v;
            }
        }
        acc.map(|a| (a / n as f64).sqrt() * ARCSEC_PER_RAD)
    });
    let dof = 3.0 * n as f64;
    let interval = (n > 0).then(|| {
        [
            chi2_quantile(dof, -Z_975) / n as f64,
            chi2_quantile(dof, Z_975) / n as f64,
        ]
    });
    let mut pointing: Vec<f64> = runs
        .iter()
        .flat_map(|r| &r.satellites)
        .flat_map(|s| s.pointing_in_window_arcsec.iter().copied())
        .collect();
    pointing.sort_by(f64::total_cmp);
    let percentiles = match (
        nearest_rank(&pointing, 0.5),
        nearest_rank(&pointing, 0.95),
        pointing.last(),
    ) {
        (Some(a), Some(b), Some(c)) => Some([a, b, *c]),
        _ => None,
    };
    Statistics {
        anees_attitude: anees,
        anees_95_interval: interval,
        rms_attitude_error_arcsec: rms,
        pointing_error_arcsec_p50_p95_max: percentiles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wilson–Hilferty against scipy.stats.chi2.ppf(0.025 | 0.975, 150) = 117.98452, 185.80045.
    #[test]
    fn chi2_quantiles_match_scipy() {
        assert!((chi2_quantile(150.0, -Z_975) - 117.984_515).abs() < 0.01);
        assert!((chi2_quantile(150.0, Z_975) - 185.800_447).abs() < 0.01);
    }

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(nearest_rank(&v, 0.5), Some(50.0));
        assert_eq!(nearest_rank(&v, 0.95), Some(95.0));
        assert_eq!(nearest_rank(&[7.0], 0.95), Some(7.0));
        assert_eq!(nearest_rank(&[], 0.5), None);
    }
}
