//! The pose tube's decoupling on a perfect model (issue 17): the torque-driven Panda with
//! its tool frame's pose as output, on the Panda-glue bead, in the continuous closed loop
//! (RK4 with the controller at every stage). Every held transversal coordinate —
//! the two position offsets and the orientation error — follows the designed linear
//! response exactly, with the rotation about the tool axis free or held; started on
//! the path with the commanded orientation, the tool stays in the pose tube.
//!
//! The step, 2.5e-5 s: the orientation along the path is C² (its second derivative has
//! kinks at the keyframes), and there RK4's error falls to second order. The departure
//! of the rotation-about-x component (the keyframes turn about x) measured 7.5e-9 at
//! h = 1e-4 s, 1.5e-9 at 5e-5, 3.6e-10 at 2.5e-5 — quartering with each halving — while
//! the components riding on the C⁴ position spline stay ≤ 1e-11 at every step.

mod common;

use nalgebra::{DVector, Vector3};
use pathfollow::control::continuous::{ContinuousSample, simulate_continuous};
use pathfollow::control::outer::{SpeedProfile, TangentialLaw, TransversalLaw};
use pathfollow::control::{ControllerSettings, PathFollower};
use pathfollow::path::so3::{exp, log};
use pathfollow::path::{Curve, TubeMap, Vector};
use pathfollow::system::ik::{IkOptions, solve_ik};
use pathfollow::system::uncertainty::Plant;
use pathfollow::system::{ArmModel, EulerLagrange, KinematicsTerms, MechanicalModel};

const KP: f64 = 16.0;
const KD: f64 = 8.0;
const PI_KP: f64 = 4.0;
const PI_KI: f64 = 4.0;
const SPEED: f64 = 0.05;
const STEP: f64 = 2.5e-5;

fn settings(held: usize) -> ControllerSettings {
    ControllerSettings {
        tangential: TangentialLaw::SpeedPi {
            kp: PI_KP,
            ki: PI_KI,
            reference: SpeedProfile::Constant { speed: SPEED },
        },
        transversal: TransversalLaw::Pd {
            kp: vec![KP; held],
            kd: vec![KD; held],
        },
        redundancy: common::settings(&common::scenario("Panda")).redundancy,
        saturate: false,
        singularity: None,
        along_path: None,
        joint_path: None,
    }
}

type Follower = PathFollower<
    6,
    EulerLagrange<ArmModel>,
    pathfollow::path::pose::PoseTube<pathfollow::path::spline::Spline<3>>,
>;

