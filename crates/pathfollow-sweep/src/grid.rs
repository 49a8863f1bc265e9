//! Grid studies: the Cartesian product of parameter lists (scenarios × transversal poles
//! × mass ranges × motor ranges), each grid point a Monte Carlo sweep of its own — the
//! sweep `pathfollow sweep SCENARIO --transversal-pole A --mass-range LO,HI …` runs, in
//! its own folder `points/NNN-…` of the grid's folder, so that any point can be rerun,
//! resumed or checked by the command line alone.
//!
//! The grid's folder holds `grid.json` (what the grid is: a rerun with other lists is
//! refused), the points' folders, and, once every point is complete, `grid.csv` (one row
//! per point: its parameters, success rate and the cross-track measures),
//! `grid_summary.json` and the heat map `heatmap_success.{png,svg}` (columns: the
//! transversal poles, or else the mass ranges, or else the motor ranges; rows: the
//! combinations of the other lists).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::SweepError;
use crate::engine::{SweepFiles, SweepSummary, remove_stale, write_atomic};
use crate::settings::{DEFAULT_CRITERION_RMS, DEFAULT_SEED, MAX_SAMPLES, SweepSettings, check_counts};

/// The most grid points of one grid study.
pub const MAX_POINTS: usize = 10_000;

/// What a grid study is asked (and `grid.json` holds). An empty list of poles or ranges
/// means the scenario's own (one value, "as the scenario has it").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridSettings {
    /// Built-in names or scenario files, as given.
    pub scenarios: Vec<String>,
    /// Transversal poles a (1/s).
    #[serde(default)]
    pub transversal_poles: Vec<f64>,
    /// Mass (and inertia) factor ranges.
    #[serde(default)]
    pub mass_ranges: Vec<[f64; 2]>,
    /// Motor-constant factor ranges.
    #[serde(default)]
    pub motor_ranges: Vec<[f64; 2]>,
    /// Samples per grid point.
    pub samples: usize,
    /// The seed S of every point's sweep.
    pub seed: u64,
    /// Override of `simulation.duration` (s) for every point.
    pub duration: Option<f64>,
    /// Success threshold on the cross-track RMS after convergence (m).
    pub criterion_rms: f64,
}

/// One point of a grid: a scenario and at most one value of each other list.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GridPoint {
    /// Its index in the grid (scenarios vary slowest, motor ranges fastest).
    pub index: usize,
    /// The scenario as named.
    pub scenario: String,
    /// The transversal pole a (1/s), if the grid has a list of them.
    pub transversal_pole: Option<f64>,
    /// The mass range, if the grid has a list of them.
    pub mass_range: Option<[f64; 2]>,
    /// The motor range, if the grid has a list of them.
    pub motor_range: Option<[f64; 2]>,
}

fn range_text(r: [f64; 2]) -> String {
    format!("{},{}", r[0], r[1])
}

/// A scenario argument as a folder-name piece: its file stem, letters, digits, `-` and `_`.
fn slug(scenario: &str) -> String {
    let stem = Path::new(scenario)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or(scenario);
    let s: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .take(40)
        .collect();
    if s.is_empty() { "scenario".into() } else { s }
}

impl GridPoint {
    /// The point's folder under the grid's `points/`: `NNN-SCENARIO[-aA][-mLO_HI][-kLO_HI]`
    /// (no comma or space, so that it sits unquoted in `grid.csv` and a shell).
    pub fn folder(&self) -> String {
        let mut f = format!("{:03}-{}", self.index, slug(&self.scenario));
        if let Some(a) = self.transversal_pole {
            f.push_str(&format!("-a{a}"));
        }
        if let Some(r) = self.mass_range {
            f.push_str(&format!("-m{}_{}", r[0], r[1]));
        }
        if let Some(r) = self.motor_range {
            f.push_str(&format!("-k{}_{}", r[0], r[1]));
        }
        f
    }

