//! Truth dynamics of one satellite: relative translation in LVLH and attitude in inertial space,
//! integrated together by classical RK4.
//!
//! **Frames and units.** Position `r_h` \[m\] and velocity `v_h` [m/s] of the satellite relative
//! to the chief, LVLH components (DESIGN.md §1). Attitude `q_bn` (Shuster, scalar last,
//! inertial → body) and body rate `ω_bn_b` [rad/s] relative to inertial, body components.
//! Thrust acceleration `a_h` [m/s²] in LVLH, torque `τ_b` [N·m] in body axes.
//!
//! **Translation, seed 1 eq 1–3** (θ̇ = n, θ̈ = 0 on the circular orbit, r = |(x, y+ℜ, z)|):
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
//!
//! **Attitude, seed 1 eq 4–6:** `q̇ = ½ Ω(ω) q`, `Ω(ω) = [[−[ω×], ω], [−ωᵀ, 0]]` and
//! `J ω̇ = −ω × Jω + τ` with a diagonal inertia `J`.
//!
//! **Integration (DESIGN.md §3).** One RK4 step of length `dt` over the 13-element state with
//! the inputs held (zero-order hold); the quaternion is renormalised after the step.
//!
//! **Limits.** Point-mass Earth, circular chief orbit; no disturbance torques or forces.

use crate::attitude::Quat;
use nalgebra::{SVector, Vector3};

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
    /// Thrust acceleration, LVLH [m/s²].
    pub accel_h_m_s2: Vector3<f64>,
    /// Torque, body axes [N·m].
    pub torque_b_nm: Vector3<f64>,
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

    /// ω̇ = J⁻¹(−ω × Jω + τ) (eq 6).
    #[inline]
    pub fn euler(&self, w: &Vector3<f64>, torque: &Vector3<f64>) -> Vector3<f64> {
        (torque - w.cross(&self.times(w))).component_mul(&self.inv)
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

fn pack(s: &SatState) -> State13 {
    let mut x = State13::zeros();
    x.fixed_rows_mut::<3>(0).copy_from(&s.r_h_m);
    x.fixed_rows_mut::<3>(3).copy_from(&s.v_h_m_s);
    x.fixed_rows_mut::<3>(6).copy_from(&s.q_bn.v);
    x[9] = s.q_bn.s;
    x.fixed_rows_mut::<3>(10).copy_from(&s.omega_bn_b);
    x
}

#[inline]
fn derivative(orbit: &RelativeOrbit, inertia: &Inertia, u: &Actuation, x: &State13) -> State13 {
    let r: Vector3<f64> = x.fixed_rows::<3>(0).into_owned();
    let v: Vector3<f64> = x.fixed_rows::<3>(3).into_owned();
    let q = Quat {
        v: x.fixed_rows::<3>(6).into_owned(),
        s: x[9],
    };
    let w: Vector3<f64> = x.fixed_rows::<3>(10).into_owned();
    let a = orbit.gravity_h(&r, &v) + u.accel_h_m_s2;
    let q_dot = quat_rate(&q, &w);
    let w_dot = inertia.euler(&w, &u.torque_b_nm);
    let mut d = State13::zeros();
    d.fixed_rows_mut::<3>(0).copy_from(&v);
    d.fixed_rows_mut::<3>(3).copy_from(&a);
    d.fixed_rows_mut::<3>(6).copy_from(&q_dot.v);
    d[9] = q_dot.s;
    d.fixed_rows_mut::<3>(10).copy_from(&w_dot);
    d
}

/// One RK4 step of `dt_s` with `u` held; the quaternion is renormalised afterwards.
pub fn rk4_step(
    orbit: &RelativeOrbit,
    inertia: &Inertia,
    state: &SatState,
    u: &Actuation,
    dt_s: f64,
) -> SatState {
    let x = pack(state);
    let f = |x: &State13| derivative(orbit, inertia, u, x);
    let k1 = f(&x);
    let k2 = f(&(x + k1 * (0.5 * dt_s)));
    let k3 = f(&(x + k2 * (0.5 * dt_s)));
    let k4 = f(&(x + k3 * dt_s));
    let y = x + (k1 + (k2 + k3) * 2.0 + k4) * (dt_s / 6.0);
    SatState {
        r_h_m: y.fixed_rows::<3>(0).into_owned(),
        v_h_m_s: y.fixed_rows::<3>(3).into_owned(),
        q_bn: Quat {
            v: y.fixed_rows::<3>(6).into_owned(),
            s: y[9],
        }
        .normalized(),
        omega_bn_b: y.fixed_rows::<3>(10).into_owned(),
    }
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
}
