//! `[simulation.initial]` → the initial model state: given joints, a start near the path
//! by inverse kinematics (the CPM's closed form, a URDF arm's Newton steps), a mobile
//! manipulator's base placed for its tool, or Chapter 3's offset from a circle.

use super::checks::{finite_all, radians_hint, sized};
use super::path::{LevelSetCircleSpec, SimPath};
use super::robot::Robot;
use super::simulation::{InitialSpec, SimulationSpec};
use crate::path::file::PathSpec;
use crate::path::file::{AnyPath, LoadedPath, PathByDimension, PathVisitor};
use crate::path::orientation_spec::PathOrientation;
use crate::path::{Curve, Vector};
use crate::source::{Issue, issue};
use crate::system::ik::start_configuration;
use crate::system::mobile::{MobileLayout, MobileSettings, base_for_tool};
use crate::system::urdf::UrdfArm;
use crate::system::{CpmArm, Limits, MechanicalModel, SystemError};

/// x(0) of `[simulation.initial]` for `robot` on `path` (`table`: the `[path]` table, for
/// Chapter 3's circle offsets).
pub(super) fn build(
    simulation: Option<&SimulationSpec>,
    table: Option<&PathSpec>,
    robot: &Robot,
    path: &SimPath,
) -> Result<Vec<f64>, Issue> {
    let initial = &super::simulation::table(simulation)?.initial;
    let loaded = path.loaded();
    match robot {
        Robot::MobileCpm(m) => mobile(
            initial,
            robot.limits(),
            m.layout(),
            m.settings(),
            Arm::Cpm(m.arm()),
            loaded,
        ),
        Robot::MobileUrdf { arm, system } => mobile(
            initial,
            robot.limits(),
            system.layout(),
            system.settings(),
            Arm::Urdf(arm),
            loaded,
        ),
        _ => fixed(initial, robot, path, table.and_then(super::path::inline_circle)),
    }
}

