//! A Franka Emika Panda from its URDF (`robots/panda.urdf`, Apache-2.0, via
//! example-robot-data): the 7 arm joints driven by geared DC motors with voltage inputs
//! ([`drives`], the (2.5) motor model of the CPM for any arm), the fingers locked half open,
//! the tool centre point (`panda_hand_tcp`) as the output (P = 3, N = 7: four degrees of
//! redundancy). It follows a closed quintic spline placed in front of the robot at
//! η2_ref = 0.1 m/s, joint limits from the URDF, redundancy resolved by (4.17)–(4.19)
//! with the joint-limit bias (4.18) that keeps every joint near mid-range, on a plant
//! whose masses and inertias are off by ±20 % (alternating per body).
//!
//! [`run_urdf_arm`] is the shared machinery of this scenario and of [`super::ur5`].

use serde::Serialize;

use crate::control::outer::{SpeedProfile, TangentialLaw, TransversalLaw};
use crate::control::redundancy::{BiasSettings, RedundancySettings};
use crate::control::{ControllerSettings, PathFollower};
use crate::path::frame::FrameChoice;
use crate::path::projection::ProjectionSettings;
use crate::path::spline::{Spline, SplineOptions};
use crate::path::{Curve, FramedPath, Vector};
use crate::sim::metrics::{MeasureSettings, Measures, measure};
use crate::sim::{IntegratorConfig, Log, SensorConfig, SimConfig, Simulator, Timed};
use crate::system::ik::{IkOptions, solve_ik};
use crate::system::uncertainty::{Plant, PlantEffects, Scaling};
use crate::system::urdf::{UrdfArm, UrdfOptions, load_urdf_str};
use crate::system::{ArmModel, EulerLagrange, Limits, MechanicalModel, MotorDrive};

use super::ScenarioError;

/// The Panda's URDF, shipped in the repository (`robots/panda.urdf`).
pub const PANDA_URDF: &str = include_str!("../../../../robots/panda.urdf");

/// η2_ref (m/s).
pub const SPEED: f64 = 0.1;
/// The control period (s).
pub const PERIOD: f64 = 0.002;
/// Where the fingers are locked (m each).
pub const FINGER_OPENING: f64 = 0.02;

/// The representative DC motor of [`dc_drives`] and of a `dc_voltage` drive's defaults in
/// a scenario file: rotor inertia J_m (kg·m²), K_t (N·m/A), K_b (V·s/rad), R (Ω).
pub const DC_ROTOR_INERTIA: f64 = 5e-5;
/// K_t of the representative DC motor (N·m/A).
pub const DC_KT: f64 = 0.05;
/// K_b of the representative DC motor (V·s/rad).
pub const DC_KB: f64 = 0.05;
/// R of the representative DC motor (Ω).
pub const DC_RESISTANCE: f64 = 1.0;

/// Geared DC motors with armature-voltage input ([`MotorDrive::voltage`]), one per
/// (joint, gear ratio): rotor inertia 5·10⁻⁵ kg·m², K_t = K_b = 0.05, R = 1 Ω, so
/// A_ii = 0.05 r N·m/V and the back-EMF damping is 0.0025 r² N·m·s/rad; the input bound
/// is the one that gives the URDF's effort limit (|u| ≤ effort / A_ii). Representative
/// values, not a manufacturer's: the point is that (4.18)'s bias, in input units, then
/// acts on damped joints as it does on the CPM.
pub fn dc_drives(joints: &[(&str, f64)]) -> Vec<(String, MotorDrive)> {
    joints
        .iter()
        .map(|&(name, ratio)| {
            let d = MotorDrive::voltage(
                ratio,
                DC_ROTOR_INERTIA,
                DC_KT,
                DC_KB,
                DC_RESISTANCE,
                0.0,
                0.0,
                f64::INFINITY,
            );
            (name.to_string(), d)
        })
        .collect()
}

/// The Panda's drives: [`dc_drives`] with gear ratio 100 on joints 1–4 and 50 on 5–7.
pub fn drives() -> Vec<(String, MotorDrive)> {
    let ratios: Vec<(&str, f64)> = JOINTS
        .iter()
        .enumerate()
        .map(|(i, &n)| (n, if i < 4 { 100.0 } else { 50.0 }))
        .collect();
    dc_drives(&ratios)
}

/// The Panda's arm joints.
pub const JOINTS: [&str; 7] = [
    "panda_joint1",
    "panda_joint2",
    "panda_joint3",
    "panda_joint4",
    "panda_joint5",
    "panda_joint6",
    "panda_joint7",
];

