//! Every number field's physical range, in the unit the mission file writes it in, written once:
//! the check ([`super::check`]) refuses a value outside it naming the field, and the workbench
//! reads the same table when it asks for a value.
//!
//! **Why upper limits.** A value the physics accepts but no spacecraft has (an inertia of
//! 10²⁰⁰ kg·m², a tracker noise of 10³⁰⁰″) overflows downstream: a covariance of 10⁶⁰⁰ is
//! `inf`, and `inf − inf` is the `NaN` a budget then prints. Each limit below is generous (a
//! factor of 10 to 1000 beyond any real mission) and names where it comes from; it only keeps
//! the arithmetic finite.
//!
//! **Limits.** Lower limits are exclusive at zero for quantities the physics divides by and
//! inclusive otherwise; angles that wrap are held to one turn so that what is shown is what is
//! meant (a right ascension of 400° is refused, not shown as "RA 400°").

use super::error::{FieldPath, ScenarioError};

/// Where a [`Limit`]'s range starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Low {
    /// Greater than zero (the physics divides by it).
    AboveZero,
    /// Zero or more.
    Zero,
    /// At least this value (inclusive).
    At(f64),
}

/// A number field's range in the file's unit: from [`Low`] up to `max` (inclusive, or
/// exclusive when `max_open`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    /// Where the range starts.
    pub low: Low,
    /// Where it ends.
    pub max: f64,
    /// Whether `max` itself is outside (a full turn of an angle).
    pub max_open: bool,
    /// The file's unit, as written in messages (empty for a pure number).
    pub unit: &'static str,
    /// Where the upper limit comes from, for the message.
    pub why: &'static str,
}

const fn limit(low: Low, max: f64, unit: &'static str, why: &'static str) -> Limit {
    Limit {
        low,
        max,
        max_open: false,
        unit,
        why,
    }
}

/// A quantity the physics divides by, up to `max`.
const fn positive(max: f64, unit: &'static str, why: &'static str) -> Limit {
    limit(Low::AboveZero, max, unit, why)
}

/// A quantity that may be zero, up to `max`.
const fn non_negative(max: f64, unit: &'static str, why: &'static str) -> Limit {
    limit(Low::Zero, max, unit, why)
}

/// A signed quantity within `±max`.
const fn symmetric(max: f64, unit: &'static str, why: &'static str) -> Limit {
    limit(Low::At(-max), max, unit, why)
}

impl Limit {
    /// Whether `v` is in the range (never for `NaN` or an infinity).
    pub fn contains(&self, v: f64) -> bool {
        let low = match self.low {
            Low::AboveZero => v > 0.0,
            Low::Zero => v >= 0.0,
            Low::At(lo) => v >= lo,
        };
        let high = if self.max_open {
            v < self.max
        } else {
            v <= self.max
        };
        v.is_finite() && low && high
    }

    /// `v`, or an error naming `field` that says which end of the range it broke.
    pub fn check(&self, field: &FieldPath, value: f64) -> Result<f64, ScenarioError> {
        if self.contains(value) {
            return Ok(value);
        }
        let unit = bracket(self.unit);
        let (v, max) = (shown(value), shown(self.max));
        let message = match self.low {
            Low::At(lo) if self.max_open => format!(
                "expected a finite number of at least {lo} and less than {max}{unit}, got {v}",
            ),
            Low::At(lo) => {
                format!("expected a finite number between {lo} and {max}{unit}, got {v}",)
            }
            _ if value.is_finite() && value > 0.0 => {
                format!("expected at most {max}{unit} ({}), got {v}", self.why)
            }
            Low::AboveZero => {
                format!("expected a finite number greater than zero{unit}, got {v}")
            }
            Low::Zero => format!("expected a finite number of at least zero{unit}, got {v}"),
        };
        Err(ScenarioError::Field {
            field: field.clone(),
            message,
        })
    }

    /// Every component in the range, an error naming `field[i]` otherwise.
    pub fn check_each(&self, field: &FieldPath, values: &[f64]) -> Result<(), ScenarioError> {
        for (i, &c) in values.iter().enumerate() {
            self.check(&field.index(i), c)?;
        }
        Ok(())
    }

