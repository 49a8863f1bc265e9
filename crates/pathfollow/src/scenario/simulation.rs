//! `[simulation]` and `[outputs]`: duration, period, integrator, sensors, the start, and
//! what a run measures and writes — the schema, and its building into the sampled loop,
//! the sensors and the measures' window (the start: [`super::initial`]).

use super::checks::yes;
use super::checks::{nonnegative, positive};
use super::controller::ControllerSpec;
use super::robot::Robot;
use crate::control::outer::{PositionProfile, SpeedProfile, TangentialLaw};
use crate::sim::{IntegratorConfig, JointSensor, SensorConfig, SimConfig, VelocitySource};
use crate::source::{Issue, issue};
use crate::system::push::PushSettings;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `[simulation]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Simulated time (s).
    pub duration: f64,
    /// Control period T of the zero-order hold (s).
    pub period: f64,
    /// Plant integrator (default RK4 with 1 ms substeps).
    #[serde(default)]
    pub integrator: IntegratorSpec,
    /// Sensors (default exact).
    #[serde(default)]
    pub sensors: SensorsSpec,
    /// The initial state (at rest unless `qdot` is given).
    pub initial: InitialSpec,
    /// A push: a constant force on the tool over a time window (world frame, N), in the
    /// plant only (`pathfollow::system::push`); fixed-base torque- or voltage-driven arms.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub push: Option<PushSettings>,
}

/// The plant integrator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum IntegratorSpec {
    /// Classical RK4, each hold interval split into ⌈T / max_step⌉ substeps.
    Rk4 {
        /// Largest substep (s).
        max_step: f64,
    },
    /// Dormand-Prince 5(4) with error control.
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step (s; default none).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_step: Option<f64>,
    },
}

impl Default for IntegratorSpec {
    fn default() -> Self {
        IntegratorSpec::Rk4 { max_step: 1e-3 }
    }
}

/// The sensors.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensorsSpec {
    /// Exact readings, or the CPM's encoders (1.3e-5 rad waist, 4.2e-5 inch actuators,
    /// read through the inverse of (2.6)) with first-order-difference velocities.
    #[serde(default)]
    pub model: SensorModel,
    /// Standard deviation of Gaussian noise per joint reading (rad or m); empty: none.
    /// A mobile manipulator has N + 3 + δ_s readings: the arm joints, the base pose
    /// (x_b, y_b, θ: odometry) and the steering angles.
    #[serde(default)]
    pub position_noise: Vec<f64>,
    /// Where velocities come from (default: exact for `exact`, first-order differences
    /// for `cpm_encoders`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<VelocityName>,
    /// Standard deviation of Gaussian noise per exact velocity reading (rad/s or m/s; a
    /// mobile manipulator: q̇, γ_b and padding, N + 3 + δ_s entries); empty: none. Needs
    /// exact velocities.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub velocity_noise: Vec<f64>,
    /// Seed of the noise.
    #[serde(default)]
    pub seed: u64,
}

/// Velocity sources of the sensors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum VelocityName {
    /// The true velocities (plus `velocity_noise`).
    Exact,
    /// (q_k − q_{k−1})/T from the measured positions, as the CPM does.
    Difference,
}

/// Sensor models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SensorModel {
    /// Exact positions and velocities.
    #[default]
    Exact,
    /// The CPM's measurement chain (§3.3, §4.3.3); CPM only.
    CpmEncoders,
}

/// The initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum InitialSpec {
    /// Given joint coordinates (rad or m).
    Joints {
        /// q(0).
        q: Vec<f64>,
        /// q̇(0) (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        qdot: Option<Vec<f64>>,
    },
    /// At rest where the output is σ(segment, λ) + offset: the CPM by closed-form
    /// inverse kinematics (elbow up, `wrist` given), a URDF arm by Newton steps of
    /// minimum norm from `guess` (fixed-base arms).
    NearPath {
        /// Segment of the path.
        #[serde(default)]
        segment: usize,
        /// λ on the segment.
        #[serde(default)]
        lambda: f64,
        /// Offset in output space (P entries; m, and rad for ψ).
        offset: Vec<f64>,
        /// Tool-point output (P = 3): the wrist joint q₄ for the IK (rad).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wrist: Option<f64>,
        /// URDF arm: the IK's first guess (rad or m; default the mid-range configuration).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<Vec<f64>>,
    },
    /// Mobile manipulator, at rest near the path (S7's start): the tool
    /// `normal_offset` off σ(segment, λ) along the path's horizontal normal, the base
    /// facing along the path tangent turned by `heading`, the arm's tool at horizontal distance `reach` in
    /// direction `azimuth` of the arm's base frame at the path's height (CPM: closed-form
    /// IK with `wrist`; URDF arm: Newton IK from `guess`); the base placed to match.
    BaseNearPath {
        /// Segment of the path.
        #[serde(default)]
        segment: usize,
        /// λ on the segment.
        #[serde(default)]
        lambda: f64,
        /// Tool offset from the path, left of the tangent in the horizontal plane (m).
        #[serde(default)]
        normal_offset: f64,
        /// Direction of the tool in the arm's base frame (rad; for the CPM the waist).
        azimuth: f64,
        /// Horizontal distance of the tool from the arm's base (m).
        reach: f64,
        /// The base's heading relative to the path tangent (rad; default 0: facing along
        /// the path; π: facing against it, to back along the path).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        heading: Option<f64>,
        /// CPM: the wrist joint q₄ for the IK (rad).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wrist: Option<f64>,
        /// URDF arm: the IK's first guess (default the mid-range configuration).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        guess: Option<Vec<f64>>,
        /// Initial base velocity γ_b(0) (δ_b entries; default 0): a kick of the internal
        /// dynamics.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gamma: Option<Vec<f64>>,
    },
    /// Mobile manipulator, explicit: arm joints, base pose, steering and velocities.
    Mobile {
        /// Arm joints q(0) (rad or m).
        q: Vec<f64>,
        /// Base pose (x_b, y_b, θ) (m, m, rad).
        base: [f64; 3],
        /// Steering angles σ(0) (δ_s entries; rad; default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        steering: Option<Vec<f64>>,
        /// q̇(0) (default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        qdot: Option<Vec<f64>>,
        /// γ_b(0) (δ_b entries; default 0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gamma: Option<Vec<f64>>,
    },
    /// At rest displaced from a circle's σ(λ) by `radial` (outwards) and `normal`
    /// (along Y_c1 × Y_c2) metres (CPM only; elbow up; circle paths).
    CircleOffset {
        /// λ of the circle point.
        lambda: f64,
        /// Radial displacement (m; > 0 outwards).
        radial: f64,
        /// Displacement along Y_c1 × Y_c2 (m).
        normal: f64,
    },
}

/// `[outputs]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OutputsSpec {
    /// Start of the "after convergence" window of the §5 measures (s; default 0).
    #[serde(default)]
    pub settle_time: f64,
    /// η2_ref for the speed-error measure (m/s; default: the tangential law's speed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_reference: Option<f64>,
    /// Write timeseries.csv (every control step).
    #[serde(default = "yes")]
    pub timeseries: bool,
    /// Samples per segment of path.csv (0: no path.csv).
    #[serde(default = "twenty")]
    pub path_samples: usize,
}

