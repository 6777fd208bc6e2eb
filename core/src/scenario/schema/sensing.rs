//! The mission's `sensing` and `sensors` sections and the filter's (`estimator`): which
//! attitude the laws read, the gyro and the star trackers of seed 2 with their faults and
//! exclusions, and the MEKF's initial errors and gate — in the file's units, with every default.
//!
//! **Frames and units.** Body axes; noise in arcsec and arcsec/√s, biases in deg/h, scale
//! factors in ppm, misalignments in arcsec, angles in deg, times \[s\].
//!
//! **Equations.** None here: the sensor models and the filter ([`crate::sensors`],
//! [`crate::estimator`]) read these after the one conversion to SI.
//!
//! **Limits.** These types only describe; they accept any number.

use super::{is_zero, is_zero3};
use crate::estimator;
use crate::navigation::InitialErrors;
use serde::{Deserialize, Serialize};

/// Which attitude and rate the attitude law and the force demand use (mission field
/// `sensing`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Sensing {
    /// The true attitude and rate.
    #[default]
    Ideal,
    /// The filter's q̂ and ω̂ = u − b̂ (needs `sensors`).
    Estimated,
}

/// Mission field `sensors`: the attitude sensors every satellite carries.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// The gyro. Default: seed 2's.
    #[serde(default)]
    pub gyro: Gyro,
    /// The star trackers, any number. Default: none.
    #[serde(default)]
    pub star_trackers: Vec<StarTracker>,
}

/// Mission field `sensors.gyro`; every field optional, defaults from seed 2 (§7 of the paper).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Gyro {
    /// Sample interval \[s\], a whole multiple of `sim.dt_s`. Default 0.5.
    pub dt_s: f64,
    /// Angle random walk σ_v [arcsec/s^½], ≥ 0. Default 0.006.
    pub arw_arcsec_per_sqrt_s: f64,
    /// Rate random walk σ_u [arcsec/s^{3/2}], ≥ 0. Default 0.000023.
    pub rrw_arcsec_per_s_sqrt_s: f64,
    /// True bias at t = 0, body axes \[deg/h\]. Default (0.1, 0.1, 0.1).
    pub initial_bias_deg_per_h: [f64; 3],
    /// Scale-factor error per axis \[ppm\], truth only: the gyro reads `(I + S) R(m) ω`.
    /// Default (0, 0, 0).
    #[serde(skip_serializing_if = "is_zero3")]
    pub scale_factor_ppm: [f64; 3],
    /// Misalignment of the gyro's axes, a small rotation vector m from body to gyro axes
    /// \[arcsec\], truth only. Default (0, 0, 0).
    #[serde(skip_serializing_if = "is_zero3")]
    pub misalignment_arcsec: [f64; 3],
}

impl Default for Gyro {
    fn default() -> Self {
        Gyro {
            dt_s: 0.5,
            arw_arcsec_per_sqrt_s: 0.006,
            rrw_arcsec_per_s_sqrt_s: 0.000023,
            initial_bias_deg_per_h: [0.1; 3],
            scale_factor_ppm: [0.0; 3],
            misalignment_arcsec: [0.0; 3],
        }
    }
}

/// One entry of `sensors.star_trackers`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StarTracker {
    /// The reference direction it measures, inertial axes; any non-zero length (normalised).
    pub reference_direction: [f64; 3],
    /// Noise σ per axis \[arcsec\], > 0. Default 5.33 (seed 2).
    #[serde(default = "default_tracker_noise")]
    pub noise_arcsec: f64,
    /// Interval between readings \[s\], a whole multiple of `sensors.gyro.dt_s`. Default 30.
    #[serde(default = "default_tracker_interval")]
    pub interval_s: f64,
    /// Windows `(start, end)` \[s\] without readings, 0 ≤ start < end. Default: none.
    #[serde(default)]
    pub outages_s: Vec<(f64, f64)>,
    /// The small rotation m from the mounting the filter assumes to the tracker's true one
    /// \[arcsec\], truth only: the reading is `R(m) A(q) y + v`. Default (0, 0, 0).
    #[serde(default, skip_serializing_if = "is_zero3")]
    pub misalignment_arcsec: [f64; 3],
    /// No reading while the Sun is within this angle of the tracker's line of sight (its
    /// reference direction) \[deg\], 0 ≤ · < 180; 0: no exclusion. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub sun_exclusion_deg: f64,
    /// No reading while any part of the Earth's disc seen from the satellite is within this
    /// angle of the line of sight \[deg\], 0 ≤ · < 180; 0: no exclusion. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub earth_exclusion_deg: f64,
}

fn default_tracker_noise() -> f64 {
    5.33
}

fn default_tracker_interval() -> f64 {
    30.0
}

impl StarTracker {
    /// A tracker of `reference_direction` with seed 2's noise and interval.
    pub fn seed2(reference_direction: [f64; 3]) -> StarTracker {
        StarTracker {
            reference_direction,
            noise_arcsec: default_tracker_noise(),
            interval_s: default_tracker_interval(),
            outages_s: Vec::new(),
            misalignment_arcsec: [0.0; 3],
            sun_exclusion_deg: 0.0,
            earth_exclusion_deg: 0.0,
        }
    }
}

/// Mission field `estimator`: the filter's start; every field optional.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Estimator {
    /// Initial attitude error δθ₀ per body axis \[deg\] (true = δq(δθ₀) ⊗ estimate), with
    /// `Given`. Default (0.1, 0.1, 0.1).
    pub initial_attitude_error_deg: [f64; 3],
    /// Initial attitude σ per axis \[deg\], each > 0. Default (0.1, 0.1, 0.1).
    pub initial_attitude_sigma_deg: [f64; 3],
    /// Initial bias σ per axis \[deg/h\], each > 0. Default (0.2, 0.2, 0.2).
    pub initial_bias_sigma_deg_per_h: [f64; 3],
    /// `Given` or `Drawn`. Default `Given`.
    pub initial_errors: InitialErrors,
    /// Innovation χ² gate (3 degrees of freedom), > 0. Default 16.27 (99.9 %).
    pub gate_chi2: f64,
}

impl Default for Estimator {
    fn default() -> Self {
        Estimator {
            initial_attitude_error_deg: [0.1; 3],
            initial_attitude_sigma_deg: [0.1; 3],
            initial_bias_sigma_deg_per_h: [0.2; 3],
            initial_errors: InitialErrors::Given,
            gate_chi2: estimator::DEFAULT_GATE_CHI2,
        }
    }
}
