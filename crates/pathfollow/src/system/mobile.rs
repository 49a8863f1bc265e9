//! Mobile manipulators (thesis Chapter 5): an arm (2.2) on a wheeled vehicle (2.8)–(2.9)
//! with the dynamic extension (5.1), as one more [`ControlAffineSystem`] with the split
//! ÿ = a(x) + b(x)u of SPEC-NOTES E1/E6 — so the same [`crate::control::PathFollower`]
//! drives it.
//!
//! # State, input, output
//!
//! The state holds the thesis's x = (x_c, x_v) of (5.2)–(5.4), arranged as a
//! configuration block and a velocity block of equal length D = N + 3 + δ_s so that the
//! simulator's sensors read it like an arm's (x\[..D\] positions, x\[D..2D\] velocities):
//!
//! x = ( q, x_b, θ, σ  |  q̇, γ_b, 0_{3+δ_s−δ_b} ).
//!
//! σ (which the thesis puts in x_v) is a configuration of the steering wheels; the padding
//! states stay zero (their derivative is zero). The input is u = (u_m, u_b, γ_s) of (5.3):
//!
//! M(q)q̈ + C q̇ + G = A(q) u_m,  (ẋ_b, θ̇) = R(θ)Σ(σ)γ_b,  γ̇_b = ργ_b + u_b (5.1),  σ̇ = γ_s.
//!
//! The output (2.15)/(5.5) for p = 2 or 3 (or more): with the arm mounted at (p_m, φ) on the
//! body, h̃ = R(φ)h₁₂ + p_m,
//!
//! y₁₂ = R(θ) h̃ + x_b,  y₃ = h₃ (height passes through),  y_k = h_k (pitch-type) or
//! h_k + θ + φ (yaw-type, SPEC-NOTES E9) for k ≥ 4.
//!
//! # The split (E6)
//!
//! With ν = Σ(σ)γ_b (body twist, ω = ν₃) and S = \[\[0, −1\], \[1, 0\]\]:
//!
//! ẏ₁₂ = R(θ) w,  w = J̃₁₂q̇ + ωSh̃ + ν₁₂,
//! ÿ₁₂ = R(θ)(ẇ + ωSw),  ẇ = J̃₁₂q̈ + (J̃̇q̇)₁₂ + ω̇Sh̃ + ωSJ̃₁₂q̇ + ν̇₁₂,
//! ν̇ = Σ(ργ_b + u_b) + Σ_j (∂Σ/∂σ_j γ_b) γ_s,j,   q̈ = M⁻¹(A u_m − C q̇ − G).
//!
//! b(x) is ∂H/∂x_c · ∂F_c/∂x_v · G_v of (5.11) and (5.17)–(5.19) (the last block of (5.19)
//! is R(θ)(∂Σ/∂σ)γ_b: the printed R(θ)∂Σ/∂σ lacks the factor γ_b).

use std::fmt;

mod plant;
pub use plant::{BaseEffects, MobilePlant, MobilePlantWorkspace};

use nalgebra::{DMatrix, DVector, Matrix2, Vector2};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::el::check_state_input;
use super::linalg::{cholesky_in_place, cholesky_solve, cholesky_solve_matrix};
use super::vehicle::Vehicle;
use super::{
    BiasCoordinate, ControlAffineSystem, DynamicalSystem, DynamicsTerms, KinematicsTerms, Limits,
    MechanicalModel, OutputSplit, PhysicalPlant, SystemError,
};

/// How close (rad) to a steering limit the controller treats the steering as against
/// its stop ([`ControlAffineSystem::input_stop`]): 0.5°, about what a steering rate of
/// 0.4 rad/s covers in one 20 ms period.
pub const STEER_STOP_MARGIN: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// What an output coordinate beyond the third is (SPEC-NOTES E9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OrientationKind {
    /// An angle with the ground (the thesis's y₄ = q₂ + q₃ + q₄): unchanged by the base.
    Pitch,
    /// A heading about the vertical: the base's θ (and the mounting yaw φ) add to it.
    Yaw,
}

