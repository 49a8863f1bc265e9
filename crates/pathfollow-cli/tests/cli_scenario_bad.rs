//! Malformed scenario files: each is refused with exit code 1 (no panic), an error that
//! names the file, the line and column, the key and what is wrong, and nothing written.
//!
//! Most cases are the built-in S3 file (`scenario show S3`) with one edit, so that each
//! isolates one mistake; the expected line is the line of the edit.

use std::path::Path;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pathfollow"))
}

fn s3_text() -> String {
    let o = bin()
        .args(["scenario", "show", "S3"])
        .output()
        .expect("run pathfollow");
    assert!(o.status.success());
    String::from_utf8(o.stdout).expect("utf-8")
}

/// The built-in `name`'s file with `from` replaced by `to` (which must occur).
fn edit_of(name: &str, from: &str, to: &str) -> String {
    let o = bin()
        .args(["scenario", "show", name])
        .output()
        .expect("run pathfollow");
    assert!(o.status.success());
    let s = String::from_utf8(o.stdout).expect("utf-8");
    assert!(s.contains(from), "the {name} file no longer contains {from:?}");
    s.replacen(from, to, 1)
}

/// S3 with `from` replaced by `to` (which must occur).
fn edit(from: &str, to: &str) -> String {
    let s = s3_text();
    assert!(s.contains(from), "the S3 file no longer contains {from:?}");
    s.replacen(from, to, 1)
}

/// The 1-based line of the first occurrence of `marker`.
fn line_of(text: &str, marker: &str) -> usize {
    let at = text
        .find(marker)
        .unwrap_or_else(|| panic!("marker {marker:?} not in the file"));
    text[..at].matches('\n').count() + 1
}

fn run_file(dir: &Path, text: &str) -> Output {
    run_file_with(dir, text, &[])
}

/// Writes `extra` files (name, content) next to bad.toml, then runs it.
fn run_file_with(dir: &Path, text: &str, extra: &[(&str, &str)]) -> Output {
    for (name, content) in extra {
        std::fs::write(dir.join(name), content).expect("write");
    }
    let file = dir.join("bad.toml");
    std::fs::write(&file, text).expect("write");
    let out = dir.join("out");
    bin()
        .args([
            "run",
            file.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ])
        .output()
        .expect("run pathfollow")
}

/// Runs `text`: must fail with exit code 1, name `bad.toml:LINE:` (LINE of `marker`
/// when given), the key, and contain every needle; nothing is written.
fn refuses(text: &str, marker: Option<&str>, key: &str, needles: &[&str]) {
    refuses_with(text, &[], marker, key, needles)
}

/// [`refuses`] with `extra` files next to the scenario file.
fn refuses_with(text: &str, extra: &[(&str, &str)], marker: Option<&str>, key: &str, needles: &[&str]) {
    let dir = tempfile::tempdir().expect("tempdir");
    let o = run_file_with(dir.path(), text, extra);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "exit code (a panic is 101): {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    let located = match marker {
        Some(m) => format!("bad.toml:{}:", line_of(text, m)),
        None => "bad.toml:".to_string(),
    };
    assert!(err.contains(&located), "error lacks `{located}`: {err}");
    // file:line:column: `key`: message
    let after = err.split("bad.toml:").nth(1).unwrap_or_default();
    let mut parts = after.splitn(3, ':');
    let (line, column) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
    assert!(
        line.parse::<usize>().is_ok() && column.parse::<usize>().is_ok(),
        "no line:column in {err}"
    );
    assert!(
        err.contains(&format!("`{key}`")),
        "error lacks the key `{key}`: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "error lacks `{n}`: {err}");
    }
    assert!(
        !dir.path().join("out").join("summary.json").exists(),
        "a summary was written"
    );
    assert!(
        o.stdout.is_empty(),
        "output on error: {}",
        String::from_utf8_lossy(&o.stdout)
    );
}

#[test]
fn unknown_keys_name_the_nearest_valid_key() {
    let t = edit("period = 0.02", "perod = 0.02");
    refuses(
        &t,
        Some("perod"),
        "simulation.perod",
        &["unknown field `perod`", "did you mean `period`?"],
    );
    let t = edit("period = 0.02", "period = 0.02\nperiod_ms = 20");
    refuses(
        &t,
        Some("period_ms"),
        "simulation.period_ms",
        &["did you mean `period`?"],
    );
    let t = edit("[controller]\n", "[controler]\n");
    refuses(
        &t,
        Some("[controler]"),
        "controler",
        &["did you mean `controller`?"],
    );
    let t = edit("rho = 1.0", "rhoo = 1.0");
    refuses(
        &t,
        Some("rhoo"),
        "controller.transversal.rhoo",
        &["did you mean `rho`?"],
    );
}

