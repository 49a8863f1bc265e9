//! Analytic curves, arclength, the convexity test of Example 2 and Algorithm 1 on
//! analytic curves.

use pathfollow::path::analytic::{Ellipse, Line};
use pathfollow::path::arclength::ArcLength;
use pathfollow::path::convexity::{ConvexityTest, path_window, window_at};
use pathfollow::path::projection::{ProjectionSettings, WarmStart, global_search, project};
use pathfollow::path::{Curve, Vector};

fn example2() -> Ellipse<2> {
    Ellipse::new(
        Vector::<2>::zeros(),
        Vector::<2>::new(2.0, 0.0),
        Vector::<2>::new(0.0, 1.0),
    )
    .expect("ellipse")
}

fn tilted_circle() -> Ellipse<4> {
    // The S1 circle: centre (0.5, 0, 0), r = 0.1, Y_c1 = x, Y_c2 = z, ψ = 0.3.
    Ellipse::circle(
        Vector::<4>::new(0.5, 0.0, 0.0, 0.3),
        0.1,
        Vector::<4>::new(1.0, 0.0, 0.0, 0.0),
        Vector::<4>::new(0.0, 0.0, 1.0, 0.0),
    )
    .expect("circle")
}

/// Central differences of derivative `i` against derivative `i + 1`.
fn check_derivatives<const P: usize>(curve: &dyn Curve<P>, k: usize, lambda: f64, orders: usize) {
    let h = 1e-5;
    let mut at = [Vector::<P>::zeros(); 9];
    let mut plus = [Vector::<P>::zeros(); 9];
    let mut minus = [Vector::<P>::zeros(); 9];
    curve.eval(k, lambda, &mut at[..=orders]);
    curve.eval(k, lambda + h, &mut plus[..=orders]);
    curve.eval(k, lambda - h, &mut minus[..=orders]);
    for i in 0..orders {
        let fd = (plus[i] - minus[i]) / (2.0 * h);
        let scale = at[i + 1].norm().max(1.0);
        assert!(
            (fd - at[i + 1]).norm() < 1e-8 * scale,
            "order {} at λ = {lambda}: fd {fd:?} vs {:?}",
            i + 1,
            at[i + 1]
        );
    }
}

#[test]
fn analytic_derivatives_match_finite_differences() {
    for &l in &[0.0, 0.3, 2.0, 5.9] {
        check_derivatives(&example2(), 0, l, 7);
        check_derivatives(&tilted_circle(), 0, l, 7);
    }
    let line = Line::new(Vector::<3>::new(0.0, 1.0, 2.0), Vector::<3>::new(1.0, -1.0, 0.5)).expect("line");
    check_derivatives(&line, 0, 0.7, 5);
}

#[test]
fn circle_keeps_orientation_coordinate_constant() {
    let c = tilted_circle();
    let mut d = [Vector::<4>::zeros(); 4];
    for j in 0..50 {
        c.eval(0, j as f64 * 0.13, &mut d);
        assert_eq!(d[0][3], 0.3);
        assert_eq!(d[0][1], 0.0);
        for o in &d[1..] {
            assert_eq!(o[3], 0.0);
        }
        assert!(((d[0] - Vector::<4>::new(0.5, 0.0, 0.0, 0.3)).norm() - 0.1).abs() < 1e-15);
    }
}

#[test]
fn bad_analytic_parameters_are_errors() {
    let z = Vector::<3>::zeros();
    let x = Vector::<3>::new(1.0, 0.0, 0.0);
    assert!(Ellipse::circle(z, -1.0, x, Vector::<3>::new(0.0, 1.0, 0.0)).is_err());
    assert!(Ellipse::circle(z, 1.0, x, x).is_err());
    assert!(Ellipse::new(z, x, x * 2.0).is_err());
    assert!(
        Ellipse::new(
            Vector::<3>::new(f64::NAN, 0.0, 0.0),
            x,
            Vector::<3>::new(0.0, 1.0, 0.0)
        )
        .is_err()
    );
    assert!(Line::new(x, x).is_err());
}

