//! The scenario file format: a TOML document whose tables are the serde types below.
//!
//! ```toml
//! [scenario]                    # name, one line, the thesis figure it reproduces
//! name = "S3"
//! description = "CPM-like arm, P = 3, on the self-intersecting quintic"
//! figure = "Figures 4.9-4.13"
//!
//! [robot]                       # the model the controller uses (Chapter 2)
//! model = "cpm"                 # "cpm", "planar" or "two_blocks"
//! output = "tool_point"         # cpm: "tool_point" (P = 3) or "wrist_pose" (P = 4)
//!
//! [plant]                       # how the simulated plant departs from the model
//! kind = "explicit"             # "perfect", "explicit" or "ranges"
//!
//! [path]                        # the keys of a path file (pathfollow::path::file),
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
//! portrait of the zero dynamics) are files with an `[analysis]` table and no robot.
//!
//! Later work adds variants without changing these: `model = "urdf"` in [`RobotSpec`]
//! and a `[vehicle]` table for mobile manipulators.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::control::baseline::PidSettings;
use crate::control::outer::{TangentialLaw, TransversalLaw};
use crate::control::redundancy::RedundancySettings;

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Name, description and the thesis figure.
    pub scenario: Meta,
    /// An analysis instead of a simulation (S4, S6); then no other table but `[scenario]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analysis: Option<AnalysisSpec>,
    /// The robot model the controller uses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotSpec>,
    /// The simulated plant's departure from the model (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<PlantSpec>,
    /// The path: inline keys of a path file, or `file = "..."`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<PathTable>,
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

/// `[analysis]`: the built-in analyses that are not closed-loop simulations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AnalysisSpec {
    /// Which analysis.
    pub kind: AnalysisKind,
}

/// The analyses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum AnalysisKind {
    /// S4 (Example 2): Algorithm 1's convexity window Δλ on the ellipse (2, 1), by (4.7)
    /// as printed and squared (E4), and the safe speed at 20 ms.
    ConvexityWindow,
    /// S6 (Example 4, Figure 4.8): the planar 3-DOF arm's zero-dynamics phase portrait
    /// and equilibria.
    ZeroDynamicsPortrait,
}

/// `[robot]`: a built-in model with parameter overrides (unset keys keep the defaults of
/// `pathfollow::system::params`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum RobotSpec {
    /// The CPM-like arm (§2.1.1, SPEC-NOTES §3): waist, shoulder, elbow, wrist; inputs in
    /// % duty cycle.
    Cpm {
        /// The output (2.4).
        output: CpmOutputName,
        /// Joint lower limits (rad), waist, shoulder, elbow, wrist.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        q_min: Option<[f64; 4]>,
        /// Joint upper limits (rad).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        q_max: Option<[f64; 4]>,
        /// Symmetric input limit (% duty cycle; default 50).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        input_limit: Option<f64>,
        /// Gravity (m/s²; default 9.81).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gravity: Option<f64>,
    },
    /// The planar n-link arm of Example 4 (output: the tip in R², P = 2; torque inputs).
    Planar {
        /// Number of links (1 to 8; default 3).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        links: Option<usize>,
        /// Link length (m; default 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        length: Option<f64>,
        /// Link mass (kg; default 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mass: Option<f64>,
        /// Link inertia about its centre of mass (kg·m²; default 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        inertia: Option<f64>,
        /// Gravity along −y (m/s²; default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gravity: Option<f64>,
        /// Viscous joint friction (N·m·s/rad; default 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        viscous_friction: Option<f64>,
        /// Symmetric torque limit (N·m; default 10).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        torque_limit: Option<f64>,
        /// Lower limit of every joint (rad).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        q_min: Option<f64>,
        /// Upper limit of every joint (rad).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        q_max: Option<f64>,
    },
    /// Example 3's two blocks (block 2 rides on block 1; output x₃, the position of
    /// block 2, P = 1; the path must be `kind = "axis"`).
    TwoBlocks {
        /// Masses m₁, m₂ (kg; default 1, 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mass: Option<[f64; 2]>,
        /// Frictions b₁, b₂ (N·s/m; default 1, 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        friction: Option<[f64; 2]>,
        /// Input gains (default 1, 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gain: Option<[f64; 2]>,
        /// Limits [x₁min, x₁max] of block 1, the redundant state (m); block 2 is free.
        x1_limits: [f64; 2],
        /// Input limits [u_min, u_max] (N), both forces.
        input_limits: [f64; 2],
    },
}

