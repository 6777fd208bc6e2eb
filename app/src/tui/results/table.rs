//! The results table's state and drawing: one row per satellite, in the order chosen with `w`
//! ([`SortKey`], worst first) and scrolled with the arrows, PgUp, PgDn, Home and End
//! ([`Scroll`]). Rows are counted in the sorted order.
//!
//! **Units.** Final pointing error in arcsec, position error in metres, settle time in
//! seconds, Δv in m/s. **Limits.** The one thing drawing writes back is the table's size (a
//! page, and whether every row fits), kept in cells of [`ResultsTable`]: what a page is
//! depends on the terminal.

use super::data::{ResultRow, Results};
use crate::tui::format::color;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{
    Cell, Row, Scrollbar, ScrollbarOrientation, ScrollbarState, Table, TableState,
};

/// What the results table is sorted by; every order but the mission's puts the worst first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SortKey {
    /// The mission file's order.
    Mission,
    /// Final pointing error, largest first.
    Pointing,
    /// Final position error, largest first.
    Position,
    /// Δv spent, largest first.
    DeltaV,
    /// Settle time, longest first; a satellite that never settled comes before all of them.
    Settle,
}

impl SortKey {
    /// The next sort `w` chooses: mission order, then pointing, position, Δv, settle time.
    pub fn next(self) -> SortKey {
        match self {
            SortKey::Mission => SortKey::Pointing,
            SortKey::Pointing => SortKey::Position,
            SortKey::Position => SortKey::DeltaV,
            SortKey::DeltaV => SortKey::Settle,
            SortKey::Settle => SortKey::Mission,
        }
    }

    /// How the table's title names the order (short: the narrowest table is 36 columns).
    pub fn title(self) -> &'static str {
        match self {
            SortKey::Mission => "mission order",
            SortKey::Pointing => "worst pointing error first",
            SortKey::Position => "worst position error first",
            SortKey::DeltaV => "largest Δv first",
            SortKey::Settle => "slowest to settle first",
        }
    }

    /// How the status line names the order when `w` chooses it.
    pub fn description(self) -> &'static str {
        match self {
            SortKey::Mission => "in mission order",
            SortKey::Pointing => "worst final pointing error first",
            SortKey::Position => "worst final position error first",
            SortKey::DeltaV => "largest Δv first",
            SortKey::Settle => "slowest to settle first, those that never settled on top",
        }
    }

    /// The indices of `rows` in this order. The sort is stable (equal figures keep the
    /// mission's order), and a figure that is not a number counts as the worst.
    pub fn order(self, rows: &[ResultRow]) -> Vec<usize> {
        let mut order: Vec<usize> = (0..rows.len()).collect();
        let badness = |row: &ResultRow| -> f64 {
            let v = match self {
                SortKey::Mission => return 0.0,
                SortKey::Pointing => row.final_pointing_arcsec,
                SortKey::Position => row.final_position_m,
                SortKey::DeltaV => row.delta_v_m_s,
                SortKey::Settle => row.settle_s.unwrap_or(f64::INFINITY),
            };
            if v.is_nan() { f64::INFINITY } else { v }
        };
        if self != SortKey::Mission {
            order.sort_by(|&a, &b| badness(&rows[b]).total_cmp(&badness(&rows[a])));
        }
        order
    }
}

/// A move through the results table's rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scroll {
    /// One row up.
    Up,
    /// One row down.
    Down,
    /// A page up.
    PageUp,
    /// A page down.
    PageDown,
    /// The first row.
    First,
    /// The last row.
    Last,
}

/// The results table's order and scroll position. Rows are counted in the sorted order.
#[derive(Debug)]
pub struct ResultsTable {
    /// The order chosen with `w`; `None` until then: mission order while every row fits,
    /// worst final pointing error first when they do not ([`ResultsTable::sort_when`]).
    pub sort: Option<SortKey>,
    /// The highlighted row; `None` until a row key is pressed (nothing is highlighted).
    pub selected: Option<usize>,
    /// The first row shown.
    pub offset: usize,
    /// Rows the table showed at the last draw, a page for PgUp and PgDn; the one figure drawing
    /// writes back (it depends on the terminal's size), 0 before the first draw.
    pub page: std::cell::Cell<usize>,
    /// Whether every row fitted (under the header, without the sort and position lines) at
    /// the last draw; true before the first.
    pub fits: std::cell::Cell<bool>,
}

impl Default for ResultsTable {
    fn default() -> Self {
        ResultsTable {
            sort: None,
            selected: None,
            offset: 0,
            page: std::cell::Cell::new(0),
            fits: std::cell::Cell::new(true),
        }
    }
}

impl ResultsTable {
    /// The order in force, given whether every row fits.
    pub fn sort_when(&self, fits: bool) -> SortKey {
        self.sort.unwrap_or(if fits {
            SortKey::Mission
        } else {
            SortKey::Pointing
        })
    }

