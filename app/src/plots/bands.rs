//! The Monte Carlo figures: percentile bands over the runs of each satellite's pointing error
//! (log scale) and of the attitude estimation error per body axis, with the filter's mean
//! 1.645σ as the reference a consistent filter's band edges follow.
//!
//! **Units.** Time \[s\]; pointing and estimation errors \[arcsec\].
//!
//! **Limits.** The bands hold at most [`crate::monte_carlo::TRACE_POINTS`] instants; an
//! ensemble without band points draws no figure. Every panel's y range holds all its data.

use super::engine::{Band, GREY, HEIGHT, Job, Panel, color, draw_time_panels, heading, job};
use crate::monte_carlo::{Bands, Ensemble};
use plotters::prelude::RGBColor;

pub(super) fn band_panel(
    title: String,
    y_desc: &str,
    t_s: &[f64],
    b: &Bands,
    c: RGBColor,
) -> Panel {
    let mut p = Panel::new(title, y_desc);
    p.bands.push(Band {
        label: "5–95 % of runs".to_string(),
        color: c,
        x: t_s.to_vec(),
        lower: b.p05.clone(),
        upper: b.p95.clone(),
    });
    p.line(
        "median",
        c,
        t_s.iter().copied().zip(b.p50.iter().copied()).collect(),
    );
    if !b.reference.is_empty() {
        let pts = |s: f64| {
            t_s.iter()
                .zip(&b.reference)
                .map(|(t, r)| (*t, s * r))
                .collect()
        };
        p.dashed("±1.645σ (filter, mean over runs)", GREY, pts(1.0));
        p.dashed("", GREY, pts(-1.0));
    }
    p
}

pub(super) fn ensemble_jobs<'a>(e: &'a Ensemble, mission: &'a str, t: (f64, f64)) -> Vec<Job<'a>> {
    let mut jobs = Vec::new();
    if !e.pointing_arcsec.is_empty() && !e.t_s.is_empty() {
        let panels: Vec<Panel> = e
            .pointing_arcsec
            .iter()
            .enumerate()
            .map(|(i, b)| {
                band_panel(
                    format!("Satellite {}", b.label),
                    "pointing error [arcsec]",
                    &e.t_s,
                    b,
                    color(i),
                )
                .log()
            })
            .collect();
        let runs = e.runs;
        jobs.push(job(
            "mc_pointing_error.png",
            "Monte Carlo: pointing error percentiles over the runs",
            HEIGHT.max(300 * panels.len() as u32),
            move |a| {
                draw_time_panels(
                    &heading(a, &format!("{mission}: pointing error over {runs} runs"))?,
                    t,
                    &panels,
                )
            },
        ));
    }
    if !e.estimation_arcsec.is_empty() && !e.t_s.is_empty() {
        let panels: Vec<Panel> = e
            .estimation_arcsec
            .iter()
            .enumerate()
            .map(|(k, b)| {
                // As for a single run: the y range is the data's, every instant's.
                band_panel(
                    format!("Attitude estimation error about body {}", b.label),
                    "δθ [arcsec]",
                    &e.t_s,
                    b,
                    color(k),
                )
            })
            .collect();
        let runs = e.runs;
        jobs.push(job(
            "mc_estimation_error.png",
            "Monte Carlo: attitude estimation error percentiles over the runs and satellites",
            HEIGHT,
            move |a| {
                draw_time_panels(
                    &heading(
                        a,
                        &format!("{mission}: attitude estimation error over {runs} runs"),
                    )?,
                    t,
                    &panels,
                )
            },
        ));
    }
    jobs
}
