//! The path-following controller of Figure 4.1, one `step` per control period:
//!
//! measurement → x̂ → y, ẏ, a, b (system) → Algorithm 1 and tube coordinates (path)
//! → α, β (decoupling) → v (outer loops) → u (redundancy resolution) → saturation.
//!
//! Built once from (model, path, gains); everything a step computes lives in buffers
//! allocated at construction, so [`PathFollower::compute`] allocates nothing.

use nalgebra::{DMatrix, SMatrix};
use serde::{Deserialize, Serialize};

use super::decoupling::Decoupling;
use super::error::ControlError;
use super::joint_reference::{JointPathTracker, JointPathTracking};
use super::outer::{AlongPath, TangentialLaw, TangentialState, TransversalGains, TransversalLaw};
use super::redundancy::{Redundancy, RedundancySettings, Resolution};
use super::slowdown::{SingularitySlowdown, sigma_min};
use crate::path::projection::{Projection, WarmStart};
use crate::path::{TubeCoordinates, TubeMap, Vector};
use crate::sim::{Controller, ControllerError, Measurement};
use crate::system::{ControlAffineSystem, KineticTerms, Limits, OutputSplit};

/// Gains and options of the controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSettings {
    /// v_η.
    pub tangential: TangentialLaw,
    /// v_ξ.
    pub transversal: TransversalLaw,
    /// u from v.
    #[serde(default)]
    pub redundancy: RedundancySettings,
    /// Clamp the commanded input to the input limits (counted).
    #[serde(default = "yes")]
    pub saturate: bool,
    /// Scale the speed reference down near a singular configuration (None: never).
    #[serde(default)]
    pub singularity: Option<SingularitySlowdown>,
    /// A speed profile along the path for the speed PI: η2_ref = ρ(t)·v(η1), the time
    /// profile shaping only the start ([`TangentialLaw::speed_reference`]). Planned from
    /// the model (`crate::planning`), not read from a file; None: η2_ref(t).
    #[serde(skip)]
    pub along_path: Option<AlongPath>,
    /// Hold a planned joint path in the null space instead of the joint-limit bias
    /// ([`super::joint_reference`]; needs the inertia metric). None: the bias of
    /// `redundancy`.
    #[serde(skip)]
    pub joint_path: Option<JointPathTracking>,
}

fn yes() -> bool {
    true
}

/// Everything one step computed, for the log (η, ξ, k*, λ*, iterations, margins).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport<const P: usize> {
    /// Time of the step.
    pub t: f64,
    /// (η1, ξ1) and (η2, ξ2).
    pub tube: TubeCoordinates<P>,
    /// The outer loops' output v = (v_η, v_ξ).
    pub v: Vector<P>,
    /// σ_min(β) and whether the solve was damped.
    pub resolution: Resolution,
    /// Inputs clamped this step.
    pub saturated: usize,
    /// The factor s ∈ (0, 1] the speed reference was scaled by near a singular
    /// configuration (1: not slowed; see [`ControllerSettings::singularity`]).
    pub speed_scale: f64,
    /// σ_min(J) of the output Jacobian, where the slow-down computes it.
    pub jacobian_sigma_min: Option<f64>,
    /// The scale the speed reference was multiplied by in all: `speed_scale` times the
    /// user's [`PathFollower::set_speed_scale`].
    pub reference_scale: f64,
}

/// Running counts over a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Events {
    /// Steps with a damped (near-singular) solve.
    pub damped_steps: usize,
    /// Time of the first damped step.
    pub first_damped_at: Option<f64>,
    /// Where on the path the first damped step was: (segment k*, λ*).
    pub first_damped_on_path: Option<(usize, f64)>,
    /// Saturated input components, summed over steps.
    pub saturated_inputs: usize,
    /// Steps with at least one saturated input.
    pub saturated_steps: usize,
    /// Steps taken.
    pub steps: usize,
    /// Steps where the constrained QP could not hold the path constraint within the
    /// input bounds (a transversal slack was needed).
    pub path_relaxed_steps: usize,
    /// Steps where the constrained QP relaxed the tangential command.
    pub tangential_relaxed_steps: usize,
    /// Steps whose speed reference was scaled below 1 near a singular configuration.
    pub slowed_steps: usize,
    /// The lowest speed scale of the run (1 when never slowed; 0 before the first step).
    pub lowest_speed_scale: f64,
}

