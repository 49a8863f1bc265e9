//! The one runner of every simulated scenario: a built [`Scenario`] → plant and
//! controller → the sampled-data loop → the SPEC-NOTES §5 measures.
//!
//! ```text
//! robot ──┬──> plant (model + departure) ──> Simulator ──> log ──> measures, extras
//!         └──> PathFollower (decoupling, outer loop, redundancy) ──┘
//! path  ──────> tube coordinates (frame or level set)
//! ```
//!
//! Fixed-base arms (CPM, planar, URDF) and mobile manipulators (the CPM or a URDF arm on
//! any vehicle, Chapter 5) run through the same generic [`PathFollower`], at the path's
//! dimension P ([`PathVisitor`]); a mobile run adds the [`MobileMeasures`] to its extras.
//! The two blocks (Example 3) follow the axis, and the CPM's trajectory-tracking baseline
//! (§3.3) tracks its timed reference.
//!
//! Progress and interruption: [`RunHooks`] holds an optional step counter (for a progress
//! bar) and an optional cancel flag (set by a SIGINT handler). Both are atomics read once
//! per control step, outside the timed controller step, so the loop still allocates
//! nothing; a set flag ends the run with [`ScenarioError::Interrupted`].

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use nalgebra::Vector3;
use serde::Serialize;

use super::mobile_measures::{MobileMeasureSettings, MobileMeasures, mobile_measures, planar_centroid};
use super::speed_plan::{PlanSummary, plan_speed};
use crate::analysis::two_blocks::expected_equilibrium;
use crate::control::baseline::{CpmPathReference, TrajectoryPid};
use crate::control::joint_reference::JointPathTracking;
use crate::control::osc::OperationalSpaceTracker;
use crate::control::outer::{AlongPath, PositionProfile, TangentialLaw};
use crate::control::redundancy::BiasSettings;
use crate::control::velocity::{PositionStreaming, VelocityFollower, VelocitySettings};
use crate::control::{ControllerSettings, PathFollower};
use crate::path::analytic::Ellipse;
use crate::path::any::AnyCurve;
use crate::path::axis::Axis;
use crate::path::file::{AnyPath, LoadedPath, PathByDimension, PathVisitor};
use crate::path::level_set::LevelSetCircle;
use crate::path::projection::global_search;
use crate::path::{TubeMap, Vector};
use crate::scenario::ScenarioError;
use crate::scenario::built::{ControllerChoice, Departure, Robot, Scenario, SimPath, Simulation};
use crate::sim::disturbance::{PushMeasures, RecoverySettings, push_measures};
use crate::sim::metrics::{
    MEASURE_SAMPLES, MeasureSettings, Measures, Stats, measure, orientation_error_stats,
};
use crate::sim::rates::RateLimits;
use crate::sim::{Controller, ControllerError, Interrupt, Log, Measurement, Simulator, Timed};
use crate::system::kinematic::{CommandInterface, KinematicPlant};
use crate::system::mobile::{MobileManipulator, MobilePlant};
use crate::system::push::Pushed;
use crate::system::{EulerLagrange, Limits, MechanicalModel, Perturbable, PhysicalPlant};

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
    /// A push on the tool (`[simulation.push]`): the largest distance from the path after
    /// it and the time to come back within 0.1 mm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub push: Option<PushMeasures>,
    /// The speed profile planned along the path (`[controller.speed_plan]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_plan: Option<PlanSummary>,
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

