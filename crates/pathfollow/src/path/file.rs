//! The path schema: one `[path]` table, the whole of a path file and the `[path]` table
//! of a scenario file alike.
//!
//! ```toml
//! [path]
//! kind = "spline"          # "spline", "circle", "ellipse", "line", "polyline" or "gcode"
//! closed = true            # spline: periodic through the waypoints
//! degree = 5               # spline: odd; default the smallest odd ≥ P + 2
//! ends = "natural"         # open spline: "natural" or "clamped"
//! # start_tangent = [..]   # clamped ends: dσ/dλ at the ends
//! # end_tangent = [..]
//! frame = "auto"           # "auto", "frenet", "planar", "rotation_minimizing"
//! waypoints = [[0.45, 0.0, 0.35], [0.55, 0.06, 0.33], ...]
//! ```
//!
//! Circles take `center` (R^P; coordinates past the third hold the constant orientation
//! ψ of (3.10)), `radius`, `axis1`, `axis2` (Y_c1, Y_c2 in R^P); ellipses `center`, `u`,
//! `w` (σ = c + u cos λ + w sin λ); lines `start`, `end`. Polylines (straight legs between
//! the waypoints, Remark 4.2.4) take `waypoints`, `closed`, `corners` (`"blend"`, the
//! default: each corner replaced by a C⁴ polynomial blend that passes the corner point at
//! `corner_tolerance`, default 1 mm, or less where the legs are short; `"stop"`: C⁰
//! corners, which no tube coordinates go through — one path to follow is refused at
//! `path.corners`, and scenarios and the embedded followers take the file as its legs
//! ([`PathSpec::corner_stops_in`], [`crate::path::stops`]), at rest at each corner).
//! `kind = "gcode"` reads the straight moves of a G-code-like program
//! ([`super::gcode`]) from `program` (a file relative to the file holding the table) into
//! a polyline in R³ (metres) and takes `corners`, `corner_tolerance` and `closed` (default:
//! closed when the program ends where it starts). The dimension P (2 to 6) is the
//! length of the waypoints or of the centre / start (3 for G-code). A scenario file may instead give
//! `file = "…"` (a path file relative to it) or, for a robot with one output,
//! `kind = "axis"`. Unknown keys, keys that do not apply to the kind, and bad values are
//! [`Issue`]s at their key, placed at file, line and column by [`crate::source`].
//!
//! A built path is a [`PathByDimension`], the curve with its frame: the one run-time
//! choice of P. Code generic over P reaches it through [`PathByDimension::visit`] with a
//! [`PathVisitor`].

use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::analytic::{Ellipse, Line};
use super::any::AnyCurve;
use super::blend::{BlendedPolyline, DEFAULT_CORNER_TOLERANCE};
use super::curve::Vector;
use super::error::PathError;
use super::feed::ProgramFeeds;
use super::frame::FrameChoice;
use super::gcode;
use super::orientation_spec::{OrientationSpec, PathOrientation};
use super::polyline::Polyline;
use super::projection::ProjectionSettings;
use super::spline::{Spline, SplineEnds, SplineOptions};
use super::tube::FramedPath;
use crate::source::{Issue, Source, SpecError, issue};

mod corner_stops;

pub use corner_stops::{LoadedStops, load_corner_stops, parse_corner_stops_in};

/// The curve kinds of a `[path]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CurveKind {
    /// Odd-degree spline through waypoints (§4.1).
    Spline,
    /// Circle (3.9)-(3.10).
    Circle,
    /// Ellipse σ = c + u cos λ + w sin λ.
    Ellipse,
    /// Straight segment.
    Line,
    /// The output line itself (P = 1, Example 3): scenario files only, no other key.
    Axis,
    /// Straight legs between waypoints, corners blended or not (Remark 4.2.4).
    Polyline,
    /// The straight moves of a G-code-like program, as a polyline in R³ (m).
    Gcode,
}