/// How the arm sits on the vehicle and what the extension and output are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MobileSettings {
    /// Damping ρ of the dynamic extension (5.1); ρ < 0 for bounded internal dynamics.
    pub rho: f64,
    /// Output dimension p (2 ≤ p ≤ the arm's output dimension).
    pub p: usize,
    /// The kind of each output coordinate beyond the third (p − 3 entries, if p > 3).
    #[serde(default)]
    pub orientation: Vec<OrientationKind>,
    /// Position p_m of the arm's base frame in the body frame (m).
    #[serde(default)]
    pub mount_offset: [f64; 2],
    /// Yaw φ of the arm's base frame in the body frame (rad).
    #[serde(default)]
    pub mount_yaw: f64,
    /// Symmetric bounds on u_b (δ_b entries; m/s² or rad/s²).
    pub base_input_limit: Vec<f64>,
}

/// Why a mobile manipulator cannot be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MobileError {
    /// Assumption 2.2.1 fails: N + δ_b < p.
    #[error(
        "dexterity (Assumption 2.2.1) fails: N + δ_b = {dof} + {mobility} < p = {p}; the arm on this vehicle cannot follow arbitrary paths in R^{p}"
    )]
    Dexterity {
        /// N.
        dof: usize,
        /// δ_b.
        mobility: usize,
        /// p.
        p: usize,
    },
    /// p is not in 2..=P.
    #[error("output dimension p = {p} must satisfy 2 ≤ p ≤ P = {arm_outputs} (the arm's output dimension)")]
    OutputDimension {
        /// Requested p.
        p: usize,
        /// The arm's P.
        arm_outputs: usize,
    },
    /// The orientation list does not have p − 3 entries.
    #[error(
        "{found} orientation kinds given for p = {p}: need {expected} (one per coordinate beyond the third)"
    )]
    Orientation {
        /// p.
        p: usize,
        /// max(p − 3, 0).
        expected: usize,
        /// Entries found.
        found: usize,
    },
    /// ρ is not a finite number.
    #[error("dynamic-extension damping ρ = {0} is not finite")]
    Damping(f64),
    /// A parameter or limit is invalid.
    #[error(transparent)]
    System(#[from] SystemError),
}

/// Something that builds but will not behave as the thesis promises.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MobileWarning {
    /// ρ ≥ 0 in (5.1): the base velocities are not damped, so the internal dynamics
    /// (the base pose, θ in particular) may grow without bound (§5.2.4, Example 5).
    UnboundedInternalDynamics {
        /// The ρ given.
        rho: f64,
    },
}

impl fmt::Display for MobileWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MobileWarning::UnboundedInternalDynamics { rho } => write!(
                f,
                "ρ = {rho} ≥ 0 in the dynamic extension (5.1): the base velocities are undamped and the internal dynamics (base pose, heading θ) may grow without bound; use ρ < 0 (§5.2.4)"
            ),
        }
    }
}

/// An arm `A` (any [`MechanicalModel`]) on a [`Vehicle`], with dynamic extension (5.1).
#[derive(Debug, Clone)]
pub struct MobileManipulator<A> {
    arm: A,
    vehicle: Vehicle,
    settings: MobileSettings,
    limits: Limits,
    warnings: Vec<MobileWarning>,
    n: usize,
    m_arm: usize,
    db: usize,
    ds: usize,
    mount: Matrix2<f64>,
}

/// Indices of the state blocks of a mobile manipulator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MobileLayout {
    /// N: arm joints, q = x\[..N\].
    pub dof: usize,
    /// δ_b.
    pub mobility: usize,
    /// δ_s.
    pub steerability: usize,
}

