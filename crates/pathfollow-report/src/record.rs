//! The input of a report: a plain description of one run, independent of the robot.

use serde::{Deserialize, Serialize};

use crate::ReportError;

/// One named column of the time series (one value per control step).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Column {
    /// The column's name, as in `timeseries.csv` (`t`, `q0`, `y2`, `eta1`, `xi1_1`, …).
    pub name: String,
    /// One value per step.
    pub values: Vec<f64>,
}

/// The time series of a run as named columns of equal length.
///
/// Names the plots look for (those of `timeseries.csv`): `t` (s); `q{i}` joint
/// coordinates; `y0`, `y1`, `y2` the output position (m; missing coordinates are 0);
/// `u_cmd{i}` and `u{i}` the commanded and applied inputs; the controller's channels
/// `eta1`, `eta2` (η of (4.11)), `xi1_{j}`, `xi2_{j}` (ξ), `segment` (k* of Algorithm 1,
/// alias `k_star`), `lambda` (λ*, alias `lambda_star`), `iterations`, and optionally
/// `eta2_ref`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TimeSeries {
    /// The columns, in order.
    pub columns: Vec<Column>,
}

impl TimeSeries {
    /// Adds a column.
    pub fn push(&mut self, name: impl Into<String>, values: Vec<f64>) {
        self.columns.push(Column {
            name: name.into(),
            values,
        });
    }

    /// The column called `name`, if any.
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.values.as_slice())
    }

    /// The first of `names` that exists.
    pub fn get_any(&self, names: &[&str]) -> Option<&[f64]> {
        names.iter().find_map(|n| self.get(n))
    }

    /// Columns `prefix0`, `prefix1`, … (or from `first`) as long as they exist.
    pub fn indexed(&self, prefix: &str, first: usize) -> Vec<(&str, &[f64])> {
        let mut out = Vec::new();
        let mut i = first;
        while let Some(c) = self.columns.iter().find(|c| c.name == format!("{prefix}{i}")) {
            out.push((c.name.as_str(), c.values.as_slice()));
            i += 1;
        }
        out
    }

    /// The time column `t`.
    pub fn time(&self) -> Option<&[f64]> {
        self.get("t")
    }

    /// Number of steps (length of the columns).
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }

    /// Whether there is no step.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A joint or an input with its unit and its limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitedChannel {
    /// The column name in the time series (`q0`, `u1`, …).
    pub column: String,
    /// A label for the plot (`waist q1`, …).
    pub label: String,
    /// Unit of the column's values. `rad` is plotted in degrees.
    pub unit: String,
    /// Lower limit (may be −∞).
    pub min: f64,
    /// Upper limit (may be +∞).
    pub max: f64,
    /// A preferred range inside the limits (the x_c bounds of the bias (4.18)), drawn as
    /// a band.
    pub preferred: Option<(f64, f64)>,
}

/// The pose of a mobile base in the plane (Chapter 5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BasePose {
    /// Position x (m).
    pub x: f64,
    /// Position y (m).
    pub y: f64,
    /// Heading θ (rad).
    pub theta: f64,
}

/// The robot at one instant, for the 3D playback and the snapshots of the plots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneFrame {
    /// Time (s).
    pub t: f64,
    /// The arm's stick figure in world coordinates (m): base, joint origins, tool point
    /// (see `pathfollow::system::ArmModel::skeleton`). The same count in every frame.
    pub arm: Vec<[f64; 3]>,
    /// The base pose for mobile manipulators.
    pub base: Option<BasePose>,
    /// A pose output's tool frame: its axes x, y, z (world, unit) at the tool point, the
    /// last of `arm` (from the plant's output log R); None for a position output.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tool: Option<[[f64; 3]; 3]>,
}

/// The per-step scene of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Frames in time order.
    pub frames: Vec<SceneFrame>,
    /// The base's footprint polygon in its own frame (m), x forward; empty for a fixed
    /// base.
    pub footprint: Vec<[f64; 2]>,
}

/// Everything a report shows of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Scenario name (`S3`).
    pub scenario: String,
    /// One-paragraph description.
    pub description: String,
    /// The summary (the SPEC-NOTES §5 measures and whatever else `summary.json` holds).
    pub summary: serde_json::Value,
    /// Every control step.
    pub series: TimeSeries,
    /// The path as a polyline in 3D (m); a planar path has z = 0.
    pub path: Vec<[f64; 3]>,
    /// Whether the path is closed (the polyline's last point joins its first).
    pub path_closed: bool,
    /// Joints with their limits, in order.
    pub joints: Vec<LimitedChannel>,
    /// Inputs with their limits, in order.
    pub inputs: Vec<LimitedChannel>,
    /// The robot per step, if known.
    pub scene: Option<Scene>,
    /// A pose path: how many orientation components of ξ1 the controller holds
    /// (`xi1_3` on; 3, or 2 with a free tool axis); 0 for a position path.
    #[serde(default)]
    pub held_orientation_components: usize,
}

impl RunRecord {
    /// Checks the record's consistency: a time column, columns of equal length, finite
    /// times, named channels present, scene frames of one size.
    pub fn validate(&self) -> Result<(), ReportError> {
        let bad = |m: String| Err(ReportError::Invalid(m));
        let Some(t) = self.series.time() else {
            return bad("the time series has no column `t`".into());
        };
        if t.is_empty() {
            return bad("the time series is empty".into());
        }
        if let Some(c) = self.series.columns.iter().find(|c| c.values.len() != t.len()) {
            return bad(format!(
                "column `{}` has {} values, `t` has {}",
                c.name,
                c.values.len(),
                t.len()
            ));
        }
        if t.iter().any(|v| !v.is_finite()) || t.windows(2).any(|w| w[1] < w[0]) {
            return bad("`t` must be finite and non-decreasing".into());
        }
        for c in self.joints.iter().chain(&self.inputs) {
            if self.series.get(&c.column).is_none() {
                return bad(format!("limited channel `{}` has no column", c.column));
            }
            if c.min.is_nan() || c.max.is_nan() || c.min > c.max {
                return bad(format!("limits of `{}`: [{}, {}]", c.column, c.min, c.max));
            }
        }
        if self.path.iter().flatten().any(|v| !v.is_finite()) {
            return bad("the path has a non-finite point".into());
        }
        if let Some(s) = &self.scene {
            if let Some(f) = s.frames.first() {
                let n = f.arm.len();
                if let Some(g) = s.frames.iter().find(|g| g.arm.len() != n) {
                    return bad(format!(
                        "scene frame at t = {} has {} arm points, the first has {n}",
                        g.t,
                        g.arm.len()
                    ));
                }
            }
            if s.frames.iter().any(|f| !f.t.is_finite()) {
                return bad("a scene frame has a non-finite time".into());
            }
        }
        Ok(())
    }

    /// The output position per step from columns `y0`, `y1`, `y2` (missing ones 0).
    pub fn output_trace(&self) -> Vec<[f64; 3]> {
        let n = self.series.len();
        let cols: Vec<Option<&[f64]>> = (0..3).map(|i| self.series.get(&format!("y{i}"))).collect();
        (0..n)
            .map(|k| {
                let mut p = [0.0; 3];
                for (i, c) in cols.iter().enumerate() {
                    if let Some(c) = c {
                        p[i] = c[k];
                    }
                }
                p
            })
            .collect()
    }
}
