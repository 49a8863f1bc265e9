//! The controller in your own loop: build it once for a URDF arm and a path, then call
//! `step(t, q, q̇, &mut u)` every control period.
//!
//! Two followers, one per way a robot takes commands:
//!
//! * [`TorqueFollower`] — joint torques (or motor voltages) from the model-based path
//!   follower of Figure 4.1: decoupling (4.16), the speed PI (3.17), the robust
//!   transversal law (3.20) and the redundancy resolution (4.17)–(4.19). For a
//!   torque-controlled arm such as the Panda through libfranka.
//! * [`KinematicFollower`] — joint velocities (`speedj`) or position setpoints streamed as
//!   their integral (`servoj`), from the relative-degree-one law of
//!   [`crate::control::velocity`]. For an industrial arm such as the UR5 through RTDE.
//!
//! Both are built from a [`UrdfArm`](crate::system::urdf::UrdfArm), a path (anything
//! [`IntoPath`]: a path file, a [`PathSpec`], a loaded or framed path) and [`Options`]
//! whose defaults a control engineer can override, or from a scenario file or built-in
//! (`from_scenario`). A step allocates nothing, checks its inputs and reports a
//! [`Status`]; errors are [`StepError`]s that name the problem.
//!
//! # The status
//!
//! Each step returns the first of these that holds (the precedence):
//!
//! 1. [`Status::Saturated`] — the command was clamped: an input to its bound (torque),
//!    the joint velocities scaled into their bounds, or a streamed setpoint clamped to a
//!    joint limit. The designed tube dynamics do not hold exactly this step.
//! 2. [`Status::Finished`] — the tool has come to rest at the end of its run (below).
//!    Once finished, a follower stays finished: it holds the tool at that point.
//! 3. [`Status::Approaching`] — the tool is farther from the path than
//!    [`StatusOptions::on_path`]: the distance ‖y − σ_k*(λ*)‖ to its projection
//!    (Algorithm 1), which is ‖ξ1‖ of (4.9), exceeds it.
//! 4. [`Status::SlowedBySingularity`] — the speed reference was scaled below 1 near a
//!    singular configuration ([`Options::singularity`], [`crate::control::slowdown`]).
//! 5. [`Status::OnPath`] — none of these: within `on_path` of the path at the designed
//!    speed (or the user's override, [`TorqueFollower::set_speed_override`]).
//!
//! # Finishing: bringing the tool to rest
//!
//! A run ends at [`StatusOptions::finish`]: the end of an open path (the default; a
//! closed path is then followed for ever), an arclength travelled from the tool's
//! projection at the first step, or a number of laps of a closed one. Let d be the arclength
//! still to go (the distance travelled is the unwrapped change of η1 (4.4), laps
//! included), v the cruise speed and a = [`StatusOptions::deceleration`]. The speed
//! reference is scaled, through [`crate::control::PathFollower::set_speed_scale`], by
//!
//! s = sign(d)·min(1, √(2·a·|d|) / v, ω·|d| / v),
//!
//! the speed of a constant deceleration a that stops exactly at d = 0, ending in an
//! exponential approach at ω = [`STOP_BANDWIDTH`] within 2a/ω² of the end; past the
//! end (d < 0, which the tube coordinates of an open end show: they go on along the
//! end's tangent) the reference turns back. The transversal
//! loops are untouched, so the tool stays on the path while it slows. The follower is
//! [`Status::Finished`] from the first step with |d| ≤ [`StatusOptions::arrival`] and
//! |η2| ≤ [`StatusOptions::rest_speed`]; s keeps holding the end after that (the same law,
//! which is 0 at d = 0). The scale is computed
//! from the step's own η1 and applies from the next step.
//!
//! # Corner stops
//!
//! A polyline or G-code path file with `corners = "stop"` (Remark 4.2.4) is taken as its
//! legs ([`IntoPath::into_legs`], [`crate::path::stops`]): each leg an open straight
//! line, followed and stopped at its end by the law above. At rest within
//! [`StatusOptions::corner_arrival`] of the corner (and below
//! [`StatusOptions::rest_speed`]) the follower turns onto the next leg: the controller
//! swaps it in ([`crate::control::PathFollower::switch_path`], no allocation), keeping
//! what its integrals hold, and the leg starts with the smooth start of
//! [`Options::rise_time`]. A G-code move's `F` is its leg's cruise speed. An open route
//! finishes at the end of its last leg; a closed one goes round for ever or for
//! [`Finish::Laps`] (⌈n · legs⌉ legs, ending at a corner); [`Finish::Distance`] is refused.
//! [`TorqueFollower::travelled`] and `remaining` count over the legs;
//! [`TorqueFollower::legs_done`] counts the turns.
//!
//! # The first step
//!
//! The first step finds the tool's place on the path by a global search (Assumption
//! 4.2.1), which takes far longer than the warm-started steps after it (milliseconds on
//! a long path): call `initialize(q, q̇)` before the real-time loop to do it there.
//!
//! # Time
//!
//! `t` is the time of the measurement in seconds, in any clock that increases from step
//! to step: the controller's own clock starts at the first step (so the smooth start of
//! the speed reference starts there). A step whose time does not increase is refused.

