//! The workbench without a terminal: the update function (message in, state out) and every
//! screen drawn into a `TestBackend` and compared with its insta snapshot.
//!
//! Truth for the numbers on screen: DESIGN.md's worked example (patent ¶109), q_d,A =
//! (0.162528792, −0.281508125, 0.888073834, 0.325057584), κ = 54.7356103°, γ = 30°, slew from
//! LVLH-aligned 142.0619°.

use super::prompt::PromptKind;
use super::sensor_fields::SensorField;
use super::*;
use crate::mission;
use crate::mission::Sensing;
use boresight_core::planner;
use boresight_core::scenario::Scenario;
use boresight_core::sim::Simulation;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};
use std::sync::Arc;

/// The workbench as it opens without a file: the built-in mission, the patent's formation on
/// seed 2's sensors and the estimate.
fn patent() -> App {
    let m = mission::parse(crate::mission::builtin::TEXT, "patent").expect("built-in mission");
    App::new(m, None)
}

/// The patent's mission with ideal sensing and no sensors, `missions/kr0865904.ron`.
fn ideal_patent() -> App {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let m = mission::load(&root.join("missions/kr0865904.ron")).expect("mission");
    App::new(m, Some("missions/kr0865904.ron".into()))
}

fn key(c: KeyCode) -> KeyEvent {
    KeyEvent::new(c, KeyModifiers::NONE)
}

/// Sends keys through the key map and the update function, as the loop does.
fn press(app: &mut App, rt: &mut Runtime, keys: &str) {
    for c in keys.chars() {
        if let Some(msg) = key_message(app, key(KeyCode::Char(c))) {
            rt.dispatch(app, msg);
        }
    }
}

fn press_code(app: &mut App, rt: &mut Runtime, code: KeyCode) {
    if let Some(msg) = key_message(app, key(code)) {
        rt.dispatch(app, msg);
    }
}

/// Presses `open` (keys that open a prompt), clears the prompt, types `text` and presses
/// Enter.
fn answer(app: &mut App, rt: &mut Runtime, open: &str, text: &str) {
    press(app, rt, open);
    while matches!(&app.overlay, Overlay::Prompt(p) if !p.text().is_empty()) {
        press_code(app, rt, KeyCode::Backspace);
    }
    press(app, rt, text);
    press_code(app, rt, KeyCode::Enter);
}

fn screen(app: &App, w: u16, h: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(w, h)).expect("test terminal");
    terminal
        .draw(|f| draw(app, f))
        .expect("draw into the test backend");
    terminal.backend().to_string()
}

/// A finished run of `app`'s mission, shortened to `duration_s`, with the wall clock zeroed so
/// that screens repeat exactly.
fn finished_run(app: &mut App, duration_s: f64) {
    let mut mission = app.mission.clone();
    mission.sim.duration_s = duration_s;
    let scenario = Scenario::new(mission).expect("scenario");
    let record = Simulation::new(&scenario).run().expect("run");
    let results = worker::results(
        Arc::new(scenario),
        Arc::new(record),
        app.label(),
        true,
        duration_s,
        0.0,
    );
    app.run = RunStatus::Running {
        t_s: duration_s,
        duration_s,
        cancelling: false,
    };
    update(app, Msg::RunFinished(Ok(Box::new(results))));
}

#[test]
fn the_patent_example_opens_with_the_worked_example_commands() {
    let app = patent();
    let plan = app.preview.plan.as_ref().expect("plan");
    let q = plan.satellites[0].q_bh_cmd.to_array();
    let truth = [0.162528792, -0.281508125, 0.888073834, 0.325057584];
    for k in 0..4 {
        assert!((q[k] - truth[k]).abs() < 5e-10, "q_d,A[{k}] = {}", q[k]);
    }
    let text = screen(&app, 120, 40);
    assert!(text.contains(" 0.162528792 -0.281508125  0.888073834  0.325057584"));
    assert!(text.contains("54.7356103°"));
    assert!(text.contains("142.0619°"));
    assert!(text.contains("30.0000000°"));
}

#[test]
fn nudging_moves_the_selection_by_the_step_and_replans() {
    let mut app = patent();
    let mut rt = Runtime::default();
    let before = app.preview.plan.as_ref().expect("plan").satellites[0].q_bh_cmd;
    press(&mut app, &mut rt, "x");
    assert_eq!(
        app.mission.satellites[0].position_m[0],
        86.60254037844386 + 1.0
    );
    assert!(app.is_modified());
    let after = app.preview.plan.as_ref().expect("plan").satellites[0].q_bh_cmd;
    assert_ne!(before, after);
    // A larger step, then minus y: 10 m down.
    press(&mut app, &mut rt, "]Y");
    assert_eq!(app.step_m(), 10.0);
    assert_eq!(app.mission.satellites[0].position_m[1], -10.0);
    // In the geometry view the arrows move in the projection's plane: x-z, up is +z.
    press_code(&mut app, &mut rt, KeyCode::Tab);
    assert_eq!(app.focus, Focus::Geometry);
    press(&mut app, &mut rt, "p");
    press_code(&mut app, &mut rt, KeyCode::Up);
    assert_eq!(app.mission.satellites[0].position_m[2], -40.0);
    // PgUp moves towards the viewer: in x-z that is −y.
    press_code(&mut app, &mut rt, KeyCode::PageUp);
    assert_eq!(app.mission.satellites[0].position_m[1], -20.0);
    press_code(&mut app, &mut rt, KeyCode::PageDown);
    // Undo three times (the PgUp/PgDn pair is two more) returns to the file's mission: no longer modified; redo comes back.
    press(&mut app, &mut rt, "uuuuu");
    assert!(!app.is_modified());
    assert_eq!(
        app.preview.plan.as_ref().expect("plan").satellites[0].q_bh_cmd,
        before
    );
    press(&mut app, &mut rt, "U");
    assert_eq!(app.mission.satellites[0].position_m[0], 87.60254037844386);
}

#[test]
fn typed_coordinates_are_applied_exactly_and_bad_ones_refused() {
    let mut app = patent();
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "jc");
    assert_eq!(app.selected, 1);
    assert!(matches!(&app.overlay, Overlay::Prompt(p) if p.kind == PromptKind::Coordinates));
    // Clear the prefilled text and type a new position.
    answer(&mut app, &mut rt, "", "-80, 5.5, -45");
    assert_eq!(app.overlay, Overlay::None);
    assert_eq!(app.mission.satellites[1].position_m, [-80.0, 5.5, -45.0]);
    // Two numbers, or a NaN, keep the prompt open with the reason and change nothing.
    for bad in ["1, 2", "1, nan, 2", "1, x, 2"] {
        press(&mut app, &mut rt, "c");
        answer(&mut app, &mut rt, "", bad);
        match &app.overlay {
            Overlay::Prompt(p) => assert!(p.error.is_some(), "{bad}"),
            other => panic!("{bad}: prompt closed: {other:?}"),
        }
        press_code(&mut app, &mut rt, KeyCode::Esc);
        assert_eq!(app.mission.satellites[1].position_m, [-80.0, 5.5, -45.0]);
    }
}

#[test]
fn collinear_satellites_are_an_inline_error_and_the_app_keeps_going() {
    let mut app = patent();
    let mut rt = Runtime::default();
    // C onto the line through A and B.
    answer(&mut app, &mut rt, "jjc", "0, 0, -50");
    let e = app.preview.plan.as_ref().expect_err("degenerate");
    assert!(e.contains("collinear"), "{e}");
    assert!(screen(&app, 120, 40).contains("degenerate geometry (collinear)"));
    // A run is refused with the reason; undo brings the preview back.
    press(&mut app, &mut rt, "r");
    assert_eq!(app.run, RunStatus::Idle);
    assert!(
        app.message
            .as_ref()
            .is_some_and(|m| m.1.contains("cannot run"))
    );
    press(&mut app, &mut rt, "u");
    assert!(app.preview.plan.is_ok());
}

#[test]
fn gains_that_break_eq40_warn() {
    let mut app = patent();
    let mut rt = Runtime::default();
    assert!(app.preview.warnings.is_empty());
    // K_q ∝ J (the default inertia 10, 12, 8) breaks eq 40.
    answer(&mut app, &mut rt, "g", "1, 1.2, 0.8");
    assert_eq!(app.mission.control.kq, [1.0, 1.2, 0.8]);
    assert_eq!(app.preview.warnings.len(), 3);
    assert!(app.preview.warnings[0].contains("eq 40 fails for A"));
    // A zero gain is refused.
    answer(&mut app, &mut rt, "g", "0, 1, 1");
    assert!(
        matches!(&app.overlay, Overlay::Prompt(p) if p.error.as_deref().is_some_and(|e| e.contains("control.kq[0]") && e.contains("greater than zero")))
    );
}

#[test]
fn adding_and_deleting_satellites() {
    let mut app = patent();
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "a");
    assert_eq!(app.mission.satellites.len(), 4);
    assert_eq!(app.mission.satellites[1].name, "S4");
    assert_eq!(app.selected, 1);
    // Between A and B, at A's distance (100 m) from the centroid: (0, 0, −100).
    let p = nalgebra::Vector3::from(app.mission.satellites[1].position_m);
    assert!(
        (p - nalgebra::Vector3::new(0.0, 0.0, -100.0)).norm() < 1e-9,
        "{p}"
    );
    assert!(app.preview.plan.is_ok());
    press(&mut app, &mut rt, "d");
    assert_eq!(app.mission.satellites.len(), 3);
    assert!(!app.is_modified());
    // The target cannot be deleted, nor the last satellite.
    press(&mut app, &mut rt, "t");
    press(&mut app, &mut rt, "d");
    assert_eq!(app.mission.satellites.len(), 3);
    press(&mut app, &mut rt, "kdd");
    assert_eq!(app.mission.satellites.len(), 1);
    press(&mut app, &mut rt, "d");
    assert_eq!(app.mission.satellites.len(), 1);
    assert!(
        app.message
            .as_ref()
            .is_some_and(|m| m.1.contains("last satellite"))
    );
}

