//! Errors of a simulation run; each says when it happened.

use thiserror::Error;

use crate::system::SystemError;

/// The error type a [`super::Controller`] returns.
pub type ControllerError = Box<dyn std::error::Error + Send + Sync>;

/// What a controller returns to stop the run on request (a cancel flag, SIGINT): the
/// simulator reports it as [`SimError::Interrupted`], not as a failure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error("interrupted")]
pub struct Interrupt;

/// What can stop a simulation.
#[derive(Debug, Error)]
pub enum SimError {
    /// The plant could not be evaluated (non-finite state, singular M(q), …).
    #[error("plant failed at t = {t} s: {source}")]
    Plant {
        /// Simulation time.
        t: f64,
        /// The cause.
        source: SystemError,
    },
    /// The controller reported an error.
    #[error("controller failed at t = {t} s: {source}")]
    Controller {
        /// Simulation time.
        t: f64,
        /// The cause.
        source: ControllerError,
    },
    /// The controller asked to stop ([`Interrupt`]) at simulated time `t`.
    #[error("interrupted at t = {t} s")]
    Interrupted {
        /// Simulation time.
        t: f64,
    },
    /// The controller produced a non-finite input.
    #[error("controller produced u[{index}] = {value} at t = {t} s")]
    NonFiniteInput {
        /// Simulation time.
        t: f64,
        /// Input index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The adaptive integrator could not meet its tolerance.
    #[error("step size underflow at t = {t} s (h = {h:e}): the plant may be stiff or singular")]
    StepSizeUnderflow {
        /// Simulation time.
        t: f64,
        /// The step size reached.
        h: f64,
    },
    /// The adaptive integrator used more steps than allowed in one control period.
    #[error("more than {max_steps} integrator steps in one control period at t = {t} s")]
    TooManySteps {
        /// Simulation time.
        t: f64,
        /// The cap.
        max_steps: usize,
    },
    /// A configuration value is invalid.
    #[error("invalid simulation setting `{name}`: {reason}")]
    InvalidConfig {
        /// The setting.
        name: &'static str,
        /// Why.
        reason: String,
    },
}
