//! `[controller]` → [`ControllerChoice`]: the laws checked against the robot's P, N and m.

use super::checks::{nonnegative, positive, radians_hint};
use crate::control::ControllerSettings;
use crate::control::baseline::PidSettings;
use crate::control::redundancy::BiasSettings;
use crate::scenario::built::{ControllerChoice, Robot};
use crate::scenario::spec::{ControllerKind, ControllerSpec, ScenarioSpec};
use crate::source::{Issue, issue};

/// The controller of `spec` for `robot`. The trajectory-tracking baseline's default
/// gains depend on the start: `default_pid` gives them.
pub(super) fn build(
    spec: &ScenarioSpec,
    robot: &Robot,
    default_pid: impl FnOnce() -> Option<PidSettings>,
) -> Result<ControllerChoice, Issue> {
    let Some(c) = &spec.controller else {
        return Err(issue(
            "controller",
            "missing: a simulation needs a [controller] table",
        ));
    };
    let limits = robot.limits();
    let (p, dof, inputs) = (robot.output_dim(), limits.q_min.len(), limits.u_min.len());
    check_redundancy(c, robot)?;
    match c.kind {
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
            t.validate()
                .map_err(|e| issue("controller.tangential", e.to_string()))?;
            let Some(x) = &c.transversal else {
                return Err(issue(
                    "controller.transversal",
                    "missing: path following needs a transversal law",
                ));
            };
            x.build(p - 1).map_err(|e| {
                issue(
                    "controller.transversal",
                    format!("{e} (P − 1 = {} transversal axes for this robot)", p - 1),
                )
            })?;
            Ok(ControllerChoice::PathFollowing(ControllerSettings {
                tangential: *t,
                transversal: x.clone(),
                redundancy: c.redundancy.clone(),
                saturate: c.saturate,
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
                None => default_pid().ok_or_else(|| issue("controller.pid", "missing: give the PID gains"))?,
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
