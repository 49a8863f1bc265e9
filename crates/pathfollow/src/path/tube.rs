//! Tube coordinates: the virtual output ŷ = (η1, ξ1) of §4.2.1 as an honest smooth
//! function of y, with its time derivative, Jacobian and second-order term (E1).
//!
//! The interface [`TubeMap`] is what the controller sees of a path. Two implementations:
//! [`FramedPath`] (Chapter 4: any [`Curve`] with a frame and Algorithm 1) and
//! [`LevelSetCircle`](super::level_set::LevelSetCircle) (Chapter 3: (3.11)–(3.12)).
//!
//! With the system's ẏ and ÿ = a + b·u, the decoupling is then (E1)
//! α = Dŷ·a + ẏᵀD²ŷẏ, β = Dŷ·b, (η2, ξ2) = Dŷ·ẏ.

use nalgebra::SMatrix;

use super::arclength::ArcLength;
use super::curve::{Curve, MAX_DERIVATIVE, Vector};
use super::error::PathError;
use super::frame::{Frame, FrameChoice, FrameKind, FrameReport};
use super::projection::{Projection, ProjectionSettings, WarmStart, global_search, project};

/// Relative tube margin m/‖σ'‖² below which y counts as outside the tube.
pub const MARGIN_TOLERANCE: f64 = 1e-9;

/// Samples per segment of the global search used for the first warm start.
pub const GLOBAL_SEARCH_SAMPLES: usize = 256;

/// The virtual output and everything the decoupling needs, at one (y, ẏ).
///
/// `yhat = (η1, ξ1¹, …, ξ1^{P−1})` (4.4), (4.9); `yhat_dot = (η2, ξ2¹, …)` (4.5), (4.10)
/// in their exact form (E1); `jacobian = Dŷ = ∂ŷ/∂y`; `second_order = ẏᵀ D²ŷ ẏ`, so that
/// d²ŷ/dt² = Dŷ·ÿ + ẏᵀD²ŷẏ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TubeCoordinates<const P: usize> {
    /// (η1, ξ1).
    pub yhat: Vector<P>,
    /// (η2, ξ2) = Dŷ·ẏ.
    pub yhat_dot: Vector<P>,
    /// Dŷ.
    pub jacobian: SMatrix<f64, P, P>,
    /// ẏᵀ D²ŷ ẏ (one entry per component of ŷ).
    pub second_order: Vector<P>,
    /// Tube margin ‖σ'‖² − ⟨y − σ, σ''⟩ (positive inside the tube; the denominator of
    /// dλ*/dy in E1). For level-set paths: the distance to the singular axis.
    pub margin: f64,
    /// The projection (k*, λ*, distance, Algorithm 1's iterations).
    pub projection: Projection,
}

impl<const P: usize> TubeCoordinates<P> {
    /// Errors when some entry is not finite: finite inputs can still overflow in the
    /// products (a point ~1e150 out with a fast motion), and the controller must get a
    /// [`PathError::NonFiniteResult`] naming the place, not an infinity.
    pub(crate) fn check_finite(&self) -> Result<(), PathError> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        for (what, ok) in [
            ("ŷ", finite(self.yhat.as_slice())),
            ("dŷ/dt", finite(self.yhat_dot.as_slice())),
            ("Dŷ", finite(self.jacobian.as_slice())),
            ("ẏᵀD²ŷẏ", finite(self.second_order.as_slice())),
        ] {
            if !ok {
                return Err(PathError::NonFiniteResult {
                    segment: self.projection.segment,
                    lambda: self.projection.lambda,
                    what,
                });
            }
        }
        Ok(())
    }

    /// η1, the arclength along the path (4.4).
    pub fn eta1(&self) -> f64 {
        self.yhat[0]
    }
    /// η2, the tangential speed (4.5) in its exact form.
    pub fn eta2(&self) -> f64 {
        self.yhat_dot[0]
    }
}

/// A path as the controller sees it: y ↦ ŷ with derivatives, and Algorithm 1's memory.
pub trait TubeMap<const P: usize>: Send + Sync {
    /// The first warm start for output `y` (Assumption 4.2.1), by a global search.
    fn start(&self, y: &Vector<P>) -> WarmStart;

    /// The tube coordinates at (y, ẏ), updating the warm start. Errors (without
    /// allocating) when y is outside the tube, where λ* is not a smooth function of y.
    fn evaluate(
        &self,
        warm: &mut WarmStart,
        y: &Vector<P>,
        ydot: &Vector<P>,
    ) -> Result<TubeCoordinates<P>, PathError>;

    /// Total length of the path (η1 wraps by this on a closed path).
    fn length(&self) -> f64;

    /// Whether the path is closed.
    fn is_closed(&self) -> bool;

