//! The peer the path follower replaces, side by side: an operational-space trajectory
//! tracker (computed torque, Cartesian PD on a timed reference along the Panda's path)
//! on a perfect torque-driven Panda, and a 20 N push on the tool for 0.2 s a quarter lap
//! in, met by the tracker and by the path follower of the Panda file. Figures print
//! under `--nocapture`.
//!
//! The path follower runs on the Panda-voltage built-in's own model and plant (geared DC motors,
//! ±20 % inertia) and, to separate the model error, on the same model as a perfect plant;
//! the tracker runs on the perfect torque Panda and on the built-in's plant. The runs go
//! through one generic [`push_run`], so another controller (a torque-driven path
//! follower) is one more line.

mod common;

use nalgebra::{DMatrix, Matrix3};
use pathfollow::control::PathFollower;
use pathfollow::control::osc::{OperationalSpaceTracker, OscSettings, TimedReference, travelled};
use pathfollow::control::outer::{SpeedProfile, TangentialLaw};
use pathfollow::path::file::AnyPath;
use pathfollow::path::projection::global_search;
use pathfollow::path::{Curve, TubeMap, Vector};
use pathfollow::scenario::spec::PlantSpec;
use pathfollow::scenario::{Scenario, Simulation};
use pathfollow::sim::disturbance::{
    PushMeasures, RecoverySettings, along_path, deviation, push_measures, reference_distances, run_pushed,
};
use pathfollow::sim::metrics::cross_track_distances;
use pathfollow::sim::{Controller, Log, SensorConfig, SimConfig, Simulator};
use pathfollow::system::urdf::{ShippedUrdf, UrdfArm, UrdfOptions, load_urdf_str};
use pathfollow::system::{
    ArmModel, DynamicalSystem, DynamicsTerms, EulerLagrange, KinematicsTerms, Limits, MechanicalModel, Plant,
    PushSettings, Pushed, joint_force,
};

/// The Panda with ideal torque inputs bounded by the URDF's effort limits, output at the
/// tool centre point, fingers locked half open (as the built-in, without its motors).
fn torque_panda() -> UrdfArm {
    load_urdf_str(
        ShippedUrdf::Panda.text(),
        &UrdfOptions {
            output_link: Some("panda_hand_tcp".into()),
            locked: vec![
                ("panda_finger_joint1".into(), 0.02),
                ("panda_finger_joint2".into(), 0.02),
            ],
            ..Default::default()
        },
    )
    .expect("the torque Panda")
}

/// The built-in Panda's speed reference (η2_ref, rise time) from its file.
fn speed_reference(s: &Scenario) -> (f64, f64) {
    match common::settings(s).tangential {
        TangentialLaw::SpeedPi {
            reference: SpeedProfile::SmoothStart { speed, rise_time },
            ..
        } => (speed, rise_time),
        other => panic!("the Panda's tangential law changed: {other:?}"),
    }
}

/// Where on the path the run starts: η1 of the global projection of the output at the
/// scenario's x(0), as the path follower's first projection and [`along_path`] take it.
/// (The built-in starts next to the path's self-crossing, σ(0) = σ(L/2): the branch
/// the projection picks is the one both controllers then travel.)
fn start_arclength(s: &Scenario) -> f64 {
    let model = common::urdf(s).model;
    let path = common::path3(s);
    let x0 = &common::sim(s).x0;
    let n = model.dof();
    let mut ws = model.workspace();
    let mut kin = KinematicsTerms::zeros(3, n);
    model
        .kinematics_terms(&mut ws, &x0[..n], &x0[n..], &mut kin)
        .expect("h(q0)");
    let p = global_search(
        path.curve(),
        &Vector::<3>::from_column_slice(kin.y.as_slice()),
        512,
    );
    path.arclength().along(path.curve(), p.segment, p.lambda)
}

/// The tracker's gains: the Cartesian loop (s + 20)² on every axis, the same K_p = 400,
/// K_d = 40 as the path follower's transversal PD in the Panda file; the null space
/// (s + 5)² toward mid-range; the built-in's speed reference, from where the path
/// follower starts.
fn osc_settings(s: &Scenario) -> OscSettings {
    let (speed, rise_time) = speed_reference(s);
    OscSettings {
        start: start_arclength(s),
        ..OscSettings::critically_damped(20.0, 5.0, speed, rise_time)
    }
}

/// The torque Panda's joints are the built-in's joints, in the same order, so the
/// built-in's x(0) (at rest, 2 cm off the path's start) is a state of both.
fn check_same_joints(a: &UrdfArm, b: &UrdfArm) {
    let names = |arm: &UrdfArm| arm.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(a), names(b));
}

