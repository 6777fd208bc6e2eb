//! The closed-loop formation simulation: a validated [`Scenario`] and the fixed-step scheduler
//! [`Simulation`] that runs the GN&C chain of [`crate::chain`] for every satellite.
//!
//! **Time.** Tick `k` is `t = k·dt` exactly. The dynamics advance one RK4 step per tick
//! ([`crate::dynamics`]); the chain runs every `control_dt = m·dt` and its force and torque are
//! held in between (zero-order hold). A sample of every satellite is recorded every
//! `output_interval = p·dt`, the first at t = 0, and at the last tick the final errors are
//! taken. All intervals must be whole multiples of `dt` (checked, not rounded).
//!
//! **Sensing and estimation** (when the mission has `sensors`, DESIGN.md §5): every
//! `gyro.dt_s` is a filter epoch. The gyro reads the true mean rate since the last epoch (the
//! rotation vector of the true attitude increment over Δt, plus bias and noise, see
//! [`crate::sensors`]), the MEKF propagates with it, then applies every star tracker due at
//! that instant (their intervals are whole numbers of gyro samples), one vector at a time
//! ([`crate::estimator`]). The epoch's estimation error δθ (true = δq(δθ) ⊗ q̂), the filter's
//! 1σ and the bias error are recorded, and from `sim.estimation_window_start_s` on they are
//! summed into the window statistics: RMS error, mean 3σ, mean NEES `δθᵀ P_θθ⁻¹ δθ`, RMS bias
//! error. With `sensing: Estimated` the controllers use `q̂` carried forward to the control
//! instant with `ω̂ = u − b̂`, and `ω̂` itself; positions and velocities stay true.
//!
//! **Thrust allocation** (DESIGN.md §4, [`crate::allocation`]): at each control tick the
//! force demand m·U (LVLH, eq 36, m the current mass) goes into body axes through the attitude
//! the controllers use (the estimate with `sensing: Estimated`), and with it the torque demand
//! — the attitude law's torque when `control.attitude_actuator` is `Thrusters`, zero when
//! wheels deliver it. The satellite's allocator turns that into thrusts within the limits,
//! held for the control period. The truth then gets the thrusters' force `B_F f` through the
//! *true* attitude, divided by the mass, and their torque `B_τ f` about the centre of mass
//! (plus the wheels' torque). Propellant: `Σ f · hold / (I_sp g0)` per period, taken off the
//! mass at the period's end (the mass is held over the period; the inertia is not changed).
//!
//! **Order within a tick.** Filter epoch (at gyro ticks) → guide → control → allocate →
//! actuate (at control ticks), record (at output ticks), then integrate to the next tick. A
//! sample at time t therefore shows the state at t, the command computed from it, and the
//! filter's last epoch at or before t.
//!
//! **Metrics** (per satellite, evaluated at every control tick and the last tick):
//! * pointing error: angle between the true boresight `A(q_bh)ᵀ e_z` and the unit line of sight
//!   from the true position to the target \[arcsec\];
//! * position error: `|r − X_d(t)|` against guidance's desired position \[m\];
//! * Δv: `Σ |a| · (hold time)` of the delivered thrust acceleration [m/s];
//! * settle time: the first evaluation after which every later one is within
//!   `settle_pointing_arcsec` (if attitude control is on) and `settle_position_m` (if position
//!   control is on); `None` if the last one is not, or if both loops are off.
//!
//! **Determinism.** No clocks, no threads, no hashing: a scenario and a seed give bit-for-bit the
//! same record. Each satellite's gyro, star trackers and drawn initial errors have their own
//! stream derived from `sim.seed` ([`crate::rng::derive_seed`]); the ideal chain draws none.
//!
//! **Limits.** One circular chief orbit, continuous thrust and ideal wheels (torque up to
//! `max_torque_nm`, no momentum limit), no disturbances, ideal position and velocity knowledge,
//! no propellant budget (the mass only decreases). A formation is three or more satellites, or a lone one
//! ([`planner::plan_any`]).

use crate::allocation::{
    self, AllocationStats, AllocationWeights, Allocator, AllocatorError, AttitudeActuator, G0_M_S2,
    Thruster,
};
use crate::attitude::{Quat, angle_between};
use crate::chain::{
    ActuatorInput, Actuators, Allocation, Demand, IdealEstimator, IdealSensors, NavState, Stage,
    Tick,
};
use crate::control::{self, AttitudeLaw};
use crate::dynamics::{self, Actuation, Inertia, RelativeOrbit, SatState};
use crate::estimator::{self, Mekf, MekfConfig};
use crate::guidance::{Desired, SatGuidance};
use crate::orbit::CircularOrbit;
use crate::planner::{self, Plan, PlanError, SatelliteSpec};
use crate::rng::{Rng, derive_seed};
use crate::sensors::{Gyro, GyroConfig, StarTracker, StarTrackerConfig};
use nalgebra::{Matrix2, Matrix6, Vector3};

/// Arcseconds per radian.
pub const ARCSEC_PER_RAD: f64 = 180.0 * 3600.0 / std::f64::consts::PI;

/// Earth's equatorial radius \[m\] (WGS-84), below which an orbit radius draws a warning.
pub const EARTH_RADIUS_M: f64 = 6_378_137.0;

/// Most samples a run may record per satellite.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// Most ticks a run may take.
pub const MAX_TICKS: u64 = 4_000_000_000;

/// Relative slack when checking that an interval is a whole number of steps.
const MULTIPLE_TOLERANCE: f64 = 1e-9;

/// Scheduler settings (mission field `sim`).
#[derive(Clone, Debug, PartialEq)]
pub struct SimSettings {
    /// Simulated time \[s\], ≥ 0. Default 9000.
    pub duration_s: f64,
    /// Integration step \[s\], > 0. Default 0.5.
    pub dt_s: f64,
    /// Control period \[s\], a whole multiple of `dt_s`. Default 0.5.
    pub control_dt_s: f64,
    /// Sampling interval of the recorded time series \[s\], a whole multiple of `dt_s`. Default 10.
    pub output_interval_s: f64,
    /// Seed from which every random source derives its own. Default 1.
    pub seed: u64,
    /// Pointing band for the settle time \[arcsec\], > 0. Default 1.
    pub settle_pointing_arcsec: f64,
    /// Position band for the settle time \[m\], > 0. Default 0.001.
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

/// Controller settings (mission field `control`).
#[derive(Clone, Debug, PartialEq)]
pub struct ControlSettings {
    /// Position control on (eq 36). Off: the satellite drifts freely under eq 1–3. Default on.
    pub position: bool,
    /// Attitude control on (eq 38). Off: no torque. Default on.
    pub attitude: bool,
    /// Attitude feed-forward of the desired rate and acceleration. Default on.
    pub feedforward: bool,
    /// Rate gain k1 [1/s], > 0. Default 0.1.
    pub k1: f64,
    /// Position gain k2 [1/s²], > 0. Default 0.0025.
    pub k2: f64,
    /// Quaternion gains K_q [N·m], each > 0. Default (0.2, 0.2, 0.2).
    pub kq: [f64; 3],
    /// Rate gains K_ω [N·m·s], each > 0. Default (2, 2, 2).
    pub kw: [f64; 3],
    /// Per-axis torque limit [N·m], > 0. Default 0.1.
    pub max_torque_nm: f64,
    /// What delivers the attitude torque: reaction wheels (the thrusters are asked for none)
    /// or the thrusters. Default wheels.
    pub attitude_actuator: AttitudeActuator,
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
        }
    }
}

/// Which attitude and rate the attitude law and the force demand use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Sensing {
    /// The true attitude and rate.
    #[default]
    Ideal,
    /// The filter's q̂ and ω̂ = u − b̂ (needs [`SensorSettings`]).
    Estimated,
}