/// The transverse-feedback-linearizing path-following controller (Chapters 3–5).
///
/// `S` is any system with the split ÿ = a + b u ([`ControlAffineSystem`]); `T` any path
/// ([`TubeMap`]): a framed spline or a level-set circle.
pub struct PathFollower<const P: usize, S: ControlAffineSystem, T: TubeMap<P>> {
    model: S,
    path: T,
    tangential: TangentialLaw,
    transversal: TransversalGains,
    redundancy: Redundancy,
    saturate: bool,
    singularity: Option<SingularitySlowdown>,
    along_path: Option<AlongPath>,
    joint_tracker: Option<JointPathTracker>,
    /// The user's own factor on the speed reference ([`PathFollower::set_speed_scale`]).
    user_scale: f64,
    /// The last `free` components of ŷ are not held ([`TubeMap::free_components`]).
    free: usize,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
    dof: usize,
    // Workspace, allocated once.
    ws: S::Workspace,
    split: OutputSplit,
    decoupling: Decoupling<P>,
    /// The kinetic metric's terms and DŷJ (inertia metric only).
    kinetic: KineticTerms,
    jeta: DMatrix<f64>,
    x: Vec<f64>,
    xi: [f64; 2 * 8],
    v_xi: [f64; 8],
    /// ∫ξ1 per axis (for the optional transversal integral action).
    xi_integral: [f64; 8],
    previous_time: Option<f64>,
    // State the method has: Algorithm 1's memory and the PI integrator.
    warm: Option<WarmStart>,
    tangential_state: TangentialState,
    last: Option<StepReport<P>>,
    events: Events,
}

