//! S1 (thesis Figure 3.2): on the plant with model error, the transversal state feedback
//! v_ξ = Kξ alone against the robust law (3.20) with the same K (plus, in the robust run,
//! the integral on ξ1 and the shaped direction Q of the S1 file), through the
//! thesis's measurement chain at 20 ms. Figures print under `--nocapture`.

mod common;

use pathfollow::experiment::Outcome;
use pathfollow::sim::metrics::{Measures, Stats};

/// A Chapter 3 run: the §5 measures (R⁴) and the wrist position's alone.
struct ScenarioRun {
    measures: Measures,
    position_cross_track: Stats,
}

fn run(name: &str) -> ScenarioRun {
    let o: Outcome = pathfollow::experiment::run(&common::scenario(name), Default::default()).expect(name);
    ScenarioRun {
        measures: o.measures.expect("measures"),
        position_cross_track: o.extras.position_cross_track.expect("wrist position"),
    }
}

fn report(name: &str, r: &ScenarioRun) {
    let m = &r.measures;
    println!(
        "S1 {name}: cross-track (R^4) max {:.2} mm, RMS after {} s {:.3} mm; wrist position \
         alone RMS after {:.3} mm; ξ1 RMS after (cylinder m², plane m, angle rad) {:?}; \
         speed error RMS {:.2e} m/s; laps {:.2}; saturated {:.1} %; joint-limit steps {}",
        m.cross_track.max * 1e3,
        m.settle_time,
        m.cross_track.rms_after * 1e3,
        r.position_cross_track.rms_after * 1e3,
        m.xi.iter()
            .map(|s| format!("{:.2e}", s.rms_after))
            .collect::<Vec<_>>(),
        m.speed_error.map_or(f64::NAN, |s| s.rms_after),
        m.laps,
        m.saturated_fraction * 100.0,
        m.joint_limit_violations,
    );
}

fn runs() -> (ScenarioRun, ScenarioRun) {
    let pd = run("S1-pd");
    let robust = run("S1");
    report("PD alone", &pd);
    report("robust (3.20)", &robust);
    (pd, robust)
}

#[test]
fn pd_alone_leaves_at_least_three_times_the_robust_error() {
    let (pd, robust) = runs();
    let (a, b) = (
        pd.measures.cross_track.rms_after,
        robust.measures.cross_track.rms_after,
    );
    println!("S1 ratio PD / robust steady RMS = {:.1}", a / b);
    assert!(
        a >= 3.0 * b,
        "PD {:.3} mm is not 3× the robust {:.3} mm",
        a * 1e3,
        b * 1e3
    );
    assert!(
        robust.measures.laps > 1.5,
        "the robust run must go round: {} laps",
        robust.measures.laps
    );
    assert_eq!(robust.measures.joint_limit_violations, 0);
}

/// Met with S1's gains (≈ 0.43 mm): the integral on ξ1 and the shaped robust direction
/// (the S1 file's gains and its comments).
#[test]
fn robust_steady_rms_is_below_one_millimetre() {
    let (_, robust) = runs();
    let rms = robust.measures.cross_track.rms_after;
    assert!(rms < 1e-3, "robust steady RMS {:.3} mm ≥ 1 mm", rms * 1e3);
    // Without chattering: the second-difference RMS of every input after convergence
    // stays below 0.5 % duty (μ = 5 mm gave 0.63 %).
    let chatter = &robust.measures.input_chatter_after;
    println!("S1 robust: input chatter after convergence {chatter:.3?} % duty");
    assert!(
        chatter.iter().all(|c| *c < 0.5),
        "inputs chatter: {chatter:?} % duty"
    );
}
