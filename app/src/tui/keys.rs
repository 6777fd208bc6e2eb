//! Turns a key press into a message ([`key_message`]), given what is open: the open overlay's
//! component takes the keys first (a prompt takes text, a dialog its answer), then the screen's
//! and the focused panel's, then the editor's own keys.
//!
//! **Units.** None. **Limits.** Key releases are ignored; Ctrl-C always quits.

use super::app::{App, Focus, Overlay, Screen};
use super::msg::Msg;
use super::{command, geometry, help, overlay, prompt, results, table, timeline};
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

/// Turns a key press into a message, given what is open. `None`: the key means nothing here.
pub fn key_message(app: &App, key: KeyEvent) -> Option<Msg> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
    if ctrl && key.code == KeyCode::Char('c') {
        return Some(Msg::Quit);
    }
    match &app.overlay {
        Overlay::Help => return help::keys(key),
        Overlay::Sensors => return overlay::sensors_keys(key),
        Overlay::Prompt(_) => return prompt::keys(key),
        Overlay::Unsaved(_) => return overlay::unsaved_keys(key),
        Overlay::Overwrite(_) => return overlay::overwrite_keys(key),
        Overlay::ExportOccupied { .. } => return overlay::export_occupied_keys(key),
        Overlay::Recovery(_) => return overlay::recovery_keys(key),
        Overlay::None => {}
    }
    if ctrl {
        return match key.code {
            KeyCode::Char('r') => Some(Msg::Redo),
            KeyCode::Char('s') => Some(Msg::Save),
            _ => None,
        };
    }
    let focused = match (app.screen, app.focus) {
        (Screen::Results, _) => results::keys(key),
        (Screen::Editor, Focus::Geometry) => geometry::keys(key),
        (Screen::Editor, Focus::Command) => command::keys(key),
        (Screen::Editor, Focus::Timeline) => timeline::keys(key),
        (Screen::Editor, _) => None,
    };
    focused
        .or_else(|| table::keys(key))
        .or_else(|| editor_keys(key))
}

/// The keys that mean the same wherever the focus is.
fn editor_keys(key: KeyEvent) -> Option<Msg> {
    // A terminal that reports Shift with `,` and `.` (rather than `<` and `>`).
    let shift = key.modifiers.contains(KeyModifiers::SHIFT);
    match key.code {
        KeyCode::Char('q') => Some(Msg::Quit),
        KeyCode::Char('?') | KeyCode::F(1) => Some(Msg::ToggleHelp),
        KeyCode::Esc => Some(Msg::Escape),
        KeyCode::Tab => Some(Msg::FocusNext),
        KeyCode::BackTab => Some(Msg::FocusPrev),
        KeyCode::Char('x') => Some(Msg::Nudge { axis: 0, sign: 1.0 }),
        KeyCode::Char('X') => Some(Msg::Nudge {
            axis: 0,
            sign: -1.0,
        }),
        KeyCode::Char('y') => Some(Msg::Nudge { axis: 1, sign: 1.0 }),
        KeyCode::Char('Y') => Some(Msg::Nudge {
            axis: 1,
            sign: -1.0,
        }),
        KeyCode::Char('z') => Some(Msg::Nudge { axis: 2, sign: 1.0 }),
        KeyCode::Char('Z') => Some(Msg::Nudge {
            axis: 2,
            sign: -1.0,
        }),
        KeyCode::Char(']') | KeyCode::Char('+') => Some(Msg::StepUp),
        KeyCode::Char('[') | KeyCode::Char('-') => Some(Msg::StepDown),
        KeyCode::Char('p') => Some(Msg::NextProjection),
        KeyCode::Char('f') => Some(Msg::ToggleFit),
        KeyCode::Char('t') => Some(Msg::SelectTarget),
        KeyCode::Char('c') | KeyCode::Enter => Some(Msg::EditCoordinates),
        KeyCode::Char('K') => Some(Msg::NextTargetKind),
        KeyCode::Char(',') => Some(Msg::StepTime {
            sign: -1.0,
            large: shift,
        }),
        KeyCode::Char('.') => Some(Msg::StepTime {
            sign: 1.0,
            large: shift,
        }),
        KeyCode::Char('<') => Some(Msg::StepTime {
            sign: -1.0,
            large: true,
        }),
        KeyCode::Char('>') => Some(Msg::StepTime {
            sign: 1.0,
            large: true,
        }),
        KeyCode::Char('T') => Some(Msg::EditTime),
        KeyCode::Char('n') => Some(Msg::Rename),
        KeyCode::Char('g') => Some(Msg::EditGains),
        KeyCode::Char('i') => Some(Msg::EditInertia),
        KeyCode::Char('E') => Some(Msg::ToggleSensing),
        KeyCode::Char('m') => Some(Msg::EditSensors),
        KeyCode::Char('a') | KeyCode::Insert => Some(Msg::AddSatellite),
        KeyCode::Char('d') | KeyCode::Delete => Some(Msg::DeleteSatellite),
        KeyCode::Char('u') => Some(Msg::Undo),
        KeyCode::Char('U') => Some(Msg::Redo),
        KeyCode::Char('r') => Some(Msg::Run),
        KeyCode::Char('v') => Some(Msg::ToggleResults),
        KeyCode::Char('e') => Some(Msg::Export),
        KeyCode::Char('s') => Some(Msg::Save),
        KeyCode::Char('S') => Some(Msg::SaveAs),
        KeyCode::Char('o') => Some(Msg::Open),
        KeyCode::Char('A') => Some(Msg::AddEntry),
        KeyCode::Char('D') => Some(Msg::DeleteEntry),
        KeyCode::Char('H') => Some(Msg::MoveEntry { sign: -1.0 }),
        KeyCode::Char('L') => Some(Msg::MoveEntry { sign: 1.0 }),
        KeyCode::Char('R') => Some(Msg::AutoTimeline),
        _ => None,
    }
}
