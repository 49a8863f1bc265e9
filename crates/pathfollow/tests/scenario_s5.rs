//! S5 — Example 3 of the thesis: two blocks, N = 2, P = 1, η1 = x₃ held at η1_ref by a PD,
//! the redundant block x₁ placed by (4.19) with the joint-limit bias (4.18).

mod common;

use nalgebra::{DMatrix, SMatrix};
use pathfollow::analysis::two_blocks::{
    expected_equilibrium, from_thesis_order, thesis_alpha_beta, zero_dynamics_polynomial,
};
use pathfollow::control::PathFollower;
use pathfollow::control::outer::{PositionProfile, TangentialLaw};
use pathfollow::path::axis::Axis;
use pathfollow::scenario::Scenario;
use pathfollow::scenario::built::Robot;
use pathfollow::scenario::spec::{RobotSpec, ScenarioSpec};
use pathfollow::system::params::BlocksParams;
use pathfollow::system::{DynamicalSystem, EulerLagrange, Limits, TwoBlocks};

/// The S5 file with `edit` applied.
fn s5(edit: impl FnOnce(&mut ScenarioSpec)) -> Scenario {
    common::edited("S5", edit)
}

/// The blocks' model and the controller's limits.
fn blocks(s: &Scenario) -> (TwoBlocks, Limits) {
    match &common::sim(s).robot {
        Robot::TwoBlocks { model, limits } => (model.clone(), limits.clone()),
        _ => panic!("S5 is the two blocks"),
    }
}

/// η1_ref of the file's position hold.
fn eta1_ref(s: &Scenario) -> f64 {
    match common::settings(s).tangential {
        TangentialLaw::PositionPd {
            reference: PositionProfile::Hold { position },
            ..
        } => position,
        other => panic!("S5 holds a position: {other:?}"),
    }
}

type S5Controller = PathFollower<1, EulerLagrange<TwoBlocks>, Axis>;

fn controller(s: &Scenario) -> S5Controller {
    let (model, limits) = blocks(s);
    PathFollower::new(
        EulerLagrange::new(model),
        Axis::default(),
        &common::settings(s),
        &limits,
        2,
    )
    .expect("controller")
}

/// α and β of the controller at a state in the thesis's order (x₁, x₂, x₃, x₄).
fn controller_alpha_beta(c: &mut S5Controller, x_thesis: &[f64; 4]) -> (f64, DMatrix<f64>) {
    let mut u = [0.0; 2];
    c.compute(0.0, &from_thesis_order(x_thesis), &mut u)
        .expect("step");
    (c.alpha()[0], c.beta().clone())
}

/// One run: the log and Example 3's figures.
struct S5Run {
    log: pathfollow::sim::Log,
    expected_x1: f64,
    final_x1: f64,
    final_eta1: f64,
    x1_error: f64,
    eta1_error: f64,
    final_speed: f64,
    saturated_steps: usize,
}

fn run(s: &Scenario) -> S5Run {
    let o = pathfollow::experiment::run(s, Default::default()).expect("S5 run");
    let b = o.extras.blocks.expect("blocks");
    let xf = o.log.final_state.clone();
    S5Run {
        expected_x1: b.expected_x1,
        final_x1: b.final_x1,
        final_eta1: b.final_eta1,
        x1_error: b.x1_error,
        eta1_error: b.eta1_error,
        final_speed: xf[2].abs().max(xf[3].abs()),
        saturated_steps: o.log.saturated_steps,
        log: o.log,
    }
}

#[test]
fn the_redundant_block_settles_at_the_mid_point_of_its_limits() {
    let config = s5(|_| {});
    let r = run(&config);
    let (_, limits) = blocks(&config);
    let (lo, hi) = (limits.q_min[0], limits.q_max[0]);
    assert_eq!(
        expected_equilibrium(&limits),
        0.5 * (lo + hi),
        "u_max = −u_min: the mid-point"
    );
    let x1: Vec<f64> = (0..r.log.len()).map(|k| r.log.state(k)[0]).collect();
    let (x1_min, x1_max) = x1.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
        (a.min(x), b.max(x))
    });
    println!(
        "S5: x1 → {:.12} (expected {:.1}, error {:.3e}); η1 → {:.12} (ref {}, error {:.3e}); \
         final speed {:.1e}; x1 stayed in [{x1_min:.4}, {x1_max:.4}] ⊂ [{lo}, {hi}]; saturated steps {}",
        r.final_x1,
        r.expected_x1,
        r.x1_error,
        r.final_eta1,
        eta1_ref(&config),
        r.eta1_error,
        r.final_speed,
        r.saturated_steps
    );
    assert!(r.x1_error < 1e-6, "x1 misses the mid-point by {:e}", r.x1_error);
    assert!(r.eta1_error < 1e-6, "η1 misses η1_ref by {:e}", r.eta1_error);
    assert!(r.final_speed < 1e-6);
    assert!(x1_min >= lo && x1_max <= hi, "the joint limit was left");
    assert_eq!(r.saturated_steps, 0);
}

