//! `[plant]`: how the simulated plant departs from the model (SPEC-NOTES §3): scaled
//! parameters and effects the model lacks, given or drawn from ranges.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `[plant]`: the simulated plant = the model with scaled parameters and effects it
/// lacks (SPEC-NOTES §3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PlantSpec {
    /// The plant equals the model.
    Perfect,
    /// Given factors and effects.
    Explicit {
        /// Parameter factors.
        #[serde(default)]
        scaling: ScalingSpec,
        /// Effects the model lacks.
        #[serde(default)]
        effects: EffectsSpec,
        /// The real base of a mobile manipulator (lag, wheel-speed limits).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        base: Option<BaseEffectsSpec>,
    },
    /// One plant drawn uniformly from ranges (what a sweep samples, one seed per sample).
    Ranges {
        /// Factor ranges.
        #[serde(default)]
        scaling: ScalingRangesSpec,
        /// Effect ranges.
        #[serde(default)]
        effects: EffectRangesSpec,
        /// Seed of the draw (ChaCha8).
        #[serde(default)]
        seed: u64,
        /// The real base of a mobile manipulator (lag, wheel-speed limits; not drawn).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        base: Option<BaseEffectsSpec>,
    },
}

/// Factors applied to every body (mass, inertia, com) or every transmission (motor
/// gain, motor inertia, damping); 1 keeps the model's value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScalingSpec {
    /// Factor on every link mass.
    #[serde(default = "one")]
    pub mass: f64,
    /// Factor on every rotational inertia about the centre of mass.
    #[serde(default = "one")]
    pub inertia: f64,
    /// Factor on every centre-of-mass vector.
    #[serde(default = "one")]
    pub com: f64,
    /// Factor on every motor constant K of (2.5).
    #[serde(default = "one")]
    pub motor_gain: f64,
    /// Factor on every motor inertia J_m of (2.5).
    #[serde(default = "one")]
    pub motor_inertia: f64,
    /// Factor on every motor damping B of (2.5) (or a torque joint's viscous friction).
    #[serde(default = "one")]
    pub damping: f64,
    /// Alternating inertial error e: body i's mass and rotational inertia times 1 + e
    /// for even i and 1 − e for odd i (0.2: the ±20 % of the URDF-arm scenarios); then
    /// `mass` and `inertia` must stay 1. Absent: every body the same factor.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alternating_error: Option<f64>,
}

fn one() -> f64 {
    1.0
}

impl Default for ScalingSpec {
    fn default() -> Self {
        ScalingSpec {
            mass: 1.0,
            inertia: 1.0,
            com: 1.0,
            motor_gain: 1.0,
            motor_inertia: 1.0,
            damping: 1.0,
            alternating_error: None,
        }
    }
}

/// `[plant.base]`: what a real wheeled base adds to the kinematic model (2.8)–(2.9),
/// (5.1) (`pathfollow::system::mobile::BaseEffects`); mobile manipulators only.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BaseEffectsSpec {
    /// Time constants τ (s) of the base's own velocity loop, one per γ_b component;
    /// absent: the base follows its command instantly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lag: Option<Vec<f64>>,
    /// Scale the base velocity down to the wheel-speed and body-velocity limits.
    #[serde(default)]
    pub wheel_limits: bool,
}

/// Effects the model lacks; empty lists mean none.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EffectsSpec {
    /// Viscous joint friction per joint (N·m·s/rad or N·s/m).
    #[serde(default)]
    pub viscous: Vec<f64>,
    /// Coulomb friction level per joint (N·m or N), smoothed over `coulomb_smoothing`.
    #[serde(default)]
    pub coulomb: Vec<f64>,
    /// Coulomb smoothing velocity (rad/s or m/s; default 0.05).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb_smoothing: Option<f64>,
    /// Deadband half-width per input (input units, e.g. % duty cycle).
    #[serde(default)]
    pub deadband: Vec<f64>,
    /// Actuator lag time constant per input (s); absent: no lag.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lag: Option<Vec<f64>>,
}

/// Ranges [lo, hi] of the factors (default [1, 1]: no variation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScalingRangesSpec {
    /// Mass factor range.
    #[serde(default = "unit_range")]
    pub mass: [f64; 2],
    /// Inertia factor range.
    #[serde(default = "unit_range")]
    pub inertia: [f64; 2],
    /// Centre-of-mass factor range.
    #[serde(default = "unit_range")]
    pub com: [f64; 2],
    /// Motor-constant factor range.
    #[serde(default = "unit_range")]
    pub motor_gain: [f64; 2],
    /// Motor-inertia factor range.
    #[serde(default = "unit_range")]
    pub motor_inertia: [f64; 2],
    /// Damping factor range.
    #[serde(default = "unit_range")]
    pub damping: [f64; 2],
}

fn unit_range() -> [f64; 2] {
    [1.0, 1.0]
}

impl Default for ScalingRangesSpec {
    fn default() -> Self {
        ScalingRangesSpec {
            mass: unit_range(),
            inertia: unit_range(),
            com: unit_range(),
            motor_gain: unit_range(),
            motor_inertia: unit_range(),
            damping: unit_range(),
        }
    }
}

/// Ranges [lo, hi] of the effects, drawn per joint or input (default [0, 0]: none).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EffectRangesSpec {
    /// Viscous friction range (N·m·s/rad or N·s/m).
    #[serde(default)]
    pub viscous: [f64; 2],
    /// Coulomb level range (N·m or N).
    #[serde(default)]
    pub coulomb: [f64; 2],
    /// Deadband range (input units).
    #[serde(default)]
    pub deadband: [f64; 2],
    /// Lag time-constant range (s); absent: no lag.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lag: Option<[f64; 2]>,
}

