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
//! `g = −w_F B_FᵀF_cmd − w_τ B_τᵀτ_cmd + ρ1`. With reaction wheels holding the attitude
//! ([`AttitudeActuator::Wheels`]) `τ_cmd` is zero, or a momentum dump's torque
//! ([`crate::momentum`]).
//! `ε > 0` makes `H` positive definite, so the minimiser is unique.
//!
//! **Torque-first allocation** (DESIGN.md §9 "Torque-first allocation",
//! [`Allocator::allocate_with_wheels`]). With reaction wheels the thrusters' torque `B_τ f` is
//! taken up by the wheels, which must still deliver the attitude law's command: given the
//! command `τ_w` and what each axis's wheel can deliver now, `[τ_min, τ_max]`
//! ([`WheelTorque`]), six linear inequalities join the bounds,
//!
//! ```text
//! τ_min,i ≤ τ_w,i − (B_τ f)_i ≤ τ_max,i,   i = x, y, z,
//! ```
//!
//! i.e. `C f ≤ c` with `C = [B_τ; −B_τ]`, `c = [τ_w − τ_min; τ_max − τ_w]` (the *torque rows*).
//! The objective is unchanged, so the rows bind only when the optimum without them would
//! overload a wheel; force (and the thrusters' torque demand) is then given up before pointing.
//! When even `f = 0` violates a row (`τ_w` outside `[τ_min, τ_max]` on some axis: the wheels
//! alone cannot deliver the command, a full wheel or one at its torque limit), the wheel on
//! that axis takes what it can of its share, `clamp(τ_w,i − τ_cmd,i, τ_min,i, τ_max,i)`, and
//! the thrusters are asked for the rest, `τ_cmd,i ← τ_w,i − clamp(…)`; that axis's rows are
//! moved beyond the thrusters' reach (`±Σ_j |B_τ,ij| f_max,j` about `τ_w,i`), so `f = 0` meets
//! them; [`AllocationResult::wheels_overloaded`] says so. The optimum without the
//! rows is always tried first, and if it meets them (to the tolerance below) it is the answer,
//! bit for bit the same as without wheels.
//!
//! **Solvers.** Clarabel is the solver of record, in exactly DESIGN.md's form: `P` = upper
//! triangle of `H`, `A = [−I; I]`, `b = [0; f_max]`, one `NonnegativeConeT(2m)`, presolve off.
//! One solver per satellite is built once and reused: each period changes only `q = g`
//! (`update_q`); a changed limit changes `b` (`update_b`). The objective handed to Clarabel is
//! multiplied by a constant `σ = 10¹²/max(w_F, w_τ)` (same minimiser): Clarabel's gap and
//! residual tests are absolute for costs below 1, and an allocation costs about `½ w_F |F|²`,
//! 1e-4 for a 10 mN demand, so unscaled its tolerances would not see the fuel term at all. Its
//! relative gap tolerance is 1e-10. With the torque rows a second solver per satellite, built
//! once at its first use (never per call), holds `A = [−I; I; B_τ; −B_τ]`,
//! `b = [0; f_max; c]` and one `NonnegativeConeT(2m + 6)`, presolve off; each period changes
//! `q` and, when the wheels' command or range (or a limit) changed, `b` (`update_b`). Keeping
//! the first solver for the problem without the rows keeps its results exactly as they were.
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
//! With the torque rows the fast path first tries the set above (today's problem); if its
//! optimum meets the rows it is the answer. Otherwise the cached *constrained* set is tried:
//! bounds fixed and the active torque rows `A` held as equalities, solved by the range-space
//! method — `u = L⁻¹ r_F` with `L Lᵀ = H_FF`, `V = L⁻¹ C_AFᵀ`, `S = VᵀV` (Cholesky),
//! `λ = S⁻¹(Vᵀu − d)`, `f_F = L⁻ᵀ(u − Vλ)` — plus one refinement of the rows (`e = d − C_AF f_F`,
//! `δλ = −S⁻¹e`). The KKT check then covers every bound and every row: `∇ = Hf + g + C_Aᵀλ`
//! with the bound conditions above; every row's multiplier `λ_r ≥ 0` (to `KKT_TOLERANCE`
//! times the largest `∇` term over the row's largest coefficient; a row whose partner makes an
//! equality, `τ_min = τ_max`, takes either sign); every row feasible, held rows met, each to
//! `KKT_TOLERANCE` relative to the size of its terms (`Σ|C_rj f_j| + |τ_w| + |τ_lim|`, about
//! 1e-13 N·m). A set that fails is changed by its worst violation, measured in units of its
//! tolerance (a negative multiplier's bound or row released, a crossed bound or violated row
//! held), up to 3 times — a few steps of an active-set method, each certified in full again —
//! before Clarabel is called. For today's optimum to be kept bit for bit, Clarabel without the
//! rows runs first unless the cached set already showed that optimum to overload a wheel; then
//! Clarabel with the rows.
//!
//! *Polish.* After a Clarabel solve the same certified equality solve is run on the active set
//! Clarabel's iterate indicates: bounds ordered by slack/multiplier (Tapia's indicator), the
//! `k` most active taken as active, for the usual `k` (ratio < 1) first and then every other.
//! The first set that passes the KKT check gives the exact optimum, which replaces Clarabel's
//! iterate (a few 1e-10 N off in force, but up to millinewtons off in how the load is split
//! between redundant thrusters when the fuel term is small). If none passes, Clarabel's iterate,
//! clipped to the bounds, is used, provided Clarabel reported `Solved` or `AlmostSolved`.
//! Otherwise the solver is rebuilt once around the demand at hand (Clarabel equilibrates its
//! data only at set-up) and the solve repeated; the rebuilt solver is kept. After Clarabel
//! with the torque rows the polish orders the bounds and the rows (for each axis the one of its
//! two rows with the smaller ratio) together by the same indicator; each candidate set may be
//! repaired up to 6 times as in the fast path (two rows at `c = 0`, e.g. a wheel full in one
//! direction with no command, rank alike in Clarabel's iterate though only one may be active).
//! Without a certified set Clarabel's iterate, clipped to the bounds, is used as above; it meets
//! the rows only to Clarabel's accuracy.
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
//! With the torque rows the statuses keep their meaning against the force and torque demand:
//! the second problem is solved with the rows too (the nearest wrench the thrusters can make
//! without overloading a wheel), so a force that cannot be met without overloading the wheels is
//! `Saturated`, with its residual. The Farkas certificate stays valid as it is: it proves that
//! no thrust in the box meets the demand, so none within the rows does either.
//! [`AllocationResult::wheel_limited`] marks a period whose optimum the rows changed
//! ([`AllocationStats::wheel_limited`] counts them),
//! [`AllocationResult::wheels_overloaded`] one whose wheels alone could not deliver the
//! command ([`AllocationStats::wheel_limit_infeasible`]); its statuses and residuals are
//! against the demand with the thrusters' share of the command added. A `WheelTorque` with a non-finite entry fails
//! the period like a non-finite demand.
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
//! [`MAX_THRUSTERS`] thrusters. The wheels' constraint is a per-period torque range only: the
//! wheels' momentum enters through the range the caller gives (0 on a side for a full wheel). With `w_τ = 0` the problem on the free thrusters is flat along
//! directions of curvature `ε`, where the certified optimum is fixed only to about
//! `KKT_TOLERANCE·|∇|/ε` (measured 3e-7 N against an independent method, 1e-13 N with the
//! default weights).

