//! The results screen's state: the last run and the table's order and scroll position.
//!
//! **Units.** As the run's. **Limits.** One run is kept.

use super::data::Results;
use super::table::ResultsTable;
use crate::mission::Mission;

/// The results screen's state.
#[derive(Debug, Default)]
pub struct ResultsView {
    /// The last run.
    pub last: Option<Results>,
    /// The results table's order and scroll position (a run starts at the top; a mission
    /// opened, in the default order).
    pub table: ResultsTable,
    /// The mission as edited when the run in progress started.
    pub starting: Option<Mission>,
    /// The mission as edited when the last run started: the results are stale once the
    /// mission being edited differs from it.
    pub ran: Option<Mission>,
}

impl ResultsView {
    /// Whether the last run is of a mission other than `mission` (edited since).
    pub fn is_stale(&self, mission: &Mission) -> bool {
        self.last.is_some() && self.ran.as_ref().is_some_and(|m| m != mission)
    }
}
