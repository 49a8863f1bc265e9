//! The affine split ÿ = a(x) + b(x)u against finite differences of ẏ along the simulated
//! motion: at states visited by a simulation, (ẏ(x + εẋ) − ẏ(x − εẋ)) / 2ε with
//! ẋ = F(x, u) is the derivative of ẏ along the trajectory through x.

// Index loops over parallel arrays read like the formulas they check.
#![allow(clippy::needless_range_loop)]

use pathfollow::sim::{ConstantInput, IntegratorConfig, SensorConfig, SimConfig, Simulator};
use pathfollow::system::params::{BlocksParams, CpmParams, PlanarParams};
use pathfollow::system::{
    ControlAffineSystem, CpmArm, CpmOutput, DynamicalSystem, EulerLagrange, MechanicalModel, TwoBlocks,
    planar_arm,
};

fn check_along_motion<M: MechanicalModel + Clone>(name: &str, model: M, q0: &[f64], u: &[f64]) {
    let sys = EulerLagrange::new(model.clone());
    let n = model.dof();
    let mut x0 = q0.to_vec();
    x0.extend(std::iter::repeat_n(0.0, n));
    let mut sim = Simulator::new(
        EulerLagrange::new(model),
        SensorConfig::exact(n),
        SimConfig {
            control_period: 0.02,
            integrator: IntegratorConfig::Rk4 { max_step: 1e-3 },
            saturate: true,
        },
    )
    .unwrap();
    let log = sim.run(&mut ConstantInput { u: u.to_vec() }, &x0, 1.0).unwrap();
    let mut ws = sys.workspace();
    let mut split = sys.new_split();
    let mut sp = sys.new_split();
    let mut sm = sys.new_split();
    let mut xdot = vec![0.0; 2 * n];
    let mut ydd = vec![0.0; sys.output_dim()];
    let mut worst: f64 = 0.0;
    for k in (0..log.len()).step_by(5) {
        let x = log.state(k);
        let u = log.input(k);
        sys.dynamics(&mut ws, x, u, &mut xdot).unwrap();
        sys.output_split(&mut ws, x, &mut split).unwrap();
        split.ydd(u, &mut ydd);
        let eps = 1e-6 / xdot.iter().fold(1e-3_f64, |a, b| a.max(b.abs()));
        let xp: Vec<f64> = x.iter().zip(&xdot).map(|(a, b)| a + eps * b).collect();
        let xm: Vec<f64> = x.iter().zip(&xdot).map(|(a, b)| a - eps * b).collect();
        sys.output_split(&mut ws, &xp, &mut sp).unwrap();
        sys.output_split(&mut ws, &xm, &mut sm).unwrap();
        let fd = (&sp.ydot - &sm.ydot) / (2.0 * eps);
        let scale = fd.amax().max(1e-2);
        for i in 0..ydd.len() {
            worst = worst.max((fd[i] - ydd[i]).abs() / scale);
        }
        // ẏ = J q̇ against the difference of y along the motion as well.
        let fd_y = (&sp.y - &sm.y) / (2.0 * eps);
        assert!(
            (&fd_y - &split.ydot).amax() <= 1e-7 * fd_y.amax().max(1e-2),
            "{name}: ẏ"
        );
    }
    assert!(worst < 1e-7, "{name}: ÿ = a + b u off by {worst:e} (relative)");
}

#[test]
fn split_matches_finite_differences_for_the_cpm() {
    let p = CpmParams::default();
    let q0 = p.home();
    for out in [CpmOutput::WristPose, CpmOutput::ToolPoint] {
        let arm = CpmArm::new(p.clone(), out).unwrap();
        check_along_motion(&format!("cpm {out:?}"), arm, &q0, &[20.0, 30.0, -25.0, 15.0]);
    }
}

#[test]
fn split_matches_finite_differences_for_the_planar_arm() {
    let arm = planar_arm(&PlanarParams {
        gravity: 9.81,
        ..PlanarParams::default()
    })
    .unwrap();
    check_along_motion("planar", arm, &[0.4, 0.8, -0.6], &[3.0, -2.0, 1.0]);
}

#[test]
fn split_matches_finite_differences_for_the_blocks() {
    let blocks = TwoBlocks::new(BlocksParams::default()).unwrap();
    check_along_motion("blocks", blocks, &[0.1, -0.2], &[1.0, -0.5]);
}
