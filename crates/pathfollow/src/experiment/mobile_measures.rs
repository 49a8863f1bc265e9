//! What the base and the arm of a mobile manipulator did (Chapter 5, SPEC-NOTES §5 and
//! issue 5): the heading change (ρ = 0 lets θ grow without bound, Example 5), per-lap
//! bounds of the internal states (bounded internal dynamics for ρ < 0), the steering's
//! largest angle and saturated steps (Example 6), the car's reversals while the
//! end-effector moves forward, and the waist's deviation from its preferred angle (§5.3).

use serde::Serialize;

use crate::path::{Curve, Vector};
use crate::sim::Log;
use crate::system::mobile::MobileLayout;
use crate::system::params::DEG;

/// What the base and the arm did, beyond the §5 measures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MobileMeasures {
    /// θ(end) − θ(0) (rad): the orbiting of ρ = 0 shows as growth.
    pub heading_change: f64,
    /// Per lap (by η1), the largest |θ − θ(0)|, |γ_b|, |q̇| and distance of the base from
    /// the path's centre: bounded internal dynamics shows as no growth from lap to lap.
    pub per_lap: Vec<LapBounds>,
    /// Largest |σ| (rad) over the run (0 without steering).
    pub steering_max: f64,
    /// Steps with the steering at a stop (within 1e-6 rad).
    pub steering_saturated_steps: usize,
    /// Sign changes of the forward speed γ_b,1 (|γ| > 2 cm/s on both sides, so that
    /// creeping through zero is not counted) over the whole run, while the end-effector
    /// moves forward (η2 > 0). The whole run, not only after the settle time: a car
    /// that starts facing the wrong way backs and then turns while the tool already
    /// follows the path, which is the manoeuvre of Example 6.
    pub reversals: usize,
    /// Base positions (x_b at those times) where a reversal happened.
    pub reversal_points: Vec<[f64; 2]>,
    /// Times (s) of the reversals.
    pub reversal_times: Vec<f64>,
    /// Time (s) the car travels backwards (γ_b,1 < −2 cm/s) while the end-effector moves
    /// forward, over the whole run.
    pub backing_time: f64,
    /// After the settle time: fraction of steps with the waist within 10° of its
    /// preferred angle, and the median and largest deviation (rad).
    pub waist_within_10deg: f64,
    /// Median |q1 − preferred| after the settle time (rad).
    pub waist_median_deviation: f64,
    /// Largest |q1 − preferred| after the settle time (rad).
    pub waist_max_deviation: f64,
}

/// Bounds of the internal states over one lap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LapBounds {
    /// max |θ − θ(0)| (rad).
    pub heading: f64,
    /// max |γ_b| (m/s or rad/s).
    pub base_velocity: f64,
    /// max |q̇| (rad/s).
    pub joint_velocity: f64,
    /// max distance of the base from the path's centre (m).
    pub base_distance: f64,
}

/// What [`mobile_measures`] needs besides the log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MobileMeasureSettings {
    /// Start of the "after convergence" window (s).
    pub settle_time: f64,
    /// The waist's (joint 0's) preferred angle (rad).
    pub waist: f64,
    /// The path's centre in the plane (m), for the base distance of [`LapBounds`].
    pub centre: [f64; 2],
    /// Path length (m), for counting laps by η1.
    pub length: f64,
}

/// The centroid in the plane of `curve`, sampled at `per_segment` equal λ steps per
/// segment (the centre [`LapBounds::base_distance`] is measured from).
pub fn planar_centroid<const P: usize, C: Curve<P> + ?Sized>(curve: &C, per_segment: usize) -> [f64; 2] {
    let n = per_segment.max(1);
    let (mut sx, mut sy, mut count) = (0.0, 0.0, 0usize);
    for k in 0..curve.segment_count() {
        let (lo, hi) = curve.domain(k);
        for j in 0..n {
            let p: Vector<P> = curve.point(k, lo + (hi - lo) * j as f64 / n as f64);
            sx += p[0];
            sy += if P > 1 { p[1] } else { 0.0 };
            count += 1;
        }
    }
    if count == 0 {
        return [0.0, 0.0];
    }
    [sx / count as f64, sy / count as f64]
}

