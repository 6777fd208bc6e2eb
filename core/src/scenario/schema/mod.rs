//! The mission schema: the one description of a mission, as a mission file writes it.
//!
//! **Units and frames.** Every field carries its unit in its name, in the file's unit (metres,
//! seconds, kilograms, degrees for the orbit and the filter's σ, arcsec and deg/h for the
//! sensors). Positions and velocities are in the chief's LVLH frame (+y radial out, +z orbit
//! normal, +x = y × z); attitudes are Shuster scalar-last quaternions `(q1, q2, q3, q4)`,
//! LVLH → body. The file format is documented field by field in `missions/README.md`.
//!
//! **Defaults.** Each default is written once, here, in the file's unit (the attitude-filter
//! gate reads [`crate::estimator::DEFAULT_GATE_CHI2`], the thrusters [`allocation::default_layout`]).
//! Every field outside the planner's minimal file is optional, nested ones too:
//! `control: (position: false)` is a whole `control`.
//!
//! **Checks.** These types only describe; they accept any number. What is physically valid is
//! decided by [`super::Mission::check`], which names the field and its value in the unit
//! written here, and the conversion to SI happens once, in [`super::Scenario::new`].
//!
//! **Files.** The mission and its sections here; the controllers' section (`control`) and the
//! sensors' and the filter's (`sensing`) each in a file of their own.
//!
//! **Limits.** The schema is format-neutral serde: parsing text (and locating a field in it) is
//! the application's job.

use crate::allocation::{self, AllocationWeights};
use crate::earth::DEFAULT_EPOCH_UTC;
pub use crate::flight::TimelineIdle;
pub use crate::guidance::{AimFrom, Structure};
use crate::perturbations;
use serde::{Deserialize, Serialize};

mod control;
mod sensing;

pub use control::{
    AttitudeIntegral, ControlSettings, DEFAULT_ATTITUDE_INTEGRAL_LIMIT_RAD, DEFAULT_ATTITUDE_KI,
};
pub use sensing::{Estimator, Gyro, Sensing, Sensors, StarTracker};

/// A mission: one formation (or a lone satellite), one target, and everything needed to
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
    /// The common target: fixed in LVLH, a ground site or a star. Exactly one of `target` and
    /// `targets` is written; `target: (…)` is a list of one, saved back as it was read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<Target>,
    /// Several targets, each pointed at in its windows as `timeline` says. Names unique.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub targets: Vec<Target>,
    /// Which target is pointed at when (DESIGN.md §10). Default: with one target, that target
    /// over the whole run (no timeline); with several, `Auto`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timeline: Option<Timeline>,
    /// What the formation does between entries with nothing to do. Default `HoldLast`.
    #[serde(default, skip_serializing_if = "TimelineIdle::is_default")]
    pub timeline_idle: TimelineIdle,
    /// The formation: at least three satellites, or a lone one; names unique.
    pub satellites: Vec<Satellite>,
    /// Duration of the virtual-structure manoeuvre \[s\], ≥ 0. Default 1800.
    #[serde(default = "default_maneuver_s")]
    pub maneuver_s: f64,
    /// How guidance follows a moving target. Default: [`GuidanceSettings::default`].
    #[serde(default, skip_serializing_if = "GuidanceSettings::is_default")]
    pub guidance: GuidanceSettings,
    /// Scheduler settings.
    #[serde(default)]
    pub sim: SimSettings,
    /// Controller settings.
    #[serde(default)]
    pub control: ControlSettings,
    /// What the controllers use. Default: `Estimated` when `sensors` is given, else `Ideal`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensing: Option<Sensing>,
    /// Attitude sensors, the same on every satellite (each with its own noise). Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<Sensors>,
    /// The attitude filter's start; needs `sensors`. Default: see [`Estimator`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator: Option<Estimator>,
    /// The weights of the thrust-allocation objective (DESIGN.md §4). Default:
    /// [`AllocationWeights::default`].
    #[serde(default)]
    pub allocation: AllocationWeights,
    /// What the batch report writes. Default: [`ReportSettings::default`].
    #[serde(default, skip_serializing_if = "ReportSettings::is_default")]
    pub report: ReportSettings,
    /// The forces and torques beyond the point-mass Earth (DESIGN.md §9). Default: all off.
    #[serde(default, skip_serializing_if = "PerturbationSettings::is_default")]
    pub perturbations: PerturbationSettings,
    /// The reaction wheels of every satellite. Default: [`Wheels::default`].
    #[serde(default, skip_serializing_if = "Wheels::is_default")]
    pub wheels: Wheels,
    /// On–off thrusters with a minimum on-time. Default: none (proportional thrust).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrusters_pulse: Option<ThrusterPulse>,
    /// The pointing budget predicted before the run. Default: [`Budget::default`].
    #[serde(default, skip_serializing_if = "Budget::is_default")]
    pub budget: Budget,
}

