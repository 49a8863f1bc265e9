//! `[simulation]` and `[outputs]` → the sampled loop, the sensors, the measures' window.

use super::checks::{nonnegative, positive};
use crate::control::outer::{PositionProfile, SpeedProfile, TangentialLaw};
use crate::scenario::built::{MeasureOptions, OutputOptions, Robot};
use crate::scenario::spec::{
    IntegratorSpec, OutputsSpec, ScenarioSpec, SensorModel, SimulationSpec, VelocityName,
};
use crate::sim::{IntegratorConfig, JointSensor, SensorConfig, SimConfig, VelocitySource};
use crate::source::{Issue, issue};

/// What `[simulation]` and `[outputs]` give.
pub(super) struct Loop {
    pub config: SimConfig,
    pub duration: f64,
    pub sensors: SensorConfig,
    pub measures: MeasureOptions,
    pub outputs: OutputOptions,
}

/// The `[simulation]` table, or the error that it is missing.
pub(super) fn table(spec: &ScenarioSpec) -> Result<&SimulationSpec, Issue> {
    spec.simulation.as_ref().ok_or_else(|| {
        issue(
            "simulation",
            "missing: a simulation needs a [simulation] table",
        )
    })
}

/// The loop, sensors and measures of `spec` for `robot`.
pub(super) fn build(spec: &ScenarioSpec, robot: &Robot) -> Result<Loop, Issue> {
    let sim = table(spec)?;
    nonnegative("simulation.duration", sim.duration)?;
    if sim.duration > 1e6 {
        return Err(issue(
            "simulation.duration",
            format!("{} s is beyond any run (max 1e6 s)", sim.duration),
        ));
    }
    positive("simulation.period", sim.period)?;
    if sim.period > 1.0 {
        return Err(issue(
            "simulation.period",
            format!(
                "a control period of {} s is out of range (seconds, ≤ 1; did you give ms?)",
                sim.period
            ),
        ));
    }
    let integrator = match sim.integrator {
        IntegratorSpec::Rk4 { max_step } => {
            positive("simulation.integrator.max_step", max_step)?;
            IntegratorConfig::Rk4 { max_step }
        }
        IntegratorSpec::DormandPrince { rtol, atol, max_step } => {
            positive("simulation.integrator.rtol", rtol)?;
            positive("simulation.integrator.atol", atol)?;
            if let Some(m) = max_step {
                positive("simulation.integrator.max_step", m)?;
            }
            IntegratorConfig::DormandPrince {
                rtol,
                atol,
                max_step: max_step.unwrap_or(f64::INFINITY),
            }
        }
    };
    let sensors = sensors(sim, robot)?;
    let outputs = spec.outputs.clone().unwrap_or_default();
    nonnegative("outputs.settle_time", outputs.settle_time)?;
    if outputs.settle_time > sim.duration {
        return Err(issue(
            "outputs.settle_time",
            format!(
                "{} s is after the end of the run ({} s)",
                outputs.settle_time, sim.duration
            ),
        ));
    }
    if let Some(v) = outputs.speed_reference
        && !v.is_finite()
    {
        return Err(issue("outputs.speed_reference", "must be finite"));
    }
    Ok(Loop {
        config: SimConfig {
            control_period: sim.period,
            integrator,
            saturate: true,
        },
        duration: sim.duration,
        sensors,
        measures: MeasureOptions {
            settle_time: outputs.settle_time,
            speed_reference: speed_reference(spec, &outputs),
        },
        outputs: OutputOptions {
            timeseries: outputs.timeseries,
            path_samples: outputs.path_samples,
        },
    })
}

/// The sensors of `[simulation.sensors]`: exact, or the CPM's encoders on the arm (the
/// base pose, steering and base velocities of a mobile manipulator read exactly), plus
/// the file's noise (odometry on the base slots).
fn sensors(sim: &SimulationSpec, robot: &Robot) -> Result<SensorConfig, Issue> {
    let dof = robot.limits().q_min.len();
    let s = &sim.sensors;
    let mut c = match (s.model, robot) {
        (SensorModel::Exact, _) => SensorConfig::exact(dof),
        (SensorModel::CpmEncoders, Robot::Cpm(arm)) => SensorConfig::cpm_encoders(arm.model()),
        (SensorModel::CpmEncoders, Robot::MobileCpm(m)) => {
            let mut c = SensorConfig::cpm_encoders(m.arm().model());
            c.joints
                .extend(std::iter::repeat_n(JointSensor::Exact, dof - m.layout().dof));
            c
        }
        (SensorModel::CpmEncoders, _) => {
            return Err(issue(
                "simulation.sensors.model",
                "cpm_encoders are the CPM's; use \"exact\" for this robot",
            ));
        }
    };
    let what = if robot.mobile_layout().is_some() {
        "the mobile manipulator has N + 3 + δ_s ="
    } else {
        "the robot has"
    };
    for (i, v) in s.position_noise.iter().enumerate() {
        nonnegative(&format!("simulation.sensors.position_noise[{i}]"), *v)?;
    }
    if !s.position_noise.is_empty() && s.position_noise.len() != dof {
        return Err(issue(
            "simulation.sensors.position_noise",
            format!(
                "has {} entries, {what} {dof} coordinates",
                s.position_noise.len()
            ),
        ));
    }
    if !s.velocity_noise.is_empty() {
        if s.velocity_noise.len() != dof {
            return Err(issue(
                "simulation.sensors.velocity_noise",
                format!(
                    "has {} entries, {what} {dof} coordinates",
                    s.velocity_noise.len()
                ),
            ));
        }
        let exact = match s.velocity {
            Some(v) => v == VelocityName::Exact,
            None => s.model == SensorModel::Exact,
        };
        if !exact {
            return Err(issue(
                "simulation.sensors.velocity_noise",
                "applies to exact velocities (velocity = \"exact\"), not first-order differences",
            ));
        }
        for (i, v) in s.velocity_noise.iter().enumerate() {
            nonnegative(&format!("simulation.sensors.velocity_noise[{i}]"), *v)?;
        }
    }
    c.position_noise = s.position_noise.clone();
    c.velocity_noise = s.velocity_noise.clone();
    c.seed = s.seed;
    match s.velocity {
        Some(VelocityName::Exact) => c.velocity = VelocitySource::Exact,
        Some(VelocityName::Difference) => c.velocity = VelocitySource::FirstOrderDifference,
        None => {}
    }
    Ok(c)
}

/// The speed the measures compare η2 with: the file's, else the tangential law's.
fn speed_reference(spec: &ScenarioSpec, outputs: &OutputsSpec) -> Option<f64> {
    outputs.speed_reference.or_else(|| {
        let law = spec.controller.as_ref().and_then(|c| c.tangential)?;
        match law {
            TangentialLaw::SpeedPi { reference, .. } => Some(match reference {
                SpeedProfile::Constant { speed } | SpeedProfile::SmoothStart { speed, .. } => speed,
            }),
            TangentialLaw::PositionPd {
                reference: PositionProfile::Cruise { speed, .. },
                ..
            } => Some(speed),
            TangentialLaw::PositionPd { .. } => None,
        }
    })
}
