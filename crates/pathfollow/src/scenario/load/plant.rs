//! `[plant]` → [`PlantModel`]: the factors and effects of the plant, sized for the robot's
//! arm, and a mobile manipulator's real base.

use super::checks::{nonnegative, positive};
use crate::scenario::built::{Departure, PlantModel, Robot};
use crate::scenario::spec::{BaseEffectsSpec, PlantSpec, VehicleSpec};
use crate::source::{Issue, issue};
use crate::system::mobile::BaseEffects;
use crate::system::uncertainty::{DEFAULT_COULOMB_SMOOTHING, EffectRanges, ScalingRanges, UncertaintyRanges};
use crate::system::{PlantEffects, Scaling};

/// The plant of `plant` (none: the model itself) for `robot`; `vehicle`'s steering stops.
pub(super) fn build(
    plant: Option<&PlantSpec>,
    robot: &Robot,
    vehicle: Option<&VehicleSpec>,
) -> Result<PlantModel, Issue> {
    let (bodies, transmissions, dof, inputs) = robot.plant_dims();
    let arm = if robot.mobile_layout().is_some() { "arm" } else { "robot" };
    let (departure, base) = match plant {
        None | Some(PlantSpec::Perfect) => (Departure::Perfect, None),
        Some(PlantSpec::Explicit {
            scaling,
            effects,
            base,
        }) => {
            if let Some(e) = scaling.alternating_error {
                if !(e.is_finite() && (0.0..1.0).contains(&e)) {
                    return Err(issue(
                        "plant.scaling.alternating_error",
                        format!("must be in [0, 1) (a relative error), got {e}"),
                    ));
                }
                if scaling.mass != 1.0 || scaling.inertia != 1.0 {
                    return Err(issue(
                        "plant.scaling.alternating_error",
                        "replaces the mass and inertia factors: leave `mass` and `inertia` at 1",
                    ));
                }
            }
            for (k, v) in [
                ("mass", scaling.mass),
                ("inertia", scaling.inertia),
                ("com", scaling.com),
                ("motor_gain", scaling.motor_gain),
                ("motor_inertia", scaling.motor_inertia),
                ("damping", scaling.damping),
            ] {
                nonnegative(&format!("plant.scaling.{k}"), v)?;
            }
            for (k, v, n, what) in [
                ("viscous", &effects.viscous, dof, "joints"),
                ("coulomb", &effects.coulomb, dof, "joints"),
                ("deadband", &effects.deadband, inputs, "inputs"),
            ] {
                if !v.is_empty() && v.len() != n {
                    return Err(issue(
                        format!("plant.effects.{k}"),
                        format!("has {} entries, the {arm} has {n} {what}", v.len()),
                    ));
                }
                for (i, x) in v.iter().enumerate() {
                    nonnegative(&format!("plant.effects.{k}[{i}]"), *x)?;
                }
            }
            if let Some(lag) = &effects.lag {
                if lag.len() != inputs {
                    return Err(issue(
                        "plant.effects.lag",
                        format!("has {} entries, the {arm} has {inputs} inputs", lag.len()),
                    ));
                }
                for (i, x) in lag.iter().enumerate() {
                    positive(&format!("plant.effects.lag[{i}]"), *x)?;
                }
            }
            if let Some(s) = effects.coulomb_smoothing {
                positive("plant.effects.coulomb_smoothing", s)?;
            }
            let mut s = Scaling::identity(bodies, transmissions);
            s.mass.fill(scaling.mass);
            s.inertia.fill(scaling.inertia);
            if let Some(e) = scaling.alternating_error {
                // 1 + e on even bodies, 1 − e on odd ones.
                for i in 0..bodies {
                    let f = if i % 2 == 0 { 1.0 + e } else { 1.0 - e };
                    s.mass[i] = f;
                    s.inertia[i] = f;
                }
            }
            s.com.fill(scaling.com);
            s.motor_gain.fill(scaling.motor_gain);
            s.motor_inertia.fill(scaling.motor_inertia);
            s.damping.fill(scaling.damping);
            let or = |v: &Vec<f64>, n: usize| if v.is_empty() { vec![0.0; n] } else { v.clone() };
            let effects = PlantEffects {
                viscous: or(&effects.viscous, dof),
                coulomb: or(&effects.coulomb, dof),
                coulomb_smoothing: effects.coulomb_smoothing.unwrap_or(DEFAULT_COULOMB_SMOOTHING),
                deadband: or(&effects.deadband, inputs),
                lag: effects.lag.clone(),
            };
            (Departure::Explicit { scaling: s, effects }, base.as_ref())
        }
        Some(PlantSpec::Ranges {
            scaling,
            effects,
            seed,
            base,
        }) => {
            let mut all = vec![
                ("scaling.mass", scaling.mass),
                ("scaling.inertia", scaling.inertia),
                ("scaling.com", scaling.com),
                ("scaling.motor_gain", scaling.motor_gain),
                ("scaling.motor_inertia", scaling.motor_inertia),
                ("scaling.damping", scaling.damping),
                ("effects.viscous", effects.viscous),
                ("effects.coulomb", effects.coulomb),
                ("effects.deadband", effects.deadband),
            ];
            if let Some(l) = effects.lag {
                all.push(("effects.lag", l));
            }
            for (k, [lo, hi]) in all {
                nonnegative(&format!("plant.{k}[0]"), lo)?;
                nonnegative(&format!("plant.{k}[1]"), hi)?;
                if lo > hi {
                    return Err(issue(
                        format!("plant.{k}"),
                        format!("range [{lo}, {hi}] has lo > hi"),
                    ));
                }
            }
            let r = |v: [f64; 2]| (v[0], v[1]);
            let ranges = UncertaintyRanges {
                scaling: ScalingRanges {
                    mass: r(scaling.mass),
                    inertia: r(scaling.inertia),
                    com: r(scaling.com),
                    motor_gain: r(scaling.motor_gain),
                    motor_inertia: r(scaling.motor_inertia),
                    damping: r(scaling.damping),
                },
                effects: EffectRanges {
                    viscous: r(effects.viscous),
                    coulomb: r(effects.coulomb),
                    deadband: r(effects.deadband),
                    lag: effects.lag.map(r),
                    coulomb_smoothing: DEFAULT_COULOMB_SMOOTHING,
                },
            };
            (Departure::Ranges { ranges, seed: *seed }, base.as_ref())
        }
    };
    let base = base_effects(base, robot)?;
    Ok(PlantModel {
        departure,
        base: BaseEffects {
            steering_stops: vehicle.is_none_or(|v| v.steering_stops),
            ..base
        },
    })
}

/// `[plant.base]` of a mobile manipulator.
fn base_effects(base: Option<&BaseEffectsSpec>, robot: &Robot) -> Result<BaseEffects, Issue> {
    let Some(b) = base else {
        return Ok(BaseEffects {
            lag: None,
            wheel_limits: false,
            steering_stops: true,
        });
    };
    let Some(layout) = robot.mobile_layout() else {
        return Err(issue(
            "plant.base",
            "applies to mobile manipulators only (give a [vehicle] table)",
        ));
    };
    if let Some(lag) = &b.lag {
        if lag.len() != layout.mobility {
            return Err(issue(
                "plant.base.lag",
                format!(
                    "has {} entries, the vehicle has δ_b = {} base velocities",
                    lag.len(),
                    layout.mobility
                ),
            ));
        }
        for (i, x) in lag.iter().enumerate() {
            positive(&format!("plant.base.lag[{i}]"), *x)?;
        }
    }
    Ok(BaseEffects {
        lag: b.lag.clone(),
        wheel_limits: b.wheel_limits,
        steering_stops: true,
    })
}
