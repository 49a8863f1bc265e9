//! The singularity slow-down of the velocity follower (issue 14): `[controller.singularity]`
//! on `UR5-velocity` scales η2_ref by s = clamp(σ_min(J)/slow_below, floor, 1). With
//! slow_below above the arm's σ_min(J) along the whole path the tool slows everywhere, by
//! the factor an SVD of the plant's own J(q) gives, and stays on the path; without the
//! table the scale is 1 at every step.

mod common;

use nalgebra::DMatrix;
use pathfollow::control::slowdown::SingularitySlowdown;
use pathfollow::system::{KinematicsTerms, MechanicalModel};

const SLOW_BELOW: f64 = 0.5; // m/rad: above the UR5's σ_min(J) on its path (0.2–0.3)
const FLOOR: f64 = 0.1;

#[test]
fn the_velocity_follower_slows_by_the_smallest_singular_value_of_j_and_stays_on_the_path() {
    let s = common::edited("UR5-velocity", |spec| {
        spec.controller.as_mut().expect("controller").singularity = Some(SingularitySlowdown {
            slow_below: SLOW_BELOW,
            floor: FLOOR,
        });
    });
    let o = pathfollow::experiment::run(&s, Default::default()).expect("UR5-velocity slowed");
    let m = o.measures.as_ref().expect("measures");
    let slow = m.slowdown.expect("the slow-down measure");
    let scale = o.log.channel("speed_scale").expect("speed_scale");
    // The scale at each step is clamp(σ_min(J(q_k))/slow_below): J of the plant's own q by
    // nalgebra's SVD, not the controller's σ.
    let arm = common::urdf(&s);
    let model = &arm.model;
    let n = model.dof();
    let (mut ws, mut kin) = (model.workspace(), KinematicsTerms::zeros(3, n));
    let mut worst = 0.0f64;
    for k in (0..o.log.len()).step_by(97) {
        model
            .kinematics_terms(&mut ws, &o.log.state(k)[..n], &vec![0.0; n], &mut kin)
            .expect("kinematics");
        let j = DMatrix::from_fn(3, n, |r, c| kin.jacobian[(r, c)]);
        let sigma = j.svd(false, false).singular_values.min();
        let expected = (sigma / SLOW_BELOW).clamp(FLOOR, 1.0);
        worst = worst.max((scale[k] - expected).abs());
    }
    println!(
        "UR5-velocity with slow_below = {SLOW_BELOW}: slowed {:.2} s of {:.2}, lowest scale {:.3}, scale vs \
         SVD of J ≤ {worst:.1e}; cross-track RMS/max after {} s {:.4}/{:.4} mm",
        slow.time_slowed,
        o.log.time.last().copied().unwrap_or(0.0),
        slow.lowest_scale,
        m.settle_time,
        m.cross_track.rms_after * 1e3,
        m.cross_track.max_after * 1e3
    );
    assert!(
        worst < 1e-9,
        "the scale differs from clamp(σ_min(J)/σ_slow) by {worst}"
    );
    assert!(
        slow.lowest_scale < 0.7 && slow.lowest_scale >= FLOOR,
        "{}",
        slow.lowest_scale
    );
    // It slows along the path, not off it: the tool's measured tangential speed follows
    // s · η2_ref (0.1 m/s) after the start, and the cross-track stays under 0.2 mm.
    let eta2 = o.log.channel("eta2").expect("eta2");
    let late: Vec<usize> = (0..o.log.len()).filter(|&k| o.log.time[k] > 3.0).collect();
    let speed_error = late
        .iter()
        .map(|&k| (eta2[k] - 0.1 * scale[k]).abs())
        .fold(0.0, f64::max);
    println!("  |η2 − s·0.1 m/s| after 3 s ≤ {:.2e} m/s", speed_error);
    assert!(
        speed_error < 0.1 * 0.1 * 0.1,
        "η2 is not the scaled reference: {speed_error}"
    );
    assert!(m.cross_track.rms_after < 2e-4, "{}", m.cross_track.rms_after);
    assert_eq!(m.joint_limit_violations, 0);

    let plain =
        pathfollow::experiment::run(&common::scenario("UR5-velocity"), Default::default()).expect("plain");
    let one = plain.log.channel("speed_scale").expect("speed_scale");
    assert!(one.iter().all(|&s| s == 1.0), "no table: never slowed");
}
