//! `pathfollow.Path`: a path through waypoints (a spline) or an analytic curve, from
//! arguments, a path file or path-file text; sampled, projected and described with numpy
//! arrays. The same geometry (`pathfollow::path`) the controllers follow.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use pathfollow::path::file::{AnyPath, CurveKind, EndsName, LoadedPath, PathSpec, PathVisitor};
use pathfollow::path::frame::FrameChoice;
use pathfollow::path::info::{path_info, projection_samples};
use pathfollow::path::projection::try_global_search;
use pathfollow::path::{Curve, MAX_DERIVATIVE, TubeMap, Vector};

use crate::arrays::{arg2, array1, array2, rows};
use crate::errors;
use crate::json::to_python;

/// A framed path in R^P (P = 2 … 6): the curve, its arclength and its moving frame.
#[pyclass(name = "Path", module = "pathfollow._native", frozen)]
pub struct PyPath {
    pub loaded: LoadedPath,
}

fn frame_choice(frame: Option<&str>) -> PyResult<Option<FrameChoice>> {
    frame
        .map(|f| {
            serde_json::from_value(serde_json::Value::String(f.to_string())).map_err(|_| {
                errors::value(format!(
                    "frame = {f:?}: expected \"auto\", \"frenet\", \"planar\" or \"rotation_minimizing\""
                ))
            })
        })
        .transpose()
}

fn build(spec: &PathSpec) -> PyResult<PyPath> {
    spec.build()
        .map(|loaded| PyPath { loaded })
        .map_err(|i| errors::path(format!("{}: {}", i.key, i.message)))
}

fn point(name: &str, v: Vec<f64>) -> PyResult<Vec<f64>> {
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(errors::value(format!("{name}[{i}] = {x} is not finite")));
    }
    Ok(v)
}

#[pymethods]
impl PyPath {
    /// The odd-degree spline through `waypoints` (k × P), closed (periodic) or open,
    /// C^{degree−1} (§4.1). `degree` defaults to the smallest odd ≥ P + 2; `ends` of an
    /// open spline: "natural" or "clamped" (then `start_tangent`, `end_tangent`).
    #[staticmethod]
    #[pyo3(signature = (waypoints, *, closed=false, degree=None, ends=None, start_tangent=None, end_tangent=None, frame=None))]
    #[allow(clippy::too_many_arguments)]
    fn spline(
        waypoints: &Bound<'_, PyAny>,
        closed: bool,
        degree: Option<usize>,
        ends: Option<&str>,
        start_tangent: Option<Vec<f64>>,
        end_tangent: Option<Vec<f64>>,
        frame: Option<&str>,
    ) -> PyResult<Self> {
        let ends = ends
            .map(|e| {
                serde_json::from_value::<EndsName>(serde_json::Value::String(e.to_string()))
                    .map_err(|_| errors::value(format!("ends = {e:?}: expected \"natural\" or \"clamped\"")))
            })
            .transpose()?;
        build(&PathSpec {
            kind: Some(CurveKind::Spline),
            waypoints: Some(rows("waypoints", &arg2("waypoints", waypoints)?, None)?),
            closed: Some(closed),
            degree,
            ends,
            start_tangent: start_tangent.map(|v| point("start_tangent", v)).transpose()?,
            end_tangent: end_tangent.map(|v| point("end_tangent", v)).transpose()?,
            frame: frame_choice(frame)?,
            ..PathSpec::default()
        })
    }

    /// The circle c + r (cos λ Y_c1 + sin λ Y_c2) of (3.10), axes orthonormal.
    #[staticmethod]
    #[pyo3(signature = (center, radius, axis1, axis2, *, frame=None))]
    fn circle(
        center: Vec<f64>,
        radius: f64,
        axis1: Vec<f64>,
        axis2: Vec<f64>,
        frame: Option<&str>,
    ) -> PyResult<Self> {
        build(&PathSpec {
            kind: Some(CurveKind::Circle),
            center: Some(point("center", center)?),
            radius: Some(radius),
            axis1: Some(point("axis1", axis1)?),
            axis2: Some(point("axis2", axis2)?),
            frame: frame_choice(frame)?,
            ..PathSpec::default()
        })
    }

    /// The ellipse c + u cos λ + w sin λ (Example 2).
    #[staticmethod]
    #[pyo3(signature = (center, u, w, *, frame=None))]
    fn ellipse(center: Vec<f64>, u: Vec<f64>, w: Vec<f64>, frame: Option<&str>) -> PyResult<Self> {
        build(&PathSpec {
            kind: Some(CurveKind::Ellipse),
            center: Some(point("center", center)?),
            u: Some(point("u", u)?),
            w: Some(point("w", w)?),
            frame: frame_choice(frame)?,
            ..PathSpec::default()
        })
    }

