//! The patent's two control laws (KR 10-0865904 eq 35–42).
//!
//! **Position, eq 35–37.** With `Ẍ = F(X, Ẋ) + U` (F the thrust-free right side of eq 1–3 in
//! LVLH), the feedback-linearising law
//!
//! ```text
//! U = −F(X, Ẋ) + Ẍ_d − k1(Ẋ − Ẋ_d) − k2(X − X_d)          (eq 36)
//! ```
//!
//! gives the error dynamics `ë + k1 ė + k2 e = 0` (eq 37). U is an acceleration [m/s²] in H;
//! the force demand is `m U` \[N\]. F is the controllers' model (`control.model`): eq 1–3 about
//! the circular chief, or with an integrated chief and `TrueFrame` the same relative motion
//! with the chief's actual frame rate, its derivative and radius
//! ([`crate::dynamics::relative_acceleration_h`]).
//!
//! **Attitude, eq 38–39, extended as flight laws are (DESIGN.md §10).** With `q` the attitude
//! relative to inertial space and `q_d` the desired one, `q_e = q ⊗ q_d⁻¹` (eq 39 written as a
//! product), its sign chosen so `q_e4 ≥ 0` (no unwinding), and
//!
//! ```text
//! τ = −K_q q_e,v − K_ω (ω − ω_r) − (K_q/2) z + τ_ff,   ω_r = A(q_e) ω_d          (eq 38)
//! τ_ff = ω_m × (J ω_m + h_w,m) + J (A(q_e) α_d,m − ω_m × ω_r,m)                 (feed-forward)
//! z ← clip(z + k_i T e, ±z_max),  e = 2 q_e,v                                  (integral)
//! ```
//!
//! each axis then clipped to `±max_torque_nm`. `ω_r` is the desired rate expressed in the actual
//! body axes (at zero error it is ω_d, as eq 38 prints).
//!
//! * **Feed-forward.** `ω × (J ω + h_w)` cancels the gyrostat's own coupling (the body's and the
//!   wheels' momentum, [`crate::dynamics`]) and `J(α_r − ω × ω_r)` is the torque that follows
//!   the desired rate's change seen in the turning body axes (Basilisk's `mrpFeedback` carries
//!   the same terms). With it the error obeys `J δω̇ = −K_q q_e,v − K_ω δω − (K_q/2) z + τ_ext`
//!   exactly. The torque is held over the control period T, so it is evaluated for the middle
//!   of the period ([`MidPeriod`]): `ω_d,m`, `α_d,m` extrapolated from this control instant's
//!   desired motion and the last one's (second order: the held torque's mean then differs from
//!   the continuous law's by `O(J d³ω_d/dt³ T²)`), `ω_m = ω + ω_r,m − ω_r` the rate carried with
//!   the reference, and `h_w,m = h_w + ḣ_w T/2` with the last period's wheel torque. Holding the
//!   start's value instead lags a changing feed-forward by `J (dα_d/dt) T/2`, which the loop
//!   turns into an error of about `J (dα_d/dt) T/K_q`. In a regulation run (ω_d = 0, α_d = 0, no wheel momentum) it vanishes and the
//!   law is eq 38 as printed.
//! * **Integral action** ([`AttitudeLaw::ki`]). `z` is an attitude offset \[rad\]: a constant
//!   external torque τ is held with zero steady error by `z = 2τ/K_q`, where without it the
//!   boresight would sit `2τ/K_q` off (10.8 arcsec for the gravity gradient on the patent's
//!   satellite A). The caller freezes it during the structure manoeuvre; it is frozen too while
//!   the torque saturates (conditional integration: the update is dropped when the torque it
//!   gives is clipped). Per axis the loop is `J s³ + K_ω s² + (K_q/2) s + (K_q/2) k_i`, stable
//!   for `k_i < K_ω/J` (Routh–Hurwitz).
//!
//! **What limits the tracking error left.** Measured through the 89.8° pass of
//! `missions/ground_pass.ron` (500 km, the line of sight turning at up to 0.86°/s) with ideal
//! sensing and every default (K_q = 0.2 N·m, K_ω = 2 N·m·s, k_i = 0.02 1/s): the in-pass p95 is
//! 0.52 arcsec at T = 0.5 s, 0.13 at 0.25 s and 0.021 at 0.1 s, second order in T: the part of
//! the held torque's mean that the mid-period feed-forward misses (`O(J d³ω_d/dt³ T²)`, the
//! extrapolation's and the held torque's own curvature), which the loop turns into an error
//! through `1/K_q`. It peaks just after the top of the pass, where the line of sight's angular
//! acceleration turns fastest. The integration step does not enter (0.52 arcsec at dt = 0.1 s
//! with T = 0.5 s), and the integral neither helps nor hurts here (0.49 arcsec without it: it
//! is for steady torques). Held from the period's start instead, the feed-forward lagged by
//! `J (dα_d/dt) T/2`: 24 arcsec p95 with the same settings. On the estimate the error is the
//! attitude knowledge's (3.3 arcsec p95 in the same pass with seed 2's sensors, pointing 3.4).

