//! One control step of the path-following controller on S3 (CPM-like arm, 4 joints, 14
//! quintic segments): system split, Algorithm 1, tube coordinates, decoupling, outer
//! loops, redundancy resolution and saturation; and the same step with the constrained
//! resolution (the QP of `control::qp`, input bounds exact).
//!
//! `cargo bench -p pathfollow --bench controller`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pathfollow::control::PathFollower;
use pathfollow::path::file::AnyPath;
use pathfollow::path::{Curve, Vector};
use pathfollow::scenario::built::Robot;
use pathfollow::system::params::DEG;
use pathfollow::system::{CpmArm, EulerLagrange, MechanicalModel};

mod common;

/// The S3 controller (closed form, or the constrained QP) at a state near the path.
type S3Follower = PathFollower<3, EulerLagrange<CpmArm>, AnyPath<3>>;

fn s3_controller(constrained: bool) -> (S3Follower, [f64; 8]) {
    let s3 = common::scenario("S3");
    let Robot::Cpm(arm) = common::robot(&s3).clone() else {
        panic!("S3 is the CPM")
    };
    let path = common::path3(&s3);
    let y = path.curve().point(2, 0.03) + Vector::<3>::new(0.001, -0.002, 0.001);
    let q = arm
        .tool_ik_wrist_joint(&[y[0], y[1], y[2]], 20.0 * DEG, true)
        .expect("IK");
    let limits = arm.limits().clone();
    let mut s = common::settings(&s3);
    s.redundancy.constrained = constrained;
    let controller = PathFollower::new(EulerLagrange::new(arm), path, &s, &limits, 4).expect("controller");
    let mut x = [0.0; 8];
    x[..4].copy_from_slice(&q);
    x[4..].copy_from_slice(&[0.05, 0.02, -0.03, 0.01]);
    (controller, x)
}

fn bench(c: &mut Criterion) {
    for (name, constrained) in [
        ("controller/s3_step", false),
        ("controller/s3_step_constrained", true),
    ] {
        let (mut controller, x) = s3_controller(constrained);
        let mut u = [0.0; 4];
        controller.compute(0.0, &x, &mut u).expect("first step");
        let mut t = 0.0;
        c.bench_function(name, |b| {
            b.iter(|| {
                t += 0.02;
                controller
                    .compute(black_box(t), black_box(&x), &mut u)
                    .expect("step");
                black_box(u[0])
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
