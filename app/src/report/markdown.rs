//! `DIR/report.md`: the batch run as a review document.
//!
//! Sections: the mission (file, orbit, target, timing, control, aim, wheels, pulsed thrusters,
//! perturbations, sensing), the plan (each satellite's start and planned position, γ, slew and
//! commanded quaternion LVLH → body, scalar last, `q4 ≥ 0`), the results (final pointing and
//! position errors, settle time, Δv and station-keeping Δv per orbit, propellant and when it ran
//! out, saturation, the largest wheel momentum, allocator figures, each thruster's pulses with
//! `thrusters_pulse`, and the estimator's figures with sensors), the Monte Carlo statistics
//! with `--monte-carlo`, the warnings (a satellite whose propellant ran out among them), the
//! plots (each linked and embedded) and the data files. A run cut short by Ctrl-C is marked
//! INCOMPLETE at the top.
//!
//! **Units.** As each heading or column says: metres, seconds, arcseconds, degrees, m/s, kg,
//! N·m·s, deg/h (conversions from `boresight_core::units`); numbers are short (six significant
//! digits) except quaternions (nine decimals) and the Monte Carlo seeds, run counts and window
//! start, quoted as summary.json has them; a figure the run does not have is —.
//!
//! **Quoted text.** Everything taken from the mission (its name, satellite names, the warnings
//! and the figure captions that name satellites) goes through [`escape`], so a name cannot
//! add markup, links, images or raw HTML; the mission file's path is a code span. Ordinary
//! names (letters, digits, spaces, `-`, `.`, `,`, `:`, parentheses) come out unchanged.
//!
//! **Limits.** The text holds no wall-clock time, so two runs of the same mission and seed
//! give the same file byte for byte. Data file names are quoted as written: they are already
//! reduced to ASCII letters, digits, `-`, `_` and `.` ([`super::timeseries::file_stem`]).

use super::summary::{MonteCarloSummary, json_text};
use super::timeline::{TargetWindowsJson, TimelineEntryJson};
use crate::budget_report::{self, SatelliteCheck};
use crate::plots::{Figure, short_number as sci};
use boresight_core::allocation::AttitudeActuator;
use boresight_core::chief::ControlModel;
use boresight_core::scenario::{AimFrom, Mission, Scenario, Structure};
use boresight_core::sim::SatelliteSummary;
use boresight_core::target::TargetKind;
use boresight_core::units::{ARCSEC_PER_RAD, DEG_H_PER_RAD_S};
use std::fmt::Write as _;

/// What report.md describes.
pub struct ReportInput<'a> {
    /// The mission file as given, or the built-in mission's label.
    pub mission_file: &'a str,
    /// The scenario run.
    pub scenario: &'a Scenario,
    /// Every satellite's end-of-run figures, in mission order.
    pub summaries: &'a [SatelliteSummary],
    /// The satellites (indices in the mission, ascending) the plan and results tables list:
    /// every one of a small formation, those with their own figures of a large one (the
    /// satellites the multi-satellite figures draw).
    pub shown: &'a [usize],
    /// Why the files are incomplete (Ctrl-C), in one sentence; `None` for a whole run.
    pub interruption: Option<&'a str>,
    /// Simulated time reached \[s\].
    pub simulated_s: f64,
    /// The figures written, in order.
    pub figures: &'a [Figure],
    /// The data files written beside it (CSV and JSON).
    pub data_files: &'a [String],
    /// summary.json's `monte_carlo` object, with `--monte-carlo`.
    pub monte_carlo: Option<&'a MonteCarloSummary>,
    /// Every satellite's pointing error p50, p95 and maximum inside passes after the manoeuvre
    /// \[arcsec\] (`None` without such a sample); empty without passes.
    pub in_pass: &'a [Option<[f64; 3]>],
    /// The same per pass: by satellite in the mission, then by pass.
    pub by_pass: &'a [Vec<Option<[f64; 3]>>],
    /// summary.json's `budget_check`: the pointing budget against what was achieved.
    pub budget_check: Option<&'a [SatelliteCheck]>,
    /// summary.json's `targets` and `timeline`, with a timeline over several targets.
    pub timeline: Option<(&'a [TargetWindowsJson], &'a [TimelineEntryJson])>,
}

