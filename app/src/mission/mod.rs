//! Mission files: RON text in, a checked [`Mission`] out, and back to text for saving.
//!
//! The schema itself — every field, its unit and its default — is `boresight-core`'s
//! ([`boresight_core::scenario::schema`], re-exported here), and so is the one validation pass
//! ([`Mission::check`]). This module only reads and writes the text: it parses with ron,
//! turns every error into `file:line:column: field: message`, and writes a mission back so
//! that [`parse`] reads it to the same value. The file format is documented field by field in
//! `missions/README.md`.
//!
//! **Errors.** Syntax and type errors carry ron's own position; an unknown field is an error
//! (a misspelt optional field would otherwise be ignored). Then the whole mission is checked by
//! `boresight-core`, whose error names the field ([`boresight_core::scenario::FieldPath`]) and
//! its value in the file's unit; [`spans::locate`] finds where that field is written (an
//! error about a field left to its default points at the nearest enclosing field that is
//! written). Geometric degeneracy (collinear satellites and so on) is the planner's business
//! and is reported when the mission is planned, not here.
//!
//! **Optional sections** (`sensors`, `estimator`, `sensing`, a satellite's `thrusters`) are
//! written bare, without `Some(…)`.
//!
//! * [`spans`]: where each field of the text starts.
//! * [`preserve`]: saving an edited mission into its original text, comments and layout kept
//!   ([`to_ron_preserving`]).
//! * [`builtin`]: the mission built into the binary.

pub mod builtin;
pub mod preserve;
pub mod spans;

pub use preserve::to_ron_preserving;

pub use boresight_core::scenario::schema::*;

use boresight_core::scenario::{FieldPath, ScenarioError};
use std::path::Path;

/// A mission file that could not be used: unreadable, or malformed at a known place.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// The file could not be read.
    #[error("{path}: cannot read the mission file: {source}")]
    Io {
        /// The path as given.
        path: String,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// The text is not a valid mission.
    #[error("{path}:{line}:{col}: {field}: {message}")]
    Invalid {
        /// The path as given.
        path: String,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        col: usize,
        /// The field path, e.g. `satellites[1].attitude_q`, or `mission` for the whole file.
        field: String,
        /// What was wrong and what was expected.
        message: String,
    },
}

/// Reads and checks a mission file.
pub fn load(path: &Path) -> Result<Mission, MissionError> {
    let label = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| MissionError::Io {
        path: label.clone(),
        source,
    })?;
    parse(&text, &label)
}

/// Parses and checks mission text; `label` names its source in errors.
pub fn parse(text: &str, label: &str) -> Result<Mission, MissionError> {
    let invalid = |span: ron::error::Span, field: String, message: String| MissionError::Invalid {
        path: label.to_string(),
        line: span.start.line,
        col: span.start.col,
        field,
        message,
    };
    let mut de = ron::Deserializer::from_str_with_options(text, &ron_options())
        .map_err(|e| invalid(e.span, "mission".into(), e.code.to_string()))?;
    let mission: Mission = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let field = match e.path().to_string() {
            p if p == "." => "mission".to_string(),
            p => p,
        };
        let ends_in_field = matches!(
            e.path().iter().next_back(),
            Some(serde_path_to_error::Segment::Map { .. })
        );
        let mut spanned = de.span_error(e.into_inner());
        // A value rejected once read leaves the parser at its end: point at the field's name
        // instead, which starts the offending entry.
        if matches!(spanned.code, ron::Error::InvalidValueForType { .. }) && ends_in_field {
            spanned.span.start = spans::locate(text, &field);
        }
        invalid(spanned.span, field, spanned.code.to_string())
    })?;
    de.end().map_err(|code| {
        let spanned = de.span_error(code);
        invalid(
            spanned.span,
            "mission".into(),
            format!(
                "{}: expected the end of the file after the mission",
                spanned.code
            ),
        )
    })?;
    match mission.check() {
        Ok(()) => Ok(mission),
        Err(ScenarioError::Field { field, message }) => {
            let field = field.to_string();
            let pos = spans::locate(text, &field);
            Err(invalid(
                ron::error::Span {
                    start: pos,
                    end: pos,
                },
                field,
                message,
            ))
        }
        // The check looks at fields only; geometry is the planner's.
        Err(ScenarioError::Geometry(_)) => Ok(mission),
    }
}

