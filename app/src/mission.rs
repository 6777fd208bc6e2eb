//! Mission files: the RON schema, its validation and the conversion to `boresight-core` inputs.
//!
//! **Units and frames.** Positions are metres and velocities m/s in the chief's LVLH frame (+y
//! radial out, +z orbit normal, +x = y × z). Attitudes are Shuster scalar-last quaternions
//! `(q1, q2, q3, q4)`, LVLH → body. Every field with a unit carries it in its name. The full
//! schema, with defaults, is documented in `missions/README.md`.
//!
//! **Validation.** Unknown fields are errors, as are non-finite numbers, non-positive values
//! where a positive one is needed (radius, steps, gains, mass, inertia), an empty or duplicate
//! satellite name and a non-unit `attitude_q` (it is never normalised for you). Then the whole
//! mission is checked by `boresight-core` ([`ScenarioSpec::validate`]): intervals that are not
//! whole multiples of `sim.dt_s`, an inertia that is not a rigid body, and so on. Each error
//! carries `file:line:column`, the field path (for example `satellites[1].attitude_q`) and what
//! was expected; an error about a field left to its default points at the nearest enclosing
//! field that is written. Geometric degeneracy (collinear satellites and so on) is the
//! planner's business and is reported by it.
//!
//! **Defaults.** Every field outside the planner's minimal file is optional, inside nested
//! structs too: `control: (position: false)` is a whole `control`. The defaults are
//! `boresight-core`'s ([`SimSettings::default`], [`ControlSettings::default`],
//! [`DEFAULT_MASS_KG`], [`DEFAULT_INERTIA_KG_M2`], [`DEFAULT_MANEUVER_S`],
//! [`EstimatorSettings::default`], [`AllocationWeights::default`], the thrusters of
//! [`allocation::default_layout`] with [`DEFAULT_ISP_S`]); the gyro's and a star tracker's are
//! seed 2's. Optional sections (`sensors`, `estimator`, `sensing`, a satellite's `thrusters`)
//! are written bare, without `Some(…)`.
//!
//! **Thrusters.** Directions must be unit (never normalised for you), limits at least zero (0
//! marks a failed thruster); a layout whose healthy thrusters cannot push in every direction is
//! an error when none has failed and a warning otherwise (both from `boresight-core`).
//!
//! **Sensor units.** Gyro noise in arcsec/s^½ and arcsec/s^{3/2}, bias in deg/h, tracker noise
//! in arcsec, filter σ in deg and deg/h; converted to SI radians on the way to the core.

use boresight_core::allocation::{
    self, AllocationWeights, AttitudeActuator, DEFAULT_ISP_S, Thruster as CoreThruster,
};
use boresight_core::attitude::{Quat, UNIT_NORM_TOLERANCE};
use boresight_core::planner::SatelliteSpec;
use boresight_core::sensors::{GyroConfig, StarTrackerConfig};
use boresight_core::sim::{
    ARCSEC_PER_RAD, ControlSettings, DEFAULT_INERTIA_KG_M2, DEFAULT_MANEUVER_S, DEFAULT_MASS_KG,
    EstimatorSettings, InitialErrors, SatelliteSetup, ScenarioError, ScenarioSpec, Sensing,
    SensorSettings, SimSettings,
};
use nalgebra::Vector3;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// A mission file: one formation (or a lone satellite), one target, and everything needed to
/// simulate it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Mission", deny_unknown_fields)]
pub struct Mission {
    /// Human-readable mission name.
    pub name: String,
    /// Free text shown in reports. Default: empty.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The chief's circular orbit.
    pub orbit: Orbit,
    /// The common target.
    pub target: Target,
    /// The formation, at least three satellites or a lone one, names unique.
    #[serde(deserialize_with = "unique_satellites")]
    pub satellites: Vec<Satellite>,
    /// Duration of the virtual-structure manoeuvre \[s\], ≥ 0. Default 1800.
    #[serde(default = "default_maneuver_s")]
    pub maneuver_s: NonNegative,
    /// Scheduler settings.
    #[serde(default)]
    pub sim: Sim,
    /// Controller settings.
    #[serde(default)]
    pub control: Control,
    /// What the controllers use. Default: `Estimated` when `sensors` is given, else `Ideal`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing: Option<SensingMode>,
    /// Attitude sensors, the same on every satellite (each with its own noise). Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<Sensors>,
    /// The attitude filter's start; needs `sensors`. Default: see [`Estimator`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator: Option<Estimator>,
    /// The weights of the thrust-allocation objective. Default: see [`Allocation`].
    #[serde(default)]
    pub allocation: Allocation,
}

/// Mission field `allocation`: the weights of the thrust-allocation QP (DESIGN.md §4); every
/// field optional, defaults [`AllocationWeights::default`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Allocation {
    /// `w_F` \[1/N²\], ≥ 0.
    pub force_weight: NonNegative,
    /// `w_τ` [1/(N·m)²], ≥ 0.
    pub torque_weight: NonNegative,
    /// `ρ` \[1/N\], ≥ 0.
    pub fuel_weight: NonNegative,
    /// `ε` \[1/N²\], > 0.
    pub regularization: Positive,
}

impl Default for Allocation {
    fn default() -> Self {
        let d = AllocationWeights::default();
        Allocation {
            force_weight: NonNegative(d.force_weight),
            torque_weight: NonNegative(d.torque_weight),
            fuel_weight: NonNegative(d.fuel_weight),
            regularization: Positive(d.regularization),
        }
    }
}

/// Mission field `control.attitude_actuator`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ActuatorMode {
    /// Reaction wheels deliver the attitude torque; the thrusters are asked for none.
    #[default]
    Wheels,
    /// The thrusters deliver the attitude torque too.
    Thrusters,
}

/// One entry of a satellite's `thrusters`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Thruster {
    /// Unit direction of the force on the satellite, body axes (not normalised for you).
    pub direction_body: Vec3,
    /// Position relative to the centre of mass, body axes \[m\].
    pub position_body_m: Vec3,
    /// Thrust limit \[N\], ≥ 0; 0 marks a failed thruster.
    pub max_thrust_n: NonNegative,
}