fn twenty() -> usize {
    20
}

impl Default for OutputsSpec {
    fn default() -> Self {
        OutputsSpec {
            settle_time: 0.0,
            speed_reference: None,
            timeseries: true,
            path_samples: 20,
        }
    }
}

/// What `[simulation]` and `[outputs]` give.
pub(super) struct Loop {
    pub config: SimConfig,
    pub duration: f64,
    pub sensors: SensorConfig,
    pub measures: MeasureOptions,
    pub outputs: OutputOptions,
    pub push: Option<PushSettings>,
}

/// The `[simulation]` table, or the error that it is missing.
/// The measures' settings of `[outputs]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasureOptions {
    /// Start of the "after convergence" window (s).
    pub settle_time: f64,
    /// η2_ref of the speed-error measure (m/s): the file's, else the tangential law's.
    pub speed_reference: Option<f64>,
}

/// The files of `[outputs]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputOptions {
    /// Write timeseries.csv.
    pub timeseries: bool,
    /// Samples per segment of path.csv (0: none).
    pub path_samples: usize,
}

pub(super) fn table(simulation: Option<&SimulationSpec>) -> Result<&SimulationSpec, Issue> {
    simulation.ok_or_else(|| issue("simulation", "missing: a simulation needs a [simulation] table"))
}

