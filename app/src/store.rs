//! Bounded stores of time series for the plots: a report keeps what a figure can show, not every
//! sample of the run, so its memory is bounded by the formation whatever the duration.
//!
//! A [`Store`] takes rows of `width` numbers (column 0 the time \[s\]) in time order, knowing
//! how many will come (`expected`):
//! * up to [`RAW_ROWS`] expected rows, it keeps every row: a figure drawn from it is the figure
//!   of every sample;
//! * beyond, it keeps the first [`HEAD_ROWS`] rows whole (the manoeuvre and the zoomed panels
//!   stay in full detail) and splits the rest, by row index, into [`BUCKETS`] buckets, about one
//!   per pixel column of a figure. Of each bucket it keeps the first and the last row and, at
//!   the bucket's middle time, a row of every column's minimum and one of every column's
//!   maximum (min/max per pixel column). A line through the kept rows reaches every bucket's
//!   extremes of every column: a spike is never lost.
//!
//! The rows of minima and maxima are not states the run passed through (their columns come from
//! different instants): [`Store::rows`] marks them, and what must be a state (a flown path)
//! reads only the others.
//!
//! Memory: at most `HEAD_ROWS + 4·BUCKETS` rows, whatever the duration.
//! [`SampleStore`] is one satellite's store: its [`Sample`]s and its thrusts, as rows.
//!
//! **Limits.** A NaN is not a minimum or maximum (`f64::min` and `f64::max` skip it); it stays
//! in the first or last row of its bucket. Rows past `expected` go to the last bucket.

use boresight_core::attitude::Quat;
use boresight_core::planner::Aim;
use boresight_core::sim::{Sample, ThrustSeries};
use nalgebra::Vector3;

/// Up to this many expected rows, every row is kept.
pub const RAW_ROWS: usize = 4096;
/// Rows kept whole at the start of a longer series.
pub const HEAD_ROWS: usize = 2048;
/// Buckets the rest of a longer series is split into.
pub const BUCKETS: usize = 1024;

/// The bucket being filled: its index, rows seen, and its first, last, minimum and maximum rows.
#[derive(Clone, Debug)]
struct Bucket {
    index: usize,
    count: usize,
    first: Vec<f64>,
    last: Vec<f64>,
    lowest: Vec<f64>,
    highest: Vec<f64>,
}

/// A bounded store of rows of `width` numbers (see the module docs).
#[derive(Clone, Debug)]
pub struct Store {
    width: usize,
    expected: usize,
    /// Rows pushed so far.
    pushed: usize,
    /// The rows kept, flat, in time order, and whether each is a state the run passed through.
    kept: Vec<f64>,
    real: Vec<bool>,
    bucket: Option<Bucket>,
}

impl Store {
    /// An empty store of rows of `width` numbers, `expected` of them.
    pub fn new(width: usize, expected: usize) -> Store {
        Store {
            width,
            expected,
            pushed: 0,
            kept: Vec::with_capacity(width * expected.min(RAW_ROWS)),
            real: Vec::with_capacity(expected.min(RAW_ROWS)),
            bucket: None,
        }
    }

    /// The bucket of row `k`, or `None` when it is kept whole.
    fn bucket_of(&self, k: usize) -> Option<usize> {
        if self.expected <= RAW_ROWS || k < HEAD_ROWS {
            None
        } else {
            let rest = (self.expected - HEAD_ROWS).max(1);
            Some(((k - HEAD_ROWS) * BUCKETS / rest).min(BUCKETS - 1))
        }
    }

    /// Adds the next row (`width` numbers, time first).
    pub fn push(&mut self, row: &[f64]) {
        debug_assert_eq!(row.len(), self.width);
        let index = self.bucket_of(self.pushed);
        self.pushed += 1;
        let Some(index) = index else {
            self.keep(row, true);
            return;
        };
        if self.bucket.as_ref().is_some_and(|b| b.index != index) {
            self.close_bucket();
        }
        match &mut self.bucket {
            Some(b) => {
                b.count += 1;
                b.last.copy_from_slice(row);
                for ((lo, hi), v) in b.lowest.iter_mut().zip(&mut b.highest).zip(row) {
                    *lo = lo.min(*v);
                    *hi = hi.max(*v);
                }
            }
            None => {
                self.bucket = Some(Bucket {
                    index,
                    count: 1,
                    first: row.to_vec(),
                    last: row.to_vec(),
                    lowest: row.to_vec(),
                    highest: row.to_vec(),
                })
            }
        }
    }

