//! The ground-target figure, `target.png`, drawn only for a mission whose target is a site on
//! the turning Earth (`target.ground`):
//! * top, over the figures' time axis: the chief's elevation seen from the site with the
//!   elevation mask (dashed) and each pass shaded, then the range from the site to the chief
//!   with the same shading;
//! * bottom: the chief's ground track on a latitude–longitude grid (graticule every 30°), the
//!   part inside passes drawn thicker in the pass colour, the site marked and named; beside it
//!   the key and the passes' AOS, LOS, highest elevation and shortest range.
//!
//! **Frames and units.** Elevation above the site's geodetic horizon \[deg\]; range from the
//! site to the chief \[km\]; the ground track is the chief's geodetic WGS-84 latitude and
//! longitude (east positive) \[deg\] on an equirectangular grid, −180..180 by −90..90, one
//! degree as many pixels on both axes; time is simulated seconds from t = 0. Everything comes
//! from the scenario's target motion ([`boresight_core::target::TargetMotion`]) and its passes,
//! not from the recorded samples.
//!
//! **Sampling.** The curves are evaluated every output interval, or finer so that the run has
//! at least [`MIN_POINTS`] points, but no finer than needed for [`MAX_POINTS`]; the AOS and LOS
//! of every pass are added to the grid, so the shading and the emphasised track start and end
//! where the search put them. Lines are drawn through points at least [`MIN_STEP_PX`] apart
//! (and every local extreme); a run of more than [`DENSE_ORBITS`] orbits is drawn with 1 px
//! lines, the time panels' through each pixel column's lowest and highest point.
//!
//! **Limits.** The figure spans the time axis of the others: to the last recorded sample, so a
//! run cut short is drawn (and its passes cut) to where it stopped. The track is broken where
//! it wraps at ±180° longitude (each piece runs to the edge) and wherever one grid step moves
//! more than 90° in longitude (a pass over a pole), never drawn across the map. There is no
//! coastline. A run of many orbits covers the map with track; the key lists the first passes
//! that fit, and summary.json has every one.

use super::engine::{
    Area, Band, DrawResult, GREY, Job, Panel, TALL_HEIGHT, bold_style, color, draw_time_panels,
    err, heading, job, short_number, text_style,
};
use boresight_core::scenario::Scenario;
use boresight_core::target::{Pass, TargetKind, TargetMotion, TargetPlace};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The file name of the figure.
pub(super) const FILE: &str = "target.png";

/// The fewest points of the curves over a run.
pub(super) const MIN_POINTS: f64 = 2000.0;

/// The most points of the curves over a run (a month at a 10 s output interval is 259 200).
pub(super) const MAX_POINTS: f64 = 100_000.0;

/// Above this many orbits in the run, the curves and the track are drawn with 1 px lines, the
/// time panels' through each pixel column's lowest and highest point (a wide line through a
/// dense zigzag is drawn with spikes: plotters joins wide segments with miters).
pub(super) const DENSE_ORBITS: f64 = 30.0;

/// The shortest step of a drawn line \[px\] (see [`thin`]).
pub(super) const MIN_STEP_PX: f64 = 2.0;

/// The site's colour (as the target in the geometry figure).
const SITE: RGBColor = RGBColor(200, 0, 0);

/// The colour of passes: their shading and the track inside them.
fn pass_color() -> RGBColor {
    color(2)
}

