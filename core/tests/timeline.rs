//! A pointing timeline over several targets: checked entries, flown slews, located errors.

use boresight_core::guidance::Structure;
use boresight_core::scenario::{Mission, Scenario, ScenarioError, Target, Timeline, TimelineEntry};
use boresight_core::sim::Simulation;

/// The patent's formation with two points fixed in LVLH, `T1` on one side and `T2` 60° away,
/// and a `Manual` timeline of `Attitude` entries.
fn two_targets(entries: &[(&str, f64, f64)]) -> Mission {
    let mut m = Mission::patent_example();
    m.sim.duration_s = 3000.0;
    m.maneuver_s = 600.0;
    m.target = None;
    m.targets = vec![
        Target::lvlh("T1", [100.0, -100.0, 100.0]),
        Target::lvlh("T2", [-100.0, -100.0, 100.0]),
    ];
    m.guidance.structure = Structure::Attitude;
    m.timeline = Some(Timeline::Manual(
        entries
            .iter()
            .map(|&(target, from_s, to_s)| TimelineEntry {
                target: target.into(),
                from_s,
                to_s,
                structure: None,
            })
            .collect(),
    ));
    m
}

fn refused(mission: Mission, field: &str) -> String {
    match Scenario::new(mission) {
        Ok(_) => panic!("accepted a mission that should fail on {field}"),
        Err(ScenarioError::Field { field: f, message }) => {
            assert_eq!(f.to_string(), field, "{message}");
            message
        }
        Err(e) => panic!("expected an error on {field}, got {e}"),
    }
}

#[test]
fn a_manual_timeline_points_at_each_target_in_its_entry() {
    let m = two_targets(&[("T1", 0.0, 1400.0), ("T2", 1600.0, 3000.0)]);
    let scenario = Scenario::new(m).expect("valid");
    let campaign = scenario.campaign().expect("a timeline");
    assert_eq!(campaign.timeline.entries().len(), 2);
    let (a, b) = campaign.timeline.slew(1);
    // The slew (26.6 s for the 60° turn at 0.8 of the torque limit), then six of the loop's
    // slowest time constants to settle before the entry: about the 8 kg·m² axis, overdamped,
    // 2J/(K_ω − √(K_ω² − 2 J K_q)) = 16/(2 − √0.8) = 14.47 s.
    let settle = 6.0 * 16.0 / (2.0 - 0.8f64.sqrt());
    assert!(
        a >= 1400.0 && (b - (1600.0 - settle)).abs() < 1e-9 && b - a > 10.0,
        "slew [{a}, {b}]"
    );
    assert_eq!(scenario.active_target(1000.0).0, 0);
    assert_eq!(scenario.active_target(1700.0).0, 1);
    let record = Simulation::new(&scenario).run().unwrap();
    for series in &record.series {
        // On T1 before the switch, and on T2 over the whole of its entry (the slew leaves the
        // loop time to settle before it), each under 2 arcsec.
        let worst = |from: f64, to: f64| {
            series
                .iter()
                .filter(|s| s.t_s >= from && s.t_s < to)
                .map(|s| s.pointing_error_arcsec)
                .fold(0.0, f64::max)
        };
        let on_t1 = worst(800.0, 1400.0);
        let on_t2 = worst(1600.0, 3000.0);
        assert!(on_t1 < 2.0, "T1 {on_t1} arcsec");
        assert!(on_t2 < 2.0, "T2 {on_t2} arcsec");
        // The slew really happened: the boresight was far from T2 while it turned.
        let turning = worst(a, b);
        assert!(turning > 3600.0, "slewing {turning} arcsec from T2");
    }
}

#[test]
fn a_timeline_keeps_the_formation_still_with_the_attitude_structure() {
    let m = two_targets(&[("T1", 0.0, 1400.0), ("T2", 1600.0, 3000.0)]);
    let scenario = Scenario::new(m).expect("valid");
    let record = Simulation::new(&scenario).run().unwrap();
    for (series, sat) in record.series.iter().zip(&scenario.mission().satellites) {
        let r0 = nalgebra::Vector3::from(sat.position_m);
        let moved = series
            .iter()
            .map(|s| (s.r_h_m - r0).norm())
            .fold(0.0, f64::max);
        assert!(moved < 0.05, "{} moved {moved} m", sat.name);
    }
}

