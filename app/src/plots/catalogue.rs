//! The figure catalogue: which figures a report has, in report order, each with its file name,
//! caption, size and what it draws (only what the mission has: the target figure for a ground
//! target, the timeline figure with a campaign, position plots with position control, torque and Lyapunov plots with attitude
//! control, the wheel-momentum plot when wheels hold the attitude, thruster, Δv and propellant
//! plots when thrusters fire (with `thrusters_pulse`, each control period's mean thrust; each
//! thruster in a colour of its own, a failed one, limit 0, dashed and labelled "failed"),
//! estimation plots with sensors, the Monte Carlo bands with an ensemble). The estimation plots
//! shade, per star tracker, the spans without readings (an outage window or Sun or Earth
//! exclusion, the samples' `trackers_unavailable`), each from the first sample without to the
//! next sample with; past a long run's first samples the store keeps about one row per pixel
//! column, so a span is exact to a pixel.
//!
//! **Frames and units.** Positions are LVLH metres; attitudes are LVLH → body quaternions,
//! scalar last, `q4 ≥ 0`; rates [deg/s], torques [N·m], wheel momentum [N·m·s] and estimation
//! errors \[arcsec\] are in body axes; thrust \[N\], Δv [m/s], propellant \[kg\]. A panel that
//! shows a time-series column takes its y label and values from [`crate::report::columns`].
//!
//! **Limits.** File names use the satellites' file stems
//! ([`crate::report::timeseries::file_stem`]); names are unique per mission, so figure files
//! are too.

use super::bands::ensemble_jobs;
use super::engine::{
    Band, HEIGHT, Job, Line, Panel, Spans, TALL_HEIGHT, color, draw_time_panels,
    draw_zoomed_panels, heading, job, palette, series_of, short_number, spans_where, time_span,
    zoom_end,
};
use super::formation::formation_jobs;
use super::geometry::geometry;
use super::target::target_job;
use super::timeline::timeline_job;
use crate::monte_carlo::Ensemble;
use crate::report::columns::{axis_label, column};
use crate::report::timeseries::file_stem;
use boresight_core::allocation::{AttitudeActuator, Thruster};
use boresight_core::scenario::Scenario;
use boresight_core::sim::{Sample, SatelliteSummary, SimRecord, ThrustSeries};
use boresight_core::units::ARCSEC_PER_RAD;
use nalgebra::Vector3;

/// What a report plots.
pub struct PlotInput<'a> {
    /// The scenario run.
    pub scenario: &'a Scenario,
    /// Every satellite's end-of-run figures, in mission order.
    pub summaries: &'a [SatelliteSummary],
    /// The satellites whose series the multi-satellite figures draw (indices in the mission,
    /// ascending): every one of a small formation, the chosen of a large one.
    pub plotted: &'a [usize],
    /// The plotted satellites' stored series and thrusts and their summaries, in `plotted`
    /// order (possibly cut short; see [`crate::store`]).
    pub record: &'a SimRecord,
    /// The plotted satellites' flown paths, LVLH \[m\], in `plotted` order (the stored samples
    /// that are states, see [`crate::store`]).
    pub paths: &'a [Vec<Vector3<f64>>],
    /// The satellites with their own figures (indices in the mission, ascending; a subset of
    /// `plotted`).
    pub own: &'a [usize],
    /// The formation's stored rows ([`crate::report::formation::COLUMNS`]) for a large
    /// formation.
    pub formation: Option<&'a [[f64; 8]]>,
    /// Monte Carlo bands, with `--monte-carlo`.
    pub ensemble: Option<&'a Ensemble>,
}

/// A plotted time-series column by name: its y-axis label and its accessor, from the column
/// table. Panics for a name the table does not plot (a literal of this file: a bug).
fn plotted(name: &str) -> (&'static str, fn(&Sample) -> f64) {
    match column(name) {
        Some(c) => (axis_label(name), c.value),
        None => panic!("{name} is not a time-series column"),
    }
}

/// Whether a limit line fits a plot of values up to `peak` without squashing the curves flat:
/// the peak is at least 30 % of the limit (else the title names both).
fn shows_limit(peak: f64, limit: f64) -> bool {
    peak >= 0.3 * limit
}

/// Whether any satellite fires thrusters in this mission.
pub(super) fn thrust_used(sc: &Scenario) -> bool {
    let spec = sc.mission();
    (0..spec.satellites.len()).any(|i| !sc.thrusters(i).is_empty())
        && (spec.control.position || spec.control.attitude_actuator == AttitudeActuator::Thrusters)
}