impl<const P: usize, S: ControlAffineSystem, T: TubeMap<P>> PathFollower<P, S, T> {
    /// Builds the controller; checks dimensions and that every loop is Hurwitz.
    ///
    /// `limits` are the model's joint and input limits: inputs are saturated to them and
    /// the bias (4.18) uses them (or the preferred ranges of the settings). `dof` is the
    /// number of configuration variables, the first `dof` entries of the state.
    pub fn new(
        model: S,
        path: T,
        settings: &ControllerSettings,
        limits: &Limits,
        dof: usize,
    ) -> Result<Self, ControlError> {
        if model.output_dim() != P {
            return Err(ControlError::DimensionMismatch {
                what: "model output (P)",
                expected: P,
                found: model.output_dim(),
            });
        }
        if P > 8 {
            return Err(ControlError::InvalidSetting {
                name: "P",
                reason: format!("at most 8 outputs are supported, got {P}"),
            });
        }
        let m = model.input_dim();
        if limits.u_min.len() != m {
            return Err(ControlError::DimensionMismatch {
                what: "input limits",
                expected: m,
                found: limits.u_min.len(),
            });
        }
        if m < P {
            return Err(ControlError::InvalidSetting {
                name: "inputs",
                reason: format!("{m} inputs cannot follow a path in R^{P}: need m ≥ P (Remark 4.2.6)"),
            });
        }
        settings.tangential.validate()?;
        // One transversal loop per held component (a free one has none).
        let free = path.free_components();
        if free > 0 && free + 1 >= P {
            return Err(ControlError::InvalidSetting {
                name: "free components",
                reason: format!("{free} of the path's {P} components free leaves no transversal one to hold"),
            });
        }
        let transversal = settings.transversal.build(P - 1 - free)?;
        // The system may describe its own bias coordinates (§5.2.4: arm joints and
        // steering angles); otherwise input i acts on joint i (Chapter 4).
        let mut redundancy = match model.bias_coordinates() {
            None => Redundancy::new(&settings.redundancy, dof, limits)?,
            Some(coordinates) => Redundancy::with_coordinates(&settings.redundancy, &coordinates, limits)?,
        };
        redundancy.prepare(P);
        redundancy.prepare_free(P, free)?;
        let ws = model.workspace();
        let split = model.new_split();
        let n = model.state_dim();
        if let Some(slow) = &settings.singularity {
            slow.validate()?;
            if !matches!(settings.tangential, TangentialLaw::SpeedPi { .. }) {
                return Err(ControlError::InvalidSetting {
                    name: "singularity",
                    reason: "the slow-down scales a speed reference: it needs the speed PI (3.17), not a timed position".into(),
                });
            }
        }
        if settings.along_path.is_some() {
            match settings.tangential {
                TangentialLaw::SpeedPi { reference, .. }
                    if reference.final_speed().is_finite() && reference.final_speed() > 0.0 => {}
                _ => {
                    return Err(ControlError::InvalidSetting {
                        name: "tangential.reference",
                        reason: "a speed profile along the path needs the speed PI (3.17) with a start \
                                 profile rising to a speed > 0 (it shapes the start)"
                            .into(),
                    });
                }
            }
        }
        if let Some(track) = &settings.joint_path {
            let reason = if !redundancy.uses_inertia() {
                Some(
                    "holding a joint path needs the kinetic metric (redundancy.metric = \"inertia\")"
                        .to_string(),
                )
            } else if track.reference.joints() != dof {
                Some(format!(
                    "the joint path has {} joints, the system {dof}",
                    track.reference.joints()
                ))
            } else if !(track.bandwidth.is_finite() && track.bandwidth > 0.0) {
                Some(format!(
                    "the tracking bandwidth must be finite and > 0, got {}",
                    track.bandwidth
                ))
            } else {
                None
            };
            if let Some(reason) = reason {
                return Err(ControlError::InvalidSetting {
                    name: "joint_path",
                    reason,
                });
            }
        }
        if redundancy.uses_inertia() || settings.singularity.is_some() {
            // The metric needs J, A and M q̇ of a mechanical system with one input per joint;
            // the slow-down needs J.
            let mut probe_ws = model.workspace();
            let mut probe_split = model.new_split();
            // At the middle of the joint ranges (0 where a joint has none), at rest.
            let mut x = vec![0.0; n];
            for (i, xi) in x.iter_mut().enumerate().take(dof.min(limits.q_min.len())) {
                let (lo, hi) = (limits.q_min[i], limits.q_max[i]);
                if lo.is_finite() && hi.is_finite() {
                    *xi = 0.5 * (lo + hi);
                }
            }
            let mut probe = KineticTerms::zeros(P, dof);
            model.output_split(&mut probe_ws, &x, &mut probe_split)?;
            if !model.kinetic_terms(&probe_ws, &x, &mut probe)? {
                return Err(ControlError::InvalidSetting {
                    name: if redundancy.uses_inertia() {
                        "redundancy.metric"
                    } else {
                        "singularity"
                    },
                    reason:
                        "the inertia metric and the singularity slow-down need a mechanical system with one \
                             input per joint and a diagonal A (its output Jacobian)"
                            .into(),
                });
            }
        }
        Ok(Self {
            tangential: settings.tangential,
            transversal,
            redundancy,
            saturate: settings.saturate,
            singularity: settings.singularity,
            along_path: settings.along_path.clone(),
            joint_tracker: settings.joint_path.clone().map(JointPathTracker::new),
            user_scale: 1.0,
            free,
            u_min: limits.u_min.clone(),
            u_max: limits.u_max.clone(),
            dof,
            ws,
            split,
            decoupling: Decoupling::zeros(m),
            kinetic: KineticTerms::zeros(P, dof),
            jeta: DMatrix::zeros(P, dof),
            x: vec![0.0; n],
            xi: [0.0; 16],
            v_xi: [0.0; 8],
            xi_integral: [0.0; 8],
            previous_time: None,
            warm: None,
            tangential_state: TangentialState::default(),
            last: None,
            events: Events::default(),
            model,
            path,
        })
    }

    /// The model the controller uses.
    pub fn model(&self) -> &S {
        &self.model
    }
    /// The number of configuration variables given at construction.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// The path.
    pub fn path(&self) -> &T {
        &self.path
    }
    /// The last step's report.
    pub fn last(&self) -> Option<&StepReport<P>> {
        self.last.as_ref()
    }
    /// Event counts so far.
    pub fn events(&self) -> &Events {
        &self.events
    }
    /// β of the last step (P × m).
    pub fn beta(&self) -> &DMatrix<f64> {
        &self.decoupling.beta
    }
    /// α of the last step.
    pub fn alpha(&self) -> &Vector<P> {
        &self.decoupling.alpha
    }

    /// Finds the first warm start by a global search (Assumption 4.2.1) at state `x0` and
    /// checks that the output is inside the tube there.
    pub fn initialize(&mut self, x0: &[f64]) -> Result<Projection, ControlError> {
        let tube = self.start_on_path(x0)?;
        self.events = Events::default();
        Ok(tube.projection)
    }

