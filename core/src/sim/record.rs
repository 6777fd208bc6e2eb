//! What a run records: one [`Sample`] per satellite every `sim.output_interval_s` (the first at
//! t = 0), the held thrust of every thruster at each sample ([`ThrustSeries`]), and one
//! [`SatelliteSummary`] per satellite at the end.
//!
//! **Frames and units.** As named in each field: LVLH positions \[m\] and velocities [m/s],
//! attitudes LVLH → body with `q4 ≥ 0`, body rates relative to inertial in body axes [rad/s],
//! forces \[N\], torques [N·m], angles \[rad\] or \[arcsec\] as the name says.
//!
//! **Recorders.** A run hands each output instant's samples to a [`Recorder`], which keeps
//! what it needs: a report streams them to files, a Monte Carlo run reduces them, and
//! [`SimRecord`] keeps every one (its memory grows with the run: for tests and short runs).

use crate::allocation::AllocationStats;
use crate::attitude::Quat;
use crate::navigation::EstimationSummary;
use crate::planner::Aim;
use crate::scenario::Scenario;
use nalgebra::Vector3;

/// One satellite's sample at an output instant, as handed to a [`Recorder`].
#[derive(Clone, Copy, Debug)]
pub struct Recorded<'a> {
    /// The satellite's index in the mission.
    pub satellite: usize,
    /// Its sample.
    pub sample: &'a Sample,
    /// The held thrust of each of its thrusters \[N\], in layout order.
    pub thrusts_n: &'a [f64],
}

/// One satellite's samples of a [`Block`], in time order, and their thrusts.
#[derive(Clone, Copy, Debug)]
pub struct SatelliteBlock<'a> {
    /// The satellite's index in the mission.
    pub satellite: usize,
    /// Its samples.
    pub samples: &'a [Sample],
    /// The held thrusts \[N\], `thrusters` per sample, sample after sample.
    pub thrusts_n: &'a [f64],
    /// Thrusters on the satellite.
    pub thrusters: usize,
}

impl<'a> SatelliteBlock<'a> {
    /// Sample `k` of the block with its thrusts.
    pub fn recorded(&self, k: usize) -> Recorded<'a> {
        Recorded {
            satellite: self.satellite,
            sample: &self.samples[k],
            thrusts_n: &self.thrusts_n[k * self.thrusters..(k + 1) * self.thrusters],
        }
    }
}

/// The samples of consecutive output instants, every simulated satellite's (in mission order),
/// as a run hands them over after each block of ticks.
#[derive(Clone, Debug)]
pub struct Block<'a> {
    /// One entry per simulated satellite, in mission order; each holds every instant's sample.
    pub satellites: Vec<SatelliteBlock<'a>>,
}

impl Block<'_> {
    /// Output instants in the block.
    pub fn instants(&self) -> usize {
        self.satellites.first().map_or(0, |s| s.samples.len())
    }

    /// Every satellite's sample at instant `k` of the block, into `at` (emptied first).
    pub fn at<'b>(&'b self, k: usize, at: &mut Vec<Recorded<'b>>) {
        at.clear();
        at.extend(self.satellites.iter().map(|s| s.recorded(k)));
    }
}

