//! Arms from URDF: any robot description with revolute, continuous, prismatic and fixed
//! joints becomes an [`ArmModel`] — the Euler–Lagrange model (2.2)–(2.4) with a
//! [`RigidChain`] for M(q) and the bias, a [`Transmission`] per joint for A(q), a point
//! output y = h(q) and the joint and input limits that (4.18) and saturation use; beside
//! it, the output (tool) frame's full pose terms ([`UrdfArm::tool_pose_terms`]).
//!
//! * Fixed joints, and joints locked at a chosen value (e.g. the Panda's fingers), are
//!   merged: the child link's inertial is added to the body it is rigidly attached to
//!   (parallel-axis theorem), and its frame is remembered so that an output point can sit
//!   on it. Links rigidly attached to the root (the fixed base) carry no dynamics.
//! * Geometry (`<visual>`, `<collision>`, meshes) is irrelevant to dynamics and ignored;
//!   a mesh file that does not exist is not an error.
//! * Every malformed or unsupported element gives a [`UrdfError`] naming it.
//!
//! Conventions: URDF's `<origin rpy>` is R = R_z(yaw) R_y(pitch) R_x(roll); the joint
//! frame is the child link's frame; `<axis>` is in the joint frame; `<inertial><origin>`
//! places the centre of mass and the inertia's axes in the link frame.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Rotation3, Unit};
use thiserror::Error;

pub use super::rigid::PoseTerms;
use super::rigid::spatial::{Mat3, Vec3};
use super::rigid::{Body, BodyInertial, Joint, JointKind, RigidChain};
use super::{
    ArmModel, ArmWorkspace, Limits, MechanicalModel, MotorDrive, OutputComponent, SystemError, Transmission,
};

/// What can go wrong reading a URDF. Each variant names the element at fault.
#[derive(Debug, Error)]
pub enum UrdfError {
    /// The file could not be read.
    #[error("cannot read URDF file `{path}`: {source}")]
    Io {
        /// The path given.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The XML is not a URDF the parser understands (urdf-rs's message names the
    /// element or attribute, e.g. "missing field `mass`").
    #[error("malformed URDF: {0}")]
    Parse(String),
    /// An attribute holds NaN or an infinity, or a value outside its domain.
    #[error("URDF {element}: attribute `{attribute}` = {value} {reason}")]
    InvalidValue {
        /// The element, e.g. "joint `panda_joint1`" or "link `base` inertial".
        element: String,
        /// The attribute, e.g. "rpy" or "mass".
        attribute: &'static str,
        /// The value found.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// Two links or two joints share a name.
    #[error("URDF: duplicate {what} name `{name}`")]
    Duplicate {
        /// "link" or "joint".
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A joint refers to a link that does not exist.
    #[error("URDF joint `{joint}`: {role} link `{link}` does not exist")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// "parent" or "child".
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("URDF link `{link}` is the child of two joints (`{first}` and `{second}`)")]
    MultipleParents {
        /// The link.
        link: String,
        /// First joint.
        first: String,
        /// Second joint.
        second: String,
    },
    /// The links do not form one tree with one root.
    #[error("URDF kinematic tree: {0}")]
    Tree(String),
    /// A joint type the loader does not handle (floating, planar, spherical).
    #[error("URDF joint `{joint}`: type `{kind}` is not supported (revolute, continuous, prismatic, fixed)")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A joint mimics another and is not locked: the model has independent joints only.
    #[error(
        "URDF joint `{joint}` mimics `{leader}`: lock it to load the model (in a scenario, `locked = {{ {joint} = VALUE }}` in [robot])"
    )]
    Mimic {
        /// The mimicking joint.
        joint: String,
        /// The joint it follows.
        leader: String,
    },
    /// A joint's `<limit lower upper>` is inverted.
    #[error("URDF joint `{joint}`: limit lower {lower} > upper {upper}")]
    InvertedLimits {
        /// The joint.
        joint: String,
        /// lower.
        lower: f64,
        /// upper.
        upper: f64,
    },
    /// A moving joint whose position limits are equal and not both 0: it cannot move.
    #[error(
        "URDF joint `{joint}`: limit lower = upper = {value}, so the joint cannot move; lock it at that value instead"
    )]
    FrozenJoint {
        /// The joint.
        joint: String,
        /// lower = upper.
        value: f64,
    },
    /// Every link that moves has zero mass: the model has no dynamics to control.
    #[error("URDF: every link that moves has zero mass (the links after the first movable joint)")]
    NoMovingMass,
    /// A joint locked at a value outside its URDF limits.
    #[error("URDF joint `{joint}` is locked at {value}, outside its limits [{lower}, {upper}]")]
    LockedOutside {
        /// The joint.
        joint: String,
        /// The value it is locked at.
        value: f64,
        /// Its lower limit.
        lower: f64,
        /// Its upper limit.
        upper: f64,
    },
    /// An option refers to a joint that does not exist or cannot be used so.
    #[error("URDF options: {what} joint `{name}` {reason}")]
    BadJointOption {
        /// "locked" or "drive".
        what: &'static str,
        /// The joint name given.
        name: String,
        /// Why.
        reason: &'static str,
    },
    /// The output link does not exist or does not move.
    #[error("URDF output link `{link}`: {reason}")]
    OutputLink {
        /// The link name.
        link: String,
        /// Why.
        reason: &'static str,
    },
    /// The resulting model is invalid (inertias, sizes); the message names the body.
    #[error("URDF model: {0}")]
    System(#[from] SystemError),
}

