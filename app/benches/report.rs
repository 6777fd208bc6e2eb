//! Report generation for the patent mission (3 satellites, 9000 s, 901 samples each): the
//! in-memory part of `boresight --batch` after the simulation, without the disk writes.
//!
//! * `report/patent_all`: CSV files, summary object, the 14 PNG plots and report.md
//!   ([`boresight::report::render`]); the plots are drawn in parallel on every core.
//! * `report/patent_figures`: the plots alone.
//! * `report/patent_csv`: the three CSV files alone.

use boresight::plots;
use boresight::report;
use boresight_core::scenario::{Mission, Scenario};
use boresight_core::sim::Simulation;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let scenario = Scenario::new(Mission::patent_example()).expect("valid");
    let record = Simulation::new(&scenario).run().expect("runs");
    let csv_files = report::scenario_csv_names(&scenario).expect("distinct names");
    let run = report::RunResult {
        mission_file: "missions/kr0865904.ron",
        scenario: &scenario,
        record: &record,
        csv_files: &csv_files,
        monte_carlo: None,
        interruption: None,
        simulated_s: scenario.mission().sim.duration_s,
    };
    let mut group = c.benchmark_group("report");
    group.sample_size(20);
    group.bench_function("patent_all", |b| {
        b.iter(|| report::render(black_box(&run)).expect("renders"))
    });
    group.bench_function("patent_figures", |b| {
        b.iter(|| {
            plots::figures(black_box(&plots::PlotInput {
                scenario: &scenario,
                record: &record,
                ensemble: None,
            }))
            .expect("renders")
        })
    });
    group.bench_function("patent_csv", |b| {
        b.iter(|| {
            for (s, t) in record.series.iter().zip(&record.thrusts) {
                black_box(report::timeseries::csv(s, t));
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
