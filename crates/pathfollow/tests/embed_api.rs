//! The embedding API ([`pathfollow::embed`]): the status through a run (approaching →
//! on the path; finished at rest at the end of an open path), bad input refused naming
//! the problem, bad options refused naming the option, and the followers of the
//! built-in scenarios.

use pathfollow::prelude::*;
use pathfollow::sim::{Integrator, IntegratorConfig};
use pathfollow::system::DynamicalSystem;
use pathfollow::system::ik::start_configuration;
use pathfollow::system::kinematic::{
    CommandInterface, KinematicPlant, KinematicPlantSettings, VelocityResponse,
};
use pathfollow::system::urdf::ShippedUrdf;

const CIRCLE: &str = r#"
[path]
kind = "circle"
center = [0.5, 0.0, 0.45]
radius = 0.08
axis1 = [0.0, 1.0, 0.0]
axis2 = [0.0, 0.0, 1.0]
"#;

/// An open spline in front of the UR5.
const S_CURVE: &str = r#"
[path]
kind = "spline"
closed = false
frame = "auto"
waypoints = [[0.45, 0.00, 0.38], [0.52, 0.06, 0.35], [0.48, 0.14, 0.33], [0.55, 0.22, 0.35]]
"#;

const ELBOW_UP: [f64; 6] = [0.0, -1.4, 1.6, -1.8, -1.57, 0.0];

fn panda() -> UrdfArm {
    let urdf = UrdfOptions {
        output_link: Some("panda_hand_tcp".into()),
        locked: vec![
            ("panda_finger_joint1".into(), 0.02),
            ("panda_finger_joint2".into(), 0.02),
        ],
        ..UrdfOptions::default()
    };
    load_urdf_str(ShippedUrdf::Panda.text(), &urdf).expect("Panda")
}

fn ur5() -> UrdfArm {
    let urdf = UrdfOptions {
        output_link: Some("ee_link".into()),
        ..UrdfOptions::default()
    };
    load_urdf_str(ShippedUrdf::Ur5.text(), &urdf).expect("UR5")
}

fn circle() -> LoadedPath {
    pathfollow::path::file::parse("circle", CIRCLE).expect("circle")
}

fn s_curve() -> LoadedPath {
    pathfollow::path::file::parse("s-curve", S_CURVE).expect("s-curve")
}

/// The Panda at rest with its tool at `start`.
fn panda_at(arm: &UrdfArm, start: [f64; 3]) -> [f64; 14] {
    let q0 = start_configuration(&arm.model, &start, &arm.mid_configuration()).expect("IK");
    let mut x = [0.0; 14];
    x[..7].copy_from_slice(&q0);
    x
}

#[test]
fn the_torque_follower_approaches_from_off_the_path_and_gets_on_it() {
    let arm = panda();
    let mut f: TorqueFollower = TorqueFollower::new(&arm, &circle(), &Options::default()).expect("follower");
    let robot = EulerLagrange::new(arm.model.clone());
    let mut ws = robot.workspace();
    let mut rk4 = Integrator::new(IntegratorConfig::Rk4 { max_step: 1e-3 }, 14).expect("RK4");
    // 5 mm off the circle's top, on its normal.
    let mut x = panda_at(&arm, [0.5, 0.0, 0.535]);
    let mut u = [0.0; 7];
    let mut statuses = Vec::new();
    for k in 0..400 {
        let t = k as f64 * 1e-3;
        statuses.push(f.step(t, &x[..7], &x[7..], &mut u).expect("step"));
        rk4.advance(&robot, &mut ws, &u, &mut x, t, 1e-3)
            .expect("advance");
    }
    assert!(
        matches!(statuses[0], Status::Approaching | Status::Saturated),
        "{:?}",
        statuses[0]
    );
    // The approach may overshoot the 1 mm band once; from 0.2 s on it stays on the path.
    assert!(
        statuses[200..].iter().all(|&s| s == Status::OnPath),
        "{statuses:?}"
    );
    assert!(f.cross_track() <= StatusOptions::default().on_path);
    assert!(f.travelled() > 0.0, "moved along: {}", f.travelled());
}