    /// How many of ŷ's last components are free: reported, but not held at zero by the
    /// controller, their freedom handed to the redundancy resolution (a tool's rotation
    /// about its own axis, issue 17). Default: none.
    fn free_components(&self) -> usize {
        0
    }
}

/// A curve with its frame, arclength tables and projection settings: the path of
/// Chapter 4 (and any analytic curve treated the same way).
#[derive(Debug, Clone)]
pub struct FramedPath<const P: usize, C: Curve<P>> {
    curve: C,
    frame: Frame<P>,
    frame_report: FrameReport,
    arclength: ArcLength,
    settings: ProjectionSettings,
    derivatives: usize,
}

impl<const P: usize, C: Curve<P>> FramedPath<P, C> {
    /// Builds the frame (as `choice` asks) and the arclength tables.
    ///
    /// # Errors
    ///
    /// [`PathError::DegreeTooLow`] when the curve's stitches are not smooth enough for the
    /// tube coordinates: ŷ = (η1, ξ1) must be C² in y for the decoupling of (E1), so
    /// σ … σ^(n) must be continuous with n the chosen frame's
    /// [`Frame::derivatives_needed`] (P + 1 for Frenet, 3 for planar and
    /// rotation-minimizing; the default spline degree, the smallest odd ≥ P + 2, has
    /// C^(P+1) and suits every frame). Checked before the frame is built for the weakest
    /// need (3), and after it for the frame chosen. A curve that is not a spline (no
    /// [`Curve::polynomial_degree`]: a polyline with its C⁰ corners, Remark 4.2.4) gets
    /// [`PathError::NotSmooth`] instead. Then whatever [`Frame::build`] reports.
    pub fn new(curve: C, choice: FrameChoice, settings: ProjectionSettings) -> Result<Self, PathError> {
        let weakest = match choice {
            FrameChoice::Frenet => frenet_derivatives::<P>(),
            _ => MIN_TUBE_DERIVATIVES,
        };
        check_continuity(&curve, weakest, frame_name(choice))?;
        let (frame, frame_report) = Frame::build(&curve, choice)?;
        check_continuity(&curve, frame.derivatives_needed(), frame.kind().name())?;
        // A spline builds its search tree on first use; do it here, so that the first
        // projection of the control loop (which reads the curve's bounding box) does
        // not allocate.
        let _ = curve.bounds();
        let arclength = ArcLength::new(&curve);
        // σ''' enters the second-order term; the frame may need more.
        let derivatives = frame.derivatives_needed().max(3);
        debug_assert!(derivatives <= MAX_DERIVATIVE);
        Ok(Self {
            curve,
            frame,
            frame_report,
            arclength,
            settings,
            derivatives,
        })
    }

    /// The curve.
    pub fn curve(&self) -> &C {
        &self.curve
    }
    /// The frame.
    pub fn frame(&self) -> &Frame<P> {
        &self.frame
    }
    /// Why this frame was chosen.
    pub fn frame_report(&self) -> &FrameReport {
        &self.frame_report
    }
    /// The arclength tables.
    pub fn arclength(&self) -> &ArcLength {
        &self.arclength
    }
    /// Algorithm 1's settings.
    pub fn settings(&self) -> &ProjectionSettings {
        &self.settings
    }

    /// The tube coordinates at a known projection (k, λ) — the computation after
    /// Algorithm 1, exposed for tests and for callers that project by other means.
    pub fn coordinates_at(
        &self,
        projection: Projection,
        y: &Vector<P>,
        ydot: &Vector<P>,
    ) -> Result<TubeCoordinates<P>, PathError> {
        self.coordinates_with_rates(projection, y, ydot)
            .map(|(tube, _)| tube)
    }

