//! The report of `missions/kr0865904_estimated.ron` (3 satellites with seed 2's sensors and the
//! MEKF, 9000 s, 901 samples each), as `boresight --batch` writes it.
//!
//! * `report/estimated_batch`: the whole batch run into a temporary directory
//!   ([`boresight::report::write_report`]): the simulation with its CSV files streamed, the 17
//!   PNG plots drawn in parallel, report.md and summary.json.
//! * `report/estimated_simulation`: the simulation alone, keeping nothing. The report's own
//!   cost is the difference of the two medians (the CSV rows it streams during the run
//!   included).
//! * `report/estimated_after_simulation`: what the report does once the simulation has ended
//!   ([`boresight::report::write_simulated`]: commit the CSV files, the budget check, the PNG
//!   plots, report.md, summary.json), one median; the simulation and the CSV rows it streams
//!   are its untimed setup ([`boresight::report::simulate`]).
//! * `report/estimated_figures`: the plots alone, from every sample.

use boresight::mission;
use boresight::plots;
use boresight::report;
use boresight::run::{self, Stopwatch, Unwatched};
use boresight_core::scenario::Scenario;
use boresight_core::sim::Simulation;
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;

const MISSION: &str = "missions/kr0865904_estimated.ron";

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(MISSION);
    let scenario = Scenario::new(mission::load(&path).expect("loads")).expect("valid");
    let out = tempfile::tempdir().expect("a temporary directory");
    let mut group = c.benchmark_group("report");
    group.sample_size(20);
    group.bench_function("estimated_batch", |b| {
        b.iter(|| {
            let clock = Stopwatch::start();
            report::write_report(
                &report::Job {
                    mission_file: MISSION,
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
    group.bench_function("estimated_after_simulation", |b| {
        let clock = Stopwatch::start();
        let job = report::Job {
            mission_file: MISSION,
            scenario: &scenario,
            out: out.path(),
            monte_carlo: None,
            steps: u64::MAX,
            context: report::Context::Batch,
            clock: &clock,
        };
        b.iter_batched(
            || report::simulate(&job, &Unwatched).expect("runs"),
            |simulated| report::write_simulated(black_box(&job), simulated).expect("writes"),
            BatchSize::PerIteration,
        )
    });
    group.bench_function("estimated_simulation", |b| {
        b.iter(|| {
            run::simulate(
                Simulation::new(black_box(&scenario)),
                &mut (),
                &Unwatched,
                u64::MAX,
            )
            .expect("runs")
        })
    });
    let record = Simulation::new(&scenario).run().expect("runs");
    let all = [0, 1, 2];
    let paths: Vec<Vec<_>> = record
        .series
        .iter()
        .map(|s| s.iter().map(|x| x.r_h_m).collect())
        .collect();
    group.bench_function("estimated_figures", |b| {
        b.iter(|| {
            plots::figures(black_box(&plots::PlotInput {
                scenario: &scenario,
                summaries: &record.summaries,
                plotted: &all,
                record: &record,
                paths: &paths,
                own: &all,
                formation: None,
                ensemble: None,
            }))
            .expect("renders")
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
