//! The text prompts: what each asks for ([`PromptKind`]), the open prompt and its text
//! ([`Prompt`]), its keys, its drawing, the value it starts with and what submitting it does.
//!
//! **Units.** As each kind's hint says: positions in LVLH metres, a site's latitude, longitude
//! and mask and a star's RA and Dec in degrees, altitudes in metres, the time in seconds, K_q
//! in N·m, inertia in kg·m², a sensor field in the file's unit. **Limits.** One line of text; a
//! refused submission keeps the prompt open with the reason.

pub mod state;
pub use state::{Prompt, PromptKind};

use super::app::{App, Overlay, Pending};
use super::format::{overlay_box, short, triple_text};
use super::line_edit::Edit;
use super::msg::{Effect, Msg};
use super::overlay::sensor_owner;
use super::track::Kind;
use crate::mission::{Celestial, GroundSite};
use boresight_core::scenario::DEFAULT_ELEVATION_MASK_DEG;
use ratatui::Frame;
use ratatui::crossterm::event::{KeyCode, KeyEvent};
use ratatui::layout::Rect;
use ratatui::style::{Color, Stylize};
use ratatui::text::{Line, Span};
use std::path::PathBuf;

/// An open prompt's keys: Enter submits, Esc cancels, the line editor's keys edit
/// ([`Edit::from_key`]).
pub fn keys(key: KeyEvent) -> Option<Msg> {
    match key.code {
        KeyCode::Enter => Some(Msg::Submit),
        KeyCode::Esc => Some(Msg::Escape),
        _ => Edit::from_key(key).map(Msg::EditLine),
    }
}

/// The columns the prompt's text gets in its dialog (the box's width less its borders and the
/// `> ` before the text).
const TEXT_COLUMNS: usize = PROMPT_WIDTH as usize - 2 - 2;

/// The prompt dialog's width \[columns\].
const PROMPT_WIDTH: u16 = 84;

/// Draws `prompt` as a dialog over `area`: what it asks, the text, the refusal, the keys.
pub fn draw(app: &App, prompt: &Prompt, frame: &mut Frame, area: Rect) {
    let (title, hint) = prompt_text(app, &prompt.kind);
    let (before, under, after) = prompt.line.visible(TEXT_COLUMNS);
    // A selected (prefilled) value shows reversed: typing replaces it.
    let text = |t: String| {
        if prompt.line.is_selected() {
            Span::raw(t).reversed()
        } else {
            Span::raw(t).bold()
        }
    };
    let at_end = prompt.line.cursor() == prompt.text().chars().count();
    let cursor = if at_end {
        Span::raw("█")
    } else {
        Span::raw(under.to_string()).reversed()
    };
    let mut lines = vec![
        Line::from(hint).dim(),
        Line::from(vec![Span::raw("> "), text(before), cursor, text(after)]),
    ];
    if let Some(e) = &prompt.error {
        lines.push(Line::from(e.clone()).fg(Color::LightRed));
    }
    lines.push(
        Line::from(
            "Enter accept · Esc cancel · typing replaces the value · ←→ Home End ^U ^W edit",
        )
        .dim(),
    );
    overlay_box(frame, area, &title, lines, PROMPT_WIDTH, Color::Yellow);
}

fn prompt_text(app: &App, kind: &PromptKind) -> (String, String) {
    let name = app.selected_name();
    match kind {
        PromptKind::Coordinates => (
            format!(" Position of {name} "),
            "x, y, z in LVLH metres (+y radial out, +z orbit normal)".into(),
        ),
        PromptKind::Site => (
            format!(" Site of {name} "),
            "latitude, longitude (east +) in degrees, altitude in m; a 4th: the mask in degrees"
                .into(),
        ),
        PromptKind::Star => (
            format!(" Star {name} "),
            "right ascension and declination (−90 … 90) in degrees, ICRS".into(),
        ),
        PromptKind::Time => (
            " Preview time ".into(),
            format!(
                "seconds from the epoch, 0 … {}; or a2 / m2 / l2: pass 2's AOS, top, LOS",
                short(app.mission.sim.duration_s, 3)
            ),
        ),
        PromptKind::Rename => (format!(" Rename {name} "), "a new, unique name".into()),
        PromptKind::Gains => (
            " Attitude gains K_q ".into(),
            "kq1, kq2, kq3 in N·m, each > 0 (all satellites); equal gains satisfy eq 40".into(),
        ),
        PromptKind::Inertia => (
            format!(" Inertia of {name} "),
            "J1, J2, J3 principal moments in kg·m², each > 0".into(),
        ),
        PromptKind::SaveAs => (
            " Save mission as ".into(),
            "file name (RON); written whole or not at all".into(),
        ),
        PromptKind::Open => (" Open mission ".into(), "mission file (RON)".into()),
        PromptKind::Entry => (
            format!(" Times of {} ", app.entry_name()),
            format!(
                "from_s, to_s in seconds (0 … {} s), inside one of its target's windows",
                short(app.mission.sim.duration_s, 3)
            ),
        ),
        PromptKind::ExportDir => (
            " Export the PNG report ".into(),
            "directory for report.md, PNGs, CSVs, CCSDS files and summary.json (created if absent)"
                .into(),
        ),
        PromptKind::Sensor(field) => (
            format!(" {} ", sensor_owner(*field)),
            format!(
                "{} in {}{}: {}",
                field.what(),
                field.unit(),
                if field.count() == 3 {
                    ", three numbers"
                } else {
                    ""
                },
                field.path()
            ),
        ),
    }
}

