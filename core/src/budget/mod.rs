//! The pointing budget, predicted from the mission alone by linear covariance analysis along
//! the nominal trajectory (not a simulation): what each satellite's attitude knowledge and
//! pointing will be, as the ECSS-E-ST-60-10C indices AKE, APE and RPE.
//!
//! **Frames and units.** Errors are small rotations in body axes \[rad\]: the estimation error
//! δθ (true = δq(δθ) ⊗ q̂, as in [`crate::estimator`]), the gyro-bias error δb = b − b̂
//! \[rad/s\], the pointing error e (true = δq(e) ⊗ desired) and its rate ė \[rad/s\]. The
//! boresight is body +z, so "across the boresight" is the (x, y) part. Time \[s\].
//!
//! **The nominal trajectory** is guidance's command about the run's chief (the circular orbit,
//! or the integrated one under J2 and drag, with the controllers' model of its frame): attitude
//! `q_d(t)`, rate `ω_d(t)`, position `r_d(t)` (LVLH), on the run's clock (`sim.dt_s`, filter
//! epochs every gyro interval, control every control period, samples every output interval).
//! Without attitude control it is the initial attitude turning at the initial inertial rate.
//!
//! **Knowledge** (Maybeck's sensitivity form). The filter's own covariance `P_f` follows its
//! own model, exactly as the MEKF does (seed 2 eq 27, 31–32, 39; DESIGN.md §5):
//!
//! ```text
//! epoch:   P ← Φ P Φᵀ + Q,           Φ = exp(F Δt) at ω_d,  Q from (σ_v, σ_u)
//! reading: H = [[ŷ×], 0], ŷ = A(q_d) y,  K = P_f Hᵀ (H P_f Hᵀ + σ² I)⁻¹,  L = I − K H
//!          P_f ← L P_f Lᵀ + σ² K Kᵀ
//! ```
//!
//! The *true* error ε = [δθ, δb] is driven by the same gains but by the truth's sensors: its
//! mean μ and covariance P_t (P_t = P_f only when the truth is what the filter assumes)
//!
//! ```text
//! epoch:   μ ← Φ μ + Φ12 E ω_d,      P_t ← Φ P_t Φᵀ + Q      E = (I + S) R(m_g) − I
//! reading: μ ← L μ − K [ŷ×] m_j,     P_t ← L P_t Lᵀ + σ² K Kᵀ
//! ```
//!
//! with the gyro's scale factors S and misalignment m_g (the filter's rate error is
//! δb + E ω) and tracker j's misalignment m_j (its reading is `ŷ + [ŷ×](δθ + m_j) + v`). A
//! reading is lost in the same configured outages and Sun/Earth exclusions as in the truth
//! (the exclusions at the nominal position), and the filter then coasts. The initial error is
//! the mean (`Given`: the written δθ₀ and the gyro's initial bias) or the covariance (`Drawn`:
//! P_t = P_f = P₀).
//!
//! **Control.** The attitude law with its integral action ([`crate::control`]:
//! τ = −K_q q_e,v − K_ω ω_e − (K_q/2) z, z ← z + k_i T_c ê; its feed-forward cancels the
//! gyroscopic and reference terms, so the error sees the rigid body J ë = τ) linearised per axis
//! about the nominal, on the estimate (ê = e − δθ, ω̂ − ω_d = ė + δb + E ω_d), sampled with a
//! zero-order hold over the control period T_c. With `k = k_i T_c` from the end of the
//! structure manoeuvre (0 before it: the integral is frozen), `k_p = K_q/2`, `k_d = K_ω`:
//!
//! ```text
//! y = [e, ė, z]:  y ← M y + N ε + g,   b0 = T_c²/(2J), b1 = T_c/J, per axis
//!   M = [[1 − b0 k_p(1+k), T_c − b0 k_d, −b0 k_p],    N = [[b0 k_p(1+k), −b0 k_d],
//!        [ −b1 k_p(1+k),    1 − b1 k_d,  −b1 k_p],         [b1 k_p(1+k), −b1 k_d],
//!        [       k,              0,          1   ]],        [    −k,          0  ]]
//!   g = [−b0 k_d, −b1 k_d, 0] E ω_d
//! ```
//!
//! plus, with disturbance torques on, `[b0 τ_d, b1 τ_d, 0]` per axis in g: the gravity
//! gradient, the aerodynamic and the magnetic torque ([`crate::perturbations::Torques`]) at the
//! nominal attitude and position (the drag with the chief's velocity), a mean forcing the
//! integral and the loop reject as in the truth;
//! carried jointly with ε: `X ← M X Mᵀ + M C Nᵀ + N Cᵀ Mᵀ + N P_t Nᵀ`, `C ← M C + N P_t`
//! at each control instant and `C ← C Φᵀ`, `C ← C Lᵀ` at the filter's steps, where X is the
//! covariance of y and C its cross-covariance with ε. Propagated over the whole run, the
//! loop's covariance reaches its periodic steady state (the tracker cycle) by itself.
//!
//! **Indices**, at the run's output instants in the pointing window (the window the Monte
//! Carlo percentiles use, from `max(sim.estimation_window_start_s, maneuver_s)` and, for a
//! ground target, inside its passes: [`crate::scenario::PointingWindow`]; a ground target
//! never above its mask has no instant, and no pointing figure):
//! AKE = δθ, APE = e, RPE = e minus its mean over the last `budget.window_s` (the control
//! instants of the window, ending at the instant), each across the boresight; the 95 % figure
//! is the 95th percentile of |·| over the window's instants of the Gaussian at each instant
//! ([`norm_quantile`]). The miss at the target is the APE times the range. Knowledge RMS per
//! axis is `√(mean(diag P_t + μ²))` over every filter epoch from
//! `sim.estimation_window_start_s`, as the run's estimation statistics are taken.
//!
//! **Memory.** The window's instants are known before the analysis runs (the output instants in
//! the pointing window; for the RPE those that end a whole window), so each index keeps only
//! the at most [`MAX_NODES`] instants its percentile reads ([`Nodes`]): the budget's memory does
//! not grow with the run, and its figures are those of every instant kept, bit for bit.
//!
//! **Geometry.** Positions are known exactly (navigation uses the true position) and the
//! aim is taken from the satellite's own position, so the geometry term (position error across
//! the line of sight over the range) is zero; it is reported as such.
//!
//! **Limits.** First-order (small errors, as the MEKF itself); the innovation gate is assumed
//! to pass every reading (the readings whose expected χ², `ν̄ᵀS⁻¹ν̄ + tr(S⁻¹(H P_t Hᵀ + σ²I))`
//! with `ν̄ = H(μ_θ + m_j)`, exceeds the gate are counted, so a budget that leaves its own
//! domain says so); the gyro's reading is taken as the rate at the epoch (its half-interval
//! lag and its white noise in the rate the control law sees are left out: K_ω·σ_v/√Δt is below
//! 1e-7 N·m for seed 2's gyro); no torque saturation and no clip on the integral; the
//! feed-forward is taken to cancel the gyroscopic and reference terms exactly (it does so on the
//! estimate, to first order in the knowledge error, and its mid-period evaluation leaves a
//! residual second order in T_c); position control is not budgeted. The
//! nominal is guidance's command, so the acquisition slew from a satellite's own initial
//! attitude onto it (at the torque limit, much faster than the manoeuvre) is not in it: gyro
//! scale-factor errors during that slew are not budgeted.

