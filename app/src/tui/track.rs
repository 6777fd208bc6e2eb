//! The target over the run, as the workbench shows it (of several, the one pointed at at the
//! preview time): its motion, its passes and its sampled path, computed once for the fields
//! they depend on (which target, the orbit, the target and the run's duration) and reused by
//! every other edit and every redraw; and the defaults a change of the target's kind starts
//! from.
//!
//! **Cost.** Building the motion precomputes the Earth's orientation for the span (one node,
//! ≈ 26 µs, per hour); the pass search samples the elevation every 5 s. Both are bounded by
//! [`SCAN_LIMIT_S`], so an edit of a long run stays quick; a preview time beyond it is still
//! exact (its two nodes are computed when asked). Drawing only reads the samples.
//!
//! **Frames and units.** Aims are LVLH (+y radial out, +z orbit normal, +x = y × z), points in
//! metres, directions unit; times in seconds from the epoch; angles in degrees in the mission,
//! radians here unless named `_deg`.

use crate::mission::{Celestial, GroundSite, Mission, Orbit, PerturbationSettings, Target};
use boresight_core::planner::Aim;
use boresight_core::target::{Pass, TargetMotion};
use nalgebra::Vector3;

/// The longest stretch of the run scanned for passes and sampled for the path \[s\] (two
/// days): an edit of the target then costs at most ≈ 15 ms.
pub const SCAN_LIMIT_S: f64 = 2.0 * 86_400.0;

/// Path samples per orbit period.
const SAMPLES_PER_ORBIT: f64 = 96.0;

/// The most path samples.
const MAX_SAMPLES: usize = 2048;

/// How far from the centroid a star's direction puts the LVLH point that replaces it \[m\].
pub const STAR_TO_POINT_M: f64 = 1.0e6;

/// Where an LVLH point goes when nothing better is known: 500 km below the chief \[m\].
const FALLBACK_POINT_M: [f64; 3] = [0.0, -500_000.0, 0.0];

/// The target's kind as the mission writes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `position_m`: a point fixed in LVLH.
    Lvlh,
    /// `ground`: a site on the turning Earth.
    Ground,
    /// `celestial`: a star.
    Star,
}

impl Kind {
    /// The kind of `target` (the first one written, if several are).
    pub fn of(target: &Target) -> Kind {
        if target.ground.is_some() {
            Kind::Ground
        } else if target.celestial.is_some() {
            Kind::Star
        } else {
            Kind::Lvlh
        }
    }

    /// The kind `K` switches to: LVLH point → ground site → star → LVLH point.
    pub fn next(self) -> Kind {
        match self {
            Kind::Lvlh => Kind::Ground,
            Kind::Ground => Kind::Star,
            Kind::Star => Kind::Lvlh,
        }
    }

    /// Its place in per-kind tables.
    pub fn index(self) -> usize {
        match self {
            Kind::Lvlh => 0,
            Kind::Ground => 1,
            Kind::Star => 2,
        }
    }

    /// The name a target of this kind gets when it is made from another kind.
    pub fn default_name(self) -> &'static str {
        match self {
            Kind::Lvlh => "point",
            Kind::Ground => "site",
            Kind::Star => "star",
        }
    }

    /// How the screen names it.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Lvlh => "point fixed in LVLH",
            Kind::Ground => "ground site",
            Kind::Star => "star",
        }
    }
}

/// The fields the motion depends on: the target (its index and its fields), the orbit, the
/// duration, and the forces and step the chief is integrated with.
type Key = (usize, Orbit, Target, f64, PerturbationSettings, f64);

/// One target over the run: the one pointed at at the preview time.
#[derive(Clone, Debug)]
pub struct Track {
    key: Key,
    /// Which of the mission's targets it is (an index into `Mission::targets`).
    pub target: usize,
    /// The motion, or why the orbit or the target cannot place it.
    pub motion: Result<TargetMotion, String>,
    /// The passes over a ground site in `[0, scanned_s]`, in time order.
    pub passes: Vec<Pass>,
    /// How much of the run was scanned and sampled: the duration, at most [`SCAN_LIMIT_S`].
    pub scanned_s: f64,
    /// `(t, aim)` samples over `[0, scanned_s]`, in time order; empty for a point fixed in
    /// LVLH (it does not move).
    pub path: Vec<(f64, Aim)>,
}

