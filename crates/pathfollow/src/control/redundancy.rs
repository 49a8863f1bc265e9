//! Redundancy resolution (4.17)–(4.19): the input closest to a bias r(x) in the W-norm
//! among those that give the commanded (η̈1, ξ̈1) = v:
//!
//! min (u − r)ᵀW(u − r)  s.t.  βu = v − α   ⇒   u = r + W⁻¹βᵀ(βW⁻¹βᵀ)⁻¹(v − α − βr),
//!
//! which is (4.19) rearranged to need one P×P solve. With N = P it is the plain inverse.
//! The bias r of (4.18) pushes each joint away from the ends of its (preferred) range.
//!
//! Near a singularity of β (Remark 4.2.7) the solve is damped (βW⁻¹βᵀ + δ²I) and the
//! step reports it; the smallest singular value of β is reported every step.
//!
//! # Torque-driven arms: the kinetic metric and the internal damping
//!
//! With a constant diagonal W and joint torques as inputs, (4.19) minimizes a torque norm
//! at every instant, and such local torque minimization is known to whip the light links
//! of a redundant arm (Hollerbach & Suh, 1987): the internal motion it leaves is
//! undamped, and the joint-limit bias (4.18), a spring in input units, cannot hold it
//! (the Panda with W = I leaves its wrist limits by 5 rad). For mechanical systems with
//! one input per joint ([`Metric::Inertia`]) W is the kinetic energy of the commanded
//! acceleration, W = AᵀM(q)⁻¹A. With β = Dŷ J M⁻¹ A this gives
//!
//! W⁻¹βᵀ = A⁻¹(DŷJ)ᵀ,   βW⁻¹βᵀ = DŷJ M⁻¹ (DŷJ)ᵀ,
//!
//! the dynamically consistent resolution (Khatib's operational-space inverse J̄ = M⁻¹Jᵀ
//! (JM⁻¹Jᵀ)⁻¹): the bias r acts on the joints through (I − J̄J)ᵀ, which accelerates only
//! the internal motion q̇_N = (I − J̄J)q̇, M-orthogonal to the motion of the outputs. The
//! bias then carries a rate term ([`DampingSettings::Inertial`]),
//!
//! r(x) = r_(4.18)(q) − d A⁻¹M(q)q̇,
//!
//! whose power on the internal motion is −d q̇ᵀ(I − J̄J)ᵀMq̇ = −2d·½q̇_NᵀMq̇_N: it removes
//! the internal kinetic energy at rate 2d, so the internal velocity decays as e^{−dt}
//! (time constant 1/d) but for the coupling of the internal and output motions.
//!
//! Either way the transversal and tangential dynamics stay exactly linear: whatever W and
//! r are, (4.19) gives βu = v − α, so the tube coordinates' ÿ is v on a perfect model; W
//! and r only choose which of the inputs that produce v is applied.

use nalgebra::{DMatrix, SMatrix};
use serde::{Deserialize, Serialize};

use super::error::ControlError;
use super::qp::{ConstrainedOutcome, ConstrainedQp};
use super::spectrum::WarmEigen;
use crate::path::Vector;
use crate::system::{BiasCoordinate, KineticTerms, Limits};

/// Settings of the redundancy resolution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RedundancySettings {
    /// Diagonal of W (one positive weight per input); empty means W = I.
    #[serde(default)]
    pub weights: Vec<f64>,
    /// The bias r(x).
    #[serde(default)]
    pub bias: BiasSettings,
    /// Below this smallest singular value of β the solve is damped and an event raised.
    #[serde(default = "default_singular_threshold")]
    pub singular_threshold: f64,
    /// The metric of (4.17): the diagonal `weights`, or the kinetic energy of the
    /// commanded acceleration (module docs; then `weights` must be empty).
    #[serde(default)]
    pub metric: Metric,
    /// The rate term of the bias (module docs; default none).
    #[serde(default)]
    pub damping: DampingSettings,
    /// Respect the input bounds exactly by the QP of [`super::qp`] (path first, then
    /// speed, then the bias) instead of the closed form (4.19) followed by saturation.
    /// The QP's solvers are built on first use and updated in place; one allocation per
    /// solve remains inside Clarabel. The closed form allocates nothing.
    #[serde(default)]
    pub constrained: bool,
}