impl App {
    pub(super) fn open_prompt(&mut self, kind: PromptKind) {
        // The target's coordinates are asked in its own kind's terms.
        let kind = match (kind, self.target_selected(), self.target_kind()) {
            (PromptKind::Coordinates, true, Kind::Ground) => PromptKind::Site,
            (PromptKind::Coordinates, true, Kind::Star) => PromptKind::Star,
            (kind, ..) => kind,
        };
        let t = self.target();
        let input = match &kind {
            PromptKind::Coordinates => {
                let p = self.selected_position();
                format!("{}, {}, {}", p[0], p[1], p[2])
            }
            PromptKind::Site => match t.ground {
                Some(g) => format!(
                    "{}, {}, {}, {}",
                    g.latitude_deg,
                    g.longitude_deg,
                    g.altitude_m,
                    t.mask_deg()
                ),
                None => return self.error("the target is not a ground site (K switches its kind)"),
            },
            PromptKind::Star => match t.celestial {
                Some(c) => format!("{}, {}", c.ra_deg, c.dec_deg),
                None => return self.error("the target is not a star (K switches its kind)"),
            },
            // To the millisecond, as the screen shows it.
            PromptKind::Time => short(self.preview_t_s, 3),
            PromptKind::Rename => self.selected_name(),
            PromptKind::Gains => triple_text(self.mission.control.kq),
            PromptKind::Inertia => match self.mission.satellites.get(self.selected) {
                Some(s) => triple_text(s.inertia_kg_m2),
                None => return self.error("the target has no inertia: select a satellite"),
            },
            PromptKind::SaveAs => self
                .path
                .as_ref()
                .map_or("mission.ron".to_string(), |p| p.display().to_string()),
            PromptKind::Open => self
                .path
                .as_ref()
                .map_or("missions/".to_string(), |p| p.display().to_string()),
            PromptKind::ExportDir => self.export_dir.display().to_string(),
            PromptKind::Entry => match self.entry_text() {
                Ok(text) => text,
                Err(e) => return self.error(e),
            },
            PromptKind::Sensor(field) => match &self.mission.sensors {
                Some(sensors) => field.text(sensors),
                None => return self.error("the mission has no sensors (E adds seed 2's)"),
            },
        };
        self.overlay = Overlay::Prompt(Prompt::new(kind, &input));
    }

