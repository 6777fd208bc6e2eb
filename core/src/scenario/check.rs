//! The one validation pass over a [`Mission`]: every field the physics cannot use is an error
//! that names the field ([`FieldPath`]) and its value in the unit the mission writes it in.
//!
//! **What is checked.** Finite numbers everywhere; positive or non-negative values where the
//! physics needs them (radius, steps, gains, mass, inertia, noise); intervals that are whole
//! numbers of `sim.dt_s` (and tracker intervals of `sensors.gyro.dt_s`), checked and not
//! rounded; a rigid-body inertia; unit attitude quaternions (never normalised); non-zero tracker
//! directions; small sensor faults (misalignments ≤ 1°, scale factors ≤ 10 %) and exclusion
//! angles in [0°, 180°); thruster layouts and allocation weights ([`crate::allocation`]); unique,
//! non-empty names; a `ccsds_id` that KVN can carry ([`crate::ccsds::kvn_value_problem`]); and
//! text that is plain data: a control character (C0, C1 or DEL) in any name
//! or text field is refused, so a mission file can never drive a terminal.
//!
//! **Limits.** Geometry (collinear satellites and so on) is the planner's business
//! ([`crate::planner::plan_any`]); what is valid but unwise (eq 40, sampled-loop stability) is a
//! warning ([`super::warnings`]).

pub use super::error::{FieldPath, ScenarioError, Segment};
use super::limits as L;
use super::schema::{Mission, Satellite, Sensing, Sensors, Structure, Target, Unload};
use crate::allocation::{self, AllocatorError, AttitudeActuator, Thruster};
use crate::attitude::Quat;
use crate::ccsds::kvn_value_problem;
use crate::earth::Epoch;
use std::collections::HashMap;

/// Most samples a run may record per satellite.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// Most ticks a run may take.
pub const MAX_TICKS: u64 = 4_000_000_000;

/// The largest misalignment per axis \[arcsec\] (1°): the fault models are small-angle.
pub const MAX_MISALIGNMENT_ARCSEC: f64 = 3600.0;

/// The largest gyro scale-factor error per axis \[ppm\] (10 %).
pub const MAX_SCALE_FACTOR_PPM: f64 = 1e5;

/// Relative slack when checking that an interval is a whole number of steps.
const MULTIPLE_TOLERANCE: f64 = 1e-9;

fn bad(field: &FieldPath, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Field {
        field: field.clone(),
        message: message.into(),
    }
}

fn finite(field: &FieldPath, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad(field, format!("expected a finite number, got {v}")))
    }
}

/// Three finite components each within `±limit` (in `unit`), an error naming `field[i]`
/// otherwise; `why` says where the limit comes from.
fn within_each(
    field: &FieldPath,
    values: &[f64; 3],
    limit: f64,
    unit: &str,
    why: &str,
) -> Result<(), ScenarioError> {
    for (i, &c) in values.iter().enumerate() {
        if !(c.is_finite() && c.abs() <= limit) {
            return Err(bad(
                &field.index(i),
                format!(
                    "expected a finite number between -{limit} and {limit} [{unit}] ({why}), got {c}"
                ),
            ));
        }
    }
    Ok(())
}

/// An exclusion angle: finite, 0 ≤ x < 180 degrees.
fn exclusion_angle(field: &FieldPath, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() && (0.0..180.0).contains(&v) {
        Ok(v)
    } else {
        Err(bad(
            field,
            format!(
                "expected an angle of at least 0 and less than 180 [deg] (0: no exclusion), got {v}"
            ),
        ))
    }
}

/// Plain text: no control character (C0, C1, DEL), which a terminal or a viewer would obey.
fn plain_text(field: &FieldPath, text: &str) -> Result<(), ScenarioError> {
    match text.chars().enumerate().find(|(_, c)| c.is_control()) {
        None => Ok(()),
        Some((i, c)) => Err(bad(
            field,
            format!(
                "contains the control character U+{:04X} at character {}; names and texts must be plain text",
                c as u32,
                i + 1
            ),
        )),
    }
}

/// A name: plain text that is not blank.
fn name(field: &FieldPath, text: &str) -> Result<(), ScenarioError> {
    plain_text(field, text)?;
    if text.trim().is_empty() {
        return Err(bad(
            field,
            format!("expected a non-empty name, got {text:?}"),
        ));
    }
    Ok(())
}

