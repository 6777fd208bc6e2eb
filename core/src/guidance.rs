//! Guidance: the virtual-structure manoeuvre (DESIGN.md §4) that carries the formation from its
//! initial placement to the planner's rotated one, and each satellite's desired attitude.
//!
//! **Frames and units.** Positions in LVLH `H` [m, m/s, m/s²]. The desired attitude is given
//! relative to LVLH (`q_bh`) and inertial space (`q_bn = q_bh ⊗ q_hn`); its rate and angular
//! acceleration are relative to inertial space in desired-body axes [rad/s, rad/s²].
//!
//! **Equations.** With the planner's centroid X, rotation axis l, angle κ and structure frame
//! R1 (patent eq 7–15), and the quintic profile `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`, `τ = t/T_m`:
//!
//! ```text
//! R(t)   = I + sin(κs)[l×] + (1 − cos(κs))[l×]²           (eq 15 with κ → κ s(τ))
//! X_d,i  = X + R(t)(P_i − X)                               (eq 16–18 along the way)
//! z'     = R(t) R1 e_z,  u_i = unit(T − X_d,i)             (claim 4 at every instant)
//! R_i    = I + [v×] + [v×]²/(1 + c),  v = z' × u_i, c = z'·u_i   (= eq 21, axis l_i, angle γ_i)
//! D_i    = R_i R(t) R1   (body → LVLH, eq 28–30),  A_d = D_iᵀ
//! ```
//!
//! The derivatives come from the same expressions carried as second-order Taylor jets (exact
//! forward-mode differentiation, no finite differences): `Ẋ_d, Ẍ_d` directly,
//! `[ω_h×] = Ḋ Dᵀ` and `α_h = vee(D̈ Dᵀ)` (the antisymmetric part; `[ω×]²` is symmetric). The
//! desired inertial rate is `ω_d = Dᵀ(ω_h + ω_f)` and its body-axis derivative
//! `α_d = Ḋᵀ(ω_h + ω_f) + Dᵀ(α_h + ω̇_f)`, where `ω_f` is LVLH's rate relative to inertial
//! space and `ω̇_f` its derivative in the controllers' model ([`FrameMotion`]): `(0, 0, n)` and
//! 0 on the circular chief, the chief's actual ones with `control.model: TrueFrame` under J2
//! and drag.
//!
//! From `t = T_m` on, for a target fixed in LVLH, guidance returns the planner's values exactly
//! (`P_i'`, `q_d`), with zero rate and acceleration relative to LVLH. With `T_m = 0` the
//! command is a step to them.
//!
//! **A moving target** (DESIGN.md §8: a ground site, a star) enters as its LVLH position `T(t)`
//! (or unit direction `d(t)`, with `u_i = d`) and its first two derivatives, so the rate and
//! acceleration feed-forward see the line of sight's motion. Two ways to fly the structure
//! ([`Structure`]):
//!
//! * `FixedAt(t_s)`: `X, l, κ` are the plan for the target at `t_s`, the manoeuvre above ends
//!   there and the structure is then held (`R = R2`); only the attitudes track, γ_i(t) live.
//! * `Track`: the structure's normal follows the target. With the initial normal `S` and
//!   `w = unit(XT(t))`, the rotation vector `φ = κ v/|v|`, `v = S × w`, `κ = atan2(|v|, S·w)`
//!   turns `S` onto `w` by the minimal rotation (the planner's R2 at every instant); the
//!   structure turns by `s(τ) φ(t)` during the manoeuvre and by `φ(t)` after it:
//!   `R = I + a [sφ×] + b [sφ×]²`, `a = sin θ/θ`, `b = (1 − cos θ)/θ²`, `θ = |sφ|` (each with
//!   its series near 0, so κ = 0 is regular). κ = π is singular; the scenario refuses a run
//!   that comes near it ([`crate::scenario`]).
//!
//! **Limits.** If a satellite's line of sight turns exactly opposite to `z'` during the
//! manoeuvre (γ = 180°), the minimal rotation has no unique axis: guidance then turns by 180°
//! about the rotated structure's x axis, as the planner does, with zero rate feed-forward there.

