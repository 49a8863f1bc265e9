//! Models from scenario specs that need more than parameter overrides: URDF arms
//! (`[robot] model = "urdf"`, issue 7), vehicles and mobile manipulators (`[vehicle]`,
//! Chapter 5, issue 5), and the mobile manipulator's start near the path (S7's).
//! Every failure is a [`super::load::Issue`] naming the key at fault.

use std::path::{Path, PathBuf};

use super::load::{Issue, issue, nearest};
use super::spec::{DriveSpec, RobotSpec, ShippedUrdf, VehicleKindName, VehicleSpec};
use crate::system::mobile::{MobileError, MobileManipulator, MobileSettings};
use crate::system::params::DEG;
use crate::system::urdf::{UrdfArm, UrdfError, UrdfOptions, load_urdf_str};
use crate::system::vehicle::{Vehicle, VehicleKind, VehicleLimits};
use crate::system::{MechanicalModel, MotorDrive};

/// The text of a shipped URDF (embedded, so built-ins run from any directory).
pub fn shipped_urdf(which: ShippedUrdf) -> &'static str {
    match which {
        ShippedUrdf::Panda => super::panda::PANDA_URDF,
        ShippedUrdf::Ur5 => super::ur5::UR5_URDF,
    }
}

/// The URDF text of a `model = "urdf"` robot and the key it came from.
fn urdf_source(robot: &RobotSpec, base: Option<&Path>) -> Result<(String, &'static str), Issue> {
    let RobotSpec::Urdf { urdf, file, .. } = robot else {
        return Err(issue("robot.model", "not a URDF robot"));
    };
    match (urdf, file) {
        (Some(_), Some(_)) => Err(issue(
            "robot.file",
            "give either `urdf` (a shipped URDF) or `file`, not both",
        )),
        (None, None) => Err(issue(
            "robot.urdf",
            "missing: give `urdf = \"panda\"` or `\"ur5\"` (shipped) or `file = \"my_arm.urdf\"`",
        )),
        (Some(w), None) => Ok((shipped_urdf(*w).to_string(), "robot.urdf")),
        (None, Some(f)) => {
            let resolved: PathBuf = base.map_or_else(|| PathBuf::from(f), |b| b.join(f));
            if !resolved.is_file() {
                return Err(issue(
                    "robot.file",
                    format!(
                        "URDF file {} not found (relative to the scenario file)",
                        resolved.display()
                    ),
                ));
            }
            let text = std::fs::read_to_string(&resolved)
                .map_err(|e| issue("robot.file", format!("cannot read {}: {e}", resolved.display())))?;
            Ok((text, "robot.file"))
        }
    }
}

/// The geared DC voltage drive of a [`DriveSpec::DcVoltage`] (defaults of
/// `panda::dc_drives`: J_m = 5e-5 kg·m², K_t = K_b = 0.05, R = 1 Ω, no friction, bound
/// from the URDF effort).
fn drive(d: &DriveSpec) -> MotorDrive {
    match d {
        DriveSpec::Torque { .. } => MotorDrive::torque(),
        DriveSpec::DcVoltage {
            gear_ratio,
            rotor_inertia,
            kt,
            kb,
            resistance,
            viscous,
            coulomb,
            input_limit,
            ..
        } => MotorDrive::voltage(
            *gear_ratio,
            rotor_inertia.unwrap_or(super::panda::DC_ROTOR_INERTIA),
            kt.unwrap_or(super::panda::DC_KT),
            kb.unwrap_or(super::panda::DC_KB),
            resistance.unwrap_or(super::panda::DC_RESISTANCE),
            viscous.unwrap_or(0.0),
            coulomb.unwrap_or(0.0),
            input_limit.unwrap_or(f64::INFINITY),
        ),
    }
}

fn check_drive(i: usize, d: &DriveSpec) -> Result<(), Issue> {
    let key = |k: &str| format!("robot.drives[{i}].{k}");
    if d.joints().is_empty() {
        return Err(issue(key("joints"), "names no joint"));
    }
    if let DriveSpec::DcVoltage {
        gear_ratio,
        rotor_inertia,
        kt,
        kb,
        resistance,
        viscous,
        coulomb,
        input_limit,
        ..
    } = d
    {
        for (k, v) in [
            ("gear_ratio", Some(*gear_ratio)),
            ("kt", *kt),
            ("resistance", *resistance),
            ("input_limit", input_limit.filter(|v| !v.is_infinite())),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return Err(issue(key(k), format!("must be finite and > 0, got {v}")));
            }
        }
        for (k, v) in [
            ("rotor_inertia", *rotor_inertia),
            ("kb", *kb),
            ("viscous", *viscous),
            ("coulomb", *coulomb),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return Err(issue(key(k), format!("must be finite and ≥ 0, got {v}")));
            }
        }
    }
    Ok(())
}

