//! Projecting measured points onto a path file: for each point y, the closest point of
//! the path σ_k*(λ*) by Algorithm 1 warm-started from the previous point, its arclength
//! η1 (4.4) and the distance ‖y − σ_k*(λ*)‖ = ‖ξ1‖ (4.9).
//!
//! `cargo run -p pathfollow --example project_points -- [PATH_FILE [POINTS_CSV]]`
//!
//! PATH_FILE defaults to `examples/paths/s3.toml` (the self-intersecting closed quintic
//! of S3). POINTS_CSV holds one point per line, `x, y, z` (m; `#` starts a comment);
//! without it the example makes its own "measurements": points at known arclengths
//! displaced by known offsets (up to 5 mm) across the path, and checks that the
//! projection finds them again. It fails (non-zero exit) if it does not, to 1 µm.
//! Along the way it shows why the projection is warm-started: S3 passes through
//! (0.45, 0, 0.35) twice per lap, and near that crossing the globally closest point can
//! be on the other branch.

use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

use pathfollow::path::projection::WarmStart;
use pathfollow::prelude::*;

/// Synthesized measurements along one lap.
const POINTS: usize = 60;
/// The largest synthesized offset across the path (m).
const OFFSET: f64 = 5e-3;
/// How far a recovered arclength or distance may be from the truth (m).
const TOLERANCE: f64 = 1e-6;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args_os().skip(1).map(PathBuf::from);
    let path_file = args.next().unwrap_or_else(default_path_file);
    let points = args.next();
    run(&path_file, points.as_deref())?;
    Ok(())
}

/// The path file of S3 shipped with the repository.
pub fn default_path_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/paths/s3.toml")
}

/// What a run of the self-check found.
#[derive(Debug, Default)]
pub struct Summary {
    /// Points projected.
    pub points: usize,
    /// The largest |η1 − s| and |‖ξ1‖ − r| against the synthesized truth (m).
    pub arclength_error: f64,
    /// See `arclength_error`.
    pub distance_error: f64,
    /// Points whose global closest point is on another part of the path than the
    /// warm-started projection.
    pub global_elsewhere: usize,
}

/// Projects the points of `points` (a CSV file) onto the path in `path_file`, or, for
/// None, the synthesized measurements with their check (public: tests/examples_run.rs
/// runs it too).
pub fn run(path_file: &Path, points: Option<&Path>) -> Result<Summary, Box<dyn std::error::Error>> {
    let loaded = pathfollow::path::file::load(path_file)?;
    let path: AnyPath<3> = (&loaded).into_path()?;
    println!(
        "{}: {} path of length {:.4} m, {} segments",
        path_file.display(),
        if path.is_closed() { "closed" } else { "open" },
        path.length(),
        path.curve().segment_count()
    );
    match points {
        Some(csv) => {
            project_file(&path, csv)?;
            Ok(Summary::default())
        }
        None => self_check(&path),
    }
}

/// The points of a CSV file, projected in order.
fn project_file(path: &AnyPath<3>, csv: &Path) -> Result<(), Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(csv).map_err(|e| format!("{}: {e}", csv.display()))?;
    let mut warm: Option<WarmStart> = None;
    println!(
        "{:>5}  {:>3}  {:>9}  {:>9}  {:>10}",
        "point", "k*", "λ*", "η1 (m)", "dist (mm)"
    );
    for (line, raw) in text.lines().enumerate() {
        let body = raw.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        let values: Vec<f64> = body
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{}:{}: {e}", csv.display(), line + 1))?;
        let [x, y, z] = values[..] else {
            return Err(format!("{}:{}: expected x, y, z", csv.display(), line + 1).into());
        };
        let y = Vector::<3>::new(x, y, z);
        let c = project(path, &mut warm, &y)?;
        println!(
            "{:>5}  {:>3}  {:>9.5}  {:>9.5}  {:>10.4}",
            line + 1,
            c.projection.segment,
            c.projection.lambda,
            c.eta1(),
            1e3 * c.projection.distance
        );
    }
    Ok(())
}

