//! Thrust allocation (DESIGN.md §4): body-fixed thrusters that push one way, each within its
//! limit, deliver the force (and, optionally, the torque) the control laws ask for.
//!
//! **Frames and units.** Body axes `B` throughout. Thruster `j` has a unit direction `d_j` (the
//! force it exerts on the satellite), a position `ρ_j` \[m\] from the centre of mass and a limit
//! `f_max,j` \[N\] (0 marks a failed thruster). Forces \[N\], torques [N·m].
//!
//! **The problem.** With `B_F = [d_1 … d_m]` and `B_τ = [ρ_1×d_1 … ρ_m×d_m]`, each control
//! period solves
//!
//! ```text
//! minimise   ½ w_F ‖B_F f − F_cmd‖² + ½ w_τ ‖B_τ f − τ_cmd‖² + ρ·1ᵀf + ½ ε ‖f‖²
//! subject to 0 ≤ f ≤ f_max
//! ```
//!
//! i.e. `½ fᵀHf + gᵀf` with `H = w_F B_FᵀB_F + w_τ B_τᵀB_τ + εI` (fixed, built once) and
//! `g = −w_F B_FᵀF_cmd − w_τ B_τᵀτ_cmd + ρ1`. `τ_cmd = 0` when reaction wheels hold the
//! attitude ([`AttitudeActuator::Wheels`]): the thrusters are then asked for no torque at all.
//! `ε > 0` makes `H` positive definite, so the minimiser is unique.
//!
//! **Solvers.** Clarabel is the solver of record, in exactly DESIGN.md's form: `P` = upper
//! triangle of `H`, `A = [−I; I]`, `b = [0; f_max]`, one `NonnegativeConeT(2m)`, presolve off.
//! One solver per satellite is built once and reused: each period changes only `q = g`
//! (`update_q`); a changed limit changes `b` (`update_b`). The objective handed to Clarabel is
//! multiplied by a constant `σ = 10¹²/max(w_F, w_τ)` (same minimiser): Clarabel's gap and
//! residual tests are absolute for costs below 1, and an allocation costs about `½ w_F |F|²`,
//! 1e-4 for a 10 mN demand, so unscaled its tolerances would not see the fuel term at all. Its
//! relative gap tolerance is 1e-10.
//!
//! *Fast path.* Before Clarabel is called, the previous solution's active set (each thruster
//! off, free or at its limit) is tried: the equality-constrained problem on the free
//! thrusters, `H_FF f_F = −(g_F + H_FU f_max,U)` (Cholesky of the free block, refactored only
//! when the set changes), then every KKT condition of the full problem — bounds, the sign of
//! every bound multiplier `∇_j = (Hf + g)_j` (≥ 0 for a thruster off, ≤ 0 at its limit) and
//! stationarity `∇_j = 0` on the free ones — each to [`KKT_TOLERANCE`] relative to the size of
//! the terms in `∇_j`. A point that passes is *the* optimum (the problem is strictly convex),
//! so Clarabel is skipped.
//!
//! *Polish.* After a Clarabel solve the same certified equality solve is run on the active set
//! Clarabel's iterate indicates: bounds ordered by slack/multiplier (Tapia's indicator), the
//! `k` most active taken as active, for the usual `k` (ratio < 1) first and then every other.
//! The first set that passes the KKT check gives the exact optimum, which replaces Clarabel's
//! iterate (a few 1e-10 N off in force, but up to millinewtons off in how the load is split
//! between redundant thrusters when the fuel term is small). If none passes, Clarabel's iterate,
//! clipped to the bounds, is used, provided Clarabel reported `Solved` or `AlmostSolved`.
//! Otherwise the solver is rebuilt once around the demand at hand (Clarabel equilibrates its
//! data only at set-up) and the solve repeated; the rebuilt solver is kept.
//!
//! *Conditioning.* `H` has eigenvalues from `ε` (the thrusters' null space) to about
//! `4 max(w_F, w_τ)`; beyond a ratio of about [`MAX_CONDITIONING`] Clarabel stalls on some
//! demands, which [`conditioning_warning`] reports.
//!
//! **Defaults.** `w_F = 1 /N²`, `w_τ = 1 /(N·m)²`, `ρ = 1e-8 /N`, `ε = 1e-10 /N²`: force and
//! torque errors cost the same; the fuel term only chooses among (nearly) exact allocations —
//! the optimum meets an attainable demand to about `2ρ/w_F` ≈ 2e-8 N — and `εf ≪ ρ`, so it
//! chooses the least propellant, not the least-norm split. Smaller `ρ/w` would meet demands
//! closer still, but Clarabel at double precision then no longer resolves the fuel term (its
//! iterate stops near the centre of the box in the thrusters' null space, see the tests).
//!
//! **Status.** [`AllocationStatus::Solved`]: the demand is attainable: the optimum meets it to
//! [`ATTAINABLE_TOLERANCE`] (force in N, torque in N·m, over the rows with non-zero weight), or
//! it does not but a second problem — same solver and `H`, fuel term dropped, i.e. the nearest
//! wrench the thrusters can make — does (the fuel price moved the optimum off an attainable
//! demand; if that second problem cannot be solved the demand counts as attainable).
//! [`AllocationStatus::Saturated`]: neither meets it, or a Farkas certificate from the
//! optimum proves that no thrust in the box can (`y = W(d − Bf)`: if
//! `Σ f_max,j max(0, (Bᵀy)_j) < yᵀd`, no `Bf'` reaches `d`); the optimum (the best attainable
//! thrust by the objective) is used and its residual recorded. [`AllocationStatus::Failed`]:
//! Clarabel gave up (iteration limit, numerical error) and nothing could be certified, or the
//! demand was not finite; the thrust is zero for this period and the run goes on.
//!
//! **Reach of a layout.** [`unreachable_force_direction`] projects each of `±x, ±y, ±z` onto
//! the cone `{B_F f : f ≥ 0}` of the healthy thrusters (Lawson–Hanson non-negative least
//! squares). If one has a residual `r ≠ 0`, then `r·d_j ≤ 0` for every healthy thruster (the
//! projection's optimality condition): no combination pushes along `r`, and `r/|r|` is
//! returned. If none does, the healthy thrusters positively span R³ (a direction outside the
//! cone would leave one of the six axes outside too).
//!
//! **Limits.** Continuous thrust (no minimum impulse bit, no pulse-width modulation); the
//! thrusters' directions, positions and the centre of mass are fixed; at most
//! [`MAX_THRUSTERS`] thrusters.

