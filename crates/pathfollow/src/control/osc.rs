//! The peer the path follower replaces: an operational-space trajectory tracker, the
//! usual Cartesian controller of torque-driven arms (computed torque with a Cartesian PD
//! on a *timed* reference, Khatib's resolved-acceleration form).
//!
//! The reference runs along the same path at the same nominal speed as the path
//! follower's tangential reference: the arclength s(t) = s0 + ∫₀ᵗ η2_ref, with η2_ref the
//! [`SpeedProfile::SmoothStart`] of [`super::outer`], and
//!
//! y_ref = σ(s(t)),   ẏ_ref = T ṡ,   ÿ_ref = T s̈ + (dT/ds) ṡ²,
//!
//! with T = σ'/‖σ'‖ the unit tangent and dT/ds = (σ'' − T⟨T, σ''⟩)/‖σ'‖² its arclength
//! derivative (the curvature vector), σ evaluated at (k, λ) = s⁻¹(s(t)) of the path's
//! arclength tables ([`crate::path::arclength::ArcLength::locate`]). The control law is
//!
//! ÿ* = ÿ_ref + K_d (ẏ_ref − ẏ) + K_p (y_ref − y),
//! q̈* = J⁺(ÿ* − J̇q̇) + (I − J⁺J) q̈₀,   q̈₀ = −K_null q̇ + K_c (q_mid − q),
//! τ = M(q) q̈* + bias(q, q̇),   u = A(q)⁻¹ τ,
//!
//! with J⁺ = Jᵀ(JJᵀ)⁻¹ and q_mid the middle of each joint's range (K_c acts only on joints
//! with finite limits). The null-space term is projected as an *acceleration*, inside
//! M(q): with J(I − J⁺J) = 0 the task acceleration J q̈* + J̇q̇ is exactly ÿ* whatever
//! q̈₀ is, so on a perfect model the Cartesian error obeys ë + K_d ė + K_p e = 0 per axis
//! (a torque projected by I − J⁺J would leak into the task through M⁻¹). The
//! redundant joints then move as a damped spring toward mid-range inside the null space,
//! which keeps them bounded.
//!
//! It tracks a point that moves on a clock: a disturbance that sets it behind or ahead
//! makes it chase that point along the chord, off the path (what S2 shows for the joint
//! PID baseline, and `tests/osc_push.rs` measures for this one after a push).
//!
//! Every buffer is allocated at construction; a step allocates nothing.

// Index loops over several parallel buffers read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, SMatrix};
use serde::{Deserialize, Serialize};

use super::error::ControlError;
use super::outer::SpeedProfile;
use crate::path::{Curve, FramedPath, Vector};
use crate::sim::{Controller, ControllerError, Measurement};
use crate::system::{DynamicsTerms, KinematicsTerms, MechanicalModel};

/// A gain per Cartesian axis, or one for all axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum AxisGains {
    /// The same gain on every axis.
    Uniform(f64),
    /// One gain per output axis (length P).
    PerAxis(Vec<f64>),
}

impl AxisGains {
    /// The gains of the P axes; `name` names the setting in the error.
    fn resolve<const P: usize>(&self, name: &'static str) -> Result<[f64; P], ControlError> {
        let mut out = [0.0; P];
        match self {
            AxisGains::Uniform(g) => out.fill(*g),
            AxisGains::PerAxis(v) => {
                if v.len() != P {
                    return Err(ControlError::DimensionMismatch {
                        what: name,
                        expected: P,
                        found: v.len(),
                    });
                }
                out.copy_from_slice(v);
            }
        }
        if let Some((j, g)) = out
            .iter()
            .enumerate()
            .find(|(_, g)| !(g.is_finite() && **g > 0.0))
        {
            return Err(ControlError::InvalidSetting {
                name,
                reason: format!(
                    "axis {j}: {g}; the error loop s² + k_d s + k_p is Hurwitz only for finite k_p, k_d > 0"
                ),
            });
        }
        Ok(out)
    }
}

