//! The epoch and the turning Earth: time scales, Earth orientation, WGS-84 sites and the Sun
//! (DESIGN.md §8).
//!
//! **Frames.** Inertial `N` is the GCRS (Earth-centred, ICRS axes). The terrestrial frame is
//! the ITRS. `dcm_itrs_gcrs` maps GCRS components to ITRS components.
//!
//! **Time.** The mission's epoch is a UTC instant (ISO 8601). Through hifitime, TT = TAI +
//! 32.184 s and TAI = UTC + leap seconds; UT1 = UTC + `ut1_minus_utc_s`. A simulation time t
//! (SI seconds from the epoch) adds to both TT and UT1. Julian dates are kept in two parts
//! (a whole day and a fraction) so that a month-long run keeps microsecond resolution.
//!
//! **Earth orientation** (IAU 2006/2000A, CIO based, as SOFA's `c2t06a` with zero polar
//! motion): `dcm_itrs_gcrs = R3(ERA + s′) · RC2I(TT)`, where `ERA = era00(UT1)`, `s′ =
//! sp00(TT)` (the TIO locator; with no polar motion, `pom00(0, 0, s′) = R3(s′)`, which
//! commutes with `R3(ERA)`), and `RC2I = c2i06a(TT)` the celestial-to-intermediate matrix.
//! `RC2I` changes by precession and nutation only (≈ 50″ a year): it is computed with SOFA at
//! nodes every [`NODE_S`] seconds from the epoch and interpolated linearly between them, an
//! error below 1e-10 rad (1 mm on the ground), far under the model's own (below). Each node is
//! a pure function of its index, so the result at a time does not depend on which nodes were
//! computed beforehand. The Earth's rate, for time derivatives, is [`EARTH_ROTATION_RAD_S`]
//! about the CIP; the precession–nutation rates are neglected there.
//!
//! **Model error.** With no Earth-orientation data, polar motion (≤ 0.5″, ≈ 15 m on the ground)
//! and the UT1 − UTC a user does not supply (≤ 0.9 s, ≈ 0.4 km at the equator) are the model's
//! errors against the real Earth. The simulation is self-consistent either way.
//!
//! **Sites.** Geodetic WGS-84 latitude, longitude and height → ITRS with SOFA's `gd2gc`.
//!
//! **Sun.** The Sun's direction from the Earth is −(the Earth's heliocentric position) of
//! SOFA's `epv00(TT)`, in BCRS axes taken as GCRS's. The parallax at a LEO satellite (≈ 10″)
//! is neglected.
//!
//! **Units.** Seconds, metres, radians.

use nalgebra::{Matrix3, Vector3};

/// The Earth's rotation rate about the CIP [rad/s]: the time derivative of the ERA
/// (IERS Conventions 2010, with SOFA's `era00`).
pub const EARTH_ROTATION_RAD_S: f64 = 7.292115146706979e-5;

/// The spacing of the nodes at which the celestial-to-intermediate matrix is computed \[s\].
pub const NODE_S: f64 = 3600.0;

/// The default epoch of a mission (mission field `orbit.epoch_utc`).
pub const DEFAULT_EPOCH_UTC: &str = "2027-01-01T00:00:00Z";

/// Seconds per day.
const DAY_S: f64 = 86_400.0;

/// TT − TAI \[s\].
const TT_MINUS_TAI_S: f64 = 32.184;

/// The modified Julian date's offset from the Julian date.
const MJD_ZERO: f64 = 2_400_000.5;

/// WGS-84 in SOFA's ellipsoid numbering.
const WGS84: i32 = 1;

/// The mission's epoch in the time scales the Earth's orientation needs.
#[derive(Clone, Debug, PartialEq)]
pub struct Epoch {
    /// `(whole, fraction)` TT Julian date at t = 0 (the fraction is the part after midnight).
    tt0: (f64, f64),
    /// `(whole, fraction)` UT1 Julian date at t = 0.
    ut10: (f64, f64),
    /// The epoch on TAI, from which a simulation time's UTC label is found.
    tai: hifitime::Epoch,
}