/// Runs a velocity follower of the UR5 on the ideal kinematic plant for `steps` at 500 Hz;
/// returns the statuses and the last measured state.
fn ur5_run(f: &mut KinematicFollower, start: [f64; 3], steps: usize) -> (Vec<Status>, Vec<f64>) {
    let arm = ur5();
    let robot = KinematicPlant::new(
        arm.model.clone(),
        KinematicPlantSettings {
            command: CommandInterface::Velocity,
            response: VelocityResponse::Lag { tau: vec![0.01; 6] },
            velocity_limits: vec![f64::INFINITY; 6],
            acceleration_limits: None,
        },
    )
    .expect("plant");
    let mut ws = robot.workspace();
    let mut rk4 = Integrator::new(IntegratorConfig::Rk4 { max_step: 1e-3 }, robot.state_dim()).expect("RK4");
    let q0 = start_configuration(&arm.model, &start, &ELBOW_UP).expect("IK");
    let mut x = robot.initial_state(&q0).expect("x0");
    let mut u = [0.0; 6];
    let mut statuses = Vec::new();
    for k in 0..steps {
        let t = k as f64 * 0.002;
        statuses.push(f.step(t, &x[..6], &x[6..12], &mut u).expect("step"));
        rk4.advance(&robot, &mut ws, &u, &mut x, t, 0.002)
            .expect("advance");
    }
    (statuses, x)
}

#[test]
fn the_kinematic_follower_finishes_at_rest_at_the_end_of_an_open_path() {
    let arm = ur5();
    let options = Options {
        speed: 0.15,
        rise_time: 0.2,
        preferred_ranges: ELBOW_UP
            .iter()
            .enumerate()
            .map(|(j, c)| (j, c - 0.6, c + 0.6))
            .collect(),
        ..Options::default()
    };
    let mut f: KinematicFollower = KinematicFollower::new(&arm, &s_curve(), &options).expect("follower");
    let length = f.remaining();
    assert!(
        length.is_infinite(),
        "before the first step the run has no target"
    );
    // On the path's first point: the run is the whole open path.
    let (statuses, x) = ur5_run(&mut f, [0.45, 0.0, 0.38], 2000);
    let done = statuses
        .iter()
        .position(|&s| s == Status::Finished)
        .expect("never finished");
    assert!(
        statuses[done..].iter().all(|&s| s == Status::Finished),
        "finished stays finished"
    );
    assert!(f.is_finished());
    let o = StatusOptions::default();
    assert!(f.remaining() <= o.arrival, "{} m to go", f.remaining());
    let report = f.report().expect("a report");
    let path_length = TubeMap::length(f.controller().path());
    assert!(
        (report.tube.eta1() - path_length).abs() <= o.arrival,
        "η1 {} of {path_length}",
        report.tube.eta1()
    );
    // At rest: the measured joint speeds after 1 s of holding are tiny.
    let speed = x[6..12].iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(speed < 1e-3, "joint speed {speed} rad/s at the end");
    assert!(f.cross_track() <= o.on_path);
}

#[test]
fn a_speed_override_of_zero_stops_the_tool_on_the_path() {
    let arm = ur5();
    let options = Options {
        rise_time: 0.2,
        preferred_ranges: ELBOW_UP
            .iter()
            .enumerate()
            .map(|(j, c)| (j, c - 0.6, c + 0.6))
            .collect(),
        ..Options::default()
    };
    let mut f: KinematicFollower = KinematicFollower::new(&arm, &s_curve(), &options).expect("follower");
    f.set_speed_override(0.0);
    let (statuses, _) = ur5_run(&mut f, [0.45, 0.0, 0.38], 300);
    assert!(f.travelled().abs() < 1e-4, "travelled {} m", f.travelled());
    assert_eq!(statuses.last(), Some(&Status::OnPath));
    assert!(!f.is_finished());
}

