//! `pathfollow path …`: inspect a path file.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use pathfollow::path::any::AnyCurve;
use pathfollow::path::file::{AnyPath, LoadedPath, LoadedStops, PathVisitor, load, load_corner_stops};
use pathfollow::path::info::{PathInfo, path_info, projection_samples};
use pathfollow::path::orientation::OrientationPath;
use pathfollow::path::projection::try_global_search;
use pathfollow::path::{Curve, FramedPath, TubeMap, Vector};
use pathfollow_report::run_files::sample_pose_csv;
use serde::Serialize;

fn load_path(file: &Path) -> Result<LoadedPath> {
    Ok(load(file)?)
}

/// `gather_info` at the path's dimension.
struct InfoOf<'a> {
    file: &'a Path,
    period: f64,
}

impl PathVisitor for InfoOf<'_> {
    type Output = Info;
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> Info {
        gather_info(self.file, path, self.period)
    }
}

/// `sample_pose_csv` at the path's dimension, with the orientation of a pose path.
struct SampleOf<'a>(usize, Option<&'a OrientationPath>);

impl PathVisitor for SampleOf<'_> {
    type Output = String;
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> String {
        sample_pose_csv(path, self.1, self.0)
    }
}

/// `project_csv` at the path's dimension.
struct ProjectOf<'a>(&'a Path);

impl PathVisitor for ProjectOf<'_> {
    type Output = Result<String>;
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> Result<String> {
        project_csv(path, self.0)
    }
}

/// What `path info` reports: the file and the path's figures.
#[derive(Debug, Serialize)]
pub(crate) struct Info {
    pub(crate) file: String,
    #[serde(flatten)]
    pub(crate) info: PathInfo,
}

pub(crate) fn gather_info<const P: usize>(
    file: &Path,
    path: &FramedPath<P, AnyCurve<P>>,
    period: f64,
) -> Info {
    Info {
        file: file.display().to_string(),
        info: path_info(path, period),
    }
}

fn info_text(info: &Info) -> String {
    let i = &info.info;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "path {}: {} in R^{}, {}",
        info.file,
        i.kind,
        i.dimension,
        if i.closed { "closed" } else { "open" }
    );
    let _ = writeln!(
        s,
        "  segments        {}{}",
        i.segments,
        i.degree.map_or(String::new(), |d| format!(" (degree {d})"))
    );
    let _ = writeln!(s, "  length          {:.6} m", i.length);
    let _ = writeln!(
        s,
        "  curvature       {:.6} … {:.6} 1/m (smallest at segment {}, λ = {:.4})",
        i.curvature_min, i.curvature_max, i.curvature_min_at.0, i.curvature_min_at.1
    );
    let _ = writeln!(s, "  frame           {}: {}", i.frame, i.frame_reason);
    let _ = writeln!(
        s,
        "  Δλ (4.7)        {:.6} (at segment {}, λ* = {:.4}; as printed, degenerate where ⟨σ',σ''⟩ ≠ 0, E4)",
        i.window_thesis.delta_lambda, i.window_thesis.segment, i.window_thesis.lambda
    );
    let _ = writeln!(
        s,
        "  Δλ (squared)    {:.6} (at segment {}, λ* = {:.4}; conservative whole-path window, E4)",
        i.window_squared.delta_lambda, i.window_squared.segment, i.window_squared.lambda
    );
    let _ = writeln!(
        s,
        "  safe speed      {:.4} m/s at a {} s period (Δλ · min‖σ'‖ / Δt, min‖σ'‖ = {:.6})",
        i.safe_speed, i.period, i.window_squared.min_speed
    );
    s
}

/// One leg of a path with corner stops, as `path info` reports it.
#[derive(Debug, Serialize)]
struct LegInfo {
    start: Vec<f64>,
    end: Vec<f64>,
    length: f64,
    /// The G-code move's feed (m/s), if any.
    feed: Option<f64>,
    /// The turn at its end (rad; none at the end of an open path).
    turn: Option<f64>,
}

