//! Attitude determination: the multiplicative extended Kalman filter (MEKF) of Lefferts, Markley
//! & Shuster 1982 (seed 2's ref. \[2\]) on a gyro and vector measurements (DESIGN.md §5).
//!
//! **Frames and units.** The estimate is `q̂ = q̂_bn` (inertial → body) and the gyro bias `b̂`
//! (body axes, \[rad/s\]). The error state is `δx = [δθ, δb]` \[rad, rad/s\] with the true
//! attitude `q = δq(δθ) ⊗ q̂` (so δθ is a small rotation in body axes) and `δb = b − b̂`. The
//! covariance `P` is 6×6 in those units.
//!
//! **Propagation** over a gyro interval Δt with the reading `u` (the mean rate over it):
//!
//! ```text
//! ω̂ = u − b̂                                          (seed 2 eq 31)
//! q̂ ← [ω̂/|ω̂| sin(|ω̂|Δt/2), cos(|ω̂|Δt/2)] ⊗ q̂        (exact for constant ω̂, seed 2 eq 32)
//! Φ = exp(F Δt),  F = [[−[ω̂×], −I], [0, 0]]
//! Φ11 = I − Δt·sinc θ [ω̂×] + Δt²·(1 − cos θ)/θ² [ω̂×]²,      θ = |ω̂|Δt
//! Φ12 = Δt²·(1 − cos θ)/θ² [ω̂×] − Δt I − Δt³·(θ − sin θ)/θ³ [ω̂×]²
//! P ← Φ P Φᵀ + Q,  Q = [[(σ_v²Δt + σ_u²Δt³/3) I, −σ_u²Δt²/2 I], [−σ_u²Δt²/2 I, σ_u²Δt I]]
//! ```
//!
//! The three coefficients are evaluated without cancellation (`(1 − cos θ)/θ² = ½ sinc²(θ/2)`,
//! a series for `(θ − sin θ)/θ³` below θ = 0.1), so Φ is exact to rounding at any rate. Only the
//! non-zero 3×3 blocks are multiplied.
//!
//! **Update** with one vector measurement `z` of the reference `y` (seed 2 eq 39):
//!
//! ```text
//! ŷ = A(q̂) y,  H = [[ŷ×], 0],  S = H P Hᵀ + σ² I,  ν = z − ŷ
//! χ² = νᵀ S⁻¹ ν   — rejected, counted and not applied if χ² > gate
//! K = P Hᵀ S⁻¹,  δx = K ν
//! P ← (I − K H) P (I − K H)ᵀ + σ² K Kᵀ                  (Joseph form, seed 2 eq 27)
//!   = M − M[:, 0..3] Gᵀ + σ² K Kᵀ,  M = P − G P[0..3, :],  G = K [ŷ×]   (H's zero block skipped)
//! q̂ ← normalise([δθ/2, 1] ⊗ q̂),  b̂ ← b̂ + δb            (multiplicative reset)
//! ```
//!
//! Several vectors at one instant are applied one after another, each with its own gate; with
//! independent noise this equals the batch update. Under the filter's model ν ~ N(0, S), so χ²
//! follows the χ² distribution with 3 degrees of freedom: [`DEFAULT_GATE_CHI2`] (16.27) rejects
//! 0.1 % of good measurements.
//!
//! Seed 2 ran a 7-state additive EKF on the quaternion; the MEKF is what its own reference
//! derives, keeps the quaternion unit, and has a non-singular 6×6 covariance.
//!
//! **Limits.** The filter's noise model is the gyro's own (σ_v, σ_u): no tuning margin. No
//! scale-factor or misalignment states. Attitude errors must stay small (well under a radian)
//! for the linearisation to hold.

use crate::attitude::Quat;
pub use crate::attitude::{attitude_error, rotation};
use crate::sensors::VectorMeasurement;
use nalgebra::{Matrix3, Matrix6, Matrix6x3, Vector3, Vector6};

/// Innovation gate: the 99.9 % point of the χ² distribution with 3 degrees of freedom.
pub const DEFAULT_GATE_CHI2: f64 = 16.266_236_196_238_13;

/// Filter settings, SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MekfConfig {
    /// Gyro angle random walk σ_v \[rad/s^½\].
    pub arw_rad_per_sqrt_s: f64,
    /// Gyro rate random walk σ_u \[rad/s^{3/2}\].
    pub rrw_rad_per_s_sqrt_s: f64,
    /// Innovation gate on χ² (3 degrees of freedom), > 0.
    pub gate_chi2: f64,
}

/// What became of one vector measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum UpdateOutcome {
    /// Applied; its innovation χ².
    Accepted(f64),
    /// Failed the gate (or its innovation covariance was not usable); not applied.
    Rejected(f64),
}