impl MobileLayout {
    /// D = N + 3 + δ_s, the length of the configuration (and of the velocity) block.
    pub fn config_dim(&self) -> usize {
        self.dof + 3 + self.steerability
    }
    /// Index of x_b,1 (x_b,2 follows, then θ).
    pub fn base(&self) -> usize {
        self.dof
    }
    /// Index of θ.
    pub fn heading(&self) -> usize {
        self.dof + 2
    }
    /// Index of σ₁.
    pub fn steering(&self) -> usize {
        self.dof + 3
    }
    /// Index of q̇₁.
    pub fn joint_velocity(&self) -> usize {
        self.config_dim()
    }
    /// Index of γ_b,1.
    pub fn base_velocity(&self) -> usize {
        self.config_dim() + self.dof
    }
    /// Length of the state, 2D.
    pub fn state_dim(&self) -> usize {
        2 * self.config_dim()
    }
    /// Input index of u_b,1 (u_m = u\[..N_in\] before it).
    pub fn base_input(&self, arm_inputs: usize) -> usize {
        arm_inputs
    }
}

/// Workspace of a [`MobileManipulator`].
#[derive(Debug)]
pub struct MobileWorkspace<W> {
    /// The arm's workspace.
    pub arm: W,
    terms: DynamicsTerms,
    kin: KinematicsTerms,
    /// −M⁻¹(C q̇ + G), then scratch.
    qdd0: DVector<f64>,
    minv_a: DMatrix<f64>,
    rhs: DVector<f64>,
}

/// The rank condition (5.11) at one state, with its margins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankReport {
    /// Smallest singular value of b(x) = ∂H/∂x_c ∂F_c/∂x_v G_v (p × m): (5.11) holds when
    /// it is positive; its size is the margin.
    pub sigma_min: f64,
    /// Largest singular value of b(x), for the condition number.
    pub sigma_max: f64,
    /// Smallest singular value of the arm's own Jacobian rows beyond the planar ones
    /// (Remark 5.2.1: for p > 2 the rank needs J(q) regular); ∞ for p = 2.
    pub arm_sigma_min: f64,
}

/// The output (2.15)/(5.5) with the mounting of `settings`: y from the arm output h (in
/// the arm's base frame) and the base pose (x_b,1, x_b,2, θ).
pub fn world_output(settings: &MobileSettings, h: &[f64], pose: &[f64], y: &mut [f64]) {
    let mount = rot2(settings.mount_yaw);
    let ht = mount * Vector2::new(h[0], h[1]) + Vector2::from(settings.mount_offset);
    let y12 = rot2(pose[2]) * ht;
    y[0] = y12[0] + pose[0];
    y[1] = y12[1] + pose[1];
    for k in 2..settings.p {
        y[k] = h[k];
        if k >= 3 && settings.orientation[k - 3] == OrientationKind::Yaw {
            y[k] += pose[2] + settings.mount_yaw;
        }
    }
}

/// Where the base must be for the arm point `h` (in the arm's base frame) to be at `y0`
/// when the base heading is `theta`: [`world_output`]'s y₁₂ = R(θ)(R(φ)h₁₂ + p_m) + x_b
/// solved for x_b. Returns the base pose (x_b,1, x_b,2, θ).
pub fn base_for_tool(settings: &MobileSettings, y0: [f64; 2], theta: f64, h: &[f64]) -> [f64; 3] {
    let (sp, cp) = settings.mount_yaw.sin_cos();
    let pm = settings.mount_offset;
    let hb = [cp * h[0] - sp * h[1] + pm[0], sp * h[0] + cp * h[1] + pm[1]];
    let (s, c) = theta.sin_cos();
    [
        y0[0] - (c * hb[0] - s * hb[1]),
        y0[1] - (s * hb[0] + c * hb[1]),
        theta,
    ]
}

fn s_times(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v[1], v[0])
}

fn rot2(t: f64) -> Matrix2<f64> {
    let (s, c) = t.sin_cos();
    Matrix2::new(c, -s, s, c)
}

