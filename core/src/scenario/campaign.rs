//! The timeline of a mission with several targets, checked and planned once before the run:
//! every target's windows, the entries (`Auto`'s optimum or the `Manual` ones, checked), the
//! slews between them, and each satellite's guidance for each entry (DESIGN.md §10).
//!
//! **Units.** Seconds; attitudes as `D = dcm_hb` (body → LVLH).
//!
//! **Slew times.** Between the command for target `j` at `t_j` and for target `i` at `t_i`,
//! each satellite turns by the angle θ about the body axis `â` of `D_jᵀ D_i`; the timeline
//! needs the slowest satellite's rest-to-rest time at its torque limit
//! ([`crate::flight::rest_to_rest_s`], the planner's eigen-axis slew timed as the workbench
//! times it). The commands compared are those of the `Attitude`
//! structure from where each satellite is after the first manoeuvre (each boresight turned
//! onto the target from there by the minimal rotation); a structure that moves the formation
//! changes the positions by tens of metres, and the angles by parallax only.
//!
//! **Windows** are [`crate::target::TargetMotion::windows`], cut to `[maneuver_s, duration]`
//! for `Auto` (the formation is built first).
//!
//! **Editing.** The windows depend on the orbit, the targets and the run only, and the check
//! of the entries needs them and the slew times alone: an editor computes the windows once
//! ([`Mission::timeline_windows`]) and re-checks each edit of the timeline with
//! [`Mission::timeline_entries`] (the same entries and located errors as `Scenario::new`,
//! without flying them); [`Mission::timeline_slew_s`] is the slew time it checks with.
//!
//! **Auto leaves the flight's whole transition** between its entries: the slew at
//! [`flight::SLEW_TORQUE_SHARE`] of the torque limit and the attitude loop's settling after
//! it. A `Manual` timeline is refused only when the rest-to-rest slew itself does not fit; a
//! shorter gap than the flight's transition starts its entry before the loop has settled.
//!
//! **Limits.** `Auto` uses each window whole, as one entry (the problem the DP solves
//! exactly); the formation's structure of every `Auto` entry is `guidance.structure`, a
//! `FixedAt` one planned for the middle of each entry.

use super::error::{FieldPath, ScenarioError};
use super::schema::{Mission, Timeline as TimelineSpec};
use crate::flight::{self, Entry, SatFlight, Timeline};
use crate::guidance::{Motion, SatGuidance, Structure};
use crate::planner::{self, SatelliteSpec};
use crate::schedule::{self, Slot, Violation, Window};
use crate::target::TargetMotion;
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;

/// The planned campaign: the windows, the timeline and every satellite's flight.
#[derive(Clone, Debug, PartialEq)]
pub struct Campaign {
    /// Every target's windows, in mission order \[s\].
    pub windows: Vec<Vec<(f64, f64)>>,
    /// The timeline flown.
    pub timeline: Arc<Timeline>,
    /// Each satellite's flight, in mission order.
    pub flights: Vec<SatFlight>,
}

/// Every satellite's attitude (body → LVLH) at one instant.
type Attitudes = Vec<Matrix3<f64>>;

fn bad(field: FieldPath, message: String) -> ScenarioError {
    ScenarioError::Field { field, message }
}

/// The body → LVLH attitude of an attitude quaternion LVLH → body.
fn dcm_hb(q: &crate::attitude::Quat) -> Matrix3<f64> {
    q.attitude_matrix().transpose()
}

/// Plans `mission`'s campaign over its `targets` (their motions, in mission order), or `None`
/// for a single target with no timeline, or an `Auto` timeline with no window in the run (the
/// whole run on the first target, as guidance flies it alone).
pub fn plan(
    mission: &Mission,
    targets: &[TargetMotion],
    first_positions: &[Vector3<f64>],
) -> Result<Option<Campaign>, ScenarioError> {
    if spec(mission, targets.len()).is_none() {
        return Ok(None);
    }
    let windows = mission.timeline_windows(targets);
    let Some(entries) = entries(mission, targets, &windows, first_positions)? else {
        return Ok(None);
    };
    let max_torque = max_torque_nm(mission);
    let flights = fly(mission, targets, &entries, max_torque)?;
    Ok(Some(Campaign {
        windows,
        timeline: flights.0,
        flights: flights.1,
    }))
}

