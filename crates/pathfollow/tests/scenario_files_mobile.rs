//! URDF arms and mobile manipulators as scenario files (issues 5–7): the runner on a
//! mobile scenario is the loop assembled by hand from its built pieces (bit for bit); a
//! URDF arm on a wheeled base (UR5-husky) follows its path; the other vehicle classes run
//! from files; ρ ≥ 0 builds with its warning; a URDF file relative to the scenario file
//! loads as the shipped one; p = 2 from an explicit mobile start.

mod common;

use pathfollow::experiment::{self as runner, RunHooks};
use pathfollow::scenario::builtin;
use pathfollow::scenario::load;

/// The loop of a CPM-on-a-base scenario assembled by hand from its built pieces.
fn hand_assembled(s: &pathfollow::scenario::Scenario) -> pathfollow::sim::Log {
    use pathfollow::control::PathFollower;
    use pathfollow::sim::Simulator;
    use pathfollow::system::mobile::MobilePlant;
    let sim = common::sim(s);
    let sys = common::mobile_cpm(s);
    let plant = MobilePlant::new(
        sim.plant.build(sys.arm()).expect("arm plant"),
        &sys,
        sim.plant.base.clone(),
    )
    .expect("plant");
    let x0 = plant.initial_state(&sim.x0).expect("x0");
    let limits = sys.limits().clone();
    let d = sys.layout().config_dim();
    let mut controller =
        PathFollower::new(sys, common::path3(s), &common::settings(s), &limits, d).expect("controller");
    let mut simulator = Simulator::new(plant, sim.sensors.clone(), sim.config).expect("simulator");
    simulator.run(&mut controller, &x0, sim.duration).expect("run")
}

/// The runner is the loop assembled by hand on every mobile built-in with the CPM, and
/// only ρ ≥ 0 warns.
#[test]
fn the_mobile_runner_is_the_loop_assembled_by_hand() {
    for name in ["S7", "S7-rho0", "S7-error", "S8", "S8-error", "S9-90", "S9-160"] {
        let s = common::edited(name, |spec| {
            spec.simulation.as_mut().expect("simulation").duration = 30.0;
        });
        let o = runner::run(&s, RunHooks::default()).expect("run");
        let log = hand_assembled(&s);
        println!(
            "{name}: {} steps, steady RMS {:.6} mm (20-30 s)",
            o.log.len(),
            o.measures.as_ref().expect("measures").cross_track.rms_after * 1e3
        );
        assert_eq!(o.log.state, log.state, "{name}: states differ");
        assert_eq!(
            o.extras.warnings.is_empty(),
            name != "S7-rho0",
            "{name}: warnings"
        );
    }
}

#[test]
fn a_urdf_arm_on_a_wheeled_base_follows_its_path() {
    let s = common::scenario("UR5-husky");
    let duration = common::sim(&s).duration;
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
        let s = load::parse(&format!("{kind}.toml"), &text, None)
            .unwrap_or_else(|e| panic!("{kind}: {e}"))
            .edited(|spec| spec.simulation.as_mut().expect("sim").duration = 30.0)
            .expect("edited");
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
    let shipped = common::scenario("UR5");
    assert_eq!(common::sim(&from_file).x0, common::sim(&shipped).x0);
    assert_eq!(common::urdf(&from_file).joints, common::urdf(&shipped).joints);
    let _ = std::fs::remove_dir_all(&dir);
}

/// p = 2 (the output in the plane, (2.15)) from an explicit `kind = "mobile"` start: S7's
/// arm and base on the figure-eight's planar projection, started where S7's file starts.
#[test]
fn a_planar_output_from_an_explicit_mobile_start() {
    let s7 = common::scenario("S7");
    let x0 = common::sim(&s7).x0.clone();
    let (q, base) = (&x0[..4], &x0[4..7]);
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
    let s = load::parse("planar.toml", &text, None).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(&common::sim(&s).x0[..7], &x0[..7], "the explicit start is S7's");
    let s = s
        .edited(|spec| spec.simulation.as_mut().expect("sim").duration = 30.0)
        .expect("edited");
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