#[test]
fn a_duplicate_key_is_named_at_its_second_occurrence() {
    let t = edit("period = 0.02", "period = 0.02\nperiod = 0.01");
    refuses(&t, Some("period = 0.01"), "simulation.period", &["duplicate key"]);
    let t = edit_of(
        "S8",
        "mount_offset = [0.0, 0.0]",
        "mount_offset = [0.0, 0.0]\nmount_offset = [1.0, 0.0]",
    );
    refuses(
        &t,
        Some("mount_offset = [1.0, 0.0]"),
        "vehicle.mount_offset",
        &["duplicate key"],
    );
}

#[test]
fn unknown_variants_name_the_nearest_valid_one() {
    let t = edit("model = \"cpm\"", "model = \"cmp\"");
    refuses(
        &t,
        Some("model = \"cmp\""),
        "robot.model",
        &["unknown variant `cmp`", "did you mean `cpm`?"],
    );
    let t = edit("law = \"speed_pi\"", "law = \"speed_pid\"");
    refuses(
        &t,
        Some("law = \"speed_pid\""),
        "controller.tangential.law",
        &["did you mean `speed_pi`?"],
    );
    let t = edit("output = \"tool_point\"", "output = \"toolpoint\"");
    refuses(
        &t,
        Some("toolpoint"),
        "robot.output",
        &["did you mean `tool_point`?"],
    );
    let t = edit("method = \"rk4\"", "method = \"rk5\"");
    refuses(
        &t,
        Some("rk5"),
        "simulation.integrator.method",
        &["did you mean `rk4`?"],
    );
}

#[test]
fn wrong_types() {
    let t = edit("duration = 30.0", "duration = \"30 s\"");
    refuses(
        &t,
        Some("\"30 s\""),
        "simulation.duration",
        &["invalid type: string \"30 s\"", "expected a number"],
    );
    let t = edit("closed = true", "closed = \"yes\"");
    refuses(&t, Some("\"yes\""), "path.closed", &["invalid type", "bool"]);
    let t = edit("degree = 5", "degree = 5.5");
    refuses(
        &t,
        Some("5.5"),
        "path.degree",
        &["invalid type", "expected a whole number ≥ 0"],
    );
    // In the user's words, not Rust's (issue 19).
    for (from, to) in [
        ("duration = 30.0", "duration = \"30 s\""),
        ("degree = 5", "degree = 5.5"),
    ] {
        let dir = tempfile::tempdir().expect("tempdir");
        let out = run_file(dir.path(), &edit(from, to));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("f64") && !err.contains("usize"), "{err}");
    }
}

/// A wrong type inside a table chosen by its `law` or `profile` (an internally tagged
/// enum, whose table serde buffers without positions) is placed at the value itself,
/// not at the table's header, and the type it wants is said as a TOML shape.
#[test]
fn wrong_types_inside_tagged_tables_are_placed_at_the_value() {
    let cases = [
        (
            "kp = 20.0",
            "kp = [1]",
            "[1]",
            "controller.tangential.kp",
            "sequence, expected a number",
        ),
        (
            "ki = 100.0",
            "ki = true",
            "true",
            "controller.tangential.ki",
            "boolean `true`",
        ),
        (
            "speed = 0.1, rise",
            "speed = \"x\", rise",
            "\"x\"",
            "controller.tangential.reference.speed",
            "string \"x\", expected a number",
        ),
        (
            "reference = { profile = \"smooth_start\", speed = 0.1, rise_time = 1.0 }",
            "reference = 3",
            "3",
            "controller.tangential.reference",
            "integer `3`, expected a table",
        ),
    ];
    for (from, to, value, key, needle) in cases {
        let t = edit(from, to);
        let at = t.find(to).expect("edited") + to.find(value).expect("value in the edit");
        let line = t[..at].matches('\n').count() + 1;
        let column = at - t[..at].rfind('\n').map_or(0, |n| n + 1) + 1;
        refuses(
            &t,
            Some(to),
            key,
            &[needle, &format!("bad.toml:{line}:{column}: `{key}`")],
        );
        let dir = tempfile::tempdir().expect("tempdir");
        let err = String::from_utf8_lossy(&run_file(dir.path(), &t).stderr).to_string();
        assert!(!err.contains("enum") && !err.contains("SpeedProfile"), "{err}");
    }
}

/// Counts derived from user numbers (control steps, RK4 substeps) are bounded before
/// anything is allocated: refused at once (the run would otherwise abort allocating
/// terabytes, or integrate for days), naming the key and the limit.
#[test]
fn counts_from_user_numbers_are_bounded() {
    let start = std::time::Instant::now();
    let t = edit("period = 0.02", "period = 1e-12");
    refuses(
        &t,
        Some("period = 1e-12"),
        "simulation.period",
        &["control steps", "2e6"],
    );
    let t = edit("max_step = 0.001", "max_step = 1e-15");
    refuses(
        &t,
        Some("integrator ="),
        "simulation.integrator.max_step",
        &["RK4 steps", "1e8"],
    );
    let t = edit("duration = 30.0", "duration = 1e5");
    refuses(&t, Some("period = 0.02"), "simulation.period", &["control steps"]);
    // Numbers in errors are compact (Rust prints 1e300 with 301 digits).
    let t = edit("duration = 30.0", "duration = 1e300");
    refuses(
        &t,
        Some("duration = 1e300"),
        "simulation.duration",
        &["1e300 s is beyond any run"],
    );
    let t = edit("[outputs]", "[outputs]\npath_samples = 100000000");
    let dir = tempfile::tempdir().expect("tempdir");
    let o = run_file(dir.path(), &t);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("outputs.path_samples") && err.contains("rows"),
        "{err}"
    );
    assert!(!err.contains("running S3"), "refused only after the run: {err}");
    assert!(
        start.elapsed().as_secs() < 30,
        "the refusals took {:?}",
        start.elapsed()
    );
}

