//! The truth of a real formation (DESIGN.md §9) against independent truth:
//!
//! * **J2 and drag.** Free drift of the patent formation on a 500 km orbit matches two
//!   inertial orbits, the chief's and each satellite's, integrated separately by an adaptive
//!   DOP853 (`support/inertial_reference.rs`, itself checked against Kepler, the J2 energy
//!   integral and the drag work) and differenced in the chief's LVLH frame, to 1e-3 m over
//!   6000 s.
//! * **Body-fixed thrust.** A constant force along body x on a body spinning about body z
//!   traces the closed-form circle of radius F/(mω²) in inertial space.
//! * **Gravity gradient.** A satellite held at a tilted attitude in LVLH stores in its wheels
//!   the momentum the torque formula predicts.

#[path = "support/inertial_reference.rs"]
mod inertial_reference;

use boresight_core::attitude::Quat;
use boresight_core::chief::{ChiefModel, ChiefState};
use boresight_core::dynamics::{self, Actuation, Inertia, RelativeOrbit, SatState, World};
use boresight_core::orbit::{CircularOrbit, MU_EARTH_M3_S2};
use boresight_core::perturbations::gravity_gradient_torque;
use boresight_core::scenario::{ControlSettings, Drag, Mission, Orbit, Scenario};
use boresight_core::sim::Simulation;
use inertial_reference as reference;
use nalgebra::Vector3;

const RADIUS_M: f64 = 6_878_137.0;
const INCLINATION_DEG: f64 = 97.4;
const RAAN_DEG: f64 = 30.0;
const ARG_LATITUDE_DEG: f64 = 20.0;

/// The patent formation on a 500 km orbit, drifting freely (no control), with some relative
/// velocity so the offsets move.
fn drifting(perturbed: impl FnOnce(&mut Mission)) -> Mission {
    let mut m = Mission::patent_example();
    m.orbit = Orbit {
        radius_m: RADIUS_M,
        inclination_deg: INCLINATION_DEG,
        raan_deg: RAAN_DEG,
        arg_latitude_deg: ARG_LATITUDE_DEG,
        ..m.orbit
    };
    m.satellites[0].velocity_m_s = [0.05, -0.02, 0.03];
    m.satellites[1].velocity_m_s = [-0.01, 0.04, 0.0];
    m.control = ControlSettings {
        position: false,
        attitude: false,
        ..ControlSettings::default()
    };
    m.sim.duration_s = 6000.0;
    m.sim.dt_s = 1.0;
    m.sim.control_dt_s = 1.0;
    m.sim.output_interval_s = 500.0;
    perturbed(&mut m);
    m
}

/// The run's LVLH positions and velocities against the reference's, over every satellite and
/// sample.
fn compare_with_reference(
    m: Mission,
    chief_forces: reference::Forces,
    sat_ballistic: f64,
) -> Comparison {
    let sc = Scenario::new(m.clone()).unwrap();
    let rec = Simulation::new(&sc).run().unwrap();
    let deg = std::f64::consts::PI / 180.0;
    let chief0 = reference::circular_chief(
        RADIUS_M,
        INCLINATION_DEG * deg,
        RAAN_DEG * deg,
        ARG_LATITUDE_DEG * deg,
    );
    let times: Vec<f64> = rec.series[0].iter().map(|s| s.t_s).collect();
    let chief = reference::propagate(chief0.0, chief0.1, &times, &chief_forces);
    let sat_forces = reference::Forces {
        j2: chief_forces.j2,
        drag: chief_forces.drag.map(|d| reference::Drag {
            cd_area_over_mass_m2_kg: sat_ballistic,
            ..d
        }),
    };
    let (mut worst, mut worst_v, mut moved) = (0.0f64, 0.0f64, 0.0f64);
    for (i, s) in m.satellites.iter().enumerate() {
        let r0 = Vector3::from(s.position_m);
        let sat0 =
            reference::from_lvlh(&chief0, &r0, &Vector3::from(s.velocity_m_s), &chief_forces);
        let sat = reference::propagate(sat0.0, sat0.1, &times, &sat_forces);
        for (k, sample) in rec.series[i].iter().enumerate() {
            let (r_h, v_h) = reference::lvlh_relative(&chief[k], &sat[k], &chief_forces);
            worst = worst.max((sample.r_h_m - r_h).norm());
            worst_v = worst_v.max((sample.v_h_m_s - v_h).norm());
            moved = moved.max((r_h - r0).norm());
        }
    }
    Comparison {
        position_m: worst,
        velocity_m_s: worst_v,
        moved_m: moved,
    }
}

