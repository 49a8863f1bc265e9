//! `[vehicle]`: the wheeled base a mobile manipulator's arm rides on (§2.2, Chapter 5) —
//! the schema, and the vehicle and the arm mounted on it that it builds.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::checks::{minus_ten, radians_hint, three, yes};
use crate::source::{Issue, issue};
use crate::system::MechanicalModel;
use crate::system::mobile::{MobileError, MobileManipulator, MobileSettings};
use crate::system::vehicle::{Vehicle, VehicleClass, VehicleKind};

/// `[vehicle]`: the wheeled base of a mobile manipulator (§2.2, Chapter 5). Unset keys
/// keep the defaults of `kind`. The state is x = (q, x_b, y_b, θ, σ | q̇, γ_b, 0) and the
/// input u = (u_arm, u_b, γ_s) (5.2)–(5.6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// The wheel-configuration class.
    pub kind: VehicleClass,
    /// Unicycle, car-like: distance between the driven wheels (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track: Option<f64>,
    /// Wheel radius (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_radius: Option<f64>,
    /// Car-like: length l between the axles; two-steering: between the steered wheels (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// Omnidirectional: half the wheelbase plus half the track (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_span: Option<f64>,
    /// Bounds |γ_b,i| of the body velocities (δ_b entries; m/s or rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<Vec<f64>>,
    /// Largest wheel angular speed (rad/s) of the real base.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_speed: Option<f64>,
    /// Steering angle lower limits (δ_s entries; rad, inside (−π/2, π/2)).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steer_min: Option<Vec<f64>>,
    /// Steering angle upper limits (δ_s entries; rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steer_max: Option<Vec<f64>>,
    /// Steering-rate bounds |γ_s,i| (δ_s entries; rad/s): inputs of (5.3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steer_rate: Option<Vec<f64>>,
    /// ρ of the dynamic extension γ̇_b = ργ_b + u_b (5.1) (1/s; default −10). ρ ≥ 0 runs
    /// with a warning: the internal dynamics (base heading) may grow without bound.
    #[serde(default = "minus_ten")]
    pub rho: f64,
    /// Output dimension p of (2.15)/(5.5): 2 (the plane) or 3 (default).
    #[serde(default = "three")]
    pub p: usize,
    /// Position p_m of the arm's base frame on the body (m; default 0, 0: the base's
    /// reference point, the middle of the driven axle).
    #[serde(default)]
    pub mount_offset: [f64; 2],
    /// Yaw φ of the arm's base frame on the body (rad; default 0).
    #[serde(default)]
    pub mount_yaw: f64,
    /// Symmetric bounds on u_b (δ_b entries; m/s² or rad/s²; default 20 each).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_input_limit: Option<Vec<f64>>,
    /// The plant's steering stops at its limits (σ̇ = 0 against a stop; default true).
    #[serde(default = "yes")]
    pub steering_stops: bool,
}

/// The vehicle of `[vehicle]`: the class's defaults ([`Vehicle::default_of`]) with the
/// file's overrides.
fn vehicle(spec: &VehicleSpec) -> Result<Vehicle, Issue> {
    use crate::system::vehicle::VehicleClass as K;
    let k = spec.kind;
    let steering = "vehicles with steering (car_like, two_steering)";
    // (key, given in the file, meaningful for this class, the classes it applies to)
    let class_keys = [
        (
            "track",
            spec.track.is_some(),
            matches!(k, K::Unicycle | K::CarLike),
            "unicycle and car_like",
        ),
        (
            "length",
            spec.length.is_some(),
            k.steers(),
            "car_like and two_steering",
        ),
        (
            "half_span",
            spec.half_span.is_some(),
            k == K::Omnidirectional,
            "omnidirectional",
        ),
        ("steer_min", spec.steer_min.is_some(), k.steers(), steering),
        ("steer_max", spec.steer_max.is_some(), k.steers(), steering),
        ("steer_rate", spec.steer_rate.is_some(), k.steers(), steering),
    ];
    for (key, set, ok, who) in class_keys {
        if set && !ok {
            return Err(issue(format!("vehicle.{key}"), format!("applies to {who} only")));
        }
    }
    let defaults = Vehicle::default_of(k);
    let mut limits = defaults.limits().clone();
    let kind = match *defaults.kind() {
        VehicleKind::Unicycle { track, wheel_radius } => VehicleKind::Unicycle {
            track: spec.track.unwrap_or(track),
            wheel_radius: spec.wheel_radius.unwrap_or(wheel_radius),
        },
        VehicleKind::CarLike {
            length,
            track,
            wheel_radius,
        } => VehicleKind::CarLike {
            length: spec.length.unwrap_or(length),
            track: spec.track.unwrap_or(track),
            wheel_radius: spec.wheel_radius.unwrap_or(wheel_radius),
        },
        VehicleKind::Omnidirectional {
            half_span,
            wheel_radius,
        } => VehicleKind::Omnidirectional {
            half_span: spec.half_span.unwrap_or(half_span),
            wheel_radius: spec.wheel_radius.unwrap_or(wheel_radius),
        },
        VehicleKind::TwoSteering { length, wheel_radius } => VehicleKind::TwoSteering {
            length: spec.length.unwrap_or(length),
            wheel_radius: spec.wheel_radius.unwrap_or(wheel_radius),
        },
    };
    for (name, v) in [
        ("track", spec.track),
        ("wheel_radius", spec.wheel_radius),
        ("length", spec.length),
        ("half_span", spec.half_span),
        ("wheel_speed", spec.wheel_speed),
    ] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            return Err(issue(
                format!("vehicle.{name}"),
                format!("must be finite and > 0, got {v}"),
            ));
        }
    }
    let (db, ds) = (kind.mobility(), kind.steerability());
    let sized = |name: &str, v: &Option<Vec<f64>>, n: usize, what: &str| -> Result<(), Issue> {
        match v {
            Some(v) if v.len() != n => Err(issue(
                format!("vehicle.{name}"),
                format!("has {} entries, the {k:?} vehicle has {what} = {n}", v.len()),
            )),
            Some(v) => match v.iter().position(|x| !x.is_finite()) {
                Some(i) => Err(issue(format!("vehicle.{name}[{i}]"), "must be finite")),
                None => Ok(()),
            },
            None => Ok(()),
        }
    };
    sized("speed", &spec.speed, db, "δ_b")?;
    sized("base_input_limit", &spec.base_input_limit, db, "δ_b")?;
    sized("steer_min", &spec.steer_min, ds, "δ_s")?;
    sized("steer_max", &spec.steer_max, ds, "δ_s")?;
    sized("steer_rate", &spec.steer_rate, ds, "δ_s")?;
    for (name, v) in [
        ("speed", &spec.speed),
        ("steer_rate", &spec.steer_rate),
        ("base_input_limit", &spec.base_input_limit),
    ] {
        if let Some(i) = v.as_ref().and_then(|v| v.iter().position(|x| *x <= 0.0)) {
            return Err(issue(format!("vehicle.{name}[{i}]"), "must be > 0"));
        }
    }
    if let Some(v) = &spec.speed {
        limits.speed = v.clone();
    }
    if let Some(v) = spec.wheel_speed {
        limits.wheel_speed = v;
    }
    if let Some(v) = &spec.steer_min {
        limits.steer_min = v.clone();
    }
    if let Some(v) = &spec.steer_max {
        limits.steer_max = v.clone();
    }
    if let Some(v) = &spec.steer_rate {
        limits.steer_rate = v.clone();
    }
    for i in 0..ds {
        let (lo, hi) = (limits.steer_min[i], limits.steer_max[i]);
        if !(lo < hi && lo > -std::f64::consts::FRAC_PI_2 && hi < std::f64::consts::FRAC_PI_2) {
            return Err(issue(
                format!("vehicle.steer_max[{i}]"),
                format!(
                    "steering range [{lo}, {hi}] must be non-empty inside (−π/2, π/2) rad{}",
                    radians_hint(&[lo, hi])
                ),
            ));
        }
    }
    Vehicle::new(kind, limits).map_err(|e| issue("vehicle", e.to_string()))
}