/// The MEKF state: estimate, covariance and counters.
#[derive(Clone, Debug, PartialEq)]
pub struct Mekf {
    q: Quat,
    bias: Vector3<f64>,
    p: Matrix6<f64>,
    /// The discrete noise `[Q11, Q12, Q22]` of the last interval `q_dt`.
    noise: [f64; 3],
    q_dt: f64,
    config: MekfConfig,
    accepted: u64,
    rejected: u64,
}

/// `(θ − sin θ)/θ³`, accurate for every θ ≥ 0.
fn theta_minus_sin_over_cube(theta: f64) -> f64 {
    if theta < 0.1 {
        let t2 = theta * theta;
        1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0))
    } else {
        (theta - theta.sin()) / (theta * theta * theta)
    }
}

/// `sin x / x`, with its limit 1 at 0.
fn sinc(x: f64) -> f64 {
    if x == 0.0 { 1.0 } else { x.sin() / x }
}

/// The non-trivial blocks `(Φ11, Φ12)` of `Φ = exp(F Δt)` for the rate `omega` (the others are
/// `Φ21 = 0`, `Φ22 = I`).
pub fn transition(omega: &Vector3<f64>, dt: f64) -> (Matrix3<f64>, Matrix3<f64>) {
    let theta = omega.norm() * dt;
    transition_parts(omega, dt, theta, sinc(0.5 * theta))
}

/// [`transition`] given `θ = |ω| dt` and `sinc(θ/2)`.
fn transition_parts(
    omega: &Vector3<f64>,
    dt: f64,
    theta: f64,
    half: f64,
) -> (Matrix3<f64>, Matrix3<f64>) {
    let w = omega.cross_matrix();
    let w2 = w * w;
    let a = dt * sinc(theta);
    let b = dt * dt * 0.5 * half * half;
    let c = dt * dt * dt * theta_minus_sin_over_cube(theta);
    let phi11 = Matrix3::identity() - w * a + w2 * b;
    let phi12 = w * b - Matrix3::identity() * dt - w2 * c;
    (phi11, phi12)
}

/// The exact attitude step for a constant body rate `omega` over `dt`:
/// `[ω/|ω| sin(|ω|dt/2), cos(|ω|dt/2)] ⊗ q`.
pub fn rotate(q: &Quat, omega: &Vector3<f64>, dt: f64) -> Quat {
    let half = 0.5 * omega.norm() * dt;
    rotate_parts(q, omega, dt, half, sinc(half))
}

/// [`rotate`] given the half angle `|ω| dt / 2` and its sinc.
fn rotate_parts(q: &Quat, omega: &Vector3<f64>, dt: f64, half: f64, sinc_half: f64) -> Quat {
    let dq = Quat {
        v: omega * (0.5 * dt * sinc_half),
        s: half.cos(),
    };
    (dq * *q).normalized()
}

/// The per-axis discrete noise `[Q11, Q12, Q22]` of `config`'s gyro over `dt`:
/// `σ_v²Δt + σ_u²Δt³/3`, `−σ_u²Δt²/2`, `σ_u²Δt`.
pub fn discrete_noise(config: &MekfConfig, dt: f64) -> [f64; 3] {
    let (sv2, su2) = (
        config.arw_rad_per_sqrt_s.powi(2),
        config.rrw_rad_per_s_sqrt_s.powi(2),
    );
    [
        sv2 * dt + su2 * dt.powi(3) / 3.0,
        -su2 * dt * dt / 2.0,
        su2 * dt,
    ]
}

/// `P ← Φ P Φᵀ + Q` for `Φ = [[Φ11, Φ12], [0, I]]` and the per-axis discrete noise
/// `Q = [[q11 I, q12 I], [q12 I, q22 I]]`, multiplying only the non-zero 3×3 blocks.
pub fn propagate_covariance(
    p: &mut Matrix6<f64>,
    phi11: &Matrix3<f64>,
    phi12: &Matrix3<f64>,
    [q11, q12, q22]: [f64; 3],
) {
    let paa = p.fixed_view::<3, 3>(0, 0).into_owned();
    let pab = p.fixed_view::<3, 3>(0, 3).into_owned();
    let pbb = p.fixed_view::<3, 3>(3, 3).into_owned();
    let m1 = *phi11 * paa + *phi12 * pab.transpose();
    let pab_new = *phi11 * pab + *phi12 * pbb;
    let paa_new = m1 * phi11.transpose() + pab_new * phi12.transpose();
    let paa_new = (paa_new + paa_new.transpose()) * 0.5 + Matrix3::identity() * q11;
    let pab_new = pab_new + Matrix3::identity() * q12;
    let pbb_new = pbb + Matrix3::identity() * q22;
    p.fixed_view_mut::<3, 3>(0, 0).copy_from(&paa_new);
    p.fixed_view_mut::<3, 3>(0, 3).copy_from(&pab_new);
    p.fixed_view_mut::<3, 3>(3, 0)
        .copy_from(&pab_new.transpose());
    p.fixed_view_mut::<3, 3>(3, 3).copy_from(&pbb_new);
}

