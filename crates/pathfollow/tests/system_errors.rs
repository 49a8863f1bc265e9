//! Bad input gives a typed error that names the parameter; nothing panics or returns NaN.

// Index loops over parallel arrays read like the formulas they check.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use pathfollow::system::params::{BlocksParams, CpmParams, PlanarParams};
use pathfollow::system::rigid::{Body, BodyInertial, Joint, RigidChain};
use pathfollow::system::uncertainty::{
    EffectRanges, Plant, PlantEffects, Scaling, ScalingRanges, UncertaintyRanges,
};
use pathfollow::system::{
    ActuatorGeometry, ControlAffineSystem, CpmArm, CpmOutput, DynamicalSystem, DynamicsTerms, EulerLagrange,
    Limits, MechanicalModel, SystemError, TwoBlocks, cholesky_in_place, planar_arm,
};

fn body(mass: f64, inertia: Matrix3<f64>) -> Body {
    Body {
        name: "link".into(),
        parent: None,
        origin: Vector3::zeros(),
        rotation: Matrix3::identity(),
        joint: Joint::revolute(Vector3::z()),
        inertial: BodyInertial {
            mass,
            com: Vector3::new(0.5, 0.0, 0.0),
            inertia,
        },
    }
}

#[test]
fn negative_mass_is_named() {
    let err = RigidChain::new(vec![body(-1.0, Matrix3::identity())], Vector3::zeros()).unwrap_err();
    assert!(
        matches!(&err, SystemError::NegativeMass { name, .. } if name == "link"),
        "{err}"
    );
    let mut p = CpmParams::default();
    p.links[2].mass = -0.5;
    let err = CpmArm::new(p, CpmOutput::ToolPoint).unwrap_err();
    assert!(err.to_string().contains("forearm"), "{err}");
    let err = TwoBlocks::new(BlocksParams {
        mass: [1.0, -2.0],
        ..BlocksParams::default()
    })
    .unwrap_err();
    assert!(err.to_string().contains("mass[1]"), "{err}");
    let err = planar_arm(&PlanarParams {
        mass: -1.0,
        ..PlanarParams::default()
    })
    .unwrap_err();
    assert!(matches!(err, SystemError::NegativeMass { .. }));
}

#[test]
fn non_physical_inertia_is_named() {
    let neg = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -0.1));
    let err = RigidChain::new(vec![body(1.0, neg)], Vector3::zeros()).unwrap_err();
    assert!(err.to_string().contains("not positive semi-definite"), "{err}");
    let tri = Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, 1.0));
    let err = RigidChain::new(vec![body(1.0, tri)], Vector3::zeros()).unwrap_err();
    assert!(err.to_string().contains("triangle"), "{err}");
    let mut asym = Matrix3::identity();
    asym[(0, 1)] = 0.3;
    let err = RigidChain::new(vec![body(1.0, asym)], Vector3::zeros()).unwrap_err();
    assert!(err.to_string().contains("symmetric"), "{err}");
}

#[test]
fn inverted_limits_are_named() {
    let err = Limits::new(vec![0.0, 1.0], vec![1.0, 0.5], vec![-1.0], vec![1.0]).unwrap_err();
    assert_eq!(
        err,
        SystemError::LimitsInverted {
            what: "joint",
            index: 1,
            min: 1.0,
            max: 0.5
        }
    );
    let err = Limits::new(vec![0.0], vec![1.0], vec![2.0], vec![1.0]).unwrap_err();
    assert!(err.to_string().contains("input limit 0"), "{err}");
    let mut p = CpmParams::default();
    p.q_min[3] = 2.0;
    assert!(matches!(
        CpmArm::new(p, CpmOutput::WristPose),
        Err(SystemError::LimitsInverted { index: 3, .. })
    ));
}

#[test]
fn wrong_dimensions_and_non_finite_states_are_named() {
    let sys = EulerLagrange::new(CpmArm::representative(CpmOutput::WristPose));
    let mut ws = sys.workspace();
    let mut xdot = [0.0; 8];
    let err = sys
        .dynamics(&mut ws, &[0.0; 7], &[0.0; 4], &mut xdot)
        .unwrap_err();
    assert_eq!(
        err,
        SystemError::DimensionMismatch {
            what: "state x",
            expected: 8,
            found: 7
        }
    );
    let err = sys
        .dynamics(&mut ws, &[0.0; 8], &[0.0; 3], &mut xdot)
        .unwrap_err();
    assert!(err.to_string().contains("input u"), "{err}");
    let mut x = [0.3; 8];
    x[5] = f64::NAN;
    let err = sys.dynamics(&mut ws, &x, &[0.0; 4], &mut xdot).unwrap_err();
    assert!(
        matches!(
            err,
            SystemError::NonFinite {
                what: "state x",
                index: 5,
                ..
            }
        ),
        "{err}"
    );
    let mut split = pathfollow::system::OutputSplit::zeros(3, 4);
    let err = sys.output_split(&mut ws, &[0.3; 8], &mut split).unwrap_err();
    assert!(err.to_string().contains("split.y"), "{err}");
    let arm = CpmArm::representative(CpmOutput::WristPose);
    let mut t = DynamicsTerms::zeros(4, 3);
    let err = arm
        .dynamics_terms(&mut arm.workspace(), &[0.0; 4], &[0.0; 4], &mut t)
        .unwrap_err();
    assert!(err.to_string().contains("terms.input columns"), "{err}");
}