use crate::chain::{Demand, Stage, Tick};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus,
    SupportedConeT::NonnegativeConeT,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Most thrusters per satellite.
pub const MAX_THRUSTERS: usize = 64;

/// A demand met to within this much (N for force, N·m for torque) counts as met, 50 times the
/// default weights' own offset.
pub const ATTAINABLE_TOLERANCE: f64 = 1e-6;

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

/// What the reaction wheels must still deliver once the thrusters' torque `B_τ f` is added:
/// per body axis `i`, `min_b_nm[i] ≤ command_b_nm[i] − (B_τ f)[i] ≤ max_b_nm[i]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelTorque {
    /// The attitude law's torque command, body axes [N·m].
    pub command_b_nm: Vector3<f64>,
    /// The least torque each axis's wheel can deliver now [N·m] (−τ_max, or 0 for a wheel
    /// full in the negative direction).
    pub min_b_nm: Vector3<f64>,
    /// The most torque each axis's wheel can deliver now [N·m] (τ_max, or 0 for a wheel full
    /// in the positive direction).
    pub max_b_nm: Vector3<f64>,
}

/// The outcome of one allocation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AllocationStatus {
    /// The demand is attainable, and the optimum was found.
    Solved,
    /// The demand is out of reach; the optimum (the best attainable thrust) is used.
    Saturated,
    /// The solver gave up; the thrust is zero for this period.
    Failed,
}

/// One allocation's result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AllocationResult {
    /// Solved, saturated or failed.
    pub status: AllocationStatus,
    /// The force the thrusters deliver, body axes \[N\].
    pub force_b_n: Vector3<f64>,
    /// The torque the thrusters deliver about the centre of mass, body axes [N·m].
    pub torque_b_nm: Vector3<f64>,
    /// `|B_F f − F_cmd|` \[N\].
    pub force_residual_n: f64,
    /// `|B_τ f − τ_cmd|` [N·m].
    pub torque_residual_nm: f64,
    /// Whether the fast path certified the answer (no Clarabel call for the objective).
    pub fast_path: bool,
}

