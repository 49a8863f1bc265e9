//! Errors of building or running a scenario.

use thiserror::Error;

/// What can stop a scenario.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The path could not be built.
    #[error("path: {0}")]
    Path(#[from] crate::path::PathError),
    /// The model or plant is invalid.
    #[error("system: {0}")]
    System(#[from] crate::system::SystemError),
    /// The controller refused its settings or failed.
    #[error("controller: {0}")]
    Control(#[from] crate::control::ControlError),
    /// The simulation failed.
    #[error("simulation: {0}")]
    Sim(#[from] crate::sim::SimError),
    /// The run was interrupted (SIGINT) at simulated time `t` (s).
    #[error("interrupted at t = {t} s")]
    Interrupted {
        /// Simulated time of the last step.
        t: f64,
    },
    /// The scenario's own setup failed.
    #[error("{0}")]
    Setup(String),
}
