//! The rotation-minimizing (parallel-transport, Bishop) frame: e_1 is the unit tangent
//! and the normals r_2 … r_P solve r' = −⟨r, e_1'⟩ e_1, so they never turn about e_1.
//! It exists on every regular curve, through inflections (E3).
//!
//! How it is computed, and why, is in the parent module's docs
//! ("The rotation-minimizing frame").

use nalgebra::{DMatrix, DVector};

use super::analysis::{Analysis, axis_complement};
use super::jet::{SJet, VJet, determinant, hermite5};
use super::{FrameJet, FrameKind, RmfReport};
use crate::path::curve::{Curve, Vector};
use crate::path::error::PathError;

/// Highest derivative of σ the rotation-minimizing frame needs: e_1'' needs σ'''.
pub(crate) const RMF_DERIVATIVES: usize = 3;

/// Target accuracy of the interpolated normals (absolute, they are unit vectors).
pub const RMF_TOLERANCE: f64 = 1e-13;
/// Richardson difference at which a node interval's RK4 integration is accepted.
const STEP_TOLERANCE: f64 = 1e-13;
/// Most RK4 substeps per node interval.
const MAX_SUBSTEPS: usize = 1 << 12;
/// Turning angle between nodes to start the node refinement from.
const INITIAL_NODE_TURNING: f64 = 0.05;
/// Holonomy angles up to this are rounding and not distributed (radians).
const NEGLIGIBLE_HOLONOMY: f64 = 1e-14;
/// Most node intervals per segment (memory bound; the report says if it was hit).
const MAX_NODES: usize = 1 << 16;
/// Substeps per node spacing when integrating past the stored margin at eval time.
const EXTRAPOLATION_SUBSTEPS: usize = 4;
/// Most RK4 steps an eval past the margin takes.
const MAX_EXTRAPOLATION_STEPS: usize = 256;

/// Normals and their λ-derivatives at one node (entry 0, the tangent, is unused).
#[derive(Debug, Clone)]
struct Node<const P: usize> {
    r: [Vector<P>; P],
    dr: [Vector<P>; P],
    ddr: [Vector<P>; P],
}

/// Where a segment's nodes are: λ_i = lo + i·h for i = 0..=intervals, stored from
/// `offset` in the node array.
#[derive(Debug, Clone)]
struct SegmentNodes {
    lo: f64,
    h: f64,
    intervals: usize,
    offset: usize,
}

/// The closing rotation of a closed curve, distributed in arclength: S in the
/// coefficients of the normals (indices 1..P), and 1/L.
#[derive(Debug, Clone)]
struct Twist<const P: usize> {
    s: [[f64; P]; P],
    inv_length: f64,
}

/// The rotation-minimizing frame's data, built once.
#[derive(Debug, Clone)]
pub(crate) struct Rmf<const P: usize> {
    segments: Vec<SegmentNodes>,
    nodes: Vec<Node<P>>,
    twist: Option<Twist<P>>,
}

/// The transported state: normals (entries 1..P) and arclength.
#[derive(Debug, Clone, Copy)]
struct State<const P: usize> {
    r: [Vector<P>; P],
    s: f64,
}

impl<const P: usize> State<P> {
    fn axpy(&self, h: f64, k: &Self) -> Self {
        let mut out = *self;
        for j in 1..P {
            out.r[j] += k.r[j] * h;
        }
        out.s += k.s * h;
        out
    }
    fn distance(&self, o: &Self) -> f64 {
        (1..P).map(|j| (self.r[j] - o.r[j]).norm()).fold(0.0, f64::max)
    }
}

/// e_1, e_1' and ‖σ'‖ at one λ (what the transport equation needs).
#[derive(Debug, Clone, Copy)]
struct Tangent<const P: usize> {
    e1: Vector<P>,
    de1: Vector<P>,
    speed: f64,
}