/// What `path info` reports for a path with corner stops.
#[derive(Debug, Serialize)]
struct StopsInfo {
    file: String,
    kind: &'static str,
    dimension: usize,
    closed: bool,
    length: f64,
    legs: Vec<LegInfo>,
}

/// The end points of a leg (a framed line) at its dimension.
struct Ends;

impl PathVisitor for Ends {
    type Output = (Vec<f64>, Vec<f64>, f64);
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> Self::Output {
        let curve = path.curve();
        let (a, b) = curve.domain(0);
        let mut at = [Vector::<P>::zeros(); 1];
        curve.eval(0, a, &mut at);
        let start = at[0].iter().copied().collect();
        curve.eval(0, b, &mut at);
        (start, at[0].iter().copied().collect(), path.length())
    }
}

fn stops_info(file: &Path, stops: &LoadedStops) -> StopsInfo {
    let ends: Vec<_> = stops.legs.iter().map(|l| l.visit(Ends)).collect();
    let direction = |(s, e, _): &(Vec<f64>, Vec<f64>, f64)| {
        let d: Vec<f64> = e.iter().zip(s).map(|(e, s)| e - s).collect();
        let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        d.into_iter().map(|x| x / n).collect::<Vec<f64>>()
    };
    let count = ends.len();
    let legs = ends
        .iter()
        .enumerate()
        .map(|(k, leg)| {
            let next = if k + 1 < count {
                Some(&ends[k + 1])
            } else if stops.closed {
                Some(&ends[0])
            } else {
                None
            };
            let turn = next.map(|n| {
                let c: f64 = direction(leg).iter().zip(direction(n)).map(|(a, b)| a * b).sum();
                c.clamp(-1.0, 1.0).acos()
            });
            LegInfo {
                start: leg.0.clone(),
                end: leg.1.clone(),
                length: leg.2,
                feed: stops.feeds.get(k).copied().flatten(),
                turn,
            }
        })
        .collect::<Vec<_>>();
    StopsInfo {
        file: file.display().to_string(),
        kind: "polyline with corner stops",
        dimension: stops.legs.first().map_or(0, |l| l.dimension()),
        closed: stops.closed,
        length: legs.iter().map(|l| l.length).sum(),
        legs,
    }
}

fn stops_text(info: &StopsInfo) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "path {}: {} in R^{}, {}",
        info.file,
        info.kind,
        info.dimension,
        if info.closed { "closed" } else { "open" }
    );
    let _ = writeln!(
        s,
        "  legs            {} (each followed to rest at its end)",
        info.legs.len()
    );
    let _ = writeln!(s, "  length          {:.6} m", info.length);
    for (k, leg) in info.legs.iter().enumerate() {
        let _ = write!(s, "  leg {k:<4}        {:.6} m", leg.length);
        if let Some(f) = leg.feed {
            let _ = write!(s, " at F {:.0} mm/min ({f:.4} m/s)", f * 60e3);
        }
        if let Some(t) = leg.turn {
            let _ = write!(s, ", then turns {:.2}°", t.to_degrees());
        }
        s.push('\n');
    }
    s
}

/// `pathfollow path info FILE [--json] [--period T]`.
pub fn info(file: &Path, json: bool, period: f64) -> Result<()> {
    if !(period.is_finite() && period > 0.0) {
        bail!("--period must be a positive number of seconds, got {period}");
    }
    // A path with corner stops is its legs: no one frame, curvature or window to show.
    if let Some(stops) = load_corner_stops(file)? {
        let info = stops_info(file, &stops);
        let text = if json {
            serde_json::to_string_pretty(&info)? + "\n"
        } else {
            stops_text(&info)
        };
        std::io::stdout().write_all(text.as_bytes())?;
        return Ok(());
    }
    let info = load_path(file)?.path.visit(InfoOf { file, period });
    let text = if json {
        serde_json::to_string_pretty(&info)? + "\n"
    } else {
        info_text(&info)
    };
    std::io::stdout().write_all(text.as_bytes())?;
    Ok(())
}

