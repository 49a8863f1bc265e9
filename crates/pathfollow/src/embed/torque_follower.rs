//! [`TorqueFollower`]: the path follower of Figure 4.1 for a torque- (or voltage-)
//! driven arm, in the user's loop.

use super::legs::Legs;
use super::{
    BuildError, IntoPath, Options, Progress, Status, StatusOptions, StepError, TorqueController,
    check_command, check_measurement, cruise_speed, decide, leg_status,
};
use crate::control::{ControllerSettings, Events, PathFollower, StepReport};
use crate::path::file::AnyPath;
use crate::scenario::Scenario;
use crate::scenario::built::{ControllerChoice, Robot, SimPath};
use crate::sim::{Controller, ControllerError, Measurement};
use crate::system::urdf::UrdfArm;
use crate::system::{ArmModel, EulerLagrange, MechanicalModel};

/// The path follower of a torque-driven arm for the user's own loop ([module
/// docs](super)): `step(t, q, q̇, &mut u)` writes the joint torques (the model's inputs:
/// voltages for motor drives) and returns the [`Status`].
///
/// Per step: the model's split ÿ = a + b u at x = (q, q̇) (E1), Algorithm 1 and the tube
/// coordinates (η1, ξ1), (η2, ξ2) of (4.4), (4.5), (4.9), (4.10), the decoupling
/// v = β u + α (4.16), the speed PI (3.17) and the robust law (3.20) for v, the
/// redundancy resolution (4.17)–(4.19) with the kinetic metric, saturation to the
/// input limits. Allocates nothing.
///
/// ```
/// use pathfollow::prelude::*;
///
/// let panda = builtin::load("Panda").expect("the built-in");
/// let follower: TorqueFollower = TorqueFollower::from_scenario(&panda, &StatusOptions::default())
///     .expect("the Panda's controller");
/// assert_eq!(follower.dof(), 7);
/// ```
pub struct TorqueFollower<const P: usize = 3> {
    inner: TorqueController<P>,
    x: Vec<f64>,
    n: usize,
    m: usize,
    progress: Progress,
    /// The legs of a path with corner stops (or the one path).
    legs: Legs<P>,
    /// The run's own status options (a leg's progress has its corner's).
    options: StatusOptions,
    user_scale: f64,
    /// The time of the first step and of the previous one.
    clock: Option<f64>,
    previous: Option<f64>,
    singular_threshold: f64,
    status: Option<Status>,
    /// Where η1 is among the controller's log channels (the simulated loop's
    /// [`Controller`] reports the route's arclength there).
    eta1_channel: Option<usize>,
    /// The arclength of the legs done when the last report was computed (its η1 is on
    /// the leg in use then, before any turn that step made).
    reported_done: f64,
}

impl<const P: usize> TorqueFollower<P> {
    /// The follower of `arm`'s output point on `path`, tuned by `options` (defaults:
    /// [`Options::default`]; the settings are [`Options::torque_settings`]).
    pub fn new(arm: &UrdfArm, path: impl IntoPath<P>, options: &Options) -> Result<Self, BuildError> {
        Self::with_settings(
            arm.model.clone(),
            path,
            &options.torque_settings(P.saturating_sub(1)),
            &options.status,
        )
    }

    /// The follower with the controller's full settings (every gain, metric and bias of
    /// [`ControllerSettings`]) for any arm model (URDF, planar), e.g. settings from
    /// [`Options::torque_settings`] edited.
    pub fn with_settings(
        model: ArmModel,
        path: impl IntoPath<P>,
        settings: &ControllerSettings,
        status: &StatusOptions,
    ) -> Result<Self, BuildError> {
        let (legs, path) = Legs::new(path.into_legs()?, status.finish)?;
        if model.output_dim() != P {
            return Err(BuildError::PathDimension {
                expected: model.output_dim(),
                found: P,
            });
        }
        if legs.stops_at_corners() && (settings.along_path.is_some() || settings.joint_path.is_some()) {
            return Err(BuildError::Unsupported {
                what: "a speed plan is made for one path: a path with corner stops takes the speed PI's cruise speed",
            });
        }
        let mut progress = Progress::new(
            &leg_status(status, &legs),
            &path,
            cruise_speed(&settings.tangential),
        )?;
        progress.start_on(&legs, status);
        let (n, m) = (model.dof(), model.input_dim());
        let limits = model.limits().clone();
        let system = EulerLagrange::new(model);
        let inner = PathFollower::new(system, path, settings, &limits, n)?;
        let mut inner = inner;
        inner.set_speed_scale(progress.leg_scale());
        Ok(TorqueFollower {
            inner,
            x: vec![0.0; 2 * n],
            n,
            m,
            progress,
            legs,
            options: *status,
            user_scale: 1.0,
            clock: None,
            previous: None,
            singular_threshold: settings.redundancy.singular_threshold,
            status: None,
            eta1_channel: TorqueController::<P>::channel_names()
                .iter()
                .position(|c| c == "eta1"),
            reported_done: 0.0,
        })
    }