    /// A vector of three: three finite numbers (an error naming the vector otherwise), each in
    /// the range (an error naming `field[i]` otherwise).
    pub fn check3(&self, field: &FieldPath, v: &[f64; 3]) -> Result<(), ScenarioError> {
        if !v.iter().all(|c| c.is_finite()) {
            return Err(ScenarioError::Field {
                field: field.clone(),
                message: format!(
                    "expected three finite numbers, got ({}, {}, {})",
                    v[0], v[1], v[2]
                ),
            });
        }
        self.check_each(field, v)
    }

    /// The range as a prompt shows it: `(0, 1e+06] N·m`.
    pub fn describe(&self) -> String {
        let (open, lo) = match self.low {
            Low::AboveZero => ('(', 0.0),
            Low::Zero => ('[', 0.0),
            Low::At(lo) => ('[', lo),
        };
        let close = if self.max_open { ')' } else { ']' };
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        format!("{open}{lo}, {}{close}{unit}", self.max)
    }
}

/// The most characters a number is written in without an exponent: a double's 17 significant
/// digits with its point.
pub const PLAIN_WIDTH: usize = 18;

/// A value as a message writes it: the shortest text that reads back to it, as Rust prints it,
/// or in exponent form when that is longer than [`PLAIN_WIDTH`] and the exponent form is shorter
/// (`1e300`, not 301 digits; but `0.006`, and `87.60254037844386`, not `8.760254037844386e1`).
pub fn shown(v: f64) -> String {
    let plain = v.to_string();
    let exponent = format!("{v:e}");
    if plain.len() > PLAIN_WIDTH && exponent.len() < plain.len() {
        exponent
    } else {
        plain
    }
}

fn bracket(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" [{unit}]")
    }
}

// ---- The orbit and the target -------------------------------------------------------------

/// The chief's orbit radius \[m\] (below the Earth's radius is a warning, not an error).
pub const ORBIT_RADIUS_M: Limit = positive(1.5e9, "m", "four times the Moon's distance");
/// The inclination \[deg\].
pub const INCLINATION_DEG: Limit = limit(Low::At(0.0), 180.0, "deg", "an inclination");
/// An angle of the orbit that wraps (RAAN, argument of latitude) \[deg\]: one turn either way.
pub const ORBIT_ANGLE_DEG: Limit = symmetric(360.0, "deg", "one turn");
/// A position in LVLH (a satellite's, a fixed target's) \[m\] per axis.
pub const POSITION_M: Limit = symmetric(1.5e9, "m", "four times the Moon's distance");
/// A relative velocity \[m/s\] per axis: the orbital speed of a low orbit, about 8 km/s, twice.
pub const VELOCITY_M_S: Limit = symmetric(2.0e4, "m/s", "twice a low orbit's speed");
/// A ground site's longitude \[deg\]: east positive, written either way round.
pub const LONGITUDE_DEG: Limit = symmetric(360.0, "deg", "one turn");
/// A ground site's height \[m\]: from the deepest ocean to the edge of space.
pub const SITE_ALTITUDE_M: Limit = limit(Low::At(-11_000.0), 100_000.0, "m", "the Kármán line");
/// A star's right ascension \[deg\]: one turn, 360 excluded.
pub const RIGHT_ASCENSION_DEG: Limit = Limit {
    low: Low::At(0.0),
    max: 360.0,
    max_open: true,
    unit: "deg",
    why: "one turn",
};
/// A latitude, a declination or an elevation \[deg\].
pub const LATITUDE_DEG: Limit = symmetric(90.0, "deg", "a quarter turn");

// ---- The satellites ------------------------------------------------------------------------

