//! The one runner of every simulated scenario: a checked [`Scenario`] (from a file or a
//! built-in's embedded file) → model, plant, path, controller → the sampled-data loop →
//! the SPEC-NOTES §5 measures. Fixed-base arms (CPM, planar, two blocks, URDF) and mobile
//! manipulators (the CPM or a URDF arm on any vehicle, Chapter 5) run through the same
//! generic [`PathFollower`]; a mobile run adds the [`MobileMeasures`] to its extras.
//!
//! Progress and interruption: [`RunHooks`] holds an optional step counter (for a
//! progress bar) and an optional cancel flag (set by a SIGINT handler). Both are atomics
//! read once per control step, outside the timed controller step, so the loop still
//! allocates nothing.

use std::any::Any;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use nalgebra::Vector3;
use serde::Serialize;

use super::ScenarioError;
use super::load::{Scenario, blocks_params, cpm_params, planar_params};
pub use super::mobile_measures::MobileMeasures;
use super::mobile_measures::{MobileMeasureSettings, mobile_measures, planar_centroid};
use super::models;
use super::spec::{
    ControllerKind, ControllerSpec, IntegratorSpec, PlantSpec, RobotSpec, SensorModel, SensorsSpec, TubeKind,
    VelocityName,
};
use crate::control::baseline::{CpmPathReference, PidSettings, TrajectoryPid};
use crate::control::outer::{PositionProfile, SpeedProfile, TangentialLaw};
use crate::control::redundancy::BiasSettings;
use crate::control::{ControllerSettings, PathFollower};
use crate::path::analytic::Ellipse;
use crate::path::any::AnyCurve;
use crate::path::axis::Axis;
use crate::path::file::{CurveByDimension, FrameName};
use crate::path::frame::FrameChoice;
use crate::path::level_set::LevelSetCircle;
use crate::path::projection::{ProjectionSettings, global_search};
use crate::path::{FramedPath, TubeMap, Vector};
use crate::sim::metrics::{MEASURE_SAMPLES, MeasureSettings, Measures, Stats, measure};
use crate::sim::{
    Controller, ControllerError, IntegratorConfig, Log, Measurement, SensorConfig, SimConfig, Simulator,
    Timed,
};
use crate::sim::{JointSensor, VelocitySource};
use crate::system::mobile::{BaseEffects, MobileLayout, MobilePlant};
use crate::system::uncertainty::{DEFAULT_COULOMB_SMOOTHING, EffectRanges, ScalingRanges, UncertaintyRanges};
use crate::system::{ArmModel, PhysicalPlant};
use crate::system::{
    CpmArm, CpmOutput, EulerLagrange, Limits, MechanicalModel, Perturbable, Plant, PlantEffects, Scaling,
    TwoBlocks, planar_arm,
};

/// Progress counter and cancel flag a caller may give a run.
#[derive(Debug, Default, Clone, Copy)]
pub struct RunHooks<'a> {
    /// Incremented once per control step.
    pub progress: Option<&'a AtomicUsize>,
    /// When set, the run stops at the next step with [`ScenarioError::Interrupted`].
    pub cancel: Option<&'a AtomicBool>,
}

/// Figures a run reports besides the §5 measures.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Extras {
    /// Distance from the output to the path at t = 0 (m).
    pub initial_cross_track: Option<f64>,
    /// CPM wrist_pose on a circle, ellipse or line: the cross-track error of the wrist
    /// position alone (R³), besides the R⁴ one of the measures.
    pub position_cross_track: Option<Stats>,
    /// Two blocks (Example 3): where the redundant block settles.
    pub blocks: Option<BlocksOutcome>,
    /// Mobile manipulators (Chapter 5): heading change, per-lap bounds of the internal
    /// states, steering, reversals and the waist's deviation from its preferred angle.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mobile: Option<MobileMeasures>,
    /// Warnings of the model (ρ ≥ 0 in (5.1): unbounded internal dynamics).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// Example 3's figures: x₁ against the equilibrium of the zero dynamics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BlocksOutcome {
    /// x₁* = u₁max/(u₁max − u₁min)·(x₁max − x₁min) + x₁min (m).
    pub expected_x1: f64,
    /// x₁ at the end (m).
    pub final_x1: f64,
    /// |x₁(T) − x₁*| (m).
    pub x1_error: f64,
    /// η1 = x₃ at the end (m).
    pub final_eta1: f64,
    /// |η1(T) − η1_ref| (m).
    pub eta1_error: f64,
}