/// The Panda's pose model and a configuration at the pose (σ(λ0) + offset,
/// R_d(λ0) exp(tilt)) of segment `segment`, at rest but for a tool speed along the path.
fn start(
    free_axis: Option<usize>,
    segment: usize,
    offset: Vector3<f64>,
    tilt: Vector3<f64>,
    tangent_speed: f64,
) -> (Follower, Plant<ArmModel>, Vec<f64>) {
    let panda = common::urdf(&common::scenario("Panda"));
    let model = panda.pose_model().expect("pose model");
    let tube = common::glue_tube(free_axis);
    let (a, _) = tube.position().curve().domain(segment);
    let mut d = [Vector::<3>::zeros(); 2];
    tube.position().curve().eval(segment, a, &mut d);
    let r = tube.orientation().rotation(segment, a) * exp(&tilt);
    let p = d[0] + offset;
    let rv = log(&r);
    let target = [p[0], p[1], p[2], rv[0], rv[1], rv[2]];
    // The Panda's "ready" posture, tool down.
    let mut q = vec![0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let mut ws = model.workspace();
    solve_ik(&model, &mut ws, &target, &[], &mut q, &IkOptions::default()).expect("pose IK");
    let mut kin = KinematicsTerms::zeros(6, 7);
    model
        .kinematics_terms(&mut ws, &q, &[0.0; 7], &mut kin)
        .expect("kinematics");
    let j = &kin.jacobian;
    // Along the path at `tangent_speed`, turning with the commanded orientation.
    let e1 = d[1].normalize() * tangent_speed;
    let w = tube.orientation().eval(segment, a).spatial_velocity() * (tangent_speed / d[1].norm());
    let twist = DVector::from_column_slice(&[e1[0], e1[1], e1[2], w[0], w[1], w[2]]);
    let qd = j.transpose() * (j * j.transpose()).try_inverse().expect("regular J") * twist;
    let limits = model.limits().clone();
    let controller = PathFollower::new(
        EulerLagrange::new(model.clone()),
        tube,
        &settings(5 - usize::from(free_axis.is_some())),
        &limits,
        7,
    )
    .expect("controller");
    let plant = Plant::perfect(model);
    let x0 = plant
        .initial_state(&q, qd.as_slice())
        .expect("x0")
        .as_slice()
        .to_vec();
    (controller, plant, x0)
}

/// max |ξ − designed| / max |designed| over the held transversal coordinates 1..=last.
fn worst_departure(samples: &[ContinuousSample<6>], last: usize, label: &str) -> f64 {
    let w = KD / 2.0;
    let designed = |x0: f64, v0: f64, t: f64| (x0 + (v0 + w * x0) * t) * (-w * t).exp();
    let first = &samples[0].report.tube;
    let mut worst = 0.0_f64;
    for axis in 1..=last {
        let (x0, v0) = (first.yhat[axis], first.yhat_dot[axis]);
        let scale = samples
            .iter()
            .fold(0.0f64, |m, s| m.max(designed(x0, v0, s.t).abs()));
        assert!(
            scale > 1e-4,
            "{label}: the start must be off on axis {axis} (ξ1 = {x0})"
        );
        let err = samples.iter().fold(0.0f64, |m, s| {
            m.max((s.report.tube.yhat[axis] - designed(x0, v0, s.t)).abs())
        });
        println!(
            "{label} axis {axis}: max |ξ − designed| / max |ξ| = {:.3e}",
            err / scale
        );
        worst = worst.max(err / scale);
    }
    let e0 = SPEED - first.yhat_dot[0];
    let w_eta = PI_KP / 2.0;
    let err = samples.iter().fold(0.0f64, |m, s| {
        let designed = SPEED - e0 * (1.0 - w_eta * s.t) * (-w_eta * s.t).exp();
        m.max((s.report.tube.yhat_dot[0] - designed).abs())
    });
    println!("{label} η2: max |η2 − PI design| = {err:.3e} m/s (initial error {e0:.3} m/s)");
    worst.max(err / e0.abs())
}

#[test]
fn every_held_pose_coordinate_follows_the_designed_linear_response() {
    let (mut c, plant, x0) = start(
        None,
        3,
        Vector3::new(0.004, -0.006, 0.005),
        Vector3::new(0.03, -0.02, 0.04),
        0.02,
    );
    let samples = simulate_continuous(&mut c, &plant, &x0, 2.0, STEP, 10).expect("closed loop");
    let worst = worst_departure(&samples, 5, "all held");
    assert!(
        worst < 1e-9,
        "departs from the designed response by {worst:e} relative"
    );
}

#[test]
fn with_the_tool_axis_free_the_held_coordinates_follow_the_design() {
    let (mut c, plant, x0) = start(
        Some(2),
        9,
        Vector3::new(-0.005, 0.004, 0.006),
        Vector3::new(0.03, -0.02, 0.5),
        0.02,
    );
    assert_eq!(c.path().free_components(), 1);
    let samples = simulate_continuous(&mut c, &plant, &x0, 2.0, STEP, 10).expect("closed loop");
    let worst = worst_departure(&samples, 4, "z free");
    assert!(
        worst < 1e-9,
        "departs from the designed response by {worst:e} relative"
    );
    // The free rotation was left alone: it is not driven to zero like the others.
    let spin = |s: &ContinuousSample<6>| s.report.tube.yhat[5];
    let (first, last) = (spin(&samples[0]), spin(samples.last().expect("samples")));
    println!("z free: the rotation about the tool axis went from {first:.4} to {last:.4} rad");
    assert!(last.abs() > 0.1, "the free rotation was pulled to zero: {last}");
}

#[test]
fn started_in_the_pose_tube_the_tool_stays_in_it() {
    let (mut c, plant, x0) = start(Some(2), 0, Vector3::zeros(), Vector3::new(0.0, 0.0, 0.3), SPEED);
    let samples = simulate_continuous(&mut c, &plant, &x0, 3.0, 2e-4, 10).expect("closed loop");
    let worst = samples.iter().fold(0.0f64, |m, s| {
        (1..5).fold(m, |m, i| m.max(s.report.tube.yhat[i].abs()))
    });
    println!("pose tube invariance: max |ξ| over 3 s = {worst:.3e} (m and rad)");
    assert!(worst < 1e-9, "left the pose tube by {worst:e}");
    let last = samples.last().expect("samples").report.tube;
    assert!(
        last.yhat[0] > 0.1,
        "it must move along the path (η1 = {})",
        last.yhat[0]
    );
}