fn default_singular_threshold() -> f64 {
    1e-4
}

impl Default for RedundancySettings {
    fn default() -> Self {
        Self {
            weights: Vec::new(),
            bias: BiasSettings::default(),
            singular_threshold: default_singular_threshold(),
            metric: Metric::default(),
            damping: DampingSettings::default(),
            constrained: false,
        }
    }
}

/// Which bias r(x) to use in (4.17).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BiasSettings {
    /// r ≡ 0: minimum W-weighted effort.
    Zero,
    /// (4.18) on every joint with finite limits, input i acting on joint i. `preferred`
    /// optionally replaces a joint's range [x_c,min, x_c,max] in (4.18) (e.g. the S3
    /// wrist runs 0–45° and 45–90°); it must lie inside the joint limits.
    #[default]
    JointLimits,
    /// (4.18) with preferred ranges for some joints: (joint index, min, max).
    PreferredRanges {
        /// (joint, min, max) triples.
        ranges: Vec<(usize, f64, f64)>,
    },
}

/// The metric W of (4.17).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// W = diag(`weights`) (W = I when empty), as in the thesis.
    #[default]
    Weights,
    /// W = AᵀM(q)⁻¹A, the kinetic energy of the commanded acceleration: the dynamically
    /// consistent resolution of torque-driven arms (module docs). Needs a mechanical
    /// system with one input per joint and a diagonal A.
    Inertia,
}

/// The rate term of the bias.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DampingSettings {
    /// No rate term: (4.18) as printed.
    #[default]
    None,
    /// r −= d A⁻¹M(q)q̇: the internal kinetic energy decays at rate 2d (module docs).
    /// Needs `metric = "inertia"`.
    Inertial {
        /// d (1/s): the internal velocity's decay rate, 1/(time constant).
        rate: f64,
    },
}

/// The built redundancy resolution.
#[derive(Debug, Clone, PartialEq)]
pub struct Redundancy {
    w_inv: Vec<f64>,
    /// Per input: (state index j, slope, offset) of r_i = slope·x_j + offset, or None
    /// for r_i = 0.
    bias: Vec<Option<(usize, f64, f64)>>,
    singular_threshold: f64,
    /// W = AᵀM⁻¹A (the kinetic terms come with each solve).
    inertia: bool,
    /// d of [`DampingSettings::Inertial`] (0 without).
    damping_rate: f64,
    /// The constrained QP variant (W, the input bounds and its solvers), or None.
    constrained: Option<ConstrainedQp>,
    /// Scratch: W⁻¹βᵀ (m × P) and r.
    wbt: DMatrix<f64>,
    r: Vec<f64>,
    /// Inputs held at zero for the next solves (an actuator against a stop, §5.2.4).
    frozen: Vec<bool>,
    /// A bias given from outside for the next solves (a held joint path,
    /// [`super::joint_reference`]), in place of (4.18) and its rate term.
    held: Vec<f64>,
    holding: bool,
    /// Rows of β from this one on are free (not held; [`Redundancy::prepare_free`]).
    held_rows: usize,
    /// σ_min² of ββᵀ, warm-started from the last step's eigenvectors (P > 3).
    spectrum: WarmEigen,
}

/// What one resolution reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Resolution {
    /// Smallest singular value of β (Remark 4.2.7).
    pub sigma_min: f64,
    /// True when the solve was damped because σ_min fell below the threshold.
    pub damped: bool,
    /// The constrained variant's report (None for the closed form).
    pub constrained: Option<ConstrainedOutcome>,
}

