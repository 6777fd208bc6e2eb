//! The pointing budget as the application shows it: `plan --json`'s `budget` object per
//! satellite, what a run (or a Monte Carlo ensemble) achieved over the same windows, and the
//! check of one against the other (report.md's budget table, summary.json's `budget_check`).
//!
//! **Windows.** Knowledge RMS over the estimation window (`sim.estimation_window_start_s` to
//! the end, every filter epoch, as the run's estimation statistics); AKE, APE, RPE and the miss
//! at the target over the pointing window (`max(sim.estimation_window_start_s, maneuver_s)` to
//! the end, every recorded sample, as the Monte Carlo percentiles), each achieved figure the
//! nearest-rank 95th percentile of the samples (pooled over the runs of an ensemble).
//!
//! **Units.** Angles in arcsec, the miss in metres.
//!
//! **The check.** A row whose predicted figure differs from the achieved one (the ensemble's
//! when there is one, else the run's) by more than [`TOLERANCE`] of the achieved is flagged.

use crate::monte_carlo::{BudgetValues, Run, nearest_rank};
use boresight_core::budget::{FormationBudget, SatelliteBudget};
use boresight_core::sim::SatelliteSummary;
use boresight_core::units::ARCSEC_PER_RAD;
use serde::{Deserialize, Serialize};

/// The relative disagreement above which a row is flagged.
pub const TOLERANCE: f64 = 0.2;

/// A satellite's `budget` object in `plan --json`. Field names are an interface: keep them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BudgetJson {
    /// RMS of the estimation error per body axis over the estimation window \[arcsec\].
    pub knowledge_rms_arcsec: [f64; 3],
    /// Absolute knowledge error across the boresight, 95 % \[arcsec\]; null when no sample
    /// is in the pointing window (a ground target never above its mask).
    pub ake95_arcsec: Option<f64>,
    /// Absolute performance error across the boresight, 95 % \[arcsec\]; null without
    /// attitude control on the estimate.
    pub ape95_arcsec: Option<f64>,
    /// Relative performance error over `budget.window_s`, 95 % \[arcsec\].
    pub rpe95_arcsec: Option<f64>,
    /// The boresight's miss distance in the target plane, 95 % \[m\]; null for a star.
    pub miss_at_target_m95: Option<f64>,
    /// The filter's own mean 1σ per body axis over the estimation window \[arcsec\].
    pub filter_sigma_arcsec: [f64; 3],
    /// The mean estimation error per body axis (the sensors' faults as a bias) \[arcsec\].
    pub knowledge_mean_arcsec: [f64; 3],
    /// The geometry term (position error across the line of sight over the range) \[arcsec\].
    pub geometry_arcsec: f64,
    /// Star-tracker readings predicted lost to Sun or Earth exclusion.
    pub excluded_readings: u64,
    /// Readings the filter would likely reject (expected innovation χ² above its gate), which
    /// the linear analysis does not model: non-zero means the budget is optimistic.
    pub readings_beyond_gate: u64,
}

fn arcsec3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    (v * ARCSEC_PER_RAD).into()
}

impl BudgetJson {
    /// The JSON of `b`.
    pub fn of(b: &SatelliteBudget) -> BudgetJson {
        BudgetJson {
            knowledge_rms_arcsec: arcsec3(&b.knowledge_rms_rad),
            ake95_arcsec: b.ake95_rad.map(|v| v * ARCSEC_PER_RAD),
            ape95_arcsec: b.ape95_rad.map(|v| v * ARCSEC_PER_RAD),
            rpe95_arcsec: b.rpe95_rad.map(|v| v * ARCSEC_PER_RAD),
            miss_at_target_m95: b.miss_at_target_m95,
            filter_sigma_arcsec: arcsec3(&b.filter_sigma_rad),
            knowledge_mean_arcsec: arcsec3(&b.knowledge_mean_rad),
            geometry_arcsec: b.geometry_rad * ARCSEC_PER_RAD,
            excluded_readings: b.excluded_readings,
            readings_beyond_gate: b.readings_beyond_gate,
        }
    }
}

