//! What bounds the speed: joint velocity and acceleration limits, the tool speed cap and
//! the process speed ([`Limits`]), general linear rows lo ≤ a s̈ + b ṡ² + c ≤ hi such as
//! torque bounds ([`LinearConstraint`]), and the boundary conditions ([`Ends`]).

use super::error::PlanError;

/// Joint limits and speed caps.
///
/// Along the path q̇_j = q'_j ṡ and q̈_j = q'_j s̈ + q''_j ṡ², so the limits read
///
/// ```text
/// |q'_j ṡ| ≤ v_j                    (x = ṡ² ≤ (v_j / |q'_j|)², the maximum velocity curve)
/// |q'_j s̈ + q''_j ṡ²| ≤ a_j         (for each x an interval of s̈, linear in x)
/// ```
///
/// Since s is the tool's arclength (|dp/ds| = 1), the tool speed is ṡ itself, and both
/// caps read ṡ ≤ cap: [`Limits::tool_speed`] is a hard limit, [`Limits::process_speed`]
/// the constant speed a process asks for. The time-optimal profile under a cap is the
/// largest feasible one below it, so it equals the process speed wherever the other
/// limits let it and drops below only where one forces it (near the ends, in tight
/// bends). When both are set the smaller one binds. [`Limits::speed_along`] is a cap
/// that varies along the path, one per grid point (a program's feed of each move): the
/// same row, with its own value at each point.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// v_j > 0 (rad/s or m/s), one per joint.
    pub velocity: Vec<f64>,
    /// a_j > 0 (rad/s² or m/s²), one per joint.
    pub acceleration: Vec<f64>,
    /// ṡ ≤ this (m/s), if set.
    pub tool_speed: Option<f64>,
    /// The constant speed (m/s) to hold wherever the limits allow, if set.
    pub process_speed: Option<f64>,
    /// ṡ ≤ this at each grid point (m/s), if set: one per grid point of the joint path.
    pub speed_along: Option<Vec<f64>>,
    /// A factor in (0, 1] at each grid point on every acceleration limit and on the room
    /// each linear row leaves around its offset c, if set (the re-check of a smoothed
    /// profile tightens the limits where the smoothing went past them,
    /// [`super::smoothed_within_limits`]).
    pub limit_scale: Option<Vec<f64>>,
}

impl Limits {
    /// Velocity and acceleration limits, no caps.
    #[must_use]
    pub fn new(velocity: Vec<f64>, acceleration: Vec<f64>) -> Self {
        Self {
            velocity,
            acceleration,
            tool_speed: None,
            process_speed: None,
            speed_along: None,
            limit_scale: None,
        }
    }

    /// The same limits with a tool speed cap.
    #[must_use]
    pub fn with_tool_speed(self, cap: f64) -> Self {
        Self {
            tool_speed: Some(cap),
            ..self
        }
    }

    /// The same limits with a speed cap at each grid point (m/s).
    #[must_use]
    pub fn with_speed_along(self, caps: Vec<f64>) -> Self {
        Self {
            speed_along: Some(caps),
            ..self
        }
    }

    /// The same limits with a process speed.
    #[must_use]
    pub fn with_process_speed(self, speed: f64) -> Self {
        Self {
            process_speed: Some(speed),
            ..self
        }
    }

    /// Checks the limits for a path of `joints` joints and `points` grid points.
    ///
    /// # Errors
    ///
    /// [`PlanError::DimensionMismatch`] (not one limit per joint, or not one
    /// [`Limits::speed_along`] cap per grid point),
    /// [`PlanError::BadLimit`] naming the joint and the limit (≤ 0, NaN or infinite),
    /// [`PlanError::BadSpeed`] (a cap ≤ 0, NaN or infinite).
    pub fn validate(&self, joints: usize, points: usize) -> Result<(), PlanError> {
        if let Some(caps) = &self.speed_along {
            if caps.len() != points {
                return Err(PlanError::DimensionMismatch {
                    what: "speed caps along the path",
                    index: None,
                    expected: points,
                    found: caps.len(),
                });
            }
            if let Some(&value) = caps.iter().find(|&&v| !is_positive(v)) {
                return Err(PlanError::BadSpeed {
                    what: "a speed cap along the path",
                    need: "positive and finite",
                    value,
                });
            }
        }
        if let Some(scale) = &self.limit_scale {
            if scale.len() != points {
                return Err(PlanError::DimensionMismatch {
                    what: "limit scales along the path",
                    index: None,
                    expected: points,
                    found: scale.len(),
                });
            }
            if let Some(&value) = scale.iter().find(|&&v| !(is_positive(v) && v <= 1.0)) {
                return Err(PlanError::BadSpeed {
                    what: "a limit scale along the path",
                    need: "in (0, 1]",
                    value,
                });
            }
        }
        for (what, list) in [("velocity", &self.velocity), ("acceleration", &self.acceleration)] {
            if list.len() != joints {
                return Err(PlanError::DimensionMismatch {
                    what: if what == "velocity" {
                        "velocity limits"
                    } else {
                        "acceleration limits"
                    },
                    index: None,
                    expected: joints,
                    found: list.len(),
                });
            }
            if let Some(joint) = list.iter().position(|&v| !is_positive(v)) {
                return Err(PlanError::BadLimit {
                    what,
                    joint,
                    value: list[joint],
                });
            }
        }
        for (what, cap) in [
            ("the tool speed cap", self.tool_speed),
            ("the process speed", self.process_speed),
        ] {
            if let Some(value) = cap.filter(|&v| !is_positive(v)) {
                return Err(PlanError::BadSpeed {
                    what,
                    need: "positive and finite",
                    value,
                });
            }
        }
        Ok(())
    }
}