/// One line per thruster of `layout` over the sample times `t_s`, each in a colour of its own
/// ([`palette`]); a failed thruster (limit 0) is dashed and labelled "failed". Returns the
/// lines and the failed thrusters' indices.
fn thruster_lines(
    layout: &[Thruster],
    t_s: &[f64],
    thrusts: &ThrustSeries,
) -> (Vec<Line>, Vec<usize>) {
    let failed: Vec<usize> = (0..thrusts.thrusters)
        .filter(|&j| layout.get(j).is_some_and(|x| x.max_thrust_n == 0.0))
        .collect();
    let lines = palette(thrusts.thrusters)
        .into_iter()
        .enumerate()
        .map(|(j, color)| {
            let dashed = failed.contains(&j);
            Line {
                label: if dashed {
                    format!("#{j} (failed)")
                } else {
                    format!("#{j}")
                },
                color,
                points: t_s
                    .iter()
                    .enumerate()
                    .map(|(k, t)| (*t, thrusts.sample(k)[j]))
                    .collect(),
                dashed,
            }
        })
        .collect();
    (lines, failed)
}

/// The three estimation panels of one satellite's samples `s` with `trackers` star trackers:
/// per body axis the error, the filter's ±3σ band and each tracker's spans without readings.
/// The y range is the data's: every stored sample of the error and of the band, the first
/// seconds of convergence too.
fn estimation_panels(s: &[Sample], trackers: usize) -> Vec<Panel> {
    let times: Vec<f64> = s.iter().map(|x| x.t_s).collect();
    let outages: Vec<Spans> = (0..trackers.min(32))
        .map(|j| Spans {
            label: format!("tracker {} without readings (outage, Sun or Earth)", j + 1),
            color: color(4 + j),
            ranges: spans_where(&times, |k| s[k].trackers_unavailable & (1 << j) != 0),
        })
        .filter(|sp| !sp.ranges.is_empty())
        .collect();
    (0..3)
        .map(|k| {
            let (y_desc, err) =
                plotted(["est_err_x_arcsec", "est_err_y_arcsec", "est_err_z_arcsec"][k]);
            let sig = |x: &Sample| 3.0 * x.sigma_b_rad[k] * ARCSEC_PER_RAD;
            let mut p = Panel::new(
                format!(
                    "Attitude estimation error about body {}",
                    ["x", "y", "z"][k]
                ),
                y_desc,
            );
            p.bands.push(Band {
                label: "±3σ (filter)".to_string(),
                color: color(0),
                x: times.clone(),
                lower: s.iter().map(|x| -sig(x)).collect(),
                upper: s.iter().map(sig).collect(),
            });
            p.spans = outages.clone();
            p.line("error (true − estimate)", color(3), series_of(s, err));
            p
        })
        .collect()
}

