//! Wheeled ground vehicles (thesis §2.2.1): the kinematic model (2.8)–(2.9)
//!
//! (ẋ_b, θ̇) = R(θ) Σ(σ) γ_b,   σ̇ = γ_s,
//!
//! with R(θ) of (2.10), Σ(σ) ∈ R^{3×δ_b} of full rank, δ_b the degree of mobility and
//! δ_s the degree of steerability (δ_b + δ_s ∈ {2, 3}). The body-frame twist
//! ν = Σ(σ)γ_b = (forward, lateral, yaw rate) is what the base's own velocity loop and its
//! odometry see. Four wheel-configuration classes are built in:
//!
//! | class | δ_b | δ_s | Σ(σ) |
//! |---|---|---|---|
//! | [`VehicleKind::Unicycle`] (differential drive, (2.16)–(2.18)) | 2 | 0 | [e₁ e₃] |
//! | [`VehicleKind::CarLike`] (Example 1, (2.11)–(2.14)) | 1 | 1 | (1, 0, tan σ / l) |
//! | [`VehicleKind::Omnidirectional`] | 3 | 0 | I₃ |
//! | [`VehicleKind::TwoSteering`] | 1 | 2 | (1, (tan σ₁ + tan σ₂)/2, (tan σ₁ − tan σ₂)/l) |
//!
//! The two-steering-wheel vehicle has a steered wheel at +l/2 and one at −l/2 on the body
//! x axis; Σ follows from the no-slip condition of each wheel, −sin σᵢ ν₁ + cos σᵢ (ν₂ +
//! ω xᵢ) = 0, with γ_b the forward speed of the body origin (the midpoint). The car-like
//! vehicle's origin is the middle of its rear axle (so ν₂ = 0).
//!
//! Each class also gives ∂Σ/∂σ (needed by (5.19): the steering input acts on ÿ through
//! ∂Σ/∂σ·γ_b), the wheel speeds (for the wheel-speed limits of a real base), and the
//! limits: body velocities, steering angles and steering rates.

use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

use super::SystemError;

/// The wheel-configuration classes of §2.2.1, as a file names them; each has a default
/// vehicle ([`Vehicle::default_of`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum VehicleClass {
    /// Differential drive / unicycle (2.16)–(2.18), δ_b = 2, δ_s = 0; defaults of a
    /// Clearpath Husky (track 0.55 m, wheel radius 0.165 m, 1 m/s, 2 rad/s, wheels 9 rad/s).
    Unicycle,
    /// Car-like (Example 1, (2.11)–(2.14)), δ_b = 1, δ_s = 1; defaults of Example 6
    /// (l = 1 m, track 0.6 m, wheel radius 0.15 m, ±60°, 1.5 rad/s, 1 m/s, wheels 10 rad/s).
    CarLike,
    /// Omnidirectional (mecanum), δ_b = 3; defaults half span 0.5 m, wheel radius 0.1 m,
    /// 1 m/s, 1 m/s, 2 rad/s, wheels 20 rad/s.
    Omnidirectional,
    /// Two steering wheels at ±l/2, δ_b = 1, δ_s = 2; defaults l = 1 m, wheel radius
    /// 0.15 m, ±60°, 1.5 rad/s, 1 m/s, wheels 10 rad/s.
    TwoSteering,
}

impl VehicleClass {
    /// Whether the class steers (δ_s > 0).
    pub fn steers(self) -> bool {
        matches!(self, VehicleClass::CarLike | VehicleClass::TwoSteering)
    }
}

/// The wheel-configuration class and its geometry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum VehicleKind {
    /// Differential drive / unicycle (2.16)–(2.18): γ_b = (forward speed, yaw rate).
    Unicycle {
        /// Distance between the two driven wheels (m).
        track: f64,
        /// Wheel radius (m).
        wheel_radius: f64,
    },
    /// Car-like (Example 1, (2.11)–(2.14)): γ_b = forward speed of the rear axle,
    /// σ = steering angle.
    CarLike {
        /// Length l between the axles (m).
        length: f64,
        /// Distance between the rear wheels (m).
        track: f64,
        /// Wheel radius (m).
        wheel_radius: f64,
    },
    /// Omnidirectional (e.g. four mecanum wheels): γ_b = body twist (ν₁, ν₂, ω).
    Omnidirectional {
        /// Half the wheelbase plus half the track, a + b of the mecanum wheel equations (m).
        half_span: f64,
        /// Wheel radius (m).
        wheel_radius: f64,
    },
    /// Two steering wheels at ±l/2 on the body axis: γ_b = forward speed of the
    /// midpoint, σ = (front, rear) steering angles.
    TwoSteering {
        /// Distance l between the two steered wheels (m).
        length: f64,
        /// Wheel radius (m).
        wheel_radius: f64,
    },
}

