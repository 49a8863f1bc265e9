//! `[controller.speed_plan]`: the speed profile along the path that the tangential loop
//! follows, planned from the model before the run (issue 18, item 1).
//!
//! ```text
//! model ──> pilot lap on the model (PathFollower, ξ → 0) ──> q(s) of a full lap
//!        ──> JointPath (cubic spline in s) ──> plan (TOPP-RA, crate::planning)
//!        ──> v(s) = η2_ref along the path ──> [refine: another pilot at v(s), re-plan]
//! ```
//!
//! **Why a pilot lap.** The joint path q(s) the tool's path is traversed with is not a
//! function of the path alone: on a redundant arm the redundancy resolution (4.17)-(4.19)
//! chooses it, and the joint-limit bias acts through dynamics. "The joint path the
//! redundancy resolution gives at ξ = 0" is what the controller itself does on a perfect
//! model once the tool is on the path, so that is what is recorded: the same controller,
//! on [`Plant::perfect`] of the model with exact sensors, from the scenario's initial
//! state, lap after lap after the settle time until a lap closes (`closure_tolerance`). Its q along the controller's
//! arclength η1 (on a perfect model η1 is the plant's true arclength) is resampled on a
//! uniform grid by cubic Hermite interpolation (q and dq/ds = q̇/η̇1 at the log's
//! rows). A closed path's lap does not close exactly while the internal motion still
//! settles; its mismatch q(L) − q(0) is removed linearly over the lap (and reported).
//!
//! Because the internal motion depends on the speed (the bias has less time to act at
//! speed), `refine` more pilots run at the planned profile, each re-planned on its own
//! q(s): a fixed-point iteration whose last profile the run uses.
//!
//! **Limits.** Joint velocity (default: the URDF's) and acceleration limits, each times
//! `margin` (< 1 leaves the feedback room for what the model does not know: the plant's
//! inertia error, friction, the start); the tool speed cap; a constant process speed;
//! and, for torque-driven arms, the input bounds as TOPP-RA's linear rows: with
//! M(q), the bias C(q, q̇)q̇ + G(q) and the input matrix A(q) of (2.2),
//!
//! ```text
//! u = A⁻¹ (M q' s̈ + (M q'' + C(q, q')q') ṡ² + G),
//! ```
//!
//! each input within `margin` times its bounds. C(q, q')q' is read off the model's bias
//! at q̇ = q' and 2q' (the bias is quadratic in q̇ unless the model has its own viscous
//! term, which the rows cannot hold and which is then refused).
//!
//! The start of the run stays the tangential law's time profile: η2_ref = ρ(t)·v(η1)
//! with ρ rising from 0 to 1 over its rise time ([`crate::control::outer`]).

use std::sync::Arc;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::runner::{Monitored, RunHooks};
use crate::control::outer::{AlongPath, SpeedAlongPath, SpeedProfile, TangentialLaw};
use crate::control::{ControllerSettings, PathFollower};
use crate::path::TubeMap;
use crate::path::any::AnyCurve;
use crate::path::file::AnyPath;
use crate::planning::{
    Ends, JointPath, Limits as PlanLimits, LinearConstraint, PathSpeed, SampledJointPath,
    smoothed_within_limits,
};
use crate::scenario::ScenarioError;
use crate::scenario::built::Simulation;
use crate::sim::{Log, SensorConfig, Simulator};
use crate::system::{DynamicsTerms, EulerLagrange, MechanicalModel, Perturbable, Plant};

/// What the profile optimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PlanObjective {
    /// The fastest profile within the limits (TOPP-RA).
    #[default]
    TimeOptimal,
    /// A constant process speed (`process_speed`) wherever the limits allow it, slower
    /// only where one forces it.
    ProcessSpeed,
    /// A G-code path's feeds: each move at its `F` wherever the limits allow it, slower
    /// only where one forces it, changing feed at the corners ([`crate::path::feed`]).
    Feed,
}