#[test]
fn quitting_with_unsaved_changes_asks_first() {
    let mut app = patent();
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "q");
    assert!(app.quit, "nothing to save: quits at once");
    let mut app = patent();
    press(&mut app, &mut rt, "xq");
    assert!(!app.quit);
    assert_eq!(app.overlay, Overlay::Unsaved(Pending::Quit));
    press_code(&mut app, &mut rt, KeyCode::Esc);
    assert_eq!(app.overlay, Overlay::None);
    press(&mut app, &mut rt, "qd");
    assert!(app.quit, "discarded");
    // Ctrl-C is quit too, with the same question.
    let mut app = patent();
    press(&mut app, &mut rt, "x");
    let msg = key_message(
        &app,
        KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL),
    );
    rt.dispatch(&mut app, msg.expect("ctrl-c"));
    assert_eq!(app.overlay, Overlay::Unsaved(Pending::Quit));
}

#[test]
fn save_as_writes_atomically_and_reads_back_to_the_same_mission() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("edited.ron");
    let mut app = patent();
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "xs");
    // The built-in mission has no file: `s` asks for a name.
    assert!(matches!(&app.overlay, Overlay::Prompt(p) if p.kind == PromptKind::SaveAs));
    answer(&mut app, &mut rt, "", &path.display().to_string());
    assert!(!app.is_modified(), "{:?}", app.message);
    assert_eq!(app.path.as_deref(), Some(path.as_path()));
    let loaded = mission::load(&path).expect("saved file loads");
    assert_eq!(loaded, app.mission);
    assert_eq!(loaded.satellites[0].position_m[0], 87.60254037844386);
    // No temporary file is left behind.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("edited.ron")]);
    // Save As onto another existing file asks before replacing it and keeps a .bak.
    let other = dir.path().join("other.ron");
    std::fs::write(&other, "// mine\n").expect("write");
    answer(&mut app, &mut rt, "S", &other.display().to_string());
    assert_eq!(app.overlay, Overlay::Overwrite(other.clone()));
    press(&mut app, &mut rt, "y");
    assert_eq!(mission::load(&other).expect("replaced"), app.mission);
    let bak = dir.path().join("other.ron.bak");
    assert_eq!(std::fs::read_to_string(bak).expect("backup"), "// mine\n");
}

#[test]
fn opening_a_file_replaces_the_mission_and_a_bad_one_is_an_error() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut app = patent();
    let mut rt = Runtime::default();
    let path = root.join("missions/hexagon6_nadir.ron");
    rt.dispatch(&mut app, Msg::Open);
    rt.dispatch(
        &mut app,
        Msg::Opened(
            mission::load(&path)
                .map(|m| (Box::new(m), path.clone()))
                .map_err(|e| e.to_string()),
        ),
    );
    assert_eq!(app.mission.satellites.len(), 6);
    assert!(!app.is_modified());
    // Through the prompt and the runtime: a missing file is an error message.
    answer(&mut app, &mut rt, "o", "no/such/file.ron");
    let (_, text) = app.message.clone().expect("message");
    assert!(
        text.contains("no/such/file.ron") && text.contains("cannot read"),
        "{text}"
    );
    assert_eq!(app.mission.satellites.len(), 6);
}

#[test]
fn a_background_run_reports_progress_and_can_be_cancelled() {
    let mut app = patent();
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "r");
    assert!(matches!(app.run, RunStatus::Running { .. }));
    // The UI thread is free: keys still work while the worker runs.
    press(&mut app, &mut rt, "j");
    assert_eq!(app.selected, 1);
    press_code(&mut app, &mut rt, KeyCode::Esc);
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while app.results.last.is_none() && std::time::Instant::now() < deadline {
        rt.wait(&mut app, std::time::Duration::from_millis(100));
    }
    let r = app.results.last.as_ref().expect("results after cancel");
    assert_eq!(app.run, RunStatus::Idle);
    assert_eq!(app.screen, Screen::Results);
    // Cancelled at once, or finished first on a fast machine: either way consistent.
    assert!(r.simulated_s <= 9000.0);
    assert_eq!(r.complete, r.simulated_s == 9000.0);
    assert_eq!(r.rows.len(), 3);
}

#[test]
fn export_writes_the_batch_report() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("report");
    let mut app = patent();
    let mut rt = Runtime::default();
    finished_run(&mut app, 60.0);
    press(&mut app, &mut rt, "e");
    assert!(matches!(&app.overlay, Overlay::Prompt(p) if p.text() == "boresight-report"));
    answer(&mut app, &mut rt, "", &out.display().to_string());
    assert!(app.exporting);
    assert!(rt.wait(&mut app, std::time::Duration::from_secs(120)));
    assert!(!app.exporting);
    let (_, text) = app.message.clone().expect("message");
    assert!(text.starts_with("exported"), "{text}");
    for f in [
        "report.md",
        "summary.json",
        "pointing_error.png",
        "timeseries_A.csv",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("read"))
            .expect("json");
    assert_eq!(summary["complete"], true);
    assert_eq!(summary["duration_s"], 60.0);
}

#[test]
fn the_loop_runs_on_a_test_backend_until_quit() {
    let mut app = patent();
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).expect("terminal");
    let keys = [KeyCode::Char('x'), KeyCode::Char('q'), KeyCode::Char('d')];
    let mut input = Scripted(keys.iter().map(|c| Event::Key(key(*c))).collect());
    run_loop(&mut terminal, &mut app, &mut input, &mut Runtime::default()).expect("loop");
    assert!(app.quit);
    assert_eq!(app.mission.satellites[0].position_m[0], 87.60254037844386);
}

#[test]
fn a_far_target_starts_the_view_zoomed_on_the_formation() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let m = mission::load(&root.join("missions/hexagon6_nadir.ron")).expect("mission");
    // The ground site is 822 km away, the formation 500 m across: zoomed on the formation,
    // with the target labelled where its lines of sight leave the view.
    let mut app = App::new(m, None);
    assert!(!app.geometry.fit_target);
    assert!(screen(&app, 120, 40).contains("(822.1 km away)"));
    update(&mut app, Msg::ToggleFit);
    assert!(app.geometry.fit_target);
    assert!(!screen(&app, 120, 40).contains("km away"));
    // The patent's target is 173 m from a 100 m formation: both in view.
    assert!(patent().geometry.fit_target);
}

#[test]
fn a_crowded_formation_names_only_the_selected_satellite() {
    let mut text = String::from(
        "Mission(name: \"ring\", orbit: (radius_m: 7e6), target: (position_m: (300.0, -900.0, 400.0)), satellites: [",
    );
    for k in 0..40 {
        let a = f64::from(k) * std::f64::consts::TAU / 40.0;
        text.push_str(&format!(
            "(name: \"R{k}\", position_m: ({}, 0.0, {})),",
            200.0 * a.cos(),
            200.0 * a.sin()
        ));
    }
    text.push_str("])");
    let mut app = App::new(mission::parse(&text, "ring").expect("mission"), None);
    app.selected = 7;
    let shown = screen(&app, 120, 40);
    // The table lists R0 …; the view names R7 alone.
    let view: String = shown
        .lines()
        .map(|l| l.chars().skip(72).collect::<String>())
        .collect();
    assert!(view.contains("[R7]"), "{shown}");
    assert!(!view.contains("R8"), "{shown}");
}

#[test]
fn the_help_lists_every_key() {
    let app = patent();
    let help: Vec<&str> = help::KEYS
        .iter()
        .flat_map(|(keys, _)| keys.split_whitespace())
        .collect();
    let mut mapped = 0;
    for c in ' '..='~' {
        if key_message(&app, key(KeyCode::Char(c))).is_some() {
            mapped += 1;
            let listed = help
                .iter()
                .any(|k| *k == c.to_string() || (*k == "hjkl" && "hjkl".contains(c)));
            assert!(listed, "key {c:?} is mapped but not in the help");
        }
    }
    assert!(mapped >= 25, "{mapped} keys mapped");
}

/// The patent's finished run with its table replaced by `n` made-up satellites `S000` …: final
/// pointing error a permutation of 1 … n arcsec (S000 has 1), position error and Δv other
/// permutations, settle time k s, and every 50th (S049, S099, …) never settled. The charts
/// repeat the patent's three lines.
fn large_results(app: &mut App, n: usize) {
    finished_run(app, 20.0);
    let r = app.results.last.as_mut().expect("results");
    let pointing = r.pointing.clone();
    r.pointing = (0..n).map(|k| pointing[k % 3].clone()).collect();
    r.rows = (0..n)
        .map(|k| results::ResultRow {
            name: format!("S{k:03}"),
            final_pointing_arcsec: ((k * 37) % n) as f64 + 1.0,
            final_position_m: ((k * 53) % n) as f64 * 1e-3,
            settle_s: (k % 50 != 49).then_some(k as f64),
            delta_v_m_s: ((k * 71) % n) as f64 * 1e-4,
            estimation_rms_arcsec: None,
            wheels: Some((0.01 * (k % 100) as f64, Some(k as u64 % 7))),
        })
        .collect();
}

