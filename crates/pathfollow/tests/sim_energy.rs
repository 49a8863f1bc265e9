//! Energy witnesses of the plant and the integrators: unforced and frictionless, the
//! mechanical energy ½q̇ᵀM(q)q̇ + 𝒫(q) (M with the motor inertias of E7) is conserved; with
//! friction it never increases.

use pathfollow::sim::{ConstantInput, IntegratorConfig, Log, SensorConfig, SimConfig, Simulator};
use pathfollow::system::params::{CpmParams, PlanarParams};
use pathfollow::system::uncertainty::{Plant, PlantEffects, Scaling};
use pathfollow::system::{CpmArm, CpmOutput, MechanicalModel, PhysicalPlant, planar_arm};

fn energies<P: PhysicalPlant>(
    plant: P,
    x0: &[f64],
    duration: f64,
    integrator: IntegratorConfig,
) -> (Vec<f64>, Log) {
    let n = plant.dof();
    let m = plant.input_dim();
    let mut sim = Simulator::new(
        plant,
        SensorConfig::exact(n),
        SimConfig {
            control_period: 0.02,
            integrator,
            saturate: true,
        },
    )
    .unwrap();
    let log = sim
        .run(&mut ConstantInput { u: vec![0.0; m] }, x0, duration)
        .unwrap();
    let plant = sim.plant();
    let mut ws = plant.workspace();
    let mut e: Vec<f64> = (0..log.len())
        .map(|k| plant.mechanical_energy(&mut ws, log.state(k)).unwrap())
        .collect();
    e.push(plant.mechanical_energy(&mut ws, &log.final_state).unwrap());
    (e, log)
}

fn drift(e: &[f64]) -> f64 {
    let scale = e[0].abs().max(1e-12);
    e.iter().map(|v| (v - e[0]).abs()).fold(0.0, f64::max) / scale
}

const DOPRI: IntegratorConfig = IntegratorConfig::DormandPrince {
    rtol: 1e-12,
    atol: 1e-12,
    max_step: f64::INFINITY,
};
const RK4_1MS: IntegratorConfig = IntegratorConfig::Rk4 { max_step: 1e-3 };

fn cpm_conservative_start(plant: &Plant<CpmArm>) -> Vec<f64> {
    let q0 = CpmParams::default().home();
    plant
        .initial_state(&q0, &[0.8, -0.5, 0.7, -1.0])
        .unwrap()
        .as_slice()
        .to_vec()
}

#[test]
fn unforced_frictionless_cpm_conserves_energy() {
    // B_i = 0 and u = 0: E7's only dissipation removed, so (2.7) is conservative.
    let arm = CpmArm::new(CpmParams::default().without_damping(), CpmOutput::ToolPoint).unwrap();
    let plant = Plant::perfect(arm.clone());
    let x0 = cpm_conservative_start(&plant);
    let (e, log) = energies(plant, &x0, 10.0, DOPRI);
    let d = drift(&e);
    println!(
        "CPM, Dormand–Prince 1e-12: relative energy drift over 10 s = {d:.2e} ({} steps, {} rejected, {} evaluations)",
        log.integrator.steps, log.integrator.rejected, log.integrator.evaluations
    );
    assert!(d < 1e-9, "adaptive drift {d:e}");
    let (e, _) = energies(Plant::perfect(arm), &x0, 10.0, RK4_1MS);
    let d = drift(&e);
    println!("CPM, RK4 1 ms: relative energy drift over 10 s = {d:.2e}");
    // The issue asks only to state RK4's figure (3.6e-4 with the 1000/600/200 kg
    // reflected actuator inertias of `params`; it was 2.1e-5 with 10× lighter ones); the
    // bound guards against regressions of the fixed-step integrator, not the physics.
    assert!(d < 1e-3, "RK4 drift {d:e}");
}

#[test]
fn unforced_frictionless_planar_arm_conserves_energy() {
    let arm = planar_arm(&PlanarParams {
        gravity: 9.81,
        viscous_friction: 0.0,
        ..PlanarParams::default()
    })
    .unwrap();
    let plant = Plant::perfect(arm);
    let x0 = plant.initial_state(&[0.3, 0.5, -0.4], &[1.0, -1.0, 2.0]).unwrap();
    let (e, _) = energies(plant.clone(), x0.as_slice(), 10.0, DOPRI);
    let d = drift(&e);
    println!("planar, Dormand–Prince 1e-12: relative energy drift over 10 s = {d:.2e}");
    assert!(d < 1e-9);
    let (e, _) = energies(plant, x0.as_slice(), 10.0, RK4_1MS);
    println!(
        "planar, RK4 1 ms: relative energy drift over 10 s = {:.2e}",
        drift(&e)
    );
}

#[test]
fn energy_never_increases_with_friction() {
    // The nominal damped CPM, scaled, with Coulomb and viscous joint friction and a
    // deadband; u = 0.
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let scaling = Scaling::uniform(4, 4, 1.15, 0.9);
    let effects = PlantEffects {
        viscous: vec![0.5; 4],
        coulomb: vec![1.0, 2.0, 1.0, 0.2],
        deadband: vec![2.0; 4],
        ..PlantEffects::none(4, 4)
    };
    let plant = Plant::from_nominal(&arm, &scaling, effects).unwrap();
    let x0 = cpm_conservative_start(&plant);
    for integrator in [DOPRI, RK4_1MS] {
        let (e, _) = energies(plant.clone(), &x0, 3.0, integrator);
        for w in e.windows(2) {
            assert!(
                w[1] <= w[0] + 1e-10 * e[0].abs(),
                "{integrator:?}: {} → {}",
                w[0],
                w[1]
            );
        }
        assert!(e.last().unwrap() < &e[0]);
    }
    // Only the friction of the planar arm (1 N·m·s/rad) dissipates.
    let planar = Plant::perfect(planar_arm(&PlanarParams::default()).unwrap());
    let x0 = planar
        .initial_state(&[0.3, 0.5, -0.4], &[1.0, -1.0, 2.0])
        .unwrap();
    let (e, _) = energies(planar, x0.as_slice(), 5.0, DOPRI);
    assert!(e.windows(2).all(|w| w[1] <= w[0] + 1e-12));
    let _ = CpmArm::representative(CpmOutput::WristPose).dof();
}
