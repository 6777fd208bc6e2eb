//! A finished (or cancelled) run as the workbench keeps it: the figures per satellite and the
//! thinned series the charts draw. Built by the worker, carried by `Msg::RunFinished`.
//!
//! **Units.** Pointing and estimation errors in arcsec (the series as `(t [s], log10 arcsec)`),
//! positions in metres, Δv in m/s, times in seconds. **Limits.** Data only.

use boresight_core::scenario::Scenario;
use std::sync::Arc;

/// One line of the results table.
#[derive(Clone, Debug, PartialEq)]
pub struct ResultRow {
    /// Satellite name.
    pub name: String,
    /// Pointing error at the last tick \[arcsec\].
    pub final_pointing_arcsec: f64,
    /// Position error at the last tick \[m\].
    pub final_position_m: f64,
    /// Settle time \[s\], `None` if it never settled.
    pub settle_s: Option<f64>,
    /// Δv spent [m/s].
    pub delta_v_m_s: f64,
    /// RMS of the attitude-estimation error's norm over the window \[arcsec\], with sensors.
    pub estimation_rms_arcsec: Option<f64>,
    /// The largest wheel momentum as a fraction of the wheels' limit, and the momentum dumps
    /// (`None` without unloading), when the wheels hold the attitude.
    pub wheels: Option<(f64, Option<u64>)>,
}

/// A finished (or cancelled) run, ready to draw and to export.
#[derive(Debug)]
pub struct Results {
    /// The scenario that ran.
    pub scenario: Arc<Scenario>,
    /// Steps it took (a cancelled run's export simulates as many again).
    pub steps: u64,
    /// How reports name the mission file.
    pub label: String,
    /// Whether the run reached its end (false after Esc).
    pub complete: bool,
    /// Simulated time reached \[s\].
    pub simulated_s: f64,
    /// Wall-clock time of the simulation \[s\].
    pub wall_s: f64,
    /// Pointing error per satellite as `(t [s], log10 arcsec)`, thinned for the chart.
    pub pointing: Vec<Vec<(f64, f64)>>,
    /// Norm of the attitude-estimation error per satellite as `(t, log10 arcsec)`; `None`
    /// under ideal sensing.
    pub estimation: Option<Vec<Vec<(f64, f64)>>>,
    /// The summary figures.
    pub rows: Vec<ResultRow>,
}
