//! A velocity-commanded UR5 through a position-streaming interface (RTDE `servoj`).
//!
//! The controller is the relative-degree-one path follower ([`KinematicFollower`]) built
//! once from the shipped UR5 URDF and an open spline (a path file's text); every 2 ms the
//! loop measures (q, q̇), calls `step`, and streams the joint position setpoint it
//! writes. Here the "robot" is the library's kinematic plant: UR's position loop
//! c = K_p (q_cmd − q) with K_p = 100 /s (the low end of `servoj`'s gain), a 30 ms
//! first-order velocity lag the law does not model, the URDF's rate limits and 20 rad/s²
//! of acceleration, integrated by RK4 (the loop's stability condition is in
//! [`pathfollow::control::velocity::PositionStreaming`]'s docs: at K_p = 30 /s and
//! 5 rad/s² the tool hovers near 1 mm off for half a second; at 100 /s and 5 rad/s² the
//! acceleration limit loses the loop); on
//! the real arm, replace it with RTDE's `servoj` (or `speedj` with
//! `Interface::Velocity`).
//!
//! The tool starts 1 cm off the path at rest, approaches it, follows the spline at
//! 0.1 m/s and comes to rest at its end. The example fails (non-zero exit) when the run
//! does not finish, or when the cross-track error on the path exceeds its bound.
//!
//! `cargo run -p pathfollow --example ur5_streaming`

use pathfollow::prelude::*;
use pathfollow::sim::{Integrator, IntegratorConfig};
use pathfollow::system::DynamicalSystem;
use pathfollow::system::ik::start_configuration;
use pathfollow::system::kinematic::{
    CommandInterface, KinematicPlant, KinematicPlantSettings, VelocityResponse, urdf_velocity_limits,
};
use pathfollow::system::urdf::ShippedUrdf;

/// An open quintic S through four points in front of the robot (m).
const S_CURVE: &str = r#"
[path]
kind = "spline"
closed = false
frame = "auto"
waypoints = [
    [0.45, 0.00, 0.38],
    [0.52, 0.06, 0.35],
    [0.48, 0.14, 0.33],
    [0.55, 0.22, 0.35],
]
"#;

/// RTDE's control period (s).
const PERIOD: f64 = 0.002;

/// The bound on the cross-track error once on the path (m): the lag the law does not
/// model leaves < 0.1 mm on this path (0.089 mm measured); five times that is rot.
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
    /// Steps whose setpoint was clamped or velocity scaled.
    pub saturated: usize,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let summary = run()?;
    println!("{summary:?}");
    Ok(())
}

/// The run; an error when it does not finish or strays (public: tests/examples_run.rs
/// runs it too).
pub fn run() -> Result<Summary, Box<dyn std::error::Error>> {
    let arm = load_urdf_str(
        ShippedUrdf::Ur5.text(),
        &UrdfOptions {
            output_link: Some("ee_link".into()),
            ..UrdfOptions::default()
        },
    )?;
    let path = pathfollow::path::file::parse("s-curve", S_CURVE)?;

    // The controller: preferred ranges ±0.6 rad around elbow up for the redundancy bias,
    // (s + 10)² across (k = 20 /s, kᵢ = 100 /s²), setpoints streamed every 2 ms.
    let elbow_up = [0.0, -1.4, 1.6, -1.8, -1.57, 0.0];
    let options = Options {
        rise_time: 0.5,
        preferred_ranges: elbow_up
            .iter()
            .enumerate()
            .map(|(j, c)| (j, c - 0.6, c + 0.6))
            .collect(),
        velocity: VelocityGains {
            interface: Interface::Position { period: PERIOD },
            ..VelocityGains::default()
        },
        ..Options::default()
    };
    let mut follower: KinematicFollower = KinematicFollower::new(&arm, &path, &options)?;

    // The robot: UR's position loop behind a velocity lag.
    let n = arm.model.dof();
    let robot = KinematicPlant::new(
        arm.model.clone(),
        KinematicPlantSettings {
            command: CommandInterface::Position { gain: vec![100.0; n] },
            response: VelocityResponse::Lag { tau: vec![0.03; n] },
            velocity_limits: urdf_velocity_limits(&arm),
            acceleration_limits: Some(vec![20.0; n]),
        },
    )?;
    let mut workspace = robot.workspace();
    let mut integrator = Integrator::new(IntegratorConfig::Rk4 { max_step: 1e-3 }, robot.state_dim())?;
    // 1 cm off the path's first point.
    let q0 = start_configuration(&arm.model, &[0.445, -0.005, 0.372], &elbow_up)?;
    let mut x = robot.initial_state(&q0)?;
    follower.initialize(&x[..n], &x[n..2 * n])?;

    let mut setpoint = vec![0.0; n];
    let mut last = None;
    let mut reached = None;
    let (mut sum2, mut max, mut count) = (0.0, 0.0_f64, 0usize);
    let mut t = 0.0;
    for k in 0.. {
        t = k as f64 * PERIOD;
        let status = follower.step(t, &x[..n], &x[n..2 * n], &mut setpoint)?;
        let e = follower.cross_track();
        if last != Some(status) {
            println!(
                "t = {t:6.3} s  {status:<12}  cross-track {:7.3} mm  travelled {:.3} m",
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
        if follower.is_finished() || t > 10.0 {
            break;
        }
        integrator.advance(&robot, &mut workspace, &setpoint, &mut x, t, PERIOD)?;
    }
    let reached = reached.ok_or("the tool never reached the path")?;
    if !follower.is_finished() {
        return Err(format!(
            "the run did not finish in {t:.1} s ({:.3} m to go)",
            follower.remaining()
        )
        .into());
    }
    let summary = Summary {
        reached,
        finished: t,
        rms: (sum2 / count.max(1) as f64).sqrt(),
        max,
        saturated: follower.events().saturated_steps,
    };
    println!(
        "on the path at {:.3} s, finished at {:.3} s after {:.4} m; from 0.5 s after reaching it: cross-track RMS {:.4} mm, max {:.4} mm; {} steps saturated",
        summary.reached,
        summary.finished,
        follower.travelled(),
        1e3 * summary.rms,
        1e3 * summary.max,
        summary.saturated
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