/// The timeline's table: each entry, its slew, the formation's pointing inside it and its Δv;
/// then each target's windows.
fn timeline_section(md: &mut String, targets: &[TargetWindowsJson], entries: &[TimelineEntryJson]) {
    let _ = writeln!(
        md,
        "\n### Timeline\n\nEach entry points the formation at one target; the slew into it (and the attitude loop's settling after the slew) comes before its start. Pointing is over every satellite's samples inside the entry; Δv is the formation's (summed over the satellites) from the end of the entry before to the end of this one.\n\n| # | target | from [s] | to [s] | structure | slew [s] | pointing p50 / p95 / max [arcsec] | Δv [m/s] |\n|---:|---|---:|---:|---|---|---:|---:|"
    );
    for (k, e) in entries.iter().enumerate() {
        let slew = e
            .slew_s
            .map_or("—".to_string(), |[a, b]| format!("{a:.1} – {b:.1}"));
        let pointing = e.pointing_arcsec.map_or("—".to_string(), |p| {
            format!("{} / {} / {}", sci(p.p50), sci(p.p95), sci(p.max))
        });
        let _ = writeln!(
            md,
            "| {k} | {} | {:.1} | {:.1} | {} | {slew} | {pointing} | {} |",
            escape(&e.target),
            e.from_s,
            e.to_s,
            e.structure,
            e.delta_v_m_s.map_or("—".to_string(), sci)
        );
    }
    let _ = writeln!(
        md,
        "\n| target | kind | priority | windows | in windows [s] |\n|---|---|---:|---:|---:|"
    );
    for t in targets {
        let total: f64 = t.windows.iter().map(|[a, b]| b - a).sum();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {total:.1} |",
            escape(&t.name),
            t.kind,
            t.priority,
            t.windows.len()
        );
    }
}

/// The pointing budget predicted before the run against the run (and the ensemble), one table
/// per satellite, flagged rows marked, and a word where the filter's own σ is optimistic.
fn budget_section(md: &mut String, checks: &[SatelliteCheck]) {
    let _ = writeln!(
        md,
        "\n### Pointing budget: predicted against achieved\n\nPredicted by linear covariance analysis before the run (`plan --json` gives the same figures); achieved over the same windows. Knowledge RMS per body axis over the estimation window, the 95 % indices across the boresight over the pointing window. A row more than {} % off the achieved figure (the ensemble's when there is one) is flagged ⚠. One run's figures scatter by tens of percent from run to run; `--monte-carlo` gives the ensemble's.",
        budget_report::TOLERANCE * 100.0
    );
    let cell = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.4}"));
    for c in checks {
        let _ = writeln!(
            md,
            "\n**{}**\n\n| index | unit | predicted | run | ensemble | difference | |\n|---|---|---|---|---|---|---|",
            escape(&c.satellite)
        );
        for row in &c.rows {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {} | {} | {} |",
                row.index,
                row.unit,
                cell(Some(row.predicted)),
                cell(row.run),
                cell(row.ensemble),
                row.relative_difference
                    .map_or("–".to_string(), |d| format!("{:+.1} %", d * 100.0)),
                if row.flagged { "⚠" } else { "" }
            );
        }
        if let Some(w) = budget_report::gate_warning(c.readings_beyond_gate) {
            let _ = writeln!(md, "\n⚠ For {}, {w}.", escape(&c.satellite));
        }
        if c.filter_optimistic {
            let _ = writeln!(
                md,
                "\nThe filter's own σ is optimistic here: its mean 1σ is more than {} % below the error it achieves on some axis. The truth has faults (misalignments, scale factors) the filter does not model; the budget above accounts for them.",
                budget_report::TOLERANCE * 100.0
            );
        }
    }
}

/// A quaternion component to 9 decimals, with rounding noise at zero shown as 0.
fn q9(v: f64) -> String {
    if v.abs() < 5e-10 {
        format!("{:.9}", 0.0)
    } else {
        format!("{v:.9}")
    }
}

/// The passes over a ground target and the satellites' pointing inside them.
fn passes_section(md: &mut String, r: &ReportInput, listed: &[usize]) {
    let sc = r.scenario;
    let spec = sc.mission();
    let _ = writeln!(
        md,
        "\n### Passes over {} (elevation ≥ {}°, seen from the chief)\n",
        escape(&spec.target().name),
        spec.target().mask_deg()
    );
    if sc.passes().is_empty() {
        let _ = writeln!(md, "No pass in the run.");
    } else {
        let _ = writeln!(
            md,
            "| AOS [s] | LOS [s] | duration [s] | max elevation [°] | min range [km] | pointing p95 [arcsec] |\n|---:|---:|---:|---:|---:|---|"
        );
        for (k, p) in sc.passes().iter().enumerate() {
            let pointing: Vec<String> = listed
                .iter()
                .filter_map(|&i| {
                    let p95 = r.by_pass.get(i)?.get(k).copied().flatten()?[1];
                    Some(format!("{} {}", escape(&r.summaries[i].name), sci(p95)))
                })
                .collect();
            let _ = writeln!(
                md,
                "| {:.3} | {:.3} | {:.1} | {:.2} | {:.3} | {} |",
                p.aos_s,
                p.los_s,
                p.los_s - p.aos_s,
                p.max_elevation_rad.to_degrees(),
                p.min_range_m / 1e3,
                if pointing.is_empty() {
                    "—".to_string()
                } else {
                    pointing.join(" · ")
                }
            );
        }
        let _ = writeln!(
            md,
            "\n| satellite | pointing in passes p50 / p95 / max [arcsec] | Δv [m/s] |\n|---|---:|---:|"
        );
        for &i in listed {
            let stats = r.in_pass.get(i).copied().flatten().map_or_else(
                || "no sample".to_string(),
                |[a, b, c]| format!("{} / {} / {}", sci(a), sci(b), sci(c)),
            );
            let _ = writeln!(
                md,
                "| {} | {stats} | {} |",
                escape(&r.summaries[i].name),
                sci(r.summaries[i].delta_v_m_s)
            );
        }
    }
    let _ = writeln!(
        md,
        "\nThe pointing statistics in passes count the samples inside a pass from the end of the manoeuvre (t ≥ {} s). Outside passes the formation keeps pointing at the site, through the Earth.",
        spec.maneuver_s
    );
}

