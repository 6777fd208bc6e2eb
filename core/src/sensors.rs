//! Attitude sensors of seed 2: a three-axis rate-integrating gyro (IRU) and star trackers that
//! each measure one reference unit vector in body axes (DESIGN.md §5).
//!
//! **Frames and units.** Rates in body axes \[rad/s\]; reference directions in the inertial
//! frame N (unit); measurements in body axes (a unit vector plus noise); angles \[rad\].
//!
//! **Gyro** (seed 2 eq 33–34): `u = ω + b + η_v`, `ḃ = η_u`, with angle random walk
//! σ_v \[rad/s^½\] and rate random walk σ_u \[rad/s^{3/2}\]. A reading is the mean rate over the
//! sample interval Δt ending at the sample instant, which gives the exact discrete model
//! (Crassidis & Junkins, *Optimal Estimation of Dynamic Systems*, §7.2):
//!
//! ```text
//! b_{k+1} = b_k + σ_u √Δt N_k
//! u_{k+1} = ω_{k+1} + ½ (b_{k+1} + b_k) + √(σ_v²/Δt + σ_u² Δt/12) M_k
//! ```
//!
//! with `N_k, M_k` independent N(0, I₃). The first reading (k = 0) is `ω_0 + b_0 + …M_0`.
//! `ω_{k+1}` is the true mean rate over the interval: the scheduler takes it from the true
//! attitude increment, `φ/Δt` with φ the rotation vector of `q_{k+1} ⊗ q_k⁻¹` (what a
//! rate-integrating gyro accumulates, seed 2 eq 30), so a noise-free reading propagates the
//! attitude exactly even while the body accelerates. ([`mean_rate`])
//!
//! **Star tracker** (seed 2 eq 39): `z = A(q_bn) y + v`, `v ~ N(0, σ² I₃)`; no reading inside an
//! outage window `[start, end)`. The noise is isotropic in three dimensions, exactly the model
//! the filter's `R = σ² I` assumes, so the innovation test of [`crate::estimator`] is exact.
//!
//! **Limits.** No scale-factor or misalignment errors, no quantisation, no star-tracker field
//! of view or Sun/Earth exclusion, no latency. The scheduler decides when each sensor samples.

use crate::attitude::Quat;
use crate::chain::{Stage, Tick};
use crate::rng::Rng;
use nalgebra::Vector3;

/// Gyro parameters, SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct GyroConfig {
    /// Sample interval Δt \[s\], > 0.
    pub dt_s: f64,
    /// Angle random walk σ_v \[rad/s^½\], ≥ 0.
    pub arw_rad_per_sqrt_s: f64,
    /// Rate random walk σ_u \[rad/s^{3/2}\], ≥ 0.
    pub rrw_rad_per_s_sqrt_s: f64,
    /// True bias at t = 0, body axes \[rad/s\].
    pub initial_bias_rad_s: Vector3<f64>,
}

/// A gyro with its true, wandering bias and its own random stream.
#[derive(Clone, Debug, PartialEq)]
pub struct Gyro {
    bias_walk: f64,
    noise: f64,
    bias: Vector3<f64>,
    started: bool,
    rng: Rng,
}

impl Gyro {
    /// A gyro of `config` drawing from a stream seeded `seed`.
    pub fn new(config: &GyroConfig, seed: u64) -> Self {
        let dt = config.dt_s;
        let (sv, su) = (config.arw_rad_per_sqrt_s, config.rrw_rad_per_s_sqrt_s);
        Gyro {
            bias_walk: su * dt.sqrt(),
            noise: (sv * sv / dt + su * su * dt / 12.0).sqrt(),
            bias: config.initial_bias_rad_s,
            started: false,
            rng: Rng::new(seed),
        }
    }

    /// The true bias at the last sample \[rad/s\].
    pub fn bias(&self) -> Vector3<f64> {
        self.bias
    }

    /// The reading at a sample instant, given the true body rate then \[rad/s\].
    pub fn sample(&mut self, omega_b: &Vector3<f64>) -> Vector3<f64> {
        let mean_bias = if self.started {
            let previous = self.bias;
            self.bias += self.rng.normal3() * self.bias_walk;
            (self.bias + previous) * 0.5
        } else {
            self.started = true;
            self.bias
        };
        omega_b + mean_bias + self.rng.normal3() * self.noise
    }
}

impl Stage for Gyro {
    type Input = Vector3<f64>;
    type Output = Vector3<f64>;
    fn step(&mut self, _tick: Tick, omega_b: &Vector3<f64>) -> Vector3<f64> {
        self.sample(omega_b)
    }
}

/// The mean body rate over `dt` that turns `q_from` into `q_to` (both inertial → body):
/// the rotation vector of `q_to ⊗ q_from⁻¹` divided by `dt` \[rad/s\].
pub fn mean_rate(q_from: &Quat, q_to: &Quat, dt: f64) -> Vector3<f64> {
    crate::attitude::attitude_error(q_to, q_from) / dt
}

/// Star-tracker parameters, SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct StarTrackerConfig {
    /// The reference direction it measures, inertial axes, unit.
    pub reference_n: Vector3<f64>,
    /// Noise σ per axis \[rad\], > 0.
    pub sigma_rad: f64,
    /// Interval between readings \[s\], > 0.
    pub interval_s: f64,
    /// Windows `[start, end)` \[s\] without readings.
    pub outages_s: Vec<(f64, f64)>,
}

impl StarTrackerConfig {
    /// Whether `t_s` falls inside an outage window.
    pub fn in_outage(&self, t_s: f64) -> bool {
        self.outages_s.iter().any(|&(a, b)| t_s >= a && t_s < b)
    }
}

/// One vector reading, with what the filter needs to use it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VectorMeasurement {
    /// The measured direction, body axes (unit vector plus noise).
    pub z_b: Vector3<f64>,
    /// The reference direction, inertial axes, unit.
    pub reference_n: Vector3<f64>,
    /// Noise σ per axis \[rad\].
    pub sigma_rad: f64,
}

/// A star tracker with its own random stream.
#[derive(Clone, Debug, PartialEq)]
pub struct StarTracker {
    config: StarTrackerConfig,
    rng: Rng,
}

impl StarTracker {
    /// A tracker of `config` drawing from a stream seeded `seed`.
    pub fn new(config: &StarTrackerConfig, seed: u64) -> Self {
        StarTracker {
            config: config.clone(),
            rng: Rng::new(seed),
        }
    }

    /// Its configuration.
    pub fn config(&self) -> &StarTrackerConfig {
        &self.config
    }

    /// The reading at `t_s` of a body whose true attitude is `q_bn`, or `None` in an outage.
    pub fn measure(&mut self, t_s: f64, q_bn: &Quat) -> Option<VectorMeasurement> {
        if self.config.in_outage(t_s) {
            return None;
        }
        let c = &self.config;
        Some(VectorMeasurement {
            z_b: q_bn.transform(&c.reference_n) + self.rng.normal3() * c.sigma_rad,
            reference_n: c.reference_n,
            sigma_rad: c.sigma_rad,
        })
    }
}

impl Stage for StarTracker {
    type Input = Quat;
    type Output = Option<VectorMeasurement>;
    fn step(&mut self, tick: Tick, q_bn: &Quat) -> Option<VectorMeasurement> {
        self.measure(tick.t_s, q_bn)
    }
}
