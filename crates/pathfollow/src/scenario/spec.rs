//! The scenario file format: a TOML document whose tables are the serde types gathered
//! here (each defined beside its building, one file per table).
//!
//! ```toml
//! [scenario]                    # name, one line, the thesis figure it reproduces
//! name = "S3"
//! description = "CPM-like arm, P = 3, on the self-intersecting quintic"
//! figure = "Figures 4.9-4.13"
//!
//! [robot]                       # the model the controller uses (Chapter 2)
//! model = "cpm"                 # "cpm", "planar", "two_blocks" or "urdf"
//! output = "tool_point"         # cpm: "tool_point" (P = 3) or "wrist_pose" (P = 4)
//!
//! [vehicle]                     # optional: a wheeled base (Chapter 5)
//! kind = "unicycle"             # "unicycle", "car_like", "omnidirectional", "two_steering"
//!
//! [plant]                       # how the simulated plant departs from the model
//! kind = "explicit"             # "perfect", "explicit" or "ranges"
//!
//! [path]                        # the path schema of pathfollow::path::file,
//! kind = "spline"               # or file = "paths/s3.toml" relative to this file
//!
//! [controller]                  # laws (3.17), (3.20), redundancy (4.17)-(4.19)
//! [simulation]                  # duration, period, integrator, sensors, start
//! [outputs]                     # the measures' window and the files written
//! ```
//!
//! Units are SI throughout: metres, seconds, kilograms, **radians** for every angle
//! (joint limits, preferred ranges, initial joint angles); CPM inputs are % duty cycle
//! (§2.1.1). An angle given in degrees by mistake is caught where it leaves its joint's
//! limits. Every table rejects unknown keys (the loader suggests the nearest valid key).
//!
//! Analyses that are not a closed-loop simulation (S4's convexity windows, S6's phase
//! portrait of the zero dynamics) are files with an `[analysis]` table ([`AnalysisSpec`]).
//!
//! Any arm from URDF is `model = "urdf"` in [`RobotSpec`]; a `[vehicle]` table
//! ([`VehicleSpec`]) mounts the arm on a wheeled base (Chapter 5: the mobile manipulator
//! of `pathfollow::system::mobile`, with the dynamic extension (5.1)).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub use super::analysis::AnalysisSpec;
pub use super::controller::{ControllerKind, ControllerSpec, TubeKind};
pub use super::plant::{
    BaseEffectsSpec, EffectRangesSpec, EffectsSpec, PlantSpec, ScalingRangesSpec, ScalingSpec,
};
pub use super::robot::{CpmOutputName, DriveSpec, RobotSpec};
pub use super::simulation::{
    InitialSpec, IntegratorSpec, OutputsSpec, SensorModel, SensorsSpec, SimulationSpec, VelocityName,
};
pub use super::vehicle::VehicleSpec;

pub use crate::path::file::PathSpec;

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Name, description and the thesis figure.
    pub scenario: Meta,
    /// An analysis instead of a simulation (S4, S6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analysis: Option<AnalysisSpec>,
    /// The robot model the controller uses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotSpec>,
    /// A wheeled base the arm is mounted on (Chapter 5); absent: a fixed-base arm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<VehicleSpec>,
    /// The simulated plant's departure from the model (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<PlantSpec>,
    /// The path: the keys of a path file (`pathfollow::path::file`), or `file = "..."`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<PathSpec>,
    /// The controller.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<ControllerSpec>,
    /// The simulation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simulation: Option<SimulationSpec>,
    /// The measures' window and the files a run writes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<OutputsSpec>,
}

/// `[scenario]`: what the file is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    /// Short name (e.g. "S3"); names the default output directory out/NAME.
    pub name: String,
    /// One line.
    #[serde(default)]
    pub description: String,
    /// The thesis figure or section the scenario reproduces.
    #[serde(default)]
    pub figure: String,
}

/// The JSON Schema of scenario files (for editors and checks).
pub fn json_schema() -> serde_json::Value {
    let schema = schemars::schema_for!(ScenarioSpec);
    serde_json::to_value(&schema).unwrap_or(serde_json::Value::Null)
}
