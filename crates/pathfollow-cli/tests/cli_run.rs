//! `pathfollow run`: the main job writes its files, the summary last and complete.

use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pathfollow"))
        .args(args)
        .output()
        .expect("run pathfollow")
}

#[test]
fn the_default_run_is_s3_and_writes_a_complete_summary() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("s3");
    let o = run(&["run", "--out", out.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["timeseries.csv", "path.csv", "summary.json"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .expect("dir")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left behind");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("read"))
            .expect("JSON");
    assert_eq!(v["scenario"], "S3");
    let rms = v["measures"]["cross_track"]["rms_after"].as_f64().expect("rms");
    assert!(rms > 0.0 && rms < 2e-3, "steady RMS {rms}");
    let rows = std::fs::read_to_string(out.join("timeseries.csv"))
        .expect("read")
        .lines()
        .count();
    assert_eq!(rows, 1 + 1500, "30 s at 20 ms, plus the header");
}

#[test]
fn other_scenarios_run_and_unknown_ones_are_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("s5");
    let o = run(&["run", "S5", "--out", out.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("read"))
            .expect("JSON");
    // The two blocks' figures are the run's extras (the generic runner's summary).
    assert!(v["extras"]["blocks"]["x1_error"].as_f64().expect("error") < 1e-6);
    let s4 = dir.path().join("s4");
    let o = run(&["run", "S4", "--out", s4.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(s4.join("summary.json")).expect("read")).expect("JSON");
    assert!((v["window_at_0"]["thesis_4_7"].as_f64().expect("Δλ") - 1.5136).abs() < 1e-4);
    assert!((v["window_at_0"]["squared"].as_f64().expect("Δλ") - 2.0358).abs() < 1e-4);
    let bad = dir.path().join("bad");
    let o = run(&["run", "S42", "--out", bad.to_str().expect("utf-8")]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown scenario `S42`"));
    assert!(!bad.exists(), "nothing written for an unknown scenario");
}

/// `pathfollow run S4 | head -1`: the reader closes the pipe after the first line; the
/// run still ends normally and writes all its files (it used to panic in `println!`).
#[test]
fn a_closed_stdout_does_not_stop_the_run() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("s4");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pathfollow"))
        .args(["run", "S4", "--out", out.to_str().expect("utf-8")])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("first line");
    // The reader is dropped here: the pipe is closed while the run goes on.
    let o = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{first}{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.join("summary.json").is_file(), "summary.json missing");
}

/// A folder never mixes two runs: a run removes the earlier run's files (those its
/// `.pathfollow-files` lists) before it starts, also when it is then refused, so that a
/// refused or failed run leaves nothing complete-looking behind; the user's own files in
/// the folder stay.
#[test]
fn a_refused_run_leaves_no_earlier_output_and_keeps_the_users_files() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("runs");
    let out_arg = out.to_str().expect("utf-8");
    let o = run(&["run", "S1", "--duration", "6", "--out", out_arg]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let names = |d: &std::path::Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .expect("dir")
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let first = names(&out);
    assert!(
        first.contains(&"summary.json".to_string()) && first.contains(&".pathfollow-files".to_string()),
        "{first:?}"
    );
    std::fs::write(out.join("notes.txt"), "mine").expect("write");
    // A scenario file with a typo, run into the same folder.
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[scenario]\nname = \"x\"\n[simulation]\nduraton = 1.0\n").expect("write");
    let o = run(&["run", bad.to_str().expect("utf-8"), "--out", out_arg]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        names(&out),
        vec!["notes.txt".to_string()],
        "only the user's file is left"
    );
    // An analysis after a simulation: none of the simulation's files remain.
    let o = run(&["run", "S1", "--duration", "6", "--out", out_arg]);
    assert!(o.status.success());
    let o = run(&["run", "S4", "--out", out_arg]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        names(&out),
        vec![".pathfollow-files", "notes.txt", "summary.json"],
        "S4's files only"
    );
}

#[test]
fn a_scenario_with_corner_stops_runs_and_says_it_draws_no_figures() {
    // The built-in Panda with its path made a square with corner stops, 4 s.
    let builtin = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../pathfollow/scenarios/panda.toml");
    let src = std::fs::read_to_string(builtin).expect("panda.toml");
    let (start, end) = (
        src.find("[path]").expect("[path]"),
        src.find("[controller]").expect("[controller]"),
    );
    let src = format!(
        "{}[path]\nkind = \"polyline\"\nclosed = true\ncorners = \"stop\"\n\
         waypoints = [[0.4, -0.05, 0.4], [0.5, -0.05, 0.4], [0.5, 0.05, 0.4], [0.4, 0.05, 0.4]]\n\n{}",
        &src[..start],
        &src[end..]
    )
    .replace("duration = 12.0", "duration = 4.0");
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("square.toml");
    std::fs::write(&file, src).expect("write");
    let out = dir.path().join("out");
    let o = run(&[
        "run",
        file.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("corner stops is not drawn yet"), "{stdout}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("read"))
            .expect("JSON");
    let m = &v["measures"];
    assert!(
        m["speed_error"].is_null(),
        "no constant speed to hold: {}",
        m["speed_error"]
    );
    let max = m["cross_track"]["max_after"].as_f64().expect("max");
    assert!(
        max > 0.0 && max < 0.5e-3,
        "cross-track max after settling {max} m"
    );
    assert!(out.join("timeseries.csv").is_file());
}