/// Counters over every allocation so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AllocationStats {
    /// Allocations (one per control period).
    pub solves: u64,
    /// Clarabel calls (for the objective and for the reach check).
    pub clarabel_solves: u64,
    /// Allocations answered by the fast path without calling Clarabel for the objective.
    pub fast_path_solves: u64,
    /// Clarabel solves whose active set gave a KKT-certified exact optimum.
    pub polished: u64,
    /// Times Clarabel was rebuilt (around the demand at hand) after a solve it gave up on.
    pub clarabel_rebuilds: u64,
    /// Saturated allocations.
    pub saturated: u64,
    /// Failed allocations.
    pub failures: u64,
    /// Largest force residual of an attainable (solved) allocation \[N\].
    pub max_force_residual_n_when_attainable: f64,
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

/// Where a thruster sits in an active set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Bound {
    /// Off: `f = 0`.
    Lower,
    /// Strictly inside its limits.
    Free,
    /// At its limit: `f = f_max`.
    Upper,
}

/// An active set and the Cholesky factor of the free block of `H` it was factored for.
#[derive(Clone, Debug)]
struct ActiveSet {
    bounds: Vec<Bound>,
    free: Vec<usize>,
    /// The thrusters at their limit, in order; valid when `factored`.
    upper: Vec<usize>,
    /// Lower-triangular factor, `free.len()²`, row-major; valid when `factored`.
    chol: Vec<f64>,
    factored: bool,
    /// Scratch of [`solve_on_set`], `m` long each (every entry is written before it is read,
    /// so nothing is cleared between solves).
    y: Vec<f64>,
    grad: Vec<f64>,
    mag: Vec<f64>,
}

impl ActiveSet {
    fn all_off(m: usize) -> ActiveSet {
        ActiveSet {
            bounds: vec![Bound::Lower; m],
            free: Vec::with_capacity(m),
            upper: Vec::with_capacity(m),
            chol: vec![0.0; m * m],
            factored: false,
            y: vec![0.0; m],
            grad: vec![0.0; m],
            mag: vec![0.0; m],
        }
    }

    /// Adopt `bounds`, keeping the factor if nothing changed.
    fn set(&mut self, bounds: &[Bound]) {
        if self.bounds != bounds {
            self.bounds.copy_from_slice(bounds);
            self.factored = false;
        }
    }

    /// Factor the free block of `h` (m×m row-major); false if it is not positive definite.
    fn factor(&mut self, h: &[f64], m: usize) -> bool {
        if self.factored {
            return true;
        }
        self.free.clear();
        self.free
            .extend((0..m).filter(|&j| self.bounds[j] == Bound::Free));
        self.upper.clear();
        self.upper
            .extend((0..m).filter(|&j| self.bounds[j] == Bound::Upper));
        let k = self.free.len();
        let l = &mut self.chol;
        for r in 0..k {
            for c in 0..=r {
                let mut s = h[self.free[r] * m + self.free[c]];
                for p in 0..c {
                    s -= l[r * k + p] * l[c * k + p];
                }
                if r == c {
                    if s.is_nan() || s <= 0.0 {
                        return false;
                    }
                    l[r * k + r] = s.sqrt();
                } else {
                    l[r * k + c] = s / l[c * k + c];
                }
            }
        }
        self.factored = true;
        true
    }
}

/// One satellite's allocator: the layout, `H`, a reusable Clarabel solver and the fast path's
/// active sets (one for the objective, one for the reach check).
pub struct Allocator {
    thrusters: Vec<Thruster>,
    weights: AllocationWeights,
    /// Columns of `[B_F; B_τ]`.
    cols: Vec<[f64; 6]>,
    /// Row weights `(w_F, w_F, w_F, w_τ, w_τ, w_τ)`.
    row_w: [f64; 6],
    max_thrust: Vec<f64>,
    /// `H`, m×m row-major.
    h: Vec<f64>,
    /// `H` column-major (its transpose, row-major), for the gradient `Hf + g`.
    h_cols: Vec<f64>,
    /// Whether every entry of `H` is finite (then `H_ji · 0 = ±0`).
    h_finite: bool,
    /// `w_r · (B)_rj`, the weighted columns, for the linear term.
    weighted_cols: Vec<[f64; 6]>,
    solver: DefaultSolver<f64>,
    main: ActiveSet,
    reach: ActiveSet,
    g: Vec<f64>,
    q: Vec<f64>,
    f: Vec<f64>,
    trial: Vec<f64>,
    bounds: Vec<Bound>,
    thrust: Vec<f64>,
    stats: AllocationStats,
}

