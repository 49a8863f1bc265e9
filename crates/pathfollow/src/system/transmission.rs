//! How an input reaches a joint: a direct drive (torque motor, or the CPM waist's DC
//! motor through a worm gear, (2.5) first line), a DC linear actuator pushing across a
//! triangle (2.6) with the motor model (2.5) as derived in SPEC-NOTES E7, a geared motor
//! of any arm ([`MotorDrive`]: gear ratio, rotor inertia, viscous and Coulomb friction,
//! motor constant), or nothing.

use serde::{Deserialize, Serialize};

use super::SystemError;

/// The mounting triangle of a linear actuator, (2.6):
///
/// d = l(q) = √(a² + h² − 2 a h cos(q + β)) − L.
///
/// `a` and `h` are the distances from the joint axis to the actuator's two mounting
/// pins (on the parent and on the child link); the thesis calls the first one a_i too,
/// which is *not* the link length of the forward kinematics. The triangle's angle at the
/// joint is θ = q + β; the map is monotone (and the actuator has leverage) for
/// θ ∈ (0, π), the branch [`ActuatorGeometry::joint_angle`] inverts onto.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActuatorGeometry {
    /// Pin distance on the parent link a (m).
    pub a: f64,
    /// Pin distance on the child link h (m).
    pub h: f64,
    /// Angle offset β (rad).
    pub beta: f64,
    /// Retracted (housing) length L (m): the pin-to-pin length at d = 0.
    pub housing: f64,
    /// Stroke d_max (m): the extension ranges over [0, d_max].
    pub stroke: f64,
}

/// l(q), l'(q) = ∂l/∂q = ζ(q) and l''(q) at one q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extension {
    /// Extension d = l(q) (m).
    pub d: f64,
    /// l'(q) = a h sin(q+β)/(L + d) (m/rad): the lever arm ζ of E7.
    pub dl: f64,
    /// l''(q) (m/rad²).
    pub ddl: f64,
}

impl ActuatorGeometry {
    /// Validates a > 0, h > 0, L > 0, stroke > 0, a ≠ h, finite β, and that the stroke
    /// fits inside the triangle's range |a − h| ≤ L + d ≤ a + h.
    pub fn new(a: f64, h: f64, beta: f64, housing: f64, stroke: f64) -> Result<Self, SystemError> {
        let g = ActuatorGeometry {
            a,
            h,
            beta,
            housing,
            stroke,
        };
        g.validate("actuator")?;
        Ok(g)
    }

    /// Checks the invariants of [`ActuatorGeometry::new`]; `name` prefixes the parameter.
    pub fn validate(&self, name: &str) -> Result<(), SystemError> {
        SystemError::check_positive(&format!("{name}.a"), self.a)?;
        SystemError::check_positive(&format!("{name}.h"), self.h)?;
        SystemError::check_positive(&format!("{name}.housing"), self.housing)?;
        SystemError::check_positive(&format!("{name}.stroke"), self.stroke)?;
        if !self.beta.is_finite() {
            return Err(SystemError::InvalidParameter {
                name: format!("{name}.beta"),
                value: self.beta,
                reason: "must be finite".into(),
            });
        }
        let lo = (self.a - self.h).abs();
        let hi = self.a + self.h;
        if self.housing <= lo || self.housing + self.stroke >= hi {
            return Err(SystemError::InvalidParameter {
                name: format!("{name}.stroke"),
                value: self.stroke,
                reason: format!(
                    "actuator length range [{}, {}] must lie strictly inside the triangle's ({lo}, {hi})",
                    self.housing,
                    self.housing + self.stroke
                ),
            });
        }
        Ok(())
    }

    /// l(q), l'(q), l''(q) of (2.6).
    pub fn extension(&self, q: f64) -> Extension {
        let (s, c) = (q + self.beta).sin_cos();
        let ah = self.a * self.h;
        let len = (self.a * self.a + self.h * self.h - 2.0 * ah * c).sqrt();
        let dl = ah * s / len;
        // d/dq (ah sin θ / len) = (ah cos θ − (l')²) / len
        let ddl = (ah * c - dl * dl) / len;
        Extension {
            d: len - self.housing,
            dl,
            ddl,
        }
    }

