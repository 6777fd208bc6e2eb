//! `boresight plan` output: the JSON object other tools read, and the table people read.
//!
//! Units: positions in metres and directions as unit vectors, all in LVLH; angles in degrees;
//! quaternions Shuster scalar-last `[q1, q2, q3, q4]`, LVLH → body, `q4 ≥ 0`. JSON numbers are
//! written at full round-trip precision.

use crate::budget_report::{BudgetJson, FormationBudgetJson};
use crate::mission::Mission;
use crate::report::timeline::{TargetWindowsJson, TimelineEntryJson};
use boresight_core::budget::FormationBudget;
use boresight_core::planner::{Aim, Plan};
use boresight_core::target::Pass;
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
    /// The instant planned for, seconds after the epoch \[s\].
    pub t_s: f64,
    /// Target position at `t_s` \[m\]; null for a star.
    pub target_m: Option<[f64; 3]>,
    /// A star's unit direction at `t_s` (only for a star).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_direction: Option<[f64; 3]>,
    /// Name of the satellite that set the structure's y axis.
    pub reference_satellite: String,
    /// Largest distance of a satellite from the centroid \[m\].
    pub formation_radius_m: f64,
    /// One entry per satellite, in file order.
    pub satellites: Vec<SatelliteJson>,
    /// The passes over a ground target during `sim.duration_s` (only for a ground target).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub passes: Option<Vec<PassJson>>,
    /// The pointing budget's worst over the formation; null without sensors.
    pub budget_formation: Option<FormationBudgetJson>,
    /// With a timeline over several targets: every target and its windows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub targets: Option<Vec<TargetWindowsJson>>,
    /// With a timeline: its entries as planned, with the slew into each.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timeline: Option<Vec<TimelineEntryJson>>,
}

/// One pass over a ground target, seen from the chief (in `plan --json` and summary.json).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct PassJson {
    /// Acquisition of signal \[s\] (0 when the run starts inside the pass).
    pub aos_s: f64,
    /// Loss of signal \[s\] (the run's end when it ends inside the pass).
    pub los_s: f64,
    /// Highest elevation \[deg\].
    pub max_elevation_deg: f64,
    /// Shortest range from the site to the chief \[m\].
    pub min_range_m: f64,
}

impl PassJson {
    /// The JSON entries of `passes`.
    pub fn all(passes: &[Pass]) -> Vec<PassJson> {
        passes
            .iter()
            .map(|p| PassJson {
                aos_s: p.aos_s,
                los_s: p.los_s,
                max_elevation_deg: p.max_elevation_rad.to_degrees(),
                min_range_m: p.min_range_m,
            })
            .collect()
    }
}

/// Where the plan is taken: the instant, the target there, and the run's passes (a ground
/// target only).
pub struct PlanInstant<'a> {
    /// Seconds after the epoch \[s\].
    pub t_s: f64,
    /// The target at `t_s` (a timeline's active one).
    pub aim: Aim,
    /// Its name.
    pub target_name: String,
    /// The passes over `sim.duration_s`, for a ground target.
    pub passes: Option<&'a [Pass]>,
    /// The timeline's targets with their windows and its entries, when there is one
    /// ([`crate::report::timeline::of`]).
    pub timeline: Option<(Vec<TargetWindowsJson>, Vec<TimelineEntryJson>)>,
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
    /// Distance from the rotated position to the target \[m\]; null for a star.
    pub range_to_target_m: Option<f64>,
    /// The pointing budget predicted for the run ([`crate::budget_report`]); null without
    /// sensors.
    pub budget: Option<BudgetJson>,
}

