//! The sampled-data loop: every control period T the sensors sample the plant, the
//! controller computes u, u is saturated to the plant's input limits and held (zero-order
//! hold) while the plant is integrated over [t_k, t_k + T].

use serde::{Deserialize, Serialize};

use super::{
    Controller, Integrator, IntegratorConfig, Interrupt, Log, Measurement, SensorConfig, Sensors, SimError,
};
use crate::system::PhysicalPlant;
use crate::system::params::CPM_CONTROL_PERIOD;

/// Loop settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// Control period T (s): 0.02 by default (§4.3.3).
    pub control_period: f64,
    /// Plant integrator.
    pub integrator: IntegratorConfig,
    /// Whether inputs are clamped to the plant's bounds (counted either way).
    pub saturate: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            control_period: CPM_CONTROL_PERIOD,
            integrator: IntegratorConfig::default(),
            saturate: true,
        }
    }
}

/// A plant with its workspace, integrator and sensors, ready to run controllers.
pub struct Simulator<P: PhysicalPlant> {
    plant: P,
    ws: P::Workspace,
    integrator: Integrator,
    sensors: Sensors,
    config: SimConfig,
    meas: Measurement,
    x: Vec<f64>,
    y: Vec<f64>,
    u_cmd: Vec<f64>,
    u: Vec<f64>,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
    report: Vec<f64>,
}

impl<P: PhysicalPlant> Simulator<P> {
    /// Allocates every buffer of the loop.
    pub fn new(plant: P, sensors: SensorConfig, config: SimConfig) -> Result<Self, SimError> {
        if sensors.joints.len() != plant.dof() {
            return Err(SimError::InvalidConfig {
                name: "sensors.joints",
                reason: format!(
                    "{} sensors for a plant with {} joints",
                    sensors.joints.len(),
                    plant.dof()
                ),
            });
        }
        let integrator = Integrator::new(config.integrator, plant.state_dim())?;
        let sensors = Sensors::new(sensors, config.control_period)?;
        let ws = plant.workspace();
        let (lo, hi) = plant.input_bounds();
        let (u_min, u_max) = (lo.to_vec(), hi.to_vec());
        Ok(Simulator {
            u_min,
            u_max,
            meas: Measurement::zeros(plant.dof()),
            x: vec![0.0; plant.state_dim()],
            y: vec![0.0; plant.output_dim()],
            u_cmd: vec![0.0; plant.input_dim()],
            u: vec![0.0; plant.input_dim()],
            report: Vec::new(),
            ws,
            integrator,
            sensors,
            config,
            plant,
        })
    }

    /// The plant.
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// The number of control steps in `duration` seconds.
    pub fn steps_for(&self, duration: f64) -> usize {
        (duration / self.config.control_period - 1e-9).ceil().max(0.0) as usize
    }

    /// Runs `controller` from state `x0` for `duration` seconds; returns the log.
    pub fn run<C: Controller>(
        &mut self,
        controller: &mut C,
        x0: &[f64],
        duration: f64,
    ) -> Result<Log, SimError> {
        if !(duration >= 0.0 && duration.is_finite()) {
            return Err(SimError::InvalidConfig {
                name: "duration",
                reason: format!("must be finite and ≥ 0, got {duration}"),
            });
        }
        let steps = self.steps_for(duration);
        let mut log = Log::with_capacity(
            steps,
            self.plant.state_dim(),
            self.plant.dof(),
            self.plant.output_dim(),
            self.plant.input_dim(),
            controller.channels(),
        );
        self.run_into(controller, x0, steps, &mut log)?;
        Ok(log)
    }

    /// Runs `steps` control steps into a log prepared by [`Log::with_capacity`]; once
    /// the log has room, the loop allocates nothing.
    pub fn run_into<C: Controller>(
        &mut self,
        controller: &mut C,
        x0: &[f64],
        steps: usize,
        log: &mut Log,
    ) -> Result<(), SimError> {
        let n = self.plant.dof();
        if x0.len() != self.plant.state_dim() {
            return Err(SimError::InvalidConfig {
                name: "x0",
                reason: format!(
                    "has {} entries, the plant's state has {}",
                    x0.len(),
                    self.plant.state_dim()
                ),
            });
        }
        if log.channels.len() != self.report.len() {
            self.report = vec![0.0; log.channels.len()];
        }
        self.x.copy_from_slice(x0);
        self.sensors.reset();
        let period = self.config.control_period;
        let start_stats = self.integrator.stats();
        let mut t = 0.0;
        for k in 0..steps {
            t = k as f64 * period;
            self.plant
                .output(&mut self.ws, &self.x, &mut self.y)
                .map_err(|source| SimError::Plant { t, source })?;
            let (q, rest) = self.x.split_at(n);
            self.sensors.measure(t, q, &rest[..n], &mut self.meas);
            controller
                .step(t, &self.meas, &mut self.u_cmd)
                .map_err(|source| {
                    if source.is::<Interrupt>() {
                        SimError::Interrupted { t }
                    } else {
                        SimError::Controller { t, source }
                    }
                })?;
            let mut any = false;
            for i in 0..self.u.len() {
                let c = self.u_cmd[i];
                if !c.is_finite() {
                    return Err(SimError::NonFiniteInput {
                        t,
                        index: i,
                        value: c,
                    });
                }
                let s = c.clamp(self.u_min[i], self.u_max[i]);
                if s != c {
                    log.saturated_count[i] += 1;
                    any = true;
                }
                self.u[i] = if self.config.saturate { s } else { c };
            }
            if any {
                log.saturated_steps += 1;
            }
            controller.report(&mut self.report);
            log.time.push(t);
            log.state.extend_from_slice(&self.x);
            log.output.extend_from_slice(&self.y);
            log.measured_q.extend_from_slice(self.meas.q.as_slice());
            log.measured_qdot.extend_from_slice(self.meas.qdot.as_slice());
            log.command.extend_from_slice(&self.u_cmd);
            log.input.extend_from_slice(&self.u);
            log.report.extend_from_slice(&self.report);
            self.integrator
                .advance(&self.plant, &mut self.ws, &self.u, &mut self.x, t, period)?;
            t += period;
        }
        log.final_time = if steps == 0 { 0.0 } else { t };
        log.final_state.copy_from_slice(&self.x);
        let s = self.integrator.stats();
        log.integrator.steps += s.steps - start_stats.steps;
        log.integrator.rejected += s.rejected - start_stats.rejected;
        log.integrator.evaluations += s.evaluations - start_stats.evaluations;
        Ok(())
    }
}
