//! Thrust allocation against independent truth.
//!
//! Sources of truth and tolerances:
//! * **A second QP algorithm.** [`reference`] is a primal active-set method (Nocedal & Wright,
//!   *Numerical Optimization*, 2nd ed., Algorithm 16.3) for the same bounded QP, written here
//!   from the textbook with nalgebra's dense Cholesky. It starts at `f = 0` and walks vertices
//!   and faces, so it shares nothing with Clarabel's interior-point iteration nor with the
//!   allocator's one-shot fast path. The tolerances: objective equal to 1e-8 relative,
//!   `f` equal to 1e-6 N.
//! * **Construction.** A demand made as `B f★` with `0 ≤ f★ ≤ f_max` is attainable by
//!   construction; it must be met to 1e-9 N (the issue) and N·m.
//! * **Geometry.** A force beyond the sum of every thruster's limit along its direction cannot
//!   be met; the residual the allocator reports must equal `|B_F f − F|` recomputed here, and
//!   match the reference's (1e-6 N).
//! * **Torque-first allocation (the wheels' six torque rows).** [`reference_general`] is the
//!   same textbook algorithm for general `A f ≤ b` (bounds and torque rows alike), each step
//!   solving the full KKT system of its working set by LU with complete pivoting (the
//!   allocator uses a range-space Cholesky method and Clarabel), from the feasible `f = 0`.
//!   Tolerances: with the default weights every `f_j` to 1e-9 N (measured 1e-13 N: at the
//!   optimum the fuel price holds the thrusters the wrench does not need on a bound, the few
//!   free ones see the curvature of `w_F B_FᵀB_F + w_τ B_τᵀB_τ`, order 1, and rounding of the
//!   gradient moves `f` by about 1e-16 N); with `w_τ = 0` to 1e-6 N, as for the bounded
//!   problem above (a direction of curvature `ε` = 1e-10 turns rounding of 1e-17 in `∇` into
//!   1e-7 N; measured 3e-7 N), with the objective to 1e-8 relative. The rows must hold at the
//!   result to 1e-12 N·m (the certificate's tolerance is 1e-12 of the terms, about 1e-13 N·m).
//!   The cases are checked to bind in at least a third of them, so the comparison cannot pass
//!   vacuously.
//!   With the rows slack, or with no wheels, the thrusts must be exactly (`assert_eq!`) those
//!   without wheels.

use boresight_core::allocation::{
    AllocationStatus, AllocationWeights, Allocator, Thruster, WheelTorque, default_layout,
    unreachable_force_direction,
};
use boresight_core::rng::Rng;
use nalgebra::{DMatrix, DVector, Vector3};

/// `H` and `g` of the allocation QP, built here from the definition (DESIGN.md §4).
fn qp(
    t: &[Thruster],
    w: &AllocationWeights,
    f: &Vector3<f64>,
    tau: &Vector3<f64>,
) -> (DMatrix<f64>, DVector<f64>) {
    let m = t.len();
    let bf = DMatrix::from_fn(3, m, |r, c| t[c].direction_b[r]);
    let bt = DMatrix::from_fn(3, m, |r, c| t[c].position_b_m.cross(&t[c].direction_b)[r]);
    let h = bf.transpose() * &bf * w.force_weight
        + bt.transpose() * &bt * w.torque_weight
        + DMatrix::identity(m, m) * w.regularization;
    let g = -(bf.transpose() * DVector::from_column_slice(f.as_slice())) * w.force_weight
        - (bt.transpose() * DVector::from_column_slice(tau.as_slice())) * w.torque_weight
        + DVector::repeat(m, w.fuel_weight);
    (h, g)
}

/// The DESIGN.md objective, constant included, evaluated term by term.
fn objective(
    t: &[Thruster],
    w: &AllocationWeights,
    f: &[f64],
    force: &Vector3<f64>,
    tau: &Vector3<f64>,
) -> f64 {
    let (mut fr, mut tr) = (-force, -tau);
    for (th, fj) in t.iter().zip(f) {
        fr += th.direction_b * *fj;
        tr += th.position_b_m.cross(&th.direction_b) * *fj;
    }
    0.5 * w.force_weight * fr.norm_squared()
        + 0.5 * w.torque_weight * tr.norm_squared()
        + w.fuel_weight * f.iter().sum::<f64>()
        + 0.5 * w.regularization * f.iter().map(|x| x * x).sum::<f64>()
}

/// Primal active-set method for `min ½fᵀHf + gᵀf, 0 ≤ f ≤ u` from `f = 0`.
fn reference(h: &DMatrix<f64>, g: &DVector<f64>, u: &[f64]) -> Vec<f64> {
    let m = g.len();
    let mut f = DVector::zeros(m);
    // Working set: 0 free, -1 at the lower bound, +1 at the upper bound.
    let mut ws = vec![-1i8; m];
    for _ in 0..10_000 {
        let grad = h * &f + g;
        let free: Vec<usize> = (0..m).filter(|&j| ws[j] == 0).collect();
        let mut p = DVector::zeros(m);
        if !free.is_empty() {
            let hff = DMatrix::from_fn(free.len(), free.len(), |r, c| h[(free[r], free[c])]);
            let rhs = DVector::from_fn(free.len(), |r, _| -grad[free[r]]);
            let pf = hff.cholesky().expect("H is positive definite").solve(&rhs);
            for (r, &j) in free.iter().enumerate() {
                p[j] = pf[r];
            }
        }
        // Stationary on the free thrusters (to rounding: a near-null direction of H turns
        // rounding in ∇ into steps of 1e-7 N that would never settle).
        let tol = 1e-13 * (1.0 + g.amax());
        if free.iter().all(|&j| grad[j].abs() <= tol) || p.amax() <= 1e-15 * (1.0 + f.amax()) {
            // Multipliers of the working bounds: ∇ ≥ 0 at a lower bound, ≤ 0 at an upper one.
            let worst = (0..m)
                .filter(|&j| ws[j] != 0 && u[j] > 0.0)
                .map(|j| (j, if ws[j] < 0 { grad[j] } else { -grad[j] }))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match worst {
                Some((j, lambda)) if lambda < -tol => ws[j] = 0,
                _ => return f.iter().copied().collect(),
            }
        } else {
            let mut alpha = 1.0;
            let mut block = None;
            for &j in &free {
                let a = if p[j] < 0.0 {
                    -f[j] / p[j]
                } else if p[j] > 0.0 {
                    (u[j] - f[j]) / p[j]
                } else {
                    f64::INFINITY
                };
                if a < alpha {
                    alpha = a;
                    block = Some((j, if p[j] < 0.0 { -1 } else { 1 }));
                }
            }
            f += p * alpha;
            if let Some((j, side)) = block {
                ws[j] = side;
                f[j] = if side < 0 { 0.0 } else { u[j] };
            }
        }
    }
    panic!("the reference active-set method did not converge");
}

