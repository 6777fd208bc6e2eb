//! The common target and how it moves through LVLH: fixed in LVLH, a ground site on the
//! turning Earth, or a star (DESIGN.md §8); the elevation of the chief seen from a site, and
//! its passes.
//!
//! **Frames.** LVLH `H` (DESIGN.md §1), inertial `N` = GCRS, terrestrial ITRS
//! ([`crate::earth`]). With the chief's LVLH axes `x̂, ŷ, ẑ` in N and its position
//! `r_c = ℜ ŷ` ([`ChiefPath`]: the circular orbit, or the integrated chief under J2 and drag
//! with its actual frame, DESIGN.md §9):
//!
//! ```text
//! LVLH:       r_t,h = the mission's point (constant)
//! ground:     r_t,n = RC2Iᵀ R3(θ)ᵀ r_site,itrs,   θ = ERA + s′,  θ̇ = ω_E
//!             r_t,h = (x̂ · r_t,n,  ŷ · r_t,n − ℜ,  ẑ · r_t,n)      (= dcm_hn (r_t,n − r_c,n))
//! celestial:  d_n = (cos δ cos α, cos δ sin α, sin δ),   d_h = (x̂ · d_n, ŷ · d_n, ẑ · d_n)
//! ```
//!
//! Writing `r_t,h` as dot products with the LVLH axes never subtracts two 7000 km vectors
//! except in the one radial component. The first two time derivatives come from the same
//! expressions carried as jets ([`crate::jet`]) of the chief's axes and radius (`u = u₀ + n t`
//! on the circular orbit, the track's polynomial when integrated) and of `θ` (the precession–
//! nutation rate is neglected there, DESIGN.md §8).
//!
//! **Elevation and passes.** `el = asin(û · (r_c − r_t) / |r_c − r_t|)`, `û` the site's geodetic
//! up. A pass is a maximal interval with `el ≥ elevation_mask`. The search, shared with the star
//! windows below, samples its function every [`PASS_SCAN_S`] seconds and finds each crossing of
//! the level by bisection between two samples (to [`TIME_TOLERANCE_S`]); a grid maximum below
//! the level (a grid minimum above it) is refined by golden section, so that an interval above
//! the level (a gap below it) shorter than the grid step is not missed when the function has
//! one extremum per two steps. The maximum elevation and the minimum range are refined the same
//! way. A pass or window under way at t = 0 or at the end of the run is cut there. Both are
//! found on the same chief the run flies, once before it.
//!
//! **Windows** ([`TargetMotion::windows`]): when the target can be pointed at.
//!
//! ```text
//! LVLH:       [0, end]                      (always)
//! ground:     [AOS, LOS] of each pass
//! celestial:  visible ⇔ ρ ≥ R_E,   ρ = |r_c − min(r_c · d_n, 0) d_n|
//! ```
//!
//! `ρ` is the distance from the Earth's centre to the ray from the chief along the star's
//! direction: the miss distance `|r_c − (r_c · d_n) d_n|` when the ray heads past the Earth
//! (`r_c · d_n < 0`), else `|r_c|`; so the star is hidden iff `r_c · d_n < 0` and the miss
//! distance is below `R_E`. `ρ` is continuous, and the search above runs on it with the level
//! `R_E`, its extrema refined when within 11.2 km/s × [`PASS_SCAN_S`] of it (`ρ` changes no
//! faster than the chief moves). The Earth is a sphere of the WGS-84 equatorial radius `R_E` =
//! [`EARTH_RADIUS_M`].
//!
//! **Limits.** Aberration is ignored for stars (annual ≤ 20.5″, orbital ≤ 5.5″); the star
//! trackers' directions ignore it too, so the two are consistent. Refraction is ignored, in the
//! passes' elevation and at a star's limb. A star's windows ignore the atmosphere (a star is
//! taken as seen down to the solid surface) and the Earth's flattening (the limb is up to 21 km
//! lower towards the poles); nothing but the Earth hides a star. The windows only report when
//! the target can be seen: the formation keeps pointing outside them, and so outside passes
//! (through the Earth).

