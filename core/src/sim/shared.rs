//! What every satellite's chain reads during a run and none changes (DESIGN.md §6): the run's
//! clock in ticks, the settings and models shared by the formation, and each tick's world (the
//! frame, the target, the chief and the Earth's field).
//!
//! **Frames and units.** LVLH `H` (the chief's frame), inertial `N` for the field; times \[s\],
//! torques [N·m], momenta [N·m·s], the field \[T\].
//!
//! **Equations.** The controllers' model of the thrust-free relative acceleration: eq 1–3 about
//! the circular chief, or the relative acceleration in the chief's true frame
//! ([`crate::dynamics`]).
//!
//! **Limits.** Read-only during a run: nothing here is per satellite.

use crate::chief::{ChiefModel, ChiefPath, Lvlh};
use crate::control::AttitudeLaw;
use crate::dynamics::{self, RelativeOrbit, StageFrames};
use crate::earth::Epoch;
use crate::geomagnetic::Dipole;
use crate::guidance::{AimFrom, Frame};
use crate::momentum::UnloadConfig;
use crate::scenario::{ControlSettings, Schedule, Sensing};
use nalgebra::Vector3;

/// The run's clock in ticks (see [`Schedule`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct Clock {
    pub(super) total_ticks: u64,
    pub(super) control_ticks: u64,
    pub(super) output_ticks: u64,
    pub(super) gyro_ticks: u64,
}

impl Shared {
    /// The controllers' model of the thrust-free acceleration in LVLH at `r`, `v` [m/s²]: eq
    /// 1–3 about the circular chief, or about the chief's true frame.
    pub(super) fn free_acceleration_h(
        &self,
        frame: &Frame,
        r: &Vector3<f64>,
        v: &Vector3<f64>,
    ) -> Vector3<f64> {
        if self.true_frame {
            dynamics::relative_acceleration_h(&frame.motion, r, v)
        } else {
            self.relative.gravity_h(r, v)
        }
    }
}

impl Clock {
    pub(super) fn of(s: &Schedule) -> Clock {
        Clock {
            total_ticks: s.total_ticks,
            control_ticks: s.control_ticks,
            output_ticks: s.output_ticks,
            gyro_ticks: s.gyro_ticks,
        }
    }
}

/// What every satellite's chain reads and none changes during a run.
#[derive(Clone, Debug)]
pub(super) struct Shared {
    pub(super) clock: Clock,
    pub(super) relative: RelativeOrbit,
    pub(super) attitude_law: AttitudeLaw,
    pub(super) control: ControlSettings,
    pub(super) sensing: Sensing,
    pub(super) dt_s: f64,
    pub(super) settle_pointing_arcsec: f64,
    /// The relative performance error's window, in control instants (`budget.window_s`).
    pub(super) rpe_window_controls: usize,
    pub(super) settle_position_m: f64,
    pub(super) chief: ChiefModel,
    /// The chief over the run (the frames every tick reads).
    pub(super) path: ChiefPath,
    /// Whether the position law and the aim model the chief's true frame (`control.model:
    /// TrueFrame` with an integrated chief) rather than eq 1–3's circular one.
    pub(super) true_frame: bool,
    /// The Earth's dipole field model, with the magnetic torque.
    pub(super) field: Option<Dipole>,
    pub(super) wheel_max_torque_nm: f64,
    pub(super) wheel_max_momentum_nms: f64,
    pub(super) min_on_s: Option<f64>,
    /// Momentum unloading, when it is on and the wheels hold the attitude.
    pub(super) unload: Option<UnloadConfig>,
    pub(super) aim_from: AimFrom,
    pub(super) maneuver_s: f64,
    /// The epoch, for the Sun's direction, when a star tracker has a Sun or Earth exclusion.
    pub(super) sky_epoch: Option<Epoch>,
}

/// What a tick's chains read of the formation's world: the frame and the target, the chief
/// and its LVLH frame, the Earth's field at the chief (zero without the magnetic torque), and
/// at an output tick the target's elevation.
#[derive(Clone, Copy, Debug)]
pub(super) struct Instant {
    pub(super) frame: Frame,
    pub(super) lvlh: Lvlh,
    pub(super) field_n_t: Vector3<f64>,
    pub(super) elevation_rad: Option<f64>,
    /// The index in the mission of the frame's target.
    pub(super) target_index: usize,
    /// The circular chief's frames at the RK4 stages of the step from this tick to the next
    /// (computed once for the formation; `None` with an integrated chief).
    pub(super) stage_frames: Option<StageFrames>,
}
