//! The trajectory-tracking baseline of §3.3: independent-joint PID on
//! inverse-kinematics references,
//!
//! u_i = K_P,i (x_c,i^ref − x_c,i) + K_D,i (x_v,i^ref − x_v,i) + K_I,i ∫(x_c,i^ref − x_c,i),
//!
//! where the reference runs along the path at a fixed rate, λ(t) = λ0 + λ̇ t (for the
//! circle (3.10), λ̇ = η2_ref/r), x_c^ref = IK(σ(λ(t))) and x_v^ref = J⁻¹(x_c^ref)σ'(t)
//! with σ'(t) = dσ/dλ · λ̇ and J = ∂h/∂x_c the manipulator Jacobian (the thesis cites \[98\]).
//!
//! This is the classical controller the thesis compares path following with (Figures
//! 3.3–3.5): it tracks a *time-parametrized* point, so from a large initial error it
//! chases the moving reference and cuts across the path. The integral is advanced by the
//! backward-rectangle rule at the control period (as (3.17) is, §4.3.3), with
//! conditional-integration anti-windup (optional): a joint whose last command was
//! saturated stops integrating errors that would push it further into saturation.
//!
//! [`JointReference`] supplies (x_c^ref, x_v^ref); [`CpmPathReference`] is the one of
//! §3.3 for the CPM-like arm with P = 4 (closed-form inverse kinematics with the angle
//! with the ground ψ taken from σ's fourth coordinate).

// The per-joint loop reads like the formula it implements, over several parallel buffers.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix4, Vector4};
use serde::{Deserialize, Serialize};

use super::error::ControlError;
use crate::path::{Curve, Vector};
use crate::sim::{Controller, ControllerError, Measurement};
use crate::system::{ArmWorkspace, CpmArm, KinematicsTerms, MechanicalModel, Transmission};

/// Gains of the independent-joint PID, one entry per joint, in input units per joint
/// unit (for the CPM: % duty cycle per rad, per rad/s, per rad·s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PidSettings {
    /// K_P per joint.
    pub kp: Vec<f64>,
    /// K_D per joint.
    pub kd: Vec<f64>,
    /// K_I per joint.
    pub ki: Vec<f64>,
    /// Conditional-integration anti-windup against the input limits.
    #[serde(default = "yes")]
    pub anti_windup: bool,
}

fn yes() -> bool {
    true
}

impl PidSettings {
    /// Gains that place each joint's loop at the same bandwidth, for joints that behave
    /// as velocity sources q̇_i ≈ c_i u_i below their mechanical corner frequency (heavily
    /// damped actuators, as the CPM-like arm's are: see [`cpm_velocity_gains`]).
    ///
    /// With ė = q̇_ref − q̇ and q̇ = c(K_P e + K_D ė + K_I ∫e), the error obeys
    /// (1 + cK_D) ė + cK_P e + cK_I ∫e = q̇_ref: K_P = ω/c gives the position loop the
    /// bandwidth ω/(1 + κ) with κ = cK_D, and K_I = K_P/τ_i removes steady errors (the
    /// gravity the PID carries) with time constant ≈ τ_i.
    pub fn velocity_loop(c: &[f64], bandwidth: f64, kappa: f64, integral_time: f64) -> Self {
        PidSettings {
            kp: c.iter().map(|c| bandwidth / c).collect(),
            kd: c.iter().map(|c| kappa / c).collect(),
            ki: c.iter().map(|c| bandwidth / (c * integral_time)).collect(),
            anti_windup: true,
        }
    }

    /// The baseline's gains for the CPM-like arm at configuration `q`:
    /// [`PidSettings::velocity_loop`] with ω = 20 rad/s, κ = 0.3, τ_i = 0.5 s.
    ///
    /// Why: ωT = 0.4 at the 20 ms period keeps the sampled loop well inside its stability
    /// limit, and ω stays below the actuators' mechanical corner 1/τ ≈ 30 rad/s (τ ≈ 33 ms,
    /// [`crate::system::params::CpmParams`]), where the velocity-source picture holds; a
    /// 50 ms position time constant is fast against the path's 1 rad/s (η2_ref/r), so on
    /// the path the reference is tracked within a few millimetres (S2 measures 4.6 mm RMS
    /// on the plant with model error). κ = 0.3 uses the velocity reference without
    /// amplifying the encoder quantization much (≈ 1e-3 rad/s per count at 20 ms);
    /// τ_i = 0.5 s takes out the gravity load the PID carries within about a second.
    /// Slower gains (ω = 5) track with a 2 cm lag; faster ones (ω = 30) cut across the
    /// path more from a large initial error.
    pub fn cpm(arm: &CpmArm, q: &[f64; 4]) -> Self {
        Self::velocity_loop(&cpm_velocity_gains(arm, q), 20.0, 0.3, 0.5)
    }

