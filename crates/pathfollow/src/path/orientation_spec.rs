//! `[path.orientation]`: the tool's orientation along a spline path (issue 17), one
//! keyframe per waypoint, and the tool axis whose rotation is left free.
//!
//! ```toml
//! [path.orientation]
//! keyframes = [[1.0, 0.0, 0.0, 0.0], ...]   # unit quaternions (w, x, y, z), or
//! # matrices = [[[1, 0, 0], [0, 1, 0], [0, 0, 1]], ...]   # rotation matrices, by rows
//! free_axes = ["z"]                          # optional: the rotation about the tool's z is free
//! ```
//!
//! The keyframes are interpolated C² on SO(3) ([`super::orientation`]); the path becomes a
//! pose path ([`super::pose::PoseTube`]): a URDF arm follows it with its tool frame's
//! pose as output.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::curve::Curve;
use super::error::PathError;
use super::orientation::OrientationPath;
use crate::source::{Issue, issue};

/// A tool axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ToolAxis {
    /// The tool frame's x-axis.
    X,
    /// The tool frame's y-axis.
    Y,
    /// The tool frame's z-axis (a nozzle's or spindle's own axis, by convention).
    Z,
}

impl ToolAxis {
    /// 0, 1, 2.
    pub fn index(self) -> usize {
        match self {
            ToolAxis::X => 0,
            ToolAxis::Y => 1,
            ToolAxis::Z => 2,
        }
    }
}

/// `[path.orientation]` as written.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OrientationSpec {
    /// One unit quaternion (w, x, y, z) per waypoint (normalized when read; either sign).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub keyframes: Option<Vec<[f64; 4]>>,
    /// One rotation matrix per waypoint, by rows (its columns are the tool's axes in the
    /// world frame); orthonormal to 1e-9 with det +1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrices: Option<Vec<[[f64; 3]; 3]>>,
    /// The tool axes whose rotation is free: none (the whole orientation is held, the
    /// default) or one (e.g. `["z"]`, a nozzle that may spin about its own axis).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub free_axes: Vec<ToolAxis>,
}

/// A built orientation along a path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathOrientation {
    /// The keyframes interpolated along the path's segments.
    pub path: OrientationPath,
    /// The free tool axis (0, 1, 2), if any.
    pub free_axis: Option<usize>,
}

impl OrientationSpec {
    /// The orientation along `curve`'s segments; every problem an [`Issue`] at its
    /// `path.orientation.` key (the keyframe's index where one is at fault).
    pub fn build<C: Curve<3> + ?Sized>(&self, curve: &C) -> Result<PathOrientation, Issue> {
        let at = |key: &str, e: PathError| {
            let index = match &e {
                PathError::NonFiniteKeyframe { index, .. }
                | PathError::KeyframeNotOrthonormal { index, .. }
                | PathError::KeyframeReflection { index, .. }
                | PathError::ZeroQuaternion { index } => Some(*index),
                PathError::KeyframeHalfTurn { second, .. } => Some(*second),
                _ => None,
            };
            let key = match index {
                Some(i) => format!("path.orientation.{key}[{i}]"),
                None => format!("path.orientation.{key}"),
            };
            issue(key, e.to_string())
        };
        let axes = &self.free_axes;
        if let Some(i) = (1..axes.len()).find(|&i| axes[..i].contains(&axes[i])) {
            return Err(issue(
                format!("path.orientation.free_axes[{i}]"),
                "names an axis a second time",
            ));
        }
        let free_axis = match axes.as_slice() {
            [] => None,
            [axis] => Some(axis.index()),
            [_, _] => {
                return Err(issue(
                    "path.orientation.free_axes",
                    "two free rotations leave one held whose angle is not defined apart from them: free one \
                     axis or none",
                ));
            }
            _ => {
                return Err(issue(
                    "path.orientation.free_axes",
                    "frees every rotation, so nothing of the orientation is held: leave out \
                     [path.orientation] to follow the position alone",
                ));
            }
        };
        let path = match (&self.keyframes, &self.matrices) {
            (Some(_), Some(_)) => {
                return Err(issue(
                    "path.orientation.matrices",
                    "give the keyframes once: as quaternions (`keyframes`) or as matrices (`matrices`)",
                ));
            }
            (None, None) => {
                return Err(issue(
                    "path.orientation",
                    "missing: give `keyframes` (quaternions w, x, y, z) or `matrices`, one per waypoint",
                ));
            }
            (Some(q), None) => {
                let q: Vec<_> = q
                    .iter()
                    .map(|[w, x, y, z]| nalgebra::Quaternion::new(*w, *x, *y, *z))
                    .collect();
                OrientationPath::along(curve, &q).map_err(|e| at("keyframes", e))?
            }
            (None, Some(m)) => {
                let m: Vec<_> = m
                    .iter()
                    .map(|r| nalgebra::Matrix3::from_fn(|i, j| r[i][j]))
                    .collect();
                OrientationPath::along(curve, &m).map_err(|e| at("matrices", e))?
            }
        };
        Ok(PathOrientation { path, free_axis })
    }
}
