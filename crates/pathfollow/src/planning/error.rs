//! Errors of speed planning. Each names what is wrong: the grid index, the joint, the
//! constraint row, and for an infeasible path the grid point, its s and the limits that
//! conflict there.

use std::fmt;

use thiserror::Error;

use crate::path::PathError;

/// Which limit a bound on ṡ² or s̈ comes from (named by [`PlanError::Infeasible`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// |q'_j ṡ| ≤ v_j.
    Velocity {
        /// The joint.
        joint: usize,
    },
    /// |q'_j s̈ + q''_j ṡ²| ≤ a_j.
    Acceleration {
        /// The joint.
        joint: usize,
    },
    /// Row `row` of the caller's [`LinearConstraint`](super::LinearConstraint)s.
    Linear {
        /// Its index in the slice given to [`plan`](super::plan).
        row: usize,
    },
    /// ṡ ≤ [`Limits::tool_speed`](super::Limits::tool_speed).
    ToolSpeed,
    /// ṡ ≤ [`Limits::process_speed`](super::Limits::process_speed).
    ProcessSpeed,
    /// ṡ ≤ [`Limits::speed_along`](super::Limits::speed_along) at the grid point.
    SpeedAlong,
    /// The start speed of [`Ends::Given`](super::Ends::Given).
    StartSpeed,
    /// The end speed: [`Ends::Given`](super::Ends::Given)'s, or rest.
    EndSpeed,
    /// ṡ²_(i+1) must lie in the next grid point's controllable set (the end condition
    /// carried back by the backward pass).
    NextSet,
    /// ṡ² ≥ 0.
    NonNegative,
}

impl Bound {
    /// Whether the bound is one of the algorithm's own (the next set, ṡ² ≥ 0) rather
    /// than a limit the caller set: an error names the caller's first.
    pub(super) fn is_structural(self) -> bool {
        matches!(self, Self::NextSet | Self::NonNegative)
    }
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Velocity { joint } => write!(f, "the velocity limit of joint {joint}"),
            Self::Acceleration { joint } => write!(f, "the acceleration limit of joint {joint}"),
            Self::Linear { row } => write!(f, "linear constraint {row}"),
            Self::ToolSpeed => f.write_str("the tool speed cap"),
            Self::ProcessSpeed => f.write_str("the process speed"),
            Self::SpeedAlong => f.write_str("the speed cap along the path (a program's feed)"),
            Self::StartSpeed => f.write_str("the start speed"),
            Self::EndSpeed => f.write_str("the end speed"),
            Self::NextSet => f.write_str("the speeds the rest of the path allows at the next grid point"),
            Self::NonNegative => f.write_str("ṡ² ≥ 0"),
        }
    }
}