impl<A: MechanicalModel> MobileManipulator<A> {
    /// Mounts `arm` on `vehicle`. Checks Assumption 2.2.1 (N + δ_b ≥ p), the output
    /// dimension, the orientation kinds and the limits; ρ ≥ 0 builds with a
    /// [`MobileWarning::UnboundedInternalDynamics`] (see [`MobileManipulator::warnings`]).
    pub fn new(arm: A, vehicle: Vehicle, settings: MobileSettings) -> Result<Self, MobileError> {
        let (n, m_arm, pa) = (arm.dof(), arm.input_dim(), arm.output_dim());
        let (db, ds) = (vehicle.mobility(), vehicle.steerability());
        let p = settings.p;
        if p < 2 || p > pa || (p > 2 && pa < 3) {
            return Err(MobileError::OutputDimension { p, arm_outputs: pa });
        }
        if n + db < p {
            return Err(MobileError::Dexterity {
                dof: n,
                mobility: db,
                p,
            });
        }
        let expected = p.saturating_sub(3);
        if settings.orientation.len() != expected {
            return Err(MobileError::Orientation {
                p,
                expected,
                found: settings.orientation.len(),
            });
        }
        if !settings.rho.is_finite() {
            return Err(MobileError::Damping(settings.rho));
        }
        SystemError::check_finite("mount_offset", &settings.mount_offset)?;
        SystemError::check_finite("mount_yaw", &[settings.mount_yaw])?;
        SystemError::check_dim("base_input_limit", db, settings.base_input_limit.len())?;
        for &b in &settings.base_input_limit {
            SystemError::check_positive("base_input_limit", b)?;
        }
        let al = arm.limits();
        let vl = vehicle.limits();
        let mut q_min = al.q_min.clone();
        let mut q_max = al.q_max.clone();
        q_min.extend([f64::NEG_INFINITY; 3]);
        q_max.extend([f64::INFINITY; 3]);
        q_min.extend(&vl.steer_min);
        q_max.extend(&vl.steer_max);
        let mut u_min = al.u_min.clone();
        let mut u_max = al.u_max.clone();
        u_min.extend(settings.base_input_limit.iter().map(|b| -b));
        u_max.extend(&settings.base_input_limit);
        u_min.extend(vl.steer_rate.iter().map(|b| -b));
        u_max.extend(&vl.steer_rate);
        let limits = Limits::new(q_min, q_max, u_min, u_max)?;
        let warnings = if settings.rho >= 0.0 {
            vec![MobileWarning::UnboundedInternalDynamics { rho: settings.rho }]
        } else {
            Vec::new()
        };
        let mount = rot2(settings.mount_yaw);
        Ok(MobileManipulator {
            arm,
            vehicle,
            settings,
            limits,
            warnings,
            n,
            m_arm,
            db,
            ds,
            mount,
        })
    }

