//! The zero dynamics of Example 4 of the thesis (S6) (§4.2.3, Figures 4.7–4.8): a planar 3-DOF arm (unit
//! links, masses and inertias, centres of mass at mid-link, no gravity, viscous friction
//! 1 N·m·s/rad) holds a point of a circle, P = 2, with one degree of redundancy.
//!
//! The redundant state is ζ1 = q₁ + q₂ + q₃, the angle of the end effector with the
//! ground, and ζ2 = ζ̇1. The controller is (4.19) with the bias (4.18), u_max = −u_min = 10,
//! and joint limits centred on the configuration x = T⁻¹(η = η_ref, ξ = 0, ζ1 = 0, ζ2 = 0)
//! ("so that it is the average value of the joint limits"). On the zero-dynamics
//! manifold {η = η_ref, ξ = 0} the arm is a one-degree-of-freedom closed linkage whose
//! motion the thesis draws in the (ζ1, ζ2) plane (Figure 4.8) and describes: an
//! asymptotically stable equilibrium at ζ = (0, 0) (the mid-limits configuration), an
//! unstable one at "the singularity configuration of the manipulator on the zero
//! dynamics manifold", and, without viscous friction, no asymptotic stability at (0, 0).
//!
//! What this module provides:
//!
//! * [`ZeroDynamics`]: the arm, the circle, the target point, the mid-limits configuration and the
//!   controller; [`ZeroDynamics::manifold_state`] = T⁻¹(η_ref, 0, ζ1, ζ2) by closed-form inverse
//!   kinematics on a chosen [`Elbow`] branch.
//! * [`ZeroDynamics::simulate`] / [`ZeroDynamics::phase_portrait`]: trajectories of the ideal continuous loop
//!   ([`simulate_continuous`]) from a grid of (ζ1, ζ2), recorded as (t, ζ1, ζ2);
//!   [`write_portrait_csv`] writes them with columns `trajectory,t,zeta1,zeta2`.
//! * [`ZeroDynamics::equilibria`]: every equilibrium on the whole manifold (a closed loop in joint
//!   space, traced by [`ZeroDynamics::loop_configuration`]) with the linearization of the zero
//!   dynamics and of the full closed loop; [`ZeroDynamics::folds`]: the singular configurations
//!   of the chart ζ (links 1 and 2 stretched, q₂ = 0).
//!
//! # Where the singularity is
//!
//! With three unit links and a target at distance |p| from the base, the 2×3 output
//! Jacobian J loses rank only where the whole arm lies on the line through the base and
//! p, which needs |p| ∈ {1, 3}. For the default target (2, 0) it never does: the
//! singular configurations on the manifold are those of the *manipulator* Jacobian of
//! (y, ζ1), the 3×3 matrix [J; 1 1 1] whose determinant is l₁l₂ sin q₂ — links 1 and 2
//! stretched (q₂ = 0; folded, q₂ = π, would need the wrist at the base). They are also
//! exactly where the coordinate change T of §4.2.3 is singular: ζ1 reaches its extreme
//! values there, the elbow-up and elbow-down branches of the manifold meet, and the
//! (ζ1, ζ2) description of the zero dynamics folds over.
//!
//! # What the computation finds (default settings; tests/scenario_s6.rs prints it)
//!
//! Two equilibria on the manifold, as the thesis says. The one at ζ = (0, 0), q* =
//! (60°, −120°, 60°), is asymptotically stable (zero-dynamics eigenvalues
//! −0.254 ± 1.245i). The unstable one is a saddle (+2.107, −2.664) at ζ1 = 0.2045 rad on
//! the elbow-down branch, where J and [J; 1 1 1] are both well conditioned — *not* at
//! the singular configurations. Those (the folds, ζ1 = ±1.318 rad) look like equilibria
//! in the (ζ1, ζ2) plane, because at rest the closed loop's q̈ lies in ker J and
//! (1, 1, 1)·ker J = 0 there, so ζ̇ = (0, 0); but q̈ ≠ 0 and the arm leaves them. Without
//! friction the equilibrium at (0, 0) becomes a centre (eigenvalues ±1.271i; the loop on
//! the manifold is then time-reversible).

use std::io::{self, Write};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use nalgebra::{DMatrix, Matrix2, Matrix3, SMatrix, Vector2, Vector3};

use super::AnalysisError;
use crate::control::continuous::simulate_continuous;
use crate::control::outer::{PositionProfile, TangentialLaw, TransversalLaw};
use crate::control::redundancy::{BiasSettings, RedundancySettings};
use crate::control::{ControllerSettings, PathFollower};
use crate::path::analytic::Ellipse;
use crate::path::frame::FrameChoice;
use crate::path::projection::ProjectionSettings;
use crate::path::{Curve, FramedPath, TubeMap, Vector};
use crate::system::ik::{IkOptions, LinearConstraint, solve_ik};
use crate::system::params::PlanarParams;
use crate::system::{
    ArmModel, DynamicalSystem, EulerLagrange, KinematicsTerms, Limits, MechanicalModel, planar_arm,
};

/// The two branches of the inverse kinematics of links 1–2 for a given wrist point.
///
/// `Up` has q₂ < 0: seen from the base towards the wrist, the elbow is on the left (for
/// the default target (2, 0) with ζ1 = 0 the elbow is above the x axis); `Down` is the
/// mirror image, q₂ > 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Elbow {
    /// q₂ < 0.
    Up,
    /// q₂ > 0.
    Down,
}

impl Elbow {
    fn sign(self) -> f64 {
        match self {
            Elbow::Up => -1.0,
            Elbow::Down => 1.0,
        }
    }
}

