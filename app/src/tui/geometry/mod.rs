//! The geometry view: a Canvas in an orthogonal projection at equal scale on both axes, with
//! the formation before and after the structure rotation, the lines of sight and the target's
//! path over the run (a point's positions, with the Earth's outline for a site; a star's
//! directions from the centroid). Its state is the projection and the zoom ([`GeometryView`],
//! `app.geometry`); focused, the arrows nudge the selection in the projection's plane.
//!
//! **Units.** LVLH metres on both axes. **Limits.** Beyond [`CROWDED`] satellites only the
//! selected one is named; a star is drawn as directions, 0.4 of the view long.

pub mod state;
pub use state::GeometryView;

use super::app::{App, Focus};
use super::format::{PASS_COLOR, TARGET_COLOR, color, panel, seconds};
use super::msg::Msg;
use super::track::Kind;
pub use crate::plots::Projection;
use boresight_core::planner::Aim;
use nalgebra::Vector3;
use ratatui::Frame;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Line as CanvasLine, Points};

/// The target's path in the geometry view, outside and inside a pass.
const PATH_COLOR: Color = Color::Red;

/// The Earth's outline in the geometry view.
const EARTH_COLOR: Color = Color::Blue;

/// The WGS-84 equatorial radius, the Earth's outline in the geometry view \[m\].
const EARTH_RADIUS_M: f64 = 6_378_137.0;

/// Above this many satellites the geometry view names only the selected one.
const CROWDED: usize = 12;

/// Focused, the arrows and `hjkl` nudge the selection across and up the view, PgUp and PgDn
/// along the depth axis (towards the viewer and away).
pub fn keys(key: KeyEvent) -> Option<Msg> {
    let nudge = |view_axis, sign| Some(Msg::NudgeView { view_axis, sign });
    match key.code {
        KeyCode::Left | KeyCode::Char('h') => nudge(0, -1.0),
        KeyCode::Right | KeyCode::Char('l') => nudge(0, 1.0),
        KeyCode::Up | KeyCode::Char('k') => nudge(1, 1.0),
        KeyCode::Down | KeyCode::Char('j') => nudge(1, -1.0),
        KeyCode::PageUp => nudge(2, 1.0),
        KeyCode::PageDown => nudge(2, -1.0),
        _ => None,
    }
}

/// The view takes the whole right column.
pub fn height(_app: &App, _column: Rect) -> Constraint {
    Constraint::Min(0)
}

