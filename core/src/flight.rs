//! The pointing timeline as flown (DESIGN.md §10): the entries in time order, what the formation
//! does between them, and each satellite's command over the whole run.
//!
//! **Frames and units.** LVLH `H`; attitudes as `D = dcm_hb` (body → LVLH); seconds.
//!
//! **Phases** (the same for every satellite). Entry `k` points at its target over
//! `[from_k, to_k)` with its own guidance ([`SatGuidance`], planned as its structure says);
//! the first entry's guidance runs from t = 0 (the formation's manoeuvre), the last one's goes
//! on after its end. In the gap before entry `k` the slew into it takes `[a_k, b_k]`:
//!
//! ```text
//! HoldLast:    hold entry k−1's command at to_{k−1} (fixed in LVLH) until
//!              a_k = from_k − T_k − S, slew over [a_k, b_k = a_k + T_k], then follow entry k's
//!              command for the settling time S
//! NextTarget:  slew over [to_{k−1}, b_k = to_{k−1} + T_k], then follow entry k's command
//! ```
//!
//! with `T_k = min(gap, max over satellites of the quintic's rest-to-rest time at
//! [`SLEW_TORQUE_SHARE`] of the torque limit)`, `√((10/√3) θ J_â / τ_â)` (its peak acceleration is `(10/√3) θ/T²`; bang-bang's
//! `4 θ/T²` gives [`rest_to_rest_s`]), and `S` = [`SETTLE_TIME_CONSTANTS`] of the attitude
//! loop's slowest time constant ([`loop_time_constant_s`]), both cut to the gap (`a_k` never
//! before `to_{k−1}`). The settling is there because a slew's profile, held over each control
//! period, leaves a residual of the feed-forward (its second order in the period) that a
//! low-bandwidth loop removes only over several time constants: about 100″ at the end of a
//! 60° slew in 26 s with the default gains, 2″ some 140 s later.
//!
//! **The slew** chases the next entry's command `D_b(t)` from the held one `D_a`, so that it
//! starts at rest and ends on `D_b` with `D_b`'s own rate and acceleration:
//!
//! ```text
//! D(t) = exp((1 − s) log(D_a D_b(t)ᵀ)) D_b(t),   r(t) = r_b(t) + (1 − s)(r_a − r_b(t))
//! ```
//!
//! with the quintic `s(τ)`, `τ = (t − a)/(b − a)` ([`crate::guidance`]'s manoeuvre profile),
//! carried as jets for the rate and acceleration feed-forward.
//!
//! **Integral action** learns only inside entries ([`SatFlight::integrates`]): it is frozen
//! during holds, slews and the settling after them.
//!
//! **Limits.** A slew of 180° has no unique axis (`log` is singular there): the rotation then
//! takes the axis the rounding gives. During a hold or a slew the command is flown as guided:
//! aiming from the position ([`crate::aim`]) resumes at the next entry (or, with `NextTarget`,
//! once the slew ends).

use crate::attitude::Quat;
use crate::chain::{Stage, Tick};
use crate::control;
use crate::guidance::{Desired, Frame, SatGuidance, Structure, desired_of, exp_map, log_map};
use crate::jet::{self, Jet};
use crate::planner;
use crate::target::TargetState;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The share of the torque limit a flown slew's profile may use at its peak: the rest is
/// left to the attitude law's feedback, so that the slew ends on the command (a slew at the
/// whole limit saturates the feedback and settles tens of seconds late).
pub const SLEW_TORQUE_SHARE: f64 = 0.8;

/// How many of the attitude loop's slowest time constants a slew leaves before the entry.
pub const SETTLE_TIME_CONSTANTS: f64 = 6.0;

/// The slowest time constant \[s\] of the attitude loop `J ë + K_ω ė + (K_q/2) e = 0` about a
/// principal axis (the law's `−K_q q_e,v − K_ω ω_e`, `q_e,v ≈ e/2`): `2J/K_ω` when it is
/// underdamped, else `2J/(K_ω − √(K_ω² − 2 J K_q))`.
pub fn loop_time_constant_s(inertia: f64, kq: f64, kw: f64) -> f64 {
    let disc = kw * kw - 2.0 * inertia * kq;
    if disc < 0.0 {
        2.0 * inertia / kw
    } else {
        2.0 * inertia / (kw - disc.sqrt())
    }
}

/// What the formation does between entries with nothing to do (mission field
/// `timeline_idle`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum TimelineIdle {
    /// Hold the last entry's attitude (fixed in LVLH) and slew just in time for the next.
    #[default]
    HoldLast,
    /// Slew to the next target as soon as the last entry ends, and follow it until its entry.
    NextTarget,
}

impl TimelineIdle {
    /// Whether it is the default (the field is then left out of a saved file).
    pub fn is_default(&self) -> bool {
        *self == TimelineIdle::default()
    }
}

