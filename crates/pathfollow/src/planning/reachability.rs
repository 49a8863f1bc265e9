//! TOPP-RA's two passes (Pham & Pham 2018): controllable sets backward from the end
//! condition, then the greedy forward pass; and for a closed path, both repeated over
//! laps until they repeat.

use super::constraints::{Ends, Limits, LinearConstraint};
use super::error::{Bound, PlanError};
use super::joint_path::JointPath;
use super::rows::Canonical;
use super::speed::PathSpeed;
use super::stage::{Conflict, Interval, Stage};

/// How far (relative, in ṡ²) a given start or end speed may exceed what the limits allow
/// and still be taken as that limit (it is then clamped to it): rounding in the caller's
/// own computation of a limiting speed, not a request to break it.
pub const SPEED_TOLERANCE: f64 = 1e-9;

/// The most laps the periodic iteration runs (each way) before giving up. The tests'
/// closed paths settle in 2 backward and 1–4 forward laps (see the module docs).
const MAX_LAPS: usize = 64;

/// The relative change of K_0 (or x_0) from one periodic lap to the next that counts as
/// rounding: far below the forward pass's margin of 10⁻¹², far above the few ulps by
/// which a lap whose sets all follow from the next ones (no limit fixes any K_i alone)
/// can wander.
const LAP_ROUNDING: f64 = 1e-13;

/// The time-optimal speed profile along `path` within `limits` and the extra linear
/// constraints `linear`, with the boundary conditions `ends` (see the module docs for the
/// method).
///
/// # Errors
///
/// The first problem found: [`Limits::validate`], [`LinearConstraint::validate`] (the row
/// named) and [`Ends::validate`] errors for bad input, [`JointPath::check_closed`] for a
/// periodic path whose ends differ; [`PlanError::Infeasible`] (naming the grid point, its
/// s and the conflicting limits) when no speed ≥ 0 passes some grid point,
/// [`PlanError::StartUnreachable`], [`PlanError::Unbounded`] when nothing bounds the
/// speed, [`PlanError::NotConverged`] (periodic), [`PlanError::Numerical`].
pub fn plan(
    path: &JointPath,
    limits: &Limits,
    linear: &[LinearConstraint],
    ends: Ends,
) -> Result<PathSpeed, PlanError> {
    limits.validate(path.joints(), path.len())?;
    for (row, constraint) in linear.iter().enumerate() {
        constraint.validate(row, path.len())?;
    }
    ends.validate()?;
    if matches!(ends, Ends::Periodic) {
        path.check_closed()?;
    }
    let canon = Canonical::new(path, limits, linear);
    let passes = Passes::new(&canon);
    match ends {
        Ends::Rest => passes.open(0.0, 0.0),
        Ends::Given { start, end } => passes.open(start, end),
        Ends::Periodic => passes.periodic(),
    }
}

/// The work arrays of the passes over one problem.
struct Passes<'a> {
    canon: &'a Canonical<'a>,
    stage: Stage,
    /// K_i, the controllable set of each grid point.
    sets: Vec<Interval>,
    x: Vec<f64>,
    u: Vec<f64>,
}

impl<'a> Passes<'a> {
    fn new(canon: &'a Canonical<'a>) -> Self {
        let points = canon.points();
        Self {
            canon,
            stage: Stage::new(),
            sets: vec![Interval { lo: 0.0, hi: 0.0 }; points],
            x: vec![0.0; points],
            u: vec![0.0; points - 1],
        }
    }

    fn last(&self) -> usize {
        self.canon.points() - 1
    }

    /// Open path: K_N = {end²}, backward, then forward from start².
    fn open(mut self, start: f64, end: f64) -> Result<PathSpeed, PlanError> {
        let last = self.last();
        self.sets[last] = self.end_set(end * end)?;
        self.backward()?;
        let x0 = self.start_point(start)?;
        self.forward(x0)?;
        Ok(self.finish(false, (1, 1)))
    }

