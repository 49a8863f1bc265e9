//! S8 (thesis Example 6): the S7 arm and path on a car-like base, l = 1 m, steering ±60°.

use pathfollow::path::TubeMap;
use pathfollow::scenario::s7::{self, MobileOptions};
use pathfollow::scenario::s8;
use pathfollow::system::params::DEG;

#[test]
fn the_car_keeps_its_steering_within_limits_and_reverses() {
    let duration = s7::path().expect("path").length() / s7::SPEED + 3.0;
    for model_error in [false, true] {
        let r = s8::run(MobileOptions {
            duration,
            model_error,
            ..Default::default()
        })
        .expect("S8");
        let m = &r.measures;
        println!(
            "S8 (model error {model_error}): cross-track RMS after {:.0} s = {:.3} mm (max {:.1} mm), laps {:.2}, steering max {:.2}°, steps at a steering stop {} of {}, reversals {} at {:?}",
            m.settle_time,
            m.cross_track.rms_after * 1e3,
            m.cross_track.max_after * 1e3,
            m.laps,
            r.mobile.steering_max / DEG,
            r.mobile.steering_saturated_steps,
            r.log.len(),
            r.mobile.reversals,
            r.mobile.reversal_points.iter().take(6).collect::<Vec<_>>()
        );
        assert!(
            r.mobile.steering_max <= 60.0 * DEG + 1e-3,
            "steering {}",
            r.mobile.steering_max
        );
        assert!(r.mobile.reversals > 0, "the car must reverse at some point");
        assert!(m.laps > 0.8, "laps {}", m.laps);
    }
}
