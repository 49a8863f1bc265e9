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
//! Each stage's solver is built once, on its first use, with a fixed sparsity pattern (β
//! stored dense, its zeros included) and from then on updated in place
//! ([`DefaultSolver::update_data`]): no per-step set-up or symbolic factorization. Clarabel
//! keeps the equilibration of the data it was built with. One allocation per solve remains
//! inside Clarabel (its internal timers re-create an entry each solve and cannot be
//! switched off), and a stage's first use allocates its solver; the closed form (4.19)
//! allocates nothing.

use std::fmt;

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

/// The constrained resolution: W, the input bounds and the three stages' solvers with
/// the buffers of their data, kept between steps. The solvers are a cache: a clone starts
/// without them (they are rebuilt on first use) and equality compares W and the bounds.
pub struct ConstrainedQp {
    w: Vec<f64>,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
    /// The bounds of the current step, frozen inputs pinned at 0.
    lo: Vec<f64>,
    hi: Vec<f64>,
    stages: [Option<Stage>; 3],
}

impl ConstrainedQp {
    /// W = 1/`w_inv` and the bounds `u_min`, `u_max`.
    pub fn new(w_inv: &[f64], u_min: &[f64], u_max: &[f64]) -> Self {
        ConstrainedQp {
            w: w_inv.iter().map(|x| 1.0 / x).collect(),
            u_min: u_min.to_vec(),
            u_max: u_max.to_vec(),
            lo: u_min.to_vec(),
            hi: u_max.to_vec(),
            stages: Default::default(),
        }
    }
}

impl Clone for ConstrainedQp {
    fn clone(&self) -> Self {
        ConstrainedQp {
            stages: Default::default(),
            w: self.w.clone(),
            u_min: self.u_min.clone(),
            u_max: self.u_max.clone(),
            lo: self.lo.clone(),
            hi: self.hi.clone(),
        }
    }
}

impl PartialEq for ConstrainedQp {
    fn eq(&self, other: &Self) -> bool {
        (&self.w, &self.u_min, &self.u_max) == (&other.w, &other.u_min, &other.u_max)
    }
}

impl fmt::Debug for ConstrainedQp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let built: Vec<bool> = self.stages.iter().map(Option::is_some).collect();
        f.debug_struct("ConstrainedQp")
            .field("w", &self.w)
            .field("u_min", &self.u_min)
            .field("u_max", &self.u_max)
            .field("built", &built)
            .finish()
    }
}

/// One stage's solver, its dimensions and the data in the solver's layout.
struct Stage {
    solver: DefaultSolver<f64>,
    /// (P, m): rows of β and inputs.
    dims: (usize, usize),
    hess: Vec<f64>,
    q: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl ConstrainedQp {
    /// Solves the constrained (4.17) for u (written into `u`), in up to three stages: the
    /// exact problem (all rows hard); if the bounds make it infeasible, the transversal rows
    /// hard and the tangential row soft; if still infeasible, every row soft. Inputs marked
    /// `frozen` are held at 0.
    pub fn solve<const P: usize>(
        &mut self,
        beta: &DMatrix<f64>,
        alpha: &Vector<P>,
        v: &Vector<P>,
        r: &[f64],
        frozen: &[bool],
        u: &mut [f64],
    ) -> ConstrainedOutcome {
        let pin = |b: &[f64], out: &mut Vec<f64>| {
            out.clear();
            out.extend(b.iter().zip(frozen).map(|(x, f)| if *f { 0.0 } else { *x }));
        };
        pin(&self.u_min, &mut self.lo);
        pin(&self.u_max, &mut self.hi);
        let outcomes = [
            ConstrainedOutcome::default(),
            ConstrainedOutcome {
                tangential_relaxed: true,
                ..Default::default()
            },
            ConstrainedOutcome {
                tangential_relaxed: true,
                path_relaxed: true,
                failed: false,
            },
        ];
        let rhs = v - alpha;
        // Stage k relaxes the first soft_rows rows: none, the tangential one, all P.
        for (k, outcome) in outcomes.into_iter().enumerate() {
            let soft_rows = [0, 1, P][k];
            let ConstrainedQp {
                stages, w, lo, hi, ..
            } = &mut *self;
            let data = StageData {
                beta,
                rhs: &rhs,
                r,
                w,
                lo,
                hi,
                soft_rows,
            };
            if stage(&mut stages[k], &data, u) {
                return outcome;
            }
        }
        for j in 0..r.len() {
            u[j] = r[j].clamp(self.lo[j], self.hi[j]);
        }
        ConstrainedOutcome {
            failed: true,
            ..Default::default()
        }
    }
}

/// What one stage's QP is made of.
struct StageData<'a, const P: usize> {
    beta: &'a DMatrix<f64>,
    rhs: &'a Vector<P>,
    r: &'a [f64],
    w: &'a [f64],
    lo: &'a [f64],
    hi: &'a [f64],
    soft_rows: usize,
}

