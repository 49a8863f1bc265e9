//! `[robot]` and `[vehicle]`: the model the controller uses (Chapter 2) and the wheeled
//! base it may ride on (Chapter 5) — the schema, and its building into a [`Robot`]: a
//! built-in model with the file's overrides, an arm from URDF, either mounted on a base.

use super::checks::{finite_all, radians_hint};
use crate::source::{Issue, issue, suggestion};
use crate::system::mobile::MobileLayout;
use crate::system::params::{BlocksParams, CpmParams, PlanarParams};
use crate::system::urdf::ShippedUrdf;
use crate::system::urdf::{UrdfArm, UrdfError, UrdfOptions, load_urdf_str};
use crate::system::{ArmModel, Perturbable, Transmission};
use crate::system::{CpmArm, CpmOutput, DcMotor, Limits, MechanicalModel, MotorDrive, TwoBlocks, planar_arm};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

use super::vehicle::{VehicleSpec, mount};
use crate::system::mobile::MobileManipulator;
use std::path::{Path, PathBuf};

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

/// `p.f = *f` for each named `Option` field `f` of the spec that is set: the file's
/// overrides of a built-in model's defaults.
macro_rules! override_set {
    ($p:ident: $($f:ident),* $(,)?) => { $( if let Some(v) = $f { $p.$f = *v; } )* };
}

