//! The wheels as a gyrostat in the truth (DESIGN.md §10): a torque-free body whose wheels hold
//! their momentum, checked in the CSV against an independent integration and the conservation
//! laws; and a formation held on LVLH for a day, whose wheels store the gyrostat's bounded
//! momentum (a closed form), not a growing one.

mod common;

use boresight_core::scenario::{AimFrom, Mission, Scenario};
use boresight_core::sim::Simulation;
use common::root;
use nalgebra::{Matrix3, Vector3, Vector4};

/// J = (10, 12, 8) kg·m², wheels (0, 0, 5) N·m·s, rates of order 0.01–0.02 rad/s, no control:
/// the gyrostat nutates at about |h_w|/√(J1 J2) ≈ 0.46 rad/s, so the step is 0.005 s (RK4's
/// error then ~1e-13 of the rate over the run).
const TORQUE_FREE: &str = r#"Mission(
    name: "Torque-free gyrostat",
    orbit: (radius_m: 7200000.0),
    target: (position_m: (0.0, 0.0, 1000.0)),
    satellites: [(
        name: "G",
        position_m: (0.0, 0.0, 0.0),
        attitude_q: (0.18257418583505536, 0.3651483716701107, 0.5477225575051661, 0.7302967433402214),
        angular_velocity_rad_s: (0.01, -0.02, 0.015),
        inertia_kg_m2: (10.0, 12.0, 8.0),
    )],
    maneuver_s: 0.0,
    control: (position: false, attitude: false),
    wheels: (max_momentum_nms: 10.0, initial_momentum_nms: (0.0, 0.0, 5.0)),
    sim: (duration_s: 600.0, dt_s: 0.005, control_dt_s: 0.005, output_interval_s: 1.0),
)
"#;

const J: [f64; 3] = [10.0, 12.0, 8.0];
const H_W: [f64; 3] = [0.0, 0.0, 5.0];

/// A(q) of a Shuster scalar-last quaternion: `(q4² − |q_v|²) I + 2 q_v q_vᵀ − 2 q4 [q_v×]`.
fn dcm(q: &Vector4<f64>) -> Matrix3<f64> {
    let v = Vector3::new(q[0], q[1], q[2]);
    let s = q[3];
    Matrix3::identity() * (s * s - v.norm_squared()) + v * v.transpose() * 2.0
        - v.cross_matrix() * (2.0 * s)
}

/// q̇ = ½ Ω(ω) q, `Ω(ω) = [[−[ω×], ω], [−ωᵀ, 0]]`.
fn q_dot(q: &Vector4<f64>, w: &Vector3<f64>) -> Vector4<f64> {
    let v = Vector3::new(q[0], q[1], q[2]);
    let dv = (w * q[3] - w.cross(&v)) * 0.5;
    Vector4::new(dv.x, dv.y, dv.z, -0.5 * w.dot(&v))
}

/// LVLH → N of the default circular equatorial orbit at `t`: ŷ = r̂ = (cos u, sin u, 0),
/// ẑ = (0, 0, 1), x̂ = ŷ × ẑ, u = n t (DESIGN.md §1, §3).
fn dcm_nh(t: f64, n: f64) -> Matrix3<f64> {
    let u = n * t;
    let y = Vector3::new(u.cos(), u.sin(), 0.0);
    let z = Vector3::z();
    Matrix3::from_columns(&[y.cross(&z), y, z])
}

/// One CSV row: t, q_bh (q1..q4), ω_bn_b, h_w.
struct Row {
    t: f64,
    q_bh: Vector4<f64>,
    w: Vector3<f64>,
    h: Vector3<f64>,
}