//! **Stability, eq 40–42.** For regulation, `L = Σ J_i ω_i²/(2k_qi) + |q_v|² + (q4 − 1)²` (eq 41)
//! has `L̇ = −Σ k_ωi ω_i²/k_qi + ω1ω2ω3 · c40` with
//! `c40 = (J2−J3)/k_q1 + (J3−J1)/k_q2 + (J1−J2)/k_q3` \[s²\]. Eq 40 (`c40 = 0`) removes the
//! indefinite term and gives eq 42, `L̇ ≤ 0`. Equal gains satisfy it; `K_q ∝ J` does not. The
//! proof assumes continuous, unsaturated torque.
//!
//! **Slew time at the torque limit** ([`slew_time_at_torque_limit`]). A rest-to-rest rotation
//! by θ about a fixed body axis ê at the largest torque the per-axis limit allows along ê,
//! `τ_ê = τ_max / max_i |ê_i|`, accelerating for half the time and braking for the other half:
//! `t = 2 √(θ J_ê / τ_ê)` with `J_ê = Σ J_i ê_i²`. It is the bang-bang minimum for an eigen-axis
//! slew and neglects the gyroscopic torque `ω × Jω`, which vanishes about a principal axis or
//! for a symmetric body; the closed loop (finite gains, rate limits of the feedback) is slower.

use crate::attitude::Quat;
use crate::dynamics::Inertia;
use crate::guidance::Desired;
use nalgebra::{Matrix2, Vector3};

/// Relative tolerance of the eq 40 check, as a fraction of `Σ J_i / k_qi`.
pub const EQ40_TOLERANCE: f64 = 1e-9;

/// The eq 40 expression `(J2−J3)/k_q1 + (J3−J1)/k_q2 + (J1−J2)/k_q3` \[s²\].
pub fn eq40_residual(j: &[f64; 3], kq: &[f64; 3]) -> f64 {
    (j[1] - j[2]) / kq[0] + (j[2] - j[0]) / kq[1] + (j[0] - j[1]) / kq[2]
}

/// Whether eq 40 holds within [`EQ40_TOLERANCE`].
pub fn eq40_holds(j: &[f64; 3], kq: &[f64; 3]) -> bool {
    let scale: f64 = (0..3).map(|i| j[i] / kq[i]).sum();
    eq40_residual(j, kq).abs() <= EQ40_TOLERANCE * scale
}

/// The rest-to-rest eigen-axis slew time \[s\] for `angle_rad` about the unit body axis `axis_b`,
/// diagonal inertia `j` \[kg·m²\] and per-axis torque limit `max_torque_nm` (see the module
/// docs). Zero for a zero angle; `max_torque_nm` must be positive.
pub fn slew_time_at_torque_limit(
    angle_rad: f64,
    axis_b: &Vector3<f64>,
    j: &[f64; 3],
    max_torque_nm: f64,
) -> f64 {
    let largest = axis_b.amax();
    if angle_rad <= 0.0 || largest == 0.0 {
        return 0.0;
    }
    let e = axis_b / axis_b.norm();
    let j_axis: f64 = (0..3).map(|i| j[i] * e[i] * e[i]).sum();
    let torque_axis = max_torque_nm / e.amax();
    2.0 * (angle_rad * j_axis / torque_axis).sqrt()
}

