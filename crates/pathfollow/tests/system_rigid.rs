//! Rigid-body dynamics witnesses: M symmetric positive definite, kinetic energy from the
//! body velocities equals ½q̇ᵀMq̇ (CRBA checked against an independent sum), RNEA
//! consistent with M and the bias, the textbook two-link arm, Ṁ − 2C skew-symmetric,
//! J and J̇q̇ against finite differences, and the compact spatial formulas against dense
//! 6×6 matrices.

// Index loops over parallel arrays read like the formulas they check.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector, Matrix6, Vector3, Vector6};
use pathfollow::system::params::{CpmParams, PlanarParams};
use pathfollow::system::rigid::spatial::{Force, Inertia, Mat3, Motion, Vec3, Xform, skew};
use pathfollow::system::{
    ArmModel, CpmArm, CpmOutput, DynamicsTerms, KinematicsTerms, MechanicalModel, planar_arm, rigid_terms,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_state(model: &ArmModel, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
    let l = model.limits();
    let q = (0..model.dof())
        .map(|i| {
            let (lo, hi) = (l.q_min[i].max(-3.0), l.q_max[i].min(3.0));
            rng.random_range(lo..hi)
        })
        .collect();
    let qd = (0..model.dof()).map(|_| rng.random_range(-1.5..1.5)).collect();
    (q, qd)
}

fn models() -> Vec<ArmModel> {
    let cpm = CpmArm::representative(CpmOutput::WristPose).model().clone();
    let cpm3 = CpmArm::representative(CpmOutput::ToolPoint).model().clone();
    let planar = planar_arm(&PlanarParams {
        gravity: 9.81,
        ..PlanarParams::default()
    })
    .unwrap();
    let planar5 = planar_arm(&PlanarParams {
        links: 5,
        ..PlanarParams::default()
    })
    .unwrap();
    vec![cpm, cpm3, planar, planar5]
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for model in models() {
        let mut ws = model.workspace();
        let mut t = DynamicsTerms::zeros(model.dof(), model.input_dim());
        for _ in 0..200 {
            let (q, qd) = random_state(&model, &mut rng);
            model.dynamics_terms(&mut ws, &q, &qd, &mut t).unwrap();
            let asym = (&t.mass - t.mass.transpose()).amax();
            assert!(
                asym <= 1e-12 * t.mass.amax(),
                "{}: asymmetry {asym}",
                model.name()
            );
            let eig = t.mass.clone().symmetric_eigen().eigenvalues;
            assert!(eig.min() > 0.0, "{}: eigenvalues {eig}", model.name());
        }
    }
}

/// ½Σ(m|v_c|² + ωᵀRĪRᵀω) from the world kinematics equals ½q̇ᵀDq̇ from the CRBA.
#[test]
fn crba_kinetic_energy_matches_body_velocities() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for model in models() {
        let chain = model.chain();
        let mut ws = model.workspace();
        let n = model.dof();
        let mut d = DMatrix::zeros(n, n);
        let mut b = DVector::zeros(n);
        for _ in 0..50 {
            let (q, qd) = random_state(&model, &mut rng);
            rigid_terms(&model, &mut ws, &q, &qd, false, &mut d, &mut b).unwrap();
            chain.update_transforms(&mut ws.chain, &q);
            chain.world_kinematics(&mut ws.chain, Some(&qd));
            let mut e = 0.0;
            for (i, body) in chain.bodies().iter().enumerate() {
                let data = &ws.chain;
                let r = data.world_rot[i];
                let w = data.world_omega[i];
                let c = r * body.inertial.com;
                let vc = data.world_vel[i] + w.cross(&c);
                e += 0.5 * body.inertial.mass * vc.norm_squared();
                e += 0.5 * w.dot(&(r * body.inertial.inertia * r.transpose() * w));
            }
            let qdv = DVector::from_column_slice(&qd);
            let e_crba = 0.5 * qdv.dot(&(&d * &qdv));
            assert!(
                (e - e_crba).abs() <= 1e-12 * e.abs().max(1e-3),
                "{}: {e} vs {e_crba}",
                model.name()
            );
        }
    }
}

#[test]
fn inverse_dynamics_equals_mass_times_acceleration_plus_bias() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for model in models() {
        let mut ws = model.workspace();
        let n = model.dof();
        let mut t = DynamicsTerms::zeros(n, model.input_dim());
        let mut tau = DVector::zeros(n);
        for _ in 0..50 {
            let (q, qd) = random_state(&model, &mut rng);
            let qdd: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
            model.inverse_dynamics(&mut ws, &q, &qd, &qdd, &mut tau).unwrap();
            model.dynamics_terms(&mut ws, &q, &qd, &mut t).unwrap();
            let expected = &t.mass * DVector::from_column_slice(&qdd) + &t.bias;
            assert!((&tau - &expected).amax() <= 1e-10 * expected.amax().max(1.0));
        }
    }
}