impl Mission {
    /// Every target, in the order written (`target: (…)` is a list of one; empty only in a
    /// mission that fails its check).
    pub fn targets(&self) -> &[Target] {
        match &self.target {
            Some(t) => std::slice::from_ref(t),
            None => &self.targets,
        }
    }

    /// Every target, to edit in place.
    pub fn targets_mut(&mut self) -> &mut [Target] {
        match &mut self.target {
            Some(t) => std::slice::from_mut(t),
            None => &mut self.targets,
        }
    }

    /// The first target: the one of a single-target mission. A mission with none (which fails
    /// its check) reads the default LVLH origin.
    pub fn target(&self) -> &Target {
        static NONE: std::sync::LazyLock<Target> =
            std::sync::LazyLock::new(|| Target::lvlh(DEFAULT_TARGET_NAME, [0.0; 3]));
        self.targets().first().unwrap_or(&NONE)
    }

    /// The first target, to edit in place (one is added if there is none).
    pub fn target_mut(&mut self) -> &mut Target {
        if self.targets().is_empty() {
            self.target = Some(Target::lvlh(DEFAULT_TARGET_NAME, [0.0; 3]));
        }
        &mut self.targets_mut()[0]
    }
}

/// Mission field `budget`: how the pointing budget is taken (ECSS-E-ST-60-10C indices).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Budget {
    /// The window of the relative performance error (RPE) \[s\], a whole multiple of
    /// `sim.control_dt_s`, > 0. Default 10.
    pub window_s: f64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget { window_s: 10.0 }
    }
}

impl Budget {
    /// Whether every field has its default (the field is then left out of a saved file).
    pub fn is_default(&self) -> bool {
        *self == Budget::default()
    }
}

/// Mission field `perturbations` (DESIGN.md §9); every field optional, all off by default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerturbationSettings {
    /// The Earth's J2 on the chief and every satellite. Default off.
    pub j2: bool,
    /// Drag in an exponential atmosphere on every satellite (and on the chief if
    /// `orbit.drag_area_m2` is given). Default: none; `drag: ()` is the 500 km atmosphere.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub drag: Option<Drag>,
    /// The gravity-gradient torque on every satellite. Default off.
    pub gravity_gradient: bool,
    /// The aerodynamic torque: each satellite's drag force acting at its `cp_offset_m` from
    /// the centre of mass (needs `drag`). Default off.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub aero_torque: bool,
    /// The magnetic torque `m × B` of a residual dipole in the Earth's field (IGRF's tilted
    /// dipole for the epoch). Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub magnetic: Option<Magnetic>,
}

/// Mission field `perturbations.magnetic`: every satellite's residual magnetic dipole.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Magnetic {
    /// The residual dipole in body axes [A·m²], each component finite.
    pub dipole_am2: [f64; 3],
}

impl PerturbationSettings {
    /// Whether every field has its default (the field is then left out of a saved file).
    pub fn is_default(&self) -> bool {
        *self == PerturbationSettings::default()
    }
}