/// How the filter's initial error is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InitialErrors {
    /// The given attitude error; the bias estimate starts at zero, so its error is the gyro's
    /// initial bias.
    #[default]
    Given,
    /// Both drawn from the filter's initial covariance (for Monte Carlo runs), from the
    /// satellite's own random stream.
    Drawn,
}

/// The filter's start (mission field `estimator`), SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct EstimatorSettings {
    /// Initial attitude error δθ₀ per body axis \[rad\] (true = δq(δθ₀) ⊗ estimate), used
    /// with [`InitialErrors::Given`]. Default 0.1° per axis.
    pub initial_attitude_error_rad: Vector3<f64>,
    /// Initial attitude σ per axis \[rad\], > 0. Default 0.1°.
    pub initial_attitude_sigma_rad: Vector3<f64>,
    /// Initial bias σ per axis \[rad/s\], > 0. Default 0.2°/h.
    pub initial_bias_sigma_rad_s: Vector3<f64>,
    /// Given or drawn initial errors. Default given.
    pub initial_errors: InitialErrors,
    /// Innovation χ² gate, > 0. Default [`estimator::DEFAULT_GATE_CHI2`].
    pub gate_chi2: f64,
}

impl Default for EstimatorSettings {
    fn default() -> Self {
        let deg = 1f64.to_radians();
        EstimatorSettings {
            initial_attitude_error_rad: Vector3::repeat(0.1 * deg),
            initial_attitude_sigma_rad: Vector3::repeat(0.1 * deg),
            initial_bias_sigma_rad_s: Vector3::repeat(0.2 * deg / 3600.0),
            initial_errors: InitialErrors::Given,
            gate_chi2: estimator::DEFAULT_GATE_CHI2,
        }
    }
}

/// The attitude sensors every satellite carries and its filter (mission fields `sensors` and
/// `estimator`). Each satellite has its own random streams.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorSettings {
    /// The gyro.
    pub gyro: GyroConfig,
    /// The star trackers, any number.
    pub star_trackers: Vec<StarTrackerConfig>,
    /// The filter.
    pub estimator: EstimatorSettings,
}

impl SensorSettings {
    /// The sensors of seed 2 (§7 of the paper): gyro every 0.5 s with σ_v = 0.006″/s^½ and
    /// σ_u = 0.000023″/s^{3/2}, initial bias 0.1°/h per axis; two star trackers on (1, 0, 0) and
    /// (0, 1, 1)/√2 every 30 s with σ = 5.33″; initial error 0.1° per axis.
    pub fn seed2() -> SensorSettings {
        let arcsec = 1.0 / ARCSEC_PER_RAD;
        let tracker = |y: Vector3<f64>| StarTrackerConfig {
            reference_n: y,
            sigma_rad: 5.33 * arcsec,
            interval_s: 30.0,
            outages_s: Vec::new(),
        };
        SensorSettings {
            gyro: GyroConfig {
                dt_s: 0.5,
                arw_rad_per_sqrt_s: 0.006 * arcsec,
                rrw_rad_per_s_sqrt_s: 0.000023 * arcsec,
                initial_bias_rad_s: Vector3::repeat(0.1f64.to_radians() / 3600.0),
            },
            star_trackers: vec![
                tracker(Vector3::x()),
                tracker(Vector3::new(0.0, 1.0, 1.0) / 2f64.sqrt()),
            ],
            estimator: EstimatorSettings::default(),
        }
    }
}

/// One satellite's physical set-up and initial state.
#[derive(Clone, Debug, PartialEq)]
pub struct SatelliteSetup {
    /// Unique name.
    pub name: String,
    /// Initial position, LVLH \[m\].
    pub r_h_m: Vector3<f64>,
    /// Initial velocity relative to the chief, LVLH [m/s].
    pub v_h_m_s: Vector3<f64>,
    /// Initial attitude, LVLH → body.
    pub q_bh: Quat,
    /// Initial body rate relative to LVLH, body axes [rad/s].
    pub omega_bh_b: Vector3<f64>,
    /// Mass \[kg\], > 0. Default 100.
    pub mass_kg: f64,
    /// Principal moments of inertia (J1, J2, J3) [kg·m²], each > 0, obeying the triangle
    /// inequality. Default (10, 12, 8).
    pub inertia_kg_m2: [f64; 3],
    /// Body-fixed thrusters. Default [`allocation::default_layout`].
    pub thrusters: Vec<Thruster>,
    /// Specific impulse of the thrusters \[s\], > 0. Default [`allocation::DEFAULT_ISP_S`].
    pub isp_s: f64,
}

/// The default mass \[kg\].
pub const DEFAULT_MASS_KG: f64 = 100.0;
/// The default principal moments [kg·m²].
pub const DEFAULT_INERTIA_KG_M2: [f64; 3] = [10.0, 12.0, 8.0];
/// The default manoeuvre duration \[s\].
pub const DEFAULT_MANEUVER_S: f64 = 1800.0;

/// Everything a run needs, in SI units, before validation.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioSpec {
    /// Mission name, for reports.
    pub name: String,
    /// Chief orbit radius \[m\].
    pub orbit_radius_m: f64,
    /// Inclination \[rad\].
    pub inclination_rad: f64,
    /// Right ascension of the ascending node \[rad\].
    pub raan_rad: f64,
    /// Argument of latitude at t = 0 \[rad\].
    pub arg_latitude_rad: f64,
    /// Target, LVLH \[m\].
    pub target_h_m: Vector3<f64>,
    /// The formation, at least three.
    pub satellites: Vec<SatelliteSetup>,
    /// Duration of the virtual-structure manoeuvre \[s\], ≥ 0.
    pub maneuver_s: f64,
    /// Scheduler settings.
    pub sim: SimSettings,
    /// Controller settings.
    pub control: ControlSettings,
    /// What the controllers use: truth or the estimate.
    pub sensing: Sensing,
    /// Attitude sensors and filter, if any. With them the filter runs whatever `sensing` is.
    pub sensors: Option<SensorSettings>,
    /// The weights of the thrust-allocation objective.
    pub allocation: AllocationWeights,
}

/// Why a scenario cannot run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// A field has an unusable value. `field` is the mission-file path, e.g. `sim.dt_s` or
    /// `satellites[1].inertia_kg_m2`.
    #[error("{field}: {message}")]
    Field {
        /// Mission-file path of the field.
        field: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The formation geometry cannot be planned.
    #[error("degenerate geometry ({case}): {0}", case = .0.case())]
    Geometry(PlanError),
}

fn field_error(field: impl Into<String>, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Field {
        field: field.into(),
        message: message.into(),
    }
}

fn positive(field: &str, v: f64, unit: &str) -> Result<f64, ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(field_error(
            field,
            format!("expected a finite number greater than zero [{unit}], got {v}"),
        ))
    }
}

fn non_negative(field: &str, v: f64, unit: &str) -> Result<f64, ScenarioError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(field_error(
            field,
            format!("expected a finite number of at least zero [{unit}], got {v}"),
        ))
    }
}

fn finite_vec(field: &str, v: &Vector3<f64>) -> Result<(), ScenarioError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(field_error(
            field,
            format!(
                "expected three finite numbers, got ({}, {}, {})",
                v.x, v.y, v.z
            ),
        ))
    }
}

/// `value / dt` as a whole number of ticks, or an error naming `field`.
fn whole_ticks(field: &str, value: f64, dt: f64) -> Result<u64, ScenarioError> {
    let ratio = value / dt;
    let k = ratio.round();
    if (ratio - k).abs() > MULTIPLE_TOLERANCE * ratio.max(1.0) {
        return Err(field_error(
            field,
            format!(
                "{value} s is not a whole number of steps of sim.dt_s = {dt} s (it is {ratio} steps)"
            ),
        ));
    }
    if k > MAX_TICKS as f64 {
        return Err(field_error(
            field,
            format!("{value} s is {k} steps of {dt} s; at most {MAX_TICKS} are allowed"),
        ));
    }
    Ok(k as u64)
}

