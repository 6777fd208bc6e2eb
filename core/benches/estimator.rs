//! Per-satellite cost of the MEKF's two operations at seed 2's settings:
//! * `mekf/propagate`: one gyro interval (0.5 s): exact quaternion step, Φ, P ← ΦPΦᵀ + Q;
//! * `mekf/update`: one star-tracker vector: innovation, χ² gate, gain, Joseph update, reset.

use boresight_core::attitude::Quat;
use boresight_core::estimator::{DEFAULT_GATE_CHI2, Mekf, MekfConfig};
use boresight_core::navigation::NavigationConfig;
use boresight_core::scenario::{Mission, Scenario};
use boresight_core::sensors::StarTracker;
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix6, Vector3, Vector6};
use std::hint::black_box;

/// Seed 2's sensors in SI, as the scenario converts them from the mission's units.
fn seed2_sensors() -> NavigationConfig {
    Scenario::new(Mission::seed2_example())
        .expect("the seed 2 scenario is valid")
        .navigation()
        .expect("seed 2 carries sensors")
        .clone()
}

fn filter() -> Mekf {
    let g = seed2_sensors().gyro;
    let a = (1.0f64 / 3600.0).to_radians(); // 1 arcsec
    let b = (0.01f64).to_radians() / 3600.0; // 0.01°/h
    Mekf::new(
        Quat::from_axis_angle(&Vector3::new(1.0, 2.0, 2.0).normalize(), 0.3),
        Vector3::zeros(),
        Matrix6::from_diagonal(&Vector6::new(a * a, a * a, a * a, b * b, b * b, b * b)),
        MekfConfig {
            arw_rad_per_sqrt_s: g.arw_rad_per_sqrt_s,
            rrw_rad_per_s_sqrt_s: g.rrw_rad_per_s_sqrt_s,
            gate_chi2: DEFAULT_GATE_CHI2,
        },
    )
}

fn bench(c: &mut Criterion) {
    let u = Vector3::new(0.001, -0.002, 0.00106);
    c.bench_function("mekf/propagate", |bch| {
        let mut f = filter();
        bch.iter(|| f.propagate(black_box(&u), black_box(0.5)))
    });
    let sensors = seed2_sensors();
    let mut tracker = StarTracker::new(&sensors.star_trackers[1], 1);
    let f0 = filter();
    let m = tracker.measure(0.0, &f0.attitude()).expect("no outage");
    c.bench_function("mekf/update", |bch| {
        bch.iter_batched_ref(
            || f0.clone(),
            |f| f.update(black_box(&m)),
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
