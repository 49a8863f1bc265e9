//! Uncertain plants (SPEC-NOTES §3): a plant is the model with its parameters scaled
//! ([`Scaling`], or drawn from [`ScalingRanges`] with a seed) plus what the model lacks
//! ([`PlantEffects`]: smoothed Coulomb and viscous joint friction, actuator deadband,
//! first-order actuator lag). The controller only ever sees the nominal model.

mod effects;
mod plant;
mod scaling;

pub use effects::{DEFAULT_COULOMB_SMOOTHING, EffectRanges, PlantEffects};
pub use plant::{Plant, PlantWorkspace, UncertaintyRanges};
pub use scaling::{FactorRange, Perturbable, Scaling, ScalingRanges};
