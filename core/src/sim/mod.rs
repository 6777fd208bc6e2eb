//! The fixed-step scheduler: a [`Simulation`] of a [`Scenario`] runs the GN&C chain of every
//! satellite (DESIGN.md §6) and hands its samples to a [`Recorder`] as it goes ([`record`]).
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
//! control → allocate → actuate (at control ticks, `satellite.rs`, `actuators.rs`), evaluate,
//! record (at output ticks), then integrate to the next tick. A sample at time t therefore
//! shows the state at t, the command computed from it, and the filter's last epoch at or
//! before t. With
//! `sensing: Estimated` the controllers use the filter's `q̂` carried forward to the control
//! instant and `ω̂`; positions and velocities stay true.
//!
//! **Parallelism and determinism.** Guidance is planned once and read by every satellite; each
//! satellite's chain (control, allocation, dynamics, sensors, estimator) depends on nothing
//! else, so [`Simulation::advance`] steps the satellites on rayon's pool, each through a short
//! block of ticks, and then hands the block's samples to the recorder in time order and, at one
//! instant, in mission order. On several threads each chain's block is cut into `SEGMENTS` (4)
//! pieces that the threads take from one queue, a chain's next piece going back to its end, so
//! that a formation of fewer chains than threads × segments still keeps every thread busy
//! (three satellites on two threads: 1.5 chains' time per block, not 2). No clocks, no
//! hashing, no shared mutable state: a scenario and a seed give bit-for-bit the same samples
//! whatever the number of threads. Each satellite's random sources have their own streams
//! derived from `sim.seed` and its index in the mission,
//! so a run of some of the satellites ([`Simulation::of_satellites`]) repeats their samples
//! bit for bit.
//!
//! **Memory.** A run holds its satellites' chains and at most [`BLOCK_SAMPLES`] samples per
//! satellite; what is kept of the samples is the recorder's choice. [`SimRecord`] keeps every
//! one (for tests and short runs).
//!
//! **Once per tick, for every satellite:** LVLH's attitude, its rate and the target; the
//! circular chief's frames at the RK4 stages of the step to the next tick
//! ([`crate::dynamics::stage_frames`]), so each satellite's truth does not evaluate the orbit's
//! rotation three times a step.
//!
//! **The world** (DESIGN.md §9): the chief is the circular orbit, or with J2 or drag a free point
//! integrated once before the run ([`crate::chief::ChiefTrack`], the same chief the target and
//! its passes are seen from); each tick's frame, its rate and the rate's derivative are read off
//! it once for every satellite, and each satellite's truth reads its frame and state
//! ([`crate::dynamics`]). With the magnetic torque the Earth's field at the chief is computed
//! here once per tick ([`crate::geomagnetic`]). When a star tracker has a Sun or Earth
//! exclusion, each satellite's chain hands its navigation stage the Sun's direction
//! ([`crate::earth::Epoch::sun_direction_n`]) and its true inertial position (the chief's plus
//! `dcm_nh · r_h`, or the integrated offset) at the epochs where such a tracker is due, and at
//! every sample for `trackers_unavailable` ([`crate::sensors::exclusion`]).
//!
//! **Limits.** Ideal position and velocity knowledge; the inertia does not change as
//! propellant is spent.

mod actuators;
pub mod record;
mod satellite;
mod shared;
mod thrust;
mod truth;

pub use record::{
    Block, PulseCount, Recorded, Recorder, Sample, SatelliteBlock, SatelliteSummary, SimError,
    SimRecord, ThrustSeries, UnloadSummary,
};

use crate::allocation::Allocator;
use crate::chief::ControlModel;
use crate::control::AttitudeLaw;
use crate::dynamics::{self, RelativeOrbit};
use crate::guidance::Frame;
use crate::navigation::Navigation;
use crate::scenario::Scenario;
use nalgebra::Vector3;
use satellite::SatChain;
use shared::{Clock, Instant, Shared};

/// The most samples a satellite buffers between two hand-overs to the recorder.
pub const BLOCK_SAMPLES: u64 = 32;