/// The settings of the analysis (`[analysis.model]` of a file; S6's are Example 4's,
/// SPEC-NOTES §3–4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ZeroDynamicsConfig {
    /// The arm: the planar arm's defaults ([`PlanarParams`], Example 4's three unit
    /// links); its `q_min`/`q_max` are replaced by the limits centred on the mid-limits
    /// configuration.
    #[serde(skip, default)]
    pub arm: PlanarParams,
    /// Centre of the circle (m): (1.5, 0).
    pub center: [f64; 2],
    /// Radius (m): 0.5, so that η1 = 0 (λ = 0) is the point (2, 0), well inside the
    /// workspace (reach 3) and away from the base.
    pub radius: f64,
    /// The point held, η1_ref (arclength from λ = 0, m): 0 as in Example 4.
    pub eta1_ref: f64,
    /// The branch of the configuration at ζ1 = 0 whose joints define the mid-limits.
    pub elbow: Elbow,
    /// Half-width of every joint range about its mid-point (rad). The thesis does not
    /// give the widths; π (a full turn of range) keeps the bias (4.18) inside ±u_max on
    /// the whole elbow-up branch, so r is the linear law (4.18) everywhere we look.
    pub limit_half_width: f64,
    /// PD gains on η1 (1/s², 1/s). 12 and 7 put the poles at −3 and −4 (distinct, so
    /// the full closed-loop spectrum separates cleanly from the zero dynamics).
    pub tangential_gains: (f64, f64),
    /// PD gains on ξ1 (1/s², 1/s).
    pub transversal_gains: (f64, f64),
    /// Clamp the inputs to ±torque_limit (Example 4's ±10). Saturation breaks the
    /// exact linearization, so saturated stretches of a trajectory leave the manifold a
    /// little; `false` gives the ideal zero dynamics.
    pub saturate: bool,
    /// RK4 step of the continuous loop (s).
    pub step: f64,
    /// Record every this many steps.
    pub record_every: usize,
}

impl ZeroDynamicsConfig {
    /// Checks the settings by building the analysis: the setting at fault and why.
    pub fn validate(&self) -> Result<(), (String, String)> {
        match ZeroDynamics::new(self.clone()) {
            Ok(_) => Ok(()),
            Err(AnalysisError::Setting { name, reason }) => Err((name, reason)),
            Err(e) => Err(("eta1_ref".into(), e.to_string())),
        }
    }
}

/// The portrait's grid of initial conditions and the equilibrium search
/// (`[analysis.portrait]` of a file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PortraitSpec {
    /// The ζ1 grid spans this fraction of the range between the two folds, centred.
    pub zeta1_fraction: f64,
    /// Grid points in ζ1.
    pub zeta1_count: usize,
    /// The ζ2 range [lo, hi] (rad/s).
    pub zeta2: [f64; 2],
    /// Grid points in ζ2.
    pub zeta2_count: usize,
    /// The branch the initial configurations are taken on.
    pub elbow: Elbow,
    /// Duration of each trajectory (s).
    pub duration: f64,
    /// Samples of the manifold's loop searched for equilibria.
    pub equilibrium_samples: usize,
}

impl PortraitSpec {
    /// Checks the grid: the setting at fault and why.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let bad = |k: &str, m: String| Err((k.to_string(), m));
        if !(self.zeta1_fraction > 0.0 && self.zeta1_fraction < 1.0) {
            return bad(
                "zeta1_fraction",
                format!("must be in (0, 1), got {}", self.zeta1_fraction),
            );
        }
        for (k, n) in [
            ("zeta1_count", self.zeta1_count),
            ("zeta2_count", self.zeta2_count),
        ] {
            if !(1..=1000).contains(&n) {
                return bad(k, format!("must be 1 to 1000, got {n}"));
            }
        }
        let [lo, hi] = self.zeta2;
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return bad("zeta2", format!("needs finite lo ≤ hi, got [{lo}, {hi}]"));
        }
        if !(self.duration.is_finite() && self.duration > 0.0 && self.duration <= 1e4) {
            return bad(
                "duration",
                format!("must be in (0, 1e4] s, got {}", self.duration),
            );
        }
        if !(2..=1_000_000).contains(&self.equilibrium_samples) {
            return bad(
                "equilibrium_samples",
                format!("must be 2 to 1000000, got {}", self.equilibrium_samples),
            );
        }
        Ok(())
    }
}

/// What the portrait analysis found: the trajectories and the equilibria.
#[derive(Debug, Clone)]
pub struct PortraitOutcome {
    /// The trajectories, one per grid point.
    pub trajectories: Vec<Trajectory>,
    /// Every equilibrium on the manifold.
    pub equilibria: Vec<Equilibrium>,
}

/// Runs the portrait of `portrait` for `config`.
pub fn portrait(
    config: &ZeroDynamicsConfig,
    portrait: &PortraitSpec,
) -> Result<PortraitOutcome, AnalysisError> {
    let model = ZeroDynamics::new(config.clone())?;
    let (lo, hi) = model.zeta1_range();
    let f = portrait.zeta1_fraction;
    let grid = PortraitGrid::uniform(
        (f * lo, f * hi),
        portrait.zeta1_count,
        (portrait.zeta2[0], portrait.zeta2[1]),
        portrait.zeta2_count,
        portrait.elbow,
        portrait.duration,
    );
    Ok(PortraitOutcome {
        trajectories: model.phase_portrait(&grid)?,
        equilibria: model.equilibria(portrait.equilibrium_samples)?,
    })
}

