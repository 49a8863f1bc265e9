//! One control step of the path-following controller on S3 (CPM-like arm, 4 joints, 14
//! quintic segments): system split, Algorithm 1, tube coordinates, decoupling, outer
//! loops, redundancy resolution and saturation.
//!
//! `cargo bench -p pathfollow --bench controller`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pathfollow::control::PathFollower;
use pathfollow::path::{Curve, Vector};
use pathfollow::scenario::s3::{WristRange, path, settings};
use pathfollow::system::params::DEG;
use pathfollow::system::{CpmArm, CpmOutput, EulerLagrange, MechanicalModel};

fn bench(c: &mut Criterion) {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let path = path().expect("S3 path");
    let y = path.curve().point(2, 0.03) + Vector::<3>::new(0.001, -0.002, 0.001);
    let q = arm
        .tool_ik_wrist_joint(&[y[0], y[1], y[2]], 20.0 * DEG, true)
        .expect("IK");
    let limits = arm.limits().clone();
    let mut controller = PathFollower::new(
        EulerLagrange::new(arm),
        path,
        &settings(WristRange::Low),
        &limits,
        4,
    )
    .expect("controller");
    let mut x = [0.0; 8];
    x[..4].copy_from_slice(&q);
    x[4..].copy_from_slice(&[0.05, 0.02, -0.03, 0.01]);
    let mut u = [0.0; 4];
    controller.compute(0.0, &x, &mut u).expect("first step");
    let mut t = 0.0;
    c.bench_function("controller/s3_step", |b| {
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