/// The largest difference between two thrust vectors \[N\].
fn largest_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn limits(t: &[Thruster]) -> Vec<f64> {
    t.iter().map(|x| x.max_thrust_n).collect()
}

#[test]
fn default_layout_positively_spans_force() {
    let t = default_layout();
    assert_eq!(t.len(), 12);
    assert_eq!(unreachable_force_direction(&t), None);
    // Failing every thruster with a +x component leaves +x out of reach.
    let mut t2 = t.clone();
    for th in t2.iter_mut().filter(|x| x.direction_b.x > 1e-12) {
        th.max_thrust_n = 0.0;
    }
    let r = unreachable_force_direction(&t2).expect("+x is out of reach");
    for th in t2.iter().filter(|x| x.max_thrust_n > 0.0) {
        assert!(
            th.direction_b.dot(&r) <= 1e-12,
            "{r} is reachable by {th:?}"
        );
    }
    assert!(
        (r - Vector3::x()).norm() < 1e-9,
        "the unreachable direction is {r}, not +x"
    );
    // One failed thruster: every force is still reachable.
    let mut t3 = t.clone();
    t3[0].max_thrust_n = 0.0;
    assert_eq!(unreachable_force_direction(&t3), None);
}

#[test]
fn matches_an_independent_active_set_method_on_random_demands() {
    let t = default_layout();
    let u = limits(&t);
    let w = AllocationWeights::default();
    let mut a = Allocator::new(&t, &w).unwrap();
    let mut rng = Rng::new(2026);
    let (mut worst_obj, mut worst_f) = (0.0f64, 0.0f64);
    for i in 0..1200 {
        // Mostly inside the envelope, some far beyond it; every third with a torque demand.
        let scale = [0.01, 0.1, 0.5, 3.0][i % 4];
        let force = rng.normal3() * scale;
        let tau = if i % 3 == 0 {
            rng.normal3() * scale * 0.2
        } else {
            Vector3::zeros()
        };
        let res = a.allocate(&force, &tau);

        assert_ne!(
            res.status,
            AllocationStatus::Failed,
            "demand {i} (scale {scale}): {res:?} {:?}",
            a.stats()
        );
        let (h, g) = qp(&t, &w, &force, &tau);
        let f_ref = reference(&h, &g, &u);
        let got = a.thrusts();
        let (o_ref, o_got) = (
            objective(&t, &w, &f_ref, &force, &tau),
            objective(&t, &w, got, &force, &tau),
        );
        let rel = (o_got - o_ref).abs() / o_ref.abs();
        let df = largest_difference(got, &f_ref);
        worst_obj = worst_obj.max(rel);
        worst_f = worst_f.max(df);
        assert!(
            rel <= 1e-8,
            "demand {i}: objective {o_got:e} vs reference {o_ref:e} (rel {rel:e}); stats {:?}",
            a.stats()
        );
        assert!(
            df <= 1e-6,
            "demand {i}: thrust differs by {df:e} N\n got {got:?}\n ref {f_ref:?}; stats {:?}",
            a.stats()
        );
    }
    eprintln!(
        "worst relative objective {worst_obj:e}, worst thrust difference {worst_f:e} N; {:?}",
        a.stats()
    );
}

/// `B f` for thrusts `f`: force and torque.
fn wrench(t: &[Thruster], f: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
    t.iter().zip(f).fold(
        (Vector3::zeros(), Vector3::zeros()),
        |(fo, to), (th, fj)| {
            (
                fo + th.direction_b * *fj,
                to + th.position_b_m.cross(&th.direction_b) * *fj,
            )
        },
    )
}

/// A random thrust within `0 ≤ f ≤ fraction · f_max`.
fn random_thrust(rng: &mut Rng, t: &[Thruster], fraction: f64) -> Vec<f64> {
    t.iter()
        .map(|th| rng.uniform() * fraction * th.max_thrust_n)
        .collect()
}

#[test]
fn attainable_demands_are_met() {
    let t = default_layout();
    let u = limits(&t);
    let mut rng = Rng::new(11);
    // Default weights: met exactly as well as the optimum itself meets them (its fuel price
    // moves it by ~ρ/w_F), which the reference computes independently.
    let w = AllocationWeights::default();
    let mut a = Allocator::new(&t, &w).unwrap();
    for i in 0..500 {
        let (force, tau) = wrench(&t, &random_thrust(&mut rng, &t, 0.3));
        // Wheels: zero torque demanded; thrusters: the torque of the same thrust.
        let tau = if i % 2 == 0 { Vector3::zeros() } else { tau };
        let res = a.allocate(&force, &tau);
        assert_eq!(res.status, AllocationStatus::Solved, "demand {i}");
        let (h, g) = qp(&t, &w, &force, &tau);
        let (f_ref, t_ref) = wrench(&t, &reference(&h, &g, &u));
        assert!(((f_ref - force).norm() - res.force_residual_n).abs() <= 1e-12);
        assert!(((t_ref - tau).norm() - res.torque_residual_nm).abs() <= 1e-12);
        assert!(
            res.force_residual_n <= 1e-7 && res.torque_residual_nm <= 1e-7,
            "{res:?}"
        );
    }
    // A fuel price below the 1e-9 N: met to 1e-9 N and N·m.
    let w = AllocationWeights {
        fuel_weight: 1e-10,
        regularization: 1e-12,
        ..AllocationWeights::default()
    };
    let mut a = Allocator::new(&t, &w).unwrap();
    for i in 0..500 {
        let (force, tau) = wrench(&t, &random_thrust(&mut rng, &t, 0.3));
        let tau = if i % 2 == 0 { Vector3::zeros() } else { tau };
        let res = a.allocate(&force, &tau);
        assert_eq!(res.status, AllocationStatus::Solved, "demand {i}");
        let (fo, to) = wrench(&t, a.thrusts());
        assert!(
            (fo - force).norm() <= 1e-9,
            "demand {i}: force off by {:e} N",
            (fo - force).norm()
        );
        assert!(
            (to - tau).norm() <= 1e-9,
            "demand {i}: torque off by {:e} N·m",
            (to - tau).norm()
        );
    }
}

