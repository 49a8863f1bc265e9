//! The constrained redundancy resolution (QP with the input bounds): equal to (4.19) when
//! the bounds are inactive; inside the bounds with the path rows kept first when they are
//! active; and it reports when it cannot keep them.

mod common;
mod counting_alloc;

use nalgebra::DVector;
use pathfollow::control::PathFollower;
use pathfollow::path::file::AnyPath;
use pathfollow::path::{Curve, Vector};
use pathfollow::system::params::DEG;
use pathfollow::system::{CpmArm, CpmOutput, EulerLagrange, Limits, MechanicalModel};

/// The S3 path.
fn path() -> AnyPath<3> {
    common::path3(&common::scenario("S3"))
}

fn state() -> [f64; 8] {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let p = path();
    let y = p.curve().point(4, 0.02) + Vector::<3>::new(0.004, -0.003, 0.005);
    let q = arm
        .tool_ik_wrist_joint(&[y[0], y[1], y[2]], 25.0 * DEG, true)
        .expect("IK");
    [q[0], q[1], q[2], q[3], 0.04, -0.03, 0.02, 0.01]
}

/// u, and the residual β u − (v − α) per row, for the controller with `limits`.
fn solve(
    limits: &Limits,
    constrained: bool,
) -> (
    Vec<f64>,
    Vec<f64>,
    Option<pathfollow::control::qp::ConstrainedOutcome>,
) {
    let arm = CpmArm::representative(CpmOutput::ToolPoint);
    let mut s = common::settings(&common::scenario("S3"));
    s.redundancy.constrained = constrained;
    s.saturate = true;
    let mut c = PathFollower::new(EulerLagrange::new(arm), path(), &s, limits, 4).expect("controller");
    let mut u = [0.0; 4];
    let r = *c.compute(0.0, &state(), &mut u).expect("step");
    let bu = c.beta() * DVector::from_column_slice(&u);
    let residual = (0..3).map(|i| bu[i] - (r.v[i] - c.alpha()[i])).collect();
    (u.to_vec(), residual, r.resolution.constrained)
}

/// The CPM's joint limits with every input bounded by ±`bound` (% duty).
fn bounded(bound: f64) -> Limits {
    let nominal = CpmArm::representative(CpmOutput::ToolPoint).limits().clone();
    Limits::new(nominal.q_min, nominal.q_max, vec![-bound; 4], vec![bound; 4]).expect("limits")
}

#[test]
fn inactive_bounds_give_the_closed_form() {
    let limits = CpmArm::representative(CpmOutput::ToolPoint).limits().clone();
    let (u_cf, res_cf, _) = solve(&limits, false);
    let (u_qp, res_qp, outcome) = solve(&limits, true);
    let outcome = outcome.expect("constrained");
    println!("closed form {u_cf:?}, QP {u_qp:?}, residuals {res_cf:?} {res_qp:?}");
    assert!(!outcome.failed && !outcome.path_relaxed && !outcome.tangential_relaxed);
    assert!(
        u_cf.iter().all(|x| x.abs() < 50.0),
        "bounds must be inactive here"
    );
    for (a, b) in u_cf.iter().zip(&u_qp) {
        assert!((a - b).abs() < 1e-4 * (1.0 + a.abs()), "QP {b} vs (4.19) {a}");
    }
    assert!(res_qp.iter().all(|r| r.abs() < 1e-5), "{res_qp:?}");
}

#[test]
fn active_bounds_keep_the_path_rows_and_report_what_they_relax() {
    let nominal = CpmArm::representative(CpmOutput::ToolPoint).limits().clone();
    let (u_cf, _, _) = solve(&nominal, false);
    let largest = u_cf.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for scale in [0.9, 0.6, 0.3, 0.05] {
        let bound = scale * largest;
        let limits = bounded(bound);
        let (u_sat, res_sat, _) = solve(&limits, false);
        let (u_qp, res_qp, outcome) = solve(&limits, true);
        let outcome = outcome.expect("constrained");
        println!(
            "bound {bound:.3}: saturated (4.19) residuals {res_sat:?}; QP residuals {res_qp:?}, {outcome:?}"
        );
        assert!(!outcome.failed);
        assert!(
            u_qp.iter().all(|x| x.abs() <= bound + 1e-9),
            "QP outside its bounds: {u_qp:?}"
        );
        assert!(u_sat.iter().all(|x| x.abs() <= bound + 1e-9));
        let path_res = |r: &[f64]| r[1].abs().max(r[2].abs());
        if !outcome.path_relaxed {
            assert!(
                path_res(&res_qp) < 1e-5,
                "path rows must hold when not reported relaxed: {res_qp:?}"
            );
        }
        if !outcome.tangential_relaxed && !outcome.path_relaxed {
            assert!(res_qp[0].abs() < 1e-5);
        }
        // Keeping the path first: never worse on the path rows than saturating (4.19).
        assert!(
            path_res(&res_qp) <= path_res(&res_sat) + 1e-6,
            "{res_qp:?} vs {res_sat:?}"
        );
    }
    // Bounds so tight that nothing can hold the path: reported.
    let bound = 1e-3;
    let limits = bounded(bound);
    let (u, _, outcome) = solve(&limits, true);
    let outcome = outcome.expect("constrained");
    println!("bound 1e-3: {outcome:?}, u = {u:?}");
    assert!(
        outcome.path_relaxed || outcome.failed,
        "1e-3 % duty cannot hold the arm on the path: must be reported"
    );
    assert!(u.iter().all(|x| x.abs() <= bound + 1e-12));
}

