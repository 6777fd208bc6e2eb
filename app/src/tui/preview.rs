//! The planner's answer for the mission being edited at the preview time ([`Preview`]), which
//! the satellite table, the command panel and the geometry view all draw. With several targets
//! it is the plan for the one pointed at then: the timeline's active entry's target
//! ([`TimelineView::target_at`], the track the caller keeps of it), planned from where the
//! satellites are written, as for one target.
//!
//! **Units.** Positions in LVLH metres, the elevation in radians, ranges in metres, the time in
//! seconds from the epoch. **Limits.** Never fails: what cannot be planned is an inline error.

use super::timeline::state::TimelineView;
use super::track::Track;
use crate::mission::Mission;
use boresight_core::control;
use boresight_core::planner::{self, Aim, Plan};
use boresight_core::scenario::ScenarioError;

/// The planner's answer for the mission being edited at the preview time, recomputed after
/// every change and every step of the time.
#[derive(Clone, Debug)]
pub struct Preview {
    /// The target planned for (an index into `Mission::targets`): the one pointed at at the
    /// preview time.
    pub target: usize,
    /// The plan for the target where it is at the preview time (`Mission::plan_at`), or why
    /// there is none (inline error).
    pub plan: Result<Plan, String>,
    /// The target at the preview time, if the orbit and the target are usable.
    pub aim: Option<Aim>,
    /// A ground site's elevation of the chief at the preview time \[rad\].
    pub elevation_rad: Option<f64>,
    /// The range from a site (or an LVLH point) to the chief at the preview time \[m\].
    pub range_m: Option<f64>,
    /// Field problems that would stop a run (for example an invalid inertia, or a timeline
    /// entry outside its target's windows).
    pub problem: Option<String>,
    /// Warnings: eq 40 failing for the gains and a satellite's inertia.
    pub warnings: Vec<String>,
    /// The satellite (index) each of `warnings` is about, in the same order.
    pub warned: Vec<usize>,
}

impl Preview {
    /// Plans `mission` for the target pointed at at `t_s` on `track` (that target's motion,
    /// built for the mission's orbit and target: [`TimelineView::target_at`]'s) and checks its
    /// gains, its fields and (`timeline`, as last checked) its timeline; never fails.
    pub fn of(mission: &Mission, track: &Track, timeline: &TimelineView, t_s: f64) -> Preview {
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
        let problem = match mission
            .check()
            .err()
            .or_else(|| timeline.problem().cloned())
        {
            Some(ScenarioError::Field { field, message }) => Some(format!("{field}: {message}")),
            _ => None,
        };
        let kq = mission.control.kq;
        let (warned, warnings) = if mission.control.attitude {
            mission
                .satellites
                .iter()
                .enumerate()
                .filter(|(_, s)| !control::eq40_holds(&s.inertia_kg_m2, &kq))
                .map(|(i, s)| {
                    (i, format!(
                        "eq 40 fails for {}: (J2−J3)/kq1 + (J3−J1)/kq2 + (J1−J2)/kq3 = {:.4e} s² ≠ 0 (equal kq satisfy it)",
                        s.name,
                        control::eq40_residual(&s.inertia_kg_m2, &kq)
                    ))
                })
                .unzip()
        } else {
            (Vec::new(), Vec::new())
        };
        Preview {
            target: track.target,
            plan,
            aim,
            elevation_rad,
            range_m,
            problem,
            warnings,
            warned,
        }
    }
}