/// The URDFs shipped in the repository's `robots/` (with their licenses), embedded so
/// that a scenario naming one runs from any directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ShippedUrdf {
    /// Franka Emika Panda (`robots/panda.urdf`, Apache-2.0): 7 arm joints and 2 fingers.
    Panda,
    /// Universal Robots UR5 (`robots/ur5.urdf`, BSD): 6 joints.
    Ur5,
    /// Kinova Jaco² 6-DOF (`robots/kinova.urdf`, BSD): 6 joints (1, 4 and 6 continuous),
    /// fingers fixed.
    Kinova,
}

impl ShippedUrdf {
    /// The URDF text.
    pub fn text(self) -> &'static str {
        match self {
            ShippedUrdf::Panda => include_str!("../../../../robots/panda.urdf"),
            ShippedUrdf::Ur5 => include_str!("../../../../robots/ur5.urdf"),
            ShippedUrdf::Kinova => include_str!("../../../../robots/kinova.urdf"),
        }
    }
}

/// How to turn a URDF into an arm model.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfOptions {
    /// The link carrying the output point; `None` = the link of the last movable body
    /// (in depth-first order: the tip of a serial arm).
    pub output_link: Option<String>,
    /// The output point in the output link's frame (m).
    pub offset: Vec3,
    /// The world axes reported by the output (0 = x, 1 = y, 2 = z).
    pub axes: Vec<usize>,
    /// Joints locked at a value (rad or m): they become fixed.
    pub locked: Vec<(String, f64)>,
    /// Motor models of some joints; the others are ideal torque sources
    /// ([`MotorDrive::torque`]) bounded by the URDF's `effort`.
    pub drives: Vec<(String, MotorDrive)>,
    /// Gravity in the root link's frame (m/s²).
    pub gravity: Vec3,
}

impl Default for UrdfOptions {
    fn default() -> Self {
        UrdfOptions {
            output_link: None,
            offset: Vec3::zeros(),
            axes: vec![0, 1, 2],
            locked: Vec::new(),
            drives: Vec::new(),
            gravity: Vec3::new(0.0, 0.0, -9.81),
        }
    }
}