/// The formation's line of `plan --json`: the worst over the satellites.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FormationBudgetJson {
    /// The largest `miss_at_target_m95` \[m\].
    pub worst_miss_at_target_m95: Option<f64>,
    /// The largest `ape95_arcsec` \[arcsec\].
    pub worst_ape95_arcsec: Option<f64>,
    /// A ground target never above its mask in the run: the budget has no pointing figures.
    pub target_never_visible: bool,
}

impl FormationBudgetJson {
    /// The JSON of `b`.
    pub fn of(b: &FormationBudget) -> FormationBudgetJson {
        FormationBudgetJson {
            worst_miss_at_target_m95: b.worst_miss_at_target_m95,
            worst_ape95_arcsec: b.worst_ape95_rad.map(|v| v * ARCSEC_PER_RAD),
            target_never_visible: b.target_never_visible,
        }
    }
}

/// The warning when the budget leaves its own domain: `n` readings the filter would likely
/// reject; `None` for none.
pub fn gate_warning(n: u64) -> Option<String> {
    (n > 0).then(|| {
        format!(
            "the budget expects the filter to reject {n} star-tracker readings (their expected innovation χ² is above the gate): it assumes every reading is used, so it is optimistic here"
        )
    })
}

/// What was achieved by one satellite: the run's figures, with the same windows as the budget.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Achieved {
    /// RMS estimation error per body axis \[arcsec\].
    pub knowledge_rms_arcsec: Option<[f64; 3]>,
    /// The filter's own mean 1σ per body axis \[arcsec\].
    pub filter_sigma_arcsec: Option<[f64; 3]>,
    /// 95th percentiles \[arcsec, m\].
    pub ake95: Option<f64>,
    /// APE 95 %.
    pub ape95: Option<f64>,
    /// RPE 95 %.
    pub rpe95: Option<f64>,
    /// Miss at the target 95 % \[m\].
    pub miss95: Option<f64>,
}

/// The level of the achieved figures.
const LEVEL: f64 = 0.95;

fn p95(mut v: Vec<f64>) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    nearest_rank(&v, LEVEL)
}

/// The nearest-rank 95th percentile of a series of at most `most` values, taken as they come in
/// bounded memory: the same value, bit for bit, as sorting them all ([`nearest_rank`]).
///
/// **What is kept.** Of n values sorted ascending the percentile is the one at rank
/// `r(n) = ⌈0.95 n⌉`, the `k(n) = n − r(n) + 1`-th largest. `k` never falls as n grows (r grows by
/// 0 or 1 per value), so the `k(most)` largest values seen (a min-heap, by `f64::total_cmp` as the
/// sort) hold, for any n ≤ most, the `k(n)` largest: the `k(n)`-th largest of them is the
/// percentile. Memory: `k(most) ≈ most / 20 + 1` values, a twentieth of keeping them all.
#[derive(Clone, Debug)]
pub struct Tail {
    most: usize,
    seen: usize,
    largest: std::collections::BinaryHeap<std::cmp::Reverse<Ordered>>,
    keep: usize,
}

/// An `f64` ordered by `total_cmp`.
#[derive(Clone, Copy, Debug)]
struct Ordered(f64);

impl PartialEq for Ordered {
    fn eq(&self, o: &Self) -> bool {
        self.0.total_cmp(&o.0).is_eq()
    }
}
impl Eq for Ordered {}
impl PartialOrd for Ordered {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Ordered {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// `k(n)` of [`Tail`]: how many of n values are at or above the nearest-rank percentile.
fn from_top(n: usize) -> usize {
    let rank = (LEVEL * n as f64).ceil().max(1.0) as usize;
    n + 1 - rank.min(n.max(1))
}

impl Tail {
    /// Empty, for at most `most` values.
    pub fn new(most: usize) -> Tail {
        let keep = from_top(most);
        Tail {
            most,
            seen: 0,
            largest: std::collections::BinaryHeap::with_capacity(keep + 1),
            keep,
        }
    }

    /// The next value.
    pub fn push(&mut self, v: f64) {
        debug_assert!(self.seen < self.most, "more than {} values", self.most);
        self.seen += 1;
        let v = std::cmp::Reverse(Ordered(v));
        if self.largest.len() < self.keep {
            self.largest.push(v);
        } else if let Some(mut low) = self.largest.peek_mut()
            && v < *low
        {
            // Larger than the smallest kept: it takes its place.
            *low = v;
        }
    }

