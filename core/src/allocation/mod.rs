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
//! so Clarabel is skipped. A set that fails is changed by its worst violation (a negative
//! multiplier's bound released, a crossed bound held), up to 3 times (`FAST_REPAIRS`), each
//! certified in full again, before Clarabel is called: a change of which thrusters fire costs a
//! few equality solves rather than an interior-point solve (and it gives the set Clarabel's
//! polish would certify, so the same thrusts, where that polish succeeds).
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
//!
//! **Files.** The problem — the layout, the weights, their checks, the reach of a layout and
//! the torque rows (`problem`); the fast path's active sets and their KKT certificate (`fast`);
//! Clarabel, its set-up and the polish of its iterate (`solve`); the statuses, results and
//! counters (`status`); the allocator that runs them each period (here).

/// The problem the fast path reads — `H`, the layout's columns, the limits, the current `g` —
/// with the torque rows `$rows`, borrowed field by field from the allocator `$a` (so that one of
/// its active sets can be borrowed mutably beside it).
macro_rules! fast_problem {
    ($a:expr, $rows:expr) => {
        Problem {
            h: Hessian {
                rows: &$a.h,
                cols: &$a.h_cols,
                finite: $a.h_finite,
            },
            cols: &$a.cols,
            g: &$a.g,
            fmax: &$a.max_thrust,
            rows: $rows,
        }
    };
}

mod fast;
mod problem;
mod solve;
mod status;

pub use problem::{
    AllocationWeights, AllocatorError, AttitudeActuator, DEFAULT_ARM_M, DEFAULT_CANT_DEG,
    DEFAULT_ISP_S, DEFAULT_MAX_THRUST_N, G0_M_S2, KKT_TOLERANCE, MAX_CONDITIONING, MAX_THRUSTERS,
    Thruster, conditioning_warning, default_layout, unreachable_force_direction,
    validate_thrusters, validate_weights,
};
pub use status::{ATTAINABLE_TOLERANCE, AllocationResult, AllocationStats, AllocationStatus};

use crate::chain::{Demand, Stage, Tick};
use clarabel::solver::DefaultSolver;
use fast::{
    ActiveSet, Bound, FAST_REPAIRS, Problem, WheelSet, solve_bounds_with_repairs, solve_on_set,
    solve_with_repairs,
};
use nalgebra::Vector3;
use problem::{Hessian, TorqueRows};
use solve::{build_solver, clarabel_scale, constraint_bounds};
use status::residuals;

/// What the wheels must still deliver (defined with the demand it belongs to).
pub use crate::chain::WheelTorque;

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
    /// Scratch for the repairs of `main` and `reach`.
    repair: WheelSet,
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
            repair: WheelSet::all_off(m),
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

    /// Each thruster's column of `[B_F; B_τ]`: its force `d` and torque `ρ × d` per newton,
    /// body axes.
    pub fn wrench_columns(&self) -> &[[f64; 6]] {
        &self.cols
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
        // An idle thruster adds ±0 to sums that start at +0: nothing.
        for (col, fj) in self.cols.iter().zip(f).filter(|(_, fj)| **fj != 0.0) {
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
        let p = fast_problem!(self, rows);
        solve_with_repairs(set, &p, &mut self.f, FAST_REPAIRS).then(|| set.has_rows())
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

    /// Tries the cached active set of the objective (`main`) or of the reach check and, if it
    /// fails, up to [`FAST_REPAIRS`] changes of its bounds (torque rows aside), each certified
    /// in full; on success the optimum is in `self.f` and the set certified is kept for the
    /// next period.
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
        if solve_on_set(set, &h, &self.g, &self.max_thrust, &mut self.f) {
            return true;
        }
        let rows = TorqueRows::none();
        let p = fast_problem!(self, &rows);
        solve_bounds_with_repairs(set, &mut self.repair, &p, &mut self.f, FAST_REPAIRS)
    }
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
