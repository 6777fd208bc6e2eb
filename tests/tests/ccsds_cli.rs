//! The CCSDS OEM and AEM files of `--batch` (issue: CCSDS export), read back and checked
//! against independent truth:
//!
//! * **Round trip**: every satellite's OEM position to 1 mm and velocity to 1 µm/s, and its
//!   AEM attitude matrix to 1e-9, against the CSV's LVLH state composed here with the chief's
//!   GCRF state by this file's own formulas (the chief integrated here under J2 by RK4, LVLH
//!   built from its r and v, `ω_hn = [0, (r/h)(a_J2 · ĥ), h/r²]`), on a ground target with J2.
//! * **Frames**: the chief of a circular Keplerian orbit against the orbit elements' closed
//!   form to 1 mm.
//! * **Readers**: the Python OEM parser `oem` and the CCSDS NDM parser `ccsds-ndm`
//!   (`tests/ccsds_readers.py`), run with `$BORESIGHT_PYTHON` (which `.ci/run` sets up); without
//!   it the test says so and passes unless `BORESIGHT_REQUIRE_READERS` is set.
//! * **Versions and bad input**: `V1` writes `ATTITUDE_DIR` and `QUATERNION_TYPE`, `None`
//!   writes nothing, an `OBJECT_ID` KVN forbids is a located error, and a name it forbids is
//!   written with `_` and a warning.

mod common;

use common::{batch, root, stderr};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::path::Path;

const MU: f64 = 3.986004418e14;
const J2: f64 = 1.08262668e-3;
const RE: f64 = 6_378_137.0;

/// A three-satellite formation on the 500 km sun-synchronous orbit of `ground_pass.ron`
/// tracking Daejeon, with `extra` fields.
fn mission(extra: &str, satellite_a: &str) -> String {
    format!(
        r#"Mission(
    name: "CCSDS round trip",
    orbit: (radius_m: 6878137.0, inclination_deg: 97.4, raan_deg: 149.6, arg_latitude_deg: 35.8,
            epoch_utc: "2027-03-21T01:30:00Z"),
    target: (name: "Daejeon", ground: (latitude_deg: 36.37, longitude_deg: 127.36, altitude_m: 80.0)),
    satellites: [
        (name: "A", position_m: (86.60254037844386, 0.0, -50.0){satellite_a}),
        (name: "B", position_m: (-86.60254037844386, 0.0, -50.0)),
        (name: "C", position_m: (0.0, 0.0, 100.0)),
    ],
    maneuver_s: 300.0,
    sim: (duration_s: 600.0, output_interval_s: 10.0),
    {extra}
)
"#
    )
}

fn run(dir: &Path, text: &str) -> std::process::Output {
    let file = dir.join("m.ron");
    std::fs::write(&file, text).unwrap();
    batch(file.to_str().unwrap(), &dir.join("out"), &[])
}

/// One parsed message: its keywords, and its data lines (epoch, numbers).
struct Kvn {
    keys: HashMap<String, String>,
    data: Vec<(String, Vec<f64>)>,
}

fn parse(path: &Path) -> Kvn {
    let text = std::fs::read_to_string(path).unwrap();
    let mut keys = HashMap::new();
    let mut data = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if line.is_empty()
            || line.starts_with("COMMENT")
            || ["META_START", "META_STOP", "DATA_START", "DATA_STOP"].contains(&line)
        {
            continue;
        }
        if let Some((k, v)) = line.split_once(" = ") {
            keys.insert(k.to_string(), v.to_string());
        } else {
            let mut it = line.split_whitespace();
            let epoch = it.next().unwrap().to_string();
            data.push((epoch, it.map(|v| v.parse().unwrap()).collect()));
        }
    }
    Kvn { keys, data }
}

/// The CSV's rows: `t_s`, position, velocity and attitude (LVLH).
fn csv(path: &Path) -> Vec<[f64; 11]> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let cols = [
        "t_s", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s", "q1", "q2", "q3", "q4",
    ]
    .map(at);
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            cols.map(|c| v[c])
        })
        .collect()
}

