//! The inertial reference (`support/inertial_reference.rs`) checked against independent truth:
//! the closed-form Kepler solution, the J2 energy integral, the axial angular momentum and the
//! secular RAAN rate, the drag work, and the closed form of two coplanar circular orbits seen
//! from the lower one's LVLH frame.

#[path = "support/inertial_reference.rs"]
mod inertial_reference;

use inertial_reference::*;
use nalgebra::{Rotation3, Vector3};
use std::f64::consts::{PI, TAU};

type Pv = (Vector3<f64>, Vector3<f64>);

/// Closed-form two-body state at time t from classical elements (M0 the mean anomaly at t = 0),
/// Kepler's equation solved by Newton. Perifocal → N by the rotation Rz(Ω) Rx(i) Rz(ω).
fn kepler_state(a: f64, e: f64, inc: f64, raan: f64, argp: f64, m0: f64, t: f64) -> Pv {
    let n = (MU / (a * a * a)).sqrt();
    let m = (m0 + n * t).rem_euclid(TAU);
    let mut ea = if e < 0.8 { m } else { PI };
    for _ in 0..50 {
        let d = (ea - e * ea.sin() - m) / (1.0 - e * ea.cos());
        ea -= d;
        if d.abs() < 1e-15 {
            break;
        }
    }
    assert!(
        (ea - e * ea.sin() - m).abs() < 1e-14,
        "Kepler's equation not solved"
    );
    let (se, ce) = ea.sin_cos();
    let b = (1.0 - e * e).sqrt();
    let r_pf = Vector3::new(a * (ce - e), a * b * se, 0.0);
    let rate = n / (1.0 - e * ce);
    let v_pf = Vector3::new(-a * se * rate, a * b * ce * rate, 0.0);
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), raan)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), inc)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), argp);
    (rot * r_pf, rot * v_pf)
}

/// The J2 part of the potential: (μ J2 R_E²/(2 r³))(3 z²/r² − 1).
fn potential_j2(r: &Vector3<f64>) -> f64 {
    let rn = r.norm();
    MU * J2 * R_E * R_E / (2.0 * rn.powi(3)) * (3.0 * r.z * r.z / (rn * rn) - 1.0)
}

/// V = −μ/r (+ the J2 part when J2 acts).
fn potential(r: &Vector3<f64>, j2: bool) -> f64 {
    -MU / r.norm() + if j2 { potential_j2(r) } else { 0.0 }
}

fn energy(s: &Pv, j2: bool) -> f64 {
    0.5 * s.1.norm_squared() + potential(&s.0, j2)
}

fn grid(end: f64, step: f64) -> Vec<f64> {
    let n = (end / step).round() as usize;
    (0..=n).map(|k| k as f64 * step).collect()
}

const DEG: f64 = PI / 180.0;

// ---------------------------------------------------------------------------------------------
// 1. Two-body motion against Kepler.

#[test]
fn two_body_matches_kepler_closed_form() {
    let mut times = grid(6000.0, 250.0);
    times.push(1234.567);
    times.push(5999.999);
    times.sort_by(f64::total_cmp);
    let cases = [
        ("circular", 6878137.0, 0.0, 97.4 * DEG, 0.3, 0.0, 0.5),
        ("e = 0.1", 7500e3, 0.1, 51.6 * DEG, 1.1, 2.0, 0.7),
    ];
    for (name, a, e, inc, raan, argp, m0) in cases {
        let s0 = kepler_state(a, e, inc, raan, argp, m0, 0.0);
        let out = propagate(s0.0, s0.1, &times, &Forces::TWO_BODY);
        assert_eq!(out.len(), times.len());
        let (mut dr, mut dv) = (0.0_f64, 0.0_f64);
        for (t, s) in times.iter().zip(&out) {
            let truth = kepler_state(a, e, inc, raan, argp, m0, *t);
            dr = dr.max((s.0 - truth.0).norm());
            dv = dv.max((s.1 - truth.1).norm());
        }
        println!("two-body {name}: max |Δr| = {dr:.3e} m, max |Δv| = {dv:.3e} m/s over 6000 s");
        assert!(dr < 1e-6, "{name}: position error {dr:e} m");
        assert!(dv < 1e-9, "{name}: velocity error {dv:e} m/s");

        // Not vacuous: the samples span the orbit (some are across it from the start).
        let far = out.iter().map(|s| (s.0 - s0.0).norm()).fold(0.0, f64::max);
        assert!(far > 1.5 * a, "{far}");
    }
}