/// Mission field `perturbations.drag`: the exponential atmosphere ρ₀ exp(−(h − h₀)/H).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Drag {
    /// ρ₀ at the reference altitude \[kg/m³\], > 0. Default 6.967e-13 (500 km).
    pub density_kg_m3: f64,
    /// h₀ above the equatorial radius \[m\]. Default 500 000.
    pub reference_altitude_m: f64,
    /// H \[m\], > 0. Default 63 822.
    pub scale_height_m: f64,
}

impl Default for Drag {
    fn default() -> Self {
        Drag {
            density_kg_m3: perturbations::DEFAULT_DENSITY_KG_M3,
            reference_altitude_m: perturbations::DEFAULT_REFERENCE_ALTITUDE_M,
            scale_height_m: perturbations::DEFAULT_SCALE_HEIGHT_M,
        }
    }
}

/// Mission field `wheels`: each satellite's reaction wheels, one per body axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Wheels {
    /// Per-axis torque limit [N·m], > 0. Default: `control.max_torque_nm`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_torque_nm: Option<f64>,
    /// Per-axis momentum limit [N·m·s], > 0; a full wheel delivers no torque that would fill
    /// it further. Default 4, a small satellite's 0.1 N·m wheel (missions/README.md says where
    /// the figure comes from).
    pub max_momentum_nms: f64,
    /// The wheels' momentum relative to the body at t = 0, body axes [N·m·s], each within
    /// `±max_momentum_nms`. Default (0, 0, 0). It couples into the body's rotation
    /// (`ω × h_w`, the gyrostat) whether or not the wheels are commanded.
    #[serde(skip_serializing_if = "is_zero3")]
    pub initial_momentum_nms: [f64; 3],
    /// Momentum unloading by the thrusters (DESIGN.md §10). Default: [`Unload::default`];
    /// `None` turns it off.
    #[serde(skip_serializing_if = "Unload::is_default_setting")]
    pub unload: Option<Unload>,
}

/// The default wheel momentum limit [N·m·s].
pub const DEFAULT_MAX_WHEEL_MOMENTUM_NMS: f64 = 4.0;

impl Default for Wheels {
    fn default() -> Self {
        Wheels {
            max_torque_nm: None,
            max_momentum_nms: DEFAULT_MAX_WHEEL_MOMENTUM_NMS,
            initial_momentum_nms: [0.0; 3],
            unload: Some(Unload::default()),
        }
    }
}

impl Wheels {
    /// Whether every field has its default (the field is then left out of a saved file).
    pub fn is_default(&self) -> bool {
        *self == Wheels::default()
    }
}

/// Mission field `wheels.unload`: the thrusters take momentum out of the wheels. When any
/// axis's wheel holds more than `start_fraction` of `max_momentum_nms`, the allocator is also
/// asked for the dump torque `−k h_w` (each axis within `±torque_nm`, `k = torque_nm /
/// (stop_fraction · max_momentum_nms)`), until every axis holds less than `stop_fraction`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Unload {
    /// The fraction of the momentum limit at which a dump starts, in (0, 1]. Default 0.5.
    pub start_fraction: f64,
    /// The fraction below which every axis must be for the dump to end, in (0, 1) and below
    /// `start_fraction`. Default 0.1.
    pub stop_fraction: f64,
    /// The largest dump torque on each body axis [N·m], > 0. Default 0.02.
    pub torque_nm: f64,
}

impl Default for Unload {
    fn default() -> Self {
        Unload {
            start_fraction: 0.5,
            stop_fraction: 0.1,
            torque_nm: 0.02,
        }
    }
}

impl Unload {
    /// Whether `setting` is the default (unloading on with the default figures).
    fn is_default_setting(setting: &Option<Unload>) -> bool {
        *setting == Some(Unload::default())
    }
}

/// Mission field `thrusters_pulse`: on–off thrusters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ThrusterPulse {
    /// The minimum on-time, the quantum of every pulse \[s\], > 0 and ≤ `control_dt_s`.
    /// Default 0.02.
    pub min_on_s: f64,
}

/// The default minimum on-time \[s\].
pub const DEFAULT_MIN_ON_S: f64 = 0.02;

