//! Tests of the moving frames (E3, Remark 4.1.2, (4.8), (4.11)) on analytic test curves
//! with exact derivatives of any order, split into several segments so that stitches
//! are exercised.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::f64::consts::PI;

use nalgebra::DMatrix;
use pathfollow::path::frame::{Frame, FrameChoice, FrameJet, FrameKind};
use pathfollow::path::{Curve, MAX_DERIVATIVE, PathError, Vector};

// ---------------------------------------------------------------------------------
// A counting allocator (per thread, so that tests running in parallel do not disturb
// each other's counts).

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

// ---------------------------------------------------------------------------------
// Test curves: each coordinate a sum of polynomial and cosine terms of a global
// parameter x; segment k is x = offset_k + λ for λ in its domain.

#[derive(Debug, Clone)]
enum Term {
    /// Σ c_i x^i.
    Poly(Vec<f64>),
    /// a cos(ω x + φ).
    Cos(f64, f64, f64),
}

impl Term {
    fn sin(a: f64, w: f64) -> Self {
        Term::Cos(a, w, -PI / 2.0)
    }
    fn cos(a: f64, w: f64) -> Self {
        Term::Cos(a, w, 0.0)
    }
    fn constant(c: f64) -> Self {
        Term::Poly(vec![c])
    }
    fn derivative(&self, x: f64, n: usize) -> f64 {
        match self {
            Term::Poly(c) => {
                let mut sum = 0.0;
                for (i, &ci) in c.iter().enumerate().skip(n) {
                    let falling: f64 = ((i - n + 1)..=i).map(|m| m as f64).product();
                    sum += ci * falling * x.powi((i - n) as i32);
                }
                sum
            }
            Term::Cos(a, w, phi) => a * w.powi(n as i32) * (w * x + phi + n as f64 * PI / 2.0).cos(),
        }
    }
}

#[derive(Debug, Clone)]
struct TestCurve<const P: usize> {
    coords: Vec<Vec<Term>>,
    /// (offset, λ_min, λ_max) per segment.
    segments: Vec<(f64, f64, f64)>,
    closed: bool,
}

impl<const P: usize> TestCurve<P> {
    /// The curve x ↦ coords(x) on [x0, x1] split at the given fractions, each segment
    /// parametrized locally from 0 (σ_k(λ) = f(x_k + λ), λ ∈ [0, l_k]).
    fn new(coords: Vec<Vec<Term>>, (x0, x1): (f64, f64), cuts: &[f64], closed: bool) -> Self {
        assert_eq!(coords.len(), P);
        let mut knots = vec![x0];
        knots.extend(cuts.iter().map(|f| x0 + f * (x1 - x0)));
        knots.push(x1);
        let segments = knots.windows(2).map(|w| (w[0], 0.0, w[1] - w[0])).collect();
        Self {
            coords,
            segments,
            closed,
        }
    }
    /// Same, but each segment keeps the global parameter (σ_k(λ) = f(λ), λ ∈ [x_k, x_{k+1}]).
    fn global(coords: Vec<Vec<Term>>, (x0, x1): (f64, f64), cuts: &[f64], closed: bool) -> Self {
        let mut c = Self::new(coords, (x0, x1), cuts, closed);
        for s in &mut c.segments {
            *s = (0.0, s.0, s.0 + s.2);
        }
        c
    }
    fn global_parameter(&self, k: usize, lambda: f64) -> f64 {
        self.segments[k].0 + lambda
    }
}

impl<const P: usize> Curve<P> for TestCurve<P> {
    fn segment_count(&self) -> usize {
        self.segments.len()
    }
    fn domain(&self, k: usize) -> (f64, f64) {
        (self.segments[k].1, self.segments[k].2)
    }
    fn is_closed(&self) -> bool {
        self.closed
    }
    fn continuity(&self) -> usize {
        usize::MAX
    }
    fn eval(&self, k: usize, lambda: f64, out: &mut [Vector<P>]) {
        let x = self.segments[k].0 + lambda;
        for (n, o) in out.iter_mut().enumerate() {
            for (i, terms) in self.coords.iter().enumerate() {
                o[i] = terms.iter().map(|t| t.derivative(x, n)).sum();
            }
        }
    }
}

use Term as T;

/// (cos t, sin t, 0.5 t), t ∈ [0, 4π], three segments.
fn helix() -> TestCurve<3> {
    TestCurve::new(
        vec![
            vec![T::cos(1.0, 1.0)],
            vec![T::sin(1.0, 1.0)],
            vec![T::Poly(vec![0.0, 0.5])],
        ],
        (0.0, 4.0 * PI),
        &[0.3, 0.7],
        false,
    )
}

/// (t, t², t⁴), t ∈ [−1, 1]: curvature never vanishes, torsion ∝ 48t changes sign at 0.
fn torsion_flip() -> TestCurve<3> {
    TestCurve::global(
        vec![
            vec![T::Poly(vec![0.0, 1.0])],
            vec![T::Poly(vec![0.0, 0.0, 1.0])],
            vec![T::Poly(vec![0.0, 0.0, 0.0, 0.0, 1.0])],
        ],
        (-1.0, 1.0),
        &[0.4],
        false,
    )
}

/// (λ, sin λ, 0.4): planar, with inflections at multiples of π.
fn sine_wave() -> TestCurve<3> {
    TestCurve::new(
        vec![
            vec![T::Poly(vec![0.0, 1.0])],
            vec![T::sin(1.0, 1.0)],
            vec![T::constant(0.4)],
        ],
        (0.0, 4.0 * PI),
        &[0.5],
        false,
    )
}