mod kinematic_follower;
mod legs;
mod torque_follower;

use std::any::Any;

use thiserror::Error;

pub use kinematic_follower::{Interface, KinematicFollower};
pub use legs::PathLegs;
pub use torque_follower::TorqueFollower;

use crate::control::ControlError;
use crate::control::outer::{SpeedProfile, TangentialLaw, TransversalLaw};
use crate::control::redundancy::{BiasSettings, DampingSettings, Metric, RedundancySettings};
use crate::control::slowdown::SingularitySlowdown;
use crate::control::velocity::{VelocityBias, VelocitySettings, VelocityTransversal};
use crate::control::{ControllerSettings, PathFollower};
use crate::path::TubeMap;
use crate::path::file::{AnyPath, LoadedPath, LoadedStops, PathSpec, PathVisitor};
use crate::path::stops::CornerStops;
use crate::scenario::ScenarioError;
use crate::source::SpecError;
use crate::system::urdf::UrdfError;

/// What a step reports; see the [module docs](self) for the precedence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// Farther from the path than [`StatusOptions::on_path`].
    Approaching,
    /// On the path at the designed speed.
    OnPath,
    /// On or near the path, the speed reference scaled below 1 near a singular
    /// configuration.
    SlowedBySingularity,
    /// The command was clamped to the input (velocity, joint) limits this step.
    Saturated,
    /// At rest at the end of the run ([`StatusOptions::finish`]).
    Finished,
}

