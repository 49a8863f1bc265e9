//! Errors of loading, building or running a scenario.

use thiserror::Error;

use crate::source::SpecError;

/// What can stop a scenario.
#[derive(Debug, Error)]
pub enum ScenarioError {
    /// The file (or an edited spec) is malformed or inconsistent: file, line, column, key.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// No built-in has this name.
    #[error("unknown scenario `{name}`: built in are {known}")]
    UnknownBuiltin {
        /// The name asked for.
        name: String,
        /// The built-ins, comma-separated.
        known: String,
    },
    /// The scenario is an analysis, and a closed-loop run was asked for.
    #[error("`{name}` is an analysis, not a simulation: it has no run to measure")]
    NotASimulation {
        /// The scenario.
        name: String,
    },
    /// A simulation whose robot, path and controller do not go together: the loader
    /// refuses such files, so only a [`super::Simulation`] assembled by hand reaches this.
    #[error("unsupported scenario: {what}")]
    Unsupported {
        /// What does not go together.
        what: &'static str,
    },
    /// The path could not be built or evaluated.
    #[error("path: {0}")]
    Path(#[from] crate::path::PathError),
    /// The model or plant failed.
    #[error("system: {0}")]
    System(#[from] crate::system::SystemError),
    /// A kinematic (velocity- or position-commanded) plant refused its settings.
    #[error("plant: {0}")]
    Kinematic(#[from] crate::system::kinematic::KinematicError),
    /// The controller refused its settings or failed.
    #[error("controller: {0}")]
    Control(#[from] crate::control::ControlError),
    /// The simulation failed.
    #[error("simulation: {0}")]
    Sim(crate::sim::SimError),
    /// A duration override at or before the scenario's settle time: the measures after
    /// convergence would have no samples ([`crate::scenario::Scenario::with_duration`]).
    #[error(
        "duration {duration} s is not after `{name}`'s outputs.settle_time ({settle} s), so the measures after \
         convergence would have no samples; give more than {settle} s"
    )]
    DurationBeforeSettle {
        /// The override (s).
        duration: f64,
        /// The scenario.
        name: String,
        /// Its `outputs.settle_time` (s).
        settle: f64,
    },
    /// A log recorded elsewhere (another simulator, a robot) does not fit the scenario
    /// it is measured against ([`crate::experiment::outcome_of_log`]).
    #[error("the log does not fit the scenario: {0}")]
    LogMismatch(String),
    /// `[controller.speed_plan]` could not plan a profile.
    #[error(transparent)]
    SpeedPlan(#[from] crate::experiment::speed_plan::SpeedPlanError),
    /// The embedded follower that runs a path with corner stops could not be built.
    #[error("follower: {0}")]
    Follower(Box<crate::embed::BuildError>),
    /// The run was interrupted (SIGINT) at simulated time `t` (s).
    #[error("interrupted at t = {t} s")]
    Interrupted {
        /// Simulated time of the last step.
        t: f64,
    },
}

impl From<crate::sim::SimError> for ScenarioError {
    fn from(e: crate::sim::SimError) -> Self {
        match e {
            crate::sim::SimError::Interrupted { t } => ScenarioError::Interrupted { t },
            e => ScenarioError::Sim(e),
        }
    }
}
