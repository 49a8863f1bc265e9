//! The controller interface of the sampled-data loop, and two trivial controllers for
//! tests: a constant input and a joint PD.

use super::{ControllerError, Measurement};

/// A discrete-time controller: once per control period it maps a measurement to an
/// input, and reports named channels for the log. The path-following controller, the
/// PID baseline and user controllers all plug in here.
pub trait Controller {
    /// The names of the channels [`Controller::report`] fills, declared once before a
    /// run (e.g. "eta1", "xi1_0", "projection_iterations").
    fn channels(&self) -> Vec<String> {
        Vec::new()
    }

    /// Computes the input u (length m) at time t from the measurement. Must not
    /// allocate in a real-time build.
    fn step(&mut self, t: f64, meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError>;

    /// Writes the current values of the declared channels (length = channels().len()).
    fn report(&self, _out: &mut [f64]) {}
}

/// u = constant.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstantInput {
    /// The input.
    pub u: Vec<f64>,
}

impl Controller for ConstantInput {
    fn step(&mut self, _t: f64, _meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        u.copy_from_slice(&self.u);
        Ok(())
    }
}

/// u_i = K_P,i (q_ref,i − q_i) − K_D,i q̇_i (one input per joint). Reports the position
/// error of every joint as channels "e0", "e1", ….
#[derive(Debug, Clone, PartialEq)]
pub struct JointPd {
    /// Proportional gains.
    pub kp: Vec<f64>,
    /// Derivative gains.
    pub kd: Vec<f64>,
    /// Set point.
    pub q_ref: Vec<f64>,
    error: Vec<f64>,
}

impl JointPd {
    /// A PD with the given gains and set point (all of length N).
    pub fn new(kp: Vec<f64>, kd: Vec<f64>, q_ref: Vec<f64>) -> Self {
        let n = q_ref.len();
        JointPd {
            kp,
            kd,
            q_ref,
            error: vec![0.0; n],
        }
    }
}

impl Controller for JointPd {
    fn channels(&self) -> Vec<String> {
        (0..self.q_ref.len()).map(|i| format!("e{i}")).collect()
    }

    fn step(&mut self, _t: f64, meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        if u.len() != self.q_ref.len() || meas.q.len() != self.q_ref.len() {
            return Err(format!(
                "JointPd has {} joints, got {} inputs and {} measured joints",
                self.q_ref.len(),
                u.len(),
                meas.q.len()
            )
            .into());
        }
        for i in 0..u.len() {
            self.error[i] = self.q_ref[i] - meas.q[i];
            u[i] = self.kp[i] * self.error[i] - self.kd[i] * meas.qdot[i];
        }
        Ok(())
    }

    fn report(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.error);
    }
}

/// Wraps a controller and records the wall-clock time of every `step` (for the compute
/// time measure of SPEC-NOTES §5). Reserve room for the run's steps up front so that
/// recording allocates nothing.
#[derive(Debug, Clone)]
pub struct Timed<C> {
    /// The controller.
    pub inner: C,
    /// Seconds per step, in order.
    pub times: Vec<f64>,
}

impl<C> Timed<C> {
    /// Wraps `inner` with room for `steps` timings.
    pub fn new(inner: C, steps: usize) -> Self {
        Timed {
            inner,
            times: Vec::with_capacity(steps),
        }
    }
}

impl<C: Controller> Controller for Timed<C> {
    fn channels(&self) -> Vec<String> {
        self.inner.channels()
    }

    fn step(&mut self, t: f64, meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        let start = std::time::Instant::now();
        let r = self.inner.step(t, meas, u);
        self.times.push(start.elapsed().as_secs_f64());
        r
    }

    fn report(&self, out: &mut [f64]) {
        self.inner.report(out)
    }
}
