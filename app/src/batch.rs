//! `boresight --batch MISSION --out DIR`: run the closed loop headless and write the reports.
//!
//! **Files** (each written to a temporary file in DIR, synced, then renamed over the target, so
//! a reader never sees half a file):
//! * `DIR/summary.json`: one JSON object, see [`summary_json`].
//! * `DIR/timeseries_<name>.csv` per satellite: the header [`CSV_HEADER`] and one row every
//!   `sim.output_interval_s`, the first at t = 0. `<name>` is the satellite's name with every
//!   character other than ASCII letters, digits, `-`, `_` and `.` replaced by `_`.
//!
//! **CSV columns.** Positions \[m\] and velocities [m/s] are the true state in LVLH. `q1..q4` is
//! the true attitude LVLH → body, Shuster scalar last, `q4 ≥ 0` (compare with the planner's
//! `q_cmd`). `wx..wz` is the true body rate relative to inertial space, body axes [rad/s].
//! `pointing_error_arcsec` is the angle between the true boresight (body +z) and the line of
//! sight from the true position to the target. `position_error_m` is the distance from
//! guidance's desired position at that instant. `fx..fz_cmd_n` is the force demand m·U in LVLH
//! \[N\]; `tx..tz_nm` the applied torque in body axes [N·m]. `est_err_*_arcsec` is the attitude
//! estimation error δθ in body axes (true = δq(δθ) ⊗ estimate), `sigma_*_arcsec` the filter's
//! 1σ per body axis and `bias_err_*_deg_h` the gyro bias error `b − b̂`, all at the filter's
//! last epoch at or before the row's time; they are zero for a mission without sensors.
//! `fbx..fbz_cmd_n` and `tbx..tbz_cmd_nm` are the demand the thrust allocator received, in body
//! axes (the force through the estimated attitude when estimation is on; the torque zero when
//! wheels hold the attitude), and `thr_0_n … thr_{m−1}_n` the thrust of each of the satellite's
//! `m` thrusters in layout order, all as held at the row's time.
//! Numbers are written in Rust's shortest round-trip form, so a reader gets back every bit.