/// The target figure's job, for a ground target only (`None` otherwise): the time axis is
/// `t` \[s\], as the other figures'.
pub(super) fn target_job(sc: &Scenario, t: (f64, f64)) -> Option<Job<'_>> {
    let motion = sc.target();
    if motion.kind() != TargetKind::Ground {
        return None;
    }
    let TargetPlace::Ground { mask_rad, .. } = *motion.place() else {
        return None;
    };
    let spec = sc.mission();
    let site = spec.target().ground?;
    let name = spec.target().name.as_str();
    let mission = spec.name.as_str();
    let interval = spec.sim.output_interval_s;
    let duration = spec.sim.duration_s;
    let passes = visible_passes(sc.passes(), t);
    let orbit_s = std::f64::consts::TAU / sc.orbit().mean_motion_rad_s();
    let dense = (t.1 - t.0) / orbit_s > DENSE_ORBITS;
    Some(job(
        FILE,
        format!(
            "Ground target {name}: the chief's elevation and range seen from the site with the passes, and its ground track"
        ),
        TALL_HEIGHT,
        move |a| {
            let looks = looks(motion, &grid(t, interval, &passes));
            let root = heading(
                a,
                &format!(
                    "{mission}: ground target {name}, the chief's elevation, range and ground track"
                ),
            )?;
            let (_, h) = root.dim_in_pixel();
            let (top, bottom) = root.split_vertically((f64::from(h) * 0.46) as u32);
            let mask_deg = mask_rad.to_degrees();
            // One panel's plot, roughly: the engine's label areas, margins and caption off.
            let (w, h) = top.dim_in_pixel();
            let px = (f64::from(w) - 146.0, f64::from(h) / 2.0 - 106.0);
            let panels = time_panels(&looks, &passes, name, mask_deg, t, px, dense);
            draw_time_panels(&top, t, &panels)?;
            let site_ll = (wrap_deg(site.longitude_deg), site.latitude_deg);
            let map = draw_map(&bottom, &looks, &passes, site_ll, name, dense)?;
            let key = Key {
                name,
                site: (site.latitude_deg, site_ll.0, site.altitude_m),
                mask_deg,
                t,
                duration,
                passes: &passes,
            };
            draw_key(&map, &key)
        },
    ))
}

/// The passes inside the time axis `t`, the one under way at its end cut there.
pub(super) fn visible_passes(passes: &[Pass], t: (f64, f64)) -> Vec<Pass> {
    passes
        .iter()
        .filter(|p| p.aos_s < t.1 && p.los_s > t.0)
        .map(|p| Pass {
            aos_s: p.aos_s.max(t.0),
            los_s: p.los_s.min(t.1),
            ..*p
        })
        .collect()
}

/// The times the curves are evaluated at \[s\]: a uniform grid over `t` (see the module docs)
/// with the passes' AOS and LOS, ascending.
pub(super) fn grid(t: (f64, f64), output_interval_s: f64, passes: &[Pass]) -> Vec<f64> {
    let span = t.1 - t.0;
    if span.is_nan() || span <= 0.0 {
        return vec![t.0];
    }
    let step = if output_interval_s > 0.0 {
        output_interval_s
    } else {
        span
    };
    let step = step.min(span / MIN_POINTS).max(span / MAX_POINTS);
    // Whole steps (a ratio a rounding error above a whole number is that number).
    let n = ((span / step) * (1.0 - 1e-12)).ceil().max(1.0) as usize;
    let mut times: Vec<f64> = (0..=n)
        .map(|k| {
            if k == n {
                t.1
            } else {
                t.0 + span * k as f64 / n as f64
            }
        })
        .chain(passes.iter().flat_map(|p| [p.aos_s, p.los_s]))
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup();
    times
}

/// The chief seen from the site at one time.
#[derive(Clone, Copy, Debug)]
struct Look {
    t_s: f64,
    elevation_deg: f64,
    range_km: f64,
    /// Geodetic latitude and longitude \[deg\], longitude in [−180, 180].
    latitude_deg: f64,
    longitude_deg: f64,
}

fn looks(motion: &TargetMotion, times: &[f64]) -> Vec<Look> {
    times
        .iter()
        .map(|&t_s| {
            let (lat, lon) = motion.chief_latitude_longitude_rad(t_s);
            Look {
                t_s,
                elevation_deg: motion.elevation_rad(t_s).unwrap_or(f64::NAN).to_degrees(),
                range_km: motion.range_m(t_s).unwrap_or(f64::NAN) / 1e3,
                latitude_deg: lat.to_degrees(),
                longitude_deg: wrap_deg(lon.to_degrees()),
            }
        })
        .collect()
}

/// A longitude in [−180, 180) \[deg\].
fn wrap_deg(lon: f64) -> f64 {
    (lon + 180.0).rem_euclid(360.0) - 180.0
}

/// Each of `columns` equal time columns of `t`: its lowest and highest point of `points`, in
/// time order (a column without a point left out).
pub(super) fn extremes(points: &[(f64, f64)], t: (f64, f64), columns: usize) -> Vec<(f64, f64)> {
    let columns = columns.max(1);
    let width = (t.1 - t.0) / columns as f64;
    let column = |x: f64| (((x - t.0) / width).floor().max(0.0) as usize).min(columns - 1);
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(2 * columns);
    let mut k = 0;
    while k < points.len() {
        let c = column(points[k].0);
        let (mut lo, mut hi) = (points[k], points[k]);
        let mut j = k + 1;
        while j < points.len() && column(points[j].0) == c {
            if points[j].1 < lo.1 {
                lo = points[j];
            }
            if points[j].1 > hi.1 {
                hi = points[j];
            }
            j += 1;
        }
        if lo.0 <= hi.0 {
            out.extend([lo, hi]);
        } else {
            out.extend([hi, lo]);
        }
        k = j;
    }
    out.dedup();
    out
}

