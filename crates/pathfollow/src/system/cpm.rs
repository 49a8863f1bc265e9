//! The CPM-like arm of §2.1.1: waist through a worm gear, shoulder, elbow and wrist
//! driven by DC linear actuators through (2.6), motor model (2.5) collected as in
//! SPEC-NOTES E7 into M(q)q̈ + C(q,q̇)q̇ + G(q) = A(q)u (2.7). Parameters in
//! [`super::params::CpmParams`].

use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};

use super::arm::{ArmModel, ArmWorkspace, OutputComponent};
use super::params::CpmParams;
use super::rigid::spatial::Mat3;
use super::rigid::{Body, BodyInertial, Joint, RigidChain};
use super::uncertainty::{Perturbable, Scaling};
use super::{
    ActuatorGeometry, DynamicsTerms, KinematicsTerms, Limits, MechanicalModel, SystemError, Transmission,
};

/// Which output (2.4) the arm reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum CpmOutput {
    /// P = 4 (§3.2.1): the wrist position from a₂, a₃, d₁ and the angle with the ground
    /// q₂ + q₃ + q₄.
    WristPose,
    /// P = 3 (§4.3.1 with E8): the tool point, including a₄ in all three coordinates.
    ToolPoint,
}

impl CpmOutput {
    /// The output dimension P.
    pub fn dim(&self) -> usize {
        match self {
            CpmOutput::WristPose => 4,
            CpmOutput::ToolPoint => 3,
        }
    }
}

/// The CPM-like arm: its parameters, its output choice, and the [`ArmModel`] built from
/// them (which it delegates [`MechanicalModel`] to).
#[derive(Debug, Clone, PartialEq)]
pub struct CpmArm {
    params: CpmParams,
    output: CpmOutput,
    model: ArmModel,
}

fn check_link(name: &str, v: f64) -> Result<(), SystemError> {
    SystemError::check_positive(name, v)
}

fn chain(p: &CpmParams) -> Result<RigidChain, SystemError> {
    check_link("d1", p.d1)?;
    check_link("a2", p.a2)?;
    check_link("a3", p.a3)?;
    SystemError::check_nonnegative("a4", p.a4)?;
    SystemError::check_nonnegative("gravity", p.gravity)?;
    let names = ["turret", "upper_arm", "forearm", "hand"];
    // Joint placements in the parent body frame: waist at the base origin, shoulder d₁
    // above it, elbow and wrist at the ends of links 2 and 3.
    let origins = [
        Vector3::zeros(),
        Vector3::new(0.0, 0.0, p.d1),
        Vector3::new(p.a2, 0.0, 0.0),
        Vector3::new(p.a3, 0.0, 0.0),
    ];
    // Rotation about −y raises +x towards +z: positive q₂, q₃, q₄ lift the next link.
    let axes = [Vector3::z(), -Vector3::y(), -Vector3::y(), -Vector3::y()];
    let bodies = (0..4)
        .map(|i| {
            let l = &p.links[i];
            Body {
                name: names[i].to_string(),
                parent: if i == 0 { None } else { Some(i - 1) },
                origin: origins[i],
                rotation: Mat3::identity(),
                joint: Joint::revolute(axes[i]),
                inertial: BodyInertial::new(l.mass, Vector3::from(l.com), Vector3::from(l.inertia)),
            }
        })
        .collect();
    RigidChain::new(bodies, Vector3::new(0.0, 0.0, -p.gravity))
}

fn outputs(p: &CpmParams, output: CpmOutput) -> Vec<OutputComponent> {
    match output {
        CpmOutput::WristPose => vec![
            OutputComponent::Position {
                body: 3,
                offset: Vector3::zeros(),
                axes: vec![0, 1, 2],
            },
            OutputComponent::JointCombination {
                weights: vec![0.0, 1.0, 1.0, 1.0],
                offset: 0.0,
            },
        ],
        CpmOutput::ToolPoint => vec![OutputComponent::Position {
            body: 3,
            offset: Vector3::new(p.a4, 0.0, 0.0),
            axes: vec![0, 1, 2],
        }],
    }
}