/// Spectral radius of the sampled loop `ë = −k1 ė − k2 e` under a zero-order hold of `t` seconds
/// (double-integrator plant, the linearisation of both control laws).
pub fn sampled_loop_radius(k1: f64, k2: f64, t: f64) -> f64 {
    let m = Matrix2::new(
        1.0 - k2 * t * t / 2.0,
        t - k1 * t * t / 2.0,
        -k2 * t,
        1.0 - k1 * t,
    );
    // Eigenvalues of a 2×2 real matrix from its trace and determinant.
    let (tr, det) = (m.trace(), m.determinant());
    let disc = tr * tr / 4.0 - det;
    if disc >= 0.0 {
        let s = disc.sqrt();
        (tr / 2.0 + s).abs().max((tr / 2.0 - s).abs())
    } else {
        det.abs().sqrt()
    }
}

impl ScenarioSpec {
    /// The worked example of patent KR 10-0865904 (¶109): a 7200 km circular orbit, satellites
    /// A = 50(√3, 0, −1), B = 50(−√3, 0, −1), C = (0, 0, 100) m starting at rest with the LVLH
    /// attitude, target T = 100(1, −1, 1) m, and every other setting at its default (the
    /// `missions/kr0865904.ron` file).
    pub fn patent_example() -> ScenarioSpec {
        let r3 = 3f64.sqrt();
        let sat = |name: &str, r: [f64; 3]| SatelliteSetup {
            name: name.into(),
            r_h_m: Vector3::from(r),
            v_h_m_s: Vector3::zeros(),
            q_bh: Quat::IDENTITY,
            omega_bh_b: Vector3::zeros(),
            mass_kg: DEFAULT_MASS_KG,
            inertia_kg_m2: DEFAULT_INERTIA_KG_M2,
            thrusters: allocation::default_layout(),
            isp_s: allocation::DEFAULT_ISP_S,
        };
        ScenarioSpec {
            name: "KR 10-0865904 worked example".into(),
            orbit_radius_m: 7.2e6,
            inclination_rad: 0.0,
            raan_rad: 0.0,
            arg_latitude_rad: 0.0,
            target_h_m: Vector3::new(100.0, -100.0, 100.0),
            satellites: vec![
                sat("A", [50.0 * r3, 0.0, -50.0]),
                sat("B", [-50.0 * r3, 0.0, -50.0]),
                sat("C", [0.0, 0.0, 100.0]),
            ],
            maneuver_s: DEFAULT_MANEUVER_S,
            sim: SimSettings::default(),
            control: ControlSettings::default(),
            sensing: Sensing::Ideal,
            sensors: None,
            allocation: AllocationWeights::default(),
        }
    }

    /// The simulation of seed 2 (§7 of the paper, the `missions/seed2_attitude_determination.ron`
    /// file): one satellite at the chief turning at ω = (0, 0, 0.00106) rad/s relative to
    /// inertial space, torque-free (both control loops off, no manoeuvre), 9000 s, with
    /// [`SensorSettings::seed2`] and estimated sensing. Its boresight (+z) looks along the orbit
    /// normal at a target 1 km away.
    pub fn seed2_example() -> ScenarioSpec {
        let mut spec = ScenarioSpec::patent_example();
        let n = CircularOrbit::new(spec.orbit_radius_m, 0.0, 0.0, 0.0)
            .map(|o| o.mean_motion_rad_s())
            .unwrap_or_default();
        spec.name = "Seed 2: gyro and two star trackers, MEKF".into();
        spec.target_h_m = Vector3::new(0.0, 0.0, 1000.0);
        spec.satellites = vec![SatelliteSetup {
            name: "SC".into(),
            r_h_m: Vector3::zeros(),
            v_h_m_s: Vector3::zeros(),
            q_bh: Quat::IDENTITY,
            omega_bh_b: Vector3::new(0.0, 0.0, 0.00106 - n),
            mass_kg: DEFAULT_MASS_KG,
            inertia_kg_m2: DEFAULT_INERTIA_KG_M2,
            thrusters: allocation::default_layout(),
            isp_s: allocation::DEFAULT_ISP_S,
        }];
        spec.maneuver_s = 0.0;
        spec.control.position = false;
        spec.control.attitude = false;
        spec.sensing = Sensing::Estimated;
        spec.sensors = Some(SensorSettings::seed2());
        spec
    }

    /// Checks every field without planning the geometry: the first unusable field is an error
    /// naming its mission path.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        self.checked().map(drop)
    }

    /// The validated orbit and the run's tick counts.
    fn checked(&self) -> Result<Checked, ScenarioError> {
        let spec = self;
        let orbit = CircularOrbit::new(
            spec.orbit_radius_m,
            spec.inclination_rad,
            spec.raan_rad,
            spec.arg_latitude_rad,
        )
        .map_err(|e| match e {
            crate::orbit::OrbitError::Radius(v) => field_error(
                "orbit.radius_m",
                format!("expected a finite number greater than zero [m], got {v}"),
            ),
            crate::orbit::OrbitError::Angle { field, value } => field_error(
                format!("orbit.{field}"),
                format!("expected a finite angle, got {value}"),
            ),
        })?;
        finite_vec("target.position_m", &spec.target_h_m)?;
        non_negative("maneuver_s", spec.maneuver_s, "s")?;

        let sim = &spec.sim;
        let dt = positive("sim.dt_s", sim.dt_s, "s")?;
        non_negative("sim.duration_s", sim.duration_s, "s")?;
        positive("sim.control_dt_s", sim.control_dt_s, "s")?;
        positive("sim.output_interval_s", sim.output_interval_s, "s")?;
        positive(
            "sim.settle_pointing_arcsec",
            sim.settle_pointing_arcsec,
            "arcsec",
        )?;
        positive("sim.settle_position_m", sim.settle_position_m, "m")?;
        let total_ticks = whole_ticks("sim.duration_s", sim.duration_s, dt)?;
        let control_ticks = whole_steps("sim.control_dt_s", sim.control_dt_s, dt)?;
        let output_ticks = whole_steps("sim.output_interval_s", sim.output_interval_s, dt)?;
        let samples = total_ticks / output_ticks + 1;
        if samples > MAX_SAMPLES {
            return Err(field_error(
                "sim.output_interval_s",
                format!(
                    "{} s over {} s records {samples} samples per satellite; at most {MAX_SAMPLES} are allowed",
                    sim.output_interval_s, sim.duration_s
                ),
            ));
        }

        let c = &spec.control;
        positive("control.k1", c.k1, "1/s")?;
        positive("control.k2", c.k2, "1/s²")?;
        positive_each("control.kq", &c.kq, "N·m")?;
        positive_each("control.kw", &c.kw, "N·m·s")?;
        positive("control.max_torque_nm", c.max_torque_nm, "N·m")?;

        for (i, s) in spec.satellites.iter().enumerate() {
            let field = |name: &str| format!("satellites[{i}].{name}");
            finite_vec(&field("velocity_m_s"), &s.v_h_m_s)?;
            finite_vec(&field("angular_velocity_rad_s"), &s.omega_bh_b)?;
            positive(&field("mass_kg"), s.mass_kg, "kg")?;
            positive_each(&field("inertia_kg_m2"), &s.inertia_kg_m2, "kg·m²")?;
            let [j1, j2, j3] = s.inertia_kg_m2;
            let slack = 1e-12 * (j1 + j2 + j3);
            if j1 > j2 + j3 + slack || j2 > j3 + j1 + slack || j3 > j1 + j2 + slack {
                return Err(field_error(
                    field("inertia_kg_m2"),
                    format!(
                        "({j1}, {j2}, {j3}) kg·m² is not a rigid body: each principal moment must be at most the sum of the other two"
                    ),
                ));
            }
            positive(&field("isp_s"), s.isp_s, "s")?;
            allocation::validate_thrusters(&s.thrusters).map_err(|e| match e {
                AllocatorError::Thruster {
                    index,
                    field: f,
                    message,
                } => field_error(field(&format!("thrusters[{index}].{f}")), message),
                other => field_error(field("thrusters"), other.to_string()),
            })?;
            if s.thrusters.iter().all(|t| t.max_thrust_n > 0.0)
                && let Some(d) = allocation::unreachable_force_direction(&s.thrusters)
            {
                return Err(field_error(
                    field("thrusters"),
                    format!(
                        "the thrusters cannot push along ({:.4}, {:.4}, {:.4}) (body axes) at all: a layout must produce force in every direction",
                        d.x, d.y, d.z
                    ),
                ));
            }
        }
        allocation::validate_weights(&spec.allocation).map_err(|e| match e {
            AllocatorError::Weight { field, message } => {
                field_error(format!("allocation.{field}"), message)
            }
            other => field_error("allocation", other.to_string()),
        })?;

        if spec.satellites.is_empty() {
            return Err(field_error(
                "satellites",
                "expected at least one satellite, got none",
            ));
        }
        non_negative(
            "sim.estimation_window_start_s",
            sim.estimation_window_start_s,
            "s",
        )?;
        let (gyro_ticks, tracker_ticks) = match &spec.sensors {
            None => {
                if spec.sensing == Sensing::Estimated {
                    return Err(field_error(
                        "sensing",
                        "Estimated needs a `sensors` section (a gyro and star trackers) to estimate from",
                    ));
                }
                (0, Vec::new())
            }
            Some(sensors) => checked_sensors(sensors, dt)?,
        };

        Ok(Checked {
            orbit,
            total_ticks,
            control_ticks,
            output_ticks,
            gyro_ticks,
            tracker_ticks,
        })
    }
}