fn tangent<const P: usize, C: Curve<P> + ?Sized>(curve: &C, k: usize, lambda: f64) -> Tangent<P> {
    let mut out = [Vector::<P>::zeros(); 3];
    curve.eval(k, lambda, &mut out);
    let speed = out[1].norm();
    let e1 = out[1] / speed;
    let de1 = (out[2] - e1 * e1.dot(&out[2])) / speed;
    Tangent { e1, de1, speed }
}

/// The unit tangent's jet and the speed's jet at one λ, from σ', σ'', σ'''.
fn tangent_jet<const P: usize, C: Curve<P> + ?Sized>(curve: &C, k: usize, lambda: f64) -> (VJet<P>, SJet) {
    let mut out = [Vector::<P>::zeros(); 4];
    curve.eval(k, lambda, &mut out);
    VJet::of_derivative(&out, 1).normalize()
}

/// r_j' = −⟨r_j, e_1'⟩ e_1 − t' Σ_i r_i S_ij, s' = ‖σ'‖.
#[inline]
fn rhs<const P: usize>(t: &Tangent<P>, y: &State<P>, twist: Option<&Twist<P>>) -> State<P> {
    let mut out = State {
        r: [Vector::zeros(); P],
        s: t.speed,
    };
    for j in 1..P {
        out.r[j] = t.e1 * -y.r[j].dot(&t.de1);
    }
    if let Some(tw) = twist {
        let tp = t.speed * tw.inv_length;
        for j in 1..P {
            for i in 1..P {
                out.r[j] -= y.r[i] * (tp * tw.s[i][j]);
            }
        }
    }
    out
}

/// `steps` RK4 steps from (λ0, y) to λ1.
fn rk4<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    (l0, l1): (f64, f64),
    y: &State<P>,
    steps: usize,
    twist: Option<&Twist<P>>,
) -> State<P> {
    let h = (l1 - l0) / steps as f64;
    let mut y = *y;
    let mut t0 = tangent(curve, k, l0);
    for i in 0..steps {
        let a = l0 + h * i as f64;
        let b = if i + 1 == steps { l1 } else { a + h };
        let tm = tangent(curve, k, 0.5 * (a + b));
        let t1 = tangent(curve, k, b);
        let k1 = rhs(&t0, &y, twist);
        let k2 = rhs(&tm, &y.axpy(0.5 * h, &k1), twist);
        let k3 = rhs(&tm, &y.axpy(0.5 * h, &k2), twist);
        let k4 = rhs(&t1, &y.axpy(h, &k3), twist);
        let mut next = y;
        for j in 1..P {
            next.r[j] += (k1.r[j] + (k2.r[j] + k3.r[j]) * 2.0 + k4.r[j]) * (h / 6.0);
        }
        next.s += (k1.s + 2.0 * (k2.s + k3.s) + k4.s) * (h / 6.0);
        y = next;
        t0 = t1;
    }
    y
}

/// Transports y from λ0 to λ1 to [`STEP_TOLERANCE`]: RK4 with doubled substeps until
/// two resolutions agree, then Richardson extrapolation (16 y_2m − y_m)/15.
fn transport<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    span: (f64, f64),
    y: &State<P>,
    hint: &mut usize,
) -> State<P> {
    let mut m = (*hint).max(1);
    let mut coarse = rk4(curve, k, span, y, m, None);
    loop {
        let fine = rk4(curve, k, span, y, 2 * m, None);
        let diff = fine.distance(&coarse);
        if diff <= STEP_TOLERANCE || 2 * m >= MAX_SUBSTEPS {
            *hint = if diff < STEP_TOLERANCE / 64.0 {
                m.div_ceil(2).max(1)
            } else {
                m
            };
            let mut out = fine;
            for j in 1..P {
                out.r[j] = (fine.r[j] * 16.0 - coarse.r[j]) / 15.0;
            }
            out.s = (16.0 * fine.s - coarse.s) / 15.0;
            return out;
        }
        coarse = fine;
        m *= 2;
    }
}

