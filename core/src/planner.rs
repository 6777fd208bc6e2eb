//! Virtual-structure pointing planner: patent KR 10-0865904 claims 1–4, generalised to N ≥ 3
//! (and, in [`plan_any`], to a lone satellite).
//!
//! **Frames and units.** Every input and output vector is in the chief's LVLH frame H (origin at
//! the chief, +y radial out, +z along the orbit normal, +x = y × z), in metres or as a unit
//! vector. Angles are radians. The instrument boresight is body +z (patent ¶25). Quaternions
//! follow [`crate::attitude`]: Shuster scalar-last, `A(q_bh)` maps H components to body
//! components, reported with `q4 ≥ 0`.
//!
//! **Equations** (patent numbering; DESIGN.md §2 where it generalises or corrects):
//!
//! 1. Centroid `X = mean(P_i)` (eq 7). Normal: for N = 3 `S = XA × XC` (eq 8); for N ≥ 4 the
//!    oriented area normal `S = Σ (P_{i+1} − X) × (P_i − X)` (indices mod N), which is
//!    `3 (XA × XC)` for N = 3, so the patent is the special case.
//! 2. Structure frame (claim 2, eq 10–13): `V_z = S/|S|`; `V_y` = the reference satellite's
//!    direction from X (the patent's B, the *second* satellite) projected onto the plane ⟂ V_z;
//!    `V_x = V_y × V_z`; `R1 = [V_x V_y V_z]` (columns, so `R1` maps V components to H).
//! 3. `κ = angle(S, XT)` (eq 9, computed with atan2), `l = S × XT / |S × XT|` (eq 14),
//!    `R2` = Rodrigues rotation by κ about l (eq 15). When `S ∥ XT` the axis is undefined:
//!    κ = 0 uses `R2 = I`, κ = π rotates by π about `V_x`; both report `l = V_x`.
//! 4. Rotated positions `P_i' = X + R2 (P_i − X)` (eq 16–18).
//! 5. Targeting (claim 4): `z' = R2 R1 e_z`, `u_i = unit(T − P_i')`, minimal rotation
//!    `l_i = z' × u_i / |z' × u_i|`, `γ_i = atan2(|z' × u_i|, z' · u_i)`. For a coplanar formation
//!    this equals eq 19–25 (B's axis is the structure x axis, eq 22); it also points a
//!    non-coplanar formation exactly. `u_i ∥ z'` gives `γ_i = 0, R_i = I`; `u_i` antiparallel
//!    gives `γ_i = π` about the structure x axis.
//! 6. `C_i = R_i R2 R1` (eq 28–30). C's *columns* are the body axes in H, so the attitude matrix
//!    is `A_d = C_iᵀ` (DESIGN.md §1 correction of eq 31–34, which would give the conjugate);
//!    `q_d = quat(A_d)` by Shepperd's method, not eq 31–34, which fail near 180°.
//! 7. Slew from the current attitude q: `δq = q_d ⊗ q⁻¹`, angle `2 atan2(|δq_v|, |δq4|)`,
//!    eigen-axis `δq_v / |δq_v|` (the same components in the current and commanded body frames).
//!
//! **Limits.** Degenerate input returns a [`PlanError`] that names the case and the satellites;
//! no output is ever NaN. Geometric tolerances are [`GEOMETRY_TOLERANCE`] times the formation
//! radius (the largest distance of a satellite from the centroid). The planner is purely
//! geometric: it knows nothing of orbit dynamics, time or actuator limits.

use crate::attitude::{Quat, axis_angle_matrix};
use nalgebra::{Matrix3, Vector3};

/// Relative tolerance of every geometric degeneracy test, as a fraction of the formation radius
/// (lengths) or of the largest possible value (areas, sines).
pub const GEOMETRY_TOLERANCE: f64 = 1e-9;