/// The circular orbit's state at `t` from its elements, in closed form.
fn circular(t: f64) -> (Vector3<f64>, Vector3<f64>) {
    let (r, i, raan, u0) = (
        6_878_137.0_f64,
        97.4_f64.to_radians(),
        149.6_f64.to_radians(),
        35.8_f64.to_radians(),
    );
    let n = (MU / r.powi(3)).sqrt();
    let u = u0 + n * t;
    let (so, co) = raan.sin_cos();
    let (si, ci) = i.sin_cos();
    let (su, cu) = u.sin_cos();
    let p = Vector3::new(co * cu - so * su * ci, so * cu + co * su * ci, su * si);
    let q = Vector3::new(-co * su - so * cu * ci, -so * su + co * cu * ci, cu * si);
    (r * p, r * n * q)
}

fn j2(r: &Vector3<f64>) -> Vector3<f64> {
    let rn = r.norm();
    let z2 = (r.z / rn).powi(2);
    let k = -1.5 * J2 * MU * RE * RE / rn.powi(5);
    Vector3::new(
        r.x * (1.0 - 5.0 * z2),
        r.y * (1.0 - 5.0 * z2),
        r.z * (3.0 - 5.0 * z2),
    ) * k
}

/// The chief under point mass and J2 at the times `ts` (ascending, from 0), by RK4 at 0.25 s.
fn chief_j2(ts: &[f64]) -> Vec<(Vector3<f64>, Vector3<f64>)> {
    let f = |r: &Vector3<f64>, v: &Vector3<f64>| (*v, -MU * r / r.norm().powi(3) + j2(r));
    let (mut r, mut v) = circular(0.0);
    let (mut t, h) = (0.0, 0.25);
    ts.iter()
        .map(|&target| {
            while t < target - 1e-9 {
                let (k1r, k1v) = f(&r, &v);
                let (k2r, k2v) = f(&(r + k1r * h / 2.0), &(v + k1v * h / 2.0));
                let (k3r, k3v) = f(&(r + k2r * h / 2.0), &(v + k2v * h / 2.0));
                let (k4r, k4v) = f(&(r + k3r * h), &(v + k3v * h));
                r += (k1r + 2.0 * k2r + 2.0 * k3r + k4r) * h / 6.0;
                v += (k1v + 2.0 * k2v + 2.0 * k3v + k4v) * h / 6.0;
                t += h;
            }
            (r, v)
        })
        .collect()
}

/// LVLH of a chief at `r`, `v` with perturbing acceleration `a_p`: `dcm_nh` (columns x̂, ŷ,
/// ẑ) and `ω_hn` in H.
fn lvlh(r: &Vector3<f64>, v: &Vector3<f64>, a_p: &Vector3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let y = r.normalize();
    let hv = r.cross(v);
    let z = hv.normalize();
    let x = y.cross(&z);
    let h = hv.norm();
    let rn = r.norm();
    (
        Matrix3::from_columns(&[x, y, z]),
        Vector3::new(0.0, rn / h * a_p.dot(&z), h / (rn * rn)),
    )
}

/// `A(q)` of a scalar-last quaternion, reference → body.
fn attitude(q: &[f64]) -> Matrix3<f64> {
    let (v, s) = (Vector3::new(q[0], q[1], q[2]), q[3]);
    Matrix3::identity() * (s * s - v.dot(&v)) + 2.0 * v * v.transpose() - 2.0 * s * v.cross_matrix()
}

/// `2027-03-21T01:30:00` plus `t` seconds (within the hour).
fn label(t: f64) -> String {
    let s = 1800.0 + t;
    format!(
        "2027-03-21T01:{:02}:{:09.6}",
        (s / 60.0).floor() as u32,
        s % 60.0
    )
}

