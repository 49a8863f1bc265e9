//! Path files: TOML with one `[path]` table.
//!
//! ```toml
//! [path]
//! kind = "spline"          # "spline", "circle", "ellipse" or "line"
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
//! `w` (σ = c + u cos λ + w sin λ); lines `start`, `end`. The dimension P (2 to 6) is the
//! length of the waypoints or of the centre / start. Unknown keys, keys that do not apply
//! to the kind, and bad values are errors that give the file, line and column.

use std::ops::Range;

use serde::Deserialize;
use toml::Spanned;

use super::analytic::{Ellipse, Line};
use super::any::AnyCurve;
use super::curve::Vector;
use super::error::PathError;
use super::spline::{Spline, SplineEnds, SplineOptions};

/// The curve kinds of a path file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum KindName {
    /// Odd-degree spline through waypoints.
    Spline,
    /// Circle (3.9)–(3.10).
    Circle,
    /// Ellipse σ = c + u cos λ + w sin λ.
    Ellipse,
    /// Straight segment.
    Line,
}

/// End conditions of an open spline, as named in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EndsName {
    /// Natural ends.
    Natural,
    /// Given end tangents.
    Clamped,
}

/// Which frame to put on the curve, as named in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrameName {
    /// Let the frame module choose and explain.
    #[default]
    Auto,
    /// Frenet–Serret with orientation completion (E3).
    Frenet,
    /// Planar frame (Remark 4.1.2).
    Planar,
    /// Rotation-minimizing frame.
    RotationMinimizing,
}

/// The `[path]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// Curve kind.
    pub kind: Spanned<KindName>,
    /// Spline waypoints.
    pub waypoints: Option<Spanned<Vec<Spanned<Vec<f64>>>>>,
    /// Spline degree.
    pub degree: Option<Spanned<usize>>,
    /// Spline closed?
    pub closed: Option<Spanned<bool>>,
    /// Open spline end conditions.
    pub ends: Option<Spanned<EndsName>>,
    /// Clamped start tangent.
    pub start_tangent: Option<Spanned<Vec<f64>>>,
    /// Clamped end tangent.
    pub end_tangent: Option<Spanned<Vec<f64>>>,
    /// Circle / ellipse centre.
    pub center: Option<Spanned<Vec<f64>>>,
    /// Circle radius.
    pub radius: Option<Spanned<f64>>,
    /// Circle axis Y_c1.
    pub axis1: Option<Spanned<Vec<f64>>>,
    /// Circle axis Y_c2.
    pub axis2: Option<Spanned<Vec<f64>>>,
    /// Ellipse semi-axis vector u.
    pub u: Option<Spanned<Vec<f64>>>,
    /// Ellipse semi-axis vector w.
    pub w: Option<Spanned<Vec<f64>>>,
    /// Line start.
    pub start: Option<Spanned<Vec<f64>>>,
    /// Line end.
    pub end: Option<Spanned<Vec<f64>>>,
    /// Frame choice.
    pub frame: Option<Spanned<FrameName>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PathFile {
    path: PathSpec,
}

/// A curve of any supported dimension, as read from a file.
#[derive(Debug, Clone, PartialEq)]
pub enum CurveByDimension {
    /// R^2.
    P2(AnyCurve<2>),
    /// R^3.
    P3(AnyCurve<3>),
    /// R^4.
    P4(AnyCurve<4>),
    /// R^5.
    P5(AnyCurve<5>),
    /// R^6.
    P6(AnyCurve<6>),
}

impl CurveByDimension {
    /// The dimension P.
    pub fn dimension(&self) -> usize {
        match self {
            CurveByDimension::P2(_) => 2,
            CurveByDimension::P3(_) => 3,
            CurveByDimension::P4(_) => 4,
            CurveByDimension::P5(_) => 5,
            CurveByDimension::P6(_) => 6,
        }
    }
}

/// A path file's content: the curve and the frame asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedPath {
    /// The curve.
    pub curve: CurveByDimension,
    /// The frame choice.
    pub frame: FrameName,
}

