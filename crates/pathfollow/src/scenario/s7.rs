//! S7 (SPEC-NOTES §4; thesis Example 5, Figures 5.3–5.8): the CPM-like arm on a
//! differential-drive base (Clearpath Husky-like, (2.16)–(2.18)), p = 3, follows the
//! closed planar figure-eight at z = 0.4 m at η2_ref = 0.1 m/s with one controller for arm
//! and base: the decoupling of E1/E6 on the split of [`MobileManipulator`], the PI (3.17)
//! and robust (3.20) outer loops and the redundancy resolution (5.21)–(5.25) with the
//! bias (5.22)–(5.24): arm joints toward their ranges (the waist toward 10° by the
//! artificial range 0–20°), base effort minimized. ρ = 0 (the base orbits the end-effector
//! and θ grows without bound) against ρ = −10 (bounded).
//!
//! The arm is mounted with yaw −90° on the base so that the waist angle is measured
//! from the vehicle's right, as in the thesis (10°: the arm faces right; 90°: ahead;
//! 160°: left). The same machinery runs S8 ([`super::s8`], car-like base) and S9
//! ([`super::s9`], waist 90° and 160°): see [`run_mobile`].

use serde::Serialize;

use crate::control::outer::{SpeedProfile, TangentialLaw, TransversalLaw};
use crate::control::redundancy::{BiasSettings, RedundancySettings};
use crate::control::{ControllerSettings, PathFollower};
use crate::path::frame::FrameChoice;
use crate::path::projection::ProjectionSettings;
use crate::path::spline::{Spline, SplineOptions};
use crate::path::{Curve, FramedPath, TubeMap, Vector};
use crate::sim::metrics::{MeasureSettings, Measures, measure};
use crate::sim::{
    IntegratorConfig, JointSensor, Log, SensorConfig, SimConfig, Simulator, Timed, VelocitySource,
};
use crate::system::mobile::{BaseEffects, MobileManipulator, MobilePlant, MobileSettings};
use crate::system::params::DEG;
use crate::system::uncertainty::Plant;
use crate::system::vehicle::Vehicle;
use crate::system::{CpmArm, CpmOutput};

use super::ScenarioError;

/// η2_ref of S7–S9 (m/s).
pub const SPEED: f64 = 0.1;
/// The control period (s).
pub const PERIOD: f64 = 0.02;
/// Mounting yaw of the arm on the base: the waist angle counts from the vehicle's right.
pub const MOUNT_YAW: f64 = -90.0 * DEG;
/// Where the arm sits on the Husky-like base (S7, S9): 12 cm behind the middle of the
/// axle (the thesis does not say). With the waist near its preferred 10° the tool is then
/// close to the axle line, where the base can turn about the tool without moving it: the
/// internal motion that ρ = 0 leaves undamped and that makes the base orbit
/// (Example 5). With the arm over the axle centre (tool 10 cm ahead of the axle line) the
/// ρ = 0 run settles instead. Measured with the gains of [`settings`] over 3 laps, the
/// base started facing against the path ([`START_HEADING`]): at 10 cm behind, ρ = −10
/// loses the path; at 11 and 12 cm ρ = 0 orbits (Δθ = 910 and 450 rad) while ρ = −10
/// stays bounded; from 14 cm on neither orbits. So the orbit of Figures 5.3–5.5 needs this
/// geometry; see `tests/scenario_s7.rs`.
pub const HUSKY_MOUNT: [f64; 2] = [-0.12, 0.0];
/// S7's initial base heading relative to the path tangent: π, the base backs along the
/// path. With the arm behind the axle the tool then leads the motion, as it settles to
/// anyway: started facing forward, the base turns about once in the first lap and the
/// elbow passes its limit by 3.4° on the way (46 steps before convergence).
pub const START_HEADING: f64 = std::f64::consts::PI;

/// The S7–S9 waypoints: t_k = 2πk/12, (1.5 sin 2t_k, 1.5 + 1.4 sin t_k, 0.4).
pub fn waypoints() -> Vec<Vector<3>> {
    (0..=12)
        .map(|k| {
            let t = std::f64::consts::TAU * (k % 12) as f64 / 12.0;
            Vector::<3>::new(1.5 * (2.0 * t).sin(), 1.5 + 1.4 * t.sin(), 0.4)
        })
        .collect()
}