impl Status {
    /// The status in words, as printed.
    pub fn name(self) -> &'static str {
        match self {
            Status::Approaching => "approaching",
            Status::OnPath => "on path",
            Status::SlowedBySingularity => "slowed by a singularity",
            Status::Saturated => "saturated",
            Status::Finished => "finished",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Where a run ends ([module docs](self#finishing-bringing-the-tool-to-rest)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Finish {
    /// At the end of an open path; a closed path is followed for ever.
    #[default]
    PathEnd,
    /// After this arclength (m) from the tool's projection at the first step (at most to
    /// the end of an open path).
    Distance(f64),
    /// After this many laps (n·length) of a closed path.
    Laps(f64),
}

/// How a step's [`Status`] is decided and where the run ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StatusOptions {
    /// Distance to the path (m) beyond which the tool is [`Status::Approaching`].
    pub on_path: f64,
    /// Where the run ends.
    pub finish: Finish,
    /// a (m/s²): the deceleration of the stop at the end, > 0.
    pub deceleration: f64,
    /// Arclength still to go (m) at or below which the tool may be finished, ≥ 0.
    pub arrival: f64,
    /// A path with corner stops ([`crate::path::stops`]): the arclength still to go to a
    /// corner (m, ≥ 0) at or below which the tool, at rest, turns onto the next leg. The
    /// turn starts the next leg from where the tool rests, so this is how far it may cut
    /// the corner.
    pub corner_arrival: f64,
    /// |η2| (m/s) at or below which the tool is at rest, ≥ 0.
    pub rest_speed: f64,
}

impl Default for StatusOptions {
    /// On the path within 1 mm; the end of an open path; a stop at 0.25 m/s² (2 cm from
    /// 0.1 m/s); finished within 1 mm of the end, below 1 mm/s; a turn at a corner
    /// within 0.1 mm of it.
    fn default() -> Self {
        StatusOptions {
            on_path: 1e-3,
            finish: Finish::PathEnd,
            deceleration: 0.25,
            arrival: 1e-3,
            corner_arrival: 1e-4,
            rest_speed: 1e-3,
        }
    }
}

/// The gains of [`TorqueFollower`], as closed-loop poles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueGains {
    /// a in (s + a)² of the speed loop (3.17): k_p = 2a, k_i = a² (1/s).
    pub speed_pole: f64,
    /// a in (s + a)³ of each transversal axis, (3.20) with integral action:
    /// k_p = 3a², k_d = 3a, k_i = a³ (1/s).
    pub transversal_pole: f64,
    /// ρ of (3.20) (m/s²): the perturbation bound the robust term dominates.
    pub rho: f64,
    /// μ of (3.20): the boundary layer's radius in ‖ξ‖.
    pub mu: f64,
    /// d (1/s): the decay rate of the internal (null-space) motion under the kinetic
    /// metric W = AᵀM⁻¹A of (4.17) ([`crate::control::redundancy`]).
    pub internal_damping: f64,
}

impl Default for TorqueGains {
    /// (s + 60)² on the speed, (s + 60)³ across, ρ = 1 m/s² in a 10 mm layer, d = 10 /s:
    /// the tuning of the torque-driven Panda at 1 kHz (built-in `Panda`), with the speed
    /// loop of `Panda-fast`. The built-in `Panda`'s (s + 30)² speed loop lags its
    /// reference as the tool comes to rest: the friction the model lacks fades below
    /// about 0.01 rad/s while the PI's integral still holds its compensation, and a stop
    /// at an open end passed the end by 0.17 mm; at (s + 60)² by 0.016 mm
    /// (`tests/open_path_stop.rs`).
    fn default() -> Self {
        TorqueGains {
            speed_pole: 60.0,
            transversal_pole: 60.0,
            rho: 1.0,
            mu: 0.01,
            internal_damping: 10.0,
        }
    }
}

/// The gains of [`KinematicFollower`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityGains {
    /// a in (s + a)² of each transversal axis, ξ̇1 = −kξ1 − k_i∫ξ1 with k = 2a,
    /// k_i = a² (1/s).
    pub transversal_pole: f64,
    /// The bias speed (rad/s) toward the middle of each joint's (preferred) range, at the
    /// ends of the range ((4.18) at the velocity level).
    pub bias_speed: f64,
    /// Velocity or streamed position setpoints.
    pub interface: Interface,
}

impl Default for VelocityGains {
    /// (s + 10)² across, 0.5 rad/s of bias, velocity setpoints: the tuning of the
    /// velocity-commanded UR5 at 500 Hz (built-in `UR5-velocity`).
    fn default() -> Self {
        VelocityGains {
            transversal_pole: 10.0,
            bias_speed: 0.5,
            interface: Interface::Velocity,
        }
    }
}

/// What [`TorqueFollower::new`] and [`KinematicFollower::new`] build from; every field
/// has a default ([`Options::default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The cruise speed along the path η2_ref (m/s); negative runs the path backwards.
    pub speed: f64,
    /// The smooth start: η2_ref rises as (1 − cos)/2 over this time (s; 0: at once).
    pub rise_time: f64,
    /// Preferred ranges (joint, min, max) in rad or m, replacing a joint's limits in the
    /// bias (4.18); the other joints are biased toward the middle of their limits.
    /// [`crate::system::urdf::UrdfArm::joint_index`] finds a joint by name.
    pub preferred_ranges: Vec<(usize, f64, f64)>,
    /// Slow down near a singular configuration (None: never).
    pub singularity: Option<SingularitySlowdown>,
    /// The status and the end of the run.
    pub status: StatusOptions,
    /// [`TorqueFollower`]'s gains.
    pub torque: TorqueGains,
    /// [`KinematicFollower`]'s gains and interface.
    pub velocity: VelocityGains,
}