/// One entry of a timeline, in SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// The target's index in the mission.
    pub target: usize,
    /// Start \[s\].
    pub from_s: f64,
    /// End \[s\].
    pub to_s: f64,
    /// How the formation points at it.
    pub structure: Structure,
}

/// Where the formation is in its timeline at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Phase {
    /// Pointing at entry `k`'s target (before the first entry too, and after the last).
    Entry(usize),
    /// Holding entry `k`'s command at its end.
    Hold(usize),
    /// Slewing from entry `from` to entry `to` over `[start_s, end_s]`.
    Slew {
        /// The entry slewed from.
        from: usize,
        /// The entry slewed to.
        to: usize,
        /// The slew's start \[s\].
        start_s: f64,
        /// The slew's end \[s\].
        end_s: f64,
    },
    /// Following entry `k`'s command before it starts (`NextTarget`).
    Early(usize),
}

/// The formation's timeline: the entries in time order and the slews between them.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    entries: Vec<Entry>,
    idle: TimelineIdle,
    /// The slew into each entry `[a, b]` (the first entry's is empty).
    slews: Vec<(f64, f64)>,
}

impl Timeline {
    /// The timeline of `entries` (in time order, not overlapping, at least one), each slew
    /// into entry `k ≥ 1` taking `slew_s(k).0` seconds and then, with `HoldLast`, leaving
    /// `slew_s(k).1` seconds for the attitude loop to settle on the next command before the
    /// entry (both cut to the gap, the settling first).
    pub fn new(
        entries: Vec<Entry>,
        idle: TimelineIdle,
        slew_s: impl Fn(usize) -> (f64, f64),
    ) -> Self {
        let slews = (0..entries.len())
            .map(|k| {
                if k == 0 {
                    return (entries[0].from_s, entries[0].from_s);
                }
                let (turn, settle) = slew_s(k);
                slew_window(idle, entries[k - 1].to_s, entries[k].from_s, turn, settle)
            })
            .collect();
        Timeline {
            entries,
            idle,
            slews,
        }
    }

    /// The entries, in time order.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The idle behaviour.
    pub fn idle(&self) -> TimelineIdle {
        self.idle
    }

    /// The slew into entry `k`, `[start, end]` \[s\] (empty for the first).
    pub fn slew(&self, k: usize) -> (f64, f64) {
        self.slews[k]
    }

    /// The phase at `t_s`.
    pub fn phase(&self, t_s: f64) -> Phase {
        let last = self.entries.len() - 1;
        let k = self.entries.partition_point(|e| e.to_s <= t_s).min(last);
        if k == 0 || t_s >= self.entries[k].from_s {
            return Phase::Entry(k);
        }
        let (a, b) = self.slews[k];
        if t_s < a {
            Phase::Hold(k - 1)
        } else if t_s < b {
            Phase::Slew {
                from: k - 1,
                to: k,
                start_s: a,
                end_s: b,
            }
        } else {
            Phase::Early(k)
        }
    }

    /// The entry whose target the formation points at (or turns to) at `t_s`.
    pub fn active(&self, t_s: f64) -> usize {
        match self.phase(t_s) {
            Phase::Entry(k) | Phase::Hold(k) | Phase::Early(k) => k,
            Phase::Slew { to, .. } => to,
        }
    }
}

/// The slew `[a, b]` between an entry ending at `end` and the next starting at `start`, for a
/// turn of `turn_s` and a settling of `settle_s` (the module docs).
pub fn slew_window(
    idle: TimelineIdle,
    end: f64,
    start: f64,
    turn_s: f64,
    settle_s: f64,
) -> (f64, f64) {
    let d = turn_s.clamp(0.0, (start - end).max(0.0));
    match idle {
        TimelineIdle::HoldLast => {
            let a = (start - d - settle_s.max(0.0)).max(end);
            (a, a + d)
        }
        TimelineIdle::NextTarget => (end, end + d),
    }
}

/// The bang-bang rest-to-rest time \[s\] at the per-axis torque limit `max_torque_nm` of the
/// slew from attitude `d_a` to `d_b` (both body → LVLH) of a body of principal moments
/// `inertia`: the planner's eigen-axis slew between them ([`crate::planner::slew`]) timed by
/// [`crate::control::slew_time_at_torque_limit`], `2√(θ J_â / τ_â)`.
pub fn rest_to_rest_s(
    d_a: &Matrix3<f64>,
    d_b: &Matrix3<f64>,
    inertia: &[f64; 3],
    max_torque_nm: f64,
) -> f64 {
    let q_bh = |d: &Matrix3<f64>| Quat::from_attitude_matrix(&d.transpose());
    let (angle, axis) = planner::slew(&q_bh(d_a), &q_bh(d_b));
    control::slew_time_at_torque_limit(angle, &axis, inertia, max_torque_nm)
}

