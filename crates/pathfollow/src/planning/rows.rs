//! The constraints in canonical form, per grid point: rows α u + β x ≤ γ in the
//! variables u = s̈ and x = ṡ² (TOPP-RA's first-order constraints a_i u + b_i x + c_i ∈ C_i
//! written one side at a time), and the cap x ≤ x̄_i (the maximum velocity curve and the
//! speed caps).

use super::constraints::{Limits, LinearConstraint};
use super::error::Bound;
use super::joint_path::JointPath;

/// One side of a constraint, α u + β x ≤ γ, scaled so that max(|α|, |β|, |γ|) = 1: every
/// product of two coefficients is then at most 1 in magnitude, so no pairing of rows in
/// the stage LP overflows, whatever the units of the input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Row {
    pub alpha: f64,
    pub beta: f64,
    pub gamma: f64,
    pub bound: Bound,
}

impl Row {
    /// The scaled row, or `None` when it holds for every (u, x) (0 ≤ γ with α = β = 0,
    /// or γ = +∞).
    #[inline(always)]
    pub fn scaled(alpha: f64, beta: f64, gamma: f64, bound: Bound) -> Option<Self> {
        if gamma == f64::INFINITY {
            return None;
        }
        if gamma == f64::NEG_INFINITY {
            // Never holds: kept as 0 ≤ −1 so that the stage names it.
            return Some(Self {
                alpha: 0.0,
                beta: 0.0,
                gamma: -1.0,
                bound,
            });
        }
        let m = alpha.abs().max(beta.abs()).max(gamma.abs());
        if alpha == 0.0 && beta == 0.0 && gamma >= 0.0 {
            return None;
        }
        // One division, three products; a subnormal m would overflow its reciprocal.
        if m >= f64::MIN_POSITIVE {
            let r = 1.0 / m;
            Some(Self {
                alpha: alpha * r,
                beta: beta * r,
                gamma: gamma * r,
                bound,
            })
        } else {
            Some(Self {
                alpha: alpha / m,
                beta: beta / m,
                gamma: gamma / m,
                bound,
            })
        }
    }

    /// γ − β x: the room the row leaves for α u.
    #[inline]
    pub fn room(&self, x: f64) -> f64 {
        self.gamma - self.beta * x
    }
}

/// The canonical constraints of a planning problem: the caps x̄_i, computed once, and
/// the rows of each grid point, made on demand from the path and the limits (a few
/// products each; storing every grid point's rows would cost more in page faults than
/// making them twice).
#[derive(Debug, Clone)]
pub(super) struct Canonical<'a> {
    path: &'a JointPath,
    acceleration: &'a [f64],
    /// The factor on every acceleration limit and linear row's room at each grid point.
    limit_scale: Option<&'a [f64]>,
    linear: &'a [LinearConstraint],
    /// x ≤ cap_i and the limit it comes from (`None`: nothing caps x at i).
    cap: Vec<Option<(f64, Bound)>>,
}

impl<'a> Canonical<'a> {
    /// The constraints of validated inputs (see [`super::plan`]).
    pub fn new(path: &'a JointPath, limits: &'a Limits, linear: &'a [LinearConstraint]) -> Self {
        let cap = (0..path.len())
            .map(|i| speed_cap(path.dq(i), limits, limits.speed_along.as_ref().map(|c| c[i])))
            .collect();
        Self {
            path,
            acceleration: &limits.acceleration,
            limit_scale: limits.limit_scale.as_deref(),
            linear,
            cap,
        }
    }

    /// The grid s_0 … s_N.
    pub fn grid(&self) -> &[f64] {
        self.path.grid()
    }

    /// N + 1.
    pub fn points(&self) -> usize {
        self.path.len()
    }

