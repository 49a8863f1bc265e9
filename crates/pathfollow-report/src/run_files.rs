//! The files of a simulated run, as `pathfollow run` writes them and every other front
//! end (the Python package's `run`, its MuJoCo loop) writes them too: `timeseries.csv`,
//! `path.csv`, `summary.json`, and the folder's manifest of what a run wrote.
//!
//! One writer for all of them, so that a run on any plant produces the same columns in
//! the same format and the same summary, and a folder never mixes two runs: each run
//! lists the files it wrote in the folder's [`MANIFEST`]; the next run into the folder
//! removes them (and only them: a user's own files stay) before it starts.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;

use pathfollow::experiment::Outcome;
use pathfollow::path::any::AnyCurve;
use pathfollow::path::file::{AnyPath, LoadedPath, PathVisitor};
use pathfollow::path::{Curve, FramedPath, MAX_DERIVATIVE, Vector};
use pathfollow::scenario::Scenario;
use pathfollow::scenario::built::Simulation;
use pathfollow::sim::Log;

use crate::from_log::series_from_log;
use crate::{ReportError, atomic};

/// `timeseries.csv`: the columns of [`series_from_log`] (one source for their names),
/// time to 0.1 ms, inputs to 7 significant digits, states, outputs and the controller's
/// channels to 10.
pub fn timeseries_csv(log: &Log) -> String {
    let series = series_from_log(log);
    let is_input = |name: &str| {
        let digits = name.strip_prefix("u_cmd").or_else(|| name.strip_prefix('u'));
        digits.is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
    };
    let mut out = String::new();
    let names: Vec<&str> = series.columns.iter().map(|c| c.name.as_str()).collect();
    out.push_str(&names.join(","));
    out.push('\n');
    for k in 0..log.len() {
        for (i, c) in series.columns.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            let v = c.values[k];
            let _ = match c.name.as_str() {
                "t" => write!(out, "{v:.4}"),
                name if is_input(name) => write!(out, "{v:.6e}"),
                _ => write!(out, "{v:.9e}"),
            };
        }
        out.push('\n');
    }
    out
}

/// `path.csv`: the path sampled `n` times per segment with its derivatives and frame
/// ([`sample_csv`] at the path's dimension).
pub fn path_csv(loaded: &LoadedPath, n: usize) -> String {
    struct Sample(usize);
    impl PathVisitor for Sample {
        type Output = String;
        fn visit<const P: usize>(self, path: &AnyPath<P>) -> String {
            sample_csv(path, self.0)
        }
    }
    loaded.path.visit(Sample(n))
}

/// The path sampled `n` times per segment (and at the end of an open path): segment,
/// λ, arclength s, the point, its derivatives, the frame e_1..e_P and the curvatures χ.
pub fn sample_csv<const P: usize>(path: &FramedPath<P, AnyCurve<P>>, n: usize) -> String {
    sample_pose_csv(path, None, n)
}

