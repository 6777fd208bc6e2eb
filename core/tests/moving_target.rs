//! Moving targets against independent truth: a ground site's GCRS and LVLH positions composed
//! here from SOFA's published values and closed forms (no call into `earth`), and the errors a
//! bad target, epoch or crossing draws when the scenario is built.
//!
//! The closed-loop and feed-forward acceptance tests on the shipped missions, which need the
//! mission files parsed, are in `tests/tests/moving_target.rs`.

use boresight_core::planner::Aim;
use boresight_core::scenario::{
    Celestial, FieldPath, GroundSite, Mission, Satellite, Scenario, ScenarioError, Structure,
};
use boresight_core::target::{TargetMotion, TargetPlace};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::TAU;

// ---------------------------------------------------------------------------------------------
// Independent truth: SOFA's published values and closed forms.

/// The SOFA cookbook's Earth-attitude example ("SOFA Tools for Earth Attitude", §5, the IAU
/// 2006/2000A CIO-based case): UTC 2007-04-05 12:00:00, UT1 − UTC = −0.072073685 s, so
/// TT = MJD 54195.500754444444444 and UT1 = MJD 54195.499999165813831.
const COOKBOOK_EPOCH_UTC: &str = "2007-04-05T12:00:00Z";
const COOKBOOK_DUT1_S: f64 = -0.072073685;
const COOKBOOK_UT1_MJD: (f64, f64) = (54195.0, 0.499999165813831);

/// Its Earth rotation angle \[rad\] (13.318492966097°).
const COOKBOOK_ERA_RAD: f64 = 0.2324515536620879;

/// Its GCRS → CIRS matrix RC2I (rows; the third is the CIP, X and Y). It includes the cookbook's CIP offsets dX = 0.1750 mas,
/// dY = −0.2259 mas, which Boresight does not apply: 1.4e-9 rad, 9 mm at the Earth's radius.
const COOKBOOK_RC2I: [[f64; 3]; 3] = [
    [
        0.999999746339445,
        -5.138822464778592e-9,
        -0.0007122647300724212,
    ],
    [
        -2.647522726051399e-8,
        0.9999999990149748,
        -4.438524282712702e-5,
    ],
    [
        0.0007122647295989105,
        4.438525042571229e-5,
        0.9999997453544198,
    ],
];

/// Its GCRS → TIRS matrix `R3(ERA) · RC2I` (rows): what checks the composition below.
const COOKBOOK_RC2TI: [[f64; 3]; 3] = [
    [
        0.9731043175731277,
        0.2303638262477064,
        -0.0007033328188453794,
    ],
    [
        -0.2303637988041795,
        0.9731045707355742,
        0.0001208885495858678,
    ],
    [
        0.0007122647295989105,
        4.438525042571229e-5,
        0.9999997453544198,
    ],
];

/// SOFA's published `gd2gc` case (t_sofa_c.c, WGS-84): longitude 3.1 rad, latitude −0.5 rad,
/// height 2500 m.
const SOFA_GD2GC: ([f64; 3], [f64; 3]) = (
    [3.1, -0.5, 2500.0],
    [-5599000.557704995, 233011.67223479203, -3040909.470698336],
);

fn rows(m: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[i][j])
}