/// Limits of a vehicle: body velocities (state bounds of γ_b, enforced by the real base
/// through its wheel-speed limit), steering angles and steering rates γ_s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleLimits {
    /// |γ_b,i| ≤ speed\[i\] (m/s or rad/s), δ_b entries.
    pub speed: Vec<f64>,
    /// Largest wheel angular speed (rad/s) of the real base's wheels.
    pub wheel_speed: f64,
    /// Steering angle lower limits σ_min (rad), δ_s entries.
    pub steer_min: Vec<f64>,
    /// Steering angle upper limits σ_max (rad), δ_s entries.
    pub steer_max: Vec<f64>,
    /// |γ_s,i| ≤ steer_rate\[i\] (rad/s), δ_s entries.
    pub steer_rate: Vec<f64>,
}

/// A wheeled vehicle: class, geometry and limits, validated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vehicle {
    kind: VehicleKind,
    limits: VehicleLimits,
}

/// The largest number of wheels any class reports in [`Vehicle::wheel_speeds`].
pub const MAX_WHEELS: usize = 4;

fn sec2(x: f64) -> f64 {
    let c = x.cos();
    1.0 / (c * c)
}

impl VehicleKind {
    /// Degree of mobility δ_b.
    pub fn mobility(&self) -> usize {
        match self {
            VehicleKind::Unicycle { .. } => 2,
            VehicleKind::CarLike { .. } | VehicleKind::TwoSteering { .. } => 1,
            VehicleKind::Omnidirectional { .. } => 3,
        }
    }

    /// Degree of steerability δ_s.
    pub fn steerability(&self) -> usize {
        match self {
            VehicleKind::Unicycle { .. } | VehicleKind::Omnidirectional { .. } => 0,
            VehicleKind::CarLike { .. } => 1,
            VehicleKind::TwoSteering { .. } => 2,
        }
    }

    fn lengths(&self) -> Vec<(&'static str, f64)> {
        match *self {
            VehicleKind::Unicycle { track, wheel_radius } => {
                vec![("track", track), ("wheel_radius", wheel_radius)]
            }
            VehicleKind::CarLike {
                length,
                track,
                wheel_radius,
            } => vec![
                ("length", length),
                ("track", track),
                ("wheel_radius", wheel_radius),
            ],
            VehicleKind::Omnidirectional {
                half_span,
                wheel_radius,
            } => vec![("half_span", half_span), ("wheel_radius", wheel_radius)],
            VehicleKind::TwoSteering { length, wheel_radius } => {
                vec![("length", length), ("wheel_radius", wheel_radius)]
            }
        }
    }
}

impl Vehicle {
    /// A vehicle; every length must be positive, the limits sized δ_b and δ_s, positive,
    /// and the steering ranges non-empty inside (−90°, 90°) (where tan σ is finite).
    pub fn new(kind: VehicleKind, limits: VehicleLimits) -> Result<Self, SystemError> {
        for (name, v) in kind.lengths() {
            SystemError::check_positive(name, v)?;
        }
        let (db, ds) = (kind.mobility(), kind.steerability());
        SystemError::check_dim("vehicle limits.speed", db, limits.speed.len())?;
        SystemError::check_dim("vehicle limits.steer_min", ds, limits.steer_min.len())?;
        SystemError::check_dim("vehicle limits.steer_max", ds, limits.steer_max.len())?;
        SystemError::check_dim("vehicle limits.steer_rate", ds, limits.steer_rate.len())?;
        for &s in &limits.speed {
            SystemError::check_positive("vehicle limits.speed", s)?;
        }
        SystemError::check_positive("vehicle limits.wheel_speed", limits.wheel_speed)?;
        for &s in &limits.steer_rate {
            SystemError::check_positive("vehicle limits.steer_rate", s)?;
        }
        let right = std::f64::consts::FRAC_PI_2;
        for (index, (&min, &max)) in limits.steer_min.iter().zip(&limits.steer_max).enumerate() {
            if min.is_nan() || max.is_nan() || min >= max {
                return Err(SystemError::LimitsInverted {
                    what: "steering",
                    index,
                    min,
                    max,
                });
            }
            if min <= -right || max >= right {
                return Err(SystemError::InvalidParameter {
                    name: format!("vehicle limits.steer_min/max[{index}]"),
                    value: if min <= -right { min } else { max },
                    reason: "steering limits must lie inside (−90°, 90°)".into(),
                });
            }
        }
        Ok(Vehicle { kind, limits })
    }

