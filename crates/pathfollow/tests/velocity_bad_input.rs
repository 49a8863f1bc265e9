//! Bad settings of velocity-commanded arms are refused with typed errors that name the
//! setting: lags, rate and acceleration limits, position gains, the law's gains, the
//! bias, the weights and the streaming period.

mod common;

use pathfollow::control::ControlError;
use pathfollow::control::outer::SpeedProfile;
use pathfollow::control::velocity::{
    PositionStreaming, VelocityBias, VelocityFollower, VelocitySettings, VelocityTransversal,
};
use pathfollow::sim::ConstantInput;
use pathfollow::system::ArmModel;
use pathfollow::system::kinematic::{
    CommandInterface, KinematicError, KinematicPlant, KinematicPlantSettings, VelocityResponse,
};
use pathfollow::system::urdf::{ShippedUrdf, UrdfOptions, load_urdf_str};

fn ur5() -> ArmModel {
    load_urdf_str(
        ShippedUrdf::Ur5.text(),
        &UrdfOptions {
            output_link: Some("ee_link".into()),
            ..Default::default()
        },
    )
    .expect("UR5")
    .model
}

fn plant_error(settings: KinematicPlantSettings) -> KinematicError {
    KinematicPlant::new(ur5(), settings).expect_err("refused")
}

