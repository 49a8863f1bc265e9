//! The velocity-commanded arm's plant: the rate limit, the first-order lag (its step
//! response, integrated by the simulator), the acceleration limit (a ramp at exactly ā)
//! and the position loop (settling on the setpoint); the output is the model's h(q).

use pathfollow::sim::{ConstantInput, IntegratorConfig, SensorConfig, SimConfig, Simulator};
use pathfollow::system::kinematic::{
    CommandInterface, KinematicPlant, KinematicPlantSettings, VelocityResponse,
};
use pathfollow::system::urdf::{ShippedUrdf, UrdfOptions, load_urdf_str};
use pathfollow::system::{ArmModel, DynamicalSystem, KinematicsTerms, MechanicalModel, PhysicalPlant};

fn ur5() -> ArmModel {
    load_urdf_str(
        ShippedUrdf::Ur5.text(),
        &UrdfOptions {
            output_link: Some("ee_link".into()),
            ..Default::default()
        },
    )
    .expect("UR5")
    .model
}

const Q0: [f64; 6] = [0.0, -1.4, 1.6, -1.8, -1.57, 0.0];

fn simulate(plant: KinematicPlant<ArmModel>, u: Vec<f64>, duration: f64) -> pathfollow::sim::Log {
    let x0 = plant.initial_state(&Q0).expect("x0");
    let mut sim = Simulator::new(
        plant,
        SensorConfig::exact(6),
        SimConfig {
            control_period: 0.002,
            integrator: IntegratorConfig::Rk4 { max_step: 1e-4 },
            saturate: false,
        },
    )
    .expect("simulator");
    sim.run(&mut ConstantInput { u }, &x0, duration).expect("run")
}

#[test]
fn the_ideal_response_moves_at_the_command_clamped_to_the_rate_limit() {
    let v_max = vec![1.0, 1.0, 1.0, 2.0, 2.0, 2.0];
    let plant = KinematicPlant::new(ur5(), KinematicPlantSettings::ideal(v_max)).expect("plant");
    let mut ws = plant.workspace();
    let x = plant.initial_state(&Q0).expect("x0");
    let mut xdot = [0.0; 12];
    let u = [0.5, -3.0, 1.0, 2.5, -0.1, 0.0];
    plant.dynamics(&mut ws, &x, &u, &mut xdot).expect("dynamics");
    assert_eq!(&xdot[..6], &[0.5, -1.0, 1.0, 2.0, -0.1, 0.0]);
    assert_eq!(&xdot[6..], &[0.0; 6]);
    assert_eq!(plant.input_bounds().1, &[1.0, 1.0, 1.0, 2.0, 2.0, 2.0]);
    // The logged output is h(q) of the model.
    let log = simulate(plant, u.to_vec(), 0.1);
    let model = ur5();
    let (mut mws, mut kin) = (model.workspace(), KinematicsTerms::zeros(3, 6));
    let k = log.len() - 1;
    model
        .kinematics_terms(&mut mws, &log.state(k)[..6], &[0.0; 6], &mut kin)
        .expect("kinematics");
    assert_eq!(log.output(k), kin.y.as_slice());
    let q = log.state(k);
    let t = log.time[k];
    for (i, v) in [0.5, -1.0, 1.0, 2.0, -0.1, 0.0].iter().enumerate() {
        assert!((q[i] - Q0[i] - v * t).abs() < 1e-12, "joint {i}");
    }
}

#[test]
fn the_lag_has_the_first_order_step_response_and_the_acceleration_limit_ramps() {
    let tau = 0.03;
    let plant =
        KinematicPlant::new(ur5(), KinematicPlantSettings::lagged(vec![3.0; 6], tau, None)).expect("plant");
    let u = vec![0.2, -0.1, 0.3, 0.0, 0.5, -0.4];
    let log = simulate(plant, u.clone(), 0.2);
    let mut worst = 0.0f64;
    for k in 0..log.len() {
        let t = log.time[k];
        for (i, ui) in u.iter().enumerate() {
            let designed = ui * (1.0 - (-t / tau).exp());
            worst = worst.max((log.state(k)[6 + i] - designed).abs());
        }
    }
    println!("lag τ = {tau} s: max |q̇ − u(1 − e^(−t/τ))| = {worst:.2e} rad/s (RK4, 0.1 ms)");
    assert!(worst < 1e-9, "{worst:e}");
    // With ā = 2 rad/s² the step of 0.5 rad/s starts as a ramp at exactly ā (the lag
    // asks 0.5/τ = 16.7 rad/s²) until the lag's own deceleration is below ā.
    let mut a = vec![f64::INFINITY; 6];
    a[4] = 2.0;
    let plant = KinematicPlant::new(ur5(), KinematicPlantSettings::lagged(vec![3.0; 6], tau, Some(a)))
        .expect("plant");
    let log = simulate(plant, u, 0.2);
    // The ramp lasts until (u − q̇)/τ = ā, i.e. q̇ = u − āτ = 0.44 rad/s at t = 0.22 s.
    for k in 0..log.len() {
        let t = log.time[k];
        let v = log.state(k)[6 + 4];
        assert!((v - 2.0 * t).abs() < 1e-12, "t = {t}: q̇ = {v}");
    }
}

#[test]
fn the_position_loop_settles_on_the_setpoint() {
    let (tau, gain) = (0.03, 20.0);
    let settings = KinematicPlantSettings {
        command: CommandInterface::Position { gain: vec![gain; 6] },
        response: VelocityResponse::Lag { tau: vec![tau; 6] },
        velocity_limits: vec![0.5; 6],
        acceleration_limits: None,
    };
    let plant = KinematicPlant::new(ur5(), settings).expect("plant");
    assert_eq!(plant.input_bounds().0, ur5().limits().q_min.as_slice());
    let target: Vec<f64> = Q0
        .iter()
        .zip([0.1, -0.05, 0.2, 0.0, -0.3, 0.01])
        .map(|(q, d)| q + d)
        .collect();
    let log = simulate(plant, target.clone(), 3.0);
    let k = log.len() - 1;
    let mut peak = 0.0f64;
    for s in 0..log.len() {
        for i in 0..6 {
            peak = peak.max(log.state(s)[6 + i].abs());
        }
    }
    let error = (0..6)
        .map(|i| (log.state(k)[i] - target[i]).abs())
        .fold(0.0, f64::max);
    println!(
        "position loop k = {gain}/s, τ = {tau} s: |q − q_cmd| = {error:.2e} rad after 3 s, peak |q̇| = {peak:.3} rad/s (limit 0.5)"
    );
    assert!(error < 1e-9 && peak <= 0.5 + 1e-12, "{error:e} {peak}");
}
