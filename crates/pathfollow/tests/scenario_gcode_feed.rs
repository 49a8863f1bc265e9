//! A G-code program's feeds as the speed along its path (issue 18, item 2): the torque
//! Panda of `Panda-fast` (its plant with ±20 % inertia, friction and the torque lag)
//! on a 60 mm square whose sides alternate F3000 and F6000 (0.05 and 0.1 m/s), planned
//! with `objective = "feed"`. Measured from the plant's output: the tool's speed in the
//! middle of each side is its move's feed; a feed above what the limits allow is a
//! warning with the speed they allow; the key at fault for a feed objective on a path
//! without feeds, and for a move without a feed.

use std::path::{Path, PathBuf};

use pathfollow::scenario::load::load_file;

/// The square: (x, y) from (470, −30) mm anticlockwise at z = 450 mm, its sides at
/// `slow` (the two along x) and `fast` (the two along y) mm/min.
fn program(slow: f64, fast: f64) -> String {
    format!(
        "(a 60 mm square in front of the Panda)\nG21 G90\nG0 X470 Y-30 Z450\n\
         G1 X530 F{slow}\nY30 F{fast}\nX470 F{slow}\nY-30 F{fast}\nM2\n"
    )
}

/// `Panda-fast`'s file with its path made the program `name` in `dir`, planned on the
/// program's feeds with ±2 mm of smoothing, started on the first side.
fn scenario(dir: &Path, name: &str, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).expect("a temporary folder");
    std::fs::write(dir.join(name), text).expect("the program");
    let builtin = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/panda-fast.toml");
    let src = std::fs::read_to_string(builtin).expect("panda-fast.toml");
    let (start, end) = (
        src.find("[path]").expect("[path]"),
        src.find("[controller]").expect("[controller]"),
    );
    let src = format!(
        "{}[path]\nkind = \"gcode\"\nprogram = \"{name}\"\n\n{}",
        &src[..start],
        &src[end..]
    )
    .replace("objective = \"time_optimal\"", "objective = \"feed\"")
    .replace("smoothing = 0.01 ", "smoothing = 0.002 ")
    .replace("segment = 3\nlambda = 0.0", "segment = 0\nlambda = 0.03");
    assert!(src.contains("objective = \"feed\"") && src.contains("smoothing = 0.002"));
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, src).expect("the scenario");
    file
}

fn temp(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("pathfollow-gcode-feed-{tag}-{}", std::process::id()))
}

/// The plant's tool speed (differences of its output y) in the middle 30 mm of each side
/// after `settle` s: (side along x, samples) for the two x sides and the two y sides.
fn speeds_mid_side(o: &pathfollow::experiment::Outcome, settle: f64) -> (Vec<f64>, Vec<f64>) {
    let log = &o.log;
    let y: Vec<Vec<f64>> = (0..3)
        .map(|i| (0..log.len()).map(|k| log.output(k)[i]).collect())
        .collect();
    let (mut along_x, mut along_y) = (Vec::new(), Vec::new());
    for k in 1..log.len() {
        if log.time[k] < settle {
            continue;
        }
        let d: f64 = (0..3)
            .map(|i| (y[i][k] - y[i][k - 1]).powi(2))
            .sum::<f64>()
            .sqrt();
        let v = d / (log.time[k] - log.time[k - 1]);
        let (x, yy) = (y[0][k], y[1][k]);
        if (yy.abs() - 0.03).abs() < 1e-3 && (x - 0.5).abs() < 0.015 {
            along_x.push(v);
        } else if (x - 0.5).abs() > 0.029 && yy.abs() < 0.015 {
            along_y.push(v);
        }
    }
    (along_x, along_y)
}

