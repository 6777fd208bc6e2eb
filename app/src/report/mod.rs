//! The batch report: every file `boresight --batch MISSION --out DIR` (and the workbench's
//! export) writes, rendered in memory ([`render`]) and written atomically ([`write_report`]),
//! and the table printed on a terminal afterwards ([`report`]).
//!
//! **Files**, one module each:
//! * `DIR/timeseries_<name>.csv` per satellite ([`timeseries`]), its columns in one table
//!   ([`columns`]);
//! * `DIR/monte_carlo.csv` with `--monte-carlo` ([`runs_csv`]);
//! * `DIR/summary.json` ([`summary`]), written last;
//! * the PNG plots ([`crate::plots`]) and `DIR/report.md` ([`markdown`]).
//!
//! **Units.** Every file converts with `boresight_core::units`; each file's module names its units.
//!
//! **Writing.** Each file goes to a temporary file in DIR, synced, then renamed over the
//! target ([`write_atomic`]), so a reader never sees half a file.
//!
//! **Limits.** Rendering is deterministic for a given run: only summary.json's `wall_clock`
//! differs between two runs of one mission and seed. A run cut short (Ctrl-C, a cancelled
//! workbench run) is rendered from what was simulated and marked incomplete.

/// The default output directory of a report (`--out`, and the workbench's export).
pub const DEFAULT_OUT: &str = "boresight-report";

pub mod columns;
pub mod markdown;
pub mod runs_csv;
pub mod summary;
pub mod timeseries;

pub use markdown::link_targets;
pub use summary::{MonteCarloSummary, Summary, WallClock};
pub use timeseries::{csv_names, file_stem, scenario_csv_names};

use boresight_core::scenario::Scenario;
use boresight_core::sim::SimRecord;
use std::io::Write;
use std::path::Path;

/// What a batch run produced, for [`render`].
pub struct RunResult<'a> {
    /// The mission file as given, or the built-in mission's label.
    pub mission_file: &'a str,
    /// The scenario run.
    pub scenario: &'a Scenario,
    /// Run 0's record (cut short if interrupted).
    pub record: &'a SimRecord,
    /// One CSV file name per satellite ([`csv_names`]).
    pub csv_files: &'a [String],
    /// With `--monte-carlo`: the completed runs and how many were asked for.
    pub monte_carlo: Option<(&'a [crate::monte_carlo::Run], usize)>,
    /// Why the files are incomplete, in one sentence; `None` for a whole run.
    pub interruption: Option<&'a str>,
    /// Simulated time that run 0 reached \[s\].
    pub simulated_s: f64,
}

/// Every output file but summary.json, in memory and in writing order, and the summary
/// (written last, once the caller adds its `wall_clock`).
pub struct Rendered {
    /// (file name, bytes): the CSV files, monte_carlo.csv, the PNG plots, report.md.
    pub files: Vec<(String, Vec<u8>)>,
    /// summary.json's object without `wall_clock`.
    pub summary: Summary,
}

