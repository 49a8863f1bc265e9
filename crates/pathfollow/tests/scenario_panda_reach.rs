//! Issue 14's singularity slow-down on the torque Panda (`Panda-reach`): at 0.3 m/s on an
//! ellipse whose far end lies at the edge of the arm's reach (σ_min(J) → 0.0066 m/rad),
//! the speed reference is scaled by s = clamp(σ_min(J)/0.1, 0.1, 1). The tool slows
//! through the far end, never more than 1 mm off the path, no torque at its bound, and
//! regains its speed after each pass; the same run without the slow-down clamps the
//! shoulder's torque and strays further.

mod common;

use pathfollow::experiment::Outcome;
use pathfollow::system::MechanicalModel;

/// The run's inputs at their bounds after the start transient (t > 0.5 s), in steps.
fn clamped_steps(o: &Outcome, u_max: &[f64]) -> usize {
    let log = &o.log;
    (0..log.len())
        .filter(|&k| log.time[k] > 0.5)
        .filter(|&k| {
            log.command(k)
                .iter()
                .zip(u_max)
                .any(|(c, hi)| c.abs() >= hi - 1e-9)
        })
        .count()
}

#[test]
fn panda_reach_is_panda_on_another_path() {
    let (reach, panda) = (common::scenario("Panda-reach"), common::scenario("Panda"));
    let (a, b) = (&reach.spec, &panda.spec);
    assert_eq!(a.robot, b.robot, "[robot]");
    assert_eq!(a.plant, b.plant, "[plant]");
    assert_eq!(a.simulation, b.simulation, "[simulation]");
    let (ca, cb) = (
        a.controller.as_ref().expect("controller"),
        b.controller.as_ref().expect("controller"),
    );
    assert_eq!(ca.transversal, cb.transversal, "[controller.transversal]");
    assert_eq!(ca.redundancy, cb.redundancy, "[controller.redundancy]");
    assert!(ca.singularity.is_some() && cb.singularity.is_none());
}

#[test]
fn near_the_edge_of_its_reach_the_panda_slows_stays_on_the_path_and_regains_its_speed() {
    let s = common::scenario("Panda-reach");
    let u_max = common::urdf(&s).model.limits().u_max.clone();
    let speed = 0.3;
    let o = pathfollow::experiment::run(&s, Default::default()).expect("Panda-reach");
    let m = o.measures.as_ref().expect("measures");
    let slow = m.slowdown.expect("the slow-down measure");
    let clamped = clamped_steps(&o, &u_max);
    println!(
        "Panda-reach: cross-track RMS/max after {} s = {:.4}/{:.4} mm, slowed {:.2} s, lowest scale {:.3} at \
         t = {:.2} s, inputs at a bound after 0.5 s: {clamped} steps, laps {:.2}",
        m.settle_time,
        m.cross_track.rms_after * 1e3,
        m.cross_track.max_after * 1e3,
        slow.time_slowed,
        slow.lowest_scale,
        slow.lowest_at,
        m.laps
    );
    // It slows, by the floor's order, and keeps going.
    assert!(slow.time_slowed > 0.5, "slowed {} s", slow.time_slowed);
    assert!(slow.lowest_scale <= 0.2, "lowest scale {}", slow.lowest_scale);
    assert!(
        m.laps > 1.5,
        "it must pass the far end more than once: {} laps",
        m.laps
    );
    // Never more than 1 mm off the path (true distance, after the approach).
    assert!(
        m.cross_track.max_after < 1e-3,
        "{} m off",
        m.cross_track.max_after
    );
    assert_eq!(m.joint_limit_violations, 0);
    assert_eq!(clamped, 0, "torques at their bounds");
    // The plant's tool speed, from its true output: |y(t_{k+1}) − y(t_k)| / T.
    let t = &o.log.time;
    let tool_speed: Vec<f64> = (0..t.len() - 1)
        .map(|k| {
            let (a, b) = (o.log.output(k), o.log.output(k + 1));
            a.iter().zip(b).map(|(x, y)| (y - x).powi(2)).sum::<f64>().sqrt() / (t[k + 1] - t[k])
        })
        .collect();
    let scale = o.log.channel("speed_scale").expect("speed_scale");
    // It slows: at the lowest scale the tool moves at less than half the reference.
    let lowest = (0..tool_speed.len())
        .min_by(|&i, &j| scale[i].total_cmp(&scale[j]))
        .expect("steps");
    println!(
        "  tool speed at the lowest scale (t = {:.2} s): {:.4} m/s",
        t[lowest], tool_speed[lowest]
    );
    assert!(tool_speed[lowest] < 0.5 * speed, "{} m/s", tool_speed[lowest]);
    // It regains its speed: within 1 s of the scale's return to 1 after each slowed
    // stretch the tool moves within 5 % of the reference again.
    let mut checked = 0;
    for k in 1..tool_speed.len() {
        if scale[k - 1] < 1.0 && scale[k] == 1.0 {
            let window: Vec<usize> = (k..tool_speed.len())
                .take_while(|&j| t[j] <= t[k] + 1.0)
                .collect();
            let last = *window.last().expect("a sample");
            if t[last] < t[k] + 1.0 - 1e-3 {
                continue; // the run ends within the second
            }
            let back = window
                .iter()
                .find(|&&j| (tool_speed[j] - speed).abs() < 0.05 * speed);
            let j = *back.unwrap_or_else(|| {
                panic!(
                    "after the slowed stretch ending at t = {:.2} s the tool stays off 0.3 m/s ({:.3} after 1 s)",
                    t[k], tool_speed[last]
                )
            });
            println!(
                "  back to speed ({:.4} m/s) {:.3} s after the scale returned to 1 at t = {:.2} s",
                tool_speed[j],
                t[j] - t[k],
                t[k]
            );
            checked += 1;
        }
    }
    assert!(checked >= 1, "no slowed stretch ended inside the run");
}

#[test]
fn without_the_slow_down_the_shoulder_torque_clamps_and_the_tool_strays_further() {
    let with = common::scenario("Panda-reach");
    let without = common::edited("Panda-reach", |spec| {
        spec.controller.as_mut().expect("controller").singularity = None;
    });
    let u_max = common::urdf(&with).model.limits().u_max.clone();
    let (a, b) = (
        pathfollow::experiment::run(&with, Default::default()).expect("with"),
        pathfollow::experiment::run(&without, Default::default()).expect("without"),
    );
    let (ma, mb) = (a.measures.as_ref().expect("m"), b.measures.as_ref().expect("m"));
    let (ca, cb) = (clamped_steps(&a, &u_max), clamped_steps(&b, &u_max));
    println!(
        "with the slow-down: max {:.4} mm, {ca} clamped steps; without: max {:.4} mm, {cb} clamped steps, \
         slowed {:?}",
        ma.cross_track.max_after * 1e3,
        mb.cross_track.max_after * 1e3,
        mb.slowdown.map(|s| s.time_slowed)
    );
    assert_eq!(mb.slowdown.map(|s| s.time_slowed), Some(0.0));
    assert!(cb > 100, "without the slow-down the torques clamp: {cb} steps");
    assert!(
        mb.cross_track.max_after > 1.5 * ma.cross_track.max_after,
        "without {} vs with {}",
        mb.cross_track.max_after,
        ma.cross_track.max_after
    );
}
