//! Scenario files end to end: every built-in round-trips (`scenario show` → file →
//! `run` gives the same summary and time series as running the built-in), `list` names
//! every built-in with its figure, `scenario schema` is a JSON Schema of the file format,
//! and a scenario may take its path from a path file relative to itself.

use std::path::Path;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pathfollow"))
        .args(args)
        .output()
        .expect("run pathfollow")
}

fn ok(args: &[&str]) -> Output {
    let o = run(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

const BUILTINS: &[&str] = &[
    "S1",
    "S1-pd",
    "S2",
    "S2-pid",
    "S3",
    "S3-high",
    "S4",
    "S5",
    "S6",
    "S7",
    "S7-rho0",
    "S7-error",
    "S8",
    "S8-error",
    "S9-90",
    "S9-160",
    "Panda",
    "Panda-reach",
    "Panda-voltage",
    "Panda-osc",
    "Panda-fast",
    "Panda-glue",
    "UR5",
    "UR5-voltage",
    "UR5-velocity",
    "UR5-glue",
    "Kinova",
    "UR5-husky",
];

/// A mobile manipulator among the built-ins (Chapter 5): its file has a `[vehicle]`.
fn is_mobile(name: &str) -> bool {
    pathfollow::scenario::builtin::find(name).is_some_and(|b| b.text.contains("\n[vehicle]\n"))
}

fn summary(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary.json"))
            .expect("JSON");
    // Where it came from differs by design; the wall-clock step times are not a result.
    let map = v.as_object_mut().expect("object");
    assert!(map.remove("source").is_some());
    if let Some(m) = map.get_mut("measures").and_then(|m| m.as_object_mut()) {
        assert!(m.remove("step_time").is_some(), "measures carry step_time");
    }
    v
}

#[test]
fn every_builtin_round_trips_through_its_shown_file() {
    assert!(is_mobile("S7") && !is_mobile("S3"), "the [vehicle] test");
    let tmp = tempfile::tempdir().expect("tempdir");
    for name in BUILTINS {
        // Panda-fast plans its speed on pilot laps of the model before any run (minutes in
        // the debug build, whatever the duration); tests/scenario_panda_fast.rs runs it.
        if *name == "Panda-fast" {
            continue;
        }
        let shown = ok(&["scenario", "show", name]).stdout;
        let file = tmp.path().join(format!("{name}.toml"));
        std::fs::write(&file, &shown).expect("write");
        let (a, b) = (
            tmp.path().join(format!("{name}-builtin")),
            tmp.path().join(format!("{name}-file")),
        );
        let analysis = matches!(*name, "S4" | "S6");
        // Short runs keep the test fast; S1/S2 settle at 5/6 s, S3 at 8 s, S5 at 20 s,
        // S7-S9 and UR5-husky at 20 s, the URDF arms (1–2 ms periods) at 3 s.
        let duration = match *name {
            "S5" => "21",
            n if n.starts_with("Panda")
                || n.starts_with("UR5-v")
                || n == "UR5"
                || n == "UR5-glue"
                || n == "Kinova" =>
            {
                "4"
            }
            n if is_mobile(n) => "22",
            _ => "10",
        };
        let mut args_a = vec!["run", name, "--out", a.to_str().expect("utf-8")];
        let file_arg = file.to_str().expect("utf-8");
        let mut args_b = vec!["run", file_arg, "--out", b.to_str().expect("utf-8")];
        if !analysis {
            args_a.extend(["--duration", duration]);
            args_b.extend(["--duration", duration]);
        }
        ok(&args_a);
        ok(&args_b);
        let (sa, sb) = (summary(&a), summary(&b));
        assert_eq!(sa, sb, "{name}: the built-in and its shown file differ");
        assert_eq!(sa["scenario"], *name);
        if !analysis {
            let steps = sa["control_steps"].as_u64().expect("steps");
            let period = sa["spec"]["simulation"]["period"].as_f64().expect("period");
            assert_eq!(
                steps,
                (duration.parse::<f64>().expect("d") / period).round() as u64,
                "{name}"
            );
            let ta = std::fs::read(a.join("timeseries.csv")).expect("timeseries");
            let tb = std::fs::read(b.join("timeseries.csv")).expect("timeseries");
            assert_eq!(ta, tb, "{name}: time series differ");
            assert_eq!(ta.iter().filter(|c| **c == b'\n').count() as u64, steps + 1);
        }
        if *name != "S5" && !analysis {
            let rms = sa["measures"]["cross_track"]["rms_after"].as_f64().expect("rms");
            assert!(rms.is_finite() && rms > 0.0, "{name}: steady RMS {rms}");
            // The figures and the playback exist for every arm, fixed or mobile.
            for f in [
                "output_3d.png",
                "top_view.svg",
                "joint_angles.png",
                "inputs.svg",
                "report.html",
            ] {
                assert!(a.join(f).is_file(), "{name}: no {f}");
            }
        }
        if is_mobile(name) {
            // summary.json carries the mobile measures; report.html plays back the base.
            let m = &sa["extras"]["mobile"];
            assert!(
                m["heading_change"].as_f64().is_some_and(f64::is_finite),
                "{name}: {m}"
            );
            assert!(m["per_lap"].as_array().is_some_and(|l| !l.is_empty()), "{name}");
            assert!(m["reversals"].is_u64() && m["steering_max"].is_f64(), "{name}");
            let html = std::fs::read_to_string(a.join("report.html")).expect("report.html");
            assert!(
                html.contains("\"footprint\":[[") && !html.contains("\"base\":null"),
                "{name}: no base in the playback"
            );
            let warned = sa["extras"]["warnings"].as_array().is_some_and(|w| !w.is_empty());
            assert_eq!(warned, *name == "S7-rho0", "{name}: warnings {}", sa["extras"]);
        }
    }
}

#[test]
fn the_shown_files_are_the_measured_scenarios() {
    // The figures the README quotes come from the same files: S3's steady RMS, S1's
    // ratio, S5's equilibrium (full durations for S3 and S5).
    let tmp = tempfile::tempdir().expect("tempdir");
    let s3 = tmp.path().join("s3");
    ok(&["run", "S3", "--out", s3.to_str().expect("utf-8")]);
    let v = summary(&s3);
    let rms = v["measures"]["cross_track"]["rms_after"].as_f64().expect("rms");
    assert!(rms > 0.0 && rms < 2e-3, "S3 steady RMS {rms}");
    assert_eq!(v["spec"]["scenario"]["name"], "S3");
    assert!(v["version"].is_string());
    let s5 = tmp.path().join("s5");
    ok(&["run", "S5", "--out", s5.to_str().expect("utf-8")]);
    let v = summary(&s5);
    let e = v["extras"]["blocks"]["x1_error"].as_f64().expect("x1 error");
    assert!(e < 1e-6, "S5 x1 error {e}");
}

#[test]
fn list_names_every_builtin_with_its_figure() {
    let text = String::from_utf8(ok(&["list"]).stdout).expect("utf-8");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), BUILTINS.len(), "{text}");
    for (line, name) in lines.iter().zip(BUILTINS) {
        assert!(line.starts_with(name), "{line}");
        // The thesis's figure or example it reproduces, or the issue whose targets it
        // measures (the scenarios beyond the thesis).
        assert!(
            line.contains("Fig") || line.contains("Example") || line.to_lowercase().contains("issue"),
            "no figure: {line}"
        );
    }
    assert!(text.contains("S3 (default)"));
    assert!(text.contains("Figure 4.8") && text.contains("Figure 3.2"));
}