/// Gains and reference of the [`OperationalSpaceTracker`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OscSettings {
    /// K_p (1/s²): Cartesian stiffness per unit mass, per axis or one for all.
    pub kp: AxisGains,
    /// K_d (1/s): Cartesian damping per unit mass, per axis or one for all.
    pub kd: AxisGains,
    /// K_null (1/s): joint-velocity damping in the null space of J.
    pub null_damping: f64,
    /// K_c (1/s²): pull of each joint toward the middle of its range, in the null space
    /// of J (joints without finite limits are not pulled).
    #[serde(default)]
    pub null_centring: f64,
    /// Nominal speed along the path (m/s), reached by the smooth start.
    pub speed: f64,
    /// Rise time of the smooth start (s), as [`SpeedProfile::SmoothStart`].
    pub rise_time: f64,
    /// Arclength of the reference at t = 0 (m).
    #[serde(default)]
    pub start: f64,
}

impl OscSettings {
    /// Critically damped Cartesian loops of bandwidth ω on every axis
    /// (K_p = ω², K_d = 2ω, the error (s + ω)²) and a null space critically damped at
    /// ω_null toward mid-range (K_c = ω_null², K_null = 2ω_null), on a reference at
    /// `speed` with rise time `rise_time` from arclength 0.
    pub fn critically_damped(bandwidth: f64, null_bandwidth: f64, speed: f64, rise_time: f64) -> Self {
        OscSettings {
            kp: AxisGains::Uniform(bandwidth * bandwidth),
            kd: AxisGains::Uniform(2.0 * bandwidth),
            null_damping: 2.0 * null_bandwidth,
            null_centring: null_bandwidth * null_bandwidth,
            speed,
            rise_time,
            start: 0.0,
        }
    }

    /// The speed profile of the reference.
    pub fn profile(&self) -> SpeedProfile {
        SpeedProfile::SmoothStart {
            speed: self.speed,
            rise_time: self.rise_time,
        }
    }

    /// Checks every setting for an output of dimension `P`; the error names the setting
    /// (`osc.kp`, `osc.kd`, `osc.null_damping`, `osc.null_centring`, `osc.speed`,
    /// `osc.rise_time`, `osc.start`).
    pub fn validate<const P: usize>(&self) -> Result<(), ControlError> {
        self.kp.resolve::<P>("osc.kp")?;
        self.kd.resolve::<P>("osc.kd")?;
        for (name, v) in [
            ("osc.null_damping", self.null_damping),
            ("osc.null_centring", self.null_centring),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ControlError::InvalidSetting {
                    name,
                    reason: format!("must be finite and ≥ 0, got {v}"),
                });
            }
        }
        if !self.speed.is_finite() {
            return Err(ControlError::InvalidSetting {
                name: "osc.speed",
                reason: format!("must be finite, got {}", self.speed),
            });
        }
        if !(self.rise_time.is_finite() && self.rise_time > 0.0) {
            return Err(ControlError::InvalidSetting {
                name: "osc.rise_time",
                reason: format!("must be finite and > 0, got {}", self.rise_time),
            });
        }
        if !self.start.is_finite() {
            return Err(ControlError::InvalidSetting {
                name: "osc.start",
                reason: format!("must be finite, got {}", self.start),
            });
        }
        Ok(())
    }
}

/// The arclength travelled by time t under `profile` from rest at t = 0:
/// ∫₀ᵗ η2_ref(τ) dτ, in closed form (0 for t ≤ 0).
///
/// For the smooth start η2_ref = v(1 − cos ωt)/2, ω = π/T_r, this is v(t − sin(ωt)/ω)/2
/// up to the rise time T_r and vT_r/2 + v(t − T_r) after it.
pub fn travelled(profile: &SpeedProfile, t: f64) -> f64 {
    if t <= 0.0 {
        return 0.0;
    }
    match *profile {
        SpeedProfile::Constant { speed } => speed * t,
        SpeedProfile::SmoothStart { speed, rise_time } => {
            if t >= rise_time {
                0.5 * speed * rise_time + speed * (t - rise_time)
            } else {
                let w = std::f64::consts::PI / rise_time;
                0.5 * speed * (t - (w * t).sin() / w)
            }
        }
    }
}