    /// The arm model.
    pub fn arm(&self) -> &A {
        &self.arm
    }
    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }
    /// The settings.
    pub fn settings(&self) -> &MobileSettings {
        &self.settings
    }
    /// Warnings found at construction (ρ ≥ 0).
    pub fn warnings(&self) -> &[MobileWarning] {
        &self.warnings
    }
    /// The state layout.
    pub fn layout(&self) -> MobileLayout {
        MobileLayout {
            dof: self.n,
            mobility: self.db,
            steerability: self.ds,
        }
    }
    /// Limits of the configuration block (arm joints, base pose unlimited, steering
    /// angles) and of the input (u_m, u_b, γ_s): what the controller saturates to.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// A state from its parts (arm at rest unless `qd` is given, base velocity γ_b).
    pub fn state(
        &self,
        q: &[f64],
        base: [f64; 3],
        steer: &[f64],
        qd: &[f64],
        gamma: &[f64],
    ) -> Result<Vec<f64>, SystemError> {
        let l = self.layout();
        SystemError::check_dim("q", self.n, q.len())?;
        SystemError::check_dim("σ", self.ds, steer.len())?;
        SystemError::check_dim("q̇", self.n, qd.len())?;
        SystemError::check_dim("γ_b", self.db, gamma.len())?;
        let mut x = vec![0.0; l.state_dim()];
        x[..self.n].copy_from_slice(q);
        x[l.base()..l.base() + 3].copy_from_slice(&base);
        x[l.steering()..l.steering() + self.ds].copy_from_slice(steer);
        x[l.joint_velocity()..l.joint_velocity() + self.n].copy_from_slice(qd);
        x[l.base_velocity()..l.base_velocity() + self.db].copy_from_slice(gamma);
        SystemError::check_finite("state x", &x)?;
        Ok(x)
    }

    /// Arm terms and kinematics at x, M⁻¹ applied (the common part of every evaluation).
    fn arm_terms(&self, ws: &mut MobileWorkspace<A::Workspace>, x: &[f64]) -> Result<(), SystemError> {
        let l = self.layout();
        let q = &x[..self.n];
        let qd = &x[l.joint_velocity()..l.joint_velocity() + self.n];
        self.arm.dynamics_terms(&mut ws.arm, q, qd, &mut ws.terms)?;
        self.arm.kinematics_terms(&mut ws.arm, q, qd, &mut ws.kin)?;
        cholesky_in_place(&mut ws.terms.mass).map_err(|(pivot, value)| {
            SystemError::MassMatrixNotPositiveDefinite {
                q: q.to_vec(),
                pivot,
                value,
            }
        })?;
        for i in 0..self.n {
            ws.qdd0[i] = -ws.terms.bias[i];
        }
        cholesky_solve(&ws.terms.mass, &mut ws.qdd0);
        ws.minv_a.copy_from(&ws.terms.input);
        cholesky_solve_matrix(&ws.terms.mass, &mut ws.minv_a);
        Ok(())
    }

    /// The rank condition (5.11) at x: singular values of b(x) and of the arm's
    /// non-planar Jacobian rows. Allocates (a check, not a real-time call).
    pub fn rank_condition(&self, x: &[f64]) -> Result<RankReport, SystemError> {
        let mut ws = self.workspace();
        let mut split = self.new_split();
        self.output_split(&mut ws, x, &mut split)?;
        let b = &split.b;
        let sv = b.clone().singular_values();
        let sigma_min = sv.iter().copied().fold(f64::INFINITY, f64::min);
        let sigma_max = sv.iter().copied().fold(0.0, f64::max);
        let p = self.settings.p;
        let arm_sigma_min = if p > 2 {
            let rows = ws.kin.jacobian.rows(2, p - 2).into_owned();
            rows.singular_values()
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        } else {
            f64::INFINITY
        };
        Ok(RankReport {
            sigma_min,
            sigma_max,
            arm_sigma_min,
        })
    }

    /// The output (2.15)/(5.5) alone at x (length p).
    pub fn output(
        &self,
        ws: &mut MobileWorkspace<A::Workspace>,
        x: &[f64],
        y: &mut [f64],
    ) -> Result<(), SystemError> {
        let l = self.layout();
        SystemError::check_dim("state x", l.state_dim(), x.len())?;
        SystemError::check_dim("output y", self.settings.p, y.len())?;
        let q = &x[..self.n];
        let qd = &x[l.joint_velocity()..l.joint_velocity() + self.n];
        self.arm.kinematics_terms(&mut ws.arm, q, qd, &mut ws.kin)?;
        self.base_output(&ws.kin.y, &x[l.base()..l.base() + 3], y);
        Ok(())
    }

    /// y from the arm output h (in the arm frame) and the base pose (x_b, θ).
    pub fn base_output(&self, h: &DVector<f64>, pose: &[f64], y: &mut [f64]) {
        world_output(&self.settings, h.as_slice(), pose, y);
    }
}

impl<A: MechanicalModel> DynamicalSystem for MobileManipulator<A> {
    type Workspace = MobileWorkspace<A::Workspace>;

