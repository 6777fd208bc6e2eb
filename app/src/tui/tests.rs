//! The workbench without a terminal: the update function (message in, state out) and every
//! screen drawn into a `TestBackend` and compared with its insta snapshot.
//!
//! Truth for the numbers on screen: DESIGN.md's worked example (patent ¶109), q_d,A =
//! (0.162528792, −0.281508125, 0.888073834, 0.325057584), κ = 54.7356103°, γ = 30°, slew from
//! LVLH-aligned 142.0619°.

use super::state::{Focus, Overlay, Pending, PromptKind, Screen};
use super::*;
use crate::mission;
use boresight_core::scenario::Scenario;
use boresight_core::sim::Simulation;
use ratatui::backend::TestBackend;
use ratatui::crossterm::event::{Event, KeyCode, KeyEvent, KeyModifiers};

fn patent() -> App {
    let m = mission::parse(crate::mission::builtin::TEXT, "patent").expect("built-in mission");
    App::new(m, None)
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
    while matches!(&app.overlay, Overlay::Prompt(p) if !p.input.is_empty()) {
        press_code(app, rt, KeyCode::Backspace);
    }
    press(app, rt, text);
    press_code(app, rt, KeyCode::Enter);
}

fn screen(app: &App, w: u16, h: u16) -> String {
    let mut terminal = Terminal::new(TestBackend::new(w, h)).expect("test terminal");
    terminal
        .draw(|f| view::draw(app, f))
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
    app.run = state::RunStatus::Running {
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
    assert_eq!(app.run, state::RunStatus::Idle);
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
        matches!(&app.overlay, Overlay::Prompt(p) if p.error.as_deref().is_some_and(|e| e.contains("not positive")))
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
    assert!(matches!(app.run, state::RunStatus::Running { .. }));
    // The UI thread is free: keys still work while the worker runs.
    press(&mut app, &mut rt, "j");
    assert_eq!(app.selected, 1);
    press_code(&mut app, &mut rt, KeyCode::Esc);
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while app.results.is_none() && std::time::Instant::now() < deadline {
        rt.wait(&mut app, std::time::Duration::from_millis(100));
    }
    let r = app.results.as_ref().expect("results after cancel");
    assert_eq!(app.run, state::RunStatus::Idle);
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
    assert!(matches!(&app.overlay, Overlay::Prompt(p) if p.input == "boresight-report"));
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
    assert!(!app.fit_target);
    assert!(screen(&app, 120, 40).contains("(822.1 km away)"));
    update(&mut app, Msg::ToggleFit);
    assert!(app.fit_target);
    assert!(!screen(&app, 120, 40).contains("km away"));
    // The patent's target is 173 m from a 100 m formation: both in view.
    assert!(patent().fit_target);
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
    let help: Vec<&str> = view::KEYS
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
    let r = app.results.as_mut().expect("results");
    let pointing = r.pointing.clone();
    r.pointing = (0..n).map(|k| pointing[k % 3].clone()).collect();
    r.rows = (0..n)
        .map(|k| state::ResultRow {
            name: format!("S{k:03}"),
            final_pointing_arcsec: ((k * 37) % n) as f64 + 1.0,
            final_position_m: ((k * 53) % n) as f64 * 1e-3,
            settle_s: (k % 50 != 49).then_some(k as f64),
            delta_v_m_s: ((k * 71) % n) as f64 * 1e-4,
            estimation_rms_arcsec: None,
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

fn worst(app: &App, figure: impl Fn(&state::ResultRow) -> f64) -> String {
    let rows = &app.results.as_ref().expect("results").rows;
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
    let page = app.results_table.page.get();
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
    assert_eq!(app.results_table.selected, Some(page));
    assert!(text.contains(&format!("▶ {} of 200", page + 1)), "{text}");
    // j and ↓ move the highlight a row, k and ↑ back; the view stays.
    press(&mut app, &mut rt, "jj");
    press_code(&mut app, &mut rt, KeyCode::Down);
    press_code(&mut app, &mut rt, KeyCode::Up);
    assert_eq!(app.results_table.selected, Some(page + 2));
    assert_eq!(app.results_table.offset, page);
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
    assert_eq!(app.results_table.selected, Some(199));
    press_code(&mut app, &mut rt, KeyCode::PageUp);
    assert_eq!(app.results_table.selected, Some(199 - page));
    assert_eq!(app.results_table.offset, 200 - 2 * page);
    press_code(&mut app, &mut rt, KeyCode::Home);
    assert_eq!(app.results_table.selected, Some(0));
    assert!(screen(&app, 120, 40).contains(&format!("rows 1–{page} of 200")));
    // The arrows moved the rows, not the editor's selection.
    assert_eq!(app.selected, 0);
    // On the smallest screen the order, the rows shown and the keys still read whole.
    let small = screen(&app, 100, 30);
    let page = app.results_table.page.get();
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
    assert_eq!(app.results_table.selected, Some(0));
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
    assert_eq!(app.results_table.sort, Some(state::SortKey::Pointing));
    // The help names w; s still saves and e still exports on the results screen.
    assert!(view::KEYS.iter().any(|(k, _)| *k == "w"));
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
    assert_eq!(app.results_table.sort, Some(state::SortKey::Pointing));
    assert_eq!(app.results_table.selected, None);
    assert_eq!(app.results_table.offset, 0);
}

#[test]
fn a_small_formation_s_results_stay_in_mission_order_until_sorted() {
    let mut app = patent();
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
    assert_eq!(app.results_table.selected, Some(0));
    assert_eq!(names(&text), ["A", "B", "C"], "{text}");
    assert!(!text.contains("rows 1–"), "{text}");
    // w sorts it too, and then the order is named: B (8.4e-2″) is the worst.
    press(&mut app, &mut rt, "w");
    let text = screen(&app, 120, 40);
    assert!(
        text.contains("w sort: worst pointing error first"),
        "{text}"
    );
    assert!(text.contains("rows 1–3 of 3"), "{text}");
    assert_eq!(names(&text), ["B", "C", "A"], "{text}");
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
    app.run = state::RunStatus::Running {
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
fn snapshot_results_with_estimation() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let path = root.join("missions/kr0865904_estimated.ron");
    let m = mission::load(&path).expect("mission");
    let mut app = App::new(m, Some("missions/kr0865904_estimated.ron".into()));
    finished_run(&mut app, 300.0);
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
