//! # boresight-core
//!
//! The engine of Boresight, a workbench for formations of satellites that point one instrument
//! axis (body +z) at a common target. This crate is pure computation: no UI, no files, no
//! terminal. The `boresight` binary (crate `app`) is the shell around it.
//!
//! **Frames.** LVLH `H` of the chief on a circular orbit: +y radial outward, +z along the orbit
//! angular momentum, +x = y × z (opposite to the velocity). Body `B`: boresight along +z.
//! Names carry frames and units: `r_h_m` (position, LVLH components, metres), `dcm_bh` (maps H
//! components to B components), `q_bh` (the quaternion of that matrix).
//!
//! **Quaternions.** Shuster/JPL, scalar last, `A(q)` maps reference to body components, see
//! [`attitude`].
//!
//! Modules, in the order data flows through them:
//! * [`units`]: the conversions between the mission file's units and SI.
//! * [`attitude`]: quaternion and rotation conventions.
//! * [`scenario`]: the mission schema (serde, the file's units, every default), its one
//!   validation pass, its warnings, and the checked, planned, SI [`scenario::Scenario`].
//! * [`planner`]: the virtual-structure pointing geometry of patent KR 10-0865904, claims 1–4.
//! * [`orbit`]: the chief's circular orbit and the LVLH frame in inertial space.
//! * [`perturbations`]: J2, drag and the gravity-gradient torque.
//! * [`chief`]: the chief as the truth flies it (circular, or integrated under J2 and drag) and
//!   the LVLH frame built from its state.
//! * [`earth`]: the epoch and the turning Earth (IAU 2006/2000A through SOFA), WGS-84 sites,
//!   the Sun.
//! * [`target`]: the target fixed in LVLH, on the ground or among the stars, in LVLH at any
//!   time, and a ground site's passes.
//! * [`schedule`]: the pointing timeline over several targets (the exact optimum over windows
//!   with pair-dependent slews) and the check of a hand-written one.
//! * [`flight`]: the timeline as flown: its phases, the slews between entries, each
//!   satellite's command over the run.
//! * [`chain`]: the stage interface of the GN&C chain and its ideal stages.
//! * [`guidance`]: the virtual-structure manoeuvre and each satellite's desired motion.
//! * [`aim`]: guidance's attitude command aimed from the satellite's own position.
//! * [`control`]: the feedback-linearising position law (eq 36) and quaternion feedback
//!   (eq 38–39), with the eq 40 check, the eq 41 Lyapunov function and sampled-loop stability.
//! * [`allocation`]: the thrust-allocation QP (Clarabel) and its KKT-certified fast path.
//! * [`dynamics`]: relative orbit (eq 1–3) and rigid-body attitude (eq 4–6) truth, RK4.
//! * [`rng`]: the deterministic random streams of the sensor models.
//! * [`sensors`]: the gyro and star-tracker models of seed 2.
//! * [`estimator`]: the multiplicative EKF of seed 2 (DESIGN.md §5).
//! * [`navigation`]: the navigation stage: sensors + MEKF on the gyro's clock, with statistics.
//! * [`sim`]: the fixed-step scheduler, each satellite's chain, and the recorded series.
//! * [`ccsds`]: what the CCSDS ephemeris and attitude messages carry: states and attitudes in
//!   GCRF from the run's LVLH ones, KVN's text rule, the interpolation degree.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod aim;
pub mod allocation;
pub mod attitude;
pub mod budget;
pub mod ccsds;
pub mod chain;
pub mod chief;
pub mod control;
pub mod dynamics;
pub mod earth;
pub mod estimator;
pub mod flight;
pub mod geomagnetic;
pub mod guidance;
mod jet;
pub mod momentum;
pub mod navigation;
pub mod orbit;
pub mod perturbations;
pub mod planner;
mod rk4;
pub mod rng;
pub mod scenario;
pub mod schedule;
pub mod sensors;
pub mod sim;
pub mod target;
pub mod units;

pub use attitude::Quat;
pub use planner::{FormationPlan, Plan, PlanError, SatellitePlan, SatelliteSpec, plan};
