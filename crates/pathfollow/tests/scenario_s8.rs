//! S8 (thesis Example 6): the S7 arm and path on a car-like base, l = 1 m, steering ±60°.
//!
//! The car starts facing against the path, backs while the end-effector moves forward
//! and then reverses to drive on (the manoeuvre the thesis reports). Nominal: the
//! end-effector follows within 1 mm, the steering stays inside ±60° and no arm joint
//! passes its limit. With the arm's model error, the lagging base and odometry noise:
//! within 5 mm over two laps, and for other noise seeds too (the S8 file says why the
//! arm faces ahead from the rear axle).

mod common;

use common::MobileRun;
use pathfollow::scenario::builtin;
use pathfollow::scenario::load;
use pathfollow::sim::Log;
use pathfollow::system::params::DEG;

fn print(label: &str, r: &MobileRun) {
    let m = &r.measures;
    println!(
        "S8 {label}: cross-track RMS after {:.0} s = {:.3} mm (max {:.1} mm), laps {:.2}, steering max {:.2}°, steps at a steering stop {} of {}, reversals {} at t = {:.1?} s, backing {:.1} s, input chatter {:.3?}",
        m.settle_time,
        m.cross_track.rms_after * 1e3,
        m.cross_track.max_after * 1e3,
        m.laps,
        r.mobile.steering_max / DEG,
        r.mobile.steering_saturated_steps,
        r.log.len(),
        r.mobile.reversals,
        r.mobile.reversal_times,
        r.mobile.backing_time,
        m.input_chatter_after,
    );
}

/// The largest excess of an arm joint over its limits (rad) in the run; 0 inside.
fn arm_limit_excess(log: &Log) -> f64 {
    let sys = common::mobile_cpm(&common::scenario("S8"));
    let (lo, hi) = (&sys.limits().q_min, &sys.limits().q_max);
    let dof = sys.layout().dof;
    (0..log.len())
        .flat_map(|k| {
            let x = log.state(k);
            (0..dof).map(move |i| (lo[i] - x[i]).max(x[i] - hi[i]).max(0.0))
        })
        .fold(0.0, f64::max)
}

fn one_lap() -> f64 {
    common::laps(&common::scenario("S8"), 1.0)
}

/// The built-in `name` over `duration` seconds.
fn s8_run(name: &str, duration: f64) -> MobileRun {
    common::mobile_run(&common::edited(name, |spec| {
        spec.simulation.as_mut().expect("simulation").duration = duration;
    }))
}

/// What every S8 run must show: `laps` laps at most `rms` steady cross-track RMS, the
/// steering inside ±60°, no arm joint past its limit, and the car reversing while the
/// end-effector moves forward.
fn assert_follows(r: &MobileRun, laps: f64, rms: f64) {
    let m = &r.measures;
    assert!(m.laps > laps - 0.05, "laps {}", m.laps);
    assert!(m.cross_track.rms_after < rms, "RMS {}", m.cross_track.rms_after);
    let steering = r.mobile.steering_max;
    assert!(steering <= 60f64.to_radians() + 1e-12, "steering {steering}");
    let excess = arm_limit_excess(&r.log);
    assert!(excess == 0.0, "an arm joint passes its limit by {excess} rad");
    assert!(r.mobile.reversals > 0, "the car must reverse");
}

#[test]
fn the_car_backs_then_reverses_and_follows_within_its_steering_limits() {
    let nominal = s8_run("S8", one_lap());
    print("nominal", &nominal);
    assert_follows(&nominal, 1.0, 1e-3);
    let chatter = &nominal.measures.input_chatter_after;
    assert!(chatter.iter().all(|c| *c < 0.5), "chatter {chatter:?}");
    // The car faces against the path: it backs while the tool moves forward, then turns
    // to drive forwards.
    let backing = nominal.mobile.backing_time;
    assert!(backing > 2.0, "backing {backing} s");
}

#[test]
fn with_model_error_and_a_real_base_the_car_follows_within_5_mm_for_two_laps() {
    let real = s8_run("S8-error", 2.0 * one_lap());
    print("model error, base lag 50 ms, odometry noise, two laps", &real);
    assert_follows(&real, 2.0, 5e-3);
}

/// The S8-error file with other odometry-noise seeds: the result does not hang on one
/// draw (it did with the arm facing right from the front axle).
#[test]
fn with_model_error_other_noise_seeds_follow_within_5_mm() {
    let text = builtin::find("S8-error").expect("S8-error").text;
    assert!(text.contains("seed = 7\n"));
    let results: Vec<(u64, f64, f64)> = std::thread::scope(|scope| {
        let handles: Vec<_> = [1u64, 2, 3, 4]
            .into_iter()
            .map(|seed| {
                let text = text.replacen("seed = 7\n", &format!("seed = {seed}\n"), 1);
                scope.spawn(move || {
                    let s = load::parse("s8-error.toml", &text, None)
                        .expect("parse")
                        .edited(|spec| spec.simulation.as_mut().expect("simulation").duration = one_lap())
                        .expect("edited");
                    let o = pathfollow::experiment::run(&s, Default::default()).expect("run");
                    let m = o.measures.expect("measures");
                    (seed, m.cross_track.rms_after, m.laps)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().expect("thread")).collect()
    });
    for (seed, rms, laps) in results {
        println!(
            "S8-error seed {seed}: steady RMS {:.3} mm, laps {laps:.2}",
            rms * 1e3
        );
        assert!(laps > 0.95, "seed {seed}: laps {laps}");
        assert!(rms < 5e-3, "seed {seed}: RMS {rms}");
    }
}