/// Below this sine of κ the structure normal and the line to the target count as parallel. The
/// per-satellite step still points every boresight exactly, whatever R2 is.
const PARALLEL_SINE: f64 = 1e-12;

/// Index of the satellite whose direction from the centroid sets `V_y` (the patent's B).
pub const REFERENCE_SATELLITE: usize = 1;

/// One satellite as the planner sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct SatelliteSpec {
    /// Name used in errors and reports.
    pub name: String,
    /// Position relative to the chief, LVLH components \[m\].
    pub r_h_m: Vector3<f64>,
    /// Current attitude, LVLH → body; unit within [`crate::attitude::UNIT_NORM_TOLERANCE`].
    pub q_bh: Quat,
}

/// The formation-wide part of a plan.
#[derive(Clone, Debug, PartialEq)]
pub struct FormationPlan {
    /// Centroid X \[m\].
    pub centroid_h_m: Vector3<f64>,
    /// Unit structure normal S/|S| (= V_z).
    pub normal_h: Vector3<f64>,
    /// Rotation angle κ between S and XT \[rad\], in [0, π].
    pub kappa_rad: f64,
    /// Unit rotation axis l (V_x when κ is 0 or π).
    pub rotation_axis_h: Vector3<f64>,
    /// R1 = [V_x V_y V_z]: structure components → LVLH components.
    pub dcm_hv: Matrix3<f64>,
    /// R2: the active rotation by κ about l, in LVLH.
    pub rot2_h: Matrix3<f64>,
    /// Index of the satellite that set V_y (normally [`REFERENCE_SATELLITE`]).
    pub reference_index: usize,
    /// Largest distance of a satellite from the centroid \[m\]; the scale of the tolerances.
    pub radius_m: f64,
}

/// The per-satellite part of a plan, in the order of the input.
#[derive(Clone, Debug, PartialEq)]
pub struct SatellitePlan {
    /// Rotated position P_i' = X + R2 (P_i − X) \[m\].
    pub r_after_h_m: Vector3<f64>,
    /// Targeting angle γ_i \[rad\], in [0, π].
    pub gamma_rad: f64,
    /// Unit targeting axis l_i in LVLH (V_x after rotation when γ_i = 0).
    pub targeting_axis_h: Vector3<f64>,
    /// C_i = R_i R2 R1: columns are the commanded body axes in LVLH (body → LVLH).
    pub dcm_hb_cmd: Matrix3<f64>,
    /// Commanded attitude q_d, LVLH → body, `q4 ≥ 0`; `A(q_d) = C_iᵀ`.
    pub q_bh_cmd: Quat,
    /// Commanded boresight (body +z) in LVLH, unit: `A(q_d)ᵀ e_z`.
    pub boresight_h: Vector3<f64>,
    /// Slew angle from the current attitude to q_d \[rad\], in [0, π].
    pub slew_rad: f64,
    /// Unit eigen-axis of that slew in body axes; zero when no slew is needed.
    pub slew_axis_b: Vector3<f64>,
}

/// A complete plan: the formation and one entry per satellite, in input order.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The structure and its rotation.
    pub formation: FormationPlan,
    /// One entry per input satellite.
    pub satellites: Vec<SatellitePlan>,
}