/// A body rate \[rad/s\] per axis: 10 rad/s is a tumble no attitude loop recovers from.
pub const ANGULAR_VELOCITY_RAD_S: Limit = symmetric(10.0, "rad/s", "a tumble of 95 rpm");
/// A target's priority in an `Auto` timeline (a weight: only ratios matter).
pub const PRIORITY: Limit = positive(1e6, "", "a million times the default weight");
/// A satellite's or the chief's mass \[kg\]: the International Space Station is 4.2 × 10⁵ kg.
pub const MASS_KG: Limit = positive(1e7, "kg", "20 space stations");
/// Propellant on board \[kg\] (also less than the satellite's mass, checked there).
pub const PROPELLANT_KG: Limit = non_negative(1e7, "kg", "20 space stations");
/// A principal moment of inertia \[kg·m²\]: the International Space Station's is about 10⁸.
pub const INERTIA_KG_M2: Limit = positive(1e10, "kg·m²", "100 space stations");
/// Specific impulse \[s\]: electric propulsion reaches 10⁴ s.
pub const ISP_S: Limit = positive(1e5, "s", "ten times an ion engine's");
/// A drag area \[m²\]: a space station's solar arrays are about 2500 m².
pub const DRAG_AREA_M2: Limit = non_negative(1e5, "m²", "40 space stations");
/// A drag coefficient: 2.2 is usual, 4 a flat plate's limit in free molecular flow.
pub const DRAG_COEFFICIENT: Limit = positive(10.0, "", "a free-molecular flat plate is at most 4");
/// The centre of pressure's offset from the centre of mass \[m\] per axis.
pub const CP_OFFSET_M: Limit = symmetric(100.0, "m", "a space station's size");
/// A thruster's position in the body \[m\] per axis.
pub const THRUSTER_POSITION_M: Limit = symmetric(100.0, "m", "a space station's size");
/// A direction's components (its length does not matter, but its square must stay finite).
pub const DIRECTION: Limit = symmetric(1e6, "", "a direction's length does not matter");
/// A thruster's force \[N\]: the shuttle's orbital manoeuvring engines gave 27 kN.
pub const THRUST_N: Limit = non_negative(1e5, "N", "four orbital manoeuvring engines");

// ---- The run -------------------------------------------------------------------------------

/// The integration step \[s\]: an hour is a tenth of the shortest period below 1000 km.
pub const DT_S: Limit = positive(3600.0, "s", "an hour");
/// A span of time \[s\] (the run, a manoeuvre, a window): a hundred years.
pub const SPAN_S: Limit = non_negative(3.2e9, "s", "a hundred years");
/// A span that must be positive \[s\] (a control period, an output interval, a window).
pub const PERIOD_S: Limit = positive(3.2e9, "s", "a hundred years");
/// The pointing a satellite must hold to count as settled \[arcsec\]: half a turn.
pub const SETTLE_POINTING_ARCSEC: Limit = positive(648_000.0, "arcsec", "180 degrees");
/// The position a satellite must hold to count as settled \[m\].
pub const SETTLE_POSITION_M: Limit = positive(1.5e9, "m", "four times the Moon's distance");

// ---- Control -------------------------------------------------------------------------------

/// A gain of the translation loop (k₁ in 1/s, k₂ in 1/s²): 10⁶ is a bandwidth no sampled
/// loop at a millisecond could hold.
pub const TRANSLATION_GAIN: Limit = positive(1e6, "", "a bandwidth no sampled loop holds");
/// An attitude gain (K_q in N·m, K_ω in N·m·s) per axis.
pub const ATTITUDE_GAIN: Limit = positive(1e6, "", "a bandwidth no sampled loop holds");
/// A torque limit \[N·m\] (the controller's, the wheels', a dump's): a space station's control
/// moment gyros give about 250 N·m.
pub const TORQUE_NM: Limit = positive(1e4, "N·m", "40 control moment gyros");
/// Stored wheel momentum \[N·m·s\]: a space station's gyros store about 2 × 10⁴ N·m·s each.
pub const MOMENTUM_NMS: Limit = positive(1e6, "N·m·s", "50 control moment gyros");
/// The integral gain of the attitude loop \[1/s\].
pub const INTEGRAL_GAIN_PER_S: Limit =
    non_negative(1e6, "1/s", "a bandwidth no sampled loop holds");
/// The attitude integral's limit \[rad\]: half a turn.
pub const INTEGRAL_LIMIT_RAD: Limit = positive(std::f64::consts::PI, "rad", "half a turn");

// ---- Sensors and the filter ----------------------------------------------------------------

