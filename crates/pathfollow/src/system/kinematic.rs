//! Velocity-commanded arms: the plant of an industrial arm that accepts joint velocity
//! (Universal Robots' RTDE `speedj`) or joint position (`servoj`) setpoints instead of
//! torques or voltages.
//!
//! The arm's dynamics (2.2) are hidden behind the robot's own servo loops; what remains
//! of the model `M` is its kinematics y = h(q), J(q) = ∂h/∂q (2.4). The plant's state is
//! x = (q, q̇) as the simulator's sensors expect it (x\[..N\] = q, x\[N..2N\] = q̇), and
//! per joint i, with c_i the velocity the robot's servo aims at,
//!
//! * command: c_i = sat_{v̄_i}(u_i) ([`CommandInterface::Velocity`], u in rad/s), or
//!   c_i = sat_{v̄_i}(k_i (u_i − q_i)) ([`CommandInterface::Position`], u a position
//!   setpoint in rad: the robot's position loop around its velocity loop);
//! * response: q̇_i = c_i ([`VelocityResponse::Ideal`]), or the first-order lag with an
//!   acceleration limit ā_i, q̈_i = sat_{ā_i}((c_i − q̇_i)/τ_i) ([`VelocityResponse::Lag`]:
//!   the robot's velocity loop, and `speedj`'s acceleration argument).
//!
//! sat_b clamps to [−b, b] (b = ∞: no limit): the rate limit |c| ≤ v̄ (the URDF's
//! `velocity`, [`urdf_velocity_limits`], or given bounds) and the acceleration limit.
//!
//! **The ideal response has no velocity state.** Its q̇ = c jumps with every new
//! command, which no continuous state can do, so x\[N..2N\] stays at its initial value
//! (zero from [`KinematicPlant::initial_state`]) and says nothing about the motion. Sense
//! it with [`crate::sim::VelocitySource::FirstOrderDifference`]: with velocity setpoints
//! the applied sat(u) is constant over each period, so (q_k − q_{k−1})/T is exactly the
//! velocity of the previous period; with position setpoints the ideal
//! q̇ = sat(k(u − q)) varies within the period and the difference reads its average. The
//! lag's q̇ is a true state and any velocity source reads it.
//!
//! Joint limits are not enforced (a real robot would stop with a fault); the measures of
//! [`crate::sim::metrics`] count violations.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::el::check_state_input;
use super::urdf::UrdfArm;
use super::{DynamicalSystem, DynamicsTerms, MechanicalModel, PhysicalPlant, SystemError};

/// What a velocity-commanded arm's settings can get wrong. Each variant names the setting.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KinematicError {
    /// A time constant of the velocity lag is not finite and > 0.
    #[error(
        "`{setting}`[{joint}] = {value}: a lag's time constant must be finite and > 0 s (for no lag use the ideal response)"
    )]
    NonPositiveLag {
        /// The setting, e.g. "response.tau".
        setting: &'static str,
        /// The joint.
        joint: usize,
        /// The value found.
        value: f64,
    },
    /// A rate, acceleration or gain limit is not > 0 (or is NaN).
    #[error("`{setting}`[{joint}] = {value}: must be > 0 (+∞ for no limit)")]
    NonPositiveLimit {
        /// The setting, e.g. "velocity_limits".
        setting: &'static str,
        /// The joint.
        joint: usize,
        /// The value found.
        value: f64,
    },
    /// A gain is not finite and > 0.
    #[error("`{setting}`[{joint}] = {value}: a gain must be finite and > 0 (1/s)")]
    NonPositiveGain {
        /// The setting, e.g. "command.gain".
        setting: &'static str,
        /// The joint.
        joint: usize,
        /// The value found.
        value: f64,
    },
    /// A per-joint setting has the wrong number of entries.
    #[error("`{setting}` has {found} entries for an arm with {expected} joints")]
    Dimension {
        /// The setting.
        setting: &'static str,
        /// N.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// Settings that do not go together.
    #[error("`{setting}`: {reason}")]
    Incompatible {
        /// The setting.
        setting: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// The model itself (sizes, limits).
    #[error(transparent)]
    System(#[from] SystemError),
}

/// What the arm's controller accepts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum CommandInterface {
    /// Joint velocities u (rad/s or m/s), as `speedj`: c = sat_v̄(u).
    Velocity,
    /// Joint position setpoints u (rad or m), as `servoj`: the robot's position loop
    /// c = sat_v̄(k (u − q)) with gain k per joint (1/s). Stream them with
    /// [`crate::control::velocity::PositionStreaming`].
    Position {
        /// Position-loop gain k per joint (1/s), > 0.
        gain: Vec<f64>,
    },
}

/// How the joint velocity follows the servo's aim c.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum VelocityResponse {
    /// q̇ = c: no lag, no velocity state (module docs).
    Ideal,
    /// τ q̈ = c − q̇ per joint, with q̈ clamped to the acceleration limits.
    Lag {
        /// τ per joint (s), > 0.
        tau: Vec<f64>,
    },
}

