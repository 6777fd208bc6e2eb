//! What a valid mission does that a user should know about before flying it: gains that break
//! the patent's stability condition (eq 40), an attitude integral too fast for the loop
//! (`k_i ≥ K_ω/J`, Routh–Hurwitz of `J s³ + K_ω s² + (K_q/2) s + (K_q/2) k_i`), control loops that are unstable once sampled
//! every `control_dt_s` ([`crate::control::sampled_loop_radius`]), a run shorter than its
//! manoeuvre, sensors that cannot bound the estimate, allocation weights that make the QP
//! ill-conditioned, failed thrusters that leave a direction unreachable, an orbit inside the
//! Earth, drag on the satellites but not on the chief that places a moving target (and, found
//! with the passes in [`super::Scenario::new`], a ground target never above its mask), and a
//! satellite name the CCSDS files can only carry altered. Each is one sentence in plain words; none stops the run.

use super::schema::{Ccsds, Mission};
use crate::allocation::{self, Thruster};
use crate::ccsds::{kvn_text, kvn_value_problem};
use crate::control::{self, sampled_loop_radius};
use crate::orbit::EARTH_RADIUS_M;

/// The warnings of a checked mission whose satellites carry `thrusters` (in satellite order).
pub fn warnings(m: &Mission, thrusters: &[Vec<Thruster>]) -> Vec<String> {
    let mut w = Vec::new();
    if m.perturbations.drag.is_some()
        && m.orbit.drag_area_m2.is_none()
        && m.target().position_m.is_none()
    {
        w.push(
            "orbit.drag_area_m2 is not given, so the chief flies without the drag every satellite feels: the target's passes are those of a chief that does not decay, and station keeping spends propellant holding the formation on it; give the chief's orbit.drag_area_m2 and orbit.mass_kg to fly the real one"
                .to_string(),
        );
    }
    if m.report.ccsds != Ccsds::None {
        for (i, s) in m.satellites.iter().enumerate() {
            if kvn_value_problem(&s.name).is_some() {
                let id = if s.ccsds_id.is_none() {
                    " and OBJECT_ID"
                } else {
                    ""
                };
                w.push(format!(
                    "satellites[{i}].name {:?} is not text a CCSDS file can carry (printable ASCII only): its OEM and AEM give OBJECT_NAME{id} = {}; set satellites[{i}].ccsds_id for the OBJECT_ID other tools should see",
                    s.name,
                    kvn_text(&s.name)
                ));
            }
        }
    }
    let c = &m.control;
    let t = m.sim.control_dt_s;
    if c.attitude {
        for s in &m.satellites {
            if !control::eq40_holds(&s.inertia_kg_m2, &c.kq) {
                w.push(format!(
                    "satellite \"{}\": eq 40 does not hold: (J2−J3)/kq1 + (J3−J1)/kq2 + (J1−J2)/kq3 = {:.6e} s², not 0, so eq 41 is not a Lyapunov function for these gains (equal kq gains satisfy eq 40)",
                    s.name,
                    control::eq40_residual(&s.inertia_kg_m2, &c.kq)
                ));
            }
            for axis in 0..3 {
                let j = s.inertia_kg_m2[axis];
                let ki = c.attitude_integral.ki;
                if ki >= c.kw[axis] / j {
                    w.push(format!(
                        "satellite \"{}\": the attitude loop about body axis {} is unstable with integral action: control.attitude_integral.ki = {ki} 1/s is not below kw/J = {:.6} 1/s; lower ki (0 turns it off)",
                        s.name,
                        axis + 1,
                        c.kw[axis] / j
                    ));
                }
                let rho = sampled_loop_radius(c.kw[axis] / j, c.kq[axis] / (2.0 * j), t);
                if rho >= 1.0 {
                    w.push(format!(
                        "satellite \"{}\": the attitude loop about body axis {} is unstable when sampled every control_dt_s = {t} s (spectral radius {rho:.4}); lower kw/kq or control_dt_s",
                        s.name,
                        axis + 1
                    ));
                }
            }
        }
    }
    if c.position {
        let rho = sampled_loop_radius(c.k1, c.k2, t);
        if rho >= 1.0 {
            w.push(format!(
                "the position loop is unstable when sampled every control_dt_s = {t} s (spectral radius {rho:.4}); lower k1/k2 or control_dt_s"
            ));
        }
    }
    if m.maneuver_s > m.sim.duration_s {
        w.push(format!(
            "the run ({} s) ends before the manoeuvre (maneuver_s = {} s) does",
            m.sim.duration_s, m.maneuver_s
        ));
    }
    if let Some(sensors) = &m.sensors {
        if sensors.star_trackers.is_empty() {
            w.push(
                "no star trackers: the attitude estimate is the gyro's integral and drifts without bound"
                    .to_string(),
            );
        }
        if m.sim.estimation_window_start_s > m.sim.duration_s {
            w.push(format!(
                "sim.estimation_window_start_s = {} s is after the end of the run ({} s): there are no estimation statistics",
                m.sim.estimation_window_start_s, m.sim.duration_s
            ));
        }
    }
    w.extend(allocation::conditioning_warning(&m.allocation));
    for (s, layout) in m.satellites.iter().zip(thrusters) {
        let failed: Vec<String> = (0..layout.len())
            .filter(|&j| layout[j].max_thrust_n == 0.0)
            .map(|j| j.to_string())
            .collect();
        if failed.is_empty() {
            continue;
        }
        if let Some(d) = allocation::unreachable_force_direction(layout) {
            w.push(format!(
                "satellite \"{}\": with thruster(s) {} failed it cannot push along ({:.4}, {:.4}, {:.4}) (body axes): demands with a component along it saturate",
                s.name,
                failed.join(", "),
                d.x,
                d.y,
                d.z
            ));
        }
    }
    if m.orbit.radius_m < EARTH_RADIUS_M {
        w.push(format!(
            "orbit.radius_m = {} m is below the Earth's equatorial radius ({EARTH_RADIUS_M} m)",
            m.orbit.radius_m
        ));
    }
    w
}