/// Why a formation cannot be planned. Every variant names the satellites involved.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// Fewer than three satellites define no plane.
    #[error(
        "a formation needs at least 3 satellites to define a structure plane, got {count} (a lone satellite is simulated on its own)"
    )]
    TooFewSatellites {
        /// How many were given.
        count: usize,
    },
    /// An input coordinate is NaN or infinite.
    #[error("{what} is not a finite number (got {value})")]
    NonFinite {
        /// Which input, e.g. `satellite "B" position x`.
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A current attitude is not a unit quaternion.
    #[error("the attitude of satellite \"{name}\" is not a unit quaternion (norm {norm})")]
    NonUnitAttitude {
        /// Satellite name.
        name: String,
        /// Its norm.
        norm: f64,
    },
    /// Two satellites share a position.
    #[error(
        "satellites \"{first}\" and \"{second}\" coincide: {} m apart in a formation of radius {} m",
        Metres(*.distance_m), Metres(*.radius_m)
    )]
    CoincidentSatellites {
        /// The earlier satellite in the input.
        first: String,
        /// The later one.
        second: String,
        /// Their distance \[m\].
        distance_m: f64,
        /// Formation radius \[m\].
        radius_m: f64,
    },
    /// All satellites lie on one line: no structure plane.
    #[error(
        "satellites {} are collinear (farthest off the line by {} m in a formation of radius {} m): they define no structure plane",
        quoted(.names), Metres(*.offset_m), Metres(*.radius_m)
    )]
    Collinear {
        /// Every satellite, in input order.
        names: Vec<String>,
        /// Largest distance of a satellite from the common line \[m\].
        offset_m: f64,
        /// Formation radius \[m\].
        radius_m: f64,
    },
    /// N ≥ 4 satellites not on one line whose oriented areas cancel (a "bow-tie" order).
    #[error(
        "the oriented area normal of satellites {} vanishes: list them in order around the formation (their triangle areas cancel in the given order)",
        quoted(.names)
    )]
    VanishingNormal {
        /// Every satellite, in input order.
        names: Vec<String>,
    },
    /// The target is at the centroid: no direction to point the structure at.
    #[error(
        "the target is at the formation centroid ({} m away, formation radius {} m): the pointing direction is undefined",
        Metres(*.distance_m), Metres(*.radius_m)
    )]
    TargetAtCentroid {
        /// Distance from target to centroid \[m\].
        distance_m: f64,
        /// Formation radius \[m\].
        radius_m: f64,
    },
    /// After the structure rotation a satellite sits on the target (non-coplanar formations).
    #[error(
        "satellite \"{name}\" lands on the target after the structure rotation ({} m away): its line of sight is undefined",
        Metres(*.distance_m)
    )]
    SatelliteOnTarget {
        /// Satellite name.
        name: String,
        /// Its distance from the target after rotation \[m\].
        distance_m: f64,
    },
    /// Inputs so large that the arithmetic overflowed.
    #[error(
        "the coordinates are too large to compute with (a result overflowed); formation radius {} m",
        Metres(*.radius_m)
    )]
    Overflow {
        /// Formation radius \[m\] (may itself be infinite).
        radius_m: f64,
    },
}

/// A length for messages: fixed point for everyday sizes, scientific otherwise.
struct Metres(f64);

impl std::fmt::Display for Metres {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v == 0.0 || (1e-3..1e9).contains(&v.abs()) {
            write!(f, "{v:.3}")
        } else {
            write!(f, "{v:.3e}")
        }
    }
}

fn quoted(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

impl PlanError {
    /// A short, stable name of the case, for machine-readable reports.
    pub fn case(&self) -> &'static str {
        match self {
            PlanError::TooFewSatellites { .. } => "too_few_satellites",
            PlanError::NonFinite { .. } => "non_finite",
            PlanError::NonUnitAttitude { .. } => "non_unit_attitude",
            PlanError::CoincidentSatellites { .. } => "coincident_satellites",
            PlanError::Collinear { .. } => "collinear",
            PlanError::VanishingNormal { .. } => "vanishing_normal",
            PlanError::TargetAtCentroid { .. } => "target_at_centroid",
            PlanError::SatelliteOnTarget { .. } => "satellite_on_target",
            PlanError::Overflow { .. } => "overflow",
        }
    }
}

fn check_finite(what: impl Fn(&str) -> String, v: &Vector3<f64>) -> Result<(), PlanError> {
    for (axis, value) in ["x", "y", "z"].iter().zip(v.iter()) {
        if !value.is_finite() {
            return Err(PlanError::NonFinite {
                what: what(axis),
                value: *value,
            });
        }
    }
    Ok(())
}

