//! Joint-space dynamics of a [`RigidChain`] (RBDA ch. 5–6): the recursive Newton–Euler
//! algorithm for inverse dynamics (and so the bias C(q,q̇)q̇ + G(q) of (2.1) at q̈ = 0),
//! and the composite-rigid-body algorithm for the inertia matrix D(q).
//!
//! Call [`RigidChain::update_transforms`] first at the configuration q.

use nalgebra::DMatrix;

use super::spatial::{Mat3, Motion, Vec3, Xform};
use super::{ChainData, JointKind, RigidChain};

/// Rotation of coordinates by −q about the unit axis k, i.e. E = R(k, q)ᵀ, by Rodrigues
/// from the precomputed k× and (k×)².
fn axis_rotation_transposed(kx: &Mat3, kx2: &Mat3, q: f64) -> Mat3 {
    let (s, c) = q.sin_cos();
    Mat3::identity() - kx * s + kx2 * (1.0 - c)
}

impl RigidChain {
    /// Computes ⁱX_λ(i)(q) = X_J(q_i) X_T,i for every body.
    pub fn update_transforms(&self, data: &mut ChainData, q: &[f64]) {
        for i in 0..self.dof() {
            let xt = &self.x_tree[i];
            let k = &self.axis[i];
            data.xup[i] = match self.joint_kind(i) {
                JointKind::Revolute if self.unit_axis[i].is_some() => {
                    let (k, sign) = self.unit_axis[i].unwrap_or((2, 1.0));
                    let (s, c) = (q[i] * sign).sin_cos();
                    // R(e_k, θ)ᵀ applied to the rows of E_T: rows a, b = k+1, k+2 mix.
                    let (a, b) = ((k + 1) % 3, (k + 2) % 3);
                    let mut e = xt.e;
                    for col in 0..3 {
                        let (ra, rb) = (xt.e[(a, col)], xt.e[(b, col)]);
                        e[(a, col)] = c * ra + s * rb;
                        e[(b, col)] = c * rb - s * ra;
                    }
                    Xform { e, r: xt.r }
                }
                JointKind::Revolute => {
                    let (kx, kx2) = &self.axis_skew[i];
                    let ej = axis_rotation_transposed(kx, kx2, q[i]);
                    Xform {
                        e: if self.aligned[i] { ej } else { ej * xt.e },
                        r: xt.r,
                    }
                }
                JointKind::Prismatic => Xform {
                    e: xt.e,
                    r: xt.r + xt.e.transpose() * (k * q[i]),
                },
            };
        }
    }

    /// Inverse dynamics τ = D(q)q̈ + C̄(q,q̇)q̇ + G(q) (2.1) by RNEA. `qdd = None` means
    /// q̈ = 0 (the bias); `with_gravity = false` drops G. Needs
    /// [`RigidChain::update_transforms`] at q.
    pub fn inverse_dynamics(
        &self,
        data: &mut ChainData,
        qd: &[f64],
        qdd: Option<&[f64]>,
        with_gravity: bool,
        tau: &mut [f64],
    ) {
        let n = self.dof();
        // Gravity enters as a fictitious base acceleration −g (RBDA §5.3).
        let a0 = Motion {
            ang: Vec3::zeros(),
            lin: if with_gravity {
                -self.gravity()
            } else {
                Vec3::zeros()
            },
        };
        for i in 0..n {
            let s = &self.subspace[i];
            let vj = s.scale(qd[i]);
            let x = &data.xup[i];
            let (vp, ap) = match self.parent(i) {
                Some(p) => (data.v[p], data.a[p]),
                None => (Motion::zero(), a0),
            };
            let v = x.apply_motion(&vp).add(&vj);
            let mut a = x.apply_motion(&ap).add(&v.cross_motion(&vj));
            if let Some(qdd) = qdd {
                a = a.add(&s.scale(qdd[i]));
            }
            let inertia = &self.inertia[i];
            let f = inertia
                .mul_motion(&a)
                .add(&v.cross_force(&inertia.mul_motion(&v)));
            data.v[i] = v;
            data.a[i] = a;
            data.f[i] = f;
        }
        for i in (0..n).rev() {
            tau[i] = self.subspace[i].dot(&data.f[i]);
            if let Some(p) = self.parent(i) {
                let fp = data.xup[i].apply_transpose_force(&data.f[i]);
                data.f[p] = data.f[p].add(&fp);
            }
        }
    }

    /// The joint-space inertia matrix D(q) by CRBA, written into the top-left N×N block
    /// of `out` (overwritten). Needs [`RigidChain::update_transforms`] at q; updates the
    /// world placements of [`RigidChain::world_kinematics`] (without velocities).
    ///
    /// The composite inertias are accumulated in world coordinates (as Pinocchio's
    /// CRBA does): each body's inertia is moved to the world frame once, the composite
    /// sums are then plain additions, and D_ij = S_jᵀ (Iᶜ_i S_i) with the world-frame
    /// joint motion subspaces S_j = (z_j, p_j × z_j) (revolute) or (0, z_j)
    /// (prismatic) is one 6-vector product per pair (RBDA §6.2 in world coordinates).
    pub fn inertia_matrix(&self, data: &mut ChainData, out: &mut DMatrix<f64>) {
        let n = self.dof();
        self.world_placements(data);
        for i in 0..n {
            let to_world = Xform {
                e: data.world_rot[i].transpose(),
                r: data.world_pos[i],
            };
            data.ic[i] = to_world.transform_inertia_to_parent(&self.inertia[i]);
            let z = data.world_axis[i];
            data.world_subspace[i] = match self.joint_kind(i) {
                JointKind::Revolute => Motion {
                    ang: z,
                    lin: data.world_pos[i].cross(&z),
                },
                JointKind::Prismatic => Motion {
                    ang: Vec3::zeros(),
                    lin: z,
                },
            };
        }
        for i in (0..n).rev() {
            if let Some(p) = self.parent(i) {
                let ic = data.ic[i];
                data.ic[p] = data.ic[p].add(&ic);
            }
        }
        for i in 0..n {
            for j in 0..n {
                out[(i, j)] = 0.0;
            }
        }
        for i in 0..n {
            let f = data.ic[i].mul_motion(&data.world_subspace[i]);
            out[(i, i)] = data.world_subspace[i].dot(&f);
            let mut j = i;
            while let Some(p) = self.parent(j) {
                j = p;
                let hij = data.world_subspace[j].dot(&f);
                out[(i, j)] = hij;
                out[(j, i)] = hij;
            }
        }
    }
}
