//! The measures every run reports (SPEC-NOTES §5), computed from a [`Log`] after the run.
//!
//! * Cross-track error: the true distance from the plant's output y to the path, by a
//!   dense global search ([`global_search`], 512 samples per segment refined by Newton)
//!   that shares nothing with the controller's warm-started projection.
//! * "After convergence" means t ≥ `settle_time`, a setting of the scenario (the rule is
//!   stated in the summary it writes), so that every measure has the same window.
//! * ξ1 as the controller saw it, the tangential speed error against η2_ref, laps,
//!   joint-limit violations and the smallest joint-limit margin, saturation, Algorithm 1's
//!   iterations and segment switches, and the compute time of the control step when the
//!   caller timed it.
//! * A timed tracker logs no η1, η2: its laps and speed error are the plant's progress
//!   along the path, the output projected step to step (a global search at the first
//!   step, then Algorithm 1 warm-started), and it has no Algorithm 1 figures.

use serde::Serialize;

use super::Log;
use super::rates::{JointRates, RateLimits, joint_rates, last_lap_time};
use crate::path::arclength::ArcLength;
use crate::path::pose::PoseTube;
use crate::path::projection::{ProjectionSettings, WarmStart, global_search, project};
use crate::path::{Curve, Vector};

/// Samples per segment of the independent global search.
pub const MEASURE_SAMPLES: usize = 512;

/// Maximum and RMS of a signal over the run and after convergence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Stats {
    /// max |x| over the run.
    pub max: f64,
    /// RMS over the run.
    pub rms: f64,
    /// max |x| for t ≥ settle time.
    pub max_after: f64,
    /// RMS for t ≥ settle time.
    pub rms_after: f64,
}

impl Stats {
    fn of(t: &[f64], x: &[f64], settle: f64) -> Self {
        let (mut s, mut sa, mut n, mut na) = (Stats::default(), 0.0, 0usize, 0usize);
        let mut sum = 0.0;
        for (ti, xi) in t.iter().zip(x) {
            s.max = s.max.max(xi.abs());
            sum += xi * xi;
            n += 1;
            if *ti >= settle {
                s.max_after = s.max_after.max(xi.abs());
                sa += xi * xi;
                na += 1;
            }
        }
        s.rms = if n > 0 { (sum / n as f64).sqrt() } else { 0.0 };
        s.rms_after = if na > 0 { (sa / na as f64).sqrt() } else { f64::NAN };
        // Squares of values beyond ~1e154 overflow: recompute those in units of the max.
        if sum.is_infinite() && s.max.is_finite() {
            let rms = |from: f64| {
                let (mut q, mut k) = (0.0, 0usize);
                for (ti, xi) in t.iter().zip(x) {
                    if *ti >= from {
                        q += (xi / s.max).powi(2);
                        k += 1;
                    }
                }
                if k > 0 {
                    s.max * (q / k as f64).sqrt()
                } else {
                    f64::NAN
                }
            };
            s.rms = rms(f64::NEG_INFINITY);
            if sa.is_infinite() {
                s.rms_after = rms(settle);
            }
        }
        s
    }
}

/// Median, 99th percentile and maximum of step compute times (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeStats {
    /// Median.
    pub median: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Maximum.
    pub max: f64,
}

impl TimeStats {
    /// From raw durations (s).
    pub fn of(times: &[f64]) -> Option<Self> {
        if times.is_empty() {
            return None;
        }
        let mut v = times.to_vec();
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        Some(Self {
            median: at(0.5),
            p99: at(0.99),
            max: v[v.len() - 1],
        })
    }
}

/// Which of a joint's two limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LimitSide {
    /// q_min.
    Lower,
    /// q_max.
    Upper,
}

/// The closest any joint came to one of its limits over a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointMargin {
    /// The joint's index in q (column `q{joint}` of `timeseries.csv`).
    pub joint: usize,
    /// Distance to the nearer limit, min(q − q_min, q_max − q) as in
    /// [`crate::system::Limits::joint_margins`] (rad or m, the joint's unit); negative when
    /// the joint was beyond it, and then equal to −[`Measures::worst_joint_excess`].
    pub margin: f64,
    /// Which limit it was nearest.
    pub limit: LimitSide,
    /// When (s): the first step at which the margin was this small.
    pub t: f64,
}