/// `value / dt` as a whole number of ticks, or an error naming `field`.
fn whole_ticks(field: &FieldPath, value: f64, dt: f64) -> Result<u64, ScenarioError> {
    let ratio = value / dt;
    let k = ratio.round();
    if (ratio - k).abs() > MULTIPLE_TOLERANCE * ratio.max(1.0) {
        return Err(bad(
            field,
            format!(
                "{value} s is not a whole number of steps of sim.dt_s = {dt} s (it is {ratio} steps)"
            ),
        ));
    }
    if k > MAX_TICKS as f64 {
        return Err(bad(
            field,
            format!("{value} s is {k} steps of {dt} s; at most {MAX_TICKS} are allowed"),
        ));
    }
    Ok(k as u64)
}

/// `value / dt` as a whole number of at least one tick, or an error naming `field`.
fn whole_steps(field: &FieldPath, value: f64, dt: f64) -> Result<u64, ScenarioError> {
    match whole_ticks(field, value, dt)? {
        0 => Err(bad(
            field,
            format!("must be at least one step of sim.dt_s = {dt} s"),
        )),
        k => Ok(k),
    }
}

/// The run's clock, from the check: every interval as a whole number of ticks of `sim.dt_s`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Schedule {
    /// Integration steps of the run.
    pub total_ticks: u64,
    /// Ticks per control period.
    pub control_ticks: u64,
    /// Ticks between recorded samples.
    pub output_ticks: u64,
    /// Ticks between gyro samples (filter epochs); 0 without sensors.
    pub gyro_ticks: u64,
    /// Ticks between each star tracker's readings, in `sensors.star_trackers` order.
    pub tracker_ticks: Vec<u64>,
}

impl Mission {
    /// The orbit (with its epoch) and the target: what placing the target at a time needs.
    pub(crate) fn check_orbit_and_target(&self) -> Result<(), ScenarioError> {
        let root = FieldPath::root();
        let orbit = root.key("orbit");
        L::ORBIT_RADIUS_M.check(&orbit.key("radius_m"), self.orbit.radius_m)?;
        L::INCLINATION_DEG.check(&orbit.key("inclination_deg"), self.orbit.inclination_deg)?;
        L::ORBIT_ANGLE_DEG.check(&orbit.key("raan_deg"), self.orbit.raan_deg)?;
        L::ORBIT_ANGLE_DEG.check(&orbit.key("arg_latitude_deg"), self.orbit.arg_latitude_deg)?;

        let ut1 = finite(&orbit.key("ut1_minus_utc_s"), self.orbit.ut1_minus_utc_s)?;
        if ut1.abs() > 1.0 {
            return Err(bad(
                &orbit.key("ut1_minus_utc_s"),
                format!(
                    "expected UT1 − UTC between -1 and 1 s (leap seconds keep it so), got {ut1}"
                ),
            ));
        }
        Epoch::parse(&self.orbit.epoch_utc, ut1)
            .map_err(|e| bad(&orbit.key("epoch_utc"), e.to_string()))?;
        self.check_chief()?;
        self.check_targets()?;
        Ok(())
    }

    /// The targets: exactly one of `target` and `targets` (a non-empty list), unique names,
    /// and each target's own fields.
    fn check_targets(&self) -> Result<(), ScenarioError> {
        match (&self.target, self.targets.is_empty()) {
            (Some(_), false) => {
                return Err(bad(
                    &FieldPath::field("targets"),
                    "expected either target: (…) or targets: [(…), …], got both",
                ));
            }
            (None, true) => {
                return Err(bad(
                    &FieldPath::field("targets"),
                    "expected a target: give target: (…) or a non-empty targets: [(…), …]",
                ));
            }
            _ => {}
        }
        if let Some(t) = &self.target {
            return Self::check_target(&FieldPath::field("target"), t);
        }
        let list = FieldPath::field("targets");
        let mut seen: HashMap<&str, usize> = HashMap::with_capacity(self.targets.len());
        for (i, t) in self.targets.iter().enumerate() {
            let at = list.index(i);
            Self::check_target(&at, t)?;
            if let Some(&first) = seen.get(t.name.as_str()) {
                return Err(bad(
                    &at.key("name"),
                    format!(
                        "targets[{i}] repeats the name \"{}\" of targets[{first}]; expected unique names",
                        t.name
                    ),
                ));
            }
            seen.insert(&t.name, i);
        }
        Ok(())
    }

