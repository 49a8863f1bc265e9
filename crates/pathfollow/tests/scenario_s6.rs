//! S6 — Example 4 of the thesis (Figure 4.8): the zero dynamics of the planar 3-DOF arm
//! holding a point of a circle under (4.19) with the joint-limit bias (4.18).

mod common;

use nalgebra::Vector3;
use pathfollow::analysis::zero_dynamics::{
    Elbow, Equilibrium, PortraitGrid, Stability, Trajectory, ZeroDynamics, ZeroDynamicsConfig,
    eigenvalues_2x2, write_portrait_csv,
};
use pathfollow::scenario::Content;
use pathfollow::scenario::built::Analysis;

/// Example 4's settings, from the S6 file.
fn s6_config() -> ZeroDynamicsConfig {
    match common::scenario("S6").content {
        Content::Analysis(Analysis::ZeroDynamics { config, .. }) => config,
        _ => panic!("S6 is the zero-dynamics analysis"),
    }
}
use pathfollow::sim::{IntegratorConfig, SensorConfig, SimConfig, Simulator};
use pathfollow::system::params::PlanarParams;

fn scenario(viscous_friction: f64) -> ZeroDynamics {
    ZeroDynamics::new(ZeroDynamicsConfig {
        arm: PlanarParams {
            viscous_friction,
            ..PlanarParams::default()
        },
        ..s6_config()
    })
    .expect("S6")
}

fn find(eq: &[Equilibrium], kind: Stability) -> &Equilibrium {
    eq.iter()
        .find(|e| e.stability == kind)
        .unwrap_or_else(|| panic!("no {kind:?} equilibrium among {eq:#?}"))
}

fn distance_q(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
}

/// Largest |ζ − target| over the samples with t in [t0, t1].
fn amplitude(tr: &Trajectory, target: (f64, f64), t0: f64, t1: f64) -> f64 {
    tr.samples
        .iter()
        .filter(|s| s.t >= t0 && s.t <= t1)
        .map(|s| (s.zeta1 - target.0).hypot(s.zeta2 - target.1))
        .fold(0.0, f64::max)
}

fn worst_target_error(tr: &Trajectory) -> f64 {
    tr.samples.iter().map(|s| s.target_error).fold(0.0, f64::max)
}