impl CurveKind {
    /// The name as written in files.
    pub fn name(self) -> &'static str {
        match self {
            CurveKind::Spline => "spline",
            CurveKind::Circle => "circle",
            CurveKind::Ellipse => "ellipse",
            CurveKind::Line => "line",
            CurveKind::Axis => "axis",
            CurveKind::Polyline => "polyline",
            CurveKind::Gcode => "gcode",
        }
    }

    /// The keys that belong to the kind (besides `kind` and `frame`).
    fn keys(self) -> &'static [&'static str] {
        match self {
            CurveKind::Spline => &[
                "waypoints",
                "degree",
                "closed",
                "ends",
                "start_tangent",
                "end_tangent",
                "orientation",
            ],
            CurveKind::Circle => &["center", "radius", "axis1", "axis2"],
            CurveKind::Ellipse => &["center", "u", "w"],
            CurveKind::Line => &["start", "end"],
            CurveKind::Axis => &[],
            CurveKind::Polyline => &["waypoints", "closed", "corners", "corner_tolerance"],
            CurveKind::Gcode => &["program", "closed", "corners", "corner_tolerance"],
        }
    }
}

/// End conditions of an open spline, as named in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EndsName {
    /// Natural ends.
    Natural,
    /// Given end tangents.
    Clamped,
}

/// What a polyline does at its corners (Remark 4.2.4).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CornerMode {
    /// Replace each corner by a C⁴ polynomial blend within `corner_tolerance`.
    #[default]
    Blend,
    /// Keep the C⁰ corners and stop at each: a scenario (`path_following` on a
    /// fixed-base arm) and the embedded followers (`TorqueFollower`, `KinematicFollower`)
    /// follow the legs one by one, at rest at each corner; refused as one path (`path
    /// sample`), since the tube coordinates need C³.
    Stop,
}

/// `[path]`: the curve and its frame, or (scenario files) `file`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// Scenario files: a path file, relative to the scenario file; then no other key.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Curve kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<CurveKind>,
    /// Spline: closed (periodic). Polyline: add the leg back to the first waypoint.
    /// G-code: the same (default: closed when the program ends where it starts).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closed: Option<bool>,
    /// Spline: odd degree (default the smallest odd ≥ P + 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub degree: Option<usize>,
    /// Open spline: end conditions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ends: Option<EndsName>,
    /// Clamped spline: dσ/dλ at the start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_tangent: Option<Vec<f64>>,
    /// Clamped spline: dσ/dλ at the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_tangent: Option<Vec<f64>>,
    /// Frame on the curve (default auto).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<FrameChoice>,
    /// Circle / ellipse centre (output units; coordinates past the third are ψ of (3.10)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<Vec<f64>>,
    /// Circle radius (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Circle axis Y_c1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis1: Option<Vec<f64>>,
    /// Circle axis Y_c2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis2: Option<Vec<f64>>,
    /// Ellipse: σ = c + u cos λ + w sin λ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub u: Option<Vec<f64>>,
    /// Ellipse: see `u`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub w: Option<Vec<f64>>,
    /// Line start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<Vec<f64>>,
    /// Line end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<Vec<f64>>,
    /// Spline / polyline waypoints (each of dimension P).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints: Option<Vec<Vec<f64>>>,
    /// Polyline / G-code: "blend" (default) or "stop" at the corners (each leg followed
    /// to rest at its end).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corners: Option<CornerMode>,
    /// Polyline / G-code with blended corners: how far the path may pass from a corner
    /// point (m, > 0; default 0.001). Less where the legs are short (a blend takes at
    /// most half of each adjacent leg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner_tolerance: Option<f64>,
    /// G-code: the program file, relative to the file that holds this table.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub program: Option<String>,
    /// Spline in R³: the tool's orientation along it ([`super::orientation_spec`]); the
    /// path becomes a pose path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<OrientationSpec>,
}

/// A framed path whose curve is any kind of [`AnyCurve`]: what a file describes.
pub type AnyPath<const P: usize> = FramedPath<P, AnyCurve<P>>;

/// A framed path of any supported dimension P (2 to 6), as read from a file.
#[derive(Debug, Clone)]
pub enum PathByDimension {
    /// R^2.
    P2(AnyPath<2>),
    /// R^3.
    P3(AnyPath<3>),
    /// R^4.
    P4(AnyPath<4>),
    /// R^5.
    P5(AnyPath<5>),
    /// R^6.
    P6(AnyPath<6>),
}