#[test]
fn asymmetric_input_limits_move_the_equilibrium_as_the_thesis_predicts() {
    // x₁* = u_max/(u_max − u_min)(x_max − x_min) + x_min = 15/20 · 4 − 1 = 2.
    let config = s5(|spec| {
        if let Some(RobotSpec::TwoBlocks { input_limits, .. }) = spec.robot.as_mut() {
            *input_limits = [-5.0, 15.0];
        }
    });
    let expected = expected_equilibrium(&blocks(&config).1);
    assert!((expected - 2.0).abs() < 1e-15);
    let r = run(&config);
    println!(
        "S5, u ∈ [−5, 15]: x1 → {:.12} (expected {expected}, error {:.3e})",
        r.final_x1, r.x1_error
    );
    assert!(r.x1_error < 1e-6, "x1 misses {expected} by {:e}", r.x1_error);
    assert!(r.eta1_error < 1e-6);
}

#[test]
fn alpha_and_beta_are_the_thesis_closed_form() {
    // Unequal parameters so that a swapped mass or friction would show.
    let blocks = BlocksParams {
        mass: [2.0, 0.5],
        friction: [0.7, 1.3],
        ..BlocksParams::default()
    };
    let config = s5(|spec| {
        if let Some(RobotSpec::TwoBlocks { mass, friction, .. }) = spec.robot.as_mut() {
            *mass = Some(blocks.mass);
            *friction = Some(blocks.friction);
        }
    });
    let mut c = controller(&config);
    let mut worst = 0.0f64;
    for x in [
        [0.3, -0.7, 1.1, 0.4],
        [-0.9, 2.0, -0.2, -1.5],
        [2.5, 0.0, 0.0, 3.0],
    ] {
        let (alpha, beta) = controller_alpha_beta(&mut c, &x);
        let (a_thesis, b_thesis) = thesis_alpha_beta(&blocks, &x);
        let e = (alpha - a_thesis)
            .abs()
            .max((beta[(0, 0)] - b_thesis[0]).abs())
            .max((beta[(0, 1)] - b_thesis[1]).abs());
        println!(
            "x = {x:?}: α = {alpha:.15} (thesis {a_thesis:.15}), β = {:?} (thesis {b_thesis:?})",
            beta.as_slice()
        );
        worst = worst.max(e);
    }
    println!("α, β: worst difference from the thesis's closed form {worst:.3e}");
    assert!(worst < 1e-12);
}

/// The closed loop ẋ = F(x, u(x)) linearized by central differences (it is linear here:
/// the differences are exact to rounding).
fn closed_loop_matrix(config: &Scenario) -> SMatrix<f64, 4, 4> {
    let mut c = controller(config);
    let plant = EulerLagrange::new(blocks(config).0);
    let mut ws = plant.workspace();
    let mut f = |x: &[f64; 4]| {
        let mut u = [0.0; 2];
        c.compute(0.0, x, &mut u).expect("step");
        let mut xd = [0.0; 4];
        plant.dynamics(&mut ws, x, &u, &mut xd).expect("dynamics");
        xd
    };
    // About the equilibrium (x₁*, η1_ref, 0, 0): far from saturation, so F is affine.
    let x0 = [
        expected_equilibrium(&blocks(config).1),
        eta1_ref(config),
        0.0,
        0.0,
    ];
    let h = 1e-4;
    SMatrix::<f64, 4, 4>::from_fn(|i, k| {
        let (mut xp, mut xm) = (x0, x0);
        xp[k] += h;
        xm[k] -= h;
        (f(&xp)[i] - f(&xm)[i]) / (2.0 * h)
    })
}

#[test]
fn the_closed_loop_poles_are_the_designed_eta_loop_and_the_thesis_zero_dynamics() {
    // Distinct η poles (−2, −3) so that the spectrum has no Jordan block.
    let config = s5(|spec| {
        if let Some(TangentialLaw::PositionPd { kp, kd, .. }) =
            spec.controller.as_mut().and_then(|c| c.tangential.as_mut())
        {
            *kp = 6.0;
            *kd = 5.0;
        }
    });
    let a = closed_loop_matrix(&config);
    let mut eig: Vec<(f64, f64)> = a.complex_eigenvalues().iter().map(|c| (c.re, c.im)).collect();
    eig.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
    let (model, limits) = blocks(&config);
    let (c1, c0) = zero_dynamics_polynomial(model.params(), &limits);
    // s² + c₁s + c₀ with c₁ = 2, c₀ = 5: −1 ± 2i.
    let disc = c0 - 0.25 * c1 * c1;
    let mut expected = vec![
        (-3.0, 0.0),
        (-2.0, 0.0),
        (-0.5 * c1, -disc.sqrt()),
        (-0.5 * c1, disc.sqrt()),
    ];
    expected.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
    println!("S5 closed-loop poles {eig:?}; designed η loop and thesis zero dynamics {expected:?}");
    for (e, x) in eig.iter().zip(&expected) {
        assert!(
            (e.0 - x.0).abs() < 1e-7 && (e.1 - x.1).abs() < 1e-7,
            "{eig:?} vs {expected:?}"
        );
    }
}