/// The CPM's outputs (2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CpmOutputName {
    /// P = 3: the tool point (§4.3.1 with E8).
    ToolPoint,
    /// P = 4: the wrist position and the angle with the ground q₂ + q₃ + q₄ (§3.2.1).
    WristPose,
}

/// `[plant]`: the simulated plant = the model with scaled parameters and effects it
/// lacks (SPEC-NOTES §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantSpec {
    /// The plant equals the model.
    Perfect,
    /// Given factors and effects.
    Explicit {
        /// Parameter factors.
        #[serde(default)]
        scaling: ScalingSpec,
        /// Effects the model lacks.
        #[serde(default)]
        effects: EffectsSpec,
    },
    /// One plant drawn uniformly from ranges (what a sweep samples, one seed per sample).
    Ranges {
        /// Factor ranges.
        #[serde(default)]
        scaling: ScalingRangesSpec,
        /// Effect ranges.
        #[serde(default)]
        effects: EffectRangesSpec,
        /// Seed of the draw (ChaCha8).
        #[serde(default)]
        seed: u64,
    },
}

/// Factors applied to every body (mass, inertia, com) or every transmission (motor
/// gain, motor inertia, damping); 1 keeps the model's value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScalingSpec {
    /// Factor on every link mass.
    #[serde(default = "one")]
    pub mass: f64,
    /// Factor on every rotational inertia about the centre of mass.
    #[serde(default = "one")]
    pub inertia: f64,
    /// Factor on every centre-of-mass vector.
    #[serde(default = "one")]
    pub com: f64,
    /// Factor on every motor constant K of (2.5).
    #[serde(default = "one")]
    pub motor_gain: f64,
    /// Factor on every motor inertia J_m of (2.5).
    #[serde(default = "one")]
    pub motor_inertia: f64,
    /// Factor on every motor damping B of (2.5) (or a torque joint's viscous friction).
    #[serde(default = "one")]
    pub damping: f64,
}

fn one() -> f64 {
    1.0
}

impl Default for ScalingSpec {
    fn default() -> Self {
        ScalingSpec {
            mass: 1.0,
            inertia: 1.0,
            com: 1.0,
            motor_gain: 1.0,
            motor_inertia: 1.0,
            damping: 1.0,
        }
    }
}

/// Effects the model lacks; empty lists mean none.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EffectsSpec {
    /// Viscous joint friction per joint (N·m·s/rad or N·s/m).
    #[serde(default)]
    pub viscous: Vec<f64>,
    /// Coulomb friction level per joint (N·m or N), smoothed over `coulomb_smoothing`.
    #[serde(default)]
    pub coulomb: Vec<f64>,
    /// Coulomb smoothing velocity (rad/s or m/s; default 0.05).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb_smoothing: Option<f64>,
    /// Deadband half-width per input (input units, e.g. % duty cycle).
    #[serde(default)]
    pub deadband: Vec<f64>,
    /// Actuator lag time constant per input (s); absent: no lag.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lag: Option<Vec<f64>>,
}

/// Ranges [lo, hi] of the factors (default [1, 1]: no variation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScalingRangesSpec {
    /// Mass factor range.
    #[serde(default = "unit_range")]
    pub mass: [f64; 2],
    /// Inertia factor range.
    #[serde(default = "unit_range")]
    pub inertia: [f64; 2],
    /// Centre-of-mass factor range.
    #[serde(default = "unit_range")]
    pub com: [f64; 2],
    /// Motor-constant factor range.
    #[serde(default = "unit_range")]
    pub motor_gain: [f64; 2],
    /// Motor-inertia factor range.
    #[serde(default = "unit_range")]
    pub motor_inertia: [f64; 2],
    /// Damping factor range.
    #[serde(default = "unit_range")]
    pub damping: [f64; 2],
}

fn unit_range() -> [f64; 2] {
    [1.0, 1.0]
}

impl Default for ScalingRangesSpec {
    fn default() -> Self {
        ScalingRangesSpec {
            mass: unit_range(),
            inertia: unit_range(),
            com: unit_range(),
            motor_gain: unit_range(),
            motor_inertia: unit_range(),
            damping: unit_range(),
        }
    }
}