    /// The segment from `start` to `end`.
    #[staticmethod]
    #[pyo3(signature = (start, end, *, frame=None))]
    fn line(start: Vec<f64>, end: Vec<f64>, frame: Option<&str>) -> PyResult<Self> {
        build(&PathSpec {
            kind: Some(CurveKind::Line),
            start: Some(point("start", start)?),
            end: Some(point("end", end)?),
            frame: frame_choice(frame)?,
            ..PathSpec::default()
        })
    }

    /// A path file (TOML with one `[path]` table, as `pathfollow path info` reads).
    #[staticmethod]
    fn load(file: std::path::PathBuf) -> PyResult<Self> {
        errors::check_exists(&file)?;
        pathfollow::path::file::load(&file)
            .map(|loaded| PyPath { loaded })
            .map_err(errors::spec)
    }

    /// Path-file text; `name` stands for the file in error messages.
    #[staticmethod]
    #[pyo3(signature = (text, name="<string>"))]
    fn parse(text: &str, name: &str) -> PyResult<Self> {
        pathfollow::path::file::parse(name, text)
            .map(|loaded| PyPath { loaded })
            .map_err(errors::spec)
    }

    /// P, the dimension of the space the path is in.
    #[getter]
    fn dim(&self) -> usize {
        self.loaded.path.dimension()
    }

    /// The total arclength (m).
    #[getter]
    fn length(&self) -> f64 {
        struct Length;
        impl PathVisitor for Length {
            type Output = f64;
            fn visit<const P: usize>(self, p: &AnyPath<P>) -> f64 {
                p.length()
            }
        }
        self.loaded.path.visit(Length)
    }

    /// Whether the path is closed.
    #[getter]
    fn closed(&self) -> bool {
        struct Closed;
        impl PathVisitor for Closed {
            type Output = bool;
            fn visit<const P: usize>(self, p: &AnyPath<P>) -> bool {
                p.curve().is_closed()
            }
        }
        self.loaded.path.visit(Closed)
    }

    /// The path sampled `n` times per segment (and at the end of an open path): a dict of
    /// arrays `segment`, `lambda`, `s` (arclength), `point` (N × P), `d1`, `d2` (dσ/dλ,
    /// d²σ/dλ²), `frame` (N × P × P, row j = e_{j+1}) and `curvature` (N × (P − 1)).
    #[pyo3(signature = (n=64))]
    fn sample<'py>(&self, py: Python<'py>, n: usize) -> PyResult<Bound<'py, PyDict>> {
        if n == 0 || n > 1_000_000 {
            return Err(errors::value(format!(
                "n = {n}: give 1 to 10^6 samples per segment"
            )));
        }
        let segments = self.loaded.path.visit(Segments);
        if segments.saturating_mul(n) > 10_000_000 {
            return Err(errors::value(format!(
                "n = {n} on {segments} segments is more than 10^7 samples"
            )));
        }
        let s = self.loaded.path.visit(Sample(n));
        let d = PyDict::new(py);
        let rows = s.lambda.len();
        let p = s.dim;
        d.set_item("segment", numpy::PyArray1::from_vec(py, s.segment))?;
        d.set_item("lambda", array1(py, &s.lambda))?;
        d.set_item("s", array1(py, &s.s))?;
        d.set_item("point", array2(py, s.point, rows, p)?)?;
        d.set_item("d1", array2(py, s.d1, rows, p)?)?;
        d.set_item("d2", array2(py, s.d2, rows, p)?)?;
        let frame = numpy::PyArray1::from_vec(py, s.frame);
        d.set_item(
            "frame",
            numpy::PyArrayMethods::reshape(&frame, [rows, p, p]).map_err(|e| errors::value(e.to_string()))?,
        )?;
        d.set_item("curvature", array2(py, s.curvature, rows, p - 1)?)?;
        Ok(d)
    }

    /// The nearest point of the path to each row of `points` (N × P) by the global
    /// search (Assumption 4.2.1, exact pruning): a dict of arrays `segment`, `lambda`,
    /// `s` (arclength), `distance` and `nearest` (N × P).
    fn project<'py>(&self, py: Python<'py>, points: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let pts = rows("points", &arg2("points", points)?, Some(self.dim()))?;
        let r = self.loaded.path.visit(Project(&pts))?;
        let d = PyDict::new(py);
        let n = r.lambda.len();
        d.set_item("segment", numpy::PyArray1::from_vec(py, r.segment))?;
        d.set_item("lambda", array1(py, &r.lambda))?;
        d.set_item("s", array1(py, &r.s))?;
        d.set_item("distance", array1(py, &r.distance))?;
        d.set_item("nearest", array2(py, r.nearest, n, self.dim())?)?;
        Ok(d)
    }

    /// What `pathfollow path info --json` reports (without `file`): kind, dimension,
    /// segments, length, curvature range, frame, the convexity windows and the safe speed
    /// at control period `period` (s, E4).
    #[pyo3(signature = (period=0.001))]
    fn info<'py>(&self, py: Python<'py>, period: f64) -> PyResult<Bound<'py, PyAny>> {
        if !(period > 0.0 && period.is_finite()) {
            return Err(errors::value(format!("period = {period}: must be > 0 s")));
        }
        struct Info(f64);
        impl PathVisitor for Info {
            type Output = serde_json::Result<serde_json::Value>;
            fn visit<const P: usize>(self, p: &AnyPath<P>) -> Self::Output {
                serde_json::to_value(path_info(p, self.0))
            }
        }
        let v = self.loaded.path.visit(Info(period)).map_err(errors::run)?;
        to_python(py, &v)
    }

    fn __repr__(&self) -> String {
        format!(
            "Path(R^{}, {}, length {:.6} m)",
            self.dim(),
            if self.closed() { "closed" } else { "open" },
            self.length()
        )
    }
}