/// The S7 figure-eight (1.5 sin 2t, 1.5 + 1.4 sin t, 0.4), closed, three segments.
fn figure_eight() -> TestCurve<3> {
    TestCurve::new(
        vec![
            vec![T::sin(1.5, 2.0)],
            vec![T::constant(1.5), T::sin(1.4, 1.0)],
            vec![T::constant(0.4)],
        ],
        (0.0, 2.0 * PI),
        &[0.2, 0.65],
        true,
    )
}

/// (sin 2t, sin t, 0.3 sin 3t + 0.3(1 − cos t)²), closed: σ''(0) = 0 (an inflection),
/// not planar.
fn closed_with_inflection() -> TestCurve<3> {
    TestCurve::new(
        vec![
            vec![T::sin(1.0, 2.0)],
            vec![T::sin(1.0, 1.0)],
            // 0.3(1 − cos t)² = 0.3(1.5 − 2 cos t + 0.5 cos 2t): even, O(t⁴) at 0, so it
            // keeps σ''(0) = 0 but breaks the point symmetry σ(−t) = −σ(t) (with it,
            // the holonomy would vanish).
            vec![
                T::sin(0.3, 3.0),
                T::constant(0.45),
                T::cos(-0.6, 1.0),
                T::cos(0.15, 2.0),
            ],
        ],
        (0.0, 2.0 * PI),
        &[0.37],
        true,
    )
}

/// (λ, sin λ, 0.3 λ³) on [−1, 2], segments [−1, 0.5] and [0.5, 2] in the global
/// parameter: σ''(0) = 0, an inflection at segment 0, λ = 0.
fn open_with_inflection() -> TestCurve<3> {
    TestCurve::global(
        vec![
            vec![T::Poly(vec![0.0, 1.0])],
            vec![T::sin(1.0, 1.0)],
            vec![T::Poly(vec![0.0, 0.0, 0.0, 0.3])],
        ],
        (-1.0, 2.0),
        &[0.5],
        false,
    )
}

/// The trefoil knot (sin t + 2 sin 2t, cos t − 2 cos 2t, −sin 3t), closed, curvature
/// never zero.
fn trefoil() -> TestCurve<3> {
    TestCurve::new(
        vec![
            vec![T::sin(1.0, 1.0), T::sin(2.0, 2.0)],
            vec![T::cos(1.0, 1.0), T::cos(-2.0, 2.0)],
            vec![T::sin(-1.0, 3.0)],
        ],
        (0.0, 2.0 * PI),
        &[0.25, 0.5, 0.8],
        true,
    )
}

/// (cos t, sin t, 0.5 cos 2t, 0.5 sin 2t) in R^4, closed: σ', σ'', σ''' independent.
fn curve_r4() -> TestCurve<4> {
    TestCurve::new(
        vec![
            vec![T::cos(1.0, 1.0)],
            vec![T::sin(1.0, 1.0)],
            vec![T::cos(0.5, 2.0)],
            vec![T::sin(0.5, 2.0)],
        ],
        (0.0, 2.0 * PI),
        &[0.5],
        true,
    )
}

/// S1-like: circle of radius 0.1 about (0.5, 0, 0) in the x–z plane, orientation 0.
fn circle_r4() -> TestCurve<4> {
    TestCurve::new(
        vec![
            vec![T::constant(0.5), T::cos(0.1, 1.0)],
            vec![T::constant(0.0)],
            vec![T::sin(0.1, 1.0)],
            vec![T::constant(0.0)],
        ],
        (0.0, 2.0 * PI),
        &[0.5],
        true,
    )
}

/// A closed curve in R^5 (for the general holonomy).
fn curve_r5() -> TestCurve<5> {
    TestCurve::new(
        vec![
            vec![T::cos(1.0, 1.0)],
            vec![T::sin(1.0, 1.0)],
            vec![T::cos(0.5, 2.0)],
            vec![T::sin(0.5, 2.0)],
            vec![T::sin(0.3, 3.0)],
        ],
        (0.0, 2.0 * PI),
        &[0.5],
        true,
    )
}

/// The ellipse (2 cos t, sin t) of Example 2.
fn ellipse() -> TestCurve<2> {
    TestCurve::new(
        vec![vec![T::cos(2.0, 1.0)], vec![T::sin(1.0, 1.0)]],
        (0.0, 2.0 * PI),
        &[0.5],
        true,
    )
}

fn line(start: [f64; 3], dir: [f64; 3]) -> TestCurve<3> {
    TestCurve::new(
        (0..3).map(|i| vec![T::Poly(vec![start[i], dir[i]])]).collect(),
        (0.0, 2.0),
        &[0.5],
        false,
    )
}

// ---------------------------------------------------------------------------------
// Checks.

fn det<const P: usize>(e: &[Vector<P>; P]) -> f64 {
    DMatrix::from_fn(P, P, |i, j| e[j][i]).determinant()
}

fn assert_orthonormal<const P: usize>(jet: &FrameJet<P>, tol: f64, what: &str) {
    for i in 0..P {
        for j in 0..P {
            let want = if i == j { 1.0 } else { 0.0 };
            let got = jet.e[i].dot(&jet.e[j]);
            assert!(
                (got - want).abs() < tol,
                "{what}: ⟨e{},e{}⟩ = {got}",
                i + 1,
                j + 1
            );
        }
    }
    let d = det(&jet.e);
    assert!((d - 1.0).abs() < tol, "{what}: det = {d}");
    for v in jet.e.iter().chain(&jet.de).chain(&jet.dde) {
        assert!(v.iter().all(|x| x.is_finite()), "{what}: not finite");
    }
    assert!(
        jet.curvature.iter().all(|x| x.is_finite()),
        "{what}: curvature not finite"
    );
}

