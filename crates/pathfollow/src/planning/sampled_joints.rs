//! A joint path q(s) sampled on a uniform arclength grid, evaluated between the grid
//! points with q, q' and q'' continuous: the joint path a speed plan was made on, held
//! by the controller ([`crate::control::joint_reference`]).
//!
//! Between grid points s_k and s_(k+1) = s_k + h each joint is the quintic Hermite
//! polynomial matching q, q' and q'' at both ends (t = (s − s_k)/h):
//!
//! ```text
//! q(s) = H0 q_k + H1 h q'_k + H2 h² q''_k + H3 h² q''_(k+1) + H4 h q'_(k+1) + H5 q_(k+1),
//! H0 = 1 − 10t³ + 15t⁴ − 6t⁵,   H1 = t − 6t³ + 8t⁴ − 3t⁵,   H2 = (t² − 3t³ + 3t⁴ − t⁵)/2,
//! H3 = (t³ − 2t⁴ + t⁵)/2,       H4 = −4t³ + 7t⁴ − 3t⁵,      H5 = 10t³ − 15t⁴ + 6t⁵,
//! ```
//!
//! so q is C² and, with q' and q'' of a cubic spline through the samples
//! ([`JointPath::from_positions`]), reproduces that spline exactly (a cubic is its own
//! quintic Hermite interpolant).

use super::error::PlanError;
use super::joint_path::JointPath;
use crate::control::joint_reference::JointPathReference;

/// q(s), q'(s), q''(s) on a uniform grid over [0, L].
#[derive(Debug, Clone, PartialEq)]
pub struct SampledJointPath {
    joints: usize,
    length: f64,
    step: f64,
    closed: bool,
    /// Row-major: point k, joint j at k·joints + j.
    q: Vec<f64>,
    dq: Vec<f64>,
    ddq: Vec<f64>,
}

impl SampledJointPath {
    /// The joint path through `q` (one row per grid point of `path`, whose grid must be
    /// uniform from 0) with the derivatives of `path`; `closed` wraps s modulo L.
    ///
    /// # Errors
    ///
    /// [`PlanError::DimensionMismatch`] when the rows do not match the path's grid or
    /// joints, [`PlanError::NonUniformGrid`] when the grid is not uniform from 0.
    pub fn new<R: AsRef<[f64]>>(q: &[R], path: &JointPath, closed: bool) -> Result<Self, PlanError> {
        let (points, joints) = (path.len(), path.joints());
        if q.len() != points {
            return Err(PlanError::DimensionMismatch {
                what: "the sampled joint path's rows",
                index: None,
                expected: points,
                found: q.len(),
            });
        }
        if let Some(k) = q.iter().position(|r| r.as_ref().len() != joints) {
            return Err(PlanError::DimensionMismatch {
                what: "the sampled joint path",
                index: Some(k),
                expected: joints,
                found: q[k].as_ref().len(),
            });
        }
        let grid = path.grid();
        let length = grid[points - 1];
        let step = length / (points - 1) as f64;
        if let Some(k) = (0..points).find(|&k| (grid[k] - step * k as f64).abs() > 1e-9 * length.max(1.0)) {
            return Err(PlanError::NonUniformGrid {
                index: k,
                value: grid[k],
                expected: step * k as f64,
            });
        }
        let flat = |f: &dyn Fn(usize) -> Vec<f64>| (0..points).flat_map(f).collect::<Vec<_>>();
        Ok(Self {
            joints,
            length,
            step,
            closed,
            q: flat(&|k| q[k].as_ref().to_vec()),
            dq: flat(&|k| path.dq(k).to_vec()),
            ddq: flat(&|k| path.ddq(k).to_vec()),
        })
    }

    /// The path length L.
    pub fn length(&self) -> f64 {
        self.length
    }
}

impl JointPathReference for SampledJointPath {
    fn joints(&self) -> usize {
        self.joints
    }

    fn at(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        let s = if self.closed {
            s.rem_euclid(self.length)
        } else {
            s.clamp(0.0, self.length)
        };
        let last = self.q.len() / self.joints - 1;
        let k = ((s / self.step).floor() as usize).min(last - 1);
        let (h, t) = (self.step, (s - k as f64 * self.step) / self.step);
        let (t2, t3) = (t * t, t * t * t);
        let (t4, t5) = (t3 * t, t3 * t2);
        let b = [
            1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
            t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5,
            0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5),
            0.5 * (t3 - 2.0 * t4 + t5),
            -4.0 * t3 + 7.0 * t4 - 3.0 * t5,
            10.0 * t3 - 15.0 * t4 + 6.0 * t5,
        ];
        let d1 = [
            -30.0 * t2 + 60.0 * t3 - 30.0 * t4,
            1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4,
            t - 4.5 * t2 + 6.0 * t3 - 2.5 * t4,
            1.5 * t2 - 4.0 * t3 + 2.5 * t4,
            -12.0 * t2 + 28.0 * t3 - 15.0 * t4,
            30.0 * t2 - 60.0 * t3 + 30.0 * t4,
        ];
        let d2 = [
            -60.0 * t + 180.0 * t2 - 120.0 * t3,
            -36.0 * t + 96.0 * t2 - 60.0 * t3,
            1.0 - 9.0 * t + 18.0 * t2 - 10.0 * t3,
            3.0 * t - 12.0 * t2 + 10.0 * t3,
            -24.0 * t + 84.0 * t2 - 60.0 * t3,
            60.0 * t - 180.0 * t2 + 120.0 * t3,
        ];
        let (i0, i1) = (k * self.joints, (k + 1) * self.joints);
        for j in 0..self.joints {
            let c = [
                self.q[i0 + j],
                h * self.dq[i0 + j],
                h * h * self.ddq[i0 + j],
                h * h * self.ddq[i1 + j],
                h * self.dq[i1 + j],
                self.q[i1 + j],
            ];
            let dot = |w: &[f64; 6]| w.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>();
            q[j] = dot(&b);
            dq[j] = dot(&d1) / h;
            ddq[j] = dot(&d2) / (h * h);
        }
    }
}