/// The S7–S9 path: the closed quintic through [`waypoints`] with the automatic frame
/// (planar, Remark 4.1.2: the curvature changes sign).
pub fn path() -> Result<FramedPath<3, Spline<3>>, ScenarioError> {
    let spline = Spline::new(&waypoints(), SplineOptions::closed())?;
    Ok(FramedPath::new(
        spline,
        FrameChoice::Auto,
        ProjectionSettings::default(),
    )?)
}

/// Options of an S7–S9 run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MobileOptions {
    /// ρ of (5.1).
    pub rho: f64,
    /// Preferred waist angle (rad): the bias range is this ±10°.
    pub waist: f64,
    /// Simulated time (s).
    pub duration: f64,
    /// Arm with model error (the S3 plant), a lagging base with wheel-speed limits, the
    /// CPM's encoders and odometry noise (true), or the nominal model with exact sensing.
    pub model_error: bool,
    /// Time constant of the base's velocity loop (s), with `model_error`.
    pub base_lag: f64,
    /// Start of the "after convergence" window (s).
    pub settle_time: f64,
    /// The plant's steering stops at its limits.
    pub steering_stops: bool,
    /// Where the arm sits on the body (m): (0, 0) is the base's reference point (the
    /// middle of the driven axle).
    pub mount_offset: [f64; 2],
    /// Initial base velocity γ_b(0) (the first δ_b entries are used): a kick of the
    /// internal dynamics.
    pub initial_gamma: [f64; 3],
    /// The base's initial heading relative to the path tangent (rad): 0 faces along the
    /// path, π against it ([`START_HEADING`] for S7).
    pub initial_heading: f64,
    /// Where on the path the tool starts.
    pub start: PathStart,
}

/// Where the tool starts: `normal_offset` (m, left of the tangent in the horizontal plane)
/// off the path point at (`segment`, `lambda`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathStart {
    /// Segment of the path.
    pub segment: usize,
    /// λ on the segment.
    pub lambda: f64,
    /// Offset from the path, left of the tangent (m).
    pub normal_offset: f64,
}

impl Default for PathStart {
    /// S7's and S9's start: 3 cm left of the path, λ = 1.0 into segment 6 (the lower
    /// lobe). At the path's first point its two passes nearly touch (tangents 0.6° apart),
    /// so a start there would leave the lobe to the first global projection, and with
    /// sensor noise to the noise draw; here the other pass is 0.43 m away.
    fn default() -> Self {
        PathStart {
            segment: 6,
            lambda: 1.0,
            normal_offset: 0.03,
        }
    }
}

impl Default for MobileOptions {
    fn default() -> Self {
        MobileOptions {
            rho: -10.0,
            waist: 10.0 * DEG,
            duration: 130.0,
            model_error: false,
            base_lag: 0.05,
            settle_time: 20.0,
            steering_stops: true,
            mount_offset: HUSKY_MOUNT,
            initial_gamma: [0.0; 3],
            initial_heading: 0.0,
            start: PathStart::default(),
        }
    }
}

impl MobileOptions {
    /// S7's options: the defaults with the base backing along the path at the start
    /// ([`START_HEADING`]).
    pub fn s7() -> Self {
        MobileOptions {
            initial_heading: START_HEADING,
            ..Default::default()
        }
    }
}

pub use super::mobile_measures::{LapBounds, MobileMeasures};
use super::mobile_measures::{MobileMeasureSettings, mobile_measures};

/// What an S7–S9 run returns.
#[derive(Debug, Clone)]
pub struct MobileRun {
    /// Every control step.
    pub log: Log,
    /// The §5 measures.
    pub measures: Measures,
    /// Base and arm measures.
    pub mobile: MobileMeasures,
    /// Warnings of the model (ρ ≥ 0).
    pub warnings: Vec<String>,
    /// The options.
    pub options: MobileOptions,
}

