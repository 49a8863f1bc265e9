//! Arclength along the path: s_k(λ) = ∫ ‖σ_k'‖ dλ by composite Gauss–Legendre
//! quadrature, the cumulative offsets of (4.4) that make η1 continuous across stitches,
//! and the inverse map arclength → (segment, λ).
//!
//! A table of s at the ends of equal panels per segment is built once; an evaluation
//! then integrates over one partial panel only (8 evaluations of σ').

use rayon::prelude::*;

use super::curve::{Curve, Vector};
use super::quadrature::GaussLegendre;

/// Panels per segment in the table (each integrated by 16-point Gauss–Legendre), on
/// paths of up to [`SHARED_SEGMENTS`] segments.
const PANELS: usize = 32;
/// Longer paths share `PANELS · SHARED_SEGMENTS` panels among their segments, at least
/// [`LONG_PANELS`] each: their segments are short (a chord-length spline's speed is
/// nearly constant on a short chord), and 16 Gauss points on a quarter of one integrate
/// its smooth speed to rounding. Keeps the table linear with a small constant
/// (10⁵ segments × 32 panels × 16 points would be 5·10⁷ evaluations).
const SHARED_SEGMENTS: usize = 64;
const LONG_PANELS: usize = 4;
/// Paths of fewer segments build their table on the calling thread.
const PARALLEL_SEGMENTS: usize = 64;

/// Arclength tables for a curve (build once with [`ArcLength::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ArcLength {
    /// offsets[k] = Σ_{i<k} s_i(λ_(i,max)) — the sum in (4.4); offsets[n] = total length.
    offsets: Vec<f64>,
    /// Panels per segment (the same for every segment of a path).
    panel_count: usize,
    /// table[k(panel_count + 1) + j] = s_k at the start of panel j, j = 0..=panel_count.
    table: Vec<f64>,
    /// (λ_min, panel width) per segment.
    panels: Vec<(f64, f64)>,
    closed: bool,
    fine: GaussLegendre<16>,
    coarse: GaussLegendre<8>,
}

fn speed<const P: usize, C: Curve<P> + ?Sized>(curve: &C, k: usize, lambda: f64) -> f64 {
    let mut d = [Vector::<P>::zeros(); 2];
    curve.eval(k, lambda, &mut d);
    d[1].norm()
}

impl ArcLength {
    /// Builds the tables (allocates).
    pub fn new<const P: usize, C: Curve<P> + ?Sized>(curve: &C) -> Self {
        let fine = GaussLegendre::<16>::new();
        let coarse = GaussLegendre::<8>::new();
        let n = curve.segment_count();
        let panel_count = (PANELS * SHARED_SEGMENTS / n.max(1)).clamp(LONG_PANELS, PANELS);
        let panels: Vec<(f64, f64)> = (0..n)
            .map(|k| {
                let (a, b) = curve.domain(k);
                (a, (b - a) / panel_count as f64)
            })
            .collect();
        // Each segment's row depends on that segment alone: long paths fill the rows on
        // rayon's pool (the same numbers whatever the number of threads).
        let mut table = vec![0.0; n * (panel_count + 1)];
        let fill = |(k, row): (usize, &mut [f64])| {
            let (a, h) = panels[k];
            let mut s = 0.0;
            row[0] = s;
            for j in 0..panel_count {
                let lo = a + h * j as f64;
                s += fine.integrate(lo, lo + h, |l| speed(curve, k, l));
                row[j + 1] = s;
            }
        };
        if n >= PARALLEL_SEGMENTS {
            table.par_chunks_mut(panel_count + 1).enumerate().for_each(fill);
        } else {
            table.chunks_mut(panel_count + 1).enumerate().for_each(fill);
        }
        let mut offsets = Vec::with_capacity(n + 1);
        let mut total = 0.0;
        offsets.push(total);
        for row in table.chunks(panel_count + 1) {
            total += row[panel_count];
            offsets.push(total);
        }
        Self {
            offsets,
            panel_count,
            table,
            panels,
            closed: curve.is_closed(),
            fine,
            coarse,
        }
    }

    /// s_k at the panel ends of segment k.
    fn row(&self, k: usize) -> &[f64] {
        let w = self.panel_count + 1;
        &self.table[k * w..(k + 1) * w]
    }

    /// Total length of the path.
    pub fn total(&self) -> f64 {
        self.offsets[self.offsets.len() - 1]
    }

    /// Length of segment `k`, s_k(λ_(k,max)).
    pub fn segment_length(&self, k: usize) -> f64 {
        self.offsets[k + 1] - self.offsets[k]
    }

    /// Arclength before segment `k` (the sum in (4.4)).
    pub fn offset(&self, k: usize) -> f64 {
        self.offsets[k]
    }

    /// s_k(λ): arclength within segment `k` from λ_(k,min) to `lambda` (negative before
    /// the start; past the end it continues along the segment's own continuation).
    pub fn within<const P: usize, C: Curve<P> + ?Sized>(&self, curve: &C, k: usize, lambda: f64) -> f64 {
        let (a, h) = self.panels[k];
        let j = (((lambda - a) / h).floor().max(0.0) as usize).min(self.panel_count - 1);
        let lo = a + h * j as f64;
        // For λ within a panel the 8-point rule on the partial panel is exact to ~1e-15
        // for the smooth integrands of splines; outside the domain this extrapolates.
        self.row(k)[j] + self.coarse.integrate(lo, lambda, |l| speed(curve, k, l))
    }

    /// η1 of (4.4): arclength along the whole path to (k, λ).
    pub fn along<const P: usize, C: Curve<P> + ?Sized>(&self, curve: &C, k: usize, lambda: f64) -> f64 {
        self.offsets[k] + self.within(curve, k, lambda)
    }

    /// The inverse map: the (segment, λ) at arclength `s` along the path. Closed paths
    /// wrap `s` into [0, L); open paths clamp it to [0, L].
    pub fn locate<const P: usize, C: Curve<P> + ?Sized>(&self, curve: &C, s: f64) -> (usize, f64) {
        let total = self.total();
        let s = if self.closed {
            s.rem_euclid(total)
        } else {
            s.clamp(0.0, total)
        };
        let n = self.panels.len();
        // Segment: last k with offsets[k] ≤ s.
        let k = match self.offsets[..n].partition_point(|&o| o <= s) {
            0 => 0,
            i => i - 1,
        };
        let local = s - self.offsets[k];
        let row = self.row(k);
        let j = match row.partition_point(|&v| v <= local) {
            0 => 0,
            i => (i - 1).min(self.panel_count - 1),
        };
        let (a, h) = self.panels[k];
        // Newton on s_k(λ) − local = 0 from linear interpolation in the panel.
        let frac = if row[j + 1] > row[j] {
            (local - row[j]) / (row[j + 1] - row[j])
        } else {
            0.0
        };
        let mut lambda = a + h * (j as f64 + frac);
        for _ in 0..8 {
            let lo = a + h * j as f64;
            let f = row[j] + self.coarse.integrate(lo, lambda, |l| speed(curve, k, l)) - local;
            let v = speed(curve, k, lambda);
            if v <= 0.0 {
                break;
            }
            let step = f / v;
            lambda -= step;
            if step.abs() <= 1e-15 * (1.0 + lambda.abs()) {
                break;
            }
        }
        (k, lambda)
    }
}