/// The quintic profile's rest-to-rest time \[s\] for the same slew, its peak torque at the
/// limit: its peak acceleration is `(10/√3) θ/T²` against bang-bang's `4 θ/T²`, so it takes
/// `√((10/√3)/4)` times [`rest_to_rest_s`], `√((10/√3) θ J_â / τ_â)`.
pub fn quintic_slew_s(
    d_a: &Matrix3<f64>,
    d_b: &Matrix3<f64>,
    inertia: &[f64; 3],
    max_torque_nm: f64,
) -> f64 {
    rest_to_rest_s(d_a, d_b, inertia, max_torque_nm) * (10.0 / 3f64.sqrt() / 4.0).sqrt()
}

/// One satellite's command over the run: one guidance, or a timeline's.
#[derive(Clone, Debug, PartialEq)]
pub enum SatFlight {
    /// One target over the whole run.
    Single(Box<SatGuidance>),
    /// A timeline: each entry's guidance and its command at its end `(r_h, D)`.
    Timeline {
        /// Each entry's guidance.
        legs: Vec<SatGuidance>,
        /// Each entry's command at its end: position (LVLH) and `dcm_hb`.
        held: Vec<(Vector3<f64>, Matrix3<f64>)>,
        /// The formation's timeline.
        timeline: Arc<Timeline>,
    },
}

impl SatFlight {
    /// The command at `t_s` in `frame` (whose target is the active entry's).
    pub fn desired(&self, t_s: f64, frame: &Frame) -> Desired {
        let (legs, held, timeline) = match self {
            SatFlight::Single(g) => return g.desired(t_s, frame),
            SatFlight::Timeline {
                legs,
                held,
                timeline,
            } => (legs, held, timeline),
        };
        match timeline.phase(t_s) {
            Phase::Entry(k) | Phase::Early(k) => legs[k].desired(t_s, frame),
            Phase::Hold(j) => {
                let (r, d) = &held[j];
                desired_of(&jet::jvec(r), &jet::jmat(d), frame)
            }
            Phase::Slew {
                from,
                to,
                start_s,
                end_s,
            } => {
                let (r_a, d_a) = &held[from];
                let (r_b, d_b) = legs[to].command_jets(t_s, &frame.target);
                let s = crate::guidance::quintic(t_s - start_s, end_s - start_s);
                let rest = Jet::ONE - s;
                let phi = log_map(&jet::mat_mat(&jet::jmat(d_a), &jet::transpose(&d_b)));
                let d = jet::mat_mat(&exp_map(&jet::scale(&phi, rest)), &d_b);
                let r = jet::add(&r_b, &jet::scale(&jet::sub(&jet::jvec(r_a), &r_b), rest));
                desired_of(&r, &d, frame)
            }
        }
    }

    /// Whether the command is aimed from the satellite's position at `t_s` (not while holding
    /// or slewing).
    pub fn aims(&self, t_s: f64) -> bool {
        match self {
            SatFlight::Single(_) => true,
            SatFlight::Timeline { timeline, .. } => {
                matches!(timeline.phase(t_s), Phase::Entry(_) | Phase::Early(_))
            }
        }
    }

    /// Whether the attitude law's integral learns at `t_s`: always with one target; with a
    /// timeline only inside an entry, so that a slew's transient error (and the settling after
    /// it) does not wind up the integral's slow mode.
    pub fn integrates(&self, t_s: f64) -> bool {
        match self {
            SatFlight::Single(_) => true,
            SatFlight::Timeline { timeline, .. } => {
                matches!(timeline.phase(t_s), Phase::Entry(_))
            }
        }
    }
}

/// The command's position and attitude of `g` at `t_s` for `target`, without derivatives.
pub fn command_at(g: &SatGuidance, t_s: f64, target: &TargetState) -> (Vector3<f64>, Matrix3<f64>) {
    let (r, d) = g.command_jets(t_s, target);
    (jet::split_vec(&r).0, jet::split_mat(&d).0)
}