/// [`sample_csv`] with, for a pose path, the orientation along it after the curvatures:
/// the unit quaternion `qw, qx, qy, qz` (w ≥ 0), the rotation matrix `r00 … r22` by rows,
/// and the world-frame angular velocity `omega0..2` (rad/m) and acceleration
/// `alpha0..2` (rad/m²) with respect to the arclength s: ω_s = w/‖σ'‖ and
/// dω_s/ds = (w' − w⟨σ',σ''⟩/‖σ'‖²)/‖σ'‖², w = (dR/dλ)Rᵀ the interpolant's own rate.
pub fn sample_pose_csv<const P: usize>(
    path: &FramedPath<P, AnyCurve<P>>,
    orientation: Option<&pathfollow::path::orientation::OrientationPath>,
    n: usize,
) -> String {
    let curve = path.curve();
    let orders = curve.sample_orders().min(MAX_DERIVATIVE);
    let needed = orders.max(path.frame().derivatives_needed()).min(MAX_DERIVATIVE);
    let mut out = String::new();
    let mut header = vec!["segment".to_string(), "lambda".into(), "s".into()];
    header.extend((0..P).map(|i| format!("x{i}")));
    for k in 1..=orders {
        header.extend((0..P).map(|i| format!("d{k}_{i}")));
    }
    for j in 1..=P {
        header.extend((0..P).map(|i| format!("e{j}_{i}")));
    }
    header.extend((1..P).map(|i| format!("chi{i}")));
    if orientation.is_some() {
        header.extend(["qw", "qx", "qy", "qz"].map(String::from));
        header.extend((0..9).map(|i| format!("r{}{}", i / 3, i % 3)));
        header.extend((0..3).map(|i| format!("omega{i}")));
        header.extend((0..3).map(|i| format!("alpha{i}")));
    }
    out.push_str(&header.join(","));
    out.push('\n');
    // Cells are written straight into `out` (no String per cell: 10⁵ segments give
    // millions of them).
    let mut row = |k: usize, lambda: f64| {
        let mut d = [Vector::<P>::zeros(); MAX_DERIVATIVE + 1];
        curve.eval(k, lambda, &mut d[..=needed]);
        let frame = path.frame().eval(curve, k, lambda, &d[..=needed]);
        let _ = write!(
            out,
            "{k},{lambda:.16e},{:.16e}",
            path.arclength().along(curve, k, lambda)
        );
        let cells = d
            .iter()
            .take(orders + 1)
            .chain(frame.e.iter())
            .flat_map(|v| v.iter())
            .chain(frame.curvature.iter().take(P - 1));
        for x in cells {
            let _ = write!(out, ",{x:.16e}");
        }
        if let Some(o) = orientation {
            let jet = o.eval(k, lambda);
            let r = jet.rotation;
            let q = pathfollow::path::so3::quaternion(&r);
            let speed = d[1].norm();
            let (w, w_prime) = (jet.spatial_velocity(), jet.spatial_acceleration());
            let omega = w / speed;
            let alpha = (w_prime - w * (d[1].dot(&d[2]) / (speed * speed))) / (speed * speed);
            let cells = [q.w, q.i, q.j, q.k]
                .into_iter()
                .chain((0..9).map(|i| r[(i / 3, i % 3)]))
                .chain(omega.iter().copied())
                .chain(alpha.iter().copied());
            for x in cells {
                let _ = write!(out, ",{x:.16e}");
            }
        }
        out.push('\n');
    };
    for k in 0..curve.segment_count() {
        let (lo, hi) = curve.domain(k);
        for j in 0..n {
            row(k, lo + (hi - lo) * j as f64 / n as f64);
        }
    }
    if !curve.is_closed() {
        let last = curve.segment_count() - 1;
        row(last, curve.domain(last).1);
    }
    out
}

/// What `summary.json` holds of a simulation's outcome: the §5 measures, the extras, the
/// path length and the number of control steps, with the convergence rule stated.
pub fn simulation_summary(sim: &Simulation, outcome: &Outcome) -> serde_json::Value {
    serde_json::json!({
        "convergence_rule": format!(
            "after convergence = t ≥ {} s (outputs.settle_time of the scenario)",
            sim.measures.settle_time
        ),
        "measures": outcome.measures,
        "extras": outcome.extras,
        "path_length": outcome.path_length,
        "control_steps": outcome.log.len(),
    })
}

/// Adds to a summary what identifies the run: the scenario's name, description, figure,
/// source, the library's version and the whole scenario as run.
pub fn echo_scenario(summary: &mut serde_json::Value, scenario: &Scenario) -> Result<(), ReportError> {
    if let serde_json::Value::Object(map) = summary {
        map.insert("scenario".into(), scenario.name().into());
        map.insert(
            "description".into(),
            scenario.spec.scenario.description.clone().into(),
        );
        map.insert("figure".into(), scenario.spec.scenario.figure.clone().into());
        map.insert("source".into(), scenario.source.clone().into());
        map.insert("version".into(), env!("CARGO_PKG_VERSION").into());
        let spec = serde_json::to_value(&scenario.spec)
            .map_err(|e| ReportError::Invalid(format!("the scenario as JSON: {e}")))?;
        map.insert("spec".into(), spec);
    }
    Ok(())
}

/// The list of the files the last run wrote into its folder, one name per line.
pub const MANIFEST: &str = ".pathfollow-files";

/// What a folder written before manifests existed holds that would look complete.
const UNLISTED: &[&str] = &[
    "summary.json",
    "report.html",
    "PARTIAL",
    "timeseries.csv",
    "path.csv",
    "portrait.csv",
    "compare.csv",
    "compare.json",
];