    /// Whether no value came.
    pub fn is_empty(&self) -> bool {
        self.seen == 0
    }

    /// The nearest-rank 95th percentile of the values so far; `None` for none.
    pub fn value(&self) -> Option<f64> {
        if self.seen == 0 {
            return None;
        }
        let mut top: Vec<f64> = self.largest.iter().map(|v| v.0.0).collect();
        top.sort_by(|a, b| b.total_cmp(a));
        top.get(from_top(self.seen) - 1).copied()
    }
}

/// One satellite's samples in the pointing window, reduced as a run goes (see [`Tail`]): the
/// pointing error and the budget's other indices.
#[derive(Clone, Debug)]
pub struct RunWindow {
    /// The pointing error \[arcsec\] (the APE).
    pub pointing: Tail,
    /// |δθ| across the boresight \[arcsec\].
    pub ake: Tail,
    /// The RPE \[arcsec\].
    pub rpe: Tail,
    /// The miss at the target \[m\].
    pub miss: Tail,
}

impl RunWindow {
    /// Empty, for a run that records at most `most` samples.
    pub fn new(most: usize) -> RunWindow {
        RunWindow {
            pointing: Tail::new(most),
            ake: Tail::new(most),
            rpe: Tail::new(most),
            miss: Tail::new(most),
        }
    }

    /// Adds `x`, a sample inside the pointing window.
    pub fn record(&mut self, x: &boresight_core::sim::Sample) {
        let v = BudgetValues::of(x);
        self.pointing.push(x.pointing_error_arcsec);
        self.ake.push(v.ake_arcsec);
        if let Some(r) = v.rpe_arcsec {
            self.rpe.push(r);
        }
        if let Some(m) = v.miss_m {
            self.miss.push(m);
        }
    }
}

impl Achieved {
    /// One run's: its summary `s` and its window's samples, reduced as they came.
    pub fn of_run(s: &SatelliteSummary, w: &RunWindow) -> Achieved {
        let window = s.estimation.as_ref().and_then(|e| e.window.as_ref());
        Achieved {
            knowledge_rms_arcsec: window.map(|w| arcsec3(&w.rms_attitude_error_rad)),
            filter_sigma_arcsec: window.map(|w| arcsec3(&(w.mean_3sigma_rad / 3.0))),
            ake95: w.ake.value(),
            ape95: w.pointing.value(),
            rpe95: w.rpe.value(),
            miss95: w.miss.value(),
        }
    }

