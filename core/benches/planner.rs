//! Planner benchmarks: the patent example (3 satellites) and a 10,000-satellite formation.
//! Targets (issue): under 0.5 µs per satellite for the patent example, under 5 ms for 10,000.
//!
//! Run with `cargo bench -p boresight-core --bench planner`.

use boresight_core::attitude::Quat;
use boresight_core::planner::{SatelliteSpec, plan};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;

fn patent() -> Vec<SatelliteSpec> {
    let r3 = 3f64.sqrt();
    [
        ("A", [50.0 * r3, 0.0, -50.0]),
        ("B", [-50.0 * r3, 0.0, -50.0]),
        ("C", [0.0, 0.0, 100.0]),
    ]
    .iter()
    .map(|(n, r)| SatelliteSpec {
        name: n.to_string(),
        r_h_m: Vector3::from(*r),
        q_bh: Quat::IDENTITY,
    })
    .collect()
}

/// A slightly wavy disc of `n` satellites on a sunflower (Vogel) spiral, 1 km across, with
/// varied attitudes: deterministic, no coincident points, not coplanar.
fn large(n: usize) -> Vec<SatelliteSpec> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let r = 500.0 * ((i as f64 + 0.5) / n as f64).sqrt();
            let a = golden * i as f64;
            let pos = Vector3::new(r * a.cos(), 5.0 * (3.0 * a).sin(), r * a.sin());
            let axis = Vector3::new(a.cos(), a.sin(), 0.5).normalize();
            SatelliteSpec {
                name: format!("S{i}"),
                r_h_m: pos,
                q_bh: Quat::from_axis_angle(&axis, 0.1 * i as f64),
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let sats = patent();
    let target = Vector3::new(100.0, -100.0, 100.0);
    c.bench_function("plan/patent_3", |b| {
        b.iter(|| plan(black_box(&sats), black_box(&target)))
    });
    let big = large(10_000);
    let ground = Vector3::new(20_000.0, -821_863.0, 5_000.0);
    assert!(plan(&big, &ground).is_ok(), "the large formation plans");
    c.bench_function("plan/formation_10000", |b| {
        b.iter(|| plan(black_box(&big), black_box(&ground)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