#[test]
fn beyond_the_envelope_is_saturated_with_the_true_residual() {
    let t = default_layout();
    let u = limits(&t);
    let w = AllocationWeights::default();
    let mut a = Allocator::new(&t, &w).unwrap();
    let mut rng = Rng::new(5);
    // Σ f_max = 12 N: no force of 13 N is attainable in any direction.
    for i in 0..200 {
        let force = rng.normal3().normalize() * 13.0;
        let res = a.allocate(&force, &Vector3::zeros());
        assert_eq!(res.status, AllocationStatus::Saturated, "demand {i}");
        let (fo, to) = wrench(&t, a.thrusts());
        assert!((res.force_residual_n - (fo - force).norm()).abs() <= 1e-12);
        assert!((res.torque_residual_nm - to.norm()).abs() <= 1e-12);
        assert!((res.force_b_n - fo).norm() <= 1e-12);
        let (h, g) = qp(&t, &w, &force, &Vector3::zeros());
        let (f_ref, _) = wrench(&t, &reference(&h, &g, &u));
        assert!(
            ((f_ref - force).norm() - res.force_residual_n).abs() <= 1e-6,
            "demand {i}"
        );
        assert!(
            a.thrusts()
                .iter()
                .zip(&u)
                .all(|(f, m)| (0.0..=*m).contains(f))
        );
    }
    assert_eq!(a.stats().saturated, 200);
    // Just inside along +x (the two +x thrusters at their limit give 2 cos 20° N, the canted
    // y and z thrusters add their x components): solved, and the limits hold.
    let res = a.allocate(&Vector3::new(1.5, 0.0, 0.0), &Vector3::zeros());
    assert_eq!(res.status, AllocationStatus::Solved);
}

#[test]
fn a_failed_thruster_is_never_used_and_the_others_compensate() {
    let mut t = default_layout();
    let w = AllocationWeights::default();
    let mut rng = Rng::new(8);
    // Failed in the layout, and failed later through update_b.
    t[0].max_thrust_n = 0.0;
    let mut failed_at_start = Allocator::new(&t, &w).unwrap();
    let mut failed_later = Allocator::new(&default_layout(), &w).unwrap();
    failed_later.allocate(&Vector3::new(0.2, 0.0, 0.0), &Vector3::zeros());
    assert!(
        failed_later.thrusts()[0] > 0.0,
        "thruster 0 pushes +x when healthy"
    );
    failed_later.set_max_thrust(0, 0.0).unwrap();
    for i in 0..300 {
        let mut f_star = random_thrust(&mut rng, &t, 0.3);
        f_star[0] = 0.0;
        let (force, _) = wrench(&t, &f_star);
        for a in [&mut failed_at_start, &mut failed_later] {
            let res = a.allocate(&force, &Vector3::zeros());
            assert_eq!(a.thrusts()[0], 0.0, "demand {i}: the failed thruster fired");
            // Eleven thrusters still make any small force with zero torque.
            assert_eq!(res.status, AllocationStatus::Solved, "demand {i}");
            assert!(
                res.force_residual_n <= 1e-7 && res.torque_residual_nm <= 1e-7,
                "{res:?}"
            );
        }
    }
    // With the torque ignored (torque weight 0) the others meet any force within reach.
    let force_only = AllocationWeights {
        torque_weight: 0.0,
        ..AllocationWeights::default()
    };
    let mut a = Allocator::new(&t, &force_only).unwrap();
    for i in 0..300 {
        let force = rng.normal3() * 0.2;
        let res = a.allocate(&force, &Vector3::zeros());
        assert_eq!(res.status, AllocationStatus::Solved, "demand {i}");
        assert_eq!(a.thrusts()[0], 0.0);
        assert!(res.force_residual_n <= 1e-7, "demand {i}: {res:?}");
    }
}

#[test]
fn the_fast_path_agrees_with_clarabel() {
    let t = default_layout();
    let w = AllocationWeights::default();
    let mut a = Allocator::new(&t, &w).unwrap();
    // A slowly turning demand, as in closed loop: the active set rarely changes.
    let mut fast = 0;
    let mut worst_raw = 0.0f64;
    for k in 0..2000 {
        let s = k as f64 * 1e-3;
        let force = Vector3::new(s.cos(), (0.7 * s).sin(), 0.3 * (1.3 * s).cos()) * 0.05;
        let res = a.allocate(&force, &Vector3::zeros());
        if !res.fast_path {
            continue;
        }
        fast += 1;
        let mut fresh = Allocator::new(&t, &w).unwrap();
        let check = fresh.allocate_with_clarabel(&force, &Vector3::zeros());
        assert!(!check.fast_path);
        assert_eq!(fresh.stats().clarabel_solves, 1);
        let df = largest_difference(a.thrusts(), fresh.thrusts());
        let raw = largest_difference(a.thrusts(), fresh.clarabel_iterate());
        worst_raw = worst_raw.max(raw);
        // Clarabel's own, unpolished iterate keeps every thruster that should be off a
        // complementarity slack (μ/z) away from zero: micronewtons here (1.1e-6 N measured).
        assert!(
            raw <= 1e-5,
            "step {k}: Clarabel's iterate differs by {raw:e} N"
        );
        assert!(
            df <= 1e-9,
            "step {k}: fast path and Clarabel differ by {df:e} N"
        );
    }
    eprintln!("worst difference from Clarabel's own iterate: {worst_raw:e} N");
    let st = a.stats();
    assert_eq!(st.fast_path_solves, fast);
    assert_eq!(st.solves, 2000);
    assert!(
        fast > 1900,
        "only {fast} of 2000 took the fast path: {st:?}"
    );
    assert_eq!(
        st.fast_path_solves + st.clarabel_solves,
        st.solves,
        "{st:?}"
    );
}

#[test]
fn the_repaired_fast_path_follows_a_turning_demand_and_agrees_with_clarabel() {
    // A demand turning 0.05 rad per period: the thrusters that fire change often, so the
    // cached set fails and a few repairs of it must find the optimum, which a fresh Clarabel
    // solve with its polish (the independent truth) confirms.
    let t = default_layout();
    let w = AllocationWeights::default();
    let mut a = Allocator::new(&t, &w).unwrap();
    let mut changes = 0;
    let mut last_firing: Vec<bool> = vec![];
    for k in 0..400 {
        let s = k as f64 * 0.05;
        let force = Vector3::new(s.cos(), (0.7 * s).sin(), 0.3 * (1.3 * s).cos()) * 0.05;
        let res = a.allocate(&force, &Vector3::zeros());
        assert_eq!(res.status, AllocationStatus::Solved, "step {k}");
        let firing: Vec<bool> = a.thrusts().iter().map(|&f| f > 0.0).collect();
        if k > 0 && firing != last_firing {
            changes += 1;
        }
        last_firing = firing;
        let mut fresh = Allocator::new(&t, &w).unwrap();
        fresh.allocate_with_clarabel(&force, &Vector3::zeros());
        let df = largest_difference(a.thrusts(), fresh.thrusts());
        assert!(df <= 1e-9, "step {k}: differs from Clarabel by {df:e} N");
    }
    let st = a.stats();
    assert!(changes >= 20, "the firing set changed only {changes} times");
    assert!(
        st.clarabel_solves <= 4,
        "{} Clarabel solves for {changes} changes of the set: {st:?}",
        st.clarabel_solves
    );
}