/// The time the tracker's reference is a quarter lap in (rounded to 10 ms, on the
/// control and integration grids): the tip of a lobe of the figure eight, as far as
/// can be from its self-crossing.
fn quarter_lap(path: &AnyPath<3>, settings: &OscSettings) -> f64 {
    // s(t) − s0 = v(t − T_r/2) after the rise.
    let t = 0.25 * path.length() / settings.speed + 0.5 * settings.rise_time;
    (t * 100.0).round() / 100.0
}

/// Unit tangent and principal normal (toward the centre of curvature) of the path at
/// the tracker's reference at time t.
fn tangent_and_normal(path: &AnyPath<3>, settings: &OscSettings, t: f64) -> (Vector<3>, Vector<3>) {
    let reference = TimedReference::new(path.clone(), settings.profile(), settings.start);
    let r = reference.at(t).expect("a regular path");
    let tangent = r.ydot.normalize();
    let curvature = r.yddot - tangent * tangent.dot(&r.yddot);
    (tangent, curvature.normalize())
}

/// Largest |u_i|/u_max,i (over the bound on u_i's side) and smallest joint margin of a
/// run.
fn input_and_joint_margins(log: &Log, l: &Limits) -> (f64, f64) {
    let n = l.q_min.len();
    let mut worst_input: f64 = 0.0;
    let mut margin = f64::INFINITY;
    let mut at = vec![0.0; n];
    for k in 0..log.len() {
        for (i, u) in log.command(k).iter().enumerate() {
            let bound = if *u >= 0.0 { l.u_max[i] } else { -l.u_min[i] };
            worst_input = worst_input.max(u.abs() / bound);
        }
        l.joint_margins(&log.state(k)[..n], &mut at);
        margin = at.iter().fold(margin, |m, v| m.min(*v));
    }
    (worst_input, margin)
}

/// Max and RMS of `d` over the steps at or after `from`.
fn after(log: &Log, d: &[f64], from: f64) -> (f64, f64) {
    let v: Vec<f64> = log
        .time
        .iter()
        .zip(d)
        .filter(|(t, _)| **t >= from)
        .map(|(_, d)| *d)
        .collect();
    let max = v.iter().fold(0.0f64, |m, d| m.max(*d));
    let rms = (v.iter().map(|d| d * d).sum::<f64>() / v.len() as f64).sqrt();
    (max, rms)
}

fn recovery(t: Option<f64>) -> String {
    t.map_or("never".into(), |t| format!("{t:.3} s"))
}

fn print_push(label: &str, m: &PushMeasures) {
    let p = &m.path;
    println!(
        "  {label}: from the path: before {:.4} mm, max {:.3} mm at t = {:.3} s, at the push's end {:.3} mm, \
         max after it {:.3} mm at t = {:.3} s; back within 0.1 mm (for 0.2 s) {} after the push starts",
        1e3 * p.before,
        1e3 * p.max,
        p.max_time,
        1e3 * p.at_push_end,
        1e3 * p.max_after_push,
        p.max_after_push_time,
        recovery(p.recovery_time),
    );
    if let Some(r) = &m.reference {
        println!(
            "  {label}: from its timed reference: before {:.4} mm, max {:.3} mm at t = {:.3} s, at the push's end \
             {:.3} mm, max after it {:.3} mm; back within 0.1 mm {}",
            1e3 * r.before,
            1e3 * r.max,
            r.max_time,
            1e3 * r.at_push_end,
            1e3 * r.max_after_push,
            recovery(r.recovery_time),
        );
    }
}

