//! Per-step calls allocate nothing once the workspace exists: a counting global
//! allocator (this binary holds this single test, so no other test allocates meanwhile).

mod counting_alloc;

use pathfollow::system::params::{BlocksParams, PlanarParams};
use pathfollow::system::uncertainty::{Plant, PlantEffects, Scaling};
use pathfollow::system::{
    ControlAffineSystem, CpmArm, CpmOutput, DynamicalSystem, DynamicsTerms, EulerLagrange, KinematicsTerms,
    MechanicalModel, PhysicalPlant, TwoBlocks, planar_arm,
};

fn count(f: impl FnOnce()) -> usize {
    let before = counting_alloc::allocations();
    f();
    counting_alloc::allocations() - before
}

fn exercise<S: ControlAffineSystem>(name: &str, sys: &S, x: &[f64], u: &[f64]) {
    let mut ws = sys.workspace();
    let mut split = sys.new_split();
    let mut xdot = vec![0.0; sys.state_dim()];
    let n = count(|| {
        for _ in 0..100 {
            sys.dynamics(&mut ws, x, u, &mut xdot).unwrap();
            sys.output_split(&mut ws, x, &mut split).unwrap();
            std::hint::black_box((&xdot, &split));
        }
    });
    assert_eq!(n, 0, "{name}: the system allocated {n} times");
}

#[test]
fn per_step_calls_do_not_allocate() {
    let cpm = CpmArm::representative(CpmOutput::WristPose);
    let q = cpm.params().home();
    let x: Vec<f64> = q.iter().copied().chain([0.1, -0.2, 0.3, -0.4]).collect();
    exercise(
        "cpm P = 4",
        &EulerLagrange::new(cpm.clone()),
        &x,
        &[10.0, -5.0, 3.0, 1.0],
    );
    let tool = cpm.with_output(CpmOutput::ToolPoint).unwrap();
    exercise(
        "cpm P = 3",
        &EulerLagrange::new(tool.clone()),
        &x,
        &[10.0, -5.0, 3.0, 1.0],
    );
    let planar = planar_arm(&PlanarParams::default()).unwrap();
    exercise(
        "planar",
        &EulerLagrange::new(planar),
        &[0.1, 0.2, 0.3, 0.0, 0.1, 0.0],
        &[1.0, 0.0, -1.0],
    );
    let blocks = TwoBlocks::new(BlocksParams::default()).unwrap();
    exercise(
        "blocks",
        &EulerLagrange::new(blocks),
        &[0.1, 0.2, 0.3, 0.0],
        &[1.0, 0.0],
    );

    // The plant with every effect, and the model-level calls.
    let mut effects = PlantEffects::none(4, 4);
    effects.coulomb = vec![1.0; 4];
    effects.viscous = vec![0.5; 4];
    effects.deadband = vec![1.0; 4];
    effects.lag = Some(vec![0.01; 4]);
    let plant = Plant::from_nominal(&tool, &Scaling::uniform(4, 4, 1.1, 0.9), effects).unwrap();
    let xp = plant.initial_state(&q, &[0.1, 0.2, 0.3, 0.4]).unwrap();
    let mut ws = plant.workspace();
    let mut xdot = vec![0.0; plant.state_dim()];
    let mut y = vec![0.0; 3];
    let mut mws = tool.workspace();
    let mut terms = DynamicsTerms::zeros(4, 4);
    let mut kin = KinematicsTerms::zeros(3, 4);
    let mut g = nalgebra::DVector::zeros(4);
    let n = count(|| {
        for _ in 0..100 {
            plant
                .dynamics(&mut ws, xp.as_slice(), &[5.0; 4], &mut xdot)
                .unwrap();
            plant.output(&mut ws, xp.as_slice(), &mut y).unwrap();
            plant.mechanical_energy(&mut ws, xp.as_slice()).unwrap();
            tool.dynamics_terms(&mut mws, &q, &[0.1; 4], &mut terms).unwrap();
            tool.kinematics_terms(&mut mws, &q, &[0.1; 4], &mut kin).unwrap();
            tool.gravity(&mut mws, &q, &mut g).unwrap();
            tool.potential_energy(&mut mws, &q).unwrap();
        }
    });
    assert_eq!(n, 0, "plant and model calls allocated {n} times");
}
