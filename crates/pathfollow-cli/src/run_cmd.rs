//! `pathfollow run [SCENARIO] [--out DIR]`: the main job.
//!
//! Built in: S1, S1-pd, S2, S2-pid, S3 (the default; wrist 0–45°), S3-high, S5, S6 (see
//! [`SCENARIOS`]). Each writes `timeseries.csv` (every control step; S6 writes its phase
//! portrait `portrait.csv` instead), S3 also `path.csv`, and last `summary.json` (the
//! SPEC-NOTES §5 measures, the options, the version); every file is written under a
//! temporary name and renamed, so a present `summary.json` means a complete run.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use pathfollow::path::any::AnyCurve;
use pathfollow::path::convexity::{ConvexityTest, path_window};
use pathfollow::path::frame::FrameChoice;
use pathfollow::path::{FramedPath, TubeMap};
use pathfollow::scenario::s3::{self, S3Options, WristRange};
use pathfollow::sim::Log;
use serde::Serialize;

use crate::output::write_atomic;
use crate::path_cmd::sample_csv;

#[derive(Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    description: &'static str,
    version: &'static str,
    options: &'a S3Options,
    convergence_rule: String,
    measures: &'a pathfollow::sim::metrics::Measures,
    path_length: f64,
    control_steps: usize,
}

fn timeseries_csv(log: &Log) -> String {
    let mut out = String::new();
    let mut header = vec!["t".to_string()];
    header.extend((0..log.dof).map(|i| format!("q{i}")));
    header.extend((0..log.dof).map(|i| format!("qd{i}")));
    header.extend((0..log.output_dim).map(|i| format!("y{i}")));
    header.extend((0..log.input_dim).map(|i| format!("u_cmd{i}")));
    header.extend((0..log.input_dim).map(|i| format!("u{i}")));
    header.extend(log.channels.iter().cloned());
    out.push_str(&header.join(","));
    out.push('\n');
    for k in 0..log.len() {
        let mut cells = vec![format!("{:.4}", log.time[k])];
        let x = log.state(k);
        cells.extend(x[..2 * log.dof].iter().map(|v| format!("{v:.9e}")));
        cells.extend(log.output(k).iter().map(|v| format!("{v:.9e}")));
        cells.extend(log.command(k).iter().map(|v| format!("{v:.6e}")));
        cells.extend(log.input(k).iter().map(|v| format!("{v:.6e}")));
        cells.extend(log.report(k).iter().map(|v| format!("{v:.9e}")));
        let _ = writeln!(out, "{}", cells.join(","));
    }
    out
}

/// The built-in scenarios `run` knows, with a line each.
pub const SCENARIOS: &[(&str, &str)] = &[
    (
        "S1",
        "Fig. 3.2: CPM P = 4 on a vertical circle, robust (3.20), model error",
    ),
    ("S1-pd", "Fig. 3.2: the same with transversal PD alone"),
    (
        "S2",
        "Fig. 3.3: horizontal circle from a large error, robust path following",
    ),
    (
        "S2-pid",
        "Fig. 3.3: the same with independent-joint PID trajectory tracking",
    ),
    (
        "S3",
        "§4.3: CPM P = 3 on the self-intersecting quintic, wrist 0–45° (default)",
    ),
    ("S3-high", "§4.3: the same with the wrist in 45–90°"),
    (
        "S4",
        "Example 2: the ellipse's convexity window Δλ, as printed (4.7) and squared (E4)",
    ),
    (
        "S5",
        "Example 3: two blocks, the redundant state to its mid-limits",
    ),
    (
        "S6",
        "Example 4 / Fig. 4.8: planar 3-DOF arm, zero-dynamics phase portrait",
    ),
];