impl Mission {
    /// Every target's windows over the run, in mission order \[s\]: each of `targets` (this
    /// mission's, [`Mission::target_motions`]) over `[0, sim.duration_s]`, as
    /// [`Campaign::windows`] holds them. They depend on the orbit, the targets and the run
    /// only, so an editor computes them once and keeps them across edits of the timeline.
    pub fn timeline_windows(&self, targets: &[TargetMotion]) -> Vec<Vec<(f64, f64)>> {
        let duration = self.sim.duration_s;
        targets
            .iter()
            .map(|t| {
                t.windows(duration)
                    .iter()
                    .map(|w| (w.start_s, w.end_s))
                    .collect()
            })
            .collect()
    }

    /// The timeline's entries as [`super::Scenario::new`] plans them, with its located errors:
    /// `Auto`'s optimum, or the `Manual` entries checked against `windows` (this mission's
    /// [`Mission::timeline_windows`] for `targets`), each other and the slews between them;
    /// `None` for one target without a timeline. Only the timeline is checked (not the rest
    /// of the mission, [`Mission::check`]'s, nor each entry's formation as flown), so an
    /// editor can re-check an edit of the timeline at once: the cost is the first
    /// manoeuvre's plan and, per pair of consecutive entries (for `Auto`, of windows), one
    /// attitude command and one slew time per satellite.
    pub fn timeline_entries(
        &self,
        targets: &[TargetMotion],
        windows: &[Vec<(f64, f64)>],
    ) -> Result<Option<Vec<Entry>>, ScenarioError> {
        // No target at all is `Mission::check`'s error.
        if targets.is_empty() || spec(self, targets.len()).is_none() {
            return Ok(None);
        }
        entries(self, targets, windows, &self.first_positions(targets)?)
    }

    /// The slew time the timeline check needs between pointing at target `from.0` at
    /// `from.1` and at target `to.0` at `to.1` \[s\] (target indices into `targets`, this
    /// mission's motions; the slowest satellite's rest-to-rest time at its torque limit, as
    /// [`Mission::timeline_entries`] takes it between consecutive entries).
    pub fn timeline_slew_s(
        &self,
        targets: &[TargetMotion],
        from: (usize, f64),
        to: (usize, f64),
    ) -> Result<f64, ScenarioError> {
        let first = self.first_positions(targets)?;
        let slews = Slews::new(self, targets, &first);
        Ok(slews.between(&slews.pointing(from.0, from.1), &slews.pointing(to.0, to.1)))
    }

    /// Where each satellite is after the first manoeuvre, as `Scenario::new` flies it: where
    /// it starts with the `Attitude` structure, else after the structure rotation for the
    /// first target (at `FixedAt`'s instant if it moves, else at t = 0).
    fn first_positions(
        &self,
        targets: &[TargetMotion],
    ) -> Result<Vec<Vector3<f64>>, ScenarioError> {
        let specs = self.satellite_specs();
        let first = match (targets.first(), self.guidance.structure) {
            (None, _) | (_, Structure::Attitude) => {
                return Ok(specs.iter().map(|s| s.r_h_m).collect());
            }
            (Some(first), _) => first,
        };
        let at = match (first.moves(), self.guidance.structure) {
            (true, Structure::FixedAt { t_s }) => t_s,
            _ => 0.0,
        };
        Ok(planner::plan_any_towards(&specs, &first.aim(at))
            .map_err(ScenarioError::Geometry)?
            .satellites
            .iter()
            .map(|s| s.r_after_h_m)
            .collect())
    }
}

/// The timeline as written, or `Auto` for several targets without one; `None` for one target
/// without a timeline.
fn spec(mission: &Mission, targets: usize) -> Option<TimelineSpec> {
    match &mission.timeline {
        None if targets == 1 => None,
        None => Some(TimelineSpec::Auto),
        Some(t) => Some(t.clone()),
    }
}

/// The torque limit every slew time is taken at \[N·m\].
fn max_torque_nm(mission: &Mission) -> f64 {
    mission
        .control
        .max_torque_nm
        .min(mission.wheel_max_torque_nm())
}

/// The slew times the timeline is checked with: each satellite's attitude-only command for a
/// target at an instant, from where the first manoeuvre leaves it, and the slowest
/// satellite's rest-to-rest time between two such commands at its torque limit.
struct Slews<'a> {
    targets: &'a [TargetMotion],
    /// Each satellite's position after the first manoeuvre and its initial attitude.
    references: Vec<(Vector3<f64>, Matrix3<f64>)>,
    inertia: Vec<[f64; 3]>,
    max_torque: f64,
    /// The settling the flight leaves after a slew \[s\] ([`settle_s`]).
    settle: f64,
}

