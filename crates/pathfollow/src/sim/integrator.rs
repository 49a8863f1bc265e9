//! Integrators of ẋ = F(x, u) with u held constant over an interval (the zero-order
//! hold of the sampled-data loop): fixed-step classical RK4 with substeps, and the
//! adaptive, error-controlled Dormand–Prince 5(4) pair (Hairer, Nørsett & Wanner,
//! *Solving ODEs I*, §II.4–5).
//!
//! Why our own Dormand–Prince rather than the `ode_solvers` crate: its current release
//! (0.6) is built on nalgebra 0.34 (this crate uses 0.35, so its state types would not
//! interoperate), it allocates its stage vectors on every `integrate` call and stores
//! every step's output, and it restarts its step-size history each call; the loop needs
//! to resume integration every 20 ms with new held input and no allocation, keeping the
//! last accepted step size across periods.

use serde::{Deserialize, Serialize};

use super::SimError;
use crate::system::DynamicalSystem;

/// Which integrator and its settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum IntegratorConfig {
    /// Classical RK4 with steps of at most `max_step` (s); each hold interval is split
    /// into ⌈T / max_step⌉ equal substeps.
    Rk4 {
        /// Largest substep (s).
        max_step: f64,
    },
    /// Dormand–Prince 5(4) with error control per component,
    /// |err_i| ≤ atol + rtol·max(|x_i|, |x_i,new|) in the RMS norm.
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step (s); `f64::INFINITY` for none.
        max_step: f64,
    },
}

impl Default for IntegratorConfig {
    /// RK4 with 1 ms substeps.
    fn default() -> Self {
        IntegratorConfig::Rk4 { max_step: 1e-3 }
    }
}

/// Work done by an integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct IntegratorStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive only).
    pub rejected: u64,
    /// Evaluations of F.
    pub evaluations: u64,
}

/// An integrator with its stage buffers, allocated once for a state dimension.
#[derive(Debug, Clone)]
pub struct Integrator {
    config: IntegratorConfig,
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    y_new: Vec<f64>,
    /// The step the adaptive method proposes next (kept across hold intervals).
    h: f64,
    stats: IntegratorStats,
    max_steps: usize,
}

// Dormand–Prince 5(4) coefficients.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