/// Spong, Hutchinson & Vidyasagar, planar elbow manipulator (7.87)–(7.88).
#[test]
fn two_link_arm_matches_the_textbook() {
    let (m, l, i_c, g) = (1.3, 0.8, 0.07, 9.81);
    let model = planar_arm(&PlanarParams {
        links: 2,
        length: l,
        mass: m,
        inertia: i_c,
        gravity: g,
        viscous_friction: 0.0,
        ..PlanarParams::default()
    })
    .unwrap();
    let mut ws = model.workspace();
    let mut t = DynamicsTerms::zeros(2, 2);
    let mut grav = DVector::zeros(2);
    let lc = l / 2.0;
    for &(q1, q2) in &[(0.3, -0.7), (1.2, 2.0), (-2.0, 0.1)] {
        let q = [q1, q2];
        model.dynamics_terms(&mut ws, &q, &[0.0, 0.0], &mut t).unwrap();
        let c2 = q2.cos();
        let m11 = m * lc * lc + m * (l * l + lc * lc + 2.0 * l * lc * c2) + 2.0 * i_c;
        let m12 = m * (lc * lc + l * lc * c2) + i_c;
        let m22 = m * lc * lc + i_c;
        let expected = DMatrix::from_row_slice(2, 2, &[m11, m12, m12, m22]);
        assert!((&t.mass - expected).amax() < 1e-12);
        model.gravity(&mut ws, &q, &mut grav).unwrap();
        let g1 = (m * lc + m * l) * g * q1.cos() + m * lc * g * (q1 + q2).cos();
        let g2 = m * lc * g * (q1 + q2).cos();
        assert!((grav[0] - g1).abs() < 1e-12 && (grav[1] - g2).abs() < 1e-12);
        // Coriolis: h = −m l lc sin q2; bias = (h q̇2(2q̇1 + q̇2)·(−1)…) checked on q̇ = (1, 0):
        model.dynamics_terms(&mut ws, &q, &[1.0, 0.0], &mut t).unwrap();
        let h = m * l * lc * q2.sin();
        assert!((t.bias[0] - g1).abs() < 1e-12);
        assert!((t.bias[1] - (g2 + h)).abs() < 1e-12);
    }
}

/// Ṁ − 2C is skew-symmetric, with Ṁ = Σ ∂M/∂q_k q̇_k by central differences and the
/// Christoffel C = ½ ∂(bias without gravity)/∂q̇ (the bias is quadratic in q̇, so the
/// central difference is exact up to rounding).
fn check_skew(
    name: &str,
    n: usize,
    mut eval: impl FnMut(&[f64], &[f64], &mut DMatrix<f64>, &mut DVector<f64>),
    q: &[f64],
    qd: &[f64],
) {
    let eps = 1e-6;
    let mut mp = DMatrix::zeros(n, n);
    let mut mm = DMatrix::zeros(n, n);
    let mut bp = DVector::zeros(n);
    let mut bm = DVector::zeros(n);
    let qp: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + eps * b).collect();
    let qm: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a - eps * b).collect();
    eval(&qp, qd, &mut mp, &mut bp);
    eval(&qm, qd, &mut mm, &mut bm);
    let mdot = (&mp - &mm) / (2.0 * eps);
    let mut c = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut p = qd.to_vec();
        let mut m = qd.to_vec();
        p[j] += 1e-3;
        m[j] -= 1e-3;
        eval(q, &p, &mut mp, &mut bp);
        eval(q, &m, &mut mm, &mut bm);
        let col = (&bp - &bm) / (2.0 * 1e-3) * 0.5;
        c.set_column(j, &col);
    }
    let s = &mdot - 2.0 * &c;
    let asym = (&s + s.transpose()).amax();
    assert!(
        asym <= 1e-7 * mdot.amax().max(1.0),
        "{name}: Ṁ − 2C + (Ṁ − 2C)ᵀ = {asym:e}"
    );
}

