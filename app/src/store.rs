//! Bounded stores of time series for the plots: a report keeps what a figure can show, not every
//! sample of the run, so its memory is bounded by the formation whatever the duration.
//!
//! A [`Store`] takes rows of `width` numbers (column 0 the time \[s\]) in time order, knowing
//! how many will come (`expected`):
//! * up to [`RAW_ROWS`] expected rows, it keeps every row: a figure drawn from it is the figure
//!   of every sample;
//! * beyond, it keeps the first [`HEAD_ROWS`] rows whole (the manoeuvre and the zoomed panels
//!   stay in full detail) and splits the rest, by row index, into [`BUCKETS`] buckets, about one
//!   per pixel column of a figure. Of each bucket it keeps the first and the last row and, for
//!   every column, the rows where it is smallest and largest, in time order. A line through
//!   the kept rows therefore reaches every bucket's extremes of every column: a spike is never
//!   lost.
//!
//! Memory: at most `HEAD_ROWS + BUCKETS · (2·width + 2)` rows, typically a few per bucket.
//! [`SampleStore`] is one satellite's store: its [`Sample`]s and its thrusts, as rows.
//!
//! **Limits.** Only order is compared: a NaN is kept only as the first or last row of a bucket.
//! Rows past `expected` go to the last bucket.

use boresight_core::attitude::Quat;
use boresight_core::sim::{Sample, ThrustSeries};
use nalgebra::Vector3;

/// Up to this many expected rows, every row is kept.
pub const RAW_ROWS: usize = 4096;
/// Rows kept whole at the start of a longer series.
pub const HEAD_ROWS: usize = 2048;
/// Buckets the rest of a longer series is split into.
pub const BUCKETS: usize = 1024;

/// A bounded store of rows of `width` numbers (see the module docs).
#[derive(Clone, Debug)]
pub struct Store {
    width: usize,
    expected: usize,
    /// Rows pushed so far.
    pushed: usize,
    /// The rows kept, flat, in time order.
    kept: Vec<f64>,
    /// The current bucket: its index, its candidate rows (flat), and per column the candidate
    /// holding the minimum and the maximum.
    bucket: Option<usize>,
    candidates: Vec<f64>,
    lowest: Vec<usize>,
    highest: Vec<usize>,
}