/// The name is the default output folder, `out/NAME/`: a name that would put it
/// elsewhere is refused, and nothing is written anywhere.
#[test]
fn names_that_would_leave_the_output_folder_are_refused() {
    for (name, why) in [
        ("../../escape", "`/`"),
        ("/tmp/absolute", "`/`"),
        ("a\\\\b", "`\\`"),
        ("..", "start with `.`"),
        (".hidden", "start with `.`"),
        ("", "must not be empty"),
        (" padded", "spaces"),
    ] {
        let t = edit("name = \"S3\"", &format!("name = \"{name}\""));
        refuses(&t, Some("name = "), "scenario.name", &[why]);
    }
}

/// A scenario argument that exists but is not a file is named as such, not "not found".
#[test]
fn a_directory_is_not_a_missing_scenario_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let arg = dir.path().join("my.toml");
    std::fs::create_dir(&arg).expect("mkdir");
    let o = bin()
        .args(["run", arg.to_str().expect("utf-8")])
        .output()
        .expect("runs");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("is not a scenario file") && !err.contains("not found"),
        "{err}"
    );
}

#[test]
fn out_of_range_values() {
    let t = edit("mass = 1.25", "mass = -1.25");
    refuses(&t, Some("-1.25"), "plant.scaling.mass", &["≥ 0", "-1.25"]);
    let t = edit("period = 0.02", "period = 0.0");
    refuses(&t, Some("period = 0.0"), "simulation.period", &["> 0"]);
    let t = edit("[outputs]\nsettle_time = 8.0", "[outputs]\nsettle_time = 40.0");
    refuses(
        &t,
        Some("settle_time = 40.0"),
        "outputs.settle_time",
        &["not before the end of the run"],
    );
    // At the end exactly: the window "after convergence" would be empty.
    let t = edit("[outputs]\nsettle_time = 8.0", "[outputs]\nsettle_time = 30.0");
    refuses(
        &t,
        Some("settle_time = 30.0"),
        "outputs.settle_time",
        &["no samples"],
    );
    let t = edit("duration = 30.0", "duration = 0.0");
    refuses(&t, Some("duration = 0.0"), "simulation.duration", &["> 0"]);
    let t = edit("ranges = [[3,", "ranges = [[7,");
    refuses(
        &t,
        Some("bias ="),
        "controller.redundancy.bias.ranges[0]",
        &["joint 7 does not exist"],
    );
    let t = edit("offset = [-0.01, 0.01, -0.015]", "offset = [1.0, 1.0, 1.0]");
    refuses(
        &t,
        Some("[simulation.initial]"),
        "simulation.initial",
        &["out of the arm's reach"],
    );
}

#[test]
fn bad_units() {
    // Degrees where radians are meant.
    let t = edit(
        "ranges = [[3, 0.0, 0.7853981633974483]]",
        "ranges = [[3, 0.0, 45.0]]",
    );
    refuses(
        &t,
        Some("bias ="),
        "controller.redundancy.bias.ranges[0]",
        &["outside its limits", "radians", "did you give degrees?"],
    );
    let t = edit("wrist = 0.39269908169872414", "wrist = 22.5");
    refuses(
        &t,
        Some("wrist = 22.5"),
        "simulation.initial.wrist",
        &["did you give degrees?"],
    );
    // Milliseconds where seconds are meant.
    let t = edit("period = 0.02", "period = 20.0");
    refuses(
        &t,
        Some("period = 20.0"),
        "simulation.period",
        &["did you give ms?"],
    );
}

#[test]
fn missing_or_broken_path_files() {
    let s = s3_text();
    let start = s.find("kind = \"spline\"").expect("spline");
    let end = s.find("[controller]").expect("controller");
    let t = format!("{}file = \"paths/missing.toml\"\n\n{}", &s[..start], &s[end..]);
    refuses(
        &t,
        Some("file = "),
        "path.file",
        &["paths/missing.toml", "not found"],
    );
    // A path file that exists but is itself wrong: the error names it, its line and key.
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(
        dir.path().join("p.toml"),
        "[path]\nkind = \"spline\"\nwaypoints = [[0.0, 0.0, 0.0]]\n",
    )
    .expect("write");
    let t = format!("{}file = \"p.toml\"\n\n{}", &s[..start], &s[end..]);
    let o = run_file(dir.path(), &t);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("`path.file`") && err.contains("p.toml:3:"), "{err}");
    assert!(err.contains("at least 2"), "{err}");
    // With `file`, no other path key.
    let t = format!("{}file = \"p.toml\"\nclosed = true\n\n{}", &s[..start], &s[end..]);
    refuses(&t, Some("closed = true"), "path.closed", &["takes no other key"]);
}

