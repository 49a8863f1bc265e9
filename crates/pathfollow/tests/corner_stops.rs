//! Polylines with a stop at each corner (Remark 4.2.4, issue 18): the followers of the
//! embedding API take a path file with `corners = "stop"` and follow it leg by leg, at
//! rest at each corner ([`pathfollow::path::stops`]).
//!
//! Measured on the plant (its own forward kinematics, not the controller's belief):
//! * the torque-driven Panda, 20 % heavier links and joint friction the model lacks,
//!   once round a closed 100 mm square (`Finish::Laps(1)`): how far the tool passes
//!   each corner along the incoming leg (≤ 0.5 mm), its largest distance from the
//!   polyline (≤ 0.5 mm from the start, at rest with its integrals at 0; ≤ 0.1 mm on the
//!   legs after a turn), where it ends (within 0.1 mm of the first waypoint, at rest);
//! * the velocity-commanded UR5 on the same square, open;
//! * no allocation in any step, the turns included (a counting allocator).

mod counting_alloc;

use nalgebra::Vector3;
use pathfollow::prelude::*;
use pathfollow::sim::{Integrator, IntegratorConfig};
use pathfollow::system::ik::start_configuration;
use pathfollow::system::kinematic::{
    CommandInterface, KinematicPlant, KinematicPlantSettings, VelocityResponse, urdf_velocity_limits,
};
use pathfollow::system::urdf::ShippedUrdf;
use pathfollow::system::{
    DynamicalSystem, KinematicsTerms, MechanicalModel, Perturbable, Plant, PlantEffects, Scaling,
};

const SQUARE: &str = include_str!("../data/square_stops.toml");

/// The square's corners, in order (the first waypoint is where it starts and ends).
fn corners() -> Vec<Vector3<f64>> {
    let table: toml::Table = toml::from_str(SQUARE).expect("toml");
    table["path"]["waypoints"]
        .as_array()
        .expect("waypoints")
        .iter()
        .map(|w| {
            let w: Vec<f64> = w
                .as_array()
                .expect("a waypoint")
                .iter()
                .map(|x| x.as_float().expect("a number"))
                .collect();
            Vector3::new(w[0], w[1], w[2])
        })
        .collect()
}