fn check_inputs(
    satellites: &[SatelliteSpec],
    target_h_m: &Vector3<f64>,
    minimum: usize,
) -> Result<(), PlanError> {
    if satellites.len() < minimum {
        return Err(PlanError::TooFewSatellites {
            count: satellites.len(),
        });
    }
    for s in satellites {
        check_finite(
            |a| format!("satellite \"{}\" position {a}", s.name),
            &s.r_h_m,
        )?;
        Quat::try_unit(s.q_bh.to_array()).map_err(|norm| PlanError::NonUnitAttitude {
            name: s.name.clone(),
            norm,
        })?;
    }
    check_finite(|a| format!("target position {a}"), target_h_m)
}

/// Finds a pair of satellites closer than `tol` with a sweep along a fixed oblique direction:
/// O(N log N) unless many satellites share a projection.
fn check_coincident(
    satellites: &[SatelliteSpec],
    tol: f64,
    radius_m: f64,
) -> Result<(), PlanError> {
    // (3, 2, 1)/√14: no axis-aligned or common formation plane projects all points together.
    let dir = Vector3::new(3.0, 2.0, 1.0) / 14f64.sqrt();
    let mut keys: Vec<(f64, usize)> = satellites
        .iter()
        .enumerate()
        .map(|(i, s)| (dir.dot(&s.r_h_m), i))
        .collect();
    keys.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    for (k, &(key_a, i)) in keys.iter().enumerate() {
        for &(key_b, j) in &keys[k + 1..] {
            if key_b - key_a > tol {
                break;
            }
            let distance_m = (satellites[i].r_h_m - satellites[j].r_h_m).norm();
            if distance_m <= tol {
                let (first, second) = (i.min(j), i.max(j));
                return Err(PlanError::CoincidentSatellites {
                    first: satellites[first].name.clone(),
                    second: satellites[second].name.clone(),
                    distance_m,
                    radius_m,
                });
            }
        }
    }
    Ok(())
}

fn names(satellites: &[SatelliteSpec]) -> Vec<String> {
    satellites.iter().map(|s| s.name.clone()).collect()
}

/// The structure normal S (not normalised): eq 8 for N = 3, the oriented area normal otherwise.
/// Returns S and an upper bound of |S| for the same distances, the scale of its tolerance.
fn structure_normal(satellites: &[SatelliteSpec], x: &Vector3<f64>) -> (Vector3<f64>, f64) {
    let n = satellites.len();
    if n == 3 {
        let xa = satellites[0].r_h_m - x;
        let xc = satellites[2].r_h_m - x;
        return (xa.cross(&xc), xa.norm() * xc.norm());
    }
    let mut s = Vector3::zeros();
    let mut bound = 0.0;
    for i in 0..n {
        let a = satellites[(i + 1) % n].r_h_m - x;
        let b = satellites[i].r_h_m - x;
        s += a.cross(&b);
        bound += a.norm() * b.norm();
    }
    (s, bound)
}

/// Distinguishes collinear satellites from a cancelling (bow-tie) order once |S| ≈ 0.
fn degenerate_normal(satellites: &[SatelliteSpec], x: &Vector3<f64>, radius_m: f64) -> PlanError {
    let far = satellites
        .iter()
        .map(|s| s.r_h_m - x)
        .max_by(|a, b| a.norm_squared().total_cmp(&b.norm_squared()))
        .unwrap_or_else(Vector3::zeros);
    let dir = far / far.norm();
    let offset_m = satellites
        .iter()
        .map(|s| (s.r_h_m - x).cross(&dir).norm())
        .fold(0.0, f64::max);
    if offset_m <= GEOMETRY_TOLERANCE * radius_m {
        PlanError::Collinear {
            names: names(satellites),
            offset_m,
            radius_m,
        }
    } else {
        PlanError::VanishingNormal {
            names: names(satellites),
        }
    }
}