fn assert_unit_tangent<const P: usize, C: Curve<P>>(curve: &C, k: usize, l: f64, jet: &FrameJet<P>) {
    let mut s = [Vector::<P>::zeros(); 2];
    curve.eval(k, l, &mut s);
    let t = s[1] / s[1].norm();
    assert!((jet.e[0] - t).norm() < 1e-14, "e1 is not σ'/‖σ'‖ at ({k}, {l})");
}

/// Fourth-order central difference of f at l with step h.
fn fd<const P: usize>(f: impl Fn(f64) -> [Vector<P>; P], l: f64, h: f64) -> [Vector<P>; P] {
    let (p1, m1, p2, m2) = (f(l + h), f(l - h), f(l + 2.0 * h), f(l - 2.0 * h));
    std::array::from_fn(|j| ((p1[j] - m1[j]) * 8.0 - (p2[j] - m2[j])) / (12.0 * h))
}

/// e' and e'' against finite differences of e and e' (relative 1e-7).
fn assert_derivatives<const P: usize, C: Curve<P>>(
    frame: &Frame<P>,
    curve: &C,
    k: usize,
    l: f64,
    what: &str,
) {
    let h = 1e-3 * curve.span(k).min(1.0);
    let jet = frame.eval_at(curve, k, l);
    let fd_e = fd(|x| frame.eval_at(curve, k, x).e, l, h);
    let fd_de = fd(|x| frame.eval_at(curve, k, x).de, l, h);
    let scale_d = jet.de.iter().map(|v| v.norm()).fold(1.0, f64::max);
    let scale_dd = jet.dde.iter().map(|v| v.norm()).fold(1.0, f64::max);
    for j in 0..P {
        let err = (jet.de[j] - fd_e[j]).norm();
        assert!(
            err < 1e-7 * scale_d,
            "{what}: e{}' at ({k}, {l}): error {err:e} (scale {scale_d})",
            j + 1
        );
        let err = (jet.dde[j] - fd_de[j]).norm();
        assert!(
            err < 1e-7 * scale_dd,
            "{what}: e{}'' at ({k}, {l}): error {err:e} (scale {scale_dd})",
            j + 1
        );
    }
}

/// Frame, first and second derivative continuous at every stitch (and the closure).
fn assert_stitches<const P: usize, C: Curve<P>>(frame: &Frame<P>, curve: &C, tol: f64, what: &str) {
    for k in 0..curve.segment_count() {
        let Some(next) = curve.next_segment(k) else {
            continue;
        };
        let a = frame.eval_at(curve, k, curve.domain(k).1);
        let b = frame.eval_at(curve, next, curve.domain(next).0);
        let scale = a.dde.iter().map(|v| v.norm()).fold(1.0, f64::max);
        for j in 0..P {
            assert!(
                (a.e[j] - b.e[j]).norm() < tol,
                "{what}: e{} jumps at stitch {k}→{next}",
                j + 1
            );
            assert!(
                (a.de[j] - b.de[j]).norm() < tol * scale,
                "{what}: e{}' jumps at stitch {k}→{next}",
                j + 1
            );
            assert!(
                (a.dde[j] - b.dde[j]).norm() < tol * scale,
                "{what}: e{}'' jumps at {k}→{next}",
                j + 1
            );
        }
    }
}

/// Evaluates on n points per segment, checks orthonormality and e_1, returns the
/// largest change of any e_j between consecutive points (continuity witness).
fn sweep<const P: usize, C: Curve<P>>(frame: &Frame<P>, curve: &C, n: usize, what: &str) -> f64 {
    let mut prev: Option<FrameJet<P>> = None;
    let mut worst: f64 = 0.0;
    for k in 0..curve.segment_count() {
        let (a, b) = curve.domain(k);
        for i in 0..=n {
            let l = a + (b - a) * i as f64 / n as f64;
            let jet = frame.eval_at(curve, k, l);
            assert_orthonormal(&jet, 1e-12, what);
            assert_unit_tangent(curve, k, l, &jet);
            if let Some(p) = &prev {
                for j in 0..P {
                    worst = worst.max((jet.e[j] - p.e[j]).norm());
                }
            }
            prev = Some(jet);
        }
    }
    worst
}

fn sample_points<C: Curve<P>, const P: usize>(curve: &C, per_segment: usize) -> Vec<(usize, f64)> {
    let mut out = Vec::new();
    for k in 0..curve.segment_count() {
        let (a, b) = curve.domain(k);
        for i in 0..=per_segment {
            out.push((k, a + (b - a) * (i as f64 + 0.37) / (per_segment as f64 + 1.0)));
        }
    }
    out
}

// ---------------------------------------------------------------------------------
// Frenet with completion.