/// The smallest distance of any joint to its nearer limit over the steps of `log`
/// (negative when violated). Infinite limits never bind and non-finite coordinates are
/// skipped, as the violation count skips them; `None` when no joint has a finite limit
/// or the log is empty.
pub fn min_joint_margin(log: &Log, q_min: &[f64], q_max: &[f64]) -> Option<JointMargin> {
    let mut best: Option<JointMargin> = None;
    for k in 0..log.len() {
        let q = &log.state(k)[..log.dof];
        for (i, &qi) in q.iter().enumerate() {
            let (Some(&lo), Some(&hi)) = (q_min.get(i), q_max.get(i)) else {
                continue;
            };
            for (limit, margin) in [(LimitSide::Lower, qi - lo), (LimitSide::Upper, hi - qi)] {
                // Strictly smaller: the first step and joint at the minimum are reported.
                if margin.is_finite() && best.is_none_or(|b| margin < b.margin) {
                    best = Some(JointMargin {
                        joint: i,
                        margin,
                        limit,
                        t: log.time[k],
                    });
                }
            }
        }
    }
    best
}

/// The §5 measures of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measures {
    /// The convergence rule's time.
    pub settle_time: f64,
    /// True distance from y to the path.
    pub cross_track: Stats,
    /// ξ1^j as the controller saw it, one entry per axis.
    pub xi: Vec<Stats>,
    /// η2 − η2_ref (when a speed reference is given).
    pub speed_error: Option<Stats>,
    /// Laps (closed paths) or fraction of the path (open) travelled: from η1 when the
    /// controller logs it; for a controller that does not project (a timed tracker), from
    /// the measures' own warm-started projection of the plant's output, step to step.
    pub laps: f64,
    /// Steps with some joint outside its limits.
    pub joint_limit_violations: usize,
    /// Worst excess over a joint limit (rad or m), 0 if none.
    pub worst_joint_excess: f64,
    /// The smallest distance of any joint to its nearer limit over the run (negative when
    /// violated); `None` when no joint has a finite limit.
    pub min_joint_margin: Option<JointMargin>,
    /// Steps with some joint outside its limits after convergence.
    pub joint_limit_violations_after: usize,
    /// Fraction of steps with a saturated input.
    pub saturated_fraction: f64,
    /// Mean Algorithm 1 iterations per step; `None` (left out of the summary) when the
    /// controller does not project onto the path (the timed trackers).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iterations_mean: Option<f64>,
    /// Most Algorithm 1 iterations in a step (`None` as for `iterations_mean`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iterations_max: Option<f64>,
    /// Segment switches over the run (`None` as for `iterations_mean`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub segment_switches: Option<f64>,
    /// Steps the controller solved with damping (near-singular β).
    pub damped_steps: usize,
    /// Compute time of the control step, when measured.
    pub step_time: Option<TimeStats>,
    /// Input chatter after convergence, per input: the RMS of (u_k − 2u_{k−1} + u_{k−2})/4
    /// for t ≥ settle time, in input units. A period-two oscillation of amplitude A gives
    /// A; a smooth input gives ≈ T²|ü|/4, i.e. nearly zero. The thesis claims its inputs
    /// do not chatter (Figure 4.13); this is the number that says so.
    pub input_chatter_after: Vec<f64>,
    /// The singularity slow-down over the run (`speed_scale` channel of the path
    /// follower); `None` for controllers without one.
    pub slowdown: Option<SlowdownStats>,
    /// The largest joint velocity and acceleration over their limits ([`super::rates`]),
    /// when the run has rate limits to keep (left out of the summary otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_rates: Option<JointRates>,
    /// The duration of the last complete lap after the settle time, from the plant's
    /// output (s), for a closed path with rate limits (left out otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lap_time: Option<f64>,
    /// A pose path: the plant's tool orientation against the commanded one at the nearest
    /// path point (rad; [`orientation_errors`]); left out otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub orientation_error: Option<Stats>,
}

/// How long and how far the speed reference was scaled down near a singular
/// configuration ([`crate::control::slowdown`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SlowdownStats {
    /// Time spent with a scale below 1 (s): the sum of the sample periods that began slowed.
    pub time_slowed: f64,
    /// The lowest scale.
    pub lowest_scale: f64,
    /// Time of the lowest scale (s).
    pub lowest_at: f64,
    /// First and last time slowed (s), if ever.
    pub slowed_between: Option<(f64, f64)>,
}