impl Default for Options {
    /// 0.1 m/s after a 1 s smooth start, the joint limits' middles, no slow-down.
    fn default() -> Self {
        Options {
            speed: 0.1,
            rise_time: 1.0,
            preferred_ranges: Vec::new(),
            singularity: None,
            status: StatusOptions::default(),
            torque: TorqueGains::default(),
            velocity: VelocityGains::default(),
        }
    }
}

impl Options {
    fn profile(&self) -> SpeedProfile {
        if self.rise_time > 0.0 {
            SpeedProfile::SmoothStart {
                speed: self.speed,
                rise_time: self.rise_time,
            }
        } else {
            SpeedProfile::Constant { speed: self.speed }
        }
    }

    /// The settings [`TorqueFollower::new`] builds with for a path in R^P (`axes` =
    /// P − 1 transversal axes): edit them and build with
    /// [`TorqueFollower::with_settings`] for anything the options do not reach.
    pub fn torque_settings(&self, axes: usize) -> ControllerSettings {
        let g = &self.torque;
        ControllerSettings {
            tangential: TangentialLaw::speed_pi_double_pole(g.speed_pole, self.profile()),
            transversal: TransversalLaw::robust_triple_pole(axes, g.transversal_pole, g.rho, g.mu),
            redundancy: RedundancySettings {
                bias: if self.preferred_ranges.is_empty() {
                    BiasSettings::JointLimits
                } else {
                    BiasSettings::PreferredRanges {
                        ranges: self.preferred_ranges.clone(),
                    }
                },
                metric: Metric::Inertia,
                damping: DampingSettings::Inertial {
                    rate: g.internal_damping,
                },
                ..RedundancySettings::default()
            },
            saturate: true,
            singularity: self.singularity,
            along_path: None,
            joint_path: None,
        }
    }

    /// The settings [`KinematicFollower::new`] builds with for a path in R^P (`axes` =
    /// P − 1), to edit for [`KinematicFollower::with_settings`].
    pub fn velocity_settings(&self, axes: usize) -> VelocitySettings {
        let g = &self.velocity;
        let mut s = VelocitySettings::new(
            self.profile(),
            VelocityTransversal::double_pole(axes, g.transversal_pole),
        );
        s.bias = if self.preferred_ranges.is_empty() {
            VelocityBias::JointLimits { speed: g.bias_speed }
        } else {
            VelocityBias::PreferredRanges {
                speed: g.bias_speed,
                ranges: self.preferred_ranges.clone(),
            }
        };
        s
    }
}

