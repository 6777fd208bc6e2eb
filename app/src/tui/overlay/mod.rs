//! What is drawn over the screen besides the prompts and the key list: the sensors list (`m`,
//! its cursor in [`SensorsList`], `app.sensors_list`) and the dialogs (unsaved changes before
//! quitting or opening, replacing an existing file), with their keys; and the flow they guard
//! (save first, or go on).
//!
//! **Units.** A sensor field in the file's unit (its list says which). **Limits.** A list taller
//! than the screen shows the part around the cursor.

pub mod state;
pub use state::SensorsList;

use super::app::{App, Overlay, Pending, RunStatus};
use super::format::{dialog, overlay_box, short};
use super::msg::{Effect, Msg};
use super::sensor_fields::{self, SensorField};
use crate::mission::Sensing;
use ratatui::Frame;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::Rect;
use ratatui::style::{Color, Stylize};
use ratatui::text::{Line, Span};
use std::path::{Path, PathBuf};

/// The sensors list's keys: the arrows and `jk` move the cursor, Enter and `c` edit the field,
/// `E` switches sensing, `u` and `U` undo and redo, Esc and `m` close it.
pub fn sensors_keys(key: KeyEvent) -> Option<Msg> {
    match key.code {
        KeyCode::Up | KeyCode::Char('k') => Some(Msg::SensorCursor { down: false }),
        KeyCode::Down | KeyCode::Char('j') => Some(Msg::SensorCursor { down: true }),
        KeyCode::Enter | KeyCode::Char('c') => Some(Msg::EditSensorField),
        KeyCode::Char('E') => Some(Msg::ToggleSensing),
        KeyCode::Char('u') => Some(Msg::Undo),
        KeyCode::Char('U') => Some(Msg::Redo),
        KeyCode::Char('q') => Some(Msg::Quit),
        KeyCode::Esc | KeyCode::Char('m') => Some(Msg::Escape),
        _ => None,
    }
}

/// The unsaved-changes dialog's keys: `s` or `y` saves first, `d` discards, Esc, `n` or `c`
/// goes back.
pub fn unsaved_keys(key: KeyEvent) -> Option<Msg> {
    match key.code {
        KeyCode::Char('s' | 'y') => Some(Msg::Confirm),
        KeyCode::Char('d') => Some(Msg::Discard),
        KeyCode::Esc | KeyCode::Char('n' | 'c') => Some(Msg::Escape),
        _ => None,
    }
}

/// The replace-file dialog's keys: `y` replaces, Esc or `n` goes back.
pub fn overwrite_keys(key: KeyEvent) -> Option<Msg> {
    match key.code {
        KeyCode::Char('y') => Some(Msg::Confirm),
        KeyCode::Esc | KeyCode::Char('n') => Some(Msg::Escape),
        _ => None,
    }
}

/// The export dialog's keys: `f` writes into the fresh folder, `y` into the one asked for,
/// Esc or `n` goes back.
pub fn export_occupied_keys(key: KeyEvent) -> Option<Msg> {
    match key.code {
        KeyCode::Char('f') => Some(Msg::ExportFresh),
        KeyCode::Char('y') => Some(Msg::Confirm),
        KeyCode::Esc | KeyCode::Char('n') => Some(Msg::Escape),
        _ => None,
    }
}

/// The recovery dialog's keys: `r` restores the edits, `d` deletes the file, Esc keeps it
/// for later.
pub fn recovery_keys(key: KeyEvent) -> Option<Msg> {
    match key.code {
        KeyCode::Char('r') => Some(Msg::RestoreRecovery),
        KeyCode::Char('d') => Some(Msg::DeleteRecovery),
        KeyCode::Esc => Some(Msg::Escape),
        _ => None,
    }
}

/// The dialog for an export into `dir`, which holds `other`'s report.
pub fn draw_export_occupied(
    dir: &Path,
    other: &(String, String),
    fresh: &Path,
    frame: &mut Frame,
    area: Rect,
) {
    dialog(
        frame,
        area,
        "Folder holds another report",
        vec![
            Line::from(format!(
                "{} holds the report of \"{}\" ({}).",
                dir.display(),
                other.0,
                other.1
            )),
            Line::from("Written into it, the two missions' files would be mixed."),
            Line::from(""),
            Line::from(vec![
                Span::raw("f").bold(),
                Span::raw(format!(" write into {} instead   ", fresh.display())),
            ]),
            Line::from(vec![
                Span::raw("y").bold(),
                Span::raw(" write into it anyway   "),
                Span::raw("Esc").bold(),
                Span::raw(" go back"),
            ]),
        ],
    );
}

