//! S1 (SPEC-NOTES §4; thesis §3.3, Figure 3.2): the CPM-like arm with P = 4 (wrist
//! position and angle with the ground q₂ + q₃ + q₄) follows the vertical circle (3.10) of
//! radius 0.1 m about o_c = (0.5, 0, 0) in the plane Y_c1 = (1, 0, 0), Y_c2 = (0, 0, 1),
//! with ψ = 0, at η2_ref = 0.1 m/s, on the plant with model error of [`ModelError`],
//! through the thesis's measurement chain (encoders read through the inverse of (2.6),
//! velocities by first-order differences) at a 20 ms period.
//!
//! Two runs differ only in the transversal law: the state feedback v_ξ = Kξ alone
//! ([`S1Variant::Pd`]) and the robust law (3.20) with the same K ([`S1Variant::Robust`]).
//! The path is Chapter 3's level set (3.11)–(3.12) ([`LevelSetCircle`]); the cross-track
//! error of §5 is measured independently on the circle as a curve in R^4 ([`Ellipse`]), so
//! it is √(position distance² + (y₄ − ψ)²) (metres and radians, as the output space is);
//! [`ScenarioRun::position_cross_track`] is the wrist position's alone.
//!
//! What the runs show (tests/scenario_s1.rs prints them): with S1's gains
//! ([`FollowerGains::s1`]: K = (1875, 75) per axis, the integral k_i = 15625, (3.20) with
//! ρ = 20, μ = 0.01 and its direction shaped by Q = diag(10 k_p, 1)) the PD alone leaves
//! ≈ 3.1 mm steady RMS in R^4 (0.59 mm for the wrist position alone; the angle with the
//! ground dominates) and the robust law ≈ 0.46 mm, a ratio ≈ 6.8 (μ = 0.005 gave 0.43 mm
//! but chattered by 0.63 % duty; μ = 0.01 stays below 0.15 %). The
//! integral does most of it: no static law on ξ reaches 1 mm in the 20 ms loop (the best
//! robust law without integral, ≈ 1.4 mm at k_p = 3200, against ≈ 1.8 mm for the PD
//! alone), and (s + 25)³ with ρ = 0 gives 0.52 mm; the shaped robust term takes it to
//! 0.43 mm, while the Q = I direction (almost pure velocity feedback for this K) chatters
//! to 6.2 mm. The thesis-style gains of [`FollowerGains::default`] (K = (1, 100),
//! ρ = 120, μ = 0.01, no integral; S2's before [`FollowerGains::s2`]) give 2.3 mm against
//! ≈ 400 mm for the PD alone.
//!
//! The runs themselves are the files `crates/pathfollow/scenarios/s1.toml` and
//! `s1-pd.toml` (`pathfollow scenario show S1`): [`run`] writes the options into the
//! built-in's spec ([`scenario`]) and runs it through the generic runner.

use nalgebra::Vector3;
use serde::Serialize;

use super::ScenarioError;
use super::plants::ModelError;
use crate::control::ControllerSettings;
use crate::control::outer::{SpeedProfile, TangentialLaw, TransversalLaw};
use crate::path::Vector;
use crate::path::analytic::Ellipse;
use crate::path::level_set::LevelSetCircle;
use crate::sim::Log;
use crate::sim::metrics::{Measures, Stats};

/// η2_ref of S1 and S2 (m/s).
pub const SPEED: f64 = 0.1;

/// A circle (3.9)–(3.10) in the CPM's P = 4 output space.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CircleSpec {
    /// o_c (m).
    pub center: [f64; 3],
    /// r (m).
    pub radius: f64,
    /// Y_c1.
    pub axis1: [f64; 3],
    /// Y_c2.
    pub axis2: [f64; 3],
    /// ψ, the angle of the end effector with the ground (rad).
    pub psi: f64,
}

