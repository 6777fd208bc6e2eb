//! One satellite's GN&C chain inside a run: the stages it owns and what it accumulates
//! (mass, Δv, propellant, settle time), stepped by the scheduler in [`super`].
//!
//! Each method is one link of the chain, read → compute → write:
//! [`SatChain::navigate`] (sensors and filter, on the gyro's clock), [`SatChain::control`]
//! (navigation estimate → position and attitude laws → allocation → actuators, at control
//! ticks), [`SatChain::evaluate`] (the metrics), [`SatChain::sample`] (the record) and
//! [`SatChain::integrate`] (the truth, one RK4 step).
//!
//! **Thrust and propellant** (DESIGN.md §4): the force demand m·U (LVLH, eq 36, m the current
//! mass) goes into body axes through the attitude the controllers use (the estimate with
//! `sensing: Estimated`), with the torque demand — the attitude law's when
//! `control.attitude_actuator` is `Thrusters`, zero when wheels deliver it. The allocator's
//! thrusts are held for the control period; the truth gets their force `B_F f` through the
//! *true* attitude, divided by the mass, and their torque `B_τ f` (plus the wheels'). Propellant
//! `Σ f · hold / (I_sp g0)` per period is taken off the mass at the period's start (the mass is
//! held over the period; the inertia is not changed).
//!
//! **Metrics:** pointing error, the angle between the true boresight `A(q_bh)ᵀ e_z` and the
//! unit line of sight from the true position to the target at that instant (for a star, its
//! direction) \[arcsec\]; position error
//! `|r − X_d(t)|` \[m\]; Δv `Σ |a| · hold` [m/s]; settle time, the first evaluation after which
//! every later one is within the bands of the loops that are on.

use super::record::{Sample, SatelliteBlock, SatelliteSummary};
use crate::allocation::{Allocator, AttitudeActuator, G0_M_S2};
use crate::attitude::{Quat, angle_between};
use crate::chain::{
    ActuatorInput, Actuators, Allocation, Demand, IdealEstimator, IdealSensors, NavState, Stage,
    Tick,
};
use crate::control::{self, AttitudeLaw};
use crate::dynamics::{self, Actuation, Inertia, RelativeOrbit, SatState};
use crate::guidance::{Desired, Frame, SatGuidance};
use crate::navigation::Navigation;
use crate::planner::Aim;
use crate::scenario::{ControlSettings, Schedule, Sensing};
use crate::units::ARCSEC_PER_RAD;
use nalgebra::Vector3;

/// The run's clock in ticks (see [`Schedule`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct Clock {
    pub(super) total_ticks: u64,
    pub(super) control_ticks: u64,
    pub(super) output_ticks: u64,
    pub(super) gyro_ticks: u64,
}

impl Clock {
    pub(super) fn of(s: &Schedule) -> Clock {
        Clock {
            total_ticks: s.total_ticks,
            control_ticks: s.control_ticks,
            output_ticks: s.output_ticks,
            gyro_ticks: s.gyro_ticks,
        }
    }
}

/// What every satellite's chain reads and none changes during a run.
#[derive(Clone, Debug)]
pub(super) struct Shared {
    pub(super) clock: Clock,
    pub(super) relative: RelativeOrbit,
    pub(super) attitude_law: AttitudeLaw,
    pub(super) control: ControlSettings,
    pub(super) sensing: Sensing,
    pub(super) dt_s: f64,
    pub(super) settle_pointing_arcsec: f64,
    pub(super) settle_position_m: f64,
}

/// What a tick's chains read of the formation's world: the frame and the target, and at an
/// output tick the target's elevation.
#[derive(Clone, Copy, Debug)]
pub(super) struct Instant {
    pub(super) frame: Frame,
    pub(super) elevation_rad: Option<f64>,
}

