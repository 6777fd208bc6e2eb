//! The command line: `boresight [MISSION]` (the interactive workbench, [`crate::tui`]),
//! `boresight plan MISSION [--json]` and
//! `boresight --batch [MISSION] [--out DIR] [--duration S] [--seed N] [--monte-carlo N
//! [--shard I/K]] [--quiet]` and `boresight merge SHARD_DIR... [--out DIR]`.
//!
//! Exit codes: 0 success; 2 unusable input (a missing or malformed mission file, degenerate
//! geometry, an impossible setting, a run that diverges, a usage error, the workbench without
//! a terminal); 130 a batch run
//! stopped by Ctrl-C (its files are written and marked incomplete); 1 any other failure (for
//! example, stdout closed or an output file that cannot be written).

use crate::failure::Failure;
use crate::mission::{self, builtin};
use crate::plan_output;
use crate::progress::{BatchWatch, Interrupt, Progress};
use crate::report::{self, DEFAULT_OUT};
use crate::run::Stopwatch;
use crate::shard::Shard;
use boresight_core::planner;
use boresight_core::scenario::{FieldPath, Scenario, ScenarioError};
use boresight_core::target::TargetKind;
use clap::{Parser, Subcommand};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The most runs of one `--monte-carlo` ensemble: each completed run is kept reduced in memory
/// until the end (its window's pointing errors and band traces).
const MAX_MONTE_CARLO_RUNS: i64 = 1_000_000;

/// A run that will write more than this many bytes says so first, on a terminal.
const COSTLY_BYTES: u64 = 1_000_000_000;

const ABOUT: &str = "Boresight: plan and simulate satellite formations that point one instrument at a common target.";

const LONG_ABOUT: &str = "\
Boresight: plan and simulate satellite formations that point one instrument at a common target.

Frames: positions are in the chief's LVLH frame (+y radial out, +z orbit normal, +x = y × z), in
metres. The instrument boresight is body +z. Quaternions are Shuster/JPL scalar-last
(q1, q2, q3, q4), LVLH → body, reported with q4 ≥ 0.

Mission files are RON; missions/README.md documents every field and its unit.

  boresight [MISSION]                       the interactive workbench (a terminal of at least
                                            100 x 30; without MISSION, the patent's worked
                                            example on estimated attitude; ? lists its keys)
  boresight plan MISSION [--json]           commanded attitudes and slews
  boresight --batch [MISSION] [--out DIR]   closed-loop run and its report: DIR/report.md,
                                            PNG plots, DIR/summary.json,
                                            DIR/timeseries_<satellite>.csv and the CCSDS
                                            DIR/<satellite>.oem, .aem and DIR/chief.oem
                                            (default: the patent's worked example on
                                            estimated attitude into ./boresight-report/)
  boresight --batch MISSION --monte-carlo N
                                            N seeds in parallel, plus DIR/monte_carlo.csv
                                            and percentile-band plots
  boresight --batch MISSION --monte-carlo N --shard I/K
                                            only shard I of K of the runs, into a shard
                                            directory
  boresight merge SHARD_DIR... --out DIR    the K shards combined into one ensemble's files

Exit codes: 0 success, 2 unusable input (bad file, degenerate geometry, bad usage, the workbench
without a terminal), 130 a batch run stopped by Ctrl-C (files written, marked incomplete), 1 any
other failure.";

