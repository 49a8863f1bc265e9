//! S9 (SPEC-NOTES §4; thesis §5.3, Figures 5.13–5.22): the experiment's configuration in
//! simulation — the CPM-like arm on the differential-drive base following the S7 path with
//! the waist's preferred angle at 90° (the arm ahead of the vehicle) in one run and 160°
//! (to its left) in the other. The base takes a different route in each run.

use super::ScenarioError;
use super::s7::{MobileOptions, MobileRun, run_mobile, weights};
use crate::system::params::DEG;
use crate::system::vehicle::Vehicle;

/// The two preferred waist angles of §5.3.3 (rad).
pub const WAIST: [f64; 2] = [90.0 * DEG, 160.0 * DEG];

/// Runs S9 with the waist preferring `waist` (90° or 160°; any angle whose ±10° range
/// lies inside the waist's limits is accepted).
pub fn run(waist: f64, options: MobileOptions) -> Result<MobileRun, ScenarioError> {
    run_mobile(Vehicle::husky(), MobileOptions { waist, ..options }, weights())
}
