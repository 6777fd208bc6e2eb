//! The problems found using the workbench for a day, each driven through the keys as the user
//! drove it (numbers as in the issue that listed them).

use super::*;
use crate::tui::format;

/// A copy of `missions/NAME` in a temporary folder, opened: the folder (kept alive), the
/// copy's path and the workbench on it.
fn opened_copy(name: &str) -> (tempfile::TempDir, std::path::PathBuf, App) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join(name);
    std::fs::copy(root.join("missions").join(name), &path).expect("copy");
    let app = App::new(mission::load(&path).expect("mission"), Some(path.clone()));
    (dir, path, app)
}

fn press_ctrl(app: &mut App, rt: &mut Runtime, c: char) {
    let k = KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL);
    if let Some(msg) = key_message(app, k) {
        rt.dispatch(app, msg);
    }
}

fn status(app: &App) -> String {
    app.message.clone().map(|(_, m)| m).unwrap_or_default()
}

fn prompt_error(app: &App) -> Option<String> {
    match &app.overlay {
        Overlay::Prompt(p) => p.error.clone(),
        _ => None,
    }
}

// 1. `s` saved a mission the loader then refused.
#[test]
fn a_mission_that_would_not_load_is_not_saved_over_a_good_file() {
    let (_dir, path, mut app) = opened_copy("ground_pass.ron");
    let before = std::fs::read_to_string(&path).expect("read");
    let mut rt = Runtime::default();
    // K back to an LVLH point (ground → star → point), then `c` 0,0,0: the centroid.
    press(&mut app, &mut rt, "tKK");
    assert_eq!(app.target_kind(), track::Kind::Lvlh);
    answer(&mut app, &mut rt, "c", "0,0,0");
    press(&mut app, &mut rt, "s");
    let (level, text) = app.message.clone().expect("a message");
    assert_eq!(level, Level::Error, "{text}");
    assert!(
        text.starts_with("not saved:") && text.contains("target_at_centroid"),
        "{text}"
    );
    assert_eq!(std::fs::read_to_string(&path).expect("read"), before);
    assert!(app.is_modified());
    // Undone, it saves.
    press(&mut app, &mut rt, "us");
    assert!(status(&app).starts_with("saved"), "{}", status(&app));
    assert!(mission::load(&path).is_ok());
}

// 2. Saving dropped the file's comments and layout.
#[test]
fn saving_keeps_the_files_comments_and_changes_only_what_changed() {
    let (_dir, path, mut app) = opened_copy("ground_pass.ron");
    let before = std::fs::read_to_string(&path).expect("read");
    let mut rt = Runtime::default();
    // Satellite A one step (1 m) along +x, and save.
    press(&mut app, &mut rt, "xs");
    assert!(status(&app).starts_with("saved"), "{}", status(&app));
    let after = std::fs::read_to_string(&path).expect("read");
    let comments = |t: &str| {
        t.lines()
            .filter(|l| l.trim_start().starts_with("//"))
            .count()
    };
    assert_eq!(comments(&after), comments(&before));
    assert_eq!(after.lines().count(), before.lines().count());
    let changed: Vec<(&str, &str)> = before
        .lines()
        .zip(after.lines())
        .filter(|(a, b)| a != b)
        .collect();
    assert_eq!(changed.len(), 1, "{changed:?}");
    assert!(changed[0].1.contains("87.60254037844386"), "{changed:?}");
    assert_eq!(mission::load(&path).expect("loads"), app.mission);
}