/// The mission table's target row: the point in LVLH, the site or the star.
fn target_row(sc: &Scenario) -> (&'static str, String) {
    let all = sc.mission().targets();
    if sc.campaign().is_some() {
        let names: Vec<String> = all
            .iter()
            .zip(sc.targets())
            .map(|(t, m)| {
                format!(
                    "\"{}\" ({}, priority {})",
                    t.name,
                    m.kind().name(),
                    t.priority()
                )
            })
            .collect();
        return (
            "targets",
            format!(
                "{}; a {} timeline (below)",
                names.join(", "),
                match sc.mission().timeline {
                    Some(boresight_core::scenario::Timeline::Manual(_)) => "Manual",
                    _ => "Auto",
                }
            ),
        );
    }
    let t = &sc.mission().target();
    if let Some(g) = &t.ground {
        let passes = sc.passes().len();
        return (
            "target (ground site)",
            format!(
                "\"{}\": latitude {}°, longitude {}°, altitude {} m (WGS-84); elevation mask {}°; {passes} pass{} in the run",
                t.name,
                g.latitude_deg,
                g.longitude_deg,
                g.altitude_m,
                t.mask_deg(),
                if passes == 1 { "" } else { "es" },
            ),
        );
    }
    if let Some(c) = &t.celestial {
        return (
            "target (celestial)",
            format!(
                "\"{}\": right ascension {}°, declination {}° (GCRS direction, infinite range)",
                t.name, c.ra_deg, c.dec_deg
            ),
        );
    }
    (
        "target (LVLH)",
        format!("{} m", vec3(sc.target().aim(0.0).vector())),
    )
}

/// The mission table's perturbations row: what acts beyond the point-mass Earth.
fn perturbations_row(spec: &Mission) -> String {
    let p = &spec.perturbations;
    let mut on = Vec::new();
    if p.j2 {
        on.push("J2".to_string());
    }
    if let Some(d) = &p.drag {
        on.push(format!(
            "drag (exponential atmosphere, ρ₀ = {} kg/m³ at {} km, H = {} km)",
            sci(d.density_kg_m3),
            sci(d.reference_altitude_m / 1e3),
            sci(d.scale_height_m / 1e3)
        ));
    }
    if p.gravity_gradient {
        on.push("gravity-gradient torque".to_string());
    }
    if p.aero_torque {
        on.push("aerodynamic torque (drag at each satellite's centre of pressure)".to_string());
    }
    if let Some(m) = &p.magnetic {
        on.push(format!(
            "magnetic torque (residual dipole {} A·m² in IGRF's tilted dipole)",
            vec3(&nalgebra::Vector3::from(m.dipole_am2))
        ));
    }
    if on.is_empty() {
        "none (point-mass Earth)".to_string()
    } else {
        on.join(", ")
    }
}

/// An optional figure, or — without one.
fn or_dash(v: Option<f64>) -> String {
    v.map_or("—".to_string(), sci)
}

/// Each listed satellite's pulses and on-time, in all and per thruster that fired
/// (`thrusters_pulse`).
fn unload_section(md: &mut String, r: &ReportInput, listed: &[usize], limit_nms: f64) {
    let _ = writeln!(
        md,
        "\n### Momentum unloading\n\nA dump asks the thrusters for a torque that empties the wheels while the wheels go on delivering the attitude law's torque; its propellant and Δv are what the dump periods cost beyond the same periods' allocation without the dump (the propellant is part of the total above).\n"
    );
    let _ = writeln!(
        md,
        "| satellite | max wheel momentum / limit [N·m·s] | dumps | unloading propellant [kg] | unloading Δv [m/s] |\n|---|---:|---:|---:|---:|"
    );
    for s in listed.iter().map(|&i| &r.summaries[i]) {
        let u = s.unload.unwrap_or_default();
        let _ = writeln!(
            md,
            "| {} | {} / {} | {} | {} | {} |",
            escape(&s.name),
            sci(s.max_wheel_momentum_nms),
            limit_nms,
            u.episodes,
            sci(u.propellant_kg),
            sci(u.delta_v_m_s)
        );
    }
}

