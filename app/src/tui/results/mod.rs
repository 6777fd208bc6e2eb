//! The results screen: charts of the pointing and estimation errors per satellite on log axes
//! (arcsec) and the summary figures, a table of one row per satellite that scrolls and sorts
//! worst first when it is longer than the panel ([`table`]). Its state is the last run and the
//! table's order and scroll position ([`ResultsView`], `app.results`).
//!
//! **Units.** Errors in arcsec, times in seconds, Δv in m/s, the wheels' momentum in N·m·s.
//! **Limits.** One run is kept: the next replaces it, opening a mission drops it.

pub mod chart;
pub mod data;
pub mod state;
pub mod table;

pub use data::{ResultRow, Results};
pub use state::ResultsView;
pub use table::{ResultsTable, Scroll, SortKey};

use super::app::App;
use super::format::{panel, wrapped_rows};
use super::msg::Msg;
use crate::mission::Sensing;
use ratatui::Frame;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

/// On the results screen the arrows and `jk`, PgUp, PgDn, Home and End move through the table's
/// rows, and `w` sorts it by the next figure.
pub fn keys(key: KeyEvent) -> Option<Msg> {
    let scroll = match key.code {
        KeyCode::Up | KeyCode::Char('k') => Scroll::Up,
        KeyCode::Down | KeyCode::Char('j') => Scroll::Down,
        KeyCode::PageUp => Scroll::PageUp,
        KeyCode::PageDown => Scroll::PageDown,
        KeyCode::Home => Scroll::First,
        KeyCode::End => Scroll::Last,
        KeyCode::Char('w') => return Some(Msg::NextSort),
        _ => return None,
    };
    Some(Msg::ScrollResults(scroll))
}

/// The results screen in `area`.
pub fn draw(app: &App, frame: &mut Frame, area: Rect) {
    let Some(r) = &app.results.last else {
        frame.render_widget(
            Paragraph::new("No results yet: r runs the closed-loop simulation.")
                .block(panel(" Results ", true)),
            area,
        );
        return;
    };
    let [charts, side] =
        Layout::horizontal([Constraint::Percentage(62), Constraint::Min(30)]).areas(area);
    let names: Vec<String> = r.rows.iter().map(|row| row.name.clone()).collect();
    let duration_s = r.scenario.mission().sim.duration_s;
    let lower = match r.estimation {
        Some(_) => Constraint::Percentage(50),
        None => Constraint::Length(4),
    };
    let [top, bottom] = Layout::vertical([Constraint::Min(8), lower]).areas(charts);
    chart::log_chart(
        frame,
        top,
        " Pointing error [arcsec] vs t [s] ",
        &r.pointing,
        &names,
        duration_s,
    );
    match &r.estimation {
        Some(est) => chart::log_chart(
            frame,
            bottom,
            " Attitude-estimation error |δθ| [arcsec] vs t [s] ",
            est,
            &names,
            duration_s,
        ),
        None => frame.render_widget(
            Paragraph::new(
                "Ideal sensing: the controllers use the true attitude, so there is no estimation error to chart.",
            )
            .wrap(Wrap { trim: true })
            .block(panel(" Estimation ", false)),
            bottom,
        ),
    }
    summary_panel(app, r, frame, side);
}

fn summary_panel(app: &App, r: &Results, frame: &mut Frame, area: Rect) {
    let spec = r.scenario.mission();
    let mut lines = Vec::new();
    if app.results.is_stale(&app.mission) {
        lines.push(
            Line::from("⚠ stale: the mission was edited after this run · r runs it again")
                .fg(Color::Yellow)
                .bold(),
        );
    }
    lines.extend([
        Line::from(if r.complete {
            Span::raw(format!("complete: {} s simulated", r.simulated_s)).fg(Color::Green)
        } else {
            Span::raw(format!(
                "INCOMPLETE: cancelled at t = {} s of {} s",
                r.simulated_s, spec.sim.duration_s
            ))
            .fg(Color::Yellow)
            .bold()
        }),
        Line::from(format!(
            "dt {} s · control {} s · seed {} · {:.2} s wall clock",
            spec.sim.dt_s, spec.sim.control_dt_s, spec.sim.seed, r.wall_s
        ))
        .dim(),
        Line::from(r.label.clone()).dim(),
        Line::from(match (spec.sensing_mode(), &spec.sensors) {
            (Sensing::Estimated, Some(s)) => format!(
                "sensing Estimated: gyro + {} trackers",
                s.star_trackers.len()
            ),
            (Sensing::Ideal, Some(_)) => "sensing Ideal; the MEKF runs alongside".to_string(),
            _ => "sensing Ideal: the true attitude".to_string(),
        })
        .dim(),
    ]);
    if let Some(w) = wheels_line(r) {
        lines.push(Line::from(w).dim());
    }
    lines.push(
        Line::from(
            "final pointing error, settle time, Δv; est: estimation RMS √(x²+y²+z²) of the axes:",
        )
        .dim(),
    );
    lines.push(Line::from(""));
    lines.push(Line::from(vec![
        Span::raw("e").bold().fg(Color::Cyan),
        Span::raw(format!(
            " exports the PNG report to {}{}",
            app.export_dir.display(),
            if app.exporting { " (writing …)" } else { "" }
        )),
    ]));
    let block = panel(" Summary ", false);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    // Rows the lines take when wrapped.
    let rows = wrapped_rows(&lines, inner.width);
    let head = u16::try_from(rows + 1).unwrap_or(u16::MAX);
    let [info, table] =
        Layout::vertical([Constraint::Length(head), Constraint::Min(3)]).areas(inner);
    frame.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }), info);
    table::draw(&app.results.table, r, frame, table, area);
}

/// The wheels' largest momentum against their limit and the dumps: every satellite's when
/// there are at most four, else the fullest one's and the formation's dumps.
fn wheels_line(r: &Results) -> Option<String> {
    let limit = r.scenario.mission().wheels.max_momentum_nms;
    let rows: Vec<(&str, f64, Option<u64>)> = r
        .rows
        .iter()
        .filter_map(|x| x.wheels.map(|(fill, dumps)| (x.name.as_str(), fill, dumps)))
        .collect();
    let dumps = |d: Option<u64>| d.map_or(String::new(), |d| format!(" {d}×"));
    if rows.is_empty() {
        return None;
    }
    if rows.len() <= 4 {
        let each: Vec<String> = rows
            .iter()
            .map(|(n, f, d)| format!("{n} {:.0}%{}", 100.0 * f, dumps(*d)))
            .collect();
        return Some(format!(
            "wheels, % of ±{limit} N·m·s (dumps ×): {}",
            each.join(", ")
        ));
    }
    let (name, fill, _) = rows.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
    let total: Option<u64> = rows.iter().map(|x| x.2).sum();
    Some(format!(
        "wheels: fullest {name} {:.0}% of ±{limit} N·m·s{}",
        100.0 * fill,
        total.map_or(String::new(), |d| format!("; {d} dumps in all"))
    ))
}