impl<'a> Slews<'a> {
    fn new(
        mission: &Mission,
        targets: &'a [TargetMotion],
        first_positions: &[Vector3<f64>],
    ) -> Self {
        Slews {
            targets,
            references: mission
                .satellites
                .iter()
                .zip(first_positions)
                .map(|(s, r)| (*r, dcm_hb(&s.attitude())))
                .collect(),
            inertia: mission.satellites.iter().map(|s| s.inertia_kg_m2).collect(),
            max_torque: max_torque_nm(mission),
            settle: settle_s(mission),
        }
    }

    /// Each satellite's attitude-only command for target `j` at `t`.
    fn pointing(&self, j: usize, t: f64) -> Attitudes {
        let state = self.targets[j].state(t);
        self.references
            .iter()
            .map(|(r, d)| flight::command_at(&SatGuidance::attitude_only(r, d), t, &state).1)
            .collect()
    }

    /// The slowest satellite's rest-to-rest time from attitudes `a` to `b` \[s\].
    fn between(&self, a: &[Matrix3<f64>], b: &[Matrix3<f64>]) -> f64 {
        slowest(a, b, &self.inertia, |da, db, j| {
            flight::rest_to_rest_s(da, db, j, self.max_torque)
        })
    }

    /// The whole transition the flight flies from attitudes `a` to `b` \[s\]: the slowest
    /// satellite's quintic slew at [`flight::SLEW_TORQUE_SHARE`] of its torque limit, then the
    /// settling.
    fn flown(&self, a: &[Matrix3<f64>], b: &[Matrix3<f64>]) -> f64 {
        slowest(a, b, &self.inertia, |da, db, j| {
            flight::quintic_slew_s(da, db, j, self.max_torque * flight::SLEW_TORQUE_SHARE)
        }) + self.settle
    }
}

/// The largest `time(a_i, b_i, J_i)` over the satellites: the slowest one's slew from
/// attitudes `a` to `b` \[s\].
fn slowest(
    a: &[Matrix3<f64>],
    b: &[Matrix3<f64>],
    inertia: &[[f64; 3]],
    time: impl Fn(&Matrix3<f64>, &Matrix3<f64>, &[f64; 3]) -> f64,
) -> f64 {
    a.iter()
        .zip(b)
        .zip(inertia)
        .map(|((da, db), j)| time(da, db, j))
        .fold(0.0, f64::max)
}