impl std::fmt::Debug for Allocator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Allocator")
            .field("thrusters", &self.thrusters)
            .field("weights", &self.weights)
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

impl Clone for Allocator {
    /// A fresh allocator for the same layout and weights, with this one's counters, last
    /// thrust and active sets.
    fn clone(&self) -> Self {
        let mut a = Allocator::new(&self.thrusters, &self.weights)
            .expect("a layout that built once builds again");
        a.main = self.main.clone();
        a.reach = self.reach.clone();
        a.thrust.clone_from(&self.thrust);
        a.stats = self.stats;
        a
    }
}

/// The factor the objective is multiplied by for Clarabel (module docs): Clarabel's gap test is
/// `gap / max(1, |cost|)`, absolute below 1; scaled, every demand above about a micronewton is
/// judged relatively. The minimiser is unchanged.
fn clarabel_scale(w: &AllocationWeights) -> f64 {
    1e12 / w.force_weight.max(w.torque_weight)
}

/// Clarabel's problem in DESIGN.md's form for `H` (scaled by [`clarabel_scale`]), the limits
/// and the linear term `q`.
fn build_solver(
    h: &[f64],
    weights: &AllocationWeights,
    max_thrust: &[f64],
    q: &[f64],
) -> Result<DefaultSolver<f64>, AllocatorError> {
    let m = max_thrust.len();
    let scale = clarabel_scale(weights);
    // P: upper triangle of H, every entry kept (dense), column by column.
    let mut colptr = Vec::with_capacity(m + 1);
    let mut rowval = Vec::with_capacity(m * (m + 1) / 2);
    let mut nzval = Vec::with_capacity(m * (m + 1) / 2);
    colptr.push(0);
    for j in 0..m {
        for i in 0..=j {
            rowval.push(i);
            nzval.push(h[i * m + j] * scale);
        }
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(m, m, colptr, rowval, nzval);
    // A = [−I; I]: column j holds −1 at row j and +1 at row m + j.
    let a = CscMatrix::new(
        2 * m,
        m,
        (0..=m).map(|j| 2 * j).collect(),
        (0..m).flat_map(|j| [j, m + j]).collect(),
        (0..m).flat_map(|_| [-1.0, 1.0]).collect(),
    );
    let b = constraint_bounds(max_thrust);
    DefaultSolver::new(
        &p,
        q,
        &a,
        &b,
        &[NonnegativeConeT(2 * m)],
        clarabel_settings(),
    )
    .map_err(|e| AllocatorError::Solver(e.to_string()))
}

/// `b = [0; f_max]` of the constraints `[−I; I] f ≤ b`.
fn constraint_bounds(max_thrust: &[f64]) -> Vec<f64> {
    std::iter::repeat_n(0.0, max_thrust.len())
        .chain(max_thrust.iter().copied())
        .collect()
}

fn clarabel_settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .max_iter(100)
        .tol_gap_rel(1e-10)
        .build()
        .expect("constant settings are valid")
}

