//! S7 (thesis Example 5, Figures 5.3–5.8): the CPM-like arm on a differential-drive base
//! follows the figure-eight; ρ = 0 lets the base orbit (θ unbounded) while the
//! end-effector still follows the path, ρ = −10 keeps every internal state bounded over
//! five laps. Nominal and with model error (arm plant of S3, lagging base with wheel-speed
//! limits, encoders and odometry noise).

mod common;

use common::MobileRun;

fn print(label: &str, r: &MobileRun) {
    let m = &r.measures;
    println!(
        "{label}: cross-track RMS after {:.0} s = {:.4} mm (max after {:.4} mm), laps {:.2}, Δθ = {:.2} rad, saturated {:.4}, step median {:.2} µs",
        m.settle_time,
        m.cross_track.rms_after * 1e3,
        m.cross_track.max_after * 1e3,
        m.laps,
        r.mobile.heading_change,
        m.saturated_fraction,
        m.step_time.map_or(f64::NAN, |s| s.median * 1e6)
    );
    for (i, b) in r.mobile.per_lap.iter().enumerate() {
        println!(
            "  lap {i}: max |θ−θ0| {:.2} rad, |γ_b| {:.3}, |q̇| {:.3} rad/s, base from centre {:.2} m",
            b.heading, b.base_velocity, b.joint_velocity, b.base_distance
        );
    }
}

/// S7 with ρ = `rho` over `laps` laps.
fn s7_with(rho: f64, laps: f64) -> MobileRun {
    let duration = common::laps(&common::scenario("S7"), laps);
    common::mobile_run(&common::edited("S7", |spec| {
        spec.vehicle.as_mut().expect("vehicle").rho = rho;
        spec.simulation.as_mut().expect("simulation").duration = duration;
    }))
}

#[test]
fn rho_minus_ten_stays_bounded_over_five_laps_and_rho_zero_warns() {
    let zero = s7_with(0.0, 5.0);
    print("S7 ρ = 0", &zero);
    let damped = s7_with(-10.0, 5.0);
    print("S7 ρ = −10", &damped);
    // Both follow the path.
    for r in [&zero, &damped] {
        assert!(r.measures.laps > 4.9, "laps {}", r.measures.laps);
        assert!(
            r.measures.cross_track.rms_after < 1e-3,
            "RMS {}",
            r.measures.cross_track.rms_after
        );
    }
    // ρ = 0 builds with the warning about unbounded internal dynamics.
    assert!(zero.warnings.iter().any(|w| w.contains("without bound")));
    assert!(damped.warnings.is_empty());
    // ρ = −10: every internal state's bound stops growing after the first lap.
    let dl = &damped.mobile.per_lap;
    assert!(dl.len() >= 5);
    let reference = dl[1];
    for (i, b) in dl.iter().enumerate().skip(2).take(3) {
        assert!(
            b.heading <= reference.heading * 1.05 + 0.05,
            "lap {i} heading {b:?} vs {reference:?}"
        );
        assert!(
            b.base_velocity <= reference.base_velocity * 1.05 + 0.01,
            "lap {i} {b:?}"
        );
        assert!(
            b.joint_velocity <= reference.joint_velocity * 1.05 + 0.01,
            "lap {i} {b:?}"
        );
        assert!(
            b.base_distance <= reference.base_distance * 1.05 + 0.05,
            "lap {i} {b:?}"
        );
    }
    // ρ = 0: the base orbits the end-effector. Its heading winds up lap after lap (Figures
    // 5.4–5.5), while with ρ = −10 it returns after every lap of the figure-eight.
    let zl = &zero.mobile.per_lap;
    assert!(zl.len() >= 5);
    for i in 2..5 {
        assert!(
            zl[i].heading > zl[i - 1].heading + std::f64::consts::TAU,
            "ρ = 0: lap {i} heading {:.2} rad does not grow past lap {} ({:.2} rad) by a turn",
            zl[i].heading,
            i - 1,
            zl[i - 1].heading
        );
    }
    assert!(
        zero.mobile.heading_change.abs() > 10.0 * std::f64::consts::TAU,
        "ρ = 0: Δθ = {} rad",
        zero.mobile.heading_change
    );
    assert!(damped.mobile.heading_change.abs() < 4.0);
    println!(
        "Δθ after 5 laps: ρ = 0 {:.1} rad ({:.1} turns), ρ = −10 {:.3} rad",
        zero.mobile.heading_change,
        zero.mobile.heading_change / std::f64::consts::TAU,
        damped.mobile.heading_change
    );
    // No chattering on the nominal model (second-difference RMS, % duty and m/s²).
    for r in [&zero, &damped] {
        let c = &r.measures.input_chatter_after;
        assert!(c.iter().all(|c| *c < 0.5), "input chatter {c:?}");
    }
}

#[test]
fn with_model_error_and_a_lagging_base_the_error_stays_below_5_mm() {
    let s = common::scenario("S7-error");
    let duration = common::laps(&s, 1.0);
    let r = common::mobile_run(&common::edited("S7-error", |spec| {
        spec.simulation.as_mut().expect("simulation").duration = duration;
    }));
    print("S7 model error, base lag 50 ms", &r);
    assert!(r.measures.laps > 0.95);
    assert!(
        r.measures.cross_track.rms_after < 5e-3,
        "RMS {}",
        r.measures.cross_track.rms_after
    );
}