#[test]
fn bad_timelines_are_refused_naming_the_entry() {
    let msg = refused(
        two_targets(&[("T1", 0.0, 1400.0), ("T3", 1600.0, 3000.0)]),
        "timeline[1].target",
    );
    assert!(msg.contains("\"T3\"") && msg.contains("\"T2\""), "{msg}");
    let msg = refused(
        two_targets(&[("T1", 0.0, 1700.0), ("T2", 1600.0, 3000.0)]),
        "timeline[1].from_s",
    );
    assert!(msg.contains("before timeline[0] ends"), "{msg}");
    let msg = refused(
        two_targets(&[("T1", 0.0, 1599.0), ("T2", 1600.0, 3000.0)]),
        "timeline[1].from_s",
    );
    assert!(msg.contains("the slew from \"T1\" needs"), "{msg}");
    let msg = refused(
        two_targets(&[("T1", 0.0, 1400.0), ("T2", 1600.0, 3500.0)]),
        "timeline[1].from_s",
    );
    assert!(msg.contains("outside every window"), "{msg}");
    let mut m = two_targets(&[("T1", 0.0, 1400.0)]);
    m.targets[1].name = "T1".into();
    let msg = refused(m, "targets[1].name");
    assert!(msg.contains("repeats the name"), "{msg}");
}

#[test]
fn several_targets_without_a_timeline_get_the_best_one() {
    let mut m = two_targets(&[]);
    m.timeline = None;
    m.targets[1].priority = Some(3.0);
    let scenario = Scenario::new(m).expect("valid");
    let entries = scenario.campaign().expect("Auto").timeline.entries();
    // Both points are visible over the whole run: the heavier one takes it all.
    assert_eq!(entries.len(), 1);
    assert_eq!(entries[0].target, 1);
    assert_eq!((entries[0].from_s, entries[0].to_s), (600.0, 3000.0));
}

#[test]
fn the_cheap_check_of_a_timeline_agrees_with_the_scenario() {
    let check = |m: &Mission| {
        let motions = m.target_motions(m.sim.duration_s).expect("motions");
        let windows = m.timeline_windows(&motions);
        (m.timeline_entries(&motions, &windows), windows, motions)
    };
    // A valid Manual timeline: the same entries and windows as the planned campaign.
    let m = two_targets(&[("T1", 0.0, 1400.0), ("T2", 1600.0, 3000.0)]);
    let (entries, windows, motions) = check(&m);
    let scenario = Scenario::new(m.clone()).expect("valid");
    let campaign = scenario.campaign().expect("a timeline");
    assert_eq!(entries, Ok(Some(campaign.timeline.entries().to_vec())));
    assert_eq!(windows, campaign.windows);
    // The slew it checks with: the 60° turn between the two points, at the torque limit.
    let slew = m
        .timeline_slew_s(&motions, (0, 1400.0), (1, 1600.0))
        .expect("slew");
    assert!(slew > 10.0 && slew < 200.0, "{slew} s");
    // Every bad timeline is refused with the scenario's own located error.
    for bad in [
        &[("T1", 0.0, 1700.0), ("T2", 1600.0, 3000.0)][..],
        &[("T1", 0.0, 1599.0), ("T2", 1600.0, 3000.0)],
        &[("T1", 0.0, 1400.0), ("T2", 1600.0, 3500.0)],
        &[("T1", 0.0, 1400.0), ("T3", 1600.0, 3000.0)],
        &[],
    ] {
        let m = two_targets(bad);
        let expected = Scenario::new(m.clone()).expect_err("refused");
        assert_eq!(check(&m).0, Err(expected), "{bad:?}");
    }
    // Auto: the scenario's choice; one target without a timeline: none.
    let mut m = two_targets(&[]);
    m.timeline = Some(Timeline::Auto);
    let scenario = Scenario::new(m.clone()).expect("valid");
    assert_eq!(
        check(&m).0,
        Ok(Some(
            scenario
                .campaign()
                .expect("Auto")
                .timeline
                .entries()
                .to_vec()
        ))
    );
    let mut m = two_targets(&[]);
    m.timeline = None;
    m.targets.truncate(1);
    assert_eq!(check(&m).0, Ok(None));
}