#[test]
fn inconsistent_dimensions() {
    let s = s3_text();
    // Waypoints in R^2 for the P = 3 tool point.
    let start = s.find("waypoints = [").expect("waypoints");
    let end = s.find("[controller]").expect("controller");
    let t = format!(
        "{}waypoints = [[0.4, 0.0], [0.5, 0.1], [0.4, 0.2], [0.3, 0.1]]\n\n{}",
        &s[..start],
        &s[end..]
    );
    refuses(&t, Some("waypoints ="), "path.waypoints", &["R^2", "P = 3"]);
    // Mixed waypoint dimensions: the path schema's own message, at the waypoint.
    let t = edit("[0.45, 0.0, 0.35],\n    [0.54", "[0.45, 0.0],\n    [0.54");
    refuses(
        &t,
        Some("[0.54"),
        "path.waypoints[1]",
        &["waypoint 1 has 3 coordinates"],
    );
    let t = edit(
        "[controller.redundancy]\n",
        "[controller.redundancy]\nweights = [1.0, 1.0]\n",
    );
    refuses(
        &t,
        Some("weights"),
        "controller.redundancy.weights",
        &["2 weights", "4 inputs"],
    );
    let t = edit("kp = [1200.0, 1200.0]", "kp = [1200.0]");
    refuses(
        &t,
        Some("[controller.transversal]"),
        "controller.transversal",
        &["has 1, expected 2"],
    );
    let t = edit("offset = [-0.01, 0.01, -0.015]", "offset = [-0.01, 0.01]");
    refuses(
        &t,
        Some("offset ="),
        "simulation.initial.offset",
        &["2 entries", "P = 3"],
    );
    let t = edit("viscous = [0.5, 0.5, 0.5, 0.2]", "viscous = [0.5, 0.5]");
    refuses(
        &t,
        Some("viscous"),
        "plant.effects.viscous",
        &["2 entries", "4 joints"],
    );
}

#[test]
fn non_hurwitz_gains() {
    let t = edit("ki = [8000.0, 8000.0]", "ki = [80000.0, 80000.0]");
    refuses(
        &t,
        Some("[controller.transversal]"),
        "controller.transversal",
        &["not Hurwitz", "k_d k_p > k_i"],
    );
    // Placed at the gain at fault, not at the table's header.
    let t = edit("kp = 20.0", "kp = -20.0");
    refuses(
        &t,
        Some("kp = -20.0"),
        "controller.tangential.kp",
        &["Hurwitz", "k_p = -20"],
    );
    let t = edit("ki = 100.0", "ki = -3.0");
    refuses(&t, Some("ki = -3.0"), "controller.tangential.ki", &["k_i = -3"]);
    let t = edit("rho = 1.0", "rho = -1.0");
    refuses(
        &t,
        Some("rho = -1.0"),
        "controller.transversal.rho",
        &["must be ≥ 0"],
    );
    // A polynomial's negative coefficient is written with its sign.
    let t = edit("kp = [1200.0, 1200.0]", "kp = [-1200.0, 1200.0]");
    refuses(
        &t,
        Some("[controller.transversal]"),
        "controller.transversal",
        &["s² + 60 s − 1200, not Hurwitz"],
    );
}

#[test]
fn syntax_missing_keys_and_misplaced_tables() {
    let t = edit("kd = [60.0, 60.0]", "kd = [60.0, 60.0");
    let o = {
        let dir = tempfile::tempdir().expect("tempdir");
        run_file(dir.path(), &t)
    };
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    // The parser notices the unclosed array where the next line starts.
    let line = line_of(&t, "kd = [60.0, 60.0") + 1;
    assert!(err.contains(&format!("bad.toml:{line}:1:")), "{err}");
    assert!(err.contains("`controller.transversal.kd`"), "the key: {err}");
    assert!(err.contains("expected `,`"), "{err}");
    let t = edit("duration = 30.0   # s\n", "");
    refuses(
        &t,
        Some("[simulation]"),
        "simulation.duration",
        &["missing field `duration`"],
    );
    let t = "[scenario]\nname = \"A\"\n\n[analysis]\nkind = \"convexity_window\"\nperiod = 0.02\nsamples = 64\n\n[robot]\nmodel = \"cpm\"\noutput = \"tool_point\"\n";
    refuses(t, Some("[robot]"), "robot", &["takes no [robot] table"]);
    let t = edit("kind = \"spline\"", "kind = \"axis\"");
    refuses(
        &t,
        Some("closed = true"),
        "path.closed",
        &["the axis takes no other key"],
    );
}

