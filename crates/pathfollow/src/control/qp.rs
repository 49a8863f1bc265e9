//! The constrained redundancy resolution: (4.17) with the input bounds as hard
//! constraints, solved as a small QP by Clarabel (an interior-point conic solver).
//!
//! min (u − r)ᵀW(u − r)  s.t.  βu = v − α,  u_min ≤ u ≤ u_max.
//!
//! When the bounds cannot realize v the problem is infeasible, and the rows are relaxed
//! in priority order: first the tangential row (moving along the path) gets a slack,
//! then the transversal rows (staying on it) too, with weights [`PATH_WEIGHT`] ≫
//! [`TANGENTIAL_WEIGHT`] ≫ W. The result says which stage was needed, i.e. when the
//! speed or the path constraint could not be kept.
//!
//! Unlike the closed form (4.19), this variant allocates: the solver is built per step.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DMatrix;

use crate::path::Vector;

/// Weight of the transversal slacks, relative to the effort of realizing them.
pub const PATH_WEIGHT: f64 = 1e8;
/// Weight of the tangential slack, relative to the effort of realizing it.
pub const TANGENTIAL_WEIGHT: f64 = 1e4;
/// A slack above this (m/s²) counts as a relaxed constraint.
pub const SLACK_TOLERANCE: f64 = 1e-6;
/// Bounds beyond this magnitude are treated as absent.
const NO_BOUND: f64 = 1e12;

/// What the constrained solve reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConstrainedOutcome {
    /// The tangential row had to be relaxed (the speed command was not met).
    pub tangential_relaxed: bool,
    /// A transversal row had to be relaxed: the bounds cannot hold the path constraint.
    pub path_relaxed: bool,
    /// The solver did not converge; u is then the saturated bias.
    pub failed: bool,
}

/// Solves the constrained (4.17) for u (written into `u`), in up to three stages: the
/// exact problem (all rows hard); if the bounds make it infeasible, the transversal rows
/// hard and the tangential row soft; if still infeasible, every row soft.
#[allow(clippy::too_many_arguments)]
pub fn solve<const P: usize>(
    beta: &DMatrix<f64>,
    alpha: &Vector<P>,
    v: &Vector<P>,
    r: &[f64],
    w: &[f64],
    u_min: &[f64],
    u_max: &[f64],
    u: &mut [f64],
) -> ConstrainedOutcome {
    let stages: [(usize, ConstrainedOutcome); 3] = [
        (0, ConstrainedOutcome::default()),
        (
            1,
            ConstrainedOutcome {
                tangential_relaxed: true,
                ..Default::default()
            },
        ),
        (
            P,
            ConstrainedOutcome {
                tangential_relaxed: true,
                path_relaxed: true,
                failed: false,
            },
        ),
    ];
    for (soft_rows, outcome) in stages {
        if stage::<P>(beta, alpha, v, r, w, u_min, u_max, soft_rows, u) {
            return outcome;
        }
    }
    for j in 0..r.len() {
        u[j] = r[j].clamp(u_min[j], u_max[j]);
    }
    ConstrainedOutcome {
        failed: true,
        ..Default::default()
    }
}

/// One QP: the first `soft_rows` rows of βu = v − α get slacks (tangential first, then
/// transversal), the rest are hard. Returns false when infeasible or unsolved.
#[allow(clippy::too_many_arguments)]
fn stage<const P: usize>(
    beta: &DMatrix<f64>,
    alpha: &Vector<P>,
    v: &Vector<P>,
    r: &[f64],
    w: &[f64],
    u_min: &[f64],
    u_max: &[f64],
    soft_rows: usize,
    u: &mut [f64],
) -> bool {
    let m = r.len();
    let n = m + soft_rows;
    // Slacks are accelerations and u is in input units: convert by the mean W and the
    // mean squared row norm of β (input² per acceleration²).
    let w_mean = w.iter().sum::<f64>() / m as f64;
    let beta2 = beta.iter().map(|b| b * b).sum::<f64>() / P as f64;
    let scale = if beta2 > 0.0 { w_mean / beta2 } else { w_mean };
    let mut h_diag: Vec<f64> = w.iter().map(|wi| 2.0 * wi).collect();
    for i in 0..soft_rows {
        let weight = if i == 0 { TANGENTIAL_WEIGHT } else { PATH_WEIGHT };
        h_diag.push(2.0 * weight * scale);
    }
    let hess = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), h_diag);
    let mut q: Vec<f64> = r.iter().zip(w).map(|(ri, wi)| -2.0 * wi * ri).collect();
    q.extend(std::iter::repeat_n(0.0, soft_rows));
    let rows = P + 2 * m;
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..m {
        for i in 0..P {
            if beta[(i, j)] != 0.0 {
                rowval.push(i);
                nzval.push(beta[(i, j)]);
            }
        }
        rowval.push(P + j);
        nzval.push(1.0);
        rowval.push(P + m + j);
        nzval.push(-1.0);
        colptr.push(rowval.len());
    }
    for i in 0..soft_rows {
        rowval.push(i);
        nzval.push(1.0);
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(rows, n, colptr, rowval, nzval);
    let mut b: Vec<f64> = (0..P).map(|i| v[i] - alpha[i]).collect();
    b.extend(u_max.iter().map(|x| x.min(NO_BOUND)));
    b.extend(u_min.iter().map(|x| -(x.max(-NO_BOUND))));
    let cones = [
        SupportedConeT::ZeroConeT(P),
        SupportedConeT::NonnegativeConeT(2 * m),
    ];
    let Ok(settings) = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        .build()
    else {
        return false;
    };
    let Ok(mut solver) = DefaultSolver::new(&hess, &q, &a, &b, &cones, settings) else {
        return false;
    };
    solver.solve();
    let x = &solver.solution.x;
    if !matches!(solver.solution.status, SolverStatus::Solved) || x.len() != n {
        return false;
    }
    for j in 0..m {
        u[j] = x[j].clamp(u_min[j], u_max[j]);
    }
    true
}