use crate::attitude::rotation;
use crate::estimator::{self, propagate_covariance};
use crate::guidance::Desired;
use crate::navigation::InitialErrors;
use crate::perturbations::{TorqueEnvironment, drag_acceleration};
use crate::planner::Aim;
use crate::scenario::{Scenario, Sensing};
use crate::sensors::exclusion;
use nalgebra::{Matrix3, Matrix3x6, Matrix6, Matrix6x3, SMatrix, SVector, Vector3, Vector6};

/// The attitude loop's state y = [e, ė, z] (three axes each).
type LoopVector = SVector<f64, 9>;
/// A matrix over the loop's state.
type LoopMatrix = SMatrix<f64, 9, 9>;
/// The loop's cross-covariance with the estimation error ε.
type LoopEps = SMatrix<f64, 9, 6>;

mod percentile;
pub use percentile::{MAX_NODES, Nodes, Spread, norm_quantile};

/// The probability of the "95 %" figures.
pub const LEVEL: f64 = 0.95;

/// One satellite's predicted pointing budget.
#[derive(Clone, Debug, PartialEq)]
pub struct SatelliteBudget {
    /// RMS of the true estimation error per body axis over the estimation window \[rad\].
    pub knowledge_rms_rad: Vector3<f64>,
    /// Mean of the true estimation error over the estimation window (the sensors' faults seen
    /// as a bias) \[rad\].
    pub knowledge_mean_rad: Vector3<f64>,
    /// The filter's own mean 1σ per body axis over the estimation window \[rad\].
    pub filter_sigma_rad: Vector3<f64>,
    /// The filter's own 1σ per body axis at the run's last epoch \[rad\].
    pub final_filter_sigma_rad: Vector3<f64>,
    /// Absolute knowledge error across the boresight, 95 % \[rad\]; `None` when no output
    /// instant is in the pointing window (a ground target never above its mask).
    pub ake95_rad: Option<f64>,
    /// Absolute performance error across the boresight, 95 % \[rad\]; `None` without
    /// attitude control on the estimate.
    pub ape95_rad: Option<f64>,
    /// RMS pointing error per body axis over the pointing window \[rad\] (with `ape95_rad`).
    pub ape_rms_rad: Option<Vector3<f64>>,
    /// Relative performance error over `budget.window_s`, 95 % \[rad\] (with `ape95_rad`).
    pub rpe95_rad: Option<f64>,
    /// The geometry term: position error across the line of sight over the range \[rad\].
    pub geometry_rad: f64,
    /// The boresight's miss distance in the target plane, 95 % \[m\]; `None` without APE or for
    /// a target at infinity.
    pub miss_at_target_m95: Option<f64>,
    /// Star-tracker readings predicted lost to Sun or Earth exclusion.
    pub excluded_readings: u64,
    /// Readings whose expected innovation χ² (with the truth's error and faults, against the
    /// filter's own S) exceeds the filter's gate: the filter would likely reject them, which
    /// this linear analysis does not model. Non-zero: the budget is optimistic.
    pub readings_beyond_gate: u64,
}

