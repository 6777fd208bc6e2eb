//! The chief as J2 and drag move it, read by everything at once: a ground site tracked from
//! the integrated chief, the controllers' model of the true frame (`control.model`) against
//! the patent's circular one, the warnings of a target never seen and of a chief without drag,
//! and the budget of a target that is never visible.

mod common;

use boresight_core::budget;
use boresight_core::chief::ControlModel;
use boresight_core::scenario::{Mission, Scenario};
use boresight_core::sim::{Sample, SimRecord, Simulation};
use common::root;

fn load(name: &str) -> Mission {
    let path = root().join("missions").join(name);
    boresight::mission::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The 95th percentile (nearest rank below) of `f` over satellite `i`'s samples that `keep`.
fn p95(rec: &SimRecord, i: usize, keep: impl Fn(&Sample) -> bool, f: fn(&Sample) -> f64) -> f64 {
    let mut v: Vec<f64> = rec.series[i].iter().filter(|s| keep(s)).map(f).collect();
    assert!(!v.is_empty(), "no sample kept");
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * 0.95) as usize]
}

fn pointing(s: &Sample) -> f64 {
    s.pointing_error_arcsec
}

#[test]
fn a_day_of_passes_under_j2_points_within_two_arcseconds_on_the_defaults() {
    // ground_pass.ron's site and orbit for a day with J2: the target and its passes come from
    // the integrated chief (their geometry is checked against an independent computation in
    // pass_reference.rs). Ideal sensing, every control setting at its default.
    let mut m = load("ground_pass.ron");
    m.perturbations.j2 = true;
    m.sim.duration_s = 86400.0;
    m.sim.output_interval_s = 2.0;
    let scenario = Scenario::new(m.clone()).unwrap();
    let passes = scenario.passes().to_vec();
    assert!(passes.len() >= 3, "{} passes", passes.len());
    let rec = Simulation::new(&scenario).run().unwrap();
    let inside = |s: &Sample| s.t_s >= m.maneuver_s && passes.iter().any(|p| p.contains(s.t_s));
    for (i, s) in m.satellites.iter().enumerate() {
        let p = p95(&rec, i, inside, pointing);
        eprintln!("{}: in-pass pointing p95 {p:.3} arcsec", s.name);
        assert!(p <= 2.0, "{}: {p}", s.name);
    }
    // J2 moves the day's later passes by tens of seconds from the Keplerian chief's.
    let mut kepler = m.clone();
    kepler.perturbations.j2 = false;
    let plain = Scenario::new(kepler).unwrap();
    let shift = (passes[1].aos_s - plain.passes()[1].aos_s).abs();
    eprintln!(
        "second pass: AOS {:.3} s, {shift:.3} s from the Keplerian chief's",
        passes[1].aos_s
    );
    assert!(shift > 10.0, "{shift}");
}

/// Each satellite's station-keeping Δv per orbit and pointing p95 after the manoeuvre of
/// `j2_station_keeping.ron` under `model`, with or without the gravity gradient.
fn station_keeping(model: ControlModel, gravity_gradient: bool) -> Vec<(f64, f64)> {
    let mut m = load("j2_station_keeping.ron");
    // A quarter of the day keeps the test short; the closing note gives the day's figures.
    m.sim.duration_s = 21600.0;
    m.control.model = model;
    m.perturbations.gravity_gradient = gravity_gradient;
    let rec = Simulation::new(&Scenario::new(m.clone()).unwrap())
        .run()
        .unwrap();
    rec.summaries
        .iter()
        .enumerate()
        .map(|(i, s)| {
            (
                s.station_keeping_m_s_per_orbit.unwrap(),
                p95(&rec, i, |x| x.t_s >= m.maneuver_s, pointing),
            )
        })
        .collect()
}

#[test]
fn the_true_frame_spends_less_and_points_better_than_the_circular_model() {
    let truth = station_keeping(ControlModel::TrueFrame, false);
    let circular = station_keeping(ControlModel::Circular, false);
    for (k, ((dv_t, p_t), (dv_c, p_c))) in truth.iter().zip(&circular).enumerate() {
        eprintln!(
            "satellite {k}: station keeping {:.6} (true frame) vs {:.6} m/s per orbit (circular), pointing p95 {p_t:.4} vs {p_c:.4} arcsec",
            dv_t, dv_c
        );
        assert!(dv_t < dv_c, "satellite {k}: {dv_t} vs {dv_c}");
        // The circular model's frame rate is off by up to 2e-6 rad/s: a few tenths of an
        // arcsecond through the loop; the true frame's feed-forward leaves the loop's own
        // hundredths.
        assert!(*p_t < 0.5, "satellite {k}: {p_t}");
        assert!(*p_c > 3.0 * p_t, "satellite {k}: {p_c} vs {p_t}");
    }
}

