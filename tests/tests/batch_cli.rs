//! End-to-end: `boresight --batch` on every mission in `missions/`, its files, its overrides
//! and its errors.
//!
//! Truth: the CSV header and JSON fields are the interface, verbatim. The final
//! attitude is compared with `boresight plan --json` (the planner, a separate code path from
//! the simulation), and the final boresight with the line of sight recomputed here from the CSV.

mod common;

use common::{BAD, batch, boresight, missions, read_json, stderr};
use serde_json::Value;
use std::path::Path;

/// The fixed columns; `thr_0_n … thr_{m−1}_n` follow, one per thruster.
const HEADER: &str = "t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,q1,q2,q3,q4,wx_rad_s,wy_rad_s,wz_rad_s,pointing_error_arcsec,position_error_m,fx_cmd_n,fy_cmd_n,fz_cmd_n,tx_nm,ty_nm,tz_nm,est_err_x_arcsec,est_err_y_arcsec,est_err_z_arcsec,sigma_x_arcsec,sigma_y_arcsec,sigma_z_arcsec,bias_err_x_deg_h,bias_err_y_deg_h,bias_err_z_deg_h,fbx_cmd_n,fby_cmd_n,fbz_cmd_n,tbx_cmd_nm,tby_cmd_nm,tbz_cmd_nm,hwx_nms,hwy_nms,hwz_nms";

/// The rows of a CSV file as numbers, after checking the header.
fn rows(path: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let thrusters = header.matches(",thr_").count();
    // The target's columns by its kind: a star's direction, a site's position and elevation,
    // or a point fixed in LVLH.
    let target = if header.contains(",target_index,") {
        ",target_index,target_x,target_y,target_z"
    } else if header.contains(",target_dir_x,") {
        ",target_dir_x,target_dir_y,target_dir_z"
    } else if header.contains(",target_elevation_deg") {
        ",target_x_m,target_y_m,target_z_m,target_elevation_deg"
    } else {
        ",target_x_m,target_y_m,target_z_m"
    };
    let expected: String = (0..thrusters).fold(HEADER.to_string() + target, |h, j| {
        h + &format!(",thr_{j}_n")
    });
    assert_eq!(header, expected, "{}", path.display());
    lines
        .map(|l| {
            let r: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            assert_eq!(r.len(), 40 + target.matches(',').count() + thrusters);
            assert!(r.iter().all(|v| v.is_finite()), "{l}");
            r
        })
        .collect()
}

#[test]
fn every_mission_runs_headless_and_writes_its_files() {
    for mission in missions() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("new/nested");
        let m = mission.to_str().unwrap();
        let o = batch(m, &out, &[]);
        assert_eq!(o.status.code(), Some(0), "{m}: {}", stderr(&o));
        let summary = read_json(&out.join("summary.json"));
        for key in ["mission", "duration_s", "seed", "satellites", "warnings"] {
            assert!(summary.get(key).is_some(), "{m}: summary lacks {key}");
        }
        let duration = summary["duration_s"].as_f64().unwrap();
        let interval = summary["output_interval_s"].as_f64().unwrap();
        let loaded = boresight::mission::load(&mission).unwrap();
        let sats = summary["satellites"].as_array().unwrap();
        assert_eq!(sats.len(), loaded.satellites.len());
        for (s, sat) in sats.iter().zip(&loaded.satellites) {
            assert_eq!(s["name"], sat.name.as_str());
            for key in [
                "final_pointing_error_arcsec",
                "final_position_error_m",
                "delta_v_m_s",
            ] {
                assert!(s[key].as_f64().unwrap().is_finite(), "{m}: {key}");
            }
            assert!(s.get("settle_time_s").is_some());
            let Some(file) = s["timeseries"].as_str() else {
                // Only a formation of more than 12 leaves satellites without their own file.
                assert!(sats.len() > 12, "{m}: {} has no time series", sat.name);
                continue;
            };
            let csv = out.join(file);
            assert_eq!(
                csv.file_name().unwrap().to_str().unwrap(),
                format!("timeseries_{}.csv", sat.name)
            );
            let r = rows(&csv);
            assert_eq!(r.len(), (duration / interval).floor() as usize + 1, "{m}");
            assert_eq!(r[0][0], 0.0);
            for (k, row) in r.iter().enumerate() {
                assert_eq!(row[0], k as f64 * interval);
                let q_norm = (row[7..11].iter().map(|q| q * q).sum::<f64>()).sqrt();
                assert!((q_norm - 1.0).abs() < 1e-12 && row[10] >= 0.0);
            }
        }
        let with_files = sats.iter().filter(|s| s["timeseries"].is_string()).count();
        assert_eq!(
            with_files,
            if sats.len() > 12 { 3 } else { sats.len() },
            "{m}"
        );
        // Not a terminal: one line, naming the report.
        let report = String::from_utf8(o.stdout).unwrap();
        assert_eq!(report.lines().count(), 1, "{report}");
        assert!(report.contains("report.md"), "{report}");
    }
}