/// Code generic over the dimension P, called by [`PathByDimension::visit`] with the
/// path at its static dimension.
pub trait PathVisitor {
    /// What the visit returns.
    type Output;
    /// The work, at dimension P.
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> Self::Output;
}

impl PathByDimension {
    /// The dimension P.
    pub fn dimension(&self) -> usize {
        self.visit(Dimension)
    }

    /// Whether the curve is closed.
    pub fn is_closed(&self) -> bool {
        self.visit(Closed)
    }

    /// Calls `visitor` with the path at its static dimension: the one dispatch over P.
    pub fn visit<V: PathVisitor>(&self, visitor: V) -> V::Output {
        match self {
            PathByDimension::P2(c) => visitor.visit(c),
            PathByDimension::P3(c) => visitor.visit(c),
            PathByDimension::P4(c) => visitor.visit(c),
            PathByDimension::P5(c) => visitor.visit(c),
            PathByDimension::P6(c) => visitor.visit(c),
        }
    }
}

struct Dimension;
struct Closed;

impl PathVisitor for Closed {
    type Output = bool;
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> bool {
        super::Curve::is_closed(path.curve())
    }
}

impl PathVisitor for Dimension {
    type Output = usize;
    fn visit<const P: usize>(self, _: &AnyPath<P>) -> usize {
        P
    }
}

/// A built path: the curve with its frame, and the frame the file asked for.
#[derive(Debug, Clone)]
pub struct LoadedPath {
    /// The framed path.
    pub path: PathByDimension,
    /// The frame choice asked for (the built frame's kind is the path's).
    pub frame: FrameChoice,
    /// The tool's orientation along the path (`[path.orientation]`), if given: then the
    /// path is in R³ and a pose path ([`super::pose::PoseTube`]).
    pub orientation: Option<PathOrientation>,
    /// A G-code program's feeds along its path (`kind = "gcode"` with `F` words), for
    /// a speed plan that follows them ([`super::feed`]).
    pub feeds: Option<ProgramFeeds>,
}

impl LoadedPath {
    /// The pose tube ([`super::pose::PoseTube`]) of a pose path: the position path with
    /// the orientation along it and its free axis; None without `[path.orientation]`.
    ///
    /// # Errors
    ///
    /// As [`super::pose::PoseTube::new`] (cannot happen for a path built from a file,
    /// whose orientation was built on its own segments).
    pub fn pose_tube(&self) -> Option<Result<super::pose::PoseTube<AnyCurve<3>>, PathError>> {
        let (PathByDimension::P3(path), Some(o)) = (&self.path, &self.orientation) else {
            return None;
        };
        Some(super::pose::PoseTube::new(
            path.clone(),
            o.path.clone(),
            o.free_axis,
        ))
    }
}

/// A path file as a document: its one table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PathFile {
    path: PathSpec,
}

/// Reads and builds the path in `file` (a G-code `program` is relative to its folder).
pub fn load(file: &Path) -> Result<LoadedPath, SpecError> {
    let name = file.display().to_string();
    let src = std::fs::read_to_string(file).map_err(|e| SpecError::unreadable(&name, &e))?;
    parse_in(&name, &src, file.parent())
}

/// Parses path-file text (`file` names it in errors); a G-code `program` is relative to
/// the current directory.
pub fn parse(file: &str, src: &str) -> Result<LoadedPath, SpecError> {
    parse_in(file, src, None)
}

/// Parses path-file text (`file` names it in errors) whose G-code `program` is relative
/// to `base` (the current directory when `None`).
pub fn parse_in(file: &str, src: &str, base: Option<&Path>) -> Result<LoadedPath, SpecError> {
    let source = Source::parse(file, src)?;
    let parsed: PathFile = source.deserialize()?;
    if parsed.path.file.is_some() {
        return Err(source.error(issue(
            "path.file",
            "a path file holds the path itself (`file` belongs in a scenario's [path] table)",
        )));
    }
    parsed.path.build_in(base).map_err(|i| source.error(i))
}

