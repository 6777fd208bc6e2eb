//! End-to-end: moving targets through the command line. A ground site's report (its target
//! columns, its passes, the pointing statistics inside them), a star's, a point fixed in LVLH,
//! and `plan --at` agreeing with the run.
//!
//! Truths: the report's own time series, read back here (the in-pass percentiles are recomputed
//! from the CSV rows with nearest rank and must match summary.json exactly; every row inside a
//! pass has an elevation at or above the mask and every row outside one below it); `plan --at t
//! --json`, a separate code path from the run, giving the same target position as the run's
//! row at t; a star's direction, which must be a unit vector.

mod common;

use common::{boresight, read_json, stderr};
use serde_json::Value;
use std::path::Path;

/// The patent formation on a 500 km sun-synchronous orbit over Daejeon, with an overhead pass
/// inside 3000 s (stiff attitude gains and a 0.1 s control period keep the tracking error of
/// the held torque small).
const GROUND: &str = r#"Mission(
    name: "ground pass",
    orbit: (radius_m: 6878137.0, inclination_deg: 97.4, raan_deg: 310.0, epoch_utc: "2027-03-21T12:00:00Z"),
    target: (name: "Daejeon", ground: (latitude_deg: 36.37, longitude_deg: 127.36, altitude_m: 80.0)),
    satellites: [
        (name: "A", position_m: (86.60254037844386, 0.0, -50.0)),
        (name: "B", position_m: (-86.60254037844386, 0.0, -50.0)),
        (name: "C", position_m: (0.0, 0.0, 100.0)),
    ],
    maneuver_s: 600.0,
    sim: (duration_s: 3000.0, dt_s: 0.1, control_dt_s: 0.1, output_interval_s: 1.0),
    control: (kq: (1.0, 1.0, 1.0), kw: (4.0, 4.0, 4.0)),
)"#;

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn run(mission: &str, out: &Path) {
    let o = boresight(&[
        "--batch",
        mission,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The CSV at `path`: its header and rows of numbers.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn nearest_rank(sorted: &[f64], p: f64) -> f64 {
    let k = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[k - 1]
}

#[test]
fn a_ground_site_reports_its_passes_and_the_pointing_inside_them() {
    let dir = tempfile::tempdir().unwrap();
    let mission = write(dir.path(), "ground.ron", GROUND);
    let out = dir.path().join("out");
    run(&mission, &out);
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["epoch_utc"], "2027-03-21T12:00:00Z");
    assert_eq!(summary["guidance_structure"], "Track");
    let target = &summary["target"];
    assert_eq!(target["name"], "Daejeon");
    assert_eq!(target["kind"], "ground");
    let passes: Vec<(f64, f64)> = target["passes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["aos_s"].as_f64().unwrap(), p["los_s"].as_f64().unwrap()))
        .collect();
    assert_eq!(passes.len(), 1, "{target}");
    let pass = &target["passes"][0];
    let max_el = pass["max_elevation_deg"].as_f64().unwrap();
    let min_range = pass["min_range_m"].as_f64().unwrap();
    // Nearly overhead from 500 km: the range at the highest point is about the altitude.
    assert!(max_el > 80.0 && max_el <= 90.0, "{pass}");
    assert!((495e3..530e3).contains(&min_range), "{pass}");
    let (aos, los) = passes[0];
    assert!(600.0 < aos && aos < los && los < 3000.0, "{pass}");

    let maneuver_s = summary["maneuver_s"].as_f64().unwrap();
    for s in summary["satellites"].as_array().unwrap() {
        let name = s["name"].as_str().unwrap();
        let (header, rows) = csv(&out.join(format!("timeseries_{name}.csv")));
        let tail: Vec<&str> = header[header.len() - 16..header.len() - 12]
            .iter()
            .map(String::as_str)
            .collect();
        // After the fixed columns and before the 12 thrusters.
        assert_eq!(
            tail,
            [
                "target_x_m",
                "target_y_m",
                "target_z_m",
                "target_elevation_deg"
            ]
        );
        let (t, el, pointing) = (
            col(&header, "t_s"),
            col(&header, "target_elevation_deg"),
            col(&header, "pointing_error_arcsec"),
        );
        let mut inside = Vec::new();
        for r in &rows {
            let in_pass = passes.iter().any(|(a, b)| (*a..=*b).contains(&r[t]));
            // AOS and LOS are found to 1e-6 s; rows are whole seconds, far from them.
            assert_eq!(in_pass, r[el] >= 10.0, "t = {}: elevation {}", r[t], r[el]);
            if in_pass && r[t] >= maneuver_s {
                inside.push(r[pointing]);
            }
        }
        inside.sort_by(f64::total_cmp);
        let stats = &s["pointing_in_pass_arcsec"];
        assert_eq!(stats["p50"].as_f64().unwrap(), nearest_rank(&inside, 0.5));
        assert_eq!(stats["p95"].as_f64().unwrap(), nearest_rank(&inside, 0.95));
        assert_eq!(stats["max"].as_f64().unwrap(), *inside.last().unwrap());
        // The acceptance figure of the moving-targets issue, with ideal sensing.
        assert!(stats["p95"].as_f64().unwrap() <= 5.0, "{name}: {stats}");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("### Passes over Daejeon"), "{md}");
    assert!(md.contains("through the Earth"), "{md}");
}

#[test]
fn plan_at_a_time_agrees_with_the_run_at_that_time() {
    let dir = tempfile::tempdir().unwrap();
    let mission = write(dir.path(), "ground.ron", GROUND);
    let out = dir.path().join("out");
    run(&mission, &out);
    let (header, rows) = csv(&out.join("timeseries_A.csv"));
    let (t, x) = (col(&header, "t_s"), col(&header, "target_x_m"));
    for row in [&rows[0], &rows[1234], &rows[2250]] {
        let at = format!("{}", row[t]);
        let o = boresight(&["plan", &mission, "--json", "--at", &at]);
        assert!(o.status.success(), "{}", stderr(&o));
        let plan: Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(plan["t_s"].as_f64().unwrap(), row[t]);
        let target = plan["target_m"].as_array().unwrap();
        for k in 0..3 {
            let (p, r) = (target[k].as_f64().unwrap(), row[x + k]);
            // The same formulas on the same instant: equal to rounding of a 7000 km vector.
            assert!((p - r).abs() < 1e-6, "t = {at}: {p} vs {r}");
        }
        assert_eq!(plan["passes"].as_array().unwrap().len(), 1);
    }
    // A malformed --at is refused by the parser.
    let o = boresight(&["plan", &mission, "--at", "soon"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("finite number of seconds"));
    // A negative one is read as a number and refused for what it is, not taken for a flag
    // (whose tip, `-- -5`, failed too).
    let o = boresight(&["plan", &mission, "--at", "-5"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("at or after the epoch (0 s)") && stderr(&o).contains("got -5"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("-- -5"), "{}", stderr(&o));
}

#[test]
fn a_star_writes_its_direction_and_a_fixed_point_its_position() {
    let dir = tempfile::tempdir().unwrap();
    let star = GROUND
        .replace(
            r#"target: (name: "Daejeon", ground: (latitude_deg: 36.37, longitude_deg: 127.36, altitude_m: 80.0)),"#,
            r#"target: (name: "Vega", celestial: (ra_deg: 279.23473, dec_deg: 38.78369)),"#,
        )
        .replace("duration_s: 3000.0", "duration_s: 900.0");
    let lvlh = GROUND
        .replace(
            r#"target: (name: "Daejeon", ground: (latitude_deg: 36.37, longitude_deg: 127.36, altitude_m: 80.0)),"#,
            r#"target: (name: "T", position_m: (100.0, -100.0, 100.0)),"#,
        )
        .replace("duration_s: 3000.0", "duration_s: 100.0");
    for (file, text, kind, first) in [
        ("star.ron", star, "celestial", "target_dir_x"),
        ("lvlh.ron", lvlh, "lvlh", "target_x_m"),
    ] {
        let mission = write(dir.path(), file, &text);
        let out = dir.path().join(kind);
        run(&mission, &out);
        let summary = read_json(&out.join("summary.json"));
        assert_eq!(summary["target"]["kind"], kind);
        assert_eq!(summary["target"]["passes"], Value::Array(Vec::new()));
        assert!(summary["satellites"][0]["pointing_in_pass_arcsec"].is_null());
        let (header, rows) = csv(&out.join("timeseries_B.csv"));
        let c = col(&header, first);
        assert!(!header.iter().any(|h| h == "target_elevation_deg"));
        for r in &rows {
            let v = [r[c], r[c + 1], r[c + 2]];
            if kind == "celestial" {
                let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
                assert!((norm - 1.0).abs() < 1e-15, "{v:?}");
            } else {
                assert_eq!(v, [100.0, -100.0, 100.0]);
            }
        }
        // The star's direction turns through LVLH at about the orbit rate.
        if kind == "celestial" {
            let (a, b) = (&rows[0], rows.last().unwrap());
            let dot = a[c] * b[c] + a[c + 1] * b[c + 1] + a[c + 2] * b[c + 2];
            assert!(dot < 0.9999, "the direction moves: {dot}");
        }
    }
}