/// A scenario with the one-joint arm of `one.urdf` (the first error is the robot's).
const ONE_ROBOT: &str = "[scenario]\nname = \"one\"\n\n[robot]\nmodel = \"urdf\"\nfile = \"one.urdf\"\n";

/// A one-joint arm: too few degrees of freedom for p = 3 on a car (N + δ_b = 2).
const ONE_JOINT: &str = r#"<robot name="one">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="pan" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="2"/></joint>
</robot>
"#;

#[test]
fn urdf_arms_missing_or_malformed_files_and_unknown_names() {
    let t = edit_of("Panda", "urdf = \"panda\"", "file = \"arms/nothere.urdf\"");
    refuses(
        &t,
        Some("file = \"arms/nothere.urdf\""),
        "robot.file",
        &["nothere.urdf not found", "relative to the scenario file"],
    );
    // Malformed XML: urdf-rs names what it could not read.
    let t = edit_of("UR5", "urdf = \"ur5\"", "file = \"broken.urdf\"");
    refuses_with(
        &t,
        &[(
            "broken.urdf",
            "<robot name=\"x\"><link name=\"a\"><inertial><mass/></inertial></link>",
        )],
        Some("file = \"broken.urdf\""),
        "robot.file",
        &["malformed URDF"],
    );
    // A joint referring to a link that is not there: the element is named.
    let bad_link = ONE_JOINT.replace("<child link=\"arm\"/>", "<child link=\"amr\"/>");
    let t = ONE_ROBOT;
    refuses_with(
        t,
        &[("one.urdf", bad_link.as_str())],
        Some("file = \"one.urdf\""),
        "robot.file",
        &["URDF joint `pan`", "child link `amr` does not exist"],
    );
    let t = edit_of(
        "Panda",
        "tip_link = \"panda_hand_tcp\"",
        "tip_link = \"panda_hand_tpc\"",
    );
    refuses(
        &t,
        Some("tip_link"),
        "robot.tip_link",
        &[
            "`panda_hand_tpc`: does not exist",
            "did you mean `panda_hand_tcp`?",
        ],
    );
    let t = edit_of("Panda", "panda_finger_joint1 = 0.02", "panda_fingerjoint1 = 0.02");
    refuses(
        &t,
        Some("locked = {"),
        "robot.locked.panda_fingerjoint1",
        &[
            "does not exist in the URDF",
            "did you mean `panda_finger_joint1`?",
        ],
    );
    let t = edit_of(
        "Panda-voltage",
        "\"panda_joint7\"]",
        "\"panda_joint7\", \"panda_finger_joint1\"]",
    );
    refuses(
        &t,
        Some("\"panda_finger_joint1\"]"),
        "robot.drives[1].joints[3]",
        &["`panda_finger_joint1` is locked"],
    );
    let t = edit_of("Panda-voltage", "gear_ratio = 50.0", "gear_ratio = -50.0");
    refuses(
        &t,
        Some("gear_ratio = -50.0"),
        "robot.drives[1].gear_ratio",
        &["must be finite and > 0, got -50"],
    );
}

#[test]
fn urdf_arm_ranges_and_starts_are_checked_against_the_urdf_limits() {
    // The UR5's elbow is limited to ±π by its URDF.
    let t = edit_of("UR5", "[2, 1.0, 2.2],", "[2, 1.0, 4.2],");
    refuses(
        &t,
        Some("[2, 1.0, 4.2]"),
        "controller.redundancy.bias.ranges[2]",
        &["preferred range [1, 4.2] of joint 2 is outside its limits [-3.1416, 3.1416] rad"],
    );
    let t = edit_of(
        "Panda",
        "offset = [-0.01, 0.01, -0.015]",
        "offset = [2.0, 0.01, -0.015]",
    );
    refuses(&t, None, "simulation.initial", &["out of the arm's reach"]);
}