impl SlowdownStats {
    /// From the time stamps and the logged scale of each step.
    pub fn of(t: &[f64], scale: &[f64]) -> Self {
        let mut s = SlowdownStats {
            time_slowed: 0.0,
            lowest_scale: 1.0,
            lowest_at: t.first().copied().unwrap_or(0.0),
            slowed_between: None,
        };
        for (k, (&tk, &sk)) in t.iter().zip(scale).enumerate() {
            if sk < s.lowest_scale {
                s.lowest_scale = sk;
                s.lowest_at = tk;
            }
            if sk < 1.0 {
                if let Some(&next) = t.get(k + 1) {
                    s.time_slowed += next - tk;
                }
                let first = s.slowed_between.map_or(tk, |(a, _)| a);
                s.slowed_between = Some((first, tk));
            }
        }
        s
    }
}

/// Inputs of [`measure`] besides the log.
#[derive(Debug, Clone, Copy)]
pub struct MeasureSettings<'a> {
    /// Start of the "after convergence" window (s).
    pub settle_time: f64,
    /// η2_ref, if the tangential law tracks a constant speed.
    pub speed_reference: Option<f64>,
    /// Joint limits (q_min, q_max) the run must respect.
    pub joint_limits: (&'a [f64], &'a [f64]),
    /// Path length, for laps.
    pub length: f64,
    /// Step compute times (s), if measured.
    pub step_times: Option<&'a [f64]>,
    /// Joint rate limits to measure against (a run at speed), if any.
    pub rate_limits: Option<RateLimits<'a>>,
    /// Whether the path is closed (laps have a time).
    pub closed: bool,
}

fn channel(log: &Log, name: &str) -> Option<Vec<f64>> {
    log.channel(name)
}

/// The true distance from the logged output of every step to `curve`, by the dense
/// global search of the §5 measures (independent of the controller's projection).
pub fn cross_track_distances<const P: usize, C: Curve<P> + ?Sized>(log: &Log, curve: &C) -> Vec<f64> {
    (0..log.len())
        .map(|k| {
            let y = Vector::<P>::from_column_slice(&log.output(k)[..P]);
            global_search(curve, &y, MEASURE_SAMPLES).distance
        })
        .collect()
}

/// A pose path's orientation error at every sample (rad), from the plant's output
/// (p, log R): at the nearest point of the position path (a global search, as the
/// cross-track distance), the angle between the tool's free axis and the commanded one,
/// or the whole rotation's angle when no axis is free
/// ([`PoseTube::orientation_error`]).
pub fn orientation_errors<C: Curve<3>>(log: &Log, tube: &PoseTube<C>) -> Vec<f64> {
    (0..log.len())
        .map(|k| {
            let y = log.output(k);
            let p = Vector::<3>::new(y[0], y[1], y[2]);
            let r = crate::path::so3::exp(&nalgebra::Vector3::new(y[3], y[4], y[5]));
            let near = global_search(tube.position().curve(), &p, MEASURE_SAMPLES);
            tube.orientation_error(near.segment, near.lambda, &r)
        })
        .collect()
}

/// [`Stats`] of a pose path's [`orientation_errors`], after `settle_time` for the
/// `_after` figures.
pub fn orientation_error_stats<C: Curve<3>>(log: &Log, tube: &PoseTube<C>, settle_time: f64) -> Stats {
    Stats::of(&log.time, &orientation_errors(log, tube), settle_time)
}

