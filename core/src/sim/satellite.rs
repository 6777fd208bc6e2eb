//! One satellite's GN&C chain inside a run: the stages it owns and what it accumulates
//! (settle time, the metrics, the samples; mass, Δv and propellant through its actuators,
//! [`super::actuators`]), stepped by the scheduler in [`super`].
//!
//! Each method is one link of the chain, read → compute → write:
//! [`SatChain::navigate`] (sensors and filter, on the gyro's clock), [`SatChain::control`]
//! (navigation estimate → position and attitude laws → allocation → actuators, at control
//! ticks), [`SatChain::evaluate`] (the metrics), [`SatChain::sample`] (the record) and
//! [`SatChain::integrate`] (the truth, one RK4 step).
//!
//! **Thrust and propellant** (DESIGN.md §4, §9): the force demand m·U (LVLH, eq 36, m the
//! current mass) goes into body axes through the attitude the controllers use (the estimate
//! with `sensing: Estimated`), with the torque demand — the attitude law's when
//! `control.attitude_actuator` is `Thrusters`, zero when wheels deliver it; with wheels the
//! allocator must leave them able to deliver the law's torque (torque-first). The thrusts are
//! body-fixed: the truth turns their force with the true attitude inside every RK4 stage. The
//! actuators turn the allocation into the period's burns — proportional, or pulses centred in
//! the period — and take their propellant off the mass ([`super::actuators`]); a tick that a
//! pulse starts or ends inside is integrated in pieces.
//!
//! **Wheels:** they deliver the law's torque less the thrusters' torque as fired, per axis within
//! `±τ_max` and so that `|h_w| ≤ h_max` (`ḣ_w = −τ_w`, limited in each piece of a step), what a
//! pulse's torque exceeds their limit by made up over the rest of the period
//! ([`super::thrust`]); without attitude control they hold their momentum. Their momentum
//! enters the truth as a gyrostat's ([`crate::dynamics`]), and the law's feed-forward
//! ([`crate::control`]), evaluated for the middle of the held period, with the momentum then at
//! the last period's mean wheel torque. A wheel that cannot deliver its share of the command
//! hands the rest to the thrusters ([`crate::allocation`]), and the period counts as saturated.
//!
//! **Unloading** (`wheels.unload`, [`crate::momentum`]): with the wheels full enough a period
//! is a dump, allocated by the dump's own allocator ([`super::actuators`]); outside a dump the
//! thrusters' torque may reach the wheels only within [`LEAK_FRACTION`] of the dump torque per
//! axis.
//!
//! **Integral action:** the law's integral state is carried from one control instant to the
//! next, frozen until the structure manoeuvre ends (`t < maneuver_s`) and while the torque
//! saturates.
//!
//! **Aim:** with `guidance.aim_from: Position` the desired attitude is aimed from the
//! satellite's (true = navigated) position, velocity and model acceleration `F(X, Ẋ) + a_thrust`
//! ([`crate::aim`]), `a_thrust` the period's delivered thrust: the command's attitude and
//! rate once per control instant (they do not read the acceleration), its angular
//! acceleration with the last period's thrust for the allocation's wheel constraint, and again
//! with this period's after it.
//!
//! **Metrics:** pointing error, the angle between the true boresight `A(q_bh)ᵀ e_z` and the
//! unit line of sight from the true position to the target at that instant (for a star, its
//! direction) \[arcsec\]; position error
//! `|r − X_d(t)|` \[m\]; Δv `Σ |a| · hold` [m/s]; settle time, the first evaluation after which
//! every later one is within the bands of the loops that are on.

