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
//! **Interruption.** Every run polls the Ctrl-C flag between steps. Runs cut short are left out
//! of the statistics and of `monte_carlo.csv`; run 0's record is kept as far as it got.
//!
//! **Limits.** Every run holds its series only until it is reduced (to the window's pointing
//! errors and the band traces); the nominal run's record is kept whole.

use crate::batch::DEG_H_PER_RAD_S;
use crate::plots::{Bands, Ensemble};
use crate::run::{self, Outcome, Watch};
use boresight_core::navigation::EstimationSummary;
use boresight_core::scenario::{Mission, Scenario};
use boresight_core::sim::{Sample, SimError, SimRecord};
use boresight_core::units::ARCSEC_PER_RAD;
use rayon::prelude::*;
use serde_json::{Value, json};

/// One satellite of one run, reduced.
#[derive(Clone, Debug, PartialEq)]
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
    /// At every [`trace_stride`]-th sample: pointing error \[arcsec\], then the attitude
    /// estimation error and the filter's σ about body x, y, z \[arcsec\] (for the bands; single
    /// precision is ample for a plot).
    pub trace: Vec<[f32; 7]>,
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

/// One run, reduced.
#[derive(Clone, Debug, PartialEq)]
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

/// The start of the statistics window of the pointing percentiles \[s\].
pub fn pointing_window_start_s(spec: &Mission) -> f64 {
    spec.sim.estimation_window_start_s.max(spec.maneuver_s)
}

fn reduce(run: usize, seed: u64, spec: &Mission, record: &SimRecord) -> Run {
    let start = pointing_window_start_s(spec);
    Run {
        run,
        seed,
        satellites: record
            .summaries
            .iter()
            .zip(&record.series)
            .map(|(s, series)| RunSatellite {
                name: s.name.clone(),
                estimation: s.estimation.clone(),
                final_pointing_error_arcsec: s.final_pointing_error_arcsec,
                final_position_error_m: s.final_position_error_m,
                pointing_in_window_arcsec: series
                    .iter()
                    .filter(|x| x.t_s >= start)
                    .map(|x| x.pointing_error_arcsec)
                    .collect(),
                trace: series
                    .iter()
                    .step_by(trace_stride(series.len()))
                    .map(trace_point)
                    .collect(),
            })
            .collect(),
    }
}

/// The outcome of an ensemble.
pub struct Ensembled {
    /// Run 0's outcome (cut short if interrupted).
    pub nominal: Outcome,
    /// Every run that reached its end, reduced, in run order.
    pub runs: Vec<Run>,
    /// How many runs were asked for.
    pub requested: usize,
}

/// Runs `runs ≥ 1` seeds of the checked, planned `nominal` scenario in parallel (each a clone
/// with its own seed), telling `watch` how far they got and stopping when it says so. Returns
/// run 0's outcome and every completed run reduced, in run order.
pub fn run(
    nominal: &Scenario,
    runs: usize,
    watch: &(impl Watch + Sync),
) -> Result<Ensembled, MonteCarloError> {
    type One = Result<(Option<Run>, Option<Outcome>), MonteCarloError>;
    let results: Vec<One> = (0..runs)
        .into_par_iter()
        .map(|i| {
            let seed = nominal.mission().sim.seed.wrapping_add(i as u64);
            let scenario = nominal.with_seed(seed);
            let out =
                run::simulate(&scenario, watch).map_err(|source| MonteCarloError::Diverged {
                    run: i,
                    seed,
                    source,
                })?;
            let reduced = out
                .complete
                .then(|| reduce(i, seed, scenario.mission(), &out.record));
            Ok((reduced, (i == 0).then_some(out)))
        })
        .collect();
    let mut nominal = None;
    let mut done = Vec::with_capacity(runs);
    for r in results {
        let (reduced, outcome) = r?;
        if outcome.is_some() {
            nominal = outcome;
        }
        done.extend(reduced);
    }
    // Run 0 always exists (runs ≥ 1) and keeps its record.
    let nominal = nominal.unwrap_or(Outcome {
        record: SimRecord {
            series: Vec::new(),
            thrusts: Vec::new(),
            summaries: Vec::new(),
        },
        complete: false,
        simulated_s: 0.0,
    });
    Ok(Ensembled {
        nominal,
        runs: done,
        requested: runs,
    })
}