/// Algorithm 1 from the previous point's projection, or a global search for the first
/// point and after a point outside the tube (where the warm start is not to be trusted).
fn project(
    path: &AnyPath<3>,
    warm: &mut Option<WarmStart>,
    y: &Vector<3>,
) -> Result<pathfollow::path::TubeCoordinates<3>, PathError> {
    let still = Vector::<3>::zeros();
    let mut start = warm.unwrap_or_else(|| path.start(y));
    let result = path.evaluate(&mut start, y, &still).or_else(|_| {
        start = path.start(y);
        path.evaluate(&mut start, y, &still)
    });
    *warm = result.is_ok().then_some(start);
    result
}

/// Points at arclengths s_i = iL/N displaced by r_i ≤ 5 mm in the plane normal to the
/// path (so σ(s_i) is their closest point nearby), projected in order and compared.
fn self_check(path: &AnyPath<3>) -> Result<Summary, Box<dyn std::error::Error>> {
    let length = path.length();
    let curve = path.curve();
    let mut summary = Summary {
        points: POINTS,
        ..Summary::default()
    };
    let mut warm = None;
    println!(
        "{:>5}  {:>9}  {:>9}  {:>8}  {:>8}  {:>3}  {:>9}  global η1",
        "point", "s (m)", "η1 (m)", "r (mm)", "d (mm)", "k*", "λ*"
    );
    for i in 0..POINTS {
        let s = i as f64 * length / POINTS as f64;
        // Low-discrepancy offsets: radius and angle from the golden and silver ratios.
        let r = OFFSET * (i as f64 * 0.618_034).fract();
        let angle = TAU * (i as f64 * 0.414_214).fract();
        let (k, lambda) = path.arclength().locate(curve, s);
        let mut sigma = [Vector::<3>::zeros(); 1];
        curve.eval(k, lambda, &mut sigma);
        let frame = path.frame().eval_at(curve, k, lambda);
        let y = sigma[0] + r * (angle.cos() * frame.e[1] + angle.sin() * frame.e[2]);

        let c = project(path, &mut warm, &y)?;
        let mut de = c.eta1() - s;
        if path.is_closed() {
            // η1 wraps at L on a closed path.
            de -= length * (de / length).round();
        }
        summary.arclength_error = summary.arclength_error.max(de.abs());
        summary.distance_error = summary.distance_error.max((c.projection.distance - r).abs());

        // The globally closest point, for comparison.
        let global = path.start(&y);
        let global_eta = path.arclength().along(curve, global.segment, global.lambda);
        let mut dg = global_eta - c.eta1();
        if path.is_closed() {
            dg -= length * (dg / length).round();
        }
        let elsewhere = dg.abs() > 1e-3;
        summary.global_elsewhere += usize::from(elsewhere);
        if i % 6 == 0 || elsewhere {
            println!(
                "{i:>5}  {s:>9.5}  {:>9.5}  {:>8.4}  {:>8.4}  {:>3}  {:>9.5}  {global_eta:.5}{}",
                c.eta1(),
                1e3 * r,
                1e3 * c.projection.distance,
                c.projection.segment,
                c.projection.lambda,
                if elsewhere { "  ← the other branch" } else { "" }
            );
        }
    }
    println!(
        "{} points: arclength within {:.2e} m and distance within {:.2e} m of the truth; the global closest point was on another part of the path for {}",
        summary.points, summary.arclength_error, summary.distance_error, summary.global_elsewhere
    );
    if !(summary.arclength_error <= TOLERANCE && summary.distance_error <= TOLERANCE) {
        return Err(format!(
            "the projection missed the truth by {:.2e} m in arclength, {:.2e} m in distance (bound {TOLERANCE:e} m)",
            summary.arclength_error, summary.distance_error
        )
        .into());
    }
    Ok(summary)
}