impl Allocator {
    /// An allocator for `thrusters` with `weights` (both validated), with its Clarabel solver
    /// built once.
    pub fn new(
        thrusters: &[Thruster],
        weights: &AllocationWeights,
    ) -> Result<Self, AllocatorError> {
        validate_thrusters(thrusters)?;
        validate_weights(weights)?;
        let m = thrusters.len();
        let cols: Vec<[f64; 6]> = thrusters
            .iter()
            .map(|t| {
                let tq = t.position_b_m.cross(&t.direction_b);
                let d = t.direction_b;
                [d.x, d.y, d.z, tq.x, tq.y, tq.z]
            })
            .collect();
        let (wf, wt) = (weights.force_weight, weights.torque_weight);
        let row_w = [wf, wf, wf, wt, wt, wt];
        let mut h = vec![0.0; m * m];
        for i in 0..m {
            for j in 0..m {
                let mut s: f64 = (0..6).map(|r| row_w[r] * cols[i][r] * cols[j][r]).sum();
                if i == j {
                    s += weights.regularization;
                }
                h[i * m + j] = s;
            }
        }
        let h_cols: Vec<f64> = (0..m * m).map(|n| h[(n % m) * m + n / m]).collect();
        let h_finite = h.iter().all(|v| v.is_finite());
        let weighted_cols = cols
            .iter()
            .map(|col| std::array::from_fn(|r| row_w[r] * col[r]))
            .collect();
        let max_thrust: Vec<f64> = thrusters.iter().map(|t| t.max_thrust_n).collect();
        let q = vec![weights.fuel_weight * clarabel_scale(weights); m];
        let solver = build_solver(&h, weights, &max_thrust, &q)?;
        Ok(Allocator {
            thrusters: thrusters.to_vec(),
            weights: *weights,
            cols,
            row_w,
            max_thrust,
            h,
            h_cols,
            h_finite,
            weighted_cols,
            solver,
            main: ActiveSet::all_off(m),
            reach: ActiveSet::all_off(m),
            g: vec![0.0; m],
            q: vec![0.0; m],
            f: vec![0.0; m],
            trial: vec![0.0; m],
            bounds: vec![Bound::Lower; m],
            thrust: vec![0.0; m],
            stats: AllocationStats::default(),
        })
    }

    /// The layout.
    pub fn thrusters(&self) -> &[Thruster] {
        &self.thrusters
    }

    /// The weights in use.
    pub fn weights(&self) -> &AllocationWeights {
        &self.weights
    }

    /// The thrust of every thruster from the last allocation \[N\].
    pub fn thrusts(&self) -> &[f64] {
        &self.thrust
    }

    /// Clarabel's own iterate from its last solve, before the polish \[N\].
    pub fn clarabel_iterate(&self) -> &[f64] {
        &self.solver.solution.x
    }

    /// The counters so far.
    pub fn stats(&self) -> &AllocationStats {
        &self.stats
    }

    /// Changes thruster `j`'s limit (0 fails it) through Clarabel's `update_b`.
    pub fn set_max_thrust(&mut self, j: usize, max_thrust_n: f64) -> Result<(), AllocatorError> {
        if j >= self.max_thrust.len() || !(max_thrust_n.is_finite() && max_thrust_n >= 0.0) {
            return Err(AllocatorError::Thruster {
                index: j,
                field: "max_thrust_n",
                message: format!("cannot set limit {max_thrust_n} N"),
            });
        }
        self.max_thrust[j] = max_thrust_n;
        self.thrusters[j].max_thrust_n = max_thrust_n;
        self.solver
            .update_b(&constraint_bounds(&self.max_thrust))
            .map_err(|e| AllocatorError::Solver(e.to_string()))?;
        self.main.factored = false;
        self.reach.factored = false;
        Ok(())
    }

    /// The linear term `g` for the demand, with or without the fuel term.
    fn linear_term(&mut self, demand: &[f64; 6], with_fuel: bool) {
        let rho = if with_fuel {
            self.weights.fuel_weight
        } else {
            0.0
        };
        // `w_r · col_r` is formed once, in `new`: the same product as `w_r · col_r · d_r`'s first.
        for (gj, wcol) in self.g.iter_mut().zip(&self.weighted_cols) {
            let mut s = rho;
            for r in 0..6 {
                s -= wcol[r] * demand[r];
            }
            *gj = s;
        }
    }

    /// Force and torque of the thrusts `f`.
    fn wrench(&self, f: &[f64]) -> [f64; 6] {
        let mut w = [0.0; 6];
        for (col, fj) in self.cols.iter().zip(f) {
            for r in 0..6 {
                w[r] += col[r] * fj;
            }
        }
        w
    }

    /// Allocates the body-axis demand: force `force_b_n` and torque `torque_b_nm` (zero when
    /// wheels hold the attitude). The thrusts are then in [`Allocator::thrusts`].
    pub fn allocate(
        &mut self,
        force_b_n: &Vector3<f64>,
        torque_b_nm: &Vector3<f64>,
    ) -> AllocationResult {
        self.allocate_with(force_b_n, torque_b_nm, true)
    }

