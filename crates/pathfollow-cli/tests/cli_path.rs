//! `pathfollow path …` end to end: good files give their reports; bad input gives a
//! clear error naming the waypoint, key or file, a non-zero exit code and no output.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pathfollow"))
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/paths")
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run pathfollow")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

/// Runs `path info` on a bad file: must fail with a message containing every needle,
/// and print nothing on stdout.
fn refuses(text: &str, needles: &[&str]) {
    let dir = tempfile::tempdir().expect("tempdir");
    let file = write(dir.path(), "bad.toml", text);
    for cmd in ["info", "sample"] {
        let out = run(&["path", cmd, file.to_str().expect("utf-8")]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "`path {cmd}` accepted:\n{text}");
        assert!(
            out.stdout.is_empty(),
            "`path {cmd}` wrote output on error: {}",
            String::from_utf8_lossy(&out.stdout)
        );
        for n in needles {
            assert!(err.contains(n), "`path {cmd}` error lacks `{n}`: {err}");
        }
        assert!(err.contains("bad.toml"), "error must name the file: {err}");
    }
}

#[test]
fn fewer_than_two_waypoints() {
    refuses(
        "[path]\nkind = \"spline\"\nwaypoints = [[0.0, 0.0, 0.0]]\n",
        &["waypoints", "at least 2", "got 1"],
    );
}

#[test]
fn repeated_consecutive_waypoints() {
    refuses(
        "[path]\nkind = \"spline\"\ndegree = 3\nwaypoints = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [2.0, 1.0]]\n",
        &["waypoints 1 and 2 coincide", "4:"],
    );
}

#[test]
fn non_finite_numbers() {
    refuses(
        "[path]\nkind = \"spline\"\ndegree = 3\nwaypoints = [[0.0, 0.0], [1.0, nan], [2.0, 1.0], [3.0, 0.0]]\n",
        &["waypoint 1, coordinate 1", "not a finite number"],
    );
    refuses(
        "[path]\nkind = \"line\"\nstart = [0.0, inf]\nend = [1.0, 1.0]\n",
        &["path.start", "coordinate 1"],
    );
}

#[test]
fn mixed_dimensions() {
    refuses(
        "[path]\nkind = \"spline\"\ndegree = 3\nwaypoints = [[0.0, 0.0, 0.0], [1.0, 0.0], [2.0, 1.0, 0.0], [3.0, 0.0, 1.0]]\n",
        &["waypoint 1 has 2 coordinates", "R^3"],
    );
}

#[test]
fn even_degree() {
    refuses(
        "[path]\nkind = \"spline\"\ndegree = 4\nwaypoints = [[0.0, 0.0], [1.0, 0.0], [2.0, 1.0], [3.0, 0.0], [4.0, 1.0]]\n",
        &["path.degree", "odd", "4"],
    );
}

#[test]
fn unknown_and_misplaced_keys() {
    refuses(
        "[path]\nkind = \"spline\"\nwaypionts = [[0.0, 0.0], [1.0, 1.0]]\n",
        &["unknown field `waypionts`", "3:1"],
    );
    refuses(
        "[path]\nkind = \"spline\"\nradius = 1.0\nwaypoints = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]\n",
        &["path.radius", "does not apply to kind = \"spline\""],
    );
    refuses("[path]\nkind = \"spiral\"\n", &["unknown variant `spiral`"]);
}

#[test]
fn missing_file() {
    let out = run(&["path", "info", "/nonexistent/dir/path.toml"]);
    assert!(!out.status.success());
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/nonexistent/dir/path.toml: not found") && !err.contains(":0:0"),
        "{err}"
    );
    // "not found" only when the file does not exist: a directory is unreadable.
    let dir = tempfile::tempdir().expect("tempdir");
    let out = run(&["path", "info", dir.path().to_str().expect("utf-8")]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("cannot read") && !err.contains("not found"), "{err}");
}