#[test]
fn helix_is_frenet_orthonormal_and_satisfies_frenet_serret() {
    let curve = helix();
    let (frame, report) = Frame::build(&curve, FrameChoice::Auto).expect("helix builds");
    assert_eq!(frame.kind(), FrameKind::Frenet, "{}", report.reason);
    assert_eq!(frame.derivatives_needed(), 4);
    assert!(report.reason.contains("min χ1"), "{}", report.reason);
    // κ = 1/(1 + c²), τ = c/(1 + c²) with c = 0.5.
    let (kappa, tau) = (1.0 / 1.25, 0.5 / 1.25);
    let m = report.min_curvature.expect("P = 3 reports χ1");
    assert!((m.value - kappa).abs() < 1e-12);
    for (k, l) in sample_points(&curve, 12) {
        let jet = frame.eval_at(&curve, k, l);
        assert_orthonormal(&jet, 1e-12, "helix");
        assert_unit_tangent(&curve, k, l, &jet);
        assert!((jet.curvature[0] - kappa).abs() < 1e-12 && (jet.curvature[1] - tau).abs() < 1e-12);
        // (4.11): e_i' = ‖σ'‖(−χ_{i−1} e_{i−1} + χ_i e_{i+1}).
        let speed = 1.25f64.sqrt();
        for i in 0..3 {
            let mut rhs = Vector::<3>::zeros();
            if i > 0 {
                rhs -= jet.e[i - 1] * jet.curvature[i - 1];
            }
            if i + 1 < 3 {
                rhs += jet.e[i + 1] * jet.curvature[i];
            }
            assert!((jet.de[i] - rhs * speed).norm() < 1e-12, "(4.11) row {i}");
        }
        assert_derivatives(&frame, &curve, k, l, "helix Frenet");
    }
    assert_stitches(&frame, &curve, 1e-12, "helix Frenet");
    assert!(sweep(&frame, &curve, 400, "helix") < 0.05);
}

#[test]
fn frenet_in_r4_satisfies_4_11() {
    let curve = curve_r4();
    let (frame, report) = Frame::build(&curve, FrameChoice::Auto).expect("builds");
    assert_eq!(frame.kind(), FrameKind::Frenet, "{}", report.reason);
    assert_eq!(frame.derivatives_needed(), 5);
    for (k, l) in sample_points(&curve, 10) {
        let jet = frame.eval_at(&curve, k, l);
        assert_orthonormal(&jet, 1e-12, "R^4 Frenet");
        let mut s = [Vector::<4>::zeros(); 2];
        curve.eval(k, l, &mut s);
        let speed = s[1].norm();
        for i in 0..4 {
            let mut rhs = Vector::<4>::zeros();
            if i > 0 {
                rhs -= jet.e[i - 1] * jet.curvature[i - 1];
            }
            if i + 1 < 4 {
                rhs += jet.e[i + 1] * jet.curvature[i];
            }
            assert!(
                (jet.de[i] - rhs * speed).norm() < 1e-11,
                "(4.11) row {i}: {}",
                (jet.de[i] - rhs * speed).norm()
            );
        }
        assert_derivatives(&frame, &curve, k, l, "R^4 Frenet");
    }
    assert_stitches(&frame, &curve, 1e-12, "R^4 Frenet");
}

/// Plain Gram–Schmidt on σ', σ'', σ''' (the thesis's (4.8) with j up to P).
fn gram_schmidt_e3(s: &[Vector<3>]) -> Vector<3> {
    let e1 = s[1] / s[1].norm();
    let b2 = s[2] - e1 * s[2].dot(&e1);
    let e2 = b2 / b2.norm();
    let b3 = s[3] - e1 * s[3].dot(&e1) - e2 * s[3].dot(&e2);
    b3 / b3.norm()
}

#[test]
fn completed_e3_does_not_flip_where_torsion_changes_sign() {
    let curve = torsion_flip();
    let (frame, report) = Frame::build(&curve, FrameChoice::Auto).expect("builds");
    assert_eq!(frame.kind(), FrameKind::Frenet, "{}", report.reason);
    // Segments [−1, −0.2] and [−0.2, 1] (global parameter); the torsion changes sign
    // at t = 0 in segment 1.
    let k = 1;
    let mut s = [Vector::<3>::zeros(); 4];
    let at = |t: f64, s: &mut [Vector<3>; 4]| curve.eval(k, t, s);
    at(-0.1, &mut s);
    let gs_minus = gram_schmidt_e3(&s);
    at(0.1, &mut s);
    let gs_plus = gram_schmidt_e3(&s);
    let ours_minus = frame.eval_at(&curve, k, -0.1);
    let ours_plus = frame.eval_at(&curve, k, 0.1);
    // Torsion χ2 changes sign, Gram–Schmidt's e3 flips, ours does not.
    assert!(ours_minus.curvature[1] < 0.0 && ours_plus.curvature[1] > 0.0);
    assert!(
        gs_minus.dot(&gs_plus) < -0.9,
        "plain Gram–Schmidt e3 flips: {}",
        gs_minus.dot(&gs_plus)
    );
    assert!(
        ours_minus.e[2].dot(&ours_plus.e[2]) > 0.9,
        "completed e3 is continuous"
    );
    // Ours is Gram–Schmidt's up to the sign of the torsion.
    assert!((ours_minus.e[2] + gs_minus).norm() < 1e-12 && (ours_plus.e[2] - gs_plus).norm() < 1e-12);
    // At t = 0 itself Gram–Schmidt divides by zero; ours is fine and det = +1 everywhere.
    at(0.0, &mut s);
    assert!(gram_schmidt_e3(&s).iter().any(|x| !x.is_finite()));
    let mid = frame.eval_at(&curve, k, 0.0);
    assert_orthonormal(&mid, 1e-12, "torsion zero");
    assert_derivatives(&frame, &curve, k, 0.0, "torsion zero");
    for t in [-0.9, -0.5, -0.05, 0.03, 0.6] {
        let k = if t < -0.2 { 0 } else { 1 };
        assert_derivatives(&frame, &curve, k, t, "torsion flip");
    }
    // Dense sweep: every e_j moves little between neighbouring samples (no flip).
    assert!(sweep(&frame, &curve, 2000, "torsion flip") < 0.01);
    assert_stitches(&frame, &curve, 1e-12, "torsion flip");
}

