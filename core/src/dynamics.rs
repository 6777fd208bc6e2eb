//! Truth dynamics of one satellite: its translation relative to the chief and its attitude in
//! inertial space, integrated together by classical RK4.
//!
//! **Frames and units.** Position `r_h` \[m\] and velocity `v_h` [m/s] of the satellite relative
//! to the chief, LVLH components (DESIGN.md §1). Attitude `q_bn` (Shuster, scalar last,
//! inertial → body) and body rate `ω_bn_b` [rad/s] relative to inertial, body axes. The
//! thrusters' force `F_b` \[N\] in body axes (it turns with the body), torque `τ_b` [N·m] in
//! body axes.
//!
//! **Translation about a circular chief, seed 1 eq 1–3** (θ̇ = n, θ̈ = 0,
//! r = |(x, y+ℜ, z)|), [`rk4_step`]:
//!
//! ```text
//! ẍ =  2nẏ + n²x − μx/r³ + a_x
//! ÿ = −2nẋ + n²y − μ((y+ℜ)/r³ − 1/ℜ²) + a_y
//! z̈ = −μz/r³ + a_z
//! ```
//!
//! evaluated without cancellation: with μ/ℜ³ = n², `ρ = (r² − ℜ²)/ℜ² = (x² + y(2ℜ+y) + z²)/ℜ²`
//! and `f = (ℜ/r)³ − 1 = −ρ(s + 1/(s+1))/((1+ρ)s)`, `s = r/ℜ = √(1+ρ)`, the right side is
//! exactly `ẍ = 2nẏ − n²x f`, `ÿ = −2nẋ − n²(y+ℜ) f`, `z̈ = −n²z(1+f)`. The printed form
//! subtracts two numbers near 7.7 m/s² to get a few 1e-5 m/s²; this one keeps every digit.
//! The thrust acceleration is `a = dcm_hn(t) A(q_bn)ᵀ F_b / m` at every stage (DESIGN.md §9).
//!
//! **Translation with J2 or drag** ([`rk4_step_perturbed`], DESIGN.md §9): the chief `r_c` and
//! the satellite's inertial offset `δr = r − r_c` are integrated together in N,
//!
//! ```text
//! δr̈ = g(r_c + δr) − g(r_c) + a_p(r_c + δr, sat) − a_p(r_c, chief) + A(q_bn)ᵀ F_b / m
//! g(r_c + δr) − g(r_c) = −(μ/R³)(δr(1 + f) + r_c f),   ρ = (2 r_c·δr + |δr|²)/R²
//! ```
//!
//! with the same cancellation-free `f`; the LVLH state is read off the chief's frame at each
//! tick ([`crate::chief::Lvlh::to_lvlh`]).
//!
//! **The controllers' model of the true frame** ([`relative_acceleration_h`], `control.model:
//! TrueFrame`): the relative motion seen in a frame turning at `ω` with `ω̇`,
//! `F = g(r_c + X) − g(r_c) − 2ω × Ẋ − ω̇ × X − ω × (ω × X)`, `r_c = (0, ℜ, 0)` at the chief's
//! actual radius: eq 1–3 with the chief's actual θ̇, θ̈ and radius (and the frame's turn about
//! the radial axis), the differential perturbations left out.
//!
//! **Attitude, seed 1 eq 4–6, as a gyrostat (DESIGN.md §10):** `q̇ = ½ Ω(ω) q`,
//! `Ω(ω) = [[−[ω×], ω], [−ωᵀ, 0]]` and
//!
//! ```text
//! J ω̇ = τ_ext − ω × (J ω + h_w) − ḣ_w,     τ_ext = τ_thrusters + τ_gg + τ_aero + τ_mag
//! ```
//!
//! with a diagonal inertia `J`, the wheels' momentum `h_w` relative to the body (body axes
//! \[N·m·s\]), their torque on the body `−ḣ_w` and, when on, the disturbance torques
//! ([`crate::perturbations::Torques`]): the gravity gradient `τ_gg = 3μ/r³ r̂_b × J r̂_b` of the
//! satellite's geocentric position, the drag force at the centre of pressure
//! `τ_aero = ρ_cp × A(q) m a_D` (with an integrated chief, at every stage), and `τ_mag = m_b ×
//! A(q) B_n` with the Earth's field at the chief held over the tick. Over a step the wheels'
//! torque is held, so `h_w(s) = h_w(0) + ḣ_w s` at each RK4 stage. Torque-free, the inertial
//! angular momentum `A(q)ᵀ(J ω + h_w)` is conserved, and with the wheels held (`ḣ_w = 0`) so is
//! `½ ωᵀ J ω`.
//!
//! **Integration (DESIGN.md §3).** One RK4 step of length `h` with the inputs held (zero-order
//! hold; the caller splits a tick where a pulse ends); the quaternion is renormalised after the
//! step.
//!
//! **Limits.** Rigid body with fixed inertia and centre of mass; the wheels are ideal momentum
//! stores about the body axes (their own inertia is in `J`, their friction and jitter are not
//! modelled).

