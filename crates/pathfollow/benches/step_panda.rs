//! One control step of the torque-controlled Panda (the built-in `Panda`: 7 joints, P = 3,
//! closed quintic, kinetic metric W = AᵀM⁻¹A with the inertial damping and the joint-limit
//! bias), at the measured states of the built-in's own run after it settled, in order.
//!
//! `path_follower` times [`PathFollower::compute`]; `torque_follower` the same through
//! [`TorqueFollower::step`] (issue 14's embedding API).
//!
//! `bench_glue` times the same step of `Panda-glue` (pose output, pose tube).
//!
//! `cargo bench -p pathfollow --bench step_panda`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pathfollow::control::PathFollower;
use pathfollow::embed::{StatusOptions, TorqueFollower};
use pathfollow::system::EulerLagrange;

mod common;

fn bench(c: &mut Criterion) {
    let panda = common::scenario("Panda");
    let sim = common::sim(&panda);
    let pathfollow::scenario::built::Robot::Urdf(arm) = common::robot(&panda) else {
        panic!("the Panda is a URDF arm")
    };
    let model = arm.model.clone();
    let n = 7;
    // The measured states of a 6 s run, after 3 s.
    let mut short = panda.clone();
    short.simulation_mut().expect("a simulation").duration = 6.0;
    let outcome = pathfollow::experiment::run(&short, Default::default()).expect("the Panda runs");
    let log = &outcome.log;
    let first = (3.0 / sim.config.control_period) as usize;
    let states: Vec<(f64, Vec<f64>)> = (first..log.len())
        .map(|k| {
            let mut x = log.measured_q(k).to_vec();
            x.extend_from_slice(log.measured_qdot(k));
            (log.time[k], x)
        })
        .collect();
    let limits = pathfollow::system::MechanicalModel::limits(&model).clone();
    let mut controller = PathFollower::new(
        EulerLagrange::new(model),
        common::path3(&panda),
        &common::settings(&panda),
        &limits,
        n,
    )
    .expect("controller");
    let mut u = [0.0; 7];
    controller.initialize(&states[0].1).expect("start");
    let mut i = 0;
    c.bench_function("step_panda/path_follower", |b| {
        b.iter(|| {
            if i == states.len() {
                i = 0;
                controller.initialize(&states[0].1).expect("start");
            }
            let (t, x) = &states[i];
            i += 1;
            controller
                .compute(black_box(*t), black_box(x), &mut u)
                .expect("step");
            black_box(u[0])
        })
    });
    // The same through the embedding API: the checks of the measurement, the status and
    // the progress toward the end of the run on top.
    let mut follower: TorqueFollower =
        TorqueFollower::from_scenario(&panda, &StatusOptions::default()).expect("the Panda's follower");
    let (q0, v0) = states[0].1.split_at(n);
    follower.initialize(q0, v0).expect("start");
    let mut i = 0;
    c.bench_function("step_panda/torque_follower", |b| {
        b.iter(|| {
            if i == states.len() {
                i = 0;
                follower.initialize(q0, v0).expect("start");
            }
            let (t, x) = &states[i];
            i += 1;
            let (q, v) = x.split_at(n);
            let status = follower.step(black_box(*t), black_box(q), black_box(v), &mut u);
            black_box((status.expect("step"), u[0]))
        })
    });
}

/// One step of `Panda-glue` (issue 17): the same Panda with its tool frame's pose as
/// output, on the pose tube with the nozzle's spin free (P = 6, five held rows), at the
/// measured states of its own run after it settled.
fn bench_glue(c: &mut Criterion) {
    let glue = common::scenario("Panda-glue");
    let sim = common::sim(&glue);
    let pathfollow::scenario::built::Robot::Urdf(arm) = common::robot(&glue) else {
        panic!("the Panda is a URDF arm")
    };
    let model = arm.model.clone();
    let mut short = glue.clone();
    short.simulation_mut().expect("a simulation").duration = 6.0;
    let outcome = pathfollow::experiment::run(&short, Default::default()).expect("Panda-glue runs");
    let log = &outcome.log;
    let first = (3.0 / sim.config.control_period) as usize;
    let states: Vec<(f64, Vec<f64>)> = (first..log.len())
        .map(|k| {
            let mut x = log.measured_q(k).to_vec();
            x.extend_from_slice(log.measured_qdot(k));
            (log.time[k], x)
        })
        .collect();
    let limits = pathfollow::system::MechanicalModel::limits(&model).clone();
    let mut controller = PathFollower::new(
        EulerLagrange::new(model),
        common::pose_tube(&glue),
        &common::settings(&glue),
        &limits,
        7,
    )
    .expect("controller");
    let mut u = [0.0; 7];
    controller.initialize(&states[0].1).expect("start");
    let mut i = 0;
    c.bench_function("step_panda_glue/path_follower", |b| {
        b.iter(|| {
            if i == states.len() {
                i = 0;
                controller.initialize(&states[0].1).expect("start");
            }
            let (t, x) = &states[i];
            i += 1;
            controller
                .compute(black_box(*t), black_box(x), &mut u)
                .expect("step");
            black_box(u[0])
        })
    });
}

criterion_group!(benches, bench, bench_glue);
criterion_main!(benches);
