//! The typed messages that change the workbench ([`Msg`]: from a key, or from the runtime) and
//! the work with side effects that [`super::update`] asks the runtime for ([`Effect`]).
//!
//! **Units** as the mission file's (positions in LVLH metres, times in seconds). **Limits.**
//! Data only: what a message does is [`super::update`]'s and the components' business.

use super::results::data::Results;
use super::results::table::Scroll;
use crate::mission::Mission;
use std::path::PathBuf;

/// Work with side effects for the runtime, answered by a message.
#[derive(Clone, Debug, PartialEq)]
pub enum Effect {
    /// Start the closed-loop run of this mission in the background.
    Run {
        /// The mission as edited.
        mission: Box<Mission>,
        /// How reports name the mission file.
        label: String,
    },
    /// Ask the running simulation to stop.
    CancelRun,
    /// Write `mission` to `path` atomically, keeping the text (comments, layout, fields left
    /// to their defaults) of the file there, or else of `origin`, wherever nothing changed;
    /// `replace` allows replacing a file other than the one opened.
    Save {
        /// Destination.
        path: PathBuf,
        /// The mission to write.
        mission: Box<Mission>,
        /// The file the mission came from (`None`: the built-in mission), whose text is kept
        /// when `path` holds no mission yet.
        origin: Option<PathBuf>,
        /// Whether an existing file there may be replaced without asking.
        replace: bool,
    },
    /// Load this mission file.
    Open(PathBuf),
    /// Write the PNG report of the last run into `dir`; unless `anyway`, first make sure the
    /// folder holds no other mission's report.
    Export {
        /// The folder.
        dir: PathBuf,
        /// Write even into a folder that holds another mission's report.
        anyway: bool,
    },
    /// Read the unsaved edits kept in this recovery file.
    ReadRecovery(PathBuf),
    /// Delete this recovery file.
    DeleteRecovery(PathBuf),
}

