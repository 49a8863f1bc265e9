//! A run interrupted by SIGINT leaves no complete-looking summary: the old summary.json
//! is gone, no new one is written, a `PARTIAL` marker says why, the exit code is 130.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn sigint_leaves_a_partial_marker_and_no_summary() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().join("out");
    std::fs::create_dir_all(&out).expect("mkdir");
    // A summary from an earlier, complete run.
    std::fs::write(out.join("summary.json"), "{\"old\": true}\n").expect("write");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pathfollow"))
        .args(["run", "S3", "--duration", "2000", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    // Wait until the run has started (the handler is installed before it prints).
    let stderr = child.stderr.take().expect("stderr");
    let mut reader = BufReader::new(stderr);
    let mut line = String::new();
    reader.read_line(&mut line).expect("read");
    assert!(line.contains("running S3"), "unexpected first line: {line}");
    assert!(
        !out.join("summary.json").exists(),
        "the old summary must be removed first"
    );
    std::thread::sleep(Duration::from_millis(300));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if start.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            panic!("the run did not stop within 30 s of SIGINT");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut rest = String::new();
    let _ = std::io::Read::read_to_string(&mut reader, &mut rest);
    assert_eq!(status.code(), Some(130), "exit status {status:?}; stderr: {rest}");
    assert!(
        !out.join("summary.json").exists(),
        "an interrupted run wrote summary.json"
    );
    let marker = std::fs::read_to_string(out.join("PARTIAL")).expect("PARTIAL marker");
    assert!(marker.contains("interrupted by SIGINT at t ="), "{marker}");
    assert!(rest.contains("interrupted at t ="), "{rest}");
    // Nothing half-written remains under a final name or a temporary one.
    for e in std::fs::read_dir(&out).expect("dir").filter_map(Result::ok) {
        let n = e.file_name().to_string_lossy().to_string();
        assert!(!n.ends_with(".partial"), "temporary file left: {n}");
        assert_ne!(
            n, "timeseries.csv",
            "an interrupted run wrote a complete-looking time series"
        );
    }
}