    /// The path follower of a scenario file or built-in (`[robot]` a URDF or planar arm,
    /// `[controller] kind = "path_following"` on the path's frame, or on the legs of a
    /// path with corner stops): its robot, path and controller settings; the plant,
    /// sensors and simulation tables are not used.
    pub fn from_scenario(scenario: &Scenario, status: &StatusOptions) -> Result<Self, BuildError> {
        let sim = scenario.simulation()?;
        let ControllerChoice::PathFollowing(settings) = &sim.controller else {
            return Err(BuildError::Unsupported {
                what: "the torque follower runs `[controller] kind = \"path_following\"`",
            });
        };
        let model = match &sim.robot {
            Robot::Urdf(arm) => arm.model.clone(),
            Robot::Arm(model) => model.clone(),
            _ => {
                return Err(BuildError::Unsupported {
                    what: "the torque follower runs a fixed-base URDF or planar arm",
                });
            }
        };
        match &sim.path {
            SimPath::Frame(loaded) => Self::with_settings(model, loaded, settings, status),
            SimPath::Stops(stops) => Self::with_settings(model, stops, settings, status),
            _ => Err(BuildError::Unsupported {
                what: "the torque follower follows a path on its moving frame, or one with corner stops",
            }),
        }
    }

    /// Starts (or restarts) the run at the measured (q, q̇): the global search for the
    /// tool's place on the path (Assumption 4.2.1), so that the first step is as fast as
    /// the others. The next step's time becomes the controller's t = 0. Optional: the
    /// first step does it otherwise.
    pub fn initialize(&mut self, q: &[f64], qdot: &[f64]) -> Result<(), StepError> {
        check_measurement(self.n, self.m, 0.0, q, qdot, self.m, None)?;
        let (xq, xv) = self.x.split_at_mut(self.n);
        xq.copy_from_slice(q);
        xv.copy_from_slice(qdot);
        let (inner, x) = (&mut self.inner, &self.x);
        self.legs.rewind(|leg| inner.switch_path(leg, x).map(drop))?;
        self.inner.initialize(&self.x)?;
        self.restart();
        Ok(())
    }

    fn restart(&mut self) {
        self.progress.start_on(&self.legs, &self.options);
        self.clock = None;
        self.previous = None;
        self.status = None;
        self.inner
            .set_speed_scale(self.user_scale * self.progress.leg_scale());
    }

