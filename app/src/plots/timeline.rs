//! The pointing-timeline figure, `timeline.png`, drawn only for a scenario with a campaign
//! (several targets, or a `timeline`: [`Scenario::campaign`]):
//! * top: a Gantt chart, one row per target in mission order from the top, labelled with its
//!   name and priority: the target's windows as light bars, the entries flown as solid bars
//!   in the same colour, the slew into each entry after the first as a grey bar on that
//!   entry's row, and a dashed grey path for the time between entries without observing,
//!   from the end of one entry to the start of the next: with `timeline_idle: HoldLast` held
//!   on the finished entry's row until the slew (where it turns to the next row), settling on
//!   the next row after it; with `NextTarget` turning at once and following the next target
//!   on its row from the slew's end;
//! * bottom, over the same time axis: the pointing error of every plotted satellite (every
//!   one of a small formation, the chosen of a large one) as `pointing_error.png` draws it
//!   (log scale, with its settle threshold and the end of the manoeuvre), the slews shaded.
//!
//! **Units.** Time is simulated seconds from t = 0; pointing error \[arcsec\].
//!
//! **Limits.** The figure spans the time axis of the others (to the last recorded sample):
//! windows, entries and slews past it are cut there. A bar shorter than 3 px is drawn 3 px
//! wide about its middle. A target name longer than [`NAME_CHARS`] characters is cut with an
//! ellipsis in its row's label. Before the first entry the formation manoeuvres onto it
//! (nothing is drawn in the chart); after the last one it goes on pointing at its target.

use super::engine::{
    Bars, GREY, HEIGHT, Job, Panel, Spans, TALL_HEIGHT, color, draw_time_panels, heading, job,
    short_number,
};
use boresight_core::flight::TimelineIdle;
use boresight_core::scenario::schema::Target;
use boresight_core::scenario::{Campaign, Scenario};

/// The file name of the figure.
pub(super) const FILE: &str = "timeline.png";

/// The longest target name a row label shows whole \[characters\].
pub(super) const NAME_CHARS: usize = 24;

/// Above this many targets the figure is [`TALL_HEIGHT`] high, so that each row keeps room.
const TALL_ROWS: usize = 6;

/// Half the height of a window's bar and of an entry's or a slew's, in rows.
const WINDOW_HALF: f64 = 0.36;
const ENTRY_HALF: f64 = 0.22;

/// The colour of windows (light) and entries (solid): the passes' of `target.png`.
fn window_color() -> plotters::style::RGBColor {
    color(2)
}

/// The timeline figure's job, for a scenario with a campaign only (`None` otherwise): the
/// time axis is `t` \[s\], as the other figures'; `pointing` is the pointing-error panel of
/// `pointing_error.png`.
pub(super) fn timeline_job<'a>(
    sc: &'a Scenario,
    t: (f64, f64),
    pointing: &Panel,
) -> Option<Job<'a>> {
    let campaign = sc.campaign()?;
    let spec = sc.mission();
    let targets = spec.targets();
    let mut error = pointing.clone();
    error.title = "Pointing error".to_string();
    error.spans.push(Spans {
        label: "slew".to_string(),
        color: GREY,
        ranges: slews(campaign),
    });
    let panels = [gantt(targets, campaign), error];
    let mission = spec.name.as_str();
    let height = if targets.len() > TALL_ROWS {
        TALL_HEIGHT
    } else {
        HEIGHT
    };
    Some(job(
        FILE,
        "Pointing timeline: each target's windows, the entries flown and the slews between them, over the pointing error (log scale)",
        height,
        move |a| {
            draw_time_panels(
                &heading(a, &format!("{mission}: pointing timeline"))?,
                t,
                &panels,
            )
        },
    ))
}

/// The row of target `i` of `n` on the chart's y axis: the first at the top.
fn row(i: usize, n: usize) -> f64 {
    (n - 1 - i.min(n - 1)) as f64
}

/// A row's label: the target's name (cut to [`NAME_CHARS`]) and its priority.
pub(super) fn row_label(target: &Target) -> String {
    let name = if target.name.chars().count() > NAME_CHARS {
        let cut: String = target.name.chars().take(NAME_CHARS - 1).collect();
        format!("{cut}…")
    } else {
        target.name.clone()
    };
    format!("{name} (priority {})", short_number(target.priority()))
}

/// The slews flown, `[start, end]` \[s\], in time order (the empty ones left out).
fn slews(campaign: &Campaign) -> Vec<(f64, f64)> {
    let timeline = &campaign.timeline;
    (1..timeline.entries().len())
        .map(|k| timeline.slew(k))
        .filter(|(a, b)| b > a)
        .collect()
}