/// Mission field `sensing`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum SensingMode {
    /// The controllers see the true attitude and rate.
    Ideal,
    /// The controllers see the filter's estimate (needs `sensors`).
    Estimated,
}

/// Mission field `sensors`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensors {
    /// The gyro. Default: seed 2's.
    #[serde(default)]
    pub gyro: Gyro,
    /// The star trackers, any number. Default: none.
    #[serde(default)]
    pub star_trackers: Vec<StarTrackerFields>,
}

/// Mission field `sensors.gyro`; every field optional, defaults from seed 2.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Gyro {
    /// Sample interval \[s\], a whole multiple of `sim.dt_s`. Default 0.5.
    pub dt_s: Positive,
    /// Angle random walk σ_v [arcsec/s^½]. Default 0.006.
    pub arw_arcsec_per_sqrt_s: NonNegative,
    /// Rate random walk σ_u [arcsec/s^{3/2}]. Default 0.000023.
    pub rrw_arcsec_per_s_sqrt_s: NonNegative,
    /// True bias at t = 0, body axes \[deg/h\]. Default (0.1, 0.1, 0.1).
    pub initial_bias_deg_per_h: Vec3,
}

impl Default for Gyro {
    fn default() -> Self {
        Gyro {
            dt_s: Positive(0.5),
            arw_arcsec_per_sqrt_s: NonNegative(0.006),
            rrw_arcsec_per_s_sqrt_s: NonNegative(0.000023),
            initial_bias_deg_per_h: Vec3([0.1; 3]),
        }
    }
}

/// One entry of `sensors.star_trackers`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StarTrackerFields {
    /// The reference direction it measures, inertial axes; any non-zero length (normalised).
    pub reference_direction: Direction,
    /// Noise σ per axis \[arcsec\]. Default 5.33.
    #[serde(default = "default_tracker_noise")]
    pub noise_arcsec: Positive,
    /// Interval between readings \[s\], a whole multiple of `sensors.gyro.dt_s`. Default 30.
    #[serde(default = "default_tracker_interval")]
    pub interval_s: Positive,
    /// Windows `(start, end)` \[s\] without readings. Default: none.
    #[serde(default)]
    pub outages_s: Vec<(NonNegative, NonNegative)>,
}

fn default_tracker_noise() -> Positive {
    Positive(5.33)
}

fn default_tracker_interval() -> Positive {
    Positive(30.0)
}

/// Mission field `initial_errors`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum InitialErrorMode {
    /// `initial_attitude_error_deg` as written; the bias estimate starts at zero.
    Given,
    /// Drawn from the initial covariance, from each run's own seed (Monte Carlo).
    Drawn,
}

/// Mission field `estimator`; every field optional.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Estimator {
    /// Initial attitude error per body axis \[deg\], with `Given`. Default (0.1, 0.1, 0.1).
    pub initial_attitude_error_deg: Vec3,
    /// Initial attitude σ per axis \[deg\]. Default (0.1, 0.1, 0.1).
    pub initial_attitude_sigma_deg: Positive3,
    /// Initial bias σ per axis \[deg/h\]. Default (0.2, 0.2, 0.2).
    pub initial_bias_sigma_deg_per_h: Positive3,
    /// `Given` or `Drawn`. Default `Given`.
    pub initial_errors: InitialErrorMode,
    /// Innovation χ² gate (3 degrees of freedom). Default 16.27 (99.9 %).
    pub gate_chi2: Positive,
}

impl Default for Estimator {
    fn default() -> Self {
        let d = EstimatorSettings::default();
        let deg = |v: Vector3<f64>| v.map(f64::to_degrees);
        Estimator {
            initial_attitude_error_deg: Vec3(deg(d.initial_attitude_error_rad).into()),
            initial_attitude_sigma_deg: Positive3(deg(d.initial_attitude_sigma_rad).into()),
            initial_bias_sigma_deg_per_h: Positive3(
                (deg(d.initial_bias_sigma_rad_s) * 3600.0).into(),
            ),
            initial_errors: InitialErrorMode::Given,
            gate_chi2: Positive(d.gate_chi2),
        }
    }
}

fn default_maneuver_s() -> NonNegative {
    NonNegative(DEFAULT_MANEUVER_S)
}

/// Scheduler settings; every field optional.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Sim {
    /// Simulated time \[s\], ≥ 0, a whole number of `dt_s`.
    pub duration_s: NonNegative,
    /// Integration step \[s\].
    pub dt_s: Positive,
    /// Control period \[s\], a whole multiple of `dt_s`.
    pub control_dt_s: Positive,
    /// Interval between recorded samples \[s\], a whole multiple of `dt_s`.
    pub output_interval_s: Positive,
    /// Seed of every random source.
    pub seed: u64,
    /// Pointing band of the settle time \[arcsec\].
    pub settle_pointing_arcsec: Positive,
    /// Position band of the settle time \[m\].
    pub settle_position_m: Positive,
    /// Start of the window of the estimation statistics \[s\].
    pub estimation_window_start_s: NonNegative,
}

impl Default for Sim {
    fn default() -> Self {
        let d = SimSettings::default();
        Sim {
            duration_s: NonNegative(d.duration_s),
            dt_s: Positive(d.dt_s),
            control_dt_s: Positive(d.control_dt_s),
            output_interval_s: Positive(d.output_interval_s),
            seed: d.seed,
            settle_pointing_arcsec: Positive(d.settle_pointing_arcsec),
            settle_position_m: Positive(d.settle_position_m),
            estimation_window_start_s: NonNegative(d.estimation_window_start_s),
        }
    }
}

