//! A Universal Robots UR5 from its URDF (`robots/ur5.urdf`, BSD, via example-robot-data):
//! six joints driven by geared DC motors with voltage inputs ([`drives`]), the tool point `ee_link` as the output (P = 3, N = 6), on a
//! closed quintic spline of the Panda's kind placed in the UR5's workspace, with the
//! plant's masses and inertias off by ±20 % ([`super::panda::inertial_error`]).
//!
//! The UR5's joint limits are ±2π (±π at the elbow): their mid-range is the stretched,
//! singular arm, so the bias (4.18) works on preferred ranges around an elbow-up
//! configuration instead ([`preferred_ranges`]).

use crate::control::redundancy::BiasSettings;
use crate::path::Vector;
use crate::system::urdf::{UrdfArm, UrdfOptions, load_urdf_str};

use super::ScenarioError;
use super::panda::{ArmRun, ArmRunOptions, closed_path, dc_drives, run_urdf_arm};
use crate::system::MotorDrive;

/// The UR5's URDF, shipped in the repository (`robots/ur5.urdf`).
pub const UR5_URDF: &str = include_str!("../../../../robots/ur5.urdf");

/// The elbow-up configuration the preferred ranges are centred on.
pub const HOME: [f64; 6] = [0.0, -1.4, 1.6, -1.8, -1.57, 0.0];

/// The UR5's joints.
pub const JOINTS: [&str; 6] = [
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
];

/// The UR5's drives: [`dc_drives`] with gear ratio 100 on the first three joints and 50
/// on the wrist.
pub fn drives() -> Vec<(String, MotorDrive)> {
    let ratios: Vec<(&str, f64)> = JOINTS
        .iter()
        .enumerate()
        .map(|(i, &n)| (n, if i < 3 { 100.0 } else { 50.0 }))
        .collect();
    dc_drives(&ratios)
}

/// The UR5 model: 6 motor-driven joints ([`drives`]), output the origin of `ee_link`.
pub fn arm() -> Result<UrdfArm, ScenarioError> {
    let options = UrdfOptions {
        output_link: Some("ee_link".into()),
        drives: drives(),
        ..UrdfOptions::default()
    };
    load_urdf_str(UR5_URDF, &options).map_err(|e| ScenarioError::Setup(format!("UR5 URDF: {e}")))
}

/// The path's waypoints: t_k = 2πk/14, (0.50 + 0.08 sin 2t_k, 0.11 + 0.12 sin t_k,
/// 0.35 + 0.05 cos 2t_k).
pub fn waypoints() -> Vec<Vector<3>> {
    (0..14)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 14.0;
            Vector::<3>::new(
                0.50 + 0.08 * (2.0 * t).sin(),
                0.11 + 0.12 * t.sin(),
                0.35 + 0.05 * (2.0 * t).cos(),
            )
        })
        .collect()
}

/// Preferred ranges of (4.18): ±0.6 rad around [`HOME`] for every joint.
pub fn preferred_ranges() -> BiasSettings {
    BiasSettings::PreferredRanges {
        ranges: HOME
            .iter()
            .enumerate()
            .map(|(i, h)| (i, h - 0.6, h + 0.6))
            .collect(),
    }
}

/// Runs the UR5 scenario.
pub fn run(options: ArmRunOptions) -> Result<ArmRun, ScenarioError> {
    let arm = arm()?;
    let path = closed_path(&waypoints())?;
    run_urdf_arm(&arm, &path, preferred_ranges(), &HOME, options)
}
