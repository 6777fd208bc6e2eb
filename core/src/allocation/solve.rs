//! Clarabel, the solver of record (DESIGN.md §4, §9): its problem in DESIGN.md's form, its
//! settings, one solve per call, and the polish that turns its iterate into the exact optimum
//! by the fast path's certified equality solve on the active set the iterate indicates.
//!
//! **Frames and units.** Body axes `B`; thrusts \[N\], torque rows [N·m]; the objective
//! handed to Clarabel is scaled by `σ = 10¹²/max(w_F, w_τ)` (same minimiser).
//!
//! **Equations** (the parent module's docs, "Solvers" and "Polish"). `P` = upper triangle of
//! `σH`, `q = σg`, `A = [−I; I]`, `b = [0; f_max]`, one `NonnegativeConeT(2m)`; with the torque
//! rows `A = [−I; I; B_τ; −B_τ]`, `b = [0; f_max; c]`, `NonnegativeConeT(2m + 6)`; presolve
//! off, relative gap tolerance 1e-10, at most 100 iterations. The polish orders the bounds (and
//! the rows) by Tapia's indicator `s/z` and tries the `k` most active as the set, the usual `k`
//! (ratio < 1) first, each repaired up to [`POLISH_REPAIRS`] times with the rows.
//!
//! **Limits.** Clarabel equilibrates its data only at set-up: a solve it gives up on is
//! repeated once with a solver rebuilt around the demand at hand. Without a certified set its
//! iterate, clipped to the bounds, meets the rows only to Clarabel's accuracy.

use super::Allocator;
use super::fast::{Bound, Problem, WheelSet, solve_on_set, solve_with_repairs};
use super::problem::{AllocationWeights, AllocatorError, Hessian, TorqueRows, row_sign};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolution, DefaultSolver, IPSolver,
    SolverStatus, SupportedConeT::NonnegativeConeT,
};

/// Changes of each candidate active set the constrained polish may try (module docs).
const POLISH_REPAIRS: usize = 6;

/// The factor the objective is multiplied by for Clarabel (module docs): Clarabel's gap test is
/// `gap / max(1, |cost|)`, absolute below 1; scaled, every demand above about a micronewton is
/// judged relatively. The minimiser is unchanged.
pub(super) fn clarabel_scale(w: &AllocationWeights) -> f64 {
    1e12 / w.force_weight.max(w.torque_weight)
}

/// Clarabel's problem in DESIGN.md's form for `H` (scaled by [`clarabel_scale`]), the limits
/// and the linear term `q`; with `rows` (the columns of `[B_F; B_τ]` and the torque rows'
/// right-hand side `c`), the six torque rows are appended: `A = [−I; I; B_τ; −B_τ]`,
/// `b = [0; f_max; c]`.
pub(super) fn build_solver(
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
pub(super) fn constraint_bounds(max_thrust: &[f64]) -> Vec<f64> {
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
    /// Clarabel with the torque rows (built at its first use, `q = σg`, `b` updated when the
    /// limits or the wheels changed), then the polish on its active set. Some(whether a torque
    /// row is active) if the result in `self.f` is usable; rebuilt once around the demand at
    /// hand if not, like [`Allocator::clarabel`].
    pub(super) fn wheel_clarabel(&mut self, main: bool, rows: &TorqueRows) -> Option<bool> {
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
        let p = fast_problem!(self, rows);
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

    /// Solves with Clarabel (`q = σg`), then polishes on the active set its iterate suggests.
    /// A KKT-certified polish is the optimum whatever Clarabel's status; otherwise Clarabel's
    /// iterate is used if it reports `Solved` or `AlmostSolved`. False if neither holds.
    pub(super) fn clarabel(&mut self, main: bool) -> bool {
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
