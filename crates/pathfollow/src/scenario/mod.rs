//! Scenarios as data: a TOML file describes a robot, its plant, a path, a controller and
//! a run; loading it checks every key and builds the pieces once.
//!
//! * [`spec`] — the file format: every table's schema (`[robot]`, `[plant]`, …; the
//!   `[path]` table is the path schema of [`crate::path::file`]).
//! * [`load`] — TOML → checked, built [`Scenario`], errors at file:line:column with the
//!   key. Each table is one file holding its schema and its building: `robot.rs`
//!   (`[robot]`), `vehicle.rs` (`[vehicle]`), `plant.rs`, `path.rs`, `controller.rs`, `simulation.rs`
//!   (`[simulation]`, `[outputs]`), `initial.rs` (`[simulation.initial]`), `speed_plan.rs` (`[controller.speed_plan]`),
//!   `analysis.rs`; `checks.rs` holds the value checks they share.
//! * [`built`] — the built scenario: robot (or robot on its base), framed path, plant,
//!   sensors, controller settings, initial state. The runner
//!   ([`crate::experiment::run`]), the report, `compare` and `sweep` read it.
//! * [`builtin`] — the reference scenarios of SPEC-NOTES §4 and the URDF arms, embedded
//!   files (`crates/pathfollow/scenarios/*.toml`): a built-in is its file, nothing else.
//! * [`docs`] — `docs/scenarios.md`, generated from the schema.

mod analysis;
mod checks;
mod controller;
mod error;
mod initial;
mod path;
mod plant;
mod robot;
mod simulation;
mod speed_plan;
mod vehicle;

pub mod built;
pub mod builtin;
pub mod docs;
pub mod load;
pub mod spec;

pub use built::{Content, Scenario, Simulation};
pub use error::ScenarioError;
pub use simulation::MAX_CONTROL_STEPS;
