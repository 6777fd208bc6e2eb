//! The timeline panel, at the bottom of the left column for a mission with several targets or a
//! timeline: a row per target with its windows over the run as bars (`━`), the entries marked
//! on their target's row (`█`, the selected one `▓`, `▒` where one leaves its target's
//! windows), the preview time as a cursor (`│`, `▲` on the axis); under them the selected entry and, when the timeline cannot be flown, the check's
//! located error. Its edits (add, move, delete an entry, type its times, write out `Auto`'s
//! choice) are methods of [`App`] here; each goes through [`App::checked_edit`], so it is
//! re-checked at once by the core (the mission's check and the timeline's,
//! `Mission::timeline_entries`, against the windows kept in [`state::TimelineView`]) and
//! refused with the located error, the mission left as it was.
//!
//! **Units.** Seconds from the epoch; a column of bars covers `duration / width` seconds and is
//! marked if a window or an entry covers any of it. **Limits.** At most a third of the column
//! (at least 6 rows); the target rows shown follow the cursor row. An `Auto` timeline (or none,
//! with several targets) is edited as the `Manual` list it chose, so the first edit writes the
//! timeline out. The slews between entries are not drawn.

pub mod state;

use super::app::{App, Focus};
use super::format::{PASS_COLOR, TARGET_COLOR, color, cut_to, panel, seconds, short};
use super::msg::Msg;
use crate::mission::{Timeline, TimelineEntry};
use ratatui::Frame;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

/// The columns before the bars: the cursor mark and the target's name.
const LABEL_COLUMNS: u16 = 10;

/// The keys while the panel has the focus: ↑↓ (`jk`) the target row, ←→ (`hl`) the entry,
/// Enter or `c` types the selected entry's times. Adding, moving and deleting (`A`, `H` `L`,
/// `D`) and `R` work whatever the focus.
pub fn keys(key: KeyEvent) -> Option<Msg> {
    match key.code {
        KeyCode::Up | KeyCode::Char('k') => Some(Msg::TimelineRow { down: false }),
        KeyCode::Down | KeyCode::Char('j') => Some(Msg::TimelineRow { down: true }),
        KeyCode::Left | KeyCode::Char('h') => Some(Msg::TimelineEntry { next: false }),
        KeyCode::Right | KeyCode::Char('l') => Some(Msg::TimelineEntry { next: true }),
        KeyCode::Enter | KeyCode::Char('c') => Some(Msg::EditEntry),
        _ => None,
    }
}

/// A row per target, the axis, the selected entry and the check's error, within a third of
/// the column; nothing for one target without a timeline.
pub fn height(app: &App, column: Rect) -> Constraint {
    if !app.timeline_shown() {
        return Constraint::Length(0);
    }
    // The targets' rows, the axis, the rows under it, the borders.
    let rows = app.mission.targets().len() as u16 + 1 + extra_rows(app) + 2;
    Constraint::Length(rows.min((column.height / 3).max(6)))
}

/// The rows under the targets' rows besides the axis: the selected entry, and the error.
fn extra_rows(app: &App) -> u16 {
    1 + u16::from(app.timeline.problem().is_some())
}

