//! S8 (thesis Example 6): the S7 arm and path on a car-like base, l = 1 m, steering ±60°.
//!
//! Nominal: the end-effector follows within 1 mm with the steering inside ±60°. With the
//! arm's model error, the lagging base and odometry noise the car reverses while the
//! end-effector moves on, as the thesis reports; the cross-track error of that run is
//! printed but not asserted: it depends on the noise draw, and so does the progress (see the S8 notes in
//! `pathfollow::scenario::s8`).

use pathfollow::path::TubeMap;
use pathfollow::scenario::s7::{self, MobileOptions, MobileRun};
use pathfollow::scenario::s8;
use pathfollow::system::params::DEG;

fn print(label: &str, r: &MobileRun) {
    let m = &r.measures;
    println!(
        "S8 {label}: cross-track RMS after {:.0} s = {:.3} mm (max {:.1} mm), laps {:.2}, steering max {:.2}°, steps at a steering stop {} of {}, reversals {} at {:?}, input chatter {:.3?}",
        m.settle_time,
        m.cross_track.rms_after * 1e3,
        m.cross_track.max_after * 1e3,
        m.laps,
        r.mobile.steering_max / DEG,
        r.mobile.steering_saturated_steps,
        r.log.len(),
        r.mobile.reversals,
        r.mobile.reversal_points.iter().take(6).collect::<Vec<_>>(),
        m.input_chatter_after,
    );
}

#[test]
fn the_car_follows_with_its_steering_within_limits_and_reverses_with_a_real_base() {
    let duration = s7::path().expect("path").length() / s7::SPEED + 3.0;
    let nominal = s8::run(MobileOptions {
        duration,
        ..Default::default()
    })
    .expect("S8 nominal");
    print("nominal", &nominal);
    let real = s8::run(MobileOptions {
        duration,
        model_error: true,
        ..Default::default()
    })
    .expect("S8 with model error");
    print("model error, base lag 50 ms, odometry noise", &real);
    for r in [&nominal, &real] {
        assert!(
            r.mobile.steering_max <= 60.0 * DEG + 1e-3,
            "steering {}",
            r.mobile.steering_max
        );
    }
    let m = &nominal.measures;
    assert!(m.laps > 0.95, "laps {}", m.laps);
    assert!(m.cross_track.rms_after < 1e-3, "RMS {}", m.cross_track.rms_after);
    assert!(
        m.input_chatter_after.iter().all(|c| *c < 0.5),
        "chatter {:?}",
        m.input_chatter_after
    );
    assert!(real.mobile.reversals > 0, "the car must reverse at some point");
}