    /// One target at `target`: its name, exactly one kind, that kind's coordinates, its
    /// priority.
    fn check_target(target: &FieldPath, t: &Target) -> Result<(), ScenarioError> {
        name(&target.key("name"), &t.name)?;
        let kinds: Vec<&str> = [
            ("position_m", t.position_m.is_some()),
            ("ground", t.ground.is_some()),
            ("celestial", t.celestial.is_some()),
        ]
        .into_iter()
        .filter_map(|(k, given)| given.then_some(k))
        .collect();
        match kinds.len() {
            1 => {}
            0 => {
                return Err(bad(
                    target,
                    "expected one kind of target: position_m (fixed in LVLH), ground (a site) or celestial (a star), got none",
                ));
            }
            _ => {
                return Err(bad(
                    target,
                    format!(
                        "expected exactly one kind of target, got {} at once",
                        kinds.join(" and ")
                    ),
                ));
            }
        }
        if let Some(p) = &t.position_m {
            L::POSITION_M.check3(&target.key("position_m"), p)?;
        }
        let angle_within = |field: &FieldPath, v: f64, what: &str| {
            if v.is_finite() && (-90.0..=90.0).contains(&v) {
                Ok(v)
            } else {
                Err(bad(
                    field,
                    format!("expected {what} between -90 and 90 degrees, got {v}"),
                ))
            }
        };
        if let Some(g) = &t.ground {
            let ground = target.key("ground");
            angle_within(&ground.key("latitude_deg"), g.latitude_deg, "a latitude")?;
            L::LONGITUDE_DEG.check(&ground.key("longitude_deg"), g.longitude_deg)?;
            L::SITE_ALTITUDE_M.check(&ground.key("altitude_m"), g.altitude_m)?;
        }
        if let Some(c) = &t.celestial {
            let celestial = target.key("celestial");
            L::RIGHT_ASCENSION_DEG.check(&celestial.key("ra_deg"), c.ra_deg)?;
            angle_within(&celestial.key("dec_deg"), c.dec_deg, "a declination")?;
        }
        if let Some(p) = t.priority {
            L::PRIORITY.check(&target.key("priority"), p)?;
        }
        if let Some(mask) = t.elevation_mask_deg {
            let field = target.key("elevation_mask_deg");
            if t.ground.is_none() {
                return Err(bad(
                    &field,
                    format!(
                        "an elevation mask applies only to a ground target, got {mask} for a target that is not one"
                    ),
                ));
            }
            angle_within(&field, mask, "an elevation")?;
        }
        Ok(())
    }

    /// Checks every field without planning the geometry: the first unusable field is an error
    /// naming its path and its value in the file's unit.
    pub fn check(&self) -> Result<(), ScenarioError> {
        self.schedule().map(drop)
    }