/// `points` without those nearer than [`MIN_STEP_PX`] to the last one kept, `scale` pixels
/// per unit on each axis; the first, the last and every local extreme of y are kept. (A wide
/// line through steps shorter than a pixel is drawn ragged: its ends fall on whole pixels.)
pub(super) fn thin(points: &[(f64, f64)], scale: (f64, f64)) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(points.len());
    for (k, &p) in points.iter().enumerate() {
        let extreme = k > 0 && k + 1 < points.len() && {
            let (a, b) = (points[k - 1].1, points[k + 1].1);
            // Strictly on one side at least: a flat stretch has none, a corner is one.
            (p.1 >= a && p.1 >= b || p.1 <= a && p.1 <= b) && (p.1 != a || p.1 != b)
        };
        let far = out
            .last()
            .is_none_or(|q| ((p.0 - q.0) * scale.0).hypot((p.1 - q.1) * scale.1) >= MIN_STEP_PX);
        if far || extreme || k + 1 == points.len() {
            out.push(p);
        }
    }
    out
}

/// `points` cut into pieces at every turn sharper than a right angle (`scale` pixels per
/// unit), the turning point ending one piece and starting the next: plotters draws a wide
/// line's inner corner at such a turn far beyond it.
pub(super) fn split_sharp(points: &[(f64, f64)], scale: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut piece: Vec<(f64, f64)> = Vec::new();
    for (k, &p) in points.iter().enumerate() {
        piece.push(p);
        if k > 0 && k + 1 < points.len() {
            let (a, b) = (points[k - 1], points[k + 1]);
            let u = ((p.0 - a.0) * scale.0, (p.1 - a.1) * scale.1);
            let v = ((b.0 - p.0) * scale.0, (b.1 - p.1) * scale.1);
            if u.0 * v.0 + u.1 * v.1 < 0.0 {
                pieces.push(std::mem::replace(&mut piece, vec![p]));
            }
        }
    }
    if !piece.is_empty() {
        pieces.push(piece);
    }
    pieces
}

/// The pass bands of a panel spanning `y`, without labels.
fn pass_bands(passes: &[Pass], y: (f64, f64)) -> Vec<Band> {
    passes
        .iter()
        .map(|p| Band {
            label: String::new(),
            color: pass_color(),
            x: vec![p.aos_s, p.los_s],
            lower: vec![y.0; 2],
            upper: vec![y.1; 2],
        })
        .collect()
}

/// The elevation and range panels; `px` the size of one panel's plot \[px\], roughly;
/// `dense`: a thin line through each pixel column's lowest and highest point.
fn time_panels(
    looks: &[Look],
    passes: &[Pass],
    name: &str,
    mask_deg: f64,
    t: (f64, f64),
    px: (f64, f64),
    dense: bool,
) -> [Panel; 2] {
    let x_scale = px.0 / (t.1 - t.0);
    // A panel of one quantity of `looks`, without legend (the key beside the map explains
    // the marks); `y`: a fixed range, else the data's padded by 5 % (as the engine's).
    let panel = |title: String, y_desc: &str, f: fn(&Look) -> f64, y: Option<(f64, f64)>| {
        let mut p = Panel::new(title, y_desc);
        let points: Vec<(f64, f64)> = looks.iter().map(|l| (l.t_s, f(l))).collect();
        p.line("", color(0), points);
        let y = y.unwrap_or_else(|| p.range());
        // Fixed, so the pass bands fill it.
        p.y_range = Some(y);
        let points = std::mem::take(&mut p.lines[0].points);
        if dense {
            p.lines[0].points = extremes(&points, t, px.0.max(1.0) as usize);
            p.line_width = Some(1);
        } else {
            let scale = (x_scale, px.1 / (y.1 - y.0));
            p.lines.clear();
            for piece in split_sharp(&thin(&points, scale), scale) {
                p.line("", color(0), piece);
            }
        }
        p.bands.extend(pass_bands(passes, y));
        p
    };
    let mut el = panel(
        format!("Elevation of the chief above the horizon of {name}"),
        "elevation [deg]",
        |l| l.elevation_deg,
        Some((-90.0, 90.0)),
    );
    el.hlines.push((mask_deg, String::new()));
    let range = panel(
        format!("Range from {name} to the chief"),
        "range [km]",
        |l| l.range_km,
        None,
    );
    [el, range]
}