/// The settings of a [`KinematicPlant`]: what a scenario file would give.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct KinematicPlantSettings {
    /// Velocity or position setpoints.
    pub command: CommandInterface,
    /// Ideal or lagged velocity.
    pub response: VelocityResponse,
    /// Rate limits v̄ per joint (rad/s or m/s), > 0, +∞ for none; the velocity
    /// interface's input bounds.
    pub velocity_limits: Vec<f64>,
    /// Acceleration limits ā per joint (rad/s² or m/s²), > 0, +∞ for none; only with a
    /// lag (the ideal response has no acceleration to limit).
    #[serde(default)]
    pub acceleration_limits: Option<Vec<f64>>,
}

impl KinematicPlantSettings {
    /// The velocity interface with the ideal response q̇ = sat_v̄(u).
    pub fn ideal(velocity_limits: Vec<f64>) -> Self {
        KinematicPlantSettings {
            command: CommandInterface::Velocity,
            response: VelocityResponse::Ideal,
            velocity_limits,
            acceleration_limits: None,
        }
    }

    /// The velocity interface with the same lag τ on every joint and optional
    /// acceleration limits.
    pub fn lagged(velocity_limits: Vec<f64>, tau: f64, acceleration_limits: Option<Vec<f64>>) -> Self {
        let n = velocity_limits.len();
        KinematicPlantSettings {
            command: CommandInterface::Velocity,
            response: VelocityResponse::Lag { tau: vec![tau; n] },
            velocity_limits,
            acceleration_limits,
        }
    }
}

/// The URDF's `<limit velocity>` of every joint of `arm`, in the model's joint order
/// (+∞ where the file gives none).
pub fn urdf_velocity_limits(arm: &UrdfArm) -> Vec<f64> {
    arm.joints.iter().map(|j| j.velocity).collect()
}

fn check_len(setting: &'static str, expected: usize, v: &[f64]) -> Result<(), KinematicError> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(KinematicError::Dimension {
            setting,
            expected,
            found: v.len(),
        })
    }
}

/// Limits are > 0 and may be +∞; NaN and ≤ 0 are refused.
fn check_limits(setting: &'static str, v: &[f64]) -> Result<(), KinematicError> {
    match v.iter().position(|x| x.is_nan() || *x <= 0.0) {
        None => Ok(()),
        Some(joint) => Err(KinematicError::NonPositiveLimit {
            setting,
            joint,
            value: v[joint],
        }),
    }
}

/// A velocity-commanded arm (module docs): the model's kinematics, the robot's servo.
#[derive(Debug, Clone)]
pub struct KinematicPlant<M> {
    model: M,
    settings: KinematicPlantSettings,
    /// 1/τ per joint (empty for the ideal response).
    inv_tau: Vec<f64>,
    /// Position-loop gain per joint (empty for the velocity interface).
    gain: Vec<f64>,
    v_max: Vec<f64>,
    a_max: Vec<f64>,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
}

/// Workspace of a [`KinematicPlant`].
#[derive(Debug)]
pub struct KinematicPlantWorkspace<W> {
    /// The model's workspace.
    pub model: W,
    kin: super::KinematicsTerms,
    terms: DynamicsTerms,
}

impl<M: MechanicalModel> KinematicPlant<M> {
    /// The plant of `model` driven as `settings` say. Every per-joint setting must have N
    /// entries; lags, gains and limits must be > 0 (limits may be +∞).
    ///
    /// Input bounds (the simulator's saturation): ±v̄ for velocity setpoints, the model's
    /// joint limits for position setpoints.
    pub fn new(model: M, settings: KinematicPlantSettings) -> Result<Self, KinematicError> {
        let n = model.dof();
        check_len("velocity_limits", n, &settings.velocity_limits)?;
        check_limits("velocity_limits", &settings.velocity_limits)?;
        let a_max = match &settings.acceleration_limits {
            None => vec![f64::INFINITY; n],
            Some(a) => {
                if settings.response == VelocityResponse::Ideal {
                    return Err(KinematicError::Incompatible {
                        setting: "acceleration_limits",
                        reason: "the ideal response q̇ = u has no acceleration to limit: give a lag",
                    });
                }
                check_len("acceleration_limits", n, a)?;
                check_limits("acceleration_limits", a)?;
                a.clone()
            }
        };
        let inv_tau = match &settings.response {
            VelocityResponse::Ideal => Vec::new(),
            VelocityResponse::Lag { tau } => {
                check_len("response.tau", n, tau)?;
                if let Some(joint) = tau.iter().position(|t| !(t.is_finite() && *t > 0.0)) {
                    return Err(KinematicError::NonPositiveLag {
                        setting: "response.tau",
                        joint,
                        value: tau[joint],
                    });
                }
                tau.iter().map(|t| 1.0 / t).collect()
            }
        };
        let limits = model.limits();
        let (gain, u_min, u_max) = match &settings.command {
            CommandInterface::Velocity => (
                Vec::new(),
                settings.velocity_limits.iter().map(|v| -v).collect(),
                settings.velocity_limits.clone(),
            ),
            CommandInterface::Position { gain } => {
                check_len("command.gain", n, gain)?;
                if let Some(joint) = gain.iter().position(|k| !(k.is_finite() && *k > 0.0)) {
                    return Err(KinematicError::NonPositiveGain {
                        setting: "command.gain",
                        joint,
                        value: gain[joint],
                    });
                }
                SystemError::check_dim("joint limits of the model", n, limits.q_min.len())?;
                (gain.clone(), limits.q_min.clone(), limits.q_max.clone())
            }
        };
        Ok(KinematicPlant {
            v_max: settings.velocity_limits.clone(),
            a_max,
            inv_tau,
            gain,
            u_min,
            u_max,
            settings,
            model,
        })
    }