#[test]
fn a_lag_that_is_not_positive_is_refused_naming_the_joint() {
    for bad in [0.0, -0.03, f64::NAN, f64::INFINITY] {
        let mut tau = vec![0.03; 6];
        tau[2] = bad;
        let e = plant_error(KinematicPlantSettings {
            response: VelocityResponse::Lag { tau },
            ..KinematicPlantSettings::ideal(vec![3.0; 6])
        });
        println!("lag {bad}: {e}");
        assert!(
            matches!(
                e,
                KinematicError::NonPositiveLag {
                    setting: "response.tau",
                    joint: 2,
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().contains("response.tau"), "{e}");
    }
    let e = plant_error(KinematicPlantSettings::lagged(vec![3.0; 6], 0.0, None));
    assert!(
        matches!(e, KinematicError::NonPositiveLag { joint: 0, .. }),
        "{e:?}"
    );
    let e = plant_error(KinematicPlantSettings {
        response: VelocityResponse::Lag { tau: vec![0.03; 5] },
        ..KinematicPlantSettings::ideal(vec![3.0; 6])
    });
    assert!(
        matches!(
            e,
            KinematicError::Dimension {
                setting: "response.tau",
                expected: 6,
                found: 5
            }
        ),
        "{e:?}"
    );
}

#[test]
fn limits_that_are_not_positive_are_refused_naming_the_setting() {
    for bad in [0.0, -1.0, f64::NAN] {
        let mut v = vec![3.0; 6];
        v[4] = bad;
        let e = plant_error(KinematicPlantSettings::ideal(v));
        println!("velocity limit {bad}: {e}");
        assert!(
            matches!(
                e,
                KinematicError::NonPositiveLimit {
                    setting: "velocity_limits",
                    joint: 4,
                    ..
                }
            ),
            "{e:?}"
        );
        let mut a = vec![5.0; 6];
        a[1] = bad;
        let e = plant_error(KinematicPlantSettings::lagged(vec![3.0; 6], 0.03, Some(a)));
        println!("acceleration limit {bad}: {e}");
        assert!(
            matches!(
                e,
                KinematicError::NonPositiveLimit {
                    setting: "acceleration_limits",
                    joint: 1,
                    ..
                }
            ),
            "{e:?}"
        );
        let e = plant_error(KinematicPlantSettings {
            command: CommandInterface::Position {
                gain: vec![30.0, 30.0, 30.0, bad, 30.0, 30.0],
            },
            ..KinematicPlantSettings::lagged(vec![3.0; 6], 0.03, None)
        });
        println!("position gain {bad}: {e}");
        assert!(
            matches!(
                e,
                KinematicError::NonPositiveGain {
                    setting: "command.gain",
                    joint: 3,
                    ..
                }
            ),
            "{e:?}"
        );
    }
    // +∞ means no limit and is accepted.
    KinematicPlant::new(ur5(), KinematicPlantSettings::ideal(vec![f64::INFINITY; 6])).expect("unlimited");
    // The ideal response has no acceleration to limit.
    let e = plant_error(KinematicPlantSettings {
        acceleration_limits: Some(vec![5.0; 6]),
        ..KinematicPlantSettings::ideal(vec![3.0; 6])
    });
    println!("{e}");
    assert!(
        matches!(
            e,
            KinematicError::Incompatible {
                setting: "acceleration_limits",
                ..
            }
        ),
        "{e:?}"
    );
    let e = plant_error(KinematicPlantSettings::ideal(vec![3.0; 7]));
    assert!(
        matches!(
            e,
            KinematicError::Dimension {
                setting: "velocity_limits",
                expected: 6,
                found: 7
            }
        ),
        "{e:?}"
    );
}

fn settings() -> VelocitySettings {
    VelocitySettings::new(
        SpeedProfile::Constant { speed: 0.1 },
        VelocityTransversal::uniform(2, 20.0, 100.0),
    )
}

fn follower_error(settings: &VelocitySettings, v_max: &[f64]) -> ControlError {
    let path = common::path3(&common::scenario("UR5"));
    match VelocityFollower::new(ur5(), path, settings, v_max) {
        Ok(_) => panic!("{settings:?} with bounds {v_max:?} was accepted"),
        Err(e) => e,
    }
}

#[test]
fn bad_controller_settings_are_refused_naming_the_setting() {
    let v = vec![3.0; 6];
    let mut cases: Vec<(&str, VelocitySettings, Vec<f64>)> = Vec::new();
    for bad in [0.0, -1.0, f64::NAN] {
        let mut s = settings();
        s.transversal.k[1] = bad;
        cases.push(("transversal.k", s, v.clone()));
        let mut bounds = v.clone();
        bounds[0] = bad;
        cases.push(("velocity_limits", settings(), bounds));
        let mut s = settings();
        s.weights = vec![1.0, 1.0, bad, 1.0, 1.0, 1.0];
        cases.push(("weights", s, v.clone()));
        let mut s = settings();
        s.transversal.integral_window = Some(bad);
        cases.push(("transversal.integral_window", s, v.clone()));
    }
    for bad in [-1.0, f64::NAN] {
        let mut s = settings();
        s.transversal.ki[0] = bad;
        cases.push(("transversal.ki", s, v.clone()));
        let mut s = settings();
        s.lag_compensation = Some(bad);
        cases.push(("lag_compensation", s, v.clone()));
        let mut s = settings();
        s.singular_threshold = bad;
        cases.push(("singular_threshold", s, v.clone()));
        let mut s = settings();
        s.bias = VelocityBias::JointLimits { speed: bad };
        cases.push(("bias.speed", s, v.clone()));
        let mut s = settings();
        s.bias = VelocityBias::Preferred {
            gains: vec![1.0, bad, 1.0, 1.0, 1.0, 1.0],
            positions: vec![0.0; 6],
        };
        cases.push(("bias.gains", s, v.clone()));
    }
    let mut s = settings();
    s.transversal.k = vec![20.0];
    cases.push(("transversal.k", s, v.clone()));
    let mut s = settings();
    s.speed = SpeedProfile::SmoothStart {
        speed: 0.1,
        rise_time: 0.0,
    };
    cases.push(("speed", s, v.clone()));
    let mut s = settings();
    s.bias = VelocityBias::PreferredRanges {
        speed: 0.5,
        ranges: vec![(2, -4.0, 1.0)],
    };
    cases.push(("bias.ranges", s, v.clone()));
    let mut s = settings();
    s.bias = VelocityBias::PreferredRanges {
        speed: 0.5,
        ranges: vec![(6, -1.0, 1.0)],
    };
    cases.push(("bias.ranges", s, v.clone()));
    cases.push(("velocity_limits", settings(), vec![3.0; 5]));
    for (name, s, bounds) in &cases {
        let e = follower_error(s, bounds);
        println!("{name}: {e}");
        assert!(e.to_string().contains(name), "{name}: {e}");
    }
}

#[test]
fn a_streaming_period_that_is_not_positive_is_refused() {
    for bad in [0.0, -0.002, f64::NAN, f64::INFINITY] {
        let e = PositionStreaming::new(ConstantInput { u: vec![0.0; 2] }, bad, &[-1.0; 2], &[1.0; 2])
            .expect_err("refused");
        println!("period {bad}: {e}");
        assert!(e.to_string().contains("streaming.period"), "{e}");
    }
    let e = PositionStreaming::new(
        ConstantInput { u: vec![0.0; 2] },
        0.002,
        &[1.0, -1.0],
        &[0.0, 1.0],
    )
    .expect_err("refused");
    assert!(e.to_string().contains("joint 0"), "{e}");
}