/// The Panda model: 7 motor-driven joints ([`drives`]), fingers locked at
/// [`FINGER_OPENING`], output the tool centre point.
pub fn arm() -> Result<UrdfArm, ScenarioError> {
    arm_with(drives())
}

/// The Panda model with the given drives (empty: ideal torque inputs).
pub fn arm_with(drives: Vec<(String, MotorDrive)>) -> Result<UrdfArm, ScenarioError> {
    let options = UrdfOptions {
        output_link: Some("panda_hand_tcp".into()),
        drives,
        locked: vec![
            ("panda_finger_joint1".into(), FINGER_OPENING),
            ("panda_finger_joint2".into(), FINGER_OPENING),
        ],
        ..UrdfOptions::default()
    };
    load_urdf_str(PANDA_URDF, &options).map_err(|e| ScenarioError::Setup(format!("Panda URDF: {e}")))
}

/// The Panda path's waypoints: t_k = 2πk/14, (0.50 + 0.10 sin 2t_k, 0.15 sin t_k,
/// 0.45 + 0.05 cos 2t_k) — the S3 figure, moved into the Panda's workspace.
pub fn waypoints() -> Vec<Vector<3>> {
    (0..14)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 14.0;
            Vector::<3>::new(
                0.50 + 0.10 * (2.0 * t).sin(),
                0.15 * t.sin(),
                0.45 + 0.05 * (2.0 * t).cos(),
            )
        })
        .collect()
}

/// A closed quintic spline through `points`, its frame chosen automatically.
pub fn closed_path(points: &[Vector<3>]) -> Result<FramedPath<3, Spline<3>>, ScenarioError> {
    let spline = Spline::new(points, SplineOptions::closed())?;
    Ok(FramedPath::new(
        spline,
        FrameChoice::Auto,
        ProjectionSettings::default(),
    )?)
}

/// The controller of the URDF arms: PI on η2 (3.17), the robust transversal law (3.20)
/// with integral action, and (4.19) with the `bias`.
pub fn settings(bias: BiasSettings) -> ControllerSettings {
    ControllerSettings {
        // (s + 10)² on the speed error: the former k_p = k_i = 4 let the model error swing
        // η2 by up to ±80 % of η2_ref (speed error RMS S3 0.041 m/s, UR5 0.041 m/s; now
        // 0.007 and 0.003 m/s).
        tangential: TangentialLaw::speed_pi_double_pole(
            10.0,
            SpeedProfile::SmoothStart {
                speed: SPEED,
                rise_time: 1.0,
            },
        ),
        // s³ + 40s² + 400s + 4000 on each transversal axis (poles ≈ −31.2, −4.4 ± 10.4i),
        // ρ = 1 m/s² inside a 10 mm boundary layer. The former ρ = 2 m/s², μ = 1 mm
        // (ρ/μ = 2000 s⁻²) chattered by up to 1 V at the 2 ms hold and gave 0.23 mm
        // instead of 0.022 mm (both with the former speed gains k_p = k_i = 4).
        transversal: TransversalLaw::robust_with_integral(2, 400.0, 40.0, 4000.0, 1.0, 0.01),
        redundancy: RedundancySettings {
            bias,
            ..Default::default()
        },
        saturate: true,
    }
}

/// The inertial error of the plant: body i's mass and rotational inertia times
/// 1 + e (i even) or 1 − e (i odd), e = `error` (0.2 for ±20 %).
pub fn inertial_error(bodies: usize, transmissions: usize, error: f64) -> Scaling {
    let mut s = Scaling::identity(bodies, transmissions);
    for i in 0..bodies {
        let f = if i % 2 == 0 { 1.0 + error } else { 1.0 - error };
        s.mass[i] = f;
        s.inertia[i] = f;
    }
    s
}

/// W of (4.17) normalized by the input ranges, W_i = (ū / u_max,i)² with ū the largest
/// finite bound, so that every input's departure from its bias counts relative to its
/// range (1 for unbounded inputs).
pub fn input_weights(limits: &Limits) -> Vec<f64> {
    let top = limits
        .u_max
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    limits
        .u_max
        .iter()
        .map(|&u| {
            if u.is_finite() && u > 0.0 && top > 0.0 {
                (top / u).powi(2)
            } else {
                1.0
            }
        })
        .collect()
}