/// The satellite names in the results table's rows on `text`, top to bottom.
fn table_names(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| {
            // Each line is quoted; the Summary panel's inside starts at column 75.
            let side: String = l.chars().skip(76).collect();
            let word = side.trim_start_matches(['▶', ' ']).split(' ').next()?;
            (word.len() == 4 && word.starts_with('S')).then(|| word.to_string())
        })
        .collect()
}

fn worst(app: &App, figure: impl Fn(&results::ResultRow) -> f64) -> String {
    let rows = &app.results.last.as_ref().expect("results").rows;
    let best = rows
        .iter()
        .max_by(|a, b| figure(a).total_cmp(&figure(b)))
        .expect("rows");
    best.name.clone()
}

#[test]
fn a_large_formation_s_results_start_worst_first_and_scroll() {
    let mut app = patent();
    let mut rt = Runtime::default();
    large_results(&mut app, 200);
    let text = screen(&app, 120, 40);
    let page = app.results.table.page.get();
    assert!(page > 10 && page < 200, "{page} rows shown");
    // More rows than fit: worst pointing first, the order and the rows shown named.
    assert!(
        text.contains("w sort: worst pointing error first"),
        "{text}"
    );
    assert!(text.contains(&format!("rows 1–{page} of 200")), "{text}");
    assert!(text.contains("point ″▼"), "{text}");
    let names = table_names(&text);
    assert_eq!(names.len(), page, "{text}");
    assert_eq!(names[0], worst(&app, |r| r.final_pointing_arcsec));
    assert!(text.contains("1.990e2"), "the worst is 200 arcsec: {text}");
    // The key line names the table's keys.
    assert!(text.contains("↑↓ PgUp/Dn rows  w sort"), "{text}");
    // A page down moves the view and the selection a page.
    press_code(&mut app, &mut rt, KeyCode::PageDown);
    let text = screen(&app, 120, 40);
    assert!(
        text.contains(&format!("rows {}–{} of 200", page + 1, 2 * page)),
        "{text}"
    );
    assert_eq!(app.results.table.selected, Some(page));
    assert!(text.contains(&format!("▶ {} of 200", page + 1)), "{text}");
    // j and ↓ move the highlight a row, k and ↑ back; the view stays.
    press(&mut app, &mut rt, "jj");
    press_code(&mut app, &mut rt, KeyCode::Down);
    press_code(&mut app, &mut rt, KeyCode::Up);
    assert_eq!(app.results.table.selected, Some(page + 2));
    assert_eq!(app.results.table.offset, page);
    // End: the last row, the best satellite, at the bottom.
    press_code(&mut app, &mut rt, KeyCode::End);
    let text = screen(&app, 120, 40);
    assert!(
        text.contains(&format!("rows {}–200 of 200", 201 - page)),
        "{text}"
    );
    assert!(text.contains("▶ 200 of 200"), "{text}");
    let names = table_names(&text);
    assert_eq!(names.last().map(String::as_str), Some("S000"), "{text}");
    // Further down stays there; PgUp goes back a page; Home to the top.
    press_code(&mut app, &mut rt, KeyCode::Down);
    press_code(&mut app, &mut rt, KeyCode::PageDown);
    assert_eq!(app.results.table.selected, Some(199));
    press_code(&mut app, &mut rt, KeyCode::PageUp);
    assert_eq!(app.results.table.selected, Some(199 - page));
    assert_eq!(app.results.table.offset, 200 - 2 * page);
    press_code(&mut app, &mut rt, KeyCode::Home);
    assert_eq!(app.results.table.selected, Some(0));
    assert!(screen(&app, 120, 40).contains(&format!("rows 1–{page} of 200")));
    // The arrows moved the rows, not the editor's selection.
    assert_eq!(app.selected, 0);
    // On the smallest screen the order, the rows shown and the keys still read whole.
    let small = screen(&app, 100, 30);
    let page = app.results.table.page.get();
    assert!(
        small.contains("w sort: worst pointing error first"),
        "{small}"
    );
    assert!(
        small.contains(&format!("rows 1–{page} of 200 · ▶ 1 of 200")),
        "{small}"
    );
    assert!(small.contains("r run again  s save mission"), "{small}");
}

#[test]
fn w_cycles_the_results_order_and_keys_keep_their_meaning() {
    let mut app = patent();
    let mut rt = Runtime::default();
    large_results(&mut app, 200);
    screen(&app, 120, 40);
    press_code(&mut app, &mut rt, KeyCode::PageDown);
    // Position error, worst first: its column replaces the estimation's, the view to the top.
    press(&mut app, &mut rt, "w");
    let text = screen(&app, 120, 40);
    assert!(
        text.contains("w sort: worst position error first"),
        "{text}"
    );
    assert!(text.contains("pos m▼"), "{text}");
    assert!(text.contains("1.99e-1"), "the worst is 0.199 m: {text}");
    assert_eq!(app.results.table.selected, Some(0));
    assert_eq!(
        table_names(&text)[0],
        worst(&app, |r| r.final_position_m),
        "{text}"
    );
    press(&mut app, &mut rt, "w");
    let text = screen(&app, 120, 40);
    assert!(text.contains("w sort: largest Δv first"), "{text}");
    assert!(text.contains("Δv m/s▼"), "{text}");
    assert_eq!(table_names(&text)[0], worst(&app, |r| r.delta_v_m_s));
    // Settle time: the four that never settled first (in mission order), then the slowest.
    press(&mut app, &mut rt, "w");
    let text = screen(&app, 120, 40);
    assert!(text.contains("w sort: slowest to settle first"), "{text}");
    assert!(text.contains("settle▼"), "{text}");
    assert_eq!(
        table_names(&text)[..6],
        ["S049", "S099", "S149", "S199", "S198", "S197"],
        "{text}"
    );
    // Mission order, then around again.
    press(&mut app, &mut rt, "w");
    let text = screen(&app, 120, 40);
    assert!(text.contains("w sort: mission order"), "{text}");
    assert_eq!(table_names(&text)[..3], ["S000", "S001", "S002"]);
    press(&mut app, &mut rt, "w");
    assert_eq!(app.results.table.sort, Some(results::SortKey::Pointing));
    // The help names w; s still saves and e still exports on the results screen.
    assert!(help::KEYS.iter().any(|(k, _)| *k == "w"));
    press(&mut app, &mut rt, "e");
    assert!(matches!(&app.overlay, Overlay::Prompt(p) if p.kind == PromptKind::ExportDir));
    press_code(&mut app, &mut rt, KeyCode::Esc);
    press(&mut app, &mut rt, "s");
    assert!(matches!(&app.overlay, Overlay::Prompt(p) if p.kind == PromptKind::SaveAs));
    press_code(&mut app, &mut rt, KeyCode::Esc);
    // In the editor w means nothing and the arrows select satellites as before.
    press(&mut app, &mut rt, "v");
    assert_eq!(app.screen, Screen::Editor);
    assert!(key_message(&app, key(KeyCode::Char('w'))).is_none());
    press(&mut app, &mut rt, "j");
    assert_eq!(app.selected, 1);
    // The order chosen is kept for the next run, which starts at the top.
    press(&mut app, &mut rt, "v");
    press_code(&mut app, &mut rt, KeyCode::End);
    finished_run(&mut app, 20.0);
    assert_eq!(app.results.table.sort, Some(results::SortKey::Pointing));
    assert_eq!(app.results.table.selected, None);
    assert_eq!(app.results.table.offset, 0);
}

#[test]
fn a_small_formation_s_results_stay_in_mission_order_until_sorted() {
    // Ideal sensing: the figures are the control loop's alone.
    let mut app = ideal_patent();
    let mut rt = Runtime::default();
    finished_run(&mut app, 600.0);
    let names = |text: &str| -> Vec<String> {
        text.lines()
            .filter_map(|l| {
                // Each line is quoted; the Summary panel's inside starts at column 75.
                let side: String = l.chars().skip(76).collect();
                let word = side.trim_start_matches(['▶', ' ']).split(' ').next()?;
                ["A", "B", "C"].contains(&word).then(|| word.to_string())
            })
            .collect()
    };
    let text = screen(&app, 120, 40);
    assert_eq!(names(&text), ["A", "B", "C"], "{text}");
    assert!(
        !text.contains("rows 1–") && !text.contains("w sort"),
        "{text}"
    );
    assert!(text.contains("e export PNG report"), "{text}");
    // A row key highlights a row and moves nothing else.
    press(&mut app, &mut rt, "j");
    let text = screen(&app, 120, 40);
    assert_eq!(app.results.table.selected, Some(0));
    assert_eq!(names(&text), ["A", "B", "C"], "{text}");
    assert!(!text.contains("rows 1–"), "{text}");
    // w sorts it too, and then the order is named: C (1.0e-2″) is the worst, then B (9.6e-3″).
    press(&mut app, &mut rt, "w");
    let text = screen(&app, 120, 40);
    assert!(
        text.contains("w sort: worst pointing error first"),
        "{text}"
    );
    assert!(text.contains("rows 1–3 of 3"), "{text}");
    assert_eq!(names(&text), ["C", "B", "A"], "{text}");
}

