//! The plant of a mobile manipulator with a realistic base: any arm plant (e.g. the
//! scaled arm with friction and deadband of [`crate::system::uncertainty::Plant`]) on a
//! vehicle whose own velocity loop lags, whose wheels saturate and whose steering hits
//! its stops. The controller never sees it (SPEC-NOTES §3); odometry noise is a sensor
//! matter ([`crate::sim::SensorConfig`] noise on the base slots).
//!
//! State: the model's layout x = (q, x_b, θ, σ | q̇, γ_b, 0) followed by the arm plant's
//! extra states and, with a lag, the commanded base velocity γ_cmd:
//!
//! γ̇_cmd = ργ_cmd + u_b (the dynamic extension (5.1), run by the controller's computer),
//! τ γ̇_b = s(σ, γ_cmd)·γ_cmd − γ_b (the base's velocity loop, first order),
//!
//! with s ∈ (0, 1] the uniform scaling that keeps every wheel within its speed limit
//! ([`Vehicle::speed_scale`]). Without a lag γ_b itself obeys (5.1) and the kinematics
//! use s(σ, γ_b)·γ_b. Steering: σ̇ = γ_s except against a stop.

use nalgebra::{DVector, Vector2};
use serde::{Deserialize, Serialize};

use super::{MobileLayout, MobileManipulator, MobileSettings, world_output};
use crate::system::vehicle::Vehicle;
use crate::system::{DynamicalSystem, MechanicalModel, PhysicalPlant, SystemError};

/// What the real base adds to the kinematic model (2.8)–(2.9), (5.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseEffects {
    /// Time constants τ (s) of the base's velocity loop, one per γ_b component; None: the
    /// base follows its command instantly.
    pub lag: Option<Vec<f64>>,
    /// Scale the base velocity down to the wheel-speed and body-velocity limits.
    pub wheel_limits: bool,
    /// Stop the steering at its limits (σ̇ = 0 against a stop).
    pub steering_stops: bool,
}

impl BaseEffects {
    /// None: the plant's base is the model's.
    pub fn none() -> Self {
        BaseEffects {
            lag: None,
            wheel_limits: false,
            steering_stops: false,
        }
    }
}

/// A mobile manipulator plant: arm plant `P` on the model's vehicle, with [`BaseEffects`].
#[derive(Debug, Clone)]
pub struct MobilePlant<P> {
    arm: P,
    vehicle: Vehicle,
    settings: MobileSettings,
    effects: BaseEffects,
    layout: MobileLayout,
    arm_extra: usize,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
    steer_min: Vec<f64>,
    steer_max: Vec<f64>,
}

/// Workspace of a [`MobilePlant`].
#[derive(Debug)]
pub struct MobilePlantWorkspace<W> {
    /// The arm plant's workspace.
    pub arm: W,
    x_arm: Vec<f64>,
    xdot_arm: Vec<f64>,
    h: DVector<f64>,
}

impl<P: PhysicalPlant> MobilePlant<P> {
    /// The arm plant `arm` (same joints and inputs as the model's arm, x = (q, q̇, extra))
    /// on the vehicle, extension and mounting of `model`, with `effects`.
    pub fn new<A: MechanicalModel>(
        arm: P,
        model: &MobileManipulator<A>,
        effects: BaseEffects,
    ) -> Result<Self, SystemError> {
        let layout = model.layout();
        let n = layout.dof;
        SystemError::check_dim("arm plant joints", n, arm.dof())?;
        SystemError::check_dim("arm plant inputs", model.arm().input_dim(), arm.input_dim())?;
        SystemError::check_dim("arm plant outputs", model.arm().output_dim(), arm.output_dim())?;
        if let Some(lag) = &effects.lag {
            SystemError::check_dim("base lag", layout.mobility, lag.len())?;
            for &t in lag {
                SystemError::check_positive("base lag", t)?;
            }
        }
        let limits = model.limits();
        let s = layout.steering();
        Ok(MobilePlant {
            arm_extra: arm.state_dim() - 2 * n,
            vehicle: model.vehicle().clone(),
            settings: model.settings().clone(),
            u_min: limits.u_min.clone(),
            u_max: limits.u_max.clone(),
            steer_min: limits.q_min[s..s + layout.steerability].to_vec(),
            steer_max: limits.q_max[s..s + layout.steerability].to_vec(),
            arm,
            effects,
            layout,
        })
    }

    /// The arm plant.
    pub fn arm(&self) -> &P {
        &self.arm
    }

    /// The base effects.
    pub fn effects(&self) -> &BaseEffects {
        &self.effects
    }

    /// The plant state for a model state x0 (arm extra states zero, γ_cmd = γ_b).
    pub fn initial_state(&self, x0: &[f64]) -> Result<Vec<f64>, SystemError> {
        let l = self.layout;
        SystemError::check_dim("initial model state", l.state_dim(), x0.len())?;
        let mut x = x0.to_vec();
        x.extend(std::iter::repeat_n(0.0, self.arm_extra));
        if self.effects.lag.is_some() {
            let bv = l.base_velocity();
            x.extend_from_slice(&x0[bv..bv + l.mobility]);
        }
        Ok(x)
    }

    fn gather(&self, ws: &mut MobilePlantWorkspace<P::Workspace>, x: &[f64]) {
        let l = self.layout;
        let n = l.dof;
        let jv = l.joint_velocity();
        ws.x_arm[..n].copy_from_slice(&x[..n]);
        ws.x_arm[n..2 * n].copy_from_slice(&x[jv..jv + n]);
        let e = l.state_dim();
        ws.x_arm[2 * n..].copy_from_slice(&x[e..e + self.arm_extra]);
    }
}

