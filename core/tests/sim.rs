//! The closed loop against independent truth: two-body motion, conservation laws, the closed
//! form of constant-rate kinematics, the eq 41 Lyapunov function, and the patent mission.

use boresight_core::attitude::{Quat, angle_between};
use boresight_core::chief::ChiefModel;
use boresight_core::control::{self, AttitudeLaw, FeedForward};
use boresight_core::dynamics::{self, Actuation, Inertia, RelativeOrbit, SatState, World};
use boresight_core::guidance::Desired;
use boresight_core::orbit::{CircularOrbit, MU_EARTH_M3_S2};
use boresight_core::scenario::{Mission, Scenario, ScenarioError};
use boresight_core::sim::{Sample, Simulation};
use boresight_core::units::ARCSEC_PER_RAD;
use nalgebra::{Vector3, Vector6};

fn patent_spec() -> Mission {
    let spec = Mission::patent_example();
    // The example is what the issue describes: the patent's placement, 1800 s manoeuvre.
    assert_eq!(spec.satellites[2].position_m, [0.0, 0.0, 100.0]);
    assert_eq!(spec.maneuver_s, 1800.0);
    spec
}

// ---------------------------------------------------------------------------------------------
// Relative dynamics against two-body motion.

/// One RK4 step of inertial two-body motion. The state is kept as a compensated (Kahan) sum
/// `x + c`: at 7200 km a metre-sized increment loses ~1e-9 m to rounding each step, which
/// would otherwise pile up to ~1e-6 m over the 120,000 truth steps of an orbit.
fn two_body_rk4(x: &mut Vector6<f64>, c: &mut Vector6<f64>, dt: f64) {
    let f = |x: &Vector6<f64>| {
        let r = x.fixed_rows::<3>(0).into_owned();
        let a = -r * (MU_EARTH_M3_S2 / r.norm().powi(3));
        Vector6::new(x[3], x[4], x[5], a.x, a.y, a.z)
    };
    let k1 = f(x);
    let k2 = f(&(*x + k1 * (dt / 2.0)));
    let k3 = f(&(*x + k2 * (dt / 2.0)));
    let k4 = f(&(*x + k3 * dt));
    let y = (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0) - *c;
    let t = *x + y;
    *c = (t - *x) - y;
    *x = t;
}

#[test]
fn relative_dynamics_match_two_body_motion_over_one_orbit() {
    // Truth: chief on its analytic circular orbit, deputy propagated inertially (RK4, 0.05 s,
    // compensated sums), difference mapped into LVLH. Separations up to 10 km.
    let orbit = CircularOrbit::new(7.2e6, 0.6, 1.1, 0.4).unwrap();
    let n = orbit.mean_motion_rad_s();
    let rel = RelativeOrbit::new(orbit.radius_m(), n);
    let inertia = Inertia::new([1.0; 3]);
    let period = orbit.period_s();
    let cases = [
        (
            Vector3::new(100.0, -20.0, 30.0),
            Vector3::new(0.01, 0.02, -0.01),
        ),
        (
            Vector3::new(-3000.0, 1500.0, 2000.0),
            Vector3::new(-0.5, 1.0, 0.8),
        ),
        (
            Vector3::new(10_000.0, 0.0, 0.0),
            Vector3::new(0.0, 0.0, 0.0),
        ),
        (
            Vector3::new(0.0, 10_000.0, 0.0),
            Vector3::new(-2.0 * n * 10_000.0, 0.0, 0.0),
        ),
        (
            Vector3::new(0.0, 0.0, 10_000.0),
            Vector3::new(3.0, -1.0, 0.0),
        ),
    ];
    for (r0, v0) in cases {
        let (rc, vc) = orbit.chief_state_n(0.0);
        let dcm = orbit.dcm_nh(0.0);
        let rd = rc + dcm * r0;
        let vd = vc + dcm * (v0 + orbit.omega_hn_h().cross(&r0));
        let mut x = Vector6::new(rd.x, rd.y, rd.z, vd.x, vd.y, vd.z);
        let mut c = Vector6::zeros();
        let mut s = SatState {
            r_h_m: r0,
            v_h_m_s: v0,
            q_bn: Quat::IDENTITY,
            omega_bn_b: Vector3::zeros(),
        };
        // The simulation's own step, 0.5 s; truth at 0.05 s.
        let dt = 0.5;
        let steps = (period / dt).round() as usize;
        let mut worst: f64 = 0.0;
        for k in 1..=steps {
            for _ in 0..10 {
                two_body_rk4(&mut x, &mut c, dt / 10.0);
            }
            s = dynamics::rk4_step(
                &World::new(&rel, &test_chief(), &inertia),
                &s,
                &Actuation::default(),
                0.0,
                dt,
            );
            let t = k as f64 * dt;
            let (rc, vc) = orbit.chief_state_n(t);
            let dcm_hn = orbit.dcm_nh(t).transpose();
            let r_true = dcm_hn * (x.fixed_rows::<3>(0) - rc);
            let v_true = dcm_hn * (x.fixed_rows::<3>(3) - vc) - orbit.omega_hn_h().cross(&r_true);
            worst = worst.max((s.r_h_m - r_true).norm());
            assert!((s.v_h_m_s - v_true).norm() < 1e-7, "velocity at {t} s");
        }
        eprintln!("two-body check from {r0:?} m: worst {worst:e} m over one orbit");
        // The bound is 1e-5 m; the truth's own rounding floor is ~3e-8 m, so hold 1e-7.
        assert!(worst < 1e-7, "start {r0}: worst {worst:e} m over one orbit");
    }
}

