//! The passes panel, under the command panel for a ground target: each pass of the chief over
//! the site in the scanned run (AOS, LOS, duration, the highest elevation and when, the
//! shortest range), the pass under way at the preview time highlighted.
//!
//! **Units.** Times in seconds from the epoch, elevations in degrees, ranges in kilometres.
//! **Limits.** Only for a ground target (no rows otherwise); at most a quarter of the column,
//! the rows shown following the preview time.

use super::app::App;
use super::format::{PASS_COLOR, panel, seconds, short};
use super::track::Kind;
use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::Style;
use ratatui::widgets::{Cell, Paragraph, Row, Table, Wrap};

/// A ground target's passes: every pass, or a quarter of the column; nothing for another target.
pub fn height(app: &App, column: Rect) -> Constraint {
    let height = if app.target_kind() == Kind::Ground {
        let rows = app.track.passes.len().max(1) as u16;
        let header = u16::from(!app.track.passes.is_empty());
        (rows + header + 2).min((column.height / 4).max(5))
    } else {
        0
    };
    Constraint::Length(height)
}

/// A ground target's passes over the scanned run: AOS, LOS, duration, the highest elevation
/// and when, the shortest range. The pass under way at the preview time is highlighted; the
/// rows shown follow it (or the next pass).
pub fn draw(app: &App, frame: &mut Frame, area: Rect) {
    let track = &app.track;
    let t = app.preview_t_s;
    let mask = app.target().mask_deg();
    let span = if track.scanned_s < app.mission.sim.duration_s {
        format!("the first {}", seconds(track.scanned_s))
    } else {
        format!("0–{}", seconds(track.scanned_s))
    };
    let elevation = app.preview.elevation_rad.map_or(String::new(), |e| {
        format!(" · el(t) {:.2}°", e.to_degrees())
    });
    let n = track.passes.len();
    let title = format!(
        " Passes over {} · mask {}° · {n} in {span}{elevation} ",
        app.target().name,
        short(mask, 3)
    );
    let block = panel(title, false);
    if n == 0 {
        let text = match &track.motion {
            Err(e) => format!("✖ {e}"),
            Ok(_) => format!(
                "No pass: the chief stays below the {}° mask in {span}.",
                short(mask, 3)
            ),
        };
        frame.render_widget(
            Paragraph::new(text).wrap(Wrap { trim: true }).block(block),
            area,
        );
        return;
    }
    let page = usize::from(area.height.saturating_sub(3)).max(1);
    let current = track.pass_at(t);
    let near = track.pass_near(t).unwrap_or(0);
    let first = near.saturating_sub(page / 2).min(n.saturating_sub(page));
    let rows = track.passes[first..(first + page).min(n)]
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let i = first + k;
            let mark = if Some(i) == current {
                "▶"
            } else if i == near && p.aos_s > t {
                "›"
            } else {
                " "
            };
            Row::new([
                Cell::from(format!("{mark}{}", i + 1)),
                Cell::from(format!("{:>9.1}", p.aos_s)),
                Cell::from(format!("{:>9.1}", p.los_s)),
                Cell::from(format!("{:>7.1}", p.los_s - p.aos_s)),
                Cell::from(format!("{:>7.2}°", p.max_elevation_rad.to_degrees())),
                Cell::from(format!("{:>9.1}", p.max_elevation_s)),
                Cell::from(format!("{:>9.1} km", p.min_range_m / 1000.0)),
            ])
            .style(if Some(i) == current {
                Style::new().fg(PASS_COLOR).bold()
            } else {
                Style::new()
            })
        });
    let header = Row::new([
        " #",
        "  AOS [s]",
        "  LOS [s]",
        "dur [s]",
        " max el",
        "   at [s]",
        "   min range",
    ])
    .style(Style::new().bold().underlined());
    let widths = [
        Constraint::Length(4),
        Constraint::Length(9),
        Constraint::Length(9),
        Constraint::Length(7),
        Constraint::Length(8),
        Constraint::Length(9),
        Constraint::Length(12),
    ];
    frame.render_widget(
        Table::new(rows, widths)
            .header(header)
            .column_spacing(1)
            .block(block),
        area,
    );
}