#[test]
fn circular_chief_is_the_circular_kepler_orbit() {
    for (a, inc, raan, u) in [
        (6878137.0, 97.4 * DEG, 0.3, 0.5),
        (7000e3, 28.5 * DEG, -2.0, 4.0),
        (8000e3, 0.0, 0.0, 1.0),
    ] {
        let (r, v) = circular_chief(a, inc, raan, u);
        let (rk, vk) = kepler_state(a, 0.0, inc, raan, 0.0, u, 0.0);
        assert!((r - rk).norm() < 1e-8 * a, "{r} vs {rk}");
        assert!((v - vk).norm() < 1e-12 * a, "{v} vs {vk}");
        assert!((r.norm() - a).abs() < 1e-8);
        assert!(r.dot(&v).abs() < 1e-6 * a);
        // The normal from r × v is the brief's ẑ = [sin Ω sin i, −cos Ω sin i, cos i].
        let zh = r.cross(&v).normalize();
        let z = Vector3::new(raan.sin() * inc.sin(), -raan.cos() * inc.sin(), inc.cos());
        assert!((zh - z).norm() < 1e-14);
    }
}

// ---------------------------------------------------------------------------------------------
// 2. J2.

#[test]
fn j2_acceleration_is_minus_the_gradient_of_its_potential() {
    let f = Forces {
        j2: true,
        drag: None,
    };
    let v = Vector3::zeros();
    for r in [
        Vector3::new(6878137.0, 0.0, 0.0),
        Vector3::new(0.0, 0.0, 6878137.0),
        Vector3::new(3.1e6, -4.2e6, 4.4e6),
        Vector3::new(-5.0e6, 1.0e6, -4.9e6),
    ] {
        let a = perturbation(&r, &v, &f);
        let d = 1.0;
        let mut grad = Vector3::zeros();
        for k in 0..3 {
            let mut e = Vector3::zeros();
            e[k] = d;
            grad[k] = (potential_j2(&(r + e)) - potential_j2(&(r - e))) / (2.0 * d);
        }
        assert!(
            (a + grad).norm() < 1e-7 * a.norm(),
            "a_J2 {a} vs −∇V {}",
            -grad
        );
        // acceleration() = point mass + perturbation.
        let total = acceleration(&r, &v, &f);
        let pm = -MU / r.norm().powi(3) * r;
        assert!((total - pm - a).norm() < 1e-15 * pm.norm());
    }
    // Equator: extra inward pull (3/2) J2 μ R²/r⁴; pole: outward 3 J2 μ R²/r⁴.
    let rr: f64 = 6878137.0;
    let k = J2 * MU * R_E * R_E / rr.powi(4);
    let a_eq = perturbation(&Vector3::new(rr, 0.0, 0.0), &v, &f);
    assert!((a_eq - Vector3::new(-1.5 * k, 0.0, 0.0)).norm() < 1e-15);
    let a_pole = perturbation(&Vector3::new(0.0, 0.0, rr), &v, &f);
    assert!((a_pole - Vector3::new(0.0, 0.0, 3.0 * k)).norm() < 1e-15);
}

