//! What one allocation achieved and what every allocation so far did (DESIGN.md §4): the
//! status (solved, saturated, failed), the delivered wrench and its residuals, the counters.
//!
//! **Frames and units.** Body axes `B`; forces and force residuals \[N\], torques and torque
//! residuals [N·m].
//!
//! **Equations** (the parent module's docs, "Status"). The residuals `|B_F f − F_cmd|` and
//! `|B_τ f − τ_cmd|`; a demand is attainable when they are within [`ATTAINABLE_TOLERANCE`] on
//! the rows with non-zero weight, and out of reach when the Farkas bound
//! `Σ f_max,j max(0, (Bᵀy)_j) < yᵀd` holds (the allocator decides both).
//!
//! **Limits.** The counters are totals since the allocator was built; differences of two
//! snapshots are taken with [`AllocationStats::add_difference`].

use nalgebra::Vector3;

/// A demand met to within this much (N for force, N·m for torque) counts as met, 50 times the
/// default weights' own offset.
pub const ATTAINABLE_TOLERANCE: f64 = 1e-6;

/// The outcome of one allocation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AllocationStatus {
    /// The demand is attainable, and the optimum was found.
    Solved,
    /// The demand is out of reach; the optimum (the best attainable thrust) is used.
    Saturated,
    /// The solver gave up; the thrust is zero for this period.
    Failed,
}

/// One allocation's result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AllocationResult {
    /// Solved, saturated or failed.
    pub status: AllocationStatus,
    /// The force the thrusters deliver, body axes \[N\].
    pub force_b_n: Vector3<f64>,
    /// The torque the thrusters deliver about the centre of mass, body axes [N·m].
    pub torque_b_nm: Vector3<f64>,
    /// `|B_F f − F_cmd|` \[N\].
    pub force_residual_n: f64,
    /// `|B_τ f − τ_cmd|` [N·m].
    pub torque_residual_nm: f64,
    /// Whether the fast path certified the answer (no Clarabel call for the objective).
    pub fast_path: bool,
    /// With wheels: even `f = 0` overloads a wheel (its command is outside `[min, max]` on
    /// some axis), so the thrusters were asked for the part outside (module docs).
    pub wheels_overloaded: bool,
    /// With wheels: a torque row is active at the optimum (the optimum without the wheels'
    /// constraint would overload a wheel), so the thrusts differ from
    /// [`Allocator::allocate`](super::Allocator::allocate)'s.
    pub wheel_limited: bool,
}

/// Counters over every allocation so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AllocationStats {
    /// Allocations (one per control period).
    pub solves: u64,
    /// Clarabel calls (for the objective and for the reach check).
    pub clarabel_solves: u64,
    /// Allocations answered by the fast path without calling Clarabel for the objective.
    pub fast_path_solves: u64,
    /// Clarabel solves whose active set gave a KKT-certified exact optimum.
    pub polished: u64,
    /// Times Clarabel was rebuilt (around the demand at hand) after a solve it gave up on.
    pub clarabel_rebuilds: u64,
    /// Saturated allocations.
    pub saturated: u64,
    /// Failed allocations.
    pub failures: u64,
    /// Largest force residual of an attainable (solved) allocation \[N\].
    pub max_force_residual_n_when_attainable: f64,
    /// Allocations with wheels whose torque rows were active at the optimum
    /// ([`AllocationResult::wheel_limited`]).
    pub wheel_limited: u64,
    /// Allocations with wheels where even `f = 0` overloads a wheel, the thrusters asked for
    /// the part of the command outside its range ([`AllocationResult::wheels_overloaded`]).
    pub wheel_limit_infeasible: u64,
}

impl AllocationStats {
    /// Adds the counts `after − before` (the largest residual: the larger of the two).
    pub fn add_difference(&mut self, after: &AllocationStats, before: &AllocationStats) {
        self.solves += after.solves - before.solves;
        self.clarabel_solves += after.clarabel_solves - before.clarabel_solves;
        self.fast_path_solves += after.fast_path_solves - before.fast_path_solves;
        self.polished += after.polished - before.polished;
        self.clarabel_rebuilds += after.clarabel_rebuilds - before.clarabel_rebuilds;
        self.saturated += after.saturated - before.saturated;
        self.failures += after.failures - before.failures;
        self.max_force_residual_n_when_attainable = self
            .max_force_residual_n_when_attainable
            .max(after.max_force_residual_n_when_attainable);
        self.wheel_limited += after.wheel_limited - before.wheel_limited;
        self.wheel_limit_infeasible += after.wheel_limit_infeasible - before.wheel_limit_infeasible;
    }
}

/// Residuals of the wrench `w` (force, torque) against `demand`: force \[N\] and torque
/// [N·m].
pub(super) fn residuals(w: &[f64; 6], demand: &[f64; 6]) -> (f64, f64) {
    let fr = Vector3::new(w[0] - demand[0], w[1] - demand[1], w[2] - demand[2]).norm();
    let tr = Vector3::new(w[3] - demand[3], w[4] - demand[4], w[5] - demand[5]).norm();
    (fr, tr)
}
