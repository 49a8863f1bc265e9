//! `pathfollow run [SCENARIO] [--out DIR]`: the main job.
//!
//! Until the controller lands (issue 4) the built-in S3 runs its geometry stage only: the
//! path, its frame and convexity window, and Algorithm 1 following the output moved
//! along the path at η2_ref = 0.1 m/s with a 20 ms period through the self-crossing (the
//! data of the thesis's Figure 4.10 on a perfect tracker). `summary.json` says so.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use pathfollow::path::file::{CurveByDimension, parse};
use pathfollow::path::projection::project;
use pathfollow::path::{Curve, FramedPath, TubeMap};
use serde::Serialize;

use crate::output::write_atomic;
use crate::path_cmd::{frame_choice, gather_info, sample_csv};

/// The S3 path (SPEC-NOTES §4), built into the binary.
const S3_PATH: &str = include_str!("../../../examples/paths/s3.toml");
/// η2_ref of S3, m/s.
const S3_SPEED: f64 = 0.1;
/// The thesis's control period, s.
const S3_PERIOD: f64 = 0.02;

#[derive(Serialize)]
struct Algorithm1Stats {
    steps: usize,
    laps: f64,
    iterations_mean: f64,
    iterations_max: usize,
    newton_iterations_max: usize,
    segment_switches: usize,
    branch_changes: usize,
    max_distance_to_true_point: f64,
}

#[derive(Serialize)]
struct Summary {
    scenario: &'static str,
    version: &'static str,
    stage: &'static str,
    path: crate::path_cmd::Info,
    algorithm1: Algorithm1Stats,
    complete: bool,
}

/// Runs a scenario and writes its outputs.
pub fn run(scenario: Option<&str>, out: Option<&Path>) -> Result<()> {
    let name = scenario.unwrap_or("S3");
    if name != "S3" {
        bail!(
            "unknown scenario `{name}`: built in so far is S3 (its geometry stage; the controller is issue 4)"
        );
    }
    let dir = out.map_or_else(|| PathBuf::from("out").join(name), Path::to_path_buf);
    let loaded = parse("built-in S3 path", S3_PATH)?;
    let CurveByDimension::P3(curve) = loaded.curve else {
        bail!("the built-in S3 path is not in R^3")
    };
    let path = FramedPath::new(curve, frame_choice(loaded.frame), Default::default())?;
    let info = gather_info(Path::new("built-in S3"), &path, S3_PERIOD);

    // Algorithm 1 on the output moved along two laps of the path.
    let curve = path.curve();
    let mut warm = path.start(&curve.point(0, 0.0));
    let ds = S3_SPEED * S3_PERIOD;
    let steps = (2.0 * path.length() / ds).ceil() as usize;
    let mut trace =
        String::from("t,s,segment,lambda,iterations,newton_iterations,segment_switches,distance\n");
    let (mut sum, mut max, mut newton_max, mut switches, mut branch, mut worst) =
        (0usize, 0, 0, 0, 0, 0.0f64);
    for i in 0..steps {
        let s = i as f64 * ds;
        let (k, lambda) = path.arclength().locate(curve, s);
        let y = curve.point(k, lambda);
        let p = project(curve, &y, &mut warm, path.settings());
        let found = curve.point(p.segment, p.lambda);
        let off = (found - y).norm();
        worst = worst.max(off);
        if off > 1e-6 {
            branch += 1;
        }
        sum += p.iterations;
        max = max.max(p.iterations);
        newton_max = newton_max.max(p.newton_iterations);
        switches += p.segment_switches;
        let _ = writeln!(
            trace,
            "{:.6},{:.16e},{},{:.16e},{},{},{},{:.3e}",
            i as f64 * S3_PERIOD,
            s,
            p.segment,
            p.lambda,
            p.iterations,
            p.newton_iterations,
            p.segment_switches,
            off
        );
    }
    let summary = Summary {
        scenario: "S3",
        version: env!("CARGO_PKG_VERSION"),
        stage: "geometry only: path, frame, convexity window and Algorithm 1 along the path \
                (the controller, plants and simulation of S3 come with issues 3 and 4)",
        path: info,
        algorithm1: Algorithm1Stats {
            steps,
            laps: steps as f64 * ds / path.length(),
            iterations_mean: sum as f64 / steps as f64,
            iterations_max: max,
            newton_iterations_max: newton_max,
            segment_switches: switches,
            branch_changes: branch,
            max_distance_to_true_point: worst,
        },
        complete: true,
    };
    // The summary is written last: its presence means the run completed.
    write_atomic(&dir.join("path.csv"), sample_csv(&path, 20).as_bytes())?;
    write_atomic(&dir.join("algorithm1.csv"), trace.as_bytes())?;
    write_atomic(
        &dir.join("summary.json"),
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )?;
    let a = &summary.algorithm1;
    println!(
        "S3 (geometry stage): {} segments, length {:.4} m, frame {}; Algorithm 1 over {:.1} laps at {} m/s, {} ms: \
         iterations mean {:.2}, max {}; {} segment switches; {} branch changes",
        summary.path.segments,
        summary.path.length,
        summary.path.frame,
        a.laps,
        S3_SPEED,
        S3_PERIOD * 1e3,
        a.iterations_mean,
        a.iterations_max,
        a.segment_switches,
        a.branch_changes
    );
    println!("wrote {}", dir.display());
    Ok(())
}
