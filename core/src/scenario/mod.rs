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
//! tracker directions normalised; gyro scale factors ppm → dimensionless; gyro and tracker
//! misalignments arcsec → rad; tracker exclusion angles deg → rad; the filter's σ deg → rad; a satellite without `thrusters`
//! gets [`allocation::default_layout`]; `sensing` left out is `Estimated` with sensors,
//! `Ideal` without. Every other field is SI already and is read as written.
//!
//! **Limits.** One circular chief orbit and one target (fixed in LVLH, a ground site or a
//! star, [`crate::target`]); a run that brings a moving target near a singular geometry is
//! refused when it is loaded (`clearance`). The seed can be changed
//! on a valid scenario ([`Scenario::with_seed`]) without checking again; any other change means
//! building a new one.

mod campaign;
pub use campaign::Campaign;
mod check;
mod clearance;
pub mod error;
pub mod examples;
pub mod limits;
pub mod schema;
pub mod warnings;

pub use check::{FieldPath, MAX_SAMPLES, MAX_TICKS, ScenarioError, Schedule, Segment};
pub use schema::{
    AimFrom, AttitudeIntegral, Ccsds, Celestial, ControlSettings,
    DEFAULT_ATTITUDE_INTEGRAL_LIMIT_RAD, DEFAULT_ATTITUDE_KI, DEFAULT_DRAG_AREA_M2,
    DEFAULT_DRAG_COEFFICIENT, DEFAULT_ELEVATION_MASK_DEG, DEFAULT_INERTIA_KG_M2,
    DEFAULT_MANEUVER_S, DEFAULT_MASS_KG, DEFAULT_MAX_WHEEL_MOMENTUM_NMS, DEFAULT_MIN_ON_S,
    DEFAULT_PROPELLANT_FRACTION, Drag, Estimator, GroundSite, GuidanceSettings, Gyro, Mission,
    Orbit, PerSatellite, PerturbationSettings, ReportSettings, Satellite, Sensing, Sensors,
    SimSettings, StarTracker, Structure, Target, Thruster, ThrusterPulse, Timeline, TimelineEntry,
    TimelineIdle, Unload, Wheels,
};

