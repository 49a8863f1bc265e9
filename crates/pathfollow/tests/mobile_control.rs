//! The decoupling on a perfect mobile manipulator (Chapter 5): in the ideal continuous
//! loop ξ1 follows the designed linear response off the path (E1/E6 exactness), and bad
//! input — dexterity, preferred ranges, ρ — gives typed errors or warnings.

mod common;

use pathfollow::control::continuous::simulate_continuous;
use pathfollow::control::outer::{SpeedProfile, TangentialLaw, TransversalLaw};
use pathfollow::control::redundancy::BiasSettings;
use pathfollow::control::{ControlError, ControllerSettings, PathFollower};
use pathfollow::path::{Curve, Vector};
use pathfollow::system::mobile::{MobileError, MobileManipulator, MobileSettings, MobileWarning};
use pathfollow::system::params::DEG;
use pathfollow::system::vehicle::{Vehicle, VehicleKind, VehicleLimits};
use pathfollow::system::{DynamicsTerms, KinematicsTerms, Limits, MechanicalModel, SystemError};

const KP: f64 = 16.0;
const KD: f64 = 8.0;

fn pd_settings() -> ControllerSettings {
    let mut s = common::settings(&common::scenario("S7"));
    s.tangential = TangentialLaw::SpeedPi {
        kp: 4.0,
        ki: 4.0,
        reference: SpeedProfile::Constant { speed: 0.1 },
    };
    s.transversal = TransversalLaw::Pd {
        kp: vec![KP; 2],
        kd: vec![KD; 2],
    };
    s.saturate = false;
    s
}

fn designed_xi(x0: f64, v0: f64, t: f64) -> f64 {
    let w = KD / 2.0;
    (x0 + (v0 + w * x0) * t) * (-w * t).exp()
}

#[test]
fn xi_follows_the_designed_response_on_a_perfect_mobile_model() {
    let s7 = common::scenario("S7");
    let sys = common::mobile_cpm(&s7);
    let path = common::path3(&s7);
    // The S7 start (3 cm off the path), base moving at 5 cm/s.
    let mut x0 = common::sim(&s7).x0.clone();
    let l = sys.layout();
    x0[l.base_velocity()] = 0.05;
    let limits = sys.limits().clone();
    let mut controller =
        PathFollower::new(sys.clone(), path, &pd_settings(), &limits, l.config_dim()).expect("controller");
    let samples = simulate_continuous(&mut controller, &sys, &x0, 1.5, 2e-4, 10).expect("closed loop");
    let first = samples[0].report.tube;
    for axis in 1..=2 {
        let (x, v) = (first.yhat[axis], first.yhat_dot[axis]);
        let scale = samples
            .iter()
            .fold(1e-3f64, |m, s| m.max(designed_xi(x, v, s.t).abs()));
        let worst = samples.iter().fold(0.0f64, |m, s| {
            m.max((s.report.tube.yhat[axis] - designed_xi(x, v, s.t)).abs())
        });
        println!(
            "mobile exactness, axis {axis}: ξ1(0) = {x:.4}, max |ξ1 − designed| / scale = {:.3e}",
            worst / scale
        );
        assert!(worst / scale < 1e-6, "axis {axis}: {:e}", worst / scale);
    }
    assert!(
        first.yhat[1].abs().max(first.yhat[2].abs()) > 0.02,
        "the start must be off the path"
    );
}

/// A one-joint arm with a four-component output: not dexterous enough on a car.
#[derive(Debug, Clone)]
struct OneJoint {
    limits: Limits,
}

impl MechanicalModel for OneJoint {
    type Workspace = ();
    fn dof(&self) -> usize {
        1
    }
    fn input_dim(&self) -> usize {
        1
    }
    fn output_dim(&self) -> usize {
        4
    }
    fn workspace(&self) {}
    fn limits(&self) -> &Limits {
        &self.limits
    }
    fn dynamics_terms(
        &self,
        _: &mut (),
        _: &[f64],
        _: &[f64],
        out: &mut DynamicsTerms,
    ) -> Result<(), SystemError> {
        out.mass[(0, 0)] = 1.0;
        out.bias[0] = 0.0;
        out.input[(0, 0)] = 1.0;
        Ok(())
    }
    fn kinematics_terms(
        &self,
        _: &mut (),
        q: &[f64],
        _: &[f64],
        out: &mut KinematicsTerms,
    ) -> Result<(), SystemError> {
        out.y.copy_from_slice(&[q[0].cos(), q[0].sin(), 0.4, q[0]]);
        Ok(())
    }
    fn gravity(&self, _: &mut (), _: &[f64], out: &mut nalgebra::DVector<f64>) -> Result<(), SystemError> {
        out.fill(0.0);
        Ok(())
    }
    fn potential_energy(&self, _: &mut (), _: &[f64]) -> Result<f64, SystemError> {
        Ok(0.0)
    }
}

fn mobile_settings(rho: f64, p: usize) -> MobileSettings {
    MobileSettings {
        rho,
        p,
        orientation: Vec::new(),
        mount_offset: [0.0; 2],
        mount_yaw: 0.0,
        base_input_limit: vec![5.0],
    }
}

