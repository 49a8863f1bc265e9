//! Path following for velocity-commanded arms: the transverse feedback linearization of
//! §4.2 at relative degree one.
//!
//! An arm that takes joint velocity setpoints (q̇ = u, [`crate::system::kinematic`]) has
//! y = h(q) and ẏ = J(q) u (2.4), so on the same tube coordinates ŷ = (η1, ξ1) of (4.4),
//! (4.9) — with the exact Jacobian Dŷ of E1 — the virtual output has relative degree one:
//!
//! d/dt (η1, ξ1) = Dŷ(y) J(q) u =: A(q) u.
//!
//! The design asks for the first-order linear system
//!
//! η̇1 = η2_ref(t),   ξ̇1^j = −k_j ξ1^j − k_i,j ∫ξ1^j   (j = 1 … P − 1),
//!
//! i.e. A u = w with w = (η2_ref, −kξ1 − k_i∫ξ1): the speed reference of
//! [`SpeedProfile`] (the feed-forward of (3.17), with nothing to integrate since η̇1 is
//! assigned directly), and per transversal axis a proportional law with optional integral
//! action (each axis closes to s + k, or to s² + k s + k_i with the integral, Hurwitz for
//! k > 0, k_i ≥ 0). The integral is not needed on a perfect model; it is there for the
//! robot's unmodelled velocity lag, which turns the rotation of the commanded velocity
//! along a curved path into a slowly varying cross-track disturbance: the velocity lags
//! the command by τ while the command turns at κV (curvature κ, speed V), so it drifts
//! across the path at ≈ κV²τ and the proportional law settles at ξ1 ≈ κV²τ/k (on the UR5
//! path at 0.1 m/s with τ = 30 ms this prediction from the curvature alone is within 4 %
//! of the measured residual, `tests/velocity_control.rs`). Linearized with the lag, each
//! axis closes to τs² + s + k (stable for every k > 0) or, with the integral, to
//! τs³ + s² + ks + k_i, Hurwitz iff k > τk_i.
//!
//! **Redundancy resolution**, as (4.17)–(4.19) one level down: the joint velocity closest
//! to a bias r(q) in the W-norm among those giving w,
//!
//! min (u − r)ᵀW(u − r)  s.t.  A u = w   ⇒   u = r + W⁻¹Aᵀ(AW⁻¹Aᵀ)⁻¹(w − A r),
//!
//! with r_i = k_b,i (q_pref,i − q_i) in rad/s ([`VelocityBias`]; the joint-limit variant
//! is (4.18) with the input bounds replaced by a bias speed). A(u − r) = w − Ar, so the
//! motion r causes is projected onto the W-weighted null space of A and leaves (η̇1, ξ̇1)
//! exactly as designed. When σ_min(A) falls below a threshold the solve is damped
//! (AW⁻¹Aᵀ + δ²I, δ² = (1 − (σ/σ_th)²)σ_th², as `redundancy.rs` does for β) and the step
//! reports it.
//!
//! **Saturation** to the velocity bounds scales the whole u by one factor s ≤ 1 rather
//! than clamping each joint: A(su) = s w keeps the commanded tube velocity's direction,
//! so ξ still decays (at s times the rate) instead of being pushed off the path by a
//! velocity turned by per-joint clamping.
//!
//! **Lag compensation** (optional, off by default): u ← u + τ̂ (u − u_prev)/Δt, the
//! first-order lead that undoes a lag τ̂ ≈ τ in q̇ = u/(τs + 1) for slowly varying
//! commands. It departs from A u = w by τ̂ times the command's rate; the exactness of the
//! design is for the ideal plant with it off.
//!
//! A step allocates nothing after construction.

// Index loops over several parallel buffers read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod continuous;
pub mod streaming;

pub use streaming::PositionStreaming;

use nalgebra::{DMatrix, SMatrix};
use serde::{Deserialize, Serialize};

