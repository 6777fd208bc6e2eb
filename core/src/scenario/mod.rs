//! The scenario: a [`Mission`] (the schema, in the file's units) checked once, planned once and
//! converted to SI once, ready to run as many times as wanted.
//!
//! * [`schema`]: the mission's serde types and every default, in the file's units.
//! * [`check`]: the one validation pass; errors name a [`FieldPath`] and the value in the
//!   file's unit.
//! * [`warnings`]: what is valid but unwise.
//! * [`examples`]: the patent's worked example and seed 2's simulation, built in code.
//!
//! **Conversion** (here, and nowhere else): orbit angles deg → rad; gyro noise arcsec/s^½ and
//! arcsec/s^{3/2} → rad/s^½ and rad/s^{3/2}; biases deg/h → rad/s; tracker noise arcsec → rad;
//! tracker directions normalised; the filter's σ deg → rad; a satellite without `thrusters`
//! gets [`allocation::default_layout`]; `sensing` left out is `Estimated` with sensors,
//! `Ideal` without. Every other field is SI already and is read as written.
//!
//! **Limits.** One circular chief orbit and one target fixed in LVLH. The seed can be changed
//! on a valid scenario ([`Scenario::with_seed`]) without checking again; any other change means
//! building a new one.

pub mod check;
pub mod examples;
pub mod schema;
pub mod warnings;

pub use check::{FieldPath, MAX_SAMPLES, MAX_TICKS, ScenarioError, Schedule, Segment};
pub use schema::{
    ControlSettings, DEFAULT_INERTIA_KG_M2, DEFAULT_MANEUVER_S, DEFAULT_MASS_KG, Estimator, Gyro,
    Mission, Orbit, PerSatellite, ReportSettings, Satellite, Sensing, Sensors, SimSettings,
    StarTracker, Target, Thruster,
};

use crate::allocation::{self, Thruster as ThrusterConfig};
use crate::attitude::Quat;
use crate::navigation::{FilterStart, NavigationConfig};
use crate::orbit::CircularOrbit;
use crate::planner::{self, Plan, SatelliteSpec};
use crate::sensors::{GyroConfig, StarTrackerConfig};
use crate::units::{RAD_PER_ARCSEC, RAD_S_PER_DEG_H};
use nalgebra::Vector3;

impl Mission {
    /// The satellites as the planner takes them.
    pub fn satellite_specs(&self) -> Vec<SatelliteSpec> {
        self.satellites
            .iter()
            .map(|s| SatelliteSpec {
                name: s.name.clone(),
                r_h_m: Vector3::from(s.position_m),
                q_bh: s.attitude(),
            })
            .collect()
    }

    /// The target position in LVLH \[m\].
    pub fn target_h_m(&self) -> Vector3<f64> {
        Vector3::from(self.target.position_m)
    }

    /// What the controllers use: as written, or `Estimated` exactly when there are sensors.
    pub fn sensing_mode(&self) -> Sensing {
        match (self.sensing, &self.sensors) {
            (Some(Sensing::Ideal), _) | (None, None) => Sensing::Ideal,
            (Some(Sensing::Estimated), _) | (None, Some(_)) => Sensing::Estimated,
        }
    }
}

impl Satellite {
    /// The attitude as written (a checked mission holds a unit one; it is not renormalised).
    pub fn attitude(&self) -> Quat {
        Quat::from_array(self.attitude_q)
    }

    /// The thrusters as the allocator takes them (the default layout if none are written).
    pub fn core_thrusters(&self) -> Vec<ThrusterConfig> {
        match &self.thrusters {
            None => allocation::default_layout(),
            Some(t) => t
                .iter()
                .map(|t| ThrusterConfig {
                    direction_b: Vector3::from(t.direction_body),
                    position_b_m: Vector3::from(t.position_body_m),
                    max_thrust_n: t.max_thrust_n,
                })
                .collect(),
        }
    }
}

/// A checked, planned mission in SI, ready to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    mission: Mission,
    orbit: CircularOrbit,
    plan: Plan,
    schedule: Schedule,
    thrusters: Vec<Vec<ThrusterConfig>>,
    navigation: Option<NavigationConfig>,
    warnings: Vec<String>,
}

