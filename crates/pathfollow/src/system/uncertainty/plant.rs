//! The plant a simulation integrates: a (scaled) model plus the effects it lacks. The
//! controller never sees this object, only the nominal model (SPEC-NOTES §3).

use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{EffectRanges, Perturbable, PlantEffects, Scaling, ScalingRanges};
use crate::system::el::{check_state_input, factor_mass};
use crate::system::linalg::cholesky_solve;
use crate::system::{
    DynamicalSystem, DynamicsTerms, KinematicsTerms, MechanicalModel, PhysicalPlant, SystemError,
};

/// Ranges for a random plant: parameter factors and extra effects.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UncertaintyRanges {
    /// Multiplicative parameter errors.
    pub scaling: ScalingRanges,
    /// Extra effects.
    pub effects: EffectRanges,
}

/// A mechanical model with extra effects; state x = (q, q̇, w) with w the actuator-lag
/// states (absent without lag):
///
/// M(q) q̈ = A(q) dz(w or u) − bias(q, q̇) + τ_f(q̇),   τ_a ẇ = u − w,
///
/// with dz the deadband and τ_f the friction of [`PlantEffects`].
#[derive(Debug, Clone)]
pub struct Plant<M> {
    model: M,
    effects: PlantEffects,
}

/// Workspace of a [`Plant`].
#[derive(Debug)]
pub struct PlantWorkspace<W> {
    /// The model's workspace.
    pub model: W,
    terms: DynamicsTerms,
    kin: KinematicsTerms,
    rhs: DVector<f64>,
    u_eff: Vec<f64>,
}

impl<M: MechanicalModel> Plant<M> {
    /// A plant from a model (already scaled, if it should be) and effects.
    pub fn new(model: M, effects: PlantEffects) -> Result<Self, SystemError> {
        effects.validate(model.dof(), model.input_dim())?;
        Ok(Plant { model, effects })
    }

    /// The model itself, without extra effects.
    pub fn perfect(model: M) -> Self {
        let effects = PlantEffects::none(model.dof(), model.input_dim());
        Plant { model, effects }
    }

    /// The nominal model with its parameters scaled, plus effects.
    pub fn from_nominal(nominal: &M, scaling: &Scaling, effects: PlantEffects) -> Result<Self, SystemError>
    where
        M: Perturbable,
    {
        Plant::new(nominal.perturbed(scaling)?, effects)
    }

    /// A random plant around the nominal model, reproducible from `seed` (ChaCha8).
    pub fn draw(nominal: &M, ranges: &UncertaintyRanges, seed: u64) -> Result<Self, SystemError>
    where
        M: Perturbable,
    {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let scaling = ranges
            .scaling
            .draw(nominal.body_count(), nominal.transmission_count(), &mut rng)?;
        let effects = ranges
            .effects
            .draw(nominal.dof(), nominal.input_dim(), &mut rng)?;
        Plant::from_nominal(nominal, &scaling, effects)
    }

    /// The plant's (scaled) model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The extra effects.
    pub fn effects(&self) -> &PlantEffects {
        &self.effects
    }

    /// The full state (q, q̇, w = 0) for a start at (q0, q̇0) with idle actuators.
    pub fn initial_state(&self, q0: &[f64], qd0: &[f64]) -> Result<DVector<f64>, SystemError> {
        let n = self.model.dof();
        SystemError::check_dim("initial q", n, q0.len())?;
        SystemError::check_dim("initial q̇", n, qd0.len())?;
        let mut x = DVector::zeros(self.state_dim());
        x.as_mut_slice()[..n].copy_from_slice(q0);
        x.as_mut_slice()[n..2 * n].copy_from_slice(qd0);
        Ok(x)
    }
}

impl<M: MechanicalModel> DynamicalSystem for Plant<M> {
    type Workspace = PlantWorkspace<M::Workspace>;

