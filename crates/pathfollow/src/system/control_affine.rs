//! The system-class-agnostic interface (1.1)–(1.2): a state x, an input u, dynamics
//! ẋ = F(x, u), an output y with ẏ and the affine split ÿ = a(x) + b(x) u.
//!
//! The controller is written against [`ControlAffineSystem`] only (SPEC-NOTES E1: the
//! decoupling needs y, ẏ, a, b from the system and the tube map from the path). Manipulators
//! implement it through [`super::EulerLagrange`]; a mobile manipulator with dynamic
//! extension (5.1) will implement it directly.

use nalgebra::{DMatrix, DVector};

use super::SystemError;

/// ẋ = F(x, u): what an integrator needs.
pub trait DynamicalSystem: Send + Sync {
    /// Scratch data, created once by [`DynamicalSystem::workspace`].
    type Workspace: Send;

    /// Dimension n of the state x.
    fn state_dim(&self) -> usize;
    /// Dimension m of the input u.
    fn input_dim(&self) -> usize;
    /// A workspace for this system. Evaluations with it do not allocate.
    fn workspace(&self) -> Self::Workspace;

    /// Writes ẋ = F(x, u) into `xdot` (length n).
    fn dynamics(
        &self,
        ws: &mut Self::Workspace,
        x: &[f64],
        u: &[f64],
        xdot: &mut [f64],
    ) -> Result<(), SystemError>;

    /// Projects `x` back onto the states the system can reach after an integration step:
    /// a mechanical stop holds a coordinate at its limit exactly, where the dynamics alone
    /// (ẋ = 0 against the stop) let one step overshoot by up to h·ẋ. Default: nothing.
    fn constrain(&self, x: &mut [f64]) {
        let _ = x;
    }
}

/// The output and its first two derivatives as the decoupling of §4.2.2 needs them:
/// y, ẏ and ÿ = a + b u (SPEC-NOTES E1). Preallocated once, filled in place.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSplit {
    /// y = h(x), P.
    pub y: DVector<f64>,
    /// ẏ, P.
    pub ydot: DVector<f64>,
    /// a(x), P: the drift part of ÿ.
    pub a: DVector<f64>,
    /// b(x), P×m: the input part of ÿ.
    pub b: DMatrix<f64>,
}

impl OutputSplit {
    /// Zeroed buffers for output dimension `outputs` and `inputs` inputs.
    pub fn zeros(outputs: usize, inputs: usize) -> Self {
        OutputSplit {
            y: DVector::zeros(outputs),
            ydot: DVector::zeros(outputs),
            a: DVector::zeros(outputs),
            b: DMatrix::zeros(outputs, inputs),
        }
    }

    /// ÿ = a + b u for a given input, written into `out` (length P).
    pub fn ydd(&self, u: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            let mut s = self.a[i];
            for (j, uj) in u.iter().enumerate() {
                s += self.b[(i, j)] * uj;
            }
            *o = s;
        }
    }
}

/// A system with output y whose second derivative is affine in u: ÿ = a(x) + b(x) u.
pub trait ControlAffineSystem: DynamicalSystem {
    /// Output dimension P.
    fn output_dim(&self) -> usize;

    /// Fills y, ẏ, a and b at state x.
    fn output_split(
        &self,
        ws: &mut Self::Workspace,
        x: &[f64],
        split: &mut OutputSplit,
    ) -> Result<(), SystemError>;

    /// Buffers of the right size for [`ControlAffineSystem::output_split`].
    fn new_split(&self) -> OutputSplit {
        OutputSplit::zeros(self.output_dim(), self.input_dim())
    }

    /// Which state coordinate each input pushes in the bias r(x) of (4.18)/(5.22), one
    /// entry per input (None: r_i = 0, e.g. the base inputs u_b of (5.23)).
    ///
    /// The default, `None`, keeps Chapter 4's convention: input i acts on joint i, with
    /// the ranges of the limits given to the controller. A mobile manipulator describes
    /// its arm joints and steering angles here (§5.2.4).
    fn bias_coordinates(&self) -> Option<Vec<Option<BiasCoordinate>>> {
        None
    }

