//! The built-in scenarios' pieces the benchmarks time: read from the built-in files, so
//! that a benchmark runs exactly what `pathfollow run` runs.
#![allow(dead_code)]

use pathfollow::control::ControllerSettings;
use pathfollow::path::file::{AnyPath, PathByDimension};
use pathfollow::scenario::built::{ControllerChoice, Robot};
use pathfollow::scenario::{Scenario, Simulation, builtin};

/// The built-in `name`.
pub fn scenario(name: &str) -> Scenario {
    builtin::load(name).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Its simulation.
pub fn sim(s: &Scenario) -> &Simulation {
    s.simulation().expect("a simulation")
}

/// Its framed path in R³.
pub fn path3(s: &Scenario) -> AnyPath<3> {
    match &sim(s).path.loaded().expect("a curve").path {
        PathByDimension::P3(p) => p.clone(),
        other => panic!("the path is in R^{}", other.dimension()),
    }
}

/// Its path follower's settings.
pub fn settings(s: &Scenario) -> ControllerSettings {
    match &sim(s).controller {
        ControllerChoice::PathFollowing(c) => c.clone(),
        other => panic!("not the path follower: {other:?}"),
    }
}

/// Its robot.
pub fn robot(s: &Scenario) -> &Robot {
    &sim(s).robot
}

/// Its pose tube (a pose path: `[path.orientation]`).
pub fn pose_tube(s: &Scenario) -> pathfollow::path::pose::PoseTube<pathfollow::path::any::AnyCurve<3>> {
    sim(s)
        .path
        .loaded()
        .and_then(pathfollow::path::file::LoadedPath::pose_tube)
        .expect("a pose path")
        .expect("its pose tube")
}
