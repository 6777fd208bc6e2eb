//! The whole `boresight --batch` of large formations, into a temporary directory
//! ([`boresight::report::write_report`]: the simulation with its files streamed, the figures,
//! report.md and summary.json), on every core.
//!
//! * `batch/ring100_9000s`: [`Mission::ring_example`] of 100 (radius 100 m, the patent's
//!   target, seed 2's sensors, estimated sensing), 9000 s, default outputs.
//! * `batch/ring1000_9000s`: the same ring of 1000.

use boresight::report;
use boresight::run::{Stopwatch, Unwatched};
use boresight_core::scenario::{Mission, Scenario};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let out = tempfile::tempdir().expect("a temporary directory");
    let mut group = c.benchmark_group("batch");
    group.sample_size(10);
    for n in [100, 1000] {
        let scenario = Scenario::new(Mission::ring_example(n)).expect("valid");
        group.bench_function(format!("ring{n}_9000s"), |b| {
            b.iter(|| {
                let clock = Stopwatch::start();
                report::write_report(
                    &report::Job {
                        mission_file: "ring",
                        scenario: black_box(&scenario),
                        out: out.path(),
                        monte_carlo: None,
                        steps: u64::MAX,
                        context: report::Context::Batch,
                        clock: &clock,
                    },
                    &Unwatched,
                    &|_| {},
                )
                .expect("writes")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