#[test]
fn thrusters_deliver_a_torque_demand() {
    let t = default_layout();
    let mut a = Allocator::new(&t, &AllocationWeights::default()).unwrap();
    let tau = Vector3::new(0.05, -0.02, 0.08);
    let res = a.allocate(&Vector3::zeros(), &tau);
    assert_eq!(res.status, AllocationStatus::Solved);
    assert!((res.torque_b_nm - tau).norm() <= 1e-7);
    assert!(res.force_b_n.norm() <= 1e-7);
}

#[test]
fn bad_layouts_weights_and_demands_are_reported_not_panicked() {
    let layout_error = |t: &[Thruster]| {
        Allocator::new(t, &AllocationWeights::default())
            .unwrap_err()
            .to_string()
    };
    let mut t = default_layout();
    t[3].direction_b = Vector3::new(1.0, 1.0, 0.0);
    let e = layout_error(&t);
    assert!(
        e.contains("thrusters[3].direction_body") && e.contains("length 1.414"),
        "{e}"
    );
    let mut t = default_layout();
    t[5].max_thrust_n = -1.0;
    let e = layout_error(&t);
    assert!(
        e.contains("thrusters[5].max_thrust_n") && e.contains("-1"),
        "{e}"
    );
    let mut t = default_layout();
    t[2].position_b_m.y = f64::NAN;
    let e = layout_error(&t);
    assert!(e.contains("thrusters[2].position_body_m"), "{e}");
    let e = layout_error(&[]);
    assert!(e.contains("got 0"), "{e}");
    for (w, field) in [
        (
            AllocationWeights {
                regularization: 0.0,
                ..Default::default()
            },
            "allocation.regularization",
        ),
        (
            AllocationWeights {
                fuel_weight: -1.0,
                ..Default::default()
            },
            "allocation.fuel_weight",
        ),
        (
            AllocationWeights {
                force_weight: f64::NAN,
                ..Default::default()
            },
            "allocation.force_weight",
        ),
        (
            AllocationWeights {
                force_weight: 0.0,
                torque_weight: 0.0,
                ..Default::default()
            },
            "allocation.force_weight",
        ),
    ] {
        let e = Allocator::new(&default_layout(), &w)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(field), "{e}");
    }
    // A NaN demand fails this period (zero thrust) and the allocator carries on.
    let mut a = Allocator::new(&default_layout(), &AllocationWeights::default()).unwrap();
    let res = a.allocate(&Vector3::new(f64::NAN, 0.0, 0.0), &Vector3::zeros());
    assert_eq!(res.status, AllocationStatus::Failed);
    assert!(a.thrusts().iter().all(|f| *f == 0.0));
    assert_eq!(a.stats().failures, 1);
    let res = a.allocate(&Vector3::new(0.1, 0.0, 0.0), &Vector3::zeros());
    assert_eq!(res.status, AllocationStatus::Solved);
}

// ---------------------------------------------------------------------------------------------
// Torque-first allocation: the wheels' six torque rows `min ≤ command − B_τ f ≤ max`.

/// The constraints `A f ≤ b` of the problem with the wheels: `−f ≤ 0`, `f ≤ f_max`, then
/// `B_τ f ≤ command − min` and `−B_τ f ≤ max − command` (DESIGN.md §9, built here from the
/// definition).
fn wheel_constraints(t: &[Thruster], w: &WheelTorque) -> (DMatrix<f64>, DVector<f64>) {
    let m = t.len();
    let bt = DMatrix::from_fn(3, m, |r, c| t[c].position_b_m.cross(&t[c].direction_b)[r]);
    let mut a = DMatrix::zeros(2 * m + 6, m);
    let mut b = DVector::zeros(2 * m + 6);
    for j in 0..m {
        a[(j, j)] = -1.0;
        a[(m + j, j)] = 1.0;
        b[m + j] = t[j].max_thrust_n;
    }
    for i in 0..3 {
        for j in 0..m {
            a[(2 * m + i, j)] = bt[(i, j)];
            a[(2 * m + 3 + i, j)] = -bt[(i, j)];
        }
        b[2 * m + i] = w.command_b_nm[i] - w.min_b_nm[i];
        b[2 * m + 3 + i] = w.max_b_nm[i] - w.command_b_nm[i];
    }
    (a, b)
}

/// Primal active-set method for `min ½fᵀHf + gᵀf` subject to general `A f ≤ b` (Nocedal &
/// Wright, Algorithm 16.3), from the feasible `f = 0` with every lower bound (the first `m`
/// rows) in the working set. Each step solves the full KKT system `[H A_Wᵀ; A_W 0]` of the
/// working set by LU with complete pivoting; a failed thruster's lower bound never leaves.
fn reference_general(
    h: &DMatrix<f64>,
    g: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    u: &[f64],
) -> Vec<f64> {
    let m = g.len();
    let nc = a.nrows();
    assert!(b.iter().all(|&bi| bi >= 0.0), "f = 0 must be feasible");
    let mut f = DVector::zeros(m);
    let mut ws: Vec<usize> = (0..m).collect();
    let tol = 1e-13 * (1.0 + g.amax());
    // After a full step the working set's optimum is reached (p = 0 in exact arithmetic).
    let mut full_step = false;
    for _ in 0..20_000 {
        let grad = h * &f + g;
        let nw = ws.len();
        let mut k = DMatrix::zeros(m + nw, m + nw);
        k.view_mut((0, 0), (m, m)).copy_from(h);
        for (c, &i) in ws.iter().enumerate() {
            for r in 0..m {
                k[(r, m + c)] = a[(i, r)];
                k[(m + c, r)] = a[(i, r)];
            }
        }
        let mut rhs = DVector::zeros(m + nw);
        rhs.rows_mut(0, m).copy_from(&(-&grad));
        let sol = k
            .full_piv_lu()
            .solve(&rhs)
            .expect("the working set is independent");
        let mut p = sol.rows(0, m).into_owned();
        // A bound in the working set holds its thrust exactly (`a_iᵀp = 0` is `p_j = 0`).
        for &i in &ws {
            if i < 2 * m {
                p[i % m] = 0.0;
            }
        }
        // λ of `Hp + ∇ + A_Wᵀλ = 0`: at `p = 0`, the multipliers of the working rows.
        let lambda = sol.rows(m, nw).into_owned();
        // Stationary (to rounding, as in `reference`: a near-null direction of H turns
        // rounding in ∇ into steps that would never settle).
        if full_step || (h * &p).amax() <= tol || p.amax() <= 1e-15 * (1.0 + f.amax()) {
            full_step = false;
            // Bland's rule against cycling at degenerate vertices (many rows through one
            // point, e.g. f = 0 with rows at c = 0): of the negative multipliers, the one of the
            // lowest-numbered row leaves.
            let leaving = (0..nw)
                .filter(|&c| !(ws[c] < m && u[ws[c]] == 0.0) && lambda[c] < -tol)
                .min_by_key(|&c| ws[c]);
            match leaving {
                Some(c) => {
                    ws.remove(c);
                }
                None => return f.iter().copied().collect(),
            }
        } else {
            let mut alpha = 1.0;
            let mut block = None;
            // A row along which p moves by rounding only (a_iᵀp ≈ 0) cannot block: it is
            // (numerically) a combination of the working rows.
            let p_size = p.amax();
            // A failed thruster's upper bound (0) is its lower bound, which never leaves.
            let failed_upper = |i: usize| (m..2 * m).contains(&i) && u[i - m] == 0.0;
            // Nor can the partner of a working torque row when the two make an equality
            // (`min = max`: `a_i = −a_w`, `b_i = −b_w`).
            let partner = |i: usize| {
                i >= 2 * m && {
                    let w = 2 * m + (i - 2 * m + 3) % 6;
                    ws.contains(&w) && b[i] == -b[w]
                }
            };
            for i in (0..nc).filter(|&i| !ws.contains(&i) && !failed_upper(i) && !partner(i)) {
                let ap = a.row(i).dot(&p.transpose());
                if ap > 1e-12 * a.row(i).amax() * p_size {
                    let step = ((b[i] - a.row(i).dot(&f.transpose())) / ap).max(0.0);
                    // (Rows are visited in order: a tie keeps the lowest-numbered one.)
                    if step < alpha {
                        alpha = step;
                        block = Some(i);
                    }
                }
            }
            f += p * alpha;
            match block {
                Some(i) => ws.push(i),
                None => full_step = true,
            }
        }
    }
    panic!("the general reference active-set method did not converge");
}

