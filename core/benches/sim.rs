//! One whole closed-loop run of the patent mission: 3 satellites, 9000 s, dt = control_dt =
//! 0.5 s, ideal sensors and actuators, samples every 10 s. Simulated seconds per wall second =
//! 9000 / the median.

use boresight_core::attitude::Quat;
use boresight_core::sim::{
    ControlSettings, SatelliteSetup, Scenario, ScenarioSpec, SimSettings, Simulation,
};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;

fn patent() -> Scenario {
    let r3 = 3f64.sqrt();
    let sat = |name: &str, r: [f64; 3]| SatelliteSetup {
        name: name.into(),
        r_h_m: Vector3::from(r),
        v_h_m_s: Vector3::zeros(),
        q_bh: Quat::IDENTITY,
        omega_bh_b: Vector3::zeros(),
        mass_kg: 100.0,
        inertia_kg_m2: [10.0, 12.0, 8.0],
    };
    let spec = ScenarioSpec {
        name: "KR 10-0865904 worked example".into(),
        orbit_radius_m: 7.2e6,
        inclination_rad: 0.0,
        raan_rad: 0.0,
        arg_latitude_rad: 0.0,
        target_h_m: Vector3::new(100.0, -100.0, 100.0),
        satellites: vec![
            sat("A", [50.0 * r3, 0.0, -50.0]),
            sat("B", [-50.0 * r3, 0.0, -50.0]),
            sat("C", [0.0, 0.0, 100.0]),
        ],
        maneuver_s: 1800.0,
        sim: SimSettings {
            duration_s: 9000.0,
            dt_s: 0.5,
            control_dt_s: 0.5,
            ..SimSettings::default()
        },
        control: ControlSettings::default(),
    };
    Scenario::new(spec).expect("the patent scenario is valid")
}

fn bench(c: &mut Criterion) {
    let scenario = patent();
    c.bench_function("sim/patent_3sat_9000s", |b| {
        b.iter(|| Simulation::new(black_box(&scenario)).run().expect("runs"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