/// The robot model the controller uses (and the plant departs from).
// Built once per scenario and moved rarely: the variants' sizes cost nothing here.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Robot {
    /// The CPM-like arm (§2.1.1).
    Cpm(CpmArm),
    /// A rigid-body arm built in code from the file's parameters: the planar arm of
    /// Example 4 (and any model that is an [`ArmModel`]), torque inputs.
    Arm(ArmModel),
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
            Robot::Arm(a) => a.output_dim(),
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
            Robot::Arm(a) => a.limits(),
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
            Robot::Arm(a) => Some(a),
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
            Robot::Arm(_) | Robot::TwoBlocks { .. } => Vec::new(),
        }
    }

    /// Whether every input of a URDF arm is an ideal joint torque (no motor model).
    pub fn torque_driven(&self) -> bool {
        match self {
            Robot::Urdf(a) => a.model.transmissions().iter().all(Transmission::is_ideal_torque),
            _ => false,
        }
    }

    /// The unit of the arm's inputs.
    pub fn input_unit(&self) -> &'static str {
        match self {
            Robot::Cpm(_) | Robot::MobileCpm(_) => "% duty",
            Robot::Arm(_) => "N·m",
            Robot::TwoBlocks { .. } => "N",
            Robot::Urdf(_) | Robot::MobileUrdf { .. } => {
                let arm = self.arm_model().map_or(&[][..], |a| a.transmissions());
                if !arm.iter().all(Transmission::is_ideal_torque) {
                    "V or N·m"
                } else {
                    "N·m"
                }
            }
        }
    }

    /// The nominal arm the plant departs from: (bodies, transmissions, joints, inputs);
    /// for a mobile manipulator the arm's (the base's departure is [`crate::system::mobile::BaseEffects`]).
    pub fn plant_dims(&self) -> (usize, usize, usize, usize) {
        fn dims<M: Perturbable>(m: &M) -> (usize, usize, usize, usize) {
            (m.body_count(), m.transmission_count(), m.dof(), m.input_dim())
        }
        match self {
            Robot::Cpm(a) => dims(a),
            Robot::MobileCpm(m) => dims(m.arm()),
            Robot::Arm(a) => dims(a),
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

/// The robot of `[robot]`, mounted on the `[vehicle]` if there is one; with the
/// warnings of the URDF loader and of the mount.
pub(super) fn build(
    robot: Option<&RobotSpec>,
    vehicle: Option<&VehicleSpec>,
    base: Option<&Path>,
) -> Result<(Robot, Vec<String>), Issue> {
    let Some(robot) = robot else {
        return Err(issue(
            "robot",
            "missing: a simulation needs a [robot] table (or give [analysis])",
        ));
    };
    let arm = arm(robot, base)?;
    // What the URDF loader took on trust (limits of 0 read as unbounded).
    let urdf: Vec<String> = match &arm {
        Robot::Urdf(a) => a.warnings.clone(),
        _ => Vec::new(),
    };
    let Some(v) = vehicle else {
        return Ok((arm, urdf));
    };
    let warnings = |w: &[crate::system::mobile::MobileWarning]| {
        urdf.iter()
            .cloned()
            .chain(w.iter().map(|w| w.to_string()))
            .collect()
    };
    match arm {
        Robot::Cpm(a) if a.output_dim() == 3 => {
            let sys = mount(a, v)?;
            let w = warnings(sys.warnings());
            Ok((Robot::MobileCpm(Box::new(sys)), w))
        }
        Robot::Cpm(_) => Err(issue(
            "vehicle",
            "mounts the CPM with output = \"tool_point\" (P = 3) or a URDF arm",
        )),
        Robot::Urdf(a) => {
            let sys = mount(a.model.clone(), v)?;
            let w = warnings(sys.warnings());
            Ok((
                Robot::MobileUrdf {
                    arm: Box::new(a),
                    system: Box::new(sys),
                },
                w,
            ))
        }
        _ => Err(issue(
            "vehicle",
            format!(
                "mounts the CPM (tool_point) or a URDF arm, not `{}`",
                robot.model_name()
            ),
        )),
    }
}

fn arm(robot: &RobotSpec, base: Option<&Path>) -> Result<Robot, Issue> {
    match robot {
        RobotSpec::Cpm {
            output,
            q_min,
            q_max,
            input_limit,
            gravity,
        } => {
            let mut params = CpmParams::default();
            override_set!(params: q_min, q_max, input_limit, gravity);
            finite_all("robot.q_min", &params.q_min)?;
            finite_all("robot.q_max", &params.q_max)?;
            for i in 0..4 {
                let (lo, hi) = (params.q_min[i], params.q_max[i]);
                if lo >= hi {
                    return Err(issue(
                        format!("robot.q_max[{i}]"),
                        format!("joint {i}: q_max = {hi} must exceed q_min = {lo} (rad)"),
                    ));
                }
                if hi - lo > std::f64::consts::TAU {
                    return Err(issue(
                        format!("robot.q_max[{i}]"),
                        format!(
                            "joint {i}: range [{lo}, {hi}] is wider than a full turn{}",
                            radians_hint(&[lo, hi])
                        ),
                    ));
                }
            }
            let limit = params.input_limit;
            if !(limit.is_finite() && limit > 0.0 && limit <= 100.0) {
                return Err(issue(
                    "robot.input_limit",
                    format!("must be in (0, 100] % duty cycle, got {limit}"),
                ));
            }
            if !(params.gravity.is_finite() && params.gravity >= 0.0) {
                return Err(issue(
                    "robot.gravity",
                    format!("must be ≥ 0 m/s², got {}", params.gravity),
                ));
            }
            let output = match output {
                CpmOutputName::ToolPoint => CpmOutput::ToolPoint,
                CpmOutputName::WristPose => CpmOutput::WristPose,
            };
            let arm = CpmArm::new(params, output).map_err(|e| issue("robot", e.to_string()))?;
            Ok(Robot::Cpm(arm))
        }
        RobotSpec::Planar {
            links,
            length,
            mass,
            inertia,
            gravity,
            viscous_friction,
            torque_limit,
            q_min,
            q_max,
        } => {
            let mut p = PlanarParams::default();
            override_set!(
                p: links,
                length,
                mass,
                inertia,
                gravity,
                viscous_friction,
                torque_limit,
                q_min,
                q_max
            );
            if !(1..=8).contains(&p.links) {
                return Err(issue("robot.links", format!("must be 1 to 8, got {}", p.links)));
            }
            if p.q_min.partial_cmp(&p.q_max) != Some(std::cmp::Ordering::Less) {
                return Err(issue(
                    "robot.q_max",
                    format!("must exceed q_min: [{}, {}] rad", p.q_min, p.q_max),
                ));
            }
            let arm = planar_arm(&p).map_err(|e| issue("robot", e.to_string()))?;
            Ok(Robot::Arm(arm))
        }
        RobotSpec::TwoBlocks {
            mass,
            friction,
            gain,
            x1_limits,
            input_limits,
        } => {
            finite_all("robot.x1_limits", x1_limits)?;
            finite_all("robot.input_limits", input_limits)?;
            if x1_limits[0] >= x1_limits[1] {
                return Err(issue(
                    "robot.x1_limits",
                    format!("needs min < max, got {x1_limits:?} m"),
                ));
            }
            if !(input_limits[0] < 0.0 && input_limits[1] > 0.0) {
                return Err(issue(
                    "robot.input_limits",
                    format!("needs u_min < 0 < u_max, got {input_limits:?} N"),
                ));
            }
            let mut p = BlocksParams::default();
            override_set!(p: mass, friction, gain);
            p.q_min = x1_limits[0];
            p.q_max = x1_limits[1];
            // The plant's own bound; the controller clamps to `input_limits` first.
            p.force_limit = input_limits[0].abs().max(input_limits[1].abs());
            let model = TwoBlocks::new(p).map_err(|e| issue("robot", e.to_string()))?;
            // Example 3 limits x₁ (the redundant state) alone: x₃ is free.
            let limits = Limits::new(
                vec![x1_limits[0], f64::NEG_INFINITY],
                vec![x1_limits[1], f64::INFINITY],
                vec![input_limits[0]; 2],
                vec![input_limits[1]; 2],
            )
            .map_err(|e| issue("robot", e.to_string()))?;
            Ok(Robot::TwoBlocks { model, limits })
        }
        RobotSpec::Urdf { .. } => {
            let arm = load_urdf(robot, base)?;
            if arm.model.output_dim() != 3 {
                return Err(issue(
                    "robot",
                    format!(
                        "the URDF arm's output has {} coordinates, not 3",
                        arm.model.output_dim()
                    ),
                ));
            }
            Ok(Robot::Urdf(arm))
        }
    }
}

/// The URDF text of a `model = "urdf"` robot and the key it came from.
fn urdf_source(robot: &RobotSpec, base: Option<&Path>) -> Result<(String, &'static str), Issue> {
    let RobotSpec::Urdf { urdf, file, .. } = robot else {
        return Err(issue("robot.model", "not a URDF robot"));
    };
    match (urdf, file) {
        (Some(_), Some(_)) => Err(issue(
            "robot.file",
            "give either `urdf` (a shipped URDF) or `file`, not both",
        )),
        (None, None) => Err(issue(
            "robot.urdf",
            "missing: give `urdf = \"panda\"` or `\"ur5\"` (shipped) or `file = \"my_arm.urdf\"`",
        )),
        (Some(w), None) => Ok((w.text().to_string(), "robot.urdf")),
        (None, Some(f)) => {
            let resolved: PathBuf = base.map_or_else(|| PathBuf::from(f), |b| b.join(f));
            if !resolved.is_file() {
                let problem = if resolved.exists() {
                    "is not a file"
                } else {
                    "not found"
                };
                return Err(issue(
                    "robot.file",
                    format!(
                        "URDF file {} {problem} (relative to the scenario file)",
                        resolved.display()
                    ),
                ));
            }
            let text = std::fs::read_to_string(&resolved)
                .map_err(|e| issue("robot.file", format!("cannot read {}: {e}", resolved.display())))?;
            Ok((text, "robot.file"))
        }
    }
}

/// The drive of a [`DriveSpec`], checked; a `dc_voltage` drive's unset constants are
/// those of [`DcMotor::REPRESENTATIVE`].
fn drive(i: usize, d: &DriveSpec) -> Result<MotorDrive, Issue> {
    let key = |k: &str| format!("robot.drives[{i}].{k}");
    if d.joints().is_empty() {
        return Err(issue(key("joints"), "names no joint"));
    }
    let DriveSpec::DcVoltage {
        gear_ratio,
        rotor_inertia,
        kt,
        kb,
        resistance,
        viscous,
        coulomb,
        input_limit,
        ..
    } = d
    else {
        return Ok(MotorDrive::torque());
    };
    for (k, v) in [
        ("gear_ratio", Some(*gear_ratio)),
        ("kt", *kt),
        ("resistance", *resistance),
        ("input_limit", input_limit.filter(|v| !v.is_infinite())),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            return Err(issue(key(k), format!("must be finite and > 0, got {v}")));
        }
    }
    for (k, v) in [
        ("rotor_inertia", *rotor_inertia),
        ("kb", *kb),
        ("viscous", *viscous),
        ("coulomb", *coulomb),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v >= 0.0)
        {
            return Err(issue(key(k), format!("must be finite and ≥ 0, got {v}")));
        }
    }
    let r = DcMotor::REPRESENTATIVE;
    let motor = DcMotor {
        rotor_inertia: rotor_inertia.unwrap_or(r.rotor_inertia),
        kt: kt.unwrap_or(r.kt),
        kb: kb.unwrap_or(r.kb),
        resistance: resistance.unwrap_or(r.resistance),
    };
    Ok(motor.drive(
        *gear_ratio,
        viscous.unwrap_or(0.0),
        coulomb.unwrap_or(0.0),
        input_limit.unwrap_or(f64::INFINITY),
    ))
}

