//! The chief's circular orbit and the LVLH frame it carries through inertial space.
//!
//! **Frames.** Inertial `N` is Earth-centred. LVLH `H` (DESIGN.md §1) has its origin at the
//! chief: `ŷ` radial outward, `ẑ` along the orbit angular momentum `r × v`, `x̂ = ŷ × ẑ`, which
//! points *against* the chief's velocity. `H` turns relative to `N` at `ω_hn = n ẑ` with
//! `n = √(μ/ℜ³)` (seed 1, eq 1–3: θ̇ = n, θ̈ = 0).
//!
//! **Placement.** Inclination `i`, right ascension of the ascending node `Ω` and the argument of
//! latitude `u(t) = u₀ + n t` put the frame in `N`:
//!
//! ```text
//! ŷ = [cos Ω cos u − sin Ω sin u cos i,  sin Ω cos u + cos Ω sin u cos i,  sin u sin i]
//! ẑ = [sin Ω sin i,  −cos Ω sin i,  cos i]
//! x̂ = ŷ × ẑ
//! ```
//!
//! `dcm_nh = [x̂ ŷ ẑ]` (columns) maps H components to N components; `q_hn` is the quaternion of
//! `dcm_hn = dcm_nhᵀ` (Shuster, scalar last).
//!
//! **Units.** metres, seconds, radians. **Limits.** Circular Keplerian orbit of a point-mass
//! Earth; no J2, drag or third bodies.

use crate::attitude::Quat;
use crate::jet::{self, JVec, Jet};
use nalgebra::{Matrix3, Vector3};

/// Earth's gravitational parameter μ [m³/s²] (EGM96 / WGS-84).
pub const MU_EARTH_M3_S2: f64 = 3.986004418e14;

/// Why an orbit cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OrbitError {
    /// The radius is not a finite positive number.
    #[error("orbit.radius_m must be a finite number greater than zero, got {0}")]
    Radius(f64),
    /// An angle is not finite.
    #[error("orbit.{field} must be a finite angle, got {value}")]
    Angle {
        /// The mission field.
        field: &'static str,
        /// Its value \[rad\].
        value: f64,
    },
}

/// Earth's equatorial radius \[m\] (WGS-84), below which an orbit radius draws a warning.
pub const EARTH_RADIUS_M: f64 = 6_378_137.0;

/// A circular chief orbit, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircularOrbit {
    radius_m: f64,
    mean_motion_rad_s: f64,
    arg_latitude0_rad: f64,
    /// Columns: ascending-node direction, the in-plane direction 90° ahead of it, orbit normal.
    dcm_n_plane: Matrix3<f64>,
}

impl CircularOrbit {
    /// A circular orbit of radius `radius_m` with the given inclination, RAAN and argument of
    /// latitude at t = 0 (all radians).
    pub fn new(
        radius_m: f64,
        inclination_rad: f64,
        raan_rad: f64,
        arg_latitude0_rad: f64,
    ) -> Result<Self, OrbitError> {
        if !(radius_m.is_finite() && radius_m > 0.0) {
            return Err(OrbitError::Radius(radius_m));
        }
        for (field, value) in [
            ("inclination_deg", inclination_rad),
            ("raan_deg", raan_rad),
            ("arg_latitude_deg", arg_latitude0_rad),
        ] {
            if !value.is_finite() {
                return Err(OrbitError::Angle { field, value });
            }
        }
        let (si, ci) = inclination_rad.sin_cos();
        let (so, co) = raan_rad.sin_cos();
        let node = Vector3::new(co, so, 0.0);
        let normal = Vector3::new(so * si, -co * si, ci);
        let ahead = normal.cross(&node);
        Ok(CircularOrbit {
            radius_m,
            mean_motion_rad_s: (MU_EARTH_M3_S2 / radius_m.powi(3)).sqrt(),
            arg_latitude0_rad,
            dcm_n_plane: Matrix3::from_columns(&[node, ahead, normal]),
        })
    }

    /// Orbit radius ℜ \[m\].
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    /// Mean motion n = θ̇ [rad/s].
    pub fn mean_motion_rad_s(&self) -> f64 {
        self.mean_motion_rad_s
    }

    /// Orbit period 2π/n \[s\].
    pub fn period_s(&self) -> f64 {
        std::f64::consts::TAU / self.mean_motion_rad_s
    }

    /// `dcm_nh(t)`: H components → N components; columns x̂, ŷ, ẑ.
    pub fn dcm_nh(&self, t_s: f64) -> Matrix3<f64> {
        let (su, cu) = (self.arg_latitude0_rad + self.mean_motion_rad_s * t_s).sin_cos();
        let p = &self.dcm_n_plane;
        let y = p.column(0) * cu + p.column(1) * su;
        let z = p.column(2).into_owned();
        Matrix3::from_columns(&[y.cross(&z), y, z])
    }

