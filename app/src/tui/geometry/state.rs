//! The geometry view's state: its projection and whether it takes in the target.
//!
//! **Units.** None. **Limits.** Data only.

use crate::plots::Projection;

/// The geometry view's state.
#[derive(Clone, Debug, PartialEq)]
pub struct GeometryView {
    /// The projection.
    pub projection: Projection,
    /// Whether the bounds take in the target as well as the formation (off, the lines of sight
    /// leave the view towards it). Starts off when the target is more than
    /// [`crate::tui::app::FAR_TARGET`] formation radii away.
    pub fit_target: bool,
}

impl Default for GeometryView {
    fn default() -> Self {
        GeometryView {
            projection: Projection::XY,
            fit_target: true,
        }
    }
}
