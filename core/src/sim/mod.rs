//! The fixed-step scheduler: a [`Simulation`] of a [`Scenario`] runs the GN&C chain of every
//! satellite (DESIGN.md §6) and keeps its record ([`record`]).
//!
//! ```text
//! navigation (gyro ticks) → guidance → control → allocation → actuators (control ticks)
//!   → metrics → record (output ticks) → dynamics (every tick)
//! ```
//!
//! **Time.** Tick `k` is `t = k·dt` exactly. The dynamics advance one RK4 step per tick
//! ([`crate::dynamics`]); the chain runs every `control_dt = m·dt` and its force and torque are
//! held in between (zero-order hold). A sample of every satellite is recorded every
//! `output_interval = p·dt`, the first at t = 0, and at the last tick the final errors are
//! taken. All intervals are whole multiples of `dt` (checked by [`crate::scenario::check`]).
//!
//! **Order within a tick.** Filter epoch ([`crate::navigation`], at gyro ticks) → guide →
//! control → allocate → actuate (at control ticks, `satellite.rs`), evaluate, record (at output
//! ticks), then integrate to the next tick. A sample at time t therefore shows the state at t,
//! the command computed from it, and the filter's last epoch at or before t. With
//! `sensing: Estimated` the controllers use the filter's `q̂` carried forward to the control
//! instant and `ω̂`; positions and velocities stay true.
//!
//! **Determinism.** No clocks, no threads, no hashing: a scenario and a seed give bit-for-bit the
//! same record. Each satellite's random sources have their own streams derived from `sim.seed`.
//!
//! **Limits.** One circular chief orbit, continuous thrust and ideal wheels (torque up to
//! `max_torque_nm`, no momentum limit), no disturbances, ideal position and velocity knowledge,
//! no propellant budget (the mass only decreases). Every sample is kept until the end.

pub mod record;
mod satellite;

pub use record::{Sample, SatelliteSummary, SimError, SimRecord, ThrustSeries};

use crate::allocation::Allocator;
use crate::chain::{Stage, Tick};
use crate::control::AttitudeLaw;
use crate::dynamics::{RelativeOrbit, SatState};
use crate::guidance::SatGuidance;
use crate::navigation::Navigation;
use crate::scenario::Scenario;
use nalgebra::Vector3;
use satellite::{SatChain, Shared};

/// A run in progress. Step it ([`Simulation::step`]) or run it to the end
/// ([`Simulation::run`]); it owns its data, so it can move to a worker thread.
#[derive(Clone, Debug)]
pub struct Simulation {
    scenario: Scenario,
    shared: Shared,
    chains: Vec<SatChain>,
    series: Vec<Vec<Sample>>,
    thrusts: Vec<ThrustSeries>,
    tick: u64,
    finished: bool,
}

