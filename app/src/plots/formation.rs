//! The formation-level figures of a large formation (more than
//! [`boresight_core::scenario::PerSatellite::AUTO_ALL_UP_TO`] satellites), where one line per
//! satellite would be unreadable:
//! * `formation_errors.png`: the pointing error and, with position control, the position
//!   error, as the median, 95th percentile and maximum over the satellites against time (log
//!   scale), from the rows of [`crate::report::formation`];
//! * `formation_histograms.png`: histograms of every satellite's final pointing error and Δv.
//!
//! **Units.** Pointing error \[arcsec\], position error \[m\], Δv [m/s], time \[s\].
//!
//! **Limits.** Histogram bins are equal in width between the smallest and largest value
//! (√n of them, 10 to 60); a quantity equal on every satellite gets one bin.

use super::engine::{
    Area, DrawResult, GREY, HEIGHT, Job, Panel, axis_label, bold_style, color, draw_time_panels,
    err, heading, job, short_number, text_style,
};
use boresight_core::scenario::Scenario;
use boresight_core::sim::SatelliteSummary;
use plotters::prelude::*;

/// The formation figures' jobs (see the module docs).
pub(super) fn formation_jobs<'a>(
    sc: &'a Scenario,
    summaries: &'a [SatelliteSummary],
    rows: &'a [[f64; 8]],
    t: (f64, f64),
) -> Vec<Job<'a>> {
    let spec = sc.mission();
    let mission = spec.name.as_str();
    let n = spec.satellites.len();
    let stat = |title: &str, y_desc: &str, first: usize, threshold: (f64, String)| {
        let mut p = Panel::new(title, y_desc).log();
        for (k, label) in ["median", "95th percentile", "maximum"].iter().enumerate() {
            p.line(
                *label,
                color(k),
                rows.iter().map(|r| (r[0], r[first + k])).collect(),
            );
        }
        p.hlines.push(threshold);
        p.vlines.push((
            spec.maneuver_s,
            format!("end of manoeuvre ({} s)", spec.maneuver_s),
        ));
        p
    };
    let mut panels = vec![stat(
        &format!("Pointing error over the {n} satellites"),
        "pointing error [arcsec]",
        1,
        (
            spec.sim.settle_pointing_arcsec,
            format!(
                "settle threshold {} arcsec",
                spec.sim.settle_pointing_arcsec
            ),
        ),
    )];
    if spec.control.position {
        panels.push(stat(
            &format!("Position tracking error over the {n} satellites"),
            "position error [m]",
            4,
            (
                spec.sim.settle_position_m,
                format!("settle threshold {} m", spec.sim.settle_position_m),
            ),
        ));
    }
    vec![
        job(
            "formation_errors.png",
            "Formation: pointing and position error, median, 95th percentile and maximum over the satellites (log scale)",
            HEIGHT,
            move |a| {
                draw_time_panels(
                    &heading(a, &format!("{mission}: formation errors"))?,
                    t,
                    &panels,
                )
            },
        ),
        job(
            "formation_histograms.png",
            "Formation: histograms of the final pointing error and of the Δv",
            HEIGHT,
            move |a| {
                let root = heading(
                    a,
                    &format!("{mission}: formation of {n} satellites at the end"),
                )?;
                let cells = root.split_evenly((2, 1));
                let pointing: Vec<f64> = summaries
                    .iter()
                    .map(|s| s.final_pointing_error_arcsec)
                    .collect();
                let dv: Vec<f64> = summaries.iter().map(|s| s.delta_v_m_s).collect();
                histogram(
                    &cells[0],
                    "Final pointing error",
                    "final pointing error [arcsec]",
                    &pointing,
                    color(0),
                )?;
                histogram(&cells[1], "Δv spent", "Δv [m/s]", &dv, color(1))
            },
        ),
    ]
}

/// Equal-width bins of the finite `values`: (lower edge, width, counts).
fn bins(values: &[f64]) -> (f64, f64, Vec<usize>) {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if finite.is_empty() {
        return (0.0, 1.0, vec![0]);
    }
    let count = ((finite.len() as f64).sqrt().round() as usize).clamp(10, 60);
    if hi <= lo {
        let width = lo.abs().max(1e-12) * 0.1;
        return (lo - 0.5 * width, width, vec![finite.len()]);
    }
    let width = (hi - lo) / count as f64;
    let mut counts = vec![0; count];
    for v in finite {
        let b = (((v - lo) / width) as usize).min(count - 1);
        counts[b] += 1;
    }
    (lo, width, counts)
}

/// A histogram of `values` on `area`.
fn histogram(area: &Area, title: &str, x_desc: &str, values: &[f64], c: RGBColor) -> DrawResult {
    let (lo, width, counts) = bins(values);
    let hi = lo + width * counts.len() as f64;
    let top = counts.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.1;
    let mut chart = ChartBuilder::on(area)
        .caption(title, bold_style(24.0))
        .margin(12)
        .margin_right(24)
        .x_label_area_size(60)
        .y_label_area_size(110)
        .build_cartesian_2d(lo..hi, 0.0..top)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("satellites")
        .label_style(text_style(18.0))
        .axis_desc_style(text_style(20.0))
        .x_label_formatter(&|v| axis_label(*v, hi - lo))
        .y_label_formatter(&|v| short_number(*v))
        .light_line_style(RGBColor(246, 246, 246))
        .bold_line_style(RGBColor(210, 210, 210))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(counts.iter().enumerate().map(|(k, &n)| {
            let x0 = lo + k as f64 * width;
            Rectangle::new([(x0, 0.0), (x0 + width, n as f64)], c.mix(0.7).filled())
        }))
        .map_err(err)?;
    chart
        .draw_series(counts.iter().enumerate().map(|(k, &n)| {
            let x0 = lo + k as f64 * width;
            Rectangle::new(
                [(x0, 0.0), (x0 + width, n as f64)],
                ShapeStyle::from(&GREY).stroke_width(1),
            )
        }))
        .map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_count_every_value_once() {
        // The truth: counting by hand. 100 values 0..99: 10 bins of 10 each (the largest in
        // the last bin).
        let v: Vec<f64> = (0..100).map(f64::from).collect();
        let (lo, width, counts) = bins(&v);
        assert_eq!(lo, 0.0);
        assert!((width - 9.9).abs() < 1e-12);
        assert_eq!(counts, vec![10; 10]);
        let (_, _, one) = bins(&[2.0, 2.0, f64::NAN]);
        assert_eq!(one, vec![2]);
    }
}