use crate::chief::ChiefPath;
use crate::earth::{EARTH_ROTATION_RAD_S, EarthOrientation, geodetic};
use crate::jet::{self, JVec, Jet};
use crate::orbit::EARTH_RADIUS_M;
use crate::planner::Aim;
use nalgebra::Vector3;

/// The elevation grid of the pass search \[s\].
pub const PASS_SCAN_S: f64 = 5.0;

/// The time resolution of AOS, LOS and the refined extrema \[s\].
pub const TIME_TOLERANCE_S: f64 = 1e-6;

/// Where the target is, in SI.
#[derive(Clone, Debug, PartialEq)]
pub enum TargetPlace {
    /// A point fixed in LVLH \[m\].
    Lvlh(Vector3<f64>),
    /// A site on the turning Earth.
    Ground {
        /// ITRS position \[m\].
        site_itrs_m: Vector3<f64>,
        /// Geodetic up, ITRS, unit.
        up_itrs: Vector3<f64>,
        /// Elevation mask \[rad\].
        mask_rad: f64,
    },
    /// A direction fixed in GCRS, unit.
    Celestial(Vector3<f64>),
}

/// The target's kind, as reports name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetKind {
    /// Fixed in LVLH.
    Lvlh,
    /// A ground site.
    Ground,
    /// A star.
    Celestial,
}

impl TargetKind {
    /// `"lvlh"`, `"ground"` or `"celestial"`.
    pub fn name(self) -> &'static str {
        match self {
            TargetKind::Lvlh => "lvlh",
            TargetKind::Ground => "ground",
            TargetKind::Celestial => "celestial",
        }
    }
}

/// The target in LVLH at one instant, with its first two time derivatives: a point \[m, m/s,
/// m/s²\] or a unit direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetState {
    pub(crate) jet: JVec,
    pub(crate) direction: bool,
}

impl TargetState {
    /// A target at rest at `aim`.
    pub fn fixed(aim: &Aim) -> TargetState {
        TargetState {
            jet: jet::jvec(aim.vector()),
            direction: matches!(aim, Aim::Direction(_)),
        }
    }

    /// Where the target is.
    pub fn aim(&self) -> Aim {
        let v = Vector3::new(self.jet[0].v, self.jet[1].v, self.jet[2].v);
        if self.direction {
            Aim::Direction(v)
        } else {
            Aim::Point(v)
        }
    }

    /// The time derivative of the point or the direction.
    pub fn rate(&self) -> Vector3<f64> {
        jet::split_vec(&self.jet).1
    }
}

/// One pass of the chief over a ground site.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pass {
    /// Acquisition of signal: the elevation rises through the mask \[s\] (or the run starts).
    pub aos_s: f64,
    /// Loss of signal \[s\] (or the run ends).
    pub los_s: f64,
    /// The highest elevation \[rad\] and when \[s\].
    pub max_elevation_rad: f64,
    /// When the elevation is highest \[s\].
    pub max_elevation_s: f64,
    /// The shortest range from the site to the chief during the pass \[m\].
    pub min_range_m: f64,
}

impl Pass {
    /// Whether `t_s` is inside the pass.
    pub fn contains(&self, t_s: f64) -> bool {
        (self.aos_s..=self.los_s).contains(&t_s)
    }
}

/// An interval in which the target can be pointed at \[s\].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Its start \[s\] (the run's start, or when the target comes into view).
    pub start_s: f64,
    /// Its end \[s\] (when the target goes out of view, or the run's end).
    pub end_s: f64,
}

impl Window {
    /// Whether `t_s` is inside the window.
    pub fn contains(&self, t_s: f64) -> bool {
        (self.start_s..=self.end_s).contains(&t_s)
    }
}