    /// The check of [`Mission::check`], returning the run's clock.
    pub fn schedule(&self) -> Result<Schedule, ScenarioError> {
        let root = FieldPath::root();
        plain_text(&root.key("name"), &self.name)?;
        plain_text(&root.key("description"), &self.description)?;

        self.check_orbit_and_target()?;
        if let Structure::FixedAt { t_s } = self.guidance.structure {
            let at = root.key("guidance").key("structure").key("t_s");
            L::SPAN_S.check(&at, t_s)?;
        }

        self.check_satellites()?;
        L::SPAN_S.check(&root.key("maneuver_s"), self.maneuver_s)?;

        let sim = root.key("sim");
        let s = &self.sim;
        let dt = L::DT_S.check(&sim.key("dt_s"), s.dt_s)?;
        L::SPAN_S.check(&sim.key("duration_s"), s.duration_s)?;
        L::PERIOD_S.check(&sim.key("control_dt_s"), s.control_dt_s)?;
        L::PERIOD_S.check(&sim.key("output_interval_s"), s.output_interval_s)?;
        L::SETTLE_POINTING_ARCSEC
            .check(&sim.key("settle_pointing_arcsec"), s.settle_pointing_arcsec)?;
        L::SETTLE_POSITION_M.check(&sim.key("settle_position_m"), s.settle_position_m)?;
        let total_ticks = whole_ticks(&sim.key("duration_s"), s.duration_s, dt)?;
        let control_ticks = whole_steps(&sim.key("control_dt_s"), s.control_dt_s, dt)?;
        let output_ticks = whole_steps(&sim.key("output_interval_s"), s.output_interval_s, dt)?;
        let samples = total_ticks / output_ticks + 1;
        if samples > MAX_SAMPLES {
            return Err(bad(
                &sim.key("output_interval_s"),
                format!(
                    "{} s over {} s records {samples} samples per satellite; at most {MAX_SAMPLES} are allowed",
                    s.output_interval_s, s.duration_s
                ),
            ));
        }

        let window = root.key("budget").key("window_s");
        let w = L::PERIOD_S.check(&window, self.budget.window_s)?;
        let control_dt = control_ticks as f64 * dt;
        let periods = w / control_dt;
        if periods.round() < 1.0
            || (periods - periods.round()).abs() > MULTIPLE_TOLERANCE * periods.max(1.0)
        {
            return Err(bad(
                &window,
                format!(
                    "{w} s is not a whole number of control periods of sim.control_dt_s = {control_dt} s (it is {periods} periods)"
                ),
            ));
        }

        let control = root.key("control");
        let c = &self.control;
        L::TRANSLATION_GAIN.check(&control.key("k1"), c.k1)?;
        L::TRANSLATION_GAIN.check(&control.key("k2"), c.k2)?;
        L::ATTITUDE_GAIN.check_each(&control.key("kq"), &c.kq)?;
        L::ATTITUDE_GAIN.check_each(&control.key("kw"), &c.kw)?;
        L::TORQUE_NM.check(&control.key("max_torque_nm"), c.max_torque_nm)?;
        let integral = control.key("attitude_integral");
        L::INTEGRAL_GAIN_PER_S.check(&integral.key("ki"), c.attitude_integral.ki)?;
        L::INTEGRAL_LIMIT_RAD.check(&integral.key("limit_rad"), c.attitude_integral.limit_rad)?;

        self.check_world(control_dt)?;

        allocation::validate_weights(&self.allocation).map_err(|e| match e {
            AllocatorError::Weight { field, message } => {
                bad(&root.key("allocation").key(field), message)
            }
            other => bad(&root.key("allocation"), other.to_string()),
        })?;

        L::SPAN_S.check(
            &sim.key("estimation_window_start_s"),
            s.estimation_window_start_s,
        )?;
        let (gyro_ticks, tracker_ticks) = match &self.sensors {
            None => {
                if self.estimator.is_some() {
                    return Err(bad(
                        &root.key("estimator"),
                        "the filter needs a `sensors` section (a gyro and star trackers) to estimate from",
                    ));
                }
                if self.sensing == Some(Sensing::Estimated) {
                    return Err(bad(
                        &root.key("sensing"),
                        "Estimated needs a `sensors` section (a gyro and star trackers) to estimate from",
                    ));
                }
                (0, Vec::new())
            }
            Some(sensors) => self.check_sensors(sensors, dt)?,
        };
        Ok(Schedule {
            total_ticks,
            control_ticks,
            output_ticks,
            gyro_ticks,
            tracker_ticks,
        })
    }