#[test]
fn vehicles_fail_with_the_key_at_fault() {
    // Dexterity (Assumption 2.2.1): N + δ_b = 1 + 1 < p = 3.
    let t = format!("{ONE_ROBOT}\n[vehicle]\nkind = \"car_like\"\np = 3\n");
    refuses_with(
        &t,
        &[("one.urdf", ONE_JOINT)],
        Some("p = 3"),
        "vehicle.p",
        &["dexterity (Assumption 2.2.1) fails: N + δ_b = 1 + 1 < p = 3"],
    );
    let t = edit_of("S7", "kind = \"unicycle\"", "kind = \"unicyle\"");
    refuses(
        &t,
        Some("kind = \"unicyle\""),
        "vehicle.kind",
        &["unknown variant `unicyle`", "did you mean `unicycle`?"],
    );
    let t = edit_of("S7", "kind = \"unicycle\"", "kind = \"unicycle\"\nlength = 1.0");
    refuses(
        &t,
        Some("length = 1.0"),
        "vehicle.length",
        &["applies to car_like and two_steering only"],
    );
    let t = edit_of(
        "S8",
        "steering_stops = true",
        "steering_stops = true\nsteer_min = [-60.0]\nsteer_max = [60.0]",
    );
    refuses(
        &t,
        Some("steer_max = [60.0]"),
        "vehicle.steer_max[0]",
        &["inside (−π/2, π/2) rad", "did you give degrees?"],
    );
    let t = edit_of("S7", "rho = -10.0", "rho = nan");
    refuses(&t, Some("rho = nan"), "vehicle.rho", &["ρ = NaN is not finite"]);
    let t = format!(
        "{}\n[vehicle]\nkind = \"unicycle\"\n",
        &s3_text().replacen(
            "model = \"cpm\"\noutput = \"tool_point\"   # P = 3",
            "model = \"planar\"",
            1
        )
    );
    refuses(
        &t,
        Some("[vehicle]"),
        "vehicle",
        &["mounts the CPM (tool_point) or a URDF arm, not `planar`"],
    );
    let t = edit_of("S7", "\np = 3", "\np = 4");
    refuses(&t, Some("p = 4"), "vehicle.p", &["must be 2 or 3"]);
    // The CPM's wrist_pose (P = 4) does not mount.
    let t = edit_of("S7", "output = \"tool_point\"", "output = \"wrist_pose\"");
    refuses(
        &t,
        Some("[vehicle]"),
        "vehicle",
        &["mounts the CPM with output = \"tool_point\""],
    );
}

#[test]
fn mobile_dimensions_are_checked_against_the_mobile_input_count() {
    // u = (4 duty cycles, u_b of the unicycle's δ_b = 2): six weights.
    let t = edit_of(
        "S7",
        "weights = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]",
        "weights = [1.0, 1.0, 1.0, 1.0, 1.0]",
    );
    refuses(
        &t,
        Some("weights = ["),
        "controller.redundancy.weights",
        &["has 5 weights, the robot has 6 inputs"],
    );
    let t = edit_of(
        "S7",
        "kind = \"perfect\"",
        "kind = \"explicit\"\nbase = { lag = [0.05] }",
    );
    refuses(
        &t,
        Some("base = { lag"),
        "plant.base.lag",
        &["has 1 entries, the vehicle has δ_b = 2 base velocities"],
    );
    let t = edit_of(
        "S7",
        "sensors = { model = \"exact\" }",
        "sensors = { model = \"exact\", position_noise = [0.0, 0.0, 0.0, 0.0, 0.001, 0.001] }",
    );
    refuses(
        &t,
        Some("sensors = {"),
        "simulation.sensors.position_noise",
        &["has 6 entries, the mobile manipulator has N + 3 + δ_s = 7 coordinates"],
    );
    let t = edit_of(
        "S7",
        "azimuth = 0.17453292519943295",
        "azimuth = 0.17453292519943295\ngamma = [0.1]",
    );
    refuses(
        &t,
        Some("gamma = [0.1]"),
        "simulation.initial.gamma",
        &["has 1 entries, the vehicle has δ_b = 2"],
    );
    // The base effects belong to a base.
    let t = edit(
        "deadband = [1.0, 1.0, 1.0, 1.0]  # % duty cycle",
        "deadband = [1.0, 1.0, 1.0, 1.0]\n\n[plant.base]\nlag = [0.05, 0.05]",
    );
    refuses(
        &t,
        Some("[plant.base]"),
        "plant.base",
        &["applies to mobile manipulators only"],
    );
    // A fixed-base start on a mobile manipulator.
    let s7 = edit_of("S7", "kind = \"base_near_path\"", "kind = \"base_near_path\"");
    let (from, to) = (
        s7.find("kind = \"base_near_path\"").expect("start"),
        s7.find("[outputs]").expect("outputs"),
    );
    let t = format!(
        "{}kind = \"joints\"\nq = [0.1, 0.5, -1.0, 0.3]\n\n{}",
        &s7[..from],
        &s7[to..]
    );
    refuses(
        &t,
        Some("kind = \"joints\""),
        "simulation.initial.kind",
        &["a mobile manipulator starts with kind = \"mobile\" (explicit) or \"base_near_path\""],
    );
}