#[test]
fn mdot_minus_two_c_is_skew_symmetric() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for model in models() {
        let n = model.dof();
        let mut ws = model.workspace();
        for _ in 0..10 {
            let (q, qd) = random_state(&model, &mut rng);
            check_skew(
                model.name(),
                n,
                |q, qd, m, b| rigid_terms(&model, &mut ws, q, qd, false, m, b).unwrap(),
                &q,
                &qd,
            );
        }
    }
    // The whole CPM with its actuators (E7: rρJ_m l'² in M, rρJ_m l'l''q̇² in the bias) is
    // an Euler–Lagrange system too once the motor damping B is removed.
    let cpm = CpmArm::new(CpmParams::default().without_damping(), CpmOutput::WristPose).unwrap();
    let mut ws = cpm.workspace();
    let mut t = DynamicsTerms::zeros(4, 4);
    let mut g = DVector::zeros(4);
    for _ in 0..10 {
        let (q, qd) = random_state(cpm.model(), &mut rng);
        check_skew(
            "cpm with actuators",
            4,
            |q, qd, m, b| {
                cpm.dynamics_terms(&mut ws, q, qd, &mut t).unwrap();
                cpm.gravity(&mut ws, q, &mut g).unwrap();
                m.copy_from(&t.mass);
                b.copy_from(&(&t.bias - &g));
            },
            &q,
            &qd,
        );
    }
}

fn kin(
    model: &ArmModel,
    ws: &mut <ArmModel as MechanicalModel>::Workspace,
    q: &[f64],
    qd: &[f64],
) -> KinematicsTerms {
    let mut k = KinematicsTerms::zeros(model.output_dim(), model.dof());
    model.kinematics_terms(ws, q, qd, &mut k).unwrap();
    k
}

#[test]
fn jacobian_and_jdot_qdot_match_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for model in models() {
        let n = model.dof();
        let mut ws = model.workspace();
        for _ in 0..20 {
            let (q, qd) = random_state(&model, &mut rng);
            let k0 = kin(&model, &mut ws, &q, &qd);
            let eps = 1e-6;
            let mut jfd = DMatrix::zeros(model.output_dim(), n);
            for j in 0..n {
                let mut p = q.clone();
                let mut m = q.clone();
                p[j] += eps;
                m[j] -= eps;
                let col = (kin(&model, &mut ws, &p, &qd).y - kin(&model, &mut ws, &m, &qd).y) / (2.0 * eps);
                jfd.set_column(j, &col);
            }
            let err = (&jfd - &k0.jacobian).amax() / k0.jacobian.amax();
            assert!(err < 1e-7, "{}: J relative error {err:e}", model.name());
            // J̇q̇ = d/ds [J(q + s q̇) q̇] at s = 0.
            let qdv = DVector::from_column_slice(&qd);
            let p: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + eps * b).collect();
            let m: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - eps * b).collect();
            let jdq_fd = (kin(&model, &mut ws, &p, &qd).jacobian * &qdv
                - kin(&model, &mut ws, &m, &qd).jacobian * &qdv)
                / (2.0 * eps);
            let scale = jdq_fd.amax().max(1e-3);
            let err = (&jdq_fd - &k0.jdot_qdot).amax() / scale;
            assert!(err < 1e-7, "{}: J̇q̇ relative error {err:e}", model.name());
        }
    }
}

fn dense_xform(x: &Xform) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    let e = x.e;
    let erx = -e * skew(&x.r);
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&erx);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
    m
}

fn dense_inertia(i: &Inertia) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&i.i_o);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&i.h));
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&i.h).transpose());
    m.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Mat3::identity() * i.mass));
    m
}

fn v6(ang: Vec3, lin: Vec3) -> Vector6<f64> {
    Vector6::new(ang.x, ang.y, ang.z, lin.x, lin.y, lin.z)
}

#[test]
fn compact_spatial_formulas_match_dense_matrices() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let mut rv = || {
        Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
    };
    for _ in 0..20 {
        let axis = rv().normalize();
        let rot =
            nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), 0.7).into_inner();
        let x = Xform::from_placement(&rot, &rv());
        let y = Xform::from_placement(&rot.transpose(), &rv());
        let m = Motion { ang: rv(), lin: rv() };
        let f = Force { ang: rv(), lin: rv() };
        let xm = x.apply_motion(&m);
        assert!((v6(xm.ang, xm.lin) - dense_xform(&x) * v6(m.ang, m.lin)).amax() < 1e-14);
        let xf = x.apply_transpose_force(&f);
        assert!((v6(xf.ang, xf.lin) - dense_xform(&x).transpose() * v6(f.ang, f.lin)).amax() < 1e-14);
        let xy = x.compose(&y);
        assert!((dense_xform(&xy) - dense_xform(&x) * dense_xform(&y)).amax() < 1e-14);
        let i = Inertia::from_com(1.7, &rv(), &Mat3::from_diagonal(&Vector3::new(0.3, 0.4, 0.5)));
        let ip = x.transform_inertia_to_parent(&i);
        let dense = dense_xform(&x).transpose() * dense_inertia(&i) * dense_xform(&x);
        assert!((dense_inertia(&ip) - dense).amax() < 1e-13);
        let im = i.mul_motion(&m);
        assert!((v6(im.ang, im.lin) - dense_inertia(&i) * v6(m.ang, m.lin)).amax() < 1e-14);
    }
}
