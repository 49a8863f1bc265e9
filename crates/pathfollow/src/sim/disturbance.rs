//! Measures of a push (an external force on the tool, [`crate::system::Pushed`]),
//! from a run's log: how far the output strays from the path after the push starts and
//! how long it takes to come back, and, for a trajectory tracker, the same against its
//! own timed reference (channels `yref{j}`).
//!
//! Distances to the path are the global projection of the logged output
//! ([`super::metrics::cross_track_distances`]), independent of any controller. "Back"
//! means within `tolerance` of the path and staying there for `hold` seconds, searched
//! from the end of the push (while the force still acts the tool is not recovered);
//! the recovery time is counted from the start of the push.

use serde::Serialize;

use super::metrics::{MEASURE_SAMPLES, cross_track_distances};
use super::{Controller, Log, SensorConfig, SimConfig, SimError, Simulator};
use crate::path::projection::{WarmStart, global_search, project};
use crate::path::{Curve, FramedPath, Vector};
use crate::system::{MechanicalModel, Plant, PushSettings, Pushed};

/// What counts as recovered.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RecoverySettings {
    /// The distance within which the tool counts as back (m).
    pub tolerance: f64,
    /// How long it must stay within it (s).
    pub hold: f64,
    /// The window before the push over which the distance before it is measured (s).
    pub lookback: f64,
}

impl Default for RecoverySettings {
    /// Within 0.1 mm for 0.2 s; the second before the push as the baseline.
    fn default() -> Self {
        RecoverySettings {
            tolerance: 1e-4,
            hold: 0.2,
            lookback: 1.0,
        }
    }
}

/// How a distance signal responds to a push over [t0, t1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Deviation {
    /// Largest distance over the lookback window before t0 (m): the level the run was
    /// at before the push.
    pub before: f64,
    /// Largest distance from t0 on (m).
    pub max: f64,
    /// When it was largest (s).
    pub max_time: f64,
    /// The distance at the end of the push, the first sample at or after t1 (m).
    pub at_push_end: f64,
    /// Largest distance from t1 on (m): above `at_push_end` when the response keeps
    /// moving away after the force is gone.
    pub max_after_push: f64,
    /// When that was (s).
    pub max_after_push_time: f64,
    /// Seconds from t0 until the distance is within the tolerance and stays there for
    /// the hold time (searched from t1); `None` if that does not happen in the log.
    pub recovery_time: Option<f64>,
}

/// The [`Deviation`] of the signal `distance` sampled at `time` for a push over
/// [`start`, `end`).
pub fn deviation(
    time: &[f64],
    distance: &[f64],
    start: f64,
    end: f64,
    settings: &RecoverySettings,
) -> Deviation {
    let mut d = Deviation {
        before: 0.0,
        max: 0.0,
        max_time: f64::NAN,
        at_push_end: f64::NAN,
        max_after_push: 0.0,
        max_after_push_time: f64::NAN,
        recovery_time: None,
    };
    let mut run_start: Option<f64> = None;
    for (&t, &x) in time.iter().zip(distance) {
        if t < start {
            if t >= start - settings.lookback {
                d.before = d.before.max(x);
            }
            continue;
        }
        if x > d.max || d.max_time.is_nan() {
            d.max = x;
            d.max_time = t;
        }
        if t < end {
            continue;
        }
        if d.at_push_end.is_nan() {
            d.at_push_end = x;
        }
        if x > d.max_after_push || d.max_after_push_time.is_nan() {
            d.max_after_push = x;
            d.max_after_push_time = t;
        }
        if d.recovery_time.is_none() {
            if x <= settings.tolerance {
                let t0 = *run_start.get_or_insert(t);
                if t - t0 >= settings.hold - 1e-9 {
                    d.recovery_time = Some(t0 - start);
                }
            } else {
                run_start = None;
            }
        }
    }
    d
}

/// ‖y − y_ref‖ per step from the output and a tracker's channels `yref0` … `yref{P−1}`;
/// `None` if the log has no such channels.
pub fn reference_distances<const P: usize>(log: &Log) -> Option<Vec<f64>> {
    let first = log.channels.iter().position(|c| c == "yref0")?;
    if (0..P).any(|j| {
        log.channels
            .get(first + j)
            .is_none_or(|c| *c != format!("yref{j}"))
    }) {
        return None;
    }
    Some(
        (0..log.len())
            .map(|k| {
                let (y, r) = (log.output(k), log.report(k));
                (0..P).map(|j| (y[j] - r[first + j]).powi(2)).sum::<f64>().sqrt()
            })
            .collect(),
    )
}