#[test]
fn the_mid_limits_configuration_is_an_asymptotically_stable_equilibrium() {
    let s = scenario(1.0);
    let q_mid = s.mid_configuration();
    println!(
        "S6: target {:?}, mid-limits q* = {:?} rad, ζ1 range on the manifold {:?}",
        s.target(),
        q_mid,
        s.zeta1_range()
    );
    let eq = s.equilibria(720).expect("equilibria");
    assert_eq!(eq.len(), 2, "the thesis finds two equilibria; found {eq:#?}");
    let stable = find(&eq, Stability::AsymptoticallyStable);
    println!(
        "stable equilibrium: ζ1 = {:.3e}, q − q* = {:.3e}, r = {:?}, zero-dynamics eigenvalues {:?}, \
         closed loop {:?}",
        stable.zeta1,
        distance_q(&stable.q, &q_mid),
        stable.bias,
        stable.zero_dynamics_eigenvalues,
        stable.closed_loop_eigenvalues
    );
    assert!(stable.zeta1.abs() < 1e-9 && distance_q(&stable.q, &q_mid) < 1e-9);
    assert!(
        stable.bias.iter().all(|r| r.abs() < 1e-9),
        "r vanishes at mid-limits"
    );
    // The full closed loop: the designed η and ξ poles (−3, −4 each) and the pair.
    let mut rest: Vec<(f64, f64)> = stable.closed_loop_eigenvalues.clone();
    for designed in [-4.0, -4.0, -3.0, -3.0] {
        let i = rest
            .iter()
            .position(|e| (e.0 - designed).abs() < 1e-6 && e.1.abs() < 1e-6)
            .unwrap_or_else(|| panic!("designed pole {designed} missing from {rest:?}"));
        rest.remove(i);
    }
    for (e, z) in rest.iter().zip(stable.zero_dynamics_eigenvalues.iter().rev()) {
        assert!(
            (e.0 - z.0).abs() < 1e-6 && (e.1.abs() - z.1.abs()).abs() < 1e-6,
            "{rest:?} vs {z:?}"
        );
    }
    // The same pair in the thesis's chart (ζ1, ζ2) = (Σq, Σq̇).
    let mut c = s.controller().expect("controller");
    let zeta_chart = eigenvalues_2x2(
        &s.zero_dynamics_matrix(&mut c, &q_mid, &Vector3::new(1.0, 1.0, 1.0))
            .expect("ζ chart"),
    );
    println!("in the (ζ1, ζ2) chart: {zeta_chart:?}");
    for (a, b) in zeta_chart.iter().zip(&stable.zero_dynamics_eigenvalues) {
        assert!((a.0 - b.0).abs() < 1e-6 && (a.1 - b.1).abs() < 1e-6);
    }

    // Trajectories of the continuous loop from around ζ = (0, 0) converge to it.
    for (z1, z2) in [(0.3, 0.0), (-0.3, 0.0), (0.0, 0.5), (0.0, -0.5), (0.2, -0.3)] {
        let x0 = s
            .manifold_state(z1, z2, Elbow::Up)
            .expect("start on the manifold");
        let tr = s.simulate(&x0, Elbow::Up, 40.0).expect("simulation");
        assert!(tr.error.is_none(), "{:?}", tr.error);
        let last = tr.samples.last().expect("samples");
        let first = amplitude(&tr, (0.0, 0.0), 0.0, 5.0);
        let end = amplitude(&tr, (0.0, 0.0), 35.0, 40.0);
        println!(
            "from ζ = ({z1}, {z2}): |ζ| {first:.3e} (first 5 s) → {end:.3e} (last 5 s), \
             |q − q*| = {:.3e} at 40 s, off-target ≤ {:.1e} m, damped {}, saturated {}, min σ(β) {:.3}",
            distance_q(&last.q, &q_mid),
            worst_target_error(&tr),
            tr.damped_steps,
            tr.saturated_steps,
            tr.min_sigma
        );
        assert!(
            end < 1e-3 * first.max(0.1),
            "no convergence to (0, 0): {first} → {end}"
        );
        // The envelope decays at the rate of the linearization's real part.
        let rate = (first / end).ln() / 35.0;
        let re = -stable.zero_dynamics_eigenvalues[0].0;
        println!("  envelope decay rate {rate:.4} /s vs −Re λ = {re:.4} /s");
        assert!((rate / re - 1.0).abs() < 0.1);
        assert!(distance_q(&last.q, &q_mid) < 1e-3);
        assert!(
            worst_target_error(&tr) < 1e-9,
            "the loop must stay on the manifold"
        );
        assert_eq!(tr.damped_steps, 0);
    }

    // The sampled loop (10 ms hold) settles at the same place.
    let mut controller = s.controller().expect("controller");
    let config = SimConfig {
        control_period: 0.01,
        integrator: IntegratorConfig::Rk4 { max_step: 1e-3 },
        saturate: true,
    };
    let mut sim = Simulator::new(s.plant(), SensorConfig::exact(3), config).expect("simulator");
    let x0 = s.manifold_state(0.3, 0.0, Elbow::Up).expect("start");
    let log = sim.run(&mut controller, &x0, 40.0).expect("sampled run");
    let xf = &log.final_state;
    println!(
        "sampled 10 ms: ζ = ({:.3e}, {:.3e}) after 40 s, |q − q*| = {:.3e}",
        xf[0] + xf[1] + xf[2],
        xf[3] + xf[4] + xf[5],
        distance_q(&[xf[0], xf[1], xf[2]], &q_mid)
    );
    assert!(distance_q(&[xf[0], xf[1], xf[2]], &q_mid) < 1e-3);
}

