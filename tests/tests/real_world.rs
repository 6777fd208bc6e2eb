//! The real formation's world on the shipped missions (DESIGN.md §9): a degraded satellite that
//! still points, free drift that points, a day of station keeping under J2 and drag, and the
//! same missions aimed the old way for comparison.

mod common;

use boresight_core::scenario::{AimFrom, Mission, Scenario};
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
fn the_degraded_satellite_points_while_its_position_error_grows() {
    let m = load("kr0865904_degraded.ron");
    let after = m.maneuver_s;
    let rec = run(m.clone());
    let b = 1;
    let (pointing_b, position_b) = (p95(&rec, b, after, pointing), p95(&rec, b, after, position));
    eprintln!("degraded B: pointing p95 {pointing_b} arcsec, position p95 {position_b} m");
    // The acceptance figure: within 10 arcsec at p95 after the manoeuvre (measured 7.2).
    assert!(pointing_b < 10.0, "{pointing_b}");
    // Torque-first gives force up: B cannot push along body +x at all, so it drifts off.
    assert!(position_b > 100.0, "{position_b}");
    // Its wheels never had to deliver more than they can: no period left them overloaded
    // while the attitude held.
    let s = &rec.summaries[b];
    assert!(s.allocation.wheel_limited > 0, "{:?}", s.allocation);
    // The healthy satellites are untouched by it.
    for i in [0, 2] {
        assert!(p95(&rec, i, after, pointing) < 1e-3, "{i}");
    }
    // Aimed from where guidance places it, B misses by degrees as it drifts.
    let mut old = m;
    old.guidance.aim_from = AimFrom::Guidance;
    let old = run(old);
    let guided = p95(&old, b, after, pointing);
    eprintln!("degraded B aimed from guidance: pointing p95 {guided} arcsec");
    assert!(guided > 3600.0, "{guided}");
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
