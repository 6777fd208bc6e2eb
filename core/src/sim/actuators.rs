//! One satellite's actuators (DESIGN.md §4, §9, §10): its body-fixed thrusters as allocated
//! (proportional or in pulses), the propellant they burn and the Δv they give, its reaction
//! wheels within their torque and momentum limits, and the momentum dumps that unload them.
//!
//! **Frames and units.** Body axes; forces \[N\], torques [N·m], the wheels' momentum [N·m·s],
//! masses \[kg\], times from the period's start \[s\].
//!
//! **Thrust and propellant.** The thrusts are body-fixed. Proportional thrusters hold the
//! allocated `f` for the control period; with `thrusters_pulse` each fires a whole number of
//! `t_min` at full thrust, centred in the period, carrying what rounding dropped into the next
//! ([`super::thrust`]). Propellant `∫ Σ thrust / (I_sp g0)` is taken off the mass at the
//! period's start (the mass is held over the period; the inertia is not changed); when
//! `propellant_kg` is spent the thrust stops there, and every thruster stays off. Δv is
//! `Σ |F|/m · dt` over the burns.
//!
//! **Wheels.** Each axis can deliver `±τ_max`, and over a period of `T` no more than fills it to
//! `±h_max` (`ḣ_w = −τ_w`): `[clamp((h − h_max)/T, −τ_max, 0), clamp((h + h_max)/T, 0, τ_max)]`.
//!
//! **Unloading** (`wheels.unload`, [`crate::momentum`]): during a dump the thrusters are asked
//! for the dump torque by an allocator of their own that weighs a torque error
//! [`DUMP_PRIORITY`] times more (its fuel price and regularization scaled alike: the mission's
//! problem with the force weighted that much less, with the mission's conditioning) and is
//! handed a force demand no larger than all the thrusters together give, so
//! the dump comes before force; it solves each dump period without the dump too, and the
//! difference in thrust and force is the dump's propellant and Δv. Outside a dump the
//! thrusters' torque may reach the wheels only within [`LEAK_FRACTION`] of the dump torque per
//! axis, so that they cannot fill them faster than a dump empties them.
//!
//! **Limits.** The thrust of a piece is constant (no rise or tail-off of a pulse); the centre
//! of mass and the inertia do not move as propellant is burnt.

use super::record::{PulseCount, UnloadSummary};
use super::thrust::{self, Burn};
use crate::allocation::{
    AllocationResult, AllocationStats, AllocationWeights, Allocator, G0_M_S2, WheelTorque,
};
use crate::chain::{Demand, Stage, Tick};
use crate::momentum::Unloader;
use nalgebra::Vector3;

/// One satellite's actuators and what they have spent: the allocator of record and the dumps'
/// own, the period's burns and the wheels' torque under them, the wheels' momentum, the mass,
/// the propellant and the Δv.
#[derive(Clone, Debug)]
pub(super) struct Actuators {
    pub(super) allocator: Allocator,
    pub(super) mass_kg: f64,
    exhaust_speed_m_s: f64,
    /// Propellant burned so far, and on board at the start \[kg\].
    pub(super) propellant_kg: f64,
    propellant_capacity_kg: f64,
    pub(super) propellant_exhausted_s: Option<f64>,
    /// The period's thrust, piece by piece; the wheels' torque and 1/mass over it.
    pub(super) burns: Vec<Burn>,
    pub(super) wheel_cmd_b_nm: Vector3<f64>,
    pub(super) inv_mass_kg: f64,
    pub(super) wheel_h_b_nms: Vector3<f64>,
    pub(super) max_wheel_h_nms: f64,
    /// The thrusts recorded at samples: the period's mean thrust of each thruster \[N\].
    pub(super) recorded_thrust_n: Vec<f64>,
    pub(super) pulses: Vec<PulseCount>,
    /// The period's pulse on-times and their thrusters (kept to reuse its memory).
    pulse_ends: Vec<(f64, usize)>,
    /// Each thruster's on-time that rounding dropped, carried into the next period \[s\].
    pulse_remainder_s: Vec<f64>,
    /// Scratch for the wheels' torque under the pulses.
    pub(super) wheel_scratch: Vec<f64>,
    /// The dump's state, what the dumps cost beyond the same periods' allocation without
    /// them, the dump periods' allocator, and whether this period is one.
    pub(super) unloader: Unloader,
    pub(super) unload_cost: UnloadSummary,
    dumper: Option<Box<Allocator>>,
    pub(super) dumped: bool,
    /// The dump periods' allocations, counted as the allocator of record counts the others.
    pub(super) dump_stats: AllocationStats,
    pub(super) delta_v_m_s: f64,
    /// The current hold period: its start \[s\], the Δv and propellant spent before it, and
    /// their rates during it, so a sample inside it reads the totals at its own instant.
    pub(super) hold_start_s: f64,
    pub(super) hold_start_totals: [f64; 2],
}