    /// The inverse of (2.6) on the branch θ = q + β ∈ [0, π]: q = l⁻¹(d). Extensions
    /// outside the triangle's range are clamped onto it (a quantized reading at a
    /// degenerate triangle), so the result is always finite.
    pub fn joint_angle(&self, d: f64) -> f64 {
        let len = d + self.housing;
        let c = (self.a * self.a + self.h * self.h - len * len) / (2.0 * self.a * self.h);
        c.clamp(-1.0, 1.0).acos() - self.beta
    }

    /// The joint interval [l⁻¹(0), l⁻¹(d_max)] the stroke allows.
    pub fn joint_range(&self) -> (f64, f64) {
        (self.joint_angle(0.0), self.joint_angle(self.stroke))
    }

    /// Distance of the extension at q to the nearer stroke end, min(d, d_max − d) (m);
    /// negative outside the stroke.
    pub fn stroke_margin(&self, q: f64) -> f64 {
        let d = self.extension(q).d;
        d.min(self.stroke - d)
    }
}

/// A rotary (or linear) motor driving one joint through a gear of ratio r, the (2.5)
/// motor model for any arm: with the motor angle q_m = r q and the motor torque K u,
///
/// J_m q̈_m + B_m q̇_m + τ_c = K u − τ/r   ⇒
/// M_ii += r² J_m,   bias_i += (b + r² B_m) q̇ + f_c tanh(q̇/ε),   A_ii = r K,
///
/// so that (2.2)'s A(q) is diagonal with r K. `viscous` (b, joint side) lumps r² B_m
/// and, for a voltage input, the back-EMF damping r² K_t K_b / R
/// ([`MotorDrive::voltage`]); the Coulomb friction f_c (joint side) is smoothed by
/// tanh(q̇/ε) so the model stays differentiable. [`MotorDrive::torque`] is the ideal
/// torque source (r = 1, K = 1, no inertia or friction): the default for URDF arms.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MotorDrive {
    /// Gear ratio r = q̇_m / q̇ (> 0).
    pub gear_ratio: f64,
    /// Rotor inertia J_m on the motor side (kg·m²); the joint sees r² J_m (armature).
    pub rotor_inertia: f64,
    /// Viscous friction b on the joint side (N·m·s/rad or N·s/m), back-EMF included.
    pub viscous: f64,
    /// Coulomb friction f_c on the joint side (N·m or N).
    pub coulomb: f64,
    /// Velocity ε of the tanh smoothing of the Coulomb term (rad/s or m/s, > 0).
    pub coulomb_smoothing: f64,
    /// Motor constant K: motor torque per input unit (N·m/A for a current input,
    /// N·m/V = K_t/R for a voltage input).
    pub motor_constant: f64,
    /// Bound |u| ≤ input_limit in input units (∞ for none).
    pub input_limit: f64,
}

impl MotorDrive {
    /// The ideal torque source: u is the joint torque (or force).
    pub fn torque() -> Self {
        MotorDrive {
            gear_ratio: 1.0,
            rotor_inertia: 0.0,
            viscous: 0.0,
            coulomb: 0.0,
            coulomb_smoothing: 1e-2,
            motor_constant: 1.0,
            input_limit: f64::INFINITY,
        }
    }

