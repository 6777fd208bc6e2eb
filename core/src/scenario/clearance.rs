//! The moving target's clearance from the geometries guidance cannot fly: found when the
//! scenario is built, so a run never meets them.
//!
//! **What is refused** (DESIGN.md §8; the module docs of [`crate::guidance`]):
//!
//! * `Track` only: the target within [`SINGULAR_MARGIN_DEG`] of opposite the structure's
//!   initial normal (κ = 180°, where the minimal rotation has no axis);
//! * a satellite's line of sight within that margin of opposite the rotated structure's normal
//!   (γ = 180°);
//! * a target at a finite range that passes within [`CLEARANCE`] formation radii (and at least
//!   [`MIN_CLEARANCE_M`]) of a satellite's desired position (its line of sight turns without
//!   bound there). Between two scan instants the closest approach is taken along the target's
//!   velocity, so a fast target cannot jump over a satellite.
//!
//! **The scan.** From t = 0 to the end of the run, in steps small enough that the direction to
//! the target turns by at most [`STEP_DEG`] and the target covers at most a quarter of its gap
//! to the formation (at least [`MIN_STEP_S`], at most [`MAX_STEP_S`], and 1/400 of the
//! manoeuvre during it). Satellite by satellite only when the target is near the formation or
//! the formation-wide angle is within the margin plus the formation's angular size; so a large
//! formation pointing far away costs a formation-wide scan.
//!
//! **Units.** Seconds, metres; the margin in degrees as reported.

use super::check::{FieldPath, ScenarioError};
use super::schema::Mission;
use crate::attitude::angle_between;
use crate::guidance::{Motion, SatGuidance};
use crate::planner::{Aim, Plan};
use crate::target::TargetMotion;
use nalgebra::Vector3;

/// How close to a singular geometry (κ or γ = 180°) a run may come \[deg\].
pub const SINGULAR_MARGIN_DEG: f64 = 1.0;
/// The closest a target may pass to a satellite, in formation radii ...
pub const CLEARANCE: f64 = 1e-3;
/// ... and at least this \[m\] (a lone satellite has no radius).
pub const MIN_CLEARANCE_M: f64 = 1.0;
/// The largest turn of the line of sight between two scan instants \[deg\].
pub const STEP_DEG: f64 = 0.25;
/// The shortest scan step \[s\].
pub const MIN_STEP_S: f64 = 1e-3;
/// The longest scan step \[s\].
pub const MAX_STEP_S: f64 = 60.0;
/// Within this many formation radii of the centroid, every satellite is checked at every step.
const NEAR_RADII: f64 = 10.0;

/// Scans the run of `mission` for a singular geometry (module docs), with `target` moving as
/// it does, the structure flown to `flown`, and each satellite's guidance; the first is an
/// error on `target` naming the time and the satellite.
pub(super) fn check(
    mission: &Mission,
    target: &TargetMotion,
    flown: &Plan,
    guidances: &[SatGuidance],
    motion: Motion,
) -> Result<(), ScenarioError> {
    if motion == Motion::Still {
        return Ok(());
    }
    let duration_s = mission.sim.duration_s;
    let pi = std::f64::consts::PI;
    let margin = SINGULAR_MARGIN_DEG.to_radians();
    let f = &flown.formation;
    let radius = f.radius_m;
    let clearance_m = (CLEARANCE * radius).max(MIN_CLEARANCE_M);
    let refuse = |t_s: f64, message: String| ScenarioError::Field {
        field: FieldPath::field("target"),
        message: format!("at t = {t_s:.3} s {message}"),
    };
    let mut t = 0.0_f64;
    loop {
        let state = target.state(t);
        let aim = state.aim();
        let xt = aim.line_of_sight(&f.centroid_h_m);
        let rate = state.rate();
        let step = next_step(t, &aim, &xt, &rate, radius, mission.maneuver_s);
        if motion == Motion::Tracking {
            let kappa = angle_between(&f.normal_h, &xt);
            if pi - kappa < margin {
                return Err(refuse(
                    t,
                    format!(
                        "the target is {:.3}° from opposite the structure's initial normal (κ = 180°, where Track's rotation has no axis); fly guidance: (structure: FixedAt(t_s: …)) or place the formation otherwise",
                        (pi - kappa).to_degrees()
                    ),
                ));
            }
        }
        let (_, z_after) = guidances[0].placement(t, &state);
        let (near, slack) = match aim {
            Aim::Point(_) => {
                let d = xt.norm();
                let reach = radius + rate.norm() * step + clearance_m;
                (
                    d < NEAR_RADII * radius || d < reach,
                    (2.0 * radius / d).min(1.0).asin(),
                )
            }
            Aim::Direction(_) => (false, 0.0),
        };
        if near || pi - angle_between(&z_after, &xt) < margin + slack {
            for (i, g) in guidances.iter().enumerate() {
                let (r_i, z_i) = g.placement(t, &state);
                let los = aim.line_of_sight(&r_i);
                let name = &mission.satellites[i].name;
                if matches!(aim, Aim::Point(_)) {
                    // The closest approach before the next instant, along the target's velocity.
                    let ahead = if rate.norm_squared() > 0.0 {
                        (-los.dot(&rate) / rate.norm_squared()).clamp(0.0, step)
                    } else {
                        0.0
                    };
                    let closest = (los + rate * ahead).norm();
                    if closest <= clearance_m {
                        return Err(refuse(
                            t + ahead,
                            format!(
                                "the target passes {closest:.3e} m from satellite \"{name}\" (its line of sight is undefined there)"
                            ),
                        ));
                    }
                }
                let gamma = angle_between(&z_i, &los);
                if pi - gamma < margin {
                    return Err(refuse(
                        t,
                        format!(
                            "satellite \"{name}\"'s line of sight to the target is {:.3}° from opposite the structure's normal (γ = 180°, where its targeting rotation has no axis)",
                            (pi - gamma).to_degrees()
                        ),
                    ));
                }
            }
        }
        if t >= duration_s {
            return Ok(());
        }
        t = (t + step).min(duration_s);
    }
}

/// The scan's step from `t`: the line of sight turns by at most [`STEP_DEG`], the target covers
/// at most a quarter of its gap to the formation, and the manoeuvre is sampled 400 times.
fn next_step(
    t: f64,
    aim: &Aim,
    xt: &Vector3<f64>,
    rate: &Vector3<f64>,
    radius: f64,
    maneuver_s: f64,
) -> f64 {
    let mut step = MAX_STEP_S;
    let turn = xt.cross(rate).norm() / xt.norm_squared();
    if turn > 0.0 {
        step = step.min(STEP_DEG.to_radians() / turn);
    }
    if let Aim::Point(_) = aim {
        let speed = rate.norm();
        if speed > 0.0 {
            step = step.min(0.25 * (xt.norm() - radius).abs() / speed);
        }
    }
    if t < maneuver_s {
        step = step.min(maneuver_s / 400.0);
    }
    step.max(MIN_STEP_S)
}