/// Parsed command line.
#[derive(Debug, Parser)]
#[command(name = "boresight", version, about = ABOUT, long_about = LONG_ABOUT)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Run MISSION's closed-loop simulation headless and write the report into DIR:
    /// report.md, PNG plots, summary.json, one timeseries_SATELLITE.csv per satellite (see
    /// --help for the columns), and CCSDS OEM and AEM files. Without MISSION, the patent's worked example on estimated
    /// attitude.
    #[arg(long, long_help = batch_help())]
    pub batch: bool,
    /// Mission file (RON), e.g. missions/kr0865904.ron. Without --batch it opens in the
    /// interactive workbench.
    pub mission: Option<PathBuf>,
    /// Output directory for --batch [default: ./boresight-report]; created if absent, files
    /// in it are replaced.
    #[arg(long, value_name = "DIR", requires = "batch")]
    pub out: Option<PathBuf>,
    /// No progress bar and no table: only the final one-line summary on stdout (warnings and
    /// errors still go to stderr). Without a terminal on stderr this is the default.
    #[arg(long, short = 'q', requires = "batch")]
    pub quiet: bool,
    /// Override sim.duration_s, in seconds: a whole number of sim.dt_s steps.
    #[arg(
        long,
        value_name = "S",
        requires = "batch",
        allow_negative_numbers = true
    )]
    pub duration: Option<f64>,
    /// Override sim.seed.
    #[arg(long, value_name = "N", requires = "batch")]
    pub seed: Option<u64>,
    /// Also run N seeds (sim.seed, sim.seed + 1, ...) in parallel on every core and write
    /// DIR/monte_carlo.csv and a monte_carlo section in summary.json; run 0 is the usual run.
    /// N from 1 to 1000000 (split a larger study into several with --seed).
    #[arg(long, value_name = "N", requires = "batch", value_parser = clap::value_parser!(u32).range(1..=MAX_MONTE_CARLO_RUNS))]
    pub monte_carlo: Option<u32>,
    /// With --monte-carlo N: run only shard I of K (I from 1) of the N runs and write a shard
    /// directory, to be combined with `boresight merge`.
    #[arg(long, value_name = "I/K", requires = "monte_carlo", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
}

/// The `--batch` long help: [`BATCH_HELP`], with the time-series columns listed from
/// [`crate::report::columns`].
fn batch_help() -> String {
    BATCH_HELP.replace("{columns}\n", &crate::report::columns::help(4))
}