#[test]
fn bad_measurements_are_refused_naming_the_problem_and_leave_u_untouched() {
    let arm = panda();
    let mut f: TorqueFollower = TorqueFollower::new(&arm, &circle(), &Options::default()).expect("follower");
    let x = panda_at(&arm, [0.5, 0.0, 0.53]);
    let (q, qdot) = (&x[..7], &x[7..]);
    let mut u = [7.0; 7];
    let cases: [(&[f64], &[f64], usize, &str); 3] = [
        (&q[..6], qdot, 7, "q"),
        (q, &qdot[..5], 7, "q̇"),
        (q, qdot, 8, "u"),
    ];
    for (q, qdot, m, what) in cases {
        let mut buf = vec![7.0; m];
        match f.step(0.0, q, qdot, &mut buf) {
            Err(StepError::WrongLength {
                what: w,
                expected,
                found,
            }) => {
                assert_eq!(w, what);
                assert_eq!(expected, 7);
                assert_ne!(found, 7);
            }
            other => panic!("{what}: {other:?}"),
        }
        assert!(buf.iter().all(|&v| v == 7.0), "u untouched");
    }
    let mut bad = [0.0; 7];
    bad.copy_from_slice(q);
    bad[3] = f64::NAN;
    match f.step(0.0, &bad, qdot, &mut u) {
        Err(
            e @ StepError::NotFinite {
                what: "q", index: 3, ..
            },
        ) => {
            assert!(e.to_string().contains("q[3]"), "{e}");
        }
        other => panic!("NaN in q: {other:?}"),
    }
    let mut bad_v = [0.0; 7];
    bad_v[6] = f64::INFINITY;
    assert!(matches!(
        f.step(0.0, q, &bad_v, &mut u),
        Err(StepError::NotFinite {
            what: "q̇",
            index: 6,
            ..
        })
    ));
    assert!(matches!(
        f.step(f64::NAN, q, qdot, &mut u),
        Err(StepError::NotFinite { what: "t", .. })
    ));
    assert!(u.iter().all(|&v| v == 7.0), "u untouched by refused steps");
    // None of these started the run: the first good step is at t = 1.
    f.step(1.0, q, qdot, &mut u).expect("a good step");
    assert!(u.iter().all(|v| v.is_finite()) && u != [7.0; 7]);
    for t in [1.0, 0.5] {
        match f.step(t, q, qdot, &mut u) {
            Err(e @ StepError::TimeNotIncreasing { previous, t: got }) => {
                assert_eq!((previous, got), (1.0, t));
                assert!(e.to_string().contains("does not increase"), "{e}");
            }
            other => panic!("t = {t} after 1: {other:?}"),
        }
    }
    f.step(1.001, q, qdot, &mut u).expect("time moves on");
}

#[test]
fn the_kinematic_follower_refuses_bad_measurements_too() {
    let arm = ur5();
    let mut f: KinematicFollower =
        KinematicFollower::new(&arm, &s_curve(), &Options::default()).expect("follower");
    let q = start_configuration(&arm.model, &[0.45, 0.0, 0.38], &ELBOW_UP).expect("IK");
    let mut u = [0.0; 6];
    assert!(matches!(
        f.step(0.0, &q, &[0.0; 7], &mut u),
        Err(StepError::WrongLength {
            what: "q̇",
            expected: 6,
            found: 7
        })
    ));
    let mut bad = q.clone();
    bad[0] = f64::NAN;
    assert!(matches!(
        f.step(0.0, &bad, &[0.0; 6], &mut u),
        Err(StepError::NotFinite {
            what: "q",
            index: 0,
            ..
        })
    ));
    f.step(0.0, &q, &[0.0; 6], &mut u).expect("good");
    assert!(matches!(
        f.step(0.0, &q, &[0.0; 6], &mut u),
        Err(StepError::TimeNotIncreasing { .. })
    ));
}