/// Plans the formation: structure, rotation and each satellite's commanded attitude and slew.
///
/// `satellites` are in LVLH \[m\] with their current attitudes; `target_h_m` is the common target
/// in LVLH \[m\]. See the module docs for the equations and the degenerate cases.
///
/// The patent's worked example (¶109):
///
/// ```
/// use boresight_core::{plan, Quat, SatelliteSpec};
/// use nalgebra::Vector3;
///
/// let r3 = 3f64.sqrt();
/// let sat = |name: &str, r: [f64; 3]| SatelliteSpec {
///     name: name.into(),
///     r_h_m: Vector3::from(r),
///     q_bh: Quat::IDENTITY,
/// };
/// let sats = [
///     sat("A", [50.0 * r3, 0.0, -50.0]),
///     sat("B", [-50.0 * r3, 0.0, -50.0]),
///     sat("C", [0.0, 0.0, 100.0]),
/// ];
/// let p = plan(&sats, &Vector3::new(100.0, -100.0, 100.0))?;
/// assert!((p.formation.kappa_rad.to_degrees() - 54.7356103).abs() < 1e-7);
/// let q = p.satellites[0].q_bh_cmd.to_array();
/// assert!((q[3] - 0.325057584).abs() < 1e-9);
/// assert!((p.satellites[0].slew_rad.to_degrees() - 142.0619).abs() < 1e-4);
/// # Ok::<(), boresight_core::PlanError>(())
/// ```
pub fn plan(satellites: &[SatelliteSpec], target_h_m: &Vector3<f64>) -> Result<Plan, PlanError> {
    plan_towards(satellites, &Aim::Point(*target_h_m))
}

/// What the boresights point at, in LVLH: a point (a target at finite range) or a direction
/// (a target at infinite range, such as a star).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Aim {
    /// A point \[m\].
    Point(Vector3<f64>),
    /// A unit direction: every line of sight is parallel to it.
    Direction(Vector3<f64>),
}

impl Aim {
    /// The line of sight from `from_h_m` (not normalised for a point; the unit direction for a
    /// direction).
    pub fn line_of_sight(&self, from_h_m: &Vector3<f64>) -> Vector3<f64> {
        match self {
            Aim::Point(t) => t - from_h_m,
            Aim::Direction(d) => *d,
        }
    }

    /// The point or the direction.
    pub fn vector(&self) -> &Vector3<f64> {
        match self {
            Aim::Point(v) | Aim::Direction(v) => v,
        }
    }
}

