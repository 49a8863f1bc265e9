//! The model of a kinematic tree of rigid bodies joined by one-degree-of-freedom joints
//! (revolute or prismatic), each with a fixed parent → joint-frame placement and a link
//! inertial: the shape URDF describes (`<joint><origin/><axis/></joint>`,
//! `<link><inertial/></link>`), so that a URDF loader fills the same structure. Fixed
//! joints are merged into their parent by such a loader.
//!
//! Bodies are numbered in topological order (a parent before its children); body i
//! moves with joint i, so q_i is body i's joint coordinate.

use serde::{Deserialize, Serialize};

use super::spatial::{Inertia, Mat3, Motion, Vec3, Xform};
use crate::system::SystemError;

/// The kind of a one-degree-of-freedom joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum JointKind {
    /// Rotation by q about the axis (rad).
    Revolute,
    /// Translation by q along the axis (m).
    Prismatic,
}

/// A joint: its kind and its axis in the joint frame (normalized on construction).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Axis in the joint frame.
    pub axis: Vec3,
}

impl Joint {
    /// A revolute joint about `axis`.
    pub fn revolute(axis: Vec3) -> Self {
        Joint {
            kind: JointKind::Revolute,
            axis,
        }
    }

    /// A prismatic joint along `axis`.
    pub fn prismatic(axis: Vec3) -> Self {
        Joint {
            kind: JointKind::Prismatic,
            axis,
        }
    }
}

/// A link's inertial: mass, centre of mass and rotational inertia about the centre of
/// mass, in the body (joint) frame — URDF's `<inertial>`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BodyInertial {
    /// Mass (kg), ≥ 0.
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, body axes (kg·m²); symmetric PSD.
    pub inertia: Mat3,
}

impl BodyInertial {
    /// A body with diagonal inertia about its centre of mass.
    pub fn new(mass: f64, com: Vec3, diagonal: Vec3) -> Self {
        BodyInertial {
            mass,
            com,
            inertia: Mat3::from_diagonal(&diagonal),
        }
    }
}

/// One body of the tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Name used in errors and outputs.
    pub name: String,
    /// Parent body, `None` for a body attached to the fixed base (world frame).
    pub parent: Option<usize>,
    /// Joint frame origin in the parent body frame (m).
    pub origin: Vec3,
    /// Joint frame axes in the parent frame (columns), a rotation matrix.
    pub rotation: Mat3,
    /// The joint moving this body relative to its parent.
    pub joint: Joint,
    /// The link inertial, in this body's frame.
    pub inertial: BodyInertial,
}

/// A validated kinematic tree with precomputed spatial quantities. Immutable; shared by
/// all workspaces ([`super::ChainData`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RigidChain {
    bodies: Vec<Body>,
    gravity: Vec3,
    pub(crate) x_tree: Vec<Xform>,
    pub(crate) subspace: Vec<Motion>,
    pub(crate) inertia: Vec<Inertia>,
    pub(crate) axis: Vec<Vec3>,
    /// k× and (k×)² of each joint axis, for Rodrigues' formula without recomputation.
    pub(crate) axis_skew: Vec<(Mat3, Mat3)>,
    /// Whether the joint frame's rotation in the parent is the identity (skips a
    /// 3×3 product per joint in every evaluation).
    pub(crate) aligned: Vec<bool>,
    /// For a joint axis along ±e_k: (k, ±1), so that the joint rotation mixes two rows
    /// only (most URDF joints).
    pub(crate) unit_axis: Vec<Option<(usize, f64)>>,
}

/// Smallest eigenvalue below which a rotational inertia counts as negative, relative to
/// its trace (rounding in parameter files must not reject a point mass).
const INERTIA_TOLERANCE: f64 = 1e-12;

fn validate_inertial(index: usize, b: &Body) -> Result<(), SystemError> {
    let m = b.inertial.mass;
    if m.is_nan() || m < 0.0 {
        return Err(SystemError::NegativeMass {
            name: b.name.clone(),
            value: m,
        });
    }
    if !m.is_finite() {
        return Err(SystemError::InvalidParameter {
            name: format!("bodies[{index}].inertial.mass"),
            value: m,
            reason: "must be finite".into(),
        });
    }
    for (k, c) in b.inertial.com.iter().enumerate() {
        if !c.is_finite() {
            return Err(SystemError::NonFinite {
                what: "centre of mass",
                index: k,
                value: *c,
            });
        }
    }
    let i = &b.inertial.inertia;
    if i.iter().any(|v| !v.is_finite()) {
        return Err(SystemError::InvalidInertia {
            body: b.name.clone(),
            reason: "has non-finite entries".into(),
        });
    }
    let scale = i.trace().abs().max(f64::MIN_POSITIVE);
    if (i - i.transpose()).amax() > 1e-9 * scale {
        return Err(SystemError::InvalidInertia {
            body: b.name.clone(),
            reason: format!("is not symmetric: {i:?}"),
        });
    }
    let eig = i.symmetric_eigenvalues();
    let min = eig.min();
    if min < -INERTIA_TOLERANCE * scale {
        return Err(SystemError::InvalidInertia {
            body: b.name.clone(),
            reason: format!("is not positive semi-definite: smallest eigenvalue {min:e}"),
        });
    }
    // Principal moments of a physical body satisfy I_a + I_b ≥ I_c.
    let (a, bb, c) = (eig[0], eig[1], eig[2]);
    let tol = 1e-9 * scale;
    if a + bb < c - tol || a + c < bb - tol || bb + c < a - tol {
        return Err(SystemError::InvalidInertia {
            body: b.name.clone(),
            reason: format!("principal moments {a}, {bb}, {c} violate the triangle inequality"),
        });
    }
    Ok(())
}

