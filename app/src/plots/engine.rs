//! The chart engine of the plots: panels of time series (lines, shaded bands, filled bars,
//! reference lines) stacked in a column over one time axis, optionally with a zoomed second
//! column, drawn with plotters into an RGB buffer and encoded as PNG ([`encode_png`]). A panel
//! may have a categorical y axis instead (rows labelled by name: a Gantt chart's); the column's
//! y label area then widens for its labels, in every panel, so the time axes stay aligned.
//!
//! **Units.** Pixels for sizes ([`WIDTH`], [`HEIGHT`], [`TALL_HEIGHT`]); the x axis of a time
//! panel is simulated seconds (`time [s]`); each panel's y description names its own unit.
//!
//! **Fonts.** Text is rendered by ab_glyph from DejaVu Sans embedded in the binary (the `dejavu`
//! crate), registered once per process by [`register_fonts`]; no system font or fontconfig is
//! read.
//!
//! **Limits.** Log-scale panels show values at or below zero at the panel's floor (the largest
//! of the smallest positive value and 1e-16 of the largest); a quantity that is zero throughout
//! is drawn on a linear axis; every decade of a log axis is labelled. A linear axis holds all
//! the panel's data (lines, bands and reference lines) unless the panel fixes its range. Lines
//! are clipped to the view (plotters would pull outside points onto the frame).
//!
//! **Legends** are drawn here, not by plotters: a swatch per labelled item in the item's own
//! stroke, dash pattern or fill, in a corner of the plot no line, band or bar passes through (it
//! may cover a stretch of a reference line), else beside the plot (a column's panels then all keep that room, so their
//! time axes stay aligned). Series colours: [`color`] cycles ten; [`palette`] gives as many
//! distinct ones as asked.

use boresight_core::sim::{Sample, SimRecord};
use plotters::coord::Shift;
use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::coord::ranged1d::{
    AsRangedCoord, DefaultFormatting, KeyPointHint, Ranged, ValueFormatter,
};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::sync::OnceLock;

/// Width of every figure \[px\].
pub const WIDTH: u32 = 1600;
/// Height of a one- to three-panel figure \[px\].
pub const HEIGHT: u32 = 1000;
/// Height of the four-panel quaternion figure \[px\].
pub const TALL_HEIGHT: u32 = 1200;

/// A log axis spans at most this ratio below its top (about double precision: a value that
/// small next to the largest is rounding noise, and an exact zero is drawn at the floor).
const LOG_DECADES_FLOOR: f64 = 1e-16;

/// The font family name the plots use.
const FAMILY: &str = "sans-serif";

/// Registers DejaVu Sans (book and bold) under `sans-serif`, once per process. Returns an
/// error message if the embedded data were refused.
pub fn register_fonts() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular())
            .and_then(|_| {
                plotters::style::register_font(FAMILY, FontStyle::Bold, dejavu::sans::bold())
            })
            .map_err(|_| "the embedded DejaVu Sans font could not be loaded".to_string())
    })
    .clone()
}

/// A drawing error, as text.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {file}: {message}")]
pub struct PlotError {
    /// The figure.
    pub file: String,
    /// Why.
    pub message: String,
}

/// Line colours: Tableau 20, its ten strong colours first (one per satellite or series,
/// cycled by [`color`]) and then their light companions (which [`palette`] adds for more than
/// ten series that must all differ).
const COLORS: [RGBColor; 20] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(174, 199, 232),
    RGBColor(255, 187, 120),
    RGBColor(152, 223, 138),
    RGBColor(255, 152, 150),
    RGBColor(197, 176, 213),
    RGBColor(196, 156, 148),
    RGBColor(247, 182, 210),
    RGBColor(199, 199, 199),
    RGBColor(219, 219, 141),
    RGBColor(158, 218, 229),
];

/// How many of [`COLORS`] are the strong ones [`color`] cycles.
const STRONG: usize = 10;

/// The `i`-th strong colour, cycled every ten.
pub(super) fn color(i: usize) -> RGBColor {
    COLORS[i % STRONG]
}

/// `n` distinct colours: the first `n` of [`COLORS`] (the strong ten agree with [`color`]),
/// then hues a golden angle apart at two lightnesses, skipping any colour already taken.
pub(super) fn palette(n: usize) -> Vec<RGBColor> {
    let mut out: Vec<RGBColor> = COLORS.iter().copied().take(n).collect();
    let mut k = 0_u32;
    while out.len() < n {
        let hue = (f64::from(k) * 0.381_966_011_250_105).fract();
        let light = if k.is_multiple_of(2) { 0.35 } else { 0.55 };
        let (r, g, b) = HSLColor(hue, 0.7, light).rgb();
        let c = RGBColor(r, g, b);
        if !out.contains(&c) {
            out.push(c);
        }
        k += 1;
    }
    out
}

pub(super) const GREY: RGBColor = RGBColor(90, 90, 90);

/// One polyline of a panel.
#[derive(Clone)]
pub(super) struct Line {
    pub(super) label: String,
    pub(super) color: RGBColor,
    pub(super) points: Vec<(f64, f64)>,
    pub(super) dashed: bool,
}

/// A shaded band between two curves at the same x.
#[derive(Clone)]
pub(super) struct Band {
    pub(super) label: String,
    pub(super) color: RGBColor,
    pub(super) x: Vec<f64>,
    pub(super) lower: Vec<f64>,
    pub(super) upper: Vec<f64>,
}

/// Shaded time spans across a panel's whole height (a condition that holds over them).
#[derive(Clone)]
pub(super) struct Spans {
    pub(super) label: String,
    pub(super) color: RGBColor,
    /// `(start, end)` times \[s\].
    pub(super) ranges: Vec<(f64, f64)>,
}