/// Ranges [lo, hi] of the effects, drawn per joint or input (default [0, 0]: none).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EffectRangesSpec {
    /// Viscous friction range (N·m·s/rad or N·s/m).
    #[serde(default)]
    pub viscous: [f64; 2],
    /// Coulomb level range (N·m or N).
    #[serde(default)]
    pub coulomb: [f64; 2],
    /// Deadband range (input units).
    #[serde(default)]
    pub deadband: [f64; 2],
    /// Lag time-constant range (s); absent: no lag.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lag: Option<[f64; 2]>,
}

/// `[path]`: the keys of a path file (see `pathfollow::path::file`), or `file`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PathTable {
    /// A path file, relative to the scenario file; then no other key.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Curve kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<PathKind>,
    /// Spline: closed (periodic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closed: Option<bool>,
    /// Spline: odd degree (default the smallest odd ≥ P + 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub degree: Option<usize>,
    /// Open spline: end conditions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ends: Option<EndsKind>,
    /// Clamped spline: dσ/dλ at the start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_tangent: Option<Vec<f64>>,
    /// Clamped spline: dσ/dλ at the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_tangent: Option<Vec<f64>>,
    /// Frame on the curve.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<FrameKind>,
    /// Circle / ellipse centre (output units; coordinates past the third are ψ of (3.10)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<Vec<f64>>,
    /// Circle radius (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Circle axis Y_c1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis1: Option<Vec<f64>>,
    /// Circle axis Y_c2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis2: Option<Vec<f64>>,
    /// Ellipse: σ = c + u cos λ + w sin λ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u: Option<Vec<f64>>,
    /// Ellipse: see `u`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub w: Option<Vec<f64>>,
    /// Line start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<Vec<f64>>,
    /// Line end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<Vec<f64>>,
    /// Spline waypoints (each of dimension P).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<Vec<f64>>>,
}

/// Curve kinds: those of path files, plus the axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PathKind {
    /// Odd-degree spline through waypoints (§4.1).
    Spline,
    /// Circle (3.9)-(3.10).
    Circle,
    /// Ellipse.
    Ellipse,
    /// Straight segment.
    Line,
    /// The output line itself (P = 1, Example 3): no other key.
    Axis,
}

/// Open spline end conditions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EndsKind {
    /// Natural ends.
    Natural,
    /// Given end tangents.
    Clamped,
}

/// Frame choices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum FrameKind {
    /// Chosen and explained by the frame module.
    Auto,
    /// Frenet-Serret with orientation completion (E3).
    Frenet,
    /// Planar (Remark 4.1.2).
    Planar,
    /// Rotation-minimizing.
    RotationMinimizing,
}

/// `[controller]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Path following (Figure 4.1) or the trajectory-tracking baseline of §3.3.
    #[serde(default)]
    pub kind: ControllerKind,
    /// Transverse coordinates: the path's moving frame (Chapter 4) or Chapter 3's level
    /// set of a circle (3.11)-(3.12).
    #[serde(default)]
    pub tube: TubeKind,
    /// Clamp the commanded input to the input limits (path following).
    #[serde(default = "yes")]
    pub saturate: bool,
    /// The tangential law for v_η: (3.17) `speed_pi` or `position_pd` (path following).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangential: Option<TangentialLaw>,
    /// The transversal law for v_ξ: `pd` or (3.20) `robust`, P − 1 gains of each kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transversal: Option<TransversalLaw>,
    /// Redundancy resolution (4.17)-(4.19): weights (one per input), bias (joint limits,
    /// preferred ranges in rad), `constrained` (exact input bounds by a QP).
    #[serde(default)]
    pub redundancy: RedundancySettings,
    /// Trajectory tracking: joint PID gains (default: `PidSettings::cpm` at the start).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pid: Option<PidSettings>,
    /// Trajectory tracking: λ(0) of the reference on the path.
    #[serde(default)]
    pub lambda0: f64,
    /// Trajectory tracking: dλ/dt of the reference (1/s; η2_ref/r on a circle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lambda_rate: Option<f64>,
}

fn yes() -> bool {
    true
}

/// Which controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The path follower (transverse feedback linearization, Figure 4.1).
    #[default]
    PathFollowing,
    /// Independent-joint PID on inverse-kinematics references (§3.3; CPM P = 4, circle).
    TrajectoryPid,
}

/// Which transverse coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TubeKind {
    /// The moving frame of the path (Chapter 4).
    #[default]
    Frame,
    /// Chapter 3's level set of a circle (3.11)-(3.12); needs `path.kind = "circle"`, P ≥ 3.
    LevelSet,
}

