//! Thrust allocation over the demand sequence of a real closed-loop run: the patent mission
//! (3 satellites, 9000 s, control every 0.5 s, default 12-thruster layout and weights), its
//! body-axis demands recorded at every control period (54,003 of them).
//!
//! * `allocation/closed_loop_sequence`: one allocator per satellite fed its sequence in order,
//!   as in the run (fast path first, Clarabel when the active set changes). Divide the median
//!   by 54,003 for the mean time per allocation.
//! * `allocation/clarabel_call`: one Clarabel solve (plus the polish), reused solver, on
//!   demands taken from the same sequence every 97th period.

use boresight_core::allocation::Allocator;
use boresight_core::scenario::{Mission, Scenario};
use boresight_core::sim::Simulation;
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut spec = Mission::patent_example();
    spec.sim.output_interval_s = spec.sim.control_dt_s;
    let scenario = Scenario::new(spec.clone()).expect("the patent scenario is valid");
    let record = Simulation::new(&scenario).run().expect("runs");
    let demands: Vec<Vec<(Vector3<f64>, Vector3<f64>)>> = record
        .series
        .iter()
        .map(|s| {
            s.iter()
                .map(|x| (x.force_cmd_b_n, x.torque_cmd_b_nm))
                .collect()
        })
        .collect();
    let total: usize = demands.iter().map(Vec::len).sum();
    let allocators: Vec<Allocator> = (0..spec.satellites.len())
        .map(|i| Allocator::new(scenario.thrusters(i), &spec.allocation).expect("valid"))
        .collect();
    println!("{total} allocations per iteration of allocation/closed_loop_sequence");

    c.bench_function("allocation/closed_loop_sequence", |b| {
        b.iter_batched(
            || allocators.clone(),
            |mut allocators| {
                for (a, seq) in allocators.iter_mut().zip(&demands) {
                    for (f, t) in seq {
                        black_box(a.allocate(f, t));
                    }
                }
                allocators
            },
            criterion::BatchSize::LargeInput,
        )
    });

    let sample: Vec<_> = demands[1].iter().step_by(97).copied().collect();
    let mut a = allocators[1].clone();
    let mut k = 0;
    c.bench_function("allocation/clarabel_call", |b| {
        b.iter(|| {
            let (f, t) = &sample[k % sample.len()];
            k += 1;
            black_box(a.allocate_with_clarabel(f, t))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
