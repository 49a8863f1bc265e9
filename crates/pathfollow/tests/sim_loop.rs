//! The sampled-data loop end to end: a joint PD on an uncertain CPM-like plant through
//! the CPM's encoders, saturation counting, the controller's channels in the log, the
//! plant's deadband and lag, seeded plants, and RK4 against Dormand–Prince.

// Index loops over parallel arrays read like the formulas they check.
#![allow(clippy::needless_range_loop)]

use pathfollow::sim::{
    ConstantInput, Controller, ControllerError, IntegratorConfig, JointPd, Measurement, SensorConfig,
    SimConfig, SimError, Simulator,
};
use pathfollow::system::params::{CpmParams, DEG, PlanarParams};
use pathfollow::system::uncertainty::{EffectRanges, Plant, PlantEffects, ScalingRanges, UncertaintyRanges};
use pathfollow::system::{CpmArm, CpmOutput, EulerLagrange, MechanicalModel, planar_arm};

fn ranges() -> UncertaintyRanges {
    UncertaintyRanges {
        scaling: ScalingRanges::default(),
        effects: EffectRanges {
            viscous: (0.0, 0.5),
            coulomb: (0.0, 1.0),
            deadband: (0.0, 2.0),
            lag: Some((0.005, 0.02)),
            coulomb_smoothing: 0.05,
        },
    }
}

fn pd(target: [f64; 4]) -> JointPd {
    JointPd::new(
        vec![300.0, 2000.0, 1000.0, 400.0],
        vec![20.0, 100.0, 40.0, 15.0],
        target.to_vec(),
    )
}

#[test]
fn joint_pd_regulates_an_uncertain_cpm_through_its_encoders() {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let plant = Plant::draw(&arm, &ranges(), 7).unwrap();
    assert_eq!(plant.effects().extra_states(), 4);
    let q0 = CpmParams::default().home();
    let target = [20.0 * DEG, 50.0 * DEG, -100.0 * DEG, 40.0 * DEG];
    let x0 = plant.initial_state(&q0, &[0.0; 4]).unwrap();
    let mut sim = Simulator::new(
        plant,
        SensorConfig::cpm_encoders(arm.model()),
        SimConfig::default(),
    )
    .unwrap();
    assert_eq!(sim.steps_for(6.0), 300);
    let mut c = pd(target);
    let log = sim.run(&mut c, x0.as_slice(), 6.0).unwrap();
    assert_eq!(log.len(), 300);
    assert_eq!(log.channels, vec!["e0", "e1", "e2", "e3"]);
    assert!((log.final_time - 6.0).abs() < 1e-12);
    for i in 0..4 {
        let e = (log.final_state[i] - target[i]).abs();
        assert!(e < 1.0 * DEG, "joint {i}: final error {} deg", e / DEG);
    }
    // The large initial errors saturate the inputs: counted, and the applied inputs
    // respect ±50 % while the commands did not.
    println!(
        "saturated fraction {}, counts {:?}, final {:?}",
        log.saturated_fraction(),
        log.saturated_count,
        &log.final_state[..4]
    );
    assert!(log.saturated_steps > 0 && log.saturated_fraction() < 0.5);
    assert!(log.input.iter().all(|u| u.abs() <= 50.0));
    assert!(log.command.iter().any(|u| u.abs() > 50.0));
    let e1 = log.channel("e1").unwrap();
    assert!((e1[0] - (target[1] - log.measured_q(0)[1])).abs() < 1e-15);
    assert!(log.channel("nope").is_none());
}

#[test]
fn rk4_and_dormand_prince_agree() {
    let arm = CpmArm::representative(CpmOutput::WristPose);
    let q0 = CpmParams::default().home();
    let target = [10.0 * DEG, 45.0 * DEG, -90.0 * DEG, 45.0 * DEG];
    let x0: Vec<f64> = q0.iter().copied().chain([0.0; 4]).collect();
    let run = |integrator| {
        let mut sim = Simulator::new(
            EulerLagrange::new(arm.clone()),
            SensorConfig::exact(4),
            SimConfig {
                integrator,
                ..SimConfig::default()
            },
        )
        .unwrap();
        sim.run(&mut pd(target), &x0, 0.3).unwrap()
    };
    // Compared mid-transient (0.3 s: after 2 s the PD has settled and every integrator
    // lands on the same equilibrium), with steps of 4 and 1 ms.
    let a = run(IntegratorConfig::Rk4 { max_step: 4e-3 });
    let b = run(IntegratorConfig::DormandPrince {
        rtol: 1e-13,
        atol: 1e-13,
        max_step: 0.02,
    });
    let c = run(IntegratorConfig::Rk4 { max_step: 1e-3 });
    let diff_c = c
        .final_state
        .iter()
        .zip(&b.final_state)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    println!("RK4 1 ms vs DP5: {diff_c:e}");
    let diff = a
        .final_state
        .iter()
        .zip(&b.final_state)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    println!("RK4 4 ms vs DP5: {diff:e}");
    // Fourth order: a quarter of the step, about 4⁴ = 256 times closer.
    assert!(
        diff < 2e-5 && diff_c < 1e-7 && diff / diff_c > 100.0,
        "RK4 vs DP5: {diff:e}, {diff_c:e}"
    );
    assert_eq!(a.integrator.evaluations, 4 * 5 * 15);
}