/// The ground track's pieces: polylines of (longitude, latitude) \[deg\], each inside a pass
/// (`true`) or outside, broken where the track wraps at ±180° (each side runs to the edge at
/// the interpolated latitude) or jumps more than 90° in longitude in one step.
pub(super) fn track_pieces(
    points: &[(f64, f64, f64)],
    passes: &[Pass],
) -> Vec<(bool, Vec<(f64, f64)>)> {
    let mut pieces: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
    let mut push = |inside: bool, a: (f64, f64), b: (f64, f64)| {
        if let Some((flag, piece)) = pieces.last_mut()
            && *flag == inside
            && piece.last() == Some(&a)
        {
            piece.push(b);
            return;
        }
        pieces.push((inside, vec![a, b]));
    };
    for w in points.windows(2) {
        let ((t0, lon0, lat0), (t1, lon1, lat1)) = (w[0], w[1]);
        let inside = passes.iter().any(|p| p.contains(0.5 * (t0 + t1)));
        let d = lon1 - lon0;
        // The shortest way round, and the edge it crosses if it wraps.
        let (d, edge) = if d > 180.0 {
            (d - 360.0, Some(-180.0))
        } else if d < -180.0 {
            (d + 360.0, Some(180.0))
        } else {
            (d, None)
        };
        if d.abs() > 90.0 || !(d.is_finite() && lat0.is_finite() && lat1.is_finite()) {
            continue;
        }
        match edge {
            None => push(inside, (lon0, lat0), (lon1, lat1)),
            Some(e) => {
                let f = if d != 0.0 { (e - lon0) / d } else { 0.0 };
                let lat = lat0 + f.clamp(0.0, 1.0) * (lat1 - lat0);
                push(inside, (lon0, lat0), (e, lat));
                push(inside, (-e, lat), (lon1, lat1));
            }
        }
    }
    pieces
}

