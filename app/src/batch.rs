//! `boresight --batch`: the names the command line and the workbench call a batch report by.
//! The report itself (its files, their columns, units and limits) lives in [`crate::report`];
//! this module only re-exports the entry points, so its callers keep their paths.

pub use crate::report::{RunResult, report, scenario_csv_names, write_atomic, write_report};