// ---------------------------------------------------------------------------------------------
// Rigid body.

fn energy_and_momentum(j: &Inertia, s: &SatState) -> (f64, Vector3<f64>) {
    let h_b = j.times(&s.omega_bn_b);
    (0.5 * s.omega_bn_b.dot(&h_b), s.q_bn.transform_inverse(&h_b))
}

#[test]
fn torque_free_body_conserves_energy_and_inertial_momentum() {
    // Truth: conservation laws. Tolerance relative 1e-9 over 1000 s at the default 0.5 s step.
    let rel = RelativeOrbit::new(7.2e6, (MU_EARTH_M3_S2 / 7.2e6f64.powi(3)).sqrt());
    let j = Inertia::new([10.0, 12.0, 8.0]);
    let mut s = SatState {
        r_h_m: Vector3::zeros(),
        v_h_m_s: Vector3::zeros(),
        q_bn: Quat::from_axis_angle(&Vector3::new(1.0, 2.0, 3.0).normalize(), 0.7),
        // A tumble near the intermediate axis (J1 = 10 between 8 and 12), about 1.2 °/s.
        omega_bn_b: Vector3::new(0.02, 0.002, 0.004),
    };
    let (e0, h0) = energy_and_momentum(&j, &s);
    let (mut worst_e, mut worst_h): (f64, f64) = (0.0, 0.0);
    for _ in 0..2000 {
        s = dynamics::rk4_step(
            &World::new(&rel, &test_chief(), &j),
            &s,
            &Actuation::default(),
            0.0,
            0.5,
        );
        let (e, h) = energy_and_momentum(&j, &s);
        worst_e = worst_e.max(((e - e0) / e0).abs());
        worst_h = worst_h.max((h - h0).norm() / h0.norm());
    }
    eprintln!("torque-free 1000 s: energy {worst_e:e}, momentum {worst_h:e} (relative)");
    assert!(worst_e < 1e-9, "energy drift {worst_e:e}");
    assert!(worst_h < 1e-9, "momentum drift {worst_h:e}");
    // The tumble is not trivial: the rate has moved far from where it started.
    assert!((s.omega_bn_b - Vector3::new(0.02, 0.002, 0.004)).norm() > 1e-2);
}

