//! The command line: `boresight plan MISSION [--json]`.
//!
//! Exit codes: 0 success; 2 unusable input (a missing or malformed mission file, degenerate
//! geometry, a usage error); 1 any other failure (for example, stdout closed).

use crate::mission::Mission;
use crate::plan_output;
use boresight_core::planner;
use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

const ABOUT: &str = "Boresight: plan and simulate satellite formations that point one instrument at a common target.";

const LONG_ABOUT: &str = "\
Boresight: plan and simulate satellite formations that point one instrument at a common target.

Frames: positions are in the chief's LVLH frame (+y radial out, +z orbit normal, +x = y × z), in
metres. The instrument boresight is body +z. Quaternions are Shuster/JPL scalar-last
(q1, q2, q3, q4), LVLH → body, reported with q4 ≥ 0.

Mission files are RON; missions/README.md documents every field and its unit.

Exit codes: 0 success, 2 unusable input (bad file, degenerate geometry, bad usage), 1 any other
failure.";

/// Parsed command line.
#[derive(Debug, Parser)]
#[command(name = "boresight", version, about = ABOUT, long_about = LONG_ABOUT)]
#[command(arg_required_else_help = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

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
    let plan = planner::plan(&mission.satellite_specs(), &mission.target_h_m()).map_err(|e| {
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
    let result = match &cli.command {
        Command::Plan { mission, json } => plan_command(mission, *json),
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