impl CpmArm {
    /// Builds the arm; every parameter is validated and a bad one is named in the error.
    pub fn new(params: CpmParams, output: CpmOutput) -> Result<Self, SystemError> {
        let chain = chain(&params)?;
        let w = &params.waist;
        let mut transmissions = vec![Transmission::Direct {
            gain: w.gain,
            rotor_inertia: w.reflected_inertia,
            damping: w.damping,
        }];
        for (i, a) in params.actuators.iter().enumerate() {
            a.geometry.validate(&format!("actuators[{i}].geometry"))?;
            transmissions.push(Transmission::LinearActuator {
                geometry: a.geometry,
                reflected_inertia: a.reflected_inertia,
                damping: a.damping,
                gain: a.gain,
            });
        }
        SystemError::check_positive("input_limit", params.input_limit)?;
        let limits = Limits::symmetric_inputs(
            params.q_min.to_vec(),
            params.q_max.to_vec(),
            4,
            params.input_limit,
        )?;
        let model = ArmModel::new("cpm-like", chain, transmissions, outputs(&params, output), limits)?;
        Ok(CpmArm {
            params,
            output,
            model,
        })
    }

    /// The representative arm of [`CpmParams::default`].
    pub fn representative(output: CpmOutput) -> Self {
        // The defaults are checked by the test suite; failing here is a bug of this crate.
        CpmArm::new(CpmParams::default(), output).expect("representative CPM parameters are valid")
    }

    /// The parameters.
    pub fn params(&self) -> &CpmParams {
        &self.params
    }

    /// The output choice.
    pub fn output_choice(&self) -> CpmOutput {
        self.output
    }

    /// The underlying arm model.
    pub fn model(&self) -> &ArmModel {
        &self.model
    }

    /// The same arm with the other output.
    pub fn with_output(&self, output: CpmOutput) -> Result<Self, SystemError> {
        Ok(CpmArm {
            params: self.params.clone(),
            output,
            model: self.model.with_outputs(outputs(&self.params, output))?,
        })
    }

    /// The same arm with other joint limits (e.g. S3's wrist ranges).
    pub fn with_joint_limits(&self, q_min: [f64; 4], q_max: [f64; 4]) -> Result<Self, SystemError> {
        let mut limits = self.model.limits().clone();
        limits.q_min = q_min.to_vec();
        limits.q_max = q_max.to_vec();
        let mut params = self.params.clone();
        params.q_min = q_min;
        params.q_max = q_max;
        Ok(CpmArm {
            params,
            output: self.output,
            model: self.model.with_limits(limits)?,
        })
    }

    /// The actuator geometry (2.6) of joint `joint` (1, 2, 3 for shoulder, elbow, wrist).
    pub fn actuator_geometry(&self, joint: usize) -> Option<&ActuatorGeometry> {
        self.model
            .transmissions()
            .get(joint)
            .and_then(Transmission::geometry)
    }

    /// Closed-form inverse kinematics of the wrist position (§3.2.1 kinematics),
    /// elbow up (q₃ < 0) if `elbow_up`: returns (q₁, q₂, q₃) or `None` out of reach.
    /// The arm is taken to face the point (q₁ = atan2(y₂, y₁)).
    pub fn wrist_ik(&self, wrist: &[f64; 3], elbow_up: bool) -> Option<[f64; 3]> {
        let p = &self.params;
        let q1 = wrist[1].atan2(wrist[0]);
        let r = wrist[0].hypot(wrist[1]);
        let z = wrist[2] - p.d1;
        let (q2, q3) = two_link_ik(p.a2, p.a3, r, z, elbow_up)?;
        Some([q1, q2, q3])
    }

    /// Closed-form inverse kinematics of the P = 4 output (wrist position, angle with
    /// the ground ψ).
    pub fn pose_ik(&self, wrist: &[f64; 3], psi: f64, elbow_up: bool) -> Option<[f64; 4]> {
        let [q1, q2, q3] = self.wrist_ik(wrist, elbow_up)?;
        Some([q1, q2, q3, psi - q2 - q3])
    }