impl Simulation {
    /// A run of `scenario` from its initial state.
    pub fn new(scenario: &Scenario) -> Self {
        let m = scenario.mission();
        let orbit = scenario.orbit();
        let n = orbit.mean_motion_rad_s();
        let q_hn0 = orbit.q_hn(0.0);
        let target_h_m = m.target_h_m();
        let chains = m
            .satellites
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let r_h_m = Vector3::from(s.position_m);
                let q_bh = s.attitude().normalized();
                let state = SatState {
                    r_h_m,
                    v_h_m_s: Vector3::from(s.velocity_m_s),
                    q_bn: (q_bh * q_hn0).normalized(),
                    omega_bn_b: Vector3::from(s.angular_velocity_rad_s)
                        + q_bh.transform(&orbit.omega_hn_h()),
                };
                let navigation = scenario
                    .navigation()
                    .map(|c| Box::new(Navigation::new(c, m.sim.seed, i, &state.q_bn)));
                SatChain::new(
                    state,
                    navigation,
                    SatGuidance::new(scenario.plan(), i, &r_h_m, &target_h_m, m.maneuver_s, n),
                    Allocator::new(scenario.thrusters(i), &m.allocation)
                        .expect("thrusters and weights are validated with the scenario"),
                    s.inertia_kg_m2,
                    s.mass_kg,
                    s.isp_s,
                )
            })
            .collect();
        let c = &m.control;
        let samples = scenario.samples_per_satellite();
        Simulation {
            shared: Shared {
                relative: RelativeOrbit::new(orbit.radius_m(), n),
                attitude_law: AttitudeLaw {
                    kq: Vector3::from(c.kq),
                    kw: Vector3::from(c.kw),
                    max_torque_nm: c.max_torque_nm,
                    feedforward: c.feedforward,
                },
                control: c.clone(),
                sensing: scenario.sensing(),
                dt_s: m.sim.dt_s,
                settle_pointing_arcsec: m.sim.settle_pointing_arcsec,
                settle_position_m: m.sim.settle_position_m,
                target_h_m,
            },
            series: (0..m.satellites.len())
                .map(|_| Vec::with_capacity(samples))
                .collect(),
            thrusts: (0..m.satellites.len())
                .map(|i| {
                    let count = scenario.thrusters(i).len();
                    ThrustSeries {
                        thrusters: count,
                        values_n: Vec::with_capacity(samples * count),
                    }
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
        let total = self.scenario.total_ticks();
        if total == 0 {
            1.0
        } else {
            self.tick as f64 / total as f64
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
        let clock = self.scenario.schedule();
        let shared = &self.shared;
        let k = self.tick;
        let tick = Tick {
            index: k,
            t_s: k as f64 * shared.dt_s,
        };
        let last = k == clock.total_ticks;
        let control_tick = k.is_multiple_of(clock.control_ticks);
        let output_tick = k.is_multiple_of(clock.output_ticks);
        if clock.gyro_ticks > 0 && k.is_multiple_of(clock.gyro_ticks) {
            for chain in self.chains.iter_mut() {
                chain.navigate(tick);
            }
        }
        if control_tick || output_tick || last {
            let q_hn = self.scenario.orbit().q_hn(tick.t_s);
            let held_ticks = clock.control_ticks.min(clock.total_ticks - k);
            for ((chain, series), thrusts) in self
                .chains
                .iter_mut()
                .zip(self.series.iter_mut())
                .zip(self.thrusts.iter_mut())
            {
                let desired = chain.guidance.step(tick, &q_hn);
                let q_bh_true = chain.state.q_bn * q_hn.conjugate();
                if control_tick {
                    chain.control(shared, tick, &desired, &q_hn, q_bh_true, held_ticks);
                }
                let errors = chain.errors(&q_bh_true, &desired, &shared.target_h_m);
                if control_tick || last {
                    chain.evaluate(shared, k, errors.0, errors.1);
                }
                if output_tick {
                    series.push(chain.sample(shared, tick.t_s, &q_bh_true, &desired, errors));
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
            if !chain.integrate(shared) {
                return Err(SimError::Diverged {
                    satellite: self.scenario.mission().satellites[i].name.clone(),
                    t_s: (k + 1) as f64 * shared.dt_s,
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
        let dt = self.shared.dt_s;
        let q_hn_now = sc.orbit().q_hn(self.tick as f64 * dt);
        let summaries = self
            .chains
            .iter()
            .zip(&sc.mission().satellites)
            .map(|(chain, s)| SatelliteSummary {
                name: s.name.clone(),
                final_pointing_error_arcsec: chain.last_pointing_arcsec,
                final_position_error_m: chain.last_position_m,
                delta_v_m_s: chain.delta_v_m_s,
                settle_time_s: chain.settled_since.map(|k| k as f64 * dt),
                torque_saturated_s: chain.saturated_ticks as f64 * dt,
                final_q_bh: (chain.state.q_bn * q_hn_now.conjugate()).with_positive_scalar(),
                estimation: chain.navigation.as_ref().map(|n| n.summary()),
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
