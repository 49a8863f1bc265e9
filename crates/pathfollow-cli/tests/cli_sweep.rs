//! `pathfollow sweep`: a small sweep of S3 with mass and motor-constant ranges completes
//! with a consistent table and summary; interrupted half-way by SIGINT it leaves no table
//! and exits with 130, and the rerun resumes to a table byte-identical to the
//! uninterrupted sweep's; bad requests give clear errors.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const N: usize = 6;

fn sweep_args(out: &Path) -> Vec<String> {
    let mut a: Vec<String> = [
        "sweep",
        "S3",
        "--samples",
        "6",
        "--seed",
        "11",
        "--duration",
        "9",
        "--mass-range",
        "0.7,1.3",
        "--motor-range",
        "0.8,1.2",
        "--out",
    ]
    .map(String::from)
    .to_vec();
    a.push(out.display().to_string());
    a
}

fn pathfollow(args: &[String]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pathfollow"))
        .args(args)
        .output()
        .expect("runs")
}

fn lines(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.matches('\n').count())
}

#[test]
fn a_sweep_completes_and_an_interrupted_one_resumes_to_the_same_table() {
    let tmp = tempfile::tempdir().expect("tempdir");

    // (a) Uninterrupted.
    let full = tmp.path().join("full");
    let out = pathfollow(&sweep_args(&full));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = std::fs::read_to_string(full.join("table.csv")).expect("table.csv");
    let rows: Vec<&str> = table.lines().skip(1).collect();
    assert_eq!(rows.len(), N, "{table}");
    let header: Vec<&str> = table.lines().next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (succ, rms_col, after) = (
        col("success"),
        col("cross_track_rms_after"),
        col("joint_limit_violations_after"),
    );
    let mut successes = 0;
    let mut distinct = std::collections::BTreeSet::new();
    for r in &rows {
        let cells: Vec<&str> = r.split(',').collect();
        let rms: f64 = cells[rms_col].parse().expect("rms");
        let viol: f64 = cells[after].parse().expect("violations");
        let ok = cells[succ] == "true";
        // The stated rule, checked row by row.
        assert_eq!(ok, rms < 0.002 && viol == 0.0, "{r}");
        assert!(rms.is_finite() && rms > 0.0);
        successes += usize::from(ok);
        distinct.insert(cells[rms_col].to_string());
    }
    assert_eq!(distinct.len(), N, "every sample draws another plant: {table}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(full.join("sweep_summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["successes"].as_u64(), Some(successes as u64));
    let rate = summary["success_rate"].as_f64().expect("rate");
    assert!((rate - successes as f64 / N as f64).abs() < 1e-12, "{rate}");
    assert!(
        summary["sweep"]["criterion"]
            .as_str()
            .expect("criterion")
            .contains("below 2 mm"),
        "{summary}"
    );
    assert!(stdout.contains("success rate"), "{stdout}");
    for f in [
        "hist_cross_track_rms_after.png",
        "hist_cross_track_rms_after.svg",
        "hist_cross_track_max_after.png",
        "hist_cross_track_max_after.svg",
    ] {
        assert!(std::fs::metadata(full.join(f)).expect(f).len() > 1000, "{f}");
    }

    // (b) Interrupted by SIGINT once two samples are in, then resumed.
    let cut = tmp.path().join("cut");
    let mut child = Command::new(env!("CARGO_BIN_EXE_pathfollow"))
        .args(sweep_args(&cut))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let log = cut.join("samples.jsonl");
    let start = Instant::now();
    while lines(&log) < 2 {
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no samples after 300 s"
        );
        assert!(
            child.try_wait().expect("wait").is_none(),
            "ended before the interrupt"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(kill.success());
    let out = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("rerun the same command to resume"), "{stderr}");
    let done = lines(&log);
    assert!((2..N).contains(&done), "{done} samples done when interrupted");
    assert!(
        stderr.contains(&format!("interrupted after {done} of {N} samples")),
        "{stderr}"
    );
    assert!(!cut.join("table.csv").exists(), "no table after an interruption");
    assert!(
        !cut.join("sweep_summary.json").exists(),
        "no summary after an interruption"
    );

    let out = pathfollow(&sweep_args(&cut));
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(lines(&log), N, "the rerun adds only the missing samples");
    let resumed = std::fs::read_to_string(cut.join("table.csv")).expect("table.csv");
    assert_eq!(resumed, table, "a resumed sweep ends with the same table");
}

#[test]
fn bad_sweeps_are_explained() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let out = tmp.path().display().to_string();
    let cases: &[(&[&str], &str)] = &[
        (
            &["sweep", "S3", "--samples", "2"],
            "has plant kind `explicit`, not `ranges`",
        ),
        (&["sweep", "S1", "--samples", "2"], "--mass-range LO,HI"),
        (&["sweep", "S9x", "--samples", "2"], "unknown scenario `S9x`"),
        (
            &["sweep", "nowhere.toml", "--samples", "2"],
            "scenario file nowhere.toml not found",
        ),
        (
            &["sweep", "S4", "--samples", "2", "--mass-range", "0.7,1.3"],
            "is an analysis",
        ),
        (
            &["sweep", "S3", "--samples", "2", "--mass-range", "1.3,0.7"],
            "need 0 < LO ≤ HI",
        ),
        (
            &["sweep", "S3", "--samples", "2", "--motor-range", "0.8"],
            "expected LO,HI",
        ),
        (
            &["sweep", "S3", "--samples", "0", "--mass-range", "0.7,1.3"],
            "--samples must be at least 1",
        ),
        (
            &["sweep", "S3", "--samples", "100000000", "--mass-range", "0.7,1.3"],
            "more than the 10000000",
        ),
    ];
    for (args, message) in cases {
        let mut a: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        a.extend(["--out".to_string(), out.clone()]);
        let o = pathfollow(&a);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    // A scenario file with a bad range in [plant] is reported with its key.
    let file = tmp.path().join("bad.toml");
    let s3 = Command::new(env!("CARGO_BIN_EXE_pathfollow"))
        .args(["scenario", "show", "S3"])
        .output()
        .expect("show");
    let text = String::from_utf8_lossy(&s3.stdout).replace(
        "kind = \"explicit\"\n\n[plant.scaling]\nmass = 1.25\ninertia = 1.25\nmotor_gain = 0.85\ndamping = 1.2",
        "kind = \"ranges\"\n\n[plant.scaling]\nmass = [1.3, 0.7]",
    );
    assert!(text.contains("mass = [1.3, 0.7]"), "S3's plant table changed");
    let text = text.replace(
        "[plant.effects]\nviscous = [0.5, 0.5, 0.5, 0.2]   # N·m·s/rad\ncoulomb = [0.5, 1.0, 0.8, 0.3]   # N·m\ndeadband = [1.0, 1.0, 1.0, 1.0]  # % duty cycle\n",
        "",
    );
    std::fs::write(&file, text).expect("write");
    let o = pathfollow(&[
        "sweep".into(),
        file.display().to_string(),
        "--samples".into(),
        "2".into(),
        "--out".into(),
        out,
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(stderr.contains("mass"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
