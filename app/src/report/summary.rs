//! `DIR/summary.json`: the run's figures as typed structs, serialised by serde in field order
//! (serde_json's `preserve_order`), pretty-printed, with a trailing newline.
//!
//! **Shape.** [`Summary`]: `{"mission", "mission_file", "duration_s", "seed", "dt_s",
//! "control_dt_s", "output_interval_s", "maneuver_s", "quaternion_convention",
//! "settle_pointing_arcsec", "settle_position_m", "sensing", "estimation_window_start_s",
//! "attitude_actuator", "epoch_utc", "guidance_structure", "aim_from", "perturbations":
//! [`PerturbationsJson`] `{j2, drag, gravity_gradient, aero_torque, magnetic_dipole_am2}`, "thrusters_pulse_min_on_s" (null for
//! proportional thrusters), "target": [`TargetJson`] `{name, kind, passes: [{aos_s, los_s,
//! max_elevation_deg, min_range_m}]}`, "satellites": [`SatelliteJson`] (each with
//! `pointing_in_pass_arcsec: {p50, p95, max}` or null, and with pulsed thrusters `pulses:
//! [{thruster, pulses, on_time_s}]`), "warnings", "complete", "simulated_s"}`; `--monte-carlo`
//! adds `"monte_carlo"` ([`MonteCarloSummary`]), and the writer adds `"wall_clock"`
//! ([`WallClock`]) last: the only fields that change between two runs of one mission and seed.
//!
//! **Units.** As the key names say: seconds, arcseconds, metres, m/s, kg, deg/h, N·m·s;
//! `final_q` and `q_cmd` are LVLH → body quaternions, scalar last, `q4 ≥ 0`; thruster directions
//! and positions are in body axes. The conversions come from `boresight_core::units`.
//!
//! **Limits.** Floats are written in serde_json's shortest round-trip form; a non-finite value
//! is written as `null`, like a statistic without data (no sensors, an empty window, a
//! satellite that never settled).

use super::timeline::{TargetWindowsJson, TimelineEntryJson};
use crate::budget_report::SatelliteCheck;
use crate::monte_carlo::{self, Run};
use crate::plan_output::PassJson;
use boresight_core::allocation::{AllocationStats, AllocationWeights, Thruster};
use boresight_core::navigation::EstimationSummary;
use boresight_core::scenario::{Mission, Satellite, Scenario};
use boresight_core::sim::SatelliteSummary;
use boresight_core::units::{ARCSEC_PER_RAD, DEG_H_PER_RAD_S};
use serde::Serialize;

/// The summary.json object (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Mission name.
    pub mission: String,
    /// The mission file as given, or the built-in mission's label.
    pub mission_file: String,
    /// Simulated duration asked for \[s\].
    pub duration_s: f64,
    /// Random seed.
    pub seed: u64,
    /// Integration step \[s\].
    pub dt_s: f64,
    /// Control period \[s\].
    pub control_dt_s: f64,
    /// Output (CSV row) interval \[s\].
    pub output_interval_s: f64,
    /// Manoeuvre time \[s\].
    pub maneuver_s: f64,
    /// The quaternion convention, in words.
    pub quaternion_convention: String,
    /// Settle band of the pointing error \[arcsec\].
    pub settle_pointing_arcsec: f64,
    /// Settle band of the position error \[m\].
    pub settle_position_m: f64,
    /// Sensing mode (`Ideal`, `Estimated`, ...).
    pub sensing: String,
    /// Start of the estimation statistics window \[s\].
    pub estimation_window_start_s: f64,
    /// Attitude actuator (`Wheels` or `Thrusters`).
    pub attitude_actuator: String,
    /// The epoch t = 0, as the mission writes it (ISO 8601 UTC).
    pub epoch_utc: String,
    /// How the structure follows a moving target: `Track` or `FixedAt(t_s)`.
    pub guidance_structure: String,
    /// Where each boresight is aimed from: `Position` or `Guidance`.
    pub aim_from: String,
    /// Which perturbations act on the truth.
    pub perturbations: PerturbationsJson,
    /// The pulsed thrusters' minimum on-time \[s\]; `None` (null) for proportional thrust.
    pub thrusters_pulse_min_on_s: Option<f64>,
    /// The target: its name, kind and passes.
    pub target: TargetJson,
    /// One entry per satellite, in mission order.
    pub satellites: Vec<SatelliteJson>,
    /// With a timeline over several targets: every target and its windows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub targets: Option<Vec<TargetWindowsJson>>,
    /// With a timeline: each entry, with the formation's pointing inside it and its Δv.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timeline: Option<Vec<TimelineEntryJson>>,
    /// The scenario's warnings.
    pub warnings: Vec<String>,
    /// False for a run stopped early.
    pub complete: bool,
    /// Simulated time reached \[s\].
    pub simulated_s: f64,
    /// The pointing budget predicted before the run against what the run (and the ensemble)
    /// achieved, per budgeted satellite; null without sensors.
    pub budget_check: Option<Vec<SatelliteCheck>>,
    /// The ensemble's statistics, with `--monte-carlo`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monte_carlo: Option<MonteCarloSummary>,
    /// How long the run took; set by the writer, last.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall_clock: Option<WallClock>,
}