#[test]
fn arclength_of_circle_line_and_ellipse() {
    let c = tilted_circle();
    let a = ArcLength::new(&c);
    assert!((a.total() - std::f64::consts::TAU * 0.1).abs() < 1e-14);
    assert!((a.along(&c, 0, 1.0) - 0.1).abs() < 1e-15);
    let line = Line::new(Vector::<2>::new(0.0, 0.0), Vector::<2>::new(3.0, 4.0)).expect("line");
    assert!((ArcLength::new(&line).total() - 5.0).abs() < 1e-14);
    // Ellipse (2 cos, sin): perimeter 4·2·E(e²=3/4) = 9.688448220547675 (complete elliptic integral).
    let e = example2();
    let ae = ArcLength::new(&e);
    assert!(
        (ae.total() - 9.688_448_220_547_675).abs() < 1e-12,
        "{}",
        ae.total()
    );
    // Inverse map round trip.
    for j in 0..40 {
        let s = ae.total() * j as f64 / 40.0 + 0.01;
        let (k, l) = ae.locate(&e, s);
        assert!((ae.along(&e, k, l) - s).abs() < 1e-12, "s = {s}");
    }
    // Closed paths wrap s.
    let (_, l) = ae.locate(&e, ae.total() + 0.5);
    assert!((ae.along(&e, 0, l) - 0.5).abs() < 1e-12);
}

#[test]
fn example2_convexity_windows() {
    let e = example2();
    let thesis = window_at(&e, ConvexityTest::Distance, 0, 0.0);
    assert!((thesis - 1.5136).abs() < 1e-4, "(4.7) window {thesis}");
    let squared = window_at(&e, ConvexityTest::SquaredDistance, 0, 0.0);
    assert!((squared - 2.0358).abs() < 1e-4, "squared window {squared}");
    // E4: the printed test degenerates where ⟨σ',σ''⟩ ≠ 0, e.g. λ* = π/4.
    let degenerate = window_at(&e, ConvexityTest::Distance, 0, std::f64::consts::FRAC_PI_4);
    assert!(degenerate < 1e-3, "{degenerate}");
    let whole = path_window(&e, ConvexityTest::SquaredDistance, 64);
    assert!(whole.delta_lambda > 0.1 && whole.delta_lambda <= squared + 1e-12);
    assert!((whole.safe_speed(0.02) - whole.delta_lambda * whole.min_speed / 0.02).abs() < 1e-12);
    assert!((whole.min_speed - 1.0).abs() < 1e-3);
}

#[test]
fn algorithm1_agrees_with_global_search_on_the_ellipse() {
    let e = example2();
    let settings = ProjectionSettings::default();
    let window = path_window(&e, ConvexityTest::SquaredDistance, 64).delta_lambda;
    for j in 0..200 {
        let t = j as f64 * 0.031;
        let y = Vector::<2>::new(2.1 * t.cos() + 0.05 * (3.0 * t).sin(), 0.9 * t.sin());
        let g = global_search(&e, &y, 512);
        for offset in [-0.9, -0.5, 0.0, 0.4, 0.9] {
            let mut warm = WarmStart::new(
                0,
                (g.lambda + offset * window).rem_euclid(std::f64::consts::TAU),
                0.01,
            );
            let p = project(&e, &y, &mut warm, &settings);
            assert!(p.converged);
            let dl = (p.lambda - g.lambda + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            assert!(
                dl.abs() < 1e-9,
                "y = {y:?}, offset {offset}: {} vs {}",
                p.lambda,
                g.lambda
            );
            assert!(p.iterations > 0 || offset == 0.0);
        }
    }
}

#[test]
fn open_line_projects_onto_its_end_points() {
    let line = Line::new(Vector::<2>::new(0.0, 0.0), Vector::<2>::new(1.0, 0.0)).expect("line");
    let settings = ProjectionSettings::default();
    let mut warm = WarmStart::new(0, 0.9, 0.05);
    let p = project(&line, &Vector::<2>::new(1.7, 0.2), &mut warm, &settings);
    assert!(p.at_end);
    assert_eq!(p.lambda, 1.0);
    let g = global_search(&line, &Vector::<2>::new(-0.5, 0.2), 16);
    assert!(g.at_end && g.lambda == 0.0);
}
