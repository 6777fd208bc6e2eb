//! The PNG plots of a batch report, drawn with plotters into memory and encoded with the `png`
//! crate (so the caller writes each file atomically).
//!
//! **Frames and units.** Positions are LVLH metres (x along-track, y radial out, z orbit
//! normal); attitudes are LVLH → body quaternions, scalar last, `q4 ≥ 0`; rates, torques and
//! estimation errors are in body axes. Time is simulated seconds from t = 0. Every axis names
//! its unit.
//!
//! **What is drawn** (each only when the mission has it, see [`figures`]): the formation
//! geometry in three orthogonal views, the pointing error (log scale), the position tracking
//! error (log scale), each satellite's attitude quaternion against guidance's commanded one, the
//! body rates, the applied torques, each satellite's thruster forces, the cumulative Δv and
//! propellant, each satellite's attitude estimation error with the filter's ±3σ envelope, the
//! eq 41 Lyapunov function (log scale), and with `--monte-carlo` percentile bands over the runs.
//!
//! **Fonts.** Text is rendered by ab_glyph from DejaVu Sans embedded in the binary (the `dejavu`
//! crate), registered once per process by [`register_fonts`]; no system font or fontconfig is
//! read.
//!
//! **Limits.** Log-scale plots show values at or below zero at the plot's floor (the largest of
//! the smallest positive value and 1e-16 of the largest). Lines are drawn through every
//! recorded sample; the legend goes to the corner the data leave free.

use boresight_core::allocation::AttitudeActuator;
use boresight_core::scenario::Scenario;
use boresight_core::sim::{Sample, SimRecord};
use boresight_core::units::ARCSEC_PER_RAD;
use nalgebra::Vector3;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;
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

/// One rendered figure.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File name, e.g. `pointing_error.png`.
    pub file: String,
    /// One-line caption for report.md.
    pub title: String,
    /// The PNG bytes.
    pub png: Vec<u8>,
}

/// Percentile bands of one quantity over the Monte Carlo runs, at common times.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bands {
    /// Label, e.g. a satellite name or an axis.
    pub label: String,
    /// The 5th, 50th and 95th percentiles (nearest rank) at each time.
    pub p05: Vec<f64>,
    /// Median.
    pub p50: Vec<f64>,
    /// 95th percentile.
    pub p95: Vec<f64>,
    /// A reference curve drawn over the band as ± itself (the filter's mean 1.645σ for the
    /// estimation error: a consistent filter's 5–95 % band lies on it); empty for none.
    pub reference: Vec<f64>,
}

/// The Monte Carlo percentile bands: pointing error per satellite, and attitude estimation
/// error per body axis over every satellite.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Ensemble {
    /// Runs that completed.
    pub runs: usize,
    /// Times of the band points \[s\].
    pub t_s: Vec<f64>,
    /// Pointing error \[arcsec\], one entry per satellite.
    pub pointing_arcsec: Vec<Bands>,
    /// Estimation error \[arcsec\] about body x, y and z; empty without sensors.
    pub estimation_arcsec: Vec<Bands>,
}

/// What a report plots.
pub struct PlotInput<'a> {
    /// The scenario run.
    pub scenario: &'a Scenario,
    /// Its record (possibly cut short).
    pub record: &'a SimRecord,
    /// Monte Carlo bands, with `--monte-carlo`.
    pub ensemble: Option<&'a Ensemble>,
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

/// Line colours (Tableau 10), one per satellite or series, cycled.
const COLORS: [RGBColor; 10] = [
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
];

fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

const GREY: RGBColor = RGBColor(90, 90, 90);

/// One polyline of a panel.
#[derive(Clone)]
struct Line {
    label: String,
    color: RGBColor,
    points: Vec<(f64, f64)>,
    dashed: bool,
}

