//! S2 (SPEC-NOTES §4; thesis §3.3, Figures 3.3–3.5): the same arm, plant and measurement
//! chain as S1, on the horizontal circle r = 0.1 m about o_c = (0, 0.5, 0.1) with
//! Y_c = identity and ψ = 0, started at rest several centimetres off the circle. Two
//! runs on the same plant from the same start:
//!
//! * [`S2Variant::PathFollowing`]: the robust path follower of S1 (PI (3.17) on η2, the
//!   robust law (3.20) on ξ) with [`FollowerGains::s2`](super::s1::FollowerGains::s2): (s + 16)³ with an integral that advances only within 5 mm of the path (S1's `FollowerGains::s1` integral would wind up from S2's large start);
//! * [`S2Variant::TrajectoryTracking`]: the independent-joint PID of §3.3
//!   ([`TrajectoryPid`](crate::control::baseline::TrajectoryPid)) on inverse-kinematics references with λ̇ = η2_ref/r.
//!
//! The start: the reference of trajectory tracking begins where the parametrization
//! (3.10) begins, λ(0) = 0 (σ(0) = o_c + rY_c1 = (0.1, 0.5, 0.1)), as a time-parametrized
//! reference does; the arm starts at rest beside σ(λ_s), displaced radially and vertically
//! ([`S2Options::start_offset`]). Path following converges to the nearest point and
//! moves on; trajectory tracking chases σ(λ(t)), which is elsewhere, and cuts across the
//! circle (the thesis: "forces the manipulator to actually cut across the cylinder").
//!
//! The runs are the files `crates/pathfollow/scenarios/s2.toml` and `s2-pid.toml`:
//! [`run`] writes the options into the built-in's spec ([`scenario`]) and runs it through
//! the generic runner.

use serde::Serialize;

use super::ScenarioError;
use super::plants::ModelError;
use super::s1::{CircleSpec, FollowerGains, SPEED, ScenarioRun, apply_common, scenario_run};
use crate::control::baseline::PidSettings;
use crate::sim::Log;
use crate::sim::metrics::cross_track_distances;

/// The S2 circle: r = 0.1, o_c = (0, 0.5, 0.1), Y_c1 = (1, 0, 0), Y_c2 = (0, 1, 0), ψ = 0.
pub const CIRCLE: CircleSpec = CircleSpec {
    center: [0.0, 0.5, 0.1],
    radius: 0.1,
    axis1: [1.0, 0.0, 0.0],
    axis2: [0.0, 1.0, 0.0],
    psi: 0.0,
};

/// Which controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum S2Variant {
    /// The robust path follower (3.15), (3.17), (3.20).
    PathFollowing,
    /// Independent-joint PID on inverse-kinematics references (§3.3).
    TrajectoryTracking,
}

/// Options of an S2 run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct S2Options {
    /// The controller.
    pub variant: S2Variant,
    /// Path-follower gains (S1's by default).
    pub gains: FollowerGains,
    /// PID gains; `None`: [`PidSettings::cpm`] at the start configuration.
    pub pid: Option<PidSettings>,
    /// The plant's model error (S1's).
    pub model_error: ModelError,
    /// The thesis's measurement chain (true) or exact sensing.
    pub encoders: bool,
    /// Simulated time (s).
    pub duration: f64,
    /// Start of the "after convergence" window (s).
    pub settle_time: f64,
    /// λ of the circle point the start is displaced from.
    pub start_lambda: f64,
    /// (radial, vertical) displacement of the start from σ(λ_s) (m; radial > 0 outwards).
    pub start_offset: [f64; 2],
    /// λ(0) of the trajectory-tracking reference.
    pub reference_lambda0: f64,
}

