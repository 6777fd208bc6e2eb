//! The command panel: the selection at the preview time (a satellite's q_d, slew angle and
//! eigen-axis, γ, displacement and slew time at the torque limit; the target's kind,
//! coordinates, elevation and ranges), the formation's κ and centroid, the sensing line, the
//! problems and warnings, and the selected satellite's predicted pointing budget, which is
//! this panel's state ([`BudgetPreview`], `app.budget`).
//!
//! **Units.** Positions in LVLH metres, angles in degrees, times in seconds, the budget in
//! arcsec. **Limits.** No budget beyond [`BUDGET_MAX_EPOCHS`] filter epochs; the lines past the
//! panel's height are cut. Its keys are the table's (the arrows select).

pub mod budget;
pub mod state;
pub use budget::{BUDGET_MAX_EPOCHS, BudgetPreview};
pub use state::CommandView;

use super::app::{App, Focus, STEPS_M};
use super::format::{
    PASS_COLOR, TARGET_COLOR, color, cut_to, fixed, panel, rounded, seconds, short, site_text,
    vector, wrapped_rows,
};
use super::msg::Msg;
use super::track::Kind;
use crate::mission::{Mission, Sensing, Structure};
use boresight_core::control::slew_time_at_torque_limit;
use boresight_core::planner::{Aim, Plan};
use boresight_core::units::ARCSEC_PER_RAD;
use ratatui::Frame;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

/// Focused, PgDn and PgUp scroll the panel (when its lines do not fit); the arrows still
/// select.
pub fn keys(key: KeyEvent) -> Option<Msg> {
    match key.code {
        KeyCode::PageDown => Some(Msg::ScrollCommand(1)),
        KeyCode::PageUp => Some(Msg::ScrollCommand(-1)),
        _ => None,
    }
}

/// The panel takes the column's rows the table and the passes leave, at least 8.
pub fn height(_app: &App, _column: Rect) -> Constraint {
    Constraint::Min(8)
}

/// The panel: the selection's lines, the formation's, sensing, problems, warnings, budget.
pub fn draw(app: &App, frame: &mut Frame, area: Rect) {
    let mut lines: Vec<Line> = Vec::new();
    let label = |s: &str| Span::raw(format!("{s:<14}")).dim();
    match &app.preview.plan {
        Err(e) => {
            lines.push(Line::from(format!("✖ {e}")).fg(Color::LightRed).bold());
            lines.push(Line::from(
                "The preview returns when the geometry is valid again (u undoes the last edit).",
            ));
        }
        Ok(plan) => match app.mission.satellites.get(app.selected) {
            Some(sat) => satellite_lines(app, plan, sat, &mut lines, &label),
            None => target_lines(app, plan, &mut lines, &label),
        },
    }
    if let Ok(plan) = &app.preview.plan {
        let f = &plan.formation;
        lines.push(Line::from(vec![
            label("κ formation"),
            Span::raw(format!("{:.7}°", f.kappa_rad.to_degrees())).bold(),
            Span::raw(format!(
                " about l = {}",
                vector(f.rotation_axis_h.as_slice(), 7, 4)
            )),
        ]));
        lines.push(Line::from(vec![
            label("centroid X"),
            Span::raw(format!("{} m", vector(f.centroid_h_m.as_slice(), 11, 4))),
        ]));
    }
    lines.push(sensing_line(&app.mission, &label));
    if let Some(p) = &app.preview.problem {
        lines.push(Line::from(format!("✖ {p}")).fg(Color::LightRed));
    }
    budget_lines(app, &mut lines, &label);
    let width = area.width.saturating_sub(2);
    warning_lines(app, &mut lines, usize::from(width));
    // What does not fit is a scroll away, and the bottom border says so.
    let rows = u16::try_from(wrapped_rows(&lines, width)).unwrap_or(u16::MAX);
    let shown = area.height.saturating_sub(2);
    let hidden = rows.saturating_sub(shown);
    app.command.hidden.set(hidden);
    let offset = app.command.offset(app.selected).min(hidden);
    let mut block = panel(
        format!(
            " Command · {} · step {} m · t = {} ",
            app.selected_name(),
            STEPS_M[app.step],
            seconds(app.preview_t_s)
        ),
        app.focus == Focus::Command,
    );
    if hidden > offset {
        block = block.title_bottom(Line::from(format!(
            " ▼ {} more rows: Tab here, PgDn ",
            hidden - offset
        )));
    } else if offset > 0 {
        block = block.title_bottom(Line::from(" ▲ PgUp "));
    }
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .scroll((offset, 0))
            .block(block),
        area,
    );
}

