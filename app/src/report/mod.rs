//! The batch report: the run behind `boresight --batch MISSION --out DIR` (and the
//! workbench's export) and every file it writes ([`write_report`]), and the table printed on a
//! terminal afterwards ([`report`]).
//!
//! **Files**, one module each:
//! * `DIR/timeseries_<name>.csv` per chosen satellite ([`timeseries`]), its columns in one
//!   table ([`columns`]), streamed as the run goes ([`collect`]);
//! * `DIR/formation_timeseries.csv` for a formation of more than
//!   [`PerSatellite::AUTO_ALL_UP_TO`] satellites ([`formation`]);
//! * `DIR/chief.oem`, and `DIR/<name>.oem` and `DIR/<name>.aem` per chosen satellite: the
//!   CCSDS messages of `report.ccsds` ([`ccsds`]), streamed with the time series;
//! * `DIR/monte_carlo.csv` with `--monte-carlo` ([`runs_csv`]);
//! * `DIR/summary.json` ([`summary`]), written last, with every satellite's entry;
//! * the PNG plots ([`crate::plots`]) and `DIR/report.md` ([`markdown`]).
//!
//! **Units.** Every file converts with `boresight_core::units`; each file's module names its units.
//!
//! **Writing.** Each file goes to a temporary file in DIR, synced, then renamed over the
//! target ([`atomic`]), so a reader never sees half a file.
//!
//! **Memory** is bounded by the formation, not the run: rows stream to their files, summaries
//! are figures the chains keep, and the plots are drawn from bounded stores
//! ([`crate::store`]).
//!
//! **Limits.** A report is deterministic for a given run: only summary.json's `wall_clock`
//! and the CCSDS files' `CREATION_DATE` differ between two runs of one mission and seed. A run cut short (Ctrl-C, a cancelled
//! workbench run) is written from what was simulated and marked incomplete.

/// The default output directory of a report (`--out`, and the workbench's export).
pub const DEFAULT_OUT: &str = "boresight-report";

pub mod atomic;
pub mod ccsds;
pub mod collect;
pub mod columns;
pub mod folder;
pub mod formation;
pub mod markdown;
pub mod merge;
pub mod runs_csv;
pub mod summary;
pub mod timeline;
pub mod timeseries;

pub use atomic::write_atomic;
pub use markdown::link_targets;
pub use summary::{MonteCarloSummary, Summary, WallClock};
pub use timeseries::{csv_names, file_stem, scenario_csv_names};

use crate::budget_report::{self, Achieved};
use crate::failure::Failure;
use crate::monte_carlo::{self, Run};
use crate::run::{self, Stopwatch, Unwatched, Watch};
use crate::shard::{self, Shard, ShardFile};
use boresight_core::scenario::{PerSatellite, Scenario};
use boresight_core::sim::{SatelliteSummary, SimRecord, Simulation};
use ccsds::Messages;
use collect::{Collected, Collector};
use std::path::Path;
use std::sync::Arc;

/// An output directory, created if absent, whose files are written atomically; an error names
/// the path (exit 1).
pub struct OutDir<'a>(&'a Path);

impl<'a> OutDir<'a> {
    /// Creates `dir` (and its parents) if absent.
    pub fn create(dir: &'a Path) -> Result<OutDir<'a>, Failure> {
        std::fs::create_dir_all(dir).map_err(|e| {
            Failure::other(format!(
                "error: cannot create the output directory {}: {e}",
                dir.display()
            ))
        })?;
        Ok(OutDir(dir))
    }

    /// Writes `bytes` to the file `name` in it, atomically.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), Failure> {
        let p = self.0.join(name);
        write_atomic(&p, bytes)
            .map_err(|e| Failure::other(format!("error: cannot write {}: {e}", p.display())))
    }
}

/// Who ran the report, for the sentence that says why its files are incomplete.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Context {
    /// `--batch` (stopped by Ctrl-C).
    Batch,
    /// The workbench's export of a run cancelled with `Esc`.
    Workbench,
}

