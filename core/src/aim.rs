//! Aiming a boresight from where the satellite is (`guidance.aim_from: Position`): guidance's
//! attitude command turned so that body +z follows the line of sight from the satellite's own
//! position, velocity and acceleration to the target.
//!
//! **Frames and units.** LVLH `H`; `D = dcm_hb` (body → LVLH) of a command, its boresight
//! `b = D e_z`; rates [rad/s] and accelerations [rad/s²] as in [`crate::guidance`].
//!
//! **Equations.** The unit line of sight `u = ℓ/|ℓ|`, `ℓ = T − r` (or the star's direction),
//! with `u̇, ü` from the jets of `T` and of `(r, ṙ, r̈)`. The command is carried from the last
//! control instant by the minimal rotation that puts its boresight on `u`,
//! `D_t = R(b_prev → u) D_prev`, `R(a → b) = I + [v×] + [v×]²/(1 + c)`, `v = a × b`,
//! `c = a·b` (consecutive lines of sight are close, so `c ≈ 1`), and turned about `u` by the
//! roll rate it was given then, `D = Rot(u, ρ_prev Δt) D_t`. The roll rate follows guidance's,
//! `ω_∥ = ω_g·u`, and pulls towards guidance's roll: `ρ = w (ω_∥ + k φ)`, where `φ` is the
//! angle about `u` from `D`'s x axis to that of guidance's command aligned on `u`,
//! `R(b_g → u) D_g`, `k` = [`ROLL_GAIN`], and `w = ((1 + b_g·u)/2)²` fades guidance's roll out
//! where `u` turns away from its boresight `b_g` (at `u = −b_g` the aligned command has no
//! unique roll). The rates are those of this command:
//!
//! ```text
//! ω_h = u × u̇ + ρ u,        α_h = u × ü + w ω̇_∥ u + ρ u̇,   ω̇_∥ = α_g·u + ω_g·u̇
//! ω_d = Dᵀ(ω_h + ω_f),      α_d = Dᵀ(α_h − ω_h × ω_f + ω̇_f)
//! ```
//!
//! with `ω_f, ω̇_f` LVLH's rate and its derivative in the controllers' model
//! ([`FrameMotion`]; `(0, 0, n)` and 0 on the circular chief).
//!
//! On station (`u = b_g`) this is guidance's command, its roll within `ω̇_∥ Δt²` and pulled
//! back; far from it the boresight still follows the line of sight, through every direction,
//! with no singular geometry.
//!
//! Only `ü`, and so `α_h`, reads the satellite's acceleration: [`Aimer::orient`] computes the
//! command's attitude and rate once, and [`Aimed::desired`] its angular acceleration for each
//! acceleration it is given (the control instant's, with the last period's thrust and with this
//! one's), bit for bit what [`Aimer::aim`] gives.
//!
//! **Limits.** The command keeps a state, the last control instant's attitude, so it depends on
//! the path taken; `ẇ` is left out of `α_h` (it only changes the roll).

use crate::attitude::Quat;
use crate::chief::FrameMotion;
use crate::guidance::Desired;
use crate::jet;
#[cfg(test)]
use crate::jet::JVec;
use crate::target::TargetState;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// Below this `1 + b_g·u` guidance's roll reference is not used.
const NO_ROLL_REFERENCE: f64 = 1e-9;

/// How fast the command's roll is pulled onto guidance's \[1/s\] (a 20 s time constant).
pub const ROLL_GAIN: f64 = 0.05;

/// The aiming state of one satellite: the command of the last control instant, its roll rate
/// and its time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Aimer {
    last: Option<(Matrix3<f64>, f64, f64)>,
}

/// `R(a → b)`: the minimal rotation taking unit `a` onto unit `b` (`a·b` not near −1).
fn minimal_rotation(a: &Vector3<f64>, b: &Vector3<f64>) -> Matrix3<f64> {
    let v = a.cross(b);
    let k = v.cross_matrix();
    Matrix3::identity() + k + k * k / (1.0 + a.dot(b))
}

