//! `[analysis]`: the built-in analyses that are not closed-loop simulations.

use crate::analysis::zero_dynamics::{PortraitSpec, ZeroDynamicsConfig};
use crate::path::file::LoadedPath;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Which analysis, with its settings.
// Built once per scenario and moved rarely: the variants' sizes cost nothing here.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum AnalysisSpec {
    /// Algorithm 1's convexity window Δλ (4.7) on the file's `[path]`, as printed and
    /// squared (E4), at λ* = 0 of segment 0 and over the whole path, and the safe speed
    /// at `period` (S4: Example 2's ellipse). The file has `[scenario]`, `[analysis]` and
    /// `[path]` only.
    ConvexityWindow {
        /// Control period T for the safe speed Δλ_min · min‖σ'‖ / T (s).
        period: f64,
        /// Grid samples per segment of the whole-path minimum.
        samples: usize,
    },
    /// The planar 3-DOF arm's zero-dynamics phase portrait and equilibria (S6: Example
    /// 4, Figure 4.8), in the ideal continuous loop. The file has `[scenario]` and
    /// `[analysis]` only.
    ZeroDynamicsPortrait {
        /// The arm, circle, held point, limits and gains.
        model: ZeroDynamicsConfig,
        /// The grid of initial conditions and the equilibrium search.
        portrait: PortraitSpec,
    },
}

impl AnalysisSpec {
    /// The tables besides `[scenario]` and `[analysis]` that the analysis reads.
    pub fn tables(&self) -> &'static [&'static str] {
        match self {
            AnalysisSpec::ConvexityWindow { .. } => &["path"],
            AnalysisSpec::ZeroDynamicsPortrait { .. } => &[],
        }
    }
}

/// The analyses of `[analysis]`.
// Built once per scenario and moved rarely: the variants' sizes cost nothing here.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Analysis {
    /// Algorithm 1's convexity window (4.7) on `path`, printed and squared (E4).
    ConvexityWindow {
        /// The path.
        path: LoadedPath,
        /// Control period for the safe speed (s).
        period: f64,
        /// Grid samples per segment of the whole-path minimum.
        samples: usize,
    },
    /// The planar arm's zero dynamics (Example 4, Figure 4.8).
    ZeroDynamics {
        /// The arm, circle and gains.
        config: ZeroDynamicsConfig,
        /// The portrait's grid and the equilibrium search.
        portrait: PortraitSpec,
    },
}
