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

use boresight_core::allocation::{
    AllocationStatus, AllocationWeights, Allocator, Thruster, default_layout,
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
        let df = got
            .iter()
            .zip(&f_ref)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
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
        let df = a
            .thrusts()
            .iter()
            .zip(fresh.thrusts())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        let raw = a
            .thrusts()
            .iter()
            .zip(fresh.clarabel_iterate())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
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