fn pulses_section(md: &mut String, r: &ReportInput, listed: &[usize], min_on_s: f64) {
    let _ = writeln!(
        md,
        "\n### Thruster pulses (minimum on-time {min_on_s} s)\n\nPulses are control periods in which a thruster fired; the thrusters not listed never fired (layout order, from 0).\n"
    );
    let _ = writeln!(
        md,
        "| satellite | pulses | on-time [s] | per thruster: pulses (on-time) |\n|---|---:|---:|---|"
    );
    for s in listed.iter().map(|&i| &r.summaries[i]) {
        let fired: Vec<String> = s
            .pulses
            .iter()
            .enumerate()
            .filter(|(_, p)| p.pulses > 0)
            .map(|(j, p)| format!("#{j}: {} ({} s)", p.pulses, sci(p.on_time_s)))
            .collect();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |",
            escape(&s.name),
            s.pulses.iter().map(|p| p.pulses).sum::<u64>(),
            sci(s.pulses.iter().map(|p| p.on_time_s).sum::<f64>()),
            if fired.is_empty() {
                "none fired".to_string()
            } else {
                fired.join(", ")
            }
        );
    }
}

fn vec3(v: &nalgebra::Vector3<f64>) -> String {
    format!("({}, {}, {})", sci(v.x), sci(v.y), sci(v.z))
}

/// A Markdown link target for a file name in the same directory (spaces and parentheses
/// escaped).
pub fn link(file: &str) -> String {
    file.replace('%', "%25")
        .replace(' ', "%20")
        .replace('(', "%28")
        .replace(')', "%29")
}

/// Escapes generated text for a table cell.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

/// Escapes text quoted from the mission for Markdown, in a paragraph, heading, list item, table
/// cell or link text: `&`, `<` and `>` become entities (no raw HTML, no character reference),
/// the other punctuation Markdown acts on (`\\`, `` ` ``, `*`, `_` other than inside a word,
/// `[`, `]`, `!`, `#`, `|`, `~`, `{`, `}`, `$`, `^`) gets a backslash, a line break becomes a space, and a leading `-`,
/// `+`, `=` or list number's `.` / `)` is escaped so the text cannot start a list or heading.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let chars: Vec<char> = text.chars().collect();
    let digits = chars.iter().take_while(|c| c.is_ascii_digit()).count();
    let alnum = |i: Option<usize>| {
        i.and_then(|i| chars.get(i))
            .is_some_and(|c| c.is_alphanumeric())
    };
    for (i, &ch) in chars.iter().enumerate() {
        match ch {
            // Inside a word (`maneuver_s`) an underscore cannot start or end emphasis.
            '_' if alnum(i.checked_sub(1)) && alnum(Some(i + 1)) => out.push(ch),
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '\n' | '\r' => out.push(' '),
            '\\' | '`' | '*' | '_' | '[' | ']' | '!' | '#' | '|' | '~' | '{' | '}' | '$' | '^' => {
                out.push('\\');
                out.push(ch);
            }
            '-' | '+' | '=' if i == 0 => {
                out.push('\\');
                out.push(ch);
            }
            '.' | ')' if i == digits && digits > 0 => {
                out.push('\\');
                out.push(ch);
            }
            c => out.push(c),
        }
    }
    out
}

/// `text` as an inline code span: fenced by one more backtick than its longest run of
/// backticks, padded with spaces when it starts or ends with one; a line break becomes a space.
fn code_span(text: &str) -> String {
    let text = text.replace(['\n', '\r'], " ");
    let mut longest = 0;
    let mut run = 0;
    for ch in text.chars() {
        run = if ch == '`' { run + 1 } else { 0 };
        longest = longest.max(run);
    }
    let fence = "`".repeat(longest + 1);
    let pad = if text.starts_with('`') || text.ends_with('`') {
        " "
    } else {
        ""
    };
    format!("{fence}{pad}{text}{pad}{fence}")
}