// Snapshots of every screen on the patent mission.

#[test]
fn snapshot_overwrite_dialog() {
    let mut app = patent();
    update(&mut app, Msg::AskOverwrite("missions/other.ron".into()));
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_editor() {
    insta::assert_snapshot!(screen(&patent(), 120, 40));
}

#[test]
fn snapshot_editor_target_selected_xz_projection() {
    let mut app = patent();
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "tp");
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_editor_minimum_size_with_warning() {
    let mut app = patent();
    let mut rt = Runtime::default();
    answer(&mut app, &mut rt, "g", "0.1, 0.2, 0.3");
    assert_eq!(app.preview.warnings.len(), 3);
    insta::assert_snapshot!(screen(&app, 100, 30));
}

#[test]
fn snapshot_degenerate_geometry() {
    let mut app = patent();
    let mut rt = Runtime::default();
    answer(&mut app, &mut rt, "jjc", "0, 0, -50");
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_help() {
    let mut app = patent();
    update(&mut app, Msg::ToggleHelp);
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_prompt() {
    let mut app = patent();
    update(&mut app, Msg::EditCoordinates);
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_unsaved_dialog() {
    let mut app = patent();
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "xq");
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_running() {
    let mut app = patent();
    app.run = RunStatus::Running {
        t_s: 2250.0,
        duration_s: 9000.0,
        cancelling: false,
    };
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_results() {
    let mut app = patent();
    finished_run(&mut app, 600.0);
    assert_eq!(app.screen, Screen::Results);
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_results_ideal_sensing() {
    let mut app = patent();
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "E");
    finished_run(&mut app, 600.0);
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_results_200_satellites_scrolled() {
    let mut app = patent();
    let mut rt = Runtime::default();
    large_results(&mut app, 200);
    screen(&app, 120, 40);
    press_code(&mut app, &mut rt, KeyCode::PageDown);
    press(&mut app, &mut rt, "jj");
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_too_small() {
    let text = screen(&patent(), 80, 24);
    assert!(text.contains("Terminal too small"));
    insta::assert_snapshot!(text);
}

// Moving targets: the kind, the site's and the star's coordinates, the preview time, passes.

/// The patent's formation on a 500 km sun-synchronous orbit with a pass over Daejeon: AOS at
/// t ≈ 1476.5 s, the highest elevation 89.8° at t ≈ 1699.8 s, LOS at t ≈ 1919.9 s.
const GROUND: &str = r#"Mission(
    name: "Ground pass",
    orbit: (radius_m: 6878137.0, inclination_deg: 97.4, raan_deg: 149.6, arg_latitude_deg: 35.8,
            epoch_utc: "2027-03-21T01:30:00Z"),
    target: (name: "Daejeon", ground: (latitude_deg: 36.37, longitude_deg: 127.36, altitude_m: 80.0)),
    satellites: [
        (name: "A", position_m: (86.60254037844386, 0.0, -50.0)),
        (name: "B", position_m: (-86.60254037844386, 0.0, -50.0)),
        (name: "C", position_m: (0.0, 0.0, 100.0)),
    ],
    maneuver_s: 600.0,
    sim: (duration_s: 3000.0, output_interval_s: 10.0),
)"#;

fn ground() -> App {
    App::new(
        mission::parse(GROUND, "ground").expect("ground mission"),
        None,
    )
}

fn q_d(app: &App, i: usize) -> [f64; 4] {
    app.preview.plan.as_ref().expect("plan").satellites[i]
        .q_bh_cmd
        .to_array()
}

#[test]
fn switching_the_target_s_kind_starts_from_where_it_is_and_undoes() {
    let mut app = patent();
    let mut rt = Runtime::default();
    let original = app.mission.clone();
    // Only with the target selected.
    press(&mut app, &mut rt, "K");
    assert_eq!(app.mission, original);
    assert!(
        app.message
            .as_ref()
            .is_some_and(|m| m.1.contains("select the target"))
    );
    // LVLH → ground: the chief's sub-satellite point at the preview time, on the ellipsoid
    // (near the equator: the orbit is equatorial in GCRS, whose equator is 0.15° from the
    // Earth's equator of 2027 by precession).
    press(&mut app, &mut rt, "tK");
    let t = app.mission.target();
    let g = t.ground.expect("a ground site");
    assert!(t.position_m.is_none() && t.celestial.is_none() && t.elevation_mask_deg.is_none());
    assert!(g.latitude_deg.abs() < 0.2 && g.altitude_m == 0.0, "{g:?}");
    assert_eq!(app.target_kind(), track::Kind::Ground);
    app.mission.check().expect("a valid mission");
    let text = screen(&app, 120, 40);
    assert!(text.contains("ground site · K switches the kind"), "{text}");
    assert!(text.contains("Passes over site"), "{text}");
    // The site is straight below the chief: the target at t = 0 is ℜ − |r_site| below it.
    match app.preview.aim {
        Some(planner::Aim::Point(p)) => {
            assert!(
                p.y < -800e3 && p.x.abs().max(p.z.abs()) < 1e-3 * p.y.abs(),
                "{p}"
            )
        }
        other => panic!("{other:?}"),
    }
    // Ground → star: along the line of sight from the centroid at the preview time, so the
    // direction in LVLH is the same.
    let los = app
        .preview
        .aim
        .expect("aim")
        .line_of_sight(&nalgebra::Vector3::zeros());
    press(&mut app, &mut rt, "K");
    let c = app.mission.target().celestial.expect("a star");
    assert!((-90.0..=90.0).contains(&c.dec_deg) && (0.0..360.0).contains(&c.ra_deg));
    match app.preview.aim {
        // Rounded to 1e-4° in the mission.
        Some(planner::Aim::Direction(d)) => assert!((d - los.normalize()).norm() < 1e-5, "{d}"),
        other => panic!("{other:?}"),
    }
    assert!(screen(&app, 120, 40).contains("star · K switches the kind"));
    // Star → LVLH: back to the point the target had.
    press(&mut app, &mut rt, "K");
    assert_eq!(app.mission.target(), original.target());
    // Each switch is one edit: undo walks back through them, redo forward.
    press(&mut app, &mut rt, "uu");
    assert!(app.mission.target().celestial.is_none() && app.mission.target().ground.is_some());
    press(&mut app, &mut rt, "u");
    assert_eq!(app.mission, original);
    assert!(!app.is_modified());
    press(&mut app, &mut rt, "U");
    assert!(app.mission.target().ground.is_some());
    // Around the three kinds, the ground site is the one it was.
    press(&mut app, &mut rt, "KKK");
    assert_eq!(app.mission.target().ground, Some(g));
    // A site and a star are saved and read back like any other field.
    let dir = tempfile::tempdir().expect("tempdir");
    for kind in ["site", "star"] {
        let path = dir.path().join(format!("{kind}.ron"));
        answer(&mut app, &mut rt, "S", &path.display().to_string());
        assert!(!app.is_modified(), "{:?}", app.message);
        assert_eq!(mission::load(&path).expect("saved file loads"), app.mission);
        press(&mut app, &mut rt, "K");
    }
}

#[test]
fn typing_a_latitude_replans_and_updates_the_passes() {
    let mut app = ground();
    let mut rt = Runtime::default();
    let before = q_d(&app, 0);
    let aos = app.track.passes[0].aos_s;
    // The prompt asks for the site in its own terms, prefilled with the mask too.
    press(&mut app, &mut rt, "tc");
    match &app.overlay {
        Overlay::Prompt(p) => {
            assert_eq!(p.kind, PromptKind::Site);
            assert_eq!(p.text(), "36.37, 127.36, 80, 10");
        }
        other => panic!("{other:?}"),
    }
    assert!(
        screen(&app, 120, 40)
            .contains("longitude (east +) in degrees, altitude in m; a 4th: the mask")
    );
    press_code(&mut app, &mut rt, KeyCode::Esc);
    answer(&mut app, &mut rt, "c", "40, 127.36, 80");
    let g = app.mission.target().ground.expect("site");
    assert_eq!(
        (g.latitude_deg, g.longitude_deg, g.altitude_m),
        (40.0, 127.36, 80.0)
    );
    // The default mask stays unwritten.
    assert_eq!(app.mission.target().elevation_mask_deg, None);
    assert_ne!(q_d(&app, 0), before);
    let text = screen(&app, 120, 40);
    assert!(text.contains("40° N, 127.36° E, 80 m"), "{text}");
    assert_ne!(app.track.passes[0].aos_s, aos);
    // A site is not nudged in LVLH: the keys say what to do instead.
    let edited = app.mission.clone();
    press(&mut app, &mut rt, "xZ");
    assert_eq!(app.mission, edited);
    assert!(
        app.message
            .as_ref()
            .is_some_and(|m| m.1.contains("c types its latitude, longitude and altitude"))
    );
    // A fourth number is the mask: 30° shortens the pass.
    answer(&mut app, &mut rt, "c", "40, 127.36, 80, 30");
    assert_eq!(app.mission.target().elevation_mask_deg, Some(30.0));
    assert!(screen(&app, 120, 40).contains("mask 30°"));
    let p = app.track.passes[0];
    assert!(p.los_s - p.aos_s < 300.0, "{p:?}");
    press(&mut app, &mut rt, "uu");
    assert!(!app.is_modified());
    assert_eq!(q_d(&app, 0), before);
}

#[test]
fn a_bad_latitude_is_the_core_check_s_error_in_the_prompt() {
    let mut app = ground();
    let mut rt = Runtime::default();
    let original = app.mission.clone();
    answer(&mut app, &mut rt, "tc", "95, 127.36, 80");
    match &app.overlay {
        Overlay::Prompt(p) => assert_eq!(
            p.error.as_deref(),
            Some(
                "target.ground.latitude_deg: expected a latitude between -90 and 90 degrees, got 95"
            )
        ),
        other => panic!("prompt closed: {other:?}"),
    }
    assert!(
        screen(&app, 120, 40).contains("expected a latitude between -90 and 90 degrees, got 95")
    );
    assert_eq!(app.mission, original);
    press_code(&mut app, &mut rt, KeyCode::Esc);
    // Too few numbers, a mask beyond 90° and a site under the ocean floor are refused too.
    for (bad, why) in [
        ("36", "expected 3 or 4 numbers"),
        ("36, 127, 80, 91", "elevation_mask_deg"),
        ("36, 127, -20000", "altitude_m"),
    ] {
        answer(&mut app, &mut rt, "c", bad);
        match &app.overlay {
            Overlay::Prompt(p) => assert!(
                p.error.as_deref().is_some_and(|e| e.contains(why)),
                "{bad}: {p:?}"
            ),
            other => panic!("{bad}: prompt closed: {other:?}"),
        }
        press_code(&mut app, &mut rt, KeyCode::Esc);
    }
    assert_eq!(app.mission, original);
    // A star's declination the same way.
    press(&mut app, &mut rt, "K");
    answer(&mut app, &mut rt, "c", "279.23473, 95");
    assert!(
        matches!(&app.overlay, Overlay::Prompt(p) if p.kind == PromptKind::Star
        && p.error.as_deref().is_some_and(|e| e.contains("target.celestial.dec_deg")))
    );
    press_code(&mut app, &mut rt, KeyCode::Esc);
    answer(&mut app, &mut rt, "c", "279.23473, 38.78369");
    let c = app.mission.target().celestial.expect("star");
    assert_eq!((c.ra_deg, c.dec_deg), (279.23473, 38.78369));
    assert!(screen(&app, 120, 40).contains("RA 279.23473°, Dec +38.78369°"));
}

#[test]
fn the_preview_time_steps_and_the_plan_follows_a_ground_target() {
    let mut app = ground();
    let mut rt = Runtime::default();
    assert_eq!(app.preview_t_s, 0.0);
    let at_start = q_d(&app, 0);
    // `.` a step forward (the output interval), `,` back, clamped at the start.
    press(&mut app, &mut rt, ".");
    assert_eq!(app.preview_t_s, 10.0);
    let later = q_d(&app, 0);
    assert_ne!(later, at_start);
    assert!(screen(&app, 120, 40).contains("Command · A · step 1 m · t = 10 s"));
    press(&mut app, &mut rt, ",,");
    assert_eq!(app.preview_t_s, 0.0);
    assert_eq!(q_d(&app, 0), at_start);
    assert!(
        app.message
            .as_ref()
            .is_some_and(|m| m.1.contains("the start of the run"))
    );
    // `<` and `>` ten steps; Shift with `.` too.
    press(&mut app, &mut rt, ">>");
    assert_eq!(app.preview_t_s, 200.0);
    let shifted = KeyEvent::new(KeyCode::Char('.'), KeyModifiers::SHIFT);
    let msg = key_message(&app, shifted).expect("shift-.");
    rt.dispatch(&mut app, msg);
    assert_eq!(app.preview_t_s, 300.0);
    press(&mut app, &mut rt, "<");
    assert_eq!(app.preview_t_s, 200.0);
    // Typed: the top of pass 1, where the plan is the core's plan_at that instant.
    answer(&mut app, &mut rt, "T", "m1");
    let top = app.track.passes[0].max_elevation_s;
    assert_eq!(app.preview_t_s, top);
    assert!((top - 1699.8).abs() < 0.1, "{top}");
    let core = app.mission.plan_at(top).expect("plan_at");
    assert_eq!(app.preview.plan.as_ref().expect("plan"), &core);
    let (_, status) = app.message.clone().expect("status");
    assert!(
        status.contains("in pass 1") && status.contains("elevation 89.8"),
        "{status}"
    );
    let text = screen(&app, 120, 40);
    assert!(
        text.contains(&format!("t = {}", format::seconds(top))),
        "{text}"
    );
    assert!(text.contains("in pass 1"), "{text}");
    // Seconds, clamped to the run; garbage is refused in the prompt.
    answer(&mut app, &mut rt, "T", "1500 s");
    assert_eq!(app.preview_t_s, 1500.0);
    answer(&mut app, &mut rt, "T", "99999");
    assert_eq!(app.preview_t_s, 3000.0);
    assert!(
        app.message
            .as_ref()
            .is_some_and(|m| m.1.contains("the end of the run"))
    );
    press(&mut app, &mut rt, ".");
    assert_eq!(app.preview_t_s, 3000.0);
    for bad in ["soon", "m7", "nan"] {
        answer(&mut app, &mut rt, "T", bad);
        assert!(
            matches!(&app.overlay, Overlay::Prompt(p) if p.error.is_some()),
            "{bad}"
        );
        press_code(&mut app, &mut rt, KeyCode::Esc);
    }
    // The time is not part of the mission.
    assert!(!app.is_modified());
    // A run starts from t = 0 whatever is previewed.
    assert_eq!(app.start_plan(), Ok(()));
}

#[test]
fn a_ground_target_s_passes_are_listed() {
    let mut app = ground();
    let mut rt = Runtime::default();
    assert_eq!(app.track.passes.len(), 1);
    let p = app.track.passes[0];
    let text = screen(&app, 120, 40);
    assert!(
        text.contains("Passes over Daejeon · mask 10° · 1 in 0–3000 s"),
        "{text}"
    );
    let row = format!(
        "{:>9.1} {:>9.1} {:>7.1} {:>7.2}° {:>9.1} {:>9.1} km",
        p.aos_s,
        p.los_s,
        p.los_s - p.aos_s,
        p.max_elevation_rad.to_degrees(),
        p.max_elevation_s,
        p.min_range_m / 1000.0
    );
    assert!(text.contains(&row), "{row}\n{text}");
    assert!(text.contains("  1476.5") && text.contains("89.8"), "{text}");
    // The next pass is marked before it, the one under way while it is.
    assert!(text.contains("›1"), "{text}");
    answer(&mut app, &mut rt, "T", "1600");
    assert!(screen(&app, 120, 40).contains("▶1"));
    // Fits the smallest screen.
    assert!(screen(&app, 100, 30).contains("Passes over Daejeon"));
    // A shorter run ends before the pass: none, said so.
    let mut m = app.mission.clone();
    m.sim.duration_s = 1000.0;
    let short = App::new(m, None);
    assert!(short.track.passes.is_empty());
    assert!(
        screen(&short, 120, 40)
            .contains("No pass: the chief stays below the 10° mask in 0–1000 s.")
    );
    // An LVLH target has no pass list.
    assert!(!screen(&patent(), 120, 40).contains("Passes over"));
}

#[test]
fn the_geometry_view_draws_the_target_s_path() {
    let mut app = ground();
    let mut rt = Runtime::default();
    // 3000 s is about half an orbit: at least 128 samples over the run, starting at t = 0.
    let path = &app.track.path;
    assert!(path.len() >= 128);
    assert_eq!(path[0].0, 0.0);
    assert_eq!(path.last().expect("sample").0, 3000.0);
    // Zoomed on the formation at first (the site is far); f takes in the whole path.
    assert!(!app.geometry.fit_target);
    press(&mut app, &mut rt, "f");
    let text = screen(&app, 120, 40);
    let view: String = text
        .lines()
        .map(|l| l.chars().skip(73).collect::<String>())
        .collect();
    assert!(view.contains("⊕ Daejeon"), "{text}");
    assert!(view.contains("t = 0 s"), "{text}");
    assert!(view.contains("path in pass"), "{text}");
    // A star is drawn on the sky around the centroid and labelled.
    press(&mut app, &mut rt, "tK");
    assert!(screen(&app, 120, 40).contains("⊕ star (star)"));
}

#[test]
fn snapshot_editor_ground_target_at_the_top_of_the_pass() {
    let mut app = ground();
    let mut rt = Runtime::default();
    answer(&mut app, &mut rt, "tT", "m1");
    press(&mut app, &mut rt, "f");
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_editor_ground_target_minimum_size() {
    let mut app = ground();
    let mut rt = Runtime::default();
    answer(&mut app, &mut rt, "T", "1600");
    insta::assert_snapshot!(screen(&app, 100, 30));
}

#[test]
fn snapshot_editor_star_target() {
    let mut app = ground();
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "tK");
    answer(&mut app, &mut rt, "c", "279.23473, 38.78369");
    press(&mut app, &mut rt, ">>");
    insta::assert_snapshot!(screen(&app, 120, 40));
}

// Sensing: the built-in mission on the estimate, E switches it, m edits the sensors.

/// Opens the sensors list, moves its cursor to `field` (from the top), opens its prompt, clears
/// it, types `text` and presses Enter.
fn edit_sensor(app: &mut App, rt: &mut Runtime, field: SensorField, text: &str) {
    if app.overlay != Overlay::Sensors {
        press(app, rt, "m");
    }
    assert_eq!(app.overlay, Overlay::Sensors, "{:?}", app.message);
    for _ in 0..app.sensor_list().len() {
        press_code(app, rt, KeyCode::Up);
    }
    let at = app
        .sensor_list()
        .iter()
        .position(|f| *f == field)
        .expect("a field of the list");
    for _ in 0..at {
        press(app, rt, "j");
    }
    assert_eq!(app.sensor_field(), Some(field));
    press_code(app, rt, KeyCode::Enter);
    assert!(
        matches!(&app.overlay, Overlay::Prompt(p) if p.kind == PromptKind::Sensor(field)),
        "{:?}",
        app.overlay
    );
    while matches!(&app.overlay, Overlay::Prompt(p) if !p.text().is_empty()) {
        press_code(app, rt, KeyCode::Backspace);
    }
    press(app, rt, text);
    press_code(app, rt, KeyCode::Enter);
}

#[test]
fn the_built_in_mission_flies_on_the_estimate_and_charts_the_filter_s_error() {
    let mut app = patent();
    assert_eq!(app.mission.sensing_mode(), Sensing::Estimated);
    assert_eq!(app.mission.sensors, Some(mission::Mission::seed2_sensors()));
    let text = screen(&app, 120, 40);
    assert!(
        text.contains("sensing       Estimated · MEKF: gyro + 2 star trackers · E switches"),
        "{text}"
    );
    // The first run charts the estimation error and gives each satellite its RMS (over the
    // window from 250 s).
    finished_run(&mut app, 300.0);
    let r = app.results.last.as_ref().expect("results");
    let est = r.estimation.as_ref().expect("an estimation chart");
    assert_eq!(est.len(), 3);
    assert!(est.iter().all(|s| !s.is_empty()));
    assert!(r.rows.iter().all(|row| row.estimation_rms_arcsec.is_some()));
    let text = screen(&app, 120, 40);
    assert!(text.contains("Attitude-estimation error |δθ|"), "{text}");
    assert!(!text.contains("no estimation error to chart"), "{text}");
    assert!(
        text.contains("sensing Estimated: gyro + 2 trackers"),
        "{text}"
    );
}

#[test]
fn e_switches_sensing_as_an_edit_and_keeps_the_sensors() {
    let mut app = patent();
    let mut rt = Runtime::default();
    let sensors = app.mission.sensors.clone();
    press(&mut app, &mut rt, "E");
    assert_eq!(app.mission.sensing_mode(), Sensing::Ideal);
    assert_eq!(app.mission.sensing, Some(Sensing::Ideal));
    assert_eq!(app.mission.sensors, sensors, "the sensors are kept");
    assert!(app.is_modified());
    app.mission.check().expect("a valid mission");
    let text = screen(&app, 120, 40);
    assert!(text.contains("[modified]"), "{text}");
    assert!(
        text.contains("sensing       Ideal · true attitude; 2 trackers kept · E switches"),
        "{text}"
    );
    // The run flies on the true attitude; the filter still runs alongside and is charted.
    finished_run(&mut app, 60.0);
    assert!(
        app.results
            .last
            .as_ref()
            .expect("results")
            .estimation
            .is_some()
    );
    let text = screen(&app, 120, 40);
    assert!(
        text.contains("sensing Ideal; the MEKF runs alongside"),
        "{text}"
    );
    // E again flies on the same sensors: the built-in mission as it was.
    press(&mut app, &mut rt, "vE");
    assert_eq!(app.mission.sensing_mode(), Sensing::Estimated);
    assert!(!app.is_modified());
    // Each switch is one edit: undo walks back.
    press(&mut app, &mut rt, "u");
    assert_eq!(app.mission.sensing_mode(), Sensing::Ideal);
    press(&mut app, &mut rt, "u");
    assert_eq!(app.mission.sensing_mode(), Sensing::Estimated);
    assert!(!app.is_modified());
    // A file's unsaved switch asks before quitting, like any other edit.
    press(&mut app, &mut rt, "Eq");
    assert_eq!(app.overlay, Overlay::Unsaved(Pending::Quit));
}

#[test]
fn e_on_a_mission_without_sensors_adds_seed_2_s_and_the_default_estimator() {
    let mut app = ideal_patent();
    let mut rt = Runtime::default();
    assert_eq!(app.mission.sensors, None);
    assert!(
        screen(&app, 120, 40)
            .contains("sensing       Ideal · true attitude, no sensors · E adds seed 2's")
    );
    // Without sensors a run has no filter to chart.
    finished_run(&mut app, 60.0);
    assert!(
        app.results
            .last
            .as_ref()
            .expect("results")
            .estimation
            .is_none()
    );
    let text = screen(&app, 120, 40);
    assert!(
        text.contains("Ideal sensing: the controllers use the true attitude"),
        "{text}"
    );
    assert!(text.contains("sensing Ideal: the true attitude"), "{text}");
    press(&mut app, &mut rt, "v");
    // m has nothing to edit yet and says how to get sensors.
    press(&mut app, &mut rt, "m");
    assert_eq!(app.overlay, Overlay::None);
    assert!(
        app.message
            .as_ref()
            .is_some_and(|m| m.1.contains("E switches to Estimated"))
    );
    press(&mut app, &mut rt, "E");
    assert_eq!(app.mission.sensing_mode(), Sensing::Estimated);
    assert_eq!(app.mission.sensors, Some(mission::Mission::seed2_sensors()));
    assert_eq!(app.mission.estimator, Some(mission::Estimator::default()));
    app.mission.check().expect("a valid mission");
    assert!(app.is_modified());
    // Back to Ideal keeps them; Estimated again restores the same sensors.
    let edited = app.mission.sensors.clone();
    press(&mut app, &mut rt, "E");
    assert_eq!(app.mission.sensing_mode(), Sensing::Ideal);
    assert_eq!(app.mission.sensors, edited);
    press(&mut app, &mut rt, "E");
    assert_eq!(app.mission.sensing_mode(), Sensing::Estimated);
    assert_eq!(app.mission.sensors, edited);
    // Saved and read back like any other field; undo returns to the file's mission.
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("estimated.ron");
    answer(&mut app, &mut rt, "S", &path.display().to_string());
    assert!(!app.is_modified(), "{:?}", app.message);
    assert_eq!(mission::load(&path).expect("saved file loads"), app.mission);
    press(&mut app, &mut rt, "uuu");
    assert_eq!(app.mission.sensors, None);
    assert_eq!(app.mission.sensing_mode(), Sensing::Ideal);
}

#[test]
fn a_star_tracker_s_field_is_edited_through_the_list_and_the_check() {
    let mut app = patent();
    let mut rt = Runtime::default();
    // The list shows every field with its value.
    press(&mut app, &mut rt, "m");
    let text = screen(&app, 120, 40);
    for what in [
        "Gyro · sampled every 0.5 s",
        "angle random walk σ_v",
        "0.006",
        "Star tracker 2 · reference direction",
        "noise σ per axis",
        "5.33",
        "sun_exclusion_deg",
        "earth_exclusion_deg",
        "misalignment x, y, z",
    ] {
        assert!(text.contains(what), "{what}\n{text}");
    }
    // Tracker 1's noise, from 5.33 to 50 arcsec: one edit, back to the list.
    edit_sensor(&mut app, &mut rt, SensorField::Noise(0), "50");
    assert_eq!(app.overlay, Overlay::Sensors);
    let trackers = &app.mission.sensors.as_ref().expect("sensors").star_trackers;
    assert_eq!(trackers[0].noise_arcsec, 50.0);
    assert_eq!(trackers[1].noise_arcsec, 5.33);
    assert!(app.is_modified());
    assert!(app.message.as_ref().is_some_and(|m| {
        m.1.contains("sensors.star_trackers[0].noise_arcsec = 50 arcsec")
    }));
    // The misalignment takes three numbers; the exclusions one each.
    edit_sensor(
        &mut app,
        &mut rt,
        SensorField::Misalignment(1),
        "10, -20, 30",
    );
    edit_sensor(&mut app, &mut rt, SensorField::SunExclusion(1), "30");
    edit_sensor(&mut app, &mut rt, SensorField::EarthExclusion(0), "15");
    edit_sensor(&mut app, &mut rt, SensorField::GyroArw, "0.012");
    let s = app.mission.sensors.clone().expect("sensors");
    assert_eq!(s.star_trackers[1].misalignment_arcsec, [10.0, -20.0, 30.0]);
    assert_eq!(s.star_trackers[1].sun_exclusion_deg, 30.0);
    assert_eq!(s.star_trackers[0].earth_exclusion_deg, 15.0);
    assert_eq!(s.gyro.arw_arcsec_per_sqrt_s, 0.012);
    // What the check refuses keeps the prompt open with the check's reason and changes
    // nothing: an interval that is not a whole number of gyro samples, a zero noise.
    let edited = app.mission.clone();
    edit_sensor(&mut app, &mut rt, SensorField::Interval(0), "30.2");
    let expected = "sensors.star_trackers[0].interval_s: 30.2 s is not a whole number of gyro samples (sensors.gyro.dt_s = 0.5 s)";
    match &app.overlay {
        Overlay::Prompt(p) => assert_eq!(p.error.as_deref(), Some(expected)),
        other => panic!("prompt closed: {other:?}"),
    }
    assert!(screen(&app, 120, 40).contains("30.2 s is not a whole number of gyro samples"));
    assert_eq!(app.mission, edited);
    // Esc goes back to the list.
    press_code(&mut app, &mut rt, KeyCode::Esc);
    assert_eq!(app.overlay, Overlay::Sensors);
    for (field, bad, why) in [
        (
            SensorField::Noise(1),
            "0",
            "sensors.star_trackers[1].noise_arcsec",
        ),
        (
            SensorField::GyroRrw,
            "-1",
            "sensors.gyro.rrw_arcsec_per_s_sqrt_s",
        ),
        (
            SensorField::Misalignment(0),
            "1, 2",
            "expected 3 numbers (x, y, z) separated by commas, got 2",
        ),
        (SensorField::Noise(0), "lots", "\"lots\" is not a number"),
    ] {
        edit_sensor(&mut app, &mut rt, field, bad);
        match &app.overlay {
            Overlay::Prompt(p) => assert!(
                p.error.as_deref().is_some_and(|e| e.contains(why)),
                "{bad}: {p:?}"
            ),
            other => panic!("{bad}: prompt closed: {other:?}"),
        }
        press_code(&mut app, &mut rt, KeyCode::Esc);
    }
    assert_eq!(app.mission, edited);
    // Esc (or m) closes the list; u undoes the edits one by one.
    press_code(&mut app, &mut rt, KeyCode::Esc);
    assert_eq!(app.overlay, Overlay::None);
    press(&mut app, &mut rt, "uuuu");
    assert_eq!(
        app.mission.sensors.as_ref().expect("sensors").star_trackers[0].noise_arcsec,
        50.0
    );
    press(&mut app, &mut rt, "u");
    assert!(!app.is_modified());
}

#[test]
fn a_noisier_star_tracker_shows_in_the_estimation_summary() {
    let mut app = patent();
    let mut rt = Runtime::default();
    finished_run(&mut app, 300.0);
    let rms = |app: &App| -> Vec<f64> {
        app.results
            .last
            .as_ref()
            .expect("results")
            .rows
            .iter()
            .map(|r| r.estimation_rms_arcsec.expect("an estimation RMS"))
            .collect()
    };
    let before = rms(&app);
    // Both trackers ten times noisier: every satellite's estimate is worse.
    press(&mut app, &mut rt, "v");
    edit_sensor(&mut app, &mut rt, SensorField::Noise(0), "53.3");
    edit_sensor(&mut app, &mut rt, SensorField::Noise(1), "53.3");
    press_code(&mut app, &mut rt, KeyCode::Esc);
    finished_run(&mut app, 300.0);
    let after = rms(&app);
    for (b, a) in before.iter().zip(&after) {
        assert!(a > &(2.0 * b), "RMS {b} → {a} arcsec");
    }
    // The table shows the new figures.
    let text = screen(&app, 120, 40);
    assert!(text.contains(&format!("{:.3}", after[0])), "{text}");
}

#[test]
fn snapshot_sensors_list() {
    let mut app = patent();
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "mjjjjjjj");
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_sensors_list_minimum_size() {
    let mut app = patent();
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "mjjjjjjjjjjj");
    insta::assert_snapshot!(screen(&app, 100, 30));
}

#[test]
fn snapshot_sensor_prompt_refused() {
    let mut app = patent();
    let mut rt = Runtime::default();
    edit_sensor(&mut app, &mut rt, SensorField::Interval(1), "45.25");
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn a_long_sensors_list_shows_the_part_around_the_cursor() {
    let mut app = patent();
    let mut rt = Runtime::default();
    if let Some(s) = app.mission.sensors.as_mut() {
        for k in 0..4 {
            s.star_trackers
                .push(mission::StarTracker::seed2([0.0, f64::from(k), 1.0]));
        }
    }
    app.saved = app.mission.clone();
    press(&mut app, &mut rt, "m");
    let text = screen(&app, 100, 30);
    assert!(text.contains("▶ angle random walk σ_v"), "{text}");
    assert!(!text.contains("Star tracker 6"), "{text}");
    // The last field: tracker 6's, in view with the list's keys under it.
    for _ in 0..app.sensor_list().len() {
        press(&mut app, &mut rt, "j");
    }
    assert_eq!(app.sensor_field(), Some(SensorField::EarthExclusion(5)));
    let text = screen(&app, 100, 30);
    assert!(text.contains("Star tracker 6"), "{text}");
    assert!(text.contains("▶ Earth exclusion half-angle"), "{text}");
    assert!(text.contains("Esc m close"), "{text}");
    assert!(!text.contains("Gyro · sampled"), "{text}");
}

#[test]
fn the_budget_follows_every_edit_and_the_selection() {
    let mut app = patent();
    let mut rt = Runtime::default();
    let knowledge = |app: &App| {
        app.budget
            .value
            .as_ref()
            .expect("a satellite with sensors is selected")
            .as_ref()
            .expect("the mission checks")
            .knowledge_rms_rad
    };
    let before = knowledge(&app);
    // The same as `boresight plan` computes for satellite A.
    let sc = boresight_core::scenario::Scenario::new(app.mission.clone()).unwrap();
    let a = boresight_core::budget::satellite(&sc, 0).unwrap();
    assert_eq!(before, a.knowledge_rms_rad);
    assert!(screen(&app, 120, 40).contains("knowledge RMS"));
    // A noisier tracker: a larger knowledge error, at once.
    edit_sensor(&mut app, &mut rt, SensorField::Noise(0), "50");
    press_code(&mut app, &mut rt, KeyCode::Esc);
    let after = knowledge(&app);
    assert!(after.norm() > 2.0 * before.norm(), "{before:?} → {after:?}");
    // Undo restores it; another satellite has its own.
    press(&mut app, &mut rt, "u");
    assert_eq!(knowledge(&app), before);
    press(&mut app, &mut rt, "j");
    assert_eq!(app.selected, 1);
    let b = boresight_core::budget::satellite(&sc, 1).unwrap();
    assert_eq!(knowledge(&app), b.knowledge_rms_rad);
    assert_ne!(b.knowledge_rms_rad, a.knowledge_rms_rad);
    // The target selected: no budget.
    press(&mut app, &mut rt, "jj");
    assert_eq!(app.selected, app.mission.satellites.len());
    assert!(app.budget.value.is_none());
}

mod in_use;

/// The patent's formation with two points fixed in LVLH (`T2` 60° from `T1` and of priority
/// 2), a 3000 s run and a `Manual` timeline of `Attitude` entries: T1 over 600–1400 s, T2 over
/// 1600–3000 s (the tmux session's mission).
fn two_targets() -> App {
    use crate::mission::{Structure, Target, Timeline, TimelineEntry};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut m = mission::load(&root.join("missions/kr0865904.ron")).expect("mission");
    m.target = None;
    m.targets = vec![
        Target::lvlh("T1", [100.0, -100.0, 100.0]),
        Target {
            priority: Some(2.0),
            ..Target::lvlh("T2", [-100.0, -100.0, 100.0])
        },
    ];
    m.guidance.structure = Structure::Attitude;
    m.maneuver_s = 600.0;
    m.sim.duration_s = 3000.0;
    m.timeline = Some(Timeline::Manual(
        [("T1", 600.0, 1400.0), ("T2", 1600.0, 3000.0)]
            .iter()
            .map(|&(target, from_s, to_s)| TimelineEntry {
                target: target.into(),
                from_s,
                to_s,
                structure: None,
            })
            .collect(),
    ));
    App::new(m, Some("two_targets.ron".into()))
}

/// The Manual timeline's entries as `(target, from_s, to_s)`.
fn entries(app: &App) -> Vec<(String, f64, f64)> {
    match &app.mission.timeline {
        Some(crate::mission::Timeline::Manual(list)) => list
            .iter()
            .map(|e| (e.target.clone(), e.from_s, e.to_s))
            .collect(),
        other => panic!("not a Manual timeline: {other:?}"),
    }
}

fn entry(target: &str, from_s: f64, to_s: f64) -> (String, f64, f64) {
    (target.to_string(), from_s, to_s)
}

fn error_message(app: &App) -> String {
    match &app.message {
        Some((Level::Error, m)) => m.clone(),
        other => panic!("expected an error, got {other:?}"),
    }
}

#[test]
fn snapshot_editor_timeline() {
    let mut app = two_targets();
    app.set_time(1500.0);
    insta::assert_snapshot!(screen(&app, 120, 40));
}

#[test]
fn snapshot_editor_timeline_focused_minimum_size() {
    let mut app = two_targets();
    let mut rt = Runtime::default();
    for _ in 0..3 {
        press_code(&mut app, &mut rt, KeyCode::Tab);
    }
    press(&mut app, &mut rt, "l");
    app.set_time(2000.0);
    insta::assert_snapshot!(screen(&app, 100, 30));
}

#[test]
fn the_timeline_panel_draws_a_row_per_target_with_its_windows_entries_and_the_cursor() {
    let mut app = two_targets();
    app.set_time(1500.0);
    let text = screen(&app, 120, 40);
    let row = |name: &str| -> String {
        let line = text
            .lines()
            .find(|l| l.contains(&format!("{name}       ")) && l.contains('━'))
            .unwrap_or_else(|| panic!("no row for {name}:\n{text}"));
        // The bars after the label (10 columns) inside the border.
        let inner: String = line.chars().skip(2).collect();
        inner.chars().skip(10).take(60).collect()
    };
    assert!(
        text.contains("Timeline · Manual · 2 entries · t = 1500 s → T1"),
        "{text}"
    );
    // 60 columns over 3000 s, 50 s each: T1's entry (600–1400 s) columns 12–27, selected (▓);
    // T2's (1600–3000 s) columns 32–59; the cursor at 1500 s in column 30 on every row; the
    // rest of each row is its window (the whole run for a point fixed in LVLH).
    let t1 = row("▶T1");
    let t2 = row(" T2");
    let col = |r: &str, k: usize| r.chars().nth(k).unwrap();
    assert_eq!(
        (col(&t1, 11), col(&t1, 12), col(&t1, 27), col(&t1, 28)),
        ('━', '▓', '▓', '━')
    );
    assert_eq!((col(&t2, 31), col(&t2, 32), col(&t2, 59)), ('━', '█', '█'));
    assert_eq!((col(&t1, 30), col(&t2, 30)), ('│', '│'));
    assert!(
        text.contains("▓ timeline[0] \"T1\" 600 → 1400 s (800 s)"),
        "{text}"
    );
    assert!(text.contains("A D H L R timeline"), "{text}");
    // An edit the timeline no longer fits (K makes T2 a ground site, in view only around its
    // pass at 2000 s): the entry shows where it leaves the windows (▒), the panel and the
    // command panel the check's located error, and the run is refused.
    let mut rt = Runtime::default();
    answer(&mut app, &mut rt, "T", "2000");
    press(&mut app, &mut rt, "tK");
    let text = screen(&app, 120, 40);
    assert!(text.contains('▒'), "{text}");
    assert!(
        text.contains("✖ timeline[1].from_s: [1600, 3000] s is outside"),
        "{text}"
    );
    press(&mut app, &mut rt, "r");
    assert!(
        error_message(&app).starts_with("cannot run: timeline[1].from_s:"),
        "{:?}",
        app.message
    );
    assert_eq!(app.run, RunStatus::Idle);
    // One target and no timeline: no panel, and Tab does not stop there.
    let mut one = ideal_patent();
    assert!(!screen(&one, 120, 40).contains("Timeline"));
    let mut rt = Runtime::default();
    for _ in 0..3 {
        press_code(&mut one, &mut rt, KeyCode::Tab);
    }
    assert_eq!(one.focus, Focus::Table);
    press(&mut one, &mut rt, "A");
    assert!(
        error_message(&one).contains("one target"),
        "{:?}",
        one.message
    );
}

#[test]
fn the_preview_shows_the_plan_for_the_target_pointed_at() {
    let mut app = two_targets();
    let mut rt = Runtime::default();
    let specs = app.mission.satellite_specs();
    let plan_for = |p: [f64; 3]| {
        planner::plan_any_towards(&specs, &planner::Aim::Point(p.into())).expect("plan")
    };
    let q = |app: &App| app.preview.plan.as_ref().expect("plan").satellites[0].q_bh_cmd;
    assert_eq!(app.preview.target, 0);
    assert_eq!(
        q(&app),
        plan_for([100.0, -100.0, 100.0]).satellites[0].q_bh_cmd
    );
    // At 2000 s the timeline points at T2: its plan, its row in the table, its name.
    answer(&mut app, &mut rt, "T", "2000");
    assert_eq!(app.preview.target, 1);
    assert_eq!(app.target().name, "T2");
    assert_eq!(
        q(&app),
        plan_for([-100.0, -100.0, 100.0]).satellites[0].q_bh_cmd
    );
    let text = screen(&app, 120, 40);
    assert!(
        text.lines()
            .any(|l| l.contains("⊕ T2") && l.contains("-100.00   -100.00    100.00")),
        "{text}"
    );
    assert!(
        app.message
            .as_ref()
            .is_some_and(|m| m.1.contains("pointing at \"T2\" (timeline[1])")),
        "{:?}",
        app.message
    );
    // Held on T1 between the entries (HoldLast), T2 again after the run's end is clamped.
    answer(&mut app, &mut rt, "T", "1500");
    assert_eq!(app.preview.target, 0);
    // Editing the target shown edits T2 at 2000 s, and a rename renames its entries too.
    answer(&mut app, &mut rt, "T", "2000");
    press(&mut app, &mut rt, "t");
    answer(&mut app, &mut rt, "c", "-100, -100, 120");
    assert_eq!(
        app.mission.targets[1].position_m,
        Some([-100.0, -100.0, 120.0])
    );
    assert_eq!(
        app.mission.targets[0].position_m,
        Some([100.0, -100.0, 100.0])
    );
    answer(&mut app, &mut rt, "n", "Polaris");
    assert_eq!(app.mission.targets[1].name, "Polaris");
    assert_eq!(entries(&app)[1].0, "Polaris");
    assert!(app.timeline.problem().is_none());
}

#[test]
fn each_timeline_key_changes_the_timeline_and_is_checked_at_once() {
    let mut app = two_targets();
    let mut rt = Runtime::default();
    for _ in 0..3 {
        press_code(&mut app, &mut rt, KeyCode::Tab);
    }
    assert_eq!(app.focus, Focus::Timeline);
    // L and H move the selected entry by ten output intervals (100 s).
    press(&mut app, &mut rt, "L");
    assert_eq!(
        entries(&app),
        [entry("T1", 700.0, 1500.0), entry("T2", 1600.0, 3000.0)]
    );
    press(&mut app, &mut rt, "H");
    assert_eq!(entries(&app)[0], entry("T1", 600.0, 1400.0));
    // → selects the next entry (and its row); D deletes it.
    press_code(&mut app, &mut rt, KeyCode::Right);
    assert_eq!((app.timeline.entry, app.timeline.row), (1, 1));
    press(&mut app, &mut rt, "D");
    assert_eq!(entries(&app), [entry("T1", 600.0, 1400.0)]);
    // A adds one for the row's target at the preview time: T2's window (the whole run) from
    // the slew after T1's entry, rounded out to the second, to the end of the run.
    answer(&mut app, &mut rt, "T", "2000");
    press(&mut app, &mut rt, "A");
    let list = entries(&app);
    assert_eq!(list.len(), 2, "{:?}", app.message);
    let motions = app.timeline.motions.as_ref().expect("motions");
    let slew = app
        .mission
        .timeline_slew_s(motions, (0, 1400.0), (1, 1400.0))
        .expect("slew");
    assert_eq!(list[1], entry("T2", (1400.0 + slew).ceil() + 1.0, 3000.0));
    assert!(slew > 10.0, "{slew}");
    assert_eq!(app.timeline.entry, 1);
    // c types the selected entry's times.
    answer(&mut app, &mut rt, "c", "1600, 2900");
    assert_eq!(app.overlay, Overlay::None);
    assert_eq!(entries(&app)[1], entry("T2", 1600.0, 2900.0));
    // R writes out Auto's choice: T2 (priority 2) over the whole run after the manoeuvre.
    press(&mut app, &mut rt, "R");
    assert_eq!(entries(&app), [entry("T2", 600.0, 3000.0)]);
    press(&mut app, &mut rt, "R");
    assert!(
        app.message
            .as_ref()
            .is_some_and(|m| m.1.contains("already"))
    );
    // Every edit is one undo step.
    press(&mut app, &mut rt, "u");
    assert_eq!(entries(&app)[1], entry("T2", 1600.0, 2900.0));
    // An Auto timeline is edited as the list it chose.
    app.mission.timeline = Some(crate::mission::Timeline::Auto);
    app.refresh();
    press(&mut app, &mut rt, "L");
    let e = error_message(&app);
    assert!(
        e.contains("timeline[0].from_s: [700, 3100] s is outside every window of \"T2\""),
        "{e}"
    );
    assert_eq!(app.mission.timeline, Some(crate::mission::Timeline::Auto));
    press(&mut app, &mut rt, "H");
    assert_eq!(entries(&app), [entry("T2", 500.0, 2900.0)]);
}

#[test]
fn a_timeline_edit_the_check_refuses_is_located_and_changes_nothing() {
    let mut app = two_targets();
    let mut rt = Runtime::default();
    let before = app.mission.clone();
    // T1's entry moved onto T2's, typed: the prompt stays open with the check's located error.
    for _ in 0..3 {
        press_code(&mut app, &mut rt, KeyCode::Tab);
    }
    answer(&mut app, &mut rt, "c", "1000, 2000");
    match &app.overlay {
        Overlay::Prompt(p) => {
            let e = p.error.as_deref().expect("refused");
            assert!(
                e.starts_with(
                    "timeline[1].from_s: starts at 1600 s, before timeline[0] ends at 2000 s"
                ),
                "{e}"
            );
        }
        other => panic!("prompt closed: {other:?}"),
    }
    press_code(&mut app, &mut rt, KeyCode::Esc);
    assert_eq!(app.mission, before);
    // Moved by keys until it runs into T2: the first step leaves room for the slew, the second
    // does not and is refused on the status line, located; the first stays.
    press(&mut app, &mut rt, "L");
    let moved = app.mission.clone();
    press(&mut app, &mut rt, "L");
    let e = error_message(&app);
    assert!(
        e.contains("timeline[1].from_s: the slew from \"T1\" needs"),
        "{e}"
    );
    assert_eq!(app.mission, moved);
    assert!(app.timeline.problem().is_none());
    assert_eq!(app.undo.len(), 1);
    // Deleting the last entry is refused too (a timeline of nothing points at nothing).
    press(&mut app, &mut rt, "DD");
    let e = error_message(&app);
    assert!(
        e.contains("timeline: expected at least one entry in a Manual timeline"),
        "{e}"
    );
    assert_eq!(entries(&app).len(), 1);
}