/// A shaded band between two curves at the same x.
#[derive(Clone)]
struct Band {
    label: String,
    color: RGBColor,
    x: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

/// One chart: its lines, bands and reference marks.
#[derive(Clone)]
struct Panel {
    title: String,
    y_desc: String,
    log_y: bool,
    lines: Vec<Line>,
    bands: Vec<Band>,
    /// Horizontal reference lines (value, label).
    hlines: Vec<(f64, String)>,
    /// Vertical reference lines (time, label).
    vlines: Vec<(f64, String)>,
    /// A fixed y range; otherwise from the data.
    y_range: Option<(f64, f64)>,
}

impl Panel {
    fn new(title: impl Into<String>, y_desc: impl Into<String>) -> Panel {
        Panel {
            title: title.into(),
            y_desc: y_desc.into(),
            log_y: false,
            lines: Vec::new(),
            bands: Vec::new(),
            hlines: Vec::new(),
            vlines: Vec::new(),
            y_range: None,
        }
    }

    fn log(mut self) -> Panel {
        self.log_y = true;
        self
    }

    fn line(&mut self, label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) {
        self.lines.push(Line {
            label: label.into(),
            color,
            points,
            dashed: false,
        });
    }

    fn dashed(&mut self, label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) {
        self.lines.push(Line {
            label: label.into(),
            color,
            points,
            dashed: true,
        });
    }

    /// Whether the y axis is logarithmic: asked for, and some value is positive (a quantity
    /// that is zero throughout is drawn on a linear axis).
    fn is_log(&self) -> bool {
        self.log_y && self.y_values().any(|v| v > 0.0)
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
            .chain(self.hlines.iter().map(|h| h.0))
            .filter(|v| v.is_finite())
    }

