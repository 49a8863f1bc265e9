//! Records for the tests: a synthetic mobile manipulator (known geometry, every channel)
//! and a real, short S3 run.

#![allow(dead_code)]

use pathfollow_report::{BasePose, LimitedChannel, RunRecord, Scene, SceneFrame, TimeSeries};

/// Steps of the synthetic record.
pub const STEPS: usize = 400;

/// A base driving around a circle while the tool converges onto a circle of radius 1.5 m
/// at z = 0.4 m; every channel the figures use, an input that saturates.
pub fn synthetic_mobile() -> RunRecord {
    let dt = 0.05;
    let t: Vec<f64> = (0..STEPS).map(|k| k as f64 * dt).collect();
    let r = |t: f64| 1.5 + 0.5 * (-t / 2.0).exp();
    let phi = |t: f64| 0.3 * t;
    let mut s = TimeSeries::default();
    s.push("t", t.clone());
    s.push("y0", t.iter().map(|&t| r(t) * phi(t).cos()).collect());
    s.push("y1", t.iter().map(|&t| r(t) * phi(t).sin()).collect());
    s.push("y2", t.iter().map(|&t| 0.4 + 0.1 * (-t).exp()).collect());
    s.push("q0", t.iter().map(|&t| 0.3 * (0.5 * t).sin()).collect());
    s.push("q1", t.iter().map(|&t| 0.8 + 0.2 * (0.7 * t).cos()).collect());
    s.push("q2", t.iter().map(|&t| -1.0 + 0.1 * t.sin()).collect());
    let cmd: Vec<f64> = t.iter().map(|&t| 70.0 * (0.4 * t).sin()).collect();
    s.push("u_cmd0", cmd.clone());
    s.push("u_cmd1", t.iter().map(|&t| 10.0 * t.cos()).collect());
    s.push("u0", cmd.iter().map(|v| v.clamp(-50.0, 50.0)).collect());
    s.push("u1", t.iter().map(|&t| 10.0 * t.cos()).collect());
    s.push(
        "eta1",
        t.iter()
            .map(|&t| (1.5 * phi(t)) % (3.0 * std::f64::consts::PI))
            .collect(),
    );
    s.push("eta2", t.iter().map(|&t| 0.45 * (1.0 - (-t).exp())).collect());
    s.push("eta2_ref", vec![0.45; STEPS]);
    s.push("xi1_1", t.iter().map(|&t| 0.5 * (-t / 2.0).exp()).collect());
    s.push("xi1_2", t.iter().map(|&t| 0.1 * (-t).exp()).collect());
    s.push("xi2_1", t.iter().map(|&t| -0.25 * (-t / 2.0).exp()).collect());
    s.push("xi2_2", t.iter().map(|&t| -0.1 * (-t).exp()).collect());
    s.push(
        "segment",
        t.iter()
            .map(|&t| ((phi(t) / 1.0).floor() % 6.0).max(0.0))
            .collect(),
    );
    s.push("lambda", t.iter().map(|&t| phi(t) % 1.0).collect());
    s.push(
        "iterations",
        t.iter()
            .map(|&t| 1.0 + ((3.0 * t).sin() > 0.9) as u8 as f64)
            .collect(),
    );
    let path: Vec<[f64; 3]> = (0..200)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 200.0;
            [1.5 * a.cos(), 1.5 * a.sin(), 0.4]
        })
        .collect();
    let frames = t
        .iter()
        .map(|&t| {
            let (rb, a) = (r(t) - 0.6, phi(t));
            let (bx, by) = (rb * a.cos(), rb * a.sin());
            let tool = [r(t) * a.cos(), r(t) * a.sin(), 0.4 + 0.1 * (-t).exp()];
            SceneFrame {
                t,
                arm: vec![
                    [bx, by, 0.2],
                    [bx, by, 0.5],
                    [0.5 * (bx + tool[0]), 0.5 * (by + tool[1]), 0.7],
                    tool,
                ],
                base: Some(BasePose {
                    x: bx,
                    y: by,
                    theta: a + std::f64::consts::FRAC_PI_2,
                }),
                tool: None,
            }
        })
        .collect();
    let joint = |i: usize, label: &str, min: f64, max: f64, preferred| LimitedChannel {
        column: format!("q{i}"),
        label: label.into(),
        unit: "rad".into(),
        min,
        max,
        preferred,
    };
    let input = |i: usize| LimitedChannel {
        column: format!("u{i}"),
        label: format!("u{}", i + 1),
        unit: "% duty".into(),
        min: -50.0,
        max: 50.0,
        preferred: None,
    };
    RunRecord {
        scenario: "synthetic".into(),
        description: "A synthetic mobile manipulator <test> & its base".into(),
        summary: serde_json::json!({
            "measures": { "cross_track": { "max": 0.5, "rms_after": 0.0012 }, "laps": 0.95 },
            "note": "</script><b>not markup</b>",
        }),
        series: s,
        path,
        path_closed: true,
        joints: vec![
            joint(0, "waist q1", -0.4, 0.4, Some((0.0, 0.35))),
            joint(1, "shoulder q2", 0.0, 2.0, None),
            joint(2, "elbow q3", -1.2, -0.5, None),
        ],
        inputs: vec![input(0), input(1)],
        scene: Some(Scene {
            frames,
            footprint: vec![[0.25, 0.15], [-0.25, 0.15], [-0.25, -0.15], [0.25, -0.15]],
        }),
        held_orientation_components: 0,
    }
}

/// A real S3 run of `duration` seconds: the built-in file through the runner and
/// `from_scenario::record`, as `pathfollow run S3` writes it.
pub fn s3_record(duration: f64) -> RunRecord {
    let s = pathfollow::scenario::builtin::load("S3")
        .expect("S3")
        .edited(|spec| {
            spec.simulation.as_mut().expect("simulation").duration = duration;
            // The "after convergence" window must start inside the run.
            let o = spec.outputs.as_mut().expect("outputs");
            o.settle_time = o.settle_time.min(0.5 * duration);
        })
        .expect("S3 edited");
    let o = pathfollow::experiment::run(&s, Default::default()).expect("S3 runs");
    let summary = serde_json::json!({
        "scenario": "S3",
        "measures": o.measures,
        "control_steps": o.log.len(),
    });
    pathfollow_report::from_scenario::record(&s, &o, &summary, 2000)
        .expect("record")
        .expect("an arm and a path")
}
