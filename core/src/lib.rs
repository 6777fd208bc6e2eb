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
//! Modules, in the order of the GN&C chain they will form:
//! * [`attitude`]: quaternion and rotation conventions.
//! * [`planner`]: the virtual-structure pointing geometry of patent KR 10-0865904, claims 1–4.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod attitude;
pub mod planner;

pub use attitude::Quat;
pub use planner::{FormationPlan, Plan, PlanError, SatellitePlan, SatelliteSpec, plan};