/// Computes the §5 measures of `log` against `curve` (the path in R^P).
pub fn measure<const P: usize, C: Curve<P> + ?Sized>(log: &Log, curve: &C, s: &MeasureSettings) -> Measures {
    let n = log.len();
    let t = &log.time;
    let distance = cross_track_distances(log, curve);
    let xi = (1..P)
        .filter_map(|j| channel(log, &format!("xi1_{j}")).map(|x| Stats::of(t, &x, s.settle_time)))
        .collect();
    // A controller that does not log η1 and η2 (a timed tracker): the plant's own
    // progress along the path, by the measures' warm-started projection.
    let lap_timed = s.closed && s.rate_limits.is_some();
    let measured = (channel(log, "eta1").is_none() || lap_timed)
        .then(|| unwrapped(&measured_arclength(log, curve), s.length));
    let speed_error = s.speed_reference.and_then(|r| {
        let speed = match (&measured, channel(log, "eta2")) {
            (_, Some(eta2)) => eta2,
            (Some(arc), None) => central_difference(t, arc),
            (None, None) => return None,
        };
        Some(Stats::of(
            t,
            &speed.iter().map(|v| v - r).collect::<Vec<_>>(),
            s.settle_time,
        ))
    });
    let lap_time = match &measured {
        Some(arc) if lap_timed => last_lap_time(t, arc, s.length, s.settle_time),
        _ => None,
    };
    let laps = match (&measured, channel(log, "eta1")) {
        (_, Some(eta1)) => unwrapped_travel(&eta1, s.length),
        (Some(arc), None) => arc.last().copied().unwrap_or(0.0) - arc.first().copied().unwrap_or(0.0),
        (None, None) => 0.0,
    } / s.length;
    let (qmin, qmax) = s.joint_limits;
    let (mut violations, mut violations_after, mut worst) = (0, 0, 0.0f64);
    for k in 0..n {
        let q = &log.state(k)[..log.dof];
        let excess = q
            .iter()
            .enumerate()
            .map(|(i, &qi)| (qmin[i] - qi).max(qi - qmax[i]).max(0.0))
            .fold(0.0f64, f64::max);
        if excess > 0.0 {
            violations += 1;
            if t[k] >= s.settle_time {
                violations_after += 1;
            }
            worst = worst.max(excess);
        }
    }
    let iterations = channel(log, "iterations");
    let switches = channel(log, "segment_switches");
    let damped = channel(log, "damped").unwrap_or_default();
    Measures {
        settle_time: s.settle_time,
        cross_track: Stats::of(t, &distance, s.settle_time),
        xi,
        speed_error,
        laps,
        joint_limit_violations: violations,
        worst_joint_excess: worst,
        min_joint_margin: min_joint_margin(log, qmin, qmax),
        joint_limit_violations_after: violations_after,
        saturated_fraction: log.saturated_fraction(),
        iterations_mean: iterations
            .as_ref()
            .filter(|i| !i.is_empty())
            .map(|i| i.iter().sum::<f64>() / i.len() as f64),
        iterations_max: iterations.map(|i| i.iter().copied().fold(0.0, f64::max)),
        segment_switches: switches.map(|w| w.iter().sum()),
        damped_steps: damped.iter().filter(|d| **d > 0.5).count(),
        step_time: s.step_times.and_then(TimeStats::of),
        input_chatter_after: input_chatter(log, s.settle_time),
        slowdown: channel(log, "speed_scale").map(|scale| SlowdownStats::of(t, &scale)),
        joint_rates: s.rate_limits.and_then(|limits| joint_rates(log, &limits)),
        lap_time,
        orientation_error: None,
    }
}

/// The arclength travelled along `s` (η1 or a measured arclength), unwrapped across the
/// closure jumps of a closed path of length `length`.
fn unwrapped_travel(s: &[f64], length: f64) -> f64 {
    let mut travelled = 0.0;
    for w in s.windows(2) {
        let mut d = w[1] - w[0];
        if d > 0.5 * length {
            d -= length;
        } else if d < -0.5 * length {
            d += length;
        }
        travelled += d;
    }
    travelled
}

/// `s` with the closure jumps of a closed path of length `length` removed (a jump of
/// more than half the length between steps is a lap boundary).
fn unwrapped(s: &[f64], length: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(s.len());
    let mut offset = 0.0;
    for (k, &v) in s.iter().enumerate() {
        if k > 0 {
            let d = v + offset - out[k - 1];
            if d > 0.5 * length {
                offset -= length;
            } else if d < -0.5 * length {
                offset += length;
            }
        }
        out.push(v + offset);
    }
    out
}

/// ds/dt by central differences (one-sided at the ends).
fn central_difference(t: &[f64], s: &[f64]) -> Vec<f64> {
    let n = s.len().min(t.len());
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            if b > a { (s[b] - s[a]) / (t[b] - t[a]) } else { 0.0 }
        })
        .collect()
}

