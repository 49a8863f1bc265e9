//! The figures and `report.html` of a simulated run (issue 6): the scenario's robot gives
//! the joint and input limits and the stick figure, its path the polyline, the run's log
//! the time series; `pathfollow-report` draws them.

use std::path::Path;

use anyhow::{Context, Result};
use pathfollow::control::redundancy::BiasSettings;
use pathfollow::path::file::{CurveByDimension, LoadedPath};
use pathfollow::scenario::load::{Scenario, cpm_params, planar_params};
use pathfollow::scenario::runner::Outcome;
use pathfollow::scenario::spec::RobotSpec;
use pathfollow::system::{ArmModel, CpmArm, Limits, MechanicalModel, planar_arm};
use pathfollow_report::from_log::{arm_scene, limit_channels, path_polyline, record_from_log};
use pathfollow_report::{ReportFiles, ReportOptions, write_report};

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
type Drawable = (ArmModel, Limits, Vec<&'static str>, &'static str);

/// The scenario's robot as a [`Drawable`]; `None` for systems that are not arms (the two
/// blocks of Example 3).
fn robot(robot: &RobotSpec) -> Result<Option<Drawable>> {
    if let Some((params, output)) = cpm_params(robot) {
        let arm = CpmArm::new(params, output).context("building the CPM-like arm")?;
        return Ok(Some((
            arm.model().clone(),
            arm.limits().clone(),
            CPM_JOINTS.to_vec(),
            "% duty",
        )));
    }
    if let Some(p) = planar_params(robot) {
        let arm = planar_arm(&p).context("building the planar arm")?;
        let limits = arm.limits().clone();
        return Ok(Some((arm, limits, Vec::new(), "N·m")));
    }
    Ok(None)
}

/// Writes the figures (PNG, SVG) and last `report.html` into `dir`, or returns `None`
/// when the scenario has no arm or no path to draw.
pub fn write(
    scenario: &Scenario,
    outcome: &Outcome,
    summary: &serde_json::Value,
    dir: &Path,
) -> Result<Option<ReportFiles>> {
    let (Some(path), Some(spec)) = (&scenario.path, &scenario.spec.robot) else {
        return Ok(None);
    };
    let Some(arm) = robot(spec)? else {
        return Ok(None);
    };
    let (model, limits, names, unit) = arm;
    let preferred: Vec<(usize, f64, f64)> = scenario
        .spec
        .controller
        .as_ref()
        .map(|c| match &c.redundancy.bias {
            BiasSettings::PreferredRanges { ranges } => ranges.clone(),
            _ => Vec::new(),
        })
        .unwrap_or_default();
    let (joints, inputs) = limit_channels(&limits, &names, &[], unit, &preferred);
    let options = ReportOptions::default();
    let scene = arm_scene(&model, &outcome.log, options.max_frames).context("the stick figure")?;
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
    let files = write_report(&record, dir, &options)
        .with_context(|| format!("writing the report into {}", dir.display()))?;
    Ok(Some(files))
}
