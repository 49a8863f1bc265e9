//! Example 3 of the thesis (§4.2.3, S5): two blocks, N = 2, P = 1 — the closed forms the
//! run is checked against.
//!
//! Block 2 rides on block 1; the output is the position of block 2, y = x₃ (the thesis's
//! state order is (x₁, x₂, x₃, x₄) = (q₁, q̇₁, q₂, q̇₂); this crate's state is
//! (q₁, q₂, q̇₁, q̇₂)). With P = 1 there is no transversal direction: the path is the line
//! itself ([`crate::path::axis::Axis`]) and η1 = x₃. A PD on η1 holds a constant η1_ref,
//! and the redundancy resolution (4.19) with the joint-limit bias r of (4.18) on x₁ fixes
//! where block 1 goes. The thesis derives the zero dynamics
//!
//! ζ̇1 = ζ2,  ζ̇2 = −((b₁ + b₂)/m₁) ζ2 + r(x)₁/m₁,
//!
//! globally exponentially stable because r₁ is affine in ζ1 = x₁ with negative slope,
//! with the equilibrium where r₁ vanishes ([`expected_equilibrium`]). The terms of the
//! feedback transform (4.16) are α(x) = (b₂/m₂)(x₂ − x₄), β = [0, 1/m₂]
//! ([`thesis_alpha_beta`]).
//!
//! Only block 1 carries joint limits in the controller: Example 3 limits x₁ (the
//! redundant state) alone, and with β = [0, 1/m₂] the null-space projector
//! I − β†β = diag(1, 0) removes r₂ anyway.

use crate::system::Limits;
use crate::system::params::BlocksParams;

/// The equilibrium of the zero dynamics the thesis derives in Example 3, for the
/// controller's `limits` (x₁ limited, both inputs in [u_min, u_max]): where r₁ of (4.18)
/// vanishes, x₁* = u₁max/(u₁max − u₁min)·(x₁max − x₁min) + x₁min (= (x₁min + x₁max)/2
/// when u₁max = −u₁min).
pub fn expected_equilibrium(limits: &Limits) -> f64 {
    let (lo, hi) = (limits.q_min[0], limits.q_max[0]);
    let (ulo, uhi) = (limits.u_min[0], limits.u_max[0]);
    uhi / (uhi - ulo) * (hi - lo) + lo
}

/// The thesis's closed form of the feedback transform (4.16) for Example 3 at a state in
/// the thesis's order (x₁, x₂, x₃, x₄): α = (b₂/m₂)(x₂ − x₄), β = [0, g₂/m₂] (the thesis
/// has unit input gains g; they are kept here so that a model with other gains checks
/// too).
pub fn thesis_alpha_beta(blocks: &BlocksParams, x: &[f64; 4]) -> (f64, [f64; 2]) {
    let [_, m2] = blocks.mass;
    let [_, b2] = blocks.friction;
    let [_, g2] = blocks.gain;
    (b2 / m2 * (x[1] - x[3]), [0.0, g2 / m2])
}

/// The characteristic polynomial s² + c₁s + c₀ of the thesis's zero dynamics under
/// (4.19): c₁ = (b₁ + b₂)/m₁ and c₀ = g₁(u₁max − u₁min)/((x₁max − x₁min) m₁), the slope
/// of r₁ divided by m₁. Returned as (c₁, c₀).
pub fn zero_dynamics_polynomial(blocks: &BlocksParams, limits: &Limits) -> (f64, f64) {
    let [m1, _] = blocks.mass;
    let [b1, b2] = blocks.friction;
    let [g1, _] = blocks.gain;
    let (lo, hi) = (limits.q_min[0], limits.q_max[0]);
    let (ulo, uhi) = (limits.u_min[0], limits.u_max[0]);
    ((b1 + b2) / m1, g1 * (uhi - ulo) / ((hi - lo) * m1))
}

/// A state in the thesis's order (x₁, x₂, x₃, x₄) = (q₁, q̇₁, q₂, q̇₂) in this crate's
/// (q₁, q₂, q̇₁, q̇₂).
pub fn from_thesis_order(x: &[f64; 4]) -> [f64; 4] {
    [x[0], x[2], x[1], x[3]]
}
