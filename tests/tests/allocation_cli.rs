//! End-to-end: thrust allocation as `boresight --batch` reports it.
//!
//! Truth: the field names, verbatim; the default layout and weights of the library;
//! the rotation of the LVLH demand into body axes recomputed here from the CSV quaternion
//! (A(q) of DESIGN.md §1); the delivered force recomputed from the thrust columns and the
//! layout in summary.json.

mod common;

use common::{boresight, read_json, stderr};
use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;

fn run(mission: &str, out: &Path) -> std::process::Output {
    boresight(&["--batch", mission, "--out", out.to_str().unwrap()])
}

/// The CSV as columns by name.
fn columns(path: &Path) -> HashMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols: HashMap<String, Vec<f64>> =
        names.iter().map(|n| (n.clone(), Vec::new())).collect();
    for l in lines {
        for (n, v) in names.iter().zip(l.split(',')) {
            cols.get_mut(n).unwrap().push(v.parse().unwrap());
        }
    }
    cols
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    ]
}

#[test]
fn summary_and_csv_report_the_allocation() {
    let dir = tempfile::tempdir().unwrap();
    let o = run("missions/kr0865904.ron", dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary = read_json(&dir.path().join("summary.json"));
    assert_eq!(summary["attitude_actuator"], "Wheels");
    let layout = boresight_core::allocation::default_layout();
    for s in summary["satellites"].as_array().unwrap() {
        let a = &s["allocation"];
        for key in [
            "solves",
            "clarabel_solves",
            "saturated",
            "failures",
            "max_force_residual_n_when_attainable",
            "propellant_kg",
        ] {
            assert!(a[key].is_number(), "allocation lacks {key}: {a}");
        }
        assert_eq!(a["solves"], 18_001);
        assert_eq!(
            (a["saturated"].as_u64(), a["failures"].as_u64()),
            (Some(0), Some(0))
        );
        assert!(a["max_force_residual_n_when_attainable"].as_f64().unwrap() <= 1e-7);
        assert!(a["propellant_kg"].as_f64().unwrap() > 0.0);
        let w = &s["allocation_weights"];
        let d = boresight_core::allocation::AllocationWeights::default();
        assert_eq!(w["force"].as_f64(), Some(d.force_weight));
        assert_eq!(w["torque"].as_f64(), Some(d.torque_weight));
        assert_eq!(w["fuel"].as_f64(), Some(d.fuel_weight));
        assert_eq!(w["regularization"].as_f64(), Some(d.regularization));
        let thrusters = s["thrusters"].as_array().unwrap();
        assert_eq!(thrusters.len(), 12);
        for (t, l) in thrusters.iter().zip(&layout) {
            assert_eq!(vec3(&t["direction_body"]), <[f64; 3]>::from(l.direction_b));
            assert_eq!(
                vec3(&t["position_body_m"]),
                <[f64; 3]>::from(l.position_b_m)
            );
            assert_eq!(t["max_thrust_n"].as_f64(), Some(l.max_thrust_n));
        }

        let c = columns(&dir.path().join(s["timeseries"].as_str().unwrap()));
        #[allow(clippy::needless_range_loop)] // k indexes a dozen columns at once
        for k in 0..c["t_s"].len() {
            let [q1, q2, q3, q4] = ["q1", "q2", "q3", "q4"].map(|n| c[n][k]);
            let f_h = ["fx_cmd_n", "fy_cmd_n", "fz_cmd_n"].map(|n| c[n][k]);
            let f_b = ["fbx_cmd_n", "fby_cmd_n", "fbz_cmd_n"].map(|n| c[n][k]);
            // Ideal sensing: the body demand is A(q) f_h with the true attitude.
            let a = [
                [
                    q1 * q1 - q2 * q2 - q3 * q3 + q4 * q4,
                    2.0 * (q1 * q2 + q3 * q4),
                    2.0 * (q1 * q3 - q2 * q4),
                ],
                [
                    2.0 * (q1 * q2 - q3 * q4),
                    -q1 * q1 + q2 * q2 - q3 * q3 + q4 * q4,
                    2.0 * (q2 * q3 + q1 * q4),
                ],
                [
                    2.0 * (q1 * q3 + q2 * q4),
                    2.0 * (q2 * q3 - q1 * q4),
                    -q1 * q1 - q2 * q2 + q3 * q3 + q4 * q4,
                ],
            ];
            for r in 0..3 {
                let rotated: f64 = (0..3).map(|i| a[r][i] * f_h[i]).sum();
                assert!(
                    (rotated - f_b[r]).abs() <= 1e-12,
                    "row {k}: {rotated} vs {}",
                    f_b[r]
                );
            }
            assert_eq!(
                ["tbx_cmd_nm", "tby_cmd_nm", "tbz_cmd_nm"].map(|n| c[n][k]),
                [0.0; 3]
            );
            // The thrusts deliver the body demand.
            let mut delivered = [0.0; 3];
            for (j, l) in layout.iter().enumerate() {
                let f = c[&format!("thr_{j}_n")][k];
                assert!((0.0..=1.0).contains(&f));
                for (d, u) in delivered.iter_mut().zip(l.direction_b.iter()) {
                    *d += u * f;
                }
            }
            for (d, fb) in delivered.iter().zip(f_b) {
                assert!((d - fb).abs() <= 1e-7, "row {k}");
            }
        }
    }
}

#[test]
fn a_written_layout_and_weights_are_the_ones_used() {
    let dir = tempfile::tempdir().unwrap();
    let o = run("missions/all_fields.ron", dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary = read_json(&dir.path().join("summary.json"));
    assert_eq!(summary["attitude_actuator"], "Thrusters");
    let delta = &summary["satellites"][3];
    assert_eq!(delta["isp_s"].as_f64(), Some(70.0));
    let t0 = &delta["thrusters"][0];
    assert_eq!(vec3(&t0["position_body_m"]), [-0.4, 0.4, 0.0]);
    assert_eq!(t0["max_thrust_n"].as_f64(), Some(0.5));
    let w = &delta["allocation_weights"];
    assert_eq!(
        [
            w["force"].as_f64(),
            w["torque"].as_f64(),
            w["fuel"].as_f64(),
            w["regularization"].as_f64()
        ],
        [Some(2.0), Some(3.0), Some(1e-7), Some(1e-9)]
    );
    // The others keep the default layout.
    assert_eq!(
        summary["satellites"][0]["thrusters"][0]["max_thrust_n"].as_f64(),
        Some(1.0)
    );
}

#[test]
fn a_degraded_satellite_warns_saturates_and_never_fires_a_failed_thruster() {
    let dir = tempfile::tempdir().unwrap();
    let o = run("missions/kr0865904_degraded.ron", dir.path());
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("satellite \"B\"")
            && err.contains("0, 1, 4, 7")
            && err.contains("(1.0000, 0.0000, 0.0000)"),
        "{err}"
    );
    let summary = read_json(&dir.path().join("summary.json"));
    let b = &summary["satellites"][1];
    assert!(b["allocation"]["saturated"].as_u64().unwrap() > 0);
    let c = columns(&dir.path().join("timeseries_B.csv"));
    for j in [0, 1, 4, 7] {
        assert!(
            c[&format!("thr_{j}_n")].iter().all(|f| *f == 0.0),
            "thruster {j} fired"
        );
    }
    assert_eq!(summary["warnings"].as_array().unwrap().len(), 1);
}