use crate::attitude::Quat;
use crate::chief::{ChiefModel, ChiefState, FrameMotion};
use crate::orbit::CircularOrbit;
use crate::perturbations::{TorqueEnvironment, Torques, drag_acceleration};
use crate::rk4;
use nalgebra::{Matrix3, SVector, Vector3};

/// The full truth state of one satellite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SatState {
    /// Position relative to the chief, LVLH \[m\].
    pub r_h_m: Vector3<f64>,
    /// Velocity relative to the chief, LVLH [m/s] (the derivative of `r_h_m` in H).
    pub v_h_m_s: Vector3<f64>,
    /// Attitude, inertial → body.
    pub q_bn: Quat,
    /// Body rate relative to inertial, body axes [rad/s].
    pub omega_bn_b: Vector3<f64>,
}

/// Inputs held over one integration step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Actuation {
    /// The thrusters' force, body axes \[N\]: it turns with the body.
    pub force_b_n: Vector3<f64>,
    /// 1/mass \[1/kg\] (0 with no thrust).
    pub inv_mass_kg: f64,
    /// Torque of the thrusters and the wheels, body axes [N·m] (the wheels' is `−ḣ_w`).
    pub torque_b_nm: Vector3<f64>,
    /// The wheels' momentum relative to the body at the step's start, body axes [N·m·s].
    pub wheel_h_b_nms: Vector3<f64>,
    /// Its rate over the step, `ḣ_w` [N·m] (minus the wheels' torque on the body).
    pub wheel_h_rate_b_nm: Vector3<f64>,
}

/// What one satellite's truth reads of the world during a step.
#[derive(Clone, Copy, Debug)]
pub struct World<'a> {
    /// The relative-orbit equations of the circular chief (without J2 or drag).
    pub relative: &'a RelativeOrbit,
    /// The chief: circular, or integrated under the perturbations.
    pub chief: &'a ChiefModel,
    /// The satellite's inertia.
    pub inertia: &'a Inertia,
    /// The disturbance torques that act.
    pub torques: Torques,
    /// The Earth's magnetic field at the chief during the step, N \[T\] (with the magnetic
    /// torque).
    pub field_n_t: Vector3<f64>,
    /// The satellite's mass \[kg\] (the drag force of the aerodynamic torque).
    pub mass_kg: f64,
    /// The satellite's `c_d a / m` [m²/kg] (drag, when on).
    pub ballistic_m2_kg: f64,
}

/// The constants of the relative-orbit equations for one chief orbit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RelativeOrbit {
    radius_m: f64,
    n: f64,
    n2: f64,
    inv_radius2: f64,
}

impl RelativeOrbit {
    /// Equations for a chief on a circular orbit of radius `radius_m` with mean motion `n`
    /// [rad/s]; `n² = μ/ℜ³`.
    pub fn new(radius_m: f64, mean_motion_rad_s: f64) -> Self {
        RelativeOrbit {
            radius_m,
            n: mean_motion_rad_s,
            n2: mean_motion_rad_s * mean_motion_rad_s,
            inv_radius2: 1.0 / (radius_m * radius_m),
        }
    }