/// The running chain of one satellite.
#[derive(Clone, Debug)]
pub(super) struct SatChain {
    pub(super) state: SatState,
    pub(super) navigation: Option<Box<Navigation>>,
    sensors: IdealSensors,
    estimator: IdealEstimator,
    pub(super) guidance: SatGuidance,
    pub(super) allocator: Allocator,
    actuators: Actuators,
    pub(super) inertia: Inertia,
    mass_kg: f64,
    exhaust_speed_m_s: f64,
    pub(super) propellant_kg: f64,
    held: Actuation,
    force_cmd_h_n: Vector3<f64>,
    demand: Demand,
    pub(super) delta_v_m_s: f64,
    /// The current hold period: its start \[s\], the Δv and propellant spent before it, and
    /// their rates during it, so a sample inside it reads the totals at its own instant.
    hold_start_s: f64,
    hold_start_totals: [f64; 2],
    hold_rates: [f64; 2],
    pub(super) saturated_ticks: u64,
    pub(super) settled_since: Option<u64>,
    pub(super) last_pointing_arcsec: f64,
    pub(super) last_position_m: f64,
    /// The samples of the current block, and their thrusts (the thruster count per sample).
    samples: Vec<Sample>,
    sample_thrusts_n: Vec<f64>,
}

impl SatChain {
    /// A chain at rest in `state` with its stages built.
    pub(super) fn new(
        state: SatState,
        navigation: Option<Box<Navigation>>,
        guidance: SatGuidance,
        allocator: Allocator,
        inertia_kg_m2: [f64; 3],
        mass_kg: f64,
        isp_s: f64,
    ) -> SatChain {
        SatChain {
            state,
            navigation,
            sensors: IdealSensors,
            estimator: IdealEstimator,
            guidance,
            allocator,
            actuators: Actuators,
            inertia: Inertia::new(inertia_kg_m2),
            mass_kg,
            exhaust_speed_m_s: isp_s * G0_M_S2,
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
            samples: Vec::new(),
            sample_thrusts_n: Vec::new(),
        }
    }

    /// Processes ticks `k0..=k1` (see the scheduler's order within a tick), buffering the
    /// samples; `instants[k − k0]` is the LVLH attitude and the target at every tick that runs
    /// the chain or takes a sample. Integrates to the next tick after each but the run's last.
    /// Returns the tick at which the state stopped being finite, if it did.
    pub(super) fn run_block(
        &mut self,
        shared: &Shared,
        instants: &[Option<Instant>],
        k0: u64,
        k1: u64,
    ) -> Result<(), u64> {
        let clock = shared.clock;
        for k in k0..=k1 {
            let tick = Tick {
                index: k,
                t_s: k as f64 * shared.dt_s,
            };
            let last = k == clock.total_ticks;
            if clock.gyro_ticks > 0 && k.is_multiple_of(clock.gyro_ticks) {
                self.navigate(tick);
            }
            if let Some(instant) = &instants[(k - k0) as usize] {
                let q_hn = &instant.frame.q_hn;
                let control_tick = k.is_multiple_of(clock.control_ticks);
                let output_tick = k.is_multiple_of(clock.output_ticks);
                let held_ticks = clock.control_ticks.min(clock.total_ticks - k);
                let desired = self.guidance.step(tick, &instant.frame);
                let q_bh_true = self.state.q_bn * q_hn.conjugate();
                if control_tick {
                    self.control(shared, tick, &desired, q_hn, q_bh_true, held_ticks);
                }
                let aim = instant.frame.target.aim();
                let errors = self.errors(&q_bh_true, &desired, &aim);
                if control_tick || last {
                    self.evaluate(shared, k, errors.0, errors.1);
                }
                if output_tick {
                    let mut sample = self.sample(shared, tick.t_s, &q_bh_true, &desired, errors);
                    sample.target = aim;
                    sample.target_elevation_rad = instant.elevation_rad;
                    self.samples.push(sample);
                    self.sample_thrusts_n
                        .extend_from_slice(self.allocator.thrusts());
                }
            }
            if last {
                break;
            }
            if !self.integrate(shared) {
                return Err(k + 1);
            }
        }
        Ok(())
    }

