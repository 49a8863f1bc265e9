//! The Panda-osc built-in is the Panda built-in with another controller: the same
//! robot, plant, path, loop, start and measures (its file copies those tables, and this
//! test keeps the copies equal), and an operational-space tracker whose timed reference
//! runs at the path follower's speed profile from where the path follower starts.

mod common;

use pathfollow::control::outer::{SpeedProfile, TangentialLaw};
use pathfollow::scenario::built::ControllerChoice;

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