/// The Lyapunov candidate of eq 41 for an error quaternion `q_e` (unit, `q_e4 ≥ 0`) and rate
/// error `w_e` [rad/s]. `(q4 − 1)²` is computed as `(|q_v|²/(1 + q4))²`, which keeps its digits
/// near zero error.
pub fn lyapunov(j: &[f64; 3], kq: &[f64; 3], q_e: &Quat, w_e: &Vector3<f64>) -> f64 {
    let kinetic: f64 = (0..3).map(|i| j[i] * w_e[i] * w_e[i] / (2.0 * kq[i])).sum();
    let v2 = q_e.v.norm_squared();
    let one_minus_q4 = v2 / (1.0 + q_e.s);
    kinetic + v2 + one_minus_q4 * one_minus_q4
}

/// `q_e = q ⊗ q_d⁻¹` with `q_e4 ≥ 0` (eq 39).
pub fn attitude_error(q: &Quat, q_d: &Quat) -> Quat {
    (*q * q_d.conjugate()).with_positive_scalar()
}

/// `(q_e, ω_r, ω − ω_r)`: the attitude error, the reference rate in body axes and the rate
/// error ([`tracking_error`]).
pub type TrackingError = (Quat, Vector3<f64>, Vector3<f64>);

/// The tracking errors of eq 38 for attitude `q_bn` and rate `omega_bn_b` against `desired`:
/// `q_e` (eq 39) and the reference rate `ω_r = A(q_e) ω_d` in the actual body axes, so the rate
/// error is `ω − ω_r`.
pub fn tracking_error(q_bn: &Quat, omega_bn_b: &Vector3<f64>, desired: &Desired) -> TrackingError {
    let q_e = attitude_error(q_bn, &desired.q_bn);
    let w_r = q_e.transform(&desired.omega_bn_b);
    (q_e, w_r, omega_bn_b - w_r)
}

/// The position law, eq 36: the commanded thrust acceleration [m/s²] in LVLH, with `free_h`
/// the model's thrust-free acceleration F(X, Ẋ) at the satellite ([`crate::dynamics::RelativeOrbit::gravity_h`]
/// on the circular chief, [`crate::dynamics::relative_acceleration_h`] on the true frame).
pub fn position_law(
    free_h: &Vector3<f64>,
    k1: f64,
    k2: f64,
    r_h_m: &Vector3<f64>,
    v_h_m_s: &Vector3<f64>,
    desired: &Desired,
) -> Vector3<f64> {
    -free_h + desired.a_h_m_s2 - (v_h_m_s - desired.v_h_m_s) * k1 - (r_h_m - desired.r_h_m) * k2
}

/// The attitude controller of one satellite (eq 38–39 with feed-forward, integral action and
/// saturation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeLaw {
    /// Proportional gains K_q (diagonal) [N·m].
    pub kq: Vector3<f64>,
    /// Rate gains K_ω (diagonal) [N·m·s].
    pub kw: Vector3<f64>,
    /// Per-axis torque limit [N·m].
    pub max_torque_nm: f64,
    /// Add the feed-forward torque τ_ff.
    pub feedforward: bool,
    /// Integral gain k_i [1/s] (0: none).
    pub ki: f64,
    /// The integral's clip per axis \[rad\].
    pub integral_limit_rad: f64,
}

/// What the feed-forward is evaluated for: the desired motion in the middle of the held
/// period ([`MidPeriod`]) and the wheels' momentum then.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FeedForward {
    /// The desired rate, desired-body axes [rad/s].
    pub omega_bn_b: Vector3<f64>,
    /// The desired angular acceleration, desired-body axes [rad/s²].
    pub alpha_bn_b: Vector3<f64>,
    /// The wheels' momentum relative to the body, body axes [N·m·s].
    pub wheel_h_b_nms: Vector3<f64>,
}

/// The attitude law's output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TorqueCommand {
    /// Torque after saturation, body axes [N·m].
    pub torque_b_nm: Vector3<f64>,
    /// Whether any axis was clipped.
    pub saturated: bool,
    /// The integral state this torque carries \[rad\]: the updated one, or the one before when
    /// the update was frozen or would have saturated.
    pub integral_rad: Vector3<f64>,
}

