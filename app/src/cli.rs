//! The command line: `boresight plan MISSION [--json]` and
//! `boresight --batch MISSION --out DIR [--duration S] [--seed N] [--monte-carlo N]`.
//!
//! Exit codes: 0 success; 2 unusable input (a missing or malformed mission file, degenerate
//! geometry, an impossible setting, a run that diverges, a usage error); 1 any other failure
//! (for example, stdout closed or an output file that cannot be written).

use crate::batch;
use crate::mission::Mission;
use crate::monte_carlo;
use crate::plan_output;
use boresight_core::planner;
use boresight_core::sim::{Scenario, ScenarioError, Simulation};
use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

const ABOUT: &str = "Boresight: plan and simulate satellite formations that point one instrument at a common target.";

const LONG_ABOUT: &str = "\
Boresight: plan and simulate satellite formations that point one instrument at a common target.

Frames: positions are in the chief's LVLH frame (+y radial out, +z orbit normal, +x = y × z), in
metres. The instrument boresight is body +z. Quaternions are Shuster/JPL scalar-last
(q1, q2, q3, q4), LVLH → body, reported with q4 ≥ 0.

Mission files are RON; missions/README.md documents every field and its unit.

  boresight plan MISSION [--json]           commanded attitudes and slews
  boresight --batch MISSION --out DIR       closed-loop run: DIR/summary.json and
                                            DIR/timeseries_<satellite>.csv
  boresight --batch MISSION --monte-carlo N --out DIR
                                            N seeds in parallel, plus DIR/monte_carlo.csv

Exit codes: 0 success, 2 unusable input (bad file, degenerate geometry, bad usage), 1 any other
failure.";

/// Parsed command line.
#[derive(Debug, Parser)]
#[command(name = "boresight", version, about = ABOUT, long_about = LONG_ABOUT)]
#[command(arg_required_else_help = true, args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Run MISSION's closed-loop simulation headless and write DIR/summary.json and one
    /// DIR/timeseries_SATELLITE.csv per satellite (see --help for the columns).
    #[arg(long, requires = "out", requires = "mission", long_help = BATCH_HELP)]
    pub batch: bool,
    /// Mission file (RON), e.g. missions/kr0865904.ron.
    pub mission: Option<PathBuf>,
    /// Output directory for --batch; created if absent, files in it are replaced.
    #[arg(long, value_name = "DIR", requires = "batch")]
    pub out: Option<PathBuf>,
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
    #[arg(long, value_name = "N", requires = "batch", value_parser = clap::value_parser!(u32).range(1..))]
    pub monte_carlo: Option<u32>,
}

