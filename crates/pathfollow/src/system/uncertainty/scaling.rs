//! Multiplicative parameter errors: the plant's masses, inertias, centres of mass, motor
//! constants and damping are the model's times a factor (SPEC-NOTES §3, "model error is
//! the point of Chapter 3").

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::system::{MechanicalModel, SystemError};

/// Per-body and per-transmission factors. Index i of the body vectors scales body i;
/// index i of the transmission vectors scales joint i's transmission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scaling {
    /// Mass factors (per body).
    pub mass: Vec<f64>,
    /// Rotational-inertia factors (per body, about the centre of mass).
    pub inertia: Vec<f64>,
    /// Centre-of-mass position factors (per body, the vector from the joint scaled).
    pub com: Vec<f64>,
    /// Motor-constant factors: K of (2.5) (per transmission).
    pub motor_gain: Vec<f64>,
    /// Motor/rotor inertia factors: J_m of (2.5) (per transmission).
    pub motor_inertia: Vec<f64>,
    /// Damping factors: B of (2.5), or the viscous friction of a torque joint.
    pub damping: Vec<f64>,
}

impl Scaling {
    /// All factors 1: the plant equals the model.
    pub fn identity(bodies: usize, transmissions: usize) -> Self {
        Scaling {
            mass: vec![1.0; bodies],
            inertia: vec![1.0; bodies],
            com: vec![1.0; bodies],
            motor_gain: vec![1.0; transmissions],
            motor_inertia: vec![1.0; transmissions],
            damping: vec![1.0; transmissions],
        }
    }

    /// The same factor for every mass, inertia and centre of mass, and for every motor
    /// gain, inertia and damping.
    pub fn uniform(bodies: usize, transmissions: usize, body: f64, motor: f64) -> Self {
        Scaling {
            mass: vec![body; bodies],
            inertia: vec![body; bodies],
            com: vec![1.0; bodies],
            motor_gain: vec![motor; transmissions],
            motor_inertia: vec![motor; transmissions],
            damping: vec![motor; transmissions],
        }
    }

    /// Checks lengths and that every factor is finite and ≥ 0 (a negative mass factor is
    /// a negative mass; the gain may not change sign either).
    pub fn validate(&self, bodies: usize, transmissions: usize) -> Result<(), SystemError> {
        for (name, v, n) in [
            ("scaling.mass", &self.mass, bodies),
            ("scaling.inertia", &self.inertia, bodies),
            ("scaling.com", &self.com, bodies),
            ("scaling.motor_gain", &self.motor_gain, transmissions),
            ("scaling.motor_inertia", &self.motor_inertia, transmissions),
            ("scaling.damping", &self.damping, transmissions),
        ] {
            SystemError::check_dim(name, n, v.len())?;
            for (i, f) in v.iter().enumerate() {
                SystemError::check_nonnegative(&format!("{name}[{i}]"), *f)?;
            }
        }
        Ok(())
    }
}

/// A closed interval [lo, hi] of factors a draw is uniform on.
pub type FactorRange = (f64, f64);

/// Ranges of factors for random plants in sweeps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScalingRanges {
    /// Mass factors.
    pub mass: FactorRange,
    /// Inertia factors.
    pub inertia: FactorRange,
    /// Centre-of-mass factors.
    pub com: FactorRange,
    /// Motor gain factors.
    pub motor_gain: FactorRange,
    /// Motor inertia factors.
    pub motor_inertia: FactorRange,
    /// Damping factors.
    pub damping: FactorRange,
}

impl Default for ScalingRanges {
    /// ±20 % on everything, ±10 % on centres of mass: the kind of error a CAD model and
    /// data sheets leave (§2.1.1: "expected to be inaccurate").
    fn default() -> Self {
        ScalingRanges {
            mass: (0.8, 1.2),
            inertia: (0.8, 1.2),
            com: (0.9, 1.1),
            motor_gain: (0.8, 1.2),
            motor_inertia: (0.8, 1.2),
            damping: (0.8, 1.2),
        }
    }
}

pub(crate) fn check_range(name: &str, r: FactorRange) -> Result<(), SystemError> {
    SystemError::check_nonnegative(&format!("{name}.lo"), r.0)?;
    SystemError::check_nonnegative(&format!("{name}.hi"), r.1)?;
    if r.0 > r.1 {
        return Err(SystemError::InvalidParameter {
            name: name.to_string(),
            value: r.0,
            reason: format!("lower end {} exceeds upper end {}", r.0, r.1),
        });
    }
    Ok(())
}

pub(crate) fn draw(rng: &mut impl Rng, r: FactorRange) -> f64 {
    if r.1 > r.0 {
        rng.random_range(r.0..=r.1)
    } else {
        r.0
    }
}

impl ScalingRanges {
    /// Validates the ranges (finite, ≥ 0, lo ≤ hi).
    pub fn validate(&self) -> Result<(), SystemError> {
        check_range("ranges.mass", self.mass)?;
        check_range("ranges.inertia", self.inertia)?;
        check_range("ranges.com", self.com)?;
        check_range("ranges.motor_gain", self.motor_gain)?;
        check_range("ranges.motor_inertia", self.motor_inertia)?;
        check_range("ranges.damping", self.damping)
    }

    /// Independent uniform draws for every factor.
    pub fn draw(
        &self,
        bodies: usize,
        transmissions: usize,
        rng: &mut impl Rng,
    ) -> Result<Scaling, SystemError> {
        self.validate()?;
        let mut v = |n: usize, r: FactorRange| (0..n).map(|_| draw(rng, r)).collect::<Vec<_>>();
        Ok(Scaling {
            mass: v(bodies, self.mass),
            inertia: v(bodies, self.inertia),
            com: v(bodies, self.com),
            motor_gain: v(transmissions, self.motor_gain),
            motor_inertia: v(transmissions, self.motor_inertia),
            damping: v(transmissions, self.damping),
        })
    }
}

/// A model whose parameters can be scaled into a plant's.
pub trait Perturbable: MechanicalModel + Sized {
    /// Length of the per-body vectors of [`Scaling`].
    fn body_count(&self) -> usize;
    /// Length of the per-transmission vectors of [`Scaling`].
    fn transmission_count(&self) -> usize;
    /// A copy with the parameters scaled.
    fn perturbed(&self, scaling: &Scaling) -> Result<Self, SystemError>;
}