const BATCH_HELP: &str = "\
Run MISSION's closed-loop simulation headless (guidance, the patent's position and attitude laws,
the gyro, star trackers and multiplicative EKF if the mission has sensors, the thrust allocator,
RK4 dynamics) and write, into --out DIR (default ./boresight-report; without MISSION, the
patent's worked example on seed 2's sensors and the estimate, missions/kr0865904_estimated.ron,
built in):
  report.md: the mission, the plan (commanded quaternions, slews, gamma), the results, the
    warnings, and links to every plot;
  *.png (1600 x 1000 or taller): geometry, pointing_error, position_error, attitude_<sat>,
    body_rates, torques, wheel_momentum (when wheels hold the attitude), thrusters_<sat>
    (with thrusters_pulse, each control period's mean thrust), delta_v, estimation_<sat>,
    lyapunov, and with --monte-carlo mc_pointing_error and mc_estimation_error; each only
    when the mission has it (no estimation plot for ideal sensing, for example); a formation
    of more than 12 satellites adds formation_errors and formation_histograms, and a ground
    target adds target (the chief's elevation and range seen from the site, the passes, the
    ground track);
  summary.json: {mission, mission_file, duration_s, seed, dt_s, control_dt_s, output_interval_s,
    maneuver_s, quaternion_convention, settle_pointing_arcsec, settle_position_m, sensing,
    estimation_window_start_s, attitude_actuator, epoch_utc, guidance_structure (Track or
    FixedAt(t_s)), aim_from (Position or Guidance), perturbations: {j2, drag,
    gravity_gradient, aero_torque, magnetic_dipole_am2 (null without)},
    thrusters_pulse_min_on_s (null for proportional thrusters), target:
    {name, kind (lvlh, ground or celestial), passes: [{aos_s, los_s, max_elevation_deg,
    min_range_m}] (a ground target's, seen from the chief)},
    satellites: [{name, final_pointing_error_arcsec, pointing_in_pass_arcsec ({p50, p95, max}
    of the samples inside passes after the manoeuvre; null without), final_position_error_m,
    delta_v_m_s,
    settle_time_s (null if never), torque_saturated_s, station_keeping_delta_v_m_s_per_orbit
    (after the manoeuvre; null if the run ends before), max_wheel_momentum_nms,
    propellant_exhausted_s (null if it did not run out), final_q, q_cmd, timeseries,
    estimation (null without sensors): {rms_attitude_error_arcsec, mean_3sigma_arcsec,
    nees_mean, rms_bias_error_deg_per_h, rejected_measurements, excluded_measurements (Sun or
    Earth in a tracker's exclusion cone), accepted_measurements,
    window_epochs}, allocation, thrusters, pulses (with thrusters_pulse: [{thruster, pulses,
    on_time_s}])}], warnings, budget_check (null without sensors): [{satellite, rows: [{index
    (knowledge_rms_x|y|z, filter_sigma_x|y|z, ake95, ape95, rpe95, miss_at_target95), unit,
    predicted, run, ensemble (with --monte-carlo), relative_difference, flagged (more than
    20 % off)}], filter_optimistic}], monte_carlo (with --monte-carlo)}
  timeseries_<satellite>.csv: one row every sim.output_interval_s from t = 0, numbers at full
    round-trip precision, written as the run goes; its columns, in order (the target's: x, y, z
    for a point in LVLH or a ground site, which adds its elevation; dir x, y, z for a star):
{columns}
  chief.oem, <satellite>.oem and <satellite>.aem (the CCSDS Orbit and Attitude Ephemeris
    Messages in KVN, for Orekit, STK and GMAT; the mission's report: (ccsds: V2 | V1 | None),
    default V2): OEM 2.0 (CCSDS 502.0-B-2) or 1.0, CENTER_NAME = EARTH, REF_FRAME = GCRF,
    TIME_SYSTEM = UTC, INTERPOLATION = LAGRANGE with the degree the output interval supports,
    and at every output instant the epoch, the position [km] to 1 um and the velocity [km/s]
    to 1 nm/s, composed from the time series' LVLH state and the chief's GCRF state; AEM 2.0
    (504.0-B-2) or 1.0 (adding ATTITUDE_DIR = A2B and QUATERNION_TYPE = LAST), REF_FRAME_A =
    GCRF, REF_FRAME_B = SC_BODY_1, ATTITUDE_TYPE = QUATERNION, each line the epoch and
    Q1 Q2 Q3 QC (scalar last, QC >= 0) with A(q) mapping GCRF components to body components:
    A(q_bn) = A(q_bh) dcm_hn. OBJECT_NAME is the satellite's name and OBJECT_ID its ccsds_id
    (default: the name; _ for a character KVN forbids); the chief is CHIEF. Written as the
    run goes, each file atomically; CREATION_DATE is when the run started.
Which satellites get their own figures and time series is the mission's
report: (per_satellite: Auto | All | Worst(k)); Auto is every satellite up to 12, else the 3
with the largest final pointing error (the others' timeseries is null in summary.json). Above
12 satellites DIR/formation_timeseries.csv has one row per output instant: t_s,
pointing_error_arcsec_p50, pointing_error_arcsec_p95, pointing_error_arcsec_max,
position_error_m_p50, position_error_m_p95, position_error_m_max, delta_v_total_m_s
(nearest-rank percentiles over the satellites). Satellites step in parallel on every core; the
files do not depend on the number of threads (RAYON_NUM_THREADS).
With --monte-carlo N, runs sim.seed .. sim.seed + N - 1 in parallel; run 0 writes the files
above, and summary.json gains monte_carlo: {runs (completed), runs_requested, seeds,
anees_attitude, anees_95_interval, rms_attitude_error_arcsec,
pointing_error_arcsec_p50_p95_max, pointing_window_start_s, runs_file}; DIR/monte_carlo.csv has one row per run and satellite. Any run repeats alone
with --seed. With --shard I/K only shard I's runs run (a contiguous block of the N) and DIR gets
shard.json (and, for the shard with run 0, run 0's report without the Monte Carlo section);
`boresight merge` combines the K shard directories (see `boresight merge --help`).
summary.json also holds complete (false for a run stopped by Ctrl-C), simulated_s, and
wall_clock {started_unix_s, simulation_s, report_s, total_s}: the only fields that differ
between two runs of the same mission and seed (floats are written at full round-trip precision).
Each file is written whole or not at all. On a terminal a run that will write more than 1 GB
says so before it starts, and a progress bar (simulated time, time
left) is drawn on stderr and a table printed at the end; otherwise, or with --quiet, stdout gets
only a final one-line summary. Warnings (for example gains that break the patent's eq 40) go to
stderr. Ctrl-C stops the run at the next step and writes every file from what was simulated,
marked incomplete (report.md says INCOMPLETE, summary.json has complete: false); the exit code
is then 130. A second Ctrl-C exits at once.";

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Plan the formation: the virtual structure, and each satellite's commanded attitude
    /// quaternion and slew (patent KR 10-0865904, claims 1-4, for N >= 3 satellites or a lone
    /// one).
    #[command(long_about = "\
Plan the formation: the virtual structure, and each satellite's commanded attitude quaternion and
slew (patent KR 10-0865904, claims 1-4, generalised to N >= 3 satellites; a lone satellite is
simply turned by the minimal slew that puts its boresight on the target).

The planner takes the satellites' centroid X and structure normal S, rotates the structure by the
angle kappa about l so that S points at the target, then turns each satellite by gamma so that its
boresight (body +z) passes exactly through the target. The slew is the rotation from the
satellite's current attitude_q to the commanded q_cmd.

The plan is for the target where it is --at T seconds after the mission's epoch (default 0); a
target fixed in LVLH is the same at every T.

By default a table is printed. With --json exactly one JSON object is printed on stdout:
  mission, quaternion_convention, centroid_m, normal, kappa_deg, rotation_axis, t_s, target_m
  (null for a star), target_direction (a star only), reference_satellite, formation_radius_m,
  satellites: [{name, position_m, position_after_m, gamma_deg, q_cmd, boresight_lvlh, slew_deg,
                slew_axis_body, attitude_q, range_to_target_m (null for a star)}],
  passes (a ground target only): [{aos_s, los_s, max_elevation_deg, min_range_m}] over
  sim.duration_s, seen from the chief,
  and with sensors each satellite's budget (null without): {knowledge_rms_arcsec: [x, y, z],
  ake95_arcsec, ape95_arcsec, rpe95_arcsec, miss_at_target_m95, filter_sigma_arcsec,
  knowledge_mean_arcsec, geometry_arcsec, excluded_readings}, and budget_formation:
  {worst_miss_at_target_m95, worst_ape95_arcsec}
The budget is the pointing budget predicted for the run by linear covariance analysis along the
nominal trajectory (no simulation): the estimation error's RMS per body axis over the estimation
window (sim.estimation_window_start_s to the end), and the ECSS 95 % indices across the boresight
(absolute knowledge, absolute and relative performance over budget.window_s, the miss at the
target) over the pointing window (from max(sim.estimation_window_start_s, maneuver_s)), as the
run and its Monte Carlo ensembles measure them. APE, RPE and the miss need attitude control on
the estimate (null otherwise); the miss is null for a star.
Units: metres, seconds, degrees, unit vectors in LVLH (slew_axis_body in body axes; zero when no
slew is needed). Errors go to stderr; exit code 2 for unusable input, 1 for any other failure.")]
    Plan {
        /// Mission file (RON), e.g. missions/kr0865904.ron.
        mission: PathBuf,
        /// Print one JSON object on stdout instead of the table.
        #[arg(long)]
        json: bool,
        /// Plan for the target's position T seconds after the epoch.
        #[arg(
            long,
            value_name = "T",
            default_value_t = 0.0,
            value_parser = parse_instant,
            allow_negative_numbers = true
        )]
        at: f64,
    },
    /// Combine the shard directories of a sharded Monte Carlo run (`--monte-carlo N --shard I/K`)
    /// into the ensemble files of one unsharded run.
    #[command(long_about = "\
Combine the K shard directories of a Monte Carlo run split with --monte-carlo N --shard I/K into
DIR: monte_carlo.csv, summary.json (run 0's, with its monte_carlo section) and the band plots
mc_pointing_error.png and mc_estimation_error.png, byte for byte those of one unsharded
--monte-carlo N run apart from summary.json's wall_clock, whatever the order of the directories.

Shards of different missions, seeds, run counts or shard counts, a missing or repeated shard, and
an interrupted shard are refused with exit code 2. Run 0's own time series, plots and report.md
are in the directory of the shard that ran it (shard 1).")]
    Merge {
        /// The shard directories (each with a shard.json).
        #[arg(required = true, value_name = "SHARD_DIR")]
        shards: Vec<PathBuf>,
        /// Output directory [default: ./boresight-report]; created if absent.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
}

fn merge_command(shards: &[PathBuf], out: &Path) -> Result<(), Failure> {
    let clock = Stopwatch::start();
    let merged = report::merge::merge(shards, out, &clock)?;
    write_out(&format!(
        "{}: {} runs from {} shards merged; {} files in {}\n",
        merged.mission,
        merged.runs,
        merged.shards,
        merged.files,
        out.display()
    ))
}

/// A line on stderr; a closed stderr is ignored (unlike `eprintln!`, which panics), since
/// the exit code still tells.
fn to_stderr(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

fn write_out(text: &str) -> Result<(), Failure> {
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|_| stdout.flush())
    {
        Ok(()) => Ok(()),
        // A closed pipe (`| head`) is not worth a message, but the output is incomplete.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(Failure::other(String::new())),
        Err(e) => Err(Failure::other(format!(
            "error: cannot write to stdout: {e}"
        ))),
    }
}

/// `--at T`: a finite number of seconds from the epoch, not before it (the chief and the
/// target start there).
fn parse_instant(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        Ok(t) if t.is_finite() => Err(format!(
            "expected a time at or after the epoch (0 s): the mission starts there, got {t}"
        )),
        _ => Err(format!(
            "expected a finite number of seconds, got \"{text}\""
        )),
    }
}

fn plan_command(path: &std::path::Path, json: bool, at_s: f64) -> Result<(), Failure> {
    let mission = mission::load(path).map_err(|e| Failure::input(format!("error: {e}")))?;
    let located = |e: ScenarioError| match e {
        ScenarioError::Geometry(e) => Failure::input(format!(
            "error: {}: degenerate geometry ({}): {e}",
            path.display(),
            e.case()
        )),
        ScenarioError::Field { field, message } => Failure::input(format!(
            "error: {}: {field}: {message}",
            mission::located(path, &field)
        )),
    };
    // What the run would refuse (a moving target that meets a singular geometry) is refused
    // here too; the scenario holds the target's motion and the run's passes.
    let scenario = Scenario::new(mission.clone()).map_err(&located)?;
    let (index, target) = scenario.active_target(at_s);
    let aim = target.aim(at_s);
    let plan = planner::plan_any_towards(&mission.satellite_specs(), &aim)
        .map_err(|e| located(ScenarioError::Geometry(e)))?;
    let at = plan_output::PlanInstant {
        t_s: at_s,
        aim,
        passes: (scenario.campaign().is_none() && target.kind() == TargetKind::Ground)
            .then(|| scenario.passes()),
        target_name: mission.targets()[index].name.clone(),
        timeline: crate::report::timeline::of(&scenario, None),
    };
    let budget = boresight_core::budget::formation(&scenario);
    if json {
        let value = plan_output::to_json(&mission, &plan, &at, budget.as_ref());
        let text = serde_json::to_string(&value)
            .map_err(|e| Failure::other(format!("error: cannot encode JSON: {e}")))?;
        write_out(&(text + "\n"))
    } else {
        write_out(&plan_output::to_table(
            &mission,
            &path.display().to_string(),
            &plan,
            &at,
            budget.as_ref(),
        ))
    }
}

/// The options of one batch run.
struct BatchArgs<'a> {
    mission: Option<&'a Path>,
    out: &'a Path,
    duration: Option<f64>,
    seed: Option<u64>,
    monte_carlo: Option<u32>,
    shard: Option<Shard>,
    quiet: bool,
}

fn batch_command(a: &BatchArgs) -> Result<(), Failure> {
    let clock = Stopwatch::start();
    let (mut mission, label) = match a.mission {
        Some(p) => (
            mission::load(p).map_err(|e| Failure::input(format!("error: {e}")))?,
            p.display().to_string(),
        ),
        None => (
            mission::parse(builtin::TEXT, builtin::LABEL)
                .map_err(|e| Failure::other(format!("error: the built-in mission: {e}")))?,
            builtin::LABEL.to_string(),
        ),
    };
    if let Some(d) = a.duration {
        mission.sim.duration_s = d;
    }
    if let Some(s) = a.seed {
        mission.sim.seed = s;
    }
    let scenario = Scenario::new(mission).map_err(|e| {
        Failure::input(match e {
            ScenarioError::Field { field, message }
                if field == FieldPath::field("sim").key("duration_s") && a.duration.is_some() =>
            {
                format!("error: --duration: {message}")
            }
            ScenarioError::Field { field, message } if a.duration.is_some() => format!(
                "error: {label}: {field}: {message} (with --duration {})",
                a.duration.unwrap_or_default()
            ),
            ScenarioError::Field { field, message } if a.mission.is_some() => {
                let at = a.mission.map(|p| mission::located(p, &field));
                format!("error: {}: {field}: {message}", at.unwrap_or_default())
            }
            other => format!("error: {label}: {other}"),
        })
    })?;
    report::scenario_csv_names(&scenario)
        .map_err(|e| Failure::input(format!("error: {label}: {e}")))?;
    if a.monte_carlo.is_some() && scenario.navigation().is_none() {
        return Err(Failure::input(format!(
            "error: --monte-carlo: {label} has no sensors, so every run would be the same; add a `sensors` section"
        )));
    }
    if let (Some(s), Some(n)) = (a.shard, a.monte_carlo)
        && s.count > n
    {
        return Err(Failure::input(format!(
            "error: --shard {s}: {} shards of {n} runs would leave some empty; use at most {n} shards",
            s.count
        )));
    }
    for w in scenario.warnings() {
        to_stderr(&format!("warning: {w}"));
    }
    let monte_carlo = a.monte_carlo.map(|n| report::MonteCarlo {
        count: n as usize,
        shard: a.shard,
    });
    let runs = monte_carlo.map_or(1, |m| m.runs().len()) as u64;
    // Ctrl-C is handled from here on: after the note below, too.
    let interrupt = Interrupt::install();
    let bytes = report::estimated_bytes(&scenario);
    if !a.quiet && bytes > COSTLY_BYTES && std::io::stderr().is_terminal() {
        to_stderr(&format!(
            "note: this run will write about {:.1} GB into {} (see report.per_satellite in missions/README.md to write less)",
            bytes as f64 / 1e9,
            a.out.display()
        ));
    }
    let progress = Progress::new(
        !a.quiet,
        runs,
        scenario.total_ticks() + 1,
        scenario.mission().sim.dt_s,
    );
    let watch = BatchWatch {
        progress: &progress,
        interrupt,
    };
    let out = a.out;
    let written = report::write_report(
        &report::Job {
            mission_file: &label,
            scenario: &scenario,
            out,
            monte_carlo,
            steps: u64::MAX,
            context: report::Context::Batch,
            clock: &clock,
        },
        &watch,
        &|text| progress.phase(text),
    )?;
    let total_s = written
        .summary
        .as_ref()
        .and_then(|s| s.wall_clock)
        .map_or(0.0, |w| w.total_s);
    progress.finish();
    let (files, simulated_s) = (written.files, written.simulated_s);
    let interruption = written.interruption.clone();
    let complete = interruption.is_none();

    let report_path = out.join("report.md");
    let worst = written
        .summaries
        .iter()
        .map(|s| s.final_pointing_error_arcsec)
        .fold(0.0, f64::max);
    let line = if let (Some(s), true) = (a.shard, complete) {
        format!(
            "{}: shard {s}, {runs} runs; shard file {}{} ({files} files, {:.2} s)\n",
            scenario.mission().name,
            out.join(crate::shard::FILE).display(),
            if written.summary.is_some() {
                format!(", run 0's report {}", report_path.display())
            } else {
                String::new()
            },
            clock.elapsed_s()
        )
    } else if complete {
        format!(
            "{}: {} s simulated, {} satellite(s), worst final pointing {:.3e} arcsec, {} warning(s); report {} ({files} files, {:.2} s)\n",
            scenario.mission().name,
            simulated_s,
            written.summaries.len(),
            worst,
            scenario.warnings().len(),
            report_path.display(),
            total_s
        )
    } else {
        format!(
            "{}: INTERRUPTED: {}; partial report {} ({files} files, marked incomplete)\n",
            scenario.mission().name,
            interruption.as_deref().unwrap_or_default(),
            report_path.display()
        )
    };
    if progress.is_shown() {
        let mut text = report::report(&scenario, &written.summaries, simulated_s);
        if let Some(mc) = written
            .summary
            .as_ref()
            .and_then(|s| s.monte_carlo.as_ref())
        {
            text.push_str(&monte_carlo_report(mc));
        }
        text.push('\n');
        text.push_str(&line);
        write_out(&text)?;
    } else {
        write_out(&line)?;
    }
    if complete {
        Ok(())
    } else {
        Err(Failure {
            code: 130,
            message: format!(
                "interrupted: {}; the files in {} are marked incomplete",
                interruption.as_deref().unwrap_or_default(),
                out.display()
            ),
        })
    }
}

fn monte_carlo_report(mc: &crate::report::MonteCarloSummary) -> String {
    use crate::report::summary::json_text;
    // As summary.json has them: a non-finite figure is null there, n/a here.
    let f = |v: Option<f64>| {
        v.filter(|x| x.is_finite())
            .map_or("n/a".to_string(), |x| format!("{x:.3}"))
    };
    let triple = |v: Option<&[f64]>| match v {
        Some(a) => a
            .iter()
            .map(|x| f(Some(*x)))
            .collect::<Vec<_>>()
            .join(" / "),
        None => "n/a".to_string(),
    };
    let requested = mc.runs_requested;
    let runs = if mc.runs == requested {
        format!("{} runs", mc.runs)
    } else {
        format!("{} of {requested} runs completed", mc.runs)
    };
    format!(
        "\nMonte Carlo: {runs}, seeds {} to {}\n  ANEES (attitude) {}, 95 % interval {}\n  RMS attitude error x / y / z [arcsec] {}\n  pointing from t = {} s, p50 / p95 / max [arcsec] {}\n",
        json_text(&mc.seeds[0]),
        json_text(&mc.seeds[1]),
        f(mc.anees_attitude),
        triple(mc.anees_95_interval.as_ref().map(|a| a.as_slice())),
        triple(mc.rms_attitude_error_arcsec.as_ref().map(|a| a.as_slice())),
        json_text(&mc.pointing_window_start_s),
        triple(
            mc.pointing_error_arcsec_p50_p95_max
                .as_ref()
                .map(|a| a.as_slice())
        ),
    )
}

/// Runs the command line and returns the process exit code.
pub fn run<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout with code 0; usage errors to stderr with code 2.
            let _ = e.print();
            return ExitCode::from(e.exit_code().clamp(0, 255) as u8);
        }
    };
    let result = match (&cli.command, &cli.mission) {
        (Some(Command::Plan { mission, json, at }), _) => plan_command(mission, *json, *at),
        (Some(Command::Merge { shards, out }), _) => {
            merge_command(shards, out.as_deref().unwrap_or(Path::new(DEFAULT_OUT)))
        }
        (None, mission) if cli.batch => batch_command(&BatchArgs {
            mission: mission.as_deref(),
            out: cli.out.as_deref().unwrap_or(Path::new(DEFAULT_OUT)),
            duration: cli.duration,
            seed: cli.seed,
            monte_carlo: cli.monte_carlo,
            shard: cli.shard,
            quiet: cli.quiet,
        }),
        (None, mission) => crate::tui::run(mission.as_deref()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            if !f.message.is_empty() {
                to_stderr(&f.message);
            }
            ExitCode::from(f.code)
        }
    }
}
