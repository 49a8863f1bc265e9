//! `pathfollow run [SCENARIO|FILE.toml] [--out DIR] [--duration S]`: the main job.
//!
//! A built-in name (see `pathfollow list`) runs the built-in's embedded scenario file;
//! a path runs that file: both go through `pathfollow::scenario::load` and
//! `pathfollow::scenario::runner`, the same code. A simulation writes `timeseries.csv`
//! (every control step), `path.csv` (the path sampled with its frame), and last
//! `summary.json` (the SPEC-NOTES §5 measures, the scenario echoed, the version); the
//! analyses S4 and S6 write their own files and a `summary.json`. Every file is written
//! under a temporary name and renamed; an old `summary.json` is removed first, so a
//! present `summary.json` means a complete run. SIGINT stops the run at the next control
//! step and leaves a `PARTIAL` marker instead of a summary (exit code 130).

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use anyhow::{Context, Result, anyhow, bail};
use pathfollow::path::FramedPath;
use pathfollow::path::any::AnyCurve;
use pathfollow::path::convexity::{ConvexityTest, path_window};
use pathfollow::path::file::{CurveByDimension, LoadedPath};
use pathfollow::path::projection::ProjectionSettings;
use pathfollow::scenario::load::Scenario;
use pathfollow::scenario::runner::{self, Outcome, RunHooks};
use pathfollow::scenario::spec::AnalysisKind;
use pathfollow::scenario::{ScenarioError, builtin};
use pathfollow::sim::Log;
use pathfollow_report::from_log::series_from_log;

use crate::output::write_atomic;
use crate::path_cmd::{frame_choice, sample_csv};
use crate::resolve::{CANCEL, Interrupted, install_sigint, recheck, resolve};

/// What `run` was asked.
#[derive(Debug, Clone, Default)]
pub struct RunArgs {
    /// A built-in name or a scenario file.
    pub scenario: Option<String>,
    /// Output directory.
    pub out: Option<PathBuf>,
    /// Override of `simulation.duration` (s).
    pub duration: Option<f64>,
}

/// `timeseries.csv`: the columns of [`series_from_log`] (one source for their names),
/// time to 0.1 ms, inputs to 7 significant digits, states, outputs and the controller's
/// channels to 10.
fn timeseries_csv(log: &Log) -> String {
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

fn write_partial(dir: &Path, what: &str) -> Result<()> {
    write_atomic(
        &dir.join("PARTIAL"),
        format!("{what}: the run is incomplete; no summary.json was written\n").as_bytes(),
    )
}

/// Runs a scenario and writes its outputs.
pub fn run(args: &RunArgs) -> Result<()> {
    let (mut scenario, base) = resolve(args.scenario.as_deref())?;
    if let Some(d) = args.duration {
        let Some(sim) = scenario.spec.simulation.as_mut() else {
            bail!(
                "--duration applies to simulations; `{}` is an analysis",
                scenario.spec.scenario.name
            );
        };
        sim.duration = d;
        scenario = recheck(&scenario, base.as_deref(), &format!("--duration {d}"))?;
    }
    let name = scenario.spec.scenario.name.clone();
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&name));
    // A summary from an earlier run must not outlive an interrupted new one.
    for old in ["summary.json", "report.html", "PARTIAL"] {
        match std::fs::remove_file(dir.join(old)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(e).with_context(|| format!("removing the old {}/{old}", dir.display()));
            }
            _ => {}
        }
    }
    install_sigint();
    let (mut summary, outcome) = match scenario.spec.analysis {
        Some(a) => match a.kind {
            AnalysisKind::ConvexityWindow => (run_s4()?, None),
            AnalysisKind::ZeroDynamicsPortrait => (run_s6(&dir)?, None),
        },
        None => simulate(&scenario, &dir)?,
    };
    if CANCEL.load(Ordering::SeqCst) {
        write_partial(&dir, "interrupted by SIGINT")?;
        return Err(Interrupted.into());
    }
    if let serde_json::Value::Object(map) = &mut summary {
        map.insert("scenario".into(), name.clone().into());
        map.insert(
            "description".into(),
            scenario.spec.scenario.description.clone().into(),
        );
        map.insert("figure".into(), scenario.spec.scenario.figure.clone().into());
        map.insert("source".into(), scenario.source.clone().into());
        map.insert("version".into(), env!("CARGO_PKG_VERSION").into());
        map.insert("spec".into(), serde_json::to_value(&scenario.spec)?);
    }
    // The figures and report.html, then the summary last: its presence means the run
    // completed.
    if let Some(outcome) = &outcome
        && let Some(files) = crate::report_out::write(&scenario, outcome, &summary, &dir)?
    {
        say!(
            "wrote {} figures (PNG and SVG) and {}",
            files.plots.len() / 2,
            files.html.display()
        );
    }
    write_atomic(
        &dir.join("summary.json"),
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )?;
    say!("wrote {}/summary.json", dir.display());
    Ok(())
}

