//! Mission files: the RON schema, its validation and the conversion to `boresight-core` inputs.
//!
//! **Units and frames.** Positions are metres and velocities m/s in the chief's LVLH frame (+y
//! radial out, +z orbit normal, +x = y × z). Attitudes are Shuster scalar-last quaternions
//! `(q1, q2, q3, q4)`, LVLH → body. Every field with a unit carries it in its name. The full
//! schema, with defaults, is documented in `missions/README.md`.
//!
//! **Validation.** Unknown fields are errors, as are non-finite numbers, a non-positive orbit
//! radius, an empty or duplicate satellite name and a non-unit `attitude_q` (it is never
//! normalised for you). Each error carries `file:line:column`, the field path (for example
//! `satellites[1].attitude_q`) and what was expected. Geometric degeneracy (collinear satellites
//! and so on) is the planner's business and is reported by it.

use boresight_core::attitude::{Quat, UNIT_NORM_TOLERANCE};
use boresight_core::planner::SatelliteSpec;
use nalgebra::Vector3;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// A mission file: one formation, one target, and (in later versions) everything needed to
/// simulate it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Mission", deny_unknown_fields)]
pub struct Mission {
    /// Human-readable mission name.
    pub name: String,
    /// Free text shown in reports. Default: empty.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The chief's circular orbit.
    pub orbit: Orbit,
    /// The common target.
    pub target: Target,
    /// The formation, at least three satellites, names unique.
    #[serde(deserialize_with = "unique_satellites")]
    pub satellites: Vec<Satellite>,
}

/// The chief's circular reference orbit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Orbit {
    /// Orbit radius ℜ from the Earth's centre [m].
    pub radius_m: Positive,
}

/// The point every boresight aims at.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// Target position in LVLH [m].
    pub position_m: Vec3,
    /// Name used in reports. Default: `"target"`.
    #[serde(default = "default_target_name")]
    pub name: String,
}

fn default_target_name() -> String {
    "target".to_string()
}

/// One satellite of the formation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Satellite {
    /// Unique, non-empty name.
    pub name: Name,
    /// Position relative to the chief in LVLH [m].
    pub position_m: Vec3,
    /// Velocity relative to the chief in LVLH [m/s]. Default: zero.
    #[serde(default)]
    pub velocity_m_s: Vec3,
    /// Current attitude, LVLH → body, scalar last. Default: `(0, 0, 0, 1)` (body axes along
    /// LVLH).
    #[serde(default)]
    pub attitude_q: AttitudeQ,
}

/// Three finite numbers written as a RON tuple `(x, y, z)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Vec3(pub [f64; 3]);

impl Vec3 {
    /// As an nalgebra vector.
    pub fn to_vector(self) -> Vector3<f64> {
        Vector3::from(self.0)
    }
}

impl<'de> Deserialize<'de> for Vec3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = <[f64; 3]>::deserialize(d)?;
        all_finite(&v)?;
        Ok(Vec3(v))
    }
}

fn finite<E: de::Error>(v: f64) -> Result<f64, E> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(E::invalid_value(
            de::Unexpected::Float(v),
            &"a finite number",
        ))
    }
}

fn all_finite<E: de::Error>(values: &[f64]) -> Result<(), E> {
    values.iter().try_for_each(|v| finite(*v).map(drop))
}

/// A finite number greater than zero.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Positive(pub f64);

impl<'de> Deserialize<'de> for Positive {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = finite(f64::deserialize(d)?)?;
        if v > 0.0 {
            Ok(Positive(v))
        } else {
            Err(de::Error::invalid_value(
                de::Unexpected::Float(v),
                &"a number greater than zero",
            ))
        }
    }
}

/// A unit quaternion `(q1, q2, q3, q4)`, scalar last. Its norm must be 1 within
/// [`UNIT_NORM_TOLERANCE`]; a quaternion further off is rejected, not normalised.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct AttitudeQ(pub [f64; 4]);

