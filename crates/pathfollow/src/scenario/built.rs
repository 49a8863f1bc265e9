//! A checked, built scenario: what loading a file gives, and all that the runner, the
//! report, `compare` and `sweep` read. Nothing here is checked or built again.
//!
//! A simulation ([`Simulation`]) holds the robot (or the robot on its base), the framed
//! path, how the plant departs from the model, the sensors, the controller's settings,
//! the sampled loop's settings and the initial state; an analysis ([`Analysis`]) holds
//! what it computes on. To vary a parameter, edit the spec and build again
//! ([`Scenario::edited`]): the spec is the one description, the built parts follow it.

use std::path::PathBuf;

use crate::analysis::zero_dynamics::{PortraitSpec, ZeroDynamicsConfig};
use crate::control::ControllerSettings;
use crate::control::baseline::PidSettings;
use crate::path::file::LoadedPath;
use crate::sim::{SensorConfig, SimConfig};
use crate::system::mobile::{BaseEffects, MobileLayout, MobileManipulator};
use crate::system::uncertainty::UncertaintyRanges;
use crate::system::urdf::UrdfArm;
use crate::system::{
    ArmModel, CpmArm, Limits, MechanicalModel, MotorDrive, Perturbable, Plant, PlantEffects, Scaling,
    SystemError, Transmission, TwoBlocks,
};

use super::ScenarioError;
use super::spec::{ScenarioSpec, TubeKind};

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
#[derive(Debug, Clone)]
pub enum Content {
    /// A closed-loop run.
    Simulation(Box<Simulation>),
    /// An analysis that is not a closed-loop run (S4, S6).
    Analysis(Analysis),
}

/// The analyses of `[analysis]`.
#[derive(Debug, Clone)]
pub enum Analysis {
    /// Algorithm 1's convexity window (4.7) on `path`, printed and squared (E4).
    ConvexityWindow {
        /// The path.
        path: LoadedPath,
        /// Control period for the safe speed (s).
        period: f64,
        /// Grid samples per segment of the whole-path minimum.
        samples: usize,
    },
    /// The planar arm's zero dynamics (Example 4, Figure 4.8).
    ZeroDynamics {
        /// The arm, circle and gains.
        config: ZeroDynamicsConfig,
        /// The portrait's grid and the equilibrium search.
        portrait: PortraitSpec,
    },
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
}

impl Simulation {
    /// The number of control steps of the run.
    pub fn steps(&self) -> usize {
        (self.duration / self.config.control_period - 1e-9).ceil().max(0.0) as usize
    }
}

/// The measures' settings of `[outputs]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasureOptions {
    /// Start of the "after convergence" window (s).
    pub settle_time: f64,
    /// η2_ref of the speed-error measure (m/s): the file's, else the tangential law's.
    pub speed_reference: Option<f64>,
}

/// The files of `[outputs]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputOptions {
    /// Write timeseries.csv.
    pub timeseries: bool,
    /// Samples per segment of path.csv (0: none).
    pub path_samples: usize,
}

/// The robot model the controller uses (and the plant departs from).
#[derive(Debug, Clone)]
pub enum Robot {
    /// The CPM-like arm (§2.1.1).
    Cpm(CpmArm),
    /// The planar arm of Example 4.
    Planar(ArmModel),
    /// Example 3's two blocks, with the controller's limits (x₁ limited, x₃ free).
    TwoBlocks {
        /// The model.
        model: TwoBlocks,
        /// The limits the controller uses.
        limits: Limits,
    },
    /// An arm from URDF.
    Urdf(UrdfArm),
    /// The CPM on a wheeled base (Chapter 5).
    MobileCpm(Box<MobileManipulator<CpmArm>>),
    /// A URDF arm on a wheeled base (Chapter 5).
    MobileUrdf {
        /// The arm as loaded (joint names, URDF data).
        arm: Box<UrdfArm>,
        /// The arm mounted on its base.
        system: Box<MobileManipulator<ArmModel>>,
    },
}

/// The CPM's joint names (§2.1.1).
const CPM_JOINTS: [&str; 4] = ["waist q1", "shoulder q2", "elbow q3", "wrist q4"];

