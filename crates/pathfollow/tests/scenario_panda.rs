//! The Panda scenario (issue 7): steady cross-track RMS below 1 mm under ±20 % inertial
//! error, inside every joint limit from the URDF.

use pathfollow::scenario::panda::{self, ArmRunOptions, run};
use pathfollow::system::MechanicalModel;

#[test]
fn panda_follows_its_path_under_inertial_error_inside_the_joint_limits() {
    for error in [0.2, -0.2] {
        let options = ArmRunOptions {
            inertial_error: error,
            ..ArmRunOptions::default()
        };
        let r = run(options).expect("Panda run");
        let m = &r.measures;
        let worst_margin = r.joint_margins.iter().fold(f64::INFINITY, |a, b| a.min(*b));
        println!(
            "Panda, inertial error {:+.0} %: cross-track RMS after {} s = {:.3e} m (max {:.3e} m), laps {:.2}, \
             saturated {:.1} %, joint margins {:?} (min {:.3} rad), step {:.1} µs median",
            100.0 * error,
            options.settle_time,
            m.cross_track.rms_after,
            m.cross_track.max_after,
            m.laps,
            100.0 * m.saturated_fraction,
            r.joint_margins
                .iter()
                .map(|v| (v * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>(),
            worst_margin,
            m.step_time.map_or(f64::NAN, |t| t.median * 1e6),
        );
        assert!(
            m.cross_track.rms_after < 1e-3,
            "steady cross-track RMS {} m",
            m.cross_track.rms_after
        );
        assert_eq!(m.joint_limit_violations, 0, "joint limits violated");
        assert!(worst_margin > 0.0);
        assert!(m.laps > 0.5, "it must travel along the path: {} laps", m.laps);
        // No chattering: the second-difference RMS of every input stays below 0.5 % of
        // its bound (ρ/μ = 2000 s⁻² chattered by up to 1 V of 17 V at the 2 ms hold).
        let arm = panda::arm().expect("Panda");
        let u_max = &arm.model.limits().u_max;
        for (i, (c, u)) in m.input_chatter_after.iter().zip(u_max).enumerate() {
            assert!(*c < 0.005 * u, "input {i} chatters: {c} V of {u} V");
        }
        println!("input chatter after convergence {:?} V", m.input_chatter_after);
    }
}