    /// The command-line arguments of the point's sweep after the scenario
    /// (`--transversal-pole 8 --mass-range 0.7,1.3`).
    pub fn flags(&self) -> String {
        let mut f = Vec::new();
        if let Some(a) = self.transversal_pole {
            f.push(format!("--transversal-pole {a}"));
        }
        if let Some(r) = self.mass_range {
            f.push(format!("--mass-range {}", range_text(r)));
        }
        if let Some(r) = self.motor_range {
            f.push(format!("--motor-range {}", range_text(r)));
        }
        f.join(" ")
    }

    /// The point's sweep, for `scenario` loaded from [`GridPoint::scenario`].
    pub fn sweep_settings(
        &self,
        grid: &GridSettings,
        scenario: pathfollow::scenario::Scenario,
    ) -> SweepSettings {
        let mut s = SweepSettings::new(scenario, self.scenario.clone(), grid.samples);
        s.seed = grid.seed;
        s.mass_range = self.mass_range;
        s.motor_range = self.motor_range;
        s.duration = grid.duration;
        s.transversal_pole = self.transversal_pole;
        s.criterion_rms = grid.criterion_rms;
        s
    }
}

impl GridSettings {
    /// `samples` per point over `scenarios`, with the defaults: no other lists, seed
    /// [`DEFAULT_SEED`], criterion [`DEFAULT_CRITERION_RMS`].
    pub fn new(scenarios: Vec<String>, samples: usize) -> Self {
        Self {
            scenarios,
            transversal_poles: Vec::new(),
            mass_ranges: Vec::new(),
            motor_ranges: Vec::new(),
            samples,
            seed: DEFAULT_SEED,
            duration: None,
            criterion_rms: DEFAULT_CRITERION_RMS,
        }
    }

    /// Checks the lists and counts (each point's scenario is checked when its sweep is
    /// prepared).
    pub fn validate(&self) -> Result<(), SweepError> {
        check_counts(self.samples, self.criterion_rms)?;
        if self.scenarios.is_empty() {
            return Err(SweepError::BadGrid("no scenario: give at least one".into()));
        }
        let points = self.point_count();
        if points > MAX_POINTS {
            return Err(SweepError::BadGrid(format!(
                "{points} grid points, more than the {MAX_POINTS} one grid study takes; split it"
            )));
        }
        if points.saturating_mul(self.samples) > MAX_SAMPLES {
            return Err(SweepError::BadGrid(format!(
                "{points} points × {} samples is more than the {MAX_SAMPLES} samples one grid study takes",
                self.samples
            )));
        }
        for a in &self.transversal_poles {
            if !(a.is_finite() && *a > 0.0) {
                return Err(SweepError::BadPole { pole: *a });
            }
        }
        for (flag, list) in [
            ("mass-range", &self.mass_ranges),
            ("motor-range", &self.motor_ranges),
        ] {
            for &[lo, hi] in list {
                if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
                    return Err(SweepError::BadRange { flag, lo, hi });
                }
            }
        }
        let mut seen = std::collections::BTreeSet::new();
        for p in self.points() {
            let what = format!("{} {}", p.scenario, p.flags());
            if !seen.insert(what.clone()) {
                return Err(SweepError::BadGrid(format!(
                    "the grid point `{}` appears twice (a value repeated in a list)",
                    what.trim_end()
                )));
            }
        }
        Ok(())
    }

    fn point_count(&self) -> usize {
        [
            self.scenarios.len(),
            self.transversal_poles.len().max(1),
            self.mass_ranges.len().max(1),
            self.motor_ranges.len().max(1),
        ]
        .iter()
        .fold(1usize, |n, &k| n.saturating_mul(k))
    }

    /// The grid points, scenarios varying slowest and motor ranges fastest.
    pub fn points(&self) -> Vec<GridPoint> {
        fn or_none<T: Copy>(v: &[T]) -> Vec<Option<T>> {
            if v.is_empty() {
                vec![None]
            } else {
                v.iter().copied().map(Some).collect()
            }
        }
        let mut out = Vec::new();
        for scenario in &self.scenarios {
            for &transversal_pole in &or_none(&self.transversal_poles) {
                for &mass_range in &or_none(&self.mass_ranges) {
                    for &motor_range in &or_none(&self.motor_ranges) {
                        out.push(GridPoint {
                            index: out.len(),
                            scenario: scenario.clone(),
                            transversal_pole,
                            mass_range,
                            motor_range,
                        });
                    }
                }
            }
        }
        out
    }

    /// The folder of point `p` in the grid's folder `dir`.
    pub fn point_dir(dir: &Path, p: &GridPoint) -> PathBuf {
        dir.join("points").join(p.folder())
    }
}