#[test]
fn the_tracker_follows_its_timed_reference_on_a_perfect_torque_panda() {
    let s = common::scenario("Panda-voltage");
    let sim = common::sim(&s);
    let arm = torque_panda();
    check_same_joints(&arm, &common::urdf(&s));
    let path = common::path3(&s);
    let settings = osc_settings(&s);
    let settle = sim.measures.settle_time;
    let run = |config: SimConfig| {
        let mut tracker =
            OperationalSpaceTracker::new(arm.model.clone(), path.clone(), &settings).expect("tracker");
        let plant = Plant::perfect(arm.model.clone());
        let x0 = plant.initial_state(&sim.x0[..7], &sim.x0[7..]).expect("x0");
        let mut simulator = Simulator::new(plant, SensorConfig::exact(7), config).expect("simulator");
        simulator
            .run(&mut tracker, x0.as_slice(), sim.duration)
            .expect("run")
    };
    let log = run(sim.config);
    let to_reference = reference_distances::<3>(&log).expect("yref channels");
    let to_path = cross_track_distances(&log, path.curve());
    let (ref_max, ref_rms) = after(&log, &to_reference, settle);
    let (path_max, path_rms) = after(&log, &to_path, settle);
    let (input, margin) = input_and_joint_margins(&log, arm.model.limits());
    let travelled_laps =
        (log.channel("s_ref").expect("s_ref")[log.len() - 1] - settings.start) / path.length();
    println!(
        "tracker, perfect torque Panda, {} s at {} m/s from s0 = {:.4} m ({travelled_laps:.2} laps of {:.4} m), \
         period {} ms: from {:.1} mm off, after {settle} s ‖y − y_ref‖ max {ref_max:.3e} m, RMS {ref_rms:.3e} m; \
         distance from the path max {path_max:.3e} m, RMS {path_rms:.3e} m; largest |u_i|/effort_i {input:.3}; \
         smallest joint margin {margin:.3} rad; saturated steps {}",
        sim.duration,
        settings.speed,
        settings.start,
        path.length(),
        1e3 * sim.config.control_period,
        1e3 * to_reference[0],
        log.saturated_steps,
    );
    // The same at half the period: what is left is the zero-order hold's (the torque of
    // t_k held while gravity and Coriolis terms move on), first order in the period;
    // the continuous loop (ë + K_d ė + K_p e = 0) leaves none.
    let config = SimConfig {
        control_period: 0.5 * sim.config.control_period,
        ..sim.config
    };
    let fine = run(config);
    let (fine_max, _) = after(&fine, &reference_distances::<3>(&fine).expect("yref"), settle);
    let ratio = ref_max / fine_max;
    println!(
        "  the same at {} ms: ‖y − y_ref‖ max {fine_max:.3e} m after {settle} s: the error halves with the period (ratio {ratio:.3})",
        1e3 * config.control_period
    );
    // Tiny: below 1 % of the 1 mm the path follower is held to on this arm
    // (tests/scenario_panda.rs), and the hold's alone.
    assert!(ref_max < 1e-5, "reference error {ref_max} m after {settle} s");
    assert!(
        (1.8..2.2).contains(&ratio),
        "not first order in the period: ratio {ratio}"
    );
    assert!(path_max <= ref_max + 1e-12, "the reference is on the path");
    assert!(input < 1.0, "an input reached its effort limit: {input}");
    assert_eq!(log.saturated_steps, 0);
    assert!(margin > 0.0, "a joint left its limits: margin {margin}");
    assert!(travelled_laps > 0.9, "{travelled_laps} laps");
}

/// One pushed run: the log, the push measures, the lag behind the clock.
struct PushRun {
    label: String,
    log: Log,
    measures: PushMeasures,
    /// s_clock(t) − η1(t): how far the tool is behind the tracker's clock along the
    /// path (η1 followed continuously, [`along_path`]).
    lag: Vec<f64>,
    /// η1 of the output, followed continuously.
    eta: Vec<f64>,
    /// The plant's limits.
    limits: Limits,
    /// The steps at the push's start and end.
    k0: usize,
    k1: usize,
}

impl PushRun {
    /// The lag's change since the push started, at step k.
    fn lag_change(&self, k: usize) -> f64 {
        self.lag[k] - self.lag[self.k0]
    }