/// `command − B_τ f`, what the wheels must deliver, and how far it is outside `[min, max]`
/// on the worst axis [N·m] (≤ 0 inside).
fn wheel_excess(t: &[Thruster], f: &[f64], w: &WheelTorque) -> f64 {
    let (_, tau) = wrench(t, f);
    let need = w.command_b_nm - tau;
    (0..3)
        .map(|i| (need[i] - w.max_b_nm[i]).max(w.min_b_nm[i] - need[i]))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// A random layout: `m` thrusters with random directions, positions in a 1 m cube and limits
/// from 0.3 to 1 N, one in six failed.
fn random_layout(rng: &mut Rng, m: usize) -> Vec<Thruster> {
    (0..m)
        .map(|_| Thruster {
            direction_b: rng.normal3().normalize(),
            position_b_m: Vector3::new(rng.uniform(), rng.uniform(), rng.uniform())
                .add_scalar(-0.5),
            max_thrust_n: if rng.uniform() < 1.0 / 6.0 {
                0.0
            } else {
                0.3 + 0.7 * rng.uniform()
            },
        })
        .collect()
}

/// Satellite B of `missions/kr0865904_degraded.ron`: the default layout with thrusters 0, 1,
/// 4 and 7 (the four with a component along +x) failed.
fn degraded_layout() -> Vec<Thruster> {
    let mut t = default_layout();
    for j in [0, 1, 4, 7] {
        t[j].max_thrust_n = 0.0;
    }
    t
}

/// Random wheel ranges: `±τ_max` per axis with `τ_max` from 5 to 100 mN·m, one axis in six
/// full in one direction (that side 0), the command a few mN·m inside the range.
fn random_wheels(rng: &mut Rng) -> WheelTorque {
    let mut w = WheelTorque::default();
    for i in 0..3 {
        let tau_max = 0.005 + 0.095 * rng.uniform();
        let (lo, hi) = match (rng.uniform() * 12.0) as u32 {
            0 => (0.0, tau_max),
            1 => (-tau_max, 0.0),
            _ => (-tau_max, tau_max),
        };
        w.min_b_nm[i] = lo;
        w.max_b_nm[i] = hi;
        let cmd = (rng.uniform() - 0.5) * 0.01;
        w.command_b_nm[i] = cmd.clamp(lo, hi);
    }
    w
}

#[test]
fn the_wheel_constraint_matches_a_general_active_set_method() {
    let mut rng = Rng::new(4242);
    let mut layouts = vec![default_layout(), degraded_layout()];
    for m in [6, 7, 8, 9, 10, 12] {
        layouts.push(random_layout(&mut rng, m));
    }
    let weights = [
        AllocationWeights::default(),
        AllocationWeights {
            torque_weight: 0.0,
            ..AllocationWeights::default()
        },
    ];
    let (mut cases, mut binding, mut fast) = (0, 0, 0);
    let (mut worst_f, mut worst_row) = ([0.0f64; 2], f64::NEG_INFINITY);
    for (l, t) in layouts.iter().enumerate() {
        let u = limits(t);
        for (wi, w) in weights.iter().enumerate() {
            let mut a = Allocator::new(t, w).unwrap();
            let mut c = Allocator::new(t, w).unwrap();
            let mut wheels = random_wheels(&mut rng);
            for i in 0..120 {
                // Slowly turning demands (the fast path's case) and random ones, from well
                // inside the envelope to far beyond it.
                let s = i as f64 * 0.02;
                let scale = [0.05, 0.3, 1.0, 3.0][(i / 30) % 4];
                let force = if i % 2 == 0 {
                    Vector3::new(s.cos(), (0.7 * s).sin(), 0.4 * (1.3 * s).cos()) * scale
                } else {
                    rng.normal3() * scale
                };
                let tau = if i % 4 == 1 {
                    rng.normal3() * 0.01
                } else {
                    Vector3::zeros()
                };
                if i % 10 == 0 {
                    wheels = random_wheels(&mut rng);
                }
                let (h, g) = qp(t, w, &force, &tau);
                let (ac, bc) = wheel_constraints(t, &wheels);
                let f_ref = reference_general(&h, &g, &ac, &bc, &u);
                let free_ref = reference(&h, &g, &u);
                let excess_free = wheel_excess(t, &free_ref, &wheels);
                cases += 1;
                if excess_free > 1e-9 {
                    binding += 1;
                }
                for (alloc, clarabel_only) in [(&mut a, false), (&mut c, true)] {
                    let res = if clarabel_only {
                        alloc.allocate_with_wheels_clarabel(&force, &tau, Some(&wheels))
                    } else {
                        alloc.allocate_with_wheels(&force, &tau, Some(&wheels))
                    };
                    let ctx = format!(
                        "layout {l}, w_τ {}, demand {i} ({}): {res:?}; {:?}",
                        w.torque_weight,
                        if clarabel_only {
                            "Clarabel"
                        } else {
                            "fast path"
                        },
                        alloc.stats()
                    );
                    assert_ne!(res.status, AllocationStatus::Failed, "{ctx}");
                    assert!(!res.wheels_overloaded, "{ctx}");
                    if res.fast_path {
                        fast += 1;
                    }
                    let got = alloc.thrusts();
                    let df = largest_difference(got, &f_ref);
                    worst_f[wi] = worst_f[wi].max(df);
                    let (o_ref, o_got) = (
                        objective(t, w, &f_ref, &force, &tau),
                        objective(t, w, got, &force, &tau),
                    );
                    assert!(
                        (o_got - o_ref).abs() <= 1e-8 * o_ref.abs(),
                        "{ctx}\nobjective {o_got:e} vs reference {o_ref:e}"
                    );
                    assert!(
                        df <= [1e-9, 1e-6][wi],
                        "{ctx}\nthrust differs by {df:e} N\n got {got:?}\n ref {f_ref:?}"
                    );
                    let row = wheel_excess(t, got, &wheels);
                    worst_row = worst_row.max(row);
                    assert!(row <= 1e-12, "{ctx}: a wheel is overloaded by {row:e} N·m");
                    assert!(
                        got.iter().zip(&u).all(|(f, m)| (0.0..=*m).contains(f)),
                        "{ctx}"
                    );
                    // Limited exactly when the optimum without the rows overloads a wheel
                    // (with a margin for rounding at the boundary).
                    if excess_free > 1e-9 {
                        assert!(res.wheel_limited, "{ctx}");
                    } else if excess_free < -1e-9 {
                        assert!(!res.wheel_limited, "{ctx}");
                    }
                }
            }
        }
    }
    eprintln!(
        "{cases} cases, {binding} binding, {fast} fast-path answers; worst thrust difference {:e} N (w_τ = 1), {:e} N (w_τ = 0), worst wheel excess {worst_row:e} N·m",
        worst_f[0], worst_f[1]
    );
    assert!(
        binding * 3 >= cases,
        "the constraint binds in only {binding} of {cases} cases"
    );
    // Half the demands jump and the wheels change every tenth: the fast path answers some
    // (the closed-loop test below has it answer most).
    assert!(
        fast * 20 >= cases,
        "only {fast} fast-path answers in {cases}"
    );
}

/// Demands for the identity tests: slowly turning and random, within and beyond the envelope,
/// every fifth with a torque asked of the thrusters.
fn mixed_demands(rng: &mut Rng, n: usize) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    (0..n)
        .map(|i| {
            let s = i as f64 * 1e-2;
            let force = if i % 2 == 0 {
                Vector3::new(s.cos(), (0.7 * s).sin(), 0.3 * (1.3 * s).cos())
                    * [0.05, 0.5, 2.0][(i / 50) % 3]
            } else {
                rng.normal3() * [0.01, 0.1, 0.5, 3.0][i % 4]
            };
            let tau = if i % 5 == 0 {
                rng.normal3() * 0.02
            } else {
                Vector3::zeros()
            };
            (force, tau)
        })
        .collect()
}

