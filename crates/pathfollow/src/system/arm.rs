//! A manipulator: a [`RigidChain`] with a [`Transmission`] per joint, an output map and
//! limits. This one type carries the CPM-like arm, the planar n-link arm and (later) arms
//! loaded from URDF; it implements [`MechanicalModel`] (2.2)–(2.4).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::rigid::spatial::{Mat3, Vec3};
use super::rigid::{ChainData, RigidChain};
use super::uncertainty::{Perturbable, Scaling};
use super::{DynamicsTerms, KinematicsTerms, Limits, MechanicalModel, SystemError, Transmission};

/// One block of rows of the output y = h(q).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum OutputComponent {
    /// World coordinates `axes` (0 = x, 1 = y, 2 = z) of the point with body-frame
    /// coordinates `offset` on body `body`.
    Position {
        /// Body index.
        body: usize,
        /// Point in the body frame (m).
        offset: Vec3,
        /// World axes reported, in order.
        axes: Vec<usize>,
    },
    /// The world orientation R = R_body·`rotation` of a frame on body `body`, as three
    /// rows: y = log R (the rotation vector, [`crate::path::so3::log`]), and — unlike
    /// the other components — ẏ = ω, the world angular velocity (Ṙ = \[ω\]× R), with
    /// ÿ = ω̇ = J_ω q̈ + J̇_ω q̇. The rotation vector is a chart of SO(3) with its cut at
    /// a half turn: a consumer rebuilds R = exp(y) (exact at every angle) and works
    /// with ω, never with d(log R)/dt. This is how a pose output (issue 17: the pose
    /// tube) reaches the decoupling without a second output type.
    Orientation {
        /// Body index.
        body: usize,
        /// The frame's axes in the body frame.
        rotation: Mat3,
    },
    /// One row Σ wᵢ qᵢ + c, e.g. the angle with the ground q₂ + q₃ + q₄ of §3.2.1.
    JointCombination {
        /// Weights w (length N).
        weights: Vec<f64>,
        /// Constant c.
        offset: f64,
    },
}

impl OutputComponent {
    fn rows(&self) -> usize {
        match self {
            OutputComponent::Position { axes, .. } => axes.len(),
            OutputComponent::Orientation { .. } => 3,
            OutputComponent::JointCombination { .. } => 1,
        }
    }
}

/// A manipulator model: chain, transmissions, outputs and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmModel {
    name: String,
    chain: RigidChain,
    transmissions: Vec<Transmission>,
    outputs: Vec<OutputComponent>,
    limits: Limits,
    /// For each joint, the input column driving it (None for passive joints).
    input_of_joint: Vec<Option<usize>>,
    output_dim: usize,
}

/// Workspace of an [`ArmModel`].
#[derive(Debug, Clone)]
pub struct ArmWorkspace {
    /// The chain's per-body data.
    pub chain: ChainData,
    zeros: Vec<f64>,
    tau: Vec<f64>,
}

impl ArmModel {
    /// Validates the pieces against each other: one transmission per joint, output
    /// components referring to existing bodies and axes, limits of sizes N and m.
    pub fn new(
        name: impl Into<String>,
        chain: RigidChain,
        transmissions: Vec<Transmission>,
        outputs: Vec<OutputComponent>,
        limits: Limits,
    ) -> Result<Self, SystemError> {
        let n = chain.dof();
        SystemError::check_dim("transmissions", n, transmissions.len())?;
        let mut input_of_joint = Vec::with_capacity(n);
        let mut m = 0;
        for (i, t) in transmissions.iter().enumerate() {
            t.validate(&format!("transmissions[{i}]"))?;
            if t.is_actuated() {
                input_of_joint.push(Some(m));
                m += 1;
            } else {
                input_of_joint.push(None);
            }
        }
        let mut p = 0;
        for (k, c) in outputs.iter().enumerate() {
            match c {
                OutputComponent::Position { body, offset, axes } => {
                    if *body >= n {
                        return Err(SystemError::InvalidParameter {
                            name: format!("outputs[{k}].body"),
                            value: *body as f64,
                            reason: format!("the chain has {n} bodies"),
                        });
                    }
                    SystemError::check_finite("output point offset", offset.as_slice())?;
                    if let Some(&a) = axes.iter().find(|&&a| a > 2) {
                        return Err(SystemError::InvalidParameter {
                            name: format!("outputs[{k}].axes"),
                            value: a as f64,
                            reason: "axes are 0 (x), 1 (y), 2 (z)".into(),
                        });
                    }
                }
                OutputComponent::Orientation { body, rotation } => {
                    if *body >= n {
                        return Err(SystemError::InvalidParameter {
                            name: format!("outputs[{k}].body"),
                            value: *body as f64,
                            reason: format!("the chain has {n} bodies"),
                        });
                    }
                    SystemError::check_finite("output frame rotation", rotation.as_slice())?;
                    let defect = (rotation.transpose() * rotation - Mat3::identity()).amax();
                    if defect > 1e-9 || rotation.determinant() <= 0.0 {
                        return Err(SystemError::InvalidParameter {
                            name: format!("outputs[{k}].rotation"),
                            value: defect,
                            reason: "not a rotation (RᵀR ≠ I or det ≤ 0)".into(),
                        });
                    }
                }
                OutputComponent::JointCombination { weights, offset } => {
                    SystemError::check_dim("joint-combination weights", n, weights.len())?;
                    SystemError::check_finite("joint-combination weights", weights)?;
                    SystemError::check_finite("joint-combination offset", &[*offset])?;
                }
            }
            p += c.rows();
        }
        limits.validate()?;
        SystemError::check_dim("joint limits", n, limits.dof())?;
        SystemError::check_dim("input limits", m, limits.inputs())?;
        Ok(ArmModel {
            name: name.into(),
            chain,
            transmissions,
            outputs,
            limits,
            input_of_joint,
            output_dim: p,
        })
    }