    fn validate(&self, dof: usize) -> Result<(), ControlError> {
        for (name, v) in [("pid.kp", &self.kp), ("pid.kd", &self.kd), ("pid.ki", &self.ki)] {
            if v.len() != dof {
                return Err(ControlError::DimensionMismatch {
                    what: name,
                    expected: dof,
                    found: v.len(),
                });
            }
            if let Some(g) = v.iter().find(|g| !(g.is_finite() && **g >= 0.0)) {
                return Err(ControlError::InvalidSetting {
                    name,
                    reason: format!("gains must be finite and ≥ 0, got {g}"),
                });
            }
        }
        Ok(())
    }
}

/// Steady joint speed per unit input, c_i = q̇_i/u_i, of the CPM-like arm at `q` when
/// the motor's damping balances its force (E7 with q̈ = 0 and no load): K_i u = B_i l_i' q̇
/// for a linear actuator (c = K/(B l')), K_1 u = B_1 q̇ for the waist (c = K/B).
pub fn cpm_velocity_gains(arm: &CpmArm, q: &[f64; 4]) -> [f64; 4] {
    let mut c = [0.0; 4];
    for (i, t) in arm.model().transmissions().iter().enumerate().take(4) {
        c[i] = match t {
            Transmission::Direct { gain, damping, .. } => gain / damping,
            Transmission::LinearActuator {
                geometry,
                damping,
                gain,
                ..
            } => gain / (damping * geometry.extension(q[i]).dl.abs()),
            _ => f64::NAN,
        };
    }
    c
}

/// A joint-space reference (x_c^ref(t), x_v^ref(t)).
pub trait JointReference {
    /// Number of joints.
    fn dof(&self) -> usize;

    /// Writes x_c^ref(t) into `q` and x_v^ref(t) into `qd`. Must not allocate.
    fn at(&mut self, t: f64, q: &mut [f64], qd: &mut [f64]) -> Result<(), ControllerError>;

    /// The output-space reference σ(λ(t)) of the last [`JointReference::at`] call and its
    /// parameter λ, for the log.
    fn output(&self) -> (&[f64], f64);
}

/// The reference of §3.3 for the CPM-like arm with P = 4: λ(t) = λ0 + λ̇t on a curve in
/// output space (wrist position, angle with the ground), x_c^ref by the closed-form
/// inverse kinematics [`CpmArm::pose_ik`], x_v^ref = J⁻¹(x_c^ref)σ'(λ)λ̇.
pub struct CpmPathReference<C: Curve<4>> {
    arm: CpmArm,
    curve: C,
    lambda0: f64,
    rate: f64,
    elbow_up: bool,
    ws: ArmWorkspace,
    kin: KinematicsTerms,
    zeros: [f64; 4],
    sigma: [Vector<4>; 2],
    lambda: f64,
}

impl<C: Curve<4>> CpmPathReference<C> {
    /// The reference on `curve` (segment 0; periodic curves such as the circle of
    /// (3.10)), starting at `lambda0` and advancing at `rate` = dλ/dt (1/s for the
    /// circle's angle; η2_ref/r gives the speed η2_ref), elbow up if `elbow_up`.
    pub fn new(arm: CpmArm, curve: C, lambda0: f64, rate: f64, elbow_up: bool) -> Result<Self, ControlError> {
        if arm.output_dim() != 4 {
            return Err(ControlError::DimensionMismatch {
                what: "CPM output (P = 4, wrist pose)",
                expected: 4,
                found: arm.output_dim(),
            });
        }
        if !(lambda0.is_finite() && rate.is_finite()) {
            return Err(ControlError::InvalidSetting {
                name: "reference",
                reason: format!("λ0 = {lambda0} and λ̇ = {rate} must be finite"),
            });
        }
        let ws = arm.workspace();
        let kin = KinematicsTerms::zeros(4, 4);
        Ok(CpmPathReference {
            arm,
            curve,
            lambda0,
            rate,
            elbow_up,
            ws,
            kin,
            zeros: [0.0; 4],
            sigma: [Vector::<4>::zeros(); 2],
            lambda: lambda0,
        })
    }
}