/// The panel: the targets' windows and the entries over the run, the cursor at the preview
/// time, the selected entry, the check's verdict.
pub fn draw(app: &App, frame: &mut Frame, area: Rect) {
    let tl = &app.timeline;
    let targets = app.mission.targets();
    let t = app.preview_t_s;
    let entries = tl.entries();
    let kind = match &app.mission.timeline {
        Some(Timeline::Manual(_)) => "Manual",
        _ => "Auto",
    };
    let active = tl.active_entry(t);
    let pointing = match active.and_then(|k| entries.get(k)) {
        Some(e) => format!(" → {}", name_of(app, e.target)),
        None => String::new(),
    };
    let count = match entries.len() {
        1 => "1 entry".to_string(),
        n => format!("{n} entries"),
    };
    let mut title = format!(
        " Timeline · {kind} · {count} · t = {}{pointing} ",
        seconds(t)
    );
    // The target rows the area holds besides the axis and the lines under it, following the
    // cursor row.
    let extra = extra_rows(app) + 1;
    let shown = usize::from(area.height.saturating_sub(2 + extra)).max(1);
    let first = tl
        .row
        .saturating_sub(shown / 2)
        .min(targets.len().saturating_sub(shown));
    if shown < targets.len() {
        title.push_str(&format!(
            "· rows {}–{} of {} ",
            first + 1,
            (first + shown).min(targets.len()),
            targets.len()
        ));
    }
    let block = panel(title, app.focus == Focus::Timeline).title_bottom(Line::from(
        " A add · D delete · H L move · c times · R auto ",
    ));
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let width = inner.width.saturating_sub(LABEL_COLUMNS).max(1);
    let duration = app.mission.sim.duration_s.max(0.0);
    // The column of `t`, and the span of column `c`.
    let column_of = |t: f64| -> usize {
        if duration > 0.0 {
            ((t / duration * f64::from(width)) as usize).min(usize::from(width) - 1)
        } else {
            0
        }
    };
    let span_of = |c: usize| {
        let w = duration / f64::from(width);
        (c as f64 * w, (c + 1) as f64 * w)
    };
    let cursor = column_of(t);
    let mut lines: Vec<Line> = Vec::new();
    for (i, target) in targets.iter().enumerate().skip(first).take(shown) {
        let mark = if i == tl.row { "▶" } else { " " };
        let mut label = Span::raw(format!(
            "{mark}{:<w$}",
            cut_to(&target.name, usize::from(LABEL_COLUMNS) - 2),
            w = usize::from(LABEL_COLUMNS) - 1
        ))
        .fg(TARGET_COLOR);
        if i == app.target_index() {
            label = label.bold();
        }
        if i == tl.row && app.focus == Focus::Timeline {
            label = label.reversed();
        }
        let mut spans = vec![label];
        let windows = tl.windows.get(i).map_or(&[][..], Vec::as_slice);
        for c in 0..usize::from(width) {
            let (a, b) = span_of(c);
            let covers =
                |from: f64, to: f64| from < b && to > a || (from == to && from >= a && from < b);
            let entry = entries
                .iter()
                .enumerate()
                .find(|(_, e)| e.target == i && covers(e.from_s, e.to_s))
                .map(|(k, _)| k);
            let window = windows.iter().any(|&(wa, wb)| covers(wa, wb));
            let span = if c == cursor {
                Span::raw("│").fg(Color::White).bold()
            } else {
                match entry {
                    // Where an entry leaves its target's windows.
                    Some(_) if !window => Span::raw("▒").fg(Color::LightRed).bold(),
                    Some(k) if k == tl.entry => Span::raw("▓").fg(PASS_COLOR).bold(),
                    Some(_) => Span::raw("█").fg(color(i)),
                    None if window => Span::raw("━").fg(Color::DarkGray),
                    None => Span::raw(" "),
                }
            };
            spans.push(span);
        }
        lines.push(Line::from(spans));
    }
    lines.push(axis(duration, width, cursor));
    lines.push(entry_line(app));
    if let Some(e) = tl.problem() {
        lines.push(
            Line::from(cut_to(&format!("✖ {e}"), usize::from(inner.width))).fg(Color::LightRed),
        );
    }
    frame.render_widget(Paragraph::new(lines), inner);
}

/// The time axis under the bars: `0` and the run's end, `▲` under the cursor.
fn axis(duration: f64, width: u16, cursor: usize) -> Line<'static> {
    let w = usize::from(width);
    let mut cells: Vec<char> = vec![' '; w];
    let mut put = |at: usize, text: &str| {
        for (k, ch) in text.chars().enumerate() {
            if let Some(cell) = cells.get_mut(at + k) {
                *cell = ch;
            }
        }
    };
    let end = seconds(duration);
    put(0, "0");
    put(w.saturating_sub(end.chars().count()), &end);
    put(cursor, "▲");
    Line::from(vec![
        Span::raw(" ".repeat(usize::from(LABEL_COLUMNS))),
        Span::raw(cells.into_iter().collect::<String>()).dim(),
    ])
}

