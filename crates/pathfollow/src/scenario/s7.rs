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
            mount_offset: [0.0, 0.0],
            initial_gamma: [0.0; 3],
        }
    }
}

/// What the base and the arm did, beyond the §5 measures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MobileMeasures {
    /// θ(end) − θ(0) (rad): the orbiting of ρ = 0 shows as growth.
    pub heading_change: f64,
    /// Per lap (by η1), the largest |θ − θ(0)|, |γ_b|, |q̇| and distance of the base from
    /// the path's centre: bounded internal dynamics shows as no growth from lap to lap.
    pub per_lap: Vec<LapBounds>,
    /// Largest |σ| (rad) over the run (0 without steering).
    pub steering_max: f64,
    /// Steps with the steering at a stop (within 1e-6 rad).
    pub steering_saturated_steps: usize,
    /// Sign changes of the forward speed γ_b,1 (|γ| > 2 cm/s on both sides, so that
    /// creeping through zero is not counted) after the settle time, while the
    /// end-effector moves forward (η2 > 0).
    pub reversals: usize,
    /// Base positions (x_b at those times) where a reversal happened.
    pub reversal_points: Vec<[f64; 2]>,
    /// After the settle time: fraction of steps with the waist within 10° of its
    /// preferred angle, and the median and largest deviation (rad).
    pub waist_within_10deg: f64,
    /// Median |q1 − preferred| after the settle time (rad).
    pub waist_median_deviation: f64,
    /// Largest |q1 − preferred| after the settle time (rad).
    pub waist_max_deviation: f64,
}