// 4. Prompts opened filled with the old value and only Backspace edited it.
#[test]
fn a_prefilled_prompt_is_replaced_by_typing_and_edits_with_the_usual_keys() {
    let (_dir, _path, mut app) = opened_copy("ground_pass.ron");
    let mut rt = Runtime::default();
    // The README's own example: `T` then `m1` jumps to pass 1's highest elevation.
    press(&mut app, &mut rt, "Tm1");
    press_code(&mut app, &mut rt, KeyCode::Enter);
    assert_eq!(app.overlay, Overlay::None, "{:?}", prompt_error(&app));
    let top = app.track.passes[0].max_elevation_s;
    assert_eq!(app.preview_t_s, top);
    // After the jump the prompt offers the time to the millisecond, selected.
    press(&mut app, &mut rt, "T");
    let Overlay::Prompt(p) = &app.overlay else {
        panic!("no prompt")
    };
    assert!(p.line.is_selected());
    assert_eq!(p.text(), format::short(top, 3));
    // Ctrl-U clears, typing goes at the cursor, Home and ← move it, Ctrl-W deletes a word.
    press_ctrl(&mut app, &mut rt, 'u');
    press(&mut app, &mut rt, "1500 s");
    press_code(&mut app, &mut rt, KeyCode::Home);
    press(&mut app, &mut rt, "1");
    press_code(&mut app, &mut rt, KeyCode::End);
    press_ctrl(&mut app, &mut rt, 'w');
    press_code(&mut app, &mut rt, KeyCode::Left);
    press_code(&mut app, &mut rt, KeyCode::Backspace);
    let Overlay::Prompt(p) = &app.overlay else {
        panic!("no prompt")
    };
    assert_eq!(p.text(), "1150 ");
    press_code(&mut app, &mut rt, KeyCode::Enter);
    assert_eq!(app.preview_t_s, 1150.0);
}

// 7. `g`, `i` and `c` confirmed nothing; `u` did not say what it undid.
#[test]
fn every_edit_says_what_it_did_and_undo_names_it() {
    let mut app = patent();
    let mut rt = Runtime::default();
    answer(&mut app, &mut rt, "g", "0.3, 0.3, 0.3");
    assert_eq!(
        status(&app),
        "K_q = (0.3, 0.3, 0.3) N·m for every satellite · u undoes"
    );
    answer(&mut app, &mut rt, "i", "10, 11, 12");
    assert_eq!(status(&app), "inertia of A = (10, 11, 12) kg·m² · u undoes");
    answer(&mut app, &mut rt, "c", "80, 0, -50");
    assert_eq!(status(&app), "moved A to (80, 0, -50) m · u undoes");
    press(&mut app, &mut rt, "u");
    assert_eq!(
        status(&app),
        "undone: moved A to (80, 0, -50) m (2 more; U redoes)"
    );
    press(&mut app, &mut rt, "U");
    assert_eq!(status(&app), "redone: moved A to (80, 0, -50) m (0 more)");
}

// 8. `i` closed its prompt before it said why a value was refused, and the same mistake had
// different words in different prompts.
#[test]
fn every_prompt_refuses_inside_itself_with_the_same_words() {
    let mut app = patent();
    let mut rt = Runtime::default();
    let original = app.mission.clone();
    for open in ["i", "g", "c"] {
        answer(&mut app, &mut rt, open, "abc");
        let e = prompt_error(&app).unwrap_or_else(|| panic!("{open}: the prompt closed"));
        assert!(e.ends_with(": \"abc\" is not a number"), "{open}: {e}");
        press_code(&mut app, &mut rt, KeyCode::Esc);
        answer(&mut app, &mut rt, open, "1, 2");
        let e = prompt_error(&app).unwrap_or_else(|| panic!("{open}: the prompt closed"));
        assert!(
            e.contains("expected 3 numbers") && e.ends_with("got 2"),
            "{open}: {e}"
        );
        press_code(&mut app, &mut rt, KeyCode::Esc);
    }
    // A value out of its physical range is the check's error, inside the prompt.
    answer(&mut app, &mut rt, "i", "1e200, 1e200, 1e200");
    let e = prompt_error(&app).expect("refused in the prompt");
    assert!(
        e.starts_with("satellites[0].inertia_kg_m2[0]:") && e.contains("at most"),
        "{e}"
    );
    assert_eq!(app.mission, original);
}