/// The selected entry: where the file writes it, its target, its span.
fn entry_line(app: &App) -> Line<'static> {
    let entries = app.timeline.entries();
    let Some(e) = entries.get(app.timeline.entry) else {
        return Line::from(" no entries · A adds one for the ▶ row's target at the preview time")
            .dim();
    };
    let k = app.timeline.entry;
    let place = match &app.mission.timeline {
        Some(Timeline::Manual(_)) => format!("timeline[{k}]"),
        _ => format!("Auto's {} of {}", k + 1, entries.len()),
    };
    Line::from(vec![
        Span::raw(format!(" ▓ {place} ")).fg(PASS_COLOR).bold(),
        Span::raw(format!("\"{}\"", name_of(app, e.target))).fg(TARGET_COLOR),
        Span::raw(format!(
            " {} → {} s ({})",
            short(e.from_s, 3),
            short(e.to_s, 3),
            seconds(e.to_s - e.from_s)
        )),
        Span::raw(match &app.mission.timeline {
            Some(Timeline::Manual(_)) => String::new(),
            _ => " · an edit writes it out as Manual".to_string(),
        })
        .dim(),
    ])
}

/// Target `i`'s name (`?` for an entry naming no target).
fn name_of(app: &App, i: usize) -> String {
    app.mission
        .targets()
        .get(i)
        .map_or("?".to_string(), |t| t.name.clone())
}

impl App {
    /// Whether the timeline panel is shown: several targets, or a timeline written.
    pub fn timeline_shown(&self) -> bool {
        self.mission.targets().len() > 1 || self.mission.timeline.is_some()
    }

    /// The status line's words for what is pointed at at `t_s`: `pointing at "T2"
    /// (timeline[1])`.
    pub(super) fn pointing_text(&self, t_s: f64) -> String {
        let tl = &self.timeline;
        match tl
            .active_entry(t_s)
            .and_then(|k| tl.entries().get(k).map(|e| (k, e)))
        {
            Some((k, e)) => {
                let place = match &self.mission.timeline {
                    Some(Timeline::Manual(_)) => format!("timeline[{k}]"),
                    _ => format!("Auto's entry {}", k + 1),
                };
                let when = if t_s < e.from_s {
                    ", next"
                } else if t_s >= e.to_s {
                    ", held after it"
                } else {
                    ""
                };
                format!(
                    "pointing at \"{}\" ({place}{when})",
                    name_of(self, e.target)
                )
            }
            None => "no timeline entry".to_string(),
        }
    }

    /// Moves the cursor to the next target row (`down`) or the previous one.
    pub(super) fn select_timeline_row(&mut self, down: bool) {
        let n = self.mission.targets().len();
        let tl = &mut self.timeline;
        tl.row = if down {
            (tl.row + 1).min(n.saturating_sub(1))
        } else {
            tl.row.saturating_sub(1)
        };
    }

    /// Selects the next entry (`next`) or the previous one, and its target's row.
    pub(super) fn select_entry(&mut self, next: bool) {
        let n = self.timeline.entries().len();
        if n == 0 {
            return self.error("the timeline has no entries: A adds one for the ▶ row's target");
        }
        let tl = &mut self.timeline;
        tl.entry = if next {
            (tl.entry + 1).min(n - 1)
        } else {
            tl.entry.saturating_sub(1)
        };
        if let Some(e) = tl.entries().get(tl.entry) {
            tl.row = e.target.min(self.mission.targets().len().saturating_sub(1));
        }
    }

    /// The timeline as a `Manual` list to edit: the one written, or the entries `Auto` chose.
    fn manual_list(&self) -> Result<Vec<TimelineEntry>, String> {
        if !self.timeline_shown() {
            return Err(
                "the mission has one target and no timeline: the timeline keys need several targets (targets: [(…), …])"
                    .into(),
            );
        }
        match &self.mission.timeline {
            Some(Timeline::Manual(list)) => Ok(list.clone()),
            _ => match self.timeline.verdict() {
                Ok(entries) => Ok(self.written(entries.as_deref().unwrap_or_default())),
                Err(e) => Err(format!("the Auto timeline cannot be planned: {e}")),
            },
        }
    }