/// Runs a built simulation scenario (an analysis is [`ScenarioError::NotASimulation`]).
pub fn run(s: &Scenario, hooks: RunHooks) -> Result<Outcome, ScenarioError> {
    let sim = s.simulation()?;
    let pose_path = matches!(&sim.path, SimPath::Frame(l) if l.orientation.is_some());
    if pose_path && !matches!(sim.controller, ControllerChoice::PathFollowing(_)) {
        return Err(unsupported(
            "a pose path ([path.orientation]) is followed by kind = \"path_following\"",
        ));
    }
    match (&sim.robot, &sim.path, &sim.controller) {
        (Robot::TwoBlocks { .. }, SimPath::Axis, ControllerChoice::PathFollowing(settings)) => {
            blocks(sim, settings, hooks)
        }
        (Robot::Cpm(arm), SimPath::Frame(loaded), ControllerChoice::TrajectoryPid { pid, lambda0, rate }) => {
            let PathByDimension::P4(path) = &loaded.path else {
                return Err(unsupported(
                    "trajectory_pid follows a path in R⁴ (the CPM's wrist_pose)",
                ));
            };
            let reference = CpmPathReference::new(arm.clone(), path.curve().clone(), *lambda0, *rate, true)?;
            let limits = arm.limits();
            let controller = TrajectoryPid::new(pid, reference, &limits.u_min, &limits.u_max)?;
            let plant = sim.plant.build(arm)?;
            let x0 = arm_state(sim, &plant)?;
            let (log, times) = simulate_pushed(sim, plant, &x0, controller, hooks)?;
            Ok(finish(
                sim,
                log,
                Some(&times),
                path.curve(),
                path.length(),
                limits,
            ))
        }
        (Robot::Urdf(arm), SimPath::Frame(loaded), ControllerChoice::PathFollowing(settings))
            if loaded.orientation.is_some() =>
        {
            pose(sim, &arm.model, loaded, settings, hooks)
        }
        (
            _,
            SimPath::Frame(loaded) | SimPath::LevelSet { path: loaded, .. },
            ControllerChoice::PathFollowing(settings),
        ) => loaded.path.visit(Follow { sim, settings, hooks }),
        (Robot::Urdf(arm), SimPath::Frame(loaded), ControllerChoice::VelocityFollowing(settings)) => {
            let PathByDimension::P3(path) = &loaded.path else {
                return Err(unsupported("a URDF arm's tool point follows a path in R³"));
            };
            velocity(sim, &arm.model, path, settings, hooks)
        }
        (Robot::Urdf(arm), SimPath::Frame(loaded), ControllerChoice::OperationalSpace(settings)) => {
            let PathByDimension::P3(path) = &loaded.path else {
                return Err(unsupported("a URDF arm's tool point follows a path in R³"));
            };
            let controller = OperationalSpaceTracker::new(arm.model.clone(), path.clone(), settings)?;
            let plant = sim.plant.build(&arm.model)?;
            let x0 = arm_state(sim, &plant)?;
            let (log, times) = simulate_pushed(sim, plant, &x0, controller, hooks)?;
            Ok(finish(
                sim,
                log,
                Some(&times),
                path.curve(),
                path.length(),
                arm.model.limits(),
            ))
        }
        (Robot::Urdf(arm), SimPath::Stops(stops), ControllerChoice::PathFollowing(settings)) => {
            super::corner_stops::run(sim, &arm.model, stops, settings, hooks)
        }
        (Robot::Arm(model), SimPath::Stops(stops), ControllerChoice::PathFollowing(settings)) => {
            super::corner_stops::run(sim, model, stops, settings, hooks)
        }
        (_, SimPath::Stops(_), _) => Err(unsupported(
            "a path with corner stops is followed by kind = \"path_following\" on a fixed-base URDF or planar arm",
        )),
        _ => Err(unsupported("this robot, path and controller do not go together")),
    }
}

fn unsupported(what: &'static str) -> ScenarioError {
    ScenarioError::Unsupported { what }
}

