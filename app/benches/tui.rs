//! The workbench's keypress-to-frame path for a 100-satellite formation: a nudge (which
//! re-plans the formation, re-validates the mission and checks eq 40 for every satellite) and
//! the redraw of the whole 120 × 40 editor into a `TestBackend` (table, command panel and the
//! geometry canvas with 100 lines of sight). The budget is one frame, 16 ms.
//!
//! * `tui/nudge_100`: the update alone.
//! * `tui/draw_100`: the redraw alone.
//! * `tui/keypress_100`: a nudge and the redraw, what a key costs.

use boresight::mission::{self, Mission};
use boresight::tui::{App, Msg, draw, update};
use criterion::{Criterion, criterion_group, criterion_main};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::fmt::Write as _;
use std::hint::black_box;

/// 100 satellites on a tilted 200 m ring (not quite planar, so the N ≥ 4 normal is exercised),
/// the target 1 km off.
fn ring_100() -> Mission {
    let mut text = String::from(
        "Mission(name: \"ring 100\", orbit: (radius_m: 7000000.0), target: (position_m: (300.0, -900.0, 400.0)), satellites: [",
    );
    for k in 0..100 {
        let a = k as f64 * std::f64::consts::TAU / 100.0;
        let (x, y, z) = (200.0 * a.cos(), 20.0 * (3.0 * a).sin(), 200.0 * a.sin());
        let _ = write!(text, "(name: \"S{k}\", position_m: ({x}, {y}, {z})),");
    }
    text.push_str("])");
    mission::parse(&text, "ring_100").expect("valid mission")
}

fn bench(c: &mut Criterion) {
    let mut app = App::new(ring_100(), None);
    assert!(app.preview.plan.is_ok(), "{:?}", app.preview.plan);
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).expect("terminal");
    let mut group = c.benchmark_group("tui");
    let mut sign = 1.0;
    group.bench_function("nudge_100", |b| {
        b.iter(|| {
            sign = -sign;
            update(black_box(&mut app), Msg::Nudge { axis: 0, sign })
        })
    });
    group.bench_function("draw_100", |b| {
        b.iter(|| {
            terminal.draw(|f| draw(black_box(&app), f)).expect("draws");
        })
    });
    group.bench_function("keypress_100", |b| {
        b.iter(|| {
            sign = -sign;
            update(&mut app, Msg::Nudge { axis: 1, sign });
            terminal.draw(|f| draw(black_box(&app), f)).expect("draws");
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