/// The entries of `mission`'s timeline ([`Mission::timeline_entries`]), from where the
/// satellites are after the first manoeuvre.
fn entries(
    mission: &Mission,
    targets: &[TargetMotion],
    windows: &[Vec<(f64, f64)>],
    first_positions: &[Vector3<f64>],
) -> Result<Option<Vec<Entry>>, ScenarioError> {
    let Some(spec) = spec(mission, targets.len()) else {
        return Ok(None);
    };
    let duration = mission.sim.duration_s;
    let slews = Slews::new(mission, targets, first_positions);
    let pointing = |j: usize, t: f64| slews.pointing(j, t);
    let slew_between = |a: &[Matrix3<f64>], b: &[Matrix3<f64>]| slews.between(a, b);
    let structure = mission.guidance.structure;
    let entries: Vec<Entry> = match &spec {
        TimelineSpec::Auto => {
            let start = mission.maneuver_s.min(duration);
            let all: Vec<Window> = windows
                .iter()
                .enumerate()
                .flat_map(|(target, ws)| {
                    ws.iter().filter_map(move |&(a, b)| {
                        let a = a.max(start);
                        (b > a).then_some(Window {
                            target,
                            start_s: a,
                            end_s: b,
                        })
                    })
                })
                .collect();
            let ends: Vec<[Attitudes; 2]> = all
                .iter()
                .map(|w| {
                    // Into a window: its command where the slew ends, the settling before it.
                    [
                        pointing(w.target, (w.start_s - slews.settle).max(0.0)),
                        pointing(w.target, w.end_s),
                    ]
                })
                .collect();
            let index = |w: &Window| {
                all.iter()
                    .position(|x| x == w)
                    .expect("a window of the list")
            };
            let (chosen, _) = schedule::best_timeline(
                &all,
                |w| targets_priority(mission, w.target) * (w.end_s - w.start_s),
                |a, b| slews.flown(&ends[index(a)][1], &ends[index(b)][0]),
            );
            // A held structure is planned for each entry's own middle.
            chosen
                .into_iter()
                .map(|k| Entry {
                    target: all[k].target,
                    from_s: all[k].start_s,
                    to_s: all[k].end_s,
                    structure: match structure {
                        Structure::FixedAt { .. } => Structure::FixedAt {
                            t_s: 0.5 * (all[k].start_s + all[k].end_s),
                        },
                        s => s,
                    },
                })
                .collect()
        }
        TimelineSpec::Manual(list) => {
            let field = FieldPath::field("timeline");
            let mut entries = Vec::with_capacity(list.len());
            for (k, e) in list.iter().enumerate() {
                let at = field.index(k);
                let Some(target) = mission.targets().iter().position(|t| t.name == e.target) else {
                    let names: Vec<String> = mission
                        .targets()
                        .iter()
                        .map(|t| format!("\"{}\"", t.name))
                        .collect();
                    return Err(bad(
                        at.key("target"),
                        format!(
                            "no target is named \"{}\"; expected one of {}",
                            e.target,
                            names.join(", ")
                        ),
                    ));
                };
                for (key, v) in [("from_s", e.from_s), ("to_s", e.to_s)] {
                    if !v.is_finite() || v < 0.0 {
                        return Err(bad(at.key(key), format!("expected a time ≥ 0 s, got {v}")));
                    }
                }
                entries.push(Entry {
                    target,
                    from_s: e.from_s,
                    to_s: e.to_s,
                    structure: e.structure.unwrap_or(structure),
                });
            }
            let slots: Vec<Slot> = entries
                .iter()
                .map(|e| Slot {
                    target: e.target,
                    from_s: e.from_s,
                    to_s: e.to_s,
                })
                .collect();
            let all: Vec<Window> = windows
                .iter()
                .enumerate()
                .flat_map(|(target, ws)| {
                    ws.iter().map(move |&(a, b)| Window {
                        target,
                        start_s: a,
                        end_s: b,
                    })
                })
                .collect();
            let violations = schedule::check_manual(&slots, &all, |a, b| {
                slew_between(&pointing(a.target, a.to_s), &pointing(b.target, b.from_s))
            });
            if let Some(&(k, v)) = violations.first() {
                let at = field.index(k);
                let e = &list[k];
                let (key, message) = match v {
                    Violation::Empty => (
                        "to_s",
                        format!("expected to_s > from_s, got {} ≤ {}", e.to_s, e.from_s),
                    ),
                    Violation::OutsideWindows => (
                        "from_s",
                        format!(
                            "[{}, {}] s is outside every window of \"{}\" ({})",
                            e.from_s,
                            e.to_s,
                            e.target,
                            list_windows(&windows[entries[k].target])
                        ),
                    ),
                    Violation::Overlaps { previous } => (
                        "from_s",
                        format!(
                            "starts at {} s, before timeline[{previous}] ends at {} s; expected entries in time order without overlaps",
                            e.from_s, list[previous].to_s
                        ),
                    ),
                    Violation::SlewDoesNotFit {
                        previous,
                        needed_s,
                        available_s,
                    } => (
                        "from_s",
                        format!(
                            "the slew from \"{}\" needs {needed_s:.1} s (the slowest satellite at its torque limit) but timeline[{previous}] ends {available_s:.1} s before this entry starts",
                            list[previous].target
                        ),
                    ),
                };
                return Err(bad(at.key(key), message));
            }
            entries
        }
    };
    if entries.is_empty() {
        if matches!(spec, TimelineSpec::Manual(_)) {
            return Err(bad(
                FieldPath::field("timeline"),
                "expected at least one entry in a Manual timeline, got none".into(),
            ));
        }
        // No window in the run (after the manoeuvre): the first target over the whole run,
        // as with one target; the scenario warns.
        return Ok(None);
    }
    Ok(Some(entries))
}

/// The settling the flight leaves after a slew: [`flight::SETTLE_TIME_CONSTANTS`] of the
/// slowest time constant of any satellite's attitude loop about any axis \[s\].
fn settle_s(mission: &Mission) -> f64 {
    mission
        .satellites
        .iter()
        .flat_map(|s| {
            (0..3).map(|a| {
                flight::loop_time_constant_s(
                    s.inertia_kg_m2[a],
                    mission.control.kq[a],
                    mission.control.kw[a],
                )
            })
        })
        .fold(0.0, f64::max)
        * flight::SETTLE_TIME_CONSTANTS
}

fn targets_priority(mission: &Mission, i: usize) -> f64 {
    mission.targets()[i].priority()
}

fn list_windows(ws: &[(f64, f64)]) -> String {
    if ws.is_empty() {
        return "it has none".into();
    }
    let shown: Vec<String> = ws
        .iter()
        .take(6)
        .map(|(a, b)| format!("[{a:.1}, {b:.1}]"))
        .collect();
    let more = if ws.len() > 6 {
        format!(" and {} more", ws.len() - 6)
    } else {
        String::new()
    };
    format!("its windows are {}{more}", shown.join(", "))
}