/// Largest component error against the closed form over 600 s of constant-rate motion.
fn constant_rate_error(dt: f64) -> (f64, Quat, Quat) {
    let rel = RelativeOrbit::new(7.2e6, 1e-3);
    let j = Inertia::new([5.0; 3]); // a symmetric body keeps any rate
    let w = Vector3::new(0.01, -0.03, 0.02);
    let q0 = Quat::from_axis_angle(&Vector3::new(-1.0, 0.5, 2.0).normalize(), 2.0);
    let mut s = SatState {
        r_h_m: Vector3::zeros(),
        v_h_m_s: Vector3::zeros(),
        q_bn: q0,
        omega_bn_b: w,
    };
    let steps = (600.0 / dt) as usize;
    let omega_q = dynamics::quat_rate(&q0, &w); // ½ Ω(ω) q0
    let mut worst: f64 = 0.0;
    for k in 1..=steps {
        s = dynamics::rk4_step(
            &World::new(&rel, &test_chief(), &j),
            &s,
            &Actuation::default(),
            0.0,
            dt,
        );
        let t = k as f64 * dt;
        let (half_sin, half_cos) = (0.5 * w.norm() * t).sin_cos();
        let exact = Quat {
            v: q0.v * half_cos + omega_q.v * (2.0 * half_sin / w.norm()),
            s: q0.s * half_cos + omega_q.s * (2.0 * half_sin / w.norm()),
        };
        let err = (s.q_bn.to_array().iter().zip(exact.to_array()))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        worst = worst.max(err);
    }
    (worst, q0, s.q_bn)
}

#[test]
fn constant_rate_kinematics_match_the_closed_form() {
    // Truth: q(t) = [cos(|ω|t/2) I + sin(|ω|t/2)/|ω| Ω(ω)] q0 for constant ω. RK4's global
    // error bound here is about N·(h|ω|/2)⁵/120 ≈ 7e-10 at h = 0.5 s (N = 1200 steps); the
    // error must be below 1e-9 and shrink 16-fold (fourth order) when the step halves.
    let (coarse, q0, q_end) = constant_rate_error(0.5);
    let (fine, _, _) = constant_rate_error(0.25);
    eprintln!("constant-rate kinematics: {coarse:e} at 0.5 s, {fine:e} at 0.25 s");
    assert!(coarse < 1e-9, "{coarse:e}");
    let order = (coarse / fine).log2();
    assert!(
        (order - 4.0).abs() < 0.3,
        "observed order {order} ({coarse:e}, {fine:e})"
    );
    // The closed form itself: a rotation by |ω|t, here 600 s · 0.0374 rad/s, mod 2π.
    let w_norm: f64 = Vector3::new(0.01, -0.03, 0.02).norm();
    let (angle, _) = boresight_core::planner::slew(&q0, &q_end);
    let expected = (w_norm * 600.0) % std::f64::consts::TAU;
    let expected = expected.min(std::f64::consts::TAU - expected);
    assert!((angle - expected).abs() < 1e-8, "{angle} {expected}");
}

// ---------------------------------------------------------------------------------------------
// Lyapunov function, eq 41.

/// The torque of `law` for the state `s` against `desired`, with no feed-forward input and no
/// integral (eq 38 as printed when `law.feedforward` is off).
fn printed_torque(
    law: &AttitudeLaw,
    j: &Inertia,
    s: &SatState,
    desired: &Desired,
) -> control::TorqueCommand {
    law.torque(
        j,
        &s.q_bn,
        &s.omega_bn_b,
        desired,
        &FeedForward::default(),
        &Vector3::zeros(),
        0.0,
    )
}

fn regulation_run(kq: [f64; 3], w0: Vector3<f64>, steps: usize) -> Vec<f64> {
    let rel = RelativeOrbit::new(7.2e6, 1e-3);
    let jm = [10.0, 12.0, 8.0];
    let j = Inertia::new(jm);
    let law = AttitudeLaw {
        kq: Vector3::from(kq),
        kw: Vector3::repeat(2.0),
        max_torque_nm: 1e3, // never reached: eq 42 is about the unsaturated law
        // The law as printed: the feed-forward would cancel the gyroscopic term ω × Jω that
        // eq 40 is there to handle.
        feedforward: false,
        ki: 0.0,
        integral_limit_rad: 1.0,
    };
    let desired = Desired::regulation(Quat::IDENTITY);
    let mut s = SatState {
        r_h_m: Vector3::zeros(),
        v_h_m_s: Vector3::zeros(),
        q_bn: Quat::from_axis_angle(&Vector3::new(1.0, -2.0, 0.5).normalize(), 1.2),
        omega_bn_b: w0,
    };
    let dt = 0.05; // control every step
    let mut l = Vec::with_capacity(steps + 1);
    for _ in 0..=steps {
        let q_e = control::attitude_error(&s.q_bn, &desired.q_bn);
        l.push(control::lyapunov(&jm, &kq, &q_e, &s.omega_bn_b));
        let t = printed_torque(&law, &j, &s, &desired);
        assert!(!t.saturated);
        let u = Actuation {
            torque_b_nm: t.torque_b_nm,
            ..Default::default()
        };
        s = dynamics::rk4_step(&World::new(&rel, &test_chief(), &j), &s, &u, 0.0, dt);
    }
    l
}

