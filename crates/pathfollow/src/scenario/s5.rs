//! S5 — Example 3 of the thesis (§4.2.3): two blocks, N = 2, P = 1.
//!
//! Block 2 rides on block 1; the output is the position of block 2, y = x₃ (the thesis's
//! state order is (x₁, x₂, x₃, x₄) = (q₁, q̇₁, q₂, q̇₂); this crate's state is
//! (q₁, q₂, q̇₁, q̇₂)). With P = 1 there is no transversal direction: the path is the line
//! itself ([`Axis`]) and η1 = x₃. A PD on η1 holds a constant η1_ref, and the redundancy
//! resolution (4.19) with the joint-limit bias r of (4.18) on x₁ fixes where block 1
//! goes. The thesis derives the zero dynamics
//!
//! ζ̇1 = ζ2,  ζ̇2 = −((b₁ + b₂)/m₁) ζ2 + r(x)₁/m₁,
//!
//! globally exponentially stable because r₁ is affine in ζ1 = x₁ with negative slope,
//! with the equilibrium where r₁ vanishes:
//! x₁* = u₁max/(u₁max − u₁min)·(x₁max − x₁min) + x₁min, the mid-point of the limits when
//! u₁max = −u₁min ([`expected_equilibrium`]). The terms of the feedback transform (4.16)
//! are α(x) = (b₂/m₂)(x₂ − x₄), β = [0, 1/m₂] ([`thesis_alpha_beta`]).
//!
//! Only block 1 carries joint limits in the controller: Example 3 limits x₁ (the
//! redundant state) alone, and with β = [0, 1/m₂] the null-space projector
//! I − β†β = diag(1, 0) removes r₂ anyway.

use nalgebra::DMatrix;

use crate::control::outer::{PositionProfile, TangentialLaw, TransversalLaw};
use crate::control::redundancy::{BiasSettings, RedundancySettings};
use crate::control::{ControllerSettings, PathFollower};
use crate::path::axis::Axis;
use crate::sim::{IntegratorConfig, Log, SensorConfig, SimConfig, Simulator};
use crate::system::params::BlocksParams;
use crate::system::{EulerLagrange, Limits, TwoBlocks};

use super::ScenarioError;

/// The settings of S5. [`Default`] is the scenario of SPEC-NOTES §4: m₁ = m₂ = 1 kg,
/// b₁ = b₂ = 1 N·s/m, x₁ ∈ [−1, 3] m, inputs ±10 N.
#[derive(Debug, Clone, PartialEq)]
pub struct S5Config {
    /// Masses, frictions and input gains. Its `q_min`/`q_max`/`force_limit` are not
    /// used: the limits below are.
    pub blocks: BlocksParams,
    /// Limits [x₁min, x₁max] of the redundant block (m), the x_c range of (4.18).
    pub x1_limits: (f64, f64),
    /// Input limits [u_min, u_max] (N), the same for both forces.
    pub u_limits: (f64, f64),
    /// η1_ref, the position block 2 holds (m).
    pub eta1_ref: f64,
    /// PD gains on η1 (k_p in 1/s², k_d in 1/s).
    pub kp: f64,
    /// See `kp`.
    pub kd: f64,
    /// Initial state in the thesis's order (x₁, x₂, x₃, x₄) = (q₁, q̇₁, q₂, q̇₂).
    pub x0: [f64; 4],
    /// Control period (s) of the sampled loop.
    pub period: f64,
    /// Duration of the run (s).
    pub duration: f64,
}

impl Default for S5Config {
    fn default() -> Self {
        S5Config {
            blocks: BlocksParams::default(),
            x1_limits: (-1.0, 3.0),
            u_limits: (-10.0, 10.0),
            eta1_ref: 0.5,
            kp: 4.0,
            kd: 4.0,
            // Block 1 starts near its lower limit and block 2 away from η1_ref, both at
            // rest, so that both loops have something to do.
            x0: [-0.5, 0.0, 0.0, 0.0],
            period: 0.01,
            duration: 30.0,
        }
    }
}