/// What validation found: the orbit and every interval as a whole number of ticks.
struct Checked {
    orbit: CircularOrbit,
    total_ticks: u64,
    control_ticks: u64,
    output_ticks: u64,
    gyro_ticks: u64,
    tracker_ticks: Vec<u64>,
}

/// Every component positive, an error naming `field[i]` otherwise.
fn positive_each(field: &str, values: &[f64], unit: &str) -> Result<(), ScenarioError> {
    for (i, c) in values.iter().enumerate() {
        positive(&format!("{field}[{i}]"), *c, unit)?;
    }
    Ok(())
}

/// `value / dt` as a whole number of at least one tick, or an error naming `field`.
fn whole_steps(field: &str, value: f64, dt: f64) -> Result<u64, ScenarioError> {
    match whole_ticks(field, value, dt)? {
        0 => Err(field_error(
            field,
            format!("must be at least one step of sim.dt_s = {dt} s"),
        )),
        k => Ok(k),
    }
}

/// Validates the sensors: the gyro interval in ticks of `dt` and each tracker's interval in
/// ticks of `dt` (a whole number of gyro intervals, so every reading meets a filter epoch).
fn checked_sensors(sensors: &SensorSettings, dt: f64) -> Result<(u64, Vec<u64>), ScenarioError> {
    let g = &sensors.gyro;
    let gyro_dt = positive("sensors.gyro.dt_s", g.dt_s, "s")?;
    let gyro_ticks = whole_steps("sensors.gyro.dt_s", gyro_dt, dt)?;
    non_negative(
        "sensors.gyro.arw_arcsec_per_sqrt_s",
        g.arw_rad_per_sqrt_s,
        "arcsec/s^½",
    )?;
    non_negative(
        "sensors.gyro.rrw_arcsec_per_s_sqrt_s",
        g.rrw_rad_per_s_sqrt_s,
        "arcsec/s^3/2",
    )?;
    finite_vec("sensors.gyro.initial_bias_deg_per_h", &g.initial_bias_rad_s)?;
    let mut tracker_ticks = Vec::with_capacity(sensors.star_trackers.len());
    for (j, t) in sensors.star_trackers.iter().enumerate() {
        let field = |name: &str| format!("sensors.star_trackers[{j}].{name}");
        finite_vec(&field("reference_direction"), &t.reference_n)?;
        let norm = t.reference_n.norm();
        if (norm - 1.0).abs() > 1e-9 {
            return Err(field_error(
                field("reference_direction"),
                format!("expected a unit vector, got one of length {norm}"),
            ));
        }
        positive(&field("noise_arcsec"), t.sigma_rad, "arcsec")?;
        let interval = positive(&field("interval_s"), t.interval_s, "s")?;
        let k = whole_ticks(&field("interval_s"), interval, gyro_dt)
            .map_err(|_| {
                field_error(
                    field("interval_s"),
                    format!(
                        "{interval} s is not a whole number of gyro samples (sensors.gyro.dt_s = {gyro_dt} s)"
                    ),
                )
            })?
            .max(1);
        tracker_ticks.push(k * gyro_ticks);
        for (w, &(a, b)) in t.outages_s.iter().enumerate() {
            let f = format!("{}[{w}]", field("outages_s"));
            if !(a.is_finite() && b.is_finite() && a >= 0.0 && a < b) {
                return Err(field_error(
                    f,
                    format!("expected (start, end) with 0 ≤ start < end [s], got ({a}, {b})"),
                ));
            }
        }
    }
    let e = &sensors.estimator;
    finite_vec(
        "estimator.initial_attitude_error_deg",
        &e.initial_attitude_error_rad,
    )?;
    positive_each(
        "estimator.initial_attitude_sigma_deg",
        e.initial_attitude_sigma_rad.as_slice(),
        "deg",
    )?;
    positive_each(
        "estimator.initial_bias_sigma_deg_per_h",
        e.initial_bias_sigma_rad_s.as_slice(),
        "deg/h",
    )?;
    positive("estimator.gate_chi2", e.gate_chi2, "")?;
    Ok((gyro_ticks, tracker_ticks))
}

/// A validated, planned scenario, ready to run.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    spec: ScenarioSpec,
    orbit: CircularOrbit,
    plan: Plan,
    total_ticks: u64,
    control_ticks: u64,
    output_ticks: u64,
    gyro_ticks: u64,
    tracker_ticks: Vec<u64>,
    warnings: Vec<String>,
}

impl Scenario {
    /// Validates `spec`, plans the formation and collects warnings (eq 40 and the sampled
    /// loops). An unusable field or a degenerate formation is an error.
    pub fn new(spec: ScenarioSpec) -> Result<Scenario, ScenarioError> {
        let Checked {
            orbit,
            total_ticks,
            control_ticks,
            output_ticks,
            gyro_ticks,
            tracker_ticks,
        } = spec.checked()?;
        let specs: Vec<SatelliteSpec> = spec
            .satellites
            .iter()
            .map(|s| SatelliteSpec {
                name: s.name.clone(),
                r_h_m: s.r_h_m,
                q_bh: s.q_bh,
            })
            .collect();
        let plan = planner::plan_any(&specs, &spec.target_h_m).map_err(ScenarioError::Geometry)?;

        let warnings = Self::warnings_for(&spec, &orbit);
        Ok(Scenario {
            spec,
            orbit,
            plan,
            total_ticks,
            control_ticks,
            output_ticks,
            gyro_ticks,
            tracker_ticks,
            warnings,
        })
    }