use crate::chain::{Demand, Stage, Tick};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolution, DefaultSolver, IPSolver,
    SolverStatus, SupportedConeT::NonnegativeConeT,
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

/// Changes of the cached active set the constrained fast path may try (module docs).
const FAST_REPAIRS: usize = 3;
/// Changes of each candidate active set the constrained polish may try (module docs).
const POLISH_REPAIRS: usize = 6;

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

/// What the wheels must still deliver (defined with the demand it belongs to).
pub use crate::chain::WheelTorque;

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
    /// With wheels: even `f = 0` overloads a wheel (its command is outside `[min, max]` on
    /// some axis), so the thrusters were asked for the part outside (module docs).
    pub wheels_overloaded: bool,
    /// With wheels: a torque row is active at the optimum (the optimum without the wheels'
    /// constraint would overload a wheel), so the thrusts differ from
    /// [`Allocator::allocate`]'s.
    pub wheel_limited: bool,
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
    /// Allocations with wheels whose torque rows were active at the optimum
    /// ([`AllocationResult::wheel_limited`]).
    pub wheel_limited: u64,
    /// Allocations with wheels where even `f = 0` overloads a wheel, the thrusters asked for
    /// the part of the command outside its range ([`AllocationResult::wheels_overloaded`]).
    pub wheel_limit_infeasible: u64,
}