/// The circle of the analysis.
pub type ZeroDynamicsPath = FramedPath<2, Ellipse<2>>;
/// The controller of the analysis.
pub type ZeroDynamicsController = PathFollower<2, EulerLagrange<ArmModel>, ZeroDynamicsPath>;

/// The scenario, built: arm with its centred limits, circle, target, controller settings.
#[derive(Debug, Clone)]
pub struct ZeroDynamics {
    config: ZeroDynamicsConfig,
    arm: ArmModel,
    path: ZeroDynamicsPath,
    target: Vector2<f64>,
    q_mid: [f64; 3],
    /// cos of the half-range of ζ1 about the direction of the target (see `new`).
    reach_cos: f64,
}

/// One recorded sample of a zero-dynamics trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortraitSample {
    /// Time (s).
    pub t: f64,
    /// ζ1 = q₁ + q₂ + q₃ (rad).
    pub zeta1: f64,
    /// ζ2 = q̇₁ + q̇₂ + q̇₃ (rad/s).
    pub zeta2: f64,
    /// The joints (rad).
    pub q: [f64; 3],
    /// Distance from the output to the target point (m): 0 on the manifold.
    pub target_error: f64,
}

/// One trajectory of the phase portrait.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Its initial (ζ1, ζ2).
    pub start: (f64, f64),
    /// Its branch at the start.
    pub elbow: Elbow,
    /// The recorded samples.
    pub samples: Vec<PortraitSample>,
    /// Controller evaluations with a damped (near-singular) solve of (4.19).
    pub damped_steps: usize,
    /// Controller evaluations with a saturated input.
    pub saturated_steps: usize,
    /// Smallest σ_min(β) seen.
    pub min_sigma: f64,
    /// Worst joint-limit excess over the recorded samples (rad; 0 inside the limits).
    pub limit_excess: f64,
    /// Why the trajectory failed, if it did (then `samples` is empty: the continuous
    /// loop returns all or nothing).
    pub error: Option<String>,
}

/// A grid of initial conditions (ζ1, ζ2) for [`ZeroDynamics::phase_portrait`].
#[derive(Debug, Clone, PartialEq)]
pub struct PortraitGrid {
    /// ζ1 values (rad).
    pub zeta1: Vec<f64>,
    /// ζ2 values (rad/s).
    pub zeta2: Vec<f64>,
    /// The branch the initial configurations are taken on.
    pub elbow: Elbow,
    /// Duration of each trajectory (s).
    pub duration: f64,
}

impl PortraitGrid {
    /// `n1` × `n2` evenly spaced points on [ζ1 range] × [ζ2 range] (ends included).
    pub fn uniform(
        zeta1: (f64, f64),
        n1: usize,
        zeta2: (f64, f64),
        n2: usize,
        elbow: Elbow,
        duration: f64,
    ) -> Self {
        let lin = |(a, b): (f64, f64), n: usize| -> Vec<f64> {
            match n {
                0 => Vec::new(),
                1 => vec![0.5 * (a + b)],
                _ => (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect(),
            }
        };
        PortraitGrid {
            zeta1: lin(zeta1, n1),
            zeta2: lin(zeta2, n2),
            elbow,
            duration,
        }
    }
}

/// The kind of an equilibrium, from the eigenvalues of its zero-dynamics linearization.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stability {
    /// Both eigenvalues with negative real part.
    AsymptoticallyStable,
    /// An eigenvalue with positive real part.
    Unstable,
    /// Eigenvalues on the imaginary axis (to the tolerance): the linearization decides
    /// nothing.
    Marginal,
}

/// An equilibrium of the closed loop on the zero-dynamics manifold (q̇ = 0, q̈ = 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Equilibrium {
    /// The configuration.
    pub q: [f64; 3],
    /// ζ1 there.
    pub zeta1: f64,
    /// The loop parameter τ of [`ZeroDynamics::loop_configuration`].
    pub tau: f64,
    /// The branch (sign of q₂).
    pub elbow: Elbow,
    /// Smallest singular value of the output Jacobian J (2×3).
    pub sigma_min_output: f64,
    /// det [J; 1 1 1] = l₁l₂ sin q₂: zero where the chart ζ1 is singular.
    pub det_chart: f64,
    /// The bias r(q) of (4.18) there.
    pub bias: [f64; 3],
    /// The eigenvalues (re, im) of the zero dynamics linearized in the chart
    /// c = nᵀq (n the unit null vector of J there): the intrinsic pair.
    pub zero_dynamics_eigenvalues: [(f64, f64); 2],
    /// The 6 eigenvalues (re, im) of the full closed loop linearized there (the four
    /// designed poles of the η and ξ loops and the zero-dynamics pair), sorted by real
    /// part.
    pub closed_loop_eigenvalues: Vec<(f64, f64)>,
    /// From the zero-dynamics pair.
    pub stability: Stability,
}

/// A singular configuration of the chart ζ on the manifold: links 1 and 2 stretched.
#[derive(Debug, Clone, PartialEq)]
pub struct Fold {
    /// The configuration (q₂ = 0).
    pub q: [f64; 3],
    /// ζ1 there: an extreme value of ζ1 on the manifold.
    pub zeta1: f64,
    /// The loop parameter τ (0 or π).
    pub tau: f64,
    /// Smallest singular value of J (2×3) there: J keeps full rank.
    pub sigma_min_output: f64,
    /// det [J; 1 1 1] (zero).
    pub det_chart: f64,
    /// (ζ̇1, ζ̇2) of the closed loop at rest there: both vanish although the arm is not at
    /// an equilibrium (the chart is singular).
    pub zeta_rate: (f64, f64),
    /// ‖q̈‖ of the closed loop at rest there.
    pub qddot_norm: f64,
    /// q̈ projected on the unit null vector of J (the acceleration along the manifold;
    /// its sign says which branch the arm leaves the fold into).
    pub along: f64,
}