    /// The y range: the data's, padded by 5 %; for a log axis, whole decades around the
    /// positive values, at most [`LOG_DECADES_FLOOR`] below the largest.
    fn range(&self) -> (f64, f64) {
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
            let lo = 10f64.powf(min.log10().floor());
            // Headroom: a value on a decade (a threshold line) stays off the frame.
            let hi = 10f64.powf((2.0 * max).log10().ceil());
            (lo, if hi > lo { hi } else { lo * 10.0 })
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

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
type DrawResult = Result<(), String>;

fn text_style(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

fn bold_style(size: f64) -> TextStyle<'static> {
    (FAMILY, size, FontStyle::Bold).into_font().color(&BLACK)
}

fn err<E: std::fmt::Debug>(e: E) -> String {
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
fn axis_label(v: f64, span: f64) -> String {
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

/// Where a panel's legend covers the least data: the first corner whose box (the outer 40 %
/// of the height in the outer 35 % of the width) holds no point.
fn legend_corner(p: &Panel, t: (f64, f64), y: (f64, f64)) -> SeriesLabelPosition {
    let log = p.is_log();
    let fy = |v: f64| {
        if log {
            (v.max(y.0).ln() - y.0.ln()) / (y.1.ln() - y.0.ln())
        } else {
            (v - y.0) / (y.1 - y.0)
        }
    };
    let fx = |x: f64| (x - t.0) / (t.1 - t.0);
    let occupied = |right: bool, top: bool| {
        p.lines
            .iter()
            .flat_map(|l| l.points.iter())
            .chain(
                p.bands
                    .iter()
                    .flat_map(|b| {
                        b.x.iter()
                            .zip(&b.upper)
                            .chain(b.x.iter().zip(&b.lower))
                            .map(|(x, v)| (*x, *v))
                            .collect::<Vec<_>>()
                    })
                    .collect::<Vec<_>>()
                    .iter(),
            )
            .any(|(x, v)| {
                let (a, b) = (fx(*x), fy(*v));
                (if right { a >= 0.65 } else { a <= 0.35 })
                    && (if top { b >= 0.6 } else { b <= 0.4 })
            })
    };
    for (right, top, pos) in [
        (true, true, SeriesLabelPosition::UpperRight),
        (true, false, SeriesLabelPosition::LowerRight),
        (false, true, SeriesLabelPosition::UpperLeft),
        (false, false, SeriesLabelPosition::LowerLeft),
    ] {
        if !occupied(right, top) {
            return pos;
        }
    }
    SeriesLabelPosition::UpperRight
}

/// Renders `panels` stacked in one column, sharing the time axis `[t0, t1]`.
fn draw_time_panels(area: &Area, t: (f64, f64), panels: &[Panel]) -> DrawResult {
    draw_column(area, t, panels, true)
}

/// As [`draw_time_panels`], with a second column beside it showing `[t.0, zoom_end]` (the
/// slew and settling, which the whole run squeezes into a few pixels), without legends.
fn draw_zoomed_panels(area: &Area, t: (f64, f64), zoom_end: f64, panels: &[Panel]) -> DrawResult {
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
fn zoom_end(record: &SimRecord, t: (f64, f64)) -> f64 {
    let settled: Option<Vec<f64>> = record.summaries.iter().map(|s| s.settle_time_s).collect();
    match settled {
        Some(v) if !v.is_empty() => (3.0 * v.iter().fold(0.0_f64, |a, b| a.max(*b))).max(60.0),
        _ => 0.1 * t.1,
    }
}

fn draw_column(area: &Area, t: (f64, f64), panels: &[Panel], legend: bool) -> DrawResult {
    let areas = area.split_evenly((panels.len(), 1));
    for (i, (a, p)) in areas.iter().zip(panels).enumerate() {
        let last = i + 1 == panels.len();
        let (lo, hi) = p.range();
        if p.is_log() {
            draw_panel(a, p, t, (lo..hi).log_scale(), (lo, hi), last, legend)?;
        } else {
            draw_panel(a, p, t, lo..hi, (lo, hi), last, legend)?;
        }
    }
    Ok(())
}

/// One panel on `area`: `y` is the y axis built from `(y_lo, y_hi)`, `last` puts the time axis
/// description under it, `legend` draws the series labels.
fn draw_panel<Y>(
    area: &Area,
    p: &Panel,
    t: (f64, f64),
    y: Y,
    (y_lo, y_hi): (f64, f64),
    last: bool,
    legend: bool,
) -> DrawResult
where
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let log = p.is_log();
    let floor = |v: f64| if log { v.max(y_lo) } else { v };
    let y_label = |v: &f64| {
        if log {
            log_tick_label(*v)
        } else {
            axis_label(*v, y_hi - y_lo)
        }
    };
    let mut builder = ChartBuilder::on(area);
    if !p.title.is_empty() {
        builder.caption(&p.title, bold_style(24.0));
    }
    let mut chart = builder
        .margin(12)
        .margin_right(24)
        .x_label_area_size(if last { 60 } else { 36 })
        .y_label_area_size(110)
        .build_cartesian_2d(t.0..t.1, y)
        .map_err(err)?;
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(p.y_desc.as_str())
        .label_style(text_style(18.0))
        .axis_desc_style(text_style(20.0))
        .x_label_formatter(&|v| short_number(*v))
        .y_label_formatter(&y_label)
        .light_line_style(RGBColor(246, 246, 246))
        .bold_line_style(RGBColor(210, 210, 210));
    if last {
        mesh.x_desc("time [s]");
    }
    mesh.draw().map_err(err)?;
    for b in &p.bands {
        let mut poly: Vec<(f64, f64)> =
            b.x.iter()
                .zip(&b.upper)
                .map(|(x, u)| (*x, floor(*u)))
                .collect();
        poly.extend(b.x.iter().zip(&b.lower).rev().map(|(x, l)| (*x, floor(*l))));
        let fill = b.color.mix(0.25).filled();
        chart
            .draw_series(std::iter::once(Polygon::new(poly, fill)))
            .map_err(err)?
            .label(&b.label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 7), (x + 24, y + 7)], fill));
    }
    for (v, label) in &p.hlines {
        let style = ShapeStyle::from(&GREY).stroke_width(2);
        let anno = chart
            .draw_series(DashedLineSeries::new([(t.0, *v), (t.1, *v)], 10, 6, style))
            .map_err(err)?;
        if !label.is_empty() {
            anno.label(label.as_str())
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], style));
        }
    }
    for (v, label) in &p.vlines {
        if *v <= t.0 || *v >= t.1 {
            continue;
        }
        let style = ShapeStyle::from(&GREY.mix(0.7)).stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new([(*v, y_lo), (*v, y_hi)], 4, 6, style))
            .map_err(err)?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], style));
    }
    // plotters pulls points outside the ranges onto the frame, which would draw false
    // edges: lines are clipped to the view here (in log space for a log axis).
    let to_axis = |v: f64| if log { v.ln() } else { v };
    let from_axis = |v: f64| if log { v.exp() } else { v };
    let view = [t.0, t.1, to_axis(y_lo), to_axis(y_hi)];
    for l in &p.lines {
        let style = ShapeStyle::from(&l.color).stroke_width(if l.dashed { 2 } else { 3 });
        let axis_pts: Vec<(f64, f64)> = l
            .points
            .iter()
            .map(|(x, v)| (*x, to_axis(floor(*v))))
            .collect();
        let pieces = clip_polyline(&axis_pts, view);
        for (k, piece) in pieces.iter().enumerate() {
            let pts = piece.iter().map(|(x, v)| (*x, from_axis(*v)));
            let anno = if l.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 12, 8, style))
                    .map_err(err)?
            } else {
                chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(err)?
            };
            if k == 0 && !l.label.is_empty() {
                anno.label(l.label.as_str())
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], style));
            }
        }
    }
    if legend
        && (p.lines.iter().any(|l| !l.label.is_empty())
            || !p.bands.is_empty()
            || !p.hlines.is_empty())
    {
        chart
            .configure_series_labels()
            .position(legend_corner(p, t, (y_lo, y_hi)))
            .label_font(text_style(18.0))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .margin(10)
            .draw()
            .map_err(err)?;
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
fn clip_polyline(points: &[(f64, f64)], view: [f64; 4]) -> Vec<Vec<(f64, f64)>> {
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

/// Draws into an RGB buffer of `w × h` and encodes it as PNG.
fn render(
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
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| fail(err(e)))?;
        draw(&root).map_err(fail)?;
        root.present().map_err(|e| fail(err(e)))?;
    }
    encode_png(&buf, w, h).map_err(|e| fail(e.to_string()))
}

