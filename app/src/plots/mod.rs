//! The PNG plots of a batch report, drawn with plotters into memory and encoded with the `png`
//! crate (so the caller writes each file atomically).
//!
//! * `engine`: panels, axes, legends, clipping, fonts and PNG encoding;
//! * `catalogue`: which figures a mission gets, and what each draws;
//! * `geometry`: the formation geometry figure;
//! * `target`: the ground-target figure (elevation, range, passes and ground track);
//! * `timeline`: the pointing-timeline figure (a Gantt chart of the targets' windows, the
//!   entries flown and the slews, over the pointing error);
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
//! (log scale), with a timeline over several targets its Gantt chart (each target's windows,
//! the entries flown and the slews) over the pointing error, the position tracking error (log scale), each satellite's attitude quaternion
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
mod timeline;

pub use catalogue::PlotInput;
pub use geometry::Projection;

pub use engine::{
    HEIGHT, PlotError, TALL_HEIGHT, WIDTH, encode_png, register_fonts, short_number, time_span,
};

use crate::monte_carlo::Ensemble;
use boresight_core::scenario::Scenario;
use engine::render_on;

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

/// At most this many figures are drawn at once (fewer with fewer threads in rayon's pool).
pub const FIGURES_IN_FLIGHT: usize = 4;

/// Renders `jobs` in parallel, returned in order.
///
/// **Memory bound.** `min(FIGURES_IN_FLIGHT, rayon's threads, jobs)` workers each draw one
/// figure at a time into their own canvas, allocated once for the call and freed with it: at
/// most that many canvases of `WIDTH × height × 3` bytes (5.8 MB for the tallest,
/// [`TALL_HEIGHT`]) and that many figures' drawing state (panels, glyphs, the encoder's
/// tables) at once, whatever the number of cores. The figures' lines come from bounded stores
/// ([`crate::store`]), so their size does not grow with the run; the encoded PNGs (about 0.15
/// MB each) are kept until the caller writes them.
fn draw(jobs: Vec<engine::Job>) -> Result<Vec<Figure>, PlotError> {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let workers = rayon::current_num_threads()
        .clamp(1, FIGURES_IN_FLIGHT)
        .min(jobs.len());
    let next = AtomicUsize::new(0);
    let done: Vec<Mutex<Option<Result<Figure, PlotError>>>> =
        jobs.iter().map(|_| Mutex::new(None)).collect();
    rayon::scope(|s| {
        for _ in 0..workers {
            s.spawn(|_| {
                let mut canvas = Vec::new();
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(k) else { break };
                    let png =
                        render_on(&mut canvas, &job.file, WIDTH, job.height, |a| (job.draw)(a));
                    let figure = png.map(|png| Figure {
                        file: job.file.clone(),
                        title: job.title.clone(),
                        png,
                    });
                    *done[k].lock().unwrap_or_else(|p| p.into_inner()) = Some(figure);
                }
            });
        }
    });
    done.into_iter()
        .map(|slot| {
            slot.into_inner()
                .unwrap_or_else(|p| p.into_inner())
                .expect("every job is drawn")
        })
        .collect()
}