use super::actuators::{Actuators, LEAK_FRACTION, within_leak};
use super::record::{Sample, SatelliteBlock, SatelliteSummary, UnloadSummary};
use super::shared::{Instant, Shared};
use super::thrust;
use super::truth::step_truth;
use crate::aim::{Aimed, Aimer};
use crate::allocation::{AllocationStats, Allocator, AttitudeActuator, WheelTorque};
use crate::attitude::{Quat, angle_between};
use crate::chain::{Demand, IdealEstimator, IdealSensors, NavState, Stage, Tick};
use crate::chief::Lvlh;
use crate::control::{self, MidPeriod, TorqueCommand, TrackingError};
use crate::dynamics::{Actuation, Inertia, InertialOffset, SatState, World};
use crate::flight::SatFlight;
use crate::guidance::{AimFrom, Desired, Frame};
use crate::navigation::{NavTruth, Navigation};
use crate::perturbations::Torques;
use crate::planner::Aim;
use crate::scenario::{Mission, Sensing};
use crate::sensors::Sky;
use crate::units::ARCSEC_PER_RAD;
use nalgebra::{Vector2, Vector3};

/// The running chain of one satellite.
#[derive(Clone, Debug)]
pub(super) struct SatChain {
    pub(super) state: SatState,
    pub(super) navigation: Option<Box<Navigation>>,
    sensors: IdealSensors,
    estimator: IdealEstimator,
    pub(super) guidance: SatFlight,
    aimer: Aimer,
    /// The thrusters, the wheels and what they have spent.
    actuators: Actuators,
    pub(super) inertia: Inertia,
    /// `c_d a` [m²] (divided by the mass for drag).
    drag_area_m2: f64,
    /// The disturbance torques that act on it.
    torques: Torques,
    /// The offset from the chief in N, the truth of record with an integrated chief.
    offset_n: Option<InertialOffset>,
    /// The torque applied at the period's start (thrusters' mean and wheels') [N·m].
    applied_torque_b_nm: Vector3<f64>,
    /// The attitude law's integral state \[rad\] and the last control instant's desired
    /// motion (for the mid-period feed-forward).
    integral_rad: Vector3<f64>,
    mid_period: MidPeriod,
    /// The acceleration U the position law commands, LVLH [m/s²] (held).
    accel_cmd_h: Vector3<f64>,
    /// The thrust acceleration the current period delivers on average, LVLH through the
    /// attitude the controllers saw [m/s²]: what aiming from the position feeds forward.
    thrust_accel_h: Vector3<f64>,
    /// Δv at the first control instant after the manoeuvre, and when [m/s, s].
    delta_v_after_maneuver: Option<(f64, f64)>,
    force_cmd_h_n: Vector3<f64>,
    demand: Demand,
    pub(super) saturated_ticks: u64,
    pub(super) settled_since: Option<u64>,
    pub(super) last_pointing_arcsec: f64,
    pub(super) last_position_m: f64,
    /// The time of the last evaluation \[s\].
    last_t_s: f64,
    /// The samples of the current block, and their thrusts (the thruster count per sample).
    samples: Vec<Sample>,
    sample_thrusts_n: Vec<f64>,
    /// The pointing error across the boresight at the last control instants (a ring) \[rad\].
    rpe_ring: Vec<Vector2<f64>>,
    rpe_next: usize,
}