impl<C: Curve<4>> JointReference for CpmPathReference<C> {
    fn dof(&self) -> usize {
        4
    }

    fn at(&mut self, t: f64, q: &mut [f64], qd: &mut [f64]) -> Result<(), ControllerError> {
        let (lo, hi) = self.curve.domain(0);
        let lambda = self.lambda0 + self.rate * t;
        // The circle is periodic in λ; wrapping keeps the evaluation in its domain.
        self.lambda = if self.curve.is_closed() {
            lo + (lambda - lo).rem_euclid(hi - lo)
        } else {
            lambda.clamp(lo, hi)
        };
        self.curve.eval(0, self.lambda, &mut self.sigma);
        let s = &self.sigma[0];
        let pose = self
            .arm
            .pose_ik(&[s[0], s[1], s[2]], s[3], self.elbow_up)
            .ok_or_else(|| {
                format!(
                    "reference σ({:.4}) = {:?} is out of reach",
                    self.lambda,
                    s.as_slice()
                )
            })?;
        q[..4].copy_from_slice(&pose);
        self.arm
            .kinematics_terms(&mut self.ws, &pose, &self.zeros, &mut self.kin)
            .map_err(|e| format!("reference kinematics at t = {t}: {e}"))?;
        let j = Matrix4::from_fn(|r, c| self.kin.jacobian[(r, c)]);
        let sigma_dot = Vector4::from_fn(|r, _| self.sigma[1][r] * self.rate);
        let v = j
            .lu()
            .solve(&sigma_dot)
            .ok_or_else(|| format!("singular Jacobian at the reference q = {pose:?}"))?;
        qd[..4].copy_from_slice(v.as_slice());
        Ok(())
    }

    fn output(&self) -> (&[f64], f64) {
        (self.sigma[0].as_slice(), self.lambda)
    }
}

/// The independent-joint PID trajectory tracker of §3.3 on a [`JointReference`].
///
/// Channels: `e{i}` (x_c^ref − x_c), `ed{i}` (x_v^ref − x_v), `qref{i}`, `yref{j}`
/// (σ(λ(t))) and `lambda`. Every buffer is allocated at construction; `step` allocates
/// nothing.
pub struct TrajectoryPid<R: JointReference> {
    settings: PidSettings,
    reference: R,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
    q_ref: Vec<f64>,
    qd_ref: Vec<f64>,
    e: Vec<f64>,
    ed: Vec<f64>,
    integral: Vec<f64>,
    saturated: Vec<i8>,
    previous_time: Option<f64>,
}

impl<R: JointReference> TrajectoryPid<R> {
    /// The PID with `settings` on `reference`; `u_min`, `u_max` are the input limits the
    /// anti-windup respects (the plant saturates there).
    pub fn new(
        settings: &PidSettings,
        reference: R,
        u_min: &[f64],
        u_max: &[f64],
    ) -> Result<Self, ControlError> {
        let n = reference.dof();
        settings.validate(n)?;
        for (what, v) in [
            ("pid input limits (min)", u_min),
            ("pid input limits (max)", u_max),
        ] {
            if v.len() != n {
                return Err(ControlError::DimensionMismatch {
                    what,
                    expected: n,
                    found: v.len(),
                });
            }
        }
        Ok(TrajectoryPid {
            settings: settings.clone(),
            reference,
            u_min: u_min.to_vec(),
            u_max: u_max.to_vec(),
            q_ref: vec![0.0; n],
            qd_ref: vec![0.0; n],
            e: vec![0.0; n],
            ed: vec![0.0; n],
            integral: vec![0.0; n],
            saturated: vec![0; n],
            previous_time: None,
        })
    }

    /// The reference generator.
    pub fn reference(&self) -> &R {
        &self.reference
    }

    /// The last joint errors x_c^ref − x_c.
    pub fn errors(&self) -> &[f64] {
        &self.e
    }
}

impl<R: JointReference> Controller for TrajectoryPid<R> {
    fn channels(&self) -> Vec<String> {
        let n = self.q_ref.len();
        let mut c: Vec<String> = (0..n).map(|i| format!("e{i}")).collect();
        c.extend((0..n).map(|i| format!("ed{i}")));
        c.extend((0..n).map(|i| format!("qref{i}")));
        c.extend((0..self.reference.output().0.len()).map(|j| format!("yref{j}")));
        c.push("lambda".into());
        c
    }

