//! One satellite's truth over a piece of a tick (DESIGN.md §6): the RK4 steps of the relative
//! orbit (eq 1–3, or with an integrated chief in N) and of the gyrostat's attitude (eq 4–6)
//! under a constant actuation, cut so that each step stays well inside a radian of the body's
//! fastest motion.
//!
//! **Frames and units.** LVLH `H` for the circular chief's relative state, inertial `N` for the
//! offset from an integrated chief, body `B` for the attitude; times \[s\], rates \[rad/s\],
//! the wheels' momentum [N·m·s].
//!
//! **Equations.** The step count `n = clamp(⌈(|ω| + |h_w|/J_min) h / θ_max⌉, 1, n_max)` with
//! `θ_max` = [`MAX_STEP_TURN_RAD`] and `n_max` = [`MAX_PIECES`], `h_w` the larger of the
//! wheels' momentum at the piece's ends; then `n` equal RK4 steps ([`crate::dynamics`]), the
//! wheels' momentum advanced linearly between them.
//!
//! **Limits.** The actuation is held over the piece (the scheduler cuts a tick where a burn
//! ends); RK4's error is not estimated, only its step bounded.

use crate::chief::ChiefState;
use crate::dynamics::{self, Actuation, InertialOffset, SatState, StageFrames, World};
use nalgebra::Vector3;

/// The truth from `t_s` over `h_s` under `u`, `state` (and `offset_n`) advanced in place: in LVLH for the circular chief (`frames`, when given, its
/// [`StageFrames`] for exactly this `t_s` and `h_s`), or with the
/// integrated `chief` (advanced in place) and the inertial offset. One RK4 step, or as many
/// equal ones as keep each within [`MAX_STEP_TURN_RAD`] of the body's fastest motion, the
/// rate bound `|ω| + |h_w|/J_min` (a fast tumble, or the nutation of a body whose wheels
/// hold much momentum): RK4 is accurate, and stable, only well inside a radian per step.
pub(super) fn step_truth(
    state: &mut SatState,
    mut offset_n: Option<&mut InertialOffset>,
    world: &World,
    mut chief: Option<&mut ChiefState>,
    u: &Actuation,
    (t_s, h_s): (f64, f64),
    frames: Option<&StageFrames>,
) {
    let pieces = pieces_for(
        &state.omega_bn_b,
        &u.wheel_h_b_nms,
        &(u.wheel_h_b_nms + u.wheel_h_rate_b_nm * h_s),
        world.inertia.moments().min(),
        h_s,
    );
    let h = h_s / pieces;
    let mut u = *u;
    for i in 0..pieces as usize {
        let from = i as f64 * h;
        match (chief.as_deref_mut(), offset_n.as_deref_mut()) {
            (Some(chief), Some(offset)) => {
                let (c, o, q, w) = dynamics::rk4_step_perturbed(world, chief, offset, state, &u, h);
                *chief = c;
                *offset = o;
                state.q_bn = q;
                state.omega_bn_b = w;
            }
            // The formation's frames are for the whole piece, one step.
            _ => {
                let frames = frames.filter(|_| pieces == 1.0);
                *state = dynamics::rk4_step_in(world, state, &u, t_s + from, h, frames);
            }
        }
        u.wheel_h_b_nms += u.wheel_h_rate_b_nm * h;
    }
}

/// How many equal RK4 steps of the truth `h_s` takes: enough that each turns the body's fastest
/// motion, `|ω| + |h_w|/J_min` (`h_w` the larger of the wheels' momentum at the step's ends),
/// by at most [`MAX_STEP_TURN_RAD`]. One without a square root while both terms are within half
/// of it, as they are in every ordinary run.
fn pieces_for(
    omega: &Vector3<f64>,
    h0: &Vector3<f64>,
    h1: &Vector3<f64>,
    j_min: f64,
    h_s: f64,
) -> f64 {
    let half = 0.5 * MAX_STEP_TURN_RAD / h_s;
    let wheel2 = h0.norm_squared().max(h1.norm_squared());
    let scaled = half * j_min;
    if omega.norm_squared() <= half * half && wheel2 <= scaled * scaled {
        return 1.0;
    }
    let rate = omega.norm() + wheel2.sqrt() / j_min;
    (rate * h_s / MAX_STEP_TURN_RAD)
        .ceil()
        .clamp(1.0, MAX_PIECES)
}

/// The largest turn of the body's fastest motion in one RK4 step of the truth \[rad\].
const MAX_STEP_TURN_RAD: f64 = 0.1;
/// The most pieces a step of the truth is cut into.
const MAX_PIECES: f64 = 4096.0;
