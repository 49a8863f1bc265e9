//! The pose tube (issue 17, `path::pose`): its coordinates' rates, Jacobian and
//! second-order term against finite differences along smooth pose motions, with every
//! orientation component held and with the tool's z-axis free; the pose output of a URDF
//! arm against its tool-frame terms.

mod common;

use nalgebra::{Matrix3, Vector3};
use pathfollow::path::orientation::OrientationPath;
use pathfollow::path::pose::PoseTube;
use pathfollow::path::so3::{exp, exp_derivatives, log};
use pathfollow::path::spline::{Spline, SplineOptions};
use pathfollow::path::{Curve, TubeMap, Vector};

/// A smooth pose motion near the path: p(t) = σ(λ0 + c t) + offset(t), R(t) = R_d·exp(φ(t))
/// with (p, ṗ, p̈) and (R, ω, ω̇) exact (world ω, Ṙ = [ω]× R).
struct Motion {
    base: Matrix3<f64>,
    phi: [Vector3<f64>; 3],
    p: [Vector3<f64>; 3],
    segment: usize,
    lambda0: f64,
    rate: f64,
}

impl Motion {
    fn at(&self, tube: &PoseTube<Spline<3>>, t: f64) -> ([Vector<6>; 2], Vector<6>) {
        let mut d = [Vector::<3>::zeros(); 3];
        tube.position()
            .curve()
            .eval(self.segment, self.lambda0 + self.rate * t, &mut d);
        let c = self.rate;
        let pos = d[0] + self.p[0] + self.p[1] * t + self.p[2] * (t * t);
        let vel = d[1] * c + self.p[1] + self.p[2] * (2.0 * t);
        let acc = d[2] * (c * c) + self.p[2] * 2.0;
        let phi = self.phi[0] + self.phi[1] * t + self.phi[2] * (t * t);
        let phi_dot = self.phi[1] + self.phi[2] * (2.0 * t);
        let phi_ddot = self.phi[2] * 2.0;
        let (local, omega_b, alpha_b) = exp_derivatives(&phi, &phi_dot, &phi_ddot);
        let r = self.base * local;
        let (omega, omega_dot) = (r * omega_b, r * alpha_b);
        let rv = log(&r);
        let y = Vector::<6>::new(pos[0], pos[1], pos[2], rv[0], rv[1], rv[2]);
        let ydot = Vector::<6>::new(vel[0], vel[1], vel[2], omega[0], omega[1], omega[2]);
        let yddot = Vector::<6>::new(acc[0], acc[1], acc[2], omega_dot[0], omega_dot[1], omega_dot[2]);
        ([y, ydot], yddot)
    }
}

/// ŷ̇ = Dŷ·(ṗ, ω) against the central difference of ŷ, and ŷ̈ = Dŷ·(p̈, ω̇) + second
/// order against that of ŷ̇, along `motion`; returns the largest relative errors.
fn witness(tube: &PoseTube<Spline<3>>, motion: &Motion, label: &str) -> (f64, f64) {
    let h = 1e-5;
    let eval = |t: f64| {
        let ([y, ydot], yddot) = motion.at(tube, t);
        let mut warm = tube.start(&y);
        let c = tube.evaluate(&mut warm, &y, &ydot).expect("inside the tube");
        (c, ydot, yddot)
    };
    let (mut worst_rate, mut worst_acc) = (0.0_f64, 0.0_f64);
    for i in 0..6 {
        let t = 0.05 * i as f64;
        let (c, ydot, yddot) = eval(t);
        let (cp, _, _) = eval(t + h);
        let (cm, _, _) = eval(t - h);
        let rate_fd = (cp.yhat - cm.yhat) / (2.0 * h);
        let acc_fd = (cp.yhat_dot - cm.yhat_dot) / (2.0 * h);
        let rate = c.jacobian * ydot;
        let acc = c.jacobian * yddot + c.second_order;
        for r in 0..6 {
            let scale_rate = 1.0 + rate_fd[r].abs();
            let scale_acc = 1.0 + acc_fd[r].abs();
            worst_rate = worst_rate.max((rate[r] - rate_fd[r]).abs() / scale_rate);
            worst_rate = worst_rate.max((c.yhat_dot[r] - rate[r]).abs() / scale_rate);
            worst_acc = worst_acc.max((acc[r] - acc_fd[r]).abs() / scale_acc);
        }
    }
    println!("{label}: ŷ̇ vs finite differences {worst_rate:.2e}, ŷ̈ {worst_acc:.2e}");
    (worst_rate, worst_acc)
}