use crate::attitude::Quat;
use crate::attitude::vee;
use crate::chain::{Stage, Tick};
use crate::chief::FrameMotion;
use crate::jet::{self, JMat, JVec, Jet};
use crate::planner::Plan;
use crate::target::TargetState;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// How the virtual structure follows a moving target (mission field `guidance.structure`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Structure {
    /// The structure keeps turning so that its normal follows the target (the positions move).
    #[default]
    Track,
    /// The structure is planned for the target at `t_s` \[s\] and then held; only the attitudes
    /// track.
    FixedAt {
        /// The instant planned for \[s\], ≥ 0.
        t_s: f64,
    },
    /// The formation stays where it is; each satellite only turns its boresight onto the
    /// target from its own position (the cheap retarget, no Δv).
    Attitude,
}

/// Where a satellite's boresight is aimed from (mission field `guidance.aim_from`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum AimFrom {
    /// From the satellite's navigated position, with its velocity and acceleration fed forward:
    /// a satellite off its station still points.
    #[default]
    Position,
    /// From where guidance places the satellite (the patent's construction).
    Guidance,
}

/// How one satellite's guidance moves, from the target and [`Structure`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// The target is fixed in LVLH: the manoeuvre, then the plan exactly.
    Still,
    /// The target moves; the structure is held after the manoeuvre (`FixedAt`).
    Held,
    /// The target moves; the structure's normal follows it (`Track`).
    Tracking,
}

/// What guidance reads at each instant: the LVLH frame's attitude and motion, and the target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The LVLH attitude relative to inertial space.
    pub q_hn: Quat,
    /// LVLH's motion in the controllers' model.
    pub motion: FrameMotion,
    /// The target in LVLH, with its rate and acceleration.
    pub target: TargetState,
}

/// Below this `|S × w|²` the tracking rotation uses its series (κ near 0).
const SMALL_SINE2: f64 = 1e-12;
/// Below this θ² the Rodrigues coefficients use their series.
const SMALL_ANGLE2: f64 = 1e-8;

/// Below this `1 + cos γ` the targeting rotation counts as 180° (see the module limits).
const ANTIPARALLEL: f64 = 1e-12;

/// What guidance asks of one satellite at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Desired {
    /// Desired position, LVLH \[m\].
    pub r_h_m: Vector3<f64>,
    /// Desired velocity, LVLH [m/s].
    pub v_h_m_s: Vector3<f64>,
    /// Desired acceleration, LVLH [m/s²].
    pub a_h_m_s2: Vector3<f64>,
    /// Desired attitude relative to LVLH, `q4 ≥ 0`.
    pub q_bh: Quat,
    /// Desired attitude relative to inertial space.
    pub q_bn: Quat,
    /// Desired body rate relative to inertial, desired-body axes [rad/s].
    pub omega_bn_b: Vector3<f64>,
    /// Time derivative of `omega_bn_b`'s components [rad/s²].
    pub alpha_bn_b: Vector3<f64>,
}

impl Desired {
    /// Regulation: hold the inertial attitude `q_bn` at rest, at the LVLH origin (no motion,
    /// no rate, no acceleration). The set-up of the patent's eq 41–42. Regulation has no LVLH
    /// reference, so `q_bh` simply repeats `q_bn`; control reads only `q_bn`.
    pub fn regulation(q_bn: Quat) -> Desired {
        Desired {
            r_h_m: Vector3::zeros(),
            v_h_m_s: Vector3::zeros(),
            a_h_m_s2: Vector3::zeros(),
            q_bh: q_bn,
            q_bn,
            omega_bn_b: Vector3::zeros(),
            alpha_bn_b: Vector3::zeros(),
        }
    }
}

/// The manoeuvre of one satellite: the shared structure motion and its own offset.
#[derive(Clone, Debug, PartialEq)]
pub struct SatGuidance {
    centroid_h_m: Vector3<f64>,
    kappa_rad: f64,
    motion: Motion,
    /// The structure's normal before the manoeuvre, S/|S|, as jets (`Tracking`).
    normal_h: JVec,
    /// The plan's R2 as jets (`Held`, after the manoeuvre).
    rot2_h: JMat,
    offset_h_m: Vector3<f64>,
    final_r_h_m: Vector3<f64>,
    final_q_bh: Quat,
    maneuver_s: f64,
    /// `[e×]` and `[e×]²` of the structure's rotation axis `e`, as jets (fixed for the run).
    axis_skew: JMat,
    axis_skew2: JMat,
    /// The structure's attitude `dcm_hv`, as jets.
    dcm_hv: JMat,
    /// When its clock starts \[s\]: 0, or the start of a timeline entry's slew.
    start_s: f64,
}