fn progress_bar(steps: usize) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(steps as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} steps, {elapsed} (ETA {eta})")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb
}

/// Calls `$body` with `$curve: AnyCurve<P>` for the loaded path's dimension.
macro_rules! with_curve {
    ($loaded:expr, |$curve:ident| $body:expr) => {
        match &$loaded.curve {
            CurveByDimension::P2($curve) => $body,
            CurveByDimension::P3($curve) => $body,
            CurveByDimension::P4($curve) => $body,
            CurveByDimension::P5($curve) => $body,
            CurveByDimension::P6($curve) => $body,
        }
    };
}

fn path_csv(loaded: &LoadedPath, n: usize) -> Result<String> {
    fn one<const P: usize>(c: &AnyCurve<P>, loaded: &LoadedPath, n: usize) -> Result<String> {
        let framed = FramedPath::new(
            c.clone(),
            frame_choice(loaded.frame),
            ProjectionSettings::default(),
        )?;
        Ok(sample_csv(&framed, n))
    }
    with_curve!(loaded, |c| one(c, loaded, n))
}

fn safe_speed(loaded: &LoadedPath, period: f64) -> f64 {
    fn one<const P: usize>(c: &AnyCurve<P>, period: f64) -> f64 {
        path_window(c, ConvexityTest::SquaredDistance, 64).safe_speed(period)
    }
    with_curve!(loaded, |c| one(c, period))
}

fn simulate(scenario: &Scenario, dir: &Path) -> Result<(serde_json::Value, Option<Outcome>)> {
    let name = &scenario.spec.scenario.name;
    let steps = runner::steps(scenario);
    let sim = scenario
        .spec
        .simulation
        .as_ref()
        .context("a simulation scenario has [simulation]")?;
    for w in &scenario.warnings {
        eprintln!("warning: {w}");
    }
    eprintln!(
        "running {name}: {} s of simulated time at a {} s control period ({steps} steps) …",
        sim.duration, sim.period
    );
    let speed = scenario
        .spec
        .controller
        .as_ref()
        .and_then(|c| c.tangential)
        .and_then(|t| match t {
            pathfollow::control::outer::TangentialLaw::SpeedPi { reference, .. } => Some(match reference {
                pathfollow::control::outer::SpeedProfile::Constant { speed }
                | pathfollow::control::outer::SpeedProfile::SmoothStart { speed, .. } => speed,
            }),
            _ => None,
        });
    if let (Some(path), Some(v)) = (&scenario.path, speed) {
        let safe = safe_speed(path, sim.period);
        if v > safe {
            eprintln!(
                "warning: η2_ref = {v} m/s exceeds Algorithm 1's safe speed {safe:.3} m/s at a {} s period (E4)",
                sim.period
            );
        }
    }
    let progress = AtomicUsize::new(0);
    let done = AtomicBool::new(false);
    let pb = progress_bar(steps);
    pb.set_message(name.clone());
    let result = std::thread::scope(|scope| {
        scope.spawn(|| {
            while !done.load(Ordering::Relaxed) {
                pb.set_position(progress.load(Ordering::Relaxed) as u64);
                std::thread::sleep(Duration::from_millis(100));
            }
        });
        let r = runner::run(
            scenario,
            RunHooks {
                progress: Some(&progress),
                cancel: Some(&CANCEL),
            },
        );
        done.store(true, Ordering::Relaxed);
        r
    });
    pb.finish_and_clear();
    let outcome = match result {
        Ok(o) => o,
        Err(ScenarioError::Interrupted { t }) => {
            write_partial(
                dir,
                &format!("interrupted by SIGINT at t = {t:.2} s of {} s", sim.duration),
            )?;
            eprintln!(
                "interrupted at t = {t:.2} s: wrote {}/PARTIAL, no summary.json",
                dir.display()
            );
            return Err(Interrupted.into());
        }
        Err(e) => return Err(e).with_context(|| format!("running {name}")),
    };
    if CANCEL.load(Ordering::SeqCst) {
        return Ok((serde_json::Value::Null, None));
    }
    let outputs = scenario.spec.outputs.clone().unwrap_or_default();
    let mut written = Vec::new();
    if outputs.timeseries {
        write_atomic(
            &dir.join("timeseries.csv"),
            timeseries_csv(&outcome.log).as_bytes(),
        )?;
        written.push("timeseries.csv");
    }
    if let Some(path) = &scenario.path
        && outputs.path_samples > 0
    {
        write_atomic(
            &dir.join("path.csv"),
            path_csv(path, outputs.path_samples)?.as_bytes(),
        )?;
        written.push("path.csv");
    }
    print_summary(name, &outcome);
    if !written.is_empty() {
        say!("wrote {}/{{{}}}", dir.display(), written.join(", "));
    }
    let summary = serde_json::json!({
        "convergence_rule": format!(
            "after convergence = t ≥ {} s (outputs.settle_time of the scenario)",
            outputs.settle_time
        ),
        "measures": outcome.measures,
        "extras": outcome.extras,
        "path_length": outcome.path_length,
        "control_steps": outcome.log.len(),
    });
    Ok((summary, Some(outcome)))
}