/// The target over a run: where it is in LVLH at any time.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetMotion {
    place: TargetPlace,
    chief: ChiefPath,
    earth: EarthOrientation,
}

impl TargetMotion {
    /// The target at `place`, seen from `chief`, the Earth turning as `earth`.
    pub fn new(place: TargetPlace, chief: ChiefPath, earth: EarthOrientation) -> Self {
        TargetMotion {
            place,
            chief,
            earth,
        }
    }

    /// The chief the target is seen from (the run's).
    pub fn chief(&self) -> &ChiefPath {
        &self.chief
    }

    /// Where the target is.
    pub fn place(&self) -> &TargetPlace {
        &self.place
    }

    /// The Earth's orientation.
    pub fn earth(&self) -> &EarthOrientation {
        &self.earth
    }

    /// The target's kind.
    pub fn kind(&self) -> TargetKind {
        match self.place {
            TargetPlace::Lvlh(_) => TargetKind::Lvlh,
            TargetPlace::Ground { .. } => TargetKind::Ground,
            TargetPlace::Celestial(_) => TargetKind::Celestial,
        }
    }

    /// Whether the target moves through LVLH (every kind but a point fixed in LVLH).
    pub fn moves(&self) -> bool {
        self.kind() != TargetKind::Lvlh
    }

    /// The target in LVLH at `t_s`, with its rate and acceleration.
    pub fn state(&self, t_s: f64) -> TargetState {
        match &self.place {
            TargetPlace::Lvlh(r) => TargetState::fixed(&Aim::Point(*r)),
            TargetPlace::Ground { site_itrs_m, .. } => {
                let r_n = self.site_n_jets(site_itrs_m, t_s);
                let ([x, y, z], radius) = self.chief.axes_jets(t_s);
                TargetState {
                    jet: [
                        jet::dot(&x, &r_n),
                        jet::dot(&y, &r_n) - radius,
                        jet::dot(&z, &r_n),
                    ],
                    direction: false,
                }
            }
            TargetPlace::Celestial(d_n) => {
                let d = jet::jvec(d_n);
                let ([x, y, z], _) = self.chief.axes_jets(t_s);
                TargetState {
                    jet: [jet::dot(&x, &d), jet::dot(&y, &d), jet::dot(&z, &d)],
                    direction: true,
                }
            }
        }
    }

    /// Where the target is in LVLH at `t_s`.
    pub fn aim(&self, t_s: f64) -> Aim {
        self.state(t_s).aim()
    }

    /// `RC2Iᵀ R3(θ)ᵀ r` with θ̇ = ω_E, as jets: a site's GCRS position.
    fn site_n_jets(&self, r_itrs: &Vector3<f64>, t_s: f64) -> JVec {
        let (rc2i, theta) = self.earth.parts(t_s);
        let (s, c) = Jet::new(theta, EARTH_ROTATION_RAD_S, 0.0).sin_cos();
        let (x, y) = (Jet::constant(r_itrs.x), Jet::constant(r_itrs.y));
        let q = [c * x - s * y, s * x + c * y, Jet::constant(r_itrs.z)];
        std::array::from_fn(|i| {
            q[0].scale(rc2i[(0, i)]) + q[1].scale(rc2i[(1, i)]) + q[2].scale(rc2i[(2, i)])
        })
    }

    /// A site's GCRS position at `t_s` \[m\].
    pub fn site_n_m(&self, r_itrs: &Vector3<f64>, t_s: f64) -> Vector3<f64> {
        self.earth.dcm_itrs_gcrs(t_s).transpose() * r_itrs
    }

    /// The chief's elevation above a ground site's horizon at `t_s` \[rad\]; `None` for other
    /// targets.
    pub fn elevation_rad(&self, t_s: f64) -> Option<f64> {
        self.look(t_s).map(|(el, _)| el)
    }

