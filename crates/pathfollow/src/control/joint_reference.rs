//! The planned joint path held in the null space: when the speed along the path is
//! planned on a joint path q_d(s) ([`crate::experiment::speed_plan`]), the plan holds
//! only if the arm takes that joint path. The redundancy resolution's bias then makes
//! the internal motion track it instead of the joint-limit bias (4.18):
//!
//! ```text
//! a_ref = q_d''(η1) η2² + q_d'(η1) v_η + 2ω (q_d'(η1) η2 − q̇) + ω² (q_d(η1) − q),
//! r     = A⁻¹ (M(q) a_ref + h(q, q̇)),
//! ```
//!
//! with v_η the commanded η̈1 (the tangential loop's output) and h = C q̇ + G the bias
//! forces of (2.2). With the kinetic metric W = AᵀM⁻¹A the resolution (4.19) adds to r
//! only inputs whose accelerations move the outputs, M⁻¹(DŷJ)ᵀz, which have no
//! internal component (the module docs of [`super::redundancy`]); so on a perfect model
//! the internal acceleration is (I − J̄J)a_ref, the internal part of a critically damped
//! second-order tracking of q_d(η1) at bandwidth ω, with the path's own acceleration as
//! feed-forward. The output dynamics are untouched: (4.19) still gives βu = v − α
//! whatever r is, so the tube coordinates stay exactly linear.
//!
//! The joint path q_d comes from a pilot lap under the joint-limit bias, so it keeps the
//! joints where that bias put them; holding it makes the joint path independent of the
//! speed and of the model's error, which the pilot alone cannot (the internal motion a
//! spring-and-damper bias leaves depends on both).

use std::sync::Arc;

/// A joint path along the path's arclength: q_d(s), q_d'(s), q_d''(s).
pub trait JointPathReference: Send + Sync {
    /// The number of joints.
    fn joints(&self) -> usize;
    /// Writes q_d(s), dq_d/ds and d²q_d/ds² at arclength `s` (wrapped on a closed path,
    /// clamped to the ends of an open one). Must not allocate.
    fn at(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]);
}

/// The joint path to hold and the bandwidth ω of its tracking (module docs).
#[derive(Clone)]
pub struct JointPathTracking {
    /// q_d(s).
    pub reference: Arc<dyn JointPathReference>,
    /// ω (rad/s): the internal error decays as (1 + ωt)e^{−ωt} on a perfect model.
    pub bandwidth: f64,
}

impl std::fmt::Debug for JointPathTracking {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JointPathTracking")
            .field("joints", &self.reference.joints())
            .field("bandwidth", &self.bandwidth)
            .finish()
    }
}

impl PartialEq for JointPathTracking {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.reference, &other.reference) && self.bandwidth == other.bandwidth
    }
}

/// The tracking with its buffers (allocated once, by the controller).
#[derive(Debug, Clone)]
pub(crate) struct JointPathTracker {
    tracking: JointPathTracking,
    q: Vec<f64>,
    dq: Vec<f64>,
    ddq: Vec<f64>,
    /// a_ref, then M a_ref.
    a: Vec<f64>,
    m_a: Vec<f64>,
    /// The bias r in input units, read by the resolution.
    pub(crate) bias: Vec<f64>,
}

impl JointPathTracker {
    pub(crate) fn new(tracking: JointPathTracking) -> Self {
        let n = tracking.reference.joints();
        Self {
            tracking,
            q: vec![0.0; n],
            dq: vec![0.0; n],
            ddq: vec![0.0; n],
            a: vec![0.0; n],
            m_a: vec![0.0; n],
            bias: vec![0.0; n],
        }
    }

    /// r = A⁻¹(M a_ref + h) at arclength `eta1`, path speed `eta2`, commanded η̈1
    /// `v_eta`, joint state `x` = (q, q̇, …), from the kinetic terms of this state.
    pub(crate) fn update(
        &mut self,
        eta1: f64,
        eta2: f64,
        v_eta: f64,
        x: &[f64],
        kinetic: &crate::system::KineticTerms,
    ) {
        let n = self.q.len();
        self.tracking
            .reference
            .at(eta1, &mut self.q, &mut self.dq, &mut self.ddq);
        let w = self.tracking.bandwidth;
        let (q, qdot) = (&x[..n], &x[n..2 * n]);
        for j in 0..n {
            self.a[j] = self.ddq[j] * eta2 * eta2
                + self.dq[j] * v_eta
                + 2.0 * w * (self.dq[j] * eta2 - qdot[j])
                + w * w * (self.q[j] - q[j]);
        }
        kinetic.mass_times(&self.a, &mut self.m_a);
        for j in 0..n {
            self.bias[j] = (self.m_a[j] + kinetic.bias[j]) / kinetic.input_gain[j];
        }
    }
}