/// A pose path (issue 17): the arm's tool frame follows the position path and the
/// orientation along it ([`crate::path::pose::PoseTube`]), the arm's model giving its pose
/// ([`crate::system::urdf::UrdfArm::pose_model`], set when the scenario was built).
fn pose(
    sim: &Simulation,
    model: &crate::system::ArmModel,
    loaded: &LoadedPath,
    settings: &ControllerSettings,
    hooks: RunHooks,
) -> Result<Outcome, ScenarioError> {
    let Some(tube) = loaded.pose_tube() else {
        return Err(unsupported(
            "a pose path is a spline in R³ with an orientation along it",
        ));
    };
    let tube = tube?;
    if sim.speed_plan.is_some() {
        return Err(unsupported("a speed plan along a pose path"));
    }
    let path = tube.position();
    let plant = sim.plant.build(model)?;
    let x0 = arm_state(sim, &plant)?;
    let limits = model.limits();
    let controller = PathFollower::new(
        EulerLagrange::new(model.clone()),
        tube.clone(),
        settings,
        limits,
        model.dof(),
    )?;
    let (log, times) = simulate_pushed(sim, plant, &x0, controller, hooks)?;
    let mut out = finish(sim, log, Some(&times), path.curve(), path.length(), limits);
    if let Some(m) = &mut out.measures {
        m.orientation_error = Some(orientation_error_stats(&out.log, &tube, sim.measures.settle_time));
    }
    Ok(out)
}

/// Path following at the path's dimension P.
struct Follow<'a> {
    sim: &'a Simulation,
    settings: &'a ControllerSettings,
    hooks: RunHooks<'a>,
}

impl PathVisitor for Follow<'_> {
    type Output = Result<Outcome, ScenarioError>;

    fn visit<const P: usize>(self, path: &AnyPath<P>) -> Self::Output {
        match &self.sim.robot {
            Robot::Cpm(arm) => self.arm(arm, path),
            Robot::Arm(arm) => self.arm(arm, path),
            Robot::Urdf(arm) => self.arm(&arm.model, path),
            Robot::MobileCpm(sys) => self.mobile(sys, path),
            Robot::MobileUrdf { system, .. } => self.mobile(system, path),
            Robot::TwoBlocks { .. } => Err(unsupported("the two blocks follow the axis")),
        }
    }
}