impl Robot {
    /// The output dimension P of the whole system.
    pub fn output_dim(&self) -> usize {
        match self {
            Robot::Cpm(a) => a.output_dim(),
            Robot::Planar(a) => a.output_dim(),
            Robot::TwoBlocks { model, .. } => model.output_dim(),
            Robot::Urdf(a) => a.model.output_dim(),
            Robot::MobileCpm(m) => m.settings().p,
            Robot::MobileUrdf { system, .. } => system.settings().p,
        }
    }

    /// The limits the controller uses (for a mobile manipulator the whole system's:
    /// N + 3 + δ_s coordinates, inputs (u_arm, u_b, γ_s)).
    pub fn limits(&self) -> &Limits {
        match self {
            Robot::Cpm(a) => a.limits(),
            Robot::Planar(a) => a.limits(),
            Robot::TwoBlocks { limits, .. } => limits,
            Robot::Urdf(a) => a.model.limits(),
            Robot::MobileCpm(m) => m.limits(),
            Robot::MobileUrdf { system, .. } => system.limits(),
        }
    }

    /// The arm's rigid-body model (for the stick figure); none for the two blocks.
    pub fn arm_model(&self) -> Option<&ArmModel> {
        match self {
            Robot::Cpm(a) => Some(a.model()),
            Robot::MobileCpm(m) => Some(m.arm().model()),
            Robot::Planar(a) => Some(a),
            Robot::Urdf(a) => Some(&a.model),
            Robot::MobileUrdf { system, .. } => Some(system.arm()),
            Robot::TwoBlocks { .. } => None,
        }
    }

    /// The arm's joint names (empty where the model has none).
    pub fn joint_names(&self) -> Vec<String> {
        match self {
            Robot::Cpm(_) | Robot::MobileCpm(_) => CPM_JOINTS.iter().map(|s| s.to_string()).collect(),
            Robot::Urdf(a) => a.joints.iter().map(|j| j.name.clone()).collect(),
            Robot::MobileUrdf { arm, .. } => arm.joints.iter().map(|j| j.name.clone()).collect(),
            Robot::Planar(_) | Robot::TwoBlocks { .. } => Vec::new(),
        }
    }

    /// The unit of the arm's inputs.
    pub fn input_unit(&self) -> &'static str {
        match self {
            Robot::Cpm(_) | Robot::MobileCpm(_) => "% duty",
            Robot::Planar(_) => "N·m",
            Robot::TwoBlocks { .. } => "N",
            Robot::Urdf(_) | Robot::MobileUrdf { .. } => {
                let torque = MotorDrive::torque();
                let arm = self.arm_model().map_or(&[][..], |a| a.transmissions());
                if arm.iter().any(|t| matches!(t, Transmission::Motor(d) if *d != torque)) {
                    "V or N·m"
                } else {
                    "N·m"
                }
            }
        }
    }

    /// The nominal arm the plant departs from: (bodies, transmissions, joints, inputs);
    /// for a mobile manipulator the arm's (the base's departure is [`BaseEffects`]).
    pub fn plant_dims(&self) -> (usize, usize, usize, usize) {
        fn dims<M: Perturbable>(m: &M) -> (usize, usize, usize, usize) {
            (m.body_count(), m.transmission_count(), m.dof(), m.input_dim())
        }
        match self {
            Robot::Cpm(a) => dims(a),
            Robot::MobileCpm(m) => dims(m.arm()),
            Robot::Planar(a) => dims(a),
            Robot::Urdf(a) => dims(&a.model),
            Robot::MobileUrdf { system, .. } => dims(system.arm()),
            Robot::TwoBlocks { model, .. } => dims(model),
        }
    }

    /// The mobile manipulator's layout, if the robot rides on a base.
    pub fn mobile_layout(&self) -> Option<MobileLayout> {
        match self {
            Robot::MobileCpm(m) => Some(m.layout()),
            Robot::MobileUrdf { system, .. } => Some(system.layout()),
            _ => None,
        }
    }

    /// The arm's number of inputs (a mobile manipulator's arm part).
    pub fn arm_inputs(&self) -> usize {
        match self {
            Robot::MobileCpm(m) => m.arm().input_dim(),
            Robot::MobileUrdf { system, .. } => system.arm().input_dim(),
            _ => self.limits().u_min.len(),
        }
    }
}

