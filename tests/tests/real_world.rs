//! The real formation's world on the shipped missions (DESIGN.md §9, §10): a degraded satellite
//! whose wheels are unloaded for a day, six satellites on pulsed thrusters with real wheels,
//! free drift that points, a day of station keeping under J2 and drag, and the
//! same missions aimed the old way for comparison.

mod common;

use boresight_core::scenario::{Mission, Scenario, ThrusterPulse};
use boresight_core::sim::{SimRecord, Simulation};
use common::root;

fn load(name: &str) -> Mission {
    let path = root().join("missions").join(name);
    boresight::mission::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn run(m: Mission) -> SimRecord {
    Simulation::new(&Scenario::new(m).unwrap()).run().unwrap()
}

/// The 95th percentile of a satellite's samples from `t0_s` on, of `f`.
fn p95(rec: &SimRecord, i: usize, t0_s: f64, f: fn(&boresight_core::sim::Sample) -> f64) -> f64 {
    let mut v: Vec<f64> = rec.series[i]
        .iter()
        .filter(|s| s.t_s >= t0_s)
        .map(f)
        .collect();
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * 0.95) as usize]
}

fn pointing(s: &boresight_core::sim::Sample) -> f64 {
    s.pointing_error_arcsec
}

fn position(s: &boresight_core::sim::Sample) -> f64 {
    s.position_error_m
}

/// Each satellite's pointing p95 after the manoeuvre \[arcsec\], and that its wheels never
/// passed their limit nor failed to deliver.
fn assert_points_with_real_wheels(rec: &SimRecord, m: &Mission, limit_arcsec: f64) {
    for (i, s) in rec.summaries.iter().enumerate() {
        let p = p95(rec, i, m.maneuver_s, pointing);
        let u = s.unload.expect("unloading is on by default");
        eprintln!(
            "{}: pointing p95 {p:.3} arcsec, wheels up to {:.3} of {} N·m·s, {} dumps costing {:.4} kg and {:.2e} m/s, {:.4} kg in all, propellant exhausted at {:?} s",
            s.name,
            s.max_wheel_momentum_nms,
            m.wheels.max_momentum_nms,
            u.episodes,
            u.propellant_kg,
            u.delta_v_m_s,
            s.propellant_kg,
            s.propellant_exhausted_s
        );
        assert!(p <= limit_arcsec, "{}: {p}", s.name);
        assert!(
            s.max_wheel_momentum_nms < m.wheels.max_momentum_nms,
            "{}: {}",
            s.name,
            s.max_wheel_momentum_nms
        );
        assert_eq!(s.allocation.wheel_limit_infeasible, 0, "{}", s.name);
    }
}

#[test]
fn the_degraded_formation_points_for_a_day_with_real_wheels_under_the_gravity_gradient() {
    // B cannot push along body +x (four failed thrusters), so it drifts, and the torque its
    // remaining thrusters cannot balance would fill its 4 N·m·s wheels in minutes: without
    // unloading it lost its attitude (175° off p95). The dumps keep every wheel below its limit
    // and every satellite on target for a day.
    let mut m = load("kr0865904_degraded.ron");
    m.perturbations.gravity_gradient = true;
    m.sim.duration_s = 86400.0;
    let rec = run(m.clone());
    assert_points_with_real_wheels(&rec, &m, 10.0);
    let b = &rec.summaries[1];
    assert!(b.unload.unwrap().episodes > 0, "{:?}", b.unload);
    assert!(b.allocation.wheel_limited > 0, "{:?}", b.allocation);
    // The healthy satellites keep their position too.
    for i in [0, 2] {
        assert!(p95(&rec, i, m.maneuver_s, position) < 1e-3, "{i}");
    }
}

#[test]
fn six_satellites_with_pulsed_thrusters_and_real_wheels_point_within_a_minute_of_arc() {
    // 20 ms pulses of 1 N thrusters, the gravity gradient and the default wheels: each pulse
    // carries its rounding into the next period and is centred in its period, and the wheels
    // take its torque as fired, so neither the quantised impulse nor the pulses' torque fills
    // the wheels or shakes the pointing.
    let mut m = load("hexagon6_nadir.ron");
    m.perturbations.gravity_gradient = true;
    m.thrusters_pulse = Some(ThrusterPulse { min_on_s: 0.02 });
    let rec = run(m.clone());
    assert_points_with_real_wheels(&rec, &m, 60.0);
}