    fn state_dim(&self) -> usize {
        self.layout().state_dim()
    }

    fn input_dim(&self) -> usize {
        self.m_arm + self.db + self.ds
    }

    fn workspace(&self) -> Self::Workspace {
        MobileWorkspace {
            arm: self.arm.workspace(),
            terms: DynamicsTerms::zeros(self.n, self.m_arm),
            kin: KinematicsTerms::zeros(self.arm.output_dim(), self.n),
            qdd0: DVector::zeros(self.n),
            minv_a: DMatrix::zeros(self.n, self.m_arm),
            rhs: DVector::zeros(self.n),
        }
    }

    /// (5.6) in the layout of the module docs.
    fn dynamics(
        &self,
        ws: &mut Self::Workspace,
        x: &[f64],
        u: &[f64],
        xdot: &mut [f64],
    ) -> Result<(), SystemError> {
        let l = self.layout();
        let nx = l.state_dim();
        check_state_input(x, nx, u, self.input_dim())?;
        SystemError::check_dim("state derivative ẋ", nx, xdot.len())?;
        let n = self.n;
        let q = &x[..n];
        let jv = l.joint_velocity();
        let qd = &x[jv..jv + n];
        self.arm.dynamics_terms(&mut ws.arm, q, qd, &mut ws.terms)?;
        for i in 0..n {
            let mut s = -ws.terms.bias[i];
            for j in 0..self.m_arm {
                s += ws.terms.input[(i, j)] * u[j];
            }
            ws.rhs[i] = s;
        }
        cholesky_in_place(&mut ws.terms.mass).map_err(|(pivot, value)| {
            SystemError::MassMatrixNotPositiveDefinite {
                q: q.to_vec(),
                pivot,
                value,
            }
        })?;
        cholesky_solve(&ws.terms.mass, &mut ws.rhs);
        xdot.fill(0.0);
        xdot[..n].copy_from_slice(qd);
        xdot[jv..jv + n].copy_from_slice(ws.rhs.as_slice());
        let steer = &x[l.steering()..l.steering() + self.ds];
        let bv = l.base_velocity();
        let gamma = &x[bv..bv + self.db];
        let nu = self.vehicle.twist(steer, gamma);
        let rb = rot2(x[l.heading()]) * Vector2::new(nu[0], nu[1]);
        xdot[l.base()] = rb[0];
        xdot[l.base() + 1] = rb[1];
        xdot[l.heading()] = nu[2];
        let ub = self.m_arm;
        let us = ub + self.db;
        for j in 0..self.ds {
            xdot[l.steering() + j] = u[us + j];
        }
        for j in 0..self.db {
            xdot[bv + j] = self.settings.rho * gamma[j] + u[ub + j];
        }
        Ok(())
    }
}

impl<A: MechanicalModel> ControlAffineSystem for MobileManipulator<A> {
    fn output_dim(&self) -> usize {
        self.settings.p
    }

