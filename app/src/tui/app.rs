//! The workbench's state: [`App`] (the mission being edited, the selection, what is open,
//! the last run) and the small types it is made of (the focus, the screen, the overlay, the
//! run's status). The components keep their own parts of it ([`super::geometry::GeometryView`],
//! [`super::results::ResultsView`], …); what changes it is [`super::update`]'s.
//!
//! **Units.** Positions in LVLH metres (+y radial out, +z orbit normal, +x = y × z), the nudge
//! step in metres, the preview time in seconds from the epoch within `[0, sim.duration_s]`.
//! **Limits.** Data and plain accessors only: no I/O.

use super::command::budget::BudgetPreview;
use super::command::state::CommandView;
use super::geometry::state::GeometryView;
use super::overlay::state::SensorsList;
use super::preview::Preview;
use super::results::state::ResultsView;
use super::timeline::state::TimelineView;
use super::track::{Kind, Remembered, Track};
use crate::mission::{Mission, Target};
use std::path::PathBuf;

/// The nudge steps offered by `[` and `]` \[m\].
pub const STEPS_M: [f64; 7] = [0.001, 0.01, 0.1, 1.0, 10.0, 100.0, 1000.0];

/// The step a session starts with (index into [`STEPS_M`]): 1 m.
pub const DEFAULT_STEP: usize = 3;

/// Beyond this many formation radii from the centroid the geometry view starts zoomed on the
/// formation.
pub const FAR_TARGET: f64 = 20.0;

/// The panel that arrows and `hjkl` act on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Focus {
    /// The satellite table: arrows select.
    Table,
    /// The geometry view: arrows nudge the selection in the projection's plane.
    Geometry,
    /// The command panel: arrows select.
    Command,
    /// The timeline panel (shown for several targets or a timeline): arrows select a target
    /// row and an entry.
    Timeline,
}

impl Focus {
    /// The next panel; `timeline`: whether the timeline panel is shown.
    pub(super) fn next(self, timeline: bool) -> Focus {
        match self {
            Focus::Table => Focus::Geometry,
            Focus::Geometry => Focus::Command,
            Focus::Command if timeline => Focus::Timeline,
            Focus::Command | Focus::Timeline => Focus::Table,
        }
    }
    /// The previous panel; `timeline`: whether the timeline panel is shown.
    pub(super) fn prev(self, timeline: bool) -> Focus {
        match self {
            Focus::Table if timeline => Focus::Timeline,
            Focus::Table => Focus::Command,
            Focus::Geometry => Focus::Table,
            Focus::Command => Focus::Geometry,
            Focus::Timeline => Focus::Command,
        }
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
    /// The sensors' fields, one of them under the cursor ([`SensorsList`]).
    Sensors,
    /// A text prompt.
    Prompt(super::prompt::state::Prompt),
    /// "Unsaved changes: save, discard or cancel?" before `Pending`.
    Unsaved(Pending),
    /// "Replace this existing file?" before saving to it.
    Overwrite(PathBuf),
    /// "This folder holds another mission's report: a fresh folder, or write into it anyway?"
    ExportOccupied {
        /// The folder asked for.
        dir: PathBuf,
        /// The other mission's name and file.
        other: (String, String),
        /// The fresh folder offered instead.
        fresh: PathBuf,
    },
    /// "A recovery file holds unsaved edits of this mission: restore, delete or keep it?"
    Recovery(PathBuf),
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
    /// The command panel's scroll position.
    pub command: CommandView,
    /// The motion, passes and path of the target pointed at at the preview time.
    pub track: Track,
    /// The timeline panel's cursor and the timeline as last checked.
    pub timeline: TimelineView,
    /// Each kind's coordinates last seen, for switching back.
    pub remembered: Remembered,
    /// Earlier versions, newest last, each with what the edit from it did.
    pub undo: Vec<(Mission, String)>,
    /// Undone versions, newest last, each with what redoing it does.
    pub redo: Vec<(Mission, String)>,
    /// Selected satellite index; `mission.satellites.len()` is the target.
    pub selected: usize,
    /// The panel arrows act on.
    pub focus: Focus,
    /// Index into [`STEPS_M`].
    pub step: usize,
    /// The geometry view's projection and zoom.
    pub geometry: GeometryView,
    /// The screen shown.
    pub screen: Screen,
    /// What is drawn over it.
    pub overlay: Overlay,
    /// The background simulation.
    pub run: RunStatus,
    /// The last run and the results table's order and scroll position.
    pub results: ResultsView,
    /// The sensors list's cursor (`m`).
    pub sensors_list: SensorsList,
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
        app.geometry.fit_target = !app.target_is_far();
        app
    }

    fn blank(mission: Mission, path: Option<PathBuf>) -> App {
        let mut timeline = TimelineView::default();
        timeline.refresh(&mission);
        let track = Track::of(&mission, timeline.target_at(0.0));
        let mut remembered = Remembered::default();
        remembered.keep(
            mission
                .targets()
                .get(track.target)
                .unwrap_or(mission.target()),
        );
        let mut budget = BudgetPreview::default();
        budget.refresh(&mission, 0);
        let export_dir = crate::report::folder::default_for(path.as_deref());
        App {
            preview: Preview::of(&mission, &track, &timeline, 0.0),
            preview_t_s: 0.0,
            budget,
            command: CommandView::default(),
            track,
            timeline,
            remembered,
            saved: mission.clone(),
            mission,
            path,
            undo: Vec::new(),
            redo: Vec::new(),
            selected: 0,
            focus: Focus::Table,
            step: DEFAULT_STEP,
            geometry: GeometryView::default(),
            screen: Screen::Editor,
            overlay: Overlay::None,
            run: RunStatus::Idle,
            results: ResultsView::default(),
            sensors_list: SensorsList::default(),
            export_dir,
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
            None => self.target().name.clone(),
        }
    }

    /// The index of the target the workbench shows and edits: of several, the one pointed at
    /// at the preview time (the timeline's active entry's), else the first.
    pub fn target_index(&self) -> usize {
        self.track.target
    }

    /// The target the workbench shows and edits ([`App::target_index`]).
    pub fn target(&self) -> &Target {
        self.mission
            .targets()
            .get(self.target_index())
            .unwrap_or(self.mission.target())
    }

    /// How reports and the title name the mission file.
    pub fn label(&self) -> String {
        match &self.path {
            Some(p) => p.display().to_string(),
            None => crate::mission::builtin::LABEL.to_string(),
        }
    }

    pub(super) fn selected_position(&self) -> [f64; 3] {
        match self.mission.satellites.get(self.selected) {
            Some(s) => s.position_m,
            None => self.target().position_m.unwrap_or_default(),
        }
    }

    pub(super) fn info(&mut self, text: impl Into<String>) {
        self.message = Some((Level::Info, text.into()));
    }

    pub(super) fn error(&mut self, text: impl Into<String>) {
        self.message = Some((Level::Error, text.into()));
    }

    /// The target's kind.
    pub fn target_kind(&self) -> Kind {
        Kind::of(self.target())
    }
}