impl SatChain {
    /// A chain at rest in `state` with its stages built for satellite `index` of `mission`
    /// (its inertia, mass, propellant, drag area and disturbance torques; the wheels' initial
    /// momentum); `offset_n` is the inertial offset from an integrated chief.
    pub(super) fn new(
        state: SatState,
        navigation: Option<Box<Navigation>>,
        guidance: SatFlight,
        allocator: Allocator,
        mission: &Mission,
        index: usize,
        offset_n: Option<InertialOffset>,
    ) -> SatChain {
        let body = &mission.satellites[index];
        let wheel_h_b_nms = Vector3::from(mission.wheels.initial_momentum_nms);
        let actuators = Actuators::new(
            allocator,
            body.mass_kg,
            body.isp_s,
            body.propellant(),
            wheel_h_b_nms,
        );
        SatChain {
            state,
            navigation,
            sensors: IdealSensors,
            estimator: IdealEstimator,
            guidance,
            aimer: Aimer::default(),
            actuators,
            inertia: Inertia::new(body.inertia_kg_m2),
            drag_area_m2: body.drag_coefficient * body.drag_area_m2,
            torques: mission.torques_on(body),
            offset_n,
            applied_torque_b_nm: Vector3::zeros(),
            integral_rad: Vector3::zeros(),
            mid_period: MidPeriod::default(),
            accel_cmd_h: Vector3::zeros(),
            thrust_accel_h: Vector3::zeros(),
            delta_v_after_maneuver: None,
            force_cmd_h_n: Vector3::zeros(),
            demand: Demand::default(),
            saturated_ticks: 0,
            settled_since: None,
            last_pointing_arcsec: 0.0,
            last_position_m: 0.0,
            last_t_s: 0.0,
            samples: Vec::new(),
            sample_thrusts_n: Vec::new(),
            rpe_ring: Vec::new(),
            rpe_next: 0,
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
            let instant = instants[(k - k0) as usize].as_ref();
            if clock.gyro_ticks > 0 && k.is_multiple_of(clock.gyro_ticks) {
                self.navigate(shared, tick, instant);
            }
            if let (Some(offset), Some(i)) = (&self.offset_n, instant) {
                [self.state.r_h_m, self.state.v_h_m_s] = i.lvlh.to_lvlh(&offset[0], &offset[1]);
            }
            let control_tick = k.is_multiple_of(clock.control_ticks);
            let output_tick = k.is_multiple_of(clock.output_ticks);
            if let Some(instant) = instant.filter(|_| control_tick || output_tick || last) {
                let q_hn = &instant.frame.q_hn;
                let held_ticks = clock.control_ticks.min(clock.total_ticks - k);
                let guided = self.guidance.step(tick, &instant.frame);
                let q_bh_true = self.state.q_bn * q_hn.conjugate();
                let desired = if control_tick {
                    self.control(shared, tick, &guided, &instant.frame, held_ticks)
                } else {
                    let free_h = shared.free_acceleration_h(
                        &instant.frame,
                        &self.state.r_h_m,
                        &self.state.v_h_m_s,
                    );
                    self.aim(shared, tick.t_s, &instant.frame, &guided, false)
                        .map_or(guided, |a| self.aimed_with(&a, &free_h))
                };
                let aim = instant.frame.target.aim();
                let (errors, across) = self.errors(&q_bh_true, &desired, &aim);
                if control_tick || last {
                    self.evaluate(shared, k, errors.0, errors.1);
                }
                if control_tick {
                    self.remember_pointing(shared, across);
                }
                if output_tick {
                    let mut sample = self.sample(shared, tick.t_s, &q_bh_true, &desired, errors);
                    sample.pointing_rpe_arcsec = self.relative_error(shared, &across);
                    sample.target = aim;
                    sample.target_index = instant.target_index;
                    sample.target_elevation_rad = instant.elevation_rad;
                    sample.trackers_unavailable =
                        self.trackers_unavailable(shared, tick.t_s, instant);
                    self.samples.push(sample);
                    self.sample_thrusts_n
                        .extend_from_slice(&self.actuators.recorded_thrust_n);
                }
            }
            if last {
                break;
            }
            if !self.integrate(shared, tick.t_s, instant) {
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
            thrusters: self.actuators.allocator.thrusts().len(),
        }
    }

    /// Empties the block's buffer (its memory is kept for the next block).
    pub(super) fn clear_buffer(&mut self) {
        self.samples.clear();
        self.sample_thrusts_n.clear();
    }

    /// The end-of-run figures (so far) of satellite `name`; `lvlh_now` is the LVLH frame now.
    pub(super) fn summary(&self, name: &str, shared: &Shared, lvlh_now: &Lvlh) -> SatelliteSummary {
        let dt_s = shared.dt_s;
        let q_hn_now = lvlh_now.q_hn();
        let final_r_h_m = match &self.offset_n {
            Some(o) => lvlh_now.to_lvlh(&o[0], &o[1])[0],
            None => self.state.r_h_m,
        };
        SatelliteSummary {
            name: name.to_string(),
            final_pointing_error_arcsec: self.last_pointing_arcsec,
            final_position_error_m: self.last_position_m,
            delta_v_m_s: self.actuators.delta_v_m_s,
            settle_time_s: self.settled_since.map(|k| k as f64 * dt_s),
            torque_saturated_s: self.saturated_ticks as f64 * dt_s,
            final_q_bh: (self.state.q_bn * q_hn_now.conjugate()).with_positive_scalar(),
            estimation: self.navigation.as_ref().map(|n| n.summary()),
            allocation: {
                let mut a = *self.actuators.allocator.stats();
                a.add_difference(&self.actuators.dump_stats, &AllocationStats::default());
                a
            },
            propellant_kg: self.actuators.propellant_kg,
            final_r_h_m,
            station_keeping_m_s_per_orbit: self.station_keeping(shared),
            max_wheel_momentum_nms: self.actuators.max_wheel_h_nms,
            propellant_exhausted_s: self.actuators.propellant_exhausted_s,
            pulses: self.actuators.pulses.clone(),
            unload: shared.unload.map(|_| UnloadSummary {
                episodes: self.actuators.unloader.episodes(),
                ..self.actuators.unload_cost
            }),
        }
    }

    /// Δv spent after the manoeuvre per orbit period [m/s], from the first control instant
    /// after it to the last instant processed.
    fn station_keeping(&self, shared: &Shared) -> Option<f64> {
        let (dv0, t0) = self.delta_v_after_maneuver?;
        let t1 = self.last_t_s;
        (t1 > t0).then(|| {
            (self.actuators.delta_v_m_s - dv0) / (t1 - t0) * shared.chief.orbit().period_s()
        })
    }

    /// Sensors and filter: one epoch, at a gyro tick; `instant` is the tick's frame if the
    /// scheduler prepared one.
    pub(super) fn navigate(&mut self, shared: &Shared, tick: Tick, instant: Option<&Instant>) {
        let Some(n) = self.navigation.as_ref() else {
            return;
        };
        let sky = if n.sky_needed(tick.index) {
            self.sky(shared, tick.t_s, instant)
        } else {
            None
        };
        let input = NavTruth {
            state: self.state,
            sky,
        };
        if let Some(n) = self.navigation.as_mut() {
            n.step(tick, &input);
        }
    }

    /// The Sun's direction and the satellite's true position in N at `t_s` (the chief's
    /// position plus `dcm_nh · r_h`, or the integrated offset), when a tracker has an
    /// exclusion; `instant` is the tick's frame if prepared (always, with an integrated chief).
    fn sky(&self, shared: &Shared, t_s: f64, instant: Option<&Instant>) -> Option<Sky> {
        let epoch = shared.sky_epoch.as_ref()?;
        let r_sat_n = match (&self.offset_n, instant) {
            (Some(offset), Some(i)) => i.lvlh.chief.r_n_m + offset[0],
            _ => {
                let lvlh = match instant {
                    Some(i) => i.lvlh,
                    None => shared.path.lvlh(t_s),
                };
                lvlh.chief.r_n_m + lvlh.dcm_nh * self.state.r_h_m
            }
        };
        Some(Sky {
            sun_n: epoch.sun_direction_n(t_s),
            r_sat_n,
        })
    }

    /// The trackers unavailable at `t_s` (bit j for tracker j: an outage or an exclusion);
    /// 0 without sensors.
    fn trackers_unavailable(&self, shared: &Shared, t_s: f64, instant: &Instant) -> u32 {
        match &self.navigation {
            Some(n) if n.can_be_unavailable() => {
                let sky = if n.has_exclusion() {
                    self.sky(shared, t_s, Some(instant))
                } else {
                    None
                };
                n.unavailable(t_s, sky.as_ref())
            }
            _ => 0,
        }
    }

    /// One control period from `tick`, held for `held_ticks`: navigation estimate → position
    /// law → aim → attitude law → allocation → actuators, and the propellant and Δv it costs.
    /// Returns the attitude command flown (aimed as `guidance.aim_from` says).
    pub(super) fn control(
        &mut self,
        shared: &Shared,
        tick: Tick,
        guided: &Desired,
        frame: &Frame,
        held_ticks: u64,
    ) -> Desired {
        let c = &shared.control;
        // Read: what the controllers see.
        let nav = match (&self.navigation, shared.sensing) {
            (Some(n), Sensing::Estimated) => {
                let mut e = n.estimate(&self.state, tick.t_s);
                if c.compensate_gyro_lag {
                    e.omega_bn_b += guided.alpha_bn_b * n.rate_age_s(tick.t_s);
                }
                e
            }
            _ => {
                let meas = self.sensors.step(tick, &self.state);
                self.estimator.step(tick, &meas)
            }
        };
        // Compute: the laws, then the split between wheels and thrusters. The model's
        // acceleration once for the position law and the aim: navigation knows the position
        // and velocity exactly, so they are the state the aim reads.
        debug_assert!((nav.r_h_m, nav.v_h_m_s) == (self.state.r_h_m, self.state.v_h_m_s));
        let free_h = shared.free_acceleration_h(frame, &nav.r_h_m, &nav.v_h_m_s);
        self.accel_cmd_h = if c.position {
            control::position_law(&free_h, c.k1, c.k2, &nav.r_h_m, &nav.v_h_m_s, guided)
        } else {
            Vector3::zeros()
        };
        // Aimed with the last period's thrust for the allocation's wheel constraint, then
        // again with this period's, which is the acceleration the satellite will have.
        // The aim's attitude and rate are computed once; only its acceleration reads the
        // thrust.
        let aimed = self.aim(shared, tick.t_s, frame, guided, true);
        let first = aimed
            .as_ref()
            .map_or(*guided, |a| self.aimed_with(a, &free_h));
        let hold_s = held_ticks as f64 * shared.dt_s;
        let period = (tick.t_s, hold_s);
        // The tracking error reads the command's attitude and rate only: one for both of the
        // control instant's accelerations.
        let error = control::tracking_error(&nav.q_bn, &nav.omega_bn_b, &first);
        let (cmd, first_torque) = self.laws(shared, &nav, (&first, &error), &frame.q_hn, period);
        // The wheels deliver the attitude law's torque; without attitude control they hold
        // their momentum.
        let wheels = (c.attitude && c.attitude_actuator == AttitudeActuator::Wheels).then(|| {
            let limits = (shared.wheel_max_torque_nm, shared.wheel_max_momentum_nms);
            let (min, max) = self.actuators.wheel_range(limits, shared.dt_s, hold_s);
            WheelTorque {
                command_b_nm: cmd.torque_b_nm,
                min_b_nm: min,
                max_b_nm: max,
            }
        });
        // With the wheels full enough, the thrusters are asked for a dump torque.
        let dump = match (&wheels, &shared.unload) {
            (Some(_), Some(u)) if self.actuators.propellant_exhausted_s.is_none() => self
                .actuators
                .unloader
                .update(u, &self.actuators.wheel_h_b_nms),
            _ => {
                // Without propellant no dump can be delivered.
                self.actuators.unloader.cancel();
                None
            }
        };
        self.demand = Demand {
            force_b_n: cmd.force_b_n,
            torque_b_nm: match (&wheels, dump) {
                (None, _) => cmd.torque_b_nm,
                (Some(_), dump) => dump.unwrap_or_default(),
            },
            wheels,
        };
        let allocated = match dump {
            Some(_) => self.actuators.allocate_dump(tick, hold_s, &self.demand),
            None => {
                // Outside a dump the thrusters' torque may reach the wheels only within a
                // fraction of the dump torque, so that they cannot fill them faster than a dump
                // empties them.
                self.actuators.dumped = false;
                let ordinary = Demand {
                    wheels: match (wheels, &shared.unload) {
                        (Some(w), Some(u)) => Some(within_leak(&w, u.torque_nm * LEAK_FRACTION)),
                        (w, _) => w,
                    },
                    ..self.demand
                };
                self.actuators.allocator.step(tick, &ordinary)
            }
        };
        // Write: the period's burns and what they cost; the wheels take up the thrusters'
        // torque as fired.
        let control_period_s = shared.clock.control_ticks as f64 * shared.dt_s;
        self.actuators
            .plan_burns(shared.min_on_s, control_period_s, tick.t_s, hold_s);
        let [thrusters_force, thrusters_torque] = self.actuators.mean_thrust(hold_s);
        let q_bh_est = nav.q_bn * frame.q_hn.conjugate();
        self.thrust_accel_h =
            q_bh_est.transform_inverse(&thrusters_force) * self.actuators.inv_mass_kg;
        let (desired, torque) = if let Some(aimed) = &aimed {
            let desired = self.aimed_with(aimed, &free_h);
            let t = self.attitude_law(shared, &nav, (&desired, &error), tick.t_s, hold_s);
            self.demand.wheels = wheels.map(|w| WheelTorque {
                command_b_nm: t.torque_b_nm,
                ..w
            });
            (desired, t)
        } else {
            (first, first_torque)
        };
        self.integral_rad = torque.integral_rad;
        self.mid_period.remember(&desired, tick.t_s);
        self.actuators.wheel_cmd_b_nm = match &self.demand.wheels {
            Some(w) => thrust::spread_wheel_torque(
                &mut self.actuators.burns,
                &w.command_b_nm,
                &thrusters_torque,
                (&w.min_b_nm, &w.max_b_nm),
                hold_s,
                &mut self.actuators.wheel_scratch,
            ),
            None => {
                self.actuators
                    .burns
                    .iter_mut()
                    .for_each(|b| b.wheel_b_nm = Vector3::zeros());
                Vector3::zeros()
            }
        };
        self.applied_torque_b_nm = thrusters_torque + self.actuators.wheel_cmd_b_nm;
        // A wheel that cannot deliver its share leaves the torque short, as a saturated law
        // does.
        if torque.saturated || allocated.wheels_overloaded {
            self.saturated_ticks += held_ticks;
        }
        if self.delta_v_after_maneuver.is_none() && tick.t_s >= shared.maneuver_s {
            self.delta_v_after_maneuver = Some((self.actuators.delta_v_m_s, tick.t_s));
        }
        desired
    }

    /// Guidance's command aimed as `guidance.aim_from` says, before the acceleration is
    /// known: from the satellite's position and velocity ([`Aimer::orient`]); `None` to fly it
    /// as guided. `keep` (at control instants) makes it the aim's new state.
    fn aim(
        &mut self,
        shared: &Shared,
        t_s: f64,
        frame: &Frame,
        guided: &Desired,
        keep: bool,
    ) -> Option<Aimed> {
        if !self.guidance.aims(t_s) {
            // Holding or slewing between a timeline's entries: flown as guided, and aimed
            // afresh from the next entry on.
            self.aimer = Aimer::default();
            return None;
        }
        (shared.aim_from == AimFrom::Position && shared.control.attitude).then(|| {
            let r_v = [self.state.r_h_m, self.state.v_h_m_s];
            self.aimer.orient(
                t_s,
                guided,
                &frame.q_hn,
                &frame.motion,
                &frame.target,
                &r_v,
                keep,
            )
        })
    }

    /// The aimed command with the model acceleration `F(X, Ẋ) + a_thrust`, `a_thrust` the thrust
    /// acceleration of the current period (the commanded U can be far beyond what saturated
    /// thrusters give); `free_h` is the model's thrust-free acceleration at the satellite's
    /// state ([`Shared::free_acceleration_h`]).
    fn aimed_with(&self, aimed: &Aimed, free_h: &Vector3<f64>) -> Desired {
        aimed.desired(&(free_h + self.thrust_accel_h))
    }

    /// The demand in body axes: the force m·U through the attitude the controllers see, and
    /// the attitude law's torque (for a period of `hold_s` from `t_s`); the LVLH force demand is
    /// kept for the record.
    fn laws(
        &mut self,
        shared: &Shared,
        nav: &NavState,
        desired: (&Desired, &TrackingError),
        q_hn: &Quat,
        (t_s, hold_s): (f64, f64),
    ) -> (Demand, TorqueCommand) {
        let force_h = self.accel_cmd_h * self.actuators.mass_kg;
        self.force_cmd_h_n = force_h;
        let torque = self.attitude_law(shared, nav, desired, t_s, hold_s);
        let q_bh_est = nav.q_bn * q_hn.conjugate();
        let demand = Demand {
            force_b_n: q_bh_est.transform(&force_h),
            torque_b_nm: torque.torque_b_nm,
            wheels: None,
        };
        (demand, torque)
    }

    /// The attitude law's torque [N·m] against `desired` for a period of `hold_s` from `t_s`:
    /// the feed-forward for the period's middle, the integral updated over the period unless
    /// the manoeuvre is still under way (zero without attitude control).
    fn attitude_law(
        &self,
        shared: &Shared,
        nav: &NavState,
        (desired, error): (&Desired, &TrackingError),
        t_s: f64,
        hold_s: f64,
    ) -> TorqueCommand {
        if !shared.control.attitude {
            return TorqueCommand {
                torque_b_nm: Vector3::zeros(),
                saturated: false,
                integral_rad: self.integral_rad,
            };
        }
        // The wheels' momentum in the middle of the period, at the last period's wheel torque.
        let wheel_h_mid =
            self.actuators.wheel_h_b_nms - self.actuators.wheel_cmd_b_nm * (0.5 * hold_s);
        let ff = self
            .mid_period
            .feedforward(desired, t_s, hold_s, wheel_h_mid);
        // Frozen during the manoeuvre and outside a timeline's entries: a turn's transient
        // error is not a bias to learn.
        let integrate_s = if t_s >= shared.maneuver_s && self.guidance.integrates(t_s) {
            hold_s
        } else {
            0.0
        };
        shared.attitude_law.torque_on(
            &self.inertia,
            &nav.omega_bn_b,
            error,
            &ff,
            &self.integral_rad,
            integrate_s,
        )
    }

    /// Pointing error \[arcsec\] and position error \[m\] of the true state (attitude `q_bh`
    /// relative to LVLH) against `desired`, and the pointing error as a rotation across the
    /// boresight, body (x, y) \[rad\]: its angle about the axis that turns the boresight onto
    /// the line of sight.
    pub(super) fn errors(
        &self,
        q_bh: &Quat,
        desired: &Desired,
        target: &Aim,
    ) -> ((f64, f64), Vector2<f64>) {
        let boresight_h = q_bh.transform_inverse(&Vector3::z());
        let los_h = target.line_of_sight(&self.state.r_h_m);
        let angle = angle_between(&boresight_h, &los_h);
        let axis = boresight_h.cross(&los_h);
        let sine = axis.norm();
        let across = if sine == 0.0 {
            Vector2::zeros()
        } else {
            let v = q_bh.transform(&(axis * (angle / sine)));
            Vector2::new(v.x, v.y)
        };
        let position = (self.state.r_h_m - desired.r_h_m).norm();
        ((angle * ARCSEC_PER_RAD, position), across)
    }

    /// Keeps the pointing error of a control instant for the relative error's window.
    fn remember_pointing(&mut self, shared: &Shared, across: Vector2<f64>) {
        let n = shared.rpe_window_controls;
        if self.rpe_ring.len() < n {
            self.rpe_ring.push(across);
        } else {
            self.rpe_ring[self.rpe_next] = across;
        }
        self.rpe_next = (self.rpe_next + 1) % n;
    }

    /// The relative performance error now \[arcsec\]: the pointing error `across` minus its
    /// mean over the window's control instants (`None` until the window is full).
    fn relative_error(&self, shared: &Shared, across: &Vector2<f64>) -> Option<f64> {
        let n = shared.rpe_window_controls;
        (self.rpe_ring.len() == n).then(|| {
            let mean = self.rpe_ring.iter().sum::<Vector2<f64>>() / n as f64;
            (across - mean).norm() * ARCSEC_PER_RAD
        })
    }

    /// The metrics at an evaluation (a control tick or the last): the last errors, and the
    /// settle time's bookkeeping.
    pub(super) fn evaluate(&mut self, shared: &Shared, k: u64, pointing: f64, position: f64) {
        let c = &shared.control;
        self.last_pointing_arcsec = pointing;
        self.last_position_m = position;
        self.last_t_s = k as f64 * shared.dt_s;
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
        let [dv0, prop0] = self.actuators.hold_start_totals;
        let spent = self.actuators.delivered(t_s - self.actuators.hold_start_s);
        Sample {
            t_s,
            r_h_m: self.state.r_h_m,
            v_h_m_s: self.state.v_h_m_s,
            q_bh: q_bh_true.with_positive_scalar(),
            omega_bn_b: self.state.omega_bn_b,
            pointing_error_arcsec: pointing,
            position_error_m: position,
            force_cmd_h_n: self.force_cmd_h_n,
            torque_b_nm: self.applied_torque_b_nm,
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
            delta_v_m_s: dv0 + spent.delta_v_m_s,
            propellant_kg: prop0 + spent.propellant_kg,
            target: Aim::Point(Vector3::zeros()),
            target_index: 0,
            target_elevation_rad: None,
            wheel_momentum_b_nms: self.actuators.wheel_h_b_nms,
            pointing_rpe_arcsec: None,
            trackers_unavailable: 0,
            unloading: self.actuators.unloader.dumping(),
        }
    }

    /// The truth from `t_s` to the next tick under the period's burns and the wheels' torque
    /// (a tick a burn ends inside in pieces); `instant` is this tick's world (needed with an
    /// integrated chief or the magnetic torque). False if the state stopped being finite.
    pub(super) fn integrate(
        &mut self,
        shared: &Shared,
        t_s: f64,
        instant: Option<&Instant>,
    ) -> bool {
        let dt = shared.dt_s;
        let h_max = shared.wheel_max_momentum_nms;
        let into0 = t_s - self.actuators.hold_start_s;
        let ballistic = self.drag_area_m2 / self.actuators.mass_kg;
        let inertia = self.inertia;
        let world = World {
            relative: &shared.relative,
            chief: &shared.chief,
            inertia: &inertia,
            torques: self.torques,
            field_n_t: instant.map_or_else(Vector3::zeros, |i| i.field_n_t),
            mass_kg: self.actuators.mass_kg,
            ballistic_m2_kg: ballistic,
        };
        let mut chief = instant.map(|i| i.lvlh.chief);
        let mut from = 0.0;
        let mut next = self.actuators.burns.iter().position(|b| b.until_s > into0);
        while from < dt {
            let burn = next.and_then(|i| self.actuators.burns.get(i)).copied();
            next = next.map(|i| i + 1);
            let to = burn.map_or(dt, |b| (b.until_s - into0).min(dt));
            let h = to - from;
            if h > 1e-9 * dt {
                // The wheels' torque in this piece, within what fills them to ±h_max.
                let hw = self.actuators.wheel_h_b_nms;
                let wheel = burn
                    .map_or(self.actuators.wheel_cmd_b_nm, |b| b.wheel_b_nm)
                    .zip_map(&hw, |tau, hw| tau.clamp((hw - h_max) / h, (hw + h_max) / h));
                let u = match burn {
                    Some(b) => Actuation {
                        force_b_n: b.force_b_n,
                        inv_mass_kg: self.actuators.inv_mass_kg,
                        torque_b_nm: b.torque_b_nm + wheel,
                        wheel_h_b_nms: hw,
                        wheel_h_rate_b_nm: -wheel,
                    },
                    None => Actuation {
                        torque_b_nm: wheel,
                        wheel_h_b_nms: hw,
                        wheel_h_rate_b_nm: -wheel,
                        ..Actuation::default()
                    },
                };
                // The formation's frames are those of the whole tick.
                let frames = instant
                    .and_then(|i| i.stage_frames.as_ref())
                    .filter(|_| from == 0.0 && to == dt);
                step_truth(
                    &mut self.state,
                    self.offset_n.as_mut(),
                    &world,
                    chief.as_mut(),
                    &u,
                    (t_s + from, h),
                    frames,
                );
                self.actuators.wheel_h_b_nms -= wheel * h;
            }
            from = to;
        }
        self.actuators.max_wheel_h_nms = self
            .actuators
            .max_wheel_h_nms
            .max(self.actuators.wheel_h_b_nms.amax());
        self.state.is_finite()
            && self
                .offset_n
                .is_none_or(|o| o.iter().all(|v| v.iter().all(|c| c.is_finite())))
    }
}