impl AllocationStats {
    /// Adds the counts `after − before` (the largest residual: the larger of the two).
    pub fn add_difference(&mut self, after: &AllocationStats, before: &AllocationStats) {
        self.solves += after.solves - before.solves;
        self.clarabel_solves += after.clarabel_solves - before.clarabel_solves;
        self.fast_path_solves += after.fast_path_solves - before.fast_path_solves;
        self.polished += after.polished - before.polished;
        self.clarabel_rebuilds += after.clarabel_rebuilds - before.clarabel_rebuilds;
        self.saturated += after.saturated - before.saturated;
        self.failures += after.failures - before.failures;
        self.max_force_residual_n_when_attainable = self
            .max_force_residual_n_when_attainable
            .max(after.max_force_residual_n_when_attainable);
        self.wheel_limited += after.wheel_limited - before.wheel_limited;
        self.wheel_limit_infeasible += after.wheel_limit_infeasible - before.wheel_limit_infeasible;
    }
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

/// The six torque rows `C f ≤ c` of the wheels' constraint: row `r < 3` is
/// `(B_τ f)_r ≤ command_r − min_r`, row `r ≥ 3` is `−(B_τ f)_{r−3} ≤ max_{r−3} − command_{r−3}`.
#[derive(Clone, Copy, Debug)]
struct TorqueRows {
    /// `c` [N·m].
    c: [f64; 6],
    /// `|command| + |limit|` of each row, the size of the terms in `c` [N·m].
    mag: [f64; 6],
    /// Per axis: `min = max`, so its two rows make an equality.
    equal: [bool; 3],
}

impl TorqueRows {
    fn new(w: &WheelTorque) -> TorqueRows {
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

    /// Whether `f = 0` satisfies every row (`min ≤ command ≤ max` on every axis).
    fn zero_feasible(&self) -> bool {
        self.c.iter().all(|&c| c >= 0.0)
    }

    /// Whether row `r` and its partner on the same axis make an equality (`min = max`): then
    /// either sign of its multiplier will do.
    fn equality(&self, r: usize) -> bool {
        self.equal[r % 3]
    }

    /// `(C f)_r` and the size of its terms, for the torque rows of the columns `cols`.
    fn row(cols: &[[f64; 6]], f: &[f64], r: usize) -> (f64, f64) {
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
    fn tolerance(&self, r: usize, mag: f64) -> f64 {
        KKT_TOLERANCE * (mag + self.mag[r])
    }

    /// Whether `f` satisfies every row to [`KKT_TOLERANCE`] relative to the size of its terms
    /// (the same sums as [`TorqueRows::row`], both rows of an axis at once).
    fn feasible(&self, cols: &[[f64; 6]], f: &[f64]) -> bool {
        let (mut t, mut mag) = ([0.0; 3], [0.0; 3]);
        for (col, fj) in cols.iter().zip(f) {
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
fn row_sign(r: usize) -> f64 {
    if r < 3 { 1.0 } else { -1.0 }
}

/// An active set of the constrained problem: the thrusters' bounds ([`ActiveSet`], with the
/// Cholesky factor `L` of the free block of `H`) and the torque rows held as equalities, with
/// `V = L⁻¹ C_AFᵀ` and the Cholesky factor of `S = VᵀV = C_AF H_FF⁻¹ C_AFᵀ`.
#[derive(Clone, Debug)]
struct WheelSet {
    base: ActiveSet,
    rows: [bool; 6],
    /// The active rows, in order; valid when `factored`.
    active: Vec<usize>,
    /// `V`, column `a` at `v[a m .. a m + k]`; valid when `factored`.
    v: Vec<f64>,
    /// Lower-triangular factor of `S`, 6×6 row-major (the leading `active.len()`² used).
    s: [f64; 36],
    factored: bool,
    /// Scratch: `u = L⁻¹ r_F`, the row multipliers `λ` and right-hand sides `d`.
    u: Vec<f64>,
    lambda: [f64; 6],
    d: [f64; 6],
}

impl WheelSet {
    fn all_off(m: usize) -> WheelSet {
        WheelSet {
            base: ActiveSet::all_off(m),
            rows: [false; 6],
            active: Vec::with_capacity(6),
            v: vec![0.0; 6 * m],
            s: [0.0; 36],
            factored: false,
            u: vec![0.0; m],
            lambda: [0.0; 6],
            d: [0.0; 6],
        }
    }

    fn has_rows(&self) -> bool {
        self.rows.iter().any(|&r| r)
    }

    /// Adopt `bounds` and `rows`, keeping the factors if nothing changed.
    fn set(&mut self, bounds: &[Bound], rows: &[bool; 6]) {
        if self.base.bounds != bounds || self.rows != *rows {
            self.factored = false;
        }
        self.base.set(bounds);
        self.rows = *rows;
    }

    /// Factor `H_FF` and `S`; false if either is not (numerically) positive definite, e.g.
    /// more active rows than free thrusters, or rows dependent on the free thrusters.
    fn factor(&mut self, h: &[f64], cols: &[[f64; 6]], m: usize) -> bool {
        if self.factored {
            return true;
        }
        if !self.base.factor(h, m) {
            return false;
        }
        self.active.clear();
        self.active.extend((0..6).filter(|&r| self.rows[r]));
        let (k, na) = (self.base.free.len(), self.active.len());
        if na > k {
            return false;
        }
        let l = &self.base.chol[..k * k];
        for (a, &row) in self.active.iter().enumerate() {
            let sign = row_sign(row);
            let v = &mut self.v[a * m..a * m + k];
            for r in 0..k {
                let mut s = sign * cols[self.base.free[r]][3 + row % 3];
                for (lp, vp) in l[r * k..r * k + r].iter().zip(&v[..r]) {
                    s -= lp * vp;
                }
                v[r] = s / l[r * k + r];
            }
        }
        for a in 0..na {
            for b in 0..=a {
                let va = &self.v[a * m..a * m + k];
                let vb = &self.v[b * m..b * m + k];
                let sab: f64 = va.iter().zip(vb).map(|(x, y)| x * y).sum();
                let mut s = sab;
                for p in 0..b {
                    s -= self.s[a * 6 + p] * self.s[b * 6 + p];
                }
                if a == b {
                    // A pivot lost to rounding (relative to S_aa) is a dependent row.
                    if s.is_nan() || s <= 1e-14 * sab {
                        return false;
                    }
                    self.s[a * 6 + a] = s.sqrt();
                } else {
                    self.s[a * 6 + b] = s / self.s[b * 6 + b];
                }
            }
        }
        self.factored = true;
        true
    }
}

/// `x ← S⁻¹ x` on the leading `na` entries, with `s` the Cholesky factor of `S`.
fn solve_s(s: &[f64; 36], na: usize, x: &mut [f64; 6]) {
    for a in 0..na {
        let mut t = x[a];
        for b in 0..a {
            t -= s[a * 6 + b] * x[b];
        }
        x[a] = t / s[a * 6 + a];
    }
    for a in (0..na).rev() {
        let mut t = x[a];
        for b in a + 1..na {
            t -= s[b * 6 + a] * x[b];
        }
        x[a] = t / s[a * 6 + a];
    }
}

/// The layout and demand as the constrained fast path reads them.
struct Problem<'a> {
    h: Hessian<'a>,
    cols: &'a [[f64; 6]],
    g: &'a [f64],
    fmax: &'a [f64],
    rows: &'a TorqueRows,
}

/// Why a [`WheelSet`] is not the optimum's active set: the worst violated KKT condition, and
/// how to change the set for it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Violation {
    /// Nothing to change: a factor failed, or a held row or stationarity is not met.
    Fatal,
    /// A free thruster crossed this bound: hold it there.
    Fix(usize, Bound),
    /// A held bound's multiplier has the wrong sign: free the thruster.
    Release(usize),
    /// A held torque row's multiplier is negative: drop it.
    DropRow(usize),
    /// A torque row not held is violated: hold it.
    AddRow(usize),
}

impl WheelSet {
    /// Changes the set as `v` says; false for [`Violation::Fatal`].
    fn apply(&mut self, v: Violation, fmax: &[f64]) -> bool {
        match v {
            Violation::Fatal => return false,
            Violation::Fix(j, side) => {
                self.base.bounds[j] = if fmax[j] == 0.0 { Bound::Lower } else { side }
            }
            Violation::Release(j) => self.base.bounds[j] = Bound::Free,
            Violation::DropRow(r) => self.rows[r] = false,
            Violation::AddRow(r) => self.rows[r] = true,
        }
        self.base.factored = false;
        self.factored = false;
        true
    }
}

/// [`solve_on_wheel_set`], and on failure up to `repairs` changes of the set by its worst
/// violation (drop a negative multiplier's constraint, hold a crossed one), each solved and
/// checked in full again: a few steps of an active-set method from the set given.
fn solve_with_repairs(set: &mut WheelSet, p: &Problem, f: &mut [f64], repairs: usize) -> bool {
    for _ in 0..=repairs {
        match solve_on_wheel_set(set, p, f) {
            Ok(()) => return true,
            Err(v) => {
                if !set.apply(v, p.fmax) {
                    return false;
                }
            }
        }
    }
    false
}

/// The equality-constrained optimum on `set` (bounds fixed, active torque rows held as
/// equalities), written to `f`, if it satisfies every KKT condition of the problem with the
/// torque rows; else the worst violation. With no active rows this is [`solve_on_set`] (the
/// same arithmetic, so the same thrusts as without the wheels) followed by the rows'
/// feasibility check.
fn solve_on_wheel_set(set: &mut WheelSet, p: &Problem, f: &mut [f64]) -> Result<(), Violation> {
    let m = p.g.len();
    if !set.has_rows() {
        if solve_on_set(&mut set.base, &p.h, p.g, p.fmax, f) {
            // Certified without the rows: the optimum if it meets them.
            return match worst_row(set, p, f) {
                None => Ok(()),
                Some(v) => Err(v),
            };
        }
        // `solve_on_set` left ∇ and the unclamped f in place for the diagnosis, unless its
        // factor failed.
        if !set.base.factored {
            return Err(Violation::Fatal);
        }
        return Err(kkt_violation(set, p, f).unwrap_or(Violation::Fatal));
    }
    if !set.factor(p.h.rows, p.cols, m) {
        return Err(Violation::Fatal);
    }
    let (g, fmax, cols) = (p.g, p.fmax, p.cols);
    for j in 0..m {
        f[j] = match set.base.bounds[j] {
            Bound::Upper => fmax[j],
            _ => 0.0,
        };
    }
    let k = set.base.free.len();
    let na = set.active.len();
    let free = &set.base.free;
    let l = &set.base.chol[..k * k];
    // u = L⁻¹ r_F, r_F = −(g_F + H_FU f_U).
    let u = &mut set.u[..k];
    for r in 0..k {
        let i = free[r];
        let row = &p.h.rows[i * m..(i + 1) * m];
        let mut s = -g[i];
        for &j in &set.base.upper {
            s -= row[j] * fmax[j];
        }
        for (lp, up) in l[r * k..r * k + r].iter().zip(&u[..r]) {
            s -= lp * up;
        }
        u[r] = s / l[r * k + r];
    }
    // d_a = c_a − C_aU f_U; λ = S⁻¹ (Vᵀu − d).
    for (a, &row) in set.active.iter().enumerate() {
        let sign = row_sign(row);
        let mut d = p.rows.c[row];
        for &j in &set.base.upper {
            d -= sign * cols[j][3 + row % 3] * fmax[j];
        }
        set.d[a] = d;
        let va = &set.v[a * m..a * m + k];
        set.lambda[a] = va.iter().zip(u.iter()).map(|(x, y)| x * y).sum::<f64>() - d;
    }
    let mut lambda = set.lambda;
    solve_s(&set.s, na, &mut lambda);
    // f_F = L⁻ᵀ (u − V λ), then one refinement of the rows: with e = d − C_AF f_F,
    // δλ = −S⁻¹ e and δf_F = −L⁻ᵀ V δλ.
    let y = &mut set.base.y[..k];
    let back = |y: &mut [f64]| {
        for r in (0..k).rev() {
            let mut s = y[r];
            for q in r + 1..k {
                s -= l[q * k + r] * y[q];
            }
            y[r] = s / l[r * k + r];
        }
    };
    for (r, yr) in y.iter_mut().enumerate() {
        let mut s = set.u[r];
        for (a, la) in lambda.iter().enumerate().take(na) {
            s -= set.v[a * m + r] * la;
        }
        *yr = s;
    }
    back(y);
    let mut e = [0.0; 6];
    for (a, &row) in set.active.iter().enumerate() {
        let sign = row_sign(row);
        let mut s = set.d[a];
        for r in 0..k {
            s -= sign * cols[free[r]][3 + row % 3] * y[r];
        }
        e[a] = -s;
    }
    solve_s(&set.s, na, &mut e);
    for a in 0..na {
        lambda[a] += e[a];
    }
    let dy = &mut set.u[..k];
    for (r, dyr) in dy.iter_mut().enumerate() {
        let mut s = 0.0;
        for (a, ea) in e.iter().enumerate().take(na) {
            s -= set.v[a * m + r] * ea;
        }
        *dyr = s;
    }
    back(dy);
    for r in 0..k {
        f[free[r]] = y[r] + dy[r];
    }
    set.lambda = lambda;
    // KKT: ∇ = Hf + g + C_Aᵀλ, then the conditions (`kkt_violation`).
    let (grad, mag) = (&mut set.base.grad[..m], &mut set.base.mag[..m]);
    for j in 0..m {
        grad[j] = g[j];
        mag[j] = g[j].abs();
    }
    for (i, &fi) in f.iter().enumerate().take(m) {
        if fi == 0.0 && p.h.finite {
            continue;
        }
        let col = &p.h.cols[i * m..(i + 1) * m];
        for j in 0..m {
            let t = col[j] * fi;
            grad[j] += t;
            mag[j] += t.abs();
        }
    }
    for (a, &row) in set.active.iter().enumerate() {
        let sl = row_sign(row) * lambda[a];
        for j in 0..m {
            let t = cols[j][3 + row % 3] * sl;
            grad[j] += t;
            mag[j] += t.abs();
        }
    }
    if let Some(v) = kkt_violation(set, p, f) {
        return Err(v);
    }
    for j in 0..m {
        f[j] = f[j].clamp(0.0, fmax[j]);
    }
    Ok(())
}

/// The worst violated KKT condition of the unclamped `f` on `set`, with `∇ = Hf + g + C_Aᵀλ`
/// and the size of its terms in the set's scratch, or `None`: the bounds' multipliers and
/// stationarity as in [`solve_on_set`], then each held row's multiplier `λ ≥ 0` and every
/// row's feasibility (held rows met). Each violation is measured in units of its tolerance.
fn kkt_violation(set: &WheelSet, p: &Problem, f: &[f64]) -> Option<Violation> {
    let (fmax, cols, m) = (p.fmax, p.cols, p.g.len());
    let (grad, mag) = (&set.base.grad[..m], &set.base.mag[..m]);
    let mut worst: Option<(f64, Violation)> = None;
    let mut note = |amount: f64, v: Violation| {
        if amount > 1.0 && worst.is_none_or(|w| amount > w.0) {
            worst = Some((amount, v));
        }
    };
    for j in 0..m {
        let gj = grad[j];
        let tol = KKT_TOLERANCE * mag[j].max(f64::MIN_POSITIVE);
        match set.base.bounds[j] {
            Bound::Lower if fmax[j] == 0.0 => {}
            Bound::Lower => note(-gj / tol, Violation::Release(j)),
            Bound::Upper => note(gj / tol, Violation::Release(j)),
            Bound::Free => {
                let slack = (KKT_TOLERANCE * fmax[j]).max(f64::MIN_POSITIVE);
                if gj.abs() > tol {
                    return Some(Violation::Fatal);
                }
                note(-f[j] / slack, Violation::Fix(j, Bound::Lower));
                note((f[j] - fmax[j]) / slack, Violation::Fix(j, Bound::Upper));
            }
        }
    }
    if set.has_rows() {
        // A multiplier counts as non-negative to within the value at which its largest term
        // `λ C_aj` is the tolerance of the largest gradient.
        let grad_scale = mag.iter().fold(0.0f64, |x, y| x.max(*y));
        for (a, &row) in set.active.iter().enumerate() {
            let c_max = cols
                .iter()
                .fold(0.0f64, |x, col| x.max(col[3 + row % 3].abs()));
            let tol = KKT_TOLERANCE * grad_scale / c_max.max(f64::MIN_POSITIVE);
            if !p.rows.equality(row) {
                note(-set.lambda[a] / tol, Violation::DropRow(row));
            }
        }
    }
    for r in 0..6 {
        let (t, tmag) = TorqueRows::row(cols, f, r);
        let tol = p.rows.tolerance(r, tmag).max(f64::MIN_POSITIVE);
        if set.rows[r] {
            if (t - p.rows.c[r]).abs() > tol {
                return Some(Violation::Fatal);
            }
        } else {
            note((t - p.rows.c[r]) / tol, Violation::AddRow(r));
        }
    }
    worst.map(|w| w.1)
}

/// The most violated torque row at `f` (none held), if any.
fn worst_row(set: &WheelSet, p: &Problem, f: &[f64]) -> Option<Violation> {
    debug_assert!(!set.has_rows());
    let mut worst: Option<(f64, Violation)> = None;
    for r in 0..6 {
        let (t, tmag) = TorqueRows::row(p.cols, f, r);
        let amount = (t - p.rows.c[r]) / p.rows.tolerance(r, tmag).max(f64::MIN_POSITIVE);
        if amount > 1.0 && worst.is_none_or(|w| amount > w.0) {
            worst = Some((amount, Violation::AddRow(r)));
        }
    }
    worst.map(|w| w.1)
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
    /// Clarabel with the wheels' torque rows, built at the first allocation that needs it.
    wheel_solver: Option<DefaultSolver<f64>>,
    /// The `b` last handed to `wheel_solver`.
    wheel_b: Vec<f64>,
    /// Whether the last Clarabel solve was `wheel_solver`'s.
    last_wheel: bool,
    main: ActiveSet,
    reach: ActiveSet,
    /// The constrained problem's active sets: the objective's and the reach check's.
    wheel_main: WheelSet,
    wheel_reach: WheelSet,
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
        a.wheel_main = self.wheel_main.clone();
        a.wheel_reach = self.wheel_reach.clone();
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
/// and the linear term `q`; with `rows` (the columns of `[B_F; B_τ]` and the torque rows'
/// right-hand side `c`), the six torque rows are appended: `A = [−I; I; B_τ; −B_τ]`,
/// `b = [0; f_max; c]`.
fn build_solver(
    h: &[f64],
    weights: &AllocationWeights,
    max_thrust: &[f64],
    q: &[f64],
    rows: Option<(&[[f64; 6]], &[f64; 6])>,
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
    let (a, b, n) = match rows {
        // A = [−I; I]: column j holds −1 at row j and +1 at row m + j.
        None => (
            CscMatrix::new(
                2 * m,
                m,
                (0..=m).map(|j| 2 * j).collect(),
                (0..m).flat_map(|j| [j, m + j]).collect(),
                (0..m).flat_map(|_| [-1.0, 1.0]).collect(),
            ),
            constraint_bounds(max_thrust),
            2 * m,
        ),
        // A = [−I; I; B_τ; −B_τ]: column j adds (B_τ)_ij at row 2m + i and its negative at
        // row 2m + 3 + i (exact zeros left out).
        Some((cols, c)) => {
            let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
            for (j, col) in cols.iter().enumerate() {
                rowval.extend([j, m + j]);
                nzval.extend([-1.0, 1.0]);
                for r in 0..6 {
                    let v = row_sign(r) * col[3 + r % 3];
                    if v != 0.0 {
                        rowval.push(2 * m + r);
                        nzval.push(v);
                    }
                }
                colptr.push(rowval.len());
            }
            (
                CscMatrix::new(2 * m + 6, m, colptr, rowval, nzval),
                wheel_constraint_bounds(max_thrust, c),
                2 * m + 6,
            )
        }
    };
    DefaultSolver::new(&p, q, &a, &b, &[NonnegativeConeT(n)], clarabel_settings())
        .map_err(|e| AllocatorError::Solver(e.to_string()))
}

/// `b = [0; f_max; c]` of the constraints `[−I; I; B_τ; −B_τ] f ≤ b`.
fn wheel_constraint_bounds(max_thrust: &[f64], c: &[f64; 6]) -> Vec<f64> {
    let mut b = constraint_bounds(max_thrust);
    b.extend_from_slice(c);
    b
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
        let solver = build_solver(&h, weights, &max_thrust, &q, None)?;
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
            wheel_solver: None,
            wheel_b: Vec::new(),
            last_wheel: false,
            main: ActiveSet::all_off(m),
            reach: ActiveSet::all_off(m),
            wheel_main: WheelSet::all_off(m),
            wheel_reach: WheelSet::all_off(m),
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

    /// Each thruster's limit now \[N\] (the layout's, or as [`Allocator::set_max_thrust`]
    /// changed it).
    pub fn max_thrusts(&self) -> &[f64] {
        &self.max_thrust
    }

    /// The thrust of every thruster from the last allocation \[N\].
    pub fn thrusts(&self) -> &[f64] {
        &self.thrust
    }

    /// Clarabel's own iterate from its last solve, before the polish \[N\] (the solver with
    /// the wheels' torque rows if that was the last one used).
    pub fn clarabel_iterate(&self) -> &[f64] {
        match (&self.wheel_solver, self.last_wheel) {
            (Some(w), true) => &w.solution.x,
            _ => &self.solver.solution.x,
        }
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
        for set in [&mut self.wheel_main, &mut self.wheel_reach] {
            set.base.factored = false;
            set.factored = false;
        }
        // The wheels' solver gets its new b at its next solve (`wheel_clarabel`).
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
        self.allocate_with(force_b_n, torque_b_nm, None, true)
    }

    /// [`Allocator::allocate`] with the wheels' constraint when `wheels` is given
    /// (torque-first allocation, module docs): the thrusters' torque `B_τ f` must leave every
    /// wheel within its range, `min ≤ command − B_τ f ≤ max` per body axis, and force is
    /// given up before pointing. `None`, or a constraint that today's optimum already meets,
    /// gives exactly [`Allocator::allocate`]'s thrusts. If even `f = 0` overloads a wheel
    /// (`command` outside `[min, max]` on some axis), the thrusters are also asked for the
    /// part outside, the rows are taken about the part inside, and
    /// [`AllocationResult::wheels_overloaded`] says so. A `wheels`
    /// with a non-finite entry fails the period like a non-finite demand.
    pub fn allocate_with_wheels(
        &mut self,
        force_b_n: &Vector3<f64>,
        torque_b_nm: &Vector3<f64>,
        wheels: Option<&WheelTorque>,
    ) -> AllocationResult {
        self.allocate_with(force_b_n, torque_b_nm, wheels, true)
    }

    /// [`Allocator::allocate`] without the fast path: Clarabel solves every time (for checks
    /// and benchmarks).
    pub fn allocate_with_clarabel(
        &mut self,
        force_b_n: &Vector3<f64>,
        torque_b_nm: &Vector3<f64>,
    ) -> AllocationResult {
        self.allocate_with(force_b_n, torque_b_nm, None, false)
    }

    /// [`Allocator::allocate_with_wheels`] without the fast path: Clarabel solves the problem
    /// without the torque rows, and, if its optimum overloads a wheel, Clarabel with them (for
    /// checks and benchmarks).
    pub fn allocate_with_wheels_clarabel(
        &mut self,
        force_b_n: &Vector3<f64>,
        torque_b_nm: &Vector3<f64>,
        wheels: Option<&WheelTorque>,
    ) -> AllocationResult {
        self.allocate_with(force_b_n, torque_b_nm, wheels, false)
    }

    fn allocate_with(
        &mut self,
        force_b_n: &Vector3<f64>,
        torque_b_nm: &Vector3<f64>,
        wheels: Option<&WheelTorque>,
        try_fast: bool,
    ) -> AllocationResult {
        self.stats.solves += 1;
        let mut demand = [
            force_b_n.x,
            force_b_n.y,
            force_b_n.z,
            torque_b_nm.x,
            torque_b_nm.y,
            torque_b_nm.z,
        ];
        let finite = demand.iter().all(|v| v.is_finite())
            && wheels.is_none_or(|w| {
                [w.command_b_nm, w.min_b_nm, w.max_b_nm]
                    .iter()
                    .all(|v| v.iter().all(|c| c.is_finite()))
            });
        // The torque rows. On an axis where even f = 0 overloads the wheel, the wheel takes
        // what it can of its share and the thrusters are asked for the rest; that axis's rows
        // are moved out of the thrusters' reach.
        let mut overloaded = false;
        let rows = match wheels {
            Some(w) if finite => {
                let rows = TorqueRows::new(w);
                if rows.zero_feasible() {
                    Some(rows)
                } else {
                    overloaded = true;
                    self.stats.wheel_limit_infeasible += 1;
                    let mut relaxed = *w;
                    for i in 0..3 {
                        let (cmd, lo, hi) = (w.command_b_nm[i], w.min_b_nm[i], w.max_b_nm[i]);
                        if lo <= cmd && cmd <= hi {
                            continue;
                        }
                        demand[3 + i] = cmd - (cmd - demand[3 + i]).max(lo).min(hi);
                        let reach: f64 = (self.cols.iter().zip(&self.max_thrust))
                            .map(|(c, f)| c[3 + i].abs() * f)
                            .sum();
                        relaxed.min_b_nm[i] = cmd - reach;
                        relaxed.max_b_nm[i] = cmd + reach;
                    }
                    Some(TorqueRows::new(&relaxed))
                }
            }
            _ => None,
        };
        let mut fast = false;
        let mut limited = false;
        let solved = finite && {
            self.linear_term(&demand, true);
            match &rows {
                None => {
                    fast = try_fast && self.fast_path(true);
                    fast || self.clarabel(true)
                }
                Some(rows) => match self.solve_with_rows(rows, true, try_fast) {
                    Some((f, l)) => {
                        (fast, limited) = (f, l);
                        true
                    }
                    None => false,
                },
            }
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
                wheels_overloaded: overloaded,
                wheel_limited: false,
            };
        }
        if fast {
            self.stats.fast_path_solves += 1;
        }
        if limited {
            self.stats.wheel_limited += 1;
        }
        self.thrust.copy_from_slice(&self.f);
        let w = self.wrench(&self.thrust);
        let (fr, tr) = residuals(&w, &demand);
        // The certificate proves no thrust in the box meets the demand, so none within the
        // torque rows does either: it holds with the wheels too.
        let attainable = self.meets(fr, tr)
            || (!self.out_of_reach(&w, &demand) && {
                // The fuel price moved the optimum off an attainable demand, or the demand is
                // just out of reach: the nearest wrench the thrusters can make (within the
                // wheels' constraint), fuel aside. If even that cannot be solved, nothing
                // proves the demand out of reach.
                self.linear_term(&demand, false);
                let solved = match &rows {
                    None => self.fast_path(false) || self.clarabel(false),
                    Some(rows) => self.solve_with_rows(rows, false, true).is_some(),
                };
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
            wheels_overloaded: overloaded,
            wheel_limited: limited,
        }
    }

    /// Solves the objective (`main`) or the reach check with the torque rows, `g` already
    /// set; on success the optimum is in `self.f` and the answer is (whether the fast path
    /// gave it, whether a torque row is active). Today's optimum first: if it meets the rows
    /// it is the answer, bit for bit. For the objective: today's cached set, the constrained
    /// cached set, today's Clarabel (unless today's cached set already proved its optimum
    /// overloads a wheel), then Clarabel with the rows. For the reach check (only its status
    /// matters): the two cached sets, then Clarabel with the rows.
    fn solve_with_rows(
        &mut self,
        rows: &TorqueRows,
        main: bool,
        try_fast: bool,
    ) -> Option<(bool, bool)> {
        let mut violates = false;
        if try_fast {
            if self.fast_path(main) {
                if rows.feasible(&self.cols, &self.f) {
                    return Some((true, false));
                }
                violates = true;
            }
            if let Some(limited) = self.wheel_fast_path(main, rows) {
                return Some((true, limited));
            }
        }
        // (`clarabel` leaves `g` as it is: the constrained solve below reads the same one.)
        if main && !violates && self.clarabel(true) && rows.feasible(&self.cols, &self.f) {
            return Some((false, false));
        }
        self.wheel_clarabel(main, rows)
            .map(|limited| (false, limited))
    }

    /// Tries the cached constrained active set (if it holds a torque row: without, it is
    /// today's problem, tried first), with up to [`FAST_REPAIRS`] repairs; on success the
    /// optimum is in `self.f` and the answer is whether a torque row is active.
    fn wheel_fast_path(&mut self, main: bool, rows: &TorqueRows) -> Option<bool> {
        let set = if main {
            &mut self.wheel_main
        } else {
            &mut self.wheel_reach
        };
        if !set.has_rows() {
            return None;
        }
        let p = Problem {
            h: Hessian {
                rows: &self.h,
                cols: &self.h_cols,
                finite: self.h_finite,
            },
            cols: &self.cols,
            g: &self.g,
            fmax: &self.max_thrust,
            rows,
        };
        solve_with_repairs(set, &p, &mut self.f, FAST_REPAIRS).then(|| set.has_rows())
    }

    /// Clarabel with the torque rows (built at its first use, `q = σg`, `b` updated when the
    /// limits or the wheels changed), then the polish on its active set. Some(whether a torque
    /// row is active) if the result in `self.f` is usable; rebuilt once around the demand at
    /// hand if not, like [`Allocator::clarabel`].
    fn wheel_clarabel(&mut self, main: bool, rows: &TorqueRows) -> Option<bool> {
        self.stats.clarabel_solves += 1;
        self.last_wheel = true;
        let scale = clarabel_scale(&self.weights);
        self.q
            .iter_mut()
            .zip(&self.g)
            .for_each(|(q, g)| *q = g * scale);
        let b = wheel_constraint_bounds(&self.max_thrust, &rows.c);
        let ready = match &mut self.wheel_solver {
            Some(solver) => {
                (b == self.wheel_b || solver.update_b(&b).is_ok())
                    && solver.update_q(&self.q).is_ok()
            }
            None => false,
        };
        if ready {
            self.wheel_b.clone_from(&b);
            let solver = self.wheel_solver.as_mut().expect("ready");
            solver.solve();
            if let Some(limited) = self.wheel_polish(main, rows) {
                return Some(limited);
            }
            self.stats.clarabel_rebuilds += 1;
            self.stats.clarabel_solves += 1;
        }
        // First use, or a solve it gave up on: build it around this demand (kept from here on).
        let solver = build_solver(
            &self.h,
            &self.weights,
            &self.max_thrust,
            &self.q,
            Some((&self.cols, &rows.c)),
        )
        .ok()?;
        self.wheel_b = b;
        self.wheel_solver.insert(solver).solve();
        self.wheel_polish(main, rows)
    }

    /// [`Allocator::polish`] for Clarabel with the torque rows: the thrusters' bounds and the
    /// torque rows (the more active of each axis's two) ordered together by Tapia's indicator,
    /// each leading `k` of them tried as the active set. Some(whether a torque row is active)
    /// if the result in `self.f` is usable: certified, or Clarabel's iterate (clipped to the
    /// bounds; then a row counts as active) from a `Solved` / `AlmostSolved` run.
    fn wheel_polish(&mut self, main: bool, rows: &TorqueRows) -> Option<bool> {
        let sol = &self.wheel_solver.as_ref()?.solution;
        let m = self.max_thrust.len();
        let usable = clipped_iterate(sol, 2 * m + 6, &self.max_thrust, &mut self.f)?;
        // Item n < m: thruster n at `side`; item m + i: torque row i (side Lower) or 3 + i
        // (side Upper).
        let ratio = |r: usize| sol.s[r] / sol.z[r].max(f64::MIN_POSITIVE);
        let mut order: Vec<(f64, usize, Bound)> = bound_order(sol, &self.max_thrust)
            .into_iter()
            .chain((0..3).map(|i| {
                let (lo, up) = (ratio(2 * m + i), ratio(2 * m + 3 + i));
                if lo <= up {
                    (lo, m + i, Bound::Lower)
                } else {
                    (up, m + i, Bound::Upper)
                }
            }))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let usual = order.iter().take_while(|o| o.0 < 1.0).count();
        let set = if main {
            &mut self.wheel_main
        } else {
            &mut self.wheel_reach
        };
        let mut active = [false; 6];
        let mut adopt = |k: usize, bounds: &mut [Bound], set: &mut WheelSet| {
            active = [false; 6];
            for (r, &(_, n, side)) in order.iter().enumerate() {
                if n < m {
                    bounds[n] = if r < k { side } else { Bound::Free };
                } else if r < k {
                    active[if side == Bound::Lower {
                        n - m
                    } else {
                        n - m + 3
                    }] = true;
                }
            }
            set.set(bounds, &active);
        };
        let p = Problem {
            h: Hessian {
                rows: &self.h,
                cols: &self.h_cols,
                finite: self.h_finite,
            },
            cols: &self.cols,
            g: &self.g,
            fmax: &self.max_thrust,
            rows,
        };
        for k in std::iter::once(usual).chain((0..=m + 3).filter(|&k| k != usual)) {
            adopt(k, &mut self.bounds, set);
            if solve_with_repairs(set, &p, &mut self.trial, POLISH_REPAIRS) {
                self.f.copy_from_slice(&self.trial);
                self.stats.polished += 1;
                return Some(set.has_rows());
            }
        }
        adopt(usual, &mut self.bounds, set);
        usable.then_some(true)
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
        self.last_wheel = false;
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
        match build_solver(&self.h, &self.weights, &self.max_thrust, &self.q, None) {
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
        let Some(usable) = clipped_iterate(sol, 2 * m, &self.max_thrust, &mut self.f) else {
            return false;
        };
        // Bound j is the more likely active the smaller its slack/multiplier ratio (Tapia's
        // indicator): order the thrusters by their smaller ratio, and try as active sets the
        // k most active bounds for every k, starting from the usual rule (ratio < 1).
        let mut order = bound_order(sol, &self.max_thrust);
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
/// Clarabel's iterate clipped to the bounds into `f`, and whether its run counts as usable
/// (`Solved` or `AlmostSolved`); `None` if it is not finite or not of `rows` constraints.
fn clipped_iterate(
    sol: &DefaultSolution<f64>,
    rows: usize,
    max_thrust: &[f64],
    f: &mut [f64],
) -> Option<bool> {
    let m = max_thrust.len();
    let whole = sol.x.len() == m && sol.s.len() == rows && sol.z.len() == rows;
    if !whole
        || !sol
            .x
            .iter()
            .chain(&sol.s)
            .chain(&sol.z)
            .all(|v| v.is_finite())
    {
        return None;
    }
    for j in 0..m {
        f[j] = sol.x[j].clamp(0.0, max_thrust[j]);
    }
    Some(matches!(
        sol.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ))
}

/// Each thruster's more likely active bound by Tapia's indicator (slack/multiplier, the
/// smaller of its two; a failed thruster first, off).
fn bound_order(sol: &DefaultSolution<f64>, max_thrust: &[f64]) -> Vec<(f64, usize, Bound)> {
    let m = max_thrust.len();
    let ratio = |r: usize| sol.s[r] / sol.z[r].max(f64::MIN_POSITIVE);
    (0..m)
        .map(|j| {
            let (lo, up) = (ratio(j), ratio(m + j));
            if max_thrust[j] == 0.0 {
                (f64::NEG_INFINITY, j, Bound::Lower)
            } else if lo <= up {
                (lo, j, Bound::Lower)
            } else {
                (up, j, Bound::Upper)
            }
        })
        .collect()
}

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
        self.allocate_with_wheels(
            &demand.force_b_n,
            &demand.torque_b_nm,
            demand.wheels.as_ref(),
        )
    }
}