/// What the URDF says about one movable joint of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfJoint {
    /// The joint's name.
    pub name: String,
    /// The child link moved by it.
    pub link: String,
    /// Revolute (also continuous) or prismatic.
    pub kind: JointKind,
    /// Whether the URDF type was `continuous`.
    pub continuous: bool,
    /// Position limits (−∞, ∞ when none).
    pub lower: f64,
    /// Upper position limit.
    pub upper: f64,
    /// Velocity limit (∞ when none).
    pub velocity: f64,
    /// Effort limit (N·m or N; ∞ when none).
    pub effort: f64,
    /// `<dynamics damping>` (not used by default).
    pub damping: f64,
    /// `<dynamics friction>` (not used by default).
    pub friction: f64,
}

/// An arm loaded from URDF: the model plus what the file said about its joints.
#[derive(Debug, Clone)]
pub struct UrdfArm {
    /// The robot's name.
    pub name: String,
    /// The model (2.2)–(2.4).
    pub model: ArmModel,
    /// One entry per degree of freedom, in the model's joint order.
    pub joints: Vec<UrdfJoint>,
    /// Body carrying the output point.
    pub output_body: usize,
    /// The output point in that body's frame.
    pub output_offset: Vec3,
    /// The output frame's axes in that body's frame: the output link's rotation, fixed
    /// joints merged into the body included (the identity when no output link is
    /// named). With `output_offset` as origin it is the tool frame of
    /// [`UrdfArm::tool_pose_terms`].
    pub output_rotation: Mat3,
    /// Every link's body (None: rigidly attached to the base) and its frame in the body
    /// frame (rotation, origin).
    pub link_frames: HashMap<String, (Option<usize>, Mat3, Vec3)>,
    /// What the loader took on trust: limits of 0 read as unbounded (URDFs often leave
    /// them at 0 for "unknown").
    pub warnings: Vec<String>,
}

impl UrdfArm {
    /// Index of the joint called `name` in the model.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// The model with the tool frame's pose as its output: y = (p, log R) in six rows,
    /// ẏ = (ṗ, ω) — the position output followed by
    /// [`OutputComponent::Orientation`] of the tool frame of
    /// [`UrdfArm::tool_pose_terms`]. What the pose tube
    /// ([`crate::path::pose::PoseTube`]) follows.
    pub fn pose_model(&self) -> Result<ArmModel, SystemError> {
        self.model.with_outputs(vec![
            OutputComponent::Position {
                body: self.output_body,
                offset: self.output_offset,
                axes: vec![0, 1, 2],
            },
            OutputComponent::Orientation {
                body: self.output_body,
                rotation: self.output_rotation,
            },
        ])
    }

    /// Buffers for [`UrdfArm::tool_pose_terms`] (the Jacobian 6×N), made once.
    pub fn new_pose_terms(&self) -> PoseTerms {
        PoseTerms::zeros(self.model.dof())
    }

    /// The tool frame's full pose at (q, q̇), into `out` without allocating: the frame
    /// with axes `output_rotation` and origin `output_offset` on `output_body` (the
    /// output link's frame moved to the output point), so its origin is the position
    /// output y = h(q). Gives R (world axes), p, the twist [ṗ; ω], the world-frame
    /// Jacobian J = [J_v; J_ω] (6×N: ṗ = J_v q̇, ω = J_ω q̇ with Ṙ = \[ω\]× R) and
    /// J̇q̇ = [J̇_v q̇; J̇_ω q̇], J̇_ω q̇ = Σ_{k revolute} (ω_λ(k) × z_k) q̇_k (the rate of
    /// the world joint axes; [`RigidChain::frame_terms`]), so that p̈ = J_v q̈ + J̇_v q̇
    /// and ω̇ = J_ω q̈ + J̇_ω q̇. One pass of the placement and velocity recursions.
    ///
    /// Errors: q or q̇ of the wrong length or not finite, `out.jacobian` not 6×N.
    pub fn tool_pose_terms(
        &self,
        ws: &mut ArmWorkspace,
        q: &[f64],
        qd: &[f64],
        out: &mut PoseTerms,
    ) -> Result<(), SystemError> {
        let chain = self.model.chain();
        let n = chain.dof();
        SystemError::check_dim("configuration q", n, q.len())?;
        SystemError::check_finite("configuration q", q)?;
        SystemError::check_dim("velocity q̇", n, qd.len())?;
        SystemError::check_finite("velocity q̇", qd)?;
        SystemError::check_dim("pose.jacobian rows", 6, out.jacobian.nrows())?;
        SystemError::check_dim("pose.jacobian columns", n, out.jacobian.ncols())?;
        chain.update_transforms(&mut ws.chain, q);
        chain.world_kinematics(&mut ws.chain, Some(qd));
        chain.frame_terms(
            &ws.chain,
            self.output_body,
            &self.output_rotation,
            &self.output_offset,
            qd,
            out,
        );
        Ok(())
    }