impl CircleSpec {
    /// The level set (3.11) with the projection (3.12), as the controller uses it.
    pub fn level_set(&self) -> Result<LevelSetCircle<4>, ScenarioError> {
        Ok(LevelSetCircle::new(
            Vector3::from(self.center),
            self.radius,
            Vector3::from(self.axis1),
            Vector3::from(self.axis2),
            &[self.psi],
        )?)
    }

    /// The parametrized circle σ(λ) of (3.10) in R^4, for the independent measures and
    /// the baseline's references.
    pub fn curve(&self) -> Result<Ellipse<4>, ScenarioError> {
        let c = self.center;
        let (a, b) = (self.axis1, self.axis2);
        Ok(Ellipse::circle(
            Vector::<4>::new(c[0], c[1], c[2], self.psi),
            self.radius,
            Vector::<4>::new(a[0], a[1], a[2], 0.0),
            Vector::<4>::new(b[0], b[1], b[2], 0.0),
        )?)
    }

    /// The circle of the wrist position alone, in R^3.
    pub fn position_curve(&self) -> Result<Ellipse<3>, ScenarioError> {
        Ok(Ellipse::circle(
            Vector::<3>::from(self.center),
            self.radius,
            Vector::<3>::from(self.axis1),
            Vector::<3>::from(self.axis2),
        )?)
    }

    /// σ(λ) + `offset` (offset in the output space R^4).
    pub fn point(&self, lambda: f64, offset: [f64; 4]) -> [f64; 4] {
        let (s, c) = lambda.sin_cos();
        let r = self.radius;
        let mut y = [0.0; 4];
        for i in 0..3 {
            y[i] = self.center[i] + r * (c * self.axis1[i] + s * self.axis2[i]) + offset[i];
        }
        y[3] = self.psi + offset[3];
        y
    }
}

/// The S1 circle: r = 0.1, o_c = (0.5, 0, 0), Y_c1 = (1, 0, 0), Y_c2 = (0, 0, 1), ψ = 0.
pub const CIRCLE: CircleSpec = CircleSpec {
    center: [0.5, 0.0, 0.0],
    radius: 0.1,
    axis1: [1.0, 0.0, 0.0],
    axis2: [0.0, 0.0, 1.0],
    psi: 0.0,
};

/// Which transversal law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum S1Variant {
    /// v_ξ = Kξ alone.
    Pd,
    /// (3.20) with the same K.
    Robust,
}

/// The gains of the path follower (shared by S1's two runs and by S2).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FollowerGains {
    /// k_p of K per transversal axis (cylinder, plane, angle) (1/s²).
    pub kp: [f64; 3],
    /// k_d of K per transversal axis (1/s).
    pub kd: [f64; 3],
    /// ρ of (3.20) (units of v_ξ).
    pub rho: f64,
    /// μ of (3.20) (units of ‖ξ‖).
    pub mu: f64,
    /// Integral gains added to (3.20) per axis (not in the thesis; zero by default).
    pub ki: [f64; 3],
    /// Diagonal Lyapunov weight (q_pos, q_vel) per axis shaping the direction of K1
    /// ([`TransversalLaw::Robust`]); `None`: Q = I.
    pub q: Option<[[f64; 2]; 3]>,
    /// PI (3.17) on η2: k_p (1/s).
    pub pi_kp: f64,
    /// PI (3.17) on η2: k_i (1/s²).
    pub pi_ki: f64,
    /// Rise time of the smooth start of η2_ref from rest (s).
    pub rise_time: f64,
    /// Conditional integration: ∫ξ1 advances only while |ξ1| is below this (m); `None`:
    /// always ([`TransversalLaw::Robust`]'s `integral_window`).
    pub integral_window: Option<f64>,
}