/// Whoever keeps a run's samples.
pub trait Recorder {
    /// The samples of every simulated satellite at one output instant, in mission order.
    /// Instants come in time order, the first at t = 0.
    fn instant(&mut self, samples: &[Recorded<'_>]);

    /// A block of consecutive instants: by default each to [`Recorder::instant`] in turn. A
    /// recorder may take it whole (to work on its satellites in parallel); it must then keep
    /// what `instant` would have.
    fn block(&mut self, block: &Block<'_>) {
        let mut at = Vec::with_capacity(block.satellites.len());
        for k in 0..block.instants() {
            block.at(k, &mut at);
            self.instant(&at);
        }
    }
}

/// A recorder that keeps nothing.
impl Recorder for () {
    fn instant(&mut self, _: &[Recorded<'_>]) {}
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
    /// The torque demand the allocator received, body axes [N·m]: with wheels, the dump
    /// torque during a momentum dump and zero otherwise.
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
    /// Where the target is at this instant: its LVLH position \[m\], or its unit direction
    /// for a star.
    pub target: Aim,
    /// The index in the mission of the target pointed at (or turned to): a timeline's active
    /// entry's, else 0.
    pub target_index: usize,
    /// The chief's elevation above a ground target's horizon \[rad\]; `None` for other
    /// targets.
    pub target_elevation_rad: Option<f64>,
    /// The reaction wheels' stored momentum, body axes [N·m·s] (`ḣ_w = −τ_w`).
    pub wheel_momentum_b_nms: Vector3<f64>,
    /// The relative performance error: the pointing error across the boresight minus its mean
    /// over the control instants of the last `budget.window_s` \[arcsec\]; `None` until a
    /// window has passed.
    pub pointing_rpe_arcsec: Option<f64>,
    /// The star trackers unavailable at this instant: bit j set when tracker j (of the first
    /// 32) is in an outage window or excluded by the Sun or the Earth; 0 without sensors.
    pub trackers_unavailable: u32,
    /// Whether a momentum dump is under way in this instant's control period
    /// (`wheels.unload`).
    pub unloading: bool,
}

/// One thruster's pulses over a run (`thrusters_pulse`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PulseCount {
    /// Pulses fired (control periods with a non-zero on-time).
    pub pulses: u64,
    /// Total on-time \[s\].
    pub on_time_s: f64,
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
    /// True position at the last tick, LVLH \[m\].
    pub final_r_h_m: Vector3<f64>,
    /// Station-keeping Δv per orbit [m/s]: the Δv spent after the manoeuvre, per orbit
    /// period of the circular orbit; `None` if the run ends before the manoeuvre does.
    pub station_keeping_m_s_per_orbit: Option<f64>,
    /// The largest wheel momentum on any axis over the run [N·m·s].
    pub max_wheel_momentum_nms: f64,
    /// When the propellant ran out \[s\]; `None` if it did not.
    pub propellant_exhausted_s: Option<f64>,
    /// Each thruster's pulses, in layout order, with `thrusters_pulse`; else empty.
    pub pulses: Vec<PulseCount>,
    /// The momentum dumps, when unloading is on and the wheels hold the attitude.
    pub unload: Option<UnloadSummary>,
}

/// What momentum unloading did over a run (`wheels.unload`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UnloadSummary {
    /// Dumps started.
    pub episodes: u64,
    /// Propellant the dumps burned beyond the same periods' allocation without them \[kg\]
    /// (part of the satellite's propellant).
    pub propellant_kg: f64,
    /// The Δv of the force the dumps changed, `Σ |F − F_without| T / m` [m/s] (the
    /// disturbance they gave the position loop).
    pub delta_v_m_s: f64,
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

/// The record of a finished run: every sample kept.
#[derive(Clone, Debug, PartialEq)]
pub struct SimRecord {
    /// One series per simulated satellite, in mission order, one sample every
    /// `output_interval_s`.
    pub series: Vec<Vec<Sample>>,
    /// The held thrust of every thruster at each sample, per satellite.
    pub thrusts: Vec<ThrustSeries>,
    /// One summary per satellite, in mission order.
    pub summaries: Vec<SatelliteSummary>,
}

impl SimRecord {
    /// An empty record of the given satellites (indices in the mission, ascending) of
    /// `scenario`, sized for the whole run.
    pub fn with_satellites(scenario: &Scenario, satellites: &[usize]) -> SimRecord {
        let samples = scenario.samples_per_satellite();
        SimRecord {
            series: satellites
                .iter()
                .map(|_| Vec::with_capacity(samples))
                .collect(),
            thrusts: satellites
                .iter()
                .map(|&i| {
                    let count = scenario.thrusters(i).len();
                    ThrustSeries {
                        thrusters: count,
                        values_n: Vec::with_capacity(samples * count),
                    }
                })
                .collect(),
            summaries: Vec::new(),
        }
    }
}

impl Recorder for SimRecord {
    fn instant(&mut self, samples: &[Recorded<'_>]) {
        for ((r, series), thrusts) in samples.iter().zip(&mut self.series).zip(&mut self.thrusts) {
            series.push(*r.sample);
            thrusts.values_n.extend_from_slice(r.thrusts_n);
        }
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