/// Controller settings; every field optional.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Control {
    /// Position control (eq 36); off: free drift under eq 1–3, no thrust.
    pub position: bool,
    /// Attitude control (eq 38); off: no torque.
    pub attitude: bool,
    /// Attitude feed-forward of the desired rate and acceleration.
    pub feedforward: bool,
    /// Rate gain k1 [1/s].
    pub k1: Positive,
    /// Position gain k2 [1/s²].
    pub k2: Positive,
    /// Quaternion gains (k_q1, k_q2, k_q3) [N·m].
    pub kq: Positive3,
    /// Rate gains (k_ω1, k_ω2, k_ω3) [N·m·s].
    pub kw: Positive3,
    /// Per-axis torque limit [N·m].
    pub max_torque_nm: Positive,
    /// What delivers the attitude torque: `Wheels` or `Thrusters`.
    pub attitude_actuator: ActuatorMode,
}

impl Default for Control {
    fn default() -> Self {
        let d = ControlSettings::default();
        Control {
            position: d.position,
            attitude: d.attitude,
            feedforward: d.feedforward,
            k1: Positive(d.k1),
            k2: Positive(d.k2),
            kq: Positive3(d.kq),
            kw: Positive3(d.kw),
            max_torque_nm: Positive(d.max_torque_nm),
            attitude_actuator: ActuatorMode::default(),
        }
    }
}

/// The chief's circular reference orbit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Orbit {
    /// Orbit radius ℜ from the Earth's centre \[m\].
    pub radius_m: Positive,
    /// Inclination \[deg\]. Default 0.
    #[serde(default)]
    pub inclination_deg: Finite,
    /// Right ascension of the ascending node \[deg\]. Default 0.
    #[serde(default)]
    pub raan_deg: Finite,
    /// Argument of latitude of the chief at t = 0 \[deg\]. Default 0.
    #[serde(default)]
    pub arg_latitude_deg: Finite,
}

/// The point every boresight aims at.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// Target position in LVLH \[m\].
    pub position_m: Vec3,
    /// Name used in reports. Default: `"target"`.
    #[serde(default = "default_target_name")]
    pub name: String,
}

fn default_target_name() -> String {
    "target".to_string()
}

/// One satellite of the formation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Satellite {
    /// Unique, non-empty name.
    pub name: Name,
    /// Position relative to the chief in LVLH \[m\].
    pub position_m: Vec3,
    /// Velocity relative to the chief in LVLH [m/s]. Default: zero.
    #[serde(default)]
    pub velocity_m_s: Vec3,
    /// Current attitude, LVLH → body, scalar last. Default: `(0, 0, 0, 1)` (body axes along
    /// LVLH).
    #[serde(default)]
    pub attitude_q: AttitudeQ,
    /// Initial body rate relative to LVLH, body axes [rad/s]. Default: zero.
    #[serde(default)]
    pub angular_velocity_rad_s: Vec3,
    /// Mass \[kg\]. Default 100.
    #[serde(default = "default_mass")]
    pub mass_kg: Positive,
    /// Principal moments of inertia (J1, J2, J3) [kg·m²]. Default (10, 12, 8).
    #[serde(default = "default_inertia")]
    pub inertia_kg_m2: Positive3,
    /// Body-fixed thrusters. Default: the 12-thruster layout of
    /// [`allocation::default_layout`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrusters: Option<Vec<Thruster>>,
    /// Specific impulse of the thrusters \[s\]. Default 220.
    #[serde(default = "default_isp")]
    pub isp_s: Positive,
}

fn default_isp() -> Positive {
    Positive(DEFAULT_ISP_S)
}

impl Satellite {
    /// The thrusters as the core takes them (the default layout if none are written).
    pub fn core_thrusters(&self) -> Vec<CoreThruster> {
        match &self.thrusters {
            None => allocation::default_layout(),
            Some(t) => t
                .iter()
                .map(|t| CoreThruster {
                    direction_b: t.direction_body.to_vector(),
                    position_b_m: t.position_body_m.to_vector(),
                    max_thrust_n: t.max_thrust_n.0,
                })
                .collect(),
        }
    }
}

fn default_mass() -> Positive {
    Positive(DEFAULT_MASS_KG)
}

fn default_inertia() -> Positive3 {
    Positive3(DEFAULT_INERTIA_KG_M2)
}

/// Three finite numbers written as a RON tuple `(x, y, z)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Vec3(pub [f64; 3]);

impl Vec3 {
    /// As an nalgebra vector.
    pub fn to_vector(self) -> Vector3<f64> {
        Vector3::from(self.0)
    }
}

impl<'de> Deserialize<'de> for Vec3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = <[f64; 3]>::deserialize(d)?;
        all_finite(&v)?;
        Ok(Vec3(v))
    }
}

fn finite<E: de::Error>(v: f64) -> Result<f64, E> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(E::invalid_value(
            de::Unexpected::Float(v),
            &"a finite number",
        ))
    }
}

fn all_finite<E: de::Error>(values: &[f64]) -> Result<(), E> {
    values.iter().try_for_each(|v| finite(*v).map(drop))
}

/// A finite number greater than zero.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Positive(pub f64);

impl<'de> Deserialize<'de> for Positive {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = finite(f64::deserialize(d)?)?;
        if v > 0.0 {
            Ok(Positive(v))
        } else {
            Err(de::Error::invalid_value(
                de::Unexpected::Float(v),
                &"a number greater than zero",
            ))
        }
    }
}

/// A finite number.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Finite(pub f64);

impl<'de> Deserialize<'de> for Finite {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        finite(f64::deserialize(d)?).map(Finite)
    }
}

/// A finite number of at least zero.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct NonNegative(pub f64);

impl<'de> Deserialize<'de> for NonNegative {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = finite(f64::deserialize(d)?)?;
        if v >= 0.0 {
            Ok(NonNegative(v))
        } else {
            Err(de::Error::invalid_value(
                de::Unexpected::Float(v),
                &"a number of at least zero",
            ))
        }
    }
}

/// Three finite numbers greater than zero, `(a, b, c)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Positive3(pub [f64; 3]);