/// How many pieces a block of each chain's ticks is cut into on several threads, so that a
/// formation of a few satellites keeps every thread busy.
const SEGMENTS: u64 = 4;

/// A run in progress. Advance it ([`Simulation::advance`]) or run it to the end
/// ([`Simulation::run`]); it owns its data, so it can move to a worker thread.
#[derive(Clone, Debug)]
pub struct Simulation {
    scenario: Scenario,
    shared: Shared,
    /// The simulated satellites' indices in the mission, ascending.
    satellites: Vec<usize>,
    chains: Vec<SatChain>,
    /// The LVLH attitude and the target at each tick of the current block that needs them
    /// (every tick with an integrated chief).
    instants: Vec<Option<Instant>>,
    tick: u64,
    finished: bool,
}

impl Simulation {
    /// A run of every satellite of `scenario` from its initial state.
    pub fn new(scenario: &Scenario) -> Self {
        let all: Vec<usize> = (0..scenario.mission().satellites.len()).collect();
        Self::of_satellites(scenario, &all)
    }

    /// A run of some of the satellites of `scenario` (indices in the mission, ascending and
    /// distinct; others are ignored): their samples are bit for bit those of the whole run.
    pub fn of_satellites(scenario: &Scenario, satellites: &[usize]) -> Self {
        let m = scenario.mission();
        let mut satellites: Vec<usize> = satellites
            .iter()
            .copied()
            .filter(|&i| i < m.satellites.len())
            .collect();
        satellites.sort_unstable();
        satellites.dedup();
        let orbit = scenario.orbit();
        let n = orbit.mean_motion_rad_s();
        let chief = scenario.chief();
        let path = scenario.target().chief().clone();
        let lvlh0 = path.lvlh(0.0);
        let chains = satellites
            .iter()
            .map(|&i| {
                let s = &m.satellites[i];
                let state = s.initial_state(&lvlh0);
                let offset = chief
                    .integrated()
                    .then(|| lvlh0.to_inertial(&state.r_h_m, &state.v_h_m_s));
                let navigation = scenario
                    .navigation()
                    .map(|c| Box::new(Navigation::new(c, m.sim.seed, i, &state.q_bn)));
                SatChain::new(
                    state,
                    navigation,
                    scenario.flight(i),
                    Allocator::new(scenario.thrusters(i), &m.allocation)
                        .expect("thrusters and weights are validated with the scenario"),
                    m,
                    i,
                    offset,
                )
            })
            .collect();
        let c = &m.control;
        Simulation {
            shared: Shared {
                relative: RelativeOrbit::new(orbit.radius_m(), n),
                attitude_law: AttitudeLaw {
                    kq: Vector3::from(c.kq),
                    kw: Vector3::from(c.kw),
                    max_torque_nm: c.max_torque_nm,
                    feedforward: c.feedforward,
                    ki: c.attitude_integral.ki,
                    integral_limit_rad: c.attitude_integral.limit_rad,
                },
                control: c.clone(),
                sensing: scenario.sensing(),
                clock: Clock::of(scenario.schedule()),
                dt_s: m.sim.dt_s,
                settle_pointing_arcsec: m.sim.settle_pointing_arcsec,
                rpe_window_controls: m.rpe_window_controls() as usize,
                settle_position_m: m.sim.settle_position_m,
                chief: *chief,
                true_frame: path.integrated() && c.model == ControlModel::TrueFrame,
                path,
                field: scenario.geomagnetic_field(),
                wheel_max_torque_nm: m.wheel_max_torque_nm(),
                wheel_max_momentum_nms: m.wheels.max_momentum_nms,
                min_on_s: m.thrusters_pulse.map(|p| p.min_on_s),
                unload: m.unload(),
                aim_from: m.guidance.aim_from,
                maneuver_s: m.maneuver_s,
                sky_epoch: scenario
                    .navigation()
                    .filter(|n| n.star_trackers.iter().any(|t| t.has_exclusion()))
                    .map(|_| scenario.target().earth().epoch().clone()),
            },
            satellites,
            chains,
            instants: Vec::new(),
            tick: 0,
            finished: false,
            scenario: scenario.clone(),
        }
    }

