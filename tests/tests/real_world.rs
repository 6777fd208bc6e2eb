//! The real formation's world on the shipped missions (DESIGN.md §9): a degraded satellite whose
//! wheels fill, free drift that points, a day of station keeping under J2 and drag, and the
//! same missions aimed the old way for comparison.

mod common;

use boresight_core::scenario::{Mission, Scenario};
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

#[test]
fn the_degraded_satellite_drifts_and_its_wheels_fill_until_it_cannot_hold_its_attitude() {
    // With the wheels' gyroscopic coupling in the truth (DESIGN.md §10) this mission shows what
    // it used to hide: B cannot push along body +x, so it drifts off, and the torque its
    // remaining thrusters cannot balance goes into its wheels. The rigid truth let them absorb
    // it for ever (220 N·m·s by 9000 s) while B pointed to 7 arcsec; a real gyrostat must carry
    // that momentum around at orbit rate (|ω × h_w|, 0.1 N·m at 100 N·m·s) and nutates at
    // |h_w|/J, beyond a 0.5 s loop from about 40 N·m·s: B loses its attitude. Unloading the
    // wheels with the thrusters is the remedy, and this mission is the case for it.
    let m = load("kr0865904_degraded.ron");
    let after = m.maneuver_s;
    let rec = run(m.clone());
    let b = 1;
    let (pointing_b, position_b) = (p95(&rec, b, after, pointing), p95(&rec, b, after, position));
    let s = &rec.summaries[b];
    eprintln!(
        "degraded B: pointing p95 {pointing_b} arcsec, position p95 {position_b} m, largest wheel momentum {} N·m·s",
        s.max_wheel_momentum_nms
    );
    // Torque-first gives force up: B cannot push along body +x at all, so it drifts off.
    assert!(position_b > 100.0, "{position_b}");
    assert!(s.allocation.wheel_limited > 0, "{:?}", s.allocation);
    // Its wheels fill past what its 0.1 N·m can carry around at orbit rate (0.1/n ≈ 97 N·m·s)…
    let n = Scenario::new(m.clone())
        .unwrap()
        .orbit()
        .mean_motion_rad_s();
    assert!(
        s.max_wheel_momentum_nms > m.control.max_torque_nm / n,
        "{}",
        s.max_wheel_momentum_nms
    );
    // … and it loses its attitude (degrees off), where the rigid truth had it within 10 arcsec.
    assert!(pointing_b > 3600.0, "{pointing_b}");
    // The truth stays finite through the tumble (the run completes), and B's wheels stay
    // within their limit.
    assert!(s.max_wheel_momentum_nms <= m.wheels.max_momentum_nms);
    // The healthy satellites are untouched by it.
    for i in [0, 2] {
        assert!(p95(&rec, i, after, pointing) < 1e-3, "{i}");
        assert!(rec.summaries[i].max_wheel_momentum_nms < 1.0, "{i}");
    }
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