pub(super) fn plan_figures<'a>(input: &PlotInput<'a>) -> Vec<Job<'a>> {
    let (sc, rec, ensemble) = (input.scenario, input.record, input.ensemble);
    let spec = sc.mission();
    let c = &spec.control;
    let t = time_span(rec);
    let sats = input.plotted;
    // Per plotted satellite: its name, file stem, thrusters and whether it has its own figures.
    let names: Vec<&'a str> = sats
        .iter()
        .map(|&i| spec.satellites[i].name.as_str())
        .collect();
    let stems: Vec<String> = names.iter().map(|n| file_stem(n)).collect();
    let own: Vec<bool> = sats
        .iter()
        .map(|i| input.own.binary_search(i).is_ok())
        .collect();
    let mission = spec.name.as_str();
    let maneuver = (
        spec.maneuver_s,
        format!("end of manoeuvre ({} s)", spec.maneuver_s),
    );
    let zoom = zoom_end(rec, t);
    let input_summaries = input.summaries;
    let paths = input.paths;
    let mut jobs = vec![job(
        "geometry.png",
        "Formation geometry: start, planned and final positions, centroid, target and lines of sight",
        HEIGHT,
        move |a| geometry(a, sc, input_summaries, sats, paths),
    )];
    jobs.extend(target_job(sc, t));
    if let Some(rows) = input.formation {
        jobs.extend(formation_jobs(sc, input_summaries, rows, t));
    }

    let names_ref = &names;
    let per_sat = move |f: fn(&Sample) -> f64| -> Vec<Line> {
        let names = names_ref;
        rec.series
            .iter()
            .enumerate()
            .map(|(i, s)| Line {
                label: names[i].to_string(),
                color: color(i),
                points: series_of(s, f),
                dashed: false,
            })
            .collect()
    };

    let pointing = plotted("pointing_error_arcsec");
    let mut p = Panel::new("", pointing.0).log();
    p.lines = per_sat(pointing.1);
    p.hlines.push((
        spec.sim.settle_pointing_arcsec,
        format!(
            "settle threshold {} arcsec",
            spec.sim.settle_pointing_arcsec
        ),
    ));
    p.vlines.push(maneuver.clone());
    // The timeline (with a campaign) repeats the pointing error under its chart.
    let timeline = timeline_job(sc, t, &p);
    jobs.push(job(
        "pointing_error.png",
        "Pointing error per satellite (log scale)",
        HEIGHT,
        move |a| {
            draw_time_panels(
                &heading(a, &format!("{mission}: pointing error"))?,
                t,
                std::slice::from_ref(&p),
            )
        },
    ));
    jobs.extend(timeline);

    if c.position {
        let position = plotted("position_error_m");
        let mut p = Panel::new("", position.0).log();
        p.lines = per_sat(position.1);
        p.hlines.push((
            spec.sim.settle_position_m,
            format!("settle threshold {} m", spec.sim.settle_position_m),
        ));
        p.vlines.push(maneuver.clone());
        jobs.push(job(
            "position_error.png",
            "Position tracking error against guidance (log scale)",
            HEIGHT,
            move |a| {
                draw_time_panels(
                    &heading(a, &format!("{mission}: position tracking error"))?,
                    t,
                    std::slice::from_ref(&p),
                )
            },
        ));
    }

    for (i, s) in rec.series.iter().enumerate().filter(|(i, _)| own[*i]) {
        let panels: Vec<Panel> = (0..4)
            .map(|k| {
                let (y_desc, q) = plotted(["q1", "q2", "q3", "q4"][k]);
                let mut p = Panel::new(format!("q{}", k + 1), y_desc);
                p.line("true", color(0), series_of(s, q));
                p.dashed(
                    "commanded (guidance)",
                    color(3),
                    series_of(s, |x| x.q_cmd_bh.to_array()[k]),
                );
                p
            })
            .collect();
        let name = names[i];
        jobs.push(job(
            format!("attitude_{}.png", stems[i]),
            format!(
                "Satellite {name}: attitude quaternion (LVLH → body) against the commanded one"
            ),
            TALL_HEIGHT,
            move |a| {
                draw_zoomed_panels(
                    &heading(
                        a,
                        &format!("{mission}: satellite {name}, attitude LVLH → body (scalar last)"),
                    )?,
                    t,
                    zoom,
                    &panels,
                )
            },
        ));
    }

    let axes = ["x", "y", "z"];
    // One panel per body axis, one line per satellite: "<title> about body x", y_desc[k].
    let per_sat_axis =
        move |f: fn(&Sample) -> Vector3<f64>, scale: f64, title: &str, y_desc: [&str; 3]| {
            let names = names_ref;
            (0..3)
                .map(|k| {
                    let mut p = Panel::new(format!("{title} about body {}", axes[k]), y_desc[k]);
                    for (i, s) in rec.series.iter().enumerate() {
                        p.line(names[i], color(i), series_of(s, |x| f(x)[k] * scale));
                    }
                    p
                })
                .collect::<Vec<Panel>>()
        };
    let rates = per_sat_axis(
        |s| s.omega_bn_b,
        180.0 / std::f64::consts::PI,
        "Body rate relative to inertial,",
        ["ωx [deg/s]", "ωy [deg/s]", "ωz [deg/s]"],
    );
    jobs.push(job(
        "body_rates.png",
        "Body rates relative to inertial space, body axes",
        HEIGHT,
        move |a| {
            draw_zoomed_panels(
                &heading(a, &format!("{mission}: body rates"))?,
                t,
                zoom,
                &rates,
            )
        },
    ));

    let wheels = c.attitude && c.attitude_actuator == AttitudeActuator::Wheels;
    if c.attitude {
        let mut torques = per_sat_axis(
            |s| s.torque_b_nm,
            1.0,
            "Applied control torque",
            ["tx_nm", "ty_nm", "tz_nm"].map(|n| plotted(n).0),
        );
        // The wheels' own limit when the mission gives one, else the control law's.
        let limit = spec.wheel_max_torque_nm();
        if limit.is_finite() && wheels {
            for p in &mut torques {
                p.hlines.push((limit, format!("limit ±{limit} N·m")));
                p.hlines.push((-limit, String::new()));
            }
        }
        jobs.push(job(
            "torques.png",
            "Applied control torques (wheels and thrusters), body axes",
            HEIGHT,
            move |a| {
                draw_zoomed_panels(
                    &heading(a, &format!("{mission}: control torques"))?,
                    t,
                    zoom,
                    &torques,
                )
            },
        ));
    }

    if wheels {
        let limit = spec.wheels.max_momentum_nms;
        let mut momentum = per_sat_axis(
            |s| s.wheel_momentum_b_nms,
            1.0,
            "Reaction-wheel momentum",
            ["hwx_nms", "hwy_nms", "hwz_nms"].map(|n| plotted(n).0),
        );
        // Each satellite's dump episodes, shaded in its colour.
        let dumps: Vec<Spans> = rec
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let times: Vec<f64> = s.iter().map(|x| x.t_s).collect();
                Spans {
                    label: format!("{} unloading", names_ref[i]),
                    color: color(i),
                    ranges: spans_where(&times, |k| s[k].unloading),
                }
            })
            .filter(|sp| !sp.ranges.is_empty())
            .collect();
        for p in &mut momentum {
            p.spans = dumps.clone();
            let peak = p
                .lines
                .iter()
                .flat_map(|l| l.points.iter().map(|q| q.1.abs()))
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max);
            // The limit lines only when they do not squash the curves to a flat line.
            if shows_limit(peak, limit) {
                p.hlines.push((limit, format!("limit ±{limit} N·m·s")));
                p.hlines.push((-limit, String::new()));
            } else {
                p.title = format!(
                    "{} (peak {} N·m·s, limit ±{limit} N·m·s)",
                    p.title,
                    short_number(peak)
                );
            }
        }
        jobs.push(job(
            "wheel_momentum.png",
            "Momentum stored in the reaction wheels, body axes",
            HEIGHT,
            move |a| {
                draw_zoomed_panels(
                    &heading(a, &format!("{mission}: reaction-wheel momentum"))?,
                    t,
                    zoom,
                    &momentum,
                )
            },
        ));
    }

    if thrust_used(sc) {
        let pulse = spec.thrusters_pulse.map(|p| p.min_on_s);
        for (i, thrusts) in rec.thrusts.iter().enumerate().filter(|(i, _)| own[*i]) {
            let layout = sc.thrusters(sats[i]);
            if layout.is_empty() {
                continue;
            }
            let s = &rec.series[i];
            // Pulsed thrusters: the recorded thrust is each control period's mean.
            let (what, y_desc, mut notes) = match pulse {
                Some(min_on) => (
                    format!(
                        "Mean thrust per control period of each of the {} pulsed thrusters",
                        layout.len()
                    ),
                    "mean thrust [N]",
                    vec![format!("pulses of ≥ {min_on} s")],
                ),
                None => (
                    format!("Thrust of each of the {} thrusters", layout.len()),
                    "thrust [N]",
                    Vec::new(),
                ),
            };
            let mut p = Panel::new("", y_desc);
            let times: Vec<f64> = s.iter().map(|x| x.t_s).collect();
            let failed;
            (p.lines, failed) = thruster_lines(layout, &times, thrusts);
            if !failed.is_empty() {
                let list: Vec<String> = failed.iter().map(|j| format!("#{j}")).collect();
                notes.push(format!("{} failed: {}", failed.len(), list.join(", ")));
            }
            let max = layout.iter().map(|t| t.max_thrust_n).fold(0.0, f64::max);
            let peak = thrusts.values_n.iter().copied().fold(0.0, f64::max);
            if shows_limit(peak, max) {
                p.hlines.push((max, format!("largest limit {max} N")));
            } else {
                notes.push(format!("peak {} N, limit {max} N", short_number(peak)));
            }
            p.title = if notes.is_empty() {
                what
            } else {
                format!("{what} ({})", notes.join("; "))
            };
            let name = names[i];
            let caption = match pulse {
                Some(_) => format!("Satellite {name}: mean thrust of the pulsed thrusters"),
                None => format!("Satellite {name}: thruster forces"),
            };
            jobs.push(job(
                format!("thrusters_{}.png", stems[i]),
                caption,
                HEIGHT,
                move |a| {
                    draw_time_panels(
                        &heading(a, &format!("{mission}: satellite {name}, thruster forces"))?,
                        t,
                        std::slice::from_ref(&p),
                    )
                },
            ));
        }
        let mut dv = Panel::new("Cumulative Δv", "Δv [m/s]");
        dv.lines = per_sat(|s| s.delta_v_m_s);
        let mut prop = Panel::new("Cumulative propellant burned", "propellant [kg]");
        prop.lines = per_sat(|s| s.propellant_kg);
        let panels = [dv, prop];
        jobs.push(job(
            "delta_v.png",
            "Cumulative Δv and propellant",
            HEIGHT,
            move |a| {
                draw_time_panels(
                    &heading(a, &format!("{mission}: Δv and propellant"))?,
                    t,
                    &panels,
                )
            },
        ));
    }

    if spec.sensors.is_some() {
        for (i, s) in rec.series.iter().enumerate().filter(|(i, _)| own[*i]) {
            let trackers = spec.sensors.as_ref().map_or(0, |x| x.star_trackers.len());
            let panels = estimation_panels(s, trackers);
            let name = names[i];
            jobs.push(job(
                format!("estimation_{}.png", stems[i]),
                format!(
                    "Satellite {name}: attitude estimation error per axis with the filter's ±3σ"
                ),
                HEIGHT,
                move |a| {
                    draw_time_panels(
                        &heading(
                            a,
                            &format!("{mission}: satellite {name}, attitude estimation error"),
                        )?,
                        t,
                        &panels,
                    )
                },
            ));
        }
    }

    if c.attitude {
        let mut p = Panel::new(
            "L = Σ J_i ω_e,i² / (2 k_q,i) + |q_e,v|² + (q_e,4 − 1)²   (eq 41, true state against guidance)",
            "L [-]",
        )
        .log();
        p.lines = per_sat(|s| s.lyapunov);
        p.vlines.push(maneuver.clone());
        jobs.push(job(
            "lyapunov.png",
            "The eq 41 Lyapunov function against guidance (log scale)",
            HEIGHT,
            move |a| {
                draw_time_panels(
                    &heading(a, &format!("{mission}: Lyapunov function (eq 41)"))?,
                    t,
                    std::slice::from_ref(&p),
                )
            },
        ));
    }

    if let Some(e) = ensemble {
        jobs.extend(ensemble_jobs(e, mission, t));
    }
    jobs
}

