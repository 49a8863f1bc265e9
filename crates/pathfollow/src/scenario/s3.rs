//! S3 (SPEC-NOTES §4; thesis §4.3, Figures 4.9–4.13): the CPM-like arm with P = 3 (tool
//! point) follows the closed, self-intersecting quintic spline through 15 waypoints at
//! η2_ref = 0.1 m/s, with a 20 ms loop, the CPM's encoders (1.3e-5 rad waist, 4.2e-5 inch
//! actuators) and velocities by first-order differences, on a plant with model error.
//! Two runs differ only in the wrist's preferred range in the bias (4.18): 0–45° and
//! 45–90° (§4.3.3).
//!
//! The scenarios themselves are the files `crates/pathfollow/scenarios/s3.toml` and
//! `s3-high.toml` (`pathfollow scenario show S3`); [`run`] runs them through the generic
//! runner. [`path`], [`settings`] and [`plant`] build the same pieces in code (benches,
//! tests, and the reference the files are checked against in tests/scenario_files.rs).

use serde::Serialize;

use crate::control::ControllerSettings;
use crate::control::outer::{SpeedProfile, TangentialLaw, TransversalLaw};
use crate::control::redundancy::{BiasSettings, RedundancySettings};
use crate::path::frame::FrameChoice;
use crate::path::projection::ProjectionSettings;
use crate::path::spline::{Spline, SplineOptions};
use crate::path::{FramedPath, Vector};
use crate::sim::Log;
use crate::sim::metrics::Measures;
use crate::system::CpmArm;
use crate::system::params::DEG;
use crate::system::uncertainty::{Plant, PlantEffects, Scaling};

use super::ScenarioError;

/// η2_ref of S3 (m/s).
pub const SPEED: f64 = 0.1;
/// The control period (s).
pub const PERIOD: f64 = 0.02;

/// The wrist's preferred range in (4.18).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum WristRange {
    /// 0–45°.
    Low,
    /// 45–90°.
    High,
}

impl WristRange {
    /// (min, max) in radians.
    pub fn bounds(self) -> (f64, f64) {
        match self {
            WristRange::Low => (0.0, 45.0 * DEG),
            WristRange::High => (45.0 * DEG, 90.0 * DEG),
        }
    }
}

/// Options of an S3 run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct S3Options {
    /// The wrist's preferred range.
    pub wrist: WristRange,
    /// Simulated time (s).
    pub duration: f64,
    /// Plant with model error (true) or equal to the model.
    pub model_error: bool,
    /// The thesis's measurement chain (true) or exact sensing.
    pub encoders: bool,
    /// Start of the "after convergence" window (s).
    pub settle_time: f64,
}

impl Default for S3Options {
    fn default() -> Self {
        Self {
            wrist: WristRange::Low,
            duration: 30.0,
            model_error: true,
            encoders: true,
            settle_time: 8.0,
        }
    }
}

/// The S3 waypoints: t_k = 2πk/14, (0.45 + 0.12 sin 2t_k, 0.15 sin t_k, 0.30 + 0.05 cos 2t_k).
pub fn waypoints() -> Vec<Vector<3>> {
    (0..=14)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 14.0;
            let p = Vector::<3>::new(
                0.45 + 0.12 * (2.0 * t).sin(),
                0.15 * t.sin(),
                0.30 + 0.05 * (2.0 * t).cos(),
            );
            if k == 14 {
                Vector::<3>::new(0.45, 0.0, 0.35)
            } else {
                p
            }
        })
        .collect()
}

/// The S3 path: the closed quintic through [`waypoints`], frame chosen automatically.
pub fn path() -> Result<FramedPath<3, Spline<3>>, ScenarioError> {
    let spline = Spline::new(&waypoints(), SplineOptions::closed())?;
    Ok(FramedPath::new(
        spline,
        FrameChoice::Auto,
        ProjectionSettings::default(),
    )?)
}