/// The warnings, in a bounded number of rows whatever the formation's size: the selected
/// satellite's in full, then one row of `width` columns naming the other satellites warned
/// about (as many names as fit).
fn warning_lines(app: &App, lines: &mut Vec<Line>, width: usize) {
    let p = &app.preview;
    if let Some(k) = p.warned.iter().position(|&i| i == app.selected) {
        lines.push(Line::from(format!("⚠ {}", p.warnings[k])).fg(Color::Yellow));
    }
    let others: Vec<&str> = p
        .warned
        .iter()
        .filter(|&&i| i != app.selected)
        .filter_map(|&i| app.mission.satellites.get(i).map(|s| s.name.as_str()))
        .collect();
    if others.is_empty() {
        return;
    }
    let which = if p.warned.contains(&app.selected) {
        "other "
    } else {
        ""
    };
    let text = format!(
        "⚠ eq 40 fails for {} {which}satellite{}: {} (select one for its residual)",
        others.len(),
        if others.len() == 1 { "" } else { "s" },
        others.join(", ")
    );
    lines.push(Line::from(cut_to(&text, width)).fg(Color::Yellow));
}

/// The selected satellite's pointing budget, predicted: knowledge RMS per body axis, the
/// ECSS indices across the boresight, the miss at the target.
fn budget_lines<'a>(app: &App, lines: &mut Vec<Line<'a>>, label: &dyn Fn(&str) -> Span<'a>) {
    if app.budget.computing {
        // Computed off the key path: the figures of the last state until this one's arrive.
        lines.push(Line::from(vec![
            label("budget"),
            Span::raw("updating…").dim(),
        ]));
    }
    let Some(b) = &app.budget.value else {
        return;
    };
    let b = match b {
        Ok(b) => b,
        Err(e) => {
            // The preview above already says what is wrong with the plan or a field.
            let said = app.preview.plan.is_err() || app.preview.problem.is_some();
            let why = if said {
                "none until the mission checks".to_string()
            } else {
                format!("none: {e}")
            };
            lines.push(Line::from(vec![label("budget"), Span::raw(why).dim()]));
            return;
        }
    };
    let arcsec = |v: f64| format!("{:.3}″", v * ARCSEC_PER_RAD);
    let k = b.knowledge_rms_rad * ARCSEC_PER_RAD;
    let f = b.filter_sigma_rad * ARCSEC_PER_RAD;
    // Never a NaN or an overflow on screen: a budget that is not finite is said to be so.
    let figures = [b.ake95_rad, b.ape95_rad, b.rpe95_rad];
    if !(k.iter().chain(f.iter()).all(|v| v.is_finite())
        && figures.iter().flatten().all(|v| v.is_finite()))
    {
        lines.push(Line::from(vec![
            label("budget"),
            Span::raw("none: the prediction is not finite for these values").dim(),
        ]));
        return;
    }
    lines.push(Line::from(vec![
        label("budget"),
        Span::raw(format!("knowledge RMS {:.3} {:.3} {:.3}″", k.x, k.y, k.z)).bold(),
        Span::raw(" x y z").dim(),
    ]));
    lines.push(Line::from(vec![
        label(""),
        Span::raw(format!("filter's σ    {:.3} {:.3} {:.3}″", f.x, f.y, f.z)).dim(),
    ]));
    let mut indices = vec![
        label("  95 %"),
        Span::raw(match b.ake95_rad {
            Some(ake) => format!("AKE {}", arcsec(ake)),
            None => "AKE — (the target is never visible)".to_string(),
        }),
    ];
    if let (Some(ape), Some(rpe)) = (b.ape95_rad, b.rpe95_rad) {
        indices.push(Span::raw(format!(" · APE {}", arcsec(ape))).bold());
        indices.push(Span::raw(format!(" · RPE {}", arcsec(rpe))));
    }
    if let Some(miss) = b.miss_at_target_m95 {
        indices.push(Span::raw(format!(" · miss {miss:.3e} m")));
    }
    lines.push(Line::from(indices));
    if let Some(w) = crate::budget_report::gate_warning(b.readings_beyond_gate) {
        lines.push(Line::from(format!("⚠ {w}")).fg(Color::Yellow));
    }
}