/// The spans of consecutive samples at which `on` holds, each from the first such sample's
/// time to the next sample's (or the last sample's, at the end): `times` ascending.
pub(super) fn spans_where(times: &[f64], on: impl Fn(usize) -> bool) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start = None;
    for (k, &t) in times.iter().enumerate() {
        match (on(k), start) {
            (true, None) => start = Some(t),
            (false, Some(a)) => {
                out.push((a, t));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(a), Some(&t)) = (start, times.last()) {
        out.push((a, t));
    }
    out
}

/// Filled bars over time spans, each between two y values (a Gantt chart's rows).
#[derive(Clone)]
pub(super) struct Bars {
    pub(super) label: String,
    pub(super) color: RGBColor,
    /// Filled in the full colour; otherwise light, as a band.
    pub(super) solid: bool,
    /// `(start, end, y_lo, y_hi)`, times \[s\].
    pub(super) rects: Vec<(f64, f64, f64, f64)>,
}

/// A bar's drawn width at least \[px\]: a span shorter than that is widened about its middle.
const MIN_BAR_PX: f64 = 3.0;

/// One chart: its lines, bands, bars and reference marks.
#[derive(Clone)]
pub(super) struct Panel {
    pub(super) title: String,
    pub(super) y_desc: String,
    pub(super) log_y: bool,
    pub(super) lines: Vec<Line>,
    pub(super) bands: Vec<Band>,
    /// Shaded time spans, drawn under everything else.
    pub(super) spans: Vec<Spans>,
    /// Filled bars, drawn over the spans and bands and under the lines.
    pub(super) bars: Vec<Bars>,
    /// Horizontal reference lines (value, label).
    pub(super) hlines: Vec<(f64, String)>,
    /// Vertical reference lines (time, label).
    pub(super) vlines: Vec<(f64, String)>,
    /// A fixed y range; otherwise from the data.
    pub(super) y_range: Option<(f64, f64)>,
    /// The width of the lines \[px\]; otherwise 3, dashed 2.
    pub(super) line_width: Option<u32>,
    /// A categorical y axis: a tick and label at each of these values only (a Gantt chart's
    /// rows), on a linear axis.
    pub(super) y_ticks: Option<Vec<(f64, String)>>,
}

impl Panel {
    pub(super) fn new(title: impl Into<String>, y_desc: impl Into<String>) -> Panel {
        Panel {
            title: title.into(),
            y_desc: y_desc.into(),
            log_y: false,
            lines: Vec::new(),
            bands: Vec::new(),
            spans: Vec::new(),
            bars: Vec::new(),
            hlines: Vec::new(),
            vlines: Vec::new(),
            y_range: None,
            line_width: None,
            y_ticks: None,
        }
    }

    pub(super) fn log(mut self) -> Panel {
        self.log_y = true;
        self
    }

    pub(super) fn line(
        &mut self,
        label: impl Into<String>,
        color: RGBColor,
        points: Vec<(f64, f64)>,
    ) {
        self.push_line(label.into(), color, points, false);
    }

    pub(super) fn dashed(
        &mut self,
        label: impl Into<String>,
        color: RGBColor,
        points: Vec<(f64, f64)>,
    ) {
        self.push_line(label.into(), color, points, true);
    }

    fn push_line(&mut self, label: String, color: RGBColor, points: Vec<(f64, f64)>, dashed: bool) {
        self.lines.push(Line {
            label,
            color,
            points,
            dashed,
        });
    }

    /// Whether the y axis is logarithmic: asked for, and some value is positive (a quantity
    /// that is zero throughout is drawn on a linear axis).
    pub(super) fn is_log(&self) -> bool {
        self.log_y && self.y_ticks.is_none() && self.y_values().any(|v| v > 0.0)
    }

    /// The y values the range is taken from.
    fn y_values(&self) -> impl Iterator<Item = f64> + '_ {
        self.lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.1))
            .chain(
                self.bands
                    .iter()
                    .flat_map(|b| b.lower.iter().chain(&b.upper).copied()),
            )
            .chain(
                self.bars
                    .iter()
                    .flat_map(|b| b.rects.iter().flat_map(|r| [r.2, r.3])),
            )
            .chain(self.hlines.iter().map(|h| h.0))
            .filter(|v| v.is_finite())
    }

    /// The y range: the data's, padded by 5 %; for a log axis, whole decades around the
    /// positive values, at most [`LOG_DECADES_FLOOR`] below the largest.
    pub(super) fn range(&self) -> (f64, f64) {
        if let Some(r) = self.y_range {
            return r;
        }
        if self.is_log() {
            // is_log: some value is positive.
            let max = self.y_values().fold(0.0_f64, f64::max);
            let min = self
                .y_values()
                .filter(|v| *v > 0.0)
                .fold(f64::INFINITY, f64::min)
                .max(max * LOG_DECADES_FLOOR);
            // The decades round the data out (a bound computed a rounding off a power of ten
            // steps one further); headroom: a value on a decade (a threshold line) stays off
            // the frame.
            let mut k_lo = min.log10().floor() as i32;
            if decade(k_lo) > min {
                k_lo -= 1;
            }
            let mut k_hi = (2.0 * max).log10().ceil() as i32;
            if decade(k_hi) < 2.0 * max {
                k_hi += 1;
            }
            (decade(k_lo), decade(k_hi.max(k_lo + 1)))
        } else {
            let (lo, hi) = self
                .y_values()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            if !lo.is_finite() {
                return (-1.0, 1.0);
            }
            let span = hi - lo;
            let pad = if span > 0.0 {
                0.05 * span
            } else {
                0.5 * lo.abs().max(1e-12)
            };
            (lo - pad, hi + pad)
        }
    }
}

pub(super) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
pub(super) type DrawResult = Result<(), String>;

pub(super) fn text_style(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

pub(super) fn bold_style(size: f64) -> TextStyle<'static> {
    (FAMILY, size, FontStyle::Bold).into_font().color(&BLACK)
}

pub(super) fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Six significant digits, trailing zeros dropped; scientific notation below 1e-3 and from
/// 1e6 on (`9000`, `0.0271`, `6.424e-8`).
pub fn short_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 {
            "0".to_string()
        } else {
            v.to_string()
        };
    }
    let e = format!("{v:.5e}");
    let (mantissa, exp) = e.split_once('e').unwrap_or((&e, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let trim = |s: &str| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s.to_string()
        }
    };
    if (-3..6).contains(&exp) {
        trim(&format!("{v:.*}", (5 - exp).max(0) as usize))
    } else {
        format!("{}e{exp}", trim(mantissa))
    }
}

/// A linear axis's tick label: rounding noise at zero (|v| below 1e-9 of the axis span) is 0.
pub(super) fn axis_label(v: f64, span: f64) -> String {
    if v.abs() < 1e-9 * span.abs() {
        "0".to_string()
    } else {
        short_number(v)
    }
}

/// Tick labels of a log axis: plain from 0.01 to 1000, `1e5` style beyond.
fn log_tick_label(v: f64) -> String {
    if (1e-2..=1e3).contains(&v.abs()) {
        return short_number(v);
    }
    // Three significant digits, trailing zeros of the mantissa dropped: 9.999999998e-3 → 1e-2.
    let s = format!("{v:.2e}");
    match s.split_once('e') {
        Some((m, e)) => {
            let m = m.trim_end_matches('0').trim_end_matches('.');
            format!("{m}e{e}")
        }
        None => s,
    }
}

/// A stroke's dash pattern: `on` pixels drawn, then `off` blank, repeated along the line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Dash {
    pub(super) on: u32,
    pub(super) off: u32,
}

/// A dashed series line (a commanded attitude, a reference curve, a failed thruster).
const LINE_DASH: Dash = Dash { on: 12, off: 8 };
/// A horizontal reference line (a threshold, a limit).
const HLINE_DASH: Dash = Dash { on: 10, off: 6 };
/// A vertical reference line (an event's time): dotted.
const VLINE_DASH: Dash = Dash { on: 4, off: 6 };

/// How a series line is stroked: its width (the panel's, else 3 px, dashed 2 px) and dash.
fn line_stroke(p: &Panel, l: &Line) -> (ShapeStyle, Option<Dash>) {
    let width = p.line_width.unwrap_or(if l.dashed { 2 } else { 3 });
    (
        ShapeStyle::from(&l.color).stroke_width(width),
        l.dashed.then_some(LINE_DASH),
    )
}

/// How a horizontal reference line is stroked.
fn hline_stroke() -> (ShapeStyle, Option<Dash>) {
    (ShapeStyle::from(&GREY).stroke_width(2), Some(HLINE_DASH))
}

/// How a vertical reference line is stroked.
fn vline_stroke() -> (ShapeStyle, Option<Dash>) {
    (
        ShapeStyle::from(&GREY.mix(0.7)).stroke_width(2),
        Some(VLINE_DASH),
    )
}

/// A band's fill.
fn band_fill(c: RGBColor) -> ShapeStyle {
    c.mix(0.25).filled()
}

/// A span's shading.
fn span_fill(c: RGBColor) -> ShapeStyle {
    c.mix(0.18).filled()
}

/// A bar's fill: its colour, or light as a band's.
fn bar_fill(b: &Bars) -> ShapeStyle {
    if b.solid {
        b.color.filled()
    } else {
        band_fill(b.color)
    }
}

/// What a legend entry shows before its label.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Swatch {
    /// A stroke in the series' style and dash pattern (`None`: solid).
    Stroke(ShapeStyle, Option<Dash>),
    /// A box filled as the band or span is.
    Fill(ShapeStyle),
}