    /// [`Allocator::allocate`] with the wheels' constraint when `wheels` is given
    /// (torque-first allocation). Not yet constrained.
    pub fn allocate_with_wheels(
        &mut self,
        force_b_n: &Vector3<f64>,
        torque_b_nm: &Vector3<f64>,
        _wheels: Option<&WheelTorque>,
    ) -> AllocationResult {
        self.allocate_with(force_b_n, torque_b_nm, true)
    }

    /// [`Allocator::allocate`] without the fast path: Clarabel solves every time (for checks
    /// and benchmarks).
    pub fn allocate_with_clarabel(
        &mut self,
        force_b_n: &Vector3<f64>,
        torque_b_nm: &Vector3<f64>,
    ) -> AllocationResult {
        self.allocate_with(force_b_n, torque_b_nm, false)
    }

    fn allocate_with(
        &mut self,
        force_b_n: &Vector3<f64>,
        torque_b_nm: &Vector3<f64>,
        try_fast: bool,
    ) -> AllocationResult {
        self.stats.solves += 1;
        let demand = [
            force_b_n.x,
            force_b_n.y,
            force_b_n.z,
            torque_b_nm.x,
            torque_b_nm.y,
            torque_b_nm.z,
        ];
        let mut fast = false;
        let solved = demand.iter().all(|v| v.is_finite()) && {
            self.linear_term(&demand, true);
            fast = try_fast && self.fast_path(true);
            fast || self.clarabel(true)
        };
        if !solved {
            self.stats.failures += 1;
            self.thrust.iter_mut().for_each(|t| *t = 0.0);
            let (fr, tr) = residuals(&[0.0; 6], &demand);
            return AllocationResult {
                status: AllocationStatus::Failed,
                force_b_n: Vector3::zeros(),
                torque_b_nm: Vector3::zeros(),
                force_residual_n: fr,
                torque_residual_nm: tr,
                fast_path: false,
            };
        }
        if fast {
            self.stats.fast_path_solves += 1;
        }
        self.thrust.copy_from_slice(&self.f);
        let w = self.wrench(&self.thrust);
        let (fr, tr) = residuals(&w, &demand);
        let attainable = self.meets(fr, tr)
            || (!self.out_of_reach(&w, &demand) && {
                // The fuel price moved the optimum off an attainable demand, or the demand is
                // just out of reach: the nearest wrench the thrusters can make, fuel aside. If
                // even that cannot be solved, nothing proves the demand out of reach.
                self.linear_term(&demand, false);
                let solved = self.fast_path(false) || self.clarabel(false);
                let (rf, rt) = residuals(&self.wrench(&self.f), &demand);
                !solved || self.meets(rf, rt)
            });
        let status = if attainable {
            self.stats.max_force_residual_n_when_attainable =
                self.stats.max_force_residual_n_when_attainable.max(fr);
            AllocationStatus::Solved
        } else {
            self.stats.saturated += 1;
            AllocationStatus::Saturated
        };
        AllocationResult {
            status,
            force_b_n: Vector3::new(w[0], w[1], w[2]),
            torque_b_nm: Vector3::new(w[3], w[4], w[5]),
            force_residual_n: fr,
            torque_residual_nm: tr,
            fast_path: fast,
        }
    }

    /// Whether residuals `fr` \[N\] and `tr` [N·m] meet the demand on the weighted rows.
    fn meets(&self, fr: f64, tr: f64) -> bool {
        (self.weights.force_weight == 0.0 || fr <= ATTAINABLE_TOLERANCE)
            && (self.weights.torque_weight == 0.0 || tr <= ATTAINABLE_TOLERANCE)
    }

    /// A Farkas certificate that `demand` is out of reach, from the wrench `w = Bf` of the
    /// current thrust: with the weighted residual `y = W(d − Bf)`, every thrust in the box makes
    /// `yᵀBf' ≤ Σ f_max,j max(0, (Bᵀy)_j)`; if that bound is below `yᵀd`, no thrust meets `d`.
    fn out_of_reach(&self, w: &[f64; 6], demand: &[f64; 6]) -> bool {
        let y: [f64; 6] = std::array::from_fn(|r| self.row_w[r] * (demand[r] - w[r]));
        let yd: f64 = (0..6).map(|r| y[r] * demand[r]).sum();
        let best: f64 = self
            .cols
            .iter()
            .zip(&self.max_thrust)
            .map(|(col, fmax)| fmax * (0..6).map(|r| col[r] * y[r]).sum::<f64>().max(0.0))
            .sum();
        best < yd - 1e-12 * yd.abs()
    }