/// Runs a scenario and writes its outputs.
pub fn run(scenario: Option<&str>, out: Option<&Path>) -> Result<()> {
    let name = scenario.unwrap_or("S3");
    let dir = out.map_or_else(|| PathBuf::from("out").join(name), Path::to_path_buf);
    if !SCENARIOS.iter().any(|(n, _)| *n == name) {
        let list: Vec<&str> = SCENARIOS.iter().map(|(n, _)| *n).collect();
        bail!("unknown scenario `{name}`: built in are {}", list.join(", "));
    }
    // A summary from an earlier run must not outlive an interrupted new one.
    match std::fs::remove_file(dir.join("summary.json")) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(e).with_context(|| format!("removing the old {}/summary.json", dir.display()));
        }
        _ => {}
    }
    match name {
        "S3" => run_s3(name, WristRange::Low, &dir),
        "S3-high" => run_s3(name, WristRange::High, &dir),
        "S1" | "S1-pd" | "S2" | "S2-pid" => run_chapter3(name, &dir),
        "S4" => run_s4(&dir),
        "S5" => run_s5(&dir),
        "S6" => run_s6(&dir),
        other => {
            let list: Vec<&str> = SCENARIOS.iter().map(|(n, _)| *n).collect();
            bail!("unknown scenario `{other}`: built in are {}", list.join(", "))
        }
    }
}

fn write_summary(dir: &Path, summary: &serde_json::Value) -> Result<()> {
    // The summary last: its presence means the run completed.
    write_atomic(
        &dir.join("summary.json"),
        (serde_json::to_string_pretty(summary)? + "\n").as_bytes(),
    )
}

fn run_chapter3(name: &str, dir: &Path) -> Result<()> {
    use pathfollow::scenario::{s1, s2};
    eprintln!("running {name} …");
    let (run, distance) = match name {
        "S1" | "S1-pd" => {
            let v = if name == "S1" {
                s1::S1Variant::Robust
            } else {
                s1::S1Variant::Pd
            };
            (s1::run_s1(v)?, serde_json::Value::Null)
        }
        _ => {
            let v = if name == "S2" {
                s2::S2Variant::PathFollowing
            } else {
                s2::S2Variant::TrajectoryTracking
            };
            let r = s2::run_s2(v)?;
            let d = serde_json::json!({ "initial": r.initial_distance(), "max": r.max_distance() });
            (r.run, d)
        }
    };
    let m = &run.measures;
    println!(
        "{name}: cross-track (R^4) max {:.2} mm, steady RMS {:.2} mm; wrist position steady RMS {:.2} mm",
        m.cross_track.max * 1e3,
        m.cross_track.rms_after * 1e3,
        run.position_cross_track.rms_after * 1e3
    );
    let summary = serde_json::json!({
        "scenario": name,
        "version": env!("CARGO_PKG_VERSION"),
        "convergence_rule": format!("after convergence = t ≥ {} s", m.settle_time),
        "measures": m,
        "position_cross_track": run.position_cross_track,
        "distance": distance,
    });
    write_atomic(&dir.join("timeseries.csv"), timeseries_csv(&run.log).as_bytes())?;
    write_summary(dir, &summary)?;
    println!("wrote {}/{{timeseries.csv, summary.json}}", dir.display());
    Ok(())
}

fn run_s4(dir: &Path) -> Result<()> {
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
    println!(
        "S4: at λ* = 0, Δλ = {thesis:.4} by (4.7) as printed (thesis: 1.5136), {squared:.4} squared (E4: 2.0358); \
         whole path {:.4} (printed, degenerate where ⟨σ',σ''⟩ ≠ 0) and {:.4} (squared); safe speed at 20 ms {:.2} m/s",
        whole_thesis.delta_lambda,
        whole.delta_lambda,
        whole.safe_speed(0.02)
    );
    let summary = serde_json::json!({
        "scenario": "S4",
        "version": env!("CARGO_PKG_VERSION"),
        "window_at_0": { "thesis_4_7": thesis, "squared": squared },
        "whole_path": { "thesis_4_7": whole_thesis, "squared": whole },
        "safe_speed_20ms": whole.safe_speed(0.02),
    });
    write_summary(dir, &summary)?;
    println!("wrote {}/summary.json", dir.display());
    Ok(())
}