/// A Monte Carlo ensemble: `count` runs, or with `shard` only that shard's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MonteCarlo {
    /// N of `--monte-carlo N`.
    pub count: usize,
    /// `--shard I/K`.
    pub shard: Option<Shard>,
}

impl MonteCarlo {
    /// The runs (0-based) this invocation runs.
    pub fn runs(&self) -> Vec<usize> {
        match self.shard {
            Some(s) => s.runs(self.count).collect(),
            None => (0..self.count).collect(),
        }
    }
}

/// One report to run and write.
pub struct Job<'a> {
    /// The mission file as given, or the built-in mission's label.
    pub mission_file: &'a str,
    /// The checked, planned scenario.
    pub scenario: &'a Scenario,
    /// The output directory (created if absent).
    pub out: &'a Path,
    /// With `--monte-carlo N` (and `--shard I/K`).
    pub monte_carlo: Option<MonteCarlo>,
    /// The most steps to simulate: `u64::MAX` for the whole run (the workbench exports a
    /// cancelled run as far as it got).
    pub steps: u64,
    /// Who runs it.
    pub context: Context,
    /// Started when the work started (the wall clock's start).
    pub clock: &'a Stopwatch,
}

/// What a written report holds.
pub struct Written {
    /// summary.json, as written; `None` for a shard without run 0 (only its shard file).
    pub summary: Option<Summary>,
    /// Files written.
    pub files: usize,
    /// Every satellite's end-of-run figures, in mission order.
    pub summaries: Vec<SatelliteSummary>,
    /// Why the files are incomplete, in one sentence; `None` for a whole run.
    pub interruption: Option<String>,
    /// Simulated time run 0 reached \[s\].
    pub simulated_s: f64,
}

/// Every satellite (index in the mission) from the largest final pointing error to the
/// smallest, ties in mission order: what "worst" means in a report.
pub fn worst_first(summaries: &[SatelliteSummary]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..summaries.len()).collect();
    order.sort_by(|&a, &b| {
        summaries[b]
            .final_pointing_error_arcsec
            .total_cmp(&summaries[a].final_pointing_error_arcsec)
            .then(a.cmp(&b))
    });
    order
}

/// The satellites (indices in the mission) that get their own figures and time series: every
/// one, or the `k` [`worst_first`], in mission order.
pub fn chosen(summaries: &[SatelliteSummary], worst: Option<usize>) -> Vec<usize> {
    match worst {
        None => (0..summaries.len()).collect(),
        Some(k) => {
            let mut order = worst_first(summaries);
            order.truncate(k);
            order.sort_unstable();
            order
        }
    }
}

/// Bytes a CSV number takes on average, with its comma (about 17.5 measured on a run with
/// sensors; rounded up).
const BYTES_PER_VALUE: u64 = 18;
/// Bytes a figure takes at most, about (a busy 1600 × 1200 plot).
const BYTES_PER_FIGURE: u64 = 1 << 20;

/// About how many bytes a report of `scenario` writes: its CSV rows (the chosen satellites'
/// and the formation's) and its figures. For the warning before a large run.
pub fn estimated_bytes(scenario: &Scenario) -> u64 {
    let spec = scenario.mission();
    let n = spec.satellites.len();
    let rows = scenario.samples_per_satellite() as u64;
    let chosen = spec.report.per_satellite.worst(n).unwrap_or(n);
    // The widest satellites, to stay on the safe side.
    let target = columns::target_columns(columns::Targets::of(scenario)).len();
    let mut widths: Vec<u64> = (0..n)
        .map(|i| (columns::COLUMNS.len() + target + scenario.thrusters(i).len()) as u64)
        .collect();
    widths.sort_unstable_by(|a, b| b.cmp(a));
    let per_row: u64 = widths.iter().take(chosen).sum::<u64>()
        + if PerSatellite::formation_level(n) {
            formation::COLUMNS.len() as u64
        } else {
            0
        };
    let figures = 12 + 3 * chosen as u64;
    rows.saturating_mul(per_row)
        .saturating_mul(BYTES_PER_VALUE)
        .saturating_add(figures * BYTES_PER_FIGURE)
}

