//! [`KinematicFollower`]: the relative-degree-one path follower of a velocity-commanded
//! arm in the user's loop, commanding joint velocities or streaming position setpoints.

use super::legs::Legs;
use super::{
    BuildError, IntoPath, Options, Progress, Status, StatusOptions, StepError, check_command,
    check_measurement, decide, leg_status, speed_of,
};
use crate::control::slowdown::SingularitySlowdown;
use crate::control::velocity::{VelocityEvents, VelocityFollower, VelocityReport, VelocitySettings};
use crate::path::file::AnyPath;
use crate::scenario::Scenario;
use crate::scenario::built::{ControllerChoice, Departure, Robot, SimPath};
use crate::system::kinematic::{CommandInterface, urdf_velocity_limits};
use crate::system::urdf::UrdfArm;
use crate::system::{ArmModel, MechanicalModel};

/// How the robot takes the command of a [`KinematicFollower`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Interface {
    /// Joint velocities u (rad/s or m/s), e.g. RTDE `speedj`.
    #[default]
    Velocity,
    /// Joint position setpoints (rad or m) sent every `period` seconds, e.g. RTDE
    /// `servoj`: the velocity law integrated, q_cmd(t_{k+1}) = q_cmd(t_k) + T u_k with
    /// q_cmd(t_0) = q(t_0) measured, clamped to the joint limits — the law of
    /// [`crate::control::velocity::PositionStreaming`], whose docs give the stability
    /// condition on the robot's position gain.
    Position {
        /// T (s), > 0: the streaming period.
        period: f64,
    },
}

/// The path follower of a velocity-commanded arm for the user's own loop ([module
/// docs](super)): `step(t, q, q̇, &mut u)` writes joint velocities or position setpoints
/// ([`Interface`]) and returns the [`Status`].
///
/// Per step: y = h(q), J(q), Algorithm 1 and the tube coordinates, then the joint
/// velocity closest to the bias r(q) that gives d/dt (η1, ξ1) = (s·η2_ref,
/// −kξ1 − k_i∫ξ1) exactly ([`crate::control::velocity`]), scaled into the velocity
/// bounds. q̇ only enters the reported η2, ξ2 (and through η2 the test for rest at the
/// end). The singularity slow-down ([`Options::singularity`]) scales the speed by
/// s = clamp(σ_min(Dŷ J)/σ_slow, s_floor, 1) with σ_min of the previous step (one
/// period late). Allocates nothing.
pub struct KinematicFollower<const P: usize = 3> {
    inner: VelocityFollower<P, ArmModel, AnyPath<P>>,
    interface: Interface,
    q_min: Vec<f64>,
    q_max: Vec<f64>,
    /// The velocity law's u_k (position interface).
    velocity: Vec<f64>,
    /// q_cmd (position interface).
    setpoint: Vec<f64>,
    /// Setpoints clamped to a joint limit in the last step.
    clamped: usize,
    n: usize,
    progress: Progress,
    /// The legs of a path with corner stops (or the one path).
    legs: Legs<P>,
    /// The run's own status options (a leg's progress has its corner's).
    options: StatusOptions,
    user_scale: f64,
    singularity: Option<SingularitySlowdown>,
    /// The slow-down's scale in effect at the next step.
    singular_scale: f64,
    /// The scale that was in effect at the last step.
    applied_singular_scale: f64,
    singular_threshold: f64,
    clock: Option<f64>,
    previous: Option<f64>,
    status: Option<Status>,
}

impl<const P: usize> KinematicFollower<P> {
    /// The follower of `arm`'s output point on `path`, tuned by `options` (the settings
    /// are [`Options::velocity_settings`]), the command scaled into the URDF's velocity
    /// limits.
    pub fn new(arm: &UrdfArm, path: impl IntoPath<P>, options: &Options) -> Result<Self, BuildError> {
        Self::with_settings(
            arm.model.clone(),
            path,
            &options.velocity_settings(P.saturating_sub(1)),
            &urdf_velocity_limits(arm),
            options.velocity.interface,
            options.singularity,
            &options.status,
        )
    }