    /// The range from the target to the chief at `t_s` \[m\]; `None` for a star.
    pub fn range_m(&self, t_s: f64) -> Option<f64> {
        match &self.place {
            TargetPlace::Lvlh(r) => Some(r.norm()),
            TargetPlace::Ground { .. } => self.look(t_s).map(|(_, range)| range),
            TargetPlace::Celestial(_) => None,
        }
    }

    /// Elevation \[rad\] and range \[m\] of the chief seen from a ground site.
    fn look(&self, t_s: f64) -> Option<(f64, f64)> {
        let TargetPlace::Ground {
            site_itrs_m,
            up_itrs,
            ..
        } = &self.place
        else {
            return None;
        };
        let dcm = self.earth.dcm_itrs_gcrs(t_s);
        let r_c_itrs = dcm * self.chief.position_n_m(t_s);
        let rel = r_c_itrs - site_itrs_m;
        let range = rel.norm();
        Some(((up_itrs.dot(&rel) / range).clamp(-1.0, 1.0).asin(), range))
    }

    /// The chief's geodetic latitude and longitude at `t_s` \[rad\] (its ground track).
    pub fn chief_latitude_longitude_rad(&self, t_s: f64) -> (f64, f64) {
        let r = self.earth.dcm_itrs_gcrs(t_s) * self.chief.position_n_m(t_s);
        let (lat, lon, _) = geodetic(&r);
        (lat, lon)
    }

    /// The passes over a ground site during `0 ≤ t ≤ end_s`, in time order; none for other
    /// targets (see the module docs for the search).
    pub fn passes(&self, end_s: f64) -> Vec<Pass> {
        let TargetPlace::Ground { mask_rad, .. } = self.place else {
            return Vec::new();
        };
        if !(end_s.is_finite() && end_s >= 0.0) {
            return Vec::new();
        }
        let el = |t: f64| self.elevation_rad(t).unwrap_or(f64::NEG_INFINITY);
        let grid = scan_grid(end_s);
        intervals_at_or_above(&el, mask_rad, 0.1, &grid)
            .into_iter()
            .map(|(aos_s, los_s)| {
                let best = |f: &dyn Fn(f64) -> f64| {
                    // The best grid point inside the pass, refined between its neighbours.
                    let inside = grid.iter().copied().filter(|t| (aos_s..=los_s).contains(t));
                    let t0 = inside
                        .chain([aos_s, los_s])
                        .max_by(|a, b| f(*a).total_cmp(&f(*b)))
                        .unwrap_or(aos_s);
                    let t = golden_max(
                        f,
                        (t0 - PASS_SCAN_S).max(aos_s),
                        (t0 + PASS_SCAN_S).min(los_s),
                    );
                    if f(t) >= f(t0) { t } else { t0 }
                };
                let max_elevation_s = best(&el);
                let range = |t: f64| -self.range_m(t).unwrap_or(f64::INFINITY);
                let t_range = best(&range);
                Pass {
                    aos_s,
                    los_s,
                    max_elevation_rad: el(max_elevation_s),
                    max_elevation_s,
                    min_range_m: -range(t_range),
                }
            })
            .collect()
    }

    /// When the target can be pointed at over `[0, end_s]`, in time order: a ground site above
    /// its mask from the chief (its passes), a star not hidden by the Earth from the chief, a
    /// point fixed in LVLH always (see the module docs).
    pub fn windows(&self, end_s: f64) -> Vec<Window> {
        if !(end_s.is_finite() && end_s >= 0.0) {
            return Vec::new();
        }
        let found = match &self.place {
            TargetPlace::Lvlh(_) => vec![(0.0, end_s)],
            TargetPlace::Ground { .. } => {
                let passes = self.passes(end_s);
                passes.iter().map(|p| (p.aos_s, p.los_s)).collect()
            }
            TargetPlace::Celestial(d) => {
                // The ray's distance from the Earth's centre changes no faster than the chief
                // moves (below the 11.2 km/s escape speed at the surface), so a grid extremum
                // next to an unseen crossing is within one step's travel of the radius.
                let margin_m = 11.2e3 * PASS_SCAN_S;
                let f = |t: f64| ray_distance_m(&self.chief.position_n_m(t), d);
                intervals_at_or_above(&f, EARTH_RADIUS_M, margin_m, &scan_grid(end_s))
            }
        };
        found
            .into_iter()
            .map(|(start_s, end_s)| Window { start_s, end_s })
            .collect()
    }
}

