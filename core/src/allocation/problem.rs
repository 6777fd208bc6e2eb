//! The allocation problem (DESIGN.md §4, §9): what the QP is, not how it is solved — the
//! body-fixed thrusters and the default layout, the objective's weights, the checks of both, the
//! reach of a layout, and the wheels' torque rows.
//!
//! **Frames and units.** Body axes `B`. Directions are unit vectors, positions \[m\] from the
//! centre of mass, limits and forces \[N\], torques [N·m]; weights `w_F` \[1/N²\], `w_τ`
//! [1/(N·m)²], `ρ` \[1/N\], `ε` \[1/N²\].
//!
//! **Equations** (the parent module's docs). The objective `½ fᵀHf + gᵀf` on `0 ≤ f ≤ f_max`
//! with `H = w_F B_FᵀB_F + w_τ B_τᵀB_τ + εI` ([`Hessian`] is how the solvers read it); the
//! torque rows `C f ≤ c`, `C = [B_τ; −B_τ]`, `c = [τ_w − τ_min; τ_max − τ_w]`
//! ([`TorqueRows`]), each met to [`KKT_TOLERANCE`] relative to the size of its terms; the
//! conditioning bound `max(w_F, w_τ)/ε ≤` [`MAX_CONDITIONING`]; the reach of a layout, each
//! of `±x, ±y, ±z` projected onto the cone `{B_F f : f ≥ 0}` by Lawson–Hanson NNLS.
//!
//! **Limits.** The thrusters' directions, positions and the centre of mass are fixed; at most
//! [`MAX_THRUSTERS`] thrusters.

use crate::chain::WheelTorque;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Most thrusters per satellite.
pub const MAX_THRUSTERS: usize = 64;

/// Relative tolerance of the KKT check that certifies a solution (10⁴ times the rounding
/// of the gradient's terms).
pub const KKT_TOLERANCE: f64 = 1e-12;

/// Above this `max(w_F, w_τ)/ε` the QP is too ill-conditioned for Clarabel to be reliable.
pub const MAX_CONDITIONING: f64 = 1e10;

/// A warning when the weights make `H` too ill-conditioned (see the module docs).
pub fn conditioning_warning(w: &AllocationWeights) -> Option<String> {
    let ratio = w.force_weight.max(w.torque_weight) / w.regularization;
    (ratio > MAX_CONDITIONING * (1.0 + 1e-9)).then(|| {
        format!(
            "allocation: max(force_weight, torque_weight)/regularization = {ratio:.3e} exceeds {MAX_CONDITIONING:e}: the QP is ill-conditioned and Clarabel may give up on some demands (zero thrust for that period); raise regularization, and fuel_weight with it"
        )
    })
}

/// Standard gravity \[m/s²\], for the specific impulse.
pub const G0_M_S2: f64 = 9.80665;

/// The default thrust limit of each thruster \[N\].
pub const DEFAULT_MAX_THRUST_N: f64 = 1.0;
/// The default specific impulse \[s\] (hydrazine monopropellant).
pub const DEFAULT_ISP_S: f64 = 220.0;
/// The cant angle of the default layout \[deg\].
pub const DEFAULT_CANT_DEG: f64 = 20.0;
/// The default layout's thrusters sit on a cube of this half-width \[m\].
pub const DEFAULT_ARM_M: f64 = 0.5;

/// One body-fixed thruster.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thruster {
    /// Unit direction of the force on the satellite, body axes.
    pub direction_b: Vector3<f64>,
    /// Position relative to the centre of mass, body axes \[m\].
    pub position_b_m: Vector3<f64>,
    /// Thrust limit \[N\], ≥ 0; 0 marks a failed thruster.
    pub max_thrust_n: f64,
}

