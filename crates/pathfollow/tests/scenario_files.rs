//! Scenario files in the library: every built-in parses and builds; the runner on a
//! built scenario is the loop one assembles by hand from its built pieces (S1, S2-pid,
//! S3: the level-set, trajectory-tracking and frame branches); a spec built in code
//! round-trips through TOML; interruption and progress; docs/scenarios.md is up to date
//! with the schema; files written here run the planar arm and a ranges plant.

mod common;

use pathfollow::experiment::{self as runner, RunHooks};
use pathfollow::scenario::builtin::{self, BUILTINS};
use pathfollow::scenario::load::{self, from_spec};

#[test]
fn every_builtin_parses_and_builds() {
    for b in BUILTINS {
        let s = b.load().unwrap_or_else(|e| panic!("{}: {e}", b.name));
        assert_eq!(s.spec.scenario.name, b.name);
        assert!(!s.spec.scenario.description.is_empty() && !s.spec.scenario.figure.is_empty());
        let analysis = s.spec.analysis.is_some();
        assert_eq!(analysis, matches!(b.name, "S4" | "S6"), "{}", b.name);
        assert_eq!(analysis, s.simulation().is_err(), "{}", b.name);
        if let Ok(sim) = s.simulation() {
            assert!(!sim.x0.is_empty(), "{}: no initial state", b.name);
            assert!(sim.steps() > 0);
        }
    }
    assert!(builtin::find(builtin::DEFAULT).is_some());
}

fn with_duration(name: &str, duration: f64) -> pathfollow::scenario::Scenario {
    common::edited(name, |spec| {
        spec.simulation.as_mut().expect("simulation").duration = duration;
        if let Some(o) = spec.outputs.as_mut() {
            o.settle_time = o.settle_time.min(0.5 * duration);
        }
    })
}

/// The loop of a fixed-base CPM scenario assembled by hand from the scenario's built
/// pieces (plant, sensors, loop settings, controller, x0), without the runner.
fn hand_assembled(s: &pathfollow::scenario::Scenario) -> pathfollow::sim::Log {
    use nalgebra::Vector3;
    use pathfollow::control::PathFollower;
    use pathfollow::control::baseline::{CpmPathReference, TrajectoryPid};
    use pathfollow::path::file::PathByDimension;
    use pathfollow::path::level_set::LevelSetCircle;
    use pathfollow::scenario::built::{ControllerChoice, SimPath};
    use pathfollow::sim::{Controller, Simulator};
    use pathfollow::system::{EulerLagrange, MechanicalModel};
    fn loop_of<C: Controller>(sim: &pathfollow::scenario::Simulation, controller: C) -> pathfollow::sim::Log {
        let Robot::Cpm(arm) = &sim.robot else {
            panic!("the CPM")
        };
        let plant = sim.plant.build(arm).expect("plant");
        let x0 = plant.initial_state(&sim.x0[..4], &sim.x0[4..]).expect("x0");
        let mut simulator = Simulator::new(plant, sim.sensors.clone(), sim.config).expect("simulator");
        let mut controller = controller;
        simulator
            .run(&mut controller, x0.as_slice(), sim.duration)
            .expect("run")
    }
    use pathfollow::scenario::built::Robot;
    let sim = common::sim(s);
    let arm = common::cpm(s);
    let limits = arm.limits().clone();
    let model = EulerLagrange::new(arm.clone());
    match (&sim.controller, &sim.path) {
        (ControllerChoice::PathFollowing(settings), SimPath::LevelSet { circle, .. }) => {
            let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
            let level = LevelSetCircle::<4>::new(
                v(circle.center),
                circle.radius,
                v(circle.axis1),
                v(circle.axis2),
                &circle.psi,
            )
            .expect("level set");
            loop_of(
                sim,
                PathFollower::new(model, level, settings, &limits, 4).expect("controller"),
            )
        }
        (ControllerChoice::PathFollowing(settings), SimPath::Frame(_)) => {
            let path = common::path3(s);
            loop_of(
                sim,
                PathFollower::new(model, path, settings, &limits, 4).expect("controller"),
            )
        }
        (ControllerChoice::TrajectoryPid { pid, lambda0, rate }, SimPath::Frame(p)) => {
            let PathByDimension::P4(path) = &p.path else {
                panic!("R⁴")
            };
            let reference = CpmPathReference::new(arm.clone(), path.curve().clone(), *lambda0, *rate, true)
                .expect("reference");
            loop_of(
                sim,
                TrajectoryPid::new(pid, reference, &limits.u_min, &limits.u_max).expect("pid"),
            )
        }
        _ => panic!("not a fixed-base CPM scenario"),
    }
}

/// The runner is the loop assembled by hand, bit for bit, on every fixed-base CPM branch.
#[test]
fn the_runner_is_the_loop_assembled_by_hand() {
    for name in ["S1", "S2-pid", "S3", "S3-high"] {
        let s = with_duration(name, 6.0);
        let o = runner::run(&s, RunHooks::default()).expect("run");
        let log = hand_assembled(&s);
        println!(
            "{name}: {} steps, steady RMS {:.6} mm",
            o.log.len(),
            o.measures.as_ref().expect("measures").cross_track.rms_after * 1e3
        );
        assert_eq!(o.log.state, log.state, "{name}: states differ");
        assert_eq!(o.log.input_dim, log.input_dim);
    }
}

#[test]
fn a_spec_built_in_code_round_trips_through_toml() {
    for b in BUILTINS {
        let s = b.load().expect("load");
        let again = from_spec(&s.spec, None).expect("from_spec");
        assert_eq!(again.spec, s.spec, "{}", b.name);
        if let (Ok(a), Ok(b0)) = (again.simulation(), s.simulation()) {
            assert_eq!(a.x0, b0.x0, "{}", b.name);
        }
        let text = toml::to_string(&s.spec).expect("render");
        let reparsed = load::parse("rendered.toml", &text, None).expect("parse rendered");
        assert_eq!(reparsed.spec, s.spec, "{}", b.name);
    }
}

#[test]
fn interruption_stops_the_run_at_the_next_step() {
    use std::sync::atomic::{AtomicBool, AtomicUsize};
    let file = common::scenario("S3");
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
        let mut spec = builtin::spec("S3").expect("S3");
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