    /// `q_hn(t)`: the attitude of LVLH relative to inertial, `A(q_hn) = dcm_hn = dcm_nhᵀ`.
    pub fn q_hn(&self, t_s: f64) -> Quat {
        Quat::from_attitude_matrix(&self.dcm_nh(t_s).transpose())
    }

    /// Chief position and velocity in N [m, m/s].
    pub fn chief_state_n(&self, t_s: f64) -> (Vector3<f64>, Vector3<f64>) {
        self.chief_state_in(&self.dcm_nh(t_s))
    }

    /// Chief position and velocity in N [m, m/s] when LVLH's attitude is `dcm` (= `dcm_nh(t)`).
    pub(crate) fn chief_state_in(&self, dcm: &Matrix3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let r = dcm.column(1) * self.radius_m;
        // v = ω_hn × r = n ẑ × (ℜ ŷ) = −n ℜ x̂.
        let v = dcm.column(0) * (-self.mean_motion_rad_s * self.radius_m);
        (r, v)
    }

    /// The LVLH axes `x̂, ŷ, ẑ` in N components at `t_s`, with their first two time
    /// derivatives (jets in time).
    pub(crate) fn axes_jets(&self, t_s: f64) -> [JVec; 3] {
        let n = self.mean_motion_rad_s;
        let (su, cu) = Jet::new(self.arg_latitude0_rad + n * t_s, n, 0.0).sin_cos();
        let p = &self.dcm_n_plane;
        let y: JVec = std::array::from_fn(|i| cu.scale(p[(i, 0)]) + su.scale(p[(i, 1)]));
        let z = jet::jvec(&p.column(2).into_owned());
        [jet::cross(&y, &z), y, z]
    }

    /// LVLH's rate relative to N, in H components: (0, 0, n).
    pub fn omega_hn_h(&self) -> Vector3<f64> {
        Vector3::new(0.0, 0.0, self.mean_motion_rad_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equatorial_frame_follows_the_definition() {
        let o = CircularOrbit::new(7.2e6, 0.0, 0.0, 0.0).unwrap();
        let quarter = o.period_s() / 4.0;
        let d = o.dcm_nh(quarter);
        // u = 90°: radial along N +y, normal N +z, x̂ = ŷ × ẑ = N +x (against the velocity −x).
        assert!((d.column(1) - Vector3::y()).norm() < 1e-15);
        assert!((d.column(2) - Vector3::z()).norm() < 1e-15);
        assert!((d.column(0) - Vector3::x()).norm() < 1e-15);
        let (r, v) = o.chief_state_n(quarter);
        assert!(r.cross(&v).normalize().dot(&d.column(2)) > 1.0 - 1e-15);
        assert!((v.norm() - (MU_EARTH_M3_S2 / 7.2e6).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn inclined_frame_is_orthonormal_and_rotates_at_n() {
        let o = CircularOrbit::new(7.0e6, 0.9, 2.1, 0.3).unwrap();
        let (t, h) = (1234.5, 1e-3);
        let d = o.dcm_nh(t);
        assert!((d.transpose() * d - Matrix3::identity()).norm() < 1e-15);
        assert!((d.determinant() - 1.0).abs() < 1e-15);
        // ḋcm_nh = dcm_nh [ω_hn×]: check by central difference.
        let rate = (o.dcm_nh(t + h) - o.dcm_nh(t - h)) / (2.0 * h);
        let expected = d * o.omega_hn_h().cross_matrix();
        assert!(
            (rate - expected).norm() < 1e-12,
            "{}",
            (rate - expected).norm()
        );
        // The quaternion carries the same matrix.
        assert!((o.q_hn(t).attitude_matrix() - d.transpose()).norm() < 1e-15);
        // Ascending node at u = 0: the radial direction is in the equator, going north.
        let o0 = CircularOrbit::new(7.0e6, 0.9, 2.1, 0.0).unwrap();
        let (r, v) = o0.chief_state_n(0.0);
        assert!(r.z.abs() < 1e-6 && v.z > 0.0);
    }

    #[test]
    fn invalid_orbits_are_errors() {
        assert_eq!(
            CircularOrbit::new(0.0, 0.0, 0.0, 0.0),
            Err(OrbitError::Radius(0.0))
        );
        assert!(matches!(
            CircularOrbit::new(7e6, f64::NAN, 0.0, 0.0),
            Err(OrbitError::Angle {
                field: "inclination_deg",
                ..
            })
        ));
    }
}