use super::controller::{step_channel_names, write_step_channels};
use super::error::ControlError;
use super::outer::SpeedProfile;
use super::redundancy::damped_solve;
use super::slowdown::{SingularitySlowdown, sigma_min as sigma_min_of};
use super::spectrum::min_eigenvalue;
use crate::path::projection::WarmStart;
use crate::path::{TubeCoordinates, TubeMap, Vector};
use crate::sim::{Controller, ControllerError, Measurement};
use crate::system::{KinematicsTerms, MechanicalModel};

/// Largest output dimension (the fixed-size buffers of the transversal loop).
const MAX_OUTPUTS: usize = 8;

/// The transversal law ξ̇1^j = −k_j ξ1^j − k_i,j ∫ξ1^j, per axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VelocityTransversal {
    /// k per axis (1/s), > 0: the designed ξ1(t) = ξ1(0) e^{−kt} without integral.
    pub k: Vec<f64>,
    /// k_i per axis (1/s²), ≥ 0; empty for none. Each axis closes to s² + k s + k_i.
    #[serde(default)]
    pub ki: Vec<f64>,
    /// Conditional integration: ∫ξ1^j advances only while |ξ1^j| < window (m), so that
    /// the approach from a large error does not wind it up. Default: always.
    #[serde(default)]
    pub integral_window: Option<f64>,
}

impl VelocityTransversal {
    /// The same law with every root of each axis at −a (a > 0, 1/s): k = a without
    /// integral action (ξ1 = ξ1(0) e^{−at}), k = 2a and k_i = a² with it, (s + a)². The
    /// integral window is kept. A grid study's axis (`pathfollow sweep --transversal-pole`).
    pub fn with_pole(&self, a: f64) -> Self {
        let integral = !self.ki.is_empty();
        VelocityTransversal {
            k: vec![if integral { 2.0 * a } else { a }; self.k.len()],
            ki: if integral {
                vec![a * a; self.ki.len()]
            } else {
                Vec::new()
            },
            integral_window: self.integral_window,
        }
    }

    /// The same k (and k_i, 0 for none) on each of `axes` axes.
    pub fn uniform(axes: usize, k: f64, ki: f64) -> Self {
        VelocityTransversal {
            k: vec![k; axes],
            ki: if ki == 0.0 { Vec::new() } else { vec![ki; axes] },
            integral_window: None,
        }
    }

    /// The integral law with both roots of s² + k s + k_i at −a: k = 2a, k_i = a².
    pub fn double_pole(axes: usize, a: f64) -> Self {
        Self::uniform(axes, 1.0, 1.0).with_pole(a)
    }
}

/// The bias r(q) of the velocity-level resolution, in rad/s (or m/s) per joint.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum VelocityBias {
    /// r ≡ 0: the W-weighted minimum-norm joint velocity.
    #[default]
    Zero,
    /// (4.18) at the velocity level on every joint with finite limits: r = +speed at
    /// q_min, −speed at q_max, linear between, i.e. r_i = k_i (mid_i − q_i) with
    /// k_i = 2·speed/(q_max,i − q_min,i).
    JointLimits {
        /// The bias speed at the ends of the range (rad/s), ≥ 0.
        speed: f64,
    },
    /// As [`VelocityBias::JointLimits`] with (joint, min, max) ranges replacing the limits
    /// of the joints listed (each inside the joint's limits).
    PreferredRanges {
        /// The bias speed at the ends of each range (rad/s), ≥ 0.
        speed: f64,
        /// (joint, min, max) triples.
        ranges: Vec<(usize, f64, f64)>,
    },
    /// r_i = k_i (q_pref,i − q_i) with the gains and preferred positions given (N each;
    /// a zero gain leaves the joint unbiased).
    Preferred {
        /// k_i (1/s), ≥ 0.
        gains: Vec<f64>,
        /// q_pref,i (rad or m).
        positions: Vec<f64>,
    },
}

fn default_threshold() -> f64 {
    1e-3
}

fn yes() -> bool {
    true
}

