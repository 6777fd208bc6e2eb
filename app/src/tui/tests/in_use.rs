//! The problems found using the workbench for a day, each driven through the keys as the user
//! drove it (numbers as in the issue that listed them).

use super::*;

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
