//! The full pose of a frame fixed on a body (a tool frame): its world rotation and
//! origin, the 6×N geometric Jacobian [J_v; J_ω] in the world frame and the velocity
//! product [J̇_v q̇; J̇_ω q̇], for outputs that track an orientation beside a position.
//!
//! Conventions (those of Pinocchio's `LOCAL_WORLD_ALIGNED` frame quantities): linear
//! rows first; ω is the world-frame angular velocity, Ṙ = \[ω\]× R; the velocity product
//! is the *classical* acceleration of the frame origin and the angular acceleration at
//! q̈ = 0, so that p̈ = J_v q̈ + J̇_v q̇ and ω̇ = J_ω q̈ + J̇_ω q̇.

use nalgebra::{DMatrix, DVector, Vector6};

use super::spatial::{Mat3, Vec3};
use super::{ChainData, JointKind, RigidChain};

/// Pose terms of a frame fixed on a body, preallocated once ([`PoseTerms::zeros`]) and
/// overwritten by every evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseTerms {
    /// R: the frame's axes (columns) in the world frame, R = R_body R_offset.
    pub rotation: Mat3,
    /// p: the frame's origin in the world frame (m), p = o_body + R_body p_offset.
    pub position: Vec3,
    /// The frame's twist [ṗ; ω] = J q̇ in world axes, ω the angular velocity with
    /// Ṙ = \[ω\]× R (from the velocity recursion, not from J).
    pub velocity: Vector6<f64>,
    /// J = [J_v; J_ω], 6×N, world frame: ṗ = J_v q̇, ω = J_ω q̇. Column k of J_ω is the
    /// world axis z_k of a revolute joint k on the path from the base, 0 for a
    /// prismatic one and for joints off the path.
    pub jacobian: DMatrix<f64>,
    /// [J̇_v q̇; J̇_ω q̇] with J̇_ω q̇ = Σ_{k revolute on the path} (ω_λ(k) × z_k) q̇_k
    /// (see [`RigidChain::frame_terms`]).
    pub jdot_qdot: Vector6<f64>,
}

impl PoseTerms {
    /// Zeroed terms for a chain of `dof` joints (the Jacobian 6×`dof`).
    pub fn zeros(dof: usize) -> Self {
        PoseTerms {
            rotation: Mat3::identity(),
            position: Vec3::zeros(),
            velocity: Vector6::zeros(),
            jacobian: DMatrix::zeros(6, dof),
            jdot_qdot: Vector6::zeros(),
        }
    }
}

impl RigidChain {
    /// The pose terms of the frame with axes `rotation` and origin `offset` in the frame
    /// of body `body` (a URDF link merged into its body keeps its fixed-joint rotation
    /// here), written into `out`; allocation-free, one walk from the body to the base.
    ///
    /// * R = R_b R_offset, p = o_b + R_b offset.
    /// * J_v column k: z_k × (p − o_k) (revolute), z_k (prismatic); J_ω column k: z_k
    ///   (revolute), 0 (prismatic); columns of joints not between the base and `body` 0.
    /// * J̇_v q̇ as for [`RigidChain::point_jacobian`]:
    ///   Σ_k (ż_k × (p − o_k) + z_k × (ṗ − ȯ_k)) q̇_k (revolute), Σ_k ż_k q̇_k (prismatic).
    /// * J̇_ω q̇: ω = Σ_{k revolute} z_k q̇_k, and each world axis is fixed in its parent
    ///   body, ż_k = ω_λ(k) × z_k, so ω̇ = J_ω q̈ + Σ_{k revolute} (ω_λ(k) × z_k) q̇_k; since
    ///   ω_λ(k) = Σ_{revolute j before k} z_j q̇_j this is Σ_{j before k} (z_j q̇_j) × (z_k q̇_k),
    ///   independent of the frame's offset.
    ///
    /// Needs [`RigidChain::world_kinematics`] at (q, `qd`) with velocities. Panics if
    /// `out.jacobian` is not 6×N or `qd` shorter than N (callers check sizes, as
    /// `UrdfArm::tool_pose_terms` does).
    pub fn frame_terms(
        &self,
        data: &ChainData,
        body: usize,
        rotation: &Mat3,
        offset: &Vec3,
        qd: &[f64],
        out: &mut PoseTerms,
    ) {
        let p = self.point_position(data, body, offset);
        let pdot = self.point_velocity(data, body, &p);
        out.rotation = data.world_rot[body] * rotation;
        out.position = p;
        out.velocity.fixed_rows_mut::<3>(0).copy_from(&pdot);
        out.velocity
            .fixed_rows_mut::<3>(3)
            .copy_from(&data.world_omega[body]);
        out.jacobian.fill(0.0);
        let jac = &mut out.jacobian;
        let mut angular = Vec3::zeros();
        let linear = self.walk_point_path(data, body, &p, &pdot, qd, |k, z, zdot, col| {
            jac.fixed_view_mut::<3, 1>(0, k).copy_from(col);
            if self.joint_kind(k) == JointKind::Revolute {
                jac.fixed_view_mut::<3, 1>(3, k).copy_from(z);
                angular += zdot * qd[k];
            }
        });
        out.jdot_qdot.fixed_rows_mut::<3>(0).copy_from(&linear);
        out.jdot_qdot.fixed_rows_mut::<3>(3).copy_from(&angular);
    }
}

impl RigidChain {
    /// The angular rows of [`RigidChain::frame_terms`] for body `body` written into rows
    /// `row..row + 3` of `jacobian` (J_ω: z_k for revolute joints on the path from the
    /// base, 0 otherwise) and of `jdot_qdot` (J̇_ω q̇ = Σ_{k revolute} (ω_λ(k) × z_k) q̇_k).
    /// The rotation of a frame on the body does not enter: every frame on one body turns
    /// with the same ω. Needs [`RigidChain::world_kinematics`] with velocities;
    /// allocation-free.
    pub fn angular_jacobian(
        &self,
        data: &ChainData,
        body: usize,
        qd: &[f64],
        row: usize,
        jacobian: &mut DMatrix<f64>,
        jdot_qdot: &mut DVector<f64>,
    ) {
        for c in 0..jacobian.ncols() {
            jacobian.fixed_view_mut::<3, 1>(row, c).fill(0.0);
        }
        let mut angular = Vec3::zeros();
        let origin = data.world_pos[body];
        let velocity = data.world_vel[body];
        self.walk_point_path(data, body, &origin, &velocity, qd, |k, z, zdot, _| {
            if self.joint_kind(k) == JointKind::Revolute {
                jacobian.fixed_view_mut::<3, 1>(row, k).copy_from(z);
                angular += zdot * qd[k];
            }
        });
        jdot_qdot.fixed_rows_mut::<3>(row).copy_from(&angular);
    }
}