/// The distance from the Earth's centre to the ray from `r` along the unit `d` \[m\]:
/// `|r − min(r · d, 0) d|`, the miss distance `|r − (r · d) d|` when the ray heads past the
/// Earth (`r · d < 0`), else `|r|`.
fn ray_distance_m(r: &Vector3<f64>, d: &Vector3<f64>) -> f64 {
    (r - d * r.dot(d).min(0.0)).norm()
}

/// The grid of the searches over `[0, end_s]`: every [`PASS_SCAN_S`], the last point at
/// `end_s`.
fn scan_grid(end_s: f64) -> Vec<f64> {
    let steps = (end_s / PASS_SCAN_S).ceil().max(1.0) as u64;
    (0..=steps)
        .map(|k| (k as f64 * PASS_SCAN_S).min(end_s))
        .collect()
}

/// The maximal intervals of the grid's span where `f ≥ level`, in time order (the module
/// docs' search): `f` sampled on `grid`, each crossing bisected between its two samples, and a
/// grid maximum below `level` (a grid minimum above it) within `margin` of it refined by
/// golden section over its two neighbouring steps, so that an interval above (a gap below)
/// shorter than a step is not missed. An interval under way at either end is cut there.
fn intervals_at_or_above(
    f: &dyn Fn(f64) -> f64,
    level: f64,
    margin: f64,
    grid: &[f64],
) -> Vec<(f64, f64)> {
    let yes = |t: f64| f(t) >= level;
    let no = |t: f64| !yes(t);
    let values: Vec<f64> = grid.iter().map(|&t| f(t)).collect();
    let mut found: Vec<(f64, f64)> = Vec::new();
    let mut start: Option<f64> = (values[0] >= level).then_some(grid[0]);
    for k in 1..grid.len() {
        let (t0, t1) = (grid[k - 1], grid[k]);
        let (was, is) = (values[k - 1] >= level, values[k] >= level);
        if !was && is {
            start = Some(bisect(&yes, t0, t1));
        } else if was && !is {
            found.push((start.take().unwrap_or(t0), bisect(&no, t0, t1)));
        } else if k + 1 < grid.len() {
            let (v0, v1, v2) = (values[k - 1], values[k], values[k + 1]);
            let (a, b) = (t0, grid[k + 1]);
            if !was && v1 >= v0 && v1 >= v2 && v1 > level - margin {
                // A grid maximum below the level may hide a short interval above it.
                let t_max = golden_max(f, a, b);
                if yes(t_max) && found.last().is_none_or(|l| l.1 < t_max) {
                    found.push((bisect(&yes, a, t_max), bisect(&no, t_max, b)));
                }
            } else if was && v1 <= v0 && v1 <= v2 && v1 < level + margin {
                // A grid minimum above the level may hide a short gap below it.
                let t_min = golden_max(&|t| -f(t), a, b);
                if no(t_min) && start.is_some_and(|s| s < t_min) {
                    found.push((start.take().unwrap_or(a), bisect(&no, a, t_min)));
                    start = Some(bisect(&yes, t_min, b));
                }
            }
        }
    }
    if let Some(s) = start {
        found.push((s, grid[grid.len() - 1]));
    }
    found
}

