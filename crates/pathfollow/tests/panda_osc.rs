//! The Panda-osc built-in is the Panda built-in with another controller: the same
//! robot, plant, path, loop, start and measures (its file copies those tables, and this
//! test keeps the copies equal), and an operational-space tracker whose timed reference
//! runs at the path follower's speed profile from where the path follower starts. And a
//! push (`[simulation.push]`, what `pathfollow compare --push` sets) acts on every
//! controller it applies to.

mod common;

use pathfollow::control::outer::{SpeedProfile, TangentialLaw};
use pathfollow::scenario::built::ControllerChoice;
use pathfollow::system::PushSettings;

#[test]
fn panda_osc_is_the_panda_plant_path_start_and_loop() {
    let (panda, osc) = (common::scenario("Panda"), common::scenario("Panda-osc"));
    let (a, b) = (&panda.spec, &osc.spec);
    assert_eq!(a.robot, b.robot, "[robot]");
    assert_eq!(a.vehicle, b.vehicle, "[vehicle]");
    assert_eq!(a.plant, b.plant, "[plant]");
    assert_eq!(a.path, b.path, "[path]");
    assert_eq!(a.simulation, b.simulation, "[simulation]");
    assert_eq!(a.outputs, b.outputs, "[outputs]");
    assert_eq!(common::sim(&panda).x0, common::sim(&osc).x0, "the start x(0)");
}

#[test]
fn the_tracker_reference_is_the_path_followers_speed_from_its_start() {
    let (panda, osc) = (common::scenario("Panda"), common::scenario("Panda-osc"));
    let ControllerChoice::OperationalSpace(o) = &common::sim(&osc).controller else {
        panic!("Panda-osc is not the operational-space tracker");
    };
    let TangentialLaw::SpeedPi {
        reference: SpeedProfile::SmoothStart { speed, rise_time },
        ..
    } = common::settings(&panda).tangential
    else {
        panic!("the Panda's tangential law changed");
    };
    assert_eq!((o.speed, o.rise_time), (speed, rise_time), "the speed profile");
    // Where the path follower starts: η1 of its first projection (the start is next to
    // the path's self-crossing, so this also fixes the branch).
    let short = panda
        .edited(|spec| {
            if let Some(sim) = spec.simulation.as_mut() {
                sim.duration = 0.002;
            }
            if let Some(out) = spec.outputs.as_mut() {
                out.settle_time = 0.0;
            }
        })
        .expect("a short Panda");
    let run = pathfollow::experiment::run(&short, Default::default()).expect("Panda");
    let eta1 = run.log.channel("eta1").expect("η1")[0];
    println!(
        "Panda's path follower starts at η1 = {eta1:.12} m; Panda-osc's reference at {} m",
        o.start
    );
    assert!(
        (o.start - eta1).abs() < 1e-9,
        "osc.start = {} m, the path follower starts at η1 = {eta1} m",
        o.start
    );
}

/// The scenario `name` run for `duration` seconds, with `push` as its `[simulation.push]`.
fn run_pushed(name: &str, duration: f64, push: Option<PushSettings>) -> pathfollow::experiment::Outcome {
    let s = common::edited(name, |spec| {
        let sim = spec.simulation.as_mut().expect("[simulation]");
        sim.duration = duration;
        sim.push = push;
        if let Some(out) = spec.outputs.as_mut() {
            out.settle_time = 0.0;
        }
    });
    pathfollow::experiment::run(&s, Default::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Every controller a push applies to runs on the pushed plant (what `compare --push`
/// relies on): the log is the unpushed run's up to the push, and departs from it after.
#[test]
fn every_controller_a_push_applies_to_runs_pushed() {
    for (name, force) in [
        ("Panda", vec![0.0, 0.0, 20.0]),
        ("Panda-osc", vec![0.0, 0.0, 20.0]),
        ("S2-pid", vec![0.0, 0.0, 5.0, 0.0]),
    ] {
        let push = PushSettings {
            force,
            start: 1.0,
            duration: 0.2,
        };
        let quiet = run_pushed(name, 1.5, None);
        let pushed = run_pushed(name, 1.5, Some(push));
        let k0 = quiet.log.time.iter().position(|t| *t >= 1.0).expect("t0");
        let moved = (k0..quiet.log.len())
            .flat_map(|k| (0..3).map(move |i| (k, i)))
            .map(|(k, i)| (pushed.log.output(k)[i] - quiet.log.output(k)[i]).abs())
            .fold(0.0f64, f64::max);
        println!("{name}: the push moves the output by up to {moved:.3e} m");
        for k in 0..k0 {
            assert_eq!(
                pushed.log.output(k),
                quiet.log.output(k),
                "{name}: step {k} before the push"
            );
        }
        assert!(moved > 1e-4, "{name}: the push did not act ({moved} m)");
        let m = pushed.extras.push.expect("push measures");
        assert!(
            (m.start, m.end) == (1.0, 1.2) && m.path.max > 1e-4,
            "{name}: {m:?}"
        );
    }
}

/// A timed tracker logs no η1 and does no projection: its laps are measured from the
/// plant's output (a warm-started projection, step to step), and its summary has no
/// Algorithm 1 figures rather than zeros. The tracker follows its clock to within the
/// tracking error, so the measured travel is the reference's, s_ref(end) − s_ref(0),
/// to within a few millimetres (independent: s_ref is the controller's clock, the
/// measure is the plant's output projected by the measures).
#[test]
fn a_trackers_laps_are_measured_from_the_plant_and_it_reports_no_iterations() {
    let run = run_pushed("Panda-osc", 4.0, None);
    let s_ref = run.log.channel("s_ref").expect("the tracker logs s_ref");
    let (first, last) = (s_ref[0], s_ref[s_ref.len() - 1]);
    let length = run.path_length.expect("the path's length");
    let m = run.measures.expect("measures");
    let measured = m.laps * length;
    println!(
        "Panda-osc over 4 s: the reference travels {:.5} m, the plant's output {measured:.5} m",
        last - first
    );
    assert!(last - first > 0.3, "the reference moves ({} m)", last - first);
    assert!(
        (measured - (last - first)).abs() < 5e-3,
        "measured {measured} m against the reference's {} m",
        last - first
    );
    assert_eq!(
        (m.iterations_mean, m.iterations_max, m.segment_switches),
        (None, None, None)
    );
}