/// A UTC instant as a calendar writes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UtcCalendar {
    /// Year.
    pub year: i32,
    /// Month, 1–12.
    pub month: u8,
    /// Day of the month, 1–31.
    pub day: u8,
    /// Hour, 0–23.
    pub hour: u8,
    /// Minute, 0–59.
    pub minute: u8,
    /// Second, 0–59 (60 only inside a leap second).
    pub second: u8,
    /// Nanoseconds into the second.
    pub nanosecond: u32,
}

impl UtcCalendar {
    fn of(at: hifitime::Epoch) -> UtcCalendar {
        let (year, month, day, hour, minute, second, nanosecond) = at.to_gregorian_utc();
        UtcCalendar {
            year,
            month,
            day,
            hour,
            minute,
            second,
            nanosecond,
        }
    }

    /// The UTC instant `unix_s` seconds after 1970-01-01T00:00:00 UTC (a system clock's
    /// reading, which does not count leap seconds).
    pub fn from_unix_s(unix_s: f64) -> UtcCalendar {
        UtcCalendar::of(hifitime::Epoch::from_unix_seconds(unix_s))
    }
}

/// Why an epoch cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EpochError {
    /// The text is not an ISO 8601 UTC instant.
    #[error(
        "expected an ISO 8601 UTC instant such as \"2027-03-21T12:00:00Z\", got \"{text}\" ({reason})"
    )]
    Malformed {
        /// The text as given.
        text: String,
        /// What the parser said.
        reason: String,
    },
    /// The instant is outside the years the Earth's models are meant for.
    #[error("expected an epoch between the years 1900 and 2100, got \"{0}\"")]
    OutOfRange(String),
}

impl Epoch {
    /// The epoch of `iso_utc` (ISO 8601, UTC; `Z` or no zone) with `UT1 − UTC =
    /// ut1_minus_utc_s` (finite, checked by the caller).
    pub fn parse(iso_utc: &str, ut1_minus_utc_s: f64) -> Result<Epoch, EpochError> {
        let text = iso_utc.trim();
        let malformed = |reason: String| EpochError::Malformed {
            text: iso_utc.to_string(),
            reason,
        };
        let epoch =
            hifitime::Epoch::from_gregorian_str(text).map_err(|e| malformed(e.to_string()))?;
        // hifitime reads a suffix such as ` TAI` or ` GPST` as a time scale; only UTC is meant.
        if epoch.time_scale != hifitime::TimeScale::UTC {
            return Err(malformed(format!(
                "it is in {}, and only UTC instants are accepted",
                epoch.time_scale
            )));
        }
        let (year, ..) = epoch.to_gregorian_utc();
        if !(1900..=2100).contains(&year) {
            return Err(EpochError::OutOfRange(iso_utc.to_string()));
        }
        let leap_s = epoch.leap_seconds(true).unwrap_or(0.0);
        let mjd_utc = epoch.to_mjd_utc_days();
        let day = mjd_utc.floor();
        let fraction = mjd_utc - day;
        let tt_minus_utc_s = leap_s + TT_MINUS_TAI_S;
        Ok(Epoch {
            tt0: (MJD_ZERO + day, fraction + tt_minus_utc_s / DAY_S),
            ut10: (MJD_ZERO + day, fraction + ut1_minus_utc_s / DAY_S),
            tai: epoch.to_time_scale(hifitime::TimeScale::TAI),
        })
    }

    /// The UTC calendar instant `t_s` SI seconds after the epoch (rounded to the nanosecond),
    /// leap seconds counted: a run across one labels its instants as UTC clocks did.
    pub fn utc_at(&self, t_s: f64) -> UtcCalendar {
        let nanos = (t_s * 1e9).round() as i128;
        UtcCalendar::of(self.tai + hifitime::Duration::from_total_nanoseconds(nanos))
    }

