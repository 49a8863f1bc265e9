//! Mechanical systems: models and plants (Chapter 2).
//!
//! * [`MechanicalModel`] — Euler–Lagrange systems with motor input (2.2)–(2.4): M(q),
//!   the bias C(q,q̇)q̇ + G(q), A(q), h(q), J(q), J̇q̇, limits.
//! * [`ControlAffineSystem`] — the class-agnostic view the controller uses: ẋ = F(x, u),
//!   y, ẏ and ÿ = a(x) + b(x)u ([`OutputSplit`], SPEC-NOTES E1). [`EulerLagrange`]
//!   provides it for every mechanical model.
//! * [`rigid`] — spatial-algebra dynamics of kinematic trees (RNEA, CRBA, Jacobians).
//! * Models: [`CpmArm`] (§2.1.1, (2.5)–(2.7), E7, E8), [`planar_arm`] (Example 4),
//!   [`TwoBlocks`] (Example 3); every parameter in [`params`].
//! * [`uncertainty`] — plants: scaled models plus friction, deadband and lag.
//! * [`ik`] — inverse kinematics and the feasibility check of a path.
//!
//! Models are immutable and `Send + Sync`; every evaluation works in a workspace created
//! once, so that the per-step calls allocate nothing.

// Index loops over several parallel buffers read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

mod arm;
mod blocks;
mod control_affine;
mod cpm;
mod el;
mod error;
pub mod ik;
pub mod kinematic;
mod limits;
mod linalg;
mod mechanical;
pub mod mobile;
pub mod params;
mod planar;
pub mod push;
pub mod rigid;
mod skeleton;
mod transmission;
pub mod uncertainty;
pub mod urdf;
pub mod vehicle;

pub use arm::{ArmModel, ArmWorkspace, OutputComponent, rigid_terms};
pub use blocks::TwoBlocks;
pub use control_affine::{
    BiasCoordinate, ControlAffineSystem, DynamicalSystem, KineticTerms, OutputSplit, PhysicalPlant,
};
pub use cpm::{CpmArm, CpmOutput, two_link_ik};
pub use el::{ElWorkspace, EulerLagrange};
pub use error::SystemError;
pub use limits::Limits;
pub use linalg::{cholesky_in_place, cholesky_solve, cholesky_solve_matrix};
pub use mechanical::{DynamicsTerms, KinematicsTerms, MechanicalModel};
pub use planar::planar_arm;
pub use push::{PushSettings, Pushed, PushedWorkspace, joint_force};
pub use skeleton::Skeleton;
pub use transmission::{ActuatorGeometry, DcMotor, Extension, MotorDrive, Transmission};
pub use uncertainty::{Perturbable, Plant, PlantEffects, Scaling};
