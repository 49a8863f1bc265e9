//! The sampled-data loop allocates nothing per step: integrators, sensors, controller
//! calls and logging into a log with reserved capacity (a counting global allocator; one
//! test in this binary).

mod counting_alloc;

use pathfollow::sim::{IntegratorConfig, JointPd, Log, SensorConfig, SimConfig, Simulator};
use pathfollow::system::uncertainty::{Plant, PlantEffects};
use pathfollow::system::{CpmArm, CpmOutput, DynamicalSystem, PhysicalPlant};

#[test]
fn the_loop_does_not_allocate_per_step() {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let mut effects = PlantEffects::none(4, 4);
    effects.coulomb = vec![1.0; 4];
    effects.lag = Some(vec![0.01; 4]);
    let plant = Plant::new(arm.clone(), effects).unwrap();
    let x0 = plant.initial_state(&arm.params().home(), &[0.0; 4]).unwrap();
    for integrator in [
        IntegratorConfig::Rk4 { max_step: 1e-3 },
        IntegratorConfig::DormandPrince {
            rtol: 1e-8,
            atol: 1e-8,
            max_step: 0.02,
        },
    ] {
        let mut sim = Simulator::new(
            plant.clone(),
            SensorConfig::cpm_encoders(arm.model()),
            SimConfig {
                integrator,
                ..SimConfig::default()
            },
        )
        .unwrap();
        let mut pd = JointPd::new(vec![300.0; 4], vec![20.0; 4], vec![0.1, 0.8, -1.5, 0.5]);
        let p = sim.plant();
        let mut log = Log::with_capacity(
            200,
            p.state_dim(),
            PhysicalPlant::dof(p),
            PhysicalPlant::output_dim(p),
            p.input_dim(),
            vec!["e0".into(), "e1".into(), "e2".into(), "e3".into()],
        );
        // The first run sizes the report buffer (setup); afterwards nothing allocates.
        sim.run_into(&mut pd, x0.as_slice(), 1, &mut log).unwrap();
        let before = counting_alloc::allocations();
        sim.run_into(&mut pd, x0.as_slice(), 150, &mut log).unwrap();
        let n = counting_alloc::allocations() - before;
        assert_eq!(n, 0, "{integrator:?}: {n} allocations in 150 control steps");
        assert_eq!(log.len(), 151);
    }
}