    /// Applies `scroll` to a table of `n` rows with `page` rows shown: the selection moves
    /// (from the top row shown when there is none), a page moves the view with it, and the
    /// view follows the selection.
    pub fn scroll(&mut self, scroll: Scroll, n: usize, page: usize) {
        if n == 0 {
            return;
        }
        let page = page.max(1);
        let last = n - 1;
        let max_offset = n.saturating_sub(page);
        let offset = self.offset.min(max_offset);
        let current = self.selected.map(|s| s.min(last));
        let (selected, offset) = match (scroll, current) {
            // The first row key shows the highlight where the eye is: the top row shown.
            (Scroll::Up | Scroll::Down, None) => (offset, offset),
            (Scroll::Up, Some(s)) => (s.saturating_sub(1), offset),
            (Scroll::Down, Some(s)) => ((s + 1).min(last), offset),
            (Scroll::PageUp, s) => (
                s.unwrap_or(offset).saturating_sub(page),
                offset.saturating_sub(page),
            ),
            (Scroll::PageDown, s) => (
                (s.unwrap_or(offset) + page).min(last),
                (offset + page).min(max_offset),
            ),
            (Scroll::First, _) => (0, 0),
            (Scroll::Last, _) => (last, max_offset),
        };
        self.selected = Some(selected);
        self.offset = if selected < offset {
            selected
        } else if selected >= offset + page {
            selected + 1 - page
        } else {
            offset
        };
    }
}

/// The results table in `table` (inside the Summary panel `panel`): one row per satellite
/// under a header. While every row fits and no order was chosen it is just that, in mission
/// order. Otherwise a line above names the order (worst first by default), a line below says
/// which rows are shown, and a scrollbar on the panel's right border shows where they are.
pub fn draw(table_state: &ResultsTable, r: &Results, frame: &mut Frame, table: Rect, panel: Rect) {
    let t = table_state;
    let n = r.rows.len();
    // Every row fits under the header.
    let fits = n < usize::from(table.height);
    let sort = t.sort_when(fits);
    let framed = !fits || t.sort.is_some();
    let (above, table, below) = if framed {
        let [above, table, below] = Layout::vertical([
            Constraint::Length(1),
            Constraint::Min(2),
            Constraint::Length(1),
        ])
        .areas(table);
        (Some(above), table, Some(below))
    } else {
        (None, table, None)
    };
    let page = usize::from(table.height.saturating_sub(1)).max(1);
    // Recorded for the keys: what a page is, and which order is in force.
    t.page.set(page);
    t.fits.set(fits);
    let order = sort.order(&r.rows);
    let last = n.saturating_sub(1);
    let selected = t.selected.map(|s| s.min(last));
    // The rows from `offset`, moved (after a resize) to show the selection and no blank tail.
    let mut offset = t.offset.min(n.saturating_sub(page));
    if let Some(s) = selected {
        if s < offset {
            offset = s;
        } else if s >= offset + page {
            offset = s + 1 - page;
        }
    }
    let shown = &order[offset.min(n)..(offset + page).min(n)];
    let position = sort == SortKey::Position;
    let rows = shown.iter().map(|&i| {
        let row = &r.rows[i];
        let last_cell = if position {
            Cell::from(format!("{:.2e}", row.final_position_m))
        } else {
            Cell::from(
                row.estimation_rms_arcsec
                    .map_or("—".to_string(), |e| format!("{e:.3}")),
            )
        };
        Row::new([
            Cell::from(row.name.clone()).fg(color(i)),
            Cell::from(format!("{:.3e}", row.final_pointing_arcsec)),
            Cell::from(row.settle_s.map_or("never".to_string(), |s| format!("{s}"))),
            Cell::from(format!("{:.4}", row.delta_v_m_s)),
            last_cell,
        ])
    });
    // The sorted column is marked; sorted by position error, it takes the last column's place.
    let mark = |column: SortKey, text: &'static str| -> String {
        if sort == column {
            format!("{text}▼")
        } else {
            text.to_string()
        }
    };
    let header = Row::new([
        String::new(),
        mark(SortKey::Pointing, "point ″"),
        if sort == SortKey::Settle {
            "settle▼".to_string()
        } else {
            "settle s".to_string()
        },
        mark(SortKey::DeltaV, "Δv m/s"),
        if position {
            "pos m▼".to_string()
        } else {
            "est ″".to_string()
        },
    ])
    .style(Style::new().bold().underlined());
    let mut state = TableState::default().with_selected(selected.map(|s| s - offset));
    frame.render_stateful_widget(
        Table::new(
            rows,
            [
                Constraint::Min(3),
                Constraint::Length(9),
                Constraint::Length(8),
                Constraint::Length(7),
                Constraint::Length(if position { 7 } else { 6 }),
            ],
        )
        .header(header)
        .row_highlight_style(Style::new().reversed())
        .highlight_symbol("▶"),
        table,
        &mut state,
    );
    if let Some(above) = above {
        frame.render_widget(
            Line::from(vec![
                Span::raw("w").bold().fg(Color::Cyan),
                Span::raw(" sort: ").dim(),
                Span::raw(sort.title()).bold(),
            ]),
            above,
        );
    }
    if let Some(below) = below {
        let mut text = if n == 0 {
            "no rows".to_string()
        } else {
            format!("rows {}–{} of {n}", offset + 1, offset + shown.len())
        };
        if let Some(s) = selected {
            text.push_str(&format!(" · ▶ {} of {n}", s + 1));
        }
        frame.render_widget(Line::from(text).dim(), below);
    }
    if n > page && table.height > 1 {
        // On the panel's right border, beside the rows.
        let bar = Rect::new(panel.x + panel.width - 1, table.y + 1, 1, table.height - 1);
        let mut bar_state = ScrollbarState::new(n - page + 1)
            .position(offset)
            .viewport_content_length(page);
        frame.render_stateful_widget(
            Scrollbar::new(ScrollbarOrientation::VerticalRight)
                .begin_symbol(None)
                .end_symbol(None)
                .track_symbol(Some("│"))
                .track_style(Style::new().fg(Color::DarkGray))
                .thumb_symbol("█")
                .thumb_style(Style::new().fg(Color::Cyan)),
            bar,
            &mut bar_state,
        );
    }
}