#[test]
fn j2_conserves_energy_and_axial_momentum_and_drifts_the_node_at_the_secular_rate() {
    let f = Forces {
        j2: true,
        drag: None,
    };
    let (a, inc) = (6878137.0, 97.4 * DEG);
    let s0 = circular_chief(a, inc, 0.3, 0.5);
    let times = grid(86400.0, 60.0);
    let out = propagate(s0.0, s0.1, &times, &f);
    let e0 = energy(&s0, true);
    let h0 = s0.0.cross(&s0.1);
    let (mut de, mut dhz, mut dh_other) = (0.0_f64, 0.0_f64, 0.0_f64);
    for s in &out {
        de = de.max((energy(s, true) - e0).abs() / e0.abs());
        let h = s.0.cross(&s.1);
        dhz = dhz.max((h.z - h0.z).abs());
        dh_other = dh_other.max((h.x - h0.x).abs().max((h.y - h0.y).abs()));
    }
    println!(
        "J2, one day: max |ΔE|/|E| = {de:.3e}, max |Δh_z|/|h| = {:.3e} (|Δh_z|/|h_z| = {:.3e}); \
         h_x, h_y move by {:.3e} of |h|",
        dhz / h0.norm(),
        dhz / h0.z.abs(),
        dh_other / h0.norm()
    );
    assert!(de < 1e-12, "energy drift {de:e}");
    assert!(dhz / h0.norm() < 1e-12, "h_z drift {:e}", dhz / h0.norm());
    // Not vacuous: J2 does turn the orbit plane (h_x, h_y are not conserved).
    assert!(dh_other / h0.norm() > 1e-3);

    // Mean RAAN rate: least-squares slope of the unwrapped node Ω = atan2(h_x, −h_y).
    let mut raan: Vec<f64> = out
        .iter()
        .map(|s| {
            let h = s.0.cross(&s.1);
            h.x.atan2(-h.y)
        })
        .collect();
    for k in 1..raan.len() {
        while raan[k] - raan[k - 1] > PI {
            raan[k] -= TAU;
        }
        while raan[k] - raan[k - 1] < -PI {
            raan[k] += TAU;
        }
    }
    assert!((raan[0] - 0.3).abs() < 1e-12);
    let nt = times.len() as f64;
    let tm = times.iter().sum::<f64>() / nt;
    let om = raan.iter().sum::<f64>() / nt;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (t, o) in times.iter().zip(&raan) {
        sxy += (t - tm) * (o - om);
        sxx += (t - tm) * (t - tm);
    }
    let slope = sxy / sxx;
    let n = (MU / (a * a * a)).sqrt();
    let secular = -1.5 * n * J2 * (R_E / a).powi(2) * inc.cos();
    let rel = (slope - secular) / secular;
    println!(
        "RAAN rate: fitted {:.6} °/day, −(3/2) n J2 (R/a)² cos i = {:.6} °/day, difference {:.3} %",
        slope * 86400.0 / DEG,
        secular * 86400.0 / DEG,
        100.0 * rel
    );
    assert!(secular > 0.0, "retrograde orbit: the node moves east");
    assert!(rel.abs() < 0.03, "RAAN rate off by {:.2} %", 100.0 * rel);
}

/// The integrator's error on a J2 orbit, which has no closed form: J2 is conservative and
/// depends on position only, so flipping the velocity after 6000 s and propagating another
/// 6000 s must come back to the start (the miss is ~ twice the one-way error).
#[test]
fn j2_orbit_retraces_itself_when_reversed() {
    let f = Forces {
        j2: true,
        drag: None,
    };
    let s0 = circular_chief(6878137.0, 97.4 * DEG, 0.3, 0.5);
    let mid = propagate(s0.0, s0.1, &[6000.0], &f)[0];
    let back = propagate(mid.0, -mid.1, &[6000.0], &f)[0];
    let (dr, dv) = ((back.0 - s0.0).norm(), (-back.1 - s0.1).norm());
    println!("J2 forward 6000 s and back: |Δr| = {dr:.3e} m, |Δv| = {dv:.3e} m/s");
    assert!(dr < 1e-6, "{dr:e} m");
    assert!(dv < 1e-9, "{dv:e} m/s");
    // Not vacuous: the orbit went somewhere and J2 moved it off the Kepler orbit.
    let kepler = propagate(s0.0, s0.1, &[6000.0], &Forces::TWO_BODY)[0];
    assert!((mid.0 - kepler.0).norm() > 1e3);
}

// ---------------------------------------------------------------------------------------------
// 3. Drag.

fn drag_400km() -> Drag {
    Drag {
        rho0_kg_m3: 2e-11,
        h0_m: 400e3,
        scale_height_m: 58.515e3,
        earth_rate_rad_s: OMEGA_E,
        cd_area_over_mass_m2_kg: 2.2 * 0.01,
    }
}

#[test]
fn drag_acceleration_by_hand() {
    let d = drag_400km();
    let f = Forces {
        j2: false,
        drag: Some(d),
    };
    // Prograde equatorial point at h0: the air moves with the point at ω_E r.
    let r = R_E + d.h0_m;
    let v = 7670.0;
    let rel = v - OMEGA_E * r;
    let expect = -0.5 * d.rho0_kg_m3 * d.cd_area_over_mass_m2_kg * rel * rel;
    let a = perturbation(&Vector3::new(r, 0.0, 0.0), &Vector3::new(0.0, v, 0.0), &f);
    assert!((a - Vector3::new(0.0, expect, 0.0)).norm() < 1e-12 * expect.abs());
    // One scale height higher the density is ρ0/e; retrograde the air adds to the speed.
    let r2 = r + d.scale_height_m;
    let rel2 = v + OMEGA_E * r2;
    let expect2 =
        0.5 * d.rho0_kg_m3 / std::f64::consts::E * d.cd_area_over_mass_m2_kg * rel2 * rel2;
    let a2 = perturbation(&Vector3::new(r2, 0.0, 0.0), &Vector3::new(0.0, -v, 0.0), &f);
    assert!((a2 - Vector3::new(0.0, expect2, 0.0)).norm() < 1e-12 * expect2.abs());
    // A polar-crossing velocity: the air's motion gives a cross-track component.
    let a3 = perturbation(&Vector3::new(r, 0.0, 0.0), &Vector3::new(0.0, 0.0, v), &f);
    let vrel = Vector3::new(0.0, -OMEGA_E * r, v);
    let expect3 = -0.5 * d.rho0_kg_m3 * d.cd_area_over_mass_m2_kg * vrel.norm() * vrel;
    assert!((a3 - expect3).norm() < 1e-12 * expect3.norm());
}

