//! The exactness witness of the controller issue on the Panda from URDF (issue 7): on a
//! perfect model the continuous closed loop is the designed linear system — ξ1 follows
//! s² + k_d s + k_p off the path, η2 the PI design — while (4.18)–(4.19) move the four
//! redundant joints; started on the path, it stays on it.

mod common;

use std::sync::Arc;

use pathfollow::control::continuous::simulate_continuous;
use pathfollow::control::joint_reference::{JointPathReference, JointPathTracking};
use pathfollow::control::outer::{SpeedProfile, TangentialLaw, TransversalLaw};
use pathfollow::control::{ControllerSettings, PathFollower};
use pathfollow::path::file::AnyPath;
use pathfollow::path::{Curve, Vector};
use pathfollow::system::ik::start_configuration;
use pathfollow::system::uncertainty::Plant;
use pathfollow::system::{ArmModel, EulerLagrange, KinematicsTerms, MechanicalModel};

const KP: f64 = 16.0;
const KD: f64 = 8.0;
const PI_KP: f64 = 4.0;
const PI_KI: f64 = 4.0;
const SPEED: f64 = 0.1;

/// PD and PI laws of the witness, with the Panda file's redundancy resolution (the
/// kinetic metric W = AᵀM⁻¹A and the internal damping of the torque-driven Panda).
fn settings() -> ControllerSettings {
    ControllerSettings {
        tangential: TangentialLaw::SpeedPi {
            kp: PI_KP,
            ki: PI_KI,
            reference: SpeedProfile::Constant { speed: SPEED },
        },
        transversal: TransversalLaw::Pd {
            kp: vec![KP; 2],
            kd: vec![KD; 2],
        },
        redundancy: common::settings(&common::scenario("Panda")).redundancy,
        saturate: false,
        singularity: None,
        along_path: None,
        joint_path: None,
    }
}

type Follower = PathFollower<3, EulerLagrange<ArmModel>, AnyPath<3>>;

fn start(s0: f64, offset: Vector<3>, tangent_speed: f64) -> (Follower, Plant<ArmModel>, Vec<f64>) {
    start_with(s0, offset, tangent_speed, settings())
}

fn start_with(
    s0: f64,
    offset: Vector<3>,
    tangent_speed: f64,
    settings: ControllerSettings,
) -> (Follower, Plant<ArmModel>, Vec<f64>) {
    let scenario = common::scenario("Panda");
    let panda = common::urdf(&scenario);
    let model = panda.model.clone();
    let path = common::path3(&scenario);
    let (k, l) = path.arclength().locate(path.curve(), s0);
    let mut d = [Vector::<3>::zeros(); 2];
    path.curve().eval(k, l, &mut d);
    let y0 = d[0] + offset;
    let q0 = start_configuration(&model, y0.as_slice(), &panda.mid_configuration()).expect("IK");
    let mut ws = model.workspace();
    let mut kin = KinematicsTerms::zeros(3, 7);
    model
        .kinematics_terms(&mut ws, &q0, &[0.0; 7], &mut kin)
        .expect("kinematics");
    let j = &kin.jacobian;
    let e1 = d[1].normalize() * tangent_speed;
    let qd0 = j.transpose()
        * (j * j.transpose()).try_inverse().expect("regular J")
        * nalgebra::DVector::from_column_slice(e1.as_slice());
    let limits = model.limits().clone();
    let controller = PathFollower::new(EulerLagrange::new(model.clone()), path, &settings, &limits, 7)
        .expect("controller");
    let plant = Plant::perfect(model);
    let x0 = plant
        .initial_state(&q0, qd0.as_slice())
        .expect("x0")
        .as_slice()
        .to_vec();
    (controller, plant, x0)
}

#[test]
fn panda_xi_follows_the_designed_linear_response_off_the_path() {
    let (mut controller, plant, x0) = start(0.3, Vector::<3>::new(0.004, -0.006, 0.008), 0.05);
    let samples = simulate_continuous(&mut controller, &plant, &x0, 2.0, 1e-4, 10).expect("closed loop");
    common::assert_designed_response(&samples, (KP, KD), (PI_KP, PI_KI), SPEED, "Panda");
    // The redundant joints moved: the bias is active (the joint-space motion is not the
    // minimum-norm one).
    let q_first = &samples[0].x[..7];
    let q_last = &samples.last().expect("samples").x[..7];
    let moved = q_first
        .iter()
        .zip(q_last)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(moved > 0.01, "joints moved only {moved} rad");
}

#[test]
fn panda_started_on_the_path_stays_on_it() {
    let (mut controller, plant, x0) = start(0.1, Vector::<3>::zeros(), SPEED);
    let samples = simulate_continuous(&mut controller, &plant, &x0, 4.0, 2e-4, 10).expect("closed loop");
    let worst = samples
        .iter()
        .fold(0.0f64, |m, s| m.max(s.report.tube.projection.distance));
    println!("Panda invariance: max cross-track error over 4 s = {worst:.3e} m");
    assert!(worst < 1e-9, "left the path by {worst:e} m");
    let last = samples.last().expect("samples").report.tube;
    assert!(
        last.yhat[0] > 0.1 + 0.3,
        "it must move along the path (η1 = {})",
        last.yhat[0]
    );
}

/// A joint path that is one configuration, with zero derivatives.
struct Posture(Vec<f64>);

impl JointPathReference for Posture {
    fn joints(&self) -> usize {
        self.0.len()
    }
    fn at(&self, _s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        q.copy_from_slice(&self.0);
        dq.fill(0.0);
        ddq.fill(0.0);
    }
}

/// With a joint path held in the null space (the speed plan's bias,
/// pathfollow::control::joint_reference) in place of the joint-limit bias the output
/// dynamics are the same designed linear system: the held path only chooses the
/// internal motion (which differs from the joint-limit bias's). Here the held path is
/// the mid-range configuration.
#[test]
fn panda_holding_a_joint_path_keeps_the_designed_linear_response() {
    let panda = common::urdf(&common::scenario("Panda"));
    let mut held = settings();
    held.joint_path = Some(JointPathTracking {
        reference: Arc::new(Posture(panda.mid_configuration())),
        bandwidth: 20.0,
    });
    let offset = Vector::<3>::new(0.004, -0.006, 0.008);
    let (mut controller, plant, x0) = start_with(0.3, offset, 0.05, held);
    let samples = simulate_continuous(&mut controller, &plant, &x0, 2.0, 1e-4, 10).expect("closed loop");
    common::assert_designed_response(
        &samples,
        (KP, KD),
        (PI_KP, PI_KI),
        SPEED,
        "Panda holding a posture",
    );
    let (mut free, plant, x0) = start(0.3, offset, 0.05);
    let unheld = simulate_continuous(&mut free, &plant, &x0, 2.0, 1e-4, 10).expect("closed loop");
    let (a, b) = (
        &samples.last().expect("samples").x[..7],
        &unheld.last().expect("samples").x[..7],
    );
    let apart = a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    println!("held against joint-limit bias: joints {apart:.3} rad apart after 2 s");
    assert!(
        apart > 0.01,
        "the held path did not change the internal motion ({apart} rad)"
    );
}