impl Scenario {
    /// Checks `mission` ([`Mission::check`]), plans the formation and collects the warnings.
    /// An unusable field or a degenerate formation is an error.
    pub fn new(mission: Mission) -> Result<Scenario, ScenarioError> {
        let schedule = mission.schedule()?;
        let o = &mission.orbit;
        let orbit = CircularOrbit::new(
            o.radius_m,
            o.inclination_deg.to_radians(),
            o.raan_deg.to_radians(),
            o.arg_latitude_deg.to_radians(),
        )
        .map_err(|e| ScenarioError::Field {
            field: FieldPath::field("orbit"),
            message: e.to_string(),
        })?;
        let plan = planner::plan_any(&mission.satellite_specs(), &mission.target_h_m())
            .map_err(ScenarioError::Geometry)?;
        let thrusters: Vec<_> = mission
            .satellites
            .iter()
            .map(Satellite::core_thrusters)
            .collect();
        let navigation = mission
            .sensors
            .as_ref()
            .map(|sensors| navigation_config(&mission, sensors, &schedule));
        let warnings = warnings::warnings(&mission, &thrusters);
        Ok(Scenario {
            mission,
            orbit,
            plan,
            schedule,
            thrusters,
            navigation,
            warnings,
        })
    }

    /// The same scenario with every random source seeded from `seed` (`sim.seed`).
    pub fn with_seed(&self, seed: u64) -> Scenario {
        let mut s = self.clone();
        s.mission.sim.seed = seed;
        s
    }

    /// The mission as written (checked), in the file's units.
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    /// The chief orbit.
    pub fn orbit(&self) -> &CircularOrbit {
        &self.orbit
    }

    /// The planner's result for the initial placement.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The run's clock.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// What the controllers use ([`Mission::sensing_mode`]).
    pub fn sensing(&self) -> Sensing {
        self.mission.sensing_mode()
    }

    /// Satellite `i`'s thrusters.
    pub fn thrusters(&self, i: usize) -> &[ThrusterConfig] {
        &self.thrusters[i]
    }

    /// The sensors and filter every satellite carries, if any.
    pub fn navigation(&self) -> Option<&NavigationConfig> {
        self.navigation.as_ref()
    }

    /// Warnings found at validation (eq 40, sampled-loop stability, …), in plain words.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Number of integration steps of the run.
    pub fn total_ticks(&self) -> u64 {
        self.schedule.total_ticks
    }

    /// Samples recorded per satellite.
    pub fn samples_per_satellite(&self) -> usize {
        (self.schedule.total_ticks / self.schedule.output_ticks + 1) as usize
    }
}

/// The sensors and the filter's start in SI, with the tracker clock from the check.
fn navigation_config(m: &Mission, sensors: &Sensors, schedule: &Schedule) -> NavigationConfig {
    let g = &sensors.gyro;
    let e = m.estimator.clone().unwrap_or_default();
    let rad = |v: [f64; 3]| Vector3::from(v).map(f64::to_radians);
    NavigationConfig {
        gyro: GyroConfig {
            dt_s: g.dt_s,
            arw_rad_per_sqrt_s: g.arw_arcsec_per_sqrt_s * RAD_PER_ARCSEC,
            rrw_rad_per_s_sqrt_s: g.rrw_arcsec_per_s_sqrt_s * RAD_PER_ARCSEC,
            initial_bias_rad_s: Vector3::from(g.initial_bias_deg_per_h) * RAD_S_PER_DEG_H,
        },
        star_trackers: sensors
            .star_trackers
            .iter()
            .map(|t| StarTrackerConfig {
                reference_n: Vector3::from(t.reference_direction).normalize(),
                sigma_rad: t.noise_arcsec * RAD_PER_ARCSEC,
                interval_s: t.interval_s,
                outages_s: t.outages_s.clone(),
            })
            .collect(),
        start: FilterStart {
            attitude_error_rad: rad(e.initial_attitude_error_deg),
            attitude_sigma_rad: rad(e.initial_attitude_sigma_deg),
            bias_sigma_rad_s: Vector3::from(e.initial_bias_sigma_deg_per_h) * RAD_S_PER_DEG_H,
            initial_errors: e.initial_errors,
            gate_chi2: e.gate_chi2,
        },
        tracker_ticks: schedule.tracker_ticks.clone(),
        window_start_s: m.sim.estimation_window_start_s,
    }
}