/// SOFA's frame rotation `R3(θ)`.
fn r3(theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The Earth rotation angle in its closed form (IERS Conventions 2010 eq 5.15):
/// `2π (0.7790572732640 + 1.00273781191135448 (JD_UT1 − 2451545.0))`, with the UT1 date as an
/// MJD in two parts and the whole days' turns taken out first to keep the fraction's precision.
fn era_closed_form(ut1_mjd: (f64, f64)) -> f64 {
    // JD − 2451545.0 = MJD − 51544.5.
    let days = (ut1_mjd.0 - 51544.5) + ut1_mjd.1;
    let whole_turns = ut1_mjd.0.fract() + ut1_mjd.1.fract() + 0.5;
    (TAU * (whole_turns + 0.7790572732640 + 0.00273781191135448 * days)).rem_euclid(TAU)
}

/// The TIO locator `s′ = −47 µas · t` (t in Julian centuries of TT from J2000), IERS 2010
/// eq 5.13: below 2e-11 rad in this century, kept for completeness.
fn tio_locator(tt_mjd: f64) -> f64 {
    -47e-6 / 3600.0 * (tt_mjd - 51544.5) / 36525.0 * std::f64::consts::PI / 180.0
}

/// A WGS-84 geodetic position in ITRS: `N = a/√(1 − e² sin²φ)`,
/// `(N + h) cos φ cos λ, (N + h) cos φ sin λ, (N(1 − e²) + h) sin φ`.
fn wgs84(latitude_rad: f64, longitude_rad: f64, height_m: f64) -> Vector3<f64> {
    let a = 6_378_137.0;
    let f = 1.0 / 298.257223563;
    let e2 = f * (2.0 - f);
    let (sp, cp) = latitude_rad.sin_cos();
    let (sl, cl) = longitude_rad.sin_cos();
    let n = a / (1.0 - e2 * sp * sp).sqrt();
    Vector3::new(
        (n + height_m) * cp * cl,
        (n + height_m) * cp * sl,
        (n * (1.0 - e2) + height_m) * sp,
    )
}

/// The MJD of a Gregorian date at 0h (the integer formula of Fliegel & Van Flandern, valid
/// 1901–2099).
fn mjd(year: i64, month: i64, day: i64) -> f64 {
    (367 * year - 7 * (year + (month + 9) / 12) / 4 + 275 * month / 9 + day - 678_987) as f64
}

#[test]
fn the_truths_reproduce_sofas_published_values() {
    // Each truth above against SOFA's own published numbers, so the comparisons below rest on
    // them and not on the code under test.
    assert_eq!(mjd(2000, 1, 1), 51544.0);
    assert_eq!(mjd(2007, 4, 5), COOKBOOK_UT1_MJD.0);
    let era = era_closed_form(COOKBOOK_UT1_MJD);
    assert!((era - COOKBOOK_ERA_RAD).abs() < 1e-12, "ERA {era}");
    let composed = r3(era) * rows(&COOKBOOK_RC2I);
    assert!(
        (composed - rows(&COOKBOOK_RC2TI)).abs().max() < 1e-14,
        "{composed}"
    );
    let ([lon, lat, h], xyz) = SOFA_GD2GC;
    assert!((wgs84(lat, lon, h) - Vector3::from(xyz)).norm() < 1e-6);
}

// ---------------------------------------------------------------------------------------------
// (a) A site's GCRS and LVLH positions.

/// Daejeon, the site of `missions/ground_pass.ron`.
const SITE: GroundSite = GroundSite {
    latitude_deg: 36.37,
    longitude_deg: 127.36,
    altitude_m: 80.0,
};

/// The patent's formation on the orbit of `missions/ground_pass.ron`, looking at `SITE`, with
/// the epoch and UT1 − UTC given.
fn ground_mission(epoch_utc: &str, ut1_minus_utc_s: f64) -> Mission {
    let mut m = Mission::patent_example();
    m.orbit.radius_m = 6_878_137.0;
    m.orbit.inclination_deg = 97.4;
    m.orbit.raan_deg = 149.6;
    m.orbit.arg_latitude_deg = 35.8;
    m.orbit.epoch_utc = epoch_utc.into();
    m.orbit.ut1_minus_utc_s = ut1_minus_utc_s;
    m.target_mut().position_m = None;
    m.target_mut().ground = Some(SITE);
    m.maneuver_s = 600.0;
    m.sim.duration_s = 3000.0;
    m
}

fn site_itrs(motion: &TargetMotion) -> Vector3<f64> {
    match motion.place() {
        TargetPlace::Ground { site_itrs_m, .. } => *site_itrs_m,
        other => panic!("not a ground site: {other:?}"),
    }
}

/// Checks the site's GCRS position and its LVLH position at `t_s` against `gcrs_to_itrs`, the
/// independent matrix, to `tolerance_m`; returns the two errors \[m\].
fn compare_site(
    motion: &TargetMotion,
    mission: &Mission,
    t_s: f64,
    gcrs_to_itrs: &Matrix3<f64>,
    tolerance_m: f64,
) -> (f64, f64) {
    let truth_itrs = wgs84(
        SITE.latitude_deg.to_radians(),
        SITE.longitude_deg.to_radians(),
        SITE.altitude_m,
    );
    assert!((site_itrs(motion) - truth_itrs).norm() < 1e-6);
    let truth_n = gcrs_to_itrs.transpose() * truth_itrs;
    let gcrs_error = (motion.site_n_m(&site_itrs(motion), t_s) - truth_n).norm();

    // LVLH from the orbit's own placement: r_t,h = dcm_hn (r_t,n − r_c,n).
    let orbit = mission.circular_orbit().unwrap();
    let (r_c_n, _) = orbit.chief_state_n(t_s);
    let truth_h = orbit.dcm_nh(t_s).transpose() * (truth_n - r_c_n);
    let Aim::Point(aim_h) = motion.aim(t_s) else {
        panic!("a ground site is a point");
    };
    let lvlh_error = (aim_h - truth_h).norm();
    eprintln!("t = {t_s} s: GCRS {gcrs_error:.3e} m, LVLH {lvlh_error:.3e} m");
    assert!(gcrs_error < tolerance_m, "GCRS at {t_s} s: {gcrs_error} m");
    assert!(lvlh_error < tolerance_m, "LVLH at {t_s} s: {lvlh_error} m");
    (gcrs_error, lvlh_error)
}

#[test]
fn a_site_in_gcrs_and_lvlh_matches_sofas_published_example() {
    // Truth: GCRS → ITRS = R3(ERA + s′) · RC2I with ERA in its closed form, RC2I the cookbook's
    // published matrix and s′ its closed form; the site through the WGS-84 closed form. Boresight
    // computes RC2I itself (c2i06a at hourly nodes, interpolated) and the ERA with era00.
    //
    // Tolerance 1 m. The budget: the cookbook's CIP offsets (9 mm); RC2I held at its value at
    // t = 0 while it moves by less than 1e-11 rad/s (precession 2004″ a century, nutation terms
    // at most 5e-7″/s), so 3e-8 rad or 0.2 m at the Earth's radius over 3000 s; the
    // interpolation between nodes (1 mm).
    let mission = ground_mission(COOKBOOK_EPOCH_UTC, COOKBOOK_DUT1_S);
    let motion = mission.target_motion(3000.0).unwrap();
    let rc2i = rows(&COOKBOOK_RC2I);
    // TT = UTC + 33 s (TAI − UTC in 2007) + 32.184 s.
    let tt0 = mjd(2007, 4, 5) + (12.0 * 3600.0 + 65.184) / 86_400.0;
    for t in [0.0, 600.0, 1500.0, 1700.0, 3000.0] {
        let ut1 = (COOKBOOK_UT1_MJD.0, COOKBOOK_UT1_MJD.1 + t / 86_400.0);
        let era = era_closed_form(ut1);
        // The ERA itself, to 1e-11 rad (0.06 mm at the Earth's radius).
        let ours = motion.earth().epoch().era_rad(t);
        let d = (ours - era + TAU / 2.0).rem_euclid(TAU) - TAU / 2.0;
        assert!(d.abs() < 1e-11, "ERA at {t} s: {d:e} rad");
        let w = r3(era + tio_locator(tt0 + t / 86_400.0)) * rc2i;
        let (gcrs, lvlh) = compare_site(&motion, &mission, t, &w, 1.0);
        if t == 0.0 {
            // At the published instant only the CIP offsets and rounding remain.
            assert!(gcrs < 0.02 && lvlh < 0.02, "{gcrs} {lvlh}");
        }
    }
}

#[test]
fn a_site_in_gcrs_matches_the_equinox_based_route_over_the_ground_pass() {
    // Truth: the equinox-based route, GCRS → ITRS = R3(GAST) · NPB (SOFA's gst06a and pnm06a:
    // the classical precession–nutation matrix and the apparent sidereal time, not the CIO and
    // ERA that Boresight composes), with TT and UT1 from our own calendar arithmetic (TAI − UTC
    // = 37 s since 2017) rather than the epoch parser. The two routes agree to micro-arcseconds
    // in principle; s′ (2e-11 rad) is left out here. Tolerance 1 m, as above; a second's error
    // in UT1 would be 370 m at the site.
    let mission = ground_mission("2027-03-21T01:30:00Z", 0.25);
    let motion = mission.target_motion(3000.0).unwrap();
    let day = mjd(2027, 3, 21);
    let utc0 = 1.5 / 24.0;
    for t in [0.0, 1476.5, 1699.8, 1919.9, 3000.0] {
        let tt = (2_400_000.5 + day, utc0 + (37.0 + 32.184 + t) / 86_400.0);
        let ut1 = (2_400_000.5 + day, utc0 + (0.25 + t) / 86_400.0);
        let gast = sofars::erst::gst06a(ut1.0, ut1.1, tt.0, tt.1);
        let w = r3(gast) * rows(&sofars::pnp::pnm06a(tt.0, tt.1));
        compare_site(&motion, &mission, t, &w, 1.0);
    }
}

// ---------------------------------------------------------------------------------------------
// (e) Bad input: a clear error naming the field.

/// The error of building `mission`, which must fail on `field`.
fn refused(mission: Mission, field: &str) -> String {
    match Scenario::new(mission) {
        Ok(_) => panic!("accepted a mission that should fail on {field}"),
        Err(ScenarioError::Field { field: f, message }) => {
            assert_eq!(f.to_string(), field, "{message}");
            message
        }
        Err(e) => panic!("expected an error on {field}, got {e}"),
    }
}

#[test]
fn a_latitude_beyond_the_pole_is_refused_naming_the_field() {
    for lat in [95.0, -90.5, f64::NAN] {
        let mut m = ground_mission("2027-03-21T01:30:00Z", 0.0);
        m.target_mut().ground.as_mut().unwrap().latitude_deg = lat;
        let message = refused(m, "target.ground.latitude_deg");
        assert!(
            message.contains("between -90 and 90 degrees") && message.contains(&format!("{lat}")),
            "{message}"
        );
    }
    // The poles themselves are sites.
    let mut m = ground_mission("2027-03-21T01:30:00Z", 0.0);
    m.target_mut().ground.as_mut().unwrap().latitude_deg = 90.0;
    assert!(m.target_motion(100.0).is_ok());
}

#[test]
fn a_malformed_epoch_is_refused_naming_the_field_and_the_text() {
    for text in [
        "2027-13-21T01:30:00Z",
        "21/03/2027 01:30",
        "yesterday",
        "",
        "1850-01-01T00:00:00Z",
    ] {
        let m = ground_mission(text, 0.0);
        let message = refused(m, "orbit.epoch_utc");
        assert!(message.contains(&format!("\"{text}\"")), "{message}");
    }
    // UT1 − UTC beyond a second is refused too (leap seconds keep it within 0.9 s).
    let message = refused(
        ground_mission("2027-03-21T01:30:00Z", 1.5),
        "orbit.ut1_minus_utc_s",
    );
    assert!(message.contains("1.5"), "{message}");
}

#[test]
fn two_kinds_of_target_at_once_are_refused_naming_both() {
    let mut m = ground_mission("2027-03-21T01:30:00Z", 0.0);
    m.target_mut().celestial = Some(Celestial {
        ra_deg: 279.23473,
        dec_deg: 38.78369,
    });
    let message = refused(m.clone(), "target");
    assert!(
        message.contains("exactly one kind") && message.contains("ground and celestial"),
        "{message}"
    );
    m.target_mut().position_m = Some([0.0, -1000.0, 0.0]);
    let message = refused(m.clone(), "target");
    assert!(
        message.contains("position_m and ground and celestial"),
        "{message}"
    );
    m.target_mut().position_m = None;
    m.target_mut().ground = None;
    m.target_mut().celestial = None;
    let message = refused(m, "target");
    assert!(message.contains("got none"), "{message}");
    assert_eq!(FieldPath::field("target").to_string(), "target");
}

/// The time `at t = … s` that a clearance error names.
fn named_time(message: &str) -> f64 {
    let rest = message
        .split("at t = ")
        .nth(1)
        .unwrap_or_else(|| panic!("no time in: {message}"));
    rest.split(" s").next().unwrap().parse().unwrap()
}

#[test]
fn a_site_that_crosses_a_satellite_is_refused_naming_the_time_and_the_satellite() {
    // The patent's ring centred where the site is at t* (about 507 km below the chief at the
    // top of the pass), with a fourth satellite D at the ring's centroid: the structure turns
    // about the centroid, so D's desired position stays there whatever guidance does, and the
    // site, moving through LVLH at about 7 km/s, passes exactly through it at t*. Truth: that
    // geometry, by construction. The scan must find it, however its instants fall around t*.
    let base = ground_mission("2027-03-21T01:30:00Z", 0.0);
    let motion = base.target_motion(3000.0).unwrap();
    for (t_star, structure) in [
        (1700.0, Structure::Track),
        (1650.123, Structure::Track),
        (2000.0, Structure::FixedAt { t_s: 0.0 }),
        (1234.567, Structure::FixedAt { t_s: 1700.0 }),
    ] {
        let x = *motion.aim(t_star).vector();
        let mut m = base.clone();
        m.guidance.structure = structure;
        for s in &mut m.satellites {
            s.position_m = [
                s.position_m[0] + x.x,
                s.position_m[1] + x.y,
                s.position_m[2] + x.z,
            ];
        }
        m.satellites.push(Satellite::at("D", [x.x, x.y, x.z]));
        let message = refused(m, "target");
        eprintln!("{structure:?}, t* = {t_star} s: {message}");
        assert!(message.contains("satellite \"D\""), "{message}");
        assert!(message.contains("passes"), "{message}");
        // The named time is the crossing, to within the time the site takes to cross the
        // clearance (at most 1 m at 7 km/s: 0.2 ms; allow 1 ms for the rounding of the message).
        let t = named_time(&message);
        assert!(
            (t - t_star).abs() < 1e-3,
            "named {t} s, crossing at {t_star} s"
        );
    }
}

#[test]
fn the_shipped_geometries_are_clear() {
    // Control for the test above: the same formation at the chief is accepted, for both
    // structures, with a star as well.
    let m = ground_mission("2027-03-21T01:30:00Z", 0.0);
    for structure in [Structure::Track, Structure::FixedAt { t_s: 1699.8 }] {
        let mut g = m.clone();
        g.guidance.structure = structure;
        assert!(Scenario::new(g.clone()).is_ok(), "{structure:?}");
        let mut s = g;
        s.orbit.inclination_deg = 51.6;
        s.orbit.raan_deg = 350.0;
        s.orbit.arg_latitude_deg = 0.0;
        s.target_mut().ground = None;
        s.target_mut().celestial = Some(Celestial {
            ra_deg: 279.23473,
            dec_deg: 38.78369,
        });
        assert!(Scenario::new(s).is_ok(), "{structure:?}");
    }
}