    /// The follower with the velocity law's full settings, the velocity bounds (N, > 0,
    /// +∞ for none), the interface and the optional slow-down, for any arm model.
    pub fn with_settings(
        model: ArmModel,
        path: impl IntoPath<P>,
        settings: &VelocitySettings,
        velocity_limits: &[f64],
        interface: Interface,
        singularity: Option<SingularitySlowdown>,
        status: &StatusOptions,
    ) -> Result<Self, BuildError> {
        let (legs, path) = Legs::new(path.into_legs()?, status.finish)?;
        if model.output_dim() != P {
            return Err(BuildError::PathDimension {
                expected: model.output_dim(),
                found: P,
            });
        }
        if let Interface::Position { period } = interface
            && !(period.is_finite() && period > 0.0)
        {
            return Err(BuildError::InvalidOption {
                name: "velocity.interface.period",
                reason: format!("the streaming period must be finite and > 0 s, got {period}"),
            });
        }
        if let Some(slow) = &singularity {
            slow.validate()?;
        }
        let mut progress = Progress::new(&leg_status(status, &legs), &path, Some(speed_of(&settings.speed)))?;
        progress.start_on(&legs, status);
        let n = model.dof();
        let limits = model.limits().clone();
        let inner = VelocityFollower::new(model, path, settings, velocity_limits)?;
        let mut inner = inner;
        inner.set_speed_scale(progress.leg_scale());
        Ok(KinematicFollower {
            inner,
            interface,
            q_min: limits.q_min,
            q_max: limits.q_max,
            velocity: vec![0.0; n],
            setpoint: vec![0.0; n],
            clamped: 0,
            n,
            progress,
            legs,
            options: *status,
            user_scale: 1.0,
            singularity,
            singular_scale: 1.0,
            applied_singular_scale: 1.0,
            singular_threshold: settings.singular_threshold,
            clock: None,
            previous: None,
            status: None,
        })
    }

    /// The velocity follower of a scenario file or built-in (`[controller] kind =
    /// "velocity_following"` on a URDF arm, `[plant] kind = "kinematic"`): its robot,
    /// path, law, the plant's velocity bounds and command interface (a position
    /// interface streams at `[simulation] period`).
    pub fn from_scenario(scenario: &Scenario, status: &StatusOptions) -> Result<Self, BuildError> {
        let sim = scenario.simulation()?;
        let ControllerChoice::VelocityFollowing(settings) = &sim.controller else {
            return Err(BuildError::Unsupported {
                what: "the kinematic follower runs `[controller] kind = \"velocity_following\"`",
            });
        };
        let Robot::Urdf(arm) = &sim.robot else {
            return Err(BuildError::Unsupported {
                what: "the kinematic follower runs a fixed-base URDF arm",
            });
        };
        let Departure::Kinematic(plant) = &sim.plant.departure else {
            return Err(BuildError::Unsupported {
                what: "velocity following needs `[plant] kind = \"kinematic\"`",
            });
        };
        let SimPath::Frame(loaded) = &sim.path else {
            return Err(BuildError::Unsupported {
                what: "the kinematic follower follows a path on its moving frame",
            });
        };
        let interface = match plant.command {
            CommandInterface::Velocity => Interface::Velocity,
            CommandInterface::Position { .. } => Interface::Position {
                period: sim.config.control_period,
            },
        };
        Self::with_settings(
            arm.model.clone(),
            loaded,
            settings,
            &plant.velocity_limits,
            interface,
            None,
            status,
        )
    }

    /// Starts (or restarts) the run at the measured (q, q̇): the global search for the
    /// tool's place on the path (Assumption 4.2.1); a position stream starts again from
    /// this step's q. Optional: the first step does it otherwise.
    pub fn initialize(&mut self, q: &[f64], qdot: &[f64]) -> Result<(), StepError> {
        check_measurement(self.n, self.n, 0.0, q, qdot, self.n, None)?;
        let inner = &mut self.inner;
        self.legs.rewind(|leg| inner.switch_path(leg, q))?;
        self.inner.initialize(q)?;
        self.progress.start_on(&self.legs, &self.options);
        self.clock = None;
        self.previous = None;
        self.status = None;
        self.singular_scale = 1.0;
        self.applied_singular_scale = 1.0;
        self.inner
            .set_speed_scale(self.user_scale * self.progress.leg_scale());
        Ok(())
    }

