//! The PNG plots of a batch report, drawn with plotters into memory and encoded with the `png`
//! crate (so the caller writes each file atomically).
//!
//! * `engine`: panels, axes, legends, clipping, fonts and PNG encoding;
//! * `catalogue`: which figures a mission gets, and what each draws;
//! * `geometry`: the formation geometry figure;
//! * `target`: the ground-target figure (elevation, range, passes and ground track);
//! * `bands`: the Monte Carlo percentile bands.
//!
//! **Frames and units.** Positions are LVLH metres (x along-track, y radial out, z orbit
//! normal); attitudes are LVLH → body quaternions, scalar last, `q4 ≥ 0`; rates, torques and
//! estimation errors are in body axes. The ground-target figure has the elevation above the
//! site's horizon \[deg\], the range \[km\] and the chief's geodetic latitude and longitude
//! \[deg\]. Time is simulated seconds from t = 0. Every axis names its unit.
//!
//! **What is drawn** (each only when the mission has it, see [`figures`]): the formation geometry
//! in three orthogonal views, for a ground target the chief's elevation and range seen from the
//! site with its passes and the chief's ground track, for a formation of more than 12 satellites
//! the formation's pointing and position errors (median, 95th percentile and maximum over the
//! satellites against time) and histograms of the final pointing error and Δv, the pointing error
//! (log scale), the position tracking error (log scale), each satellite's attitude quaternion
//! against guidance's commanded one, the body rates, the applied torques, each satellite's thruster
//! forces, the cumulative Δv and propellant, each satellite's attitude estimation error with the
//! filter's ±3σ envelope, the eq 41 Lyapunov function (log scale), and with `--monte-carlo`
//! percentile bands over the runs.
//!
//! The per-satellite figures are drawn for the satellites `report.per_satellite` chooses; the
//! multi-satellite ones (pointing error, body rates, …) for every satellite of a formation of up
//! to 12 and for the chosen satellites of a larger one.
//!
//! **Limits.** Log-scale plots show values at or below zero at the plot's floor (the largest of
//! the smallest positive value and 1e-16 of the largest). Lines are drawn through every stored
//! sample: every recorded one for up to [`crate::store::RAW_ROWS`] samples, else each pixel
//! column's extremes. Axes hold all the data (a log axis shows values at or below zero at its
//! floor, as said); the legend goes to a corner the data leave free, else beside the plot.

mod bands;
mod catalogue;
mod engine;
mod formation;
mod geometry;
mod target;

pub use catalogue::PlotInput;
pub use geometry::Projection;

pub use engine::{
    HEIGHT, PlotError, TALL_HEIGHT, WIDTH, encode_png, register_fonts, short_number, time_span,
};

use crate::monte_carlo::Ensemble;
use boresight_core::scenario::Scenario;
use engine::render;

/// One rendered figure.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File name, e.g. `pointing_error.png`.
    pub file: String,
    /// One-line caption for report.md.
    pub title: String,
    /// The PNG bytes.
    pub png: Vec<u8>,
}

/// Every figure of the report, in report order: only what the mission has (position plots
/// with position control, torque and Lyapunov plots with attitude control, thruster, Δv and
/// propellant plots when thrusters fire, estimation plots with sensors, bands with an
/// ensemble). Figures are rendered in parallel.
pub fn figures(input: &PlotInput) -> Result<Vec<Figure>, PlotError> {
    draw(catalogue::plan_figures(input))
}

/// The Monte Carlo band figures alone (the merge of shards): the bands of `ensemble` for a run
/// of `scenario` over the time axis `t` \[s\].
pub fn ensemble_figures(
    scenario: &Scenario,
    ensemble: &Ensemble,
    t: (f64, f64),
) -> Result<Vec<Figure>, PlotError> {
    draw(bands::ensemble_jobs(ensemble, &scenario.mission().name, t))
}

/// Renders `jobs` in parallel, in order.
fn draw(jobs: Vec<engine::Job>) -> Result<Vec<Figure>, PlotError> {
    use rayon::prelude::*;
    jobs.into_par_iter()
        .map(|job| {
            let png = render(&job.file, WIDTH, job.height, |a| (job.draw)(a))?;
            Ok(Figure {
                file: job.file,
                title: job.title,
                png,
            })
        })
        .collect()
}
