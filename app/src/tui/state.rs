//! The workbench's state, the typed messages that change it and the one function that does.
//!
//! Keys become a [`Msg`] in [`key_message`] (which depends on what is open: a prompt takes
//! text, a dialog takes its answer). [`update`] applies a message and may return an [`Effect`],
//! work with side effects (file I/O, threads) that the runtime in [`super`] carries out and
//! answers with another message. Drawing ([`super::view`]) only reads [`App`], except that it
//! records the results table's size in [`ResultsTable`]'s cells (what a page is depends on the
//! terminal).
//!
//! **Units.** Positions are LVLH metres (+y radial out, +z orbit normal, +x = y × z); the nudge
//! step is in metres; gains as in the mission file (K_q in N·m, inertia in kg·m²); a site's
//! latitude, longitude and mask and a star's RA and Dec in degrees; the preview time in seconds
//! from the epoch, within `[0, sim.duration_s]` (it is not part of the mission).

use super::sensor_fields::{self, SensorField};
use super::track::{self, Kind, Remembered, Track};
use crate::mission::{Celestial, Estimator, GroundSite, Mission, Satellite, Sensing};
pub use crate::plots::Projection;
use boresight_core::budget::{self, SatelliteBudget};
use boresight_core::control;
use boresight_core::planner::{self, Aim, Plan};
use boresight_core::scenario::{DEFAULT_ELEVATION_MASK_DEG, Scenario, ScenarioError};
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use std::cell::Cell;
use std::path::PathBuf;
use std::sync::Arc;

/// The nudge steps offered by `[` and `]` \[m\].
pub const STEPS_M: [f64; 7] = [0.001, 0.01, 0.1, 1.0, 10.0, 100.0, 1000.0];

/// The step a session starts with (index into [`STEPS_M`]): 1 m.
pub const DEFAULT_STEP: usize = 3;

/// Beyond this many formation radii from the centroid the geometry view starts zoomed on the
/// formation.
pub const FAR_TARGET: f64 = 20.0;

/// How many edits undo remembers.
pub const UNDO_DEPTH: usize = 500;

/// The preview time's step when the mission's output interval is not usable \[s\].
pub const DEFAULT_TIME_STEP_S: f64 = 10.0;

/// How many small steps `<` and `>` take at once.
pub const LARGE_TIME_STEPS: f64 = 10.0;

/// The panel that arrows and `hjkl` act on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Focus {
    /// The satellite table: arrows select.
    Table,
    /// The geometry view: arrows nudge the selection in the projection's plane.
    Geometry,
    /// The command panel: arrows select.
    Command,
}

impl Focus {
    fn next(self) -> Focus {
        match self {
            Focus::Table => Focus::Geometry,
            Focus::Geometry => Focus::Command,
            Focus::Command => Focus::Table,
        }
    }
    fn prev(self) -> Focus {
        self.next().next()
    }
}

/// The main screens.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Screen {
    /// Satellites, geometry and commands.
    Editor,
    /// The last run's charts and figures.
    Results,
}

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
    /// One of the sensors' fields (one number, or three for a misalignment), in the file's
    /// unit.
    Sensor(SensorField),
}

/// An open text prompt.
#[derive(Clone, Debug, PartialEq)]
pub struct Prompt {
    /// What it asks for.
    pub kind: PromptKind,
    /// The text typed so far (it starts with the current value).
    pub input: String,
    /// Why the last submission was refused, if it was.
    pub error: Option<String>,
}

/// Something held back until the user answers about unsaved changes.
#[derive(Clone, Debug, PartialEq)]
pub enum Pending {
    /// Quit the workbench.
    Quit,
    /// Open this mission file.
    Open(PathBuf),
}

/// What is drawn over the screen and takes the keys.
#[derive(Clone, Debug, PartialEq)]
pub enum Overlay {
    /// Nothing: the screen has the keys.
    None,
    /// The key list.
    Help,
    /// The sensors' fields, one of them under the cursor ([`App::sensor_cursor`]).
    Sensors,
    /// A text prompt.
    Prompt(Prompt),
    /// "Unsaved changes: save, discard or cancel?" before `Pending`.
    Unsaved(Pending),
    /// "Replace this existing file?" before saving to it.
    Overwrite(PathBuf),
}

/// How a status message is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Something done.
    Info,
    /// Something refused or failed.
    Error,
}

/// The background simulation, as the UI sees it.
#[derive(Clone, Debug, PartialEq)]
pub enum RunStatus {
    /// Nothing running.
    Idle,
    /// A run in progress.
    Running {
        /// Simulated time reached \[s\].
        t_s: f64,
        /// The run's duration \[s\].
        duration_s: f64,
        /// Whether Esc was pressed and the worker has not stopped yet.
        cancelling: bool,
    },
}

/// One line of the results table.
#[derive(Clone, Debug, PartialEq)]
pub struct ResultRow {
    /// Satellite name.
    pub name: String,
    /// Pointing error at the last tick \[arcsec\].
    pub final_pointing_arcsec: f64,
    /// Position error at the last tick \[m\].
    pub final_position_m: f64,
    /// Settle time \[s\], `None` if it never settled.
    pub settle_s: Option<f64>,
    /// Δv spent [m/s].
    pub delta_v_m_s: f64,
    /// RMS of the attitude-estimation error's norm over the window \[arcsec\], with sensors.
    pub estimation_rms_arcsec: Option<f64>,
    /// The largest wheel momentum as a fraction of the wheels' limit, and the momentum dumps
    /// (`None` without unloading), when the wheels hold the attitude.
    pub wheels: Option<(f64, Option<u64>)>,
}

/// A finished (or cancelled) run, ready to draw and to export.
#[derive(Debug)]
pub struct Results {
    /// The scenario that ran.
    pub scenario: Arc<Scenario>,
    /// Steps it took (a cancelled run's export simulates as many again).
    pub steps: u64,
    /// How reports name the mission file.
    pub label: String,
    /// Whether the run reached its end (false after Esc).
    pub complete: bool,
    /// Simulated time reached \[s\].
    pub simulated_s: f64,
    /// Wall-clock time of the simulation \[s\].
    pub wall_s: f64,
    /// Pointing error per satellite as `(t [s], log10 arcsec)`, thinned for the chart.
    pub pointing: Vec<Vec<(f64, f64)>>,
    /// Norm of the attitude-estimation error per satellite as `(t, log10 arcsec)`; `None`
    /// under ideal sensing.
    pub estimation: Option<Vec<Vec<(f64, f64)>>>,
    /// The summary figures.
    pub rows: Vec<ResultRow>,
}

/// What the results table is sorted by; every order but the mission's puts the worst first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SortKey {
    /// The mission file's order.
    Mission,
    /// Final pointing error, largest first.
    Pointing,
    /// Final position error, largest first.
    Position,
    /// Δv spent, largest first.
    DeltaV,
    /// Settle time, longest first; a satellite that never settled comes before all of them.
    Settle,
}

impl SortKey {
    /// The next sort `w` chooses: mission order, then pointing, position, Δv, settle time.
    pub fn next(self) -> SortKey {
        match self {
            SortKey::Mission => SortKey::Pointing,
            SortKey::Pointing => SortKey::Position,
            SortKey::Position => SortKey::DeltaV,
            SortKey::DeltaV => SortKey::Settle,
            SortKey::Settle => SortKey::Mission,
        }
    }

