//! A smoothed profile re-checked against the limits it was planned under (issue 18).
//!
//! [`PathSpeed::smoothed`] averages the time-optimal profile over ±w of path so that s̈
//! does not jump. Its accelerations are averages of the plan's over the window, but the
//! limits they must meet, |q'_j s̈ + q''_j ṡ²| ≤ a_j, change along the path with q'
//! and q'': where they change over 2w, the average can use more than a limit allows. On
//! the `Panda` at a ±10 mm smoothing that was 7 % above the plan's joint accelerations,
//! on a perfect model (issue 18's notes).
//!
//! [`smoothed_within_limits`] closes that: plan, smooth, and evaluate the smoothed
//! profile's rows at every grid point (each joint's acceleration against its limit, each
//! linear row's value against its room around c, at the s̈ of both segments that meet
//! there). Where a row is used r > 1 times its room, every limit within the smoothing's
//! reach of that point (±(2k + 1) grid points for a window of ±k: the erosion and the
//! average each reach k) is tightened by 1/r through [`Limits::limit_scale`], and the
//! plan is made again, until no row is over by more than [`RECHECK_TOLERANCE`] or
//! `checks` plans were made. The result is never faster than the first smoothed profile
//! (each tightened plan is below the last), and within the limits wherever the re-check
//! converged; [`Smoothed::worst`] says how far it got.

use super::constraints::{Ends, Limits, LinearConstraint};
use super::error::PlanError;
use super::joint_path::JointPath;
use super::reachability::plan;
use super::speed::PathSpeed;

/// A row used up to this factor above its room counts as within it (the smoothing's own
/// rounding; 0.1 %).
pub const RECHECK_TOLERANCE: f64 = 1e-3;

/// A re-checked smoothed profile.
#[derive(Debug, Clone)]
pub struct Smoothed {
    /// The smoothed profile within the limits.
    pub profile: PathSpeed,
    /// The time-optimal profile of the first plan (before any tightening or smoothing).
    pub optimal: PathSpeed,
    /// Plans made (1: the first smoothed profile was within the limits).
    pub plans: usize,
    /// The largest use of any row's room by the returned profile (≤ 1 + tolerance when
    /// the re-check converged).
    pub worst: f64,
}

/// The largest use of a row's room at each grid point by `profile` (module docs): 1 is a
/// row at its limit. Rows are those of `limits` (acceleration, without its
/// [`Limits::limit_scale`]) and `linear`.
#[must_use]
pub fn row_use(
    path: &JointPath,
    limits: &Limits,
    linear: &[LinearConstraint],
    profile: &PathSpeed,
) -> Vec<f64> {
    let (x, u) = (profile.squared_speeds(), profile.accelerations());
    let n = path.len();
    (0..n)
        .map(|i| {
            // The s̈ of the segments before and after the point.
            let before = if i > 0 { Some(u[i - 1]) } else { None };
            let after = u.get(i).copied();
            let (dq, ddq) = (path.dq(i), path.ddq(i));
            let mut worst = 0.0_f64;
            for s in before.into_iter().chain(after) {
                for ((&d, &dd), &a) in dq.iter().zip(ddq).zip(&limits.acceleration) {
                    worst = worst.max((d * s + dd * x[i]).abs() / a);
                }
                for c in linear {
                    let dynamic = c.a[i] * s + c.b[i] * x[i];
                    let room = if dynamic >= 0.0 {
                        c.upper - c.c[i]
                    } else {
                        c.c[i] - c.lower
                    };
                    if room > 0.0 && room.is_finite() {
                        worst = worst.max(dynamic.abs() / room);
                    }
                }
            }
            worst
        })
        .collect()
}

/// The profile of [`plan`] smoothed over ±`half_width` of arclength and re-checked
/// against the limits, in at most `checks` plans (module docs).
///
/// # Errors
///
/// As [`plan`].
pub fn smoothed_within_limits(
    path: &JointPath,
    limits: &Limits,
    linear: &[LinearConstraint],
    ends: Ends,
    half_width: f64,
    checks: usize,
) -> Result<Smoothed, PlanError> {
    let optimal = plan(path, limits, linear, ends)?;
    let mut profile = optimal.smoothed(half_width);
    let mut tightened = limits.clone();
    let n = path.len();
    let grid = path.grid();
    let step = (grid[n - 1] - grid[0]) / (n - 1) as f64;
    let k = if half_width.is_finite() && half_width > 0.0 {
        (half_width / step).round() as usize
    } else {
        0
    };
    let periodic = profile.is_periodic();
    let mut plans = 1;
    let mut worst;
    loop {
        let used = row_use(path, limits, linear, &profile);
        worst = used.iter().copied().fold(0.0, f64::max);
        if k == 0 || worst <= 1.0 + RECHECK_TOLERANCE || plans >= checks.max(1) {
            break;
        }
        let current = tightened.limit_scale.clone().unwrap_or_else(|| vec![1.0; n]);
        let mut scale = current.clone();
        let reach = 2 * k as isize + 1;
        for (i, &r) in used
            .iter()
            .enumerate()
            .filter(|(_, r)| **r > 1.0 + RECHECK_TOLERANCE)
        {
            for d in -reach..=reach {
                let p = i as isize + d;
                let p = if periodic {
                    // Points 0..n−1; the last repeats the first.
                    p.rem_euclid(n as isize - 1) as usize
                } else if p < 0 || p >= n as isize {
                    continue;
                } else {
                    p as usize
                };
                scale[p] = scale[p].min(current[p] / r);
            }
        }
        if periodic {
            scale[n - 1] = scale[0];
        }
        tightened.limit_scale = Some(scale);
        profile = plan(path, &tightened, linear, ends)?.smoothed(half_width);
        plans += 1;
    }
    Ok(Smoothed {
        profile,
        optimal,
        plans,
        worst,
    })
}