/// The bias coordinates of an arm: input i drives joint i when i < `dof` and the joint
/// has finite limits (4.18); every other input has r_i = 0.
pub fn joint_coordinates(dof: usize, limits: &Limits) -> Vec<Option<BiasCoordinate>> {
    (0..limits.u_min.len())
        .map(|i| {
            (i < dof && i < limits.q_min.len() && limits.q_min[i].is_finite() && limits.q_max[i].is_finite())
                .then(|| BiasCoordinate {
                    state: i,
                    min: limits.q_min[i],
                    max: limits.q_max[i],
                })
        })
        .collect()
}

impl Redundancy {
    /// Builds (4.17)–(4.19) for a system with `dof` joints, whose inputs obey `limits`:
    /// input i drives joint i (i < N) when that joint has finite limits (4.18), and has
    /// r_i = 0 otherwise. A preferred range may name any joint with an input of its own,
    /// also one without finite limits (it then gives that joint its bias).
    pub fn new(settings: &RedundancySettings, dof: usize, limits: &Limits) -> Result<Self, ControlError> {
        let m = limits.u_min.len();
        Self::build(settings, &joint_coordinates(dof, limits), limits, |j| {
            if j >= m.min(dof) {
                return Err(format!(
                    "joint {j} does not exist or has no input of its own (N = {dof}, m = {m})"
                ));
            }
            Ok((j, limits.q_min[j], limits.q_max[j]))
        })
    }

    /// Builds (5.21)–(5.25) with the bias coordinates a system describes
    /// ([`crate::system::ControlAffineSystem::bias_coordinates`]): input i pushes state
    /// entry `coordinates[i].state` away from the ends of its range (5.22), (5.24), or
    /// has r_i = 0 (5.23). A preferred range `(j, min, max)` of
    /// [`BiasSettings::PreferredRanges`] names the state coordinate j (a joint or a
    /// steering angle); it must lie inside that coordinate's range.
    pub fn with_coordinates(
        settings: &RedundancySettings,
        coordinates: &[Option<BiasCoordinate>],
        limits: &Limits,
    ) -> Result<Self, ControlError> {
        let m = limits.u_min.len();
        if coordinates.len() != m {
            return Err(ControlError::DimensionMismatch {
                what: "bias coordinates",
                expected: m,
                found: coordinates.len(),
            });
        }
        for (i, c) in coordinates.iter().enumerate() {
            if let Some(c) = c
                && !(c.min.is_finite() && c.max.is_finite() && c.min < c.max)
            {
                return Err(ControlError::InvalidSetting {
                    name: "bias coordinates",
                    reason: format!(
                        "input {i}: range [{}, {}] must be finite and non-empty",
                        c.min, c.max
                    ),
                });
            }
        }
        Self::build(settings, coordinates, limits, |j| {
            coordinates
                .iter()
                .enumerate()
                .find_map(|(i, c)| c.filter(|c| c.state == j).map(|c| (i, c.min, c.max)))
                .ok_or_else(|| format!("state coordinate {j} has no input that the bias drives"))
        })
    }