/// A typed message: from a key, or from the runtime.
#[derive(Debug)]
pub enum Msg {
    /// Quit (asks first with unsaved changes).
    Quit,
    /// Open or close the key list.
    ToggleHelp,
    /// Close whatever is open, or cancel the run, or leave the results.
    Escape,
    /// Next panel.
    FocusNext,
    /// Previous panel.
    FocusPrev,
    /// Select the next satellite (then the target).
    SelectNext,
    /// Select the previous one.
    SelectPrev,
    /// Select the target.
    SelectTarget,
    /// Move the selection by `sign` steps along LVLH axis `axis` (0, 1, 2).
    Nudge {
        /// 0 = x, 1 = y, 2 = z.
        axis: usize,
        /// +1 or −1.
        sign: f64,
    },
    /// Move the selection by `sign` steps along the projection's axis: 0 across, 1 up, 2 depth.
    NudgeView {
        /// 0 = across, 1 = up, 2 = depth (out of the screen).
        view_axis: usize,
        /// +1 or −1.
        sign: f64,
    },
    /// Larger nudge step.
    StepUp,
    /// Smaller nudge step.
    StepDown,
    /// Next projection.
    NextProjection,
    /// Zoom the geometry view on the formation, or take in the target too.
    ToggleFit,
    /// Prompt for the selection's coordinates (a site's or a star's for such a target).
    EditCoordinates,
    /// Switch the selected target's kind: LVLH point → ground site → star.
    NextTargetKind,
    /// Move the preview time by `sign` steps (the output interval; ten of them if `large`).
    StepTime {
        /// +1 or −1.
        sign: f64,
        /// Ten steps at once.
        large: bool,
    },
    /// Prompt for the preview time.
    EditTime,
    /// Prompt for the selected satellite's name.
    Rename,
    /// Prompt for K_q.
    EditGains,
    /// Prompt for the selected satellite's inertia.
    EditInertia,
    /// Switch sensing between `Ideal` and `Estimated` (adding seed 2's sensors and the default
    /// estimator to a mission without sensors).
    ToggleSensing,
    /// Open the list of the sensors' fields.
    EditSensors,
    /// Move the sensors list's cursor a field down (`true`) or up.
    SensorCursor {
        /// Down the list.
        down: bool,
    },
    /// Prompt for the field under the sensors list's cursor.
    EditSensorField,
    /// Add a satellite (a copy of the selected one, placed on the formation's circle).
    AddSatellite,
    /// Delete the selected satellite.
    DeleteSatellite,
    /// Undo the last edit.
    Undo,
    /// Redo the last undone edit.
    Redo,
    /// Run the closed-loop simulation.
    Run,
    /// Switch between the editor and the results.
    ToggleResults,
    /// Move through the results table's rows.
    ScrollResults(Scroll),
    /// Scroll the command panel by this many pages (+ down).
    ScrollCommand(i32),
    /// Sort the results table by the next figure (worst first), or back to mission order.
    NextSort,
    /// Prompt for the export directory, then export.
    Export,
    /// Save to the opened file (or ask for a name).
    Save,
    /// Save to a name asked for.
    SaveAs,
    /// Prompt for a mission file to open.
    Open,
    /// Move the timeline panel's cursor to the next target row (`true`) or the previous one.
    TimelineRow {
        /// Down the list.
        down: bool,
    },
    /// Select the timeline's next entry (`true`) or the previous one.
    TimelineEntry {
        /// The next one.
        next: bool,
    },
    /// Add an entry for the target row under the timeline's cursor at the preview time: the
    /// window containing it, cut to the gap between the entries around it less the slews.
    AddEntry,
    /// Prompt for the selected entry's start and end.
    EditEntry,
    /// Move the selected entry earlier (−1) or later (+1) by ten output intervals.
    MoveEntry {
        /// +1 or −1.
        sign: f64,
    },
    /// Delete the selected entry.
    DeleteEntry,
    /// Replace the timeline by the entries `Auto` chooses, written out as a `Manual` list.
    AutoTimeline,
    /// An editing key in a prompt (a character typed, a deletion, a cursor move).
    EditLine(super::line_edit::Edit),
    /// Submit the prompt.
    Submit,
    /// Answer to a dialog: save first (unsaved changes) or yes (overwrite).
    Confirm,
    /// Answer to the unsaved-changes dialog: go on without saving.
    Discard,
    /// The runtime found a file where a save would go.
    AskOverwrite(PathBuf),
    /// The file was saved.
    Saved(Result<PathBuf, String>),
    /// A mission file was read.
    Opened(Result<(Box<Mission>, PathBuf), String>),
    /// The simulation reached `t_s`.
    RunProgress {
        /// Simulated time \[s\].
        t_s: f64,
    },
    /// The simulation ended (or could not start).
    RunFinished(Result<Box<Results>, String>),
    /// The export's folder holds the report of another mission (its name and file), so the
    /// export waits for an answer; `fresh` is a folder beside it that does not exist yet.
    ExportOccupied {
        /// The folder asked for.
        dir: PathBuf,
        /// The other mission's name and file, as its summary.json gives them.
        other: (String, String),
        /// A new folder to write into instead.
        fresh: PathBuf,
    },
    /// Answer to the export dialog: write into the fresh folder instead.
    ExportFresh,
    /// A recovery file with unsaved edits of the mission just opened was found.
    RecoveryFound(PathBuf),
    /// Answer to the recovery dialog: restore the edits.
    RestoreRecovery,
    /// Answer to the recovery dialog: delete the file.
    DeleteRecovery,
    /// The recovery file was read: its mission, or why not.
    Recovered(Result<(Box<Mission>, PathBuf), String>),
    /// The recovery file was deleted (or why not).
    RecoveryDeleted(Result<PathBuf, String>),
    /// The report was written: the directory and the number of files.
    Exported(Result<(PathBuf, usize), String>),
}