    /// The mid-range configuration (0 for joints without limits).
    pub fn mid_configuration(&self) -> Vec<f64> {
        self.joints
            .iter()
            .map(|j| {
                if j.lower.is_finite() && j.upper.is_finite() {
                    0.5 * (j.lower + j.upper)
                } else {
                    0.0
                }
            })
            .collect()
    }
}

/// Reads and loads a URDF file ([`load_urdf_str`]).
pub fn load_urdf_file(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<UrdfArm, UrdfError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Io {
        path: path.display().to_string(),
        source,
    })?;
    load_urdf_str(&text, options)
}

/// A placement (rotation, translation): the child frame's axes and origin in the parent.
#[derive(Debug, Clone, Copy)]
struct Placement {
    rot: Mat3,
    pos: Vec3,
}

impl Placement {
    fn identity() -> Self {
        Placement {
            rot: Mat3::identity(),
            pos: Vec3::zeros(),
        }
    }

    /// self ∘ other: `other` given in `self`'s child frame.
    fn then(&self, other: &Placement) -> Placement {
        Placement {
            rot: self.rot * other.rot,
            pos: self.pos + self.rot * other.pos,
        }
    }
}

fn finite3(element: &str, attribute: &'static str, v: &[f64; 3]) -> Result<Vec3, UrdfError> {
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(UrdfError::InvalidValue {
            element: element.to_string(),
            attribute,
            value: *x,
            reason: "is not finite",
        });
    }
    Ok(Vec3::new(v[0], v[1], v[2]))
}

fn pose(element: &str, p: &urdf_rs::Pose) -> Result<Placement, UrdfError> {
    let xyz = finite3(element, "xyz", &p.xyz)?;
    let rpy = finite3(element, "rpy", &p.rpy)?;
    Ok(Placement {
        rot: *Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).matrix(),
        pos: xyz,
    })
}

/// The motion of a joint at coordinate q, in its joint frame.
fn joint_motion(kind: JointKind, axis: &Vec3, q: f64) -> Placement {
    match kind {
        JointKind::Revolute => Placement {
            rot: *Rotation3::from_axis_angle(&Unit::new_normalize(*axis), q).matrix(),
            pos: Vec3::zeros(),
        },
        JointKind::Prismatic => Placement {
            rot: Mat3::identity(),
            pos: axis.normalize() * q,
        },
    }
}

/// An inertial accumulated about a body's frame origin: mass, first moment and
/// rotational inertia about the origin, all in body axes.
#[derive(Debug, Clone, Copy)]
struct Accumulated {
    mass: f64,
    h: Vec3,
    i_o: Mat3,
}

impl Accumulated {
    fn zero() -> Self {
        Accumulated {
            mass: 0.0,
            h: Vec3::zeros(),
            i_o: Mat3::zeros(),
        }
    }