fn read_rows(path: &std::path::Path) -> Vec<Row> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let cols = [
        "t_s", "q1", "q2", "q3", "q4", "wx_rad_s", "wy_rad_s", "wz_rad_s", "hwx_nms", "hwy_nms",
        "hwz_nms",
    ]
    .map(col);
    lines
        .map(|l| {
            let f: Vec<f64> = l
                .split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect();
            let v = cols.map(|c| f[c]);
            Row {
                t: v[0],
                q_bh: Vector4::new(v[1], v[2], v[3], v[4]),
                w: Vector3::new(v[5], v[6], v[7]),
                h: Vector3::new(v[8], v[9], v[10]),
            }
        })
        .collect()
}

#[test]
fn a_torque_free_gyrostat_matches_an_independent_integration_and_conserves_h_and_energy() {
    let dir = tempfile::tempdir().unwrap();
    let mission = dir.path().join("gyrostat.ron");
    std::fs::write(&mission, TORQUE_FREE).unwrap();
    let out = dir.path().join("out");
    let o = common::batch(mission.to_str().unwrap(), &out, &["--quiet"]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let rows = read_rows(&out.join("timeseries_G.csv"));
    assert_eq!(rows.len(), 601);

    let n = (3.986004418e14_f64 / 7.2e6_f64.powi(3)).sqrt();
    let j = Matrix3::from_diagonal(&Vector3::from(J));
    let h_w = Vector3::from(H_W);
    // The body's attitude in N from the CSV's LVLH one: A(q_bn) = A(q_bh) dcm_hn.
    let a_bn = |r: &Row| dcm(&r.q_bh) * dcm_nh(r.t, n).transpose();
    let momentum_n = |r: &Row| a_bn(r).transpose() * (j * r.w + r.h);
    let energy = |r: &Row| 0.5 * r.w.dot(&(j * r.w));

    // The independent reference: with no torque the inertial momentum H_n is constant, so the
    // attitude alone is integrated, q̇ = ½ Ω(ω(q)) q with ω(q) = J⁻¹(A(q) H_n − h_w): a
    // different formulation from the engine's Euler equations, by RK4 at a 1 ms step (its
    // error below 1e-15 rad/s here), starting from the CSV's first row.
    let h_n = momentum_n(&rows[0]);
    let rate = |q: &Vector4<f64>| {
        let qn = q / q.norm();
        j.try_inverse().unwrap() * (dcm(&qn) * h_n - h_w)
    };
    let q0 = {
        let m = a_bn(&rows[0]);
        // The quaternion of A(q_bn) (Shepperd's method is not needed: q4 is far from 0 here).
        let s = 0.5 * (1.0 + m.trace()).sqrt();
        Vector4::new(
            (m[(1, 2)] - m[(2, 1)]) / (4.0 * s),
            (m[(2, 0)] - m[(0, 2)]) / (4.0 * s),
            (m[(0, 1)] - m[(1, 0)]) / (4.0 * s),
            s,
        )
    };
    assert!(
        (rate(&q0) - rows[0].w).norm() < 1e-15,
        "the reference starts at the CSV's rate"
    );
    let h = 1e-3;
    let mut q = q0;
    let mut t = 0.0;
    let mut worst_rate = 0.0_f64;
    let (mut worst_h, mut worst_e) = (0.0_f64, 0.0_f64);
    let (h0, e0) = (h_n.norm(), energy(&rows[0]));
    for r in &rows {
        while t < r.t - 0.5 * h {
            let f = |q: &Vector4<f64>| q_dot(q, &rate(q));
            let k1 = f(&q);
            let k2 = f(&(q + k1 * (0.5 * h)));
            let k3 = f(&(q + k2 * (0.5 * h)));
            let k4 = f(&(q + k3 * h));
            q += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
            q /= q.norm();
            t += h;
        }
        worst_rate = worst_rate.max((rate(&q) - r.w).amax());
        worst_h = worst_h.max((momentum_n(r) - h_n).norm() / h0);
        worst_e = worst_e.max((energy(r) - e0).abs() / e0);
        // Control off: the wheels hold their momentum exactly.
        assert_eq!(r.h, h_w, "t = {}", r.t);
    }
    eprintln!(
        "gyrostat over 600 s: body rate against the reference {worst_rate:.3e} rad/s, |ΔH|/|H| {worst_h:.3e}, ΔE/E {worst_e:.3e}"
    );
    // The acceptance tolerances.
    assert!(worst_rate < 1e-8, "{worst_rate}");
    assert!(worst_h < 1e-10, "{worst_h}");
    assert!(worst_e < 1e-10, "{worst_e}");
    // The wheels do couple: the body's rate is far from that of a rigid body without them.
    let rigid = rows[0].w.norm();
    assert!(
        rows.iter().any(|r| (r.w - rows[0].w).norm() > 0.5 * rigid),
        "the wheels' momentum must make the body nutate"
    );
}

#[test]
fn a_satellite_held_on_lvlh_for_a_day_stores_the_gyrostats_bounded_momentum() {
    // The patent's formation held on its planned attitudes (a step command, position control
    // off, aimed from guidance's placement so the command stays fixed in LVLH) for one day.
    // Truth, a closed form: held at a constant rate ω (body axes) with no external torque, the
    // total momentum H_b = Jω + h_w is fixed in N, so in the body it turns about ω at −|ω|:
    // h_w(t) = R(ω̂, −|ω|(t − t1)) (Jω + h_w(t1)) − Jω, bounded by |h_w(t1)| + 2|(Jω)⊥|. Today's
    // rigid truth instead had the wheels absorb ω × Jω for ever (0.158 N·m·s a day for A).
    let path = root().join("missions").join("kr0865904.ron");
    let mut m: Mission = boresight::mission::load(&path).unwrap();
    m.maneuver_s = 0.0;
    m.control.position = false;
    m.guidance.aim_from = AimFrom::Guidance;
    m.sim.duration_s = 86_400.0;
    m.sim.output_interval_s = 60.0;
    let rec = Simulation::new(&Scenario::new(m.clone()).unwrap())
        .run()
        .unwrap();
    let t1 = 600.0;
    for (i, s) in m.satellites.iter().enumerate() {
        let series = &rec.series[i];
        let start = series.iter().find(|x| x.t_s >= t1).unwrap();
        let w = start.omega_bn_b;
        let jw = Vector3::from(s.inertia_kg_m2).component_mul(&w);
        let total = jw + start.wheel_momentum_b_nms;
        let axis = w.normalize();
        let mut worst = 0.0_f64;
        let mut largest = 0.0_f64;
        for x in series.iter().filter(|x| x.t_s >= t1) {
            let turn = nalgebra::Rotation3::from_axis_angle(
                &nalgebra::Unit::new_unchecked(axis),
                -w.norm() * (x.t_s - start.t_s),
            );
            let expected = turn * total - jw;
            worst = worst.max((x.wheel_momentum_b_nms - expected).norm());
            largest = largest.max(x.wheel_momentum_b_nms.norm());
        }
        let perpendicular = (jw - axis * axis.dot(&jw)).norm();
        let bound = start.wheel_momentum_b_nms.norm() + 2.0 * perpendicular;
        eprintln!(
            "{} held on LVLH for a day: largest |h_w| {largest:.5} N·m·s (bound {bound:.5}), against the closed form {worst:.3e} N·m·s",
            s.name
        );
        // Tolerance: the closed form assumes the attitude exactly held; the loop holds it to
        // micro-arcseconds, and the wheels' momentum follows to 1e-6 N·m·s (measured ~1e-9).
        assert!(worst < 1e-6, "{}: {worst}", s.name);
        assert!(
            largest <= bound * (1.0 + 1e-6),
            "{}: {largest} > {bound}",
            s.name
        );
        // Bounded, not growing: the last hours are no larger than the bound, which a steady
        // ω × Jω absorbed for a day would have passed many times over.
        assert!(bound < 0.05, "{}: {bound}", s.name);
    }
}
