//! Time-optimal speed profiles along a sampled joint path: v(s) = ṡ(s), the fastest
//! speed within joint velocity and acceleration limits, general linear constraints such
//! as torque bounds, a tool speed cap and an optional constant process speed — the speed
//! reference η2_ref(s) of the tangential loop.
//!
//! The method is TOPP-RA, time-optimal path parameterization by reachability analysis
//! (H. Pham, Q.-C. Pham, "A new approach to time-optimal path parameterization based on
//! reachability analysis", IEEE Trans. Robotics 34(3), 2018; the Python package
//! `toppra`).
//!
//! # The problem
//!
//! A path q(s) with arclength s is sampled on a grid s_0 < … < s_N with q'(s_i) and
//! q''(s_i) ([`JointPath`]). Along it q̇ = q' ṡ and q̈ = q' s̈ + q'' ṡ². In the variables
//! of the paper, x = ṡ² and u = s̈ (so dx/ds = 2u), every limit is linear:
//!
//! ```text
//! x ≤ (v_j / |q'_j|)²                         joint velocity (the maximum velocity curve)
//! −a_j ≤ q'_j u + q''_j x ≤ a_j               joint acceleration
//! lower ≤ a u + b x + c ≤ upper               any linear row, e.g. torque (LinearConstraint)
//! x ≤ cap²                                    tool speed cap, process speed (ṡ is the tool speed)
//! ```
//!
//! which is the paper's canonical form a_i u + b_i x + c_i ∈ C_i, x ∈ X_i, at each grid
//! point. The time to traverse is ∫ ds/ṡ; it is least for the pointwise largest feasible
//! x(s).
//!
//! # Discretization
//!
//! u is constant on each segment, so x is linear in s there,
//!
//! ```text
//! x_(i+1) = x_i + 2 Δ_i u_i,        Δ_i = s_(i+1) − s_i,
//! ```
//!
//! the paper's discrete dynamics, and the traversal time Σ 2Δ_i / (√x_i + √x_(i+1)) is
//! exact for it. The constraints are imposed at the grid points by TOPP-RA's
//! first-order *interpolation* scheme (toppra's default for acceleration limits): u_i
//! meets the rows of s_i with x_i and the rows of s_(i+1) with x_(i+1), so every limit
//! holds at every grid point on both sides of it, for the segment arriving and the one
//! leaving (see `stage.rs`). Between grid points the limits hold to the grid's
//! resolution (to first order in Δ in general, exactly where q' and q'' are constant, as
//! on a straight line), and the traversal time tends to the continuous optimum from
//! above (to second order on a straight line: the tests measure it).
//!
//! # The passes
//!
//! 1. **Backward** (the paper's controllable sets): K_N is the end condition; for i =
//!    N−1 … 0, K_i is the set of x_i from which some u_i meets stage i's constraints with
//!    x_i + 2Δ_i u_i ∈ K_(i+1) — the one-step set, a 2-variable LP solved exactly per
//!    stage (`stage.rs`: Newton's method on the piecewise-linear slack, no LP solver).
//!    An empty K_i is [`PlanError::Infeasible`] at grid point i, naming the limits.
//! 2. **Forward** (the paper's greedy pass): from x_0, the largest u_i whose x_(i+1)
//!    lies in K_(i+1). The paper proves this time-optimal for the discretized problem
//!    under a condition on the constraints, and it is asymptotically optimal as the grid
//!    is refined in general (I. Spasojevic, V. Murali, S. Karaman, "Asymptotic
//!    optimality of a time optimal path parametrization algorithm", IEEE Control Systems
//!    Letters 3(4), 2019). It is not always pointwise largest: near a joint's velocity
//!    reversal (q'_j ≈ 0) the largest x_(i+1) can *fall* as x_i rises (the step's slope
//!    1 − 2Δβ/α in x_i is negative), so a profile a hair slower upstream can be a hair
//!    faster there (seen against `toppra`: 3·10⁻⁷ m/s at a few grid points).
//!
//! O(N · rows) time (each stage's LP is solved in a few passes over its rows), and
//! allocation only for the result and a few work arrays of N + 1 entries.
//!
//! # Boundary conditions ([`Ends`])
//!
//! * [`Ends::Rest`]: K_N = {0}, x_0 = 0.
//! * [`Ends::Given`]: K_N = {end²}, x_0 = start² (which must be in K_0).
//! * [`Ends::Periodic`], a closed path in steady state (the grid's last point repeats
//!   the first, [`JointPath::check_closed`]): the fastest profile with x_0 = x_N.
//!   - *Backward laps*: the backward pass is repeated with K_N := K_0 ∩ [0, cap_N]
//!     (K_N = [0, cap_N] on the first lap). Each lap's sets lie inside the last's (a
//!     smaller next set gives a smaller one-step set), so they decrease to the sets from
//!     which the loop can be driven forever. Wherever braking is possible the tops of
//!     the K_i rise going backward until a limit alone fixes one (the maximum velocity
//!     curve, a speed cap, a bend's acceleration-limited speed); from there on a lap no
//!     longer depends on the lap before, so the second lap repeats the first bit for bit
//!     (to rounding, 10⁻¹³, if no limit fixes any K_i alone).
//!   - *Forward laps*: the forward pass from the top of K_0, then from x_0 := x_N of the
//!     previous lap. The lap map G: x_0 ↦ x_N is piecewise affine (and nondecreasing but
//!     for the reversals above); plain
//!     laps descend to its largest fixed point, exactly as soon as a lap reaches the top
//!     of some K_i (the greedy step is clipped to it exactly, so the rest of the lap
//!     repeats bit for bit), which on the random closed paths of the tests takes 1–2
//!     laps. Where nothing clips them (a loop of constant curvature whose acceleration
//!     limit binds all round) plain laps would only converge geometrically, by e^(−2κL)
//!     a lap; from the third lap on the start is the fixed point of the secant through
//!     the last two laps, exact on an affine piece of G, which gets there in 3–4 laps.
//!     A lap that ends within 10⁻¹³ of its start is closed exactly by spreading the
//!     difference over the lap (u changes by that over 2L).
//!
//!   The result does not depend on where the grid starts (the tests rotate it), and
//!   [`PathSpeed::laps`] tells how many laps each pass took; [`PlanError::NotConverged`]
//!   is reported rather than a profile that is not periodic (seen only with absurdly
//!   uneven limits, such as accelerations of 10⁻³⁰⁰ next to 1).
//!
//! # Example
//!
//! ```
//! use pathfollow::planning::{Ends, JointPath, Limits, plan};
//!
//! // One joint along q = s over 1 m: at most 0.5 m/s and 1 m/s².
//! let s: Vec<f64> = (0..=1000).map(|i| i as f64 / 1000.0).collect();
//! let q: Vec<[f64; 1]> = s.iter().map(|&s| [s]).collect();
//! let path = JointPath::from_positions(&s, &q)?;
//! let speed = plan(&path, &Limits::new(vec![0.5], vec![1.0]), &[], Ends::Rest)?;
//! // L/v + v/a = 2.5 s.
//! assert!((speed.traversal_time() - 2.5).abs() < 1e-6);
//! let (v, _dv_ds) = speed.at(0.5);
//! assert!((v - 0.5).abs() < 1e-9);
//! # Ok::<(), pathfollow::planning::PlanError>(())
//! ```

pub mod constraints;
pub mod error;
pub mod joint_path;
pub mod reachability;
pub mod recheck;
mod rows;
pub mod sampled_joints;
pub mod speed;
mod stage;

pub use constraints::{Ends, Limits, LinearConstraint};
pub use error::{Bound, PlanError};
pub use joint_path::JointPath;
pub use reachability::{SPEED_TOLERANCE, plan};
pub use recheck::{Smoothed, row_use, smoothed_within_limits};
pub use sampled_joints::SampledJointPath;
pub use speed::PathSpeed;