    fn output_split(
        &self,
        ws: &mut Self::Workspace,
        x: &[f64],
        split: &mut OutputSplit,
    ) -> Result<(), SystemError> {
        let l = self.layout();
        let (n, p, m) = (self.n, self.settings.p, self.input_dim());
        SystemError::check_dim("state x", l.state_dim(), x.len())?;
        SystemError::check_finite("state x", x)?;
        SystemError::check_dim("split.y", p, split.y.len())?;
        SystemError::check_dim("split.b columns", m, split.b.ncols())?;
        SystemError::check_dim("split.b rows", p, split.b.nrows())?;
        self.arm_terms(ws, x)?;
        let jv = l.joint_velocity();
        let qd = &x[jv..jv + n];
        let steer = &x[l.steering()..l.steering() + self.ds];
        let bv = l.base_velocity();
        let gamma = &x[bv..bv + self.db];
        let theta = x[l.heading()];
        let rho = self.settings.rho;
        let sig = self.vehicle.sigma(steer);
        let nu = self.vehicle.twist(steer, gamma);
        let omega = nu[2];
        // Arm quantities in the body frame: h̃, J̃₁₂ q̇, J̃̇q̇, J̃₁₂ q̈₀.
        let kin = &ws.kin;
        let h12 = self.mount * Vector2::new(kin.y[0], kin.y[1]) + Vector2::from(self.settings.mount_offset);
        let mut jqd = Vector2::zeros();
        let mut jq0 = Vector2::zeros();
        for k in 0..n {
            let col = Vector2::new(kin.jacobian[(0, k)], kin.jacobian[(1, k)]);
            jqd += col * qd[k];
            jq0 += col * ws.qdd0[k];
        }
        let jqd = self.mount * jqd;
        let jq0 = self.mount * jq0;
        let jdq = self.mount * Vector2::new(kin.jdot_qdot[0], kin.jdot_qdot[1]);
        let sh = s_times(h12);
        let w = jqd + sh * omega + Vector2::new(nu[0], nu[1]);
        // ν̇ drift Σργ.
        let nud0 = [rho * nu[0], rho * nu[1], rho * nu[2]];
        let wdot0 = jq0 + jdq + sh * nud0[2] + s_times(jqd) * omega + Vector2::new(nud0[0], nud0[1]);
        let r = rot2(theta);
        let ydot12 = r * w;
        let a12 = r * (wdot0 + s_times(w) * omega);
        let yaw = |k: usize| k >= 3 && self.settings.orientation[k - 3] == OrientationKind::Yaw;
        self.base_output(&ws.kin.y, &x[l.base()..l.base() + 3], split.y.as_mut_slice());
        split.ydot[0] = ydot12[0];
        split.ydot[1] = ydot12[1];
        split.a[0] = a12[0];
        split.a[1] = a12[1];
        for k in 2..p {
            let mut yd = 0.0;
            let mut a = kin.jdot_qdot[k];
            for c in 0..n {
                yd += kin.jacobian[(k, c)] * qd[c];
                a += kin.jacobian[(k, c)] * ws.qdd0[c];
            }
            if yaw(k) {
                yd += omega;
                a += nud0[2];
            }
            split.ydot[k] = yd;
            split.a[k] = a;
        }
        split.b.fill(0.0);
        // u_m columns: ẇ = J̃₁₂ M⁻¹A; rows ≥ 3: J M⁻¹ A.
        for c in 0..self.m_arm {
            let mut col = Vector2::zeros();
            for k in 0..n {
                col += Vector2::new(kin.jacobian[(0, k)], kin.jacobian[(1, k)]) * ws.minv_a[(k, c)];
            }
            let col = r * (self.mount * col);
            split.b[(0, c)] = col[0];
            split.b[(1, c)] = col[1];
            for row in 2..p {
                let mut s = 0.0;
                for k in 0..n {
                    s += kin.jacobian[(row, k)] * ws.minv_a[(k, c)];
                }
                split.b[(row, c)] = s;
            }
        }
        // Base columns: ν̇ = Σ u_b + (∂Σ/∂σ_j γ_b) γ_s,j; ẇ gets Sh̃ ν̇₃ + ν̇₁₂.
        let put = |col: usize, dnu: [f64; 3], split: &mut OutputSplit| {
            let v = r * (sh * dnu[2] + Vector2::new(dnu[0], dnu[1]));
            split.b[(0, col)] = v[0];
            split.b[(1, col)] = v[1];
            for row in 3..p {
                if yaw(row) {
                    split.b[(row, col)] = dnu[2];
                }
            }
        };
        for j in 0..self.db {
            put(self.m_arm + j, [sig[(0, j)], sig[(1, j)], sig[(2, j)]], split);
        }
        for j in 0..self.ds {
            let d = self.vehicle.sigma_derivative(steer, j);
            let mut dnu = [0.0; 3];
            for (rr, v) in dnu.iter_mut().enumerate() {
                for (c, g) in gamma.iter().enumerate() {
                    *v += d[(rr, c)] * g;
                }
            }
            put(self.m_arm + self.db + j, dnu, split);
        }
        Ok(())
    }