/// The command panel's line on what the attitude law flies on: the sensing mode, the sensors,
/// and the keys that change them.
fn sensing_line<'a>(mission: &Mission, label: &dyn Fn(&str) -> Span<'a>) -> Line<'a> {
    let trackers = mission.sensors.as_ref().map(|s| s.star_trackers.len());
    let (mode, rest, keys) = match (mission.sensing_mode(), trackers) {
        (Sensing::Estimated, n) => (
            Span::raw("Estimated").bold().fg(Color::LightGreen),
            format!(" · MEKF: gyro + {} star trackers", n.unwrap_or(0)),
            " · E switches",
        ),
        (Sensing::Ideal, Some(n)) => (
            Span::raw("Ideal").bold(),
            format!(" · true attitude; {n} trackers kept"),
            " · E switches",
        ),
        (Sensing::Ideal, None) => (
            Span::raw("Ideal").bold(),
            " · true attitude, no sensors".to_string(),
            " · E adds seed 2's",
        ),
    };
    Line::from(vec![
        label("sensing"),
        mode,
        Span::raw(rest),
        Span::raw(keys).dim(),
    ])
}

fn satellite_lines<'a>(
    app: &App,
    plan: &Plan,
    sat: &crate::mission::Satellite,
    lines: &mut Vec<Line<'a>>,
    label: &dyn Fn(&str) -> Span<'a>,
) {
    let i = app.selected;
    let sp = &plan.satellites[i];
    let q = sp.q_bh_cmd.to_array();
    let displacement = sp.r_after_h_m - nalgebra::Vector3::from(sat.position_m);
    let torque = app.mission.control.max_torque_nm;
    let slew_s =
        slew_time_at_torque_limit(sp.slew_rad, &sp.slew_axis_b, &sat.inertia_kg_m2, torque);
    lines.push(Line::from(vec![
        label("position"),
        Span::raw(format!("{} m", vector(&sat.position_m, 12, 6))),
    ]));
    lines.push(Line::from(vec![
        label("rotated"),
        Span::raw(format!("{} m", vector(sp.r_after_h_m.as_slice(), 12, 6))),
    ]));
    lines.push(Line::from(vec![
        label("displacement"),
        Span::raw(format!("{:.6} m", displacement.norm())).bold(),
        Span::raw(format!(" {}", vector(displacement.as_slice(), 10, 4))).dim(),
    ]));
    lines.push(Line::from(vec![
        label("q_d"),
        Span::raw(
            q.iter()
                .map(|c| fixed(*c, 12, 9))
                .collect::<Vec<_>>()
                .join(" "),
        )
        .bold()
        .fg(color(i)),
    ]));
    lines.push(Line::from(vec![
        label(""),
        Span::raw("(q1 q2 q3 q4) LVLH → body, scalar last").dim(),
    ]));
    let axis = if sp.slew_rad == 0.0 {
        "none (already there)".to_string()
    } else {
        format!("about {} body", vector(sp.slew_axis_b.as_slice(), 9, 6))
    };
    lines.push(Line::from(vec![
        label("slew"),
        Span::raw(format!("{:.4}°", sp.slew_rad.to_degrees())).bold(),
        Span::raw(format!(" {axis}")),
    ]));
    lines.push(Line::from(vec![
        label("γ targeting"),
        Span::raw(format!("{:.7}°", sp.gamma_rad.to_degrees())).bold(),
    ]));
    lines.push(Line::from(vec![
        label("slew time"),
        Span::raw(format!("{} s", rounded(slew_s, 1))).bold(),
        Span::raw(format!(" rest to rest at {torque} N·m per axis")).dim(),
    ]));
}

