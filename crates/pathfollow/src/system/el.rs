//! Any [`MechanicalModel`] as a state-space system (2.3) with the output split of E1:
//!
//! q̈ = M⁻¹(A u − bias),   ẏ = J q̇,   ÿ = a + b u,
//! a = J̇q̇ − J M⁻¹ bias,   b = J M⁻¹ A.
//!
//! M is factored by Cholesky in a buffer of the workspace; a non-positive-definite M is
//! reported as [`SystemError::MassMatrixNotPositiveDefinite`], never as NaN.

use nalgebra::{DMatrix, DVector};

use super::linalg::{cholesky_in_place, cholesky_solve, cholesky_solve_matrix};
use super::{
    ControlAffineSystem, DynamicalSystem, DynamicsTerms, KinematicsTerms, KineticTerms, MechanicalModel,
    OutputSplit, PhysicalPlant, SystemError,
};

/// The state-space form (2.3) of a mechanical model: x = (q, q̇) ∈ R^{2N}.
#[derive(Debug, Clone)]
pub struct EulerLagrange<M> {
    model: M,
}

impl<M: MechanicalModel> EulerLagrange<M> {
    /// Wraps a model.
    pub fn new(model: M) -> Self {
        EulerLagrange { model }
    }

    /// The wrapped model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Unwraps the model.
    pub fn into_model(self) -> M {
        self.model
    }
}

/// Workspace of [`EulerLagrange`]: the model's own data plus the buffers of (2.3).
#[derive(Debug)]
pub struct ElWorkspace<W> {
    /// The model's workspace.
    pub model: W,
    /// M, bias, A at the last evaluation; `terms.mass` holds the Cholesky factor after a
    /// solve.
    pub terms: DynamicsTerms,
    /// h, J, J̇q̇ at the last evaluation.
    pub kin: KinematicsTerms,
    rhs: DVector<f64>,
    /// M⁻¹Jᵀ (N × P) of the last split.
    minv_jt: DMatrix<f64>,
}

impl<W> ElWorkspace<W> {
    /// Buffers for a model with the given dimensions around its workspace.
    pub fn new(model: W, dof: usize, inputs: usize, outputs: usize) -> Self {
        ElWorkspace {
            model,
            terms: DynamicsTerms::zeros(dof, inputs),
            kin: KinematicsTerms::zeros(outputs, dof),
            rhs: DVector::zeros(dof),
            minv_jt: DMatrix::zeros(dof, outputs),
        }
    }
}

/// Factors `terms.mass` in place, naming q on failure.
pub(crate) fn factor_mass(terms: &mut DynamicsTerms, q: &[f64]) -> Result<(), SystemError> {
    cholesky_in_place(&mut terms.mass).map_err(|(pivot, value)| SystemError::MassMatrixNotPositiveDefinite {
        q: q.to_vec(),
        pivot,
        value,
    })
}

/// Checks the length and finiteness of a state x = (q, q̇, …) and of an input.
pub(crate) fn check_state_input(x: &[f64], n: usize, u: &[f64], m: usize) -> Result<(), SystemError> {
    SystemError::check_dim("state x", n, x.len())?;
    SystemError::check_dim("input u", m, u.len())?;
    SystemError::check_finite("state x", x)?;
    SystemError::check_finite("input u", u)
}

impl<M: MechanicalModel> DynamicalSystem for EulerLagrange<M> {
    type Workspace = ElWorkspace<M::Workspace>;

    fn state_dim(&self) -> usize {
        2 * self.model.dof()
    }

    fn input_dim(&self) -> usize {
        self.model.input_dim()
    }

    fn workspace(&self) -> Self::Workspace {
        ElWorkspace::new(
            self.model.workspace(),
            self.model.dof(),
            self.model.input_dim(),
            self.model.output_dim(),
        )
    }

    fn dynamics(
        &self,
        ws: &mut Self::Workspace,
        x: &[f64],
        u: &[f64],
        xdot: &mut [f64],
    ) -> Result<(), SystemError> {
        let n = self.model.dof();
        check_state_input(x, 2 * n, u, self.model.input_dim())?;
        SystemError::check_dim("state derivative ẋ", 2 * n, xdot.len())?;
        let (q, qd) = x.split_at(n);
        self.model.dynamics_terms(&mut ws.model, q, qd, &mut ws.terms)?;
        // rhs = A u − bias
        for i in 0..n {
            let mut s = -ws.terms.bias[i];
            for (j, uj) in u.iter().enumerate() {
                s += ws.terms.input[(i, j)] * uj;
            }
            ws.rhs[i] = s;
        }
        factor_mass(&mut ws.terms, q)?;
        cholesky_solve(&ws.terms.mass, &mut ws.rhs);
        xdot[..n].copy_from_slice(qd);
        xdot[n..].copy_from_slice(ws.rhs.as_slice());
        Ok(())
    }
}

impl<M: MechanicalModel> ControlAffineSystem for EulerLagrange<M> {
    fn output_dim(&self) -> usize {
        self.model.output_dim()
    }

