//! The chief, the formation's reference point, and the LVLH frame it carries (DESIGN.md §9).
//!
//! **Frames and units.** Inertial `N` (GCRS), metres and seconds. LVLH `H` is built from the
//! chief's state: `ŷ = r̂`, `ẑ = ĥ = unit(r × v)`, `x̂ = ŷ × ẑ` (DESIGN.md §1).
//!
//! **Two chiefs.** Without J2 or drag the chief is the circular orbit of [`CircularOrbit`],
//! in closed form, and H turns at `(0, 0, n)`. With either, the chief is a free point under
//! the same gravity as the satellites (point mass + the perturbations on, its own drag only
//! if the orbit section gives it an area), integrated by RK4 on the run's ticks, and H turns
//! at
//!
//! ```text
//! ω_hn_h = [0, (r/h)(a_p · ĥ), h/r²],   h = |r × v|
//! ```
//!
//! where `a_p` is the chief's perturbing acceleration: the orbit plane turns about `r̂`.
//!
//! **Limits.** The chief's RK4 step is the run's `dt`; its error stays common to every
//! satellite, whose offsets are integrated relative to it ([`crate::dynamics`]).

use crate::attitude::Quat;
use crate::orbit::{CircularOrbit, MU_EARTH_M3_S2};
use crate::perturbations::Perturbations;
use crate::rk4;
use nalgebra::{Matrix3, SVector, Vector3};

/// The chief's inertial position and velocity [m, m/s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChiefState {
    /// Position, N \[m\].
    pub r_n_m: Vector3<f64>,
    /// Velocity, N [m/s].
    pub v_n_m_s: Vector3<f64>,
}

/// The LVLH frame at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lvlh {
    /// H components → N components; columns x̂, ŷ, ẑ.
    pub dcm_nh: Matrix3<f64>,
    /// H's rate relative to N, H components [rad/s].
    pub omega_hn_h: Vector3<f64>,
    /// The chief's state.
    pub chief: ChiefState,
}

impl Lvlh {
    /// `q_hn`: `A(q_hn) = dcm_nhᵀ`.
    pub fn q_hn(&self) -> Quat {
        Quat::from_attitude_matrix(&self.dcm_nh.transpose())
    }

    /// The inertial offset (position, velocity) of a point at `r_h`, `v_h` relative to the
    /// chief in H (`v_h` its rate seen in H).
    pub fn to_inertial(&self, r_h: &Vector3<f64>, v_h: &Vector3<f64>) -> [Vector3<f64>; 2] {
        [
            self.dcm_nh * r_h,
            self.dcm_nh * (v_h + self.omega_hn_h.cross(r_h)),
        ]
    }

    /// The inverse of [`Lvlh::to_inertial`].
    pub fn to_lvlh(&self, dr_n: &Vector3<f64>, dv_n: &Vector3<f64>) -> [Vector3<f64>; 2] {
        let r_h = self.dcm_nh.transpose() * dr_n;
        let v_h = self.dcm_nh.transpose() * dv_n - self.omega_hn_h.cross(&r_h);
        [r_h, v_h]
    }
}

/// How the chief moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChiefModel {
    orbit: CircularOrbit,
    perturbations: Perturbations,
    ballistic_m2_kg: f64,
}

impl ChiefModel {
    /// The chief of `orbit` under `perturbations`, with ballistic coefficient `c_d a / m`
    /// (0: no drag on the chief).
    pub fn new(orbit: CircularOrbit, perturbations: Perturbations, ballistic_m2_kg: f64) -> Self {
        ChiefModel {
            orbit,
            perturbations,
            ballistic_m2_kg,
        }
    }

    /// The circular reference orbit (the controllers' model, and the chief at t = 0).
    pub fn orbit(&self) -> &CircularOrbit {
        &self.orbit
    }

    /// The perturbations on.
    pub fn perturbations(&self) -> &Perturbations {
        &self.perturbations
    }

    /// Whether the chief is integrated (J2 or drag on) rather than the circular orbit.
    pub fn integrated(&self) -> bool {
        self.perturbations.any()
    }

    /// The chief's ballistic coefficient [m²/kg].
    pub fn ballistic_m2_kg(&self) -> f64 {
        self.ballistic_m2_kg
    }

    /// The chief at t = 0: on the circular orbit.
    pub fn initial(&self) -> ChiefState {
        let (r, v) = self.orbit.chief_state_n(0.0);
        ChiefState {
            r_n_m: r,
            v_n_m_s: v,
        }
    }

    /// The chief's acceleration, gravity and perturbations [m/s²].
    #[inline]
    pub fn acceleration(&self, r: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        let r2 = r.norm_squared();
        -r * (MU_EARTH_M3_S2 / (r2 * r2.sqrt()))
            + self.perturbations.acceleration(r, v, self.ballistic_m2_kg)
    }

