//! The satellite table: one row per satellite (its LVLH position before and after the structure
//! rotation) and a last row for the target where it is at the preview time; the selection
//! (`app.selected`, shared with the command panel and the geometry view) is highlighted.
//!
//! **Units.** LVLH metres; a star target's row is its unit direction. **Limits.** It takes at
//! most half the column; a longer list scrolls with the selection.

use super::app::{App, Focus};
use super::format::{TARGET_COLOR, color, fixed, panel};
use super::msg::Msg;
use super::track::Kind;
use boresight_core::planner::Aim;
use ratatui::Frame;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Style, Stylize};
use ratatui::widgets::{Cell, Row, Table, TableState};

/// The arrows and `hjkl` select the previous or next satellite (then the target): in the table,
/// the command panel and on the results screen, wherever no panel takes them.
pub fn keys(key: KeyEvent) -> Option<Msg> {
    match key.code {
        KeyCode::Up | KeyCode::Char('k') | KeyCode::Left | KeyCode::Char('h') => {
            Some(Msg::SelectPrev)
        }
        KeyCode::Down | KeyCode::Char('j') | KeyCode::Right | KeyCode::Char('l') => {
            Some(Msg::SelectNext)
        }
        _ => None,
    }
}

/// A row per satellite, the target's and the header and borders, within half the column (at
/// least 5 rows).
pub fn height(app: &App, column: Rect) -> Constraint {
    let rows_wanted = app.mission.satellites.len() as u16 + 1 + 3;
    Constraint::Length(rows_wanted.min(column.height / 2).max(5))
}

/// The table: each satellite's LVLH position before and after the structure rotation, and the
/// target where it is at the preview time, the selection highlighted.
pub fn draw(app: &App, frame: &mut Frame, area: Rect) {
    let plan = app.preview.plan.as_ref().ok();
    let num = |v: f64| Cell::from(fixed(v, 9, 2));
    let mut rows: Vec<Row> = app
        .mission
        .satellites
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let mut cells = vec![Cell::from(s.name.clone()).fg(color(i))];
            cells.extend(s.position_m.iter().map(|v| num(*v)));
            match plan.and_then(|p| p.satellites.get(i)) {
                Some(sp) => cells.extend(sp.r_after_h_m.iter().map(|v| num(*v))),
                None => cells.extend((0..3).map(|_| Cell::from("        —"))),
            }
            Row::new(cells)
        })
        .collect();
    // The target where it is at the preview time: a point [m], or a star's unit direction.
    let t = app.target();
    let mut target = vec![Cell::from(format!("⊕ {}", t.name)).fg(TARGET_COLOR)];
    match app.preview.aim {
        Some(Aim::Point(p)) => target.extend(p.iter().map(|v| num(*v))),
        Some(Aim::Direction(d)) => target.extend(d.iter().map(|v| Cell::from(fixed(*v, 9, 5)))),
        None => target.extend(t.position_m.unwrap_or_default().iter().map(|v| num(*v))),
    }
    match app.target_kind() {
        Kind::Lvlh => {}
        Kind::Ground => target.push(Cell::from("← at t").dim()),
        Kind::Star => target.push(Cell::from("← dir(t)").dim()),
    }
    rows.push(Row::new(target));
    let header = Row::new([
        "name", "x [m]", "y [m]", "z [m]", "x' [m]", "y' [m]", "z' [m]",
    ])
    .style(Style::new().bold().underlined());
    let widths = [
        Constraint::Min(8),
        Constraint::Length(9),
        Constraint::Length(9),
        Constraint::Length(9),
        Constraint::Length(9),
        Constraint::Length(9),
        Constraint::Length(9),
    ];
    let table = Table::new(rows, widths)
        .header(header)
        .column_spacing(1)
        .row_highlight_style(Style::new().reversed())
        .highlight_symbol("▶")
        .block(panel(
            format!(
                " Satellites ({}) and target · ' = after the structure rotation ",
                app.mission.satellites.len()
            ),
            app.focus == Focus::Table,
        ));
    let mut state = TableState::default().with_selected(Some(app.selected));
    frame.render_stateful_widget(table, area, &mut state);
}
