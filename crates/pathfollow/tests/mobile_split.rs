//! Numerical witnesses of the mobile manipulator (Chapter 5): Σ and ∂Σ/∂σ of every
//! vehicle class, the output velocity (the output Jacobian ∂H/∂x_c · F_c) and the split
//! ÿ = a + b u against finite differences along the dynamics (5.6), the plant without
//! effects against the model, and the rank margin of (5.11).

// Index loops over parallel arrays read like the formulas they check.
#![allow(clippy::needless_range_loop)]

use pathfollow::system::mobile::{
    BaseEffects, MobileManipulator, MobilePlant, MobileSettings, OrientationKind,
};
use pathfollow::system::uncertainty::Plant;
use pathfollow::system::vehicle::{Vehicle, VehicleKind, VehicleLimits};
use pathfollow::system::{ControlAffineSystem, CpmArm, CpmOutput, DynamicalSystem, PhysicalPlant};

fn limits(db: usize, ds: usize) -> VehicleLimits {
    VehicleLimits {
        speed: vec![1.0; db],
        wheel_speed: 10.0,
        steer_min: vec![-1.0; ds],
        steer_max: vec![1.0; ds],
        steer_rate: vec![1.0; ds],
    }
}

fn vehicles() -> Vec<Vehicle> {
    [
        VehicleKind::Unicycle {
            track: 0.55,
            wheel_radius: 0.165,
        },
        VehicleKind::CarLike {
            length: 1.0,
            track: 0.6,
            wheel_radius: 0.15,
        },
        VehicleKind::Omnidirectional {
            half_span: 0.5,
            wheel_radius: 0.1,
        },
        VehicleKind::TwoSteering {
            length: 0.8,
            wheel_radius: 0.1,
        },
    ]
    .into_iter()
    .map(|k| Vehicle::new(k, limits(k.mobility(), k.steerability())).expect("vehicle"))
    .collect()
}

#[test]
fn sigma_derivative_matches_finite_differences_and_classes_have_their_degrees() {
    let degrees: Vec<(usize, usize)> = vehicles()
        .iter()
        .map(|v| (v.mobility(), v.steerability()))
        .collect();
    assert_eq!(degrees, vec![(2, 0), (1, 1), (3, 0), (1, 2)]);
    let mut worst: f64 = 0.0;
    for v in vehicles() {
        let ds = v.steerability();
        let steer: Vec<f64> = (0..ds).map(|j| 0.3 - 0.5 * j as f64).collect();
        // Full rank δ_b (2.8).
        let s = v.sigma(&steer);
        let rank = s.columns(0, v.mobility()).rank(1e-12);
        assert_eq!(rank, v.mobility());
        for j in 0..ds {
            let h = 1e-6;
            let mut sp = steer.clone();
            let mut sm = steer.clone();
            sp[j] += h;
            sm[j] -= h;
            let fd = (v.sigma(&sp) - v.sigma(&sm)) / (2.0 * h);
            let err = (fd - v.sigma_derivative(&steer, j)).amax();
            worst = worst.max(err);
        }
    }
    println!("∂Σ/∂σ vs finite differences: worst {worst:.2e}");
    assert!(worst < 1e-8, "∂Σ/∂σ error {worst}");
    // The unicycle is (2.16)–(2.18), the car (2.11)–(2.13).
    let vs = vehicles();
    let nu = vs[0].twist(&[], &[0.3, 0.2]);
    assert_eq!(nu, [0.3, 0.0, 0.2]);
    let nu = vs[1].twist(&[0.4], &[0.5]);
    assert!((nu[2] - 0.5 * 0.4f64.tan() / 1.0).abs() < 1e-15 && nu[1] == 0.0);
}

fn settings(p: usize, orientation: Vec<OrientationKind>, db: usize) -> MobileSettings {
    MobileSettings {
        rho: -2.0,
        p,
        orientation,
        mount_offset: [0.1, -0.05],
        mount_yaw: -0.7,
        base_input_limit: vec![5.0; db],
    }
}