/// Where in the text a problem is: "line:column".
fn position(src: &str, span: Option<Range<usize>>) -> String {
    match span {
        Some(r) => {
            let before = &src[..r.start.min(src.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!("{line}:{column}")
        }
        None => "?".into(),
    }
}

struct Context<'a> {
    file: &'a str,
    src: &'a str,
}

impl Context<'_> {
    fn error(&self, span: Option<Range<usize>>, key: &str, message: impl std::fmt::Display) -> PathError {
        PathError::File {
            file: self.file.to_string(),
            message: format!("{}: `path.{key}`: {message}", position(self.src, span)),
        }
    }

    fn vector<const P: usize>(&self, key: &str, v: &Spanned<Vec<f64>>) -> Result<Vector<P>, PathError> {
        let inner = v.get_ref();
        if inner.len() != P {
            return Err(self.error(
                Some(v.span()),
                key,
                format!("has {} coordinates but the path is in R^{P}", inner.len()),
            ));
        }
        if let Some((i, x)) = inner.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(self.error(
                Some(v.span()),
                key,
                format!("coordinate {i} is not a finite number ({x})"),
            ));
        }
        Ok(Vector::<P>::from_column_slice(inner))
    }

    fn required<'s, T>(
        &self,
        spec_span: Range<usize>,
        key: &str,
        kind: &str,
        v: &'s Option<Spanned<T>>,
    ) -> Result<&'s Spanned<T>, PathError> {
        v.as_ref()
            .ok_or_else(|| self.error(Some(spec_span), key, format!("missing: a {kind} needs `{key}`")))
    }
}

/// Reads and builds the path in `file`.
pub fn load(file: &std::path::Path) -> Result<LoadedPath, PathError> {
    let name = file.display().to_string();
    let src = std::fs::read_to_string(file).map_err(|e| PathError::File {
        file: name.clone(),
        message: format!("cannot read: {e}"),
    })?;
    parse(&name, &src)
}

/// Parses path-file text (`file` names it in errors).
pub fn parse(file: &str, src: &str) -> Result<LoadedPath, PathError> {
    let parsed: PathFile = toml::from_str(src).map_err(|e| PathError::File {
        file: file.to_string(),
        message: format!("{}: {}", position(src, e.span()), e.message().trim()),
    })?;
    let cx = Context { file, src };
    build(&cx, &parsed.path)
}

/// Keys that belong to each kind; any other key present is an error.
fn allowed_keys(kind: KindName) -> &'static [&'static str] {
    match kind {
        KindName::Spline => &[
            "waypoints",
            "degree",
            "closed",
            "ends",
            "start_tangent",
            "end_tangent",
        ],
        KindName::Circle => &["center", "radius", "axis1", "axis2"],
        KindName::Ellipse => &["center", "u", "w"],
        KindName::Line => &["start", "end"],
    }
}

fn present_keys(spec: &PathSpec) -> Vec<(&'static str, Range<usize>)> {
    let mut keys = Vec::new();
    macro_rules! check {
        ($($k:ident),*) => { $( if let Some(v) = &spec.$k { keys.push((stringify!($k), v.span())); } )* };
    }
    check!(
        waypoints,
        degree,
        closed,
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
        end
    );
    keys
}

fn build(cx: &Context, spec: &PathSpec) -> Result<LoadedPath, PathError> {
    let kind = *spec.kind.get_ref();
    let allowed = allowed_keys(kind);
    for (key, span) in present_keys(spec) {
        if !allowed.contains(&key) {
            return Err(cx.error(
                Some(span),
                key,
                format!(
                    "does not apply to kind {kind:?} (its keys: {})",
                    allowed.join(", ")
                ),
            ));
        }
    }
    let kind_span = spec.kind.span();
    let dimension_source = match kind {
        KindName::Spline => {
            let w = cx.required(kind_span.clone(), "waypoints", "spline", &spec.waypoints)?;
            w.get_ref().first().map(|r| r.get_ref().len()).ok_or_else(|| {
                cx.error(
                    Some(w.span()),
                    "waypoints",
                    "a spline needs at least 2 waypoints, got none",
                )
            })?
        }
        KindName::Circle | KindName::Ellipse => cx
            .required(kind_span.clone(), "center", "circle or ellipse", &spec.center)?
            .get_ref()
            .len(),
        KindName::Line => cx
            .required(kind_span.clone(), "start", "line", &spec.start)?
            .get_ref()
            .len(),
    };
    let curve = match dimension_source {
        2 => CurveByDimension::P2(build_curve::<2>(cx, spec)?),
        3 => CurveByDimension::P3(build_curve::<3>(cx, spec)?),
        4 => CurveByDimension::P4(build_curve::<4>(cx, spec)?),
        5 => CurveByDimension::P5(build_curve::<5>(cx, spec)?),
        6 => CurveByDimension::P6(build_curve::<6>(cx, spec)?),
        d => {
            return Err(cx.error(
                Some(kind_span),
                "kind",
                PathError::UnsupportedDimension { dimension: d },
            ));
        }
    };
    Ok(LoadedPath {
        curve,
        frame: spec.frame.as_ref().map_or(FrameName::Auto, |f| *f.get_ref()),
    })
}