/// The Gantt chart of `campaign` over `targets` (in mission order): see the module docs.
pub(super) fn gantt(targets: &[Target], campaign: &Campaign) -> Panel {
    let n = targets.len().max(1);
    let timeline = &campaign.timeline;
    let entries = timeline.entries();
    let mut p = Panel::new(
        "Targets: windows, the entries flown and the slews between them",
        "",
    );
    p.y_range = Some((-0.5, n as f64 - 0.5));
    p.y_ticks = Some(
        targets
            .iter()
            .enumerate()
            .map(|(i, tg)| (row(i, n), row_label(tg)))
            .collect(),
    );
    let span = |a: f64, b: f64, y: f64, half: f64| (a, b, y - half, y + half);
    p.bars.push(Bars {
        label: "window".to_string(),
        color: window_color(),
        solid: false,
        rects: campaign
            .windows
            .iter()
            .enumerate()
            .flat_map(|(i, ws)| {
                ws.iter()
                    .map(move |&(a, b)| span(a, b, row(i, n), WINDOW_HALF))
            })
            .collect(),
    });
    p.bars.push(Bars {
        label: "entry flown".to_string(),
        color: window_color(),
        solid: true,
        rects: entries
            .iter()
            .map(|e| span(e.from_s, e.to_s, row(e.target, n), ENTRY_HALF))
            .collect(),
    });
    let mut slew_bars = Vec::new();
    let mut idle_label = match timeline.idle() {
        TimelineIdle::HoldLast => "held, then settling",
        TimelineIdle::NextTarget => "on the next target early",
    };
    for k in 1..entries.len() {
        let (prev, next) = (&entries[k - 1], &entries[k]);
        let (a, b) = timeline.slew(k);
        let (y0, y1) = (row(prev.target, n), row(next.target, n));
        if b > a {
            slew_bars.push(span(a, b, y1, ENTRY_HALF));
        }
        // From the finished entry to the slew, up or down to the next row; then from the
        // slew's end to the entry.
        let mut path = vec![(prev.to_s, y0), (a, y0), (a, y1)];
        path.dedup();
        let mut tail = vec![(b, y1), (next.from_s, y1)];
        tail.dedup();
        for piece in [path, tail].into_iter().filter(|q| q.len() > 1) {
            p.dashed(idle_label, GREY, piece);
            idle_label = "";
        }
    }
    p.bars.push(Bars {
        label: "slew".to_string(),
        color: GREY,
        solid: true,
        rects: slew_bars,
    });
    p
}

#[cfg(test)]
/// Two targets fixed in LVLH, the second of priority 2, and a `Manual` timeline: T1 over
/// 600–1400 s, T2 over 1600–3000 s (the `timeline.png` check of the brief).
const TWO_TARGETS: &str = r#"Mission(
    name: "two targets",
    orbit: (radius_m: 7200000.0),
    targets: [
        (name: "T1", position_m: (100.0, -100.0, 100.0)),
        (name: "T2", position_m: (-100.0, -100.0, 100.0), priority: 2.0),
    ],
    satellites: [
        (name: "A", position_m: (86.60254037844386, 0.0, -50.0)),
        (name: "B", position_m: (-86.60254037844386, 0.0, -50.0)),
        (name: "C", position_m: (0.0, 0.0, 100.0)),
    ],
    maneuver_s: 600.0,
    guidance: (structure: Attitude),
    sim: (duration_s: 3000.0),
    timeline: Manual([
        (target: "T1", from_s: 600.0, to_s: 1400.0),
        (target: "T2", from_s: 1600.0, to_s: 3000.0),
    ]),
)"#;