impl AttitudeLaw {
    /// The torque for attitude `q_bn` and rate `omega_bn_b` (estimated) against `desired`,
    /// with the feed-forward `ff` and the integral state `integral_rad`, updated over
    /// `integrate_s` seconds (0: frozen).
    #[allow(clippy::too_many_arguments)]
    pub fn torque(
        &self,
        inertia: &Inertia,
        q_bn: &Quat,
        omega_bn_b: &Vector3<f64>,
        desired: &Desired,
        ff: &FeedForward,
        integral_rad: &Vector3<f64>,
        integrate_s: f64,
    ) -> TorqueCommand {
        let error = tracking_error(q_bn, omega_bn_b, desired);
        self.torque_on(inertia, omega_bn_b, &error, ff, integral_rad, integrate_s)
    }

    /// [`AttitudeLaw::torque`] given the [`tracking_error`] of `omega_bn_b` (and its
    /// attitude) against the desired attitude and rate: the same torque, for callers that
    /// evaluate several feed-forwards against one command.
    pub fn torque_on(
        &self,
        inertia: &Inertia,
        omega_bn_b: &Vector3<f64>,
        &(q_e, w_r, w_e): &TrackingError,
        ff: &FeedForward,
        integral_rad: &Vector3<f64>,
        integrate_s: f64,
    ) -> TorqueCommand {
        let mut tau = -self.kq.component_mul(&q_e.v) - self.kw.component_mul(&w_e);
        if self.feedforward {
            let w_rm = q_e.transform(&ff.omega_bn_b);
            let w_m = omega_bn_b + (w_rm - w_r);
            tau += w_m.cross(&(inertia.times(&w_m) + ff.wheel_h_b_nms))
                + inertia.times(&(q_e.transform(&ff.alpha_bn_b) - w_m.cross(&w_rm)));
        }
        let limit = self.max_torque_nm;
        let with = |z: &Vector3<f64>| {
            let t = tau - self.kq.component_mul(z) * 0.5;
            let clipped = t.map(|t| t.clamp(-limit, limit));
            TorqueCommand {
                saturated: clipped != t,
                torque_b_nm: clipped,
                integral_rad: *z,
            }
        };
        if integrate_s > 0.0 && self.ki > 0.0 {
            let z_max = self.integral_limit_rad;
            let z = (integral_rad + q_e.v * (2.0 * self.ki * integrate_s))
                .map(|z| z.clamp(-z_max, z_max));
            let c = with(&z);
            if !c.saturated {
                return c;
            }
        }
        with(integral_rad)
    }
}

/// The desired motion in the middle of a held control period, extrapolated from the desired
/// rate and acceleration at this control instant and the last (see the module docs): with
/// `j = (α_k − α_{k−1})/T_{k−1}`, `α_m = α_k + j T/2` and `ω_m = ω_k + α_k T/2 + j T²/8`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MidPeriod {
    last: Option<(f64, Vector3<f64>)>,
}

impl MidPeriod {
    /// The feed-forward of `desired` (at `t_s`) for the middle of a period of `hold_s`, with the
    /// wheels' momentum `wheel_h_b_nms` then.
    pub fn feedforward(
        &self,
        desired: &Desired,
        t_s: f64,
        hold_s: f64,
        wheel_h_b_nms: Vector3<f64>,
    ) -> FeedForward {
        let half = 0.5 * hold_s;
        let jerk = match self.last {
            Some((t0, alpha0)) if t_s > t0 => (desired.alpha_bn_b - alpha0) / (t_s - t0),
            _ => Vector3::zeros(),
        };
        FeedForward {
            omega_bn_b: desired.omega_bn_b + desired.alpha_bn_b * half + jerk * (0.5 * half * half),
            alpha_bn_b: desired.alpha_bn_b + jerk * half,
            wheel_h_b_nms,
        }
    }

    /// Keeps `desired` at `t_s` as the last control instant's.
    pub fn remember(&mut self, desired: &Desired, t_s: f64) {
        self.last = Some((t_s, desired.alpha_bn_b));
    }
}

