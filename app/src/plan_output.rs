//! `boresight plan` output: the JSON object other tools read, and the table people read.
//!
//! Units: positions in metres and directions as unit vectors, all in LVLH; angles in degrees;
//! quaternions Shuster scalar-last `[q1, q2, q3, q4]`, LVLH → body, `q4 ≥ 0`. JSON numbers are
//! written at full round-trip precision.

use crate::mission::Mission;
use boresight_core::planner::Plan;
use serde::Serialize;
use std::fmt::Write as _;

/// The convention string written into every JSON report.
pub const QUATERNION_CONVENTION: &str = "Shuster/JPL scalar-last [q1,q2,q3,q4], q4 >= 0; A(q) maps LVLH components to body components; boresight is body +z";

/// The `--json` object. Field names are an interface: keep them.
#[derive(Serialize)]
pub struct PlanJson {
    /// Mission name.
    pub mission: String,
    /// See [`QUATERNION_CONVENTION`].
    pub quaternion_convention: &'static str,
    /// Formation centroid X \[m\].
    pub centroid_m: [f64; 3],
    /// Unit structure normal S/|S|.
    pub normal: [f64; 3],
    /// Structure rotation κ \[deg\].
    pub kappa_deg: f64,
    /// Unit rotation axis l.
    pub rotation_axis: [f64; 3],
    /// Target position \[m\].
    pub target_m: [f64; 3],
    /// Name of the satellite that set the structure's y axis.
    pub reference_satellite: String,
    /// Largest distance of a satellite from the centroid \[m\].
    pub formation_radius_m: f64,
    /// One entry per satellite, in file order.
    pub satellites: Vec<SatelliteJson>,
}

/// One satellite of [`PlanJson`].
#[derive(Serialize)]
pub struct SatelliteJson {
    /// Satellite name.
    pub name: String,
    /// Position before the structure rotation \[m\].
    pub position_m: [f64; 3],
    /// Position after the structure rotation \[m\].
    pub position_after_m: [f64; 3],
    /// Targeting angle γ \[deg\].
    pub gamma_deg: f64,
    /// Commanded attitude q_d, LVLH → body.
    pub q_cmd: [f64; 4],
    /// Commanded boresight (body +z) in LVLH, unit.
    pub boresight_lvlh: [f64; 3],
    /// Slew from the current attitude to q_cmd \[deg\].
    pub slew_deg: f64,
    /// Unit slew eigen-axis in body axes; zero when no slew is needed.
    pub slew_axis_body: [f64; 3],
    /// Current attitude the slew starts from, LVLH → body.
    pub attitude_q: [f64; 4],
    /// Distance from the rotated position to the target \[m\].
    pub range_to_target_m: f64,
}

/// Builds the JSON report of a plan.
pub fn to_json(mission: &Mission, plan: &Plan) -> PlanJson {
    let f = &plan.formation;
    let target = mission.target_h_m();
    PlanJson {
        mission: mission.name.clone(),
        quaternion_convention: QUATERNION_CONVENTION,
        centroid_m: f.centroid_h_m.into(),
        normal: f.normal_h.into(),
        kappa_deg: f.kappa_rad.to_degrees(),
        rotation_axis: f.rotation_axis_h.into(),
        target_m: target.into(),
        reference_satellite: mission.satellites[f.reference_index].name.clone(),
        formation_radius_m: f.radius_m,
        satellites: mission
            .satellites
            .iter()
            .zip(&plan.satellites)
            .map(|(m, s)| SatelliteJson {
                name: m.name.clone(),
                position_m: m.position_m,
                position_after_m: s.r_after_h_m.into(),
                gamma_deg: s.gamma_rad.to_degrees(),
                q_cmd: s.q_bh_cmd.to_array(),
                boresight_lvlh: s.boresight_h.into(),
                slew_deg: s.slew_rad.to_degrees(),
                slew_axis_body: s.slew_axis_b.into(),
                attitude_q: m.attitude_q,
                range_to_target_m: (target - s.r_after_h_m).norm(),
            })
            .collect(),
    }
}

/// A fixed-point number that does not show a sign on a value that rounds to zero.
pub(crate) fn num(x: f64, width: usize, prec: usize) -> String {
    let text = format!("{x:.prec$}");
    let text = match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    };
    format!("{text:>width$}")
}

fn vec_fmt(v: &[f64], width: usize, prec: usize) -> String {
    let parts: Vec<String> = v.iter().map(|c| num(*c, width, prec)).collect();
    format!("({})", parts.join(", "))
}

/// The human-readable table of a plan.
pub fn to_table(mission: &Mission, source: &str, plan: &Plan) -> String {
    let j = to_json(mission, plan);
    let mut out = String::new();
    let name_w = j
        .satellites
        .iter()
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0)
        .max("satellite".len());
    // Writing to a String cannot fail.
    let _ = writeln!(out, "{}", j.mission);
    let _ = writeln!(
        out,
        "  {source} · {} satellites · orbit radius {} m",
        j.satellites.len(),
        mission.orbit.radius_m
    );
    let _ = writeln!(
        out,
        "  quaternions: Shuster scalar-last (q1, q2, q3, q4), LVLH → body, q4 ≥ 0; boresight = body +z"
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "Formation (LVLH: +x = y × z, +y radial out, +z orbit normal)"
    );
    let _ = writeln!(out, "  centroid X      {} m", vec_fmt(&j.centroid_m, 10, 3));
    let _ = writeln!(out, "  normal S/|S|    {}", vec_fmt(&j.normal, 10, 6));
    let _ = writeln!(
        out,
        "  target T        {} m, {:.3} m from X   (\"{}\")",
        vec_fmt(&j.target_m, 10, 3),
        (mission.target_h_m() - plan.formation.centroid_h_m).norm(),
        mission.target.name
    );
    let _ = writeln!(
        out,
        "  rotation κ      {:.7}° about l = {}   (structure y axis from \"{}\")",
        j.kappa_deg,
        vec_fmt(&j.rotation_axis, 9, 6),
        j.reference_satellite
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{:<name_w$}  {:<38}  {:<38}  {:>11}",
        "satellite", "position [m]", "rotated position [m]", "γ [deg]"
    );
    for s in &j.satellites {
        let _ = writeln!(
            out,
            "{:<name_w$}  {:<38}  {:<38}  {:>11.7}",
            s.name,
            vec_fmt(&s.position_m, 10, 3),
            vec_fmt(&s.position_after_m, 10, 3),
            s.gamma_deg
        );
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{:<name_w$}  {:<54}  {:>10}  {:<30}",
        "satellite", "q_cmd (q1, q2, q3, q4)", "slew [deg]", "slew eigen-axis (body)"
    );
    for s in &j.satellites {
        let axis = if s.slew_axis_body == [0.0; 3] {
            "none (already there)".to_string()
        } else {
            vec_fmt(&s.slew_axis_body, 9, 6)
        };
        let _ = writeln!(
            out,
            "{:<name_w$}  {:<54}  {:>10.4}  {}",
            s.name,
            vec_fmt(&s.q_cmd, 12, 9),
            s.slew_deg,
            axis
        );
    }
    // No line ends in padding.
    out.lines()
        .map(|l| l.trim_end().to_string() + "\n")
        .collect()
}