impl Mekf {
    /// A filter starting from the estimate `q0` (inertial → body) and `bias0` \[rad/s\] with
    /// covariance `p0` (6×6, symmetric positive definite, in the error-state units).
    pub fn new(q0: Quat, bias0: Vector3<f64>, p0: Matrix6<f64>, config: MekfConfig) -> Self {
        Mekf {
            q: q0.normalized(),
            bias: bias0,
            p: p0,
            noise: [0.0; 3],
            q_dt: f64::NAN,
            config,
            accepted: 0,
            rejected: 0,
        }
    }

    /// The attitude estimate q̂_bn.
    pub fn attitude(&self) -> Quat {
        self.q
    }

    /// The bias estimate b̂ \[rad/s\].
    pub fn bias(&self) -> Vector3<f64> {
        self.bias
    }

    /// The error covariance P.
    pub fn covariance(&self) -> &Matrix6<f64> {
        &self.p
    }

    /// The attitude block of P \[rad²\].
    pub fn attitude_covariance(&self) -> Matrix3<f64> {
        self.p.fixed_view::<3, 3>(0, 0).into_owned()
    }

    /// The 1σ attitude uncertainty per body axis \[rad\].
    pub fn attitude_sigma(&self) -> Vector3<f64> {
        Vector3::new(self.p[(0, 0)], self.p[(1, 1)], self.p[(2, 2)]).map(f64::sqrt)
    }

    /// The rate estimate ω̂ = u − b̂ for the reading `u` \[rad/s\].
    pub fn rate(&self, u: &Vector3<f64>) -> Vector3<f64> {
        u - self.bias
    }

    /// Measurements applied so far.
    pub fn accepted(&self) -> u64 {
        self.accepted
    }

    /// Measurements rejected by the gate so far.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Propagate over `dt` \[s\] with the gyro reading `u` \[rad/s\], the mean rate over it.
    pub fn propagate(&mut self, u: &Vector3<f64>, dt: f64) {
        let omega = self.rate(u);
        // The attitude step and Φ both need |ω| and sinc of the half angle: the step's
        // `0.5·|ω|·dt` and Φ's `0.5·(|ω|·dt)` are the same number (halving is exact) unless
        // `0.5·|ω|` is subnormal, so the sinc is shared when their bits agree.
        let norm = omega.norm();
        let half = 0.5 * norm * dt;
        let sinc_half = sinc(half);
        self.q = rotate_parts(&self.q, &omega, dt, half, sinc_half);
        let theta = norm * dt;
        let theta_half = 0.5 * theta;
        let sinc_theta_half = if theta_half.to_bits() == half.to_bits() {
            sinc_half
        } else {
            sinc(theta_half)
        };
        if dt != self.q_dt {
            self.noise = discrete_noise(&self.config, dt);
            self.q_dt = dt;
        }
        let (phi11, phi12) = transition_parts(&omega, dt, theta, sinc_theta_half);
        propagate_covariance(&mut self.p, &phi11, &phi12, self.noise);
    }

    /// Apply one vector measurement, unless its innovation fails the χ² gate.
    pub fn update(&mut self, m: &VectorMeasurement) -> UpdateOutcome {
        let y_b = self.q.transform(&m.reference_n);
        // H = [Hθ, 0]: only P's first three columns (and rows) meet it.
        let h_theta = y_b.cross_matrix();
        let r = m.sigma_rad * m.sigma_rad;
        let p = &self.p;
        let pht: Matrix6x3<f64> = p.fixed_view::<6, 3>(0, 0) * h_theta.transpose();
        let s = h_theta * pht.fixed_view::<3, 3>(0, 0) + Matrix3::identity() * r;
        let nu = m.z_b - y_b;
        let Some(s_inv) = s.try_inverse() else {
            self.rejected += 1;
            return UpdateOutcome::Rejected(f64::INFINITY);
        };
        let chi2 = nu.dot(&(s_inv * nu));
        if chi2.is_nan() || chi2 > self.config.gate_chi2 {
            self.rejected += 1;
            return UpdateOutcome::Rejected(chi2);
        }
        let k = pht * s_inv;
        let dx: Vector6<f64> = k * nu;
        // Joseph form by blocks: with G = K Hθ (6×3), I − K H = I − [G, 0], so
        // M = (I − KH) P = P − G P[0..3, :] and M (I − KH)ᵀ = M − M[:, 0..3] Gᵀ.
        let g = k * h_theta;
        let m_p = p - g * p.fixed_view::<3, 6>(0, 0);
        let joseph = m_p - m_p.fixed_view::<6, 3>(0, 0) * g.transpose();
        let p = joseph + k * k.transpose() * r;
        self.p = (p + p.transpose()) * 0.5;
        let dtheta = dx.fixed_rows::<3>(0).into_owned();
        let dq = Quat {
            v: dtheta * 0.5,
            s: 1.0,
        };
        self.q = (dq * self.q).normalized();
        self.bias += dx.fixed_rows::<3>(3);
        self.accepted += 1;
        UpdateOutcome::Accepted(chi2)
    }

