//! Thrust allocation inside the closed loop: the patent mission flown through the default
//! 12-thruster layout, with wheels or thrusters for the attitude torque, with a failed
//! thruster, and with thrusters too weak for the demand.
//!
//! Sources of truth and tolerances:
//! * The planner's geometry (as in the simulation tests): after the manoeuvre every boresight
//!   within 1 arcsec of the target and every position within 1 mm (the simulation issue's
//!   bounds, which this issue keeps).
//! * The layout itself: the torque the truth receives must be the one the recorded thrusts make
//!   about the centre of mass, `Σ ρ_j × d_j f_j`, recomputed here (plus the wheels' torque).
//! * The rocket equation in its per-period form: the propellant is the recorded thrusts'
//!   impulse over `I_sp g0`, recomputed here from every control period.

use boresight_core::allocation::{AttitudeActuator, G0_M_S2, default_layout};
use boresight_core::scenario::{Mission, Satellite, Scenario, Thruster};
use boresight_core::sim::{SimRecord, Simulation};
use nalgebra::Vector3;

fn run(spec: Mission) -> (Scenario, SimRecord) {
    let scenario = Scenario::new(spec).unwrap();
    let record = Simulation::new(&scenario).run().unwrap();
    (scenario, record)
}

/// The satellite's thrusters written out in the mission (the default layout when it has
/// none), to be edited.
fn thrusters(s: &mut Satellite) -> &mut Vec<Thruster> {
    s.thrusters.get_or_insert_with(|| {
        default_layout()
            .iter()
            .map(|t| Thruster {
                direction_body: t.direction_b.into(),
                position_body_m: t.position_b_m.into(),
                max_thrust_n: t.max_thrust_n,
            })
            .collect()
    })
}

/// `Σ ρ_j × d_j f_j` of the default layout.
fn layout_torque(f: &[f64]) -> Vector3<f64> {
    default_layout()
        .iter()
        .zip(f)
        .map(|(t, fj)| t.position_b_m.cross(&t.direction_b) * *fj)
        .sum()
}

#[test]
fn the_patent_mission_closes_through_the_thrusters() {
    let mut spec = Mission::patent_example();
    // Every control period recorded, so every held thrust can be checked.
    spec.sim.output_interval_s = spec.sim.control_dt_s;
    let (scenario, record) = run(spec);
    assert!(scenario.warnings().is_empty(), "{:?}", scenario.warnings());
    let isp = scenario.mission().satellites[0].isp_s;
    for (i, s) in record.summaries.iter().enumerate() {
        assert!(s.final_pointing_error_arcsec < 1.0, "{s:?}");
        assert!(s.final_position_error_m < 1e-3, "{s:?}");
        let a = &s.allocation;
        assert_eq!(a.solves, 18_001, "one allocation per control period");
        assert_eq!((a.failures, a.saturated), (0, 0), "{a:?}");
        assert!(a.max_force_residual_n_when_attainable <= 1e-7, "{a:?}");
        // The active set rarely changes in closed loop.
        assert!(a.fast_path_solves * 100 >= a.solves * 99, "{a:?}");
        // Every allocation is the fast path's or Clarabel's; the only other Clarabel calls are
        // reach checks of the periods the wheels' constraint limited (with torque-first
        // allocation the fuel-free nearest wrench is solved within the wheels' rows).
        let objective_calls = a.solves - a.fast_path_solves;
        assert!(a.clarabel_solves >= objective_calls, "{a:?}");
        assert!(
            a.clarabel_solves - objective_calls <= a.wheel_limited,
            "{a:?}"
        );
        let thrusts = &record.thrusts[i];
        let series = &record.series[i];
        assert_eq!(thrusts.thrusters, 12);
        let mut impulse = 0.0;
        for (k, sample) in series.iter().enumerate() {
            let f = thrusts.sample(k);
            assert!(
                f.iter().all(|x| (0.0..=1.0).contains(x)),
                "t = {}: {f:?}",
                sample.t_s
            );
            // The truth's torque: the wheels' (the law's) plus the thrusters' own, which the
            // allocator keeps near zero as the wheels are asked to hold the attitude.
            let thruster_torque = layout_torque(f);
            assert!(thruster_torque.norm() <= 1e-7, "t = {}", sample.t_s);
            assert_eq!(sample.torque_cmd_b_nm, Vector3::zeros());
            if k + 1 < series.len() {
                impulse += f.iter().sum::<f64>() * 0.5;
            }
        }
        let propellant = impulse / (isp * G0_M_S2);
        assert!(
            (s.propellant_kg - propellant).abs() <= 1e-12 * propellant,
            "{} vs {propellant}",
            s.propellant_kg
        );
        assert!(s.propellant_kg > 0.0);
    }
}

