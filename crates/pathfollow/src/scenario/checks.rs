//! The value checks every table shares: finite, positive, in range, sized.

use crate::source::{Issue, issue};

/// " (angles are in radians: did you give degrees?)" when a value is beyond a full turn.
pub(super) fn radians_hint(values: &[f64]) -> &'static str {
    if values.iter().any(|v| v.abs() > std::f64::consts::TAU) {
        " (angles are in radians: did you give degrees?)"
    } else {
        ""
    }
}

/// Every entry finite; the first that is not is named by its index.
pub(super) fn finite_all(key: &str, v: &[f64]) -> Result<(), Issue> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(issue(
            format!("{key}[{i}]"),
            format!("must be a finite number, got {}", v[i]),
        )),
        None => Ok(()),
    }
}

/// Finite and ≥ 0.
pub(super) fn nonnegative(key: &str, v: f64) -> Result<(), Issue> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(issue(key, format!("must be finite and ≥ 0, got {v}")))
    }
}

/// Finite and > 0.
pub(super) fn positive(key: &str, v: f64) -> Result<(), Issue> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(issue(key, format!("must be finite and > 0, got {v}")))
    }
}

/// `len` entries, else "has n entries, {what} {len}".
pub(super) fn sized(key: &str, v: &[f64], len: usize, what: &str) -> Result<(), Issue> {
    if v.len() == len {
        Ok(())
    } else {
        Err(issue(key, format!("has {} entries, {what} {len}", v.len())))
    }
}

/// The default `true` of a flag.
pub(super) fn yes() -> bool {
    true
}

/// The default ρ = −10 of the dynamic extension (5.1).
pub(super) fn minus_ten() -> f64 {
    -10.0
}

/// The default p = 3 of a mobile manipulator's output.
pub(super) fn three() -> usize {
    3
}
