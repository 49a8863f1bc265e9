//! Shared test fixtures: the built-in scenarios and their pieces, the reference paths of
//! SPEC-NOTES §4 read from the built-in files.
#![allow(dead_code)]

use pathfollow::control::ControllerSettings;
use pathfollow::path::Vector;
use pathfollow::path::file::{AnyPath, PathByDimension};
use pathfollow::path::spline::{Spline, SplineOptions};
use pathfollow::scenario::built::{ControllerChoice, Robot};
use pathfollow::scenario::spec::ScenarioSpec;
use pathfollow::scenario::{Scenario, Simulation, builtin};
use pathfollow::system::CpmArm;
use pathfollow::system::mobile::MobileManipulator;
use pathfollow::system::urdf::UrdfArm;

/// The built-in `name`.
pub fn scenario(name: &str) -> Scenario {
    builtin::load(name).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The built-in `name` with its spec edited by `edit`.
pub fn edited(name: &str, edit: impl FnOnce(&mut ScenarioSpec)) -> Scenario {
    scenario(name)
        .edited(edit)
        .unwrap_or_else(|e| panic!("{name} edited: {e}"))
}

/// The simulation of a scenario.
pub fn sim(s: &Scenario) -> &Simulation {
    s.simulation().expect("a simulation")
}

/// The framed path of a scenario in R³.
pub fn path3(s: &Scenario) -> AnyPath<3> {
    match &sim(s).path.loaded().expect("a curve").path {
        PathByDimension::P3(p) => p.clone(),
        other => panic!("the path is in R^{}", other.dimension()),
    }
}

/// The path follower's settings of a scenario.
pub fn settings(s: &Scenario) -> ControllerSettings {
    match &sim(s).controller {
        ControllerChoice::PathFollowing(c) => c.clone(),
        other => panic!("not the path follower: {other:?}"),
    }
}

/// The CPM of a fixed-base scenario.
pub fn cpm(s: &Scenario) -> CpmArm {
    match &sim(s).robot {
        Robot::Cpm(a) => a.clone(),
        _ => panic!("not the CPM"),
    }
}

/// The URDF arm of a fixed-base scenario.
pub fn urdf(s: &Scenario) -> UrdfArm {
    match &sim(s).robot {
        Robot::Urdf(a) => a.clone(),
        _ => panic!("not a URDF arm"),
    }
}

/// The CPM on its base of a mobile scenario.
pub fn mobile_cpm(s: &Scenario) -> MobileManipulator<CpmArm> {
    match &sim(s).robot {
        Robot::MobileCpm(m) => (**m).clone(),
        _ => panic!("not the CPM on a base"),
    }
}

fn waypoints(name: &str) -> Vec<Vector<3>> {
    let spec = scenario(name).spec;
    let w = spec.path.and_then(|p| p.waypoints).expect("waypoints");
    w.iter().map(|r| Vector::<3>::from_column_slice(r)).collect()
}

/// S3 waypoints: t_k = 2πk/14, k = 0..14 (the last equals the first), from the S3 file.
pub fn s3_waypoints() -> Vec<Vector<3>> {
    waypoints("S3")
}

/// S7 waypoints: t_k = 2πk/12, k = 0..12, from the S7 file.
pub fn s7_waypoints() -> Vec<Vector<3>> {
    waypoints("S7")
}

/// The closed quintic through the S3 waypoints.
pub fn s3_spline() -> Spline<3> {
    let mut w = s3_waypoints();
    w[14] = w[0];
    Spline::new(&w, SplineOptions::closed()).expect("S3 spline")
}

/// The closed quintic through the S7 waypoints.
pub fn s7_spline() -> Spline<3> {
    let mut w = s7_waypoints();
    w[12] = w[0];
    Spline::new(&w, SplineOptions::closed()).expect("S7 spline")
}

/// A small deterministic pseudo-random sequence in [−1, 1) (no dependency needed).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    pub fn vector<const P: usize>(&mut self) -> Vector<P> {
        Vector::<P>::from_fn(|_, _| self.next())
    }
}

