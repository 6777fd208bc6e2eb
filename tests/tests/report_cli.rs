//! End-to-end: the batch report (report.md and the PNG plots), its defaults, its determinism,
//! the one-line output without a terminal, rendering without system fonts, and Ctrl-C.
//!
//! Truths: a PNG decoder independent of the renderer (the `png` crate's reader) for sizes and
//! pixels; the file system for links; byte equality for determinism; the process exit status
//! and the files for interruption.

mod common;

use common::{
    assert_same_outputs, batch, binary, boresight, check_report, decode, missions, pngs, read_json,
    root, stderr,
};
use serde_json::Value;
use std::process::{Command, Stdio};

#[test]
fn every_mission_writes_a_complete_report_of_what_it_has() {
    for mission in missions() {
        let m = mission.file_name().unwrap().to_str().unwrap().to_string();
        let dir = tempfile::tempdir().unwrap();
        let o = batch(
            mission.to_str().unwrap(),
            dir.path(),
            &["--duration", "600"],
        );
        assert_eq!(o.status.code(), Some(0), "{m}: {}", stderr(&o));
        let names = check_report(dir.path());
        let spec = boresight::mission::load(&mission).unwrap();
        let has = |f: &str| names.iter().any(|n| n == f);
        let has_prefix = |f: &str| names.iter().filter(|n| n.starts_with(f)).count();
        assert!(has("geometry.png") && has("pointing_error.png") && has("body_rates.png"));
        assert_eq!(has("position_error.png"), spec.control.position, "{m}");
        assert_eq!(has("torques.png"), spec.control.attitude, "{m}");
        assert_eq!(has("lyapunov.png"), spec.control.attitude, "{m}");
        let wheels = spec.control.attitude
            && spec.control.attitude_actuator
                == boresight_core::allocation::AttitudeActuator::Wheels;
        assert_eq!(has("wheel_momentum.png"), wheels, "{m}");
        // `report.per_satellite: Auto`: every satellite's own figures up to 12, the 3 worst
        // above, and the formation figures then.
        let large = spec.satellites.len() > 12;
        let own = if large { 3 } else { spec.satellites.len() };
        assert_eq!(has_prefix("attitude_"), own, "{m}");
        assert_eq!(has("formation_errors.png"), large, "{m}");
        assert_eq!(has("formation_histograms.png"), large, "{m}");
        assert_eq!(has("target.png"), spec.target().ground.is_some(), "{m}");
        let sensors = spec.sensors.is_some();
        assert_eq!(
            has_prefix("estimation_"),
            if sensors { own } else { 0 },
            "{m}: estimation plots only with sensors"
        );
        let thrust = spec
            .satellites
            .iter()
            .any(|s| !s.core_thrusters().is_empty())
            && (spec.control.position
                || spec.control.attitude_actuator
                    == boresight_core::allocation::AttitudeActuator::Thrusters);
        assert_eq!(has("delta_v.png"), thrust, "{m}");
        assert_eq!(has_prefix("mc_"), 0, "{m}: bands only with --monte-carlo");
        let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
        assert!(!md.contains("INCOMPLETE"), "{m}");
        assert!(md.contains(&spec.name), "{m}");
        // The plan table holds every satellite's commanded quaternion to 9 decimals.
        let plan: Value = serde_json::from_slice(
            &boresight(&["plan", mission.to_str().unwrap(), "--json"]).stdout,
        )
        .unwrap();
        for s in plan["satellites"].as_array().unwrap() {
            // A large formation's plan table lists the satellites with their own figures.
            let name = s["name"].as_str().unwrap();
            if !has(&format!("attitude_{name}.png")) {
                assert!(large, "{m}: {name}");
                continue;
            }
            let q: Vec<String> = s["q_cmd"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| {
                    let x = v.as_f64().unwrap();
                    format!("{:.9}", if x.abs() < 5e-10 { 0.0 } else { x })
                })
                .collect();
            assert!(md.contains(&q.join(", ")), "{m}: {q:?} not in report.md");
        }
    }
}