impl S2Options {
    /// The S2 run of `variant`: 12 s, steady window from 6 s; the arm starts at rest
    /// 5 cm outside and 3 cm above σ(π/2) = (0, 0.6, 0.1), a quarter turn ahead of the
    /// tracking reference's start σ(0).
    pub fn new(variant: S2Variant) -> Self {
        S2Options {
            variant,
            gains: FollowerGains::s2(),
            pid: None,
            model_error: ModelError::default(),
            encoders: true,
            duration: 12.0,
            settle_time: 6.0,
            start_lambda: std::f64::consts::FRAC_PI_2,
            start_offset: [0.05, 0.03],
            reference_lambda0: 0.0,
        }
    }

    /// The start's offset from σ(λ_s) in output space.
    pub fn offset(&self) -> [f64; 4] {
        let (s, c) = self.start_lambda.sin_cos();
        let [radial, vertical] = self.start_offset;
        let mut o = [0.0; 4];
        for (o, (a, b)) in o.iter_mut().zip(CIRCLE.axis1.iter().zip(&CIRCLE.axis2)) {
            *o = radial * (c * a + s * b);
        }
        // Y_c3 = Y_c1 × Y_c2 = z for S2's circle.
        o[2] += vertical;
        o
    }
}

/// An S2 run: the run and the distance to the circle at every control step.
#[derive(Debug, Clone)]
pub struct S2Run {
    /// Log and §5 measures.
    pub run: ScenarioRun,
    /// Distance from the wrist pose to the circle in R^4 (dense global search), per step.
    pub distance: Vec<f64>,
}

impl S2Run {
    /// The distance at the start.
    pub fn initial_distance(&self) -> f64 {
        self.distance.first().copied().unwrap_or(f64::NAN)
    }

    /// The largest distance over the run.
    pub fn max_distance(&self) -> f64 {
        self.distance.iter().copied().fold(0.0, f64::max)
    }
}

/// The distance from each logged output to `circle` (the §5 cross-track series).
pub fn distance_series(log: &Log, circle: &CircleSpec) -> Result<Vec<f64>, ScenarioError> {
    Ok(cross_track_distances::<4, _>(log, &circle.curve()?))
}

/// The scenario file of S2 with `options`: the built-in S2 (path following) or S2-pid
/// with the options' gains, plant, sensors, times and start.
pub fn scenario(options: &S2Options) -> Result<super::load::Scenario, ScenarioError> {
    use super::spec::InitialSpec;
    let name = match options.variant {
        S2Variant::PathFollowing => "S2",
        S2Variant::TrajectoryTracking => "S2-pid",
    };
    let mut spec = super::builtin::load(name)?.spec;
    let settings = options.gains.settings(true);
    let follow = options.variant == S2Variant::PathFollowing;
    apply_common(
        &mut spec,
        &options.model_error,
        options.encoders,
        options.duration,
        options.settle_time,
        follow.then_some(&settings),
    );
    if let Some(c) = spec.controller.as_mut()
        && !follow
    {
        c.pid = options.pid.clone();
        c.lambda0 = options.reference_lambda0;
        c.lambda_rate = Some(SPEED / CIRCLE.radius);
    }
    if let Some(sim) = spec.simulation.as_mut() {
        sim.initial = InitialSpec::CircleOffset {
            lambda: options.start_lambda,
            radial: options.start_offset[0],
            normal: options.start_offset[1],
        };
    }
    super::load::from_spec(&spec, None).map_err(|e| ScenarioError::Setup(e.to_string()))
}

/// Runs S2 with `options`: the built-in file through the generic runner, the same code
/// as `pathfollow run S2` (or `S2-pid`).
pub fn run(options: &S2Options) -> Result<S2Run, ScenarioError> {
    let run = scenario_run(super::runner::run(&scenario(options)?, Default::default())?)?;
    let distance = distance_series(&run.log, &CIRCLE)?;
    Ok(S2Run { run, distance })
}

/// Runs S2's `variant` with the default options ([`S2Options::new`]).
pub fn run_s2(variant: S2Variant) -> Result<S2Run, ScenarioError> {
    run(&S2Options::new(variant))
}
