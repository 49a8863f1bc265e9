//! The scenario file format: a TOML document whose tables are the serde types below.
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
//! Any arm from URDF is `model = "urdf"` in [`RobotSpec`] (a shipped URDF, "panda" or
//! "ur5", or a file relative to the scenario file); a `[vehicle]` table ([`VehicleSpec`])
//! mounts the arm on a wheeled base (Chapter 5: the mobile manipulator of
//! `pathfollow::system::mobile`, with the dynamic extension (5.1)).

use std::collections::BTreeMap;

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
    /// A wheeled base the arm is mounted on (Chapter 5); absent: a fixed-base arm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<VehicleSpec>,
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
    /// Any arm from URDF (revolute, continuous, prismatic and fixed joints; fixed bodies
    /// merged): rigid-body dynamics (2.2) with per-joint motor models; output the tip
    /// point in the world frame (P = 3). Give exactly one of `urdf` and `file`.
    Urdf {
        /// A URDF shipped with the library (embedded: runs from anywhere).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        urdf: Option<ShippedUrdf>,
        /// A URDF file, relative to the scenario file (meshes are not needed).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        file: Option<String>,
        /// The link carrying the output point (default: the tip of the last movable body).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        tip_link: Option<String>,
        /// The output point in the tip link's frame (m; default 0, 0, 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        tip_offset: Option<[f64; 3]>,
        /// Joints locked at a value (rad or m), by URDF joint name: they become fixed.
        #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
        locked: BTreeMap<String, f64>,
        /// Motor models of some joints (the others: ideal torque sources bounded by the
        /// URDF's `effort`).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        drives: Vec<DriveSpec>,
        /// Gravity along −z of the root link (m/s²; default 9.81).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gravity: Option<f64>,
    },
}

/// URDFs shipped in the repository's `robots/` (with their licenses).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ShippedUrdf {
    /// Franka Emika Panda (`robots/panda.urdf`, Apache-2.0): 7 arm joints and 2 fingers.
    Panda,
    /// Universal Robots UR5 (`robots/ur5.urdf`, BSD): 6 joints.
    Ur5,
}

/// The motor model of some URDF joints (`pathfollow::system::MotorDrive`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DriveSpec {
    /// The ideal torque source: u is the joint torque (N·m) or force (N), bounded by the
    /// URDF's `effort`.
    Torque {
        /// The URDF joint names.
        joints: Vec<String>,
    },
    /// A geared DC motor driven by its armature voltage u (V), the CPM's (2.5) for any
    /// arm: A_ii = r K_t/R, back-EMF damping r² K_t K_b/R, armature r² J_m. Unbounded
    /// `input_limit`: the bound that gives the URDF's effort limit, effort/A_ii.
    DcVoltage {
        /// The URDF joint names.
        joints: Vec<String>,
        /// Gear ratio r = q̇_motor/q̇ (> 0).
        gear_ratio: f64,
        /// Rotor inertia J_m on the motor side (kg·m²; default 5e-5).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rotor_inertia: Option<f64>,
        /// Torque constant K_t (N·m/A; default 0.05).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        kt: Option<f64>,
        /// Back-EMF constant K_b (V·s/rad; default 0.05).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        kb: Option<f64>,
        /// Armature resistance R (Ω; default 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        resistance: Option<f64>,
        /// Mechanical viscous friction on the joint side (N·m·s/rad; default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        viscous: Option<f64>,
        /// Coulomb friction on the joint side (N·m; default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        coulomb: Option<f64>,
        /// Bound |u| ≤ input_limit (V; default: effort/A_ii of the URDF).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        input_limit: Option<f64>,
    },
}

impl DriveSpec {
    /// The joints the drive applies to.
    pub fn joints(&self) -> &[String] {
        match self {
            DriveSpec::Torque { joints } | DriveSpec::DcVoltage { joints, .. } => joints,
        }
    }
}