/// The legend's text size \[px\].
const LEGEND_FONT: f64 = 18.0;
/// The length of a swatch \[px\]: two dashes of the longest pattern.
const SWATCH_W: i32 = 40;
/// The room between the legend's frame and its content \[px\].
const LEGEND_PAD: i32 = 10;
/// The room between the legend and the plot's frame, and the data it must keep clear of \[px\].
const LEGEND_GAP: i32 = 10;
/// The legend's frame.
const LEGEND_BORDER: RGBColor = RGBColor(160, 160, 160);

/// A pixel rectangle of the canvas, `x0 ≤ x < x1`, `y0 ≤ y < y1`, y down.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Rect {
    pub(super) x0: i32,
    pub(super) y0: i32,
    pub(super) x1: i32,
    pub(super) y1: i32,
}

impl Rect {
    fn intersects(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
}

/// A panel's legend: each labelled item in drawing order (spans, bands, bars, reference
/// lines, series) with its swatch, and the box's size.
struct Legend {
    entries: Vec<(String, Swatch)>,
    w: i32,
    h: i32,
    row: i32,
}

/// The legend of `p` over the time axis `t`, measured with the font on `area`; `None` without
/// labelled items.
fn legend_of(area: &Area, p: &Panel, t: (f64, f64)) -> Result<Option<Legend>, String> {
    let mut entries = Vec::new();
    for sp in p.spans.iter().filter(|s| !s.label.is_empty()) {
        if sp.ranges.iter().any(|&(a, b)| b.min(t.1) > a.max(t.0)) {
            entries.push((sp.label.clone(), Swatch::Fill(span_fill(sp.color))));
        }
    }
    for b in p.bands.iter().filter(|b| !b.label.is_empty()) {
        entries.push((b.label.clone(), Swatch::Fill(band_fill(b.color))));
    }
    for b in p.bars.iter().filter(|b| !b.label.is_empty()) {
        entries.push((b.label.clone(), Swatch::Fill(bar_fill(b))));
    }
    for (_, label) in p.hlines.iter().filter(|h| !h.1.is_empty()) {
        let (s, d) = hline_stroke();
        entries.push((label.clone(), Swatch::Stroke(s, d)));
    }
    for (_, label) in p.vlines.iter().filter(|v| v.0 > t.0 && v.0 < t.1) {
        let (s, d) = vline_stroke();
        entries.push((label.clone(), Swatch::Stroke(s, d)));
    }
    for l in p.lines.iter().filter(|l| !l.label.is_empty()) {
        let (s, d) = line_stroke(p, l);
        entries.push((l.label.clone(), Swatch::Stroke(s, d)));
    }
    if entries.is_empty() {
        return Ok(None);
    }
    let style = text_style(LEGEND_FONT);
    let mut text_w = 0;
    for (label, _) in &entries {
        text_w = text_w.max(area.estimate_text_size(label, &style).map_err(err)?.0 as i32);
    }
    let row = area.estimate_text_size("Ag", &style).map_err(err)?.1 as i32 + 6;
    Ok(Some(Legend {
        w: 2 * LEGEND_PAD + SWATCH_W + 8 + text_w,
        h: 2 * LEGEND_PAD + row * entries.len() as i32,
        row,
        entries,
    }))
}

/// The data a legend must not cover, as pixel polylines in `plot` for the y range `y`
/// (log-scaled for a log panel): the panel's lines, and each band's edges and its fill as one
/// vertical stroke per sample. A value at or below a log axis's floor is at the floor, as
/// drawn. Reference lines are not among them (they cross the whole plot; a legend hides only
/// a stretch of one), nor are the shaded spans (the whole height).
fn drawn_polylines(p: &Panel, t: (f64, f64), y: (f64, f64), plot: Rect) -> Vec<Vec<(f64, f64)>> {
    let px = to_pixels(p, t, y, plot);
    let mut out: Vec<Vec<(f64, f64)>> = p
        .lines
        .iter()
        .map(|l| l.points.iter().map(|&(x, v)| px(x, v)).collect())
        .collect();
    for b in &p.bands {
        out.push(b.x.iter().zip(&b.upper).map(|(&x, &v)| px(x, v)).collect());
        out.push(b.x.iter().zip(&b.lower).map(|(&x, &v)| px(x, v)).collect());
        out.extend(
            b.x.iter()
                .zip(b.lower.iter().zip(&b.upper))
                .map(|(&x, (&l, &u))| vec![px(x, l), px(x, u)]),
        );
    }
    out
}

/// The pixel position in `plot` of a point `(x, v)` of panel `p` for the time axis `t` and
/// the y range `y` (log-scaled for a log panel; a value at or below a log axis's floor is at
/// the floor, as drawn).
fn to_pixels(
    p: &Panel,
    t: (f64, f64),
    y: (f64, f64),
    plot: Rect,
) -> impl Fn(f64, f64) -> (f64, f64) {
    let log = p.is_log();
    move |x: f64, v: f64| {
        let fy = if log {
            (v.max(y.0).ln() - y.0.ln()) / (y.1.ln() - y.0.ln())
        } else {
            (v - y.0) / (y.1 - y.0)
        };
        (
            f64::from(plot.x0) + (x - t.0) / (t.1 - t.0) * f64::from(plot.x1 - 1 - plot.x0),
            f64::from(plot.y1 - 1) - fy * f64::from(plot.y1 - 1 - plot.y0),
        )
    }
}

/// The bars of `p` a legend must not cover, as pixel rectangles in `plot` (see
/// [`drawn_polylines`]; a bar wholly around a legend crosses none of its edges).
fn drawn_boxes(p: &Panel, t: (f64, f64), y: (f64, f64), plot: Rect) -> Vec<Rect> {
    let px = to_pixels(p, t, y, plot);
    p.bars
        .iter()
        .flat_map(|b| b.rects.iter())
        .filter(|r| r.1.min(t.1) > r.0.max(t.0))
        .map(|&(a, b, lo, hi)| {
            let (p0, p1) = (px(a.max(t.0), lo), px(b.min(t.1), hi));
            Rect {
                x0: p0.0.min(p1.0).floor() as i32,
                y0: p0.1.min(p1.1).floor() as i32,
                x1: p0.0.max(p1.0).ceil() as i32 + 1,
                y1: p0.1.max(p1.1).ceil() as i32 + 1,
            }
        })
        .collect()
}

/// Whether any of `polylines` passes through `r`.
fn crosses(polylines: &[Vec<(f64, f64)>], r: Rect) -> bool {
    let view = [
        f64::from(r.x0),
        f64::from(r.x1),
        f64::from(r.y0),
        f64::from(r.y1),
    ];
    let finite = |q: &(f64, f64)| q.0.is_finite() && q.1.is_finite();
    let inside =
        |q: &(f64, f64)| q.0 >= view[0] && q.0 <= view[1] && q.1 >= view[2] && q.1 <= view[3];
    polylines.iter().any(|l| {
        (l.len() == 1 && finite(&l[0]) && inside(&l[0]))
            || l.windows(2)
                .any(|w| finite(&w[0]) && finite(&w[1]) && clip_segment(w[0], w[1], view).is_some())
    })
}

/// Where a legend `w × h` goes in `plot`: the first corner (upper right, lower right, upper
/// left, lower left), [`LEGEND_GAP`] inside the frame, whose box, widened by the gap, none of
/// `polylines` ([`drawn_polylines`]) crosses and none of `boxes` ([`drawn_boxes`]) meets;
/// `None` if there is none (or the box does not fit).
fn free_corner(
    polylines: &[Vec<(f64, f64)>],
    boxes: &[Rect],
    plot: Rect,
    w: i32,
    h: i32,
) -> Option<Rect> {
    let g = LEGEND_GAP;
    if w + 2 * g > plot.x1 - plot.x0 || h + 2 * g > plot.y1 - plot.y0 {
        return None;
    }
    let (left, right) = (plot.x0 + g, plot.x1 - g - w);
    let (top, bottom) = (plot.y0 + g, plot.y1 - g - h);
    [(right, top), (right, bottom), (left, top), (left, bottom)]
        .into_iter()
        .map(|(x, y)| Rect {
            x0: x,
            y0: y,
            x1: x + w,
            y1: y + h,
        })
        .find(|r| {
            let wide = Rect {
                x0: r.x0 - g,
                y0: r.y0 - g,
                x1: r.x1 + g,
                y1: r.y1 + g,
            };
            !crosses(polylines, wide) && !boxes.iter().any(|b| b.intersects(&wide))
        })
}

/// The room a panel keeps on the right of its plot for a legend outside it \[px\].
fn outside_room(w: i32) -> i32 {
    w + 2 * LEGEND_GAP
}

/// A legend beside `plot` (in the room [`outside_room`] kept on its right), top-aligned.
fn outside_spot(plot: Rect, w: i32, h: i32) -> Rect {
    let x0 = plot.x1 + 2 * LEGEND_GAP;
    Rect {
        x0,
        y0: plot.y0,
        x1: x0 + w,
        y1: plot.y0 + h,
    }
}

/// The pieces `[a, b)` drawn of a stroke `len` px long with `dash` (`None`: all of it).
fn dash_pieces(len: i32, dash: Option<Dash>) -> Vec<(i32, i32)> {
    let Some(d) = dash else {
        return vec![(0, len)];
    };
    let (on, period) = (d.on as i32, (d.on + d.off).max(1) as i32);
    (0..len)
        .step_by(period as usize)
        .map(|a| (a, (a + on).min(len)))
        .collect()
}

/// Draws `legend` at `at` (canvas pixels) on `area`: a frame, then per entry its swatch and
/// label.
fn draw_legend(area: &Area, legend: &Legend, at: Rect) -> DrawResult {
    let (bx, by) = area.get_base_pixel();
    let rel = |x: i32, y: i32| (x - bx, y - by);
    let corners = [rel(at.x0, at.y0), rel(at.x1, at.y1)];
    area.draw(&Rectangle::new(corners, WHITE.mix(0.85).filled()))
        .map_err(err)?;
    area.draw(&Rectangle::new(corners, ShapeStyle::from(&LEGEND_BORDER)))
        .map_err(err)?;
    let text = text_style(LEGEND_FONT).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, (label, swatch)) in legend.entries.iter().enumerate() {
        let x = at.x0 + LEGEND_PAD;
        let y = at.y0 + LEGEND_PAD + legend.row * k as i32 + legend.row / 2;
        match *swatch {
            Swatch::Fill(style) => area
                .draw(&Rectangle::new(
                    [rel(x, y - 7), rel(x + SWATCH_W, y + 7)],
                    style,
                ))
                .map_err(err)?,
            Swatch::Stroke(style, dash) => {
                for (a, b) in dash_pieces(SWATCH_W, dash) {
                    area.draw(&PathElement::new([rel(x + a, y), rel(x + b, y)], style))
                        .map_err(err)?;
                }
            }
        }
        area.draw(&Text::new(
            label.as_str(),
            rel(x + SWATCH_W + 8, y),
            text.clone(),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// The double nearest 10^k.
fn decade(k: i32) -> f64 {
    format!("1e{k}").parse().unwrap_or(f64::NAN)
}

/// Every power of ten in `[lo, hi]` (0 < lo ≤ hi; a bound within rounding of one counts).
pub(super) fn decades(lo: f64, hi: f64) -> Vec<f64> {
    let tol = 1e-9;
    let (a, b) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (a..=b)
        .map(decade)
        .filter(|d| *d >= lo * (1.0 - tol) && *d <= hi * (1.0 + tol))
        .collect()
}

/// A log axis over `[lo, hi]` with a labelled tick at every decade (plotters' own ticks skip
/// the lowest when `lo` is a power of ten, and decades when there are many) and the light
/// grid at 2–9 times each.
fn log_axis(lo: f64, hi: f64) -> WithKeyPoints<LogCoord<f64>> {
    let minor: Vec<f64> = decades(lo / 10.0, hi)
        .iter()
        .flat_map(|d| (2..10).map(move |m| f64::from(m) * d))
        .filter(|v| *v > lo && *v < hi)
        .collect();
    (lo..hi)
        .log_scale()
        .with_key_points(decades(lo, hi))
        .with_light_points(minor)
}

/// A categorical y axis: linear over `range`, a bold tick at each of `rows` and no light
/// ones (plotters' `WithKeyPoints` over a linear `f64` axis has no value formatter).
struct RowAxis {
    range: RangedCoordf64,
    rows: Vec<f64>,
}

impl Ranged for RowAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.range.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.rows.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.range.range()
    }
}

/// Renders `panels` stacked in one column, sharing the time axis `[t0, t1]`.
pub(super) fn draw_time_panels(area: &Area, t: (f64, f64), panels: &[Panel]) -> DrawResult {
    draw_column(area, t, panels, true)
}

/// As [`draw_time_panels`], with a second column beside it showing `[t.0, zoom_end]` (the
/// slew and settling, which the whole run squeezes into a few pixels), without legends.
pub(super) fn draw_zoomed_panels(
    area: &Area,
    t: (f64, f64),
    zoom_end: f64,
    panels: &[Panel],
) -> DrawResult {
    if zoom_end >= 0.5 * t.1 {
        return draw_time_panels(area, t, panels);
    }
    let (w, _) = area.dim_in_pixel();
    let (left, right) = area.split_horizontally((w as f64 * 0.64) as u32);
    draw_column(&left, t, panels, true)?;
    let zoomed: Vec<Panel> = panels
        .iter()
        .map(|p| {
            let mut z = p.clone();
            z.title = format!("first {} s", short_number(zoom_end));
            z.y_range = Some(p.range());
            z
        })
        .collect();
    draw_column(&right, (t.0, zoom_end), &zoomed, false)
}

/// The zoom of [`draw_zoomed_panels`]: three times the latest settle time (all satellites
/// settled), or the first tenth of the run.
pub(super) fn zoom_end(record: &SimRecord, t: (f64, f64)) -> f64 {
    let settled: Option<Vec<f64>> = record.summaries.iter().map(|s| s.settle_time_s).collect();
    match settled {
        Some(v) if !v.is_empty() => (3.0 * v.iter().fold(0.0_f64, |a, b| a.max(*b))).max(60.0),
        _ => 0.1 * t.1,
    }
}

/// How one panel of a column is laid out.
struct Layout {
    /// Whether the time axis description goes under it (the column's last panel).
    last: bool,
    /// The room kept on the right of the plot for legends outside it \[px\].
    room: i32,
    /// The y label area's width, the column's widest \[px\] ([`y_label_room`]).
    labels: i32,
    /// The legend and where it goes (canvas pixels).
    legend: Option<(Legend, Rect)>,
}

/// The width of a panel's y label area \[px\]: its tick labels and axis description (a
/// column with a categorical axis's longer labels widens it for every panel, so the time axes
/// stay aligned).
const Y_LABELS: i32 = 110;

/// The room a categorical axis keeps beside its labels' text \[px\]: the tick and the gap,
/// and the axis description's column if it has one.
const TICK_ROOM: i32 = 20;
const DESC_ROOM: i32 = 36;

/// The y label area `p` needs on `area`: [`Y_LABELS`], or wider for its categorical labels.
fn y_label_room(area: &Area, p: &Panel) -> Result<i32, String> {
    let Some(ticks) = &p.y_ticks else {
        return Ok(Y_LABELS);
    };
    let style = text_style(18.0);
    let mut text_w = 0;
    for (_, label) in ticks {
        text_w = text_w.max(area.estimate_text_size(label, &style).map_err(err)?.0 as i32);
    }
    let desc = if p.y_desc.is_empty() { 0 } else { DESC_ROOM };
    Ok(Y_LABELS.max(text_w + TICK_ROOM + desc))
}

/// The chart of a panel on `area` (below its title): the label areas (`labels` \[px\] wide
/// for the y axis), and `room` \[px\] kept on the right.
fn chart_builder<'a, 'b>(
    area: &'a Area<'b>,
    last: bool,
    room: i32,
    labels: i32,
) -> ChartBuilder<'a, 'b, BitMapBackend<'b>> {
    let mut b = ChartBuilder::on(area);
    b.margin_right(room.max(0) as u32)
        .x_label_area_size(if last { 60 } else { 36 })
        .y_label_area_size(labels.max(0) as u32);
    b
}

/// The plot (the area inside the axes) of [`chart_builder`]'s chart, in canvas pixels.
fn plot_rect(area: &Area, last: bool, room: i32, labels: i32) -> Result<Rect, String> {
    let chart = chart_builder(area, last, room, labels)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(err)?;
    let (x, y) = chart.plotting_area().get_pixel_range();
    Ok(Rect {
        x0: x.start,
        y0: y.start,
        x1: x.end,
        y1: y.end,
    })
}

/// The layout of a column: each panel's area below its title (drawn here), and where its
/// legend goes. A legend goes to a corner of its plot that the data leave free; when some
/// panel has none, every panel of the column keeps the widest legend's room on the right (so
/// the time axes stay aligned), and a legend without a free corner of its narrower plot goes
/// into that room, outside the plot.
fn column_layout<'b>(
    area: &Area<'b>,
    t: (f64, f64),
    panels: &[Panel],
    legend: bool,
) -> Result<Vec<(Area<'b>, Layout)>, String> {
    let areas = area.split_evenly((panels.len(), 1));
    let mut out = Vec::new();
    for (i, (a, p)) in areas.into_iter().zip(panels).enumerate() {
        let mut inner = a.margin(12, 12, 12, 24);
        if !p.title.is_empty() {
            inner = inner.titled(&p.title, bold_style(24.0)).map_err(err)?;
        }
        let key = if legend {
            legend_of(&inner, p, t)?
        } else {
            None
        };
        out.push((inner, i + 1 == panels.len(), key));
    }
    let mut labels = Y_LABELS;
    for ((inner, _, _), p) in out.iter().zip(panels) {
        labels = labels.max(y_label_room(inner, p)?);
    }
    let spots = |room: i32| -> Result<Vec<(Rect, Option<Rect>)>, String> {
        out.iter()
            .zip(panels)
            .map(|((inner, last, key), p)| {
                let plot = plot_rect(inner, *last, room, labels)?;
                let spot = key.as_ref().and_then(|k| {
                    let y = p.range();
                    let (lines, boxes) =
                        (drawn_polylines(p, t, y, plot), drawn_boxes(p, t, y, plot));
                    free_corner(&lines, &boxes, plot, k.w, k.h)
                });
                Ok((plot, spot))
            })
            .collect()
    };
    let mut room = 0;
    let mut placed = spots(0)?;
    let crowded = |placed: &[(Rect, Option<Rect>)]| {
        out.iter()
            .zip(placed)
            .any(|((_, _, key), (_, spot))| key.is_some() && spot.is_none())
    };
    if crowded(&placed) {
        room = out
            .iter()
            .filter_map(|(_, _, key)| key.as_ref().map(|k| outside_room(k.w)))
            .max()
            .unwrap_or(0);
        placed = spots(room)?;
    }
    Ok(out
        .into_iter()
        .zip(placed)
        .map(|((inner, last, key), (plot, spot))| {
            let legend = key.map(|k| {
                let at = spot.unwrap_or_else(|| outside_spot(plot, k.w, k.h));
                (k, at)
            });
            (
                inner,
                Layout {
                    last,
                    room,
                    labels,
                    legend,
                },
            )
        })
        .collect())
}

