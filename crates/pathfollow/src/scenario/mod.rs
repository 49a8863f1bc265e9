//! The reference scenarios of SPEC-NOTES §4, built in: each builds its model, plant,
//! path and controller, runs, and reports the §5 measures.
//!
//! * [`s3`] — CPM-like arm, P = 3, the closed self-intersecting quintic (§4.3).
//!
//! Scenarios are data: [`spec`] is the TOML file format, [`load`] reads and checks it,
//! [`runner`] runs any simulated scenario, [`builtin`] embeds S1–S9, Panda, UR5 and
//! UR5-husky as files.

mod error;
pub mod s3;

pub use error::ScenarioError;
pub mod mobile_measures;
pub mod plants;
pub mod s1;
pub mod s2;
pub mod s5;
pub mod s6;
pub mod s7;
pub mod s8;
pub mod s9;

pub mod panda;
pub mod ur5;

pub mod builtin;
pub mod docs;
pub mod load;
pub mod models;
pub mod runner;
pub mod spec;