use crate::allocation::{self, AttitudeActuator, Thruster as ThrusterConfig};
use crate::attitude::Quat;
use crate::chief::{ChiefModel, ChiefPath, Lvlh};
use crate::dynamics::SatState;
use crate::earth::{self, EarthOrientation, Epoch};
use crate::flight::SatFlight;
use crate::geomagnetic::Dipole;
use crate::guidance::{Frame, Motion, SatGuidance};
use crate::momentum::UnloadConfig;
use crate::navigation::{FilterStart, NavigationConfig};
use crate::orbit::CircularOrbit;
use crate::perturbations::{Atmosphere, Perturbations, Torques};
use crate::planner::{self, Plan, SatelliteSpec};
use crate::sensors::{GyroConfig, StarTrackerConfig};
use crate::target::{Pass, TargetKind, TargetMotion, TargetPlace};
use crate::units::{PER_PPM, RAD_PER_ARCSEC, RAD_S_PER_DEG_H};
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

    /// The translational perturbations on, in SI.
    pub fn perturbations(&self) -> Perturbations {
        let p = &self.perturbations;
        Perturbations {
            j2: p.j2,
            drag: p.drag.map(|d| Atmosphere {
                density_kg_m3: d.density_kg_m3,
                reference_altitude_m: d.reference_altitude_m,
                scale_height_m: d.scale_height_m,
            }),
        }
    }

    /// The relative performance error's window `budget.window_s` in control instants (at
    /// least one).
    pub fn rpe_window_controls(&self) -> u64 {
        ((self.budget.window_s / self.sim.control_dt_s).round() as u64).max(1)
    }

    /// Momentum unloading in SI, when it is on and the wheels hold the attitude.
    pub fn unload(&self) -> Option<UnloadConfig> {
        let c = &self.control;
        let wheels = c.attitude && c.attitude_actuator == AttitudeActuator::Wheels;
        let h_max = self.wheels.max_momentum_nms;
        self.wheels
            .unload
            .filter(|_| wheels)
            .map(|u| UnloadConfig::new(u.start_fraction, u.stop_fraction, u.torque_nm, h_max))
    }

    /// Each wheel's torque limit [N·m]: `wheels.max_torque_nm`, or `control.max_torque_nm`.
    pub fn wheel_max_torque_nm(&self) -> f64 {
        self.wheels
            .max_torque_nm
            .unwrap_or(self.control.max_torque_nm)
    }

    /// The chief's `c_d a / m` [m²/kg]; 0 without `orbit.drag_area_m2`.
    pub fn chief_ballistic_m2_kg(&self) -> f64 {
        match (self.orbit.drag_area_m2, self.orbit.mass_kg) {
            (Some(a), Some(m)) => self.orbit.drag_coefficient * a / m,
            _ => 0.0,
        }
    }

    /// The disturbance torques on satellite `s`, in SI.
    pub fn torques_on(&self, s: &Satellite) -> Torques {
        let p = &self.perturbations;
        Torques {
            gravity_gradient: p.gravity_gradient,
            cp_offset_b_m: p.aero_torque.then(|| Vector3::from(s.cp_offset_m)),
            dipole_b_am2: p.magnetic.map(|m| Vector3::from(m.dipole_am2)),
        }
    }

    /// The start of the pointing window \[s\]: `max(sim.estimation_window_start_s,
    /// maneuver_s)`.
    pub fn pointing_window_start_s(&self) -> f64 {
        self.sim.estimation_window_start_s.max(self.maneuver_s)
    }

    /// How the chief moves: its circular orbit under the perturbations on.
    pub fn chief_model(&self) -> Result<ChiefModel, ScenarioError> {
        Ok(ChiefModel::new(
            self.circular_orbit()?,
            self.perturbations(),
            self.chief_ballistic_m2_kg(),
        ))
    }

    /// The chief's orbit, placed in GCRS.
    pub fn circular_orbit(&self) -> Result<CircularOrbit, ScenarioError> {
        let o = &self.orbit;
        CircularOrbit::new(
            o.radius_m,
            o.inclination_deg.to_radians(),
            o.raan_deg.to_radians(),
            o.arg_latitude_deg.to_radians(),
        )
        .map_err(|e| ScenarioError::Field {
            field: FieldPath::field("orbit"),
            message: e.to_string(),
        })
    }

    /// Where target `i` is written: `target`, or `targets[i]`.
    pub fn target_field(&self, i: usize) -> FieldPath {
        if self.target.is_some() {
            FieldPath::field("target")
        } else {
            FieldPath::field("targets").index(i)
        }
    }

    /// Target `t` (written at `field`) in SI: degrees → radians, a site through WGS-84 to
    /// ITRS, a star's right ascension and declination to its GCRS unit direction.
    fn target_place(t: &Target, field: &FieldPath) -> Result<TargetPlace, ScenarioError> {
        if let Some(g) = &t.ground {
            let (site_itrs_m, up_itrs) =
                earth::site_itrs(g.latitude_deg, g.longitude_deg, g.altitude_m).map_err(|e| {
                    ScenarioError::Field {
                        field: field.key("ground"),
                        message: e.to_string(),
                    }
                })?;
            return Ok(TargetPlace::Ground {
                site_itrs_m,
                up_itrs,
                mask_rad: t.mask_deg().to_radians(),
            });
        }
        if let Some(c) = &t.celestial {
            let (sa, ca) = c.ra_deg.to_radians().sin_cos();
            let (sd, cd) = c.dec_deg.to_radians().sin_cos();
            return Ok(TargetPlace::Celestial(Vector3::new(cd * ca, cd * sa, sd)));
        }
        Ok(TargetPlace::Lvlh(Vector3::from(
            t.position_m.unwrap_or_default(),
        )))
    }

    /// The first target's motion, with the Earth's orientation ready for `0 ≤ t ≤ span_s`.
    /// Checks the orbit, the epoch and the targets first.
    pub fn target_motion(&self, span_s: f64) -> Result<TargetMotion, ScenarioError> {
        let mut all = self.target_motions_upto(span_s, 1)?;
        Ok(all.remove(0))
    }

    /// Every target's motion, in mission order, on one chief and one Earth orientation ready
    /// for `0 ≤ t ≤ span_s`. Checks the orbit, the epoch and the targets first.
    pub fn target_motions(&self, span_s: f64) -> Result<Vec<TargetMotion>, ScenarioError> {
        self.target_motions_upto(span_s, usize::MAX)
    }

    fn target_motions_upto(
        &self,
        span_s: f64,
        at_most: usize,
    ) -> Result<Vec<TargetMotion>, ScenarioError> {
        self.check_orbit_and_target()?;
        let epoch =
            Epoch::parse(&self.orbit.epoch_utc, self.orbit.ut1_minus_utc_s).map_err(|e| {
                ScenarioError::Field {
                    field: FieldPath::field("orbit").key("epoch_utc"),
                    message: e.to_string(),
                }
            })?;
        let chief = ChiefPath::new(&self.chief_model()?, self.sim.dt_s, span_s);
        let earth = EarthOrientation::new(epoch, span_s);
        self.targets()
            .iter()
            .take(at_most)
            .enumerate()
            .map(|(i, t)| {
                Ok(TargetMotion::new(
                    Self::target_place(t, &self.target_field(i))?,
                    chief.clone(),
                    earth.clone(),
                ))
            })
            .collect()
    }

    /// The plan for the target where it is `t_s` seconds after the epoch (what `plan --at`
    /// shows). Checks the orbit and the target, not the rest of the mission.
    pub fn plan_at(&self, t_s: f64) -> Result<Plan, ScenarioError> {
        let motion = self.target_motion(t_s)?;
        planner::plan_any_towards(&self.satellite_specs(), &motion.aim(t_s))
            .map_err(ScenarioError::Geometry)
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

impl Satellite {
    /// Its state at t = 0 as the truth starts it, in the LVLH frame `lvlh0` of t = 0: the
    /// position and velocity as written, the attitude `attitude_q ⊗ q_hn`, and the body rate
    /// relative to inertial space, the written rate relative to LVLH plus LVLH's own.
    pub fn initial_state(&self, lvlh0: &Lvlh) -> SatState {
        let q_bh = self.attitude().normalized();
        SatState {
            r_h_m: Vector3::from(self.position_m),
            v_h_m_s: Vector3::from(self.velocity_m_s),
            q_bn: (q_bh * lvlh0.q_hn()).normalized(),
            omega_bn_b: Vector3::from(self.angular_velocity_rad_s)
                + q_bh.transform(&lvlh0.omega_hn_h),
        }
    }
}

/// The instants the pointing statistics (the Monte Carlo percentiles, the budget's check) and
/// the budget's indices take: from `from_s` on and, for a ground target, only inside a pass.
#[derive(Clone, Debug, PartialEq)]
pub struct PointingWindow {
    /// The window's start \[s\] ([`Mission::pointing_window_start_s`]).
    pub from_s: f64,
    /// A ground target's passes.
    pub passes: Option<Vec<Pass>>,
    /// A timeline's entries `[from, to)` \[s\].
    pub entries: Option<Vec<(f64, f64)>>,
}

impl PointingWindow {
    /// Whether the window takes the instant `t_s`.
    pub fn contains(&self, t_s: f64) -> bool {
        t_s >= self.from_s
            && self
                .passes
                .as_ref()
                .is_none_or(|p| p.iter().any(|p| p.contains(t_s)))
            && self
                .entries
                .as_ref()
                .is_none_or(|e| e.iter().any(|&(a, b)| t_s >= a && t_s < b))
    }
}

/// A checked, planned mission in SI, ready to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    mission: Mission,
    orbit: CircularOrbit,
    chief: ChiefModel,
    /// Every target, in mission order (at least one; the first is [`Scenario::target`]).
    targets: Vec<TargetMotion>,
    /// The timeline over several targets, when there is one.
    campaign: Option<Campaign>,
    passes: Vec<Pass>,
    motion: Motion,
    /// The plan guidance flies to (the plan at `FixedAt`'s instant, else `plan`).
    flown: Plan,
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
        let orbit = mission.circular_orbit()?;
        let fixed_at = match mission.guidance.structure {
            Structure::FixedAt { t_s } => Some(t_s),
            Structure::Track | Structure::Attitude => None,
        };
        let duration_s = mission.sim.duration_s;
        let targets = mission.target_motions(duration_s.max(fixed_at.unwrap_or(0.0)))?;
        let target = &targets[0];
        let specs = mission.satellite_specs();
        let plan_for = |t_s: f64| {
            planner::plan_any_towards(&specs, &target.aim(t_s)).map_err(ScenarioError::Geometry)
        };
        let plan = plan_for(0.0)?;
        let (motion, flown) = match (target.moves(), fixed_at) {
            (false, _) => (Motion::Still, plan.clone()),
            (true, Some(t_s)) => (Motion::Held, plan_for(t_s)?),
            // A lone satellite has no structure to turn: its boresight alone tracks.
            (true, None) if specs.len() == 1 => (Motion::Held, plan.clone()),
            (true, None) => (Motion::Tracking, plan.clone()),
        };
        let passes = target.passes(duration_s);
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
        let chief = mission.chief_model()?;
        let first_positions: Vec<Vector3<f64>> = match mission.guidance.structure {
            Structure::Attitude => specs.iter().map(|s| s.r_h_m).collect(),
            _ => flown.satellites.iter().map(|s| s.r_after_h_m).collect(),
        };
        let campaign = campaign::plan(&mission, &targets, &first_positions)?;
        let mut scenario = Scenario {
            mission,
            orbit,
            chief,
            targets,
            campaign,
            passes,
            motion,
            flown,
            plan,
            schedule,
            thrusters,
            navigation,
            warnings,
        };
        let guidances: Vec<SatGuidance> = (0..scenario.mission.satellites.len())
            .map(|i| scenario.guidance(i))
            .collect();
        clearance::check(
            &scenario.mission,
            scenario.target(),
            &scenario.flown,
            &guidances,
            scenario.motion,
        )?;
        if scenario.campaign.is_none()
            && (scenario.targets.len() > 1 || scenario.mission.timeline.is_some())
        {
            scenario.warnings.push(format!(
                "timeline: no target has a window between the manoeuvre's end ({} s) and the run's end ({duration_s} s), so Auto chose no entry: the formation points at \"{}\", the first target, throughout",
                scenario.mission.maneuver_s,
                scenario.mission.target().name
            ));
        }
        if scenario.target_never_visible() {
            let t = scenario.mission.target();
            let warning = format!(
                "target.elevation_mask_deg: \"{}\" is never above its {}° mask during the {} s run: there are no passes, so no in-pass pointing and no budget figures",
                t.name,
                t.mask_deg(),
                duration_s
            );
            scenario.warnings.push(warning);
        }
        Ok(scenario)
    }

    /// Whether the target is a ground site never above its mask during the run.
    pub fn target_never_visible(&self) -> bool {
        self.target().kind() == TargetKind::Ground && self.passes.is_empty()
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

    /// The chief as the truth flies it: the circular orbit, or integrated under J2 and drag.
    pub fn chief(&self) -> &ChiefModel {
        &self.chief
    }

    /// The planner's result for the initial placement and the target at t = 0.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The plan guidance flies the structure to: the target at `FixedAt`'s instant, else the
    /// same as [`Scenario::plan`].
    pub fn flown_plan(&self) -> &Plan {
        &self.flown
    }

    /// How guidance moves (a still target; held or tracking structure).
    pub fn motion(&self) -> Motion {
        self.motion
    }

    /// The first target (the one of a single-target mission) and how it moves.
    pub fn target(&self) -> &TargetMotion {
        &self.targets[0]
    }

    /// The passes over a ground target during the run (none for other targets).
    pub fn passes(&self) -> &[Pass] {
        &self.passes
    }

    /// The frame guidance reads at `t_s`: LVLH's attitude and its motion in the controllers'
    /// model (`control.model`) on the run's chief, and the active target.
    pub fn frame(&self, t_s: f64) -> Frame {
        let lvlh = self.target().chief().lvlh(t_s);
        Frame {
            q_hn: lvlh.q_hn(),
            motion: self.mission.control.model.motion(&lvlh, &self.orbit),
            target: self.active_target(t_s).1.state(t_s),
        }
    }

    /// Every target and how it moves, in mission order.
    pub fn targets(&self) -> &[TargetMotion] {
        &self.targets
    }

    /// The timeline over several targets (its windows, entries and flights), if any.
    pub fn campaign(&self) -> Option<&Campaign> {
        self.campaign.as_ref()
    }

    /// The target pointed at (or turned to) at `t_s`, with its index in the mission: the
    /// timeline's active entry's, or the one target.
    pub fn active_target(&self, t_s: f64) -> (usize, &TargetMotion) {
        match &self.campaign {
            None => (0, self.target()),
            Some(c) => {
                let i = c.timeline.entries()[c.timeline.active(t_s)].target;
                (i, &self.targets[i])
            }
        }
    }

    /// Satellite `i`'s command over the run: its guidance, or the timeline's.
    pub fn flight(&self, i: usize) -> SatFlight {
        match &self.campaign {
            None => SatFlight::Single(Box::new(self.guidance(i))),
            Some(c) => c.flights[i].clone(),
        }
    }

    /// The Earth's field model of the magnetic torque (IGRF's dipole at the epoch), when it is
    /// on.
    pub fn geomagnetic_field(&self) -> Option<Dipole> {
        let year = self.target().earth().epoch().decimal_year();
        self.mission
            .perturbations
            .magnetic
            .map(|_| Dipole::at_decimal_year(year))
    }

    /// The instants the pointing statistics and the budget's indices take.
    pub fn pointing_window(&self) -> PointingWindow {
        match &self.campaign {
            None => PointingWindow {
                from_s: self.mission.pointing_window_start_s(),
                passes: (self.target().kind() == TargetKind::Ground).then(|| self.passes.clone()),
                entries: None,
            },
            // With a timeline: inside its entries.
            Some(c) => PointingWindow {
                from_s: 0.0,
                passes: None,
                entries: Some(
                    c.timeline
                        .entries()
                        .iter()
                        .map(|e| (e.from_s, e.to_s))
                        .collect(),
                ),
            },
        }
    }

    /// Satellite `i`'s guidance.
    pub fn guidance(&self, i: usize) -> SatGuidance {
        SatGuidance::new(
            &self.flown,
            i,
            &Vector3::from(self.mission.satellites[i].position_m),
            self.motion,
            self.mission.maneuver_s,
        )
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
    let arcsec = |v: [f64; 3]| Vector3::from(v) * RAD_PER_ARCSEC;
    NavigationConfig {
        gyro: GyroConfig {
            dt_s: g.dt_s,
            arw_rad_per_sqrt_s: g.arw_arcsec_per_sqrt_s * RAD_PER_ARCSEC,
            rrw_rad_per_s_sqrt_s: g.rrw_arcsec_per_s_sqrt_s * RAD_PER_ARCSEC,
            initial_bias_rad_s: Vector3::from(g.initial_bias_deg_per_h) * RAD_S_PER_DEG_H,
            scale_factor: Vector3::from(g.scale_factor_ppm) * PER_PPM,
            misalignment_rad: arcsec(g.misalignment_arcsec),
        },
        star_trackers: sensors
            .star_trackers
            .iter()
            .map(|t| StarTrackerConfig {
                reference_n: Vector3::from(t.reference_direction).normalize(),
                sigma_rad: t.noise_arcsec * RAD_PER_ARCSEC,
                interval_s: t.interval_s,
                outages_s: t.outages_s.clone(),
                misalignment_rad: arcsec(t.misalignment_arcsec),
                sun_exclusion_rad: t.sun_exclusion_deg.to_radians(),
                earth_exclusion_rad: t.earth_exclusion_deg.to_radians(),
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