    fn keep(&mut self, row: &[f64], real: bool) {
        self.kept.extend_from_slice(row);
        self.real.push(real);
    }

    /// The rows a bucket leaves: its first; with three rows or more, its minima and maxima at
    /// its middle time; with two or more, its last.
    fn bucket_rows(b: &Bucket) -> Vec<(Vec<f64>, bool)> {
        let mut out = vec![(b.first.clone(), true)];
        if b.count >= 3 {
            let mid = 0.5 * (b.first[0] + b.last[0]);
            for extreme in [&b.lowest, &b.highest] {
                let mut r = extreme.clone();
                r[0] = mid;
                out.push((r, false));
            }
        }
        if b.count >= 2 {
            out.push((b.last.clone(), true));
        }
        out
    }

    /// Moves the current bucket's rows to the kept rows.
    fn close_bucket(&mut self) {
        if let Some(b) = self.bucket.take() {
            for (r, real) in Self::bucket_rows(&b) {
                self.keep(&r, real);
            }
        }
    }

    /// The rows kept, in time order (the open bucket's included), each with whether it is a
    /// state the run passed through (`false`: a row of a bucket's minima or maxima).
    pub fn rows(&self) -> Vec<(Vec<f64>, bool)> {
        let mut out: Vec<(Vec<f64>, bool)> = self
            .kept
            .chunks_exact(self.width)
            .zip(&self.real)
            .map(|(r, real)| (r.to_vec(), *real))
            .collect();
        if let Some(b) = &self.bucket {
            out.extend(Self::bucket_rows(b));
        }
        out
    }
}

/// Numbers per sample in a [`SampleStore`] row, before the thrusts.
const SAMPLE_WIDTH: usize = 56;

/// One satellite's bounded store: its samples and the thrust of each of its thrusters.
#[derive(Clone, Debug)]
pub struct SampleStore {
    thrusters: usize,
    store: Store,
    row: Vec<f64>,
}

impl SampleStore {
    /// An empty store for a satellite with `thrusters` thrusters and `expected` samples.
    pub fn new(thrusters: usize, expected: usize) -> SampleStore {
        SampleStore {
            thrusters,
            store: Store::new(SAMPLE_WIDTH + thrusters, expected),
            row: Vec::with_capacity(SAMPLE_WIDTH + thrusters),
        }
    }

    /// Adds a sample and its thrusts \[N\].
    pub fn push(&mut self, s: &Sample, thrusts_n: &[f64]) {
        self.row.clear();
        self.row.push(s.t_s);
        for v in [
            &s.r_h_m,
            &s.v_h_m_s,
            &s.omega_bn_b,
            &s.force_cmd_h_n,
            &s.torque_b_nm,
            &s.force_cmd_b_n,
            &s.torque_cmd_b_nm,
            &s.est_err_b_rad,
            &s.sigma_b_rad,
            &s.bias_err_b_rad_s,
        ] {
            self.row.extend_from_slice(v.as_slice());
        }
        self.row.extend_from_slice(&s.q_bh.to_array());
        self.row.extend_from_slice(&s.q_cmd_bh.to_array());
        self.row.extend_from_slice(&[
            s.pointing_error_arcsec,
            s.position_error_m,
            s.lyapunov,
            s.delta_v_m_s,
            s.propellant_kg,
        ]);
        self.row.extend_from_slice(s.target.vector().as_slice());
        // Flags as numbers: a direction (a star) and an elevation (a ground target).
        let direction = matches!(s.target, Aim::Direction(_));
        self.row.extend_from_slice(&[
            f64::from(u8::from(direction)),
            s.target_elevation_rad.unwrap_or(0.0),
            f64::from(u8::from(s.target_elevation_rad.is_some())),
        ]);
        self.row
            .extend_from_slice(s.wheel_momentum_b_nms.as_slice());
        // The unavailable trackers' bits, exact in an f64 (a bucket's maximum row keeps
        // whether any was unavailable in it; its real rows keep which).
        self.row.push(f64::from(s.trackers_unavailable));
        // Whether a momentum dump was under way (a bucket's maximum row keeps whether one was
        // in it).
        self.row.push(f64::from(u8::from(s.unloading)));
        // The active target's index, exact in an f64 (a bucket's extremes are two of them).
        self.row.push(s.target_index as f64);
        debug_assert_eq!(self.row.len(), SAMPLE_WIDTH);
        self.row.extend_from_slice(thrusts_n);
        self.store.push(&self.row);
    }