/// `[controller.speed_plan]`: how the speed profile along the path is planned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpeedPlanSettings {
    /// Time-optimal, a constant process speed, or a G-code path's feeds.
    #[serde(default)]
    pub objective: PlanObjective,
    /// The constant speed of `objective = "process_speed"` (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub process_speed: Option<f64>,
    /// Joint velocity limits (rad/s or m/s, one per joint; default: the URDF's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_velocity: Option<Vec<f64>>,
    /// Joint acceleration limits (rad/s² or m/s², one per joint).
    pub joint_acceleration: Vec<f64>,
    /// Plan against the input bounds too (torque-driven arms: the URDF's efforts).
    #[serde(default = "yes")]
    pub input_bounds: bool,
    /// The fraction of every limit the plan may use, in (0, 1]: the rest is the
    /// feedback's room for the model's error.
    #[serde(default = "default_margin")]
    pub margin: f64,
    /// A tool speed cap (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool_speed: Option<f64>,
    /// Grid points along the path (the profile's resolution).
    #[serde(default = "default_grid")]
    pub grid: usize,
    /// Pilot laps at the planned profile after the first at the tangential law's speed,
    /// each re-planned on its own joint path.
    #[serde(default = "default_refine")]
    pub refine: usize,
    /// A closed path's pilot runs lap after lap until its last lap closes to within this
    /// (the largest |q(L) − q(0)| over the joints, rad or m): the internal motion the
    /// joint-limit bias drives has then settled onto its periodic orbit.
    #[serde(default = "default_closure_tolerance")]
    pub closure_tolerance: f64,
    /// The most laps a pilot runs after the settle time before it gives up.
    #[serde(default = "default_max_laps")]
    pub max_laps: usize,
    /// Start the run at rest at the planned joint path's configuration at the initial
    /// arclength (closed paths; the initial state must be on the path), as a real arm is
    /// first moved to the start of its joint path: the run then begins on the periodic
    /// joint path the plan was made for, without the internal motion that settles onto
    /// it from elsewhere (which the plan does not know of and which adds joint speed).
    #[serde(default)]
    pub start_on_plan: bool,
    /// Hold the planned joint path in the null space during the run
    /// ([`crate::control::joint_reference`]), so the arm takes the joint path the plan
    /// was made on whatever its speed and the model's error (needs the inertia metric).
    /// Without it the joint-limit bias leaves an internal motion that depends on both.
    #[serde(default = "yes")]
    pub hold_joint_path: bool,
    /// Make s̈ continuous by averaging the time-optimal profile over ±`smoothing` of
    /// arclength after eroding it ([`PathSpeed::smoothed`]: never faster than the plan
    /// anywhere), m; 0 keeps the bang-bang profile.
    #[serde(default)]
    pub smoothing: f64,
    /// Re-check the smoothed profile against the limits and plan again, tighter where
    /// the smoothing went past one ([`crate::planning::recheck`]), up to
    /// [`RECHECK_PLANS`] plans; false keeps the first smoothed profile.
    #[serde(default = "yes")]
    pub recheck: bool,
    /// The bandwidth ω of that tracking (rad/s).
    #[serde(default = "default_hold_bandwidth")]
    pub hold_bandwidth: f64,
}

fn yes() -> bool {
    true
}

/// The most plans the re-check of a smoothed profile makes.
pub const RECHECK_PLANS: usize = 12;
fn default_margin() -> f64 {
    0.9
}
fn default_grid() -> usize {
    1000
}
fn default_refine() -> usize {
    1
}
fn default_closure_tolerance() -> f64 {
    1e-3
}
fn default_hold_bandwidth() -> f64 {
    30.0
}
fn default_max_laps() -> usize {
    12
}

impl SpeedPlanSettings {
    /// The limits the plan uses: each of `velocity` (the resolved joint velocity
    /// limits) and the acceleration limits times the margin, and the caps.
    fn plan_limits(&self, velocity: &[f64]) -> PlanLimits {
        let scaled = |v: &[f64]| v.iter().map(|x| x * self.margin).collect::<Vec<_>>();
        let mut limits = PlanLimits::new(scaled(velocity), scaled(&self.joint_acceleration));
        limits.tool_speed = self.tool_speed;
        if self.objective == PlanObjective::ProcessSpeed {
            limits.process_speed = self.process_speed;
        }
        limits
    }
}

/// Why a speed plan could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SpeedPlanError {
    /// The planner refused the joint path or found no feasible profile.
    #[error("speed plan: {0}")]
    Plan(#[from] crate::planning::PlanError),
    /// The pilot lap on the model did not give a joint path.
    #[error("speed plan: the pilot lap on the model {0}")]
    Pilot(String),
    /// The input rows need a bias quadratic in q̇.
    #[error(
        "speed plan: input_bounds needs the model's bias C(q, q̇)q̇ + G(q) quadratic in q̇, but the model has \
         a viscous term ({value:.3e} at joint {joint}); set input_bounds = false"
    )]
    ViscousModel {
        /// The joint.
        joint: usize,
        /// The linear term's size.
        value: f64,
    },
    /// A model evaluation failed at a grid point.
    #[error("speed plan: the model at s = {s:.4} m: {source}")]
    Model {
        /// The arclength.
        s: f64,
        /// The failure.
        source: crate::system::SystemError,
    },
}

