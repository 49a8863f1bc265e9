//! Algorithm 1's convexity window on a path (S4, Example 2, E4): Δλ of (4.7) as printed
//! and in its squared-distance form at λ* = 0 of segment 0 and over the whole path, and
//! the safe speed Δλ_min·min‖σ'‖/T of the whole path at a control period T.

use serde::Serialize;

use crate::path::convexity::{ConvexityTest, PathWindow, path_window, window_at};
use crate::path::file::{AnyPath, LoadedPath, PathVisitor};

/// What the analysis reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvexityReport {
    /// Δλ at λ* = 0 of segment 0.
    pub window_at_0: Pair<f64>,
    /// The smallest window over the path, with where it is.
    pub whole_path: Pair<PathWindow>,
    /// The control period T (s).
    pub period: f64,
    /// The safe speed of the squared test at T (m/s).
    pub safe_speed: f64,
}

/// A figure by (4.7) as printed and by its squared form (E4).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pair<T> {
    /// (4.7) as printed (degenerate where ⟨σ', σ''⟩ ≠ 0).
    pub thesis_4_7: T,
    /// The squared-distance form (E4).
    pub squared: T,
}

/// The convexity analysis of `path` with `samples` grid points per segment at `period`.
pub fn analyse(path: &LoadedPath, period: f64, samples: usize) -> ConvexityReport {
    path.path.visit(Analyse { period, samples })
}

struct Analyse {
    period: f64,
    samples: usize,
}

impl PathVisitor for Analyse {
    type Output = ConvexityReport;
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> ConvexityReport {
        let c = path.curve();
        let whole = path_window(c, ConvexityTest::SquaredDistance, self.samples);
        ConvexityReport {
            window_at_0: Pair {
                thesis_4_7: window_at(c, ConvexityTest::Distance, 0, 0.0),
                squared: window_at(c, ConvexityTest::SquaredDistance, 0, 0.0),
            },
            whole_path: Pair {
                thesis_4_7: path_window(c, ConvexityTest::Distance, self.samples),
                squared: whole,
            },
            period: self.period,
            safe_speed: whole.safe_speed(self.period),
        }
    }
}
