//! Spline construction and evaluation costs: building 1000-waypoint quintics in R^3 (the
//! B-spline Gram system: banded Cholesky for open ends, sparse Cholesky for the periodic
//! one), and one `eval` with six derivatives (what the frame and tube map of §4.2.1 ask
//! for per control step).
//!
//! `cargo bench -p pathfollow --bench spline -- --warm-up-time 1 --measurement-time 3`
//!
//! Side by side with scipy: `python3 scripts/bench_spline_scipy.py` times
//! `make_interp_spline` on the same waypoints (`open_walk`, `closed_loop` below, same
//! degree and ends, chord-length knots) and prints the median of many builds under the
//! same names. Keep the waypoint formulas of both in step.

use std::f64::consts::TAU;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pathfollow::path::spline::{Spline, SplineOptions};
use pathfollow::path::{Curve, Vector};

/// A wavy closed loop of `count` waypoints (distinct, uneven chords).
fn closed_loop(count: usize) -> Vec<Vector<3>> {
    (0..count)
        .map(|k| {
            let t = TAU * k as f64 / count as f64;
            let r = 1.0 + 0.2 * (7.0 * t).sin();
            Vector::<3>::new(r * t.cos(), r * t.sin(), 0.3 * (5.0 * t).cos())
        })
        .collect()
}

/// An open helix-like walk of `count` waypoints.
fn open_walk(count: usize) -> Vec<Vector<3>> {
    (0..count)
        .map(|k| {
            let t = 0.05 * k as f64;
            Vector::<3>::new(
                t.cos() + 0.01 * k as f64,
                t.sin(),
                0.002 * k as f64 + 0.1 * (3.0 * t).sin(),
            )
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("spline");
    let closed = closed_loop(1000);
    group.bench_function("build_1000_quintic_closed", |b| {
        b.iter(|| Spline::new(black_box(&closed), SplineOptions::closed()).expect("closed quintic"))
    });
    let open = open_walk(1000);
    group.bench_function("build_1000_quintic_open", |b| {
        b.iter(|| Spline::new(black_box(&open), SplineOptions::open()).expect("open quintic"))
    });
    let spline = Spline::new(&closed, SplineOptions::closed()).expect("closed quintic");
    let k = 417;
    let lambda = 0.37 * spline.span(k);
    group.bench_function("eval_6_derivatives", |b| {
        let mut out = [Vector::<3>::zeros(); 7];
        b.iter(|| {
            spline.eval(black_box(k), black_box(lambda), &mut out);
            black_box(out[6])
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