    /// Adds mass m at c with inertia I_c (body axes).
    fn add(&mut self, m: f64, c: &Vec3, i_c: &Mat3) {
        let cx = super::rigid::spatial::skew(c);
        self.mass += m;
        self.h += c * m;
        self.i_o += i_c - cx * cx * m;
    }

    fn to_inertial(self) -> BodyInertial {
        let com = if self.mass > 0.0 {
            self.h / self.mass
        } else {
            Vec3::zeros()
        };
        let cx = super::rigid::spatial::skew(&com);
        let mut inertia = self.i_o + cx * cx * self.mass;
        // Remove rounding asymmetry so that validation sees a symmetric matrix.
        inertia = 0.5 * (inertia + inertia.transpose());
        BodyInertial {
            mass: self.mass,
            com,
            inertia,
        }
    }
}

fn link_inertial(link: &urdf_rs::Link) -> Result<(f64, Placement, Mat3), UrdfError> {
    let element = format!("link `{}` inertial", link.name);
    let inertial = &link.inertial;
    let m = inertial.mass.value;
    if !m.is_finite() || m < 0.0 {
        return Err(UrdfError::InvalidValue {
            element,
            attribute: "mass",
            value: m,
            reason: "must be finite and ≥ 0",
        });
    }
    let placement = pose(&element, &inertial.origin)?;
    let i = &inertial.inertia;
    let values = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(UrdfError::InvalidValue {
            element,
            attribute: "inertia",
            value: *v,
            reason: "is not finite",
        });
    }
    let local = Mat3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
    Ok((m, placement, local))
}

/// Loads a URDF document into an arm model (see the module documentation).
pub fn load_urdf_str(text: &str, options: &UrdfOptions) -> Result<UrdfArm, UrdfError> {
    let robot =
        urdf_rs::read_from_string(text).map_err(|e| UrdfError::Parse(plain_parse_error(&e.to_string())))?;
    build(&robot, options)
}

/// urdf-rs's parse errors in the user's words: its XML reader reports a structure it did
/// not expect as Rust debug text ("Expected token XmlEvent::EndElement { name, .. },
/// found StartElement(mesh, {…}, […])"); say which element or text was found instead.
fn plain_parse_error(message: &str) -> String {
    let Some(found) = message
        .strip_prefix("Expected token ")
        .and_then(|rest| rest.split_once(", found ").map(|(_, f)| f))
    else {
        return message.to_string();
    };
    let name = |s: &str| s.split([',', ')']).next().unwrap_or("").trim().to_string();
    let what = if let Some(rest) = found.strip_prefix("StartElement(") {
        format!("an element <{}>", name(rest))
    } else if let Some(rest) = found.strip_prefix("EndElement(") {
        format!("the end </{}>", name(rest))
    } else if let Some(rest) = found.strip_prefix("Characters(") {
        let text: String = rest.trim_end_matches(')').chars().take(40).collect();
        format!("the text `{text}`")
    } else {
        "something".to_string()
    };
    format!(
        "{what} where the URDF's structure does not allow it (e.g. a second <geometry> in one <visual>, text \
         inside an element, or an element in the wrong parent)"
    )
}