/// Settings of the velocity-level path follower: what a scenario file would give.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VelocitySettings {
    /// η2_ref(t): the designed η̇1.
    pub speed: SpeedProfile,
    /// The ξ law.
    pub transversal: VelocityTransversal,
    /// r(q).
    #[serde(default)]
    pub bias: VelocityBias,
    /// Diagonal of W (one positive weight per joint); empty means W = I.
    #[serde(default)]
    pub weights: Vec<f64>,
    /// Below this σ_min(Dŷ J) (m/rad) the solve is damped and the step reports it.
    #[serde(default = "default_threshold")]
    pub singular_threshold: f64,
    /// Scale the command into the velocity bounds (module docs).
    #[serde(default = "yes")]
    pub saturate: bool,
    /// τ̂ (s) of the optional lead u + τ̂ u̇ (module docs); None: off.
    #[serde(default)]
    pub lag_compensation: Option<f64>,
    /// The speed reference scaled down near a singular configuration,
    /// s = clamp(σ_min(J)/slow_below, floor, 1) on η2_ref (`pathfollow::control::slowdown`);
    /// set from the scenario's `[controller.singularity]`, None: off.
    #[serde(skip)]
    pub singularity: Option<SingularitySlowdown>,
}

impl VelocitySettings {
    /// η2_ref as `speed`, the same k, k_i on every axis, no bias, W = I, saturation on.
    pub fn new(speed: SpeedProfile, transversal: VelocityTransversal) -> Self {
        VelocitySettings {
            speed,
            transversal,
            bias: VelocityBias::Zero,
            weights: Vec::new(),
            singular_threshold: default_threshold(),
            saturate: true,
            lag_compensation: None,
            singularity: None,
        }
    }
}

/// Everything one step computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VelocityReport<const P: usize> {
    /// Time of the step.
    pub t: f64,
    /// (η1, ξ1), Dŷ and the projection; `yhat_dot` is Dŷ J q̇ at the measured velocity
    /// (zero when none was given).
    pub tube: TubeCoordinates<P>,
    /// The designed tube velocity w = (η2_ref, −kξ1 − k_i∫ξ1).
    pub w: Vector<P>,
    /// Dŷ J u of the command sent (w unless damped, saturated or lag-compensated).
    pub commanded: Vector<P>,
    /// σ_min(Dŷ J).
    pub sigma_min: f64,
    /// Whether the solve was damped.
    pub damped: bool,
    /// Joints whose command exceeded its bound before scaling.
    pub saturated: usize,
    /// The singularity slow-down's factor on η2_ref at this step (1: not slowed).
    pub speed_scale: f64,
    /// The saturation scale s ∈ (0, 1] (1: none).
    pub scale: f64,
}

/// Running counts over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VelocityEvents {
    /// Steps taken.
    pub steps: usize,
    /// Steps with a damped solve.
    pub damped_steps: usize,
    /// Time of the first damped step.
    pub first_damped_at: Option<f64>,
    /// Steps scaled into the velocity bounds.
    pub saturated_steps: usize,
}

/// The velocity-level path follower (module docs) for an arm model `M` (only h(q) and
/// J(q) are used) on a path `T`.
pub struct VelocityFollower<const P: usize, M: MechanicalModel, T: TubeMap<P>> {
    model: M,
    path: T,
    speed: SpeedProfile,
    k: [f64; MAX_OUTPUTS],
    ki: [f64; MAX_OUTPUTS],
    window: f64,
    /// Per joint (k_b, q_pref): r_i = k_b (q_pref − q_i).
    bias: Vec<(f64, f64)>,
    w_inv: Vec<f64>,
    threshold: f64,
    saturate: bool,
    v_max: Vec<f64>,
    lag: f64,
    /// The user's factor on η2_ref ([`VelocityFollower::set_speed_scale`]).
    speed_scale: f64,
    /// The singularity slow-down on η2_ref (None: off).
    singularity: Option<SingularitySlowdown>,
    // Workspace, allocated once.
    ws: M::Workspace,
    kin: KinematicsTerms,
    zeros: Vec<f64>,
    /// A = Dŷ J, P × N.
    a: DMatrix<f64>,
    /// W⁻¹Aᵀ, N × P.
    wat: DMatrix<f64>,
    r: Vec<f64>,
    u_prev: Vec<f64>,
    // State: Algorithm 1's memory, ∫ξ1, the previous step.
    warm: Option<WarmStart>,
    xi_integral: [f64; MAX_OUTPUTS],
    previous_time: Option<f64>,
    last: Option<VelocityReport<P>>,
    events: VelocityEvents,
}