    /// How the table's title names the order (short: the narrowest table is 36 columns).
    pub fn title(self) -> &'static str {
        match self {
            SortKey::Mission => "mission order",
            SortKey::Pointing => "worst pointing error first",
            SortKey::Position => "worst position error first",
            SortKey::DeltaV => "largest Δv first",
            SortKey::Settle => "slowest to settle first",
        }
    }

    /// How the status line names the order when `w` chooses it.
    pub fn description(self) -> &'static str {
        match self {
            SortKey::Mission => "in mission order",
            SortKey::Pointing => "worst final pointing error first",
            SortKey::Position => "worst final position error first",
            SortKey::DeltaV => "largest Δv first",
            SortKey::Settle => "slowest to settle first, those that never settled on top",
        }
    }

    /// The indices of `rows` in this order. The sort is stable (equal figures keep the
    /// mission's order), and a figure that is not a number counts as the worst.
    pub fn order(self, rows: &[ResultRow]) -> Vec<usize> {
        let mut order: Vec<usize> = (0..rows.len()).collect();
        let badness = |row: &ResultRow| -> f64 {
            let v = match self {
                SortKey::Mission => return 0.0,
                SortKey::Pointing => row.final_pointing_arcsec,
                SortKey::Position => row.final_position_m,
                SortKey::DeltaV => row.delta_v_m_s,
                SortKey::Settle => row.settle_s.unwrap_or(f64::INFINITY),
            };
            if v.is_nan() { f64::INFINITY } else { v }
        };
        if self != SortKey::Mission {
            order.sort_by(|&a, &b| badness(&rows[b]).total_cmp(&badness(&rows[a])));
        }
        order
    }
}

/// A move through the results table's rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scroll {
    /// One row up.
    Up,
    /// One row down.
    Down,
    /// A page up.
    PageUp,
    /// A page down.
    PageDown,
    /// The first row.
    First,
    /// The last row.
    Last,
}

/// The results table's order and scroll position. Rows are counted in the sorted order.
#[derive(Debug)]
pub struct ResultsTable {
    /// The order chosen with `w`; `None` until then: mission order while every row fits,
    /// worst final pointing error first when they do not ([`ResultsTable::sort_when`]).
    pub sort: Option<SortKey>,
    /// The highlighted row; `None` until a row key is pressed (nothing is highlighted).
    pub selected: Option<usize>,
    /// The first row shown.
    pub offset: usize,
    /// Rows the table showed at the last draw, a page for PgUp and PgDn; the one figure drawing
    /// writes back (it depends on the terminal's size), 0 before the first draw.
    pub page: Cell<usize>,
    /// Whether every row fitted (under the header, without the sort and position lines) at
    /// the last draw; true before the first.
    pub fits: Cell<bool>,
}

impl Default for ResultsTable {
    fn default() -> Self {
        ResultsTable {
            sort: None,
            selected: None,
            offset: 0,
            page: Cell::new(0),
            fits: Cell::new(true),
        }
    }
}

impl ResultsTable {
    /// The order in force, given whether every row fits.
    pub fn sort_when(&self, fits: bool) -> SortKey {
        self.sort.unwrap_or(if fits {
            SortKey::Mission
        } else {
            SortKey::Pointing
        })
    }

    /// Applies `scroll` to a table of `n` rows with `page` rows shown: the selection moves
    /// (from the top row shown when there is none), a page moves the view with it, and the
    /// view follows the selection.
    fn scroll(&mut self, scroll: Scroll, n: usize, page: usize) {
        if n == 0 {
            return;
        }
        let page = page.max(1);
        let last = n - 1;
        let max_offset = n.saturating_sub(page);
        let offset = self.offset.min(max_offset);
        let current = self.selected.map(|s| s.min(last));
        let (selected, offset) = match (scroll, current) {
            // The first row key shows the highlight where the eye is: the top row shown.
            (Scroll::Up | Scroll::Down, None) => (offset, offset),
            (Scroll::Up, Some(s)) => (s.saturating_sub(1), offset),
            (Scroll::Down, Some(s)) => ((s + 1).min(last), offset),
            (Scroll::PageUp, s) => (
                s.unwrap_or(offset).saturating_sub(page),
                offset.saturating_sub(page),
            ),
            (Scroll::PageDown, s) => (
                (s.unwrap_or(offset) + page).min(last),
                (offset + page).min(max_offset),
            ),
            (Scroll::First, _) => (0, 0),
            (Scroll::Last, _) => (last, max_offset),
        };
        self.selected = Some(selected);
        self.offset = if selected < offset {
            selected
        } else if selected >= offset + page {
            selected + 1 - page
        } else {
            offset
        };
    }
}

/// Above this many filter epochs (about 14 h at the default 0.5 s gyro) the workbench does
/// not predict the budget after each edit (`boresight plan` does).
pub const BUDGET_MAX_EPOCHS: u64 = 100_000;

/// The selected satellite's pointing budget ([`boresight_core::budget`]) for the mission being
/// edited, recomputed after an edit or a change of the selection.
#[derive(Clone, Debug, Default)]
pub struct BudgetPreview {
    key: Option<(usize, Mission)>,
    /// The budget; `None` for the target, a mission without sensors or one too long to predict
    /// at every edit; `Err` why it cannot be computed.
    pub value: Option<Result<SatelliteBudget, String>>,
}

impl BudgetPreview {
    /// Recomputes the budget if the mission or the selection changed.
    pub fn refresh(&mut self, mission: &Mission, selected: usize) {
        if self
            .key
            .as_ref()
            .is_some_and(|(i, m)| *i == selected && m == mission)
        {
            return;
        }
        let epochs = mission
            .sensors
            .as_ref()
            .map(|s| mission.sim.duration_s / s.gyro.dt_s)
            .unwrap_or(f64::INFINITY);
        self.value = (selected < mission.satellites.len() && epochs <= BUDGET_MAX_EPOCHS as f64)
            .then(|| {
                let sc = Scenario::new(mission.clone()).map_err(|e| e.to_string())?;
                budget::satellite(&sc, selected).ok_or_else(|| "no sensors".to_string())
            });
        self.key = Some((selected, mission.clone()));
    }
}

/// The planner's answer for the mission being edited at the preview time, recomputed after
/// every change and every step of the time.
#[derive(Clone, Debug)]
pub struct Preview {
    /// The plan for the target where it is at the preview time (`Mission::plan_at`), or why
    /// there is none (inline error).
    pub plan: Result<Plan, String>,
    /// The target at the preview time, if the orbit and the target are usable.
    pub aim: Option<Aim>,
    /// A ground site's elevation of the chief at the preview time \[rad\].
    pub elevation_rad: Option<f64>,
    /// The range from a site (or an LVLH point) to the chief at the preview time \[m\].
    pub range_m: Option<f64>,
    /// Field problems that would stop a run (for example an invalid inertia).
    pub problem: Option<String>,
    /// Warnings: eq 40 failing for the gains and a satellite's inertia.
    pub warnings: Vec<String>,
}