struct Segments;
impl PathVisitor for Segments {
    type Output = usize;
    fn visit<const P: usize>(self, p: &AnyPath<P>) -> usize {
        p.curve().segment_count()
    }
}

#[derive(Default)]
struct Sampled {
    dim: usize,
    segment: Vec<i64>,
    lambda: Vec<f64>,
    s: Vec<f64>,
    point: Vec<f64>,
    d1: Vec<f64>,
    d2: Vec<f64>,
    frame: Vec<f64>,
    curvature: Vec<f64>,
}

struct Sample(usize);
impl PathVisitor for Sample {
    type Output = Sampled;
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> Sampled {
        let curve = path.curve();
        let needed = path.frame().derivatives_needed().clamp(2, MAX_DERIVATIVE);
        let mut out = Sampled {
            dim: P,
            ..Sampled::default()
        };
        let mut row = |k: usize, lambda: f64| {
            let mut d = [Vector::<P>::zeros(); MAX_DERIVATIVE + 1];
            curve.eval(k, lambda, &mut d[..=needed]);
            let frame = path.frame().eval(curve, k, lambda, &d[..=needed]);
            out.segment.push(k as i64);
            out.lambda.push(lambda);
            out.s.push(path.arclength().along(curve, k, lambda));
            out.point.extend(d[0].iter());
            out.d1.extend(d[1].iter());
            out.d2.extend(d[2].iter());
            for e in frame.e.iter() {
                out.frame.extend(e.iter());
            }
            out.curvature.extend(frame.curvature.iter().take(P - 1));
        };
        for k in 0..curve.segment_count() {
            let (lo, hi) = curve.domain(k);
            for j in 0..self.0 {
                row(k, lo + (hi - lo) * j as f64 / self.0 as f64);
            }
        }
        if !curve.is_closed() && curve.segment_count() > 0 {
            let last = curve.segment_count() - 1;
            row(last, curve.domain(last).1);
        }
        out
    }
}

#[derive(Default)]
struct Projected {
    segment: Vec<i64>,
    lambda: Vec<f64>,
    s: Vec<f64>,
    distance: Vec<f64>,
    nearest: Vec<f64>,
}

struct Project<'a>(&'a [Vec<f64>]);
impl PathVisitor for Project<'_> {
    type Output = PyResult<Projected>;
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> Self::Output {
        let curve = path.curve();
        let samples = projection_samples(curve.segment_count());
        let mut out = Projected::default();
        for (i, row) in self.0.iter().enumerate() {
            let y = Vector::<P>::from_column_slice(row);
            let p =
                try_global_search(curve, &y, samples).map_err(|e| errors::path(format!("point {i}: {e}")))?;
            out.segment.push(p.segment as i64);
            out.lambda.push(p.lambda);
            out.s.push(path.arclength().along(curve, p.segment, p.lambda));
            out.distance.push(p.distance);
            out.nearest.extend(curve.point(p.segment, p.lambda).iter());
        }
        Ok(out)
    }
}
