//! `pathfollow compare Panda Panda-osc --push …` (issue 14): the path follower and the
//! operational-space tracker it replaces, on the same plant, pushed at the tool by 20 N
//! for 0.2 s at the tip of the path's lower lobe along the path's principal normal. The
//! table has the push measures (the largest distance from the path from the push on,
//! the time until back within 0.1 mm), the overlays mark the push, and the figures order
//! as measured: the tracker is pushed an order of magnitude further from the path and
//! does not come back within 0.1 mm (its model error alone keeps it further away), the
//! path follower comes back within a second.

use std::path::Path;
use std::process::{Command, Output};

use pathfollow::control::osc::TimedReference;
use pathfollow::path::file::PathByDimension;
use pathfollow::scenario::built::ControllerChoice;
use pathfollow::scenario::builtin;

/// The push of the README's command: 20 N along the principal normal (toward the
/// centre of curvature) of the path at the tip of its lower lobe, σ(3L/4), where the
/// timed reference is at t0 = 3.6 s, for 0.2 s.
const PUSH: &str = "0,11.154,16.6,3.6,0.2";

fn pathfollow(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pathfollow"))
        .args(args)
        .output()
        .expect("runs")
}

/// The CSV as a header and rows of cells.
fn read_csv(file: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(file).expect("compare.csv");
    let mut lines = text.lines();
    let split = |l: &str| l.split(',').map(str::to_string).collect::<Vec<_>>();
    let header = split(lines.next().expect("header"));
    (header, lines.map(split).collect())
}

#[test]
fn the_push_is_along_the_normal_where_the_reference_is_at_the_lobe_tip() {
    let s = builtin::load("Panda-osc").expect("Panda-osc");
    let sim = s.simulation().expect("a simulation");
    let ControllerChoice::OperationalSpace(o) = &sim.controller else {
        panic!("Panda-osc is the operational-space tracker");
    };
    let PathByDimension::P3(path) = &sim.path.loaded().expect("a curve").path else {
        panic!("a path in R³");
    };
    let v: Vec<f64> = PUSH.split(',').map(|x| x.parse().expect("number")).collect();
    let (force, t0) = (nalgebra::Vector3::new(v[0], v[1], v[2]), v[3]);
    let r = TimedReference::new(path.clone(), o.profile(), o.start)
        .at(t0)
        .expect("a regular path");
    let tangent = r.ydot.normalize();
    // The normal part of ÿ_ref is κṡ² along the principal normal.
    let curvature = r.yddot - tangent * tangent.dot(&r.yddot);
    let normal = curvature.normalize();
    let length = path.arclength().total();
    let quarter_to_tip = (r.s - 0.75 * length).abs();
    let angle = force
        .normalize()
        .dot(&normal)
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees();
    println!(
        "t0 = {t0} s: reference at s = {:.4} m (3L/4 = {:.4} m), curvature {:.2} /m, normal {:.4?}; \
         the push {:.3} N at {angle:.3}° from it",
        r.s,
        0.75 * length,
        curvature.norm() / (r.sdot * r.sdot),
        normal.as_slice(),
        force.norm()
    );
    assert!(
        quarter_to_tip < 0.005,
        "the reference is {quarter_to_tip} m from the lobe tip"
    );
    assert!((force.norm() - 20.0).abs() < 0.01, "{} N", force.norm());
    assert!(angle < 1.0, "{angle}° from the principal normal");
}