#[test]
fn bad_options_are_refused_naming_the_option() {
    let arm = panda();
    let with = |status: StatusOptions| Options {
        status,
        ..Options::default()
    };
    let cases = [
        (
            with(StatusOptions {
                on_path: 0.0,
                ..StatusOptions::default()
            }),
            "status.on_path",
        ),
        (
            with(StatusOptions {
                deceleration: -1.0,
                ..StatusOptions::default()
            }),
            "status.deceleration",
        ),
        (
            with(StatusOptions {
                rest_speed: f64::NAN,
                ..StatusOptions::default()
            }),
            "status.rest_speed",
        ),
    ];
    for (options, name) in cases {
        match TorqueFollower::<3>::new(&arm, &circle(), &options) {
            Err(e @ BuildError::InvalidOption { name: n, .. }) => {
                assert_eq!(n, name);
                assert!(e.to_string().contains(name), "{e}");
            }
            Err(e) => panic!("{name}: {e}"),
            Ok(_) => panic!("{name}: accepted"),
        }
    }
    // Laps of an open path.
    let laps = with(StatusOptions {
        finish: Finish::Laps(1.0),
        ..StatusOptions::default()
    });
    assert!(matches!(
        KinematicFollower::<3>::new(&ur5(), &s_curve(), &laps),
        Err(BuildError::InvalidOption {
            name: "status.finish",
            ..
        })
    ));
    // A planar path for an arm whose output is in R^3.
    let planar = pathfollow::path::file::parse(
        "planar",
        "[path]\nkind = \"line\"\nstart = [0.0, 0.0]\nend = [0.1, 0.0]\n",
    )
    .expect("a planar line");
    assert!(matches!(
        TorqueFollower::<3>::new(&arm, &planar, &Options::default()),
        Err(BuildError::PathDimension {
            expected: 3,
            found: 2
        })
    ));
    // A streaming period that is no period.
    let mut zero = Options::default();
    zero.velocity.interface = Interface::Position { period: 0.0 };
    assert!(matches!(
        KinematicFollower::<3>::new(&ur5(), &s_curve(), &zero),
        Err(BuildError::InvalidOption {
            name: "velocity.interface.period",
            ..
        })
    ));
}

#[test]
fn the_built_in_panda_and_ur5_velocity_embed_and_step() {
    let panda = builtin::load("Panda").expect("Panda");
    let mut f: TorqueFollower =
        TorqueFollower::from_scenario(&panda, &StatusOptions::default()).expect("Panda");
    assert_eq!((f.dof(), f.inputs()), (7, 7));
    let x0 = &panda.simulation().expect("sim").x0;
    let mut u = [0.0; 7];
    f.initialize(&x0[..7], &x0[7..14]).expect("initialize");
    let status = f.step(0.0, &x0[..7], &x0[7..14], &mut u).expect("step");
    assert!(u.iter().any(|&v| v != 0.0), "a command");
    assert_eq!(f.status(), Some(status));

    let ur5 = builtin::load("UR5-velocity").expect("UR5-velocity");
    let mut g: KinematicFollower =
        KinematicFollower::from_scenario(&ur5, &StatusOptions::default()).expect("UR5-velocity");
    assert_eq!(g.dof(), 6);
    let x0 = &ur5.simulation().expect("sim").x0;
    let mut v = [0.0; 6];
    g.step(0.0, &x0[..6], &[0.0; 6], &mut v).expect("step");
    // The built-in starts 2 cm off the path (its [simulation.initial] offset).
    assert_eq!(g.status(), Some(Status::Approaching));
    assert!(v.iter().any(|&w| w != 0.0));

    // Each refuses the other's scenario, naming why.
    assert!(matches!(
        TorqueFollower::<3>::from_scenario(&ur5, &StatusOptions::default()),
        Err(BuildError::Unsupported { .. })
    ));
    assert!(matches!(
        KinematicFollower::<3>::from_scenario(&panda, &StatusOptions::default()),
        Err(BuildError::Unsupported { .. })
    ));
}