/// What a run returns.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Every control step.
    pub log: Log,
    /// The §5 measures (none for the two blocks, whose path is the axis).
    pub measures: Option<Measures>,
    /// Scenario-specific figures.
    pub extras: Extras,
    /// Path length (m), when the path is a curve or level set.
    pub path_length: Option<f64>,
}

/// The number of control steps a simulated scenario takes (0 for analyses).
pub fn steps(s: &Scenario) -> usize {
    s.spec.simulation.as_ref().map_or(0, |sim| {
        (sim.duration / sim.period - 1e-9).ceil().max(0.0) as usize
    })
}

/// Checks the hooks each step, then steps the inner controller.
struct Monitored<'a, C> {
    inner: C,
    hooks: RunHooks<'a>,
}

impl<C: Controller> Controller for Monitored<'_, C> {
    fn channels(&self) -> Vec<String> {
        self.inner.channels()
    }

    fn step(&mut self, t: f64, meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        if self.hooks.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err("interrupted".into());
        }
        if let Some(p) = self.hooks.progress {
            p.fetch_add(1, Ordering::Relaxed);
        }
        self.inner.step(t, meas, u)
    }

    fn report(&self, out: &mut [f64]) {
        self.inner.report(out)
    }
}

fn frame_choice(name: FrameName) -> FrameChoice {
    match name {
        FrameName::Auto => FrameChoice::Auto,
        FrameName::Frenet => FrameChoice::Frenet,
        FrameName::Planar => FrameChoice::Planar,
        FrameName::RotationMinimizing => FrameChoice::RotationMinimizing,
    }
}

/// The plant of `spec` around `nominal`.
pub fn make_plant<M: Perturbable + Clone>(
    nominal: &M,
    spec: Option<&PlantSpec>,
) -> Result<Plant<M>, ScenarioError> {
    let (bodies, transmissions) = (nominal.body_count(), nominal.transmission_count());
    let (dof, inputs) = (nominal.dof(), nominal.input_dim());
    Ok(match spec {
        None | Some(PlantSpec::Perfect) => Plant::perfect(nominal.clone()),
        Some(PlantSpec::Explicit { scaling, effects, .. }) => {
            let mut s = Scaling::identity(bodies, transmissions);
            s.mass.fill(scaling.mass);
            s.inertia.fill(scaling.inertia);
            if let Some(e) = scaling.alternating_error {
                // As `panda::inertial_error`: 1 + e on even bodies, 1 − e on odd ones.
                for i in 0..bodies {
                    let f = if i % 2 == 0 { 1.0 + e } else { 1.0 - e };
                    s.mass[i] = f;
                    s.inertia[i] = f;
                }
            }
            s.com.fill(scaling.com);
            s.motor_gain.fill(scaling.motor_gain);
            s.motor_inertia.fill(scaling.motor_inertia);
            s.damping.fill(scaling.damping);
            let or = |v: &Vec<f64>, n: usize| if v.is_empty() { vec![0.0; n] } else { v.clone() };
            let e = PlantEffects {
                viscous: or(&effects.viscous, dof),
                coulomb: or(&effects.coulomb, dof),
                coulomb_smoothing: effects.coulomb_smoothing.unwrap_or(DEFAULT_COULOMB_SMOOTHING),
                deadband: or(&effects.deadband, inputs),
                lag: effects.lag.clone(),
            };
            Plant::from_nominal(nominal, &s, e)?
        }
        Some(PlantSpec::Ranges {
            scaling,
            effects,
            seed,
            ..
        }) => {
            let r = |v: [f64; 2]| (v[0], v[1]);
            let ranges = UncertaintyRanges {
                scaling: ScalingRanges {
                    mass: r(scaling.mass),
                    inertia: r(scaling.inertia),
                    com: r(scaling.com),
                    motor_gain: r(scaling.motor_gain),
                    motor_inertia: r(scaling.motor_inertia),
                    damping: r(scaling.damping),
                },
                effects: EffectRanges {
                    viscous: r(effects.viscous),
                    coulomb: r(effects.coulomb),
                    deadband: r(effects.deadband),
                    lag: effects.lag.map(r),
                    coulomb_smoothing: DEFAULT_COULOMB_SMOOTHING,
                },
            };
            Plant::draw(nominal, &ranges, *seed)?
        }
    })
}