impl Actuators {
    /// Actuators at rest: `allocator` for the thrusters, a satellite of `mass_kg` with
    /// thrusters of `isp_s` and `propellant_capacity_kg` on board, the wheels at
    /// `wheel_h_b_nms`.
    pub(super) fn new(
        allocator: Allocator,
        mass_kg: f64,
        isp_s: f64,
        propellant_capacity_kg: f64,
        wheel_h_b_nms: Vector3<f64>,
    ) -> Actuators {
        let thrusters = allocator.thrusts().len();
        Actuators {
            allocator,
            mass_kg,
            exhaust_speed_m_s: isp_s * G0_M_S2,
            propellant_kg: 0.0,
            propellant_capacity_kg,
            propellant_exhausted_s: None,
            burns: Vec::new(),
            wheel_cmd_b_nm: Vector3::zeros(),
            inv_mass_kg: 0.0,
            wheel_h_b_nms,
            max_wheel_h_nms: wheel_h_b_nms.amax(),
            recorded_thrust_n: vec![0.0; thrusters],
            pulses: Vec::new(),
            pulse_ends: Vec::with_capacity(thrusters),
            pulse_remainder_s: vec![0.0; thrusters],
            wheel_scratch: Vec::new(),
            unloader: Unloader::default(),
            unload_cost: UnloadSummary::default(),
            dumper: None,
            dumped: false,
            dump_stats: AllocationStats::default(),
            delta_v_m_s: 0.0,
            hold_start_s: 0.0,
            hold_start_totals: [0.0; 2],
        }
    }

    /// A dump period's allocation: the dump's allocator (the torque weighted
    /// [`DUMP_PRIORITY`] times more, built at the first dump) meets the demand with the dump,
    /// a force beyond all the thrusters together scaled to that (`demand`, the period's). It solves the same demand
    /// without the dump first, which gives what the dump costs over `hold_s`: the thrust's
    /// propellant, and the Δv of the force it changes. Its solves with the dump are counted
    /// with the allocator of record's.
    pub(super) fn allocate_dump(
        &mut self,
        tick: Tick,
        hold_s: f64,
        demand: &Demand,
    ) -> AllocationResult {
        let main = &self.allocator;
        let dumper = self.dumper.get_or_insert_with(|| {
            let w = main.weights();
            let weights = AllocationWeights {
                torque_weight: w.torque_weight * DUMP_PRIORITY,
                fuel_weight: w.fuel_weight * DUMP_PRIORITY,
                regularization: w.regularization * DUMP_PRIORITY,
                ..*w
            };
            let mut a = Allocator::new(main.thrusters(), &weights)
                .expect("the scenario's thrusters, with weights scaled from valid ones");
            for (j, &f) in main.max_thrusts().iter().enumerate() {
                a.set_max_thrust(j, f)
                    .expect("a limit of the allocator of record");
            }
            Box::new(a)
        });
        // A force beyond all the thrusters together could give is scaled to that: the
        // dump's weight then outweighs any force error.
        let reach_n: f64 = dumper.max_thrusts().iter().sum();
        let force = demand.force_b_n;
        let demand = Demand {
            force_b_n: force * (reach_n / force.norm()).min(1.0),
            ..*demand
        };
        let without = dumper.step(
            tick,
            &Demand {
                torque_b_nm: Vector3::zeros(),
                ..demand
            },
        );
        let before = *dumper.stats();
        let extra_n: f64 = -dumper.thrusts().iter().sum::<f64>();
        let with = dumper.step(tick, &demand);
        self.dump_stats.add_difference(dumper.stats(), &before);
        self.dumped = true;
        if self.propellant_exhausted_s.is_none() {
            let extra_n = extra_n + dumper.thrusts().iter().sum::<f64>();
            self.unload_cost.propellant_kg += extra_n * hold_s / self.exhaust_speed_m_s;
            self.unload_cost.delta_v_m_s +=
                (with.force_b_n - without.force_b_n).norm() * hold_s / self.mass_kg;
        }
        with
    }