impl ZeroDynamics {
    /// Builds the scenario: checks the settings, finds the target point σ(η1_ref) and the
    /// mid-limits configuration T⁻¹(η_ref, ξ = 0, ζ1 = 0) on `config.elbow`, and centres
    /// the joint limits on it.
    pub fn new(config: ZeroDynamicsConfig) -> Result<Self, AnalysisError> {
        let bad = |name: &str, reason: String| {
            Err(AnalysisError::Setting {
                name: name.to_string(),
                reason,
            })
        };
        if config.arm.links != 3 {
            return bad(
                "arm.links",
                format!("Example 4 has 3 links, got {}", config.arm.links),
            );
        }
        let w = config.limit_half_width;
        if !(w.is_finite() && w > 0.0) {
            return bad("limit_half_width", format!("must be positive, got {w}"));
        }
        if !(config.step.is_finite() && config.step > 0.0) || config.record_every == 0 {
            return bad(
                "step/record_every",
                "need a positive step and record_every ≥ 1".into(),
            );
        }
        if !config.eta1_ref.is_finite() {
            return bad("eta1_ref", "must be finite".into());
        }
        let circle = Ellipse::circle(
            Vector::<2>::new(config.center[0], config.center[1]),
            config.radius,
            Vector::<2>::new(1.0, 0.0),
            Vector::<2>::new(0.0, 1.0),
        )?;
        let path = FramedPath::new(circle, FrameChoice::Auto, ProjectionSettings::default())?;
        let s = config.eta1_ref.rem_euclid(path.length());
        let (k, lambda) = path.arclength().locate(path.curve(), s);
        let target = path.curve().point(k, lambda);
        let target = Vector2::new(target[0], target[1]);
        // ζ1 is reachable where the wrist p − l e_ζ1 is within 2l of the base (links of
        // equal length l): cos(ζ1 − θ_p) ≥ (|p|² + l² − 4l²)/(2l|p|) =: reach_cos. The loop
        // parametrization below needs −1 < reach_cos < 1: a bounded range of ζ1, whose ends
        // are the folds.
        let l = config.arm.length;
        let pn = target.norm();
        let reach_cos = (pn * pn + l * l - 4.0 * l * l) / (2.0 * l * pn);
        if !(pn > 0.0 && reach_cos > -1.0 && reach_cos < 1.0) {
            return bad(
                "center/radius/eta1_ref",
                format!(
                    "the target ({:.3}, {:.3}) must be within reach of the arm and leave ζ1 a bounded range \
                     (cos of the half-range {reach_cos:.3})",
                    target[0], target[1]
                ),
            );
        }
        let q_mid = planar_ik(l, &target, 0.0, config.elbow).ok_or_else(|| {
            AnalysisError::Failed(format!(
                "ζ1 = 0 is out of reach at the target ({:.3}, {:.3})",
                target[0], target[1]
            ))
        })?;
        let p = PlanarParams {
            q_min: -w,
            q_max: w,
            ..config.arm.clone()
        };
        let limits = Limits::symmetric_inputs(
            q_mid.iter().map(|q| q - w).collect(),
            q_mid.iter().map(|q| q + w).collect(),
            3,
            config.arm.torque_limit,
        )?;
        let arm = planar_arm(&p)?.with_limits(limits)?;
        Ok(ZeroDynamics {
            config,
            arm,
            path,
            target,
            q_mid,
            reach_cos,
        })
    }

    /// The settings.
    pub fn config(&self) -> &ZeroDynamicsConfig {
        &self.config
    }
    /// The arm, with the centred limits.
    pub fn arm(&self) -> &ArmModel {
        &self.arm
    }
    /// The circle.
    pub fn path(&self) -> &ZeroDynamicsPath {
        &self.path
    }
    /// The point held, σ(η1_ref).
    pub fn target(&self) -> [f64; 2] {
        [self.target[0], self.target[1]]
    }
    /// T⁻¹(η_ref, ξ = 0, ζ = 0): the mid-point of the joint limits.
    pub fn mid_configuration(&self) -> [f64; 3] {
        self.q_mid
    }
    /// The limits (centred on [`ZeroDynamics::mid_configuration`]).
    pub fn limits(&self) -> &Limits {
        self.arm.limits()
    }
    /// The extreme values of ζ1 on the manifold (the two folds), lowest first.
    pub fn zeta1_range(&self) -> (f64, f64) {
        let theta = self.target[1].atan2(self.target[0]);
        let half = self.reach_cos.acos();
        (theta - half, theta + half)
    }

    /// The controller settings: PD on η1 holding η1_ref (PositionPd Hold), PD on ξ1,
    /// (4.19) with W = I and the bias (4.18) from the centred limits, saturation at ±10
    /// (unless `saturate` is off).
    pub fn controller_settings(&self) -> ControllerSettings {
        let (kp, kd) = self.config.tangential_gains;
        let (xp, xd) = self.config.transversal_gains;
        ControllerSettings {
            tangential: TangentialLaw::PositionPd {
                kp,
                kd,
                reference: PositionProfile::Hold {
                    position: self.config.eta1_ref,
                },
            },
            transversal: TransversalLaw::Pd {
                kp: vec![xp],
                kd: vec![xd],
            },
            redundancy: RedundancySettings {
                bias: BiasSettings::JointLimits,
                ..RedundancySettings::default()
            },
            saturate: self.config.saturate,
            singularity: None,
            along_path: None,
            joint_path: None,
        }
    }