    /// The along-path speed dη1/dt, largest after the push (m/s).
    fn fastest_after_push(&self) -> f64 {
        (self.k1 + 1..self.eta.len())
            .map(|k| (self.eta[k] - self.eta[k - 1]) / (self.log.time[k] - self.log.time[k - 1]))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Runs `controller` on `plant` (from the model state `x0` = (q, q̇)) pushed by `push`,
/// with the sampled loop and sensors of `sim`, for `duration` seconds: any controller on
/// any arm plant (a torque-driven path follower is one more call).
#[allow(clippy::too_many_arguments)]
fn push_run<M: MechanicalModel, C: Controller>(
    label: &str,
    plant: Plant<M>,
    controller: &mut C,
    x0: &[f64],
    sim: &Simulation,
    push: &PushSettings,
    duration: f64,
    path: &AnyPath<3>,
    settings: &OscSettings,
) -> PushRun {
    let n = plant.model().dof();
    let limits = plant.model().limits().clone();
    let x0 = plant.initial_state(&x0[..n], &x0[n..]).expect("x0");
    let log = run_pushed(
        plant,
        push,
        sim.sensors.clone(),
        sim.config,
        controller,
        x0.as_slice(),
        duration,
    )
    .unwrap_or_else(|e| panic!("{label}: {e}"));
    let measures = push_measures(&log, path.curve(), push, &RecoverySettings::default());
    let eta = along_path(&log, path);
    let lag = log
        .time
        .iter()
        .zip(&eta)
        .map(|(t, e)| settings.start + travelled(&settings.profile(), *t) - e)
        .collect();
    let index = |t: f64| {
        log.time
            .iter()
            .position(|x| *x >= t - 1e-9)
            .unwrap_or(log.len() - 1)
    };
    let (k0, k1) = (index(push.start), index(push.end()));
    PushRun {
        label: label.into(),
        log,
        measures,
        lag,
        eta,
        limits,
        k0,
        k1,
    }
}

/// Who is pushed on which plant.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Case {
    /// The tracker on the perfect torque Panda.
    TrackerTorque,
    /// The path follower on the built-in's model and plant (DC motors, ±20 % inertia).
    FollowerBuiltin,
    /// The tracker on the built-in's model and plant.
    TrackerBuiltin,
    /// The path follower on the built-in's model as a perfect plant.
    FollowerPerfect,
}

const CASES: [Case; 4] = [
    Case::TrackerTorque,
    Case::FollowerBuiltin,
    Case::TrackerBuiltin,
    Case::FollowerPerfect,
];

impl Case {
    fn label(self) -> &'static str {
        match self {
            Case::TrackerTorque => "tracker, perfect torque Panda",
            Case::FollowerBuiltin => "path follower, built-in Panda (DC motors, ±20 % inertia)",
            Case::TrackerBuiltin => "tracker, built-in Panda (DC motors, ±20 % inertia)",
            Case::FollowerPerfect => "path follower, built-in Panda's model as a perfect plant",
        }
    }

    /// The scenario whose model and plant this case uses.
    fn scenario(self) -> Scenario {
        match self {
            Case::FollowerPerfect => {
                common::edited("Panda-voltage", |spec| spec.plant = Some(PlantSpec::Perfect))
            }
            _ => common::scenario("Panda-voltage"),
        }
    }

    /// The plant (without the push) this case runs on.
    fn plant(self) -> Plant<ArmModel> {
        match self {
            Case::TrackerTorque => Plant::perfect(torque_panda().model),
            _ => {
                let s = self.scenario();
                common::sim(&s)
                    .plant
                    .build(&common::urdf(&s).model)
                    .expect("plant")
            }
        }
    }

    /// Runs this case pushed by `push` and prints the push measures.
    fn run(self, push: &PushSettings) -> PushRun {
        let r = self.run_for(push, push.end() + 3.0);
        print_push(self.label(), &r.measures);
        r
    }

    /// Runs this case unpushed up to time t (a push of no force), to see the state the
    /// push will meet.
    fn run_quiet(self, t: f64) -> PushRun {
        let none = PushSettings {
            force: vec![0.0; 3],
            start: t,
            duration: 1.0,
        };
        self.run_for(&none, t)
    }

    /// Runs this case pushed by `push` for `duration` seconds.
    fn run_for(self, push: &PushSettings, duration: f64) -> PushRun {
        let s = self.scenario();
        let sim = common::sim(&s);
        let path = common::path3(&s);
        let settings = osc_settings(&s);
        let plant = self.plant();
        let model = common::urdf(&s).model;
        match self {
            Case::TrackerTorque | Case::TrackerBuiltin => {
                let model = controller_model(self, &model);
                let mut osc = OperationalSpaceTracker::new(model, path.clone(), &settings).expect("tracker");
                push_run(
                    self.label(),
                    plant,
                    &mut osc,
                    &sim.x0,
                    sim,
                    push,
                    duration,
                    &path,
                    &settings,
                )
            }
            Case::FollowerBuiltin | Case::FollowerPerfect => {
                let mut pf = PathFollower::new(
                    EulerLagrange::new(model.clone()),
                    path.clone(),
                    &common::settings(&s),
                    model.limits(),
                    model.dof(),
                )
                .expect("path follower");
                push_run(
                    self.label(),
                    plant,
                    &mut pf,
                    &sim.x0,
                    sim,
                    push,
                    duration,
                    &path,
                    &settings,
                )
            }
        }
    }
}

/// The model the controller of `case` uses: the torque Panda itself, or the built-in's
/// nominal model (never the plant's scaled one).
fn controller_model(case: Case, builtin: &ArmModel) -> ArmModel {
    match case {
        Case::TrackerTorque => torque_panda().model,
        _ => builtin.clone(),
    }
}

