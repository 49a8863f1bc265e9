//! Slowing down near a singular configuration instead of leaving the path.
//!
//! Near a configuration where the output Jacobian J(q) = ∂h/∂q loses rank, moving the
//! output at speed η2 along a direction J barely reaches takes joint speeds of order
//! η2/σ_min(J), where σ_min(J) is the smallest singular value of J (P × N, metres per
//! radian for revolute joints). The decoupling (4.13) still makes η̈1 = v_η and ξ̈1 = v_ξ
//! exactly, but the inputs that achieve them grow without bound, saturate, and the tool
//! leaves the path.
//!
//! The remedy changes the reference, not the loop: the tangential speed reference of
//! (3.17) is multiplied by
//!
//! s(q) = clamp(σ_min(J(q)) / σ_slow, s_floor, 1),
//!
//! so that, below σ_slow, the joint speed the tangential motion needs, of order
//! s·η2_ref/σ_min = η2_ref/σ_slow, stays what it is at σ_slow. The transversal loops are
//! untouched, so ξ stays exactly on its linear dynamics and the tool slows *along* the
//! path; `s_floor` > 0 keeps it moving, so it passes the singular region and regains its
//! speed after it. The reference (s·η2_ref, s·η̇2_ref) enters the PI (3.17) in place of
//! (η2_ref, η̇2_ref); the feed-forward omits ṡ·η2_ref, which the PI absorbs.
//!
//! σ_min(J) is the square root of the smallest eigenvalue of the P × P matrix JJᵀ,
//! computed on the stack (the control module's `spectrum`).

use nalgebra::{DMatrix, SMatrix};
use serde::{Deserialize, Serialize};

use super::error::ControlError;
use super::spectrum::min_eigenvalue;

/// When and how far the speed reference is scaled down near a singular configuration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SingularitySlowdown {
    /// σ_slow: the smallest singular value of the output Jacobian below which the tool
    /// slows (m/rad for revolute joints), > 0.
    pub slow_below: f64,
    /// s_floor ∈ (0, 1]: the lowest speed scale, so that the tool keeps moving.
    pub floor: f64,
}

impl SingularitySlowdown {
    /// Checks 0 < σ_slow < ∞ and 0 < s_floor ≤ 1.
    pub fn validate(&self) -> Result<(), ControlError> {
        if !(self.slow_below.is_finite() && self.slow_below > 0.0) {
            return Err(ControlError::InvalidSetting {
                name: "singularity.slow_below",
                reason: format!("must be finite and > 0, got {}", self.slow_below),
            });
        }
        if !(self.floor > 0.0 && self.floor <= 1.0) {
            return Err(ControlError::InvalidSetting {
                name: "singularity.floor",
                reason: format!("must be in (0, 1], got {}", self.floor),
            });
        }
        Ok(())
    }

    /// s = clamp(σ / σ_slow, s_floor, 1); a NaN σ (J not finite) gives the floor.
    pub fn scale(&self, sigma_min: f64) -> f64 {
        if sigma_min.is_nan() {
            return self.floor;
        }
        (sigma_min / self.slow_below).clamp(self.floor, 1.0)
    }
}

/// σ_min(J) of a P × N Jacobian with N ≥ P: √λ_min(JJᵀ), allocation-free.
pub fn sigma_min<const P: usize>(jacobian: &DMatrix<f64>) -> f64 {
    let mut jjt = SMatrix::<f64, P, P>::zeros();
    for r in 0..P {
        for c in r..P {
            let s = jacobian.row(r).dot(&jacobian.row(c));
            jjt[(r, c)] = s;
            jjt[(c, r)] = s;
        }
    }
    min_eigenvalue(jjt).max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigma_min_matches_nalgebra_svd() {
        let j = DMatrix::from_row_slice(
            3,
            5,
            &[
                0.3, -0.1, 0.7, 0.2, 0.05, //
                -0.4, 0.6, 0.1, -0.3, 0.2, //
                0.25, 0.15, -0.2, 0.4, -0.6,
            ],
        );
        let svd = j.clone().svd(false, false);
        let expected = svd.singular_values.iter().copied().fold(f64::INFINITY, f64::min);
        let got = sigma_min::<3>(&j);
        assert!((got - expected).abs() < 1e-14, "{got} vs {expected}");
    }

    #[test]
    fn the_scale_is_one_above_the_threshold_linear_below_and_floored() {
        let s = SingularitySlowdown {
            slow_below: 0.1,
            floor: 0.2,
        };
        assert_eq!(s.scale(0.3), 1.0);
        assert!((s.scale(0.05) - 0.5).abs() < 1e-15);
        assert_eq!(s.scale(0.001), 0.2);
        assert_eq!(s.scale(f64::NAN), 0.2);
        assert!(s.validate().is_ok());
        for bad in [
            SingularitySlowdown {
                slow_below: 0.0,
                floor: 0.2,
            },
            SingularitySlowdown {
                slow_below: 0.1,
                floor: 0.0,
            },
            SingularitySlowdown {
                slow_below: 0.1,
                floor: 1.5,
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }
}
