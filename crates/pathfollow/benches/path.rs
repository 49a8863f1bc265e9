//! Per-step path costs on S3: one warm-started projection (Algorithm 1 + Newton) and one
//! tube-coordinates evaluation with all derivatives.
//!
//! `cargo bench -p pathfollow --bench path`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pathfollow::path::file::AnyPath;
use pathfollow::path::projection::project;
use pathfollow::path::{Curve, TubeMap, Vector};

mod common;

fn s3() -> AnyPath<3> {
    common::path3(&common::scenario("S3"))
}

fn bench(c: &mut Criterion) {
    let path = s3();
    let curve = path.curve();
    // The output 3 mm off the path, having moved one 20 ms step at 0.1 m/s since the
    // last projection (what the warm start sees in S3).
    let (k, lambda) = path.arclength().locate(curve, 0.6);
    let (k0, lambda0) = path.arclength().locate(curve, 0.6 - 0.002);
    let y = curve.point(k, lambda) + Vector::<3>::new(0.002, -0.001, 0.002);
    let ydot = Vector::<3>::new(0.05, 0.08, -0.01);
    let start = pathfollow::path::projection::WarmStart::new(k0, lambda0, 0.002);
    c.bench_function("path/s3_projection_warm", |b| {
        b.iter(|| {
            let mut warm = start;
            black_box(project(curve, black_box(&y), &mut warm, path.settings()))
        })
    });
    c.bench_function("path/s3_tube_coordinates", |b| {
        b.iter(|| {
            let mut warm = start;
            black_box(
                path.evaluate(&mut warm, black_box(&y), black_box(&ydot))
                    .expect("inside"),
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