    /// One control step at time `t` (s) with the measured joint positions `q` and
    /// velocities `q̇` (N each): writes the N joint velocities or position setpoints into
    /// `u` ([`Interface`]) and returns the step's [`Status`].
    ///
    /// Errors as [`super::TorqueFollower::step`]; [`StepError::Singular`] when
    /// σ_min(Dŷ J) is below the settings' `singular_threshold`, with the damped command
    /// in `u`. Allocates nothing (but for the errors of the model and the path).
    pub fn step(&mut self, t: f64, q: &[f64], qdot: &[f64], u: &mut [f64]) -> Result<Status, StepError> {
        check_measurement(self.n, self.n, t, q, qdot, u.len(), self.previous)?;
        // The first step of the run (not of a leg: the stream goes on through a turn).
        let first = self.previous.is_none();
        let t0 = *self.clock.get_or_insert(t);
        self.previous = Some(t);
        let time = t - t0;
        self.clamped = 0;
        let report = match self.interface {
            Interface::Velocity => *self.inner.compute(time, q, Some(qdot), u)?,
            Interface::Position { period } => {
                let report = *self.inner.compute(time, q, Some(qdot), &mut self.velocity)?;
                check_command(&self.velocity)?;
                if first {
                    self.setpoint.copy_from_slice(q);
                }
                for i in 0..self.n {
                    let next = self.setpoint[i] + period * self.velocity[i];
                    let held = next.clamp(self.q_min[i], self.q_max[i]);
                    self.clamped += usize::from(held != next);
                    self.setpoint[i] = held;
                }
                u.copy_from_slice(&self.setpoint);
                report
            }
        };
        check_command(u)?;
        let finish_scale = self
            .progress
            .advance(report.tube.yhat[0], report.tube.yhat_dot[0]);
        self.applied_singular_scale = self.singular_scale;
        self.singular_scale = self
            .singularity
            .as_ref()
            .map_or(1.0, |s| s.scale(report.sigma_min));
        self.inner.set_speed_scale(
            self.user_scale * self.progress.leg_scale() * finish_scale * self.singular_scale,
        );
        // At rest at a corner: onto the next leg, whose smooth start begins at the next
        // step (its clock starts there).
        let inner = &mut self.inner;
        if let Some(turned) = self
            .progress
            .turn(&mut self.legs, &self.options, |leg| inner.switch_path(leg, q))
        {
            turned?;
            self.clock = None;
            self.inner
                .set_speed_scale(self.user_scale * self.progress.leg_scale() * self.singular_scale);
        }
        let status = decide(
            report.scale < 1.0 || self.clamped > 0,
            self.progress.finished,
            report.tube.projection.distance,
            self.progress.options.on_path,
            self.applied_singular_scale < 1.0,
        );
        self.status = Some(status);
        if report.damped {
            return Err(StepError::Singular {
                t: time,
                sigma_min: report.sigma_min,
                threshold: self.singular_threshold,
            });
        }
        Ok(status)
    }

    /// The user's speed override s ≥ 0 (1: as designed), from the next step on.
    pub fn set_speed_override(&mut self, scale: f64) {
        self.user_scale = if scale.is_finite() { scale.max(0.0) } else { 0.0 };
    }

    /// The last step's status (None before the first).
    pub fn status(&self) -> Option<Status> {
        self.status
    }

    /// Whether the run has ended.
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

    /// The singularity slow-down's scale in effect at the last step (1: not slowed).
    pub fn speed_scale(&self) -> f64 {
        self.applied_singular_scale
    }

    /// Everything the last step computed (tube coordinates, the designed and commanded
    /// tube velocities, σ_min(Dŷ J), the saturation scale).
    pub fn report(&self) -> Option<&VelocityReport<P>> {
        self.inner.last()
    }

    /// Counts over the run.
    pub fn events(&self) -> &VelocityEvents {
        self.inner.events()
    }

    /// The number of joints N (the length of q, q̇ and u).
    pub fn dof(&self) -> usize {
        self.n
    }

    /// m = N: one velocity (or position setpoint) per joint.
    pub fn inputs(&self) -> usize {
        self.dof()
    }

    /// The controller inside.
    pub fn controller(&self) -> &VelocityFollower<P, ArmModel, AnyPath<P>> {
        &self.inner
    }
}