/// Λ⁻¹ = J M⁻¹ Jᵀ of `model` at (q, q̇): the tool's acceleration per unit force.
fn inverse_operational_inertia<M: MechanicalModel>(model: &M, x: &[f64]) -> Matrix3<f64> {
    let n = model.dof();
    let mut ws = model.workspace();
    let mut terms = DynamicsTerms::zeros(n, model.input_dim());
    let mut kin = KinematicsTerms::zeros(3, n);
    model
        .dynamics_terms(&mut ws, &x[..n], &x[n..2 * n], &mut terms)
        .expect("M");
    model
        .kinematics_terms(&mut ws, &x[..n], &x[n..2 * n], &mut kin)
        .expect("J");
    let m_inv_jt: DMatrix<f64> = terms
        .mass
        .clone()
        .cholesky()
        .expect("M > 0")
        .solve(&kin.jacobian.transpose());
    let l = &kin.jacobian * m_inv_jt;
    Matrix3::from_fn(|r, c| l[(r, c)])
}

/// Where y is across the path: the offset (y − σ)·N along the principal normal N at its
/// projection (positive: toward the centre of curvature, inside the bend) and the
/// curvature κ there.
fn inside_the_bend(path: &AnyPath<3>, y: &[f64]) -> (f64, f64) {
    let y = Vector::<3>::from_column_slice(&y[..3]);
    let p = global_search(path.curve(), &y, 512);
    let mut sigma = [Vector::<3>::zeros(); 3];
    path.curve().eval(p.segment, p.lambda, &mut sigma);
    let v = sigma[1].norm();
    let t = sigma[1] / v;
    let kappa_n = (sigma[2] - t * t.dot(&sigma[2])) / (v * v);
    let kappa = kappa_n.norm();
    ((y - sigma[0]).dot(&(kappa_n / kappa)), kappa)
}