/// The [`UrdfOptions`] of a `model = "urdf"` robot.
pub fn urdf_options(robot: &RobotSpec) -> Result<UrdfOptions, Issue> {
    let RobotSpec::Urdf {
        tip_link,
        tip_offset,
        locked,
        drives,
        gravity,
        ..
    } = robot
    else {
        return Err(issue("robot.model", "not a URDF robot"));
    };
    let mut o = UrdfOptions {
        output_link: tip_link.clone(),
        ..UrdfOptions::default()
    };
    if let Some(t) = tip_offset {
        if let Some(i) = t.iter().position(|v| !v.is_finite()) {
            return Err(issue(format!("robot.tip_offset[{i}]"), "must be finite"));
        }
        o.offset = nalgebra::Vector3::new(t[0], t[1], t[2]);
    }
    if let Some(g) = gravity {
        if !(g.is_finite() && *g >= 0.0) {
            return Err(issue("robot.gravity", format!("must be ≥ 0 m/s², got {g}")));
        }
        o.gravity = nalgebra::Vector3::new(0.0, 0.0, -g);
    }
    for (name, v) in locked {
        if !v.is_finite() {
            return Err(issue(format!("robot.locked.{name}"), "must be finite (rad or m)"));
        }
        o.locked.push((name.clone(), *v));
    }
    let mut seen: Vec<&str> = Vec::new();
    for (i, d) in drives.iter().enumerate() {
        check_drive(i, d)?;
        for (j, name) in d.joints().iter().enumerate() {
            if seen.contains(&name.as_str()) {
                return Err(issue(
                    format!("robot.drives[{i}].joints[{j}]"),
                    format!("joint `{name}` has two drives"),
                ));
            }
            if locked.contains_key(name) {
                return Err(issue(
                    format!("robot.drives[{i}].joints[{j}]"),
                    format!("joint `{name}` is locked; a locked joint takes no drive"),
                ));
            }
            seen.push(name);
            o.drives.push((name.clone(), drive(d)));
        }
    }
    Ok(o)
}

/// " (did you mean `x`?)" for a name among `names`.
fn suggest(word: &str, names: &[String]) -> String {
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    match nearest(word, &refs) {
        Some(n) => format!("; did you mean `{n}`?"),
        None => String::new(),
    }
}

/// Loads the URDF arm of `robot` (paths relative to `base`), mapping [`UrdfError`]s to
/// the key at fault with the URDF's element named, and suggesting the nearest link or
/// joint name for an unknown one.
pub fn load_urdf(robot: &RobotSpec, base: Option<&Path>) -> Result<UrdfArm, Issue> {
    let (text, source_key) = urdf_source(robot, base)?;
    let options = urdf_options(robot)?;
    load_urdf_str(&text, &options).map_err(|e| {
        let parsed = urdf_rs::read_from_string(&text).ok();
        let links: Vec<String> = parsed
            .as_ref()
            .map(|r| r.links.iter().map(|l| l.name.clone()).collect())
            .unwrap_or_default();
        let joints: Vec<String> = parsed
            .as_ref()
            .map(|r| r.joints.iter().map(|j| j.name.clone()).collect())
            .unwrap_or_default();
        match &e {
            UrdfError::OutputLink { link, .. } => {
                issue("robot.tip_link", format!("{e}{}", suggest(link, &links)))
            }
            UrdfError::BadJointOption {
                what: "locked", name, ..
            } => issue(
                format!("robot.locked.{name}"),
                format!("{e} in the URDF{}", suggest(name, &joints)),
            ),
            UrdfError::BadJointOption { name, .. } => {
                let at = match robot {
                    RobotSpec::Urdf { drives, .. } => drives
                        .iter()
                        .enumerate()
                        .find_map(|(i, d)| {
                            d.joints()
                                .iter()
                                .position(|j| j == name)
                                .map(|j| format!("robot.drives[{i}].joints[{j}]"))
                        })
                        .unwrap_or_else(|| "robot.drives".into()),
                    _ => "robot.drives".into(),
                };
                issue(at, format!("{e} in the URDF{}", suggest(name, &joints)))
            }
            _ => issue(source_key, e.to_string()),
        }
    })
}