#[cfg(test)]
mod tests {
    use super::super::timeline::{FILE as TIMELINE, two_targets};
    use super::*;
    use boresight_core::attitude::Quat;
    use boresight_core::planner::Aim;
    use std::path::Path;

    /// A sample at `t` \[s\] with estimation error `err` and 1σ `sigma` \[arcsec\] about every
    /// body axis.
    fn sample(t: f64, err: f64, sigma: f64) -> Sample {
        let z = Vector3::zeros();
        Sample {
            t_s: t,
            r_h_m: z,
            v_h_m_s: z,
            q_bh: Quat::from_array([0.0, 0.0, 0.0, 1.0]),
            omega_bn_b: z,
            pointing_error_arcsec: 1.0,
            position_error_m: 1.0,
            force_cmd_h_n: z,
            torque_b_nm: z,
            force_cmd_b_n: z,
            torque_cmd_b_nm: z,
            est_err_b_rad: Vector3::repeat(err / ARCSEC_PER_RAD),
            sigma_b_rad: Vector3::repeat(sigma / ARCSEC_PER_RAD),
            bias_err_b_rad_s: z,
            q_cmd_bh: Quat::from_array([0.0, 0.0, 0.0, 1.0]),
            lyapunov: 1.0,
            delta_v_m_s: 0.0,
            propellant_kg: 0.0,
            target_index: 0,
            target: Aim::Direction(Vector3::new(0.0, 0.0, 1.0)),
            target_elevation_rad: None,
            wheel_momentum_b_nms: z,
            pointing_rpe_arcsec: None,
            trackers_unavailable: 0,
            unloading: false,
        }
    }