    /// The perturbations and the chief's drag: what the chief's track is integrated from
    /// (with `sim.dt_s`, its step, when J2 or drag is on).
    fn check_chief(&self) -> Result<(), ScenarioError> {
        let root = FieldPath::root();
        let p = &self.perturbations;
        if p.j2 || p.drag.is_some() {
            L::DT_S.check(&root.key("sim").key("dt_s"), self.sim.dt_s)?;
        }
        if let Some(d) = &p.drag {
            let at = root.key("perturbations").key("drag");
            L::DENSITY_KG_M3.check(&at.key("density_kg_m3"), d.density_kg_m3)?;
            L::REFERENCE_ALTITUDE_M
                .check(&at.key("reference_altitude_m"), d.reference_altitude_m)?;
            L::SCALE_HEIGHT_M.check(&at.key("scale_height_m"), d.scale_height_m)?;
        }
        if p.aero_torque && p.drag.is_none() {
            return Err(bad(
                &root.key("perturbations").key("aero_torque"),
                "the aerodynamic torque is the drag force's: it needs `perturbations.drag` (`drag: ()` is the 500 km atmosphere)",
            ));
        }
        if let Some(m) = &p.magnetic {
            L::DIPOLE_AM2.check3(
                &root.key("perturbations").key("magnetic").key("dipole_am2"),
                &m.dipole_am2,
            )?;
        }
        let orbit = root.key("orbit");
        if let Some(area) = self.orbit.drag_area_m2 {
            L::DRAG_AREA_M2.check(&orbit.key("drag_area_m2"), area)?;
            L::DRAG_COEFFICIENT
                .check(&orbit.key("drag_coefficient"), self.orbit.drag_coefficient)?;
            match self.orbit.mass_kg {
                Some(m) => {
                    L::MASS_KG.check(&orbit.key("mass_kg"), m)?;
                }
                None => {
                    return Err(bad(
                        &orbit.key("mass_kg"),
                        "the chief's drag needs its mass: give orbit.mass_kg with orbit.drag_area_m2",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The wheels and the pulses (`control_dt_s` the control period \[s\]); the perturbations
    /// are checked with the orbit ([`Mission::check_chief`]).
    fn check_world(&self, control_dt_s: f64) -> Result<(), ScenarioError> {
        let root = FieldPath::root();
        let wheels = root.key("wheels");
        if let Some(t) = self.wheels.max_torque_nm {
            L::TORQUE_NM.check(&wheels.key("max_torque_nm"), t)?;
        }
        let h_max = L::MOMENTUM_NMS.check(
            &wheels.key("max_momentum_nms"),
            self.wheels.max_momentum_nms,
        )?;
        within_each(
            &wheels.key("initial_momentum_nms"),
            &self.wheels.initial_momentum_nms,
            h_max,
            "N·m·s",
            "wheels.max_momentum_nms",
        )?;
        if let Some(u) = &self.wheels.unload {
            self.check_unload(&wheels.key("unload"), u)?;
        }
        if let Some(pulse) = &self.thrusters_pulse {
            let at = root.key("thrusters_pulse").key("min_on_s");
            let t = L::PERIOD_S.check(&at, pulse.min_on_s)?;
            if t > control_dt_s * (1.0 + 1e-12) {
                return Err(bad(
                    &at,
                    format!(
                        "a minimum on-time of {t} s is longer than the control period sim.control_dt_s = {control_dt_s} s"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Momentum unloading at `at`: two fractions in (0, 1], the stop below the start, a
    /// positive dump torque, and on every satellite a thruster to deliver it.
    fn check_unload(&self, at: &FieldPath, u: &Unload) -> Result<(), ScenarioError> {
        let fraction = |key: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 && v <= 1.0 {
                Ok(v)
            } else {
                Err(bad(
                    &at.key(key),
                    format!(
                        "expected a fraction of the wheels' momentum limit greater than 0 and at most 1, got {v}"
                    ),
                ))
            }
        };
        let start = fraction("start_fraction", u.start_fraction)?;
        let stop = fraction("stop_fraction", u.stop_fraction)?;
        if stop >= start {
            return Err(bad(
                &at.key("stop_fraction"),
                format!(
                    "a dump that stops at {stop} of the limit must start above it: expected less than start_fraction = {start}"
                ),
            ));
        }
        L::TORQUE_NM.check(&at.key("torque_nm"), u.torque_nm)?;
        let c = &self.control;
        if !(c.attitude && c.attitude_actuator == AttitudeActuator::Wheels) {
            return Ok(());
        }
        let list = FieldPath::field("satellites");
        for (i, s) in self.satellites.iter().enumerate() {
            if s.core_thrusters().iter().all(|t| t.max_thrust_n <= 0.0) {
                return Err(bad(
                    &list.index(i).key("thrusters"),
                    format!(
                        "satellite {:?} has no working thruster to unload its wheels (every max_thrust_n is 0): give it one, or turn unloading off with wheels: (unload: None)",
                        s.name
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A satellite's `ccsds_id`, whenever given: a KVN value.
    fn check_ccsds_id(at: &FieldPath, s: &Satellite) -> Result<(), ScenarioError> {
        if let Some(id) = &s.ccsds_id
            && let Some(why) = kvn_value_problem(id)
        {
            return Err(bad(
                &at.key("ccsds_id"),
                format!("{id:?} cannot be a CCSDS OBJECT_ID: {why}"),
            ));
        }
        Ok(())
    }

    fn check_satellites(&self) -> Result<(), ScenarioError> {
        let list = FieldPath::field("satellites");
        if self.satellites.is_empty() {
            return Err(bad(&list, "expected at least one satellite, got none"));
        }
        // Where each name was first seen: one pass, not a scan of the earlier ones per satellite.
        let mut seen: HashMap<&str, usize> = HashMap::with_capacity(self.satellites.len());
        let mut good_layouts: Vec<Vec<Thruster>> = Vec::new();
        for (i, s) in self.satellites.iter().enumerate() {
            let at = list.index(i);
            name(&at.key("name"), &s.name)?;
            if let Some(&first) = seen.get(s.name.as_str()) {
                return Err(bad(
                    &at.key("name"),
                    format!(
                        "satellites[{i}] repeats the name \"{}\" of satellites[{first}]; expected unique names",
                        s.name
                    ),
                ));
            }
            seen.insert(&s.name, i);
            Self::check_ccsds_id(&at, s)?;
            L::POSITION_M.check3(&at.key("position_m"), &s.position_m)?;
            L::VELOCITY_M_S.check3(&at.key("velocity_m_s"), &s.velocity_m_s)?;
            if let Err(norm) = Quat::try_unit(s.attitude_q) {
                return Err(bad(
                    &at.key("attitude_q"),
                    format!(
                        "expected a unit quaternion (q1, q2, q3, q4), norm 1 within {:e} (it is not normalised for you), got one of norm {norm}",
                        crate::attitude::UNIT_NORM_TOLERANCE
                    ),
                ));
            }
            L::ANGULAR_VELOCITY_RAD_S
                .check3(&at.key("angular_velocity_rad_s"), &s.angular_velocity_rad_s)?;
            L::MASS_KG.check(&at.key("mass_kg"), s.mass_kg)?;
            L::INERTIA_KG_M2.check_each(&at.key("inertia_kg_m2"), &s.inertia_kg_m2)?;
            let [j1, j2, j3] = s.inertia_kg_m2;
            let slack = 1e-12 * (j1 + j2 + j3);
            if j1 > j2 + j3 + slack || j2 > j3 + j1 + slack || j3 > j1 + j2 + slack {
                return Err(bad(
                    &at.key("inertia_kg_m2"),
                    format!(
                        "({j1}, {j2}, {j3}) kg·m² is not a rigid body: each principal moment must be at most the sum of the other two"
                    ),
                ));
            }
            L::ISP_S.check(&at.key("isp_s"), s.isp_s)?;
            let propellant = L::PROPELLANT_KG.check(&at.key("propellant_kg"), s.propellant())?;
            if propellant >= s.mass_kg {
                return Err(bad(
                    &at.key("propellant_kg"),
                    format!(
                        "{propellant} kg of propellant leaves no dry mass: expected less than mass_kg = {} kg",
                        s.mass_kg
                    ),
                ));
            }
            L::DRAG_AREA_M2.check(&at.key("drag_area_m2"), s.drag_area_m2)?;
            L::CP_OFFSET_M.check3(&at.key("cp_offset_m"), &s.cp_offset_m)?;
            L::DRAG_COEFFICIENT.check(&at.key("drag_coefficient"), s.drag_coefficient)?;
            let thrusters: Vec<Thruster> = s.core_thrusters();
            // A layout already found good (every satellite's is the default, usually) is
            // good again: its reach is not computed again for each satellite.
            if good_layouts.contains(&thrusters) {
                continue;
            }
            allocation::validate_thrusters(&thrusters).map_err(|e| match e {
                AllocatorError::Thruster {
                    index,
                    field,
                    message,
                } => bad(&at.key("thrusters").index(index).key(field), message),
                other => bad(&at.key("thrusters"), other.to_string()),
            })?;
            for (k, t) in thrusters.iter().enumerate() {
                let th = at.key("thrusters").index(k);
                L::THRUSTER_POSITION_M
                    .check_each(&th.key("position_body_m"), t.position_b_m.as_slice())?;
                L::THRUST_N.check(&th.key("max_thrust_n"), t.max_thrust_n)?;
            }
            if thrusters.iter().all(|t| t.max_thrust_n > 0.0)
                && let Some(d) = allocation::unreachable_force_direction(&thrusters)
            {
                return Err(bad(
                    &at.key("thrusters"),
                    format!(
                        "the thrusters cannot push along ({:.4}, {:.4}, {:.4}) (body axes) at all: a layout must produce force in every direction",
                        d.x, d.y, d.z
                    ),
                ));
            }
            good_layouts.push(thrusters);
        }
        Ok(())
    }

    /// The sensors: the gyro interval in ticks of `dt`, and each tracker's interval in ticks
    /// of `dt` (a whole number of gyro intervals, so every reading meets a filter epoch).
    fn check_sensors(&self, sensors: &Sensors, dt: f64) -> Result<(u64, Vec<u64>), ScenarioError> {
        let gyro = FieldPath::field("sensors").key("gyro");
        let g = &sensors.gyro;
        let gyro_dt = L::DT_S.check(&gyro.key("dt_s"), g.dt_s)?;
        let gyro_ticks = whole_steps(&gyro.key("dt_s"), gyro_dt, dt)?;
        L::ARW.check(&gyro.key("arw_arcsec_per_sqrt_s"), g.arw_arcsec_per_sqrt_s)?;
        L::RRW.check(
            &gyro.key("rrw_arcsec_per_s_sqrt_s"),
            g.rrw_arcsec_per_s_sqrt_s,
        )?;
        L::GYRO_BIAS_DEG_PER_H.check3(
            &gyro.key("initial_bias_deg_per_h"),
            &g.initial_bias_deg_per_h,
        )?;
        within_each(
            &gyro.key("scale_factor_ppm"),
            &g.scale_factor_ppm,
            MAX_SCALE_FACTOR_PPM,
            "ppm",
            "a scale-factor error of at most 10 %",
        )?;
        within_each(
            &gyro.key("misalignment_arcsec"),
            &g.misalignment_arcsec,
            MAX_MISALIGNMENT_ARCSEC,
            "arcsec",
            "the misalignment model is small-angle: at most 1 degree per axis",
        )?;
        let trackers = FieldPath::field("sensors").key("star_trackers");
        let mut tracker_ticks = Vec::with_capacity(sensors.star_trackers.len());
        for (j, t) in sensors.star_trackers.iter().enumerate() {
            let at = trackers.index(j);
            let direction = at.key("reference_direction");
            L::DIRECTION.check3(&direction, &t.reference_direction)?;
            let [x, y, z] = t.reference_direction;
            if x == 0.0 && y == 0.0 && z == 0.0 {
                return Err(bad(
                    &direction,
                    "expected a direction: three finite numbers, not all zero, got (0, 0, 0)",
                ));
            }
            L::TRACKER_NOISE_ARCSEC.check(&at.key("noise_arcsec"), t.noise_arcsec)?;
            let interval = L::PERIOD_S.check(&at.key("interval_s"), t.interval_s)?;
            let k = whole_ticks(&at.key("interval_s"), interval, gyro_dt)
                .map_err(|_| {
                    bad(
                        &at.key("interval_s"),
                        format!(
                            "{interval} s is not a whole number of gyro samples (sensors.gyro.dt_s = {gyro_dt} s)"
                        ),
                    )
                })?
                .max(1);
            tracker_ticks.push(k * gyro_ticks);
            for (w, &(a, b)) in t.outages_s.iter().enumerate() {
                if !(a.is_finite() && b.is_finite() && a >= 0.0 && a < b) {
                    return Err(bad(
                        &at.key("outages_s").index(w),
                        format!("expected (start, end) with 0 ≤ start < end [s], got ({a}, {b})"),
                    ));
                }
            }
            within_each(
                &at.key("misalignment_arcsec"),
                &t.misalignment_arcsec,
                MAX_MISALIGNMENT_ARCSEC,
                "arcsec",
                "the misalignment model is small-angle: at most 1 degree per axis",
            )?;
            exclusion_angle(&at.key("sun_exclusion_deg"), t.sun_exclusion_deg)?;
            exclusion_angle(&at.key("earth_exclusion_deg"), t.earth_exclusion_deg)?;
        }
        let e = self.estimator.clone().unwrap_or_default();
        let est = FieldPath::field("estimator");
        L::ATTITUDE_ERROR_DEG.check3(
            &est.key("initial_attitude_error_deg"),
            &e.initial_attitude_error_deg,
        )?;
        L::ATTITUDE_SIGMA_DEG.check_each(
            &est.key("initial_attitude_sigma_deg"),
            &e.initial_attitude_sigma_deg,
        )?;
        L::BIAS_SIGMA_DEG_PER_H.check_each(
            &est.key("initial_bias_sigma_deg_per_h"),
            &e.initial_bias_sigma_deg_per_h,
        )?;
        L::GATE_CHI2.check(&est.key("gate_chi2"), e.gate_chi2)?;
        Ok((gyro_ticks, tracker_ticks))
    }
}