/// One point of the timed reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePoint<const P: usize> {
    /// Arclength s(t) along the path (not wrapped: it counts laps on a closed path).
    pub s: f64,
    /// ṡ(t) (m/s).
    pub sdot: f64,
    /// s̈(t) (m/s²).
    pub sddot: f64,
    /// The segment k of σ the point lies on.
    pub segment: usize,
    /// Its parameter λ on that segment.
    pub lambda: f64,
    /// y_ref = σ(s).
    pub y: Vector<P>,
    /// ẏ_ref = T ṡ.
    pub ydot: Vector<P>,
    /// ÿ_ref = T s̈ + (dT/ds) ṡ².
    pub yddot: Vector<P>,
}

/// A timed reference along a framed path: s(t) = s0 + [`travelled`], y_ref = σ(s(t)).
///
/// On a closed path the arclength wraps; on an open one the reference stops at the ends
/// (y_ref held there, ẏ_ref = ÿ_ref = 0: a step in the reference speed, which a tracker
/// meets with a transient).
#[derive(Debug, Clone)]
pub struct TimedReference<const P: usize, C: Curve<P>> {
    path: FramedPath<P, C>,
    profile: SpeedProfile,
    start: f64,
}

impl<const P: usize, C: Curve<P>> TimedReference<P, C> {
    /// The reference on `path` under `profile`, at arclength `start` at t = 0.
    pub fn new(path: FramedPath<P, C>, profile: SpeedProfile, start: f64) -> Self {
        TimedReference { path, profile, start }
    }

    /// The path.
    pub fn path(&self) -> &FramedPath<P, C> {
        &self.path
    }

    /// The speed profile.
    pub fn profile(&self) -> &SpeedProfile {
        &self.profile
    }

    /// (s, ṡ, s̈) at time t.
    pub fn arclength_at(&self, t: f64) -> (f64, f64, f64) {
        let (sdot, sddot) = self.profile.at(t);
        // `SpeedProfile::at` reads t < 0 as t = 0 (rest), as `travelled` does.
        let (sdot, sddot) = if t < 0.0 { (0.0, 0.0) } else { (sdot, sddot) };
        (self.start + travelled(&self.profile, t), sdot, sddot)
    }

    /// The reference at time t. Allocation-free. `None` where the curve is not regular
    /// (σ' = 0: no tangent), which no path of this crate has on its segments.
    pub fn at(&self, t: f64) -> Option<ReferencePoint<P>> {
        let (s, sdot, sddot) = self.arclength_at(t);
        let curve = self.path.curve();
        let arc = self.path.arclength();
        let (segment, lambda) = arc.locate(curve, s);
        let mut sigma = [Vector::<P>::zeros(); 3];
        curve.eval(segment, lambda, &mut sigma);
        let speed = sigma[1].norm();
        if !(speed > 0.0 && speed.is_finite()) {
            return None;
        }
        let tangent = sigma[1] / speed;
        let curvature = (sigma[2] - tangent * tangent.dot(&sigma[2])) / (speed * speed);
        // An open path's reference stops at its ends.
        let moving = curve.is_closed() || (0.0..=arc.total()).contains(&s);
        let (sdot, sddot) = if moving { (sdot, sddot) } else { (0.0, 0.0) };
        Some(ReferencePoint {
            s,
            sdot,
            sddot,
            segment,
            lambda,
            y: sigma[0],
            ydot: tangent * sdot,
            yddot: tangent * sddot + curvature * (sdot * sdot),
        })
    }
}

/// The operational-space trajectory tracker: computed torque with a Cartesian PD on a
/// [`TimedReference`], null-space damping and joint centring (see the module docs).
///
/// For a model with one input per joint (A(q) square and invertible): an ideal torque
/// arm (A = I, u = τ) or geared motors (u = A⁻¹τ). Channels: `e{j}` (y_ref − y),
/// `ed{j}` (ẏ_ref − ẏ), `yref{j}`, `s_ref` and `sdot_ref`.
pub struct OperationalSpaceTracker<const P: usize, M: MechanicalModel, C: Curve<P>> {
    model: M,
    ws: M::Workspace,
    reference: TimedReference<P, C>,
    kp: [f64; P],
    kd: [f64; P],
    null_damping: f64,
    null_centring: f64,
    /// Middle of each joint's range, and 1 where the range is finite (0: not pulled).
    q_mid: Vec<f64>,
    centred: Vec<f64>,
    dyn_terms: DynamicsTerms,
    kin: KinematicsTerms,
    qdd: Vec<f64>,
    q0dd: Vec<f64>,
    tau: Vec<f64>,
    /// A(q) copied for the in-place elimination.
    input: DMatrix<f64>,
    last: Option<ReferencePoint<P>>,
    e: Vector<P>,
    ed: Vector<P>,
}