impl PathSpec {
    /// The keys of the table that are set (besides `file`, `kind` and `frame`).
    pub fn curve_keys(&self) -> Vec<&'static str> {
        let mut keys = Vec::new();
        macro_rules! check {
            ($($k:ident),*) => { $( if self.$k.is_some() { keys.push(stringify!($k)); } )* };
        }
        check!(
            closed,
            degree,
            ends,
            start_tangent,
            end_tangent,
            center,
            radius,
            axis1,
            axis2,
            u,
            w,
            start,
            end,
            waypoints,
            corners,
            corner_tolerance,
            program,
            orientation
        );
        keys
    }

    /// Builds the curve of an inline table (not `file`, not the axis); every problem is
    /// an [`Issue`] at its `path.` key. A G-code `program` is relative to the current
    /// directory (see [`PathSpec::build_in`]).
    pub fn build(&self) -> Result<LoadedPath, Issue> {
        self.build_in(None)
    }

    /// [`PathSpec::build`] with a G-code `program` relative to `base`, the folder of the
    /// file that holds the table (the current directory when `None`).
    pub fn build_in(&self, base: Option<&Path>) -> Result<LoadedPath, Issue> {
        let Prepared {
            kind,
            key,
            dimension,
            program,
        } = self.prepare(base)?;
        if self.stops_at_corners(kind) {
            // The legs' own errors (a repeated waypoint) first: they name the point.
            self.stops_of(
                &Prepared {
                    kind,
                    key,
                    dimension,
                    program,
                },
                base,
            )?;
            return Err(issue(
                "path.corners",
                "with corners = \"stop\" the path is only C^0 at its corners (Remark 4.2.4): no tube \
                 coordinates go through them, so it is not one path to follow. A scenario and the embedded \
                 followers (`TorqueFollower`, `KinematicFollower`) take such a path and follow it leg by \
                 leg, at rest at each corner; to follow it as one path, blend the corners (corners = \"blend\")",
            ));
        }
        let program = program.as_ref();
        let path = match dimension {
            2 => PathByDimension::P2(self.framed::<2>(kind, key, base, program)?),
            3 => PathByDimension::P3(self.framed::<3>(kind, key, base, program)?),
            4 => PathByDimension::P4(self.framed::<4>(kind, key, base, program)?),
            5 => PathByDimension::P5(self.framed::<5>(kind, key, base, program)?),
            6 => PathByDimension::P6(self.framed::<6>(kind, key, base, program)?),
            d => {
                let first = if key == "waypoints" { "waypoints[0]" } else { key };
                return Err(issue(
                    format!("path.{first}"),
                    PathError::UnsupportedDimension { dimension: d }.to_string(),
                ));
            }
        };
        let orientation = match (&self.orientation, &path) {
            (None, _) => None,
            // Only splines take the key (CurveKind::keys): one keyframe per waypoint.
            (Some(o), PathByDimension::P3(p)) => Some(o.build(p.curve())?),
            (Some(_), _) => {
                return Err(issue(
                    "path.orientation",
                    format!(
                        "the tool's orientation goes with a position path in R³; this one is in R^{}",
                        path.dimension()
                    ),
                ));
            }
        };
        let feeds = match (program, &path) {
            (Some(program), PathByDimension::P3(p)) => match p.curve() {
                AnyCurve::Blended(b) => Some(ProgramFeeds::new(&program.toolpath, b.polyline().legs().len()))
                    .filter(ProgramFeeds::any),
                _ => None,
            },
            _ => None,
        };
        Ok(LoadedPath {
            path,
            frame: self.frame.unwrap_or_default(),
            orientation,
            feeds,
        })
    }

    /// The checks every build makes first: the kind, its keys, the corner keys; the
    /// dimension, and a G-code program read once (its points make the curve, its feeds
    /// go along).
    fn prepare(&self, base: Option<&Path>) -> Result<Prepared, Issue> {
        let Some(kind) = self.kind else {
            return Err(issue("path.kind", "missing: give `kind`"));
        };
        if kind == CurveKind::Axis {
            return Err(issue(
                "path.kind",
                "the axis is the path of a robot with one output, in a scenario file",
            ));
        }
        let allowed = kind.keys();
        if let Some(key) = self.curve_keys().into_iter().find(|k| !allowed.contains(k)) {
            return Err(issue(
                format!("path.{key}"),
                format!(
                    "does not apply to kind = \"{}\" (its keys: {})",
                    kind.name(),
                    allowed.join(", ")
                ),
            ));
        }
        self.check_corners(kind)?;
        let (key, dimension) = match kind {
            CurveKind::Spline | CurveKind::Polyline => {
                let w = required("waypoints", kind.name(), &self.waypoints)?;
                let first = w.first().ok_or_else(|| {
                    issue(
                        "path.waypoints",
                        format!("a {} needs at least 2 waypoints, got none", kind.name()),
                    )
                })?;
                ("waypoints", first.len())
            }
            CurveKind::Gcode => ("program", 3),
            CurveKind::Circle | CurveKind::Ellipse => {
                ("center", required("center", kind.name(), &self.center)?.len())
            }
            _ => ("start", required("start", "line", &self.start)?.len()),
        };
        let program = match kind {
            CurveKind::Gcode => Some(self.read_program(base)?),
            _ => None,
        };
        Ok(Prepared {
            kind,
            key,
            dimension,
            program,
        })
    }

    /// Whether this is a polyline (or G-code path) with `corners = "stop"`.
    fn stops_at_corners(&self, kind: CurveKind) -> bool {
        matches!(kind, CurveKind::Polyline | CurveKind::Gcode) && self.corners == Some(CornerMode::Stop)
    }

    /// The curve with its frame; a frame that does not exist on the curve is an issue at
    /// `frame` (or the table, for the automatic choice), a degenerate curve at `key`.
    fn framed<const P: usize>(
        &self,
        kind: CurveKind,
        key: &str,
        base: Option<&Path>,
        program: Option<&Program>,
    ) -> Result<AnyPath<P>, Issue> {
        let curve = self.curve::<P>(kind, base, program)?;
        FramedPath::new(
            curve,
            self.frame.unwrap_or_default(),
            ProjectionSettings::default(),
        )
        .map_err(|e| {
            let at = match (&e, self.frame) {
                (PathError::FrameUndefined { .. }, Some(_)) => "path.frame".to_string(),
                (PathError::FrameUndefined { .. }, None) => "path".to_string(),
                (PathError::NotSmooth { .. }, _) => "path.corners".to_string(),
                _ => format!("path.{key}"),
            };
            issue(at, e.to_string())
        })
    }

    fn curve<const P: usize>(
        &self,
        kind: CurveKind,
        base: Option<&Path>,
        program: Option<&Program>,
    ) -> Result<AnyCurve<P>, Issue> {
        let at = |key: &str, e: PathError| issue(format!("path.{key}"), e.to_string());
        match kind {
            CurveKind::Polyline => {
                let w = required("waypoints", "polyline", &self.waypoints)?;
                let polyline = Polyline::<P>::from_rows(w, self.closed.unwrap_or(false)).map_err(|e| {
                    let key = match &e {
                        PathError::NonFiniteWaypoint { index, .. }
                        | PathError::DimensionMismatch { index, .. }
                        | PathError::RepeatedWaypoint { second: index, .. } => {
                            format!("path.waypoints[{index}]")
                        }
                        _ => "path.waypoints".into(),
                    };
                    issue(key, e.to_string())
                })?;
                self.corners_of(polyline, |e| match &e {
                    PathError::CornerReversal { waypoint, .. } => {
                        issue(format!("path.waypoints[{waypoint}]"), e.to_string())
                    }
                    _ => issue("path.waypoints", e.to_string()),
                })
            }
            CurveKind::Gcode => match program {
                Some(program) => self.gcode::<P>(program),
                None => self.gcode::<P>(&self.read_program(base)?),
            },
            CurveKind::Spline => self.spline::<P>().map(AnyCurve::Spline),
            CurveKind::Circle => {
                let c = vector::<P>("center", required("center", "circle", &self.center)?)?;
                let r = *required("radius", "circle", &self.radius)?;
                let a1 = vector::<P>("axis1", required("axis1", "circle", &self.axis1)?)?;
                let a2 = vector::<P>("axis2", required("axis2", "circle", &self.axis2)?)?;
                Ellipse::circle(c, r, a1, a2)
                    .map(AnyCurve::Ellipse)
                    .map_err(|e| at("radius", e))
            }
            CurveKind::Ellipse => {
                let c = vector::<P>("center", required("center", "ellipse", &self.center)?)?;
                let u = vector::<P>("u", required("u", "ellipse", &self.u)?)?;
                let w = vector::<P>("w", required("w", "ellipse", &self.w)?)?;
                Ellipse::new(c, u, w)
                    .map(AnyCurve::Ellipse)
                    .map_err(|e| at("u", e))
            }
            CurveKind::Line | CurveKind::Axis => {
                let s = vector::<P>("start", required("start", "line", &self.start)?)?;
                let e = vector::<P>("end", required("end", "line", &self.end)?)?;
                Line::new(s, e).map(AnyCurve::Line).map_err(|err| at("end", err))
            }
        }
    }

    fn spline<const P: usize>(&self) -> Result<Spline<P>, Issue> {
        let w = required("waypoints", "spline", &self.waypoints)?;
        let rows: Vec<&[f64]> = w.iter().map(Vec::as_slice).collect();
        let closed = self.closed.unwrap_or(false);
        let mut options = if closed {
            SplineOptions::<P>::closed()
        } else {
            SplineOptions::<P>::open()
        };
        if let Some(d) = self.degree {
            options = options.with_degree(d);
        }
        if self.ends == Some(EndsName::Clamped) {
            if closed {
                return Err(issue(
                    "path.ends",
                    "a closed spline is periodic: it has no ends to clamp",
                ));
            }
            let s = required("start_tangent", "clamped spline", &self.start_tangent)?;
            let e = required("end_tangent", "clamped spline", &self.end_tangent)?;
            options.ends = SplineEnds::Clamped {
                start: vector::<P>("start_tangent", s)?,
                end: vector::<P>("end_tangent", e)?,
            };
        } else if let Some(key) = [
            ("start_tangent", &self.start_tangent),
            ("end_tangent", &self.end_tangent),
        ]
        .iter()
        .find_map(|(k, t)| t.is_some().then_some(*k))
        {
            return Err(issue(
                format!("path.{key}"),
                "only clamped ends (ends = \"clamped\") take tangents",
            ));
        }
        Spline::from_rows(&rows, options).map_err(|e| {
            // Name the waypoint the error is about, else the option or the list.
            let key = match &e {
                PathError::NonFiniteWaypoint { index, .. }
                | PathError::DimensionMismatch { index, .. }
                | PathError::RepeatedWaypoint { second: index, .. } => format!("path.waypoints[{index}]"),
                PathError::EvenDegree { .. } | PathError::DegreeTooHigh { .. } => "path.degree".into(),
                _ => "path.waypoints".into(),
            };
            issue(key, e.to_string())
        })
    }
}

