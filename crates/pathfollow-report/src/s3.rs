//! The report record of scenario S3 (thesis §4.3), built from the library's run: the
//! reference for wiring other scenarios into `pathfollow run`.

use pathfollow::scenario::ScenarioError;
use pathfollow::scenario::s3::{self, S3Options, S3Run};
use pathfollow::system::{CpmArm, CpmOutput, MechanicalModel};

use crate::RunRecord;
use crate::from_log::{arm_scene, limit_channels, path_polyline, record_from_log};

/// The CPM's joint names (§2.1.1).
pub const CPM_JOINTS: [&str; 4] = ["waist q1", "shoulder q2", "elbow q3", "wrist q4"];

/// The record of an S3 run: the log's columns, the path at 20 points per segment, the
/// CPM's joint limits with the wrist's preferred range of (4.18), the ±50 % duty-cycle
/// input limits and the stick figure at up to `max_frames` steps. `summary` is what
/// `summary.json` holds.
pub fn s3_record(
    name: &str,
    description: &str,
    run: &S3Run,
    summary: serde_json::Value,
    max_frames: usize,
) -> Result<RunRecord, ScenarioError> {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let path = s3::path()?;
    let (lo, hi) = run.options.wrist.bounds();
    let (joints, inputs) = limit_channels(arm.limits(), &CPM_JOINTS, &[], "% duty", &[(3, lo, hi)]);
    let scene = arm_scene(arm.model(), &run.log, max_frames)?;
    Ok(record_from_log(
        name,
        description,
        summary,
        &run.log,
        path_polyline(path.curve(), 20),
        joints,
        inputs,
        Some(scene),
    ))
}

/// Runs S3 with `options` and returns its record with a summary of the measures.
pub fn run_s3_record(options: S3Options, max_frames: usize) -> Result<RunRecord, ScenarioError> {
    let run = s3::run(options)?;
    let summary = serde_json::json!({
        "scenario": "S3",
        "options": run.options,
        "measures": run.measures,
        "control_steps": run.log.len(),
    });
    s3_record(
        "S3",
        "CPM-like arm, P = 3, closed self-intersecting quintic through 15 waypoints, η2_ref = 0.1 m/s, \
         20 ms loop, encoders, plant with model error (thesis §4.3)",
        &run,
        summary,
        max_frames,
    )
}