#[test]
fn velocity_commanded_arms_refuse_torque_only_keys_and_nonpositive_lags_and_limits() {
    // Torque-only keys: drives, the kinetic metric, the dynamic plant's effects/scaling.
    let t = edit_of(
        "UR5-velocity",
        "# No [[robot.drives]]: the robot's own servo takes the joint velocities.",
        "[[robot.drives]]\nkind = \"torque\"\njoints = [\"shoulder_pan_joint\"]",
    );
    refuses(
        &t,
        Some("[[robot.drives]]"),
        "robot.drives",
        &["a velocity-commanded arm has no torque or voltage drives"],
    );
    let t = edit_of(
        "UR5-velocity",
        "kind = \"velocity_following\"",
        "kind = \"velocity_following\"\n[controller.redundancy]\nmetric = \"inertia\"",
    );
    refuses(
        &t,
        None,
        "controller.redundancy",
        &["does not apply to kind = \"velocity_following\""],
    );
    let t = edit_of(
        "UR5-velocity",
        "command = { kind = \"velocity\" }",
        "command = { kind = \"velocity\" }\n[plant.effects]\ncoulomb = [0.8, 0.8, 0.8, 0.8, 0.4, 0.4]",
    );
    refuses(
        &t,
        Some("[plant.effects]"),
        "plant.effects",
        &["unknown field `effects`"],
    );
    // A lag ≤ 0 and limits ≤ 0, each naming the entry.
    for tau in ["0.0", "-0.03"] {
        let t = edit_of(
            "UR5-velocity",
            "tau = [0.03, 0.03",
            &format!("tau = [{tau}, 0.03"),
        );
        refuses(
            &t,
            Some("tau = ["),
            "plant.response.tau[0]",
            &["a lag's time constant must be finite and > 0 s"],
        );
    }
    // A count that does not match the joints, said once (found by the fuzz run, seed 4).
    let t = edit_of("UR5-velocity", "tau = [0.03, 0.03", "tau = [0.03, 0.03, 0.03");
    refuses(
        &t,
        Some("tau = ["),
        "plant.response.tau",
        &["`plant.response.tau`: 7 entries for an arm with 6 joints"],
    );
    let t = edit_of(
        "UR5-velocity",
        "acceleration_limits = [5.0,",
        "acceleration_limits = [0.0,",
    );
    refuses(
        &t,
        Some("acceleration_limits"),
        "plant.acceleration_limits[0]",
        &["must be > 0"],
    );
    let t = edit_of(
        "UR5-velocity",
        "acceleration_limits = [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]",
        "acceleration_limits = [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]\nvelocity_limits = [3.0, -1.0, 3.0, 3.0, 3.0, 3.0]",
    );
    refuses(
        &t,
        Some("velocity_limits"),
        "plant.velocity_limits[1]",
        &["must be > 0"],
    );
}

#[test]
fn the_singularity_slow_down_is_checked() {
    let t = edit_of("Panda-reach", "floor = 0.1", "floor = 0.0");
    refuses(
        &t,
        Some("[controller.singularity]"),
        "controller.singularity",
        &["singularity.floor", "(0, 1]"],
    );
    let t = edit_of("Panda-reach", "slow_below = 0.1", "slow_below = -0.1");
    refuses(
        &t,
        Some("[controller.singularity]"),
        "controller.singularity",
        &["must be finite and > 0"],
    );
    let t = edit_of(
        "UR5-velocity",
        "kind = \"velocity_following\"",
        "kind = \"velocity_following\"\n[controller.singularity]\nslow_below = 0.1\nfloor = 0.0",
    );
    // The velocity follower slows too (tests/velocity_slowdown.rs): its table is checked alike.
    refuses(
        &t,
        Some("[controller.singularity]"),
        "controller.singularity",
        &["singularity.floor", "(0, 1]"],
    );
}

#[test]
fn speed_plans_name_the_key_at_fault() {
    let acc = "joint_acceleration = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]";
    // A limit ≤ 0.
    let t = edit_of(
        "Panda-fast",
        acc,
        "joint_acceleration = [15.0, 7.5, 0.0, 12.5, 15.0, 20.0, 20.0]",
    );
    refuses(
        &t,
        Some("joint_acceleration = [15.0, 7.5, 0.0"),
        "controller.speed_plan.joint_acceleration[2]",
        &["> 0"],
    );
    // One limit per joint.
    let t = edit_of("Panda-fast", acc, "joint_acceleration = [15.0, 7.5, 10.0]");
    refuses(
        &t,
        Some("joint_acceleration = [15.0, 7.5, 10.0]"),
        "controller.speed_plan.joint_acceleration",
        &["has 3 entries, the robot has 7 joints"],
    );
    let t = edit_of(
        "Panda-fast",
        acc,
        &format!("{acc}\njoint_velocity = [2.0, -1.0, 2.0, 2.0, 2.0, 2.0, 2.0]"),
    );
    refuses(&t, None, "controller.speed_plan.joint_velocity[1]", &["> 0"]);
    // The margin is a fraction.
    let t = edit_of("Panda-fast", "margin = 0.9\n", "margin = 1.5\n");
    refuses(
        &t,
        Some("margin = 1.5"),
        "controller.speed_plan.margin",
        &["(0, 1]"],
    );
    let t = edit_of("Panda-fast", "smoothing = 0.01", "smoothing = -0.01");
    refuses(
        &t,
        Some("smoothing = -0.01"),
        "controller.speed_plan.smoothing",
        &["≥ 0"],
    );
    // A process speed only with its objective, and needed by it.
    let t = edit_of(
        "Panda-fast",
        "objective = \"time_optimal\"",
        "objective = \"process_speed\"",
    );
    refuses(&t, None, "controller.speed_plan.process_speed", &["missing"]);
    let t = edit_of("Panda-fast", acc, &format!("{acc}\nprocess_speed = 0.3"));
    refuses(
        &t,
        None,
        "controller.speed_plan.process_speed",
        &["process_speed\" only"],
    );
    // Input bounds are torque bounds.
    let t = format!(
        "{}\n[controller.speed_plan]\n{acc}\n",
        edit_of(
            "Panda-voltage",
            "[controller.redundancy]",
            "[controller.redundancy]"
        )
    );
    refuses(
        &t,
        None,
        "controller.speed_plan.input_bounds",
        &["voltage-driven"],
    );
    // Unknown keys.
    let t = edit_of(
        "Panda-fast",
        "\n[controller.speed_plan]\n",
        "\n[controller.speed_plan]\njerk = 1\n",
    );
    refuses(&t, Some("jerk = 1"), "controller.speed_plan.jerk", &["unknown"]);
}

