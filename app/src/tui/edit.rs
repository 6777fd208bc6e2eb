//! The edits of the mission: undo, the preview time, positions, the target and its kind,
//! sensing and the sensors' fields, adding a satellite. Each is a method of [`App`] that the
//! update and the prompts call; each keeps the preview up to date. Of several targets, the one
//! edited is the one shown: pointed at at the preview time ([`App::target_index`]).
//!
//! **Units.** Positions in LVLH metres (+y radial out, +z orbit normal, +x = y × z), the
//! preview time in seconds from the epoch within `[0, sim.duration_s]`. **Limits.** A value is
//! applied only if `Mission::check` and the check of the timeline
//! (`Mission::timeline_entries`, [`super::timeline`]) accept it; undo remembers [`UNDO_DEPTH`]
//! edits.

use super::app::{App, FAR_TARGET};
use super::format::{seconds, site_text, triple_text};
use super::preview::Preview;
use super::sensor_fields::SensorField;
use super::track::{self, Kind, Track};
use crate::mission::{Estimator, Mission, Satellite, Sensing};
use boresight_core::planner::Aim;
use boresight_core::scenario::ScenarioError;

/// How many edits undo remembers.
pub const UNDO_DEPTH: usize = 500;

/// The preview time's step when the mission's output interval is not usable \[s\].
pub const DEFAULT_TIME_STEP_S: f64 = 10.0;

/// How many small steps `<` and `>` take at once.
pub const LARGE_TIME_STEPS: f64 = 10.0;

