//! The witnesses of the decoupling (issue 4): on a perfect model the closed loop is the
//! designed linear system — exactness off the path, invariance on it.

mod common;

use pathfollow::control::continuous::simulate_continuous;
use pathfollow::control::outer::{AlongPath, SpeedAlongPath, SpeedProfile, TangentialLaw, TransversalLaw};
use pathfollow::control::{ControllerSettings, PathFollower};
use pathfollow::path::frame::FrameChoice;
use pathfollow::path::projection::ProjectionSettings;
use pathfollow::path::spline::Spline;
use pathfollow::path::{Curve, FramedPath, TubeMap, Vector};
use pathfollow::sim::{IntegratorConfig, Log, SensorConfig, SimConfig, Simulator};
use pathfollow::system::params::DEG;
use pathfollow::system::uncertainty::Plant;
use pathfollow::system::{CpmArm, CpmOutput, EulerLagrange, MechanicalModel};

const KP: f64 = 16.0;
const KD: f64 = 8.0;
const PI_KP: f64 = 4.0;
const PI_KI: f64 = 4.0;
const SPEED: f64 = 0.1;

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
        redundancy: Default::default(),
        saturate: false,
        singularity: None,
        along_path: None,
        joint_path: None,
    }
}

fn s3() -> FramedPath<3, Spline<3>> {
    FramedPath::new(
        common::s3_spline(),
        FrameChoice::Auto,
        ProjectionSettings::default(),
    )
    .expect("S3")
}

struct Start {
    controller: PathFollower<3, EulerLagrange<CpmArm>, FramedPath<3, Spline<3>>>,
    plant: Plant<CpmArm>,
    x0: Vec<f64>,
}

/// The CPM-like arm (P = 3, tool point) on S3 with a perfect plant, started `offset` off
/// the path point at arclength `s0`, moving along the tangent at `tangent_speed`.
fn start(s0: f64, offset: Vector<3>, tangent_speed: f64) -> Start {
    start_with(&settings(), s0, offset, tangent_speed)
}

/// [`start`] with other controller settings.
fn start_with(settings: &ControllerSettings, s0: f64, offset: Vector<3>, tangent_speed: f64) -> Start {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let path = s3();
    let (k, l) = path.arclength().locate(path.curve(), s0);
    let mut d = [Vector::<3>::zeros(); 2];
    path.curve().eval(k, l, &mut d);
    let y0 = d[0] + offset;
    let q0 = arm
        .tool_ik_wrist_joint(&[y0[0], y0[1], y0[2]], 30.0 * DEG, true)
        .expect("IK of the start");
    // Least-norm joint velocity giving the output velocity speed·e1.
    let mut ws = arm.workspace();
    let mut kin = pathfollow::system::KinematicsTerms::zeros(3, 4);
    arm.kinematics_terms(&mut ws, &q0, &[0.0; 4], &mut kin)
        .expect("kinematics");
    let j = &kin.jacobian;
    let e1 = d[1].normalize() * tangent_speed;
    let qd0 = j.transpose()
        * (j * j.transpose()).try_inverse().expect("regular J")
        * nalgebra::DVector::from_column_slice(e1.as_slice());
    let limits = arm.limits().clone();
    let controller =
        PathFollower::new(EulerLagrange::new(arm.clone()), path, settings, &limits, 4).expect("controller");
    let plant = Plant::perfect(arm);
    let x0 = plant
        .initial_state(&q0, qd0.as_slice())
        .expect("x0")
        .as_slice()
        .to_vec();
    Start {
        controller,
        plant,
        x0,
    }
}

/// The same start run through the sampled-data simulator (zero-order hold at `period`).
fn sampled(start: Start, period: f64, duration: f64) -> Log {
    let Start {
        mut controller,
        plant,
        x0,
    } = start;
    let config = SimConfig {
        control_period: period,
        integrator: IntegratorConfig::Rk4 {
            max_step: period / 10.0,
        },
        saturate: false,
    };
    let mut sim = Simulator::new(plant, SensorConfig::exact(4), config).expect("simulator");
    sim.run(&mut controller, &x0, duration).expect("simulation")
}

/// ξ(t) of s² + k_d s + k_p = 0 (critically damped here: ω = 4) from (ξ0, ξ̇0).
fn designed_xi(x0: f64, v0: f64, t: f64) -> f64 {
    let w = KD / 2.0;
    assert!((w * w - KP).abs() < 1e-12);
    (x0 + (v0 + w * x0) * t) * (-w * t).exp()
}

#[test]
fn xi_follows_the_designed_linear_response_off_the_path() {
    let mut s = start(0.3, Vector::<3>::new(0.004, -0.006, 0.008), 0.05);
    let samples =
        simulate_continuous(&mut s.controller, &s.plant, &s.x0, 2.0, 5e-5, 20).expect("closed loop");
    common::assert_designed_response(&samples, (KP, KD), (PI_KP, PI_KI), SPEED, "S3");
}

/// A speed that varies along the path: v(s) = 0.1 + 0.04 sin(2π s / L) m/s.
struct Wavy {
    length: f64,
}

impl SpeedAlongPath for Wavy {
    fn speed_at(&self, s: f64) -> (f64, f64) {
        let w = 2.0 * std::f64::consts::PI / self.length;
        (0.1 + 0.04 * (w * s).sin(), 0.04 * w * (w * s).cos())
    }
}

