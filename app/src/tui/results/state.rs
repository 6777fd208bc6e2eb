//! The results screen's state: the last run and the table's order and scroll position.
//!
//! **Units.** As the run's. **Limits.** One run is kept.

use super::data::Results;
use super::table::ResultsTable;

/// The results screen's state.
#[derive(Debug, Default)]
pub struct ResultsView {
    /// The last run.
    pub last: Option<Results>,
    /// The results table's order and scroll position (a run starts at the top; a mission
    /// opened, in the default order).
    pub table: ResultsTable,
}