/// The controller settings of S3: PI on η2 (3.17), the robust (3.20) transversal law
/// with integral action, (4.19) with the joint-limit bias and the wrist's preferred range.
pub fn settings(wrist: WristRange) -> ControllerSettings {
    let (lo, hi) = wrist.bounds();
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
        // (s + 20)³: K = (1200, 60), k_i = 8000, with the robust term ρ = 1 m/s² in a
        // boundary layer μ = 10 mm. The boundary layer acts as a gain ρ/μ; above ≈ 130 s⁻²
        // the 20 ms hold turns it into a period-two limit cycle (the former ρ = 3, μ = 3 mm
        // chattered by 3–4 % duty on every input). Poles faster than ≈ (s + 28)³ chatter
        // too (aT ≈ 0.6). Sweep on this plant: (s+14)³ 0.51 mm, (s+20)³ 0.20 mm, (s+24)³
        // 0.12 mm steady RMS; the former tuning 1.00 mm.
        transversal: TransversalLaw::robust_triple_pole(2, 20.0, 1.0, 0.01),
        redundancy: RedundancySettings {
            bias: BiasSettings::PreferredRanges {
                ranges: vec![(3, lo, hi)],
            },
            ..Default::default()
        },
        saturate: true,
    }
}

/// The S3 plant's model error: masses and inertias +25 %, motor constants −15 %, motor
/// damping +20 %, plus viscous and Coulomb joint friction and a 1 % duty-cycle deadband
/// that the model lacks. Representative, not identified (SPEC-NOTES §3).
pub fn plant(arm: &CpmArm) -> Result<Plant<CpmArm>, ScenarioError> {
    let bodies = arm.model().chain().bodies().len();
    let mut scaling = Scaling::uniform(bodies, 4, 1.25, 1.0);
    scaling.motor_gain = vec![0.85; 4];
    scaling.damping = vec![1.2; 4];
    let mut effects = PlantEffects::none(4, 4);
    effects.viscous = vec![0.5, 0.5, 0.5, 0.2];
    effects.coulomb = vec![0.5, 1.0, 0.8, 0.3];
    effects.deadband = vec![1.0; 4];
    Ok(Plant::from_nominal(arm, &scaling, effects)?)
}

/// What an S3 run returns.
#[derive(Debug, Clone)]
pub struct S3Run {
    /// Every control step.
    pub log: Log,
    /// The §5 measures.
    pub measures: Measures,
    /// The options.
    pub options: S3Options,
}

/// The scenario file of S3 with `options`: the built-in S3 (wrist 0–45°) or S3-high
/// (45–90°) with the duration, settle time, plant and sensors of `options`.
pub fn scenario(options: &S3Options) -> Result<super::load::Scenario, ScenarioError> {
    use super::spec::{PlantSpec, SensorModel};
    let name = match options.wrist {
        WristRange::Low => "S3",
        WristRange::High => "S3-high",
    };
    let mut spec = super::builtin::load(name)?.spec;
    if let Some(sim) = spec.simulation.as_mut() {
        sim.duration = options.duration;
        if !options.encoders {
            sim.sensors.model = SensorModel::Exact;
        }
    }
    if let Some(o) = spec.outputs.as_mut() {
        o.settle_time = options.settle_time;
    }
    if !options.model_error {
        spec.plant = Some(PlantSpec::Perfect);
    }
    super::load::from_spec(&spec, None).map_err(|e| ScenarioError::Setup(e.to_string()))
}

/// Runs S3: the built-in scenario file through the generic runner
/// ([`super::runner::run`]), the same code as `pathfollow run S3`.
pub fn run(options: S3Options) -> Result<S3Run, ScenarioError> {
    let outcome = super::runner::run(&scenario(&options)?, super::runner::RunHooks::default())?;
    let measures = outcome
        .measures
        .ok_or_else(|| ScenarioError::Setup("S3 measures missing".into()))?;
    Ok(S3Run {
        log: outcome.log,
        measures,
        options,
    })
}