    /// The TT Julian date at `t_s` after the epoch, in two parts (SOFA's `date1, date2`).
    pub fn tt_jd(&self, t_s: f64) -> (f64, f64) {
        (self.tt0.0, self.tt0.1 + t_s / DAY_S)
    }

    /// The epoch as a decimal year of TT, `2000 + (JD − 2451545)/365.25` (what the
    /// geomagnetic model's coefficients are interpolated in).
    pub fn decimal_year(&self) -> f64 {
        crate::geomagnetic::decimal_year_from_jd(self.tt0.0 + self.tt0.1)
    }

    /// The UT1 Julian date at `t_s` after the epoch, in two parts.
    pub fn ut1_jd(&self, t_s: f64) -> (f64, f64) {
        (self.ut10.0, self.ut10.1 + t_s / DAY_S)
    }

    /// The Earth rotation angle at `t_s` \[rad\] (SOFA's `era00`).
    pub fn era_rad(&self, t_s: f64) -> f64 {
        let (a, b) = self.ut1_jd(t_s);
        sofars::erst::era00(a, b)
    }

    /// The unit direction from the Earth to the Sun in GCRS axes at `t_s`.
    pub fn sun_direction_n(&self, t_s: f64) -> Vector3<f64> {
        let (a, b) = self.tt_jd(t_s);
        // epv00 returns None only outside 1900–2100, which `parse` refuses; the values are
        // still computed then (with a warning status), so take them either way.
        let (pvh, _) = sofars::eph::epv00(a, b).unwrap_or(([[1.0, 0.0, 0.0]; 2], [[0.0; 3]; 2]));
        -Vector3::from(pvh[0]).normalize()
    }
}

/// The Earth's orientation over a run: GCRS ↔ ITRS at any time after the epoch.
#[derive(Clone, Debug, PartialEq)]
pub struct EarthOrientation {
    epoch: Epoch,
    /// `RC2I` at `k · NODE_S`, k = 0, 1, … (those computed in advance).
    nodes: Vec<Matrix3<f64>>,
}

impl EarthOrientation {
    /// The Earth's orientation from `epoch`, with the nodes for `0 ≤ t ≤ span_s` computed in
    /// advance (other times compute their two nodes when asked, with the same result).
    pub fn new(epoch: Epoch, span_s: f64) -> EarthOrientation {
        let count = if span_s.is_finite() && span_s > 0.0 {
            (span_s / NODE_S).ceil() as usize + 2
        } else {
            2
        };
        let nodes = (0..count).map(|k| rc2i_at(&epoch, k as f64)).collect();
        EarthOrientation { epoch, nodes }
    }

    /// The epoch.
    pub fn epoch(&self) -> &Epoch {
        &self.epoch
    }

    /// The celestial-to-intermediate matrix at `t_s`, interpolated between nodes.
    fn rc2i(&self, t_s: f64) -> Matrix3<f64> {
        let x = t_s / NODE_S;
        let k = x.floor();
        let w = x - k;
        let node = |j: f64| {
            if j >= 0.0 && (j as usize) < self.nodes.len() {
                self.nodes[j as usize]
            } else {
                rc2i_at(&self.epoch, j)
            }
        };
        let (a, b) = (node(k), node(k + 1.0));
        a + (b - a) * w
    }

    /// The angle of the terrestrial frame about the CIP at `t_s`: ERA + s′ \[rad\].
    pub fn rotation_angle_rad(&self, t_s: f64) -> f64 {
        let (a, b) = self.epoch.tt_jd(t_s);
        self.epoch.era_rad(t_s) + sofars::pnp::sp00(a, b)
    }

    /// `dcm_itrs_gcrs` at `t_s`: GCRS components → ITRS components.
    pub fn dcm_itrs_gcrs(&self, t_s: f64) -> Matrix3<f64> {
        r3(self.rotation_angle_rad(t_s)) * self.rc2i(t_s)
    }

