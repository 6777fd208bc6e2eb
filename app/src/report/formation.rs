//! The formation at each output instant, for formations of more than
//! [`boresight_core::scenario::PerSatellite::AUTO_ALL_UP_TO`] satellites: the median, 95th
//! percentile (nearest rank) and maximum over the satellites of the pointing and position
//! errors, and the formation's total Δv. They go to `DIR/formation_timeseries.csv`, one row
//! per instant as the run goes, and to the formation figures ([`crate::plots`]).
//!
//! **Columns** ([`COLUMNS`]): `t_s` \[s\]; `pointing_error_arcsec_p50`, `_p95`, `_max`
//! \[arcsec\] (the angle between each true boresight and its line of sight to the target);
//! `position_error_m_p50`, `_p95`, `_max` \[m\] (each distance from guidance's desired
//! position); `delta_v_total_m_s` [m/s], the sum over the satellites of the Δv spent from
//! t = 0 (summed in mission order). Numbers are written in their shortest round-trip form.
//!
//! **Limits.** A percentile of a formation is a statistic of that instant: the satellite at the
//! 95th percentile changes from one row to the next.

use crate::monte_carlo::nearest_rank;
use boresight_core::sim::Recorded;
use serde::Serialize;

/// The file name.
pub const FILE: &str = "formation_timeseries.csv";

/// The columns, in file order.
pub const COLUMNS: [&str; 8] = [
    "t_s",
    "pointing_error_arcsec_p50",
    "pointing_error_arcsec_p95",
    "pointing_error_arcsec_max",
    "position_error_m_p50",
    "position_error_m_p95",
    "position_error_m_max",
    "delta_v_total_m_s",
];

/// Reduces one instant's samples to a row of [`COLUMNS`], reusing its buffers.
#[derive(Clone, Debug, Default)]
pub struct FormationRow {
    pointing: Vec<f64>,
    position: Vec<f64>,
}

impl FormationRow {
    /// The row of one instant (every satellite's sample at it).
    pub fn of(&mut self, samples: &[Recorded<'_>]) -> [f64; 8] {
        self.pointing.clear();
        self.position.clear();
        let mut delta_v = 0.0;
        for r in samples {
            self.pointing.push(r.sample.pointing_error_arcsec);
            self.position.push(r.sample.position_error_m);
            delta_v += r.sample.delta_v_m_s;
        }
        let t = samples.first().map_or(0.0, |r| r.sample.t_s);
        let [a, b, c] = p50_p95_max(&mut self.pointing);
        let [d, e, f] = p50_p95_max(&mut self.position);
        [t, a, b, c, d, e, f, delta_v]
    }
}

/// The median, 95th percentile (nearest rank) and maximum of `v` (sorted in place); zeros for
/// none.
pub fn p50_p95_max(v: &mut [f64]) -> [f64; 3] {
    v.sort_by(f64::total_cmp);
    [
        nearest_rank(v, 0.5).unwrap_or(0.0),
        nearest_rank(v, 0.95).unwrap_or(0.0),
        v.last().copied().unwrap_or(0.0),
    ]
}

/// Nearest-rank p50 and p95 and the maximum of a set of values.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Percentiles {
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Maximum.
    pub max: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_are_nearest_rank() {
        // The truth: nearest rank by hand. Of 1..=20, the median is the 10th value, the 95th
        // percentile the 19th.
        let mut v: Vec<f64> = (1..=20).rev().map(f64::from).collect();
        assert_eq!(p50_p95_max(&mut v), [10.0, 19.0, 20.0]);
        assert_eq!(p50_p95_max(&mut []), [0.0, 0.0, 0.0]);
        assert_eq!(
            COLUMNS.join(","),
            "t_s,pointing_error_arcsec_p50,pointing_error_arcsec_p95,pointing_error_arcsec_max,position_error_m_p50,position_error_m_p95,position_error_m_max,delta_v_total_m_s"
        );
    }
}