/// The vehicle of `[vehicle]`: the class's defaults with the file's overrides.
pub fn vehicle(spec: &VehicleSpec) -> Result<Vehicle, Issue> {
    use VehicleKindName as K;
    let k = spec.kind;
    let steer = matches!(k, K::CarLike | K::TwoSteering);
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
            steer,
            "car_like and two_steering",
        ),
        (
            "half_span",
            spec.half_span.is_some(),
            k == K::Omnidirectional,
            "omnidirectional",
        ),
        ("steer_min", spec.steer_min.is_some(), steer, steering),
        ("steer_max", spec.steer_max.is_some(), steer, steering),
        ("steer_rate", spec.steer_rate.is_some(), steer, steering),
    ];
    for (key, set, ok, who) in class_keys {
        if set && !ok {
            return Err(issue(format!("vehicle.{key}"), format!("applies to {who} only")));
        }
    }
    let sixty = 60.0 * DEG;
    let (kind, mut limits) = match k {
        K::Unicycle => {
            let h = Vehicle::husky();
            (*h.kind(), h.limits().clone())
        }
        K::CarLike => {
            let c = Vehicle::example6_car();
            (*c.kind(), c.limits().clone())
        }
        K::Omnidirectional => (
            VehicleKind::Omnidirectional {
                half_span: 0.5,
                wheel_radius: 0.1,
            },
            VehicleLimits {
                speed: vec![1.0, 1.0, 2.0],
                wheel_speed: 20.0,
                steer_min: Vec::new(),
                steer_max: Vec::new(),
                steer_rate: Vec::new(),
            },
        ),
        K::TwoSteering => (
            VehicleKind::TwoSteering {
                length: 1.0,
                wheel_radius: 0.15,
            },
            VehicleLimits {
                speed: vec![1.0],
                wheel_speed: 10.0,
                steer_min: vec![-sixty; 2],
                steer_max: vec![sixty; 2],
                steer_rate: vec![1.5; 2],
            },
        ),
    };
    let kind = match kind {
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
        let hint = if lo.abs() > std::f64::consts::TAU || hi.abs() > std::f64::consts::TAU {
            " (angles are in radians: did you give degrees?)"
        } else {
            ""
        };
        if !(lo < hi && lo > -std::f64::consts::FRAC_PI_2 && hi < std::f64::consts::FRAC_PI_2) {
            return Err(issue(
                format!("vehicle.steer_max[{i}]"),
                format!("steering range [{lo}, {hi}] must be non-empty inside (−π/2, π/2) rad{hint}"),
            ));
        }
    }
    Vehicle::new(kind, limits).map_err(|e| issue("vehicle", e.to_string()))
}

/// The [`MobileSettings`] of `[vehicle]` (no orientation coordinates: p ≤ 3).
pub fn mobile_settings(spec: &VehicleSpec, mobility: usize) -> MobileSettings {
    MobileSettings {
        rho: spec.rho,
        p: spec.p,
        orientation: Vec::new(),
        mount_offset: spec.mount_offset,
        mount_yaw: spec.mount_yaw,
        base_input_limit: spec
            .base_input_limit
            .clone()
            .unwrap_or_else(|| vec![20.0; mobility]),
    }
}

