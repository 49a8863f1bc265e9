//! A checked, built scenario: what loading a file gives, and all that the runner, the
//! report, `compare` and `sweep` read. Nothing here is checked or built again.
//!
//! A simulation ([`Simulation`]) holds the robot (or the robot on its base), the framed
//! path, how the plant departs from the model, the sensors, the controller's settings,
//! the sampled loop's settings and the initial state; an analysis ([`Analysis`]) holds
//! what it computes on. To vary a parameter, edit the spec and build again
//! ([`Scenario::edited`]): the spec is the one description, the built parts follow it.

use std::path::PathBuf;

use crate::sim::{SensorConfig, SimConfig};
use crate::system::push::PushSettings;

use super::ScenarioError;
pub use super::analysis::Analysis;
pub use super::controller::ControllerChoice;
pub use super::path::{LevelSetCircleSpec, SimPath};
pub use super::plant::{Departure, PlantModel};
pub use super::robot::Robot;
pub use super::simulation::{MeasureOptions, OutputOptions};
use super::spec::ScenarioSpec;

/// A checked, built scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The spec as read (echoed into `summary.json`).
    pub spec: ScenarioSpec,
    /// Where it came from (a file name or `builtin:NAME`).
    pub source: String,
    /// The directory relative files in it are resolved against (files only).
    pub base: Option<PathBuf>,
    /// What it runs.
    pub content: Content,
}

/// A simulation or an analysis.
// Built once per scenario and moved rarely: the variants' sizes cost nothing here.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Content {
    /// A closed-loop run.
    Simulation(Box<Simulation>),
    /// An analysis that is not a closed-loop run (S4, S6).
    Analysis(Analysis),
}

/// A closed-loop simulation, built.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The model the controller uses.
    pub robot: Robot,
    /// The path and its transverse coordinates.
    pub path: SimPath,
    /// How the simulated plant departs from the model.
    pub plant: PlantModel,
    /// The controller.
    pub controller: ControllerChoice,
    /// The speed profile along the path to plan before the run (path following;
    /// `[controller.speed_plan]`, the joint velocity limits resolved).
    pub speed_plan: Option<crate::experiment::speed_plan::SpeedPlanSettings>,
    /// The sampled loop (period, integrator, saturation).
    pub config: SimConfig,
    /// Simulated time (s).
    pub duration: f64,
    /// The sensors.
    pub sensors: SensorConfig,
    /// The initial model state: (q, q̇), or for a mobile manipulator the model state
    /// (q, x_b, θ, σ | q̇, γ_b, 0) of `pathfollow::system::mobile`.
    pub x0: Vec<f64>,
    /// What the measures compare against.
    pub measures: MeasureOptions,
    /// The files a run writes.
    pub outputs: OutputOptions,
    /// Warnings of the model (ρ ≥ 0 in the dynamic extension (5.1)).
    pub warnings: Vec<String>,
    /// A push on the tool, in the plant only.
    pub push: Option<PushSettings>,
}

impl Simulation {
    /// The number of control steps of the run.
    pub fn steps(&self) -> usize {
        (self.duration / self.config.control_period - 1e-9)
            .ceil()
            .max(0.0) as usize
    }
}

impl Scenario {
    /// The simulation, or why this scenario is none.
    pub fn simulation(&self) -> Result<&Simulation, ScenarioError> {
        match &self.content {
            Content::Simulation(s) => Ok(s),
            Content::Analysis(_) => Err(ScenarioError::NotASimulation {
                name: self.spec.scenario.name.clone(),
            }),
        }
    }

    /// The simulation, mutable (to set a sweep sample's seed).
    pub fn simulation_mut(&mut self) -> Result<&mut Simulation, ScenarioError> {
        match &mut self.content {
            Content::Simulation(s) => Ok(s),
            Content::Analysis(_) => Err(ScenarioError::NotASimulation {
                name: self.spec.scenario.name.clone(),
            }),
        }
    }

    /// The scenario's name.
    pub fn name(&self) -> &str {
        &self.spec.scenario.name
    }
}