    /// Tries the cached active set of the objective (`main`) or of the reach check; on success
    /// the optimum is in `self.f`.
    fn fast_path(&mut self, main: bool) -> bool {
        let set = if main {
            &mut self.main
        } else {
            &mut self.reach
        };
        let h = Hessian {
            rows: &self.h,
            cols: &self.h_cols,
            finite: self.h_finite,
        };
        // `self.f` is read only after a successful solve, so a failed attempt may leave it
        // half-written: the candidate goes straight there, with no copy.
        solve_on_set(set, &h, &self.g, &self.max_thrust, &mut self.f)
    }

    /// Solves with Clarabel (`q = σg`), then polishes on the active set its iterate suggests.
    /// A KKT-certified polish is the optimum whatever Clarabel's status; otherwise Clarabel's
    /// iterate is used if it reports `Solved` or `AlmostSolved`. False if neither holds.
    fn clarabel(&mut self, main: bool) -> bool {
        self.stats.clarabel_solves += 1;
        let scale = clarabel_scale(&self.weights);
        self.q
            .iter_mut()
            .zip(&self.g)
            .for_each(|(q, g)| *q = g * scale);
        if self.solver.update_q(&self.q).is_ok() {
            self.solver.solve();
            if self.polish(main) {
                return true;
            }
        }
        // Clarabel equilibrates its data once, at set-up; a demand far from the one it was
        // built for can leave it badly scaled and stalling. Build it afresh around this
        // demand (it is then reused from here on) and solve once more.
        self.stats.clarabel_rebuilds += 1;
        self.stats.clarabel_solves += 1;
        match build_solver(&self.h, &self.weights, &self.max_thrust, &self.q) {
            Ok(solver) => self.solver = solver,
            Err(_) => return false,
        }
        self.solver.solve();
        self.polish(main)
    }

    /// Reads Clarabel's solution and polishes it (module docs); true if the result in `self.f`
    /// is usable: certified, or from a `Solved` / `AlmostSolved` run.
    fn polish(&mut self, main: bool) -> bool {
        let sol = &self.solver.solution;
        let m = self.max_thrust.len();
        if sol.x.len() != m
            || !sol
                .x
                .iter()
                .chain(&sol.s)
                .chain(&sol.z)
                .all(|v| v.is_finite())
        {
            return false;
        }
        let usable = matches!(
            sol.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        );
        for j in 0..m {
            self.f[j] = sol.x[j].clamp(0.0, self.max_thrust[j]);
        }
        // Bound j is the more likely active the smaller its slack/multiplier ratio (Tapia's
        // indicator): order the thrusters by their smaller ratio, and try as active sets the
        // k most active bounds for every k, starting from the usual rule (ratio < 1).
        let ratio = |r: usize| sol.s[r] / sol.z[r].max(f64::MIN_POSITIVE);
        let mut order: Vec<(f64, usize, Bound)> = (0..m)
            .map(|j| {
                let (lo, up) = (ratio(j), ratio(m + j));
                if self.max_thrust[j] == 0.0 {
                    (f64::NEG_INFINITY, j, Bound::Lower)
                } else if lo <= up {
                    (lo, j, Bound::Lower)
                } else {
                    (up, j, Bound::Upper)
                }
            })
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let usual = order.iter().take_while(|o| o.0 < 1.0).count();
        let set = if main {
            &mut self.main
        } else {
            &mut self.reach
        };
        for k in std::iter::once(usual).chain((0..=m).filter(|&k| k != usual)) {
            for (r, &(_, j, side)) in order.iter().enumerate() {
                self.bounds[j] = if r < k { side } else { Bound::Free };
            }
            set.set(&self.bounds);
            let h = Hessian {
                rows: &self.h,
                cols: &self.h_cols,
                finite: self.h_finite,
            };
            if solve_on_set(set, &h, &self.g, &self.max_thrust, &mut self.trial) {
                self.f.copy_from_slice(&self.trial);
                self.stats.polished += 1;
                return true;
            }
        }
        // Nothing certified: Clarabel's iterate stands; the next fast path starts from the
        // usual rule's set.
        for (r, &(_, j, side)) in order.iter().enumerate() {
            self.bounds[j] = if r < usual { side } else { Bound::Free };
        }
        set.set(&self.bounds);
        usable
    }
}

