//! Frames on the reference paths (issue 2): on the S3 spline the completed Frenet e3 never
//! flips where the torsion changes sign; on the S7 figure-eight (planar, inflections) the
//! automatic choice is the planar frame and nothing is NaN anywhere.

mod common;

use pathfollow::path::frame::{Frame, FrameChoice, FrameKind};
use pathfollow::path::{Curve, MAX_DERIVATIVE, Vector};

fn sigma<const P: usize>(c: &dyn Curve<P>, k: usize, l: f64) -> [Vector<P>; MAX_DERIVATIVE + 1] {
    let mut d = [Vector::<P>::zeros(); MAX_DERIVATIVE + 1];
    c.eval(k, l, &mut d);
    d
}

#[test]
fn s3_frenet_e3_does_not_flip_where_the_torsion_changes_sign() {
    let s3 = common::s3_spline();
    let (frame, report) = Frame::build(&s3, FrameChoice::Auto).expect("frame");
    assert_eq!(frame.kind(), FrameKind::Frenet, "{}", report.reason);
    let (mut sign_changes, mut last_torsion, mut last_e3): (usize, f64, Option<Vector<3>>) = (0, 0.0, None);
    let mut worst_orthonormality = 0.0f64;
    let samples = 400;
    for k in 0..s3.segment_count() {
        for j in 0..=samples {
            let l = s3.span(k) * j as f64 / samples as f64;
            let d = sigma(&s3, k, l);
            let f = frame.eval(&s3, k, l, &d);
            // Torsion from the curve itself: ⟨σ' × σ'', σ'''⟩ / ‖σ' × σ''‖².
            let b = d[1].cross(&d[2]);
            let torsion = b.dot(&d[3]) / b.norm_squared();
            if last_torsion != 0.0 && torsion * last_torsion < 0.0 {
                sign_changes += 1;
            }
            last_torsion = torsion;
            let e3 = f.e[2];
            if let Some(prev) = last_e3 {
                assert!(prev.dot(&e3) > 0.9, "e3 flips at segment {k}, λ = {l}");
            }
            last_e3 = Some(e3);
            for a in 0..3 {
                for c in 0..3 {
                    let g = f.e[a].dot(&f.e[c]) - if a == c { 1.0 } else { 0.0 };
                    worst_orthonormality = worst_orthonormality.max(g.abs());
                }
            }
            assert!(
                (f.e[0].cross(&f.e[1]) - e3).norm() < 1e-12,
                "not positively oriented"
            );
        }
    }
    println!(
        "S3: torsion changes sign {sign_changes} times per lap; worst |eᵢ·eⱼ − δᵢⱼ| = {worst_orthonormality:e}"
    );
    assert!(
        sign_changes >= 2,
        "the S3 spline's torsion must change sign (it does, per SPEC-NOTES E3)"
    );
    assert!(worst_orthonormality < 1e-12);
}

#[test]
fn s7_figure_eight_gets_the_planar_frame_and_no_nan() {
    let s7 = common::s7_spline();
    let (frame, report) = Frame::build(&s7, FrameChoice::Auto).expect("frame");
    assert_eq!(frame.kind(), FrameKind::Planar, "{}", report.reason);
    let mut signed = (0usize, 0usize);
    for k in 0..s7.segment_count() {
        for j in 0..=500 {
            let l = s7.span(k) * j as f64 / 500.0;
            let d = sigma(&s7, k, l);
            let f = frame.eval(&s7, k, l, &d);
            for v in f.e.iter().chain(&f.de).chain(&f.dde) {
                assert!(v.iter().all(|x| x.is_finite()), "NaN at segment {k}, λ = {l}");
            }
            assert!(f.curvature.iter().all(|x| x.is_finite()));
            assert!(
                (f.e[2] - Vector::<3>::new(0.0, 0.0, 1.0)).norm() < 1e-15,
                "e3 must be +z"
            );
            if f.curvature[0] > 0.0 {
                signed.0 += 1;
            } else if f.curvature[0] < 0.0 {
                signed.1 += 1;
            }
        }
    }
    assert!(
        signed.0 > 0 && signed.1 > 0,
        "the figure-eight's curvature changes sign: {signed:?}"
    );
    // Frenet is refused there, naming where.
    let err = Frame::build(&s7, FrameChoice::Frenet).expect_err("Frenet cannot exist through inflections");
    println!("explicit Frenet on S7: {err}");
    assert!(err.to_string().contains("segment"));
}
