//! S9 (thesis §5.3): the waist prefers 90° in one run and 160° in the other; after
//! convergence it stays within 10° of that angle and the base takes another route.

mod common;

use pathfollow::control::redundancy::BiasSettings;
use pathfollow::system::params::DEG;

#[test]
fn the_waist_keeps_its_preferred_angle_and_the_base_changes_route() {
    let duration = common::laps(&common::scenario("S9-90"), 1.0);
    let mut runs = Vec::new();
    for name in ["S9-90", "S9-160"] {
        let BiasSettings::PreferredRanges { ranges } =
            common::settings(&common::scenario(name)).redundancy.bias
        else {
            panic!("{name} prefers a waist range");
        };
        let w = 0.5 * (ranges[0].1 + ranges[0].2);
        for model_error in [false, true] {
            let set_duration = |spec: &mut pathfollow::scenario::spec::ScenarioSpec| {
                spec.simulation.as_mut().expect("simulation").duration = duration;
            };
            let s = if model_error {
                common::with_errors_of(name, "S7-error", set_duration)
            } else {
                common::edited(name, set_duration)
            };
            let r = common::mobile_run(&s);
            let m = &r.mobile;
            println!(
                "S9 waist {:.0}° (model error {model_error}): cross-track RMS after {:.0} s = {:.4} mm, waist within 10° {:.1} % of the time, median |q1 − pref| {:.2}°, max {:.2}°",
                w / DEG,
                r.measures.settle_time,
                r.measures.cross_track.rms_after * 1e3,
                100.0 * m.waist_within_10deg,
                m.waist_median_deviation / DEG,
                m.waist_max_deviation / DEG
            );
            assert!(r.measures.laps > 0.95);
            let target = if model_error { 5e-3 } else { 1e-3 };
            assert!(
                r.measures.cross_track.rms_after < target,
                "RMS {}",
                r.measures.cross_track.rms_after
            );
            assert!(
                m.waist_within_10deg > 0.95,
                "waist within 10° only {}",
                m.waist_within_10deg
            );
            if !model_error {
                runs.push(r);
            }
        }
    }
    // Route: the mean distance between the two bases at equal times after convergence.
    let (a, b) = (&runs[0], &runs[1]);
    let l = common::mobile_cpm(&common::scenario("S9-90")).layout();
    let (mut sum, mut count) = (0.0, 0usize);
    for k in 0..a.log.len().min(b.log.len()) {
        if a.log.time[k] < a.measures.settle_time {
            continue;
        }
        let (xa, xb) = (a.log.state(k), b.log.state(k));
        let dx = xa[l.base()] - xb[l.base()];
        let dy = xa[l.base() + 1] - xb[l.base() + 1];
        sum += (dx * dx + dy * dy).sqrt();
        count += 1;
    }
    let mean = sum / count as f64;
    println!("S9: mean distance between the base routes (90° vs 160°) = {mean:.3} m");
    assert!(mean > 0.2, "the base should take another route: {mean} m");
}