impl PathSpec {
    /// `corners` and `corner_tolerance`: the tolerance only with blended corners, and
    /// positive.
    fn check_corners(&self, kind: CurveKind) -> Result<(), Issue> {
        if !matches!(kind, CurveKind::Polyline | CurveKind::Gcode) {
            return Ok(());
        }
        if let Some(t) = self.corner_tolerance {
            if self.corners == Some(CornerMode::Stop) {
                return Err(issue(
                    "path.corner_tolerance",
                    "applies to blended corners only (corners = \"blend\"), not with corners = \"stop\"",
                ));
            }
            if !(t.is_finite() && t > 0.0) {
                return Err(issue(
                    "path.corner_tolerance",
                    format!("must be a positive length in metres, got {t}"),
                ));
            }
        }
        Ok(())
    }

    /// The polyline as the curve: blended (the default) or with its corners.
    fn corners_of<const P: usize>(
        &self,
        polyline: Polyline<P>,
        blend_error: impl Fn(PathError) -> Issue,
    ) -> Result<AnyCurve<P>, Issue> {
        match self.corners.unwrap_or_default() {
            CornerMode::Stop => Ok(AnyCurve::Polyline(polyline)),
            CornerMode::Blend => {
                let tolerance = self.corner_tolerance.unwrap_or(DEFAULT_CORNER_TOLERANCE);
                BlendedPolyline::new(polyline, tolerance)
                    .map(AnyCurve::Blended)
                    .map_err(blend_error)
            }
        }
    }