#[test]
fn explicit_frenet_on_an_inflection_is_refused_with_location() {
    let curve = open_with_inflection();
    match Frame::build(&curve, FrameChoice::Frenet) {
        Err(PathError::FrameUndefined {
            frame,
            segment,
            lambda,
            reason,
        }) => {
            assert_eq!(frame, "Frenet");
            assert_eq!(segment, 0);
            assert!(lambda.abs() < 1e-6, "inflection located at λ = {lambda}");
            assert!(reason.contains("χ1"), "{reason}");
        }
        other => panic!("expected FrameUndefined, got {other:?}"),
    }
    // The closed figure-eight with inflections likewise.
    let curve = closed_with_inflection();
    let err = Frame::build(&curve, FrameChoice::Frenet).expect_err("inflection");
    let PathError::FrameUndefined { segment, lambda, .. } = err else {
        panic!("{err:?}")
    };
    let t = curve.global_parameter(segment, lambda);
    assert!(
        t.abs() < 1e-6 || (t - PI).abs() < 1e-6 || (t - 2.0 * PI).abs() < 1e-6,
        "t = {t}"
    );
}

// ---------------------------------------------------------------------------------
// Planar.

#[test]
fn figure_eight_is_planar_with_e3_up_and_nothing_nan() {
    let curve = figure_eight();
    let (frame, report) = Frame::build(&curve, FrameChoice::Auto).expect("builds");
    assert_eq!(frame.kind(), FrameKind::Planar, "{}", report.reason);
    assert_eq!(frame.derivatives_needed(), 3);
    assert!(report.planarity.value < 1e-14);
    assert!(
        report.reason.contains("e3 = (0.0000, 0.0000, 1.0000)"),
        "{}",
        report.reason
    );
    // Its curvature changes sign: Frenet would fail.
    assert!(report.min_curvature.expect("χ1").relative < 1e-6);
    let z = Vector::<3>::new(0.0, 0.0, 1.0);
    let mut signs = (false, false);
    for k in 0..curve.segment_count() {
        let (a, b) = curve.domain(k);
        for i in 0..=5000 {
            let l = a + (b - a) * i as f64 / 5000.0;
            let jet = frame.eval_at(&curve, k, l);
            assert_orthonormal(&jet, 1e-12, "figure eight");
            assert_eq!(jet.e[2], z, "e3 = +z exactly");
            assert!(
                (jet.e[1] - z.cross(&jet.e[0])).norm() < 1e-15,
                "e2 is the left normal"
            );
            assert_unit_tangent(&curve, k, l, &jet);
            signs.0 |= jet.curvature[0] > 0.0;
            signs.1 |= jet.curvature[0] < 0.0;
        }
    }
    assert!(signs.0 && signs.1, "signed curvature takes both signs");
    for (k, l) in sample_points(&curve, 8) {
        assert_derivatives(&frame, &curve, k, l, "figure eight");
        // (4.11) with χ2 = 0: e1' = ‖σ'‖κ e2, e2' = −‖σ'‖κ e1.
        let jet = frame.eval_at(&curve, k, l);
        let mut s = [Vector::<3>::zeros(); 2];
        curve.eval(k, l, &mut s);
        let sk = s[1].norm() * jet.curvature[0];
        assert!((jet.de[0] - jet.e[1] * sk).norm() < 1e-12 && (jet.de[1] + jet.e[0] * sk).norm() < 1e-12);
    }
    // The inflection (t = 0) itself, and through it.
    assert_derivatives(&frame, &curve, 0, 0.0, "figure eight inflection");
    assert_stitches(&frame, &curve, 1e-13, "figure eight");
}

#[test]
fn sine_wave_is_planar_through_inflections() {
    let curve = sine_wave();
    let (frame, report) = Frame::build(&curve, FrameChoice::Auto).expect("builds");
    assert_eq!(frame.kind(), FrameKind::Planar, "{}", report.reason);
    let jet = frame.eval_at(&curve, 0, PI);
    assert_eq!(jet.e[2], Vector::<3>::new(0.0, 0.0, 1.0));
    assert!(jet.curvature[0].abs() < 1e-15);
    for l in [PI - 0.3, PI, PI + 0.01, 1.0] {
        assert_derivatives(&frame, &curve, 0, l, "sine wave");
    }
    assert!(sweep(&frame, &curve, 1000, "sine") < 0.01);
    assert_stitches(&frame, &curve, 1e-13, "sine wave");
}

#[test]
fn explicit_planar_on_a_non_planar_curve_is_refused() {
    let curve = helix();
    let err = Frame::build(&curve, FrameChoice::Planar).expect_err("helix is not planar");
    let PathError::FrameUndefined {
        frame,
        segment,
        lambda,
        ..
    } = err
    else {
        panic!("{err:?}")
    };
    assert_eq!(frame, "planar");
    assert!(segment < 3 && lambda.is_finite());
}