    /// Handles a submitted prompt; `Err` keeps the prompt open with the reason.
    pub(super) fn submit(
        &mut self,
        kind: &PromptKind,
        text: &str,
    ) -> Result<Option<Effect>, String> {
        let text = text.trim();
        match kind {
            PromptKind::Coordinates => {
                let v = parse_numbers(text, "coordinates", 3..=3, "x, y, z")?;
                self.set_position([v[0], v[1], v[2]]).map(|()| None)
            }
            PromptKind::Site => {
                let v = parse_numbers(
                    text,
                    "site",
                    3..=4,
                    "latitude, longitude, altitude and optionally the elevation mask",
                )?;
                let t = self.target();
                let mask = match v.get(3) {
                    // The default is left unwritten unless the file wrote it.
                    Some(&m)
                        if t.elevation_mask_deg.is_some() || m != DEFAULT_ELEVATION_MASK_DEG =>
                    {
                        Some(m)
                    }
                    Some(_) => None,
                    None => t.elevation_mask_deg,
                };
                let target = crate::mission::Target {
                    ground: Some(GroundSite {
                        latitude_deg: v[0],
                        longitude_deg: v[1],
                        altitude_m: v[2],
                    }),
                    elevation_mask_deg: mask,
                    ..t.clone()
                };
                self.set_target(target).map(|()| None)
            }
            PromptKind::Star => {
                let v = parse_numbers(text, "star", 2..=2, "right ascension and declination")?;
                let target = crate::mission::Target {
                    celestial: Some(Celestial {
                        ra_deg: v[0],
                        dec_deg: v[1],
                    }),
                    ..self.target().clone()
                };
                self.set_target(target).map(|()| None)
            }
            PromptKind::Time => {
                let t = self.parse_time(text)?;
                self.set_time(t);
                Ok(None)
            }
            PromptKind::Rename => {
                if text.is_empty() {
                    return Err("a name cannot be empty".into());
                }
                let i = self.selected;
                if self
                    .mission
                    .satellites
                    .iter()
                    .enumerate()
                    .any(|(k, s)| k != i && s.name == text)
                {
                    return Err(format!("another satellite is already named \"{text}\""));
                }
                let what = format!("renamed {} to {text}", self.selected_name());
                let target = self.target_index();
                self.checked_edit(&what, |m| match m.satellites.get_mut(i) {
                    Some(s) => s.name = text.to_string(),
                    None => rename_target(m, target, text),
                })
                .map(|()| None)
            }
            PromptKind::Gains => {
                let v = parse_numbers(text, "control.kq", 3..=3, "kq1, kq2, kq3")?;
                let kq = [v[0], v[1], v[2]];
                let what = format!("K_q = ({}) N·m for every satellite", triple_text(kq));
                self.checked_edit(&what, |m| m.control.kq = kq)
                    .map(|()| None)
            }
            PromptKind::Inertia => {
                let v = parse_numbers(text, "inertia_kg_m2", 3..=3, "J1, J2, J3")?;
                let j = [v[0], v[1], v[2]];
                let i = self.selected;
                let what = format!(
                    "inertia of {} = ({}) kg·m²",
                    self.selected_name(),
                    triple_text(j)
                );
                self.checked_edit(&what, |m| m.satellites[i].inertia_kg_m2 = j)
                    .map(|()| None)
            }
            PromptKind::SaveAs => {
                if text.is_empty() {
                    return Err("type a file name".into());
                }
                self.save_effect(PathBuf::from(text), false).map(Some)
            }
            PromptKind::Open => {
                if text.is_empty() {
                    return Err("type a file name".into());
                }
                Ok(self.guard(Pending::Open(PathBuf::from(text))))
            }
            PromptKind::Sensor(field) => {
                let n = field.count();
                let what = if n == 3 { "x, y, z" } else { "value" };
                let v = parse_numbers(text, &field.path(), n..=n, what)?;
                self.set_sensor(*field, &v)?;
                self.overlay = Overlay::Sensors;
                Ok(None)
            }
            PromptKind::ExportDir => {
                if text.is_empty() {
                    return Err("type a directory".into());
                }
                Ok(Some(self.export_into(PathBuf::from(text), false)))
            }
            PromptKind::Entry => {
                let v = parse_numbers(text, "timeline entry", 2..=2, "from_s, to_s")?;
                self.set_entry_times(v[0], v[1]).map(|()| None)
            }
        }
    }
}

/// Renames `mission`'s target `i` (its first if there is no such target) to `name`, and the
/// entries of a `Manual` timeline that name it.
fn rename_target(mission: &mut crate::mission::Mission, i: usize, name: &str) {
    let old = mission.targets().get(i).map(|t| t.name.clone());
    match mission.targets_mut().get_mut(i) {
        Some(t) => t.name = name.to_string(),
        None => mission.target_mut().name = name.to_string(),
    }
    if let (Some(old), Some(crate::mission::Timeline::Manual(list))) = (old, &mut mission.timeline)
    {
        for e in list.iter_mut().filter(|e| e.target == old) {
            e.target = name.to_string();
        }
    }
}

/// Numbers separated by commas or spaces, as many as `count` allows, each finite: the first
/// token that is not a number is named first, then the count (the same words for every
/// prompt); ranges are the check's ([`App::checked_edit`]).
fn parse_numbers(
    text: &str,
    field: &str,
    count: std::ops::RangeInclusive<usize>,
    what: &str,
) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = text
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|p| !p.is_empty())
        .collect();
    let values = parts
        .iter()
        .map(|p| match p.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(format!("{field}: \"{p}\" is not a finite number")),
            Err(_) => Err(format!("{field}: \"{p}\" is not a number")),
        })
        .collect::<Result<Vec<f64>, String>>()?;
    if !count.contains(&values.len()) {
        let expected = if count.start() == count.end() {
            format!("{}", count.start())
        } else {
            format!("{} or {}", count.start(), count.end())
        };
        return Err(format!(
            "{field}: expected {expected} numbers ({what}) separated by commas, got {}",
            values.len()
        ));
    }
    Ok(values)
}
