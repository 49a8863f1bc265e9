//! An open spline followed to its end and stopped there (issue 18): the torque-driven
//! Panda in the user's loop (`TorqueFollower`, its stop at the end: the speed reference
//! × min(1, √(2a·d)/v), d the arclength to go) on a plant with 20 % heavier links and
//! joint friction the model lacks. From the plant (its own forward kinematics, not the
//! controller's belief): the tool ends within 0.1 mm of the last waypoint, at rest, and
//! never passes the end: (y − σ(L))·σ'(L)/|σ'(L)| ≤ 0.1 mm at every step (the
//! projection itself cannot show it: on an open path it stops at the end point).
//!
//! The tube coordinates of an open end go on along its tangent (the controller sees the
//! tool pass it) and the stop's speed reference is signed with an exponential final
//! approach, so the tool comes back. With the built-in `Panda`'s (s + 30)² speed loop it
//! still passed the end by 0.168 mm: the friction the model lacks fades as the joints
//! stop while the PI's integral holds its compensation. The follower's default speed
//! loop is (s + 60)² ([`TorqueGains::default`]); this test runs the defaults.

use pathfollow::path::Curve;
use pathfollow::prelude::*;
use pathfollow::sim::{Integrator, IntegratorConfig};
use pathfollow::system::ik::start_configuration;
use pathfollow::system::urdf::ShippedUrdf;
use pathfollow::system::{
    DynamicalSystem, KinematicsTerms, MechanicalModel, Perturbable, Plant, PlantEffects, Scaling,
};

const SPLINE: &str = include_str!("../data/open_spline.toml");

const PERIOD: f64 = 1e-3;

#[test]
fn an_open_spline_stops_at_its_last_waypoint_at_rest_without_overshoot() {
    let urdf = UrdfOptions {
        output_link: Some("panda_hand_tcp".into()),
        locked: vec![
            ("panda_finger_joint1".into(), 0.02),
            ("panda_finger_joint2".into(), 0.02),
        ],
        ..UrdfOptions::default()
    };
    let panda = load_urdf_str(ShippedUrdf::Panda.text(), &urdf).expect("Panda");
    let path = pathfollow::path::file::parse("spline", SPLINE).expect("path");
    let options = Options {
        speed: 0.1,
        rise_time: 0.5,
        status: StatusOptions {
            finish: Finish::PathEnd,
            deceleration: 0.25,
            ..StatusOptions::default()
        },
        ..Options::default()
    };
    let mut follower: TorqueFollower = TorqueFollower::new(&panda, &path, &options).expect("follower");
    let model = &panda.model;
    let n = model.dof();
    let scaling = Scaling::uniform(model.body_count(), model.transmission_count(), 1.2, 1.0);
    let mut effects = PlantEffects::none(n, n);
    effects.viscous = vec![0.2; n];
    effects.coulomb = vec![0.5; n];
    let robot = Plant::from_nominal(model, &scaling, effects).expect("plant");
    let mut workspace = robot.workspace();
    let mut integrator = Integrator::new(
        IntegratorConfig::Rk4 {
            max_step: PERIOD / 4.0,
        },
        robot.state_dim(),
    )
    .expect("RK4");
    let first = [0.45, -0.10, 0.45];
    let last = nalgebra::Vector3::new(0.44, 0.12, 0.46);
    let q0 = start_configuration(model, &first, &panda.mid_configuration()).expect("IK");
    let mut x = robot.initial_state(&q0, &vec![0.0; n]).expect("x0");
    // The plant's own tool point and its projection on the path.
    let mut ws = model.workspace();
    let mut kin = KinematicsTerms::zeros(3, n);
    let length = match &path.path {
        pathfollow::path::file::PathByDimension::P3(p) => p.length(),
        _ => panic!("a 3-D path"),
    };
    let curve = match &path.path {
        pathfollow::path::file::PathByDimension::P3(p) => p.clone(),
        _ => unreachable!(),
    };
    // The end point and its unit tangent.
    let segments = curve.curve().segment_count();
    let mut tip = [nalgebra::Vector3::zeros(); 2];
    curve
        .curve()
        .eval(segments - 1, curve.curve().domain(segments - 1).1, &mut tip);
    let tangent = tip[1].normalize();
    let mut past: f64 = f64::NEG_INFINITY;
    let mut u = vec![0.0; n];
    let mut u_prev_finished = None;
    let mut furthest: f64 = 0.0;
    let mut warm = None;
    let mut t;
    for k in 0..20_000 {
        t = k as f64 * PERIOD;
        let (q, qdot) = (&x.as_slice()[..n], &x.as_slice()[n..2 * n]);
        follower.step(t, q, qdot, &mut u).expect("step");
        model
            .kinematics_terms(&mut ws, q, qdot, &mut kin)
            .expect("kinematics");
        let y = pathfollow::path::Vector::<3>::new(kin.y[0], kin.y[1], kin.y[2]);
        let w = warm.get_or_insert_with(|| curve.start(&y));
        let tube = curve
            .evaluate(w, &y, &pathfollow::path::Vector::<3>::zeros())
            .expect("inside the tube");
        furthest = furthest.max(tube.yhat[0]);
        // Near the end (the path's start lies elsewhere along that tangent).
        if tube.yhat[0] > 0.5 * length {
            past = past.max((y - tip[0]).dot(&tangent));
        }
        if follower.is_finished() && u_prev_finished.is_none() {
            u_prev_finished = Some(t);
        }
        // Hold for a second after finishing.
        if u_prev_finished.is_some_and(|f| t > f + 1.0) {
            break;
        }
        integrator
            .advance(&robot, &mut workspace, &u, x.as_mut_slice(), t, PERIOD)
            .expect("advance");
    }
    let finished = u_prev_finished.expect("the run never finished");
    let q = &x.as_slice()[..n];
    model
        .kinematics_terms(&mut ws, q, &x.as_slice()[n..2 * n], &mut kin)
        .expect("kinematics");
    let end = nalgebra::Vector3::new(kin.y[0], kin.y[1], kin.y[2]);
    let miss = (end - last).norm();
    let speed = x.as_slice()[n..2 * n].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    // The tool's speed ‖J q̇‖ (the redundant joints may still settle under their bias).
    let qdot = nalgebra::DVector::from_column_slice(&x.as_slice()[n..2 * n]);
    let tool_speed = (&kin.jacobian * qdot).norm();
    println!(
        "open spline of {length:.4} m: finished at {finished:.3} s, held 1 s; the plant's tool {:.4} mm from the \
         last waypoint, at most {:.4} mm past the end along its tangent (projection up to {:.6} of {length:.6} m), \
         tool speed {tool_speed:.2e} m/s, joint speeds ≤ {speed:.2e} rad/s",
        1e3 * miss,
        1e3 * past,
        furthest
    );
    assert!(
        (tip[0] - last).norm() < 1e-12,
        "the spline ends at its last waypoint"
    );
    assert!(miss <= 0.1e-3, "the tool stopped {miss} m from the last waypoint");
    assert!(
        past <= 0.1e-3,
        "overshoot: {past} m past the end along its tangent"
    );
    assert!(
        tool_speed < 1e-4,
        "not at rest: the tool moves at {tool_speed} m/s"
    );
}
