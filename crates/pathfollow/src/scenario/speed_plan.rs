//! `[controller.speed_plan]`: the speed profile along the path, checked against the
//! robot (one limit per joint, each > 0; the joint velocity limits default to the
//! URDF's) and the tangential law (the speed PI, whose start it keeps).

use super::checks::positive;
use super::controller::{ControllerChoice, ControllerSpec};
use super::robot::Robot;
use crate::control::outer::TangentialLaw;
use crate::experiment::speed_plan::{PlanObjective, SpeedPlanSettings};
use crate::path::feed::ProgramFeeds;
use crate::source::{Issue, issue};
use crate::system::kinematic::urdf_velocity_limits;

const KEY: &str = "controller.speed_plan";

/// The settings of `[controller]`'s speed plan (path following: `controller.kind`'s
/// check refuses it elsewhere) with the joint velocity limits resolved, or the first
/// problem.
pub(super) fn build(
    controller: Option<&ControllerSpec>,
    robot: &Robot,
    choice: &ControllerChoice,
    closed_path: bool,
    feeds: Option<&ProgramFeeds>,
) -> Result<Option<SpeedPlanSettings>, Issue> {
    let Some(plan) = controller.and_then(|c| c.speed_plan.as_ref()) else {
        return Ok(None);
    };
    let ControllerChoice::PathFollowing(settings) = choice else {
        return Err(issue(KEY, "applies to kind = \"path_following\" only"));
    };
    let tangential = &settings.tangential;
    let Robot::Urdf(arm) = robot else {
        return Err(issue(
            KEY,
            "plans along the joint path of a URDF arm on a fixed base (its joint limits)",
        ));
    };
    if !matches!(tangential, TangentialLaw::SpeedPi { .. }) {
        return Err(issue(
            KEY,
            "sets the speed reference of tangential.law = \"speed_pi\" along the path; a timed position has none",
        ));
    }
    let joints = arm.joints.len();
    let velocity = match &plan.joint_velocity {
        Some(v) => v.clone(),
        None => {
            let v = urdf_velocity_limits(arm);
            if let Some(j) = v.iter().position(|x| !x.is_finite()) {
                return Err(issue(
                    format!("{KEY}.joint_velocity"),
                    format!(
                        "missing: the URDF gives joint `{}` no velocity limit; give one per joint",
                        arm.joints[j].name
                    ),
                ));
            }
            v
        }
    };
    for (name, list) in [
        ("joint_velocity", &velocity),
        ("joint_acceleration", &plan.joint_acceleration),
    ] {
        if list.len() != joints {
            return Err(issue(
                format!("{KEY}.{name}"),
                format!("has {} entries, the robot has {joints} joints", list.len()),
            ));
        }
        for (j, v) in list.iter().enumerate() {
            positive(&format!("{KEY}.{name}[{j}]"), *v)?;
        }
    }
    if !(plan.margin.is_finite() && plan.margin > 0.0 && plan.margin <= 1.0) {
        return Err(issue(
            format!("{KEY}.margin"),
            format!(
                "must be in (0, 1] (the fraction of each limit the plan uses), got {}",
                plan.margin
            ),
        ));
    }
    if plan.grid < 4 {
        return Err(issue(
            format!("{KEY}.grid"),
            format!("needs at least 4 grid points, got {}", plan.grid),
        ));
    }
    if plan.refine > 10 {
        return Err(issue(
            format!("{KEY}.refine"),
            format!(
                "at most 10 refining pilots (each is a simulated lap), got {}",
                plan.refine
            ),
        ));
    }
    if let Some(cap) = plan.tool_speed {
        positive(&format!("{KEY}.tool_speed"), cap)?;
    }
    positive(&format!("{KEY}.closure_tolerance"), plan.closure_tolerance)?;
    positive(&format!("{KEY}.hold_bandwidth"), plan.hold_bandwidth)?;
    if !(plan.smoothing.is_finite() && plan.smoothing >= 0.0) {
        return Err(issue(
            format!("{KEY}.smoothing"),
            format!("must be finite and ≥ 0 (m of arclength), got {}", plan.smoothing),
        ));
    }
    if plan.start_on_plan && !closed_path {
        return Err(issue(
            format!("{KEY}.start_on_plan"),
            "starts on the periodic joint path of a closed path; an open path's run starts where the scenario puts it",
        ));
    }
    if !(2..=64).contains(&plan.max_laps) {
        return Err(issue(
            format!("{KEY}.max_laps"),
            format!(
                "must be 2 to 64 (laps of a pilot on the model), got {}",
                plan.max_laps
            ),
        ));
    }
    match (plan.objective, plan.process_speed) {
        (PlanObjective::ProcessSpeed, None) => {
            return Err(issue(
                format!("{KEY}.process_speed"),
                "missing: objective = \"process_speed\" needs the speed (m/s)",
            ));
        }
        (PlanObjective::ProcessSpeed, Some(v)) => positive(&format!("{KEY}.process_speed"), v)?,
        (PlanObjective::TimeOptimal | PlanObjective::Feed, Some(_)) => {
            return Err(issue(
                format!("{KEY}.process_speed"),
                "applies to objective = \"process_speed\" only",
            ));
        }
        (PlanObjective::TimeOptimal, None) => {}
        (PlanObjective::Feed, None) => match feeds.map(ProgramFeeds::complete) {
            None => {
                return Err(issue(
                    format!("{KEY}.objective"),
                    "\"feed\" follows the F words of a G-code path (path.kind = \"gcode\"); this path has none",
                ));
            }
            Some(Err(line)) => {
                return Err(issue(
                    "path.program",
                    format!(
                        "line {line}: a move without a feed (no F word before it), which objective = \"feed\" needs on every move"
                    ),
                ));
            }
            Some(Ok(_)) => {}
        },
    }
    if plan.input_bounds && !robot.torque_driven() {
        return Err(issue(
            format!("{KEY}.input_bounds"),
            "bounds torques: the arm has drives between its inputs and its joints (voltage-driven); set input_bounds = false",
        ));
    }
    Ok(Some(SpeedPlanSettings {
        joint_velocity: Some(velocity),
        ..plan.clone()
    }))
}