/// Spectral radius of the sampled loop `ë = −k1 ė − k2 e` under a zero-order hold of `t` seconds
/// (double-integrator plant, the linearisation of both control laws).
pub fn sampled_loop_radius(k1: f64, k2: f64, t: f64) -> f64 {
    let m = Matrix2::new(
        1.0 - k2 * t * t / 2.0,
        t - k1 * t * t / 2.0,
        -k2 * t,
        1.0 - k1 * t,
    );
    // Eigenvalues of a 2×2 real matrix from its trace and determinant.
    let (tr, det) = (m.trace(), m.determinant());
    let disc = tr * tr / 4.0 - det;
    if disc >= 0.0 {
        let s = disc.sqrt();
        (tr / 2.0 + s).abs().max((tr / 2.0 - s).abs())
    } else {
        det.abs().sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq40_holds_for_equal_gains_and_fails_for_gains_proportional_to_inertia() {
        let j = [10.0, 12.0, 8.0];
        assert!(eq40_holds(&j, &[0.3, 0.3, 0.3]));
        assert!(eq40_residual(&j, &[0.3, 0.3, 0.3]).abs() < 1e-15);
        assert!(!eq40_holds(&j, &[1.0, 1.2, 0.8]));
        // A symmetric body satisfies it with any gains.
        assert!(eq40_holds(&[5.0, 5.0, 5.0], &[1.0, 2.0, 3.0]));
        // Unequal gains can satisfy it too: 4/k1 − 2/k2 − 2/k3 = 4 − 3 − 1 = 0.
        assert!(eq40_holds(&j, &[1.0, 2.0 / 3.0, 2.0]));
        assert!(!eq40_holds(&j, &[1.0, 0.7, 2.0]));
    }

    /// Bang-bang about `axis` for the computed time, integrated by the truth dynamics' RK4: the
    /// body must turn by `angle` and end at rest. Truth: the rigid-body equations, not the
    /// closed form.
    fn integrate_bang_bang(axis: Vector3<f64>, angle: f64, j: [f64; 3], tau: f64) -> (f64, f64) {
        use crate::dynamics::{Actuation, RelativeOrbit, SatState, World, rk4_step};
        let test_chief = || {
            crate::chief::ChiefModel::new(
                crate::orbit::CircularOrbit::new(7.2e6, 0.0, 0.0, 0.0).unwrap(),
                Default::default(),
                0.0,
            )
        };
        let t = slew_time_at_torque_limit(angle, &axis, &j, tau);
        let orbit = RelativeOrbit::new(7.2e6, 1e-3);
        let inertia = Inertia::new(j);
        let steps = 20_000;
        let dt = t / steps as f64;
        // Every axis at its limit in the direction of ê's component: the torque along ê.
        let e = axis.normalize();
        let torque = e * (tau / e.amax());
        let mut state = SatState {
            r_h_m: Vector3::zeros(),
            v_h_m_s: Vector3::zeros(),
            q_bn: Quat::IDENTITY,
            omega_bn_b: Vector3::zeros(),
        };
        for k in 0..steps {
            let sign = if k < steps / 2 { 1.0 } else { -1.0 };
            let u = Actuation {
                torque_b_nm: torque * sign,
                ..Default::default()
            };
            state = rk4_step(
                &World::new(&orbit, &test_chief(), &inertia),
                &state,
                &u,
                0.0,
                dt,
            );
        }
        (state.q_bn.angle_rad(), state.omega_bn_b.norm())
    }

    #[test]
    fn slew_time_turns_the_body_by_the_angle_and_stops_it() {
        // A principal axis of an asymmetric body, and a skew axis of a symmetric one (no
        // gyroscopic torque in either case, so the closed form is exact).
        let cases = [
            (Vector3::z(), 2.0, [10.0, 12.0, 8.0], 0.1),
            (Vector3::new(1.0, 1.0, 1.0), 1.0, [5.0; 3], 0.05),
            (Vector3::new(0.0, -3.0, 1.0), 0.3, [7.0; 3], 0.2),
        ];
        for (axis, angle, j, tau) in cases {
            let (turned, rate) = integrate_bang_bang(axis, angle, j, tau);
            // RK4 with 20 000 steps of a piecewise-constant torque: exact to rounding.
            assert!(
                (turned - angle).abs() < 1e-9,
                "{axis:?}: turned {turned}, wanted {angle}"
            );
            assert!(rate < 1e-12, "{axis:?}: ends at {rate} rad/s");
        }
        // Closed form on a principal axis: 2√(θJ/τ) = 2√(2·8/0.1) s.
        let t = slew_time_at_torque_limit(2.0, &Vector3::z(), &[10.0, 12.0, 8.0], 0.1);
        assert!((t - 2.0 * 160f64.sqrt()).abs() < 1e-12);
        assert_eq!(
            slew_time_at_torque_limit(0.0, &Vector3::z(), &[1.0; 3], 0.1),
            0.0
        );
        assert_eq!(
            slew_time_at_torque_limit(1.0, &Vector3::zeros(), &[1.0; 3], 0.1),
            0.0
        );
    }

    #[test]
    fn lyapunov_is_zero_only_at_rest_on_target() {
        let j = [10.0, 12.0, 8.0];
        let kq = [0.2; 3];
        assert_eq!(lyapunov(&j, &kq, &Quat::IDENTITY, &Vector3::zeros()), 0.0);
        let q = Quat::from_axis_angle(&Vector3::x(), 1e-6);
        // |q_v|² ≈ (θ/2)², (q4 − 1)² ≈ (θ²/8)²: relative accuracy kept at a microradian.
        let l = lyapunov(&j, &kq, &q, &Vector3::zeros());
        assert!((l / 0.25e-12 - 1.0).abs() < 1e-9);
    }

    #[test]
    fn saturation_clips_each_axis() {
        let law = AttitudeLaw {
            kq: Vector3::repeat(10.0),
            kw: Vector3::repeat(1.0),
            max_torque_nm: 0.1,
            feedforward: false,
            ki: 0.0,
            integral_limit_rad: 0.01,
        };
        let desired = Desired::regulation(Quat::IDENTITY);
        let inertia = Inertia::new([1.0; 3]);
        let q = Quat::from_axis_angle(&Vector3::new(1.0, 0.0, 0.0), 0.5);
        let ff = FeedForward::default();
        let z = Vector3::zeros();
        let c = law.torque(
            &inertia,
            &q,
            &Vector3::new(0.0, 0.01, 0.0),
            &desired,
            &ff,
            &z,
            0.0,
        );
        assert!(c.saturated);
        assert_eq!(c.torque_b_nm, Vector3::new(-0.1, -0.01, 0.0));
        // The short way round: a 350° error is a −10° one.
        let q = Quat::from_axis_angle(&Vector3::z(), 350f64.to_radians());
        let c = law.torque(&inertia, &q, &Vector3::zeros(), &desired, &ff, &z, 0.0);
        assert_eq!(c.torque_b_nm.z, 0.1);
    }

    /// The default gains (K_q = 0.2 N·m, K_ω = 2 N·m·s) with the feed-forward, a torque limit
    /// and an integral gain, clipped at 0.01 rad.
    fn default_gains(max_torque_nm: f64, ki: f64) -> AttitudeLaw {
        AttitudeLaw {
            kq: Vector3::repeat(0.2),
            kw: Vector3::repeat(2.0),
            max_torque_nm,
            feedforward: true,
            ki,
            integral_limit_rad: 0.01,
        }
    }

    #[test]
    fn the_mid_period_feedforward_is_exact_for_a_linear_acceleration() {
        // Truth: α(t) = α0 + j t and ω(t) = ω0 + α0 t + j t²/2 in closed form; the
        // extrapolation from t0 and t1 to t1 + T/2 is exact for them.
        let (w0, a0, j) = (
            Vector3::new(1e-3, -2e-3, 5e-4),
            Vector3::new(2e-5, 1e-5, -3e-5),
            Vector3::new(-4e-7, 6e-7, 1e-7),
        );
        let at = |t: f64| Desired {
            omega_bn_b: w0 + a0 * t + j * (0.5 * t * t),
            alpha_bn_b: a0 + j * t,
            ..Desired::regulation(Quat::IDENTITY)
        };
        let (t1, hold) = (0.5, 0.4);
        let mut mid = MidPeriod::default();
        // Without a last instant it is the first-order carry ω + α T/2.
        let first = mid.feedforward(&at(0.0), 0.0, hold, Vector3::zeros());
        assert_eq!(first.alpha_bn_b, a0);
        assert!((first.omega_bn_b - (w0 + a0 * 0.2)).norm() < 1e-18);
        mid.remember(&at(0.0), 0.0);
        let h = Vector3::new(0.0, 0.0, 3.0);
        let ff = mid.feedforward(&at(t1), t1, hold, h);
        let want = at(t1 + 0.5 * hold);
        assert!((ff.alpha_bn_b - want.alpha_bn_b).norm() < 1e-18, "{ff:?}");
        assert!((ff.omega_bn_b - want.omega_bn_b).norm() < 1e-17, "{ff:?}");
        assert_eq!(ff.wheel_h_b_nms, h);
    }

    #[test]
    fn the_integral_is_clipped_and_frozen_while_the_torque_saturates() {
        let law = default_gains(0.1, 0.5);
        let inertia = Inertia::new([10.0, 12.0, 8.0]);
        let desired = Desired::regulation(Quat::IDENTITY);
        let ff = FeedForward::default();
        let z0 = Vector3::new(0.001, 0.0, -0.002);
        // A small error: z grows by k_i T e, e = 2 q_e,v, and the torque carries −(K_q/2) z.
        let q = Quat::from_axis_angle(&Vector3::x(), 1e-3);
        let c = law.torque(&inertia, &q, &Vector3::zeros(), &desired, &ff, &z0, 0.5);
        let e = q.v * 2.0;
        assert!((c.integral_rad - (z0 + e * 0.25)).norm() < 1e-15, "{c:?}");
        let expected = -law.kq.component_mul(&q.v) - law.kq.component_mul(&c.integral_rad) * 0.5;
        assert!((c.torque_b_nm - expected).norm() < 1e-15, "{c:?}");
        assert!(!c.saturated);
        // Frozen (0 s): z is kept as it was.
        let c = law.torque(&inertia, &q, &Vector3::zeros(), &desired, &ff, &z0, 0.0);
        assert_eq!(c.integral_rad, z0);
        // A long period pushes z past its clip on x: clipped to +0.01.
        let c = law.torque(&inertia, &q, &Vector3::zeros(), &desired, &ff, &z0, 100.0);
        assert_eq!(c.integral_rad.x, 0.01);
        // A large error saturates the torque (K_q sin(1) = 0.17 N·m > 0.1): the update is
        // dropped.
        let q = Quat::from_axis_angle(&Vector3::x(), 2.0);
        let c = law.torque(&inertia, &q, &Vector3::zeros(), &desired, &ff, &z0, 0.5);
        assert!(c.saturated);
        assert_eq!(c.integral_rad, z0);
    }

    #[test]
    fn the_feedforward_cancels_the_gyrostat_coupling() {
        // Truth: at zero error the law's torque is exactly what keeps the body on the desired
        // motion, ω × (Jω + h_w) + J(α − ω × ω) with ω = ω_d (the gyrostat's Euler equation
        // solved for the torque).
        let law = default_gains(1.0, 0.0);
        let inertia = Inertia::new([10.0, 12.0, 8.0]);
        let w = Vector3::new(0.01, -0.02, 0.015);
        let alpha = Vector3::new(1e-4, 2e-4, -1e-4);
        let h = Vector3::new(0.3, -0.1, 2.0);
        let desired = Desired {
            omega_bn_b: w,
            alpha_bn_b: alpha,
            ..Desired::regulation(Quat::IDENTITY)
        };
        // No period to extrapolate over: the feed-forward of `desired` at its own instant.
        let ff = MidPeriod::default().feedforward(&desired, 0.0, 0.0, h);
        let c = law.torque(
            &inertia,
            &Quat::IDENTITY,
            &w,
            &desired,
            &ff,
            &Vector3::zeros(),
            0.0,
        );
        let jv = Vector3::new(10.0, 12.0, 8.0);
        let want = w.cross(&(jv.component_mul(&w) + h)) + jv.component_mul(&alpha);
        assert!(
            (c.torque_b_nm - want).norm() < 1e-16,
            "{} {want}",
            c.torque_b_nm
        );
    }
}