fn sim_config(s: &Scenario) -> Result<(SimConfig, f64), ScenarioError> {
    let sim = s
        .spec
        .simulation
        .as_ref()
        .ok_or_else(|| ScenarioError::Setup("no [simulation] table".into()))?;
    let integrator = match sim.integrator {
        IntegratorSpec::Rk4 { max_step } => IntegratorConfig::Rk4 { max_step },
        IntegratorSpec::DormandPrince { rtol, atol, max_step } => IntegratorConfig::DormandPrince {
            rtol,
            atol,
            max_step: max_step.unwrap_or(f64::INFINITY),
        },
    };
    Ok((
        SimConfig {
            control_period: sim.period,
            integrator,
            saturate: true,
        },
        sim.duration,
    ))
}

fn sensors_for(s: &Scenario, dof: usize, cpm: Option<&CpmArm>) -> Result<SensorConfig, ScenarioError> {
    let sim = s
        .spec
        .simulation
        .as_ref()
        .ok_or_else(|| ScenarioError::Setup("no [simulation] table".into()))?;
    let mut c = match (sim.sensors.model, cpm) {
        (SensorModel::Exact, _) => SensorConfig::exact(dof),
        (SensorModel::CpmEncoders, Some(arm)) => SensorConfig::cpm_encoders(arm.model()),
        (SensorModel::CpmEncoders, None) => {
            return Err(ScenarioError::Setup("cpm_encoders need the CPM robot".into()));
        }
    };
    apply_sensor_options(&mut c, &sim.sensors);
    Ok(c)
}

/// Noise, seed and the velocity source of `[simulation.sensors]`.
fn apply_sensor_options(c: &mut SensorConfig, spec: &SensorsSpec) {
    c.position_noise = spec.position_noise.clone();
    c.velocity_noise = spec.velocity_noise.clone();
    c.seed = spec.seed;
    match spec.velocity {
        Some(VelocityName::Exact) => c.velocity = VelocitySource::Exact,
        Some(VelocityName::Difference) => c.velocity = VelocitySource::FirstOrderDifference,
        None => {}
    }
}

/// Sensors of a mobile manipulator: the arm's (exact or the CPM's encoders), exact
/// readings of the base pose, steering and base velocities, plus the file's noise
/// (odometry on the base slots).
fn mobile_sensors(
    s: &Scenario,
    layout: MobileLayout,
    cpm: Option<&CpmArm>,
) -> Result<SensorConfig, ScenarioError> {
    let sim = s
        .spec
        .simulation
        .as_ref()
        .ok_or_else(|| ScenarioError::Setup("no [simulation] table".into()))?;
    let d = layout.config_dim();
    let mut c = match (sim.sensors.model, cpm) {
        (SensorModel::Exact, _) => SensorConfig::exact(d),
        (SensorModel::CpmEncoders, Some(arm)) => {
            let mut c = SensorConfig::cpm_encoders(arm.model());
            c.joints
                .extend(std::iter::repeat_n(JointSensor::Exact, d - layout.dof));
            c
        }
        (SensorModel::CpmEncoders, None) => {
            return Err(ScenarioError::Setup("cpm_encoders need the CPM robot".into()));
        }
    };
    apply_sensor_options(&mut c, &sim.sensors);
    Ok(c)
}

fn controller_spec(s: &Scenario) -> Result<&ControllerSpec, ScenarioError> {
    s.spec
        .controller
        .as_ref()
        .ok_or_else(|| ScenarioError::Setup("no [controller] table".into()))
}

fn settings(c: &ControllerSpec) -> Result<ControllerSettings, ScenarioError> {
    match (&c.tangential, &c.transversal) {
        (Some(t), Some(x)) => Ok(ControllerSettings {
            tangential: *t,
            transversal: x.clone(),
            redundancy: c.redundancy.clone(),
            saturate: c.saturate,
        }),
        _ => Err(ScenarioError::Setup(
            "path following needs tangential and transversal laws".into(),
        )),
    }
}