/// Panda-glue with its `[path.orientation]` table replaced by `table`.
fn glue_with_orientation(table: &str) -> String {
    let s = edit_of("Panda-glue", "[path.orientation]", "[path.orientation]");
    let start = s.find("[path.orientation]").expect("an orientation table");
    let end = start
        + s[start..]
            .find("\n[controller]")
            .expect("the controller after it");
    format!("{}[path.orientation]\n{table}\n{}", &s[..start], &s[end..])
}

#[test]
fn pose_paths_name_the_key_at_fault() {
    // A keyframe that is no rotation: the zero quaternion, a scaled matrix, a reflection.
    let t = edit_of(
        "Panda-glue",
        "[0.03337194267305827, 0.9994430015975029, 0.0, 0.0]",
        "[0.0, 0.0, 0.0, 0.0]",
    );
    refuses(
        &t,
        None,
        "path.orientation.keyframes[1]",
        &["zero quaternion", "no rotation"],
    );
    let rows = |m: [[f64; 3]; 3]| format!("{m:?}");
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut matrices = vec![rows(identity); 28];
    matrices[5] = rows([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]);
    let t = glue_with_orientation(&format!("matrices = [{}]", matrices.join(", ")));
    refuses(
        &t,
        Some("matrices = ["),
        "path.orientation.matrices[5]",
        &["not a rotation matrix", "orthonormal"],
    );
    matrices[5] = rows([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]);
    let t = glue_with_orientation(&format!("matrices = [{}]", matrices.join(", ")));
    refuses(&t, None, "path.orientation.matrices[5]", &["reflection"]);
    // One keyframe per waypoint.
    let t = glue_with_orientation(&format!("matrices = [{}]", vec![rows(identity); 27].join(", ")));
    refuses(
        &t,
        Some("matrices = ["),
        "path.orientation.matrices",
        &["27 keyframes", "28 waypoints", "one keyframe per waypoint"],
    );
    // Freeing every rotation, two, an axis twice, an axis that is none.
    let all = format!(
        "free_axes = [\"x\", \"y\", \"z\"]\nmatrices = [{}]",
        vec![rows(identity); 28].join(", ")
    );
    let t = glue_with_orientation(&all);
    refuses(
        &t,
        Some("free_axes = "),
        "path.orientation.free_axes",
        &["frees every rotation"],
    );
    let t = glue_with_orientation(&all.replace("[\"x\", \"y\", \"z\"]", "[\"x\", \"z\"]"));
    refuses(&t, None, "path.orientation.free_axes", &["one axis or none"]);
    let t = glue_with_orientation(&all.replace("[\"x\", \"y\", \"z\"]", "[\"z\", \"z\"]"));
    refuses(&t, None, "path.orientation.free_axes[1]", &["second time"]);
    let t = glue_with_orientation(&all.replace("[\"x\", \"y\", \"z\"]", "[\"w\"]"));
    refuses(
        &t,
        Some("free_axes = "),
        "path.orientation.free_axes",
        &["unknown variant `w`", "`x`, `y`, `z`"],
    );
    // Neither or both keyframe forms.
    let t = glue_with_orientation("free_axes = [\"z\"]");
    refuses(
        &t,
        None,
        "path.orientation",
        &["missing", "keyframes", "matrices"],
    );
    // The transversal gains: one per held component (four with the spin free).
    let t = edit_of(
        "Panda-glue",
        "kp = [10800.0, 10800.0, 10800.0, 10800.0]",
        "kp = [10800.0, 10800.0, 10800.0, 10800.0, 10800.0]",
    );
    refuses(
        &t,
        None,
        "controller.transversal",
        &["4 transversal axes", "the free tool axis has none"],
    );
    // A pose path on a robot without an orientation output.
    let t = edit_of("S3", "[path]", "[path]");
    let at = t.find("[controller]").expect("S3's controller");
    let t = format!(
        "{}[path.orientation]\nmatrices = [{}]\n\n{}",
        &t[..at],
        vec![rows(identity); 14].join(", "),
        &t[at..]
    );
    refuses(&t, None, "path.orientation", &["URDF arm"]);
}