#[test]
fn a_push_a_quarter_lap_in_tracker_and_path_follower() {
    let s = common::scenario("Panda-voltage");
    let path = common::path3(&s);
    let settings = osc_settings(&s);
    let t0 = quarter_lap(&path, &settings);
    let (_, normal) = tangent_and_normal(&path, &settings, t0);
    let push = PushSettings::along(normal.as_slice(), 20.0, t0, 0.2);
    println!(
        "push: 20 N along the path's principal normal ({:.3?} N) for 0.2 s at t = {t0} s (s_ref − s0 = L/4 = {:.4} m)",
        push.force,
        0.25 * path.length()
    );
    let runs: Vec<PushRun> = CASES.iter().map(|c| c.run(&push)).collect();
    for r in &runs {
        let (input, margin) = input_and_joint_margins(&r.log, &r.limits);
        println!(
            "  {}: η1 at the push {:.4} m; largest |u_i|/bound_i {input:.3}, saturated steps {}, smallest joint margin {margin:.3} rad",
            r.label,
            settings.start + travelled(&settings.profile(), t0) - r.lag[r.k0],
            r.log.saturated_steps,
        );
        // The push is met inside the input bounds and the joint limits.
        assert!(
            input < 1.0 && r.log.saturated_steps == 0,
            "{}: inputs at their bounds",
            r.label
        );
        assert!(margin > 0.0, "{}: a joint left its limits", r.label);
    }
    // Both controllers are pushed at the same place: their tools within 1 cm along the
    // path (the path follower's speed loop keeps it near the clock).
    for r in &runs[1..] {
        assert!(
            (r.lag[r.k0] - runs[0].lag[runs[0].k0]).abs() < 0.01,
            "{}",
            r.label
        );
    }
    // The tracker on a perfect model: e = y_ref − y obeys ë + K_d ė + K_p e = −Λ⁻¹(q)F
    // exactly (up to the hold) while the push lasts, and the free loop after it. Λ⁻¹
    // changes a lot as the push moves the arm (‖Λ⁻¹F‖ grows by half over the push here),
    // so the prediction integrates that equation with Λ⁻¹(q(t_k))F from the logged
    // states (held over each period, RK4), from the logged e, ė at the push's start.
    let tracker = &runs[0];
    let model = torque_panda().model;
    let channel = |name: &str| tracker.log.channel(name).expect("channel");
    let (e_log, ed_log): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (
        (0..3).map(|j| channel(&format!("e{j}"))).collect(),
        (0..3).map(|j| channel(&format!("ed{j}"))).collect(),
    );
    let e_at = |k: usize| Vector::<3>::new(e_log[0][k], e_log[1][k], e_log[2][k]);
    let (kp, kd) = (400.0, 40.0);
    let force = Vector::<3>::from_column_slice(&push.force);
    let (mut e, mut ed) = (
        e_at(tracker.k0),
        Vector::<3>::new(
            ed_log[0][tracker.k0],
            ed_log[1][tracker.k0],
            ed_log[2][tracker.k0],
        ),
    );
    let mut predicted = vec![0.0; tracker.log.len()];
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    let mut a_first = Vector::<3>::zeros();
    let mut a_largest = 0.0f64;
    let steps = tracker.log.len();
    for (k, p) in predicted.iter_mut().enumerate().skip(tracker.k0) {
        *p = e.norm();
        worst = worst.max((e - e_at(k)).norm());
        scale = scale.max(e.norm());
        if k + 1 == steps {
            break;
        }
        let t = tracker.log.time[k];
        let a = if push.is_active(t) {
            inverse_operational_inertia(&model, &tracker.log.state(k)[..14]) * force
        } else {
            Vector::<3>::zeros()
        };
        if k == tracker.k0 {
            a_first = a;
        }
        a_largest = a_largest.max(a.norm());
        let h = (tracker.log.time[k + 1] - t) / 4.0;
        let f = |e: &Vector<3>, ed: &Vector<3>| (*ed, -(ed * kd) - e * kp - a);
        for _ in 0..4 {
            let (k1e, k1v) = f(&e, &ed);
            let (k2e, k2v) = f(&(e + k1e * (h / 2.0)), &(ed + k1v * (h / 2.0)));
            let (k3e, k3v) = f(&(e + k2e * (h / 2.0)), &(ed + k2v * (h / 2.0)));
            let (k4e, k4v) = f(&(e + k3e * h), &(ed + k3v * h));
            e += (k1e + k2e * 2.0 + k3e * 2.0 + k4e) * (h / 6.0);
            ed += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        }
    }
    let pred = deviation(
        &tracker.log.time,
        &predicted,
        t0,
        t0 + 0.2,
        &RecoverySettings::default(),
    );
    let meas = tracker.measures.reference.expect("the tracker's reference");
    println!(
        "  tracker, prediction from ë + K_d ė + K_p e = −Λ⁻¹(q)F (Λ⁻¹F = {:.3?} m/s² at the start, up to {a_largest:.3} m/s²): \
         max ‖y_ref − y‖ {:.3} mm at t = {:.3} s, back within 0.1 mm {} (measured {:.3} mm at {:.3} s, {}); \
         largest ‖e − e_predicted‖ {:.3e} m ({:.2} % of the largest)",
        a_first.as_slice(),
        1e3 * pred.max,
        pred.max_time,
        recovery(pred.recovery_time),
        1e3 * meas.max,
        meas.max_time,
        recovery(meas.recovery_time),
        worst,
        100.0 * worst / scale,
    );
    // The hold (2 ms against the loop's 50 ms time constant) is the only difference.
    assert!(
        worst < 0.05 * scale,
        "the tracker's push response departs from its closed loop by {worst} m"
    );
    let (tm, tp) = (
        meas.recovery_time.expect("recovers"),
        pred.recovery_time.expect("predicted"),
    );
    assert!((tm / tp - 1.0).abs() < 0.05, "recovery {tm} s against {tp} s");
    // Every run comes back within 0.1 mm of the path within the 3 s after the push, except
    // where the model error already keeps it further before the push (then it returns to
    // that level: within twice its distance before).
    for r in &runs {
        let p = &r.measures.path;
        if p.before < 0.5e-4 {
            assert!(p.recovery_time.is_some(), "{}: not back within 0.1 mm", r.label);
        } else {
            let k_end = r.log.len() - 1;
            let end = cross_track_distances(&r.log, path.curve())[k_end];
            assert!(end < 2.0 * p.before, "{}: {end} m at the end", r.label);
        }
        assert!(
            p.max > 1e-3 && p.max > 10.0 * p.before,
            "{}: the push must show",
            r.label
        );
    }
}

