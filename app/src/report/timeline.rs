//! A timeline over several targets as summary.json, `plan --json` and report.md show it: each
//! target with its windows, each entry with its structure and, after a run, the formation's
//! pointing inside it and the Δv it cost.
//!
//! **Units.** Seconds from the run's start, arcseconds, m/s. The pointing figures are taken
//! over every satellite's samples inside the entry, `[from_s, to_s)`: the slew and the loop's
//! settling come before `from_s` ([`boresight_core::flight`]). The Δv is the formation's,
//! summed over the satellites, from the end of the entry before (t = 0 for the first) to the
//! end of this one: the retarget and the entry.

use super::collect::EntryStats;
use super::formation::Percentiles;
use boresight_core::scenario::{Scenario, Structure};
use serde::Serialize;

/// How a structure is written in summary.json and report.md (as the mission file writes it).
pub fn structure_name(s: Structure) -> String {
    match s {
        Structure::Track => "Track".to_string(),
        Structure::FixedAt { t_s } => format!("FixedAt({t_s})"),
        Structure::Attitude => "Attitude".to_string(),
    }
}

/// One target of a timeline's run and its windows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetWindowsJson {
    /// The target's name.
    pub name: String,
    /// `"lvlh"`, `"ground"` or `"celestial"`.
    pub kind: &'static str,
    /// Its weight in an `Auto` timeline.
    pub priority: f64,
    /// When it can be pointed at, `[start_s, end_s]` each.
    pub windows: Vec<[f64; 2]>,
}

/// One entry of the timeline.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimelineEntryJson {
    /// The target's name.
    pub target: String,
    /// Start \[s\].
    pub from_s: f64,
    /// End \[s\].
    pub to_s: f64,
    /// `Track`, `FixedAt(t)` or `Attitude`.
    pub structure: String,
    /// The slew into it, `[start_s, end_s]` (`null` for the first entry).
    pub slew_s: Option<[f64; 2]>,
    /// The formation's p50, p95 and maximum pointing error inside it \[arcsec\] (after a run;
    /// `null` without a sample in it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pointing_arcsec: Option<Percentiles>,
    /// The formation's Δv from the end of the entry before to its end [m/s] (after a run).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delta_v_m_s: Option<f64>,
}

/// The timeline of `scenario` (`None` without one): its targets with their windows and its
/// entries, with `stats` (one per entry, in order) after a run.
pub fn of(
    scenario: &Scenario,
    stats: Option<&[EntryStats]>,
) -> Option<(Vec<TargetWindowsJson>, Vec<TimelineEntryJson>)> {
    let campaign = scenario.campaign()?;
    let names = scenario.mission().targets();
    let targets = names
        .iter()
        .zip(scenario.targets())
        .zip(&campaign.windows)
        .map(|((t, motion), windows)| TargetWindowsJson {
            name: t.name.clone(),
            kind: motion.kind().name(),
            priority: t.priority(),
            windows: windows.iter().map(|&(a, b)| [a, b]).collect(),
        })
        .collect();
    let entries = campaign
        .timeline
        .entries()
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let s = stats.and_then(|s| s.get(k));
            TimelineEntryJson {
                target: names[e.target].name.clone(),
                from_s: e.from_s,
                to_s: e.to_s,
                structure: structure_name(e.structure),
                slew_s: (k > 0).then(|| {
                    let (a, b) = campaign.timeline.slew(k);
                    [a, b]
                }),
                pointing_arcsec: s
                    .and_then(|s| s.pointing_arcsec)
                    .map(|[p50, p95, max]| Percentiles { p50, p95, max }),
                delta_v_m_s: s.map(|s| s.delta_v_m_s),
            }
        })
        .collect();
    Some((targets, entries))
}