/// The plant state of an arm plant at the scenario's x(0) = (q, q̇).
fn arm_x0<M: MechanicalModel>(s: &Scenario, plant: &Plant<M>) -> Result<Vec<f64>, ScenarioError> {
    let h = s.x0.len() / 2;
    Ok(plant.initial_state(&s.x0[..h], &s.x0[h..])?.as_slice().to_vec())
}

/// Runs `controller` on `plant` from the plant state `x0`, timed and monitored.
fn simulate<P: PhysicalPlant, C: Controller>(
    s: &Scenario,
    plant: P,
    x0: &[f64],
    sensors: SensorConfig,
    controller: C,
    hooks: RunHooks,
) -> Result<(Log, Vec<f64>), ScenarioError> {
    let (config, duration) = sim_config(s)?;
    let mut sim = Simulator::new(plant, sensors, config)?;
    let mut monitored = Monitored {
        inner: Timed::new(controller, sim.steps_for(duration)),
        hooks,
    };
    match sim.run(&mut monitored, x0, duration) {
        Ok(log) => Ok((log, monitored.inner.times)),
        Err(e) => {
            if hooks.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                let t = match &e {
                    crate::sim::SimError::Controller { t, .. } => *t,
                    _ => f64::NAN,
                };
                Err(ScenarioError::Interrupted { t })
            } else {
                Err(e.into())
            }
        }
    }
}

/// The speed the measures compare η2 with: the file's, else the tangential law's.
fn speed_reference(s: &Scenario) -> Option<f64> {
    let explicit = s.spec.outputs.as_ref().and_then(|o| o.speed_reference);
    explicit.or_else(|| {
        s.spec
            .controller
            .as_ref()
            .and_then(|c| c.tangential)
            .and_then(|t| match t {
                TangentialLaw::SpeedPi { reference, .. } => Some(match reference {
                    SpeedProfile::Constant { speed } | SpeedProfile::SmoothStart { speed, .. } => speed,
                }),
                TangentialLaw::PositionPd {
                    reference: PositionProfile::Cruise { speed, .. },
                    ..
                } => Some(speed),
                TangentialLaw::PositionPd { .. } => None,
            })
    })
}

fn settle_time(s: &Scenario) -> f64 {
    s.spec.outputs.as_ref().map_or(0.0, |o| o.settle_time)
}

/// The curve of the loaded path in R^P.
fn curve<const P: usize>(s: &Scenario) -> Result<AnyCurve<P>, ScenarioError> {
    let loaded = s
        .path
        .as_ref()
        .ok_or_else(|| ScenarioError::Setup("the scenario has no curve path".into()))?;
    let any: &dyn Any = match &loaded.curve {
        CurveByDimension::P2(c) => c,
        CurveByDimension::P3(c) => c,
        CurveByDimension::P4(c) => c,
        CurveByDimension::P5(c) => c,
        CurveByDimension::P6(c) => c,
    };
    any.downcast_ref::<AnyCurve<P>>().cloned().ok_or_else(|| {
        ScenarioError::Setup(format!(
            "the path is in R^{} but the robot has P = {P}",
            loaded.curve.dimension()
        ))
    })
}

/// The measures and extras of a run against `curve`.
fn finish<const P: usize>(
    s: &Scenario,
    log: Log,
    times: &[f64],
    curve: &AnyCurve<P>,
    length: f64,
    limits: &Limits,
) -> Outcome {
    let settings = MeasureSettings {
        settle_time: settle_time(s),
        speed_reference: speed_reference(s),
        joint_limits: (&limits.q_min, &limits.q_max),
        length,
        step_times: Some(times),
    };
    let measures = measure(&log, curve, &settings);
    let initial_cross_track = (!log.is_empty()).then(|| {
        let y = Vector::<P>::from_column_slice(&log.output(0)[..P]);
        global_search(curve, &y, MEASURE_SAMPLES).distance
    });
    // The wrist position alone (R³) for the CPM's P = 4 output, where the curve's
    // projection to R³ is a curve of the same kind.
    let cpm_pose = matches!(
        s.spec.robot,
        Some(RobotSpec::Cpm {
            output: super::spec::CpmOutputName::WristPose,
            ..
        })
    );
    let position_cross_track = if cpm_pose {
        let head = |v: &Vector<P>| Vector::<3>::new(v[0], v[1], v[2]);
        let c3: Option<AnyCurve<3>> = match curve {
            AnyCurve::Ellipse(e) => {
                let (u, w) = e.axes();
                Ellipse::new(head(e.center()), head(u), head(w))
                    .ok()
                    .map(AnyCurve::Ellipse)
            }
            _ => None,
        };
        c3.map(|c| measure(&log, &c, &settings).cross_track)
    } else {
        None
    };
    Outcome {
        log,
        measures: Some(measures),
        extras: Extras {
            initial_cross_track,
            position_cross_track,
            blocks: None,
            mobile: None,
            warnings: s.warnings.clone(),
        },
        path_length: Some(length),
    }
}

