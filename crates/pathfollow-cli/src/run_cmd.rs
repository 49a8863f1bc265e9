//! `pathfollow run [SCENARIO|FILE.toml] [--out DIR] [--duration S]`: the main job.
//!
//! A built-in name (see `pathfollow list`) runs the built-in's embedded scenario file;
//! a path runs that file: both go through `pathfollow::scenario::load` and
//! `pathfollow::experiment::run`, the same code. A simulation writes `timeseries.csv`
//! (every control step), `path.csv` (the path sampled with its frame), and last
//! `summary.json` (the SPEC-NOTES §5 measures, the scenario echoed, the version); the
//! analyses S4 and S6 write their own files and a `summary.json`. Every file is written
//! under a temporary name and renamed; the earlier run's files are removed first, so a
//! present `summary.json` means a complete run. SIGINT stops the run at the next control
//! step and leaves a `PARTIAL` marker instead of a summary (exit code 130).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use anyhow::{Context, Result, anyhow};
use pathfollow::analysis::convexity;
use pathfollow::analysis::zero_dynamics::{PortraitSpec, ZeroDynamicsConfig, portrait, write_portrait_csv};
use pathfollow::experiment::{self, LapBounds, Outcome, RunHooks};
use pathfollow::path::convexity::{ConvexityTest, path_window};
use pathfollow::path::file::{AnyPath, LoadedPath, PathVisitor};
use pathfollow::scenario::built::{Analysis, Content, Simulation};
use pathfollow::scenario::{Scenario, ScenarioError, builtin};
use pathfollow_report::run_files;

use crate::output::{clear_earlier_run, files_in, record_run, write_atomic};
use crate::resolve::{CANCEL, Interrupted, install_sigint, resolve, with_duration};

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

fn write_partial(dir: &Path, what: &str) -> Result<()> {
    write_atomic(
        &dir.join("PARTIAL"),
        format!("{what}: the run is incomplete; no summary.json was written\n").as_bytes(),
    )
}

/// Runs a scenario and writes its outputs.
///
/// The earlier run's files in the output folder are removed first
/// ([`clear_earlier_run`]), as soon as the folder is known (`--out`, or a built-in's
/// name), so that a refused or failed run never leaves them looking like its own; the
/// files this run wrote are recorded for the next ([`record_run`]), whatever its end.
pub fn run(args: &RunArgs) -> Result<()> {
    let named = args.out.clone().or_else(|| {
        let name = args.scenario.as_deref().unwrap_or(builtin::DEFAULT);
        builtin::find(name).map(|b| PathBuf::from("out").join(b.name))
    });
    if let Some(dir) = &named {
        clear_earlier_run(dir)?;
    }
    let scenario = with_duration(resolve(args.scenario.as_deref())?, args.duration)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(scenario.name()));
    if named.as_ref() != Some(&dir) {
        clear_earlier_run(&dir)?;
    }
    let before = files_in(&dir);
    let result = run_into(&scenario, &dir);
    record_run(&dir, &before)?;
    result
}

/// [`run`] once the scenario and its folder are known.
fn run_into(scenario: &Scenario, dir: &Path) -> Result<()> {
    let name = scenario.name().to_string();
    let dir = dir.to_path_buf();
    install_sigint();
    let (mut summary, outcome) = match &scenario.content {
        Content::Analysis(Analysis::ConvexityWindow {
            path,
            period,
            samples,
        }) => (run_s4(&name, path, *period, *samples)?, None),
        Content::Analysis(Analysis::ZeroDynamics { config, portrait }) => {
            (run_s6(&name, config, portrait, &dir)?, None)
        }
        Content::Simulation(sim) => simulate(scenario, sim, &dir)?,
    };
    if CANCEL.load(Ordering::SeqCst) {
        write_partial(&dir, "interrupted by SIGINT")?;
        return Err(Interrupted.into());
    }
    run_files::echo_scenario(&mut summary, scenario)?;
    // The figures and report.html, then the summary last: its presence means the run
    // completed.
    if let Some(outcome) = &outcome
        && let Some(files) = run_files::write_figures(scenario, outcome, &summary, &dir)
            .with_context(|| format!("writing the report into {}", dir.display()))?
    {
        say!(
            "wrote {} figures (PNG and SVG) and {}",
            files.plots.len() / 2,
            files.html.display()
        );
    } else if let Ok(sim) = scenario.simulation()
        && matches!(sim.path, pathfollow::scenario::built::SimPath::Stops(_))
    {
        say!("no figures or report.html: a path with corner stops is not drawn yet");
    }
    run_files::write_summary(&summary, &dir)?;
    say!("wrote {}/summary.json", dir.display());
    Ok(())
}

/// Sets its flag when dropped.
struct SetOnDrop<'a>(&'a AtomicBool);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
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

