//! The headless-browser test of report.html: Debian's chromium opens the page from disk
//! (file://) through playwright-core (js/check-report.mjs): no console errors, no network
//! request, the figures present, WebGL working, the 3D view drawing the path and the
//! trace, two slider positions giving different pictures, play and pause working.
//!
//! Needs node, chromium (/usr/bin/chromium or $PATHFOLLOW_CHROMIUM) and `npm ci` in js/.
//! Without them the test prints why and passes, unless PATHFOLLOW_REQUIRE_BROWSER=1
//! (CI), where it fails. Screenshots go to target/tmp/report-browser-*/shots/.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use pathfollow_report::{Figure, ReportOptions, RunRecord, write_report};

fn js_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("js")
}

/// Why the browser check cannot run here, if it cannot.
fn missing() -> Option<String> {
    let chromium = std::env::var("PATHFOLLOW_CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    if !Path::new(&chromium).exists() {
        return Some(format!("no chromium at {chromium} (apt-get install -y chromium)"));
    }
    match Command::new("node").arg("--version").output() {
        Ok(o) if o.status.success() => {}
        _ => return Some("no node on PATH".into()),
    }
    if !js_dir().join("node_modules/playwright-core").exists() {
        return Some(format!(
            "no playwright-core: run `npm ci` in {}",
            js_dir().display()
        ));
    }
    None
}

fn required() -> bool {
    std::env::var("PATHFOLLOW_REQUIRE_BROWSER").is_ok_and(|v| v == "1")
}

