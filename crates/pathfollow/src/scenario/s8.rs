//! S8 (SPEC-NOTES §4; thesis Example 6, Figures 5.9–5.12): the S7 arm and path on a
//! car-like base (Example 1, (2.11)–(2.14)) with l = 1 m, steering limits ±60° and
//! ρ = −10. The steering rate γ_s is an input of (5.3); its bias (5.24) keeps σ away from
//! its limits, and the plant stops the steering at ±60° (counted); a steering rate against
//! its stop is held at zero and the other inputs resolve v
//! ([`crate::system::ControlAffineSystem::input_stop`]). The car cannot turn on the spot,
//! so it reverses at some points while the end-effector keeps moving forward.
//!
//! The arm sits on the front axle ([`MOUNT`]): the thesis does not say where; with the arm
//! on the rear axle (the car's reference point, whose velocity is always along the body)
//! the base cannot follow the tight ends of the figure-eight (radius of curvature 0.16 m)
//! and the arm runs into its limits.
//!
//! What holds and what does not (S7's gains, one lap, `tests/scenario_s8.rs`):
//! - Nominal: 0.015 mm steady RMS, steering ≤ 59.6°, no reversal after convergence: the
//!   front-axle arm takes up the tight ends without the car backing, but at one lobe end
//!   the elbow passes its −30° limit by up to 9.5° for 4.2 s (t = 107–111 s).
//! - With the arm's model error, the 50 ms base lag, the wheel limits and odometry noise
//!   the car reverses (twice in the default run), but the run is fragile: at a lobe end the car stalls with its steering at the stop and γ_b,1 ≈ 0,
//!   the arm near full reach and η2 about half its reference. Progress then needs a
//!   backing manoeuvre, which the static resolution (5.25) does not plan; the PI
//!   integral of (3.17) winds up and pushes through, with excursions of 20–300 mm. The
//!   seed of the default run gives 4.0 mm; four of six other seeds lose the path. It is
//!   the white noise on the base pose (1 mm, 0.5 mrad) that tips it: without it the three
//!   failing seeds give 1.0–2.0 mm. Neither a smaller integral (it stalls for good), other W,
//!   a weaker steering bias, the constrained QP nor other arm positions on the car fix
//!   it.

use super::ScenarioError;
use super::s7::{MobileOptions, MobileRun, run_mobile};
use crate::system::vehicle::Vehicle;

/// The S8 input weights W of (5.21): arm duty cycles, u_b, γ_s.
pub fn weights() -> Vec<f64> {
    vec![1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
}

/// Where the arm sits on the car: on the front axle, l = 1 m ahead of the rear axle.
pub const MOUNT: [f64; 2] = [1.0, 0.0];

/// Runs S8 on the car of Example 6 ([`Vehicle::example6_car`]) with the arm at
/// [`MOUNT`] (the options' `mount_offset` is replaced).
pub fn run(options: MobileOptions) -> Result<MobileRun, ScenarioError> {
    run_mobile(
        Vehicle::example6_car(),
        MobileOptions {
            mount_offset: MOUNT,
            ..options
        },
        weights(),
    )
}