const BATCH_HELP: &str = "\
Run MISSION's closed-loop simulation headless (guidance, the patent's position and attitude laws,
the gyro, star trackers and multiplicative EKF if the mission has sensors, ideal actuators, RK4
dynamics) and write, into --out DIR:
  summary.json: {mission, mission_file, duration_s, seed, dt_s, control_dt_s, output_interval_s,
    maneuver_s, quaternion_convention, settle_pointing_arcsec, settle_position_m, sensing,
    estimation_window_start_s,
    satellites: [{name, final_pointing_error_arcsec, final_position_error_m, delta_v_m_s,
    settle_time_s (null if never), torque_saturated_s, final_q, q_cmd, timeseries,
    estimation (null without sensors): {rms_attitude_error_arcsec, mean_3sigma_arcsec,
    nees_mean, rms_bias_error_deg_per_h, rejected_measurements, accepted_measurements,
    window_epochs}}], warnings, monte_carlo (with --monte-carlo)}
  timeseries_<satellite>.csv: one row every sim.output_interval_s from t = 0, columns
    t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,q1,q2,q3,q4,wx_rad_s,wy_rad_s,wz_rad_s,
    pointing_error_arcsec,position_error_m,fx_cmd_n,fy_cmd_n,fz_cmd_n,tx_nm,ty_nm,tz_nm,
    est_err_x_arcsec,est_err_y_arcsec,est_err_z_arcsec,sigma_x_arcsec,sigma_y_arcsec,
    sigma_z_arcsec,bias_err_x_deg_h,bias_err_y_deg_h,bias_err_z_deg_h
    (true state in LVLH; q LVLH -> body, scalar last; w body rate relative to inertial, body
    axes; force demand in LVLH; applied torque in body axes; attitude estimation error and
    the filter's 1 sigma in body axes, gyro bias error; zero without sensors)
With --monte-carlo N, runs sim.seed .. sim.seed + N - 1 in parallel; run 0 writes the files
above, and summary.json gains monte_carlo: {runs, seeds, anees_attitude, anees_95_interval,
rms_attitude_error_arcsec, pointing_error_arcsec_p50_p95_max, pointing_window_start_s,
runs_file}; DIR/monte_carlo.csv has one row per run and satellite. Any run repeats alone
with --seed.
Each file is written whole or not at all. A short report goes to stdout, warnings (for example
gains that break the patent's eq 40) to stdout and stderr.";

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

By default a table is printed. With --json exactly one JSON object is printed on stdout:
  mission, quaternion_convention, centroid_m, normal, kappa_deg, rotation_axis, target_m,
  reference_satellite, formation_radius_m,
  satellites: [{name, position_m, position_after_m, gamma_deg, q_cmd, boresight_lvlh, slew_deg,
                slew_axis_body, attitude_q, range_to_target_m}]
Units: metres, degrees, unit vectors in LVLH (slew_axis_body in body axes; zero when no slew is
needed). Errors go to stderr; exit code 2 for unusable input, 1 for any other failure.")]
    Plan {
        /// Mission file (RON), e.g. missions/kr0865904.ron.
        mission: PathBuf,
        /// Print one JSON object on stdout instead of the table.
        #[arg(long)]
        json: bool,
    },
}

/// A failure with its exit code.
#[derive(Debug)]
pub struct Failure {
    /// Exit code: 2 for unusable input, 1 otherwise.
    pub code: u8,
    /// The message for stderr; empty for a silent failure.
    pub message: String,
}

impl Failure {
    fn input(message: String) -> Self {
        Failure { code: 2, message }
    }
    fn other(message: String) -> Self {
        Failure { code: 1, message }
    }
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

fn plan_command(path: &std::path::Path, json: bool) -> Result<(), Failure> {
    let mission = Mission::load(path).map_err(|e| Failure::input(format!("error: {e}")))?;
    let plan =
        planner::plan_any(&mission.satellite_specs(), &mission.target_h_m()).map_err(|e| {
            Failure::input(format!(
                "error: {}: degenerate geometry ({}): {e}",
                path.display(),
                e.case()
            ))
        })?;
    if json {
        let value = plan_output::to_json(&mission, &plan);
        let text = serde_json::to_string(&value)
            .map_err(|e| Failure::other(format!("error: cannot encode JSON: {e}")))?;
        write_out(&(text + "\n"))
    } else {
        write_out(&plan_output::to_table(
            &mission,
            &path.display().to_string(),
            &plan,
        ))
    }
}

fn batch_command(
    path: &Path,
    out: &Path,
    duration: Option<f64>,
    seed: Option<u64>,
    monte_carlo: Option<u32>,
) -> Result<(), Failure> {
    let mission = Mission::load(path).map_err(|e| Failure::input(format!("error: {e}")))?;
    let mut spec = mission.scenario_spec();
    if let Some(d) = duration {
        spec.sim.duration_s = d;
    }
    if let Some(s) = seed {
        spec.sim.seed = s;
    }
    let scenario = Scenario::new(spec).map_err(|e| {
        Failure::input(match e {
            ScenarioError::Field { field, message }
                if field == "sim.duration_s" && duration.is_some() =>
            {
                format!("error: --duration: {message}")
            }
            ScenarioError::Field { field, message } if duration.is_some() => format!(
                "error: {}: {field}: {message} (with --duration {})",
                path.display(),
                duration.unwrap_or_default()
            ),
            other => format!("error: {}: {other}", path.display()),
        })
    })?;
    let names: Vec<String> = scenario
        .spec()
        .satellites
        .iter()
        .map(|s| s.name.clone())
        .collect();
    let csv_files = batch::csv_names(&names)
        .map_err(|e| Failure::input(format!("error: {}: {e}", path.display())))?;
    for w in scenario.warnings() {
        eprintln!("warning: {w}");
    }
    let (record, runs) = match monte_carlo {
        None => (
            Simulation::new(&scenario)
                .run()
                .map_err(|e| Failure::input(format!("error: {}: {e}", path.display())))?,
            None,
        ),
        Some(n) => {
            if scenario.spec().sensors.is_none() {
                return Err(Failure::input(format!(
                    "error: --monte-carlo: {} has no sensors, so every run would be the same; add a `sensors` section",
                    path.display()
                )));
            }
            let (record, runs) = monte_carlo::run(scenario.spec(), n as usize)
                .map_err(|e| Failure::input(format!("error: {}: {e}", path.display())))?;
            (record, Some(runs))
        }
    };
    std::fs::create_dir_all(out).map_err(|e| {
        Failure::other(format!(
            "error: cannot create the output directory {}: {e}",
            out.display()
        ))
    })?;
    let mut written = Vec::new();
    let mut write = |name: &str, bytes: &[u8]| -> Result<(), Failure> {
        let p = out.join(name);
        batch::write_atomic(&p, bytes)
            .map_err(|e| Failure::other(format!("error: cannot write {}: {e}", p.display())))?;
        written.push(p);
        Ok(())
    };
    for ((series, thrusts), file) in record.series.iter().zip(&record.thrusts).zip(&csv_files) {
        write(file, batch::csv(series, thrusts).as_bytes())?;
    }
    let mut summary = batch::summary_json(path, &scenario, &record, &csv_files);
    if let Some(runs) = &runs {
        write("monte_carlo.csv", monte_carlo::csv(runs).as_bytes())?;
        summary["monte_carlo"] = monte_carlo::summary_json(scenario.spec(), runs);
    }
    let text = serde_json::to_string_pretty(&summary)
        .map_err(|e| Failure::other(format!("error: cannot encode JSON: {e}")))?;
    write("summary.json", (text + "\n").as_bytes())?;
    let mut report = batch::report(&scenario, &record, &written);
    if let Some(mc) = summary.get("monte_carlo") {
        report.push_str(&monte_carlo_report(mc));
    }
    write_out(&report)
}

fn monte_carlo_report(mc: &serde_json::Value) -> String {
    let f = |v: &serde_json::Value| v.as_f64().map_or("n/a".to_string(), |x| format!("{x:.3}"));
    let triple = |v: &serde_json::Value| match v.as_array() {
        Some(a) => a.iter().map(f).collect::<Vec<_>>().join(" / "),
        None => "n/a".to_string(),
    };
    format!(
        "\nMonte Carlo: {} runs, seeds {} to {}\n  ANEES (attitude) {}, 95 % interval {}\n  RMS attitude error x / y / z [arcsec] {}\n  pointing from t = {} s, p50 / p95 / max [arcsec] {}\n",
        mc["runs"],
        mc["seeds"][0],
        mc["seeds"][1],
        f(&mc["anees_attitude"]),
        triple(&mc["anees_95_interval"]),
        triple(&mc["rms_attitude_error_arcsec"]),
        mc["pointing_window_start_s"],
        triple(&mc["pointing_error_arcsec_p50_p95_max"]),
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
        (Some(Command::Plan { mission, json }), _) => plan_command(mission, *json),
        (None, Some(mission)) if cli.batch => batch_command(
            mission,
            cli.out.as_deref().unwrap_or(Path::new(".")),
            cli.duration,
            cli.seed,
            cli.monte_carlo,
        ),
        (None, Some(mission)) => Err(Failure::input(format!(
            "error: the interactive workbench is not part of this version; run\n  boresight --batch {0} --out DIR\nor\n  boresight plan {0}",
            mission.display()
        ))),
        (None, None) => Err(Failure::input(
            "error: nothing to do; see boresight --help".to_string(),
        )),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            if !f.message.is_empty() {
                eprintln!("{}", f.message);
            }
            ExitCode::from(f.code)
        }
    }
}