impl SatGuidance {
    /// Guidance for satellite `index` of `plan`, which was made from `initial_r_h_m` (for the
    /// target at the instant `FixedAt` names, or at t = 0); the manoeuvre takes
    /// `maneuver_s ≥ 0` seconds.
    pub fn new(
        plan: &Plan,
        index: usize,
        initial_r_h_m: &Vector3<f64>,
        motion: Motion,
        maneuver_s: f64,
    ) -> Self {
        let f = &plan.formation;
        let s = &plan.satellites[index];
        let axis_skew = jet::skew(&jet::jvec(&f.rotation_axis_h));
        SatGuidance {
            centroid_h_m: f.centroid_h_m,
            kappa_rad: f.kappa_rad,
            motion,
            normal_h: jet::jvec(&f.normal_h),
            rot2_h: jet::jmat(&f.rot2_h),
            offset_h_m: initial_r_h_m - f.centroid_h_m,
            final_r_h_m: s.r_after_h_m,
            final_q_bh: s.q_bh_cmd,
            maneuver_s,
            axis_skew,
            axis_skew2: jet::mat_mat(&axis_skew, &axis_skew),
            dcm_hv: jet::jmat(&f.dcm_hv),
            start_s: 0.0,
        }
    }

    /// The `Attitude` structure: the satellite stays at `r_h_m`, and its command is the
    /// attitude `dcm_hb` (body → LVLH) turned by the minimal rotation that puts its boresight
    /// on the line of sight (no manoeuvre, no Δv).
    pub fn attitude_only(r_h_m: &Vector3<f64>, dcm_hb: &Matrix3<f64>) -> Self {
        let zero = jet::jmat(&Matrix3::zeros());
        SatGuidance {
            centroid_h_m: *r_h_m,
            kappa_rad: 0.0,
            motion: Motion::Held,
            normal_h: jet::jvec(&(dcm_hb * Vector3::z())),
            rot2_h: jet::jmat(&Matrix3::identity()),
            offset_h_m: Vector3::zeros(),
            final_r_h_m: *r_h_m,
            final_q_bh: Quat::from_attitude_matrix(&dcm_hb.transpose()),
            maneuver_s: 0.0,
            axis_skew: zero,
            axis_skew2: zero,
            dcm_hv: jet::jmat(dcm_hb),
            start_s: 0.0,
        }
    }

    /// The same guidance with its clock (the manoeuvre's start) at `start_s`.
    pub fn starting_at(mut self, start_s: f64) -> Self {
        self.start_s = start_s;
        self
    }

    /// The command's position and attitude (body → LVLH) at `t_s` with their first two
    /// derivatives, as jets.
    pub(crate) fn command_jets(&self, t_s: f64, target: &TargetState) -> (JVec, JMat) {
        self.structure_jets((t_s - self.start_s).max(0.0), target)
    }

    /// The desired state at `t_s` (seconds from the start of the manoeuvre) in `frame`, the
    /// LVLH attitude and motion and the target at that instant.
    pub fn desired(&self, t_s: f64, frame: &Frame) -> Desired {
        let t_s = t_s - self.start_s;
        let (q_hn, f) = (&frame.q_hn, &frame.motion);
        if t_s >= self.maneuver_s && self.motion == Motion::Still {
            let q_bh = self.final_q_bh;
            return Desired {
                r_h_m: self.final_r_h_m,
                v_h_m_s: Vector3::zeros(),
                a_h_m_s2: Vector3::zeros(),
                q_bh,
                q_bn: q_bh * *q_hn,
                omega_bn_b: q_bh.transform(&f.omega_hn_h),
                alpha_bn_b: q_bh.transform(&f.omega_dot_hn_h),
            };
        }
        self.moving(t_s, frame)
    }

    /// The desired state while the structure moves (or the target does).
    fn moving(&self, t_s: f64, frame: &Frame) -> Desired {
        let (r, dcm_hb) = self.structure_jets(t_s.max(0.0), &frame.target);
        desired_of(&r, &dcm_hb, frame)
    }

    /// The manoeuvre's profile `s(τ)` at `t_s`, as a jet (1 from `T_m` on).
    fn profile(&self, t_s: f64) -> Jet {
        quintic(t_s, self.maneuver_s)
    }

    /// The structure's rotation at `t_s`, as jets.
    fn rotation(&self, t_s: f64, target: &TargetState) -> JMat {
        match self.motion {
            Motion::Tracking => self.tracking_rotation(self.profile(t_s), target),
            Motion::Held if t_s >= self.maneuver_s => self.rot2_h,
            Motion::Still | Motion::Held => {
                let (sin_phi, cos_phi) = self.profile(t_s).scale(self.kappa_rad).sin_cos();
                jet::rodrigues_of(
                    &self.axis_skew,
                    &self.axis_skew2,
                    sin_phi,
                    Jet::ONE - cos_phi,
                )
            }
        }
    }