/// The report text.
pub fn markdown(r: &ReportInput) -> String {
    let sc = r.scenario;
    let spec = sc.mission();
    let plan = sc.plan();
    let mut md = String::new();
    let _ = writeln!(md, "# {}\n", escape(&spec.name));
    if let Some(why) = r.interruption {
        let _ = writeln!(
            md,
            "> **INCOMPLETE**: {why}. Every figure, table and file below covers only what was \
             simulated.\n"
        );
    }
    let c = &spec.control;
    let _ = writeln!(md, "## Mission\n");
    let _ = writeln!(md, "| | |\n|---|---|");
    let mut rows: Vec<(&str, String)> = vec![
        ("mission file", code_span(r.mission_file)),
        (
            "orbit",
            format!(
                "{}, radius {} m, inclination {}°",
                if r.scenario.chief().integrated() {
                    "circular at t = 0, then integrated under the perturbations"
                } else {
                    "circular"
                },
                sci(spec.orbit.radius_m),
                sci(spec.orbit.inclination_deg)
            ),
        ),
        target_row(r.scenario),
        ("satellites", spec.satellites.len().to_string()),
        (
            "simulated",
            format!(
                "{} s of {} s, step {} s, control every {} s, output every {} s",
                sci(r.simulated_s),
                sci(spec.sim.duration_s),
                spec.sim.dt_s,
                spec.sim.control_dt_s,
                spec.sim.output_interval_s
            ),
        ),
        ("manoeuvre", format!("{} s", spec.maneuver_s)),
        ("seed", spec.sim.seed.to_string()),
        (
            "control",
            format!(
                "position {} (k1 = {}, k2 = {}), attitude {} (Kq = {:?}, Kω = {:?}, limit {} N·m, feed-forward {}, {}), attitude actuator {:?}{}",
                if c.position { "on" } else { "off" },
                c.k1,
                c.k2,
                if c.attitude { "on" } else { "off" },
                c.kq,
                c.kw,
                c.max_torque_nm,
                if c.feedforward { "on" } else { "off" },
                match c.attitude_integral.ki {
                    0.0 => "no integral action".to_string(),
                    ki => format!(
                        "integral k_i = {ki} 1/s within ±{} rad",
                        c.attitude_integral.limit_rad
                    ),
                },
                c.attitude_actuator,
                if r.scenario.chief().integrated() {
                    match c.model {
                        ControlModel::TrueFrame => {
                            "; the controllers model the chief's true frame (its actual rate, its derivative and its radius)"
                        }
                        ControlModel::Circular => {
                            "; the controllers model the circular chief (θ̇ = n)"
                        }
                    }
                } else {
                    ""
                }
            ),
        ),
        (
            "aim",
            match spec.guidance.aim_from {
                AimFrom::Position => "each boresight aimed from the satellite's navigated position",
                AimFrom::Guidance => {
                    "each boresight aimed from where guidance places the satellite"
                }
            }
            .to_string(),
        ),
        ("perturbations", perturbations_row(spec)),
        (
            "sensing",
            match &spec.sensors {
                None => "ideal (true state fed back)".to_string(),
                Some(_) => format!(
                    "{:?}: gyro and star trackers with the multiplicative EKF",
                    spec.sensing_mode()
                ),
            },
        ),
        (
            "quaternions",
            "Shuster/JPL scalar last (q1, q2, q3, q4), LVLH → body, q4 ≥ 0; boresight is body +z"
                .to_string(),
        ),
    ];
    if c.attitude && c.attitude_actuator == AttitudeActuator::Wheels {
        let w = &spec.wheels;
        let at = rows.iter().position(|r| r.0 == "aim").unwrap_or(rows.len());
        rows.insert(
            at,
            (
                "wheels",
                format!(
                    "limit ±{} N·m, ±{} N·m·s per body axis, {:?} N·m·s at t = 0; {}",
                    spec.wheel_max_torque_nm(),
                    w.max_momentum_nms,
                    w.initial_momentum_nms,
                    match &w.unload {
                        Some(u) => format!(
                            "unloaded by the thrusters from {} to {} of the limit at up to {} N·m",
                            u.start_fraction, u.stop_fraction, u.torque_nm
                        ),
                        None => "no unloading".to_string(),
                    }
                ),
            ),
        );
    }
    if let Some(p) = &spec.thrusters_pulse {
        let at = rows.iter().position(|r| r.0 == "aim").unwrap_or(rows.len());
        rows.insert(
            at,
            (
                "thrusters",
                format!(
                    "on–off: each control period a thruster fires at full thrust for a whole number of {} s (its minimum on-time)",
                    p.min_on_s
                ),
            ),
        );
    }
    if sc.target().moves() {
        // Only a moving target depends on the epoch and on how the structure follows it.
        rows.insert(
            2,
            (
                "epoch",
                format!("{} (UTC; GCRS elements)", spec.orbit.epoch_utc),
            ),
        );
        rows.insert(
            4,
            (
                "guidance",
                match spec.guidance.structure {
                    Structure::Track => {
                        "Track: the structure's normal follows the target".to_string()
                    }
                    Structure::FixedAt { t_s } => format!(
                        "FixedAt({t_s} s): the structure is planned for the target then and held; the attitudes track"
                    ),
                    Structure::Attitude => {
                        "Attitude: the formation stays where it is; each boresight turns onto the target"
                            .to_string()
                    }
                },
            ),
        );
    }
    for (k, v) in rows {
        let _ = writeln!(md, "| {k} | {} |", cell(&v));
    }

    let f = &plan.formation;
    let _ = writeln!(md, "\n## Plan\n");
    let _ = writeln!(
        md,
        "Centroid X = {} m, structure normal S = {}, rotation κ = {}° about l = {}, formation radius {} m.\n",
        vec3(&f.centroid_h_m),
        vec3(&f.normal_h),
        sci(f.kappa_rad.to_degrees()),
        vec3(&f.rotation_axis_h),
        sci(f.radius_m)
    );
    let large = boresight_core::scenario::PerSatellite::formation_level(spec.satellites.len());
    let listed = r.shown;
    if large && listed.len() < spec.satellites.len() {
        let _ = writeln!(
            md,
            "The {} satellites with their own figures and time series; summary.json has every one.\n",
            listed.len()
        );
    }
    let _ = writeln!(
        md,
        "| satellite | start [m] | planned [m] | γ [deg] | slew [deg] | q_cmd (q1, q2, q3, q4) |\n|---|---|---|---:|---:|---|"
    );
    for &i in listed {
        let (s, p) = (&spec.satellites[i], &plan.satellites[i]);
        let q = p.q_bh_cmd.to_array();
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.6} | {:.6} | ({}, {}, {}, {}) |",
            escape(&s.name),
            vec3(&nalgebra::Vector3::from(s.position_m)),
            vec3(&p.r_after_h_m),
            p.gamma_rad.to_degrees(),
            p.slew_rad.to_degrees(),
            q9(q[0]),
            q9(q[1]),
            q9(q[2]),
            q9(q[3])
        );
    }

    let _ = writeln!(md, "\n## Results\n");
    if large {
        formation_table(&mut md, r.summaries);
        if listed.len() < r.summaries.len() {
            let _ = writeln!(
                md,
                "The {} satellites with the largest final pointing error, which have their own figures and time series:\n",
                listed.len()
            );
        }
    }
    let _ = writeln!(
        md,
        "| satellite | final pointing [arcsec] | final position [m] | settle [s] | Δv [m/s] | station keeping [m/s per orbit] | propellant [kg] | propellant exhausted [s] | torque saturated [s] | max wheel momentum [N·m·s] | allocator saturated / failed |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    for s in listed.iter().map(|&i| &r.summaries[i]) {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} / {} |",
            escape(&s.name),
            sci(s.final_pointing_error_arcsec),
            sci(s.final_position_error_m),
            s.settle_time_s
                .map_or("never".to_string(), |t| format!("{t:.1}")),
            sci(s.delta_v_m_s),
            or_dash(s.station_keeping_m_s_per_orbit),
            sci(s.propellant_kg),
            or_dash(s.propellant_exhausted_s),
            sci(s.torque_saturated_s),
            sci(s.max_wheel_momentum_nms),
            s.allocation.saturated,
            s.allocation.failures
        );
    }
    let _ = writeln!(
        md,
        "\nSettled means pointing within {} arcsec and position within {} m from then on. Station keeping is the Δv spent after the manoeuvre (t ≥ {} s) per orbit period (— for a run that ends before).",
        spec.sim.settle_pointing_arcsec, spec.sim.settle_position_m, spec.maneuver_s
    );
    if spec.unload().is_some() {
        unload_section(&mut md, r, listed, spec.wheels.max_momentum_nms);
    }
    if let Some(p) = &spec.thrusters_pulse {
        pulses_section(&mut md, r, listed, p.min_on_s);
    }
    if let Some((targets, entries)) = r.timeline {
        timeline_section(&mut md, targets, entries);
    } else if sc.target().kind() == TargetKind::Ground {
        passes_section(&mut md, r, listed);
    }
    if spec.sensors.is_some() {
        let _ = writeln!(
            md,
            "\n### Estimation (from t = {} s)\n",
            spec.sim.estimation_window_start_s
        );
        let _ = writeln!(
            md,
            "| satellite | RMS error x / y / z [arcsec] | RMS error, all axes √(x²+y²+z²) [arcsec] | mean 3σ x / y / z [arcsec] | NEES (≈ 3) | RMS bias error x / y / z [deg/h] | readings accepted / rejected / excluded (Sun, Earth) |\n|---|---|---:|---|---:|---|---:|"
        );
        for s in listed.iter().map(|&i| &r.summaries[i]) {
            let Some(e) = &s.estimation else { continue };
            let triple =
                |v: nalgebra::Vector3<f64>| format!("{} / {} / {}", sci(v.x), sci(v.y), sci(v.z));
            let (rms, all, sig, nees, bias) = match &e.window {
                Some(w) => (
                    triple(w.rms_attitude_error_rad * ARCSEC_PER_RAD),
                    sci(w.rms_attitude_error_rad.norm() * ARCSEC_PER_RAD),
                    triple(w.mean_3sigma_rad * ARCSEC_PER_RAD),
                    format!("{:.3}", w.nees_mean),
                    triple(w.rms_bias_error_rad_s * DEG_H_PER_RAD_S),
                ),
                None => (
                    "n/a".into(),
                    "n/a".into(),
                    "n/a".into(),
                    "n/a".into(),
                    "n/a".into(),
                ),
            };
            let _ = writeln!(
                md,
                "| {} | {rms} | {all} | {sig} | {nees} | {bias} | {} / {} / {} |",
                escape(&s.name),
                e.accepted_measurements,
                e.rejected_measurements,
                e.excluded_measurements
            );
        }
    }
    if let Some(mc) = r.monte_carlo {
        // As summary.json has them: a non-finite figure is null there, n/a here.
        let num = |v: Option<f64>| v.filter(|x| x.is_finite()).map_or("n/a".to_string(), sci);
        let list = |v: Option<&[f64]>| {
            v.map_or("n/a".to_string(), |a| {
                a.iter()
                    .map(|x| num(Some(*x)))
                    .collect::<Vec<_>>()
                    .join(" / ")
            })
        };
        let _ = writeln!(md, "\n### Monte Carlo\n");
        let _ = writeln!(
            md,
            "| | |\n|---|---|\n| runs completed | {} of {} (seeds {} to {}) |\n| ANEES, attitude (95 % interval) | {} ({}) |\n| RMS attitude error x / y / z [arcsec] | {} |\n| pointing error p50 / p95 / max from t = {} s [arcsec] | {} |",
            mc.runs,
            mc.runs_requested,
            json_text(&mc.seeds[0]),
            json_text(&mc.seeds[1]),
            num(mc.anees_attitude),
            list(mc.anees_95_interval.as_ref().map(|a| a.as_slice())),
            list(mc.rms_attitude_error_arcsec.as_ref().map(|a| a.as_slice())),
            json_text(&mc.pointing_window_start_s),
            list(
                mc.pointing_error_arcsec_p50_p95_max
                    .as_ref()
                    .map(|a| a.as_slice())
            )
        );
    }

    if let Some(checks) = r.budget_check {
        budget_section(&mut md, checks);
    }

    let _ = writeln!(md, "\n## Warnings\n");
    let mut any = false;
    for w in sc.warnings() {
        let _ = writeln!(md, "- {}", escape(w));
        any = true;
    }
    for s in r.summaries {
        if let Some(t) = s.propellant_exhausted_s {
            let _ = writeln!(
                md,
                "- satellite \"{}\": the propellant ran out at t = {} s; no thrust from then on",
                escape(&s.name),
                sci(t)
            );
            any = true;
        }
        if s.allocation.failures > 0 {
            let _ = writeln!(
                md,
                "- satellite \"{}\": the allocator gave up {} time(s); those periods had no thrust",
                escape(&s.name),
                s.allocation.failures
            );
            any = true;
        }
    }
    if !any {
        let _ = writeln!(md, "None.");
    }

    let _ = writeln!(md, "\n## Plots\n");
    for fig in r.figures {
        let _ = writeln!(md, "- [{}]({})", escape(&fig.title), link(&fig.file));
    }
    for fig in r.figures {
        let _ = writeln!(
            md,
            "\n### {}\n\n![{}]({})",
            escape(&fig.title),
            escape(&fig.title),
            link(&fig.file)
        );
    }

    let _ = writeln!(md, "\n## Data\n");
    for f in r.data_files {
        let _ = writeln!(md, "- [{f}]({})", link(f));
    }
    md
}