    /// The end set {x_N} checked against the cap at s_N (clamped within
    /// [`SPEED_TOLERANCE`]).
    fn end_set(&self, x: f64) -> Result<Interval, PlanError> {
        let last = self.last();
        let x = match self.canon.cap(last) {
            Some((cap, bound)) if x > cap => {
                if x > cap * (1.0 + SPEED_TOLERANCE) {
                    return Err(self.infeasible(
                        last,
                        Conflict {
                            bound,
                            against: Some(Bound::EndSpeed),
                        },
                    ));
                }
                cap
            }
            _ => x,
        };
        Ok(Interval { lo: x, hi: x })
    }

    /// start² if K_0 holds it (within [`SPEED_TOLERANCE`], then clamped into it, narrowed
    /// as every target of the forward pass).
    fn start_point(&self, start: f64) -> Result<f64, PlanError> {
        let k = self.sets[0].narrowed();
        let x = start * start;
        let tolerance = SPEED_TOLERANCE * k.hi.max(x);
        if x < k.lo - tolerance || x > k.hi + tolerance {
            return Err(PlanError::StartUnreachable {
                speed: start,
                s: self.canon.grid()[0],
                lowest: k.lo.sqrt(),
                highest: k.hi.sqrt(),
            });
        }
        Ok(x.clamp(k.lo, k.hi))
    }

    /// K_i for i = N−1 … 0 from K_N: the one-step set of each stage (TOPP-RA's
    /// controllable sets).
    fn backward(&mut self) -> Result<(), PlanError> {
        for i in (0..self.last()).rev() {
            let set = self
                .stage
                .load(self.canon, i, self.sets[i + 1])
                .and_then(|()| self.stage.controllable())
                .map_err(|c| self.infeasible(i, c))?;
            self.sets[i] = set;
        }
        Ok(())
    }

    /// The greedy forward pass from x_0: x_(i+1) the largest the stage allows within
    /// K_(i+1) (narrowed by the stage's margin), u_i = (x_(i+1) − x_i) / (2Δ_i).
    fn forward(&mut self, x0: f64) -> Result<(), PlanError> {
        if !x0.is_finite() {
            return Err(self.unbounded(0));
        }
        self.x[0] = x0;
        for i in 0..self.last() {
            self.stage
                .load(self.canon, i, self.sets[i + 1].narrowed())
                .map_err(|c| self.infeasible(i, c))?;
            let x = self.x[i];
            let y = self.stage.greedy(x);
            if !y.is_finite() {
                return Err(self.unbounded(i + 1));
            }
            let u = (y - x) / (2.0 * self.stage.delta());
            if !u.is_finite() {
                return Err(PlanError::Numerical {
                    index: i,
                    s: self.canon.grid()[i],
                });
            }
            self.x[i + 1] = y;
            self.u[i] = u;
        }
        Ok(())
    }