/// Loads a parsed URDF ([`urdf_rs::Robot`]) into an arm model.
pub fn build(robot: &urdf_rs::Robot, options: &UrdfOptions) -> Result<UrdfArm, UrdfError> {
    // Names → indices, with duplicates refused.
    let mut link_index = HashMap::new();
    for (k, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), k).is_some() {
            return Err(UrdfError::Duplicate {
                what: "link",
                name: l.name.clone(),
            });
        }
    }
    let mut joint_names = HashMap::new();
    for (k, j) in robot.joints.iter().enumerate() {
        if joint_names.insert(j.name.as_str(), k).is_some() {
            return Err(UrdfError::Duplicate {
                what: "joint",
                name: j.name.clone(),
            });
        }
    }
    for (name, _) in &options.locked {
        if !joint_names.contains_key(name.as_str()) {
            return Err(UrdfError::BadJointOption {
                what: "locked",
                name: name.clone(),
                reason: "does not exist",
            });
        }
    }
    for (name, _) in &options.drives {
        if !joint_names.contains_key(name.as_str()) {
            return Err(UrdfError::BadJointOption {
                what: "drive",
                name: name.clone(),
                reason: "does not exist",
            });
        }
    }
    // Parent joint of every link, children joints of every link (file order).
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (k, j) in robot.joints.iter().enumerate() {
        let p = *link_index
            .get(j.parent.link.as_str())
            .ok_or_else(|| UrdfError::UnknownLink {
                joint: j.name.clone(),
                role: "parent",
                link: j.parent.link.clone(),
            })?;
        let c = *link_index
            .get(j.child.link.as_str())
            .ok_or_else(|| UrdfError::UnknownLink {
                joint: j.name.clone(),
                role: "child",
                link: j.child.link.clone(),
            })?;
        if let Some(first) = parent_joint[c] {
            return Err(UrdfError::MultipleParents {
                link: j.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: j.name.clone(),
            });
        }
        parent_joint[c] = Some(k);
        children[p].push(k);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(UrdfError::Tree(
                "no root link (every link has a parent: a cycle)".into(),
            ));
        }
        many => {
            let names: Vec<&str> = many.iter().map(|&l| robot.links[l].name.as_str()).collect();
            return Err(UrdfError::Tree(format!(
                "several root links: {}",
                names.join(", ")
            )));
        }
    };

    // Depth-first traversal: each link gets its body and its frame in the body frame.
    let mut link_body: Vec<Option<(Option<usize>, Placement)>> = vec![None; robot.links.len()];
    link_body[root] = Some((None, Placement::identity()));
    let mut bodies: Vec<Body> = Vec::new();
    let mut accumulated: Vec<Accumulated> = Vec::new();
    let mut joints: Vec<UrdfJoint> = Vec::new();
    let mut warnings: Vec<String> = Vec::new();
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    let mut visited = 1;
    while let Some(k) = stack.pop() {
        let j = &robot.joints[k];
        let element = format!("joint `{}` origin", j.name);
        let origin = pose(&element, &j.origin)?;
        let p = link_index[j.parent.link.as_str()];
        let c = link_index[j.child.link.as_str()];
        let Some((parent_body, parent_frame)) = link_body[p] else {
            return Err(UrdfError::Tree(format!(
                "link `{}` is not reachable",
                j.parent.link
            )));
        };
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => Some(JointKind::Revolute),
            urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic),
            urdf_rs::JointType::Fixed => None,
            ref other => {
                return Err(UrdfError::UnsupportedJoint {
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        };
        let axis = finite3(&format!("joint `{}` axis", j.name), "xyz", &j.axis.xyz)?;
        if kind.is_some() && axis.norm() <= 1e-12 {
            return Err(UrdfError::InvalidValue {
                element: format!("joint `{}` axis", j.name),
                attribute: "xyz",
                value: axis.norm(),
                reason: "has no direction",
            });
        }
        let locked = options.locked.iter().find(|(n, _)| *n == j.name).map(|(_, v)| *v);
        if let Some(v) = locked {
            if kind.is_none() {
                return Err(UrdfError::BadJointOption {
                    what: "locked",
                    name: j.name.clone(),
                    reason: "is a fixed joint",
                });
            }
            if !v.is_finite() {
                return Err(UrdfError::BadJointOption {
                    what: "locked",
                    name: j.name.clone(),
                    reason: "has a non-finite value",
                });
            }
            let lim = &j.limit;
            let limited = j.joint_type != urdf_rs::JointType::Continuous && lim.lower < lim.upper;
            if limited && !(lim.lower..=lim.upper).contains(&v) {
                return Err(UrdfError::LockedOutside {
                    joint: j.name.clone(),
                    value: v,
                    lower: lim.lower,
                    upper: lim.upper,
                });
            }
        }
        let frame = parent_frame.then(&origin);
        match (kind, locked) {
            (Some(kind), None) => {
                if let Some(m) = &j.mimic {
                    return Err(UrdfError::Mimic {
                        joint: j.name.clone(),
                        leader: m.joint.clone(),
                    });
                }
                let continuous = j.joint_type == urdf_rs::JointType::Continuous;
                let lim = &j.limit;
                for (attribute, v) in [("lower", lim.lower), ("upper", lim.upper)] {
                    if v.is_nan() {
                        return Err(UrdfError::InvalidValue {
                            element: format!("joint `{}` limit", j.name),
                            attribute,
                            value: v,
                            reason: "is NaN",
                        });
                    }
                }
                for (attribute, v) in [("velocity", lim.velocity), ("effort", lim.effort)] {
                    if v.is_nan() || v < 0.0 {
                        return Err(UrdfError::InvalidValue {
                            element: format!("joint `{}` limit", j.name),
                            attribute,
                            value: v,
                            reason: "must be ≥ 0",
                        });
                    }
                }
                // No position limits for continuous joints, nor when lower = upper = 0
                // (an omitted `<limit>` or bounds left at 0: said in a warning); equal
                // bounds elsewhere freeze the joint, which is a mistake.
                if !continuous && lim.lower == lim.upper && lim.lower != 0.0 {
                    return Err(UrdfError::FrozenJoint {
                        joint: j.name.clone(),
                        value: lim.lower,
                    });
                }
                if !continuous && lim.lower == 0.0 && lim.upper == 0.0 {
                    warnings.push(format!(
                        "URDF joint `{}`: limit lower = upper = 0, taken as no position limits",
                        j.name
                    ));
                }
                // (A continuous joint may omit `<limit>`, which reads as zeros: no warning.)
                for (attribute, v) in [("velocity", lim.velocity), ("effort", lim.effort)] {
                    if v == 0.0 && !continuous {
                        warnings.push(format!(
                            "URDF joint `{}`: {attribute} limit 0, taken as unbounded",
                            j.name
                        ));
                    }
                }
                let (lower, upper) = if continuous || lim.lower == lim.upper {
                    (f64::NEG_INFINITY, f64::INFINITY)
                } else if lim.lower > lim.upper {
                    return Err(UrdfError::InvertedLimits {
                        joint: j.name.clone(),
                        lower: lim.lower,
                        upper: lim.upper,
                    });
                } else {
                    (lim.lower, lim.upper)
                };
                let positive_or_inf = |v: f64| if v > 0.0 { v } else { f64::INFINITY };
                let (damping, friction) = j
                    .dynamics
                    .as_ref()
                    .map_or((0.0, 0.0), |d| (d.damping, d.friction));
                let index = bodies.len();
                bodies.push(Body {
                    name: j.child.link.clone(),
                    parent: parent_body,
                    origin: frame.pos,
                    rotation: frame.rot,
                    joint: Joint { kind, axis },
                    inertial: BodyInertial::new(0.0, Vec3::zeros(), Vec3::zeros()),
                });
                accumulated.push(Accumulated::zero());
                joints.push(UrdfJoint {
                    name: j.name.clone(),
                    link: j.child.link.clone(),
                    kind,
                    continuous,
                    lower,
                    upper,
                    velocity: positive_or_inf(lim.velocity),
                    effort: positive_or_inf(lim.effort),
                    damping,
                    friction,
                });
                link_body[c] = Some((Some(index), Placement::identity()));
            }
            (Some(kind), Some(v)) => {
                link_body[c] = Some((parent_body, frame.then(&joint_motion(kind, &axis, v))));
            }
            (None, _) => link_body[c] = Some((parent_body, frame)),
        }
        visited += 1;
        stack.extend(children[c].iter().rev());
    }
    if visited != robot.links.len() {
        return Err(UrdfError::Tree("some links are not connected to the root".into()));
    }
    if bodies.is_empty() {
        return Err(UrdfError::Tree("no movable joint".into()));
    }

    // Inertials: every link adds its own to the body it moves with.
    for (l, link) in robot.links.iter().enumerate() {
        let Some((Some(b), frame)) = link_body[l] else {
            continue;
        };
        let (m, local, i_local) = link_inertial(link)?;
        let at = frame.then(&local);
        let i_body = at.rot * i_local * at.rot.transpose();
        accumulated[b].add(m, &at.pos, &i_body);
    }
    for (b, acc) in bodies.iter_mut().zip(&accumulated) {
        b.inertial = acc.to_inertial();
    }
    if accumulated.iter().all(|a| a.mass == 0.0) {
        return Err(UrdfError::NoMovingMass);
    }
    for (k, g) in options.gravity.iter().enumerate() {
        if !g.is_finite() {
            return Err(SystemError::NonFinite {
                what: "gravity",
                index: k,
                value: *g,
            }
            .into());
        }
    }
    let chain = RigidChain::new(bodies, options.gravity)?;

    // The output point.
    let (output_body, output_frame) = match &options.output_link {
        Some(name) => {
            let l = *link_index
                .get(name.as_str())
                .ok_or_else(|| UrdfError::OutputLink {
                    link: name.clone(),
                    reason: "does not exist",
                })?;
            match link_body[l] {
                Some((Some(b), f)) => (b, f),
                _ => {
                    return Err(UrdfError::OutputLink {
                        link: name.clone(),
                        reason: "is fixed to the base",
                    });
                }
            }
        }
        None => (chain.dof() - 1, Placement::identity()),
    };
    let offset = finite3(
        "output",
        "offset",
        &[options.offset[0], options.offset[1], options.offset[2]],
    )?;
    let output_offset = output_frame.pos + output_frame.rot * offset;

    // Transmissions and limits.
    let mut transmissions = Vec::with_capacity(joints.len());
    let (mut u_min, mut u_max) = (Vec::new(), Vec::new());
    for j in &joints {
        let drive = options.drives.iter().find(|(n, _)| *n == j.name).map(|(_, d)| *d);
        let (t, bound) = match drive {
            None => (
                Transmission::Direct {
                    gain: 1.0,
                    rotor_inertia: 0.0,
                    damping: 0.0,
                },
                j.effort,
            ),
            Some(d) => {
                d.validate(&format!("drive of joint `{}`", j.name))?;
                let bound = if d.input_limit.is_finite() {
                    d.input_limit
                } else {
                    j.effort / d.gain().abs()
                };
                (Transmission::Motor(d), bound)
            }
        };
        transmissions.push(t);
        u_min.push(-bound);
        u_max.push(bound);
    }
    for (name, _) in &options.drives {
        if !joints.iter().any(|j| j.name == *name) {
            return Err(UrdfError::BadJointOption {
                what: "drive",
                name: name.clone(),
                reason: "is not a movable joint of the model",
            });
        }
    }
    let limits = Limits::new(
        joints.iter().map(|j| j.lower).collect(),
        joints.iter().map(|j| j.upper).collect(),
        u_min,
        u_max,
    )?;
    let outputs = vec![OutputComponent::Position {
        body: output_body,
        offset: output_offset,
        axes: options.axes.clone(),
    }];
    let model = ArmModel::new(robot.name.clone(), chain, transmissions, outputs, limits)?;
    let link_frames = robot
        .links
        .iter()
        .enumerate()
        .filter_map(|(l, link)| link_body[l].map(|(b, f)| (link.name.clone(), (b, f.rot, f.pos))))
        .collect();
    Ok(UrdfArm {
        name: robot.name.clone(),
        model,
        joints,
        output_body,
        output_offset,
        output_rotation: output_frame.rot,
        link_frames,
        warnings,
    })
}