impl<P: PhysicalPlant> DynamicalSystem for MobilePlant<P> {
    type Workspace = MobilePlantWorkspace<P::Workspace>;

    fn state_dim(&self) -> usize {
        self.layout.state_dim()
            + self.arm_extra
            + if self.effects.lag.is_some() {
                self.layout.mobility
            } else {
                0
            }
    }

    fn input_dim(&self) -> usize {
        self.u_min.len()
    }

    fn workspace(&self) -> Self::Workspace {
        let na = self.arm.state_dim();
        MobilePlantWorkspace {
            arm: self.arm.workspace(),
            x_arm: vec![0.0; na],
            xdot_arm: vec![0.0; na],
            h: DVector::zeros(self.arm.output_dim()),
        }
    }

    fn dynamics(
        &self,
        ws: &mut Self::Workspace,
        x: &[f64],
        u: &[f64],
        xdot: &mut [f64],
    ) -> Result<(), SystemError> {
        let l = self.layout;
        let nx = self.state_dim();
        SystemError::check_dim("state x", nx, x.len())?;
        SystemError::check_dim("input u", self.input_dim(), u.len())?;
        SystemError::check_dim("state derivative ẋ", nx, xdot.len())?;
        let n = l.dof;
        let m_arm = self.arm.input_dim();
        self.gather(ws, x);
        self.arm
            .dynamics(&mut ws.arm, &ws.x_arm, &u[..m_arm], &mut ws.xdot_arm)?;
        xdot.fill(0.0);
        let jv = l.joint_velocity();
        xdot[..n].copy_from_slice(&ws.xdot_arm[..n]);
        xdot[jv..jv + n].copy_from_slice(&ws.xdot_arm[n..2 * n]);
        let e = l.state_dim();
        xdot[e..e + self.arm_extra].copy_from_slice(&ws.xdot_arm[2 * n..]);
        let (db, ds) = (l.mobility, l.steerability);
        let st = l.steering();
        let steer = &x[st..st + ds];
        let bv = l.base_velocity();
        let rho = self.settings.rho;
        let mut gamma = [0.0; 3];
        gamma[..db].copy_from_slice(&x[bv..bv + db]);
        match &self.effects.lag {
            None => {
                for j in 0..db {
                    xdot[bv + j] = rho * gamma[j] + u[m_arm + j];
                }
                if self.effects.wheel_limits {
                    let s = self.vehicle.speed_scale(steer, &gamma[..db]);
                    gamma.iter_mut().for_each(|g| *g *= s);
                }
            }
            Some(tau) => {
                let c = e + self.arm_extra;
                let cmd = &x[c..c + db];
                let s = if self.effects.wheel_limits {
                    self.vehicle.speed_scale(steer, cmd)
                } else {
                    1.0
                };
                for j in 0..db {
                    xdot[c + j] = rho * cmd[j] + u[m_arm + j];
                    xdot[bv + j] = (s * cmd[j] - gamma[j]) / tau[j];
                }
            }
        }
        let nu = self.vehicle.twist(steer, &gamma[..db]);
        let (sn, cs) = x[l.heading()].sin_cos();
        let v = Vector2::new(cs * nu[0] - sn * nu[1], sn * nu[0] + cs * nu[1]);
        xdot[l.base()] = v[0];
        xdot[l.base() + 1] = v[1];
        xdot[l.heading()] = nu[2];
        for j in 0..ds {
            let mut rate = u[m_arm + db + j];
            if self.effects.steering_stops
                && ((steer[j] >= self.steer_max[j] && rate > 0.0)
                    || (steer[j] <= self.steer_min[j] && rate < 0.0))
            {
                rate = 0.0;
            }
            xdot[st + j] = rate;
        }
        Ok(())
    }

    /// With [`BaseEffects::steering_stops`] the steering angle is held at its stop: the
    /// dynamics only zero a rate against the stop, so a step that reaches it would
    /// otherwise overshoot by up to h·γ_s. The arm plant's coordinates are left alone (no
    /// arm plant has mechanical stops).
    fn constrain(&self, x: &mut [f64]) {
        if !self.effects.steering_stops {
            return;
        }
        let st = self.layout.steering();
        for j in 0..self.layout.steerability {
            x[st + j] = x[st + j].clamp(self.steer_min[j], self.steer_max[j]);
        }
    }
}

impl<P: PhysicalPlant> PhysicalPlant for MobilePlant<P> {
    fn dof(&self) -> usize {
        self.layout.config_dim()
    }

    fn output_dim(&self) -> usize {
        self.settings.p
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        (&self.u_min, &self.u_max)
    }

    fn output(&self, ws: &mut Self::Workspace, x: &[f64], y: &mut [f64]) -> Result<(), SystemError> {
        SystemError::check_dim("state x", self.state_dim(), x.len())?;
        SystemError::check_dim("output y", self.settings.p, y.len())?;
        self.gather(ws, x);
        self.arm.output(&mut ws.arm, &ws.x_arm, ws.h.as_mut_slice())?;
        let b = self.layout.base();
        world_output(&self.settings, ws.h.as_slice(), &x[b..b + 3], y);
        Ok(())
    }

    fn mechanical_energy(&self, ws: &mut Self::Workspace, x: &[f64]) -> Result<f64, SystemError> {
        SystemError::check_dim("state x", self.state_dim(), x.len())?;
        self.gather(ws, x);
        self.arm.mechanical_energy(&mut ws.arm, &ws.x_arm)
    }
}