    /// A fresh controller.
    pub fn controller(&self) -> Result<ZeroDynamicsController, AnalysisError> {
        Ok(PathFollower::new(
            EulerLagrange::new(self.arm.clone()),
            self.path.clone(),
            &self.controller_settings(),
            self.arm.limits(),
            3,
        )?)
    }

    /// The (perfect) plant.
    pub fn plant(&self) -> EulerLagrange<ArmModel> {
        EulerLagrange::new(self.arm.clone())
    }

    /// (ζ1, ζ2) of a state (q, q̇).
    pub fn zeta(x: &[f64]) -> (f64, f64) {
        (x[0] + x[1] + x[2], x[3] + x[4] + x[5])
    }

    /// x = T⁻¹(η_ref, ξ = 0, ζ1, ζ2) on the given branch: q by closed-form inverse
    /// kinematics with the end effector at the target and angle ζ1; q̇ the joint velocity
    /// with J q̇ = 0 (ẏ = 0, hence η2 = ξ2 = 0) and Σq̇ = ζ2. Errors where ζ1 is out of
    /// reach or at a fold (there [J; 1 1 1] is singular and ζ2 ≠ 0 is impossible).
    pub fn manifold_state(&self, zeta1: f64, zeta2: f64, elbow: Elbow) -> Result<[f64; 6], AnalysisError> {
        let not = |reason: String| {
            AnalysisError::Failed(format!(
                "no manifold state at ζ1 = {zeta1} on the {elbow:?} branch: {reason}"
            ))
        };
        let q = planar_ik(self.config.arm.length, &self.target, zeta1, elbow)
            .ok_or_else(|| not("out of reach".into()))?;
        let mut ws = self.arm.workspace();
        let j = self.output_jacobian(&mut ws, &q)?;
        let chart = chart_matrix(&j, &Vector3::new(1.0, 1.0, 1.0));
        let qd = chart
            .lu()
            .solve(&Vector3::new(0.0, 0.0, zeta2))
            .filter(|v| v.iter().all(|x| x.is_finite()))
            .ok_or_else(|| not("the chart [J; 1 1 1] is singular (links 1–2 stretched)".into()))?;
        Ok([q[0], q[1], q[2], qd[0], qd[1], qd[2]])
    }

    /// Whether ζ1 is inside the chart on `elbow`: reachable, and not at a fold (where
    /// [J; 1 1 1] is singular; 1e-9 of its largest value l₁l₂ = 1 is the margin).
    pub fn in_chart(&self, zeta1: f64, elbow: Elbow) -> bool {
        let l = self.config.arm.length;
        planar_ik(l, &self.target, zeta1, elbow).is_some_and(|q| (l * l * q[1].sin()).abs() > 1e-9)
    }

    /// The whole zero-dynamics manifold {q : h(q) = target} as a closed loop, τ ∈ [0, 2π):
    /// ζ1 = θ_p − Δ cos τ with Δ the half-range of ζ1, on the elbow-up branch for
    /// τ ∈ [0, π] and the elbow-down branch for τ ∈ (π, 2π). The two branches meet at the
    /// folds τ = 0 and τ = π (q₂ = 0), where the loop is smooth in q (q₂ changes sign
    /// linearly in τ).
    pub fn loop_configuration(&self, tau: f64) -> [f64; 3] {
        let (lo, hi) = self.zeta1_range();
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let tau = tau.rem_euclid(std::f64::consts::TAU);
        let zeta1 = mid - half * tau.cos();
        let elbow = if tau <= std::f64::consts::PI {
            Elbow::Up
        } else {
            Elbow::Down
        };
        planar_ik_clamped(self.config.arm.length, &self.target, zeta1, elbow)
    }

    /// The closed-loop ẋ = F(x, u(x)) of the controller at x (t = 0, the hold reference
    /// is constant), and the step report's σ_min(β) and damped flag.
    pub fn closed_loop(
        &self,
        controller: &mut ZeroDynamicsController,
        ws: &mut <EulerLagrange<ArmModel> as DynamicalSystem>::Workspace,
        plant: &EulerLagrange<ArmModel>,
        x: &[f64],
        xdot: &mut [f64],
    ) -> Result<(f64, bool), AnalysisError> {
        let mut u = [0.0; 3];
        let report = *controller.feedback_with_integral(0.0, x, 0.0, &mut u)?;
        plant.dynamics(ws, x, &u, xdot)?;
        Ok((report.resolution.sigma_min, report.resolution.damped))
    }