    /// `RC2I` at `t_s` and the rotation angle, for callers that differentiate through the
    /// rotation (the precession–nutation rate is neglected): `dcm_itrs_gcrs = R3(θ) · RC2I`.
    pub fn parts(&self, t_s: f64) -> (Matrix3<f64>, f64) {
        (self.rc2i(t_s), self.rotation_angle_rad(t_s))
    }
}

/// `RC2I` at node `k` (time `k · NODE_S`).
fn rc2i_at(epoch: &Epoch, k: f64) -> Matrix3<f64> {
    let (a, b) = epoch.tt_jd(k * NODE_S);
    from_rows(&sofars::pnp::c2i06a(a, b))
}

/// SOFA's `R3(θ)`: the frame rotation by θ about z, `[[c, s, 0], [−s, c, 0], [0, 0, 1]]`.
pub fn r3(theta: f64) -> Matrix3<f64> {
    let (s, c) = theta.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

fn from_rows(m: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[i][j])
}

/// Why a site cannot be placed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SiteError {
    /// The latitude is outside ±90°.
    #[error("expected a latitude between -90 and 90 degrees, got {0}")]
    Latitude(f64),
    /// The height is not one SOFA's geodesy accepts (below the ellipsoid's centre region).
    #[error("expected an altitude above -6 000 000 m, got {0}")]
    Altitude(f64),
}

/// A geodetic WGS-84 site: its ITRS position \[m\] and its geodetic up (unit, ITRS).
pub fn site_itrs(
    latitude_deg: f64,
    longitude_deg: f64,
    altitude_m: f64,
) -> Result<(Vector3<f64>, Vector3<f64>), SiteError> {
    if !(-90.0..=90.0).contains(&latitude_deg) {
        return Err(SiteError::Latitude(latitude_deg));
    }
    let (lat, lon) = (latitude_deg.to_radians(), longitude_deg.to_radians());
    let xyz = sofars::coords::gd2gc(WGS84, lon, lat, altitude_m)
        .map_err(|_| SiteError::Altitude(altitude_m))?;
    let (sl, cl) = lat.sin_cos();
    let (so, co) = lon.sin_cos();
    Ok((Vector3::from(xyz), Vector3::new(cl * co, cl * so, sl)))
}