/// The view: the formation before and after the rotation, the lines of sight, the centroid and
/// the target with its path, at equal scale on both axes; the depth axis and the legend on the
/// bottom border.
pub fn draw(app: &App, frame: &mut Frame, area: Rect) {
    let (across, up, depth) = app.geometry.projection.axes();
    let names = ["x", "y", "z"];
    let title = format!(
        " Geometry · {} · {} → {} ↑ · p, f ",
        app.geometry.projection.name("-", ""),
        names[across],
        names[up]
    );
    let block = panel(title, app.focus == Focus::Geometry);
    let inner = block.inner(area);
    let project = |v: &[f64]| (v[across], v[up]);
    let before: Vec<(f64, f64)> = app
        .mission
        .satellites
        .iter()
        .map(|s| project(&s.position_m))
        .collect();
    let plan = app.preview.plan.as_ref().ok();
    let after: Vec<(f64, f64)> = plan
        .map(|p| {
            p.satellites
                .iter()
                .map(|s| project(s.r_after_h_m.as_slice()))
                .collect()
        })
        .unwrap_or_default();
    let centroid = plan.map(|p| project(p.formation.centroid_h_m.as_slice()));
    let kind = app.target_kind();
    // The target at the preview time: a point, or a star's direction.
    let aim = app.preview.aim.unwrap_or(Aim::Point(Vector3::from(
        app.target().position_m.unwrap_or_default(),
    )));
    let direction = matches!(aim, Aim::Direction(_));
    let aim_p = project(aim.vector().as_slice());
    // Where it goes during the run, each sample marked if it is inside a pass.
    let path: Vec<((f64, f64), bool)> = app
        .track
        .path
        .iter()
        .map(|(t, a)| {
            (
                project(a.vector().as_slice()),
                app.track.pass_at(*t).is_some(),
            )
        })
        .collect();
    // Taking in the target takes in its path too; a star has nothing to take in.
    let fitted: Vec<(f64, f64)> = if app.geometry.fit_target && !direction {
        std::iter::once(aim_p)
            .chain(path.iter().map(|(p, _)| *p))
            .collect()
    } else {
        Vec::new()
    };
    let (xb, yb) = bounds(before.iter().chain(&after).chain(&fitted).copied(), inner);
    let middle = centroid.unwrap_or(((xb[0] + xb[1]) / 2.0, (yb[0] + yb[1]) / 2.0));
    // A star's directions are drawn from the centroid, 0.4 of the view long; its lines of
    // sight run parallel out of the view.
    let sky = 0.4 * (xb[1] - xb[0]).min(yb[1] - yb[0]);
    let on_sky = |d: (f64, f64)| (middle.0 + d.0 * sky, middle.1 + d.1 * sky);
    let (t, path) = if direction {
        (
            on_sky(aim_p),
            path.into_iter().map(|(d, k)| (on_sky(d), k)).collect(),
        )
    } else {
        (aim_p, path)
    };
    let far = 4.0 * ((xb[1] - xb[0]) + (yb[1] - yb[0]));
    let sight_end = move |p: (f64, f64)| {
        if direction {
            (p.0 + aim_p.0 * far, p.1 + aim_p.1 * far)
        } else {
            t
        }
    };
    // A target outside the view is labelled where its line of sight leaves it.
    let t_label_at = if direction {
        t
    } else {
        edge_point(middle, t, xb, yb)
    };
    let t_distance = match (direction, plan) {
        (false, Some(p)) => Some((aim.vector() - p.formation.centroid_h_m).norm()),
        _ => None,
    };
    // The Earth's outline for a ground site: its centre is ℜ below the chief.
    let earth = (kind == Kind::Ground).then(|| project(&[0.0, -app.mission.orbit.radius_m, 0.0]));
    let moves = kind != Kind::Lvlh;
    let time = seconds(app.preview_t_s);
    let selected = app.selected;
    let n = before.len();
    // Beyond this many satellites only the selected one is named and highlighted.
    let crowded = n > CROWDED;
    // Labels are printed to the right of their point: move one left when it would run off.
    let cell_w = (xb[1] - xb[0]) / f64::from(inner.width.max(1));
    let fit = move |x: f64, text: &str| {
        let w = text.chars().count() as f64 * cell_w;
        if x + w > xb[1] { (x - w).max(xb[0]) } else { x }
    };
    let canvas = Canvas::default()
        .block(block)
        .marker(Marker::Braille)
        .x_bounds(xb)
        .y_bounds(yb)
        .paint(move |ctx| {
            // Underneath: the Earth and the target's path (brighter inside a pass).
            if let Some(c) = earth {
                let at = |k: usize| {
                    let a = k as f64 * std::f64::consts::TAU / 360.0;
                    (
                        c.0 + EARTH_RADIUS_M * a.cos(),
                        c.1 + EARTH_RADIUS_M * a.sin(),
                    )
                };
                for k in 0..360 {
                    let (a, b) = (at(k), at(k + 1));
                    ctx.draw(&CanvasLine::new(a.0, a.1, b.0, b.1, EARTH_COLOR));
                }
            }
            for w in path.windows(2) {
                let ((a, in_a), (b, in_b)) = (w[0], w[1]);
                let c = if in_a && in_b { PASS_COLOR } else { PATH_COLOR };
                ctx.draw(&CanvasLine::new(a.0, a.1, b.0, b.1, c));
            }
            if moves {
                ctx.print(xb[0], yb[1], Span::raw(format!("t = {time}")).dim());
            }
            ctx.layer();
            // The structure before (dim) and after the rotation, as closed outlines.
            for (pts, c) in [(&before, Color::DarkGray), (&after, Color::Gray)] {
                if pts.len() >= 3 {
                    for k in 0..pts.len() {
                        let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
                        ctx.draw(&CanvasLine::new(a.0, a.1, b.0, b.1, c));
                    }
                }
            }
            // Lines of sight from the rotated positions to the target; in a crowded formation
            // only the selected satellite's stands out.
            for (i, p) in after.iter().enumerate() {
                let c = if crowded && i != selected {
                    Color::DarkGray
                } else {
                    color(i)
                };
                let e = sight_end(*p);
                ctx.draw(&CanvasLine::new(p.0, p.1, e.0, e.1, c));
            }
            if let Some(p) = after.get(selected).filter(|_| crowded) {
                ctx.layer();
                let e = sight_end(*p);
                ctx.draw(&CanvasLine::new(p.0, p.1, e.0, e.1, color(selected)));
            }
            ctx.layer();
            ctx.draw(&Points {
                coords: &before,
                color: Color::DarkGray,
            });
            for (i, p) in after.iter().enumerate() {
                ctx.draw(&Points {
                    coords: &[*p],
                    color: color(i),
                });
            }
            if let Some(c) = centroid {
                ctx.print(c.0, c.1, Span::raw("+").fg(Color::White).bold());
            }
            // The rotated positions carry the names; before a plan exists, the file's do.
            let labelled = if after.is_empty() { &before } else { &after };
            for (i, p) in labelled.iter().enumerate() {
                if crowded && i != selected {
                    continue;
                }
                let name = &app.mission.satellites[i].name;
                let span = if i == selected {
                    Span::raw(format!("[{name}]"))
                        .fg(color(i))
                        .bold()
                        .reversed()
                } else {
                    Span::raw(name.clone()).fg(color(i)).bold()
                };
                ctx.print(fit(p.0, &span.content), p.1, span);
            }
            let t_name = match (t_label_at == t, t_distance, direction) {
                (_, _, true) => format!("⊕ {} (star)", app.target().name),
                (false, Some(d), _) => {
                    format!("⊕ {} ({} away)", app.target().name, distance(d))
                }
                _ => format!("⊕ {}", app.target().name),
            };
            let t_span = if selected == n {
                Span::raw(format!("[{t_name}]"))
                    .fg(TARGET_COLOR)
                    .bold()
                    .reversed()
            } else {
                Span::raw(t_name).fg(TARGET_COLOR).bold()
            };
            ctx.print(fit(t_label_at.0, &t_span.content), t_label_at.1, t_span);
        });
    frame.render_widget(canvas, area);
    // The depth axis and the legend, over the bottom border (the target's path first: the
    // line is cut at the panel's width).
    if inner.height > 2 {
        let mut legend = vec![
            Span::raw(format!(
                " {}{} out of screen ",
                if app.geometry.projection.depth_sign() > 0.0 {
                    "+"
                } else {
                    "−"
                },
                names[depth]
            ))
            .dim(),
        ];
        match kind {
            Kind::Ground => legend.extend([
                Span::raw("· path ").fg(PATH_COLOR),
                Span::raw("in pass ").fg(PASS_COLOR),
                Span::raw("· Earth ").fg(EARTH_COLOR),
            ]),
            Kind::Star => legend.push(Span::raw("· sky path ").fg(PATH_COLOR)),
            Kind::Lvlh => {}
        }
        legend.extend([
            Span::raw("· before ").fg(Color::DarkGray),
            Span::raw("· after ").fg(Color::Gray),
            Span::raw("+ centroid ").fg(Color::White),
            Span::raw("— line of sight ").fg(Color::Cyan),
        ]);
        let y = area.y + area.height - 1;
        frame.render_widget(
            Line::from(legend),
            Rect::new(area.x + 1, y, area.width - 2, 1),
        );
    }
}