#[test]
fn free_drift_points_from_where_each_satellite_is() {
    let m = load("free_drift.ron");
    let rec = run(m.clone());
    for (i, s) in m.satellites.iter().enumerate() {
        let p = p95(&rec, i, m.maneuver_s, pointing);
        // Measured 0.003 to 0.007 arcsec while the satellites drift 110 to 190 m.
        assert!(p < 0.05, "{}: {p}", s.name);
        assert!(p95(&rec, i, m.maneuver_s, position) > 50.0, "{}", s.name);
    }
}

#[test]
fn a_day_under_j2_and_drag_keeps_the_formation_and_reports_its_station_keeping() {
    let mut m = load("j2_station_keeping.ron");
    // A quarter of the day keeps the test short; the note gives the whole day's figures.
    m.sim.duration_s = 21600.0;
    let rec = run(m.clone());
    let mut unperturbed = m.clone();
    unperturbed.perturbations = Default::default();
    let plain = run(unperturbed);
    for (i, s) in rec.summaries.iter().enumerate() {
        // Held to a millimetre against J2, drag and the gravity gradient.
        assert!(p95(&rec, i, m.maneuver_s, position) < 1e-3, "{}", s.name);
        let per_orbit = s.station_keeping_m_s_per_orbit.unwrap();
        let base = plain.summaries[i].station_keeping_m_s_per_orbit.unwrap();
        eprintln!("{}: {per_orbit} m/s per orbit (unperturbed {base})", s.name);
        // Most of it holds positions off a natural relative orbit; J2 and drag add to it.
        assert!(per_orbit > base, "{}: {per_orbit} vs {base}", s.name);
        assert!(per_orbit < 1.2 * base, "{}: {per_orbit} vs {base}", s.name);
    }
}

#[test]
fn under_the_gravity_gradient_the_defaults_point_within_an_arcsecond() {
    // The patent formation with the gravity-gradient torque on and every control setting at
    // its default: within 1 arcsec (p95) from 1000 s after the manoeuvre, the acceptance
    // figure. Integral action holds the steady torque.
    let mut m = load("kr0865904.ron");
    m.perturbations.gravity_gradient = true;
    let from = m.maneuver_s + 1000.0;
    let rec = run(m.clone());
    for (i, s) in m.satellites.iter().enumerate() {
        let p = p95(&rec, i, from, pointing);
        eprintln!("{} under the gravity gradient: p95 {p:.3e} arcsec", s.name);
        assert!(p < 1.0, "{}: {p}", s.name);
    }
    // Without integral action the boresight sits where the proportional gain balances the
    // torque. Truth, a closed form: at the planned attitude (r̂ ≈ LVLH ŷ for a satellite 100 m
    // from the chief), τ_gg = 3n² r̂_b × J r̂_b and the steady error is the rotation
    // e = 2τ/K_q (K_q q_e,v = τ, q_e,v = e/2), of which the part across the boresight counts.
    let mut plain = m.clone();
    plain.control.attitude_integral.ki = 0.0;
    let scenario = Scenario::new(plain.clone()).unwrap();
    let n = scenario.orbit().mean_motion_rad_s();
    let rec = Simulation::new(&scenario).run().unwrap();
    for (i, s) in plain.satellites.iter().enumerate() {
        let q_d = scenario.plan().satellites[i].q_bh_cmd;
        let r_b = q_d.transform(&nalgebra::Vector3::y());
        let j = nalgebra::Vector3::from(s.inertia_kg_m2);
        let tau = r_b.cross(&j.component_mul(&r_b)) * (3.0 * n * n);
        let e = tau.component_div(&nalgebra::Vector3::from(plain.control.kq)) * 2.0;
        let expected = e.xy().norm() * boresight_core::units::ARCSEC_PER_RAD;
        let got = rec.summaries[i].final_pointing_error_arcsec;
        eprintln!(
            "{} without integral action: {got:.4} arcsec, closed form {expected:.4}",
            s.name
        );
        // Tolerance 2 %: r̂ differs from ŷ by the satellite's 100 m over 7200 km (1.4e-5), and
        // the small-angle form q_e,v = e/2 is exact to 1e-9 here; the rest is the loop's own
        // residual (micro-arcseconds).
        assert!(
            (got / expected - 1.0).abs() < 0.02,
            "{}: {got} vs {expected}",
            s.name
        );
    }
}