    fn warnings_for(spec: &ScenarioSpec, orbit: &CircularOrbit) -> Vec<String> {
        let mut w = Vec::new();
        let c = &spec.control;
        let t = spec.sim.control_dt_s;
        if c.attitude {
            for s in &spec.satellites {
                if !control::eq40_holds(&s.inertia_kg_m2, &c.kq) {
                    w.push(format!(
                        "satellite \"{}\": eq 40 does not hold: (J2−J3)/kq1 + (J3−J1)/kq2 + (J1−J2)/kq3 = {:.6e} s², not 0, so eq 41 is not a Lyapunov function for these gains (equal kq gains satisfy eq 40)",
                        s.name,
                        control::eq40_residual(&s.inertia_kg_m2, &c.kq)
                    ));
                }
                for axis in 0..3 {
                    let j = s.inertia_kg_m2[axis];
                    let rho = sampled_loop_radius(c.kw[axis] / j, c.kq[axis] / (2.0 * j), t);
                    if rho >= 1.0 {
                        w.push(format!(
                            "satellite \"{}\": the attitude loop about body axis {} is unstable when sampled every control_dt_s = {t} s (spectral radius {rho:.4}); lower kw/kq or control_dt_s",
                            s.name,
                            axis + 1
                        ));
                    }
                }
            }
        }
        if c.position {
            let rho = sampled_loop_radius(c.k1, c.k2, t);
            if rho >= 1.0 {
                w.push(format!(
                    "the position loop is unstable when sampled every control_dt_s = {t} s (spectral radius {rho:.4}); lower k1/k2 or control_dt_s"
                ));
            }
        }
        if spec.maneuver_s > spec.sim.duration_s {
            w.push(format!(
                "the run ({} s) ends before the manoeuvre (maneuver_s = {} s) does",
                spec.sim.duration_s, spec.maneuver_s
            ));
        }
        if let Some(sensors) = &spec.sensors {
            if sensors.star_trackers.is_empty() {
                w.push(
                    "no star trackers: the attitude estimate is the gyro's integral and drifts without bound"
                        .to_string(),
                );
            }
            if spec.sim.estimation_window_start_s > spec.sim.duration_s {
                w.push(format!(
                    "sim.estimation_window_start_s = {} s is after the end of the run ({} s): there are no estimation statistics",
                    spec.sim.estimation_window_start_s, spec.sim.duration_s
                ));
            }
        }
        w.extend(allocation::conditioning_warning(&spec.allocation));
        for s in &spec.satellites {
            let failed: Vec<String> = (0..s.thrusters.len())
                .filter(|&j| s.thrusters[j].max_thrust_n == 0.0)
                .map(|j| j.to_string())
                .collect();
            if failed.is_empty() {
                continue;
            }
            if let Some(d) = allocation::unreachable_force_direction(&s.thrusters) {
                w.push(format!(
                    "satellite \"{}\": with thruster(s) {} failed it cannot push along ({:.4}, {:.4}, {:.4}) (body axes): demands with a component along it saturate",
                    s.name,
                    failed.join(", "),
                    d.x,
                    d.y,
                    d.z
                ));
            }
        }
        if orbit.radius_m() < EARTH_RADIUS_M {
            w.push(format!(
                "orbit.radius_m = {} m is below the Earth's equatorial radius ({EARTH_RADIUS_M} m)",
                orbit.radius_m()
            ));
        }
        w
    }

    /// The validated specification.
    pub fn spec(&self) -> &ScenarioSpec {
        &self.spec
    }

    /// The chief orbit.
    pub fn orbit(&self) -> &CircularOrbit {
        &self.orbit
    }

    /// The planner's result for the initial placement.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Warnings found at validation (eq 40, sampled-loop stability, …), in plain words.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Number of integration steps of the run.
    pub fn total_ticks(&self) -> u64 {
        self.total_ticks
    }

    /// Samples recorded per satellite.
    pub fn samples_per_satellite(&self) -> usize {
        (self.total_ticks / self.output_ticks + 1) as usize
    }
}

/// One recorded sample of one satellite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time \[s\].
    pub t_s: f64,
    /// True position, LVLH \[m\].
    pub r_h_m: Vector3<f64>,
    /// True velocity, LVLH [m/s].
    pub v_h_m_s: Vector3<f64>,
    /// True attitude, LVLH → body, `q4 ≥ 0` (compare with the planner's `q_cmd`).
    pub q_bh: Quat,
    /// True body rate relative to inertial, body axes [rad/s].
    pub omega_bn_b: Vector3<f64>,
    /// Angle between the true boresight and the line of sight to the target \[arcsec\].
    pub pointing_error_arcsec: f64,
    /// Distance from guidance's desired position \[m\].
    pub position_error_m: f64,
    /// Force demand m·U, LVLH \[N\].
    pub force_cmd_h_n: Vector3<f64>,
    /// Applied torque (wheels and thrusters), body axes [N·m].
    pub torque_b_nm: Vector3<f64>,
    /// The force demand the allocator received, body axes (through the estimated attitude
    /// when estimation is on) \[N\].
    pub force_cmd_b_n: Vector3<f64>,
    /// The torque demand the allocator received, body axes [N·m]: zero with wheels.
    pub torque_cmd_b_nm: Vector3<f64>,
    /// Attitude estimation error δθ (true = δq(δθ) ⊗ estimate), body axes \[rad\]; zero
    /// without sensors.
    pub est_err_b_rad: Vector3<f64>,
    /// The filter's 1σ attitude uncertainty per body axis \[rad\]; zero without sensors.
    pub sigma_b_rad: Vector3<f64>,
    /// Gyro bias estimation error `b − b̂`, body axes \[rad/s\]; zero without sensors.
    pub bias_err_b_rad_s: Vector3<f64>,
    /// Guidance's commanded attitude, LVLH → body, `q4 ≥ 0` (in a regulation run it repeats the
    /// inertial hold attitude, see [`crate::guidance::Desired::regulation`]).
    pub q_cmd_bh: Quat,
    /// The eq 41 function `Σ J_i ω_e,i²/(2k_qi) + |q_e,v|² + (q_e4 − 1)²` of the true state
    /// against guidance (`q_e` of eq 39, `ω_e = ω − A(q_e) ω_d`); dimensionless. Eq 42 makes
    /// it non-increasing only for regulation with eq 40 and unsaturated torque.
    pub lyapunov: f64,
    /// Δv spent from t = 0 to this instant [m/s] (the summary's `delta_v_m_s` at the end).
    pub delta_v_m_s: f64,
    /// Propellant burned from t = 0 to this instant \[kg\].
    pub propellant_kg: f64,
}

/// Estimation statistics of one satellite over the window from
/// `sim.estimation_window_start_s` to the end, taken at every filter epoch (gyro sample, after
/// the star-tracker updates of that instant).
#[derive(Clone, Debug, PartialEq)]
pub struct EstimationStats {
    /// Filter epochs in the window.
    pub epochs: u64,
    /// RMS attitude estimation error per body axis \[rad\].
    pub rms_attitude_error_rad: Vector3<f64>,
    /// Mean 3σ per body axis \[rad\].
    pub mean_3sigma_rad: Vector3<f64>,
    /// Mean NEES of the attitude block (≈ 3 for a consistent filter).
    pub nees_mean: f64,
    /// RMS gyro-bias estimation error per body axis \[rad/s\].
    pub rms_bias_error_rad_s: Vector3<f64>,
}

/// The estimator's figures for one satellite.
#[derive(Clone, Debug, PartialEq)]
pub struct EstimationSummary {
    /// Statistics over the window; `None` if the window holds no filter epoch.
    pub window: Option<EstimationStats>,
    /// Star-tracker readings applied.
    pub accepted_measurements: u64,
    /// Star-tracker readings rejected by the innovation gate.
    pub rejected_measurements: u64,
}

