//! The ideal continuous-time closed loop of the velocity-level law: the controller
//! evaluated at every stage of a fixed-step RK4 integration of the plant, with ∫ξ1 as
//! P − 1 more states. On the ideal plant q̇ = u this loop is exactly the designed linear
//! system (ξ1(t) = ξ1(0)e^{−kt} per axis, η̇1 = η2_ref); a sampled loop departs from it
//! at first order in T (E11), a lagged plant by the lag.

use super::{VelocityFollower, VelocityReport};
use crate::control::error::ControlError;
use crate::path::TubeMap;
use crate::system::{DynamicalSystem, MechanicalModel};

/// One logged sample of the continuous loop.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocitySample<const P: usize> {
    /// Time.
    pub t: f64,
    /// The controller's report at (t, q(t), ∫ξ1(t)).
    pub report: VelocityReport<P>,
    /// The plant state.
    pub x: Vec<f64>,
    /// ∫ξ1 per axis.
    pub integral: Vec<f64>,
}

/// Integrates ẋ = F(x, u(t, q, ∫)), d/dt ∫ξ1^j = ξ1^j (inside the controller's window)
/// from `x0` (the plant's state, q = x\[..N\]) with RK4 steps `h` for `duration`,
/// recording every `every`-th step (and the first and last).
pub fn simulate_continuous<const P: usize, M, T, D>(
    controller: &mut VelocityFollower<P, M, T>,
    plant: &D,
    x0: &[f64],
    duration: f64,
    h: f64,
    every: usize,
) -> Result<Vec<VelocitySample<P>>, ControlError>
where
    M: MechanicalModel,
    T: TubeMap<P>,
    D: DynamicalSystem,
{
    if !(h > 0.0 && h.is_finite() && duration >= 0.0 && duration.is_finite()) {
        return Err(ControlError::InvalidSetting {
            name: "continuous loop",
            reason: format!("needs a step h > 0 and a duration ≥ 0, got h = {h}, duration = {duration}"),
        });
    }
    let n = x0.len();
    let dof = controller.model().dof();
    if plant.state_dim() != n || n < dof {
        return Err(ControlError::DimensionMismatch {
            what: "x0 (the plant's state, q first)",
            expected: plant.state_dim().max(dof),
            found: n,
        });
    }
    if plant.input_dim() != dof {
        return Err(ControlError::DimensionMismatch {
            what: "plant inputs (one velocity per joint)",
            expected: dof,
            found: plant.input_dim(),
        });
    }
    let axes = P - 1;
    let mut ws = plant.workspace();
    let steps = (duration / h).round() as usize;
    controller.initialize(&x0[..dof])?;
    let mut z = x0.to_vec();
    z.extend(std::iter::repeat_n(0.0, axes));
    let mut u = vec![0.0; dof];
    let mut out = Vec::with_capacity(steps / every.max(1) + 2);
    // ż at (t, z): the plant under the feedback, and the integrands ξ1.
    let mut rhs =
        |t: f64, z: &[f64], dz: &mut [f64], u: &mut [f64]| -> Result<VelocityReport<P>, ControlError> {
            let report = *controller.feedback_with_integral(t, &z[..dof], &z[n..], u)?;
            plant.dynamics(&mut ws, &z[..n], u, &mut dz[..n])?;
            for j in 0..axes {
                let xi = report.tube.yhat[j + 1];
                dz[n + j] = if controller.integrates(xi) { xi } else { 0.0 };
            }
            Ok(report)
        };
    let dim = n + axes;
    let mut k: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; dim]);
    let mut stage = vec![0.0; dim];
    for i in 0..=steps {
        let t = i as f64 * h;
        let report = rhs(t, &z, &mut k[0], &mut u)?;
        if i % every.max(1) == 0 || i == steps {
            out.push(VelocitySample {
                t,
                report,
                x: z[..n].to_vec(),
                integral: z[n..].to_vec(),
            });
        }
        if i == steps {
            break;
        }
        let [k0, k1, k2, k3] = &mut k;
        for (s, (zi, d)) in stage.iter_mut().zip(z.iter().zip(k0.iter())) {
            *s = zi + 0.5 * h * d;
        }
        rhs(t + 0.5 * h, &stage, k1, &mut u)?;
        for (s, (zi, d)) in stage.iter_mut().zip(z.iter().zip(k1.iter())) {
            *s = zi + 0.5 * h * d;
        }
        rhs(t + 0.5 * h, &stage, k2, &mut u)?;
        for (s, (zi, d)) in stage.iter_mut().zip(z.iter().zip(k2.iter())) {
            *s = zi + h * d;
        }
        rhs(t + h, &stage, k3, &mut u)?;
        for j in 0..dim {
            z[j] += h / 6.0 * (k0[j] + 2.0 * k1[j] + 2.0 * k2[j] + k3[j]);
        }
        plant.constrain(&mut z[..n]);
    }
    Ok(out)
}
