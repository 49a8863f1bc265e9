//! A torque-controlled Franka Panda in your own loop.
//!
//! The controller is built once from the shipped Panda URDF and a path (a circle given
//! as a path file's text); then every millisecond the loop measures (q, q̇), calls
//! `step`, and sends the torques. Here the "robot" is the library's URDF dynamics with
//! links 20 % heavier than the model and joint friction the model lacks, integrated by
//! RK4; on the real arm, replace it with libfranka's torque interface.
//!
//! The tool starts 2 cm off the path at rest, approaches it, makes one lap at 0.1 m/s
//! and comes to rest where the lap ends.
//!
//! `cargo run --release -p pathfollow --example panda_torque`

use std::time::Instant;

use pathfollow::prelude::*;
use pathfollow::sim::{Integrator, IntegratorConfig};
use pathfollow::system::ik::start_configuration;
use pathfollow::system::urdf::ShippedUrdf;
use pathfollow::system::{DynamicalSystem, Perturbable, Plant, PlantEffects, Scaling};

/// A circle of 8 cm radius in a vertical plane in front of the robot.
const CIRCLE: &str = r#"
[path]
kind = "circle"
center = [0.5, 0.0, 0.45]
radius = 0.08
axis1 = [0.0, 1.0, 0.0]
axis2 = [0.0, 0.0, 1.0]
"#;

/// libfranka's control period (s).
const PERIOD: f64 = 1e-3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The arm: its tool centre point is the output; the fingers are locked half open.
    let urdf = UrdfOptions {
        output_link: Some("panda_hand_tcp".into()),
        locked: vec![
            ("panda_finger_joint1".into(), 0.02),
            ("panda_finger_joint2".into(), 0.02),
        ],
        ..UrdfOptions::default()
    };
    let panda = load_urdf_str(ShippedUrdf::Panda.text(), &urdf)?;
    let path = pathfollow::path::file::parse("circle", CIRCLE)?;

    // The controller: the default gains (the Panda's 1 kHz tuning), one lap, then stop.
    let options = Options {
        status: StatusOptions {
            finish: Finish::Laps(1.0),
            ..StatusOptions::default()
        },
        ..Options::default()
    };
    let mut follower: TorqueFollower = TorqueFollower::new(&panda, &path, &options)?;

    // The robot: heavier links, viscous and Coulomb friction.
    let model = &panda.model;
    let n = model.dof();
    let scaling = Scaling::uniform(model.body_count(), model.transmission_count(), 1.2, 1.0);
    let mut effects = PlantEffects::none(n, n);
    effects.viscous = vec![0.2; n];
    effects.coulomb = vec![0.5; n];
    let robot = Plant::from_nominal(model, &scaling, effects)?;
    let mut workspace = robot.workspace();
    let mut integrator = Integrator::new(IntegratorConfig::Rk4 { max_step: 2.5e-4 }, robot.state_dim())?;
    let start = [0.49, 0.095, 0.435];
    let q0 = start_configuration(model, &start, &panda.mid_configuration())?;
    let mut x = robot.initial_state(&q0, &vec![0.0; n])?;

    // Before the real-time loop: find the tool's place on the path (a global search).
    let clock = Instant::now();
    follower.initialize(&x.as_slice()[..n], &x.as_slice()[n..2 * n])?;
    println!("initialized in {:.0} µs", 1e6 * clock.elapsed().as_secs_f64());

    let mut u = vec![0.0; n];
    let mut last = None;
    let (mut worst, mut sum2, mut on_path_steps) = (0.0_f64, 0.0, 0usize);
    let (mut compute, mut slowest) = (0.0, 0.0_f64);
    let mut t = 0.0;
    for k in 0.. {
        t = k as f64 * PERIOD;
        let (q, qdot) = (&x.as_slice()[..n], &x.as_slice()[n..2 * n]);
        let clock = Instant::now();
        let status = follower.step(t, q, qdot, &mut u)?;
        let took = clock.elapsed().as_secs_f64();
        compute += took;
        slowest = slowest.max(took);
        let e = follower.cross_track();
        if last != Some(status) {
            println!(
                "t = {t:6.3} s  {status:<12}  cross-track {:8.3} mm  travelled {:.3} m",
                1e3 * e,
                follower.travelled()
            );
            last = Some(status);
        }
        if status == Status::OnPath {
            worst = worst.max(e);
            sum2 += e * e;
            on_path_steps += 1;
        }
        if k % 1000 == 0 {
            let speed = follower.report().map_or(0.0, |r| r.tube.eta2());
            println!(
                "t = {t:6.3} s  {status:<12}  cross-track {:8.3} mm  speed {speed:.4} m/s  to go {:.3} m",
                1e3 * e,
                follower.remaining()
            );
        }
        if follower.is_finished() || t > 20.0 {
            break;
        }
        integrator.advance(&robot, &mut workspace, &u, x.as_mut_slice(), t, PERIOD)?;
    }
    if !follower.is_finished() {
        return Err(format!("the lap did not finish in {t} s").into());
    }
    let steps = follower.events().steps;
    println!(
        "finished at t = {t:.3} s after {:.4} m, {:.3} mm from the end; on the path: cross-track RMS {:.4} mm, max {:.4} mm",
        follower.travelled(),
        1e3 * follower.remaining().abs(),
        1e3 * (sum2 / on_path_steps.max(1) as f64).sqrt(),
        1e3 * worst
    );
    println!(
        "{steps} steps, {} saturated; step {:.2} µs mean, {:.1} µs slowest",
        follower.events().saturated_steps,
        1e6 * compute / steps as f64,
        1e6 * slowest
    );
    Ok(())
}
