//! Saving an edited mission into the text it was loaded from: comments, layout and the fields
//! left to their defaults are kept wherever nothing changed.
//!
//! **What.** [`to_ron_preserving`] returns `original` byte for byte when the mission is the one
//! `original` describes, and otherwise `original` with only the changed values rewritten. The
//! result always reads back (with [`super::parse`]) to exactly the mission given; whenever that
//! cannot be ensured it is [`super::to_ron`]'s full text instead.
//!
//! **How.** `original` is read into the old mission; the old and the new mission are both
//! serialised compactly (the same serde data, so equal values give equal text), and the three
//! texts — old, new, original — are parsed into span trees of RON values (structs, tuples,
//! lists, named values such as enum variants, and atoms: numbers, strings, identifiers; the
//! scan skips strings, raw strings, characters and comments). The old and new trees are walked
//! together, and the original's tree alongside:
//!
//! * a value that differs and is written in the original has exactly its span replaced by the
//!   new value's text (one line if it fits in 100 columns, else one entry a line, indented to
//!   where it stands); a tuple such as a position is compared element by element, so one
//!   changed coordinate rewrites one number;
//! * a field that differs but is not written in the original (it was at its default) is
//!   inserted as `name: value,` into the struct that encloses it, after its nearest written
//!   predecessor, one line with its siblings' indentation (or inline in a struct written on
//!   one line); an omitted struct is inserted with only its fields that changed
//!   (`control: (k1: 0.2)`), and if that does not read back, with all of them;
//! * a field the serialiser now leaves out (an option set to none, such as the target's
//!   `position_m` when it becomes a ground site) is removed with its line; a field written
//!   in the original whose new value is its default but still serialised is kept, with the
//!   new value;
//! * a list whose length changed is matched element by element (the longest common
//!   subsequence of equal elements): removed elements are deleted with their lines, changed
//!   ones patched in place, and an added element is written as a copy of its neighbour's text
//!   patched to the new value, its comments left out (so it has the same layout and leaves
//!   the same fields to their defaults), or in full if the list was empty;
//! * an enum whose variant changed, or any value whose shape differs, is replaced whole.
//!
//! The patched text is then parsed again and compared with the mission; if it differs, or
//! anything on the way could not be matched, the full [`super::to_ron`] text is returned.
//! A value written whole (a new section, a replaced value) and a field inserted where the old
//! value was not serialised (so its default is unknown here) are then trimmed: each field that
//! the text reads back the same without is dropped, one at a time, so that a new `sensors`
//! section reads `sensors: (star_trackers: [(reference_direction: (0.0, 0.0, 1.0))])` rather
//! than every default of the gyro and the tracker. Each trial is a parse of the mission.
//!
//! **Limits.** Comments inside a value that is replaced whole (a changed enum variant, a
//! reshaped value, a list that was empty) are lost with it. New lines are indented with four
//! spaces a level beyond their siblings'. The fallback to [`super::to_ron`] writes every field
//! and no comment; it is taken for an original that does not parse (or reads to a mission with
//! a NaN, which never compares equal), and was not needed for any of the edits the tests
//! make to the mission files shipped. Maps (`{ … }`) are treated as single values. A new
//! element copies its neighbour's text, so it also copies that neighbour's explicitly written
//! defaults. Trimming costs a parse of the whole mission per field of a value written whole.
//!
//! **Where.** The span trees are read in `tree`; the walk over them is `diff`, and the
//! edits it makes of the original (layout, insertion, removal) are in `patch`; a new or
//! replaced value is written by `render`, and what it need not write is dropped in `trim`.

mod diff;
mod patch;
mod render;
mod tree;
mod trim;

use super::{Mission, ron_options, to_ron};
use patch::{Ctx, Edit, apply};
use tree::Parser;
use trim::trim;