/// The arclength (4.4) of the plant's output's closest point, step by step: a global
/// search at the first step, then Algorithm 1 warm-started from the previous step, so
/// that the point follows the branch the tool is on through a self-crossing (a global
/// search per step could jump between branches there).
fn measured_arclength<const P: usize, C: Curve<P> + ?Sized>(log: &Log, curve: &C) -> Vec<f64> {
    if log.is_empty() {
        return Vec::new();
    }
    let arc = ArcLength::new(curve);
    let settings = ProjectionSettings::default();
    let y = |k: usize| Vector::<P>::from_column_slice(&log.output(k)[..P]);
    let first = global_search(curve, &y(0), MEASURE_SAMPLES);
    let mut warm = WarmStart::new(first.segment, first.lambda, settings.initial_step);
    let mut s = Vec::with_capacity(log.len());
    s.push(arc.along(curve, first.segment, first.lambda));
    for k in 1..log.len() {
        let p = project(curve, &y(k), &mut warm, &settings);
        s.push(arc.along(curve, p.segment, p.lambda));
    }
    s
}

/// Per input, the RMS of the second difference (u_k − 2u_{k−1} + u_{k−2})/4 of the
/// applied input over the steps with t ≥ `settle`.
fn input_chatter(log: &Log, settle: f64) -> Vec<f64> {
    let m = log.input_dim;
    let mut sum = vec![0.0; m];
    let mut n = 0usize;
    for k in 2..log.len() {
        if log.time[k] < settle {
            continue;
        }
        let (a, b, c) = (log.input(k), log.input(k - 1), log.input(k - 2));
        for i in 0..m {
            let d = 0.25 * (a[i] - 2.0 * b[i] + c[i]);
            sum[i] += d * d;
        }
        n += 1;
    }
    sum.iter()
        .map(|s| if n > 0 { (s / n as f64).sqrt() } else { f64::NAN })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::analytic::Ellipse;

    /// A log of a two-joint system whose output stays on the unit circle, with the joint
    /// coordinates `q` per step at t = 0, 0.1, 0.2, …
    fn log_of(q: &[[f64; 2]]) -> Log {
        let mut log = Log::with_capacity(q.len(), 4, 2, 2, 0, Vec::new());
        for (k, qk) in q.iter().enumerate() {
            log.time.push(0.1 * k as f64);
            log.state.extend_from_slice(&[qk[0], qk[1], 0.0, 0.0]);
            log.output.extend_from_slice(&[1.0, 0.0]);
        }
        log
    }

    #[test]
    fn the_smallest_margin_is_found_over_joints_steps_and_sides() {
        // Joint 0 in [−1, 1] comes within 0.3 of its upper limit at step 2; joint 1 has
        // only an upper limit, 2.0, and comes within 0.25 of it at step 1 (the minimum).
        let log = log_of(&[[0.0, 0.0], [0.5, 1.75], [0.7, 1.0], [-0.2, 1.75]]);
        let m = min_joint_margin(&log, &[-1.0, f64::NEG_INFINITY], &[1.0, 2.0]).expect("a margin");
        assert_eq!(m.joint, 1);
        assert_eq!(m.limit, LimitSide::Upper);
        assert!((m.margin - 0.25).abs() < 1e-15, "{m:?}");
        // The first step at the minimum, not the later equal one.
        assert!((m.t - 0.1).abs() < 1e-15, "{m:?}");
        // Near the lower limit.
        let log = log_of(&[[0.0, 0.0], [-0.9, 1.0]]);
        let m = min_joint_margin(&log, &[-1.0, -5.0], &[1.0, 5.0]).expect("a margin");
        assert_eq!((m.joint, m.limit), (0, LimitSide::Lower));
        assert!((m.margin - 0.1).abs() < 1e-12, "{m:?}");
    }

    #[test]
    fn a_violated_limit_gives_a_negative_margin_equal_to_the_worst_excess() {
        let log = log_of(&[[0.0, 0.0], [1.2, 0.0], [1.05, -1.5]]);
        let (qmin, qmax) = ([-1.0, -1.4], [1.0, 1.4]);
        let circle = Ellipse::new(
            Vector::<2>::zeros(),
            Vector::<2>::new(1.0, 0.0),
            Vector::<2>::new(0.0, 1.0),
        )
        .expect("circle");
        let settings = MeasureSettings {
            settle_time: 0.0,
            speed_reference: None,
            joint_limits: (&qmin, &qmax),
            length: 2.0 * std::f64::consts::PI,
            step_times: None,
            rate_limits: None,
            closed: true,
        };
        let m = measure(&log, &circle, &settings);
        let margin = m.min_joint_margin.expect("a margin");
        assert_eq!((margin.joint, margin.limit), (0, LimitSide::Upper));
        assert!((margin.margin + 0.2).abs() < 1e-12, "{margin:?}");
        assert!((margin.margin + m.worst_joint_excess).abs() < 1e-15);
        assert_eq!(m.joint_limit_violations, 2);
        // summary.json carries it under `measures`.
        let json = serde_json::to_value(&m).expect("JSON");
        assert_eq!(json["min_joint_margin"]["joint"], 0);
        assert_eq!(json["min_joint_margin"]["limit"], "upper");
        assert!((json["min_joint_margin"]["margin"].as_f64().expect("margin") + 0.2).abs() < 1e-12);
    }

    #[test]
    fn unlimited_joints_and_non_finite_coordinates_give_no_margin() {
        let inf = f64::INFINITY;
        let log = log_of(&[[0.0, 3.0], [1e9, -1e9]]);
        assert_eq!(min_joint_margin(&log, &[-inf, -inf], &[inf, inf]), None);
        assert_eq!(min_joint_margin(&log_of(&[]), &[-1.0, -1.0], &[1.0, 1.0]), None);
        // A NaN coordinate is skipped; the finite steps still count.
        let log = log_of(&[[f64::NAN, 0.5], [0.0, 0.0]]);
        let m = min_joint_margin(&log, &[-1.0, -1.0], &[1.0, 1.0]).expect("a margin");
        assert_eq!(m.joint, 1);
        assert!((m.margin - 0.5).abs() < 1e-15);
    }

    /// A tool going round the unit circle at 0.5 m/s for 1.5 laps, logged without η1
    /// or η2 (a timed tracker): the laps and the speed error come from the measured
    /// projection, across the lap boundary.
    #[test]
    fn a_trackers_laps_and_speed_are_measured_from_its_output() {
        let (dt, speed) = (0.01, 0.5);
        let steps = (1.5 * 2.0 * std::f64::consts::PI / speed / dt) as usize;
        let mut log = Log::with_capacity(steps, 4, 2, 2, 0, Vec::new());
        for k in 0..steps {
            let t = dt * k as f64;
            log.time.push(t);
            log.state.extend_from_slice(&[0.0, 0.0, 0.0, 0.0]);
            log.output
                .extend_from_slice(&[(speed * t).cos(), (speed * t).sin()]);
        }
        let circle = Ellipse::new(
            Vector::<2>::zeros(),
            Vector::<2>::new(1.0, 0.0),
            Vector::<2>::new(0.0, 1.0),
        )
        .expect("circle");
        let length = 2.0 * std::f64::consts::PI;
        let settings = MeasureSettings {
            settle_time: 1.0,
            speed_reference: Some(0.45),
            joint_limits: (&[-1.0, -1.0], &[1.0, 1.0]),
            length,
            step_times: None,
            rate_limits: None,
            closed: true,
        };
        let m = measure(&log, &circle, &settings);
        let expected = speed * log.time[steps - 1] / length;
        assert!(
            (m.laps - expected).abs() < 1e-9,
            "laps {} against {expected}",
            m.laps
        );
        let e = m.speed_error.expect("a speed error");
        assert!((e.rms_after - 0.05).abs() < 1e-6, "speed error {e:?}");
        assert_eq!(m.iterations_mean, None);
    }

    #[test]
    fn rms_of_huge_values_does_not_overflow() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let s = Stats::of(&t, &[1e300, -1e300, 1e300, 1e300], 1.5);
        assert_eq!((s.max, s.max_after), (1e300, 1e300));
        assert!(
            (s.rms / 1e300 - 1.0).abs() < 1e-15 && (s.rms_after / 1e300 - 1.0).abs() < 1e-15,
            "{s:?}"
        );
        // Ordinary values keep the plain formula's digits.
        let s = Stats::of(&t, &[3.0, 4.0, 0.0, 0.0], 0.0);
        assert_eq!(s.rms, (25.0f64 / 4.0).sqrt());
    }
}
