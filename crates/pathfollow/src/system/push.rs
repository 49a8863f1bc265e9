//! A push: an external force on the tool for a while, applied in the plant only (the
//! model a controller uses knows nothing of it).
//!
//! A force F (N, world frame, one entry per output coordinate) acts at the output point
//! h(q) during [t0, t0 + d); on the joints it is the generalized force τ_ext = J(q)ᵀF
//! (virtual work: δW = Fᵀδy = FᵀJ δq), added to the plant's equation of motion
//! ([`Plant::dynamics_with_external`]). For a position output (the URDF arms' tool
//! point) F is a force in newtons; for other outputs it is the generalized force dual to
//! them.
//!
//! Why a clock state: the plant's dynamics ẋ = F(x, u) are autonomous (the integrators
//! pass no time), so [`Pushed`] appends the time t to the state, ṫ = 1, started at 0 with
//! the simulator's clock by [`Pushed::initial_state`]. The force switches on and off as
//! a step; a push that starts and ends on the integrator's substep grid is integrated
//! exactly as two smooth pieces.

use nalgebra::DVector;
use serde::{Deserialize, Serialize};

use super::uncertainty::PlantWorkspace;
use super::{DynamicalSystem, KinematicsTerms, MechanicalModel, PhysicalPlant, Plant, SystemError};

/// A constant force on the tool over a time window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PushSettings {
    /// The force F in the world frame (N), one entry per output coordinate.
    pub force: Vec<f64>,
    /// When it starts, t0 (s).
    pub start: f64,
    /// How long it lasts, d (s).
    pub duration: f64,
}

impl PushSettings {
    /// A push of `magnitude` newtons along the unit vector `direction` (normalized here).
    pub fn along(direction: &[f64], magnitude: f64, start: f64, duration: f64) -> Self {
        let norm = direction.iter().map(|v| v * v).sum::<f64>().sqrt();
        PushSettings {
            force: direction.iter().map(|v| magnitude * v / norm).collect(),
            start,
            duration,
        }
    }

    /// Checks the settings for an output of dimension `outputs`; errors name the setting
    /// (`push.force`, `push.start`, `push.duration`).
    pub fn validate(&self, outputs: usize) -> Result<(), SystemError> {
        SystemError::check_dim("push.force", outputs, self.force.len())?;
        SystemError::check_finite("push.force", &self.force)?;
        SystemError::check_nonnegative("push.start", self.start)?;
        SystemError::check_positive("push.duration", self.duration)
    }

    /// When it ends, t0 + d (s).
    pub fn end(&self) -> f64 {
        self.start + self.duration
    }

    /// Whether the force acts at time t (t0 ≤ t < t0 + d).
    pub fn is_active(&self, t: f64) -> bool {
        t >= self.start && t < self.end()
    }

    /// |F| (N).
    pub fn magnitude(&self) -> f64 {
        self.force.iter().map(|v| v * v).sum::<f64>().sqrt()
    }
}

/// A [`Plant`] pushed at its output point; state (x_plant, t).
#[derive(Debug, Clone)]
pub struct Pushed<M> {
    plant: Plant<M>,
    push: PushSettings,
}

/// Workspace of a [`Pushed`] plant.
#[derive(Debug)]
pub struct PushedWorkspace<W> {
    /// The plant's workspace.
    pub plant: PlantWorkspace<W>,
    kin: KinematicsTerms,
    tau: Vec<f64>,
}

impl<M: MechanicalModel> Pushed<M> {
    /// `plant` with `push` (checked against the plant's output dimension).
    pub fn new(plant: Plant<M>, push: PushSettings) -> Result<Self, SystemError> {
        push.validate(plant.model().output_dim())?;
        Ok(Pushed { plant, push })
    }

    /// The plant without the push.
    pub fn plant(&self) -> &Plant<M> {
        &self.plant
    }

    /// The push.
    pub fn push(&self) -> &PushSettings {
        &self.push
    }

    /// The index of the clock in the state (the last entry).
    pub fn clock_index(&self) -> usize {
        self.plant.state_dim()
    }