    /// A DC motor driven by its armature voltage u (the CPM's inputs, (2.5)): torque
    /// constant `kt` (N·m/A), back-EMF constant `kb` (V·s/rad), armature resistance
    /// `resistance` (Ω), inductance neglected. Then K = K_t/R and the back-EMF adds
    /// r² K_t K_b / R to the joint's viscous friction. `viscous` and `coulomb` are the
    /// mechanical frictions on the joint side; `volts` bounds |u|.
    #[allow(clippy::too_many_arguments)]
    pub fn voltage(
        gear_ratio: f64,
        rotor_inertia: f64,
        kt: f64,
        kb: f64,
        resistance: f64,
        viscous: f64,
        coulomb: f64,
        volts: f64,
    ) -> Self {
        MotorDrive {
            gear_ratio,
            rotor_inertia,
            viscous: viscous + gear_ratio * gear_ratio * kt * kb / resistance,
            coulomb,
            coulomb_smoothing: 1e-2,
            motor_constant: kt / resistance,
            input_limit: volts,
        }
    }

    /// A geared DC motor of [`DcMotor::REPRESENTATIVE`] with voltage input, no joint
    /// friction, unbounded: the default `dc_voltage` drive of a URDF arm.
    pub fn representative_voltage(gear_ratio: f64) -> Self {
        DcMotor::REPRESENTATIVE.drive(gear_ratio, 0.0, 0.0, f64::INFINITY)
    }

    /// The joint torque per unit input, A_ii = r K.
    pub fn gain(&self) -> f64 {
        self.gear_ratio * self.motor_constant
    }

    /// The armature r² J_m added to M_ii.
    pub fn armature(&self) -> f64 {
        self.gear_ratio * self.gear_ratio * self.rotor_inertia
    }

    /// The friction torque b q̇ + f_c tanh(q̇/ε) it adds to the bias.
    pub fn friction(&self, qd: f64) -> f64 {
        self.viscous * qd + self.coulomb * (qd / self.coulomb_smoothing).tanh()
    }

    /// Checks signs and finiteness; `name` prefixes the parameter in errors.
    pub fn validate(&self, name: &str) -> Result<(), SystemError> {
        SystemError::check_positive(&format!("{name}.gear_ratio"), self.gear_ratio)?;
        if self.rotor_inertia < 0.0 {
            return Err(SystemError::NegativeMass {
                name: format!("{name}.rotor_inertia"),
                value: self.rotor_inertia,
            });
        }
        SystemError::check_nonnegative(&format!("{name}.rotor_inertia"), self.rotor_inertia)?;
        SystemError::check_nonnegative(&format!("{name}.viscous"), self.viscous)?;
        SystemError::check_nonnegative(&format!("{name}.coulomb"), self.coulomb)?;
        SystemError::check_positive(&format!("{name}.coulomb_smoothing"), self.coulomb_smoothing)?;
        if !(self.motor_constant.is_finite() && self.motor_constant != 0.0) {
            return Err(SystemError::InvalidParameter {
                name: format!("{name}.motor_constant"),
                value: self.motor_constant,
                reason: "must be finite and non-zero".into(),
            });
        }
        if self.input_limit.is_nan() || self.input_limit <= 0.0 {
            return Err(SystemError::InvalidParameter {
                name: format!("{name}.input_limit"),
                value: self.input_limit,
                reason: "must be > 0 (∞ for none)".into(),
            });
        }
        Ok(())
    }
}