#[test]
fn the_patent_mission_file_is_the_library_example() {
    let m = boresight::mission::load(&common::root().join("missions/kr0865904.ron")).unwrap();
    assert_eq!(m, boresight_core::scenario::Mission::patent_example());
}

#[test]
fn the_patent_mission_ends_on_the_planned_attitudes() {
    let dir = tempfile::tempdir().unwrap();
    let o = batch("missions/kr0865904.ron", dir.path(), &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let plan: Value =
        serde_json::from_slice(&boresight(&["plan", "missions/kr0865904.ron", "--json"]).stdout)
            .unwrap();
    let target = [100.0, -100.0, 100.0];
    let summary = read_json(&dir.path().join("summary.json"));
    assert_eq!(summary["warnings"].as_array().unwrap().len(), 0);
    for (s, p) in summary["satellites"]
        .as_array()
        .unwrap()
        .iter()
        .zip(plan["satellites"].as_array().unwrap())
    {
        assert!(s["final_pointing_error_arcsec"].as_f64().unwrap() < 1.0);
        assert!(s["final_position_error_m"].as_f64().unwrap() < 1e-3);
        let r = rows(
            &dir.path()
                .join(format!("timeseries_{}.csv", s["name"].as_str().unwrap())),
        );
        let last = r.last().unwrap();
        // The true attitude (CSV) against the planner's q_cmd: |q · q_cmd| = cos(angle/2).
        let q_cmd: Vec<f64> = p["q_cmd"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let dot: f64 = (0..4).map(|i| last[7 + i] * q_cmd[i]).sum();
        let angle_arcsec = 2.0 * dot.abs().min(1.0).acos().to_degrees() * 3600.0;
        assert!(angle_arcsec < 1.0, "{angle_arcsec}");
        // The pointing column against the geometry recomputed from the CSV: boresight = third
        // row of A(q).
        let [q1, q2, q3, q4] = [last[7], last[8], last[9], last[10]];
        let bore = [
            2.0 * (q1 * q3 + q2 * q4),
            2.0 * (q2 * q3 - q1 * q4),
            q4 * q4 - q1 * q1 - q2 * q2 + q3 * q3,
        ];
        let los: Vec<f64> = (0..3).map(|i| target[i] - last[1 + i]).collect();
        let n = los.iter().map(|x| x * x).sum::<f64>().sqrt();
        let cos: f64 = (0..3).map(|i| bore[i] * los[i] / n).sum();
        assert!(cos > (1.0f64 / 3600.0).to_radians().cos());
        let after = p["position_after_m"].as_array().unwrap();
        for i in 0..3 {
            assert!((last[1 + i] - after[i].as_f64().unwrap()).abs() < 1e-3);
        }
    }
}

#[test]
fn duration_and_seed_overrides_apply() {
    let dir = tempfile::tempdir().unwrap();
    let o = batch(
        "missions/kr0865904.ron",
        dir.path(),
        &["--duration", "95", "--seed", "12345"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary = read_json(&dir.path().join("summary.json"));
    assert_eq!(summary["duration_s"], 95.0);
    assert_eq!(summary["seed"], 12345);
    // 95 s at 10 s: rows at 0, 10, …, 90.
    assert_eq!(rows(&dir.path().join("timeseries_B.csv")).len(), 10);
    // The run ends before the manoeuvre does: said plainly.
    let warnings = summary["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().contains("manoeuvre"))
    );
    let zero = batch("missions/kr0865904.ron", dir.path(), &["--duration", "0"]);
    assert_eq!(zero.status.code(), Some(0));
    assert_eq!(rows(&dir.path().join("timeseries_C.csv")).len(), 1);
}

#[test]
fn bad_overrides_exit_2_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (value, fragment) in [
        ("0.3", "whole number of steps"),
        ("-5", "at least zero"),
        ("nan", "at least zero"),
        ("inf", "at least zero"),
    ] {
        let o = batch("missions/kr0865904.ron", dir.path(), &["--duration", value]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{value}: {err}");
        assert!(err.starts_with("error: --duration: "), "{value}: {err}");
        assert!(err.contains(fragment), "{value}: {err}");
    }
    let o = batch("missions/kr0865904.ron", dir.path(), &["--seed", "-1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        std::fs::read_dir(dir.path()).unwrap().next().is_none(),
        "nothing written"
    );
}

#[test]
fn bad_missions_exit_2_in_batch_too() {
    let dir = tempfile::tempdir().unwrap();
    for (file, fragments) in BAD {
        let path = format!("tests/fixtures/bad/{file}");
        let o = batch(&path, &dir.path().join(file), &[]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{file}: {err}");
        assert!(
            err.starts_with("error: ") && !err.contains("panicked"),
            "{file}: {err}"
        );
        for f in *fragments {
            assert!(err.contains(f), "{file}: stderr lacks {f:?}:\n{err}");
        }
        assert!(
            !dir.path().join(file).exists(),
            "{file}: no output directory"
        );
    }
}

#[test]
fn usage_errors() {
    // --out, --quiet and the run overrides need --batch (which itself needs neither a mission
    // nor --out: see report_cli.rs); --monte-carlo needs at least one run.
    for args in [
        vec!["missions/kr0865904.ron", "--out", "/tmp/x"],
        vec!["missions/kr0865904.ron", "--quiet"],
        vec!["missions/kr0865904.ron", "--seed", "3"],
        vec!["--batch", "--monte-carlo", "0"],
    ] {
        let o = boresight(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("required")
                || stderr(&o).contains("--batch")
                || stderr(&o).contains("--monte-carlo"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    // Without --batch a mission opens the workbench, which needs a terminal: without one
    // (as here) it says so and points at the headless commands.
    for args in [vec!["missions/kr0865904.ron"], vec![]] {
        let o = boresight(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains("needs a terminal"), "{}", stderr(&o));
        assert!(stderr(&o).contains("boresight --batch [MISSION] --out DIR"));
    }
    // A bad mission file is reported before the terminal is touched.
    let o = boresight(&["tests/fixtures/bad/does_not_exist.ron"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("cannot read the mission file"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn an_unwritable_output_is_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a_file");
    std::fs::write(&file, "not a directory").unwrap();
    let o = batch("missions/kr0865904.ron", &file, &["--duration", "10"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("output directory"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a directory");
}

#[test]
fn eq40_violation_warns_and_runs() {
    let dir = tempfile::tempdir().unwrap();
    let mission = dir.path().join("eq40.ron");
    let text = std::fs::read_to_string(common::root().join("missions/kr0865904.ron")).unwrap();
    let text = text.trim_end().trim_end_matches(')').to_string()
        + "    control: (kq: (1.0, 1.2, 0.8)),\n    sim: (duration_s: 600.0),\n)\n";
    std::fs::write(&mission, text).unwrap();
    let out = dir.path().join("out");
    let o = batch(mission.to_str().unwrap(), &out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: satellite \"A\": eq 40 does not hold"));
    let summary = read_json(&out.join("summary.json"));
    let w = summary["warnings"].as_array().unwrap();
    assert_eq!(
        w.iter()
            .filter(|w| w.as_str().unwrap().contains("eq 40"))
            .count(),
        3
    );
}

#[test]
fn two_runs_write_identical_files() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    for d in [&a, &b] {
        let o = batch("missions/all_fields.ron", d.path(), &["--duration", "600"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    for f in ["timeseries_alpha.csv", "timeseries_delta.csv"] {
        let read = |d: &tempfile::TempDir| std::fs::read(d.path().join(f)).unwrap();
        assert_eq!(read(&a), read(&b), "{f}");
    }
    // summary.json: identical but for its wall_clock object (report_cli.rs checks every file
    // byte for byte once that object is taken out).
    let strip = |d: &tempfile::TempDir| {
        let mut v = read_json(&d.path().join("summary.json"));
        v.as_object_mut().unwrap().remove("wall_clock").unwrap();
        v
    };
    assert_eq!(strip(&a), strip(&b));
}

#[test]
fn batch_help_lists_every_csv_column() {
    // Truth: the header above, verbatim; each column with its unit in brackets, then
    // the per-thruster column.
    let o = boresight(&["--help"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let help = String::from_utf8(o.stdout).unwrap();
    let listed: Vec<&str> = help
        .lines()
        .map(str::trim_start)
        .filter_map(|l| l.split_once(" [").map(|(name, _)| name))
        .collect();
    for name in HEADER.split(',').chain(["thr_<j>_n"]) {
        assert!(
            listed.contains(&name),
            "{name} missing from --help:\n{help}"
        );
    }
}