#[test]
fn straight_lines_use_the_planar_frame() {
    let curve = line([1.0, 2.0, 0.5], [2.0, 0.0, 0.0]);
    let (frame, report) = Frame::build(&curve, FrameChoice::Auto).expect("builds");
    assert_eq!(frame.kind(), FrameKind::Planar, "{}", report.reason);
    let jet = frame.eval_at(&curve, 1, 0.3);
    assert_eq!(jet.e[0], Vector::<3>::new(1.0, 0.0, 0.0));
    assert!((jet.e[1] - Vector::<3>::new(0.0, 1.0, 0.0)).norm() < 1e-15);
    assert!((jet.e[2] - Vector::<3>::new(0.0, 0.0, 1.0)).norm() < 1e-15);
    assert!(jet.de.iter().chain(&jet.dde).all(|v| v.norm() == 0.0));
    // A line in a general direction: still orthonormal and positive.
    let curve = line([0.0, 0.0, 0.0], [1.0, -2.0, 0.7]);
    let (frame, _) = Frame::build(&curve, FrameChoice::Auto).expect("builds");
    assert_eq!(frame.kind(), FrameKind::Planar);
    sweep(&frame, &curve, 10, "general line");
    // Explicit Frenet on a line does not exist (κ ≡ 0).
    assert!(matches!(
        Frame::build(&curve, FrameChoice::Frenet),
        Err(PathError::FrameUndefined { .. })
    ));
}

#[test]
fn s1_circle_in_r4_keeps_the_orientation_axis() {
    let curve = circle_r4();
    let (frame, report) = Frame::build(&curve, FrameChoice::Auto).expect("builds");
    assert_eq!(frame.kind(), FrameKind::Planar, "{}", report.reason);
    let jet = frame.eval_at(&curve, 0, 1.0);
    assert_orthonormal(&jet, 1e-14, "S1 circle");
    // e3, e4 are ±y and +w, the 4th axis one of them.
    let y = Vector::<4>::new(0.0, 1.0, 0.0, 0.0);
    let w = Vector::<4>::new(0.0, 0.0, 0.0, 1.0);
    assert!(
        (jet.e[2].dot(&y).abs() - 1.0).abs() < 1e-15,
        "e3 = {:?}",
        jet.e[2]
    );
    assert!((jet.e[3] - w).norm() < 1e-15, "e4 = {:?}", jet.e[3]);
    assert!((jet.e[2] - y).norm() < 1e-15, "complement signs follow the axes");
    for (k, l) in sample_points(&curve, 4) {
        assert_derivatives(&frame, &curve, k, l, "S1 circle");
    }
    assert_stitches(&frame, &curve, 1e-13, "S1 circle");
}

#[test]
fn in_r2_planar_and_frenet_agree() {
    let curve = ellipse();
    let (planar, report) = Frame::build(&curve, FrameChoice::Auto).expect("builds");
    assert_eq!(planar.kind(), FrameKind::Planar, "{}", report.reason);
    assert!(report.min_curvature.is_none());
    let (frenet, _) = Frame::build(&curve, FrameChoice::Frenet).expect("always exists for P = 2");
    assert_eq!(frenet.kind(), FrameKind::Frenet);
    assert_eq!(frenet.derivatives_needed(), 3);
    for (k, l) in sample_points(&curve, 10) {
        let a = planar.eval_at(&curve, k, l);
        let b = frenet.eval_at(&curve, k, l);
        assert_orthonormal(&a, 1e-14, "ellipse");
        for j in 0..2 {
            assert!((a.e[j] - b.e[j]).norm() < 1e-14);
            assert!((a.de[j] - b.de[j]).norm() < 1e-13);
            assert!((a.dde[j] - b.dde[j]).norm() < 1e-12);
        }
        assert!((a.curvature[0] - b.curvature[0]).abs() < 1e-13);
        // Counter-clockwise ellipse: e2 points inwards, κ > 0.
        assert!(a.curvature[0] > 0.0);
        assert_derivatives(&planar, &curve, k, l, "ellipse");
    }
}

// ---------------------------------------------------------------------------------
// Rotation-minimizing.

#[test]
fn non_planar_closed_curve_with_inflections_gets_a_closing_rmf() {
    let curve = closed_with_inflection();
    let (frame, report) = Frame::build(&curve, FrameChoice::Auto).expect("builds");
    assert_eq!(frame.kind(), FrameKind::RotationMinimizing, "{}", report.reason);
    assert_eq!(frame.derivatives_needed(), 3);
    assert!(report.reason.contains("does not exist"), "{}", report.reason);
    let rmf = report.rotation_minimizing.expect("RMF numbers");
    assert!(rmf.holonomy_angle > 1e-3, "this curve has holonomy: {rmf:?}");
    assert!(
        rmf.closure_error < 1e-13 && rmf.interpolation_error < 1e-12,
        "{rmf:?}"
    );
    // Continuous everywhere (dense sweep), across stitches and across the closure.
    assert!(sweep(&frame, &curve, 3000, "closed RMF") < 0.01);
    assert_stitches(&frame, &curve, 1e-12, "closed RMF");
    for (k, l) in sample_points(&curve, 10) {
        assert_derivatives(&frame, &curve, k, l, "closed RMF");
    }
    // At and through the inflection (t = 0: segment 0, λ = 0, and the closure).
    for (k, l) in [(0, 0.0), (0, 1e-3), (1, curve.domain(1).1 - 1e-3)] {
        assert_derivatives(&frame, &curve, k, l, "RMF at inflection");
        assert_orthonormal(&frame.eval_at(&curve, k, l), 1e-12, "RMF at inflection");
    }
    // Minimal twist: the normals' derivatives have no normal component other than the
    // uniform closing twist, whose rate per arclength is the same everywhere.
    let twist = |k: usize, l: f64| {
        let jet = frame.eval_at(&curve, k, l);
        let mut s = [Vector::<3>::zeros(); 2];
        curve.eval(k, l, &mut s);
        jet.de[1].dot(&jet.e[2]) / s[1].norm()
    };
    let w0 = twist(0, 0.3);
    for (k, l) in sample_points(&curve, 7) {
        assert!(
            (twist(k, l) - w0).abs() < 1e-10,
            "twist rate varies: {} vs {w0}",
            twist(k, l)
        );
    }
}