    /// One control step at time `t` (s) with the measured joint positions `q` and
    /// velocities `q̇` (N each, in the model's joint order): writes the m inputs into `u`
    /// and returns the step's [`Status`].
    ///
    /// Errors: [`StepError::WrongLength`], [`StepError::NotFinite`] and
    /// [`StepError::TimeNotIncreasing`] before anything is computed (`u` untouched);
    /// [`StepError::Singular`] with the damped command in `u`; a model or path failure
    /// as [`StepError::Control`]. Allocates nothing (but for the errors of the model and
    /// the path).
    pub fn step(&mut self, t: f64, q: &[f64], qdot: &[f64], u: &mut [f64]) -> Result<Status, StepError> {
        check_measurement(self.n, self.m, t, q, qdot, u.len(), self.previous)?;
        let t0 = *self.clock.get_or_insert(t);
        self.previous = Some(t);
        let (xq, xv) = self.x.split_at_mut(self.n);
        xq.copy_from_slice(q);
        xv.copy_from_slice(qdot);
        let time = t - t0;
        let report = *self.inner.compute(time, &self.x, u)?;
        self.reported_done = self.legs.done();
        check_command(u)?;
        let finish_scale = self
            .progress
            .advance(report.tube.yhat[0], report.tube.yhat_dot[0]);
        self.inner
            .set_speed_scale(self.user_scale * self.progress.leg_scale() * finish_scale);
        // At rest at a corner: onto the next leg, whose smooth start begins at the next
        // step (its clock starts there).
        let (inner, x) = (&mut self.inner, &self.x);
        if let Some(turned) = self.progress.turn(&mut self.legs, &self.options, |leg| {
            inner.switch_path(leg, x).map(drop)
        }) {
            turned?;
            self.clock = None;
            self.inner
                .set_speed_scale(self.user_scale * self.progress.leg_scale());
        }
        let status = decide(
            report.saturated > 0,
            self.progress.finished,
            report.tube.projection.distance,
            self.progress.options.on_path,
            report.speed_scale < 1.0,
        );
        self.status = Some(status);
        if report.resolution.damped {
            return Err(StepError::Singular {
                t: time,
                sigma_min: report.resolution.sigma_min,
                threshold: self.singular_threshold,
            });
        }
        Ok(status)
    }

    /// The user's speed override s ≥ 0 (1: as designed), multiplying the speed reference
    /// from the next step on, with the singularity slow-down and the stop at the end.
    pub fn set_speed_override(&mut self, scale: f64) {
        self.user_scale = if scale.is_finite() { scale.max(0.0) } else { 0.0 };
    }

    /// The last step's status (None before the first).
    pub fn status(&self) -> Option<Status> {
        self.status
    }

    /// Whether the run has ended ([`Status::Finished`], whatever outranked it).
    pub fn is_finished(&self) -> bool {
        self.progress.finished
    }

    /// The last step's distance from the tool to the path, ‖ξ1‖ (m; NaN before).
    pub fn cross_track(&self) -> f64 {
        self.inner.last().map_or(f64::NAN, |r| r.tube.projection.distance)
    }

    /// Arclength travelled along the path since the first step (m; the legs finished
    /// and the one in use, with corner stops).
    pub fn travelled(&self) -> f64 {
        self.legs.done() + self.progress.travelled
    }

    /// Arclength still to go to the end of the run (m; ∞ when it does not end).
    pub fn remaining(&self) -> f64 {
        self.progress.remaining() + self.legs.after()
    }

    /// With corner stops, the number of legs finished in this run (0 for one path).
    pub fn legs_done(&self) -> usize {
        self.legs.taken()
    }

    /// Everything the last step computed: (η1, ξ1), (η2, ξ2), the projection (k*, λ*),
    /// v, σ_min(β), the inputs clamped, the speed scales.
    pub fn report(&self) -> Option<&StepReport<P>> {
        self.inner.last()
    }

    /// Counts over the run (damped and saturated steps, the lowest speed scale).
    pub fn events(&self) -> &Events {
        self.inner.events()
    }

    /// The number of joints N (the length of q and q̇).
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The number of inputs m (the length of u).
    pub fn inputs(&self) -> usize {
        self.m
    }

    /// The controller inside, for what this type does not show (α, β, the model).
    pub fn controller(&self) -> &PathFollower<P, EulerLagrange<ArmModel>, AnyPath<P>> {
        &self.inner
    }
}

/// The follower in the simulated loop (a scenario whose path stops at its corners): the
/// controller's channels, η1 the arclength along the whole route. A singular step is not
/// an error here: its damped command is applied, as [`PathFollower`] in the loop does.
impl<const P: usize> Controller for TorqueFollower<P> {
    fn channels(&self) -> Vec<String> {
        self.inner.channels()
    }

    fn step(&mut self, t: f64, meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        match TorqueFollower::step(self, t, meas.q.as_slice(), meas.qdot.as_slice(), u) {
            Ok(_) | Err(StepError::Singular { .. }) => Ok(()),
            Err(e) => Err(format!("t = {t:.3} s: {e}").into()),
        }
    }

    fn report(&self, out: &mut [f64]) {
        self.inner.report(out);
        if let Some(i) = self.eta1_channel {
            out[i] += self.reported_done;
        }
    }
}