/// What the planning did, for the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanSummary {
    /// The planned time of one lap (closed) or of the path (open), s.
    pub traversal_time: f64,
    /// The planned largest and smallest speed (m/s).
    pub max_speed: f64,
    /// See `max_speed`.
    pub min_speed: f64,
    /// Pilot laps run (1 + refine).
    pub pilots: usize,
    /// The largest |q(L) − q(0)| of the last pilot's lap (rad or m), removed before
    /// planning.
    pub closure: f64,
    /// The margin the limits were scaled by.
    pub margin: f64,
    /// Planned traversal time of each pilot's joint path (s), in order: how the
    /// refinement converged.
    pub history: Vec<f64>,
    /// The run's η2 − v(η1) after the settle time: RMS and largest magnitude (m/s); the
    /// measures' `speed_error` is against no constant reference when a plan is used.
    pub speed_error_rms: f64,
    /// See `speed_error_rms`.
    pub speed_error_max: f64,
    /// The planned time of one lap with the time-optimal profile before smoothing (s).
    pub optimal_time: f64,
    /// Plans the re-check of the smoothed profile made (1: it was within the limits).
    pub recheck_plans: usize,
    /// The largest use of any limit by the smoothed profile the run follows, in the
    /// plan's own kinematics (1: at a limit times the margin).
    pub row_use: f64,
    /// A speed asked for that the limits do not allow (a cap above what they allow, a
    /// process speed or feed held on only part of the path), with the achievable speed.
    pub warnings: Vec<String>,
}

impl PlanSummary {
    /// Fills the speed error of a run from its log (η1, η2) against `profile`.
    pub fn measure_speed(&mut self, log: &Log, profile: &dyn SpeedAlongPath, settle: f64) {
        let (Some(eta1), Some(eta2)) = (log.channel("eta1"), log.channel("eta2")) else {
            return;
        };
        let (mut sum, mut max, mut count) = (0.0, 0.0_f64, 0usize);
        for ((t, s), v) in log.time.iter().zip(&eta1).zip(&eta2) {
            if *t >= settle {
                let e = v - profile.speed_at(*s).0;
                sum += e * e;
                max = max.max(e.abs());
                count += 1;
            }
        }
        if count > 0 {
            self.speed_error_rms = (sum / count as f64).sqrt();
            self.speed_error_max = max;
        }
    }
}

/// A planned profile and what planning it did.
#[derive(Debug, Clone)]
pub struct PlannedSpeed {
    /// v(s).
    pub profile: Arc<PathSpeed>,
    /// The summary.
    pub summary: PlanSummary,
    /// The planned joint path's q at the pilot's initial arclength (closed paths).
    pub start: Option<Vec<f64>>,
    /// The joint path the profile was planned on, q(s), q'(s), q''(s).
    pub joint_path: Arc<SampledJointPath>,
}

/// A pilot's lap resampled on the planning grid.
struct Lap {
    /// Arclengths 0..=L.
    grid: Vec<f64>,
    /// q at the grid points (closure removed).
    q: Vec<Vec<f64>>,
    /// The closure mismatch removed.
    closure: f64,
    /// The pilot's initial arclength η1(0).
    s0: f64,
}

impl Lap {
    /// q at arclength `s` (mod L on a closed path), linear between grid points (the
    /// grid is fine enough: L/999 on the default grid).
    fn q_at(&self, s: f64) -> Vec<f64> {
        let length = self.grid[self.grid.len() - 1];
        let s = s.rem_euclid(length);
        let k = self
            .grid
            .partition_point(|&g| g <= s)
            .clamp(1, self.grid.len() - 1)
            - 1;
        let w = (s - self.grid[k]) / (self.grid[k + 1] - self.grid[k]);
        self.q[k]
            .iter()
            .zip(&self.q[k + 1])
            .map(|(a, b)| a + w * (b - a))
            .collect()
    }
}

