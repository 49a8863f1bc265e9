//! The planned speed profile: ṡ² at the grid points, s̈ constant on each segment, and
//! its allocation-free evaluation for the control loop.

/// A speed profile v(s) = ṡ(s) along the path (the tangential loop's η2_ref).
///
/// Stored as the grid s_i, x_i = ṡ²(s_i) and u_i = s̈ on segment i with
/// x_(i+1) = x_i + 2 Δ_i u_i, so x is linear in s on each segment (constant s̈) and
/// v = √x between the grid points. [`PathSpeed::at`] allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct PathSpeed {
    grid: Vec<f64>,
    x: Vec<f64>,
    u: Vec<f64>,
    periodic: bool,
    laps: (usize, usize),
}

impl PathSpeed {
    /// The profile from its parts (the planner's output: `grid` strictly increasing,
    /// `x` ≥ 0 and finite at each grid point, `u` finite per segment).
    pub(super) fn new(
        grid: Vec<f64>,
        x: Vec<f64>,
        u: Vec<f64>,
        periodic: bool,
        laps: (usize, usize),
    ) -> Self {
        debug_assert!(grid.len() >= 2 && x.len() == grid.len() && u.len() + 1 == grid.len());
        Self {
            grid,
            x,
            u,
            periodic,
            laps,
        }
    }

    /// (v, dv/ds) at arclength s: v = √x(s) with x linear on the segment holding s, and
    /// dv/ds = u / v (from d(v²)/ds = 2u).
    ///
    /// Outside [s_0, s_N], s is clamped to it for an open path and taken modulo the
    /// length for a periodic one; a NaN (or, periodic, infinite) s reads as s_0. At a
    /// grid point s_i the segment starting there is used (the last one at s_N).
    ///
    /// Where v = 0 (a rest end, or a point where a limit stops the motion) dv/ds has no
    /// finite value: v ≈ √(2u (s − s_i)) so the one-sided limits are ±∞. There 0 is
    /// returned, so the result is always finite and never NaN; a controller that needs
    /// the time derivative of the reference uses d v/dt = v dv/ds = s̈, which
    /// [`PathSpeed::acceleration`] gives finite everywhere.
    #[must_use]
    pub fn at(&self, s: f64) -> (f64, f64) {
        let (i, t) = self.locate(s);
        let (a, b) = (self.x[i], self.x[i + 1]);
        // Interpolated rather than x_i + 2u(s − s_i): within [min, max] of the ends, so
        // never negative and never overflowing.
        let x = (a + t * (b - a)).max(0.0);
        let v = x.sqrt();
        let dv = if v > 0.0 { self.u[i] / v } else { 0.0 };
        (v, dv)
    }

    /// s̈ at arclength s (constant on each segment; s is placed as in [`PathSpeed::at`]).
    #[must_use]
    pub fn acceleration(&self, s: f64) -> f64 {
        self.u[self.locate(s).0]
    }

    /// The segment holding s and the fraction of it before s, t ∈ [0, 1].
    fn locate(&self, s: f64) -> (usize, f64) {
        let first = self.grid[0];
        let last = self.grid[self.grid.len() - 1];
        let s = if self.periodic {
            let wrapped = first + (s - first).rem_euclid(last - first);
            // rem_euclid may round up to the length itself.
            if wrapped.is_finite() {
                wrapped.min(last)
            } else {
                first
            }
        } else if s.is_nan() {
            first
        } else {
            s.clamp(first, last)
        };
        // The last grid point ≤ s, as a segment index in 0..N.
        let segments = self.u.len();
        let i = self
            .grid
            .partition_point(|&g| g <= s)
            .saturating_sub(1)
            .min(segments - 1);
        let t = ((s - self.grid[i]) / (self.grid[i + 1] - self.grid[i])).clamp(0.0, 1.0);
        (i, t)
    }

    /// The time to traverse the path (one lap if periodic):
    /// Σ_i 2 Δ_i / (v_i + v_(i+1)), exact for constant s̈ on each segment. Infinite if the
    /// profile stops (v_i = v_(i+1) = 0) on some segment.
    #[must_use]
    pub fn traversal_time(&self) -> f64 {
        self.grid
            .windows(2)
            .zip(self.x.windows(2))
            .map(|(s, x)| {
                let sum = x[0].sqrt() + x[1].sqrt();
                if sum > 0.0 {
                    2.0 * (s[1] - s[0]) / sum
                } else {
                    f64::INFINITY
                }
            })
            .sum()
    }

    /// s_N − s_0.
    #[must_use]
    pub fn length(&self) -> f64 {
        self.grid[self.grid.len() - 1] - self.grid[0]
    }

    /// The grid s_0 < … < s_N.
    #[must_use]
    pub fn grid(&self) -> &[f64] {
        &self.grid
    }

    /// x_i = ṡ²(s_i), one per grid point (x_N = x_0 for a periodic profile).
    #[must_use]
    pub fn squared_speeds(&self) -> &[f64] {
        &self.x
    }

    /// u_i = s̈ on segment i (from s_i to s_(i+1)), one per segment.
    #[must_use]
    pub fn accelerations(&self) -> &[f64] {
        &self.u
    }

