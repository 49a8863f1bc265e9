//! `[controller]`: path following (Figure 4.1) or the trajectory-tracking baseline —
//! the schema, and its laws checked against the robot's P, N and m.

use super::checks::yes;
use super::checks::{nonnegative, positive, radians_hint};
use super::robot::Robot;
use crate::control::baseline::PidSettings;
use crate::control::osc::OscSettings;
use crate::control::outer::{TangentialLaw, TransversalLaw};
use crate::control::redundancy::BiasSettings;
use crate::control::redundancy::RedundancySettings;
use crate::control::slowdown::SingularitySlowdown;
use crate::control::velocity::VelocitySettings;
use crate::control::{ControlError, ControllerSettings};
use crate::experiment::speed_plan::SpeedPlanSettings;
use crate::source::{Issue, issue};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `[controller]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Path following (Figure 4.1) or the trajectory-tracking baseline of §3.3.
    #[serde(default)]
    pub kind: ControllerKind,
    /// Transverse coordinates: the path's moving frame (Chapter 4) or Chapter 3's level
    /// set of a circle (3.11)-(3.12).
    #[serde(default)]
    pub tube: TubeKind,
    /// Clamp the commanded input to the input limits (path following).
    #[serde(default = "yes")]
    pub saturate: bool,
    /// The tangential law for v_η: (3.17) `speed_pi` or `position_pd` (path following).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangential: Option<TangentialLaw>,
    /// The transversal law for v_ξ: `pd` or (3.20) `robust`, P − 1 gains of each kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transversal: Option<TransversalLaw>,
    /// Redundancy resolution (4.17)-(4.19): weights (one per input), bias (joint limits,
    /// preferred ranges in rad), `constrained` (exact input bounds by a QP).
    #[serde(default)]
    pub redundancy: RedundancySettings,
    /// Trajectory tracking: joint PID gains (default: `PidSettings::cpm` at the start).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pid: Option<PidSettings>,
    /// Trajectory tracking: λ(0) of the reference on the path.
    #[serde(default)]
    pub lambda0: f64,
    /// Trajectory tracking: dλ/dt of the reference (1/s; η2_ref/r on a circle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lambda_rate: Option<f64>,
    /// Velocity following: the relative-degree-one law on joint velocities
    /// (`pathfollow::control::velocity`): speed profile, transversal gains, bias.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<VelocitySettings>,
    /// Operational space: the Cartesian trajectory tracker's gains and timed reference
    /// (`pathfollow::control::osc`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub osc: Option<OscSettings>,
    /// Path following and velocity following: scale the speed reference down near a singular configuration,
    /// s = clamp(σ_min(J)/slow_below, floor, 1) (`pathfollow::control::slowdown`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub singularity: Option<SingularitySlowdown>,
    /// Path following: plan the speed reference along the path within the robot's joint
    /// velocity, acceleration and input limits (`pathfollow::experiment::speed_plan`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_plan: Option<SpeedPlanSettings>,
}

/// Which controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The path follower (transverse feedback linearization, Figure 4.1).
    #[default]
    PathFollowing,
    /// Independent-joint PID on inverse-kinematics references (§3.3; CPM P = 4, circle).
    TrajectoryPid,
    /// The path follower of velocity- or position-commanded arms (relative degree one;
    /// `[plant] kind = "kinematic"`, `[controller.velocity]`).
    VelocityFollowing,
    /// The operational-space trajectory tracker of torque-driven arms (computed torque
    /// with a Cartesian PD on a timed reference along the path; `[controller.osc]`): the
    /// baseline the path follower replaces.
    OperationalSpace,
}

/// Which transverse coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TubeKind {
    /// The moving frame of the path (Chapter 4).
    #[default]
    Frame,
    /// Chapter 3's level set of a circle (3.11)-(3.12); needs `path.kind = "circle"`, P ≥ 3.
    LevelSet,
}

/// The controller of `spec` for `robot`. The trajectory-tracking baseline's default
/// gains depend on the start: `default_pid` gives them.
/// The controller of a simulation.
// Built once per scenario: the variants' sizes cost nothing here.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum ControllerChoice {
    /// The path follower (Figure 4.1).
    PathFollowing(ControllerSettings),
    /// The velocity-level path follower.
    VelocityFollowing(VelocitySettings),
    /// The operational-space trajectory tracker.
    OperationalSpace(OscSettings),
    /// §3.3's independent-joint PID on inverse-kinematics references (CPM, P = 4).
    TrajectoryPid {
        /// The gains.
        pid: PidSettings,
        /// λ(0) of the reference.
        lambda0: f64,
        /// dλ/dt of the reference (1/s).
        rate: f64,
    },
}

pub(super) fn build(
    controller: Option<&ControllerSpec>,
    robot: &Robot,
    free: usize,
    default_pid: impl FnOnce() -> Option<PidSettings>,
) -> Result<ControllerChoice, Issue> {
    let Some(c) = controller else {
        return Err(issue(
            "controller",
            "missing: a simulation needs a [controller] table",
        ));
    };
    let limits = robot.limits();
    let (p, dof, inputs) = (robot.output_dim(), limits.q_min.len(), limits.u_min.len());
    check_redundancy(c, robot)?;
    // Each kind's own table; the others' keys are refused.
    let own: &[&str] = match c.kind {
        ControllerKind::PathFollowing => &[
            "tangential",
            "transversal",
            "redundancy",
            "singularity",
            "speed_plan",
        ],
        ControllerKind::TrajectoryPid => &["pid", "lambda_rate", "lambda0"],
        ControllerKind::VelocityFollowing => &["velocity", "singularity"],
        ControllerKind::OperationalSpace => &["osc"],
    };
    for (k, set) in [
        ("velocity", c.velocity.is_some()),
        ("osc", c.osc.is_some()),
        ("redundancy", c.redundancy != RedundancySettings::default()),
        ("singularity", c.singularity.is_some()),
        ("speed_plan", c.speed_plan.is_some()),
    ] {
        if set && !own.contains(&k) {
            return Err(issue(
                format!("controller.{k}"),
                format!("does not apply to kind = \"{}\"", kind_name(c.kind)),
            ));
        }
    }
    match c.kind {
        ControllerKind::VelocityFollowing | ControllerKind::OperationalSpace => {
            for (k, set) in [
                ("tangential", c.tangential.is_some()),
                ("transversal", c.transversal.is_some()),
                ("pid", c.pid.is_some()),
                ("lambda_rate", c.lambda_rate.is_some()),
            ] {
                if set {
                    return Err(issue(
                        format!("controller.{k}"),
                        format!("does not apply to kind = \"{}\"", kind_name(c.kind)),
                    ));
                }
            }
            if !matches!(robot, Robot::Urdf(_)) {
                return Err(issue(
                    "controller.kind",
                    format!("`{}` drives a URDF arm on a fixed base", kind_name(c.kind)),
                ));
            }
            if c.kind == ControllerKind::VelocityFollowing {
                let Some(v) = &c.velocity else {
                    return Err(issue(
                        "controller.velocity",
                        "missing: velocity following needs its [controller.velocity] table",
                    ));
                };
                let mut v = v.clone();
                if let Some(slow) = &c.singularity {
                    slow.validate()
                        .map_err(|e| issue("controller.singularity", e.to_string()))?;
                    v.singularity = Some(*slow);
                }
                return Ok(ControllerChoice::VelocityFollowing(v));
            }
            let Some(o) = &c.osc else {
                return Err(issue(
                    "controller.osc",
                    "missing: the operational-space tracker needs its [controller.osc] table",
                ));
            };
            o.validate::<3>()
                .map_err(|e| issue("controller.osc", e.to_string()))?;
            Ok(ControllerChoice::OperationalSpace(o.clone()))
        }
        ControllerKind::PathFollowing => {
            for (k, set) in [("pid", c.pid.is_some()), ("lambda_rate", c.lambda_rate.is_some())] {
                if set {
                    return Err(issue(
                        format!("controller.{k}"),
                        "applies to kind = \"trajectory_pid\" only",
                    ));
                }
            }
            let Some(t) = &c.tangential else {
                return Err(issue(
                    "controller.tangential",
                    "missing: path following needs a tangential law",
                ));
            };
            t.validate().map_err(setting_issue)?;
            let Some(x) = &c.transversal else {
                return Err(issue(
                    "controller.transversal",
                    "missing: path following needs a transversal law",
                ));
            };
            // One transversal loop per held component: a pose path's free tool rotation
            // has none.
            let axes = p - 1 - free;
            x.build(axes).map_err(|e| {
                // A setting the law names (`transversal.rho`) is placed at its own key;
                // anything else at the law's table.
                let mut i = setting_issue(e);
                if !i.key.starts_with("controller.transversal") {
                    i.key = "controller.transversal".into();
                }
                i.message = if free == 0 {
                    format!("{} (P − 1 = {axes} transversal axes for this robot)", i.message)
                } else {
                    format!(
                        "{} ({axes} transversal axes: two of position, {} of orientation, the free tool axis has none)",
                        i.message,
                        3 - free
                    )
                };
                i
            })?;
            if let Some(slow) = &c.singularity {
                slow.validate()
                    .map_err(|e| issue("controller.singularity", e.to_string()))?;
                if !matches!(t, TangentialLaw::SpeedPi { .. }) {
                    return Err(issue(
                        "controller.singularity",
                        "scales the speed reference of tangential.kind = \"speed_pi\"; a timed position has none",
                    ));
                }
                if !matches!(robot, Robot::Urdf(_) | Robot::Cpm(_) | Robot::Arm(_)) {
                    return Err(issue(
                        "controller.singularity",
                        "needs an arm's output Jacobian: a URDF arm, the CPM or a planar arm",
                    ));
                }
            }
            Ok(ControllerChoice::PathFollowing(ControllerSettings {
                tangential: *t,
                transversal: x.clone(),
                redundancy: c.redundancy.clone(),
                saturate: c.saturate,
                singularity: c.singularity,
                // Planned after the robot and the path are built (`planning`).
                along_path: None,
                joint_path: None,
            }))
        }
        ControllerKind::TrajectoryPid => {
            if !(matches!(robot, Robot::Cpm(_)) && p == 4) {
                return Err(issue(
                    "controller.kind",
                    "trajectory_pid tracks IK references of the CPM with output wrist_pose (P = 4)",
                ));
            }
            for (k, set) in [
                ("tangential", c.tangential.is_some()),
                ("transversal", c.transversal.is_some()),
            ] {
                if set {
                    return Err(issue(
                        format!("controller.{k}"),
                        "applies to kind = \"path_following\" only",
                    ));
                }
            }
            let rate = match c.lambda_rate {
                Some(v) if v.is_finite() => v,
                Some(v) => {
                    return Err(issue(
                        "controller.lambda_rate",
                        format!("must be finite, got {v}"),
                    ));
                }
                None => {
                    return Err(issue(
                        "controller.lambda_rate",
                        "missing: trajectory_pid needs dλ/dt",
                    ));
                }
            };
            if !c.lambda0.is_finite() {
                return Err(issue("controller.lambda0", "must be finite"));
            }
            if c.redundancy.constrained {
                return Err(issue(
                    "controller.redundancy.constrained",
                    "applies to path following only",
                ));
            }
            let pid = match &c.pid {
                Some(pid) => {
                    for (k, v) in [("kp", &pid.kp), ("kd", &pid.kd), ("ki", &pid.ki)] {
                        if v.len() != dof {
                            return Err(issue(
                                format!("controller.pid.{k}"),
                                format!("has {} gains, the robot has {dof} joints", v.len()),
                            ));
                        }
                        for (i, g) in v.iter().enumerate() {
                            nonnegative(&format!("controller.pid.{k}[{i}]"), *g)?;
                        }
                    }
                    pid.clone()
                }
                None => {
                    default_pid().ok_or_else(|| issue("controller.pid", "missing: give the PID gains"))?
                }
            };
            let _ = inputs;
            Ok(ControllerChoice::TrajectoryPid {
                pid,
                lambda0: c.lambda0,
                rate,
            })
        }
    }
}

/// The redundancy resolution's weights (one per input) and bias ranges (inside the
/// joint limits, in radians).
fn check_redundancy(c: &ControllerSpec, robot: &Robot) -> Result<(), Issue> {
    let limits = robot.limits();
    let (dof, inputs) = (limits.q_min.len(), limits.u_min.len());
    let red = &c.redundancy;
    if !red.weights.is_empty() && red.weights.len() != inputs {
        return Err(issue(
            "controller.redundancy.weights",
            format!(
                "has {} weights, the robot has {inputs} inputs (one weight per input)",
                red.weights.len()
            ),
        ));
    }
    for (i, w) in red.weights.iter().enumerate() {
        positive(&format!("controller.redundancy.weights[{i}]"), *w)?;
    }
    positive("controller.redundancy.singular_threshold", red.singular_threshold)?;
    if let BiasSettings::PreferredRanges { ranges } = &red.bias {
        for (i, &(j, lo, hi)) in ranges.iter().enumerate() {
            let key = format!("controller.redundancy.bias.ranges[{i}]");
            if j >= dof {
                return Err(issue(
                    key,
                    format!("joint {j} does not exist (the robot has {dof} joints)"),
                ));
            }
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(issue(key, format!("needs finite min < max, got [{lo}, {hi}]")));
            }
            let (qlo, qhi) = (limits.q_min[j], limits.q_max[j]);
            if lo < qlo || hi > qhi {
                return Err(issue(
                    key,
                    format!(
                        "preferred range [{lo}, {hi}] of joint {j} is outside its limits [{qlo:.4}, {qhi:.4}] rad{}",
                        radians_hint(&[lo, hi])
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The kind as files name it.
fn kind_name(kind: ControllerKind) -> &'static str {
    match kind {
        ControllerKind::PathFollowing => "path_following",
        ControllerKind::TrajectoryPid => "trajectory_pid",
        ControllerKind::VelocityFollowing => "velocity_following",
        ControllerKind::OperationalSpace => "operational_space",
    }
}

/// A controller construction error at the `[controller]` key of the setting it names,
/// the message saying only what is wrong (the key names the setting).
fn setting_issue(e: ControlError) -> Issue {
    match e {
        ControlError::InvalidSetting { name, reason }
        | ControlError::NotHurwitz {
            setting: name,
            reason,
            ..
        } => issue(format!("controller.{name}"), reason),
        other => issue("controller", other.to_string()),
    }
}