/// [`plan`] towards a point or a direction ([`Aim`]). For a direction, `XT` is the direction
/// itself and every `u_i` equals it, so every γ_i is 0.
pub fn plan_towards(satellites: &[SatelliteSpec], aim: &Aim) -> Result<Plan, PlanError> {
    let target_h_m = aim.vector();
    check_inputs(satellites, target_h_m, 3)?;
    let n = satellites.len();

    // Step 1: centroid, scale, coincidence, normal (eq 7–8).
    let x = satellites
        .iter()
        .fold(Vector3::zeros(), |acc, s| acc + s.r_h_m)
        / n as f64;
    let radius_m = satellites
        .iter()
        .map(|s| (s.r_h_m - x).norm())
        .fold(0.0, f64::max);
    if !radius_m.is_finite() {
        return Err(PlanError::Overflow { radius_m });
    }
    let tol = GEOMETRY_TOLERANCE * radius_m;
    check_coincident(satellites, tol, radius_m)?;
    let (s, s_bound) = structure_normal(satellites, &x);
    let s_norm = s.norm();
    if !s_norm.is_finite() || !s_bound.is_finite() {
        return Err(PlanError::Overflow { radius_m });
    }
    if s_norm <= GEOMETRY_TOLERANCE * s_bound {
        return Err(degenerate_normal(satellites, &x, radius_m));
    }

    // Step 2: structure frame (eq 10–13).
    let v_z = s / s_norm;
    let in_plane = |i: usize| {
        let d = satellites[i].r_h_m - x;
        d - v_z * d.dot(&v_z)
    };
    let mut reference_index = REFERENCE_SATELLITE;
    let mut v_y = in_plane(reference_index);
    if v_y.norm() <= tol {
        // The reference satellite sits on the normal through X (non-coplanar N ≥ 4 only):
        // use the satellite farthest from that normal instead.
        reference_index = (0..n)
            .max_by(|&a, &b| {
                in_plane(a)
                    .norm_squared()
                    .total_cmp(&in_plane(b).norm_squared())
            })
            .unwrap_or(0);
        v_y = in_plane(reference_index);
    }
    let v_y = v_y.normalize();
    let v_x = v_y.cross(&v_z);
    let dcm_hv = Matrix3::from_columns(&[v_x, v_y, v_z]);

    // Step 3: rotation of the structure normal onto XT (eq 9, 14, 15).
    let xt = aim.line_of_sight(&x);
    let xt_norm = xt.norm();
    if !xt_norm.is_finite() {
        return Err(PlanError::Overflow { radius_m });
    }
    if matches!(aim, Aim::Point(_)) && xt_norm <= tol {
        return Err(PlanError::TargetAtCentroid {
            distance_m: xt_norm,
            radius_m,
        });
    }
    let u_xt = xt / xt_norm;
    let cross = v_z.cross(&u_xt);
    let (sin_k, cos_k) = (cross.norm(), v_z.dot(&u_xt));
    let (kappa_rad, rotation_axis_h, rot2_h) = if sin_k <= PARALLEL_SINE {
        if cos_k > 0.0 {
            (0.0, v_x, Matrix3::identity())
        } else {
            let pi = std::f64::consts::PI;
            (pi, v_x, axis_angle_matrix(&v_x, pi))
        }
    } else {
        let kappa = sin_k.atan2(cos_k);
        let l = cross / sin_k;
        (kappa, l, axis_angle_matrix(&l, kappa))
    };

    // Steps 4–7 per satellite.
    let plans = target_each(satellites, aim, &x, &rot2_h, &(rot2_h * dcm_hv), tol)?;

    let formation = FormationPlan {
        centroid_h_m: x,
        normal_h: v_z,
        kappa_rad,
        rotation_axis_h,
        dcm_hv,
        rot2_h,
        reference_index,
        radius_m,
    };
    let finite = plans
        .iter()
        .all(|p| p.r_after_h_m.iter().all(|c| c.is_finite()) && p.q_bh_cmd.norm().is_finite());
    if !finite || !formation.centroid_h_m.iter().all(|c| c.is_finite()) {
        return Err(PlanError::Overflow { radius_m });
    }
    Ok(Plan {
        formation,
        satellites: plans,
    })
}

/// Plans a formation of three or more satellites ([`plan`]) or a lone satellite. A lone
/// satellite has no structure plane: its structure frame is its own current body frame, which
/// does not rotate (κ = 0, R2 = I, `P' = P`), and step 5 turns its boresight onto the line of
/// sight by the minimal rotation. Two satellites remain [`PlanError::TooFewSatellites`].
pub fn plan_any(
    satellites: &[SatelliteSpec],
    target_h_m: &Vector3<f64>,
) -> Result<Plan, PlanError> {
    plan_any_towards(satellites, &Aim::Point(*target_h_m))
}