/// The default layout: 12 thrusters of [`DEFAULT_MAX_THRUST_N`], two per face of a cube of
/// half-width [`DEFAULT_ARM_M`], canted by [`DEFAULT_CANT_DEG`].
///
/// For each axis `i` with `(i, j, k)` cyclic (x→y→z), each sign `s = ±1` and each `σ = ±1`:
/// position `−s a e_i + σ a e_j`, direction `s cos γ e_i + σ s sin γ e_k`. The two thrusters of
/// a pair push along `s e_i` together and roll about `e_i` and `e_k` in opposite senses, so the
/// layout produces any force and any torque (it positively spans the 6-D wrench space), and
/// still produces any force with one thruster failed. Order: axis x, y, z; for each `s = +1,
/// −1`; for each `σ = +1, −1`.
pub fn default_layout() -> Vec<Thruster> {
    let (sin_g, cos_g) = DEFAULT_CANT_DEG.to_radians().sin_cos();
    let a = DEFAULT_ARM_M;
    let mut out = Vec::with_capacity(12);
    for i in 0..3 {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        for s in [1.0, -1.0] {
            for sigma in [1.0, -1.0] {
                let mut p = Vector3::zeros();
                p[i] = -s * a;
                p[j] = sigma * a;
                let mut d = Vector3::zeros();
                d[i] = s * cos_g;
                d[k] = sigma * s * sin_g;
                out.push(Thruster {
                    direction_b: d,
                    position_b_m: p,
                    max_thrust_n: DEFAULT_MAX_THRUST_N,
                });
            }
        }
    }
    out
}

/// The weights of the allocation objective (mission section `allocation`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AllocationWeights {
    /// `w_F` \[1/N²\], ≥ 0.
    pub force_weight: f64,
    /// `w_τ` [1/(N·m)²], ≥ 0.
    pub torque_weight: f64,
    /// `ρ` \[1/N\], ≥ 0: the price of thrust (propellant).
    pub fuel_weight: f64,
    /// `ε` \[1/N²\], > 0: makes the minimiser unique.
    pub regularization: f64,
}

impl Default for AllocationWeights {
    /// `w_F = w_τ = 1`, `ρ = 1e-8`, `ε = 1e-10` (see the module docs).
    fn default() -> Self {
        AllocationWeights {
            force_weight: 1.0,
            torque_weight: 1.0,
            fuel_weight: 1e-8,
            regularization: 1e-10,
        }
    }
}

/// What delivers the attitude law's torque.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum AttitudeActuator {
    /// Reaction wheels deliver it; the thrusters are asked for zero torque.
    #[default]
    Wheels,
    /// The thrusters deliver it too.
    Thrusters,
}

/// Why an allocator cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AllocatorError {
    /// No thrusters, or more than [`MAX_THRUSTERS`].
    #[error("expected 1 to {MAX_THRUSTERS} thrusters, got {0}")]
    Count(usize),
    /// A thruster's field is unusable.
    #[error("thrusters[{index}].{field}: {message}")]
    Thruster {
        /// Which thruster.
        index: usize,
        /// Its field.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A weight is unusable.
    #[error("allocation.{field}: {message}")]
    Weight {
        /// The weight.
        field: &'static str,
        /// What is wrong.
        message: String,
    },
    /// Clarabel refused the problem.
    #[error("the QP solver could not be set up: {0}")]
    Solver(String),
}

/// Checks the thrusters: unit directions (to 1e-9), finite positions, finite non-negative
/// limits, 1 to [`MAX_THRUSTERS`] of them.
pub fn validate_thrusters(thrusters: &[Thruster]) -> Result<(), AllocatorError> {
    if thrusters.is_empty() || thrusters.len() > MAX_THRUSTERS {
        return Err(AllocatorError::Count(thrusters.len()));
    }
    for (index, t) in thrusters.iter().enumerate() {
        let bad = |field, message: String| AllocatorError::Thruster {
            index,
            field,
            message,
        };
        let d = &t.direction_b;
        if !d.iter().all(|c| c.is_finite()) || (d.norm() - 1.0).abs() > 1e-9 {
            return Err(bad(
                "direction_body",
                format!(
                    "expected a unit vector, got ({}, {}, {}) of length {}",
                    d.x,
                    d.y,
                    d.z,
                    d.norm()
                ),
            ));
        }
        let p = &t.position_b_m;
        if !p.iter().all(|c| c.is_finite()) {
            return Err(bad(
                "position_body_m",
                format!(
                    "expected three finite numbers, got ({}, {}, {})",
                    p.x, p.y, p.z
                ),
            ));
        }
        if !(t.max_thrust_n.is_finite() && t.max_thrust_n >= 0.0) {
            return Err(bad(
                "max_thrust_n",
                format!(
                    "expected a finite number of at least zero [N] (0 marks a failed thruster), got {}",
                    t.max_thrust_n
                ),
            ));
        }
    }
    Ok(())
}

