//! Inverse kinematics along a path, and the check that a path is feasible for an arm:
//! at every point the output Jacobian J keeps a smallest singular value clear of zero
//! (Remark 4.2.7), every linear actuator keeps clear of its stroke ends, and every joint
//! of its limits.
//!
//! The solver is Newton's method on the square system [h(q) − y; W q − c] = 0, where
//! the rows W q = c fix the redundancy (N > P, e.g. the angle with the ground of the
//! CPM's tool point), warm-started from the previous point of the path.

use nalgebra::{DMatrix, DVector};

use super::arm::{ArmModel, ArmWorkspace};
use super::cpm::{CpmArm, CpmOutput};
use super::{KinematicsTerms, MechanicalModel, SystemError};

/// A linear equation Σ wᵢ qᵢ = c added to the output equations.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearConstraint {
    /// Weights w (length N).
    pub weights: Vec<f64>,
    /// Right-hand side c.
    pub value: f64,
}

/// How the CPM's redundancy is fixed when P = 3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CpmRedundancy {
    /// The output is square (P = 4): nothing to fix.
    None,
    /// The angle with the ground q₂ + q₃ + q₄ = ψ.
    GroundAngle(f64),
    /// The wrist joint q₄ = value.
    WristJoint(f64),
}

/// Newton options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Residual norm at which the solution is accepted.
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Largest joint step per iteration (rad or m), for robustness far from the root.
    pub max_step: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            tolerance: 1e-12,
            max_iterations: 50,
            max_step: 0.3,
        }
    }
}

/// The feasibility measures at one path point.
#[derive(Debug, Clone, PartialEq)]
pub struct IkPoint {
    /// The joint solution.
    pub q: Vec<f64>,
    /// Smallest singular value of the output Jacobian J(q) (P×N).
    pub sigma_min: f64,
    /// For each joint with a linear actuator, min(d, d_max − d) (m); `None` otherwise.
    pub stroke_margins: Vec<Option<f64>>,
    /// min(q − q_min, q_max − q) per joint.
    pub joint_margins: Vec<f64>,
    /// Newton iterations used.
    pub iterations: usize,
}

/// The feasibility of a whole path: every point, and the worst of each measure with
/// the index of the point where it occurs.
#[derive(Debug, Clone, PartialEq)]
pub struct PathIkReport {
    /// Per point.
    pub points: Vec<IkPoint>,
    /// Smallest σ_min(J) and its point.
    pub min_sigma: (f64, usize),
    /// Smallest stroke margin (m) and its point (∞ without linear actuators).
    pub min_stroke_margin: (f64, usize),
    /// Smallest joint-limit margin and its point.
    pub min_joint_margin: (f64, usize),
}

/// Solves h(q) = target together with `constraints` by Newton from the initial `q`
/// (overwritten with the solution). Returns the iterations used.
pub fn solve_ik(
    model: &ArmModel,
    ws: &mut ArmWorkspace,
    target: &[f64],
    constraints: &[LinearConstraint],
    q: &mut [f64],
    options: &IkOptions,
) -> Result<usize, String> {
    let (n, p) = (model.dof(), model.output_dim());
    let rows = p + constraints.len();
    let zeros = vec![0.0; n];
    let mut kin = KinematicsTerms::zeros(p, n);
    let mut jac = DMatrix::zeros(rows, n);
    let mut res = DVector::zeros(rows);
    for it in 0..=options.max_iterations {
        model
            .kinematics_terms(ws, q, &zeros, &mut kin)
            .map_err(|e| e.to_string())?;
        model.output_error(kin.y.as_slice(), target, &mut res.as_mut_slice()[..p]);
        for r in 0..p {
            for c in 0..n {
                jac[(r, c)] = kin.jacobian[(r, c)];
            }
        }
        for (k, lc) in constraints.iter().enumerate() {
            let mut s = -lc.value;
            for c in 0..n {
                s += lc.weights[c] * q[c];
                jac[(p + k, c)] = lc.weights[c];
            }
            res[p + k] = s;
        }
        if res.norm() <= options.tolerance {
            return Ok(it);
        }
        if it == options.max_iterations {
            break;
        }
        let step = jac
            .clone()
            .svd(true, true)
            .solve(&res, 1e-14)
            .map_err(|e| e.to_string())?;
        let scale = (options.max_step / step.amax()).min(1.0);
        for c in 0..n {
            q[c] -= scale * step[c];
        }
    }
    Err(format!(
        "no convergence in {} iterations (residual {:e})",
        options.max_iterations,
        res.norm()
    ))
}

/// A start configuration: `model`'s output at `target` by [`solve_ik`] from `guess`
/// (minimum-norm Newton steps, so the redundant joints stay near the guess), with no
/// further constraint. The caller checks the joint limits.
pub fn start_configuration(model: &ArmModel, target: &[f64], guess: &[f64]) -> Result<Vec<f64>, SystemError> {
    let mut ws = model.workspace();
    let mut q = guess.to_vec();
    solve_ik(model, &mut ws, target, &[], &mut q, &IkOptions::default()).map_err(|reason| {
        SystemError::InverseKinematics {
            index: 0,
            target: target.to_vec(),
            reason,
        }
    })?;
    Ok(q)
}