/// Path following for an arm with output dimension P.
fn follow<const P: usize, M>(
    s: &Scenario,
    model: M,
    sensors: SensorConfig,
    hooks: RunHooks,
) -> Result<Outcome, ScenarioError>
where
    M: Perturbable + Clone,
{
    let c = controller_spec(s)?;
    let plant = make_plant(&model, s.spec.plant.as_ref())?;
    let curve = curve::<P>(s)?;
    let limits = model.limits().clone();
    let dof = model.dof();
    let settings = settings(c)?;
    match c.tube {
        TubeKind::Frame => {
            let frame = s.path.as_ref().map_or(FrameName::Auto, |p| p.frame);
            let path = FramedPath::new(curve.clone(), frame_choice(frame), ProjectionSettings::default())?;
            let length = path.length();
            let controller = PathFollower::new(EulerLagrange::new(model), path, &settings, &limits, dof)?;
            let x0 = arm_x0(s, &plant)?;
            let (log, times) = simulate(s, plant, &x0, sensors, controller, hooks)?;
            Ok(finish(s, log, &times, &curve, length, &limits))
        }
        TubeKind::LevelSet => {
            let t = s.spec.path.as_ref();
            let (Some(center), Some(radius), Some(a1), Some(a2)) = (
                t.and_then(|t| t.center.as_ref()),
                t.and_then(|t| t.radius),
                t.and_then(|t| t.axis1.as_ref()),
                t.and_then(|t| t.axis2.as_ref()),
            ) else {
                return Err(ScenarioError::Setup(
                    "the level set needs an inline circle".into(),
                ));
            };
            let v3 = |v: &[f64]| Vector3::new(v[0], v[1], v[2]);
            let level = LevelSetCircle::<P>::new(v3(center), radius, v3(a1), v3(a2), &center[3..])?;
            let length = level.length();
            let controller = PathFollower::new(EulerLagrange::new(model), level, &settings, &limits, dof)?;
            let x0 = arm_x0(s, &plant)?;
            let (log, times) = simulate(s, plant, &x0, sensors, controller, hooks)?;
            Ok(finish(s, log, &times, &curve, length, &limits))
        }
    }
}