impl Preview {
    /// Plans `mission` for its target at `t_s` on `track` (the target's motion, built for the
    /// mission's orbit and target) and checks its gains; never fails.
    pub fn of(mission: &Mission, track: &Track, t_s: f64) -> Preview {
        let motion = track.motion.as_ref();
        let aim = motion.map(|m| m.aim(t_s));
        let plan = match &aim {
            Ok(aim) => planner::plan_any_towards(&mission.satellite_specs(), aim)
                .map_err(|e| format!("degenerate geometry ({}): {e}", e.case())),
            Err(e) => Err((*e).clone()),
        };
        let aim = aim.ok();
        let elevation_rad = motion.ok().and_then(|m| m.elevation_rad(t_s));
        let range_m = motion.ok().and_then(|m| m.range_m(t_s));
        let problem = match mission.check() {
            Err(ScenarioError::Field { field, message }) => Some(format!("{field}: {message}")),
            _ => None,
        };
        let kq = mission.control.kq;
        let warnings = if mission.control.attitude {
            mission
                .satellites
                .iter()
                .filter(|s| !control::eq40_holds(&s.inertia_kg_m2, &kq))
                .map(|s| {
                    format!(
                        "eq 40 fails for {}: (J2−J3)/kq1 + (J3−J1)/kq2 + (J1−J2)/kq3 = {:.4e} s² ≠ 0 (equal kq satisfy it)",
                        s.name,
                        control::eq40_residual(&s.inertia_kg_m2, &kq)
                    )
                })
                .collect()
        } else {
            Vec::new()
        };
        Preview {
            plan,
            aim,
            elevation_rad,
            range_m,
            problem,
            warnings,
        }
    }
}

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
    /// Write `text` to `path` atomically; `replace` allows replacing a file other than the
    /// one opened.
    Save {
        /// Destination.
        path: PathBuf,
        /// The mission as RON.
        text: String,
        /// Whether an existing file there may be replaced without asking.
        replace: bool,
    },
    /// Load this mission file.
    Open(PathBuf),
    /// Write the PNG report of the last run into this directory.
    Export(PathBuf),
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
    /// A character typed into a prompt.
    Input(char),
    /// Delete the prompt's last character.
    Backspace,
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
    /// The report was written: the directory and the number of files.
    Exported(Result<(PathBuf, usize), String>),
}

/// The whole state of the workbench.
#[derive(Debug)]
pub struct App {
    /// The mission being edited.
    pub mission: Mission,
    /// The mission as last saved or opened: unsaved changes are a difference from it.
    pub saved: Mission,
    /// The file it came from or was last saved to; `None` for the built-in example.
    pub path: Option<PathBuf>,
    /// The planner's answer for `mission` at [`App::preview_t_s`].
    pub preview: Preview,
    /// The instant previewed, in `[0, sim.duration_s]` \[s\].
    pub preview_t_s: f64,
    /// The selected satellite's pointing budget.
    pub budget: BudgetPreview,
    /// The target's motion, passes and path for `mission`.
    pub track: Track,
    /// Each kind's coordinates last seen, for switching back.
    pub remembered: Remembered,
    /// Earlier versions, newest last.
    pub undo: Vec<Mission>,
    /// Undone versions, newest last.
    pub redo: Vec<Mission>,
    /// Selected satellite index; `mission.satellites.len()` is the target.
    pub selected: usize,
    /// The panel arrows act on.
    pub focus: Focus,
    /// Index into [`STEPS_M`].
    pub step: usize,
    /// The geometry view's projection.
    pub projection: Projection,
    /// Whether the geometry view's bounds take in the target as well as the formation (off,
    /// the lines of sight leave the view towards it). Starts off when the target is more than
    /// [`FAR_TARGET`] formation radii away.
    pub fit_target: bool,
    /// The screen shown.
    pub screen: Screen,
    /// What is drawn over it.
    pub overlay: Overlay,
    /// The background simulation.
    pub run: RunStatus,
    /// The last run.
    pub results: Option<Results>,
    /// The results table's order and scroll position (a run starts at the top; a mission
    /// opened, in the default order).
    pub results_table: ResultsTable,
    /// The field under the cursor of the sensors list (`m`), an index into
    /// [`sensor_fields::fields`]; kept while the list is closed.
    pub sensor_cursor: usize,
    /// Where `e` exports (shown, changeable at each export).
    pub export_dir: PathBuf,
    /// Whether an export is being written.
    pub exporting: bool,
    /// The status message.
    pub message: Option<(Level, String)>,
    /// What to do once a save asked for by a dialog succeeds.
    pub after_save: Option<Pending>,
    /// Set when the loop should end.
    pub quit: bool,
}

impl App {
    /// A workbench on `mission`, read from `path` (`None`: the built-in example).
    pub fn new(mission: Mission, path: Option<PathBuf>) -> App {
        let mut app = App::blank(mission, path);
        app.fit_target = !app.target_is_far();
        app
    }

    /// Whether the target is more than [`FAR_TARGET`] formation radii from the centroid.
    fn target_is_far(&self) -> bool {
        self.preview
            .plan
            .as_ref()
            .is_ok_and(|p| match self.preview.aim {
                Some(Aim::Point(t)) => {
                    (t - p.formation.centroid_h_m).norm() > FAR_TARGET * p.formation.radius_m
                }
                Some(Aim::Direction(_)) => true,
                None => false,
            })
    }

    fn blank(mission: Mission, path: Option<PathBuf>) -> App {
        let track = Track::of(&mission);
        let mut remembered = Remembered::default();
        remembered.keep(&mission.target);
        let mut budget = BudgetPreview::default();
        budget.refresh(&mission, 0);
        App {
            preview: Preview::of(&mission, &track, 0.0),
            preview_t_s: 0.0,
            budget,
            track,
            remembered,
            saved: mission.clone(),
            mission,
            path,
            undo: Vec::new(),
            redo: Vec::new(),
            selected: 0,
            focus: Focus::Table,
            step: DEFAULT_STEP,
            projection: Projection::XY,
            fit_target: true,
            screen: Screen::Editor,
            overlay: Overlay::None,
            run: RunStatus::Idle,
            results: None,
            results_table: ResultsTable::default(),
            sensor_cursor: 0,
            export_dir: PathBuf::from(crate::report::DEFAULT_OUT),
            exporting: false,
            message: None,
            after_save: None,
            quit: false,
        }
    }

    /// Whether the mission differs from the one last saved or opened.
    pub fn is_modified(&self) -> bool {
        self.mission != self.saved
    }

    /// The nudge step \[m\].
    pub fn step_m(&self) -> f64 {
        STEPS_M[self.step]
    }

    /// Whether the target is selected.
    pub fn target_selected(&self) -> bool {
        self.selected >= self.mission.satellites.len()
    }

    /// The selection's name.
    pub fn selected_name(&self) -> String {
        match self.mission.satellites.get(self.selected) {
            Some(s) => s.name.clone(),
            None => self.mission.target.name.clone(),
        }
    }

    /// How reports and the title name the mission file.
    pub fn label(&self) -> String {
        match &self.path {
            Some(p) => p.display().to_string(),
            None => crate::mission::builtin::LABEL.to_string(),
        }
    }

    fn selected_position(&self) -> [f64; 3] {
        match self.mission.satellites.get(self.selected) {
            Some(s) => s.position_m,
            None => self.mission.target.position_m.unwrap_or_default(),
        }
    }

    fn info(&mut self, text: impl Into<String>) {
        self.message = Some((Level::Info, text.into()));
    }

    fn error(&mut self, text: impl Into<String>) {
        self.message = Some((Level::Error, text.into()));
    }

    /// Applies an edit to the mission, remembering the old one for undo.
    fn edit(&mut self, change: impl FnOnce(&mut Mission)) {
        let before = self.mission.clone();
        change(&mut self.mission);
        if self.mission == before {
            return;
        }
        self.undo.push(before);
        if self.undo.len() > UNDO_DEPTH {
            self.undo.remove(0);
        }
        self.redo.clear();
        self.refresh();
    }

    /// Recomputes the preview (and the target's track if its fields changed), and keeps the
    /// selection and the preview time in range.
    fn refresh(&mut self) {
        self.selected = self.selected.min(self.mission.satellites.len());
        self.track.update(&self.mission);
        self.remembered.keep(&self.mission.target);
        self.preview_t_s = self.clamped_time(self.preview_t_s);
        self.preview = Preview::of(&self.mission, &self.track, self.preview_t_s);
    }