    /// The common part: weights, threshold, bias lines. `preferred(j)` maps a preferred
    /// range's coordinate to (input, min, max) of its admissible range.
    fn build(
        settings: &RedundancySettings,
        coordinates: &[Option<BiasCoordinate>],
        limits: &Limits,
        preferred: impl Fn(usize) -> Result<(usize, f64, f64), String>,
    ) -> Result<Self, ControlError> {
        let m = limits.u_min.len();
        let weights = if settings.weights.is_empty() {
            vec![1.0; m]
        } else {
            settings.weights.clone()
        };
        if weights.len() != m {
            return Err(ControlError::DimensionMismatch {
                what: "redundancy.weights",
                expected: m,
                found: weights.len(),
            });
        }
        if let Some((i, w)) = weights
            .iter()
            .enumerate()
            .find(|(_, w)| !(w.is_finite() && **w > 0.0))
        {
            return Err(ControlError::InvalidSetting {
                name: "redundancy.weights",
                reason: format!("W must be positive definite: weight {i} is {w}"),
            });
        }
        let t = settings.singular_threshold;
        if !(t.is_finite() && t >= 0.0) {
            return Err(ControlError::InvalidSetting {
                name: "redundancy.singular_threshold",
                reason: format!("must be ≥ 0, got {t}"),
            });
        }
        let mut ranges: Vec<Option<(usize, f64, f64)>> = match settings.bias {
            BiasSettings::Zero => vec![None; m],
            _ => coordinates
                .iter()
                .map(|c| c.map(|c| (c.state, c.min, c.max)))
                .collect(),
        };
        if let BiasSettings::PreferredRanges { ranges: wanted } = &settings.bias {
            for &(j, lo, hi) in wanted {
                let (input, qlo, qhi) = preferred(j).map_err(|reason| ControlError::InvalidSetting {
                    name: "redundancy.bias.ranges",
                    reason,
                })?;
                if !(lo.is_finite() && hi.is_finite() && lo < hi) || lo < qlo || hi > qhi {
                    return Err(ControlError::InvalidSetting {
                        name: "redundancy.bias.ranges",
                        reason: format!(
                            "preferred range [{lo}, {hi}] of joint {j} must be non-empty and inside its limits [{qlo}, {qhi}]"
                        ),
                    });
                }
                ranges[input] = Some((j, lo, hi));
            }
        }
        let bias = ranges
            .iter()
            .enumerate()
            .map(|(i, range)| {
                range.and_then(|(state, lo, hi)| {
                    let (umin, umax) = (limits.u_min[i], limits.u_max[i]);
                    // (4.18): r = −(u_max − u_min)/(x_max − x_min)·(x − x_min) + u_max.
                    (umin.is_finite() && umax.is_finite()).then(|| {
                        let slope = -(umax - umin) / (hi - lo);
                        (state, slope, umax - slope * lo)
                    })
                })
            })
            .collect();
        let inertia = settings.metric == Metric::Inertia;
        if inertia && !settings.weights.is_empty() {
            return Err(ControlError::InvalidSetting {
                name: "redundancy.weights",
                reason: "the inertia metric is W = AᵀM⁻¹A: give no weights".into(),
            });
        }
        if inertia && settings.constrained {
            return Err(ControlError::InvalidSetting {
                name: "redundancy.constrained",
                reason: "the constrained resolution uses the diagonal weights, not the inertia metric".into(),
            });
        }
        let damping_rate = match settings.damping {
            DampingSettings::None => 0.0,
            DampingSettings::Inertial { rate } => {
                if !inertia {
                    return Err(ControlError::InvalidSetting {
                        name: "redundancy.damping",
                        reason: "the inertial rate term damps the internal motion of the inertia metric: set metric = \"inertia\"".into(),
                    });
                }
                if !(rate.is_finite() && rate >= 0.0) {
                    return Err(ControlError::InvalidSetting {
                        name: "redundancy.damping.rate",
                        reason: format!("must be finite and ≥ 0 (1/s), got {rate}"),
                    });
                }
                rate
            }
        };
        let w_inv: Vec<f64> = weights.iter().map(|w| 1.0 / w).collect();
        Ok(Self {
            constrained: settings
                .constrained
                .then(|| ConstrainedQp::new(&w_inv, &limits.u_min, &limits.u_max)),
            w_inv,
            bias,
            singular_threshold: t,
            inertia,
            damping_rate,
            wbt: DMatrix::zeros(m, 0),
            r: vec![0.0; m],
            frozen: vec![false; m],
            held: vec![0.0; m],
            holding: false,
            held_rows: usize::MAX,
            spectrum: WarmEigen::default(),
        })
    }

    /// Holds input `i` at zero in the following solves (true) or releases it: the
    /// input leaves (5.21)–(5.25) (its W⁻¹ entry and its bias become 0) so that the
    /// others produce v alone — e.g. a steering rate while the steering is against its
    /// stop. Out-of-range indices are ignored.
    pub fn set_frozen(&mut self, i: usize, frozen: bool) {
        if let Some(f) = self.frozen.get_mut(i) {
            *f = frozen;
        }
    }