    /// F(X, Ẋ): the thrust-free right side of eq 1–3 [m/s²] (the patent's eq 35).
    #[inline]
    pub fn gravity_h(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        let (x, y, z) = (r.x, r.y, r.z);
        let rho = (x * x + y * (2.0 * self.radius_m + y) + z * z) * self.inv_radius2;
        let s = (1.0 + rho).sqrt();
        let f = -rho * (s + 1.0 / (s + 1.0)) / ((1.0 + rho) * s);
        Vector3::new(
            2.0 * self.n * v.y - self.n2 * x * f,
            -2.0 * self.n * v.x - self.n2 * (y + self.radius_m) * f,
            -self.n2 * z * (1.0 + f),
        )
    }
}

/// Diagonal inertia and its inverse [kg·m²].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    j: Vector3<f64>,
    inv: Vector3<f64>,
}

impl Inertia {
    /// Principal moments (J1, J2, J3); the caller has checked they are positive.
    pub fn new(j: [f64; 3]) -> Self {
        let j = Vector3::from(j);
        Inertia {
            j,
            inv: j.map(|v| 1.0 / v),
        }
    }

    /// The principal moments.
    pub fn moments(&self) -> Vector3<f64> {
        self.j
    }

    /// J ω.
    #[inline]
    pub fn times(&self, w: &Vector3<f64>) -> Vector3<f64> {
        self.j.component_mul(w)
    }

    /// ω̇ = J⁻¹(τ − ω × (Jω + h_w)) (eq 6 for a gyrostat; `τ` includes the wheels' `−ḣ_w`).
    #[inline]
    pub fn euler(
        &self,
        w: &Vector3<f64>,
        wheel_h: &Vector3<f64>,
        torque: &Vector3<f64>,
    ) -> Vector3<f64> {
        (torque - w.cross(&(self.times(w) + wheel_h))).component_mul(&self.inv)
    }
}

/// q̇ = ½ Ω(ω) q (eq 4–5; DESIGN.md §1), as a Shuster quaternion (not normalised).
#[inline]
pub fn quat_rate(q: &Quat, w: &Vector3<f64>) -> Quat {
    Quat {
        v: (w * q.s - w.cross(&q.v)) * 0.5,
        s: -0.5 * w.dot(&q.v),
    }
}

type State13 = SVector<f64, 13>;
type State19 = SVector<f64, 19>;

fn pack(s: &SatState) -> State13 {
    let mut x = State13::zeros();
    x.fixed_rows_mut::<3>(0).copy_from(&s.r_h_m);
    x.fixed_rows_mut::<3>(3).copy_from(&s.v_h_m_s);
    x.fixed_rows_mut::<3>(6).copy_from(&s.q_bn.v);
    x[9] = s.q_bn.s;
    x.fixed_rows_mut::<3>(10).copy_from(&s.omega_bn_b);
    x
}

fn vec3<const N: usize>(x: &SVector<f64, N>, at: usize) -> Vector3<f64> {
    x.fixed_rows::<3>(at).into_owned()
}

fn quat_at<const N: usize>(x: &SVector<f64, N>, at: usize) -> Quat {
    Quat {
        v: vec3(x, at),
        s: x[at + 3],
    }
}