impl Default for ThrusterPulse {
    fn default() -> Self {
        ThrusterPulse {
            min_on_s: DEFAULT_MIN_ON_S,
        }
    }
}

/// Mission field `guidance`: how the structure follows a moving target.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuidanceSettings {
    /// `Track` (default): the structure's normal follows the target; `FixedAt(t_s: …)`: the
    /// structure is planned for the target at `t_s` and held, only the attitudes track. The
    /// same for a target fixed in LVLH.
    pub structure: Structure,
    /// Where each boresight is aimed from: `Position` (default), the satellite's navigated
    /// position, or `Guidance`, where guidance places it.
    pub aim_from: AimFrom,
}

impl GuidanceSettings {
    /// Whether every field has its default (the field is then left out of a saved file).
    pub fn is_default(&self) -> bool {
        *self == GuidanceSettings::default()
    }
}

/// Mission field `report`: what the batch report writes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReportSettings {
    /// Which satellites get their own figures and time-series file. Default `Auto`.
    pub per_satellite: PerSatellite,
    /// Which CCSDS ephemeris and attitude messages (OEM, AEM) the report writes beside the
    /// time series. Default `V2`.
    pub ccsds: Ccsds,
}

/// Mission field `report.ccsds`: the version of the CCSDS Orbit and Attitude Ephemeris
/// Messages (KVN) written for the chief and every satellite with its own files.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Ccsds {
    /// OEM 2.0 (CCSDS 502.0-B-2) and AEM 2.0 (CCSDS 504.0-B-2): what Orekit and STK read.
    #[default]
    V2,
    /// OEM 1.0 and AEM 1.0, with `ATTITUDE_DIR` and `QUATERNION_TYPE = LAST`: what GMAT reads.
    V1,
    /// No CCSDS files.
    None,
}

impl ReportSettings {
    /// Whether every field has its default (the field is then left out of a saved file).
    pub fn is_default(&self) -> bool {
        *self == ReportSettings::default()
    }
}

/// Which satellites get their own figures and `timeseries_<name>.csv` (mission field
/// `report.per_satellite`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum PerSatellite {
    /// `All` for up to [`PerSatellite::AUTO_ALL_UP_TO`] satellites, else
    /// `Worst(`[`PerSatellite::AUTO_WORST`]`)`.
    #[default]
    Auto,
    /// Every satellite.
    All,
    /// The k satellites with the largest final pointing error (ties in mission order).
    Worst(usize),
}

impl PerSatellite {
    /// The largest formation `Auto` writes every satellite of; larger formations also get the
    /// formation-level figures and `formation_timeseries.csv`.
    pub const AUTO_ALL_UP_TO: usize = 12;
    /// How many satellites `Auto` writes above [`PerSatellite::AUTO_ALL_UP_TO`].
    pub const AUTO_WORST: usize = 3;

    /// Whether a formation of `n` satellites gets the formation-level figures and
    /// `formation_timeseries.csv` (and its multi-satellite figures draw only the chosen
    /// satellites).
    pub fn formation_level(n: usize) -> bool {
        n > Self::AUTO_ALL_UP_TO
    }

    /// For a formation of `n`: `None` for every satellite, else `Some(k)` for the k worst
    /// (k < n).
    pub fn worst(self, n: usize) -> Option<usize> {
        let k = match self {
            PerSatellite::All => return None,
            PerSatellite::Auto if n <= Self::AUTO_ALL_UP_TO => return None,
            PerSatellite::Auto => Self::AUTO_WORST,
            PerSatellite::Worst(k) => k,
        };
        (k < n).then_some(k)
    }
}

/// The default manoeuvre duration \[s\].
pub const DEFAULT_MANEUVER_S: f64 = 1800.0;
/// The default mass \[kg\].
pub const DEFAULT_MASS_KG: f64 = 100.0;
/// The default principal moments [kg·m²].
pub const DEFAULT_INERTIA_KG_M2: [f64; 3] = [10.0, 12.0, 8.0];
/// The default target name.
pub const DEFAULT_TARGET_NAME: &str = "target";