    /// Follows `path` from now on, handing the old one back in its place (a swap: no
    /// allocation): the corner stops of [`crate::path::stops`], where the tool rests at
    /// the end of one leg and turns onto the next. The warm start is found anew at `x`;
    /// the next step's time starts a new integration; the events go on counting.
    ///
    /// The integrals carry over. At rest they hold the steady disturbance the model
    /// misses (its gravity error) as an acceleration of ŷ: a = (k_i ∫(η2_ref − η2),
    /// −k_i^j ∫ξ1_j). The same acceleration of y, Dŷ_old⁻¹ a, is what the new path's
    /// integrals must hold, Dŷ_new Dŷ_old⁻¹ a (exact at rest, where ŷ̈ = Dŷ ÿ). Started
    /// from 0 instead, the Panda's tool sagged 0.35 mm after each turn while the
    /// integrals built up again.
    pub fn switch_path(&mut self, path: &mut T, x: &[f64]) -> Result<Projection, ControlError> {
        let held = self.held_acceleration();
        std::mem::swap(&mut self.path, path);
        let tube = self.start_on_path(x)?;
        if let Some(a) = held {
            self.hold_acceleration(&(tube.jacobian * a));
        }
        Ok(tube.projection)
    }

    /// The acceleration of y the integrals hold at the last step, Dŷ⁻¹ a (None before a
    /// step, or with a singular Dŷ).
    fn held_acceleration(&self) -> Option<Vector<P>> {
        let jacobian = self.last.as_ref()?.tube.jacobian;
        let mut a = Vector::<P>::zeros();
        if let Some(ki) = self.tangential.integral_gain() {
            a[0] = ki * self.tangential_state.integral;
        }
        for j in 0..P - 1 - self.free {
            a[j + 1] = -self.transversal.integral_gain(j) * self.xi_integral[j];
        }
        solve_small(jacobian, a)
    }

    /// Sets the integrals to hold the acceleration `a` of ŷ (where their gains are > 0).
    fn hold_acceleration(&mut self, a: &Vector<P>) {
        if let Some(ki) = self.tangential.integral_gain().filter(|k| *k > 0.0) {
            self.tangential_state.integral = a[0] / ki;
        }
        for j in 0..P - 1 - self.free {
            let ki = self.transversal.integral_gain(j);
            if ki > 0.0 {
                self.xi_integral[j] = -a[j + 1] / ki;
            }
        }
    }

    /// Algorithm 1's first warm start at `x0` (global search, Assumption 4.2.1), the
    /// integrators at 0; the tube coordinates there.
    fn start_on_path(&mut self, x0: &[f64]) -> Result<TubeCoordinates<P>, ControlError> {
        self.model.output_split(&mut self.ws, x0, &mut self.split)?;
        let y = Vector::<P>::from_fn(|i, _| self.split.y[i]);
        let mut warm = self.path.start(&y);
        let tube = self
            .path
            .evaluate(&mut warm, &y, &Vector::<P>::zeros())
            .map_err(|source| ControlError::OutsideTube {
                y: y.iter().copied().collect(),
                source,
            })?;
        self.warm = Some(warm);
        self.tangential_state = TangentialState::default();
        self.xi_integral = [0.0; 8];
        self.previous_time = None;
        Ok(tube)
    }

    /// One control step at time `t` and state estimate `x`: writes u and returns the
    /// report. The PI integral of (3.17) advances by the first-order rule. Allocates
    /// nothing once initialized (the first call initializes).
    pub fn compute(&mut self, t: f64, x: &[f64], u: &mut [f64]) -> Result<&StepReport<P>, ControlError> {
        self.feedback(t, x, None, u)
    }

    /// The static feedback u(t, x, ∫) with the PI integral given instead of advanced:
    /// for continuous-time closed loops, where the integral is an integrator state with
    /// derivative [`TangentialLaw::integrand`]. Allocates nothing once initialized.
    pub fn feedback_with_integral(
        &mut self,
        t: f64,
        x: &[f64],
        integral: f64,
        u: &mut [f64],
    ) -> Result<&StepReport<P>, ControlError> {
        self.feedback(t, x, Some(integral), u)
    }

    /// The tangential law.
    pub fn tangential(&self) -> &TangentialLaw {
        &self.tangential
    }

    /// The PI integrand η2_ref − η2 of a step's report (the continuous-time witness
    /// integrates it as a state), with this controller's speed profile along the path.
    pub fn tangential_integrand(&self, report: &StepReport<P>) -> f64 {
        self.tangential.integrand(
            report.t,
            report.tube.yhat[0],
            report.tube.yhat_dot[0],
            report.reference_scale,
            self.along_path.as_ref().map(|a| &*a.0),
        )
    }