/// The `perturbations` object: which forces and torques beyond the point-mass Earth are on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PerturbationsJson {
    /// The Earth's J2.
    pub j2: bool,
    /// Drag in the exponential atmosphere.
    pub drag: bool,
    /// The gravity-gradient torque.
    pub gravity_gradient: bool,
    /// The aerodynamic torque.
    pub aero_torque: bool,
    /// The magnetic torque's residual dipole, body axes [A·m²]; null without it.
    pub magnetic_dipole_am2: Option<[f64; 3]>,
}

/// The `target` object.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetJson {
    /// The target's name.
    pub name: String,
    /// `"lvlh"`, `"ground"` or `"celestial"`.
    pub kind: &'static str,
    /// The passes over a ground target during the run, seen from the chief (empty for other
    /// kinds).
    pub passes: Vec<PassJson>,
}

pub use super::formation::Percentiles;

/// One satellite's entry.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SatelliteJson {
    /// Satellite name.
    pub name: String,
    /// Pointing error at the end \[arcsec\].
    pub final_pointing_error_arcsec: f64,
    /// Pointing error of the samples inside passes after the manoeuvre \[arcsec\]; `None`
    /// (null) when no sample is in one (no pass, or a target that is not a ground site).
    pub pointing_in_pass_arcsec: Option<Percentiles>,
    /// Position error at the end \[m\].
    pub final_position_error_m: f64,
    /// Δv spent [m/s].
    pub delta_v_m_s: f64,
    /// When it settled for good \[s\]; `None` (null) if it never did.
    pub settle_time_s: Option<f64>,
    /// Time with the torque saturated \[s\].
    pub torque_saturated_s: f64,
    /// Δv spent after the manoeuvre per orbit period [m/s]; `None` (null) if the run ends
    /// before the manoeuvre does.
    pub station_keeping_delta_v_m_s_per_orbit: Option<f64>,
    /// The largest wheel momentum on any body axis over the run [N·m·s].
    pub max_wheel_momentum_nms: f64,
    /// The wheels' momentum limit per axis [N·m·s] (`wheels.max_momentum_nms`).
    pub wheel_momentum_limit_nms: f64,
    /// The momentum dumps (`wheels.unload`); `None` (null) when unloading is off or the
    /// wheels do not hold the attitude.
    pub unload: Option<UnloadJson>,
    /// When the propellant ran out \[s\]; `None` (null) if it did not.
    pub propellant_exhausted_s: Option<f64>,
    /// Final true attitude, LVLH → body, scalar last.
    pub final_q: [f64; 4],
    /// The planner's commanded attitude, LVLH → body, scalar last.
    pub q_cmd: [f64; 4],
    /// Its time-series file name; `None` (null) for a satellite without one
    /// (`report.per_satellite`).
    pub timeseries: Option<String>,
    /// The estimator's figures; `None` (null) without sensors.
    pub estimation: Option<EstimationJson>,
    /// The thrust allocator's figures.
    pub allocation: AllocationJson,
    /// The thruster layout.
    pub thrusters: Vec<ThrusterJson>,
    /// Each thruster's pulses, in layout order, with `thrusters_pulse`; left out otherwise.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub pulses: Vec<PulseJson>,
    /// Specific impulse \[s\].
    pub isp_s: f64,
    /// The allocator's weights (the same on every satellite, repeated so each entry stands
    /// alone).
    pub allocation_weights: WeightsJson,
}