/// The arm whose inverse kinematics places the start.
#[derive(Clone, Copy)]
enum Arm<'a> {
    Cpm(&'a CpmArm),
    Urdf(&'a UrdfArm),
}

/// A fixed-base robot's x(0) = (q, q̇).
fn fixed(
    initial: &InitialSpec,
    robot: &Robot,
    path: &SimPath,
    circle: Option<LevelSetCircleSpec>,
) -> Result<Vec<f64>, Issue> {
    let limits = robot.limits();
    let (p, dof) = (robot.output_dim(), limits.q_min.len());
    let not_cpm = |kind: &str| {
        issue(
            "simulation.initial.kind",
            format!(
                "`{kind}` uses the CPM's closed-form inverse kinematics; give kind = \"joints\" for this robot"
            ),
        )
    };
    let (q, qd) = match initial {
        InitialSpec::Joints { q, qdot } => {
            if q.len() != dof {
                return Err(issue(
                    "simulation.initial.q",
                    format!("has {} entries, the robot has {dof} joints", q.len()),
                ));
            }
            finite_all("simulation.initial.q", q)?;
            for (i, v) in q.iter().enumerate() {
                if *v < limits.q_min[i] || *v > limits.q_max[i] {
                    return Err(issue(
                        format!("simulation.initial.q[{i}]"),
                        format!(
                            "q[{i}] = {v} is outside joint {i}'s limits [{:.4}, {:.4}]{}",
                            limits.q_min[i],
                            limits.q_max[i],
                            radians_hint(&[*v])
                        ),
                    ));
                }
            }
            let qd = qdot.clone().unwrap_or_else(|| vec![0.0; dof]);
            if qd.len() != dof {
                return Err(issue(
                    "simulation.initial.qdot",
                    format!("has {} entries, the robot has {dof} joints", qd.len()),
                ));
            }
            finite_all("simulation.initial.qdot", &qd)?;
            (q.clone(), qd)
        }
        InitialSpec::BaseNearPath { .. } | InitialSpec::Mobile { .. } => {
            return Err(issue(
                "simulation.initial.kind",
                "starts a mobile manipulator: give a [vehicle] table, or kind = \"joints\" or \"near_path\"",
            ));
        }
        InitialSpec::NearPath {
            segment,
            lambda,
            offset,
            wrist,
            guess,
        } => {
            let y = match path {
                // With corner stops a segment is a leg, a straight line of its own.
                SimPath::Stops(stops) => {
                    let leg = stops.legs.get(*segment).ok_or_else(|| {
                        issue(
                            "simulation.initial.segment",
                            format!(
                                "the path has {} legs (corner stops), got segment {segment}",
                                stops.legs.len()
                            ),
                        )
                    })?;
                    near_path_target(Some((leg, None)), 0, *lambda, offset, p)?
                }
                _ => near_path_target(
                    path.loaded().map(|l| (&l.path, l.orientation.as_ref())),
                    *segment,
                    *lambda,
                    offset,
                    p,
                )?,
            };
            let q = match robot {
                Robot::Urdf(arm) => {
                    if wrist.is_some() {
                        return Err(issue("simulation.initial.wrist", "applies to the CPM"));
                    }
                    urdf_ik(arm, &y, guess.as_deref())?
                }
                Robot::Cpm(arm) => {
                    if guess.is_some() {
                        return Err(issue(
                            "simulation.initial.guess",
                            "applies to URDF arms (the CPM's inverse kinematics is closed-form)",
                        ));
                    }
                    cpm_near_path(arm, limits, &y, *wrist)?
                }
                _ => return Err(not_cpm("near_path")),
            };
            (q, vec![0.0; dof])
        }
        InitialSpec::CircleOffset {
            lambda,
            radial,
            normal,
        } => {
            let Robot::Cpm(arm) = robot else {
                return Err(not_cpm("circle_offset"));
            };
            let (Some(circle), 4) = (circle, p) else {
                return Err(issue(
                    "simulation.initial.kind",
                    "circle_offset needs an inline circle path and the wrist_pose output (P = 4)",
                ));
            };
            finite_all("simulation.initial", &[*lambda, *radial, *normal])?;
            let (c, rad, a, b) = (circle.center, circle.radius, circle.axis1, circle.axis2);
            let (s, co) = lambda.sin_cos();
            let n = [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ];
            let mut y = [0.0; 4];
            for i in 0..3 {
                let o = radial * (co * a[i] + s * b[i]) + normal * n[i];
                y[i] = c[i] + rad * (co * a[i] + s * b[i]) + o;
            }
            y[3] = circle.psi[0];
            let q = arm.pose_ik(&[y[0], y[1], y[2]], y[3], true).ok_or_else(|| {
                issue(
                    "simulation.initial",
                    format!("the start {y:?} is out of the arm's reach (no inverse kinematics)"),
                )
            })?;
            (q.to_vec(), vec![0.0; 4])
        }
    };
    let mut x0 = q;
    x0.extend(qd);
    Ok(x0)
}

/// The CPM at rest with its output at `y`: tool point (P = 3) with the wrist joint given,
/// or wrist pose (P = 4); elbow up.
fn cpm_near_path(arm: &CpmArm, limits: &Limits, y: &[f64], wrist: Option<f64>) -> Result<Vec<f64>, Issue> {
    let q = if y.len() == 3 {
        let Some(q4) = wrist else {
            return Err(issue(
                "simulation.initial.wrist",
                "missing: the tool-point output needs the wrist joint q₄ (rad) for the inverse kinematics",
            ));
        };
        check_wrist(limits, q4)?;
        arm.tool_ik_wrist_joint(&[y[0], y[1], y[2]], q4, true)
    } else {
        if wrist.is_some() {
            return Err(issue(
                "simulation.initial.wrist",
                "applies to the tool-point output only (wrist_pose fixes q₄ by ψ)",
            ));
        }
        arm.pose_ik(&[y[0], y[1], y[2]], y[3], true)
    };
    q.map(|q| q.to_vec()).ok_or_else(|| {
        issue(
            "simulation.initial",
            format!("the start {y:?} is out of the arm's reach (no inverse kinematics)"),
        )
    })
}

fn check_wrist(limits: &Limits, q4: f64) -> Result<(), Issue> {
    if q4 < limits.q_min[3] || q4 > limits.q_max[3] {
        return Err(issue(
            "simulation.initial.wrist",
            format!(
                "q₄ = {q4} is outside the wrist's limits [{:.4}, {:.4}] rad{}",
                limits.q_min[3],
                limits.q_max[3],
                radians_hint(&[q4])
            ),
        ));
    }
    Ok(())
}

/// σ(segment, λ) and dσ/dλ of the path, or the issue that `segment` does not exist.
struct Jet {
    segment: usize,
    lambda: f64,
}

impl PathVisitor for Jet {
    type Output = Result<[Vec<f64>; 2], Issue>;
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> Self::Output {
        let c = path.curve();
        if self.segment >= c.segment_count() {
            return Err(issue(
                "simulation.initial.segment",
                format!(
                    "the path has {} segments, got segment {}",
                    c.segment_count(),
                    self.segment
                ),
            ));
        }
        let mut d = [Vector::<P>::zeros(); 2];
        c.eval(self.segment, self.lambda, &mut d);
        Ok([d[0].as_slice().to_vec(), d[1].as_slice().to_vec()])
    }
}

/// The farthest a start may be placed from the path (m): beyond any workspace, and far
/// below where squared distances overflow.
const MAX_START_DISTANCE: f64 = 1e6;

/// A start's length `v` at `key`: finite and within [`MAX_START_DISTANCE`].
fn start_length(key: &str, v: f64) -> Result<(), Issue> {
    if !v.is_finite() {
        return Err(issue(key, format!("must be a finite number, got {v}")));
    }
    if v.abs() > MAX_START_DISTANCE {
        return Err(issue(
            key,
            format!("{v} m is beyond any workspace (at most {MAX_START_DISTANCE:e} m)"),
        ));
    }
    Ok(())
}

/// The start target of `near_path`: σ(segment, λ) + offset, with the offset's length and
/// finiteness checked against the output dimension `p`.
fn near_path_target(
    path: Option<(&PathByDimension, Option<&PathOrientation>)>,
    segment: usize,
    lambda: f64,
    offset: &[f64],
    p: usize,
) -> Result<Vec<f64>, Issue> {
    let Some((path, orientation)) = path else {
        return Err(issue("simulation.initial.kind", "near_path needs a curve path"));
    };
    if offset.len() != p {
        return Err(issue(
            "simulation.initial.offset",
            format!("has {} entries, the output has P = {p}", offset.len()),
        ));
    }
    for (i, o) in offset.iter().enumerate() {
        start_length(&format!("simulation.initial.offset[{i}]"), *o)?;
    }
    if !lambda.is_finite() {
        return Err(issue("simulation.initial.lambda", "must be finite"));
    }
    let [mut y, _] = path.visit(Jet { segment, lambda })?;
    for (y, o) in y.iter_mut().zip(offset) {
        *y += o;
    }
    // A pose path: the commanded orientation there turned by the offset's last three
    // entries (a rotation vector in the commanded frame, rad), as the pose output's
    // rotation vector log R.
    if let Some(orientation) = orientation {
        let turn = nalgebra::Vector3::new(offset[3], offset[4], offset[5]);
        let r = orientation.path.rotation(segment, lambda) * crate::path::so3::exp(&turn);
        y.extend(crate::path::so3::log(&r).iter());
    }
    Ok(y)
}

/// A URDF arm's configuration with its tool at `target` (world frame of the arm's base),
/// by [`start_configuration`] from `guess` (default mid-range), inside the joint limits.
fn urdf_ik(arm: &UrdfArm, target: &[f64], guess: Option<&[f64]>) -> Result<Vec<f64>, Issue> {
    let n = arm.model.dof();
    let guess = match guess {
        Some(g) => {
            if g.len() != n {
                return Err(issue(
                    "simulation.initial.guess",
                    format!("has {} entries, the arm has {n} joints", g.len()),
                ));
            }
            finite_all("simulation.initial.guess", g)?;
            g.to_vec()
        }
        None => arm.mid_configuration(),
    };
    let q = start_configuration(&arm.model, target, &guess).map_err(|e| {
        let reason = match e {
            SystemError::InverseKinematics { reason, .. } => reason,
            other => other.to_string(),
        };
        issue(
            "simulation.initial",
            format!("the start {target:?} is out of the arm's reach: inverse kinematics failed: {reason}"),
        )
    })?;
    let limits = arm.model.limits();
    for (i, v) in q.iter().enumerate() {
        if *v < limits.q_min[i] || *v > limits.q_max[i] {
            return Err(issue(
                "simulation.initial.guess",
                format!(
                    "the inverse kinematics from this guess ends outside joint {i}'s limits (q[{i}] = {v:.4} ∉ [{:.4}, {:.4}]); give another guess",
                    limits.q_min[i], limits.q_max[i]
                ),
            ));
        }
    }
    Ok(q)
}

/// The initial state of a mobile manipulator: the model state (q, x_b, θ, σ | q̇, γ_b, 0).
fn mobile(
    initial: &InitialSpec,
    limits: &Limits,
    l: MobileLayout,
    settings: &MobileSettings,
    arm: Arm,
    path: Option<&LoadedPath>,
) -> Result<Vec<f64>, Issue> {
    let (n, db, ds) = (l.dof, l.mobility, l.steerability);
    let sized = |key: &str, v: &[f64], len: usize, what: &str| -> Result<(), Issue> {
        let key = format!("simulation.initial.{key}");
        sized(&key, v, len, what)?;
        finite_all(&key, v)
    };
    let inside = |key: &str, v: &[f64], offset: usize| -> Result<(), Issue> {
        for (i, x) in v.iter().enumerate() {
            let (lo, hi) = (limits.q_min[offset + i], limits.q_max[offset + i]);
            if *x < lo || *x > hi {
                return Err(issue(
                    format!("simulation.initial.{key}[{i}]"),
                    format!(
                        "{x} is outside the limits [{lo:.4}, {hi:.4}]{}",
                        radians_hint(&[*x])
                    ),
                ));
            }
        }
        Ok(())
    };
    let (q, pose, steer, qd, gamma) = match initial {
        InitialSpec::Mobile {
            q,
            base,
            steering,
            qdot,
            gamma,
        } => {
            sized("q", q, n, "the arm has N =")?;
            inside("q", q, 0)?;
            finite_all("simulation.initial.base", base)?;
            let steer = steering.clone().unwrap_or_else(|| vec![0.0; ds]);
            sized("steering", &steer, ds, "the vehicle has δ_s =")?;
            inside("steering", &steer, l.steering())?;
            let qd = qdot.clone().unwrap_or_else(|| vec![0.0; n]);
            sized("qdot", &qd, n, "the arm has N =")?;
            let g = gamma.clone().unwrap_or_else(|| vec![0.0; db]);
            sized("gamma", &g, db, "the vehicle has δ_b =")?;
            (q.clone(), *base, steer, qd, g)
        }
        InitialSpec::BaseNearPath {
            segment,
            lambda,
            normal_offset,
            azimuth,
            reach,
            heading,
            wrist,
            guess,
            gamma,
        } => {
            let Some(path) = path else {
                return Err(issue(
                    "simulation.initial.kind",
                    "base_near_path needs a curve path",
                ));
            };
            let heading = heading.unwrap_or(0.0);
            for (key, v) in [
                ("simulation.initial.lambda", *lambda),
                ("simulation.initial.azimuth", *azimuth),
                ("simulation.initial.heading", heading),
            ] {
                finite_all(key, &[v]).map_err(|_| issue(key, format!("must be a finite number, got {v}")))?;
            }
            start_length("simulation.initial.normal_offset", *normal_offset)?;
            start_length("simulation.initial.reach", *reach)?;
            if *reach <= 0.0 {
                return Err(issue(
                    "simulation.initial.reach",
                    format!("must be > 0 m, got {reach}"),
                ));
            }
            if path.path.dimension() != 3 {
                return Err(issue(
                    "simulation.initial.kind",
                    "base_near_path needs a path in R³ (vehicle.p = 3)",
                ));
            }
            let [point, tangent] = path.path.visit(Jet {
                segment: *segment,
                lambda: *lambda,
            })?;
            let t = Vector::<3>::from_column_slice(&tangent).normalize();
            if !t.iter().all(|v| v.is_finite()) || t[0].hypot(t[1]) < 1e-9 {
                return Err(issue(
                    "simulation.initial.lambda",
                    "the path's tangent there is vertical or zero: the base cannot face along it",
                ));
            }
            let normal = Vector::<3>::new(-t[1], t[0], 0.0);
            let y0 = Vector::<3>::from_column_slice(&point) + normal * *normal_offset;
            let h = [reach * azimuth.cos(), reach * azimuth.sin(), y0[2]];
            let q = match (arm, wrist, guess) {
                (Arm::Cpm(arm), Some(q4), None) => {
                    check_wrist(limits, *q4)?;
                    arm.tool_ik_wrist_joint(&h, *q4, true)
                        .ok_or_else(|| {
                            issue(
                                "simulation.initial.reach",
                                format!("the tool at {h:?} in the arm's frame is out of reach (no inverse kinematics)"),
                            )
                        })?
                        .to_vec()
                }
                (Arm::Cpm(_), None, _) => {
                    return Err(issue(
                        "simulation.initial.wrist",
                        "missing: the CPM's start needs the wrist joint q₄ (rad) for the inverse kinematics",
                    ));
                }
                (Arm::Cpm(_), Some(_), Some(_)) => {
                    return Err(issue("simulation.initial.guess", "applies to URDF arms"));
                }
                (Arm::Urdf(_), Some(_), _) => {
                    return Err(issue("simulation.initial.wrist", "applies to the CPM"));
                }
                (Arm::Urdf(arm), None, g) => urdf_ik(arm, &h, g.as_deref())?,
            };
            let theta = t[1].atan2(t[0]) + heading;
            let pose = base_for_tool(settings, [y0[0], y0[1]], theta, &h);
            let g = gamma.clone().unwrap_or_else(|| vec![0.0; db]);
            sized("gamma", &g, db, "the vehicle has δ_b =")?;
            (q, pose, vec![0.0; ds], vec![0.0; n], g)
        }
        _ => {
            return Err(issue(
                "simulation.initial.kind",
                "a mobile manipulator starts with kind = \"mobile\" (explicit) or \"base_near_path\"",
            ));
        }
    };
    let mut x = vec![0.0; 2 * l.config_dim()];
    x[..n].copy_from_slice(&q);
    x[l.base()..l.base() + 3].copy_from_slice(&pose);
    x[l.steering()..l.steering() + ds].copy_from_slice(&steer);
    x[l.joint_velocity()..l.joint_velocity() + n].copy_from_slice(&qd);
    x[l.base_velocity()..l.base_velocity() + db].copy_from_slice(&gamma);
    Ok(x)
}
