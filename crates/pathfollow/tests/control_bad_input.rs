//! Bad input to the controller (issue 4): non-Hurwitz gains, a start outside every tube,
//! a path through a singular configuration — each a clear error or event naming where.

use pathfollow::control::outer::{SpeedProfile, TangentialLaw, TransversalLaw};
use pathfollow::control::{ControlError, ControllerSettings, PathFollower};
use pathfollow::path::analytic::Ellipse;
use pathfollow::path::frame::FrameChoice;
use pathfollow::path::projection::ProjectionSettings;
use pathfollow::path::{FramedPath, Vector};
use pathfollow::sim::{IntegratorConfig, SensorConfig, SimConfig, Simulator};
use pathfollow::system::params::PlanarParams;
use pathfollow::system::uncertainty::Plant;
use pathfollow::system::{ArmModel, EulerLagrange, MechanicalModel, planar_arm};

fn settings(transversal: TransversalLaw, speed: f64) -> ControllerSettings {
    ControllerSettings {
        tangential: TangentialLaw::SpeedPi {
            kp: 4.0,
            ki: 4.0,
            reference: SpeedProfile::Constant { speed },
        },
        transversal,
        redundancy: Default::default(),
        saturate: true,
        singularity: None,
        along_path: None,
        joint_path: None,
    }
}

fn circle(center: (f64, f64), r: f64) -> FramedPath<2, Ellipse<2>> {
    let c = Ellipse::circle(
        Vector::<2>::new(center.0, center.1),
        r,
        Vector::<2>::new(1.0, 0.0),
        Vector::<2>::new(0.0, 1.0),
    )
    .expect("circle");
    FramedPath::new(c, FrameChoice::Auto, ProjectionSettings::default()).expect("framed")
}

fn arm() -> ArmModel {
    planar_arm(&PlanarParams::default()).expect("planar arm")
}

fn build(
    transversal: TransversalLaw,
) -> Result<PathFollower<2, EulerLagrange<ArmModel>, FramedPath<2, Ellipse<2>>>, ControlError> {
    let arm = arm();
    let limits = arm.limits().clone();
    PathFollower::new(
        EulerLagrange::new(arm),
        circle((1.5, 0.0), 0.5),
        &settings(transversal, 0.2),
        &limits,
        3,
    )
}

#[test]
fn non_hurwitz_gains_are_refused_naming_the_law_and_axis() {
    let err = build(TransversalLaw::Pd {
        kp: vec![-1.0],
        kd: vec![8.0],
    })
    .err()
    .expect("refused");
    assert!(matches!(err, ControlError::NotHurwitz { .. }), "{err}");
    assert!(
        err.to_string().contains("transversal") && err.to_string().contains("ξ^1"),
        "{err}"
    );
    let err = build(TransversalLaw::Pd {
        kp: vec![16.0, 16.0],
        kd: vec![8.0, 8.0],
    })
    .err()
    .expect("refused");
    assert!(
        err.to_string().contains("transversal.kp") && err.to_string().contains("expected 1"),
        "{err}"
    );
    let err = build(TransversalLaw::Robust {
        kp: vec![16.0],
        kd: vec![8.0],
        rho: 1.0,
        mu: 0.01,
        k0: vec![],
        ki: vec![200.0],
        q: Vec::new(),
        k1: Vec::new(),
        integral_window: None,
    })
    .err()
    .expect("k_d k_p < k_i is not Hurwitz");
    assert!(err.to_string().contains("k_d k_p > k_i"), "{err}");
    let arm = arm();
    let limits = arm.limits().clone();
    let bad_pi = ControllerSettings {
        tangential: TangentialLaw::SpeedPi {
            kp: 0.0,
            ki: 1.0,
            reference: SpeedProfile::Constant { speed: 0.1 },
        },
        ..settings(
            TransversalLaw::Pd {
                kp: vec![16.0],
                kd: vec![8.0],
            },
            0.1,
        )
    };
    let err = PathFollower::new(
        EulerLagrange::new(arm),
        circle((1.5, 0.0), 0.5),
        &bad_pi,
        &limits,
        3,
    )
    .err()
    .expect("refused");
    assert!(
        err.to_string().contains("tangential") && err.to_string().contains("k_p = 0"),
        "{err}"
    );
}

/// A speed profile along the path scales a speed reference: with a timed position (PD)
/// or a start profile that rises to no speed it is refused, naming the setting.
#[test]
fn a_speed_along_the_path_needs_a_speed_pi_rising_to_a_speed() {
    struct Flat;
    impl pathfollow::control::outer::SpeedAlongPath for Flat {
        fn speed_at(&self, _s: f64) -> (f64, f64) {
            (0.1, 0.0)
        }
    }
    let along = Some(pathfollow::control::outer::AlongPath(std::sync::Arc::new(Flat)));
    let pd = TransversalLaw::Pd {
        kp: vec![16.0],
        kd: vec![8.0],
    };
    let timed = ControllerSettings {
        tangential: TangentialLaw::PositionPd {
            kp: 4.0,
            kd: 4.0,
            reference: pathfollow::control::outer::PositionProfile::Hold { position: 0.0 },
        },
        along_path: along.clone(),
        joint_path: None,
        ..settings(pd.clone(), 0.1)
    };
    let standing = ControllerSettings {
        along_path: along.clone(),
        joint_path: None,
        ..settings(pd.clone(), 0.0)
    };
    for bad in [timed, standing] {
        let arm = arm();
        let limits = arm.limits().clone();
        let err = PathFollower::new(EulerLagrange::new(arm), circle((1.5, 0.0), 0.5), &bad, &limits, 3)
            .err()
            .expect("refused");
        assert!(
            err.to_string().contains("tangential.reference") && err.to_string().contains("speed PI"),
            "{err}"
        );
    }
    let fine = ControllerSettings {
        along_path: along,
        joint_path: None,
        ..settings(pd, 0.1)
    };
    let arm = arm();
    let limits = arm.limits().clone();
    assert!(
        PathFollower::new(
            EulerLagrange::new(arm),
            circle((1.5, 0.0), 0.5),
            &fine,
            &limits,
            3
        )
        .is_ok()
    );
}