/// The controller settings of S7–S9: PI (3.17) on η2, robust (3.20) with integral action
/// on ξ, (5.25) with the joint-limit bias, the waist's preferred range and
/// the input weights `weights`.
pub fn settings(waist: f64, weights: Vec<f64>) -> ControllerSettings {
    ControllerSettings {
        // (s + 10)² on the speed error. The former k_p = k_i = 4 let the model error of
        // the arm and the lagging base swing η2 between 0.02 and 0.19 m/s (S8-error:
        // speed error RMS 0.035 m/s against 0.003 now), and the cross-track error with it.
        tangential: TangentialLaw::speed_pi_double_pole(
            10.0,
            SpeedProfile::SmoothStart {
                speed: SPEED,
                rise_time: 2.0,
            },
        ),
        // (s + 8)³ on each transversal axis with ρ = 1 m/s² in a 10 mm boundary layer.
        // The former S3-style gains (K = (150, 25), ρ/μ = 1000 s⁻²) chattered by 3–13 %
        // duty at the 20 ms hold even on the nominal model; (s + 10)³ and faster amplify
        // the odometry noise of the model-error runs into > 0.5 % duty.
        transversal: TransversalLaw::robust_triple_pole(2, 8.0, 1.0, 0.01),
        redundancy: RedundancySettings {
            weights,
            bias: BiasSettings::PreferredRanges {
                ranges: vec![(0, waist - 10.0 * DEG, waist + 10.0 * DEG)],
            },
            ..Default::default()
        },
        saturate: true,
    }
}

/// The mobile manipulator of S7 and S9: the CPM-like arm (tool point) on `vehicle` at
/// [`HUSKY_MOUNT`], p = 3.
pub fn system(vehicle: Vehicle, rho: f64) -> Result<MobileManipulator<CpmArm>, ScenarioError> {
    system_mounted(vehicle, rho, HUSKY_MOUNT)
}

/// [`system`] with the arm at `mount_offset` on the body.
pub fn system_mounted(
    vehicle: Vehicle,
    rho: f64,
    mount_offset: [f64; 2],
) -> Result<MobileManipulator<CpmArm>, ScenarioError> {
    let db = vehicle.mobility();
    MobileManipulator::new(
        CpmArm::representative(CpmOutput::ToolPoint),
        vehicle,
        MobileSettings {
            rho,
            p: 3,
            orientation: Vec::new(),
            mount_offset,
            mount_yaw: MOUNT_YAW,
            base_input_limit: vec![20.0; db],
        },
    )
    .map_err(|e| ScenarioError::Setup(format!("mobile manipulator: {e}")))
}

/// The start: the tool at `start` off the path, the waist at its preferred angle, the arm
/// reaching 0.6 m, the base at rest, its heading the path tangent's turned by `heading`
/// (0: facing along the path).
pub fn initial_state(
    sys: &MobileManipulator<CpmArm>,
    path: &FramedPath<3, Spline<3>>,
    waist: f64,
    heading: f64,
    start: &PathStart,
) -> Result<Vec<f64>, ScenarioError> {
    let segments = path.curve().segment_count();
    if start.segment >= segments || !start.lambda.is_finite() || !start.normal_offset.is_finite() {
        return Err(ScenarioError::Setup(format!(
            "S7 start: segment {} of {segments}, λ = {}, offset = {} m",
            start.segment, start.lambda, start.normal_offset
        )));
    }
    let mut d = [Vector::<3>::zeros(); 2];
    path.curve().eval(start.segment, start.lambda, &mut d);
    let t = d[1].normalize();
    let normal = Vector::<3>::new(-t[1], t[0], 0.0);
    let y0 = d[0] + normal * start.normal_offset;
    let reach = 0.6;
    let h = [reach * waist.cos(), reach * waist.sin(), y0[2]];
    let q0 = sys
        .arm()
        .tool_ik_wrist_joint(&h, 30.0 * DEG, true)
        .ok_or_else(|| ScenarioError::Setup("S7 start: no inverse kinematics for the tool".into()))?;
    let theta = t[1].atan2(t[0]) + heading;
    // y₁₂ = R(θ)(R(φ)h₁₂ + p_m) + x_b solved for x_b.
    let pose = super::models::base_for_tool(sys.settings(), [y0[0], y0[1]], theta, &h);
    let steer = vec![0.0; sys.vehicle().steerability()];
    Ok(sys.state(&q0, pose, &steer, &[0.0; 4], &vec![0.0; sys.vehicle().mobility()])?)
}

/// The arm plant with the model error of S3 (masses +25 %, motor constants −15 %,
/// damping +20 %, friction, deadband).
fn arm_plant(arm: &CpmArm, model_error: bool) -> Result<Plant<CpmArm>, ScenarioError> {
    if model_error {
        super::s3::plant(arm)
    } else {
        Ok(Plant::perfect(arm.clone()))
    }
}

