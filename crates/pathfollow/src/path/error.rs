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

    /// The spline's degree leaves the derivatives the tube coordinates read discontinuous
    /// at the stitches (Assumption 4.1.1): ŷ = (η1, ξ1) must be C² in y, so σ, the frame
    /// e_j and their first two λ-derivatives must be continuous, which takes σ ∈
    /// C^(needed) with `needed` the frame's [`derivatives_needed`] (P + 1 for Frenet,
    /// 3 for planar and rotation-minimizing). Raised where the framed path is built.
    ///
    /// [`derivatives_needed`]: super::frame::Frame::derivatives_needed
    #[error(
        "spline degree {degree} is too low for the tube coordinates in R^{dimension}: with the {frame} frame they read \
         σ … σ^({needed}), which must be continuous across segments (C^{needed}), but degree {degree} is only \
         C^{continuity}; use degree ≥ {minimum} (the default for R^{dimension} is {default})"
    )]
    DegreeTooLow {
        /// The spline degree asked for.
        degree: usize,
        /// The path's dimension P.
        dimension: usize,
        /// The moving frame's name.
        frame: &'static str,
        /// The order of σ's derivatives the tube coordinates read.
        needed: usize,
        /// The continuity order the asked degree gives at the stitches.
        continuity: usize,
        /// The lowest degree that suffices.
        minimum: usize,
        /// The default degree for this dimension.
        default: usize,
    },

    /// A point given to a projection has a NaN or infinite coordinate.
    #[error("point coordinate {coordinate} is not a finite number ({value})")]
    NonFinitePoint {
        /// Index of the offending coordinate.
        coordinate: usize,
        /// Its value.
        value: f64,
    },

    /// The distance from a point to the path exceeds the largest finite f64 (coordinates
    /// near ±1.8e308 on opposite sides): it cannot be reported.
    #[error(
        "the point's distance to the path (nearest at segment {segment}, λ = {lambda}) exceeds the largest \
         finite number; rescale the coordinates"
    )]
    DistanceOverflow {
        /// Segment of the nearest point.
        segment: usize,
        /// Parameter of the nearest point in that segment.
        lambda: f64,
    },

    /// A tube-coordinate evaluation produced a NaN or infinity (e.g. a point so far out
    /// that the second-order term overflows): reported instead of the non-finite value.
    #[error("tube coordinates at segment {segment}, λ = {lambda} are not finite ({what})")]
    NonFiniteResult {
        /// Segment of the evaluation.
        segment: usize,
        /// Parameter of the evaluation in that segment.
        lambda: f64,
        /// Which quantity was not finite.
        what: &'static str,
    },

    /// A keyframe rotation of an orientation path holds NaN or an infinity.
    #[error("keyframe {index}: {component} is not a finite number ({value})")]
    NonFiniteKeyframe {
        /// Index of the keyframe (= of its waypoint).
        index: usize,
        /// Which entry: "entry (row, column)" of a matrix, "component w/x/y/z" of a
        /// quaternion.
        component: String,
        /// The value found.
        value: f64,
    },

    /// A keyframe matrix is not orthonormal: max |RᵀR − I| exceeds the tolerance.
    #[error(
        "keyframe {index} is not a rotation matrix: its columns are not orthonormal \
         (max |RᵀR − I| = {deviation:e}, tolerance {tolerance:e})"
    )]
    KeyframeNotOrthonormal {
        /// Index of the keyframe.
        index: usize,
        /// max over entries of |RᵀR − I|.
        deviation: f64,
        /// The tolerance it exceeds.
        tolerance: f64,
    },

    /// A keyframe matrix is orthonormal but has determinant −1: a reflection.
    #[error(
        "keyframe {index} has determinant {determinant}: an orthonormal matrix with \
         det −1 is a reflection, not a rotation"
    )]
    KeyframeReflection {
        /// Index of the keyframe.
        index: usize,
        /// Its determinant.
        determinant: f64,
    },

    /// A keyframe quaternion is zero: it is no rotation.
    #[error("keyframe {index} is the zero quaternion, which represents no rotation")]
    ZeroQuaternion {
        /// Index of the keyframe.
        index: usize,
    },

    /// An orientation path takes one keyframe per waypoint.
    #[error(
        "{keyframes} keyframes given for a path with {waypoints} waypoints ({segments} \
         segments, {shape}): one keyframe per waypoint is needed"
    )]
    KeyframeCount {
        /// How many keyframes were given.
        keyframes: usize,
        /// How many waypoints the path has (segments + 1 open, segments closed).
        waypoints: usize,
        /// How many segments.
        segments: usize,
        /// "open" or "closed".
        shape: &'static str,
    },

    /// Two consecutive keyframes are (within a margin of) half a turn apart: the shortest
    /// rotation between them, which the segment follows, is ambiguous.
    #[error(
        "keyframes {first} and {second} (segment {segment}) are {angle} rad apart, within \
         {margin:e} of a half turn π: the shortest rotation between them is ambiguous; add \
         a waypoint (and its keyframe) between them"
    )]
    KeyframeHalfTurn {
        /// The segment joining them.
        segment: usize,
        /// Index of the first keyframe.
        first: usize,
        /// Index of the second keyframe.
        second: usize,
        /// The angle of R_firstᵀ R_second.
        angle: f64,
        /// The margin below π required.
        margin: f64,
    },

    /// The dimension P of a path file is not one this build supports.
    #[error("paths in R^{dimension} are not supported (supported: 2 to 6)")]
    UnsupportedDimension {
        /// The dimension asked for.
        dimension: usize,
    },

    /// A corner of a polyline turns back on itself (turn angle within `margin` of π): a
    /// blend (Remark 4.2.4) would have to slow to a near stop and turn on the spot, its
    /// speed ratio cos(θ/2) below [`super::blend::MIN_BLEND_SPEED`].
    #[error(
        "the corner at waypoint {waypoint} turns by {angle} rad, within {margin:e} of a full reversal π: \
         it cannot be blended (the blend would be nearly singular); split the path there or add a waypoint \
         to the side"
    )]
    CornerReversal {
        /// Index of the corner's waypoint.
        waypoint: usize,
        /// The turn angle θ (radians) between the incoming and the outgoing leg.
        angle: f64,
        /// The smallest π − θ accepted.
        margin: f64,
    },

    /// A curve that is not piecewise polynomial of a chosen degree (a polyline with its
    /// corners, or one with blended corners) is less smooth at its joints than the tube
    /// coordinates need (see [`PathError::DegreeTooLow`] for why C^(needed)).
    #[error(
        "the path is only C^{continuity} where its segments meet (corners, Remark 4.2.4), but with the {frame} \
         frame the tube coordinates in R^{dimension} read σ … σ^({needed}), which must be continuous \
         (C^{needed}); blend the corners (corners = \"blend\") or choose a frame that needs less"
    )]
    NotSmooth {
        /// The continuity order of the path at its joints.
        continuity: usize,
        /// The order needed.
        needed: usize,
        /// The moving frame's name.
        frame: &'static str,
        /// The path's dimension P.
        dimension: usize,
    },
}