#[test]
fn without_wheels_or_with_slack_wheels_the_thrusts_are_todays() {
    let mut rng = Rng::new(99);
    let slack = WheelTorque {
        command_b_nm: Vector3::new(0.003, -0.002, 0.001),
        min_b_nm: Vector3::repeat(-1e3),
        max_b_nm: Vector3::repeat(1e3),
    };
    // The flight range: inactive whenever today's optimum leaves the wheels within it.
    let flight = WheelTorque {
        min_b_nm: Vector3::repeat(-0.1),
        max_b_nm: Vector3::repeat(0.1),
        ..slack
    };
    let w = AllocationWeights::default();
    let mut inactive_in_flight_range = 0;
    for t in [default_layout(), degraded_layout()] {
        let demands = mixed_demands(&mut rng, 1500);
        let new = || Allocator::new(&t, &w).unwrap();
        let (mut today, mut none, mut wide, mut flown) = (new(), new(), new(), new());
        let (mut today_c, mut none_c, mut wide_c) = (new(), new(), new());
        for (i, (force, tau)) in demands.iter().enumerate() {
            let r = today.allocate(force, tau);
            assert_eq!(none.allocate_with_wheels(force, tau, None), r, "demand {i}");
            assert_eq!(none.thrusts(), today.thrusts(), "demand {i}");
            let rw = wide.allocate_with_wheels(force, tau, Some(&slack));
            assert_eq!(wide.thrusts(), today.thrusts(), "demand {i}");
            assert!(
                !rw.wheel_limited && !rw.wheels_overloaded,
                "demand {i}: {rw:?}"
            );
            assert_eq!(rw.status, r.status, "demand {i}");
            let rf = flown.allocate_with_wheels(force, tau, Some(&flight));
            if wheel_excess(&t, today.thrusts(), &flight) < 0.0 {
                inactive_in_flight_range += 1;
                assert_eq!(flown.thrusts(), today.thrusts(), "demand {i}");
                assert!(!rf.wheel_limited, "demand {i}: {rf:?}");
            }
            if i % 5 == 0 {
                today_c.allocate_with_clarabel(force, tau);
                none_c.allocate_with_wheels_clarabel(force, tau, None);
                wide_c.allocate_with_wheels_clarabel(force, tau, Some(&slack));
                assert_eq!(none_c.thrusts(), today_c.thrusts(), "demand {i}");
                assert_eq!(wide_c.thrusts(), today_c.thrusts(), "demand {i}");
            }
        }
        assert_eq!(wide.stats().wheel_limited, 0);
        assert_eq!(none.stats(), today.stats());
    }
    assert!(
        inactive_in_flight_range >= 2000,
        "only {inactive_in_flight_range} of 3000 demands left the ±0.1 N·m range unused"
    );
}