impl Follow<'_> {
    /// A fixed-base arm on the path's frame or on Chapter 3's level set.
    fn arm<const P: usize, M: Perturbable + Clone>(
        self,
        model: &M,
        path: &AnyPath<P>,
    ) -> Result<Outcome, ScenarioError> {
        let sim = self.sim;
        // The speed profile along the path, planned on pilot laps of the model.
        let mut planned_settings;
        let mut settings = self.settings;
        let mut plan_summary = None;
        let mut plan_start = None;
        if let Some(plan) = &sim.speed_plan {
            let velocity = plan.joint_velocity.clone().unwrap_or_default();
            let planned = plan_speed(sim, plan, &velocity, settings, model, path, self.hooks)?;
            planned_settings = settings.clone();
            planned_settings.along_path = Some(AlongPath(planned.profile.clone()));
            if plan.hold_joint_path {
                planned_settings.joint_path = Some(JointPathTracking {
                    reference: planned.joint_path.clone(),
                    bandwidth: plan.hold_bandwidth,
                });
            }
            settings = &planned_settings;
            plan_summary = Some(planned.summary);
            plan_start = planned.start.filter(|_| plan.start_on_plan);
        }
        let plant = sim.plant.build(model)?;
        let x0 = match plan_start {
            // At rest at the planned joint path's start.
            Some(q) => {
                let rest = vec![0.0; q.len()];
                plant.initial_state(&q, &rest)?.as_slice().to_vec()
            }
            None => arm_state(sim, &plant)?,
        };
        let limits = model.limits();
        let system = EulerLagrange::new(model.clone());
        let (log, times, length) = match &sim.path {
            SimPath::LevelSet { circle, .. } => {
                let v3 = |v: [f64; 3]| Vector3::new(v[0], v[1], v[2]);
                let level = LevelSetCircle::<P>::new(
                    v3(circle.center),
                    circle.radius,
                    v3(circle.axis1),
                    v3(circle.axis2),
                    &circle.psi,
                )?;
                let length = level.length();
                let controller = PathFollower::new(system, level, settings, limits, model.dof())?;
                let (log, times) = simulate_pushed(sim, plant, &x0, controller, self.hooks)?;
                (log, times, length)
            }
            _ => {
                let controller = PathFollower::new(system, path.clone(), settings, limits, model.dof())?;
                let (log, times) = simulate_pushed(sim, plant, &x0, controller, self.hooks)?;
                (log, times, path.length())
            }
        };
        if let (Some(summary), Some(profile)) = (&mut plan_summary, &settings.along_path) {
            summary.measure_speed(&log, &*profile.0, sim.measures.settle_time);
        }
        let mut out = finish(sim, log, Some(&times), path.curve(), length, limits);
        if let Some(plan) = &plan_summary {
            out.extras.warnings.extend(plan.warnings.iter().cloned());
        }
        out.extras.speed_plan = plan_summary;
        Ok(out)
    }

    /// An arm on a wheeled base (Chapter 5): the same [`PathFollower`] on the split of
    /// [`MobileManipulator`] (E6); the plant is the arm plant on the real base's effects.
    /// The outcome carries the mobile measures, the waist (joint 0) measured against the
    /// centre of its preferred range (else of its limits), the base distance from the
    /// path's centroid.
    fn mobile<const P: usize, A: Perturbable + Clone>(
        self,
        sys: &MobileManipulator<A>,
        path: &AnyPath<P>,
    ) -> Result<Outcome, ScenarioError> {
        let sim = self.sim;
        let layout = sys.layout();
        let limits = sys.limits();
        let plant = MobilePlant::new(sim.plant.build(sys.arm())?, sys, sim.plant.base.clone())?;
        let x0 = plant.initial_state(&sim.x0)?;
        let controller = PathFollower::new(
            sys.clone(),
            path.clone(),
            self.settings,
            limits,
            layout.config_dim(),
        )?;
        let (log, times) = simulate(sim, plant, &x0, controller, self.hooks)?;
        let mut out = finish(sim, log, Some(&times), path.curve(), path.length(), limits);
        let waist = match &self.settings.redundancy.bias {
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
                settle_time: sim.measures.settle_time,
                waist,
                centre: planar_centroid(path.curve(), 64),
                length: path.length(),
            },
        ));
        Ok(out)
    }
}

/// Example 3: two blocks on the axis.
fn blocks(
    sim: &Simulation,
    settings: &ControllerSettings,
    hooks: RunHooks,
) -> Result<Outcome, ScenarioError> {
    let Robot::TwoBlocks { model, limits } = &sim.robot else {
        return Err(unsupported("the axis is the two blocks' path"));
    };
    let plant = sim.plant.build(model)?;
    let x0 = arm_state(sim, &plant)?;
    let controller = PathFollower::new(
        EulerLagrange::new(model.clone()),
        Axis::default(),
        settings,
        limits,
        2,
    )?;
    let (log, _) = simulate(sim, plant, &x0, controller, hooks)?;
    let expected_x1 = expected_equilibrium(limits);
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
            blocks: Some(BlocksOutcome {
                expected_x1,
                final_x1: xf[0],
                x1_error: (xf[0] - expected_x1).abs(),
                final_eta1: xf[1],
                eta1_error: (xf[1] - eta1_ref).abs(),
            }),
            ..Extras::default()
        },
        log,
        measures: None,
        path_length: None,
    })
}

/// A velocity- or position-commanded arm: the kinematic plant under the velocity-level
/// path follower (streaming positions for a position interface).
fn velocity<M: MechanicalModel + Clone>(
    sim: &Simulation,
    model: &M,
    path: &AnyPath<3>,
    settings: &VelocitySettings,
    hooks: RunHooks,
) -> Result<Outcome, ScenarioError> {
    let Departure::Kinematic(plant_settings) = &sim.plant.departure else {
        return Err(unsupported("velocity following runs on a kinematic plant"));
    };
    let plant = KinematicPlant::new(model.clone(), plant_settings.clone())?;
    let n = model.dof();
    let x0 = plant.initial_state(&sim.x0[..n])?;
    let controller = VelocityFollower::new(model.clone(), path.clone(), settings, plant.velocity_limits())?;
    let limits = model.limits();
    let (log, times) = match plant_settings.command {
        CommandInterface::Velocity => simulate(sim, plant, &x0, controller, hooks)?,
        CommandInterface::Position { .. } => {
            let streaming = PositionStreaming::new(
                controller,
                sim.config.control_period,
                &limits.q_min,
                &limits.q_max,
            )?;
            simulate(sim, plant, &x0, streaming, hooks)?
        }
    };
    Ok(finish(
        sim,
        log,
        Some(&times),
        path.curve(),
        path.length(),
        limits,
    ))
}