use boresight_core::allocation::{AllocationStats, AllocationWeights, Thruster};
use boresight_core::navigation::EstimationSummary;
use boresight_core::scenario::{Satellite, Scenario};
use boresight_core::sim::{Sample, SatelliteSummary, SimRecord, ThrustSeries};
use boresight_core::units::ARCSEC_PER_RAD;
use serde_json::{Value, json};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The default output directory of a report (`--out`, and the workbench's export).
pub const DEFAULT_OUT: &str = "boresight-report";

/// The CSV header's fixed columns, exactly as the issues fix them; [`csv_header`] appends one
/// `thr_<j>_n` per thruster.
pub const CSV_HEADER: &str = "t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,q1,q2,q3,q4,wx_rad_s,wy_rad_s,wz_rad_s,pointing_error_arcsec,position_error_m,fx_cmd_n,fy_cmd_n,fz_cmd_n,tx_nm,ty_nm,tz_nm,est_err_x_arcsec,est_err_y_arcsec,est_err_z_arcsec,sigma_x_arcsec,sigma_y_arcsec,sigma_z_arcsec,bias_err_x_deg_h,bias_err_y_deg_h,bias_err_z_deg_h,fbx_cmd_n,fby_cmd_n,fbz_cmd_n,tbx_cmd_nm,tby_cmd_nm,tbz_cmd_nm";

/// The header of a satellite with `thrusters` thrusters.
pub fn csv_header(thrusters: usize) -> String {
    let mut h = String::from(CSV_HEADER);
    for j in 0..thrusters {
        h.push_str(&format!(",thr_{j}_n"));
    }
    h
}

/// Degrees per hour in one rad/s.
pub(crate) const DEG_H_PER_RAD_S: f64 = 180.0 / std::f64::consts::PI * 3600.0;

/// The file-name stem for a satellite name (see the module docs).
pub fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// `timeseries_<stem>.csv` for every satellite, or an error naming two satellites whose names
/// map to the same file.
pub fn csv_names(names: &[String]) -> Result<Vec<String>, String> {
    let files: Vec<String> = names
        .iter()
        .map(|n| format!("timeseries_{}.csv", file_stem(n)))
        .collect();
    for (i, f) in files.iter().enumerate() {
        if let Some(j) = files[..i].iter().position(|g| g == f) {
            return Err(format!(
                "satellites \"{}\" and \"{}\" would both be written to {f}; rename one of them",
                names[j], names[i]
            ));
        }
    }
    Ok(files)
}

/// [`csv_names`] for a scenario's satellites.
pub fn scenario_csv_names(scenario: &Scenario) -> Result<Vec<String>, String> {
    let names: Vec<String> = scenario
        .mission()
        .satellites
        .iter()
        .map(|s| s.name.clone())
        .collect();
    csv_names(&names)
}

/// The CSV text of one satellite's series and thrusts.
pub fn csv(series: &[Sample], thrusts: &ThrustSeries) -> String {
    use std::fmt::Write as _;
    let columns = 37 + thrusts.thrusters;
    let mut out = String::with_capacity(CSV_HEADER.len() + 1 + series.len() * columns * 24);
    out.push_str(&csv_header(thrusts.thrusters));
    out.push('\n');
    for (k, s) in series.iter().enumerate() {
        let q = s.q_bh.to_array();
        let err = s.est_err_b_rad * ARCSEC_PER_RAD;
        let sigma = s.sigma_b_rad * ARCSEC_PER_RAD;
        let bias = s.bias_err_b_rad_s * DEG_H_PER_RAD_S;
        let values = [
            s.t_s,
            s.r_h_m.x,
            s.r_h_m.y,
            s.r_h_m.z,
            s.v_h_m_s.x,
            s.v_h_m_s.y,
            s.v_h_m_s.z,
            q[0],
            q[1],
            q[2],
            q[3],
            s.omega_bn_b.x,
            s.omega_bn_b.y,
            s.omega_bn_b.z,
            s.pointing_error_arcsec,
            s.position_error_m,
            s.force_cmd_h_n.x,
            s.force_cmd_h_n.y,
            s.force_cmd_h_n.z,
            s.torque_b_nm.x,
            s.torque_b_nm.y,
            s.torque_b_nm.z,
            err.x,
            err.y,
            err.z,
            sigma.x,
            sigma.y,
            sigma.z,
            bias.x,
            bias.y,
            bias.z,
            s.force_cmd_b_n.x,
            s.force_cmd_b_n.y,
            s.force_cmd_b_n.z,
            s.torque_cmd_b_nm.x,
            s.torque_cmd_b_nm.y,
            s.torque_cmd_b_nm.z,
        ];
        for (i, v) in values.iter().chain(thrusts.sample(k)).enumerate() {
            if i > 0 {
                out.push(',');
            }
            // Writing to a String cannot fail.
            let _ = write!(out, "{v:?}");
        }
        out.push('\n');
    }
    out
}

fn satellite_json(
    s: &SatelliteSummary,
    setup: &Satellite,
    thrusters: &[Thruster],
    q_cmd: [f64; 4],
    file: &str,
) -> Value {
    json!({
        "name": s.name,
        "final_pointing_error_arcsec": s.final_pointing_error_arcsec,
        "final_position_error_m": s.final_position_error_m,
        "delta_v_m_s": s.delta_v_m_s,
        "settle_time_s": s.settle_time_s,
        "torque_saturated_s": s.torque_saturated_s,
        "final_q": s.final_q_bh.to_array(),
        "q_cmd": q_cmd,
        "timeseries": file,
        "estimation": s.estimation.as_ref().map(estimation_json),
        "allocation": allocation_json(&s.allocation, s.propellant_kg),
        "thrusters": thrusters.iter().map(thruster_json).collect::<Vec<_>>(),
        "isp_s": setup.isp_s,
    })
}

/// The `allocation` object of one satellite.
fn allocation_json(a: &AllocationStats, propellant_kg: f64) -> Value {
    json!({
        "solves": a.solves,
        "clarabel_solves": a.clarabel_solves,
        "saturated": a.saturated,
        "failures": a.failures,
        "max_force_residual_n_when_attainable": a.max_force_residual_n_when_attainable,
        "propellant_kg": propellant_kg,
        "fast_path_solves": a.fast_path_solves,
        "polished_clarabel_solves": a.polished,
        "clarabel_rebuilds": a.clarabel_rebuilds,
    })
}

fn thruster_json(t: &Thruster) -> Value {
    json!({
        "direction_body": <[f64; 3]>::from(t.direction_b),
        "position_body_m": <[f64; 3]>::from(t.position_b_m),
        "max_thrust_n": t.max_thrust_n,
    })
}

/// The weights actually used.
fn weights_json(w: &AllocationWeights) -> Value {
    json!({
        "force": w.force_weight,
        "torque": w.torque_weight,
        "fuel": w.fuel_weight,
        "regularization": w.regularization,
    })
}

/// The `estimation` object of one satellite (arcsec and deg/h; the window statistics are null
/// when the window holds no filter epoch).
fn estimation_json(e: &EstimationSummary) -> Value {
    let w = e.window.as_ref();
    let arcsec = |v: nalgebra::Vector3<f64>| <[f64; 3]>::from(v * ARCSEC_PER_RAD);
    json!({
        "rms_attitude_error_arcsec": w.map(|w| arcsec(w.rms_attitude_error_rad)),
        "mean_3sigma_arcsec": w.map(|w| arcsec(w.mean_3sigma_rad)),
        "nees_mean": w.map(|w| w.nees_mean),
        "rms_bias_error_deg_per_h": w.map(|w| <[f64; 3]>::from(w.rms_bias_error_rad_s * DEG_H_PER_RAD_S)),
        "rejected_measurements": e.rejected_measurements,
        "accepted_measurements": e.accepted_measurements,
        "window_epochs": w.map_or(0, |w| w.epochs),
    })
}

/// The `summary.json` object:
///
/// `{"mission", "mission_file", "duration_s", "seed", "dt_s", "control_dt_s",
/// "output_interval_s", "maneuver_s", "quaternion_convention", "settle_pointing_arcsec",
/// "settle_position_m", "sensing", "estimation_window_start_s", "satellites": [{"name",
/// "final_pointing_error_arcsec", "final_position_error_m", "delta_v_m_s", "settle_time_s"
/// (null if it never settled), "torque_saturated_s", "final_q", "q_cmd", "timeseries",
/// "estimation" (null without sensors): {"rms_attitude_error_arcsec", "mean_3sigma_arcsec",
/// "nees_mean", "rms_bias_error_deg_per_h", "rejected_measurements", "accepted_measurements",
/// "window_epochs"}, "allocation": {"solves", "clarabel_solves", "saturated", "failures",
/// "max_force_residual_n_when_attainable", "propellant_kg", "fast_path_solves",
/// "polished_clarabel_solves", "clarabel_rebuilds"}, "thrusters": [{"direction_body", "position_body_m",
/// "max_thrust_n"}], "isp_s", "allocation_weights": {"force", "torque", "fuel",
/// "regularization"}}], "attitude_actuator", "warnings": [...]}`; `--monte-carlo` adds
/// `"monte_carlo"`
/// ([`crate::monte_carlo::summary_json`]). [`render`] adds `"complete"` and `"simulated_s"`,
/// and the command line adds `"wall_clock"` last, the only fields that change between two runs
/// of one mission and seed.
pub fn summary_json(
    mission_file: &str,
    scenario: &Scenario,
    record: &SimRecord,
    csv_files: &[String],
) -> Value {
    let spec = scenario.mission();
    let satellites: Vec<Value> = record
        .summaries
        .iter()
        .zip(&spec.satellites)
        .zip(&scenario.plan().satellites)
        .zip(csv_files)
        .enumerate()
        .map(|(i, (((s, setup), p), f))| {
            let mut v = satellite_json(s, setup, scenario.thrusters(i), p.q_bh_cmd.to_array(), f);
            // The same weights on every satellite, repeated so each entry stands alone.
            v["allocation_weights"] = weights_json(&spec.allocation);
            v
        })
        .collect();
    json!({
        "mission": spec.name,
        "mission_file": mission_file,
        "duration_s": spec.sim.duration_s,
        "seed": spec.sim.seed,
        "dt_s": spec.sim.dt_s,
        "control_dt_s": spec.sim.control_dt_s,
        "output_interval_s": spec.sim.output_interval_s,
        "maneuver_s": spec.maneuver_s,
        "quaternion_convention": crate::plan_output::QUATERNION_CONVENTION,
        "settle_pointing_arcsec": spec.sim.settle_pointing_arcsec,
        "settle_position_m": spec.sim.settle_position_m,
        "sensing": format!("{:?}", spec.sensing_mode()),
        "estimation_window_start_s": spec.sim.estimation_window_start_s,
        "attitude_actuator": format!("{:?}", spec.control.attitude_actuator),
        "satellites": satellites,
        "warnings": scenario.warnings(),
    })
}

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
/// object (written last, once the caller adds its `wall_clock`).
pub struct Rendered {
    /// (file name, bytes): the CSV files, monte_carlo.csv, the PNG plots, report.md.
    pub files: Vec<(String, Vec<u8>)>,
    /// summary.json's object without `wall_clock`.
    pub summary: Value,
}

/// Renders a run's report: the CSV time series, the summary object, the Monte Carlo table
/// and bands, the plots ([`crate::plots::figures`]) and report.md. No I/O; deterministic for
/// a given run.
pub fn render(r: &RunResult) -> Result<Rendered, crate::plots::PlotError> {
    let (scenario, record) = (r.scenario, r.record);
    let mut files = Vec::new();
    let mut data_files = Vec::new();
    for ((series, thrusts), file) in record.series.iter().zip(&record.thrusts).zip(r.csv_files) {
        files.push((file.clone(), csv(series, thrusts).into_bytes()));
        data_files.push(file.clone());
    }
    let mut summary = summary_json(r.mission_file, scenario, record, r.csv_files);
    summary["complete"] = r.interruption.is_none().into();
    summary["simulated_s"] = r.simulated_s.into();
    let bands = match r.monte_carlo {
        Some((runs, requested)) => {
            files.push((
                "monte_carlo.csv".to_string(),
                crate::monte_carlo::csv(runs).into_bytes(),
            ));
            data_files.push("monte_carlo.csv".to_string());
            summary["monte_carlo"] = crate::monte_carlo::summary_json(scenario.mission(), runs);
            summary["monte_carlo"]["runs_requested"] = requested.into();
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
    let md = crate::report::markdown(&crate::report::ReportInput {
        mission_file: r.mission_file,
        scenario,
        record,
        interruption: r.interruption,
        simulated_s: r.simulated_s,
        figures: &figures,
        data_files: &data_files,
        monte_carlo: summary.get("monte_carlo"),
    });
    files.extend(figures.into_iter().map(|f| (f.file, f.png)));
    files.push(("report.md".to_string(), md.into_bytes()));
    Ok(Rendered { files, summary })
}

/// Writes `bytes` to `path` atomically: a temporary file in the same directory, synced, then
/// renamed over `path`. On failure the temporary file is removed and `path` is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp: PathBuf = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Renders `r` and writes every file into `out` (created if absent), each atomically, and
/// summary.json last, with the `wall_clock` object that `wall_clock` gives once the other files
/// are written. Returns the summary and the number of files written; an error names the path.
pub fn write_report(
    out: &Path,
    r: &RunResult,
    wall_clock: impl FnOnce() -> Value,
) -> Result<(Value, usize), String> {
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
    summary["wall_clock"] = wall_clock();
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| format!("cannot encode JSON: {e}"))?;
    write("summary.json", (text + "\n").as_bytes())?;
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
    fn names_map_to_safe_unique_files() {
        assert_eq!(file_stem("Sat A/1"), "Sat_A_1");
        assert_eq!(file_stem("é-1.x"), "_-1.x");
        let names = ["A".to_string(), "B b".to_string()];
        assert_eq!(
            csv_names(&names).unwrap(),
            ["timeseries_A.csv", "timeseries_B_b.csv"]
        );
        let clash = ["a/b".to_string(), "a_b".to_string()];
        let e = csv_names(&clash).unwrap_err();
        assert!(e.contains("\"a/b\"") && e.contains("\"a_b\""), "{e}");
    }

    #[test]
    fn header_has_the_issue_columns() {
        assert_eq!(CSV_HEADER.split(',').count(), 37);
        // The simulation issue's 22 columns first, then the estimation issue's 9, then the
        // allocation issue's 6 and one per thruster.
        assert!(CSV_HEADER.starts_with("t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,q1,q2,q3,q4,wx_rad_s,wy_rad_s,wz_rad_s,pointing_error_arcsec,position_error_m,fx_cmd_n,fy_cmd_n,fz_cmd_n,tx_nm,ty_nm,tz_nm,est_err_x_arcsec,"));
        assert!(CSV_HEADER.ends_with(
            ",bias_err_z_deg_h,fbx_cmd_n,fby_cmd_n,fbz_cmd_n,tbx_cmd_nm,tby_cmd_nm,tbz_cmd_nm"
        ));
        assert_eq!(
            csv_header(3),
            format!("{CSV_HEADER},thr_0_n,thr_1_n,thr_2_n")
        );
        let empty = ThrustSeries {
            thrusters: 2,
            values_n: Vec::new(),
        };
        assert_eq!(csv(&[], &empty), format!("{CSV_HEADER},thr_0_n,thr_1_n\n"));
    }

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
        // A directory in the way: an error, nothing left behind.
        assert!(write_atomic(&dir, b"x").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
