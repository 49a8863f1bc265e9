//! Every physical parameter of the built-in models, in one place.
//!
//! **These values are representative, not measured.** The thesis publishes none of the
//! CPM's parameters (§2.1.1: they came from CAD and data sheets and were "expected to
//! be inaccurate"); SPEC-NOTES §3 asks for a *CPM-like* arm with the same structure. The
//! choices and their reasons are documented field by field below; scenarios and tests
//! take them from here, and a scenario file may override any of them.
//!
//! Units: SI (m, kg, s, rad) except the CPM's inputs, which are PWM duty cycles in
//! **percent** (the thesis's "±50 % duty cycle", §4.3.3), so the CPM's gains are per
//! percent.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::transmission::ActuatorGeometry;

/// Degrees to radians.
pub const DEG: f64 = PI / 180.0;

/// Standard gravity (m/s²).
pub const STANDARD_GRAVITY: f64 = 9.81;

/// One inch in metres (the CPM's actuator encoders count in inches, §4.3.3).
pub const INCH: f64 = 0.0254;

/// Waist encoder resolution, 1.3e-5 rad (§4.3.3).
pub const CPM_WAIST_ENCODER_RESOLUTION: f64 = 1.3e-5;

/// Linear-actuator encoder resolution, 4.2e-5 inch = 1.0668e-6 m (§4.3.3).
pub const CPM_ACTUATOR_ENCODER_RESOLUTION: f64 = 4.2e-5 * INCH;

/// The CPM's control period, 20 ms (§4.3.3).
pub const CPM_CONTROL_PERIOD: f64 = 0.02;

/// A link's inertial in its body frame (x along the link, see [`CpmParams`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinkParams {
    /// Mass (kg), actuator masses averaged in as §2.1.1 does.
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: [f64; 3],
    /// Principal moments about the centre of mass, body axes (kg·m²).
    pub inertia: [f64; 3],
}

/// The waist drive: DC motor through a worm gear, (2.5) first line with q_m1 = r₁q₁.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaistDriveParams {
    /// r₁²J_m1: rotor inertia reflected to the waist (kg·m²).
    pub reflected_inertia: f64,
    /// r₁²B₁: motor damping (with back-EMF) reflected to the waist (N·m·s/rad).
    pub damping: f64,
    /// r₁K₁: waist torque per percent duty cycle at stall (N·m/%).
    pub gain: f64,
}

/// A DC linear actuator: mounting triangle (2.6) and lumped motor model (2.5), E7.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearActuatorParams {
    /// Mounting (a, h, β, L, stroke) of (2.6).
    pub geometry: ActuatorGeometry,
    /// r_iρ_iJ_mi: rotor inertia reflected to the rod (kg).
    pub reflected_inertia: f64,
    /// r_iρ_iB_i: damping reflected to the rod (N·s/m).
    pub damping: f64,
    /// r_iρ_iK_i: rod force per percent duty cycle at stall (N/%).
    pub gain: f64,
}

/// The CPM-like arm of §2.1.1.
///
/// Kinematics (Figure 2.1, §3.2.1, §4.3.1): waist q₁ about the vertical z axis of the
/// base; shoulder q₂, elbow q₃, wrist q₄ about parallel horizontal axes, q₂ measured from
/// the horizontal, q₃ and q₄ relative, positive raising the next link. Body frames: x
/// along the link towards the next joint, z up at q = 0. The shoulder axis is at height
/// d₁ on the waist axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CpmParams {
    /// Shoulder height above the base d₁ (m). SPEC-NOTES §3: 0.15.
    pub d1: f64,
    /// Upper-arm length a₂ (m): 0.40.
    pub a2: f64,
    /// Forearm length a₃ (m): 0.35.
    pub a3: f64,
    /// Hand length a₄, wrist to tool point (m): 0.10.
    pub a4: f64,
    /// Gravity (m/s²).
    pub gravity: f64,
    /// Turret, upper arm, forearm, hand.
    pub links: [LinkParams; 4],
    /// The waist drive.
    pub waist: WaistDriveParams,
    /// Shoulder, elbow and wrist actuators.
    pub actuators: [LinearActuatorParams; 3],
    /// Joint lower limits (rad).
    pub q_min: [f64; 4],
    /// Joint upper limits (rad).
    pub q_max: [f64; 4],
    /// Symmetric input limit (percent duty cycle): 50 (§4.3.3).
    pub input_limit: f64,
}