/// The attitude part of the derivative (q̇, ω̇) into `d` from `at`, `into_s` into the step,
/// under `u` (its torque and the wheels' momentum) and, when any acts, the disturbance torques
/// in `env`.
#[inline]
fn attitude_rate<const N: usize>(
    world: &World,
    x: &SVector<f64, N>,
    at: usize,
    u: &Actuation,
    into_s: f64,
    env: Option<&TorqueEnvironment>,
    d: &mut SVector<f64, N>,
) {
    let q = quat_at(x, at);
    let w = vec3(x, at + 4);
    let q_dot = quat_rate(&q, &w);
    let wheel_h = u.wheel_h_b_nms + u.wheel_h_rate_b_nm * into_s;
    let torque = &u.torque_b_nm;
    let w_dot = match env {
        Some(env) => {
            let external = world.torques.torque_b(&world.inertia.moments(), &q, env);
            world.inertia.euler(&w, &wheel_h, &(torque + external))
        }
        None => world.inertia.euler(&w, &wheel_h, torque),
    };
    d.fixed_rows_mut::<3>(at).copy_from(&q_dot.v);
    d[at + 3] = q_dot.s;
    d.fixed_rows_mut::<3>(at + 4).copy_from(&w_dot);
}

/// The gravity difference `g(r_c + δr) − g(r_c)` of the point-mass Earth [m/s²], without
/// cancellation (module docs): `−(μ/R³)(δr(1 + f) + r_c f)`.
#[inline]
pub fn gravity_difference(r_c: &Vector3<f64>, dr: &Vector3<f64>) -> Vector3<f64> {
    let big_r2 = r_c.norm_squared();
    let rho = (2.0 * r_c.dot(dr) + dr.norm_squared()) / big_r2;
    let s = (1.0 + rho).sqrt();
    let f = -rho * (s + 1.0 / (s + 1.0)) / ((1.0 + rho) * s);
    (dr * (1.0 + f) + r_c * f) * (-crate::orbit::MU_EARTH_M3_S2 / (big_r2 * big_r2.sqrt()))
}

/// F(X, Ẋ) of eq 35 about a chief whose frame moves as `frame` (the controllers' model
/// `TrueFrame` under J2 and drag): the point-mass gravity difference at the chief's actual
/// radius and the frame's apparent accelerations [m/s²], LVLH components,
///
/// ```text
/// F = g(r_c + X) − g(r_c) − 2 ω × Ẋ − ω̇ × X − ω × (ω × X),   r_c = (0, ℜ, 0)
/// ```
///
/// On the circular chief (`ω = (0, 0, n)`, `ω̇ = 0`, `n² = μ/ℜ³`) this is eq 1–3
/// ([`RelativeOrbit::gravity_h`]). The satellite's perturbations relative to the chief's are
/// not modelled.
#[inline]
pub fn relative_acceleration_h(
    frame: &FrameMotion,
    r: &Vector3<f64>,
    v: &Vector3<f64>,
) -> Vector3<f64> {
    let (w, w_dot) = (&frame.omega_hn_h, &frame.omega_dot_hn_h);
    let gravity = gravity_difference(&Vector3::new(0.0, frame.radius_m, 0.0), r);
    gravity - w.cross(v) * 2.0 - w_dot.cross(r) - w.cross(&w.cross(r))
}

impl<'a> World<'a> {
    /// A world of `relative` and `chief` for a body of `inertia`, with no gravity gradient and
    /// no drag on the satellite.
    pub fn new(relative: &'a RelativeOrbit, chief: &'a ChiefModel, inertia: &'a Inertia) -> Self {
        World {
            relative,
            chief,
            inertia,
            torques: Torques::default(),
            field_n_t: Vector3::zeros(),
            mass_kg: 1.0,
            ballistic_m2_kg: 0.0,
        }
    }
}

/// One RK4 step of `h_s` from `t0_s` with `u` held, for the circular chief (relative state in
/// H, eq 1–3); the quaternion is renormalised afterwards. The body-fixed force and the
/// gravity gradient read LVLH's attitude at each stage, `dcm_nh(t)` of the circular orbit.
pub fn rk4_step(world: &World, state: &SatState, u: &Actuation, t0_s: f64, h_s: f64) -> SatState {
    rk4_step_in(world, state, u, t0_s, h_s, None)
}

/// LVLH's attitude at an RK4 step's three stage times `t0`, `t0 + h/2`, `t0 + h`:
/// `dcm_nh` of the circular orbit (the same for every satellite stepped over the same times).
pub type StageFrames = [Matrix3<f64>; 3];

