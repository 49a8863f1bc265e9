//! The measurement chain of §3.3 and §4.3.3: encoders (rotary on the joint, or on a
//! linear actuator's extension d_i read back through the inverse of (2.6)),
//! quantization, additive noise, and velocities by first-order differences
//! q̇_k ≈ (q_k − q_{k−1}) / T.
//!
//! Analytic bounds the tests check: rounding to a resolution r errs by at most r/2 in
//! the sensed quantity, so by at most r / (2 min|l'|) in q for a linear actuator; the
//! first-order difference errs by at most T/2 · max|q̈| + (quantization error)·2/T.

use nalgebra::DVector;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use super::SimError;
use crate::system::params::{CPM_ACTUATOR_ENCODER_RESOLUTION, CPM_WAIST_ENCODER_RESOLUTION};
use crate::system::{ActuatorGeometry, ArmModel, Transmission};

/// What one joint's sensor reads.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum JointSensor {
    /// The joint coordinate itself, unquantized (noise still applies).
    Exact,
    /// A rotary (or linear) encoder on the joint coordinate with the given resolution.
    Encoder {
        /// Resolution (rad or m per count).
        resolution: f64,
    },
    /// An encoder on a linear actuator's extension d = l(q) (2.6); q is recovered by
    /// the inverse map l⁻¹ (§3.3: "the inverse mapping of (2.6) is used").
    ActuatorEncoder {
        /// The actuator's mounting triangle.
        geometry: ActuatorGeometry,
        /// Resolution of d (m per count).
        resolution: f64,
    },
}

/// How velocities are obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum VelocitySource {
    /// The true q̇ (plus noise on q̇ if configured): an ideal observer.
    Exact,
    /// (q_k − q_{k−1}) / T from the measured positions, as the CPM does. The first
    /// sample has no predecessor and reports zero velocity (the arm starts at rest in
    /// every scenario; a moving start should use `Exact`).
    FirstOrderDifference,
}

/// The sensor configuration of a plant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorConfig {
    /// One sensor per joint.
    pub joints: Vec<JointSensor>,
    /// Velocity source.
    pub velocity: VelocitySource,
    /// Standard deviation of Gaussian noise on each sensed quantity (rad or m, before
    /// quantization so readings stay on the encoder grid); empty for none.
    pub position_noise: Vec<f64>,
    /// Standard deviation of Gaussian noise on each exact velocity (only with
    /// [`VelocitySource::Exact`]); empty for none.
    pub velocity_noise: Vec<f64>,
    /// Seed of the noise (ChaCha8).
    pub seed: u64,
}

impl SensorConfig {
    /// Perfect sensors for `dof` joints.
    pub fn exact(dof: usize) -> Self {
        SensorConfig {
            joints: vec![JointSensor::Exact; dof],
            velocity: VelocitySource::Exact,
            position_noise: Vec::new(),
            velocity_noise: Vec::new(),
            seed: 0,
        }
    }

    /// Encoders as on the CPM (§4.3.3) for an arm: joints driven by linear actuators get
    /// an actuator encoder of resolution 4.2e-5 inch, the others a joint encoder of
    /// 1.3e-5 rad; velocities by first-order differences.
    pub fn cpm_encoders(arm: &ArmModel) -> Self {
        let joints = arm
            .transmissions()
            .iter()
            .map(|t| match t {
                Transmission::LinearActuator { geometry, .. } => JointSensor::ActuatorEncoder {
                    geometry: *geometry,
                    resolution: CPM_ACTUATOR_ENCODER_RESOLUTION,
                },
                _ => JointSensor::Encoder {
                    resolution: CPM_WAIST_ENCODER_RESOLUTION,
                },
            })
            .collect();
        SensorConfig {
            joints,
            velocity: VelocitySource::FirstOrderDifference,
            position_noise: Vec::new(),
            velocity_noise: Vec::new(),
            seed: 0,
        }
    }