/// Plans the speed profile of `settings`' tangential law along `path` for `model`
/// (see the module docs). `velocity` are the joint velocity limits.
///
/// # Errors
///
/// [`SpeedPlanError`] (as [`ScenarioError::SpeedPlan`]) when the pilot gives no lap or
/// the planner finds no profile; the pilot's own failures as their kinds.
pub fn plan_speed<const P: usize, M: Perturbable + Clone>(
    sim: &Simulation,
    plan_settings: &SpeedPlanSettings,
    velocity: &[f64],
    settings: &ControllerSettings,
    model: &M,
    path: &AnyPath<P>,
    hooks: RunHooks,
) -> Result<PlannedSpeed, ScenarioError> {
    let TangentialLaw::SpeedPi { reference, .. } = settings.tangential else {
        return Err(
            SpeedPlanError::Pilot("needs the speed PI (tangential.law = \"speed_pi\")".into()).into(),
        );
    };
    let mut limits = plan_settings.plan_limits(velocity);
    let length = path.length();
    let closed = crate::path::Curve::is_closed(path.curve());
    let mut pilot_settings = settings.clone();
    pilot_settings.along_path = None;
    let mut history = Vec::new();
    let mut optimal_time = f64::NAN;
    let mut recheck = (0, f64::NAN);
    let mut planned: Option<(Arc<PathSpeed>, Lap, JointPath)> = None;
    for _ in 0..=plan_settings.refine {
        let lap_time = planned
            .as_ref()
            .map_or(length / reference.final_speed(), |(p, _, _)| p.traversal_time());
        let lap = settled_lap(sim, plan_settings, &pilot_settings, model, path, lap_time, hooks)?;
        let (grid, q) = (&lap.grid, &lap.q);
        let joint_path = if closed {
            JointPath::from_positions_periodic(grid, q)
        } else {
            JointPath::from_positions(grid, q)
        }
        .map_err(SpeedPlanError::Plan)?;
        let rows = if plan_settings.input_bounds {
            input_rows(model, grid, q, &joint_path, plan_settings.margin)?
        } else {
            Vec::new()
        };
        let ends = if closed { Ends::Periodic } else { Ends::Rest };
        if plan_settings.objective == PlanObjective::Feed {
            limits.speed_along = Some(feeds_on_grid(sim, path, grid)?);
        }
        let checks = if plan_settings.recheck { RECHECK_PLANS } else { 1 };
        let smoothed =
            smoothed_within_limits(&joint_path, &limits, &rows, ends, plan_settings.smoothing, checks)
                .map_err(SpeedPlanError::Plan)?;
        optimal_time = smoothed.optimal.traversal_time();
        recheck = (smoothed.plans, smoothed.worst);
        let profile = Arc::new(smoothed.profile);
        history.push(profile.traversal_time());
        pilot_settings.along_path = Some(AlongPath(profile.clone()));
        planned = Some((profile, lap, joint_path));
    }
    let (profile, lap, joint_path) = planned.expect("the loop runs at least once");
    let warnings = unreachable_speeds(plan_settings, &limits, &profile);
    let joint_path =
        Arc::new(SampledJointPath::new(&lap.q, &joint_path, closed).map_err(SpeedPlanError::Plan)?);
    let speeds = profile.squared_speeds();
    let max_speed = speeds.iter().fold(0.0_f64, |m, x| m.max(x.sqrt()));
    let min_speed = speeds.iter().fold(f64::INFINITY, |m, x| m.min(x.sqrt()));
    Ok(PlannedSpeed {
        summary: PlanSummary {
            traversal_time: profile.traversal_time(),
            max_speed,
            min_speed,
            pilots: plan_settings.refine + 1,
            closure: lap.closure,
            margin: plan_settings.margin,
            history,
            speed_error_rms: f64::NAN,
            speed_error_max: f64::NAN,
            optimal_time,
            recheck_plans: recheck.0,
            row_use: recheck.1,
            warnings,
        },
        profile,
        start: closed.then(|| lap.q_at(lap.s0)),
        joint_path,
    })
}

/// The program's feed at every grid arclength (`objective = "feed"`; the scenario's
/// check made sure the path is a program with a feed on every move).
fn feeds_on_grid<const P: usize>(
    sim: &Simulation,
    path: &AnyPath<P>,
    grid: &[f64],
) -> Result<Vec<f64>, ScenarioError> {
    let missing = || SpeedPlanError::Pilot("objective = \"feed\" needs a G-code path with its feeds".into());
    let feeds = sim
        .path
        .loaded()
        .and_then(|l| l.feeds.as_ref())
        .ok_or_else(missing)?;
    let AnyCurve::Blended(curve) = path.curve() else {
        return Err(missing().into());
    };
    grid.iter()
        .map(|&s| {
            let (k, lambda) = path.arclength().locate(path.curve(), s);
            feeds.cap_at(curve, k, lambda).ok_or_else(|| missing().into())
        })
        .collect()
}