impl<'de> Deserialize<'de> for Positive3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = <[Positive; 3]>::deserialize(d)?;
        Ok(Positive3(v.map(|p| p.0)))
    }
}

/// A direction `(x, y, z)`: three finite numbers, not all zero. Normalised when used.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Direction(pub [f64; 3]);

impl Direction {
    /// The unit vector.
    pub fn to_unit(self) -> Vector3<f64> {
        Vector3::from(self.0).normalize()
    }
}

impl<'de> Deserialize<'de> for Direction {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = Vec3::deserialize(d)?;
        let n = v.to_vector().norm();
        if n > 0.0 && n.is_finite() {
            Ok(Direction(v.0))
        } else {
            Err(de::Error::invalid_value(
                de::Unexpected::Other(&format!("a vector of length {n}")),
                &"a direction: three finite numbers, not all zero",
            ))
        }
    }
}

/// A unit quaternion `(q1, q2, q3, q4)`, scalar last. Its norm must be 1 within
/// [`UNIT_NORM_TOLERANCE`]; a quaternion further off is rejected, not normalised.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct AttitudeQ(pub [f64; 4]);

impl Default for AttitudeQ {
    fn default() -> Self {
        AttitudeQ([0.0, 0.0, 0.0, 1.0])
    }
}

impl AttitudeQ {
    /// The quaternion as written; the planner rejects it if it is not unit (a file never holds
    /// such a value: loading checks it).
    pub fn to_quat(self) -> Quat {
        Quat::from_array(self.0)
    }
}

struct UnitQuaternionExpected;

impl de::Expected for UnitQuaternionExpected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "a unit quaternion (q1, q2, q3, q4), norm 1 within {UNIT_NORM_TOLERANCE:e} (it is not normalised for you)"
        )
    }
}

impl<'de> Deserialize<'de> for AttitudeQ {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let q = <[f64; 4]>::deserialize(d)?;
        all_finite(&q)?;
        match Quat::try_unit(q) {
            Ok(_) => Ok(AttitudeQ(q)),
            Err(norm) => Err(de::Error::invalid_value(
                de::Unexpected::Other(&format!("a quaternion of norm {norm}")),
                &UnitQuaternionExpected,
            )),
        }
    }
}

/// A non-empty name.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(transparent)]
pub struct Name(pub String);

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl<'de> Deserialize<'de> for Name {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        if s.trim().is_empty() {
            Err(de::Error::invalid_value(
                de::Unexpected::Str(&s),
                &"a non-empty name",
            ))
        } else {
            Ok(Name(s))
        }
    }
}

/// Deserialises the satellite list, rejecting a repeated name at the satellite that repeats it.
fn unique_satellites<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Satellite>, D::Error> {
    struct Unique;
    impl<'de> Visitor<'de> for Unique {
        type Value = Vec<Satellite>;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("a list of satellites with unique names")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
            let mut seen: HashMap<String, usize> = HashMap::new();
            let mut out = Vec::new();
            while let Some(sat) = seq.next_element::<Satellite>()? {
                let index = out.len();
                if let Some(first) = seen.insert(sat.name.0.clone(), index) {
                    return Err(de::Error::custom(format!(
                        "satellites[{index}] repeats the name \"{}\" of satellites[{first}]; expected unique names",
                        sat.name
                    )));
                }
                out.push(sat);
            }
            Ok(out)
        }
    }
    d.deserialize_seq(Unique)
}

/// A mission file that could not be used: unreadable, or malformed at a known place.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// The file could not be read.
    #[error("{path}: cannot read the mission file: {source}")]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The text is not a valid mission.
    #[error("{path}:{line}:{col}: {field}: {message}")]
    Invalid {
        /// The path as given.
        path: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        col: usize,
        /// The field path, e.g. `satellites[1].attitude_q`, or `mission` for the whole file.
        field: String,
        /// What was wrong and what was expected.
        message: String,
    },
}