    /// Multiplies the speed reference by `scale` from the next step on (on top of the
    /// singularity slow-down): the user's own speed override, e.g. to bring the tool to
    /// rest at the end of an open path. A negative factor (down to −1) runs the reference
    /// backwards along the path, as the stop at an open end does to come back after
    /// passing it; non-finite values are taken as 0.
    pub fn set_speed_scale(&mut self, scale: f64) {
        self.user_scale = if scale.is_finite() { scale.max(-1.0) } else { 0.0 };
    }

    /// The user's speed factor ([`PathFollower::set_speed_scale`]).
    pub fn speed_scale(&self) -> f64 {
        self.user_scale
    }

    fn feedback(
        &mut self,
        t: f64,
        x: &[f64],
        integral: Option<f64>,
        u: &mut [f64],
    ) -> Result<&StepReport<P>, ControlError> {
        if self.warm.is_none() {
            self.initialize(x)?;
        }
        // System: y, ẏ, a, b.
        self.model.output_split(&mut self.ws, x, &mut self.split)?;
        let y = Vector::<P>::from_fn(|i, _| self.split.y[i]);
        let ydot = Vector::<P>::from_fn(|i, _| self.split.ydot[i]);
        // Path: Algorithm 1 and the tube coordinates.
        let warm = self.warm.as_mut().ok_or(ControlError::InvalidSetting {
            name: "state",
            reason: String::new(),
        })?;
        let tube = self.path.evaluate(warm, &y, &ydot)?;
        // Decoupling: α, β.
        self.decoupling.compute(&tube, &self.split);
        // The kinetic terms (J, A, Mq̇) where the metric or the slow-down reads them.
        let with_kinetic = (self.redundancy.uses_inertia() || self.singularity.is_some())
            && self.model.kinetic_terms(&self.ws, x, &mut self.kinetic)?;
        // Speed scale near a singular configuration (see `slowdown`).
        let (speed_scale, jacobian_sigma_min) = match &self.singularity {
            Some(slow) if with_kinetic => {
                let sigma = sigma_min::<P>(&self.kinetic.jacobian);
                (slow.scale(sigma), Some(sigma))
            }
            _ => (1.0, None),
        };
        let reference_scale = speed_scale * self.user_scale;
        // Outer loops: v = (v_η, v_ξ).
        let length = self.path.is_closed().then(|| self.path.length());
        let mut v = Vector::<P>::zeros();
        v[0] = match integral {
            None => self.tangential.control(
                &mut self.tangential_state,
                t,
                tube.yhat[0],
                tube.yhat_dot[0],
                length,
                reference_scale,
                self.along_path.as_ref().map(|a| &*a.0),
            ),
            Some(i) => self.tangential.control_with(
                t,
                tube.yhat[0],
                tube.yhat_dot[0],
                i,
                length,
                reference_scale,
                self.along_path.as_ref().map(|a| &*a.0),
            ),
        };
        // The transversal loops act on the held components only; a free one keeps v = 0
        // (and its row leaves the resolution).
        let axes = P - 1 - self.free;
        for j in 0..axes {
            self.xi[j] = tube.yhat[j + 1];
            self.xi[axes + j] = tube.yhat_dot[j + 1];
        }
        // The transversal integral advances only in sampled steps (first-order rule, as
        // the PI); the continuous witness runs without integral action.
        if integral.is_none() {
            if let Some(t0) = self.previous_time {
                for j in 0..axes {
                    if self.transversal.integrates(self.xi[j]) {
                        self.xi_integral[j] += self.xi[j] * (t - t0);
                    }
                }
            }
            self.previous_time = Some(t);
        }
        let (xi1, xi2) = self.xi[..2 * axes].split_at(axes);
        self.transversal
            .control(xi1, xi2, &self.xi_integral[..axes], &mut self.v_xi[..axes]);
        for j in 0..axes {
            v[j + 1] = self.v_xi[j];
        }
        // Redundancy resolution (4.19), with the kinetic metric's DŷJ where it is used.
        let with_kinetic = with_kinetic && self.redundancy.uses_inertia();
        let kinetic = if with_kinetic {
            let (d, j) = (&tube.jacobian, &self.kinetic.jacobian);
            for r in 0..P {
                for c in 0..j.ncols() {
                    let mut s = 0.0;
                    for k in 0..P {
                        s += d[(r, k)] * j[(k, c)];
                    }
                    self.jeta[(r, c)] = s;
                }
            }
            Some((&self.jeta, &self.kinetic))
        } else {
            None
        };
        // The planned joint path's bias, in place of the joint-limit bias.
        let held = match (&mut self.joint_tracker, kinetic) {
            (Some(tracker), Some((_, k))) => {
                tracker.update(tube.yhat[0], tube.yhat_dot[0], v[0], x, k);
                Some(&tracker.bias[..])
            }
            _ => None,
        };
        self.redundancy.hold_bias(held);
        let mut resolution =
            self.redundancy
                .resolve(&self.decoupling.beta, &self.decoupling.alpha, &v, x, kinetic, u);
        // Inputs against a stop (ControlAffineSystem::input_stop) are held at zero and the
        // others resolve v again (§5.2.4: steering at its limits).
        let mut frozen = false;
        for (i, ui) in u.iter().enumerate() {
            let stop = self.model.input_stop(x, i);
            if stop != 0 && *ui * f64::from(stop) > 0.0 {
                self.redundancy.set_frozen(i, true);
                frozen = true;
            }
        }
        if frozen {
            let kinetic = with_kinetic.then_some((&self.jeta, &self.kinetic));
            resolution =
                self.redundancy
                    .resolve(&self.decoupling.beta, &self.decoupling.alpha, &v, x, kinetic, u);
            self.redundancy.clear_frozen();
        }
        self.redundancy.hold_bias(None);
        // Saturation.
        let mut saturated = 0;
        if self.saturate {
            for ((ui, lo), hi) in u.iter_mut().zip(&self.u_min).zip(&self.u_max) {
                let c = ui.clamp(*lo, *hi);
                if c != *ui {
                    saturated += 1;
                    *ui = c;
                }
            }
        }
        let e = &mut self.events;
        e.steps += 1;
        e.saturated_inputs += saturated;
        e.saturated_steps += usize::from(saturated > 0);
        if let Some(c) = resolution.constrained {
            e.path_relaxed_steps += usize::from(c.path_relaxed || c.failed);
            e.tangential_relaxed_steps += usize::from(c.tangential_relaxed);
        }
        if e.steps == 1 || speed_scale < e.lowest_speed_scale {
            e.lowest_speed_scale = speed_scale;
        }
        e.slowed_steps += usize::from(speed_scale < 1.0);
        if resolution.damped {
            e.damped_steps += 1;
            e.first_damped_at.get_or_insert(t);
            e.first_damped_on_path
                .get_or_insert((tube.projection.segment, tube.projection.lambda));
        }
        self.last = Some(StepReport {
            t,
            tube,
            v,
            resolution,
            saturated,
            speed_scale,
            jacobian_sigma_min,
            reference_scale,
        });
        Ok(self.last.as_ref().expect("just set"))
    }