impl Default for AttitudeQ {
    fn default() -> Self {
        AttitudeQ([0.0, 0.0, 0.0, 1.0])
    }
}

impl AttitudeQ {
    /// The quaternion as written; the planner rejects it if it is not unit (a file never holds
    /// such a value: loading checks it).
    pub fn to_quat(self) -> Quat {
        Quat::from_array(self.0)
    }
}

struct UnitQuaternionExpected;

impl de::Expected for UnitQuaternionExpected {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "a unit quaternion (q1, q2, q3, q4), norm 1 within {UNIT_NORM_TOLERANCE:e} (it is not normalised for you)"
        )
    }
}

impl<'de> Deserialize<'de> for AttitudeQ {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let q = <[f64; 4]>::deserialize(d)?;
        all_finite(&q)?;
        match Quat::try_unit(q) {
            Ok(_) => Ok(AttitudeQ(q)),
            Err(norm) => Err(de::Error::invalid_value(
                de::Unexpected::Other(&format!("a quaternion of norm {norm}")),
                &UnitQuaternionExpected,
            )),
        }
    }
}

/// A non-empty name.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(transparent)]
pub struct Name(pub String);

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl<'de> Deserialize<'de> for Name {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        if s.trim().is_empty() {
            Err(de::Error::invalid_value(
                de::Unexpected::Str(&s),
                &"a non-empty name",
            ))
        } else {
            Ok(Name(s))
        }
    }
}

/// Deserialises the satellite list, rejecting a repeated name at the satellite that repeats it.
fn unique_satellites<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Satellite>, D::Error> {
    struct Unique;
    impl<'de> Visitor<'de> for Unique {
        type Value = Vec<Satellite>;
        fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            f.write_str("a list of satellites with unique names")
        }
        fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
            let mut seen: HashMap<String, usize> = HashMap::new();
            let mut out = Vec::new();
            while let Some(sat) = seq.next_element::<Satellite>()? {
                let index = out.len();
                if let Some(first) = seen.insert(sat.name.0.clone(), index) {
                    return Err(de::Error::custom(format!(
                        "satellites[{index}] repeats the name \"{}\" of satellites[{first}]; expected unique names",
                        sat.name
                    )));
                }
                out.push(sat);
            }
            Ok(out)
        }
    }
    d.deserialize_seq(Unique)
}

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

/// The position of the last `name` (as a whole identifier followed by `:`) before `before`.
fn field_start(
    text: &str,
    before: ron::error::Position,
    name: &str,
) -> Option<ron::error::Position> {
    let line_start = text
        .split_inclusive('\n')
        .take(before.line.saturating_sub(1))
        .map(str::len)
        .sum::<usize>();
    let col_bytes: usize = text[line_start..]
        .chars()
        .take(before.col.saturating_sub(1))
        .map(char::len_utf8)
        .sum();
    let head = &text[..line_start + col_bytes];
    let is_ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut search_end = head.len();
    while let Some(at) = head[..search_end].rfind(name) {
        let before_ok = !head[..at].chars().next_back().is_some_and(is_ident);
        let rest = head[at + name.len()..].trim_start();
        if before_ok && rest.starts_with(':') {
            let line = 1 + head[..at].matches('\n').count();
            let col = 1 + head[..at]
                .rsplit('\n')
                .next()
                .map_or(0, |l| l.chars().count());
            return Some(ron::error::Position { line, col });
        }
        search_end = at;
    }
    None
}