    /// A differential-drive base like the Clearpath Husky (§2.2.3): track 0.55 m, wheel
    /// radius 0.165 m, 1 m/s and 2 rad/s, wheel speed 9 rad/s. Representative values.
    pub fn husky() -> Self {
        Vehicle {
            kind: VehicleKind::Unicycle {
                track: 0.55,
                wheel_radius: 0.165,
            },
            limits: VehicleLimits {
                speed: vec![1.0, 2.0],
                wheel_speed: 9.0,
                steer_min: Vec::new(),
                steer_max: Vec::new(),
                steer_rate: Vec::new(),
            },
        }
    }

    /// The car of Example 6: l = 1 m, σ ∈ [−60°, 60°], steering rate 1.5 rad/s, 1 m/s.
    pub fn example6_car() -> Self {
        let lim = 60f64.to_radians();
        Vehicle {
            kind: VehicleKind::CarLike {
                length: 1.0,
                track: 0.6,
                wheel_radius: 0.15,
            },
            limits: VehicleLimits {
                speed: vec![1.0],
                wheel_speed: 10.0,
                steer_min: vec![-lim],
                steer_max: vec![lim],
                steer_rate: vec![1.5],
            },
        }
    }

    /// The default vehicle of a class (what [`VehicleClass`] lists): the Husky, Example
    /// 6's car, and representative omnidirectional and two-steering bases.
    pub fn default_of(class: VehicleClass) -> Self {
        let sixty = 60f64.to_radians();
        match class {
            VehicleClass::Unicycle => Vehicle::husky(),
            VehicleClass::CarLike => Vehicle::example6_car(),
            VehicleClass::Omnidirectional => Vehicle {
                kind: VehicleKind::Omnidirectional {
                    half_span: 0.5,
                    wheel_radius: 0.1,
                },
                limits: VehicleLimits {
                    speed: vec![1.0, 1.0, 2.0],
                    wheel_speed: 20.0,
                    steer_min: Vec::new(),
                    steer_max: Vec::new(),
                    steer_rate: Vec::new(),
                },
            },
            VehicleClass::TwoSteering => Vehicle {
                kind: VehicleKind::TwoSteering {
                    length: 1.0,
                    wheel_radius: 0.15,
                },
                limits: VehicleLimits {
                    speed: vec![1.0],
                    wheel_speed: 10.0,
                    steer_min: vec![-sixty; 2],
                    steer_max: vec![sixty; 2],
                    steer_rate: vec![1.5; 2],
                },
            },
        }
    }

    /// The outline of the base in its body frame (m), for the reports' snapshots: a
    /// rectangle around the wheels (the car from its rear axle to past the front axle).
    pub fn footprint(&self) -> Vec<[f64; 2]> {
        let rect = |x0: f64, x1: f64, w: f64| vec![[x0, -w], [x1, -w], [x1, w], [x0, w]];
        match self.kind {
            VehicleKind::Unicycle { track, wheel_radius } => {
                let half = wheel_radius * 2.5;
                rect(-half, half, 0.5 * track + 0.05)
            }
            VehicleKind::CarLike { length, track, .. } => rect(-0.2, length + 0.2, 0.5 * track + 0.05),
            VehicleKind::Omnidirectional { half_span, .. } => {
                let a = 0.6 * half_span;
                rect(-a, a, 0.4 * half_span)
            }
            VehicleKind::TwoSteering { length, .. } => rect(-0.5 * length - 0.15, 0.5 * length + 0.15, 0.3),
        }
    }

    /// The class and geometry.
    pub fn kind(&self) -> &VehicleKind {
        &self.kind
    }
    /// The limits.
    pub fn limits(&self) -> &VehicleLimits {
        &self.limits
    }
    /// Degree of mobility δ_b.
    pub fn mobility(&self) -> usize {
        self.kind.mobility()
    }
    /// Degree of steerability δ_s.
    pub fn steerability(&self) -> usize {
        self.kind.steerability()
    }

