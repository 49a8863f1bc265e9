//! Errors of path construction and evaluation. Each names the thing that is wrong:
//! the waypoint, the segment and parameter, or the key.

use thiserror::Error;

/// What can go wrong building or using a path.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PathError {
    /// Too few distinct waypoints for the spline asked for: every spline needs 2, a
    /// closed one 3, and an open spline of degree d = 2m + 1 needs m + 1 (natural ends)
    /// or m − 1 (clamped ends), since with fewer the interpolation conditions leave a
    /// polynomial of degree ≤ m undetermined (see `path::spline`). `what` names the kind.
    #[error("{what} needs at least {minimum} distinct waypoints, got {count}")]
    TooFewWaypoints {
        /// How many were given.
        count: usize,
        /// How many are needed.
        minimum: usize,
        /// What needs them (or which quantity).
        what: String,
    },

    /// Two consecutive waypoints coincide: the chord length l_k would be zero.
    #[error(
        "waypoints {first} and {second} coincide (chord length {chord:e}): segment {first} would be degenerate"
    )]
    RepeatedWaypoint {
        /// Index of the first waypoint.
        first: usize,
        /// Index of the second waypoint.
        second: usize,
        /// The chord length between them.
        chord: f64,
    },

    /// A waypoint holds NaN or an infinity.
    #[error("waypoint {index}, coordinate {coordinate} is not a finite number ({value})")]
    NonFiniteWaypoint {
        /// Index of the waypoint (or item).
        index: usize,
        /// Index of the coordinate.
        coordinate: usize,
        /// The value found.
        value: f64,
    },

    /// A waypoint does not have P coordinates.
    #[error("waypoint {index} has {found} coordinates but the path is in R^{expected}")]
    DimensionMismatch {
        /// Index of the waypoint (or item).
        index: usize,
        /// The expected size.
        expected: usize,
        /// The size found.
        found: usize,
    },

    /// Spline degrees are odd (so that the interpolant is symmetric, §4.1) and ≥ 1.
    #[error("spline degree must be odd and at least 1, got {degree}")]
    EvenDegree {
        /// The degree asked for.
        degree: usize,
    },

    /// The spline degree exceeds what the construction supports accurately.
    #[error("spline degree {degree} is above the supported maximum {maximum}")]
    DegreeTooHigh {
        /// The degree asked for.
        degree: usize,
        /// The largest supported.
        maximum: usize,
    },

    /// A parameter of an analytic curve is out of range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// The parameter or setting.
        name: &'static str,
        /// Why.
        reason: String,
    },

    /// The curve's derivative vanishes: it is not regular there.
    #[error("segment {segment} is not regular at λ = {lambda}: ‖σ'‖ = {speed:e}")]
    NotRegular {
        /// Segment index.
        segment: usize,
        /// Parameter λ on the segment.
        lambda: f64,
        /// ‖σ'‖ there.
        speed: f64,
    },

    /// The requested frame does not exist on this curve.
    #[error("frame `{frame}` does not exist on segment {segment} at λ = {lambda}: {reason}")]
    FrameUndefined {
        /// The frame asked for.
        frame: &'static str,
        /// Segment index.
        segment: usize,
        /// Parameter λ on the segment.
        lambda: f64,
        /// Why.
        reason: String,
    },

    /// The linear system of the spline could not be solved.
    #[error("spline system could not be solved: {reason}")]
    SplineSolve {
        /// Why.
        reason: String,
    },

    /// A point is outside every tube (the projection's margin is not positive).
    #[error(
        "point is outside the tube at segment {segment}, λ = {lambda}: margin ‖σ'‖² − ⟨y−σ, σ''⟩ = {margin:e}"
    )]
    OutsideTube {
        /// Segment index.
        segment: usize,
        /// Parameter λ on the segment.
        lambda: f64,
        /// The margin found.
        margin: f64,
    },

    /// The dimension P of a path file is not one this build supports.
    #[error("paths in R^{dimension} are not supported (supported: 2 to 6)")]
    UnsupportedDimension {
        /// The dimension asked for.
        dimension: usize,
    },
}