/// The feasibility measures of `model` at configuration q.
pub fn measure_point(
    model: &ArmModel,
    ws: &mut ArmWorkspace,
    q: &[f64],
    iterations: usize,
) -> Result<IkPoint, SystemError> {
    let (n, p) = (model.dof(), model.output_dim());
    let mut kin = KinematicsTerms::zeros(p, n);
    model.kinematics_terms(ws, q, &vec![0.0; n], &mut kin)?;
    let sigma_min = kin.jacobian.singular_values().min();
    let stroke_margins = model
        .transmissions()
        .iter()
        .enumerate()
        .map(|(i, t)| t.geometry().map(|g| g.stroke_margin(q[i])))
        .collect();
    let mut joint_margins = vec![0.0; n];
    model.limits().joint_margins(q, &mut joint_margins);
    Ok(IkPoint {
        q: q.to_vec(),
        sigma_min,
        stroke_margins,
        joint_margins,
        iterations,
    })
}

/// Solves the inverse kinematics at every point of a path, warm-started from `q_start`
/// for the first point and from the previous solution afterwards, and measures each.
pub fn check_path<P: AsRef<[f64]>>(
    model: &ArmModel,
    points: &[P],
    constraints: &[LinearConstraint],
    q_start: &[f64],
    options: &IkOptions,
) -> Result<PathIkReport, SystemError> {
    let n = model.dof();
    SystemError::check_dim("q_start", n, q_start.len())?;
    SystemError::check_finite("q_start", q_start)?;
    for lc in constraints {
        SystemError::check_dim("constraint weights", n, lc.weights.len())?;
    }
    let mut ws = model.workspace();
    let mut q = q_start.to_vec();
    let mut out = Vec::with_capacity(points.len());
    for (index, pt) in points.iter().enumerate() {
        let target = pt.as_ref();
        SystemError::check_dim("path point", model.output_dim(), target.len())?;
        SystemError::check_finite("path point", target)?;
        let iterations =
            solve_ik(model, &mut ws, target, constraints, &mut q, options).map_err(|reason| {
                SystemError::InverseKinematics {
                    index,
                    target: target.to_vec(),
                    reason,
                }
            })?;
        out.push(measure_point(model, &mut ws, &q, iterations)?);
    }
    let worst = |f: &dyn Fn(&IkPoint) -> f64| {
        out.iter()
            .enumerate()
            .map(|(i, p)| (f(p), i))
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a })
    };
    let min_sigma = worst(&|p| p.sigma_min);
    let min_stroke_margin = worst(&|p| {
        p.stroke_margins
            .iter()
            .flatten()
            .fold(f64::INFINITY, |a, &b| a.min(b))
    });
    let min_joint_margin = worst(&|p| p.joint_margins.iter().fold(f64::INFINITY, |a, &b| a.min(b)));
    Ok(PathIkReport {
        points: out,
        min_sigma,
        min_stroke_margin,
        min_joint_margin,
    })
}

impl CpmArm {
    /// The IK check of a path for the CPM-like arm: points are wrist poses
    /// (x, y, z, ψ) for [`CpmOutput::WristPose`] or tool points (x, y, z) for
    /// [`CpmOutput::ToolPoint`] with the redundancy fixed by `redundancy`. The first
    /// point is solved in closed form (elbow up), the rest by warm-started Newton.
    pub fn check_path<P: AsRef<[f64]>>(
        &self,
        points: &[P],
        redundancy: CpmRedundancy,
    ) -> Result<PathIkReport, SystemError> {
        let first = points
            .first()
            .map(|p| p.as_ref())
            .ok_or_else(|| SystemError::InvalidParameter {
                name: "points".into(),
                value: 0.0,
                reason: "the path has no points".into(),
            })?;
        SystemError::check_dim("path point", self.output_dim(), first.len())?;
        let xyz = [first[0], first[1], first[2]];
        let (start, constraints) = match (self.output_choice(), redundancy) {
            (CpmOutput::WristPose, CpmRedundancy::None) => (self.pose_ik(&xyz, first[3], true), vec![]),
            (CpmOutput::ToolPoint, CpmRedundancy::GroundAngle(psi)) => (
                self.tool_ik_ground_angle(&xyz, psi, true),
                vec![LinearConstraint {
                    weights: vec![0.0, 1.0, 1.0, 1.0],
                    value: psi,
                }],
            ),
            (CpmOutput::ToolPoint, CpmRedundancy::WristJoint(q4)) => (
                self.tool_ik_wrist_joint(&xyz, q4, true),
                vec![LinearConstraint {
                    weights: vec![0.0, 0.0, 0.0, 1.0],
                    value: q4,
                }],
            ),
            (output, r) => {
                return Err(SystemError::InvalidParameter {
                    name: "redundancy".into(),
                    value: f64::NAN,
                    reason: format!("{r:?} does not fit the output {output:?}"),
                });
            }
        };
        let start = start.ok_or_else(|| SystemError::InverseKinematics {
            index: 0,
            target: first.to_vec(),
            reason: "out of reach of the closed-form solution".into(),
        })?;
        check_path(self.model(), points, &constraints, &start, &IkOptions::default())
    }
}