#[test]
fn lyapunov_function_never_increases_when_eq40_holds() {
    // Truth: eq 42, L̇ = −Σ kω ω²/kq ≤ 0 for gains that satisfy eq 40. Equal gains; the start
    // rate already heads towards the target, so the sampled (0.05 s hold) loop has no turning
    // point where the hold could add energy. 400 s: L falls by many orders of magnitude.
    let kq = [0.2; 3];
    assert!(control::eq40_holds(&[10.0, 12.0, 8.0], &kq));
    let l = regulation_run(kq, Vector3::new(-0.01, 0.02, -0.005), 8000);
    for (k, pair) in l.windows(2).enumerate() {
        assert!(
            pair[1] <= pair[0],
            "L rose at step {k}: {} -> {}",
            pair[0],
            pair[1]
        );
    }
    assert!(l[l.len() - 1] < 1e-6 * l[0], "{} {}", l[0], l[l.len() - 1]);
}

#[test]
fn lyapunov_derivative_has_the_eq40_term_when_eq40_fails() {
    // Truth: L̇ = −Σ kω ω²/kq + ω1ω2ω3·c40 (the derivation behind eq 42). With gains that break
    // eq 40 and a state where the indefinite term dominates, L rises, which is what eq 40
    // exists to prevent. Check the rise against the formula by a short step.
    let jm = [10.0, 12.0, 8.0];
    let kq = [1.0, 12.0, 0.1]; // c40 = 4 − 2/12 − 2/0.1 = −16.17 s²
    let c40 = control::eq40_residual(&jm, &kq);
    assert!(c40 < -16.0);
    let rel = RelativeOrbit::new(7.2e6, 1e-3);
    let j = Inertia::new(jm);
    let w = Vector3::new(0.3, 0.3, -0.3);
    let law = AttitudeLaw {
        kq: Vector3::from(kq),
        kw: Vector3::repeat(1e-3),
        max_torque_nm: 1e3,
        feedforward: false,
        ki: 0.0,
        integral_limit_rad: 1.0,
    };
    let s = SatState {
        r_h_m: Vector3::zeros(),
        v_h_m_s: Vector3::zeros(),
        q_bn: Quat::IDENTITY,
        omega_bn_b: w,
    };
    let desired = Desired::regulation(Quat::IDENTITY);
    let h = 1e-5;
    let step = |dt: f64| {
        let t = printed_torque(&law, &j, &s, &desired);
        let u = Actuation {
            torque_b_nm: t.torque_b_nm,
            ..Default::default()
        };
        let s1 = dynamics::rk4_step(&World::new(&rel, &test_chief(), &j), &s, &u, 0.0, dt);
        control::lyapunov(
            &jm,
            &kq,
            &control::attitude_error(&s1.q_bn, &Quat::IDENTITY),
            &s1.omega_bn_b,
        )
    };
    let l0 = control::lyapunov(&jm, &kq, &Quat::IDENTITY, &w);
    let l_dot = (step(h) - l0) / h;
    let expected: f64 =
        -(0..3).map(|i| 1e-3 * w[i] * w[i] / kq[i]).sum::<f64>() + w.x * w.y * w.z * c40;
    assert!(expected > 0.0);
    assert!(
        (l_dot - expected).abs() < 1e-4 * expected,
        "{l_dot} {expected}"
    );
}

// ---------------------------------------------------------------------------------------------
// Whole runs.

