//! Position streaming (`servoj`): a velocity-level controller's command integrated into
//! joint position setpoints,
//!
//! q_cmd(t_{k+1}) = q_cmd(t_k) + T u_k,   q_cmd(t_0) = q(t_0) measured,
//!
//! sent every period T to a robot that follows positions
//! ([`crate::system::kinematic::CommandInterface::Position`]). The setpoints are clamped
//! to the joint limits (a robot refuses a setpoint outside them), which also keeps them
//! from running away while the arm lags behind.
//!
//! **The robot's position loop is inside the path-following loop.** With the position
//! gain K_p and the velocity lag τ of the plant, q̇ = K_p/(τs² + s + K_p)·u, and each
//! transversal axis of [`super::VelocityFollower`] (gains k, k_i) closes, linearized, to
//!
//! τs⁴ + s³ + K_p s² + K_p k s + K_p k_i,
//!
//! Hurwitz (Routh) iff k < 1/τ and K_p(1 − τk)k > k_i. With τ = 30 ms, k = 20 /s and
//! k_i = 100 /s² that asks K_p > 12.5 /s; the UR5 test runs show a loop at K_p = 10 /s
//! that never settles and one at 20 /s that does (`tests/velocity_control.rs`). The
//! criterion is linear: a stiff position loop whose acceleration saturates can still be
//! lost (the UR5 at K_p = 50 /s with a 5 rad/s² limit diverges; with 20 rad/s² it does not).

use crate::control::error::ControlError;
use crate::sim::{Controller, ControllerError, Measurement};

/// Wraps a velocity controller `C` (e.g. [`super::VelocityFollower`]) into a position
/// streamer: its `step` writes q_cmd(t_{k+1}) instead of u_k. Channels are the inner
/// controller's. Allocates nothing per step.
#[derive(Debug, Clone)]
pub struct PositionStreaming<C> {
    /// The velocity controller.
    pub inner: C,
    period: f64,
    q_min: Vec<f64>,
    q_max: Vec<f64>,
    setpoint: Vec<f64>,
    velocity: Vec<f64>,
    previous_time: Option<f64>,
}

impl<C> PositionStreaming<C> {
    /// Streams `inner`'s velocities every `period` seconds (> 0) to a robot with joint
    /// limits `q_min`, `q_max` (N each; infinite for none).
    pub fn new(inner: C, period: f64, q_min: &[f64], q_max: &[f64]) -> Result<Self, ControlError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(ControlError::InvalidSetting {
                name: "streaming.period",
                reason: format!("the streaming period must be finite and > 0 s, got {period}"),
            });
        }
        if q_min.len() != q_max.len() {
            return Err(ControlError::DimensionMismatch {
                what: "streaming joint limits (q_max)",
                expected: q_min.len(),
                found: q_max.len(),
            });
        }
        if let Some(i) =
            (0..q_min.len()).find(|&i| q_min[i].is_nan() || q_max[i].is_nan() || q_min[i] > q_max[i])
        {
            return Err(ControlError::InvalidSetting {
                name: "streaming joint limits",
                reason: format!("joint {i}: [{}, {}] is not a range", q_min[i], q_max[i]),
            });
        }
        let n = q_min.len();
        Ok(PositionStreaming {
            inner,
            period,
            q_min: q_min.to_vec(),
            q_max: q_max.to_vec(),
            setpoint: vec![0.0; n],
            velocity: vec![0.0; n],
            previous_time: None,
        })
    }

    /// The last setpoint sent, q_cmd(t_{k+1}).
    pub fn setpoint(&self) -> &[f64] {
        &self.setpoint
    }

    /// The last velocity the inner controller commanded, u_k.
    pub fn velocity(&self) -> &[f64] {
        &self.velocity
    }

    /// Forgets the stream: the next step starts again from the measured position.
    pub fn reset(&mut self) {
        self.previous_time = None;
    }
}

impl<C: Controller> Controller for PositionStreaming<C> {
    fn channels(&self) -> Vec<String> {
        self.inner.channels()
    }

    fn step(&mut self, t: f64, meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        let n = self.setpoint.len();
        if meas.q.len() != n || u.len() != n {
            return Err(format!(
                "position streaming for {n} joints got {} measured joints and {} inputs",
                meas.q.len(),
                u.len()
            )
            .into());
        }
        // A new run (time not advancing) starts the stream at the arm's position.
        if self.previous_time.is_none_or(|t0| t <= t0) {
            self.setpoint.copy_from_slice(meas.q.as_slice());
        }
        self.previous_time = Some(t);
        self.inner.step(t, meas, &mut self.velocity)?;
        for i in 0..n {
            self.setpoint[i] =
                (self.setpoint[i] + self.period * self.velocity[i]).clamp(self.q_min[i], self.q_max[i]);
        }
        u.copy_from_slice(&self.setpoint);
        Ok(())
    }

    fn report(&self, out: &mut [f64]) {
        self.inner.report(out)
    }
}
