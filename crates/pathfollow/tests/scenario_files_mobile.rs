//! URDF arms and mobile manipulators as scenario files (issues 5–7): the built-in files
//! S7, S7-rho0, S7-error, S8, S8-error, S9-90, S9-160, Panda and UR5 reproduce their Rust builders
//! (`s7::run`, `s8::run`, `s9::run`, `panda::run`, `ur5::run`) through the one generic
//! runner (cross-track RMS to 1e-12: the translation into files is exact); a URDF arm on
//! a wheeled base (UR5-husky) follows its path; the other vehicle classes run from files;
//! ρ ≥ 0 builds with its warning; a URDF file relative to the scenario file loads.

use pathfollow::scenario::builtin;
use pathfollow::scenario::load::{self, from_spec};
use pathfollow::scenario::panda::{self, ArmRunOptions};
use pathfollow::scenario::runner::{self, Outcome, RunHooks};
use pathfollow::scenario::s7::{self, MobileOptions};
use pathfollow::scenario::{s8, s9, ur5};
use pathfollow::sim::metrics::Measures;

fn with_duration(name: &str, duration: f64) -> load::Scenario {
    let mut spec = builtin::find(name).expect("built-in").load().expect("load").spec;
    let sim = spec.simulation.as_mut().expect("simulation");
    sim.duration = duration;
    if let Some(o) = spec.outputs.as_mut() {
        o.settle_time = o.settle_time.min(duration);
    }
    from_spec(&spec, None).expect("check")
}