#[test]
fn the_patent_mission_closes() {
    // Truth: the planner's geometry. After the 1800 s manoeuvre and settling, every boresight is
    // within 1 arcsec of the target and every position within 1 mm (the bounds).
    let scenario = Scenario::new(patent_spec()).unwrap();
    assert!(scenario.warnings().is_empty(), "{:?}", scenario.warnings());
    let record = Simulation::new(&scenario).run().unwrap();
    let plan = scenario.plan();
    for (i, s) in record.summaries.iter().enumerate() {
        assert!(s.final_pointing_error_arcsec < 1.0, "{s:?}");
        assert!(s.final_position_error_m < 1e-3, "{s:?}");
        // Tracking is exact from the start (zero initial error), so it settles once the first
        // slew is done, during the manoeuvre.
        let settle = s.settle_time_s.expect("settles");
        assert!(settle > 0.0 && settle < 1800.0, "{s:?}");
        assert!(s.delta_v_m_s > 0.0 && s.delta_v_m_s.is_finite());
        // The final attitude is the planner's command (independent of the simulation).
        let (slew, _) = boresight_core::planner::slew(&s.final_q_bh, &plan.satellites[i].q_bh_cmd);
        assert!(slew * ARCSEC_PER_RAD < 1.0, "{}", slew * ARCSEC_PER_RAD);
        let last = record.series[i].last().unwrap();
        assert!((last.r_h_m - plan.satellites[i].r_after_h_m).norm() < 1e-3);
        let bore = last.q_bh.transform_inverse(&Vector3::z());
        assert!(
            angle_between(
                &bore,
                &scenario.target().aim(last.t_s).line_of_sight(&last.r_h_m)
            ) * ARCSEC_PER_RAD
                < 1.0
        );
    }
    assert_eq!(record.series[0].len(), 901);
    assert_eq!(record.series[0][0].t_s, 0.0);
    assert_eq!(record.series[0][900].t_s, 9000.0);
}