fn io_error(path: &Path, source: std::io::Error) -> ReportError {
    ReportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Removes what the earlier run wrote into `dir`: the files its manifest lists (plain
/// names only), else the names a run writes; nothing else. A missing `dir` is fine.
pub fn clear_earlier_run(dir: &Path) -> Result<(), ReportError> {
    let manifest = dir.join(MANIFEST);
    let listed = match std::fs::read_to_string(&manifest) {
        Ok(text) => text.lines().map(str::to_string).collect::<Vec<_>>(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(io_error(&manifest, e)),
    };
    let plain = |name: &str| !name.is_empty() && !name.contains(['/', '\\']) && name != "." && name != "..";
    for name in listed
        .iter()
        .map(String::as_str)
        .chain(UNLISTED.iter().copied())
        .filter(|n| plain(n))
        .chain([MANIFEST])
    {
        let file = dir.join(name);
        match std::fs::remove_file(&file) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io_error(&file, e)),
            _ => {}
        }
    }
    Ok(())
}

/// The plain files in `dir` (empty if it does not exist).
pub fn files_in(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
                .filter_map(|e| e.file_name().into_string().ok())
                .collect()
        })
        .unwrap_or_default()
}

/// Records in `dir`'s manifest the files that are there now and were not in `before`
/// (what this run wrote), so that the next run can remove them.
pub fn record_run(dir: &Path, before: &BTreeSet<String>) -> Result<(), ReportError> {
    let written: Vec<String> = files_in(dir)
        .into_iter()
        .filter(|f| !before.contains(f) && f != MANIFEST && !f.starts_with('.'))
        .collect();
    if written.is_empty() {
        return Ok(());
    }
    atomic::write_atomic(&dir.join(MANIFEST), (written.join("\n") + "\n").as_bytes())
}

/// The files a simulation's folder received, in the order written.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WrittenRun {
    /// `timeseries.csv` and `path.csv`, as the scenario's `[outputs]` asks.
    pub data: Vec<&'static str>,
    /// The report, when the scenario has an arm and a path to draw.
    pub report: Option<crate::ReportFiles>,
}

/// Writes a simulation's folder as `pathfollow run` does: `timeseries.csv` and `path.csv`
/// (as `[outputs]` asks), the figures and `report.html`, and last `summary.json` (its
/// presence means the run is complete); `summary` is [`simulation_summary`] with
/// [`echo_scenario`] and whatever the caller adds. Every file is written atomically.
pub fn write_simulation(
    scenario: &Scenario,
    sim: &Simulation,
    outcome: &Outcome,
    summary: &serde_json::Value,
    dir: &Path,
) -> Result<WrittenRun, ReportError> {
    let mut written = write_data(sim, outcome, dir)?;
    written.report = write_figures(scenario, outcome, summary, dir)?;
    write_summary(summary, dir)?;
    Ok(written)
}

/// `timeseries.csv` and `path.csv`, as the scenario's `[outputs]` asks.
pub fn write_data(sim: &Simulation, outcome: &Outcome, dir: &Path) -> Result<WrittenRun, ReportError> {
    let mut written = WrittenRun::default();
    if sim.outputs.timeseries {
        atomic::write_atomic(
            &dir.join("timeseries.csv"),
            timeseries_csv(&outcome.log).as_bytes(),
        )?;
        written.data.push("timeseries.csv");
    }
    if let Some(path) = sim.path.loaded()
        && sim.outputs.path_samples > 0
    {
        atomic::write_atomic(
            &dir.join("path.csv"),
            path_csv(path, sim.outputs.path_samples).as_bytes(),
        )?;
        written.data.push("path.csv");
    }
    Ok(written)
}

/// The figures (PNG, SVG) and `report.html`, or `None` when the scenario has no arm or
/// no path to draw.
pub fn write_figures(
    scenario: &Scenario,
    outcome: &Outcome,
    summary: &serde_json::Value,
    dir: &Path,
) -> Result<Option<crate::ReportFiles>, ReportError> {
    let options = crate::ReportOptions::default();
    let Some(record) = crate::from_scenario::record(scenario, outcome, summary, options.max_frames)? else {
        return Ok(None);
    };
    crate::write_report(&record, dir, &options).map(Some)
}

/// `summary.json`, pretty-printed: written last, its presence means a complete run.
pub fn write_summary(summary: &serde_json::Value, dir: &Path) -> Result<(), ReportError> {
    let text = serde_json::to_string_pretty(summary)
        .map_err(|e| ReportError::Invalid(format!("the summary as JSON: {e}")))?;
    atomic::write_atomic(&dir.join("summary.json"), (text + "\n").as_bytes())
}
