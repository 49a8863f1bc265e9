//! Scenario files in the library: every built-in parses and checks; the embedded S3 file
//! holds exactly the S3 waypoints of `s3::waypoints`; the generic runner on the built-in
//! files reproduces the hand-written scenario runners (S3, S5) exactly; a spec built in
//! code round-trips through TOML; docs/scenarios.md is up to date with the schema.

use pathfollow::scenario::builtin::{self, BUILTINS};
use pathfollow::scenario::load::{self, from_spec};
use pathfollow::scenario::runner::{self, RunHooks};
use pathfollow::scenario::s3::{self, S3Options, WristRange};
use pathfollow::scenario::s5;
use pathfollow::scenario::spec::SimulationSpec;

#[test]
fn every_builtin_parses_and_checks() {
    for b in BUILTINS {
        let s = b.load().unwrap_or_else(|e| panic!("{}: {e}", b.name));
        assert_eq!(s.spec.scenario.name, b.name);
        assert!(!s.spec.scenario.description.is_empty() && !s.spec.scenario.figure.is_empty());
        let analysis = s.spec.analysis.is_some();
        assert_eq!(analysis, matches!(b.name, "S4" | "S6"), "{}", b.name);
        if !analysis {
            assert!(!s.x0.is_empty(), "{}: no initial state", b.name);
            assert!(runner::steps(&s) > 0);
        }
    }
    assert!(builtin::find(builtin::DEFAULT).is_some());
}

#[test]
fn the_embedded_s3_path_is_the_s3_path() {
    let t: toml::Table = toml::from_str(builtin::find("S3").expect("S3").text).expect("TOML");
    let w = t["path"]["waypoints"].as_array().expect("waypoints");
    let expected = s3::waypoints();
    assert_eq!(w.len(), expected.len());
    for (row, e) in w.iter().zip(&expected) {
        let row: Vec<f64> = row
            .as_array()
            .expect("row")
            .iter()
            .map(|x| x.as_float().expect("float"))
            .collect();
        assert_eq!(row, e.as_slice().to_vec(), "waypoints differ (bitwise)");
    }
}

fn with_duration(name: &str, duration: f64) -> load::Scenario {
    let mut spec = builtin::find(name).expect("built-in").load().expect("load").spec;
    let sim: &mut SimulationSpec = spec.simulation.as_mut().expect("simulation");
    sim.duration = duration;
    if let Some(o) = spec.outputs.as_mut() {
        o.settle_time = o.settle_time.min(duration);
    }
    from_spec(&spec, None).expect("check")
}

/// The hand-built S3 of issue 4 (the construction `s3::run` had before scenarios were
/// files), kept as an independent reference for the file-based runner.
fn reference_s3(options: S3Options) -> (pathfollow::sim::Log, pathfollow::sim::metrics::Measures) {
    use pathfollow::control::PathFollower;
    use pathfollow::path::{Curve, Vector};
    use pathfollow::sim::metrics::{MeasureSettings, measure};
    use pathfollow::sim::{IntegratorConfig, SensorConfig, SimConfig, Simulator, Timed};
    use pathfollow::system::uncertainty::Plant;
    use pathfollow::system::{CpmArm, CpmOutput, EulerLagrange, MechanicalModel};
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let path = s3::path().expect("path");
    let (lo, hi) = options.wrist.bounds();
    let y0 = path.curve().point(0, 0.0) + Vector::<3>::new(-0.01, 0.01, -0.015);
    let q0 = arm
        .tool_ik_wrist_joint(&[y0[0], y0[1], y0[2]], 0.5 * (lo + hi), true)
        .expect("ik");
    let limits = arm.limits().clone();
    let plant = if options.model_error {
        s3::plant(&arm).expect("plant")
    } else {
        Plant::perfect(arm.clone())
    };
    let sensors = if options.encoders {
        SensorConfig::cpm_encoders(arm.model())
    } else {
        SensorConfig::exact(4)
    };
    let x0 = plant.initial_state(&q0, &[0.0; 4]).expect("x0");
    let controller = PathFollower::new(
        EulerLagrange::new(arm.clone()),
        path.clone(),
        &s3::settings(options.wrist),
        &limits,
        4,
    )
    .expect("controller");
    let config = SimConfig {
        control_period: s3::PERIOD,
        integrator: IntegratorConfig::Rk4 { max_step: 1e-3 },
        saturate: true,
    };
    let mut sim = Simulator::new(plant, sensors, config).expect("sim");
    let mut timed = Timed::new(controller, sim.steps_for(options.duration));
    let log = sim.run(&mut timed, x0.as_slice(), options.duration).expect("run");
    let measures = measure(
        &log,
        path.curve(),
        &MeasureSettings {
            settle_time: options.settle_time,
            speed_reference: Some(s3::SPEED),
            joint_limits: (&limits.q_min, &limits.q_max),
            length: pathfollow::path::TubeMap::length(&path),
            step_times: Some(&timed.times),
        },
    );
    (log, measures)
}