    /// One trajectory of the ideal continuous loop from x0 for `duration`, recorded every
    /// `record_every` RK4 steps. A failing controller step (e.g. the output leaves the
    /// tube) is recorded in [`Trajectory::error`] instead of failing the whole portrait.
    pub fn simulate(&self, x0: &[f64; 6], elbow: Elbow, duration: f64) -> Result<Trajectory, AnalysisError> {
        let mut controller = self.controller()?;
        let plant = self.plant();
        let mut ws = self.arm.workspace();
        let start = Self::zeta(x0);
        let result = simulate_continuous(
            &mut controller,
            &plant,
            x0,
            duration,
            self.config.step,
            self.config.record_every,
        );
        let (samples, error) = match result {
            Ok(s) => (s, None),
            Err(e) => (Vec::new(), Some(e.to_string())),
        };
        let mut out = Vec::with_capacity(samples.len());
        let mut min_sigma = f64::INFINITY;
        let mut limit_excess = 0.0f64;
        let limits = self.arm.limits();
        for s in &samples {
            for i in 0..3 {
                limit_excess = limit_excess
                    .max(limits.q_min[i] - s.x[i])
                    .max(s.x[i] - limits.q_max[i]);
            }
            let (zeta1, zeta2) = Self::zeta(&s.x);
            let y = self.output(&mut ws, &[s.x[0], s.x[1], s.x[2]])?;
            min_sigma = min_sigma.min(s.report.resolution.sigma_min);
            out.push(PortraitSample {
                t: s.t,
                zeta1,
                zeta2,
                q: [s.x[0], s.x[1], s.x[2]],
                target_error: (y - self.target).norm(),
            });
        }
        let events = controller.events();
        Ok(Trajectory {
            start,
            elbow,
            samples: out,
            damped_steps: events.damped_steps,
            saturated_steps: events.saturated_steps,
            min_sigma,
            limit_excess,
            error,
        })
    }

    /// The phase portrait of the zero dynamics (Figure 4.8): from every (ζ1, ζ2) of the
    /// grid that is on the manifold (out-of-reach points and folds are skipped), a
    /// trajectory of the closed loop started at T⁻¹(η_ref, 0, ζ1, ζ2).
    pub fn phase_portrait(&self, grid: &PortraitGrid) -> Result<Vec<Trajectory>, AnalysisError> {
        let mut out = Vec::with_capacity(grid.zeta1.len() * grid.zeta2.len());
        for &z1 in &grid.zeta1 {
            for &z2 in &grid.zeta2 {
                if !self.in_chart(z1, grid.elbow) {
                    continue;
                }
                let x0 = self.manifold_state(z1, z2, grid.elbow)?;
                out.push(self.simulate(&x0, grid.elbow, grid.duration)?);
            }
        }
        Ok(out)
    }

    /// q̈ of the closed loop at rest at configuration q.
    fn rest_acceleration(
        &self,
        controller: &mut ZeroDynamicsController,
        q: &[f64; 3],
    ) -> Result<Vector3<f64>, AnalysisError> {
        let plant = self.plant();
        let mut ws = plant.workspace();
        let x = [q[0], q[1], q[2], 0.0, 0.0, 0.0];
        let mut xdot = [0.0; 6];
        self.closed_loop(controller, &mut ws, &plant, &x, &mut xdot)?;
        Ok(Vector3::new(xdot[3], xdot[4], xdot[5]))
    }

    /// The unit null vector of J at q, oriented continuously along the manifold
    /// (the cross product of J's rows, which never vanishes while J has rank 2).
    fn null_vector(&self, q: &[f64; 3]) -> Result<Vector3<f64>, AnalysisError> {
        let mut ws = self.arm.workspace();
        let j = self.output_jacobian(&mut ws, q)?;
        let n = Vector3::new(j[(0, 0)], j[(0, 1)], j[(0, 2)]).cross(&Vector3::new(
            j[(1, 0)],
            j[(1, 1)],
            j[(1, 2)],
        ));
        Ok(n.normalize())
    }

    /// The acceleration along the manifold at rest, nᵀq̈, as a function of the loop
    /// parameter τ: its zeros are the equilibria (at rest on the manifold q̈ ∈ ker J).
    pub fn rest_drift(
        &self,
        controller: &mut ZeroDynamicsController,
        tau: f64,
    ) -> Result<f64, AnalysisError> {
        let q = self.loop_configuration(tau);
        Ok(self
            .null_vector(&q)?
            .dot(&self.rest_acceleration(controller, &q)?))
    }

    /// Every equilibrium on the manifold: sign changes of [`ZeroDynamics::rest_drift`] over
    /// `samples` values of τ, refined by bisection, each with its linearizations.
    pub fn equilibria(&self, samples: usize) -> Result<Vec<Equilibrium>, AnalysisError> {
        let mut controller = self.controller()?;
        let tau_at = |i: usize| std::f64::consts::TAU * i as f64 / samples as f64;
        let mut out = Vec::new();
        let mut prev = (tau_at(0), self.rest_drift(&mut controller, tau_at(0))?);
        for i in 1..=samples {
            let t = tau_at(i);
            let g = self.rest_drift(&mut controller, t)?;
            if g == 0.0 || (g > 0.0) != (prev.1 > 0.0) {
                let (mut a, mut b, mut ga) = (prev.0, t, prev.1);
                for _ in 0..60 {
                    let m = 0.5 * (a + b);
                    let gm = self.rest_drift(&mut controller, m)?;
                    if (gm > 0.0) == (ga > 0.0) {
                        a = m;
                        ga = gm;
                    } else {
                        b = m;
                    }
                }
                let tau = 0.5 * (a + b);
                // The parametrization wraps at 2π; a root there is the one at 0.
                if !out.iter().any(|e: &Equilibrium| {
                    let d = (e.tau - tau).rem_euclid(std::f64::consts::TAU);
                    d.min(std::f64::consts::TAU - d) < 1e-9
                }) {
                    out.push(self.equilibrium_at(&mut controller, tau)?);
                }
            }
            prev = (t, g);
        }
        Ok(out)
    }