    /// The scenario run.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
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

    /// The time of the last sample taken \[s\] (0 before the first): how far a run cut short
    /// got.
    pub fn last_sample_s(&self) -> f64 {
        let clock = self.shared.clock;
        let processed = if self.finished {
            clock.total_ticks
        } else {
            match self.tick.checked_sub(1) {
                Some(k) => k,
                None => return 0.0,
            }
        };
        (processed / clock.output_ticks * clock.output_ticks) as f64 * self.shared.dt_s
    }

    /// Whether the last tick has been processed.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// Processes up to `steps` ticks (each: the tick's chain, then the dynamics to the next
    /// tick; the last tick only its chain), the satellites in parallel, handing every sample to
    /// `recorder` in time order. Returns the number of steps taken (fewer at the end of the
    /// run). On divergence the earliest diverging satellite (the first in mission order at one
    /// instant) is named and the run cannot continue.
    pub fn advance(&mut self, steps: u64, recorder: &mut dyn Recorder) -> Result<u64, SimError> {
        let clock = self.shared.clock;
        let block = BLOCK_SAMPLES * clock.output_ticks;
        let mut done = 0;
        while done < steps && !self.finished {
            let k0 = self.tick;
            // Ticks k0..=k1 are processed; k1 is the block's last or the run's last.
            let k1 = (k0 + (steps - done).min(block) - 1).min(clock.total_ticks);
            self.prepare_block(k0, k1);
            let diverged = self.run_chains(k0, k1);
            if let Some((k, j)) = diverged {
                self.finished = true;
                return Err(SimError::Diverged {
                    satellite: self.scenario.mission().satellites[self.satellites[j]]
                        .name
                        .clone(),
                    t_s: k as f64 * self.shared.dt_s,
                });
            }
            self.hand_over(recorder);
            done += k1 - k0 + 1;
            if k1 == clock.total_ticks {
                self.finished = true;
                self.tick = k1;
            } else {
                self.tick = k1 + 1;
            }
        }
        Ok(done)
    }

    /// Every chain through ticks `k0..=k1`; the earliest divergence `(tick, chain)` (the first
    /// chain at one tick), if any. On one thread, in turn; on several, each chain's ticks in
    /// `SEGMENTS` (4) segments taken by the threads from one queue, so that a chain's segments can
    /// go to whichever thread is free (three chains on two threads keep both busy).
    fn run_chains(&mut self, k0: u64, k1: u64) -> Option<(u64, usize)> {
        let (shared, instants) = (&self.shared, &self.instants);
        let run = |chain: &mut SatChain, a: u64, b: u64| {
            chain
                .run_block(shared, &instants[(a - k0) as usize..], a, b)
                .err()
        };
        let earliest = |d: &Option<(u64, usize)>| d.unwrap_or((u64::MAX, usize::MAX));
        let threads = rayon::current_num_threads();
        if threads == 1 || self.chains.len() == 1 {
            return self
                .chains
                .iter_mut()
                .enumerate()
                .map(|(j, c)| run(c, k0, k1).map(|k| (k, j)))
                .min_by_key(earliest)
                .flatten();
        }
        // The segments' first ticks, then the queue of chains with a segment to run (each
        // chain's next segment), and the divergences.
        let length = (k1 - k0 + 1).div_ceil(SEGMENTS);
        let chains: Vec<std::sync::Mutex<(&mut SatChain, u64)>> = self
            .chains
            .iter_mut()
            .map(|c| std::sync::Mutex::new((c, k0)))
            .collect();
        let queue = std::sync::Mutex::new((
            (0..chains.len()).collect::<std::collections::VecDeque<usize>>(),
            Vec::<(u64, usize)>::new(),
        ));
        let work = || {
            loop {
                let Some(j) = queue.lock().expect("no panic holds it").0.pop_front() else {
                    return;
                };
                let mut slot = chains[j].lock().expect("one thread at a time");
                let (chain, from) = &mut *slot;
                let a = *from;
                let b = (a + length - 1).min(k1);
                let diverged = run(chain, a, b);
                *from = b + 1;
                let mut q = queue.lock().expect("no panic holds it");
                match diverged {
                    Some(k) => q.1.push((k, j)),
                    None if b < k1 => q.0.push_back(j),
                    None => {}
                }
            }
        };
        // Workers for the pool's other threads, which take them when idle (inside a pool
        // already busy, e.g. with other runs, this thread may work the whole queue alone).
        rayon::scope(|s| {
            for _ in 1..threads.min(chains.len()) {
                s.spawn(|_| work());
            }
            work();
        });
        let (_, diverged) = queue.into_inner().expect("no panic holds it");
        diverged.into_iter().min()
    }