fn draw_column(area: &Area, t: (f64, f64), panels: &[Panel], legend: bool) -> DrawResult {
    for ((inner, layout), p) in column_layout(area, t, panels, legend)?.iter().zip(panels) {
        let (lo, hi) = p.range();
        if let Some(ticks) = &p.y_ticks {
            let axis = RowAxis {
                range: (lo..hi).into(),
                rows: ticks.iter().map(|r| r.0).collect(),
            };
            draw_panel(inner, p, t, axis, (lo, hi), layout)?;
        } else if p.is_log() {
            draw_panel(inner, p, t, log_axis(lo, hi), (lo, hi), layout)?;
        } else {
            draw_panel(inner, p, t, lo..hi, (lo, hi), layout)?;
        }
        if let Some((key, at)) = &layout.legend {
            draw_legend(inner, key, *at)?;
        }
    }
    Ok(())
}

/// One panel on `area` (below its title): `y` is the y axis built from `(y_lo, y_hi)`.
fn draw_panel<Y>(
    area: &Area,
    p: &Panel,
    t: (f64, f64),
    y: Y,
    (y_lo, y_hi): (f64, f64),
    layout: &Layout,
) -> DrawResult
where
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let log = p.is_log();
    let floor = |v: f64| if log { v.max(y_lo) } else { v };
    let y_label = |v: &f64| {
        if let Some(ticks) = &p.y_ticks {
            let near = |r: &&(f64, String)| (r.0 - *v).abs() <= 1e-9 * (y_hi - y_lo).abs();
            ticks
                .iter()
                .find(near)
                .map(|r| r.1.clone())
                .unwrap_or_default()
        } else if log {
            log_tick_label(*v)
        } else {
            axis_label(*v, y_hi - y_lo)
        }
    };
    let mut chart = chart_builder(area, layout.last, layout.room, layout.labels)
        .build_cartesian_2d(t.0..t.1, y)
        .map_err(err)?;
    // Every decade of a log axis is labelled: the labels shrink (to 10 px) to fit many.
    let y_font = if log {
        let (_, px) = chart.plotting_area().get_pixel_range();
        let per = f64::from(px.end - px.start) / (decades(y_lo, y_hi).len().max(2) - 1) as f64;
        (0.9 * per).clamp(10.0, 18.0)
    } else {
        18.0
    };
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(p.y_desc.as_str())
        .label_style(text_style(18.0))
        .y_label_style(text_style(y_font))
        .axis_desc_style(text_style(20.0))
        .x_label_formatter(&|v| short_number(*v))
        .y_label_formatter(&y_label)
        .light_line_style(RGBColor(246, 246, 246))
        .bold_line_style(RGBColor(210, 210, 210));
    if layout.last {
        mesh.x_desc("time [s]");
    }
    mesh.draw().map_err(err)?;
    for sp in &p.spans {
        let fill = span_fill(sp.color);
        let visible = sp
            .ranges
            .iter()
            .map(|&(a, b)| (a.max(t.0), b.min(t.1)))
            .filter(|(a, b)| b > a);
        chart
            .draw_series(visible.map(|(a, b)| Rectangle::new([(a, y_lo), (b, y_hi)], fill)))
            .map_err(err)?;
    }
    for b in &p.bands {
        let mut poly: Vec<(f64, f64)> =
            b.x.iter()
                .zip(&b.upper)
                .map(|(x, u)| (*x, floor(*u)))
                .collect();
        poly.extend(b.x.iter().zip(&b.lower).rev().map(|(x, l)| (*x, floor(*l))));
        chart
            .draw_series(std::iter::once(Polygon::new(poly, band_fill(b.color))))
            .map_err(err)?;
    }
    // Bars cut to the view, and at least MIN_BAR_PX wide (a short one about its middle).
    let min_w = {
        let (px, _) = chart.plotting_area().get_pixel_range();
        MIN_BAR_PX * (t.1 - t.0) / f64::from((px.end - px.start).max(1))
    };
    for b in &p.bars {
        let visible = b
            .rects
            .iter()
            .map(|&(a, e, lo, hi)| {
                let widen = 0.5 * (min_w - (e - a)).max(0.0);
                (
                    (a - widen).max(t.0),
                    (e + widen).min(t.1),
                    floor(lo).max(y_lo),
                    hi.min(y_hi),
                )
            })
            .filter(|&(a, e, lo, hi)| e > a && hi > lo);
        let fill = bar_fill(b);
        chart
            .draw_series(visible.map(|(a, e, lo, hi)| Rectangle::new([(a, lo), (e, hi)], fill)))
            .map_err(err)?;
    }
    let mut stroke = |pts: Vec<(f64, f64)>, (style, dash): (ShapeStyle, Option<Dash>)| {
        match dash {
            Some(d) => chart.draw_series(DashedLineSeries::new(pts, d.on, d.off, style)),
            None => chart.draw_series(LineSeries::new(pts, style)),
        }
        .map(|_| ())
        .map_err(err)
    };
    for (v, _) in &p.hlines {
        stroke(vec![(t.0, *v), (t.1, *v)], hline_stroke())?;
    }
    for (v, _) in p.vlines.iter().filter(|v| v.0 > t.0 && v.0 < t.1) {
        stroke(vec![(*v, y_lo), (*v, y_hi)], vline_stroke())?;
    }
    // plotters pulls points outside the ranges onto the frame, which would draw false
    // edges: lines are clipped to the view here (in log space for a log axis).
    let to_axis = |v: f64| if log { v.ln() } else { v };
    let from_axis = |v: f64| if log { v.exp() } else { v };
    let view = [t.0, t.1, to_axis(y_lo), to_axis(y_hi)];
    for l in &p.lines {
        let axis_pts: Vec<(f64, f64)> = l
            .points
            .iter()
            .map(|(x, v)| (*x, to_axis(floor(*v))))
            .collect();
        for piece in clip_polyline(&axis_pts, view) {
            let pts = piece.iter().map(|(x, v)| (*x, from_axis(*v))).collect();
            stroke(pts, line_stroke(p, l))?;
        }
    }
    Ok(())
}

