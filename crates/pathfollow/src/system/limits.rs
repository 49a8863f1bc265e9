//! Joint and input limits (the x_c and u bounds used by (4.18) and by saturation).

use serde::{Deserialize, Serialize};

use super::SystemError;

/// Box limits on the configuration q ∈ [q_min, q_max] and the input u ∈ [u_min, u_max].
///
/// Infinite bounds are allowed (an unlimited joint); NaN is not, nor min > max.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Lower joint limits x_c,min (rad or m).
    pub q_min: Vec<f64>,
    /// Upper joint limits x_c,max.
    pub q_max: Vec<f64>,
    /// Lower input limits u_min (the model's input units).
    pub u_min: Vec<f64>,
    /// Upper input limits u_max.
    pub u_max: Vec<f64>,
}

impl Limits {
    /// Validated limits: equal lengths pairwise, no NaN, min ≤ max.
    pub fn new(
        q_min: Vec<f64>,
        q_max: Vec<f64>,
        u_min: Vec<f64>,
        u_max: Vec<f64>,
    ) -> Result<Self, SystemError> {
        let limits = Limits {
            q_min,
            q_max,
            u_min,
            u_max,
        };
        limits.validate()?;
        Ok(limits)
    }

    /// Unlimited joints and inputs.
    pub fn unlimited(dof: usize, inputs: usize) -> Self {
        Limits {
            q_min: vec![f64::NEG_INFINITY; dof],
            q_max: vec![f64::INFINITY; dof],
            u_min: vec![f64::NEG_INFINITY; inputs],
            u_max: vec![f64::INFINITY; inputs],
        }
    }

    /// Symmetric input limits ±`bound` on every input, joints as given.
    pub fn symmetric_inputs(
        q_min: Vec<f64>,
        q_max: Vec<f64>,
        inputs: usize,
        bound: f64,
    ) -> Result<Self, SystemError> {
        Limits::new(q_min, q_max, vec![-bound; inputs], vec![bound; inputs])
    }

    /// Checks the invariants; used after deserialization too.
    pub fn validate(&self) -> Result<(), SystemError> {
        SystemError::check_dim("q_max (joint limits)", self.q_min.len(), self.q_max.len())?;
        SystemError::check_dim("u_max (input limits)", self.u_min.len(), self.u_max.len())?;
        for (what, lo, hi) in [
            ("joint", &self.q_min, &self.q_max),
            ("input", &self.u_min, &self.u_max),
        ] {
            for (index, (&min, &max)) in lo.iter().zip(hi.iter()).enumerate() {
                if min.is_nan() || max.is_nan() || min > max {
                    return Err(SystemError::LimitsInverted {
                        what,
                        index,
                        min,
                        max,
                    });
                }
            }
        }
        Ok(())
    }

    /// Number of joints N.
    pub fn dof(&self) -> usize {
        self.q_min.len()
    }

    /// Number of inputs m.
    pub fn inputs(&self) -> usize {
        self.u_min.len()
    }

    /// Distance of each joint to its nearer limit, min(q − q_min, q_max − q); negative
    /// when a limit is violated.
    pub fn joint_margins(&self, q: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = (q[i] - self.q_min[i]).min(self.q_max[i] - q[i]);
        }
    }
}