/// A satellite's `unload` object: what its momentum dumps did.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct UnloadJson {
    /// Dumps started.
    pub episodes: u64,
    /// Propellant the dumps burned beyond the same periods' allocation without them \[kg\]
    /// (part of `allocation.propellant_kg`).
    pub propellant_kg: f64,
    /// The Δv of the force the dumps changed [m/s].
    pub delta_v_m_s: f64,
}

/// A satellite's `estimation` object (arcsec and deg/h; the window statistics are null when
/// the window holds no filter epoch).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EstimationJson {
    /// RMS attitude estimation error per body axis \[arcsec\].
    pub rms_attitude_error_arcsec: Option<[f64; 3]>,
    /// Mean 3σ per body axis \[arcsec\].
    pub mean_3sigma_arcsec: Option<[f64; 3]>,
    /// Mean NEES of the attitude block.
    pub nees_mean: Option<f64>,
    /// RMS gyro bias error per body axis \[deg/h\].
    pub rms_bias_error_deg_per_h: Option<[f64; 3]>,
    /// Star-tracker readings rejected.
    pub rejected_measurements: u64,
    /// Star-tracker readings due but skipped because the Sun or the Earth blinded the tracker.
    pub excluded_measurements: u64,
    /// Star-tracker readings accepted.
    pub accepted_measurements: u64,
    /// Filter epochs in the window.
    pub window_epochs: u64,
}

/// A satellite's `allocation` object.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AllocationJson {
    /// Allocations solved.
    pub solves: u64,
    /// Of which by Clarabel.
    pub clarabel_solves: u64,
    /// Allocations that saturated.
    pub saturated: u64,
    /// Allocations that failed (no thrust).
    pub failures: u64,
    /// Largest force residual of an attainable demand \[N\].
    pub max_force_residual_n_when_attainable: f64,
    /// Propellant burned \[kg\].
    pub propellant_kg: f64,
    /// Allocations solved by the fast path.
    pub fast_path_solves: u64,
    /// Clarabel solves that were polished.
    pub polished_clarabel_solves: u64,
    /// Clarabel problem rebuilds.
    pub clarabel_rebuilds: u64,
    /// Allocations with wheels whose torque limits were active at the optimum.
    pub wheel_limited: u64,
    /// Allocations with wheels where even no thrust overloads a wheel (solved without the
    /// wheels' limits).
    pub wheel_limit_infeasible: u64,
}

/// One thruster of the layout (body axes).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ThrusterJson {
    /// Thrust direction, unit vector.
    pub direction_body: [f64; 3],
    /// Mounting position \[m\].
    pub position_body_m: [f64; 3],
    /// Largest thrust \[N\].
    pub max_thrust_n: f64,
}

/// One thruster's pulses over the run (`thrusters_pulse`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PulseJson {
    /// The thruster's 0-based index in layout order.
    pub thruster: usize,
    /// Pulses fired (control periods with a non-zero on-time).
    pub pulses: u64,
    /// Total on-time \[s\].
    pub on_time_s: f64,
}

/// The allocator's weights.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WeightsJson {
    /// Force residual weight.
    pub force: f64,
    /// Torque residual weight.
    pub torque: f64,
    /// Fuel weight.
    pub fuel: f64,
    /// Regularisation.
    pub regularization: f64,
}

/// The `monte_carlo` object (statistics in [`crate::monte_carlo`]); statistics without data
/// (no sensors, an empty window) are null.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MonteCarloSummary {
    /// Runs completed.
    pub runs: usize,
    /// The first and last completed run's seed.
    pub seeds: [Option<u64>; 2],
    /// Mean of the runs' window NEES means.
    pub anees_attitude: Option<f64>,
    /// A consistent filter's central 95 % interval of the ANEES.
    pub anees_95_interval: Option<[f64; 2]>,
    /// RMS attitude error per body axis over the runs \[arcsec\].
    pub rms_attitude_error_arcsec: Option<[f64; 3]>,
    /// Pointing error p50, p95 and maximum in the pointing window \[arcsec\].
    pub pointing_error_arcsec_p50_p95_max: Option<[f64; 3]>,
    /// Start of the pointing window \[s\].
    pub pointing_window_start_s: f64,
    /// The per-run table's file name.
    pub runs_file: String,
    /// Runs asked for.
    pub runs_requested: usize,
}

