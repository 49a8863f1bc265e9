//! The record of a run: one row per control step, stored column-block-wise in flat
//! vectors reserved up front so that logging allocates nothing during the loop.

use serde::{Deserialize, Serialize};

use super::IntegratorStats;

/// Every control step of a run: time, true state and output, measurement, commanded and
/// applied input, and the controller's channels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Log {
    /// State dimension n.
    pub state_dim: usize,
    /// Joints N.
    pub dof: usize,
    /// Output dimension P.
    pub output_dim: usize,
    /// Input dimension m.
    pub input_dim: usize,
    /// Channel names declared by the controller.
    pub channels: Vec<String>,
    /// t_k.
    pub time: Vec<f64>,
    /// x(t_k), n per step.
    pub state: Vec<f64>,
    /// y(t_k) = h(q(t_k)) true, P per step.
    pub output: Vec<f64>,
    /// Measured q, N per step.
    pub measured_q: Vec<f64>,
    /// Estimated q̇, N per step.
    pub measured_qdot: Vec<f64>,
    /// The controller's u (before saturation), m per step.
    pub command: Vec<f64>,
    /// The applied (saturated) u, m per step.
    pub input: Vec<f64>,
    /// Channel values, channels.len() per step.
    pub report: Vec<f64>,
    /// Per input, the number of steps it was saturated.
    pub saturated_count: Vec<usize>,
    /// Number of steps with at least one saturated input.
    pub saturated_steps: usize,
    /// Time and state after the last step.
    pub final_time: f64,
    /// The state after the last step.
    pub final_state: Vec<f64>,
    /// Integrator work over the run.
    pub integrator: IntegratorStats,
}

impl Log {
    /// An empty log with room for `steps` rows.
    pub fn with_capacity(
        steps: usize,
        state_dim: usize,
        dof: usize,
        output_dim: usize,
        input_dim: usize,
        channels: Vec<String>,
    ) -> Self {
        let c = channels.len();
        Log {
            state_dim,
            dof,
            output_dim,
            input_dim,
            time: Vec::with_capacity(steps),
            state: Vec::with_capacity(steps * state_dim),
            output: Vec::with_capacity(steps * output_dim),
            measured_q: Vec::with_capacity(steps * dof),
            measured_qdot: Vec::with_capacity(steps * dof),
            command: Vec::with_capacity(steps * input_dim),
            input: Vec::with_capacity(steps * input_dim),
            report: Vec::with_capacity(steps * c),
            channels,
            saturated_count: vec![0; input_dim],
            saturated_steps: 0,
            final_time: 0.0,
            final_state: vec![0.0; state_dim],
            integrator: IntegratorStats::default(),
        }
    }

    /// Number of logged steps.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether nothing was logged.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    fn row(v: &[f64], width: usize, k: usize) -> &[f64] {
        &v[k * width..(k + 1) * width]
    }

    /// x(t_k).
    pub fn state(&self, k: usize) -> &[f64] {
        Self::row(&self.state, self.state_dim, k)
    }

    /// y(t_k).
    pub fn output(&self, k: usize) -> &[f64] {
        Self::row(&self.output, self.output_dim, k)
    }

    /// The applied input of step k.
    pub fn input(&self, k: usize) -> &[f64] {
        Self::row(&self.input, self.input_dim, k)
    }

    /// The commanded input of step k.
    pub fn command(&self, k: usize) -> &[f64] {
        Self::row(&self.command, self.input_dim, k)
    }

    /// The measured q of step k.
    pub fn measured_q(&self, k: usize) -> &[f64] {
        Self::row(&self.measured_q, self.dof, k)
    }

    /// The estimated q̇ of step k.
    pub fn measured_qdot(&self, k: usize) -> &[f64] {
        Self::row(&self.measured_qdot, self.dof, k)
    }

    /// The channel values of step k.
    pub fn report(&self, k: usize) -> &[f64] {
        Self::row(&self.report, self.channels.len(), k)
    }

    /// The time series of the channel called `name`.
    pub fn channel(&self, name: &str) -> Option<Vec<f64>> {
        let c = self.channels.iter().position(|n| n == name)?;
        let w = self.channels.len();
        Some((0..self.len()).map(|k| self.report[k * w + c]).collect())
    }

    /// The fraction of steps with a saturated input (SPEC-NOTES §5).
    pub fn saturated_fraction(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            self.saturated_steps as f64 / self.len() as f64
        }
    }
}
