//! Where a field sits in a mission ([`FieldPath`], as a mission file spells it) and why a
//! mission cannot run ([`ScenarioError`]): what the check ([`super::check`]) and the limits
//! ([`super::limits`]) answer, and what the app maps to a `file:line:column`.
//!
//! **Units.** Messages give values in the unit the mission file writes them in. **Limits.**
//! Data and formatting only.

use crate::planner::PlanError;
use std::fmt;

/// One step of a [`FieldPath`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Segment {
    /// A named field.
    Key(&'static str),
    /// An element of a list.
    Index(usize),
}

/// Where a field sits in the mission, as a mission file spells it:
/// `satellites[1].inertia_kg_m2`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FieldPath(Vec<Segment>);

impl FieldPath {
    /// The whole mission.
    pub fn root() -> FieldPath {
        FieldPath(Vec::new())
    }

    /// A top-level field.
    pub fn field(key: &'static str) -> FieldPath {
        FieldPath(vec![Segment::Key(key)])
    }

    /// The field `key` inside this one.
    pub fn key(&self, key: &'static str) -> FieldPath {
        let mut p = self.clone();
        p.0.push(Segment::Key(key));
        p
    }

    /// Element `index` of this list.
    pub fn index(&self, index: usize) -> FieldPath {
        let mut p = self.clone();
        p.0.push(Segment::Index(index));
        p
    }

    /// The steps from the mission down to the field.
    pub fn segments(&self) -> &[Segment] {
        &self.0
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("mission");
        }
        for (i, s) in self.0.iter().enumerate() {
            match s {
                Segment::Key(k) if i == 0 => f.write_str(k)?,
                Segment::Key(k) => write!(f, ".{k}")?,
                Segment::Index(j) => write!(f, "[{j}]")?,
            }
        }
        Ok(())
    }
}

/// Why a mission cannot run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// A field has an unusable value.
    #[error("{field}: {message}")]
    Field {
        /// Where the field is.
        field: FieldPath,
        /// What is wrong, with the value in the field's own unit, and what was expected.
        message: String,
    },
    /// The formation geometry cannot be planned.
    #[error("degenerate geometry ({case}): {0}", case = .0.case())]
    Geometry(PlanError),
}