    fn validate(&self) -> Result<(), SimError> {
        let n = self.joints.len();
        for (name, v) in [
            ("sensors.position_noise", &self.position_noise),
            ("sensors.velocity_noise", &self.velocity_noise),
        ] {
            if !v.is_empty() && v.len() != n {
                return Err(SimError::InvalidConfig {
                    name,
                    reason: format!("has {} entries for {n} joints", v.len()),
                });
            }
            if let Some(s) = v.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
                return Err(SimError::InvalidConfig {
                    name,
                    reason: format!("standard deviations must be finite and ≥ 0, got {s}"),
                });
            }
        }
        for (i, j) in self.joints.iter().enumerate() {
            let r = match j {
                JointSensor::Exact => continue,
                JointSensor::Encoder { resolution } => *resolution,
                JointSensor::ActuatorEncoder { resolution, .. } => *resolution,
            };
            if !(r > 0.0 && r.is_finite()) {
                return Err(SimError::InvalidConfig {
                    name: "sensors.joints.resolution",
                    reason: format!("joint {i}: resolution must be finite and > 0, got {r}"),
                });
            }
        }
        Ok(())
    }
}

/// What the controller receives each control period.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    /// Sample time (s).
    pub t: f64,
    /// Measured configuration q.
    pub q: DVector<f64>,
    /// Estimated velocity q̇.
    pub qdot: DVector<f64>,
}

impl Measurement {
    /// Zeros for `dof` joints.
    pub fn zeros(dof: usize) -> Self {
        Measurement {
            t: 0.0,
            q: DVector::zeros(dof),
            qdot: DVector::zeros(dof),
        }
    }

    /// The state estimate x̂ = (q, q̇) of an Euler–Lagrange model, into `x` (length 2N).
    pub fn write_state(&self, x: &mut [f64]) {
        let n = self.q.len();
        x[..n].copy_from_slice(self.q.as_slice());
        x[n..2 * n].copy_from_slice(self.qdot.as_slice());
    }
}

/// The sensors with their state (the previous sample, the noise generator).
#[derive(Debug, Clone)]
pub struct Sensors {
    config: SensorConfig,
    period: f64,
    rng: ChaCha8Rng,
    previous: DVector<f64>,
    has_previous: bool,
}

fn round_to(x: f64, r: f64) -> f64 {
    (x / r).round() * r
}

fn noise(rng: &mut ChaCha8Rng, std: &[f64], i: usize) -> f64 {
    match std.get(i) {
        Some(&s) if s > 0.0 => Normal::new(0.0, s).map_or(0.0, |d| d.sample(rng)),
        _ => 0.0,
    }
}

impl Sensors {
    /// Sensors sampled every `period` seconds.
    pub fn new(config: SensorConfig, period: f64) -> Result<Self, SimError> {
        config.validate()?;
        if !(period > 0.0 && period.is_finite()) {
            return Err(SimError::InvalidConfig {
                name: "control_period",
                reason: format!("must be finite and > 0, got {period}"),
            });
        }
        let n = config.joints.len();
        let rng = ChaCha8Rng::seed_from_u64(config.seed);
        Ok(Sensors {
            config,
            period,
            rng,
            previous: DVector::zeros(n),
            has_previous: false,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SensorConfig {
        &self.config
    }

    /// Forgets the previous sample (a new run).
    pub fn reset(&mut self) {
        self.has_previous = false;
        self.rng = ChaCha8Rng::seed_from_u64(self.config.seed);
    }

    /// The measured value of joint `i` at true position `q`.
    fn read_joint(&mut self, i: usize, q: f64) -> f64 {
        let n = noise(&mut self.rng, &self.config.position_noise, i);
        match self.config.joints[i] {
            JointSensor::Exact => q + n,
            JointSensor::Encoder { resolution } => round_to(q + n, resolution),
            JointSensor::ActuatorEncoder { geometry, resolution } => {
                let d = geometry.extension(q).d + n;
                geometry.joint_angle(round_to(d, resolution))
            }
        }
    }

    /// Samples the sensors at time t for the true (q, q̇); writes `out`.
    pub fn measure(&mut self, t: f64, q: &[f64], qd: &[f64], out: &mut Measurement) {
        let n = self.config.joints.len();
        out.t = t;
        for i in 0..n {
            out.q[i] = self.read_joint(i, q[i]);
        }
        match self.config.velocity {
            VelocitySource::Exact => {
                for i in 0..n {
                    out.qdot[i] = qd[i] + noise(&mut self.rng, &self.config.velocity_noise, i);
                }
            }
            VelocitySource::FirstOrderDifference => {
                for i in 0..n {
                    out.qdot[i] = if self.has_previous {
                        (out.q[i] - self.previous[i]) / self.period
                    } else {
                        0.0
                    };
                }
            }
        }
        self.previous.copy_from(&out.q);
        self.has_previous = true;
    }
}