    /// The pushed plant's state for the plant state `x0` at t = 0 (the clock starts with
    /// the simulator's).
    pub fn initial_state(&self, x0: &[f64]) -> Result<Vec<f64>, SystemError> {
        SystemError::check_dim("plant state x0", self.plant.state_dim(), x0.len())?;
        let mut x = Vec::with_capacity(x0.len() + 1);
        x.extend_from_slice(x0);
        x.push(0.0);
        Ok(x)
    }

    /// τ_ext = J(q)ᵀF at state x if the push acts at time t, into `ws.tau`; whether it acts.
    fn external(
        &self,
        ws: &mut PushedWorkspace<M::Workspace>,
        x: &[f64],
        t: f64,
    ) -> Result<bool, SystemError> {
        if !self.push.is_active(t) {
            return Ok(false);
        }
        let model = self.plant.model();
        let n = model.dof();
        model.kinematics_terms(&mut ws.plant.model, &x[..n], &x[n..2 * n], &mut ws.kin)?;
        for (i, tau) in ws.tau.iter_mut().enumerate() {
            *tau = (0..self.push.force.len())
                .map(|r| ws.kin.jacobian[(r, i)] * self.push.force[r])
                .sum();
        }
        Ok(true)
    }
}

impl<M: MechanicalModel> DynamicalSystem for Pushed<M> {
    type Workspace = PushedWorkspace<M::Workspace>;

    fn state_dim(&self) -> usize {
        self.plant.state_dim() + 1
    }

    fn input_dim(&self) -> usize {
        self.plant.input_dim()
    }

    fn workspace(&self) -> Self::Workspace {
        let model = self.plant.model();
        PushedWorkspace {
            plant: self.plant.workspace(),
            kin: KinematicsTerms::zeros(model.output_dim(), model.dof()),
            tau: vec![0.0; model.dof()],
        }
    }

    fn dynamics(
        &self,
        ws: &mut Self::Workspace,
        x: &[f64],
        u: &[f64],
        xdot: &mut [f64],
    ) -> Result<(), SystemError> {
        let nx = self.state_dim();
        SystemError::check_dim("state x", nx, x.len())?;
        SystemError::check_dim("state derivative ẋ", nx, xdot.len())?;
        let c = self.clock_index();
        let (xp, t) = (&x[..c], x[c]);
        let pushed = self.external(ws, xp, t)?;
        let external = pushed.then_some(ws.tau.as_slice());
        self.plant
            .dynamics_with_external(&mut ws.plant, xp, u, external, &mut xdot[..c])?;
        xdot[c] = 1.0;
        Ok(())
    }

    fn constrain(&self, x: &mut [f64]) {
        let c = self.clock_index();
        self.plant.constrain(&mut x[..c]);
    }
}

impl<M: MechanicalModel> PhysicalPlant for Pushed<M> {
    fn dof(&self) -> usize {
        self.plant.dof()
    }

    fn output_dim(&self) -> usize {
        PhysicalPlant::output_dim(&self.plant)
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        self.plant.input_bounds()
    }

    fn output(&self, ws: &mut Self::Workspace, x: &[f64], y: &mut [f64]) -> Result<(), SystemError> {
        SystemError::check_dim("state x", self.state_dim(), x.len())?;
        self.plant.output(&mut ws.plant, &x[..self.clock_index()], y)
    }

    fn mechanical_energy(&self, ws: &mut Self::Workspace, x: &[f64]) -> Result<f64, SystemError> {
        SystemError::check_dim("state x", self.state_dim(), x.len())?;
        self.plant
            .mechanical_energy(&mut ws.plant, &x[..self.clock_index()])
    }
}

/// The generalized force J(q)ᵀF of `push`'s force at configuration `q` (for checks and
/// reports; the plant computes it in its own workspace).
pub fn joint_force<M: MechanicalModel>(
    model: &M,
    push: &PushSettings,
    q: &[f64],
) -> Result<DVector<f64>, SystemError> {
    let n = model.dof();
    push.validate(model.output_dim())?;
    let mut ws = model.workspace();
    let mut kin = KinematicsTerms::zeros(model.output_dim(), n);
    model.kinematics_terms(&mut ws, q, &vec![0.0; n], &mut kin)?;
    Ok(kin.jacobian.transpose() * DVector::from_column_slice(&push.force))
}