#[test]
fn open_curve_with_inflection_gets_an_rmf_without_twist() {
    let curve = open_with_inflection();
    let (frame, report) = Frame::build(&curve, FrameChoice::Auto).expect("builds");
    assert_eq!(frame.kind(), FrameKind::RotationMinimizing, "{}", report.reason);
    assert!(report.reason.contains("segment 0"), "{}", report.reason);
    for (k, l) in sample_points(&curve, 10).into_iter().chain([(0, 0.0)]) {
        let jet = frame.eval_at(&curve, k, l);
        assert_orthonormal(&jet, 1e-12, "open RMF");
        // Parallel transport: ⟨r_i', r_j⟩ = 0 among the normals.
        for i in 1..3 {
            for j in 1..3 {
                assert!(jet.de[i].dot(&jet.e[j]).abs() < 1e-13);
            }
        }
        assert_derivatives(&frame, &curve, k, l, "open RMF");
    }
    assert_stitches(&frame, &curve, 1e-12, "open RMF");
    assert!(sweep(&frame, &curve, 2000, "open RMF") < 0.01);
    // Past the ends: the margin (interpolated) and beyond it (integrated on the fly),
    // continuous where the two meet.
    let (a, b) = curve.domain(1);
    let mut prev = frame.eval_at(&curve, 1, b);
    for i in 1..=400 {
        let l = b + (b - a) * 0.5 * i as f64 / 400.0;
        let jet = frame.eval_at(&curve, 1, l);
        assert_orthonormal(&jet, 1e-12, "RMF past the end");
        assert!((jet.e[1] - prev.e[1]).norm() < 0.02);
        prev = jet;
    }
    assert_derivatives(&frame, &curve, 1, b + 0.6 * (b - a), "RMF far past the end");
}

#[test]
fn rmf_on_a_helix_matches_the_analytic_bishop_frame() {
    // For (cos t, sin t, c t) the rotation-minimizing normal is cos θ N − sin θ B with
    // θ' = ‖σ'‖τ = c/√(1 + c²): an exact witness of the integration's accuracy.
    let curve = helix();
    let (rmf, report) = Frame::build(&curve, FrameChoice::RotationMinimizing).expect("builds");
    assert_eq!(rmf.kind(), FrameKind::RotationMinimizing);
    let (frenet, _) = Frame::build(&curve, FrameChoice::Frenet).expect("builds");
    let rate = 0.5 / 1.25f64.sqrt();
    let start = rmf.eval_at(&curve, 0, 0.0);
    let f0 = frenet.eval_at(&curve, 0, 0.0);
    let theta0 = (-start.e[1].dot(&f0.e[2])).atan2(start.e[1].dot(&f0.e[1]));
    let mut worst: f64 = 0.0;
    for k in 0..3 {
        let (a, b) = curve.domain(k);
        for i in 0..=500 {
            let l = a + (b - a) * i as f64 / 500.0;
            let t = curve.global_parameter(k, l);
            let (r, f) = (rmf.eval_at(&curve, k, l), frenet.eval_at(&curve, k, l));
            let theta = theta0 + rate * t;
            let m1 = f.e[1] * theta.cos() - f.e[2] * theta.sin();
            worst = worst.max((r.e[1] - m1).norm());
        }
    }
    assert!(worst < 1e-12, "RMF error {worst:e} ({report:?})");
}

#[test]
fn rmf_holonomy_of_the_trefoil_is_its_total_torsion() {
    // On a closed curve with a Frenet frame the RMF turns against it by ∫τ ds, so the
    // holonomy angle is the total torsion modulo 2π.
    let curve = trefoil();
    let (frenet, report) = Frame::build(&curve, FrameChoice::Auto).expect("builds");
    assert_eq!(frenet.kind(), FrameKind::Frenet, "{}", report.reason);
    let mut total = 0.0;
    for k in 0..curve.segment_count() {
        let (a, b) = curve.domain(k);
        let n = 2000;
        let h = (b - a) / n as f64;
        for i in 0..=n {
            let l = a + h * i as f64;
            let mut s = [Vector::<3>::zeros(); 2];
            curve.eval(k, l, &mut s);
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            total += w * h / 3.0 * frenet.eval_at(&curve, k, l).curvature[1] * s[1].norm();
        }
    }
    let wrapped = (total + PI).rem_euclid(2.0 * PI) - PI;
    let (rmf, report) = Frame::build(&curve, FrameChoice::RotationMinimizing).expect("builds");
    let numbers = report.rotation_minimizing.expect("RMF");
    assert!(
        (numbers.holonomy_angle - wrapped.abs()).abs() < 1e-9,
        "{numbers:?} vs total torsion {total}"
    );
    assert_stitches(&rmf, &curve, 1e-12, "trefoil RMF");
    for (k, l) in sample_points(&curve, 5) {
        assert_derivatives(&rmf, &curve, k, l, "trefoil RMF");
    }
}