impl Store {
    /// An empty store of rows of `width` numbers, `expected` of them.
    pub fn new(width: usize, expected: usize) -> Store {
        Store {
            width,
            expected,
            pushed: 0,
            kept: Vec::with_capacity(width * expected.min(RAW_ROWS)),
            bucket: None,
            candidates: Vec::new(),
            lowest: vec![0; width],
            highest: vec![0; width],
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
        let bucket = self.bucket_of(self.pushed);
        self.pushed += 1;
        let Some(b) = bucket else {
            self.kept.extend_from_slice(row);
            return;
        };
        if self.bucket != Some(b) {
            self.close_bucket();
            self.bucket = Some(b);
        }
        let w = self.width;
        let j = self.candidates.len() / w;
        self.candidates.extend_from_slice(row);
        if j == 0 {
            self.lowest.fill(0);
            self.highest.fill(0);
            return;
        }
        for (c, &v) in row.iter().enumerate() {
            if v < self.candidates[self.lowest[c] * w + c] {
                self.lowest[c] = j;
            }
            if v > self.candidates[self.highest[c] * w + c] {
                self.highest[c] = j;
            }
        }
        // Keep the candidates bounded: drop the rows no column holds (the first and the
        // newest, the bucket's last so far, always stay).
        if j + 1 > 4 * w + 4 {
            self.compact();
        }
    }

    /// Whether candidate `j` (of `count`) is kept: the bucket's first or last, or a column's
    /// minimum or maximum.
    fn held(&self, j: usize, count: usize) -> bool {
        j == 0 || j + 1 == count || self.lowest.contains(&j) || self.highest.contains(&j)
    }

    /// Drops the candidates that are not held, renumbering the holders.
    fn compact(&mut self) {
        let w = self.width;
        let count = self.candidates.len() / w;
        let mut renumber = vec![usize::MAX; count];
        let mut next = 0;
        for (j, slot) in renumber.iter_mut().enumerate() {
            if self.held(j, count) {
                if next != j {
                    self.candidates.copy_within(j * w..(j + 1) * w, next * w);
                }
                *slot = next;
                next += 1;
            }
        }
        self.candidates.truncate(next * w);
        for h in self.lowest.iter_mut().chain(self.highest.iter_mut()) {
            *h = renumber[*h];
        }
    }

    /// Moves the current bucket's held rows, in time order, to the kept rows.
    fn close_bucket(&mut self) {
        let w = self.width;
        let count = self.candidates.len() / w;
        for j in 0..count {
            if self.held(j, count) {
                self.kept
                    .extend_from_slice(&self.candidates[j * w..(j + 1) * w]);
            }
        }
        self.candidates.clear();
        self.bucket = None;
    }

    /// The rows kept, in time order (the open bucket's held rows included).
    pub fn rows(&self) -> Vec<&[f64]> {
        let w = self.width;
        let count = self.candidates.len() / w;
        let open = (0..count)
            .filter(|&j| self.held(j, count))
            .map(|j| &self.candidates[j * w..(j + 1) * w]);
        self.kept.chunks_exact(w).chain(open).collect()
    }

    /// Rows pushed so far.
    pub fn pushed(&self) -> usize {
        self.pushed
    }
}

/// Numbers per sample in a [`SampleStore`] row, before the thrusts.
const SAMPLE_WIDTH: usize = 44;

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
        debug_assert_eq!(self.row.len(), SAMPLE_WIDTH);
        self.row.extend_from_slice(thrusts_n);
        self.store.push(&self.row);
    }

    /// The samples kept and their thrusts, in time order.
    pub fn series(&self) -> (Vec<Sample>, ThrustSeries) {
        let rows = self.store.rows();
        let mut thrusts = ThrustSeries {
            thrusters: self.thrusters,
            values_n: Vec::with_capacity(rows.len() * self.thrusters),
        };
        let samples = rows
            .iter()
            .map(|r| {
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
                }
            })
            .collect();
        (samples, thrusts)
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
        assert_eq!(rows[57], &[57.0, 3249.0]);
    }

    #[test]
    fn long_series_keep_every_spike_in_bounded_memory() {
        // The truth: the series itself. A noise-free ramp with one spike up and one down in
        // the bucketed part, 100,000 rows: the kept rows include both spikes, the first and
        // the last row, stay in time order, and number at most HEAD + 4 per bucket (the first,
        // last, smallest and largest of a monotone column coincide with the ends).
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
        assert!(rows.iter().any(|r| r == &[50_000.0, 1e9]));
        assert!(rows.iter().any(|r| r == &[77_777.0, -1e9]));
        assert_eq!(rows[0], &[0.0, 0.0]);
        assert_eq!(rows.last().unwrap()[0], (n - 1) as f64);
        assert!(rows.windows(2).all(|w| w[0][0] < w[1][0]));
        assert_eq!(&rows[..HEAD_ROWS].last().unwrap()[..1], &[2047.0]);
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
                assert!(kept.iter().any(|r| r[c] == lo), "bucket {b} column {c}");
                assert!(kept.iter().any(|r| r[c] == hi), "bucket {b} column {c}");
            }
        }
        assert!(kept.len() < HEAD_ROWS + BUCKETS * (2 * w + 2));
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
        };
        let mut store = SampleStore::new(2, 10);
        store.push(&s, &[0.25, 0.75]);
        let (samples, thrusts) = store.series();
        assert_eq!(samples, [s]);
        assert_eq!(thrusts.values_n, [0.25, 0.75]);
    }
}