impl Default for FollowerGains {
    /// The thesis-style gains, S1's and S2's before [`FollowerGains::s1`] and
    /// [`FollowerGains::s2`] (S1 with them: 2.3 mm robust against 400 mm for the PD alone;
    /// they chatter in the 20 ms loop: k_d T = 2). K: k_p = 1, k_d = 100 on every axis; (3.20): ρ = 120, μ = 0.01; PI (3.17):
    /// k_p = 40, k_i = 400 (critically damped at 20 rad/s); η2_ref rises over 1 s.
    ///
    /// Why K is weak in position and strong in damping: the robust term of
    /// [`TransversalLaw::Robust`] acts along K1 = −ρBᵀP/‖BᵀP‖ with P the Lyapunov matrix of
    /// A + BK for Q = I, whose position-to-velocity ratio is p12/p22 = k_d/(1 + k_p). For a
    /// conventional K (k_p = 400, k_d = 40) that ratio is 0.1: the robust term is almost a
    /// unit-vector *velocity* feedback, which in the 20 ms loop only chatters (S1 measured
    /// 24 mm RMS with ρ = 20, μ = 0.01 against 14 mm for the PD alone). With k_d/(1 + k_p)
    /// = 50 it acts on position, K supplies the damping, and ρ, μ set the stiffness the
    /// robust term adds near the path. Scanned on the S1 plant:
    /// k_p ∈ [1, 8], k_d ∈ [40, 100], ρ ∈ [50, 200], μ ∈ [0.01, 0.04] all give 2.3–4 mm;
    /// this is the best.
    fn default() -> Self {
        FollowerGains {
            kp: [1.0; 3],
            kd: [100.0; 3],
            rho: 120.0,
            mu: 0.01,
            ki: [0.0; 3],
            q: None,
            pi_kp: 40.0,
            pi_ki: 400.0,
            rise_time: 1.0,
            integral_window: None,
        }
    }
}

impl FollowerGains {
    /// S2's gains: (s + 16)³ per axis — K = (768, 48), k_i = 4096 — with (3.20) at ρ = 1,
    /// μ = 0.01 and the integral advancing only within 5 mm of the path, so that S2's
    /// large start (58 mm) does not wind it up (without the window the approach overshoots
    /// to 94 mm with (s + 20)³). The former S2 gains, [`FollowerGains::default`] (K = (1,
    /// 100), ρ/μ = 12000), chattered by up to 10 % duty: k_d T = 2 at 20 ms.
    pub fn s2() -> Self {
        FollowerGains {
            kp: [768.0; 3],
            kd: [48.0; 3],
            rho: 1.0,
            mu: 0.01,
            ki: [4096.0; 3],
            q: None,
            integral_window: Some(0.005),
            ..Self::default()
        }
    }

    /// S1's tuned gains ([`S1Options::new`]). K: k_p = 1875, k_d = 75 and the integral
    /// k_i = 15625 on every axis (each axis closes to s³ + 75s² + 1875s + 15625 = (s + 25)³: well damped, and 25 rad/s is well
    /// inside what the 20 ms loop tolerates); (3.20): ρ = 20, μ = 0.01 with the direction
    /// shaped by Q = diag(10 k_p, 1) per axis; PI (3.17): k_p = 40, k_i = 400 (critically
    /// damped at 20 rad/s); η2_ref rises over 1 s.
    ///
    /// Why the shaped direction: with Q = I the robust term of [`TransversalLaw::Robust`]
    /// acts along BᵀP ∝ (p12, p22) with p12/p22 = k_d/(1 + k_p) = 0.04 for this K, almost
    /// a unit-vector *velocity* feedback, which in the 20 ms loop only chatters (6.2 mm
    /// RMS). With Q = diag(10 k_p, 1), p12/p22 = 10 k_d/11 ≈ 68: it acts on position.
    /// Scanned on the S1 plant (R^4 steady RMS): static laws alone do not reach 1 mm (the
    /// best robust law without integral, k_p = 3200, 1.38 mm, where the PD alone gives
    /// ≈ 1.8 mm); the integral removes the slowly varying perturbation (gravity and motor
    /// constant errors) and the shaped robust term takes the rest: 0.52 mm with ρ = 0,
    /// 0.43 mm with ρ = 20, μ = 0.005 (the PD alone with this K: 3.1 mm) — but that
    /// boundary layer (ρ/μ = 4000 s⁻²) chatters by 0.63 % duty in the 20 ms hold, so μ =
    /// 0.01: 0.46 mm, chatter ≤ 0.15 % (ρ = 10, μ = 0.005: 0.46 mm, 0.20 %).
    ///
    /// Not S2's: from S2's start several centimetres off the circle the integral winds up
    /// and the arm swings out (max distance 136 mm from 58 mm), so S2 has its own
    /// [`FollowerGains::s2`] with a conditional integral.
    pub fn s1() -> Self {
        FollowerGains {
            kp: [1875.0; 3],
            kd: [75.0; 3],
            rho: 20.0,
            mu: 0.01,
            ki: [15625.0; 3],
            q: Some([[18750.0, 1.0]; 3]),
            pi_kp: 40.0,
            pi_ki: 400.0,
            rise_time: 1.0,
            integral_window: None,
        }
    }

