//! The stick figure of an arm for drawing: the world positions of the base, every joint
//! origin and the output point, from the forward kinematics y = h(q) of (2.4).
//!
//! Used by reports (the 3D playback); not part of any control step.

use super::rigid::spatial::Vec3;
use super::{ArmModel, ArmWorkspace, MechanicalModel, OutputComponent, SystemError};

/// A stick figure: points and, for each point after the first, the index of the point it
/// hangs from (a serial chain gives 0, 1, 2, …; a tree branches).
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    /// World positions (m): `points[0]` is the base (the world origin the root joint is
    /// placed from), `points[1 + i]` the origin of joint i, and the last one the tool
    /// point when the arm has a position output.
    pub points: Vec<[f64; 3]>,
    /// `parents[k]` is the point that `points[k + 1]` is drawn from.
    pub parents: Vec<usize>,
}

impl ArmModel {
    /// The stick figure at configuration `q`: base, joint origins (forward kinematics of
    /// the chain) and the point of the first [`OutputComponent::Position`] output, which
    /// is h(q) of (2.4) for the position rows (the tool point of the CPM with P = 3, E8).
    /// A prismatic joint's origin is its frame origin before the joint's own travel; its
    /// travel shows in the next point.
    pub fn skeleton(&self, ws: &mut ArmWorkspace, q: &[f64]) -> Result<Skeleton, SystemError> {
        let n = self.dof();
        SystemError::check_dim("configuration q", n, q.len())?;
        SystemError::check_finite("configuration q", q)?;
        let chain = self.chain();
        chain.update_transforms(&mut ws.chain, q);
        chain.world_kinematics(&mut ws.chain, None);
        let mut points = Vec::with_capacity(n + 2);
        let mut parents = Vec::with_capacity(n + 1);
        points.push([0.0; 3]);
        for i in 0..n {
            let p = ws.chain.world_pos[i];
            points.push([p[0], p[1], p[2]]);
            parents.push(chain.parent(i).map_or(0, |j| j + 1));
        }
        let tool = self.outputs().iter().find_map(|c| match c {
            OutputComponent::Position { body, offset, .. } => Some((*body, *offset)),
            OutputComponent::Orientation { .. } | OutputComponent::JointCombination { .. } => None,
        });
        if let Some((body, offset)) = tool {
            let p: Vec3 = chain.point_position(&ws.chain, body, &offset);
            points.push([p[0], p[1], p[2]]);
            parents.push(body + 1);
        }
        Ok(Skeleton { points, parents })
    }

    /// The stick figure's points only (see [`ArmModel::skeleton`]), in the order base,
    /// joints, tool point: a polyline for a serial chain.
    pub fn joint_points(&self, ws: &mut ArmWorkspace, q: &[f64]) -> Result<Vec<[f64; 3]>, SystemError> {
        Ok(self.skeleton(ws, q)?.points)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::{CpmArm, CpmOutput, KinematicsTerms};

    /// The last point is the output h(q) of (2.4) that `kinematics_terms` computes, and
    /// the link lengths d₁, a₂, a₃, a₄ of §2.1.1 appear as the distances between points.
    #[test]
    fn tool_point_is_the_output_and_links_have_their_lengths() {
        let arm = CpmArm::representative(CpmOutput::ToolPoint);
        let model = arm.model();
        let mut ws = model.workspace();
        let p = arm.params().clone();
        for q in [[0.3, 0.4, -1.0, 0.5], [-1.2, 1.0, -0.6, 1.5], [0.0; 4]] {
            let s = model.skeleton(&mut ws, &q).unwrap();
            assert_eq!(s.points.len(), 6);
            assert_eq!(s.parents, vec![0, 1, 2, 3, 4]);
            let mut k = KinematicsTerms::zeros(3, 4);
            model.kinematics_terms(&mut ws, &q, &[0.0; 4], &mut k).unwrap();
            let tool = s.points[5];
            for a in 0..3 {
                assert!(
                    (tool[a] - k.y[a]).abs() < 1e-12,
                    "axis {a}: {} vs {}",
                    tool[a],
                    k.y[a]
                );
            }
            let d = |i: usize, j: usize| {
                let (a, b) = (s.points[i], s.points[j]);
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
            };
            assert!(d(0, 1) < 1e-12);
            assert!((d(1, 2) - p.d1).abs() < 1e-12);
            assert!((d(2, 3) - p.a2).abs() < 1e-12);
            assert!((d(3, 4) - p.a3).abs() < 1e-12);
            assert!((d(4, 5) - p.a4).abs() < 1e-12);
        }
        assert!(model.joint_points(&mut ws, &[0.0; 3]).is_err());
        assert!(model.joint_points(&mut ws, &[f64::NAN, 0.0, 0.0, 0.0]).is_err());
    }
}