fn default_maneuver_s() -> f64 {
    DEFAULT_MANEUVER_S
}

/// The chief's circular reference orbit (mission field `orbit`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Orbit {
    /// Orbit radius ℜ from the Earth's centre \[m\], > 0.
    pub radius_m: f64,
    /// Inclination \[deg\]. Default 0.
    #[serde(default)]
    pub inclination_deg: f64,
    /// Right ascension of the ascending node \[deg\]. Default 0.
    #[serde(default)]
    pub raan_deg: f64,
    /// Argument of latitude of the chief at the epoch \[deg\] (GCRS elements). Default 0.
    #[serde(default)]
    pub arg_latitude_deg: f64,
    /// The instant t = 0, ISO 8601 UTC. Default [`DEFAULT_EPOCH_UTC`].
    #[serde(default = "default_epoch", skip_serializing_if = "is_default_epoch")]
    pub epoch_utc: String,
    /// UT1 − UTC \[s\], |·| ≤ 1. Default 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub ut1_minus_utc_s: f64,
    /// The chief's drag area \[m²\], > 0: with `perturbations.drag`, the chief (the
    /// formation's reference point) feels drag too. Default: none (no drag on the chief).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub drag_area_m2: Option<f64>,
    /// The chief's drag coefficient, > 0. Default 2.2.
    #[serde(
        default = "default_drag_coefficient",
        skip_serializing_if = "is_default_drag_coefficient"
    )]
    pub drag_coefficient: f64,
    /// The chief's mass \[kg\], > 0; needed with `drag_area_m2`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
}

/// The default drag coefficient.
pub const DEFAULT_DRAG_COEFFICIENT: f64 = 2.2;
/// The default drag area of a satellite \[m²\].
pub const DEFAULT_DRAG_AREA_M2: f64 = 0.5;
/// The default propellant, as a fraction of `mass_kg`.
pub const DEFAULT_PROPELLANT_FRACTION: f64 = 0.2;

fn default_drag_coefficient() -> f64 {
    DEFAULT_DRAG_COEFFICIENT
}

fn is_default_drag_coefficient(v: &f64) -> bool {
    *v == DEFAULT_DRAG_COEFFICIENT
}

fn default_drag_area() -> f64 {
    DEFAULT_DRAG_AREA_M2
}

fn is_default_drag_area(v: &f64) -> bool {
    *v == DEFAULT_DRAG_AREA_M2
}

fn default_epoch() -> String {
    DEFAULT_EPOCH_UTC.to_string()
}

fn is_default_epoch(s: &str) -> bool {
    s == DEFAULT_EPOCH_UTC
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_zero3(v: &[f64; 3]) -> bool {
    *v == [0.0; 3]
}

/// Mission field `timeline`: which target is pointed at when.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Timeline {
    /// The entries that maximise the priority-weighted observed time, each a whole window of
    /// its target, with time for the slew between consecutive ones (an exact optimum).
    Auto,
    /// These entries, in time order; each is checked against its target's windows, the one
    /// before it and the slew between them.
    Manual(Vec<TimelineEntry>),
}

/// One entry of a `Manual` timeline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimelineEntry {
    /// The target's name.
    pub target: String,
    /// Start \[s\].
    pub from_s: f64,
    /// End \[s\], > `from_s`.
    pub to_s: f64,
    /// How the formation points at it. Default: `guidance.structure`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub structure: Option<Structure>,
}

/// The default priority of a target.
pub const DEFAULT_PRIORITY: f64 = 1.0;

/// The common target (mission field `target`): exactly one of `position_m` (fixed in LVLH),
/// `ground` (a site on the turning Earth) and `celestial` (a star).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// Target position in LVLH \[m\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_m: Option<[f64; 3]>,
    /// Name used in reports. Default: `"target"`.
    #[serde(default = "default_target_name")]
    pub name: String,
    /// A geodetic WGS-84 site.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground: Option<GroundSite>,
    /// A direction fixed in GCRS (ICRS right ascension and declination), at infinite range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub celestial: Option<Celestial>,
    /// Elevation above which the chief is in a pass \[deg\] (ground sites only). Default
    /// [`DEFAULT_ELEVATION_MASK_DEG`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elevation_mask_deg: Option<f64>,
    /// The weight of its observed time in an `Auto` timeline, > 0. Default
    /// [`DEFAULT_PRIORITY`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub priority: Option<f64>,
}