/// The arclength η1 of the logged output's projection on `path` at every step,
/// followed continuously: a global search at the first step, then Algorithm 1
/// warm-started from the previous step's projection (so that on a path that crosses
/// itself the projection stays on the branch the tool travels), unwrapped across the
/// closure of a closed path (it counts laps: η1 grows by L per lap).
pub fn along_path<const P: usize, C: Curve<P>>(log: &Log, path: &FramedPath<P, C>) -> Vec<f64> {
    let (curve, arc) = (path.curve(), path.arclength());
    let (l, closed) = (arc.total(), curve.is_closed());
    let mut warm: Option<WarmStart> = None;
    let mut out: Vec<f64> = Vec::with_capacity(log.len());
    for k in 0..log.len() {
        let y = Vector::<P>::from_column_slice(&log.output(k)[..P]);
        let p = match warm.as_mut() {
            None => {
                let p = global_search(curve, &y, MEASURE_SAMPLES);
                warm = Some(WarmStart::new(p.segment, p.lambda, path.settings().initial_step));
                p
            }
            Some(w) => project(curve, &y, w, path.settings()),
        };
        let mut eta = arc.along(curve, p.segment, p.lambda);
        if let Some(&previous) = out.last() {
            // Back to the laps counted so far, then across the closure if it was crossed.
            let laps = (previous / l).floor();
            eta += laps * l;
            if closed && eta - previous < -0.5 * l {
                eta += l;
            } else if closed && eta - previous > 0.5 * l {
                eta -= l;
            }
        }
        out.push(eta);
    }
    out
}

/// The measures of a push.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PushMeasures {
    /// t0 (s).
    pub start: f64,
    /// t0 + d (s).
    pub end: f64,
    /// The distance from the path.
    pub path: Deviation,
    /// The distance from the controller's own timed reference (trackers only).
    pub reference: Option<Deviation>,
}

/// The measures of `push` in `log` against `curve` (the path in R^P).
pub fn push_measures<const P: usize, C: Curve<P> + ?Sized>(
    log: &Log,
    curve: &C,
    push: &PushSettings,
    settings: &RecoverySettings,
) -> PushMeasures {
    let (start, end) = (push.start, push.end());
    let path = deviation(
        &log.time,
        &cross_track_distances(log, curve),
        start,
        end,
        settings,
    );
    let reference = reference_distances::<P>(log).map(|d| deviation(&log.time, &d, start, end, settings));
    PushMeasures {
        start,
        end,
        path,
        reference,
    }
}

/// Runs `controller` for `duration` seconds on `plant` pushed by `push`, from the plant
/// state `x0` (the clock is appended): the same loop as [`Simulator::run`], for any
/// controller, so that a push is compared across controllers on one plant.
pub fn run_pushed<M: MechanicalModel, C: Controller>(
    plant: Plant<M>,
    push: &PushSettings,
    sensors: SensorConfig,
    config: SimConfig,
    controller: &mut C,
    x0: &[f64],
    duration: f64,
) -> Result<Log, SimError> {
    let invalid = |e: crate::system::SystemError| SimError::InvalidConfig {
        name: "push",
        reason: e.to_string(),
    };
    let pushed = Pushed::new(plant, push.clone()).map_err(invalid)?;
    let x0 = pushed.initial_state(x0).map_err(invalid)?;
    Simulator::new(pushed, sensors, config)?.run(controller, &x0, duration)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recovery_waits_for_the_hold_after_the_push() {
        // 1 ms samples; the push acts on [1, 1.2); the distance is 5 mm until 1.5 s,
        // dips under the tolerance at 1.5–1.6 s (too short), and stays under from 1.7 s.
        let time: Vec<f64> = (0..3000).map(|k| k as f64 * 1e-3).collect();
        let distance: Vec<f64> = time
            .iter()
            .map(|&t| {
                if t < 1.0 {
                    2e-5
                } else if (1.5..1.6).contains(&t) || t >= 1.7 {
                    5e-5
                } else if t < 1.25 {
                    5e-3 * (t - 1.0) / 0.25
                } else {
                    5e-3
                }
            })
            .collect();
        let d = deviation(&time, &distance, 1.0, 1.2, &RecoverySettings::default());
        assert_eq!(d.before, 2e-5);
        assert!(
            (d.max - 5e-3).abs() < 1e-12 && (d.max_time - 1.25).abs() < 1e-9,
            "{d:?}"
        );
        assert!((d.at_push_end - 4e-3).abs() < 1e-9, "{d:?}");
        assert!((d.max_after_push_time - 1.25).abs() < 1e-9);
        let r = d.recovery_time.expect("recovered");
        assert!((r - 0.7).abs() < 1e-9, "recovery {r}");
        // A log that ends before the hold is over does not count.
        let d = deviation(
            &time[..1850],
            &distance[..1850],
            1.0,
            1.2,
            &RecoverySettings::default(),
        );
        assert_eq!(d.recovery_time, None);
    }
}