/// Starts or resumes the grid in `dir`: writes `grid.json`, or refuses a folder holding
/// another grid, and removes a stale `grid.csv` and `grid_summary.json`.
pub fn start_grid(dir: &Path, grid: &GridSettings) -> Result<(), SweepError> {
    grid.validate()?;
    std::fs::create_dir_all(dir).map_err(SweepError::io("creating", dir))?;
    let path = dir.join("grid.json");
    match std::fs::read_to_string(&path) {
        Ok(text) => {
            let old: GridSettings = serde_json::from_str(&text).map_err(|cause| SweepError::BadHeader {
                path: path.clone(),
                cause,
            })?;
            if &old != grid {
                return Err(SweepError::OtherGrid {
                    dir: dir.to_path_buf(),
                    points: old.point_count(),
                    samples: old.samples,
                });
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let text = serde_json::to_string_pretty(grid).map_err(SweepError::Json)?;
            write_atomic(&path, text.as_bytes())?;
        }
        Err(e) => return Err(SweepError::io("reading", &path)(e)),
    }
    remove_stale(&[dir.join("grid.csv"), dir.join("grid_summary.json")])
}

/// One point's result in `grid_summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct GridPointResult {
    /// The point.
    #[serde(flatten)]
    pub point: GridPoint,
    /// Its folder under `points/`.
    pub folder: String,
    /// Its sweep's summary (`points/…/sweep_summary.json`).
    pub summary: SweepSummary,
}

/// What `grid_summary.json` holds.
#[derive(Debug, Clone, Serialize)]
pub struct GridSummary {
    /// The grid.
    pub grid: GridSettings,
    /// Every point, in grid order.
    pub points: Vec<GridPointResult>,
}

fn read_summary(dir: &Path) -> Result<SweepSummary, SweepError> {
    let path = SweepFiles::new(dir).summary();
    let text = std::fs::read_to_string(&path).map_err(SweepError::io("reading", &path))?;
    serde_json::from_str(&text).map_err(|cause| SweepError::BadHeader { path, cause })
}

fn stat(s: &SweepSummary, measure: &str, pick: fn(&crate::engine::MeasureSummary) -> f64) -> String {
    s.measures
        .get(measure)
        .map_or(String::new(), |m| format!("{:.17e}", pick(m)))
}

/// `grid.csv`: one row per point, its parameters (empty where the grid has no list),
/// samples, successes, success rate, errors and the cross-track RMS after convergence
/// (median, p95, max; m).
pub fn grid_csv(points: &[GridPointResult]) -> String {
    let mut out = String::from(
        "point,scenario,transversal_pole,mass_lo,mass_hi,motor_lo,motor_hi,samples,successes,success_rate,errors,\
         rms_after_median,rms_after_p95,rms_after_max,folder\n",
    );
    let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
    for r in points {
        let p = &r.point;
        let s = &r.summary;
        out.push_str(&format!(
            "{},\"{}\",{},{},{},{},{},{},{},{:.17e},{},{},{},{},{}\n",
            p.index,
            p.scenario.replace('"', "'"),
            opt(p.transversal_pole),
            opt(p.mass_range.map(|r| r[0])),
            opt(p.mass_range.map(|r| r[1])),
            opt(p.motor_range.map(|r| r[0])),
            opt(p.motor_range.map(|r| r[1])),
            s.sweep.samples,
            s.successes,
            s.success_rate,
            s.errors,
            stat(s, "cross_track_rms_after", |m| m.median),
            stat(s, "cross_track_rms_after", |m| m.p95),
            stat(s, "cross_track_rms_after", |m| m.max),
            r.folder,
        ));
    }
    out
}