    /// The target's kind.
    pub fn target_kind(&self) -> Kind {
        Kind::of(&self.mission.target)
    }

    /// `t_s` within the run, `[0, sim.duration_s]`.
    fn clamped_time(&self, t_s: f64) -> f64 {
        let end = self.mission.sim.duration_s;
        let end = if end.is_finite() && end > 0.0 {
            end
        } else {
            0.0
        };
        if t_s.is_nan() {
            0.0
        } else {
            t_s.clamp(0.0, end)
        }
    }

    /// The preview time's step \[s\]: the output interval (or [`DEFAULT_TIME_STEP_S`]), ten
    /// of them if `large`.
    pub fn time_step_s(&self, large: bool) -> f64 {
        let dt = self.mission.sim.output_interval_s;
        let step = if dt.is_finite() && dt > 0.0 {
            dt
        } else {
            DEFAULT_TIME_STEP_S
        };
        if large { step * LARGE_TIME_STEPS } else { step }
    }

    /// Moves the preview to `t_s` (clamped to the run) and tells where the target is then.
    fn set_time(&mut self, t_s: f64) {
        let t = self.clamped_time(t_s);
        self.preview_t_s = t;
        self.preview = Preview::of(&self.mission, &self.track, t);
        let mut text = format!("preview t = {}", seconds(t));
        if t_s > t {
            text.push_str(" (the end of the run)");
        } else if t_s < t {
            text.push_str(" (the start of the run)");
        }
        match (self.target_kind(), self.preview.elevation_rad) {
            (Kind::Ground, Some(el)) => {
                text.push_str(&format!(" · elevation {:.2}°", el.to_degrees()));
                if let Some(r) = self.preview.range_m {
                    text.push_str(&format!(", range {:.1} km", r / 1000.0));
                }
                match self.track.pass_at(t) {
                    Some(k) => text.push_str(&format!(" · in pass {}", k + 1)),
                    None => text.push_str(" · no pass"),
                }
            }
            (Kind::Lvlh, _) => {
                text.push_str(" · the target is fixed in LVLH: the plan is the same at every t")
            }
            _ => {}
        }
        self.info(text);
    }

    /// The satellites' centroid in LVLH \[m\] (the planner's X).
    fn centroid_h_m(&self) -> nalgebra::Vector3<f64> {
        let n = self.mission.satellites.len().max(1) as f64;
        self.mission
            .satellites
            .iter()
            .map(|s| nalgebra::Vector3::from(s.position_m))
            .sum::<nalgebra::Vector3<f64>>()
            / n
    }

    /// Switches the target to the next kind, from the coordinates it had before in this
    /// session or from where it is at the preview time.
    fn next_target_kind(&mut self) {
        if !self.target_selected() {
            return self.error("K switches the target's kind: select the target first (t)");
        }
        let kind = self.target_kind().next();
        let t = self.preview_t_s;
        let (target, origin) = track::switched(
            &self.mission,
            &self.track,
            &self.remembered,
            kind,
            t,
            &self.centroid_h_m(),
        );
        let whence = match origin {
            track::Origin::Remembered => "as it was earlier".to_string(),
            track::Origin::Derived => match kind {
                Kind::Lvlh => format!("where it was at t = {}", seconds(t)),
                Kind::Ground => format!("the chief's sub-satellite point at t = {}", seconds(t)),
                Kind::Star => format!("along the line of sight at t = {}", seconds(t)),
            },
            track::Origin::Fixed => "a default".to_string(),
        };
        let what = target_text(&target);
        self.edit(|m| m.target = target);
        // The view starts over as on opening: zoomed on the formation if the target is far.
        self.fit_target = !self.target_is_far();
        self.info(format!(
            "target: {} {what} ({whence}) · c edits · u undoes",
            kind.name()
        ));
    }

    /// Whether the run can start: the plan at t = 0 (what the run starts from), which is the
    /// preview's at t = 0 and otherwise planned again.
    pub(super) fn start_plan(&self) -> Result<(), String> {
        if self.preview_t_s == 0.0 {
            return self.preview.plan.as_ref().map(drop).map_err(Clone::clone);
        }
        Preview::of(&self.mission, &self.track, 0.0).plan.map(drop)
    }

    /// A typed preview time: seconds (a trailing `s` allowed), or `aN`, `mN`, `lN` for pass
    /// N's AOS, maximum elevation or LOS.
    fn parse_time(&self, text: &str) -> Result<f64, String> {
        let text = text.trim();
        let lower = text.to_ascii_lowercase();
        if let Some((which, n)) = lower
            .char_indices()
            .next()
            .filter(|(_, c)| "aml".contains(*c))
            .and_then(|(_, c)| lower[1..].trim().parse::<usize>().ok().map(|n| (c, n)))
        {
            let passes = &self.track.passes;
            let pass = n
                .checked_sub(1)
                .and_then(|k| passes.get(k))
                .ok_or_else(|| match passes.len() {
                    0 => "there is no pass during the run".to_string(),
                    count => format!("expected a pass between 1 and {count}, got {n}"),
                })?;
            return Ok(match which {
                'a' => pass.aos_s,
                'm' => pass.max_elevation_s,
                _ => pass.los_s,
            });
        }
        let number = text.strip_suffix('s').unwrap_or(text).trim();
        match number.parse::<f64>() {
            Ok(t) if t.is_finite() => Ok(t),
            _ => Err(format!(
                "\"{text}\" is not a time: type seconds from the epoch, or a2 / m2 / l2 for pass 2's AOS, maximum elevation or LOS"
            )),
        }
    }

    /// Applies `target` if the core's check accepts it; `Err` is the check's message.
    fn set_target(&mut self, target: crate::mission::Target) -> Result<(), String> {
        let mut candidate = self.mission.clone();
        candidate.target = target;
        // The orbit and the target only: two Earth-orientation nodes, no pass search.
        if let Err(e) = candidate.target_motion(0.0)
            && matches!(&e, ScenarioError::Field { field, .. } if field.to_string().starts_with("target"))
        {
            return Err(e.to_string());
        }
        let text = target_text(&candidate.target);
        self.edit(|m| m.target = candidate.target);
        self.info(format!("target: {text}"));
        Ok(())
    }

    fn set_position(&mut self, p: [f64; 3]) {
        if self.target_selected() && self.target_kind() != Kind::Lvlh {
            return self.error(match self.target_kind() {
                Kind::Ground => {
                    "the target is a ground site: c types its latitude, longitude and altitude (K switches its kind)"
                }
                _ => "the target is a star: c types its right ascension and declination (K switches its kind)",
            });
        }
        let i = self.selected;
        self.edit(|m| match m.satellites.get_mut(i) {
            Some(s) => s.position_m = p,
            None => {
                if m.target.position_m.is_some() {
                    m.target.position_m = Some(p);
                }
            }
        });
    }

