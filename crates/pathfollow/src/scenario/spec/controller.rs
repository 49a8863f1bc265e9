//! `[controller]`: path following (Figure 4.1) or the trajectory-tracking baseline.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::control::baseline::PidSettings;
use crate::control::outer::{TangentialLaw, TransversalLaw};
use crate::control::redundancy::RedundancySettings;

use super::yes;

/// `[controller]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Path following (Figure 4.1) or the trajectory-tracking baseline of §3.3.
    #[serde(default)]
    pub kind: ControllerKind,
    /// Transverse coordinates: the path's moving frame (Chapter 4) or Chapter 3's level
    /// set of a circle (3.11)-(3.12).
    #[serde(default)]
    pub tube: TubeKind,
    /// Clamp the commanded input to the input limits (path following).
    #[serde(default = "yes")]
    pub saturate: bool,
    /// The tangential law for v_η: (3.17) `speed_pi` or `position_pd` (path following).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangential: Option<TangentialLaw>,
    /// The transversal law for v_ξ: `pd` or (3.20) `robust`, P − 1 gains of each kind.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transversal: Option<TransversalLaw>,
    /// Redundancy resolution (4.17)-(4.19): weights (one per input), bias (joint limits,
    /// preferred ranges in rad), `constrained` (exact input bounds by a QP).
    #[serde(default)]
    pub redundancy: RedundancySettings,
    /// Trajectory tracking: joint PID gains (default: `PidSettings::cpm` at the start).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pid: Option<PidSettings>,
    /// Trajectory tracking: λ(0) of the reference on the path.
    #[serde(default)]
    pub lambda0: f64,
    /// Trajectory tracking: dλ/dt of the reference (1/s; η2_ref/r on a circle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lambda_rate: Option<f64>,
}

/// Which controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The path follower (transverse feedback linearization, Figure 4.1).
    #[default]
    PathFollowing,
    /// Independent-joint PID on inverse-kinematics references (§3.3; CPM P = 4, circle).
    TrajectoryPid,
}

/// Which transverse coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TubeKind {
    /// The moving frame of the path (Chapter 4).
    #[default]
    Frame,
    /// Chapter 3's level set of a circle (3.11)-(3.12); needs `path.kind = "circle"`, P ≥ 3.
    LevelSet,
}