/// PNG encoding of an 8-bit RGB buffer (fast deflate: a report is written in well under a
/// second).
pub fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut writer = enc.write_header()?;
        writer.write_image_data(rgb)?;
        writer.finish()?;
    }
    Ok(out)
}

/// A figure title with the figure's subject and the mission name: 28 px, smaller (down to
/// 14 px) when a long mission name would not fit the width.
fn heading<'b>(area: &Area<'b>, text: &str) -> Result<Area<'b>, String> {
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

fn series_of(s: &[Sample], f: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    s.iter().map(|x| (x.t_s, f(x))).collect()
}

fn time_span(record: &SimRecord) -> (f64, f64) {
    let end = record
        .series
        .iter()
        .filter_map(|s| s.last())
        .map(|s| s.t_s)
        .fold(0.0_f64, f64::max);
    (0.0, if end > 0.0 { end } else { 1.0 })
}

/// Whether any satellite fires thrusters in this mission.
fn thrust_used(sc: &Scenario) -> bool {
    let spec = sc.mission();
    (0..spec.satellites.len()).any(|i| !sc.thrusters(i).is_empty())
        && (spec.control.position || spec.control.attitude_actuator == AttitudeActuator::Thrusters)
}

/// Every figure of the report, in report order: only what the mission has (position plots
/// with position control, torque and Lyapunov plots with attitude control, thruster, Δv and
/// propellant plots when thrusters fire, estimation plots with sensors, bands with an
/// ensemble). Figures are rendered in parallel.
pub fn figures(input: &PlotInput) -> Result<Vec<Figure>, PlotError> {
    use rayon::prelude::*;
    let jobs = plan_figures(input);
    jobs.into_par_iter()
        .map(|job| {
            let png = render(&job.file, WIDTH, job.height, |a| (job.draw)(a))?;
            Ok(Figure {
                file: job.file,
                title: job.title,
                png,
            })
        })
        .collect()
}

type DrawFn<'a> = Box<dyn Fn(&Area) -> DrawResult + Send + Sync + 'a>;

struct Job<'a> {
    file: String,
    title: String,
    height: u32,
    draw: DrawFn<'a>,
}

fn job<'a>(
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