/// The dialog offering the recovery file `path`.
pub fn draw_recovery(path: &Path, frame: &mut Frame, area: Rect) {
    dialog(
        frame,
        area,
        "Unsaved edits found",
        vec![
            Line::from(format!(
                "{} holds edits of this mission that were not saved when the workbench was ended.",
                path.display()
            )),
            Line::from(""),
            Line::from(vec![
                Span::raw("r").bold(),
                Span::raw(" restore them (then s saves)   "),
                Span::raw("d").bold(),
                Span::raw(" delete the file   "),
                Span::raw("Esc").bold(),
                Span::raw(" keep it for later"),
            ]),
        ],
    );
}

/// The unsaved-changes dialog, before `pending`.
pub fn draw_unsaved(pending: &Pending, frame: &mut Frame, area: Rect) {
    let what = match pending {
        Pending::Quit => "quitting".to_string(),
        Pending::Open(p) => format!("opening {}", p.display()),
    };
    dialog(
        frame,
        area,
        "Unsaved changes",
        vec![
            Line::from(format!("The mission has unsaved changes. Before {what}:")),
            Line::from(""),
            Line::from(vec![
                Span::raw("s").bold(),
                Span::raw(" save first   "),
                Span::raw("d").bold(),
                Span::raw(" discard the changes   "),
                Span::raw("Esc").bold(),
                Span::raw(" go back"),
            ]),
        ],
    );
}

/// The replace-file dialog for `path`.
pub fn draw_overwrite(path: &Path, frame: &mut Frame, area: Rect) {
    dialog(
        frame,
        area,
        "Replace file?",
        vec![
            Line::from(format!("{} already exists.", path.display())),
            Line::from(""),
            Line::from(vec![
                Span::raw("y").bold(),
                Span::raw(" replace it (its content is kept as .bak)   "),
                Span::raw("Esc").bold(),
                Span::raw(" go back"),
            ]),
        ],
    );
}

impl App {
    /// The sensors' editable fields, in the list's order (none without sensors).
    pub fn sensor_list(&self) -> Vec<SensorField> {
        self.mission
            .sensors
            .as_ref()
            .map_or_else(Vec::new, sensor_fields::fields)
    }

    /// The field under the sensors list's cursor.
    pub fn sensor_field(&self) -> Option<SensorField> {
        let list = self.sensor_list();
        let n = list.len();
        list.get(self.sensors_list.cursor.min(n.saturating_sub(1)))
            .copied()
    }

    /// The save of the mission to `path`, or why it is refused: a mission that fails the
    /// check, or whose formation cannot be planned where the run starts, would not load (the
    /// loader and `boresight plan` refuse it), so it is never written over a good file.
    pub(super) fn save_effect(&self, path: PathBuf, replace: bool) -> Result<Effect, String> {
        let refused = |why: String| {
            format!("not saved: {why} — the file would not load; fix it, or u undoes the edit")
        };
        self.mission.check().map_err(|e| refused(e.to_string()))?;
        self.start_plan().map_err(refused)?;
        // Saving over the file that was opened needs no question.
        let replace = replace || self.path.as_ref() == Some(&path);
        Ok(Effect::Save {
            path,
            mission: Box::new(self.mission.clone()),
            origin: self.path.clone(),
            replace,
        })
    }

    /// [`App::save_effect`], a refusal shown on the status line (and what was to follow the
    /// save dropped).
    pub(super) fn save(&mut self, path: PathBuf, replace: bool) -> Option<Effect> {
        match self.save_effect(path, replace) {
            Ok(effect) => Some(effect),
            Err(e) => {
                self.after_save = None;
                self.error(e);
                None
            }
        }
    }

