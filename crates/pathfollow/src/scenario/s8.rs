//! S8 (SPEC-NOTES §4; thesis Example 6, Figures 5.9–5.12): the S7 arm and path on a
//! car-like base (Example 1, (2.11)–(2.14)) with l = 1 m, steering limits ±60° and
//! ρ = −10. The steering rate γ_s is an input of (5.3); its bias (5.24) keeps σ away from
//! its limits, and the plant stops the steering at ±60° (counted); a steering rate against
//! its stop is held at zero and the other inputs resolve v
//! ([`crate::system::ControlAffineSystem::input_stop`]). The car cannot turn on the spot:
//! started facing against the path it backs while the end-effector moves forward, then
//! turns and drives on ([`options`]).
//!
//! The thesis gives neither the mount nor S8's preferred waist angle. Both are chosen so
//! that the static resolution (5.25) can follow both lobes of the figure-eight, which turn
//! opposite ways:
//! - The arm sits on the rear axle ([`MOUNT`], the car's reference point) and prefers to
//!   face ahead ([`WAIST`] = 90° ± 10°), so the tool leads the car and both lobes look the
//!   same to it.
//! - With S7's right-facing arm (10°) the clockwise lobe suits a car driving forwards and
//!   the counter-clockwise one a car in reverse. Then (5.25), which plans no manoeuvre,
//!   swings the waist to −88° through the counter-clockwise lobe. At the crossing the arm
//!   must swing back and the steering flip, and the run breaks there. Measured with the
//!   model error, the odometry noise drawn with seeds 1–12 (`pathfollow run` of edited
//!   S8-error files):
//!   - arm on the front axle, waist 10°, started at the path's first point, one lap: 3
//!     of 12 seeds lose the path (steady RMS 110–148 mm, 34–118 reversals); the others
//!     give 0.84–1.45 mm, but the elbow passes its −30° limit by 7.6–14.2° at a lobe end;
//!   - the same with an artificial elbow range [−110°, −60°], the tool started in the
//!     lower lobe, two laps: 30–46 mm (seeds 1–3), the second lap breaking at the
//!     crossing.
//! - The tool starts 3 cm right of the path, 0.5 m into the lower lobe ([`START`]). At the
//!   path's first point the two passes of the figure-eight nearly touch (tangents 0.6°
//!   apart), so the first global projection would pick a lobe by the sensor noise.
//!
//! What holds (`tests/scenario_s8.rs`; the S8 and S8-error files over two laps, 290 s):
//! - Nominal: 0.005 mm steady RMS, the steering at its ±60° stop for 6 of 14 500 steps,
//!   no arm joint-limit step. The car backs for 10.7 s, then reverses (once, at
//!   t = 12 s) to drive forwards while the end-effector follows.
//! - With the arm's model error, the 50 ms base lag, the wheel limits and odometry noise:
//!   0.59–0.65 mm steady RMS, max 2.8–3.3 mm, speed error RMS 0.003 m/s, for noise seeds
//!   1–8; the same one reversal at t = 12 s, no arm joint-limit step.

use super::ScenarioError;
use super::s7::{MobileOptions, MobileRun, PathStart, run_mobile};
use crate::system::params::DEG;
use crate::system::vehicle::Vehicle;

/// The S8 input weights W of (5.21): arm duty cycles, u_b, γ_s.
pub fn weights() -> Vec<f64> {
    vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
}

/// Where the arm sits on the car: on the middle of the rear axle, the car's reference
/// point.
pub const MOUNT: [f64; 2] = [0.0, 0.0];

/// The preferred waist angle (rad), counted from the car's right: 90°, the arm faces
/// ahead. Its bias range is ±10°.
pub const WAIST: f64 = 90.0 * DEG;

/// The car's initial heading relative to the path tangent: π, facing against the path.
pub const START_HEADING: f64 = std::f64::consts::PI;

/// Where the tool starts: 3 cm right of the path, λ = 0.5 into segment 6 (the lower,
/// clockwise lobe), away from the point where the two passes nearly touch.
pub const START: PathStart = PathStart {
    segment: 6,
    lambda: 0.5,
    normal_offset: -0.03,
};

/// S8's options: [`MOUNT`], [`WAIST`], [`START_HEADING`] and [`START`], the rest as
/// [`MobileOptions::default`].
pub fn options() -> MobileOptions {
    MobileOptions {
        waist: WAIST,
        mount_offset: MOUNT,
        initial_heading: START_HEADING,
        start: START,
        ..Default::default()
    }
}

/// Runs S8 on the car of Example 6 ([`Vehicle::example6_car`]) with `options`
/// (normally [`options`] with edits).
pub fn run(options: MobileOptions) -> Result<MobileRun, ScenarioError> {
    run_mobile(Vehicle::example6_car(), options, weights())
}