fn validate_geometry(index: usize, b: &Body) -> Result<Vec3, SystemError> {
    if let Some(p) = b.parent.filter(|&p| p >= index) {
        return Err(SystemError::InvalidTree {
            index,
            body: b.name.clone(),
            reason: format!("parent {p} must come before the body (topological order)"),
        });
    }
    if b.origin.iter().any(|v| !v.is_finite()) || b.rotation.iter().any(|v| !v.is_finite()) {
        return Err(SystemError::InvalidTree {
            index,
            body: b.name.clone(),
            reason: "joint placement has non-finite entries".into(),
        });
    }
    let r = &b.rotation;
    let orth = (r.transpose() * r - Mat3::identity()).amax();
    if orth > 1e-9 || r.determinant() < 0.0 {
        return Err(SystemError::InvalidTree {
            index,
            body: b.name.clone(),
            reason: format!("joint rotation is not a proper rotation (‖RᵀR − I‖ = {orth:e})"),
        });
    }
    let norm = b.joint.axis.norm();
    if norm.is_nan() || norm <= 1e-12 || !norm.is_finite() {
        return Err(SystemError::InvalidTree {
            index,
            body: b.name.clone(),
            reason: format!("joint axis {:?} has no direction", b.joint.axis),
        });
    }
    Ok(b.joint.axis / norm)
}

impl RigidChain {
    /// Validates the bodies (topological order, proper rotations, non-zero axes,
    /// non-negative masses, physical inertias) and precomputes the spatial quantities.
    /// `gravity` is the gravitational acceleration in the world (base) frame, e.g.
    /// (0, 0, −9.81).
    pub fn new(bodies: Vec<Body>, gravity: Vec3) -> Result<Self, SystemError> {
        if bodies.is_empty() {
            return Err(SystemError::InvalidTree {
                index: 0,
                body: String::new(),
                reason: "a chain needs at least one body".into(),
            });
        }
        for (k, g) in gravity.iter().enumerate() {
            if !g.is_finite() {
                return Err(SystemError::NonFinite {
                    what: "gravity",
                    index: k,
                    value: *g,
                });
            }
        }
        let mut x_tree = Vec::with_capacity(bodies.len());
        let mut subspace = Vec::with_capacity(bodies.len());
        let mut inertia = Vec::with_capacity(bodies.len());
        let mut axis = Vec::with_capacity(bodies.len());
        for (i, b) in bodies.iter().enumerate() {
            let k = validate_geometry(i, b)?;
            validate_inertial(i, b)?;
            x_tree.push(Xform::from_placement(&b.rotation, &b.origin));
            subspace.push(match b.joint.kind {
                JointKind::Revolute => Motion {
                    ang: k,
                    lin: Vec3::zeros(),
                },
                JointKind::Prismatic => Motion {
                    ang: Vec3::zeros(),
                    lin: k,
                },
            });
            inertia.push(Inertia::from_com(
                b.inertial.mass,
                &b.inertial.com,
                &b.inertial.inertia,
            ));
            axis.push(k);
        }
        let axis_skew = axis
            .iter()
            .map(|k| {
                let kx = super::spatial::skew(k);
                (kx, kx * kx)
            })
            .collect();
        let aligned = bodies.iter().map(|b| b.rotation == Mat3::identity()).collect();
        let unit_axis = axis
            .iter()
            .map(|k| {
                (0..3).find_map(|c| {
                    let others = (0..3).filter(|&o| o != c).all(|o| k[o] == 0.0);
                    (others && k[c].abs() == 1.0).then(|| (c, k[c]))
                })
            })
            .collect();
        Ok(RigidChain {
            bodies,
            gravity,
            x_tree,
            subspace,
            inertia,
            axis,
            axis_skew,
            aligned,
            unit_axis,
        })
    }

    /// Number of bodies = number of joints N.
    pub fn dof(&self) -> usize {
        self.bodies.len()
    }

    /// The bodies as given (axes not normalized).
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Gravity in the world frame.
    pub fn gravity(&self) -> Vec3 {
        self.gravity
    }

    /// Index of the body called `name`.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == name)
    }

    /// The parent of body `i`.
    pub fn parent(&self, i: usize) -> Option<usize> {
        self.bodies[i].parent
    }

    /// The kind of joint `i`.
    pub fn joint_kind(&self, i: usize) -> JointKind {
        self.bodies[i].joint.kind
    }

    /// Total mass of the tree.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.inertial.mass).sum()
    }
}
