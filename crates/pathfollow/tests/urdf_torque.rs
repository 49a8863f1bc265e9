//! Torque-driven arms (issue 14): the internal (redundant) motion is damped by the
//! redundancy resolution — the kinetic metric W = AᵀM⁻¹A with the rate term −dA⁻¹Mq̇ —
//! while the outputs stay on the path; without the rate term it is not.
//!
//! The witness: the perfect torque-driven Panda held at a point of its path (speed
//! reference 0) in the ideal continuous loop, started with a velocity in the null space of
//! J (the output does not move, the joints do). Its kinetic energy ½q̇ᵀMq̇ is all internal;
//! the module docs of `control::redundancy` predict it decays as e^{−2dt} but for the
//! spring (4.18) and the coupling terms.

mod common;

use nalgebra::DVector;
use pathfollow::control::continuous::simulate_continuous;
use pathfollow::control::outer::{SpeedProfile, TangentialLaw};
use pathfollow::control::redundancy::DampingSettings;
use pathfollow::control::{ControllerSettings, PathFollower};
use pathfollow::path::Curve;
use pathfollow::system::ik::start_configuration;
use pathfollow::system::uncertainty::Plant;
use pathfollow::system::{DynamicsTerms, KinematicsTerms, MechanicalModel};

/// The kinetic energy at each sample and the time the internal velocity took to fall by
/// 1/e (the energy by e^{−2}), or None if it did not within the run.
fn decay(damping: DampingSettings) -> (Vec<(f64, f64)>, Option<f64>, f64) {
    // (returns the energy series, the time constant and the largest distance from the path)
    let scenario = common::scenario("Panda");
    let model = common::urdf(&scenario).model;
    let path = common::path3(&scenario);
    let mut settings: ControllerSettings = common::settings(&scenario);
    settings.tangential = TangentialLaw::speed_pi_double_pole(30.0, SpeedProfile::Constant { speed: 0.0 });
    settings.redundancy.damping = damping;
    settings.saturate = false;
    let y0 = path.curve().point(0, 0.0);
    let q0 = start_configuration(
        &model,
        y0.as_slice(),
        &common::urdf(&scenario).mid_configuration(),
    )
    .expect("IK");
    // A joint velocity in the null space of J: the output does not move.
    let n = model.dof();
    let mut ws = model.workspace();
    let mut kin = KinematicsTerms::zeros(3, n);
    model
        .kinematics_terms(&mut ws, &q0, &vec![0.0; n], &mut kin)
        .expect("J");
    let j = &kin.jacobian;
    let pinv = j.transpose() * (j * j.transpose()).try_inverse().expect("regular J");
    let raw = DVector::from_fn(n, |i, _| [0.3, -0.2, 0.5, 0.1, -0.4, 0.6, -0.3][i]);
    let qd0 = &raw - &pinv * (j * &raw);
    let scale = 0.3 / qd0.norm();
    let qd0 = qd0 * scale;
    let limits = model.limits().clone();
    let mut controller = PathFollower::new(
        pathfollow::system::EulerLagrange::new(model.clone()),
        path,
        &settings,
        &limits,
        n,
    )
    .expect("controller");
    let plant = Plant::perfect(model.clone());
    let x0 = plant.initial_state(&q0, qd0.as_slice()).expect("x0");
    let samples = simulate_continuous(&mut controller, &plant, x0.as_slice(), 3.0, 2e-4, 5).expect("loop");
    let mut terms = DynamicsTerms::zeros(n, n);
    let energy: Vec<(f64, f64)> = samples
        .iter()
        .map(|s| {
            let (q, qd) = s.x.split_at(n);
            model.dynamics_terms(&mut ws, q, &qd[..n], &mut terms).expect("M");
            let v = DVector::from_column_slice(&qd[..n]);
            (s.t, 0.5 * (v.transpose() * &terms.mass * &v)[(0, 0)])
        })
        .collect();
    // The internal velocity's time constant: from the kinetic energy's peak (the bias
    // (4.18) first accelerates the motion from the start toward the ranges' middles) to
    // its fall by e^{−2} (the velocity by 1/e).
    let (k_peak, peak) = energy.iter().enumerate().fold(
        (0, 0.0f64),
        |(k, m), (i, (_, e))| if *e > m { (i, *e) } else { (k, m) },
    );
    let tau = energy[k_peak..]
        .iter()
        .find(|(_, e)| *e < peak * (-2.0f64).exp())
        .map(|(t, _)| t - energy[k_peak].0);
    let drift = samples
        .iter()
        .fold(0.0f64, |m, s| m.max(s.report.tube.projection.distance));
    (energy, tau, drift)
}

#[test]
fn the_internal_motion_of_a_torque_driven_arm_decays_and_the_output_stays() {
    let rate = match common::settings(&common::scenario("Panda")).redundancy.damping {
        DampingSettings::Inertial { rate } => rate,
        other => panic!("the Panda damps its internal motion: {other:?}"),
    };
    let (damped, tau, drift) = decay(DampingSettings::Inertial { rate });
    let (undamped, tau_none, _) = decay(DampingSettings::None);
    let peak = |e: &[(f64, f64)]| e.iter().fold(0.0f64, |m, (_, e)| m.max(*e));
    let late = |e: &[(f64, f64)]| {
        e.iter()
            .filter(|(t, _)| *t >= 2.0)
            .fold(0.0f64, |m, (_, e)| m.max(*e))
    };
    // The slow phase: once the fast internal velocity has gone, the bias (4.18) pulls the
    // joints toward the middle of their ranges against the rate term (overdamped), with
    // the kinetic energy decaying at the rate fitted over 1.5–3 s.
    let fit = |e: &[(f64, f64)]| {
        let pts: Vec<(f64, f64)> = e
            .iter()
            .filter(|(t, _)| *t >= 1.5)
            .map(|(t, e)| (*t, e.ln()))
            .collect();
        let n = pts.len() as f64;
        let (st, se) = pts.iter().fold((0.0, 0.0), |(a, b), (t, e)| (a + t, b + e));
        let (mt, me) = (st / n, se / n);
        let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), (t, e)| {
            (a + (t - mt) * (e - me), b + (t - mt).powi(2))
        });
        -num / den
    };
    let slow = fit(&damped);
    println!(
        "Panda, internal kinetic energy ½q̇ᵀMq̇ (3 s, ideal continuous loop, output held): d = {rate} /s: peak {:.3} J, \
         the internal velocity's time constant {:.3} s (1/d = {:.3} s), then creeping to the bias's equilibrium with \
         the energy decaying at {slow:.2} /s (velocity time constant {:.2} s), largest after 2 s {:.2e} J; without \
         the rate term: peak {:.3} J, largest after 2 s {:.3} J (no decay; time constant {tau_none:?}); the output's \
         largest distance from the path {drift:.2e} m",
        peak(&damped),
        tau.unwrap_or(f64::NAN),
        1.0 / rate,
        2.0 / slow,
        late(&damped),
        peak(&undamped),
        late(&undamped),
    );
    let tau = tau.expect("the internal velocity decays");
    assert!(tau < 3.0 / rate, "time constant {tau} s for d = {rate} /s");
    assert!(
        late(&damped) < 0.1 * peak(&damped),
        "the damped internal motion settles"
    );
    assert!(
        late(&undamped) > 0.5 * peak(&undamped),
        "without the rate term the internal motion does not decay"
    );
    assert!(drift < 1e-6, "the output left the path by {drift} m");
}