/// The most rows a sampling of a path writes (`path sample`, a run's `path.csv`): 10⁷
/// rows of ~40 numbers are a few GB of text.
pub(crate) const MAX_SAMPLE_ROWS: usize = 10_000_000;

/// The segment count of a loaded path.
struct Segments;

impl PathVisitor for Segments {
    type Output = usize;
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> usize {
        path.curve().segment_count()
    }
}

/// Refuses `n` samples per segment of `loaded` when they exceed [`MAX_SAMPLE_ROWS`].
pub(crate) fn check_sample_rows(loaded: &LoadedPath, n: usize) -> std::result::Result<(), String> {
    let segments = loaded.path.visit(Segments);
    match segments.checked_mul(n) {
        Some(rows) if rows <= MAX_SAMPLE_ROWS => Ok(()),
        _ => Err(format!(
            "{segments} segments × {n} samples is more than the {MAX_SAMPLE_ROWS} rows a sampling writes"
        )),
    }
}

/// `pathfollow path sample FILE [--n N]`: `n` rows per segment at λ = l_k·j/n, plus the
/// end point of an open path; 17 significant digits.
pub fn sample(file: &Path, n: usize) -> Result<()> {
    if n == 0 {
        bail!("--n must be at least 1");
    }
    let loaded = load_path(file)?;
    check_sample_rows(&loaded, n).map_err(|e| anyhow::anyhow!("--n {n}: {e}"))?;
    let orientation = loaded.orientation.as_ref().map(|o| &o.path);
    let csv = loaded.path.visit(SampleOf(n, orientation));
    std::io::stdout().write_all(csv.as_bytes())?;
    Ok(())
}

fn parse_points<const P: usize>(points: &Path) -> Result<Vec<Vector<P>>> {
    let text =
        std::fs::read_to_string(points).with_context(|| format!("{}: cannot read", points.display()))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let values: Result<Vec<f64>, _> = cells.iter().map(|c| c.parse::<f64>()).collect();
        let values = match values {
            Ok(v) => v,
            Err(_) if out.is_empty() && i == 0 => continue, // a header row
            Err(e) => bail!("{}:{}: not a number ({e}): {line}", points.display(), i + 1),
        };
        if values.len() != P {
            bail!(
                "{}:{}: {} values but the path is in R^{P}",
                points.display(),
                i + 1,
                values.len()
            );
        }
        if let Some(x) = values.iter().find(|x| !x.is_finite()) {
            bail!("{}:{}: not a finite number: {x}", points.display(), i + 1);
        }
        out.push(Vector::<P>::from_column_slice(&values));
    }
    Ok(out)
}

fn project_csv<const P: usize>(path: &FramedPath<P, AnyCurve<P>>, points: &Path) -> Result<String> {
    let pts = parse_points::<P>(points)?;
    let segments = path.curve().segment_count();
    let samples = projection_samples(segments);
    let mut out = String::from("segment,lambda,s,distance\n");
    for (i, y) in pts.iter().enumerate() {
        // Nearest box first through the spline's bounding-box tree, so each point costs
        // about the segments near it; far points and huge coordinates are handled in
        // scaled units, and a distance beyond f64::MAX is an error, not an `inf`.
        let p = try_global_search(path.curve(), y, samples)
            .with_context(|| format!("{}: point {}", points.display(), i + 1))?;
        let s = path.arclength().along(path.curve(), p.segment, p.lambda);
        let _ = writeln!(
            out,
            "{},{:.16e},{:.16e},{:.16e}",
            p.segment, p.lambda, s, p.distance
        );
    }
    Ok(out)
}

/// `pathfollow path project FILE --points CSV`.
pub fn project(file: &Path, points: &Path) -> Result<()> {
    let csv = load_path(file)?.path.visit(ProjectOf(points))?;
    std::io::stdout().write_all(csv.as_bytes())?;
    Ok(())
}