/// The circular orbit's [`StageFrames`] of a step of `h_s` from `t0_s`.
pub fn stage_frames(orbit: &CircularOrbit, t0_s: f64, h_s: f64) -> StageFrames {
    [
        orbit.dcm_nh(t0_s),
        orbit.dcm_nh(t0_s + 0.5 * h_s),
        orbit.dcm_nh(t0_s + h_s),
    ]
}

/// [`rk4_step`] with the step's [`StageFrames`] when they were computed once for the
/// formation (`frames`, for exactly this `t0_s` and `h_s`): bit for bit the same step.
pub fn rk4_step_in(
    world: &World,
    state: &SatState,
    u: &Actuation,
    t0_s: f64,
    h_s: f64,
    frames: Option<&StageFrames>,
) -> SatState {
    let x = pack(state);
    let orbit = world.chief.orbit();
    let thrust = u.force_b_n != Vector3::zeros();
    let gravity_gradient = world.torques.gravity_gradient;
    let frames = (thrust || gravity_gradient).then(|| {
        frames
            .copied()
            .unwrap_or_else(|| stage_frames(orbit, t0_s, h_s))
    });
    let radius = orbit.radius_m();
    let y = rk4::step(&x, h_s, |stage, x| {
        let r = vec3(x, 0);
        let v = vec3(x, 3);
        let mut a = world.relative.gravity_h(&r, &v);
        let dcm_nh = frames.as_ref().map(|f| &f[stage]);
        if thrust && let Some(dcm) = dcm_nh {
            let q = quat_at(x, 6);
            a += dcm.transpose() * q.transform_inverse(&u.force_b_n) * u.inv_mass_kg;
        }
        let mut d = State13::zeros();
        d.fixed_rows_mut::<3>(0).copy_from(&v);
        d.fixed_rows_mut::<3>(3).copy_from(&a);
        // No drag about the circular chief: the torques are the gravity gradient's and the
        // magnetic one.
        let env = world.torques.any().then(|| TorqueEnvironment {
            r_n_m: match dcm_nh {
                Some(dcm) if gravity_gradient => dcm * (r + Vector3::new(0.0, radius, 0.0)),
                _ => Vector3::zeros(),
            },
            drag_n_n: Vector3::zeros(),
            field_n_t: world.field_n_t,
        });
        let into_s = stage as f64 * 0.5 * h_s;
        attitude_rate(world, x, 6, u, into_s, env.as_ref(), &mut d);
        d
    });
    SatState {
        r_h_m: vec3(&y, 0),
        v_h_m_s: vec3(&y, 3),
        q_bn: quat_at(&y, 6).normalized(),
        omega_bn_b: vec3(&y, 10),
    }
}

/// A satellite's offset from the chief in N: position and velocity differences [m, m/s].
pub type InertialOffset = [Vector3<f64>; 2];