/// After `settle` s, from the plant's output: the largest distance from the square's
/// sides (the polyline) and, per corner, the closest the tool came to the corner point.
fn against_the_corners(o: &pathfollow::experiment::Outcome, settle: f64) -> (f64, [f64; 4]) {
    let corners = [[0.47, -0.03], [0.53, -0.03], [0.53, 0.03], [0.47, 0.03]]
        .map(|[x, y]| nalgebra::Vector3::new(x, y, 0.45));
    let log = &o.log;
    let (mut off, mut closest) = (0.0_f64, [f64::INFINITY; 4]);
    for k in 0..log.len() {
        if log.time[k] < settle {
            continue;
        }
        let y = log.output(k);
        let y = nalgebra::Vector3::new(y[0], y[1], y[2]);
        let mut to_polyline = f64::INFINITY;
        for c in 0..4 {
            let (a, b) = (corners[c], corners[(c + 1) % 4]);
            let t = ((y - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            to_polyline = to_polyline.min((y - (a + t * (b - a))).norm());
            closest[c] = closest[c].min((y - a).norm());
        }
        off = off.max(to_polyline);
    }
    (off, closest)
}

#[test]
fn the_tool_runs_each_move_at_its_feed() {
    let dir = temp("run");
    let file = scenario(&dir, "square.nc", &program(3000.0, 6000.0));
    let s = load_file(&file).expect("the scenario loads");
    let o = pathfollow::experiment::run(&s, Default::default()).expect("it runs");
    let m = o.measures.as_ref().expect("measures");
    let plan = o.extras.speed_plan.as_ref().expect("a speed plan");
    let (slow, fast) = speeds_mid_side(&o, m.settle_time);
    let stats = |v: &[f64]| {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (
            v.len(),
            mean,
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(0.0, f64::max),
        )
    };
    println!(
        "F3000 sides: (samples, mean, min, max) {:?} m/s; F6000 sides: {:?} m/s; planned lap {:.4} s; \
         cross-track RMS after {} s {:.4} mm; warnings {:?}",
        stats(&slow),
        stats(&fast),
        plan.traversal_time,
        m.settle_time,
        m.cross_track.rms_after * 1e3,
        plan.warnings
    );
    for (samples, feed) in [(&slow, 0.05), (&fast, 0.1)] {
        assert!(samples.len() > 200, "{} samples mid-side", samples.len());
        let (_, mean, min, max) = stats(samples);
        assert!(
            (mean / feed - 1.0).abs() <= 0.02,
            "mean {mean} m/s at a {feed} m/s feed"
        );
        assert!(
            min >= 0.96 * feed && max <= 1.04 * feed,
            "{min}..{max} m/s at a {feed} m/s feed"
        );
    }
    assert!(plan.warnings.is_empty(), "{:?}", plan.warnings);
    assert!(
        m.cross_track.rms_after <= 0.5e-3,
        "cross-track RMS {} m",
        m.cross_track.rms_after
    );
    assert_eq!(m.joint_limit_violations, 0);
    // The blended corners (default tolerance 1 mm): the tool stays within it of the
    // polyline, and passes each corner point at it (the blend's deviation) give or take
    // the cross-track error.
    let (off, closest) = against_the_corners(&o, m.settle_time);
    println!(
        "from the polyline: at most {:.4} mm; closest to each corner point (mm): {:?}",
        off * 1e3,
        closest.map(|c| (c * 1e6).round() / 1e3)
    );
    assert!(off <= 1e-3, "{off} m from the polyline");
    for (c, d) in closest.iter().enumerate() {
        assert!(
            (d - 1e-3).abs() <= 0.1e-3,
            "corner {c}: passed {d} m from its point"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_feed_the_limits_do_not_allow_is_a_warning_with_the_speed_they_do() {
    // 60 m/min on the y sides: more than the Panda reaches on a 60 mm side between corners.
    let dir = temp("warn");
    let file = scenario(&dir, "square.nc", &program(3000.0, 60000.0));
    let s = load_file(&file).expect("the scenario loads");
    let o = pathfollow::experiment::run(&s, Default::default()).expect("it runs");
    let plan = o.extras.speed_plan.as_ref().expect("a speed plan");
    println!("{:?}", plan.warnings);
    assert_eq!(plan.warnings.len(), 1, "{:?}", plan.warnings);
    let w = &plan.warnings[0];
    assert!(
        w.starts_with("the program's feeds: the limits allow them on") && w.contains(", 1.0000 m/s asked)"),
        "{w}"
    );
    assert!(
        o.extras.warnings.contains(w),
        "the run's warnings carry it: {:?}",
        o.extras.warnings
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_feed_objective_needs_a_program_with_a_feed_on_every_move() {
    let dir = temp("bad");
    // A move before the first F: named by its line.
    let file = scenario(
        &dir,
        "nofeed.nc",
        "G0 X470 Y-30 Z450\nG1 X530\nY30 F600\nX470\nY-30\n",
    );
    let e = load_file(&file).expect_err("a move without a feed");
    println!("{e}");
    assert_eq!(e.key, "path.program", "{e}");
    assert!(e.message.contains("line 2: a move without a feed"), "{e}");
    // A spline path has no feeds.
    let builtin = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/panda-fast.toml");
    let src = std::fs::read_to_string(builtin)
        .expect("panda-fast.toml")
        .replace("objective = \"time_optimal\"", "objective = \"feed\"");
    let file = dir.join("spline.toml");
    std::fs::write(&file, src).expect("the scenario");
    let e = load_file(&file).expect_err("no feeds on a spline");
    println!("{e}");
    assert_eq!(e.key, "controller.speed_plan.objective", "{e}");
    assert!(e.message.contains("G-code"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
