//! The planar n-link arm of Example 4: links of equal length, mass and inertia with
//! centres of mass at mid-link, revolute joints about z moving in the x–y plane, torque
//! inputs (A = I), viscous joint friction, optional gravity along −y; output the
//! end-effector position in R².

use nalgebra::Vector3;

use super::arm::{ArmModel, OutputComponent};
use super::params::PlanarParams;
use super::rigid::spatial::Mat3;
use super::rigid::{Body, BodyInertial, Joint, RigidChain};
use super::{Limits, SystemError, Transmission};

/// Builds the planar arm of Example 4 as an [`ArmModel`]; q_i is the angle of link i
/// relative to link i − 1 (link 1 from the x axis).
pub fn planar_arm(p: &PlanarParams) -> Result<ArmModel, SystemError> {
    if p.links == 0 {
        return Err(SystemError::InvalidParameter {
            name: "links".into(),
            value: 0.0,
            reason: "the arm needs at least one link".into(),
        });
    }
    SystemError::check_positive("length", p.length)?;
    if p.mass < 0.0 {
        return Err(SystemError::NegativeMass {
            name: "mass".into(),
            value: p.mass,
        });
    }
    SystemError::check_nonnegative("inertia", p.inertia)?;
    SystemError::check_nonnegative("gravity", p.gravity)?;
    SystemError::check_nonnegative("viscous_friction", p.viscous_friction)?;
    SystemError::check_positive("torque_limit", p.torque_limit)?;
    let bodies = (0..p.links)
        .map(|i| Body {
            name: format!("link{}", i + 1),
            parent: i.checked_sub(1),
            origin: if i == 0 {
                Vector3::zeros()
            } else {
                Vector3::new(p.length, 0.0, 0.0)
            },
            rotation: Mat3::identity(),
            joint: Joint::revolute(Vector3::z()),
            // Only I_zz acts in the plane; the other two moments are set equal to it so
            // that the body is physical (triangle inequality).
            inertial: BodyInertial::new(
                p.mass,
                Vector3::new(0.5 * p.length, 0.0, 0.0),
                Vector3::new(p.inertia, p.inertia, p.inertia),
            ),
        })
        .collect();
    let chain = RigidChain::new(bodies, Vector3::new(0.0, -p.gravity, 0.0))?;
    let transmissions = vec![
        Transmission::Direct {
            gain: 1.0,
            rotor_inertia: 0.0,
            damping: p.viscous_friction,
        };
        p.links
    ];
    let outputs = vec![OutputComponent::Position {
        body: p.links - 1,
        offset: Vector3::new(p.length, 0.0, 0.0),
        axes: vec![0, 1],
    }];
    let limits = Limits::symmetric_inputs(
        vec![p.q_min; p.links],
        vec![p.q_max; p.links],
        p.links,
        p.torque_limit,
    )?;
    ArmModel::new(
        format!("planar-{}-link", p.links),
        chain,
        transmissions,
        outputs,
        limits,
    )
}