/// Gram–Schmidt of the normals against the tangent and each other (they are already
/// orthonormal to rounding or to the interpolation error, so one pass suffices).
#[inline]
fn orthonormalize<const P: usize>(e1: &Vector<P>, r: &mut [Vector<P>; P]) {
    for j in 1..P {
        let mut x = r[j];
        x -= e1 * x.dot(e1);
        for ri in &r[1..j] {
            x -= ri * x.dot(ri);
        }
        r[j] = x / x.norm();
    }
}

/// The rotation taking unit t0 to unit t1 in their plane, applied to x (identity when
/// t0 = t1): R x = x − ⟨x, t0+t1⟩/(1+⟨t0,t1⟩) (t0+t1) + 2⟨x, t0⟩ t1.
fn minimal_rotation<const P: usize>(t0: &Vector<P>, t1: &Vector<P>, x: &Vector<P>) -> Vector<P> {
    let c = t0.dot(t1);
    if c <= -1.0 + 1e-12 {
        // Antiparallel tangents (a cusp): no minimal rotation; keep x, re-projected later.
        return *x;
    }
    let sum = t0 + t1;
    x - sum * (x.dot(&sum) / (1.0 + c)) + t1 * (2.0 * x.dot(t0))
}

/// R̃', R̃'' from R̃ and the tangent's jet (see the module docs).
#[inline]
fn derivatives<const P: usize>(
    t: &VJet<P>,
    speed: &SJet,
    r: &[Vector<P>; P],
    twist: Option<&Twist<P>>,
) -> ([Vector<P>; P], [Vector<P>; P]) {
    let mut dr = [Vector::<P>::zeros(); P];
    let mut ddr = [Vector::<P>::zeros(); P];
    for j in 1..P {
        let a = r[j].dot(&t.d);
        dr[j] = t.v * -a;
        ddr[j] = t.d * -a - t.v * r[j].dot(&t.dd);
    }
    if let Some(tw) = twist {
        let tp = speed.v * tw.inv_length;
        let tpp = speed.d * tw.inv_length;
        let mut w = [Vector::<P>::zeros(); P];
        for (j, wj) in w.iter_mut().enumerate().skip(1) {
            for (ri, si) in r.iter().zip(&tw.s).skip(1) {
                *wj += ri * si[j];
            }
        }
        for j in 1..P {
            let mut ws = Vector::<P>::zeros();
            for (wi, si) in w.iter().zip(&tw.s).skip(1) {
                ws += wi * si[j];
            }
            dr[j] -= w[j] * tp;
            ddr[j] += t.v * (2.0 * tp * t.d.dot(&w[j])) - w[j] * tpp + ws * (tp * tp);
        }
    }
    (dr, ddr)
}

/// A raw (not yet twisted) node: λ, normals, arclength, tangent jet.
struct RawNode<const P: usize> {
    state: State<P>,
    tangent: VJet<P>,
    speed: SJet,
}

/// One segment integrated at a given node spacing.
struct RawSegment<const P: usize> {
    lo: f64,
    h: f64,
    nodes: Vec<RawNode<P>>,
    /// Index of the node at the segment's end λ_max.
    end: usize,
}

impl<const P: usize> RawNode<P> {
    fn plain_derivatives(&self) -> ([Vector<P>; P], [Vector<P>; P]) {
        derivatives(&self.tangent, &self.speed, &self.state.r, None)
    }
}

