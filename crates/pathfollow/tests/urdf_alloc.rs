//! The URDF arms' per-step calls allocate nothing once the workspace exists (this binary
//! holds this single test, so no other test allocates meanwhile).

mod common;
mod counting_alloc;

use nalgebra::DVector;
use pathfollow::system::{
    ControlAffineSystem, DynamicalSystem, DynamicsTerms, EulerLagrange, KinematicsTerms, MechanicalModel,
};

#[test]
fn panda_model_calls_do_not_allocate() {
    let arm = common::urdf(&common::scenario("Panda"));
    let model = arm.model;
    let q = [0.1, -0.4, 0.3, -1.6, 0.2, 1.5, 0.3];
    let qd = [0.2, 0.5, -0.3, 0.1, 0.0, 0.4, -0.2];
    let mut ws = model.workspace();
    let mut dynamics = DynamicsTerms::zeros(7, 7);
    let mut kinematics = KinematicsTerms::zeros(3, 7);
    let mut g = DVector::zeros(7);
    let sys = EulerLagrange::new(model.clone());
    let mut sws = sys.workspace();
    let mut split = sys.new_split();
    let x: Vec<f64> = q.iter().chain(&qd).copied().collect();
    let u = [1.0; 7];
    let mut xdot = vec![0.0; 14];
    let before = counting_alloc::allocations();
    for _ in 0..100 {
        model.dynamics_terms(&mut ws, &q, &qd, &mut dynamics).unwrap();
        model.kinematics_terms(&mut ws, &q, &qd, &mut kinematics).unwrap();
        model.gravity(&mut ws, &q, &mut g).unwrap();
        model.potential_energy(&mut ws, &q).unwrap();
        sys.dynamics(&mut sws, &x, &u, &mut xdot).unwrap();
        sys.output_split(&mut sws, &x, &mut split).unwrap();
        std::hint::black_box((&dynamics, &kinematics, &g, &xdot, &split));
    }
    let n = counting_alloc::allocations() - before;
    assert_eq!(n, 0, "the Panda model allocated {n} times");
}