#[test]
fn runs_are_bit_for_bit_repeatable() {
    let mut spec = patent_spec();
    spec.sim.duration_s = 2500.0;
    spec.sim.seed = 42;
    let scenario = Scenario::new(spec).unwrap();
    let a = Simulation::new(&scenario).run().unwrap();
    let b = Simulation::new(&scenario).run().unwrap();
    assert_eq!(a, b);
    let bits = |r: &boresight_core::sim::SimRecord| {
        r.series
            .iter()
            .flatten()
            .flat_map(|s| {
                [
                    s.r_h_m.x.to_bits(),
                    s.q_bh.s.to_bits(),
                    s.torque_b_nm.z.to_bits(),
                ]
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn free_drift_follows_eq_1_to_3_with_no_thrust() {
    let mut spec = patent_spec();
    spec.control.position = false;
    spec.control.attitude = false;
    spec.sim.duration_s = 1000.0;
    spec.satellites[0].velocity_m_s = [0.01, 0.0, 0.0];
    let scenario = Scenario::new(spec).unwrap();
    let record = Simulation::new(&scenario).run().unwrap();
    for (series, summary) in record.series.iter().zip(&record.summaries) {
        assert_eq!(summary.delta_v_m_s, 0.0);
        assert!(series.iter().all(|s| s.force_cmd_h_n == Vector3::zeros()));
        assert!(series.iter().all(|s| s.torque_b_nm == Vector3::zeros()));
        assert_eq!(summary.settle_time_s, None);
    }
    // Hill: a radial offset drifts along −x... here just that satellite A moved.
    assert!((record.series[0].last().unwrap().r_h_m - record.series[0][0].r_h_m).norm() > 1.0);
}

#[test]
fn bad_settings_name_the_field() {
    let field = |e: ScenarioError| match e {
        ScenarioError::Field { field, .. } => field.to_string(),
        other => panic!("{other:?}"),
    };
    let mut s = patent_spec();
    s.sim.control_dt_s = 0.75;
    assert_eq!(field(Scenario::new(s).unwrap_err()), "sim.control_dt_s");
    let mut s = patent_spec();
    s.control.kq[1] = -1.0;
    assert_eq!(field(Scenario::new(s).unwrap_err()), "control.kq[1]");
    let mut s = patent_spec();
    s.satellites[2].inertia_kg_m2 = [1.0, 1.0, 5.0];
    assert_eq!(
        field(Scenario::new(s).unwrap_err()),
        "satellites[2].inertia_kg_m2"
    );
    let mut s = patent_spec();
    s.sim.dt_s = f64::NAN;
    assert_eq!(field(Scenario::new(s).unwrap_err()), "sim.dt_s");
    let mut s = patent_spec();
    s.satellites[1].position_m = [0.0, 0.0, 0.0];
    s.satellites[0].position_m = [0.0, 0.0, -100.0];
    assert!(matches!(
        Scenario::new(s).unwrap_err(),
        ScenarioError::Geometry(_)
    ));
}

#[test]
fn eq40_violation_is_a_warning_and_the_run_proceeds() {
    let mut s = patent_spec();
    s.control.kq = [1.0, 1.2, 0.8];
    s.sim.duration_s = 100.0;
    let scenario = Scenario::new(s).unwrap();
    let eq40: Vec<_> = scenario
        .warnings()
        .iter()
        .filter(|w| w.contains("eq 40"))
        .collect();
    assert_eq!(eq40.len(), 3, "{:?}", scenario.warnings());
    assert!(eq40[0].starts_with("satellite \"A\""), "{}", eq40[0]);
    assert!(Simulation::new(&scenario).run().is_ok());
}

#[test]
fn an_integral_gain_beyond_the_routh_bound_is_a_warning_naming_the_axis() {
    // Truth: Routh–Hurwitz on J s³ + K_ω s² + (K_q/2) s + (K_q/2) k_i: stable iff
    // k_i < K_ω/J. With K_ω = 2 N·m·s and J = (10, 12, 8), the bounds are 0.2, 0.167 and
    // 0.25 1/s: k_i = 0.18 breaks only the y axis of every satellite, 0.16 none.
    let mut s = patent_spec();
    s.control.attitude_integral.ki = 0.18;
    let scenario = Scenario::new(s.clone()).unwrap();
    let integral: Vec<_> = scenario
        .warnings()
        .iter()
        .filter(|w| w.contains("attitude_integral.ki"))
        .collect();
    assert_eq!(integral.len(), 3, "{:?}", scenario.warnings());
    assert!(
        integral.iter().all(|w| w.contains("body axis 2")),
        "{integral:?}"
    );
    s.control.attitude_integral.ki = 0.16;
    let scenario = Scenario::new(s).unwrap();
    assert!(
        !scenario
            .warnings()
            .iter()
            .any(|w| w.contains("attitude_integral.ki")),
        "{:?}",
        scenario.warnings()
    );
}

#[test]
fn recorded_totals_lyapunov_and_command_are_consistent() {
    let delta_v = |s: &Sample| s.delta_v_m_s;
    let propellant = |s: &Sample| s.propellant_kg;
    // Truths: (1) within one control hold the thrust is constant, so the recorded Δv and
    // propellant grow linearly between hold boundaries, and their last samples equal the
    // summary's totals, which are accumulated separately at the control ticks; (2) eq 41's
    // attitude part |q_e,v|² + (q_e4 − 1)² depends only on q_e = q_bh ⊗ q_cmd_bh⁻¹ (the LVLH
    // rotation cancels), and the kinetic part is ≥ 0, so L ≥ that part; (3) after the
    // manoeuvre guidance's command is the planner's q_cmd (aimed from where guidance places
    // the satellite; aimed from its own position it is off by the position error).
    let mut spec = patent_spec();
    spec.guidance.aim_from = boresight_core::scenario::AimFrom::Guidance;
    spec.sim.duration_s = 2000.0;
    spec.sim.control_dt_s = 5.0;
    spec.sim.output_interval_s = 1.0;
    let sc = Scenario::new(spec).unwrap();
    let rec = Simulation::new(&sc).run().unwrap();
    for ((series, summary), plan) in rec
        .series
        .iter()
        .zip(&rec.summaries)
        .zip(&sc.plan().satellites)
    {
        let last = series.last().unwrap();
        assert_eq!(last.t_s, 2000.0);
        assert!((last.delta_v_m_s - summary.delta_v_m_s).abs() <= 1e-12 * summary.delta_v_m_s);
        assert!(
            (last.propellant_kg - summary.propellant_kg).abs() <= 1e-12 * summary.propellant_kg
        );
        assert!(summary.delta_v_m_s > 0.0 && summary.propellant_kg > 0.0);
        for hold in series.chunks_exact(5) {
            // Samples at 5k, 5k+1, ..., 5k+4 s: one hold period.
            for f in [delta_v as fn(&Sample) -> f64, propellant] {
                let step = f(&hold[1]) - f(&hold[0]);
                assert!(step >= 0.0);
                for w in hold.windows(2) {
                    assert!(((f(&w[1]) - f(&w[0])) - step).abs() <= 1e-12 * f(&w[1]).max(1e-30));
                }
            }
        }
        for s in series {
            let q_e = control::attitude_error(&s.q_bh, &s.q_cmd_bh);
            let attitude_part = control::lyapunov(&[1.0; 3], &[1.0; 3], &q_e, &Vector3::zeros());
            // Rounding: the two products of unit quaternions differ by ~1e-16 in each
            // component, so the small-angle part by ~1e-16 · |q_e,v|.
            let slack = 1e-9 * attitude_part + 1e-15 * q_e.v.norm();
            assert!(
                s.lyapunov >= attitude_part - slack,
                "t = {}: {} < {attitude_part}",
                s.t_s,
                s.lyapunov
            );
        }
        assert!(control::attitude_error(&last.q_cmd_bh, &plan.q_bh_cmd).angle_rad() < 1e-12);
        assert!(last.lyapunov < 1e-12);
    }
}

/// [`Mission::ring_example`] of `n`, `duration_s` long, a sample every 5 s.
fn estimated_ring(n: usize, duration_s: f64) -> Scenario {
    let mut spec = Mission::ring_example(n);
    spec.sim.duration_s = duration_s;
    spec.sim.output_interval_s = 5.0;
    Scenario::new(spec).unwrap()
}

fn run_on(threads: usize, scenario: &Scenario) -> boresight_core::sim::SimRecord {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| Simulation::new(scenario).run().unwrap())
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    // The truth: the same run on one thread. Equality of f64 by PartialEq on every field of
    // every sample and summary (no tolerance), and of every bit of a few fields.
    let scenario = estimated_ring(9, 600.0);
    let one = run_on(1, &scenario);
    for threads in [2, 3, 8] {
        let many = run_on(threads, &scenario);
        assert_eq!(one, many, "{threads} threads");
        let bits = |r: &boresight_core::sim::SimRecord| -> Vec<u64> {
            r.series
                .iter()
                .flatten()
                .flat_map(|s| [s.q_bh.s.to_bits(), s.est_err_b_rad.x.to_bits()])
                .collect()
        };
        assert_eq!(bits(&one), bits(&many));
    }
}

#[test]
fn a_run_of_some_satellites_repeats_their_samples() {
    // The truth: the whole formation's run. A run of satellites 1 and 4 alone gives their
    // samples and summaries bit for bit (each chain depends only on shared guidance and its
    // own random streams), and the recorder sees them in mission order.
    let scenario = estimated_ring(6, 400.0);
    let all = Simulation::new(&scenario).run().unwrap();
    let some = Simulation::of_satellites(&scenario, &[4, 1, 4])
        .run()
        .unwrap();
    assert_eq!(some.series.len(), 2);
    assert_eq!(some.series[0], all.series[1]);
    assert_eq!(some.series[1], all.series[4]);
    assert_eq!(some.thrusts[1], all.thrusts[4]);
    assert_eq!(some.summaries[0], all.summaries[1]);
    assert_eq!(some.summaries[1], all.summaries[4]);
}

#[test]
fn advancing_in_any_steps_gives_the_same_samples() {
    // The truth: one uninterrupted run. Advancing by 1, 7 and 333 ticks at a time hands the
    // recorder the same samples, and the tick count adds up to the run's.
    let scenario = estimated_ring(3, 300.0);
    let whole = Simulation::new(&scenario).run().unwrap();
    for steps in [1, 7, 333] {
        let mut sim = Simulation::new(&scenario);
        let mut rec = boresight_core::sim::SimRecord::with_satellites(&scenario, &[0, 1, 2]);
        let mut total = 0;
        while !sim.is_finished() {
            total += sim.advance(steps, &mut rec).unwrap();
        }
        assert_eq!(total, scenario.total_ticks() + 1, "{steps}");
        assert_eq!(rec.series, whole.series, "{steps}");
        assert_eq!(sim.summaries(), whole.summaries);
    }
}

/// A circular chief for the truth's steps (thrust-free steps read nothing of it).
fn test_chief() -> ChiefModel {
    ChiefModel::new(
        boresight_core::orbit::CircularOrbit::new(7.2e6, 0.0, 0.0, 0.0).unwrap(),
        Default::default(),
        0.0,
    )
}
