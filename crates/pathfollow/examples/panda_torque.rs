//! A torque-controlled Franka Panda in your own loop.
//!
//! The controller is built once from the shipped Panda URDF and a path (a circle given
//! as a path file's text); then every millisecond the loop measures (q, q̇), calls
//! `step`, and sends the torques. Here the "robot" is the library's URDF dynamics with
//! links 20 % heavier than the model and joint friction the model lacks, integrated by
//! RK4; on the real arm, replace it with libfranka's torque interface.
//!
//! The tool starts 2 cm off the path at rest, approaches it, follows a quarter of the
//! circle at 0.1 m/s and comes to rest there. The example fails (non-zero exit) when the
//! run does not finish, or when the cross-track error on the path exceeds its bound.
//!
//! `cargo run --release -p pathfollow --example panda_torque` (the step's timing is
//! only meaningful in release; the run takes a few seconds in debug too).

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

/// The bound on the cross-track error from 0.5 s after first reaching the path (m):
/// about ten times what the run shows (0.041 mm max, 0.021 mm RMS, under the model
/// error).
const CROSS_TRACK_BOUND: f64 = 0.5e-3;

/// What the run measured.
#[derive(Debug)]
pub struct Summary {
    /// When the tool was first on the path (s).
    pub reached: f64,
    /// When the run finished (s).
    pub finished: f64,
    /// Cross-track RMS and maximum from 0.5 s after reaching the path on (m).
    pub rms: f64,
    /// See `rms`.
    pub max: f64,
    /// Steps with an input clamped to its bound.
    pub saturated: usize,
    /// The mean and the slowest step (s).
    pub mean_step: f64,
    /// See `mean_step`.
    pub slowest_step: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    run()?;
    Ok(())
}

/// The run; an error when it does not finish or strays (public: tests/examples_run.rs
/// runs it too).
pub fn run() -> Result<Summary, Box<dyn std::error::Error>> {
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

    // The controller: the default gains (the Panda's 1 kHz tuning), a 0.5 s smooth start,
    // a quarter of the circle from where the tool meets it, then a stop at 0.5 m/s².
    let options = Options {
        rise_time: 0.5,
        status: StatusOptions {
            finish: Finish::Laps(0.25),
            deceleration: 0.5,
            ..StatusOptions::default()
        },
        ..Options::default()
    };
    let mut follower: TorqueFollower = TorqueFollower::new(&panda, &path, &options)?;

    // The robot: heavier links, viscous and Coulomb friction; RK4 at the control period.
    let model = &panda.model;
    let n = model.dof();
    let scaling = Scaling::uniform(model.body_count(), model.transmission_count(), 1.2, 1.0);
    let mut effects = PlantEffects::none(n, n);
    effects.viscous = vec![0.2; n];
    effects.coulomb = vec![0.5; n];
    let robot = Plant::from_nominal(model, &scaling, effects)?;
    let mut workspace = robot.workspace();
    let mut integrator = Integrator::new(IntegratorConfig::Rk4 { max_step: PERIOD }, robot.state_dim())?;
    let start = [0.49, 0.095, 0.435];
    let q0 = start_configuration(model, &start, &panda.mid_configuration())?;
    let mut x = robot.initial_state(&q0, &vec![0.0; n])?;

    // Before the real-time loop: find the tool's place on the path (a global search).
    let clock = Instant::now();
    follower.initialize(&x.as_slice()[..n], &x.as_slice()[n..2 * n])?;
    println!("initialized in {:.0} µs", 1e6 * clock.elapsed().as_secs_f64());

    let mut u = vec![0.0; n];
    let mut last = None;
    let mut reached = None;
    let (mut sum2, mut max, mut count) = (0.0, 0.0_f64, 0usize);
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
        if status == Status::OnPath && reached.is_none() {
            reached = Some(t);
        }
        if reached.is_some_and(|r| t >= r + 0.5) {
            sum2 += e * e;
            max = max.max(e);
            count += 1;
        }
        if k % 500 == 0 {
            let speed = follower.report().map_or(0.0, |r| r.tube.eta2());
            println!(
                "t = {t:6.3} s  {status:<12}  cross-track {:8.3} mm  speed {speed:.4} m/s  to go {:.3} m",
                1e3 * e,
                follower.remaining()
            );
        }
        if follower.is_finished() || t > 10.0 {
            break;
        }
        integrator.advance(&robot, &mut workspace, &u, x.as_mut_slice(), t, PERIOD)?;
    }
    let reached = reached.ok_or("the tool never reached the path")?;
    if !follower.is_finished() {
        return Err(format!(
            "the run did not finish in {t:.1} s ({:.3} m to go)",
            follower.remaining()
        )
        .into());
    }
    let steps = follower.events().steps;
    let summary = Summary {
        reached,
        finished: t,
        rms: (sum2 / count.max(1) as f64).sqrt(),
        max,
        saturated: follower.events().saturated_steps,
        mean_step: compute / steps as f64,
        slowest_step: slowest,
    };
    println!(
        "on the path at {:.3} s, finished at {:.3} s after {:.4} m, {:.3} mm from the end; from 0.5 s after reaching it: cross-track RMS {:.4} mm, max {:.4} mm",
        summary.reached,
        summary.finished,
        follower.travelled(),
        1e3 * follower.remaining().abs(),
        1e3 * summary.rms,
        1e3 * summary.max
    );
    println!(
        "{steps} steps, {} saturated; step {:.2} µs mean, {:.1} µs slowest",
        summary.saturated,
        1e6 * summary.mean_step,
        1e6 * summary.slowest_step
    );
    if summary.max > CROSS_TRACK_BOUND || summary.max.is_nan() {
        return Err(format!(
            "the cross-track error reached {:.4} mm, above {:.2} mm",
            1e3 * summary.max,
            1e3 * CROSS_TRACK_BOUND
        )
        .into());
    }
    Ok(summary)
}