    fn open_prompt(&mut self, kind: PromptKind) {
        // The target's coordinates are asked in its own kind's terms.
        let kind = match (kind, self.target_selected(), self.target_kind()) {
            (PromptKind::Coordinates, true, Kind::Ground) => PromptKind::Site,
            (PromptKind::Coordinates, true, Kind::Star) => PromptKind::Star,
            (kind, ..) => kind,
        };
        let t = &self.mission.target;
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
            PromptKind::Time => number_text(self.preview_t_s),
            PromptKind::Rename => match self.mission.satellites.get(self.selected) {
                Some(s) => s.name.clone(),
                None => {
                    return self.error("the target's name is kept: select a satellite to rename");
                }
            },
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
            PromptKind::Sensor(field) => match &self.mission.sensors {
                Some(sensors) => field.text(sensors),
                None => return self.error("the mission has no sensors (E adds seed 2's)"),
            },
        };
        self.overlay = Overlay::Prompt(Prompt {
            kind,
            input,
            error: None,
        });
    }

    /// Handles a submitted prompt; `Err` keeps the prompt open with the reason.
    fn submit(&mut self, kind: &PromptKind, text: &str) -> Result<Option<Effect>, String> {
        let text = text.trim();
        match kind {
            PromptKind::Coordinates => {
                let p = parse_triple(text, "coordinates", |_| true, "finite")?;
                self.set_position(p);
                Ok(None)
            }
            PromptKind::Site => {
                let v = parse_numbers(
                    text,
                    "site",
                    3..=4,
                    "latitude, longitude, altitude and optionally the elevation mask",
                )?;
                let t = &self.mission.target;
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
                    ..self.mission.target.clone()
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
                let old = self.selected_name();
                self.edit(|m| m.satellites[i].name = text.to_string());
                self.info(format!("renamed {old} to {text}"));
                Ok(None)
            }
            PromptKind::Gains => {
                let kq = parse_triple(text, "kq", |v| v > 0.0, "positive")?;
                self.edit(|m| m.control.kq = kq);
                Ok(None)
            }
            PromptKind::Inertia => {
                let j = parse_triple(text, "inertia_kg_m2", |v| v > 0.0, "positive")?;
                let i = self.selected;
                self.edit(|m| m.satellites[i].inertia_kg_m2 = j);
                Ok(None)
            }
            PromptKind::SaveAs => {
                if text.is_empty() {
                    return Err("type a file name".into());
                }
                Ok(Some(self.save_effect(PathBuf::from(text), false)))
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
                self.export_dir = PathBuf::from(text);
                self.exporting = true;
                self.info(format!("exporting the report into {text} …"));
                Ok(Some(Effect::Export(self.export_dir.clone())))
            }
        }
    }

    /// The sensors' editable fields, in the list's order (none without sensors).
    pub fn sensor_list(&self) -> Vec<SensorField> {
        self.mission
            .sensors
            .as_ref()
            .map_or_else(Vec::new, sensor_fields::fields)
    }

    /// The field under the sensors list's cursor.
    pub fn sensor_field(&self) -> Option<SensorField> {
        let list = self.sensor_list();
        let n = list.len();
        list.get(self.sensor_cursor.min(n.saturating_sub(1)))
            .copied()
    }

    /// Switches what the controllers use: `Estimated` becomes `Ideal` (the sensors stay, so
    /// switching back flies on them again), `Ideal` becomes `Estimated`, adding seed 2's
    /// sensors and the default estimator when the mission has no sensors. One edit (undo,
    /// `[modified]`); `sensing` is written as the file had it when that means the same.
    fn toggle_sensing(&mut self) {
        let to = match self.mission.sensing_mode() {
            Sensing::Estimated => Sensing::Ideal,
            Sensing::Ideal => Sensing::Estimated,
        };
        let added = to == Sensing::Estimated && self.mission.sensors.is_none();
        let saved_sensing = self.saved.sensing;
        self.edit(|m| {
            if m.sensors.is_none() && to == Sensing::Estimated {
                m.sensors = Some(Mission::seed2_sensors());
                if m.estimator.is_none() {
                    m.estimator = Some(Estimator::default());
                }
            }
            m.sensing = saved_sensing;
            if m.sensing_mode() != to {
                m.sensing = Some(to);
            }
        });
        let trackers = self
            .mission
            .sensors
            .as_ref()
            .map_or(0, |s| s.star_trackers.len());
        self.info(match (to, added) {
            (Sensing::Estimated, true) => format!(
                "sensing: Estimated · added seed 2's gyro and {trackers} star trackers and the MEKF · m edits them · u undoes"
            ),
            (Sensing::Estimated, false) => format!(
                "sensing: Estimated · the attitude law flies on the MEKF's estimate (gyro, {trackers} star trackers) · m edits them"
            ),
            (Sensing::Ideal, _) => {
                "sensing: Ideal · the attitude law uses the true attitude; the sensors are kept (E flies on them again)"
                    .to_string()
            }
        });
    }

    /// Writes `v` into the sensors' `field` if the core's check accepts the mission so changed;
    /// `Err` is the check's message (the mission is left as it was).
    fn set_sensor(&mut self, field: SensorField, v: &[f64]) -> Result<(), String> {
        let mut candidate = self.mission.clone();
        let Some(sensors) = candidate.sensors.as_mut() else {
            return Err("the mission has no sensors (E adds seed 2's)".into());
        };
        field.set(sensors, v);
        // Refused when the check stops at the sensors, unless it stopped there already.
        let sensors_error = |m: &Mission| match m.check() {
            Err(e @ ScenarioError::Field { .. }) if e.to_string().starts_with("sensors") => {
                Some(e.to_string())
            }
            _ => None,
        };
        if let Some(e) = sensors_error(&candidate)
            && sensors_error(&self.mission).as_ref() != Some(&e)
        {
            return Err(e);
        }
        let text = candidate
            .sensors
            .as_ref()
            .map(|s| field.text(s))
            .unwrap_or_default();
        self.edit(|m| *m = candidate);
        self.info(format!(
            "{} = {text} {} · u undoes",
            field.path(),
            field.unit()
        ));
        Ok(())
    }

    fn save_effect(&self, path: PathBuf, replace: bool) -> Effect {
        // Saving over the file that was opened needs no question.
        let replace = replace || self.path.as_ref() == Some(&path);
        Effect::Save {
            path,
            text: crate::mission::to_ron(&self.mission),
            replace,
        }
    }

    /// Runs `pending` now, or asks first when there are unsaved changes.
    fn guard(&mut self, pending: Pending) -> Option<Effect> {
        if self.is_modified() {
            self.overlay = Overlay::Unsaved(pending);
            None
        } else {
            self.proceed(pending)
        }
    }

    fn proceed(&mut self, pending: Pending) -> Option<Effect> {
        match pending {
            Pending::Quit => {
                self.quit = true;
                if matches!(self.run, RunStatus::Running { .. }) {
                    Some(Effect::CancelRun)
                } else {
                    None
                }
            }
            Pending::Open(path) => Some(Effect::Open(path)),
        }
    }

    fn add_satellite(&mut self) {
        let n = self.mission.satellites.len();
        let Some(template) = self
            .mission
            .satellites
            .get(self.selected.min(n.saturating_sub(1)))
            .cloned()
        else {
            return;
        };
        let name = (n + 1..)
            .map(|k| format!("S{k}"))
            .find(|c| self.mission.satellites.iter().all(|s| &s.name != c))
            .unwrap_or_default();
        let position = new_position(&self.mission, self.selected.min(n - 1));
        let sat = Satellite {
            name: name.clone(),
            position_m: position,
            ..template
        };
        let at = self.selected.min(n - 1) + 1;
        self.edit(|m| m.satellites.insert(at, sat));
        self.selected = at;
        self.info(format!(
            "added {name} at ({:.3}, {:.3}, {:.3}) m",
            position[0], position[1], position[2]
        ));
    }
}