    /// R(θ) of (2.10).
    pub fn rotation(theta: f64) -> Matrix3<f64> {
        let (s, c) = theta.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// Σ(σ) of (2.8): the first δ_b columns of the returned matrix (the rest are zero).
    pub fn sigma(&self, steer: &[f64]) -> Matrix3<f64> {
        let mut m = Matrix3::zeros();
        match self.kind {
            VehicleKind::Unicycle { .. } => {
                m[(0, 0)] = 1.0;
                m[(2, 1)] = 1.0;
            }
            VehicleKind::CarLike { length, .. } => {
                m[(0, 0)] = 1.0;
                m[(2, 0)] = steer[0].tan() / length;
            }
            VehicleKind::Omnidirectional { .. } => m = Matrix3::identity(),
            VehicleKind::TwoSteering { length, .. } => {
                let (t1, t2) = (steer[0].tan(), steer[1].tan());
                m[(0, 0)] = 1.0;
                m[(1, 0)] = 0.5 * (t1 + t2);
                m[(2, 0)] = (t1 - t2) / length;
            }
        }
        m
    }

    /// ∂Σ/∂σ_j (j < δ_s), in the layout of [`Vehicle::sigma`]; zero for j ≥ δ_s.
    pub fn sigma_derivative(&self, steer: &[f64], j: usize) -> Matrix3<f64> {
        let mut m = Matrix3::zeros();
        match self.kind {
            VehicleKind::CarLike { length, .. } if j == 0 => {
                m[(2, 0)] = sec2(steer[0]) / length;
            }
            VehicleKind::TwoSteering { length, .. } if j < 2 => {
                let d = sec2(steer[j]);
                m[(1, 0)] = 0.5 * d;
                m[(2, 0)] = if j == 0 { d / length } else { -d / length };
            }
            _ => {}
        }
        m
    }

    /// The body twist ν = Σ(σ) γ_b (forward, lateral, yaw rate).
    pub fn twist(&self, steer: &[f64], gamma: &[f64]) -> [f64; 3] {
        let s = self.sigma(steer);
        let mut nu = [0.0; 3];
        for (r, n) in nu.iter_mut().enumerate() {
            for (c, g) in gamma.iter().enumerate() {
                *n += s[(r, c)] * g;
            }
        }
        nu
    }

    /// Wheel angular speeds (rad/s) for steering σ and body velocity γ_b; returns how
    /// many wheels the class has (≤ [`MAX_WHEELS`]). Linear in γ_b.
    pub fn wheel_speeds(&self, steer: &[f64], gamma: &[f64], out: &mut [f64; MAX_WHEELS]) -> usize {
        let nu = self.twist(steer, gamma);
        match self.kind {
            VehicleKind::Unicycle { track, wheel_radius }
            | VehicleKind::CarLike {
                track, wheel_radius, ..
            } => {
                out[0] = (nu[0] - 0.5 * track * nu[2]) / wheel_radius;
                out[1] = (nu[0] + 0.5 * track * nu[2]) / wheel_radius;
                2
            }
            VehicleKind::Omnidirectional {
                half_span,
                wheel_radius,
            } => {
                let w = half_span * nu[2];
                out[0] = (nu[0] - nu[1] - w) / wheel_radius;
                out[1] = (nu[0] + nu[1] + w) / wheel_radius;
                out[2] = (nu[0] + nu[1] - w) / wheel_radius;
                out[3] = (nu[0] - nu[1] + w) / wheel_radius;
                4
            }
            VehicleKind::TwoSteering { length, wheel_radius } => {
                // Signed speed along each wheel's heading: (ν₁, ν₂ + ω xᵢ)·(cos σᵢ, sin σᵢ).
                for (i, x) in [0.5 * length, -0.5 * length].into_iter().enumerate() {
                    let (s, c) = steer[i].sin_cos();
                    out[i] = (c * nu[0] + s * (nu[1] + nu[2] * x)) / wheel_radius;
                }
                2
            }
        }
    }

    /// The factor s ∈ (0, 1] that scales γ_b so that no wheel exceeds the wheel-speed
    /// limit and no body velocity its bound (a base's velocity loop scales its command
    /// down uniformly, keeping the curvature).
    pub fn speed_scale(&self, steer: &[f64], gamma: &[f64]) -> f64 {
        let mut w = [0.0; MAX_WHEELS];
        let n = self.wheel_speeds(steer, gamma, &mut w);
        let mut s: f64 = 1.0;
        for wi in &w[..n] {
            if wi.abs() > self.limits.wheel_speed {
                s = s.min(self.limits.wheel_speed / wi.abs());
            }
        }
        for (g, lim) in gamma.iter().zip(&self.limits.speed) {
            if g.abs() > *lim {
                s = s.min(lim / g.abs());
            }
        }
        s
    }
}