/// Integrates segment k from `start` (normals at λ_min) with `intervals` node
/// intervals, plus margins past both ends (cut short where the segment's continuation
/// stops being regular).
fn integrate_segment<const P: usize, C: Curve<P> + ?Sized>(
    curve: &C,
    k: usize,
    start: &State<P>,
    intervals: usize,
    mean_speed: f64,
) -> RawSegment<P> {
    let (a, b) = curve.domain(k);
    let h = (b - a) / intervals as f64;
    let margin = (intervals / 16).max(2);
    let regular = |l: f64| {
        let t = tangent(curve, k, l);
        t.speed.is_finite() && t.speed > 1e-6 * mean_speed && t.de1.iter().all(|x| x.is_finite())
    };
    let node = |l: f64, state: State<P>| {
        let (tangent, speed) = tangent_jet(curve, k, l);
        let mut state = state;
        orthonormalize(&tangent.v, &mut state.r);
        RawNode {
            state,
            tangent,
            speed,
        }
    };
    let mut hint = 1;
    let mut forward = vec![node(a, *start)];
    let mut y = forward[0].state;
    for i in 1..=intervals + margin {
        let l0 = a + h * (i - 1) as f64;
        let l1 = if i == intervals { b } else { a + h * i as f64 };
        if i > intervals && !regular(l1) {
            break;
        }
        y = transport(curve, k, (l0, l1), &y, &mut hint);
        let n = node(l1, y);
        y = n.state;
        forward.push(n);
    }
    let mut backward = Vec::new();
    let mut y = forward[0].state;
    hint = 1;
    for i in 1..=margin {
        let l0 = a - h * (i - 1) as f64;
        let l1 = a - h * i as f64;
        if !regular(l1) {
            break;
        }
        y = transport(curve, k, (l0, l1), &y, &mut hint);
        let n = node(l1, y);
        y = n.state;
        backward.push(n);
    }
    let left = backward.len();
    backward.reverse();
    backward.extend(forward);
    RawSegment {
        lo: a - h * left as f64,
        h,
        nodes: backward,
        end: left + intervals,
    }
}

/// Largest error of interpolating each interior node from its two neighbours (node
/// spacing 2h): the interpolation error at spacing 2h.
fn interpolation_error<const P: usize>(seg: &RawSegment<P>) -> f64 {
    let mut worst: f64 = 0.0;
    let h2 = 2.0 * seg.h;
    let derivs: Vec<_> = seg.nodes.iter().map(RawNode::plain_derivatives).collect();
    let basis = hermite5(0.5);
    for i in 1..seg.nodes.len().saturating_sub(1) {
        let (n0, n1) = (&seg.nodes[i - 1], &seg.nodes[i + 1]);
        let (d0, d1) = (&derivs[i - 1], &derivs[i + 1]);
        for j in 1..P {
            let p = n0.state.r[j] * basis[0]
                + d0.0[j] * (basis[1] * h2)
                + d0.1[j] * (basis[2] * h2 * h2)
                + n1.state.r[j] * basis[3]
                + d1.0[j] * (basis[4] * h2)
                + d1.1[j] * (basis[5] * h2 * h2);
            worst = worst.max((p - seg.nodes[i].state.r[j]).norm());
        }
    }
    worst
}

/// An invariant plane (v, w) of a rotation and its angle θ: Q v = cos θ v + sin θ w.
type RotationPlane = (DVector<f64>, DVector<f64>, f64);