/// Why a follower could not be built.
#[derive(Debug, Error)]
pub enum BuildError {
    /// The URDF could not be read or turned into a model.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
    /// A path or scenario file could not be read or is invalid (file:line:column, key).
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// A [`PathSpec`] is invalid at `key`.
    #[error("{key}: {message}")]
    PathSpec {
        /// The dotted key, e.g. `path.waypoints[2]`.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The path and the arm's output have different dimensions.
    #[error("the path is in R^{found} but the arm's output is in R^{expected}")]
    PathDimension {
        /// P of the follower (the arm's output).
        expected: usize,
        /// The path's dimension.
        found: usize,
    },
    /// A scenario could not be loaded or is not a simulation.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The scenario's robot, path or controller is not one a follower runs.
    #[error("cannot embed this scenario: {what}")]
    Unsupported {
        /// What does not fit.
        what: &'static str,
    },
    /// An option is out of range.
    #[error("invalid option `{name}`: {reason}")]
    InvalidOption {
        /// The option, e.g. `status.on_path`.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// The controller refused its settings (a gain, a limit, a dimension).
    #[error(transparent)]
    Control(#[from] ControlError),
}

/// Why a step gave no command. None of these allocates but [`StepError::Control`]'s
/// model and path errors.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StepError {
    /// A measurement or the command buffer has the wrong length.
    #[error("{what} has {found} entries, expected {expected}")]
    WrongLength {
        /// "q", "q̇" or "u".
        what: &'static str,
        /// The arm's joints (or inputs).
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A measurement holds NaN or an infinity.
    #[error("{what}[{index}] = {value} is not finite")]
    NotFinite {
        /// "t", "q" or "q̇".
        what: &'static str,
        /// The entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The step's time is not after the previous step's.
    #[error("time does not increase: t = {t} s after {previous} s")]
    TimeNotIncreasing {
        /// The previous step's time.
        previous: f64,
        /// This step's.
        t: f64,
    },
    /// A singular configuration (Remark 4.2.7): the smallest singular value of the
    /// decoupling matrix β = Dŷ J M⁻¹A (torque) or of Dŷ J (velocity) fell below the
    /// threshold, so no command gives the designed tube dynamics. `u` holds the damped
    /// least-squares command (finite, within the limits): apply it to move out of the
    /// singular region, or stop.
    #[error(
        "singular configuration at t = {t} s: σ_min = {sigma_min:e} < {threshold:e}; the command is the damped least-squares one"
    )]
    Singular {
        /// The follower's time (s since its first step).
        t: f64,
        /// σ_min of β (or Dŷ J).
        sigma_min: f64,
        /// The threshold below which the solve is damped.
        threshold: f64,
    },
    /// The command came out non-finite (u is not a command).
    #[error("the command u[{index}] = {value} is not finite")]
    NonFiniteCommand {
        /// The entry.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The model or the path failed (a non-positive-definite M(q), the tool outside
    /// every tube of the path).
    #[error(transparent)]
    Control(#[from] ControlError),
}

/// A path a follower can take: a path file (`&Path`), a [`PathSpec`], a
/// [`LoadedPath`] or a framed [`AnyPath`]. The path's dimension must be the arm's P.
pub trait IntoPath<const P: usize> {
    /// The framed path, or why not.
    fn into_path(self) -> Result<AnyPath<P>, BuildError>;

    /// The path as the legs a follower runs: one path, or the legs of a polyline with
    /// `corners = "stop"` ([`crate::path::stops`]), which [`IntoPath::into_path`] refuses.
    fn into_legs(self) -> Result<PathLegs<P>, BuildError>
    where
        Self: Sized,
    {
        Ok(PathLegs::single(self.into_path()?))
    }
}

impl<const P: usize> IntoPath<P> for AnyPath<P> {
    fn into_path(self) -> Result<AnyPath<P>, BuildError> {
        Ok(self)
    }
}

impl<const P: usize> IntoPath<P> for &AnyPath<P> {
    fn into_path(self) -> Result<AnyPath<P>, BuildError> {
        Ok(self.clone())
    }
}

impl<const P: usize> IntoPath<P> for &LoadedPath {
    fn into_path(self) -> Result<AnyPath<P>, BuildError> {
        self.path.visit(AtDimension::<P>)
    }
}

impl<const P: usize> IntoPath<P> for &PathSpec {
    fn into_path(self) -> Result<AnyPath<P>, BuildError> {
        let loaded = self.build().map_err(spec_issue)?;
        (&loaded).into_path()
    }

    fn into_legs(self) -> Result<PathLegs<P>, BuildError> {
        match self.corner_stops_in(None).map_err(spec_issue)? {
            Some(stops) => (&stops).into_legs(),
            None => Ok(PathLegs::single(self.into_path()?)),
        }
    }
}

fn spec_issue(i: crate::source::Issue) -> BuildError {
    BuildError::PathSpec {
        key: i.key,
        message: i.message,
    }
}

impl<const P: usize> IntoPath<P> for &std::path::Path {
    fn into_path(self) -> Result<AnyPath<P>, BuildError> {
        (&crate::path::file::load(self)?).into_path()
    }

    fn into_legs(self) -> Result<PathLegs<P>, BuildError> {
        match crate::path::file::load_corner_stops(self)? {
            Some(stops) => (&stops).into_legs(),
            None => Ok(PathLegs::single(self.into_path()?)),
        }
    }
}

impl<const P: usize> IntoPath<P> for &LoadedStops {
    /// Refused: the legs are not one path ([`IntoPath::into_legs`] takes them).
    fn into_path(self) -> Result<AnyPath<P>, BuildError> {
        Err(BuildError::Unsupported {
            what: "a path with corner stops is followed leg by leg (IntoPath::into_legs), not as one path",
        })
    }

    fn into_legs(self) -> Result<PathLegs<P>, BuildError> {
        let legs = self
            .legs
            .iter()
            .map(|leg| leg.visit(AtDimension::<P>))
            .collect::<Result<Vec<_>, _>>()?;
        let route = PathLegs::corner_stops(legs, self.closed)?;
        // A G-code program's feeds: each move at its own.
        if self.feeds.is_empty() {
            Ok(route)
        } else {
            route.with_speeds(self.feeds.clone())
        }
    }
}

impl<const P: usize> IntoPath<P> for CornerStops<P> {
    /// Refused: the legs are not one path ([`IntoPath::into_legs`] takes them).
    fn into_path(self) -> Result<AnyPath<P>, BuildError> {
        Err(BuildError::Unsupported {
            what: "a path with corner stops is followed leg by leg (IntoPath::into_legs), not as one path",
        })
    }

    fn into_legs(self) -> Result<PathLegs<P>, BuildError> {
        let closed = self.is_closed();
        PathLegs::corner_stops(CornerStops::into_legs(self), closed)
    }
}

/// The path at dimension P, or the dimension error.
struct AtDimension<const P: usize>;

impl<const P: usize> PathVisitor for AtDimension<P> {
    type Output = Result<AnyPath<P>, BuildError>;

    fn visit<const Q: usize>(self, path: &AnyPath<Q>) -> Self::Output {
        (path as &dyn Any)
            .downcast_ref::<AnyPath<P>>()
            .cloned()
            .ok_or(BuildError::PathDimension {
                expected: P,
                found: Q,
            })
    }
}

/// The checks every step makes before it computes: lengths, finiteness, time.
fn check_measurement(
    n: usize,
    m: usize,
    t: f64,
    q: &[f64],
    qdot: &[f64],
    u_len: usize,
    previous: Option<f64>,
) -> Result<(), StepError> {
    for (what, expected, found) in [("q", n, q.len()), ("q̇", n, qdot.len()), ("u", m, u_len)] {
        if found != expected {
            return Err(StepError::WrongLength {
                what,
                expected,
                found,
            });
        }
    }
    if !t.is_finite() {
        return Err(StepError::NotFinite {
            what: "t",
            index: 0,
            value: t,
        });
    }
    for (what, v) in [("q", q), ("q̇", qdot)] {
        if let Some((index, value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(StepError::NotFinite {
                what,
                index,
                value: *value,
            });
        }
    }
    match previous {
        Some(p) if t <= p => Err(StepError::TimeNotIncreasing { previous: p, t }),
        _ => Ok(()),
    }
}

/// The first non-finite entry of a command, as the error.
fn check_command(u: &[f64]) -> Result<(), StepError> {
    match u.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        Some((index, value)) => Err(StepError::NonFiniteCommand { index, value: *value }),
        None => Ok(()),
    }
}

/// The status by the precedence of the module docs.
fn decide(saturated: bool, finished: bool, distance: f64, on_path: f64, slowed: bool) -> Status {
    if saturated {
        Status::Saturated
    } else if finished {
        Status::Finished
    } else if distance > on_path || distance.is_nan() {
        // A NaN distance (no projection) is not on the path.
        Status::Approaching
    } else if slowed {
        Status::SlowedBySingularity
    } else {
        Status::OnPath
    }
}

/// The progress along the path and the stop at the end (module docs).
#[derive(Debug, Clone, PartialEq)]
struct Progress {
    options: StatusOptions,
    length: f64,
    closed: bool,
    /// The cruise speed (m/s); its sign is the direction of travel.
    cruise: f64,
    /// The tangential law's own cruise speed (m/s): `cruise` but on a leg with its own
    /// speed (a G-code move's feed, with corner stops).
    law_cruise: f64,
    /// η1 at the first step and at the previous one.
    start: Option<f64>,
    previous: f64,
    /// Arclength travelled in the direction of travel (m).
    travelled: f64,
    /// Arclength to travel from the start (m; ∞ for none).
    target: f64,
    finished: bool,
}

impl Progress {
    /// Checks the options against the path (`cruise` None: the tangential law has no
    /// speed reference, so the run cannot end).
    fn new<const P: usize, T: TubeMap<P>>(
        options: &StatusOptions,
        path: &T,
        cruise: Option<f64>,
    ) -> Result<Self, BuildError> {
        let bad = |name: &'static str, reason: String| Err(BuildError::InvalidOption { name, reason });
        let o = options;
        if !(o.on_path.is_finite() && o.on_path > 0.0) {
            return bad(
                "status.on_path",
                format!("must be finite and > 0 m, got {}", o.on_path),
            );
        }
        if !(o.deceleration.is_finite() && o.deceleration > 0.0) {
            return bad(
                "status.deceleration",
                format!("must be finite and > 0 m/s², got {}", o.deceleration),
            );
        }
        for (name, v) in [
            ("status.arrival", o.arrival),
            ("status.corner_arrival", o.corner_arrival),
            ("status.rest_speed", o.rest_speed),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, format!("must be finite and ≥ 0, got {v}"));
            }
        }
        let closed = path.is_closed();
        match o.finish {
            Finish::Distance(d) if !(d.is_finite() && d >= 0.0) => {
                return bad(
                    "status.finish",
                    format!("a distance must be finite and ≥ 0 m, got {d}"),
                );
            }
            Finish::Laps(n) if !(n.is_finite() && n >= 0.0) => {
                return bad("status.finish", format!("laps must be finite and ≥ 0, got {n}"));
            }
            Finish::Laps(_) if !closed => {
                return bad(
                    "status.finish",
                    "an open path has no laps: finish at its end or after a distance".into(),
                );
            }
            _ => {}
        }
        let ends = !matches!(o.finish, Finish::PathEnd) || !closed;
        let cruise = match cruise {
            Some(v) if v.is_finite() => v,
            _ if ends => {
                return bad(
                    "status.finish",
                    "stopping at the end scales a speed reference: the tangential law must be the speed PI (3.17)"
                        .into(),
                );
            }
            _ => 0.0,
        };
        Ok(Progress {
            options: *o,
            length: path.length(),
            closed,
            cruise,
            law_cruise: cruise,
            start: None,
            previous: 0.0,
            travelled: 0.0,
            target: f64::INFINITY,
            finished: false,
        })
    }

    /// Starts the next leg of a path with corner stops: an open path of `length`, ending
    /// within `arrival` (the corner's, or the run's at the last leg), at its own `speed`
    /// (m/s, > 0, in the law's direction of travel; None: the law's).
    fn start_leg(&mut self, length: f64, arrival: f64, speed: Option<f64>) {
        self.length = length;
        self.options.arrival = arrival;
        self.cruise = match speed {
            Some(v) if self.law_cruise != 0.0 => v.abs() * self.law_cruise.signum(),
            _ => self.law_cruise,
        };
        self.reset();
    }

    /// Starts the leg of `legs` in use, with the run's `options` (its corner's arrival, its
    /// speed).
    fn start_on<const P: usize>(&mut self, legs: &legs::Legs<P>, options: &StatusOptions) {
        let status = leg_status(options, legs);
        self.start_leg(legs.current_length(), status.arrival, legs.current_speed());
    }

    /// At rest at a corner (this leg finished, another to come): turns onto the next leg
    /// (`swap` swaps it into the controller) and starts it. None when there is no turn.
    fn turn<const P: usize, E>(
        &mut self,
        legs: &mut legs::Legs<P>,
        options: &StatusOptions,
        swap: impl FnOnce(&mut AnyPath<P>) -> Result<(), E>,
    ) -> Option<Result<(), E>> {
        if !self.finished {
            return None;
        }
        let turned = legs.turn(swap)?;
        if turned.is_ok() {
            self.start_on(legs, options);
        }
        Some(turned)
    }

    /// The factor from the law's speed reference to this leg's: its speed over the
    /// law's cruise speed (1 but on a leg with its own speed).
    fn leg_scale(&self) -> f64 {
        if self.law_cruise == 0.0 {
            1.0
        } else {
            self.cruise / self.law_cruise
        }
    }

    /// Forgets the run: the next step starts it again.
    fn reset(&mut self) {
        self.start = None;
        self.previous = 0.0;
        self.travelled = 0.0;
        self.target = f64::INFINITY;
        self.finished = false;
    }

    /// The arclength still to go (∞ when the run does not end).
    fn remaining(&self) -> f64 {
        self.target - self.travelled
    }

    /// Advances with this step's η1, η2; returns the speed scale for the next step.
    fn advance(&mut self, eta1: f64, eta2: f64) -> f64 {
        let forward = self.cruise >= 0.0;
        match self.start {
            None => {
                self.start = Some(eta1);
                // From the first projection: to the end of an open path in the direction
                // of travel, or the distance or laps asked for.
                let to_end = if self.closed {
                    f64::INFINITY
                } else if forward {
                    self.length - eta1
                } else {
                    eta1
                };
                self.target = match self.options.finish {
                    Finish::PathEnd => to_end,
                    Finish::Distance(d) => d.min(to_end),
                    Finish::Laps(n) => n * self.length,
                };
            }
            Some(_) => {
                let mut d = eta1 - self.previous;
                if self.closed {
                    // η1 wraps at the length of a closed path.
                    if d > 0.5 * self.length {
                        d -= self.length;
                    } else if d < -0.5 * self.length {
                        d += self.length;
                    }
                }
                self.travelled += if forward { d } else { -d };
            }
        }
        self.previous = eta1;
        let remaining = self.remaining();
        if remaining.is_infinite() {
            return 1.0;
        }
        let o = &self.options;
        if remaining.abs() <= o.arrival && eta2.abs() <= o.rest_speed {
            self.finished = true;
        }
        if self.cruise == 0.0 {
            return 1.0;
        }
        // Signed: past the end (d < 0) the reference turns back. Within 2a/ω² of the end
        // it is ω·d, an exponential final approach, where √(2a·d) alone would have an
        // unbounded gain at d = 0.
        let d = remaining;
        let speed = (2.0 * o.deceleration * d.abs())
            .sqrt()
            .min(STOP_BANDWIDTH * d.abs());
        (d.signum() * speed / self.cruise.abs()).clamp(-1.0, 1.0)
    }
}

/// The status options of the leg in use: with corner stops each leg ends at its end,
/// within the corner's arrival (the run's at the last leg).
fn leg_status<const P: usize>(options: &StatusOptions, legs: &legs::Legs<P>) -> StatusOptions {
    if !legs.stops_at_corners() {
        return *options;
    }
    StatusOptions {
        finish: Finish::PathEnd,
        arrival: if legs.on_last() {
            options.arrival
        } else {
            options.corner_arrival
        },
        ..*options
    }
}

/// ω (1/s): the final approach to the end of a stop is exponential with this rate
/// (time constant 0.2 s), well inside the speed loop's bandwidth so that it does not
/// overshoot.
pub const STOP_BANDWIDTH: f64 = 5.0;

/// The cruise speed of a tangential law (None for the position PD).
fn cruise_speed(law: &TangentialLaw) -> Option<f64> {
    match law {
        TangentialLaw::SpeedPi { reference, .. } => Some(speed_of(reference)),
        TangentialLaw::PositionPd { .. } => None,
    }
}

fn speed_of(profile: &SpeedProfile) -> f64 {
    match *profile {
        SpeedProfile::Constant { speed } | SpeedProfile::SmoothStart { speed, .. } => speed,
    }
}

/// The type of the torque follower's controller.
type TorqueController<const P: usize> =
    PathFollower<P, crate::system::EulerLagrange<crate::system::ArmModel>, AnyPath<P>>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_precedence_is_saturated_finished_approaching_slowed_on_path() {
        assert_eq!(decide(true, true, 1.0, 0.1, true), Status::Saturated);
        assert_eq!(decide(false, true, 1.0, 0.1, true), Status::Finished);
        assert_eq!(decide(false, false, 1.0, 0.1, true), Status::Approaching);
        assert_eq!(decide(false, false, f64::NAN, 0.1, false), Status::Approaching);
        assert_eq!(decide(false, false, 0.05, 0.1, true), Status::SlowedBySingularity);
        assert_eq!(decide(false, false, 0.1, 0.1, false), Status::OnPath);
    }
}
