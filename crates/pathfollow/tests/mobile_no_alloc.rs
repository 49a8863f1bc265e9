//! The mobile control step allocates nothing: a counting global allocator around 2000
//! steps of the S7 controller along a moving state.

mod common;
mod counting_alloc;

use pathfollow::control::PathFollower;

#[test]
fn the_mobile_control_step_does_not_allocate() {
    let s7 = common::scenario("S7");
    let sys = common::mobile_cpm(&s7);
    let path = common::path3(&s7);
    let x0 = common::sim(&s7).x0.clone();
    let l = sys.layout();
    let limits = sys.limits().clone();
    let mut states = Vec::with_capacity(2000);
    for i in 0..2000 {
        let mut x = x0.clone();
        let t = i as f64 * 0.02;
        x[l.base()] += 0.01 * t;
        x[l.heading()] += 0.002 * t;
        x[0] += 0.001 * (t).sin();
        x[l.base_velocity()] = 0.05;
        x[l.joint_velocity()] = 0.01;
        states.push(x);
    }
    let mut controller =
        PathFollower::new(sys, path, &common::settings(&s7), &limits, l.config_dim()).expect("controller");
    let mut u = [0.0; 6];
    let allocations = counting_alloc::allocations_in_steps(&states, |t, x| {
        controller.compute(t, x, &mut u).expect("step").tube.yhat[0]
    });
    assert_eq!(allocations, 0, "allocations in 2000 mobile control steps");
}