    fn output_split(
        &self,
        ws: &mut Self::Workspace,
        x: &[f64],
        split: &mut OutputSplit,
    ) -> Result<(), SystemError> {
        let n = self.model.dof();
        let m = self.model.input_dim();
        let p = self.model.output_dim();
        SystemError::check_dim("state x", 2 * n, x.len())?;
        SystemError::check_finite("state x", x)?;
        SystemError::check_dim("split.y", p, split.y.len())?;
        SystemError::check_dim("split.ydot", p, split.ydot.len())?;
        SystemError::check_dim("split.a", p, split.a.len())?;
        SystemError::check_dim("split.b rows", p, split.b.nrows())?;
        SystemError::check_dim("split.b columns", m, split.b.ncols())?;
        let (q, qd) = x.split_at(n);
        self.model
            .dynamics_and_kinematics_terms(&mut ws.model, q, qd, &mut ws.terms, &mut ws.kin)?;
        factor_mass(&mut ws.terms, q)?;
        // M is symmetric, so J M⁻¹ bias = (M⁻¹Jᵀ)ᵀ bias and J M⁻¹ A = (M⁻¹Jᵀ)ᵀ A: P
        // solves with the factor instead of the m + 1 of M⁻¹A and M⁻¹bias.
        let jac = &ws.kin.jacobian;
        for r in 0..p {
            for k in 0..n {
                ws.minv_jt[(k, r)] = jac[(r, k)];
            }
        }
        cholesky_solve_matrix(&ws.terms.mass, &mut ws.minv_jt);
        let (w, bias, input) = (&ws.minv_jt, &ws.terms.bias, &ws.terms.input);
        for r in 0..p {
            split.y[r] = ws.kin.y[r];
            let mut yd = 0.0;
            let mut a = ws.kin.jdot_qdot[r];
            for k in 0..n {
                yd += jac[(r, k)] * qd[k];
                a -= w[(k, r)] * bias[k];
            }
            split.ydot[r] = yd;
            split.a[r] = a;
            for c in 0..m {
                let mut b = 0.0;
                for k in 0..n {
                    b += w[(k, r)] * input[(k, c)];
                }
                split.b[(r, c)] = b;
            }
        }
        Ok(())
    }

    /// J, the diagonal of A, M(q)q̇ from the factored M of the last split (M = L Lᵀ, so
    /// Mq̇ = L(Lᵀq̇)), the bias forces and the factor; none unless A is square and
    /// diagonal.
    fn kinetic_terms(
        &self,
        ws: &Self::Workspace,
        x: &[f64],
        out: &mut KineticTerms,
    ) -> Result<bool, SystemError> {
        let (n, m) = (self.model.dof(), self.model.input_dim());
        let a = &ws.terms.input;
        if m != n || (0..n).any(|r| (0..n).any(|c| r != c && a[(r, c)] != 0.0)) {
            return Ok(false);
        }
        SystemError::check_dim("state x", 2 * n, x.len())?;
        SystemError::check_dim("kinetic jacobian", ws.kin.jacobian.len(), out.jacobian.len())?;
        SystemError::check_dim("kinetic momentum", n, out.momentum.len())?;
        out.jacobian.copy_from(&ws.kin.jacobian);
        out.bias.copy_from(&ws.terms.bias);
        out.mass_factor.copy_from(&ws.terms.mass);
        let (l, qd) = (&ws.terms.mass, &x[n..]);
        for i in 0..n {
            out.input_gain[i] = a[(i, i)];
            // (Lᵀq̇)_i = Σ_{k ≥ i} L_ki q̇_k, then (L·w)_i = Σ_{k ≤ i} L_ik w_k.
            let mut w = 0.0;
            for k in i..n {
                w += l[(k, i)] * qd[k];
            }
            out.momentum[i] = w;
        }
        for i in (0..n).rev() {
            let mut s = 0.0;
            for k in 0..=i {
                s += l[(i, k)] * out.momentum[k];
            }
            out.momentum[i] = s;
        }
        Ok(true)
    }
}

impl<M: MechanicalModel> PhysicalPlant for EulerLagrange<M> {
    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn output_dim(&self) -> usize {
        self.model.output_dim()
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        let l = self.model.limits();
        (&l.u_min, &l.u_max)
    }

    fn output(&self, ws: &mut Self::Workspace, x: &[f64], y: &mut [f64]) -> Result<(), SystemError> {
        let n = self.model.dof();
        SystemError::check_dim("state x", 2 * n, x.len())?;
        SystemError::check_dim("output y", self.model.output_dim(), y.len())?;
        let (q, qd) = x.split_at(n);
        self.model.output_into(&mut ws.model, &mut ws.kin, q, qd, y)
    }

    fn mechanical_energy(&self, ws: &mut Self::Workspace, x: &[f64]) -> Result<f64, SystemError> {
        let n = self.model.dof();
        SystemError::check_dim("state x", 2 * n, x.len())?;
        let (q, qd) = x.split_at(n);
        MechanicalModel::total_energy(&self.model, &mut ws.model, &mut ws.terms, q, qd)
    }
}
