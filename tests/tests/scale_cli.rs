//! End-to-end: large formations and ensembles. The results do not depend on the thread count,
//! a large formation's report (its file set, the formation figures and time series, the
//! satellites chosen for their own files), `report.per_satellite`, and a Monte Carlo run split
//! into shards and merged.
//!
//! Truths: byte equality against the same run on one thread, against an `All` run (every
//! satellite recorded in one pass) and against an unsharded Monte Carlo run; the formation's
//! percentiles recomputed here from every satellite's own time series; an independent PNG
//! decoder (the `png` crate's reader) for the figures.

mod common;

use common::{assert_same_outputs, batch, check_report, decode, pixel_stats, read_json, root};
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

const RING: &str = "missions/ring24_estimated.ron";

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The names of the files in `dir`, sorted.
fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

/// A copy of `mission` with `report: (per_satellite: <choice>)`, in `dir`.
fn with_per_satellite(mission: &str, choice: &str, dir: &Path) -> String {
    let text = std::fs::read_to_string(root().join(mission)).unwrap();
    let text = if text.contains("report: (per_satellite: Auto),") {
        text.replace(
            "report: (per_satellite: Auto),",
            &format!("report: (per_satellite: {choice}),"),
        )
    } else {
        let end = text.rfind(')').unwrap();
        format!(
            "{}    report: (per_satellite: {choice}),\n)\n",
            &text[..end]
        )
    };
    let p = dir.join(format!("{choice}.ron").replace(['(', ')'], "_"));
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn csv_rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn the_thread_count_changes_no_byte() {
    // The truth: the same run on one thread. Two and three threads give the same files, every
    // byte (summary.json apart from its wall clock), the chosen satellites' replay included.
    let dir = tempfile::tempdir().unwrap();
    let run = |threads: &str| {
        let out = dir.path().join(format!("t{threads}"));
        let o = Command::new(common::binary())
            .args(["--batch", RING, "--quiet", "--duration", "400", "--out"])
            .arg(&out)
            .env("RAYON_NUM_THREADS", threads)
            .current_dir(root())
            .output()
            .unwrap();
        ok(&o);
        out
    };
    let one = run("1");
    for threads in ["2", "3"] {
        assert_same_outputs(&one, &run(threads));
    }
}

#[test]
fn a_large_formation_reports_the_formation_and_its_worst_satellites() {
    let dir = tempfile::tempdir().unwrap();
    let auto = dir.path().join("auto");
    ok(&batch(RING, &auto, &["--quiet"]));
    let summary = read_json(&auto.join("summary.json"));
    let sats = summary["satellites"].as_array().unwrap();
    assert_eq!(sats.len(), 24, "every satellite's entry");
    // The 3 with the largest final pointing error have their files; the others none.
    let mut by_error: Vec<(f64, &str)> = sats
        .iter()
        .map(|s| {
            (
                s["final_pointing_error_arcsec"].as_f64().unwrap(),
                s["name"].as_str().unwrap(),
            )
        })
        .collect();
    by_error.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut worst: Vec<&str> = by_error[..3].iter().map(|w| w.1).collect();
    worst.sort();
    for s in sats {
        let name = s["name"].as_str().unwrap();
        if worst.contains(&name) {
            assert_eq!(s["timeseries"], format!("timeseries_{name}.csv"));
        } else {
            assert_eq!(s["timeseries"], Value::Null, "{name}");
        }
    }
    let mut expected: Vec<String> = [
        "body_rates.png",
        "delta_v.png",
        "formation_errors.png",
        "formation_histograms.png",
        "formation_timeseries.csv",
        "geometry.png",
        "lyapunov.png",
        "pointing_error.png",
        "position_error.png",
        "report.md",
        "summary.json",
        "torques.png",
        "wheel_momentum.png",
    ]
    .map(String::from)
    .to_vec();
    for w in &worst {
        for f in ["attitude_{}.png", "estimation_{}.png", "thrusters_{}.png"] {
            expected.push(f.replace("{}", w));
        }
        expected.push(format!("timeseries_{w}.csv"));
        expected.push(format!("{w}.oem"));
        expected.push(format!("{w}.aem"));
    }
    expected.push("chief.oem".to_string());
    expected.sort();
    assert_eq!(files(&auto), expected);
    check_report(&auto);
    for f in ["formation_errors.png", "formation_histograms.png"] {
        let (w, h, rgb) = decode(&auto.join(f));
        assert_eq!((w, h), (1600, 1000), "{f}");
        let (var, coloured) = pixel_stats(&rgb);
        assert!(var > 1000.0 && coloured > 0.01, "{f}: {var} {coloured}");
    }

    // The truth for the replayed satellites and the formation's rows: an `All` run, which
    // records every satellite in one pass.
    let all = dir.path().join("all");
    ok(&batch(
        &with_per_satellite(RING, "All", dir.path()),
        &all,
        &["--quiet"],
    ));
    assert_eq!(
        files(&all)
            .iter()
            .filter(|f| f.starts_with("timeseries_"))
            .count(),
        24
    );
    for w in &worst {
        let f = format!("timeseries_{w}.csv");
        assert!(
            std::fs::read(auto.join(&f)).unwrap() == std::fs::read(all.join(&f)).unwrap(),
            "{f}: the replay differs from the run"
        );
        // The CCSDS files too, but for when each run started.
        for f in [format!("{w}.oem"), format!("{w}.aem"), "chief.oem".into()] {
            let text = |d: &Path| {
                let t = std::fs::read_to_string(d.join(&f)).unwrap();
                t.lines()
                    .filter(|l| !l.starts_with("CREATION_DATE"))
                    .collect::<Vec<_>>()
                    .join("\n")
            };
            assert!(
                text(&auto) == text(&all),
                "{f}: the replay differs from the run"
            );
        }
    }
    let formation = std::fs::read_to_string(auto.join("formation_timeseries.csv")).unwrap();
    assert_eq!(
        formation.lines().next().unwrap(),
        "t_s,pointing_error_arcsec_p50,pointing_error_arcsec_p95,pointing_error_arcsec_max,position_error_m_p50,position_error_m_p95,position_error_m_max,delta_v_total_m_s"
    );
    let rows = csv_rows(&auto.join("formation_timeseries.csv"));
    assert_eq!(rows.len(), 121, "1200 s every 10 s, from t = 0");
    let each: Vec<Vec<Vec<f64>>> = (0..24)
        .map(|i| csv_rows(&all.join(format!("timeseries_R{i:02}.csv"))))
        .collect();
    let header = std::fs::read_to_string(all.join("timeseries_R00.csv")).unwrap();
    let col = |name: &str| {
        header
            .lines()
            .next()
            .unwrap()
            .split(',')
            .position(|c| c == name)
            .unwrap()
    };
    let (pointing, position) = (col("pointing_error_arcsec"), col("position_error_m"));
    // Nearest rank over 24: the median is the 12th value, the 95th percentile the 23rd.
    for (k, row) in rows.iter().enumerate() {
        let sorted = |c: usize| {
            let mut v: Vec<f64> = each.iter().map(|s| s[k][c]).collect();
            v.sort_by(f64::total_cmp);
            [v[11], v[22], v[23]]
        };
        assert_eq!(row[0], each[0][k][0]);
        assert_eq!(row[1..4], sorted(pointing), "row {k}");
        assert_eq!(row[4..7], sorted(position), "row {k}");
    }
    // Δv: the last row's total is the sum of the satellites' (in mission order).
    let total: f64 = sats
        .iter()
        .map(|s| s["delta_v_m_s"].as_f64().unwrap())
        .sum();
    assert!(
        (rows[120][7] - total).abs() <= 1e-12 * total,
        "{}",
        rows[120][7]
    );
    let md = std::fs::read_to_string(auto.join("report.md")).unwrap();
    assert!(md.contains("| formation of 24 | p50 / p95 / max |"), "{md}");
}

#[test]
fn per_satellite_chooses_the_satellites_with_their_own_files() {
    // Worst(1) on the patent's three satellites: one time series and one satellite's own
    // figures; the multi-satellite figures still draw all three; no formation files.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w1");
    let mission = with_per_satellite("missions/kr0865904_estimated.ron", "Worst(1)", dir.path());
    ok(&batch(&mission, &out, &["--quiet", "--duration", "600"]));
    let names = files(&out);
    let csv: Vec<&String> = names.iter().filter(|f| f.ends_with(".csv")).collect();
    assert_eq!(csv.len(), 1, "{names:?}");
    assert_eq!(
        names.iter().filter(|f| f.starts_with("attitude_")).count(),
        1
    );
    assert!(names.contains(&"pointing_error.png".to_string()));
    assert!(!names.iter().any(|f| f.starts_with("formation_")));
    check_report(&out);
    // A malformed choice is located.
    let bad = with_per_satellite("missions/kr0865904.ron", "Worst(-1)", dir.path());
    let o = common::boresight(&["--batch", &bad, "--out", "x", "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("Worst") && e.contains(':'), "{e}");
}

#[test]
fn a_sharded_monte_carlo_merges_into_the_unsharded_run() {
    // The truth: one unsharded --monte-carlo 5 run. Three shards (2, 1 and 2 runs) merged in
    // any order give its monte_carlo.csv, band plots and summary.json (apart from wall_clock).
    let dir = tempfile::tempdir().unwrap();
    let d = |n: &str| dir.path().join(n);
    let m = "missions/seed2_attitude_determination.ron";
    let shared = ["--quiet", "--duration", "1200", "--monte-carlo", "5"];
    ok(&batch(m, &d("full"), &shared));
    for i in 1..=3 {
        let mut args = shared.to_vec();
        let shard = format!("{i}/3");
        args.extend(["--shard", &shard]);
        ok(&batch(m, &d(&format!("s{i}")), &args));
    }
    assert_eq!(files(&d("s2")), ["shard.json"]);
    for order in [["s1", "s2", "s3"], ["s3", "s1", "s2"]] {
        let out = d(&format!("merged_{}", order[0]));
        let mut args = vec!["merge".to_string()];
        args.extend(order.iter().map(|s| d(s).to_str().unwrap().to_string()));
        args.extend(["--out".to_string(), out.to_str().unwrap().to_string()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(&common::boresight(&args));
        let merged = files(&out);
        assert_eq!(
            merged,
            [
                "mc_estimation_error.png",
                "mc_pointing_error.png",
                "monte_carlo.csv",
                "summary.json"
            ]
        );
        // The unsharded run's files of the same names.
        let full = d("full_subset");
        std::fs::create_dir_all(&full).unwrap();
        for f in &merged {
            std::fs::copy(d("full").join(f), full.join(f)).unwrap();
        }
        assert_same_outputs(&full, &out);
    }
    // Refusals: counts the outputs cannot hold, more shards than runs, a missing shard, a
    // shard of another seed.
    for (args, says) in [
        (
            vec!["--monte-carlo", "2000000"],
            "2000000 is not in 1..=1000000",
        ),
        (
            vec!["--monte-carlo", "2", "--shard", "1/3"],
            "use at most 2 shards",
        ),
        (vec!["--monte-carlo", "4", "--shard", "5/4"], "1 ≤ I ≤ K"),
    ] {
        let o = batch(m, &d("refused"), &args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(says), "{args:?}: {e}");
    }
    let o = common::boresight(&[
        "merge",
        d("s1").to_str().unwrap(),
        d("s3").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard 2/3 is missing"));
    let mut args = shared.to_vec();
    args.extend(["--shard", "2/3", "--seed", "9"]);
    ok(&batch(m, &d("other"), &args));
    let o = common::boresight(&[
        "merge",
        d("s1").to_str().unwrap(),
        d("other").to_str().unwrap(),
        d("s3").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("seed 1 against 9"));
}