    /// [`FramedPath::coordinates_at`] with the projection's own rates (E1): what a
    /// coordinate riding on λ* (an orientation along the path) needs.
    pub fn coordinates_with_rates(
        &self,
        projection: Projection,
        y: &Vector<P>,
        ydot: &Vector<P>,
    ) -> Result<(TubeCoordinates<P>, ProjectionRates<P>), PathError> {
        let (k, lambda) = (projection.segment, projection.lambda);
        let mut sigma = [Vector::<P>::zeros(); MAX_DERIVATIVE + 1];
        let sigma = &mut sigma[..=self.derivatives];
        self.curve.eval(k, lambda, sigma);
        let frame = self.frame.eval(&self.curve, k, lambda, sigma);
        let (s1, s2, s3) = (sigma[1], sigma[2], sigma[3]);
        let d = y - sigma[0];
        if projection.at_end {
            return self.beyond_end(projection, &frame.e, &s1, &d, ydot);
        }
        let margin = s1.norm_squared() - d.dot(&s2);
        // A margin that is zero to rounding (e.g. at a circle's centre) is outside too:
        // there dλ*/dy = σ'ᵀ/m is unbounded.
        if margin.is_nan() || margin <= MARGIN_TOLERANCE * s1.norm_squared() {
            return Err(PathError::OutsideTube {
                segment: k,
                lambda,
                margin,
            });
        }
        // E1: dλ*/dy = σ'ᵀ/m; along a motion λ̇ = ⟨ẏ, σ'⟩/m and, with ÿ = 0,
        // λ̈₀ = (2⟨ẏ,σ''⟩λ̇ − 3⟨σ',σ''⟩λ̇² + ⟨y−σ, σ'''⟩λ̇²)/m (differentiate F = 0 twice).
        let dlambda = s1.transpose() / margin;
        let lambda_dot = ydot.dot(&s1) / margin;
        let s12 = s1.dot(&s2);
        let lambda_ddot0 = (2.0 * ydot.dot(&s2) * lambda_dot - 3.0 * s12 * lambda_dot.powi(2)
            + d.dot(&s3) * lambda_dot.powi(2))
            / margin;
        let speed = s1.norm();

        let mut yhat = Vector::<P>::zeros();
        let mut yhat_dot = Vector::<P>::zeros();
        let mut jacobian = SMatrix::<f64, P, P>::zeros();
        let mut second_order = Vector::<P>::zeros();

        // η1 = s_k(λ*) + offset (4.4): η̇1 = ‖σ'‖λ̇, η̈1 = ‖σ'‖λ̈ + (⟨σ',σ''⟩/‖σ'‖)λ̇².
        yhat[0] = self.arclength.along(&self.curve, k, lambda);
        yhat_dot[0] = speed * lambda_dot;
        jacobian.set_row(0, &(dlambda * speed));
        second_order[0] = speed * lambda_ddot0 + s12 / speed * lambda_dot.powi(2);

        // ξ1^{j−1} = ⟨e_j, y − σ⟩ (4.9); ⟨e_j, σ'⟩ ≡ 0 for j ≥ 2, so
        // ξ̇ = λ̇⟨e_j', d⟩ + ⟨e_j, ẏ⟩ (the exact (4.10)) and
        // ξ̈ = λ̈⟨e_j',d⟩ + λ̇²(⟨e_j'',d⟩ − ⟨e_j',σ'⟩) + 2λ̇⟨e_j',ẏ⟩ + ⟨e_j,ÿ⟩.
        for j in 1..P {
            let (e, de, dde) = (&frame.e[j], &frame.de[j], &frame.dde[j]);
            let de_d = de.dot(&d);
            yhat[j] = e.dot(&d);
            yhat_dot[j] = lambda_dot * de_d + e.dot(ydot);
            jacobian.set_row(j, &(dlambda * de_d + e.transpose()));
            second_order[j] = lambda_ddot0 * de_d
                + lambda_dot.powi(2) * (dde.dot(&d) - de.dot(&s1))
                + 2.0 * lambda_dot * de.dot(ydot);
        }
        let tube = TubeCoordinates {
            yhat,
            yhat_dot,
            jacobian,
            second_order,
            margin,
            projection,
        };
        tube.check_finite()?;
        Ok((
            tube,
            ProjectionRates {
                dlambda,
                lambda_dot,
                lambda_ddot0,
            },
        ))
    }
}

impl<const P: usize, C: Curve<P>> FramedPath<P, C> {
    /// The tube coordinates past an open end (issue 18: stop at the end), where the
    /// projection is clamped to the end point σ_e and does not move: those of the
    /// tangent line there, with the end's frame e_j fixed. η1 = s_e + ⟨e_1, d⟩ (e_1 the
    /// unit tangent, d = y − σ_e), ξ^(j−1) = ⟨e_j, d⟩, so every rate is ⟨e_j, ẏ⟩, the
    /// Jacobian is the frame and the second-order terms vanish; λ̇* = 0. At the end point
    /// itself they equal the curve's; past it η1 goes on growing, so the tangential loop
    /// sees the tool pass the end and can bring it back (on the curve side the
    /// projection would never report more than s_e).
    fn beyond_end(
        &self,
        projection: Projection,
        frame: &[Vector<P>; P],
        s1: &Vector<P>,
        d: &Vector<P>,
        ydot: &Vector<P>,
    ) -> Result<(TubeCoordinates<P>, ProjectionRates<P>), PathError> {
        let mut tube = TubeCoordinates {
            yhat: Vector::<P>::zeros(),
            yhat_dot: Vector::<P>::zeros(),
            jacobian: SMatrix::<f64, P, P>::zeros(),
            second_order: Vector::<P>::zeros(),
            margin: s1.norm_squared(),
            projection,
        };
        for (j, e) in frame.iter().enumerate() {
            tube.yhat[j] = e.dot(d);
            tube.yhat_dot[j] = e.dot(ydot);
            tube.jacobian.set_row(j, &e.transpose());
        }
        tube.yhat[0] += self
            .arclength
            .along(&self.curve, projection.segment, projection.lambda);
        tube.check_finite()?;
        Ok((
            tube,
            ProjectionRates {
                dlambda: nalgebra::SMatrix::<f64, 1, P>::zeros(),
                lambda_dot: 0.0,
                lambda_ddot0: 0.0,
            },
        ))
    }
}

