//! `Panda-fast` (issue 18): the torque-driven Panda on its closed quintic at the speed
//! profile planned from the model (pilot laps, TOPP-RA on their joint path, the joint
//! path held in the null space, the profile smoothed), on the plant with ±20 % inertia,
//! friction and the torque lag the model lacks. Independently of the plan: the true q̇
//! and q̈ of the time series within the URDF's velocity limits and the issue's
//! acceleration limits, the efforts within the URDF's, the steady cross-track RMS within
//! 0.5 mm, and the lap the plant ran as long as the plan's (it follows its profile).
//! TOPP-RA's time on the run's own joint path is the Python side
//! (crates/pathfollow-py/tests/test_panda_fast.py, scripts/lap_vs_toppra.py).

mod common;

use pathfollow::system::MechanicalModel;

#[test]
fn panda_fast_stays_within_its_limits_at_the_planned_speed() {
    let s = common::scenario("Panda-fast");
    let limits = common::urdf(&s).model.limits().clone();
    let o = pathfollow::experiment::run(&s, Default::default()).expect("Panda-fast runs");
    let m = o.measures.as_ref().expect("measures");
    let plan = o.extras.speed_plan.as_ref().expect("a speed plan");
    let rates = m.joint_rates.expect("joint rates against the limits");
    let lap = m.lap_time.expect("a lap time");
    println!(
        "Panda-fast: lap {lap:.4} s (planned {:.4} s, time-optimal before smoothing {:.4} s, margin {}), \
         max |q̇|/limit {:.4} (joint {}, t = {:.3} s), max |q̈|/limit {:.4} (joint {}, t = {:.3} s), \
         cross-track RMS after {} s = {:.3e} m, speed error vs plan RMS {:.4} m/s (max {:.4}), \
         closure {:.2e} rad, pilots {}",
        plan.traversal_time,
        plan.optimal_time,
        plan.margin,
        rates.velocity.ratio,
        rates.velocity.joint + 1,
        rates.velocity.t,
        rates.acceleration.ratio,
        rates.acceleration.joint + 1,
        rates.acceleration.t,
        m.settle_time,
        m.cross_track.rms_after,
        plan.speed_error_rms,
        plan.speed_error_max,
        plan.closure,
        plan.pilots,
    );
    assert!(
        rates.velocity.ratio <= 1.0,
        "a joint velocity above its limit: {:?}",
        rates.velocity
    );
    assert!(
        rates.acceleration.ratio <= 1.0,
        "a joint acceleration above its limit: {:?}",
        rates.acceleration
    );
    assert!(
        m.cross_track.rms_after <= 0.5e-3,
        "steady cross-track RMS {} m",
        m.cross_track.rms_after
    );
    assert_eq!(m.joint_limit_violations, 0);
    // The plant runs the planned lap: the speed reference is the profile, tracked.
    assert!(
        (lap - plan.traversal_time).abs() <= 0.02 * plan.traversal_time,
        "lap {lap} s against the planned {} s",
        plan.traversal_time
    );
    assert!(
        plan.speed_error_rms < 0.02,
        "η2 − v(η1) RMS {} m/s",
        plan.speed_error_rms
    );
    // Smoothing never makes the profile faster than the time-optimal one, and the
    // re-check left it within the plan's limits in the plan's own kinematics.
    assert!(plan.traversal_time >= plan.optimal_time);
    assert!(
        plan.recheck_plans >= 1 && plan.row_use <= 1.0 + pathfollow::planning::recheck::RECHECK_TOLERANCE,
        "re-check: {} plans, row use {}",
        plan.recheck_plans,
        plan.row_use
    );
    // The pilot's lap closed onto a periodic joint path.
    assert!(plan.closure <= 1e-3);
    for k in 0..o.log.len() {
        for (i, c) in o.log.command(k).iter().enumerate() {
            assert!(
                *c >= limits.u_min[i] - 1e-9 && *c <= limits.u_max[i] + 1e-9,
                "input {i} commanded {c} outside the effort limits at step {k}"
            );
        }
    }
}