fn print_summary(name: &str, o: &Outcome) {
    if let Some(m) = &o.measures {
        // The headline that opens report.html, read from the measures as summary.json
        // holds them (one table for both, pathfollow_report::headline).
        match serde_json::to_value(m) {
            Ok(measures) => {
                let summary =
                    serde_json::Value::Object([("measures".to_string(), measures)].into_iter().collect());
                let rows = pathfollow_report::headline::headline(&summary);
                say!(
                    "{name}:\n{}",
                    pathfollow_report::headline::render_text(&rows, "  ").trim_end()
                );
            }
            Err(e) => eprintln!("warning: {name}: the measures as JSON: {e}"),
        }
    }
    if let Some(p) = &o.extras.position_cross_track {
        say!(
            "{name}: wrist position alone: max {:.2} mm, steady RMS {:.3} mm",
            p.max * 1e3,
            p.rms_after * 1e3
        );
    }
    if let Some(m) = &o.extras.mobile {
        let lap = |f: fn(&pathfollow::scenario::mobile_measures::LapBounds) -> f64| {
            m.per_lap
                .iter()
                .map(|b| format!("{:.3}", f(b)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        say!(
            "{name}: base heading change {:.2} rad; per lap |θ − θ0| max [{}] rad, |γ_b| max [{}], base distance from the path's centre max [{}] m; \
             steering max {:.1}° ({} steps at a stop); {} reversals while the tool moves forward{}, backing {:.1} s; waist within 10° of preferred {:.1} % of steps (median deviation {:.2}°)",
            m.heading_change,
            lap(|b| b.heading),
            lap(|b| b.base_velocity),
            lap(|b| b.base_distance),
            m.steering_max.to_degrees(),
            m.steering_saturated_steps,
            m.reversals,
            reversal_times(&m.reversal_times),
            m.backing_time,
            m.waist_within_10deg * 100.0,
            m.waist_median_deviation.to_degrees()
        );
    }
    if let Some(b) = &o.extras.blocks {
        say!(
            "{name}: x1 → {:.9} (equilibrium {:.9}, error {:.2e}); η1 error {:.2e}",
            b.final_x1,
            b.expected_x1,
            b.x1_error,
            b.eta1_error
        );
    }
}

fn run_s4() -> Result<serde_json::Value> {
    use pathfollow::path::Vector;
    use pathfollow::path::analytic::Ellipse;
    use pathfollow::path::convexity::window_at;
    let ellipse = Ellipse::new(
        Vector::<2>::zeros(),
        Vector::<2>::new(2.0, 0.0),
        Vector::<2>::new(0.0, 1.0),
    )?;
    let thesis = window_at(&ellipse, ConvexityTest::Distance, 0, 0.0);
    let squared = window_at(&ellipse, ConvexityTest::SquaredDistance, 0, 0.0);
    let whole_thesis = path_window(&ellipse, ConvexityTest::Distance, 256);
    let whole = path_window(&ellipse, ConvexityTest::SquaredDistance, 256);
    say!(
        "S4: at λ* = 0, Δλ = {thesis:.4} by (4.7) as printed (thesis: 1.5136), {squared:.4} squared (E4: 2.0358); \
         whole path {:.4} (printed, degenerate where ⟨σ',σ''⟩ ≠ 0) and {:.4} (squared); safe speed at 20 ms {:.2} m/s",
        whole_thesis.delta_lambda,
        whole.delta_lambda,
        whole.safe_speed(0.02)
    );
    Ok(serde_json::json!({
        "window_at_0": { "thesis_4_7": thesis, "squared": squared },
        "whole_path": { "thesis_4_7": whole_thesis, "squared": whole },
        "safe_speed_20ms": whole.safe_speed(0.02),
    }))
}

fn run_s6(dir: &Path) -> Result<serde_json::Value> {
    use pathfollow::scenario::s6;
    let model = s6::S6::new(s6::S6Config::default())?;
    let (lo, hi) = model.zeta1_range();
    let grid = s6::PortraitGrid::uniform((0.92 * lo, 0.92 * hi), 5, (-1.0, 1.0), 3, s6::Elbow::Up, 40.0);
    eprintln!(
        "running S6: {} trajectories of the zero dynamics …",
        grid.zeta1.len() * grid.zeta2.len()
    );
    let portrait = model.phase_portrait(&grid)?;
    let equilibria = model.equilibria(400)?;
    let mut csv = Vec::new();
    s6::write_portrait_csv(&portrait, &mut csv)?;
    write_atomic(&dir.join("portrait.csv"), &csv)?;
    let eq: Vec<String> = equilibria.iter().map(|e| format!("{e:?}")).collect();
    say!(
        "S6: {} trajectories; {} equilibria on the zero-dynamics manifold",
        portrait.len(),
        equilibria.len()
    );
    for e in &eq {
        say!("  {e}");
    }
    say!("wrote {}/portrait.csv", dir.display());
    Ok(serde_json::json!({
        "trajectories": portrait.len(),
        "equilibria": eq,
    }))
}

/// `pathfollow list`: the built-ins, one line each.
pub fn list() -> Result<()> {
    let mut rows = Vec::new();
    for b in builtin::BUILTINS {
        let s = b.load()?;
        let name = if b.name == builtin::DEFAULT {
            format!("{} (default)", b.name)
        } else {
            b.name.to_string()
        };
        rows.push((
            name,
            s.spec.scenario.figure.clone(),
            s.spec.scenario.description.clone(),
        ));
    }
    let w0 = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
    let w1 = rows.iter().map(|r| r.1.chars().count()).max().unwrap_or(0);
    for (n, f, d) in rows {
        let pad0 = w0 - n.chars().count();
        let pad1 = w1 - f.chars().count();
        say!("{n}{}  {f}{}  {d}", " ".repeat(pad0), " ".repeat(pad1));
    }
    Ok(())
}

/// `pathfollow scenario show NAME`: the built-in's file, as `run` accepts it.
pub fn show(name: &str) -> Result<()> {
    let b = builtin::find(name).ok_or_else(|| {
        let list: Vec<&str> = builtin::BUILTINS.iter().map(|b| b.name).collect();
        anyhow!("unknown scenario `{name}`: built in are {}", list.join(", "))
    })?;
    print!("{}", b.text);
    Ok(())
}

/// `pathfollow scenario schema`: the JSON Schema of scenario files.
pub fn schema() -> Result<()> {
    say!(
        "{}",
        serde_json::to_string_pretty(&pathfollow::scenario::spec::json_schema())?
    );
    Ok(())
}

/// " (t = 12.0, 14.1 s)" for the reversal times, the first six; "" without reversals.
fn reversal_times(times: &[f64]) -> String {
    if times.is_empty() {
        return String::new();
    }
    let shown: Vec<String> = times.iter().take(6).map(|t| format!("{t:.1}")).collect();
    let more = if times.len() > 6 { ", …" } else { "" };
    format!(" (t = {}{more} s)", shown.join(", "))
}