/// How far a run is from the reference.
struct Comparison {
    /// The largest position difference \[m\].
    position_m: f64,
    /// The largest velocity difference [m/s].
    velocity_m_s: f64,
    /// The largest change of an offset over the run (that the check is not vacuous) \[m\].
    moved_m: f64,
}

#[test]
fn free_drift_with_j2_matches_two_inertial_orbits_differenced_in_lvlh() {
    let m = drifting(|m| m.perturbations.j2 = true);
    let forces = reference::Forces {
        j2: true,
        drag: None,
    };
    let c = compare_with_reference(m, forces, 0.0);
    // Measured: 6e-8 m and 2e-11 m/s (the run's RK4 at 1 s and the reference's DOP853).
    assert!(c.position_m < 1e-3, "J2: {} m", c.position_m);
    assert!(c.velocity_m_s < 1e-6, "J2: {} m/s", c.velocity_m_s);
    assert!(c.moved_m > 100.0, "the offsets moved only {} m", c.moved_m);
    // J2's differential effect is far above the tolerance: without it the runs part by metres.
    let kepler = drifting(|_| {});
    let without = compare_with_reference(kepler, forces, 0.0).position_m;
    assert!(
        without > 1.0,
        "a Keplerian run is only {without} m from the J2 reference"
    );
}

#[test]
fn free_drift_with_drag_matches_the_reference_with_drag_on_both() {
    // Drag on every satellite (c_d A/m = 2.2 · 0.5 / 100) and on the chief, with a different
    // ballistic coefficient (2.2 · 1.0 / 100), so the differential drag acts.
    let m = drifting(|m| {
        m.perturbations.j2 = true;
        m.perturbations.drag = Some(Drag::default());
        m.orbit.drag_area_m2 = Some(1.0);
        m.orbit.mass_kg = Some(100.0);
    });
    let atmosphere = reference::Drag {
        rho0_kg_m3: 6.967e-13,
        h0_m: 500e3,
        scale_height_m: 63.822e3,
        earth_rate_rad_s: boresight_core::earth::EARTH_ROTATION_RAD_S,
        cd_area_over_mass_m2_kg: 2.2 * 1.0 / 100.0,
    };
    let forces = reference::Forces {
        j2: true,
        drag: Some(atmosphere),
    };
    let c = compare_with_reference(m.clone(), forces, 2.2 * 0.5 / 100.0);
    assert!(c.position_m < 1e-3, "drag: {} m", c.position_m);
    assert!(c.velocity_m_s < 1e-6, "drag: {} m/s", c.velocity_m_s);
    // The differential drag is resolved: the same run against a reference without drag on the
    // satellites misses by more than the tolerance.
    let no_drag = compare_with_reference(m, forces, 2.2 * 1.0 / 100.0).position_m;
    assert!(no_drag > 1e-2, "equal drag is only {no_drag} m away");
}

#[test]
fn a_body_fixed_force_on_a_spinning_body_traces_the_closed_form_circle() {
    // A chief so far away that gravity's tidal term (n² δr ≈ 4e-22 δr) is nothing: what is
    // left is the thrust, turning with the body.
    let orbit = CircularOrbit::new(1e12, 0.0, 0.0, 0.0).unwrap();
    let n = orbit.mean_motion_rad_s();
    let chief_model = ChiefModel::new(orbit, Default::default(), 0.0);
    let relative = RelativeOrbit::new(orbit.radius_m(), n);
    let inertia = Inertia::new([5.0, 5.0, 8.0]);
    let world = World::new(&relative, &chief_model, &inertia);
    let (w, f, m) = (0.7, 0.02, 50.0);
    let u = Actuation {
        force_b_n: Vector3::new(f, 0.0, 0.0),
        inv_mass_kg: 1.0 / m,
        ..Actuation::default()
    };
    // Body = inertial at t = 0, spinning at ω about z (a symmetric body keeps the spin).
    let mut state = SatState {
        r_h_m: Vector3::zeros(),
        v_h_m_s: Vector3::zeros(),
        q_bn: Quat::IDENTITY,
        omega_bn_b: Vector3::new(0.0, 0.0, w),
    };
    let (r0, v0) = orbit.chief_state_n(0.0);
    let mut chief = ChiefState {
        r_n_m: r0,
        v_n_m_s: v0,
    };
    let k = f / (m * w);
    let mut offset = [Vector3::zeros(), Vector3::new(0.0, -k, 0.0)];
    let dt = 0.01;
    let steps = 2000;
    let mut worst = 0.0f64;
    for i in 1..=steps {
        let (c, o, q, om) = dynamics::rk4_step_perturbed(&world, &chief, &offset, &state, &u, dt);
        (chief, offset, state.q_bn, state.omega_bn_b) = (c, o, q, om);
        let t = i as f64 * dt;
        let (s, co) = (w * t).sin_cos();
        let circle = Vector3::new(1.0 - co, -s, 0.0) * (k / w);
        worst = worst.max((offset[0] - circle).norm());
    }
    // Radius k/ω = 0.816 mm; RK4 at ω dt = 0.007 rad errs by about 1e-13 of it.
    assert!(worst < 1e-12, "{worst} m off the circle");
    // The held-in-inertial alternative would have drifted off along x by ½ (F/m) t² = 4 m.
    assert!(offset[0].norm() < 2.0 * k / w);
}