#[test]
fn a_wheel_overloaded_at_zero_thrust_hands_its_excess_to_the_thrusters() {
    let t = default_layout();
    let u = limits(&t);
    let w = AllocationWeights::default();
    let mut a = Allocator::new(&t, &w).unwrap();
    let range = |cmd: Vector3<f64>, lo: Vector3<f64>, hi: Vector3<f64>| WheelTorque {
        command_b_nm: cmd,
        min_b_nm: lo,
        max_b_nm: hi,
    };
    let cases = [
        // A command beyond the wheel's torque on x.
        range(
            Vector3::new(0.15, 0.0, 0.0),
            Vector3::repeat(-0.1),
            Vector3::repeat(0.1),
        ),
        // A wheel full in the positive direction (min 0) asked for a negative torque on z.
        range(
            Vector3::new(0.0, 0.002, -0.01),
            Vector3::new(-0.1, -0.1, 0.0),
            Vector3::repeat(0.1),
        ),
    ];
    let force = Vector3::new(0.3, -0.8, 0.2);
    let dump = Vector3::new(-0.004, 0.002, 0.001);
    for (k, wheels) in cases.iter().enumerate() {
        // Independent truth: the QP whose torque demand on an overloaded axis is the command
        // less what the wheel can take of its share, without that axis's rows, by the
        // reference solver.
        let (cmd, lo, hi) = (wheels.command_b_nm, wheels.min_b_nm, wheels.max_b_nm);
        let mut demand = dump;
        let mut relaxed = *wheels;
        for i in 0..3 {
            if !(lo[i]..=hi[i]).contains(&cmd[i]) {
                demand[i] = cmd[i] - (cmd[i] - dump[i]).clamp(lo[i], hi[i]);
                relaxed.min_b_nm[i] = -1e3;
                relaxed.max_b_nm[i] = 1e3;
            }
        }
        assert!((demand - dump).norm() > 1e-3, "case {k}: not overloaded");
        let (h, g) = qp(&t, &w, &force, &demand);
        let (ac, bc) = wheel_constraints(&t, &relaxed);
        let f_ref = reference_general(&h, &g, &ac, &bc, &u);
        for clarabel_only in [false, true] {
            let res = if clarabel_only {
                a.allocate_with_wheels_clarabel(&force, &dump, Some(wheels))
            } else {
                a.allocate_with_wheels(&force, &dump, Some(wheels))
            };
            let ctx = format!("case {k}, Clarabel only {clarabel_only}: {res:?}");
            assert!(res.wheels_overloaded, "{ctx}");
            assert_eq!(res.status, AllocationStatus::Solved, "{ctx}");
            let df = largest_difference(a.thrusts(), &f_ref);
            assert!(df <= 1e-9, "{ctx}: thrust differs by {df:e} N");
            // The body gets the command: the thrusters' torque and what the wheel then gives
            // (within its range) add up to it.
            let wheel = (wheels.command_b_nm - res.torque_b_nm).zip_zip_map(
                &wheels.min_b_nm,
                &wheels.max_b_nm,
                |c, lo, hi| c.clamp(lo, hi),
            );
            let body = res.torque_b_nm + wheel;
            assert!(
                (body - wheels.command_b_nm).amax() <= 1e-6,
                "{ctx}: the body gets {body:?}"
            );
            assert!((res.torque_b_nm - demand).amax() <= 1e-6, "{ctx}");
        }
    }
    assert_eq!(a.stats().wheel_limit_infeasible, 4);
    assert_eq!(a.stats().wheel_limited, 0);
    // Back within range: constrained again, not overloaded.
    let res = a.allocate_with_wheels(
        &force,
        &Vector3::zeros(),
        Some(&range(
            Vector3::zeros(),
            Vector3::repeat(-0.1),
            Vector3::repeat(0.1),
        )),
    );
    assert!(!res.wheels_overloaded, "{res:?}");
    assert_eq!(a.stats().wheel_limit_infeasible, 4);
}

#[test]
fn a_degraded_satellite_keeps_its_parasitic_torque_within_the_wheels() {
    let t = degraded_layout();
    let u = limits(&t);
    let w = AllocationWeights::default();
    let wheels = WheelTorque {
        command_b_nm: Vector3::new(0.003, -0.002, 0.001),
        min_b_nm: Vector3::repeat(-0.1),
        max_b_nm: Vector3::repeat(0.1),
    };
    let mut a = Allocator::new(&t, &w).unwrap();
    // Forces with a +x part, which B cannot push along at all: saturated.
    for (k, force) in [
        Vector3::new(0.5, -0.3, 0.2),
        Vector3::new(0.3, 1.4, 1.9),
        Vector3::new(-1.2, -1.7, 0.7),
        Vector3::new(2.1, -0.9, -0.8),
    ]
    .iter()
    .enumerate()
    {
        let mut free = Allocator::new(&t, &w).unwrap();
        let today = free.allocate(force, &Vector3::zeros());
        assert_eq!(today.status, AllocationStatus::Saturated, "case {k}");
        let (_, tau_free) = wrench(&t, free.thrusts());
        assert!(
            tau_free.amax() > 0.1 + 0.003,
            "case {k}: the parasitic torque {tau_free} leaves the wheels within ±0.1 N·m"
        );
        assert!(wheel_excess(&t, free.thrusts(), &wheels) > 0.0, "case {k}");

        let res = a.allocate_with_wheels(force, &Vector3::zeros(), Some(&wheels));
        assert_eq!(res.status, AllocationStatus::Saturated, "case {k}: {res:?}");
        assert!(
            res.wheel_limited && !res.wheels_overloaded,
            "case {k}: {res:?}"
        );
        let excess = wheel_excess(&t, a.thrusts(), &wheels);
        assert!(
            excess <= 1e-12,
            "case {k}: a wheel overloaded by {excess:e} N·m"
        );
        let (fo, to) = wrench(&t, a.thrusts());
        assert!((res.force_residual_n - (fo - force).norm()).abs() <= 1e-12);
        assert!((res.torque_b_nm - to).norm() <= 1e-12);
        // Force is given up before pointing.
        assert!(res.force_residual_n >= today.force_residual_n, "case {k}");
        assert!(
            a.thrusts()
                .iter()
                .zip(&u)
                .all(|(f, m)| (0.0..=*m).contains(f))
        );
        let (h, g) = qp(&t, &w, force, &Vector3::zeros());
        let (ac, bc) = wheel_constraints(&t, &wheels);
        let f_ref = reference_general(&h, &g, &ac, &bc, &u);
        let df = largest_difference(a.thrusts(), &f_ref);
        assert!(df <= 1e-9, "case {k}: {df:e} N from the reference");
    }
    assert_eq!(a.stats().wheel_limited, 4);
}

#[test]
fn the_constrained_fast_path_agrees_with_clarabel_in_closed_loop() {
    // Satellite B degraded, a slowly turning force of 1.2 N that often points where it cannot
    // push, wheels commanded a few mN·m within ±0.1 N·m.
    let t = degraded_layout();
    let w = AllocationWeights::default();
    let mut a = Allocator::new(&t, &w).unwrap();
    let (mut fast, mut limited) = (0, 0);
    let n = 2000;
    for k in 0..n {
        let s = k as f64 * 2e-3;
        let force = Vector3::new(s.cos(), (0.7 * s).sin(), 0.5 * (1.3 * s).cos()) * 1.2;
        let wheels = WheelTorque {
            command_b_nm: Vector3::new((0.3 * s).sin(), (0.5 * s).cos(), 0.5) * 0.004,
            min_b_nm: Vector3::repeat(-0.1),
            max_b_nm: Vector3::repeat(0.1),
        };
        let res = a.allocate_with_wheels(&force, &Vector3::zeros(), Some(&wheels));
        assert_ne!(res.status, AllocationStatus::Failed, "step {k}");
        assert!(wheel_excess(&t, a.thrusts(), &wheels) <= 1e-12, "step {k}");
        if res.wheel_limited {
            limited += 1;
        }
        if !res.fast_path {
            continue;
        }
        fast += 1;
        if k % 4 != 0 {
            continue;
        }
        let mut fresh = Allocator::new(&t, &w).unwrap();
        let check = fresh.allocate_with_wheels_clarabel(&force, &Vector3::zeros(), Some(&wheels));
        assert!(!check.fast_path);
        assert_eq!(check.wheel_limited, res.wheel_limited, "step {k}");
        let df = largest_difference(a.thrusts(), fresh.thrusts());
        assert!(
            df <= 1e-9,
            "step {k}: fast path and Clarabel differ by {df:e} N"
        );
    }
    let st = a.stats();
    eprintln!("{fast} fast, {limited} limited of {n}: {st:?}");
    assert_eq!(st.fast_path_solves, fast);
    assert_eq!(st.wheel_limited, limited);
    assert!(
        limited * 4 >= n,
        "the wheels limit only {limited} of {n} periods"
    );
    assert!(
        fast * 10 >= n * 9,
        "only {fast} of {n} took the fast path: {st:?}"
    );
}