/// The [`UrdfOptions`] of a `model = "urdf"` robot.
fn urdf_options(robot: &RobotSpec) -> Result<UrdfOptions, Issue> {
    let RobotSpec::Urdf {
        tip_link,
        tip_offset,
        locked,
        drives,
        gravity,
        ..
    } = robot
    else {
        return Err(issue("robot.model", "not a URDF robot"));
    };
    let mut o = UrdfOptions {
        output_link: tip_link.clone(),
        ..UrdfOptions::default()
    };
    if let Some(t) = tip_offset {
        if let Some(i) = t.iter().position(|v| !v.is_finite()) {
            return Err(issue(format!("robot.tip_offset[{i}]"), "must be finite"));
        }
        o.offset = nalgebra::Vector3::new(t[0], t[1], t[2]);
    }
    if let Some(g) = gravity {
        if !(g.is_finite() && *g >= 0.0) {
            return Err(issue("robot.gravity", format!("must be ≥ 0 m/s², got {g}")));
        }
        o.gravity = nalgebra::Vector3::new(0.0, 0.0, -g);
    }
    for (name, v) in locked {
        if !v.is_finite() {
            return Err(issue(format!("robot.locked.{name}"), "must be finite (rad or m)"));
        }
        o.locked.push((name.clone(), *v));
    }
    let mut seen: Vec<&str> = Vec::new();
    for (i, d) in drives.iter().enumerate() {
        let motor = drive(i, d)?;
        for (j, name) in d.joints().iter().enumerate() {
            if seen.contains(&name.as_str()) {
                return Err(issue(
                    format!("robot.drives[{i}].joints[{j}]"),
                    format!("joint `{name}` has two drives"),
                ));
            }
            if locked.contains_key(name) {
                return Err(issue(
                    format!("robot.drives[{i}].joints[{j}]"),
                    format!("joint `{name}` is locked; a locked joint takes no drive"),
                ));
            }
            seen.push(name);
            o.drives.push((name.clone(), motor));
        }
    }
    Ok(o)
}