    /// `Track`'s rotation by `s φ(t)`, φ turning the initial normal onto the target's
    /// direction from the centroid by the minimal rotation (module docs).
    fn tracking_rotation(&self, s: Jet, target: &TargetState) -> JMat {
        let xt = if target.direction {
            target.jet
        } else {
            jet::sub(&target.jet, &jet::jvec(&self.centroid_h_m))
        };
        let w = jet::scale(&xt, jet::dot(&xt, &xt).sqrt().recip());
        let v = jet::cross(&self.normal_h, &w);
        let c = jet::dot(&self.normal_h, &w);
        let sin2 = jet::dot(&v, &v);
        // κ/|v|: atan2(|v|, c)/|v|, or its series atan(x)/x = 1 − x²/3 + x⁴/5 (x = |v|/c).
        let kappa_per_sine = if sin2.v > SMALL_SINE2 || c.v <= 0.0 {
            let sine = sin2.sqrt();
            sine.atan2(c) * sine.recip()
        } else {
            let c_inv = c.recip();
            let x2 = sin2 * c_inv * c_inv;
            c_inv * (Jet::ONE - x2.scale(1.0 / 3.0) + (x2 * x2).scale(0.2))
        };
        exp_map(&jet::scale(&v, kappa_per_sine * s))
    }

    /// Desired position and the rotated structure's frame `R R1` (V → LVLH), as jets.
    fn placed(&self, t_s: f64, target: &TargetState) -> (JVec, JMat) {
        let rot = self.rotation(t_s, target);
        let r = jet::add(
            &jet::jvec(&self.centroid_h_m),
            &jet::mat_vec(&rot, &jet::jvec(&self.offset_h_m)),
        );
        (r, jet::mat_mat(&rot, &self.dcm_hv))
    }

    /// The desired position \[m\] and the rotated structure's normal `z'` (unit) at `t_s`, in
    /// LVLH: the geometry whose singular cases the scenario looks for.
    pub(crate) fn placement(&self, t_s: f64, target: &TargetState) -> (Vector3<f64>, Vector3<f64>) {
        let (r, structure) = self.placed(t_s.max(0.0), target);
        (
            jet::split_vec(&r).0,
            Vector3::new(structure[0][2].v, structure[1][2].v, structure[2][2].v),
        )
    }

    /// Desired position and body → LVLH matrix, as jets in time.
    fn structure_jets(&self, t_s: f64, target: &TargetState) -> (JVec, JMat) {
        let (r, structure) = self.placed(t_s, target);
        let z_after = [structure[0][2], structure[1][2], structure[2][2]];
        let los = if target.direction {
            target.jet
        } else {
            jet::sub(&target.jet, &r)
        };
        let u = jet::scale(&los, jet::dot(&los, &los).sqrt().recip());
        let c = jet::dot(&z_after, &u);
        let targeting = if 1.0 + c.v > ANTIPARALLEL {
            jet::rodrigues(&jet::cross(&z_after, &u), Jet::ONE, (Jet::ONE + c).recip())
        } else {
            let x_axis = Vector3::new(structure[0][0].v, structure[1][0].v, structure[2][0].v);
            let half_turn = 2.0 * x_axis * x_axis.transpose() - Matrix3::identity();
            jet::jmat(&half_turn)
        };
        (r, jet::mat_mat(&targeting, &structure))
    }
}

/// The quintic profile `s(τ) = τ³(10 − 15τ + 6τ²)`, `τ = t_s/duration_s`, as a jet in time (1
/// from `duration_s` on): rest to rest, with zero rate and acceleration at both ends.
pub(crate) fn quintic(t_s: f64, duration_s: f64) -> Jet {
    if t_s >= duration_s {
        return Jet::ONE;
    }
    let inv_t = 1.0 / duration_s;
    let tau = Jet::new(t_s * inv_t, inv_t, 0.0);
    let tau3 = tau * tau * tau;
    tau3 * (Jet::constant(10.0) + tau.scale(-15.0) + (tau * tau).scale(6.0))
}