impl Integrator {
    /// Buffers for states of dimension `n`.
    pub fn new(config: IntegratorConfig, n: usize) -> Result<Self, SimError> {
        match config {
            IntegratorConfig::Rk4 { max_step } => {
                if !(max_step > 0.0 && max_step.is_finite()) {
                    return Err(SimError::InvalidConfig {
                        name: "integrator.max_step",
                        reason: format!("must be finite and > 0, got {max_step}"),
                    });
                }
            }
            IntegratorConfig::DormandPrince { rtol, atol, max_step } => {
                if !(rtol >= 0.0 && atol >= 0.0 && rtol + atol > 0.0) {
                    return Err(SimError::InvalidConfig {
                        name: "integrator.rtol/atol",
                        reason: format!("need rtol, atol ≥ 0 and not both 0, got {rtol}, {atol}"),
                    });
                }
                if max_step.is_nan() || max_step <= 0.0 {
                    return Err(SimError::InvalidConfig {
                        name: "integrator.max_step",
                        reason: format!("must be > 0, got {max_step}"),
                    });
                }
            }
        }
        Ok(Integrator {
            config,
            k: std::array::from_fn(|_| vec![0.0; n]),
            tmp: vec![0.0; n],
            y_new: vec![0.0; n],
            h: 0.0,
            stats: IntegratorStats::default(),
            max_steps: 1_000_000,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &IntegratorConfig {
        &self.config
    }

    /// Work done so far.
    pub fn stats(&self) -> IntegratorStats {
        self.stats
    }

    /// Advances `x` from t to t + dt with the input `u` held (dt > 0).
    pub fn advance<S: DynamicalSystem>(
        &mut self,
        sys: &S,
        ws: &mut S::Workspace,
        u: &[f64],
        x: &mut [f64],
        t: f64,
        dt: f64,
    ) -> Result<(), SimError> {
        match self.config {
            IntegratorConfig::Rk4 { max_step } => {
                let n = (dt / max_step - 1e-9).ceil().max(1.0) as usize;
                let h = dt / n as f64;
                for s in 0..n {
                    self.rk4_step(sys, ws, u, x, t + s as f64 * h, h)?;
                }
                Ok(())
            }
            IntegratorConfig::DormandPrince { rtol, atol, max_step } => {
                self.dopri(sys, ws, u, x, t, dt, rtol, atol, max_step)
            }
        }
    }

    fn eval<S: DynamicalSystem>(
        sys: &S,
        ws: &mut S::Workspace,
        x: &[f64],
        u: &[f64],
        out: &mut [f64],
        t: f64,
        stats: &mut IntegratorStats,
    ) -> Result<(), SimError> {
        stats.evaluations += 1;
        sys.dynamics(ws, x, u, out)
            .map_err(|source| SimError::Plant { t, source })
    }

    fn rk4_step<S: DynamicalSystem>(
        &mut self,
        sys: &S,
        ws: &mut S::Workspace,
        u: &[f64],
        x: &mut [f64],
        t: f64,
        h: f64,
    ) -> Result<(), SimError> {
        let [k1, k2, k3, k4, ..] = &mut self.k;
        let tmp = &mut self.tmp;
        let st = &mut self.stats;
        Self::eval(sys, ws, x, u, k1, t, st)?;
        for i in 0..x.len() {
            tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        Self::eval(sys, ws, tmp, u, k2, t + 0.5 * h, st)?;
        for i in 0..x.len() {
            tmp[i] = x[i] + 0.5 * h * k2[i];
        }
        Self::eval(sys, ws, tmp, u, k3, t + 0.5 * h, st)?;
        for i in 0..x.len() {
            tmp[i] = x[i] + h * k3[i];
        }
        Self::eval(sys, ws, tmp, u, k4, t + h, st)?;
        for i in 0..x.len() {
            x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        sys.constrain(x);
        st.steps += 1;
        Ok(())
    }

    /// The initial step of Hairer's `hinit` (Solving ODEs I, II.4): from the sizes of
    /// x and F(x) relative to the tolerances, with one explicit Euler probe.
    #[allow(clippy::too_many_arguments)]
    fn initial_step<S: DynamicalSystem>(
        &mut self,
        sys: &S,
        ws: &mut S::Workspace,
        u: &[f64],
        x: &[f64],
        t: f64,
        rtol: f64,
        atol: f64,
    ) -> Result<f64, SimError> {
        let n = x.len() as f64;
        let sc = |i: usize| atol + rtol * x[i].abs();
        let (mut d0, mut d1) = (0.0, 0.0);
        for i in 0..x.len() {
            d0 += (x[i] / sc(i)).powi(2);
            d1 += (self.k[0][i] / sc(i)).powi(2);
        }
        let (d0, d1) = ((d0 / n).sqrt(), (d1 / n).sqrt());
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        for i in 0..x.len() {
            self.tmp[i] = x[i] + h0 * self.k[0][i];
        }
        let [k0, k1, ..] = &mut self.k;
        Self::eval(sys, ws, &self.tmp, u, k1, t + h0, &mut self.stats)?;
        let mut d2 = 0.0;
        for i in 0..x.len() {
            d2 += ((k1[i] - k0[i]) / sc(i)).powi(2);
        }
        let d2 = (d2 / n).sqrt() / h0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / 5.0)
        };
        Ok((100.0 * h0).min(h1))
    }

    #[allow(clippy::too_many_arguments)]
    fn dopri<S: DynamicalSystem>(
        &mut self,
        sys: &S,
        ws: &mut S::Workspace,
        u: &[f64],
        x: &mut [f64],
        t0: f64,
        dt: f64,
        rtol: f64,
        atol: f64,
        max_step: f64,
    ) -> Result<(), SimError> {
        let t_end = t0 + dt;
        let mut t = t0;
        // The held input changed: the first stage must be evaluated afresh (no FSAL
        // across hold intervals).
        Self::eval(sys, ws, x, u, &mut self.k[0], t, &mut self.stats)?;
        if self.h <= 0.0 {
            self.h = self.initial_step(sys, ws, u, x, t, rtol, atol)?;
        }
        let mut h = self.h.min(max_step);
        let mut last_rejected = false;
        let mut steps = 0;
        while t < t_end {
            steps += 1;
            if steps > self.max_steps {
                return Err(SimError::TooManySteps {
                    t,
                    max_steps: self.max_steps,
                });
            }
            let remaining = t_end - t;
            // Stretch by up to 1 % rather than leave a sliver of a step.
            let clamped = h >= remaining * 0.99;
            let h_try = if clamped { remaining } else { h };
            if h_try < 1e-14 * t_end.abs().max(1.0) {
                return Err(SimError::StepSizeUnderflow { t, h: h_try });
            }
            let err = self.dopri_stages(sys, ws, u, x, t, h_try, rtol, atol)?;
            let fac = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                t = if clamped { t_end } else { t + h_try };
                x.copy_from_slice(&self.y_new);
                self.tmp.copy_from_slice(x);
                sys.constrain(x);
                if *x != *self.tmp {
                    // Projected onto a stop: stage 7 was F at the unprojected point.
                    Self::eval(sys, ws, x, u, &mut self.k[0], t, &mut self.stats)?;
                } else {
                    // FSAL: stage 7 is F at the new point.
                    let (head, tail) = self.k.split_at_mut(6);
                    head[0].copy_from_slice(&tail[0]);
                }
                self.stats.steps += 1;
                let grow = if last_rejected { fac.min(1.0) } else { fac };
                let h_new = (h_try * grow).min(max_step);
                // A step shortened only to land on t_end says nothing about the
                // natural step: keep the larger of the two for the next interval.
                h = if clamped { h.max(h_new) } else { h_new };
                last_rejected = false;
            } else {
                self.stats.rejected += 1;
                h = h_try * fac.min(1.0);
                last_rejected = true;
            }
        }
        self.h = h;
        Ok(())
    }

    /// One Dormand–Prince step of size h from (t, x) with k[0] = F(x); leaves the
    /// candidate in `y_new`, F(y_new) in k[6], and returns the scaled error norm.
    #[allow(clippy::too_many_arguments)]
    fn dopri_stages<S: DynamicalSystem>(
        &mut self,
        sys: &S,
        ws: &mut S::Workspace,
        u: &[f64],
        x: &[f64],
        t: f64,
        h: f64,
        rtol: f64,
        atol: f64,
    ) -> Result<f64, SimError> {
        let n = x.len();
        let st = &mut self.stats;
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let tmp = &mut self.tmp;
        for i in 0..n {
            tmp[i] = x[i] + h * A21 * k1[i];
        }
        Self::eval(sys, ws, tmp, u, k2, t + C2 * h, st)?;
        for i in 0..n {
            tmp[i] = x[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        Self::eval(sys, ws, tmp, u, k3, t + C3 * h, st)?;
        for i in 0..n {
            tmp[i] = x[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        Self::eval(sys, ws, tmp, u, k4, t + C4 * h, st)?;
        for i in 0..n {
            tmp[i] = x[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        Self::eval(sys, ws, tmp, u, k5, t + C5 * h, st)?;
        for i in 0..n {
            tmp[i] = x[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        Self::eval(sys, ws, tmp, u, k6, t + h, st)?;
        let y = &mut self.y_new;
        for i in 0..n {
            y[i] = x[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        Self::eval(sys, ws, y, u, k7, t + h, st)?;
        let mut sum = 0.0;
        for i in 0..n {
            let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sc = atol + rtol * x[i].abs().max(y[i].abs());
            sum += (e / sc).powi(2);
        }
        Ok((sum / n.max(1) as f64).sqrt())
    }
}