/// What of the speeds asked for the planned `profile` does not reach (issue 18): a tool
/// speed cap it never reaches; a process speed or a program's feeds it holds on less
/// than [`HELD_SHARE`] of the path (slowing down into a bend or a slower move is what
/// they ask for; most of the path below them is a speed the robot does not have), each
/// with what the limits allow. An open path's rest ends are not counted against it.
fn unreachable_speeds(settings: &SpeedPlanSettings, limits: &PlanLimits, profile: &PathSpeed) -> Vec<String> {
    let speeds: Vec<f64> = profile
        .squared_speeds()
        .iter()
        .map(|x| x.max(0.0).sqrt())
        .collect();
    let grid = profile.grid();
    let fastest = speeds.iter().fold(0.0_f64, |m, &v| m.max(v));
    let mut warnings = Vec::new();
    // Below the cap by more than the planner's rounding.
    let below = |v: f64, cap: f64| v < cap * (1.0 - 1e-3);
    if let Some(cap) = settings.tool_speed.filter(|&c| below(fastest, c)) {
        warnings.push(format!(
            "controller.speed_plan.tool_speed = {cap} m/s is above what the limits allow along this path: \
             the plan's fastest is {fastest:.4} m/s"
        ));
    }
    let asked: Option<(&str, Vec<f64>)> = match settings.objective {
        PlanObjective::ProcessSpeed => limits
            .process_speed
            .map(|v| ("process_speed", vec![v; speeds.len()])),
        PlanObjective::Feed => limits.speed_along.clone().map(|v| ("the program's feeds", v)),
        PlanObjective::TimeOptimal => None,
    };
    if let Some((what, asked)) = asked {
        let length = profile.length();
        // An open path's profile starts and ends at rest: its ramps are not a shortfall.
        let interior = |i: usize| profile.is_periodic() || (i > 0 && i + 1 < speeds.len());
        let short: Vec<usize> = (0..speeds.len())
            .filter(|&i| interior(i) && below(speeds[i], asked[i]))
            .collect();
        let shortfall = short.iter().map(|&i| cell(grid, i)).sum::<f64>() / length;
        if !short.is_empty() && 1.0 - shortfall < HELD_SHARE {
            let held = 1.0 - shortfall;
            // What the limits do allow where they fall short: the fastest speed there.
            let &best = short
                .iter()
                .max_by(|&&a, &&b| speeds[a].total_cmp(&speeds[b]))
                .expect("not empty");
            warnings.push(format!(
                "{what}: the limits allow {} on {:.1} % of the path; where they do not, the plan reaches at most \
                 {:.4} m/s (at s = {:.4} m, {:.4} m/s asked)",
                if what == "process_speed" { "it" } else { "them" },
                100.0 * held.max(0.0),
                speeds[best],
                grid[best],
                asked[best]
            ));
        }
    }
    warnings
}

/// Below this share of the path at a process speed or feed, the plan warns.
pub const HELD_SHARE: f64 = 0.9;

/// The arclength grid point `i` stands for: half of each neighbouring interval.
fn cell(grid: &[f64], i: usize) -> f64 {
    let left = if i > 0 { grid[i] - grid[i - 1] } else { 0.0 };
    let right = grid.get(i + 1).map_or(0.0, |g| g - grid[i]);
    0.5 * (left + right)
}

/// A pilot's joint path: for a closed path, pilots of 2, 4, 8, … laps of `lap_time`
/// after the settle time until the last lap closes within the tolerance (or
/// `max_laps` is reached: an error naming the closure); an open path's one pilot.
#[allow(clippy::too_many_arguments)]
fn settled_lap<const P: usize, M: Perturbable + Clone>(
    sim: &Simulation,
    plan_settings: &SpeedPlanSettings,
    settings: &ControllerSettings,
    model: &M,
    path: &AnyPath<P>,
    lap_time: f64,
    hooks: RunHooks,
) -> Result<Lap, ScenarioError> {
    let length = path.length();
    let closed = crate::path::Curve::is_closed(path.curve());
    let settle = sim.measures.settle_time;
    let mut laps = 2;
    loop {
        let log = pilot(sim, settings, model, path, laps as f64 * lap_time, hooks)?;
        let lap = lap_positions(&log, length, closed, plan_settings.grid, settle)?;
        if !closed || lap.closure <= plan_settings.closure_tolerance {
            return Ok(lap);
        }
        if laps >= plan_settings.max_laps {
            return Err(SpeedPlanError::Pilot(format!(
                "did not settle onto a periodic joint path in {laps} laps: the last lap closes to {:.3e} \
                 (closure_tolerance = {:.1e}); raise max_laps or closure_tolerance",
                lap.closure, plan_settings.closure_tolerance
            ))
            .into());
        }
        laps = (2 * laps).min(plan_settings.max_laps);
    }
}

