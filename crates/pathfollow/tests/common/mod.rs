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

/// The exactness witness of the decoupling (issue 4) for a closed loop sampled by
/// `simulate_continuous` on a perfect model with the transversal PD `(kp, kd)` and the
/// speed PI `(pi_kp, pi_ki)` toward `speed`, both critically damped: ξ1 on each
/// transversal axis follows (ξ0 + (ξ̇0 + ωξ0)t)e^{−ωt}, ω = k_d/2, from its own start, and
/// η2 follows η2_ref − e0(1 − ω_η t)e^{−ω_η t}, ω_η = k_p/2 (ë + k_p ė + k_i e = 0 with
/// ė(0) = −k_p e(0): the integral starts at 0), both to 1e-6 relative. `label` names
/// the arm in the output.
pub fn assert_designed_response(
    samples: &[pathfollow::control::continuous::ContinuousSample<3>],
    (kp, kd): (f64, f64),
    (pi_kp, pi_ki): (f64, f64),
    speed: f64,
    label: &str,
) {
    let w = kd / 2.0;
    assert!((w * w - kp).abs() < 1e-12, "the PD must be critically damped");
    let w_eta = pi_kp / 2.0;
    assert!(
        (w_eta * w_eta - pi_ki).abs() < 1e-12,
        "the PI must be critically damped"
    );
    let designed_xi = |x0: f64, v0: f64, t: f64| (x0 + (v0 + w * x0) * t) * (-w * t).exp();
    let first = &samples[0].report.tube;
    for axis in 1..=2 {
        let (x0, v0) = (first.yhat[axis], first.yhat_dot[axis]);
        assert!(
            x0.abs() > 1e-4,
            "the start must be off the path on axis {axis}: ξ1 = {x0}"
        );
        let scale = samples
            .iter()
            .fold(0.0f64, |m, s| m.max(designed_xi(x0, v0, s.t).abs()));
        let worst = samples.iter().fold(0.0f64, |m, s| {
            m.max((s.report.tube.yhat[axis] - designed_xi(x0, v0, s.t)).abs())
        });
        println!(
            "{label} axis {axis}: max |ξ1 − designed| / max|ξ1| = {:.3e} over {} samples",
            worst / scale,
            samples.len()
        );
        assert!(
            worst / scale < 1e-6,
            "{label} axis {axis}: ξ1 departs from the designed response by {:e} relative",
            worst / scale
        );
    }
    let e0 = speed - first.yhat_dot[0];
    assert!(e0.abs() > 0.01, "the start must have a speed error");
    let worst = samples.iter().fold(0.0f64, |m, s| {
        let designed = speed - e0 * (1.0 - w_eta * s.t) * (-w_eta * s.t).exp();
        m.max((s.report.tube.yhat_dot[0] - designed).abs())
    });
    println!("{label} η2: max |η2 − PI design| = {worst:.3e} m/s (initial error {e0:.3} m/s)");
    assert!(
        worst < 1e-6 * e0.abs(),
        "{label}: η2 departs from the PI design by {worst:e}"
    );
}