/// The transmission of one joint. In (2.2) form it adds to M (reflected inertia), to
/// the bias (damping and, for the linear actuator, the l'' term of E7) and fills A.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Transmission {
    /// τ = gain·u − damping·q̇ − rotor_inertia·q̈. For the CPM waist (2.5) first line
    /// with q_m1 = r₁q₁: gain = r₁K₁, rotor_inertia = r₁²J_m1, damping = r₁²B₁. A torque
    /// motor (Example 4) has gain 1, rotor_inertia 0, damping = viscous friction.
    Direct {
        /// Joint torque (or force) per unit input.
        gain: f64,
        /// Reflected rotor inertia (kg·m², or kg for a prismatic joint).
        rotor_inertia: f64,
        /// Viscous damping (N·m·s/rad or N·s/m).
        damping: f64,
    },
    /// A DC linear actuator across the triangle (2.6) with the motor model (2.5),
    /// collected as in SPEC-NOTES E7: with d = l(q), τ = F l'(q) and
    /// F = rρ(K u − J_m d̈ − B ḋ),
    ///
    /// M_ii += rρJ_m l'²,   bias_i += rρJ_m l' l'' q̇² + rρB l'² q̇,   A_ii = rρK l'.
    ///
    /// The lumped products are the parameters (only they enter the dynamics).
    LinearActuator {
        /// The mounting triangle.
        geometry: ActuatorGeometry,
        /// r_iρ_iJ_mi: rotor inertia reflected to the rod (kg).
        reflected_inertia: f64,
        /// r_iρ_iB_i: motor damping reflected to the rod (N·s/m), back-EMF included.
        damping: f64,
        /// r_iρ_iK_i: rod force per unit input (N per input unit).
        gain: f64,
    },
    /// A geared motor of any arm, [`MotorDrive`] ((2.5) for a rotary joint).
    Motor(MotorDrive),
    /// An unactuated joint with viscous damping; it takes no input column.
    Passive {
        /// Viscous damping.
        damping: f64,
    },
}

impl Transmission {
    /// Whether the joint takes an input.
    pub fn is_actuated(&self) -> bool {
        !matches!(self, Transmission::Passive { .. })
    }

    /// Whether the input is the joint torque (or force) itself: unit gain, no reflected
    /// inertia, no friction. Its bound, if any, is then a torque bound.
    pub fn is_ideal_torque(&self) -> bool {
        match *self {
            Transmission::Direct {
                gain,
                rotor_inertia,
                damping,
            } => gain == 1.0 && rotor_inertia == 0.0 && damping == 0.0,
            Transmission::Motor(d) => {
                d.gear_ratio == 1.0
                    && d.motor_constant == 1.0
                    && d.rotor_inertia == 0.0
                    && d.viscous == 0.0
                    && d.coulomb == 0.0
            }
            _ => false,
        }
    }

    /// Checks signs and finiteness; `name` prefixes the parameter in errors.
    pub fn validate(&self, name: &str) -> Result<(), SystemError> {
        match self {
            Transmission::Direct {
                gain,
                rotor_inertia,
                damping,
            } => {
                if !gain.is_finite() {
                    return Err(SystemError::InvalidParameter {
                        name: format!("{name}.gain"),
                        value: *gain,
                        reason: "must be finite".into(),
                    });
                }
                if *rotor_inertia < 0.0 {
                    return Err(SystemError::NegativeMass {
                        name: format!("{name}.rotor_inertia"),
                        value: *rotor_inertia,
                    });
                }
                SystemError::check_nonnegative(&format!("{name}.rotor_inertia"), *rotor_inertia)?;
                SystemError::check_nonnegative(&format!("{name}.damping"), *damping)
            }
            Transmission::LinearActuator {
                geometry,
                reflected_inertia,
                damping,
                gain,
            } => {
                geometry.validate(&format!("{name}.geometry"))?;
                if *reflected_inertia < 0.0 {
                    return Err(SystemError::NegativeMass {
                        name: format!("{name}.reflected_inertia"),
                        value: *reflected_inertia,
                    });
                }
                SystemError::check_nonnegative(&format!("{name}.reflected_inertia"), *reflected_inertia)?;
                SystemError::check_nonnegative(&format!("{name}.damping"), *damping)?;
                if !gain.is_finite() {
                    return Err(SystemError::InvalidParameter {
                        name: format!("{name}.gain"),
                        value: *gain,
                        reason: "must be finite".into(),
                    });
                }
                Ok(())
            }
            Transmission::Motor(drive) => drive.validate(name),
            Transmission::Passive { damping } => {
                SystemError::check_nonnegative(&format!("{name}.damping"), *damping)
            }
        }
    }

    /// The linear actuator's geometry, if any.
    pub fn geometry(&self) -> Option<&ActuatorGeometry> {
        match self {
            Transmission::LinearActuator { geometry, .. } => Some(geometry),
            _ => None,
        }
    }

