//! The examples run (CI's `cargo test` only builds them): each example's body is its
//! public `run`, included here from its own file, so this runs exactly the example's
//! code, in the test profile, and fails on what makes the example exit non-zero.

#[path = "../examples/panda_torque.rs"]
#[allow(dead_code)] // The example's `main` and the summary's fields it only prints.
mod panda_torque;

#[path = "../examples/ur5_streaming.rs"]
#[allow(dead_code)]
mod ur5_streaming;

#[path = "../examples/project_points.rs"]
#[allow(dead_code)]
mod project_points;

#[test]
fn panda_torque_reaches_the_path_follows_it_and_stops() {
    let s = panda_torque::run().unwrap_or_else(|e| panic!("panda_torque: {e}"));
    assert!(s.reached < s.finished, "{s:?}");
}

#[test]
fn ur5_streaming_reaches_the_path_follows_it_and_stops() {
    let s = ur5_streaming::run().unwrap_or_else(|e| panic!("ur5_streaming: {e}"));
    assert!(s.reached < s.finished, "{s:?}");
}

#[test]
fn project_points_finds_the_synthesized_points_again() {
    let s = project_points::run(&project_points::default_path_file(), None)
        .unwrap_or_else(|e| panic!("project_points: {e}"));
    assert_eq!(s.points, 60);
    // S3 crosses itself: at least one synthesized point near the crossing has its
    // global closest point on the other branch, which the warm start does not take.
    assert!(s.global_elsewhere >= 1, "{s:?}");
}

#[test]
fn project_points_reads_a_points_file() {
    let dir = std::env::temp_dir().join(format!("pathfollow-project-points-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let csv = dir.join("points.csv");
    std::fs::write(&csv, "# x, y, z\n0.45, 0.0, 0.352\n0.54, 0.065, 0.33\n").expect("write");
    let result = project_points::run(&project_points::default_path_file(), Some(&csv));
    std::fs::remove_dir_all(&dir).ok();
    result.unwrap_or_else(|e| panic!("project_points with a file: {e}"));
}