#[test]
fn the_generic_runner_reproduces_s3() {
    for (name, wrist, model_error, encoders) in [
        ("S3", WristRange::Low, true, true),
        ("S3-high", WristRange::High, true, true),
        ("S3 nominal, exact sensing", WristRange::Low, false, false),
    ] {
        let options = S3Options {
            wrist,
            duration: 12.0,
            model_error,
            encoders,
            ..Default::default()
        };
        // s3::run is the built-in file through the generic runner.
        let generic = s3::run(options).expect("s3::run");
        let (log, reference) = reference_s3(options);
        let (mut a, mut b) = (generic.measures.clone(), reference);
        println!(
            "{name}: file steady RMS {:.6} mm, hand-built {:.6} mm",
            a.cross_track.rms_after * 1e3,
            b.cross_track.rms_after * 1e3
        );
        a.step_time = None;
        b.step_time = None;
        assert_eq!(a, b, "{name}: the file and the hand-built scenario differ");
        assert_eq!(generic.log.state, log.state, "{name}: states differ");
    }
    // And the CLI's path: the built-in loaded by name.
    let file = with_duration("S3", 12.0);
    let cli = runner::run(&file, RunHooks::default()).expect("generic run");
    let api = s3::run(S3Options {
        duration: 12.0,
        ..Default::default()
    })
    .expect("s3::run");
    assert_eq!(cli.log.state, api.log.state);
}

#[test]
fn the_generic_runner_reproduces_s5() {
    let file = builtin::find("S5").expect("S5").load().expect("load");
    let generic = runner::run(&file, RunHooks::default()).expect("generic run");
    let direct = s5::run(&s5::S5Config::default()).expect("s5::run");
    let b = generic.extras.blocks.expect("blocks");
    println!(
        "S5: generic x1 {:.12} (error {:.2e}); s5::run x1 {:.12}",
        b.final_x1, b.x1_error, direct.final_x1
    );
    assert_eq!(b.expected_x1, direct.expected_x1);
    assert!(
        (b.final_x1 - direct.final_x1).abs() < 1e-12,
        "{} vs {}",
        b.final_x1,
        direct.final_x1
    );
    assert!((b.final_eta1 - direct.final_eta1).abs() < 1e-12);
    assert!(b.x1_error < 1e-9);
    assert_eq!(generic.log.len(), direct.log.len());
}

#[test]
fn a_spec_built_in_code_round_trips_through_toml() {
    for b in BUILTINS {
        let s = b.load().expect("load");
        let again = from_spec(&s.spec, None).expect("from_spec");
        assert_eq!(again.spec, s.spec, "{}", b.name);
        assert_eq!(again.x0, s.x0, "{}", b.name);
        let text = toml::to_string(&s.spec).expect("render");
        let reparsed = load::parse("rendered.toml", &text, None).expect("parse rendered");
        assert_eq!(reparsed.spec, s.spec, "{}", b.name);
    }
}