    #[test]
    fn estimation_axes_hold_all_the_data() {
        // A convergence transient (−20 arcsec at 20 s) beyond the steady error (±3 arcsec)
        // and a 3σ envelope that is widest at the start. Truth: the extremes of the samples,
        // written here; each panel's y range must hold them.
        let s: Vec<Sample> = (0..400)
            .map(|k| {
                let t = 10.0 * f64::from(k);
                let err = match k {
                    2 => -20.0,
                    5 => 9.0,
                    _ => 3.0 * (0.01 * t).sin(),
                };
                let sigma = if t < 100.0 { 8.0 } else { 1.5 };
                sample(t, err, sigma)
            })
            .collect();
        for p in estimation_panels(&s, 0) {
            let (lo, hi) = p.range();
            assert!(lo <= -24.0 && hi >= 24.0, "{}: {lo} to {hi}", p.title);
            let data = p.lines[0].points.iter().map(|q| q.1);
            let (min, max) = data.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            assert!((min + 20.0).abs() < 1e-9 && (max - 9.0).abs() < 1e-9);
            assert!(lo <= min && hi >= max);
        }
    }

    #[test]
    fn failed_thrusters_are_marked_and_every_thruster_has_its_colour() {
        // Truth: the degraded mission's file, whose comments name thrusters 0, 1, 4 and 7 of
        // satellite B failed (limit 0).
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/kr0865904_degraded.ron");
        let sc = Scenario::new(crate::mission::load(&path).unwrap()).unwrap();
        let layout = sc.thrusters(1);
        assert_eq!(layout.len(), 12);
        let thrusts = ThrustSeries {
            thrusters: 12,
            values_n: vec![0.5; 24],
        };
        let (lines, failed) = thruster_lines(layout, &[0.0, 1.0], &thrusts);
        assert_eq!(failed, [0, 1, 4, 7]);
        assert_eq!(lines.len(), 12);
        for (j, l) in lines.iter().enumerate() {
            let is_failed = [0, 1, 4, 7].contains(&j);
            assert_eq!(l.dashed, is_failed, "#{j}");
            assert_eq!(l.label.contains("failed"), is_failed, "{}", l.label);
            assert!(
                lines[..j].iter().all(|m| m.color != l.color),
                "#{j} repeats a colour"
            );
        }
        // Satellite A keeps the default layout: none failed, all solid.
        let (lines, failed) = thruster_lines(sc.thrusters(0), &[0.0, 1.0], &thrusts);
        assert!(failed.is_empty() && lines.iter().all(|l| !l.dashed));
    }

