//! Where each part of the screen goes, and the one function that draws it all ([`draw`]):
//! every screen is a function of `&App` and nothing else.
//!
//! Editor: a title line; the left column's panels ([`LEFT_COLUMN`]: the satellite table, the
//! command panel, a ground site's passes, the timeline of several targets) beside the right column's ([`RIGHT_COLUMN`]: the
//! geometry view); the message line and the key line. Results: [`super::results`]. Over them:
//! the key list, the sensors list, a prompt or a dialog.
//!
//! **Units.** Terminal cells. **Limits.** A terminal of at least [`MIN_WIDTH`] × [`MIN_HEIGHT`]
//! cells; a smaller one shows a message instead of the screens. The one thing drawing writes
//! back is the results table's size ([`super::results::ResultsTable`]).

use super::app::{App, Level, Overlay, RunStatus, Screen};
use super::format::cut_to;
use super::{command, geometry, help, overlay, passes, prompt, results, table, timeline};
use ratatui::Frame;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span, Text};
use ratatui::widgets::{Gauge, Paragraph, Wrap};

/// The smallest terminal the screens are drawn in.
pub const MIN_WIDTH: u16 = 100;
/// See [`MIN_WIDTH`].
pub const MIN_HEIGHT: u16 = 30;

/// Width of the left column (table and command panel) of the editor.
const LEFT_WIDTH: u16 = 72;

/// A panel of the editor: the rows it wants in its column, and how it draws itself there (not
/// at all when it gets no rows).
pub struct Part {
    /// Its constraint in the column, given the column's area.
    pub height: fn(&App, Rect) -> Constraint,
    /// Draws it in its area.
    pub draw: fn(&App, &mut Frame, Rect),
}

/// The left column's panels, top to bottom.
pub const LEFT_COLUMN: &[Part] = &[
    Part {
        height: table::height,
        draw: table::draw,
    },
    Part {
        height: command::height,
        draw: command::draw,
    },
    Part {
        height: passes::height,
        draw: passes::draw,
    },
    Part {
        height: timeline::height,
        draw: timeline::draw,
    },
];

/// The right column's panels, top to bottom.
pub const RIGHT_COLUMN: &[Part] = &[Part {
    height: geometry::height,
    draw: geometry::draw,
}];

/// Draws the whole screen.
pub fn draw(app: &App, frame: &mut Frame) {
    let area = frame.area();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        too_small(frame, area);
    } else {
        let [title, body, message, keys] = Layout::vertical([
            Constraint::Length(1),
            Constraint::Min(10),
            Constraint::Length(message_rows(app, area.width)),
            Constraint::Length(1),
        ])
        .areas(area);
        frame.render_widget(title_line(app), title);
        match app.screen {
            Screen::Editor => editor(app, frame, body),
            Screen::Results => results::draw(app, frame, body),
        }
        message_line(app, frame, message);
        frame.render_widget(help::key_line(app, keys.width), keys);
    }
    match &app.overlay {
        Overlay::None => {}
        Overlay::Help => help::draw(frame, area),
        Overlay::Sensors => overlay::draw_sensors(app, frame, area),
        Overlay::Prompt(p) => prompt::draw(app, p, frame, area),
        Overlay::Unsaved(pending) => overlay::draw_unsaved(pending, frame, area),
        Overlay::Overwrite(path) => overlay::draw_overwrite(path, frame, area),
        Overlay::ExportOccupied { dir, other, fresh } => {
            overlay::draw_export_occupied(dir, other, fresh, frame, area)
        }
        Overlay::Recovery(path) => overlay::draw_recovery(path, frame, area),
    }
}

/// The editor: the two columns of panels.
fn editor(app: &App, frame: &mut Frame, area: Rect) {
    let [left, right] =
        Layout::horizontal([Constraint::Length(LEFT_WIDTH), Constraint::Min(20)]).areas(area);
    column(app, frame, left, LEFT_COLUMN);
    column(app, frame, right, RIGHT_COLUMN);
}