impl Mission {
    /// Reads and validates a mission file.
    pub fn load(path: &Path) -> Result<Mission, MissionError> {
        let label = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| MissionError::Io {
            path: label.clone(),
            source,
        })?;
        Mission::parse(&text, &label)
    }

    /// Parses and validates mission text; `label` names its source in errors.
    pub fn parse(text: &str, label: &str) -> Result<Mission, MissionError> {
        let invalid =
            |span: ron::error::Span, field: String, message: String| MissionError::Invalid {
                path: label.to_string(),
                line: span.start.line,
                col: span.start.col,
                field,
                message,
            };
        let mut de = ron::Deserializer::from_str(text)
            .map_err(|e| invalid(e.span, "mission".into(), e.code.to_string()))?;
        let mission: Mission = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let field = match e.path().to_string() {
                p if p == "." => "mission".to_string(),
                p => p,
            };
            let last_field = match e.path().iter().next_back() {
                Some(serde_path_to_error::Segment::Map { key }) => Some(key.clone()),
                _ => None,
            };
            let mut spanned = de.span_error(e.into_inner());
            // A value rejected by validation is only known once read, so the parser stands at
            // its end: point at the field's name instead, which starts the offending entry.
            if let (ron::Error::InvalidValueForType { .. }, Some(name)) =
                (&spanned.code, last_field)
                && let Some(start) = field_start(text, spanned.span.start, name.as_str())
            {
                spanned.span.start = start;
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
        Ok(mission)
    }

    /// The mission as RON text that [`Mission::parse`] reads back to the same mission.
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new()
            .struct_names(true)
            .depth_limit(3)
            .new_line("\n".to_string());
        // Serialising plain data with finite numbers cannot fail.
        ron::ser::to_string_pretty(self, config).unwrap_or_default()
    }

    /// The satellites as the planner takes them.
    pub fn satellite_specs(&self) -> Vec<SatelliteSpec> {
        self.satellites
            .iter()
            .map(|s| SatelliteSpec {
                name: s.name.0.clone(),
                r_h_m: s.position_m.to_vector(),
                q_bh: s.attitude_q.to_quat(),
            })
            .collect()
    }

    /// The target position in LVLH [m].
    pub fn target_h_m(&self) -> Vector3<f64> {
        self.target.position_m.to_vector()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        match Mission::parse(text, "m.ron") {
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
        let m = Mission::parse(MINIMAL, "minimal").expect("minimal file loads");
        assert_eq!(m.name, "KR 10-0865904 worked example");
        assert_eq!(m.description, "");
        assert_eq!(m.orbit.radius_m.0, 7_200_000.0);
        assert_eq!(m.target.name, "target");
        assert_eq!(m.satellites.len(), 3);
        for s in &m.satellites {
            assert_eq!(s.attitude_q.0, [0.0, 0.0, 0.0, 1.0]);
            assert_eq!(s.velocity_m_s.0, [0.0; 3]);
        }
        assert_eq!(m.satellite_specs()[1].name, "B");
    }

    #[test]
    fn saved_text_loads_to_the_same_mission() {
        let mut m = Mission::parse(MINIMAL, "minimal").unwrap();
        m.description = "round trip".into();
        m.satellites[0].attitude_q = AttitudeQ([0.5, 0.5, 0.5, 0.5]);
        m.satellites[2].velocity_m_s = Vec3([0.1, -0.2, 1e-17]);
        let text = m.to_ron();
        assert_eq!(Mission::parse(&text, "saved").unwrap(), m, "{text}");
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
        assert!(Mission::parse(&ok, "ok").is_ok());
    }

    #[test]
    fn duplicate_names_are_an_error() {
        let text = MINIMAL.replace("(name: \"C\"", "(name: \"A\"");
        let (line, _, field, message) = invalid(&text);
        assert_eq!(line, 8);
        assert_eq!(field, "satellites");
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
        let (line, _, field, message) =
            invalid(&MINIMAL.replace("    target: (position_m: (100.0, -100.0, 100.0)),\n", ""));
        assert_eq!((line, field.as_str()), (9, "mission"));
        assert!(message.contains("`target`"), "{message}");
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
    fn unreadable_file_names_the_path() {
        let e = Mission::load(Path::new("/nonexistent/boresight.ron")).unwrap_err();
        assert!(matches!(e, MissionError::Io { .. }));
        assert!(
            e.to_string()
                .starts_with("/nonexistent/boresight.ron: cannot read")
        );
    }
}