/// The success-rate heat map of the grid: columns the poles (else the mass ranges, else
/// the motor ranges, else one column), rows the combinations of the other lists.
pub fn heatmap(grid: &GridSettings, points: &[GridPointResult]) -> pathfollow_report::heatmap::Heatmap {
    #[derive(PartialEq)]
    enum Axis {
        Pole,
        Mass,
        Motor,
        None,
    }
    let axis = if !grid.transversal_poles.is_empty() {
        Axis::Pole
    } else if !grid.mass_ranges.is_empty() {
        Axis::Mass
    } else if !grid.motor_ranges.is_empty() {
        Axis::Motor
    } else {
        Axis::None
    };
    let dash = |r: [f64; 2]| format!("{}–{}", r[0], r[1]);
    let (column_label, columns): (&str, Vec<String>) = match axis {
        Axis::Pole => (
            "transversal pole a (1/s)",
            grid.transversal_poles.iter().map(|a| a.to_string()).collect(),
        ),
        Axis::Mass => (
            "mass and inertia factor range",
            grid.mass_ranges.iter().map(|&r| dash(r)).collect(),
        ),
        Axis::Motor => (
            "motor-constant factor range",
            grid.motor_ranges.iter().map(|&r| dash(r)).collect(),
        ),
        Axis::None => ("the scenario's own plant and gains", vec![String::new()]),
    };
    let row_of = |p: &GridPoint| {
        let mut parts = vec![p.scenario.clone()];
        if axis != Axis::Mass
            && let Some(r) = p.mass_range
        {
            parts.push(format!("mass {}", dash(r)));
        }
        if axis != Axis::Motor
            && let Some(r) = p.motor_range
        {
            parts.push(format!("motor {}", dash(r)));
        }
        parts.join(", ")
    };
    let column_of = |p: &GridPoint| match axis {
        Axis::Pole => p.transversal_pole.map(|a| a.to_string()),
        Axis::Mass => p.mass_range.map(dash),
        Axis::Motor => p.motor_range.map(dash),
        Axis::None => Some(String::new()),
    };
    let mut rows: Vec<String> = Vec::new();
    for r in points {
        let label = row_of(&r.point);
        if !rows.contains(&label) {
            rows.push(label);
        }
    }
    let mut values = vec![vec![None; columns.len()]; rows.len()];
    let mut cell_text = vec![vec![String::new(); columns.len()]; rows.len()];
    for r in points {
        let row = rows.iter().position(|l| *l == row_of(&r.point));
        let col = column_of(&r.point).and_then(|c| columns.iter().position(|x| *x == c));
        if let (Some(i), Some(j)) = (row, col) {
            values[i][j] = Some(r.summary.success_rate);
            cell_text[i][j] = format!(
                "{:.0} % ({}/{})",
                100.0 * r.summary.success_rate,
                r.summary.successes,
                r.summary.sweep.samples
            );
        }
    }
    pathfollow_report::heatmap::Heatmap {
        title: format!(
            "success rate ({} samples a point; RMS after convergence < {} mm)",
            grid.samples,
            grid.criterion_rms * 1e3
        ),
        column_label: column_label.into(),
        columns,
        rows,
        values,
        cell_text,
    }
}