#[cfg(test)]
pub(super) fn two_targets() -> Scenario {
    Scenario::new(crate::mission::parse(TWO_TARGETS, "two targets").unwrap()).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plots::engine::{WIDTH, render};

    #[test]
    fn the_chart_has_a_row_per_target_and_a_bar_per_entry_and_slew() {
        // Truth: the mission file's targets and entries, written above; the slew lies between
        // the entries, in T2's row.
        let sc = two_targets();
        let campaign = sc.campaign().unwrap();
        let p = gantt(sc.mission().targets(), campaign);
        let ticks = p.y_ticks.clone().unwrap();
        assert_eq!(
            ticks,
            [
                (1.0, "T1 (priority 1)".to_string()),
                (0.0, "T2 (priority 2)".to_string())
            ]
        );
        let [windows, entries, slews] = [&p.bars[0], &p.bars[1], &p.bars[2]];
        assert!(!windows.solid && entries.solid && slews.solid);
        // LVLH targets: one window each, the whole run.
        let whole: Vec<(f64, f64)> = windows.rects.iter().map(|r| (r.0, r.1)).collect();
        assert_eq!(whole, [(0.0, 3000.0), (0.0, 3000.0)]);
        let flown: Vec<(f64, f64, f64)> = entries
            .rects
            .iter()
            .map(|r| (r.0, r.1, 0.5 * (r.2 + r.3)))
            .collect();
        assert_eq!(flown, [(600.0, 1400.0, 1.0), (1600.0, 3000.0, 0.0)]);
        assert_eq!(slews.rects.len(), 1);
        let (a, b, lo, hi) = slews.rects[0];
        assert!(1400.0 <= a && a < b && b <= 1600.0, "slew {a}–{b}");
        assert_eq!(0.5 * (lo + hi), 0.0);
        assert_eq!(campaign.timeline.slew(1), (a, b));
        // The dashed path: held on T1's row to the slew, then down to T2's; settling on T2's
        // row from the slew's end to the entry. One legend entry for both.
        let path: Vec<&Vec<(f64, f64)>> = p.lines.iter().map(|l| &l.points).collect();
        assert_eq!(
            path,
            [
                &vec![(1400.0, 1.0), (a, 1.0), (a, 0.0)],
                &vec![(b, 0.0), (1600.0, 0.0)]
            ]
        );
        assert!(p.lines.iter().all(|l| l.dashed));
        assert_eq!(p.lines.iter().filter(|l| !l.label.is_empty()).count(), 1);
        // A long name is cut in the label, whole up to NAME_CHARS.
        let mut tg = sc.mission().targets()[1].clone();
        tg.name = "x".repeat(NAME_CHARS);
        assert_eq!(row_label(&tg), format!("{} (priority 2)", tg.name));
        tg.name.push('y');
        assert_eq!(
            row_label(&tg),
            format!("{}… (priority 2)", "x".repeat(NAME_CHARS - 1))
        );
    }

    #[test]
    fn drawing_the_timeline_gives_a_png_with_its_bars() {
        // Truth: the decoded PNG's size is the job's; the entries' solid colour covers their
        // bars' area (the one line of that colour, satellite C's, covers far less); the slew's
        // bar is found as the grey pixels that go when it is left out of the same chart.
        let sc = two_targets();
        // A pointing error decaying from 1000 arcsec, 50 arcsec during 1400–1600 s.
        let error: Vec<(f64, f64)> = (0..=300)
            .map(|k| {
                let t = 10.0 * f64::from(k);
                let e = if (1400.0..1600.0).contains(&t) {
                    50.0
                } else {
                    1e3 * (-t / 100.0).exp() + 1e-3
                };
                (t, e)
            })
            .collect();
        let mut pointing = Panel::new("", "pointing error [arcsec]").log();
        for (i, name) in ["A", "B", "C"].iter().enumerate() {
            pointing.line(*name, color(i), error.clone());
        }
        let job = timeline_job(&sc, (0.0, 3000.0), &pointing).unwrap();
        assert_eq!((job.file.as_str(), job.height), (FILE, HEIGHT));
        let png = render(&job.file, WIDTH, job.height, |a| (job.draw)(a)).unwrap();
        let dec = png::Decoder::new(std::io::Cursor::new(png));
        let mut r = dec.read_info().unwrap();
        assert_eq!((r.info().width, r.info().height), (WIDTH, HEIGHT));
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        r.next_frame(&mut buf).unwrap();
        let count = |buf: &[u8], c: plotters::style::RGBColor| {
            buf.chunks(3)
                .filter(|p| (p[0], p[1], p[2]) == (c.0, c.1, c.2))
                .count()
        };
        // The entries: 2200 s of the run's 3000 over a plot some 1150 px wide, 0.44 of a row
        // some 170 px high: about 60 000 pixels (82 487 drawn); more than 50 000 asked.
        let entry = count(&buf, window_color());
        assert!(entry > 50_000, "{entry} entry pixels");
        let pixels = |p: &Panel| {
            let png = render(FILE, WIDTH, HEIGHT, |a| {
                draw_time_panels(a, (0.0, 3000.0), std::slice::from_ref(p))
            })
            .unwrap();
            let mut r = png::Decoder::new(std::io::Cursor::new(png))
                .read_info()
                .unwrap();
            let mut buf = vec![0; r.output_buffer_size().unwrap()];
            r.next_frame(&mut buf).unwrap();
            buf
        };
        let chart = gantt(sc.mission().targets(), sc.campaign().unwrap());
        let mut without = chart.clone();
        without.bars[2].rects.clear();
        let slew = count(&pixels(&chart), GREY) - count(&pixels(&without), GREY);
        // At least MIN_BAR_PX (3 px) wide over 0.44 of a row some 400 px high (2016 drawn:
        // the slew is about 11 px).
        assert!(slew > 3 * 150, "{slew} slew pixels");
    }
}