/// [`plan_any`] towards a point or a direction ([`Aim`]).
pub fn plan_any_towards(satellites: &[SatelliteSpec], aim: &Aim) -> Result<Plan, PlanError> {
    if satellites.len() != 1 {
        return plan_towards(satellites, aim);
    }
    check_inputs(satellites, aim.vector(), 1)?;
    // The lone satellite is its own centroid, and the formation has no extent.
    let (x, radius_m) = (satellites[0].r_h_m, 0.0);
    let scale = aim.line_of_sight(&x).norm();
    if !scale.is_finite() {
        return Err(PlanError::Overflow { radius_m: scale });
    }
    let tol = GEOMETRY_TOLERANCE * scale;
    let dcm_hv = satellites[0]
        .q_bh
        .normalized()
        .attitude_matrix()
        .transpose();
    let rot2_h = Matrix3::identity();
    let plans = target_each(satellites, aim, &x, &rot2_h, &dcm_hv, tol)?;
    Ok(Plan {
        formation: FormationPlan {
            centroid_h_m: x,
            normal_h: dcm_hv.column(2).into_owned(),
            kappa_rad: 0.0,
            rotation_axis_h: dcm_hv.column(0).into_owned(),
            dcm_hv,
            rot2_h,
            reference_index: 0,
            radius_m,
        },
        satellites: plans,
    })
}

/// Steps 4–7 for every satellite: rotated position, minimal targeting rotation, commanded
/// attitude and slew, given the centroid `x`, the structure rotation `rot2_h` and the rotated
/// structure frame `structure = R2 R1`.
fn target_each(
    satellites: &[SatelliteSpec],
    aim: &Aim,
    x: &Vector3<f64>,
    rot2_h: &Matrix3<f64>,
    structure: &Matrix3<f64>,
    tol: f64,
) -> Result<Vec<SatellitePlan>, PlanError> {
    let z_after = structure.column(2).into_owned();
    let x_after = structure.column(0).into_owned();
    let mut plans = Vec::with_capacity(satellites.len());
    for sat in satellites {
        let r_after_h_m = x + rot2_h * (sat.r_h_m - x);
        let los = aim.line_of_sight(&r_after_h_m);
        let los_norm = los.norm();
        if matches!(aim, Aim::Point(_)) && los_norm <= tol {
            return Err(PlanError::SatelliteOnTarget {
                name: sat.name.clone(),
                distance_m: los_norm,
            });
        }
        let u = los / los_norm;
        let cross = z_after.cross(&u);
        let (sin_g, cos_g) = (cross.norm(), z_after.dot(&u));
        let (gamma_rad, targeting_axis_h, rot_i) = if sin_g == 0.0 {
            if cos_g > 0.0 {
                (0.0, x_after, Matrix3::identity())
            } else {
                let pi = std::f64::consts::PI;
                (pi, x_after, axis_angle_matrix(&x_after, pi))
            }
        } else {
            let gamma = sin_g.atan2(cos_g);
            let axis = cross / sin_g;
            (gamma, axis, axis_angle_matrix(&axis, gamma))
        };
        let dcm_hb_cmd = rot_i * structure;
        let q_bh_cmd = Quat::from_attitude_matrix(&dcm_hb_cmd.transpose());
        let boresight_h = q_bh_cmd.transform_inverse(&Vector3::z());
        // The input was checked to be unit within rounding; remove that rounding.
        let (slew_rad, slew_axis_b) = slew(&sat.q_bh.normalized(), &q_bh_cmd);
        plans.push(SatellitePlan {
            r_after_h_m,
            gamma_rad,
            targeting_axis_h,
            dcm_hb_cmd,
            q_bh_cmd,
            boresight_h,
            slew_rad,
            slew_axis_b,
        });
    }
    Ok(plans)
}

/// Slew from `q_from` to `q_to` (both LVLH → body): `δq = q_to ⊗ q_from⁻¹`, the short way round.
/// Returns the angle \[rad\] in [0, π] and the unit eigen-axis in body axes (zero for no slew).
pub fn slew(q_from: &Quat, q_to: &Quat) -> (f64, Vector3<f64>) {
    let dq = (*q_to * q_from.conjugate()).with_positive_scalar();
    let v_norm = dq.v.norm();
    let axis = if v_norm > 0.0 {
        dq.v / v_norm
    } else {
        Vector3::zeros()
    };
    (2.0 * v_norm.atan2(dq.s), axis)
}