/// What can go wrong building a [`JointPath`](super::JointPath) or planning a speed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    /// Fewer grid points than the method needs (2; 4 for a periodic spline, whose last
    /// point repeats the first).
    #[error("{what} needs at least {needed} grid points, got {found}")]
    TooFewPoints {
        /// What needs them.
        what: &'static str,
        /// How many it needs.
        needed: usize,
        /// How many were given.
        found: usize,
    },

    /// A list (or row `index` of a table) has the wrong number of entries.
    #[error("{what}{} has {found} entries, expected {expected}", row_suffix(*.index))]
    DimensionMismatch {
        /// Which list.
        what: &'static str,
        /// The row of a table, if it is one row that is wrong.
        index: Option<usize>,
        /// The expected number (grid points or joints).
        expected: usize,
        /// The number found.
        found: usize,
    },

    /// The grid s_0 < s_1 < … is not strictly increasing at `index`.
    #[error("grid point {index}: s = {value} does not exceed the previous s = {previous}")]
    NonIncreasingGrid {
        /// The first index i with s_i ≤ s_(i−1).
        index: usize,
        /// s_(i−1).
        previous: f64,
        /// s_i.
        value: f64,
    },

    /// A sampled joint path needs a uniform grid from 0.
    #[error(
        "grid point {index}: s = {value}, but a sampled joint path needs a uniform grid from 0 (s = {expected})"
    )]
    NonUniformGrid {
        /// The first grid point off the uniform grid.
        index: usize,
        /// s_i.
        value: f64,
        /// i·L/N.
        expected: f64,
    },

    /// An entry is NaN or infinite (or a difference of entries overflows).
    #[error("{what} at grid point {index}{} is not a finite number ({value})", joint_suffix(*.joint))]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// The grid point.
        index: usize,
        /// The joint (column), for per-joint quantities.
        joint: Option<usize>,
        /// The value found.
        value: f64,
    },

    /// A joint limit is not a positive finite number.
    #[error("the {what} limit of joint {joint} must be positive and finite, got {value}")]
    BadLimit {
        /// "velocity" or "acceleration".
        what: &'static str,
        /// The joint.
        joint: usize,
        /// The value found.
        value: f64,
    },

    /// A speed (cap or end speed) is out of range: caps must be positive and finite,
    /// end speeds non-negative and finite.
    #[error("{what} must be {need}, got {value}")]
    BadSpeed {
        /// Which speed.
        what: &'static str,
        /// What it must be.
        need: &'static str,
        /// The value found.
        value: f64,
    },

    /// The bounds of a linear constraint row are NaN, or lower > upper, or one of them
    /// is infinite on the wrong side.
    #[error("linear constraint {row}: the bounds [{lower}, {upper}] are not an interval of reals")]
    BadBounds {
        /// The row.
        row: usize,
        /// Its lower bound.
        lower: f64,
        /// Its upper bound.
        upper: f64,
    },

    /// No ṡ ≥ 0 can pass grid point `index`: `bound` conflicts with `against` there
    /// (with `against` = `None`, `bound` cannot be met at any speed).
    #[error("no speed ṡ ≥ 0 passes grid point {index} (s = {s}): {}", conflict(*.bound, *.against))]
    Infeasible {
        /// The grid point whose controllable set is empty.
        index: usize,
        /// Its s.
        s: f64,
        /// The limit that cannot be met.
        bound: Bound,
        /// The limit it conflicts with.
        against: Option<Bound>,
    },

    /// The start speed of [`Ends::Given`](super::Ends::Given) is outside the speeds from
    /// which the path can be completed.
    #[error(
        "the start speed {speed} cannot be followed to the end: from s = {s} only speeds in [{lowest}, {highest}] can"
    )]
    StartUnreachable {
        /// The start speed asked for.
        speed: f64,
        /// s_0.
        s: f64,
        /// The lowest controllable speed at s_0.
        lowest: f64,
        /// The highest controllable speed at s_0.
        highest: f64,
    },

    /// Nothing bounds ṡ at grid point `index`: no joint moves there (q' = 0) and there is
    /// no tool speed cap, so the time-optimal speed is infinite. Set
    /// [`Limits::tool_speed`](super::Limits::tool_speed).
    #[error(
        "the speed is unbounded at grid point {index} (s = {s}): no joint moves there and no tool speed cap is set"
    )]
    Unbounded {
        /// The grid point.
        index: usize,
        /// Its s.
        s: f64,
    },

    /// The last grid point of a closed path does not repeat the first: the positions
    /// given to [`JointPath::from_positions_periodic`](super::JointPath::from_positions_periodic)
    /// (`what` = "q"), or q' or q'' of a path planned with
    /// [`Ends::Periodic`](super::Ends::Periodic).
    #[error(
        "a closed path's last grid point must repeat the first: {what} of joint {joint} is {last} at the end, {first} at the start"
    )]
    NotClosed {
        /// "q", "q'" or "q''".
        what: &'static str,
        /// The joint.
        joint: usize,
        /// The value at s_0.
        first: f64,
        /// The value at s_N.
        last: f64,
    },

    /// The periodic iteration did not settle (see the module docs): not seen on closed
    /// paths with realistic limits, reported rather than returning a profile that is not
    /// periodic. It can happen when the limits are so uneven (accelerations of 10⁻³⁰⁰
    /// next to 1) that the laps shrink the profile geometrically without ever repeating.
    #[error("the periodic speed profile did not converge in {laps} laps (last change {change:e} in ṡ²)")]
    NotConverged {
        /// Laps run.
        laps: usize,
        /// The last relative change of ṡ² at s_0.
        change: f64,
    },

    /// A computed speed is not finite (the input's magnitudes overflow the arithmetic).
    #[error("the speed at grid point {index} (s = {s}) is not a finite number: rescale the input")]
    Numerical {
        /// The grid point.
        index: usize,
        /// Its s.
        s: f64,
    },

    /// The spline through the positions of [`JointPath::from_positions`](super::JointPath::from_positions)
    /// could not be built.
    #[error("spline through the joint positions: {0}")]
    Spline(PathError),
}

fn row_suffix(index: Option<usize>) -> String {
    index.map_or_else(String::new, |i| format!(" row {i}"))
}

fn joint_suffix(joint: Option<usize>) -> String {
    joint.map_or_else(String::new, |j| format!(", joint {j},"))
}

fn conflict(bound: Bound, against: Option<Bound>) -> String {
    match against {
        Some(other) => format!("{bound} conflicts with {other}"),
        None => format!("{bound} cannot be met at any speed"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_place() {
        let e = PlanError::Infeasible {
            index: 7,
            s: 0.25,
            bound: Bound::Acceleration { joint: 3 },
            against: Some(Bound::EndSpeed),
        };
        assert_eq!(
            e.to_string(),
            "no speed ṡ ≥ 0 passes grid point 7 (s = 0.25): the acceleration limit of joint 3 \
             conflicts with the end speed"
        );
        let e = PlanError::DimensionMismatch {
            what: "dq",
            index: Some(4),
            expected: 7,
            found: 6,
        };
        assert_eq!(e.to_string(), "dq row 4 has 6 entries, expected 7");
        let e = PlanError::NonFinite {
            what: "ddq",
            index: 2,
            joint: Some(1),
            value: f64::NAN,
        };
        assert_eq!(
            e.to_string(),
            "ddq at grid point 2, joint 1, is not a finite number (NaN)"
        );
    }
}
