//! One whole closed-loop run of the patent mission: 3 satellites, 9000 s, dt = control_dt =
//! 0.5 s, ideal sensors and actuators, samples every 10 s. Simulated seconds per wall second =
//! 9000 / the median.

use boresight_core::sim::{Scenario, ScenarioSpec, SimSettings, Simulation};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn patent() -> Scenario {
    let mut spec = ScenarioSpec::patent_example();
    spec.sim = SimSettings {
        duration_s: 9000.0,
        dt_s: 0.5,
        control_dt_s: 0.5,
        ..SimSettings::default()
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
