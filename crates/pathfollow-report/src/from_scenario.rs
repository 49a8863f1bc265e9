//! A [`RunRecord`] from a built scenario and its run (`pathfollow::scenario`): the
//! scenario's robot gives the joint and input limits and the stick figure (the CPM, the
//! planar arm, a URDF arm; mounted on its base for a mobile manipulator, with base
//! snapshots, Figures 5.3 and 5.10), its path the polyline, the run's log the time series.
//! The command line's `pathfollow run` and the headless-browser test use it.

use pathfollow::control::redundancy::BiasSettings;
use pathfollow::experiment::Outcome;
use pathfollow::path::file::{AnyPath, PathVisitor};
use pathfollow::scenario::Scenario;
use pathfollow::scenario::built::{ControllerChoice, Robot};
use pathfollow::system::MechanicalModel;
use pathfollow::system::mobile::{MobileManipulator, MobileSettings};
use pathfollow::system::vehicle::Vehicle;

use crate::from_log::{arm_scene, limit_channels, mobile_scene, path_polyline, record_from_log};
use crate::{ReportError, RunRecord};

fn invalid(what: &str, e: impl std::fmt::Display) -> ReportError {
    ReportError::Invalid(format!("{what}: {e}"))
}

/// The path as a polyline, 20 points per segment.
struct Polyline;

impl PathVisitor for Polyline {
    type Output = (Vec<[f64; 3]>, bool);
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> Self::Output {
        path_polyline(path.curve(), 20)
    }
}

/// What a mobile manipulator adds to the drawing: its mounting and base.
fn mobile_of(robot: &Robot) -> Option<(&MobileSettings, &Vehicle)> {
    fn of<A: MechanicalModel>(m: &MobileManipulator<A>) -> (&MobileSettings, &Vehicle) {
        (m.settings(), m.vehicle())
    }
    match robot {
        Robot::MobileCpm(m) => Some(of(m)),
        Robot::MobileUrdf { system, .. } => Some(of(system)),
        _ => None,
    }
}

/// The record of a simulated run of `scenario` (`summary` is what `summary.json` holds),
/// with at most `max_frames` frames of playback; `None` when the scenario has no arm or
/// no path to draw (the two blocks of Example 3, analyses).
pub fn record(
    scenario: &Scenario,
    outcome: &Outcome,
    summary: &serde_json::Value,
    max_frames: usize,
) -> Result<Option<RunRecord>, ReportError> {
    let Ok(sim) = scenario.simulation() else {
        return Ok(None);
    };
    let (Some(path), Some(arm)) = (sim.path.loaded(), sim.robot.arm_model()) else {
        return Ok(None);
    };
    let robot = &sim.robot;
    let arm_names = robot.joint_names();
    let preferred: Vec<(usize, f64, f64)> = match &sim.controller {
        ControllerChoice::PathFollowing(s) => match &s.redundancy.bias {
            BiasSettings::PreferredRanges { ranges } => ranges.clone(),
            _ => Vec::new(),
        },
        ControllerChoice::VelocityFollowing(v) => match &v.bias {
            pathfollow::control::velocity::VelocityBias::PreferredRanges { ranges, .. } => ranges.clone(),
            _ => Vec::new(),
        },
        ControllerChoice::TrajectoryPid { .. } | ControllerChoice::OperationalSpace(_) => Vec::new(),
    };
    let unit = robot.input_unit();
    let (joints, inputs, scene) = match (robot.mobile_layout(), mobile_of(robot)) {
        (Some(l), Some((settings, vehicle))) => {
            let mut names: Vec<String> = (0..l.dof)
                .map(|i| arm_names.get(i).cloned().unwrap_or_else(|| format!("q{}", i + 1)))
                .collect();
            names.extend(["base x_b".to_string(), "base y_b".into(), "heading θ".into()]);
            names.extend((0..l.steerability).map(|j| format!("steering σ{}", j + 1)));
            let mut units = vec!["rad"; l.dof];
            units.extend(["m", "m", "rad"]);
            units.extend(std::iter::repeat_n("rad", l.steerability));
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            let (joints, mut inputs) = limit_channels(robot.limits(), &refs, &units, unit, &preferred);
            for (i, c) in inputs.iter_mut().enumerate().skip(robot.arm_inputs()) {
                c.unit = "base: m/s², rad/s², rad/s".into();
                c.label = format!("u{} (base)", i + 1);
            }
            let scene = mobile_scene(arm, settings, &outcome.log, vehicle.footprint(), max_frames)
                .map_err(|e| invalid("the mobile manipulator's scene", e))?;
            (joints, inputs, scene)
        }
        _ => {
            let refs: Vec<&str> = arm_names.iter().map(String::as_str).collect();
            let (joints, inputs) = limit_channels(robot.limits(), &refs, &[], unit, &preferred);
            let scene =
                arm_scene(arm, &outcome.log, max_frames).map_err(|e| invalid("the stick figure", e))?;
            (joints, inputs, scene)
        }
    };
    let meta = &scenario.spec.scenario;
    let mut record = record_from_log(
        &meta.name,
        &meta.description,
        summary.clone(),
        &outcome.log,
        path.path.visit(Polyline),
        joints,
        inputs,
        Some(scene),
    );
    // A pose path: the tool's orientation error at the nearest path point, per step.
    if let Some(tube) = path.pose_tube() {
        let tube = tube.map_err(|e| invalid("the pose tube", e))?;
        record.series.push(
            "orientation_error",
            pathfollow::sim::metrics::orientation_errors(&outcome.log, &tube),
        );
        record.held_orientation_components = 3 - usize::from(tube.free_axis().is_some());
    }
    Ok(Some(record))
}
