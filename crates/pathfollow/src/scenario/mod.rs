//! The reference scenarios of SPEC-NOTES §4, built in: each builds its model, plant,
//! path and controller, runs, and reports the §5 measures.
//!
//! * [`s3`] — CPM-like arm, P = 3, the closed self-intersecting quintic (§4.3).

mod error;
pub mod s3;

pub use error::ScenarioError;
pub mod plants;
pub mod s1;
pub mod s2;
pub mod s5;
pub mod s6;