#[test]
fn thrusters_can_deliver_the_attitude_torque_too() {
    let mut spec = Mission::patent_example();
    spec.control.attitude_actuator = AttitudeActuator::Thrusters;
    spec.sim.duration_s = 4000.0;
    let (_, record) = run(spec);
    for (i, s) in record.summaries.iter().enumerate() {
        assert!(s.final_pointing_error_arcsec < 1.0, "{s:?}");
        assert!(s.final_position_error_m < 1e-3, "{s:?}");
        assert_eq!(s.allocation.failures, 0);
        for (k, sample) in record.series[i].iter().enumerate() {
            // No wheels: the truth's torque is exactly the thrusters' about the centre of mass,
            // and it is the torque demand whenever that is attainable.
            let thruster_torque = layout_torque(record.thrusts[i].sample(k));
            assert!((sample.torque_b_nm - thruster_torque).norm() <= 1e-15);
            assert!(
                (sample.torque_b_nm - sample.torque_cmd_b_nm).norm() <= 1e-6,
                "t = {}",
                sample.t_s
            );
        }
    }
}

#[test]
fn a_failed_thruster_stays_off_and_the_mission_still_closes() {
    let mut spec = Mission::patent_example();
    spec.sim.duration_s = 4000.0;
    thrusters(&mut spec.satellites[1])[4].max_thrust_n = 0.0;
    let (scenario, record) = run(spec);
    // One failed thruster leaves every force reachable: no warning.
    assert!(scenario.warnings().is_empty(), "{:?}", scenario.warnings());
    let b = &record.summaries[1];
    assert!(
        b.final_pointing_error_arcsec < 1.0 && b.final_position_error_m < 1e-3,
        "{b:?}"
    );
    assert_eq!(b.allocation.failures, 0);
    let thrusts = &record.thrusts[1];
    assert!((0..record.series[1].len()).all(|k| thrusts.sample(k)[4] == 0.0));
}

#[test]
fn weak_thrusters_saturate_and_the_run_goes_on() {
    let mut spec = Mission::patent_example();
    spec.sim.duration_s = 3000.0;
    for s in &mut spec.satellites {
        for t in thrusters(s) {
            t.max_thrust_n = 0.002;
        }
    }
    let (_, record) = run(spec);
    let saturated: u64 = record
        .summaries
        .iter()
        .map(|s| s.allocation.saturated)
        .sum();
    assert!(saturated > 0, "2 mN thrusters cannot follow the manoeuvre");
    for (i, s) in record.summaries.iter().enumerate() {
        assert_eq!(s.allocation.failures, 0);
        assert!(s.final_position_error_m.is_finite() && s.final_pointing_error_arcsec.is_finite());
        for k in 0..record.series[i].len() {
            assert!(
                record.thrusts[i]
                    .sample(k)
                    .iter()
                    .all(|f| (0.0..=0.002).contains(f))
            );
        }
    }
}

#[test]
fn a_layout_that_cannot_push_somewhere_is_an_error_or_a_warning() {
    // No thruster with a +x component, none failed: an error naming the satellite's layout
    // and the direction.
    let mut spec = Mission::patent_example();
    thrusters(&mut spec.satellites[2]).retain(|t| t.direction_body[0] <= 1e-12);
    let e = Scenario::new(spec).unwrap_err().to_string();
    assert!(
        e.starts_with("satellites[2].thrusters:") && e.contains("(1.0000, 0.0000, 0.0000)"),
        "{e}"
    );
    // The same thrusters failed (limit 0) instead: a degraded satellite, a warning.
    let mut spec = Mission::patent_example();
    spec.sim.duration_s = 10.0;
    for t in thrusters(&mut spec.satellites[2]) {
        if t.direction_body[0] > 1e-12 {
            t.max_thrust_n = 0.0;
        }
    }
    let scenario = Scenario::new(spec).unwrap();
    let w = scenario.warnings().join("\n");
    assert!(
        w.contains("satellite \"C\"") && w.contains("(1.0000, 0.0000, 0.0000)"),
        "{w}"
    );
    Simulation::new(&scenario).run().unwrap();
    // Bad fields name themselves.
    let mut spec = Mission::patent_example();
    thrusters(&mut spec.satellites[0])[7].direction_body = [0.0, 2.0, 0.0];
    let e = Scenario::new(spec).unwrap_err().to_string();
    assert!(
        e.starts_with("satellites[0].thrusters[7].direction_body:"),
        "{e}"
    );
    let mut spec = Mission::patent_example();
    spec.satellites[0].isp_s = 0.0;
    let e = Scenario::new(spec).unwrap_err().to_string();
    assert!(e.starts_with("satellites[0].isp_s:"), "{e}");
    let mut spec = Mission::patent_example();
    spec.allocation.regularization = -1.0;
    let e = Scenario::new(spec).unwrap_err().to_string();
    assert!(e.starts_with("allocation.regularization:"), "{e}");
}