#[test]
fn interruption_stops_the_run_at_the_next_step() {
    use std::sync::atomic::{AtomicBool, AtomicUsize};
    let file = builtin::find("S3").expect("S3").load().expect("load");
    let cancel = AtomicBool::new(true);
    let progress = AtomicUsize::new(0);
    let r = runner::run(
        &file,
        RunHooks {
            progress: Some(&progress),
            cancel: Some(&cancel),
        },
    );
    match r {
        Err(pathfollow::scenario::ScenarioError::Interrupted { t }) => assert_eq!(t, 0.0),
        other => panic!("expected an interruption, got {:?}", other.map(|o| o.log.len())),
    }
    assert_eq!(progress.load(std::sync::atomic::Ordering::Relaxed), 0);
    let done = AtomicUsize::new(0);
    let short = with_duration("S3", 1.0);
    let o = runner::run(
        &short,
        RunHooks {
            progress: Some(&done),
            cancel: None,
        },
    )
    .expect("run");
    assert_eq!(done.load(std::sync::atomic::Ordering::Relaxed), o.log.len());
    assert_eq!(o.log.len(), 50);
}

#[test]
fn docs_are_up_to_date_with_the_schema() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scenarios.md");
    let generated = pathfollow::scenario::docs::markdown() + "\n";
    if std::env::var_os("UPDATE_SCENARIO_DOCS").is_some() {
        std::fs::write(&path, &generated).expect("write docs/scenarios.md");
    }
    let current = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        current == generated,
        "docs/scenarios.md is out of date: run UPDATE_SCENARIO_DOCS=1 cargo test -p pathfollow --test scenario_files"
    );
    for key in [
        "duration",
        "period",
        "settle_time",
        "waypoints",
        "preferred",
        "radians",
        "rho",
        "x1_limits",
    ] {
        assert!(generated.contains(key), "docs lack {key}");
    }
}

/// The hand-built Chapter 3 run of issue 4 (what `s1::run` and `s2::run` did before
/// scenarios were files): S1's model error, the CPM's encoders, 20 ms, RK4 at 1 ms.
fn reference_circle<C: pathfollow::sim::Controller>(
    circle: &pathfollow::scenario::s1::CircleSpec,
    q0: [f64; 4],
    duration: f64,
    settle_time: f64,
    controller: C,
) -> (
    pathfollow::sim::metrics::Measures,
    pathfollow::sim::metrics::Stats,
) {
    use pathfollow::scenario::plants::ModelError;
    use pathfollow::scenario::s1::SPEED;
    use pathfollow::sim::metrics::{MeasureSettings, measure};
    use pathfollow::sim::{IntegratorConfig, SensorConfig, SimConfig, Simulator, Timed};
    use pathfollow::system::params::CPM_CONTROL_PERIOD;
    use pathfollow::system::{CpmArm, CpmOutput, MechanicalModel};
    let arm = CpmArm::representative(CpmOutput::WristPose);
    let plant = ModelError::default().plant(&arm).expect("plant");
    let config = SimConfig {
        control_period: CPM_CONTROL_PERIOD,
        integrator: IntegratorConfig::Rk4 { max_step: 1e-3 },
        saturate: true,
    };
    let mut sim = Simulator::new(plant, SensorConfig::cpm_encoders(arm.model()), config).expect("sim");
    let x0 = sim.plant().initial_state(&q0, &[0.0; 4]).expect("x0");
    let mut timed = Timed::new(controller, sim.steps_for(duration));
    let log = sim.run(&mut timed, x0.as_slice(), duration).expect("run");
    let limits = arm.limits();
    let settings = MeasureSettings {
        settle_time,
        speed_reference: Some(SPEED),
        joint_limits: (&limits.q_min, &limits.q_max),
        length: std::f64::consts::TAU * circle.radius,
        step_times: Some(&timed.times),
    };
    let measures = measure(&log, &circle.curve().expect("curve"), &settings);
    let position = measure(&log, &circle.position_curve().expect("curve"), &settings).cross_track;
    (measures, position)
}