#[test]
fn the_unstable_equilibrium_and_the_singular_configurations() {
    let s = scenario(1.0);
    let eq = s.equilibria(720).expect("equilibria");
    let saddle = find(&eq, Stability::Unstable);
    println!(
        "unstable equilibrium: q = {:?} rad, ζ1 = {:.6} rad, branch {:?}, σ_min(J) = {:.4}, \
         det[J; 1 1 1] = {:.4}, r = {:?}, zero-dynamics eigenvalues {:?}, closed loop {:?}",
        saddle.q,
        saddle.zeta1,
        saddle.elbow,
        saddle.sigma_min_output,
        saddle.det_chart,
        saddle.bias,
        saddle.zero_dynamics_eigenvalues,
        saddle.closed_loop_eigenvalues
    );
    let (lam_plus, lam_minus) = (
        saddle.zero_dynamics_eigenvalues[0],
        saddle.zero_dynamics_eigenvalues[1],
    );
    assert!(
        lam_plus.0 > 0.5 && lam_plus.1 == 0.0 && lam_minus.0 < 0.0,
        "a saddle"
    );
    assert!(
        saddle
            .closed_loop_eigenvalues
            .iter()
            .any(|e| (e.0 - lam_plus.0).abs() < 1e-6)
    );

    // The singular configurations of the manipulator on the manifold: links 1–2
    // stretched (q₂ = 0), where det[J; 1 1 1] = sin q₂ vanishes and ζ1 is extreme. J
    // itself keeps full rank there (it could lose it only with |p| ∈ {1, 3}).
    let folds = s.folds().expect("folds");
    for f in &folds {
        println!(
            "singular configuration q = {:?}: ζ1 = {:.6}, σ_min(J) = {:.4}, det = {:.1e}, \
             (ζ̇1, ζ̇2) at rest = {:?}, but ‖q̈‖ = {:.3} rad/s² (along the manifold {:.3})",
            f.q, f.zeta1, f.sigma_min_output, f.det_chart, f.zeta_rate, f.qddot_norm, f.along
        );
        // In the (ζ1, ζ2) plane it looks like an equilibrium: ζ̇ = 0 at rest ...
        assert!(f.zeta_rate.0 == 0.0 && f.zeta_rate.1.abs() < 1e-9);
        assert!(f.det_chart.abs() < 1e-12 && f.sigma_min_output > 0.5);
        // ... but the arm accelerates: it is not an equilibrium of the closed loop.
        assert!(f.qddot_norm > 1.0);
        // The thesis places the unstable equilibrium at the singular configuration; here
        // it is elsewhere, at a regular point of the other branch (recorded, not bent).
        assert!(distance_q(&f.q, &saddle.q) > 0.5);
    }
    assert!(saddle.det_chart.abs() > 0.5 && saddle.sigma_min_output > 0.5);

    // Trajectories started next to the singular configurations move away from them.
    let (lo, hi) = s.zeta1_range();
    for z1 in [hi - 0.01, lo + 0.01] {
        let x0 = s.manifold_state(z1, 0.0, Elbow::Up).expect("start near the fold");
        let tr = s.simulate(&x0, Elbow::Up, 40.0).expect("simulation");
        let fold_z1 = if z1 > 0.0 { hi } else { lo };
        let away = tr
            .samples
            .iter()
            .find(|p| p.t >= 1.0)
            .map(|p| (p.zeta1 - fold_z1).abs())
            .unwrap_or(0.0);
        let last = tr.samples.last().expect("samples");
        println!(
            "from 0.01 rad inside the fold at ζ1 = {fold_z1:.4}: |ζ1 − fold| = {away:.3} after 1 s; \
             ends at ζ = ({:.2e}, {:.2e}), |q − q*| = {:.2e}; damped {}, saturated {}, min σ(β) {:.3}, \
             off-target ≤ {:.1e} m, joint-limit excess {:.3} rad",
            last.zeta1,
            last.zeta2,
            distance_q(&last.q, &s.mid_configuration()),
            tr.damped_steps,
            tr.saturated_steps,
            tr.min_sigma,
            worst_target_error(&tr),
            tr.limit_excess
        );
        assert!(away > 0.1, "does not leave the singular configuration");
        assert_eq!(tr.damped_steps, 0);
    }

    // Trajectories started next to the saddle leave it, one on each side, and both end
    // at the mid-limits configuration (the only attractor on the closed manifold).
    for dtau in [1e-3, -1e-3] {
        let q = s.loop_configuration(saddle.tau + dtau);
        let x0 = [q[0], q[1], q[2], 0.0, 0.0, 0.0];
        let d0 = distance_q(&q, &saddle.q);
        let tr = s.simulate(&x0, saddle.elbow, 60.0).expect("simulation");
        let d1 = tr
            .samples
            .iter()
            .find(|p| p.t >= 1.0)
            .map(|p| distance_q(&p.q, &saddle.q))
            .unwrap_or(0.0);
        // Linear prediction from rest: d0 (−λ₋e^{λ₊t} + λ₊e^{λ₋t})/(λ₊ − λ₋).
        let (lp, lm) = (lam_plus.0, lam_minus.0);
        let predicted = d0 * (-lm * lp.exp() + lp * lm.exp()) / (lp - lm);
        let last = tr.samples.last().expect("samples");
        println!(
            "from {d0:.2e} rad off the saddle (dτ = {dtau:+}): {d1:.4e} rad after 1 s (linearization \
             {predicted:.4e}); at 60 s |q − q*| = {:.2e}; saturated {}, off-target ≤ {:.1e} m, \
             joint-limit excess {:.3} rad",
            distance_q(&last.q, &s.mid_configuration()),
            tr.saturated_steps,
            worst_target_error(&tr),
            tr.limit_excess
        );
        assert!(
            (d1 / predicted - 1.0).abs() < 0.05,
            "leaves at a rate other than λ₊"
        );
        assert!(distance_q(&last.q, &s.mid_configuration()) < 1e-2);
    }

    // The bias (4.18) is −k(q − q*) with one k for all joints here, so the equilibria do
    // not depend on the (unpublished) width of the limits: halve it and check.
    let narrow = ZeroDynamics::new(ZeroDynamicsConfig {
        limit_half_width: std::f64::consts::FRAC_PI_2,
        ..s6_config()
    })
    .expect("S6");
    let eq2 = narrow.equilibria(720).expect("equilibria");
    let saddle2 = find(&eq2, Stability::Unstable);
    println!(
        "limits ±π/2: saddle at q = {:?} (moved {:.1e} rad), eigenvalues {:?}; stable {:?}",
        saddle2.q,
        distance_q(&saddle2.q, &saddle.q),
        saddle2.zero_dynamics_eigenvalues,
        find(&eq2, Stability::AsymptoticallyStable).zero_dynamics_eigenvalues
    );
    assert!(distance_q(&saddle2.q, &saddle.q) < 1e-8);
}