/// End-of-run figures for one satellite.
#[derive(Clone, Debug, PartialEq)]
pub struct SatelliteSummary {
    /// Name.
    pub name: String,
    /// Pointing error at the last tick \[arcsec\].
    pub final_pointing_error_arcsec: f64,
    /// Position error at the last tick \[m\].
    pub final_position_error_m: f64,
    /// Δv spent [m/s].
    pub delta_v_m_s: f64,
    /// Settle time \[s\], see the module docs; `None` if it never settled.
    pub settle_time_s: Option<f64>,
    /// Time during which the torque was saturated \[s\].
    pub torque_saturated_s: f64,
    /// True attitude at the last tick, LVLH → body, `q4 ≥ 0`.
    pub final_q_bh: Quat,
    /// The estimator's figures, if the satellite carries sensors.
    pub estimation: Option<EstimationSummary>,
    /// The thrust allocator's counters.
    pub allocation: AllocationStats,
    /// Propellant used \[kg\].
    pub propellant_kg: f64,
}

/// Why a run stopped early.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The state stopped being finite.
    #[error(
        "satellite \"{satellite}\" diverged at t = {t_s} s (its state is no longer finite); check the gains against control_dt_s and the initial rates"
    )]
    Diverged {
        /// The satellite.
        satellite: String,
        /// When.
        t_s: f64,
    },
}

/// The record of a finished run.
#[derive(Clone, Debug, PartialEq)]
pub struct SimRecord {
    /// One series per satellite, in mission order, one sample every `output_interval_s`.
    pub series: Vec<Vec<Sample>>,
    /// The held thrust of every thruster at each sample, per satellite.
    pub thrusts: Vec<ThrustSeries>,
    /// One summary per satellite, in mission order.
    pub summaries: Vec<SatelliteSummary>,
}

impl SimRecord {
    /// The time of the last recorded sample \[s\]: how far a (possibly cut short) run got.
    pub fn last_sample_s(&self) -> f64 {
        self.series
            .iter()
            .filter_map(|s| s.last())
            .map(|s| s.t_s)
            .fold(0.0, f64::max)
    }
}

/// One satellite's thrusts at each sample: `thrusters` values per sample, in layout order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ThrustSeries {
    /// Thrusters on the satellite.
    pub thrusters: usize,
    /// Thrusts \[N\], sample after sample.
    pub values_n: Vec<f64>,
}

impl ThrustSeries {
    /// The thrusts at sample `k` \[N\].
    pub fn sample(&self, k: usize) -> &[f64] {
        &self.values_n[k * self.thrusters..(k + 1) * self.thrusters]
    }
}

/// The running chain of one satellite.
#[derive(Clone, Debug)]
struct SatChain {
    state: SatState,
    sensors: IdealSensors,
    estimator: IdealEstimator,
    guidance: SatGuidance,
    allocator: Allocator,
    actuators: Actuators,
    inertia: Inertia,
    mass_kg: f64,
    exhaust_speed_m_s: f64,
    propellant_kg: f64,
    held: Actuation,
    force_cmd_h_n: Vector3<f64>,
    demand: Demand,
    delta_v_m_s: f64,
    /// The current hold period: its start \[s\], the Δv and propellant spent before it, and
    /// their rates during it, so a sample inside it reads the totals at its own instant.
    hold_start_s: f64,
    hold_start_totals: [f64; 2],
    hold_rates: [f64; 2],
    saturated_ticks: u64,
    settled_since: Option<u64>,
    last_pointing_arcsec: f64,
    last_position_m: f64,
    estimation: Option<Box<Estimation>>,
}

/// Sums over the estimation window.
#[derive(Clone, Debug, Default)]
struct WindowSums {
    epochs: u64,
    sq_err: Vector3<f64>,
    sigma3: Vector3<f64>,
    nees: f64,
    sq_bias: Vector3<f64>,
}

/// One satellite's sensors and filter, and the figures of its last epoch.
#[derive(Clone, Debug)]
struct Estimation {
    gyro: Gyro,
    trackers: Vec<StarTracker>,
    filter: Mekf,
    last_u: Vector3<f64>,
    epoch_t_s: f64,
    epoch_q_bn: Quat,
    err: Vector3<f64>,
    sigma: Vector3<f64>,
    bias_err: Vector3<f64>,
    sums: WindowSums,
}

impl Estimation {
    /// The sensors and filter of satellite `index`, whose true initial attitude is `q_bn0`.
    fn new(sensors: &SensorSettings, seed: u64, index: usize, q_bn0: &Quat) -> Estimation {
        let e = &sensors.estimator;
        let g = &sensors.gyro;
        let (dtheta0, dbias0) = match e.initial_errors {
            InitialErrors::Given => (e.initial_attitude_error_rad, g.initial_bias_rad_s),
            InitialErrors::Drawn => {
                let mut rng = Rng::new(derive_seed(seed, index, SOURCE_INITIAL_ERROR));
                (
                    rng.normal3().component_mul(&e.initial_attitude_sigma_rad),
                    rng.normal3().component_mul(&e.initial_bias_sigma_rad_s),
                )
            }
        };
        let mut p0 = Matrix6::zeros();
        for i in 0..3 {
            p0[(i, i)] = e.initial_attitude_sigma_rad[i].powi(2);
            p0[(i + 3, i + 3)] = e.initial_bias_sigma_rad_s[i].powi(2);
        }
        let q0 = estimator::rotation(&dtheta0).conjugate() * *q_bn0;
        Estimation {
            gyro: Gyro::new(g, derive_seed(seed, index, SOURCE_GYRO)),
            trackers: sensors
                .star_trackers
                .iter()
                .enumerate()
                .map(|(j, c)| {
                    StarTracker::new(c, derive_seed(seed, index, SOURCE_TRACKER + j as u64))
                })
                .collect(),
            filter: Mekf::new(
                q0,
                g.initial_bias_rad_s - dbias0,
                p0,
                MekfConfig {
                    arw_rad_per_sqrt_s: g.arw_rad_per_sqrt_s,
                    rrw_rad_per_s_sqrt_s: g.rrw_rad_per_s_sqrt_s,
                    gate_chi2: e.gate_chi2,
                },
            ),
            last_u: Vector3::zeros(),
            epoch_t_s: 0.0,
            epoch_q_bn: *q_bn0,
            err: Vector3::zeros(),
            sigma: Vector3::zeros(),
            bias_err: Vector3::zeros(),
            sums: WindowSums::default(),
        }
    }

    /// One filter epoch at tick `k` (a gyro sample): read the gyro (the true mean rate since
    /// the last epoch, or the true rate at t = 0), propagate from the last epoch, apply the
    /// trackers due now, and take the figures.
    fn epoch(&mut self, sc: &Scenario, k: u64, t_s: f64, truth: &SatState) {
        let dt = t_s - self.epoch_t_s;
        let omega = if k > 0 {
            crate::sensors::mean_rate(&self.epoch_q_bn, &truth.q_bn, dt)
        } else {
            truth.omega_bn_b
        };
        let u = self.gyro.sample(&omega);
        if k > 0 {
            self.filter.propagate(&u, dt);
        }
        self.epoch_q_bn = truth.q_bn;
        for (tracker, &every) in self.trackers.iter_mut().zip(&sc.tracker_ticks) {
            if k.is_multiple_of(every)
                && let Some(m) = tracker.measure(t_s, &truth.q_bn)
            {
                self.filter.update(&m);
            }
        }
        self.last_u = u;
        self.epoch_t_s = t_s;
        self.err = estimator::attitude_error(&truth.q_bn, &self.filter.attitude());
        self.sigma = self.filter.attitude_sigma();
        self.bias_err = self.gyro.bias() - self.filter.bias();
        if t_s >= sc.spec.sim.estimation_window_start_s {
            let w = &mut self.sums;
            w.epochs += 1;
            w.sq_err += self.err.component_mul(&self.err);
            w.sigma3 += self.sigma * 3.0;
            w.nees += self.filter.nees_of_attitude_error(&self.err);
            w.sq_bias += self.bias_err.component_mul(&self.bias_err);
        }
    }