/// Checks the weights: finite, non-negative, `regularization > 0`, and not both the force and
/// torque weights zero.
pub fn validate_weights(w: &AllocationWeights) -> Result<(), AllocatorError> {
    let bad = |field, message: String| AllocatorError::Weight { field, message };
    for (field, v, unit) in [
        ("force_weight", w.force_weight, "1/N²"),
        ("torque_weight", w.torque_weight, "1/(N·m)²"),
        ("fuel_weight", w.fuel_weight, "1/N"),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad(
                field,
                format!("expected a finite number of at least zero [{unit}], got {v}"),
            ));
        }
    }
    if !(w.regularization.is_finite() && w.regularization > 0.0) {
        return Err(bad(
            "regularization",
            format!(
                "expected a finite number greater than zero [1/N²] (it makes the optimum unique), got {}",
                w.regularization
            ),
        ));
    }
    if w.force_weight == 0.0 && w.torque_weight == 0.0 {
        return Err(bad(
            "force_weight",
            "force_weight and torque_weight are both zero: the thrusters would be asked for nothing"
                .to_string(),
        ));
    }
    Ok(())
}

/// A unit force direction the healthy thrusters (limit > 0) cannot push along at all, or
/// `None` if they positively span R³ (see the module docs).
pub fn unreachable_force_direction(thrusters: &[Thruster]) -> Option<Vector3<f64>> {
    let healthy: Vec<Vector3<f64>> = thrusters
        .iter()
        .filter(|t| t.max_thrust_n > 0.0)
        .map(|t| t.direction_b)
        .collect();
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            let mut e = Vector3::zeros();
            e[axis] = sign;
            let r = e - cone_projection(&healthy, &e);
            if r.norm() > 1e-9 {
                return Some(r.normalize());
            }
        }
    }
    None
}

/// The point of the cone `{Σ x_j a_j : x ≥ 0}` nearest to `b` (Lawson & Hanson's NNLS).
fn cone_projection(a: &[Vector3<f64>], b: &Vector3<f64>) -> Vector3<f64> {
    let n = a.len();
    let mut x = vec![0.0; n];
    let mut passive = vec![false; n];
    let combo = |x: &[f64]| -> Vector3<f64> { a.iter().zip(x).map(|(v, c)| v * *c).sum() };
    // Least squares on the passive columns (at most three independent ones in R³).
    let solve = |passive: &[bool]| -> Vec<f64> {
        let idx: Vec<usize> = (0..n).filter(|&j| passive[j]).collect();
        let k = idx.len();
        let m = nalgebra::DMatrix::from_fn(3, k, |r, c| a[idx[c]][r]);
        let z = m
            .clone()
            .svd(true, true)
            .solve(&nalgebra::DVector::from_column_slice(b.as_slice()), 1e-14)
            .unwrap_or_else(|_| nalgebra::DVector::zeros(k));
        let mut full = vec![0.0; n];
        for (c, &j) in idx.iter().enumerate() {
            full[j] = z[c];
        }
        full
    };
    for _ in 0..(3 * n + 10) {
        // The column most aligned with the residual enters, if any still improves it.
        let r = b - combo(&x);
        let Some((best, _)) = (0..n)
            .filter(|&j| !passive[j])
            .map(|j| (j, a[j].dot(&r)))
            .filter(|&(_, w)| w > 1e-12)
            .max_by(|p, q| p.1.total_cmp(&q.1))
        else {
            break;
        };
        passive[best] = true;
        loop {
            let z = solve(&passive);
            if (0..n).all(|j| !passive[j] || z[j] > 0.0) {
                x = z;
                break;
            }
            let alpha = (0..n)
                .filter(|&j| passive[j] && z[j] <= 0.0)
                .map(|j| x[j] / (x[j] - z[j]))
                .fold(f64::INFINITY, f64::min);
            for j in 0..n {
                x[j] += alpha * (z[j] - x[j]);
                if passive[j] && x[j] <= 1e-15 {
                    passive[j] = false;
                    x[j] = 0.0;
                }
            }
        }
    }
    combo(&x)
}