/// The formation's budget: each satellite's, and the worst over the formation.
#[derive(Clone, Debug, PartialEq)]
pub struct FormationBudget {
    /// Per satellite, in mission order.
    pub satellites: Vec<SatelliteBudget>,
    /// The largest `miss_at_target_m95` \[m\].
    pub worst_miss_at_target_m95: Option<f64>,
    /// The largest `ape95_rad` \[rad\].
    pub worst_ape95_rad: Option<f64>,
    /// A ground target that is never above its mask in the run: there are no pointing figures.
    pub target_never_visible: bool,
}

/// Every satellite's budget, computed in parallel; `None` without sensors.
pub fn formation(scenario: &Scenario) -> Option<FormationBudget> {
    let all: Vec<usize> = (0..scenario.mission().satellites.len()).collect();
    let satellites: Vec<SatelliteBudget> = of_satellites(scenario, &all)?
        .into_iter()
        .map(|(_, b)| b)
        .collect();
    let worst =
        |f: fn(&SatelliteBudget) -> Option<f64>| satellites.iter().filter_map(f).reduce(f64::max);
    Some(FormationBudget {
        worst_miss_at_target_m95: worst(|b| b.miss_at_target_m95),
        worst_ape95_rad: worst(|b| b.ape95_rad),
        target_never_visible: scenario.target_never_visible(),
        satellites,
    })
}

/// The budgets of the satellites `which` (indices in the mission), in that order, computed in
/// parallel; `None` without sensors.
pub fn of_satellites(
    scenario: &Scenario,
    which: &[usize],
) -> Option<Vec<(usize, SatelliteBudget)>> {
    use rayon::prelude::*;
    which
        .par_iter()
        .map(|&i| satellite(scenario, i).map(|b| (i, b)))
        .collect()
}

/// The RPE's running sum of e over one window: its mean and its covariances with itself, with
/// y and with ε.
#[derive(Clone, Debug)]
struct Window {
    left: u64,
    mean: Vector3<f64>,
    var: Matrix3<f64>,
    with_y: SMatrix<f64, 3, 9>,
    with_eps: Matrix3x6<f64>,
}

/// Guidance's rate and the disturbance torque on the nominal at nodes every `ticks`, linear in
/// between (exact while they are constant, as after a manoeuvre towards a still target with
/// no torques): the filter's transition needs the rate at every epoch, and guidance's jets
/// during a manoeuvre cost microseconds each.
struct NodeRate {
    ticks: u64,
    dt: f64,
    start: u64,
    w0: Vector6<f64>,
    w1: Vector6<f64>,
    primed: bool,
}

/// The spacing of [`NodeRate`]'s nodes \[s\] (at least one gyro interval).
const NODE_S: f64 = 5.0;

impl NodeRate {
    fn new(ticks: u64, dt: f64) -> NodeRate {
        NodeRate {
            ticks: ticks.max(1),
            dt,
            start: 0,
            w0: Vector6::zeros(),
            w1: Vector6::zeros(),
            primed: false,
        }
    }

    /// `[ω_d, τ_d]` at tick `k` (fractional; never earlier than the last asked) of `nominal`.
    fn at(&mut self, k: f64, nominal: &impl Fn(f64) -> Vector6<f64>) -> Vector6<f64> {
        let at = |tick: u64| nominal(tick as f64 * self.dt);
        if !self.primed {
            self.w0 = at(0);
            self.w1 = at(self.ticks);
            self.primed = true;
        }
        while k > (self.start + self.ticks) as f64 {
            self.start += self.ticks;
            self.w0 = self.w1;
            self.w1 = at(self.start + self.ticks);
        }
        let f = (k - self.start as f64) / self.ticks as f64;
        self.w0 + (self.w1 - self.w0) * f
    }
}

/// A matrix of `R × K` diagonal 3×3 blocks (the attitude loop's M and N act on each axis
/// alone): block (r, k) is `diag(self.0[r][k])`.
struct Blocks<const R: usize, const K: usize>([[Vector3<f64>; K]; R]);

