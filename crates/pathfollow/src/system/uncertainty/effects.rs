//! What the model lacks and the plant has: joint friction (viscous and smoothed
//! Coulomb), actuator deadband and a first-order actuator lag.

use rand::Rng;
use serde::{Deserialize, Serialize};

use super::scaling::{FactorRange, check_range, draw};
use crate::system::SystemError;

/// The default velocity scale of the Coulomb smoothing (rad/s or m/s).
///
/// Why 0.05: tanh(q̇/v_s) reaches 0.96 of the Coulomb level at 2 v_s = 0.1 rad/s, well
/// below the joint speeds of the scenarios, while the slope F_c/v_s it puts on the
/// dynamics stays an acceptable stiffness for RK4 at 1 ms on the CPM-like arm.
pub const DEFAULT_COULOMB_SMOOTHING: f64 = 0.05;

/// Plant effects absent from the nominal model.
///
/// * friction torque τ_f,i = −(b_i q̇_i + F_c,i tanh(q̇_i / v_s)), a smoothed Coulomb law
///   (the sign function made C^∞ so that adaptive integrators do not chatter);
/// * deadband: the effective input is sign(u)·max(|u| − δ, 0) (continuous);
/// * lag: the actuator follows the command through τ_a ẇ = u − w, with w extra states
///   appended to x = (q, q̇, w); the deadband acts on w.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantEffects {
    /// Viscous joint friction b_i (N·m·s/rad or N·s/m), per joint.
    pub viscous: Vec<f64>,
    /// Coulomb joint friction levels F_c,i (N·m or N), per joint.
    pub coulomb: Vec<f64>,
    /// The Coulomb smoothing velocity v_s > 0.
    pub coulomb_smoothing: f64,
    /// Deadband half-widths δ_i (input units), per input.
    pub deadband: Vec<f64>,
    /// Time constants τ_a,i (s) of the actuator lag, per input; `None`: no lag states.
    pub lag: Option<Vec<f64>>,
}

impl PlantEffects {
    /// No extra effect.
    pub fn none(dof: usize, inputs: usize) -> Self {
        PlantEffects {
            viscous: vec![0.0; dof],
            coulomb: vec![0.0; dof],
            coulomb_smoothing: DEFAULT_COULOMB_SMOOTHING,
            deadband: vec![0.0; inputs],
            lag: None,
        }
    }

    /// Checks sizes and signs.
    pub fn validate(&self, dof: usize, inputs: usize) -> Result<(), SystemError> {
        SystemError::check_dim("effects.viscous", dof, self.viscous.len())?;
        SystemError::check_dim("effects.coulomb", dof, self.coulomb.len())?;
        SystemError::check_dim("effects.deadband", inputs, self.deadband.len())?;
        SystemError::check_positive("effects.coulomb_smoothing", self.coulomb_smoothing)?;
        for (name, v) in [
            ("effects.viscous", &self.viscous),
            ("effects.coulomb", &self.coulomb),
            ("effects.deadband", &self.deadband),
        ] {
            for (i, x) in v.iter().enumerate() {
                SystemError::check_nonnegative(&format!("{name}[{i}]"), *x)?;
            }
        }
        if let Some(lag) = &self.lag {
            SystemError::check_dim("effects.lag", inputs, lag.len())?;
            for (i, t) in lag.iter().enumerate() {
                SystemError::check_positive(&format!("effects.lag[{i}]"), *t)?;
            }
        }
        Ok(())
    }

    /// The number of extra states (the lag's).
    pub fn extra_states(&self) -> usize {
        self.lag.as_ref().map_or(0, Vec::len)
    }

    /// The friction torque of joint i at velocity `qd` (opposes the motion).
    pub fn friction(&self, i: usize, qd: f64) -> f64 {
        -(self.viscous[i] * qd + self.coulomb[i] * (qd / self.coulomb_smoothing).tanh())
    }

    /// The input after the deadband of input i.
    pub fn deadband(&self, i: usize, u: f64) -> f64 {
        let d = self.deadband[i];
        if u > d {
            u - d
        } else if u < -d {
            u + d
        } else {
            0.0
        }
    }
}

/// Ranges for random effects (uniform draws); `lag = None` draws no lag.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EffectRanges {
    /// Viscous friction range (absolute, per joint).
    pub viscous: FactorRange,
    /// Coulomb level range (absolute, per joint).
    pub coulomb: FactorRange,
    /// Deadband range (absolute, per input).
    pub deadband: FactorRange,
    /// Lag time-constant range, if any.
    pub lag: Option<FactorRange>,
    /// The Coulomb smoothing velocity.
    pub coulomb_smoothing: f64,
}

impl EffectRanges {
    /// Independent uniform draws.
    pub fn draw(&self, dof: usize, inputs: usize, rng: &mut impl Rng) -> Result<PlantEffects, SystemError> {
        check_range("effect_ranges.viscous", self.viscous)?;
        check_range("effect_ranges.coulomb", self.coulomb)?;
        check_range("effect_ranges.deadband", self.deadband)?;
        if let Some(l) = self.lag {
            check_range("effect_ranges.lag", l)?;
        }
        let mut v = |n: usize, r: FactorRange| (0..n).map(|_| draw(rng, r)).collect::<Vec<_>>();
        let viscous = v(dof, self.viscous);
        let coulomb = v(dof, self.coulomb);
        let deadband = v(inputs, self.deadband);
        let lag = self.lag.map(|r| v(inputs, r));
        let e = PlantEffects {
            viscous,
            coulomb,
            coulomb_smoothing: self.coulomb_smoothing,
            deadband,
            lag,
        };
        e.validate(dof, inputs)?;
        Ok(e)
    }
}