fn setting(name: &'static str, reason: String) -> ControlError {
    ControlError::InvalidSetting { name, reason }
}

impl<const P: usize, M: MechanicalModel, T: TubeMap<P>> VelocityFollower<P, M, T> {
    /// Builds the controller for `model` on `path`; `velocity_limits` (N, > 0, +∞ for
    /// none) are the bounds the command is scaled into (the plant's rate limits). Checks
    /// every setting and that each loop is Hurwitz.
    pub fn new(
        model: M,
        path: T,
        settings: &VelocitySettings,
        velocity_limits: &[f64],
    ) -> Result<Self, ControlError> {
        let n = model.dof();
        if model.output_dim() != P {
            return Err(ControlError::DimensionMismatch {
                what: "model output (P)",
                expected: P,
                found: model.output_dim(),
            });
        }
        if !(2..=MAX_OUTPUTS).contains(&P) {
            return Err(setting(
                "P",
                format!("2 to {MAX_OUTPUTS} outputs are supported, got {P}"),
            ));
        }
        if n < P {
            return Err(setting(
                "joints",
                format!("{n} joint velocities cannot follow a path in R^{P}: need N ≥ P (Remark 4.2.6)"),
            ));
        }
        if velocity_limits.len() != n {
            return Err(ControlError::DimensionMismatch {
                what: "velocity_limits",
                expected: n,
                found: velocity_limits.len(),
            });
        }
        if let Some((i, v)) = velocity_limits
            .iter()
            .enumerate()
            .find(|(_, v)| v.is_nan() || **v <= 0.0)
        {
            return Err(setting(
                "velocity_limits",
                format!("joint {i}: a velocity bound must be > 0 (+∞ for none), got {v}"),
            ));
        }
        check_speed(&settings.speed)?;
        let axes = P - 1;
        let tr = &settings.transversal;
        let mut k = [0.0; MAX_OUTPUTS];
        let mut ki = [0.0; MAX_OUTPUTS];
        if tr.k.len() != axes {
            return Err(ControlError::DimensionMismatch {
                what: "transversal.k",
                expected: axes,
                found: tr.k.len(),
            });
        }
        if !tr.ki.is_empty() && tr.ki.len() != axes {
            return Err(ControlError::DimensionMismatch {
                what: "transversal.ki",
                expected: axes,
                found: tr.ki.len(),
            });
        }
        for j in 0..axes {
            k[j] = tr.k[j];
            ki[j] = tr.ki.get(j).copied().unwrap_or(0.0);
            if !(k[j].is_finite() && k[j] > 0.0 && ki[j].is_finite() && ki[j] >= 0.0) {
                return Err(ControlError::NotHurwitz {
                    law: "transversal",
                    setting: "transversal",
                    reason: format!(
                        "axis ξ^{}: ξ̇ = −k ξ − k_i ∫ξ closes to s² + {} s + {}, Hurwitz only for \
                         k = transversal.k > 0 and k_i = transversal.ki ≥ 0",
                        j + 1,
                        k[j],
                        ki[j]
                    ),
                });
            }
        }
        let window = tr.integral_window.unwrap_or(f64::INFINITY);
        if window.is_nan() || window <= 0.0 {
            return Err(setting(
                "transversal.integral_window",
                format!("the integration window must be > 0 m, got {window}"),
            ));
        }
        let weights = if settings.weights.is_empty() {
            vec![1.0; n]
        } else {
            settings.weights.clone()
        };
        if weights.len() != n {
            return Err(ControlError::DimensionMismatch {
                what: "weights",
                expected: n,
                found: weights.len(),
            });
        }
        if let Some((i, w)) = weights
            .iter()
            .enumerate()
            .find(|(_, w)| !(w.is_finite() && **w > 0.0))
        {
            return Err(setting(
                "weights",
                format!("W must be positive definite: weight {i} is {w}"),
            ));
        }
        if let Some(slow) = &settings.singularity {
            slow.validate()?;
        }
        let t = settings.singular_threshold;
        if !(t.is_finite() && t >= 0.0) {
            return Err(setting(
                "singular_threshold",
                format!("must be finite and ≥ 0, got {t}"),
            ));
        }
        let lag = settings.lag_compensation.unwrap_or(0.0);
        if !(lag.is_finite() && lag >= 0.0) {
            return Err(setting(
                "lag_compensation",
                format!("the compensated lag τ̂ must be finite and ≥ 0 s, got {lag}"),
            ));
        }
        let bias = build_bias(&settings.bias, &model)?;
        let ws = model.workspace();
        Ok(Self {
            kin: KinematicsTerms::zeros(P, n),
            zeros: vec![0.0; n],
            a: DMatrix::zeros(P, n),
            wat: DMatrix::zeros(n, P),
            r: vec![0.0; n],
            u_prev: vec![0.0; n],
            speed: settings.speed,
            k,
            ki,
            window,
            bias,
            w_inv: weights.iter().map(|w| 1.0 / w).collect(),
            threshold: t,
            saturate: settings.saturate,
            v_max: velocity_limits.to_vec(),
            lag,
            speed_scale: 1.0,
            singularity: settings.singularity,
            ws,
            warm: None,
            xi_integral: [0.0; MAX_OUTPUTS],
            previous_time: None,
            last: None,
            events: VelocityEvents::default(),
            model,
            path,
        })
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }
    /// The path.
    pub fn path(&self) -> &T {
        &self.path
    }
    /// The last step's report.
    pub fn last(&self) -> Option<&VelocityReport<P>> {
        self.last.as_ref()
    }
    /// Event counts so far.
    pub fn events(&self) -> &VelocityEvents {
        &self.events
    }
    /// A = Dŷ J of the last step (P × N): d/dt(η1, ξ1) = A q̇.
    pub fn tube_jacobian(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// The bias r(q) of the last step.
    pub fn bias(&self) -> &[f64] {
        &self.r
    }
    /// Multiplies the designed η̇1 = η2_ref(t) by `scale` ≥ 0 from the next step on: the
    /// user's speed override (e.g. to bring the tool to rest at the end of an open path).
    /// The transversal law is untouched. Non-finite or negative values are taken as 0.
    pub fn set_speed_scale(&mut self, scale: f64) {
        self.speed_scale = if scale.is_finite() { scale.max(0.0) } else { 0.0 };
    }

    /// The user's speed factor ([`VelocityFollower::set_speed_scale`]; 1 unless set).
    pub fn speed_scale(&self) -> f64 {
        self.speed_scale
    }

    /// Whether ∫ξ1 advances at this ξ1 (the conditional integration window).
    pub fn integrates(&self, xi1: f64) -> bool {
        xi1.abs() < self.window
    }

    /// The first warm start by a global search (Assumption 4.2.1) at configuration `q`;
    /// checks that the output is inside the tube there and resets the integrals.
    pub fn initialize(&mut self, q: &[f64]) -> Result<(), ControlError> {
        self.start_on_path(q)?;
        self.events = VelocityEvents::default();
        Ok(())
    }

    /// Follows `path` from now on, handing the old one back in its place (a swap: no
    /// allocation), as [`crate::control::PathFollower::switch_path`]: the warm start
    /// found anew at `q`, ∫ξ1 from 0, the events go on counting.
    pub fn switch_path(&mut self, path: &mut T, q: &[f64]) -> Result<(), ControlError> {
        std::mem::swap(&mut self.path, path);
        self.start_on_path(q)
    }

    /// Algorithm 1's first warm start at `q` (global search), ∫ξ1 at 0.
    fn start_on_path(&mut self, q: &[f64]) -> Result<(), ControlError> {
        self.model
            .kinematics_terms(&mut self.ws, q, &self.zeros, &mut self.kin)?;
        let y = Vector::<P>::from_fn(|i, _| self.kin.y[i]);
        let mut warm = self.path.start(&y);
        self.path
            .evaluate(&mut warm, &y, &Vector::<P>::zeros())
            .map_err(|source| ControlError::OutsideTube {
                y: y.iter().copied().collect(),
                source,
            })?;
        self.warm = Some(warm);
        self.xi_integral = [0.0; MAX_OUTPUTS];
        self.previous_time = None;
        Ok(())
    }

    /// One sampled control step at time t and measured configuration q (and velocity q̇
    /// when measured, for the reported η2, ξ2 only): writes the joint-velocity command u.
    /// ∫ξ1 advances by the backward-rectangle rule over the elapsed period, as the PI of
    /// (3.17) does (§4.3.3). Allocates nothing (the first call initializes).
    pub fn compute(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: Option<&[f64]>,
        u: &mut [f64],
    ) -> Result<&VelocityReport<P>, ControlError> {
        self.feedback(t, q, qdot, None, u)
    }

    /// The static feedback u(t, q, ∫ξ1) with the integrals given (P − 1 entries) instead
    /// of advanced, for continuous-time loops where they are integrator states with
    /// derivative ξ1 (inside the window). No lag compensation (it needs a period).
    pub fn feedback_with_integral(
        &mut self,
        t: f64,
        q: &[f64],
        integral: &[f64],
        u: &mut [f64],
    ) -> Result<&VelocityReport<P>, ControlError> {
        self.feedback(t, q, None, Some(integral), u)
    }

    fn feedback(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: Option<&[f64]>,
        integral: Option<&[f64]>,
        u: &mut [f64],
    ) -> Result<&VelocityReport<P>, ControlError> {
        let n = self.zeros.len();
        for (what, len) in [
            ("measured q", q.len()),
            ("command u", u.len()),
            ("measured q̇", qdot.map_or(n, <[f64]>::len)),
        ] {
            if len != n {
                return Err(ControlError::DimensionMismatch {
                    what,
                    expected: n,
                    found: len,
                });
            }
        }
        if let Some(i) = integral
            && i.len() != P - 1
        {
            return Err(ControlError::DimensionMismatch {
                what: "∫ξ1",
                expected: P - 1,
                found: i.len(),
            });
        }
        if self.warm.is_none() {
            self.initialize(q)?;
        }
        // System: y = h(q), J(q) (J̇q̇ is not needed: q̇ = 0 is passed).
        self.model
            .kinematics_terms(&mut self.ws, q, &self.zeros, &mut self.kin)?;
        let y = Vector::<P>::from_fn(|i, _| self.kin.y[i]);
        let j = &self.kin.jacobian;
        let ydot = match qdot {
            None => Vector::<P>::zeros(),
            Some(v) => Vector::<P>::from_fn(|i, _| (0..n).map(|c| j[(i, c)] * v[c]).sum()),
        };
        // Path: Algorithm 1 and the tube coordinates with Dŷ (E1).
        let Some(warm) = self.warm.as_mut() else {
            return Err(setting("state", "not initialized".to_string()));
        };
        let tube = self.path.evaluate(warm, &y, &ydot)?;
        // A = Dŷ J.
        let d = &tube.jacobian;
        for r in 0..P {
            for c in 0..n {
                let mut s = 0.0;
                for k in 0..P {
                    s += d[(r, k)] * j[(k, c)];
                }
                self.a[(r, c)] = s;
            }
        }
        // The designed tube velocity w.
        let axes = P - 1;
        match integral {
            Some(i) => self.xi_integral[..axes].copy_from_slice(i),
            None => {
                if let Some(t0) = self.previous_time {
                    for jx in 0..axes {
                        let xi = tube.yhat[jx + 1];
                        if self.integrates(xi) {
                            self.xi_integral[jx] += xi * (t - t0);
                        }
                    }
                }
            }
        }
        // Near a singular configuration the speed reference slows (see `slowdown`): the
        // joint speed the tangential motion needs stays that at σ_min(J) = slow_below.
        let singular_scale = self
            .singularity
            .as_ref()
            .map_or(1.0, |slow| slow.scale(sigma_min_of::<P>(j)));
        let mut w = Vector::<P>::zeros();
        w[0] = self.speed_scale * singular_scale * self.speed.at(t).0;
        for jx in 0..axes {
            w[jx + 1] = -self.k[jx] * tube.yhat[jx + 1] - self.ki[jx] * self.xi_integral[jx];
        }
        // Bias and the resolution u = r + W⁻¹Aᵀ(AW⁻¹Aᵀ + δ²I)⁻¹(w − A r).
        for (i, ri) in self.r.iter_mut().enumerate() {
            let (gain, target) = self.bias[i];
            *ri = gain * (target - q[i]);
        }
        let mut g = SMatrix::<f64, P, P>::zeros();
        let mut aat = SMatrix::<f64, P, P>::zeros();
        let mut rhs = w;
        for r in 0..P {
            for c in 0..n {
                rhs[r] -= self.a[(r, c)] * self.r[c];
                self.wat[(c, r)] = self.w_inv[c] * self.a[(r, c)];
            }
            for s in 0..=r {
                let (mut gs, mut bs) = (0.0, 0.0);
                for c in 0..n {
                    gs += self.a[(r, c)] * self.wat[(c, s)];
                    bs += self.a[(r, c)] * self.a[(s, c)];
                }
                g[(r, s)] = gs;
                g[(s, r)] = gs;
                aat[(r, s)] = bs;
                aat[(s, r)] = bs;
            }
        }
        let sigma_min = min_eigenvalue(aat).max(0.0).sqrt();
        let mut damped = sigma_min.is_nan() || sigma_min < self.threshold;
        let z = damped_solve(g, rhs, sigma_min, self.threshold, &mut damped);
        for c in 0..n {
            let mut s = self.r[c];
            for r in 0..P {
                s += self.wat[(c, r)] * z[r];
            }
            u[c] = s;
        }
        // Optional lead against the robot's velocity lag (sampled steps only).
        if integral.is_none() {
            let dt = self.previous_time.map(|t0| t - t0).filter(|dt| *dt > 0.0);
            for c in 0..n {
                let raw = u[c];
                if let (Some(dt), true) = (dt, self.lag > 0.0) {
                    u[c] += self.lag * (raw - self.u_prev[c]) / dt;
                }
                self.u_prev[c] = raw;
            }
            self.previous_time = Some(t);
        }
        // Saturation by one common scale (module docs).
        let mut saturated = 0;
        let mut scale: f64 = 1.0;
        for c in 0..n {
            let over = u[c].abs() / self.v_max[c];
            if over > 1.0 {
                saturated += 1;
                scale = scale.min(1.0 / over);
            }
        }
        if self.saturate && scale < 1.0 {
            for uc in u.iter_mut() {
                *uc *= scale;
            }
        } else {
            scale = 1.0;
        }
        let commanded = Vector::<P>::from_fn(|r, _| (0..n).map(|c| self.a[(r, c)] * u[c]).sum());
        let e = &mut self.events;
        e.steps += 1;
        e.saturated_steps += usize::from(saturated > 0);
        if damped {
            e.damped_steps += 1;
            e.first_damped_at.get_or_insert(t);
        }
        self.last = Some(VelocityReport {
            t,
            tube,
            w,
            commanded,
            sigma_min,
            damped,
            saturated,
            speed_scale: singular_scale,
            scale,
        });
        Ok(self.last.as_ref().expect("just set"))
    }

    /// The names of the logged channels: those of [`crate::control::PathFollower`] where
    /// they mean the same (eta1, eta2 and xi2_j at the measured velocity, …, v_i = w_i
    /// the designed tube velocity), then "scale" and the commanded tube velocity
    /// "eta2_cmd", "xi2_cmd_j".
    pub fn channel_names() -> Vec<String> {
        let mut c = step_channel_names::<P>();
        c.extend((0..P).map(|i| format!("v{i}")));
        c.push("scale".to_string());
        c.push("eta2_cmd".to_string());
        c.extend((1..P).map(|j| format!("xi2_cmd_{j}")));
        c.push("speed_scale".to_string());
        c
    }
}

fn check_speed(speed: &SpeedProfile) -> Result<(), ControlError> {
    let ok = match *speed {
        SpeedProfile::Constant { speed } => speed.is_finite(),
        SpeedProfile::SmoothStart { speed, rise_time } => {
            speed.is_finite() && rise_time.is_finite() && rise_time > 0.0
        }
    };
    if ok {
        Ok(())
    } else {
        Err(setting(
            "speed",
            format!("{speed:?} is not a finite speed with a positive rise time"),
        ))
    }
}

/// Per joint (k_b, q_pref) of r_i = k_b (q_pref − q_i) for the settings.
fn build_bias<M: MechanicalModel>(bias: &VelocityBias, model: &M) -> Result<Vec<(f64, f64)>, ControlError> {
    let n = model.dof();
    let limits = model.limits();
    let check_speed = |speed: f64| {
        if speed.is_finite() && speed >= 0.0 {
            Ok(())
        } else {
            Err(setting(
                "bias.speed",
                format!("the bias speed must be finite and ≥ 0 rad/s, got {speed}"),
            ))
        }
    };
    // (4.18) with a bias speed: +speed at lo, −speed at hi.
    let line = |speed: f64, lo: f64, hi: f64| (2.0 * speed / (hi - lo), 0.5 * (lo + hi));
    let mid_range = |speed: f64| -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let (lo, hi) = (limits.q_min[i], limits.q_max[i]);
                if lo.is_finite() && hi.is_finite() && hi > lo {
                    line(speed, lo, hi)
                } else {
                    (0.0, 0.0)
                }
            })
            .collect()
    };
    match bias {
        VelocityBias::Zero => Ok(vec![(0.0, 0.0); n]),
        VelocityBias::JointLimits { speed } => {
            check_speed(*speed)?;
            Ok(mid_range(*speed))
        }
        VelocityBias::PreferredRanges { speed, ranges } => {
            check_speed(*speed)?;
            let mut out = mid_range(*speed);
            for &(j, lo, hi) in ranges {
                if j >= n {
                    return Err(setting(
                        "bias.ranges",
                        format!("joint {j} does not exist (N = {n})"),
                    ));
                }
                let (qlo, qhi) = (limits.q_min[j], limits.q_max[j]);
                if !(lo.is_finite() && hi.is_finite() && lo < hi) || lo < qlo || hi > qhi {
                    return Err(setting(
                        "bias.ranges",
                        format!(
                            "preferred range [{lo}, {hi}] of joint {j} must be non-empty and inside its limits [{qlo}, {qhi}]"
                        ),
                    ));
                }
                out[j] = line(*speed, lo, hi);
            }
            Ok(out)
        }
        VelocityBias::Preferred { gains, positions } => {
            for (what, v) in [("bias.gains", gains), ("bias.positions", positions)] {
                if v.len() != n {
                    return Err(ControlError::DimensionMismatch {
                        what,
                        expected: n,
                        found: v.len(),
                    });
                }
            }
            if let Some((i, g)) = gains
                .iter()
                .enumerate()
                .find(|(_, g)| !(g.is_finite() && **g >= 0.0))
            {
                return Err(setting(
                    "bias.gains",
                    format!("joint {i}: a bias gain must be finite and ≥ 0 (1/s), got {g}"),
                ));
            }
            if let Some((i, p)) = positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
                return Err(setting(
                    "bias.positions",
                    format!("joint {i}: the preferred position must be finite, got {p}"),
                ));
            }
            Ok(gains.iter().copied().zip(positions.iter().copied()).collect())
        }
    }
}

impl<const P: usize, M: MechanicalModel, T: TubeMap<P>> Controller for VelocityFollower<P, M, T> {
    fn channels(&self) -> Vec<String> {
        Self::channel_names()
    }

    fn step(&mut self, t: f64, meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        self.compute(t, meas.q.as_slice(), Some(meas.qdot.as_slice()), u)
            .map(|_| ())
            .map_err(|e| format!("t = {t:.3} s, q = {:?}: {e}", meas.q.as_slice()).into())
    }

    fn report(&self, out: &mut [f64]) {
        let Some(r) = &self.last else { return };
        let mut i = write_step_channels(&r.tube, r.sigma_min, r.damped, r.saturated, out);
        out[i..i + P].copy_from_slice(r.w.as_slice());
        i += P;
        out[i] = r.scale;
        i += 1;
        out[i..i + P].copy_from_slice(r.commanded.as_slice());
        i += P;
        out[i] = r.speed_scale;
    }
}
