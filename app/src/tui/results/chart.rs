//! A chart of one error per satellite against time on a log axis, as the results screen draws
//! the pointing and the estimation errors.
//!
//! **Units.** Time in seconds on x; log10 of the error in arcsec on y, labelled in decades.
//! **Limits.** The legend only up to 8 series; at most about 6 decade labels.

use crate::tui::format::{color, panel};
use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::Span;
use ratatui::widgets::{Axis, Chart, Dataset, GraphType, LegendPosition};

/// Draws `series` (one per satellite, named by `names`) over `[0, duration_s]`.
pub fn log_chart(
    frame: &mut Frame,
    area: Rect,
    title: &str,
    series: &[Vec<(f64, f64)>],
    names: &[String],
    duration_s: f64,
) {
    let (lo, hi) = series
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.1), hi.max(p.1))
        });
    let (lo, hi) = if lo.is_finite() {
        (lo.floor(), hi.ceil().max(lo.floor() + 1.0))
    } else {
        (0.0, 1.0)
    };
    let decades = (hi - lo) as usize;
    let stride = decades.div_ceil(6).max(1);
    let y_labels: Vec<Span> = (0..=decades)
        .step_by(stride)
        .map(|k| Span::raw(format!("1e{}", lo as i64 + k as i64)))
        .collect();
    let datasets: Vec<Dataset> = series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            Dataset::default()
                .name(names.get(i).cloned().unwrap_or_default())
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(color(i)))
                .data(s)
        })
        .collect();
    let x_labels = [0.0, duration_s / 2.0, duration_s].map(|t| Span::raw(format!("{t}")));
    let chart = Chart::new(datasets)
        .block(panel(title.to_string(), false))
        .hidden_legend_constraints((Constraint::Ratio(1, 3), Constraint::Ratio(1, 2)))
        .legend_position(if series.len() <= 8 {
            Some(LegendPosition::TopRight)
        } else {
            None
        })
        .x_axis(
            Axis::default()
                .bounds([0.0, duration_s.max(1e-9)])
                .labels(x_labels)
                .style(Style::new().fg(Color::Gray)),
        )
        .y_axis(
            Axis::default()
                .bounds([lo, hi])
                .labels(y_labels)
                .style(Style::new().fg(Color::Gray)),
        );
    frame.render_widget(chart, area);
}
