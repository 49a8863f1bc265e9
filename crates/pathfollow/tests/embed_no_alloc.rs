//! The embedding API's steps allocate nothing: [`TorqueFollower::step`] and
//! [`KinematicFollower::step`] (velocity and position streaming) after `initialize`,
//! over runs whose status changes — saturated, approaching, on the path, slowed by a
//! singularity, finished (a counting global allocator; only the steps are counted, not
//! the simulated robot between them).

mod counting_alloc;

use pathfollow::control::slowdown::SingularitySlowdown;
use pathfollow::prelude::*;
use pathfollow::sim::{Integrator, IntegratorConfig};
use pathfollow::system::DynamicalSystem;
use pathfollow::system::ik::start_configuration;
use pathfollow::system::kinematic::{
    CommandInterface, KinematicPlant, KinematicPlantSettings, VelocityResponse, urdf_velocity_limits,
};
use pathfollow::system::urdf::ShippedUrdf;

/// Which statuses a run went through, by [`Status`] (no allocation to record them).
#[derive(Debug, Default)]
struct Seen([bool; 5]);

impl Seen {
    fn mark(&mut self, s: Status) {
        self.0[index(s)] = true;
    }
    fn has(&self, s: Status) -> bool {
        self.0[index(s)]
    }
}

fn index(s: Status) -> usize {
    match s {
        Status::Approaching => 0,
        Status::OnPath => 1,
        Status::SlowedBySingularity => 2,
        Status::Saturated => 3,
        Status::Finished => 4,
    }
}

const CIRCLE: &str = r#"
[path]
kind = "circle"
center = [0.5, 0.0, 0.45]
radius = 0.08
axis1 = [0.0, 1.0, 0.0]
axis2 = [0.0, 0.0, 1.0]
"#;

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

/// Runs `follower` on the model's own dynamics from rest at the configuration reaching
/// `start`, up to `steps` steps or 20 steps after it finishes; returns the allocations
/// made inside `step` and the statuses seen.
fn torque_run(arm: &UrdfArm, follower: &mut TorqueFollower, start: [f64; 3], steps: usize) -> (usize, Seen) {
    let robot = EulerLagrange::new(arm.model.clone());
    let mut ws = robot.workspace();
    let mut integrator = Integrator::new(IntegratorConfig::Rk4 { max_step: 1e-3 }, 14).expect("RK4");
    let q0 = start_configuration(&arm.model, &start, &arm.mid_configuration()).expect("IK");
    let mut x = [0.0; 14];
    x[..7].copy_from_slice(&q0);
    follower.initialize(&x[..7], &x[7..]).expect("initialize");
    let mut u = [0.0; 7];
    let (mut allocations, mut seen, mut after_finish) = (0, Seen::default(), 0);
    for k in 0..steps {
        let t = k as f64 * 1e-3;
        let before = counting_alloc::allocations();
        let status = follower.step(t, &x[..7], &x[7..], &mut u);
        allocations += counting_alloc::allocations() - before;
        seen.mark(status.expect("step"));
        if follower.is_finished() {
            after_finish += 1;
            if after_finish > 20 {
                break;
            }
        }
        integrator
            .advance(&robot, &mut ws, &u, &mut x, t, 1e-3)
            .expect("advance");
    }
    (allocations, seen)
}

#[test]
fn the_counter_counts() {
    let before = counting_alloc::allocations();
    let v = std::hint::black_box(vec![1u8; 3]);
    assert!(counting_alloc::allocations() > before);
    drop(v);
}

#[test]
fn the_torque_step_allocates_nothing_from_saturated_to_finished() {
    let arm = panda();
    let path = pathfollow::path::file::parse("circle", CIRCLE).expect("circle");
    let options = Options {
        rise_time: 0.2,
        status: StatusOptions {
            finish: Finish::Laps(0.05),
            deceleration: 0.5,
            ..StatusOptions::default()
        },
        ..Options::default()
    };
    let mut follower: TorqueFollower = TorqueFollower::new(&arm, &path, &options).expect("follower");
    // 2 cm off the circle's top: the first steps clamp torques, then it approaches.
    let (allocations, seen) = torque_run(&arm, &mut follower, [0.49, 0.015, 0.545], 3000);
    for s in [
        Status::Saturated,
        Status::Approaching,
        Status::OnPath,
        Status::Finished,
    ] {
        assert!(seen.has(s), "never {s}: {seen:?}");
    }
    assert_eq!(allocations, 0);
}

#[test]
fn the_torque_step_allocates_nothing_while_slowed_by_a_singularity() {
    let arm = panda();
    let path = pathfollow::path::file::parse("circle", CIRCLE).expect("circle");
    // σ_min(J) of the Panda on this circle is far below 10 m/rad: always slowed.
    let options = Options {
        singularity: Some(SingularitySlowdown {
            slow_below: 10.0,
            floor: 0.2,
        }),
        ..Options::default()
    };
    let mut follower: TorqueFollower = TorqueFollower::new(&arm, &path, &options).expect("follower");
    let (allocations, seen) = torque_run(&arm, &mut follower, [0.5, 0.0, 0.53], 300);
    assert!(seen.has(Status::SlowedBySingularity), "{seen:?}");
    assert_eq!(allocations, 0);
}