fn run_file(name: &str, duration: f64) -> Outcome {
    runner::run(&with_duration(name, duration), RunHooks::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn same(name: &str, file: &Measures, rust: &Measures) {
    let (a, b) = (file.cross_track.rms_after, rust.cross_track.rms_after);
    println!(
        "{name}: file steady RMS {:.9} mm, Rust builder {:.9} mm (|Δ| = {:.1e} m), max {:.4} mm",
        a * 1e3,
        b * 1e3,
        (a - b).abs(),
        file.cross_track.max * 1e3
    );
    assert!(a.is_finite() && a > 0.0, "{name}: RMS {a}");
    assert!((a - b).abs() < 1e-12, "{name}: file {a} vs Rust {b}");
    assert!(
        (file.cross_track.max - rust.cross_track.max).abs() < 1e-12,
        "{name}: max"
    );
    assert_eq!(file.joint_limit_violations, rust.joint_limit_violations, "{name}");
}

#[test]
fn the_mobile_files_reproduce_the_rust_builders() {
    // 30 s: the start, the convergence and a third of a lap; settle at 20 s as S7-S9.
    let d = 30.0;
    let o = |rho: f64| MobileOptions {
        rho,
        duration: d,
        settle_time: 20.0,
        ..Default::default()
    };
    let backing = |rho: f64| MobileOptions {
        initial_heading: s7::START_HEADING,
        ..o(rho)
    };
    let cases: Vec<(&str, s7::MobileRun)> = vec![
        ("S7", s7::run(backing(-10.0)).expect("s7")),
        ("S7-rho0", s7::run(backing(0.0)).expect("s7 rho 0")),
        (
            "S7-error",
            s7::run(MobileOptions {
                model_error: true,
                ..backing(-10.0)
            })
            .expect("s7 model error"),
        ),
        (
            "S8",
            s8::run(MobileOptions {
                duration: d,
                ..s8::options()
            })
            .expect("s8"),
        ),
        (
            "S8-error",
            s8::run(MobileOptions {
                duration: d,
                model_error: true,
                ..s8::options()
            })
            .expect("s8 model error"),
        ),
        ("S9-90", s9::run(s9::WAIST[0], o(-10.0)).expect("s9 90")),
        ("S9-160", s9::run(s9::WAIST[1], o(-10.0)).expect("s9 160")),
    ];
    for (name, rust) in cases {
        let file = run_file(name, d);
        same(name, file.measures.as_ref().expect("measures"), &rust.measures);
        assert_eq!(file.log.len(), rust.log.len());
        let m = file.extras.mobile.as_ref().expect("mobile measures");
        let r = &rust.mobile;
        assert!(
            (m.heading_change - r.heading_change).abs() < 1e-12,
            "{name}: heading {} vs {}",
            m.heading_change,
            r.heading_change
        );
        assert_eq!(m.reversals, r.reversals, "{name}");
        assert_eq!(m.steering_saturated_steps, r.steering_saturated_steps, "{name}");
        assert!((m.steering_max - r.steering_max).abs() < 1e-12, "{name}");
        // The waist's reference is the centre of the file's preferred range (equal to
        // the builder's angle to rounding).
        assert!(
            (m.waist_max_deviation - r.waist_max_deviation).abs() < 1e-9,
            "{name}"
        );
        // The base distance is measured from the path's centroid, (0, 1.5) for S7-S9.
        assert_eq!(m.per_lap.len(), r.per_lap.len());
        for (a, b) in m.per_lap.iter().zip(&r.per_lap) {
            assert!((a.base_distance - b.base_distance).abs() < 1e-9, "{name}");
        }
        assert_eq!(file.extras.warnings, rust.warnings, "{name}: warnings");
        assert_eq!(file.extras.warnings.is_empty(), name != "S7-rho0", "{name}");
    }
}

#[test]
fn the_urdf_arm_files_reproduce_the_rust_builders() {
    let options = ArmRunOptions::default();
    let rust = panda::run(options).expect("panda::run");
    let file = run_file("Panda", options.duration);
    same("Panda", file.measures.as_ref().expect("measures"), &rust.measures);
    let rms = rust.measures.cross_track.rms_after;
    assert!(rms < 1e-3, "Panda steady RMS {rms} under ±20 % inertial error");
    let s = builtin::find("Panda").expect("Panda").load().expect("load");
    assert_eq!(&s.x0[..7], rust.q0.as_slice(), "the IK start");
    let options = ArmRunOptions {
        duration: 6.0,
        ..Default::default()
    };
    let rust = ur5::run(options).expect("ur5::run");
    let file = run_file("UR5", options.duration);
    same("UR5", file.measures.as_ref().expect("measures"), &rust.measures);
}

#[test]
fn a_urdf_arm_on_a_wheeled_base_follows_its_path() {
    let s = builtin::find("UR5-husky")
        .expect("UR5-husky")
        .load()
        .expect("load");
    let duration = s.spec.simulation.as_ref().expect("sim").duration;
    let o = runner::run(&s, RunHooks::default()).expect("run");
    let m = o.measures.as_ref().expect("measures");
    let mobile = o.extras.mobile.as_ref().expect("mobile");
    println!(
        "UR5-husky ({duration} s): steady RMS {:.4} mm, max after settling {:.4} mm, laps {:.2}, joint-limit steps {}, \
         heading change {:.2} rad, per-lap base distance {:?}",
        m.cross_track.rms_after * 1e3,
        m.cross_track.max_after * 1e3,
        m.laps,
        m.joint_limit_violations,
        mobile.heading_change,
        mobile.per_lap.iter().map(|l| l.base_distance).collect::<Vec<_>>()
    );
    assert!(
        m.cross_track.rms_after < 1e-3,
        "steady RMS {}",
        m.cross_track.rms_after
    );
    // 130 s at 0.1 m/s: 0.9 laps of the 14.2 m figure-eight.
    assert!(m.laps > 0.85, "laps {}", m.laps);
    assert_eq!(m.joint_limit_violations, 0);
    // The base stays with the path (within its 1.5 m half-width plus the arm's reach and
    // the base's own size) and does not spin: |Δθ| below a full turn.
    let far = mobile.per_lap.iter().map(|l| l.base_distance).fold(0.0, f64::max);
    assert!(far < 3.0, "base {far} m from the path's centre");
    assert!(mobile.heading_change.abs() < std::f64::consts::TAU);
}

/// A `[vehicle]` of every class mounts the CPM from a file (S7 with the vehicle swapped).
#[test]
fn every_vehicle_class_runs_from_a_file() {
    let base = builtin::find("S7").expect("S7").text;
    for (kind, extra, inputs) in [
        ("omnidirectional", "", 7),
        ("two_steering", "", 7),
        ("car_like", "mount_offset = [1.0, 0.0]", 6),
    ] {
        let text = base.replacen("kind = \"unicycle\"\n", &format!("kind = \"{kind}\"\n"), 1);
        // The car keeps S7's right-facing arm, on its front axle and facing along the
        // path: over these 30 s (the first lobe) it follows so; the others start as S7.
        let text = if extra.is_empty() {
            text
        } else {
            text.replacen("mount_offset = [-0.12, 0.0]", extra, 1).replacen(
                "heading = 3.141592653589793",
                "heading = 0.0",
                1,
            )
        };
        let weights = vec!["1.0"; inputs].join(", ");
        let text = text.replacen(
            "weights = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]",
            &format!("weights = [{weights}]"),
            1,
        );
        let mut s =
            load::parse(&format!("{kind}.toml"), &text, None).unwrap_or_else(|e| panic!("{kind}: {e}"));
        s.spec.simulation.as_mut().expect("sim").duration = 30.0;
        let s = from_spec(&s.spec, None).expect("check");
        let o = runner::run(&s, RunHooks::default()).unwrap_or_else(|e| panic!("{kind}: {e}"));
        let m = o.measures.as_ref().expect("measures");
        println!(
            "{kind}: steady RMS {:.4} mm (20-30 s), max {:.2} mm",
            m.cross_track.rms_after * 1e3,
            m.cross_track.max * 1e3
        );
        assert_eq!(o.log.input_dim, inputs, "{kind}");
        assert!(
            m.cross_track.rms_after < 1e-3,
            "{kind}: {}",
            m.cross_track.rms_after
        );
    }
}

#[test]
fn a_urdf_file_relative_to_the_scenario_loads_as_the_shipped_one() {
    let dir = std::env::temp_dir().join(format!("pathfollow-urdf-file-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("arms")).expect("mkdir");
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ur5.urdf");
    std::fs::copy(&urdf, dir.join("arms/my_ur5.urdf")).expect("copy");
    let text =
        builtin::find("UR5")
            .expect("UR5")
            .text
            .replacen("urdf = \"ur5\"", "file = \"arms/my_ur5.urdf\"", 1);
    let file = dir.join("ur5.toml");
    std::fs::write(&file, text).expect("write");
    let from_file = load::load_file(&file).expect("load");
    let shipped = builtin::find("UR5").expect("UR5").load().expect("load");
    assert_eq!(from_file.x0, shipped.x0);
    assert_eq!(
        from_file.urdf.as_ref().expect("urdf").joints,
        shipped.urdf.as_ref().expect("urdf").joints
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// p = 2 (the output in the plane, (2.15)) from an explicit `kind = "mobile"` start: S7's
/// arm and base on the figure-eight's planar projection, started where S7's file starts.
#[test]
fn a_planar_output_from_an_explicit_mobile_start() {
    let s7 = builtin::find("S7").expect("S7").load().expect("load");
    let (q, base) = (&s7.x0[..4], &s7.x0[4..7]);
    let text = builtin::find("S7").expect("S7").text;
    // The waypoints without their height.
    let text = text.replace(", 0.4],", "],").replacen("\np = 3", "\np = 2", 1);
    let from = text.find("kind = \"base_near_path\"").expect("start");
    let to = text.find("[outputs]").expect("outputs");
    let text = format!(
        "{}kind = \"mobile\"\nq = {q:?}\nbase = {base:?}\n\n{}",
        &text[..from],
        &text[to..]
    );
    let text = text
        .replace("kp = [192.0, 192.0]", "kp = [192.0]")
        .replace("kd = [24.0, 24.0]", "kd = [24.0]")
        .replace("ki = [512.0, 512.0]", "ki = [512.0]");
    let mut s = load::parse("planar.toml", &text, None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(&s.x0[..7], &s7.x0[..7], "the explicit start is S7's");
    s.spec.simulation.as_mut().expect("sim").duration = 30.0;
    let s = from_spec(&s.spec, None).expect("check");
    let o = runner::run(&s, RunHooks::default()).expect("run");
    let m = o.measures.as_ref().expect("measures");
    println!(
        "S7 with p = 2: initial distance {:.2} mm, steady RMS {:.4} mm (20-30 s)",
        o.extras.initial_cross_track.expect("initial") * 1e3,
        m.cross_track.rms_after * 1e3
    );
    assert_eq!(o.log.output_dim, 2);
    assert!((o.extras.initial_cross_track.expect("initial") - 0.03).abs() < 1e-3);
    assert!(m.cross_track.rms_after < 1e-3, "{}", m.cross_track.rms_after);
}