impl Default for CpmParams {
    /// The representative CPM-like arm.
    ///
    /// * Links: a few kilograms each (turret 3 kg, upper arm 2.5 kg, forearm 1.8 kg,
    ///   hand 0.6 kg), slender-rod inertias m l²/12 about the centre of mass, centres of
    ///   mass slightly off the link axis where an averaged actuator hangs (§2.1.1).
    /// * Joint ranges, chosen from the inverse kinematics of the reference paths
    ///   (elbow up): S1 needs q₂ ∈ [11°, 40°], q₃ ∈ [−112°, −68°], q₄ ∈ [50°, 83°];
    ///   S2 q₁ ∈ [78°, 102°], q₂ ∈ [29°, 45°], q₃ ∈ [−115°, −73°], q₄ ∈ [44°, 71°];
    ///   S3 with q₄ ∈ [0°, 90°] needs q₂ ∈ [50°, 96°], q₃ ∈ [−137°, −91°]. Limits:
    ///   q₁ ∈ ±170°, q₂ ∈ [−10°, 120°], q₃ ∈ [−160°, −30°], q₄ ∈ [−20°, 110°], 130° of
    ///   travel each, so every path keeps ≥ 10° from every limit, the elbow stays ≥ 30°
    ///   from the stretched-out singularity q₃ = 0, and S3's two wrist ranges 0–45° and
    ///   45–90° fit.
    /// * Actuator triangles: β puts the middle of each joint range at θ = q + β = 90°
    ///   (most leverage), so θ spans [25°, 155°] over the joint range and the stroke
    ///   [0, d_max] spans about [21°, 159°]: the joint limits lie a few degrees inside the
    ///   stroke ends, and the lever arm l' never falls below sin 21° ≈ 0.36 of its
    ///   maximum, so A(q) stays far from singular. Pin distances (0.25, 0.06),
    ///   (0.22, 0.05), (0.12, 0.03) m give extended/retracted length ratios ≈ 1.6, as
    ///   real actuators have; housings and strokes are rounded to the millimetre.
    /// * Motors (lumped, E7): rod stall force at 50 % of 1500 N, 1000 N, 400 N; no-load
    ///   rod speed at 50 % of 50, 62, 67 mm/s; reflected rotor masses 1000, 600, 200 kg
    ///   (a lead screw reflects the rotor inertia by (rρ)², easily 10⁴ kg for a small
    ///   geared motor). The shoulder then holds the outstretched arm (≈ 20 N·m) with
    ///   about 12 % duty and moves the tool at the scenarios' 0.1 m/s well inside ±50 %.
    ///   Mechanical time constants rρJ_m/(rρB) = J_m R/(K_t K_e) ≈ 33 ms, the bare
    ///   motor's, typical of small brushed DC motors. Why not faster: with a 3 ms
    ///   constant the 20 ms hold of S3 lets each actuator settle to the velocity K u/B
    ///   long before the next sample, so only ≈ τ/T of every commanded acceleration is
    ///   realized and the sampled loop is far from the design (measured: S3 with model
    ///   error at 70–190 mm instead of 6–8 mm). The waist gives 25 N·m at 50 %
    ///   stall with a no-load speed of 1.7 rad/s.
    fn default() -> Self {
        CpmParams {
            d1: 0.15,
            a2: 0.40,
            a3: 0.35,
            a4: 0.10,
            gravity: STANDARD_GRAVITY,
            links: [
                LinkParams {
                    mass: 3.0,
                    com: [0.0, 0.0, 0.07],
                    inertia: [0.012, 0.012, 0.010],
                },
                LinkParams {
                    mass: 2.5,
                    com: [0.20, 0.0, 0.01],
                    inertia: [0.002, 0.035, 0.035],
                },
                LinkParams {
                    mass: 1.8,
                    com: [0.16, 0.0, 0.005],
                    inertia: [0.0015, 0.020, 0.020],
                },
                LinkParams {
                    mass: 0.6,
                    com: [0.05, 0.0, 0.0],
                    inertia: [0.0004, 0.0008, 0.0008],
                },
            ],
            waist: WaistDriveParams {
                reflected_inertia: 0.5,
                damping: 15.0,
                gain: 0.5,
            },
            actuators: [
                LinearActuatorParams {
                    geometry: ActuatorGeometry {
                        a: 0.25,
                        h: 0.06,
                        beta: 35.0 * DEG,
                        housing: 0.195,
                        stroke: 0.112,
                    },
                    reflected_inertia: 1000.0,
                    damping: 30_000.0,
                    gain: 30.0,
                },
                LinearActuatorParams {
                    geometry: ActuatorGeometry {
                        a: 0.22,
                        h: 0.05,
                        beta: 185.0 * DEG,
                        housing: 0.174,
                        stroke: 0.093,
                    },
                    reflected_inertia: 600.0,
                    damping: 16_000.0,
                    gain: 20.0,
                },
                LinearActuatorParams {
                    geometry: ActuatorGeometry {
                        a: 0.12,
                        h: 0.03,
                        beta: 45.0 * DEG,
                        housing: 0.092,
                        stroke: 0.056,
                    },
                    reflected_inertia: 200.0,
                    damping: 6_000.0,
                    gain: 8.0,
                },
            ],
            q_min: [-170.0 * DEG, -10.0 * DEG, -160.0 * DEG, -20.0 * DEG],
            q_max: [170.0 * DEG, 120.0 * DEG, -30.0 * DEG, 110.0 * DEG],
            input_limit: 50.0,
        }
    }
}