/// The invariant planes and angles of Q ∈ SO(n), so that Q = exp(Σ θ (w vᵀ − v wᵀ)).
fn rotation_planes(q: &DMatrix<f64>) -> Vec<RotationPlane> {
    let n = q.nrows();
    let unit = |i: usize| DVector::from_fn(n, |r, _| if r == i { 1.0 } else { 0.0 });
    match n {
        0 | 1 => Vec::new(),
        2 => vec![(unit(0), unit(1), q[(1, 0)].atan2(q[(0, 0)]))],
        3 => {
            // Rodrigues: the skew part is sin θ [a]×, the trace is 1 + 2 cos θ.
            let w = DVector::from_vec(vec![
                0.5 * (q[(2, 1)] - q[(1, 2)]),
                0.5 * (q[(0, 2)] - q[(2, 0)]),
                0.5 * (q[(1, 0)] - q[(0, 1)]),
            ]);
            let c = 0.5 * (q.trace() - 1.0);
            let s = w.norm();
            let theta = s.atan2(c);
            if s == 0.0 && c > 0.0 {
                return Vec::new();
            }
            let mut axis = if c > 0.0 {
                w.clone() / s
            } else {
                // Near θ = π the skew part vanishes; the symmetric part is
                // (1 − cos θ) a aᵀ + cos θ I, whose largest column gives a.
                let b = (q + q.transpose()) * 0.5 - DMatrix::identity(3, 3) * c;
                let j = (0..3)
                    .max_by(|&x, &y| b[(x, x)].total_cmp(&b[(y, y)]))
                    .unwrap_or(0);
                let col: DVector<f64> = b.column(j).into_owned();
                let a = col.clone() / col.norm();
                if a.dot(&w) < 0.0 { -a } else { a }
            };
            axis /= axis.norm();
            let j = (0..3)
                .min_by(|&x, &y| axis[x].abs().total_cmp(&axis[y].abs()))
                .unwrap_or(0);
            let mut v = unit(j);
            v -= &axis * axis.dot(&v);
            v /= v.norm();
            let wv = axis.cross(&v);
            vec![(v, wv, theta)]
        }
        _ => {
            // The symmetric part (Q + Qᵀ)/2 has eigenvalue cos θ on each invariant plane;
            // take an eigenvector v, its partner w from Q v, the angle from atan2, and
            // deflate. Exact angles do not depend on the (ill-determined) eigenvalues.
            let m = (q + q.transpose()) * 0.5;
            let eig = m.symmetric_eigen();
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&x, &y| eig.eigenvalues[x].total_cmp(&eig.eigenvalues[y]));
            let mut used: Vec<DVector<f64>> = Vec::new();
            let mut planes = Vec::new();
            let deflate = |x: &mut DVector<f64>, used: &[DVector<f64>]| {
                for _ in 0..2 {
                    for u in used {
                        let c = x.dot(u);
                        x.axpy(-c, u, 1.0);
                    }
                }
            };
            for (pos, &idx) in order.iter().enumerate() {
                let mut v: DVector<f64> = eig.eigenvectors.column(idx).into_owned();
                deflate(&mut v, &used);
                if v.norm() < 0.5 {
                    continue;
                }
                v /= v.norm();
                let qv = q * &v;
                let mut w = qv.clone();
                w.axpy(-qv.dot(&v), &v, 1.0);
                deflate(&mut w, &used);
                if w.norm() > 1e-14 {
                    w /= w.norm();
                    planes.push((v.clone(), w.clone(), qv.dot(&w).atan2(qv.dot(&v))));
                    used.push(v);
                    used.push(w);
                } else if qv.dot(&v) < 0.0 {
                    // Q v = −v: a rotation by π; its partner is another −1 eigenvector.
                    let partner = order[pos + 1..].iter().find_map(|&o| {
                        let mut x: DVector<f64> = eig.eigenvectors.column(o).into_owned();
                        x.axpy(-x.dot(&v), &v, 1.0);
                        deflate(&mut x, &used);
                        (x.norm() > 0.5 && eig.eigenvalues[o] < 0.0).then(|| x.normalize())
                    });
                    match partner {
                        Some(w) => {
                            planes.push((v.clone(), w.clone(), std::f64::consts::PI));
                            used.push(v);
                            used.push(w);
                        }
                        None => used.push(v),
                    }
                } else {
                    used.push(v);
                }
            }
            planes
        }
    }
}

/// exp(−t S) for S = Σ θ (w vᵀ − v wᵀ): I − Σ [sin(tθ)(w vᵀ − v wᵀ) + (1 − cos tθ)(v vᵀ + w wᵀ)].
fn untwist(planes: &[RotationPlane], n: usize, t: f64) -> DMatrix<f64> {
    let mut c = DMatrix::<f64>::identity(n, n);
    for (v, w, theta) in planes {
        let (s, co) = (t * theta).sin_cos();
        let g = w * v.transpose() - v * w.transpose();
        let pp = v * v.transpose() + w * w.transpose();
        c -= g * s + pp * (1.0 - co);
    }
    c
}