/// The mission as RON, keeping `original`'s text (comments, layout, fields left to defaults)
/// wherever nothing changed; falls back to [`to_ron`] when `original` does not parse or the
/// patched text would not read back to `mission`.
pub fn to_ron_preserving(original: &str, mission: &Mission) -> String {
    preserve(original, mission).unwrap_or_else(|| to_ron(mission))
}

/// The patched text, or `None` when it cannot be made (or would not read back to `mission`).
fn preserve(original: &str, mission: &Mission) -> Option<String> {
    let old = read(original)?;
    if old == *mission {
        return Some(original.to_string());
    }
    let (a_src, b_src) = (compact(&old)?, compact(mission)?);
    let (a, b) = (Parser::document(&a_src)?, Parser::document(&b_src)?);
    let o = Parser::document(original)?;
    // First with omitted structs inserted with only their changed fields, then in full.
    for minimal in [true, false] {
        let mut ctx = Ctx {
            a: &a_src,
            b: &b_src,
            o: original,
            comments: &o.comments,
            minimal,
            uncertain: false,
            edits: Vec::new(),
        };
        if ctx.diff(&a.root, &b.root, &o.root).is_none() {
            continue;
        }
        let edits = ctx.edits;
        let reads_back = |edits: &[Edit]| {
            apply(original, 0, edits).filter(|text| read(text).as_ref() == Some(mission))
        };
        let Some(text) = reads_back(&edits) else {
            continue;
        };
        return Some(trim(edits, text, reads_back));
    }
    None
}

/// The mission `text` describes, checked or not (an invalid mission being edited is saved as
/// faithfully as a valid one).
fn read(text: &str) -> Option<Mission> {
    ron_options().from_str(text).ok()
}

/// The mission as RON without whitespace or struct names: equal values, equal text.
fn compact(mission: &Mission) -> Option<String> {
    ron_options().to_string(mission).ok()
}

#[cfg(test)]
mod tests {
    use super::super::{GroundSite, Satellite, parse};
    use super::*;
    use boresight_core::scenario::schema::Celestial;

    fn missions_dir() -> std::path::PathBuf {
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions")
    }

    fn file(name: &str) -> String {
        std::fs::read_to_string(missions_dir().join(name)).unwrap()
    }

    /// Saves `mission` into `original`, checks that it reads back to `mission`, and returns
    /// the text.
    fn saved(original: &str, mission: &Mission) -> String {
        let text = to_ron_preserving(original, mission);
        assert_eq!(&parse(&text, "saved").unwrap(), mission, "{text}");
        text
    }