/// The most control steps a run may have (duration / period): the log keeps every step,
/// about 0.5 kB each for a 7-joint arm, so 2·10⁶ steps is about 1 GB.
pub const MAX_CONTROL_STEPS: f64 = 2e6;

/// The most RK4 steps over a run (control steps × ⌈T / max_step⌉): 10⁸ model evaluations
/// ×4 take minutes for a URDF arm; beyond that a typo in `max_step` is far likelier than
/// a need.
pub const MAX_RK4_SUBSTEPS: f64 = 1e8;

/// The loop, sensors and measures of `[simulation]` and `[outputs]` for `robot`; the
/// speed-error measure's reference defaults to `controller`'s tangential law's.
pub(super) fn build(
    simulation: Option<&SimulationSpec>,
    outputs: Option<&OutputsSpec>,
    controller: Option<&ControllerSpec>,
    robot: &Robot,
) -> Result<Loop, Issue> {
    let sim = table(simulation)?;
    positive("simulation.duration", sim.duration)?;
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
    let steps = (sim.duration / sim.period).ceil();
    if steps > MAX_CONTROL_STEPS {
        return Err(issue(
            "simulation.period",
            format!(
                "{} s at {} s is {steps:.3e} control steps, more than the {MAX_CONTROL_STEPS:.0e} a run \
                 may log (a longer period or a shorter simulation.duration)",
                sim.duration, sim.period
            ),
        ));
    }
    let integrator = match sim.integrator {
        IntegratorSpec::Rk4 { max_step } => {
            positive("simulation.integrator.max_step", max_step)?;
            let substeps = steps * (sim.period / max_step).ceil();
            if substeps > MAX_RK4_SUBSTEPS {
                return Err(issue(
                    "simulation.integrator.max_step",
                    format!(
                        "{max_step} s makes {substeps:.3e} RK4 steps over the run, more than the \
                         {MAX_RK4_SUBSTEPS:.0e} allowed (a larger max_step; ≤ the period {} s \
                         is one step per control period)",
                        sim.period
                    ),
                ));
            }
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
    let outputs = outputs.cloned().unwrap_or_default();
    nonnegative("outputs.settle_time", outputs.settle_time)?;
    if outputs.settle_time >= sim.duration {
        return Err(issue(
            "outputs.settle_time",
            format!(
                "{} s is not before the end of the run ({} s): the measures after convergence \
                 would have no samples",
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
            speed_reference: speed_reference(controller, &outputs),
        },
        outputs: OutputOptions {
            timeseries: outputs.timeseries,
            path_samples: outputs.path_samples,
        },
        push: match &sim.push {
            Some(p) => {
                p.validate(robot.output_dim())
                    .map_err(|e| issue("simulation.push", e.to_string()))?;
                if p.start >= sim.duration {
                    return Err(issue(
                        "simulation.push.start",
                        format!(
                            "the push starts at {} s, not before the end of the run ({} s)",
                            p.start, sim.duration
                        ),
                    ));
                }
                if !matches!(robot, Robot::Urdf(_) | Robot::Arm(_) | Robot::Cpm(_)) {
                    return Err(issue(
                        "simulation.push",
                        "pushes a fixed-base arm's tool (not the two blocks nor a mobile manipulator)",
                    ));
                }
                Some(p.clone())
            }
            None => None,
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
            format!("has {} entries, {what} {dof} coordinates", s.position_noise.len()),
        ));
    }
    if !s.velocity_noise.is_empty() {
        if s.velocity_noise.len() != dof {
            return Err(issue(
                "simulation.sensors.velocity_noise",
                format!("has {} entries, {what} {dof} coordinates", s.velocity_noise.len()),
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
fn speed_reference(controller: Option<&ControllerSpec>, outputs: &OutputsSpec) -> Option<f64> {
    outputs.speed_reference.or_else(|| {
        let c = controller?;
        let profile_speed = |p: &SpeedProfile| match p {
            SpeedProfile::Constant { speed } | SpeedProfile::SmoothStart { speed, .. } => *speed,
        };
        if let Some(v) = &c.velocity {
            return Some(profile_speed(&v.speed));
        }
        if let Some(o) = &c.osc {
            return Some(o.speed);
        }
        let law = c.tangential?;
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