    /// A steering rate is against its stop when the steering angle is within
    /// [`STEER_STOP_MARGIN`] of its limit.
    fn input_stop(&self, x: &[f64], input: usize) -> i8 {
        let first = self.m_arm + self.db;
        if input < first || input >= first + self.ds {
            return 0;
        }
        let s = self.layout().steering() + input - first;
        let Some(&sigma) = x.get(s) else { return 0 };
        if sigma >= self.limits.q_max[s] - STEER_STOP_MARGIN {
            1
        } else if sigma <= self.limits.q_min[s] + STEER_STOP_MARGIN {
            -1
        } else {
            0
        }
    }

    /// Arm inputs push their joints (5.22), base inputs have r = 0 (5.23), steering rates
    /// push the steering angles (5.24).
    fn bias_coordinates(&self) -> Option<Vec<Option<BiasCoordinate>>> {
        let l = self.layout();
        let lim = &self.limits;
        let mut c = Vec::with_capacity(self.input_dim());
        for i in 0..self.m_arm {
            c.push(
                (i < self.n && lim.q_min[i].is_finite() && lim.q_max[i].is_finite()).then(|| {
                    BiasCoordinate {
                        state: i,
                        min: lim.q_min[i],
                        max: lim.q_max[i],
                    }
                }),
            );
        }
        c.extend(std::iter::repeat_n(None, self.db));
        for j in 0..self.ds {
            let s = l.steering() + j;
            c.push(Some(BiasCoordinate {
                state: s,
                min: lim.q_min[s],
                max: lim.q_max[s],
            }));
        }
        Some(c)
    }
}

impl<A: MechanicalModel> PhysicalPlant for MobileManipulator<A> {
    fn dof(&self) -> usize {
        self.layout().config_dim()
    }

    fn output_dim(&self) -> usize {
        self.settings.p
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        (&self.limits.u_min, &self.limits.u_max)
    }

    fn output(&self, ws: &mut Self::Workspace, x: &[f64], y: &mut [f64]) -> Result<(), SystemError> {
        MobileManipulator::output(self, ws, x, y)
    }

    /// The arm's mechanical energy (the kinematic base has none).
    fn mechanical_energy(&self, ws: &mut Self::Workspace, x: &[f64]) -> Result<f64, SystemError> {
        let l = self.layout();
        let q = &x[..self.n];
        let qd = &x[l.joint_velocity()..l.joint_velocity() + self.n];
        MechanicalModel::total_energy(&self.arm, &mut ws.arm, &mut ws.terms, q, qd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// base_for_tool inverts the output (2.15)/(5.5): the world output of the arm point h
    /// at the computed base pose is y0.
    #[test]
    fn the_base_placement_puts_the_tool_on_its_target() {
        for (yaw, offset, theta) in [
            (-1.2, [0.3, -0.1], 0.4),
            (0.0, [0.0, 0.0], -2.9),
            (2.0, [1.0, 0.2], 3.1),
        ] {
            let settings = MobileSettings {
                rho: -10.0,
                p: 3,
                orientation: Vec::new(),
                mount_offset: offset,
                mount_yaw: yaw,
                base_input_limit: vec![1.0, 1.0],
            };
            let h = [0.45, -0.2, 0.4];
            let y0 = [1.3, -0.7];
            let pose = base_for_tool(&settings, y0, theta, &h);
            assert_eq!(pose[2], theta);
            let mut y = [0.0; 3];
            world_output(&settings, &h, &pose, &mut y);
            assert!(
                (y[0] - y0[0]).abs() < 1e-12 && (y[1] - y0[1]).abs() < 1e-12,
                "{y:?} vs {y0:?}"
            );
            assert_eq!(y[2], h[2]);
        }
    }
}