#[test]
fn monte_carlo_adds_percentile_bands() {
    let dir = tempfile::tempdir().unwrap();
    let o = batch(
        "missions/kr0865904_estimated.ron",
        dir.path(),
        &["--duration", "300", "--monte-carlo", "4"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let names = check_report(dir.path());
    for f in ["mc_pointing_error.png", "mc_estimation_error.png"] {
        assert!(names.iter().any(|n| n == f), "{f} missing: {names:?}");
    }
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(md.contains("Monte Carlo") && md.contains("monte_carlo.csv"));
}

/// Every CSV and JSON file of two runs, JSON with `wall_clock` removed; and every other file.
#[test]
fn two_runs_with_one_seed_give_identical_files() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    for d in [&a, &b] {
        let o = batch(
            "missions/kr0865904_estimated.ron",
            d.path(),
            &["--duration", "300", "--monte-carlo", "3", "--seed", "11"],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    assert_same_outputs(a.path(), b.path());
    // Full round-trip precision: every CSV number reads back to the JSON's final value.
    let summary = read_json(&a.path().join("summary.json"));
    let s0 = &summary["satellites"][0];
    let csv = std::fs::read_to_string(a.path().join(s0["timeseries"].as_str().unwrap())).unwrap();
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let q: Vec<f64> = s0["final_q"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(
        &last[7..11],
        &q[..],
        "the CSV's last attitude is the summary's, bit for bit"
    );
}

#[test]
fn without_a_mission_or_out_the_patent_example_goes_to_boresight_report() {
    let cwd = tempfile::tempdir().unwrap();
    let o = Command::new(binary())
        .args(["--batch", "--duration", "1800"])
        .current_dir(cwd.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = cwd.path().join("boresight-report");
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(
        summary["mission"],
        "KR 10-0865904 worked example, estimated attitude"
    );
    assert_eq!(summary["mission_file"], boresight::mission::builtin::LABEL);
    assert_eq!(summary["complete"], true);
    // The built-in mission flies on the estimate: the filter's figures and plots are there.
    assert_eq!(summary["sensing"], "Estimated");
    assert!(
        summary["satellites"][0]["estimation"].is_object(),
        "{}",
        summary["satellites"][0]
    );
    let plots = check_report(&out);
    assert!(
        plots.iter().any(|p| p.starts_with("estimation_")),
        "{plots:?}"
    );
    // The built-in mission is the shipped file.
    assert_eq!(
        boresight::mission::builtin::TEXT,
        std::fs::read_to_string(root().join("missions/kr0865904_estimated.ron")).unwrap()
    );
    // Not a terminal: no progress, one line on stdout, nothing on stderr for a clean mission.
    let stdout = String::from_utf8(o.stdout.clone()).unwrap();
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(stdout.contains("boresight-report/report.md"), "{stdout}");
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
}

#[test]
fn quiet_prints_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let o = batch(
        "missions/kr0865904.ron",
        dir.path(),
        &["--duration", "1800", "--quiet"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(String::from_utf8(o.stdout).unwrap().lines().count(), 1);
    assert!(o.stderr.is_empty());
}

#[test]
fn plots_render_with_no_system_fonts() {
    // The binary links no font library, reads no fontconfig set-up, and still draws text: the
    // heading band of every plot holds dark (text) pixels.
    let bin = std::fs::read(binary()).unwrap();
    for lib in [&b"libfontconfig"[..], b"libfreetype"] {
        assert!(
            !bin.windows(lib.len()).any(|w| w == lib),
            "the binary references {}",
            String::from_utf8_lossy(lib)
        );
    }
    let empty = tempfile::tempdir().unwrap();
    let out = empty.path().join("out");
    let o = Command::new(binary())
        .args([
            "--batch",
            "missions/kr0865904.ron",
            "--duration",
            "60",
            "--out",
        ])
        .arg(&out)
        .current_dir(root())
        .env_clear()
        .env("HOME", empty.path())
        .env("FONTCONFIG_FILE", empty.path().join("none.conf"))
        .env("FONTCONFIG_PATH", empty.path())
        .env("XDG_DATA_HOME", empty.path())
        .env("XDG_DATA_DIRS", empty.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for f in pngs(&out) {
        let (w, _, rgb) = decode(&f);
        let band = &rgb[..(w as usize * 36 * 3)];
        let dark = band
            .chunks(3)
            .filter(|p| p.iter().all(|c| *c < 100))
            .count();
        assert!(
            dark > 500,
            "{}: no heading text ({dark} dark pixels)",
            f.display()
        );
    }
}

#[cfg(unix)]
#[test]
fn ctrl_c_keeps_what_was_simulated_marked_incomplete() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // 2e6 s is 4e6 steps: far longer than the second it runs before the interrupt.
    let child = Command::new(binary())
        .args([
            "--batch",
            "missions/kr0865904.ron",
            "--duration",
            "2000000",
            "--out",
        ])
        .arg(&out)
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let pid = libc::pid_t::try_from(child.id()).unwrap();
    // SAFETY: kill(2) on our own child's pid with a valid signal number touches no memory.
    assert_eq!(unsafe { libc::kill(pid, libc::SIGINT) }, 0);
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted"), "{}", stderr(&o));
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["complete"], false);
    let reached = summary["simulated_s"].as_f64().unwrap();
    assert!(reached > 0.0 && reached < 2e6, "{reached}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("INCOMPLETE"));
    // The CSV ends where the summary says, every row whole.
    let csv = std::fs::read_to_string(out.join("timeseries_A.csv")).unwrap();
    let last = csv.lines().last().unwrap();
    // The fixed columns, the wheels' three, the LVLH target's three, the 12 thrusters.
    assert_eq!(last.split(',').count(), 37 + 3 + 3 + 12);
    // Streamed as the run went: every sample up to the stop, one every 10 s from t = 0.
    assert_eq!(csv.lines().count() - 1, (reached / 10.0) as usize + 1);
    assert!(
        csv.lines()
            .skip(1)
            .all(|l| l.split(',').count() == 37 + 3 + 3 + 12
                && l.split(',').all(|v| v.parse::<f64>().is_ok()))
    );
    assert_eq!(
        last.split(',').next().unwrap().parse::<f64>().unwrap(),
        reached
    );
    check_report(&out);
    // Nothing half-written is left behind.
    assert!(
        std::fs::read_dir(&out).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with('.'))
    );
}