impl Stage for SatFlight {
    type Input = Frame;
    type Output = Desired;
    fn step(&mut self, tick: Tick, frame: &Frame) -> Desired {
        self.desired(tick.t_s, frame)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(target: usize, from_s: f64, to_s: f64) -> Entry {
        Entry {
            target,
            from_s,
            to_s,
            structure: Structure::Attitude,
        }
    }

    #[test]
    fn phases_follow_the_entries_and_the_idle_behaviour() {
        let entries = vec![entry(0, 100.0, 200.0), entry(1, 300.0, 400.0)];
        let hold = Timeline::new(entries.clone(), TimelineIdle::HoldLast, |_| (30.0, 0.0));
        assert_eq!(hold.phase(0.0), Phase::Entry(0));
        assert_eq!(hold.phase(199.0), Phase::Entry(0));
        assert_eq!(hold.phase(200.0), Phase::Hold(0));
        assert_eq!(hold.phase(269.9), Phase::Hold(0));
        assert!(matches!(
            hold.phase(270.0),
            Phase::Slew { from: 0, to: 1, .. }
        ));
        assert_eq!(hold.phase(300.0), Phase::Entry(1));
        assert_eq!(hold.phase(1e6), Phase::Entry(1));
        assert_eq!(hold.active(250.0), 0);
        assert_eq!(hold.active(280.0), 1);
        let early = Timeline::new(entries.clone(), TimelineIdle::NextTarget, |_| (30.0, 10.0));
        assert!(matches!(
            early.phase(200.0),
            Phase::Slew {
                start_s: 200.0,
                end_s: 230.0,
                ..
            }
        ));
        assert_eq!(early.phase(230.0), Phase::Early(1));
        // A slew longer than the gap is cut to it.
        let cut = Timeline::new(
            vec![entry(0, 0.0, 10.0), entry(1, 15.0, 20.0)],
            TimelineIdle::HoldLast,
            |_| (100.0, 3.0),
        );
        assert_eq!(cut.slew(1), (10.0, 15.0));
        // With settling: the slew ends that long before the entry, which follows it.
        let settle = Timeline::new(entries, TimelineIdle::HoldLast, |_| (30.0, 40.0));
        assert_eq!(settle.slew(1), (230.0, 260.0));
        assert_eq!(settle.phase(265.0), Phase::Early(1));
        assert_eq!(settle.phase(229.0), Phase::Hold(0));
    }

    #[test]
    fn the_loop_time_constant_is_the_slowest_root() {
        // J s² + K_ω s + K_q/2: roots −0.5 and −0.25 for J = 8, K_ω = 6, K_q = 2: τ = 4 s.
        assert!((loop_time_constant_s(8.0, 2.0, 6.0) - 4.0).abs() < 1e-12);
        // Underdamped: Re = −K_ω/(2J).
        assert!((loop_time_constant_s(12.0, 0.2, 2.0) - 12.0).abs() < 1e-12);
    }

    /// `d` turned by `angle` about its own body axis `axis`.
    fn turned(d: &Matrix3<f64>, axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
        d * nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(*axis), angle)
            .into_inner()
    }

    #[test]
    fn rest_to_rest_time_is_the_bang_bang_closed_form() {
        // About a principal axis: θ = ½ α (T/2)² twice, α = τ/J → T = 2√(θJ/τ).
        let j = [10.0, 12.0, 8.0];
        let one = Matrix3::identity();
        let t = rest_to_rest_s(&one, &turned(&one, &Vector3::y(), 1.0), &j, 0.1);
        assert!((t - 2.0 * (1.0f64 * 12.0 / 0.1).sqrt()).abs() < 1e-12);
        // About a diagonal axis the box allows τ√2 along it and J_â = (10 + 12)/2.
        let a = Vector3::new(1.0, 1.0, 0.0).normalize();
        let t = rest_to_rest_s(&one, &turned(&one, &a, 1.0), &j, 0.1);
        let expect = 2.0 * (11.0 / (0.1 * 2f64.sqrt())).sqrt();
        assert!((t - expect).abs() < 1e-12, "{t} vs {expect}");
        // The quintic needs (10/√3)/4 = 1.443× the bang-bang acceleration, so √1.443× the time.
        let q = quintic_slew_s(&one, &turned(&one, &a, 1.0), &j, 0.1);
        assert!((q / t - (10.0 / 3f64.sqrt() / 4.0).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn the_slew_between_two_attitudes_is_about_the_body_axis_that_turns_one_onto_the_other() {
        // Any attitude, turned by 2 rad about a body axis that is not principal: the time is
        // that of 2 rad about that axis, J_â = Σ J_i â_i², τ_â = τ / max |â_i|.
        let axis = Vector3::new(1.0, -2.0, 0.5).normalize();
        let d_a = nalgebra::Rotation3::from_euler_angles(0.3, -0.2, 1.0).into_inner();
        let d_b = turned(&d_a, &axis, 2.0);
        let j = [10.0, 12.0, 8.0];
        let j_axis: f64 = (0..3).map(|i| j[i] * axis[i] * axis[i]).sum();
        let expect = 2.0 * (2.0 * j_axis / (0.1 / axis.amax())).sqrt();
        let t = rest_to_rest_s(&d_a, &d_b, &j, 0.1);
        assert!((t - expect).abs() < 1e-12 * expect, "{t} vs {expect}");
        // From b back to a: the same slew.
        assert!((rest_to_rest_s(&d_b, &d_a, &j, 0.1) - expect).abs() < 1e-12 * expect);
    }
}
