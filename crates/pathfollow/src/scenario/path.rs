//! `[path]` → [`SimPath`]: the path file or the inline curve, framed, its dimension
//! against the robot's P, and the transverse coordinates `[controller] tube` asks for.

use std::path::{Path, PathBuf};

use super::controller::TubeKind;
use super::robot::Robot;
use super::robot::RobotSpec;
use crate::path::file::{CurveKind, PathSpec};
use crate::path::file::{LoadedPath, LoadedStops};
use crate::source::{Issue, issue};

/// The path of `[path]` for `robot` (`spec`: its `[robot]` table, named in errors) with
/// the transverse coordinates `tube`.
/// The path of a simulation and its transverse coordinates.
#[derive(Debug, Clone)]
pub enum SimPath {
    /// The path's moving frame (Chapter 4).
    Frame(LoadedPath),
    /// Chapter 3's level set (3.11)–(3.12) of a circle; `path` is the circle as a curve,
    /// for the measures.
    LevelSet {
        /// The circle as a curve.
        path: LoadedPath,
        /// The level set's parameters (3.10): o_c, r, Y_c1, Y_c2, ψ.
        circle: LevelSetCircleSpec,
    },
    /// The output line itself (P = 1, Example 3).
    Axis,
    /// A polyline with a stop at each corner (Remark 4.2.4, `corners = "stop"`): its legs,
    /// followed one after another ([`crate::path::stops`]).
    Stops(LoadedStops),
}

impl SimPath {
    /// The path as a curve (none for the axis).
    pub fn loaded(&self) -> Option<&LoadedPath> {
        match self {
            SimPath::Frame(p) | SimPath::LevelSet { path: p, .. } => Some(p),
            SimPath::Axis | SimPath::Stops(_) => None,
        }
    }

    /// Which transverse coordinates.
    pub fn tube(&self) -> TubeKind {
        match self {
            SimPath::LevelSet { .. } => TubeKind::LevelSet,
            _ => TubeKind::Frame,
        }
    }
}

/// The circle (3.10) of a level-set tube, as the file gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelSetCircleSpec {
    /// o_c (m).
    pub center: [f64; 3],
    /// r (m).
    pub radius: f64,
    /// Y_c1.
    pub axis1: [f64; 3],
    /// Y_c2.
    pub axis2: [f64; 3],
    /// The constant coordinates past the third (ψ), P − 3 of them.
    pub psi: Vec<f64>,
}

pub(super) fn build(
    table: Option<&PathSpec>,
    spec: Option<&RobotSpec>,
    base: Option<&Path>,
    robot: &Robot,
    tube: TubeKind,
) -> Result<SimPath, Issue> {
    let Some(table) = table else {
        return Err(issue("path", "missing: a simulation needs a [path] table"));
    };
    let p = robot.output_dim();
    let model = spec.map_or("", RobotSpec::model_name);
    let loaded = if let Some(f) = &table.file {
        if let Some(k) = table.curve_keys().first().copied().or(table.kind.map(|_| "kind")) {
            return Err(issue(
                format!("path.{k}"),
                "with `file`, the path table takes no other key (put them in the path file)",
            ));
        }
        let resolved: PathBuf = base.map_or_else(|| PathBuf::from(f), |b| b.join(f));
        if !resolved.is_file() {
            let problem = if resolved.exists() {
                "is not a file"
            } else {
                "not found"
            };
            return Err(issue(
                "path.file",
                format!(
                    "path file {} {problem} (relative to the scenario file)",
                    resolved.display()
                ),
            ));
        }
        let at_file = |e: crate::source::SpecError| issue("path.file", e.to_string());
        if let Some(stops) = crate::path::file::load_corner_stops(&resolved).map_err(at_file)? {
            return stops_path(stops, p, model, tube, "path.file");
        }
        crate::path::file::load(&resolved).map_err(at_file)?
    } else {
        let Some(kind) = table.kind else {
            return Err(issue("path.kind", "missing: give `kind` (or `file`)"));
        };
        if kind == CurveKind::Axis {
            if let Some(k) = table.curve_keys().first() {
                return Err(issue(format!("path.{k}"), "the axis takes no other key"));
            }
            if p != 1 {
                return Err(issue(
                    "path.kind",
                    format!(
                        "the axis is the path of a robot with one output (two_blocks); `{model}` has P = {p}"
                    ),
                ));
            }
            return Ok(SimPath::Axis);
        }
        if p == 1 {
            return Err(issue(
                "path.kind",
                "a robot with one output (two_blocks) follows the axis: use kind = \"axis\"",
            ));
        }
        if let Some(stops) = table.corner_stops_in(base)? {
            let key = if kind == CurveKind::Gcode {
                "path.program"
            } else {
                "path.waypoints"
            };
            return stops_path(stops, p, model, tube, key);
        }
        table.build_in(base)?
    };
    let d = loaded.path.dimension();
    if d != p {
        let key = match &table.kind {
            None => "path.file",
            Some(CurveKind::Spline | CurveKind::Polyline) => "path.waypoints",
            Some(CurveKind::Gcode) => "path.program",
            Some(CurveKind::Line) => "path.start",
            Some(_) => "path.center",
        };
        let output = match spec {
            Some(RobotSpec::Cpm { output, .. }) => format!(" (output {output:?})"),
            _ => String::new(),
        };
        return Err(issue(
            key,
            format!("the path is in R^{d} but the robot `{model}` has P = {p} outputs{output}"),
        ));
    }
    match tube {
        TubeKind::Frame => Ok(SimPath::Frame(loaded)),
        TubeKind::LevelSet => match inline_circle(table) {
            Some(circle) if p >= 3 => Ok(SimPath::LevelSet { path: loaded, circle }),
            _ => Err(issue(
                "controller.tube",
                "the level set (3.11)-(3.12) needs an inline circle path (kind = \"circle\") and P ≥ 3",
            )),
        },
    }
}