    /// `entries` as the file writes them: each target by name, the structure left to
    /// `guidance.structure` where it is that.
    fn written(&self, entries: &[boresight_core::flight::Entry]) -> Vec<TimelineEntry> {
        entries
            .iter()
            .map(|e| TimelineEntry {
                target: name_of(self, e.target),
                from_s: e.from_s,
                to_s: e.to_s,
                structure: (e.structure != self.mission.guidance.structure).then_some(e.structure),
            })
            .collect()
    }

    /// Writes `list` as the `Manual` timeline through [`App::checked_edit`]; a refusal is the
    /// status line's, located.
    fn set_timeline(&mut self, what: &str, list: Vec<TimelineEntry>) -> bool {
        match self.checked_edit(what, |m| m.timeline = Some(Timeline::Manual(list))) {
            Ok(()) => true,
            Err(e) => {
                self.error(format!("refused: {e}"));
                false
            }
        }
    }

    /// Adds an entry for the cursor row's target at the preview time: the window of that
    /// target containing it, cut to the gap between the entries before and after it less the
    /// slews the check needs from and to them (each rounded out to the next second).
    pub(super) fn add_entry(&mut self) {
        if let Err(e) = self.try_add_entry() {
            self.error(e);
        }
    }

    fn try_add_entry(&mut self) -> Result<(), String> {
        let mut list = self.manual_list()?;
        let i = self.timeline.row;
        let t = self.preview_t_s;
        let name = name_of(self, i);
        let windows = self.timeline.windows.get(i).cloned().unwrap_or_default();
        let Some(&(a, b)) = windows.iter().find(|&&(a, b)| a <= t && t <= b) else {
            return Err(format!(
                "\"{name}\" cannot be pointed at at t = {}: {} (, . move the preview time)",
                seconds(t),
                windows_text(&windows)
            ));
        };
        if let Some((k, e)) = list
            .iter()
            .enumerate()
            .find(|(_, e)| e.from_s <= t && t < e.to_s)
        {
            return Err(format!(
                "t = {} is inside timeline[{k}] (\"{}\" {} → {} s): move the preview time into a gap (, .), or D deletes it",
                seconds(t),
                e.target,
                short(e.from_s, 3),
                short(e.to_s, 3)
            ));
        }
        let at = list.iter().position(|e| e.from_s > t).unwrap_or(list.len());
        let index_of = |name: &str| self.mission.targets().iter().position(|x| x.name == name);
        let slew = |from: (usize, f64), to: (usize, f64)| -> Result<f64, String> {
            match &self.timeline.motions {
                Ok(motions) => self
                    .mission
                    .timeline_slew_s(motions, from, to)
                    .map_err(|e| e.to_string()),
                Err(e) => Err(e.to_string()),
            }
        };
        let mut from = a;
        if let Some(p) = at.checked_sub(1).map(|k| &list[k])
            && let Some(j) = index_of(&p.target)
        {
            let s = slew((j, p.to_s), (i, p.to_s))?;
            from = from.max((p.to_s + s).ceil() + 1.0);
        }
        let mut to = b;
        if let Some(n) = list.get(at)
            && let Some(j) = index_of(&n.target)
        {
            let s = slew((i, n.from_s), (j, n.from_s))?;
            to = to.min((n.from_s - s).floor() - 1.0);
        }
        if from >= to {
            return Err(format!(
                "no room for \"{name}\" at t = {}: the gap around it, less the slews from and to the entries beside it, is empty",
                seconds(t)
            ));
        }
        list.insert(
            at,
            TimelineEntry {
                target: name.clone(),
                from_s: from,
                to_s: to,
                structure: None,
            },
        );
        let what = format!(
            "added timeline[{at}]: \"{name}\" {} → {} s",
            short(from, 3),
            short(to, 3)
        );
        if self.set_timeline(&what, list) {
            self.timeline.entry = at;
        }
        Ok(())
    }

    /// Moves the selected entry earlier (`sign` −1) or later (+1) by ten output intervals.
    pub(super) fn move_entry(&mut self, sign: f64) {
        let step = sign * self.time_step_s(true);
        self.change_entry(|e| {
            e.from_s += step;
            e.to_s += step;
        });
    }