#[test]
fn singular_mass_matrix_is_an_error_not_nan() {
    // A massless, inertia-free link: M = 0 and the Cholesky pivot 0 must be reported.
    let chain = RigidChain::new(vec![body(0.0, Matrix3::zeros())], Vector3::zeros()).unwrap();
    let arm = pathfollow::system::ArmModel::new(
        "massless",
        chain,
        vec![pathfollow::system::Transmission::Direct {
            gain: 1.0,
            rotor_inertia: 0.0,
            damping: 0.0,
        }],
        vec![],
        Limits::unlimited(1, 1),
    )
    .unwrap();
    let sys = EulerLagrange::new(arm);
    let mut ws = sys.workspace();
    let mut xdot = [0.0; 2];
    let err = sys.dynamics(&mut ws, &[0.2, 0.0], &[1.0], &mut xdot).unwrap_err();
    assert!(
        matches!(&err, SystemError::MassMatrixNotPositiveDefinite { pivot: 0, q, .. } if q == &vec![0.2]),
        "{err}"
    );
    let mut m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
    assert_eq!(cholesky_in_place(&mut m).unwrap_err().0, 1);
}

#[test]
fn bad_actuator_and_parameters_are_named() {
    let err = ActuatorGeometry::new(0.2, 0.05, 0.0, 0.1, 0.05).unwrap_err();
    assert!(err.to_string().contains("actuator.stroke"), "{err}");
    let err = ActuatorGeometry::new(-0.2, 0.05, 0.0, 0.2, 0.01).unwrap_err();
    assert!(err.to_string().contains("actuator.a"), "{err}");
    let mut p = CpmParams::default();
    p.actuators[1].geometry.housing = 0.01;
    let err = CpmArm::new(p, CpmOutput::WristPose).unwrap_err();
    assert!(err.to_string().contains("actuators[1].geometry"), "{err}");
    let p = CpmParams {
        a3: 0.0,
        ..CpmParams::default()
    };
    assert!(
        CpmArm::new(p, CpmOutput::WristPose)
            .unwrap_err()
            .to_string()
            .contains("a3")
    );
    let mut p = CpmParams::default();
    p.actuators[0].reflected_inertia = -1.0;
    assert!(matches!(
        CpmArm::new(p, CpmOutput::WristPose),
        Err(SystemError::NegativeMass { .. })
    ));
}

#[test]
fn bad_plant_settings_are_named() {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let mut s = Scaling::identity(4, 4);
    s.mass[2] = -0.1;
    let err = Plant::from_nominal(&arm, &s, PlantEffects::none(4, 4)).unwrap_err();
    assert!(err.to_string().contains("scaling.mass[2]"), "{err}");
    let mut e = PlantEffects::none(4, 4);
    e.coulomb_smoothing = 0.0;
    let err = Plant::new(arm.clone(), e).unwrap_err();
    assert!(err.to_string().contains("coulomb_smoothing"), "{err}");
    let mut e = PlantEffects::none(4, 4);
    e.lag = Some(vec![0.01, 0.01, 0.0, 0.01]);
    assert!(
        Plant::new(arm.clone(), e)
            .unwrap_err()
            .to_string()
            .contains("effects.lag[2]")
    );
    let ranges = UncertaintyRanges {
        scaling: ScalingRanges {
            mass: (1.2, 0.8),
            ..ScalingRanges::default()
        },
        effects: EffectRanges {
            viscous: (0.0, 1.0),
            coulomb: (0.0, 1.0),
            deadband: (0.0, 1.0),
            lag: None,
            coulomb_smoothing: 0.05,
        },
    };
    let err = Plant::draw(&arm, &ranges, 3).unwrap_err();
    assert!(err.to_string().contains("ranges.mass"), "{err}");
    let _ = DVector::<f64>::zeros(1);
}
