//! Shared test fixtures: the reference paths of SPEC-NOTES §4.
#![allow(dead_code)]

use pathfollow::path::Vector;
use pathfollow::path::spline::{Spline, SplineOptions};

/// S3 waypoints: t_k = 2πk/14, k = 0..14 (the last equals the first).
pub fn s3_waypoints() -> Vec<Vector<3>> {
    pathfollow::scenario::s3::waypoints()
}

/// S7 waypoints: t_k = 2πk/12, k = 0..12.
pub fn s7_waypoints() -> Vec<Vector<3>> {
    (0..=12)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 12.0;
            Vector::<3>::new(1.5 * (2.0 * t).sin(), 1.5 + 1.4 * t.sin(), 0.4)
        })
        .collect()
}

/// The closed quintic through the S3 waypoints.
pub fn s3_spline() -> Spline<3> {
    let mut w = s3_waypoints();
    w[14] = w[0];
    Spline::new(&w, SplineOptions::closed()).expect("S3 spline")
}

/// The closed quintic through the S7 waypoints.
pub fn s7_spline() -> Spline<3> {
    let mut w = s7_waypoints();
    w[12] = w[0];
    Spline::new(&w, SplineOptions::closed()).expect("S7 spline")
}

/// A small deterministic pseudo-random sequence in [−1, 1) (no dependency needed).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    pub fn vector<const P: usize>(&mut self) -> Vector<P> {
        Vector::<P>::from_fn(|_, _| self.next())
    }
}