impl<const P: usize> StageData<'_, P> {
    /// Writes the stage's data in the solver's layout: the diagonal Hessian, q, the
    /// nonzeros of A column by column (β dense, then the two bound rows of each input,
    /// then one entry per slack) and b.
    fn write(&self, hess: &mut Vec<f64>, q: &mut Vec<f64>, a: &mut Vec<f64>, b: &mut Vec<f64>) {
        let m = self.r.len();
        // Slacks are accelerations and u is in input units: convert by the mean W and the
        // mean squared row norm of β (input² per acceleration²).
        let w_mean = self.w.iter().sum::<f64>() / m as f64;
        let beta2 = self.beta.iter().map(|b| b * b).sum::<f64>() / P as f64;
        let scale = if beta2 > 0.0 { w_mean / beta2 } else { w_mean };
        hess.clear();
        hess.extend(self.w.iter().map(|wi| 2.0 * wi));
        hess.extend((0..self.soft_rows).map(|i| {
            let weight = if i == 0 { TANGENTIAL_WEIGHT } else { PATH_WEIGHT };
            2.0 * weight * scale
        }));
        q.clear();
        q.extend(self.r.iter().zip(self.w).map(|(ri, wi)| -2.0 * wi * ri));
        q.extend(std::iter::repeat_n(0.0, self.soft_rows));
        a.clear();
        for j in 0..m {
            a.extend((0..P).map(|i| self.beta[(i, j)]));
            a.extend([1.0, -1.0]);
        }
        a.extend(std::iter::repeat_n(1.0, self.soft_rows));
        b.clear();
        b.extend(self.rhs.iter().copied());
        b.extend(self.hi.iter().map(|x| x.min(NO_BOUND)));
        b.extend(self.lo.iter().map(|x| -(x.max(-NO_BOUND))));
    }

    /// The solver for this stage, built with the data in `hess`, `q`, `a`, `b`.
    fn build(&self, hess: &[f64], q: &[f64], a: &[f64], b: &[f64]) -> Option<DefaultSolver<f64>> {
        let m = self.r.len();
        let n = m + self.soft_rows;
        let h = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), hess.to_vec());
        let (mut colptr, mut rowval) = (vec![0usize], Vec::new());
        for j in 0..m {
            rowval.extend(0..P);
            rowval.extend([P + j, P + m + j]);
            colptr.push(rowval.len());
        }
        for i in 0..self.soft_rows {
            rowval.push(i);
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(P + 2 * m, n, colptr, rowval, a.to_vec());
        let cones = [
            SupportedConeT::ZeroConeT(P),
            SupportedConeT::NonnegativeConeT(2 * m),
        ];
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(100)
            // Both keep the problem's layout fixed, which in-place updates need.
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .build()
            .ok()?;
        DefaultSolver::new(&h, q, &a, b, &cones, settings).ok()
    }
}

/// One QP: the first `soft_rows` rows of βu = v − α get slacks (tangential first, then
/// transversal), the rest are hard. Returns false when infeasible or unsolved.
fn stage<const P: usize>(slot: &mut Option<Stage>, data: &StageData<'_, P>, u: &mut [f64]) -> bool {
    let m = data.r.len();
    let dims = (P, m);
    if slot.as_ref().is_some_and(|s| s.dims != dims) {
        *slot = None;
    }
    let st = match slot {
        Some(st) => {
            data.write(&mut st.hess, &mut st.q, &mut st.a, &mut st.b);
            if st.solver.update_data(&st.hess, &st.q, &st.a, &st.b).is_err() {
                return false;
            }
            st
        }
        None => {
            let (mut hess, mut q, mut a, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            data.write(&mut hess, &mut q, &mut a, &mut b);
            let Some(solver) = data.build(&hess, &q, &a, &b) else {
                return false;
            };
            slot.insert(Stage {
                solver,
                dims,
                hess,
                q,
                a,
                b,
            })
        }
    };
    st.solver.solve();
    let x = &st.solver.solution.x;
    if !matches!(st.solver.solution.status, SolverStatus::Solved) || x.len() != m + data.soft_rows {
        return false;
    }
    for j in 0..m {
        u[j] = x[j].clamp(data.lo[j], data.hi[j]);
    }
    true
}