    /// `program`, read and parsed, relative to `base`.
    fn read_program(&self, base: Option<&Path>) -> Result<Program, Issue> {
        let name = required("program", "G-code path", &self.program)?;
        let file: PathBuf = base.map_or_else(|| PathBuf::from(name), |b| b.join(name));
        let shown = file.display().to_string();
        let text = std::fs::read_to_string(&file).map_err(|e| {
            let problem = match e.kind() {
                std::io::ErrorKind::NotFound => "not found".to_string(),
                _ => format!("cannot be read: {e}"),
            };
            issue(
                "path.program",
                format!("program {shown} {problem} (relative to the file that holds the [path] table)"),
            )
        })?;
        let toolpath = gcode::parse(&text).map_err(|e| issue("path.program", format!("{shown}: {e}")))?;
        Ok(Program { toolpath, shown })
    }

    /// `kind = "gcode"`: the program's moves made a polyline in R³ and blended.
    fn gcode<const P: usize>(&self, program: &Program) -> Result<AnyCurve<P>, Issue> {
        if P != 3 {
            return Err(issue("path.program", "a G-code path is in R^3"));
        }
        let (toolpath, shown) = (&program.toolpath, &program.shown);
        let line_of = |waypoint: usize| toolpath.lines.get(waypoint).copied().unwrap_or(0);
        let closed = self.closed.unwrap_or_else(|| toolpath.returns_to_start());
        let points: Vec<Vector<P>> = toolpath
            .points
            .iter()
            .map(|p| Vector::<P>::from_column_slice(p.as_slice()))
            .collect();
        let located = |waypoint: usize, e: &PathError| {
            issue(
                "path.program",
                format!(
                    "{shown}, line {} (point {waypoint} of the path): {e}",
                    line_of(waypoint)
                ),
            )
        };
        let polyline = Polyline::<P>::new(&points, closed).map_err(|e| match &e {
            PathError::RepeatedWaypoint { second, .. } => located(*second, &e),
            PathError::NonFiniteWaypoint { index, .. } => located(*index, &e),
            _ => issue("path.program", format!("{shown}: {e}")),
        })?;
        self.corners_of(polyline, |e| match &e {
            PathError::CornerReversal { waypoint, .. } => located(*waypoint, &e),
            _ => issue("path.program", format!("{shown}: {e}")),
        })
    }
}

/// What [`PathSpec::prepare`] found: the kind, the key that fixes the dimension, the
/// dimension, the program.
struct Prepared {
    kind: CurveKind,
    key: &'static str,
    dimension: usize,
    program: Option<Program>,
}

/// A G-code program read from its file: its toolpath and the file's name as shown.
struct Program {
    toolpath: gcode::Toolpath,
    shown: String,
}

fn required<'s, T>(key: &str, kind: &str, v: &'s Option<T>) -> Result<&'s T, Issue> {
    v.as_ref()
        .ok_or_else(|| issue(format!("path.{key}"), format!("missing: a {kind} needs `{key}`")))
}

fn vector<const P: usize>(key: &str, v: &[f64]) -> Result<Vector<P>, Issue> {
    if v.len() != P {
        return Err(issue(
            format!("path.{key}"),
            format!("has {} coordinates but the path is in R^{P}", v.len()),
        ));
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(issue(
            format!("path.{key}"),
            format!("coordinate {i} is not a finite number ({x})"),
        ));
    }
    Ok(Vector::<P>::from_column_slice(v))
}