#[test]
fn bad_input_gives_typed_errors_and_warnings() {
    let arm = OneJoint {
        limits: Limits::symmetric_inputs(vec![-1.0], vec![1.0], 1, 1.0).expect("limits"),
    };
    // Assumption 2.2.1: N + δ_b = 1 + 1 < p = 3 on the car.
    let e =
        MobileManipulator::new(arm.clone(), Vehicle::example6_car(), mobile_settings(-1.0, 3)).unwrap_err();
    assert!(
        matches!(
            e,
            MobileError::Dexterity {
                dof: 1,
                mobility: 1,
                p: 3
            }
        ),
        "{e}"
    );
    println!("dexterity: {e}");
    // p = 2 is dexterous (1 + 1 ≥ 2).
    assert!(MobileManipulator::new(arm.clone(), Vehicle::example6_car(), mobile_settings(-1.0, 2)).is_ok());
    // p beyond the arm's output.
    let e =
        MobileManipulator::new(arm.clone(), Vehicle::example6_car(), mobile_settings(-1.0, 5)).unwrap_err();
    assert!(
        matches!(e, MobileError::OutputDimension { p: 5, arm_outputs: 4 }),
        "{e}"
    );
    // ρ: NaN is an error, ρ ≥ 0 a warning about unbounded internal dynamics.
    let e = MobileManipulator::new(arm.clone(), Vehicle::example6_car(), mobile_settings(f64::NAN, 2))
        .unwrap_err();
    assert!(matches!(e, MobileError::Damping(_)));
    for rho in [0.0, 0.5] {
        let sys = MobileManipulator::new(arm.clone(), Vehicle::example6_car(), mobile_settings(rho, 2))
            .expect("builds");
        assert_eq!(
            sys.warnings(),
            &[MobileWarning::UnboundedInternalDynamics { rho }]
        );
        assert!(sys.warnings()[0].to_string().contains("without bound"));
    }
    let sys =
        MobileManipulator::new(arm, Vehicle::example6_car(), mobile_settings(-10.0, 2)).expect("builds");
    assert!(sys.warnings().is_empty());
    // Vehicles: inverted steering limits, steering at 90°, negative length.
    let lim = |lo: f64, hi: f64| VehicleLimits {
        speed: vec![1.0],
        wheel_speed: 10.0,
        steer_min: vec![lo],
        steer_max: vec![hi],
        steer_rate: vec![1.0],
    };
    let car = |l: f64| VehicleKind::CarLike {
        length: l,
        track: 0.5,
        wheel_radius: 0.1,
    };
    assert!(matches!(
        Vehicle::new(car(1.0), lim(0.5, -0.5)),
        Err(SystemError::LimitsInverted { .. })
    ));
    assert!(matches!(
        Vehicle::new(car(1.0), lim(-1.0, 1.6)),
        Err(SystemError::InvalidParameter { .. })
    ));
    assert!(matches!(
        Vehicle::new(car(-1.0), lim(-1.0, 1.0)),
        Err(SystemError::InvalidParameter { .. })
    ));
}

#[test]
fn preferred_ranges_outside_the_limits_are_refused() {
    let s7 = common::scenario("S7");
    let path = common::path3(&s7);
    // The waist's limits are ±170°: 165° ± 10° leaves them.
    let sys = common::mobile_cpm(&s7);
    let limits = sys.limits().clone();
    let d = sys.layout().config_dim();
    let waist_165 = BiasSettings::PreferredRanges {
        ranges: vec![(0, 155.0 * DEG, 175.0 * DEG)],
    };
    let mut s = common::settings(&s7);
    s.redundancy.bias = waist_165.clone();
    let Err(e) = PathFollower::new(sys.clone(), path.clone(), &s, &limits, d) else {
        panic!("a waist range outside the limits must be refused")
    };
    assert!(
        matches!(
            e,
            ControlError::InvalidSetting {
                name: "redundancy.bias.ranges",
                ..
            }
        ),
        "{e}"
    );
    println!("waist: {e}");
    let Err(e) = s7.edited(|spec| {
        spec.controller.as_mut().expect("controller").redundancy.bias = waist_165;
    }) else {
        panic!("a waist range outside the limits must be refused")
    };
    assert!(e.to_string().contains("preferred range"), "{e}");
    // The car's steering (state 7) preferred ±70° leaves its ±60° limits; ±40° is fine.
    let car = common::mobile_cpm(&common::scenario("S8"));
    let limits = car.limits().clone();
    let d = car.layout().config_dim();
    let mut s = common::settings(&s7);
    s.redundancy.bias = BiasSettings::PreferredRanges {
        ranges: vec![(7, -70.0 * DEG, 70.0 * DEG)],
    };
    assert!(PathFollower::new(car.clone(), path.clone(), &s, &limits, d).is_err());
    s.redundancy.bias = BiasSettings::PreferredRanges {
        ranges: vec![(7, -40.0 * DEG, 40.0 * DEG)],
    };
    assert!(PathFollower::new(car.clone(), path.clone(), &s, &limits, d).is_ok());
    // A base coordinate (x_b, state 4) has no input the bias drives.
    s.redundancy.bias = BiasSettings::PreferredRanges {
        ranges: vec![(4, -1.0, 1.0)],
    };
    assert!(PathFollower::new(car, path.clone(), &s, &limits, d).is_err());
    // The start must be inside the tube: the curve is there.
    assert!(path.curve().point(0, 0.0)[2] == 0.4);
    let _ = Vector::<3>::zeros();
}
