//! The URDF-arm scenarios (issues 7, 14) from their built-in files: the torque-driven
//! Panda, UR5 and Kinova (±20 % inertia, a 1 ms torque lag and joint friction the model
//! lacks) within 0.05 / 0.1 / 0.1 mm steady cross-track RMS, torques inside the URDF's
//! effort limits without clamping; the voltage-driven Panda and UR5 below 1 mm; all
//! inside every joint limit, without chattering.

mod common;

use pathfollow::scenario::spec::PlantSpec;
use pathfollow::system::MechanicalModel;

/// Runs the built-in `name` with the plant's alternating inertial error `error` and
/// checks it.
fn follows(name: &str, error: f64, rms_bound: f64) {
    let s = common::edited(name, |spec| {
        if let Some(PlantSpec::Explicit { scaling, .. }) = spec.plant.as_mut() {
            scaling.alternating_error = Some(error);
        }
    });
    let limits = common::urdf(&s).model.limits().clone();
    let o = pathfollow::experiment::run(&s, Default::default()).expect(name);
    let m = o.measures.as_ref().expect("measures");
    let n = limits.q_min.len();
    let mut margins = vec![f64::INFINITY; n];
    let mut at = vec![0.0; n];
    for k in 0..o.log.len() {
        limits.joint_margins(&o.log.state(k)[..n], &mut at);
        for (m, v) in margins.iter_mut().zip(&at) {
            *m = m.min(*v);
        }
    }
    let worst_margin = margins.iter().fold(f64::INFINITY, |a, b| a.min(*b));
    // The summary's smallest joint-limit margin is the same figure.
    let reported = m.min_joint_margin.expect("a margin");
    assert_eq!(reported.margin, worst_margin, "{name}: the measure");
    println!(
        "{name}, inertial error {:+.0} %: cross-track RMS after {} s = {:.3e} m (max {:.3e} m), laps {:.2}, \
         saturated {:.1} %, joint margins {:?} (min {:.3} rad), step {:.1} µs median",
        100.0 * error,
        m.settle_time,
        m.cross_track.rms_after,
        m.cross_track.max_after,
        m.laps,
        100.0 * m.saturated_fraction,
        margins
            .iter()
            .map(|v| (v * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>(),
        worst_margin,
        m.step_time.map_or(f64::NAN, |t| t.median * 1e6),
    );
    assert!(
        m.cross_track.rms_after < rms_bound,
        "{name}: steady cross-track RMS {} m ≥ {rms_bound} m",
        m.cross_track.rms_after
    );
    // The commanded inputs (before any clamp) stay inside the bounds: for the torque
    // arms, the URDF's effort limits.
    for k in 0..o.log.len() {
        for (i, c) in o.log.command(k).iter().enumerate() {
            assert!(
                *c >= limits.u_min[i] - 1e-9 && *c <= limits.u_max[i] + 1e-9,
                "{name}: input {i} commanded {c} outside [{}, {}] at step {k}",
                limits.u_min[i],
                limits.u_max[i]
            );
        }
    }
    assert_eq!(m.joint_limit_violations, 0, "joint limits violated");
    assert!(worst_margin > 0.0);
    assert!(m.laps > 0.5, "it must travel along the path: {} laps", m.laps);
    // No chattering: the second-difference RMS of every input stays below 0.5 % of its
    // bound (ρ/μ = 2000 s⁻² chattered by up to 1 V of 17 V at the 2 ms hold).
    for (i, (c, u)) in m.input_chatter_after.iter().zip(&limits.u_max).enumerate() {
        assert!(*c < 0.005 * u, "{name}: input {i} chatters: {c} of {u}");
    }
    println!("input chatter after convergence {:?}", m.input_chatter_after);
}

#[test]
fn the_torque_driven_panda_follows_within_50_um_under_its_model_error() {
    for error in [0.2, -0.2] {
        follows("Panda", error, 0.05e-3);
    }
}

#[test]
fn the_torque_driven_ur5_and_kinova_follow_within_100_um() {
    follows("UR5", 0.2, 0.1e-3);
    follows("Kinova", 0.2, 0.1e-3);
}

#[test]
fn the_voltage_driven_panda_and_ur5_follow_within_1_mm() {
    for error in [0.2, -0.2] {
        follows("Panda-voltage", error, 1e-3);
    }
    follows("UR5-voltage", 0.2, 1e-3);
}
