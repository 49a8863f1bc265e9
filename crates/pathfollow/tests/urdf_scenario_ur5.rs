//! The UR5 scenario (issue 7): a UR5 from its URDF on the same kind of closed path.

use pathfollow::scenario::panda::ArmRunOptions;
use pathfollow::scenario::ur5::run;

#[test]
fn ur5_follows_its_path_under_inertial_error_inside_the_joint_limits() {
    let options = ArmRunOptions::default();
    let r = run(options).expect("UR5 run");
    let m = &r.measures;
    let worst_margin = r.joint_margins.iter().fold(f64::INFINITY, |a, b| a.min(*b));
    println!(
        "UR5, inertial error ±{:.0} %: cross-track RMS after {} s = {:.3e} m (max {:.3e} m), laps {:.2}, \
         saturated {:.1} %, q0 {:?}, min joint margin {:.3} rad",
        100.0 * options.inertial_error,
        options.settle_time,
        m.cross_track.rms_after,
        m.cross_track.max_after,
        m.laps,
        100.0 * m.saturated_fraction,
        r.q0,
        worst_margin,
    );
    assert!(
        m.cross_track.rms_after < 1e-3,
        "steady cross-track RMS {} m",
        m.cross_track.rms_after
    );
    assert_eq!(m.joint_limit_violations, 0);
    assert!(m.laps > 0.5, "it must travel along the path: {} laps", m.laps);
}
