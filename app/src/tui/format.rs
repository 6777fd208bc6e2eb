//! The drawing helpers every panel shares: the palette, the panel's border, the boxes drawn
//! over the screen, and how numbers, times and sites are written.
//!
//! **Units.** Times in seconds, distances in metres (kilometres beyond 10 km where said),
//! angles in degrees. **Limits.** Pure functions of their arguments; nothing here reads the
//! [`super::App`].

use crate::mission::GroundSite;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, BorderType, Clear, Paragraph, Wrap};

const PALETTE: [Color; 8] = [
    Color::Cyan,
    Color::Yellow,
    Color::LightMagenta,
    Color::LightGreen,
    Color::LightBlue,
    Color::LightRed,
    Color::Magenta,
    Color::Green,
];

/// The target's name and mark.
pub const TARGET_COLOR: Color = Color::LightRed;

/// The pass under way: the target's path inside a pass in the geometry view, the pass's row
/// and mark in the passes and command panels.
pub const PASS_COLOR: Color = Color::LightYellow;

/// The colour of satellite `i` in the geometry view and the charts.
pub fn color(i: usize) -> Color {
    PALETTE[i % PALETTE.len()]
}

/// A panel's border with `title`: thick and cyan when it has the focus, grey otherwise.
pub fn panel(title: impl Into<Line<'static>>, focused: bool) -> Block<'static> {
    let block = Block::bordered().title(title);
    if focused {
        block
            .border_type(BorderType::Thick)
            .border_style(Style::new().fg(Color::Cyan))
    } else {
        block.border_style(Style::new().fg(Color::DarkGray))
    }
}

/// Three numbers as the prompts show them: `1, 2, 3`.
pub fn triple_text(v: [f64; 3]) -> String {
    format!(
        "{}, {}, {}",
        number_text(v[0]),
        number_text(v[1]),
        number_text(v[2])
    )
}

/// `v` as the prompts show it: the shortest text that reads back to it, in exponent form when
/// that is shorter (`1e300`, never 301 digits).
pub fn number_text(v: f64) -> String {
    boresight_core::scenario::limits::shown(v)
}

/// A time for the screen: `130 s`, `13620.516 s` (to the millisecond).
pub fn seconds(t_s: f64) -> String {
    format!("{} s", short(t_s, 3))
}

/// A site as `36.37° N, 127.36° E, 80 m`.
pub fn site_text(g: &GroundSite) -> String {
    let ns = if g.latitude_deg < 0.0 { 'S' } else { 'N' };
    let ew = if g.longitude_deg < 0.0 { 'W' } else { 'E' };
    format!(
        "{}° {ns}, {}° {ew}, {} m",
        short(g.latitude_deg.abs(), 6),
        short(g.longitude_deg.abs(), 6),
        short(g.altitude_m, 3)
    )
}

/// `v` to `decimals` decimals; in exponent form (`1.000e200`) when that would take more than
/// a double's digits, so that a screen's number never takes more.
pub fn rounded(v: f64, decimals: usize) -> String {
    let text = format!("{v:.decimals$}");
    if text.len() > boresight_core::scenario::limits::PLAIN_WIDTH {
        format!("{v:.3e}")
    } else {
        text
    }
}

/// `v` to at most `decimals` decimals, without trailing zeros ([`rounded`]'s limit on width).
pub fn short(v: f64, decimals: usize) -> String {
    let text = rounded(v, decimals);
    if text.contains('e') {
        return text;
    }
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        &text
    };
    // No "-0".
    if text == "-0" {
        "0".to_string()
    } else {
        text.to_string()
    }
}

/// [`crate::plan_output::num`] (no sign on a value that rounds to zero), in exponent form when
/// too wide for `width`.
pub fn fixed(x: f64, width: usize, prec: usize) -> String {
    let text = crate::plan_output::num(x, 0, prec);
    if text.chars().count() > width {
        format!("{:>width$}", format!("{x:.2e}"))
    } else {
        format!("{text:>width$}")
    }
}

/// `v` as `(a, b, c)`, each component as [`fixed`].
pub fn vector(v: &[f64], width: usize, prec: usize) -> String {
    let parts: Vec<String> = v.iter().map(|c| fixed(*c, width, prec)).collect();
    format!("({})", parts.join(", "))
}

/// A `width` × `height` rectangle centred in `area` (no larger than it).
pub fn centered(area: Rect, width: u16, height: u16) -> Rect {
    let w = width.min(area.width);
    let h = height.min(area.height);
    Rect::new(
        area.x + (area.width - w) / 2,
        area.y + (area.height - h) / 2,
        w,
        h,
    )
}

/// A prompt or question: a yellow box of 84 columns over the screen.
pub fn dialog(frame: &mut Frame, area: Rect, title: &str, lines: Vec<Line>) {
    overlay_box(frame, area, title, lines, 84, Color::Yellow);
}

/// `lines` in a double-bordered box of `width` columns centred over `area`.
pub fn overlay_box(
    frame: &mut Frame,
    area: Rect,
    title: &str,
    lines: Vec<Line>,
    width: u16,
    c: Color,
) {
    // A line longer than the box wraps (a long error message): room for its rows too.
    let rows = wrapped_rows(&lines, width.min(area.width).saturating_sub(2));
    let height = u16::try_from(rows).unwrap_or(u16::MAX).saturating_add(2);
    let rect = centered(area, width, height);
    frame.render_widget(Clear, rect);
    frame.render_widget(
        Paragraph::new(lines).wrap(Wrap { trim: false }).block(
            Block::bordered()
                .border_type(BorderType::Double)
                .title(title.to_string())
                .border_style(Style::new().fg(c)),
        ),
        rect,
    );
}

/// The rows `lines` take when word-wrapped to `width` columns (word wrapping may take one more
/// row than the characters need).
pub fn wrapped_rows(lines: &[Line], width: u16) -> usize {
    let width = usize::from(width).max(1);
    lines
        .iter()
        .map(|l| match l.width() {
            w if w <= width => 1,
            w => w.div_ceil(width) + 1,
        })
        .sum()
}

pub use crate::report::cut_to;
