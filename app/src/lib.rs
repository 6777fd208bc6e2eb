//! The `boresight` application: mission files in, reports out. A thin shell over
//! `boresight-core`; the binary's entry point is `main.rs`.
//!
//! * [`mission`]: the RON mission schema, validation with file:line:column errors.
//! * [`plan_output`]: the `boresight plan` table and JSON object.
//! * [`report`]: the `boresight --batch` report: the CSV time series (one column table), the
//!   typed summary.json, monte_carlo.csv, report.md, and [`report::render`], every output file
//!   in memory; [`batch`]: the entry points the command line and the workbench call it by.
//! * [`plots`]: the PNG plots (plotters, fonts embedded).
//! * [`progress`]: the progress bar and Ctrl-C; [`monte_carlo`]: ensembles and their bands.
//! * [`tui`]: the interactive workbench (`boresight [MISSION]`).
//! * [`cli`]: the command line and its exit codes.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod batch;
pub mod cli;
pub mod mission;
pub mod monte_carlo;
pub mod plan_output;
pub mod plots;
pub mod progress;
pub mod report;
pub mod tui;