/// Sensors: exact, or the CPM's encoders on the arm and odometry noise on the base
/// (σ = 1 mm and 0.5 mrad on the pose, 2 mm/s and 2 mrad/s on γ_b, 2 mrad/s on q̇;
/// representative of wheel odometry fused with an IMU as on the Husky, §5.3.2).
fn sensors(sys: &MobileManipulator<CpmArm>, model_error: bool) -> SensorConfig {
    let l = sys.layout();
    let d = l.config_dim();
    if !model_error {
        return SensorConfig::exact(d);
    }
    let arm = SensorConfig::cpm_encoders(sys.arm().model());
    let mut joints = arm.joints.clone();
    joints.extend(std::iter::repeat_n(JointSensor::Exact, d - l.dof));
    let mut position_noise = vec![0.0; d];
    position_noise[l.base()] = 1e-3;
    position_noise[l.base() + 1] = 1e-3;
    position_noise[l.heading()] = 5e-4;
    let mut velocity_noise = vec![2e-3; d];
    for v in &mut velocity_noise[l.dof + l.mobility..] {
        *v = 0.0;
    }
    SensorConfig {
        joints,
        velocity: VelocitySource::Exact,
        position_noise,
        velocity_noise,
        seed: 7,
    }
}

/// Runs one S7–S9 configuration: `vehicle` with the options and the input weights.
pub fn run_mobile(
    vehicle: Vehicle,
    options: MobileOptions,
    weights: Vec<f64>,
) -> Result<MobileRun, ScenarioError> {
    run_with_settings(vehicle, options, &settings(options.waist, weights))
}

/// [`run_mobile`] with explicit controller settings.
pub fn run_with_settings(
    vehicle: Vehicle,
    options: MobileOptions,
    controller_settings: &ControllerSettings,
) -> Result<MobileRun, ScenarioError> {
    let sys = system_mounted(vehicle, options.rho, options.mount_offset)?;
    let warnings = sys.warnings().iter().map(|w| w.to_string()).collect();
    let path = path()?;
    let mut x0 = initial_state(
        &sys,
        &path,
        options.waist,
        options.initial_heading,
        &options.start,
    )?;
    let lay = sys.layout();
    x0[lay.base_velocity()..lay.base_velocity() + lay.mobility]
        .copy_from_slice(&options.initial_gamma[..lay.mobility]);
    let limits = sys.limits().clone();
    let l = sys.layout();
    let effects = if options.model_error {
        BaseEffects {
            lag: Some(vec![options.base_lag; l.mobility]),
            wheel_limits: true,
            steering_stops: options.steering_stops,
        }
    } else {
        BaseEffects {
            lag: None,
            wheel_limits: false,
            steering_stops: options.steering_stops,
        }
    };
    let plant = MobilePlant::new(arm_plant(sys.arm(), options.model_error)?, &sys, effects)?;
    let xp0 = plant.initial_state(&x0)?;
    let sensors = sensors(&sys, options.model_error);
    let controller = PathFollower::new(
        sys.clone(),
        path.clone(),
        controller_settings,
        &limits,
        l.config_dim(),
    )?;
    let config = SimConfig {
        control_period: PERIOD,
        integrator: IntegratorConfig::Rk4 { max_step: 1e-3 },
        saturate: true,
    };
    let mut sim = Simulator::new(plant, sensors, config)?;
    let steps = sim.steps_for(options.duration);
    let mut timed = Timed::new(controller, steps);
    let log = sim.run(&mut timed, &xp0, options.duration)?;
    let measures = measure(
        &log,
        path.curve(),
        &MeasureSettings {
            settle_time: options.settle_time,
            speed_reference: Some(SPEED),
            joint_limits: (&limits.q_min, &limits.q_max),
            length: TubeMap::length(&path),
            step_times: Some(&timed.times),
        },
    );
    // The S7 path's centre (0, 1.5) (its centroid: see mobile_measures' test).
    let mobile = mobile_measures(
        &log,
        sys.layout(),
        &limits.q_min,
        &limits.q_max,
        &MobileMeasureSettings {
            settle_time: options.settle_time,
            waist: options.waist,
            centre: [0.0, 1.5],
            length: TubeMap::length(&path),
        },
    );
    Ok(MobileRun {
        log,
        measures,
        mobile,
        warnings,
        options,
    })
}

/// The S7 input weights W of (5.21): arm duty cycles 1, base accelerations 1.
pub fn weights() -> Vec<f64> {
    vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
}

/// Runs S7 on the Husky-like base.
pub fn run(options: MobileOptions) -> Result<MobileRun, ScenarioError> {
    run_mobile(Vehicle::husky(), options, weights())
}