/// The ground-track map on the left of `area`, 2:1 so a degree is as many pixels on both
/// axes, with thin lines if `dense`; returns the area right of it, for the key.
fn draw_map<'b>(
    area: &Area<'b>,
    looks: &[Look],
    passes: &[Pass],
    site: (f64, f64),
    name: &str,
    dense: bool,
) -> Result<Area<'b>, String> {
    let caption = "Ground track of the chief (geodetic latitude and longitude)";
    let caption_style = bold_style(24.0);
    let (_, text_h) = area
        .estimate_text_size(caption, &caption_style)
        .map_err(err)?;
    let title_h = text_h as i32 + 2 * (text_h as i32 / 2).min(5);
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let (margin, x_labels, y_labels) = (12, 60, 80);
    let plot_h = (h - 2 * margin - title_h - x_labels).max(10);
    // The plot's width, and the key's room beside it (at least a third of the figure).
    let plot_w = (2 * plot_h).min(2 * w / 3 - y_labels - 2 * margin);
    let plot_h = plot_w / 2;
    let map_w = plot_w + y_labels + 2 * margin;
    let (map, rest) = area.split_horizontally(map_w as u32);
    let bottom = h - margin - title_h - x_labels - plot_h;
    let degrees = |from: i32, to: i32| {
        (0..=(to - from) / 30)
            .map(|k| f64::from(from + 30 * k))
            .collect::<Vec<f64>>()
    };
    let mut chart = ChartBuilder::on(&map)
        .caption(caption, caption_style)
        .margin(margin)
        .margin_bottom(bottom.max(margin))
        .x_label_area_size(x_labels)
        .y_label_area_size(y_labels)
        .build_cartesian_2d(-180.0..180.0, -90.0..90.0)
        .map_err(err)?;
    // The graticule and its labels every 30° (plotters' own ticks are 1, 2 or 5 × 10ⁿ apart).
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .x_desc("longitude, east positive [deg]")
        .y_desc("latitude [deg]")
        .axis_desc_style(text_style(20.0))
        .draw()
        .map_err(err)?;
    let grid_style = ShapeStyle::from(&RGBColor(210, 210, 210)).stroke_width(1);
    let tick = |h: HPos, v: VPos| text_style(18.0).pos(Pos::new(h, v));
    for lon in degrees(-180, 180) {
        chart
            .draw_series(LineSeries::new([(lon, -90.0), (lon, 90.0)], grid_style))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((lon, -90.0))
                    + PathElement::new([(0, 0), (0, 6)], GREY)
                    + Text::new(short_number(lon), (0, 10), tick(HPos::Center, VPos::Top)),
            ))
            .map_err(err)?;
    }
    for lat in degrees(-90, 90) {
        chart
            .draw_series(LineSeries::new([(-180.0, lat), (180.0, lat)], grid_style))
            .map_err(err)?;
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((-180.0, lat))
                    + PathElement::new([(0, 0), (-6, 0)], GREY)
                    + Text::new(short_number(lat), (-10, 0), tick(HPos::Right, VPos::Center)),
            ))
            .map_err(err)?;
    }
    let points: Vec<(f64, f64, f64)> = looks
        .iter()
        .map(|l| (l.t_s, l.longitude_deg, l.latitude_deg))
        .collect();
    let px_per_deg = f64::from(plot_w) / 360.0;
    let pieces = track_pieces(&points, passes);
    // The track outside passes first, the passes over it.
    for inside in [false, true] {
        let style = match (inside, dense) {
            (true, false) => ShapeStyle::from(&pass_color()).stroke_width(5),
            // A pass is a short smooth arc: wide lines draw it cleanly.
            (true, true) => ShapeStyle::from(&pass_color()).stroke_width(3),
            (false, false) => ShapeStyle::from(&color(0).mix(0.8)).stroke_width(2),
            (false, true) => ShapeStyle::from(&color(0).mix(0.5)).stroke_width(1),
        };
        for (_, piece) in pieces.iter().filter(|(f, _)| *f == inside) {
            let piece = thin(piece, (px_per_deg, px_per_deg));
            chart
                .draw_series(LineSeries::new(piece, style))
                .map_err(err)?;
        }
    }
    chart
        .draw_series([
            Circle::new(site, 11, ShapeStyle::from(&SITE).stroke_width(3)),
            Circle::new(site, 4, SITE.filled()),
        ])
        .map_err(err)?;
    // The name beside the site, on the side with room for it.
    let label = bold_style(22.0).color(&SITE);
    let (text_w, text_h) = map.estimate_text_size(name, &label).map_err(err)?;
    let (text_w, text_h) = (text_w as i32, text_h as i32);
    let room = (180.0 - site.0) * px_per_deg;
    let dx = if room > f64::from(text_w) + 24.0 {
        16
    } else {
        -16 - text_w
    };
    let dy = if site.1 > 75.0 { 6 } else { -32 };
    // On a light box, so a track under it does not hide it.
    chart
        .draw_series(std::iter::once(
            EmptyElement::at(site)
                + Rectangle::new(
                    [(dx - 3, dy - 1), (dx + text_w + 3, dy + text_h + 3)],
                    WHITE.mix(0.75).filled(),
                )
                + Text::new(name.to_string(), (dx, dy), label),
        ))
        .map_err(err)?;
    Ok(rest)
}

/// What the key beside the map says.
struct Key<'k> {
    name: &'k str,
    /// Latitude \[deg\], longitude \[deg\] in [−180, 180), height \[m\].
    site: (f64, f64, f64),
    mask_deg: f64,
    t: (f64, f64),
    duration: f64,
    passes: &'k [Pass],
}

