//! The "model error" plant of the Chapter 3 scenarios S1 and S2 (SPEC-NOTES §3: "a
//! scenario's plant is the model with its parameters scaled and with effects the model
//! lacks"). The controller only ever sees the nominal [`CpmArm`]; the simulator
//! integrates this plant.
//!
//! The values are representative, not identified: §2.1.1 says the CPM's model came from
//! CAD and data sheets and was "expected to be inaccurate", and §3.3 shows the transversal
//! PD failing on it. The error chosen here is of that kind: every link heavier than the
//! CAD says (+30 % mass and inertia, so the gravity the model compensates is short by
//! 30 %), motors weaker than their data sheets (−20 % force per duty cycle), and the
//! friction and amplifier deadband a rigid-body model leaves out.

use serde::{Deserialize, Serialize};

use crate::system::uncertainty::{DEFAULT_COULOMB_SMOOTHING, Plant, PlantEffects, Scaling};
use crate::system::{CpmArm, Perturbable, SystemError};

/// A CPM plant's departure from the nominal model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelError {
    /// Factor on every link mass and rotational inertia (1.3: +30 %).
    pub body: f64,
    /// Factor on every motor constant K of (2.5), i.e. force or torque per % duty cycle
    /// (0.8: −20 %). Rotor inertia and motor damping stay nominal.
    pub motor_gain: f64,
    /// Viscous joint friction (N·m·s/rad), waist, shoulder, elbow, wrist; the model has
    /// none besides the motors' B.
    pub viscous: [f64; 4],
    /// Coulomb joint friction (N·m), smoothed over 0.05 rad/s
    /// ([`DEFAULT_COULOMB_SMOOTHING`]).
    pub coulomb: [f64; 4],
    /// Amplifier deadband half-width (% duty cycle), per input.
    pub deadband: [f64; 4],
}

impl Default for ModelError {
    /// The S1/S2 plant: masses and inertias +30 %, motor constants −20 %, viscous joint
    /// friction 1, 1, 1, 0.3 N·m·s/rad, Coulomb friction 0.5, 1.5, 1.0, 0.3 N·m and a 1 %
    /// duty-cycle deadband on every amplifier.
    ///
    /// Why these magnitudes: each Coulomb level costs about 1 % duty cycle at its joint
    /// (A_ii ≈ 0.5, 1.8, 1.0, 0.3 N·m per % at the waist, shoulder, elbow, wrist), the
    /// order of a lead-screw actuator's stiction; 1 % deadband is a typical PWM
    /// amplifier's; the viscous terms are small beside the motors' own damping.
    fn default() -> Self {
        ModelError {
            body: 1.3,
            motor_gain: 0.8,
            viscous: [1.0, 1.0, 1.0, 0.3],
            coulomb: [0.5, 1.5, 1.0, 0.3],
            deadband: [1.0; 4],
        }
    }
}

impl ModelError {
    /// No error at all: the plant equals the model.
    pub fn none() -> Self {
        ModelError {
            body: 1.0,
            motor_gain: 1.0,
            viscous: [0.0; 4],
            coulomb: [0.0; 4],
            deadband: [0.0; 4],
        }
    }

    /// The plant: `nominal` with its parameters scaled, plus friction and deadband
    /// (validated by [`Plant::from_nominal`]: a negative factor or level is an error).
    pub fn plant(&self, nominal: &CpmArm) -> Result<Plant<CpmArm>, SystemError> {
        let (bodies, transmissions) = (nominal.body_count(), nominal.transmission_count());
        let mut scaling = Scaling::identity(bodies, transmissions);
        scaling.mass.fill(self.body);
        scaling.inertia.fill(self.body);
        scaling.motor_gain.fill(self.motor_gain);
        let effects = PlantEffects {
            viscous: self.viscous.to_vec(),
            coulomb: self.coulomb.to_vec(),
            coulomb_smoothing: DEFAULT_COULOMB_SMOOTHING,
            deadband: self.deadband.to_vec(),
            lag: None,
        };
        Plant::from_nominal(nominal, &scaling, effects)
    }
}