#[test]
fn the_tracker_cuts_across_to_catch_its_clock_after_a_push_along_the_path() {
    let s = common::scenario("Panda-voltage");
    let path = common::path3(&s);
    let settings = osc_settings(&s);
    let t0 = quarter_lap(&path, &settings);
    let (tangent, _) = tangent_and_normal(&path, &settings, t0);
    // A push whose acceleration at the tool is along the path, against the motion:
    // F ∝ −Λ(q)T with Λ of the arm being pushed at its state at t0, so that the push
    // itself moves the tool along the tangent line, not off the path, and sets it behind
    // its clock. Each case gets the push its own arm feels this way (20 N).
    let mut runs = Vec::new();
    for case in [
        Case::TrackerTorque,
        Case::FollowerBuiltin,
        Case::TrackerBuiltin,
        Case::FollowerPerfect,
    ] {
        let idle = case.run_quiet(t0);
        let x = &idle.log.state(idle.log.len() - 1)[..14];
        let l_inv = inverse_operational_inertia(case.plant().model(), x);
        let f = -(l_inv.try_inverse().expect("Λ") * tangent);
        let push = PushSettings::along(f.as_slice(), 20.0, t0, 0.2);
        println!(
            "{}: push 20 N along −ΛT = {:.3?} N ({:.1}° from −T) for 0.2 s at t = {t0} s",
            case.label(),
            push.force,
            f.normalize().dot(&-tangent).clamp(-1.0, 1.0).acos().to_degrees()
        );
        runs.push(case.run(&push));
    }
    let mut cut_per_lag = Vec::new();
    for r in &runs {
        let p = &r.measures.path;
        let k = r
            .log
            .time
            .iter()
            .position(|t| *t == p.max_after_push_time)
            .expect("a step");
        let (inside, kappa) = inside_the_bend(&path, r.log.output(k));
        let lag = (r.k0..r.lag.len())
            .map(|k| r.lag_change(k))
            .fold(0.0f64, f64::max);
        cut_per_lag.push(p.max / lag);
        println!(
            "  {}: behind the clock by {:+.3} mm more at the push's end (up to {:.3} mm), {:+.3} mm at the run's end; \
             fastest along the path after the push {:.4} m/s (nominal {}); from the path {:.3} mm at the push's end, \
             up to {:.3} mm after it (at t = {:.3} s, {:+.3} mm toward the centre of curvature, κ = {kappa:.2} /m); \
             largest distance from the path per largest lag {:.4}",
            r.label,
            1e3 * r.lag_change(r.k1),
            1e3 * lag,
            1e3 * r.lag_change(r.lag.len() - 1),
            r.fastest_after_push(),
            settings.speed,
            1e3 * p.at_push_end,
            1e3 * p.max_after_push,
            p.max_after_push_time,
            1e3 * inside,
            p.max / lag,
        );
    }
    let tracker = &runs[0];
    let p = &tracker.measures.path;
    // Set behind its clock by the push, the tracker catches up: it runs faster than the
    // nominal speed and ends back on its clock …
    assert!(
        tracker.lag_change(tracker.k1) > 0.02,
        "the push must set it behind"
    );
    assert!(tracker.lag_change(tracker.lag.len() - 1).abs() < 1e-4);
    assert!(tracker.fastest_after_push() > 1.5 * settings.speed);
    // … and, pulled straight at a point ahead on the bend, it cuts across: after the push
    // it gets further from the path than at the push's end, on the inside of the bend …
    assert!(
        p.max_after_push > p.at_push_end,
        "no cut: {} m after against {} m at the push's end",
        p.max_after_push,
        p.at_push_end
    );
    let k = tracker
        .log
        .time
        .iter()
        .position(|t| *t == p.max_after_push_time)
        .expect("a step");
    let (inside, _) = inside_the_bend(&path, tracker.log.output(k));
    assert!(inside > 0.5 * p.max_after_push, "not inside the bend: {inside} m");
    // … while the path follower, pushed as far behind, stays on the path: on the same
    // plant the tracker leaves the path an order of magnitude more per metre of lag.
    let (follower, tracker_same_plant) = (cut_per_lag[1], cut_per_lag[2]);
    assert!(
        tracker_same_plant > 10.0 * follower,
        "distance per lag: tracker {tracker_same_plant}, path follower {follower}"
    );
}
#[test]
fn the_reference_derivatives_match_differences_of_the_reference() {
    let s = common::scenario("Panda-voltage");
    let path = common::path3(&s);
    let settings = osc_settings(&s);
    let r = pathfollow::control::osc::TimedReference::new(path.clone(), settings.profile(), 0.3);
    let h = 1e-3;
    let (mut e1, mut e2, mut e2b, mut v_scale, mut a_scale) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut n = 0;
    // Two laps and the rise, at times that keep t ± h off the rise's end (where the
    // reference jerk steps and differences are only first-order).
    let mut t = 0.0137;
    while t < 2.0 * path.length() / settings.speed {
        if (t - settings.rise_time).abs() > 2.0 * h {
            let (m, c, p) = (r.at(t - h).unwrap(), r.at(t).unwrap(), r.at(t + h).unwrap());
            e1 = e1.max(((p.y - m.y) / (2.0 * h) - c.ydot).norm());
            e2 = e2.max(((p.ydot - m.ydot) / (2.0 * h) - c.yddot).norm());
            e2b = e2b.max(((p.y - 2.0 * c.y + m.y) / (h * h) - c.yddot).norm());
            v_scale = v_scale.max(c.ydot.norm());
            a_scale = a_scale.max(c.yddot.norm());
            n += 1;
        }
        t += 0.0371;
    }
    println!(
        "timed reference, {n} times over two laps (h = {h} s): |Δy/Δt − ẏ_ref| ≤ {e1:.2e} m/s (max |ẏ_ref| {v_scale:.3}), \
         |Δẏ/Δt − ÿ_ref| ≤ {e2:.2e} m/s², |Δ²y/Δt² − ÿ_ref| ≤ {e2b:.2e} m/s² (max |ÿ_ref| {a_scale:.3})"
    );
    assert!(e1 < 1e-6 * v_scale, "ẏ_ref: {e1}");
    assert!(e2 < 1e-5 * a_scale, "ÿ_ref from ẏ_ref: {e2}");
    assert!(e2b < 1e-5 * a_scale, "ÿ_ref from y_ref: {e2b}");
}