/// Renders a run's report: the CSV time series, the summary, the Monte Carlo table and bands,
/// the plots ([`crate::plots::figures`]) and report.md. No I/O; deterministic for a given run.
pub fn render(r: &RunResult) -> Result<Rendered, crate::plots::PlotError> {
    let (scenario, record) = (r.scenario, r.record);
    let mut files = Vec::new();
    let mut data_files = Vec::new();
    for ((series, thrusts), file) in record.series.iter().zip(&record.thrusts).zip(r.csv_files) {
        files.push((file.clone(), timeseries::csv(series, thrusts).into_bytes()));
        data_files.push(file.clone());
    }
    let mut summary = Summary::new(
        r.mission_file,
        scenario,
        record,
        r.csv_files,
        r.interruption.is_none(),
        r.simulated_s,
    );
    let bands = match r.monte_carlo {
        Some((runs, requested)) => {
            files.push((
                summary::RUNS_FILE.to_string(),
                runs_csv::csv(runs).into_bytes(),
            ));
            data_files.push(summary::RUNS_FILE.to_string());
            summary.monte_carlo = Some(MonteCarloSummary::new(scenario.mission(), runs, requested));
            crate::monte_carlo::ensemble(scenario.mission(), record, runs)
        }
        None => None,
    };
    data_files.push("summary.json".to_string());
    let figures = crate::plots::figures(&crate::plots::PlotInput {
        scenario,
        record,
        ensemble: bands.as_ref(),
    })?;
    let md = markdown::markdown(&markdown::ReportInput {
        mission_file: r.mission_file,
        scenario,
        record,
        interruption: r.interruption,
        simulated_s: r.simulated_s,
        figures: &figures,
        data_files: &data_files,
        monte_carlo: summary.monte_carlo.as_ref(),
    });
    files.extend(figures.into_iter().map(|f| (f.file, f.png)));
    files.push(("report.md".to_string(), md.into_bytes()));
    Ok(Rendered { files, summary })
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, synced, then
/// renamed over `path`. On failure the temporary file is removed and `path` is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let prefix = format!(".{name}.tmp-");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix);
    // The permissions of a file created plainly (0o666 less the umask), not a temporary file's
    // owner-only 0o600: a report or a saved mission stays readable as before.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    // The temporary file is removed when it is dropped without being persisted.
    let mut tmp = builder.tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map(|_| ()).map_err(|e| e.error)
}

/// Renders `r` and writes every file into `out` (created if absent), each atomically, and
/// summary.json last, with the `wall_clock` object that `wall_clock` gives once the other files
/// are written. Returns the summary and the number of files written; an error names the path.
pub fn write_report(
    out: &Path,
    r: &RunResult,
    wall_clock: impl FnOnce() -> WallClock,
) -> Result<(Summary, usize), String> {
    std::fs::create_dir_all(out)
        .map_err(|e| format!("cannot create the output directory {}: {e}", out.display()))?;
    let rendered = render(r).map_err(|e| e.to_string())?;
    let write = |name: &str, bytes: &[u8]| {
        let p = out.join(name);
        write_atomic(&p, bytes).map_err(|e| format!("cannot write {}: {e}", p.display()))
    };
    for (name, bytes) in &rendered.files {
        write(name, bytes)?;
    }
    let mut summary = rendered.summary;
    // The only fields that differ between two identical runs, in one place, last.
    summary.wall_clock = Some(wall_clock());
    let text = summary
        .to_json()
        .map_err(|e| format!("cannot encode JSON: {e}"))?;
    write("summary.json", text.as_bytes())?;
    Ok((summary, rendered.files.len() + 1))
}

/// The table printed on stdout after a batch run on a terminal (`simulated_s`: how far the run
/// got).
pub fn report(scenario: &Scenario, record: &SimRecord, simulated_s: f64) -> String {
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
    let width = record
        .summaries
        .iter()
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0)
        .max("satellite".len());
    out.push_str(&format!(
        "{:<width$}  {:>22}  {:>20}  {:>10}  {:>10}  {:>15}  {:>9}\n",
        "satellite",
        "final pointing [arcsec]",
        "final position [m]",
        "settle [s]",
        "Δv [m/s]",
        "propellant [kg]",
        "saturated"
    ));
    let mut failed = Vec::new();
    for s in &record.summaries {
        let settle = s
            .settle_time_s
            .map_or_else(|| "never".to_string(), |t| format!("{t:.1}"));
        out.push_str(&format!(
            "{:<width$}  {:>23.3e}  {:>20.3e}  {:>10}  {:>10.4}  {:>15.5}  {:>9}\n",
            s.name,
            s.final_pointing_error_arcsec,
            s.final_position_error_m,
            settle,
            s.delta_v_m_s,
            s.propellant_kg,
            s.allocation.saturated
        ));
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_whole_files() {
        let dir = std::env::temp_dir().join(format!("boresight-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("x.csv");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            1,
            "no temporary left"
        );
        // Readable as a plainly created file is (the umask applies to both).
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let plain = dir.join("plain");
            std::fs::write(&plain, b"p").unwrap();
            let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode(&p), mode(&plain));
            std::fs::remove_file(&plain).unwrap();
        }
        // A directory in the way: an error, nothing left behind.
        assert!(write_atomic(&dir, b"x").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