fn motions(tube: &PoseTube<Spline<3>>) -> Vec<Motion> {
    let mut out = Vec::new();
    for (segment, lambda) in [(0, 0.2), (7, 0.6), (13, 0.05), (27, 0.9)] {
        let (a, b) = tube.position().curve().domain(segment);
        let lambda0 = a + lambda * (b - a);
        let base = tube.orientation().rotation(segment, lambda0);
        out.push(Motion {
            base,
            phi: [
                Vector3::new(0.05, -0.08, 0.3),
                Vector3::new(0.4, 0.2, -0.9),
                Vector3::new(-0.3, 0.5, 0.7),
            ],
            p: [
                Vector3::new(0.003, -0.002, 0.004),
                Vector3::new(0.01, 0.02, -0.015),
                Vector3::new(-0.05, 0.03, 0.02),
            ],
            segment,
            lambda0,
            rate: 0.6 * (b - a),
        });
    }
    out
}

#[test]
fn held_orientation_coordinates_have_exact_rates() {
    let tube = common::glue_tube(None);
    for (i, m) in motions(&tube).iter().enumerate() {
        let (rate, acc) = witness(&tube, m, &format!("all held, motion {i}"));
        assert!(rate < 1e-8, "rate error {rate:e}");
        assert!(acc < 1e-6, "second-order error {acc:e}");
    }
}

#[test]
fn free_axis_coordinates_have_exact_rates() {
    for axis in 0..3 {
        let tube = common::glue_tube(Some(axis));
        assert_eq!(tube.free_components(), 1);
        for (i, m) in motions(&tube).iter().enumerate() {
            let (rate, acc) = witness(&tube, m, &format!("axis {axis} free, motion {i}"));
            assert!(rate < 1e-8, "rate error {rate:e}");
            assert!(acc < 1e-6, "second-order error {acc:e}");
        }
    }
}

/// On the path with the commanded orientation every held coordinate is zero; a rotation
/// about the free axis changes none of them (only the reported free component).
#[test]
fn the_free_rotation_leaves_the_held_coordinates_at_zero() {
    let tube = common::glue_tube(Some(2));
    for (segment, lambda) in [(3, 0.4), (19, 0.0), (26, 0.77)] {
        let (a, b) = tube.position().curve().domain(segment);
        let l = a + lambda * (b - a);
        let mut d = [Vector::<3>::zeros(); 1];
        tube.position().curve().eval(segment, l, &mut d);
        let rd = tube.orientation().rotation(segment, l);
        for spin in [0.0, 0.7, -2.5, 3.1] {
            let r = rd * exp(&Vector3::new(0.0, 0.0, spin));
            let rv = log(&r);
            let y = Vector::<6>::new(d[0][0], d[0][1], d[0][2], rv[0], rv[1], rv[2]);
            let mut warm = tube.start(&y);
            let c = tube
                .evaluate(&mut warm, &y, &Vector::<6>::zeros())
                .expect("on the path");
            for row in 1..5 {
                assert!(
                    c.yhat[row].abs() < 1e-12,
                    "spin {spin}: ŷ[{row}] = {:e}",
                    c.yhat[row]
                );
            }
            assert!(
                (c.yhat[5] - spin).abs() < 1e-12,
                "the free component reports the spin"
            );
            assert!(tube.orientation_error(segment, l, &r) < 1e-12);
        }
        // A tilt of the tool axis by 3 mrad about the path's x-axis reads as −3e-3·… on o¹
        // and as 3 mrad of orientation error.
        let tilt = rd * exp(&Vector3::new(3e-3, 0.0, 0.0));
        let rv = log(&tilt);
        let y = Vector::<6>::new(d[0][0], d[0][1], d[0][2], rv[0], rv[1], rv[2]);
        let mut warm = tube.start(&y);
        let c = tube
            .evaluate(&mut warm, &y, &Vector::<6>::zeros())
            .expect("on the path");
        assert!((c.yhat[3] - 3e-3_f64.sin()).abs() < 1e-12, "o¹ = {}", c.yhat[3]);
        assert!(c.yhat[4].abs() < 1e-12);
        assert!((tube.orientation_error(segment, l, &tilt) - 3e-3).abs() < 1e-12);
    }
}

#[test]
fn the_orientation_must_share_the_paths_segments() {
    let tube = common::glue_tube(None);
    let keyframes = vec![Matrix3::<f64>::identity(); 11];
    let other = Spline::new(
        &(0..=10)
            .map(|k| Vector::<3>::new(k as f64 * 0.1, 0.0, 0.0))
            .collect::<Vec<_>>(),
        SplineOptions::default(),
    )
    .expect("line");
    let orientation = OrientationPath::along(&other, &keyframes).expect("keyframes");
    let err = PoseTube::new(tube.position().clone(), orientation, None).expect_err("mismatch");
    assert!(err.to_string().contains("segments"), "{err}");
    let err = PoseTube::new(tube.position().clone(), tube.orientation().clone(), Some(3)).expect_err("axis");
    assert!(err.to_string().contains("free_axis"), "{err}");
}
