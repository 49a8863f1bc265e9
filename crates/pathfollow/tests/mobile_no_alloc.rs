//! The mobile control step allocates nothing: a counting global allocator around 2000
//! steps of the S7 controller along a moving state.

mod counting_alloc;

use pathfollow::control::PathFollower;
use pathfollow::scenario::s7;
use pathfollow::system::params::DEG;
use pathfollow::system::vehicle::Vehicle;

#[test]
fn the_mobile_control_step_does_not_allocate() {
    let sys = s7::system(Vehicle::husky(), -10.0).expect("system");
    let path = s7::path().expect("path");
    let x0 = s7::initial_state(&sys, &path, 10.0 * DEG, s7::START_HEADING, &Default::default()).expect("x0");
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
    let mut controller = PathFollower::new(
        sys,
        path,
        &s7::settings(10.0 * DEG, s7::weights()),
        &limits,
        l.config_dim(),
    )
    .expect("controller");
    let mut u = [0.0; 6];
    let allocations = counting_alloc::allocations_in_steps(&states, |t, x| {
        controller.compute(t, x, &mut u).expect("step").tube.yhat[0]
    });
    assert_eq!(allocations, 0, "allocations in 2000 mobile control steps");
}