impl<const R: usize, const K: usize> Blocks<R, K> {
    /// `B X` for a `3K`-row X (the result has `3R` rows), by rows: K products per entry.
    fn left<const RI: usize, const RO: usize, const C: usize>(
        &self,
        x: &SMatrix<f64, RI, C>,
    ) -> SMatrix<f64, RO, C> {
        debug_assert!(RI == 3 * K && RO == 3 * R);
        let mut out = SMatrix::<f64, RO, C>::zeros();
        for (br, row) in self.0.iter().enumerate() {
            for a in 0..3 {
                for col in 0..C {
                    out[(3 * br + a, col)] = row
                        .iter()
                        .enumerate()
                        .map(|(bk, d)| d[a] * x[(3 * bk + a, col)])
                        .sum();
                }
            }
        }
        out
    }
}

/// The sampled attitude loop's `M` (on y) and `N` (on ε), with the integral's step
/// `k = k_i T_c` (0 while it is frozen); see the module docs.
fn attitude_loop(
    b: [Vector3<f64>; 2],
    kp: &Vector3<f64>,
    kd: &Vector3<f64>,
    tc: f64,
    k: f64,
) -> (Blocks<3, 3>, Blocks<3, 2>) {
    let [b0, b1] = b;
    let kpk = kp * (1.0 + k);
    let zero = Vector3::zeros();
    let m = Blocks([
        [
            b0.component_mul(&kpk).map(|v| 1.0 - v),
            Vector3::repeat(tc) - b0.component_mul(kd),
            -b0.component_mul(kp),
        ],
        [
            -b1.component_mul(&kpk),
            b1.component_mul(kd).map(|v| 1.0 - v),
            -b1.component_mul(kp),
        ],
        [Vector3::repeat(k), zero, Vector3::repeat(1.0)],
    ]);
    let n = Blocks([
        [b0.component_mul(&kpk), -b0.component_mul(kd)],
        [b1.component_mul(&kpk), -b1.component_mul(kd)],
        [Vector3::repeat(-k), zero],
    ]);
    (m, n)
}

/// `C ← C Φᵀ` for `Φ = [[Φ11, Φ12], [0, I]]` (C's columns are ε's).
fn right_phi<const R: usize>(
    c: &mut nalgebra::SMatrix<f64, R, 6>,
    phi11: &Matrix3<f64>,
    phi12: &Matrix3<f64>,
) {
    let ca = c.fixed_view::<R, 3>(0, 0).into_owned();
    let cb = c.fixed_view::<R, 3>(0, 3).into_owned();
    c.fixed_view_mut::<R, 3>(0, 0)
        .copy_from(&(ca * phi11.transpose() + cb * phi12.transpose()));
}

/// What the analysis keeps of an index's instants for its 95 % figure.
trait Keep {
    fn push(&mut self, s: Spread);
    fn is_empty(&self) -> bool;
    fn quantile(&self, p: f64) -> f64;
}

impl Keep for Nodes {
    fn push(&mut self, s: Spread) {
        Nodes::push(self, s);
    }
    fn is_empty(&self) -> bool {
        Nodes::is_empty(self)
    }
    fn quantile(&self, p: f64) -> f64 {
        Nodes::quantile(self, p)
    }
}

/// How many output instants the pointing window takes, and how many of them end a whole RPE
/// window of `window_controls` control periods (with attitude control on the estimate: an
/// output instant on a control tick at least `window_controls − 1` periods after t = 0). The
/// same tests as [`satellite`]'s loop, instant by instant.
fn window_instants(scenario: &Scenario, controlled: bool) -> (usize, usize) {
    let clock = scenario.schedule();
    let dt = scenario.mission().sim.dt_s;
    let window = scenario.pointing_window();
    let first_rpe = (scenario.mission().rpe_window_controls() - 1) * clock.control_ticks;
    let (mut outputs, mut rpe) = (0, 0);
    for k in (0..=clock.total_ticks).step_by(clock.output_ticks as usize) {
        if window.contains(k as f64 * dt) {
            outputs += 1;
            if controlled && k.is_multiple_of(clock.control_ticks) && k >= first_rpe {
                rpe += 1;
            }
        }
    }
    (outputs, rpe)
}

/// Satellite `i`'s budget; `None` without sensors.
pub fn satellite(scenario: &Scenario, i: usize) -> Option<SatelliteBudget> {
    satellite_keeping(scenario, i, Nodes::new)
}