impl S5Config {
    fn validate(&self) -> Result<(), ScenarioError> {
        let bad = |name: &str, reason: String| {
            Err(ScenarioError::Setup(format!(
                "invalid S5 setting `{name}`: {reason}"
            )))
        };
        let (lo, hi) = self.x1_limits;
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return bad(
                "x1_limits",
                format!("need finite x_min < x_max, got [{lo}, {hi}]"),
            );
        }
        let (ulo, uhi) = self.u_limits;
        if !(ulo.is_finite() && uhi.is_finite() && ulo < uhi) {
            return bad(
                "u_limits",
                format!("need finite u_min < u_max, got [{ulo}, {uhi}]"),
            );
        }
        if !self.eta1_ref.is_finite() || self.x0.iter().any(|x| !x.is_finite()) {
            return bad("eta1_ref/x0", "must be finite".into());
        }
        if !(self.period.is_finite() && self.period > 0.0) {
            return bad("period", format!("must be positive, got {}", self.period));
        }
        if !(self.duration.is_finite() && self.duration >= 0.0) {
            return bad("duration", format!("must be ≥ 0, got {}", self.duration));
        }
        Ok(())
    }

    /// The limits the controller uses: x₁ limited, x₃ free, both inputs in `u_limits`.
    pub fn controller_limits(&self) -> Result<Limits, ScenarioError> {
        let (ulo, uhi) = self.u_limits;
        Ok(Limits::new(
            vec![self.x1_limits.0, f64::NEG_INFINITY],
            vec![self.x1_limits.1, f64::INFINITY],
            vec![ulo; 2],
            vec![uhi; 2],
        )?)
    }

    /// The model: the blocks of `blocks` with the input bound max(|u_min|, |u_max|)
    /// (the plant's own saturation; the controller clamps to `u_limits` first).
    pub fn model(&self) -> Result<TwoBlocks, ScenarioError> {
        self.validate()?;
        let mut p = self.blocks.clone();
        p.q_min = self.x1_limits.0;
        p.q_max = self.x1_limits.1;
        p.force_limit = self.u_limits.0.abs().max(self.u_limits.1.abs());
        Ok(TwoBlocks::new(p)?)
    }

    /// The controller settings: PD on η1 holding η1_ref, no transversal axes (P − 1 = 0),
    /// (4.19) with W = I and the bias (4.18) from the limits, saturation on.
    pub fn controller_settings(&self) -> ControllerSettings {
        ControllerSettings {
            tangential: TangentialLaw::PositionPd {
                kp: self.kp,
                kd: self.kd,
                reference: PositionProfile::Hold {
                    position: self.eta1_ref,
                },
            },
            transversal: TransversalLaw::Pd {
                kp: Vec::new(),
                kd: Vec::new(),
            },
            redundancy: RedundancySettings {
                bias: BiasSettings::JointLimits,
                ..RedundancySettings::default()
            },
            saturate: true,
        }
    }

    /// The initial state in this crate's order (q₁, q₂, q̇₁, q̇₂).
    pub fn initial_state(&self) -> [f64; 4] {
        let [x1, x2, x3, x4] = self.x0;
        [x1, x3, x2, x4]
    }
}

/// The controller of S5.
pub type S5Controller = PathFollower<1, EulerLagrange<TwoBlocks>, Axis>;

/// Builds the S5 controller: the blocks' model, the line [`Axis`] (η1 = x₃), and
/// [`S5Config::controller_settings`].
pub fn controller(config: &S5Config) -> Result<S5Controller, ScenarioError> {
    let model = EulerLagrange::new(config.model()?);
    Ok(PathFollower::new(
        model,
        Axis::default(),
        &config.controller_settings(),
        &config.controller_limits()?,
        2,
    )?)
}

/// The equilibrium of the zero dynamics the thesis derives in Example 3: where r₁ of
/// (4.18) vanishes, x₁* = u₁max/(u₁max − u₁min)·(x₁max − x₁min) + x₁min
/// (= (x₁min + x₁max)/2 when u₁max = −u₁min).
pub fn expected_equilibrium(config: &S5Config) -> f64 {
    let (lo, hi) = config.x1_limits;
    let (ulo, uhi) = config.u_limits;
    uhi / (uhi - ulo) * (hi - lo) + lo
}