/// Each satellite's guidance for each entry, built in time order from where the entry before
/// leaves the formation, and the slews between them.
fn fly(
    mission: &Mission,
    targets: &[TargetMotion],
    entries: &[Entry],
    max_torque: f64,
) -> Result<(Arc<Timeline>, Vec<SatFlight>), ScenarioError> {
    let n = mission.satellites.len();
    let mut legs: Vec<Vec<SatGuidance>> = vec![Vec::with_capacity(entries.len()); n];
    let mut held: Vec<Vec<(Vector3<f64>, Matrix3<f64>)>> = vec![Vec::new(); n];
    let mut slews = vec![0.0; entries.len()];
    let mut starts: Vec<(Vector3<f64>, Matrix3<f64>)> = mission
        .satellites
        .iter()
        .map(|s| (Vector3::from(s.position_m), dcm_hb(&s.attitude())))
        .collect();
    let settle = settle_s(mission);
    let inertia: Vec<[f64; 3]> = mission.satellites.iter().map(|s| s.inertia_kg_m2).collect();
    for (k, e) in entries.iter().enumerate() {
        let target = &targets[e.target];
        let clock = if k == 0 { 0.0 } else { entries[k - 1].to_s };
        let guidances = leg(mission, target, e, &starts)?;
        // The slew into entry k: the slowest satellite's quintic at SLEW_TORQUE_SHARE of its
        // torque limit, onto the command where the slew ends (a moving target keeps moving
        // while the loop settles): found from the command at the entry's start, then once
        // more at the slew's end that gives.
        if k > 0 {
            let from: Attitudes = starts.iter().map(|(_, d)| *d).collect();
            let turn_onto = |t: f64| {
                let state = target.state(t);
                let onto: Attitudes = guidances
                    .iter()
                    .map(|g| flight::command_at(&g.clone().starting_at(clock), t, &state).1)
                    .collect();
                slowest(&from, &onto, &inertia, |da, db, j| {
                    flight::quintic_slew_s(da, db, j, max_torque * flight::SLEW_TORQUE_SHARE)
                })
            };
            let first = turn_onto(e.from_s);
            let end = flight::slew_window(mission.timeline_idle, clock, e.from_s, first, settle).1;
            slews[k] = first.max(turn_onto(end));
        }
        let gap_start =
            flight::slew_window(mission.timeline_idle, clock, e.from_s, slews[k], settle).0;
        let end_state = target.state(e.to_s);
        for (i, g) in guidances.into_iter().enumerate() {
            let g = if k == 0 { g } else { g.starting_at(gap_start) };
            let at_end = flight::command_at(&g, e.to_s, &end_state);
            held[i].push(at_end);
            starts[i] = at_end;
            legs[i].push(g);
        }
    }
    let timeline = Arc::new(Timeline::new(
        entries.to_vec(),
        mission.timeline_idle,
        |k| (slews[k], settle),
    ));
    let flights = legs
        .into_iter()
        .zip(held)
        .map(|(legs, held)| SatFlight::Timeline {
            legs,
            held,
            timeline: timeline.clone(),
        })
        .collect();
    Ok((timeline, flights))
}

/// Every satellite's guidance for entry `e`, from `starts` (each satellite's position and
/// attitude where the entry before leaves it; the initial state for the first).
fn leg(
    mission: &Mission,
    target: &TargetMotion,
    e: &Entry,
    starts: &[(Vector3<f64>, Matrix3<f64>)],
) -> Result<Vec<SatGuidance>, ScenarioError> {
    if e.structure == Structure::Attitude {
        return Ok(starts
            .iter()
            .map(|(r, d)| SatGuidance::attitude_only(r, d))
            .collect());
    }
    let specs: Vec<SatelliteSpec> = mission
        .satellites
        .iter()
        .zip(starts)
        .map(|(s, (r, d))| SatelliteSpec {
            name: s.name.clone(),
            r_h_m: *r,
            q_bh: crate::attitude::Quat::from_attitude_matrix(&d.transpose()),
        })
        .collect();
    let at = match e.structure {
        Structure::FixedAt { t_s } => t_s,
        _ => e.from_s,
    };
    let plan =
        planner::plan_any_towards(&specs, &target.aim(at)).map_err(ScenarioError::Geometry)?;
    let motion = match (target.moves(), e.structure) {
        (false, _) => Motion::Still,
        (true, Structure::FixedAt { .. }) => Motion::Held,
        (true, _) if specs.len() == 1 => Motion::Held,
        (true, _) => Motion::Tracking,
    };
    Ok(specs
        .iter()
        .enumerate()
        .map(|(i, s)| SatGuidance::new(&plan, i, &s.r_h_m, motion, mission.maneuver_s))
        .collect())
}