/// The unit line of sight `(u, u̇, ü)` from `from` = (position, velocity, acceleration) in
/// LVLH to `target` (its direction for a star), by jets: what [`LineOfSight`] computes in two
/// parts.
#[cfg(test)]
fn line_of_sight(
    target: &TargetState,
    from: &[Vector3<f64>; 3],
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let u_jet: JVec = if target.direction {
        target.jet
    } else {
        let r: JVec = std::array::from_fn(|i| jet::Jet::new(from[0][i], from[1][i], from[2][i]));
        jet::sub(&target.jet, &r)
    };
    let u_jet = jet::scale(&u_jet, jet::dot(&u_jet, &u_jet).sqrt().recip());
    jet::split_vec(&u_jet)
}

/// [`line_of_sight`] split at the acceleration: `u` and `u̇` from the position and velocity,
/// and what `ü` needs of them, so that `ü` for each acceleration costs a few products. With
/// `ℓ = T − r` (or the star's direction), `n = ℓ·ℓ`, `s = √n`, `k = 1/s`: `u = k ℓ`, and the
/// second derivatives are the jets' own formulas (the same operations in the same order, so
/// `ü` is bit for bit [`line_of_sight`]'s).
#[derive(Clone, Copy, Debug)]
struct LineOfSight {
    /// `ℓ`'s second derivative without the satellite's acceleration (the target's), its value
    /// and `2ℓ̇`.
    l_dd0: Vector3<f64>,
    l_v: Vector3<f64>,
    two_l_d: Vector3<f64>,
    /// `2 ℓ̇ᵢ ℓ̇ᵢ` per axis (in `n̈`), `ṡ²`, `2 ṡ ṡ k` (in `k̈`), `s`, `k`, `k²`, `k̇`.
    n_dd_parts: Vector3<f64>,
    s_d2: f64,
    k_dd_part: f64,
    s: f64,
    k: f64,
    k2: f64,
    k_d: f64,
    /// Whether the satellite's acceleration enters (a point target).
    moving: bool,
}