/// One RK4 step of `h_s` with `u` held, for the integrated chief (J2 or drag): the chief
/// (from `chief`) and the satellite's offset `offset` from it, both in N, are integrated
/// together, `δr̈ = g(r_c + δr) − g(r_c) + a_p(sat) − a_p(chief) + A(q)ᵀF/m`; the attitude
/// beside them. Returns the chief, the offset and the attitude and rate after the step (the
/// quaternion renormalised).
pub fn rk4_step_perturbed(
    world: &World,
    chief: &ChiefState,
    offset: &InertialOffset,
    state: &SatState,
    u: &Actuation,
    h_s: f64,
) -> (ChiefState, InertialOffset, Quat, Vector3<f64>) {
    let mut x = State19::zeros();
    x.fixed_rows_mut::<3>(0).copy_from(&chief.r_n_m);
    x.fixed_rows_mut::<3>(3).copy_from(&chief.v_n_m_s);
    x.fixed_rows_mut::<3>(6).copy_from(&offset[0]);
    x.fixed_rows_mut::<3>(9).copy_from(&offset[1]);
    x.fixed_rows_mut::<3>(12).copy_from(&state.q_bn.v);
    x[15] = state.q_bn.s;
    x.fixed_rows_mut::<3>(16).copy_from(&state.omega_bn_b);
    let model = world.chief;
    let p = model.perturbations();
    let y = rk4::step(&x, h_s, |stage, x| {
        let (rc, vc, dr, dv) = (vec3(x, 0), vec3(x, 3), vec3(x, 6), vec3(x, 9));
        let (r, v) = (rc + dr, vc + dv);
        let mut a = gravity_difference(&rc, &dr) + p.acceleration(&r, &v, world.ballistic_m2_kg)
            - p.acceleration(&rc, &vc, model.ballistic_m2_kg());
        if u.inv_mass_kg != 0.0 {
            a += quat_at(x, 12).transform_inverse(&u.force_b_n) * u.inv_mass_kg;
        }
        let mut d = State19::zeros();
        d.fixed_rows_mut::<3>(0).copy_from(&vc);
        d.fixed_rows_mut::<3>(3)
            .copy_from(&model.acceleration(&rc, &vc));
        d.fixed_rows_mut::<3>(6).copy_from(&dv);
        d.fixed_rows_mut::<3>(9).copy_from(&a);
        let env = world.torques.any().then(|| TorqueEnvironment {
            r_n_m: r,
            drag_n_n: match (&p.drag, world.torques.cp_offset_b_m) {
                (Some(atm), Some(_)) => {
                    drag_acceleration(atm, &r, &v, world.ballistic_m2_kg) * world.mass_kg
                }
                _ => Vector3::zeros(),
            },
            field_n_t: world.field_n_t,
        });
        attitude_rate(
            world,
            x,
            12,
            u,
            stage as f64 * 0.5 * h_s,
            env.as_ref(),
            &mut d,
        );
        d
    });
    (
        ChiefState {
            r_n_m: vec3(&y, 0),
            v_n_m_s: vec3(&y, 3),
        },
        [vec3(&y, 6), vec3(&y, 9)],
        quat_at(&y, 12).normalized(),
        vec3(&y, 16),
    )
}