    /// Closed-form inverse kinematics of the tool point (P = 3) with the redundant
    /// angle with the ground ψ = q₂ + q₃ + q₄ fixed.
    pub fn tool_ik_ground_angle(&self, tool: &[f64; 3], psi: f64, elbow_up: bool) -> Option<[f64; 4]> {
        let a4 = self.params.a4;
        let phi = tool[1].atan2(tool[0]);
        let wrist = [
            tool[0] - a4 * psi.cos() * phi.cos(),
            tool[1] - a4 * psi.cos() * phi.sin(),
            tool[2] - a4 * psi.sin(),
        ];
        self.pose_ik(&wrist, psi, elbow_up)
    }

    /// Closed-form inverse kinematics of the tool point (P = 3) with the wrist joint q₄
    /// fixed: links 3 and 4 form one rigid link of length |a₃ + a₄e^{iq₄}|.
    pub fn tool_ik_wrist_joint(&self, tool: &[f64; 3], q4: f64, elbow_up: bool) -> Option<[f64; 4]> {
        let p = &self.params;
        let bx = p.a3 + p.a4 * q4.cos();
        let by = p.a4 * q4.sin();
        let len = bx.hypot(by);
        let offset = by.atan2(bx);
        let q1 = tool[1].atan2(tool[0]);
        let r = tool[0].hypot(tool[1]);
        let (q2, q3p) = two_link_ik(p.a2, len, r, tool[2] - p.d1, elbow_up)?;
        Some([q1, q2, q3p - offset, q4])
    }
}

/// Planar two-link inverse kinematics: angles (θ₁ from the horizontal, θ₂ relative) of
/// links l₁, l₂ reaching (r, z); elbow up means θ₂ < 0.
pub fn two_link_ik(l1: f64, l2: f64, r: f64, z: f64, elbow_up: bool) -> Option<(f64, f64)> {
    let c = (r * r + z * z - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    if !(-1.0..=1.0).contains(&c) {
        return None;
    }
    let t2 = if elbow_up { -c.acos() } else { c.acos() };
    let t1 = z.atan2(r) - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos());
    Some((t1, t2))
}

impl MechanicalModel for CpmArm {
    type Workspace = ArmWorkspace;

    fn dof(&self) -> usize {
        self.model.dof()
    }
    fn input_dim(&self) -> usize {
        self.model.input_dim()
    }
    fn output_dim(&self) -> usize {
        self.model.output_dim()
    }
    fn workspace(&self) -> ArmWorkspace {
        self.model.workspace()
    }
    fn limits(&self) -> &Limits {
        self.model.limits()
    }
    fn dynamics_terms(
        &self,
        ws: &mut ArmWorkspace,
        q: &[f64],
        qd: &[f64],
        out: &mut DynamicsTerms,
    ) -> Result<(), SystemError> {
        self.model.dynamics_terms(ws, q, qd, out)
    }
    fn kinematics_terms(
        &self,
        ws: &mut ArmWorkspace,
        q: &[f64],
        qd: &[f64],
        out: &mut KinematicsTerms,
    ) -> Result<(), SystemError> {
        self.model.kinematics_terms(ws, q, qd, out)
    }
    fn gravity(&self, ws: &mut ArmWorkspace, q: &[f64], out: &mut DVector<f64>) -> Result<(), SystemError> {
        self.model.gravity(ws, q, out)
    }
    fn potential_energy(&self, ws: &mut ArmWorkspace, q: &[f64]) -> Result<f64, SystemError> {
        self.model.potential_energy(ws, q)
    }
}

impl Perturbable for CpmArm {
    fn body_count(&self) -> usize {
        self.model.body_count()
    }
    fn transmission_count(&self) -> usize {
        self.model.transmission_count()
    }
    /// The scaled arm keeps the nominal geometry (lengths, mounting) and scales the
    /// inertial and motor parameters.
    fn perturbed(&self, scaling: &Scaling) -> Result<Self, SystemError> {
        Ok(CpmArm {
            params: self.params.clone(),
            output: self.output,
            model: self.model.perturbed(scaling)?,
        })
    }
}