/// One linear constraint row, lower ≤ a_i s̈ + b_i ṡ² + c_i ≤ upper at every grid point i
/// (TOPP-RA's canonical first-order constraint a(s) u + b(s) x + c(s) ∈ C(s), one row).
///
/// Torque bounds are rows of this form: with M(q), the Coriolis matrix C(q, q̇) and the
/// gravity g(q) at the grid point,
///
/// ```text
/// τ = M q' s̈ + (M q'' + C(q, q') q') ṡ² + g,
/// ```
///
/// so joint j's row is a = (M q')_j, b = (M q'' + C(q, q') q')_j, c = g_j with
/// [lower, upper] = [−τ_j,max, τ_j,max].
///
/// Either bound may be infinite (a one-sided row), not both on the wrong side.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearConstraint {
    /// a_i, one per grid point.
    pub a: Vec<f64>,
    /// b_i, one per grid point.
    pub b: Vec<f64>,
    /// c_i, one per grid point.
    pub c: Vec<f64>,
    /// The lower bound (may be −∞).
    pub lower: f64,
    /// The upper bound (may be +∞).
    pub upper: f64,
}

impl LinearConstraint {
    /// Checks the row, numbered `row`, for a path of `points` grid points.
    ///
    /// # Errors
    ///
    /// [`PlanError::DimensionMismatch`] (a, b or c without one entry per grid point;
    /// `index` is the row), [`PlanError::NonFinite`] (an entry),
    /// [`PlanError::BadBounds`] (NaN, lower > upper, lower = +∞ or upper = −∞).
    pub fn validate(&self, row: usize, points: usize) -> Result<(), PlanError> {
        for (what, list) in [
            ("linear constraint a", &self.a),
            ("linear constraint b", &self.b),
            ("linear constraint c", &self.c),
        ] {
            if list.len() != points {
                return Err(PlanError::DimensionMismatch {
                    what,
                    index: Some(row),
                    expected: points,
                    found: list.len(),
                });
            }
            if let Some(index) = list.iter().position(|v| !v.is_finite()) {
                return Err(PlanError::NonFinite {
                    what,
                    index,
                    joint: None,
                    value: list[index],
                });
            }
        }
        let (lower, upper) = (self.lower, self.upper);
        if lower.is_nan()
            || upper.is_nan()
            || lower > upper
            || lower == f64::INFINITY
            || upper == f64::NEG_INFINITY
        {
            return Err(PlanError::BadBounds { row, lower, upper });
        }
        Ok(())
    }
}

/// The boundary conditions of the speed profile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ends {
    /// An open path from rest to rest: ṡ(s_0) = ṡ(s_N) = 0.
    Rest,
    /// An open path with given speeds ṡ(s_0) = `start`, ṡ(s_N) = `end` (≥ 0, m/s).
    Given {
        /// ṡ at s_0.
        start: f64,
        /// ṡ at s_N.
        end: f64,
    },
    /// A closed path in steady state: s_N is s_0 again, and the profile is the fastest
    /// with ṡ(s_0) = ṡ(s_N) (the grid's last point must repeat the first's q', q'':
    /// [`JointPath::check_closed`](super::JointPath::check_closed)).
    Periodic,
}

impl Ends {
    /// Checks given speeds.
    ///
    /// # Errors
    ///
    /// [`PlanError::BadSpeed`] for a negative, NaN or infinite start or end speed.
    pub fn validate(&self) -> Result<(), PlanError> {
        if let Self::Given { start, end } = *self {
            for (what, value) in [("the start speed", start), ("the end speed", end)] {
                if !(value.is_finite() && value >= 0.0) {
                    return Err(PlanError::BadSpeed {
                        what,
                        need: "non-negative and finite",
                        value,
                    });
                }
            }
        }
        Ok(())
    }
}

fn is_positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}
