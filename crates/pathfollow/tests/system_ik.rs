//! The inverse-kinematics check of the reference paths (SPEC-NOTES §4): at every point
//! the output Jacobian's smallest singular value, the actuator stroke margins and the
//! joint-limit margins stay clear of zero.

use std::f64::consts::PI;

use pathfollow::path::Curve;
use pathfollow::path::spline::{Spline, SplineOptions};
use pathfollow::system::ik::{CpmRedundancy, PathIkReport};
use pathfollow::system::params::DEG;
use pathfollow::system::{CpmArm, CpmOutput};

/// Clear of zero: σ_min ≥ 0.05 m/rad, strokes ≥ 4 mm, joints ≥ 5°.
fn assert_clear(name: &str, r: &PathIkReport) {
    println!(
        "{name}: min σ(J) = {:.4} at point {}, min stroke margin = {:.4} m at {}, min joint margin = {:.2}° at {}",
        r.min_sigma.0,
        r.min_sigma.1,
        r.min_stroke_margin.0,
        r.min_stroke_margin.1,
        r.min_joint_margin.0 / DEG,
        r.min_joint_margin.1
    );
    assert!(r.min_sigma.0 > 0.05, "{name}: σ_min {:?}", r.min_sigma);
    assert!(
        r.min_stroke_margin.0 > 0.004,
        "{name}: stroke {:?}",
        r.min_stroke_margin
    );
    assert!(
        r.min_joint_margin.0 > 5.0 * DEG,
        "{name}: joints {:?}",
        r.min_joint_margin
    );
}

fn circle(n: usize, f: impl Fn(f64) -> Vec<f64>) -> Vec<Vec<f64>> {
    (0..n).map(|k| f(2.0 * PI * k as f64 / n as f64)).collect()
}

#[test]
fn s1_vertical_circle_is_feasible() {
    let arm = CpmArm::representative(CpmOutput::WristPose);
    let pts = circle(720, |l| vec![0.5 + 0.1 * l.cos(), 0.0, 0.1 * l.sin(), 0.0]);
    let r = arm.check_path(&pts, CpmRedundancy::None).unwrap();
    assert_clear("S1", &r);
}

#[test]
fn s2_horizontal_circle_is_feasible() {
    let arm = CpmArm::representative(CpmOutput::WristPose);
    let pts = circle(720, |l| vec![0.1 * l.cos(), 0.5 + 0.1 * l.sin(), 0.1, 0.0]);
    let r = arm.check_path(&pts, CpmRedundancy::None).unwrap();
    assert_clear("S2", &r);
}

/// The 15 waypoints of S3 (closed: the last equals the first).
fn s3_waypoints() -> Vec<[f64; 3]> {
    (0..=14)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / 14.0;
            [
                0.45 + 0.12 * (2.0 * t).sin(),
                0.15 * t.sin(),
                0.30 + 0.05 * (2.0 * t).cos(),
            ]
        })
        .collect()
}

/// S3's path proper: the closed quintic spline through the waypoints, chord-length
/// parametrized (§4.3.2), sampled `per_segment` times on each of its 14 segments.
fn s3_spline(w: &[[f64; 3]], per_segment: usize) -> Vec<Vec<f64>> {
    let pts: Vec<_> = w.iter().map(|p| nalgebra::Vector3::from(*p)).collect();
    let spline = Spline::<3>::new(&pts, SplineOptions::closed()).unwrap();
    assert_eq!((spline.segment_count(), spline.degree()), (14, 5));
    let mut out = Vec::new();
    for k in 0..spline.segment_count() {
        let (a, b) = spline.domain(k);
        for s in 0..per_segment {
            let l = a + (b - a) * s as f64 / per_segment as f64;
            out.push(spline.point(k, l).as_slice().to_vec());
        }
    }
    out
}

/// The trigonometric interpolant of the 14 distinct waypoints (by DFT), evaluated
/// densely: the quintic spline of S3 is being written concurrently; this is the smooth
/// closed curve through the same points.
fn trigonometric_interpolation(w: &[[f64; 3]], samples: usize) -> Vec<Vec<f64>> {
    let n = w.len() - 1;
    let coef = |c: usize, j: usize| -> (f64, f64) {
        let (mut a, mut b) = (0.0, 0.0);
        for (k, p) in w.iter().take(n).enumerate() {
            let t = 2.0 * PI * (j * k) as f64 / n as f64;
            a += p[c] * t.cos();
            b += p[c] * t.sin();
        }
        (a / n as f64, b / n as f64)
    };
    let half = n / 2;
    (0..samples)
        .map(|s| {
            let t = 2.0 * PI * s as f64 / samples as f64;
            (0..3)
                .map(|c| {
                    let mut v = coef(c, 0).0;
                    for j in 1..=half {
                        let (a, b) = coef(c, j);
                        let f = if 2 * j == n { 1.0 } else { 2.0 };
                        v += f * (a * (j as f64 * t).cos() + b * (j as f64 * t).sin());
                    }
                    v
                })
                .collect()
        })
        .collect()
}

#[test]
fn s3_path_is_feasible_for_both_wrist_ranges() {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let w = s3_waypoints();
    let dense = s3_spline(&w, 50);
    let trig = trigonometric_interpolation(&w, 700);
    // The interpolant passes through the waypoints.
    for (k, p) in w.iter().take(14).enumerate() {
        let s = &trigonometric_interpolation(&w, 14)[k];
        assert!((0..3).all(|c| (s[c] - p[c]).abs() < 1e-12));
    }
    let waypoints: Vec<Vec<f64>> = w.iter().map(|p| p.to_vec()).collect();
    // S3's two runs keep the wrist near the middle of 0–45° and of 45–90°; check the
    // ends of each range too.
    for q4 in [0.0, 22.5, 45.0, 67.5, 90.0] {
        for (label, pts) in [
            ("waypoints", &waypoints),
            ("spline", &dense),
            ("trigonometric", &trig),
        ] {
            let r = arm.check_path(pts, CpmRedundancy::WristJoint(q4 * DEG)).unwrap();
            assert_clear(&format!("S3 {label}, q4 = {q4}°"), &r);
        }
    }
    // A fixed angle with the ground as the redundancy choice.
    let r = arm
        .check_path(&dense, CpmRedundancy::GroundAngle(-15.0 * DEG))
        .unwrap();
    assert_clear("S3 spline, ψ = −15°", &r);
}

#[test]
fn ik_reports_unreachable_points() {
    let arm = CpmArm::representative(CpmOutput::WristPose);
    let err = arm
        .check_path(&[vec![2.0, 0.0, 0.0, 0.0]], CpmRedundancy::None)
        .unwrap_err();
    assert!(
        err.to_string().contains("inverse kinematics failed at point 0"),
        "{err}"
    );
    let err = arm
        .check_path(&[vec![0.5, 0.0, 0.0, 0.0]], CpmRedundancy::GroundAngle(0.0))
        .unwrap_err();
    assert!(err.to_string().contains("redundancy"), "{err}");
}
