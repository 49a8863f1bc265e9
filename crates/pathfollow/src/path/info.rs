//! What a path is, in figures: its kind, dimension, segments, length, curvature range,
//! frame, the convexity windows of Algorithm 1 and the safe speed they give at a control
//! period (E4) — what `pathfollow path info` prints and the Python `Path.info()` returns.
//! Also the sample counts of a global search that keep both linear in the segments.

use rayon::prelude::*;
use serde::Serialize;

use super::any::AnyCurve;
use super::convexity::{ConvexityTest, PathWindow, path_window};
use super::{Curve, FramedPath, TubeMap, Vector};

/// Samples per segment for curvature ranges and convexity windows, on paths of up to
/// [`SHARED_SEGMENTS`] segments.
const INFO_SAMPLES: usize = 64;
/// Longer paths share `INFO_SAMPLES · SHARED_SEGMENTS` samples among their segments, at
/// least [`LONG_INFO_SAMPLES`] each, so that the info stays linear with a small
/// constant in the number of waypoints. The squared-distance window does not depend on
/// the grid beyond locating its minimum (it is refined in the continuum, see
/// `pathfollow::path::convexity`); the curvature range is a sampled range either way.
const SHARED_SEGMENTS: usize = 64;
const LONG_INFO_SAMPLES: usize = 8;
/// Paths of fewer segments are sampled on the calling thread.
const PARALLEL_SEGMENTS: usize = 64;

/// Samples per segment for a path of `segments` segments.
pub fn info_samples(segments: usize) -> usize {
    (INFO_SAMPLES * SHARED_SEGMENTS / segments.max(1)).clamp(LONG_INFO_SAMPLES, INFO_SAMPLES)
}
/// Samples per segment of the global search of `path project`, on paths of up to
/// [`SHARED_SEGMENTS`] segments; longer paths share `PROJECT_SAMPLES · SHARED_SEGMENTS`
/// among their segments, at least [`LONG_PROJECT_SAMPLES`] each. The samples only have
/// to put each segment's minimum in the right bracket (safeguarded Newton does the rest),
/// and a point sees ~√(2 d n / L) segments within the pruning margin, so 1024 samples on
/// each of 10⁵ short segments would cost milliseconds per point for nothing.
const PROJECT_SAMPLES: usize = 1024;
const LONG_PROJECT_SAMPLES: usize = 32;

/// Samples per segment of a global search on a path of `segments` segments (`path
/// project`, the Python `Path.project`).
pub fn projection_samples(segments: usize) -> usize {
    (PROJECT_SAMPLES * SHARED_SEGMENTS / segments.max(1)).clamp(LONG_PROJECT_SAMPLES, PROJECT_SAMPLES)
}

/// The figures of a path ([`path_info`]).
#[derive(Debug, Clone, Serialize)]
pub struct PathInfo {
    /// The curve's kind (`spline`, `circle`, …).
    pub kind: &'static str,
    /// P.
    pub dimension: usize,
    /// Whether the path is closed.
    pub closed: bool,
    /// The number of segments.
    pub segments: usize,
    /// A spline's degree.
    pub degree: Option<usize>,
    /// The total arclength (m).
    pub length: f64,
    /// Each segment's arclength (m).
    pub segment_lengths: Vec<f64>,
    /// The smallest sampled curvature (1/m).
    pub curvature_min: f64,
    /// The largest sampled curvature (1/m).
    pub curvature_max: f64,
    /// Where the smallest is: (segment, λ).
    pub curvature_min_at: (usize, f64),
    /// The frame built on the path.
    pub frame: String,
    /// Why that frame.
    pub frame_reason: String,
    /// The thesis's convexity window (distance test).
    pub window_thesis: PathWindow,
    /// The squared-distance window (refined in the continuum).
    pub window_squared: PathWindow,
    /// The control period the safe speed is for (s).
    pub period: f64,
    /// Algorithm 1's safe speed at that period (m/s, E4).
    pub safe_speed: f64,
}

/// The figures of `path` at control period `period` (s).
pub fn path_info<const P: usize>(path: &FramedPath<P, AnyCurve<P>>, period: f64) -> PathInfo {
    let curve = path.curve();
    let n = curve.segment_count();
    let samples = info_samples(n);
    // Each segment's smallest (first of equal ones) and largest sampled curvature, on
    // rayon's pool for long paths, then combined in segment order: the same figures as a
    // single pass, whatever the number of threads.
    let segment_range = |k: usize| {
        let (lo, hi) = curve.domain(k);
        let mut kmin = (f64::INFINITY, (k, 0.0));
        let mut kmax = 0.0f64;
        for j in 0..=samples {
            let lambda = lo + (hi - lo) * j as f64 / samples as f64;
            let mut d = [Vector::<P>::zeros(); 3];
            curve.eval(k, lambda, &mut d);
            // κ = ‖σ' ∧ σ''‖ / ‖σ'‖³ in any dimension.
            let s = d[1].norm();
            let perp = d[2] - d[1] * (d[1].dot(&d[2]) / (s * s));
            let kappa = perp.norm() / (s * s);
            if kappa < kmin.0 {
                kmin = (kappa, (k, lambda));
            }
            kmax = kmax.max(kappa);
        }
        (kmin, kmax)
    };
    let ranges: Vec<_> = if n >= PARALLEL_SEGMENTS {
        (0..n).into_par_iter().map(segment_range).collect()
    } else {
        (0..n).map(segment_range).collect()
    };
    let mut kmin = (f64::INFINITY, (0, 0.0));
    let mut kmax = 0.0f64;
    for (low, high) in ranges {
        if low.0 < kmin.0 {
            kmin = low;
        }
        kmax = kmax.max(high);
    }
    let window_thesis = path_window(curve, ConvexityTest::Distance, samples);
    let window_squared = path_window(curve, ConvexityTest::SquaredDistance, samples);
    let degree = match curve {
        AnyCurve::Spline(s) => Some(s.degree()),
        _ => None,
    };
    let report = path.frame_report();
    PathInfo {
        kind: curve.kind_name(),
        dimension: P,
        closed: curve.is_closed(),
        segments: curve.segment_count(),
        degree,
        length: path.length(),
        segment_lengths: (0..curve.segment_count())
            .map(|k| path.arclength().segment_length(k))
            .collect(),
        curvature_min: kmin.0,
        curvature_max: kmax,
        curvature_min_at: kmin.1,
        frame: format!("{:?}", report.kind),
        frame_reason: report.reason.clone(),
        window_thesis,
        window_squared,
        period,
        safe_speed: window_squared.safe_speed(period),
    }
}