impl Mission {
    /// Reads and validates a mission file.
    pub fn load(path: &Path) -> Result<Mission, MissionError> {
        let label = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| MissionError::Io {
            path: label.clone(),
            source,
        })?;
        Mission::parse(&text, &label)
    }

    /// Parses and validates mission text; `label` names its source in errors.
    pub fn parse(text: &str, label: &str) -> Result<Mission, MissionError> {
        let invalid =
            |span: ron::error::Span, field: String, message: String| MissionError::Invalid {
                path: label.to_string(),
                line: span.start.line,
                col: span.start.col,
                field,
                message,
            };
        let mut de = ron::Deserializer::from_str_with_options(text, &ron_options())
            .map_err(|e| invalid(e.span, "mission".into(), e.code.to_string()))?;
        let mission: Mission = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let field = match e.path().to_string() {
                p if p == "." => "mission".to_string(),
                p => p,
            };
            let ends_in_field = matches!(
                e.path().iter().next_back(),
                Some(serde_path_to_error::Segment::Map { .. })
            );
            let mut spanned = de.span_error(e.into_inner());
            // A value rejected by validation is only known once read, so the parser stands at
            // its end: point at the field's name instead, which starts the offending entry.
            if matches!(spanned.code, ron::Error::InvalidValueForType { .. }) && ends_in_field {
                spanned.span.start = locate(text, &field);
            }
            invalid(spanned.span, field, spanned.code.to_string())
        })?;
        de.end().map_err(|code| {
            let spanned = de.span_error(code);
            invalid(
                spanned.span,
                "mission".into(),
                format!(
                    "{}: expected the end of the file after the mission",
                    spanned.code
                ),
            )
        })?;
        let checked = if mission.estimator.is_some() && mission.sensors.is_none() {
            Err(ScenarioError::Field {
                field: "estimator".into(),
                message: "the filter needs a `sensors` section (a gyro and star trackers) to estimate from".into(),
            })
        } else {
            mission.scenario_spec().validate()
        };
        match checked {
            Ok(()) => Ok(mission),
            Err(ScenarioError::Field { field, message }) => {
                let pos = locate(text, &field);
                Err(invalid(
                    ron::error::Span {
                        start: pos,
                        end: pos,
                    },
                    field,
                    message,
                ))
            }
            // Validation checks fields only; geometry is the planner's.
            Err(ScenarioError::Geometry(_)) => Ok(mission),
        }
    }

    /// The mission as RON text that [`Mission::parse`] reads back to the same mission.
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new()
            .struct_names(true)
            .depth_limit(3)
            .new_line("\n".to_string());
        // Serialising plain data with finite numbers cannot fail.
        ron_options()
            .to_string_pretty(self, config)
            .unwrap_or_default()
    }

    /// The satellites as the planner takes them.
    pub fn satellite_specs(&self) -> Vec<SatelliteSpec> {
        self.satellites
            .iter()
            .map(|s| SatelliteSpec {
                name: s.name.0.clone(),
                r_h_m: s.position_m.to_vector(),
                q_bh: s.attitude_q.to_quat(),
            })
            .collect()
    }

    /// The target position in LVLH \[m\].
    pub fn target_h_m(&self) -> Vector3<f64> {
        self.target.position_m.to_vector()
    }

    /// The mission as `boresight-core` runs it, in SI units (angles in radians).
    pub fn scenario_spec(&self) -> ScenarioSpec {
        let c = &self.control;
        let s = &self.sim;
        ScenarioSpec {
            name: self.name.clone(),
            orbit_radius_m: self.orbit.radius_m.0,
            inclination_rad: self.orbit.inclination_deg.0.to_radians(),
            raan_rad: self.orbit.raan_deg.0.to_radians(),
            arg_latitude_rad: self.orbit.arg_latitude_deg.0.to_radians(),
            target_h_m: self.target_h_m(),
            satellites: self
                .satellites
                .iter()
                .map(|sat| SatelliteSetup {
                    name: sat.name.0.clone(),
                    r_h_m: sat.position_m.to_vector(),
                    v_h_m_s: sat.velocity_m_s.to_vector(),
                    q_bh: sat.attitude_q.to_quat(),
                    omega_bh_b: sat.angular_velocity_rad_s.to_vector(),
                    mass_kg: sat.mass_kg.0,
                    inertia_kg_m2: sat.inertia_kg_m2.0,
                    thrusters: sat.core_thrusters(),
                    isp_s: sat.isp_s.0,
                })
                .collect(),
            maneuver_s: self.maneuver_s.0,
            sim: SimSettings {
                duration_s: s.duration_s.0,
                dt_s: s.dt_s.0,
                control_dt_s: s.control_dt_s.0,
                output_interval_s: s.output_interval_s.0,
                seed: s.seed,
                settle_pointing_arcsec: s.settle_pointing_arcsec.0,
                settle_position_m: s.settle_position_m.0,
                estimation_window_start_s: s.estimation_window_start_s.0,
            },
            control: ControlSettings {
                position: c.position,
                attitude: c.attitude,
                feedforward: c.feedforward,
                k1: c.k1.0,
                k2: c.k2.0,
                kq: c.kq.0,
                kw: c.kw.0,
                max_torque_nm: c.max_torque_nm.0,
                attitude_actuator: match c.attitude_actuator {
                    ActuatorMode::Wheels => AttitudeActuator::Wheels,
                    ActuatorMode::Thrusters => AttitudeActuator::Thrusters,
                },
            },
            sensing: match (self.sensing, &self.sensors) {
                (Some(SensingMode::Ideal), _) | (None, None) => Sensing::Ideal,
                (Some(SensingMode::Estimated), _) | (None, Some(_)) => Sensing::Estimated,
            },
            sensors: self
                .sensors
                .as_ref()
                .map(|sensors| self.sensor_settings(sensors)),
            allocation: AllocationWeights {
                force_weight: self.allocation.force_weight.0,
                torque_weight: self.allocation.torque_weight.0,
                fuel_weight: self.allocation.fuel_weight.0,
                regularization: self.allocation.regularization.0,
            },
        }
    }

    fn sensor_settings(&self, sensors: &Sensors) -> SensorSettings {
        let arcsec = 1.0 / ARCSEC_PER_RAD;
        let deg_h = 1f64.to_radians() / 3600.0;
        let g = &sensors.gyro;
        let e = self.estimator.clone().unwrap_or_default();
        let rad = |v: [f64; 3]| Vector3::from(v).map(f64::to_radians);
        SensorSettings {
            gyro: GyroConfig {
                dt_s: g.dt_s.0,
                arw_rad_per_sqrt_s: g.arw_arcsec_per_sqrt_s.0 * arcsec,
                rrw_rad_per_s_sqrt_s: g.rrw_arcsec_per_s_sqrt_s.0 * arcsec,
                initial_bias_rad_s: g.initial_bias_deg_per_h.to_vector() * deg_h,
            },
            star_trackers: sensors
                .star_trackers
                .iter()
                .map(|t| StarTrackerConfig {
                    reference_n: t.reference_direction.to_unit(),
                    sigma_rad: t.noise_arcsec.0 * arcsec,
                    interval_s: t.interval_s.0,
                    outages_s: t.outages_s.iter().map(|(a, b)| (a.0, b.0)).collect(),
                })
                .collect(),
            estimator: EstimatorSettings {
                initial_attitude_error_rad: rad(e.initial_attitude_error_deg.0),
                initial_attitude_sigma_rad: rad(e.initial_attitude_sigma_deg.0),
                initial_bias_sigma_rad_s: Vector3::from(e.initial_bias_sigma_deg_per_h.0) * deg_h,
                initial_errors: match e.initial_errors {
                    InitialErrorMode::Given => InitialErrors::Given,
                    InitialErrorMode::Drawn => InitialErrors::Drawn,
                },
                gate_chi2: e.gate_chi2.0,
            },
        }
    }
}