#[test]
fn a_start_outside_every_tube_is_an_error_naming_the_output() {
    let mut c = build(TransversalLaw::Pd {
        kp: vec![16.0],
        kd: vec![8.0],
    })
    .expect("controller");
    // At the circle's centre every point of the circle is nearest: the margin
    // ‖σ'‖² − ⟨y − σ, σ''⟩ is zero and λ* is not a function of y.
    // q = (0, π/2, −π/2) puts the tip at (1, 1); find the joints that reach (1.5, 0):
    // links 1, 2, 3 at angles a, −a, ... choose a configuration by hand: (−0.5236, 1.0472, −0.5236)
    // → tip = (cos(−30°) + cos(30°) + cos(−0°)·... computed below.
    let q = [
        -std::f64::consts::FRAC_PI_6,
        std::f64::consts::FRAC_PI_3,
        -std::f64::consts::FRAC_PI_2 - std::f64::consts::FRAC_PI_6,
    ];
    let (a1, a2, a3) = (q[0], q[0] + q[1], q[0] + q[1] + q[2]);
    let tip = (a1.cos() + a2.cos() + a3.cos(), a1.sin() + a2.sin() + a3.sin());
    let path = circle(tip, 0.5);
    let arm = arm();
    let limits = arm.limits().clone();
    let mut centred = PathFollower::new(
        EulerLagrange::new(arm),
        path,
        &settings(
            TransversalLaw::Pd {
                kp: vec![16.0],
                kd: vec![8.0],
            },
            0.2,
        ),
        &limits,
        3,
    )
    .expect("controller");
    let x = [q[0], q[1], q[2], 0.0, 0.0, 0.0];
    let err = centred
        .initialize(&x)
        .expect_err("the centre is outside every tube");
    println!("{err}");
    assert!(matches!(err, ControlError::OutsideTube { .. }));
    assert!(
        err.to_string().contains("start outside the tube") && err.to_string().contains("margin"),
        "{err}"
    );
    // And a start inside the tube initializes.
    assert!(c.initialize(&[0.3, -0.6, 0.3, 0.0, 0.0, 0.0]).is_ok());
}

#[test]
fn a_path_through_a_singular_configuration_raises_a_damped_event_naming_where() {
    // The circle of radius 0.7 about (2.5, 0) leaves the reach |p| = 3 around λ = 0: the
    // arm stretches towards it, where J (so β) loses rank. The controller must damp,
    // count the event and say where; nothing may become NaN.
    let arm = arm();
    let limits = arm.limits().clone();
    let path = circle((2.5, 0.0), 0.7);
    let law = TransversalLaw::Pd {
        kp: vec![16.0],
        kd: vec![8.0],
    };
    let mut s = settings(law, 0.2);
    // σ_min(β) is in the system's units (here rad/s² per N·m through M⁻¹): the threshold
    // is the user's; 1e-2 marks "near singular" for this unit arm.
    s.redundancy.singular_threshold = 1e-2;
    let mut c = PathFollower::new(EulerLagrange::new(arm.clone()), path, &s, &limits, 3).expect("controller");
    let plant = Plant::perfect(arm);
    let x0 = plant.initial_state(&[0.3, -0.6, 0.3], &[0.0; 3]).expect("x0");
    let config = SimConfig {
        control_period: 0.01,
        integrator: IntegratorConfig::Rk4 { max_step: 1e-3 },
        saturate: true,
    };
    let mut sim = Simulator::new(plant, SensorConfig::exact(3), config).expect("sim");
    let log = sim
        .run(&mut c, x0.as_slice(), 30.0)
        .expect("the run survives the singularity");
    assert!(log.state.iter().all(|v| v.is_finite()));
    let e = c.events();
    println!(
        "damped steps {}, first at t = {:?} s on the path at {:?}; min σ(β) {:.2e}",
        e.damped_steps,
        e.first_damped_at,
        e.first_damped_on_path,
        log.channel("sigma_min")
            .expect("channel")
            .iter()
            .fold(f64::INFINITY, |m, v| m.min(*v))
    );
    assert!(
        e.damped_steps > 0,
        "the singular configuration must raise the damped event"
    );
    let (k, lambda) = e.first_damped_on_path.expect("where");
    assert_eq!(k, 0);
    // The circle is outside the reach for |λ| < acos((9 − 2.5² − 0.7²)/(2·2.5·0.7)) ≈ 0.87:
    // the event must be where the path leaves the reach.
    let exit = ((9.0 - 2.5f64.powi(2) - 0.7f64.powi(2)) / (2.0 * 2.5 * 0.7)).acos();
    let off = lambda.min(std::f64::consts::TAU - lambda);
    assert!(
        (off - exit).abs() < 0.1,
        "the event is where the circle leaves the reach (|λ| = {exit:.3}): λ = {lambda}"
    );
}