    fn state_dim(&self) -> usize {
        2 * self.model.dof() + self.effects.extra_states()
    }

    fn input_dim(&self) -> usize {
        self.model.input_dim()
    }

    fn workspace(&self) -> Self::Workspace {
        let (n, m) = (self.model.dof(), self.model.input_dim());
        PlantWorkspace {
            model: self.model.workspace(),
            terms: DynamicsTerms::zeros(n, m),
            kin: KinematicsTerms::zeros(self.model.output_dim(), n),
            rhs: DVector::zeros(n),
            u_eff: vec![0.0; m],
        }
    }

    fn dynamics(
        &self,
        ws: &mut Self::Workspace,
        x: &[f64],
        u: &[f64],
        xdot: &mut [f64],
    ) -> Result<(), SystemError> {
        self.dynamics_with_external(ws, x, u, None, xdot)
    }
}

impl<M: MechanicalModel> Plant<M> {
    /// ẋ = F(x, u) with a generalized force τ_ext (length N) on the joints besides the
    /// inputs, M(q) q̈ = A(q) dz(w or u) − bias(q, q̇) + τ_f(q̇) + τ_ext: e.g. J(q)ᵀF for a
    /// force F at the output point ([`crate::system::Pushed`]). `None` is
    /// [`DynamicalSystem::dynamics`].
    pub fn dynamics_with_external(
        &self,
        ws: &mut PlantWorkspace<M::Workspace>,
        x: &[f64],
        u: &[f64],
        external: Option<&[f64]>,
        xdot: &mut [f64],
    ) -> Result<(), SystemError> {
        let (n, m) = (self.model.dof(), self.model.input_dim());
        let nx = self.state_dim();
        check_state_input(x, nx, u, m)?;
        SystemError::check_dim("state derivative ẋ", nx, xdot.len())?;
        if let Some(f) = external {
            SystemError::check_dim("external joint force τ_ext", n, f.len())?;
        }
        let (q, rest) = x.split_at(n);
        let (qd, w) = rest.split_at(n);
        let applied = if self.effects.lag.is_some() { w } else { u };
        for (i, ue) in ws.u_eff.iter_mut().enumerate() {
            *ue = self.effects.deadband(i, applied[i]);
        }
        self.model.dynamics_terms(&mut ws.model, q, qd, &mut ws.terms)?;
        for i in 0..n {
            let mut s = self.effects.friction(i, qd[i]) - ws.terms.bias[i];
            if let Some(f) = external {
                s += f[i];
            }
            for (j, uj) in ws.u_eff.iter().enumerate() {
                s += ws.terms.input[(i, j)] * uj;
            }
            ws.rhs[i] = s;
        }
        factor_mass(&mut ws.terms, q)?;
        cholesky_solve(&ws.terms.mass, &mut ws.rhs);
        xdot[..n].copy_from_slice(qd);
        xdot[n..2 * n].copy_from_slice(ws.rhs.as_slice());
        if let Some(lag) = &self.effects.lag {
            for i in 0..m {
                xdot[2 * n + i] = (u[i] - w[i]) / lag[i];
            }
        }
        Ok(())
    }
}

impl<M: MechanicalModel> PhysicalPlant for Plant<M> {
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
        SystemError::check_dim("state x", self.state_dim(), x.len())?;
        SystemError::check_dim("output y", self.model.output_dim(), y.len())?;
        self.model
            .output_into(&mut ws.model, &mut ws.kin, &x[..n], &x[n..2 * n], y)
    }

    fn mechanical_energy(&self, ws: &mut Self::Workspace, x: &[f64]) -> Result<f64, SystemError> {
        let n = self.model.dof();
        SystemError::check_dim("state x", self.state_dim(), x.len())?;
        let (q, qd) = (&x[..n], &x[n..2 * n]);
        MechanicalModel::total_energy(&self.model, &mut ws.model, &mut ws.terms, q, qd)
    }
}
