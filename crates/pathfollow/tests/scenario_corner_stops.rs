//! A scenario whose path stops at its corners (issue 18): the built-in `Panda` (torque
//! drives with their 1 ms lag, ±20 % inertia, the friction the model lacks) with its
//! path replaced by a closed 100 mm square with `corners = "stop"`, run as any scenario
//! is (`experiment::run`, the CLI's `run`). From the plant's output in the log: how far
//! the tool passes each corner along the incoming leg (≤ 0.5 mm), the measures against
//! the polyline itself, and η1 the arclength along the whole route (at a turn it falls
//! back by no more than the corner arrival).

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use pathfollow::path::TubeMap;
use pathfollow::scenario::load::load_file;

const SQUARE: [[f64; 3]; 4] = [
    [0.40, -0.05, 0.40],
    [0.50, -0.05, 0.40],
    [0.50, 0.05, 0.40],
    [0.40, 0.05, 0.40],
];

/// The built-in `Panda`'s file with its path made the square with corner stops, in `dir`.
fn scenario(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).expect("a temporary folder");
    let builtin = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/panda.toml");
    let src = std::fs::read_to_string(builtin).expect("panda.toml");
    let (start, end) = (
        src.find("[path]").expect("[path]"),
        src.find("[controller]").expect("[controller]"),
    );
    let waypoints = SQUARE
        .map(|w| format!("[{}, {}, {}]", w[0], w[1], w[2]))
        .join(", ");
    let src = format!(
        "{}[path]\nkind = \"polyline\"\nclosed = true\ncorners = \"stop\"\nwaypoints = [{waypoints}]\n\n{}",
        &src[..start],
        &src[end..]
    );
    let file = dir.join("square.toml");
    std::fs::write(&file, src).expect("the scenario");
    file
}

fn temp(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("pathfollow-scenario-stops-{tag}-{}", std::process::id()))
}

#[test]
fn the_torque_panda_scenario_stops_at_each_corner_of_a_square() {
    let dir = temp("run");
    let s = load_file(&scenario(&dir)).expect("the scenario loads");
    let o = pathfollow::experiment::run(&s, Default::default()).expect("it runs");
    let _ = std::fs::remove_dir_all(&dir);
    let m = o.measures.as_ref().expect("measures");
    let log = &o.log;
    let corners = SQUARE.map(|c| Vector3::new(c[0], c[1], c[2]));
    // Past each corner c along the incoming leg's direction a, while the tool is within
    // 20 mm of it (the first pass only: the route goes round for the whole run).
    let mut past = [f64::NEG_INFINITY; 4];
    let eta1 = log.channel("eta1").expect("eta1");
    let mut fell_back: f64 = 0.0;
    for k in 0..log.len() {
        if k > 0 {
            fell_back = fell_back.max(eta1[k - 1] - eta1[k]);
        }
        if log.time[k] < m.settle_time {
            continue;
        }
        let y = log.output(k);
        let y = Vector3::new(y[0], y[1], y[2]);
        for c in 0..4 {
            let (from, corner) = (corners[(c + 3) % 4], corners[c]);
            let a = (corner - from).normalize();
            if (y - corner).norm() <= 0.02 {
                past[c] = past[c].max((y - corner).dot(&a));
            }
        }
    }
    let turned = past.iter().filter(|p| p.is_finite()).count();
    println!(
        "Panda, square with corner stops: route {:.4} m in {:.1} s, η1 at the end {:.4} m; past each corner \
         (mm): {:?}; cross-track after {} s RMS {:.4} mm, max {:.4} mm; η1 fell back by at most {:.2e} m",
        o.path_length.unwrap_or(f64::NAN),
        log.time.last().copied().unwrap_or(0.0),
        eta1.last().copied().unwrap_or(f64::NAN),
        past.map(|p| (p * 1e6).round() / 1e3),
        m.settle_time,
        m.cross_track.rms_after * 1e3,
        m.cross_track.max_after * 1e3,
        fell_back
    );
    assert!((o.path_length.expect("a length") - 0.4).abs() < 1e-9);
    assert!(turned >= 3, "{turned} corners reached: {past:?}");
    for (c, p) in past.iter().enumerate().filter(|(_, p)| p.is_finite()) {
        assert!(*p <= 0.5e-3, "corner {c}: passed by {p} m");
    }
    assert!(
        m.cross_track.max_after <= 0.5e-3,
        "{} m off the polyline",
        m.cross_track.max_after
    );
    // At a turn the route's η1 goes from the old leg's (the tool at rest within the
    // corner arrival, 0.1 mm, on either side of the corner) to the new leg's at the
    // tool, near its start: it may fall back by that much and a few µm (1.3 µm
    // measured).
    assert!(fell_back <= 1e-4 + 5e-6, "η1 fell back by {fell_back} m");
    assert!(
        eta1.last().copied().unwrap_or(0.0) > 0.25,
        "the route's arclength"
    );
    assert_eq!(m.joint_limit_violations, 0);
}

#[test]
fn bad_corner_stop_scenarios_are_clear_errors_naming_the_key() {
    let dir = temp("bad");
    for (edit, key, says) in [
        (
            ("segment = 0", "segment = 7"),
            "simulation.initial.segment",
            "4 legs",
        ),
        (
            (
                "kind = \"path_following\"",
                "kind = \"path_following\"\ntube = \"level_set\"",
            ),
            "controller.tube",
            "corner stops",
        ),
    ] {
        let file = scenario(&dir);
        let src = std::fs::read_to_string(&file).expect("read");
        assert!(src.contains(edit.0), "{} not in the scenario", edit.0);
        std::fs::write(&file, src.replacen(edit.0, edit.1, 1)).expect("write");
        let err = load_file(&file).expect_err("refused").to_string();
        assert!(err.contains(key) && err.contains(says), "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_embedded_follower_of_a_corner_stop_scenario_has_its_legs() {
    let dir = temp("embed");
    let s = load_file(&scenario(&dir)).expect("the scenario loads");
    let _ = std::fs::remove_dir_all(&dir);
    let follower: pathfollow::embed::TorqueFollower =
        pathfollow::embed::TorqueFollower::from_scenario(&s, &pathfollow::embed::StatusOptions::default())
            .expect("the follower");
    // A closed route goes round for ever; its first leg is 0.1 m.
    assert_eq!(follower.remaining(), f64::INFINITY);
    assert_eq!(follower.legs_done(), 0);
    assert!((follower.controller().path().length() - 0.1).abs() < 1e-12);
}
