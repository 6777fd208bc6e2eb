//! `missions/campaign.ron`, a day's Auto timeline over two sites, a station and a star, end to
//! end: every entry points within 2 arcsec (p95 over every satellite's samples inside it), and
//! summary.json, `plan --json` and the CSV carry the timeline.

mod common;
use common::{batch, boresight, read_json, stderr};

#[test]
fn the_campaign_points_at_every_entry_within_two_arcsec() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("campaign");
    let o = batch("missions/campaign.ron", &out, &["--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary = read_json(&out.join("summary.json"));
    let targets = summary["targets"].as_array().expect("targets with windows");
    assert_eq!(targets.len(), 4);
    for t in targets {
        assert!(!t["windows"].as_array().unwrap().is_empty(), "{t}");
    }
    let entries = summary["timeline"].as_array().expect("a timeline");
    assert!(entries.len() >= 10, "{} entries", entries.len());
    let names: Vec<&str> = entries
        .iter()
        .map(|e| e["target"].as_str().unwrap())
        .collect();
    for site in ["Daejeon", "Kiruna", "Svalbard", "Canopus"] {
        assert!(names.contains(&site), "{site} never chosen: {names:?}");
    }
    let mut last_end = 0.0;
    for e in entries {
        let (from, to) = (e["from_s"].as_f64().unwrap(), e["to_s"].as_f64().unwrap());
        assert!(from >= last_end && to > from, "{e}");
        last_end = to;
        let p95 = e["pointing_arcsec"]["p95"]
            .as_f64()
            .expect("samples in every entry");
        assert!(p95 <= 2.0, "{}: p95 {p95} arcsec", e["target"]);
        assert!(e["delta_v_m_s"].as_f64().unwrap().is_finite());
    }
    // The CSV names the active target at every row.
    let csv = std::fs::read_to_string(out.join("timeseries_A.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|c| *c == "target_index")
        .expect("target_index");
    let seen: std::collections::BTreeSet<String> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(col).unwrap().to_string())
        .collect();
    assert_eq!(seen.len(), 4, "{seen:?}");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("### Timeline"),
        "report.md has no timeline table"
    );
}

#[test]
fn plan_lists_the_windows_and_the_timeline() {
    let o = boresight(&["plan", "missions/campaign.ron", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let plan: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(plan["targets"].as_array().unwrap().len(), 4);
    let entries = plan["timeline"].as_array().unwrap();
    assert!(!entries.is_empty());
    assert!(entries[1]["slew_s"].is_array());
    let o = boresight(&["plan", "missions/campaign.ron"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(
        text.contains("Timeline (") && text.contains("\"Canopus\""),
        "{text}"
    );
}