    /// Gives the selected entry the span `[from_s, to_s]` (the entry prompt's).
    pub(super) fn set_entry_times(&mut self, from_s: f64, to_s: f64) -> Result<(), String> {
        let k = self.timeline.entry;
        let mut list = self.manual_list()?;
        let Some(e) = list.get_mut(k) else {
            return Err("the timeline has no entries: A adds one".into());
        };
        e.from_s = from_s;
        e.to_s = to_s;
        let what = format!(
            "timeline[{k}]: \"{}\" {} → {} s",
            e.target,
            short(from_s, 3),
            short(to_s, 3)
        );
        self.checked_edit(&what, |m| m.timeline = Some(Timeline::Manual(list)))
    }

    /// The selected entry's `from_s, to_s`, as its prompt starts.
    pub(super) fn entry_text(&self) -> Result<String, String> {
        let list = self.manual_list()?;
        list.get(self.timeline.entry)
            .map(|e| format!("{}, {}", short(e.from_s, 3), short(e.to_s, 3)))
            .ok_or_else(|| "the timeline has no entries: A adds one".into())
    }

    /// The selected entry's place and target, for a prompt's title.
    pub(super) fn entry_name(&self) -> String {
        let k = self.timeline.entry;
        match self.timeline.entries().get(k) {
            Some(e) => format!("timeline[{k}] \"{}\"", name_of(self, e.target)),
            None => format!("timeline[{k}]"),
        }
    }

    fn change_entry(&mut self, change: impl FnOnce(&mut TimelineEntry)) {
        let k = self.timeline.entry;
        let mut list = match self.manual_list() {
            Ok(list) => list,
            Err(e) => return self.error(e),
        };
        let Some(e) = list.get_mut(k) else {
            return self.error("the timeline has no entries: A adds one");
        };
        change(e);
        let what = format!(
            "moved timeline[{k}] (\"{}\") to {} → {} s",
            e.target,
            short(e.from_s, 3),
            short(e.to_s, 3)
        );
        self.set_timeline(&what, list);
    }

    /// Deletes the selected entry.
    pub(super) fn delete_entry(&mut self) {
        let k = self.timeline.entry;
        let mut list = match self.manual_list() {
            Ok(list) => list,
            Err(e) => return self.error(e),
        };
        if k >= list.len() {
            return self.error("the timeline has no entries to delete");
        }
        let e = list.remove(k);
        let what = format!(
            "deleted timeline[{k}] (\"{}\" {} → {} s)",
            e.target,
            short(e.from_s, 3),
            short(e.to_s, 3)
        );
        if self.set_timeline(&what, list) {
            self.timeline.entry = k.min(self.timeline.entries().len().saturating_sub(1));
        }
    }

    /// Replaces the timeline by the entries `Auto` chooses (the best priority-weighted
    /// observed time), written out as a `Manual` list that can be edited.
    pub(super) fn auto_timeline(&mut self) {
        if !self.timeline_shown() {
            return self.error(
                "the mission has one target and no timeline: Auto needs several targets (targets: [(…), …])",
            );
        }
        let mut auto = self.mission.clone();
        auto.timeline = Some(Timeline::Auto);
        let entries = match self.timeline.check(&auto) {
            Ok(entries) => entries.unwrap_or_default(),
            Err(e) => return self.error(format!("Auto cannot plan the timeline: {e}")),
        };
        let list = self.written(&entries);
        if self.mission.timeline == Some(Timeline::Manual(list.clone())) {
            return self.info("the timeline is Auto's choice already");
        }
        let what = format!(
            "timeline: Auto's choice, {} entries written out as Manual",
            list.len()
        );
        if self.set_timeline(&what, list) {
            self.timeline.entry = 0;
        }
    }
}

/// A target's windows for the status line: `its windows are [0, 600] s, …`, or none.
fn windows_text(windows: &[(f64, f64)]) -> String {
    if windows.is_empty() {
        return "it has no window during the run".into();
    }
    let shown: Vec<String> = windows
        .iter()
        .take(4)
        .map(|(a, b)| format!("[{}, {}]", short(*a, 1), short(*b, 1)))
        .collect();
    let more = if windows.len() > 4 {
        format!(" and {} more", windows.len() - 4)
    } else {
        String::new()
    };
    format!("its windows are {} s{more}", shown.join(", "))
}