/// `path:line:col` of `field` in the mission file at `path` (its enclosing field if it is not
/// written), for an error found after loading (the scenario's scan of a moving target); the
/// path alone if the file cannot be read again.
pub fn located(path: &Path, field: &FieldPath) -> String {
    match std::fs::read_to_string(path) {
        Ok(text) => {
            let pos = spans::locate(&text, &field.to_string());
            format!("{}:{}:{}", path.display(), pos.line, pos.col)
        }
        Err(_) => path.display().to_string(),
    }
}

/// The mission as RON text that [`parse`] reads back to the same mission.
pub fn to_ron(mission: &Mission) -> String {
    let config = ron::ser::PrettyConfig::new()
        .struct_names(true)
        .depth_limit(3)
        .new_line("\n".to_string());
    // Serialising plain data with finite numbers cannot fail.
    ron_options()
        .to_string_pretty(mission, config)
        .unwrap_or_default()
}

/// RON as mission files use it: optional sections are written bare, without `Some( … )`.
fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

#[cfg(test)]
mod tests {
    use super::*;
    use boresight_core::allocation::{self, AllocationWeights, AttitudeActuator};
    use boresight_core::scenario::Scenario;
    use boresight_core::units::ARCSEC_PER_RAD;
    use nalgebra::Vector3;