/// The percentile bands of the completed runs (see the module docs); `None` with fewer than
/// two runs. `t_s` are the nominal run's sample times.
pub fn ensemble(spec: &Mission, nominal: &SimRecord, runs: &[Run]) -> Option<Ensemble> {
    if runs.len() < 2 {
        return None;
    }
    let series = nominal.series.first()?;
    let t_s: Vec<f64> = series
        .iter()
        .step_by(trace_stride(series.len()))
        .map(|x| x.t_s)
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
    let pointing = spec
        .satellites
        .iter()
        .enumerate()
        .map(|(i, sat)| {
            bands(
                sat.name.clone(),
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

fn nearest_rank(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let rank = (p * sorted.len() as f64).ceil().max(1.0) as usize;
    sorted.get(rank - 1).copied()
}

/// The `monte_carlo` object of summary.json (see the module docs); statistics that have no
/// data (no sensors, an empty window) are null.
pub fn summary_json(spec: &Mission, runs: &[Run]) -> Value {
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
    json!({
        "runs": runs.len(),
        "seeds": [runs.first().map(|r| r.seed), runs.last().map(|r| r.seed)],
        "anees_attitude": anees,
        "anees_95_interval": interval,
        "rms_attitude_error_arcsec": rms,
        "pointing_error_arcsec_p50_p95_max": percentiles,
        "pointing_window_start_s": pointing_window_start_s(spec),
        "runs_file": "monte_carlo.csv",
    })
}

/// The header of `monte_carlo.csv`: one row per run and satellite.
pub const CSV_HEADER: &str = "run,seed,satellite,nees_mean,rms_att_err_x_arcsec,rms_att_err_y_arcsec,rms_att_err_z_arcsec,mean_3sigma_x_arcsec,mean_3sigma_y_arcsec,mean_3sigma_z_arcsec,rms_bias_err_x_deg_h,rms_bias_err_y_deg_h,rms_bias_err_z_deg_h,rejected_measurements,final_pointing_error_arcsec,max_pointing_error_arcsec,final_position_error_m";

/// `monte_carlo.csv`. Estimation columns are empty for a satellite without sensors or an
/// empty window; `max_pointing_error_arcsec` is over the pointing window (empty if it holds no
/// sample).
pub fn csv(runs: &[Run]) -> String {
    use std::fmt::Write as _;
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for r in runs {
        for s in &r.satellites {
            let _ = write!(out, "{},{},{}", r.run, r.seed, csv_field(&s.name));
            let window = s.estimation.as_ref().and_then(|e| e.window.as_ref());
            let mut cells: Vec<String> = Vec::with_capacity(14);
            match window {
                Some(w) => {
                    cells.push(format!("{:?}", w.nees_mean));
                    for v in w.rms_attitude_error_rad.iter() {
                        cells.push(format!("{:?}", v * ARCSEC_PER_RAD));
                    }
                    for v in w.mean_3sigma_rad.iter() {
                        cells.push(format!("{:?}", v * ARCSEC_PER_RAD));
                    }
                    for v in w.rms_bias_error_rad_s.iter() {
                        cells.push(format!("{:?}", v * DEG_H_PER_RAD_S));
                    }
                }
                None => cells.extend(std::iter::repeat_n(String::new(), 10)),
            }
            cells.push(
                s.estimation
                    .as_ref()
                    .map_or_else(String::new, |e| e.rejected_measurements.to_string()),
            );
            cells.push(format!("{:?}", s.final_pointing_error_arcsec));
            cells.push(
                s.pointing_in_window_arcsec
                    .iter()
                    .copied()
                    .reduce(f64::max)
                    .map_or_else(String::new, |m| format!("{m:?}")),
            );
            cells.push(format!("{:?}", s.final_position_error_m));
            for c in cells {
                out.push(',');
                out.push_str(&c);
            }
            out.push('\n');
        }
    }
    out
}

/// A satellite name as one CSV field (quoted if it holds a comma, quote or line break).
fn csv_field(name: &str) -> String {
    if name.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", name.replace('"', "\"\""))
    } else {
        name.to_string()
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

    #[test]
    fn names_are_quoted_only_when_needed() {
        assert_eq!(csv_field("A"), "A");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