impl App {
    /// Whether the target is more than [`FAR_TARGET`] formation radii from the centroid.
    pub(super) fn target_is_far(&self) -> bool {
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

    /// Applies an edit to the mission, remembering the old one for undo with `what` it did
    /// (`moved A to (1, 2, 3) m`), which undo and redo name.
    pub(super) fn edit(&mut self, what: &str, change: impl FnOnce(&mut Mission)) {
        let before = self.mission.clone();
        change(&mut self.mission);
        if self.mission == before {
            return;
        }
        self.undo.push((before, what.to_string()));
        if self.undo.len() > UNDO_DEPTH {
            self.undo.remove(0);
        }
        self.redo.clear();
        self.refresh();
    }

    /// Goes back (or forward) to `step`'s mission, keeping the one left on the other stack
    /// (`other`: redo for an undo, undo for a redo); returns what the step's edit did.
    pub(super) fn restore(
        &mut self,
        (mission, what): (Mission, String),
        other: fn(&mut App) -> &mut Vec<(Mission, String)>,
    ) -> String {
        let left = std::mem::replace(&mut self.mission, mission);
        other(self).push((left, what.clone()));
        self.refresh();
        what
    }

    /// Applies `change` if the core's checks (the mission's, then its timeline's) accept the
    /// mission so changed, or fail it only as the mission failed already; `Err` is the check's
    /// message (naming the field and the value) and the mission is left as it was. On success
    /// the status line says `what` was done. Every prompt's edit and every edit of the
    /// timeline goes through here, so every one is refused the same way, inside its prompt or
    /// on the status line.
    pub(super) fn checked_edit(
        &mut self,
        what: &str,
        change: impl FnOnce(&mut Mission),
    ) -> Result<(), String> {
        let mut candidate = self.mission.clone();
        change(&mut candidate);
        if let Err(e) = self.verdict(&candidate)
            && self.current_problem().as_ref() != Some(&e)
        {
            return Err(e.to_string());
        }
        self.edit(what, |m| *m = candidate);
        self.info(format!("{what} · u undoes"));
        Ok(())
    }

    /// What the core says of `mission`: its check, then its timeline's.
    fn verdict(&mut self, mission: &Mission) -> Result<(), ScenarioError> {
        mission.check()?;
        self.timeline.check(mission).map(drop)
    }

    /// Why the mission being edited fails [`App::verdict`], if it does.
    fn current_problem(&self) -> Option<ScenarioError> {
        self.mission
            .check()
            .err()
            .or_else(|| self.timeline.problem().cloned())
    }

    /// Re-checks the timeline, recomputes the preview (and the track of the target pointed at
    /// if that target or its fields changed), and keeps the selection and the preview time in
    /// range.
    pub(super) fn refresh(&mut self) {
        self.selected = self.selected.min(self.mission.satellites.len());
        self.timeline.refresh(&self.mission);
        if self.focus == super::app::Focus::Timeline && !self.timeline_shown() {
            self.focus = super::app::Focus::Table;
        }
        self.preview_t_s = self.clamped_time(self.preview_t_s);
        self.follow_target();
    }

    /// The track of the target pointed at at the preview time and the preview there.
    fn follow_target(&mut self) {
        let t = self.preview_t_s;
        let before = self.track.target;
        self.track.update(&self.mission, self.timeline.target_at(t));
        // What a switch of kind returns to is this target's.
        if self.track.target != before {
            self.remembered = track::Remembered::default();
        }
        self.remembered.keep(&self.target().clone());
        self.preview = Preview::of(&self.mission, &self.track, &self.timeline, t);
    }

    /// `t_s` within the run, `[0, sim.duration_s]`.
    pub(super) fn clamped_time(&self, t_s: f64) -> f64 {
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
    pub(super) fn set_time(&mut self, t_s: f64) {
        let t = self.clamped_time(t_s);
        self.preview_t_s = t;
        self.follow_target();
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
            (Kind::Lvlh, _) if !self.timeline_shown() => {
                text.push_str(" · the target is fixed in LVLH: the plan is the same at every t")
            }
            _ => {}
        }
        if self.timeline_shown() {
            text.push_str(&format!(" · {}", self.pointing_text(t)));
        }
        self.info(text);
    }

    /// The satellites' centroid in LVLH \[m\] (the planner's X).
    pub(super) fn centroid_h_m(&self) -> nalgebra::Vector3<f64> {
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
    pub(super) fn next_target_kind(&mut self) {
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
        let i = self.target_index();
        // Of several targets, the timeline names this one: it keeps its name and priority.
        let keeps_name = self.timeline_shown();
        let target = crate::mission::Target {
            priority: self.target().priority,
            name: if keeps_name {
                self.target().name.clone()
            } else {
                target.name
            },
            ..target
        };
        let what = target_text(&target);
        self.edit(&format!("target: {} {what}", kind.name()), |m| {
            set_nth_target(m, i, target)
        });
        // The view starts over as on opening: zoomed on the formation if the target is far.
        self.geometry.fit_target = !self.target_is_far();
        self.info(format!(
            "target: {} {what} ({whence}) · c edits · u undoes",
            kind.name()
        ));
    }

    /// Whether the run can start: the plan at t = 0 (what the run starts from), which is the
    /// preview's at t = 0 and otherwise planned again.
    pub(super) fn start_plan(&self) -> Result<(), String> {
        // The scenario plans the first target at t = 0, whichever the timeline starts on.
        if self.preview_t_s == 0.0 && self.track.target == 0 {
            return self.preview.plan.as_ref().map(drop).map_err(Clone::clone);
        }
        let first;
        let track = if self.track.target == 0 {
            &self.track
        } else {
            first = Track::of(&self.mission, 0);
            &first
        };
        Preview::of(&self.mission, track, &self.timeline, 0.0)
            .plan
            .map(drop)
    }

    /// A typed preview time: seconds (a trailing `s` allowed), or `aN`, `mN`, `lN` for pass
    /// N's AOS, maximum elevation or LOS.
    pub(super) fn parse_time(&self, text: &str) -> Result<f64, String> {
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
    pub(super) fn set_target(&mut self, target: crate::mission::Target) -> Result<(), String> {
        let what = format!("target: {}", target_text(&target));
        let i = self.target_index();
        self.checked_edit(&what, |m| set_nth_target(m, i, target))
    }

    /// Moves the selection to `p` \[m\] if the check accepts it; `Err` says why not (a target
    /// that is not fixed in LVLH has no position to type).
    pub(super) fn set_position(&mut self, p: [f64; 3]) -> Result<(), String> {
        if self.target_selected() && self.target_kind() != Kind::Lvlh {
            return Err(match self.target_kind() {
                Kind::Ground => {
                    "the target is a ground site: c types its latitude, longitude and altitude (K switches its kind)"
                }
                _ => "the target is a star: c types its right ascension and declination (K switches its kind)",
            }
            .to_string());
        }
        let i = self.selected;
        let target = self.target_index();
        let what = format!("moved {} to ({}) m", self.selected_name(), triple_text(p));
        self.checked_edit(&what, |m| match m.satellites.get_mut(i) {
            Some(s) => s.position_m = p,
            None => {
                if let Some(t) = m.targets_mut().get_mut(target)
                    && t.position_m.is_some()
                {
                    t.position_m = Some(p);
                }
            }
        })
    }

    /// Switches what the controllers use: `Estimated` becomes `Ideal` (the sensors stay, so
    /// switching back flies on them again), `Ideal` becomes `Estimated`, adding seed 2's
    /// sensors and the default estimator when the mission has no sensors. One edit (undo,
    /// `[modified]`); `sensing` is written as the file had it when that means the same.
    pub(super) fn toggle_sensing(&mut self) {
        let to = match self.mission.sensing_mode() {
            Sensing::Estimated => Sensing::Ideal,
            Sensing::Ideal => Sensing::Estimated,
        };
        let added = to == Sensing::Estimated && self.mission.sensors.is_none();
        let saved_sensing = self.saved.sensing;
        self.edit(&format!("sensing: {to:?}"), |m| {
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
    pub(super) fn set_sensor(&mut self, field: SensorField, v: &[f64]) -> Result<(), String> {
        let Some(mut sensors) = self.mission.sensors.clone() else {
            return Err("the mission has no sensors (E adds seed 2's)".into());
        };
        field.set(&mut sensors, v);
        let what = format!(
            "{} = {} {}",
            field.path(),
            field.text(&sensors),
            field.unit()
        );
        self.checked_edit(&what, |m| m.sensors = Some(sensors))
    }

    pub(super) fn add_satellite(&mut self) {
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
        self.edit(&format!("added {name}"), |m| m.satellites.insert(at, sat));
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
pub(super) fn new_position(mission: &Mission, selected: usize) -> [f64; 3] {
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

/// Replaces `mission`'s target `i` by `target` (its first if there is no such target).
pub(super) fn set_nth_target(mission: &mut Mission, i: usize, target: crate::mission::Target) {
    match mission.targets_mut().get_mut(i) {
        Some(t) => *t = target,
        None => *mission.target_mut() = target,
    }
}

/// How the status line names a target's coordinates.
pub(super) fn target_text(t: &crate::mission::Target) -> String {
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