fn build_curve<const P: usize>(cx: &Context, spec: &PathSpec) -> Result<AnyCurve<P>, PathError> {
    let kind_span = spec.kind.span();
    match *spec.kind.get_ref() {
        KindName::Spline => {
            let w = cx.required(kind_span.clone(), "waypoints", "spline", &spec.waypoints)?;
            let rows: Vec<&[f64]> = w.get_ref().iter().map(|r| r.get_ref().as_slice()).collect();
            let closed = spec.closed.as_ref().is_some_and(|c| *c.get_ref());
            let mut options = if closed {
                SplineOptions::<P>::closed()
            } else {
                SplineOptions::<P>::open()
            };
            if let Some(d) = &spec.degree {
                options = options.with_degree(*d.get_ref());
            }
            match spec.ends.as_ref().map(|e| (*e.get_ref(), e.span())) {
                Some((EndsName::Clamped, span)) => {
                    if closed {
                        return Err(cx.error(
                            Some(span),
                            "ends",
                            "a closed spline is periodic: it has no ends to clamp",
                        ));
                    }
                    let s = cx.required(
                        span.clone(),
                        "start_tangent",
                        "clamped spline",
                        &spec.start_tangent,
                    )?;
                    let e = cx.required(span, "end_tangent", "clamped spline", &spec.end_tangent)?;
                    options.ends = SplineEnds::Clamped {
                        start: cx.vector::<P>("start_tangent", s)?,
                        end: cx.vector::<P>("end_tangent", e)?,
                    };
                }
                _ => {
                    for (key, t) in [
                        ("start_tangent", &spec.start_tangent),
                        ("end_tangent", &spec.end_tangent),
                    ] {
                        if let Some(t) = t {
                            return Err(cx.error(
                                Some(t.span()),
                                key,
                                "only clamped ends (ends = \"clamped\") take tangents",
                            ));
                        }
                    }
                }
            }
            Spline::from_rows(&rows, options)
                .map(AnyCurve::Spline)
                .map_err(|e| {
                    // Point at the waypoint the error names, else at the option or the list.
                    let span = match &e {
                        PathError::NonFiniteWaypoint { index, .. }
                        | PathError::DimensionMismatch { index, .. }
                        | PathError::RepeatedWaypoint { second: index, .. } => {
                            w.get_ref().get(*index).map(|r| r.span())
                        }
                        PathError::EvenDegree { .. } | PathError::DegreeTooHigh { .. } => {
                            spec.degree.as_ref().map(|d| d.span())
                        }
                        _ => None,
                    }
                    .or(Some(w.span()));
                    let key = match &e {
                        PathError::EvenDegree { .. } | PathError::DegreeTooHigh { .. } => "degree",
                        _ => "waypoints",
                    };
                    cx.error(span, key, e)
                })
        }
        KindName::Circle => {
            let c = cx.required(kind_span.clone(), "center", "circle", &spec.center)?;
            let r = cx.required(kind_span.clone(), "radius", "circle", &spec.radius)?;
            let a1 = cx.required(kind_span.clone(), "axis1", "circle", &spec.axis1)?;
            let a2 = cx.required(kind_span.clone(), "axis2", "circle", &spec.axis2)?;
            Ellipse::circle(
                cx.vector::<P>("center", c)?,
                *r.get_ref(),
                cx.vector::<P>("axis1", a1)?,
                cx.vector::<P>("axis2", a2)?,
            )
            .map(AnyCurve::Ellipse)
            .map_err(|e| cx.error(Some(kind_span.clone()), "kind", e))
        }
        KindName::Ellipse => {
            let c = cx.required(kind_span.clone(), "center", "ellipse", &spec.center)?;
            let u = cx.required(kind_span.clone(), "u", "ellipse", &spec.u)?;
            let w = cx.required(kind_span.clone(), "w", "ellipse", &spec.w)?;
            Ellipse::new(
                cx.vector::<P>("center", c)?,
                cx.vector::<P>("u", u)?,
                cx.vector::<P>("w", w)?,
            )
            .map(AnyCurve::Ellipse)
            .map_err(|e| cx.error(Some(kind_span.clone()), "kind", e))
        }
        KindName::Line => {
            let s = cx.required(kind_span.clone(), "start", "line", &spec.start)?;
            let e = cx.required(kind_span.clone(), "end", "line", &spec.end)?;
            Line::new(cx.vector::<P>("start", s)?, cx.vector::<P>("end", e)?)
                .map(AnyCurve::Line)
                .map_err(|err| cx.error(Some(e.span()), "end", err))
        }
    }
}
