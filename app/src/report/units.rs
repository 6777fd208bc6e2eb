//! The unit conversions of the reports, in one place: every report file (the CSV time series,
//! monte_carlo.csv, summary.json, report.md and the plots) converts radians to arcseconds and
//! rad/s to deg/h with these two constants, so the files agree to the last bit.
//!
//! **Units.** [`ARCSEC_PER_RAD`]: arcseconds in one radian (the engine's own constant, so a
//! value converted here equals the engine's). [`DEG_H_PER_RAD_S`]: degrees per hour in one
//! rad/s.
//!
//! **Limits.** Plain `f64` factors: a converted value carries one extra rounding (half an ulp).
//! When the engine gains a units module of its own, this file re-exports it instead.

pub use boresight_core::sim::ARCSEC_PER_RAD;

/// Degrees per hour in one rad/s.
pub const DEG_H_PER_RAD_S: f64 = 180.0 / std::f64::consts::PI * 3600.0;