pub use crate::run::WallClock;

/// The file name of the per-run table.
pub const RUNS_FILE: &str = "monte_carlo.csv";

impl MonteCarloSummary {
    /// The statistics of the completed `runs` of `spec`, of `requested` asked for.
    pub fn new(spec: &Mission, runs: &[Run], requested: usize) -> MonteCarloSummary {
        let s = monte_carlo::statistics(runs);
        MonteCarloSummary {
            runs: runs.len(),
            seeds: [runs.first().map(|r| r.seed), runs.last().map(|r| r.seed)],
            anees_attitude: s.anees_attitude,
            anees_95_interval: s.anees_95_interval,
            rms_attitude_error_arcsec: s.rms_attitude_error_arcsec,
            pointing_error_arcsec_p50_p95_max: s.pointing_error_arcsec_p50_p95_max,
            pointing_window_start_s: spec.pointing_window_start_s(),
            runs_file: RUNS_FILE.to_string(),
            runs_requested: requested,
        }
    }
}

fn satellite_json(
    s: &SatelliteSummary,
    setup: &Satellite,
    thrusters: &[Thruster],
    q_cmd: [f64; 4],
    file: Option<&String>,
    spec: &Mission,
    in_pass: Option<[f64; 3]>,
) -> SatelliteJson {
    let wheel_momentum_limit_nms = spec.wheels.max_momentum_nms;
    SatelliteJson {
        name: s.name.clone(),
        final_pointing_error_arcsec: s.final_pointing_error_arcsec,
        pointing_in_pass_arcsec: in_pass.map(|[p50, p95, max]| Percentiles { p50, p95, max }),
        final_position_error_m: s.final_position_error_m,
        delta_v_m_s: s.delta_v_m_s,
        settle_time_s: s.settle_time_s,
        torque_saturated_s: s.torque_saturated_s,
        station_keeping_delta_v_m_s_per_orbit: s.station_keeping_m_s_per_orbit,
        max_wheel_momentum_nms: s.max_wheel_momentum_nms,
        wheel_momentum_limit_nms,
        unload: s.unload.map(|u| UnloadJson {
            episodes: u.episodes,
            propellant_kg: u.propellant_kg,
            delta_v_m_s: u.delta_v_m_s,
        }),
        propellant_exhausted_s: s.propellant_exhausted_s,
        final_q: s.final_q_bh.to_array(),
        q_cmd,
        timeseries: file.cloned(),
        estimation: s.estimation.as_ref().map(estimation_json),
        allocation: allocation_json(&s.allocation, s.propellant_kg),
        thrusters: thrusters.iter().map(thruster_json).collect(),
        pulses: s
            .pulses
            .iter()
            .enumerate()
            .map(|(j, p)| PulseJson {
                thruster: j,
                pulses: p.pulses,
                on_time_s: p.on_time_s,
            })
            .collect(),
        isp_s: setup.isp_s,
        allocation_weights: weights_json(&spec.allocation),
    }
}

fn allocation_json(a: &AllocationStats, propellant_kg: f64) -> AllocationJson {
    AllocationJson {
        solves: a.solves,
        clarabel_solves: a.clarabel_solves,
        saturated: a.saturated,
        failures: a.failures,
        max_force_residual_n_when_attainable: a.max_force_residual_n_when_attainable,
        propellant_kg,
        fast_path_solves: a.fast_path_solves,
        polished_clarabel_solves: a.polished,
        clarabel_rebuilds: a.clarabel_rebuilds,
        wheel_limited: a.wheel_limited,
        wheel_limit_infeasible: a.wheel_limit_infeasible,
    }
}

fn thruster_json(t: &Thruster) -> ThrusterJson {
    ThrusterJson {
        direction_body: t.direction_b.into(),
        position_body_m: t.position_b_m.into(),
        max_thrust_n: t.max_thrust_n,
    }
}

fn weights_json(w: &AllocationWeights) -> WeightsJson {
    WeightsJson {
        force: w.force_weight,
        torque: w.torque_weight,
        fuel: w.fuel_weight,
        regularization: w.regularization,
    }
}