/// The mobile measures of a run (`log` of a mobile manipulator with `layout`; `q_min`,
/// `q_max` its configuration limits, whose steering entries are the stops).
pub fn mobile_measures(
    log: &Log,
    layout: MobileLayout,
    q_min: &[f64],
    q_max: &[f64],
    settings: &MobileMeasureSettings,
) -> MobileMeasures {
    let l = layout;
    let length = settings.length;
    let n = log.len();
    let eta1 = log.channel("eta1").unwrap_or_default();
    let eta2 = log.channel("eta2").unwrap_or_default();
    let theta0 = if n > 0 { log.state(0)[l.heading()] } else { 0.0 };
    let mut per_lap: Vec<LapBounds> = Vec::new();
    let mut travelled = 0.0;
    let (mut steering_max, mut saturated) = (0.0f64, 0usize);
    let mut reversals = 0;
    let mut reversal_points = Vec::new();
    let mut reversal_times = Vec::new();
    let mut backing_time = 0.0;
    let mut last_sign = 0.0f64;
    let mut waist_dev = Vec::new();
    for k in 0..n {
        let x = log.state(k);
        if k > 0 && eta1.len() == n {
            let mut d = eta1[k] - eta1[k - 1];
            if d > 0.5 * length {
                d -= length;
            } else if d < -0.5 * length {
                d += length;
            }
            travelled += d;
        }
        let lap = (travelled / length).floor().max(0.0) as usize;
        while per_lap.len() <= lap {
            per_lap.push(LapBounds {
                heading: 0.0,
                base_velocity: 0.0,
                joint_velocity: 0.0,
                base_distance: 0.0,
            });
        }
        let b = &mut per_lap[lap];
        b.heading = b.heading.max((x[l.heading()] - theta0).abs());
        let bv = l.base_velocity();
        for g in &x[bv..bv + l.mobility] {
            b.base_velocity = b.base_velocity.max(g.abs());
        }
        let jv = l.joint_velocity();
        for v in &x[jv..jv + l.dof] {
            b.joint_velocity = b.joint_velocity.max(v.abs());
        }
        let (px, py) = (
            x[l.base()] - settings.centre[0],
            x[l.base() + 1] - settings.centre[1],
        );
        b.base_distance = b.base_distance.max((px * px + py * py).sqrt());
        for j in 0..l.steerability {
            let s = x[l.steering() + j];
            steering_max = steering_max.max(s.abs());
            let i = l.steering() + j;
            if s >= q_max[i] - 1e-6 || s <= q_min[i] + 1e-6 {
                saturated += 1;
            }
        }
        let t = log.time[k];
        let v = x[bv];
        let forward = eta2.get(k).is_some_and(|e| *e > 0.0);
        if v.abs() > 2e-2 {
            let s = v.signum();
            if last_sign != 0.0 && s != last_sign && forward {
                reversals += 1;
                reversal_points.push([x[l.base()], x[l.base() + 1]]);
                reversal_times.push(t);
            }
            last_sign = s;
        }
        if k > 0 && forward && v < -2e-2 {
            backing_time += t - log.time[k - 1];
        }
        if t >= settings.settle_time {
            waist_dev.push((x[0] - settings.waist).abs());
        }
    }
    let within = if waist_dev.is_empty() {
        0.0
    } else {
        waist_dev.iter().filter(|d| **d <= 10.0 * DEG).count() as f64 / waist_dev.len() as f64
    };
    let max_dev = waist_dev.iter().copied().fold(0.0, f64::max);
    waist_dev.sort_by(f64::total_cmp);
    let median = waist_dev.get(waist_dev.len() / 2).copied().unwrap_or(0.0);
    MobileMeasures {
        heading_change: if n > 0 {
            log.state(n - 1)[l.heading()] - theta0
        } else {
            0.0
        },
        per_lap,
        steering_max,
        steering_saturated_steps: saturated,
        reversals,
        reversal_points,
        reversal_times,
        backing_time,
        waist_within_10deg: within,
        waist_median_deviation: median,
        waist_max_deviation: max_dev,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::spline::{Spline, SplineOptions};

    /// A figure-eight symmetric about (0.3, −1.2) (t_k = 2πk/12, (1.5 sin 2t, 1.4 sin t)
    /// shifted): its centroid is there.
    #[test]
    fn a_symmetric_path_has_its_centroid_at_its_centre() {
        let points: Vec<Vector<3>> = (0..=12)
            .map(|k| {
                let t = std::f64::consts::TAU * (k % 12) as f64 / 12.0;
                Vector::<3>::new(0.3 + 1.5 * (2.0 * t).sin(), -1.2 + 1.4 * t.sin(), 0.4)
            })
            .collect();
        let spline = Spline::new(&points, SplineOptions::closed()).expect("spline");
        let c = planar_centroid(&spline, 64);
        assert!((c[0] - 0.3).abs() < 1e-9 && (c[1] + 1.2).abs() < 1e-9, "{c:?}");
    }
}