impl Target {
    /// A target fixed in LVLH at `position_m`.
    pub fn lvlh(name: &str, position_m: [f64; 3]) -> Target {
        Target {
            position_m: Some(position_m),
            name: name.to_string(),
            ground: None,
            celestial: None,
            elevation_mask_deg: None,
            priority: None,
        }
    }

    /// The priority, as written or the default.
    pub fn priority(&self) -> f64 {
        self.priority.unwrap_or(DEFAULT_PRIORITY)
    }

    /// The elevation mask \[deg\], as written or the default.
    pub fn mask_deg(&self) -> f64 {
        self.elevation_mask_deg
            .unwrap_or(DEFAULT_ELEVATION_MASK_DEG)
    }
}

/// The default elevation mask of a ground site \[deg\].
pub const DEFAULT_ELEVATION_MASK_DEG: f64 = 10.0;

/// Mission field `target.ground`: a geodetic WGS-84 site.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundSite {
    /// Geodetic latitude \[deg\], in [−90, 90].
    pub latitude_deg: f64,
    /// Longitude, east positive \[deg\].
    pub longitude_deg: f64,
    /// Height above the WGS-84 ellipsoid \[m\]. Default 0.
    #[serde(default)]
    pub altitude_m: f64,
}

/// Mission field `target.celestial`: a star's ICRS coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Celestial {
    /// Right ascension \[deg\].
    pub ra_deg: f64,
    /// Declination \[deg\], in [−90, 90].
    pub dec_deg: f64,
}

fn default_target_name() -> String {
    DEFAULT_TARGET_NAME.to_string()
}

/// One satellite of the formation (an entry of mission field `satellites`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Satellite {
    /// Unique, non-empty name.
    pub name: String,
    /// Position relative to the chief in LVLH \[m\].
    pub position_m: [f64; 3],
    /// Velocity relative to the chief in LVLH [m/s]. Default: zero.
    #[serde(default)]
    pub velocity_m_s: [f64; 3],
    /// Current attitude, LVLH → body, scalar last; unit (never normalised for you). Default:
    /// `(0, 0, 0, 1)` (body axes along LVLH).
    #[serde(default = "identity_q")]
    pub attitude_q: [f64; 4],
    /// Initial body rate relative to LVLH, body axes [rad/s]. Default: zero.
    #[serde(default)]
    pub angular_velocity_rad_s: [f64; 3],
    /// Mass \[kg\], > 0. Default 100.
    #[serde(default = "default_mass")]
    pub mass_kg: f64,
    /// Principal moments of inertia (J1, J2, J3) [kg·m²], a rigid body. Default (10, 12, 8).
    #[serde(default = "default_inertia")]
    pub inertia_kg_m2: [f64; 3],
    /// Body-fixed thrusters. Default: the 12-thruster layout of
    /// [`allocation::default_layout`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrusters: Option<Vec<Thruster>>,
    /// Specific impulse of the thrusters \[s\], > 0. Default 220.
    #[serde(default = "default_isp")]
    pub isp_s: f64,
    /// Propellant on board \[kg\], 0 ≤ · < `mass_kg` (the rest is dry mass); the thrusters
    /// stop when it is spent. Default: 20 % of `mass_kg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub propellant_kg: Option<f64>,
    /// Drag area \[m²\], ≥ 0 (with `perturbations.drag`). Default 0.5.
    #[serde(
        default = "default_drag_area",
        skip_serializing_if = "is_default_drag_area"
    )]
    pub drag_area_m2: f64,
    /// Drag coefficient, > 0. Default 2.2.
    #[serde(
        default = "default_drag_coefficient",
        skip_serializing_if = "is_default_drag_coefficient"
    )]
    pub drag_coefficient: f64,
    /// The centre of pressure's offset from the centre of mass, body axes \[m\] (with
    /// `perturbations.aero_torque`), each component finite. Default (0, 0, 0).
    #[serde(default, skip_serializing_if = "is_zero3")]
    pub cp_offset_m: [f64; 3],
    /// The satellite's `OBJECT_ID` in the CCSDS files (an international designator such as
    /// `"2027-001A"`, or any printable ASCII). Default: the name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ccsds_id: Option<String>,
}