impl<const P: usize> Rmf<P> {
    /// Integrates the frame along the whole curve (see the module docs).
    pub fn build<C: Curve<P> + ?Sized>(
        curve: &C,
        analysis: &Analysis<P>,
    ) -> Result<(Self, RmfReport), PathError> {
        let n = curve.segment_count();
        let (a0, _) = curve.domain(0);
        let (t0, _) = tangent_jet(curve, 0, a0);
        // Starting normals: the orthonormal complement of e_1 closest to coordinate
        // axes, the last one signed for det = +1.
        let mut start = State {
            r: [Vector::<P>::zeros(); P],
            s: 0.0,
        };
        let complement = axis_complement(&[t0.v], P - 1);
        start.r[1..].copy_from_slice(&complement);
        let mut full = start.r;
        full[0] = t0.v;
        if determinant(&full) < 0.0 {
            start.r[P - 1] = -start.r[P - 1];
        }

        let mut raw: Vec<RawSegment<P>> = Vec::with_capacity(n);
        let mut interpolation_estimate: f64 = 0.0;
        let mut state = start;
        for (k, samples) in analysis.segments.iter().enumerate() {
            let mut sum = 0.0f64;
            for x in samples {
                sum += x.speed;
            }
            let mean_speed = sum / samples.len().max(1) as f64;
            let theta = analysis.turning[k];
            let mut intervals = ((theta / INITIAL_NODE_TURNING).ceil() as usize).max(4);
            let seg = loop {
                // Integrate at half the spacing, measure the error of interpolating at
                // the full spacing; the error at half the spacing is 2⁶ smaller.
                let seg = integrate_segment(curve, k, &state, 2 * intervals, mean_speed);
                let err = interpolation_error(&seg) / 64.0;
                if err <= RMF_TOLERANCE || 2 * intervals >= MAX_NODES {
                    interpolation_estimate = interpolation_estimate.max(err);
                    break seg;
                }
                intervals *= 2;
            };
            let end = &seg.nodes[seg.end];
            state = end.state;
            if let Some(next) = curve.next_segment(k) {
                let (a, _) = curve.domain(next);
                let (t1, _) = tangent_jet(curve, next, a);
                for j in 1..P {
                    state.r[j] = minimal_rotation(&end.tangent.v, &t1.v, &state.r[j]);
                }
                orthonormalize(&t1.v, &mut state.r);
            }
            raw.push(seg);
        }

        // Closed curve: the holonomy and its distribution in arclength.
        let mut holonomy = 0.0;
        let mut closure_error = 0.0;
        let mut planes = Vec::new();
        let mut twist = None;
        if curve.is_closed() {
            let length = state.s;
            let m = P - 1;
            // `state` is the transported end, already rotated into segment 0's start.
            let q = DMatrix::<f64>::from_fn(m, m, |i, j| start.r[i + 1].dot(&state.r[j + 1]));
            planes = rotation_planes(&q);
            let mut s = [[0.0; P]; P];
            for (v, w, theta) in &planes {
                for i in 0..m {
                    for j in 0..m {
                        s[i + 1][j + 1] += theta * (w[i] * v[j] - v[i] * w[j]);
                    }
                }
            }
            holonomy = planes.iter().map(|p| p.2.abs()).fold(0.0, f64::max);
            // A holonomy at rounding level (e.g. a mirror-symmetric path, whose total
            // torsion vanishes) is left alone: the closure error is then that rounding,
            // and eval does not pay for a no-op twist.
            if holonomy <= NEGLIGIBLE_HOLONOMY || length <= 0.0 {
                planes.clear();
            } else {
                twist = Some(Twist {
                    s,
                    inv_length: 1.0 / length,
                });
            }
            let c1 = untwist(&planes, m, 1.0);
            for j in 0..m {
                let mut x = Vector::<P>::zeros();
                for i in 0..m {
                    x += state.r[i + 1] * c1[(i, j)];
                }
                closure_error = f64::max(closure_error, (x - start.r[j + 1]).norm());
            }
        }

        let mut segments = Vec::with_capacity(n);
        let mut nodes = Vec::new();
        for seg in &raw {
            segments.push(SegmentNodes {
                lo: seg.lo,
                h: seg.h,
                intervals: seg.nodes.len() - 1,
                offset: nodes.len(),
            });
            for node in &seg.nodes {
                let mut r = node.state.r;
                if let Some(tw) = &twist {
                    let c = untwist(&planes, P - 1, node.state.s * tw.inv_length);
                    for j in 1..P {
                        r[j] = Vector::zeros();
                        for i in 1..P {
                            r[j] += node.state.r[i] * c[(i - 1, j - 1)];
                        }
                    }
                    orthonormalize(&node.tangent.v, &mut r);
                }
                let (dr, ddr) = derivatives(&node.tangent, &node.speed, &r, twist.as_ref());
                nodes.push(Node { r, dr, ddr });
            }
        }
        let report = RmfReport {
            nodes: nodes.len(),
            interpolation_error: interpolation_estimate,
            holonomy_angle: holonomy,
            closure_error,
        };
        // Only a curve the analysis passed as regular but whose derivatives blow up
        // between samples can give non-finite nodes; name where the frame stops.
        let finite = |nd: &Node<P>| {
            nd.r.iter()
                .chain(&nd.dr)
                .chain(&nd.ddr)
                .all(|v| v.iter().all(|x| x.is_finite()))
        };
        for (k, seg) in segments.iter().enumerate() {
            if let Some(i) = (0..=seg.intervals).find(|&i| !finite(&nodes[seg.offset + i])) {
                return Err(PathError::FrameUndefined {
                    frame: FrameKind::RotationMinimizing.name(),
                    segment: k,
                    lambda: seg.lo + seg.h * i as f64,
                    reason: "the transported normals are not finite (the curve is not regular there)".into(),
                });
            }
        }
        Ok((
            Self {
                segments,
                nodes,
                twist,
            },
            report,
        ))
    }