#[test]
fn oem_and_aem_round_trip_on_a_moving_target_with_j2() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(dir.path(), &mission("perturbations: (j2: true),", ""));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = dir.path().join("out");
    let chief = parse(&out.join("chief.oem"));
    let times: Vec<f64> = (0..=60).map(|k| k as f64 * 10.0).collect();
    let truth = chief_j2(&times);
    assert_eq!(chief.data.len(), times.len());
    for ((epoch, v), (t, (r, vel))) in chief.data.iter().zip(times.iter().zip(&truth)) {
        assert_eq!(epoch, &label(*t));
        let r_oem = Vector3::new(v[0], v[1], v[2]) * 1e3;
        let v_oem = Vector3::new(v[3], v[4], v[5]) * 1e3;
        assert!(
            (r_oem - r).norm() < 1e-3,
            "chief at {t}: {}",
            (r_oem - r).norm()
        );
        assert!((v_oem - vel).norm() < 1e-6, "chief at {t}");
    }
    for name in ["A", "B", "C"] {
        let oem = parse(&out.join(format!("{name}.oem")));
        let aem = parse(&out.join(format!("{name}.aem")));
        let rows = csv(&out.join(format!("timeseries_{name}.csv")));
        assert_eq!(oem.keys["CCSDS_OEM_VERS"], "2.0");
        assert_eq!(aem.keys["CCSDS_AEM_VERS"], "2.0");
        for (k, v) in [
            ("OBJECT_NAME", name),
            ("OBJECT_ID", name),
            ("CENTER_NAME", "EARTH"),
            ("REF_FRAME", "GCRF"),
            ("TIME_SYSTEM", "UTC"),
            ("ORIGINATOR", "BORESIGHT"),
            ("INTERPOLATION", "LAGRANGE"),
            ("INTERPOLATION_DEGREE", "5"),
            ("START_TIME", &label(0.0)),
            ("STOP_TIME", &label(600.0)),
        ] {
            assert_eq!(oem.keys[k], v, "{name}.oem {k}");
        }
        for (k, v) in [
            ("REF_FRAME_A", "GCRF"),
            ("REF_FRAME_B", "SC_BODY_1"),
            ("ATTITUDE_TYPE", "QUATERNION"),
        ] {
            assert_eq!(aem.keys[k], v, "{name}.aem {k}");
        }
        assert!(
            !aem.keys.contains_key("QUATERNION_TYPE") && !aem.keys.contains_key("ATTITUDE_DIR")
        );
        assert_eq!(rows.len(), times.len());
        let mut worst = [0.0f64; 3];
        for (k, row) in rows.iter().enumerate() {
            let (rc, vc) = truth[k];
            let (dcm_nh, w) = lvlh(&rc, &vc, &j2(&rc));
            let r_h = Vector3::new(row[1], row[2], row[3]);
            let v_h = Vector3::new(row[4], row[5], row[6]);
            let r = rc + dcm_nh * r_h;
            let v = vc + dcm_nh * (v_h + w.cross(&r_h));
            let (e, s) = &oem.data[k];
            assert_eq!(e, &label(row[0]));
            assert_eq!(&aem.data[k].0, e);
            let dr = (Vector3::new(s[0], s[1], s[2]) * 1e3 - r).norm();
            let dv = (Vector3::new(s[3], s[4], s[5]) * 1e3 - v).norm();
            let q = &aem.data[k].1;
            assert!(q[3] >= 0.0);
            let a = attitude(q);
            let expected = attitude(&row[7..11]) * dcm_nh.transpose();
            let dq = (a - expected).abs().max();
            worst = [worst[0].max(dr), worst[1].max(dv), worst[2].max(dq)];
        }
        eprintln!(
            "{name}: worst position {:.2e} m, velocity {:.2e} m/s, attitude matrix {:.2e}",
            worst[0], worst[1], worst[2]
        );
        assert!(worst[0] < 1e-3, "{name}: position {} m", worst[0]);
        assert!(worst[1] < 1e-6, "{name}: velocity {} m/s", worst[1]);
        assert!(worst[2] < 1e-9, "{name}: attitude {}", worst[2]);
    }
    readers(&out, &["oem", "aem"]);
}

#[test]
fn the_chief_of_a_keplerian_orbit_is_its_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(dir.path(), &mission("", ""));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = dir.path().join("out");
    let chief = parse(&out.join("chief.oem"));
    let text = std::fs::read_to_string(out.join("chief.oem")).unwrap();
    assert!(text.contains("COMMENT Perturbations flown: none"), "{text}");
    assert!(text.contains("mission \"CCSDS round trip\""));
    for (k, (epoch, v)) in chief.data.iter().enumerate() {
        let t = k as f64 * 10.0;
        assert_eq!(epoch, &label(t));
        let (r, vel) = circular(t);
        let dr = (Vector3::new(v[0], v[1], v[2]) * 1e3 - r).norm();
        let dv = (Vector3::new(v[3], v[4], v[5]) * 1e3 - vel).norm();
        assert!(dr < 1e-3, "t {t}: {dr} m");
        assert!(dv < 1e-6, "t {t}: {dv} m/s");
    }
    assert_eq!(chief.data.len(), 61);
}