/// The thesis's closed form of the feedback transform (4.16) for Example 3 at a state in
/// the thesis's order (x₁, x₂, x₃, x₄): α = (b₂/m₂)(x₂ − x₄), β = [0, g₂/m₂] (the thesis
/// has unit input gains g; they are kept here so that a model with other gains checks
/// too).
pub fn thesis_alpha_beta(blocks: &BlocksParams, x: &[f64; 4]) -> (f64, [f64; 2]) {
    let [_, m2] = blocks.mass;
    let [_, b2] = blocks.friction;
    let [_, g2] = blocks.gain;
    (b2 / m2 * (x[1] - x[3]), [0.0, g2 / m2])
}

/// The characteristic polynomial s² + c₁s + c₀ of the thesis's zero dynamics under
/// (4.19): c₁ = (b₁ + b₂)/m₁ and c₀ = (u₁max − u₁min)/((x₁max − x₁min) m₁), the slope
/// of r₁ divided by m₁. Returned as (c₁, c₀).
pub fn zero_dynamics_polynomial(config: &S5Config) -> (f64, f64) {
    let [m1, _] = config.blocks.mass;
    let [b1, b2] = config.blocks.friction;
    let [g1, _] = config.blocks.gain;
    let (lo, hi) = config.x1_limits;
    let (ulo, uhi) = config.u_limits;
    ((b1 + b2) / m1, g1 * (uhi - ulo) / ((hi - lo) * m1))
}

/// One S5 run: the sampled-loop log and the figures the scenario is about.
#[derive(Debug, Clone)]
pub struct S5Run {
    /// Every control step (state in this crate's order (q₁, q₂, q̇₁, q̇₂)).
    pub log: Log,
    /// x₁* of [`expected_equilibrium`].
    pub expected_x1: f64,
    /// x₁ at the end of the run.
    pub final_x1: f64,
    /// η1 = x₃ at the end of the run.
    pub final_eta1: f64,
    /// |x₁(T) − x₁*|.
    pub x1_error: f64,
    /// |η1(T) − η1_ref|.
    pub eta1_error: f64,
    /// Largest |ẋ| component at the end (both blocks at rest at equilibrium).
    pub final_speed: f64,
    /// Steps with a saturated input.
    pub saturated_steps: usize,
}

/// Runs S5 in the sampled loop (zero-order hold at `period`, RK4 with 10 substeps, exact
/// sensors) on a perfect plant.
pub fn run(config: &S5Config) -> Result<S5Run, ScenarioError> {
    let mut controller = controller(config)?;
    let plant = EulerLagrange::new(config.model()?);
    let sim_config = SimConfig {
        control_period: config.period,
        integrator: IntegratorConfig::Rk4 {
            max_step: config.period / 10.0,
        },
        saturate: true,
    };
    let mut sim = Simulator::new(plant, SensorConfig::exact(2), sim_config)?;
    let x0 = config.initial_state();
    let log = sim.run(&mut controller, &x0, config.duration)?;
    let xf = log.final_state.clone();
    let expected_x1 = expected_equilibrium(config);
    Ok(S5Run {
        expected_x1,
        final_x1: xf[0],
        final_eta1: xf[1],
        x1_error: (xf[0] - expected_x1).abs(),
        eta1_error: (xf[1] - config.eta1_ref).abs(),
        final_speed: xf[2].abs().max(xf[3].abs()),
        saturated_steps: log.saturated_steps,
        log,
    })
}

/// The controller's α and β at a state given in the thesis's order, for the comparison
/// with [`thesis_alpha_beta`].
pub fn controller_alpha_beta(
    controller: &mut S5Controller,
    x_thesis: &[f64; 4],
) -> Result<(f64, DMatrix<f64>), ScenarioError> {
    let [x1, x2, x3, x4] = *x_thesis;
    let mut u = [0.0; 2];
    controller.compute(0.0, &[x1, x3, x2, x4], &mut u)?;
    Ok((controller.alpha()[0], controller.beta().clone()))
}