#[test]
fn a_satellite_held_in_lvlh_stores_the_gravity_gradient_momentum_in_its_wheels() {
    // A lone satellite (the patent's, at the origin of a 7000 km orbit) pointing at a target
    // 30° off nadir in the orbit plane, so its attitude in LVLH is tilted about z.
    let mut m = Mission::patent_example();
    m.orbit.radius_m = 7.0e6;
    m.satellites.truncate(1);
    m.satellites[0].position_m = [0.0, 0.0, 0.0];
    m.satellites[0].inertia_kg_m2 = [10.0, 14.0, 8.0];
    let angle = 30f64.to_radians();
    *m.target_mut() = boresight_core::scenario::Target::lvlh(
        "off-nadir",
        [100.0 * angle.sin(), -100.0 * angle.cos(), 0.0],
    );
    m.maneuver_s = 300.0;
    m.control.position = false;
    m.perturbations.gravity_gradient = true;
    m.sim.duration_s = 3000.0;
    m.sim.output_interval_s = 100.0;
    let sc = Scenario::new(m.clone()).unwrap();
    let rec = Simulation::new(&sc).run().unwrap();
    let samples = &rec.series[0];
    // After the slew, the body rotates with LVLH at ω = n ẑ_h (constant in body axes) and the
    // wheels deliver −τ_gg and the gyrostat's own ω × (Jω + h_w). Truth, a closed form: the
    // total momentum H = Jω + h_w obeys Ḣ = τ_gg − ω × H in body axes (τ_gg is constant there),
    // so with X = −(ω × τ)/|ω|² (ω × X = τ⊥), H(t) = X + ω̂ (ω̂·(H_a − X) + (ω̂·τ) t)
    // + R(ω̂, −|ω| t) (H_a − X)⊥: the part of τ along ω accumulates, the rest turns and stays
    // bounded.
    let n = sc.orbit().mean_motion_rad_s();
    let j = Vector3::from(m.satellites[0].inertia_kg_m2);
    let (a, b) = (&samples[10], samples.last().unwrap());
    let q_bh = b.q_bh;
    let r_b = q_bh.transform(&Vector3::new(0.0, m.orbit.radius_m, 0.0));
    let w_b = q_bh.transform(&Vector3::new(0.0, 0.0, n));
    let tau_gg = gravity_gradient_torque(&j, &r_b);
    let jw = j.component_mul(&w_b);
    let axis = w_b.normalize();
    let x = -w_b.cross(&tau_gg) / w_b.norm_squared();
    let h_a = jw + a.wheel_momentum_b_nms - x;
    let t = b.t_s - a.t_s;
    let turn = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), -n * t);
    let h_b =
        x + axis * (axis.dot(&h_a) + axis.dot(&tau_gg) * t) + turn * (h_a - axis * axis.dot(&h_a));
    let predicted = h_b - jw - a.wheel_momentum_b_nms;
    let stored = b.wheel_momentum_b_nms - a.wheel_momentum_b_nms;
    assert!(
        (stored - predicted).norm() < 1e-3 * predicted.norm(),
        "stored {stored}, predicted {predicted}"
    );
    // The gradient is not small: of the order 3n²ΔJ, 1e-5 N·m.
    let n2 = MU_EARTH_M3_S2 / m.orbit.radius_m.powi(3);
    assert!(tau_gg.norm() > 0.1 * 3.0 * n2, "{tau_gg}");
}