    /// The output error y − target, row by row, with the rows of an
    /// [`OutputComponent::Orientation`] compared on SO(3): log(exp(y) exp(target)ᵀ), the
    /// world-frame rotation from the target to y, so that a Newton step on J (whose rows
    /// there are J_ω) reduces it. `y`, `target` and `out` have the output's length.
    pub fn output_error(&self, y: &[f64], target: &[f64], out: &mut [f64]) {
        for ((o, a), b) in out.iter_mut().zip(y).zip(target) {
            *o = a - b;
        }
        let mut row = 0;
        for c in &self.outputs {
            if let OutputComponent::Orientation { .. } = c {
                let v = |x: &[f64]| Vec3::new(x[row], x[row + 1], x[row + 2]);
                let (r, t) = (crate::path::so3::exp(&v(y)), crate::path::so3::exp(&v(target)));
                let e = crate::path::so3::log(&(r * t.transpose()));
                out[row..row + 3].copy_from_slice(e.as_slice());
            }
            row += c.rows();
        }
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The rigid-body tree.
    pub fn chain(&self) -> &RigidChain {
        &self.chain
    }

    /// The transmission of every joint.
    pub fn transmissions(&self) -> &[Transmission] {
        &self.transmissions
    }

    /// The output components.
    pub fn outputs(&self) -> &[OutputComponent] {
        &self.outputs
    }

    /// The same arm with another output map (e.g. P = 4 vs P = 3 of the CPM).
    pub fn with_outputs(&self, outputs: Vec<OutputComponent>) -> Result<Self, SystemError> {
        ArmModel::new(
            self.name.clone(),
            self.chain.clone(),
            self.transmissions.clone(),
            outputs,
            self.limits.clone(),
        )
    }

    /// The same arm with other limits.
    pub fn with_limits(&self, limits: Limits) -> Result<Self, SystemError> {
        ArmModel::new(
            self.name.clone(),
            self.chain.clone(),
            self.transmissions.clone(),
            self.outputs.clone(),
            limits,
        )
    }

    fn check_q(&self, q: &[f64], qd: Option<&[f64]>) -> Result<(), SystemError> {
        let n = self.chain.dof();
        SystemError::check_dim("configuration q", n, q.len())?;
        SystemError::check_finite("configuration q", q)?;
        if let Some(qd) = qd {
            SystemError::check_dim("velocity q̇", n, qd.len())?;
            SystemError::check_finite("velocity q̇", qd)?;
        }
        Ok(())
    }
}

/// The bodies of the terms after [`RigidChain::update_transforms`] at q (the sizes
/// checked by the caller).
impl ArmModel {
    fn dynamics_at_transforms(&self, ws: &mut ArmWorkspace, q: &[f64], qd: &[f64], out: &mut DynamicsTerms) {
        self.chain
            .inverse_dynamics(&mut ws.chain, qd, None, true, out.bias.as_mut_slice());
        self.chain.inertia_matrix(&mut ws.chain, &mut out.mass);
        out.input.fill(0.0);
        for (i, t) in self.transmissions.iter().enumerate() {
            let gain = t.add_terms(q[i], qd[i], &mut out.mass[(i, i)], &mut out.bias[i]);
            if let Some(c) = self.input_of_joint[i] {
                out.input[(i, c)] = gain;
            }
        }
    }

