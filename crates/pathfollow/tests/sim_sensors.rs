//! The measurement chain of §4.3.3 on a known trajectory q(t) = q₀ + A sin ωt: readings
//! lie on the encoder grids (joint angle for the waist, actuator extension for the
//! others, read back through l⁻¹), the quantization error reaches but never exceeds its
//! analytic bound, and the first-order-difference velocity error obeys
//! |e| ≤ T/2·max|q̈| + 2·max|quantization error|/T with the truncation term attained.

// Index loops over parallel arrays read like the formulas they check.
#![allow(clippy::needless_range_loop)]

use pathfollow::sim::{Measurement, SensorConfig, Sensors, VelocitySource};
use pathfollow::system::params::{CPM_ACTUATOR_ENCODER_RESOLUTION, CPM_WAIST_ENCODER_RESOLUTION, CpmParams};
use pathfollow::system::{CpmArm, CpmOutput};

const T: f64 = 0.02;
const A: f64 = 0.3;
const W: f64 = 1.0;

fn trajectory(t: f64, q0: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
    (
        std::array::from_fn(|i| q0[i] + A * (W * t + i as f64).sin()),
        std::array::from_fn(|i| A * W * (W * t + i as f64).cos()),
    )
}

#[test]
fn quantization_and_finite_differences_meet_their_bounds() {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let q0 = CpmParams::default().home();
    let config = SensorConfig::cpm_encoders(arm.model());
    assert_eq!(config.velocity, VelocitySource::FirstOrderDifference);
    let mut sensors = Sensors::new(config, T).unwrap();
    let mut m = Measurement::zeros(4);
    let mut q_err = [0.0_f64; 4];
    let mut v_err = [0.0_f64; 4];
    let mut q_bound = [CPM_WAIST_ENCODER_RESOLUTION / 2.0; 4];
    let geoms: Vec<_> = (1..4).map(|i| *arm.actuator_geometry(i).unwrap()).collect();
    // For actuator joints: |Δq| ≤ (r/2) / min |l'| over the motion (mean value theorem).
    for (k, g) in geoms.iter().enumerate() {
        let i = k + 1;
        let min_dl = (0..=1000)
            .map(|s| g.extension(q0[i] - A + 2.0 * A * s as f64 / 1000.0).dl)
            .fold(f64::INFINITY, f64::min);
        q_bound[i] = CPM_ACTUATOR_ENCODER_RESOLUTION / 2.0 / (0.999 * min_dl);
    }
    let steps = 2000;
    for k in 0..steps {
        let t = k as f64 * T;
        let (q, qd) = trajectory(t, &q0);
        sensors.measure(t, &q, &qd, &mut m);
        assert_eq!(m.t, t);
        // On the grid.
        let counts = m.q[0] / CPM_WAIST_ENCODER_RESOLUTION;
        assert!((counts - counts.round()).abs() < 1e-6);
        for (j, g) in geoms.iter().enumerate() {
            let d = g.extension(m.q[j + 1]).d / CPM_ACTUATOR_ENCODER_RESOLUTION;
            assert!((d - d.round()).abs() < 1e-5, "actuator {j}: {d} counts");
        }
        for i in 0..4 {
            q_err[i] = q_err[i].max((m.q[i] - q[i]).abs());
            if k > 0 {
                v_err[i] = v_err[i].max((m.qdot[i] - qd[i]).abs());
            } else {
                assert_eq!(m.qdot[i], 0.0, "no predecessor: zero velocity");
            }
        }
    }
    for i in 0..4 {
        assert!(q_err[i] <= q_bound[i], "joint {i}: {} > {}", q_err[i], q_bound[i]);
        assert!(
            q_err[i] >= 0.7 * q_bound[i],
            "joint {i}: the bound {} is not reached ({})",
            q_bound[i],
            q_err[i]
        );
        let truncation = T / 2.0 * A * W * W;
        let bound = truncation + 2.0 * q_bound[i] / T;
        assert!(
            v_err[i] <= bound,
            "joint {i}: velocity error {} > {bound}",
            v_err[i]
        );
        assert!(
            v_err[i] >= 0.95 * truncation,
            "joint {i}: {} vs T/2·max|q̈| = {truncation}",
            v_err[i]
        );
        println!(
            "joint {i}: max |Δq| = {:.3e} (bound {:.3e}), max |Δq̇| = {:.3e} (bound {:.3e})",
            q_err[i], q_bound[i], v_err[i], bound
        );
    }
}

#[test]
fn noise_is_seeded_and_readings_stay_on_the_grid() {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let q0 = CpmParams::default().home();
    let mut config = SensorConfig::cpm_encoders(arm.model());
    config.position_noise = vec![1e-4, 2e-5, 2e-5, 2e-5];
    config.seed = 42;
    let run = |config: SensorConfig| {
        let mut s = Sensors::new(config, T).unwrap();
        let mut m = Measurement::zeros(4);
        let mut out = Vec::new();
        for k in 0..500 {
            let (q, qd) = trajectory(k as f64 * T, &q0);
            s.measure(k as f64 * T, &q, &qd, &mut m);
            out.push((m.q.clone(), q));
        }
        out
    };
    let a = run(config.clone());
    assert_eq!(a, run(config.clone()), "same seed, same readings");
    let mut other = config.clone();
    other.seed = 43;
    assert_ne!(a, run(other));
    let errs: Vec<f64> = a.iter().map(|(m, q)| m[0] - q[0]).collect();
    let mean = errs.iter().sum::<f64>() / errs.len() as f64;
    let std = (errs.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / errs.len() as f64).sqrt();
    assert!(
        mean.abs() < 2e-5 && (std - 1e-4).abs() < 2e-5,
        "mean {mean:e}, std {std:e}"
    );
    for (m, _) in &a {
        let c = m[0] / CPM_WAIST_ENCODER_RESOLUTION;
        assert!((c - c.round()).abs() < 1e-6);
    }
    // Exact velocities with noise.
    let mut exact = SensorConfig::exact(4);
    exact.velocity_noise = vec![0.01; 4];
    let mut s = Sensors::new(exact, T).unwrap();
    let mut m = Measurement::zeros(4);
    s.measure(0.0, &q0, &[0.5; 4], &mut m);
    assert_eq!(m.q.as_slice(), &q0);
    assert!((m.qdot[0] - 0.5).abs() < 0.06 && m.qdot[0] != 0.5);
}

#[test]
fn bad_sensor_settings_are_named() {
    let mut c = SensorConfig::exact(4);
    c.position_noise = vec![0.1; 3];
    let err = Sensors::new(c, T).unwrap_err();
    assert!(err.to_string().contains("position_noise"), "{err}");
    let err = Sensors::new(SensorConfig::exact(4), 0.0).unwrap_err();
    assert!(err.to_string().contains("control_period"), "{err}");
}