    /// Normalised estimation error squared of the attitude block for the true attitude
    /// `q_true`: `δθᵀ P_θθ⁻¹ δθ` (χ² with 3 degrees of freedom for a consistent filter).
    pub fn attitude_nees(&self, q_true: &Quat) -> f64 {
        self.nees_of_attitude_error(&attitude_error(q_true, &self.q))
    }

    /// [`Mekf::attitude_nees`] for an attitude error δθ already at hand.
    pub fn nees_of_attitude_error(&self, dtheta: &Vector3<f64>) -> f64 {
        match self.attitude_covariance().cholesky() {
            Some(c) => dtheta.dot(&c.solve(dtheta)),
            None => f64::INFINITY,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Φ against nalgebra's matrix exponential of F Δt (Padé scaling and squaring), an
    /// independent algorithm, for rates from zero to a turn per step.
    #[test]
    fn transition_is_the_matrix_exponential() {
        for (w, dt) in [
            (Vector3::zeros(), 0.5),
            (Vector3::new(0.0, 0.0, 0.00106), 0.5),
            (Vector3::new(1e-9, -2e-9, 3e-9), 0.5),
            (Vector3::new(0.01, -0.02, 0.03), 0.5),
            (Vector3::new(0.05, 0.1, -0.07), 1.0),
            (Vector3::new(1.0, 2.0, -3.0), 2.0),
        ] {
            let mut f = Matrix6::zeros();
            f.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(-w.cross_matrix()));
            f.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&(-Matrix3::<f64>::identity()));
            let e = (f * dt).exp();
            let (p11, p12) = transition(&w, dt);
            let d11 = (p11 - e.fixed_view::<3, 3>(0, 0)).abs().max();
            let d12 = (p12 - e.fixed_view::<3, 3>(0, 3)).abs().max();
            let scale = 1.0 + (w.norm() * dt).powi(2);
            assert!(d11 < 1e-13 * scale, "Φ11 off by {d11:e} at ω = {w:?}");
            assert!(d12 < 1e-13 * dt * scale, "Φ12 off by {d12:e} at ω = {w:?}");
            assert_eq!(e.fixed_view::<3, 3>(3, 0).abs().max(), 0.0);
        }
    }

    /// The series branch of (θ − sin θ)/θ³ meets the direct formula at θ = 0.1.
    #[test]
    fn series_branch_is_continuous() {
        let below = theta_minus_sin_over_cube(0.1 - 1e-12);
        let above = theta_minus_sin_over_cube(0.1);
        assert!((below - above).abs() < 1e-13, "{below} vs {above}");
    }

    /// The exact step equals the quaternion exponential of ½Ω(ω)Δt taken as a series of the
    /// 4×4 kinematics matrix (patent eq 4–5).
    #[test]
    fn rotate_matches_kinematics_exponential() {
        let w = Vector3::new(0.3, -0.2, 0.5);
        let dt = 0.7;
        let q = Quat::from_axis_angle(&Vector3::new(1.0, 2.0, 2.0).normalize(), 0.4);
        let mut om = nalgebra::Matrix4::zeros();
        om.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(-w.cross_matrix()));
        om.fixed_view_mut::<3, 1>(0, 3).copy_from(&w);
        om.fixed_view_mut::<1, 3>(3, 0).copy_from(&(-w.transpose()));
        let e = (om * (0.5 * dt)).exp();
        let v = e * nalgebra::Vector4::new(q.v.x, q.v.y, q.v.z, q.s);
        let r = rotate(&q, &w, dt);
        let d = (nalgebra::Vector4::new(r.v.x, r.v.y, r.v.z, r.s) - v)
            .abs()
            .max();
        assert!(d < 1e-15, "{d:e}");
    }

    /// Round trip through a quaternion product: the error is rounding of unit-size components
    /// (ε ≈ 1.1e-16), doubled by δθ = 2δq_v, so 1e-15 absolute is a few ulps.
    #[test]
    fn attitude_error_inverts_rotation() {
        let q = Quat::from_axis_angle(&Vector3::new(0.0, 0.6, 0.8), 1.0);
        let d = Vector3::new(1e-4, -2e-4, 3e-5);
        let e = attitude_error(&(rotation(&d) * q), &q);
        assert!((e - d).norm() < 1e-15, "{:e}", (e - d).norm());
    }
}