/// Path following for the arm `arm` on the wheeled base of `[vehicle]` (Chapter 5): the
/// same [`PathFollower`] on the split of [`crate::system::mobile::MobileManipulator`] (E6); the plant is the arm
/// plant of `[plant]` on the base effects of `[plant.base]` and the vehicle's steering
/// stops. The outcome carries the mobile measures ([`MobileMeasures`]), the waist (joint
/// 0) measured against the centre of its preferred range (else of its limits), the base
/// distance from the path's centroid.
fn follow_mobile<const P: usize, A>(
    s: &Scenario,
    arm: A,
    cpm: Option<&CpmArm>,
    hooks: RunHooks,
) -> Result<Outcome, ScenarioError>
where
    A: Perturbable + Clone,
{
    let v = s
        .spec
        .vehicle
        .as_ref()
        .ok_or_else(|| ScenarioError::Setup("no [vehicle] table".into()))?;
    let sys = models::mount(arm.clone(), v)
        .map_err(|i| ScenarioError::Setup(format!("`{}`: {}", i.key, i.message)))?;
    let c = controller_spec(s)?;
    if c.tube != TubeKind::Frame {
        return Err(ScenarioError::Setup(
            "a mobile manipulator follows the path's frame (tube = \"frame\")".into(),
        ));
    }
    let settings = settings(c)?;
    let layout = sys.layout();
    let limits = sys.limits().clone();
    let base = match &s.spec.plant {
        Some(PlantSpec::Explicit { base, .. }) | Some(PlantSpec::Ranges { base, .. }) => {
            base.clone().unwrap_or_default()
        }
        _ => Default::default(),
    };
    let effects = BaseEffects {
        lag: base.lag,
        wheel_limits: base.wheel_limits,
        steering_stops: v.steering_stops,
    };
    let plant = MobilePlant::new(make_plant(&arm, s.spec.plant.as_ref())?, &sys, effects)?;
    let x0 = plant.initial_state(&s.x0)?;
    let sensors = mobile_sensors(s, layout, cpm)?;
    let curve = curve::<P>(s)?;
    let frame = s.path.as_ref().map_or(FrameName::Auto, |p| p.frame);
    let path = FramedPath::new(curve.clone(), frame_choice(frame), ProjectionSettings::default())?;
    let length = path.length();
    let controller = PathFollower::new(sys, path, &settings, &limits, layout.config_dim())?;
    let (log, times) = simulate(s, plant, &x0, sensors, controller, hooks)?;
    let mut out = finish(s, log, &times, &curve, length, &limits);
    let waist = match &c.redundancy.bias {
        BiasSettings::PreferredRanges { ranges } => {
            ranges.iter().find(|r| r.0 == 0).map(|r| 0.5 * (r.1 + r.2))
        }
        _ => None,
    }
    .unwrap_or(0.5 * (limits.q_min[0] + limits.q_max[0]));
    out.extras.mobile = Some(mobile_measures(
        &out.log,
        layout,
        &limits.q_min,
        &limits.q_max,
        &MobileMeasureSettings {
            settle_time: settle_time(s),
            waist,
            centre: planar_centroid(&curve, 64),
            length,
        },
    ));
    Ok(out)
}

/// §3.3's trajectory-tracking baseline on the CPM (P = 4).
fn track(s: &Scenario, arm: CpmArm, hooks: RunHooks) -> Result<Outcome, ScenarioError> {
    let c = controller_spec(s)?;
    let plant = make_plant(&arm, s.spec.plant.as_ref())?;
    let sensors = sensors_for(s, 4, Some(&arm))?;
    let curve = curve::<4>(s)?;
    let q0: [f64; 4] = [s.x0[0], s.x0[1], s.x0[2], s.x0[3]];
    let pid = c.pid.clone().unwrap_or_else(|| PidSettings::cpm(&arm, &q0));
    let rate = c
        .lambda_rate
        .ok_or_else(|| ScenarioError::Setup("trajectory_pid needs lambda_rate".into()))?;
    let reference = CpmPathReference::new(arm.clone(), curve.clone(), c.lambda0, rate, true)?;
    let limits = arm.limits().clone();
    let controller = TrajectoryPid::new(&pid, reference, &limits.u_min, &limits.u_max)?;
    let x0 = arm_x0(s, &plant)?;
    let (log, times) = simulate(s, plant, &x0, sensors, controller, hooks)?;
    let length = {
        let framed = FramedPath::new(curve.clone(), FrameChoice::Auto, ProjectionSettings::default())?;
        framed.length()
    };
    Ok(finish(s, log, &times, &curve, length, &limits))
}

/// Example 3: two blocks on the axis.
fn blocks(s: &Scenario, robot: &RobotSpec, hooks: RunHooks) -> Result<Outcome, ScenarioError> {
    let RobotSpec::TwoBlocks {
        x1_limits,
        input_limits,
        ..
    } = robot
    else {
        return Err(ScenarioError::Setup("not two blocks".into()));
    };
    let params = blocks_params(robot).ok_or_else(|| ScenarioError::Setup("not two blocks".into()))?;
    let model = TwoBlocks::new(params)?;
    let c = controller_spec(s)?;
    let settings = settings(c)?;
    let limits = Limits::new(
        vec![x1_limits[0], f64::NEG_INFINITY],
        vec![x1_limits[1], f64::INFINITY],
        vec![input_limits[0]; 2],
        vec![input_limits[1]; 2],
    )?;
    let plant = make_plant(&model, s.spec.plant.as_ref())?;
    let sensors = sensors_for(s, 2, None)?;
    let controller = PathFollower::new(EulerLagrange::new(model), Axis::default(), &settings, &limits, 2)?;
    let x0 = arm_x0(s, &plant)?;
    let (log, _) = simulate(s, plant, &x0, sensors, controller, hooks)?;
    let (lo, hi) = (x1_limits[0], x1_limits[1]);
    let (ulo, uhi) = (input_limits[0], input_limits[1]);
    let expected_x1 = uhi / (uhi - ulo) * (hi - lo) + lo;
    let eta1_ref = match settings.tangential {
        TangentialLaw::PositionPd {
            reference: PositionProfile::Hold { position },
            ..
        } => position,
        _ => f64::NAN,
    };
    let xf = log.final_state.clone();
    Ok(Outcome {
        extras: Extras {
            initial_cross_track: None,
            position_cross_track: None,
            mobile: None,
            warnings: Vec::new(),
            blocks: Some(BlocksOutcome {
                expected_x1,
                final_x1: xf[0],
                x1_error: (xf[0] - expected_x1).abs(),
                final_eta1: xf[1],
                eta1_error: (xf[1] - eta1_ref).abs(),
            }),
        },
        log,
        measures: None,
        path_length: None,
    })
}