impl LineOfSight {
    /// The line of sight from position and velocity `r_v` to `target`, and `(u, u̇)`.
    fn new(
        target: &TargetState,
        r_v: &[Vector3<f64>; 2],
    ) -> (LineOfSight, Vector3<f64>, Vector3<f64>) {
        let moving = !target.direction;
        let t = &target.jet;
        let (r, v) = if moving {
            (r_v[0], r_v[1])
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        let l: [jet::Jet; 3] = std::array::from_fn(|i| {
            if moving {
                jet::Jet::new(t[i].v - r[i], t[i].d - v[i], t[i].dd)
            } else {
                t[i]
            }
        });
        let n = jet::dot(&l, &l);
        let s = n.v.sqrt();
        let s_d = 0.5 * n.d / s;
        let k = 1.0 / s;
        let k2 = k * k;
        let k_d = -s_d * k2;
        let los = LineOfSight {
            l_dd0: Vector3::new(l[0].dd, l[1].dd, l[2].dd),
            l_v: Vector3::new(l[0].v, l[1].v, l[2].v),
            two_l_d: Vector3::new(2.0 * l[0].d, 2.0 * l[1].d, 2.0 * l[2].d),
            n_dd_parts: Vector3::new(
                2.0 * l[0].d * l[0].d,
                2.0 * l[1].d * l[1].d,
                2.0 * l[2].d * l[2].d,
            ),
            s_d2: s_d * s_d,
            k_dd_part: 2.0 * s_d * s_d * k,
            s,
            k,
            k2,
            k_d,
            moving,
        };
        let u = los.l_v * k;
        let u_dot = Vector3::from_fn(|i, _| l[i].d * k + l[i].v * k_d);
        (los, u, u_dot)
    }

    /// `ü` with the satellite's acceleration `a_h`.
    fn u_ddot(&self, a_h: &Vector3<f64>) -> Vector3<f64> {
        let l_dd = if self.moving {
            self.l_dd0 - a_h
        } else {
            self.l_dd0
        };
        let p = Vector3::from_fn(|i, _| {
            l_dd[i] * self.l_v[i] + self.n_dd_parts[i] + self.l_v[i] * l_dd[i]
        });
        let n_dd = p[0] + p[1] + p[2];
        let s_dd = (0.5 * n_dd - self.s_d2) / self.s;
        let k_dd = (self.k_dd_part - s_dd) * self.k2;
        Vector3::from_fn(|i, _| l_dd[i] * self.k + self.two_l_d[i] * self.k_d + self.l_v[i] * k_dd)
    }
}

/// A command aimed at one instant, before the satellite's acceleration is known: everything
/// but the angular acceleration, which alone reads the acceleration (through `ü`).
/// [`Aimed::desired`] completes it, as often as the acceleration changes.
#[derive(Clone, Debug)]
pub struct Aimed {
    guided: Desired,
    los: LineOfSight,
    /// `Dᵀ` (LVLH → body) of the command.
    d_t: Matrix3<f64>,
    q_bh: Quat,
    q_bn: Quat,
    omega_bn_b: Vector3<f64>,
    /// `ω_h`, the roll rate `ρ`, `w ω̇_∥` and the frame's `ω_f`, `ω̇_f`.
    omega_h: Vector3<f64>,
    roll_rate: f64,
    w_omega_par_dot: f64,
    u: Vector3<f64>,
    u_dot: Vector3<f64>,
    w_f: Vector3<f64>,
    w_f_dot: Vector3<f64>,
}

impl Aimed {
    /// The command with the satellite's acceleration `a_h` (LVLH [m/s²]): bit for bit what
    /// [`Aimer::aim`] gives from `(r, v, a_h)`.
    pub fn desired(&self, a_h: &Vector3<f64>) -> Desired {
        let (u, u_dot) = (self.u, self.u_dot);
        let u_ddot = self.los.u_ddot(a_h);
        let alpha_h = u.cross(&u_ddot) + u * self.w_omega_par_dot + u_dot * self.roll_rate;
        Desired {
            q_bh: self.q_bh,
            q_bn: self.q_bn,
            omega_bn_b: self.omega_bn_b,
            alpha_bn_b: self.d_t * (alpha_h - self.omega_h.cross(&self.w_f) + self.w_f_dot),
            ..self.guided
        }
    }
}

impl Aimer {
    /// Guidance's command `guided` at `t_s` aimed from `from` = (position, velocity, acceleration) in
    /// LVLH [m, m/s, m/s²] at `target`; `q_hn` is LVLH's attitude and `frame` its motion in
    /// the controllers' model. With `keep`, the result becomes the state the next call starts from
    /// (at control instants; a sample in between must not change the run).
    #[allow(clippy::too_many_arguments)]
    pub fn aim(
        &mut self,
        t_s: f64,
        guided: &Desired,
        q_hn: &Quat,
        frame: &FrameMotion,
        target: &TargetState,
        from: &[Vector3<f64>; 3],
        keep: bool,
    ) -> Desired {
        self.orient(t_s, guided, q_hn, frame, target, &[from[0], from[1]], keep)
            .desired(&from[2])
    }