    /// Calls `f` with every row of grid point i: both sides of each joint's acceleration
    /// limit, then both (finite) sides of each linear constraint. Inlined into the
    /// caller, so that the rows stay in registers (through memory, their fields are
    /// stored one by one and read back in pairs: a store-forwarding stall per row).
    #[inline(always)]
    pub fn for_each_row(&self, i: usize, mut f: impl FnMut(Row)) {
        let (dq, ddq) = (self.path.dq(i), self.path.ddq(i));
        let scale = self.limit_scale.map_or(1.0, |s| s[i]);
        for (joint, ((&d, &dd), &a)) in dq.iter().zip(ddq).zip(self.acceleration).enumerate() {
            let bound = Bound::Acceleration { joint };
            if let Some(row) = Row::scaled(d, dd, a * scale, bound) {
                // The lower side is the upper one negated (same scale).
                f(row);
                f(Row {
                    alpha: -row.alpha,
                    beta: -row.beta,
                    ..row
                });
            }
        }
        for (row, c) in self.linear.iter().enumerate() {
            let bound = Bound::Linear { row };
            let (a, b, offset) = (c.a[i], c.b[i], c.c[i]);
            // The room around c shrinks with the scale (a row c alone breaks stays as it is).
            let room = |r: f64| if r > 0.0 { r * scale } else { r };
            if c.upper.is_finite() {
                if let Some(row) = Row::scaled(a, b, room(c.upper - offset), bound) {
                    f(row);
                }
            }
            if c.lower.is_finite() {
                if let Some(row) = Row::scaled(-a, -b, room(offset - c.lower), bound) {
                    f(row);
                }
            }
        }
    }

    /// The cap on x at grid point i, if any.
    pub fn cap(&self, i: usize) -> Option<(f64, Bound)> {
        self.cap[i]
    }
}

/// min over the joints of (v_j / |q'_j|)² and the squared speed caps: the maximum
/// velocity curve, with `along` the cap of [`Limits::speed_along`] at this grid point. A
/// joint with q'_j = 0 (or so small that the ratio overflows) does not bound the speed.
fn speed_cap(dq: &[f64], limits: &Limits, along: Option<f64>) -> Option<(f64, Bound)> {
    let mut best: Option<(f64, Bound)> = None;
    let mut take = |x: f64, bound: Bound| {
        if x.is_finite() && best.is_none_or(|(b, _)| x < b) {
            best = Some((x, bound));
        }
    };
    for (joint, (&d, &v)) in dq.iter().zip(&limits.velocity).enumerate() {
        let r = v / d.abs();
        take(r * r, Bound::Velocity { joint });
    }
    if let Some(c) = limits.tool_speed {
        take(c * c, Bound::ToolSpeed);
    }
    if let Some(c) = limits.process_speed {
        take(c * c, Bound::ProcessSpeed);
    }
    if let Some(c) = along {
        take(c * c, Bound::SpeedAlong);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_scaled_and_trivial_ones_dropped() {
        let r = Row::scaled(2.0, -4.0, 1.0, Bound::NonNegative).expect("a row");
        assert_eq!((r.alpha, r.beta, r.gamma), (0.5, -1.0, 0.25));
        assert!(Row::scaled(0.0, 0.0, 3.0, Bound::NonNegative).is_none());
        assert!(Row::scaled(1.0, 1.0, f64::INFINITY, Bound::NonNegative).is_none());
        let never = Row::scaled(1.0, 1.0, f64::NEG_INFINITY, Bound::NonNegative).expect("kept");
        assert_eq!((never.alpha, never.beta, never.gamma), (0.0, 0.0, -1.0));
    }

    #[test]
    fn the_cap_is_the_tightest_limit() {
        let limits = Limits::new(vec![1.0, 2.0], vec![1.0, 1.0]).with_tool_speed(0.9);
        assert_eq!(
            speed_cap(&[0.5, 4.0], &limits, None),
            Some((0.25, Bound::Velocity { joint: 1 }))
        );
        assert_eq!(
            speed_cap(&[0.0, 0.0], &limits, None),
            Some((0.81, Bound::ToolSpeed))
        );
        let free = Limits::new(vec![1.0], vec![1.0]);
        assert_eq!(speed_cap(&[0.0], &free, None), None);
        assert_eq!(
            speed_cap(&[0.0, 0.0], &limits, Some(0.5)),
            Some((0.25, Bound::SpeedAlong))
        );
        assert_eq!(
            speed_cap(&[0.0, 0.0], &limits, Some(1.0)),
            Some((0.81, Bound::ToolSpeed))
        );
    }
}