fn target_lines<'a>(
    app: &App,
    plan: &Plan,
    lines: &mut Vec<Line<'a>>,
    label: &dyn Fn(&str) -> Span<'a>,
) {
    let target = app.target();
    let kind = app.target_kind();
    lines.push(Line::from(vec![
        label("target"),
        Span::raw(format!("\"{}\"", target.name)).fg(TARGET_COLOR),
        Span::raw(format!(" · {}", kind.name())).bold(),
        Span::raw(" · K switches the kind").dim(),
    ]));
    let edits = Span::raw(" · c edits").dim();
    match (kind, target.ground, target.celestial) {
        (Kind::Ground, Some(g), _) => lines.push(Line::from(vec![
            label("site"),
            Span::raw(site_text(&g)).bold(),
            Span::raw(format!(" · mask {}°", short(target.mask_deg(), 3))),
            edits,
        ])),
        (Kind::Star, _, Some(c)) => lines.push(Line::from(vec![
            label("star"),
            Span::raw(format!(
                "RA {}°, Dec {}{}°",
                short(c.ra_deg, 6),
                if c.dec_deg < 0.0 { "" } else { "+" },
                short(c.dec_deg, 6)
            ))
            .bold(),
            Span::raw(" ICRS"),
            edits,
        ])),
        _ => lines.push(Line::from(vec![
            label("position"),
            Span::raw(format!(
                "{} m",
                vector(&target.position_m.unwrap_or_default(), 12, 6)
            )),
            edits,
        ])),
    }
    let centroid = plan.formation.centroid_h_m;
    match app.preview.aim {
        Some(Aim::Direction(d)) => {
            lines.push(Line::from(vec![
                label("direction"),
                Span::raw(vector(d.as_slice(), 10, 7)),
                Span::raw(" LVLH at t").dim(),
            ]));
            lines.push(Line::from(vec![
                label(""),
                Span::raw("at infinity: every line of sight is parallel (γ = 0)").dim(),
            ]));
        }
        Some(Aim::Point(p)) => {
            if kind != Kind::Lvlh {
                lines.push(Line::from(vec![
                    label("LVLH at t"),
                    Span::raw(format!("{} m", vector(p.as_slice(), 12, 1))),
                ]));
            }
            if let (Some(el), Some(r)) = (app.preview.elevation_rad, app.preview.range_m) {
                let pass = match app.track.pass_at(app.preview_t_s) {
                    Some(k) => Span::raw(format!(" · in pass {}", k + 1)).fg(PASS_COLOR),
                    None => Span::raw(format!(
                        " · below the {}° mask",
                        short(target.mask_deg(), 3)
                    ))
                    .dim(),
                };
                lines.push(Line::from(vec![
                    label("elevation"),
                    Span::raw(format!("{:.4}°", el.to_degrees())).bold(),
                    Span::raw(format!(" · range to the chief {}", distance_precise(r))),
                    pass,
                ]));
            }
            lines.push(Line::from(vec![
                label("from centroid"),
                Span::raw(distance_precise((p - centroid).norm())),
            ]));
            for (s, sp) in app.mission.satellites.iter().zip(&plan.satellites) {
                if lines.len() > 9 {
                    break;
                }
                lines.push(Line::from(vec![
                    label(&format!("range {}", s.name)),
                    Span::raw(distance_precise((p - sp.r_after_h_m).norm())),
                ]));
            }
        }
        None => {}
    }
    if kind != Kind::Lvlh
        && let Structure::FixedAt { t_s } = app.mission.guidance.structure
    {
        lines.push(Line::from(vec![
            label("guidance"),
            Span::raw(format!(
                "FixedAt: the run holds the structure planned at t = {}",
                seconds(t_s)
            ))
            .fg(Color::Yellow),
        ]));
    }
}

/// A distance in metres to the micrometre, or in kilometres to the millimetre beyond 10 km.
fn distance_precise(m: f64) -> String {
    if m >= 10_000.0 {
        format!("{:.6} km", m / 1000.0)
    } else {
        format!("{m:.6} m")
    }
}
