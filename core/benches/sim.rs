//! One whole closed-loop run of the patent mission: 3 satellites, 9000 s, dt = control_dt =
//! 0.5 s, thrust allocation in the loop (default layout and weights), samples every 10 s.
//! Simulated seconds per wall second = 9000 / the median.
//!
//! * `sim/patent_3sat_9000s`: ideal sensors.
//! * `sim/patent_3sat_9000s_estimated_st1hz`: every satellite with seed 2's gyro (0.5 s) and two
//!   star trackers read at 1 Hz (the comparison set-up), the attitude law on the MEKF's
//!   estimate.
//! * `sim/ring100_estimated_900s`: [`Mission::ring_example`] of 100 (a ring of radius 100 m,
//!   the patent's target, seed 2's sensors on every satellite and the attitude law on the
//!   MEKF's estimate), 900 s: the cost per satellite-step at scale is the median / (100 × 1800).
//!   Run with `RAYON_NUM_THREADS=1` for one thread; the default uses every core.

use boresight_core::scenario::{Mission, Scenario, Sensing, SimSettings};
use boresight_core::sim::Simulation;
use criterion::{Criterion, criterion_group, criterion_main};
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

fn bench(c: &mut Criterion) {
    let ideal = Scenario::new(patent()).expect("the patent scenario is valid");
    c.bench_function("sim/patent_3sat_9000s", |b| {
        b.iter(|| Simulation::new(black_box(&ideal)).run().expect("runs"))
    });

    let mut spec = patent();
    let mut sensors = Mission::seed2_sensors();
    for t in &mut sensors.star_trackers {
        t.interval_s = 1.0;
    }
    spec.sensors = Some(sensors);
    spec.sensing = Some(Sensing::Estimated);
    let estimated = Scenario::new(spec).expect("valid");
    c.bench_function("sim/patent_3sat_9000s_estimated_st1hz", |b| {
        b.iter(|| Simulation::new(black_box(&estimated)).run().expect("runs"))
    });

    let ring = Scenario::new(ring100()).expect("the ring is valid");
    c.bench_function("sim/ring100_estimated_900s", |b| {
        b.iter(|| Simulation::new(black_box(&ring)).run().expect("runs"))
    });
}

/// [`Mission::ring_example`] of 100, 900 s.
fn ring100() -> Mission {
    let mut spec = Mission::ring_example(100);
    spec.sim.duration_s = 900.0;
    spec
}

criterion_group!(benches, bench);
criterion_main!(benches);
