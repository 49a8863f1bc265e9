//! # pathfollow
//!
//! Robust spline path following for redundant mechanical systems, after the thesis
//! *Robust Spline Path Following for Redundant Mechanical Systems* (cited as "the thesis",
//! equations as (4.19)) with the errata of the project's `SPEC-NOTES.md` (cited as E1–E9):
//! the end-effector approaches and traverses a path through waypoints with no time
//! schedule, by transverse feedback linearization on the arclength η and the cross-track
//! errors ξ, robust to model error, using its redundant joints (and a mobile base) to stay
//! away from limits.
//!
//! The crate is split as the block diagram of the method (Figure 4.1), bottom up:
//!
//! * [`path`] — curves, splines through waypoints, moving frames, arclength, the
//!   warm-started projection (Algorithm 1) and the tube coordinates (η1, ξ1) with their
//!   derivatives; the path file schema ([`path::file`]). Pure geometry: it knows nothing
//!   of robots.
//! * [`system`] — models and plants (Chapter 2): M(q), bias, A(q), h(q), J(q), J̇q̇ of the
//!   CPM-like arm, planar arms, two blocks and any URDF arm; wheeled vehicles and mobile
//!   manipulators (Chapter 5); plants with model error; velocity-commanded arms
//!   ([`system::kinematic`]). It knows nothing of paths.
//! * [`control`] — the controller: decoupling (α, β, E1), the tangential and transversal
//!   outer loops ((3.17), (3.20)), the redundancy resolution ((4.17)–(4.19)) and the one
//!   allocation-free [`control::PathFollower`] step; the trajectory-tracking baseline;
//!   the relative-degree-one law for velocity-commanded arms ([`control::velocity`]).
//! * [`sim`] — the sampled-data loop (zero-order hold, RK4 / Dormand–Prince, encoders,
//!   noise), its log and the SPEC-NOTES §5 measures.
//! * [`scenario`] — scenarios as TOML files: the schema, the loader that checks and
//!   builds a [`scenario::Scenario`] once, the built-in files S1–S9 and the URDF arms.
//! * [`experiment`] — the one runner of a built scenario and the measures of a run.
//! * [`analysis`] — analyses that are not a closed-loop run (S4's convexity windows,
//!   S6's zero dynamics) and Example 3's closed forms.
//! * [`source`] — TOML input with positions: a dotted key becomes file:line:column.
//!
//! Geometry is generic over the output dimension `P` (a const generic), so that every
//! per-step computation lives on the stack and allocates nothing; a path read from a file
//! is dispatched to its P once ([`path::file::PathByDimension::visit`]).
//!
//! The central types are in the [`prelude`]:
//!
//! ```
//! use pathfollow::prelude::*;
//!
//! let scenario = builtin::load("S3").expect("the built-in S3");
//! let sim = scenario.simulation().expect("a simulation");
//! assert_eq!(sim.robot.output_dim(), 3);
//! ```

#![warn(missing_docs)]

pub mod analysis;
pub mod control;
pub mod embed;
pub mod experiment;
pub mod path;
pub mod scenario;
pub mod sim;
pub mod source;
pub mod system;

/// The central types: a path, a model, the controller, a scenario and its run.
pub mod prelude {
    pub use crate::control::{ControllerSettings, PathFollower};
    pub use crate::embed::{
        BuildError, Finish, Interface, IntoPath, KinematicFollower, Options, Status, StatusOptions,
        StepError, TorqueFollower, TorqueGains, VelocityGains,
    };
    pub use crate::experiment::{Outcome, RunHooks, run};
    pub use crate::path::file::{AnyPath, LoadedPath, PathByDimension, PathSpec, PathVisitor};
    pub use crate::path::frame::FrameChoice;
    pub use crate::path::spline::{Spline, SplineOptions};
    pub use crate::path::{Curve, FramedPath, PathError, TubeMap, Vector};
    pub use crate::scenario::{Scenario, ScenarioError, Simulation, builtin};
    pub use crate::sim::metrics::Measures;
    pub use crate::sim::{Controller, SimConfig, Simulator};
    pub use crate::source::SpecError;
    pub use crate::system::urdf::{UrdfArm, UrdfOptions, load_urdf_str};
    pub use crate::system::{ArmModel, ControlAffineSystem, EulerLagrange, Limits, MechanicalModel};
}