    /// Whether the profile is periodic (planned with
    /// [`Ends::Periodic`](super::Ends::Periodic)).
    #[must_use]
    pub fn is_periodic(&self) -> bool {
        self.periodic
    }

    /// The profile with its s̈ made continuous: x = ṡ² eroded (the least x within
    /// `half_width` of each point) and then averaged over ±`half_width`, on the same
    /// grid (wrapping on a periodic profile, clamped at an open one's ends).
    ///
    /// Every eroded value in the window of s is the minimum over a window holding s, so
    /// the result never exceeds the profile anywhere: no point goes faster than the
    /// limits allowed it. Its slope is (e(s + w) − e(s − w))/(2w) for the eroded e,
    /// continuous in s, so s̈ = ½ dx/ds no longer jumps where the time-optimal profile
    /// switches between braking and accelerating (a bang-bang switch the arm can only
    /// follow with the model's error times the jump). The accelerations of the averaged
    /// profile are averages of the original's over the window: they meet the limits to
    /// the extent the limits change little over 2w (the plan's margin covers the rest).
    /// `half_width` ≤ 0 (or below half a grid step) returns the profile unchanged.
    #[must_use]
    pub fn smoothed(&self, half_width: f64) -> PathSpeed {
        let n = self.grid.len();
        let step = self.length() / (n - 1) as f64;
        let k = if half_width.is_finite() && half_width > 0.0 {
            (half_width / step).round() as usize
        } else {
            0
        };
        if k == 0 || n < 3 {
            return self.clone();
        }
        // Points of the periodic profile: 0..n−1 (x_N repeats x_0).
        let points = if self.periodic { n - 1 } else { n };
        let at = |v: &[f64], i: isize| -> Option<f64> {
            if self.periodic {
                Some(v[i.rem_euclid(points as isize) as usize])
            } else if i < 0 || i as usize >= n {
                None
            } else {
                Some(v[i as usize])
            }
        };
        let window = |v: &[f64], i: usize, f: &dyn Fn(f64, f64) -> f64, init: f64| {
            let (mut acc, mut count) = (init, 0usize);
            for d in -(k as isize)..=(k as isize) {
                if let Some(x) = at(v, i as isize + d) {
                    acc = f(acc, x);
                    count += 1;
                }
            }
            (acc, count)
        };
        let eroded: Vec<f64> = (0..points)
            .map(|i| window(&self.x, i, &f64::min, f64::INFINITY).0)
            .collect();
        let mut x: Vec<f64> = (0..points)
            .map(|i| {
                let (sum, count) = window(&eroded, i, &|a, b| a + b, 0.0);
                sum / count as f64
            })
            .collect();
        if self.periodic {
            x.push(x[0]);
        }
        let u = self
            .grid
            .windows(2)
            .zip(x.windows(2))
            .map(|(s, x)| (x[1] - x[0]) / (2.0 * (s[1] - s[0])))
            .collect();
        PathSpeed::new(self.grid.clone(), x, u, self.periodic, self.laps)
    }

    /// How many backward and forward laps the planner ran: (1, 1) for an open path; for
    /// a periodic one, the laps until the controllable sets and then the profile
    /// repeated exactly (see the module docs).
    #[must_use]
    pub fn laps(&self) -> (usize, usize) {
        self.laps
    }
}

/// The planned profile as the tangential loop's η2_ref = v(η1) ([`crate::control::outer`]).
impl crate::control::outer::SpeedAlongPath for PathSpeed {
    fn speed_at(&self, s: f64) -> (f64, f64) {
        self.at(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> PathSpeed {
        // From rest at u = 1 over [0, 1], then constant over [1, 3].
        PathSpeed::new(
            vec![0.0, 1.0, 3.0],
            vec![0.0, 2.0, 2.0],
            vec![1.0, 0.0],
            false,
            (1, 1),
        )
    }

    #[test]
    fn evaluation_follows_constant_acceleration() {
        let p = ramp();
        let (v, dv) = p.at(0.5);
        assert!((v - 1.0).abs() < 1e-15 && (dv - 1.0).abs() < 1e-15);
        assert_eq!(p.at(0.0), (0.0, 0.0));
        assert_eq!(p.at(-1.0), (0.0, 0.0));
        assert_eq!(p.at(f64::NAN), (0.0, 0.0));
        assert_eq!(p.at(7.0), (2f64.sqrt(), 0.0));
        assert_eq!(p.acceleration(0.3), 1.0);
        // Time: √2 (accelerating from rest over 1 m at 1 m/s²) + 2/√2.
        assert!((p.traversal_time() - 2.0 * 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn periodic_evaluation_wraps() {
        let p = PathSpeed::new(
            vec![0.0, 1.0, 2.0],
            vec![1.0, 4.0, 1.0],
            vec![1.5, -1.5],
            true,
            (2, 2),
        );
        assert_eq!(p.at(2.5), p.at(0.5));
        assert_eq!(p.at(-1.5), p.at(0.5));
        assert_eq!(p.at(f64::INFINITY), p.at(0.0));
        assert_eq!(p.at(2.0), p.at(2.0 - 1e-300));
    }
}