#[test]
fn the_schema_describes_the_file_format() {
    let out = ok(&["scenario", "schema"]).stdout;
    let v: serde_json::Value = serde_json::from_slice(&out).expect("JSON");
    assert!(
        v["$schema"]
            .as_str()
            .expect("$schema")
            .contains("json-schema.org")
    );
    let props = v["properties"].as_object().expect("properties");
    for key in [
        "scenario",
        "robot",
        "plant",
        "path",
        "controller",
        "simulation",
        "outputs",
        "analysis",
        "vehicle",
    ] {
        assert!(props.contains_key(key), "schema lacks {key}");
    }
    assert_eq!(v["additionalProperties"], false, "unknown keys are refused");
    let text = String::from_utf8_lossy(&out);
    for v in [
        "speed_pi",
        "urdf",
        "dc_voltage",
        "base_near_path",
        "two_steering",
        "alternating_error",
    ] {
        assert!(text.contains(v), "schema lacks {v}");
    }
    let o = run(&["scenario", "show", "S42"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown scenario `S42`"));
}

#[test]
fn a_path_file_is_found_relative_to_the_scenario() {
    let tmp = tempfile::tempdir().expect("tempdir");
    std::fs::create_dir(tmp.path().join("paths")).expect("mkdir");
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/paths/s3.toml");
    std::fs::copy(&examples, tmp.path().join("paths/s3.toml")).expect("copy");
    let s = String::from_utf8(ok(&["scenario", "show", "S3"]).stdout).expect("utf-8");
    let start = s.find("kind = \"spline\"").expect("spline");
    let end = s.find("[controller]").expect("controller");
    let text = format!("{}file = \"paths/s3.toml\"\n\n{}", &s[..start], &s[end..]);
    let file = tmp.path().join("mine.toml");
    std::fs::write(&file, text).expect("write");
    let out = tmp.path().join("out");
    // Run from another directory: the path file is relative to the scenario file.
    let o = Command::new(env!("CARGO_BIN_EXE_pathfollow"))
        .current_dir(std::env::temp_dir())
        .args(["run", file.to_str().expect("utf-8"), "--duration", "9", "--out"])
        .arg(&out)
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = summary(&out);
    assert_eq!(v["spec"]["path"]["file"], "paths/s3.toml");
    let rms = v["measures"]["cross_track"]["rms_after"].as_f64().expect("rms");
    assert!(rms > 0.0 && rms < 5e-3, "steady RMS on the example path {rms}");
}