    fn check_kinematics(&self, out: &KinematicsTerms) -> Result<(), SystemError> {
        let (n, p) = (self.dof(), self.output_dim);
        SystemError::check_dim("kinematics.y", p, out.y.len())?;
        SystemError::check_dim("kinematics.jacobian rows", p, out.jacobian.nrows())?;
        SystemError::check_dim("kinematics.jacobian columns", n, out.jacobian.ncols())?;
        SystemError::check_dim("kinematics.jdot_qdot", p, out.jdot_qdot.len())
    }

    fn kinematics_at_transforms(
        &self,
        ws: &mut ArmWorkspace,
        q: &[f64],
        qd: &[f64],
        out: &mut KinematicsTerms,
    ) {
        self.chain.world_kinematics(&mut ws.chain, Some(qd));
        let mut row = 0;
        for c in &self.outputs {
            match c {
                OutputComponent::Position { body, offset, axes } => {
                    let pos = self.chain.point_position(&ws.chain, *body, offset);
                    for (r, &ax) in axes.iter().enumerate() {
                        out.y[row + r] = pos[ax];
                    }
                    self.chain.point_jacobian(
                        &ws.chain,
                        *body,
                        offset,
                        qd,
                        axes,
                        row,
                        &mut out.jacobian,
                        &mut out.jdot_qdot,
                    );
                    row += axes.len();
                }
                OutputComponent::Orientation { body, rotation } => {
                    let r = ws.chain.world_rot[*body] * rotation;
                    let phi = crate::path::so3::log(&r);
                    out.y.fixed_rows_mut::<3>(row).copy_from(&phi);
                    self.chain.angular_jacobian(
                        &ws.chain,
                        *body,
                        qd,
                        row,
                        &mut out.jacobian,
                        &mut out.jdot_qdot,
                    );
                    row += 3;
                }
                OutputComponent::JointCombination { weights, offset } => {
                    let mut y = *offset;
                    for (k, w) in weights.iter().enumerate() {
                        y += w * q[k];
                        out.jacobian[(row, k)] = *w;
                    }
                    out.y[row] = y;
                    out.jdot_qdot[row] = 0.0;
                    row += 1;
                }
            }
        }
    }
}

impl MechanicalModel for ArmModel {
    type Workspace = ArmWorkspace;

    fn dof(&self) -> usize {
        self.chain.dof()
    }

    fn input_dim(&self) -> usize {
        self.limits.inputs()
    }

    fn output_dim(&self) -> usize {
        self.output_dim
    }

    fn workspace(&self) -> ArmWorkspace {
        ArmWorkspace {
            chain: ChainData::new(&self.chain),
            zeros: vec![0.0; self.chain.dof()],
            tau: vec![0.0; self.chain.dof()],
        }
    }

    fn limits(&self) -> &Limits {
        &self.limits
    }

    fn dynamics_terms(
        &self,
        ws: &mut ArmWorkspace,
        q: &[f64],
        qd: &[f64],
        out: &mut DynamicsTerms,
    ) -> Result<(), SystemError> {
        self.check_q(q, Some(qd))?;
        let n = self.dof();
        SystemError::check_dim("terms.mass", n, out.mass.nrows())?;
        SystemError::check_dim("terms.mass columns", n, out.mass.ncols())?;
        SystemError::check_dim("terms.bias", n, out.bias.len())?;
        SystemError::check_dim("terms.input rows", n, out.input.nrows())?;
        SystemError::check_dim("terms.input columns", self.input_dim(), out.input.ncols())?;
        self.chain.update_transforms(&mut ws.chain, q);
        self.dynamics_at_transforms(ws, q, qd, out);
        Ok(())
    }

    fn kinematics_terms(
        &self,
        ws: &mut ArmWorkspace,
        q: &[f64],
        qd: &[f64],
        out: &mut KinematicsTerms,
    ) -> Result<(), SystemError> {
        self.check_q(q, Some(qd))?;
        self.check_kinematics(out)?;
        self.chain.update_transforms(&mut ws.chain, q);
        self.kinematics_at_transforms(ws, q, qd, out);
        Ok(())
    }

