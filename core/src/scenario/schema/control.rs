//! The mission's `control` section: which loops run, the position law's gains (eq 36), the
//! attitude law's gains and torque limit (eq 38–39), its integral action, what delivers the
//! torque, and the controllers' model of the chief — in the file's units, with every default.
//!
//! **Frames and units.** Body axes for the attitude gains and the torque; gains `k1` \[1/s²\],
//! `k2` \[1/s\] (as the README's table gives them), torques [N·m], the integral's clip \[rad\].
//!
//! **Equations.** The position law's `k1`, `k2` (eq 36) and the attitude law's `K_q`, `K_ω`
//! (eq 38–39), its integral `z = k_i ∫ e dt` clipped to `±limit_rad`; checked by
//! [`crate::scenario::Mission::check`], converted in [`crate::scenario::Scenario::new`].
//!
//! **Limits.** These types only describe; they accept any number.

use crate::allocation::AttitudeActuator;
use crate::chief::ControlModel;
use serde::{Deserialize, Serialize};

/// Controller settings (mission field `control`); every field optional.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlSettings {
    /// Position control (eq 36); off: free drift under eq 1–3, no thrust. Default on.
    pub position: bool,
    /// Attitude control (eq 38); off: no torque. Default on.
    pub attitude: bool,
    /// Attitude feed-forward: the gyrostat's coupling `ω × (Jω + h_w)` and the desired rate and
    /// acceleration, for the middle of each control period. Default on.
    pub feedforward: bool,
    /// Rate gain k1 [1/s], > 0. Default 0.1.
    pub k1: f64,
    /// Position gain k2 [1/s²], > 0. Default 0.0025.
    pub k2: f64,
    /// Quaternion gains (k_q1, k_q2, k_q3) [N·m], each > 0. Default (0.2, 0.2, 0.2).
    pub kq: [f64; 3],
    /// Rate gains (k_ω1, k_ω2, k_ω3) [N·m·s], each > 0. Default (2, 2, 2).
    pub kw: [f64; 3],
    /// Per-axis torque limit [N·m], > 0. Default 0.1.
    pub max_torque_nm: f64,
    /// What delivers the attitude torque: `Wheels` (default) or `Thrusters`.
    pub attitude_actuator: AttitudeActuator,
    /// With the estimate: carry the gyro's rate (a mean over its last interval, so half an
    /// interval and more old) forward to the control instant with guidance's desired angular
    /// acceleration, `ω̂ + α_d · age`. Default on; `false` flies on the rate as read.
    #[serde(skip_serializing_if = "is_true")]
    pub compensate_gyro_lag: bool,
    /// Integral action on the attitude error. Default: [`AttitudeIntegral::default`].
    #[serde(skip_serializing_if = "AttitudeIntegral::is_default")]
    pub attitude_integral: AttitudeIntegral,
    /// How the controllers model LVLH's motion: `TrueFrame` (default: the chief's actual rate,
    /// its derivative and radius, which under J2 or drag differ from the circular orbit's) or
    /// `Circular` (the patent's: `(0, 0, n)` at the circular radius). The same without J2 and
    /// drag.
    #[serde(skip_serializing_if = "ControlModel::is_default")]
    pub model: ControlModel,
}

fn is_true(v: &bool) -> bool {
    *v
}

/// Mission field `control.attitude_integral`: the attitude law's integral action. Its state is
/// `z = k_i ∫ e dt` \[rad\] (e = 2 q_e,v, the attitude error as a small rotation), clipped per
/// axis to `±limit_rad`, and the law adds `−(K_q/2) z`: the integral acts as an attitude offset,
/// so `k_i` does not depend on the gains' scale. It is frozen during the structure manoeuvre and
/// while the torque saturates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AttitudeIntegral {
    /// The integral gain k_i [1/s], ≥ 0 (0: no integral action). Default 0.02. The loop
    /// `J s³ + K_ω s² + (K_q/2) s + (K_q/2) k_i` is stable for `k_i < K_ω/J` on every axis.
    pub ki: f64,
    /// The anti-windup clip on `z` per axis \[rad\], > 0. Default 0.01.
    pub limit_rad: f64,
}

/// The default integral gain k_i [1/s].
pub const DEFAULT_ATTITUDE_KI: f64 = 0.02;
/// The default anti-windup clip of the attitude integral \[rad\].
pub const DEFAULT_ATTITUDE_INTEGRAL_LIMIT_RAD: f64 = 0.01;

impl Default for AttitudeIntegral {
    fn default() -> Self {
        AttitudeIntegral {
            ki: DEFAULT_ATTITUDE_KI,
            limit_rad: DEFAULT_ATTITUDE_INTEGRAL_LIMIT_RAD,
        }
    }
}

impl AttitudeIntegral {
    /// Whether every field has its default (the field is then left out of a saved file).
    pub fn is_default(&self) -> bool {
        *self == AttitudeIntegral::default()
    }
}

impl Default for ControlSettings {
    fn default() -> Self {
        ControlSettings {
            position: true,
            attitude: true,
            feedforward: true,
            k1: 0.1,
            k2: 0.0025,
            kq: [0.2; 3],
            kw: [2.0; 3],
            max_torque_nm: 0.1,
            attitude_actuator: AttitudeActuator::Wheels,
            compensate_gyro_lag: true,
            attitude_integral: AttitudeIntegral::default(),
            model: ControlModel::default(),
        }
    }
}