    /// The controller settings: PI (3.17) on η2 with a smooth start, and v_ξ = Kξ or
    /// (3.20); inputs saturated at ±50 %.
    pub fn settings(&self, robust: bool) -> ControllerSettings {
        let (kp, kd) = (self.kp.to_vec(), self.kd.to_vec());
        ControllerSettings {
            tangential: TangentialLaw::SpeedPi {
                kp: self.pi_kp,
                ki: self.pi_ki,
                reference: SpeedProfile::SmoothStart {
                    speed: SPEED,
                    rise_time: self.rise_time,
                },
            },
            transversal: if robust {
                TransversalLaw::Robust {
                    kp,
                    kd,
                    rho: self.rho,
                    mu: self.mu,
                    k0: Vec::new(),
                    ki: self.ki.to_vec(),
                    q: self.q.map_or_else(Vec::new, |q| q.to_vec()),
                    k1: Vec::new(),
                    integral_window: self.integral_window,
                }
            } else {
                TransversalLaw::Pd { kp, kd }
            },
            redundancy: Default::default(),
            saturate: true,
        }
    }
}

/// Options of an S1 run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct S1Options {
    /// The transversal law.
    pub variant: S1Variant,
    /// Gains.
    pub gains: FollowerGains,
    /// The plant's model error.
    pub model_error: ModelError,
    /// The thesis's measurement chain (true) or exact sensing.
    pub encoders: bool,
    /// Simulated time (s).
    pub duration: f64,
    /// Start of the "after convergence" window (s).
    pub settle_time: f64,
    /// Start: at rest at σ(λ0) + offset (output space).
    pub start_lambda: f64,
    /// Offset of the start from σ(λ0) (m, m, m, rad).
    pub start_offset: [f64; 4],
}

impl S1Options {
    /// The S1 run of `variant`: 15 s (2.4 laps), steady window from 5 s, starting at rest
    /// 5 mm outside the circle at λ0 = 0 (o_c + rY_c1).
    pub fn new(variant: S1Variant) -> Self {
        S1Options {
            variant,
            gains: FollowerGains::s1(),
            model_error: ModelError::default(),
            encoders: true,
            duration: 15.0,
            settle_time: 5.0,
            start_lambda: 0.0,
            start_offset: [0.005, 0.0, 0.0, 0.0],
        }
    }
}

/// A run: every control step and the §5 measures.
#[derive(Debug, Clone)]
pub struct ScenarioRun {
    /// Every control step.
    pub log: Log,
    /// The §5 measures (cross-track against the circle in R^4: wrist position and the
    /// angle with the ground together).
    pub measures: Measures,
    /// The cross-track error of the wrist position alone (against the circle in R^3).
    pub position_cross_track: Stats,
}