impl<const P: usize, M: MechanicalModel, C: Curve<P>> OperationalSpaceTracker<P, M, C> {
    /// The tracker of `model` along `path` with `settings`: the reference starts at
    /// arclength `settings.start` at t = 0 with the smooth start of `settings`.
    pub fn new(model: M, path: FramedPath<P, C>, settings: &OscSettings) -> Result<Self, ControlError> {
        settings.validate::<P>()?;
        if model.output_dim() != P {
            return Err(ControlError::DimensionMismatch {
                what: "model output (P)",
                expected: P,
                found: model.output_dim(),
            });
        }
        let n = model.dof();
        if model.input_dim() != n {
            return Err(ControlError::DimensionMismatch {
                what: "model inputs (computed torque needs one per joint)",
                expected: n,
                found: model.input_dim(),
            });
        }
        if n < P {
            return Err(ControlError::DimensionMismatch {
                what: "joints (J Jᵀ must be invertible: N ≥ P)",
                expected: P,
                found: n,
            });
        }
        let limits = model.limits();
        let (mut q_mid, mut centred) = (vec![0.0; n], vec![0.0; n]);
        for i in 0..n {
            let (lo, hi) = (limits.q_min[i], limits.q_max[i]);
            if lo.is_finite() && hi.is_finite() {
                q_mid[i] = 0.5 * (lo + hi);
                centred[i] = 1.0;
            }
        }
        Ok(OperationalSpaceTracker {
            kp: settings.kp.resolve::<P>("osc.kp")?,
            kd: settings.kd.resolve::<P>("osc.kd")?,
            null_damping: settings.null_damping,
            null_centring: settings.null_centring,
            reference: TimedReference::new(path, settings.profile(), settings.start),
            ws: model.workspace(),
            dyn_terms: DynamicsTerms::zeros(n, n),
            kin: KinematicsTerms::zeros(P, n),
            qdd: vec![0.0; n],
            q0dd: vec![0.0; n],
            tau: vec![0.0; n],
            input: DMatrix::zeros(n, n),
            q_mid,
            centred,
            last: None,
            e: Vector::<P>::zeros(),
            ed: Vector::<P>::zeros(),
            model,
        })
    }