/// The path of a simulation and its transverse coordinates.
#[derive(Debug, Clone)]
pub enum SimPath {
    /// The path's moving frame (Chapter 4).
    Frame(LoadedPath),
    /// Chapter 3's level set (3.11)–(3.12) of a circle; `path` is the circle as a curve,
    /// for the measures.
    LevelSet {
        /// The circle as a curve.
        path: LoadedPath,
        /// The level set's parameters (3.10): o_c, r, Y_c1, Y_c2, ψ.
        circle: LevelSetCircleSpec,
    },
    /// The output line itself (P = 1, Example 3).
    Axis,
}

impl SimPath {
    /// The path as a curve (none for the axis).
    pub fn loaded(&self) -> Option<&LoadedPath> {
        match self {
            SimPath::Frame(p) | SimPath::LevelSet { path: p, .. } => Some(p),
            SimPath::Axis => None,
        }
    }

    /// Which transverse coordinates.
    pub fn tube(&self) -> TubeKind {
        match self {
            SimPath::LevelSet { .. } => TubeKind::LevelSet,
            _ => TubeKind::Frame,
        }
    }
}

/// The circle (3.10) of a level-set tube, as the file gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelSetCircleSpec {
    /// o_c (m).
    pub center: [f64; 3],
    /// r (m).
    pub radius: f64,
    /// Y_c1.
    pub axis1: [f64; 3],
    /// Y_c2.
    pub axis2: [f64; 3],
    /// The constant coordinates past the third (ψ), P − 3 of them.
    pub psi: Vec<f64>,
}

/// The controller of a simulation.
#[derive(Debug, Clone)]
pub enum ControllerChoice {
    /// The path follower (Figure 4.1).
    PathFollowing(ControllerSettings),
    /// §3.3's independent-joint PID on inverse-kinematics references (CPM, P = 4).
    TrajectoryPid {
        /// The gains.
        pid: PidSettings,
        /// λ(0) of the reference.
        lambda0: f64,
        /// dλ/dt of the reference (1/s).
        rate: f64,
    },
}

/// How the simulated plant departs from the model.
#[derive(Debug, Clone)]
pub struct PlantModel {
    /// Scaled parameters and the effects the model lacks.
    pub departure: Departure,
    /// A mobile manipulator's real base (lag, wheel limits, steering stops).
    pub base: BaseEffects,
}

/// The arm plant's departure from the nominal model.
#[derive(Debug, Clone)]
pub enum Departure {
    /// The plant is the model.
    Perfect,
    /// Given factors and effects.
    Explicit {
        /// Factors per body and transmission.
        scaling: Scaling,
        /// Friction, deadband, lag.
        effects: PlantEffects,
    },
    /// One plant drawn from ranges with `seed` (a sweep sets the seed per sample).
    Ranges {
        /// The ranges.
        ranges: UncertaintyRanges,
        /// Seed of the draw.
        seed: u64,
    },
}

impl PlantModel {
    /// The plant around `nominal`.
    pub fn build<M: Perturbable + Clone>(&self, nominal: &M) -> Result<Plant<M>, SystemError> {
        match &self.departure {
            Departure::Perfect => Ok(Plant::perfect(nominal.clone())),
            Departure::Explicit { scaling, effects } => Plant::from_nominal(nominal, scaling, effects.clone()),
            Departure::Ranges { ranges, seed } => Plant::draw(nominal, ranges, *seed),
        }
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

    /// The scenario with its spec changed by `edit` and built again (errors refer to the
    /// edited spec's TOML rendering).
    pub fn edited(&self, edit: impl FnOnce(&mut ScenarioSpec)) -> Result<Scenario, ScenarioError> {
        let mut spec = self.spec.clone();
        edit(&mut spec);
        let mut s = super::load::from_spec(&spec, self.base.as_deref())?;
        s.source = self.source.clone();
        Ok(s)
    }
}