    /// The terms of the kinetic-energy metric of the redundancy resolution at state `x`,
    /// read from the workspace of the last [`ControlAffineSystem::output_split`] at `x`:
    /// the output Jacobian J, the diagonal of A, the momentum M(q)q̇, the bias forces and
    /// the factor of M
    /// ([`crate::control::redundancy::Metric::Inertia`]). `Ok(false)` when the system has
    /// none (not a mechanical system, or A not square diagonal). Default: none.
    fn kinetic_terms(
        &self,
        ws: &Self::Workspace,
        x: &[f64],
        out: &mut KineticTerms,
    ) -> Result<bool, SystemError> {
        let _ = (ws, x, out);
        Ok(false)
    }

    /// Whether input `input` is against a stop at state x: +1 when it cannot act in the
    /// positive direction (e.g. a steering rate while the steering angle is at its upper
    /// limit), −1 in the negative one, 0 when free. The controller holds such an input at
    /// zero and resolves (5.21)–(5.25) again with the others. Default: always free.
    fn input_stop(&self, _x: &[f64], _input: usize) -> i8 {
        0
    }
}

/// The coordinate one input drives in the bias r(x) of (4.18)/(5.22):
/// r_i = −(u_max − u_min)/(max − min)·(x\[state\] − min) + u_max.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiasCoordinate {
    /// Index of the coordinate in the state x.
    pub state: usize,
    /// Lower end of its range (a joint or steering limit).
    pub min: f64,
    /// Upper end of its range.
    pub max: f64,
}

/// What a mechanical system with one input per joint gives the redundancy resolution for
/// its kinetic-energy metric W = AᵀM⁻¹A ([`ControlAffineSystem::kinetic_terms`]).
#[derive(Debug, Clone, PartialEq)]
pub struct KineticTerms {
    /// The output Jacobian J(q) = ∂h/∂q, P × N.
    pub jacobian: DMatrix<f64>,
    /// The diagonal of A(q): joint torque (or force) per unit input, N entries.
    pub input_gain: DVector<f64>,
    /// The generalized momentum M(q)q̇, N entries.
    pub momentum: DVector<f64>,
    /// The bias forces h(q, q̇) = C(q, q̇)q̇ + G(q) of (2.2) (M q̈ + h = A u), N entries.
    pub bias: DVector<f64>,
    /// The Cholesky factor L of M(q) = L Lᵀ (lower triangle; the upper is not read).
    pub mass_factor: DMatrix<f64>,
}

impl KineticTerms {
    /// Zeroed buffers for P outputs and N joints.
    pub fn zeros(outputs: usize, dof: usize) -> Self {
        KineticTerms {
            jacobian: DMatrix::zeros(outputs, dof),
            input_gain: DVector::zeros(dof),
            momentum: DVector::zeros(dof),
            bias: DVector::zeros(dof),
            mass_factor: DMatrix::zeros(dof, dof),
        }
    }

    /// M(q)·w from the factor (M w = L(Lᵀw)), written into `out`; allocates nothing.
    pub fn mass_times(&self, w: &[f64], out: &mut [f64]) {
        let (l, n) = (&self.mass_factor, self.mass_factor.nrows());
        for i in 0..n {
            let mut s = 0.0;
            for k in i..n {
                s += l[(k, i)] * w[k];
            }
            out[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = 0.0;
            for k in 0..=i {
                s += l[(i, k)] * out[k];
            }
            out[i] = s;
        }
    }
}

/// What the simulator needs of a plant beyond its dynamics: the configuration and
/// velocity the sensors read (x\[..N\] and x\[N..2N\]), the true output for the log, input
/// limits for saturation, and the mechanical energy for checks.
pub trait PhysicalPlant: DynamicalSystem {
    /// Number of joints N; x\[..N\] is q and x\[N..2N\] is q̇.
    fn dof(&self) -> usize;
    /// Output dimension P.
    fn output_dim(&self) -> usize;
    /// Lower and upper input bounds used by the simulator's saturation.
    fn input_bounds(&self) -> (&[f64], &[f64]);
    /// The true output y = h(q) at state x (length P).
    fn output(&self, ws: &mut Self::Workspace, x: &[f64], y: &mut [f64]) -> Result<(), SystemError>;
    /// Mechanical energy ½q̇ᵀM(q)q̇ + 𝒫(q) at state x.
    fn mechanical_energy(&self, ws: &mut Self::Workspace, x: &[f64]) -> Result<f64, SystemError>;
}