impl SatState {
    /// Every component is finite.
    pub fn is_finite(&self) -> bool {
        self.r_h_m.iter().all(|c| c.is_finite())
            && self.v_h_m_s.iter().all(|c| c.is_finite())
            && self.q_bn.v.iter().all(|c| c.is_finite())
            && self.q_bn.s.is_finite()
            && self.omega_bn_b.iter().all(|c| c.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orbit::MU_EARTH_M3_S2;

    #[test]
    fn cancellation_free_gravity_equals_the_printed_form() {
        let big_r: f64 = 7.2e6;
        let n = (MU_EARTH_M3_S2 / big_r.powi(3)).sqrt();
        let orbit = RelativeOrbit::new(big_r, n);
        let (r, v) = (Vector3::new(3e4, -2e4, 5e4), Vector3::new(0.3, -1.0, 2.0));
        let rr = (r.x * r.x + (r.y + big_r).powi(2) + r.z * r.z)
            .sqrt()
            .powi(3);
        // The printed eq 1–3, with μ = n² ℜ³ so both forms use the same constants.
        let mu = n * n * big_r.powi(3);
        let printed = Vector3::new(
            2.0 * n * v.y + n * n * r.x - mu * r.x / rr,
            -2.0 * n * v.x + n * n * r.y - mu * ((r.y + big_r) / rr - 1.0 / (big_r * big_r)),
            -mu * r.z / rr,
        );
        let ours = orbit.gravity_h(&r, &v);
        // At 50 km the printed form still has about 10 good digits.
        assert!(
            (ours - printed).norm() < 1e-10 * printed.norm(),
            "{ours} {printed}"
        );
        // Linearised (Hill–Clohessy–Wiltshire) limit for a tiny offset: ÿ = 3n²y, z̈ = −n²z.
        let tiny = orbit.gravity_h(&Vector3::new(0.0, 1e-3, 1e-3), &Vector3::zeros());
        assert!((tiny.y / (3.0 * n * n * 1e-3) - 1.0).abs() < 1e-8);
        assert!((tiny.z / (-n * n * 1e-3) - 1.0).abs() < 1e-8);
    }

    #[test]
    fn the_true_frame_model_is_the_relative_motion_seen_in_the_turning_frame() {
        use crate::chief::{ChiefPath, FrameMotion};
        use crate::orbit::CircularOrbit;
        use crate::perturbations::Perturbations;
        // On the circular chief the model is eq 1–3.
        let orbit = CircularOrbit::new(6.878137e6, 1.7, 0.4, 0.3).unwrap();
        let circular = FrameMotion::circular(&orbit);
        let relative = RelativeOrbit::new(orbit.radius_m(), orbit.mean_motion_rad_s());
        let (x, v) = (
            Vector3::new(86.6, -20.0, -50.0),
            Vector3::new(0.01, 0.03, -0.02),
        );
        let (a, b) = (
            relative_acceleration_h(&circular, &x, &v),
            relative.gravity_h(&x, &v),
        );
        assert!((a - b).norm() < 1e-15 * b.norm(), "{a} {b}");
        // Truth, another way: a deputy falling freely beside a chief that J2 and drag move
        // (the deputy feels the chief's own perturbation, so only the point-mass difference
        // acts between them), integrated in N by RK4 at 1 ms and seen in the chief's frame;
        // its LVLH acceleration by central differences over ±1 s (error ~ n⁴ X h² ≈ 1e-10).
        let p = Perturbations {
            j2: true,
            drag: Some(Default::default()),
        };
        let chief = ChiefModel::new(orbit, p, 0.02);
        let path = ChiefPath::new(&chief, 0.5, 1000.0);
        let (t0, h) = (600.0, 1.0);
        let start = path.lvlh(t0 - h);
        let [mut dr, mut dv] = start.to_inertial(&x, &v);
        let step = 1e-3;
        let mut seen = Vec::new();
        for k in 0..=2000 {
            let t = t0 - h + k as f64 * step;
            if k % 1000 == 0 {
                seen.push(path.lvlh(t).to_lvlh(&dr, &dv));
            }
            let f = |tau: f64, y: &nalgebra::SVector<f64, 6>| {
                let r_c = path.position_n_m(tau);
                let d = y.fixed_rows::<3>(0).into_owned();
                let acc = gravity_difference(&r_c, &d);
                nalgebra::SVector::<f64, 6>::new(y[3], y[4], y[5], acc.x, acc.y, acc.z)
            };
            let y = nalgebra::SVector::<f64, 6>::new(dr.x, dr.y, dr.z, dv.x, dv.y, dv.z);
            let k1 = f(t, &y);
            let k2 = f(t + 0.5 * step, &(y + k1 * (0.5 * step)));
            let k3 = f(t + 0.5 * step, &(y + k2 * (0.5 * step)));
            let k4 = f(t + step, &(y + k3 * step));
            let y = y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (step / 6.0);
            dr = y.fixed_rows::<3>(0).into_owned();
            dv = y.fixed_rows::<3>(3).into_owned();
        }
        let [[xm, _], [x0, v0], [xp, _]] = [seen[0], seen[1], seen[2]];
        let accel = (xp - x0 * 2.0 + xm) / (h * h);
        let frame = path.lvlh(t0).motion();
        let modelled = relative_acceleration_h(&frame, &x0, &v0);
        let patent = relative.gravity_h(&x0, &v0);
        eprintln!(
            "true frame {:.3e}, circular model {:.3e} m/s² off the truth",
            (modelled - accel).norm(),
            (patent - accel).norm()
        );
        assert!((modelled - accel).norm() < 2e-10, "{modelled} {accel}");
        // The circular model misses the frame's true rate and radius by far more.
        assert!((patent - accel).norm() > 1e-8);
    }
}