/// Clips segment `a`–`b` to the box `[x0, x1, y0, y1]` (Liang–Barsky); `None` if it misses.
fn clip_segment(a: (f64, f64), b: (f64, f64), view: [f64; 4]) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dx, a.0 - view[0]),
        (dx, view[1] - a.0),
        (-dy, a.1 - view[2]),
        (dy, view[3] - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    Some((at(t0), at(t1)))
}

/// The parts of a polyline inside `view`, each a polyline of its own (a lone point inside
/// counts as a part).
pub(super) fn clip_polyline(points: &[(f64, f64)], view: [f64; 4]) -> Vec<Vec<(f64, f64)>> {
    let inside =
        |p: &(f64, f64)| p.0 >= view[0] && p.0 <= view[1] && p.1 >= view[2] && p.1 <= view[3];
    if points.len() == 1 {
        return if inside(&points[0]) {
            vec![points.to_vec()]
        } else {
            Vec::new()
        };
    }
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for w in points.windows(2) {
        match clip_segment(w[0], w[1], view) {
            Some((a, b)) => {
                if !(open && a == w[0]) {
                    out.push(vec![a]);
                }
                if let Some(piece) = out.last_mut() {
                    piece.push(b);
                }
                open = b == w[1];
            }
            None => open = false,
        }
    }
    out
}