    /// Releases every frozen input.
    pub fn clear_frozen(&mut self) {
        self.frozen.iter_mut().for_each(|f| *f = false);
    }

    /// Whether W is the kinetic metric ([`Metric::Inertia`]): then every solve needs the
    /// system's [`KineticTerms`].
    pub fn uses_inertia(&self) -> bool {
        self.inertia
    }

    /// Prepares the scratch for P outputs (called once by the controller).
    pub fn prepare(&mut self, outputs: usize) {
        self.wbt = DMatrix::zeros(self.w_inv.len(), outputs);
        self.held = vec![0.0; self.w_inv.len()];
        self.spectrum = WarmEigen::with_size(outputs);
    }

    /// Leaves the last `free` of the P rows out of every solve: βu = v − α is asked only
    /// of the first P − `free` (a free tool rotation, [`crate::path::TubeMap::free_components`]),
    /// so u is the weighted least-norm solution of those alone and the freedom goes to
    /// the bias. Errors with the constrained QP, whose rows are fixed.
    pub fn prepare_free(&mut self, outputs: usize, free: usize) -> Result<(), ControlError> {
        if free > 0 && self.constrained.is_some() {
            return Err(ControlError::InvalidSetting {
                name: "redundancy.constrained",
                reason: "the constrained resolution holds every output; a path with free components needs \
                         the closed form"
                    .into(),
            });
        }
        if free >= outputs {
            return Err(ControlError::InvalidSetting {
                name: "free components",
                reason: format!("{free} of {outputs} outputs free leaves nothing to follow"),
            });
        }
        self.held_rows = outputs - free;
        Ok(())
    }

    /// Uses `bias` (one entry per input) as r for the next solves in place of (4.18)
    /// and its rate term, until called with None. Allocates nothing (after `prepare`).
    pub fn hold_bias(&mut self, bias: Option<&[f64]>) {
        match bias {
            Some(b) if b.len() == self.held.len() => {
                self.held.copy_from_slice(b);
                self.holding = true;
            }
            _ => self.holding = false,
        }
    }