#[test]
fn drag_removes_the_energy_its_work_predicts() {
    let d = drag_400km();
    let f = Forces {
        j2: true,
        drag: Some(d),
    };
    let s0 = circular_chief(R_E + 400e3, 51.6 * DEG, 0.2, 0.1);
    let dt = 10.0;
    let times = grid(6000.0, dt);
    let out = propagate(s0.0, s0.1, &times, &f);
    let drag_only = Forces {
        j2: false,
        drag: Some(d),
    };
    let power: Vec<f64> = out
        .iter()
        .map(|s| perturbation(&s.0, &s.1, &drag_only).dot(&s.1))
        .collect();
    // E includes the J2 potential, so only drag changes it: ΔE(t) = ∫ a_D·v dt (Simpson).
    let e0 = energy(&s0, true);
    let (mut work, mut worst) = (0.0, 0.0_f64);
    for k in (2..out.len()).step_by(2) {
        work += dt / 3.0 * (power[k - 2] + 4.0 * power[k - 1] + power[k]);
        let de = energy(&out[k], true) - e0;
        worst = worst.max((de - work).abs());
    }
    let de_end = energy(out.last().unwrap(), true) - e0;
    println!(
        "drag over 6000 s: ΔE = {de_end:.6} J/kg, ∫a_D·v dt = {work:.6} J/kg, \
         max |ΔE − W| = {worst:.3e} J/kg ({:.3e} of |W|)",
        worst / work.abs()
    );
    assert!(work < -100.0, "drag should remove energy: {work}");
    assert!(worst < 1e-6 * work.abs(), "ΔE − W = {worst:e} J/kg");
    // Landing on 600 outputs or only on the last changes the step sequence, not the answer.
    let alone = propagate(s0.0, s0.1, &[6000.0], &f)[0];
    let dense = out.last().unwrap();
    let (dr, dv) = ((alone.0 - dense.0).norm(), (alone.1 - dense.1).norm());
    println!("drag, 601 outputs vs 1: |Δr| = {dr:.3e} m, |Δv| = {dv:.3e} m/s at 6000 s");
    assert!(dr < 1e-6 && dv < 1e-9, "{dr:e} m, {dv:e} m/s");
}

#[test]
fn lvlh_round_trip_with_perturbed_chief() {
    let f = Forces {
        j2: true,
        drag: Some(drag_400km()),
    };
    let chief = circular_chief(R_E + 400e3, 51.6 * DEG, 0.2, 0.1);
    let chief = propagate(chief.0, chief.1, &[1234.0], &f)[0];
    let r_h = Vector3::new(100.0, -200.0, 50.0);
    let v_h = Vector3::new(0.1, -0.05, 0.02);
    let sat = from_lvlh(&chief, &r_h, &v_h, &f);
    let (r_back, v_back) = lvlh_relative(&chief, &sat, &f);
    let (er, ev) = ((r_back - r_h).norm(), (v_back - v_h).norm());
    println!("LVLH round trip: |Δr_h| = {er:.3e} m, |Δv_h| = {ev:.3e} m/s");
    assert!(er < 1e-9, "{er:e}");
    assert!(ev < 1e-9, "{ev:e}");
    // The frame itself: the satellite's range is kept, and +y is up.
    assert!(((sat.0 - chief.0).norm() - r_h.norm()).abs() < 1e-8);
    let up = from_lvlh(&chief, &Vector3::new(0.0, 10.0, 0.0), &v_h, &f).0;
    assert!((up.norm() - chief.0.norm() - 10.0).abs() < 1e-6);
}