/// [`simulate`] on `plant`, pushed when the scenario has a `[simulation.push]`.
pub(super) fn simulate_pushed<M: MechanicalModel, C: Controller>(
    sim: &Simulation,
    plant: crate::system::Plant<M>,
    x0: &[f64],
    controller: C,
    hooks: RunHooks,
) -> Result<(Log, Vec<f64>), ScenarioError> {
    match &sim.push {
        None => simulate(sim, plant, x0, controller, hooks),
        Some(push) => {
            let pushed = Pushed::new(plant, push.clone())?;
            let x0 = pushed.initial_state(x0)?;
            simulate(sim, pushed, &x0, controller, hooks)
        }
    }
}

/// The plant state of an arm plant at the scenario's x(0) = (q, q̇).
pub(super) fn arm_state<M: MechanicalModel>(
    sim: &Simulation,
    plant: &crate::system::Plant<M>,
) -> Result<Vec<f64>, ScenarioError> {
    let h = sim.x0.len() / 2;
    Ok(plant
        .initial_state(&sim.x0[..h], &sim.x0[h..])?
        .as_slice()
        .to_vec())
}

/// Checks the hooks each step, then steps the inner controller.
pub(super) struct Monitored<'a, C> {
    pub(super) inner: C,
    pub(super) hooks: RunHooks<'a>,
}

impl<C: Controller> Controller for Monitored<'_, C> {
    fn channels(&self) -> Vec<String> {
        self.inner.channels()
    }

    fn step(&mut self, t: f64, meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        if self.hooks.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(Box::new(Interrupt));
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

/// The measures and extras of a run made elsewhere — another simulator's plant (the
/// Python package's MuJoCo loop), a real robot's record — of a fixed-base arm scenario:
/// the log's outputs y (the plant's own tool positions) against the scenario's path by
/// the same global projection as [`run`]'s, with the scenario's settle time, speed
/// reference, joint limits and push. `step_times` are the controller's compute times per
/// step (s), when measured.
pub fn outcome_of_log(s: &Scenario, log: Log, step_times: Option<&[f64]>) -> Result<Outcome, ScenarioError> {
    let sim = s.simulation()?;
    let unfit = || unsupported("a log is measured against a fixed-base arm on a framed path");
    let model = match &sim.robot {
        Robot::Urdf(arm) => &arm.model,
        Robot::Arm(model) => model,
        _ => return Err(unfit()),
    };
    let SimPath::Frame(loaded) = &sim.path else {
        return Err(unfit());
    };
    let mismatch = |what: String| Err(ScenarioError::LogMismatch(what));
    let rows = log.len();
    if log.dof != model.dof() || log.output_dim != model.output_dim() {
        return mismatch(format!(
            "it has {} joints and a {}-dimensional output, the scenario's arm {} and {}",
            log.dof,
            log.output_dim,
            model.dof(),
            model.output_dim()
        ));
    }
    let widths = [
        ("state", log.state.len(), log.state_dim),
        ("output", log.output.len(), log.output_dim),
        ("command", log.command.len(), log.input_dim),
        ("input", log.input.len(), log.input_dim),
        ("report", log.report.len(), log.channels.len()),
    ];
    for (what, len, width) in widths {
        if len != rows * width {
            return mismatch(format!("{what} holds {len} numbers, not {rows} rows of {width}"));
        }
    }
    if log.state_dim < 2 * log.dof {
        return mismatch(format!(
            "a state of {} cannot hold q and q̇ of {} joints",
            log.state_dim, log.dof
        ));
    }
    // NaN times count as not increasing.
    if let Some(k) = log
        .time
        .windows(2)
        .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return mismatch(format!("the time does not increase at row {}", k + 1));
    }
    struct Measure<'a> {
        sim: &'a Simulation,
        log: Log,
        times: Option<&'a [f64]>,
        limits: &'a Limits,
    }
    impl PathVisitor for Measure<'_> {
        type Output = Outcome;
        fn visit<const P: usize>(self, path: &AnyPath<P>) -> Outcome {
            finish(
                self.sim,
                self.log,
                self.times,
                path.curve(),
                path.length(),
                self.limits,
            )
        }
    }
    Ok(loaded.path.visit(Measure {
        sim,
        log,
        times: step_times,
        limits: model.limits(),
    }))
}