    /// Closed path: backward laps with K_N := K_0 until K_0 repeats, then forward laps
    /// with x_0 := x_N until x_N = x_0.
    fn periodic(mut self) -> Result<PathSpeed, PlanError> {
        let last = self.last();
        let cap = self.canon.cap(last).map_or(f64::INFINITY, |(c, _)| c);
        let closing = |k: Interval| Interval {
            lo: k.lo.min(cap),
            hi: k.hi.min(cap),
        };
        self.sets[last] = Interval { lo: 0.0, hi: cap };
        let mut backward_laps = 0;
        let mut previous: Option<Interval> = None;
        loop {
            self.backward()?;
            backward_laps += 1;
            let k0 = self.sets[0];
            let change = previous.map_or(f64::INFINITY, |p| {
                relative_change(p.hi, k0.hi).max(relative_change(p.lo, k0.lo))
            });
            // Bit for bit once a limit alone fixes some K_i; to rounding otherwise (a
            // lap whose sets all follow from the next ones by rounded arithmetic).
            if change <= LAP_ROUNDING {
                // x_N = x_0 exactly: the same set at both ends for the forward pass.
                self.sets[last] = closing(k0);
                break;
            }
            if backward_laps == MAX_LAPS {
                return Err(PlanError::NotConverged {
                    laps: backward_laps,
                    change,
                });
            }
            previous = Some(k0);
            // x_N = x_0: the end set is K_0 (within the cap at s_N ≡ s_0).
            self.sets[last] = closing(k0);
        }
        let start = self.sets[0].narrowed();
        let mut x0 = start.hi;
        let mut forward_laps = 0;
        // The previous lap's start and end, for the secant step.
        let mut previous: Option<(f64, f64)> = None;
        loop {
            self.forward(x0)?;
            forward_laps += 1;
            let x_end = self.x[last];
            if x_end == x0 {
                break;
            }
            let change = relative_change(x0, x_end);
            if change <= LAP_ROUNDING {
                self.close(x0);
                break;
            }
            if forward_laps == MAX_LAPS {
                return Err(PlanError::NotConverged {
                    laps: forward_laps,
                    change,
                });
            }
            // The lap map G: x_0 ↦ x_N is piecewise affine (each greedy step is affine in
            // x until it is clipped). Plain laps x_0 := G(x_0) descend to its largest
            // fixed point, in one lap once they reach some K_i's top, but only
            // geometrically where no limit clips them (a loop of constant curvature whose
            // acceleration limit binds all round). From the third lap on, the fixed point
            // of the secant through the last two laps is taken instead: exact on an
            // affine piece.
            let next = match previous {
                Some((xp, gp)) if forward_laps >= 2 && xp != x0 => {
                    let slope = (x_end - gp) / (x0 - xp);
                    let secant = x0 + (x_end - x0) / (1.0 - slope);
                    if slope < 1.0 && secant.is_finite() {
                        secant
                    } else {
                        x_end
                    }
                }
                _ => x_end,
            };
            previous = Some((x0, x_end));
            // Within K_0 (narrowed): a valid start for the next lap.
            x0 = next.clamp(start.lo, start.hi);
        }
        Ok(self.finish(true, (backward_laps, forward_laps)))
    }

    /// Closes a lap that ends within [`LAP_ROUNDING`] of its start x_0: the difference
    /// δ = x_0 − x_N is spread over the lap, x_i += δ (s_i − s_0)/L, so that x_N = x_0
    /// exactly while each u_i changes by δ/(2L) only (adjusting the last segment alone
    /// would change its u by δ/(2Δ)).
    fn close(&mut self, x0: f64) {
        let grid = self.canon.grid();
        let last = self.last();
        let (first, length) = (grid[0], grid[last] - grid[0]);
        let delta = x0 - self.x[last];
        for (x, &s) in self.x.iter_mut().zip(grid).take(last).skip(1) {
            *x = (*x + delta * ((s - first) / length)).max(0.0);
        }
        self.x[last] = x0;
        for ((u, x), s) in self.u.iter_mut().zip(self.x.windows(2)).zip(grid.windows(2)) {
            *u = (x[1] - x[0]) / (2.0 * (s[1] - s[0]));
        }
    }

    fn finish(self, periodic: bool, laps: (usize, usize)) -> PathSpeed {
        PathSpeed::new(self.canon.grid().to_vec(), self.x, self.u, periodic, laps)
    }

    fn infeasible(&self, index: usize, conflict: Conflict) -> PlanError {
        PlanError::Infeasible {
            index,
            s: self.canon.grid()[index],
            bound: conflict.bound,
            against: conflict.against,
        }
    }

    fn unbounded(&self, index: usize) -> PlanError {
        PlanError::Unbounded {
            index,
            s: self.canon.grid()[index],
        }
    }
}

/// |a − b| / max(|a|, |b|); 0 when equal (infinities included), ∞ for a NaN.
fn relative_change(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let change = (a - b).abs() / a.abs().max(b.abs());
    if change.is_nan() { f64::INFINITY } else { change }
}