/// `[simulation]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Simulated time (s).
    pub duration: f64,
    /// Control period T of the zero-order hold (s).
    pub period: f64,
    /// Plant integrator (default RK4 with 1 ms substeps).
    #[serde(default)]
    pub integrator: IntegratorSpec,
    /// Sensors (default exact).
    #[serde(default)]
    pub sensors: SensorsSpec,
    /// The initial state (at rest unless `qdot` is given).
    pub initial: InitialSpec,
}

/// The plant integrator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum IntegratorSpec {
    /// Classical RK4, each hold interval split into ⌈T / max_step⌉ substeps.
    Rk4 {
        /// Largest substep (s).
        max_step: f64,
    },
    /// Dormand-Prince 5(4) with error control.
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step (s; default none).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_step: Option<f64>,
    },
}

impl Default for IntegratorSpec {
    fn default() -> Self {
        IntegratorSpec::Rk4 { max_step: 1e-3 }
    }
}

/// The sensors.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensorsSpec {
    /// Exact readings, or the CPM's encoders (1.3e-5 rad waist, 4.2e-5 inch actuators,
    /// read through the inverse of (2.6)) with first-order-difference velocities.
    #[serde(default)]
    pub model: SensorModel,
    /// Standard deviation of Gaussian noise per joint reading (rad or m); empty: none.
    #[serde(default)]
    pub position_noise: Vec<f64>,
    /// Seed of the noise.
    #[serde(default)]
    pub seed: u64,
}

/// Sensor models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SensorModel {
    /// Exact positions and velocities.
    #[default]
    Exact,
    /// The CPM's measurement chain (§3.3, §4.3.3); CPM only.
    CpmEncoders,
}

/// The initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum InitialSpec {
    /// Given joint coordinates (rad or m).
    Joints {
        /// q(0).
        q: Vec<f64>,
        /// q̇(0) (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        qdot: Option<Vec<f64>>,
    },
    /// At rest where the output is σ(segment, λ) + offset, by closed-form inverse
    /// kinematics (CPM only; elbow up).
    NearPath {
        /// Segment of the path.
        #[serde(default)]
        segment: usize,
        /// λ on the segment.
        #[serde(default)]
        lambda: f64,
        /// Offset in output space (P entries; m, and rad for ψ).
        offset: Vec<f64>,
        /// Tool-point output (P = 3): the wrist joint q₄ for the IK (rad).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wrist: Option<f64>,
    },
    /// At rest displaced from a circle's σ(λ) by `radial` (outwards) and `normal`
    /// (along Y_c1 × Y_c2) metres (CPM only; elbow up; circle paths).
    CircleOffset {
        /// λ of the circle point.
        lambda: f64,
        /// Radial displacement (m; > 0 outwards).
        radial: f64,
        /// Displacement along Y_c1 × Y_c2 (m).
        normal: f64,
    },
}

/// `[outputs]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OutputsSpec {
    /// Start of the "after convergence" window of the §5 measures (s; default 0).
    #[serde(default)]
    pub settle_time: f64,
    /// η2_ref for the speed-error measure (m/s; default: the tangential law's speed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_reference: Option<f64>,
    /// Write timeseries.csv (every control step).
    #[serde(default = "yes")]
    pub timeseries: bool,
    /// Samples per segment of path.csv (0: no path.csv).
    #[serde(default = "twenty")]
    pub path_samples: usize,
}

fn twenty() -> usize {
    20
}

impl Default for OutputsSpec {
    fn default() -> Self {
        OutputsSpec {
            settle_time: 0.0,
            speed_reference: None,
            timeseries: true,
            path_samples: 20,
        }
    }
}

impl RobotSpec {
    /// The output dimension P.
    pub fn output_dim(&self) -> usize {
        match self {
            RobotSpec::Cpm { output, .. } => match output {
                CpmOutputName::ToolPoint => 3,
                CpmOutputName::WristPose => 4,
            },
            RobotSpec::Planar { .. } => 2,
            RobotSpec::TwoBlocks { .. } => 1,
        }
    }

    /// The model's name as written in files.
    pub fn model_name(&self) -> &'static str {
        match self {
            RobotSpec::Cpm { .. } => "cpm",
            RobotSpec::Planar { .. } => "planar",
            RobotSpec::TwoBlocks { .. } => "two_blocks",
        }
    }
}

/// The JSON Schema of scenario files (for editors and checks).
pub fn json_schema() -> serde_json::Value {
    let schema = schemars::schema_for!(ScenarioSpec);
    serde_json::to_value(&schema).unwrap_or(serde_json::Value::Null)
}
