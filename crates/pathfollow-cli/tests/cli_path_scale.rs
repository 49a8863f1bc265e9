//! `pathfollow path …` on long paths, far points and too-low degrees, end to end.
//!
//! The long-path test bounds the wall time generously (a loaded 2-core CI machine must
//! pass it) but meaningfully: before the geometry layer became near-linear, `path info`
//! took ~40 s for 1000 waypoints and grew with their square, so 5000 would have taken
//! about a quarter of an hour; now it takes well under a second in release. The work
//! itself is bounded by counts in `crates/pathfollow/tests/path_scale.rs`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pathfollow"))
        .args(args)
        .output()
        .expect("run pathfollow")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

fn text(out: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The wavy closed loop of the spline bench with `count` waypoints, as a path file.
fn loop_file(count: usize) -> String {
    let mut s = String::from("[path]\nkind = \"spline\"\nclosed = true\nwaypoints = [\n");
    for k in 0..count {
        let t = std::f64::consts::TAU * k as f64 / count as f64;
        let r = 1.0 + 0.2 * (7.0 * t).sin();
        let _ = writeln!(
            s,
            "  [{:.17e}, {:.17e}, {:.17e}],",
            r * t.cos(),
            r * t.sin(),
            0.3 * (5.0 * t).cos()
        );
    }
    s.push_str("]\n");
    s
}

#[test]
fn long_paths_are_inspected_in_bounded_time() {
    let dir = tempfile::tempdir().expect("tempdir");
    let file = write(dir.path(), "loop.toml", &loop_file(5000));
    let file = file.to_str().expect("utf-8");
    let bound = Duration::from_secs(120);

    let start = Instant::now();
    let out = run(&["path", "info", "--json", file]);
    let elapsed = start.elapsed();
    let (stdout, stderr) = text(&out);
    assert!(out.status.success(), "path info failed: {stderr}");
    assert!(elapsed < bound, "path info on 5000 waypoints took {elapsed:?}");
    let info: serde_json::Value = serde_json::from_str(&stdout).expect("json");
    assert_eq!(info["segments"], 5000);
    let window = info["window_squared"]["delta_lambda"].as_f64().expect("Δλ");
    assert!(window > 0.05 && window < 0.2, "Δλ {window}");

    let start = Instant::now();
    let out = run(&["path", "sample", "--n", "2", file]);
    assert!(out.status.success(), "path sample failed: {}", text(&out).1);
    assert!(start.elapsed() < bound);
    assert_eq!(text(&out).0.lines().count(), 1 + 2 * 5000);

    let mut points = String::new();
    for i in 0..200 {
        let t = 0.0314 * i as f64;
        let _ = writeln!(points, "{},{},{}", 1.1 * t.cos(), 1.1 * t.sin(), 0.05);
    }
    let points = write(dir.path(), "points.csv", &points);
    let start = Instant::now();
    let out = run(&[
        "path",
        "project",
        file,
        "--points",
        points.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "path project failed: {}", text(&out).1);
    assert!(start.elapsed() < bound);
    assert_eq!(text(&out).0.lines().count(), 201);
}

#[test]
fn far_points_project_to_finite_numbers_and_overflow_is_an_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let ellipse = write(
        dir.path(),
        "ellipse.toml",
        "[path]\nkind = \"ellipse\"\ncenter = [0.0, 0.0]\nu = [2.0, 0.0]\nw = [0.0, 1.0]\n",
    );
    let points = write(dir.path(), "far.csv", "1e200,0\n-1e200,0\n0,1e300\n3e10,-4e10\n");
    let out = run(&[
        "path",
        "project",
        ellipse.to_str().expect("utf-8"),
        "--points",
        points.to_str().expect("utf-8"),
    ]);
    let (stdout, stderr) = text(&out);
    assert!(out.status.success(), "{stderr}");
    let rows: Vec<Vec<f64>> = stdout
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse::<f64>().expect("number")).collect())
        .collect();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        assert!(r.iter().all(|x| x.is_finite()), "{r:?}");
    }
    // (−1e200, 0) is nearest to the vertex at λ = π, (0, 1e300) to λ = π/2.
    assert!((rows[1][1] - std::f64::consts::PI).abs() < 1e-9, "{:?}", rows[1]);
    assert!(
        (rows[2][1] - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
        "{:?}",
        rows[2]
    );
    assert!((rows[0][3] - 1e200).abs() < 1e185);

    let far_circle = write(
        dir.path(),
        "far_circle.toml",
        "[path]\nkind = \"ellipse\"\ncenter = [-1.5e308, 0.0]\nu = [1.0, 0.0]\nw = [0.0, 1.0]\n",
    );
    let points = write(dir.path(), "overflow.csv", "0,0\n1.5e308,0\n");
    let out = run(&[
        "path",
        "project",
        far_circle.to_str().expect("utf-8"),
        "--points",
        points.to_str().expect("utf-8"),
    ]);
    let (stdout, stderr) = text(&out);
    assert!(
        !out.status.success(),
        "an unrepresentable distance was reported: {stdout}"
    );
    assert!(stdout.is_empty(), "{stdout}");
    assert!(
        stderr.contains("point 2") && stderr.contains("exceeds the largest finite number"),
        "{stderr}"
    );
}

#[test]
fn a_degree_too_low_for_the_tube_is_refused_with_what_is_needed() {
    let dir = tempfile::tempdir().expect("tempdir");
    let file = write(
        dir.path(),
        "linear.toml",
        "[path]\nkind = \"spline\"\ndegree = 1\nwaypoints = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.1], [1.0, 1.0, 0.3], [0.0, 1.0, 0.2]]\n",
    );
    for cmd in ["info", "sample"] {
        let out = run(&["path", cmd, file.to_str().expect("utf-8")]);
        let (stdout, stderr) = text(&out);
        assert!(!out.status.success(), "`path {cmd}` accepted a polyline");
        assert!(stdout.is_empty());
        for needle in ["linear.toml", "spline degree 1", "R^3", "degree ≥ 5"] {
            assert!(
                stderr.contains(needle),
                "`path {cmd}` error lacks `{needle}`: {stderr}"
            );
        }
    }
}