fn plan_figures<'a>(input: &PlotInput<'a>) -> Vec<Job<'a>> {
    let sc = input.scenario;
    let rec = input.record;
    let spec = sc.mission();
    let c = &spec.control;
    let t = time_span(rec);
    let names: Vec<&'a str> = spec.satellites.iter().map(|s| s.name.as_str()).collect();
    let stems: Vec<String> = names.iter().map(|n| crate::batch::file_stem(n)).collect();
    let mission = spec.name.as_str();
    let maneuver = (
        spec.maneuver_s,
        format!("end of manoeuvre ({} s)", spec.maneuver_s),
    );
    let zoom = zoom_end(rec, t);
    let mut jobs = vec![job(
        "geometry.png",
        "Formation geometry: start, planned and final positions, centroid, target and lines of sight",
        HEIGHT,
        move |a| geometry(a, sc, rec),
    )];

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

    let mut p = Panel::new("", "angle from boresight to line of sight [arcsec]").log();
    p.lines = per_sat(|s| s.pointing_error_arcsec);
    p.hlines.push((
        spec.sim.settle_pointing_arcsec,
        format!(
            "settle threshold {} arcsec",
            spec.sim.settle_pointing_arcsec
        ),
    ));
    p.vlines.push(maneuver.clone());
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

    if c.position {
        let mut p = Panel::new("", "distance from the guidance position |r − r_d| [m]").log();
        p.lines = per_sat(|s| s.position_error_m);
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

    for (i, s) in rec.series.iter().enumerate() {
        let panels: Vec<Panel> = (0..4)
            .map(|k| {
                let mut p = Panel::new(format!("q{}", k + 1), format!("q{} [-]", k + 1));
                p.line("true", color(0), series_of(s, |x| x.q_bh.to_array()[k]));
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
    // One panel per body axis, one line per satellite: "<title> about body x", "<symbol>x [unit]".
    let per_sat_axis =
        move |f: fn(&Sample) -> Vector3<f64>, scale: f64, title: &str, symbol: &str, unit: &str| {
            let names = names_ref;
            (0..3)
                .map(|k| {
                    let mut p = Panel::new(
                        format!("{title} about body {}", axes[k]),
                        format!("{symbol}{} [{unit}]", axes[k]),
                    );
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
        "ω",
        "deg/s",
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

    if c.attitude {
        let mut torques =
            per_sat_axis(|s| s.torque_b_nm, 1.0, "Applied control torque", "τ", "N·m");
        if c.max_torque_nm.is_finite() && c.attitude_actuator == AttitudeActuator::Wheels {
            for p in &mut torques {
                p.hlines
                    .push((c.max_torque_nm, format!("limit ±{} N·m", c.max_torque_nm)));
                p.hlines.push((-c.max_torque_nm, String::new()));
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

    if thrust_used(sc) {
        for (i, thrusts) in rec.thrusts.iter().enumerate() {
            let layout = sc.thrusters(i);
            if layout.is_empty() {
                continue;
            }
            let s = &rec.series[i];
            let mut p = Panel::new(
                format!("Thrust of each of the {} thrusters", layout.len()),
                "thrust [N]",
            );
            for j in 0..thrusts.thrusters {
                let pts = s
                    .iter()
                    .enumerate()
                    .map(|(k, x)| (x.t_s, thrusts.sample(k)[j]))
                    .collect();
                p.line(format!("#{j}"), color(j), pts);
            }
            let max = layout.iter().map(|t| t.max_thrust_n).fold(0.0, f64::max);
            let peak = thrusts.values_n.iter().copied().fold(0.0, f64::max);
            if peak >= 0.3 * max {
                p.hlines.push((max, format!("largest limit {max} N")));
            } else {
                p.title = format!(
                    "Thrust of each of the {} thrusters (peak {} N, limit {max} N)",
                    layout.len(),
                    short_number(peak)
                );
            }
            let name = names[i];
            jobs.push(job(
                format!("thrusters_{}.png", stems[i]),
                format!("Satellite {name}: thruster forces"),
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
        let window = spec.sim.estimation_window_start_s;
        for (i, s) in rec.series.iter().enumerate() {
            // The first seconds of convergence can be orders larger than the steady state:
            // the y range covers the samples from the statistics window on.
            let steady: Vec<&Sample> = s.iter().filter(|x| x.t_s >= window).collect();
            let steady = if steady.is_empty() {
                s.iter().collect()
            } else {
                steady
            };
            let panels: Vec<Panel> = (0..3)
                .map(|k| {
                    let err = |x: &Sample| x.est_err_b_rad[k] * ARCSEC_PER_RAD;
                    let sig = |x: &Sample| 3.0 * x.sigma_b_rad[k] * ARCSEC_PER_RAD;
                    let mut p = Panel::new(
                        format!("Attitude estimation error about body {}", axes[k]),
                        format!("δθ{} [arcsec]", axes[k]),
                    );
                    let band = Band {
                        label: "±3σ (filter)".to_string(),
                        color: color(0),
                        x: s.iter().map(|x| x.t_s).collect(),
                        lower: s.iter().map(|x| -sig(x)).collect(),
                        upper: s.iter().map(sig).collect(),
                    };
                    p.bands.push(band);
                    p.line("error (true − estimate)", color(3), series_of(s, err));
                    let m = steady
                        .iter()
                        .map(|x| err(x).abs().max(sig(x)))
                        .fold(0.0, f64::max);
                    let m = if m > 0.0 { 1.15 * m } else { 1.0 };
                    p.y_range = Some((-m, m));
                    p
                })
                .collect();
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

    if let Some(e) = input.ensemble {
        jobs.extend(ensemble_jobs(e, mission, t));
    }
    jobs
}

fn band_panel(title: String, y_desc: &str, t_s: &[f64], b: &Bands, c: RGBColor) -> Panel {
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

fn ensemble_jobs<'a>(e: &'a Ensemble, mission: &'a str, t: (f64, f64)) -> Vec<Job<'a>> {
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
                let mut p = band_panel(
                    format!("Attitude estimation error about body {}", b.label),
                    "δθ [arcsec]",
                    &e.t_s,
                    b,
                    color(k),
                );
                // As for a single run: the range from the steady part (the last 80 %).
                let from = e.t_s.len() / 5;
                let m = b.p95[from..]
                    .iter()
                    .chain(&b.p05[from..])
                    .chain(&b.reference[from.min(b.reference.len())..])
                    .map(|v| v.abs())
                    .fold(0.0, f64::max);
                let m = if m > 0.0 { 1.2 * m } else { 1.0 };
                p.y_range = Some((-m, m));
                p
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

/// The formation in three orthogonal views (x–y, x–z, z–y) with a legend panel: start
/// positions, planned positions after the rotation, the flown paths, the centroid before and
/// after, and each satellite's line of sight to the target. A target farther than four
/// formation sizes is drawn as an arrow at the view's edge with its range.
fn geometry(area: &Area, sc: &Scenario, rec: &SimRecord) -> DrawResult {
    let spec = sc.mission();
    let plan = sc.plan();
    let target = spec.target_h_m();
    let start: Vec<Vector3<f64>> = spec
        .satellites
        .iter()
        .map(|s| Vector3::from(s.position_m))
        .collect();
    let after: Vec<Vector3<f64>> = plan.satellites.iter().map(|p| p.r_after_h_m).collect();
    let finals: Vec<Vector3<f64>> = rec
        .series
        .iter()
        .zip(&start)
        .map(|(s, r0)| s.last().map_or(*r0, |x| x.r_h_m))
        .collect();
    let centroid = plan.formation.centroid_h_m;
    // The view: every position and path, and the target if it is near.
    let mut pts: Vec<Vector3<f64>> = start.iter().chain(&after).copied().collect();
    pts.extend(rec.series.iter().flatten().map(|x| x.r_h_m));
    pts.push(centroid);
    let (mut lo, mut hi) = bounds(&pts);
    let extent = (hi - lo).max();
    // A formation smaller than a metre (a lone satellite) is drawn to the target's scale.
    let near = extent < 1.0 || (target - centroid).norm() <= 4.0 * extent;
    if near {
        lo = lo.inf(&target);
        hi = hi.sup(&target);
    }
    let center = (lo + hi) / 2.0;
    let half = 0.5 * (hi - lo).max().max(1.0) * 1.15;

    let root = heading(
        area,
        &format!(
            "{}: formation geometry (LVLH: x along-track, y radial out, z orbit normal)",
            spec.name
        ),
    )?;
    let cells = root.split_evenly((2, 2));
    let views = [
        (0usize, 1usize, "x–y view (orbit plane)"),
        (0, 2, "x–z view (local horizontal)"),
        (2, 1, "z–y view (along-track)"),
    ];
    let axis = ["x [m]", "y [m]", "z [m]"];
    for (cell, (u, v, title)) in cells.iter().zip(views) {
        let mut chart = ChartBuilder::on(cell)
            .caption(title, bold_style(24.0))
            .margin(10)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(
                center[u] - half..center[u] + half,
                center[v] - half..center[v] + half,
            )
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(axis[u])
            .y_desc(axis[v])
            .label_style(text_style(17.0))
            .axis_desc_style(text_style(19.0))
            .x_label_formatter(&|x| axis_label(*x, 2.0 * half))
            .y_label_formatter(&|x| axis_label(*x, 2.0 * half))
            .light_line_style(RGBColor(246, 246, 246))
            .bold_line_style(RGBColor(210, 210, 210))
            .draw()
            .map_err(err)?;
        let p2 = |r: &Vector3<f64>| (r[u], r[v]);
        // Lines of sight from the planned positions, to the target or out of the view.
        for (i, r) in after.iter().enumerate() {
            let d = target - r;
            let end = if near {
                target
            } else {
                r + d.normalize() * 3.0 * half
            };
            let view = [
                center[u] - half,
                center[u] + half,
                center[v] - half,
                center[v] + half,
            ];
            for piece in clip_polyline(&[p2(r), p2(&end)], view) {
                chart
                    .draw_series(DashedLineSeries::new(
                        piece,
                        8,
                        6,
                        ShapeStyle::from(&color(i).mix(0.8)).stroke_width(2),
                    ))
                    .map_err(err)?;
            }
        }
        for (i, s) in rec.series.iter().enumerate() {
            chart
                .draw_series(LineSeries::new(
                    s.iter().map(|x| p2(&x.r_h_m)),
                    ShapeStyle::from(&color(i).mix(0.6)).stroke_width(2),
                ))
                .map_err(err)?;
        }
        for (i, ((r0, r1), rf)) in start.iter().zip(&after).zip(&finals).enumerate() {
            let c = color(i);
            chart
                .draw_series([
                    Circle::new(p2(r0), 9, ShapeStyle::from(&c).stroke_width(3)),
                    Circle::new(p2(r1), 9, c.filled()),
                ])
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(Cross::new(
                    p2(rf),
                    7,
                    ShapeStyle::from(&BLACK).stroke_width(2),
                )))
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(p2(r1))
                        + Text::new(
                            spec.satellites[i].name.clone(),
                            (12, -30),
                            bold_style(22.0).color(&c),
                        ),
                ))
                .map_err(err)?;
        }
        chart
            .draw_series([TriangleMarker::new(
                p2(&centroid),
                10,
                ShapeStyle::from(&BLACK).stroke_width(2),
            )])
            .map_err(err)?;
        if near {
            chart
                .draw_series([
                    Circle::new(
                        p2(&target),
                        12,
                        ShapeStyle::from(&RGBColor(200, 0, 0)).stroke_width(3),
                    ),
                    Circle::new(p2(&target), 4, RGBColor(200, 0, 0).filled()),
                ])
                .map_err(err)?;
        } else {
            // An arrow from the centroid towards the far target, to the view's edge.
            let d = target - centroid;
            let d2 = (d[u], d[v]);
            let n2 = (d2.0 * d2.0 + d2.1 * d2.1).sqrt();
            if n2 > 1e-12 * d.norm() {
                let s = 0.85 * half / d2.0.abs().max(d2.1.abs());
                let tip = (centroid[u] + d2.0 * s, centroid[v] + d2.1 * s);
                chart
                    .draw_series(LineSeries::new(
                        [p2(&centroid), tip],
                        ShapeStyle::from(&RGBColor(200, 0, 0)).stroke_width(3),
                    ))
                    .map_err(err)?;
                chart
                    .draw_series([Circle::new(tip, 6, RGBColor(200, 0, 0).filled())])
                    .map_err(err)?;
            }
        }
    }
    // The legend and key figures.
    let info = &cells[3];
    let red = RGBColor(200, 0, 0);
    let f = &plan.formation;
    let mut lines: Vec<(String, Option<(&str, RGBColor)>)> = vec![
        (
            "start position (mission file)".into(),
            Some(("ring", BLACK)),
        ),
        (
            "planned position after the κ rotation".into(),
            Some(("dot", BLACK)),
        ),
        ("final position of the run".into(), Some(("cross", BLACK))),
        ("flown path".into(), Some(("line", GREY))),
        (
            "line of sight from the planned position".into(),
            Some(("dash", GREY)),
        ),
        ("centroid X".into(), Some(("triangle", BLACK))),
        (
            if near {
                "target".to_string()
            } else {
                "direction of the target (beyond the view)".to_string()
            },
            Some((if near { "target" } else { "arrow" }, red)),
        ),
        (String::new(), None),
        (
            format!(
                "target ({}, {}, {}) m, {} m from the centroid",
                short_number(target.x),
                short_number(target.y),
                short_number(target.z),
                short_number((target - centroid).norm())
            ),
            None,
        ),
        (
            format!(
                "centroid ({}, {}, {}) m, formation radius {} m",
                short_number(centroid.x),
                short_number(centroid.y),
                short_number(centroid.z),
                short_number(f.radius_m)
            ),
            None,
        ),
    ];
    if spec.satellites.len() > 1 {
        lines.push((
            format!(
                "structure rotation κ = {:.4}° about l = ({:.4}, {:.4}, {:.4})",
                f.kappa_rad.to_degrees(),
                f.rotation_axis_h.x,
                f.rotation_axis_h.y,
                f.rotation_axis_h.z
            ),
            None,
        ));
    }
    for (i, s) in spec.satellites.iter().enumerate() {
        lines.push((
            format!(
                "{}: γ = {:.4}°, slew {:.4}°",
                s.name,
                plan.satellites[i].gamma_rad.to_degrees(),
                plan.satellites[i].slew_rad.to_degrees()
            ),
            Some(("dot", color(i))),
        ));
    }
    let (_, h) = info.dim_in_pixel();
    let row = (h as i32 - 40) / (lines.len() as i32 + 1);
    let row = row.clamp(14, 34);
    for (k, (text, mark)) in lines.iter().enumerate() {
        let y = 30 + k as i32 * row;
        let x0 = 40;
        if let Some((kind, c)) = mark {
            let c = *c;
            let style = ShapeStyle::from(&c).stroke_width(3);
            let m = (x0 + 15, y);
            match *kind {
                "ring" => info.draw(&Circle::new(m, 9, style)),
                "dot" => info.draw(&Circle::new(m, 9, c.filled())),
                "cross" => info.draw(&Cross::new(m, 7, ShapeStyle::from(&c).stroke_width(2))),
                "line" => info.draw(&PathElement::new([(x0, y), (x0 + 30, y)], style)),
                "dash" => info
                    .draw(&PathElement::new([(x0, y), (x0 + 10, y)], style))
                    .and_then(|_| {
                        info.draw(&PathElement::new([(x0 + 20, y), (x0 + 30, y)], style))
                    }),
                "triangle" => info.draw(&TriangleMarker::new(m, 10, style)),
                "target" => info.draw(&Circle::new(m, 11, style)),
                _ => info.draw(&PathElement::new([(x0, y), (x0 + 30, y)], style)),
            }
            .map_err(err)?;
        }
        info.draw(&Text::new(
            text.clone(),
            (x0 + 45, y - 10),
            text_style(if mark.is_some() { 20.0 } else { 19.0 }),
        ))
        .map_err(err)?;
    }
    Ok(())
}

fn bounds(pts: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in pts.iter().filter(|p| p.iter().all(|v| v.is_finite())) {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    if !lo.x.is_finite() {
        return (Vector3::repeat(-1.0), Vector3::repeat(1.0));
    }
    (lo, hi)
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
}