/// The rates of the projection λ*(y) (E1) at one (y, ẏ): λ̇* = dλ*/dy · ẏ and
/// λ̈* = dλ*/dy · ÿ + `lambda_ddot0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProjectionRates<const P: usize> {
    /// dλ*/dy = σ'ᵀ/m (m the tube margin).
    pub dlambda: nalgebra::SMatrix<f64, 1, P>,
    /// λ̇* along the motion.
    pub lambda_dot: f64,
    /// λ̈* at ÿ = 0: (2⟨ẏ,σ''⟩λ̇ − 3⟨σ',σ''⟩λ̇² + ⟨y−σ, σ'''⟩λ̇²)/m.
    pub lambda_ddot0: f64,
}

impl<const P: usize, C: Curve<P>> FramedPath<P, C> {
    /// [`TubeMap::evaluate`] with the projection's rates
    /// ([`FramedPath::coordinates_with_rates`]).
    pub fn evaluate_with_rates(
        &self,
        warm: &mut WarmStart,
        y: &Vector<P>,
        ydot: &Vector<P>,
    ) -> Result<(TubeCoordinates<P>, ProjectionRates<P>), PathError> {
        // A NaN would otherwise travel through Algorithm 1 into λ* and the warm start.
        if let Some(coordinate) = y.iter().chain(ydot.iter()).position(|x| !x.is_finite()) {
            let value = if coordinate < P {
                y[coordinate]
            } else {
                ydot[coordinate - P]
            };
            return Err(PathError::NonFinitePoint { coordinate, value });
        }
        let projection = project(&self.curve, y, warm, &self.settings);
        self.coordinates_with_rates(projection, y, ydot)
    }
}

/// What the tube coordinates read besides the frame: σ''' (in the second-order term, via
/// λ̈), so σ … σ''' must be continuous whatever the frame.
const MIN_TUBE_DERIVATIVES: usize = 3;

/// The Frenet frame's need, P + 1 (see [`Frame::derivatives_needed`]).
const fn frenet_derivatives<const P: usize>() -> usize {
    P + 1
}

fn frame_name(choice: FrameChoice) -> &'static str {
    match choice {
        FrameChoice::Frenet => FrameKind::Frenet.name(),
        FrameChoice::Planar => FrameKind::Planar.name(),
        FrameChoice::RotationMinimizing => FrameKind::RotationMinimizing.name(),
        // Every frame needs at least this much; the chosen one is checked again later.
        FrameChoice::Auto => "planar or rotation-minimizing",
    }
}

/// Refuses a curve whose stitches are less smooth than C^needed (see
/// [`FramedPath::new`]).
fn check_continuity<const P: usize, C: Curve<P>>(
    curve: &C,
    needed: usize,
    frame: &'static str,
) -> Result<(), PathError> {
    let continuity = curve.continuity();
    let stitched = curve.segment_count() > 1 || curve.is_closed();
    if !stitched || continuity >= needed {
        return Ok(());
    }
    let Some(degree) = curve.polynomial_degree() else {
        return Err(PathError::NotSmooth {
            continuity,
            needed,
            frame,
            dimension: P,
        });
    };
    let default = (P + 2) | 1;
    Err(PathError::DegreeTooLow {
        degree,
        dimension: P,
        frame,
        needed,
        continuity,
        // Odd degrees d have C^(d−1): the smallest odd d with d − 1 ≥ needed.
        minimum: (needed + 1) | 1,
        default,
    })
}

impl<const P: usize, C: Curve<P>> TubeMap<P> for FramedPath<P, C> {
    fn start(&self, y: &Vector<P>) -> WarmStart {
        let p = global_search(&self.curve, y, GLOBAL_SEARCH_SAMPLES);
        WarmStart::new(p.segment, p.lambda, self.settings.initial_step)
    }

    fn evaluate(
        &self,
        warm: &mut WarmStart,
        y: &Vector<P>,
        ydot: &Vector<P>,
    ) -> Result<TubeCoordinates<P>, PathError> {
        self.evaluate_with_rates(warm, y, ydot).map(|(tube, _)| tube)
    }

    fn length(&self) -> f64 {
        self.arclength.total()
    }

    fn is_closed(&self) -> bool {
        self.curve.is_closed()
    }
}
