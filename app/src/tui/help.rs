//! The keys: every key and what it does ([`KEYS`], the help overlay `?`), and the key line at
//! the bottom of the screen, which shows the keys of the screen and the selection.
//!
//! **Units.** The help's last lines state the frames: LVLH metres, q_d Shuster scalar-last.
//! **Limits.** The key line leaves out the less needed keys (focus, select, step, save, in that
//! order) when they do not fit the terminal's width.

use super::app::{App, Focus, Screen};
use super::format::overlay_box;
use super::msg::Msg;
use super::track::Kind;
use ratatui::Frame;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::Rect;
use ratatui::style::{Color, Stylize};
use ratatui::text::{Line, Span};

/// While the key list is open, any key closes it, except `q`, which still quits.
pub fn keys(key: KeyEvent) -> Option<Msg> {
    match key.code {
        KeyCode::Char('q') => Some(Msg::Quit),
        _ => Some(Msg::ToggleHelp),
    }
}

/// Every key, in the order the help overlay lists them.
pub const KEYS: &[(&str, &str)] = &[
    (
        "?  F1",
        "this help (any other key closes it; q still quits)",
    ),
    (
        "q  Ctrl-C",
        "quit (asks first if there are unsaved changes)",
    ),
    (
        "Tab  Shift-Tab",
        "next / previous panel: table, geometry, command, timeline (several targets)",
    ),
    (
        "↑↓←→  hjkl",
        "select (table, command, results; timeline ↑↓ row, ←→ entry); nudge (geometry)",
    ),
    (
        "PgUp PgDn",
        "depth nudge (geometry), scroll (command); results: page, Home End first/last",
    ),
    (
        "w",
        "results: sort worst first by pointing, position, Δv, settle; mission order",
    ),
    (
        "x X  y Y  z Z",
        "nudge the selection by +/− one step along LVLH x, y, z",
    ),
    ("[ ]  - +", "smaller / larger step (1 mm … 1 km)"),
    ("t", "select the target"),
    (
        "c  Enter",
        "exact coordinates (site: lat, lon, alt, mask; star: RA, Dec); timeline: times",
    ),
    (
        "K",
        "target selected: switch its kind, LVLH point → ground site → star",
    ),
    (
        ", .  < >  T",
        "preview time −/+ one output interval, < > ten at once; T types it",
    ),
    (
        "a  Insert",
        "add a satellite (a copy of the selected one, on the formation's circle)",
    ),
    ("d  Delete", "delete the selected satellite"),
    (
        "n  i  g",
        "rename the selection, target too; edit its inertia; g: the gains K_q (eq 40)",
    ),
    (
        "E  m",
        "E: sensing Ideal ↔ Estimated (adds seed 2's sensors); m: edit the sensors",
    ),
    ("u  U  Ctrl-R", "undo; redo"),
    (
        "p  f",
        "projection x-y, x-z, z-y (the report's plot); f: zoom on the formation or not",
    ),
    (
        "A D  H L  R",
        "timeline: add an entry (▶ row, at t), delete, move −/+ 10 steps; R: Auto's",
    ),
    (
        "r",
        "run the closed-loop simulation in the background (Esc cancels)",
    ),
    ("v", "switch between the editor and the results"),
    (
        "e",
        "export the PNG report of the last run (asks for the directory)",
    ),
    (
        "s  Ctrl-S  S",
        "save (atomically) to the opened file, or ask for a name; S: save as",
    ),
    ("o", "open a mission file"),
    ("Esc", "close a prompt; cancel a run; leave the results"),
];

/// The key list over `area`.
pub fn draw(frame: &mut Frame, area: Rect) {
    let mut lines: Vec<Line> = KEYS
        .iter()
        .map(|(k, what)| {
            Line::from(vec![
                Span::raw(format!(" {k:<16}")).bold().fg(Color::Cyan),
                Span::raw(what.to_string()),
            ])
        })
        .collect();
    lines.push(Line::from(""));
    lines.push(
        Line::from(" Positions: LVLH metres (+y radial out, +z orbit normal, +x = y × z).").dim(),
    );
    lines.push(Line::from(" q_d: Shuster scalar-last (q1 q2 q3 q4), LVLH → body, q4 ≥ 0.").dim());
    overlay_box(frame, area, " Keys ", lines, 96, Color::Cyan);
}

/// The key line: the keys of the screen and the selection, the less needed ones left out
/// (focus, select, step, save, in that order) when they do not fit in `width`.
pub fn key_line(app: &App, width: u16) -> Line<'static> {
    let editor_keys = || {
        if app.focus == Focus::Timeline {
            return vec![
                ("?", "help"),
                ("q", "quit"),
                ("Tab", "focus"),
                ("↑↓ ←→", "row, entry"),
                ("A D", "add, delete"),
                ("H L", "move"),
                ("c", "times"),
                ("R", "Auto"),
                (", .", "time"),
                ("u", "undo"),
                ("s", "save"),
            ];
        }
        let mut keys: Vec<(&str, &str)> = vec![
            ("?", "help"),
            ("q", "quit"),
            ("Tab", "focus"),
            ("↑↓", "select"),
        ];
        let kind = app.target_kind();
        match (app.target_selected(), kind) {
            (true, Kind::Ground) => keys.extend([("c", "site"), ("K", "kind")]),
            (true, Kind::Star) => keys.extend([("c", "star"), ("K", "kind")]),
            (true, Kind::Lvlh) => keys.extend([
                ("xX yY zZ", "nudge"),
                ("[ ]", "step"),
                ("c", "coords"),
                ("K", "kind"),
            ]),
            (false, _) => keys.extend([("xX yY zZ", "nudge"), ("[ ]", "step"), ("c", "coords")]),
        }
        keys.push((", .", "time"));
        if app.timeline_shown() {
            keys.push(("A D H L R", "timeline"));
        }
        keys.extend([
            ("E m", "sensing"),
            ("u", "undo"),
            ("r", "run"),
            ("s", "save"),
        ]);
        keys
    };
    let keys: Vec<(&str, &str)> = match app.screen {
        Screen::Editor => editor_keys(),
        // The table's keys when it has more rows than it shows (read after the body is
        // drawn, which records that), with a shorter export hint so that the line still
        // fits the narrowest screen.
        Screen::Results if !app.results.table.fits.get() => vec![
            ("?", "help"),
            ("q", "quit"),
            ("v/Esc", "editor"),
            ("↑↓ PgUp/Dn", "rows"),
            ("w", "sort"),
            ("e", "export"),
            ("r", "run again"),
            ("s", "save mission"),
        ],
        Screen::Results => vec![
            ("?", "help"),
            ("q", "quit"),
            ("v/Esc", "editor"),
            ("e", "export PNG report"),
            ("r", "run again"),
            ("s", "save mission"),
        ],
    };
    let cost = |keys: &[(&str, &str)]| -> usize {
        keys.iter()
            .map(|(k, what)| k.chars().count() + what.chars().count() + 3)
            .sum()
    };
    let mut keys = keys;
    for drop in ["Tab", "↑↓", "[ ]", "s"] {
        if cost(&keys) <= usize::from(width) {
            break;
        }
        keys.retain(|(k, _)| *k != drop);
    }
    let mut spans = Vec::new();
    for (k, what) in keys {
        spans.push(Span::raw(format!(" {k}")).bold().fg(Color::Cyan));
        spans.push(Span::raw(format!(" {what} ")));
    }
    Line::from(spans)
}