#[test]
fn v1_writes_gmat_keywords_and_none_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(dir.path(), &mission("report: (ccsds: V1),", ""));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = dir.path().join("out");
    let aem = parse(&out.join("A.aem"));
    assert_eq!(aem.keys["CCSDS_AEM_VERS"], "1.0");
    assert_eq!(aem.keys["ATTITUDE_DIR"], "A2B");
    assert_eq!(aem.keys["QUATERNION_TYPE"], "LAST");
    assert_eq!(parse(&out.join("A.oem")).keys["CCSDS_OEM_VERS"], "1.0");
    // No Python reader takes AEM 1.0 KVN (ccsds-ndm identifies only version 2 messages).
    readers(&out, &["oem"]);

    let dir = tempfile::tempdir().unwrap();
    let o = run(
        dir.path(),
        &mission("report: (ccsds: None),", ", ccsds_id: \"2027-001A\""),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let names: Vec<String> = std::fs::read_dir(dir.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(
        names
            .iter()
            .all(|n| !n.ends_with(".oem") && !n.ends_with(".aem")),
        "{names:?}"
    );
    assert!(names.iter().any(|n| n == "timeseries_A.csv"));
}

#[test]
fn ccsds_id_is_the_object_id_and_kvn_forbidden_ids_are_located_errors() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(dir.path(), &mission("", ", ccsds_id: \"2027-001A\""));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = dir.path().join("out");
    for f in ["A.oem", "A.aem"] {
        let m = parse(&out.join(f));
        assert_eq!(m.keys["OBJECT_ID"], "2027-001A");
        assert_eq!(m.keys["OBJECT_NAME"], "A");
    }
    assert_eq!(parse(&out.join("B.oem")).keys["OBJECT_ID"], "B");

    let dir = tempfile::tempdir().unwrap();
    let text = mission("", ", ccsds_id: \"SAT\\u{e9}\"");
    let o = run(dir.path(), &text);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let line = text.lines().position(|l| l.contains("ccsds_id")).unwrap() + 1;
    let col = text
        .lines()
        .nth(line - 1)
        .unwrap()
        .find("ccsds_id")
        .unwrap()
        + 1;
    let e = stderr(&o);
    assert!(
        e.contains(&format!("m.ron:{line}:{col}: satellites[0].ccsds_id"))
            && e.contains("U+00E9")
            && e.contains("OBJECT_ID"),
        "{e}"
    );
    assert!(!dir.path().join("out").exists(), "nothing is written");

    // A name KVN cannot carry: written with `_` for what it forbids, and a warning that says
    // so and how to choose the OBJECT_ID.
    let dir = tempfile::tempdir().unwrap();
    let text = mission("", "").replace("(name: \"B\"", "(name: \"B\\u{3b2}\"");
    let o = run(dir.path(), &text);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("satellites[1].name") && e.contains("satellites[1].ccsds_id"),
        "{e}"
    );
    let b = parse(&dir.path().join("out").join("B_.oem"));
    assert_eq!(b.keys["OBJECT_NAME"], "B_");
    assert_eq!(b.keys["OBJECT_ID"], "B_");
    // ... and no warning without CCSDS files.
    let text = text.replace("sim: (", "report: (ccsds: None),\n    sim: (");
    let o = run(dir.path(), &text);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("ccsds_id"), "{}", stderr(&o));
}

/// The third-party readers on every CCSDS file in `out` ending in one of `extensions` (see the
/// module docs).
fn readers(out: &Path, extensions: &[&str]) {
    let python = match std::env::var("BORESIGHT_PYTHON") {
        Ok(p) if !p.is_empty() => p,
        _ => {
            assert!(
                std::env::var_os("BORESIGHT_REQUIRE_READERS").is_none(),
                "BORESIGHT_REQUIRE_READERS is set but BORESIGHT_PYTHON is not"
            );
            eprintln!(
                "note: BORESIGHT_PYTHON is not set: the third-party CCSDS readers are not run (.ci/run runs them)"
            );
            return;
        }
    };
    let mut files: Vec<String> = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().path().to_string_lossy().into_owned())
        .filter(|p| extensions.iter().any(|e| p.ends_with(&format!(".{e}"))))
        .collect();
    files.sort();
    let o = std::process::Command::new(python)
        .arg(root().join("tests/ccsds_readers.py"))
        .args(&files)
        .output()
        .expect("the readers' Python runs");
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success(), "{said}");
    assert_eq!(said.matches(" ok").count(), files.len(), "{said}");
}