    /// A record of `satellites` series every 10 s over 3000 s: a pointing error decaying from
    /// 1000 arcsec, 50 arcsec during 1400–1600 s, the active target the second from 1400 s.
    fn record(satellites: usize) -> SimRecord {
        let series: Vec<Sample> = (0..=300)
            .map(|k| {
                let t = 10.0 * f64::from(k);
                let slewing = (1400.0..1600.0).contains(&t);
                Sample {
                    pointing_error_arcsec: if slewing {
                        50.0
                    } else {
                        1e3 * (-t / 100.0).exp() + 1e-3
                    },
                    target_index: usize::from(t >= 1400.0),
                    ..sample(t, 0.0, 1.0)
                }
            })
            .collect();
        SimRecord {
            series: vec![series; satellites],
            thrusts: Vec::new(),
            summaries: Vec::new(),
        }
    }

    /// The figure files `sc`'s report gets for a synthetic record of every satellite.
    fn files(sc: &Scenario) -> Vec<String> {
        let n = sc.mission().satellites.len();
        let rec = record(n);
        let plotted: Vec<usize> = (0..n).collect();
        let input = PlotInput {
            scenario: sc,
            summaries: &[],
            plotted: &plotted,
            record: &rec,
            paths: &[],
            own: &[],
            formation: None,
            ensemble: None,
        };
        plan_figures(&input).into_iter().map(|j| j.file).collect()
    }

    #[test]
    fn the_timeline_is_drawn_only_with_a_campaign() {
        // Truth: the patent's mission has one target and no timeline (no campaign); the
        // two-target mission has one.
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/kr0865904.ron");
        let single = Scenario::new(crate::mission::load(&path).unwrap()).unwrap();
        assert!(single.campaign().is_none());
        let without = files(&single);
        assert!(without.iter().any(|f| f == "pointing_error.png"));
        assert!(!without.iter().any(|f| f == TIMELINE), "{without:?}");
        let with = files(&two_targets());
        assert_eq!(
            with.iter().filter(|f| *f == TIMELINE).count(),
            1,
            "{with:?}"
        );
        // Right after the pointing error, which it repeats under the chart.
        let at = |name: &str| with.iter().position(|f| f == name).unwrap();
        assert_eq!(at(TIMELINE), at("pointing_error.png") + 1);
    }
}