    /// `q_hn`, the chief and the target at the ticks of `k0..=k1` where a chain runs or a
    /// sample is taken, or at every tick with an integrated chief (and the target's elevation
    /// at samples), computed once for every satellite.
    fn prepare_block(&mut self, k0: u64, k1: u64) {
        let clock = self.shared.clock;
        let path = &self.shared.path;
        let first = self.scenario.target();
        let dt = self.shared.dt_s;
        // The integrated chief's frames and the Earth's field are read at every tick.
        let field = self.shared.field.as_ref();
        let every = path.integrated() || field.is_some();
        let earth = first.earth();
        let (model, orbit) = (self.shared.control.model, self.scenario.orbit());
        self.instants.clear();
        for k in k0..=k1 {
            let output = k.is_multiple_of(clock.output_ticks);
            let needed =
                every || k.is_multiple_of(clock.control_ticks) || output || k == clock.total_ticks;
            let t = k as f64 * dt;
            self.instants.push(needed.then(|| {
                let (target_index, target) = self.scenario.active_target(t);
                let lvlh = path.lvlh(t);
                Instant {
                    frame: Frame {
                        q_hn: lvlh.q_hn(),
                        motion: model.motion(&lvlh, orbit),
                        target: target.state(t),
                    },
                    field_n_t: field.map_or_else(Vector3::zeros, |d| {
                        d.field_gcrs_t(&earth.dcm_itrs_gcrs(t), &lvlh.chief.r_n_m)
                    }),
                    lvlh,
                    target_index,
                    elevation_rad: if output {
                        target.elevation_rad(t)
                    } else {
                        None
                    },
                    stage_frames: (!path.integrated())
                        .then(|| dynamics::stage_frames(self.shared.chief.orbit(), t, dt)),
                }
            }));
        }
    }

    /// Hands the buffered samples to `recorder`, instant by instant, in mission order.
    fn hand_over(&mut self, recorder: &mut dyn Recorder) {
        let block = Block {
            satellites: self
                .chains
                .iter()
                .zip(&self.satellites)
                .map(|(c, &i)| c.block(i))
                .collect(),
        };
        recorder.block(&block);
        for c in &mut self.chains {
            c.clear_buffer();
        }
    }

    /// Every satellite's end-of-run figures (so far, for a run cut short), in mission order.
    pub fn summaries(&self) -> Vec<SatelliteSummary> {
        let sc = &self.scenario;
        let t_now = self.tick as f64 * self.shared.dt_s;
        // The state is at `tick`: the block's last tick once finished, else the one after it.
        let lvlh_now = match self.instants.last() {
            Some(Some(i)) if self.finished => i.lvlh,
            _ => self.shared.path.lvlh(t_now),
        };
        self.chains
            .iter()
            .zip(&self.satellites)
            .map(|(chain, &i)| {
                chain.summary(&sc.mission().satellites[i].name, &self.shared, &lvlh_now)
            })
            .collect()
    }

    /// Run to the end and keep every sample ([`SimRecord`]: memory grows with the run).
    pub fn run(mut self) -> Result<SimRecord, SimError> {
        let mut record = SimRecord::with_satellites(&self.scenario, &self.satellites);
        while !self.finished {
            self.advance(u64::MAX, &mut record)?;
        }
        record.summaries = self.summaries();
        Ok(record)
    }
}