    /// The export of the last run into `dir` (`anyway`: even over another mission's report),
    /// which `e` remembers for the next export.
    pub(super) fn export_into(&mut self, dir: PathBuf, anyway: bool) -> Effect {
        self.export_dir = dir.clone();
        self.exporting = true;
        self.info(format!("exporting the report into {} …", dir.display()));
        Effect::Export { dir, anyway }
    }

    /// Runs `pending` now, or asks first when there are unsaved changes.
    pub(super) fn guard(&mut self, pending: Pending) -> Option<Effect> {
        if self.is_modified() {
            self.overlay = Overlay::Unsaved(pending);
            None
        } else {
            self.proceed(pending)
        }
    }

    pub(super) fn proceed(&mut self, pending: Pending) -> Option<Effect> {
        match pending {
            Pending::Quit => {
                self.quit = true;
                if matches!(self.run, RunStatus::Running { .. }) {
                    Some(Effect::CancelRun)
                } else {
                    None
                }
            }
            Pending::Open(path) => Some(Effect::Open(path)),
        }
    }
}

/// What a sensor field belongs to: `Gyro` or `Star tracker 1` (counted from 1 on screen).
pub fn sensor_owner(field: SensorField) -> String {
    match field.tracker() {
        None => "Gyro".to_string(),
        Some(j) => format!("Star tracker {}", j + 1),
    }
}

/// The sensors' fields (`m`): the sensing mode, the gyro's fields, and each star tracker's under
/// its reference direction, with the field under the cursor highlighted. A list taller than
/// the screen shows the part around the cursor.
pub fn draw_sensors(app: &App, frame: &mut Frame, area: Rect) {
    let Some(sensors) = &app.mission.sensors else {
        return;
    };
    let list = app.sensor_list();
    let cursor = app.sensor_field();
    let mut lines: Vec<Line> = Vec::new();
    // The line the cursor is on, to keep it in view.
    let mut cursor_line = 0;
    let mut owner = None;
    for field in &list {
        if Some(field.tracker()) != owner {
            owner = Some(field.tracker());
            lines.push(Line::from(""));
            let head = match field.tracker().and_then(|j| sensors.star_trackers.get(j)) {
                None => format!(" Gyro · sampled every {} s", short(sensors.gyro.dt_s, 6)),
                Some(t) => format!(" {} · reference direction {}", sensor_owner(*field), {
                    let [x, y, z] = t.reference_direction.map(|v| short(v, 6));
                    format!("({x}, {y}, {z}) inertial")
                }),
            };
            lines.push(Line::from(head).bold());
        }
        let on = Some(*field) == cursor;
        if on {
            cursor_line = lines.len();
        }
        let mark = if on { "▶" } else { " " };
        let row = Line::from(vec![
            Span::raw(format!(" {mark} {:<34}", field.what())),
            Span::raw(format!("{:>18}", field.text(sensors))).bold(),
            Span::raw(format!(" {:<13}", field.unit())),
            Span::raw(field.key().to_string()).dim(),
        ]);
        lines.push(if on { row.reversed() } else { row });
    }
    let mode = app.mission.sensing_mode();
    let mut head = vec![Line::from(vec![
        Span::raw(" sensing ").dim(),
        Span::raw(format!("{mode:?}")).bold().fg(match mode {
            Sensing::Estimated => Color::LightGreen,
            Sensing::Ideal => Color::White,
        }),
        Span::raw(match mode {
            Sensing::Estimated => " · the attitude law flies on the MEKF's estimate",
            Sensing::Ideal => " · the attitude law uses the true attitude (the sensors are kept)",
        }),
    ])];
    let foot = vec![
        Line::from(""),
        Line::from(" ↑↓ jk select · Enter c edit · E sensing · u undo · Esc m close").dim(),
    ];
    // Room for the list between the head, the foot and the borders.
    let room = usize::from(area.height)
        .saturating_sub(head.len() + foot.len() + 2)
        .max(1);
    let first = if lines.len() <= room {
        0
    } else {
        cursor_line.saturating_sub(room / 2).min(lines.len() - room)
    };
    head.extend(lines.into_iter().skip(first).take(room));
    head.extend(foot);
    overlay_box(
        frame,
        area,
        " Sensors · every satellite ",
        head,
        96,
        Color::Cyan,
    );
}
