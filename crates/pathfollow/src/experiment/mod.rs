//! Experiments: a built scenario run in the sampled-data loop and measured.
//!
//! * [`runner`] — the one runner: plant and controller from the [`crate::scenario`]'s
//!   built pieces, the loop, the SPEC-NOTES §5 measures ([`crate::sim::metrics`]) and
//!   the extras of a run.
//! * [`mobile_measures`] — what the base and the arm of a mobile manipulator did
//!   (Chapter 5): heading, per-lap bounds, steering, reversals, waist.
//! * [`speed_plan`] — the speed profile along the path (`[controller.speed_plan]`),
//!   planned on a pilot lap of the model.

mod corner_stops;
pub mod mobile_measures;
pub mod runner;
pub mod speed_plan;

pub use mobile_measures::{LapBounds, MobileMeasures};
pub use runner::{BlocksOutcome, Extras, Outcome, RunHooks, outcome_of_log, run};
