//! The fast path (DESIGN.md §4, §9): an active set — each thruster off, free or at its limit,
//! and with the wheels' torque rows the rows held as equalities — solved as an equality-
//! constrained problem and certified by every KKT condition of the full problem, so that
//! Clarabel is skipped when the previous period's set still holds, and used again to polish
//! Clarabel's iterate.
//!
//! **Frames and units.** Body axes `B`; thrusts \[N\], torque rows [N·m]; gradients in the
//! objective's units per newton.
//!
//! **Equations** (the parent module's docs, "Fast path"). On the free thrusters
//! `H_FF f_F = −(g_F + H_FU f_max,U)` by Cholesky of `H_FF`; with active torque rows the
//! range-space method `u = L⁻¹ r_F`, `V = L⁻¹ C_AFᵀ`, `S = VᵀV`, `λ = S⁻¹(Vᵀu − d)`,
//! `f_F = L⁻ᵀ(u − Vλ)` with one refinement of the rows; the KKT check of
//! `∇ = Hf + g + C_Aᵀλ`, the bounds, the multipliers' signs and the rows, each to
//! [`KKT_TOLERANCE`] relative to the size of its terms; a failed set changed by its worst
//! violation, up to [`FAST_REPAIRS`] times here (the polish allows more).
//!
//! **Limits.** A set is only ever certified or rejected: nothing here finds the optimum from
//! scratch (that is Clarabel's job, `solve`). With `w_τ = 0` the certified optimum is fixed
//! only to about `KKT_TOLERANCE·|∇|/ε` along directions of curvature `ε`.

use super::problem::{Hessian, KKT_TOLERANCE, TorqueRows, row_sign};

/// Changes of the cached active set the constrained fast path may try (module docs).
pub(super) const FAST_REPAIRS: usize = 3;

/// Where a thruster sits in an active set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Bound {
    /// Off: `f = 0`.
    Lower,
    /// Strictly inside its limits.
    Free,
    /// At its limit: `f = f_max`.
    Upper,
}

/// An active set and the Cholesky factor of the free block of `H` it was factored for.
#[derive(Clone, Debug)]
pub(super) struct ActiveSet {
    bounds: Vec<Bound>,
    free: Vec<usize>,
    /// The thrusters at their limit, in order; valid when `factored`.
    upper: Vec<usize>,
    /// Lower-triangular factor, `free.len()²`, row-major, and the reciprocals of its diagonal
    /// (the substitutions multiply by them: a division's latency is several multiplications');
    /// valid when `factored`.
    chol: Vec<f64>,
    inv_diag: Vec<f64>,
    pub(super) factored: bool,
    /// Scratch of [`solve_on_set`], `m` long each (every entry is written before it is read,
    /// so nothing is cleared between solves).
    y: Vec<f64>,
    grad: Vec<f64>,
    mag: Vec<f64>,
}

impl ActiveSet {
    pub(super) fn all_off(m: usize) -> ActiveSet {
        ActiveSet {
            bounds: vec![Bound::Lower; m],
            free: Vec::with_capacity(m),
            upper: Vec::with_capacity(m),
            chol: vec![0.0; m * m],
            inv_diag: vec![0.0; m],
            factored: false,
            y: vec![0.0; m],
            grad: vec![0.0; m],
            mag: vec![0.0; m],
        }
    }

    /// Becomes a copy of `other`, factor included, in the memory it has.
    fn copy_from(&mut self, other: &ActiveSet) {
        self.bounds.clone_from(&other.bounds);
        self.free.clone_from(&other.free);
        self.upper.clone_from(&other.upper);
        self.chol.clone_from(&other.chol);
        self.inv_diag.clone_from(&other.inv_diag);
        self.factored = other.factored;
    }

    /// Adopt `bounds`, keeping the factor if nothing changed.
    pub(super) fn set(&mut self, bounds: &[Bound]) {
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
        for r in 0..k {
            self.inv_diag[r] = 1.0 / l[r * k + r];
        }
        self.factored = true;
        true
    }
}

/// An active set of the constrained problem: the thrusters' bounds ([`ActiveSet`], with the
/// Cholesky factor `L` of the free block of `H`) and the torque rows held as equalities, with
/// `V = L⁻¹ C_AFᵀ` and the Cholesky factor of `S = VᵀV = C_AF H_FF⁻¹ C_AFᵀ`.
#[derive(Clone, Debug)]
pub(super) struct WheelSet {
    pub(super) base: ActiveSet,
    rows: [bool; 6],
    /// The active rows, in order; valid when `factored`.
    active: Vec<usize>,
    /// `V`, column `a` at `v[a m .. a m + k]`; valid when `factored`.
    v: Vec<f64>,
    /// Lower-triangular factor of `S`, 6×6 row-major (the leading `active.len()`² used).
    s: [f64; 36],
    pub(super) factored: bool,
    /// Scratch: `u = L⁻¹ r_F`, the row multipliers `λ` and right-hand sides `d`.
    u: Vec<f64>,
    lambda: [f64; 6],
    d: [f64; 6],
}