/// Builds the JSON report of a plan taken at `at`, with the run's pointing `budget` (every
/// satellite's, or `None` without sensors).
pub fn to_json(
    mission: &Mission,
    plan: &Plan,
    at: &PlanInstant,
    budget: Option<&FormationBudget>,
) -> PlanJson {
    let timeline = at.timeline.clone();
    let f = &plan.formation;
    let (target_m, target_direction) = match at.aim {
        Aim::Point(p) => (Some(p.into()), None),
        Aim::Direction(d) => (None, Some(d.into())),
    };
    PlanJson {
        mission: mission.name.clone(),
        quaternion_convention: QUATERNION_CONVENTION,
        centroid_m: f.centroid_h_m.into(),
        normal: f.normal_h.into(),
        kappa_deg: f.kappa_rad.to_degrees(),
        rotation_axis: f.rotation_axis_h.into(),
        t_s: at.t_s,
        target_m,
        target_direction,
        reference_satellite: mission.satellites[f.reference_index].name.clone(),
        formation_radius_m: f.radius_m,
        satellites: mission
            .satellites
            .iter()
            .zip(&plan.satellites)
            .enumerate()
            .map(|(i, (m, s))| SatelliteJson {
                name: m.name.clone(),
                position_m: m.position_m,
                position_after_m: s.r_after_h_m.into(),
                gamma_deg: s.gamma_rad.to_degrees(),
                q_cmd: s.q_bh_cmd.to_array(),
                boresight_lvlh: s.boresight_h.into(),
                slew_deg: s.slew_rad.to_degrees(),
                slew_axis_body: s.slew_axis_b.into(),
                attitude_q: m.attitude_q,
                range_to_target_m: match at.aim {
                    Aim::Point(p) => Some((p - s.r_after_h_m).norm()),
                    Aim::Direction(_) => None,
                },
                budget: budget.map(|b| BudgetJson::of(&b.satellites[i])),
            })
            .collect(),
        passes: at.passes.map(PassJson::all),
        budget_formation: budget.map(FormationBudgetJson::of),
        targets: timeline.as_ref().map(|t| t.0.clone()),
        timeline: timeline.map(|t| t.1),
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
pub fn to_table(
    mission: &Mission,
    source: &str,
    plan: &Plan,
    at: &PlanInstant,
    budget: Option<&FormationBudget>,
) -> String {
    let j = to_json(mission, plan, at, budget);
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
    let name = match &at.timeline {
        // The active entry's target at the instant planned for.
        Some(_) => &at.target_name,
        None => &mission.target().name,
    };
    let when = if at.t_s == 0.0 {
        String::new()
    } else {
        format!(", at t = {} s", at.t_s)
    };
    let _ = match at.aim {
        Aim::Point(p) => writeln!(
            out,
            "  target T        {} m, {:.3} m from X   (\"{name}\"{when})",
            vec_fmt(p.as_slice(), 10, 3),
            (p - plan.formation.centroid_h_m).norm(),
        ),
        Aim::Direction(d) => writeln!(
            out,
            "  target T        direction {}, at infinite range   (\"{name}\"{when})",
            vec_fmt(d.as_slice(), 10, 6),
        ),
    };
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
    if j.satellites.iter().any(|s| s.budget.is_some()) {
        let _ = writeln!(out);
        let _ = writeln!(
            out,
            "Pointing budget, predicted (ECSS 95 % across the boresight; knowledge RMS per body axis)"
        );
        let _ = writeln!(
            out,
            "{:<name_w$}  {:<26}  {:>9}  {:>9}  {:>9}  {:>12}",
            "satellite", "knowledge RMS x, y, z [″]", "AKE [″]", "APE [″]", "RPE [″]", "miss [m]"
        );
        let dash = |v: Option<f64>, prec: usize| v.map_or("–".to_string(), |v| num(v, 0, prec));
        for s in &j.satellites {
            let Some(b) = &s.budget else { continue };
            let _ = writeln!(
                out,
                "{:<name_w$}  {:<26}  {:>9}  {:>9}  {:>9}  {:>12}",
                s.name,
                vec_fmt(&b.knowledge_rms_arcsec, 7, 3),
                dash(b.ake95_arcsec, 3),
                dash(b.ape95_arcsec, 3),
                dash(b.rpe95_arcsec, 3),
                dash(b.miss_at_target_m95, 4)
            );
        }
        for s in &j.satellites {
            if let Some(w) = s
                .budget
                .as_ref()
                .and_then(|b| crate::budget_report::gate_warning(b.readings_beyond_gate))
            {
                let _ = writeln!(out, "  ⚠ {}: {w}", s.name);
            }
        }
        if j.budget_formation
            .as_ref()
            .is_some_and(|b| b.target_never_visible)
        {
            let _ = writeln!(
                out,
                "  the target is never above its elevation mask in the run: the budget has no pointing figures (–)"
            );
        }
    }
    if let (Some(targets), Some(entries)) = (&j.targets, &j.timeline) {
        let _ = writeln!(out);
        let _ = writeln!(out, "Targets (windows over {} s)", mission.sim.duration_s);
        for t in targets {
            let total: f64 = t.windows.iter().map(|[a, b]| b - a).sum();
            let _ = writeln!(
                out,
                "  {:<16} {:<9} priority {:<6} {:>3} windows, {total:.1} s",
                format!("\"{}\"", t.name),
                t.kind,
                t.priority,
                t.windows.len()
            );
        }
        let _ = writeln!(out);
        let _ = writeln!(out, "Timeline ({} entries)", entries.len());
        for (k, e) in entries.iter().enumerate() {
            let slew = e
                .slew_s
                .map_or(String::new(), |[a, b]| format!("   slew {a:.1} – {b:.1} s"));
            let _ = writeln!(
                out,
                "  {k:>3}  {:<16} {:>10.1} – {:<10.1} s  {}{slew}",
                format!("\"{}\"", e.target),
                e.from_s,
                e.to_s,
                e.structure
            );
        }
    }
    if let Some(passes) = &j.passes {
        let _ = writeln!(out);
        let _ = writeln!(
            out,
            "Passes over \"{name}\" in {} s (elevation ≥ {}°, seen from the chief)",
            mission.sim.duration_s,
            mission.target().mask_deg()
        );
        if passes.is_empty() {
            let _ = writeln!(out, "  none");
        }
        for p in passes {
            let _ = writeln!(
                out,
                "  AOS {:>10.3} s   LOS {:>10.3} s   max elevation {:>6.2}°   min range {:>10.0} m",
                p.aos_s, p.los_s, p.max_elevation_deg, p.min_range_m
            );
        }
    }
    // No line ends in padding.
    out.lines()
        .map(|l| l.trim_end().to_string() + "\n")
        .collect()
}