/// The six torque rows `C f ≤ c` of the wheels' constraint: row `r < 3` is
/// `(B_τ f)_r ≤ command_r − min_r`, row `r ≥ 3` is `−(B_τ f)_{r−3} ≤ max_{r−3} − command_{r−3}`.
#[derive(Clone, Copy, Debug)]
pub(super) struct TorqueRows {
    /// `c` [N·m].
    pub(super) c: [f64; 6],
    /// `|command| + |limit|` of each row, the size of the terms in `c` [N·m].
    mag: [f64; 6],
    /// Per axis: `min = max`, so its two rows make an equality.
    equal: [bool; 3],
}

impl TorqueRows {
    pub(super) fn new(w: &WheelTorque) -> TorqueRows {
        let (cmd, lo, hi) = (&w.command_b_nm, &w.min_b_nm, &w.max_b_nm);
        TorqueRows {
            c: [
                cmd.x - lo.x,
                cmd.y - lo.y,
                cmd.z - lo.z,
                hi.x - cmd.x,
                hi.y - cmd.y,
                hi.z - cmd.z,
            ],
            mag: std::array::from_fn(|r| {
                let i = r % 3;
                cmd[i].abs() + if r < 3 { lo[i].abs() } else { hi[i].abs() }
            }),
            equal: std::array::from_fn(|i| lo[i] == hi[i]),
        }
    }

    /// No rows: every `c` is +∞, so nothing violates one.
    pub(super) fn none() -> TorqueRows {
        TorqueRows {
            c: [f64::INFINITY; 6],
            mag: [0.0; 6],
            equal: [false; 3],
        }
    }

    /// Whether `f = 0` satisfies every row (`min ≤ command ≤ max` on every axis).
    pub(super) fn zero_feasible(&self) -> bool {
        self.c.iter().all(|&c| c >= 0.0)
    }

    /// Whether row `r` and its partner on the same axis make an equality (`min = max`): then
    /// either sign of its multiplier will do.
    pub(super) fn equality(&self, r: usize) -> bool {
        self.equal[r % 3]
    }

    /// `(C f)_r` and the size of its terms, for the torque rows of the columns `cols`.
    pub(super) fn row(cols: &[[f64; 6]], f: &[f64], r: usize) -> (f64, f64) {
        let sign = row_sign(r);
        let (mut t, mut mag) = (0.0, 0.0);
        for (col, fj) in cols.iter().zip(f) {
            let v = sign * col[3 + r % 3] * fj;
            t += v;
            mag += v.abs();
        }
        (t, mag)
    }

    /// The tolerance of row `r` at `(C f)_r` with terms of size `mag`.
    pub(super) fn tolerance(&self, r: usize, mag: f64) -> f64 {
        KKT_TOLERANCE * (mag + self.mag[r])
    }

    /// Whether `f` satisfies every row to [`KKT_TOLERANCE`] relative to the size of its terms
    /// (the same sums as [`TorqueRows::row`], both rows of an axis at once).
    pub(super) fn feasible(&self, cols: &[[f64; 6]], f: &[f64]) -> bool {
        let (mut t, mut mag) = ([0.0; 3], [0.0; 3]);
        // An idle thruster adds ±0 to sums that start at +0: nothing.
        for (col, fj) in cols.iter().zip(f).filter(|(_, fj)| **fj != 0.0) {
            for i in 0..3 {
                let v = col[3 + i] * fj;
                t[i] += v;
                mag[i] += v.abs();
            }
        }
        (0..3).all(|i| {
            t[i] <= self.c[i] + self.tolerance(i, mag[i])
                && -t[i] <= self.c[3 + i] + self.tolerance(3 + i, mag[i])
        })
    }
}

/// `+1` for the rows `B_τ f ≤ …`, `−1` for the rows `−B_τ f ≤ …`.
pub(super) fn row_sign(r: usize) -> f64 {
    if r < 3 { 1.0 } else { -1.0 }
}

/// `H` as the fast path reads it: row-major, column-major, and whether it is finite.
pub(super) struct Hessian<'a> {
    pub(super) rows: &'a [f64],
    pub(super) cols: &'a [f64],
    pub(super) finite: bool,
}