/// Bounds of the internal states over one lap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LapBounds {
    /// max |θ − θ(0)| (rad).
    pub heading: f64,
    /// max |γ_b| (m/s or rad/s).
    pub base_velocity: f64,
    /// max |q̇| (rad/s).
    pub joint_velocity: f64,
    /// max distance of the base from the path's centre (0, 1.5) (m).
    pub base_distance: f64,
}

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
/// on ξ (the S3 gains), (5.25) with the joint-limit bias, the waist's preferred range and
/// the input weights `weights`.
pub fn settings(waist: f64, weights: Vec<f64>) -> ControllerSettings {
    ControllerSettings {
        tangential: TangentialLaw::SpeedPi {
            kp: 4.0,
            ki: 4.0,
            reference: SpeedProfile::SmoothStart {
                speed: SPEED,
                rise_time: 2.0,
            },
        },
        transversal: TransversalLaw::Robust {
            kp: vec![150.0; 2],
            kd: vec![25.0; 2],
            rho: 3.0,
            mu: 0.003,
            k0: Vec::new(),
            ki: vec![2000.0; 2],
            q: Vec::new(),
            k1: Vec::new(),
            integral_window: None,
        },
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

/// The mobile manipulator of S7–S9: the CPM-like arm (tool point) on `vehicle`, p = 3.
pub fn system(vehicle: Vehicle, rho: f64) -> Result<MobileManipulator<CpmArm>, ScenarioError> {
    system_mounted(vehicle, rho, [0.0, 0.0])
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

/// The start: the tool 3 cm off the path at its first point, the waist at its preferred
/// angle, the arm reaching 0.6 m, the base at rest and facing along the path.
pub fn initial_state(
    sys: &MobileManipulator<CpmArm>,
    path: &FramedPath<3, Spline<3>>,
    waist: f64,
) -> Result<Vec<f64>, ScenarioError> {
    let mut d = [Vector::<3>::zeros(); 2];
    path.curve().eval(0, 0.0, &mut d);
    let t = d[1].normalize();
    let normal = Vector::<3>::new(-t[1], t[0], 0.0);
    let y0 = d[0] + normal * 0.03;
    let reach = 0.6;
    let h = [reach * waist.cos(), reach * waist.sin(), y0[2]];
    let q0 = sys
        .arm()
        .tool_ik_wrist_joint(&h, 30.0 * DEG, true)
        .ok_or_else(|| ScenarioError::Setup("S7 start: no inverse kinematics for the tool".into()))?;
    let theta = t[1].atan2(t[0]);
    // y₁₂ = R(θ)(R(φ)h₁₂ + p_m) + x_b.
    let (sp, cp) = MOUNT_YAW.sin_cos();
    let pm = sys.settings().mount_offset;
    let hb = [cp * h[0] - sp * h[1] + pm[0], sp * h[0] + cp * h[1] + pm[1]];
    let (s, c) = theta.sin_cos();
    let xb = [y0[0] - (c * hb[0] - s * hb[1]), y0[1] - (s * hb[0] + c * hb[1])];
    let steer = vec![0.0; sys.vehicle().steerability()];
    Ok(sys.state(
        &q0,
        [xb[0], xb[1], theta],
        &steer,
        &[0.0; 4],
        &vec![0.0; sys.vehicle().mobility()],
    )?)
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
    let mut x0 = initial_state(&sys, &path, options.waist)?;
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
    let mobile = mobile_measures(
        &log,
        &sys,
        &limits.q_min,
        &limits.q_max,
        TubeMap::length(&path),
        &options,
    );
    Ok(MobileRun {
        log,
        measures,
        mobile,
        warnings,
        options,
    })
}

fn mobile_measures(
    log: &Log,
    sys: &MobileManipulator<CpmArm>,
    q_min: &[f64],
    q_max: &[f64],
    length: f64,
    options: &MobileOptions,
) -> MobileMeasures {
    let l = sys.layout();
    let n = log.len();
    let eta1 = log.channel("eta1").unwrap_or_default();
    let eta2 = log.channel("eta2").unwrap_or_default();
    let theta0 = log.state(0)[l.heading()];
    let mut per_lap: Vec<LapBounds> = Vec::new();
    let mut travelled = 0.0;
    let (mut steering_max, mut saturated) = (0.0f64, 0usize);
    let mut reversals = 0;
    let mut reversal_points = Vec::new();
    let mut last_sign = 0.0f64;
    let mut waist_dev = Vec::new();
    for k in 0..n {
        let x = log.state(k);
        if k > 0 && eta1.len() == n {
            let mut d = eta1[k] - eta1[k - 1];
            if d > 0.5 * length {
                d -= length;
            } else if d < -0.5 * length {
                d += length;
            }
            travelled += d;
        }
        let lap = (travelled / length).floor().max(0.0) as usize;
        while per_lap.len() <= lap {
            per_lap.push(LapBounds {
                heading: 0.0,
                base_velocity: 0.0,
                joint_velocity: 0.0,
                base_distance: 0.0,
            });
        }
        let b = &mut per_lap[lap];
        b.heading = b.heading.max((x[l.heading()] - theta0).abs());
        let bv = l.base_velocity();
        for g in &x[bv..bv + l.mobility] {
            b.base_velocity = b.base_velocity.max(g.abs());
        }
        let jv = l.joint_velocity();
        for v in &x[jv..jv + l.dof] {
            b.joint_velocity = b.joint_velocity.max(v.abs());
        }
        let (px, py) = (x[l.base()], x[l.base() + 1] - 1.5);
        b.base_distance = b.base_distance.max((px * px + py * py).sqrt());
        for j in 0..l.steerability {
            let s = x[l.steering() + j];
            steering_max = steering_max.max(s.abs());
            let i = l.steering() + j;
            if s >= q_max[i] - 1e-6 || s <= q_min[i] + 1e-6 {
                saturated += 1;
            }
        }
        let t = log.time[k];
        if t >= options.settle_time {
            let v = x[bv];
            let forward = eta2.get(k).is_some_and(|e| *e > 0.0);
            if v.abs() > 2e-2 {
                let s = v.signum();
                if last_sign != 0.0 && s != last_sign && forward {
                    reversals += 1;
                    reversal_points.push([x[l.base()], x[l.base() + 1]]);
                }
                last_sign = s;
            }
            waist_dev.push((x[0] - options.waist).abs());
        }
    }
    let within = if waist_dev.is_empty() {
        0.0
    } else {
        waist_dev.iter().filter(|d| **d <= 10.0 * DEG).count() as f64 / waist_dev.len() as f64
    };
    let max_dev = waist_dev.iter().copied().fold(0.0, f64::max);
    waist_dev.sort_by(f64::total_cmp);
    let median = waist_dev.get(waist_dev.len() / 2).copied().unwrap_or(0.0);
    MobileMeasures {
        heading_change: log.state(n.saturating_sub(1))[l.heading()] - theta0,
        per_lap,
        steering_max,
        steering_saturated_steps: saturated,
        reversals,
        reversal_points,
        waist_within_10deg: within,
        waist_median_deviation: median,
        waist_max_deviation: max_dev,
    }
}

/// The S7 input weights W of (5.21): arm duty cycles 1, base accelerations 1.
pub fn weights() -> Vec<f64> {
    vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
}

/// Runs S7 on the Husky-like base.
pub fn run(options: MobileOptions) -> Result<MobileRun, ScenarioError> {
    run_mobile(Vehicle::husky(), options, weights())
}