/// Runs `job` (one run, or a Monte Carlo ensemble whose run 0 is reported), streaming its time
/// series into `job.out` as it goes, and writes the report: the CSV files, the PNG plots,
/// report.md, and summary.json last with its `wall_clock`. `phase` hears when the simulation
/// ends. A divergence is an input failure (exit 2), an unwritable file any other (exit 1).
///
/// **Which satellites** get their own figures and `timeseries_<name>.csv` is
/// `report.per_satellite`. Up to [`PerSatellite::AUTO_ALL_UP_TO`] satellites, every satellite
/// is recorded in one pass (the files of those not chosen are dropped). Above, the first pass
/// keeps only the formation's rows and every summary; the chosen satellites are then run again
/// alone ([`Simulation::of_satellites`]: the same samples bit for bit) to as far as the first
/// pass got, and only they are recorded.
pub fn write_report(
    job: &Job,
    watch: &(impl Watch + Sync),
    phase: &dyn Fn(&str),
) -> Result<Written, Failure> {
    let simulated = simulate(job, watch)?;
    if let Simulated::Run(run) = &simulated {
        phase(&format!(
            "{}; writing the report into {}",
            if interruption(job, &run.nominal, run.runs.as_ref()).is_none() {
                "simulated"
            } else {
                "interrupted"
            },
            job.out.display()
        ));
    }
    write_simulated(job, simulated)
}

/// A report's run as [`simulate`] leaves it: its CSV files streamed (not yet committed) and its
/// samples in the collector's bounded stores, or a shard without run 0 already written.
pub enum Simulated {
    /// A shard without run 0: its file is written, nothing else is.
    Written(Box<Written>),
    /// The run (and ensemble) simulated.
    Run(Box<RunState>),
}

/// The run behind a report, simulated (see [`Simulated`]).
pub struct RunState {
    first: Collector,
    nominal: run::Outcome,
    runs: Option<(Vec<Run>, usize)>,
    simulation_s: f64,
}

/// Where a report's files go and which satellites they cover, the same for both halves of
/// [`write_report`].
struct Layout<'a> {
    out_dir: OutDir<'a>,
    /// Each satellite's time-series file name, in mission order.
    csv_files: Vec<String>,
    /// `report.per_satellite`'s worst-k choice, if it makes one.
    worst: Option<usize>,
    /// A formation large enough for formation-level files.
    large: bool,
    /// Whether the chosen satellites' series are replayed once the worst are known.
    replay: bool,
    /// Every satellite's index.
    all: Vec<usize>,
    /// The CCSDS messages, unless `report.ccsds` is `None`.
    messages: Option<Arc<Messages>>,
}