    /// The timed reference.
    pub fn reference(&self) -> &TimedReference<P, C> {
        &self.reference
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The reference of the last step, if any.
    pub fn last_reference(&self) -> Option<&ReferencePoint<P>> {
        self.last.as_ref()
    }

    /// The last Cartesian errors (y_ref − y, ẏ_ref − ẏ).
    pub fn errors(&self) -> (&Vector<P>, &Vector<P>) {
        (&self.e, &self.ed)
    }

    /// The input u at time t and state (q, q̇). Allocation-free.
    pub fn compute(&mut self, t: f64, q: &[f64], qd: &[f64], u: &mut [f64]) -> Result<(), ControllerError> {
        let n = self.qdd.len();
        if q.len() != n || qd.len() != n || u.len() != n {
            return Err(format!(
                "the tracker has {n} joints, got q of {}, q̇ of {} and u of {}",
                q.len(),
                qd.len(),
                u.len()
            )
            .into());
        }
        let r = self
            .reference
            .at(t)
            .ok_or_else(|| format!("t = {t:.3} s: the path has no tangent at the reference"))?;
        self.model
            .dynamics_terms(&mut self.ws, q, qd, &mut self.dyn_terms)?;
        self.model.kinematics_terms(&mut self.ws, q, qd, &mut self.kin)?;
        let j = &self.kin.jacobian;
        // ẏ = J q̇ and the commanded task acceleration less the drift, ÿ* − J̇q̇.
        let mut a = Vector::<P>::zeros();
        for row in 0..P {
            let mut yd = 0.0;
            for c in 0..n {
                yd += j[(row, c)] * qd[c];
            }
            self.e[row] = r.y[row] - self.kin.y[row];
            self.ed[row] = r.ydot[row] - yd;
            a[row] = r.yddot[row] + self.kd[row] * self.ed[row] + self.kp[row] * self.e[row]
                - self.kin.jdot_qdot[row];
        }
        self.last = Some(r);
        let mut jjt = SMatrix::<f64, P, P>::zeros();
        for r1 in 0..P {
            for r2 in 0..=r1 {
                let mut s = 0.0;
                for c in 0..n {
                    s += j[(r1, c)] * j[(r2, c)];
                }
                jjt[(r1, r2)] = s;
                jjt[(r2, r1)] = s;
            }
        }
        // A static-size Cholesky lives on the stack; it fails only where J loses rank.
        let chol = jjt
            .cholesky()
            .ok_or_else(|| format!("t = {t:.3} s: J(q) lost rank at q = {q:?}"))?;
        // Null-space acceleration q̈₀, then q̈* = J⁺a + q̈₀ − J⁺(J q̈₀) = q̈₀ + J⁺(a − J q̈₀).
        for i in 0..n {
            self.q0dd[i] =
                -self.null_damping * qd[i] + self.null_centring * self.centred[i] * (self.q_mid[i] - q[i]);
        }
        for row in 0..P {
            let mut s = 0.0;
            for c in 0..n {
                s += j[(row, c)] * self.q0dd[c];
            }
            a[row] -= s;
        }
        let w = chol.solve(&a);
        for c in 0..n {
            let mut s = self.q0dd[c];
            for row in 0..P {
                s += j[(row, c)] * w[row];
            }
            self.qdd[c] = s;
        }
        let m = &self.dyn_terms.mass;
        for i in 0..n {
            let mut s = self.dyn_terms.bias[i];
            for k in 0..n {
                s += m[(i, k)] * self.qdd[k];
            }
            self.tau[i] = s;
        }
        self.input.copy_from(&self.dyn_terms.input);
        u.copy_from_slice(&self.tau);
        solve_in_place(&mut self.input, u)
            .map_err(|col| format!("t = {t:.3} s: A(q) is singular (column {col}) at q = {q:?}"))?;
        Ok(())
    }
}

/// Solves A x = b in place by Gaussian elimination with partial pivoting (`a` is
/// destroyed, `b` becomes x); the error is the column without a usable pivot. A(q) is
/// diagonal for the arms of this crate, where this is n divisions after a scan; the
/// general elimination keeps coupled drives correct.
fn solve_in_place(a: &mut DMatrix<f64>, b: &mut [f64]) -> Result<(), usize> {
    let n = b.len();
    for col in 0..n {
        let mut pivot = col;
        for r in col + 1..n {
            if a[(r, col)].abs() > a[(pivot, col)].abs() {
                pivot = r;
            }
        }
        let p = a[(pivot, col)];
        if !(p.is_finite() && p != 0.0) {
            return Err(col);
        }
        if pivot != col {
            a.swap_rows(pivot, col);
            b.swap(pivot, col);
        }
        for r in col + 1..n {
            let f = a[(r, col)] / p;
            if f != 0.0 {
                for c in col..n {
                    a[(r, c)] -= f * a[(col, c)];
                }
                b[r] -= f * b[col];
            }
        }
    }
    for r in (0..n).rev() {
        let mut s = b[r];
        for c in r + 1..n {
            s -= a[(r, c)] * b[c];
        }
        b[r] = s / a[(r, r)];
    }
    Ok(())
}

impl<const P: usize, M: MechanicalModel, C: Curve<P>> Controller for OperationalSpaceTracker<P, M, C> {
    fn channels(&self) -> Vec<String> {
        let mut c: Vec<String> = (0..P).map(|j| format!("e{j}")).collect();
        c.extend((0..P).map(|j| format!("ed{j}")));
        c.extend((0..P).map(|j| format!("yref{j}")));
        c.push("s_ref".into());
        c.push("sdot_ref".into());
        c
    }

    fn step(&mut self, t: f64, meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        self.compute(t, meas.q.as_slice(), meas.qdot.as_slice(), u)
    }