    /// The current block's samples of this chain, the satellite with index `satellite` in the
    /// mission.
    pub(super) fn block(&self, satellite: usize) -> SatelliteBlock<'_> {
        SatelliteBlock {
            satellite,
            samples: &self.samples,
            thrusts_n: &self.sample_thrusts_n,
            thrusters: self.allocator.thrusts().len(),
        }
    }

    /// Empties the block's buffer (its memory is kept for the next block).
    pub(super) fn clear_buffer(&mut self) {
        self.samples.clear();
        self.sample_thrusts_n.clear();
    }

    /// The end-of-run figures (so far) of satellite `name`; `q_hn_now` is the LVLH attitude now.
    pub(super) fn summary(&self, name: &str, dt_s: f64, q_hn_now: &Quat) -> SatelliteSummary {
        SatelliteSummary {
            name: name.to_string(),
            final_pointing_error_arcsec: self.last_pointing_arcsec,
            final_position_error_m: self.last_position_m,
            delta_v_m_s: self.delta_v_m_s,
            settle_time_s: self.settled_since.map(|k| k as f64 * dt_s),
            torque_saturated_s: self.saturated_ticks as f64 * dt_s,
            final_q_bh: (self.state.q_bn * q_hn_now.conjugate()).with_positive_scalar(),
            estimation: self.navigation.as_ref().map(|n| n.summary()),
            allocation: *self.allocator.stats(),
            propellant_kg: self.propellant_kg,
            final_r_h_m: self.state.r_h_m,
        }
    }

    /// Sensors and filter: one epoch, at a gyro tick.
    pub(super) fn navigate(&mut self, tick: Tick) {
        if let Some(n) = self.navigation.as_mut() {
            n.step(tick, &self.state);
        }
    }

    /// One control period from `tick`, held for `held_ticks`: navigation estimate → position
    /// and attitude laws → allocation → actuators, and the propellant and Δv it costs.
    pub(super) fn control(
        &mut self,
        shared: &Shared,
        tick: Tick,
        desired: &Desired,
        q_hn: &Quat,
        q_bh_true: Quat,
        held_ticks: u64,
    ) {
        let c = &shared.control;
        // Read: what the controllers see.
        let nav = match (&self.navigation, shared.sensing) {
            (Some(n), Sensing::Estimated) => {
                let mut e = n.estimate(&self.state, tick.t_s);
                if c.compensate_gyro_lag {
                    e.omega_bn_b += desired.alpha_bn_b * n.rate_age_s(tick.t_s);
                }
                e
            }
            _ => {
                let meas = self.sensors.step(tick, &self.state);
                self.estimator.step(tick, &meas)
            }
        };
        // Compute: the laws, then the split between wheels and thrusters.
        let (cmd, torque_saturated) = self.laws(shared, &nav, desired, q_hn);
        let wheels = match c.attitude_actuator {
            AttitudeActuator::Wheels => cmd.torque_b_nm,
            AttitudeActuator::Thrusters => Vector3::zeros(),
        };
        self.demand = Demand {
            force_b_n: cmd.force_b_n,
            torque_b_nm: cmd.torque_b_nm - wheels,
            wheels: None,
        };
        let thrust = self.allocator.step(tick, &self.demand);
        self.held = self.actuators.step(
            tick,
            &ActuatorInput {
                allocation: Allocation {
                    force_b_n: thrust.force_b_n,
                    torque_b_nm: thrust.torque_b_nm + wheels,
                },
                q_bh_true,
                mass_kg: self.mass_kg,
            },
        );
        // Write: what the period costs. ṁ = −Σf / (Isp g0), the mass at the period's start held.
        let hold_s = held_ticks as f64 * shared.dt_s;
        let flow = self.allocator.thrusts().iter().sum::<f64>() / self.exhaust_speed_m_s;
        self.hold_start_s = tick.t_s;
        self.hold_start_totals = [self.delta_v_m_s, self.propellant_kg];
        self.hold_rates = [self.held.accel_h_m_s2.norm(), flow];
        self.delta_v_m_s += self.hold_rates[0] * hold_s;
        let used = flow * hold_s;
        self.propellant_kg += used;
        self.mass_kg -= used;
        if torque_saturated {
            self.saturated_ticks += held_ticks;
        }
    }

    /// Position and attitude laws: the demand in body axes (through the attitude the
    /// controllers see) and whether the torque saturated; the LVLH force demand is kept for the
    /// record.
    fn laws(
        &mut self,
        shared: &Shared,
        nav: &NavState,
        desired: &Desired,
        q_hn: &Quat,
    ) -> (Demand, bool) {
        let c = &shared.control;
        let force_h = if c.position {
            control::position_law(
                &shared.relative,
                c.k1,
                c.k2,
                &nav.r_h_m,
                &nav.v_h_m_s,
                desired,
            ) * self.mass_kg
        } else {
            Vector3::zeros()
        };
        self.force_cmd_h_n = force_h;
        let (torque, saturated) = if c.attitude {
            let t = shared
                .attitude_law
                .torque(&self.inertia, &nav.q_bn, &nav.omega_bn_b, desired);
            (t.torque_b_nm, t.saturated)
        } else {
            (Vector3::zeros(), false)
        };
        let q_bh_est = nav.q_bn * q_hn.conjugate();
        let demand = Demand {
            force_b_n: q_bh_est.transform(&force_h),
            torque_b_nm: torque,
            wheels: None,
        };
        (demand, saturated)
    }

    /// Pointing error \[arcsec\] and position error \[m\] of the true state (attitude `q_bh`
    /// relative to LVLH) against `desired`.
    pub(super) fn errors(&self, q_bh: &Quat, desired: &Desired, target: &Aim) -> (f64, f64) {
        let boresight_h = q_bh.transform_inverse(&Vector3::z());
        let pointing =
            angle_between(&boresight_h, &target.line_of_sight(&self.state.r_h_m)) * ARCSEC_PER_RAD;
        (pointing, (self.state.r_h_m - desired.r_h_m).norm())
    }

    /// The metrics at an evaluation (a control tick or the last): the last errors, and the
    /// settle time's bookkeeping.
    pub(super) fn evaluate(&mut self, shared: &Shared, k: u64, pointing: f64, position: f64) {
        let c = &shared.control;
        self.last_pointing_arcsec = pointing;
        self.last_position_m = position;
        let ok = (!c.attitude || pointing <= shared.settle_pointing_arcsec)
            && (!c.position || position <= shared.settle_position_m)
            && (c.attitude || c.position);
        if !ok {
            self.settled_since = None;
        } else if self.settled_since.is_none() {
            self.settled_since = Some(k);
        }
    }

    /// The sample at `t_s`.
    pub(super) fn sample(
        &self,
        shared: &Shared,
        t_s: f64,
        q_bh_true: &Quat,
        desired: &Desired,
        (pointing, position): (f64, f64),
    ) -> Sample {
        let e = self
            .navigation
            .as_ref()
            .map(|n| *n.errors())
            .unwrap_or_default();
        let (q_e, _, w_e) =
            control::tracking_error(&self.state.q_bn, &self.state.omega_bn_b, desired);
        let into_hold = t_s - self.hold_start_s;
        let [dv0, prop0] = self.hold_start_totals;
        Sample {
            t_s,
            r_h_m: self.state.r_h_m,
            v_h_m_s: self.state.v_h_m_s,
            q_bh: q_bh_true.with_positive_scalar(),
            omega_bn_b: self.state.omega_bn_b,
            pointing_error_arcsec: pointing,
            position_error_m: position,
            force_cmd_h_n: self.force_cmd_h_n,
            torque_b_nm: self.held.torque_b_nm,
            force_cmd_b_n: self.demand.force_b_n,
            torque_cmd_b_nm: self.demand.torque_b_nm,
            est_err_b_rad: e.attitude_error_b_rad,
            sigma_b_rad: e.sigma_b_rad,
            bias_err_b_rad_s: e.bias_error_b_rad_s,
            q_cmd_bh: desired.q_bh.with_positive_scalar(),
            lyapunov: control::lyapunov(
                &self.inertia.moments().into(),
                &shared.attitude_law.kq.into(),
                &q_e,
                &w_e,
            ),
            delta_v_m_s: dv0 + self.hold_rates[0] * into_hold,
            propellant_kg: prop0 + self.hold_rates[1] * into_hold,
            target: Aim::Point(Vector3::zeros()),
            target_elevation_rad: None,
        }
    }

    /// The truth: one RK4 step of `dt` under the held actuation; false if it stopped being
    /// finite.
    pub(super) fn integrate(&mut self, shared: &Shared) -> bool {
        self.state = dynamics::rk4_step(
            &shared.relative,
            &self.inertia,
            &self.state,
            &self.held,
            shared.dt_s,
        );
        self.state.is_finite()
    }
}