/// ẏ and ÿ = a + bu against central differences of y and ẏ along ẋ = F(x, u).
fn check(sys: &MobileManipulator<CpmArm>, label: &str) -> f64 {
    let l = sys.layout();
    let m = sys.input_dim();
    let q = [0.3, 0.5, -1.2, 0.4];
    let qd = [0.2, -0.3, 0.4, 0.5];
    let steer: Vec<f64> = (0..l.steerability).map(|j| 0.25 + 0.1 * j as f64).collect();
    let gamma: Vec<f64> = (0..l.mobility).map(|j| 0.4 - 0.3 * j as f64).collect();
    let x = sys
        .state(&q, [0.3, -0.2, 0.8], &steer, &qd, &gamma)
        .expect("state");
    let u: Vec<f64> = (0..m).map(|i| 7.0 * ((i as f64) * 1.3).sin() + 1.0).collect();
    let mut ws = sys.workspace();
    let mut split = sys.new_split();
    let mut xdot = vec![0.0; x.len()];
    sys.dynamics(&mut ws, &x, &u, &mut xdot).expect("dynamics");
    sys.output_split(&mut ws, &x, &mut split).expect("split");
    let p = sys.settings().p;
    let mut ydd = vec![0.0; p];
    split.ydd(&u, &mut ydd);
    let eps = 1e-6;
    let xp: Vec<f64> = x.iter().zip(&xdot).map(|(a, b)| a + eps * b).collect();
    let xm: Vec<f64> = x.iter().zip(&xdot).map(|(a, b)| a - eps * b).collect();
    let (mut sp, mut sm) = (sys.new_split(), sys.new_split());
    sys.output_split(&mut ws, &xp, &mut sp).expect("split+");
    sys.output_split(&mut ws, &xm, &mut sm).expect("split-");
    let mut worst: f64 = 0.0;
    for i in 0..p {
        let fd_y = (sp.y[i] - sm.y[i]) / (2.0 * eps);
        let fd_yd = (sp.ydot[i] - sm.ydot[i]) / (2.0 * eps);
        let ey = (fd_y - split.ydot[i]).abs() / split.ydot.amax().max(1e-2);
        let ea = (fd_yd - ydd[i]).abs() / fd_yd.abs().max(1.0);
        worst = worst.max(ey).max(ea);
    }
    // Each input column of b alone: vary one input, compare the change of ÿ along F.
    for c in 0..m {
        let mut u2 = u.clone();
        u2[c] += 1.0;
        sys.dynamics(&mut ws, &x, &u2, &mut xdot).expect("dynamics");
        let xp: Vec<f64> = x.iter().zip(&xdot).map(|(a, b)| a + eps * b).collect();
        let xm: Vec<f64> = x.iter().zip(&xdot).map(|(a, b)| a - eps * b).collect();
        sys.output_split(&mut ws, &xp, &mut sp).expect("split+");
        sys.output_split(&mut ws, &xm, &mut sm).expect("split-");
        let mut ydd2 = vec![0.0; p];
        split.ydd(&u2, &mut ydd2);
        for i in 0..p {
            let fd = (sp.ydot[i] - sm.ydot[i]) / (2.0 * eps);
            worst = worst.max((fd - ydd2[i]).abs() / fd.abs().max(1.0));
        }
    }
    println!("{label}: worst relative error of ẏ, ÿ = a + bu: {worst:.2e}");
    worst
}

#[test]
fn the_split_matches_finite_differences_for_every_vehicle_and_output() {
    let arm3 = CpmArm::representative(CpmOutput::ToolPoint);
    let arm4 = CpmArm::representative(CpmOutput::WristPose);
    for v in vehicles() {
        let db = v.mobility();
        for p in [2, 3] {
            let sys =
                MobileManipulator::new(arm3.clone(), v.clone(), settings(p, vec![], db)).expect("system");
            let e = check(&sys, &format!("{:?} p = {p}", v.kind()));
            assert!(e < 1e-6, "{:?} p = {p}: {e}", v.kind());
        }
        for kind in [OrientationKind::Pitch, OrientationKind::Yaw] {
            let sys =
                MobileManipulator::new(arm4.clone(), v.clone(), settings(4, vec![kind], db)).expect("system");
            let e = check(&sys, &format!("{:?} p = 4 {kind:?}", v.kind()));
            assert!(e < 1e-6, "{:?} p = 4 {kind:?}: {e}", v.kind());
        }
    }
}