    fn report(&self, out: &mut [f64]) {
        let Some(r) = &self.last else { return };
        out[..P].copy_from_slice(self.e.as_slice());
        out[P..2 * P].copy_from_slice(self.ed.as_slice());
        out[2 * P..3 * P].copy_from_slice(r.y.as_slice());
        out[3 * P] = r.s;
        out[3 * P + 1] = r.sdot;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_elimination_solves_a_coupled_system() {
        let a0 = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0]);
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3).map(|r| (0..3).map(|c| a0[(r, c)] * x[c]).sum()).collect();
        let mut a = a0.clone();
        solve_in_place(&mut a, &mut b).expect("regular");
        for (bi, xi) in b.iter().zip(x) {
            assert!((bi - xi).abs() < 1e-14, "{b:?}");
        }
        let mut singular = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert_eq!(solve_in_place(&mut singular, &mut [1.0, 1.0]), Err(1));
    }

    #[test]
    fn bad_settings_name_the_setting() {
        let good = OscSettings::critically_damped(20.0, 5.0, 0.1, 1.0);
        assert!(good.validate::<3>().is_ok());
        let cases: [(&str, OscSettings); 6] = [
            (
                "osc.kp",
                OscSettings {
                    kp: AxisGains::PerAxis(vec![1.0, 0.0, 1.0]),
                    ..good.clone()
                },
            ),
            (
                "osc.kd",
                OscSettings {
                    kd: AxisGains::Uniform(f64::NAN),
                    ..good.clone()
                },
            ),
            (
                "osc.null_damping",
                OscSettings {
                    null_damping: -1.0,
                    ..good.clone()
                },
            ),
            (
                "osc.null_centring",
                OscSettings {
                    null_centring: f64::INFINITY,
                    ..good.clone()
                },
            ),
            (
                "osc.speed",
                OscSettings {
                    speed: f64::NAN,
                    ..good.clone()
                },
            ),
            (
                "osc.rise_time",
                OscSettings {
                    rise_time: 0.0,
                    ..good.clone()
                },
            ),
        ];
        for (name, s) in cases {
            match s.validate::<3>() {
                Err(ControlError::InvalidSetting { name: n, .. }) => assert_eq!(n, name),
                other => panic!("{name}: {other:?}"),
            }
        }
        let short = OscSettings {
            kp: AxisGains::PerAxis(vec![1.0, 1.0]),
            ..good
        };
        assert!(matches!(
            short.validate::<3>(),
            Err(ControlError::DimensionMismatch {
                what: "osc.kp",
                expected: 3,
                found: 2
            })
        ));
    }

    #[test]
    fn the_settings_read_scalar_or_per_axis_gains() {
        let s: OscSettings = toml::from_str(
            "kp = 400.0\nkd = [40.0, 40.0, 30.0]\nnull_damping = 10.0\nspeed = 0.1\nrise_time = 1.0",
        )
        .expect("settings");
        assert_eq!(s.kp, AxisGains::Uniform(400.0));
        assert_eq!(s.kd, AxisGains::PerAxis(vec![40.0, 40.0, 30.0]));
        assert_eq!((s.null_centring, s.start), (0.0, 0.0));
        assert!(
            toml::from_str::<OscSettings>(
                "kp = 1.0\nkd = 1.0\nnull_damping = 0.0\nspeed = 0.1\nrise_time = 1.0\nki = 3.0"
            )
            .is_err()
        );
    }

    #[test]
    fn the_travelled_arclength_integrates_the_speed_profile() {
        let profiles = [
            SpeedProfile::SmoothStart {
                speed: 0.1,
                rise_time: 1.0,
            },
            SpeedProfile::Constant { speed: -0.3 },
        ];
        let h = 1e-5;
        for p in profiles {
            let mut worst: f64 = 0.0;
            for k in 0..300 {
                let t = 0.013 + 0.01 * k as f64;
                let fd = (travelled(&p, t + h) - travelled(&p, t - h)) / (2.0 * h);
                worst = worst.max((fd - p.at(t).0).abs());
            }
            assert!(worst < 1e-9, "{p:?}: ds/dt − η2_ref up to {worst:e}");
        }
        assert_eq!(travelled(&profiles[0], -1.0), 0.0);
    }
}