/// The formation's end-of-run figures over every satellite: median, 95th percentile and
/// maximum of the final errors and the Δv, the total Δv, and how many settled.
fn formation_table(md: &mut String, summaries: &[SatelliteSummary]) {
    use super::formation::p50_p95_max;
    let triple = |f: fn(&SatelliteSummary) -> f64| {
        let mut v: Vec<f64> = summaries.iter().map(f).collect();
        let [a, b, c] = p50_p95_max(&mut v);
        format!("{} / {} / {}", sci(a), sci(b), sci(c))
    };
    let settled = summaries
        .iter()
        .filter(|s| s.settle_time_s.is_some())
        .count();
    let _ = writeln!(
        md,
        "| formation of {} | p50 / p95 / max |\n|---|---|\n| final pointing [arcsec] | {} |\n| final position [m] | {} |\n| Δv [m/s] | {} |\n| total Δv [m/s] | {} |\n| settled | {settled} of {} |\n",
        summaries.len(),
        triple(|s| s.final_pointing_error_arcsec),
        triple(|s| s.final_position_error_m),
        triple(|s| s.delta_v_m_s),
        sci(summaries.iter().map(|s| s.delta_v_m_s).sum::<f64>()),
        summaries.len()
    );
}

/// Every link target of a Markdown text (`[..](target)` and `![..](target)`), unescaped.
pub fn link_targets(md: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = md;
    while let Some(i) = rest.find("](") {
        let after = &rest[i + 2..];
        match after.find(')') {
            Some(j) => {
                out.push(
                    after[..j]
                        .replace("%20", " ")
                        .replace("%28", "(")
                        .replace("%29", ")")
                        .replace("%25", "%"),
                );
                rest = &after[j + 1..];
            }
            None => break,
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(sci(9000.0), "9000");
        assert_eq!(sci(0.0271), "0.0271");
        assert_eq!(sci(86.60254037844386), "86.6025");
        assert_eq!(sci(6.4243e-8), "6.4243e-8");
        assert_eq!(sci(7.2e6), "7.2e6");
        assert_eq!(sci(-1.0), "-1");
        assert_eq!(sci(0.0), "0");
        assert_eq!(q9(-1e-17), "0.000000000");
    }

    #[test]
    fn links_round_trip() {
        let md = format!("[a]({}) and ![b]({})", link("x (1).png"), link("50%.csv"));
        assert_eq!(link_targets(&md), ["x (1).png", "50%.csv"]);
    }

    #[test]
    fn ordinary_mission_text_is_unchanged() {
        for t in [
            "KR 10-0865904 worked example",
            "Seed 2: gyro and two star trackers, MEKF",
            "Hexagon of six, near-nadir ground target",
            "H1",
            "satellite \"B\": with thruster(s) 0, 1, 4, 7 failed it cannot push along (1.0000, 0.0000, 0.0000) (body axes): demands with a component along it saturate",
        ] {
            assert_eq!(escape(t), t);
        }
        assert_eq!(
            code_span("missions/kr0865904_degraded.ron"),
            "`missions/kr0865904_degraded.ron`"
        );
        assert_eq!(code_span("a`b"), "``a`b``");
        assert_eq!(escape("- 1. x"), "\\- 1. x");
        assert_eq!(escape("1. x"), "1\\. x");
        assert_eq!(escape("maneuver_s = 1"), "maneuver_s = 1");
        assert_eq!(escape("_a_ b_ *c*"), "\\_a\\_ b\\_ \\*c\\*");
    }

    /// A short run of the patent mission with hostile names, rendered.
    fn hostile_report(mission: &str, satellite: &str) -> String {
        use boresight_core::scenario::Mission;
        use boresight_core::sim::Simulation;
        let mut spec = Mission::patent_example();
        spec.name = mission.to_string();
        spec.satellites[0].name = satellite.to_string();
        spec.sim.duration_s = spec.sim.output_interval_s;
        let scenario = Scenario::new(spec).expect("valid");
        let record = Simulation::new(&scenario).run().expect("runs");
        let figures = [Figure {
            file: "attitude_x.png".to_string(),
            title: format!("Satellite {satellite}: attitude"),
            png: Vec::new(),
        }];
        markdown(&ReportInput {
            mission_file: "m.ron",
            scenario: &scenario,
            summaries: &record.summaries,
            shown: &[0, 1, 2],
            interruption: None,
            simulated_s: scenario.mission().sim.duration_s,
            figures: &figures,
            data_files: &[],
            monte_carlo: None,
            in_pass: &[],
            by_pass: &[],
            timeline: None,
            budget_check: None,
        })
    }

    #[test]
    fn a_satellite_name_cannot_embed_a_remote_image() {
        let md = hostile_report("M", "A ![i](http://example.invalid/i.png)");
        assert!(!md.contains("![i]"), "{md}");
        // Every `](` before the URL is escaped: no link or image opens or closes there.
        assert_eq!(
            md.matches("](http").count(),
            md.matches("\\](http").count(),
            "{md}"
        );
        assert!(md.matches("](http").count() >= 4, "{md}");
        // Quoted as text in the plan and results tables and in the caption.
        assert!(
            md.contains("| A \\!\\[i\\](http://example.invalid/i.png) |"),
            "{md}"
        );
        assert!(
            md.contains(
                "- [Satellite A \\!\\[i\\](http://example.invalid/i.png): attitude](attitude_x.png)"
            ),
            "{md}"
        );
    }

    #[test]
    fn mission_text_cannot_pass_raw_html() {
        let md = hostile_report("<script>alert(1)</script>", "S <b>&amp;</b>");
        assert!(!md.contains("<script>") && !md.contains("<b>"), "{md}");
        assert!(
            md.starts_with("# &lt;script&gt;alert(1)&lt;/script&gt;\n"),
            "{md}"
        );
        assert!(md.contains("| S &lt;b&gt;&amp;amp;&lt;/b&gt; |"), "{md}");
    }
}
