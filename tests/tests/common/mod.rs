//! Helpers shared by the end-to-end tests: the workspace root, the built `boresight` binary and
//! the shipped missions.
#![allow(dead_code)]

use serde_json::Value;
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
        "propellant_exceeds_mass.ron",
        &[
            "propellant_exceeds_mass.ron:7:69:",
            "satellites[1].propellant_kg",
            "leaves no dry mass",
        ],
    ),
    (
        "pulse_longer_than_period.ron",
        &[
            "pulse_longer_than_period.ron:10:23:",
            "thrusters_pulse.min_on_s",
            "longer than the control period",
        ],
    ),
    (
        "aero_torque_without_drag.ron",
        &[
            "aero_torque_without_drag.ron:10:31:",
            "perturbations.aero_torque",
            "needs `perturbations.drag`",
        ],
    ),
    (
        "magnetic_dipole_not_finite.ron",
        &[
            "magnetic_dipole_not_finite.ron:8:32:",
            "perturbations.magnetic.dipole_am2",
        ],
    ),
    (
        "chief_drag_without_mass.ron",
        &[
            "chief_drag_without_mass.ron:3:5:",
            "orbit.mass_kg",
            "needs its mass",
        ],
    ),
    (
        "negative_scale_height.ron",
        &[
            "negative_scale_height.ron:10:28:",
            "perturbations.drag.scale_height_m",
            "got -60000",
        ],
    ),
    (
        "latitude_out_of_range.ron",
        &[
            "latitude_out_of_range.ron:4:",
            "target.ground.latitude_deg",
            "between -90 and 90 degrees, got 95",
        ],
    ),
    (
        "malformed_epoch.ron",
        &[
            "malformed_epoch.ron:3:",
            "orbit.epoch_utc",
            "ISO 8601",
            "\"2027-03-21 at noon\"",
        ],
    ),
    (
        "target_crosses_satellite.ron",
        &[
            "target_crosses_satellite.ron:6:5:",
            "target: at t = 2260.",
            "satellite \"Lone\"",
        ],
    ),
    (
        "two_target_kinds.ron",
        &[
            "two_target_kinds.ron:4:5:",
            "target:",
            "exactly one kind of target, got position_m and celestial at once",
        ],
    ),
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
        "budget_window_not_multiple.ron",
        &[
            "budget_window_not_multiple.ron:11:9:",
            "budget.window_s",
            "10.25 s is not a whole number of control periods",
        ],
    ),
    (
        "control_dt_not_multiple.ron",
        &[
            "control_dt_not_multiple.ron:12:9:",
            "sim.control_dt_s",
            "whole number of steps",
        ],
    ),
    (
        "negative_integral_gain.ron",
        &[
            "negative_integral_gain.ron:10:35:",
            "control.attitude_integral.ki",
            "at least zero",
            "-0.01",
        ],
    ),
    (
        "zero_integral_limit.ron",
        &[
            "zero_integral_limit.ron:10:35:",
            "control.attitude_integral.limit_rad",
            "greater than zero",
        ],
    ),
    (
        "unload_stop_not_below_start.ron",
        &[
            "unload_stop_not_below_start.ron:10:44:",
            "wheels.unload.stop_fraction",
            "expected less than start_fraction = 0.3",
        ],
    ),
    (
        "unload_fraction_above_one.ron",
        &[
            "unload_fraction_above_one.ron:10:23:",
            "wheels.unload.start_fraction",
            "at most 1, got 1.5",
        ],
    ),
    (
        "negative_dump_torque.ron",
        &[
            "negative_dump_torque.ron:10:23:",
            "wheels.unload.torque_nm",
            "greater than zero [N·m], got -0.01",
        ],
    ),
    (
        "unload_without_thrusters.ron",
        &[
            "unload_without_thrusters.ron:10:13:",
            "satellites[1].thrusters",
            "no working thruster to unload its wheels",
            "unload: None",
        ],
    ),
    (
        "wheel_momentum_over_limit.ron",
        &[
            "wheel_momentum_over_limit.ron:10:65:",
            "wheels.initial_momentum_nms[1]",
            "between -4 and 4",
            "got 5",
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
        "gyro_scale_factor_too_large.ron",
        &[
            "gyro_scale_factor_too_large.ron:6:48:",
            "sensors.gyro.scale_factor_ppm[1]",
            "between -100000 and 100000 [ppm]",
            "got 250000",
        ],
    ),
    (
        "tracker_misalignment_too_large.ron",
        &[
            "tracker_misalignment_too_large.ron:9:85:",
            "sensors.star_trackers[1].misalignment_arcsec[2]",
            "small-angle: at most 1 degree",
            "got 7200",
        ],
    ),
    (
        "exclusion_angle_out_of_range.ron",
        &[
            "exclusion_angle_out_of_range.ron:8:77:",
            "sensors.star_trackers[0].earth_exclusion_deg",
            "less than 180 [deg]",
            "got 180",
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

pub fn pngs(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    v.sort();
    v
}

/// Width, height and 8-bit RGB pixels of a PNG.
pub fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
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
pub fn pixel_stats(rgb: &[u8]) -> (f64, f64) {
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
pub const MIN_VARIANCE: f64 = 300.0;
pub const MIN_COLOURED: f64 = 0.001;

/// Checks every PNG in `dir` and that report.md links exactly the files that exist there.
pub fn check_report(dir: &Path) -> Vec<String> {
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
        if [".csv", ".json", ".oem", ".aem"]
            .iter()
            .any(|e| data.ends_with(e))
        {
            assert!(links.contains(&data), "report.md does not link {data}");
        }
    }
    names
}

pub fn assert_same_outputs(a: &Path, b: &Path) {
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
        } else if n.ends_with(".oem") || n.ends_with(".aem") {
            // Identical but for the CREATION_DATE line, when the run started.
            let strip = |bytes: &[u8]| {
                let t = String::from_utf8(bytes.to_vec()).unwrap();
                assert_eq!(t.matches("\nCREATION_DATE = ").count(), 1, "{n}");
                t.lines()
                    .filter(|l| !l.starts_with("CREATION_DATE = "))
                    .collect::<Vec<_>>()
                    .join("\n")
            };
            assert_eq!(strip(&x), strip(&y), "{n}");
        } else {
            assert!(x == y, "{n} differs between two runs with the same seed");
        }
    }
}