    /// Adds this transmission's terms at (q, q̇) to M_ii and bias_i; returns the input
    /// gain A_ii (0 for a passive joint).
    pub(crate) fn add_terms(&self, q: f64, qd: f64, m_ii: &mut f64, bias_i: &mut f64) -> f64 {
        match *self {
            Transmission::Direct {
                gain,
                rotor_inertia,
                damping,
            } => {
                *m_ii += rotor_inertia;
                *bias_i += damping * qd;
                gain
            }
            Transmission::LinearActuator {
                geometry,
                reflected_inertia,
                damping,
                gain,
            } => {
                let e = geometry.extension(q);
                *m_ii += reflected_inertia * e.dl * e.dl;
                *bias_i += reflected_inertia * e.dl * e.ddl * qd * qd + damping * e.dl * e.dl * qd;
                gain * e.dl
            }
            Transmission::Motor(drive) => {
                *m_ii += drive.armature();
                *bias_i += drive.friction(qd);
                drive.gain()
            }
            Transmission::Passive { damping } => {
                *bias_i += damping * qd;
                0.0
            }
        }
    }

    /// A copy with gain, inertia and damping multiplied by the given factors.
    pub(crate) fn scaled(&self, gain_s: f64, inertia_s: f64, damping_s: f64) -> Transmission {
        match *self {
            Transmission::Direct {
                gain,
                rotor_inertia,
                damping,
            } => Transmission::Direct {
                gain: gain * gain_s,
                rotor_inertia: rotor_inertia * inertia_s,
                damping: damping * damping_s,
            },
            Transmission::LinearActuator {
                geometry,
                reflected_inertia,
                damping,
                gain,
            } => Transmission::LinearActuator {
                geometry,
                reflected_inertia: reflected_inertia * inertia_s,
                damping: damping * damping_s,
                gain: gain * gain_s,
            },
            Transmission::Motor(drive) => Transmission::Motor(MotorDrive {
                motor_constant: drive.motor_constant * gain_s,
                rotor_inertia: drive.rotor_inertia * inertia_s,
                viscous: drive.viscous * damping_s,
                coulomb: drive.coulomb * damping_s,
                ..drive
            }),
            Transmission::Passive { damping } => Transmission::Passive {
                damping: damping * damping_s,
            },
        }
    }
}

/// The electrical and rotor constants of a DC motor, (2.5) for any joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DcMotor {
    /// Rotor inertia J_m on the motor side (kg·m²).
    pub rotor_inertia: f64,
    /// Torque constant K_t (N·m/A).
    pub kt: f64,
    /// Back-EMF constant K_b (V·s/rad).
    pub kb: f64,
    /// Armature resistance R (Ω).
    pub resistance: f64,
}

impl DcMotor {
    /// A representative small servo motor (not a manufacturer's data): J_m = 5·10⁻⁵
    /// kg·m², K_t = K_b = 0.05, R = 1 Ω, so that A_ii = 0.05 r N·m/V and the back-EMF
    /// damping is 0.0025 r² N·m·s/rad. With it the joint-limit bias (4.18), in input
    /// units, acts on damped joints as it does on the CPM.
    pub const REPRESENTATIVE: DcMotor = DcMotor {
        rotor_inertia: 5e-5,
        kt: 0.05,
        kb: 0.05,
        resistance: 1.0,
    };

    /// The voltage drive of this motor behind gear ratio `gear_ratio`, with joint-side
    /// `viscous` and `coulomb` friction and the bound |u| ≤ `volts`
    /// ([`MotorDrive::voltage`]).
    pub fn drive(&self, gear_ratio: f64, viscous: f64, coulomb: f64, volts: f64) -> MotorDrive {
        MotorDrive::voltage(
            gear_ratio,
            self.rotor_inertia,
            self.kt,
            self.kb,
            self.resistance,
            viscous,
            coulomb,
            volts,
        )
    }
}
