//! The built-in models against the thesis: the CPM's outputs (§3.2.1, §4.3.1 with E8),
//! its actuator terms (2.5)–(2.6) as collected in E7, its parameter choices, the blocks of
//! Example 3 and the planar arm of Example 4.

// Index loops over parallel arrays read like the formulas they check.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector};
use pathfollow::system::params::{BlocksParams, CpmParams, DEG, PlanarParams};
use pathfollow::system::{
    ControlAffineSystem, CpmArm, CpmOutput, DynamicalSystem, DynamicsTerms, EulerLagrange, KinematicsTerms,
    MechanicalModel, Transmission, TwoBlocks, planar_arm, rigid_terms,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_q(rng: &mut ChaCha8Rng, p: &CpmParams) -> [f64; 4] {
    std::array::from_fn(|i| rng.random_range(p.q_min[i]..p.q_max[i]))
}

#[test]
fn cpm_outputs_match_the_thesis_formulas() {
    let p = CpmParams::default();
    let wrist = CpmArm::representative(CpmOutput::WristPose);
    let tool = CpmArm::representative(CpmOutput::ToolPoint);
    let mut ws = wrist.workspace();
    let mut k4 = KinematicsTerms::zeros(4, 4);
    let mut k3 = KinematicsTerms::zeros(3, 4);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..100 {
        let [q1, q2, q3, q4] = random_q(&mut rng, &p);
        let q = [q1, q2, q3, q4];
        wrist.kinematics_terms(&mut ws, &q, &[0.0; 4], &mut k4).unwrap();
        tool.kinematics_terms(&mut ws, &q, &[0.0; 4], &mut k3).unwrap();
        // §3.2.1
        let r = p.a2 * q2.cos() + p.a3 * (q2 + q3).cos();
        let y4 = [
            q1.cos() * r,
            q1.sin() * r,
            p.a2 * q2.sin() + p.a3 * (q2 + q3).sin() + p.d1,
            q2 + q3 + q4,
        ];
        for i in 0..4 {
            assert!((k4.y[i] - y4[i]).abs() < 1e-14, "P = 4 row {i}");
        }
        // §4.3.1 with E8: a4 sin(q2 + q3 + q4) in y3.
        let psi = q2 + q3 + q4;
        let r3 = r + p.a4 * psi.cos();
        let y3 = [q1.cos() * r3, q1.sin() * r3, y4[2] + p.a4 * psi.sin()];
        for i in 0..3 {
            assert!((k3.y[i] - y3[i]).abs() < 1e-14, "P = 3 row {i}");
        }
    }
}

#[test]
fn actuator_geometry_derivatives_and_inverse() {
    let p = CpmParams::default();
    for (i, a) in p.actuators.iter().enumerate() {
        let g = a.geometry;
        let (lo, hi) = (p.q_min[i + 1], p.q_max[i + 1]);
        let (s_lo, s_hi) = g.joint_range();
        // The joint limits lie inside the stroke, and l' > 0 (leverage) over the stroke.
        assert!(
            s_lo < lo && hi < s_hi,
            "actuator {i}: stroke [{s_lo}, {s_hi}] vs limits [{lo}, {hi}]"
        );
        assert!(g.stroke_margin(lo) > 0.0 && g.stroke_margin(hi) > 0.0);
        for k in 0..=50 {
            let q = s_lo + (s_hi - s_lo) * k as f64 / 50.0;
            let e = g.extension(q);
            let h = 1e-6;
            let dl = (g.extension(q + h).d - g.extension(q - h).d) / (2.0 * h);
            let ddl = (g.extension(q + h).dl - g.extension(q - h).dl) / (2.0 * h);
            assert!((dl - e.dl).abs() < 1e-8, "l' at {q}");
            assert!((ddl - e.ddl).abs() < 1e-8, "l'' at {q}");
            assert!(e.dl > 0.3 * g.a * g.h / (g.housing + g.stroke));
            // E7: ζ = a h sin(q + β)/(L + d), the thesis's ζ times a.
            let zeta = g.a * g.h * (q + g.beta).sin() / (g.housing + e.d);
            assert!((zeta - e.dl).abs() < 1e-14);
            assert!((g.joint_angle(e.d) - q).abs() < 1e-9, "l⁻¹(l(q)) at {q}");
        }
        assert!(g.extension(s_lo).d.abs() < 1e-12 && (g.extension(s_hi).d - g.stroke).abs() < 1e-12);
    }
}

/// M − D, bias − (C̄q̇ + G) and A are exactly the E7 terms.
#[test]
fn cpm_actuator_terms_follow_e7() {
    let p = CpmParams::default();
    let arm = CpmArm::new(p.clone(), CpmOutput::WristPose).unwrap();
    let mut ws = arm.workspace();
    let mut t = DynamicsTerms::zeros(4, 4);
    let mut d = DMatrix::zeros(4, 4);
    let mut c = DVector::zeros(4);
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for _ in 0..50 {
        let q = random_q(&mut rng, &p);
        let qd: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        arm.dynamics_terms(&mut ws, &q, &qd, &mut t).unwrap();
        rigid_terms(arm.model(), &mut ws, &q, &qd, true, &mut d, &mut c).unwrap();
        let w = &p.waist;
        let mut expected_m = d.clone();
        let mut expected_b = c.clone();
        let mut expected_a = DMatrix::zeros(4, 4);
        expected_m[(0, 0)] += w.reflected_inertia;
        expected_b[0] += w.damping * qd[0];
        expected_a[(0, 0)] = w.gain;
        for (k, a) in p.actuators.iter().enumerate() {
            let i = k + 1;
            let e = a.geometry.extension(q[i]);
            // r ρ l' (K u − J_m (l' q̈ + l'' q̇²) − B l' q̇)
            expected_m[(i, i)] += a.reflected_inertia * e.dl * e.dl;
            expected_b[i] +=
                a.reflected_inertia * e.dl * e.ddl * qd[i] * qd[i] + a.damping * e.dl * e.dl * qd[i];
            expected_a[(i, i)] = a.gain * e.dl;
        }
        assert!((&t.mass - &expected_m).amax() < 1e-10);
        assert!((&t.bias - &expected_b).amax() < 1e-9);
        assert!((&t.input - &expected_a).amax() < 1e-12);
    }
}

#[test]
fn cpm_parameters_are_as_documented() {
    let p = CpmParams::default();
    assert_eq!((p.d1, p.a2, p.a3, p.a4), (0.15, 0.40, 0.35, 0.10));
    assert_eq!(p.input_limit, 50.0);
    for l in &p.links {
        assert!((0.5..=5.0).contains(&l.mass));
    }
    // The wrist reaches 0–90° (S3's two runs) with margin.
    assert!(p.q_min[3] < 0.0 && p.q_max[3] > 90.0 * DEG);
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    assert!(matches!(
        arm.model().transmissions()[0],
        Transmission::Direct { .. }
    ));
    for i in 1..4 {
        assert!(arm.actuator_geometry(i).is_some());
    }
    // At 50 % the shoulder holds the outstretched, level arm with room to spare.
    let mut ws = arm.workspace();
    let mut g = DVector::zeros(4);
    let mut t = DynamicsTerms::zeros(4, 4);
    let q = [0.0, 0.0, -30.0 * DEG, 30.0 * DEG];
    arm.gravity(&mut ws, &q, &mut g).unwrap();
    arm.dynamics_terms(&mut ws, &q, &[0.0; 4], &mut t).unwrap();
    for i in 0..4 {
        let needed = g[i].abs() / t.input[(i, i)];
        assert!(needed < 25.0, "joint {i} needs {needed} % to hold");
    }
}

#[test]
fn blocks_are_the_linear_system_of_example_3() {
    let blocks = TwoBlocks::new(BlocksParams {
        mass: [1.3, 0.7],
        friction: [0.4, 1.1],
        ..BlocksParams::default()
    })
    .unwrap();
    let (a, b, c) = blocks.thesis_matrices();
    let sys = EulerLagrange::new(blocks.clone());
    let mut ws = sys.workspace();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut split = sys.new_split();
    for _ in 0..20 {
        // Thesis order (x1, ẋ1, x2, ẋ2); ours (q1, q2, q̇1, q̇2).
        let xt = DVector::from_fn(4, |_, _| rng.random_range(-1.0..1.0));
        let u = DVector::from_fn(2, |_, _| rng.random_range(-1.0..1.0));
        let ours = [xt[0], xt[2], xt[1], xt[3]];
        let mut xdot = [0.0; 4];
        sys.dynamics(&mut ws, &ours, u.as_slice(), &mut xdot).unwrap();
        let expected = &a * &xt + &b * &u;
        let back = [xdot[0], xdot[2], xdot[1], xdot[3]];
        for i in 0..4 {
            assert!((back[i] - expected[i]).abs() < 1e-14);
        }
        sys.output_split(&mut ws, &ours, &mut split).unwrap();
        assert!((split.y[0] - (&c * &xt)[0]).abs() < 1e-15);
        // α and β of Example 3: α = (b2/m2)(x2 − x4), β = [0, 1/m2].
        let (m2, b2) = (0.7, 1.1);
        assert!((split.a[0] - b2 / m2 * (xt[1] - xt[3])).abs() < 1e-14);
        assert!(split.b[(0, 0)].abs() < 1e-15 && (split.b[(0, 1)] - 1.0 / m2).abs() < 1e-14);
    }
}

#[test]
fn planar_arm_is_example_4() {
    let p = PlanarParams::default();
    let arm = planar_arm(&p).unwrap();
    assert_eq!((arm.dof(), arm.input_dim(), arm.output_dim()), (3, 3, 2));
    let mut ws = arm.workspace();
    let mut k = KinematicsTerms::zeros(2, 3);
    let q = [0.3, -0.5, 1.1];
    arm.kinematics_terms(&mut ws, &q, &[0.0; 3], &mut k).unwrap();
    let (c1, c12, c123) = (0.3f64, -0.2f64, 0.9f64);
    assert!((k.y[0] - (c1.cos() + c12.cos() + c123.cos())).abs() < 1e-14);
    assert!((k.y[1] - (c1.sin() + c12.sin() + c123.sin())).abs() < 1e-14);
    let mut t = DynamicsTerms::zeros(3, 3);
    arm.dynamics_terms(&mut ws, &q, &[0.2, 0.0, 0.0], &mut t).unwrap();
    assert_eq!(t.input, DMatrix::identity(3, 3));
    // No gravity, so at rest the bias is zero; moving, it contains the 1 N·m·s/rad friction.
    let mut t0 = DynamicsTerms::zeros(3, 3);
    arm.dynamics_terms(&mut ws, &q, &[0.0; 3], &mut t0).unwrap();
    assert!(t0.bias.amax() == 0.0);
    let mut g = DVector::zeros(3);
    arm.gravity(&mut ws, &q, &mut g).unwrap();
    assert_eq!(g.amax(), 0.0);
}

#[test]
fn outputs_can_be_switched() {
    let arm = CpmArm::representative(CpmOutput::WristPose);
    let tool = arm.with_output(CpmOutput::ToolPoint).unwrap();
    assert_eq!(tool, CpmArm::representative(CpmOutput::ToolPoint));
    assert_eq!(tool.output_dim(), 3);
    let limited = tool
        .with_joint_limits(
            [-170.0 * DEG, -10.0 * DEG, -160.0 * DEG, 0.0],
            [170.0 * DEG, 120.0 * DEG, -30.0 * DEG, 45.0 * DEG],
        )
        .unwrap();
    assert_eq!(limited.limits().q_max[3], 45.0 * DEG);
}