fn ur5() -> UrdfArm {
    load_urdf_str(
        ShippedUrdf::Ur5.text(),
        &UrdfOptions {
            output_link: Some("ee_link".into()),
            ..UrdfOptions::default()
        },
    )
    .expect("UR5")
}

/// An open spline in front of the UR5 (the one of `examples/ur5_streaming.rs`).
const S_CURVE: &str = r#"
[path]
kind = "spline"
closed = false
frame = "auto"
waypoints = [[0.45, 0.00, 0.38], [0.52, 0.06, 0.35], [0.48, 0.14, 0.33], [0.55, 0.22, 0.35]]
"#;

const ELBOW_UP: [f64; 6] = [0.0, -1.4, 1.6, -1.8, -1.57, 0.0];

/// Runs a kinematic follower on the kinematic plant (ideal velocity response; a position
/// loop of 100 /s for the streamed setpoints) as [`torque_run`].
fn kinematic_run(
    arm: &UrdfArm,
    follower: &mut KinematicFollower,
    interface: Interface,
    start: [f64; 3],
    steps: usize,
) -> (usize, Seen) {
    let command = match interface {
        Interface::Velocity => CommandInterface::Velocity,
        Interface::Position { .. } => CommandInterface::Position { gain: vec![100.0; 6] },
    };
    let robot = KinematicPlant::new(
        arm.model.clone(),
        KinematicPlantSettings {
            command,
            response: VelocityResponse::Ideal,
            velocity_limits: urdf_velocity_limits(arm),
            acceleration_limits: None,
        },
    )
    .expect("plant");
    let mut ws = robot.workspace();
    let mut integrator =
        Integrator::new(IntegratorConfig::Rk4 { max_step: 1e-3 }, robot.state_dim()).expect("RK4");
    let q0 = start_configuration(&arm.model, &start, &ELBOW_UP).expect("IK");
    let mut x = robot.initial_state(&q0).expect("x0");
    // The ideal response has no velocity state: q̇ is the last command's effect.
    let qdot = [0.0; 6];
    follower.initialize(&x[..6], &qdot).expect("initialize");
    let mut u = [0.0; 6];
    let (mut allocations, mut seen, mut after_finish) = (0, Seen::default(), 0);
    for k in 0..steps {
        let t = k as f64 * 0.002;
        let before = counting_alloc::allocations();
        let status = follower.step(t, &x[..6], &qdot, &mut u);
        allocations += counting_alloc::allocations() - before;
        seen.mark(status.expect("step"));
        if follower.is_finished() {
            after_finish += 1;
            if after_finish > 20 {
                break;
            }
        }
        integrator
            .advance(&robot, &mut ws, &u, &mut x, t, 0.002)
            .expect("advance");
    }
    (allocations, seen)
}

/// The follower with velocity bounds of 0.3 rad/s (so that the approach from 3 cm
/// saturates) and the given interface and slow-down.
fn ur5_follower(
    arm: &UrdfArm,
    interface: Interface,
    singularity: Option<SingularitySlowdown>,
) -> KinematicFollower {
    let path = pathfollow::path::file::parse("s-curve", S_CURVE).expect("path");
    let options = Options {
        rise_time: 0.2,
        preferred_ranges: ELBOW_UP
            .iter()
            .enumerate()
            .map(|(j, c)| (j, c - 0.6, c + 0.6))
            .collect(),
        status: StatusOptions {
            finish: Finish::Distance(0.03),
            deceleration: 0.5,
            ..StatusOptions::default()
        },
        ..Options::default()
    };
    KinematicFollower::with_settings(
        arm.model.clone(),
        &path,
        &options.velocity_settings(2),
        &[0.3; 6],
        interface,
        singularity,
        &options.status,
    )
    .expect("follower")
}

#[test]
fn the_kinematic_steps_allocate_nothing_from_saturated_to_finished() {
    let arm = ur5();
    for interface in [Interface::Velocity, Interface::Position { period: 0.002 }] {
        let mut follower = ur5_follower(&arm, interface, None);
        let (allocations, seen) = kinematic_run(&arm, &mut follower, interface, [0.44, -0.02, 0.40], 3000);
        for s in [
            Status::Saturated,
            Status::Approaching,
            Status::OnPath,
            Status::Finished,
        ] {
            assert!(seen.has(s), "{interface:?}: never {s}: {seen:?}");
        }
        assert_eq!(allocations, 0, "{interface:?}");
    }
}

#[test]
fn the_kinematic_steps_allocate_nothing_while_slowed_by_a_singularity() {
    let arm = ur5();
    let slow = SingularitySlowdown {
        slow_below: 10.0,
        floor: 0.2,
    };
    for interface in [Interface::Velocity, Interface::Position { period: 0.002 }] {
        let mut follower = ur5_follower(&arm, interface, Some(slow));
        let (allocations, seen) = kinematic_run(&arm, &mut follower, interface, [0.45, 0.0, 0.38], 300);
        assert!(seen.has(Status::SlowedBySingularity), "{interface:?}: {seen:?}");
        assert_eq!(allocations, 0, "{interface:?}");
    }
}