/// Algorithm 1's safe speed on the path at `period` (E4).
struct SafeSpeed(f64);

impl PathVisitor for SafeSpeed {
    type Output = f64;
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> f64 {
        path_window(path.curve(), ConvexityTest::SquaredDistance, 64).safe_speed(self.0)
    }
}

fn simulate(
    scenario: &Scenario,
    sim: &Simulation,
    dir: &Path,
) -> Result<(serde_json::Value, Option<Outcome>)> {
    let name = scenario.name();
    let steps = sim.steps();
    let period = sim.config.control_period;
    // path.csv's size is known now: refuse it before the run rather than after.
    if let Some(path) = sim.path.loaded()
        && sim.outputs.path_samples > 0
    {
        crate::path_cmd::check_sample_rows(path, sim.outputs.path_samples)
            .map_err(|e| anyhow!("{}: `outputs.path_samples`: {e}", scenario.source))?;
    }
    for w in &sim.warnings {
        eprintln!("warning: {w}");
    }
    eprintln!(
        "running {name}: {} s of simulated time at a {period} s control period ({steps} steps) …",
        sim.duration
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
    if let (Some(path), Some(v)) = (sim.path.loaded(), speed) {
        let safe = path.path.visit(SafeSpeed(period));
        if v > safe {
            eprintln!(
                "warning: η2_ref = {v} m/s exceeds Algorithm 1's safe speed {safe:.3} m/s at a {period} s period (E4)"
            );
        }
    }
    let progress = AtomicUsize::new(0);
    let done = AtomicBool::new(false);
    let pb = progress_bar(steps);
    pb.set_message(name.to_string());
    let result = std::thread::scope(|scope| {
        scope.spawn(|| {
            while !done.load(Ordering::Relaxed) {
                pb.set_position(progress.load(Ordering::Relaxed) as u64);
                std::thread::sleep(Duration::from_millis(100));
            }
        });
        // Ends the progress thread however the run ends, a panic included (the scope
        // would otherwise wait for it for ever).
        let _stop = SetOnDrop(&done);
        experiment::run(
            scenario,
            RunHooks {
                progress: Some(&progress),
                cancel: Some(&CANCEL),
            },
        )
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
    let written = run_files::write_data(sim, &outcome, dir)?;
    print_summary(name, &outcome);
    if !written.data.is_empty() {
        say!("wrote {}/{{{}}}", dir.display(), written.data.join(", "));
    }
    let summary = run_files::simulation_summary(sim, &outcome);
    Ok((summary, Some(outcome)))
}

fn print_summary(name: &str, o: &Outcome) {
    // The plan's warnings come after the run (the scenario's were printed before it).
    for w in o.extras.speed_plan.iter().flat_map(|p| &p.warnings) {
        eprintln!("warning: {name}: {w}");
    }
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
        let lap = |f: fn(&LapBounds) -> f64| {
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

/// The convexity analysis (S4) of `path`.
fn run_s4(name: &str, path: &LoadedPath, period: f64, samples: usize) -> Result<serde_json::Value> {
    let r = convexity::analyse(path, period, samples);
    say!(
        "{name}: at λ* = 0, Δλ = {:.4} by (4.7) as printed, {:.4} squared (E4); whole path {:.4} (printed, \
         degenerate where ⟨σ',σ''⟩ ≠ 0) and {:.4} (squared); safe speed at {} s {:.2} m/s",
        r.window_at_0.thesis_4_7,
        r.window_at_0.squared,
        r.whole_path.thesis_4_7.delta_lambda,
        r.whole_path.squared.delta_lambda,
        r.period,
        r.safe_speed
    );
    Ok(serde_json::to_value(&r)?)
}

/// The zero-dynamics portrait (S6): portrait.csv and the equilibria.
fn run_s6(
    name: &str,
    config: &ZeroDynamicsConfig,
    grid: &PortraitSpec,
    dir: &Path,
) -> Result<serde_json::Value> {
    eprintln!(
        "running {name}: {} trajectories of the zero dynamics …",
        grid.zeta1_count * grid.zeta2_count
    );
    let outcome = portrait(config, grid)?;
    let mut csv = Vec::new();
    write_portrait_csv(&outcome.trajectories, &mut csv)?;
    write_atomic(&dir.join("portrait.csv"), &csv)?;
    let eq: Vec<String> = outcome.equilibria.iter().map(|e| format!("{e:?}")).collect();
    say!(
        "{name}: {} trajectories; {} equilibria on the zero-dynamics manifold",
        outcome.trajectories.len(),
        eq.len()
    );
    for e in &eq {
        say!("  {e}");
    }
    say!("wrote {}/portrait.csv", dir.display());
    Ok(serde_json::json!({
        "trajectories": outcome.trajectories.len(),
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