/// Draws into a fresh RGB buffer of `w × h` and encodes it as PNG.
#[cfg(test)]
pub(super) fn render(
    file: &str,
    w: u32,
    h: u32,
    draw: impl FnOnce(&Area) -> DrawResult,
) -> Result<Vec<u8>, PlotError> {
    render_on(&mut Vec::new(), file, w, h, draw)
}

/// Draws into `canvas`, made a white RGB buffer of `w × h` (`w·h·3` bytes; its allocation is
/// kept for the caller's next figure), and encodes it as PNG.
pub(super) fn render_on(
    canvas: &mut Vec<u8>,
    file: &str,
    w: u32,
    h: u32,
    draw: impl FnOnce(&Area) -> DrawResult,
) -> Result<Vec<u8>, PlotError> {
    let fail = |message: String| PlotError {
        file: file.to_string(),
        message,
    };
    register_fonts().map_err(fail)?;
    // A white canvas: no fill needed.
    canvas.clear();
    canvas.resize((w * h * 3) as usize, 255);
    {
        let root = BitMapBackend::with_buffer(canvas, (w, h)).into_drawing_area();
        draw(&root).map_err(fail)?;
        root.present().map_err(|e| fail(err(e)))?;
    }
    encode_png(canvas, w, h).map_err(|e| fail(e.to_string()))
}

/// PNG encoding of an 8-bit RGB buffer: each row filtered against the one above (`Up`: a plot
/// is mostly white, with horizontal text and grid lines) and deflated at level 1 by zlib-rs
/// (flate2's `zlib-rs` backend, selected in the manifest). On the patent's estimated mission's
/// 17 figures this encodes in about half the time of miniz_oxide's level 1 (files 2.9 MB against
/// 2.7 MB in all), and faster than fdeflate's adaptive filtering with files 2.4 times smaller;
/// `Up` is both faster and smaller than the other filters, adaptive included, on these plots.
pub fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, png::EncodingError> {
    // Room for a typical plot (about a thirtieth of the raw pixels) without regrowing.
    let mut out = Vec::with_capacity(rgb.len() / 16);
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_deflate_compression(png::DeflateCompression::Level(1));
        enc.set_filter(png::Filter::Up);
        let mut writer = enc.write_header()?;
        writer.write_image_data(rgb)?;
        writer.finish()?;
    }
    Ok(out)
}

/// A figure title with the figure's subject and the mission name: 28 px, smaller (down to
/// 14 px) when a long mission name would not fit the width.
pub(super) fn heading<'b>(area: &Area<'b>, text: &str) -> Result<Area<'b>, String> {
    let room = f64::from(area.dim_in_pixel().0) - 40.0;
    let mut size = 28.0;
    while size > 14.0 {
        match area.estimate_text_size(text, &bold_style(size)) {
            Ok((w, _)) if f64::from(w) > room => size -= 1.0,
            _ => break,
        }
    }
    area.titled(text, bold_style(size)).map_err(err)
}

pub(super) fn series_of(s: &[Sample], f: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    s.iter().map(|x| (x.t_s, f(x))).collect()
}

/// The time axis of the figures: from 0 to the last stored sample of `record` (1 s if none).
pub fn time_span(record: &SimRecord) -> (f64, f64) {
    let end = record
        .series
        .iter()
        .filter_map(|s| s.last())
        .map(|s| s.t_s)
        .fold(0.0_f64, f64::max);
    (0.0, if end > 0.0 { end } else { 1.0 })
}

pub(super) type DrawFn<'a> = Box<dyn Fn(&Area) -> DrawResult + Send + Sync + 'a>;

pub(super) struct Job<'a> {
    pub(super) file: String,
    pub(super) title: String,
    pub(super) height: u32,
    pub(super) draw: DrawFn<'a>,
}