/// v_h is the derivative of r_h seen in H, including the rate about ŷ = r̂ from the
/// perturbation's normal component: checked by differencing r_h along propagated orbits.
#[test]
fn lvlh_velocity_is_the_rotating_frame_derivative() {
    let f = Forces {
        j2: true,
        drag: Some(drag_400km()),
    };
    let chief0 = circular_chief(R_E + 400e3, 51.6 * DEG, 0.2, 0.1);
    let sat0 = from_lvlh(
        &chief0,
        &Vector3::new(500.0, 200.0, 1000.0),
        &Vector3::new(0.3, -0.1, 0.4),
        &f,
    );
    let step = 5.0;
    let (mut worst, mut omega_y_term) = (0.0_f64, 0.0_f64);
    for t0 in [500.0, 1300.0, 2100.0, 2900.0, 3700.0, 4500.0] {
        let times: Vec<f64> = (-2..=2).map(|k| t0 + k as f64 * step).collect();
        let c = propagate(chief0.0, chief0.1, &times, &f);
        let s = propagate(sat0.0, sat0.1, &times, &f);
        let rel: Vec<Pv> = c
            .iter()
            .zip(&s)
            .map(|(c, s)| lvlh_relative(c, s, &f))
            .collect();
        let fd = (rel[0].0 - 8.0 * rel[1].0 + 8.0 * rel[3].0 - rel[4].0) / (12.0 * step);
        worst = worst.max((fd - rel[2].1).norm());
        // What v_h would be without the rate about ŷ.
        let (r, v) = (c[2].0, c[2].1);
        let hv = r.cross(&v);
        let omega_y = r.norm() / hv.norm() * perturbation(&r, &v, &f).dot(&hv.normalize());
        let term = Vector3::new(0.0, omega_y, 0.0).cross(&rel[2].0);
        omega_y_term = omega_y_term.max(term.norm());
    }
    println!(
        "v_h vs finite-differenced r_h: max error {worst:.3e} m/s; the ŷ-rate term reaches \
         {omega_y_term:.3e} m/s"
    );
    assert!(worst < 1e-7, "{worst:e} m/s");
    // Not vacuous: leaving out the rate about ŷ would fail the check above by far.
    assert!(omega_y_term > 100.0 * 1e-7, "{omega_y_term:e}");
}

// ---------------------------------------------------------------------------------------------
// 4. Coplanar circular orbits 100 m apart.

#[test]
fn radial_offset_circular_orbits_in_lvlh() {
    let f = Forces::TWO_BODY;
    let (a, inc, raan, u) = (6878137.0, 97.4 * DEG, 0.3, 0.5);
    let a_s = a + 100.0;
    let chief = circular_chief(a, inc, raan, u);
    let sat = circular_chief(a_s, inc, raan, u);
    let n = (MU / (a * a * a)).sqrt();
    let n_s = (MU / (a_s * a_s * a_s)).sqrt();
    let (r_h, v_h) = lvlh_relative(&chief, &sat, &f);
    // x̂ points against the velocity. The higher orbit is slower (n_s < n) and the frame turns
    // at n, so seen from H the satellite falls behind: it moves toward +x at (n − n_s)(a + 100).
    let vx = (n - n_s) * a_s;
    assert!(vx > 0.16 && vx < 0.17, "{vx}");
    assert!((r_h - Vector3::new(0.0, 100.0, 0.0)).norm() < 1e-8, "{r_h}");
    assert!((v_h - Vector3::new(vx, 0.0, 0.0)).norm() < 1e-11, "{v_h}");

    // After t the satellite lags by Δθ = (n − n_s) t:
    // r_h = (a_s sin Δθ, a_s cos Δθ − a, 0), v_h = a_s (n − n_s)(cos Δθ, −sin Δθ, 0).
    let times = grid(6000.0, 1000.0);
    let c = propagate(chief.0, chief.1, &times, &f);
    let s = propagate(sat.0, sat.1, &times, &f);
    let (mut er, mut ev) = (0.0_f64, 0.0_f64);
    for ((t, c), s) in times.iter().zip(&c).zip(&s) {
        let (r_h, v_h) = lvlh_relative(c, s, &f);
        let th = (n - n_s) * t;
        let r_true = Vector3::new(a_s * th.sin(), a_s * th.cos() - a, 0.0);
        let v_true = a_s * (n - n_s) * Vector3::new(th.cos(), -th.sin(), 0.0);
        er = er.max((r_h - r_true).norm());
        ev = ev.max((v_h - v_true).norm());
    }
    let (r_end, _) = lvlh_relative(c.last().unwrap(), s.last().unwrap(), &f);
    println!(
        "radial offset: v_h(0) = {vx:.9} m/s along +x; after 6000 s r_h = {r_end:.6?} m; \
         max error vs closed form {er:.3e} m, {ev:.3e} m/s"
    );
    assert!(r_end.x > 900.0, "drifts toward +x: {r_end}");
    assert!(er < 1e-5, "{er:e} m");
    assert!(ev < 1e-8, "{ev:e} m/s");
}