#[test]
fn a_wheel_with_no_torque_left_holds_its_axis_exactly() {
    // min = max = 0 on one or two axes (a wheel that can deliver nothing, command 0): the two
    // rows of that axis make an equality, (B_τ f)_i = 0, which rank alike in Clarabel's iterate.
    let mut rng = Rng::new(5);
    let w = AllocationWeights::default();
    for (l, t) in [
        default_layout(),
        degraded_layout(),
        random_layout(&mut rng, 9),
    ]
    .iter()
    .enumerate()
    {
        let u = limits(t);
        let mut a = Allocator::new(t, &w).unwrap();
        let mut c = Allocator::new(t, &w).unwrap();
        for i in 0..150 {
            let mut wheels = WheelTorque {
                command_b_nm: Vector3::zeros(),
                min_b_nm: Vector3::repeat(-0.02),
                max_b_nm: Vector3::repeat(0.02),
            };
            for axis in [i % 3, if i % 2 == 0 { (i / 3) % 3 } else { i % 3 }] {
                wheels.min_b_nm[axis] = 0.0;
                wheels.max_b_nm[axis] = 0.0;
            }
            let force = rng.normal3() * [0.05, 0.5, 2.0][i % 3];
            let (h, g) = qp(t, &w, &force, &Vector3::zeros());
            let (ac, bc) = wheel_constraints(t, &wheels);
            let f_ref = reference_general(&h, &g, &ac, &bc, &u);
            for (alloc, clarabel_only) in [(&mut a, false), (&mut c, true)] {
                let res = if clarabel_only {
                    alloc.allocate_with_wheels_clarabel(&force, &Vector3::zeros(), Some(&wheels))
                } else {
                    alloc.allocate_with_wheels(&force, &Vector3::zeros(), Some(&wheels))
                };
                let ctx = format!("layout {l}, case {i}, Clarabel only {clarabel_only}: {res:?}");
                assert_ne!(res.status, AllocationStatus::Failed, "{ctx}");
                let df = largest_difference(alloc.thrusts(), &f_ref);
                assert!(df <= 1e-9, "{ctx}: {df:e} N from the reference");
                let excess = wheel_excess(t, alloc.thrusts(), &wheels);
                assert!(
                    excess <= 1e-12,
                    "{ctx}: a wheel overloaded by {excess:e} N·m"
                );
            }
        }
    }
}

#[test]
fn a_momentum_dump_is_certified_with_the_dump_periods_weights() {
    // The simulation's dump periods (crate::momentum, sim/actuators.rs): a dump torque
    // −k h_w within ±0.02 N·m asked of the thrusters while the wheels deliver the law's small
    // command within ±0.1 N·m, the torque weighted 10⁴ times more, the regularization
    // and the fuel price alike (the same problem as the force weighted 10⁴ times less), the
    // force demand from well inside the envelope to all the thrusters together.
    // Truth: the same QP by the reference active-set solver, and its KKT conditions.
    let mut rng = Rng::new(27);
    let w = AllocationWeights {
        torque_weight: 1e4,
        fuel_weight: 1e-4,
        regularization: 1e-6,
        ..AllocationWeights::default()
    };
    let (mut cases, mut fast, mut worst) = (0, 0, 0.0f64);
    for t in [default_layout(), degraded_layout()] {
        let u = limits(&t);
        let mut a = Allocator::new(&t, &w).unwrap();
        for i in 0..200 {
            let h_w = rng.normal3() * 2.0;
            let dump = h_w.map(|h| (-0.05 * h).clamp(-0.02, 0.02));
            let command = rng.normal3() * 0.003;
            let wheels = WheelTorque {
                command_b_nm: command,
                min_b_nm: Vector3::repeat(-0.1),
                max_b_nm: Vector3::repeat(0.1),
            };
            let force = rng.normal3() * [0.01, 0.1, 1.0, 4.0][i % 4];
            let res = a.allocate_with_wheels(&force, &dump, Some(&wheels));
            let ctx = format!("demand {i}: {res:?}");
            assert_ne!(res.status, AllocationStatus::Failed, "{ctx}");
            assert!(!res.wheels_overloaded, "{ctx}");
            let (h, g) = qp(&t, &w, &force, &dump);
            let (ac, bc) = wheel_constraints(&t, &wheels);
            let f_ref = reference_general(&h, &g, &ac, &bc, &u);
            let got = a.thrusts();
            let (o_ref, o_got) = (
                objective(&t, &w, &f_ref, &force, &dump),
                objective(&t, &w, got, &force, &dump),
            );
            assert!(
                (o_got - o_ref).abs() <= 1e-8 * o_ref.abs().max(1e-12),
                "{ctx}\nobjective {o_got:e} vs reference {o_ref:e}"
            );
            assert!(wheel_excess(&t, got, &wheels) <= 1e-12, "{ctx}");
            assert!(
                got.iter().zip(&u).all(|(f, m)| (0.0..=*m).contains(f)),
                "{ctx}"
            );
            // The dump comes first: at the optimum a force error ΔF the thrusters cannot
            // remove is traded against a torque error of about (w_F/w_τ)|ΔF| times
            // |B_F|/|B_τ| (≈ 2 for these arms), 10⁴ times smaller, and the fuel price offsets
            // it by about 2ρ/w_τ.
            let miss = (res.torque_b_nm - dump).amax();
            let ratio = miss / (1e-9 + res.force_residual_n / 1e4 + 2.0 * w.fuel_weight / 1e4);
            worst = worst.max(ratio);
            assert!(ratio < 2.5, "{ctx}: dump missed by {miss:e} N·m");
            cases += 1;
            fast += usize::from(res.fast_path);
        }
    }
    eprintln!(
        "{cases} dump allocations, {fast} by the fast path; the dump missed by at most {worst:.2} × |ΔF|/10⁴"
    );
}