/// The key: the marks of the map, the site, the mask and the passes (as many as fit).
fn draw_key(area: &Area, k: &Key) -> DrawResult {
    let (lat, lon, alt) = k.site;
    let hemisphere = |v: f64, pos: &str, neg: &str| {
        format!(
            "{}° {}",
            short_number(v.abs()),
            if v >= 0.0 { pos } else { neg }
        )
    };
    let mut lines: Vec<(String, Option<&str>)> = vec![
        (
            "elevation, range and ground track of the chief".into(),
            Some("track"),
        ),
        (
            format!(
                "pass: elevation above the {}° mask",
                short_number(k.mask_deg)
            ),
            Some("band"),
        ),
        (
            format!("elevation mask {}°", short_number(k.mask_deg)),
            Some("mask"),
        ),
        ("ground track during a pass".into(), Some("pass")),
        (format!("site {}", k.name), Some("site")),
        (String::new(), None),
        (
            format!(
                "{}: {}, {}, {} m",
                k.name,
                hemisphere(lat, "N", "S"),
                hemisphere(lon, "E", "W"),
                short_number(alt)
            ),
            None,
        ),
    ];
    if k.t.1 < k.duration {
        lines.push((
            format!(
                "run stopped at t = {} s of {} s",
                short_number(k.t.1),
                short_number(k.duration)
            ),
            None,
        ));
    }
    let n = k.passes.len();
    lines.push((
        match n {
            0 => format!(
                "no pass in {}–{} s",
                short_number(k.t.0),
                short_number(k.t.1)
            ),
            1 => format!(
                "1 pass in {}–{} s:",
                short_number(k.t.0),
                short_number(k.t.1)
            ),
            _ => format!(
                "{n} passes in {}–{} s:",
                short_number(k.t.0),
                short_number(k.t.1)
            ),
        },
        None,
    ));
    let (_, h) = area.dim_in_pixel();
    let row = 27;
    let rows = ((h as i32 - 40) / row).max(0) as usize;
    // Two rows a pass; the last row says how many more there are when not all fit.
    let room = rows.saturating_sub(lines.len());
    let shown = if 2 * n <= room {
        n
    } else {
        room.saturating_sub(1) / 2
    };
    for (i, p) in k.passes.iter().take(shown).enumerate() {
        lines.push((
            format!(
                "{}. AOS {:.1} s, LOS {:.1} s ({:.0} s)",
                i + 1,
                p.aos_s,
                p.los_s,
                p.los_s - p.aos_s
            ),
            None,
        ));
        lines.push((
            format!(
                "    highest {:.2}° at {:.1} s, nearest {:.1} km",
                p.max_elevation_rad.to_degrees(),
                p.max_elevation_s,
                p.min_range_m / 1e3
            ),
            None,
        ));
    }
    if shown < n {
        lines.push((
            format!("… {} more (summary.json lists every pass)", n - shown),
            None,
        ));
    }
    let x0 = 20;
    let mask = ShapeStyle::from(&GREY).stroke_width(2);
    for (i, (text, mark)) in lines.iter().enumerate() {
        let y = 40 + i as i32 * row;
        if let Some(mark) = mark {
            match *mark {
                "track" => area.draw(&PathElement::new(
                    [(x0, y), (x0 + 30, y)],
                    ShapeStyle::from(&color(0).mix(0.8)).stroke_width(2),
                )),
                "band" => area.draw(&Rectangle::new(
                    [(x0 + 3, y - 8), (x0 + 27, y + 8)],
                    pass_color().mix(0.25).filled(),
                )),
                "mask" => area
                    .draw(&PathElement::new([(x0, y), (x0 + 12, y)], mask))
                    .and_then(|_| area.draw(&PathElement::new([(x0 + 18, y), (x0 + 30, y)], mask))),
                "pass" => area.draw(&PathElement::new(
                    [(x0, y), (x0 + 30, y)],
                    ShapeStyle::from(&pass_color()).stroke_width(5),
                )),
                _ => area
                    .draw(&Circle::new(
                        (x0 + 15, y),
                        11,
                        ShapeStyle::from(&SITE).stroke_width(3),
                    ))
                    .and_then(|_| area.draw(&Circle::new((x0 + 15, y), 4, SITE.filled()))),
            }
            .map_err(err)?;
        }
        let style = if mark.is_some() {
            text_style(20.0)
        } else {
            text_style(19.0)
        };
        area.draw(&Text::new(text.clone(), (x0 + 45, y - 10), style))
            .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pass(aos_s: f64, los_s: f64) -> Pass {
        Pass {
            aos_s,
            los_s,
            max_elevation_rad: 0.5,
            max_elevation_s: 0.5 * (aos_s + los_s),
            min_range_m: 1e6,
        }
    }

    #[test]
    fn the_track_is_broken_at_the_date_line_and_marks_passes() {
        // Truth by hand: from 170° to −170° is 20° east across +180°, crossed half-way, at
        // the mean latitude; the pass covers the last step only.
        let pts = [
            (0.0, 150.0, 10.0),
            (1.0, 170.0, 20.0),
            (2.0, -170.0, 30.0),
            (3.0, -150.0, 40.0),
        ];
        let pieces = track_pieces(&pts, &[pass(2.0, 3.0)]);
        assert_eq!(
            pieces,
            vec![
                (false, vec![(150.0, 10.0), (170.0, 20.0), (180.0, 25.0)]),
                (false, vec![(-180.0, 25.0), (-170.0, 30.0)]),
                (true, vec![(-170.0, 30.0), (-150.0, 40.0)]),
            ]
        );
        // Westward across −180°, and a jump of more than 90° (over a pole) left undrawn.
        let west = track_pieces(&[(0.0, -175.0, 0.0), (1.0, 175.0, -10.0)], &[]);
        assert_eq!(
            west,
            vec![
                (false, vec![(-175.0, 0.0), (-180.0, -5.0)]),
                (false, vec![(180.0, -5.0), (175.0, -10.0)]),
            ]
        );
        assert!(track_pieces(&[(0.0, 10.0, 89.0), (1.0, -170.0, 89.0)], &[]).is_empty());
    }

    #[test]
    fn the_grid_holds_the_pass_edges_and_the_passes_are_cut_to_the_axis() {
        // Truth: the passes' edges by hand, and the count of a uniform grid.
        let passes = visible_passes(
            &[pass(10.01, 20.52), pass(90.01, 130.0), pass(150.0, 160.0)],
            (0.0, 100.0),
        );
        assert_eq!(passes.len(), 2);
        assert_eq!((passes[1].aos_s, passes[1].los_s), (90.01, 100.0));
        let g = grid((0.0, 100.0), 10.0, &passes);
        // 100 s in 2000 steps (finer than the 10 s interval), and the three edges off it.
        assert_eq!(g.len(), 2001 + 3);
        assert!(g.windows(2).all(|w| w[0] < w[1]));
        assert_eq!((g[0], g[g.len() - 1]), (0.0, 100.0));
        assert!([10.01, 20.52, 90.01].iter().all(|e| g.contains(e)));
        // The output interval when it is finer than 2000 points: 6000 s every 2 s.
        assert_eq!(grid((0.0, 6000.0), 2.0, &[]).len(), 3001);
        // A long run: at most MAX_POINTS steps.
        let long = grid((0.0, 2.592e6), 10.0, &[]);
        assert_eq!(long.len(), MAX_POINTS as usize + 1);
    }

    #[test]
    fn extremes_keep_each_columns_lowest_and_highest_in_time_order() {
        // Truth by hand: four columns of 0.25 s over a rising ramp with a spike of 7 at 0.6.
        let pts: Vec<(f64, f64)> = (0..100)
            .map(|k| {
                let x = f64::from(k) / 100.0;
                (x, if k == 60 { 7.0 } else { x })
            })
            .collect();
        assert_eq!(
            extremes(&pts, (0.0, 1.0), 4),
            vec![
                (0.0, 0.0),
                (0.24, 0.24),
                (0.25, 0.25),
                (0.49, 0.49),
                (0.5, 0.5),
                (0.6, 7.0),
                (0.75, 0.75),
                (0.99, 0.99),
            ]
        );
    }

    #[test]
    fn lines_are_cut_at_sharp_turns_only() {
        // Truth by hand: turns sharper than a right angle at (1, 0) and (0.5, 1), a gentle
        // one at (2, 1).
        let pts = [(0.0, 0.0), (1.0, 0.0), (0.5, 1.0), (2.0, 1.0), (3.0, 1.5)];
        assert_eq!(
            split_sharp(&pts, (1.0, 1.0)),
            vec![
                vec![(0.0, 0.0), (1.0, 0.0)],
                vec![(1.0, 0.0), (0.5, 1.0)],
                vec![(0.5, 1.0), (2.0, 1.0), (3.0, 1.5)],
            ]
        );
    }

    #[test]
    fn thinning_keeps_the_ends_the_extremes_and_two_pixel_steps() {
        // Truth by hand: a flat line at 0.5 px a step with a one-step peak: every fourth
        // point, the peak and its feet, and the end.
        let pts: Vec<(f64, f64)> = (0..11)
            .map(|k| (f64::from(k) * 0.5, if k == 5 { 1.0 } else { 0.0 }))
            .collect();
        let th = thin(&pts, (1.0, 0.1));
        assert_eq!(
            th,
            vec![(0.0, 0.0), (2.0, 0.0), (2.5, 1.0), (3.0, 0.0), (5.0, 0.0)]
        );
    }
}