/// RON as mission files use it: optional sections are written bare, without `Some( … )`.
fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// One container of the RON text being scanned by [`field_positions`].
enum Frame {
    /// `( … )`: a struct or tuple; the key being read, if any.
    Paren(Option<String>),
    /// `[ … ]`: a list; the index of the element being read.
    List(usize),
    /// `{ … }`: a map (keys are not tracked).
    Map,
}

/// Where every field name of a RON document starts, keyed by its path in the form
/// `serde_path_to_error` prints (`satellites[1].attitude_q`). Strings, raw strings, characters
/// and comments are skipped, so a `name:` inside them does not count.
fn field_positions(text: &str) -> Vec<(String, ron::error::Position)> {
    let chars: Vec<char> = text.chars().collect();
    // 1-based line and column of every character.
    let mut at = Vec::with_capacity(chars.len() + 1);
    let (mut line, mut col) = (1, 1);
    for &c in &chars {
        at.push(ron::error::Position { line, col });
        if c == '\n' {
            line += 1;
            col = 1;
        } else {
            col += 1;
        }
    }
    let is_ident_start = |c: char| c.is_alphabetic() || c == '_';
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let skip_trivia = |mut i: usize| -> usize {
        loop {
            while i < chars.len() && chars[i].is_whitespace() {
                i += 1;
            }
            if chars.get(i) == Some(&'/') && chars.get(i + 1) == Some(&'/') {
                while i < chars.len() && chars[i] != '\n' {
                    i += 1;
                }
            } else if chars.get(i) == Some(&'/') && chars.get(i + 1) == Some(&'*') {
                let mut depth = 0usize;
                while i < chars.len() {
                    if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                        depth += 1;
                        i += 2;
                    } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
            } else {
                return i;
            }
        }
    };
    let mut out = Vec::new();
    let mut stack: Vec<Frame> = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let next = skip_trivia(i);
        if next != i {
            i = next;
            continue;
        }
        let c = chars[i];
        match c {
            '"' | '\'' => {
                i += 1;
                while i < chars.len() && chars[i] != c {
                    i += if chars[i] == '\\' { 2 } else { 1 };
                }
                i += 1;
            }
            'r' if matches!(chars.get(i + 1), Some('"') | Some('#')) => {
                let mut j = i + 1;
                while chars.get(j) == Some(&'#') {
                    j += 1;
                }
                let hashes = j - i - 1;
                if chars.get(j) != Some(&'"') {
                    i += 1;
                    continue;
                }
                j += 1;
                while j < chars.len() {
                    if chars[j] == '"' && (1..=hashes).all(|h| chars.get(j + h) == Some(&'#')) {
                        j += 1 + hashes;
                        break;
                    }
                    j += 1;
                }
                i = j;
            }
            '(' => {
                stack.push(Frame::Paren(None));
                i += 1;
            }
            '[' => {
                stack.push(Frame::List(0));
                i += 1;
            }
            '{' => {
                stack.push(Frame::Map);
                i += 1;
            }
            ')' | ']' | '}' => {
                stack.pop();
                i += 1;
            }
            ',' => {
                if let Some(Frame::List(index)) = stack.last_mut() {
                    *index += 1;
                }
                i += 1;
            }
            c if is_ident_start(c) => {
                let start = i;
                while i < chars.len() && is_ident(chars[i]) {
                    i += 1;
                }
                let after = skip_trivia(i);
                let is_key = chars.get(after) == Some(&':') && chars.get(after + 1) != Some(&':');
                if let (true, Some(Frame::Paren(key))) = (is_key, stack.last_mut()) {
                    *key = Some(chars[start..i].iter().collect());
                    let mut path = String::new();
                    for frame in &stack {
                        match frame {
                            Frame::Paren(Some(k)) => {
                                if !path.is_empty() {
                                    path.push('.');
                                }
                                path.push_str(k);
                            }
                            Frame::List(index) => path.push_str(&format!("[{index}]")),
                            Frame::Paren(None) | Frame::Map => {}
                        }
                    }
                    out.push((path, at[start]));
                    i = after + 1;
                }
            }
            _ => i += 1,
        }
    }
    out
}