impl<'a> Layout<'a> {
    fn of(job: &Job<'a>) -> Result<Layout<'a>, Failure> {
        let n = job.scenario.mission().satellites.len();
        let worst = job.scenario.mission().report.per_satellite.worst(n);
        let large = PerSatellite::formation_level(n);
        Ok(Layout {
            out_dir: OutDir::create(job.out)?,
            csv_files: ccsds::check_names(job.scenario)
                .and_then(|()| scenario_csv_names(job.scenario))
                .map_err(|e| Failure::input(format!("error: {e}")))?,
            worst,
            large,
            replay: large && worst.is_some(),
            all: (0..n).collect(),
            messages: Messages::of(job.scenario, job.clock.started_unix_s()),
        })
    }
}

/// The first half of [`write_report`]: runs `job`, streaming its time series into `job.out`.
pub fn simulate(job: &Job, watch: &(impl Watch + Sync)) -> Result<Simulated, Failure> {
    let (sc, out) = (job.scenario, job.out);
    let spec = sc.mission();
    let io = |e: String| Failure::other(format!("error: {e}"));
    let Layout {
        out_dir,
        csv_files,
        large,
        replay,
        all,
        messages,
        ..
    } = Layout::of(job)?;
    let (csv_now, stored_now): (Vec<(usize, &str)>, &[usize]) = if replay {
        (Vec::new(), &[])
    } else {
        (
            all.iter().map(|&i| (i, csv_files[i].as_str())).collect(),
            &all,
        )
    };
    let diverged = |e: String| Failure::input(format!("error: {}: {e}", job.mission_file));
    if let Some(m) = job.monte_carlo
        && let Some(s) = m.shard
        && !m.runs().contains(&0)
    {
        // A shard without run 0: its runs reduced, nothing else.
        let (_, runs) =
            monte_carlo::run(sc, &m.runs(), watch, &mut ()).map_err(|e| diverged(e.to_string()))?;
        let file = ShardFile::new(spec, job.mission_file, m.count, s, runs, None);
        out_dir.write(shard::FILE, file.to_json().map_err(io)?.as_bytes())?;
        let requested = m.runs().len();
        return Ok(Simulated::Written(Box::new(Written {
            summary: None,
            files: 1,
            summaries: Vec::new(),
            interruption: (!file.complete).then(|| {
                format!(
                    "shard {s} was interrupted with {} of its {requested} runs complete",
                    file.runs.len()
                )
            }),
            simulated_s: 0.0,
        })));
    }
    let mut first =
        Collector::new(out, sc, &csv_now, messages.as_ref(), stored_now, large).map_err(io)?;
    let (nominal, runs) = match job.monte_carlo {
        None => {
            let o = run::simulate(Simulation::new(sc), &mut first, watch, job.steps)
                .map_err(|e| diverged(e.to_string()))?;
            (o, None)
        }
        Some(m) => {
            let list = m.runs();
            let (nominal, runs) = monte_carlo::run(sc, &list, watch, &mut first)
                .map_err(|e| diverged(e.to_string()))?;
            // Run 0 is among the runs (a shard without it returned above).
            let nominal = nominal.unwrap_or(run::Outcome {
                summaries: Vec::new(),
                complete: false,
                simulated_s: 0.0,
                steps: 0,
            });
            (nominal, Some((runs, list.len())))
        }
    };
    let simulation_s = job.clock.elapsed_s();
    Ok(Simulated::Run(Box::new(RunState {
        first,
        nominal,
        runs,
        simulation_s,
    })))
}

/// The second half of [`write_report`]: commits the CSV files of `simulated` and writes the
/// rest of the report (the budget check, the PNG plots, report.md, summary.json).
pub fn write_simulated(job: &Job, simulated: Simulated) -> Result<Written, Failure> {
    let run = match simulated {
        Simulated::Written(w) => return Ok(*w),
        Simulated::Run(run) => *run,
    };
    let RunState {
        first,
        nominal,
        runs,
        simulation_s,
    } = run;
    let (sc, out) = (job.scenario, job.out);
    let spec = sc.mission();
    let n = spec.satellites.len();
    let io = |e: String| Failure::other(format!("error: {e}"));
    let Layout {
        out_dir,
        csv_files,
        worst,
        large,
        replay,
        all,
        messages,
    } = Layout::of(job)?;
    let diverged = |e: String| Failure::input(format!("error: {}: {e}", job.mission_file));
    let interruption = interruption(job, &nominal, runs.as_ref());
    let chosen = chosen(&nominal.summaries, worst);
    let (mut stores, formation, in_pass, by_pass, in_window, entries, message_files) = if replay {
        let csv: Vec<(usize, &str)> = chosen.iter().map(|&i| (i, csv_files[i].as_str())).collect();
        let mut again =
            Collector::new(out, sc, &csv, messages.as_ref(), &chosen, false).map_err(io)?;
        run::simulate(
            Simulation::of_satellites(sc, &chosen),
            &mut again,
            &Unwatched,
            nominal.steps,
        )
        .map_err(|e| diverged(e.to_string()))?;
        let again = again.finish(|_| true).map_err(io)?;
        let Collected {
            formation,
            in_pass,
            by_pass,
            entries,
            ..
        } = first.finish(|_| true).map_err(io)?;
        (
            again.stores,
            formation,
            in_pass,
            by_pass,
            again.in_window,
            entries,
            again.message_files,
        )
    } else {
        let Collected {
            stores,
            formation,
            in_pass,
            by_pass,
            in_window,
            entries,
            message_files,
        } = first
            .finish(|i| chosen.binary_search(&i).is_ok())
            .map_err(io)?;
        (
            stores,
            formation,
            in_pass,
            by_pass,
            in_window,
            entries,
            message_files,
        )
    };
    // The satellites the multi-satellite figures draw: all of a small formation, the chosen of
    // a large one.
    if large {
        stores.retain(|(i, _)| chosen.binary_search(i).is_ok());
    }
    let plotted: Vec<usize> = stores.iter().map(|(i, _)| *i).collect();
    let mut record = SimRecord {
        series: Vec::with_capacity(stores.len()),
        thrusts: Vec::with_capacity(stores.len()),
        summaries: plotted
            .iter()
            .map(|&i| nominal.summaries[i].clone())
            .collect(),
    };
    let mut paths = Vec::with_capacity(stores.len());
    for (_, store) in &stores {
        let (series, thrusts, path) = store.series();
        record.series.push(series);
        record.thrusts.push(thrusts);
        paths.push(path);
    }
    drop(stores);

    let mut data_files: Vec<String> = chosen.iter().map(|&i| csv_files[i].clone()).collect();
    let timeseries: Vec<Option<String>> = (0..n)
        .map(|i| {
            chosen
                .binary_search(&i)
                .is_ok()
                .then(|| csv_files[i].clone())
        })
        .collect();
    if formation.is_some() {
        data_files.push(formation::FILE.to_string());
    }
    data_files.extend(message_files.iter().cloned());
    let complete = interruption.is_none();
    let mut summary = Summary::new(
        job.mission_file,
        sc,
        &nominal.summaries,
        &timeseries,
        &in_pass,
        complete,
        nominal.simulated_s,
    );
    if let Some((_, flown)) = timeline::of(sc, Some(&entries)) {
        summary.timeline = Some(flown);
    }
    let mut written = 0;
    let write = |name: &str, bytes: &[u8]| out_dir.write(name, bytes);
    // The ensemble's bands (not for a shard: the merge draws them).
    let bands = match (&runs, job.monte_carlo) {
        (Some((runs, _)), Some(m)) if m.shard.is_none() => {
            monte_carlo::ensemble(sc, runs, &plotted)
        }
        _ => None,
    };
    let formation_rows = formation.as_ref().map(|f| {
        f.rows()
            .iter()
            .map(|(r, _)| <[f64; 8]>::try_from(r.as_slice()).unwrap_or_default())
            .collect::<Vec<[f64; 8]>>()
    });
    // The pointing budget, predicted (against what the run and the ensemble achieved), and the
    // figures, which do not read it: one overlapping the other on rayon's threads.
    let budgeted: Vec<usize> = if large { chosen.clone() } else { all.clone() };
    let (budgets, figures) = rayon::join(
        || boresight_core::budget::of_satellites(sc, &budgeted).unwrap_or_default(),
        || {
            crate::plots::figures(&crate::plots::PlotInput {
                scenario: sc,
                summaries: &nominal.summaries,
                plotted: &plotted,
                record: &record,
                paths: &paths,
                own: &chosen,
                formation: formation_rows.as_deref(),
                ensemble: bands.as_ref(),
            })
        },
    );
    let figures = figures.map_err(|e| io(e.to_string()))?;
    if !budgets.is_empty() {
        let achieved: Vec<Achieved> = (0..n)
            .map(|i| match in_window.get(i) {
                Some(w) if !w.pointing.is_empty() => Achieved::of_run(&nominal.summaries[i], w),
                _ => Achieved::default(),
            })
            .collect();
        let ensemble = match (&runs, job.monte_carlo) {
            (Some((runs, _)), Some(m)) if m.shard.is_none() => Some(runs.as_slice()),
            _ => None,
        };
        summary.budget_check = Some(budget_report::checks(
            &budgets,
            &nominal.summaries,
            &achieved,
            ensemble,
        ));
    }
    match (&runs, job.monte_carlo) {
        (
            Some((runs, _)),
            Some(MonteCarlo {
                count,
                shard: Some(s),
            }),
        ) => {
            // Run 0's summary as it is so far: the merge adds the ensemble's section.
            let nominal = shard::Nominal {
                summary: serde_json::to_value(&summary)
                    .map_err(|e| io(format!("cannot encode JSON: {e}")))?,
                plotted: plotted.clone(),
                t_end_s: crate::plots::time_span(&record).1,
            };
            let file = ShardFile::new(
                spec,
                job.mission_file,
                count,
                s,
                runs.clone(),
                Some(nominal),
            );
            write(shard::FILE, file.to_json().map_err(io)?.as_bytes())?;
            written += 1;
        }
        (Some((runs, requested)), _) => {
            write(summary::RUNS_FILE, runs_csv::csv(runs).as_bytes())?;
            written += 1;
            data_files.push(summary::RUNS_FILE.to_string());
            summary.monte_carlo = Some(MonteCarloSummary::new(spec, runs, *requested));
        }
        _ => {}
    }
    data_files.push("summary.json".to_string());
    let md = markdown::markdown(&markdown::ReportInput {
        mission_file: job.mission_file,
        scenario: sc,
        summaries: &nominal.summaries,
        shown: &plotted,
        interruption: interruption.as_deref(),
        simulated_s: nominal.simulated_s,
        figures: &figures,
        data_files: &data_files,
        monte_carlo: summary.monte_carlo.as_ref(),
        in_pass: &in_pass,
        by_pass: &by_pass,
        budget_check: summary.budget_check.as_deref(),
        timeline: summary.targets.as_deref().zip(summary.timeline.as_deref()),
    });
    // Each file synced before its rename: in parallel, so the syncs overlap.
    {
        use rayon::prelude::*;
        let files: Vec<(&str, &[u8])> = figures
            .iter()
            .map(|f| (f.file.as_str(), f.png.as_slice()))
            .chain([("report.md", md.as_bytes())])
            .collect();
        files
            .into_par_iter()
            .try_for_each(|(name, bytes)| write(name, bytes))?;
    }
    // The only fields that differ between two identical runs, in one place, last.
    summary.wall_clock = Some(job.clock.wall_clock(simulation_s, simulation_s));
    let text = summary
        .to_json()
        .map_err(|e| io(format!("cannot encode JSON: {e}")))?;
    write("summary.json", text.as_bytes())?;
    written +=
        chosen.len() + usize::from(formation.is_some()) + message_files.len() + figures.len() + 2;
    Ok(Written {
        summary: Some(summary),
        files: written,
        summaries: nominal.summaries,
        interruption,
        simulated_s: nominal.simulated_s,
    })
}

/// Why a report's files are incomplete, in one sentence; `None` for a whole run.
fn interruption(
    job: &Job,
    nominal: &run::Outcome,
    runs: Option<&(Vec<Run>, usize)>,
) -> Option<String> {
    let duration_s = job.scenario.mission().sim.duration_s;
    let simulated_s = nominal.simulated_s;
    match (runs, job.context) {
        (Some((runs, requested)), _) if runs.len() < *requested || !nominal.complete => {
            Some(format!(
                "the Monte Carlo run was interrupted with {} of {requested} runs complete (the statistics and bands cover those only); run 0 reached t = {simulated_s} s of {duration_s} s",
                runs.len()
            ))
        }
        (None, Context::Batch) if !nominal.complete => Some(format!(
            "the run was interrupted at t = {simulated_s} s of {duration_s} s"
        )),
        (None, Context::Workbench) if !nominal.complete => Some(format!(
            "the run was cancelled in the workbench at t = {simulated_s} s of {duration_s} s"
        )),
        _ => None,
    }
}

/// The most satellites the terminal table lists; a larger formation lists its worst.
pub const TABLE_ROWS: usize = PerSatellite::AUTO_ALL_UP_TO;

/// The widest the terminal table is \[columns\]: the workbench's minimum width, so that it
/// never wraps on a terminal the workbench runs in.
pub const TABLE_WIDTH: usize = 100;

/// What the terminal table's columns after the name take, separators included \[columns\].
const TABLE_FIXED_COLUMNS: usize = 6 * 2 + 17 + 12 + 10 + 10 + 15 + 9;

/// `text` in at most `width` characters (a terminal's columns), cut with an ellipsis: for a
/// line that must not wrap.
pub fn cut_to(text: &str, width: usize) -> String {
    if text.chars().count() <= width {
        text.to_string()
    } else {
        let mut cut: String = text.chars().take(width.saturating_sub(1)).collect();
        cut.push('…');
        cut
    }
}

/// The table printed on stdout after a batch run on a terminal (`simulated_s`: how far the run
/// got): every satellite of a formation of up to [`TABLE_ROWS`], else the formation's
/// percentiles and its [`TABLE_ROWS`] worst satellites by final pointing error, worst first.
pub fn report(scenario: &Scenario, summaries: &[SatelliteSummary], simulated_s: f64) -> String {
    let spec = scenario.mission();
    let mut out = format!(
        "{}: {} s of {} s simulated in steps of {} s (control every {} s), seed {}\n\n",
        spec.name,
        simulated_s,
        spec.sim.duration_s,
        spec.sim.dt_s,
        spec.sim.control_dt_s,
        spec.sim.seed
    );
    let listed: Vec<&SatelliteSummary> = if summaries.len() > TABLE_ROWS {
        let mut worst = worst_first(summaries);
        worst.truncate(TABLE_ROWS);
        let mut p: Vec<f64> = summaries
            .iter()
            .map(|s| s.final_pointing_error_arcsec)
            .collect();
        let [p50, p95, max] = formation::p50_p95_max(&mut p);
        out.push_str(&format!(
            "formation of {}: final pointing p50 {p50:.3e}, p95 {p95:.3e}, max {max:.3e} arcsec;\ntotal Δv {:.4} m/s; its {TABLE_ROWS} worst satellites by final pointing error:\n\n",
            summaries.len(),
            summaries.iter().map(|s| s.delta_v_m_s).sum::<f64>()
        ));
        worst.iter().map(|&i| &summaries[i]).collect()
    } else {
        summaries.iter().collect()
    };
    // The columns after the name take TABLE_FIXED_COLUMNS; the name gets the rest of
    // TABLE_WIDTH, and a longer one is cut with an ellipsis.
    let width = listed
        .iter()
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0)
        .clamp("satellite".len(), TABLE_WIDTH - TABLE_FIXED_COLUMNS);
    out.push_str("per satellite (pointing and position: the errors at the end of the run)\n");
    out.push_str(&format!(
        "{:<width$}  {:>17}  {:>12}  {:>10}  {:>10}  {:>15}  {:>9}\n",
        "satellite",
        "pointing [arcsec]",
        "position [m]",
        "settle [s]",
        "Δv [m/s]",
        "propellant [kg]",
        "saturated"
    ));
    for s in &listed {
        let settle = s
            .settle_time_s
            .map_or_else(|| "never".to_string(), |t| format!("{t:.1}"));
        out.push_str(&format!(
            "{:<width$}  {:>17.3e}  {:>12.3e}  {:>10}  {:>10.4}  {:>15.5}  {:>9}\n",
            cut_to(&s.name, width),
            s.final_pointing_error_arcsec,
            s.final_position_error_m,
            settle,
            s.delta_v_m_s,
            s.propellant_kg,
            s.allocation.saturated
        ));
    }
    let mut failed = Vec::new();
    for s in summaries {
        if s.allocation.failures > 0 {
            failed.push(format!(
                "satellite \"{}\": the allocator gave up {} time(s); those periods had no thrust",
                s.name, s.allocation.failures
            ));
        }
    }
    out.push('\n');
    for f in &failed {
        out.push_str(&format!("{f}\n"));
    }
    if scenario.warnings().is_empty() {
        out.push_str("warnings: none\n");
    } else {
        for w in scenario.warnings() {
            out.push_str(&format!("warning: {w}\n"));
        }
    }
    out
}