    /// The estimate at `t_s` (at or after the last epoch): q̂ carried forward with ω̂.
    fn nav(&self, truth: &SatState, t_s: f64) -> NavState {
        let omega = self.filter.rate(&self.last_u);
        let dt = t_s - self.epoch_t_s;
        let q = if dt > 0.0 {
            estimator::rotate(&self.filter.attitude(), &omega, dt)
        } else {
            self.filter.attitude()
        };
        NavState {
            r_h_m: truth.r_h_m,
            v_h_m_s: truth.v_h_m_s,
            q_bn: q,
            omega_bn_b: omega,
        }
    }

    fn summary(&self) -> EstimationSummary {
        let w = &self.sums;
        let window = (w.epochs > 0).then(|| {
            let n = w.epochs as f64;
            EstimationStats {
                epochs: w.epochs,
                rms_attitude_error_rad: (w.sq_err / n).map(f64::sqrt),
                mean_3sigma_rad: w.sigma3 / n,
                nees_mean: w.nees / n,
                rms_bias_error_rad_s: (w.sq_bias / n).map(f64::sqrt),
            }
        });
        EstimationSummary {
            window,
            accepted_measurements: self.filter.accepted(),
            rejected_measurements: self.filter.rejected(),
        }
    }
}

/// Random-source numbers within a satellite (see [`derive_seed`]).
const SOURCE_GYRO: u64 = 0;
const SOURCE_INITIAL_ERROR: u64 = 1;
const SOURCE_TRACKER: u64 = 2;

/// A run in progress. Step it ([`Simulation::step`]) or run it to the end
/// ([`Simulation::run`]); it owns its data, so it can move to a worker thread.
#[derive(Clone, Debug)]
pub struct Simulation {
    scenario: Scenario,
    relative: RelativeOrbit,
    attitude_law: AttitudeLaw,
    chains: Vec<SatChain>,
    series: Vec<Vec<Sample>>,
    thrusts: Vec<ThrustSeries>,
    tick: u64,
    finished: bool,
}