    /// Both at once: the joint transforms (the sines and cosines of q) are computed once
    /// for both, which the controller's every step asks for (E1's split).
    fn dynamics_and_kinematics_terms(
        &self,
        ws: &mut ArmWorkspace,
        q: &[f64],
        qd: &[f64],
        dynamics: &mut DynamicsTerms,
        kinematics: &mut KinematicsTerms,
    ) -> Result<(), SystemError> {
        self.check_q(q, Some(qd))?;
        let n = self.dof();
        SystemError::check_dim("terms.mass", n, dynamics.mass.nrows())?;
        SystemError::check_dim("terms.mass columns", n, dynamics.mass.ncols())?;
        SystemError::check_dim("terms.bias", n, dynamics.bias.len())?;
        SystemError::check_dim("terms.input rows", n, dynamics.input.nrows())?;
        SystemError::check_dim("terms.input columns", self.input_dim(), dynamics.input.ncols())?;
        self.check_kinematics(kinematics)?;
        self.chain.update_transforms(&mut ws.chain, q);
        self.dynamics_at_transforms(ws, q, qd, dynamics);
        self.kinematics_at_transforms(ws, q, qd, kinematics);
        Ok(())
    }

    fn gravity(&self, ws: &mut ArmWorkspace, q: &[f64], out: &mut DVector<f64>) -> Result<(), SystemError> {
        self.check_q(q, None)?;
        SystemError::check_dim("gravity torques", self.dof(), out.len())?;
        self.chain.update_transforms(&mut ws.chain, q);
        let zeros = std::mem::take(&mut ws.zeros);
        self.chain
            .inverse_dynamics(&mut ws.chain, &zeros, None, true, out.as_mut_slice());
        ws.zeros = zeros;
        Ok(())
    }

    fn potential_energy(&self, ws: &mut ArmWorkspace, q: &[f64]) -> Result<f64, SystemError> {
        self.check_q(q, None)?;
        self.chain.update_transforms(&mut ws.chain, q);
        self.chain.world_kinematics(&mut ws.chain, None);
        Ok(self.chain.potential_energy(&ws.chain))
    }
}

impl ArmModel {
    /// Inverse dynamics of the whole model, τ = M(q)q̈ + bias(q, q̇) − (nothing of A),
    /// for tests and feed-forward: the rigid RNEA plus the transmissions' terms.
    pub fn inverse_dynamics(
        &self,
        ws: &mut ArmWorkspace,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        tau: &mut DVector<f64>,
    ) -> Result<(), SystemError> {
        self.check_q(q, Some(qd))?;
        SystemError::check_dim("acceleration q̈", self.dof(), qdd.len())?;
        SystemError::check_dim("torques τ", self.dof(), tau.len())?;
        self.chain.update_transforms(&mut ws.chain, q);
        self.chain
            .inverse_dynamics(&mut ws.chain, qd, Some(qdd), true, &mut ws.tau);
        for (i, t) in self.transmissions.iter().enumerate() {
            let mut m = 0.0;
            let mut b = ws.tau[i];
            t.add_terms(q[i], qd[i], &mut m, &mut b);
            tau[i] = b + m * qdd[i];
        }
        Ok(())
    }
}

impl Perturbable for ArmModel {
    fn body_count(&self) -> usize {
        self.chain.dof()
    }

    fn transmission_count(&self) -> usize {
        self.transmissions.len()
    }

    fn perturbed(&self, s: &Scaling) -> Result<Self, SystemError> {
        s.validate(self.body_count(), self.transmission_count())?;
        let bodies = self
            .chain
            .bodies()
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let mut b = b.clone();
                b.inertial.mass *= s.mass[i];
                b.inertial.com *= s.com[i];
                b.inertial.inertia *= s.inertia[i];
                b
            })
            .collect();
        let chain = RigidChain::new(bodies, self.chain.gravity())?;
        let transmissions = self
            .transmissions
            .iter()
            .enumerate()
            .map(|(i, t)| t.scaled(s.motor_gain[i], s.motor_inertia[i], s.damping[i]))
            .collect();
        ArmModel::new(
            self.name.clone(),
            chain,
            transmissions,
            self.outputs.clone(),
            self.limits.clone(),
        )
    }
}

/// The rigid-body part only: D(q) and C̄(q,q̇)q̇ + G of (2.1), without transmissions —
/// what the skew-symmetry property Ḋ − 2C̄ holds for.
pub fn rigid_terms(
    arm: &ArmModel,
    ws: &mut ArmWorkspace,
    q: &[f64],
    qd: &[f64],
    with_gravity: bool,
    mass: &mut DMatrix<f64>,
    bias: &mut DVector<f64>,
) -> Result<(), SystemError> {
    arm.check_q(q, Some(qd))?;
    SystemError::check_dim("mass", arm.dof(), mass.nrows())?;
    SystemError::check_dim("bias", arm.dof(), bias.len())?;
    arm.chain.update_transforms(&mut ws.chain, q);
    arm.chain
        .inverse_dynamics(&mut ws.chain, qd, None, with_gravity, bias.as_mut_slice());
    arm.chain.inertia_matrix(&mut ws.chain, mass);
    Ok(())
}