pub(super) fn job<'a>(
    file: impl Into<String>,
    title: impl Into<String>,
    height: u32,
    draw: impl Fn(&Area) -> DrawResult + Send + Sync + 'a,
) -> Job<'a> {
    Job {
        file: file.into(),
        title: title.into(),
        height,
        draw: Box::new(draw),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polylines_are_clipped_to_the_view() {
        // Truth: the crossings of y = 1 by the segments (0,0)–(1,2) and (2,2)–(3,0), worked
        // by hand, and a polyline wholly inside left as it is.
        let view = [0.0, 3.0, -1.0, 1.0];
        let parts = clip_polyline(&[(0.0, 0.0), (1.0, 2.0), (2.0, 2.0), (3.0, 0.0)], view);
        assert_eq!(
            parts,
            vec![vec![(0.0, 0.0), (0.5, 1.0)], vec![(2.5, 1.0), (3.0, 0.0)]]
        );
        let inside = vec![(0.0, 0.0), (1.0, 0.5), (2.0, -0.5)];
        assert_eq!(clip_polyline(&inside, view), vec![inside.clone()]);
        // Beyond the x range (a zoomed column): cut at the edge, nothing drawn back to it.
        let parts = clip_polyline(&[(0.0, 0.0), (2.0, 0.0), (4.0, 0.9), (5.0, -0.9)], view);
        assert_eq!(parts, vec![vec![(0.0, 0.0), (2.0, 0.0), (3.0, 0.45)]]);
        assert!(clip_polyline(&[(5.0, 0.0), (6.0, 0.0)], view).is_empty());
    }

    #[test]
    fn tick_labels_are_short_and_exact() {
        assert_eq!(short_number(0.0), "0");
        assert_eq!(short_number(1500.0), "1500");
        assert_eq!(short_number(0.25), "0.25");
        assert_eq!(short_number(1e-6), "1e-6");
        assert_eq!(short_number(-2e6), "-2e6");
        assert_eq!(log_tick_label(9.999_999_998e-3), "1e-2");
        assert_eq!(log_tick_label(1e-5 * 0.999_999_999_9), "1e-5");
        assert_eq!(log_tick_label(2.5e6), "2.5e6");
        assert_eq!(log_tick_label(100.0), "100");
    }

    #[test]
    fn embedded_fonts_draw_text() {
        // Text drawn with the registered font changes pixels; an unregistered family is an
        // error, not silence. Truth: a blank white canvas has no dark pixel.
        let png = render("t.png", 200, 60, |a| {
            a.draw(&Text::new("Boresight 123", (10, 20), text_style(24.0)))
                .map_err(err)
        })
        .unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(png));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        r.next_frame(&mut buf).unwrap();
        let dark = buf.chunks(3).filter(|p| p[0] < 128).count();
        assert!(dark > 100, "{dark} dark pixels");
        let missing = render("u.png", 50, 20, |a| {
            a.draw(&Text::new(
                "x",
                (1, 1),
                ("no-such-family", 12.0).into_font(),
            ))
            .map_err(err)
        });
        assert!(missing.is_err());
    }

    /// The decoded RGB pixels of `panels` drawn as one column over `t = [0, 10]` on a
    /// `w × h` canvas.
    fn draw_pixels(w: u32, h: u32, panels: &[Panel]) -> Vec<u8> {
        let png = render("t.png", w, h, |a| draw_time_panels(a, (0.0, 10.0), panels)).unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(png));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        r.next_frame(&mut buf).unwrap();
        buf
    }

    fn px(rgb: &[u8], w: u32, x: i32, y: i32) -> (u8, u8, u8) {
        let i = 3 * (y as usize * w as usize + x as usize);
        (rgb[i], rgb[i + 1], rgb[i + 2])
    }

    fn near(a: (u8, u8, u8), b: (u8, u8, u8)) -> bool {
        let d = |p: u8, q: u8| (i32::from(p) - i32::from(q)).abs() <= 2;
        d(a.0, b.0) && d(a.1, b.1) && d(a.2, b.2)
    }

    fn rgb(c: RGBColor) -> (u8, u8, u8) {
        (c.0, c.1, c.2)
    }

    /// The legend's frame, found in the pixels independently of the layout code: the rows
    /// holding a run of at least 30 frame-coloured pixels (text antialiasing makes no such
    /// run) give its top, bottom, left and right.
    fn legend_frame(rgb_px: &[u8], w: u32, h: u32) -> Rect {
        let frame = rgb(LEGEND_BORDER);
        let (mut x0, mut y0, mut x1, mut y1) = (i32::MAX, i32::MAX, i32::MIN, i32::MIN);
        for y in 0..h as i32 {
            let mut run = 0;
            for x in 0..w as i32 {
                if px(rgb_px, w, x, y) == frame {
                    run += 1;
                    if run >= 30 {
                        (x0, y0) = (x0.min(x - run + 1), y0.min(y));
                        (x1, y1) = (x1.max(x), y1.max(y));
                    }
                } else {
                    run = 0;
                }
            }
        }
        assert!(x0 < x1 && y0 < y1, "no legend frame");
        Rect { x0, y0, x1, y1 }
    }

    /// A trace of colour `c` under the legend's translucent background: that colour at 15 %
    /// over white.
    fn covered(c: RGBColor) -> (u8, u8, u8) {
        let f = |v: u8| (0.85 * 255.0 + 0.15 * f64::from(v)).round() as u8;
        (f(c.0), f(c.1), f(c.2))
    }

    #[test]
    fn legends_keep_off_the_traces() {
        // Two diagonals through every corner of the plot: no corner is free, so the legend
        // must go beside the plot. Truth: the pixels under the legend's box hold no trace seen
        // through its translucent background.
        let (w, h) = (1000, 500);
        let mut p = Panel::new("", "y");
        p.line("up", color(0), vec![(0.0, 0.0), (10.0, 1.0)]);
        p.line("down", color(3), vec![(0.0, 1.0), (10.0, 0.0)]);
        let px_rgb = draw_pixels(w, h, std::slice::from_ref(&p));
        let f = legend_frame(&px_rgb, w, h);
        for c in [color(0), color(3)] {
            let under = (f.y0..=f.y1)
                .flat_map(|y| (f.x0..=f.x1).map(move |x| (x, y)))
                .filter(|&(x, y)| near(px(&px_rgb, w, x, y), covered(c)))
                .count();
            assert_eq!(under, 0, "{c:?} under the legend at {f:?}");
        }
        // The layout's own account: beside the plot, clear of it.
        let placed = |panel: &Panel| {
            let mut seen = None;
            render("t.png", w, h, |a| {
                let layout = column_layout(a, (0.0, 10.0), std::slice::from_ref(panel), true)?;
                let (inner, l) = &layout[0];
                seen = Some((
                    plot_rect(inner, l.last, l.room, l.labels)?,
                    l.legend.as_ref().unwrap().1,
                ));
                Ok(())
            })
            .unwrap();
            seen.unwrap()
        };
        let (plot, at) = placed(&p);
        assert!(
            !at.intersects(&plot) && at.x0 >= plot.x1,
            "{at:?} in {plot:?}"
        );
        // A corner the data leave free holds the legend inside the plot, off every drawn line.
        let mut q = Panel::new("", "y");
        q.y_range = Some((0.0, 1.0));
        q.line("low", color(0), vec![(0.0, 0.05), (5.0, 0.3), (10.0, 0.1)]);
        q.hlines.push((0.5, "half".to_string()));
        let (plot, at) = placed(&q);
        assert!(
            at.x0 > plot.x0 && at.x1 < plot.x1 && at.y0 > plot.y0 && at.y1 < plot.y1,
            "{at:?} not inside {plot:?}"
        );
        let drawn = drawn_polylines(&q, (0.0, 10.0), (0.0, 1.0), plot);
        assert!(!crosses(&drawn, at));
        let px_rgb = draw_pixels(w, h, std::slice::from_ref(&q));
        let f = legend_frame(&px_rgb, w, h);
        let under = (f.y0..=f.y1)
            .flat_map(|y| (f.x0..=f.x1).map(move |x| (x, y)))
            .filter(|&(x, y)| near(px(&px_rgb, w, x, y), covered(color(0))))
            .count();
        assert_eq!(under, 0);
    }

    #[test]
    fn legends_keep_off_bars_and_row_labels_widen_the_column() {
        // Truth: a bar's pixel box from its corners as placed; the labels' room from the
        // widest label's text. A bar over the whole plot leaves no corner: the legend goes
        // beside it; a bar over the left half leaves the right corners, and the legend keeps
        // off the bar.
        let (w, h) = (1000, 500);
        let layout_of = |panels: &[Panel]| {
            let mut seen = Vec::new();
            render("t.png", w, h, |a| {
                for (inner, l) in column_layout(a, (0.0, 10.0), panels, true)? {
                    let plot = plot_rect(&inner, l.last, l.room, l.labels)?;
                    seen.push((plot, l.labels, l.legend.map(|k| k.1)));
                }
                Ok(())
            })
            .unwrap();
            seen
        };
        let rows = |rects: Vec<(f64, f64, f64, f64)>| {
            let mut p = Panel::new("", "");
            p.y_range = Some((-0.5, 0.5));
            p.y_ticks = Some(vec![(0.0, "a rather long row label".to_string())]);
            p.bars.push(Bars {
                label: "busy".to_string(),
                color: color(2),
                solid: true,
                rects,
            });
            p
        };
        let full = rows(vec![(0.0, 10.0, -0.4, 0.4)]);
        let (plot, labels, at) = layout_of(std::slice::from_ref(&full))[0];
        assert!(at.unwrap().x0 >= plot.x1, "{at:?} in {plot:?}");
        assert!(labels > Y_LABELS, "{labels}");
        let half = rows(vec![(0.0, 5.0, -0.4, 0.4)]);
        let (plot, _, at) = layout_of(std::slice::from_ref(&half))[0];
        let at = at.unwrap();
        assert!(
            at.x1 < plot.x1 && at.y0 > plot.y0,
            "{at:?} not inside {plot:?}"
        );
        let boxes = drawn_boxes(&half, (0.0, 10.0), (-0.5, 0.5), plot);
        assert_eq!(boxes.len(), 1);
        assert!(
            !boxes[0].intersects(&at),
            "{at:?} on the bar {:?}",
            boxes[0]
        );
        // A time panel under the rows keeps the same label room: the plots' left edges agree.
        let mut below = Panel::new("", "y");
        below.line("", color(0), vec![(0.0, 0.0), (10.0, 1.0)]);
        let both = layout_of(&[half, below]);
        assert_eq!(both[0].1, both[1].1);
        assert_eq!(both[0].0.x0, both[1].0.x0);
    }

    #[test]
    fn swatches_show_the_dash_pattern() {
        // Truth: the pieces counted along each swatch's row of its colour's pixels; over the
        // 40 px swatch a 12/8 dash gives 2 pieces, a 10/6 one 3, the 4/6 dots 4, solid 1.
        let (w, h) = (1000, 500);
        let mut p = Panel::new("", "y");
        p.y_range = Some((0.0, 10.0));
        p.line("solid", color(0), vec![(0.0, 1.0), (10.0, 1.0)]);
        p.dashed("dashed", color(3), vec![(0.0, 2.0), (10.0, 2.0)]);
        p.hlines.push((3.0, "limit".to_string()));
        p.vlines.push((1.0, "event".to_string()));
        let px_rgb = draw_pixels(w, h, std::slice::from_ref(&p));
        let f = legend_frame(&px_rgb, w, h);
        // The vertical line's grey at 70 % over white.
        let vline = {
            let f = |v: u8| (0.7 * f64::from(v) + 0.3 * 255.0).round() as u8;
            (f(GREY.0), f(GREY.1), f(GREY.2))
        };
        for (c, pieces) in [
            (rgb(color(0)), 1),
            (rgb(color(3)), 2),
            (rgb(GREY), 3),
            (vline, 4),
        ] {
            // The swatches' columns, before the labels' text, and the swatch's row: the one
            // with most pixels of the colour there.
            let cols = f.x0 + 1..f.x0 + LEGEND_PAD + SWATCH_W + 4;
            let count = |y: i32| {
                cols.clone()
                    .filter(|&x| near(px(&px_rgb, w, x, y), c))
                    .count()
            };
            let row = (f.y0..f.y1).max_by_key(|&y| count(y)).unwrap();
            let on: Vec<bool> = cols
                .clone()
                .map(|x| near(px(&px_rgb, w, x, row), c))
                .collect();
            let found = on.windows(2).filter(|w| w[1] && !w[0]).count() + usize::from(on[0]);
            assert_eq!(found, pieces, "{c:?} in row {row} of {f:?}");
        }
    }

    #[test]
    fn every_decade_of_a_log_axis_is_labelled() {
        // Truth: the decades written out by hand, and their labels.
        let labels = |lo: f64, hi: f64| -> Vec<String> {
            log_axis(lo, hi)
                .key_points(plotters::coord::ranged1d::BoldPoints(10))
                .iter()
                .map(|v| log_tick_label(*v))
                .collect()
        };
        assert_eq!(
            labels(0.1, 1e6),
            ["0.1", "1", "10", "100", "1000", "1e4", "1e5", "1e6"]
        );
        assert_eq!(labels(1e-3, 1e2), ["1e-3", "0.01", "0.1", "1", "10", "100"]);
        assert_eq!(labels(1e-5, 1e-4), ["1e-5", "1e-4"]);
        // Sixteen decades, more than plotters' own ticks would label.
        assert_eq!(labels(1e-16, 1.0).len(), 17);
        // A panel's range rounds out to decades around its data, and each is labelled.
        let mut p = Panel::new("", "y").log();
        p.line("e", color(0), vec![(0.0, 0.5), (1.0, 3e5), (2.0, 0.0)]);
        let (lo, hi) = p.range();
        assert_eq!((lo, hi), (0.1, 1e6));
        assert_eq!(labels(lo, hi)[0], "0.1");
    }

    #[test]
    fn palettes_are_distinct() {
        // Truth: pairwise comparison; the first ten are the cycled colours.
        for n in [1, 10, 12, 20, 24, 64] {
            let pal = palette(n);
            assert_eq!(pal.len(), n);
            for (i, a) in pal.iter().enumerate() {
                assert!(
                    pal[..i].iter().all(|b| b != a),
                    "n = {n}: colour {i} repeats"
                );
            }
            for (i, c) in pal.iter().enumerate().take(10) {
                assert_eq!(*c, color(i));
            }
        }
    }

    #[test]
    fn dash_pieces_follow_the_pattern() {
        assert_eq!(dash_pieces(40, None), [(0, 40)]);
        assert_eq!(dash_pieces(40, Some(LINE_DASH)), [(0, 12), (20, 32)]);
        assert_eq!(
            dash_pieces(40, Some(HLINE_DASH)),
            [(0, 10), (16, 26), (32, 40)]
        );
        assert_eq!(
            dash_pieces(40, Some(VLINE_DASH)),
            [(0, 4), (10, 14), (20, 24), (30, 34)]
        );
    }
}
