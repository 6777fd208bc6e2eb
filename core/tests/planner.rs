//! Planner tests against independent truth:
//! * the worked example of patent KR 10-0865904 ¶109, with the values tabulated in DESIGN.md §2
//!   (computed independently of this code) and the closed forms they come from;
//! * the literal claim-4 formulas (eq 19–27, acos forms and B's special axis) for N = 3;
//! * geometric properties that must hold for any formation: pointing, unit norm, invariance.

#![allow(clippy::needless_range_loop)] // index loops read like the equations

use boresight_core::attitude::{Quat, angle_between, axis_angle_matrix};
use boresight_core::planner::{Plan, PlanError, SatelliteSpec, plan};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

fn sat(name: &str, r: [f64; 3]) -> SatelliteSpec {
    SatelliteSpec {
        name: name.to_string(),
        r_h_m: Vector3::from(r),
        q_bh: Quat::IDENTITY,
    }
}

fn patent() -> (Vec<SatelliteSpec>, Vector3<f64>) {
    let r3 = 3f64.sqrt();
    (
        vec![
            sat("A", [50.0 * r3, 0.0, -50.0]),
            sat("B", [-50.0 * r3, 0.0, -50.0]),
            sat("C", [0.0, 0.0, 100.0]),
        ],
        Vector3::new(100.0, -100.0, 100.0),
    )
}

fn max_abs(m: Matrix3<f64>) -> f64 {
    m.iter().fold(0.0_f64, |a, x| a.max(x.abs()))
}

/// Tolerance of the patent table: its values carry nine decimals.
const TABLE_TOL: f64 = 1e-9;