    /// One RK4 step of `dt_s` (an integrated chief).
    pub fn step(&self, s: &ChiefState, dt_s: f64) -> ChiefState {
        let x = SVector::<f64, 6>::from_iterator(s.r_n_m.iter().chain(&s.v_n_m_s).copied());
        let y = rk4::step(&x, dt_s, |_, x| {
            let (r, v) = (
                x.fixed_rows::<3>(0).into_owned(),
                x.fixed_rows::<3>(3).into_owned(),
            );
            SVector::<f64, 6>::from_iterator(v.iter().chain(&self.acceleration(&r, &v)).copied())
        });
        ChiefState {
            r_n_m: y.fixed_rows::<3>(0).into_owned(),
            v_n_m_s: y.fixed_rows::<3>(3).into_owned(),
        }
    }

    /// The LVLH frame of the chief in `state` at `t_s`: the circular orbit's in closed form,
    /// or the integrated chief's.
    pub fn lvlh(&self, t_s: f64, state: &ChiefState) -> Lvlh {
        if !self.integrated() {
            let dcm_nh = self.orbit.dcm_nh(t_s);
            let (r, v) = self.orbit.chief_state_in(&dcm_nh);
            return Lvlh {
                dcm_nh,
                omega_hn_h: self.orbit.omega_hn_h(),
                chief: ChiefState {
                    r_n_m: r,
                    v_n_m_s: v,
                },
            };
        }
        let (r, v) = (&state.r_n_m, &state.v_n_m_s);
        let h_vec = r.cross(v);
        let h = h_vec.norm();
        let r_norm = r.norm();
        let y = r / r_norm;
        let z = h_vec / h;
        let a_p = self.perturbations.acceleration(r, v, self.ballistic_m2_kg);
        Lvlh {
            dcm_nh: Matrix3::from_columns(&[y.cross(&z), y, z]),
            omega_hn_h: Vector3::new(0.0, r_norm / h * a_p.dot(&z), h / (r_norm * r_norm)),
            chief: *state,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::vee;

    #[test]
    fn the_frame_rate_is_the_rate_of_the_axes() {
        let orbit = CircularOrbit::new(6.878137e6, 1.7, 0.4, 0.3).unwrap();
        let p = Perturbations {
            j2: true,
            drag: Some(Default::default()),
        };
        let chief = ChiefModel::new(orbit, p, 0.01);
        // Central differences of the axes over ±h, from RK4 steps of 0.01 s (error ~1e-16).
        let mut s = chief.initial();
        for _ in 0..100 {
            s = chief.step(&s, 1.0);
        }
        let h = 0.01;
        let after = chief.step(&s, h);
        let before = chief.step(&s, -h);
        let (f0, f1, fm) = (
            chief.lvlh(0.0, &s),
            chief.lvlh(0.0, &after),
            chief.lvlh(0.0, &before),
        );
        // ḋcm_nh = dcm_nh [ω×]
        let rate = (f1.dcm_nh - fm.dcm_nh) / (2.0 * h);
        let omega = vee(&(f0.dcm_nh.transpose() * rate));
        assert!(
            (omega - f0.omega_hn_h).norm() < 1e-12,
            "{omega} {}",
            f0.omega_hn_h
        );
        // The radial component is there (J2 turns the plane) and about 1e-6 rad/s.
        assert!(f0.omega_hn_h.y.abs() > 1e-8 && f0.omega_hn_h.y.abs() < 1e-5);
        // The round trip H → N → H.
        let (r, v) = (
            Vector3::new(30.0, -100.0, 50.0),
            Vector3::new(0.1, 0.02, -0.3),
        );
        let [dr, dv] = f0.to_inertial(&r, &v);
        let [r2, v2] = f0.to_lvlh(&dr, &dv);
        assert!((r2 - r).norm() < 1e-12 && (v2 - v).norm() < 1e-15);
    }

    #[test]
    fn without_perturbations_the_chief_is_the_circular_orbit() {
        let orbit = CircularOrbit::new(7e6, 0.5, 0.0, 0.0).unwrap();
        let chief = ChiefModel::new(orbit, Perturbations::default(), 0.0);
        assert!(!chief.integrated());
        let f = chief.lvlh(100.0, &chief.initial());
        assert_eq!(f.dcm_nh, orbit.dcm_nh(100.0));
        assert_eq!(f.omega_hn_h, orbit.omega_hn_h());
        // An integrated point-mass chief stays on the circle (RK4 at 1 s: 1e-6 m per orbit).
        let mut s = chief.initial();
        let steps = orbit.period_s().round() as usize;
        for _ in 0..steps {
            s = chief.step(&s, 1.0);
        }
        let (r, _) = orbit.chief_state_n(steps as f64);
        assert!((s.r_n_m - r).norm() < 1e-3, "{}", (s.r_n_m - r).norm());
    }
}