fn never_visible() -> Mission {
    // A site on the equator under a polar orbit's first 20 minutes, masked at 85°: never seen.
    let mut m = load("ground_pass.ron");
    m.sim.duration_s = 1200.0;
    m.maneuver_s = 100.0;
    m.target_mut().elevation_mask_deg = Some(85.0);
    m.target_mut().ground.as_mut().unwrap().latitude_deg = -60.0;
    m
}

#[test]
fn a_target_never_above_its_mask_is_warned_of_and_has_no_budget_figures() {
    let scenario = Scenario::new(never_visible()).unwrap();
    assert!(scenario.passes().is_empty());
    let w = scenario.warnings().join("\n");
    assert!(
        w.contains("target.elevation_mask_deg") && w.contains("never above its 85° mask"),
        "{w}"
    );
    // With sensors the budget says so instead of giving numbers.
    let mut m = never_visible();
    m.sensors = load("kr0865904_estimated.ron").sensors;
    m.sim.estimation_window_start_s = 200.0;
    let b = budget::formation(&Scenario::new(m).unwrap()).unwrap();
    assert!(b.target_never_visible);
    for s in &b.satellites {
        assert_eq!(
            (s.ake95_rad, s.ape95_rad, s.miss_at_target_m95),
            (None, None, None)
        );
        assert!(
            s.knowledge_rms_rad
                .iter()
                .all(|v| v.is_finite() && *v > 0.0)
        );
    }
    // The binary prints the warning and exits 0: a valid mission.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("never.ron");
    std::fs::write(&file, boresight::mission::to_ron(&never_visible())).unwrap();
    let out = common::batch(file.to_str().unwrap(), &dir.path().join("report"), &[]);
    assert_eq!(out.status.code(), Some(0), "{}", common::stderr(&out));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        common::stderr(&out)
    );
    assert!(text.contains("never above its 85° mask"), "{text}");
}

#[test]
fn drag_on_the_satellites_but_not_on_the_chief_of_a_moving_target_is_warned_of() {
    let mut m = load("ground_pass.ron");
    m.perturbations.drag = Some(Default::default());
    let w = Scenario::new(m.clone()).unwrap().warnings().join("\n");
    assert!(w.contains("orbit.drag_area_m2 is not given"), "{w}");
    m.orbit.drag_area_m2 = Some(0.5);
    m.orbit.mass_kg = Some(100.0);
    let w = Scenario::new(m).unwrap().warnings().join("\n");
    assert!(!w.contains("orbit.drag_area_m2"), "{w}");
}

#[test]
fn the_realistic_pass_flies_within_its_predicted_budget() {
    // missions/realistic_pass.ron, everything on at once for a day. Its budget, predicted from
    // the file alone, against this run: no row flagged (the check's 20 %), every pass with its
    // pointing, and the predicted in-pass APE95 within 15 % of the run's (the closing note
    // compares it with a 100-run Monte Carlo).
    let dir = tempfile::tempdir().unwrap();
    let mission = root().join("missions/realistic_pass.ron");
    let o = common::batch(mission.to_str().unwrap(), dir.path(), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    let summary = common::read_json(&dir.path().join("summary.json"));
    let passes = summary["target"]["passes"].as_array().unwrap();
    assert_eq!(passes.len(), 10);
    for check in summary["budget_check"].as_array().unwrap() {
        let name = check["satellite"].as_str().unwrap();
        for row in check["rows"].as_array().unwrap() {
            assert_eq!(row["flagged"], false, "{name}: {row}");
            if row["index"] == "ape95" {
                let (p, r) = (
                    row["predicted"].as_f64().unwrap(),
                    row["run"].as_f64().unwrap(),
                );
                eprintln!("{name}: in-pass APE95 predicted {p:.3}, flown {r:.3} arcsec");
                assert!((p / r - 1.0).abs() < 0.15, "{name}: {p} vs {r}");
            }
        }
    }
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    for p in passes {
        let aos = format!("| {:.3} |", p["aos_s"].as_f64().unwrap());
        let row = report
            .lines()
            .find(|l| l.starts_with(&aos))
            .expect("the pass's row");
        assert!(
            row.contains("A ") && row.contains("B ") && row.contains("C "),
            "{row}"
        );
    }
    assert!(report.contains("aerodynamic torque") && report.contains("magnetic torque"));
}