    /// The names of the logged channels (see [`Controller::channels`]).
    pub fn channel_names() -> Vec<String> {
        let mut c = step_channel_names::<P>();
        c.push("speed_scale".to_string());
        c.extend((0..P).map(|i| format!("v{i}")));
        c
    }
}

/// The channels every path follower logs first, in this order: η1, η2, ξ1_j, ξ2_j, the
/// projection (k*, λ*, iterations, Newton steps, switches, distance), the tube's margin,
/// the resolution's σ_min and damping, and the saturated input count
/// ([`write_step_channels`] writes their values). Shared by [`PathFollower`] and the
/// velocity-level follower, so the two logs mean the same by the same name.
pub(crate) fn step_channel_names<const P: usize>() -> Vec<String> {
    let mut c = vec!["eta1".to_string(), "eta2".to_string()];
    c.extend((1..P).map(|j| format!("xi1_{j}")));
    c.extend((1..P).map(|j| format!("xi2_{j}")));
    c.extend(
        [
            "segment",
            "lambda",
            "iterations",
            "newton_iterations",
            "segment_switches",
            "distance",
            "margin",
            "sigma_min",
            "damped",
            "saturated",
        ]
        .map(String::from),
    );
    c
}

/// Writes the values of [`step_channel_names`] at the start of `out`; returns how many.
pub(crate) fn write_step_channels<const P: usize>(
    tube: &TubeCoordinates<P>,
    sigma_min: f64,
    damped: bool,
    saturated: usize,
    out: &mut [f64],
) -> usize {
    let p = &tube.projection;
    let head = [tube.yhat[0], tube.yhat_dot[0]];
    let tail = [
        p.segment as f64,
        p.lambda,
        p.iterations as f64,
        p.newton_iterations as f64,
        p.segment_switches as f64,
        p.distance,
        tube.margin,
        sigma_min,
        f64::from(u8::from(damped)),
        saturated as f64,
    ];
    let values = head
        .into_iter()
        .chain((1..P).map(|j| tube.yhat[j]))
        .chain((1..P).map(|j| tube.yhat_dot[j]))
        .chain(tail);
    let mut n = 0;
    for (slot, x) in out.iter_mut().zip(values) {
        *slot = x;
        n += 1;
    }
    n
}