/// The controller of `settings` on the perfect model with exact sensors, from the
/// scenario's initial state, for the settle time (or the start, if longer) and then
/// `laps_time` and a little more (so the last lap is complete).
fn pilot<const P: usize, M: Perturbable + Clone>(
    sim: &Simulation,
    settings: &ControllerSettings,
    model: &M,
    path: &AnyPath<P>,
    laps_time: f64,
    hooks: RunHooks,
) -> Result<Log, ScenarioError> {
    let plant = Plant::perfect(model.clone());
    let h = sim.x0.len() / 2;
    let x0 = plant.initial_state(&sim.x0[..h], &sim.x0[h..])?;
    let rise = match settings.tangential {
        TangentialLaw::SpeedPi { reference, .. } => match reference {
            SpeedProfile::SmoothStart { rise_time, .. } => rise_time,
            SpeedProfile::Constant { .. } => 0.0,
        },
        TangentialLaw::PositionPd { .. } => 0.0,
    };
    let duration = sim.measures.settle_time.max(rise) + 1.05 * laps_time;
    // The pilot is held to the runs' own bound on the log (a slow first pilot, e.g. a
    // tiny reference speed, would otherwise ask for any length).
    let steps = duration / sim.config.control_period;
    if !(steps.is_finite() && steps <= crate::scenario::MAX_CONTROL_STEPS) {
        return Err(SpeedPlanError::Pilot(format!(
            "would need {duration:.3e} s of simulated time ({steps:.3e} control steps, more than {:.0e}): its laps \
             run at the tangential reference's speed or the plan's; raise tangential.reference.speed",
            crate::scenario::MAX_CONTROL_STEPS
        ))
        .into());
    }
    let controller = PathFollower::new(
        EulerLagrange::new(model.clone()),
        path.clone(),
        settings,
        model.limits(),
        model.dof(),
    )?;
    let mut simulator = Simulator::new(plant, SensorConfig::exact(model.dof()), sim.config)?;
    // Interruptible as the run is (no progress: the bar counts the run's steps).
    let mut monitored = Monitored {
        inner: controller,
        hooks: RunHooks {
            progress: None,
            cancel: hooks.cancel,
        },
    };
    Ok(simulator.run(&mut monitored, x0.as_slice(), duration)?)
}

/// The pilot's q on a uniform grid of `points` over its last full lap after `settle`
/// (closed: the last length L it ran, with its mismatch removed; open: the
/// whole path, which the pilot must have reached the end of), and that mismatch.
fn lap_positions(
    log: &Log,
    length: f64,
    closed: bool,
    points: usize,
    settle: f64,
) -> Result<Lap, SpeedPlanError> {
    let missing = |what: &str| SpeedPlanError::Pilot(format!("logged no {what}"));
    let eta1 = log.channel("eta1").ok_or_else(|| missing("η1"))?;
    let eta2 = log.channel("eta2").ok_or_else(|| missing("η2"))?;
    let n = log.dof;
    // Unwrapped arclength along a closed path.
    let mut s = Vec::with_capacity(eta1.len());
    let mut offset = 0.0;
    for (k, &e) in eta1.iter().enumerate() {
        if k > 0 && closed {
            let last = eta1[k - 1];
            if e - last < -0.5 * length {
                offset += length;
            } else if e - last > 0.5 * length {
                offset -= length;
            }
        }
        s.push(e + offset);
    }
    let first = log.time.iter().position(|&t| t >= settle).unwrap_or(log.len());
    if first + 2 >= log.len() {
        return Err(SpeedPlanError::Pilot("ended before the settle time".into()));
    }
    // The lap: the last length L of the pilot (closed), or the whole path (open).
    let last = s[s.len() - 1];
    let (start, end) = if closed {
        (last - length, last)
    } else {
        (0.0, length)
    };
    if closed && start < s[first] {
        return Err(SpeedPlanError::Pilot(format!(
            "did not complete a lap after the settle time (from s = {:.4} m to {last:.4} m, the length is {length:.4} m)",
            s[first]
        )));
    }
    // The rows of the lap: s increasing through [start, end].
    let from = (first..s.len())
        .rev()
        .find(|&k| s[k] <= start)
        .ok_or_else(|| SpeedPlanError::Pilot(format!("never passed s = {start:.4} m")))?;
    let to = (from..s.len())
        .find(|&k| s[k] >= end)
        .ok_or_else(|| SpeedPlanError::Pilot(format!("never reached s = {end:.4} m")))?;
    if let Some(k) = (from..to).find(|&k| s[k + 1] <= s[k]) {
        return Err(SpeedPlanError::Pilot(format!(
            "went backwards along the path at t = {:.4} s (η1 from {:.6} to {:.6} m)",
            log.time[k],
            s[k],
            s[k + 1]
        )));
    }
    let points = points.max(4);
    let grid: Vec<f64> = (0..points)
        .map(|i| length * i as f64 / (points - 1) as f64)
        .collect();
    // A grid point's place in the lap: a closed path's grid point g is the lap's point
    // ≡ g modulo L, a fraction w of the way through the lap.
    let place = |g: f64| {
        if closed {
            let w = ((g - start).rem_euclid(length) / length).clamp(0.0, 1.0);
            (start + w * length, w)
        } else {
            (g, g / length)
        }
    };
    let lap = &s[from..=to];
    let mut q = Vec::with_capacity(points);
    for &g in &grid {
        let (target, _) = place(g);
        let k = from + lap.partition_point(|&x| x < target).clamp(1, lap.len() - 1) - 1;
        q.push(hermite(log, n, &s, &eta2, k, target));
    }
    let mut closure = 0.0_f64;
    if closed {
        // q(end) − q(start) of the lap, removed linearly through it.
        let k_end = to - 1;
        let q_end = hermite(log, n, &s, &eta2, k_end, end);
        let q_start = hermite(log, n, &s, &eta2, from, start);
        let mismatch: Vec<f64> = (0..n).map(|j| q_end[j] - q_start[j]).collect();
        closure = mismatch.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
        for (i, row) in q.iter_mut().enumerate() {
            let (_, w) = place(grid[i]);
            for (j, v) in row.iter_mut().enumerate() {
                *v -= w * mismatch[j];
            }
        }
        q[points - 1] = q[0].clone();
    }
    Ok(Lap {
        grid,
        q,
        closure,
        s0: eta1[0],
    })
}