    /// The folds of the chart ζ (links 1–2 stretched) at τ = 0 and τ = π, with the
    /// closed-loop (ζ̇1, ζ̇2) and q̈ at rest there.
    pub fn folds(&self) -> Result<Vec<Fold>, AnalysisError> {
        let mut controller = self.controller()?;
        let mut ws = self.arm.workspace();
        [0.0, std::f64::consts::PI]
            .into_iter()
            .map(|tau| {
                let q = self.loop_configuration(tau);
                let qdd = self.rest_acceleration(&mut controller, &q)?;
                let (sigma_min_output, det_chart) = self.jacobian_measures(&mut ws, &q)?;
                Ok(Fold {
                    q,
                    zeta1: q.iter().sum(),
                    tau,
                    sigma_min_output,
                    det_chart,
                    zeta_rate: (0.0, qdd.sum()),
                    qddot_norm: qdd.norm(),
                    along: self.null_vector(&q)?.dot(&qdd),
                })
            })
            .collect()
    }

    fn equilibrium_at(
        &self,
        controller: &mut ZeroDynamicsController,
        tau: f64,
    ) -> Result<Equilibrium, AnalysisError> {
        let q = self.loop_configuration(tau);
        let mut ws = self.arm.workspace();
        let (sigma_min_output, det_chart) = self.jacobian_measures(&mut ws, &q)?;
        let n = self.null_vector(&q)?;
        let reduced = self.zero_dynamics_matrix(controller, &q, &n)?;
        let zero_dynamics_eigenvalues = eigenvalues_2x2(&reduced);
        let full = self.closed_loop_jacobian(controller, &[q[0], q[1], q[2], 0.0, 0.0, 0.0])?;
        let mut closed_loop_eigenvalues: Vec<(f64, f64)> =
            full.complex_eigenvalues().iter().map(|c| (c.re, c.im)).collect();
        closed_loop_eigenvalues.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let mut bias = [0.0; 3];
        let limits = self.arm.limits();
        for i in 0..3 {
            // (4.18): r = −(u_max − u_min)/(x_max − x_min)·(x − x_min) + u_max.
            bias[i] = -(limits.u_max[i] - limits.u_min[i]) / (limits.q_max[i] - limits.q_min[i])
                * (q[i] - limits.q_min[i])
                + limits.u_max[i];
        }
        let max_re = zero_dynamics_eigenvalues
            .iter()
            .map(|e| e.0)
            .fold(f64::NEG_INFINITY, f64::max);
        let scale = zero_dynamics_eigenvalues
            .iter()
            .map(|e| e.0.hypot(e.1))
            .fold(0.0, f64::max);
        let stability = if max_re > 1e-6 * scale.max(1.0) {
            Stability::Unstable
        } else if max_re < -1e-6 * scale.max(1.0) {
            Stability::AsymptoticallyStable
        } else {
            Stability::Marginal
        };
        Ok(Equilibrium {
            q,
            zeta1: q.iter().sum(),
            tau,
            elbow: if q[1] < 0.0 { Elbow::Up } else { Elbow::Down },
            sigma_min_output,
            det_chart,
            bias,
            zero_dynamics_eigenvalues,
            closed_loop_eigenvalues,
            stability,
        })
    }

    /// The zero dynamics linearized at a configuration q_e of the manifold (at rest), in
    /// the chart c = wᵀq, ċ = wᵀq̇ (w a unit vector with [J; wᵀ] regular at q_e, e.g. the
    /// null vector of J, which is regular everywhere on the manifold): the 2×2 matrix
    /// [[0, 1], [∂c̈/∂c, ∂c̈/∂ċ]] by central differences. Its eigenvalues do not depend on
    /// the chart at an equilibrium. With w = (1, 1, 1) this is the (ζ1, ζ2) linearization.
    pub fn zero_dynamics_matrix(
        &self,
        controller: &mut ZeroDynamicsController,
        q_e: &[f64; 3],
        w: &Vector3<f64>,
    ) -> Result<Matrix2<f64>, AnalysisError> {
        let plant = self.plant();
        let mut pws = plant.workspace();
        let mut aws = self.arm.workspace();
        let c0 = w.dot(&Vector3::from(*q_e));
        let options = IkOptions::default();
        let target = [self.target[0], self.target[1]];
        let constraint = |c: f64| LinearConstraint {
            weights: w.iter().copied().collect(),
            value: c,
        };
        let mut cddot = |c: f64, cd: f64| -> Result<f64, AnalysisError> {
            let mut q = q_e.to_vec();
            solve_ik(&self.arm, &mut aws, &target, &[constraint(c)], &mut q, &options).map_err(|reason| {
                AnalysisError::Failed(format!("chart IK at c = {c} near q = {q_e:?}: {reason}"))
            })?;
            let qa = [q[0], q[1], q[2]];
            let j = self.output_jacobian(&mut aws, &qa)?;
            let chart = chart_matrix(&j, w);
            let qd = chart.lu().solve(&Vector3::new(0.0, 0.0, cd)).ok_or_else(|| {
                AnalysisError::Failed("the chart [J; wᵀ] is singular at the equilibrium".into())
            })?;
            let x = [qa[0], qa[1], qa[2], qd[0], qd[1], qd[2]];
            let mut xdot = [0.0; 6];
            self.closed_loop(controller, &mut pws, &plant, &x, &mut xdot)?;
            Ok(w.dot(&Vector3::new(xdot[3], xdot[4], xdot[5])))
        };
        let h = 1e-5;
        let dc = (cddot(c0 + h, 0.0)? - cddot(c0 - h, 0.0)?) / (2.0 * h);
        let dcd = (cddot(c0, h)? - cddot(c0, -h)?) / (2.0 * h);
        Ok(Matrix2::new(0.0, 1.0, dc, dcd))
    }