    /// [`Aimer::aim`] from position and velocity alone: the command's attitude and rate, which
    /// do not depend on the acceleration, computed once however many accelerations
    /// [`Aimed::desired`] is then given.
    #[allow(clippy::too_many_arguments)]
    pub fn orient(
        &mut self,
        t_s: f64,
        guided: &Desired,
        q_hn: &Quat,
        frame: &FrameMotion,
        target: &TargetState,
        r_v: &[Vector3<f64>; 2],
        keep: bool,
    ) -> Aimed {
        // `u` and `u̇` do not read the acceleration.
        let (los, u, u_dot) = LineOfSight::new(target, r_v);
        let (w_f, w_f_dot) = (frame.omega_hn_h, frame.omega_dot_hn_h);
        // Guidance's command in H: attitude, rate, acceleration.
        let d_g = guided.q_bh.attitude_matrix().transpose();
        let omega_g = d_g * guided.omega_bn_b - w_f;
        let alpha_g = d_g * guided.alpha_bn_b + omega_g.cross(&w_f) - w_f_dot;
        let b_g = d_g.column(2).into_owned();
        // Carried from the last command with its roll rate.
        let (d_prev, rate_prev, t_prev) = self.last.unwrap_or((d_g, 0.0, t_s));
        let d_t = minimal_rotation(&d_prev.column(2).into_owned(), &u) * d_prev;
        let axis = Unit::new_unchecked(u);
        let d = Rotation3::from_axis_angle(&axis, rate_prev * (t_s - t_prev)).matrix() * d_t;
        // Its roll rate: guidance's, and towards guidance's roll.
        let c_g = b_g.dot(&u);
        let w = (0.5 * (1.0 + c_g)).powi(2);
        let phi = if 1.0 + c_g > NO_ROLL_REFERENCE {
            let x_ga = minimal_rotation(&b_g, &u) * d_g.column(0);
            let x = d.column(0);
            u.dot(&x.cross(&x_ga)).atan2(x.dot(&x_ga))
        } else {
            0.0
        };
        let omega_par = omega_g.dot(&u);
        let omega_par_dot = alpha_g.dot(&u) + omega_g.dot(&u_dot);
        let roll_rate = w * (omega_par + ROLL_GAIN * phi);
        if keep {
            self.last = Some((d, roll_rate, t_s));
        }
        let omega_h = u.cross(&u_dot) + u * roll_rate;
        let d_t = d.transpose();
        let q_bh = Quat::from_attitude_matrix(&d_t).with_positive_scalar();
        Aimed {
            guided: *guided,
            los,
            d_t,
            q_bh,
            q_bn: q_bh * *q_hn,
            omega_bn_b: d_t * (omega_h + w_f),
            omega_h,
            roll_rate,
            w_omega_par_dot: w * omega_par_dot,
            u,
            u_dot,
            w_f,
            w_f_dot,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::Aim;

    fn circular(n: f64) -> FrameMotion {
        FrameMotion {
            omega_hn_h: Vector3::new(0.0, 0.0, n),
            omega_dot_hn_h: Vector3::zeros(),
            radius_m: 7e6,
        }
    }

    /// A command whose boresight is on `u` with a roll, at rest in H turning as `frame`.
    fn command_in(u: &Vector3<f64>, roll: f64, frame: &FrameMotion) -> Desired {
        let d = minimal_rotation(&Vector3::z(), u)
            * Rotation3::from_axis_angle(&Vector3::z_axis(), roll).matrix();
        let q_bh = Quat::from_attitude_matrix(&d.transpose()).with_positive_scalar();
        Desired {
            r_h_m: Vector3::zeros(),
            v_h_m_s: Vector3::zeros(),
            a_h_m_s2: Vector3::zeros(),
            q_bh,
            q_bn: q_bh,
            omega_bn_b: d.transpose() * frame.omega_hn_h,
            alpha_bn_b: d.transpose() * frame.omega_dot_hn_h,
        }
    }

    fn command_on(u: &Vector3<f64>, roll: f64, n: f64) -> Desired {
        command_in(u, roll, &circular(n))
    }

    #[test]
    fn the_split_line_of_sight_is_the_jets_bit_for_bit() {
        // Truth: the jets' own arithmetic (`line_of_sight`), for a moving point target and a
        // star, from a moving, accelerating satellite.
        let moving = TargetState {
            jet: std::array::from_fn(|i| {
                jet::Jet::new(
                    100.0 - 37.0 * i as f64,
                    0.3 + 0.1 * i as f64,
                    -2e-3 * i as f64,
                )
            }),
            direction: false,
        };
        let star = TargetState {
            jet: [
                jet::Jet::new(0.6, 1e-4, -3e-7),
                jet::Jet::new(0.0, -2e-4, 1e-7),
                jet::Jet::new(0.8, 0.5e-4, 2e-7),
            ],
            direction: true,
        };
        let r_v = [
            Vector3::new(-86.6, 1.5, -50.0),
            Vector3::new(0.02, -0.01, 0.3),
        ];
        for target in [moving, star] {
            let (los, u, u_dot) = LineOfSight::new(&target, &r_v);
            for a in [Vector3::zeros(), Vector3::new(1e-4, -3e-5, 7e-6)] {
                let (u0, u_dot0, u_ddot0) = line_of_sight(&target, &[r_v[0], r_v[1], a]);
                assert_eq!((u, u_dot, los.u_ddot(&a)), (u0, u_dot0, u_ddot0));
            }
        }
    }

    #[test]
    fn on_station_it_is_guidances_command() {
        let n = 1e-3;
        let target = TargetState::fixed(&Aim::Point(Vector3::new(100.0, -100.0, 100.0)));
        let r = Vector3::new(-86.6, 0.0, -50.0);
        let u = (Vector3::new(100.0, -100.0, 100.0) - r).normalize();
        let guided = command_on(&u, 0.7, n);
        let mut aimer = Aimer::default();
        let a = aimer.aim(
            0.0,
            &guided,
            &Quat::IDENTITY,
            &circular(n),
            &target,
            &[r, Vector3::zeros(), Vector3::zeros()],
            true,
        );
        assert!(crate::control::attitude_error(&a.q_bh, &guided.q_bh).angle_rad() < 1e-14);
        assert!((a.omega_bn_b - guided.omega_bn_b).norm() < 1e-17);
        assert!(a.alpha_bn_b.norm() < 1e-20);
        // In a frame that turns about every axis and speeds up (the perturbed chief's), the
        // command at rest in H is still guidance's, with the frame's own ω̇ as its α.
        let frame = FrameMotion {
            omega_hn_h: Vector3::new(0.0, 2e-6, 1.1e-3),
            omega_dot_hn_h: Vector3::new(0.0, 3e-9, -2e-9),
            radius_m: 7e6,
        };
        let guided = command_in(&u, 0.7, &frame);
        let a = Aimer::default().aim(
            0.0,
            &guided,
            &Quat::IDENTITY,
            &frame,
            &target,
            &[r, Vector3::zeros(), Vector3::zeros()],
            true,
        );
        assert!((a.omega_bn_b - guided.omega_bn_b).norm() < 1e-17);
        assert!((a.alpha_bn_b - guided.alpha_bn_b).norm() < 1e-21);
    }

    #[test]
    fn rates_follow_the_line_of_sight_through_the_far_side_of_the_target() {
        // A satellite flying past the target at 1 m/s, 20 m above it: the line of sight turns
        // through 180°, opposite guidance's boresight (+z) half way. The command's
        // boresight stays on it, and its rate and acceleration match finite differences of
        // the command's own boresight.
        let n = 1e-3;
        let t_pos = Vector3::new(0.0, 0.0, 100.0);
        let target = TargetState::fixed(&Aim::Point(t_pos));
        let guided = command_on(&Vector3::z(), 0.3, n);
        let path = |t: f64| Vector3::new(-100.0 + t, 5.0, 120.0);
        let mut aimer = Aimer::default();
        let dt = 0.5;
        let mut prev: Option<(Vector3<f64>, Vector3<f64>)> = None;
        for k in 0..=400 {
            let t = k as f64 * dt;
            let r = path(t);
            let a = aimer.aim(
                t,
                &guided,
                &Quat::IDENTITY,
                &circular(n),
                &target,
                &[r, Vector3::x(), Vector3::zeros()],
                true,
            );
            let d = a.q_bh.attitude_matrix().transpose();
            let b = d.column(2).into_owned();
            assert!((b - (t_pos - r).normalize()).norm() < 1e-12, "t = {t}");
            let omega_h = d * a.omega_bn_b - Vector3::new(0.0, 0.0, n);
            if let Some((b_prev, w_prev)) = prev {
                // ḃ = ω × b, by central difference of the midpoint.
                let rate = (b - b_prev) / dt;
                let mid = (omega_h + w_prev) * 0.5;
                let predicted = mid.cross(&((b + b_prev) * 0.5));
                assert!(
                    (rate - predicted).norm() < 2e-4 * rate.norm().max(1e-6),
                    "t = {t}: {rate} {predicted}"
                );
            }
            assert!(a.q_bh.s.is_finite() && a.alpha_bn_b.iter().all(|v| v.is_finite()));
            prev = Some((b, omega_h));
        }
    }
}