#[test]
fn the_generic_runner_reproduces_s1_and_s2() {
    use pathfollow::control::PathFollower;
    use pathfollow::control::baseline::{CpmPathReference, PidSettings, TrajectoryPid};
    use pathfollow::scenario::{s1, s2};
    use pathfollow::system::{CpmArm, CpmOutput, EulerLagrange, MechanicalModel};
    let close = |name: &str, a: f64, b: f64| {
        println!("{name}: file {a:.9e}, hand-built {b:.9e}");
        assert!((a - b).abs() <= 1e-9 * b.abs().max(1e-6), "{name}: {a} vs {b}");
    };
    let arm = CpmArm::representative(CpmOutput::WristPose);
    let ik = |circle: &s1::CircleSpec, lambda: f64, offset: [f64; 4]| {
        let y = circle.point(lambda, offset);
        arm.pose_ik(&[y[0], y[1], y[2]], y[3], true).expect("IK")
    };
    for variant in [s1::S1Variant::Robust, s1::S1Variant::Pd] {
        let mut options = s1::S1Options::new(variant);
        options.duration = 6.0;
        // s1::run is the built-in file through the generic runner.
        let file = s1::run(&options).expect("s1::run");
        let q0 = ik(&s1::CIRCLE, options.start_lambda, options.start_offset);
        let settings = options.gains.settings(variant == s1::S1Variant::Robust);
        let follower = PathFollower::new(
            EulerLagrange::new(arm.clone()),
            s1::CIRCLE.level_set().expect("level set"),
            &settings,
            arm.limits(),
            4,
        )
        .expect("controller");
        let (m, p) = reference_circle(&s1::CIRCLE, q0, 6.0, options.settle_time, follower);
        let name = format!("S1 {variant:?}");
        close(
            &name,
            file.measures.cross_track.rms_after,
            m.cross_track.rms_after,
        );
        close(&name, file.measures.cross_track.max, m.cross_track.max);
        close(&name, file.position_cross_track.rms_after, p.rms_after);
    }
    for variant in [s2::S2Variant::PathFollowing, s2::S2Variant::TrajectoryTracking] {
        let mut options = s2::S2Options::new(variant);
        options.duration = 7.0;
        let file = s2::run(&options).expect("s2::run");
        let q0 = ik(&s2::CIRCLE, options.start_lambda, options.offset());
        let (m, _) = match variant {
            s2::S2Variant::PathFollowing => {
                let follower = PathFollower::new(
                    EulerLagrange::new(arm.clone()),
                    s2::CIRCLE.level_set().expect("level set"),
                    &options.gains.settings(true),
                    arm.limits(),
                    4,
                )
                .expect("controller");
                reference_circle(&s2::CIRCLE, q0, 7.0, options.settle_time, follower)
            }
            s2::S2Variant::TrajectoryTracking => {
                let reference = CpmPathReference::new(
                    arm.clone(),
                    s2::CIRCLE.curve().expect("curve"),
                    0.0,
                    s1::SPEED / s2::CIRCLE.radius,
                    true,
                )
                .expect("reference");
                let limits = arm.limits();
                let pid = TrajectoryPid::new(
                    &PidSettings::cpm(&arm, &q0),
                    reference,
                    &limits.u_min,
                    &limits.u_max,
                )
                .expect("pid");
                reference_circle(&s2::CIRCLE, q0, 7.0, options.settle_time, pid)
            }
        };
        let name = format!("S2 {variant:?}");
        close(&name, file.max_distance(), m.cross_track.max);
        close(
            &name,
            file.run.measures.cross_track.rms_after,
            m.cross_track.rms_after,
        );
    }
}

