//! The control step allocates nothing: a counting global allocator around 2000 steps of
//! the S3 controller along a moving state.

mod common;
mod counting_alloc;

use pathfollow::control::PathFollower;
use pathfollow::path::{Curve, TubeMap, Vector};
use pathfollow::system::params::DEG;
use pathfollow::system::{EulerLagrange, MechanicalModel};

#[test]
fn the_control_step_does_not_allocate() {
    let s3 = common::scenario("S3");
    let arm = common::cpm(&s3);
    let path = common::path3(&s3);
    // States along the path (by IK), prepared before counting.
    let mut states = Vec::with_capacity(2000);
    for i in 0..2000 {
        let (k, l) = path.arclength().locate(path.curve(), i as f64 * 0.0007);
        let y = path.curve().point(k, l) + Vector::<3>::new(0.002, 0.0, -0.001);
        let q = arm
            .tool_ik_wrist_joint(&[y[0], y[1], y[2]], 20.0 * DEG, true)
            .expect("IK");
        states.push([q[0], q[1], q[2], q[3], 0.01, 0.02, -0.01, 0.0]);
    }
    assert!(path.length() > 1.0);
    let limits = arm.limits().clone();
    let mut controller = PathFollower::new(EulerLagrange::new(arm), path, &common::settings(&s3), &limits, 4)
        .expect("controller");
    let mut u = [0.0; 4];
    let allocations = counting_alloc::allocations_in_steps(&states, |t, x| {
        controller.compute(t, x, &mut u).expect("step").tube.yhat[0]
    });
    assert_eq!(allocations, 0, "allocations in 2000 control steps");
}