    /// The samples kept and their thrusts, in time order, and the true positions of the
    /// samples that are states (the flown path, LVLH \[m\]; see the module docs).
    pub fn series(&self) -> (Vec<Sample>, ThrustSeries, Vec<Vector3<f64>>) {
        let rows = self.store.rows();
        let path = rows
            .iter()
            .filter(|(_, real)| *real)
            .map(|(r, _)| Vector3::new(r[1], r[2], r[3]))
            .collect();
        let mut thrusts = ThrustSeries {
            thrusters: self.thrusters,
            values_n: Vec::with_capacity(rows.len() * self.thrusters),
        };
        let samples = rows
            .iter()
            .map(|(r, _)| {
                thrusts.values_n.extend_from_slice(&r[SAMPLE_WIDTH..]);
                let v = |i: usize| Vector3::new(r[1 + 3 * i], r[2 + 3 * i], r[3 + 3 * i]);
                let q = |i: usize| Quat::from_array([r[i], r[i + 1], r[i + 2], r[i + 3]]);
                Sample {
                    t_s: r[0],
                    r_h_m: v(0),
                    v_h_m_s: v(1),
                    omega_bn_b: v(2),
                    force_cmd_h_n: v(3),
                    torque_b_nm: v(4),
                    force_cmd_b_n: v(5),
                    torque_cmd_b_nm: v(6),
                    est_err_b_rad: v(7),
                    sigma_b_rad: v(8),
                    bias_err_b_rad_s: v(9),
                    q_bh: q(31),
                    q_cmd_bh: q(35),
                    pointing_error_arcsec: r[39],
                    position_error_m: r[40],
                    lyapunov: r[41],
                    delta_v_m_s: r[42],
                    propellant_kg: r[43],
                    target: {
                        let t = Vector3::new(r[44], r[45], r[46]);
                        if r[47] != 0.0 {
                            Aim::Direction(t)
                        } else {
                            Aim::Point(t)
                        }
                    },
                    target_elevation_rad: (r[49] != 0.0).then_some(r[48]),
                    wheel_momentum_b_nms: Vector3::new(r[50], r[51], r[52]),
                    // Not plotted, so not kept.
                    pointing_rpe_arcsec: None,
                    trackers_unavailable: r[53] as u32,
                    unloading: r[54] != 0.0,
                    target_index: r[55] as usize,
                }
            })
            .collect();
        (samples, thrusts, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_series_are_kept_whole() {
        let mut s = Store::new(2, 100);
        for k in 0..100 {
            s.push(&[k as f64, (k * k) as f64]);
        }
        let rows = s.rows();
        assert_eq!(rows.len(), 100);
        assert_eq!(rows[57], (vec![57.0, 3249.0], true));
    }

    #[test]
    fn long_series_keep_every_spike_in_bounded_memory() {
        // The truth: the series itself. A ramp with one spike up and one down in the bucketed
        // part, 100,000 rows: the kept rows hold both spikes' values, the first and the last
        // row, stay in time order, and number at most HEAD + 4 per bucket.
        let n = 100_000;
        let mut s = Store::new(2, n);
        for k in 0..n {
            let v = match k {
                50_000 => 1e9,
                77_777 => -1e9,
                _ => k as f64,
            };
            s.push(&[k as f64, v]);
        }
        let rows = s.rows();
        assert!(rows.len() <= HEAD_ROWS + 4 * BUCKETS, "{}", rows.len());
        let width = (n - HEAD_ROWS) as f64 / BUCKETS as f64;
        for (t, v) in [(50_000.0, 1e9), (77_777.0, -1e9)] {
            let r = rows
                .iter()
                .find(|r| r.0[1] == v)
                .expect("the spike is kept");
            assert!((r.0[0] - t).abs() <= width, "{} for {t}", r.0[0]);
            assert!(!r.1, "a row of extremes is marked");
        }
        assert_eq!(rows[0], (vec![0.0, 0.0], true));
        assert_eq!(rows.last().unwrap().0[0], (n - 1) as f64);
        assert!(rows.windows(2).all(|w| w[0].0[0] <= w[1].0[0]));
        assert_eq!(rows[HEAD_ROWS - 1].0[0], 2047.0);
        // The real rows are states of the series (here the ramp, or a spike).
        assert!(
            rows.iter()
                .filter(|r| r.1)
                .all(|r| r.0[1] == r.0[0] || r.0[1].abs() == 1e9)
        );
    }

    #[test]
    fn noisy_columns_keep_their_extremes_per_bucket() {
        // The truth: a brute-force min and max per bucket over every row. Ten columns of
        // pseudo-random noise; every bucket's extremes of every column are among the kept rows.
        let (n, w) = (30_000, 11);
        let mut s = Store::new(w, n);
        let mut x: u64 = 1;
        let mut all = Vec::new();
        for k in 0..n {
            let mut row = vec![k as f64];
            for _ in 1..w {
                x = x
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                row.push((x >> 11) as f64 / (1u64 << 53) as f64);
            }
            s.push(&row);
            all.push(row);
        }
        let kept = s.rows();
        for b in 0..BUCKETS {
            let rows: Vec<&Vec<f64>> = all
                .iter()
                .enumerate()
                .filter(|(k, _)| s.bucket_of(*k) == Some(b))
                .map(|(_, r)| r)
                .collect();
            for c in 1..w {
                let lo = rows.iter().map(|r| r[c]).fold(f64::INFINITY, f64::min);
                let hi = rows.iter().map(|r| r[c]).fold(f64::NEG_INFINITY, f64::max);
                assert!(kept.iter().any(|r| r.0[c] == lo), "bucket {b} column {c}");
                assert!(kept.iter().any(|r| r.0[c] == hi), "bucket {b} column {c}");
            }
        }
        assert!(kept.len() <= HEAD_ROWS + 4 * BUCKETS);
    }

    #[test]
    fn samples_round_trip_through_rows() {
        let s = Sample {
            t_s: 10.0,
            r_h_m: Vector3::new(1.0, 2.0, 3.0),
            v_h_m_s: Vector3::new(4.0, 5.0, 6.0),
            q_bh: Quat::from_array([0.1, 0.2, 0.3, 0.9]),
            omega_bn_b: Vector3::new(7.0, 8.0, 9.0),
            pointing_error_arcsec: 10.5,
            position_error_m: 11.5,
            force_cmd_h_n: Vector3::new(12.0, 13.0, 14.0),
            torque_b_nm: Vector3::new(15.0, 16.0, 17.0),
            force_cmd_b_n: Vector3::new(18.0, 19.0, 20.0),
            torque_cmd_b_nm: Vector3::new(21.0, 22.0, 23.0),
            est_err_b_rad: Vector3::new(24.0, 25.0, 26.0),
            sigma_b_rad: Vector3::new(27.0, 28.0, 29.0),
            bias_err_b_rad_s: Vector3::new(30.0, 31.0, 32.0),
            q_cmd_bh: Quat::from_array([0.5, 0.5, 0.5, 0.5]),
            lyapunov: 33.5,
            delta_v_m_s: 34.5,
            propellant_kg: 35.5,
            target_index: 2,
            target: Aim::Direction(Vector3::new(0.0, 0.6, 0.8)),
            target_elevation_rad: Some(0.25),
            wheel_momentum_b_nms: Vector3::new(36.0, 37.0, 38.0),
            pointing_rpe_arcsec: None,
            trackers_unavailable: 5,
            unloading: true,
        };
        let mut store = SampleStore::new(2, 10);
        store.push(&s, &[0.25, 0.75]);
        let (samples, thrusts, path) = store.series();
        assert_eq!(samples, [s]);
        assert_eq!(path, [s.r_h_m]);
        assert_eq!(thrusts.values_n, [0.25, 0.75]);
    }
}