/// A planar 3-link arm (Example 4's) following S6's circle at 0.2 m/s from a start off
/// it: the planar branch of the runner, from a file written here. The bias is zero: with
/// the default joint-limit bias on the default ±π limits the elbow leaves its range, the
/// bias (4.18) drives the torques into their ±10 N·m clamp and the steady error is
/// ≈ 1 mm (saturation breaks the exact linearization).
const PLANAR: &str = r#"
[scenario]
name = "planar-circle"

[robot]
model = "planar"
links = 3

[path]
kind = "circle"
center = [1.5, 0.0]
radius = 0.5
axis1 = [1.0, 0.0]
axis2 = [0.0, 1.0]

[controller.redundancy]
bias = { kind = "zero" }

[controller.tangential]
law = "speed_pi"
kp = 4.0
ki = 4.0
reference = { profile = "smooth_start", speed = 0.2, rise_time = 1.0 }

[controller.transversal]
law = "pd"
kp = [25.0]
kd = [10.0]

[simulation]
duration = 12.0
period = 0.01
initial = { kind = "joints", q = [1.0, -2.0, 1.1] }

[outputs]
settle_time = 6.0
"#;

#[test]
fn a_planar_arm_follows_a_circle_from_a_file() {
    // Perfect model and sensors: what remains after convergence is the zero-order hold's
    // error, which shrinks with the period.
    let run_at = |period: &str| {
        let text = PLANAR.replace("period = 0.01", &format!("period = {period}"));
        let s = load::parse("planar.toml", &text, None).expect("parse");
        runner::run(&s, RunHooks::default()).expect("run")
    };
    let (coarse, fine) = (run_at("0.01"), run_at("0.002"));
    let initial = coarse.extras.initial_cross_track.expect("initial");
    for (name, o) in [("10 ms", &coarse), ("2 ms", &fine)] {
        let m = o.measures.as_ref().expect("measures");
        println!(
            "planar {name}: cross-track at start {:.1} mm, steady RMS {:.3} mm, laps {:.2}, saturated {:.1} %",
            initial * 1e3,
            m.cross_track.rms_after * 1e3,
            m.laps,
            m.saturated_fraction * 100.0
        );
        assert!(m.laps > 0.5, "{name}: laps {}", m.laps);
    }
    let (a, b) = (
        coarse.measures.as_ref().expect("m").cross_track.rms_after,
        fine.measures.as_ref().expect("m").cross_track.rms_after,
    );
    assert!(initial > 0.05, "the start is off the circle");
    assert!(a < 1e-3 * initial, "10 ms: steady RMS {a} m from {initial} m");
    assert!(
        b < a / 3.0,
        "the residual is the hold's: {b} m at 2 ms vs {a} m at 10 ms"
    );
    assert_eq!(coarse.log.len(), 1200);
}

#[test]
fn a_ranges_plant_is_drawn_from_its_seed() {
    use pathfollow::scenario::spec::{EffectRangesSpec, PlantSpec, ScalingRangesSpec};
    let run_with = |seed: u64| {
        let mut spec = builtin::find("S3").expect("S3").load().expect("load").spec;
        spec.plant = Some(PlantSpec::Ranges {
            scaling: ScalingRangesSpec {
                mass: [0.7, 1.3],
                motor_gain: [0.8, 1.2],
                ..Default::default()
            },
            effects: EffectRangesSpec::default(),
            seed,
            base: None,
        });
        let sim = spec.simulation.as_mut().expect("simulation");
        sim.duration = 2.0;
        spec.outputs.as_mut().expect("outputs").settle_time = 1.0;
        let s = from_spec(&spec, None).expect("check");
        runner::run(&s, RunHooks::default()).expect("run").log.state
    };
    let (a, b, c) = (run_with(1), run_with(1), run_with(2));
    assert_eq!(a, b, "the same seed draws the same plant");
    assert_ne!(a, c, "another seed draws another plant");
}
