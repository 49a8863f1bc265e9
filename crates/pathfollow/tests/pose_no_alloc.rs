//! The `Panda-glue` control step (issue 17: pose output, pose tube, the nozzle's spin
//! free) allocates nothing: a counting global allocator around 2000 steps at the measured
//! states of the built-in's own run.

mod common;
mod counting_alloc;

use pathfollow::control::PathFollower;
use pathfollow::system::{EulerLagrange, MechanicalModel};

#[test]
fn the_pose_path_step_does_not_allocate() {
    let mut glue = common::scenario("Panda-glue");
    glue.simulation_mut().expect("a simulation").duration = 2.0;
    let model = common::urdf(&glue).model;
    assert_eq!(model.output_dim(), 6, "the pose output");
    let outcome = pathfollow::experiment::run(&glue, Default::default()).expect("Panda-glue runs");
    let log = &outcome.log;
    let states: Vec<Vec<f64>> = (0..2000)
        .map(|k| {
            let mut x = log.measured_q(k).to_vec();
            x.extend_from_slice(log.measured_qdot(k));
            x
        })
        .collect();
    let limits = model.limits().clone();
    let mut controller = PathFollower::new(
        EulerLagrange::new(model),
        common::pose_tube(&glue),
        &common::settings(&glue),
        &limits,
        7,
    )
    .expect("controller");
    let mut u = [0.0; 7];
    let allocations = counting_alloc::allocations_in_steps(&states, |t, x| {
        controller.compute(t, x, &mut u).expect("step").tube.yhat[0]
    });
    assert_eq!(allocations, 0, "allocations in 2000 control steps");
}