    /// r(x) of (4.18)/(5.22)–(5.24) at configuration q (or the whole state x, when
    /// the bias coordinates reach beyond the configuration), written into `out`.
    pub fn bias(&self, q: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.bias[i].map_or(0.0, |(j, s, c)| s * q[j] + c);
        }
    }

    /// u of (4.19)/(5.25) for β, α, v at configuration q (or the whole state x: the
    /// bias reads the coordinates it was built with). With [`Metric::Inertia`], `kinetic`
    /// gives DŷJ (P × N) and the system's [`KineticTerms`] (without them the solve uses
    /// the diagonal weights). Allocates nothing (after `prepare`).
    pub fn resolve<const P: usize>(
        &mut self,
        beta: &DMatrix<f64>,
        alpha: &Vector<P>,
        v: &Vector<P>,
        q: &[f64],
        kinetic: Option<(&DMatrix<f64>, &KineticTerms)>,
        u: &mut [f64],
    ) -> Resolution {
        let m = self.w_inv.len();
        let mut r = std::mem::take(&mut self.r);
        self.bias(q, &mut r);
        let kinetic = kinetic.filter(|_| self.inertia);
        if self.holding {
            r.copy_from_slice(&self.held);
        } else if let Some((_, k)) = kinetic {
            // The rate term −d A⁻¹M(q)q̇.
            for (i, ri) in r.iter_mut().enumerate().take(k.momentum.len()) {
                *ri -= self.damping_rate * k.momentum[i] / k.input_gain[i];
            }
        }
        for (ri, f) in r.iter_mut().zip(&self.frozen) {
            if *f {
                *ri = 0.0;
            }
        }
        // G = βW⁻¹βᵀ, ββᵀ (for σ_min) and the right side v − α − βr.
        let mut g = SMatrix::<f64, P, P>::zeros();
        let mut bbt = SMatrix::<f64, P, P>::zeros();
        let mut rhs = v - alpha;
        let held_rows = self.held_rows.min(P);
        for i in held_rows..P {
            // A free row: z_i = 0 and no column of W⁻¹βᵀ, so it moves nothing; G and
            // ββᵀ get a diagonal entry that is neither singular nor the smallest (below).
            rhs[i] = 0.0;
            for k in 0..m {
                self.wbt[(k, i)] = 0.0;
            }
        }
        for i in 0..held_rows {
            for k in 0..m {
                rhs[i] -= beta[(i, k)] * r[k];
                self.wbt[(k, i)] = match kinetic {
                    _ if self.frozen[k] => 0.0,
                    // W⁻¹βᵀ = A⁻¹(DŷJ)ᵀ for W = AᵀM⁻¹A.
                    Some((jeta, kt)) if k < kt.input_gain.len() => jeta[(i, k)] / kt.input_gain[k],
                    Some(_) => 0.0,
                    None => self.w_inv[k] * beta[(i, k)],
                };
            }
            for j in 0..=i {
                let (mut s, mut b) = (0.0, 0.0);
                for k in 0..m {
                    s += beta[(i, k)] * self.wbt[(k, j)];
                    b += beta[(i, k)] * beta[(j, k)];
                }
                g[(i, j)] = s;
                g[(j, i)] = s;
                bbt[(i, j)] = b;
                bbt[(j, i)] = b;
            }
        }
        if held_rows < P {
            let top = (0..held_rows).map(|i| bbt[(i, i)]).fold(0.0_f64, f64::max);
            for i in held_rows..P {
                g[(i, i)] = 1.0;
                // ≥ every eigenvalue of the held block (its largest diagonal bounds its
                // smallest eigenvalue), so σ_min is the held rows' own.
                bbt[(i, i)] = top.max(f64::MIN_POSITIVE);
            }
        }
        let sigma_min = self.spectrum.min_eigenvalue(bbt).max(0.0).sqrt();
        let mut damped = sigma_min.is_nan() || sigma_min < self.singular_threshold;
        if let Some(qp) = &mut self.constrained {
            let outcome = qp.solve(beta, alpha, v, &r, &self.frozen, u);
            self.r = r;
            return Resolution {
                sigma_min,
                damped,
                constrained: Some(outcome),
            };
        }
        let z = damped_solve(g, rhs, sigma_min, self.singular_threshold, &mut damped);
        for k in 0..m {
            let mut s = r[k];
            for i in 0..P {
                s += self.wbt[(k, i)] * z[i];
            }
            u[k] = s;
        }
        self.r = r;
        Resolution {
            sigma_min,
            damped,
            constrained: None,
        }
    }
}

/// z = G⁻¹ rhs for the weighted minimum-norm resolution (4.17)–(4.19), damped when
/// `damped` (σ_min below `threshold`): damped least squares (Nakamura–Hanafusa), δ²
/// growing from 0 at the threshold to threshold² at σ = 0, so the command stays
/// continuous. When G is not positive definite even so (only with a zero threshold at
/// an exact singularity) z = 0, which commands the bias alone, and `damped` is set.
/// Shared by the torque-level resolution here and the velocity-level one.
pub(crate) fn damped_solve<const P: usize>(
    mut g: SMatrix<f64, P, P>,
    rhs: Vector<P>,
    sigma_min: f64,
    threshold: f64,
    damped: &mut bool,
) -> Vector<P> {
    if *damped {
        let ratio = if threshold > 0.0 {
            sigma_min / threshold
        } else {
            0.0
        };
        let delta2 = (1.0 - ratio * ratio).max(0.0) * threshold.max(1e-12).powi(2);
        for i in 0..P {
            g[(i, i)] += delta2;
        }
    }
    match g.cholesky() {
        Some(c) => c.solve(&rhs),
        None => {
            *damped = true;
            Vector::<P>::zeros()
        }
    }
}
