//! The overlays' state: the sensors list's cursor.
//!
//! **Units.** None. **Limits.** Data only.

/// The sensors list's state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SensorsList {
    /// The field under the cursor, an index into [`crate::tui::sensor_fields::fields`]; kept while the list
    /// is closed.
    pub cursor: usize,
}