/// q at arclength `target` between rows k and k+1 by cubic Hermite interpolation in s,
/// with dq/ds = q̇/η̇1 (η̇1 = η2) at the rows.
fn hermite(log: &Log, n: usize, s: &[f64], eta2: &[f64], k: usize, target: f64) -> Vec<f64> {
    let (s0, s1) = (s[k], s[k + 1]);
    let h = s1 - s0;
    let t = ((target - s0) / h).clamp(0.0, 1.0);
    let (x0, x1) = (log.state(k), log.state(k + 1));
    let (h00, h10, h01, h11) = (
        (1.0 + 2.0 * t) * (1.0 - t) * (1.0 - t),
        t * (1.0 - t) * (1.0 - t),
        t * t * (3.0 - 2.0 * t),
        t * t * (t - 1.0),
    );
    let slope = |x: &[f64], j: usize, v: f64| if v > 1e-9 { x[n + j] / v } else { 0.0 };
    (0..n)
        .map(|j| {
            let (d0, d1) = (slope(x0, j, eta2[k]), slope(x1, j, eta2[k + 1]));
            h00 * x0[j] + h10 * h * d0 + h01 * x1[j] + h11 * h * d1
        })
        .collect()
}

/// The input bounds as TOPP-RA rows at the grid points (see the module docs), each
/// input within `margin` times its bounds.
fn input_rows<M: MechanicalModel>(
    model: &M,
    grid: &[f64],
    q: &[Vec<f64>],
    path: &JointPath,
    margin: f64,
) -> Result<Vec<LinearConstraint>, SpeedPlanError> {
    let (n, m) = (model.dof(), model.input_dim());
    if m != n {
        return Err(SpeedPlanError::Pilot(format!(
            "has {m} inputs for {n} joints: input_bounds needs one input per joint; set input_bounds = false"
        )));
    }
    let mut ws = model.workspace();
    let mut terms = DynamicsTerms::zeros(n, m);
    let points = grid.len();
    let mut rows: Vec<LinearConstraint> = (0..m)
        .map(|j| {
            let limits = model.limits();
            LinearConstraint {
                a: vec![0.0; points],
                b: vec![0.0; points],
                c: vec![0.0; points],
                lower: limits.u_min[j] * margin,
                upper: limits.u_max[j] * margin,
            }
        })
        .collect();
    let zero = vec![0.0; n];
    for i in 0..points {
        let at = |source| SpeedPlanError::Model { s: grid[i], source };
        let dq = path.dq(i);
        let twice: Vec<f64> = dq.iter().map(|v| 2.0 * v).collect();
        model
            .dynamics_terms(&mut ws, &q[i], &zero, &mut terms)
            .map_err(at)?;
        let gravity = terms.bias.clone();
        model
            .dynamics_terms(&mut ws, &q[i], &twice, &mut terms)
            .map_err(at)?;
        let bias2 = terms.bias.clone();
        model.dynamics_terms(&mut ws, &q[i], dq, &mut terms).map_err(at)?;
        let bias1 = terms.bias.clone();
        // bias(q, α q') = α² Q + α D + G.
        let quadratic = (&bias2 - 2.0 * &bias1 + &gravity) * 0.5;
        let linear = &bias1 - &quadratic - &gravity;
        let scale = 1.0 + quadratic.amax() + gravity.amax();
        if let Some(joint) = (0..n).find(|&j| linear[j].abs() > 1e-9 * scale) {
            return Err(SpeedPlanError::ViscousModel {
                joint,
                value: linear[joint],
            });
        }
        let ddq = nalgebra::DVector::from_column_slice(path.ddq(i));
        let dqv = nalgebra::DVector::from_column_slice(dq);
        let a_tau = &terms.mass * &dqv;
        let b_tau = &terms.mass * &ddq + &quadratic;
        // u = A⁻¹ τ (A square: one input per joint).
        let lu = terms.input.clone().lu();
        let solve = |v: &nalgebra::DVector<f64>| lu.solve(v);
        let (Some(a), Some(b), Some(c)) = (solve(&a_tau), solve(&b_tau), solve(&gravity)) else {
            return Err(SpeedPlanError::Pilot(format!(
                "reached a configuration where the input matrix A(q) is singular (s = {:.4} m)",
                grid[i]
            )));
        };
        for (j, row) in rows.iter_mut().enumerate() {
            row.a[i] = a[j];
            row.b[i] = b[j];
            row.c[i] = c[j];
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::plan;

    /// A one-joint "arm" whose joint is the arclength (q = s over 1 m), its velocity
    /// limited to 0.5 m/s and its acceleration to 2 m/s², with `settings`' caps.
    fn profile(settings: &SpeedPlanSettings, ends: Ends) -> (PlanLimits, PathSpeed) {
        let grid: Vec<f64> = (0..=200).map(|i| i as f64 / 200.0).collect();
        let q: Vec<[f64; 1]> = grid.iter().map(|&s| [s]).collect();
        let path = JointPath::from_positions(&grid, &q).expect("a joint path");
        let limits = settings.plan_limits(&[0.5]);
        let speed = plan(&path, &limits, &[], ends).expect("a profile");
        (limits, speed)
    }

    fn settings(objective: PlanObjective) -> SpeedPlanSettings {
        SpeedPlanSettings {
            objective,
            process_speed: None,
            joint_velocity: None,
            joint_acceleration: vec![2.0],
            input_bounds: false,
            margin: 1.0,
            tool_speed: None,
            grid: 201,
            refine: 0,
            closure_tolerance: 1e-3,
            max_laps: 2,
            start_on_plan: false,
            hold_joint_path: false,
            smoothing: 0.0,
            recheck: true,
            hold_bandwidth: 30.0,
        }
    }

    #[test]
    fn a_cap_above_what_the_limits_allow_warns_with_the_achievable_speed() {
        let mut s = settings(PlanObjective::TimeOptimal);
        s.tool_speed = Some(2.0);
        let (limits, speed) = profile(&s, Ends::Rest);
        let w = unreachable_speeds(&s, &limits, &speed);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("tool_speed = 2 m/s") && w[0].contains("fastest is 0.5000 m/s"),
            "{w:?}"
        );
        // A cap the plan reaches, and a process speed it holds but at the rest ends: none.
        s.tool_speed = Some(0.4);
        let (limits, speed) = profile(&s, Ends::Rest);
        assert!(unreachable_speeds(&s, &limits, &speed).is_empty());
        let mut s = settings(PlanObjective::ProcessSpeed);
        s.process_speed = Some(0.3);
        let (limits, speed) = profile(&s, Ends::Rest);
        assert!(unreachable_speeds(&s, &limits, &speed).is_empty());
    }

    #[test]
    fn a_process_speed_held_on_little_of_the_path_warns_with_where_and_how_slow() {
        let mut s = settings(PlanObjective::ProcessSpeed);
        s.process_speed = Some(0.8);
        let (limits, speed) = profile(&s, Ends::Periodic);
        let w = unreachable_speeds(&s, &limits, &speed);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("process_speed: the limits allow it on 0.0 % of the path")
                && w[0].contains("reaches at most 0.5000 m/s")
                && w[0].contains("0.8000 m/s asked"),
            "{w:?}"
        );
    }
}