/// Where a new satellite goes: between the selected one and the next, pushed out to the
/// selected one's distance from the centroid (in the formation plane when it is flat). When
/// that midpoint is the centroid (or there is one satellite), it goes that distance (at least
/// 1 m) beyond the selected satellite along +x.
fn new_position(mission: &Mission, selected: usize) -> [f64; 3] {
    let r: Vec<nalgebra::Vector3<f64>> = mission
        .satellites
        .iter()
        .map(|s| nalgebra::Vector3::from(s.position_m))
        .collect();
    let n = r.len();
    let x = r.iter().sum::<nalgebra::Vector3<f64>>() / n as f64;
    let a = r[selected];
    let b = r[(selected + 1) % n];
    let mid = (a + b) / 2.0 - x;
    let radius = (a - x).norm();
    let p = if n > 1 && mid.norm() > 1e-9 * radius.max(1.0) {
        x + mid * (radius / mid.norm())
    } else {
        a + nalgebra::Vector3::new(radius.max(1.0), 0.0, 0.0)
    };
    p.into()
}

fn triple_text(v: [f64; 3]) -> String {
    format!("{}, {}, {}", v[0], v[1], v[2])
}

/// `v` as the prompts show it: the shortest text that reads back to it.
fn number_text(v: f64) -> String {
    format!("{v}")
}

/// A time for the screen: `130 s`, `13620.516 s` (to the millisecond).
pub fn seconds(t_s: f64) -> String {
    format!("{} s", short(t_s, 3))
}

/// How the status line names a target's coordinates.
fn target_text(t: &crate::mission::Target) -> String {
    match (t.position_m, t.ground, t.celestial) {
        (_, Some(g), _) => format!(
            "\"{}\" at {} · mask {}°",
            t.name,
            site_text(&g),
            t.mask_deg()
        ),
        (_, _, Some(c)) => format!("\"{}\" at RA {}°, Dec {}°", t.name, c.ra_deg, c.dec_deg),
        (Some(p), ..) => format!("\"{}\" at ({}, {}, {}) m", t.name, p[0], p[1], p[2]),
        _ => format!("\"{}\"", t.name),
    }
}

/// A site as `36.37° N, 127.36° E, 80 m`.
pub fn site_text(g: &GroundSite) -> String {
    let ns = if g.latitude_deg < 0.0 { 'S' } else { 'N' };
    let ew = if g.longitude_deg < 0.0 { 'W' } else { 'E' };
    format!(
        "{}° {ns}, {}° {ew}, {} m",
        short(g.latitude_deg.abs(), 6),
        short(g.longitude_deg.abs(), 6),
        short(g.altitude_m, 3)
    )
}

/// `v` to at most `decimals` decimals, without trailing zeros.
pub fn short(v: f64, decimals: usize) -> String {
    let text = format!("{v:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        &text
    };
    // No "-0".
    if text == "-0" {
        "0".to_string()
    } else {
        text.to_string()
    }
}

/// Numbers separated by commas or spaces, as many as `count` allows, each finite.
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
    if !count.contains(&parts.len()) {
        return Err(format!(
            "{field}: expected the {what}, separated by commas; got {} numbers in \"{text}\"",
            parts.len()
        ));
    }
    parts
        .iter()
        .map(|p| match p.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(v) => Err(format!("{field}: {v} is not finite")),
            Err(_) => Err(format!("{field}: \"{p}\" is not a number")),
        })
        .collect()
}

/// Three numbers separated by commas or spaces, each accepted by `ok`.
fn parse_triple(
    text: &str,
    field: &str,
    ok: impl Fn(f64) -> bool,
    what: &str,
) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = text
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|p| !p.is_empty())
        .collect();
    if parts.len() != 3 {
        return Err(format!(
            "{field}: expected three numbers separated by commas, got {} in \"{text}\"",
            parts.len()
        ));
    }
    let mut out = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        let v: f64 = p
            .parse()
            .map_err(|_| format!("{field}: \"{p}\" is not a number"))?;
        if !v.is_finite() || !ok(v) {
            return Err(format!("{field}: {v} is not {what}"));
        }
        out[k] = v;
    }
    Ok(out)
}

/// Turns a key press into a message, given what is open. `None`: the key means nothing here.
pub fn key_message(app: &App, key: KeyEvent) -> Option<Msg> {
    if key.kind == KeyEventKind::Release {
        return None;
    }
    let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
    if ctrl && key.code == KeyCode::Char('c') {
        return Some(Msg::Quit);
    }
    match &app.overlay {
        Overlay::Help => {
            return match key.code {
                KeyCode::Char('q') => Some(Msg::Quit),
                _ => Some(Msg::ToggleHelp),
            };
        }
        Overlay::Sensors => {
            return match key.code {
                KeyCode::Up | KeyCode::Char('k') => Some(Msg::SensorCursor { down: false }),
                KeyCode::Down | KeyCode::Char('j') => Some(Msg::SensorCursor { down: true }),
                KeyCode::Enter | KeyCode::Char('c') => Some(Msg::EditSensorField),
                KeyCode::Char('E') => Some(Msg::ToggleSensing),
                KeyCode::Char('u') => Some(Msg::Undo),
                KeyCode::Char('U') => Some(Msg::Redo),
                KeyCode::Char('q') => Some(Msg::Quit),
                KeyCode::Esc | KeyCode::Char('m') => Some(Msg::Escape),
                _ => None,
            };
        }
        Overlay::Prompt(_) => {
            return match key.code {
                KeyCode::Enter => Some(Msg::Submit),
                KeyCode::Esc => Some(Msg::Escape),
                KeyCode::Backspace => Some(Msg::Backspace),
                KeyCode::Char(c) if !ctrl => Some(Msg::Input(c)),
                _ => None,
            };
        }
        Overlay::Unsaved(_) => {
            return match key.code {
                KeyCode::Char('s' | 'y') => Some(Msg::Confirm),
                KeyCode::Char('d') => Some(Msg::Discard),
                KeyCode::Esc | KeyCode::Char('n' | 'c') => Some(Msg::Escape),
                _ => None,
            };
        }
        Overlay::Overwrite(_) => {
            return match key.code {
                KeyCode::Char('y') => Some(Msg::Confirm),
                KeyCode::Esc | KeyCode::Char('n') => Some(Msg::Escape),
                _ => None,
            };
        }
        Overlay::None => {}
    }
    if ctrl {
        return match key.code {
            KeyCode::Char('r') => Some(Msg::Redo),
            KeyCode::Char('s') => Some(Msg::Save),
            _ => None,
        };
    }
    if app.screen == Screen::Results {
        let scroll = match key.code {
            KeyCode::Up | KeyCode::Char('k') => Some(Scroll::Up),
            KeyCode::Down | KeyCode::Char('j') => Some(Scroll::Down),
            KeyCode::PageUp => Some(Scroll::PageUp),
            KeyCode::PageDown => Some(Scroll::PageDown),
            KeyCode::Home => Some(Scroll::First),
            KeyCode::End => Some(Scroll::Last),
            _ => None,
        };
        if let Some(scroll) = scroll {
            return Some(Msg::ScrollResults(scroll));
        }
        if key.code == KeyCode::Char('w') {
            return Some(Msg::NextSort);
        }
    }
    let arrows_nudge = app.screen == Screen::Editor && app.focus == Focus::Geometry;
    // A terminal that reports Shift with `,` and `.` (rather than `<` and `>`).
    let shift = key.modifiers.contains(KeyModifiers::SHIFT);
    let nudge = |view_axis, sign| Some(Msg::NudgeView { view_axis, sign });
    match key.code {
        KeyCode::Char('q') => Some(Msg::Quit),
        KeyCode::Char('?') | KeyCode::F(1) => Some(Msg::ToggleHelp),
        KeyCode::Esc => Some(Msg::Escape),
        KeyCode::Tab => Some(Msg::FocusNext),
        KeyCode::BackTab => Some(Msg::FocusPrev),
        KeyCode::Left | KeyCode::Char('h') if arrows_nudge => nudge(0, -1.0),
        KeyCode::Right | KeyCode::Char('l') if arrows_nudge => nudge(0, 1.0),
        KeyCode::Up | KeyCode::Char('k') if arrows_nudge => nudge(1, 1.0),
        KeyCode::Down | KeyCode::Char('j') if arrows_nudge => nudge(1, -1.0),
        KeyCode::PageUp if arrows_nudge => nudge(2, 1.0),
        KeyCode::PageDown if arrows_nudge => nudge(2, -1.0),
        KeyCode::Up | KeyCode::Char('k') | KeyCode::Left | KeyCode::Char('h') => {
            Some(Msg::SelectPrev)
        }
        KeyCode::Down | KeyCode::Char('j') | KeyCode::Right | KeyCode::Char('l') => {
            Some(Msg::SelectNext)
        }
        KeyCode::Char('x') => Some(Msg::Nudge { axis: 0, sign: 1.0 }),
        KeyCode::Char('X') => Some(Msg::Nudge {
            axis: 0,
            sign: -1.0,
        }),
        KeyCode::Char('y') => Some(Msg::Nudge { axis: 1, sign: 1.0 }),
        KeyCode::Char('Y') => Some(Msg::Nudge {
            axis: 1,
            sign: -1.0,
        }),
        KeyCode::Char('z') => Some(Msg::Nudge { axis: 2, sign: 1.0 }),
        KeyCode::Char('Z') => Some(Msg::Nudge {
            axis: 2,
            sign: -1.0,
        }),
        KeyCode::Char(']') | KeyCode::Char('+') => Some(Msg::StepUp),
        KeyCode::Char('[') | KeyCode::Char('-') => Some(Msg::StepDown),
        KeyCode::Char('p') => Some(Msg::NextProjection),
        KeyCode::Char('f') => Some(Msg::ToggleFit),
        KeyCode::Char('t') => Some(Msg::SelectTarget),
        KeyCode::Char('c') | KeyCode::Enter => Some(Msg::EditCoordinates),
        KeyCode::Char('K') => Some(Msg::NextTargetKind),
        KeyCode::Char(',') => Some(Msg::StepTime {
            sign: -1.0,
            large: shift,
        }),
        KeyCode::Char('.') => Some(Msg::StepTime {
            sign: 1.0,
            large: shift,
        }),
        KeyCode::Char('<') => Some(Msg::StepTime {
            sign: -1.0,
            large: true,
        }),
        KeyCode::Char('>') => Some(Msg::StepTime {
            sign: 1.0,
            large: true,
        }),
        KeyCode::Char('T') => Some(Msg::EditTime),
        KeyCode::Char('n') => Some(Msg::Rename),
        KeyCode::Char('g') => Some(Msg::EditGains),
        KeyCode::Char('i') => Some(Msg::EditInertia),
        KeyCode::Char('E') => Some(Msg::ToggleSensing),
        KeyCode::Char('m') => Some(Msg::EditSensors),
        KeyCode::Char('a') | KeyCode::Insert => Some(Msg::AddSatellite),
        KeyCode::Char('d') | KeyCode::Delete => Some(Msg::DeleteSatellite),
        KeyCode::Char('u') => Some(Msg::Undo),
        KeyCode::Char('U') => Some(Msg::Redo),
        KeyCode::Char('r') => Some(Msg::Run),
        KeyCode::Char('v') => Some(Msg::ToggleResults),
        KeyCode::Char('e') => Some(Msg::Export),
        KeyCode::Char('s') => Some(Msg::Save),
        KeyCode::Char('S') => Some(Msg::SaveAs),
        KeyCode::Char('o') => Some(Msg::Open),
        _ => None,
    }
}

