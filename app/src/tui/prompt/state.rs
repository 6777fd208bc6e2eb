//! An open prompt's state: what it asks for ([`PromptKind`]), its line of text and why its
//! last submission was refused ([`Prompt`]).
//!
//! **Units.** As each kind says. **Limits.** One line of text.

use crate::tui::line_edit::{Edit, LineEdit};
use crate::tui::sensor_fields::SensorField;

/// What a text prompt asks for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PromptKind {
    /// The selection's position `x, y, z` \[m\] (a satellite, or a target fixed in LVLH).
    Coordinates,
    /// A ground target's `latitude, longitude, altitude[, elevation mask]` \[deg, deg, m,
    /// deg\].
    Site,
    /// A star target's `right ascension, declination` \[deg\].
    Star,
    /// The preview time \[s\] (or a pass's AOS, maximum or LOS: `a2`, `m2`, `l2`).
    Time,
    /// The selected satellite's new name.
    Rename,
    /// The attitude gains K_q `kq1, kq2, kq3` \[N·m\] (mission-wide).
    Gains,
    /// The selected satellite's principal inertia `J1, J2, J3` \[kg·m²\].
    Inertia,
    /// A file name to save to.
    SaveAs,
    /// A mission file to open.
    Open,
    /// The directory the PNG report is exported to.
    ExportDir,
    /// The selected timeline entry's `from_s, to_s` \[s\].
    Entry,
    /// One of the sensors' fields (one number, or three for a misalignment), in the file's
    /// unit.
    Sensor(SensorField),
}

/// An open text prompt: what it asks for, its line of text ([`LineEdit`]: a prefilled value
/// starts selected, so the first key typed replaces it) and why the last submission was
/// refused.
#[derive(Clone, Debug, PartialEq)]
pub struct Prompt {
    /// What it asks for.
    pub kind: PromptKind,
    /// The text and its cursor.
    pub line: LineEdit,
    /// Why the last submission was refused, if it was.
    pub error: Option<String>,
}

impl Prompt {
    /// A prompt for `kind` that starts with `input`, selected.
    pub fn new(kind: PromptKind, input: &str) -> Prompt {
        Prompt {
            kind,
            line: LineEdit::filled(input),
            error: None,
        }
    }

    /// The text typed so far.
    pub fn text(&self) -> String {
        self.line.text()
    }

    /// Applies an editing key; a new edit clears the refusal.
    pub fn edit(&mut self, edit: Edit) {
        self.line.apply(edit);
        self.error = None;
    }
}
