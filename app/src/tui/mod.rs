//! The interactive workbench: `boresight [MISSION]`.
//!
//! **Architecture** (an Elm-style loop). Input becomes a typed [`Msg`] ([`key_message`]); the
//! one function [`update`] changes the [`App`] state and may ask for an [`Effect`]; the
//! [`Runtime`] carries effects out (atomic file writes, loading, the simulation and the export
//! on their own threads) and answers with messages; [`draw`] only reads the state. The
//! loop [`run_loop`] is generic over the ratatui [`Backend`](ratatui::backend::Backend) and the [`Input`] source, so tests
//! drive the real app on a `TestBackend` with scripted keys.
//!
//! **Components.** Each part of the screen is one module that owns its state (a field of
//! [`App`], defined in the component's own `state` child so that [`app`] depends on the state
//! and not on the drawing), the keys that matter while it is focused or open (a function from
//! a key to an `Option<Msg>`) and its drawing: [`table`], [`command`] (with the budget preview
//! and its scroll), [`geometry`], [`passes`], [`timeline`] (a mission's targets, their windows
//! and the pointing timeline's entries), [`results`], [`prompt`] (with the line editor
//! [`line_edit`]), [`overlay`] (the sensors list and the dialogs) and [`help`] (the key list and
//! the key line). [`layout`] places them ([`draw`]), [`keys`] routes a key to the one that takes
//! it, [`update`] applies the messages; the mission's edits are [`edit`]'s (every prompt's edit
//! goes through the mission check inside its prompt), the plan at the preview time
//! [`preview`]'s, the shared drawing helpers [`format`]'s, the runtime and the event loop
//! [`runtime`]'s.
//!
//! **Frames and units** are the mission file's: LVLH metres (+y radial out, +z orbit normal,
//! +x = y × z), quaternions Shuster scalar-last LVLH → body with `q4 ≥ 0`, angles in degrees
//! on screen.
//!
//! **What it computes.** Every edit, and every step of the preview time, re-plans the formation
//! for the target where it is at that time ([`boresight_core::planner::plan_any_towards`], as
//! `Mission::plan_at`; patent claims 1–4, eq 7–34 as corrected in DESIGN.md §2) and checks
//! eq 40 for each satellite; the target's motion, a ground site's passes and the target's path
//! are computed again only when the orbit, the target or the duration change ([`track`]). The
//! command panel adds the slew time at the torque limit
//! ([`boresight_core::control::slew_time_at_torque_limit`]). `r` runs the closed-loop
//! simulation of [`boresight_core::sim`]; `e` writes the `--batch` report. `E` switches what the
//! attitude law flies on (`sensing`, Ideal or Estimated, adding seed 2's sensors when there are
//! none) and `m` lists the sensors' fields to edit ([`sensor_fields`]); like every other edit,
//! a value is applied only if `Mission::check` accepts it.
//!
//! **Terminal.** `ratatui::try_init` enters raw mode and the alternate screen and installs a
//! panic hook that restores the terminal; every exit path calls `ratatui::restore`. SIGTERM,
//! SIGHUP and a terminal that hangs up end the loop like `q` without the question: the
//! terminal is restored, unsaved edits are written to [`recovery_path`], and the exit code is
//! 128 + the signal (129 for a hang-up). A terminal that fails otherwise keeps them there too.
//!
//! **Saving** keeps the file's text (comments, layout, fields left to their defaults) wherever
//! nothing changed ([`crate::mission::to_ron_preserving`]); a mission that fails its check or
//! cannot be planned where the run starts is not saved. The first save over an existing file
//! keeps its previous content as `FILE.bak`.
//!
//! **Limits.** A terminal of at least [`layout::MIN_WIDTH`] × [`layout::MIN_HEIGHT`] cells; a
//! smaller one shows a message instead of the screens.

pub mod app;
pub mod command;
pub mod edit;
pub mod format;
pub mod geometry;
pub mod help;
pub mod keys;
pub mod layout;
pub mod line_edit;
pub mod msg;
pub mod overlay;
pub mod passes;
pub mod preview;
pub mod prompt;
pub mod results;
pub mod runtime;
pub mod sensor_fields;
pub mod table;
pub mod timeline;
pub mod track;
pub mod update;
pub mod worker;

#[cfg(test)]
mod tests;

pub use app::{App, Focus, Level, Overlay, Pending, RunStatus, Screen};
pub use keys::key_message;
pub use layout::draw;
pub use msg::{Effect, Msg};
pub use runtime::{Input, Runtime, Scripted, TerminalInput, recovery_path, run, run_loop};
pub use update::update;