    /// Satellite `i`'s over the completed `runs`: the RMS over the runs, percentiles of the
    /// pooled samples; `None` with fewer than two runs.
    pub fn of_ensemble(runs: &[Run], i: usize) -> Option<Achieved> {
        if runs.len() < 2 {
            return None;
        }
        let sats: Vec<_> = runs.iter().map(|r| &r.satellites[i]).collect();
        let windows: Vec<_> = sats
            .iter()
            .filter_map(|s| s.estimation.as_ref().and_then(|e| e.window.as_ref()))
            .collect();
        let mean3 = |f: &dyn Fn(usize, &&boresight_core::navigation::EstimationStats) -> f64| {
            (!windows.is_empty()).then(|| {
                std::array::from_fn(|a| {
                    windows.iter().map(|w| f(a, w)).sum::<f64>() / windows.len() as f64
                })
            })
        };
        let ms: Option<[f64; 3]> =
            mean3(&|a, w| (w.rms_attitude_error_rad[a] * ARCSEC_PER_RAD).powi(2));
        let pooled = |f: &dyn Fn(&crate::monte_carlo::RunSatellite) -> &Vec<f64>| {
            p95(sats.iter().flat_map(|s| f(s).iter().copied()).collect())
        };
        Some(Achieved {
            knowledge_rms_arcsec: ms.map(|m| m.map(f64::sqrt)),
            filter_sigma_arcsec: mean3(&|a, w| w.mean_3sigma_rad[a] / 3.0 * ARCSEC_PER_RAD),
            ake95: pooled(&|s| &s.budget.ake_arcsec),
            ape95: pooled(&|s| &s.pointing_in_window_arcsec),
            rpe95: pooled(&|s| &s.budget.rpe_arcsec),
            miss95: pooled(&|s| &s.budget.miss_m),
        })
    }
}

/// The rows of the check, in the order of the report's table, with their units: the true
/// error's RMS, the filter's own mean 1σ (both per body axis), and the 95 % indices.
const INDICES: [(&str, &str); 10] = [
    ("knowledge_rms_x", "arcsec"),
    ("knowledge_rms_y", "arcsec"),
    ("knowledge_rms_z", "arcsec"),
    ("filter_sigma_x", "arcsec"),
    ("filter_sigma_y", "arcsec"),
    ("filter_sigma_z", "arcsec"),
    ("ake95", "arcsec"),
    ("ape95", "arcsec"),
    ("rpe95", "arcsec"),
    ("miss_at_target95", "m"),
];

/// The budget's figure of the row `index`.
fn predicted(b: &BudgetJson, index: &str) -> Option<f64> {
    match index {
        "knowledge_rms_x" => Some(b.knowledge_rms_arcsec[0]),
        "knowledge_rms_y" => Some(b.knowledge_rms_arcsec[1]),
        "knowledge_rms_z" => Some(b.knowledge_rms_arcsec[2]),
        "filter_sigma_x" => Some(b.filter_sigma_arcsec[0]),
        "filter_sigma_y" => Some(b.filter_sigma_arcsec[1]),
        "filter_sigma_z" => Some(b.filter_sigma_arcsec[2]),
        "ake95" => b.ake95_arcsec,
        "ape95" => b.ape95_arcsec,
        "rpe95" => b.rpe95_arcsec,
        "miss_at_target95" => b.miss_at_target_m95,
        _ => None,
    }
}

/// The achieved figure of the row `index`.
fn achieved(a: &Achieved, index: &str) -> Option<f64> {
    match index {
        "knowledge_rms_x" => a.knowledge_rms_arcsec.map(|v| v[0]),
        "knowledge_rms_y" => a.knowledge_rms_arcsec.map(|v| v[1]),
        "knowledge_rms_z" => a.knowledge_rms_arcsec.map(|v| v[2]),
        "filter_sigma_x" => a.filter_sigma_arcsec.map(|v| v[0]),
        "filter_sigma_y" => a.filter_sigma_arcsec.map(|v| v[1]),
        "filter_sigma_z" => a.filter_sigma_arcsec.map(|v| v[2]),
        "ake95" => a.ake95,
        "ape95" => a.ape95,
        "rpe95" => a.rpe95,
        "miss_at_target95" => a.miss95,
        _ => None,
    }
}

/// One row of the check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckRow {
    /// What is compared: `knowledge_rms_x|y|z` (the true error), `filter_sigma_x|y|z` (the
    /// filter's own mean 1σ), `ake95`, `ape95`, `rpe95`, `miss_at_target95`.
    pub index: String,
    /// `arcsec` or `m`.
    pub unit: String,
    /// The budget's figure.
    pub predicted: f64,
    /// The run's.
    pub run: Option<f64>,
    /// The ensemble's, with `--monte-carlo`.
    pub ensemble: Option<f64>,
    /// (predicted − achieved) / achieved, against the ensemble when there is one.
    pub relative_difference: Option<f64>,
    /// Whether |relative_difference| > [`TOLERANCE`].
    pub flagged: bool,
}

impl CheckRow {
    /// The difference and the flag, from the figures.
    fn settle(&mut self) {
        self.relative_difference = self
            .ensemble
            .or(self.run)
            .filter(|a| *a > 0.0)
            .map(|a| (self.predicted - a) / a);
        self.flagged = self
            .relative_difference
            .is_some_and(|d| d.abs() > TOLERANCE);
    }
}

/// One satellite's check (summary.json's `budget_check` entries).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SatelliteCheck {
    /// Satellite name.
    pub satellite: String,
    /// The rows, in the order of the report's table.
    pub rows: Vec<CheckRow>,
    /// Whether the filter's own σ is below the achieved error by more than [`TOLERANCE`] on
    /// some axis (its P is optimistic: the truth has faults it does not model).
    pub filter_optimistic: bool,
    /// The readings the budget expects the filter to reject (see [`BudgetJson`]).
    pub readings_beyond_gate: u64,
}