// 3. An export mixed two missions in one folder.
#[test]
fn an_export_never_mixes_two_missions_in_one_folder_without_asking() {
    let dir = tempfile::tempdir().expect("tempdir");
    let first = dir.path().join("report");
    let mut app = patent();
    let mut rt = Runtime::default();
    finished_run(&mut app, 20.0);
    answer(&mut app, &mut rt, "e", &first.display().to_string());
    assert!(rt.wait(&mut app, std::time::Duration::from_secs(120)));
    assert!(first.join("attitude_A.png").is_file());
    // Another mission: its own default folder, and the first one, typed, is not written.
    let (_copy, path, other) = opened_copy("hexagon6_nadir.ron");
    let mut app = other;
    finished_run(&mut app, 20.0);
    press(&mut app, &mut rt, "e");
    let Overlay::Prompt(p) = &app.overlay else {
        panic!("no prompt")
    };
    let stem = path.file_stem().unwrap().to_string_lossy().to_string();
    assert_eq!(p.text(), format!("boresight-report-{stem}"));
    press_code(&mut app, &mut rt, KeyCode::Esc);
    answer(&mut app, &mut rt, "e", &first.display().to_string());
    let Overlay::ExportOccupied { other, fresh, .. } = &app.overlay else {
        panic!("no question: {:?}", app.overlay)
    };
    assert_eq!(other.1, crate::mission::builtin::LABEL);
    assert_eq!(fresh, &dir.path().join("report-2"));
    assert!(screen(&app, 120, 40).contains("holds the report of"));
    // `f`: the fresh folder gets the new report, the first keeps the old one alone.
    press(&mut app, &mut rt, "f");
    assert!(rt.wait(&mut app, std::time::Duration::from_secs(120)));
    let names = |d: &std::path::Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .expect("dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().to_string())
            .collect();
        v.sort();
        v
    };
    assert!(names(&dir.path().join("report-2")).contains(&"summary.json".to_string()));
    assert!(
        !names(&first).iter().any(|n| n.contains("_F")),
        "{:?}",
        names(&first)
    );
}

// 5. Huge values were accepted and broke the display and the budget.
#[test]
fn huge_values_are_refused_and_nothing_on_screen_overflows_its_width() {
    let mut app = patent();
    let mut rt = Runtime::default();
    let original = app.mission.clone();
    press(&mut app, &mut rt, "m");
    let field = sensor_fields::SensorField::Noise(0);
    let at = app.sensor_list().iter().position(|f| *f == field).unwrap();
    for _ in 0..app.sensor_list().len() {
        press_code(&mut app, &mut rt, KeyCode::Up);
    }
    for _ in 0..at {
        press_code(&mut app, &mut rt, KeyCode::Down);
    }
    press_code(&mut app, &mut rt, KeyCode::Enter);
    press(&mut app, &mut rt, "1e300");
    press_code(&mut app, &mut rt, KeyCode::Enter);
    let e = prompt_error(&app).expect("refused in the prompt");
    assert!(
        e.contains("noise_arcsec") && e.contains("at most 648000"),
        "{e}"
    );
    assert_eq!(app.mission, original);
    // Nothing on any screen is wider than its line: the longest number is a double's.
    press_code(&mut app, &mut rt, KeyCode::Esc);
    press_code(&mut app, &mut rt, KeyCode::Esc);
    let text = screen(&app, 100, 30);
    assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
    assert_eq!(format::short(1e200, 1), "1.000e200");
    assert_eq!(format::number_text(1e300), "1e300");
}

// 6. Warnings pushed the command panel's content out of view.
#[test]
fn warnings_leave_the_budget_in_view_and_name_the_selected_satellite() {
    let mut app = App::new(mission::Mission::ring_example(36), None);
    let mut rt = Runtime::default();
    answer(&mut app, &mut rt, "g", "1, 1.2, 0.8");
    assert_eq!(app.preview.warnings.len(), 36);
    // The 30th satellite selected: its own warning shows, the others in one line, and the
    // budget is still there at the smallest screen.
    press_code(&mut app, &mut rt, KeyCode::Home);
    for _ in 0..29 {
        press_code(&mut app, &mut rt, KeyCode::Down);
    }
    let name = app.selected_name();
    assert_eq!(name, "S029");
    // What does not fit is a scroll away, and the panel says so; PgDn with the focus on it
    // brings the rest, the warnings last.
    let text = screen(&app, 100, 30);
    assert!(text.contains("more rows: Tab here, PgDn"), "{text}");
    press_code(&mut app, &mut rt, KeyCode::Tab);
    press_code(&mut app, &mut rt, KeyCode::Tab);
    assert_eq!(app.focus, Focus::Command);
    for _ in 0..5 {
        press_code(&mut app, &mut rt, KeyCode::PageDown);
        let _ = screen(&app, 100, 30);
    }
    let text = screen(&app, 100, 30);
    assert!(text.contains(&format!("eq 40 fails for {name}:")), "{text}");
    assert!(
        text.contains("eq 40 fails for 35 other satellites"),
        "{text}"
    );
    assert!(text.contains("AKE"), "{text}");
    assert!(text.contains("▲ PgUp"), "{text}");
}

