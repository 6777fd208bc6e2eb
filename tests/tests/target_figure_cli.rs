//! End-to-end: the report's ground-target figure, `target.png`. A mission with a ground site
//! (`missions/ground_pass.ron`) gets it; missions with a point fixed in LVLH
//! (`missions/kr0865904.ron`) or a star (`missions/star_pointing.ron`) do not. The figure is
//! not blank, and its pass shading is there when the run holds a pass and not when it ends
//! before AOS.
//!
//! Truths: a PNG decoder independent of the renderer (the `png` crate's reader) for sizes and
//! pixels; the pass's AOS (≈ 1476.5 s, computed independently in `moving_target.rs`) for
//! where a run of 1000 s ends without one; the file system for what was written.

mod common;

use common::{MIN_COLOURED, MIN_VARIANCE, batch, check_report, decode, pixel_stats, root, stderr};

/// The pass shading: the pass colour (Tableau green, 44 160 44) at a quarter over the white
/// or light grey of a panel, a light green.
fn shaded(p: &[u8]) -> bool {
    let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
    r > 180 && b > 180 && g - r > 20 && g - b > 20
}

/// Writes the report of `mission` (under `missions/`) with `extra` arguments; returns the
/// names of its PNG files and the report's directory.
fn report(mission: &str, extra: &[&str]) -> (Vec<String>, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let path = root().join("missions").join(mission);
    let o = batch(path.to_str().unwrap(), dir.path(), extra);
    assert_eq!(o.status.code(), Some(0), "{mission}: {}", stderr(&o));
    (check_report(dir.path()), dir)
}

#[test]
fn a_ground_target_gets_the_target_figure_with_its_pass_shaded() {
    let (names, dir) = report("ground_pass.ron", &[]);
    assert!(names.iter().any(|n| n == "target.png"), "{names:?}");
    let md = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(
        md.contains("(target.png)"),
        "report.md does not link target.png"
    );
    let (w, h, rgb) = decode(&dir.path().join("target.png"));
    assert_eq!((w, h), (1600, 1200));
    let (var, coloured) = pixel_stats(&rgb);
    assert!(
        var > MIN_VARIANCE && coloured > MIN_COLOURED,
        "blank? variance {var}, coloured {coloured}"
    );
    // The pass (443 s of 3000) shaded across two panels some 1450 px wide and 150 px high:
    // tens of thousands of pixels. The key's swatch alone is a few hundred.
    let pass = rgb.chunks(3).filter(|p| shaded(p)).count();
    assert!(pass > 20_000, "{pass} shaded pixels");

    // Cut before AOS: the figure is still drawn, with no pass shaded.
    let (names, dir) = report("ground_pass.ron", &["--duration", "1000"]);
    assert!(names.iter().any(|n| n == "target.png"), "{names:?}");
    let (_, _, rgb) = decode(&dir.path().join("target.png"));
    let (var, coloured) = pixel_stats(&rgb);
    assert!(var > MIN_VARIANCE && coloured > MIN_COLOURED);
    let pass = rgb.chunks(3).filter(|p| shaded(p)).count();
    assert!(pass < 2_000, "{pass} shaded pixels without a pass");
}

#[test]
fn other_targets_get_no_target_figure() {
    for mission in ["kr0865904.ron", "star_pointing.ron"] {
        let (names, _dir) = report(mission, &["--duration", "300"]);
        assert!(
            !names.iter().any(|n| n == "target.png"),
            "{mission}: {names:?}"
        );
        assert!(names.iter().any(|n| n == "geometry.png"), "{mission}");
    }
}