#[test]
fn the_push_acts_as_j_transpose_f_in_the_plant_only_while_it_lasts() {
    let s = common::scenario("Panda-voltage");
    let sim = common::sim(&s);
    let arm = torque_panda();
    let model = arm.model.clone();
    let push = PushSettings {
        force: vec![12.0, -16.0, 5.0],
        start: 1.0,
        duration: 0.2,
    };
    let pushed = Pushed::new(Plant::perfect(model.clone()), push.clone()).expect("pushed");
    let mut x = pushed.initial_state(&sim.x0).expect("x0");
    for (i, v) in x[7..14].iter_mut().enumerate() {
        *v = 0.1 * (i as f64 - 3.0);
    }
    let u = [3.0, -2.0, 1.0, 0.5, -0.5, 0.2, 0.1];
    let mut ws = pushed.workspace();
    let mut at = |t: f64| {
        x[14] = t;
        let mut xdot = vec![0.0; 15];
        pushed.dynamics(&mut ws, &x, &u, &mut xdot).expect("dynamics");
        xdot
    };
    let (before, during, after) = (at(0.999), at(1.1), at(1.2));
    assert_eq!(before, after, "no force outside [t0, t0 + d)");
    assert_eq!((before[14], during[14]), (1.0, 1.0), "the clock runs at 1");
    let q = &sim.x0[..7];
    let qd: Vec<f64> = (0..7).map(|i| 0.1 * (i as f64 - 3.0)).collect();
    let mut mws = model.workspace();
    let mut terms = pathfollow::system::DynamicsTerms::zeros(7, 7);
    model.dynamics_terms(&mut mws, q, &qd, &mut terms).expect("terms");
    let dqdd = nalgebra::DVector::from_iterator(7, (7..14).map(|i| during[i] - before[i]));
    let tau = joint_force(&model, &push, q).expect("JᵀF");
    let residual = (&terms.mass * &dqdd - &tau).norm();
    let mut kin = pathfollow::system::KinematicsTerms::zeros(3, 7);
    model
        .kinematics_terms(&mut mws, q, &qd, &mut kin)
        .expect("kinematics");
    let ydot = &kin.jacobian * nalgebra::DVector::from_column_slice(&qd);
    let power_joint = tau.dot(&nalgebra::DVector::from_column_slice(&qd));
    let power_tool: f64 = (0..3).map(|r| push.force[r] * ydot[r]).sum();
    println!(
        "push witness: |M Δq̈ − JᵀF| = {residual:.2e} (|JᵀF| = {:.3} N·m); power q̇ᵀJᵀF = {power_joint:.6} W, Fᵀẏ = {power_tool:.6} W",
        tau.norm()
    );
    assert!(residual < 1e-9 * tau.norm());
    assert!((power_joint - power_tool).abs() < 1e-12 * (1.0 + power_tool.abs()));
    // Settings errors name the setting.
    let bad = |p: PushSettings| {
        Pushed::new(Plant::perfect(model.clone()), p)
            .expect_err("invalid")
            .to_string()
    };
    let e = bad(PushSettings {
        force: vec![1.0, 2.0],
        ..push.clone()
    });
    assert!(e.contains("push.force"), "{e}");
    let e = bad(PushSettings {
        duration: 0.0,
        ..push.clone()
    });
    assert!(e.contains("push.duration"), "{e}");
    let e = bad(PushSettings {
        start: f64::NAN,
        ..push
    });
    assert!(e.contains("push.start"), "{e}");
}