#[test]
fn patent_example_matches_the_design_table() {
    let (sats, target) = patent();
    let p = plan(&sats, &target).expect("patent example plans");
    let f = &p.formation;
    assert!(f.centroid_h_m.norm() < 1e-12, "X = {:?}", f.centroid_h_m);
    assert!((f.normal_h - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-15);
    // κ = angle((0,−1,0), (1,−1,1)) = acos(1/√3) = 54.7356103172…°
    let kappa_truth = (1.0 / 3f64.sqrt()).acos();
    assert!((f.kappa_rad - kappa_truth).abs() < 1e-15);
    assert!((f.kappa_rad.to_degrees() - 54.7356103).abs() < 1e-7);
    // A' = (50 + 50/√3, 50 − 50/√3, −100/√3): the table's (78.867513, 21.132487, −57.735027).
    let r3 = 3f64.sqrt();
    let a_after = Vector3::new(50.0 + 50.0 / r3, 50.0 - 50.0 / r3, -100.0 / r3);
    assert!((p.satellites[0].r_after_h_m - a_after).norm() < TABLE_TOL);
    assert!(
        (p.satellites[0].r_after_h_m - Vector3::new(78.867513, 21.132487, -57.735027)).norm()
            < 1e-6
    );

    let q_table = [
        [0.162528792, -0.281508125, 0.888073834, 0.325057584],
        [0.444036917, 0.0, 0.888073834, 0.118979333],
        [0.547076042, -0.384547250, 0.709604834, 0.222018458],
    ];
    let slew_table_deg = [142.0619, 166.3336, 154.3448];
    for (i, s) in p.satellites.iter().enumerate() {
        assert!(
            (s.gamma_rad.to_degrees() - 30.0).abs() < TABLE_TOL,
            "γ_{i} = {}",
            s.gamma_rad.to_degrees()
        );
        let q = s.q_bh_cmd.to_array();
        for k in 0..4 {
            assert!(
                (q[k] - q_table[i][k]).abs() < TABLE_TOL,
                "q_d[{i}][{k}] = {} vs {}",
                q[k],
                q_table[i][k]
            );
        }
        // From the identity the slew is the commanded rotation angle, 2 atan2(|q_v|, q4).
        let qt = Quat::from_array(q_table[i]);
        assert!((s.slew_rad - qt.angle_rad()).abs() < 1e-8);
        assert!((s.slew_rad.to_degrees() - slew_table_deg[i]).abs() < 5e-5);
        assert!((s.slew_axis_b - qt.v / qt.v.norm()).norm() < 1e-8);
    }
}

#[test]
fn patent_boresights_point_at_the_target() {
    let (sats, target) = patent();
    let p = plan(&sats, &target).unwrap();
    for s in &p.satellites {
        let los = target - s.r_after_h_m;
        let from_q = s.q_bh_cmd.attitude_matrix().transpose() * Vector3::z();
        assert!(angle_between(&from_q, &los) < 1e-15 * 4.0);
        assert!((from_q - s.boresight_h).norm() < 1e-15 * 4.0);
    }
}

/// Claim 4 as printed: l_A = z' × unit(A'X), l_B = R2 R1 e_x, l_C = z' × unit(C'X),
/// γ = π/2 − acos(…), R via eq 21/26/27, C = R_i R2 R1.
fn claim4_literal(p: &Plan, sats: &[SatelliteSpec], target: &Vector3<f64>) -> [Matrix3<f64>; 3] {
    let x = p.formation.centroid_h_m;
    let r2r1 = p.formation.rot2_h * p.formation.dcm_hv;
    let z_after = r2r1 * Vector3::z();
    let rodrigues_eq21 = |l: Vector3<f64>, g: f64| {
        let (s, c) = g.sin_cos();
        let v = 1.0 - c;
        Matrix3::new(
            l[0] * l[0] * v + c,
            l[0] * l[1] * v - l[2] * s,
            l[0] * l[2] * v + l[1] * s,
            l[0] * l[1] * v + l[2] * s,
            l[1] * l[1] * v + c,
            l[1] * l[2] * v - l[0] * s,
            l[2] * l[0] * v - l[1] * s,
            l[2] * l[1] * v + l[0] * s,
            l[2] * l[2] * v + c,
        )
    };
    let mut out = [Matrix3::zeros(); 3];
    for i in 0..3 {
        let after = x + p.formation.rot2_h * (sats[i].r_h_m - x);
        let to_x = x - after;
        let to_t = target - after;
        let gamma =
            std::f64::consts::FRAC_PI_2 - (to_t.dot(&to_x) / (to_t.norm() * to_x.norm())).acos();
        let axis = if i == 1 {
            r2r1 * Vector3::x()
        } else {
            z_after.cross(&(to_x / to_x.norm()))
        };
        out[i] = rodrigues_eq21(axis, gamma) * r2r1;
    }
    out
}

#[test]
fn claim4_literal_formulas_agree_on_the_patent_example() {
    let (sats, target) = patent();
    let p = plan(&sats, &target).unwrap();
    let c = claim4_literal(&p, &sats, &target);
    for i in 0..3 {
        assert!(max_abs(c[i] - p.satellites[i].dcm_hb_cmd) < 1e-14, "C_{i}");
    }
    // Eq 31–34 applied to C as printed give the conjugate of the commanded attitude (DESIGN §1).
    let cm = c[0];
    let q4 = (cm.trace() + 1.0).sqrt() / 2.0;
    let eq31 = Quat::new(
        (cm[(1, 2)] - cm[(2, 1)]) / (4.0 * q4),
        (cm[(2, 0)] - cm[(0, 2)]) / (4.0 * q4),
        (cm[(0, 1)] - cm[(1, 0)]) / (4.0 * q4),
        q4,
    );
    let conj = p.satellites[0].q_bh_cmd.conjugate();
    assert!((eq31.v - conj.v).norm() < 1e-12 && (eq31.s - conj.s).abs() < 1e-12);
}

#[test]
fn slew_from_a_nonidentity_attitude() {
    let (mut sats, target) = patent();
    let q_cmd = plan(&sats, &target).unwrap().satellites[0].q_bh_cmd;
    // Start 10° about body x away from the command: the slew is 10° about ∓x.
    let off = Quat::from_axis_angle(&Vector3::x(), 10f64.to_radians());
    sats[0].q_bh = off * q_cmd;
    let s = &plan(&sats, &target).unwrap().satellites[0];
    assert!((s.slew_rad.to_degrees() - 10.0).abs() < 1e-12);
    assert!((s.slew_axis_b - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
    // Already there: no slew, zero axis.
    sats[0].q_bh = q_cmd;
    let s = &plan(&sats, &target).unwrap().satellites[0];
    assert!(s.slew_rad < 1e-7 && s.slew_axis_b.norm() <= 1.0);
}

// ---------------------------------------------------------------- degenerate input

fn err(sats: &[SatelliteSpec], target: [f64; 3]) -> PlanError {
    plan(sats, &Vector3::from(target)).expect_err("degenerate input must fail")
}

#[test]
fn too_few_satellites() {
    let (sats, t) = patent();
    assert_eq!(
        err(&sats[..2], t.into()),
        PlanError::TooFewSatellites { count: 2 }
    );
    assert_eq!(err(&[], t.into()).case(), "too_few_satellites");
}

#[test]
fn coincident_satellites_are_named() {
    let (mut sats, t) = patent();
    sats.push(sat("D", [0.0, 0.0, 100.0]));
    match err(&sats, t.into()) {
        PlanError::CoincidentSatellites { first, second, .. } => {
            assert_eq!((first.as_str(), second.as_str()), ("C", "D"))
        }
        e => panic!("wrong error {e:?}"),
    }
    let all_same = vec![
        sat("P", [1.0, 2.0, 3.0]),
        sat("Q", [1.0, 2.0, 3.0]),
        sat("R", [1.0, 2.0, 3.0]),
    ];
    assert_eq!(
        err(&all_same, [0.0, 0.0, 0.0]).case(),
        "coincident_satellites"
    );
}

#[test]
fn collinear_satellites() {
    let sats = vec![
        sat("A", [0.0, 0.0, 0.0]),
        sat("B", [10.0, 10.0, 0.0]),
        sat("C", [30.0, 30.0, 0.0]),
    ];
    match err(&sats, [0.0, 0.0, 500.0]) {
        PlanError::Collinear { names, .. } => assert_eq!(names, ["A", "B", "C"]),
        e => panic!("wrong error {e:?}"),
    }
    // Off the line by one part in 1e12 of the size is still collinear; by 1e-6 it is not.
    let nearly = vec![
        sat("A", [0.0, 0.0, 0.0]),
        sat("B", [10.0, 10.0, 3e-11]),
        sat("C", [30.0, 30.0, 0.0]),
    ];
    assert_eq!(err(&nearly, [0.0, 0.0, 500.0]).case(), "collinear");
    let thin = vec![
        sat("A", [0.0, 0.0, 0.0]),
        sat("B", [10.0, 10.0, 3e-5]),
        sat("C", [30.0, 30.0, 0.0]),
    ];
    assert!(plan(&thin, &Vector3::new(0.0, 0.0, 500.0)).is_ok());
    // Four on a line (the general normal).
    let four: Vec<_> = (0..4)
        .map(|i| sat(&format!("S{i}"), [i as f64, 2.0 * i as f64, -(i as f64)]))
        .collect();
    assert_eq!(err(&four, [0.0, 0.0, 500.0]).case(), "collinear");
}

#[test]
fn bow_tie_order_cancels_the_normal() {
    let sats = vec![
        sat("A", [100.0, 0.0, 0.0]),
        sat("C", [-100.0, 0.0, 0.0]),
        sat("B", [0.0, 100.0, 0.0]),
        sat("D", [0.0, -100.0, 0.0]),
    ];
    assert_eq!(err(&sats, [0.0, 0.0, 1000.0]).case(), "vanishing_normal");
}

#[test]
fn target_at_centroid() {
    let (sats, _) = patent();
    assert_eq!(err(&sats, [0.0, 0.0, 0.0]).case(), "target_at_centroid");
    assert_eq!(err(&sats, [1e-10, 0.0, 0.0]).case(), "target_at_centroid");
}

#[test]
fn satellite_on_target_after_rotation() {
    // Four satellites with D on the structure normal through the centroid. With offsets from
    // X p = (1,0,0), q = (0,1,0), r = (x, −2−x, z), z² = −(1+x)(2x+1) and d = −(p+q+r), the
    // N = 4 area normal S/2 = q×p + r×q + r×p is parallel to d (solved by hand; x = −3/4).
    // The target at D then gives κ = 0: nothing moves and D sits on the target.
    let z = 0.125f64.sqrt();
    let x0 = Vector3::new(10.0, 20.0, 30.0);
    let offsets = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [-0.75, -1.25, z],
        [-0.25, 0.25, -z],
    ];
    let sats: Vec<_> = ["A", "B", "C", "D"]
        .iter()
        .zip(offsets)
        .map(|(n, o)| sat(n, (x0 + Vector3::from(o) * 100.0).into()))
        .collect();
    let d = sats[3].r_h_m;
    let f = plan(&sats, &(x0 + (d - x0) * 10.0)).unwrap().formation;
    assert!(
        angle_between(&f.normal_h, &(d - x0)) < 1e-15 * 4.0,
        "D is on the +normal"
    );
    match err(&sats, d.into()) {
        PlanError::SatelliteOnTarget { name, .. } => assert_eq!(name, "D"),
        e => panic!("wrong error {e:?}"),
    }
}

#[test]
fn non_finite_input_is_named() {
    let (mut sats, t) = patent();
    sats[1].r_h_m.y = f64::NAN;
    match err(&sats, t.into()) {
        PlanError::NonFinite { what, .. } => assert_eq!(what, "satellite \"B\" position y"),
        e => panic!("wrong error {e:?}"),
    }
    let (sats, _) = patent();
    assert_eq!(err(&sats, [0.0, f64::INFINITY, 0.0]).case(), "non_finite");
    let (mut sats, t) = patent();
    sats[2].q_bh = Quat::new(0.0, 0.0, 0.0, 2.0);
    assert_eq!(err(&sats, t.into()).case(), "non_unit_attitude");
    let (mut sats, t) = patent();
    for s in &mut sats {
        s.r_h_m *= 1e300;
    }
    assert_eq!(err(&sats, (t * 1e300).into()).case(), "overflow");
}

#[test]
fn structure_parallel_to_target_direction() {
    // κ = 0: the normal already points at the target; κ = π: it points away.
    let (sats, _) = patent();
    let p0 = plan(&sats, &Vector3::new(0.0, -500.0, 0.0)).unwrap();
    assert_eq!(p0.formation.kappa_rad, 0.0);
    assert_eq!(p0.formation.rot2_h, Matrix3::identity());
    let pi = plan(&sats, &Vector3::new(0.0, 500.0, 0.0)).unwrap();
    assert!((pi.formation.kappa_rad - std::f64::consts::PI).abs() < 1e-15);
    for (p, t) in [(p0, [0.0, -500.0, 0.0]), (pi, [0.0, 500.0, 0.0])] {
        for s in &p.satellites {
            assert!(angle_between(&s.boresight_h, &(Vector3::from(t) - s.r_after_h_m)) < 1e-12);
            assert!(s.gamma_rad.is_finite() && s.slew_rad.is_finite());
        }
    }
}

// ---------------------------------------------------------------- properties

fn formation() -> impl Strategy<Value = (Vec<SatelliteSpec>, Vector3<f64>)> {
    formation_of(3..=8)
}

prop_compose! {
    fn formation_of(sizes: std::ops::RangeInclusive<usize>)(n in sizes)(
        pts in prop::collection::vec(prop::array::uniform3(-1000.0f64..1000.0), n),
        dir in prop::array::uniform3(-1.0f64..1.0),
        range in 2.0f64..10.0,
        coplanar in any::<bool>(),
        atts in prop::collection::vec(prop::array::uniform4(-1.0f64..1.0), n),
    ) -> (Vec<SatelliteSpec>, Vector3<f64>) {
        let sats: Vec<_> = pts.iter().zip(&atts).enumerate().map(|(i, (p, q))| {
            let mut r = Vector3::from(*p);
            if coplanar { r.z = 0.3 * r.x - 0.2 * r.y + 40.0; }
            let q = Quat::from_array(*q);
            let q = if q.norm() < 1e-3 { Quat::IDENTITY } else { q.normalized() };
            SatelliteSpec { name: format!("S{i}"), r_h_m: r, q_bh: q }
        }).collect();
        let dir = Vector3::from(dir);
        let dir = if dir.norm() < 1e-3 { Vector3::z() } else { dir.normalize() };
        let centroid = sats.iter().fold(Vector3::zeros(), |a, s| a + s.r_h_m) / sats.len() as f64;
        let radius = sats.iter().map(|s| (s.r_h_m - centroid).norm()).fold(0.0, f64::max);
        (sats, centroid + dir * radius * range)
    }
}

fn rotation(axis: [f64; 3], angle: f64) -> Matrix3<f64> {
    let a = Vector3::from(axis);
    let a = if a.norm() < 1e-3 {
        Vector3::x()
    } else {
        a.normalize()
    };
    axis_angle_matrix(&a, angle)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn every_boresight_points_at_the_target((sats, target) in formation()) {
        let p = plan(&sats, &target).expect("random formations are not degenerate");
        for s in &p.satellites {
            let los = target - s.r_after_h_m;
            // Truth: the line of sight itself, compared by atan2(|a×b|, a·b) (not acos).
            let from_q = s.q_bh_cmd.attitude_matrix().transpose() * Vector3::z();
            prop_assert!(angle_between(&from_q, &los) < 1e-12);
            prop_assert!(angle_between(&s.boresight_h, &los) < 1e-12);
            prop_assert!((from_q - s.boresight_h).norm() < 1e-12);
            prop_assert!((s.q_bh_cmd.norm() - 1.0).abs() < 1e-15 * 4.0);
            prop_assert!(s.q_bh_cmd.s >= 0.0);
            prop_assert!((s.dcm_hb_cmd.determinant() - 1.0).abs() < 1e-12);
            prop_assert!(s.gamma_rad.is_finite() && s.slew_rad.is_finite());
        }
        // R2 turns the structure normal onto XT.
        let u = (target - p.formation.centroid_h_m).normalize();
        prop_assert!(angle_between(&(p.formation.rot2_h * p.formation.normal_h), &u) < 1e-12);
    }

    #[test]
    fn claim4_literal_agrees_for_three((sats, target) in formation_of(3..=3)) {
        let p = plan(&sats, &target).unwrap();
        let c = claim4_literal(&p, &sats, &target);
        for i in 0..3 {
            // acos in eq 20/23/25 loses ~1e-8 near its ends; away from them 1e-12 holds.
            prop_assert!(max_abs(c[i] - p.satellites[i].dcm_hb_cmd) < 1e-9, "C_{} differs", i);
        }
    }

    #[test]
    fn translation_moves_results_along((sats, target) in formation(),
                                       d in prop::array::uniform3(-5000.0f64..5000.0)) {
        let d = Vector3::from(d);
        let p = plan(&sats, &target).unwrap();
        let moved: Vec<_> = sats.iter().map(|s| SatelliteSpec { r_h_m: s.r_h_m + d, ..s.clone() }).collect();
        let q = plan(&moved, &(target + d)).unwrap();
        prop_assert!((q.formation.centroid_h_m - p.formation.centroid_h_m - d).norm() < 1e-9);
        prop_assert!((q.formation.kappa_rad - p.formation.kappa_rad).abs() < 1e-9);
        for (a, b) in p.satellites.iter().zip(&q.satellites) {
            prop_assert!((b.r_after_h_m - a.r_after_h_m - d).norm() < 1e-8);
            prop_assert!((b.gamma_rad - a.gamma_rad).abs() < 1e-9);
            prop_assert!(max_abs(b.q_bh_cmd.attitude_matrix() - a.q_bh_cmd.attitude_matrix()) < 1e-9);
            prop_assert!((b.slew_rad - a.slew_rad).abs() < 1e-8);
        }
    }

    #[test]
    fn rotation_moves_results_along((sats, target) in formation(),
                                    axis in prop::array::uniform3(-1.0f64..1.0), angle in -3.1f64..3.1) {
        let r = rotation(axis, angle);
        let q_r = Quat::from_attitude_matrix(&r); // A(q_r) = R, so A(q ⊗ q_r) = A(q) R
        let p = plan(&sats, &target).unwrap();
        let turned: Vec<_> = sats.iter().map(|s| SatelliteSpec {
            r_h_m: r * s.r_h_m,
            q_bh: s.q_bh * q_r.conjugate(), // A' = A Rᵀ: the same attitude relative to the turned scene
            ..s.clone()
        }).collect();
        let q = plan(&turned, &(r * target)).unwrap();
        prop_assert!((q.formation.normal_h - r * p.formation.normal_h).norm() < 1e-9);
        prop_assert!((q.formation.kappa_rad - p.formation.kappa_rad).abs() < 1e-9);
        for (a, b) in p.satellites.iter().zip(&q.satellites) {
            prop_assert!((b.r_after_h_m - r * a.r_after_h_m).norm() < 1e-8);
            prop_assert!((b.boresight_h - r * a.boresight_h).norm() < 1e-9);
            prop_assert!((b.gamma_rad - a.gamma_rad).abs() < 1e-9);
            prop_assert!(max_abs(b.q_bh_cmd.attitude_matrix() - a.q_bh_cmd.attitude_matrix() * r.transpose()) < 1e-9);
            prop_assert!((b.slew_rad - a.slew_rad).abs() < 1e-8);
        }
    }
}

#[test]
fn a_lone_satellite_turns_its_boresight_onto_the_target_by_the_minimal_slew() {
    use boresight_core::planner::plan_any;
    let q0 = Quat::from_axis_angle(&Vector3::new(1.0, -2.0, 0.5).normalize(), 0.8);
    let sat = SatelliteSpec {
        name: "solo".into(),
        r_h_m: Vector3::new(10.0, 20.0, -5.0),
        q_bh: q0,
    };
    let target = Vector3::new(-300.0, 50.0, 400.0);
    let p = plan_any(std::slice::from_ref(&sat), &target).unwrap();
    let s = &p.satellites[0];
    let los = (target - sat.r_h_m).normalize();
    // Truth: the boresight is the line of sight, and the minimal slew is the angle between
    // the current boresight and it (any other rotation doing the job is larger).
    assert!((s.boresight_h - los).norm() < 1e-15);
    let z0 = q0.transform_inverse(&Vector3::z());
    let minimal = z0.cross(&los).norm().atan2(z0.dot(&los));
    assert!(
        (s.slew_rad - minimal).abs() < 1e-14,
        "{} vs {minimal}",
        s.slew_rad
    );
    assert_eq!(s.r_after_h_m, sat.r_h_m);
    assert_eq!(p.formation.kappa_rad, 0.0);
    // Two satellites are still no formation, and a satellite on the target is degenerate.
    let two = [
        sat.clone(),
        SatelliteSpec {
            name: "b".into(),
            ..sat.clone()
        },
    ];
    assert_eq!(
        plan_any(&two, &target).unwrap_err(),
        PlanError::TooFewSatellites { count: 2 }
    );
    assert_eq!(
        plan_any(std::slice::from_ref(&sat), &sat.r_h_m)
            .unwrap_err()
            .case(),
        "satellite_on_target"
    );
}
