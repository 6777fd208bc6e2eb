//! End-to-end: the real `boresight` binary on every file in `missions/` and on the malformed
//! and degenerate files in `tests/fixtures/bad/`, with its exit codes and its JSON interface.
//!
//! Truth for the patent example is the table of DESIGN.md §2 (independent values to nine
//! decimals); everything else is checked by geometry (the boresight passes through the target).

mod common;

use common::{BAD, binary, boresight, missions, root, stderr};
use serde_json::Value;
use std::process::Command;

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("a JSON array");
    assert_eq!(a.len(), 3);
    [0, 1, 2].map(|i| a[i].as_f64().expect("a number"))
}

#[test]
fn every_mission_loads_through_the_library() {
    for path in missions() {
        let m = boresight::mission::load(&path)
            .unwrap_or_else(|e| panic!("{} does not load: {e}", path.display()));
        m.plan_at(0.0)
            .unwrap_or_else(|e| panic!("{} does not plan: {e}", path.display()));
    }
}

#[test]
fn every_mission_plans_as_a_table_and_as_json() {
    for path in missions() {
        let p = path.to_str().unwrap();
        let table = boresight(&["plan", p]);
        assert_eq!(table.status.code(), Some(0), "{p}: {}", stderr(&table));
        let text = String::from_utf8(table.stdout).unwrap();
        assert!(text.contains("q_cmd") && text.contains("slew"), "{text}");

        let json = boresight(&["plan", p, "--json"]);
        assert_eq!(json.status.code(), Some(0), "{p}: {}", stderr(&json));
        let out = String::from_utf8(json.stdout).unwrap();
        assert_eq!(
            out.trim_end().lines().count(),
            1,
            "exactly one JSON object on one line"
        );
        let v: Value = serde_json::from_str(&out).expect("valid JSON");
        for key in [
            "mission",
            "quaternion_convention",
            "centroid_m",
            "normal",
            "kappa_deg",
            "rotation_axis",
            "satellites",
        ] {
            assert!(v.get(key).is_some(), "{p}: JSON lacks {key}");
        }
        // A point (`target_m`), or a star's direction (`target_m` null, `target_direction`).
        let (target, direction) = match v["target_m"] {
            Value::Null => (vec3(&v["target_direction"]), true),
            ref t => (vec3(t), false),
        };
        for s in v["satellites"].as_array().unwrap() {
            for key in [
                "name",
                "position_m",
                "position_after_m",
                "gamma_deg",
                "q_cmd",
                "boresight_lvlh",
                "slew_deg",
                "slew_axis_body",
            ] {
                assert!(s.get(key).is_some(), "{p}: satellite lacks {key}");
            }
            let after = vec3(&s["position_after_m"]);
            let b = vec3(&s["boresight_lvlh"]);
            let los: Vec<f64> = (0..3)
                .map(|i| {
                    if direction {
                        target[i]
                    } else {
                        target[i] - after[i]
                    }
                })
                .collect();
            let n = los.iter().map(|x| x * x).sum::<f64>().sqrt();
            let cross = [
                b[1] * los[2] - b[2] * los[1],
                b[2] * los[0] - b[0] * los[2],
                b[0] * los[1] - b[1] * los[0],
            ];
            let sin = cross.iter().map(|x| x * x).sum::<f64>().sqrt() / n;
            assert!(
                sin < 1e-12,
                "{p}: {} misses the target by {sin:e} rad",
                s["name"]
            );
            let q: Vec<f64> = s["q_cmd"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            assert!((q.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs() < 1e-15 * 4.0);
            assert!(q[3] >= 0.0);
        }
    }
}

#[test]
fn patent_json_matches_the_design_table() {
    let out = boresight(&["plan", "missions/kr0865904.ron", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["mission"], "KR 10-0865904 worked example");
    assert!(
        v["quaternion_convention"]
            .as_str()
            .unwrap()
            .contains("scalar-last")
    );
    assert!((v["kappa_deg"].as_f64().unwrap() - 54.7356103).abs() < 1e-7);
    let table = [
        (
            "A",
            [0.162528792, -0.281508125, 0.888073834, 0.325057584],
            142.0619,
        ),
        ("B", [0.444036917, 0.0, 0.888073834, 0.118979333], 166.3336),
        (
            "C",
            [0.547076042, -0.384547250, 0.709604834, 0.222018458],
            154.3448,
        ),
    ];
    for (s, (name, q, slew)) in v["satellites"].as_array().unwrap().iter().zip(table) {
        assert_eq!(s["name"], name);
        for k in 0..4 {
            assert!(
                (s["q_cmd"][k].as_f64().unwrap() - q[k]).abs() < 1e-9,
                "{name} q{}",
                k + 1
            );
        }
        assert!((s["gamma_deg"].as_f64().unwrap() - 30.0).abs() < 1e-9);
        assert!((s["slew_deg"].as_f64().unwrap() - slew).abs() < 5e-5);
    }
}

/// (fixture, expected stderr fragments): each must exit with code 2 and say what is wrong.
#[test]
fn bad_input_exits_2_with_a_located_message() {
    for (file, fragments) in BAD {
        let path = format!("tests/fixtures/bad/{file}");
        for json in [false, true] {
            let mut args = vec!["plan", path.as_str()];
            if json {
                args.push("--json");
            }
            let out = boresight(&args);
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(2), "{file}: {err}");
            assert!(out.stdout.is_empty(), "{file}: nothing on stdout");
            assert!(err.starts_with("error: "), "{file}: {err}");
            assert!(!err.contains("panicked"), "{file}: {err}");
            for f in *fragments {
                assert!(err.contains(f), "{file}: stderr lacks {f:?}:\n{err}");
            }
        }
    }
}

#[test]
fn missing_file_and_bad_usage_exit_2() {
    let out = boresight(&["plan", "missions/does-not-exist.ron"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("does-not-exist.ron: cannot read the mission file"));
    let out = boresight(&["plan"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("MISSION"));
    let out = boresight(&["plan", "missions/kr0865904.ron", "--jsn"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(boresight(&["--version"]).status.code(), Some(0));
}

#[test]
fn a_file_that_is_not_text_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("binary.ron");
    std::fs::write(&path, [0xff, 0xfe, 0x00, 0x41]).unwrap();
    let out = boresight(&["plan", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    // A directory is not a mission either.
    let out = boresight(&["plan", dir.path().to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
}

#[test]
fn closed_stdout_is_a_failure_without_a_panic() {
    use std::process::Stdio;
    let mut child = Command::new(binary())
        .args(["plan", "missions/hexagon6_nadir.ron"])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // close the read end before the binary writes
    let out = child.wait_with_output().unwrap();
    assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
    assert_ne!(out.status.code(), Some(101));
}

/// Text from a mission file is data: a name that would drive the terminal of whoever runs
/// `boresight plan` (clear the screen, retitle the window) is refused where it is written, and
/// nothing of it reaches stdout or stderr.
#[test]
fn names_that_would_drive_a_terminal_are_refused_at_load() {
    let text = std::fs::read_to_string(root().join("missions/kr0865904.ron")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for (from, to, field) in [
        ("name: \"A\"", "name: \"A\\u{1b}[2J\"", "satellites[0].name"),
        (
            "name: \"KR 10-0865904 worked example\"",
            "name: \"x \\u{1b}]2;owned\\u{7}\"",
            "name",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let path = dir.path().join("m.ron");
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        for args in [
            &["plan"][..],
            &["plan", "--json"][..],
            &["--batch", "--quiet"][..],
        ] {
            let mut all: Vec<&str> = args.to_vec();
            all.insert(1.min(all.len()), path.to_str().unwrap());
            let out_dir = dir.path().join("out");
            if args[0] == "--batch" {
                all.extend(["--out", out_dir.to_str().unwrap()]);
            }
            let o = boresight(&all);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{all:?}: {err}");
            assert!(
                err.contains("m.ron:")
                    && err.contains(&format!(": {field}: contains the control character U+001B")),
                "{all:?}: {err}"
            );
            assert!(
                !o.stdout.contains(&0x1b) && !o.stderr.contains(&0x1b) && !o.stderr.contains(&0x07),
                "{all:?}: control characters were printed"
            );
            assert!(!out_dir.exists(), "{all:?}: nothing written");
        }
    }
}