impl Track {
    /// The track of `mission`'s target `target` (its first if there is no such target).
    pub fn of(mission: &Mission, target: usize) -> Track {
        let target = existing(mission, target);
        let key: Key = (
            target,
            mission.orbit.clone(),
            nth_target(mission, target).clone(),
            mission.sim.duration_s,
            mission.perturbations,
            mission.sim.dt_s,
        );
        let duration = mission.sim.duration_s;
        let scanned_s = if duration.is_finite() && duration > 0.0 {
            duration.min(SCAN_LIMIT_S)
        } else {
            0.0
        };
        let motion = if target == 0 {
            mission.target_motion(scanned_s)
        } else {
            mission
                .target_motions(scanned_s)
                .map(|mut all| all.swap_remove(target))
        }
        .map_err(|e| e.to_string());
        let (passes, path) = match &motion {
            Ok(m) if m.moves() => {
                let period = mission
                    .circular_orbit()
                    .map_or(f64::INFINITY, |o| o.period_s());
                let wanted = (scanned_s / period * SAMPLES_PER_ORBIT).ceil();
                let n = if wanted.is_finite() {
                    (wanted as usize).clamp(128, MAX_SAMPLES)
                } else {
                    128
                };
                let path = (0..n)
                    .map(|k| {
                        let t = scanned_s * k as f64 / (n - 1) as f64;
                        (t, m.aim(t))
                    })
                    .collect();
                (m.passes(scanned_s), path)
            }
            _ => (Vec::new(), Vec::new()),
        };
        Track {
            key,
            target,
            motion,
            passes,
            scanned_s,
            path,
        }
    }

    /// Rebuilds the track if it is of another target, or the orbit, the target or the
    /// duration changed; returns whether it did.
    pub fn update(&mut self, mission: &Mission, target: usize) -> bool {
        let target = existing(mission, target);
        let same = self.key.0 == target
            && self.key.1 == mission.orbit
            && self.key.2 == *nth_target(mission, target)
            && self.key.3.to_bits() == mission.sim.duration_s.to_bits()
            && self.key.4 == mission.perturbations
            && self.key.5.to_bits() == mission.sim.dt_s.to_bits();
        if !same {
            *self = Track::of(mission, target);
        }
        !same
    }

    /// Where the target is at `t_s`, if the orbit and the target are usable.
    pub fn aim(&self, t_s: f64) -> Option<Aim> {
        self.motion.as_ref().ok().map(|m| m.aim(t_s))
    }

    /// The index of the pass under way at `t_s`, if one is.
    pub fn pass_at(&self, t_s: f64) -> Option<usize> {
        self.passes.iter().position(|p| p.contains(t_s))
    }

    /// The index of the pass under way at `t_s`, else of the next one, else of the last one.
    pub fn pass_near(&self, t_s: f64) -> Option<usize> {
        self.pass_at(t_s)
            .or_else(|| self.passes.iter().position(|p| p.aos_s > t_s))
            .or_else(|| self.passes.len().checked_sub(1))
    }

    /// The chief's sub-satellite point at `t_s` as a site on the ellipsoid, if the orbit is
    /// usable.
    pub fn sub_satellite_point(&self, t_s: f64) -> Option<GroundSite> {
        let m = self.motion.as_ref().ok()?;
        let (lat, lon) = m.chief_latitude_longitude_rad(t_s);
        Some(GroundSite {
            latitude_deg: round_to(lat.to_degrees(), 1e-4),
            longitude_deg: round_to(lon.to_degrees(), 1e-4),
            altitude_m: 0.0,
        })
    }
}

/// `i` if the mission has a target `i`, else 0 (its first).
fn existing(mission: &Mission, i: usize) -> usize {
    if i < mission.targets().len() { i } else { 0 }
}

/// The mission's target `i`, or its first if there is no such target.
fn nth_target(mission: &Mission, i: usize) -> &Target {
    mission.targets().get(i).unwrap_or(mission.target())
}

/// `v` rounded to a multiple of `step` (so that a default reads well in the file).
fn round_to(v: f64, step: f64) -> f64 {
    let r = (v / step).round() * step;
    // Printed through the shortest representation of the rounded decimal.
    format!("{r:.6}").parse().unwrap_or(r)
}

