//! One whole closed-loop run of the patent mission: 3 satellites, 9000 s, dt = control_dt =
//! 0.5 s, thrust allocation in the loop (default layout and weights), samples every 10 s.
//! Simulated seconds per wall second = 9000 / the median. Each benchmark's throughput is its
//! satellite-steps (satellites × ticks), so criterion also reports the cost per satellite-step.
//!
//! * `sim/patent_3sat_9000s`: ideal sensors.
//! * `sim/patent_3sat_9000s_estimated_st1hz`: every satellite with seed 2's gyro (0.5 s) and two
//!   star trackers read at 1 Hz (the comparison set-up), the attitude law on the MEKF's
//!   estimate.
//! * `sim/ring100_estimated_900s`: [`Mission::ring_example`] of 100 (a ring of radius 100 m,
//!   the patent's target, seed 2's sensors on every satellite and the attitude law on the
//!   MEKF's estimate), 900 s: the cost per satellite-step at scale is the median / (100 × 1800).
//!   Run with `RAYON_NUM_THREADS=1` for one thread; the default uses every core.
//! * `sim/ground_track_3sat_3000s` and `sim/ground_fixedat_3sat_3000s`: the patent formation on
//!   a 500 km sun-synchronous orbit over a ground site with an overhead pass (dt = control_dt =
//!   0.1 s, samples every 1 s), `Track` and `FixedAt`: the cost of a moving target (its LVLH
//!   position and derivatives at every tick, guidance's jets after the manoeuvre).
//! * `scenario/ground_new_3000s`: building that scenario (the plan, the passes and the
//!   load-time scan of the target's clearance).
//! * `sim/patent_3sat_9000s_j2_drag_gg` and `sim/patent_3sat_9000s_pulsed`: the patent run on
//!   a 500 km orbit with J2, drag and the gravity gradient (the chief integrated, each offset in
//!   inertial axes), and with pulsed thrusters of 20 ms (ticks split where pulses end): the
//!   cost of the real world against `sim/patent_3sat_9000s`.

use boresight_core::scenario::{
    GroundSite, Mission, Orbit, Scenario, Sensing, SimSettings, Structure, Target,
};
use boresight_core::sim::Simulation;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn patent() -> Mission {
    let mut spec = Mission::patent_example();
    spec.sim = SimSettings {
        duration_s: 9000.0,
        dt_s: 0.5,
        control_dt_s: 0.5,
        ..SimSettings::default()
    };
    spec
}

/// Satellite-steps of a run of `sc`: its satellites times its ticks.
fn satellite_steps(sc: &Scenario) -> Throughput {
    Throughput::Elements(sc.mission().satellites.len() as u64 * sc.total_ticks())
}

fn bench(c: &mut Criterion) {
    c.bench_function("scenario/ground_new_3000s", |b| {
        b.iter(|| Scenario::new(black_box(ground())).expect("valid"))
    });

    let mut runs = vec![(
        "patent_3sat_9000s".to_string(),
        Scenario::new(patent()).expect("the patent scenario is valid"),
    )];
    let mut spec = patent();
    let mut sensors = Mission::seed2_sensors();
    for t in &mut sensors.star_trackers {
        t.interval_s = 1.0;
    }
    spec.sensors = Some(sensors);
    spec.sensing = Some(Sensing::Estimated);
    runs.push((
        "patent_3sat_9000s_estimated_st1hz".into(),
        Scenario::new(spec).expect("valid"),
    ));
    for (name, structure) in [
        ("ground_track_3sat_3000s", Structure::Track),
        (
            "ground_fixedat_3sat_3000s",
            Structure::FixedAt { t_s: 2260.0 },
        ),
    ] {
        let mut spec = ground();
        spec.guidance.structure = structure;
        runs.push((
            name.into(),
            Scenario::new(spec).expect("the ground pass is valid"),
        ));
    }
    let mut spec = patent();
    spec.orbit.radius_m = 6_878_137.0;
    spec.orbit.inclination_deg = 97.4;
    spec.perturbations.j2 = true;
    spec.perturbations.drag = Some(Default::default());
    spec.perturbations.gravity_gradient = true;
    runs.push((
        "patent_3sat_9000s_j2_drag_gg".into(),
        Scenario::new(spec).expect("valid"),
    ));
    let mut spec = patent();
    spec.thrusters_pulse = Some(Default::default());
    runs.push((
        "patent_3sat_9000s_pulsed".into(),
        Scenario::new(spec).expect("valid"),
    ));
    runs.push((
        "ring100_estimated_900s".into(),
        Scenario::new(ring100()).expect("the ring is valid"),
    ));

    let mut group = c.benchmark_group("sim");
    for (name, sc) in &runs {
        group.throughput(satellite_steps(sc));
        group.bench_function(name.as_str(), |b| {
            b.iter(|| Simulation::new(black_box(sc)).run().expect("runs"))
        });
    }
    group.finish();
}

/// The patent formation on a 500 km sun-synchronous orbit pointing at Daejeon, with an
/// overhead pass from about 2040 s to 2480 s.
fn ground() -> Mission {
    let mut spec = Mission::patent_example();
    spec.orbit = Orbit {
        radius_m: 6_878_137.0,
        inclination_deg: 97.4,
        raan_deg: 310.0,
        arg_latitude_deg: 0.0,
        epoch_utc: "2027-03-21T12:00:00Z".into(),
        ..spec.orbit
    };
    *spec.target_mut() = Target {
        name: "Daejeon".into(),
        position_m: None,
        ground: Some(GroundSite {
            latitude_deg: 36.37,
            longitude_deg: 127.36,
            altitude_m: 80.0,
        }),
        priority: None,
        celestial: None,
        elevation_mask_deg: None,
    };
    spec.maneuver_s = 600.0;
    spec.sim = SimSettings {
        duration_s: 3000.0,
        dt_s: 0.1,
        control_dt_s: 0.1,
        output_interval_s: 1.0,
        ..SimSettings::default()
    };
    spec.control.kq = [1.0; 3];
    spec.control.kw = [4.0; 3];
    spec
}

/// [`Mission::ring_example`] of 100, 900 s.
fn ring100() -> Mission {
    let mut spec = Mission::ring_example(100);
    spec.sim.duration_s = 900.0;
    spec
}

criterion_group!(benches, bench);
criterion_main!(benches);
