//! The workbench's timeline edit at 100 satellites and 20 targets: `Mission::ring_example(100)`
//! (seed 2's sensors, the attitude law on the estimate, 9000 s) pointing with the `Attitude`
//! structure at 16 points fixed in LVLH and 4 stars, on a `Manual` timeline of 20 entries of
//! 200 s from 1800 s, one every 360 s. An edit is `H`/`L` (the middle entry moved by 100 s,
//! back and forth, each accepted). The budget is one frame, 16 ms.
//!
//! * `timeline/check_100x20`: the core's re-check of the entries alone
//!   (`Mission::timeline_entries` against the windows the panel keeps).
//! * `timeline/edit_100x20`: what the key runs synchronously (the mission's check and the
//!   timeline's, the preview's plan of 100 satellites, eq 40) and the timeline panel drawn into
//!   a `TestBackend` buffer, with the target selected (no satellite's budget to predict).
//! * `timeline/keypress_100x20`: the same edit and the whole 120 × 40 editor drawn.
//! * `timeline/edit_100x20_budget`: the edit with a satellite selected, whose pointing budget
//!   the command panel predicts again after every edit, on its worker thread: the key path
//!   hands it the newest state, and the worker's computation shares the machine meanwhile.
//! * `timeline/scenario_100x20`: `Scenario::new` of the mission (the whole campaign planned),
//!   which the edit does not run.

use boresight::mission::{Celestial, Mission, Structure, Target, Timeline, TimelineEntry};
use boresight::tui::{App, Msg, draw, timeline, update};
use boresight_core::scenario::Scenario;
use criterion::{Criterion, criterion_group, criterion_main};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::layout::Rect;
use std::hint::black_box;
use std::time::Duration;

/// The number of targets and of entries.
const TARGETS: usize = 20;

/// The entry moved.
const MOVED: usize = 10;

fn mission_100x20() -> Mission {
    let mut m = Mission::ring_example(100);
    m.name = "Ring of 100, 20 targets".into();
    m.target = None;
    m.targets = (0..TARGETS)
        .map(|k| {
            let name = format!("T{k:02}");
            if k % 5 == 4 {
                // Always clear of the Earth from the equatorial 7200 km orbit (above 62.4°).
                Target {
                    position_m: None,
                    celestial: Some(Celestial {
                        ra_deg: 17.0 * k as f64,
                        dec_deg: 75.0,
                    }),
                    ..Target::lvlh(&name, [0.0; 3])
                }
            } else {
                let a = 0.08 * k as f64;
                Target::lvlh(&name, [1000.0 * a.sin(), -1000.0, 1000.0 * a.cos()])
            }
        })
        .collect();
    m.guidance.structure = Structure::Attitude;
    m.timeline = Some(Timeline::Manual(
        (0..TARGETS)
            .map(|k| TimelineEntry {
                target: format!("T{k:02}"),
                from_s: 1800.0 + 360.0 * k as f64,
                to_s: 2000.0 + 360.0 * k as f64,
                structure: None,
            })
            .collect(),
    ));
    m
}

fn bench(c: &mut Criterion) {
    let mission = mission_100x20();
    let mut app = App::new(mission.clone(), None);
    assert!(
        app.timeline.problem().is_none(),
        "{:?}",
        app.timeline.verdict()
    );
    assert_eq!(app.timeline.entries().len(), TARGETS);
    // The entry to move, with the target selected (the command panel predicts no budget).
    for _ in 0..MOVED {
        update(&mut app, Msg::TimelineEntry { next: true });
    }
    update(&mut app, Msg::SelectTarget);
    let before = app.mission.clone();
    update(&mut app, Msg::MoveEntry { sign: 1.0 });
    assert_ne!(
        app.mission, before,
        "the move is accepted: {:?}",
        app.message
    );
    update(&mut app, Msg::MoveEntry { sign: -1.0 });
    assert_eq!(app.mission.timeline, before.timeline);
    // The panel where a 120 × 40 editor puts it: the left column, a third of its 37 rows.
    let panel = Rect::new(0, 0, 72, 12);
    let mut panel_terminal = Terminal::new(TestBackend::new(72, 12)).expect("terminal");
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).expect("terminal");
    let mut group = c.benchmark_group("timeline");
    group.bench_function("check_100x20", |b| {
        let motions = app.timeline.motions.as_ref().expect("motions");
        let windows = &app.timeline.windows;
        b.iter(|| black_box(&app.mission).timeline_entries(motions, windows))
    });
    let mut sign = 1.0;
    group.bench_function("edit_100x20", |b| {
        b.iter(|| {
            sign = -sign;
            update(black_box(&mut app), Msg::MoveEntry { sign });
            panel_terminal
                .draw(|f| timeline::draw(black_box(&app), f, panel))
                .expect("draws");
        })
    });
    group.bench_function("keypress_100x20", |b| {
        b.iter(|| {
            sign = -sign;
            update(black_box(&mut app), Msg::MoveEntry { sign });
            terminal.draw(|f| draw(black_box(&app), f)).expect("draws");
        })
    });
    group.finish();
    let mut slow = c.benchmark_group("timeline");
    slow.sample_size(10)
        .measurement_time(Duration::from_secs(5));
    update(&mut app, Msg::SelectNext);
    assert!(!app.target_selected());
    slow.bench_function("edit_100x20_budget", |b| {
        b.iter(|| {
            sign = -sign;
            update(black_box(&mut app), Msg::MoveEntry { sign });
            panel_terminal
                .draw(|f| timeline::draw(black_box(&app), f, panel))
                .expect("draws");
        })
    });
    slow.bench_function("scenario_100x20", |b| {
        b.iter(|| Scenario::new(black_box(mission.clone())).expect("valid"))
    });
    slow.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
