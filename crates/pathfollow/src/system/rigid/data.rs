//! The workspace of a [`RigidChain`]: every per-body quantity an evaluation computes,
//! allocated once ("model and data apart", as in Pinocchio).

use super::RigidChain;
use super::spatial::{Force, Inertia, Mat3, Motion, Vec3, Xform};

/// Per-body scratch of the recursive algorithms.
#[derive(Debug, Clone)]
pub struct ChainData {
    /// ⁱX_λ(i)(q): parent → body coordinates.
    pub xup: Vec<Xform>,
    /// Body spatial velocities (body coordinates).
    pub v: Vec<Motion>,
    /// Body spatial accelerations (body coordinates).
    pub a: Vec<Motion>,
    /// Body forces of the RNEA (body coordinates).
    pub f: Vec<Force>,
    /// Composite inertias of the CRBA (body coordinates).
    pub ic: Vec<Inertia>,
    /// Body frame rotation in the world frame.
    pub world_rot: Vec<Mat3>,
    /// Body frame origin in the world frame.
    pub world_pos: Vec<Vec3>,
    /// Joint axis in the world frame.
    pub world_axis: Vec<Vec3>,
    /// Body angular velocity in the world frame.
    pub world_omega: Vec<Vec3>,
    /// Velocity of the body frame origin in the world frame.
    pub world_vel: Vec<Vec3>,
    /// Joint motion subspaces in world coordinates (the CRBA's S_i).
    pub world_subspace: Vec<Motion>,
}

impl ChainData {
    /// Buffers for `chain`.
    pub fn new(chain: &RigidChain) -> Self {
        let n = chain.dof();
        ChainData {
            xup: vec![Xform::identity(); n],
            v: vec![Motion::zero(); n],
            a: vec![Motion::zero(); n],
            f: vec![Force::zero(); n],
            ic: vec![Inertia::zero(); n],
            world_rot: vec![Mat3::identity(); n],
            world_pos: vec![Vec3::zeros(); n],
            world_axis: vec![Vec3::zeros(); n],
            world_omega: vec![Vec3::zeros(); n],
            world_vel: vec![Vec3::zeros(); n],
            world_subspace: vec![Motion::zero(); n],
        }
    }
}