/// The circle (3.10) of an inline `kind = "circle"` table in R^P, P ≥ 3 (checked by the
/// path's build).
pub(super) fn inline_circle(table: &PathSpec) -> Option<LevelSetCircleSpec> {
    let (Some(CurveKind::Circle), Some(c), Some(r), Some(a), Some(b)) = (
        table.kind,
        &table.center,
        table.radius,
        &table.axis1,
        &table.axis2,
    ) else {
        return None;
    };
    if c.len() < 3 || a.len() < 3 || b.len() < 3 {
        return None;
    }
    let v3 = |v: &[f64]| [v[0], v[1], v[2]];
    Some(LevelSetCircleSpec {
        center: v3(c),
        radius: r,
        axis1: v3(a),
        axis2: v3(b),
        psi: c[3..].to_vec(),
    })
}

/// A pose path (`[path.orientation]`) is followed by a URDF arm's tool frame: the arm's
/// model gets the pose output (y = (p, log R), [`UrdfArm::pose_model`]). Returns the
/// robot and how many components of the path's tube are free (the free tool axis).
///
/// [`UrdfArm::pose_model`]: crate::system::urdf::UrdfArm::pose_model
pub(super) fn with_pose_output(robot: Robot, path: &SimPath) -> Result<(Robot, usize), Issue> {
    let orientation = match path {
        SimPath::Frame(loaded) => loaded.orientation.as_ref(),
        SimPath::LevelSet { path, .. } if path.orientation.is_some() => {
            return Err(issue(
                "path.orientation",
                "the level set (3.11)-(3.12) carries no orientation: follow a pose path on its frame",
            ));
        }
        _ => None,
    };
    let Some(orientation) = orientation else {
        return Ok((robot, 0));
    };
    let free = usize::from(orientation.free_axis.is_some());
    match robot {
        Robot::Urdf(mut arm) => {
            arm.model = arm
                .pose_model()
                .map_err(|e| issue("path.orientation", e.to_string()))?;
            Ok((Robot::Urdf(arm), free))
        }
        _ => Err(issue(
            "path.orientation",
            "a pose path is followed by a URDF arm's tool frame (robot model = \"urdf\"); this robot has no orientation output",
        )),
    }
}

/// A path with corner stops for a robot with P = `p` outputs (`model` names it), its
/// dimension checked at `key`; only on the path's moving frame.
fn stops_path(
    stops: LoadedStops,
    p: usize,
    model: &str,
    tube: TubeKind,
    key: &str,
) -> Result<SimPath, Issue> {
    let d = stops.legs.first().map_or(0, |l| l.dimension());
    if d != p {
        return Err(issue(
            key,
            format!("the path is in R^{d} but the robot `{model}` has P = {p} outputs"),
        ));
    }
    if tube != TubeKind::Frame {
        return Err(issue(
            "controller.tube",
            "a path with corner stops is followed on its legs' frames (tube = \"frame\")",
        ));
    }
    Ok(SimPath::Stops(stops))
}
