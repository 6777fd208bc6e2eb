//! Thrust allocation over the demand sequence of a real closed-loop run: the patent mission
//! (3 satellites, 9000 s, control every 0.5 s, default 12-thruster layout and weights), its
//! body-axis demands recorded at every control period (54,003 of them).
//!
//! * `allocation/closed_loop_sequence`: one allocator per satellite fed its sequence in order,
//!   as in the run (fast path first, Clarabel when the active set changes). Divide the median
//!   by 54,003 for the mean time per allocation.
//! * `allocation/clarabel_call`: one Clarabel solve (plus the polish), reused solver, on
//!   demands taken from the same sequence every 97th period.
//! * `allocation/closed_loop_sequence_with_wheels`: the same sequence with the wheels'
//!   constraint (torque-first allocation): each period's wheel command is the run's applied
//!   torque, the range ±0.1 N·m. The healthy layout meets these demands with (almost) no
//!   torque, so this measures the constraint's overhead. Divide by 54,003.
//! * `allocation/wheel_limited_sequence`: satellite B of `kr0865904_degraded.ron` (thrusters
//!   0, 1, 4, 7 failed), 10,000 periods of a slowly turning 1.2 N force (often where B cannot
//!   push, so saturated and with a parasitic torque), wheels commanded a few mN·m within
//!   ±0.1 N·m: the constraint is active in most periods. Divide by 10,000.
//!
//! * `allocation/dump_sequence`: 10,000 periods of a momentum dump (0.02 N·m asked of the
//!   default layout with a few mN of force, the dump periods' weights). Divide by 10,000.
//!
//! The allocators are cloned for every iteration (the clone builds its Clarabel solver outside
//! the timing); the solver with the wheels' rows is built lazily, at its first use, inside.

use boresight_core::allocation::{Allocator, WheelTorque, default_layout};
use boresight_core::scenario::{Mission, Scenario};
use boresight_core::sim::Simulation;
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;

/// The degraded sequence's length.
const WHEEL_LIMITED_PERIODS: usize = 10_000;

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
    let range = |command_b_nm: Vector3<f64>| WheelTorque {
        command_b_nm,
        min_b_nm: Vector3::repeat(-0.1),
        max_b_nm: Vector3::repeat(0.1),
    };
    let wheels: Vec<Vec<WheelTorque>> = record
        .series
        .iter()
        .map(|s| s.iter().map(|x| range(x.torque_b_nm)).collect())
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

    // With the wheels' constraint, once outside the timing for the counters.
    let run_with_wheels = |mut allocators: Vec<Allocator>| {
        for ((a, seq), ws) in allocators.iter_mut().zip(&demands).zip(&wheels) {
            for ((f, t), w) in seq.iter().zip(ws) {
                black_box(a.allocate_with_wheels(f, t, Some(w)));
            }
        }
        allocators
    };
    for (i, a) in run_with_wheels(allocators.clone()).iter().enumerate() {
        println!(
            "closed_loop_sequence_with_wheels, satellite {i}: {:?}",
            a.stats()
        );
    }
    c.bench_function("allocation/closed_loop_sequence_with_wheels", |b| {
        b.iter_batched(
            || allocators.clone(),
            run_with_wheels,
            criterion::BatchSize::LargeInput,
        )
    });

    let mut degraded = default_layout();
    for j in [0, 1, 4, 7] {
        degraded[j].max_thrust_n = 0.0;
    }
    let limited: Vec<(Vector3<f64>, WheelTorque)> = (0..WHEEL_LIMITED_PERIODS)
        .map(|k| {
            let s = k as f64 * 2e-3;
            let force = Vector3::new(s.cos(), (0.7 * s).sin(), 0.5 * (1.3 * s).cos()) * 1.2;
            let command = Vector3::new((0.3 * s).sin(), (0.5 * s).cos(), 0.5) * 0.004;
            (force, range(command))
        })
        .collect();
    let b_alloc = Allocator::new(&degraded, &spec.allocation).expect("valid");
    let run_limited = |mut a: Allocator| {
        for (f, w) in &limited {
            black_box(a.allocate_with_wheels(f, &Vector3::zeros(), Some(w)));
        }
        a
    };
    println!(
        "wheel_limited_sequence ({WHEEL_LIMITED_PERIODS} allocations): {:?}",
        run_limited(b_alloc.clone()).stats()
    );
    c.bench_function("allocation/wheel_limited_sequence", |b| {
        b.iter_batched(
            || b_alloc.clone(),
            run_limited,
            criterion::BatchSize::LargeInput,
        )
    });

    // A momentum dump as the simulation asks for it: the dump periods' weights (torque, fuel
    // price and regularization 10⁴ times the mission's), a slowly turning dump torque of
    // 0.02 N·m from the default layout with a few mN of force, the wheels commanded a few
    // mN·m within ±0.1 N·m.
    let w = spec.allocation;
    let dump_weights = boresight_core::allocation::AllocationWeights {
        torque_weight: w.torque_weight * 1e4,
        fuel_weight: w.fuel_weight * 1e4,
        regularization: w.regularization * 1e4,
        ..w
    };
    let dumps: Vec<(Vector3<f64>, Vector3<f64>, WheelTorque)> = (0..WHEEL_LIMITED_PERIODS)
        .map(|k| {
            let s = k as f64 * 2e-3;
            let force = Vector3::new(s.cos(), (0.7 * s).sin(), 0.5 * (1.3 * s).cos()) * 0.004;
            let dump = Vector3::new((0.2 * s).cos(), (0.3 * s).sin(), -0.6) * 0.02;
            let command = Vector3::new((0.3 * s).sin(), (0.5 * s).cos(), 0.5) * 0.004;
            (force, dump, range(command))
        })
        .collect();
    let dump_alloc = Allocator::new(&default_layout(), &dump_weights).expect("valid");
    let run_dumps = |mut a: Allocator| {
        for (f, t, w) in &dumps {
            black_box(a.allocate_with_wheels(f, t, Some(w)));
        }
        a
    };
    println!(
        "dump_sequence ({WHEEL_LIMITED_PERIODS} allocations): {:?}",
        run_dumps(dump_alloc.clone()).stats()
    );
    c.bench_function("allocation/dump_sequence", |b| {
        b.iter_batched(
            || dump_alloc.clone(),
            run_dumps,
            criterion::BatchSize::LargeInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