/// The wheel-configuration classes of §2.2.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum VehicleKindName {
    /// Differential drive / unicycle (2.16)–(2.18), δ_b = 2, δ_s = 0; defaults of a
    /// Clearpath Husky (track 0.55 m, wheel radius 0.165 m, 1 m/s, 2 rad/s, wheels 9 rad/s).
    Unicycle,
    /// Car-like (Example 1, (2.11)–(2.14)), δ_b = 1, δ_s = 1; defaults of Example 6
    /// (l = 1 m, track 0.6 m, wheel radius 0.15 m, ±60°, 1.5 rad/s, 1 m/s, wheels 10 rad/s).
    CarLike,
    /// Omnidirectional (mecanum), δ_b = 3; defaults half span 0.5 m, wheel radius 0.1 m,
    /// 1 m/s, 1 m/s, 2 rad/s, wheels 20 rad/s.
    Omnidirectional,
    /// Two steering wheels at ±l/2, δ_b = 1, δ_s = 2; defaults l = 1 m, wheel radius
    /// 0.15 m, ±60°, 1.5 rad/s, 1 m/s, wheels 10 rad/s.
    TwoSteering,
}

/// `[vehicle]`: the wheeled base of a mobile manipulator (§2.2, Chapter 5). Unset keys
/// keep the defaults of `kind`. The state is x = (q, x_b, y_b, θ, σ | q̇, γ_b, 0) and the
/// input u = (u_arm, u_b, γ_s) (5.2)–(5.6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// The wheel-configuration class.
    pub kind: VehicleKindName,
    /// Unicycle, car-like: distance between the driven wheels (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track: Option<f64>,
    /// Wheel radius (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_radius: Option<f64>,
    /// Car-like: length l between the axles; two-steering: between the steered wheels (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Omnidirectional: half the wheelbase plus half the track (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_span: Option<f64>,
    /// Bounds |γ_b,i| of the body velocities (δ_b entries; m/s or rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<Vec<f64>>,
    /// Largest wheel angular speed (rad/s) of the real base.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_speed: Option<f64>,
    /// Steering angle lower limits (δ_s entries; rad, inside (−π/2, π/2)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steer_min: Option<Vec<f64>>,
    /// Steering angle upper limits (δ_s entries; rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steer_max: Option<Vec<f64>>,
    /// Steering-rate bounds |γ_s,i| (δ_s entries; rad/s): inputs of (5.3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steer_rate: Option<Vec<f64>>,
    /// ρ of the dynamic extension γ̇_b = ργ_b + u_b (5.1) (1/s; default −10). ρ ≥ 0 runs
    /// with a warning: the internal dynamics (base heading) may grow without bound.
    #[serde(default = "minus_ten")]
    pub rho: f64,
    /// Output dimension p of (2.15)/(5.5): 2 (the plane) or 3 (default).
    #[serde(default = "three")]
    pub p: usize,
    /// Position p_m of the arm's base frame on the body (m; default 0, 0: the base's
    /// reference point, the middle of the driven axle).
    #[serde(default)]
    pub mount_offset: [f64; 2],
    /// Yaw φ of the arm's base frame on the body (rad; default 0).
    #[serde(default)]
    pub mount_yaw: f64,
    /// Symmetric bounds on u_b (δ_b entries; m/s² or rad/s²; default 20 each).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_input_limit: Option<Vec<f64>>,
    /// The plant's steering stops at its limits (σ̇ = 0 against a stop; default true).
    #[serde(default = "yes")]
    pub steering_stops: bool,
}

fn minus_ten() -> f64 {
    -10.0
}

fn three() -> usize {
    3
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
        /// The real base of a mobile manipulator (lag, wheel-speed limits).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        base: Option<BaseEffectsSpec>,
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
        /// The real base of a mobile manipulator (lag, wheel-speed limits; not drawn).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        base: Option<BaseEffectsSpec>,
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
    /// Alternating inertial error e: body i's mass and rotational inertia times 1 + e
    /// for even i and 1 − e for odd i (0.2: the ±20 % of the URDF-arm scenarios); then
    /// `mass` and `inertia` must stay 1. Absent: every body the same factor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alternating_error: Option<f64>,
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
            alternating_error: None,
        }
    }
}

