//! Continuity of the input across spline stitches (Theorem 4.2.8): on S3 the change of u
//! from one 20 ms sample to the next is no larger at a stitch crossing than the sampling
//! itself produces around it.
//!
//! The bound: with u continuous in time, consecutive samples differ by about |u̇|·T; at a
//! stitch the difference must stay below twice the largest difference among the five
//! steps before and the five after (measured: at most 0.998 of it).
//! Exact sensing and the nominal plant, so that encoder steps do not mask the comparison.

mod common;

use pathfollow::scenario::spec::{PlantSpec, SensorModel};

#[test]
fn s3_input_has_no_jump_at_stitches() {
    let s = common::edited("S3", |spec| {
        spec.plant = Some(PlantSpec::Perfect);
        let sim = spec.simulation.as_mut().expect("simulation");
        sim.duration = 20.0;
        sim.sensors.model = SensorModel::Exact;
        spec.outputs.as_mut().expect("outputs").settle_time = 5.0;
    });
    let r = pathfollow::experiment::run(&s, Default::default()).expect("S3");
    let log = &r.log;
    let switches = log.channel("segment_switches").expect("channel");
    let m = log.input_dim;
    let du: Vec<f64> = (1..log.len())
        .map(|k| {
            (0..m)
                .map(|i| (log.input(k)[i] - log.input(k - 1)[i]).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    let (mut stitches, mut worst_ratio) = (0, 0.0f64);
    for k in 6..log.len() - 6 {
        if switches[k] > 0.0 && log.time[k] > 2.0 {
            let jump = du[k - 1];
            let around = du[k - 6..k - 1]
                .iter()
                .chain(&du[k..k + 5])
                .copied()
                .fold(0.0, f64::max);
            let ratio = jump / around;
            worst_ratio = worst_ratio.max(ratio);
            stitches += 1;
            assert!(
                ratio < 2.0,
                "t = {:.2} s: |Δu| = {jump:.3e} at a stitch vs {around:.3e} around it",
                log.time[k]
            );
        }
    }
    println!(
        "{stitches} stitch crossings; worst |Δu| at a stitch / largest |Δu| around it = {worst_ratio:.3}"
    );
    assert!(stitches >= 14, "the run must cross every stitch: {stitches}");
}