#[test]
fn rmf_in_r4_and_r5_closes() {
    fn check<const P: usize>(curve: TestCurve<P>) {
        let (frame, report) = Frame::build(&curve, FrameChoice::RotationMinimizing).expect("builds");
        let numbers = report.rotation_minimizing.expect("RMF");
        assert!(
            numbers.closure_error < 1e-12 && numbers.holonomy_angle > 1e-3,
            "P = {P}: {numbers:?}"
        );
        assert_stitches(&frame, &curve, 1e-12, "RMF closure");
        assert!(sweep(&frame, &curve, 500, "RMF R^P") < 0.05);
        for (k, l) in sample_points(&curve, 5) {
            assert_derivatives(&frame, &curve, k, l, "RMF R^P");
        }
    }
    check(curve_r4());
    check(curve_r5());
    // R^5 with Frenet too (χ1, χ2, χ3 must not vanish).
    let curve = curve_r5();
    if let Ok((frame, _)) = Frame::build(&curve, FrameChoice::Frenet) {
        for (k, l) in sample_points(&curve, 4) {
            assert_orthonormal(&frame.eval_at(&curve, k, l), 1e-12, "R^5 Frenet");
            assert_derivatives(&frame, &curve, k, l, "R^5 Frenet");
        }
    }
}

// ---------------------------------------------------------------------------------
// Errors, allocation, timing.

#[test]
fn a_cusp_is_not_regular() {
    // (t², t³, 0): σ'(0) = 0.
    let curve: TestCurve<3> = TestCurve::global(
        vec![
            vec![T::Poly(vec![0.0, 0.0, 1.0])],
            vec![T::Poly(vec![0.0, 0.0, 0.0, 1.0])],
            vec![T::constant(0.0)],
        ],
        (-1.0, 1.3),
        &[],
        false,
    );
    for choice in [
        FrameChoice::Auto,
        FrameChoice::RotationMinimizing,
        FrameChoice::Planar,
    ] {
        match Frame::build(&curve, choice) {
            Err(PathError::NotRegular {
                segment: 0, lambda, ..
            }) => assert!(lambda.abs() < 1e-6),
            other => panic!("expected NotRegular, got {other:?}"),
        }
    }
}

#[test]
fn eval_does_not_allocate() {
    let helix = helix();
    let eight = figure_eight();
    let inflected = closed_with_inflection();
    let (frenet, _) = Frame::build(&helix, FrameChoice::Frenet).expect("builds");
    let (planar, _) = Frame::build(&eight, FrameChoice::Auto).expect("builds");
    let (rmf, _) = Frame::build(&inflected, FrameChoice::Auto).expect("builds");
    assert_eq!(rmf.kind(), FrameKind::RotationMinimizing);
    let mut sigma = [Vector::<3>::zeros(); MAX_DERIVATIVE + 1];
    let mut sum = 0.0;
    let before = allocations();
    for i in 0..1000 {
        let l = i as f64 * 1e-3;
        for (frame, curve) in [(&frenet, &helix), (&planar, &eight), (&rmf, &inflected)] {
            let n = frame.derivatives_needed();
            curve.eval(0, l, &mut sigma[..=n]);
            sum += frame.eval(curve, 0, l, &sigma[..=n]).e[1][0];
            sum += frame.eval_at(curve, 0, l).de[2][1];
        }
        // Past the margin (the on-the-fly integration) as well.
        sum += rmf.eval_at(&inflected, 1, inflected.domain(1).1 + 2.0 + l).e[2][0];
    }
    assert_eq!(allocations() - before, 0, "eval allocated");
    assert!(sum.is_finite());
}

#[test]
fn timing_of_eval() {
    use std::time::Instant;
    fn time<const P: usize, C: Curve<P>>(frame: &Frame<P>, curve: &C) -> f64 {
        let n = frame.derivatives_needed();
        let mut sigma = [Vector::<P>::zeros(); MAX_DERIVATIVE + 1];
        curve.eval(0, 0.3, &mut sigma[..=n]);
        let iters = 200_000;
        let mut acc = 0.0;
        let start = Instant::now();
        for i in 0..iters {
            let l = 0.3 + 1e-6 * (i % 100) as f64;
            // Perturb σ' through black_box so the work cannot be hoisted out of the loop.
            let mut s = std::hint::black_box(sigma);
            s[1][0] += 1e-9 * (i % 7) as f64;
            let jet = frame.eval(curve, 0, std::hint::black_box(l), &s[..=n]);
            acc += std::hint::black_box(jet).dde[P - 1][0];
        }
        let ns = start.elapsed().as_nanos() as f64 / iters as f64;
        assert!(acc.is_finite());
        ns
    }
    let helix = helix();
    let (frenet, _) = Frame::build(&helix, FrameChoice::Frenet).expect("builds");
    let eight = figure_eight();
    let (planar, _) = Frame::build(&eight, FrameChoice::Auto).expect("builds");
    let inflected = closed_with_inflection();
    let (rmf, _) = Frame::build(&inflected, FrameChoice::Auto).expect("builds");
    let r4 = curve_r4();
    let (frenet4, _) = Frame::build(&r4, FrameChoice::Frenet).expect("builds");
    let t = [
        time(&frenet, &helix),
        time(&planar, &eight),
        time(&rmf, &inflected),
        time(&frenet4, &r4),
    ];
    println!(
        "eval ns: Frenet P=3 {:.0}, planar P=3 {:.0}, RMF P=3 {:.0}, Frenet P=4 {:.0}",
        t[0], t[1], t[2], t[3]
    );
    // Loose bound (shared CI machine); the real figure is printed above.
    assert!(t[0] < 5_000.0, "Frenet P = 3 eval takes {} ns", t[0]);
}