/// The exactness witness of the decoupling (issue 4) for a closed loop sampled by
/// `simulate_continuous` on a perfect model with the transversal PD `(kp, kd)` and the
/// speed PI `(pi_kp, pi_ki)` toward `speed`, both critically damped: ξ1 on each
/// transversal axis follows (ξ0 + (ξ̇0 + ωξ0)t)e^{−ωt}, ω = k_d/2, from its own start, and
/// η2 follows η2_ref − e0(1 − ω_η t)e^{−ω_η t}, ω_η = k_p/2 (ë + k_p ė + k_i e = 0 with
/// ė(0) = −k_p e(0): the integral starts at 0), both to 1e-6 relative. `label` names
/// the arm in the output.
pub fn assert_designed_response(
    samples: &[pathfollow::control::continuous::ContinuousSample<3>],
    (kp, kd): (f64, f64),
    (pi_kp, pi_ki): (f64, f64),
    speed: f64,
    label: &str,
) {
    let w = kd / 2.0;
    assert!((w * w - kp).abs() < 1e-12, "the PD must be critically damped");
    let w_eta = pi_kp / 2.0;
    assert!(
        (w_eta * w_eta - pi_ki).abs() < 1e-12,
        "the PI must be critically damped"
    );
    let designed_xi = |x0: f64, v0: f64, t: f64| (x0 + (v0 + w * x0) * t) * (-w * t).exp();
    let first = &samples[0].report.tube;
    for axis in 1..=2 {
        let (x0, v0) = (first.yhat[axis], first.yhat_dot[axis]);
        assert!(
            x0.abs() > 1e-4,
            "the start must be off the path on axis {axis}: ξ1 = {x0}"
        );
        let scale = samples
            .iter()
            .fold(0.0f64, |m, s| m.max(designed_xi(x0, v0, s.t).abs()));
        let worst = samples.iter().fold(0.0f64, |m, s| {
            m.max((s.report.tube.yhat[axis] - designed_xi(x0, v0, s.t)).abs())
        });
        println!(
            "{label} axis {axis}: max |ξ1 − designed| / max|ξ1| = {:.3e} over {} samples",
            worst / scale,
            samples.len()
        );
        assert!(
            worst / scale < 1e-6,
            "{label} axis {axis}: ξ1 departs from the designed response by {:e} relative",
            worst / scale
        );
    }
    let e0 = speed - first.yhat_dot[0];
    assert!(e0.abs() > 0.01, "the start must have a speed error");
    let worst = samples.iter().fold(0.0f64, |m, s| {
        let designed = speed - e0 * (1.0 - w_eta * s.t) * (-w_eta * s.t).exp();
        m.max((s.report.tube.yhat_dot[0] - designed).abs())
    });
    println!("{label} η2: max |η2 − PI design| = {worst:.3e} m/s (initial error {e0:.3} m/s)");
    assert!(
        worst < 1e-6 * e0.abs(),
        "{label}: η2 departs from the PI design by {worst:e}"
    );
}

/// A mobile manipulator's run: the log, the §5 measures, the mobile measures.
pub struct MobileRun {
    /// Every control step.
    pub log: pathfollow::sim::Log,
    /// The §5 measures.
    pub measures: pathfollow::sim::metrics::Measures,
    /// Heading, per-lap bounds, steering, reversals, waist.
    pub mobile: pathfollow::experiment::MobileMeasures,
    /// The model's warnings.
    pub warnings: Vec<String>,
}

/// Runs a mobile scenario.
pub fn mobile_run(s: &Scenario) -> MobileRun {
    let o =
        pathfollow::experiment::run(s, Default::default()).unwrap_or_else(|e| panic!("{}: {e}", s.name()));
    MobileRun {
        measures: o.measures.expect("measures"),
        mobile: o.extras.mobile.expect("mobile measures"),
        warnings: o.extras.warnings,
        log: o.log,
    }
}

/// The time `laps` laps of the scenario's path take at its speed reference, plus 3 s.
pub fn laps(s: &Scenario, laps: f64) -> f64 {
    use pathfollow::path::TubeMap;
    let speed = sim(s).measures.speed_reference.expect("a speed reference");
    laps * path3(s).length() / speed + 3.0
}

/// `name`'s file with the model error, real base and sensors of `errors`'s file (its
/// `[plant]` and `[simulation.sensors]` tables) and `edit` applied.
pub fn with_errors_of(name: &str, errors: &str, edit: impl FnOnce(&mut ScenarioSpec)) -> Scenario {
    let from = scenario(errors).spec;
    edited(name, |spec| {
        spec.plant = from.plant.clone();
        let sensors = from.simulation.as_ref().expect("simulation").sensors.clone();
        spec.simulation.as_mut().expect("simulation").sensors = sensors;
        edit(spec);
    })
}

/// The Panda-glue bead of issue 17: (0.5 + 0.1 sin 2t, R sin φ, 0.20 + R cos φ),
/// φ = 0.3 sin t, R = 0.35, through t_k = 2πk/28, closed; keyframes with the tool's z-axis
/// into the cylinder, −(0, sin φ, cos φ), and x along the cylinder's axis.
pub fn glue_tube(free_axis: Option<usize>) -> pathfollow::path::pose::PoseTube<Spline<3>> {
    let radius = 0.35;
    let n = 28;
    let mut points = Vec::new();
    let mut keyframes = Vec::new();
    for k in 0..=n {
        let t = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        let phi = 0.3 * t.sin();
        points.push(Vector::<3>::new(
            0.5 + 0.1 * (2.0 * t).sin(),
            radius * phi.sin(),
            0.20 + radius * phi.cos(),
        ));
        if k < n {
            let z = -nalgebra::Vector3::new(0.0, phi.sin(), phi.cos());
            let x = nalgebra::Vector3::x();
            keyframes.push(nalgebra::Matrix3::from_columns(&[x, z.cross(&x), z]));
        }
    }
    points[n] = points[0];
    let spline = Spline::new(&points, SplineOptions::closed()).expect("spline");
    let orientation =
        pathfollow::path::orientation::OrientationPath::along(&spline, &keyframes).expect("keyframes");
    let position = pathfollow::path::FramedPath::new(
        spline,
        pathfollow::path::frame::FrameChoice::Auto,
        pathfollow::path::projection::ProjectionSettings::default(),
    )
    .expect("frame");
    pathfollow::path::pose::PoseTube::new(position, orientation, free_axis).expect("pose tube")
}

/// The pose tube of a scenario with a pose path (`[path.orientation]`).
pub fn pose_tube(s: &Scenario) -> pathfollow::path::pose::PoseTube<pathfollow::path::any::AnyCurve<3>> {
    sim(s)
        .path
        .loaded()
        .and_then(pathfollow::path::file::LoadedPath::pose_tube)
        .expect("a pose path")
        .expect("its pose tube")
}