#[test]
fn without_friction_the_mid_limits_equilibrium_is_not_asymptotically_stable() {
    let damped = scenario(1.0);
    let s = scenario(0.0);
    let eq = s.equilibria(720).expect("equilibria");
    println!(
        "no friction: {} equilibria: {:?}",
        eq.len(),
        eq.iter()
            .map(|e| (e.zeta1, e.elbow, e.zero_dynamics_eigenvalues, e.stability))
            .collect::<Vec<_>>()
    );
    let centre = eq
        .iter()
        .find(|e| distance_q(&e.q, &s.mid_configuration()) < 1e-9)
        .expect("the mid-limits configuration is still an equilibrium (r = 0 there)");
    assert_eq!(centre.stability, Stability::Marginal);
    assert!(
        centre
            .zero_dynamics_eigenvalues
            .iter()
            .all(|e| e.0.abs() < 1e-6 && e.1.abs() > 0.5)
    );

    let x0 = s.manifold_state(0.3, 0.0, Elbow::Up).expect("start");
    let free = s.simulate(&x0, Elbow::Up, 60.0).expect("simulation");
    let with = damped.simulate(&x0, Elbow::Up, 60.0).expect("simulation");
    let ratio =
        |tr: &Trajectory| amplitude(tr, (0.0, 0.0), 50.0, 60.0) / amplitude(tr, (0.0, 0.0), 0.0, 10.0);
    println!(
        "from ζ = (0.3, 0): |ζ| envelope ratio (50–60 s over 0–10 s) without friction {:.4}, \
         with friction {:.3e}; off-target ≤ {:.1e} m",
        ratio(&free),
        ratio(&with),
        worst_target_error(&free)
    );
    // A centre: the oscillation persists (the closed loop on the manifold is reversible
    // without friction: u depends on q̇ only through quadratic terms there).
    assert!(ratio(&free) > 0.95, "the oscillation decays without friction");
    assert!(ratio(&with) < 1e-3);
}