/// Loads the URDF arm of `robot` (paths relative to `base`), mapping [`UrdfError`]s to
/// the key at fault with the URDF's element named, and suggesting the nearest link or
/// joint name for an unknown one.
fn load_urdf(robot: &RobotSpec, base: Option<&Path>) -> Result<UrdfArm, Issue> {
    let (text, source_key) = urdf_source(robot, base)?;
    let options = urdf_options(robot)?;
    load_urdf_str(&text, &options).map_err(|e| {
        let parsed = urdf_rs::read_from_string(&text).ok();
        let names = |links: bool| -> Vec<String> {
            parsed.as_ref().map_or_else(Vec::new, |r| {
                if links {
                    r.links.iter().map(|l| l.name.clone()).collect()
                } else {
                    r.joints.iter().map(|j| j.name.clone()).collect()
                }
            })
        };
        let suggest = |word: &str, links: bool| {
            let all = names(links);
            let refs: Vec<&str> = all.iter().map(String::as_str).collect();
            suggestion(word, &refs)
        };
        match &e {
            UrdfError::OutputLink { link, .. } => {
                issue("robot.tip_link", format!("{e}{}", suggest(link, true)))
            }
            UrdfError::LockedOutside { joint, .. } => issue(format!("robot.locked.{joint}"), e.to_string()),
            UrdfError::BadJointOption {
                what: "locked", name, ..
            } => issue(
                format!("robot.locked.{name}"),
                format!("{e} in the URDF{}", suggest(name, false)),
            ),
            UrdfError::BadJointOption { name, .. } => {
                let at = match robot {
                    RobotSpec::Urdf { drives, .. } => drives
                        .iter()
                        .enumerate()
                        .find_map(|(i, d)| {
                            d.joints()
                                .iter()
                                .position(|j| j == name)
                                .map(|j| format!("robot.drives[{i}].joints[{j}]"))
                        })
                        .unwrap_or_else(|| "robot.drives".into()),
                    _ => "robot.drives".into(),
                };
                issue(at, format!("{e} in the URDF{}", suggest(name, false)))
            }
            _ => issue(source_key, e.to_string()),
        }
    })
}
