//! The Euler–Lagrange interface with motor input, (2.2)–(2.4):
//!
//! M(q) q̈ + C(q, q̇) q̇ + G(q) = A(q) u,   y = h(q),   J = ∂h/∂q.
//!
//! A [`MechanicalModel`] provides these terms; [`super::EulerLagrange`] turns any of them
//! into a [`super::ControlAffineSystem`] (state x = (q, q̇), (2.3)) with the affine output
//! split ÿ = a(x) + b(x) u the controller uses, so that the controller never learns the
//! system's class.

use nalgebra::{DMatrix, DVector};

use super::{Limits, SystemError};

/// The dynamic terms of (2.2) at one (q, q̇), written into preallocated buffers.
#[derive(Debug, Clone)]
pub struct DynamicsTerms {
    /// M(q), N×N, including reflected motor inertia (E7).
    pub mass: DMatrix<f64>,
    /// C(q, q̇) q̇ + G(q) (+ the model's own damping, e.g. motor B_i of (2.5)), N.
    pub bias: DVector<f64>,
    /// A(q), N×m.
    pub input: DMatrix<f64>,
}

impl DynamicsTerms {
    /// Zeroed buffers for a model with `dof` joints and `inputs` inputs.
    pub fn zeros(dof: usize, inputs: usize) -> Self {
        DynamicsTerms {
            mass: DMatrix::zeros(dof, dof),
            bias: DVector::zeros(dof),
            input: DMatrix::zeros(dof, inputs),
        }
    }
}

/// The kinematic terms of (2.4) at one (q, q̇).
#[derive(Debug, Clone)]
pub struct KinematicsTerms {
    /// y = h(q), P.
    pub y: DVector<f64>,
    /// J(q) = ∂h/∂q, P×N.
    pub jacobian: DMatrix<f64>,
    /// J̇(q, q̇) q̇ = ∂/∂q (J q̇) q̇, P.
    pub jdot_qdot: DVector<f64>,
}

impl KinematicsTerms {
    /// Zeroed buffers for output dimension `outputs` and `dof` joints.
    pub fn zeros(outputs: usize, dof: usize) -> Self {
        KinematicsTerms {
            y: DVector::zeros(outputs),
            jacobian: DMatrix::zeros(outputs, dof),
            jdot_qdot: DVector::zeros(outputs),
        }
    }
}

/// An Euler–Lagrange system with motor input, (2.2)–(2.4).
///
/// The model is immutable and shareable between threads; every evaluation writes into a
/// [`MechanicalModel::Workspace`] created once by [`MechanicalModel::workspace`] and into
/// caller-owned buffers, so that no call allocates. Every method checks the sizes of the
/// buffers and the finiteness of q, q̇, and reports problems as [`SystemError`].
pub trait MechanicalModel: Send + Sync {
    /// Scratch data of one evaluation (Pinocchio's "data").
    type Workspace: Send;

    /// Number of degrees of freedom N.
    fn dof(&self) -> usize;
    /// Number of inputs m.
    fn input_dim(&self) -> usize;
    /// Output dimension P.
    fn output_dim(&self) -> usize;
    /// A workspace for this model.
    fn workspace(&self) -> Self::Workspace;
    /// Joint and input limits.
    fn limits(&self) -> &Limits;

    /// M(q), the bias C(q, q̇)q̇ + G(q) and A(q) of (2.2) in one pass.
    fn dynamics_terms(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        qd: &[f64],
        out: &mut DynamicsTerms,
    ) -> Result<(), SystemError>;

    /// h(q), J(q) and J̇q̇ of (2.4) in one pass.
    fn kinematics_terms(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        qd: &[f64],
        out: &mut KinematicsTerms,
    ) -> Result<(), SystemError>;

    /// [`MechanicalModel::dynamics_terms`] and [`MechanicalModel::kinematics_terms`] at
    /// the same (q, q̇), with the same results: for models that share work between the
    /// two (a URDF chain's joint transforms), done once.
    fn dynamics_and_kinematics_terms(
        &self,
        ws: &mut Self::Workspace,
        q: &[f64],
        qd: &[f64],
        dynamics: &mut DynamicsTerms,
        kinematics: &mut KinematicsTerms,
    ) -> Result<(), SystemError> {
        self.dynamics_terms(ws, q, qd, dynamics)?;
        self.kinematics_terms(ws, q, qd, kinematics)
    }

    /// G(q) = ∇𝒫(q) alone (the bias at q̇ = 0 without model damping).
    fn gravity(&self, ws: &mut Self::Workspace, q: &[f64], out: &mut DVector<f64>)
    -> Result<(), SystemError>;

    /// Potential energy 𝒫(q) (gravity), zero at the model's reference height.
    fn potential_energy(&self, ws: &mut Self::Workspace, q: &[f64]) -> Result<f64, SystemError>;

    /// Kinetic energy ½ q̇ᵀ M(q) q̇ (M including motor and rotor inertia, E7).
    fn kinetic_energy(
        &self,
        ws: &mut Self::Workspace,
        terms: &mut DynamicsTerms,
        q: &[f64],
        qd: &[f64],
    ) -> Result<f64, SystemError> {
        self.dynamics_terms(ws, q, qd, terms)?;
        let m = &terms.mass;
        let mut e = 0.0;
        for i in 0..qd.len() {
            for j in 0..qd.len() {
                e += qd[i] * m[(i, j)] * qd[j];
            }
        }
        Ok(0.5 * e)
    }

    /// Mechanical energy ½ q̇ᵀM(q)q̇ + 𝒫(q) (what the plants' energy witnesses check).
    fn total_energy(
        &self,
        ws: &mut Self::Workspace,
        terms: &mut DynamicsTerms,
        q: &[f64],
        qd: &[f64],
    ) -> Result<f64, SystemError> {
        let k = self.kinetic_energy(ws, terms, q, qd)?;
        Ok(k + self.potential_energy(ws, q)?)
    }

    /// The output y = h(q) written into `y`, through [`Self::kinematics_terms`].
    fn output_into(
        &self,
        ws: &mut Self::Workspace,
        kin: &mut KinematicsTerms,
        q: &[f64],
        qd: &[f64],
        y: &mut [f64],
    ) -> Result<(), SystemError> {
        self.kinematics_terms(ws, q, qd, kin)?;
        y.copy_from_slice(kin.y.as_slice());
        Ok(())
    }
}
