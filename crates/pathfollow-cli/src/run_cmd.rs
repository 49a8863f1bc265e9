//! `pathfollow run [SCENARIO] [--out DIR]`: the main job.
//!
//! Built in so far: S3 (the default; wrist range 0–45°) and S3-high (45–90°). Writes
//! `timeseries.csv` (every control step), `path.csv` (the path sampled) and last
//! `summary.json` (SPEC-NOTES §5 measures, the options, the version); every file is
//! written under a temporary name and renamed, so a present `summary.json` means a
//! complete run.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use pathfollow::path::any::AnyCurve;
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

/// Runs a scenario and writes its outputs.
pub fn run(scenario: Option<&str>, out: Option<&Path>) -> Result<()> {
    let name = scenario.unwrap_or("S3");
    let wrist = match name {
        "S3" => WristRange::Low,
        "S3-high" => WristRange::High,
        other => {
            bail!("unknown scenario `{other}`: built in so far are S3 (wrist 0–45°) and S3-high (45–90°)")
        }
    };
    let dir = out.map_or_else(|| PathBuf::from("out").join(name), Path::to_path_buf);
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
