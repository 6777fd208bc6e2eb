//! The timeline of a mission with several targets, checked and planned once before the run:
//! every target's windows, the entries (`Auto`'s optimum or the `Manual` ones, checked), the
//! slews between them, and each satellite's guidance for each entry (DESIGN.md §10).
//!
//! **Units.** Seconds; attitudes as `D = dcm_hb` (body → LVLH).
//!
//! **Slew times.** Between the command for target `j` at `t_j` and for target `i` at `t_i`,
//! each satellite turns by the angle θ about the body axis `â` of `D_jᵀ D_i`; the timeline
//! needs the slowest satellite's rest-to-rest time at its torque limit
//! ([`crate::flight::rest_to_rest_s`]). The commands compared are those of the `Attitude`
//! structure from where each satellite is after the first manoeuvre (each boresight turned
//! onto the target from there by the minimal rotation); a structure that moves the formation
//! changes the positions by tens of metres, and the angles by parallax only.
//!
//! **Windows** are [`crate::target::TargetMotion::windows`], cut to `[maneuver_s, duration]`
//! for `Auto` (the formation is built first).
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
    let spec = match &mission.timeline {
        None if targets.len() == 1 => return Ok(None),
        None => TimelineSpec::Auto,
        Some(t) => t.clone(),
    };
    let duration = mission.sim.duration_s;
    let windows: Vec<Vec<(f64, f64)>> = targets
        .iter()
        .map(|t| {
            t.windows(duration)
                .iter()
                .map(|w| (w.start_s, w.end_s))
                .collect()
        })
        .collect();
    let inertia: Vec<Vector3<f64>> = mission
        .satellites
        .iter()
        .map(|s| Vector3::from(s.inertia_kg_m2))
        .collect();
    let max_torque = mission
        .control
        .max_torque_nm
        .min(mission.wheel_max_torque_nm());
    // Each satellite's attitude-only command for target `j` at `t`.
    let references: Vec<(Vector3<f64>, Matrix3<f64>)> = mission
        .satellites
        .iter()
        .zip(first_positions)
        .map(|(s, r)| (*r, dcm_hb(&s.attitude())))
        .collect();
    let pointing = |j: usize, t: f64| -> Vec<Matrix3<f64>> {
        let state = targets[j].state(t);
        references
            .iter()
            .map(|(r, d)| flight::command_at(&SatGuidance::attitude_only(r, d), t, &state).1)
            .collect()
    };
    // The slowest satellite's rest-to-rest time at its torque limit (what a Manual timeline
    // must leave), or the whole transition the flight flies (what Auto leaves: the slew at
    // SLEW_TORQUE_SHARE of the limit, then the settling).
    let settle = settle_s(mission);
    let slew_between = |a: &[Matrix3<f64>], b: &[Matrix3<f64>], flown: bool| {
        let turn = a
            .iter()
            .zip(b)
            .zip(&inertia)
            .map(|((da, db), j)| {
                let (theta, axis) = flight::rotation_between(da, db);
                if flown {
                    flight::quintic_slew_s(theta, &axis, j, max_torque * flight::SLEW_TORQUE_SHARE)
                } else {
                    flight::rest_to_rest_s(theta, &axis, j, max_torque)
                }
            })
            .fold(0.0, f64::max);
        if flown { turn + settle } else { turn }
    };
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
                    [
                        pointing(w.target, (w.start_s - settle).max(0.0)),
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
                |a, b| slew_between(&ends[index(a)][1], &ends[index(b)][0], true),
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
                slew_between(
                    &pointing(a.target, a.to_s),
                    &pointing(b.target, b.from_s),
                    false,
                )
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
    let flights = fly(mission, targets, &entries, first_positions, max_torque)?;
    Ok(Some(Campaign {
        windows,
        timeline: flights.0,
        flights: flights.1,
    }))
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
    _first_positions: &[Vector3<f64>],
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
    for (k, e) in entries.iter().enumerate() {
        let target = &targets[e.target];
        let clock = if k == 0 { 0.0 } else { entries[k - 1].to_s };
        let guidances = leg(mission, target, e, &starts, k == 0)?;
        // The slew into entry k: the slowest satellite's quintic at SLEW_TORQUE_SHARE of its
        // torque limit, onto the command where the slew ends (a moving target keeps moving
        // while the loop settles): found from the command at the entry's start, then once
        // more at the slew's end that gives.
        if k > 0 {
            let turn_onto = |t: f64| {
                let state = target.state(t);
                guidances
                    .iter()
                    .zip(&starts)
                    .zip(&mission.satellites)
                    .map(|((g, (_, d_a)), s)| {
                        let d_b = flight::command_at(&g.clone().starting_at(clock), t, &state).1;
                        let (theta, axis) = flight::rotation_between(d_a, &d_b);
                        flight::quintic_slew_s(
                            theta,
                            &axis,
                            &Vector3::from(s.inertia_kg_m2),
                            max_torque * flight::SLEW_TORQUE_SHARE,
                        )
                    })
                    .fold(0.0, f64::max)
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
    first: bool,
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
    let _ = first;
    Ok(specs
        .iter()
        .enumerate()
        .map(|(i, s)| SatGuidance::new(&plan, i, &s.r_h_m, motion, mission.maneuver_s))
        .collect())
}
