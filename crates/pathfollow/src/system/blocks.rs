//! The two blocks of Example 3: block 2 rides on block 1, friction b₁ between block 1
//! and the ground and b₂ between the blocks, a force on each, output the position of
//! block 2 (P = 1). With q = (x₁, x₃) the positions (the thesis's state is
//! (x₁, x₂, x₃, x₄) = (q₁, q̇₁, q₂, q̇₂)):
//!
//! m₁q̈₁ = −(b₁ + b₂)q̇₁ + b₂q̇₂ + u₁,   m₂q̈₂ = b₂q̇₁ − b₂q̇₂ + u₂,
//!
//! exactly the linear system printed in Example 3 ([`TwoBlocks::thesis_matrices`]).

use nalgebra::{DMatrix, DVector};

use super::params::BlocksParams;
use super::uncertainty::{Perturbable, Scaling};
use super::{DynamicsTerms, KinematicsTerms, Limits, MechanicalModel, SystemError};

/// Example 3's blocks as a [`MechanicalModel`]: M = diag(m₁, m₂), bias = B_f q̇ with the
/// friction matrix B_f = [[b₁+b₂, −b₂], [−b₂, b₂]], A = diag(gains), h(q) = q₂.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoBlocks {
    params: BlocksParams,
    limits: Limits,
}

impl TwoBlocks {
    /// Validates masses (> 0: a block without mass has no dynamics), frictions (≥ 0),
    /// gains (finite) and limits.
    pub fn new(params: BlocksParams) -> Result<Self, SystemError> {
        for (i, m) in params.mass.iter().enumerate() {
            if *m < 0.0 {
                return Err(SystemError::NegativeMass {
                    name: format!("mass[{i}]"),
                    value: *m,
                });
            }
            SystemError::check_positive(&format!("mass[{i}]"), *m)?;
        }
        for (i, b) in params.friction.iter().enumerate() {
            SystemError::check_nonnegative(&format!("friction[{i}]"), *b)?;
        }
        SystemError::check_finite("gain", &params.gain)?;
        SystemError::check_positive("force_limit", params.force_limit)?;
        let limits = Limits::symmetric_inputs(
            vec![params.q_min; 2],
            vec![params.q_max; 2],
            2,
            params.force_limit,
        )?;
        Ok(TwoBlocks { params, limits })
    }

    /// The parameters.
    pub fn params(&self) -> &BlocksParams {
        &self.params
    }

    /// (A, B, C) of Example 3 in the thesis's state order (x₁, ẋ₁, x₂, ẋ₂):
    /// ẋ = A x + B u, y = C x.
    pub fn thesis_matrices(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let [m1, m2] = self.params.mass;
        let [b1, b2] = self.params.friction;
        let [g1, g2] = self.params.gain;
        #[rustfmt::skip]
        let a = DMatrix::from_row_slice(4, 4, &[
            0.0, 1.0, 0.0, 0.0,
            0.0, -(b1 + b2) / m1, 0.0, b2 / m1,
            0.0, 0.0, 0.0, 1.0,
            0.0, b2 / m2, 0.0, -b2 / m2,
        ]);
        #[rustfmt::skip]
        let b = DMatrix::from_row_slice(4, 2, &[
            0.0, 0.0,
            g1 / m1, 0.0,
            0.0, 0.0,
            0.0, g2 / m2,
        ]);
        let c = DMatrix::from_row_slice(1, 4, &[0.0, 0.0, 1.0, 0.0]);
        (a, b, c)
    }

    fn check(&self, q: &[f64], qd: &[f64]) -> Result<(), SystemError> {
        SystemError::check_dim("configuration q", 2, q.len())?;
        SystemError::check_dim("velocity q̇", 2, qd.len())?;
        SystemError::check_finite("configuration q", q)?;
        SystemError::check_finite("velocity q̇", qd)
    }
}

impl MechanicalModel for TwoBlocks {
    type Workspace = ();

    fn dof(&self) -> usize {
        2
    }
    fn input_dim(&self) -> usize {
        2
    }
    fn output_dim(&self) -> usize {
        1
    }
    fn workspace(&self) {}
    fn limits(&self) -> &Limits {
        &self.limits
    }

    fn dynamics_terms(
        &self,
        _ws: &mut (),
        q: &[f64],
        qd: &[f64],
        out: &mut DynamicsTerms,
    ) -> Result<(), SystemError> {
        self.check(q, qd)?;
        SystemError::check_dim("terms.mass", 2, out.mass.nrows())?;
        SystemError::check_dim("terms.bias", 2, out.bias.len())?;
        SystemError::check_dim("terms.input columns", 2, out.input.ncols())?;
        let [m1, m2] = self.params.mass;
        let [b1, b2] = self.params.friction;
        let [g1, g2] = self.params.gain;
        out.mass.fill(0.0);
        out.mass[(0, 0)] = m1;
        out.mass[(1, 1)] = m2;
        out.bias[0] = (b1 + b2) * qd[0] - b2 * qd[1];
        out.bias[1] = -b2 * qd[0] + b2 * qd[1];
        out.input.fill(0.0);
        out.input[(0, 0)] = g1;
        out.input[(1, 1)] = g2;
        Ok(())
    }

    fn kinematics_terms(
        &self,
        _ws: &mut (),
        q: &[f64],
        qd: &[f64],
        out: &mut KinematicsTerms,
    ) -> Result<(), SystemError> {
        self.check(q, qd)?;
        SystemError::check_dim("kinematics.y", 1, out.y.len())?;
        SystemError::check_dim("kinematics.jacobian columns", 2, out.jacobian.ncols())?;
        out.y[0] = q[1];
        out.jacobian[(0, 0)] = 0.0;
        out.jacobian[(0, 1)] = 1.0;
        out.jdot_qdot[0] = 0.0;
        Ok(())
    }

    fn gravity(&self, _ws: &mut (), q: &[f64], out: &mut DVector<f64>) -> Result<(), SystemError> {
        SystemError::check_dim("configuration q", 2, q.len())?;
        SystemError::check_dim("gravity torques", 2, out.len())?;
        out.fill(0.0);
        Ok(())
    }

    fn potential_energy(&self, _ws: &mut (), q: &[f64]) -> Result<f64, SystemError> {
        SystemError::check_dim("configuration q", 2, q.len())?;
        Ok(0.0)
    }
}

impl Perturbable for TwoBlocks {
    fn body_count(&self) -> usize {
        2
    }
    fn transmission_count(&self) -> usize {
        2
    }
    /// Masses scale with `mass`, the input gains with `motor_gain`, b₁ and b₂ with
    /// `damping[0]` and `damping[1]`; inertia and centre-of-mass factors do not apply.
    fn perturbed(&self, s: &Scaling) -> Result<Self, SystemError> {
        s.validate(2, 2)?;
        let mut p = self.params.clone();
        for i in 0..2 {
            p.mass[i] *= s.mass[i];
            p.gain[i] *= s.motor_gain[i];
            p.friction[i] *= s.damping[i];
        }
        TwoBlocks::new(p)
    }
}
