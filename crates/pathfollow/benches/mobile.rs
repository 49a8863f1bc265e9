//! One control step of the path-following controller on S7 (CPM-like arm on a
//! differential-drive base, p = 3, 12 quintic segments): the mobile split (5.6)/(5.5),
//! Algorithm 1, tube coordinates, decoupling, outer loops, redundancy resolution (5.25)
//! and saturation. Target 4 µs.
//!
//! `cargo bench -p pathfollow --bench mobile`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pathfollow::control::PathFollower;
use pathfollow::scenario::built::Robot;

mod common;

fn bench(c: &mut Criterion) {
    let s7 = common::scenario("S7");
    let Robot::MobileCpm(sys) = common::robot(&s7).clone() else {
        panic!("S7 is the CPM on a base")
    };
    let sys = *sys;
    let path = common::path3(&s7);
    let mut x = common::sim(&s7).x0.clone();
    let l = sys.layout();
    x[l.base_velocity()] = 0.05;
    x[l.base_velocity() + 1] = 0.02;
    x[l.joint_velocity()] = 0.01;
    let limits = sys.limits().clone();
    let mut controller =
        PathFollower::new(sys, path, &common::settings(&s7), &limits, l.config_dim()).expect("controller");
    let mut u = [0.0; 6];
    controller.compute(0.0, &x, &mut u).expect("first step");
    let mut t = 0.0;
    c.bench_function("controller/s7_mobile_step", |b| {
        b.iter(|| {
            t += 0.02;
            controller
                .compute(black_box(t), black_box(&x), &mut u)
                .expect("step");
            black_box(u[0])
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