fn estimation_json(e: &EstimationSummary) -> EstimationJson {
    let w = e.window.as_ref();
    let arcsec = |v: nalgebra::Vector3<f64>| <[f64; 3]>::from(v * ARCSEC_PER_RAD);
    EstimationJson {
        rms_attitude_error_arcsec: w.map(|w| arcsec(w.rms_attitude_error_rad)),
        mean_3sigma_arcsec: w.map(|w| arcsec(w.mean_3sigma_rad)),
        nees_mean: w.map(|w| w.nees_mean),
        rms_bias_error_deg_per_h: w
            .map(|w| <[f64; 3]>::from(w.rms_bias_error_rad_s * DEG_H_PER_RAD_S)),
        rejected_measurements: e.rejected_measurements,
        excluded_measurements: e.excluded_measurements,
        accepted_measurements: e.accepted_measurements,
        window_epochs: w.map_or(0, |w| w.epochs),
    }
}

impl Summary {
    /// The summary of a run of `scenario` read from `mission_file` that ended with
    /// `summaries` (every satellite's), whose time series went to `csv_files` (`None` for a
    /// satellite without) and whose in-pass pointing was `in_pass` (p50, p95, max per
    /// satellite); `complete` and `simulated_s` as the run ended, without `monte_carlo` and
    /// `wall_clock`.
    pub fn new(
        mission_file: &str,
        scenario: &Scenario,
        summaries: &[SatelliteSummary],
        csv_files: &[Option<String>],
        in_pass: &[Option<[f64; 3]>],
        complete: bool,
        simulated_s: f64,
    ) -> Summary {
        let spec = scenario.mission();
        let satellites = summaries
            .iter()
            .zip(&spec.satellites)
            .zip(&scenario.plan().satellites)
            .zip(csv_files)
            .enumerate()
            .map(|(i, (((s, setup), p), f))| {
                satellite_json(
                    s,
                    setup,
                    scenario.thrusters(i),
                    p.q_bh_cmd.to_array(),
                    f.as_ref(),
                    spec,
                    in_pass.get(i).copied().flatten(),
                )
            })
            .collect();
        let structure = super::timeline::structure_name(spec.guidance.structure);
        let timeline = super::timeline::of(scenario, None);
        Summary {
            mission: spec.name.clone(),
            mission_file: mission_file.to_string(),
            duration_s: spec.sim.duration_s,
            seed: spec.sim.seed,
            dt_s: spec.sim.dt_s,
            control_dt_s: spec.sim.control_dt_s,
            output_interval_s: spec.sim.output_interval_s,
            maneuver_s: spec.maneuver_s,
            quaternion_convention: crate::plan_output::QUATERNION_CONVENTION.to_string(),
            settle_pointing_arcsec: spec.sim.settle_pointing_arcsec,
            settle_position_m: spec.sim.settle_position_m,
            sensing: format!("{:?}", spec.sensing_mode()),
            estimation_window_start_s: spec.sim.estimation_window_start_s,
            attitude_actuator: format!("{:?}", spec.control.attitude_actuator),
            epoch_utc: spec.orbit.epoch_utc.clone(),
            guidance_structure: structure,
            aim_from: format!("{:?}", spec.guidance.aim_from),
            perturbations: PerturbationsJson {
                j2: spec.perturbations.j2,
                drag: spec.perturbations.drag.is_some(),
                gravity_gradient: spec.perturbations.gravity_gradient,
                aero_torque: spec.perturbations.aero_torque,
                magnetic_dipole_am2: spec.perturbations.magnetic.map(|m| m.dipole_am2),
            },
            thrusters_pulse_min_on_s: spec.thrusters_pulse.map(|p| p.min_on_s),
            target: TargetJson {
                name: spec.target().name.clone(),
                kind: scenario.target().kind().name(),
                passes: PassJson::all(scenario.passes()),
            },
            satellites,
            targets: timeline.as_ref().map(|t| t.0.clone()),
            timeline: timeline.map(|t| t.1),
            warnings: scenario.warnings().to_vec(),
            complete,
            simulated_s,
            budget_check: None,
            monte_carlo: None,
            wall_clock: None,
        }
    }

    /// summary.json's text: pretty-printed, with a trailing newline.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self).map(|t| t + "\n")
    }
}

/// A value as JSON text (`250.0`, `null`): how report.md and the terminal table quote a
/// summary figure.
pub fn json_text<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_default()
}