/// `arm` mounted on the vehicle of `spec`: [`MobileManipulator::new`]'s errors (the
/// dexterity condition, Assumption 2.2.1, for the requested p; p out of range; ρ not
/// finite) on the key at fault.
pub fn mount<A: MechanicalModel>(arm: A, spec: &VehicleSpec) -> Result<MobileManipulator<A>, Issue> {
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
    let settings = mobile_settings(spec, v.mobility());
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

/// Where the base must be for the tool, at `h` in the arm's base frame, to be at `y0`
/// when the base heading is `theta`: y₁₂ = R(θ)(R(φ)h₁₂ + p_m) + x_b solved for x_b
/// (the output (2.15)/(5.5)).
pub fn base_for_tool(settings: &MobileSettings, y0: [f64; 2], theta: f64, h: &[f64]) -> [f64; 3] {
    let (sp, cp) = settings.mount_yaw.sin_cos();
    let pm = settings.mount_offset;
    let hb = [cp * h[0] - sp * h[1] + pm[0], sp * h[0] + cp * h[1] + pm[1]];
    let (s, c) = theta.sin_cos();
    [
        y0[0] - (c * hb[0] - s * hb[1]),
        y0[1] - (s * hb[0] + c * hb[1]),
        theta,
    ]
}

/// The outline of the base in its body frame (m), for the reports' snapshots: a
/// rectangle around the wheels (the car from its rear axle to past the front axle).
pub fn footprint(v: &Vehicle) -> Vec<[f64; 2]> {
    let rect = |x0: f64, x1: f64, w: f64| vec![[x0, -w], [x1, -w], [x1, w], [x0, w]];
    match *v.kind() {
        VehicleKind::Unicycle { track, wheel_radius } => {
            let half = wheel_radius * 2.5;
            rect(-half, half, 0.5 * track + 0.05)
        }
        VehicleKind::CarLike { length, track, .. } => rect(-0.2, length + 0.2, 0.5 * track + 0.05),
        VehicleKind::Omnidirectional { half_span, .. } => {
            let a = 0.6 * half_span;
            rect(-a, a, 0.4 * half_span)
        }
        VehicleKind::TwoSteering { length, .. } => rect(-0.5 * length - 0.15, 0.5 * length + 0.15, 0.3),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::mobile::world_output;

    fn spec(kind: VehicleKindName) -> VehicleSpec {
        toml::from_str(&format!(
            "kind = \"{}\"",
            serde_json::to_value(kind).expect("name").as_str().expect("str")
        ))
        .expect("vehicle spec")
    }

    /// base_for_tool inverts the output (2.15)/(5.5): the world output of the arm point h
    /// at the computed base pose is y0.
    #[test]
    fn the_base_placement_puts_the_tool_on_its_target() {
        for (yaw, offset, theta) in [
            (-1.2, [0.3, -0.1], 0.4),
            (0.0, [0.0, 0.0], -2.9),
            (2.0, [1.0, 0.2], 3.1),
        ] {
            let settings = MobileSettings {
                rho: -10.0,
                p: 3,
                orientation: Vec::new(),
                mount_offset: offset,
                mount_yaw: yaw,
                base_input_limit: vec![1.0, 1.0],
            };
            let h = [0.45, -0.2, 0.4];
            let y0 = [1.3, -0.7];
            let pose = base_for_tool(&settings, y0, theta, &h);
            assert_eq!(pose[2], theta);
            let mut y = [0.0; 3];
            world_output(&settings, &h, &pose, &mut y);
            assert!(
                (y[0] - y0[0]).abs() < 1e-12 && (y[1] - y0[1]).abs() < 1e-12,
                "{y:?} vs {y0:?}"
            );
            assert_eq!(y[2], h[2]);
        }
    }

    /// Unset keys keep the class's defaults: the unicycle is the Husky, the car Example 6's.
    #[test]
    fn vehicle_defaults_are_the_builders() {
        assert_eq!(
            vehicle(&spec(VehicleKindName::Unicycle)).expect("unicycle"),
            Vehicle::husky()
        );
        assert_eq!(
            vehicle(&spec(VehicleKindName::CarLike)).expect("car"),
            Vehicle::example6_car()
        );
        for k in [VehicleKindName::Omnidirectional, VehicleKindName::TwoSteering] {
            let v = vehicle(&spec(k)).expect("vehicle");
            assert_eq!(v.mobility() + v.steerability(), 3, "{k:?}");
            assert_eq!(footprint(&v).len(), 4);
        }
        let mut s = spec(VehicleKindName::CarLike);
        s.length = Some(2.0);
        s.steer_max = Some(vec![0.5]);
        let v = vehicle(&s).expect("car");
        assert!(matches!(v.kind(), VehicleKind::CarLike { length, .. } if *length == 2.0));
        assert_eq!(v.limits().steer_max, vec![0.5]);
        s.half_span = Some(1.0);
        assert_eq!(vehicle(&s).expect_err("half_span").key, "vehicle.half_span");
    }
}