    /// The model (its kinematics are the plant's).
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &KinematicPlantSettings {
        &self.settings
    }

    /// The rate limits v̄.
    pub fn velocity_limits(&self) -> &[f64] {
        &self.v_max
    }

    /// The state (q0, q̇0 = 0): the arm at rest.
    pub fn initial_state(&self, q0: &[f64]) -> Result<Vec<f64>, SystemError> {
        let n = self.model.dof();
        SystemError::check_dim("initial q", n, q0.len())?;
        SystemError::check_finite("initial q", q0)?;
        let mut x = vec![0.0; 2 * n];
        x[..n].copy_from_slice(q0);
        Ok(x)
    }

    /// The velocity the servo aims at for joint i: c_i of the module docs.
    #[inline]
    fn aim(&self, i: usize, q: f64, u: f64) -> f64 {
        let c = if self.gain.is_empty() {
            u
        } else {
            self.gain[i] * (u - q)
        };
        c.clamp(-self.v_max[i], self.v_max[i])
    }
}

impl<M: MechanicalModel> DynamicalSystem for KinematicPlant<M> {
    type Workspace = KinematicPlantWorkspace<M::Workspace>;

    fn state_dim(&self) -> usize {
        2 * self.model.dof()
    }

    fn input_dim(&self) -> usize {
        self.model.dof()
    }

    fn workspace(&self) -> Self::Workspace {
        let n = self.model.dof();
        KinematicPlantWorkspace {
            model: self.model.workspace(),
            kin: super::KinematicsTerms::zeros(self.model.output_dim(), n),
            terms: DynamicsTerms::zeros(n, self.model.input_dim()),
        }
    }

    fn dynamics(
        &self,
        _ws: &mut Self::Workspace,
        x: &[f64],
        u: &[f64],
        xdot: &mut [f64],
    ) -> Result<(), SystemError> {
        let n = self.model.dof();
        check_state_input(x, 2 * n, u, n)?;
        SystemError::check_dim("state derivative ẋ", 2 * n, xdot.len())?;
        let (q, qd) = x.split_at(n);
        let (dq, dqd) = xdot.split_at_mut(n);
        if self.inv_tau.is_empty() {
            for i in 0..n {
                dq[i] = self.aim(i, q[i], u[i]);
                dqd[i] = 0.0;
            }
        } else {
            for i in 0..n {
                dq[i] = qd[i];
                let acc = (self.aim(i, q[i], u[i]) - qd[i]) * self.inv_tau[i];
                dqd[i] = acc.clamp(-self.a_max[i], self.a_max[i]);
            }
        }
        Ok(())
    }
}

impl<M: MechanicalModel> PhysicalPlant for KinematicPlant<M> {
    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn output_dim(&self) -> usize {
        self.model.output_dim()
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        (&self.u_min, &self.u_max)
    }

    fn output(&self, ws: &mut Self::Workspace, x: &[f64], y: &mut [f64]) -> Result<(), SystemError> {
        let n = self.model.dof();
        SystemError::check_dim("state x", 2 * n, x.len())?;
        SystemError::check_dim("output y", self.model.output_dim(), y.len())?;
        self.model
            .output_into(&mut ws.model, &mut ws.kin, &x[..n], &x[n..2 * n], y)
    }

    /// The arm's ½q̇ᵀM(q)q̇ + 𝒫(q) from the model's inertia and gravity. The robot's servo
    /// supplies whatever work the commands need, so nothing conserves it here.
    fn mechanical_energy(&self, ws: &mut Self::Workspace, x: &[f64]) -> Result<f64, SystemError> {
        let n = self.model.dof();
        SystemError::check_dim("state x", 2 * n, x.len())?;
        self.model
            .total_energy(&mut ws.model, &mut ws.terms, &x[..n], &x[n..2 * n])
    }
}
