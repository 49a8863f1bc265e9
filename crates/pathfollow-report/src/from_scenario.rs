//! A [`RunRecord`] from a checked scenario and its run (`pathfollow::scenario`): the
//! scenario's robot gives the joint and input limits and the stick figure (the CPM, the
//! planar arm, a URDF arm; mounted on its base for a mobile manipulator, with base
//! snapshots, Figures 5.3 and 5.10), its path the polyline, the run's log the time series.
//! The command line's `pathfollow run` and the headless-browser test use it.

use pathfollow::control::redundancy::BiasSettings;
use pathfollow::path::file::{CurveByDimension, LoadedPath};
use pathfollow::scenario::load::{Scenario, cpm_params, planar_params};
use pathfollow::scenario::models;
use pathfollow::scenario::runner::Outcome;
use pathfollow::scenario::spec::{RobotSpec, VehicleSpec};
use pathfollow::system::{ArmModel, CpmArm, Limits, MechanicalModel, planar_arm};

use crate::from_log::{arm_scene, limit_channels, mobile_scene, path_polyline, record_from_log};
use crate::{ReportError, RunRecord, Scene};

fn invalid(what: &str, e: impl std::fmt::Display) -> ReportError {
    ReportError::Invalid(format!("{what}: {e}"))
}

/// The CPM's joint names (§2.1.1).
const CPM_JOINTS: [&str; 4] = ["waist q1", "shoulder q2", "elbow q3", "wrist q4"];

fn polyline(path: &LoadedPath) -> (Vec<[f64; 3]>, bool) {
    match &path.curve {
        CurveByDimension::P2(c) => path_polyline(c, 20),
        CurveByDimension::P3(c) => path_polyline(c, 20),
        CurveByDimension::P4(c) => path_polyline(c, 20),
        CurveByDimension::P5(c) => path_polyline(c, 20),
        CurveByDimension::P6(c) => path_polyline(c, 20),
    }
}

/// What the report needs of a robot: its arm model (for the stick figure), limits, joint
/// names and input unit.
type Drawable = (ArmModel, Limits, Vec<String>, &'static str);

/// The scenario's arm as a [`Drawable`]; `None` for systems that are not arms (the two
/// blocks of Example 3).
fn robot(scenario: &Scenario, robot: &RobotSpec) -> Result<Option<Drawable>, ReportError> {
    if let Some((params, output)) = cpm_params(robot) {
        let arm = CpmArm::new(params, output).map_err(|e| invalid("the CPM-like arm", e))?;
        return Ok(Some((
            arm.model().clone(),
            arm.limits().clone(),
            CPM_JOINTS.iter().map(|s| s.to_string()).collect(),
            "% duty",
        )));
    }
    if let Some(p) = planar_params(robot) {
        let arm = planar_arm(&p).map_err(|e| invalid("the planar arm", e))?;
        let limits = arm.limits().clone();
        return Ok(Some((arm, limits, Vec::new(), "N·m")));
    }
    if let Some(u) = &scenario.urdf {
        let unit = if matches!(robot, RobotSpec::Urdf { drives, .. } if !drives.is_empty()) {
            "V or N·m"
        } else {
            "N·m"
        };
        return Ok(Some((
            u.model.clone(),
            u.model.limits().clone(),
            u.joints.iter().map(|j| j.name.clone()).collect(),
            unit,
        )));
    }
    Ok(None)
}

/// A mobile manipulator's (Chapter 5) system limits, coordinate names and scene: the arm
/// mounted on the base of `[vehicle]`, base snapshots with the vehicle's footprint.
struct MobileDrawing {
    limits: Limits,
    names: Vec<String>,
    units: Vec<&'static str>,
    arm_inputs: usize,
    scene: Scene,
}

fn mobile_drawing(
    arm: &ArmModel,
    arm_names: &[String],
    v: &VehicleSpec,
    outcome: &Outcome,
    max_frames: usize,
) -> Result<MobileDrawing, ReportError> {
    let sys = models::mount(arm.clone(), v).map_err(|i| invalid(&format!("`{}`", i.key), i.message))?;
    let l = sys.layout();
    let mut names: Vec<String> = (0..l.dof)
        .map(|i| arm_names.get(i).cloned().unwrap_or_else(|| format!("q{}", i + 1)))
        .collect();
    names.extend(["base x_b".to_string(), "base y_b".into(), "heading θ".into()]);
    names.extend((0..l.steerability).map(|j| format!("steering σ{}", j + 1)));
    let mut units = vec!["rad"; l.dof];
    units.extend(["m", "m", "rad"]);
    units.extend(std::iter::repeat_n("rad", l.steerability));
    let scene = mobile_scene(
        arm,
        sys.settings(),
        &outcome.log,
        models::footprint(sys.vehicle()),
        max_frames,
    )
    .map_err(|e| invalid("the mobile manipulator's scene", e))?;
    Ok(MobileDrawing {
        limits: sys.limits().clone(),
        names,
        units,
        arm_inputs: arm.input_dim(),
        scene,
    })
}

/// The record of a simulated run of `scenario` (`summary` is what `summary.json` holds),
/// with at most `max_frames` frames of playback; `None` when the scenario has no arm or
/// no path to draw (the two blocks of Example 3).
pub fn record(
    scenario: &Scenario,
    outcome: &Outcome,
    summary: &serde_json::Value,
    max_frames: usize,
) -> Result<Option<RunRecord>, ReportError> {
    let (Some(path), Some(spec)) = (&scenario.path, &scenario.spec.robot) else {
        return Ok(None);
    };
    let Some(arm) = robot(scenario, spec)? else {
        return Ok(None);
    };
    let (model, limits, names, unit) = arm;
    let mobile = match &scenario.spec.vehicle {
        Some(v) => Some(mobile_drawing(&model, &names, v, outcome, max_frames)?),
        None => None,
    };
    let preferred: Vec<(usize, f64, f64)> = scenario
        .spec
        .controller
        .as_ref()
        .map(|c| match &c.redundancy.bias {
            BiasSettings::PreferredRanges { ranges } => ranges.clone(),
            _ => Vec::new(),
        })
        .unwrap_or_default();
    let (joints, inputs, scene) = match mobile {
        Some(m) => {
            let refs: Vec<&str> = m.names.iter().map(String::as_str).collect();
            let (joints, mut inputs) = limit_channels(&m.limits, &refs, &m.units, unit, &preferred);
            for (i, c) in inputs.iter_mut().enumerate().skip(m.arm_inputs) {
                c.unit = "base: m/s², rad/s², rad/s".into();
                c.label = format!("u{} (base)", i + 1);
            }
            (joints, inputs, m.scene)
        }
        None => {
            let refs: Vec<&str> = names.iter().map(String::as_str).collect();
            let (joints, inputs) = limit_channels(&limits, &refs, &[], unit, &preferred);
            let scene =
                arm_scene(&model, &outcome.log, max_frames).map_err(|e| invalid("the stick figure", e))?;
            (joints, inputs, scene)
        }
    };
    let meta = &scenario.spec.scenario;
    let record = record_from_log(
        &meta.name,
        &meta.description,
        summary.clone(),
        &outcome.log,
        polyline(path),
        joints,
        inputs,
        Some(scene),
    );
    Ok(Some(record))
}
