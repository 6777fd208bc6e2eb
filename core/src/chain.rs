//! The stage interface of the GN&C chain (DESIGN.md §6) and the ideal stages of this version.
//!
//! The chain, per satellite and control period, is
//!
//! ```text
//! sensors → estimator → guidance → control → allocation → actuators → dynamics
//! ```
//!
//! Every stage is a [`Stage`]: a validated configuration, private state, and
//! `step(tick, &Input) -> Output` over small `Copy` structs. The scheduler in [`crate::sim`]
//! calls them in that order. Here are the *ideal* stages — sensors that report the true state
//! and an estimator that passes it on. A mission with sensors replaces the
//! first two for the attitude by the gyro and star trackers of [`crate::sensors`] (also
//! [`Stage`]s) and the MEKF of [`crate::estimator`], which the scheduler steps on the gyro's
//! own clock. The allocation stage is the thrust-allocation QP of [`crate::allocation`]; the
//! actuators (body-fixed thrusters, proportional or pulsed, and momentum-limited wheels) are
//! the satellite's own, in [`crate::sim`].
//!
//! **Frames and units.** As in [`crate::dynamics`]: LVLH `H` positions \[m\] and velocities [m/s],
//! inertial-to-body attitude `q_bn`, body rate relative to inertial in body axes [rad/s], forces
//! \[N\], torques [N·m].

use crate::attitude::Quat;
use crate::dynamics::SatState;
use nalgebra::Vector3;

/// One scheduler tick: `t_s = index · dt` exactly (no accumulated time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tick {
    /// Tick number from the start of the run.
    pub index: u64,
    /// Simulated time \[s\].
    pub t_s: f64,
}

/// One stage of the chain.
pub trait Stage {
    /// What the stage reads each step.
    type Input;
    /// What it produces.
    type Output;
    /// Advance the stage to `tick` and produce its output.
    fn step(&mut self, tick: Tick, input: &Self::Input) -> Self::Output;
}

/// What the sensors deliver. Ideal sensors deliver the true state itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurements {
    /// The true state (ideal sensing).
    pub truth: SatState,
}

/// The estimator's belief about one satellite, used by control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavState {
    /// Position, LVLH \[m\].
    pub r_h_m: Vector3<f64>,
    /// Velocity, LVLH [m/s].
    pub v_h_m_s: Vector3<f64>,
    /// Attitude, inertial → body.
    pub q_bn: Quat,
    /// Body rate relative to inertial, body axes [rad/s].
    pub omega_bn_b: Vector3<f64>,
}

/// Sensors that report the true state exactly.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IdealSensors;

impl Stage for IdealSensors {
    type Input = SatState;
    type Output = Measurements;
    fn step(&mut self, _tick: Tick, truth: &SatState) -> Measurements {
        Measurements { truth: *truth }
    }
}

/// An estimator that passes ideal measurements on as the estimate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IdealEstimator;

impl Stage for IdealEstimator {
    type Input = Measurements;
    type Output = NavState;
    fn step(&mut self, _tick: Tick, m: &Measurements) -> NavState {
        NavState {
            r_h_m: m.truth.r_h_m,
            v_h_m_s: m.truth.v_h_m_s,
            q_bn: m.truth.q_bn,
            omega_bn_b: m.truth.omega_bn_b,
        }
    }
}

/// What the reaction wheels must still deliver once the thrusters' torque `B_τ f` is added:
/// per body axis `i`, `min_b_nm[i] ≤ command_b_nm[i] − (B_τ f)[i] ≤ max_b_nm[i]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelTorque {
    /// The attitude law's torque command, body axes [N·m].
    pub command_b_nm: Vector3<f64>,
    /// The least torque each axis's wheel can deliver now [N·m] (−τ_max, or 0 for a wheel
    /// full in the positive direction: `ḣ_w = −τ_w`, so a negative torque would fill it).
    pub min_b_nm: Vector3<f64>,
    /// The most torque each axis's wheel can deliver now [N·m] (τ_max, or 0 for a wheel full
    /// in the negative direction).
    pub max_b_nm: Vector3<f64>,
}

/// The force and torque a satellite asks of its actuators, in body axes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Demand {
    /// Force, body axes \[N\].
    pub force_b_n: Vector3<f64>,
    /// Torque, body axes [N·m], asked of the thrusters.
    pub torque_b_nm: Vector3<f64>,
    /// With reaction wheels: the torque they are commanded and what they can deliver now;
    /// the thrusters' torque must leave them able to (torque-first allocation).
    pub wheels: Option<WheelTorque>,
}