fn check(record: &RunRecord, name: &str) -> Option<serde_json::Value> {
    if let Some(why) = missing() {
        assert!(!required(), "PATHFOLLOW_REQUIRE_BROWSER=1 but {why}");
        println!("skipping the headless-browser test of report.html: {why}");
        return None;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("report-browser-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    let shots = dir.join("shots");
    std::fs::create_dir_all(&shots).unwrap();
    let files = write_report(record, &dir, &ReportOptions::default()).unwrap();
    let out = Command::new("node")
        .arg(js_dir().join("check-report.mjs"))
        .arg(&files.html)
        .arg(&shots)
        .current_dir(js_dir())
        .output()
        .expect("node runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "check-report.mjs failed: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = stdout.lines().last().unwrap_or_default();
    let v: serde_json::Value = serde_json::from_str(line)
        .unwrap_or_else(|e| panic!("bad output from check-report.mjs ({e}): {stdout}"));
    println!("{name}: {v}");
    Some(v)
}

fn n(v: &serde_json::Value, path: &str) -> f64 {
    v.pointer(path)
        .and_then(serde_json::Value::as_f64)
        .unwrap_or_else(|| panic!("{path} missing in {v}"))
}

fn assert_report_works(v: &serde_json::Value, record: &RunRecord, frames: usize) {
    assert_eq!(v["errors"], serde_json::json!([]), "console errors");
    assert_eq!(v["external"], serde_json::json!([]), "network requests");
    assert_eq!(v["ready"], true);
    assert_eq!(v["webgl"], true, "WebGL (SwiftShader) unavailable");
    assert_eq!(n(v, "/frames") as usize, frames);
    assert!(n(v, "/summaryRows") >= 3.0);
    let figures = v["figures"].as_array().unwrap();
    let ids: Vec<&str> = figures.iter().map(|f| f["id"].as_str().unwrap()).collect();
    let want: Vec<String> = Figure::ALL
        .iter()
        .filter(|f| f.applies(record))
        .map(|f| format!("fig-{}", f.stem()))
        .collect();
    assert_eq!(ids, want);
    for f in figures {
        assert_eq!(f["svg"], true);
        assert!(n(f, "/lines") > 20.0, "{f}");
        assert!(n(f, "/width") > 300.0, "{f}: not laid out");
    }
    // Not blank, at both slider positions; the slider moves the frame and the clock.
    for at in ["/early", "/late"] {
        assert!(n(v, &format!("{at}/nonWhite")) > 3000.0, "{at}: blank 3D view");
    }
    assert!(n(v, "/late/frame") > n(v, "/early/frame"));
    assert_ne!(v["early"]["time"], v["late"]["time"]);
    // The trace grows with time; the two pictures differ.
    assert!(n(v, "/differentPixels") > 300.0, "slider positions look alike");
    // Hiding the path, the trace or the arm changes the picture: each is drawn, and the
    // trace (drawn up to the slider's time) draws more late than early.
    for at in ["/early", "/late"] {
        for obj in ["path", "arm"] {
            assert!(
                n(v, &format!("{at}/contribution/{obj}")) > 100.0,
                "{at}: {obj} draws nothing"
            );
        }
    }
    assert!(n(v, "/late/contribution/trace") > 100.0, "trace draws nothing");
    assert!(n(v, "/late/contribution/trace") > 2.0 * n(v, "/early/contribution/trace"));
    assert!(n(v, "/early/pathPx") > 20.0, "no pixel in the path's colour");
    // Play advances, pause stops.
    assert_eq!(v["playback"]["playing"], true);
    assert!(n(v, "/playback/advanced") > 5.0);
    assert_eq!(v["playback"]["paused"], true);
}

#[test]
fn report_of_a_real_s3_run_works_in_headless_chromium() {
    let record = common::s3_record(8.0);
    let frames = record.scene.as_ref().unwrap().frames.len();
    if let Some(v) = check(&record, "s3") {
        assert_report_works(&v, &record, frames);
    }
}

#[test]
fn report_of_a_mobile_manipulator_works_in_headless_chromium() {
    let record = common::synthetic_mobile();
    if let Some(v) = check(&record, "mobile") {
        assert_report_works(&v, &record, common::STEPS);
    }
}

/// A pose path (issue 17): the built-in Panda-glue (6 s) as `pathfollow run` writes it —
/// the orientation-error figure among the figures, and the tool's axes drawn in the 3D
/// playback (hiding them changes the picture).
#[test]
fn report_of_a_pose_path_draws_the_tool_frame_in_headless_chromium() {
    let s = pathfollow::scenario::builtin::load("Panda-glue")
        .expect("Panda-glue")
        .edited(|spec| spec.simulation.as_mut().expect("simulation").duration = 6.0)
        .expect("edited");
    let o = pathfollow::experiment::run(&s, Default::default()).expect("Panda-glue runs");
    let summary = serde_json::json!({ "measures": o.measures, "control_steps": o.log.len() });
    let record =
        pathfollow_report::from_scenario::record(&s, &o, &summary, ReportOptions::default().max_frames)
            .expect("record")
            .expect("an arm and a path");
    assert!(Figure::OrientationError.applies(&record));
    assert_eq!(record.held_orientation_components, 2);
    let frames = record.scene.as_ref().expect("a scene").frames.len();
    if let Some(v) = check(&record, "glue") {
        assert_report_works(&v, &record, frames);
        for at in ["/early", "/late"] {
            assert!(
                n(&v, &format!("{at}/contribution/axes")) > 20.0,
                "{at}: the tool's axes draw nothing"
            );
        }
    }
}

/// A real mobile manipulator: the built-in S7 file (12 s) through the scenario runner
/// and `from_scenario::record`, as `pathfollow run S7` writes it: arm and base played
/// back together.
#[test]
fn report_of_a_real_s7_run_works_in_headless_chromium() {
    let s = pathfollow::scenario::builtin::load("S7")
        .expect("S7")
        .edited(|spec| {
            spec.simulation.as_mut().expect("simulation").duration = 12.0;
            spec.outputs.as_mut().expect("outputs").settle_time = 6.0;
        })
        .expect("edited");
    let o = pathfollow::experiment::run(&s, Default::default()).expect("S7 runs");
    let summary = serde_json::json!({
        "measures": o.measures,
        "extras": o.extras,
        "control_steps": o.log.len(),
    });
    let record =
        pathfollow_report::from_scenario::record(&s, &o, &summary, ReportOptions::default().max_frames)
            .expect("record")
            .expect("an arm and a path");
    let scene = record.scene.as_ref().expect("scene");
    assert!(
        scene.frames.iter().all(|f| f.base.is_some()),
        "every frame has the base"
    );
    assert_eq!(scene.footprint.len(), 4, "the base's footprint");
    // The base moves: its first and last snapshots are apart.
    let (a, b) = (
        scene.frames[0].base.expect("base"),
        scene.frames.last().expect("frame").base.expect("base"),
    );
    assert!((a.x - b.x).hypot(a.y - b.y) > 0.2, "{a:?} → {b:?}");
    let frames = scene.frames.len();
    if let Some(v) = check(&record, "s7") {
        assert_report_works(&v, &record, frames);
    }
}