/// The geodetic latitude and longitude \[rad\] and height \[m\] of an ITRS position (WGS-84).
pub fn geodetic(r_itrs_m: &Vector3<f64>) -> (f64, f64, f64) {
    match sofars::coords::gc2gd(WGS84, [r_itrs_m.x, r_itrs_m.y, r_itrs_m.z]) {
        Ok((lon, lat, h)) => (lat, lon, h),
        // Only at the Earth's centre; report the pole-free spherical values.
        Err(_) => (0.0, 0.0, 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn epoch_parses_utc_and_refuses_garbage() {
        let e = Epoch::parse("2027-03-21T12:00:00Z", 0.0).unwrap();
        // 2027-03-21 12:00 UTC is JD 2461486.0 (noon); TT is 37 leap seconds + 32.184 s later.
        let (a, b) = e.tt_jd(0.0);
        assert_eq!(a, 2_461_485.5);
        assert!((b - (0.5 + 69.184 / DAY_S)).abs() < 1e-15);
        assert!(Epoch::parse("2027-13-21T12:00:00Z", 0.0).is_err());
        assert!(Epoch::parse("yesterday", 0.0).is_err());
        assert!(Epoch::parse("1800-01-01T00:00:00Z", 0.0).is_err());
        assert!(Epoch::parse("2027-03-21T12:00:00 TAI", 0.0).is_err());
        assert!(Epoch::parse("2027-03-21T12:00:00", 0.0).is_ok());
    }

    /// UTC labels of simulation times: sub-second epochs, day boundaries, and the leap second
    /// at the end of 2016 (IERS Bulletin C 52: 2016-12-31T23:59:60 inserted), where two SI
    /// seconds after 23:59:59.5 is 00:00:00.5 of the new year, not 00:00:01.5.
    #[test]
    fn utc_labels_count_seconds_and_leap_seconds() {
        let cal = |c: UtcCalendar| {
            (
                (c.year, c.month, c.day),
                (c.hour, c.minute, c.second),
                c.nanosecond,
            )
        };
        let e = Epoch::parse("2027-03-21T23:59:58.25Z", 0.0).unwrap();
        assert_eq!(
            cal(e.utc_at(0.0)),
            ((2027, 3, 21), (23, 59, 58), 250_000_000)
        );
        assert_eq!(cal(e.utc_at(2.0)), ((2027, 3, 22), (0, 0, 0), 250_000_000));
        assert_eq!(
            cal(e.utc_at(86_400.5)),
            ((2027, 3, 22), (23, 59, 58), 750_000_000)
        );
        let e = Epoch::parse("2016-12-31T23:59:59.5Z", 0.0).unwrap();
        assert_eq!(cal(e.utc_at(2.0)), ((2017, 1, 1), (0, 0, 0), 500_000_000));
        assert_eq!(
            cal(UtcCalendar::from_unix_s(1_798_761_600.0)),
            ((2027, 1, 1), (0, 0, 0), 0)
        );
    }

    #[test]
    fn the_sun_matches_the_almanac_low_precision_formula() {
        // Truth: the Astronomical Almanac's low-precision Sun (section C, good to 0.01° from
        // 1950 to 2050): mean longitude L and anomaly g from n = JD − 2451545.0, ecliptic
        // longitude λ = L + 1.915° sin g + 0.020° sin 2g of the equinox of date, taken back to
        // J2000 by the general precession (50.29″ a year), then to right ascension and
        // declination with the J2000 obliquity 23.4393°. Tolerance 0.02°.
        for (iso, jd) in [
            ("2027-03-20T14:25:00Z", 2_461_485.100_694_4),
            ("2027-06-21T08:11:00Z", 2_461_577.840_972_2),
            ("2030-11-05T00:00:00Z", 2_462_810.5),
        ] {
            let n: f64 = jd - 2_451_545.0;
            let l = 280.460 + 0.985_647_4 * n;
            let g = (357.528 + 0.985_600_3 * n).to_radians();
            let lambda = l + 1.915 * g.sin() + 0.020 * (2.0 * g).sin();
            let lambda = (lambda - 50.29 / 3600.0 * n / 365.25).to_radians();
            let eps = 23.4393_f64.to_radians();
            let expected = Vector3::new(
                lambda.cos(),
                eps.cos() * lambda.sin(),
                eps.sin() * lambda.sin(),
            );
            let sun = Epoch::parse(iso, 0.0).unwrap().sun_direction_n(0.0);
            let angle = sun.angle(&expected).to_degrees();
            assert!(angle < 0.02, "{iso}: {angle}°");
            assert!((sun.norm() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn interpolated_orientation_matches_sofa_to_a_millimetre() {
        let e = Epoch::parse("2027-03-21T12:00:00Z", 0.2).unwrap();
        let earth = EarthOrientation::new(e.clone(), 7200.0);
        for t in [0.0, 1234.5, 5000.0, 7200.0, 90_000.0, -50.0] {
            let (tt, ut) = (e.tt_jd(t), e.ut1_jd(t));
            let sofa = from_rows(&sofars::pnp::c2t06a(tt.0, tt.1, ut.0, ut.1, 0.0, 0.0));
            let ours = earth.dcm_itrs_gcrs(t);
            // 1.6e-10 rad is 1 mm at the Earth's radius.
            assert!(
                (sofa - ours).norm() < 1.6e-10,
                "{t}: {}",
                (sofa - ours).norm()
            );
        }
    }
}
