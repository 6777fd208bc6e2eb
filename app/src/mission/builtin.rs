//! The mission built into the binary: the worked example of patent KR 10-0865904, the text of
//! `missions/kr0865904.ron`, opened by the workbench and flown by `--batch` when no mission is
//! given.

/// The text of the built-in mission.
pub const TEXT: &str = include_str!("../../../missions/kr0865904.ron");

/// How the built-in mission is named in messages and reports.
pub const LABEL: &str = "(built-in) missions/kr0865904.ron";