    fn step(&mut self, t: f64, meas: &Measurement, u: &mut [f64]) -> Result<(), ControllerError> {
        let n = self.q_ref.len();
        if meas.q.len() != n || u.len() != n {
            return Err(format!(
                "PID has {n} joints, got {} measured joints and {} inputs",
                meas.q.len(),
                u.len()
            )
            .into());
        }
        self.reference.at(t, &mut self.q_ref, &mut self.qd_ref)?;
        let dt = self.previous_time.map_or(0.0, |t0| t - t0);
        self.previous_time = Some(t);
        let s = &self.settings;
        for i in 0..n {
            self.e[i] = self.q_ref[i] - meas.q[i];
            self.ed[i] = self.qd_ref[i] - meas.qdot[i];
            // Conditional integration: while the last command sat on a limit, errors that
            // push further into it are not integrated (they would only wind up).
            let winds_up = s.anti_windup && f64::from(self.saturated[i]) * self.e[i] > 0.0;
            if !winds_up {
                self.integral[i] += self.e[i] * dt;
            }
            let c = s.kp[i] * self.e[i] + s.kd[i] * self.ed[i] + s.ki[i] * self.integral[i];
            self.saturated[i] = if c > self.u_max[i] {
                1
            } else if c < self.u_min[i] {
                -1
            } else {
                0
            };
            u[i] = c;
        }
        Ok(())
    }

    fn report(&self, out: &mut [f64]) {
        let n = self.q_ref.len();
        let (y, lambda) = self.reference.output();
        let mut k = 0;
        for v in [&self.e, &self.ed, &self.q_ref] {
            out[k..k + n].copy_from_slice(v);
            k += n;
        }
        out[k..k + y.len()].copy_from_slice(y);
        out[k + y.len()] = lambda;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fixed reference: x_c^ref = 1 on every joint, x_v^ref = 0.
    struct Fixed;
    impl JointReference for Fixed {
        fn dof(&self) -> usize {
            2
        }
        fn at(&mut self, _t: f64, q: &mut [f64], qd: &mut [f64]) -> Result<(), ControllerError> {
            q.fill(1.0);
            qd.fill(0.0);
            Ok(())
        }
        fn output(&self) -> (&[f64], f64) {
            (&[], 0.0)
        }
    }

    fn gains(kp: f64, ki: f64) -> PidSettings {
        PidSettings {
            kp: vec![kp; 2],
            kd: vec![0.0; 2],
            ki: vec![ki; 2],
            anti_windup: true,
        }
    }

    #[test]
    fn bad_settings_are_named_errors() {
        let mut g = gains(1.0, 0.0);
        g.kd.pop();
        assert!(matches!(
            TrajectoryPid::new(&g, Fixed, &[-1.0; 2], &[1.0; 2]),
            Err(ControlError::DimensionMismatch { what: "pid.kd", .. })
        ));
        let g = gains(-1.0, 0.0);
        assert!(matches!(
            TrajectoryPid::new(&g, Fixed, &[-1.0; 2], &[1.0; 2]),
            Err(ControlError::InvalidSetting { name: "pid.kp", .. })
        ));
        assert!(TrajectoryPid::new(&gains(1.0, 0.0), Fixed, &[-1.0; 3], &[1.0; 2]).is_err());
    }

    #[test]
    fn the_integral_stops_while_the_command_is_saturated() {
        let mut pid = TrajectoryPid::new(&gains(10.0, 1.0), Fixed, &[-5.0; 2], &[5.0; 2]).expect("pid");
        let meas = Measurement::zeros(2);
        let mut u = [0.0; 2];
        for k in 0..100 {
            pid.step(k as f64 * 0.1, &meas, &mut u).expect("step");
        }
        // e = 1 throughout: K_P e = 10 saturates from the first step, so only the first
        // step's interval (none: dt = 0 there) and nothing after is integrated.
        assert_eq!(u[0], 10.0);
        let mut free = TrajectoryPid::new(
            &PidSettings {
                anti_windup: false,
                ..gains(10.0, 1.0)
            },
            Fixed,
            &[-5.0; 2],
            &[5.0; 2],
        )
        .expect("pid");
        for k in 0..100 {
            free.step(k as f64 * 0.1, &meas, &mut u).expect("step");
        }
        assert!(
            (u[0] - (10.0 + 9.9)).abs() < 1e-9,
            "without anti-windup ∫e = 9.9: u = {}",
            u[0]
        );
    }
}
