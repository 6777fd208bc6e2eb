//! Helpers shared by the end-to-end tests: the workspace root, the built `boresight` binary and
//! the shipped missions.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ sits in the workspace")
        .to_path_buf()
}

/// The `boresight` binary that `cargo test` builds beside this test (the app package's own
/// integration tests make cargo build it).
pub fn binary() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps/<test>");
    let bin = profile_dir.join(format!("boresight{}", std::env::consts::EXE_SUFFIX));
    assert!(
        bin.exists(),
        "{} is missing: run the workspace tests (`cargo test --workspace`), which build it",
        bin.display()
    );
    bin
}

pub fn boresight(args: &[&str]) -> Output {
    Command::new(binary())
        .args(args)
        .current_dir(root())
        .output()
        .expect("the boresight binary runs")
}

/// `boresight --batch MISSION --out OUT EXTRA...` from the workspace root.
pub fn batch(mission: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["--batch", mission, "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    boresight(&args)
}

pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

pub fn missions() -> Vec<PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(root().join("missions"))
        .expect("missions/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    assert!(files.len() >= 3, "missions/ holds the shipped missions");
    files
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Malformed or degenerate files in `tests/fixtures/bad/` and what their error must say.
pub const BAD: &[(&str, &[&str])] = &[
    (
        "unknown_field.ron",
        &[
            "unknown_field.ron:7:54:",
            "satellites[1].colour",
            "`colour`",
        ],
    ),
    (
        "non_unit_attitude.ron",
        &[
            "non_unit_attitude.ron:7:54:",
            "satellites[1].attitude_q",
            "unit quaternion",
        ],
    ),
    (
        "duplicate_name.ron",
        &["duplicate_name.ron:8:", "\"A\"", "satellites[0]"],
    ),
    (
        "syntax_error.ron",
        &["syntax_error.ron:7:", "satellites[1].position_m"],
    ),
    ("collinear.ron", &["collinear", "\"A\", \"B\", \"C\""]),
    (
        "target_at_centroid.ron",
        &["target_at_centroid", "centroid"],
    ),
    ("two_satellites.ron", &["at least 3 satellites", "got 2"]),
    ("coincident.ron", &["coincident", "\"A\" and \"D\""]),
    (
        "control_dt_not_multiple.ron",
        &[
            "control_dt_not_multiple.ron:12:9:",
            "sim.control_dt_s",
            "whole number of steps",
        ],
    ),
    (
        "negative_gain.ron",
        &[
            "negative_gain.ron:10:30:",
            "control.kw[2]",
            "greater than zero",
        ],
    ),
    (
        "impossible_inertia.ron",
        &[
            "impossible_inertia.ron:7:54:",
            "satellites[1].inertia_kg_m2",
            "rigid body",
        ],
    ),
    (
        "unknown_control_field.ron",
        &[
            "unknown_control_field.ron:10:15:",
            "control.positon",
            "`position`",
        ],
    ),
    (
        "estimated_without_sensors.ron",
        &["estimated_without_sensors.ron:6:5:", "sensing", "`sensors`"],
    ),
    (
        "estimator_without_sensors.ron",
        &[
            "estimator_without_sensors.ron:6:5:",
            "estimator",
            "`sensors`",
        ],
    ),
    (
        "zero_reference_direction.ron",
        &[
            "zero_reference_direction.ron:7:26:",
            "sensors.star_trackers[0].reference_direction",
            "not all zero",
        ],
    ),
    (
        "tracker_interval_not_multiple.ron",
        &[
            "tracker_interval_not_multiple.ron:8:64:",
            "sensors.star_trackers[0].interval_s",
            "whole number of gyro samples",
        ],
    ),
    (
        "outage_backwards.ron",
        &[
            "outage_backwards.ron:9:52:",
            "sensors.star_trackers[1].outages_s[0]",
            "start < end",
        ],
    ),
    (
        "negative_arw.ron",
        &[
            "negative_arw.ron:6:22:",
            "sensors.gyro.arw_arcsec_per_sqrt_s",
            "at least zero",
        ],
    ),
    (
        "thruster_not_unit.ron",
        &[
            "thruster_not_unit.ron:10:14:",
            "satellites[1].thrusters[1].direction_body",
            "unit vector",
            "length 1.25",
        ],
    ),
    (
        "negative_thrust_limit.ron",
        &[
            "negative_thrust_limit.ron:8:82:",
            "satellites[0].thrusters[0].max_thrust_n",
            "at least zero",
        ],
    ),
    (
        "layout_cannot_push.ron",
        &[
            "layout_cannot_push.ron:10:13:",
            "satellites[2].thrusters",
            "cannot push along (0.6000, 0.0000, 0.8000)",
        ],
    ),
    (
        "zero_regularization.ron",
        &[
            "zero_regularization.ron:11:37:",
            "allocation.regularization",
            "greater than zero",
        ],
    ),
    (
        "unknown_actuator.ron",
        &[
            "unknown_actuator.ron:11:34:",
            "control.attitude_actuator",
            "`Wheels` or `Thrusters`",
        ],
    ),
];