/// Options of a URDF-arm run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ArmRunOptions {
    /// Simulated time (s).
    pub duration: f64,
    /// Relative inertial error of the plant (0.2 = ±20 %, [`inertial_error`]).
    pub inertial_error: f64,
    /// Start of the "after convergence" window (s).
    pub settle_time: f64,
    /// Initial offset of the tool point from the path's first point (m).
    pub start_offset: [f64; 3],
}

impl Default for ArmRunOptions {
    fn default() -> Self {
        ArmRunOptions {
            duration: 12.0,
            inertial_error: 0.2,
            settle_time: 3.0,
            start_offset: [-0.01, 0.01, -0.015],
        }
    }
}

/// What a URDF-arm run returns.
#[derive(Debug, Clone)]
pub struct ArmRun {
    /// Every control step.
    pub log: Log,
    /// The §5 measures.
    pub measures: Measures,
    /// The options.
    pub options: ArmRunOptions,
    /// Per joint, the smallest distance to its nearer limit over the run (rad).
    pub joint_margins: Vec<f64>,
    /// The initial configuration.
    pub q0: Vec<f64>,
}

/// Solves the inverse kinematics of `model` for `target` from `guess` (minimum-norm
/// Newton steps, so the redundant joints stay near the guess).
pub fn start_configuration(
    model: &ArmModel,
    target: &[f64],
    guess: &[f64],
) -> Result<Vec<f64>, ScenarioError> {
    let mut ws = model.workspace();
    let mut q = guess.to_vec();
    solve_ik(model, &mut ws, target, &[], &mut q, &IkOptions::default())
        .map_err(|e| ScenarioError::Setup(format!("start: inverse kinematics failed: {e}")))?;
    Ok(q)
}

/// Runs an arm from URDF on a closed path: IK of the start from `guess`, a plant with
/// the inertial error of `options`, exact sensing, RK4 at 0.5 ms substeps.
pub fn run_urdf_arm(
    arm: &UrdfArm,
    path: &FramedPath<3, Spline<3>>,
    bias: BiasSettings,
    guess: &[f64],
    options: ArmRunOptions,
) -> Result<ArmRun, ScenarioError> {
    let model = arm.model.clone();
    let n = model.dof();
    let o = options.start_offset;
    let y0 = path.curve().point(0, 0.0) + Vector::<3>::new(o[0], o[1], o[2]);
    let q0 = start_configuration(&model, y0.as_slice(), guess)?;
    let limits = model.limits().clone();
    let scaling = inertial_error(n, n, options.inertial_error);
    let plant = Plant::from_nominal(&model, &scaling, PlantEffects::none(n, n))?;
    let x0 = plant.initial_state(&q0, &vec![0.0; n])?;
    let mut settings = settings(bias);
    settings.redundancy.weights = input_weights(&limits);
    let controller = PathFollower::new(EulerLagrange::new(model), path.clone(), &settings, &limits, n)?;
    let config = SimConfig {
        control_period: PERIOD,
        integrator: IntegratorConfig::Rk4 { max_step: 5e-4 },
        saturate: true,
    };
    let mut sim = Simulator::new(plant, SensorConfig::exact(n), config)?;
    let steps = sim.steps_for(options.duration);
    let mut timed = Timed::new(controller, steps);
    let log = sim.run(&mut timed, x0.as_slice(), options.duration)?;
    let mut joint_margins = vec![f64::INFINITY; n];
    let mut margins = vec![0.0; n];
    for k in 0..log.len() {
        limits.joint_margins(&log.state(k)[..n], &mut margins);
        for (m, v) in joint_margins.iter_mut().zip(&margins) {
            *m = m.min(*v);
        }
    }
    let measures = measure(
        &log,
        path.curve(),
        &MeasureSettings {
            settle_time: options.settle_time,
            speed_reference: Some(SPEED),
            joint_limits: (&limits.q_min, &limits.q_max),
            length: crate::path::TubeMap::length(path),
            step_times: Some(&timed.times),
        },
    );
    Ok(ArmRun {
        log,
        measures,
        options,
        joint_margins,
        q0,
    })
}

/// The Panda's mid-range configuration (the bias (4.18)'s target).
pub fn mid_range(arm: &UrdfArm) -> Vec<f64> {
    arm.mid_configuration()
}

/// Runs the Panda scenario.
pub fn run(options: ArmRunOptions) -> Result<ArmRun, ScenarioError> {
    let arm = arm()?;
    let path = closed_path(&waypoints())?;
    let guess = mid_range(&arm);
    run_urdf_arm(&arm, &path, BiasSettings::JointLimits, &guess, options)
}