fn run_s5(dir: &Path) -> Result<()> {
    use pathfollow::scenario::s5;
    let r = s5::run(&s5::S5Config::default())?;
    println!(
        "S5: x1 → {:.9} (mid-limits {:.9}, error {:.2e}); η1 error {:.2e}",
        r.final_x1, r.expected_x1, r.x1_error, r.eta1_error
    );
    let summary = serde_json::json!({
        "scenario": "S5",
        "version": env!("CARGO_PKG_VERSION"),
        "expected_x1": r.expected_x1,
        "final_x1": r.final_x1,
        "x1_error": r.x1_error,
        "final_eta1": r.final_eta1,
        "eta1_error": r.eta1_error,
    });
    write_atomic(&dir.join("timeseries.csv"), timeseries_csv(&r.log).as_bytes())?;
    write_summary(dir, &summary)?;
    println!("wrote {}/{{timeseries.csv, summary.json}}", dir.display());
    Ok(())
}

fn run_s6(dir: &Path) -> Result<()> {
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
    println!(
        "S6: {} trajectories; {} equilibria on the zero-dynamics manifold",
        portrait.len(),
        equilibria.len()
    );
    for e in &eq {
        println!("  {e}");
    }
    let summary = serde_json::json!({
        "scenario": "S6",
        "version": env!("CARGO_PKG_VERSION"),
        "trajectories": portrait.len(),
        "equilibria": eq,
    });
    write_summary(dir, &summary)?;
    println!("wrote {}/{{portrait.csv, summary.json}}", dir.display());
    Ok(())
}

fn run_s3(name: &str, wrist: WristRange, dir: &Path) -> Result<()> {
    let options = S3Options {
        wrist,
        ..Default::default()
    };
    eprintln!(
        "running {name}: {} s of simulated time at a 20 ms control period …",
        options.duration
    );
    let result = s3::run(options).with_context(|| format!("running {name}"))?;
    let path = s3::path()?;
    let framed = FramedPath::new(
        AnyCurve::Spline(path.curve().clone()),
        FrameChoice::Auto,
        *path.settings(),
    )?;
    let m = &result.measures;
    let summary = Summary {
        scenario: name,
        description: "CPM-like arm, P = 3, closed self-intersecting quintic through 15 waypoints, η2_ref = 0.1 m/s, \
                      20 ms loop, encoders and first-order-difference velocities, plant with model error (thesis §4.3)",
        version: env!("CARGO_PKG_VERSION"),
        options: &result.options,
        convergence_rule: format!(
            "after convergence = t ≥ {} s (the settle time of the scenario)",
            m.settle_time
        ),
        measures: m,
        path_length: path.length(),
        control_steps: result.log.len(),
    };
    let window = path_window(framed.curve(), ConvexityTest::SquaredDistance, 64);
    if s3::SPEED > window.safe_speed(s3::PERIOD) {
        eprintln!(
            "warning: η2_ref = {} m/s exceeds Algorithm 1's safe speed {:.3} m/s at a {} s period (E4)",
            s3::SPEED,
            window.safe_speed(s3::PERIOD),
            s3::PERIOD
        );
    }
    write_atomic(
        &dir.join("timeseries.csv"),
        timeseries_csv(&result.log).as_bytes(),
    )?;
    write_atomic(&dir.join("path.csv"), sample_csv(&framed, 20).as_bytes())?;
    // The summary last: its presence means the run completed.
    write_atomic(
        &dir.join("summary.json"),
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )?;
    println!(
        "{name}: cross-track max {:.2} mm, steady RMS {:.2} mm (t ≥ {} s); speed error RMS {:.4} m/s; laps {:.2}; \
         saturated {:.1} % of steps; Algorithm 1 iterations mean {:.1}, max {}; control step median {:.1} µs",
        m.cross_track.max * 1e3,
        m.cross_track.rms_after * 1e3,
        m.settle_time,
        m.speed_error.map_or(f64::NAN, |s| s.rms_after),
        m.laps,
        m.saturated_fraction * 100.0,
        m.iterations_mean,
        m.iterations_max,
        m.step_time.map_or(f64::NAN, |t| t.median * 1e6)
    );
    println!(
        "wrote {}/{{timeseries.csv, path.csv, summary.json}}",
        dir.display()
    );
    Ok(())
}