/// The distance from `y` to the segment a–b.
fn to_segment(y: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = b - a;
    let t = ((y - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    (y - (a + t * d)).norm()
}

/// What a run showed, from the plant's tool point.
#[derive(Debug, Default)]
struct Measured {
    /// Per corner turned (in the order passed): the largest (y − c)·a, a the incoming
    /// leg's direction, from 20 mm before the corner until the tool is 20 mm along the
    /// next leg.
    overshoot: Vec<f64>,
    /// The largest distance from the polyline (m), and per leg followed.
    off_path: f64,
    off_leg: Vec<f64>,
    /// Steps that allocated, and the legs turned.
    allocations: usize,
    legs: usize,
}

/// Tracks the plant's tool against the square's corners (`closed`: the last leg goes
/// back to the first waypoint).
struct Watch {
    corners: Vec<Vector3<f64>>,
    closed: bool,
    measured: Measured,
}

impl Watch {
    fn new(closed: bool) -> Self {
        Watch {
            corners: corners(),
            closed,
            measured: Measured::default(),
        }
    }

    /// The corner at the end of leg k and that leg's direction.
    fn corner(&self, k: usize) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let n = self.corners.len();
        let legs = if self.closed { n } else { n - 1 };
        if k >= legs {
            return None;
        }
        let (a, b) = (self.corners[k % n], self.corners[(k + 1) % n]);
        Some((b, (b - a).normalize()))
    }

    /// One step: `leg` the follower's legs done.
    fn see(&mut self, y: &Vector3<f64>, leg: usize) {
        let n = self.corners.len();
        let legs = if self.closed { n } else { n - 1 };
        let off = (0..legs)
            .map(|k| to_segment(y, &self.corners[k], &self.corners[(k + 1) % n]))
            .fold(f64::INFINITY, f64::min);
        self.measured.off_path = self.measured.off_path.max(off);
        if self.measured.off_leg.len() <= leg {
            self.measured.off_leg.resize(leg + 1, 0.0);
        }
        self.measured.off_leg[leg] = self.measured.off_leg[leg].max(off);
        // The corner ahead (on leg `leg`) and the one just turned (leg − 1).
        for k in [leg.checked_sub(1), Some(leg)].into_iter().flatten() {
            let Some((c, a)) = self.corner(k) else { continue };
            if (y - c).norm() > 0.02 {
                continue;
            }
            if self.measured.overshoot.len() <= k {
                self.measured.overshoot.resize(k + 1, f64::NEG_INFINITY);
            }
            let past = (y - c).dot(&a);
            self.measured.overshoot[k] = self.measured.overshoot[k].max(past);
        }
    }
}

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

/// The square's file, written where the follower reads it (a path file by name).
fn square_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("pathfollow-corner-stops-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("square.toml");
    std::fs::write(&file, text).expect("write");
    file
}

/// A torque run round the square: what the plant's tool did.
struct TorqueRun {
    measured: Measured,
    finished_at: f64,
    end: Vector3<f64>,
    tool_speed: f64,
    /// Per leg, the plant's tool speed along the leg (m/s) in its middle 30 mm.
    mid_leg_speeds: Vec<Vec<f64>>,
}

/// The torque-driven Panda once round the closed square of `file` (corner stops) from
/// rest at its first waypoint, on a plant with 20 % heavier links and viscous and Coulomb
/// friction the model lacks, until half a second after it finishes.
fn torque_square(file: &std::path::Path, options: &Options) -> TorqueRun {
    const PERIOD: f64 = 1e-3;
    let arm = panda();
    let mut follower: TorqueFollower = TorqueFollower::new(&arm, file, options).expect("follower");
    let model = &arm.model;
    let n = model.dof();
    let scaling = Scaling::uniform(model.body_count(), model.transmission_count(), 1.2, 1.0);
    let mut effects = PlantEffects::none(n, n);
    effects.viscous = vec![0.2; n];
    effects.coulomb = vec![0.5; n];
    let robot = Plant::from_nominal(model, &scaling, effects).expect("plant");
    let mut workspace = robot.workspace();
    let mut integrator = Integrator::new(
        IntegratorConfig::Rk4 {
            max_step: PERIOD / 4.0,
        },
        robot.state_dim(),
    )
    .expect("RK4");
    let corners = corners();
    let q0 = start_configuration(model, corners[0].as_slice(), &arm.mid_configuration()).expect("IK");
    let mut x = robot.initial_state(&q0, &vec![0.0; n]).expect("x0");
    let mut ws = model.workspace();
    let mut kin = KinematicsTerms::zeros(3, n);
    let mut watch = Watch::new(true);
    let mut u = vec![0.0; n];
    follower.initialize(&q0, &vec![0.0; n]).expect("initialize");
    let mut finished_at = None;
    let mut mid_leg_speeds = vec![Vec::new(); corners.len()];
    let mut previous: Option<Vector3<f64>> = None;
    for k in 0..40_000 {
        let t = k as f64 * PERIOD;
        let (q, qdot) = (&x.as_slice()[..n], &x.as_slice()[n..2 * n]);
        let before = counting_alloc::allocations();
        follower.step(t, q, qdot, &mut u).expect("step");
        watch.measured.allocations += counting_alloc::allocations() - before;
        model
            .kinematics_terms(&mut ws, q, qdot, &mut kin)
            .expect("kinematics");
        let y = Vector3::new(kin.y[0], kin.y[1], kin.y[2]);
        let leg = follower.legs_done();
        watch.see(&y, leg);
        if let (Some(p), Some(speeds)) = (previous, mid_leg_speeds.get_mut(leg)) {
            let (a, b) = (corners[leg], corners[(leg + 1) % corners.len()]);
            let along = (y - a).dot(&(b - a).normalize());
            if (along - 0.5 * (b - a).norm()).abs() <= 0.015 {
                speeds.push((y - p).dot(&(b - a).normalize()) / PERIOD);
            }
        }
        previous = Some(y);
        if follower.is_finished() {
            let f = *finished_at.get_or_insert(t);
            // Held for half a second after finishing.
            if t > f + 0.5 {
                break;
            }
        }
        integrator
            .advance(&robot, &mut workspace, &u, x.as_mut_slice(), t, PERIOD)
            .expect("advance");
    }
    watch.measured.legs = follower.legs_done();
    let q = &x.as_slice()[..n];
    model
        .kinematics_terms(&mut ws, q, &x.as_slice()[n..2 * n], &mut kin)
        .expect("kinematics");
    let qdot = nalgebra::DVector::from_column_slice(&x.as_slice()[n..2 * n]);
    TorqueRun {
        measured: watch.measured,
        finished_at: finished_at.expect("the run never finished"),
        end: Vector3::new(kin.y[0], kin.y[1], kin.y[2]),
        tool_speed: (&kin.jacobian * qdot).norm(),
        mid_leg_speeds,
    }
}

#[test]
fn the_torque_panda_stops_at_each_corner_of_a_square_and_ends_where_it_started() {
    let file = square_file("torque", SQUARE);
    let options = Options {
        speed: 0.1,
        rise_time: 0.5,
        status: StatusOptions {
            finish: Finish::Laps(1.0),
            deceleration: 0.25,
            arrival: 1e-4,
            ..StatusOptions::default()
        },
        ..Options::default()
    };
    let run = torque_square(&file, &options);
    std::fs::remove_dir_all(file.parent().expect("dir")).expect("clean up");
    let start = corners()[0];
    let TorqueRun {
        finished_at,
        end,
        tool_speed,
        ..
    } = run;
    let m = &run.measured;
    println!(
        "torque Panda, closed 100 mm square with corner stops: {} legs, finished at {finished_at:.3} s; \
         past each corner (mm): {:?}; largest distance from the polyline per leg (mm): {:?}; ends {:.4} mm from the first \
         waypoint at {tool_speed:.1e} m/s; {} allocations in the steps",
        m.legs,
        m.overshoot
            .iter()
            .map(|o| (1e6 * o).round() / 1e3)
            .collect::<Vec<_>>(),
        m.off_leg
            .iter()
            .map(|o| (1e6 * o).round() / 1e3)
            .collect::<Vec<_>>(),
        1e3 * (end - start).norm(),
        m.allocations
    );
    assert_eq!(m.legs, 3, "three corners turned before the last leg");
    assert_eq!(m.overshoot.len(), 4, "every corner passed: {:?}", m.overshoot);
    for (k, o) in m.overshoot.iter().enumerate() {
        assert!(*o <= 0.5e-3, "corner {k}: passed by {o} m");
    }
    assert!(
        (end - start).norm() <= 0.1e-3,
        "ended {} m from the start",
        (end - start).norm()
    );
    assert!(tool_speed < 1e-3, "not at rest: {tool_speed} m/s");
    assert!(m.off_path <= 0.5e-3, "{} m off the polyline", m.off_path);
    // The turns carry the integrals' hold on the gravity error over to the next leg
    // (`PathFollower::switch_path`): started from 0 they let the tool sag 0.35 mm.
    for (k, off) in m.off_leg.iter().enumerate().skip(1) {
        assert!(*off <= 0.1e-3, "leg {k}: {off} m off the polyline after the turn");
    }
    assert_eq!(m.allocations, 0);
}

#[test]
fn a_gcode_square_with_corner_stops_runs_each_move_at_its_feed() {
    // The same square as a program, its sides along x at F3000 (0.05 m/s) and along y
    // at F6000 (0.1 m/s); the follower's own speed (0.02 m/s) is overridden by them.
    let program = "G21 G90\nG0 X400 Y-50 Z400\nG1 X500 F3000\nY50 F6000\nX400 F3000\nY-50 F6000\nM2\n";
    let file = square_file(
        "gcode",
        "[path]\nkind = \"gcode\"\nprogram = \"square.nc\"\ncorners = \"stop\"\n",
    );
    std::fs::write(file.with_file_name("square.nc"), program).expect("program");
    let options = Options {
        speed: 0.02,
        rise_time: 0.5,
        status: StatusOptions {
            finish: Finish::Laps(1.0),
            arrival: 1e-4,
            ..StatusOptions::default()
        },
        ..Options::default()
    };
    let run = torque_square(&file, &options);
    std::fs::remove_dir_all(file.parent().expect("dir")).expect("clean up");
    let stats = |v: &[f64]| {
        (
            v.len(),
            v.iter().sum::<f64>() / v.len() as f64,
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(0.0, f64::max),
        )
    };
    let m = &run.measured;
    println!(
        "G-code square with corner stops: finished at {:.3} s; mid-leg plant speeds (samples, mean, min, max) {:?}; \
         past each corner (mm): {:?}; ends {:.4} mm from the start",
        run.finished_at,
        run.mid_leg_speeds.iter().map(|v| stats(v)).collect::<Vec<_>>(),
        m.overshoot
            .iter()
            .map(|o| (1e6 * o).round() / 1e3)
            .collect::<Vec<_>>(),
        1e3 * (run.end - corners()[0]).norm()
    );
    // On the first leg two joints' friction flips sign mid-leg: panda_joint2 and
    // panda_joint6 cross zero velocity at 0.95 s and 1.21 s while the internal motion
    // from the start (the joint-limit bias, up to 0.83 rad/s on panda_joint5) goes on.
    // Each is a 1 N·m step the speed PI takes out within about 0.3 s; the speed was
    // 6.6 % high at most. The other legs hold their feed within 0.7 %.
    for (leg, feed) in [0.05, 0.1, 0.05, 0.1].into_iter().enumerate() {
        let (samples, mean, min, max) = stats(&run.mid_leg_speeds[leg]);
        assert!(samples > 100, "leg {leg}: {samples} samples");
        assert!(
            (mean / feed - 1.0).abs() <= 0.03,
            "leg {leg}: {mean} m/s at F {feed} m/s"
        );
        let band = if leg == 0 { 0.07 } else { 0.01 };
        assert!(
            min >= (1.0 - band) * feed && max <= (1.0 + band) * feed,
            "leg {leg}: {min}..{max} m/s"
        );
    }
    assert_eq!(m.overshoot.len(), 4);
    for (k, o) in m.overshoot.iter().enumerate() {
        assert!(*o <= 0.5e-3, "corner {k}: passed by {o} m");
    }
    assert!((run.end - corners()[0]).norm() <= 0.1e-3);
    assert_eq!(m.allocations, 0);
}

#[test]
fn the_velocity_commanded_ur5_stops_at_each_corner_of_an_open_square() {
    const PERIOD: f64 = 2e-3;
    let arm = load_urdf_str(
        ShippedUrdf::Ur5.text(),
        &UrdfOptions {
            output_link: Some("ee_link".into()),
            ..UrdfOptions::default()
        },
    )
    .expect("UR5");
    let open = SQUARE.replace("closed = true", "closed = false");
    let file = square_file("velocity", &open);
    let options = Options {
        speed: 0.1,
        rise_time: 0.5,
        status: StatusOptions {
            arrival: 1e-4,
            ..StatusOptions::default()
        },
        ..Options::default()
    };
    let mut follower: KinematicFollower =
        KinematicFollower::new(&arm, file.as_path(), &options).expect("follower");
    std::fs::remove_dir_all(file.parent().expect("dir")).expect("clean up");
    let robot = KinematicPlant::new(
        arm.model.clone(),
        KinematicPlantSettings {
            command: CommandInterface::Velocity,
            response: VelocityResponse::Ideal,
            velocity_limits: urdf_velocity_limits(&arm),
            acceleration_limits: None,
        },
    )
    .expect("plant");
    let mut workspace = robot.workspace();
    let mut integrator =
        Integrator::new(IntegratorConfig::Rk4 { max_step: PERIOD }, robot.state_dim()).expect("RK4");
    let start = corners()[0];
    let elbow_up = [0.0, -1.4, 1.6, -1.8, -1.57, 0.0];
    let q0 = start_configuration(&arm.model, start.as_slice(), &elbow_up).expect("IK");
    let mut x = robot.initial_state(&q0).expect("x0");
    let model = &arm.model;
    let mut ws = model.workspace();
    let mut kin = KinematicsTerms::zeros(3, 6);
    let mut watch = Watch::new(false);
    // The ideal response has no velocity state: q̇ is the last command.
    let mut qdot = [0.0; 6];
    let mut u = [0.0; 6];
    follower.initialize(&x[..6], &qdot).expect("initialize");
    let mut finished_at = None;
    for k in 0..20_000 {
        let t = k as f64 * PERIOD;
        let before = counting_alloc::allocations();
        follower.step(t, &x[..6], &qdot, &mut u).expect("step");
        watch.measured.allocations += counting_alloc::allocations() - before;
        qdot = u;
        model
            .kinematics_terms(&mut ws, &x[..6], &qdot, &mut kin)
            .expect("kinematics");
        watch.see(&Vector3::new(kin.y[0], kin.y[1], kin.y[2]), follower.legs_done());
        if follower.is_finished() {
            let f = *finished_at.get_or_insert(t);
            if t > f + 0.5 {
                break;
            }
        }
        integrator
            .advance(&robot, &mut workspace, &u, &mut x, t, PERIOD)
            .expect("advance");
    }
    let last = corners()[3];
    model
        .kinematics_terms(&mut ws, &x[..6], &u, &mut kin)
        .expect("kinematics");
    let end = Vector3::new(kin.y[0], kin.y[1], kin.y[2]);
    let m = &watch.measured;
    println!(
        "velocity UR5, open square with corner stops: {} legs turned, finished at {:?} s; past each corner (mm): {:?}; \
         at most {:.4} mm from the polyline; ends {:.4} mm from the last waypoint; {} allocations in the steps",
        follower.legs_done(),
        finished_at,
        m.overshoot
            .iter()
            .map(|o| (1e6 * o).round() / 1e3)
            .collect::<Vec<_>>(),
        1e3 * m.off_path,
        1e3 * (end - last).norm(),
        m.allocations
    );
    assert!(finished_at.is_some(), "never finished");
    assert_eq!(follower.legs_done(), 2);
    assert_eq!(m.overshoot.len(), 3, "{:?}", m.overshoot);
    for (k, o) in m.overshoot.iter().enumerate() {
        assert!(*o <= 0.5e-3, "corner {k}: passed by {o} m");
    }
    assert!((end - last).norm() <= 0.1e-3);
    assert!(m.off_path <= 0.5e-3, "{} m off the polyline", m.off_path);
    assert_eq!(m.allocations, 0);
}

#[test]
fn bad_corner_stops_are_clear_errors_naming_the_key() {
    let arm = panda();
    // A distance to finish at would not be a corner.
    let file = square_file("distance", SQUARE);
    let options = Options {
        status: StatusOptions {
            finish: Finish::Distance(0.15),
            ..StatusOptions::default()
        },
        ..Options::default()
    };
    let err = TorqueFollower::<3>::new(&arm, file.as_path(), &options)
        .err()
        .expect("refused")
        .to_string();
    assert!(err.contains("status.finish") && err.contains("corner"), "{err}");
    // A repeated waypoint names it, through the follower as through the path commands.
    let repeated = SQUARE.replace("[0.50, 0.05, 0.40],", "[0.50, -0.05, 0.40],");
    std::fs::write(&file, &repeated).expect("write");
    let err = TorqueFollower::<3>::new(&arm, file.as_path(), &Options::default())
        .err()
        .expect("refused")
        .to_string();
    assert!(
        err.contains("path.waypoints[2]") && err.contains("square.toml"),
        "{err}"
    );
    std::fs::remove_dir_all(file.parent().expect("dir")).expect("clean up");
    // As one path (a scenario, `path info`): refused at `corners`, pointing to the
    // followers that take it.
    let err = pathfollow::path::file::parse("square.toml", SQUARE)
        .expect_err("refused")
        .to_string();
    assert!(
        err.contains("path.corners") && err.contains("TorqueFollower") && err.contains("square.toml"),
        "{err}"
    );
    // The legs themselves, for the followers: four, closed.
    let stops = pathfollow::path::file::parse_corner_stops_in("square.toml", SQUARE, None)
        .expect("legs")
        .expect("corner stops");
    assert_eq!((stops.legs.len(), stops.closed), (4, true));
    let blended = SQUARE.replace("corners = \"stop\"", "corners = \"blend\"");
    assert!(
        pathfollow::path::file::parse_corner_stops_in("square.toml", &blended, None)
            .expect("parsed")
            .is_none()
    );
}