    /// The minimal file of the planner issue, verbatim.
    const MINIMAL: &str = r#"Mission(
    name: "KR 10-0865904 worked example",
    orbit: (radius_m: 7200000.0),
    target: (position_m: (100.0, -100.0, 100.0)),
    satellites: [
        (name: "A", position_m: (86.60254037844386, 0.0, -50.0)),
        (name: "B", position_m: (-86.60254037844386, 0.0, -50.0)),
        (name: "C", position_m: (0.0, 0.0, 100.0)),
    ],
)
"#;

    fn invalid(text: &str) -> (usize, usize, String, String) {
        match parse(text, "m.ron") {
            Err(MissionError::Invalid {
                line,
                col,
                field,
                message,
                ..
            }) => (line, col, field, message),
            other => panic!("expected an invalid-mission error, got {other:?}"),
        }
    }

    #[test]
    fn minimal_file_loads_with_documented_defaults() {
        let m = parse(MINIMAL, "minimal").expect("minimal file loads");
        assert_eq!(m.name, "KR 10-0865904 worked example");
        assert_eq!(m.description, "");
        assert_eq!(m.orbit.radius_m, 7_200_000.0);
        assert_eq!(m.target().name, "target");
        assert_eq!(m.satellites.len(), 3);
        for s in &m.satellites {
            assert_eq!(s.attitude_q, [0.0, 0.0, 0.0, 1.0]);
            assert_eq!(s.velocity_m_s, [0.0; 3]);
        }
        assert_eq!(m.satellite_specs()[1].name, "B");
    }

    #[test]
    fn saved_text_loads_to_the_same_mission() {
        let mut m = parse(MINIMAL, "minimal").unwrap();
        m.description = "round trip".into();
        m.satellites[0].attitude_q = [0.5, 0.5, 0.5, 0.5];
        m.satellites[2].velocity_m_s = [0.1, -0.2, 1e-17];
        let text = to_ron(&m);
        assert_eq!(parse(&text, "saved").unwrap(), m, "{text}");
    }

    #[test]
    fn saved_text_with_thrusters_and_weights_loads_to_the_same_mission() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/all_fields.ron");
        let m = load(Path::new(path)).unwrap();
        assert_eq!(m.control.attitude_actuator, AttitudeActuator::Thrusters);
        assert_eq!(m.satellites[3].thrusters.as_ref().map(Vec::len), Some(12));
        assert_eq!(m.satellites[3].isp_s, 70.0);
        assert_eq!(m.allocation.fuel_weight, 1e-7);
        assert_eq!(m.control.attitude_integral.ki, 0.01);
        assert_eq!(m.wheels.initial_momentum_nms, [0.0, 0.0, 0.2]);
        assert!(!m.control.compensate_gyro_lag);
        assert_eq!(m.report.ccsds, boresight_core::scenario::Ccsds::V1);
        assert_eq!(m.satellites[0].ccsds_id.as_deref(), Some("2027-001A"));
        assert_eq!(m.satellites[1].ccsds_id, None);
        let text = to_ron(&m);
        assert_eq!(parse(&text, "saved").unwrap(), m, "{text}");
        // Left out, the layout is the library's default and the weights its defaults.
        let minimal = parse(MINIMAL, "minimal").unwrap();
        let scenario = Scenario::new(minimal.clone()).unwrap();
        assert_eq!(
            scenario.thrusters(0),
            allocation::default_layout().as_slice()
        );
        assert_eq!(minimal.satellites[0].isp_s, allocation::DEFAULT_ISP_S);
        assert_eq!(minimal.allocation, AllocationWeights::default());
        assert_eq!(minimal.control.attitude_actuator, AttitudeActuator::Wheels);
        // Integral action, the gyro's lag carried forward and empty wheels by default.
        assert_eq!(
            minimal.control.attitude_integral,
            boresight_core::scenario::AttitudeIntegral::default()
        );
        assert!(minimal.control.compensate_gyro_lag);
        assert_eq!(minimal.wheels.initial_momentum_nms, [0.0; 3]);
    }

    /// The minimal file with a sensor section appended.
    fn with_sensors(extra: &str) -> String {
        MINIMAL.replace(
            "\n)\n",
            &format!(
                "\n    sensors: (star_trackers: [(reference_direction: (0.0, 1.0, 1.0))]),{extra}\n)\n"
            ),
        )
    }

    #[test]
    fn sensing_defaults_to_estimated_only_with_sensors() {
        let plain = parse(MINIMAL, "m").unwrap();
        assert_eq!(
            (plain.sensing_mode(), plain.sensors.is_none()),
            (Sensing::Ideal, true)
        );
        let m = parse(&with_sensors(""), "m").unwrap();
        assert_eq!(m.sensing_mode(), Sensing::Estimated);
        let scenario = Scenario::new(m).unwrap();
        let sensors = scenario.navigation().unwrap();
        // Seed 2's defaults, and the direction normalised.
        assert_eq!(sensors.gyro.dt_s, 0.5);
        let y = sensors.star_trackers[0].reference_n;
        assert!((y - Vector3::new(0.0, 1.0, 1.0) / 2f64.sqrt()).norm() < 1e-16);
        assert!((sensors.star_trackers[0].sigma_rad * ARCSEC_PER_RAD - 5.33).abs() < 1e-12);
        let ideal = parse(&with_sensors("\n    sensing: Ideal,"), "m").unwrap();
        assert_eq!(ideal.sensing_mode(), Sensing::Ideal);
    }

    #[test]
    fn saved_text_with_sensors_loads_to_the_same_mission() {
        let text = with_sensors(
            "\n    sensing: Estimated,\n    estimator: (initial_errors: Drawn, gate_chi2: 20.0),",
        );
        let mut m = parse(&text, "m").unwrap();
        if let Some(s) = m.sensors.as_mut() {
            s.star_trackers[0].outages_s = vec![(10.0, 20.5)];
        }
        let saved = to_ron(&m);
        assert!(
            !saved.contains("Some("),
            "optional sections are written bare: {saved}"
        );
        assert_eq!(parse(&saved, "saved").unwrap(), m, "{saved}");
    }

    #[test]
    fn unknown_field_is_located_and_lists_the_expected_ones() {
        let text = MINIMAL.replace("(name: \"B\",", "(name: \"B\", colour: \"red\",");
        let (line, col, field, message) = invalid(&text);
        assert_eq!((line, col), (7, 21));
        assert_eq!(field, "satellites[1].colour");
        assert!(
            message.contains("`colour`") && message.contains("`attitude_q`"),
            "{message}"
        );
    }

    #[test]
    fn non_unit_attitude_is_an_error_not_normalised() {
        let text = MINIMAL.replace(
            "(name: \"C\", position_m: (0.0, 0.0, 100.0))",
            "(name: \"C\", position_m: (0.0, 0.0, 100.0), attitude_q: (0.0, 0.0, 0.6, 0.9))",
        );
        let (line, col, field, message) = invalid(&text);
        assert_eq!((line, col), (8, 52));
        assert_eq!(field, "satellites[2].attitude_q");
        assert!(
            message.contains("unit quaternion") && message.contains("1.0816"),
            "{message}"
        );
        // Rounding of a hand-typed unit quaternion is accepted.
        let ok = MINIMAL.replace(
            "(name: \"C\", position_m: (0.0, 0.0, 100.0))",
            "(name: \"C\", position_m: (0.0, 0.0, 100.0), attitude_q: (0.162528792, -0.281508125, 0.888073834, 0.325057584))",
        );
        assert!(parse(&ok, "ok").is_ok());
    }

    #[test]
    fn duplicate_names_are_an_error() {
        let text = MINIMAL.replace("(name: \"C\"", "(name: \"A\"");
        let (line, _, field, message) = invalid(&text);
        assert_eq!(line, 8);
        assert_eq!(field, "satellites[2].name");
        assert!(
            message.contains("\"A\"") && message.contains("satellites[0]"),
            "{message}"
        );
    }

    #[test]
    fn non_finite_and_non_positive_numbers_are_errors() {
        let (line, col, field, message) =
            invalid(&MINIMAL.replace("(100.0, -100.0, 100.0)", "(100.0, NaN, 100.0)"));
        assert_eq!((line, col, field.as_str()), (4, 14, "target.position_m"));
        assert!(message.contains("finite"), "{message}");
        let (_, _, field, _) = invalid(&MINIMAL.replace("(0.0, 0.0, 100.0)", "(0.0, inf, 100.0)"));
        assert_eq!(field, "satellites[2].position_m");
        let (line, col, field, message) = invalid(&MINIMAL.replace("7200000.0", "0.0"));
        assert_eq!((line, col, field.as_str()), (3, 13, "orbit.radius_m"));
        assert!(message.contains("greater than zero"), "{message}");
        let (_, _, field, _) = invalid(&MINIMAL.replace("name: \"B\"", "name: \"  \""));
        assert_eq!(field, "satellites[1].name");
    }

    #[test]
    fn syntax_and_type_errors_are_located() {
        let (line, _, field, message) =
            invalid(&MINIMAL.replace("(radius_m: 7200000.0)", "(radius_m: \"big\")"));
        assert_eq!((line, field.as_str()), (3, "orbit.radius_m"));
        assert!(message.contains("Expected float"), "{message}");
        // With `targets` as the other way to write them, a missing target is the check's
        // error: neither is written, so it is located at the start of the file.
        let (line, _, field, message) =
            invalid(&MINIMAL.replace("    target: (position_m: (100.0, -100.0, 100.0)),\n", ""));
        assert_eq!((line, field.as_str()), (1, "targets"));
        assert!(message.contains("give target: (…)"), "{message}");
        let (line, col, _, _) = invalid("");
        assert_eq!((line, col), (1, 1));
        let (line, _, _, message) = invalid(&format!("{MINIMAL} trailing"));
        assert_eq!(line, 10);
        assert!(message.contains("end of the file"), "{message}");
        let (_, _, field, _) =
            invalid(&MINIMAL.replace("(100.0, -100.0, 100.0)", "(100.0, -100.0)"));
        assert_eq!(field, "target.position_m");
    }

    #[test]
    fn nested_structs_take_defaults_field_by_field() {
        let text = MINIMAL.replace(
            "    satellites: [",
            "    control: (position: false),\n    sim: (seed: 7),\n    satellites: [",
        );
        let m = parse(&text, "m.ron").unwrap();
        assert!(!m.control.position && m.control.attitude);
        assert_eq!(m.control.kq, ControlSettings::default().kq);
        assert_eq!(m.sim.seed, 7);
        assert_eq!(m.sim.dt_s, SimSettings::default().dt_s);
        assert_eq!(m.satellites[0].mass_kg, DEFAULT_MASS_KG);
        assert_eq!(m.satellites[0].inertia_kg_m2, DEFAULT_INERTIA_KG_M2);
        assert_eq!(m.maneuver_s, DEFAULT_MANEUVER_S);
        assert_eq!(m.orbit.inclination_deg, 0.0);
        // And every default is valid on its own.
        assert!(parse(MINIMAL, "m").unwrap().check().is_ok());
    }

    #[test]
    fn whole_mission_errors_point_at_the_field() {
        // A cross-field error: the control period is not a whole number of steps.
        let text = MINIMAL.replace(
            "    satellites: [",
            "    sim: (\n        dt_s: 0.5,\n        control_dt_s: 0.75,\n    ),\n    satellites: [",
        );
        let (line, col, field, message) = invalid(&text);
        assert_eq!((line, col, field.as_str()), (7, 9, "sim.control_dt_s"));
        assert!(message.contains("whole number of steps"), "{message}");
        // A defaulted field that the written one makes invalid: point at the enclosing `sim`.
        let text = MINIMAL.replace(
            "    satellites: [",
            "    sim: (dt_s: 0.3),\n    satellites: [",
        );
        let (line, col, field, _) = invalid(&text);
        assert_eq!((line, col, field.as_str()), (5, 5, "sim.control_dt_s"));
        // A tuple element: point at the tuple's field.
        let text = MINIMAL.replace(
            "(name: \"B\",",
            "(name: \"B\", inertia_kg_m2: (1.0, 1.0, 3.0),",
        );
        let (line, col, field, message) = invalid(&text);
        assert_eq!(
            (line, col, field.as_str()),
            (7, 21, "satellites[1].inertia_kg_m2")
        );
        assert!(message.contains("rigid body"), "{message}");
        // Single values are rejected where they are read.
        let text = MINIMAL.replace(
            "    satellites: [",
            "    control: (kq: (0.2, -0.2, 0.2)),\n    satellites: [",
        );
        let (line, _, field, message) = invalid(&text);
        assert_eq!((line, field.as_str()), (5, "control.kq[1]"));
        assert!(message.contains("greater than zero"), "{message}");
        let text = MINIMAL.replace("    satellites: [", "    contrl: (),\n    satellites: [");
        let (_, _, field, message) = invalid(&text);
        assert_eq!(field, "contrl");
        assert!(message.contains("`control`"), "{message}");
    }

    #[test]
    fn unreadable_file_names_the_path() {
        let e = load(Path::new("/nonexistent/boresight.ron")).unwrap_err();
        assert!(matches!(e, MissionError::Io { .. }));
        assert!(
            e.to_string()
                .starts_with("/nonexistent/boresight.ron: cannot read")
        );
    }

    #[test]
    fn control_characters_in_names_and_texts_are_refused_where_written() {
        // A satellite name that would clear the screen of whoever prints it.
        let text = MINIMAL.replace("(name: \"B\"", "(name: \"B\\u{1b}[2J\"");
        let (line, col, field, message) = invalid(&text);
        assert_eq!((line, col, field.as_str()), (7, 10, "satellites[1].name"));
        assert!(
            message.contains("U+001B") && message.contains("character 2"),
            "{message}"
        );
        // A mission name that would retitle the terminal (OSC 2 … BEL).
        let text = MINIMAL.replace(
            "name: \"KR 10-0865904 worked example\"",
            "name: \"x \\u{1b}]2;owned\\u{7}\"",
        );
        let (line, col, field, message) = invalid(&text);
        assert_eq!((line, col, field.as_str()), (2, 5, "name"));
        assert!(message.contains("U+001B"), "{message}");
        // C1 controls and DEL too, in the description and the target's name.
        let text = MINIMAL.replace(
            "    orbit:",
            "    description: \"a\\u{9b}31m\",\n    orbit:",
        );
        assert_eq!(invalid(&text).2, "description");
        let text = MINIMAL.replace(
            "target: (position_m",
            "target: (name: \"T\\u{7f}\", position_m",
        );
        let (_, _, field, message) = invalid(&text);
        assert_eq!(field, "target.name");
        assert!(message.contains("U+007F"), "{message}");
        // Markup is data here (report.md escapes it): a name may hold it.
        let text = MINIMAL.replace(
            "(name: \"B\"",
            "(name: \"B ![i](http://x.invalid/i.png) <b>\"",
        );
        assert!(parse(&text, "m").is_ok());
    }

    #[test]
    fn errors_give_values_in_the_units_the_file_writes() {
        let text = with_sensors("").replace(
            "reference_direction: (0.0, 1.0, 1.0))",
            "reference_direction: (0.0, 1.0, 1.0), noise_arcsec: -2.5)",
        );
        let (_, _, field, message) = invalid(&text);
        assert_eq!(field, "sensors.star_trackers[0].noise_arcsec");
        assert!(message.contains("[arcsec], got -2.5"), "{message}");
        let text = with_sensors("\n    estimator: (initial_attitude_sigma_deg: (0.1, 0.0, 0.1)),");
        let (_, _, field, message) = invalid(&text);
        assert_eq!(field, "estimator.initial_attitude_sigma_deg[1]");
        assert!(message.contains("[deg], got 0"), "{message}");
    }
}
