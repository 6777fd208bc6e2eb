//! `DIR/timeseries_<name>.csv`, one per satellite: its file name and its text.
//!
//! **File names.** `<name>` is the satellite's name with every character other than ASCII
//! letters, digits, `-`, `_` and `.` replaced by `_` ([`file_stem`]); two satellites whose
//! names map to one file are refused ([`csv_names`]).
//!
//! **Text.** The header ([`super::columns::csv_header`]), then one row every `sim.output_interval_s`, the first
//! at t = 0, written as the run goes ([`write_row`]): the [`COLUMNS`] in order, then each
//! thruster's thrust. The columns' frames and
//! units are documented in [`super::columns`].
//!
//! **Limits.** Numbers are written in Rust's shortest round-trip form (`{:?}` of `f64`), so a
//! reader gets back every bit; a non-finite value is written as `NaN`, `inf` or `-inf`. Every
//! field is a number, so nothing is quoted.

use super::columns::{COLUMNS, Column};
use boresight_core::scenario::Scenario;
use boresight_core::sim::Sample;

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

/// Appends one row (without its newline): the [`COLUMNS`] of `sample`, the `target` columns
/// ([`super::columns::target_columns`]), then `thrusts_n`.
pub fn write_row(line: &mut String, sample: &Sample, target: &[Column], thrusts_n: &[f64]) {
    let values = COLUMNS.iter().chain(target).map(|c| (c.value)(sample));
    write_values(line, values.chain(thrusts_n.iter().copied()));
}

/// Appends `values`, comma-separated, each in its shortest round-trip form.
pub fn write_values(line: &mut String, values: impl Iterator<Item = f64>) {
    use std::fmt::Write as _;
    for (i, v) in values.enumerate() {
        if i > 0 {
            line.push(',');
        }
        // Writing to a String cannot fail.
        let _ = write!(line, "{v:?}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::columns::{Targets, csv_header};
    use boresight_core::target::TargetKind;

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
        let csv_header_fixed = csv_header(0, Targets::One(TargetKind::Lvlh));
        assert_eq!(csv_header_fixed.split(',').count(), 43);
        // The simulation issue's 22 columns first, then the estimation issue's 9, then the
        // allocation issue's 6, the wheels' 3 and one per thruster.
        assert!(csv_header_fixed.starts_with("t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,q1,q2,q3,q4,wx_rad_s,wy_rad_s,wz_rad_s,pointing_error_arcsec,position_error_m,fx_cmd_n,fy_cmd_n,fz_cmd_n,tx_nm,ty_nm,tz_nm,est_err_x_arcsec,"));
        // Then the moving-targets issue's target columns, by kind.
        assert!(csv_header_fixed.ends_with(
            ",bias_err_z_deg_h,fbx_cmd_n,fby_cmd_n,fbz_cmd_n,tbx_cmd_nm,tby_cmd_nm,tbz_cmd_nm,hwx_nms,hwy_nms,hwz_nms,target_x_m,target_y_m,target_z_m"
        ));
        assert!(
            csv_header(0, Targets::One(TargetKind::Ground))
                .ends_with(",hwz_nms,target_x_m,target_y_m,target_z_m,target_elevation_deg")
        );
        assert!(
            csv_header(0, Targets::One(TargetKind::Celestial))
                .ends_with(",hwz_nms,target_dir_x,target_dir_y,target_dir_z")
        );
        assert_eq!(
            csv_header(3, Targets::One(TargetKind::Lvlh)),
            format!("{csv_header_fixed},thr_0_n,thr_1_n,thr_2_n")
        );
        let mut line = String::new();
        write_values(&mut line, [1.5, -0.0, f64::NAN, 1e-300].into_iter());
        assert_eq!(line, "1.5,-0.0,NaN,1e-300");
    }
}