/// The QP solvers are built on first use and then updated in place. Over a sequence of
/// changing β, α, v, q and bounds tight enough to need every stage, the updated solvers
/// give the answers of freshly built ones (a clone of the resolution has an empty cache)
/// to the QP's accuracy, and once a stage is built a step allocates at most once per
/// stage solved (Clarabel's timers; the set-up allocated on every step before).
#[test]
fn updated_solvers_agree_with_fresh_ones_and_barely_allocate() {
    use nalgebra::DMatrix;
    use pathfollow::control::redundancy::{BiasSettings, Redundancy, RedundancySettings};
    let bound = 8.0;
    let limits = bounded(bound);
    let settings = RedundancySettings {
        weights: vec![1.0, 2.0, 1.0, 0.5],
        bias: BiasSettings::JointLimits,
        constrained: true,
        ..Default::default()
    };
    let mut kept = Redundancy::new(&settings, 4, &limits).expect("resolution");
    kept.prepare(3);
    let (mut relaxed, mut worst, mut most_allocs) = ([0usize; 3], [0.0f64; 3], 0usize);
    let mut previous_stage = None;
    for k in 0..60 {
        let t = k as f64 * 0.1;
        let beta = DMatrix::from_fn(3, 4, |i, j| {
            (1.0 + 0.3 * (t + i as f64).sin())
                * if (i + j) % 3 == 0 {
                    2.0
                } else {
                    0.7 - 0.1 * j as f64
                }
        });
        let alpha = Vector::<3>::new(0.2 * t.cos(), -0.1, 0.05 * t);
        // Within the bounds, then a tangential command beyond them, then transversal
        // ones too: each third of the sequence needs another stage.
        let (tangential, transversal) = match k / 20 {
            0 => (1.0, 0.5),
            1 => (40.0, 0.5),
            _ => (40.0, 40.0),
        };
        let v = Vector::<3>::new(tangential, -0.5 * transversal, 0.8 * transversal);
        let q = [0.1 * t.sin(), 0.8, -1.2 + 0.01 * t, 0.4];
        let mut fresh = kept.clone();
        let (mut u_kept, mut u_fresh) = ([0.0; 4], [0.0; 4]);
        let before = counting_alloc::allocations();
        let r_kept = kept.resolve(&beta, &alpha, &v, &q, None, &mut u_kept);
        let allocs = counting_alloc::allocations() - before;
        let r_fresh = fresh.resolve(&beta, &alpha, &v, &q, None, &mut u_fresh);
        let (a, b) = (r_kept.constrained.expect("QP"), r_fresh.constrained.expect("QP"));
        assert_eq!(a, b, "step {k}: the stages differ");
        let stage = usize::from(a.tangential_relaxed) + usize::from(a.path_relaxed);
        relaxed[stage] += 1;
        for (x, y) in u_kept.iter().zip(&u_fresh) {
            worst[stage] = worst[stage].max((x - y).abs() / (1.0 + y.abs()));
        }
        // A stage's first use builds its solver; count the steps after that (one solve
        // per stage tried: up to three).
        if previous_stage == Some(stage) {
            most_allocs = most_allocs.max(allocs);
        }
        previous_stage = Some(stage);
    }
    println!(
        "steps per stage (exact, speed relaxed, path relaxed): {relaxed:?}; largest relative difference kept/fresh per stage {worst:?}; most allocations in a step {most_allocs}"
    );
    assert!(
        relaxed.iter().all(|n| *n > 0),
        "every stage must be exercised: {relaxed:?}"
    );
    // The accuracy the other tests hold the QP to (against the exact (4.19)): 1e-4.
    assert!(
        worst.iter().all(|w| *w < 1e-4),
        "updated and fresh solvers differ by {worst:?}"
    );
    assert!(
        most_allocs <= 3,
        "{most_allocs} allocations in one constrained step"
    );
}