/// The one function that changes the state. It returns the work, if any, that the runtime
/// must do; the runtime answers with a message.
pub fn update(app: &mut App, msg: Msg) -> Option<Effect> {
    let effect = handle(app, msg);
    app.budget.refresh(&app.mission, app.selected);
    effect
}

/// [`update`] without the budget's refresh.
fn handle(app: &mut App, msg: Msg) -> Option<Effect> {
    match msg {
        Msg::Quit => return app.guard(Pending::Quit),
        Msg::ToggleHelp => {
            app.overlay = match app.overlay {
                Overlay::Help => Overlay::None,
                _ => Overlay::Help,
            };
        }
        Msg::Escape => match (&app.overlay, &app.run, app.screen) {
            // A sensor's prompt goes back to the list it was opened from.
            (
                Overlay::Prompt(Prompt {
                    kind: PromptKind::Sensor(_),
                    ..
                }),
                ..,
            ) => app.overlay = Overlay::Sensors,
            (Overlay::None, RunStatus::Running { .. }, _) => return cancel_run(app),
            (Overlay::None, _, Screen::Results) => app.screen = Screen::Editor,
            (Overlay::None, _, Screen::Editor) => app.message = None,
            _ => {
                app.overlay = Overlay::None;
                app.after_save = None;
            }
        },
        Msg::FocusNext => app.focus = app.focus.next(),
        Msg::FocusPrev => app.focus = app.focus.prev(),
        Msg::SelectNext => {
            app.selected = (app.selected + 1) % (app.mission.satellites.len() + 1);
        }
        Msg::SelectPrev => {
            let n = app.mission.satellites.len() + 1;
            app.selected = (app.selected + n - 1) % n;
        }
        Msg::SelectTarget => app.selected = app.mission.satellites.len(),
        Msg::Nudge { axis, sign } => {
            let mut p = app.selected_position();
            p[axis] += sign * app.step_m();
            app.set_position(p);
        }
        Msg::NudgeView { view_axis, sign } => {
            let (across, up, depth) = app.projection.axes();
            let axis = [across, up, depth][view_axis];
            // PgUp moves towards the viewer, whichever way the depth axis points.
            let sign = if view_axis == 2 {
                sign * app.projection.depth_sign()
            } else {
                sign
            };
            return update(app, Msg::Nudge { axis, sign });
        }
        Msg::StepUp => {
            app.step = (app.step + 1).min(STEPS_M.len() - 1);
            app.info(format!("step {} m", STEPS_M[app.step]));
        }
        Msg::StepDown => {
            app.step = app.step.saturating_sub(1);
            app.info(format!("step {} m", STEPS_M[app.step]));
        }
        Msg::NextProjection => app.projection = app.projection.next(),
        Msg::ToggleFit => {
            app.fit_target = !app.fit_target;
            app.info(if app.fit_target {
                "geometry: the formation and the target"
            } else {
                "geometry: zoomed on the formation (the lines of sight lead to the target)"
            });
        }
        Msg::EditCoordinates => app.open_prompt(PromptKind::Coordinates),
        Msg::NextTargetKind => app.next_target_kind(),
        Msg::StepTime { sign, large } => {
            let t = app.preview_t_s + sign * app.time_step_s(large);
            app.set_time(t);
        }
        Msg::EditTime => app.open_prompt(PromptKind::Time),
        Msg::Rename => app.open_prompt(PromptKind::Rename),
        Msg::EditGains => app.open_prompt(PromptKind::Gains),
        Msg::EditInertia => app.open_prompt(PromptKind::Inertia),
        Msg::ToggleSensing => app.toggle_sensing(),
        Msg::EditSensors => match &app.mission.sensors {
            Some(_) => app.overlay = Overlay::Sensors,
            None => app.error(
                "the mission has no sensors: E switches to Estimated, which adds seed 2's gyro and star trackers",
            ),
        },
        Msg::SensorCursor { down } => {
            let n = app.sensor_list().len();
            let at = app.sensor_cursor.min(n.saturating_sub(1));
            app.sensor_cursor = if down {
                (at + 1).min(n.saturating_sub(1))
            } else {
                at.saturating_sub(1)
            };
        }
        Msg::EditSensorField => {
            if let Some(field) = app.sensor_field() {
                app.open_prompt(PromptKind::Sensor(field));
            }
        }
        Msg::AddSatellite => app.add_satellite(),
        Msg::DeleteSatellite => {
            if app.target_selected() {
                app.error("the target cannot be deleted");
            } else if app.mission.satellites.len() == 1 {
                app.error("the last satellite cannot be deleted");
            } else {
                let i = app.selected;
                let name = app.selected_name();
                app.edit(|m| {
                    m.satellites.remove(i);
                });
                app.selected = i.min(app.mission.satellites.len() - 1);
                app.info(format!("deleted {name} (u undoes)"));
            }
        }
        Msg::Undo => match app.undo.pop() {
            Some(m) => {
                app.redo.push(std::mem::replace(&mut app.mission, m));
                app.refresh();
                app.info(format!("undone ({} more)", app.undo.len()));
            }
            None => app.error("nothing to undo"),
        },
        Msg::Redo => match app.redo.pop() {
            Some(m) => {
                app.undo.push(std::mem::replace(&mut app.mission, m));
                app.refresh();
                app.info(format!("redone ({} more)", app.redo.len()));
            }
            None => app.error("nothing to redo"),
        },
        Msg::Run => {
            if matches!(app.run, RunStatus::Running { .. }) {
                app.error("a run is already in progress (Esc cancels it)");
            } else if let Err(e) = app.start_plan() {
                app.error(format!("cannot run: {e}"));
            } else if let Some(p) = &app.preview.problem {
                let p = p.clone();
                app.error(format!("cannot run: {p}"));
            } else {
                app.run = RunStatus::Running {
                    t_s: 0.0,
                    duration_s: app.mission.sim.duration_s,
                    cancelling: false,
                };
                app.info("simulating … (Esc cancels)");
                let label = if app.is_modified() {
                    format!("{} (unsaved changes)", app.label())
                } else {
                    app.label()
                };
                return Some(Effect::Run {
                    mission: Box::new(app.mission.clone()),
                    label,
                });
            }
        }
        Msg::ToggleResults => match (&app.results, app.screen) {
            (Some(_), Screen::Editor) => app.screen = Screen::Results,
            (_, Screen::Results) => app.screen = Screen::Editor,
            (None, Screen::Editor) => app.error("no results yet: r runs the simulation"),
        },
        Msg::ScrollResults(scroll) => {
            let n = app.results.as_ref().map_or(0, |r| r.rows.len());
            let t = &mut app.results_table;
            let page = t.page.get();
            t.scroll(scroll, n, page);
        }
        Msg::NextSort => {
            let t = &mut app.results_table;
            let sort = t.sort_when(t.fits.get()).next();
            t.sort = Some(sort);
            // The top of the new order: the worst satellite by the new figure.
            t.offset = 0;
            t.selected = t.selected.map(|_| 0);
            app.info(format!("results sorted: {}", sort.description()));
        }
        Msg::Export => {
            if app.results.is_none() {
                app.error("nothing to export yet: r runs the simulation");
            } else if app.exporting {
                app.error("an export is already being written");
            } else {
                app.open_prompt(PromptKind::ExportDir);
            }
        }
        Msg::Save => match app.path.clone() {
            Some(path) => return Some(app.save_effect(path, true)),
            None => app.open_prompt(PromptKind::SaveAs),
        },
        Msg::SaveAs => app.open_prompt(PromptKind::SaveAs),
        Msg::Open => app.open_prompt(PromptKind::Open),
        Msg::Input(c) => {
            if let Overlay::Prompt(p) = &mut app.overlay {
                p.input.push(c);
                p.error = None;
            }
        }
        Msg::Backspace => {
            if let Overlay::Prompt(p) = &mut app.overlay {
                p.input.pop();
                p.error = None;
            }
        }
        Msg::Submit => {
            if let Overlay::Prompt(p) = app.overlay.clone() {
                app.overlay = Overlay::None;
                match app.submit(&p.kind, &p.input) {
                    Ok(effect) => return effect,
                    Err(e) => {
                        // Keep the prompt (unless submitting opened a dialog) with the reason.
                        if app.overlay == Overlay::None {
                            app.overlay = Overlay::Prompt(Prompt {
                                error: Some(e),
                                ..p
                            });
                        }
                    }
                }
            }
        }
        Msg::Confirm => match std::mem::replace(&mut app.overlay, Overlay::None) {
            Overlay::Unsaved(pending) => {
                app.after_save = Some(pending);
                match app.path.clone() {
                    Some(path) => return Some(app.save_effect(path, true)),
                    None => app.open_prompt(PromptKind::SaveAs),
                }
            }
            Overlay::Overwrite(path) => return Some(app.save_effect(path, true)),
            other => app.overlay = other,
        },
        Msg::Discard => {
            if let Overlay::Unsaved(pending) = std::mem::replace(&mut app.overlay, Overlay::None) {
                return app.proceed(pending);
            }
        }
        Msg::AskOverwrite(path) => app.overlay = Overlay::Overwrite(path),
        Msg::Saved(Ok(path)) => {
            app.saved = app.mission.clone();
            app.info(format!("saved {}", path.display()));
            app.path = Some(path);
            if let Some(pending) = app.after_save.take() {
                return app.proceed(pending);
            }
        }
        Msg::Saved(Err(e)) => {
            app.after_save = None;
            app.error(format!("not saved: {e}"));
        }
        Msg::Opened(Ok((mission, path))) => {
            app.mission = *mission;
            app.saved = app.mission.clone();
            app.path = Some(path.clone());
            app.undo.clear();
            app.redo.clear();
            app.selected = 0;
            app.screen = Screen::Editor;
            app.results = None;
            app.results_table = ResultsTable::default();
            app.preview_t_s = 0.0;
            app.remembered = Remembered::default();
            app.refresh();
            app.fit_target = !app.target_is_far();
            app.info(format!("opened {}", path.display()));
        }
        Msg::Opened(Err(e)) => app.error(e),
        Msg::RunProgress { t_s } => {
            if let RunStatus::Running { t_s: t, .. } = &mut app.run {
                *t = t_s;
            }
        }
        Msg::RunFinished(result) => {
            app.run = RunStatus::Idle;
            match result {
                Ok(results) => {
                    app.info(if results.complete {
                        format!(
                            "simulated {} s in {:.2} s · e exports the PNG report · v switches views",
                            results.simulated_s, results.wall_s
                        )
                    } else {
                        format!(
                            "cancelled at t = {} s: the results cover that much",
                            results.simulated_s
                        )
                    });
                    app.results = Some(*results);
                    // A new run starts at the top, in the order chosen for the last one.
                    app.results_table = ResultsTable {
                        sort: app.results_table.sort,
                        ..ResultsTable::default()
                    };
                    if !app.quit {
                        app.screen = Screen::Results;
                    }
                }
                Err(e) => app.error(format!("the run failed: {e}")),
            }
        }
        Msg::Exported(result) => {
            app.exporting = false;
            match result {
                Ok((dir, files)) => app.info(format!(
                    "exported {files} files into {} (report.md)",
                    dir.display()
                )),
                Err(e) => app.error(format!("export failed: {e}")),
            }
        }
    }
    None
}

fn cancel_run(app: &mut App) -> Option<Effect> {
    if let RunStatus::Running { cancelling, .. } = &mut app.run {
        *cancelling = true;
    }
    app.info("cancelling the run …");
    Some(Effect::CancelRun)
}