/// `parts` stacked in `area`, each given the rows it asks for.
fn column(app: &App, frame: &mut Frame, area: Rect, parts: &[Part]) {
    let areas = Layout::vertical(parts.iter().map(|p| (p.height)(app, area))).split(area);
    for (part, &at) in parts.iter().zip(areas.iter()) {
        if at.height > 0 {
            (part.draw)(app, frame, at);
        }
    }
}

fn too_small(frame: &mut Frame, area: Rect) {
    let text = Text::from(vec![
        Line::from("Terminal too small").bold(),
        Line::from(format!(
            "{}×{} now; Boresight needs at least {MIN_WIDTH}×{MIN_HEIGHT}.",
            area.width, area.height
        )),
        Line::from("Enlarge the window, or press q to quit (? lists the keys)."),
    ]);
    let height = 3.min(area.height);
    let y = area.y + area.height.saturating_sub(height) / 2;
    frame.render_widget(
        Paragraph::new(text)
            .alignment(Alignment::Center)
            .wrap(Wrap { trim: true }),
        Rect::new(area.x, y, area.width, height),
    );
}

fn title_line(app: &App) -> Line<'static> {
    let mut spans = vec![Span::raw(" Boresight ").bold().reversed()];
    if app.is_modified() {
        spans.push(Span::raw(" [modified]").fg(Color::Yellow).bold());
    }
    spans.push(Span::raw(format!(" {} ", app.mission.name)).bold());
    spans.push(Span::raw(format!("· {}", app.label())).dim());
    Line::from(spans)
}

/// The most rows the status message takes; a longer one is cut there with an ellipsis.
const MESSAGE_ROWS: u16 = 3;

/// The status message as shown: a space before it.
fn message_text(app: &App) -> Option<String> {
    app.message.as_ref().map(|(_, m)| format!(" {m}"))
}

/// The rows the status line takes at `width`: a long message wraps onto up to
/// [`MESSAGE_ROWS`] rows, so that nothing is cut at the edge of the screen.
fn message_rows(app: &App, width: u16) -> u16 {
    if matches!(app.run, RunStatus::Running { .. }) {
        return 1;
    }
    let chars = message_text(app).map_or(0, |m| m.chars().count());
    u16::try_from(chars.div_ceil(usize::from(width.max(1))))
        .unwrap_or(MESSAGE_ROWS)
        .clamp(1, MESSAGE_ROWS)
}

fn message_line(app: &App, frame: &mut Frame, area: Rect) {
    if let RunStatus::Running {
        t_s,
        duration_s,
        cancelling,
    } = &app.run
    {
        let ratio = if *duration_s > 0.0 {
            (t_s / duration_s).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let label = format!(
            "{} {:.0} / {} s ({:.0} %){}",
            if *cancelling {
                "cancelling"
            } else {
                "simulating"
            },
            t_s,
            duration_s,
            ratio * 100.0,
            if *cancelling { "" } else { " · Esc cancels" }
        );
        frame.render_widget(
            Gauge::default()
                .ratio(ratio)
                .label(label)
                .gauge_style(Style::new().fg(Color::Cyan).bg(Color::DarkGray)),
            area,
        );
        return;
    }
    // Wrapped by characters (a path or a number is not broken at a word), cut at the last row.
    let width = usize::from(area.width.max(1));
    let room = width * usize::from(area.height);
    let text = message_text(app)
        .map(|m| cut_to(&m, room))
        .unwrap_or_default();
    let chars: Vec<char> = text.chars().collect();
    let rows: Vec<Line> = chars
        .chunks(width)
        .map(|row| {
            let line = Line::from(row.iter().collect::<String>());
            match &app.message {
                Some((Level::Error, _)) => line.fg(Color::LightRed).bold(),
                _ => line.fg(Color::Green),
            }
        })
        .collect();
    frame.render_widget(Paragraph::new(rows), area);
}
