//! End-to-end: the batch report (report.md and the PNG plots), its defaults, its determinism,
//! the one-line output without a terminal, rendering without system fonts, and Ctrl-C.
//!
//! Truths: a PNG decoder independent of the renderer (the `png` crate's reader) for sizes and
//! pixels; the file system for links; byte equality for determinism; the process exit status
//! and the files for interruption.

mod common;

use common::{batch, binary, boresight, missions, read_json, root, stderr};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn pngs(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    v.sort();
    v
}

/// Width, height and 8-bit RGB pixels of a PNG.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::fs::File::open(path).unwrap();
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Variance of the grey level (0–255) and the fraction of strongly coloured pixels (channel
/// spread above 60: the data lines; axes, grid and text are grey).
fn pixel_stats(rgb: &[u8]) -> (f64, f64) {
    let n = (rgb.len() / 3) as f64;
    let grey: Vec<f64> = rgb
        .chunks(3)
        .map(|p| (f64::from(p[0]) + f64::from(p[1]) + f64::from(p[2])) / 3.0)
        .collect();
    let mean = grey.iter().sum::<f64>() / n;
    let var = grey.iter().map(|g| (g - mean) * (g - mean)).sum::<f64>() / n;
    let coloured = rgb
        .chunks(3)
        .filter(|p| p.iter().max().unwrap() - p.iter().min().unwrap() > 60)
        .count() as f64
        / n;
    (var, coloured)
}

/// Thresholds: a white canvas has variance 0 and no coloured pixel, and axes, grid and text
/// alone colour none. Of the 107 plots of every shipped mission and a 20-run Monte Carlo, the
/// least varied has 465 (seed 2's pointing error, a flat line at zero) and the least coloured
/// 0.25 % (seed 2's geometry).
const MIN_VARIANCE: f64 = 300.0;
const MIN_COLOURED: f64 = 0.001;

/// Checks every PNG in `dir` and that report.md links exactly the files that exist there.
fn check_report(dir: &Path) -> Vec<String> {
    let files = pngs(dir);
    assert!(!files.is_empty(), "{}: no plot", dir.display());
    for f in &files {
        let (w, h, rgb) = decode(f);
        assert!(w >= 1600 && h >= 1000, "{}: {w}x{h}", f.display());
        let (var, coloured) = pixel_stats(&rgb);
        assert!(
            var > MIN_VARIANCE && coloured > MIN_COLOURED,
            "{}: blank? variance {var}, coloured {coloured}",
            f.display()
        );
    }
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let links = boresight::report::link_targets(&md);
    for l in &links {
        assert!(
            !l.contains('/') && dir.join(l).is_file(),
            "report.md links {l}, which is not in {}",
            dir.display()
        );
    }
    let names: Vec<String> = files
        .iter()
        .map(|f| f.file_name().unwrap().to_str().unwrap().to_string())
        .collect();
    for n in &names {
        assert!(links.contains(n), "report.md does not link {n}");
    }
    for e in std::fs::read_dir(dir).unwrap() {
        let data = e.unwrap().file_name().into_string().unwrap();
        if data.ends_with(".csv") || data.ends_with(".json") {
            assert!(links.contains(&data), "report.md does not link {data}");
        }
    }
    names
}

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
        assert_eq!(has_prefix("attitude_"), spec.satellites.len(), "{m}");
        let sensors = spec.sensors.is_some();
        assert_eq!(
            has_prefix("estimation_"),
            if sensors { spec.satellites.len() } else { 0 },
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
fn assert_same_outputs(a: &Path, b: &Path) {
    let mut names: Vec<String> = std::fs::read_dir(a)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    let mut other: Vec<String> = std::fs::read_dir(b)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    other.sort();
    assert_eq!(names, other);
    for n in &names {
        let (x, y) = (
            std::fs::read(a.join(n)).unwrap(),
            std::fs::read(b.join(n)).unwrap(),
        );
        if n == "summary.json" {
            let strip = |bytes: &[u8]| {
                let mut v: Value = serde_json::from_slice(bytes).unwrap();
                let clock = v.as_object_mut().unwrap().remove("wall_clock");
                assert!(clock.is_some_and(|c| c["total_s"].as_f64().unwrap() > 0.0));
                serde_json::to_vec_pretty(&v).unwrap()
            };
            assert_eq!(strip(&x), strip(&y), "{n}");
            // Byte for byte once the wall-clock block is cut: it is the last member.
            let cut = |bytes: &[u8]| {
                let t = String::from_utf8(bytes.to_vec()).unwrap();
                t[..t.find("\"wall_clock\"").unwrap()].to_string()
            };
            assert_eq!(cut(&x), cut(&y), "{n}");
        } else {
            assert!(x == y, "{n} differs between two runs with the same seed");
        }
    }
}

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
    assert_eq!(summary["mission"], "KR 10-0865904 worked example");
    assert_eq!(summary["mission_file"], boresight::mission::builtin::LABEL);
    assert_eq!(summary["complete"], true);
    check_report(&out);
    // The built-in mission is the shipped file.
    assert_eq!(
        boresight::mission::builtin::TEXT,
        std::fs::read_to_string(root().join("missions/kr0865904.ron")).unwrap()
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
    assert_eq!(last.split(',').count(), 37 + 12);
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