#[test]
fn info_reports_the_reference_paths() {
    let s3 = examples().join("s3.toml");
    let out = run(&["path", "info", s3.to_str().expect("utf-8"), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["segments"], 14);
    assert_eq!(v["degree"], 5);
    assert_eq!(v["frame"], "Frenet");
    assert!(v["window_squared"]["delta_lambda"].as_f64().expect("Δλ") > 0.0);
    assert!(
        v["safe_speed"].as_f64().expect("speed") > 0.1,
        "S3's 0.1 m/s must be safe at 20 ms"
    );
    let s7 = examples().join("s7.toml");
    let out = run(&["path", "info", s7.to_str().expect("utf-8")]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("Planar") && text.contains("12"), "{text}");
    let ellipse = examples().join("ellipse.toml");
    let out = run(&[
        "path",
        "info",
        ellipse.to_str().expect("utf-8"),
        "--json",
        "--period",
        "0.01",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["period"], 0.01);
}

/// `--n` is bounded by the rows it would write (10⁷), refused before sampling.
#[test]
fn sample_counts_are_bounded() {
    let s3 = examples().join("s3.toml");
    let out = run(&[
        "path",
        "sample",
        s3.to_str().expect("utf-8"),
        "--n",
        "1000000000000",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--n 1000000000000") && err.contains("10000000 rows"),
        "{err}"
    );
    assert!(out.stdout.is_empty(), "nothing on stdout");
}

#[test]
fn sample_prints_full_precision_csv() {
    let s3 = examples().join("s3.toml");
    let out = run(&["path", "sample", s3.to_str().expect("utf-8"), "--n", "5"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    // segment, lambda, s, 3 coordinates, 4 derivative orders × 3, 3 frame vectors × 3, 2 curvatures.
    assert_eq!(header.len(), 3 + 3 + 12 + 9 + 2);
    assert_eq!(&header[..6], &["segment", "lambda", "s", "x0", "x1", "x2"]);
    assert!(
        header.contains(&"d4_2")
            && !header.contains(&"d5_0")
            && header.contains(&"e3_2")
            && header.contains(&"chi2")
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 14 * 5, "closed path: n rows per segment");
    let first: Vec<&str> = rows[0].split(',').collect();
    // 17 significant digits: d.dddddddddddddddde±x.
    let mantissa = first[3].split('e').next().expect("number");
    assert_eq!(
        mantissa.trim_start_matches('-').replace('.', "").len(),
        17,
        "{}",
        first[3]
    );
    let x0: f64 = first[3].parse().expect("float");
    assert!((x0 - 0.45).abs() < 1e-15);
}

#[test]
fn project_finds_the_global_nearest_point() {
    let dir = tempfile::tempdir().expect("tempdir");
    let pts = write(dir.path(), "pts.csv", "x,y,z\n0.45,0.0,0.36\n0.57,0.1,0.3\n");
    let s3 = examples().join("s3.toml");
    let out = run(&[
        "path",
        "project",
        s3.to_str().expect("utf-8"),
        "--points",
        pts.to_str().expect("utf-8"),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows[0], "segment,lambda,s,distance");
    assert_eq!(rows.len(), 3);
    let d: f64 = rows[1]
        .split(',')
        .nth(3)
        .expect("distance")
        .parse()
        .expect("float");
    assert!((d - 0.01).abs() < 2e-3, "1 cm above the crossing: {d}");
    let bad = write(dir.path(), "bad.csv", "0.1,0.2\n");
    let out = run(&[
        "path",
        "project",
        s3.to_str().expect("utf-8"),
        "--points",
        bad.to_str().expect("utf-8"),
    ]);
    assert!(!out.status.success() && out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.csv:1: 2 values but the path is in R^3"));
}

/// `path sample` of a pose path (Panda-glue's [path] and [path.orientation] tables as a
/// path file): the orientation columns — a unit quaternion with w ≥ 0, the rotation matrix
/// it is, the keyframes at the waypoints (the tool's z-axis into the cylinder), and the
/// angular velocity and acceleration per arclength against finite differences of the
/// sampled rotations and rates.
#[test]
fn sample_adds_the_orientation_of_a_pose_path() {
    let shown = run(&["scenario", "show", "Panda-glue"]);
    assert!(shown.status.success());
    let text = String::from_utf8(shown.stdout).expect("utf-8");
    let (a, b) = (
        text.find("\n[path]\n").expect("[path]"),
        text.find("\n[controller]\n").expect("[controller]"),
    );
    let dir = tempfile::tempdir().expect("tempdir");
    let file = write(dir.path(), "bead.toml", &text[a + 1..b]);
    let n = 400;
    let out = run(&[
        "path",
        "sample",
        file.to_str().expect("utf-8"),
        "--n",
        &n.to_string(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = String::from_utf8(out.stdout).expect("utf-8");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().expect("a number")).collect())
        .collect();
    assert_eq!(rows.len(), 28 * n);
    let (qw, r00, om, al, s) = (col("qw"), col("r00"), col("omega0"), col("alpha0"), col("s"));
    let matrix = |r: &[f64]| nalgebra::Matrix3::from_fn(|i, j| r[r00 + 3 * i + j]);
    for (i, r) in rows.iter().enumerate() {
        let q = nalgebra::Quaternion::new(r[qw], r[qw + 1], r[qw + 2], r[qw + 3]);
        assert!((q.norm() - 1.0).abs() < 1e-14 && q.w >= 0.0, "row {i}: {q:?}");
        let from_q = nalgebra::UnitQuaternion::from_quaternion(q)
            .to_rotation_matrix()
            .into_inner();
        assert!(
            (from_q - matrix(r)).amax() < 1e-14,
            "row {i}: the matrix is not the quaternion's"
        );
        if i % n == 0 {
            // A waypoint: φ_k = 0.3 sin(2πk/28), the tool's z-axis −(0, sin φ, cos φ).
            let phi = 0.3 * (2.0 * std::f64::consts::PI * (i / n) as f64 / 28.0).sin();
            let z = matrix(r).column(2).into_owned();
            let expected = -nalgebra::Vector3::new(0.0, phi.sin(), phi.cos());
            assert!((z - expected).amax() < 1e-14, "waypoint {}: z = {z:?}", i / n);
        }
    }
    // Rates per arclength against central differences inside each segment.
    let (mut worst_omega, mut worst_alpha) = (0.0_f64, 0.0_f64);
    for k in 0..28 {
        for j in k * n + 1..(k + 1) * n - 1 {
            let (p, c, f) = (&rows[j - 1], &rows[j], &rows[j + 1]);
            let ds = f[s] - p[s];
            let dr = (matrix(f) - matrix(p)) / ds * matrix(c).transpose();
            let fd = nalgebra::Vector3::new(
                dr[(2, 1)] - dr[(1, 2)],
                dr[(0, 2)] - dr[(2, 0)],
                dr[(1, 0)] - dr[(0, 1)],
            ) / 2.0;
            let omega = nalgebra::Vector3::new(c[om], c[om + 1], c[om + 2]);
            worst_omega = worst_omega.max((fd - omega).amax());
            let fd_alpha = nalgebra::Vector3::from_fn(|i, _| (f[om + i] - p[om + i]) / ds);
            let alpha = nalgebra::Vector3::new(c[al], c[al + 1], c[al + 2]);
            worst_alpha = worst_alpha.max((fd_alpha - alpha).amax());
        }
    }
    println!(
        "pose path sample: ω_s against differences {worst_omega:.2e} rad/m, α_s {worst_alpha:.2e} rad/m²"
    );
    assert!(worst_omega < 1e-4, "ω_s off by {worst_omega}");
    assert!(worst_alpha < 1e-2, "α_s off by {worst_alpha}");
}

#[test]
fn info_on_corner_stops_lists_the_legs_feeds_and_turns_and_sample_refuses_them() {
    let dir = tempfile::tempdir().expect("tempdir");
    write(
        dir.path(),
        "square.nc",
        "G21 G90\nG0 X400 Y-50 Z400\nG1 X500 F3000\nY50 F6000\nX400\nM2\n",
    );
    let file = write(
        dir.path(),
        "stops.toml",
        "[path]\nkind = \"gcode\"\nprogram = \"square.nc\"\ncorners = \"stop\"\n",
    );
    let file = file.to_str().expect("utf-8");
    let out = run(&["path", "info", file]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "polyline with corner stops in R^3, open",
        "legs            3",
        "length          0.300000 m",
        "leg 0           0.100000 m at F 3000 mm/min (0.0500 m/s), then turns 90.00°",
        "leg 2           0.100000 m at F 6000 mm/min (0.1000 m/s)\n",
    ] {
        assert!(text.contains(needle), "lacks `{needle}`:\n{text}");
    }
    let json: serde_json::Value =
        serde_json::from_slice(&run(&["path", "info", file, "--json"]).stdout).expect("json");
    assert_eq!(json["legs"].as_array().map(Vec::len), Some(3));
    assert_eq!(json["legs"][1]["feed"], 0.1);
    assert!(json["legs"][2]["turn"].is_null(), "no turn at an open end");
    // No one path to sample: refused at `corners`, naming the file.
    let out = run(&["path", "sample", file]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && out.stdout.is_empty());
    assert!(
        err.contains("path.corners") && err.contains("stops.toml"),
        "{err}"
    );
}