/// Runs a checked simulation scenario (analyses are not simulations: see
/// [`super::spec::AnalysisKind`]).
pub fn run(s: &Scenario, hooks: RunHooks) -> Result<Outcome, ScenarioError> {
    if s.spec.analysis.is_some() {
        return Err(ScenarioError::Setup(
            "an [analysis] scenario is not a simulation; the command line runs it".into(),
        ));
    }
    let robot = s
        .spec
        .robot
        .as_ref()
        .ok_or_else(|| ScenarioError::Setup("no [robot] table".into()))?;
    if s.x0.is_empty() {
        return Err(ScenarioError::Setup("the scenario has no initial state".into()));
    }
    let c = controller_spec(s)?;
    if s.spec.vehicle.is_some() {
        let p = s.spec.vehicle.as_ref().map_or(3, |v| v.p);
        return match robot {
            RobotSpec::Cpm { .. } => {
                let (params, output) =
                    cpm_params(robot).ok_or_else(|| ScenarioError::Setup("not a CPM".into()))?;
                let arm = CpmArm::new(params, output)?;
                if p == 2 {
                    follow_mobile::<2, _>(s, arm.clone(), Some(&arm), hooks)
                } else {
                    follow_mobile::<3, _>(s, arm.clone(), Some(&arm), hooks)
                }
            }
            RobotSpec::Urdf { .. } => {
                let arm = urdf_model(s)?;
                if p == 2 {
                    follow_mobile::<2, _>(s, arm, None, hooks)
                } else {
                    follow_mobile::<3, _>(s, arm, None, hooks)
                }
            }
            _ => Err(ScenarioError::Setup(
                "a [vehicle] mounts the CPM or a URDF arm".into(),
            )),
        };
    }
    match robot {
        RobotSpec::Cpm { .. } => {
            let (params, output) =
                cpm_params(robot).ok_or_else(|| ScenarioError::Setup("not a CPM".into()))?;
            let arm = CpmArm::new(params, output)?;
            if c.kind == ControllerKind::TrajectoryPid {
                return track(s, arm, hooks);
            }
            let sensors = sensors_for(s, 4, Some(&arm))?;
            match output {
                CpmOutput::ToolPoint => follow::<3, _>(s, arm, sensors, hooks),
                CpmOutput::WristPose => follow::<4, _>(s, arm, sensors, hooks),
            }
        }
        RobotSpec::Planar { .. } => {
            let p = planar_params(robot).ok_or_else(|| ScenarioError::Setup("not planar".into()))?;
            let arm = planar_arm(&p)?;
            let sensors = sensors_for(s, p.links, None)?;
            follow::<2, _>(s, arm, sensors, hooks)
        }
        RobotSpec::TwoBlocks { .. } => blocks(s, robot, hooks),
        RobotSpec::Urdf { .. } => {
            let arm = urdf_model(s)?;
            let sensors = sensors_for(s, arm.dof(), None)?;
            follow::<3, _>(s, arm, sensors, hooks)
        }
    }
}

/// The URDF arm the checks loaded.
fn urdf_model(s: &Scenario) -> Result<ArmModel, ScenarioError> {
    s.urdf
        .as_ref()
        .map(|u| u.model.clone())
        .ok_or_else(|| ScenarioError::Setup("the URDF arm was not loaded (check the scenario first)".into()))
}