impl<const P: usize, S: ControlAffineSystem, T: TubeMap<P>> Controller for PathFollower<P, S, T> {
    fn channels(&self) -> Vec<String> {
        Self::channel_names()
    }

    fn step(&mut self, t: f64, meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        let n = meas.q.len();
        if self.x.len() < 2 * n {
            return Err(format!(
                "measurement has {n} joints but the model state has {}",
                self.x.len()
            )
            .into());
        }
        let mut x = std::mem::take(&mut self.x);
        meas.write_state(&mut x);
        let result = self.compute(t, &x, u).map(|_| ());
        self.x = x;
        result.map_err(|e| format!("t = {t:.3} s, q = {:?}: {e}", meas.q.as_slice()).into())
    }

    fn report(&self, out: &mut [f64]) {
        let Some(r) = &self.last else { return };
        let mut i = write_step_channels(
            &r.tube,
            r.resolution.sigma_min,
            r.resolution.damped,
            r.saturated,
            out,
        );
        out[i] = r.speed_scale;
        i += 1;
        out[i..i + P].copy_from_slice(r.v.as_slice());
    }
}

/// x with m x = b by Gaussian elimination with partial pivoting, on the stack (None when
/// m is singular). nalgebra's LU of a const-generic `SMatrix<P, P>` would put typenum
/// bounds on every generic caller of the controller.
fn solve_small<const P: usize>(mut m: SMatrix<f64, P, P>, mut b: Vector<P>) -> Option<Vector<P>> {
    let scale = m.amax();
    for c in 0..P {
        let pivot = (c..P).max_by(|&i, &j| m[(i, c)].abs().total_cmp(&m[(j, c)].abs()))?;
        // A NaN pivot fails the test too.
        if m[(pivot, c)].abs().is_nan() || m[(pivot, c)].abs() <= 1e-12 * scale {
            return None;
        }
        m.swap_rows(c, pivot);
        b.swap_rows(c, pivot);
        for r in c + 1..P {
            let f = m[(r, c)] / m[(c, c)];
            for k in c..P {
                m[(r, k)] -= f * m[(c, k)];
            }
            b[r] -= f * b[c];
        }
    }
    for c in (0..P).rev() {
        let mut v = b[c];
        for k in c + 1..P {
            v -= m[(c, k)] * b[k];
        }
        b[c] = v / m[(c, c)];
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_small_solve_agrees_with_nalgebra_and_refuses_a_singular_matrix() {
        // A matrix whose first column has its largest entry last (pivoting needed).
        let m = SMatrix::<f64, 4, 4>::from_fn(|r, c| {
            ((r * 7 + c * 3) % 5) as f64 - 1.5 + if r == c { 0.1 } else { 0.0 }
        });
        let b = Vector::<4>::new(1.0, -2.0, 0.5, 3.0);
        let x = solve_small(m, b).expect("regular");
        let reference = DMatrix::from_column_slice(4, 4, m.as_slice())
            .lu()
            .solve(&nalgebra::DVector::from_column_slice(b.as_slice()))
            .expect("regular");
        for i in 0..4 {
            assert!(
                (x[i] - reference[i]).abs() < 1e-12 * (1.0 + reference[i].abs()),
                "{x} vs {reference}"
            );
        }
        assert!((m * x - b).norm() < 1e-12);
        let mut singular = m;
        singular.set_row(3, &(m.row(0) + m.row(1)));
        assert!(solve_small(singular, b).is_none());
        assert!(solve_small(SMatrix::<f64, 3, 3>::zeros(), Vector::<3>::zeros()).is_none());
    }
}