impl Simulation {
    /// A run of `scenario` from its initial state.
    pub fn new(scenario: &Scenario) -> Self {
        let spec = &scenario.spec;
        let orbit = &scenario.orbit;
        let n = orbit.mean_motion_rad_s();
        let q_hn0 = orbit.q_hn(0.0);
        let chains = spec
            .satellites
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let state = SatState {
                    r_h_m: s.r_h_m,
                    v_h_m_s: s.v_h_m_s,
                    q_bn: (s.q_bh.normalized() * q_hn0).normalized(),
                    omega_bn_b: s.omega_bh_b + s.q_bh.normalized().transform(&orbit.omega_hn_h()),
                };
                SatChain {
                    state,
                    estimation: spec.sensors.as_ref().map(|sensors| {
                        Box::new(Estimation::new(sensors, spec.sim.seed, i, &state.q_bn))
                    }),
                    sensors: IdealSensors,
                    estimator: IdealEstimator,
                    guidance: SatGuidance::new(
                        &scenario.plan,
                        i,
                        &s.r_h_m,
                        &spec.target_h_m,
                        spec.maneuver_s,
                        n,
                    ),
                    allocator: Allocator::new(&s.thrusters, &spec.allocation)
                        .expect("thrusters and weights are validated with the scenario"),
                    actuators: Actuators,
                    inertia: Inertia::new(s.inertia_kg_m2),
                    mass_kg: s.mass_kg,
                    exhaust_speed_m_s: s.isp_s * G0_M_S2,
                    propellant_kg: 0.0,
                    held: Actuation::default(),
                    force_cmd_h_n: Vector3::zeros(),
                    demand: Demand::default(),
                    delta_v_m_s: 0.0,
                    hold_start_s: 0.0,
                    hold_start_totals: [0.0; 2],
                    hold_rates: [0.0; 2],
                    saturated_ticks: 0,
                    settled_since: None,
                    last_pointing_arcsec: 0.0,
                    last_position_m: 0.0,
                }
            })
            .collect();
        let c = &spec.control;
        Simulation {
            relative: RelativeOrbit::new(orbit.radius_m(), n),
            attitude_law: AttitudeLaw {
                kq: Vector3::from(c.kq),
                kw: Vector3::from(c.kw),
                max_torque_nm: c.max_torque_nm,
                feedforward: c.feedforward,
            },
            series: (0..spec.satellites.len())
                .map(|_| Vec::with_capacity(scenario.samples_per_satellite()))
                .collect(),
            thrusts: spec
                .satellites
                .iter()
                .map(|s| ThrustSeries {
                    thrusters: s.thrusters.len(),
                    values_n: Vec::with_capacity(
                        scenario.samples_per_satellite() * s.thrusters.len(),
                    ),
                })
                .collect(),
            chains,
            tick: 0,
            finished: false,
            scenario: scenario.clone(),
        }
    }

    /// Fraction of the run done, in [0, 1].
    pub fn progress(&self) -> f64 {
        if self.scenario.total_ticks == 0 {
            1.0
        } else {
            self.tick as f64 / self.scenario.total_ticks as f64
        }
    }

    /// Whether the last tick has been processed.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The samples recorded so far, per satellite.
    pub fn series(&self) -> &[Vec<Sample>] {
        &self.series
    }

    /// Process the current tick and advance to the next; does nothing once finished.
    pub fn step(&mut self) -> Result<(), SimError> {
        if self.finished {
            return Ok(());
        }
        let sc = &self.scenario;
        let k = self.tick;
        let dt = sc.spec.sim.dt_s;
        let tick = Tick {
            index: k,
            t_s: k as f64 * dt,
        };
        let last = k == sc.total_ticks;
        let control_tick = k.is_multiple_of(sc.control_ticks);
        let output_tick = k.is_multiple_of(sc.output_ticks);
        let c = &sc.spec.control;
        if sc.gyro_ticks > 0 && k.is_multiple_of(sc.gyro_ticks) {
            for chain in self.chains.iter_mut() {
                if let Some(e) = chain.estimation.as_mut() {
                    e.epoch(sc, k, tick.t_s, &chain.state);
                }
            }
        }
        if control_tick || output_tick || last {
            let q_hn = sc.orbit.q_hn(tick.t_s);
            let target = sc.spec.target_h_m;
            let held_ticks = sc.control_ticks.min(sc.total_ticks - k);
            for ((chain, series), thrusts) in self
                .chains
                .iter_mut()
                .zip(self.series.iter_mut())
                .zip(self.thrusts.iter_mut())
            {
                let desired = chain.guidance.step(tick, &q_hn);
                let q_bh_true = chain.state.q_bn * q_hn.conjugate();
                if control_tick {
                    let nav = match (&chain.estimation, sc.spec.sensing) {
                        (Some(e), Sensing::Estimated) => e.nav(&chain.state, tick.t_s),
                        _ => {
                            let meas = chain.sensors.step(tick, &chain.state);
                            chain.estimator.step(tick, &meas)
                        }
                    };
                    let (cmd, torque_saturated) = control_step(
                        &self.relative,
                        &self.attitude_law,
                        c,
                        chain,
                        &nav,
                        &desired,
                        &q_hn,
                    );
                    // The thrusters are asked for the force, and for the torque only when
                    // they deliver it; the wheels deliver the law's torque otherwise.
                    let wheels = match c.attitude_actuator {
                        AttitudeActuator::Wheels => cmd.torque_b_nm,
                        AttitudeActuator::Thrusters => Vector3::zeros(),
                    };
                    chain.demand = Demand {
                        force_b_n: cmd.force_b_n,
                        torque_b_nm: cmd.torque_b_nm - wheels,
                    };
                    let thrust = chain.allocator.step(tick, &chain.demand);
                    chain.held = chain.actuators.step(
                        tick,
                        &ActuatorInput {
                            allocation: Allocation {
                                force_b_n: thrust.force_b_n,
                                torque_b_nm: thrust.torque_b_nm + wheels,
                            },
                            q_bh_true,
                            mass_kg: chain.mass_kg,
                        },
                    );
                    let hold_s = held_ticks as f64 * dt;
                    // Propellant: ṁ = −Σf / (Isp g0), the mass at the period's start held.
                    let flow =
                        chain.allocator.thrusts().iter().sum::<f64>() / chain.exhaust_speed_m_s;
                    chain.hold_start_s = tick.t_s;
                    chain.hold_start_totals = [chain.delta_v_m_s, chain.propellant_kg];
                    chain.hold_rates = [chain.held.accel_h_m_s2.norm(), flow];
                    chain.delta_v_m_s += chain.hold_rates[0] * hold_s;
                    let used = flow * hold_s;
                    chain.propellant_kg += used;
                    chain.mass_kg -= used;
                    if torque_saturated {
                        chain.saturated_ticks += held_ticks;
                    }
                }
                let (pointing, position) = errors(&chain.state, &q_bh_true, &desired, &target);
                if control_tick || last {
                    chain.last_pointing_arcsec = pointing;
                    chain.last_position_m = position;
                    let ok = (!c.attitude || pointing <= sc.spec.sim.settle_pointing_arcsec)
                        && (!c.position || position <= sc.spec.sim.settle_position_m)
                        && (c.attitude || c.position);
                    if !ok {
                        chain.settled_since = None;
                    } else if chain.settled_since.is_none() {
                        chain.settled_since = Some(k);
                    }
                }
                if output_tick {
                    let (est_err_b_rad, sigma_b_rad, bias_err_b_rad_s) = match &chain.estimation {
                        Some(e) => (e.err, e.sigma, e.bias_err),
                        None => (Vector3::zeros(), Vector3::zeros(), Vector3::zeros()),
                    };
                    let (q_e, _, w_e) = control::tracking_error(
                        &chain.state.q_bn,
                        &chain.state.omega_bn_b,
                        &desired,
                    );
                    let into_hold = tick.t_s - chain.hold_start_s;
                    let [dv0, prop0] = chain.hold_start_totals;
                    series.push(Sample {
                        t_s: tick.t_s,
                        r_h_m: chain.state.r_h_m,
                        v_h_m_s: chain.state.v_h_m_s,
                        q_bh: q_bh_true.with_positive_scalar(),
                        omega_bn_b: chain.state.omega_bn_b,
                        pointing_error_arcsec: pointing,
                        position_error_m: position,
                        force_cmd_h_n: chain.force_cmd_h_n,
                        torque_b_nm: chain.held.torque_b_nm,
                        force_cmd_b_n: chain.demand.force_b_n,
                        torque_cmd_b_nm: chain.demand.torque_b_nm,
                        est_err_b_rad,
                        sigma_b_rad,
                        bias_err_b_rad_s,
                        q_cmd_bh: desired.q_bh.with_positive_scalar(),
                        lyapunov: control::lyapunov(
                            &chain.inertia.moments().into(),
                            &self.attitude_law.kq.into(),
                            &q_e,
                            &w_e,
                        ),
                        delta_v_m_s: dv0 + chain.hold_rates[0] * into_hold,
                        propellant_kg: prop0 + chain.hold_rates[1] * into_hold,
                    });
                    thrusts
                        .values_n
                        .extend_from_slice(chain.allocator.thrusts());
                }
            }
        }
        if last {
            self.finished = true;
            return Ok(());
        }
        for (i, chain) in self.chains.iter_mut().enumerate() {
            chain.state = dynamics::rk4_step(
                &self.relative,
                &chain.inertia,
                &chain.state,
                &chain.held,
                dt,
            );
            if !chain.state.is_finite() {
                return Err(SimError::Diverged {
                    satellite: sc.spec.satellites[i].name.clone(),
                    t_s: (k + 1) as f64 * dt,
                });
            }
        }
        self.tick += 1;
        Ok(())
    }

    /// Run to the end and return the record.
    pub fn run(mut self) -> Result<SimRecord, SimError> {
        while !self.finished {
            self.step()?;
        }
        Ok(self.into_record())
    }

    /// The record so far (the whole run once finished).
    pub fn into_record(self) -> SimRecord {
        let sc = &self.scenario;
        let dt = sc.spec.sim.dt_s;
        let summaries = self
            .chains
            .iter()
            .zip(&sc.spec.satellites)
            .map(|(chain, s)| SatelliteSummary {
                name: s.name.clone(),
                final_pointing_error_arcsec: chain.last_pointing_arcsec,
                final_position_error_m: chain.last_position_m,
                delta_v_m_s: chain.delta_v_m_s,
                settle_time_s: chain.settled_since.map(|k| k as f64 * dt),
                torque_saturated_s: chain.saturated_ticks as f64 * dt,
                final_q_bh: (chain.state.q_bn * sc.orbit.q_hn(self.tick as f64 * dt).conjugate())
                    .with_positive_scalar(),
                estimation: chain.estimation.as_ref().map(|e| e.summary()),
                allocation: *chain.allocator.stats(),
                propellant_kg: chain.propellant_kg,
            })
            .collect();
        SimRecord {
            series: self.series,
            thrusts: self.thrusts,
            summaries,
        }
    }
}

/// Position and attitude laws for one satellite: the demand in body axes (through the
/// estimated attitude) and whether the torque saturated; the LVLH force demand is kept in
/// `chain` for the record.
fn control_step(
    relative: &RelativeOrbit,
    law: &AttitudeLaw,
    c: &ControlSettings,
    chain: &mut SatChain,
    nav: &NavState,
    desired: &Desired,
    q_hn: &Quat,
) -> (Demand, bool) {
    let force_h = if c.position {
        control::position_law(relative, c.k1, c.k2, &nav.r_h_m, &nav.v_h_m_s, desired)
            * chain.mass_kg
    } else {
        Vector3::zeros()
    };
    chain.force_cmd_h_n = force_h;
    let (torque, saturated) = if c.attitude {
        let t = law.torque(&chain.inertia, &nav.q_bn, &nav.omega_bn_b, desired);
        (t.torque_b_nm, t.saturated)
    } else {
        (Vector3::zeros(), false)
    };
    let q_bh_est = nav.q_bn * q_hn.conjugate();
    let demand = Demand {
        force_b_n: q_bh_est.transform(&force_h),
        torque_b_nm: torque,
    };
    (demand, saturated)
}

/// Pointing error \[arcsec\] and position error \[m\] of the true state (attitude `q_bh`
/// relative to LVLH) against `desired`.
fn errors(state: &SatState, q_bh: &Quat, desired: &Desired, target: &Vector3<f64>) -> (f64, f64) {
    let boresight_h = q_bh.transform_inverse(&Vector3::z());
    let pointing = angle_between(&boresight_h, &(target - state.r_h_m)) * ARCSEC_PER_RAD;
    (pointing, (state.r_h_m - desired.r_h_m).norm())
}

impl Stage for SatGuidance {
    type Input = Quat;
    type Output = Desired;
    fn step(&mut self, tick: Tick, q_hn: &Quat) -> Desired {
        self.desired(tick.t_s, q_hn)
    }
}