impl SatelliteCheck {
    /// Satellite `name`'s budget `b` against `run` and, with `--monte-carlo`, `ensemble`.
    pub fn new(
        name: &str,
        b: &SatelliteBudget,
        run: &Achieved,
        ensemble: Option<&Achieved>,
    ) -> SatelliteCheck {
        let p = BudgetJson::of(b);
        let rows = INDICES
            .iter()
            .filter_map(|&(index, unit)| {
                let mut row = CheckRow {
                    index: index.to_string(),
                    unit: unit.to_string(),
                    predicted: predicted(&p, index)?,
                    run: achieved(run, index),
                    ensemble: ensemble.and_then(|e| achieved(e, index)),
                    relative_difference: None,
                    flagged: false,
                };
                row.settle();
                Some(row)
            })
            .collect();
        let mut check = SatelliteCheck {
            satellite: name.to_string(),
            rows,
            filter_optimistic: false,
            readings_beyond_gate: b.readings_beyond_gate,
        };
        check.settle();
        check
    }

    /// Fills in the ensemble's figures (a merge of shards, whose run 0 was checked alone).
    pub fn add_ensemble(&mut self, ensemble: &Achieved) {
        for row in &mut self.rows {
            row.ensemble = achieved(ensemble, &row.index);
            row.settle();
        }
        self.settle();
    }

    fn settle(&mut self) {
        let value = |index: String| {
            self.rows
                .iter()
                .find(|r| r.index == index)
                .and_then(|r| r.ensemble.or(r.run))
        };
        self.filter_optimistic = ["x", "y", "z"].iter().any(|a| {
            match (
                value(format!("filter_sigma_{a}")),
                value(format!("knowledge_rms_{a}")),
            ) {
                (Some(s), Some(k)) => s < (1.0 - TOLERANCE) * k,
                _ => false,
            }
        });
    }
}

/// The check of each budgeted satellite (`budgets[j] = (index in the mission, budget)`):
/// against the run's `achieved` (by index; empty when the run kept no samples) and the
/// ensemble of `runs`.
pub fn checks(
    budgets: &[(usize, SatelliteBudget)],
    summaries: &[SatelliteSummary],
    achieved: &[Achieved],
    runs: Option<&[Run]>,
) -> Vec<SatelliteCheck> {
    let none = Achieved::default();
    budgets
        .iter()
        .map(|(i, b)| {
            let ensemble = runs.and_then(|r| Achieved::of_ensemble(r, *i));
            let run = achieved.get(*i).unwrap_or(&none);
            SatelliteCheck::new(&summaries[*i].name, b, run, ensemble.as_ref())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The truth: sorting every value ([`p95`]). Series of 0 to 2000 values with many ties,
    /// signed zeros and a NaN, taken in bounded memory with `most` at the count and above it:
    /// the same value bit for bit, from at most a twentieth of them plus one.
    #[test]
    fn a_tail_is_the_percentile_of_every_value() {
        let mut x: u64 = 7;
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 33) as f64 / (1u64 << 31) as f64
        };
        let all: Vec<f64> = (0..2000)
            .map(|k| match k % 97 {
                0 => -0.0,
                1 => 0.0,
                2 if k == 2 => f64::NAN,
                3..=20 => (next() * 8.0).floor(),
                _ => next() * 10.0 - 2.0,
            })
            .collect();
        for n in (0..=2000)
            .step_by(13)
            .chain([1, 2, 19, 20, 21, 39, 40, 41, 1999])
        {
            for most in [n, n + 1, 2 * n + 57] {
                let mut tail = Tail::new(most);
                for v in &all[..n] {
                    tail.push(*v);
                }
                let truth = p95(all[..n].to_vec());
                assert_eq!(
                    tail.value().map(f64::to_bits),
                    truth.map(f64::to_bits),
                    "{n} of {most}"
                );
                assert!(tail.largest.len() <= most / 20 + 2, "{n} of {most}");
            }
        }
    }
}