/// [`satellite`], each index's instants kept by `keep(expected instants)`.
fn satellite_keeping<K: Keep>(
    scenario: &Scenario,
    i: usize,
    keep: impl Fn(usize) -> K,
) -> Option<SatelliteBudget> {
    let nav = scenario.navigation()?;
    let m = scenario.mission();
    let clock = scenario.schedule();
    let dt = m.sim.dt_s;
    // The satellite's command over the run: its guidance, or a timeline's entries and slews.
    let guidance = scenario.flight(i);
    let target = scenario.target();
    let chief = target.chief();
    let epoch = target.earth().epoch();
    // Without attitude control the satellite keeps its initial inertial rate (exact at rest or
    // spinning about a principal axis); with it, it follows guidance.
    let sat = &m.satellites[i];
    let free = (!m.control.attitude).then(|| {
        let s0 = sat.initial_state(&chief.lvlh(0.0));
        (s0.q_bn, s0.omega_bn_b, s0.r_h_m)
    });
    let desired = |t: f64| match free {
        Some((q0, w0, r0)) => {
            let q_bn = estimator::rotate(&q0, &w0, t);
            Desired {
                r_h_m: r0,
                v_h_m_s: Vector3::zeros(),
                a_h_m_s2: Vector3::zeros(),
                q_bh: q_bn,
                q_bn,
                omega_bn_b: w0,
                alpha_bn_b: Vector3::zeros(),
            }
        }
        None => guidance.desired(t, &scenario.frame(t)),
    };
    let needs_position = nav.star_trackers.iter().any(|t| t.has_exclusion());
    let position_n = |t: f64, r_h: &Vector3<f64>| {
        let lvlh = chief.lvlh(t);
        lvlh.chief.r_n_m + lvlh.dcm_nh * r_h
    };
    let range_m = |t: f64, r_h: &Vector3<f64>| match scenario.active_target(t).1.state(t).aim() {
        Aim::Point(p) => Some((p - r_h).norm()),
        Aim::Direction(_) => None,
    };
    // The disturbance torques on the nominal: its attitude and position, the chief's velocity.
    let torques = m.torques_on(sat);
    let inertia = Vector3::from(sat.inertia_kg_m2);
    let dipole = scenario.geomagnetic_field();
    let (atmosphere, ballistic) = (
        m.perturbations().drag,
        sat.drag_coefficient * sat.drag_area_m2 / sat.mass_kg,
    );
    let torque = |t: f64, d: &Desired| {
        if !torques.any() {
            return Vector3::zeros();
        }
        let lvlh = chief.lvlh(t);
        let [dr, dv] = lvlh.to_inertial(&d.r_h_m, &d.v_h_m_s);
        let (r, v) = (lvlh.chief.r_n_m + dr, lvlh.chief.v_n_m_s + dv);
        let env = TorqueEnvironment {
            r_n_m: r,
            drag_n_n: atmosphere.map_or_else(Vector3::zeros, |atm| {
                drag_acceleration(&atm, &r, &v, ballistic) * sat.mass_kg
            }),
            field_n_t: dipole.map_or_else(Vector3::zeros, |dip| {
                dip.field_gcrs_t(&target.earth().dcm_itrs_gcrs(t), &lvlh.chief.r_n_m)
            }),
        };
        torques.torque_b(&inertia, &d.q_bn, &env)
    };
    let nominal = |t: f64| {
        let d = desired(t);
        let tau = torque(t, &d);
        Vector6::new(
            d.omega_bn_b.x,
            d.omega_bn_b.y,
            d.omega_bn_b.z,
            tau.x,
            tau.y,
            tau.z,
        )
    };
    let mut rate = NodeRate::new(clock.gyro_ticks.max((NODE_S / dt).round() as u64), dt);

    // The sensors' faults, truth only: the gyro reads (I + S) R(m_g) ω.
    let fault = {
        let g = &nav.gyro;
        let mis = rotation(&g.misalignment_rad);
        let mut e = Matrix3::zeros();
        for j in 0..3 {
            let axis = Vector3::ith(j, 1.0);
            let col = mis
                .transform(&axis)
                .component_mul(&(Vector3::repeat(1.0) + g.scale_factor))
                - axis;
            e.set_column(j, &col);
        }
        e
    };

    // The filter's model.
    let g = &nav.gyro;
    let gdt = g.dt_s;
    let s = &nav.start;
    let q_noise = estimator::discrete_noise(&s.filter_config(g), gdt);
    let mut p_f = s.covariance();
    let (mut mu, mut p_t) = match s.initial_errors {
        InitialErrors::Given => {
            let mut mu = Vector6::zeros();
            mu.fixed_rows_mut::<3>(0).copy_from(&s.attitude_error_rad);
            mu.fixed_rows_mut::<3>(3).copy_from(&g.initial_bias_rad_s);
            (mu, Matrix6::zeros())
        }
        InitialErrors::Drawn => (Vector6::zeros(), p_f),
    };

    // The attitude loop, when it flies on the estimate.
    let controlled = m.control.attitude && scenario.sensing() == Sensing::Estimated;
    let tc = clock.control_ticks as f64 * dt;
    let kp = Vector3::from(m.control.kq) * 0.5;
    let kd = Vector3::from(m.control.kw);
    let b = [
        inertia.map(|j| tc * tc / (2.0 * j)),
        inertia.map(|j| tc / j),
    ];
    // y ← M y + N ε + g, per axis: z ← z + k (e − δθ), e ← e + T_c ė + b0 τ, ė ← ė + b1 τ,
    // τ = −k_p (e − δθ + z) − k_d (ė + δb + E ω); the integral frozen during the manoeuvre.
    let acquiring = attitude_loop(b, &kp, &kd, tc, 0.0);
    let integrating = attitude_loop(b, &kp, &kd, tc, m.control.attitude_integral.ki * tc);
    let (loop_g0, loop_g1) = (-b[0].component_mul(&kd), -b[1].component_mul(&kd));
    let mut mu_y = LoopVector::zeros();
    let mut x = LoopMatrix::zeros();
    let mut c = LoopEps::zeros();
    let window_controls = m.rpe_window_controls();
    let mut windows: Vec<Window> = Vec::new();

    // What is gathered.
    let est_start = m.sim.estimation_window_start_s;
    let window = scenario.pointing_window();
    let (mut epochs, mut sq, mut mean, mut sigma) =
        (0u64, Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    let (outputs, rpe_instants) = window_instants(scenario, controlled);
    // The miss distance needs a range at every instant: every target a point.
    let at_range = scenario
        .targets()
        .iter()
        .all(|t| matches!(t.state(0.0).aim(), Aim::Point(_)));
    let (mut ake, mut ape, mut rpe, mut miss) = (
        keep(outputs),
        keep(if controlled { outputs } else { 0 }),
        keep(rpe_instants),
        keep(if controlled && at_range { outputs } else { 0 }),
    );
    let (mut ape_sq, mut ape_n) = (Vector3::zeros(), 0u64);
    let mut excluded = 0u64;
    let mut beyond_gate = 0u64;
    let gate = s.gate_chi2;

    for k in 0..=clock.total_ticks {
        let t = k as f64 * dt;
        let gyro_tick = k.is_multiple_of(clock.gyro_ticks);
        let control_tick = k.is_multiple_of(clock.control_ticks);
        let output_tick = k.is_multiple_of(clock.output_ticks) && window.contains(t);
        if !(gyro_tick || control_tick || output_tick) {
            continue;
        }
        if gyro_tick {
            if k > 0 {
                let w = me3(&rate.at(k as f64 - 0.5 * clock.gyro_ticks as f64, &nominal));
                let (phi11, phi12) = estimator::transition(&w, gdt);
                propagate_covariance(&mut p_f, &phi11, &phi12, q_noise);
                propagate_covariance(&mut p_t, &phi11, &phi12, q_noise);
                let (ma, mb) = (mu.fixed_rows::<3>(0).into_owned(), mu.fixed_rows::<3>(3));
                let ma = phi11 * ma + phi12 * (mb + fault * w);
                mu.fixed_rows_mut::<3>(0).copy_from(&ma);
                right_phi(&mut c, &phi11, &phi12);
                for win in &mut windows {
                    right_phi(&mut win.with_eps, &phi11, &phi12);
                }
            }
            let mut sun = None;
            let mut now = None;
            for (j, tracker) in nav.star_trackers.iter().enumerate() {
                if !k.is_multiple_of(nav.tracker_ticks[j]) || tracker.in_outage(t) {
                    continue;
                }
                let d = now.get_or_insert_with(|| desired(t));
                if needs_position {
                    let sun = sun.get_or_insert_with(|| epoch.sun_direction_n(t));
                    if exclusion(tracker, sun, &position_n(t, &d.r_h_m)).is_some() {
                        excluded += 1;
                        continue;
                    }
                }
                let y_b = d.q_bn.transform(&tracker.reference_n);
                let h = y_b.cross_matrix();
                let r = tracker.sigma_rad * tracker.sigma_rad;
                let pht: Matrix6x3<f64> = p_f.fixed_view::<6, 3>(0, 0) * h.transpose();
                let s_mat = h * pht.fixed_view::<3, 3>(0, 0) + Matrix3::identity() * r;
                let Some(s_inv) = s_mat.try_inverse() else {
                    continue;
                };
                // The innovation the truth hands the filter: mean H(μ_θ + m_j), covariance
                // H P_t Hᵀ + σ² I; its expected χ² against the filter's S.
                let nu = h * (mu.fixed_rows::<3>(0) + tracker.misalignment_rad);
                let c_true =
                    h * p_t.fixed_view::<3, 3>(0, 0) * h.transpose() + Matrix3::identity() * r;
                let chi2 = nu.dot(&(s_inv * nu)) + (s_inv * c_true).trace();
                if chi2 > gate {
                    beyond_gate += 1;
                }
                let gain = pht * s_inv;
                let mut l = Matrix6::identity();
                let kh = gain * h;
                let la = l.fixed_view::<6, 3>(0, 0) - kh;
                l.fixed_view_mut::<6, 3>(0, 0).copy_from(&la);
                let kkt = gain * gain.transpose() * r;
                let p = l * p_f * l.transpose() + kkt;
                p_f = (p + p.transpose()) * 0.5;
                let p = l * p_t * l.transpose() + kkt;
                p_t = (p + p.transpose()) * 0.5;
                mu = l * mu - gain * (h * tracker.misalignment_rad);
                c *= l.transpose();
                for win in &mut windows {
                    win.with_eps *= l.transpose();
                }
            }
            if t >= est_start {
                epochs += 1;
                for a in 0..3 {
                    sq[a] += p_t[(a, a)] + mu[a] * mu[a];
                    mean[a] += mu[a];
                    sigma[a] += p_f[(a, a)].sqrt();
                }
            }
        }
        if output_tick {
            let pa = p_t.fixed_view::<3, 3>(0, 0).into_owned();
            ake.push(Spread::of(&me3(&mu), &pa));
        }
        if !controlled {
            continue;
        }
        if control_tick {
            // The windows ending at an output instant start here.
            let end = k + (window_controls - 1) * clock.control_ticks;
            if end.is_multiple_of(clock.output_ticks) && window.contains(end as f64 * dt) {
                windows.push(Window {
                    left: window_controls,
                    mean: Vector3::zeros(),
                    var: Matrix3::zeros(),
                    with_y: SMatrix::zeros(),
                    with_eps: Matrix3x6::zeros(),
                });
            }
            let xe = x.fixed_view::<3, 9>(0, 0).into_owned();
            let ce = c.fixed_view::<3, 6>(0, 0).into_owned();
            let me = mu_y.fixed_rows::<3>(0).into_owned();
            for win in &mut windows {
                let cross = win.with_y.fixed_view::<3, 3>(0, 0).into_owned();
                win.var += cross + cross.transpose() + xe.fixed_view::<3, 3>(0, 0);
                win.with_y += xe;
                win.with_eps += ce;
                win.mean += me;
                win.left -= 1;
            }
        }
        if output_tick {
            let xe = x.fixed_view::<3, 3>(0, 0).into_owned();
            let e = Spread::of(&me3(&mu_y), &xe);
            ape.push(e);
            for a in 0..3 {
                ape_sq[a] += xe[(a, a)] + mu_y[a] * mu_y[a];
            }
            ape_n += 1;
            if let Some(range) = range_m(t, &desired(t).r_h_m) {
                miss.push(e.scaled(range));
            }
            if let Some(win) = windows.iter().find(|w| w.left == 0) {
                let n = window_controls as f64;
                let cross = win.with_y.fixed_view::<3, 3>(0, 0).into_owned();
                let var = xe - (cross + cross.transpose()) / n + win.var / (n * n);
                rpe.push(Spread::of(&(me3(&mu_y) - win.mean / n), &var));
            }
        }
        windows.retain(|w| w.left > 0);
        if control_tick {
            let (loop_m, loop_n) = if t >= m.maneuver_s {
                &integrating
            } else {
                &acquiring
            };
            let eps_part: LoopEps = loop_n.left(&p_t);
            let mc: LoopEps = loop_m.left(&c);
            let mcn: LoopMatrix = loop_n.left::<6, 9, 9>(&mc.transpose()).transpose();
            let mx: LoopMatrix = loop_m.left(&x);
            let mxm: LoopMatrix = loop_m.left(&mx.transpose());
            let npn: LoopMatrix = loop_n.left(&eps_part.transpose());
            x = mxm + mcn + mcn.transpose() + npn;
            x = (x + x.transpose()) * 0.5;
            c = mc + eps_part;
            let now = rate.at(k as f64, &nominal);
            let rate_error = fault * me3(&now);
            let tau_d = now.fixed_rows::<3>(3).into_owned();
            let mut g = LoopVector::zeros();
            g.fixed_rows_mut::<3>(0)
                .copy_from(&(loop_g0.component_mul(&rate_error) + b[0].component_mul(&tau_d)));
            g.fixed_rows_mut::<3>(3)
                .copy_from(&(loop_g1.component_mul(&rate_error) + b[1].component_mul(&tau_d)));
            let my: LoopVector = loop_m.left(&mu_y);
            let ne: LoopVector = loop_n.left(&mu);
            mu_y = my + ne + g;
            for win in &mut windows {
                let wy: SMatrix<f64, 9, 3> = loop_m.left(&win.with_y.transpose());
                let we: SMatrix<f64, 9, 3> = loop_n.left(&win.with_eps.transpose());
                win.with_y = (wy + we).transpose();
            }
        }
    }

    let n = epochs.max(1) as f64;
    Some(SatelliteBudget {
        knowledge_rms_rad: (sq / n).map(f64::sqrt),
        knowledge_mean_rad: mean / n,
        filter_sigma_rad: sigma / n,
        final_filter_sigma_rad: Vector3::new(p_f[(0, 0)], p_f[(1, 1)], p_f[(2, 2)]).map(f64::sqrt),
        ake95_rad: (!ake.is_empty()).then(|| ake.quantile(LEVEL)),
        ape95_rad: (controlled && !ape.is_empty()).then(|| ape.quantile(LEVEL)),
        ape_rms_rad: (controlled && ape_n > 0).then(|| (ape_sq / ape_n as f64).map(f64::sqrt)),
        rpe95_rad: (controlled && !rpe.is_empty()).then(|| rpe.quantile(LEVEL)),
        geometry_rad: 0.0,
        miss_at_target_m95: (controlled && !miss.is_empty()).then(|| miss.quantile(LEVEL)),
        excluded_readings: excluded,
        readings_beyond_gate: beyond_gate,
    })
}

fn me3<const R: usize>(v: &SVector<f64, R>) -> Vector3<f64> {
    v.fixed_rows::<3>(0).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{Celestial, GroundSite, Mission};

    /// The old way: every instant of the window, each index's percentile taken of them all.
    /// It also checks that the instants counted before the analysis are the ones that come.
    struct All {
        expected: usize,
        items: Vec<Spread>,
    }

    impl Keep for All {
        fn push(&mut self, s: Spread) {
            self.items.push(s);
        }
        fn is_empty(&self) -> bool {
            self.items.is_empty()
        }
        fn quantile(&self, p: f64) -> f64 {
            assert_eq!(
                self.items.len(),
                self.expected,
                "instants counted in advance"
            );
            norm_quantile(&self.items, p)
        }
    }

    fn estimated(mut m: Mission, duration_s: f64) -> Mission {
        m.sensors = Some(Mission::seed2_sensors());
        m.sensing = Some(Sensing::Estimated);
        m.sim.duration_s = duration_s;
        m
    }

    /// Satellite `i`'s budget kept bounded against the budget of every instant: equal in every
    /// field, bit for bit; and the longest window's instant count.
    fn same_as_every_instant(m: Mission, i: usize) -> usize {
        let sc = Scenario::new(m).expect("valid");
        let every = satellite_keeping(&sc, i, |expected| All {
            expected,
            items: Vec::new(),
        })
        .expect("sensors");
        let bounded = satellite(&sc, i).expect("sensors");
        assert_eq!(bounded, every);
        let controlled = sc.mission().control.attitude && sc.sensing() == Sensing::Estimated;
        window_instants(&sc, controlled).0
    }

    /// The patent's formation on estimated attitude over 9000 s (721 instants after the
    /// manoeuvre: a stride of 6) and over 30 days at 1 s steps (259,021 instants: a stride of
    /// 2024), the same figures as from every instant.
    #[test]
    fn bounded_budget_is_the_budget_of_every_instant() {
        let short = estimated(Mission::patent_example(), 9000.0);
        assert_eq!(same_as_every_instant(short, 0), 721);
        let mut long = estimated(Mission::patent_example(), 30.0 * 86400.0);
        long.sim.dt_s = 1.0;
        long.sim.control_dt_s = 1.0;
        if let Some(s) = long.sensors.as_mut() {
            s.gyro.dt_s = 1.0;
        }
        assert_eq!(same_as_every_instant(long, 2), 259_021);
    }

    /// A window with gaps (a ground site's pass, samples every 2 s), a star (no miss distance)
    /// and no attitude control (knowledge only): the same figures as from every instant.
    #[test]
    fn bounded_budget_matches_with_passes_a_star_and_no_control() {
        let mut ground = estimated(Mission::patent_example(), 3000.0);
        ground.orbit.radius_m = 6_878_137.0;
        ground.orbit.inclination_deg = 97.4;
        ground.orbit.raan_deg = 149.6;
        ground.orbit.arg_latitude_deg = 35.8;
        ground.orbit.epoch_utc = "2027-03-21T01:30:00Z".into();
        ground.target_mut().position_m = None;
        ground.target_mut().ground = Some(GroundSite {
            latitude_deg: 36.37,
            longitude_deg: 127.36,
            altitude_m: 80.0,
        });
        ground.maneuver_s = 600.0;
        ground.sim.output_interval_s = 2.0;
        let n = same_as_every_instant(ground, 1);
        assert!(n > MAX_NODES && n < 300, "{n} instants in the pass");

        let mut star = estimated(Mission::patent_example(), 4000.0);
        star.target_mut().position_m = None;
        star.target_mut().celestial = Some(Celestial {
            ra_deg: 101.3,
            dec_deg: -16.7,
        });
        same_as_every_instant(star, 0);

        let mut free = estimated(Mission::patent_example(), 4000.0);
        free.control.attitude = false;
        same_as_every_instant(free, 0);
    }
}