/// With η2_ref = v(η1), a speed planned along the path, the speed error e = v(η1) − η2
/// still follows the PI's linear design e0 (1 − ωt) e^(−ωt) on a perfect model: the
/// feed-forward is v'(η1) η2, the derivative of the reference along the closed loop.
#[test]
fn a_speed_along_the_path_keeps_the_tangential_response_exactly_linear() {
    let length = s3().length();
    let profile = Wavy { length };
    let mut along = settings();
    along.along_path = Some(AlongPath(std::sync::Arc::new(Wavy { length })));
    let mut s = start_with(&along, 0.3, Vector::<3>::new(0.004, -0.006, 0.008), 0.05);
    let samples =
        simulate_continuous(&mut s.controller, &s.plant, &s.x0, 2.0, 5e-5, 20).expect("closed loop");
    let w = PI_KP / 2.0;
    let error = |k: usize| {
        let tube = &samples[k].report.tube;
        profile.speed_at(tube.yhat[0]).0 - tube.yhat_dot[0]
    };
    let e0 = error(0);
    assert!(e0.abs() > 0.01, "the start must have a speed error: {e0}");
    let worst = (0..samples.len()).fold(0.0f64, |m, k| {
        let t = samples[k].t;
        m.max((error(k) - e0 * (1.0 - w * t) * (-w * t).exp()).abs())
    });
    let (lo, hi) = samples.iter().fold((f64::MAX, 0.0f64), |(lo, hi), x| {
        let v = x.report.tube.yhat_dot[0];
        (lo.min(v), hi.max(v))
    });
    println!(
        "along the path: max |e − PI design| = {worst:.3e} m/s (e0 = {e0:.3} m/s; η2 in [{lo:.4}, {hi:.4}])"
    );
    assert!(
        worst < 1e-6 * e0.abs(),
        "the speed error departs from the design by {worst:e}"
    );
    // The speed really varies (the witness would be empty on a constant profile).
    assert!(hi - lo > 0.05, "η2 spans only [{lo}, {hi}]");
}

#[test]
fn a_motion_started_on_the_path_stays_on_it() {
    let mut s = start(0.1, Vector::<3>::zeros(), SPEED);
    let samples =
        simulate_continuous(&mut s.controller, &s.plant, &s.x0, 20.0, 1e-4, 10).expect("closed loop");
    let worst = samples
        .iter()
        .fold(0.0f64, |m, s| m.max(s.report.tube.projection.distance));
    println!("invariance: max cross-track error over 20 s = {worst:.3e} m");
    assert!(worst < 1e-9, "left the path by {worst:e} m");
    let last = samples.last().expect("samples").report.tube;
    assert!(
        last.yhat[0] > 0.1 + 1.5 || last.yhat[0] < 1.0,
        "it must move along the path (η1 = {})",
        last.yhat[0]
    );
}

#[test]
fn the_sampled_loop_departs_from_the_design_by_the_hold() {
    // Not exactness: the figure of how far a 1 ms zero-order hold is from the ideal loop
    // on this plant (its motors' mechanical time constants are ≈ 33 ms, params.rs); it
    // must still converge.
    let log = sampled(
        start(0.3, Vector::<3>::new(0.004, -0.006, 0.008), 0.05),
        1e-3,
        3.0,
    );
    let d = log.channel("distance").expect("distance");
    let (first, last) = (d[0], d[d.len() - 1]);
    println!("sampled 1 ms: distance {first:.3e} m → {last:.3e} m after 3 s");
    // The ideal loop would be at e^{−12} of the start; the hold leaves a residue that the
    // PD alone does not remove (what the robust law of (3.20) is for).
    assert!(
        last < 0.2 * first,
        "no convergence under a 1 ms hold: {first} → {last}"
    );
}

/// max over the first `horizon` seconds of |ξ1 − designed| / max|designed|, both axes.
fn sampled_departure(period: f64, horizon: f64) -> f64 {
    let log = sampled(
        start(0.3, Vector::<3>::new(0.004, -0.006, 0.008), 0.05),
        period,
        horizon,
    );
    let mut worst = 0.0f64;
    for axis in 1..=2 {
        let xi = log.channel(&format!("xi1_{axis}")).expect("xi1");
        let xid = log.channel(&format!("xi2_{axis}")).expect("xi2");
        let (x0, v0) = (xi[0], xid[0]);
        let scale = log
            .time
            .iter()
            .fold(0.0f64, |m, &t| m.max(designed_xi(x0, v0, t).abs()));
        let dev = log
            .time
            .iter()
            .zip(&xi)
            .fold(0.0f64, |m, (&t, &x)| m.max((x - designed_xi(x0, v0, t)).abs()));
        worst = worst.max(dev / scale);
    }
    worst
}

#[test]
fn the_sampled_loop_converges_to_the_design_at_first_order_in_the_period() {
    // Under a zero-order hold u is constant over a period while α(x), β(x) move, so the
    // realized ξ̈ differs from v by O(T): the sampled loop approaches the exact linear
    // response as T → 0 at first order. This ties the 1 ms sampled loop to the exact
    // continuous witness above (the hold, not a derivative, is what separates them).
    let periods = [4e-3, 2e-3, 1e-3, 5e-4];
    let departures: Vec<f64> = periods.iter().map(|&t| sampled_departure(t, 1.0)).collect();
    for (t, d) in periods.iter().zip(&departures) {
        println!(
            "period {:.1} ms: max |ξ1 − designed| / max|ξ1| = {d:.3e}",
            t * 1e3
        );
    }
    for w in departures.windows(2) {
        let order = (w[0] / w[1]).log2();
        println!("observed order {order:.3}");
        assert!(
            (0.8..1.2).contains(&order),
            "the departure must halve with the period (first order): order {order}"
        );
    }
}
