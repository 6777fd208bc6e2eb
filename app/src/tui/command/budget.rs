//! The command panel's state: the selected satellite's pointing budget for the mission being
//! edited ([`BudgetPreview`]), recomputed only when the mission or the selection changed.
//!
//! **Units.** As [`boresight_core::budget`]'s (radians inside, arcseconds on screen).
//! **Limits.** Not predicted for a run of more than [`BUDGET_MAX_EPOCHS`] filter epochs.

use crate::mission::Mission;
use boresight_core::budget::{self, SatelliteBudget};
use boresight_core::scenario::Scenario;

/// Above this many filter epochs (about 14 h at the default 0.5 s gyro) the workbench does
/// not predict the budget after each edit (`boresight plan` does).
pub const BUDGET_MAX_EPOCHS: u64 = 100_000;

/// The selected satellite's pointing budget ([`boresight_core::budget`]) for the mission being
/// edited, recomputed after an edit or a change of the selection.
#[derive(Clone, Debug, Default)]
pub struct BudgetPreview {
    key: Option<(usize, Mission)>,
    /// The budget; `None` for the target, a mission without sensors or one too long to predict
    /// at every edit; `Err` why it cannot be computed.
    pub value: Option<Result<SatelliteBudget, String>>,
}

impl BudgetPreview {
    /// Recomputes the budget if the mission or the selection changed.
    pub fn refresh(&mut self, mission: &Mission, selected: usize) {
        if self
            .key
            .as_ref()
            .is_some_and(|(i, m)| *i == selected && m == mission)
        {
            return;
        }
        let epochs = mission
            .sensors
            .as_ref()
            .map(|s| mission.sim.duration_s / s.gyro.dt_s)
            .unwrap_or(f64::INFINITY);
        self.value = (selected < mission.satellites.len() && epochs <= BUDGET_MAX_EPOCHS as f64)
            .then(|| {
                let sc = Scenario::new(mission.clone()).map_err(|e| e.to_string())?;
                budget::satellite(&sc, selected).ok_or_else(|| "no sensors".to_string())
            });
        self.key = Some((selected, mission.clone()));
    }
}