/// Residuals of the wrench `w` (force, torque) against `demand`: force \[N\] and torque
/// [N·m].
fn residuals(w: &[f64; 6], demand: &[f64; 6]) -> (f64, f64) {
    let fr = Vector3::new(w[0] - demand[0], w[1] - demand[1], w[2] - demand[2]).norm();
    let tr = Vector3::new(w[3] - demand[3], w[4] - demand[4], w[5] - demand[5]).norm();
    (fr, tr)
}

/// `H` as the fast path reads it: row-major, column-major, and whether it is finite.
struct Hessian<'a> {
    rows: &'a [f64],
    cols: &'a [f64],
    finite: bool,
}

/// The equality-constrained optimum on `set` (thrusters off at 0, at limit at `f_max`, the free
/// ones from `H_FF f_F = −(g_F + H_FU f_max,U)`), written to `f`, if it satisfies every KKT
/// condition of the bounded problem.
fn solve_on_set(set: &mut ActiveSet, h: &Hessian, g: &[f64], fmax: &[f64], f: &mut [f64]) -> bool {
    let m = g.len();
    if !set.factor(h.rows, m) {
        return false;
    }
    for j in 0..m {
        f[j] = match set.bounds[j] {
            Bound::Upper => fmax[j],
            _ => 0.0,
        };
    }
    let k = set.free.len();
    if k > 0 {
        // rhs = −(g_F + H_FU f_U), then forward and back substitution with L Lᵀ.
        let l = &set.chol[..k * k];
        let y = &mut set.y[..k];
        for r in 0..k {
            let i = set.free[r];
            let row = &h.rows[i * m..(i + 1) * m];
            let mut s = -g[i];
            for &j in &set.upper {
                s -= row[j] * fmax[j];
            }
            for (lp, yp) in l[r * k..r * k + r].iter().zip(&y[..r]) {
                s -= lp * yp;
            }
            y[r] = s / l[r * k + r];
        }
        for r in (0..k).rev() {
            let mut s = y[r];
            for p in r + 1..k {
                s -= l[p * k + r] * y[p];
            }
            y[r] = s / l[r * k + r];
        }
        for r in 0..k {
            f[set.free[r]] = y[r];
        }
    }
    // KKT: bounds, multiplier signs, stationarity. ∇_j = g_j + Σ_i H_ji f_i, summed over i in
    // order for every j at once (column by column of H). A thrust of exactly zero adds ±0 to
    // every ∇_j and nothing to its magnitude when H is finite; the tests below compare ∇_j
    // with ±tol and cannot tell −0 from +0, so such a column is skipped.
    let (grad, mag) = (&mut set.grad[..m], &mut set.mag[..m]);
    for j in 0..m {
        grad[j] = g[j];
        mag[j] = g[j].abs();
    }
    for (i, &fi) in f.iter().enumerate().take(m) {
        if fi == 0.0 && h.finite {
            continue;
        }
        let col = &h.cols[i * m..(i + 1) * m];
        for j in 0..m {
            let t = col[j] * fi;
            grad[j] += t;
            mag[j] += t.abs();
        }
    }
    for j in 0..m {
        let grad = grad[j];
        let tol = KKT_TOLERANCE * mag[j].max(f64::MIN_POSITIVE);
        let ok = match set.bounds[j] {
            // A failed thruster (0 ≤ f ≤ 0) has both bounds active: either sign will do.
            Bound::Lower if fmax[j] == 0.0 => true,
            Bound::Lower => grad >= -tol,
            Bound::Upper => grad <= tol,
            Bound::Free => {
                let slack = KKT_TOLERANCE * fmax[j];
                grad.abs() <= tol && f[j] >= -slack && f[j] <= fmax[j] + slack
            }
        };
        if !ok {
            return false;
        }
    }
    for j in 0..m {
        f[j] = f[j].clamp(0.0, fmax[j]);
    }
    true
}

impl Stage for Allocator {
    type Input = Demand;
    type Output = AllocationResult;
    fn step(&mut self, _tick: Tick, demand: &Demand) -> AllocationResult {
        self.allocate_with_wheels(&demand.force_b_n, &demand.torque_b_nm, demand.wheels.as_ref())
    }
}