/// Writes `grid.csv`, `grid_summary.json` and `heatmap_success.{png,svg}` into the grid's
/// folder `dir` from its points' `sweep_summary.json` (refusing a grid with a point not
/// yet complete). Returns the summary.
pub fn write_grid(dir: &Path, grid: &GridSettings) -> Result<GridSummary, SweepError> {
    let mut points = Vec::new();
    for p in grid.points() {
        let folder = p.folder();
        let summary = read_summary(&GridSettings::point_dir(dir, &p)).map_err(|e| match e {
            SweepError::Io { cause, .. } if cause.kind() == std::io::ErrorKind::NotFound => {
                SweepError::Incomplete(format!("grid point {folder} has no sweep_summary.json yet"))
            }
            e => e,
        })?;
        points.push(GridPointResult {
            point: p,
            folder,
            summary,
        });
    }
    write_atomic(&dir.join("grid.csv"), grid_csv(&points).as_bytes())?;
    let summary = GridSummary {
        grid: grid.clone(),
        points,
    };
    let text = serde_json::to_string_pretty(&summary).map_err(SweepError::Json)?;
    write_atomic(&dir.join("grid_summary.json"), text.as_bytes())?;
    pathfollow_report::heatmap::write(&heatmap(grid, &summary.points), dir, "heatmap_success").map_err(
        |cause| SweepError::Write {
            path: dir.join("heatmap_success.png"),
            cause,
        },
    )?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> GridSettings {
        let mut g = GridSettings::new(vec!["S3".into(), "dir/my scenario.toml".into()], 4);
        g.transversal_poles = vec![8.0, 12.0];
        g.mass_ranges = vec![[0.7, 1.3], [0.5, 1.5]];
        g
    }

    #[test]
    fn the_points_are_the_cartesian_product_in_order() {
        let points = grid().points();
        assert_eq!(points.len(), 8);
        assert_eq!(points[0].folder(), "000-S3-a8-m0.7_1.3");
        assert_eq!(points[1].flags(), "--transversal-pole 8 --mass-range 0.5,1.5");
        assert_eq!(points[2].transversal_pole, Some(12.0));
        assert_eq!(points[7].folder(), "007-my_scenario-a12-m0.5_1.5");
        assert!(points.iter().all(|p| p.motor_range.is_none()));
        let one = GridSettings::new(vec!["S3".into()], 4);
        assert_eq!(
            one.points().len(),
            1,
            "no lists: one point, the scenario as it is"
        );
    }

    #[test]
    fn bad_grids_are_explained() {
        let cases: Vec<(GridSettings, &str)> = vec![
            (
                GridSettings {
                    scenarios: vec![],
                    ..grid()
                },
                "no scenario",
            ),
            (
                GridSettings {
                    transversal_poles: vec![8.0, -1.0],
                    ..grid()
                },
                "--transversal-pole -1",
            ),
            (
                GridSettings {
                    mass_ranges: vec![[1.3, 0.7]],
                    ..grid()
                },
                "--mass-range 1.3,0.7",
            ),
            (
                GridSettings {
                    transversal_poles: vec![8.0, 8.0],
                    ..grid()
                },
                "appears twice",
            ),
            (
                GridSettings { samples: 0, ..grid() },
                "--samples must be at least 1",
            ),
            (
                GridSettings {
                    transversal_poles: (1..=3000).map(f64::from).collect(),
                    ..grid()
                },
                "more than the 10000",
            ),
            (
                GridSettings {
                    samples: 2_000_000,
                    ..grid()
                },
                "samples one grid study takes",
            ),
        ];
        for (g, message) in cases {
            let err = g.validate().expect_err(message);
            assert!(err.to_string().contains(message), "{message}: {err}");
        }
    }

    #[test]
    fn another_grids_folder_is_refused_and_an_incomplete_grid_is_not_written() {
        let dir = tempfile::tempdir().expect("temp dir");
        let g = grid();
        start_grid(dir.path(), &g).expect("starts");
        start_grid(dir.path(), &g).expect("resumes");
        let other = GridSettings { samples: 5, ..grid() };
        let err = start_grid(dir.path(), &other).expect_err("another grid");
        assert!(
            err.to_string()
                .contains("holds another grid study (8 points of 4 samples)"),
            "{err}"
        );
        let err = write_grid(dir.path(), &g).expect_err("no point done");
        assert!(
            err.to_string()
                .contains("grid point 000-S3-a8-m0.7_1.3 has no sweep_summary.json yet"),
            "{err}"
        );
        assert!(!dir.path().join("grid.csv").exists());
    }
}