/// `[plant.base]`: what a real wheeled base adds to the kinematic model (2.8)–(2.9),
/// (5.1) (`pathfollow::system::mobile::BaseEffects`); mobile manipulators only.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BaseEffectsSpec {
    /// Time constants τ (s) of the base's own velocity loop, one per γ_b component;
    /// absent: the base follows its command instantly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lag: Option<Vec<f64>>,
    /// Scale the base velocity down to the wheel-speed and body-velocity limits.
    #[serde(default)]
    pub wheel_limits: bool,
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
    /// A mobile manipulator has N + 3 + δ_s readings: the arm joints, the base pose
    /// (x_b, y_b, θ: odometry) and the steering angles.
    #[serde(default)]
    pub position_noise: Vec<f64>,
    /// Where velocities come from (default: exact for `exact`, first-order differences
    /// for `cpm_encoders`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<VelocityName>,
    /// Standard deviation of Gaussian noise per exact velocity reading (rad/s or m/s; a
    /// mobile manipulator: q̇, γ_b and padding, N + 3 + δ_s entries); empty: none. Needs
    /// exact velocities.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub velocity_noise: Vec<f64>,
    /// Seed of the noise.
    #[serde(default)]
    pub seed: u64,
}

/// Velocity sources of the sensors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum VelocityName {
    /// The true velocities (plus `velocity_noise`).
    Exact,
    /// (q_k − q_{k−1})/T from the measured positions, as the CPM does.
    Difference,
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
    /// At rest where the output is σ(segment, λ) + offset: the CPM by closed-form
    /// inverse kinematics (elbow up, `wrist` given), a URDF arm by Newton steps of
    /// minimum norm from `guess` (fixed-base arms).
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
        /// URDF arm: the IK's first guess (rad or m; default the mid-range configuration).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<Vec<f64>>,
    },
    /// Mobile manipulator, at rest near the path (S7's start): the tool
    /// `normal_offset` off σ(segment, λ) along the path's horizontal normal, the base
    /// facing along the path tangent turned by `heading`, the arm's tool at horizontal distance `reach` in
    /// direction `azimuth` of the arm's base frame at the path's height (CPM: closed-form
    /// IK with `wrist`; URDF arm: Newton IK from `guess`); the base placed to match.
    BaseNearPath {
        /// Segment of the path.
        #[serde(default)]
        segment: usize,
        /// λ on the segment.
        #[serde(default)]
        lambda: f64,
        /// Tool offset from the path, left of the tangent in the horizontal plane (m).
        #[serde(default)]
        normal_offset: f64,
        /// Direction of the tool in the arm's base frame (rad; for the CPM the waist).
        azimuth: f64,
        /// Horizontal distance of the tool from the arm's base (m).
        reach: f64,
        /// The base's heading relative to the path tangent (rad; default 0: facing along
        /// the path; π: facing against it, to back along the path).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        heading: Option<f64>,
        /// CPM: the wrist joint q₄ for the IK (rad).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wrist: Option<f64>,
        /// URDF arm: the IK's first guess (default the mid-range configuration).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<Vec<f64>>,
        /// Initial base velocity γ_b(0) (δ_b entries; default 0): a kick of the internal
        /// dynamics.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gamma: Option<Vec<f64>>,
    },
    /// Mobile manipulator, explicit: arm joints, base pose, steering and velocities.
    Mobile {
        /// Arm joints q(0) (rad or m).
        q: Vec<f64>,
        /// Base pose (x_b, y_b, θ) (m, m, rad).
        base: [f64; 3],
        /// Steering angles σ(0) (δ_s entries; rad; default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        steering: Option<Vec<f64>>,
        /// q̇(0) (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        qdot: Option<Vec<f64>>,
        /// γ_b(0) (δ_b entries; default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gamma: Option<Vec<f64>>,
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
            RobotSpec::Urdf { .. } => 3,
        }
    }

    /// The model's name as written in files.
    pub fn model_name(&self) -> &'static str {
        match self {
            RobotSpec::Cpm { .. } => "cpm",
            RobotSpec::Planar { .. } => "planar",
            RobotSpec::TwoBlocks { .. } => "two_blocks",
            RobotSpec::Urdf { .. } => "urdf",
        }
    }
}

/// The JSON Schema of scenario files (for editors and checks).
pub fn json_schema() -> serde_json::Value {
    let schema = schemars::schema_for!(ScenarioSpec);
    serde_json::to_value(&schema).unwrap_or(serde_json::Value::Null)
}