impl ModelError {
    /// The `[plant]` table of this model error (factors on every body and motor, the
    /// effects per joint and input).
    pub fn plant_spec(&self) -> super::spec::PlantSpec {
        use super::spec::{EffectsSpec, PlantSpec, ScalingSpec};
        PlantSpec::Explicit {
            scaling: ScalingSpec {
                mass: self.body,
                inertia: self.body,
                motor_gain: self.motor_gain,
                ..Default::default()
            },
            effects: EffectsSpec {
                viscous: self.viscous.to_vec(),
                coulomb: self.coulomb.to_vec(),
                coulomb_smoothing: None,
                deadband: self.deadband.to_vec(),
                lag: None,
            },
            base: None,
        }
    }
}

/// Puts the Chapter 3 options common to S1 and S2 into a built-in's spec: plant,
/// sensors, duration, settle time and, for path following, the laws of `settings`.
pub(crate) fn apply_common(
    spec: &mut super::spec::ScenarioSpec,
    model_error: &ModelError,
    encoders: bool,
    duration: f64,
    settle_time: f64,
    settings: Option<&ControllerSettings>,
) {
    use super::spec::SensorModel;
    spec.plant = Some(model_error.plant_spec());
    if let Some(sim) = spec.simulation.as_mut() {
        sim.duration = duration;
        sim.sensors.model = if encoders {
            SensorModel::CpmEncoders
        } else {
            SensorModel::Exact
        };
    }
    if let Some(o) = spec.outputs.as_mut() {
        o.settle_time = settle_time;
    }
    if let (Some(c), Some(s)) = (spec.controller.as_mut(), settings) {
        c.tangential = Some(s.tangential);
        c.transversal = Some(s.transversal.clone());
        c.redundancy = s.redundancy.clone();
        c.saturate = s.saturate;
    }
}

/// The scenario file of S1 with `options`: the built-in S1 (robust) or S1-pd with the
/// options' gains, plant, sensors, times and start.
pub fn scenario(options: &S1Options) -> Result<super::load::Scenario, ScenarioError> {
    use super::spec::InitialSpec;
    let name = match options.variant {
        S1Variant::Robust => "S1",
        S1Variant::Pd => "S1-pd",
    };
    let mut spec = super::builtin::load(name)?.spec;
    let settings = options.gains.settings(options.variant == S1Variant::Robust);
    apply_common(
        &mut spec,
        &options.model_error,
        options.encoders,
        options.duration,
        options.settle_time,
        Some(&settings),
    );
    if let Some(sim) = spec.simulation.as_mut() {
        sim.initial = InitialSpec::NearPath {
            segment: 0,
            lambda: options.start_lambda,
            offset: options.start_offset.to_vec(),
            wrist: None,
            guess: None,
        };
    }
    super::load::from_spec(&spec, None).map_err(|e| ScenarioError::Setup(e.to_string()))
}

/// A Chapter 3 outcome as a [`ScenarioRun`].
pub(crate) fn scenario_run(o: super::runner::Outcome) -> Result<ScenarioRun, ScenarioError> {
    let missing = || ScenarioError::Setup("the run has no measures".into());
    Ok(ScenarioRun {
        measures: o.measures.ok_or_else(missing)?,
        position_cross_track: o.extras.position_cross_track.ok_or_else(missing)?,
        log: o.log,
    })
}

/// Runs S1 with `options`: the built-in file through the generic runner
/// ([`super::runner::run`]), the same code as `pathfollow run S1`.
pub fn run(options: &S1Options) -> Result<ScenarioRun, ScenarioError> {
    scenario_run(super::runner::run(&scenario(options)?, Default::default())?)
}

/// Runs S1's `variant` with the default options ([`S1Options::new`]): what the CLI writes.
pub fn run_s1(variant: S1Variant) -> Result<ScenarioRun, ScenarioError> {
    run(&S1Options::new(variant))
}
