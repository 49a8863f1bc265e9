//! Analyses that are not a closed-loop run, and the closed forms runs are checked
//! against.
//!
//! * [`convexity`] — Algorithm 1's convexity window (4.7) on a path, as printed and
//!   squared (E4), and the safe speed (S4, Example 2).
//! * [`two_blocks`] — Example 3's zero dynamics and feedback transform in closed form (S5).
//! * [`zero_dynamics`] — the planar 3-DOF arm's zero-dynamics phase portrait and
//!   equilibria (S6, Example 4, Figure 4.8).

use thiserror::Error;

pub mod convexity;
pub mod two_blocks;
pub mod zero_dynamics;

/// What can stop an analysis.
#[derive(Debug, Error)]
pub enum AnalysisError {
    /// A setting is out of range.
    #[error("invalid setting `{name}`: {reason}")]
    Setting {
        /// The setting.
        name: String,
        /// Why.
        reason: String,
    },
    /// The computation failed (a point out of reach, a singular chart).
    #[error("{0}")]
    Failed(String),
    /// The path could not be built.
    #[error("path: {0}")]
    Path(#[from] crate::path::PathError),
    /// The model failed.
    #[error("system: {0}")]
    System(#[from] crate::system::SystemError),
    /// The controller failed.
    #[error("controller: {0}")]
    Control(#[from] crate::control::ControlError),
}
