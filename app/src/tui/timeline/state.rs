//! The timeline panel's state ([`TimelineView`]): the target row and the entry under its
//! cursor, and the timeline as last checked: every target's motion and windows, computed once
//! for the fields they depend on (the orbit, the targets, the run's duration, the forces and
//! the step the chief is integrated with) and kept across every other edit, and what the core's
//! check of the entries ([`Mission::timeline_entries`]) said for the mission being edited.
//!
//! **Cost.** An edit of the timeline re-checks only the entries (the first manoeuvre's plan and
//! one attitude command and slew time per satellite and pair of consecutive entries); the
//! windows are computed again only when the targets, the orbit or the run change (a ground
//! site's passes are searched over the whole run then, as the run's check does).
//!
//! **Units.** Seconds from the epoch. **Limits.** Imports nothing of the workbench.

use crate::mission::{Mission, Orbit, PerturbationSettings, Target, Timeline};
use boresight_core::flight::{self, Entry};
use boresight_core::scenario::ScenarioError;
use boresight_core::target::TargetMotion;

/// The fields the windows depend on: the orbit, the targets, the duration, and the forces and
/// step the chief is integrated with.
type Key = (Orbit, Vec<Target>, f64, PerturbationSettings, f64);

/// What the check of a mission's timeline says: its entries (`None`: one target and no
/// timeline), or the located error.
pub type Verdict = Result<Option<Vec<Entry>>, ScenarioError>;

/// The timeline panel's cursor and the timeline as last checked.
#[derive(Clone, Debug)]
pub struct TimelineView {
    /// The target row under the cursor (an index into the mission's targets).
    pub row: usize,
    /// The selected entry (an index into [`TimelineView::entries`]).
    pub entry: usize,
    key: Option<Key>,
    /// Every target's motion over the run, in mission order, or why the orbit or the targets
    /// cannot place them.
    pub motions: Result<Vec<TargetMotion>, ScenarioError>,
    /// Every target's windows over the run \[s\], in mission order.
    pub windows: Vec<Vec<(f64, f64)>>,
    /// The last mission checked and its verdict (an edit's candidate, then the same mission
    /// once it is applied: checked once).
    last: Option<(Mission, Verdict)>,
    /// The verdict for the mission being edited.
    verdict: Verdict,
    /// The entries drawn and edited: the checked ones, or those written when the check fails.
    entries: Vec<Entry>,
    /// Which entry is active when ([`flight::Timeline::active`]), over `entries`.
    active: Option<flight::Timeline>,
}

impl Default for TimelineView {
    fn default() -> Self {
        TimelineView {
            row: 0,
            entry: 0,
            key: None,
            motions: Ok(Vec::new()),
            windows: Vec::new(),
            last: None,
            verdict: Ok(None),
            entries: Vec::new(),
            active: None,
        }
    }
}

impl TimelineView {
    /// The check of `mission`'s timeline against its targets' windows (computed again only if
    /// the fields they depend on changed), remembered for the next call with the same mission.
    pub fn check(&mut self, mission: &Mission) -> Verdict {
        // One target and no timeline: nothing to check, and no windows to search for.
        if mission.targets().len() <= 1 && mission.timeline.is_none() {
            return Ok(None);
        }
        if let Some((m, verdict)) = &self.last
            && m == mission
        {
            return verdict.clone();
        }
        let key: Key = (
            mission.orbit.clone(),
            mission.targets().to_vec(),
            mission.sim.duration_s,
            mission.perturbations,
            mission.sim.dt_s,
        );
        if self.key.as_ref() != Some(&key) {
            self.motions = mission.target_motions(mission.sim.duration_s);
            self.windows = match &self.motions {
                Ok(motions) => mission.timeline_windows(motions),
                Err(_) => Vec::new(),
            };
            self.key = Some(key);
        }
        let verdict = match &self.motions {
            Ok(motions) => mission.timeline_entries(motions, &self.windows),
            Err(e) => Err(e.clone()),
        };
        self.last = Some((mission.clone(), verdict.clone()));
        verdict
    }

    /// Checks `mission`, the one being edited, and keeps what the panel draws: the checked
    /// entries, or the ones written (whose targets exist) when the check fails.
    pub fn refresh(&mut self, mission: &Mission) {
        self.verdict = self.check(mission);
        self.entries = match (&self.verdict, &mission.timeline) {
            (Ok(entries), _) => entries.clone().unwrap_or_default(),
            (Err(_), Some(Timeline::Manual(list))) => list
                .iter()
                .filter_map(|e| {
                    let target = mission.targets().iter().position(|t| t.name == e.target)?;
                    Some(Entry {
                        target,
                        from_s: e.from_s,
                        to_s: e.to_s,
                        structure: e.structure.unwrap_or(mission.guidance.structure),
                    })
                })
                .collect(),
            (Err(_), _) => Vec::new(),
        };
        // Which target the formation points at when: it switches when an entry ends
        // (`NextTarget`) or when the next one starts (`HoldLast`); the slews are not drawn.
        self.active = (!self.entries.is_empty()).then(|| {
            flight::Timeline::new(self.entries.clone(), mission.timeline_idle, |_| (0.0, 0.0))
        });
        let targets = mission.targets().len();
        self.row = self.row.min(targets.saturating_sub(1));
        self.entry = self.entry.min(self.entries.len().saturating_sub(1));
    }

    /// The check's verdict for the mission being edited.
    pub fn verdict(&self) -> &Verdict {
        &self.verdict
    }

    /// Why the mission's timeline cannot be flown, if it cannot.
    pub fn problem(&self) -> Option<&ScenarioError> {
        self.verdict.as_ref().err()
    }

    /// The entries drawn and edited, in the order written (Auto's in time order).
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The entry active at `t_s` (the one pointed at, held after or turned to), if any.
    pub fn active_entry(&self, t_s: f64) -> Option<usize> {
        self.active.as_ref().map(|tl| tl.active(t_s))
    }

    /// The index of the target pointed at at `t_s`: the active entry's, else the first.
    pub fn target_at(&self, t_s: f64) -> usize {
        self.active_entry(t_s)
            .and_then(|k| self.entries.get(k))
            .map_or(0, |e| e.target)
    }
}
