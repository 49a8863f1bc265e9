//! The path-following controller (Chapters 3–5), as the block diagram of Figure 4.1:
//!
//! * [`decoupling`] — α, β from the system's split and the tube map (E1).
//! * [`outer`] — tangential PI/PD with feed-forward; transversal PD and the robust (3.20).
//! * [`redundancy`] — (4.17)–(4.19) with the joint-limit bias (4.18).
//! * [`joint_reference`] — a planned joint path held in the null space (the speed plan).
//! * [`slowdown`] — the speed reference scaled down near a singular configuration.
//! * [`controller`] — [`PathFollower`]: one allocation-free step.

pub mod baseline;
pub mod continuous;
pub mod controller;
pub mod decoupling;
pub mod error;
pub mod joint_reference;
pub mod osc;
pub mod outer;
pub mod qp;
pub mod redundancy;
pub mod slowdown;
mod spectrum;
pub mod velocity;

pub use controller::{ControllerSettings, Events, PathFollower, StepReport};
pub use error::ControlError;