impl WheelSet {
    pub(super) fn all_off(m: usize) -> WheelSet {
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

    pub(super) fn has_rows(&self) -> bool {
        self.rows.iter().any(|&r| r)
    }

    /// Adopt `bounds` and `rows`, keeping the factors if nothing changed.
    pub(super) fn set(&mut self, bounds: &[Bound], rows: &[bool; 6]) {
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
pub(super) struct Problem<'a> {
    pub(super) h: Hessian<'a>,
    pub(super) cols: &'a [[f64; 6]],
    pub(super) g: &'a [f64],
    pub(super) fmax: &'a [f64],
    pub(super) rows: &'a TorqueRows,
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
pub(super) fn solve_with_repairs(
    set: &mut WheelSet,
    p: &Problem,
    f: &mut [f64],
    repairs: usize,
) -> bool {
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

/// [`solve_on_set`] on `set`, and on failure up to `repairs` changes of its bounds by the worst
/// violation, as [`solve_with_repairs`] does (`p.rows` is [`TorqueRows::none`]: the bounds
/// alone), with `scratch` for the trial sets. On success the optimum is in `f` and the set
/// certified replaces `set`: the same set, so the same thrusts, as Clarabel's polish would
/// certify (the problem is strictly convex).
pub(super) fn solve_bounds_with_repairs(
    set: &mut ActiveSet,
    scratch: &mut WheelSet,
    p: &Problem,
    f: &mut [f64],
    repairs: usize,
) -> bool {
    scratch.base.copy_from(set);
    scratch.rows = [false; 6];
    scratch.factored = false;
    if solve_with_repairs(scratch, p, f, repairs) {
        set.copy_from(&scratch.base);
        true
    } else {
        false
    }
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
    let inv_diag = &set.base.inv_diag[..k];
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
        u[r] = s * inv_diag[r];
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
            y[r] = s * inv_diag[r];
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

/// The equality-constrained optimum on `set` (thrusters off at 0, at limit at `f_max`, the free
/// ones from `H_FF f_F = −(g_F + H_FU f_max,U)`), written to `f`, if it satisfies every KKT
/// condition of the bounded problem.
pub(super) fn solve_on_set(
    set: &mut ActiveSet,
    h: &Hessian,
    g: &[f64],
    fmax: &[f64],
    f: &mut [f64],
) -> bool {
    let m = g.len();
    if !set.factor(h.rows, m) {
        return false;
    }
    for ((fj, &fmax_j), bound) in f.iter_mut().zip(fmax).zip(&set.bounds) {
        *fj = match bound {
            Bound::Upper => fmax_j,
            _ => 0.0,
        };
    }
    let k = set.free.len();
    if k > 0 {
        // rhs = −(g_F + H_FU f_U), then forward and back substitution with L Lᵀ.
        let l = &set.chol[..k * k];
        let inv_diag = &set.inv_diag[..k];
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
            y[r] = s * inv_diag[r];
        }
        for r in (0..k).rev() {
            let mut s = y[r];
            for p in r + 1..k {
                s -= l[p * k + r] * y[p];
            }
            y[r] = s * inv_diag[r];
        }
        for r in 0..k {
            f[set.free[r]] = y[r];
        }
    }
    // KKT: bounds, multiplier signs, stationarity. ∇_j = g_j + Σ_i H_ji f_i, summed over i in
    // order for every j at once (column by column of H). A thrust of exactly zero adds ±0 to
    // every ∇_j and nothing to its magnitude when H is finite; the tests below compare ∇_j
    // with ±tol and cannot tell −0 from +0, so such a column is skipped.
    // (Slices of one length zipped, so the loops carry no bounds checks; the order of every
    // sum is as written.)
    let (grad, mag) = (&mut set.grad[..m], &mut set.mag[..m]);
    let (f, fmax, g) = (&mut f[..m], &fmax[..m], &g[..m]);
    for ((gr, mg), &gj) in grad.iter_mut().zip(mag.iter_mut()).zip(g) {
        *gr = gj;
        *mg = gj.abs();
    }
    for (&fi, col) in f.iter().zip(h.cols.chunks_exact(m)) {
        if fi == 0.0 && h.finite {
            continue;
        }
        for ((gr, mg), &c) in grad.iter_mut().zip(mag.iter_mut()).zip(col) {
            let t = c * fi;
            *gr += t;
            *mg += t.abs();
        }
    }
    for (((&grad, &mag), (&fj, &fmax_j)), bound) in grad
        .iter()
        .zip(mag.iter())
        .zip(f.iter().zip(fmax))
        .zip(&set.bounds)
    {
        let tol = KKT_TOLERANCE * mag.max(f64::MIN_POSITIVE);
        let ok = match bound {
            // A failed thruster (0 ≤ f ≤ 0) has both bounds active: either sign will do.
            Bound::Lower if fmax_j == 0.0 => true,
            Bound::Lower => grad >= -tol,
            Bound::Upper => grad <= tol,
            Bound::Free => {
                let slack = KKT_TOLERANCE * fmax_j;
                grad.abs() <= tol && fj >= -slack && fj <= fmax_j + slack
            }
        };
        if !ok {
            return false;
        }
    }
    for (fj, &fmax_j) in f.iter_mut().zip(fmax) {
        *fj = fj.clamp(0.0, fmax_j);
    }
    true
}