#[test]
fn deadband_and_lag_act_as_documented() {
    let arm = planar_arm(&PlanarParams::default()).unwrap();
    // Inside the deadband nothing moves.
    let mut fx = PlantEffects::none(3, 3);
    fx.deadband = vec![1.0; 3];
    let plant = Plant::new(arm.clone(), fx).unwrap();
    let x0 = plant.initial_state(&[0.1, 0.2, 0.3], &[0.0; 3]).unwrap();
    let mut sim = Simulator::new(plant, SensorConfig::exact(3), SimConfig::default()).unwrap();
    let log = sim
        .run(
            &mut ConstantInput {
                u: vec![0.9, -0.9, 0.5],
            },
            x0.as_slice(),
            1.0,
        )
        .unwrap();
    assert_eq!(log.final_state, x0.as_slice().to_vec());
    // The lag states follow τ ẇ = u − w.
    let mut fx = PlantEffects::none(3, 3);
    fx.lag = Some(vec![0.1, 0.2, 0.4]);
    let plant = Plant::new(arm, fx).unwrap();
    let x0 = plant.initial_state(&[0.0; 3], &[0.0; 3]).unwrap();
    assert_eq!(x0.len(), 9);
    let mut sim = Simulator::new(plant, SensorConfig::exact(3), SimConfig::default()).unwrap();
    let log = sim
        .run(&mut ConstantInput { u: vec![2.0; 3] }, x0.as_slice(), 0.5)
        .unwrap();
    for (i, tau) in [0.1_f64, 0.2, 0.4].iter().enumerate() {
        let expected = 2.0 * (1.0 - (-0.5 / tau).exp());
        assert!((log.final_state[6 + i] - expected).abs() < 1e-9);
    }
}

#[test]
fn seeded_plants_are_reproducible() {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let a = Plant::draw(&arm, &ranges(), 11).unwrap();
    let b = Plant::draw(&arm, &ranges(), 11).unwrap();
    let c = Plant::draw(&arm, &ranges(), 12).unwrap();
    assert_eq!(a.model(), b.model());
    assert_eq!(a.effects(), b.effects());
    assert_ne!(a.model(), c.model());
    assert_ne!(a.model(), &arm, "the plant is not the model");
}

struct Failing;
impl Controller for Failing {
    fn step(&mut self, t: f64, _m: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        if t > 0.1 {
            return Err("singular decoupling matrix".into());
        }
        u.fill(if t > 0.05 { f64::NAN } else { 0.0 });
        Ok(())
    }
}

#[test]
fn controller_failures_are_reported_with_the_time() {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let x0: Vec<f64> = CpmParams::default()
        .home()
        .iter()
        .copied()
        .chain([0.0; 4])
        .collect();
    let mut sim = Simulator::new(
        EulerLagrange::new(arm.clone()),
        SensorConfig::exact(4),
        SimConfig::default(),
    )
    .unwrap();
    let err = sim.run(&mut Failing, &x0, 1.0).unwrap_err();
    assert!(matches!(err, SimError::NonFiniteInput { index: 0, .. }), "{err}");
    assert!(err.to_string().contains("t = 0.06"), "{err}");
    let err = Simulator::new(
        EulerLagrange::new(arm.clone()),
        SensorConfig::exact(3),
        SimConfig::default(),
    )
    .err()
    .unwrap();
    assert!(err.to_string().contains("sensors.joints"), "{err}");
    let err = sim
        .run(&mut ConstantInput { u: vec![0.0; 4] }, &x0[..7], 1.0)
        .unwrap_err();
    assert!(err.to_string().contains("x0"), "{err}");
    let _ = arm.dof();
}