#[test]
fn the_plant_without_effects_is_the_model_and_the_rank_margin_is_reported() {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    for v in vehicles() {
        let db = v.mobility();
        let sys = MobileManipulator::new(arm.clone(), v.clone(), settings(3, vec![], db)).expect("system");
        let plant = MobilePlant::new(Plant::perfect(arm.clone()), &sys, BaseEffects::none()).expect("plant");
        let l = sys.layout();
        let steer: Vec<f64> = (0..l.steerability).map(|j| 0.2 * (j as f64 + 1.0)).collect();
        let gamma = vec![0.3; db];
        let x = sys
            .state(
                &[0.1, 0.6, -1.1, 0.3],
                [1.0, 2.0, 0.5],
                &steer,
                &[0.1, 0.2, -0.1, 0.3],
                &gamma,
            )
            .expect("state");
        let xp = plant.initial_state(&x).expect("plant state");
        let u: Vec<f64> = (0..sys.input_dim()).map(|i| (i as f64 - 2.0) * 1.5).collect();
        let (mut a, mut b) = (vec![0.0; x.len()], vec![0.0; xp.len()]);
        sys.dynamics(&mut sys.workspace(), &x, &u, &mut a).expect("model");
        plant
            .dynamics(&mut plant.workspace(), &xp, &u, &mut b)
            .expect("plant");
        let diff = a.iter().zip(&b).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
        assert!(diff < 1e-9, "{:?}: plant and model differ by {diff}", v.kind());
        let (mut y1, mut y2) = (vec![0.0; 3], vec![0.0; 3]);
        PhysicalPlant::output(&plant, &mut plant.workspace(), &xp, &mut y1).expect("plant y");
        sys.output(&mut sys.workspace(), &x, &mut y2).expect("model y");
        assert!(y1.iter().zip(&y2).all(|(p, q)| (p - q).abs() < 1e-12));
        let rank = sys.rank_condition(&x).expect("rank");
        println!(
            "{:?}: (5.11) σ_min(b) = {:.3e}, σ_max = {:.3e}, arm σ_min = {:.3e}",
            v.kind(),
            rank.sigma_min,
            rank.sigma_max,
            rank.arm_sigma_min
        );
        assert!(rank.sigma_min > 1e-3 && rank.sigma_min <= rank.sigma_max);
    }
    // A car at rest cannot steer its output: with γ_b = 0 the steering column of b vanishes.
    let car = vehicles()[1].clone();
    let sys = MobileManipulator::new(arm, car, settings(3, vec![], 1)).expect("car");
    let x = sys
        .state(&[0.1, 0.6, -1.1, 0.3], [0.0; 3], &[0.2], &[0.0; 4], &[0.0])
        .expect("state");
    let mut split = sys.new_split();
    sys.output_split(&mut sys.workspace(), &x, &mut split)
        .expect("split");
    assert!(split.b.column(5).amax() == 0.0 && split.b.column(4).amax() > 0.0);
}

/// The plant's steering stop is a mechanical stop: driven into it at a constant rate, σ
/// reaches its limit and stays there exactly (the dynamics alone would let the step that
/// reaches it overshoot by up to h·γ_s), with both integrators; without the stop it
/// passes.
#[test]
fn the_steering_stop_holds_the_angle_at_its_limit() {
    use pathfollow::sim::{Integrator, IntegratorConfig};
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let car = vehicles()[1].clone();
    let sys = MobileManipulator::new(arm.clone(), car, settings(3, vec![], 1)).expect("car");
    let st = sys.layout().steering();
    let x = sys
        .state(&[0.1, 0.6, -1.1, 0.3], [0.0; 3], &[0.9], &[0.0; 4], &[0.1])
        .expect("state");
    // γ_s = 0.7 rad/s reaches the stop at 1 rad after 1/7 s, inside a 1 ms step: the RK4
    // stages that still see σ < 1 carry it 0.33 mrad past the stop without the projection.
    let mut u = vec![0.0; sys.input_dim()];
    u[sys.input_dim() - 1] = 0.7;
    for config in [
        IntegratorConfig::Rk4 { max_step: 1e-3 },
        IntegratorConfig::DormandPrince {
            rtol: 1e-9,
            atol: 1e-12,
            max_step: 1e-2,
        },
    ] {
        for stops in [true, false] {
            let effects = BaseEffects {
                steering_stops: stops,
                ..BaseEffects::none()
            };
            let plant = MobilePlant::new(Plant::perfect(arm.clone()), &sys, effects).expect("plant");
            let mut xp = plant.initial_state(&x).expect("plant state");
            let mut integ = Integrator::new(config, xp.len()).expect("integrator");
            let mut ws = plant.workspace();
            let mut largest = f64::MIN;
            // 0.5 s: without the stop σ reaches 1.25 rad, short of the car's singular
            // σ = π/2.
            for k in 0..25 {
                integ
                    .advance(&plant, &mut ws, &u, &mut xp, k as f64 * 0.02, 0.02)
                    .expect("step");
                largest = largest.max(xp[st]);
            }
            println!(
                "{config:?}, stops {stops}: σ max {largest:.12} rad, end {:.12} rad",
                xp[st]
            );
            if stops {
                assert_eq!(largest, 1.0, "{config:?}: the stop must hold σ at 1 rad");
                assert_eq!(xp[st], 1.0, "{config:?}");
            } else {
                assert!(xp[st] > 1.2, "{config:?}: without the stop σ passes it");
            }
        }
    }
}
