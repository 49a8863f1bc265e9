//! `[robot]` and `[vehicle]`: the model the controller uses (Chapter 2) and the wheeled
//! base it may ride on (Chapter 5).

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::system::urdf::ShippedUrdf;
use crate::system::vehicle::VehicleClass;

use super::{minus_ten, three, yes};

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

/// `[vehicle]`: the wheeled base of a mobile manipulator (§2.2, Chapter 5). Unset keys
/// keep the defaults of `kind`. The state is x = (q, x_b, y_b, θ, σ | q̇, γ_b, 0) and the
/// input u = (u_arm, u_b, γ_s) (5.2)–(5.6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// The wheel-configuration class.
    pub kind: VehicleClass,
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

/// The CPM's outputs (2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CpmOutputName {
    /// P = 3: the tool point (§4.3.1 with E8).
    ToolPoint,
    /// P = 4: the wrist position and the angle with the ground q₂ + q₃ + q₄ (§3.2.1).
    WristPose,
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