#[test]
fn phase_portrait_data_and_csv() {
    // With Example 4's input limits ±10 and without them (the ideal zero dynamics).
    for saturate in [true, false] {
        let s = ZeroDynamics::new(ZeroDynamicsConfig {
            saturate,
            ..s6_config()
        })
        .expect("S6");
        let (lo, hi) = s.zeta1_range();
        let grid = PortraitGrid::uniform((lo + 0.1, hi - 0.1), 5, (-1.0, 1.0), 3, Elbow::Up, 40.0);
        let portrait = s.phase_portrait(&grid).expect("portrait");
        assert_eq!(portrait.len(), 15);
        let converged = portrait
            .iter()
            .filter(|t| t.samples.last().is_some_and(|p| p.zeta1.hypot(p.zeta2) < 1e-2))
            .count();
        let damped: usize = portrait.iter().map(|t| t.damped_steps).sum();
        let saturated: usize = portrait.iter().map(|t| t.saturated_steps).sum();
        let min_sigma = portrait.iter().map(|t| t.min_sigma).fold(f64::INFINITY, f64::min);
        let off_target = portrait.iter().map(worst_target_error).fold(0.0, f64::max);
        let over_limits = portrait.iter().filter(|t| t.limit_excess > 0.0).count();
        let crossed = portrait
            .iter()
            .filter(|t| t.samples.iter().any(|p| p.q[1] > 0.0))
            .count();
        println!(
            "portrait (saturation {saturate}): {} trajectories, {converged} end within 1e-2 of ζ = (0, 0) \
             after 40 s, {crossed} pass the fold onto the other branch; damped solves {damped}, saturated \
             evaluations {saturated}, min σ(β) {min_sigma:.3}, off-target ≤ {off_target:.1e} m, \
             {over_limits} leave the joint limits",
            portrait.len()
        );
        for t in &portrait {
            let last = t.samples.last().expect("samples");
            println!(
                "  from ({:+.3}, {:+.3}): ends at ({:+.2e}, {:+.2e}); saturated {}, off-target ≤ {:.1e} m",
                t.start.0,
                t.start.1,
                last.zeta1,
                last.zeta2,
                t.saturated_steps,
                worst_target_error(t)
            );
            assert!(t.error.is_none(), "{:?}", t.error);
        }
        assert_eq!(converged, portrait.len());
        assert_eq!(damped, 0);
        if !saturate {
            assert!(off_target < 1e-9, "the ideal loop must stay on the manifold");
        }
        let mut csv = Vec::new();
        write_portrait_csv(&portrait, &mut csv).expect("csv");
        let text = String::from_utf8(csv).expect("utf-8");
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("trajectory,t,zeta1,zeta2"));
        let rows: Vec<&str> = lines.collect();
        assert_eq!(
            rows.len(),
            portrait.iter().map(|t| t.samples.len()).sum::<usize>()
        );
        assert!(rows[0].starts_with("0,0,"));
        assert_eq!(rows.last().map(|r| r.split(',').count()), Some(4));
    }
}