/// The first time in `[a, b]` where `yes` holds, given `yes(b)` and not `yes(a)`, to
/// [`TIME_TOLERANCE_S`].
fn bisect(yes: &dyn Fn(f64) -> bool, mut a: f64, mut b: f64) -> f64 {
    while b - a > TIME_TOLERANCE_S {
        let m = 0.5 * (a + b);
        if yes(m) {
            b = m;
        } else {
            a = m;
        }
    }
    b
}

/// The maximiser of a unimodal `f` on `[a, b]` by golden-section search, to
/// [`TIME_TOLERANCE_S`].
fn golden_max(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while b - a > TIME_TOLERANCE_S {
        if fc >= fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{Celestial, GroundSite, Mission};

    const DAY_S: f64 = 86_400.0;

    /// The patent example's circular orbit (7200 km, equatorial: its pole is GCRS z) looking at
    /// the star at right ascension `ra_deg`, declination `dec_deg`.
    fn star(ra_deg: f64, dec_deg: f64) -> TargetMotion {
        let mut m = Mission::patent_example();
        m.target_mut().position_m = None;
        m.target_mut().celestial = Some(Celestial { ra_deg, dec_deg });
        m.target_motion(DAY_S).unwrap()
    }

    /// Checks a day of `motion`'s windows against a second test of visibility, and their
    /// boundaries; returns them.
    fn checked_star_windows(motion: &TargetMotion) -> Vec<Window> {
        let (TargetPlace::Celestial(d), ChiefPath::Circular(orbit)) =
            (motion.place(), motion.chief())
        else {
            panic!("a star seen from the circular orbit");
        };
        // Truth: hidden iff the angle between d and −r is below the Earth's angular radius
        // asin(R_E / |r|) (no ray distance, no search).
        let hidden = |t: f64| {
            let r = motion.chief().position_n_m(t);
            d.angle(&-r) < (EARTH_RADIUS_M / r.norm()).asin()
        };
        let windows = motion.windows(DAY_S);
        let in_window = |t: f64| windows.iter().any(|w| w.contains(t));
        // Each window's middle and each gap's, and instants a few seconds (a quarter of the
        // window or gap when shorter) either side of each boundary.
        let (mut inside, mut outside) = (Vec::new(), Vec::new());
        let mut edges = vec![0.0];
        edges.extend(windows.iter().flat_map(|w| [w.start_s, w.end_s]));
        edges.push(DAY_S);
        for (k, pair) in edges.windows(2).enumerate() {
            let (a, b) = (pair[0], pair[1]);
            if b <= a {
                continue;
            }
            let side = if k % 2 == 0 {
                &mut outside
            } else {
                &mut inside
            };
            let near = (0.25 * (b - a)).min(2.0);
            side.push(0.5 * (a + b));
            if a > 0.0 {
                side.push(a + near);
            }
            if b < DAY_S {
                side.push(b - near);
            }
        }
        // And every half hour, on whichever side the windows put it.
        for k in 0..=48 {
            let t = DAY_S * k as f64 / 48.0;
            if in_window(t) {
                &mut inside
            } else {
                &mut outside
            }
            .push(t);
        }
        for &t in &inside {
            assert!(in_window(t) && !hidden(t), "t = {t} s should be visible");
        }
        for &t in &outside {
            assert!(!in_window(t) && hidden(t), "t = {t} s should be hidden");
        }
        // The boundaries: the miss distance |r − (r·d) d| is R_E there, to how far it moves in
        // TIME_TOLERANCE_S: it changes no faster than the chief moves, |v| = 2π ℜ / T (7.4 km/s,
        // so 7.4 mm), plus round-off (1e-9 of 7e6 m).
        let speed = std::f64::consts::TAU * orbit.radius_m() / orbit.period_s();
        let tolerance_m = speed * TIME_TOLERANCE_S + 1e-6;
        let mut worst: f64 = 0.0;
        for &t in edges.iter().filter(|&&t| t > 0.0 && t < DAY_S) {
            let r = motion.chief().position_n_m(t);
            assert!(r.dot(d) < 0.0, "t = {t} s");
            worst = worst.max(((r - d * r.dot(d)).norm() - EARTH_RADIUS_M).abs());
        }
        eprintln!(
            "{} windows; {} instants inside and {} outside; boundaries within {worst:.1e} m of R_E",
            windows.len(),
            inside.len(),
            outside.len()
        );
        assert!(worst <= tolerance_m, "{worst} m > {tolerance_m} m");
        windows
    }

    #[test]
    fn a_star_near_the_orbit_plane_is_hidden_once_an_orbit() {
        // At t = 0 the chief is at (ℜ, 0, 0) and the star, at right ascension 180°, behind the
        // Earth: the day starts in an occultation (its first minute is all hidden), then one
        // occultation an orbit.
        let motion = star(180.0, 5.0);
        let windows = checked_star_windows(&motion);
        let ChiefPath::Circular(orbit) = motion.chief() else {
            unreachable!()
        };
        let orbits = DAY_S / orbit.period_s();
        assert!(windows[0].start_s > 0.0);
        assert!(windows.len() as f64 >= orbits.floor() && windows.len() as f64 <= orbits.ceil());
        assert!(motion.windows(60.0).is_empty());
    }

    #[test]
    fn a_star_near_the_orbit_pole_is_never_hidden() {
        let windows = checked_star_windows(&star(40.0, 85.0));
        assert_eq!(
            windows,
            [Window {
                start_s: 0.0,
                end_s: DAY_S
            }]
        );
    }

    #[test]
    fn a_grazing_star_s_occultations_shorter_than_the_grid_step_are_found() {
        // Hidden where ℜ² (sin²β + cos²β ψ²) < R_E² near ψ = 0 (ψ the angle past the star's
        // antipode, β the declination): sin²β = (R_E/ℜ)² − (cos β · 1e-3)², ψ < 1e-3 rad, an
        // occultation of 2e-3 / n ≈ 1.9 s an orbit.
        let (ratio, c) = (
            EARTH_RADIUS_M / 7.2e6,
            (1.0 - (EARTH_RADIUS_M / 7.2e6).powi(2)).sqrt(),
        );
        let dec = (ratio * ratio - (c * 1e-3).powi(2)).sqrt().asin();
        let windows = checked_star_windows(&star(0.0, dec.to_degrees()));
        let gaps: Vec<f64> = windows
            .windows(2)
            .map(|w| w[1].start_s - w[0].end_s)
            .collect();
        assert!(gaps.len() >= 13, "{windows:?}");
        assert!(gaps.iter().all(|g| (1.5..2.5).contains(g)), "{gaps:?}");
    }

    #[test]
    fn a_ground_site_s_windows_are_its_passes() {
        let mut m = Mission::patent_example();
        m.orbit.radius_m = 6_878_137.0;
        m.orbit.inclination_deg = 97.4;
        m.orbit.raan_deg = 149.6;
        m.orbit.arg_latitude_deg = 35.8;
        m.orbit.epoch_utc = "2027-03-21T01:30:00Z".into();
        m.target_mut().position_m = None;
        m.target_mut().ground = Some(GroundSite {
            latitude_deg: 36.37,
            longitude_deg: 127.36,
            altitude_m: 80.0,
        });
        let motion = m.target_motion(DAY_S).unwrap();
        let passes = motion.passes(DAY_S);
        assert!(passes.len() >= 3, "{passes:?}");
        let expected: Vec<Window> = passes
            .iter()
            .map(|p| Window {
                start_s: p.aos_s,
                end_s: p.los_s,
            })
            .collect();
        assert_eq!(motion.windows(DAY_S), expected);
    }

    #[test]
    fn a_point_fixed_in_lvlh_is_always_in_its_window() {
        let motion = Mission::patent_example().target_motion(1000.0).unwrap();
        assert_eq!(
            motion.windows(1000.0),
            [Window {
                start_s: 0.0,
                end_s: 1000.0
            }]
        );
    }
}