/// Runs `controller` on `plant` from the plant state `x0`, timed and monitored; returns
/// the log and each step's compute time.
fn simulate<P: PhysicalPlant, C: Controller>(
    sim: &Simulation,
    plant: P,
    x0: &[f64],
    controller: C,
    hooks: RunHooks,
) -> Result<(Log, Vec<f64>), ScenarioError> {
    let mut simulator = Simulator::new(plant, sim.sensors.clone(), sim.config)?;
    let mut monitored = Monitored {
        inner: Timed::new(controller, simulator.steps_for(sim.duration)),
        hooks,
    };
    let log = simulator.run(&mut monitored, x0, sim.duration)?;
    Ok((log, monitored.inner.times))
}

/// The measures and extras of a run against `curve`.
pub(super) fn finish<const P: usize>(
    sim: &Simulation,
    log: Log,
    times: Option<&[f64]>,
    curve: &AnyCurve<P>,
    length: f64,
    limits: &Limits,
) -> Outcome {
    let settings = MeasureSettings {
        settle_time: sim.measures.settle_time,
        // A planned profile has no constant speed to hold (its error: PlanSummary).
        speed_reference: sim.measures.speed_reference.filter(|_| sim.speed_plan.is_none()),
        joint_limits: (&limits.q_min, &limits.q_max),
        length,
        step_times: times,
        rate_limits: sim.speed_plan.as_ref().and_then(|p| {
            p.joint_velocity.as_deref().map(|velocity| RateLimits {
                velocity,
                acceleration: &p.joint_acceleration,
            })
        }),
        closed: crate::path::Curve::is_closed(curve),
    };
    let measures = measure(&log, curve, &settings);
    let initial_cross_track = (!log.is_empty()).then(|| {
        let y = Vector::<P>::from_column_slice(&log.output(0)[..P]);
        global_search(curve, &y, MEASURE_SAMPLES).distance
    });
    // The wrist position alone (R³) for the CPM's P = 4 output, where the curve's
    // projection to R³ is a curve of the same kind.
    let wrist_pose = matches!(&sim.robot, Robot::Cpm(arm) if arm.output_dim() == 4);
    let position_cross_track = match curve {
        AnyCurve::Ellipse(e) if wrist_pose => {
            let head = |v: &Vector<P>| Vector::<3>::new(v[0], v[1], v[2]);
            let (u, w) = e.axes();
            Ellipse::new(head(e.center()), head(u), head(w))
                .ok()
                .map(|c| measure(&log, &AnyCurve::Ellipse(c), &settings).cross_track)
        }
        _ => None,
    };
    let push = sim
        .push
        .as_ref()
        .map(|p| push_measures(&log, curve, p, &RecoverySettings::default()));
    Outcome {
        log,
        measures: Some(measures),
        extras: Extras {
            initial_cross_track,
            position_cross_track,
            warnings: sim.warnings.clone(),
            push,
            ..Extras::default()
        },
        path_length: Some(length),
    }
}