/// A star's right ascension and declination \[deg\] for the LVLH direction `d_h` at `t_s`
/// (`d_n = dcm_nh(t) d_h`), if the orbit is usable and `d_h` is not zero.
pub fn star_along(mission: &Mission, d_h: &Vector3<f64>, t_s: f64) -> Option<Celestial> {
    let orbit = mission.circular_orbit().ok()?;
    let n = d_h.norm();
    if !(n.is_finite() && n > 0.0) {
        return None;
    }
    let d_n = orbit.dcm_nh(t_s) * (d_h / n);
    let ra = d_n.y.atan2(d_n.x).to_degrees().rem_euclid(360.0);
    let dec = d_n.z.clamp(-1.0, 1.0).asin().to_degrees();
    Some(Celestial {
        ra_deg: round_to(ra, 1e-4),
        dec_deg: round_to(dec, 1e-4),
    })
}

/// The coordinates (and the name) of each kind last seen in this session, so that switching
/// kinds and back returns to them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Remembered {
    /// The last LVLH point \[m\].
    pub lvlh: Option<[f64; 3]>,
    /// The last site and its mask as written.
    pub ground: Option<(GroundSite, Option<f64>)>,
    /// The last star.
    pub star: Option<Celestial>,
    /// The name the target had as each kind, in [`Kind::index`] order.
    pub names: [Option<String>; 3],
}

impl Remembered {
    /// Keeps `target`'s coordinates for its kind.
    pub fn keep(&mut self, target: &Target) {
        if let Some(p) = target.position_m {
            self.lvlh = Some(p);
        }
        if let Some(g) = target.ground {
            self.ground = Some((g, target.elevation_mask_deg));
        }
        if let Some(c) = target.celestial {
            self.star = Some(c);
        }
        self.names[Kind::of(target).index()] = Some(target.name.clone());
    }
}

/// Where the new coordinates of a switch come from, for the status line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// The ones this kind had earlier in the session.
    Remembered,
    /// Derived from where the target is at the preview time.
    Derived,
    /// A fixed default (the orbit cannot place anything).
    Fixed,
}

/// `target` switched to `kind`: the coordinates it had earlier in the session, else ones
/// derived from where it is at `t_s` (a site at the chief's sub-satellite point; a star along
/// the line of sight from `centroid_h_m`; an LVLH point where the target is, or for a star
/// [`STAR_TO_POINT_M`] along its direction), else a fixed default. The name is the one the
/// target had as that kind, else the kind's own ([`Kind::default_name`]: a star made from a
/// site is not named after the site); every other kind's field, and the mask off a site, is
/// cleared.
pub fn switched(
    mission: &Mission,
    track: &Track,
    remembered: &Remembered,
    kind: Kind,
    t_s: f64,
    centroid_h_m: &Vector3<f64>,
) -> (Target, Origin) {
    let mut target = Target {
        position_m: None,
        name: remembered.names[kind.index()]
            .clone()
            .unwrap_or_else(|| kind.default_name().to_string()),
        ground: None,
        celestial: None,
        elevation_mask_deg: None,
        priority: None,
    };
    let aim = track.aim(t_s);
    let origin = match kind {
        Kind::Lvlh => {
            let (p, origin) = match (remembered.lvlh, aim) {
                (Some(p), _) => (p, Origin::Remembered),
                (None, Some(Aim::Point(p))) => (p.into(), Origin::Derived),
                (None, Some(Aim::Direction(d))) => {
                    ((centroid_h_m + d * STAR_TO_POINT_M).into(), Origin::Derived)
                }
                (None, None) => (FALLBACK_POINT_M, Origin::Fixed),
            };
            target.position_m = Some(p.map(|c| round_to(c, 1e-3)));
            origin
        }
        Kind::Ground => {
            let (site, mask, origin) = match (remembered.ground, track.sub_satellite_point(t_s)) {
                (Some((g, mask)), _) => (g, mask, Origin::Remembered),
                (None, Some(g)) => (g, None, Origin::Derived),
                (None, None) => (
                    GroundSite {
                        latitude_deg: 0.0,
                        longitude_deg: 0.0,
                        altitude_m: 0.0,
                    },
                    None,
                    Origin::Fixed,
                ),
            };
            target.ground = Some(site);
            target.elevation_mask_deg = mask;
            origin
        }
        Kind::Star => {
            let derived =
                aim.and_then(|a| star_along(mission, &a.line_of_sight(centroid_h_m), t_s));
            let (star, origin) = match (remembered.star, derived) {
                (Some(c), _) => (c, Origin::Remembered),
                (None, Some(c)) => (c, Origin::Derived),
                (None, None) => (
                    Celestial {
                        ra_deg: 0.0,
                        dec_deg: 0.0,
                    },
                    Origin::Fixed,
                ),
            };
            target.celestial = Some(star);
            origin
        }
    };
    (target, origin)
}
