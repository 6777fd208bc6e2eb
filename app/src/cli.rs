//! The command line: `boresight plan MISSION [--json]` and
//! `boresight --batch MISSION --out DIR [--duration S] [--seed N]`.
//!
//! Exit codes: 0 success; 2 unusable input (a missing or malformed mission file, degenerate
//! geometry, an impossible setting, a run that diverges, a usage error); 1 any other failure
//! (for example, stdout closed or an output file that cannot be written).

use crate::batch;
use crate::mission::Mission;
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
}

const BATCH_HELP: &str = "\
Run MISSION's closed-loop simulation headless (guidance, the patent's position and attitude laws,
ideal sensors and actuators, RK4 dynamics) and write, into --out DIR:
  summary.json: {mission, mission_file, duration_s, seed, dt_s, control_dt_s, output_interval_s,
    maneuver_s, quaternion_convention, settle_pointing_arcsec, settle_position_m,
    satellites: [{name, final_pointing_error_arcsec, final_position_error_m, delta_v_m_s,
    settle_time_s (null if never), torque_saturated_s, final_q, q_cmd, timeseries}], warnings}
  timeseries_<satellite>.csv: one row every sim.output_interval_s from t = 0, columns
    t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,q1,q2,q3,q4,wx_rad_s,wy_rad_s,wz_rad_s,
    pointing_error_arcsec,position_error_m,fx_cmd_n,fy_cmd_n,fz_cmd_n,tx_nm,ty_nm,tz_nm
    (true state in LVLH; q LVLH -> body, scalar last; w body rate relative to inertial, body
    axes; force demand in LVLH; applied torque in body axes)
Each file is written whole or not at all. A short report goes to stdout, warnings (for example
gains that break the patent's eq 40) to stdout and stderr.";

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Plan the formation: the virtual structure, and each satellite's commanded attitude
    /// quaternion and slew (patent KR 10-0865904, claims 1-4, for N >= 3 satellites).
    #[command(long_about = "\
Plan the formation: the virtual structure, and each satellite's commanded attitude quaternion and
slew (patent KR 10-0865904, claims 1-4, generalised to N >= 3 satellites).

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
    let record = Simulation::new(&scenario)
        .run()
        .map_err(|e| Failure::input(format!("error: {}: {e}", path.display())))?;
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
    for (series, file) in record.series.iter().zip(&csv_files) {
        write(file, batch::csv(series).as_bytes())?;
    }
    let summary = batch::summary_json(path, &scenario, &record, &csv_files);
    let text = serde_json::to_string_pretty(&summary)
        .map_err(|e| Failure::other(format!("error: cannot encode JSON: {e}")))?;
    write("summary.json", (text + "\n").as_bytes())?;
    write_out(&batch::report(&scenario, &record, &written))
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