    /// The frame at (k, λ) from σ', σ'', σ''' (see the module docs). Allocation-free.
    #[inline]
    pub fn eval<C: Curve<P> + ?Sized>(
        &self,
        curve: &C,
        k: usize,
        lambda: f64,
        sigma: &[Vector<P>],
    ) -> FrameJet<P> {
        let (t, speed) = VJet::of_derivative(sigma, 1).normalize();
        let seg = &self.segments[k];
        let x = (lambda - seg.lo) / seg.h;
        let mut r = [Vector::<P>::zeros(); P];
        if x >= 0.0 && x <= seg.intervals as f64 {
            let i = (x as usize).min(seg.intervals - 1);
            let tau = x - i as f64;
            let b = hermite5(tau);
            let (n0, n1) = (&self.nodes[seg.offset + i], &self.nodes[seg.offset + i + 1]);
            let (h1, h2) = (seg.h, seg.h * seg.h);
            for (j, rj) in r.iter_mut().enumerate().skip(1) {
                *rj = n0.r[j] * b[0]
                    + n0.dr[j] * (b[1] * h1)
                    + n0.ddr[j] * (b[2] * h2)
                    + n1.r[j] * b[3]
                    + n1.dr[j] * (b[4] * h1)
                    + n1.ddr[j] * (b[5] * h2);
            }
        } else {
            // Past the stored margin: integrate from the nearest end node on the curve.
            let (i, l0) = if x < 0.0 {
                (0, seg.lo)
            } else {
                (seg.intervals, seg.lo + seg.h * seg.intervals as f64)
            };
            let node = &self.nodes[seg.offset + i];
            let steps = (((lambda - l0).abs() / seg.h) * EXTRAPOLATION_SUBSTEPS as f64).ceil() as usize;
            let y = State { r: node.r, s: 0.0 };
            let y = rk4(
                curve,
                k,
                (l0, lambda),
                &y,
                steps.clamp(1, MAX_EXTRAPOLATION_STEPS),
                self.twist.as_ref(),
            );
            r = y.r;
        }
        orthonormalize(&t.v, &mut r);
        let (dr, ddr) = derivatives(&t, &speed, &r, self.twist.as_ref());
        let mut jet = FrameJet::<P> {
            e: r,
            de: dr,
            dde: ddr,
            curvature: [0.0; P],
        };
        jet.e[0] = t.v;
        jet.de[0] = t.d;
        jet.dde[0] = t.dd;
        jet.set_curvatures(speed.v);
        jet
    }
}
