//! The formation geometry figure: three orthogonal views (x–y, x–z, z–y) and a legend panel.
//!
//! **Frames and units.** LVLH metres (x along-track, y radial out, z orbit normal), each view
//! with equal scales on its two axes.
//!
//! **Limits.** A target farther than four formation sizes is drawn as an arrow at the view's
//! edge with its range; non-finite positions are left out of the view bounds.

use super::engine::{
    Area, DrawResult, GREY, axis_label, bold_style, clip_polyline, color, err, heading,
    short_number, text_style,
};
use boresight_core::planner::Aim;
use boresight_core::scenario::Scenario;
use boresight_core::sim::SatelliteSummary;
use nalgebra::Vector3;
use plotters::prelude::*;

/// An orthogonal projection of LVLH: the three views of the geometry figure, which the
/// workbench's geometry view cycles through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Projection {
    /// x across, y (radial) up: the orbit plane, +z out of the screen.
    XY,
    /// x across, z (orbit normal) up: the local horizontal, −y out of the screen.
    XZ,
    /// z across, y up: along-track, −x out of the screen.
    ZY,
}

impl Projection {
    /// The three, in the figure's order.
    pub const ALL: [Projection; 3] = [Projection::XY, Projection::XZ, Projection::ZY];

    /// The LVLH axes `(across, up, depth)`.
    pub fn axes(self) -> (usize, usize, usize) {
        match self {
            Projection::XY => (0, 1, 2),
            Projection::XZ => (0, 2, 1),
            Projection::ZY => (2, 1, 0),
        }
    }

    /// +1 if the depth axis points out of the screen (towards the viewer), −1 if into it:
    /// `(e_across × e_up) · e_depth`.
    pub fn depth_sign(self) -> f64 {
        match self {
            Projection::XY => 1.0,
            Projection::XZ | Projection::ZY => -1.0,
        }
    }

    /// What the view looks at.
    pub fn plane(self) -> &'static str {
        match self {
            Projection::XY => "orbit plane",
            Projection::XZ => "local horizontal",
            Projection::ZY => "along-track",
        }
    }

    /// Its name: the axes across and up joined by `dash`, then `suffix` and the plane, as in
    /// `x–y view (orbit plane)`.
    pub fn name(self, dash: &str, suffix: &str) -> String {
        let (u, v, _) = self.axes();
        let letter = ["x", "y", "z"];
        format!(
            "{}{dash}{}{suffix} ({})",
            letter[u],
            letter[v],
            self.plane()
        )
    }

    /// The next one, cycling.
    pub fn next(self) -> Projection {
        match self {
            Projection::XY => Projection::XZ,
            Projection::XZ => Projection::ZY,
            Projection::ZY => Projection::XY,
        }
    }
}

/// The formation in three orthogonal views (x–y, x–z, z–y) with a legend panel: start
/// positions, planned positions after the rotation, the flown paths, the centroid before and
/// after, and each satellite's line of sight to the target. A target farther than four
/// formation sizes is drawn as an arrow at the view's edge with its range.
///
/// `paths` are the flown paths of the satellites `plotted` (indices in the mission); the others'
/// final positions come from `summaries`. A formation of more than 12 satellites names, and
/// draws lines of sight for, only the plotted ones, with smaller markers.
pub(super) fn geometry(
    area: &Area,
    sc: &Scenario,
    summaries: &[SatelliteSummary],
    plotted: &[usize],
    paths: &[Vec<Vector3<f64>>],
) -> DrawResult {
    let spec = sc.mission();
    let plan = sc.plan();
    // A moving target is drawn where it is at t = 0 (a star as a far point along it).
    let target = match sc.target().aim(0.0) {
        Aim::Point(p) => p,
        Aim::Direction(d) => {
            plan.formation.centroid_h_m + d * (1e3 * plan.formation.radius_m.max(1.0))
        }
    };
    let start: Vec<Vector3<f64>> = spec
        .satellites
        .iter()
        .map(|s| Vector3::from(s.position_m))
        .collect();
    let after: Vec<Vector3<f64>> = plan.satellites.iter().map(|p| p.r_after_h_m).collect();
    let finals: Vec<Vector3<f64>> = start
        .iter()
        .enumerate()
        .map(|(i, r0)| match plotted.binary_search(&i) {
            Ok(j) => paths[j].last().copied().unwrap_or(*r0),
            Err(_) => summaries.get(i).map_or(*r0, |s| s.final_r_h_m),
        })
        .collect();
    let large = boresight_core::scenario::PerSatellite::formation_level(start.len());
    // Whether satellite i is named and has its line of sight drawn.
    let named = |i: usize| !large || plotted.binary_search(&i).is_ok();
    let marker = if large { 4 } else { 9 };
    // Satellite i's colour: its own in a small formation; in a large one the chosen satellites'
    // (by their place among the plotted, as in the other figures) and grey for the rest.
    let tint = |i: usize| match plotted.binary_search(&i) {
        Ok(j) if large => color(j),
        _ if large => GREY,
        _ => color(i),
    };
    let centroid = plan.formation.centroid_h_m;
    // The view: every position and path, and the target if it is near.
    let mut pts: Vec<Vector3<f64>> = start.iter().chain(&after).copied().collect();
    pts.extend(paths.iter().flatten());
    pts.extend(&finals);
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
    let axis = ["x [m]", "y [m]", "z [m]"];
    for (cell, view) in cells.iter().zip(Projection::ALL) {
        let (u, v, _) = view.axes();
        let title = view.name("–", " view");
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
        for (i, r) in after.iter().enumerate().filter(|(i, _)| named(*i)) {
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
                        ShapeStyle::from(&tint(i).mix(0.8)).stroke_width(2),
                    ))
                    .map_err(err)?;
            }
        }
        for (j, path) in paths.iter().enumerate() {
            chart
                .draw_series(LineSeries::new(
                    path.iter().map(p2),
                    ShapeStyle::from(&tint(plotted[j]).mix(0.6)).stroke_width(2),
                ))
                .map_err(err)?;
        }
        for (i, ((r0, r1), rf)) in start.iter().zip(&after).zip(&finals).enumerate() {
            let c = tint(i);
            chart
                .draw_series([
                    Circle::new(p2(r0), marker, ShapeStyle::from(&c).stroke_width(3)),
                    Circle::new(p2(r1), marker, c.filled()),
                ])
                .map_err(err)?;
            chart
                .draw_series(std::iter::once(Cross::new(
                    p2(rf),
                    marker * 7 / 9,
                    ShapeStyle::from(&BLACK).stroke_width(2),
                )))
                .map_err(err)?;
            if !named(i) {
                continue;
            }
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
    if large {
        lines.push((
            format!(
                "{} satellites; named, with paths: the {} with their own figures",
                spec.satellites.len(),
                plotted.len()
            ),
            None,
        ));
    }
    for (i, s) in spec
        .satellites
        .iter()
        .enumerate()
        .filter(|(i, _)| named(*i))
    {
        lines.push((
            format!(
                "{}: γ = {:.4}°, slew {:.4}°",
                s.name,
                plan.satellites[i].gamma_rad.to_degrees(),
                plan.satellites[i].slew_rad.to_degrees()
            ),
            Some(("dot", tint(i))),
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

pub(super) fn bounds(pts: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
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