/// A gyro's angle random walk \[arcsec/s^½\]: 10⁴ is a hundred times the poorest MEMS gyro.
pub const ARW: Limit = non_negative(1e4, "arcsec/s^½", "a hundred times a MEMS gyro's");
/// A gyro's rate random walk \[arcsec/s^3/2\].
pub const RRW: Limit = non_negative(1e4, "arcsec/s^3/2", "a hundred times a MEMS gyro's");
/// A gyro's bias per axis \[deg/h\]: 3600 deg/h is one degree a second.
pub const GYRO_BIAS_DEG_PER_H: Limit = symmetric(3.6e5, "deg/h", "100 degrees a second");
/// A star tracker's noise \[arcsec\] (1σ per axis): half a turn.
pub const TRACKER_NOISE_ARCSEC: Limit = positive(648_000.0, "arcsec", "180 degrees");
/// An initial attitude error per axis \[deg\].
pub const ATTITUDE_ERROR_DEG: Limit = symmetric(180.0, "deg", "half a turn");
/// An initial attitude uncertainty per axis \[deg\] (1σ).
pub const ATTITUDE_SIGMA_DEG: Limit = positive(180.0, "deg", "half a turn");
/// An initial bias uncertainty per axis \[deg/h\] (1σ).
pub const BIAS_SIGMA_DEG_PER_H: Limit = positive(3.6e5, "deg/h", "100 degrees a second");
/// The innovation gate \[χ² with three degrees of freedom\].
pub const GATE_CHI2: Limit = positive(1e12, "", "a gate that refuses nothing");

// ---- The perturbations ---------------------------------------------------------------------

/// An atmosphere's density at its reference height \[kg/m³\]: sea level's is 1.2.
pub const DENSITY_KG_M3: Limit = positive(10.0, "kg/m³", "eight times sea level's");
/// The atmosphere's reference height \[m\].
pub const REFERENCE_ALTITUDE_M: Limit =
    limit(Low::At(0.0), 1.5e9, "m", "the Moon's distance four times");
/// The atmosphere's scale height \[m\].
pub const SCALE_HEIGHT_M: Limit = positive(1.5e9, "m", "four times the Moon's distance");
/// A residual magnetic dipole per axis \[A·m²\]: small satellites carry 0.01 to 1.
pub const DIPOLE_AM2: Limit = symmetric(1e5, "A·m²", "a space station's thousand times over");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::schema::{Celestial, Mission};

    fn refused(m: &Mission) -> String {
        m.check().expect_err("the check accepted it").to_string()
    }

    #[test]
    fn ranges_hold_their_ends_and_refuse_what_is_outside() {
        assert!(MASS_KG.contains(1e7) && !MASS_KG.contains(0.0) && !MASS_KG.contains(1.1e7));
        assert!(PROPELLANT_KG.contains(0.0) && !PROPELLANT_KG.contains(-1e-300));
        assert!(RIGHT_ASCENSION_DEG.contains(0.0) && RIGHT_ASCENSION_DEG.contains(359.999));
        assert!(!RIGHT_ASCENSION_DEG.contains(360.0));
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(!POSITION_M.contains(v) && !SPAN_S.contains(v));
        }
        assert_eq!(RIGHT_ASCENSION_DEG.describe(), "[0, 360) deg");
        assert_eq!(TORQUE_NM.describe(), "(0, 10000] N·m");
    }

    #[test]
    fn a_value_past_the_top_names_the_field_the_limit_and_its_reason() {
        let mut m = Mission::patent_example();
        m.satellites[1].inertia_kg_m2 = [1e200, 1e200, 1e200];
        let e = refused(&m);
        assert!(e.starts_with("satellites[1].inertia_kg_m2[0]:"), "{e}");
        assert!(
            e.contains("at most 10000000000 [kg·m²]") && e.contains("got 1e200"),
            "{e}"
        );

        let mut m = Mission::seed2_example();
        m.sensors.as_mut().unwrap().star_trackers[0].noise_arcsec = 1e300;
        let e = refused(&m);
        assert!(
            e.starts_with("sensors.star_trackers[0].noise_arcsec:"),
            "{e}"
        );
        assert!(
            e.contains("at most 648000 [arcsec]") && e.contains("got 1e300"),
            "{e}"
        );

        let mut m = Mission::patent_example();
        m.target_mut().position_m = None;
        m.target_mut().celestial = Some(Celestial {
            ra_deg: 400.0,
            dec_deg: 10.0,
        });
        let e = refused(&m);
        assert!(e.starts_with("target.celestial.ra_deg:"), "{e}");
        assert!(e.contains("less than 360 [deg], got 400"), "{e}");
    }

    #[test]
    fn a_value_below_the_bottom_keeps_the_plain_message() {
        let mut m = Mission::patent_example();
        m.control.max_torque_nm = -0.5;
        let e = refused(&m);
        assert!(e.contains("greater than zero [N·m], got -0.5"), "{e}");
    }
}