    /// The Jacobian ∂F/∂x of the closed loop ẋ = F(x, u(x)) at x by central differences.
    pub fn closed_loop_jacobian(
        &self,
        controller: &mut ZeroDynamicsController,
        x: &[f64; 6],
    ) -> Result<SMatrix<f64, 6, 6>, AnalysisError> {
        let plant = self.plant();
        let mut ws = plant.workspace();
        let h = 1e-6;
        let mut jac = SMatrix::<f64, 6, 6>::zeros();
        for k in 0..6 {
            let (mut xp, mut xm) = (*x, *x);
            xp[k] += h;
            xm[k] -= h;
            let (mut fp, mut fm) = ([0.0; 6], [0.0; 6]);
            self.closed_loop(controller, &mut ws, &plant, &xp, &mut fp)?;
            self.closed_loop(controller, &mut ws, &plant, &xm, &mut fm)?;
            for i in 0..6 {
                jac[(i, k)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        Ok(jac)
    }

    fn output_jacobian(
        &self,
        ws: &mut <ArmModel as MechanicalModel>::Workspace,
        q: &[f64; 3],
    ) -> Result<DMatrix<f64>, AnalysisError> {
        let mut kin = KinematicsTerms::zeros(2, 3);
        self.arm.kinematics_terms(ws, q, &[0.0; 3], &mut kin)?;
        Ok(kin.jacobian)
    }

    fn output(
        &self,
        ws: &mut <ArmModel as MechanicalModel>::Workspace,
        q: &[f64; 3],
    ) -> Result<Vector2<f64>, AnalysisError> {
        let mut kin = KinematicsTerms::zeros(2, 3);
        self.arm.kinematics_terms(ws, q, &[0.0; 3], &mut kin)?;
        Ok(Vector2::new(kin.y[0], kin.y[1]))
    }

    /// (σ_min(J), det [J; 1 1 1]) at q.
    pub fn jacobian_measures(
        &self,
        ws: &mut <ArmModel as MechanicalModel>::Workspace,
        q: &[f64; 3],
    ) -> Result<(f64, f64), AnalysisError> {
        let j = self.output_jacobian(ws, q)?;
        let sigma = j.singular_values().min();
        let chart = chart_matrix(&j, &Vector3::new(1.0, 1.0, 1.0));
        Ok((sigma, chart.determinant()))
    }
}

/// Inverse kinematics of the planar 3-link arm with links of length `l`: end effector at
/// `p`, end-effector angle `phi` = q₁ + q₂ + q₃, links 1–2 on branch `elbow`. None when
/// the wrist p − l e_φ is out of reach of links 1–2.
pub fn planar_ik(l: f64, p: &Vector2<f64>, phi: f64, elbow: Elbow) -> Option<[f64; 3]> {
    let w = p - l * Vector2::new(phi.cos(), phi.sin());
    let c2 = (w.norm_squared() - 2.0 * l * l) / (2.0 * l * l);
    if !(-1.0..=1.0).contains(&c2) {
        return None;
    }
    Some(ik_from_cos(l, &w, c2, phi, elbow))
}

/// [`planar_ik`] with cos q₂ clamped to [−1, 1], for points at a fold where rounding
/// puts the wrist a hair out of reach.
fn planar_ik_clamped(l: f64, p: &Vector2<f64>, phi: f64, elbow: Elbow) -> [f64; 3] {
    let w = p - l * Vector2::new(phi.cos(), phi.sin());
    let c2 = ((w.norm_squared() - 2.0 * l * l) / (2.0 * l * l)).clamp(-1.0, 1.0);
    ik_from_cos(l, &w, c2, phi, elbow)
}

fn ik_from_cos(l: f64, w: &Vector2<f64>, c2: f64, phi: f64, elbow: Elbow) -> [f64; 3] {
    let s2 = elbow.sign() * (1.0 - c2 * c2).max(0.0).sqrt();
    let q2 = s2.atan2(c2);
    let q1 = w[1].atan2(w[0]) - (l * s2).atan2(l + l * c2);
    // q₃ closes ζ1 = φ exactly (no wrapping), so Σq is the ζ1 asked for.
    [q1, q2, phi - q1 - q2]
}

/// [J; wᵀ] for the 2×3 output Jacobian J: the Jacobian of (y, wᵀq), regular exactly
/// where c = wᵀq is a chart of the manifold.
fn chart_matrix(j: &DMatrix<f64>, w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        j[(0, 0)],
        j[(0, 1)],
        j[(0, 2)],
        j[(1, 0)],
        j[(1, 1)],
        j[(1, 2)],
        w[0],
        w[1],
        w[2],
    )
}

/// Eigenvalues (re, im) of a real 2×2 matrix, the larger real part first (then the
/// positive imaginary part).
pub fn eigenvalues_2x2(m: &Matrix2<f64>) -> [(f64, f64); 2] {
    let e = m.complex_eigenvalues();
    let mut v = [(e[0].re, e[0].im), (e[1].re, e[1].im)];
    v.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.total_cmp(&a.1)));
    v
}

/// Writes trajectories as CSV with the header `trajectory,t,zeta1,zeta2` (trajectory =
/// its index in the slice), one row per recorded sample.
pub fn write_portrait_csv<W: Write>(trajectories: &[Trajectory], mut out: W) -> io::Result<()> {
    writeln!(out, "trajectory,t,zeta1,zeta2")?;
    for (i, tr) in trajectories.iter().enumerate() {
        for s in &tr.samples {
            writeln!(out, "{i},{},{},{}", s.t, s.zeta1, s.zeta2)?;
        }
    }
    Ok(())
}