fn identity_q() -> [f64; 4] {
    [0.0, 0.0, 0.0, 1.0]
}

fn default_mass() -> f64 {
    DEFAULT_MASS_KG
}

fn default_inertia() -> [f64; 3] {
    DEFAULT_INERTIA_KG_M2
}

fn default_isp() -> f64 {
    allocation::DEFAULT_ISP_S
}

impl Satellite {
    /// A satellite at `position_m` with every other field at its default.
    pub fn at(name: &str, position_m: [f64; 3]) -> Satellite {
        Satellite {
            name: name.to_string(),
            position_m,
            velocity_m_s: [0.0; 3],
            attitude_q: identity_q(),
            angular_velocity_rad_s: [0.0; 3],
            mass_kg: DEFAULT_MASS_KG,
            inertia_kg_m2: DEFAULT_INERTIA_KG_M2,
            thrusters: None,
            isp_s: allocation::DEFAULT_ISP_S,
            propellant_kg: None,
            drag_area_m2: DEFAULT_DRAG_AREA_M2,
            drag_coefficient: DEFAULT_DRAG_COEFFICIENT,
            cp_offset_m: [0.0; 3],
            ccsds_id: None,
        }
    }

    /// The satellite's `OBJECT_ID` in the CCSDS files: `ccsds_id`, or the name as KVN can
    /// carry it ([`crate::ccsds::kvn_text`]).
    pub fn object_id(&self) -> String {
        self.ccsds_id
            .clone()
            .unwrap_or_else(|| crate::ccsds::kvn_text(&self.name))
    }

    /// The propellant on board \[kg\]: `propellant_kg`, or its default.
    pub fn propellant(&self) -> f64 {
        self.propellant_kg
            .unwrap_or(DEFAULT_PROPELLANT_FRACTION * self.mass_kg)
    }
}

/// One entry of a satellite's `thrusters`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Thruster {
    /// Unit direction of the force on the satellite, body axes (not normalised for you).
    pub direction_body: [f64; 3],
    /// Position relative to the centre of mass, body axes \[m\].
    pub position_body_m: [f64; 3],
    /// Thrust limit \[N\], ≥ 0; 0 marks a failed thruster.
    pub max_thrust_n: f64,
}

/// Scheduler settings (mission field `sim`); every field optional.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// Simulated time \[s\], ≥ 0, a whole number of `dt_s`. Default 9000.
    pub duration_s: f64,
    /// Integration step \[s\], > 0. Default 0.5.
    pub dt_s: f64,
    /// Control period \[s\], a whole multiple of `dt_s`. Default 0.5.
    pub control_dt_s: f64,
    /// Interval between recorded samples \[s\], a whole multiple of `dt_s`. Default 10.
    pub output_interval_s: f64,
    /// Seed from which every random source derives its own. Default 1.
    pub seed: u64,
    /// Pointing band of the settle time \[arcsec\], > 0. Default 1.
    pub settle_pointing_arcsec: f64,
    /// Position band of the settle time \[m\], > 0. Default 0.001.
    pub settle_position_m: f64,
    /// Start of the window of the estimation statistics \[s\], ≥ 0. Default 250 (seed 2).
    pub estimation_window_start_s: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings {
            duration_s: 9000.0,
            dt_s: 0.5,
            control_dt_s: 0.5,
            output_interval_s: 10.0,
            seed: 1,
            settle_pointing_arcsec: 1.0,
            settle_position_m: 1e-3,
            estimation_window_start_s: 250.0,
        }
    }
}