    /// The lines of `after` not in `before`, by a line diff (longest common subsequence).
    fn changed_lines<'t>(before: &str, after: &'t str) -> Vec<&'t str> {
        let (b, a): (Vec<_>, Vec<_>) = (before.lines().collect(), after.lines().collect());
        let mut lcs = vec![vec![0usize; a.len() + 1]; b.len() + 1];
        for i in (0..b.len()).rev() {
            for j in (0..a.len()).rev() {
                lcs[i][j] = if b[i] == a[j] {
                    lcs[i + 1][j + 1] + 1
                } else {
                    lcs[i + 1][j].max(lcs[i][j + 1])
                };
            }
        }
        let (mut i, mut j, mut added) = (0, 0, Vec::new());
        while j < a.len() {
            if i < b.len() && b[i] == a[j] {
                i += 1;
                j += 1;
            } else if i < b.len() && lcs[i + 1][j] >= lcs[i][j + 1] {
                i += 1;
            } else {
                added.push(a[j]);
                j += 1;
            }
        }
        added
    }

    /// The lines of `before` not in `after`.
    fn removed_lines<'t>(before: &'t str, after: &str) -> Vec<&'t str> {
        changed_lines(after, before)
    }

    fn comments(text: &str) -> Vec<&str> {
        text.lines()
            .filter(|l| l.trim_start().starts_with("//"))
            .collect()
    }

    #[test]
    fn every_mission_file_is_kept_byte_for_byte_when_unchanged() {
        let mut names: Vec<_> = std::fs::read_dir(missions_dir())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "ron"))
            .collect();
        names.sort();
        assert!(names.len() > 10);
        for path in names {
            let text = std::fs::read_to_string(&path).unwrap();
            let m = parse(&text, "m").unwrap();
            assert_eq!(saved(&text, &m), text, "{}", path.display());
        }
    }

    #[test]
    fn a_moved_satellite_changes_its_line_only() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        m.satellites[1].position_m = [-80.0, 0.25, -55.5];
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["        (name: \"B\", position_m: (-80.0, 0.25, -55.5)),"]
        );
        assert_eq!(
            removed_lines(&text, &out),
            ["        (name: \"B\", position_m: (-86.60254037844386, 0.0, -50.0)),"]
        );
        assert_eq!(comments(&out).len(), 26);
        assert_eq!(comments(&out), comments(&text));
        // One coordinate: one number.
        m.satellites[1].position_m = [-86.60254037844386, 0.0, 1e-17];
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["        (name: \"B\", position_m: (-86.60254037844386, 0.0, 1e-17)),"]
        );
    }

    #[test]
    fn a_field_left_to_its_default_is_inserted_beside_its_siblings() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        // In a struct written one field a line.
        m.orbit.ut1_minus_utc_s = -0.25;
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["        ut1_minus_utc_s: -0.25,"]
        );
        assert!(removed_lines(&text, &out).is_empty());
        assert!(out.contains("epoch_utc: \"2027-03-21T01:30:00Z\",\n        ut1_minus_utc_s"));
        // A whole section left out: only its changed field.
        let mut m = parse(&text, "m").unwrap();
        m.control.k1 = 0.3;
        let out = saved(&text, &m);
        assert_eq!(changed_lines(&text, &out), ["    control: (k1: 0.3),"]);
        assert!(removed_lines(&text, &out).is_empty());
        // In a struct written on one line: the line, nothing else.
        let mut m = parse(&text, "m").unwrap();
        m.sim.seed = 7;
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["    sim: (duration_s: 3000.0, output_interval_s: 2.0, seed: 7),"]
        );
        assert_eq!(comments(&out), comments(&text));
        // Set back to its default, a field written stays written.
        let mut m = parse(&text, "m").unwrap();
        m.sim.output_interval_s = 10.0;
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["    sim: (duration_s: 3000.0, output_interval_s: 10.0),"]
        );
    }

    #[test]
    fn satellites_added_and_removed_keep_the_others_and_the_comments() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        m.satellites.push(Satellite::at("D", [0.0, 10.0, 0.0]));
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["        (name: \"D\", position_m: (0.0, 10.0, 0.0)),"]
        );
        assert!(removed_lines(&text, &out).is_empty());
        assert_eq!(comments(&out), comments(&text));
        // The first one removed.
        let mut m = parse(&text, "m").unwrap();
        m.satellites.remove(0);
        let out = saved(&text, &m);
        assert!(changed_lines(&text, &out).is_empty());
        assert_eq!(
            removed_lines(&text, &out),
            ["        (name: \"A\", position_m: (86.60254037844386, 0.0, -50.0)),"]
        );
        // One removed and one added with fields its neighbour leaves out, in a file that
        // writes a satellite over several lines with comments.
        let text = file("all_fields.ron");
        let mut m = parse(&text, "m").unwrap();
        let mut extra = m.satellites[0].clone();
        extra.name = "echo".into();
        extra.mass_kg = 99.0;
        m.satellites.remove(1);
        m.satellites.push(extra);
        let out = saved(&text, &m);
        let kept: Vec<_> = comments(&text)
            .into_iter()
            .filter(|c| !c.contains("90 degrees about body +x"))
            .collect();
        for c in kept {
            assert!(out.contains(c), "{c} lost:\n{out}");
        }
    }

    #[test]
    fn the_target_changes_kind() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        // A ground site becomes a point fixed in LVLH.
        m.target_mut().ground = None;
        m.target_mut().elevation_mask_deg = None;
        m.target_mut().position_m = Some([100.0, -100.0, 100.0]);
        let out = saved(&text, &m);
        assert!(
            !out.contains("ground:") && !out.contains("elevation_mask_deg"),
            "{out}"
        );
        assert_eq!(
            changed_lines(&text, &out),
            ["        position_m: (100.0, -100.0, 100.0),"]
        );
        assert_eq!(
            removed_lines(&text, &out),
            [
                "        ground: (latitude_deg: 36.37, longitude_deg: 127.36, altitude_m: 80.0),",
                "        elevation_mask_deg: 10.0,"
            ]
        );
        assert_eq!(comments(&out), comments(&text));
        // And a star.
        let mut m = parse(&text, "m").unwrap();
        m.target_mut().ground = None;
        m.target_mut().elevation_mask_deg = None;
        m.target_mut().celestial = Some(Celestial {
            ra_deg: 279.23473,
            dec_deg: 38.78369,
        });
        let out = saved(&text, &m);
        assert!(out.contains("        celestial: (ra_deg: 279.23473, dec_deg: 38.78369),\n"));
        assert_eq!(comments(&out), comments(&text));
        // A star becomes a ground site, in a target written on one line.
        let text = file("star_pointing.ron");
        let mut m = parse(&text, "m").unwrap();
        m.target_mut().celestial = None;
        m.target_mut().ground = Some(GroundSite {
            latitude_deg: 36.37,
            longitude_deg: 127.36,
            altitude_m: 0.0,
        });
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["    target: (name: \"Vega\", ground: (latitude_deg: 36.37, longitude_deg: 127.36)),"]
        );
    }

    #[test]
    fn a_name_with_quotes_and_unicode_is_escaped_in_place() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        m.satellites[2].name = "Ωmega \"the third\" \\ ☄".into();
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["        (name: \"Ωmega \\\"the third\\\" \\\\ ☄\", position_m: (0.0, 0.0, 100.0)),"]
        );
        assert_eq!(comments(&out), comments(&text));
    }

    #[test]
    fn a_new_section_is_written_without_its_defaults() {
        use boresight_core::scenario::schema::{Sensors, StarTracker};
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        let gyro = boresight_core::scenario::schema::Gyro {
            dt_s: 1.0,
            ..Default::default()
        };
        m.sensors = Some(Sensors {
            gyro,
            star_trackers: vec![StarTracker::seed2([0.0, 0.0, 1.0])],
        });
        m.wheels.unload = None;
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            [
                "    sensors: (gyro: (dt_s: 1.0), star_trackers: [(reference_direction: (0.0, 0.0, 1.0))]),",
                "    wheels: (unload: None),",
            ]
        );
        assert!(removed_lines(&text, &out).is_empty());
    }

    #[test]
    fn an_enum_variant_change_replaces_the_value() {
        let text = file("ground_pass.ron");
        let mut m = parse(&text, "m").unwrap();
        m.guidance.structure = boresight_core::guidance::Structure::FixedAt { t_s: 1699.8 };
        let out = saved(&text, &m);
        assert_eq!(
            changed_lines(&text, &out),
            ["    guidance: (structure: FixedAt(t_s: 1699.8)),"]
        );
    }

    #[test]
    fn edits_to_every_mission_file_keep_its_comments() {
        for entry in std::fs::read_dir(missions_dir()).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|x| x != "ron") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let mut m = parse(&text, "m").unwrap();
            m.name.push_str(" (edited)");
            m.sim.seed += 1;
            m.control.kq[1] *= 1.5;
            m.satellites[0].mass_kg += 1.0;
            let mut extra = m.satellites.last().unwrap().clone();
            extra.name = "extra".into();
            extra.position_m[2] += 7.0;
            m.satellites.push(extra);
            let out = saved(&text, &m);
            assert_eq!(
                comments(&out),
                comments(&text),
                "{}:\n{out}",
                path.display()
            );
            // The new satellite is a copy of the last one's text (its comments left out).
            let added = changed_lines(&text, &out);
            assert!(
                added.iter().any(|l| l.contains("\"extra\"")),
                "{}:\n{out}",
                path.display()
            );
            assert!(added.len() <= 30, "{}:\n{out}", path.display());
        }
    }

    #[test]
    fn edits_of_every_section_are_patched_not_rewritten() {
        use boresight_core::scenario::schema::{
            Drag, Estimator, Magnetic, PerSatellite, Sensors, StarTracker, ThrusterPulse,
        };
        type Edit = (&'static str, fn(&mut Mission));
        let edits: Vec<Edit> = vec![
            ("j2 and drag", |m| {
                m.perturbations.j2 = !m.perturbations.j2;
                m.perturbations.drag = Some(Drag::default());
            }),
            ("no drag, a dipole", |m| {
                m.perturbations.drag = None;
                m.perturbations.magnetic = Some(Magnetic {
                    dipole_am2: [0.1, 0.0, -0.2],
                });
            }),
            ("sensors off", |m| {
                m.sensors = None;
                m.estimator = None;
                m.sensing = None;
            }),
            ("a tracker more", |m| {
                let s = m.sensors.get_or_insert(Sensors {
                    gyro: Default::default(),
                    star_trackers: Vec::new(),
                });
                s.star_trackers.push(StarTracker::seed2([0.0, 0.0, 1.0]));
                s.gyro.dt_s = 1.0;
            }),
            ("estimator", |m| {
                m.estimator.get_or_insert_with(Estimator::default).gate_chi2 = 30.0;
            }),
            ("no unloading", |m| m.wheels.unload = None),
            ("report", |m| {
                m.report.per_satellite = PerSatellite::Worst(2)
            }),
            ("pulses", |m| {
                m.thrusters_pulse = match m.thrusters_pulse {
                    Some(_) => None,
                    None => Some(ThrusterPulse::default()),
                }
            }),
            ("integral", |m| m.control.attitude_integral.ki = 0.0),
            ("description", |m| m.description = String::new()),
            ("outage", |m| {
                if let Some(t) = m.sensors.as_mut().and_then(|s| s.star_trackers.first_mut()) {
                    t.outages_s.push((100.0, 200.0));
                }
            }),
            ("thrusters", |m| {
                let s = &mut m.satellites[0];
                s.thrusters = Some(vec![
                    boresight_core::scenario::schema::Thruster {
                        direction_body: [1.0, 0.0, 0.0],
                        position_body_m: [0.0, 0.5, 0.0],
                        max_thrust_n: 1.0,
                    };
                    2
                ]);
                s.propellant_kg = Some(3.0);
            }),
            ("all but the last satellite removed", |m| {
                m.satellites.drain(..m.satellites.len() - 1);
            }),
        ];
        for entry in std::fs::read_dir(missions_dir()).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|x| x != "ron") {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            for (what, edit) in &edits {
                let mut m = parse(&text, "m").unwrap();
                edit(&mut m);
                let out = to_ron_preserving(&text, &m);
                assert_eq!(read(&out).as_ref(), Some(&m), "{} {what}", path.display());
                // `to_ron` names every struct; the mission files name none.
                assert!(
                    !out.contains("Orbit("),
                    "{} {what}: fell back\n{out}",
                    path.display()
                );
            }
        }
    }

    #[test]
    fn a_malformed_original_falls_back_to_the_full_text() {
        let m = parse(&file("ground_pass.ron"), "m").unwrap();
        for bad in [
            "",
            "Mission(",
            "Mission(name: \"x\" /* open",
            "not ron at all",
        ] {
            assert_eq!(to_ron_preserving(bad, &m), to_ron(&m));
        }
        assert_eq!(saved("Mission(", &m), to_ron(&m));
    }
}