    /// The range each wheel can deliver over the next `hold_s`: `±τ_max`, and no more than
    /// fills it to `±h_max` (`ḣ_w = −τ_w`), for the limits `(τ_max, h_max)` and the tick `dt_s`.
    pub(super) fn wheel_range(
        &self,
        (t, h_max): (f64, f64),
        dt_s: f64,
        hold_s: f64,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let h = &self.wheel_h_b_nms;
        let hold_s = hold_s.max(dt_s);
        (
            h.map(|h| ((h - h_max) / hold_s).clamp(-t, 0.0)),
            h.map(|h| ((h + h_max) / hold_s).clamp(0.0, t)),
        )
    }

    /// The period's burns from the allocated thrusts (proportional, or pulses of whole
    /// `min_on_s`), cut where the propellant runs out, and their Δv and propellant; the last
    /// instant holds nothing and its pulses are those of a whole `control_period_s`.
    pub(super) fn plan_burns(
        &mut self,
        min_on_s: Option<f64>,
        control_period_s: f64,
        t_s: f64,
        hold_s: f64,
    ) {
        // The thrusts flown: the dump's allocator's in a dump period.
        let flown = match (&self.dumper, self.dumped) {
            (Some(d), true) => d,
            _ => &self.allocator,
        };
        let (f, thrusters) = (flown.thrusts(), flown.thrusters());
        self.burns.clear();
        // The run's last instant holds nothing: its pulses are recorded as a whole period's
        // would be, and not counted.
        let period_s = if hold_s > 0.0 {
            hold_s
        } else {
            control_period_s
        };
        match min_on_s {
            None => {
                let mut burn = Burn {
                    until_s: f64::INFINITY,
                    ..Burn::default()
                };
                // An idle thruster adds nothing (±0 to sums that start at +0).
                for (col, &fj) in flown.wrench_columns().iter().zip(f) {
                    if fj != 0.0 {
                        burn.fire(col, fj);
                    }
                }
                self.burns.push(burn);
                self.recorded_thrust_n.copy_from_slice(f);
            }
            Some(t_min) => {
                if self.pulses.is_empty() {
                    self.pulses = vec![PulseCount::default(); f.len()];
                }
                // On-times with the remainders carried, then centred pulses.
                let on = &mut self.pulse_ends;
                on.clear();
                for (j, (t, &fj)) in thrusters.iter().zip(f).enumerate() {
                    let (on_s, remainder_s) = thrust::on_time(
                        fj,
                        t.max_thrust_n,
                        period_s,
                        t_min,
                        self.pulse_remainder_s[j],
                    );
                    self.recorded_thrust_n[j] = t.max_thrust_n * on_s / period_s;
                    if hold_s > 0.0 {
                        self.pulse_remainder_s[j] = remainder_s;
                        if on_s > 0.0 {
                            on.push((on_s, j));
                            self.pulses[j].pulses += 1;
                            self.pulses[j].on_time_s += on_s;
                        }
                    }
                }
                thrust::centred_pulses(
                    on,
                    (thrusters, flown.wrench_columns()),
                    period_s,
                    &mut self.burns,
                );
            }
        }
        // The tank: burns stop where the propellant on board is spent.
        let mut left = self.propellant_capacity_kg - self.propellant_kg;
        let mut from = 0.0;
        let mut cut = None;
        for (i, b) in self.burns.iter_mut().enumerate() {
            let end = b.until_s.min(hold_s);
            let flow = b.flow_kg_s(self.exhaust_speed_m_s);
            let need = flow * (end - from);
            if need > left && flow > 0.0 {
                b.until_s = from + left / flow;
                cut = Some(i + 1);
                break;
            }
            left -= need;
            from = end;
        }
        if let Some(n) = cut.filter(|_| self.propellant_exhausted_s.is_none()) {
            self.burns.truncate(n);
            let at = self.burns[n - 1].until_s;
            self.propellant_exhausted_s = Some(t_s + at);
            for a in std::iter::once(&mut self.allocator).chain(self.dumper.as_deref_mut()) {
                for j in 0..a.thrusts().len() {
                    a.set_max_thrust(j, 0.0).expect("a zero limit is valid");
                }
            }
        }
        self.inv_mass_kg = 1.0 / self.mass_kg;
        self.hold_start_s = t_s;
        self.hold_start_totals = [self.delta_v_m_s, self.propellant_kg];
        let spent = self.delivered(hold_s);
        self.delta_v_m_s += spent.delta_v_m_s;
        self.propellant_kg += spent.propellant_kg;
        self.mass_kg -= spent.propellant_kg;
    }