// 9. A recovery file was never offered.
#[test]
fn a_recovery_file_is_offered_when_its_mission_is_opened() {
    let (_dir, path, mut app) = opened_copy("kr0865904.ron");
    let mut rt = Runtime::default();
    let mut edited = app.mission.clone();
    edited.satellites[0].position_m[0] = 90.0;
    let recovery = recovery_path(Some(&path));
    std::fs::write(&recovery, mission::to_ron(&edited)).expect("write");
    rt.dispatch(&mut app, Msg::Open);
    while matches!(&app.overlay, Overlay::Prompt(p) if !p.text().is_empty()) {
        press_code(&mut app, &mut rt, KeyCode::Backspace);
    }
    press(&mut app, &mut rt, &path.display().to_string());
    press_code(&mut app, &mut rt, KeyCode::Enter);
    assert_eq!(app.overlay, Overlay::Recovery(recovery.clone()));
    assert!(screen(&app, 120, 40).contains("Unsaved edits found"));
    // `r` restores the edits as unsaved changes of the opened file.
    press(&mut app, &mut rt, "r");
    assert_eq!(app.mission, edited);
    assert!(app.is_modified());
    assert!(
        status(&app).starts_with("restored the unsaved edits"),
        "{}",
        status(&app)
    );
    // Opened again and `d`: the file is gone.
    press(&mut app, &mut rt, "u");
    rt.dispatch(&mut app, Msg::Open);
    press_code(&mut app, &mut rt, KeyCode::Enter);
    assert_eq!(app.overlay, Overlay::Recovery(recovery.clone()));
    press(&mut app, &mut rt, "d");
    assert!(!recovery.exists());
}

// 10. Results went stale silently.
#[test]
fn results_say_when_the_mission_was_edited_after_the_run() {
    let mut app = patent();
    let mut rt = Runtime::default();
    finished_run(&mut app, 20.0);
    assert!(!screen(&app, 120, 40).contains("stale"));
    press(&mut app, &mut rt, "v");
    press(&mut app, &mut rt, "x");
    press(&mut app, &mut rt, "v");
    assert_eq!(app.screen, Screen::Results);
    assert!(screen(&app, 120, 40).contains("⚠ stale: the mission was edited"));
    // Undone, the run is the mission's again.
    press(&mut app, &mut rt, "vuv");
    assert!(!screen(&app, 120, 40).contains("stale"));
}

// 11. A right ascension of 400° was accepted; a star made with K kept the site's name; the
// results' "est" column did not say what it was.
#[test]
fn a_star_gets_its_own_name_and_a_right_ascension_its_range() {
    let (_dir, _path, mut app) = opened_copy("ground_pass.ron");
    let mut rt = Runtime::default();
    assert_eq!(app.mission.target().name, "Daejeon");
    press(&mut app, &mut rt, "tK");
    assert_eq!(app.target_kind(), track::Kind::Star);
    assert_eq!(app.mission.target().name, "star");
    answer(&mut app, &mut rt, "c", "400, 10");
    let e = prompt_error(&app).expect("refused in the prompt");
    assert!(
        e.starts_with("target.celestial.ra_deg:") && e.contains("less than 360"),
        "{e}"
    );
    press_code(&mut app, &mut rt, KeyCode::Esc);
    // Back to the site: its own name again; and the target can be renamed.
    press(&mut app, &mut rt, "KK");
    assert_eq!(app.mission.target().name, "Daejeon");
    answer(&mut app, &mut rt, "n", "Daejeon station");
    assert_eq!(app.mission.target().name, "Daejeon station");
    let mut app = patent();
    finished_run(&mut app, 20.0);
    assert!(screen(&app, 120, 40).contains("estimation RMS √(x²+y²+z²) of the axes"));
}

// 7 (continued). A long status message was cut at the edge of the screen.
#[test]
fn a_long_status_message_wraps_instead_of_being_cut() {
    let (_dir, _path, mut app) = opened_copy("ground_pass.ron");
    let mut rt = Runtime::default();
    press(&mut app, &mut rt, "tKK");
    answer(&mut app, &mut rt, "c", "0,0,0");
    press(&mut app, &mut rt, "s");
    let message = status(&app);
    assert!(message.chars().count() > 100, "{message}");
    // Its end is on screen, on a row of its own under the first.
    let text = screen(&app, 100, 30);
    let end: String = message.chars().skip(message.chars().count() - 12).collect();
    assert!(text.contains(end.trim()), "{end:?} not on screen:\n{text}");
}