/// The start of the field `path` in `text`, or of its nearest written ancestor
/// (`control.kq[1]` → `control.kq` → `control`); the start of the text if none is written.
fn locate(text: &str, path: &str) -> ron::error::Position {
    let fields = field_positions(text);
    let mut p = path;
    loop {
        if let Some((_, pos)) = fields.iter().find(|(f, _)| f == p) {
            return *pos;
        }
        match p.rfind(['.', '[']) {
            Some(cut) => p = &p[..cut],
            None => {
                return ron::error::Position { line: 1, col: 1 };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The minimal file of the planner issue, verbatim.
    const MINIMAL: &str = r#"Mission(
    name: "KR 10-0865904 worked example",
    orbit: (radius_m: 7200000.0),
    target: (position_m: (100.0, -100.0, 100.0)),
    satellites: [
        (name: "A", position_m: (86.60254037844386, 0.0, -50.0)),
        (name: "B", position_m: (-86.60254037844386, 0.0, -50.0)),
        (name: "C", position_m: (0.0, 0.0, 100.0)),
    ],
)
"#;

    fn invalid(text: &str) -> (usize, usize, String, String) {
        match Mission::parse(text, "m.ron") {
            Err(MissionError::Invalid {
                line,
                col,
                field,
                message,
                ..
            }) => (line, col, field, message),
            other => panic!("expected an invalid-mission error, got {other:?}"),
        }
    }

    #[test]
    fn minimal_file_loads_with_documented_defaults() {
        let m = Mission::parse(MINIMAL, "minimal").expect("minimal file loads");
        assert_eq!(m.name, "KR 10-0865904 worked example");
        assert_eq!(m.description, "");
        assert_eq!(m.orbit.radius_m.0, 7_200_000.0);
        assert_eq!(m.target.name, "target");
        assert_eq!(m.satellites.len(), 3);
        for s in &m.satellites {
            assert_eq!(s.attitude_q.0, [0.0, 0.0, 0.0, 1.0]);
            assert_eq!(s.velocity_m_s.0, [0.0; 3]);
        }
        assert_eq!(m.satellite_specs()[1].name, "B");
    }

    #[test]
    fn saved_text_loads_to_the_same_mission() {
        let mut m = Mission::parse(MINIMAL, "minimal").unwrap();
        m.description = "round trip".into();
        m.satellites[0].attitude_q = AttitudeQ([0.5, 0.5, 0.5, 0.5]);
        m.satellites[2].velocity_m_s = Vec3([0.1, -0.2, 1e-17]);
        let text = m.to_ron();
        assert_eq!(Mission::parse(&text, "saved").unwrap(), m, "{text}");
    }

    #[test]
    fn saved_text_with_thrusters_and_weights_loads_to_the_same_mission() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/all_fields.ron");
        let m = Mission::load(Path::new(path)).unwrap();
        assert_eq!(m.control.attitude_actuator, ActuatorMode::Thrusters);
        assert_eq!(m.satellites[3].thrusters.as_ref().map(Vec::len), Some(12));
        assert_eq!(m.satellites[3].isp_s.0, 70.0);
        assert_eq!(m.allocation.fuel_weight.0, 1e-7);
        let text = m.to_ron();
        assert_eq!(Mission::parse(&text, "saved").unwrap(), m, "{text}");
        // Left out, the layout is the library's default and the weights its defaults.
        let minimal = Mission::parse(MINIMAL, "minimal").unwrap();
        let spec = minimal.scenario_spec();
        assert_eq!(spec.satellites[0].thrusters, allocation::default_layout());
        assert_eq!(spec.satellites[0].isp_s, DEFAULT_ISP_S);
        assert_eq!(spec.allocation, AllocationWeights::default());
        assert_eq!(spec.control.attitude_actuator, AttitudeActuator::Wheels);
    }

    /// The minimal file with a sensor section appended.
    fn with_sensors(extra: &str) -> String {
        MINIMAL.replace(
            "\n)\n",
            &format!(
                "\n    sensors: (star_trackers: [(reference_direction: (0.0, 1.0, 1.0))]),{extra}\n)\n"
            ),
        )
    }

    #[test]
    fn sensing_defaults_to_estimated_only_with_sensors() {
        let plain = Mission::parse(MINIMAL, "m").unwrap().scenario_spec();
        assert_eq!(
            (plain.sensing, plain.sensors.is_none()),
            (Sensing::Ideal, true)
        );
        let m = Mission::parse(&with_sensors(""), "m").unwrap();
        let spec = m.scenario_spec();
        assert_eq!(spec.sensing, Sensing::Estimated);
        let sensors = spec.sensors.unwrap();
        // Seed 2's defaults, and the direction normalised.
        assert_eq!(sensors.gyro.dt_s, 0.5);
        let y = sensors.star_trackers[0].reference_n;
        assert!((y - Vector3::new(0.0, 1.0, 1.0) / 2f64.sqrt()).norm() < 1e-16);
        assert!((sensors.star_trackers[0].sigma_rad * ARCSEC_PER_RAD - 5.33).abs() < 1e-12);
        let ideal = Mission::parse(&with_sensors("\n    sensing: Ideal,"), "m").unwrap();
        assert_eq!(ideal.scenario_spec().sensing, Sensing::Ideal);
    }

    #[test]
    fn saved_text_with_sensors_loads_to_the_same_mission() {
        let text = with_sensors(
            "\n    sensing: Estimated,\n    estimator: (initial_errors: Drawn, gate_chi2: 20.0),",
        );
        let mut m = Mission::parse(&text, "m").unwrap();
        if let Some(s) = m.sensors.as_mut() {
            s.star_trackers[0].outages_s = vec![(NonNegative(10.0), NonNegative(20.5))];
        }
        let saved = m.to_ron();
        assert!(
            !saved.contains("Some("),
            "optional sections are written bare: {saved}"
        );
        assert_eq!(Mission::parse(&saved, "saved").unwrap(), m, "{saved}");
    }

    #[test]
    fn unknown_field_is_located_and_lists_the_expected_ones() {
        let text = MINIMAL.replace("(name: \"B\",", "(name: \"B\", colour: \"red\",");
        let (line, col, field, message) = invalid(&text);
        assert_eq!((line, col), (7, 21));
        assert_eq!(field, "satellites[1].colour");
        assert!(
            message.contains("`colour`") && message.contains("`attitude_q`"),
            "{message}"
        );
    }

    #[test]
    fn non_unit_attitude_is_an_error_not_normalised() {
        let text = MINIMAL.replace(
            "(name: \"C\", position_m: (0.0, 0.0, 100.0))",
            "(name: \"C\", position_m: (0.0, 0.0, 100.0), attitude_q: (0.0, 0.0, 0.6, 0.9))",
        );
        let (line, col, field, message) = invalid(&text);
        assert_eq!((line, col), (8, 52));
        assert_eq!(field, "satellites[2].attitude_q");
        assert!(
            message.contains("unit quaternion") && message.contains("1.0816"),
            "{message}"
        );
        // Rounding of a hand-typed unit quaternion is accepted.
        let ok = MINIMAL.replace(
            "(name: \"C\", position_m: (0.0, 0.0, 100.0))",
            "(name: \"C\", position_m: (0.0, 0.0, 100.0), attitude_q: (0.162528792, -0.281508125, 0.888073834, 0.325057584))",
        );
        assert!(Mission::parse(&ok, "ok").is_ok());
    }

    #[test]
    fn duplicate_names_are_an_error() {
        let text = MINIMAL.replace("(name: \"C\"", "(name: \"A\"");
        let (line, _, field, message) = invalid(&text);
        assert_eq!(line, 8);
        assert_eq!(field, "satellites");
        assert!(
            message.contains("\"A\"") && message.contains("satellites[0]"),
            "{message}"
        );
    }

    #[test]
    fn non_finite_and_non_positive_numbers_are_errors() {
        let (line, col, field, message) =
            invalid(&MINIMAL.replace("(100.0, -100.0, 100.0)", "(100.0, NaN, 100.0)"));
        assert_eq!((line, col, field.as_str()), (4, 14, "target.position_m"));
        assert!(message.contains("finite"), "{message}");
        let (_, _, field, _) = invalid(&MINIMAL.replace("(0.0, 0.0, 100.0)", "(0.0, inf, 100.0)"));
        assert_eq!(field, "satellites[2].position_m");
        let (line, col, field, message) = invalid(&MINIMAL.replace("7200000.0", "0.0"));
        assert_eq!((line, col, field.as_str()), (3, 13, "orbit.radius_m"));
        assert!(message.contains("greater than zero"), "{message}");
        let (_, _, field, _) = invalid(&MINIMAL.replace("name: \"B\"", "name: \"  \""));
        assert_eq!(field, "satellites[1].name");
    }

    #[test]
    fn syntax_and_type_errors_are_located() {
        let (line, _, field, message) =
            invalid(&MINIMAL.replace("(radius_m: 7200000.0)", "(radius_m: \"big\")"));
        assert_eq!((line, field.as_str()), (3, "orbit.radius_m"));
        assert!(message.contains("Expected float"), "{message}");
        let (line, _, field, message) =
            invalid(&MINIMAL.replace("    target: (position_m: (100.0, -100.0, 100.0)),\n", ""));
        assert_eq!((line, field.as_str()), (9, "mission"));
        assert!(message.contains("`target`"), "{message}");
        let (line, col, _, _) = invalid("");
        assert_eq!((line, col), (1, 1));
        let (line, _, _, message) = invalid(&format!("{MINIMAL} trailing"));
        assert_eq!(line, 10);
        assert!(message.contains("end of the file"), "{message}");
        let (_, _, field, _) =
            invalid(&MINIMAL.replace("(100.0, -100.0, 100.0)", "(100.0, -100.0)"));
        assert_eq!(field, "target.position_m");
    }

    #[test]
    fn nested_structs_take_defaults_field_by_field() {
        let text = MINIMAL.replace(
            "    satellites: [",
            "    control: (position: false),\n    sim: (seed: 7),\n    satellites: [",
        );
        let m = Mission::parse(&text, "m.ron").unwrap();
        assert!(!m.control.position && m.control.attitude);
        assert_eq!(m.control.kq, Control::default().kq);
        assert_eq!(m.sim.seed, 7);
        assert_eq!(m.sim.dt_s, Sim::default().dt_s);
        let spec = m.scenario_spec();
        assert_eq!(spec.satellites[0].mass_kg, DEFAULT_MASS_KG);
        assert_eq!(spec.satellites[0].inertia_kg_m2, DEFAULT_INERTIA_KG_M2);
        assert_eq!(spec.maneuver_s, DEFAULT_MANEUVER_S);
        assert_eq!(spec.inclination_rad, 0.0);
        // And every default is valid on its own.
        assert!(
            Mission::parse(MINIMAL, "m")
                .unwrap()
                .scenario_spec()
                .validate()
                .is_ok()
        );
    }

    #[test]
    fn whole_mission_errors_point_at_the_field() {
        // A cross-field error: the control period is not a whole number of steps.
        let text = MINIMAL.replace(
            "    satellites: [",
            "    sim: (\n        dt_s: 0.5,\n        control_dt_s: 0.75,\n    ),\n    satellites: [",
        );
        let (line, col, field, message) = invalid(&text);
        assert_eq!((line, col, field.as_str()), (7, 9, "sim.control_dt_s"));
        assert!(message.contains("whole number of steps"), "{message}");
        // A defaulted field that the written one makes invalid: point at the enclosing `sim`.
        let text = MINIMAL.replace(
            "    satellites: [",
            "    sim: (dt_s: 0.3),\n    satellites: [",
        );
        let (line, col, field, _) = invalid(&text);
        assert_eq!((line, col, field.as_str()), (5, 5, "sim.control_dt_s"));
        // A tuple element: point at the tuple's field.
        let text = MINIMAL.replace(
            "(name: \"B\",",
            "(name: \"B\", inertia_kg_m2: (1.0, 1.0, 3.0),",
        );
        let (line, col, field, message) = invalid(&text);
        assert_eq!(
            (line, col, field.as_str()),
            (7, 21, "satellites[1].inertia_kg_m2")
        );
        assert!(message.contains("rigid body"), "{message}");
        // Single values are rejected where they are read.
        let text = MINIMAL.replace(
            "    satellites: [",
            "    control: (kq: (0.2, -0.2, 0.2)),\n    satellites: [",
        );
        let (line, _, field, message) = invalid(&text);
        assert_eq!((line, field.as_str()), (5, "control.kq[1]"));
        assert!(message.contains("greater than zero"), "{message}");
        let text = MINIMAL.replace("    satellites: [", "    contrl: (),\n    satellites: [");
        let (_, _, field, message) = invalid(&text);
        assert_eq!(field, "contrl");
        assert!(message.contains("`control`"), "{message}");
    }

    #[test]
    fn field_positions_skip_strings_and_comments() {
        let text = "M(\n  a: \"b: (\", // c: 1\n  /* d: [ */ e: [ (f: 1), (f: r#\"g: \"#) ],\n)";
        let found: Vec<_> = field_positions(text)
            .into_iter()
            .map(|(p, pos)| (p, pos.line, pos.col))
            .collect();
        assert_eq!(
            found,
            vec![
                ("a".to_string(), 2, 3),
                ("e".to_string(), 3, 14),
                ("e[0].f".to_string(), 3, 20),
                ("e[1].f".to_string(), 3, 28),
            ]
        );
    }

    #[test]
    fn unreadable_file_names_the_path() {
        let e = Mission::load(Path::new("/nonexistent/boresight.ron")).unwrap_err();
        assert!(matches!(e, MissionError::Io { .. }));
        assert!(
            e.to_string()
                .starts_with("/nonexistent/boresight.ron: cannot read")
        );
    }
}