#[test]
fn compare_with_a_push_tables_and_draws_both_measures() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("cmp");
    // 1 s after the push: the path follower is back within 0.1 mm (and has held it
    // 0.2 s) about 0.4 s after the push starts.
    let o = pathfollow(&[
        "compare",
        "Panda",
        "Panda-osc",
        "--push",
        PUSH,
        "--duration",
        "4.8",
        "--out",
        dir.to_str().expect("utf-8"),
    ]);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{stdout}\n{stderr}");
    println!("{stderr}{stdout}");
    assert!(
        stdout.contains("max from path after push (mm)") && stdout.contains("back within 0.1 mm (s)"),
        "{stdout}"
    );
    assert!(
        stderr.contains("pushing every run: F = [0.0, 11.154, 16.6] N"),
        "{stderr}"
    );

    let (header, rows) = read_csv(&dir.join("compare.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (max, before, recovery) = (col("push_max"), col("push_before"), col("push_recovery_time"));
    assert_eq!(rows.len(), 2);
    let (panda, osc) = (&rows[0], &rows[1]);
    assert_eq!((panda[0].as_str(), osc[0].as_str()), ("Panda", "Panda-osc"));
    let mm = |row: &Vec<String>, k: usize| 1e3 * row[k].parse::<f64>().expect("a number");
    let (pf_max, osc_max) = (mm(panda, max), mm(osc, max));
    let pf_back: f64 = panda[recovery].parse().expect("the path follower recovers");
    println!(
        "path follower: {pf_max:.3} mm from the path, back within 0.1 mm after {pf_back:.3} s; \
         tracker: {osc_max:.3} mm, {} (before the push {:.4} / {:.4} mm)",
        osc[recovery],
        mm(panda, before),
        mm(osc, before)
    );
    // Measured: 0.937 mm and back after 0.404 s; the tracker 20.06 mm, 1.05 mm before.
    assert!(
        pf_max > 0.2 && pf_max < 2.0,
        "the push shows on the path follower, within 2 mm"
    );
    assert!(pf_back < 1.0, "path follower back after {pf_back} s");
    assert!(osc_max > 10.0, "the tracker is pushed {osc_max} mm off");
    assert!(
        osc_max > 10.0 * pf_max,
        "tracker {osc_max} mm against the path follower's {pf_max} mm"
    );
    assert_eq!(osc[recovery], "not recovered");
    assert!(
        mm(osc, before) > 0.1,
        "the tracker's model error keeps it beyond 0.1 mm"
    );
    assert!(
        mm(panda, before) < 0.1,
        "the path follower is within 0.1 mm before the push"
    );

    // The CSV's numbers are compare.json's, exactly.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("compare.json")).expect("json"))
            .expect("json");
    for (k, row) in rows.iter().enumerate() {
        let p = &json["runs"][k]["extras"]["push"]["path"];
        assert_eq!(row[max].parse::<f64>().ok(), p["max"].as_f64(), "{}", row[0]);
        assert_eq!(
            row[before].parse::<f64>().ok(),
            p["before"].as_f64(),
            "{}",
            row[0]
        );
    }
    assert_eq!(json["push"]["force"][2].as_f64(), Some(16.6));

    // The overlays mark the push: its window, and where each tool was when it began.
    let legend = "push (20 N) 3.60–3.80 s";
    let cross = std::fs::read_to_string(dir.join("cross_track.svg")).expect("svg");
    assert!(cross.contains(legend), "the push window on the distance plot");
    let top = std::fs::read_to_string(dir.join("top_view.svg")).expect("svg");
    assert!(
        top.contains(&format!("{legend}, in the view plane")),
        "the push on the top view"
    );
}

#[test]
fn a_bad_push_is_refused_with_the_option_named() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("cmp");
    let out = dir.to_str().expect("utf-8");
    for (push, says) in [
        ("1,2", "got 2 comma-separated values"),
        ("0,x,20,3.6,0.2", "`x` is not a finite number"),
        ("0,0,20,3.6,0", "DURATION"),
        ("0,0,20,-1,0.2", "negative"),
    ] {
        let o = pathfollow(&["compare", "Panda", "Panda-osc", "--push", push, "--out", out]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{push} accepted");
        assert!(
            stderr.contains("--push") && stderr.contains("FX,FY,FZ,T0,DURATION") && stderr.contains(says),
            "{push}: {stderr}"
        );
    }
    // Checked by the scenario layer: the force against the output, the start against
    // the run, and where a push applies at all.
    for (args, says) in [
        (vec!["Panda", "Panda-osc", "--push", "0,20,3.6,0.2"], "push.force"),
        (
            vec!["Panda", "Panda-osc", "--push", PUSH, "--duration", "3.5"],
            "simulation.push.start",
        ),
        (
            vec!["Panda", "UR5-velocity", "--push", PUSH],
            "not a kinematic plant",
        ),
    ] {
        let mut a = vec!["compare"];
        a.extend(&args);
        a.extend(["--out", out]);
        let o = pathfollow(&a);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} accepted");
        assert!(
            stderr.contains("--push") && stderr.contains(says),
            "{args:?}: {stderr}"
        );
    }
    assert!(!dir.join("compare.csv").exists(), "nothing written");
}