/// `arm` mounted on the vehicle of `spec`: [`MobileManipulator::new`]'s errors (the
/// dexterity condition, Assumption 2.2.1, for the requested p; p out of range; ρ not
/// finite) on the key at fault.
pub(super) fn mount<A: MechanicalModel>(arm: A, spec: &VehicleSpec) -> Result<MobileManipulator<A>, Issue> {
    let v = vehicle(spec)?;
    if !(spec.p == 2 || spec.p == 3) {
        return Err(issue(
            "vehicle.p",
            format!(
                "must be 2 or 3 (the output (2.15)/(5.5) in the plane or in space), got {}",
                spec.p
            ),
        ));
    }
    if let Some(i) = spec.mount_offset.iter().position(|x| !x.is_finite()) {
        return Err(issue(format!("vehicle.mount_offset[{i}]"), "must be finite"));
    }
    let settings = MobileSettings {
        rho: spec.rho,
        p: spec.p,
        orientation: Vec::new(),
        mount_offset: spec.mount_offset,
        mount_yaw: spec.mount_yaw,
        base_input_limit: spec
            .base_input_limit
            .clone()
            .unwrap_or_else(|| vec![20.0; v.mobility()]),
    };
    MobileManipulator::new(arm, v, settings).map_err(|e| {
        let key = match &e {
            MobileError::Dexterity { .. } | MobileError::OutputDimension { .. } => "vehicle.p",
            MobileError::Damping(_) => "vehicle.rho",
            MobileError::Orientation { .. } => "vehicle.p",
            MobileError::System(_) => "vehicle",
        };
        issue(key, e.to_string())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::vehicle::VehicleClass;

    fn spec(kind: VehicleClass) -> VehicleSpec {
        toml::from_str(&format!(
            "kind = \"{}\"",
            serde_json::to_value(kind).expect("name").as_str().expect("str")
        ))
        .expect("vehicle spec")
    }

    /// Unset keys keep the class's defaults: the unicycle is the Husky, the car Example 6's.
    #[test]
    fn vehicle_defaults_are_the_classes() {
        assert_eq!(
            vehicle(&spec(VehicleClass::Unicycle)).expect("unicycle"),
            Vehicle::husky()
        );
        assert_eq!(
            vehicle(&spec(VehicleClass::CarLike)).expect("car"),
            Vehicle::example6_car()
        );
        for k in [VehicleClass::Omnidirectional, VehicleClass::TwoSteering] {
            let v = vehicle(&spec(k)).expect("vehicle");
            assert_eq!(v.mobility() + v.steerability(), 3, "{k:?}");
            assert_eq!(v.footprint().len(), 4);
        }
        let mut s = spec(VehicleClass::CarLike);
        s.length = Some(2.0);
        s.steer_max = Some(vec![0.5]);
        let v = vehicle(&s).expect("car");
        assert!(matches!(v.kind(), VehicleKind::CarLike { length, .. } if *length == 2.0));
        assert_eq!(v.limits().steer_max, vec![0.5]);
        s.half_span = Some(1.0);
        assert_eq!(vehicle(&s).expect_err("half_span").key, "vehicle.half_span");
    }
}