impl CpmParams {
    /// The arm without motor damping (B_i = 0): with u = 0 the model is conservative
    /// (E7: the only dissipation of (2.7) is B_i), for energy checks.
    pub fn without_damping(mut self) -> Self {
        self.waist.damping = 0.0;
        for a in &mut self.actuators {
            a.damping = 0.0;
        }
        self
    }

    /// A configuration in the middle of the workspace (elbow up, hand level).
    pub fn home(&self) -> [f64; 4] {
        [0.0, 40.0 * DEG, -95.0 * DEG, 55.0 * DEG]
    }
}

/// The planar n-link arm of Example 4.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanarParams {
    /// Number of links (3 in Example 4).
    pub links: usize,
    /// Link lengths (m): 1 (SPEC-NOTES §3).
    pub length: f64,
    /// Link masses (kg): 1.
    pub mass: f64,
    /// Link inertias about the centre of mass, perpendicular to the plane (kg·m²): 1.
    pub inertia: f64,
    /// Gravity along −y in the plane of motion (m/s²); 0 in Example 4 ("gravity is
    /// ignored").
    pub gravity: f64,
    /// Viscous joint friction (N·m·s/rad): 1, Conjecture 4.2.5's "inherent damping".
    pub viscous_friction: f64,
    /// Symmetric torque limit (N·m): 10, the u_max of Example 4.
    pub torque_limit: f64,
    /// Joint limits (rad), all joints; ±π unless a scenario sets them (S6 centres them
    /// on the configuration it stabilizes).
    pub q_min: f64,
    /// Upper joint limit (rad).
    pub q_max: f64,
}

impl Default for PlanarParams {
    fn default() -> Self {
        PlanarParams {
            links: 3,
            length: 1.0,
            mass: 1.0,
            inertia: 1.0,
            gravity: 0.0,
            viscous_friction: 1.0,
            torque_limit: 10.0,
            q_min: -PI,
            q_max: PI,
        }
    }
}

/// The two blocks of Example 3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlocksParams {
    /// Block masses m₁, m₂ (kg): 1, 1.
    pub mass: [f64; 2],
    /// Friction coefficients b₁ (block 1 to ground), b₂ (between the blocks) (N·s/m): 1, 1.
    pub friction: [f64; 2],
    /// Input gains (1: u is the force in N).
    pub gain: [f64; 2],
    /// Position limits (m), both blocks; S5 uses the redundant block's mid-point.
    pub q_min: f64,
    /// Upper position limit (m).
    pub q_max: f64,
    /// Symmetric force limit (N).
    pub force_limit: f64,
}

impl Default for BlocksParams {
    fn default() -> Self {
        BlocksParams {
            mass: [1.0, 1.0],
            friction: [1.0, 1.0],
            gain: [1.0, 1.0],
            q_min: -1.0,
            q_max: 1.0,
            force_limit: 10.0,
        }
    }
}
