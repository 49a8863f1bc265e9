//! Errors of model construction and evaluation. Each variant names the parameter, the
//! body or the matrix that is wrong, so that a bad scenario file points at its own line.

use thiserror::Error;

/// What can go wrong building or evaluating a system model or plant.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SystemError {
    /// A state, input or parameter holds NaN or an infinity.
    #[error("`{what}`[{index}] is not a finite number ({value})")]
    NonFinite {
        /// The vector or parameter, e.g. "state x" or "input u".
        what: &'static str,
        /// Index of the offending entry.
        index: usize,
        /// The value found.
        value: f64,
    },

    /// A mass (of a body, a block or a reflected actuator mass) is negative.
    #[error("negative mass for `{name}`: {value} (masses must be ≥ 0)")]
    NegativeMass {
        /// Body or parameter name.
        name: String,
        /// The value found.
        value: f64,
    },

    /// A body's rotational inertia is not symmetric positive semi-definite, or violates
    /// the triangle inequalities of a physical rigid body.
    #[error("inertia of body `{body}` is not physical: {reason}")]
    InvalidInertia {
        /// Body name.
        body: String,
        /// Why (smallest eigenvalue, asymmetry or triangle inequality).
        reason: String,
    },

    /// The inertia matrix M(q) of (2.2) is not positive definite at q: the Cholesky
    /// factorization met a non-positive pivot.
    #[error("inertia matrix M(q) is not positive definite at q = {q:?}: pivot {pivot} is {value:e}")]
    MassMatrixNotPositiveDefinite {
        /// The configuration.
        q: Vec<f64>,
        /// Index of the failing pivot.
        pivot: usize,
        /// The pivot value (≤ 0 or NaN).
        value: f64,
    },

    /// A lower limit exceeds its upper limit.
    #[error("{what} limit {index}: min {min} > max {max}")]
    LimitsInverted {
        /// "joint" or "input".
        what: &'static str,
        /// Index of the joint or input.
        index: usize,
        /// Lower limit.
        min: f64,
        /// Upper limit.
        max: f64,
    },

    /// A vector or matrix has the wrong size.
    #[error("`{what}` has dimension {found}, expected {expected}")]
    DimensionMismatch {
        /// Which argument or buffer.
        what: &'static str,
        /// The size the model needs.
        expected: usize,
        /// The size passed.
        found: usize,
    },

    /// A named parameter is out of its admissible range.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name as it appears in the parameter structs.
        name: String,
        /// The value found.
        value: f64,
        /// What the admissible range is.
        reason: String,
    },

    /// The kinematic tree is malformed (parent after child, missing parent, …).
    #[error("body {index} (`{body}`): {reason}")]
    InvalidTree {
        /// Index of the body.
        index: usize,
        /// Body name.
        body: String,
        /// What is wrong.
        reason: String,
    },

    /// Inverse kinematics did not converge or the target is unreachable.
    #[error("inverse kinematics failed at point {index} ({target:?}): {reason}")]
    InverseKinematics {
        /// Index of the path point.
        index: usize,
        /// The output target.
        target: Vec<f64>,
        /// Why.
        reason: String,
    },
}

impl SystemError {
    /// Shorthand for [`SystemError::DimensionMismatch`] checks.
    pub(crate) fn check_dim(what: &'static str, expected: usize, found: usize) -> Result<(), SystemError> {
        if expected == found {
            Ok(())
        } else {
            Err(SystemError::DimensionMismatch {
                what,
                expected,
                found,
            })
        }
    }

    /// Fails with [`SystemError::NonFinite`] on the first non-finite entry of `v`.
    pub(crate) fn check_finite(what: &'static str, v: &[f64]) -> Result<(), SystemError> {
        match v.iter().position(|x| !x.is_finite()) {
            None => Ok(()),
            Some(index) => Err(SystemError::NonFinite {
                what,
                index,
                value: v[index],
            }),
        }
    }

    /// Fails with [`SystemError::InvalidParameter`] unless `value` is finite and ≥ 0.
    pub(crate) fn check_nonnegative(name: &str, value: f64) -> Result<(), SystemError> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(SystemError::InvalidParameter {
                name: name.to_string(),
                value,
                reason: "must be finite and ≥ 0".into(),
            })
        }
    }

    /// Fails with [`SystemError::InvalidParameter`] unless `value` is finite and > 0.
    pub(crate) fn check_positive(name: &str, value: f64) -> Result<(), SystemError> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(SystemError::InvalidParameter {
                name: name.to_string(),
                value,
                reason: "must be finite and > 0".into(),
            })
        }
    }
}