/// `to` if it is inside the bounds, else the point where the segment from `from` leaves them
/// (a little inside, so a label printed there shows).
fn edge_point(from: (f64, f64), to: (f64, f64), xb: [f64; 2], yb: [f64; 2]) -> (f64, f64) {
    let inside = |p: (f64, f64)| p.0 >= xb[0] && p.0 <= xb[1] && p.1 >= yb[0] && p.1 <= yb[1];
    if inside(to) {
        return to;
    }
    let d = (to.0 - from.0, to.1 - from.1);
    let limit = |c: f64, dc: f64, b: [f64; 2]| match dc {
        dc if dc > 0.0 => (b[1] - c) / dc,
        dc if dc < 0.0 => (b[0] - c) / dc,
        _ => f64::INFINITY,
    };
    let s = limit(from.0, d.0, xb)
        .min(limit(from.1, d.1, yb))
        .clamp(0.0, 1.0)
        * 0.95;
    (from.0 + s * d.0, from.1 + s * d.1)
}

/// A distance in m or km for a label.
fn distance(m: f64) -> String {
    if m >= 10_000.0 {
        format!("{:.1} km", m / 1000.0)
    } else {
        format!("{m:.1} m")
    }
}

/// Canvas bounds around `points` with a margin, at equal metres per braille dot on both axes
/// (a cell is 2 × 4 dots and about twice as tall as wide, so dots are square).
fn bounds(points: impl Iterator<Item = (f64, f64)>, inner: Rect) -> ([f64; 2], [f64; 2]) {
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for (x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    if !lo.0.is_finite() {
        return ([-1.0, 1.0], [-1.0, 1.0]);
    }
    let center = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
    let span = ((hi.0 - lo.0).max(1e-9), (hi.1 - lo.1).max(1e-9));
    let dots = (
        f64::from(inner.width.max(1)) * 2.0,
        f64::from(inner.height.max(1)) * 4.0,
    );
    // A margin around the points.
    let per_dot = (span.0 / dots.0).max(span.1 / dots.1) * 1.25;
    let half = (per_dot * dots.0 / 2.0, per_dot * dots.1 / 2.0);
    (
        [center.0 - half.0, center.0 + half.0],
        [center.1 - half.1, center.1 + half.1],
    )
}