    /// The thrusters' force \[N\] and torque [N·m] averaged over the period's first `hold_s`
    /// (the allocated ones for proportional thrust that runs the whole period), body axes.
    pub(super) fn mean_thrust(&self, hold_s: f64) -> [Vector3<f64>; 2] {
        match self.burns.as_slice() {
            [b] if b.until_s >= hold_s => [b.force_b_n, b.torque_b_nm],
            _ => {
                let d = self.delivered(hold_s);
                let sum = [d.impulse_b_ns, d.angular_impulse_b_nms];
                if hold_s > 0.0 {
                    sum.map(|v| v / hold_s)
                } else {
                    sum
                }
            }
        }
    }

    /// What the current period's burns deliver over its first `into_s` seconds.
    pub(super) fn delivered(&self, into_s: f64) -> Delivered {
        let mut from = 0.0;
        let mut d = Delivered::default();
        for b in &self.burns {
            let end = b.until_s.min(into_s);
            if end <= from {
                break;
            }
            let dt = end - from;
            d.impulse_b_ns += b.force_b_n * dt;
            d.angular_impulse_b_nms += b.torque_b_nm * dt;
            d.delta_v_m_s += b.force_b_n.norm() * self.inv_mass_kg * dt;
            d.propellant_kg += b.flow_kg_s(self.exhaust_speed_m_s) * dt;
            from = end;
        }
        d
    }
}

/// What a period's burns deliver over its first seconds: the impulse \[N·s\] and angular
/// impulse [N·m·s] in body axes, the Δv [m/s] and the propellant \[kg\].
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Delivered {
    pub(super) impulse_b_ns: Vector3<f64>,
    pub(super) angular_impulse_b_nms: Vector3<f64>,
    pub(super) delta_v_m_s: f64,
    pub(super) propellant_kg: f64,
}

/// The wheels' constraint `w` narrowed so that the thrusters' torque reaches the wheels only
/// within `±leak_nm` per axis: `min ≤ command − B_τ f ≤ max` and `|B_τ f| ≤ leak_nm`.
pub(super) fn within_leak(w: &WheelTorque, leak_nm: f64) -> WheelTorque {
    WheelTorque {
        min_b_nm: w
            .min_b_nm
            .zip_map(&w.command_b_nm, |lo, c| lo.max(c - leak_nm)),
        max_b_nm: w
            .max_b_nm
            .zip_map(&w.command_b_nm, |hi, c| hi.min(c + leak_nm)),
        ..*w
    }
}

/// The fraction of the dump torque (`wheels.unload.torque_nm`) the thrusters' torque may give
/// the wheels per axis outside a dump.
pub(super) const LEAK_FRACTION: f64 = 0.25;

/// How many times more a dump period's allocation weighs a torque error than the allocator
/// of record does (its fuel price and regularization scaled alike): force is given up before
/// the dump.
const DUMP_PRIORITY: f64 = 1e4;