/// The command of a position `r` and attitude `dcm_hb` (body → LVLH) given as jets in LVLH:
/// `[ω_h×] = Ḋ Dᵀ`, `α_h = vee(D̈ Dᵀ)`, `ω_d = Dᵀ(ω_h + ω_f)`,
/// `α_d = Ḋᵀ(ω_h + ω_f) + Dᵀ(α_h + ω̇_f)` (the module docs).
pub(crate) fn desired_of(r: &JVec, dcm_hb: &JMat, frame: &Frame) -> Desired {
    let (q_hn, f) = (&frame.q_hn, &frame.motion);
    let (r_h_m, v_h_m_s, a_h_m_s2) = jet::split_vec(r);
    let (d, d_dot, d_ddot) = jet::split_mat(dcm_hb);
    let omega_h = vee(&(d_dot * d.transpose()));
    let alpha_h = vee(&(d_ddot * d.transpose()));
    let q_bh = Quat::from_attitude_matrix(&d.transpose());
    let w = omega_h + f.omega_hn_h;
    Desired {
        r_h_m,
        v_h_m_s,
        a_h_m_s2,
        q_bh,
        q_bn: q_bh * *q_hn,
        omega_bn_b: d.transpose() * w,
        alpha_bn_b: d_dot.transpose() * w + d.transpose() * (alpha_h + f.omega_dot_hn_h),
    }
}

/// The rotation `exp([φ×]) = I + a [φ×] + b [φ×]²` of the rotation vector `φ`, with
/// `a = sin θ/θ`, `b = (1 − cos θ)/θ²`, `θ = |φ|` (their series near 0), as jets.
pub(crate) fn exp_map(phi: &JVec) -> JMat {
    let theta2 = jet::dot(phi, phi);
    let (a, b) = if theta2.v > SMALL_ANGLE2 {
        let theta = theta2.sqrt();
        let (sin_t, cos_t) = theta.sin_cos();
        (sin_t * theta.recip(), (Jet::ONE - cos_t) * theta2.recip())
    } else {
        let t4 = theta2 * theta2;
        (
            Jet::ONE - theta2.scale(1.0 / 6.0) + t4.scale(1.0 / 120.0),
            Jet::constant(0.5) - theta2.scale(1.0 / 24.0) + t4.scale(1.0 / 720.0),
        )
    };
    jet::rodrigues(phi, a, b)
}

/// The rotation vector `φ` of a rotation `R` (`exp([φ×]) = R`, |φ| < π), as jets:
/// `v = vee(R − Rᵀ)/2 = sin θ â`, `cos θ = (tr R − 1)/2`, `φ = (θ/sin θ) v` (its series
/// `1 + sin²θ/6` near 0). Near θ = π the axis is ill-defined.
pub(crate) fn log_map(r: &JMat) -> JVec {
    let half = 0.5;
    let v = [
        (r[2][1] - r[1][2]).scale(half),
        (r[0][2] - r[2][0]).scale(half),
        (r[1][0] - r[0][1]).scale(half),
    ];
    let c = (r[0][0] + r[1][1] + r[2][2] - Jet::ONE).scale(half);
    let sin2 = jet::dot(&v, &v);
    let theta_per_sine = if sin2.v > SMALL_SINE2 || c.v <= 0.0 {
        let sine = sin2.sqrt();
        sine.atan2(c) * sine.recip()
    } else {
        Jet::ONE + sin2.scale(1.0 / 6.0)
    };
    jet::scale(&v, theta_per_sine)
}

