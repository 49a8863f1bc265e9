//! S3 (issue 4): both wrist-limit runs under model error and the thesis's measurement
//! chain follow the self-intersecting spline with steady cross-track RMS below 2 mm and
//! keep the wrist inside its range after convergence; η and ξ agree between the runs
//! while the redundant states differ.

mod common;

use pathfollow::control::redundancy::BiasSettings;
use pathfollow::sim::Log;
use pathfollow::sim::metrics::Measures;

/// A run of a built-in S3 file, with the wrist's preferred range of its bias (4.18).
struct S3Run {
    name: &'static str,
    log: Log,
    measures: Measures,
    wrist: (f64, f64),
}

fn run(name: &'static str) -> S3Run {
    let s = common::scenario(name);
    let BiasSettings::PreferredRanges { ranges } = common::settings(&s).redundancy.bias else {
        panic!("{name}: S3 prefers a wrist range");
    };
    let &(joint, lo, hi) = ranges.first().expect("one range");
    assert_eq!(joint, 3, "the wrist");
    let o = pathfollow::experiment::run(&s, Default::default()).expect(name);
    S3Run {
        name,
        log: o.log,
        measures: o.measures.expect("measures"),
        wrist: (lo, hi),
    }
}

fn report(name: &str, r: &S3Run) {
    let m = &r.measures;
    println!(
        "{name}: cross-track max {:.2} mm, RMS after {:.0} s {:.3} mm (max {:.3} mm); speed error RMS {:.4} m/s; laps {:.2}; \
         saturated {:.1} %; iterations mean {:.1} max {:?}; switches {:?}; damped {}; step median {:.1} µs p99 {:.1} µs",
        m.cross_track.max * 1e3,
        m.settle_time,
        m.cross_track.rms_after * 1e3,
        m.cross_track.max_after * 1e3,
        m.speed_error.map_or(f64::NAN, |s| s.rms_after),
        m.laps,
        m.saturated_fraction * 100.0,
        m.iterations_mean.unwrap_or(f64::NAN),
        m.iterations_max,
        m.segment_switches,
        m.damped_steps,
        m.step_time.map_or(f64::NAN, |t| t.median * 1e6),
        m.step_time.map_or(f64::NAN, |t| t.p99 * 1e6),
    );
}

fn wrist_after(r: &S3Run) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..r.log.len() {
        if r.log.time[k] >= r.measures.settle_time {
            let q4 = r.log.state(k)[3];
            lo = lo.min(q4);
            hi = hi.max(q4);
        }
    }
    (lo, hi)
}

fn check(low: &S3Run, high: &S3Run, steady_rms_bound: f64) {
    for r in [low, high] {
        let range = r.name;
        let rms = r.measures.cross_track.rms_after;
        assert!(
            rms < steady_rms_bound,
            "{range}: steady RMS {:.2} mm ≥ {:.1} mm",
            rms * 1e3,
            steady_rms_bound * 1e3
        );
        let (lo, hi) = wrist_after(r);
        let (a, b) = r.wrist;
        println!(
            "{range}: wrist after convergence {:.1}° … {:.1}° (range {:.0}° … {:.0}°)",
            lo.to_degrees(),
            hi.to_degrees(),
            a.to_degrees(),
            b.to_degrees()
        );
        assert!(
            lo >= a && hi <= b,
            "{range}: wrist left its range after convergence"
        );
        assert!(r.measures.laps > 1.0, "{range}: {} laps", r.measures.laps);
        assert_eq!(r.measures.joint_limit_violations_after, 0);
        // No chattering (thesis, Figure 4.13): the second-difference RMS of every input
        // after convergence stays below 0.5 % duty. The former tuning (ρ/μ = 1000 s⁻²)
        // oscillated at the sampling rate by 3–4 % duty.
        let chatter = &r.measures.input_chatter_after;
        println!("{range}: input chatter after convergence {chatter:.3?} % duty");
        assert!(
            chatter.iter().all(|c| *c < 0.5),
            "{range}: inputs chatter: {chatter:?} % duty"
        );
    }
}

fn both() -> (S3Run, S3Run) {
    let low = run("S3");
    let high = run("S3-high");
    report("S3 wrist 0–45°", &low);
    report("S3 wrist 45–90°", &high);
    (low, high)
}

/// The target: steady RMS below 2 mm in both runs, wrist inside its range after
/// convergence, no joint-limit violation.
#[test]
fn s3_both_wrist_runs_follow_the_spline_under_model_error() {
    let (low, high) = both();
    check(&low, &high, 2e-3);
    // η and ξ behave alike in both runs (they do not depend on the redundant state under
    // the feedback transform), while the redundant state — the wrist — differs.
    let (a, b) = (&low.measures, &high.measures);
    let ratio = a.cross_track.rms_after / b.cross_track.rms_after;
    println!("steady RMS ratio low/high = {ratio:.2}");
    assert!((0.5..2.0).contains(&ratio), "η, ξ responses differ: {ratio}");
    let (low_wrist, high_wrist) = (wrist_after(&low), wrist_after(&high));
    assert!(
        low_wrist.1 < high_wrist.0,
        "the redundant states must differ: {low_wrist:?} vs {high_wrist:?}"
    );
}