impl Stage for SatGuidance {
    type Input = Frame;
    type Output = Desired;
    fn step(&mut self, tick: Tick, frame: &Frame) -> Desired {
        self.desired(tick.t_s, frame)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::{SatelliteSpec, plan};

    fn patent() -> (Plan, Vec<Vector3<f64>>, Vector3<f64>) {
        let r3 = 3f64.sqrt();
        let p = vec![
            Vector3::new(50.0 * r3, 0.0, -50.0),
            Vector3::new(-50.0 * r3, 0.0, -50.0),
            Vector3::new(0.0, 0.0, 100.0),
        ];
        let t = Vector3::new(100.0, -100.0, 100.0);
        let specs: Vec<_> = p
            .iter()
            .zip(["A", "B", "C"])
            .map(|(r, name)| SatelliteSpec {
                name: name.into(),
                r_h_m: *r,
                q_bh: Quat::IDENTITY,
            })
            .collect();
        (plan(&specs, &t).unwrap(), p, t)
    }

    const N: f64 = 1.0e-3;
    const TM: f64 = 600.0;

    fn guidance(i: usize) -> SatGuidance {
        let (pl, p, _) = patent();
        SatGuidance::new(&pl, i, &p[i], Motion::Still, TM)
    }

    /// The frame at attitude `q_hn` turning at (0, 0, N), the target still.
    fn frame(q_hn: Quat) -> Frame {
        Frame {
            q_hn,
            motion: FrameMotion {
                omega_hn_h: Vector3::new(0.0, 0.0, N),
                omega_dot_hn_h: Vector3::zeros(),
                radius_m: 7e6,
            },
            target: still(),
        }
    }

    fn still() -> TargetState {
        TargetState::fixed(&crate::planner::Aim::Point(patent().2))
    }

    #[test]
    fn manoeuvre_starts_at_the_placement_and_ends_at_the_plan() {
        let (pl, p, _) = patent();
        for (i, p_i) in p.iter().enumerate() {
            let g = guidance(i);
            let start = g.desired(0.0, &frame(Quat::IDENTITY));
            assert!((start.r_h_m - p_i).norm() < 1e-12);
            assert!(start.v_h_m_s.norm() < 1e-15 && start.a_h_m_s2.norm() < 1e-15);
            // Just before the end, continuity with the planner's values (quintic: error ~ ε³).
            let end = g.desired(TM - 1e-3, &frame(Quat::IDENTITY));
            let q_end = pl.satellites[i].q_bh_cmd;
            assert!((end.r_h_m - pl.satellites[i].r_after_h_m).norm() < 1e-9);
            assert!(crate::planner::slew(&end.q_bh, &q_end).0 < 1e-9);
            let at = g.desired(TM, &frame(Quat::IDENTITY));
            assert_eq!(at.q_bh, q_end);
            assert_eq!(at.r_h_m, pl.satellites[i].r_after_h_m);
        }
    }

    #[test]
    fn desired_boresight_points_at_the_target_throughout() {
        let (_, _, t) = patent();
        for i in 0..3 {
            let g = guidance(i);
            for k in 0..=60 {
                let d = g.desired(k as f64 * 10.0, &frame(Quat::IDENTITY));
                let bore = d.q_bh.transform_inverse(&Vector3::z());
                let los = (t - d.r_h_m).normalize();
                assert!(crate::attitude::angle_between(&bore, &los) < 1e-14);
            }
        }
    }

    #[test]
    fn rates_and_accelerations_match_finite_differences() {
        // Independent truth: central differences of the positions and attitudes themselves.
        let q_hn = |t: f64| Quat::from_axis_angle(&Vector3::z(), N * t);
        let h = 1e-2;
        for i in 0..3 {
            let g = guidance(i);
            for t in [37.0, 200.0, 300.0, 555.5] {
                let d = g.desired(t, &frame(q_hn(t)));
                let (dm, dp) = (
                    g.desired(t - h, &frame(q_hn(t - h))),
                    g.desired(t + h, &frame(q_hn(t + h))),
                );
                let v_fd = (dp.r_h_m - dm.r_h_m) / (2.0 * h);
                let a_fd = (dp.r_h_m - 2.0 * d.r_h_m + dm.r_h_m) / (h * h);
                assert!((d.v_h_m_s - v_fd).norm() < 1e-9, "{} {v_fd}", d.v_h_m_s);
                assert!((d.a_h_m_s2 - a_fd).norm() < 1e-8, "{} {a_fd}", d.a_h_m_s2);
                // A(q(t+h)) A(q(t−h))ᵀ ≈ I − 2h[ω×] (Ȧ = −[ω×]A), so its vector part ≈ h ω.
                let dq = dp.q_bn * dm.q_bn.conjugate();
                let w_fd = dq.with_positive_scalar().v / h;
                assert!(
                    (d.omega_bn_b - w_fd).norm() < 1e-11,
                    "{} {w_fd}",
                    d.omega_bn_b
                );
                let alpha_fd = (dp.omega_bn_b - dm.omega_bn_b) / (2.0 * h);
                assert!((d.alpha_bn_b - alpha_fd).norm() < 1e-11);
            }
        }
    }

    #[test]
    fn after_the_manoeuvre_the_satellite_holds_lvlh() {
        let g = guidance(2);
        let d = g.desired(TM + 100.0, &frame(Quat::IDENTITY));
        assert_eq!(d.v_h_m_s, Vector3::zeros());
        assert!(
            (d.q_bh.transform_inverse(&d.omega_bn_b) - Vector3::new(0.0, 0.0, N)).norm() < 1e-18
        );
    }
}
