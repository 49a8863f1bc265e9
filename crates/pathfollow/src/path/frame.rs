//! Moving orthonormal frames e_1 … e_P along a curve in R^P, with their λ-derivatives
//! e_j', e_j'' and the generalized curvatures χ_i of (4.11) — what the transversal
//! states (4.9)–(4.10) and their second derivatives need (§4.2.1, E1, E3).
//!
//! Every frame has e_1 = σ'/‖σ'‖ and is positively oriented (det[e_1 … e_P] = +1).
//! Three constructions ([`FrameKind`]):
//!
//! * **Frenet–Serret with orientation completion** (4.8), E3: Gram–Schmidt on
//!   σ', …, σ^(P−1) gives e_1 … e_{P−1}; e_P is *not* Gram–Schmidt's last vector (whose
//!   sign is the sign of the last curvature, so it flips where the torsion changes sign)
//!   but the vector completing a positively oriented orthonormal basis (e_3 = e_1 × e_2
//!   for P = 3, the generalized cross product in general). It exists where
//!   χ_1 … χ_{P−2} ≠ 0 (Assumption 4.1.2 relaxed by one derivative), and satisfies
//!   (4.11) exactly: e_i' = ‖σ'‖(−χ_{i−1} e_{i−1} + χ_i e_{i+1}), with a signed χ_{P−1}.
//! * **Planar** (Remark 4.1.2): for a curve in an affine 2-plane (straight lines
//!   included) e_2 is e_1 turned +90° in the plane and e_3 … e_P are constant, chosen as
//!   close as possible to coordinate axes; for P = 3 and a horizontal plane e_3 = +z and
//!   e_2 = e_3 × e_1 is the left normal. It works through inflections: e_1' = ‖σ'‖ κ e_2
//!   with the signed curvature κ = χ_1. For P = 2 it is the same frame as
//!   Frenet-with-completion.
//! * **Rotation-minimizing** (parallel transport, below): e_1 is the unit tangent and
//!   the normals solve r' = −⟨r, e_1'⟩ e_1, so they never turn about e_1. It exists on
//!   every regular curve: the frame for non-planar curves whose curvature vanishes
//!   somewhere. Closed curves distribute the holonomy uniformly in arclength so the frame
//!   closes.
//!
//! [`Frame::build`] analyses the curve once (dense sampling adapted to its turning,
//! refined minima) and either picks a frame ([`FrameChoice::Auto`], explained in the
//! [`FrameReport`]) or checks the requested one, refusing with
//! [`PathError::FrameUndefined`] (naming segment and λ) where it does not exist.
//! [`Frame::eval`] is then allocation-free and, on a curve `build` accepted, never
//! produces NaN.
//!
//! # Derivatives of σ needed ([`Frame::derivatives_needed`])
//!
//! | frame | e_j | e_j' | e_j'' |
//! |---|---|---|---|
//! | Frenet (with completion) | σ^(P−1) | σ^(P) | σ^(P+1) |
//! | planar, rotation-minimizing | σ' | σ'' | σ''' |
//!
//! (Plain Gram–Schmidt to σ^(P) would need one more order throughout.)
//!
//! # The rotation-minimizing frame
//!
//! * **Build.** The transport ODE is integrated segment after segment by classical RK4
//!   with Richardson extrapolation (substeps doubled per node interval until two
//!   resolutions agree to 1e-13), starting at the beginning of segment 0
//!   from the normals closest to coordinate axes. The normals are stored at nodes
//!   equally spaced in λ on each segment (plus a margin of nodes past both ends, for
//!   Algorithm 1's excursions outside I_k), together with their exact first and second
//!   λ-derivatives. The node spacing is halved until quintic Hermite interpolation
//!   between nodes reproduces the integrated normals to [`RMF_TOLERANCE`]. Each segment
//!   starts from where the previous one ended (through the minimal rotation taking one
//!   tangent to the other, the identity on a C¹ stitch), so the frame is continuous.
//! * **Eval.** The normals are the quintic Hermite interpolant (value, r', r'' at both
//!   nodes: C² across nodes, no curve evaluation, no trigonometry), re-orthonormalized
//!   against the exact e_1 = σ'/‖σ'‖. Their derivatives then follow exactly from the
//!   transport equation: r' = −⟨r, e_1'⟩e_1 and r'' = −⟨r, e_1''⟩e_1 − ⟨r, e_1'⟩e_1'.
//!   Past the stored margin the normals are integrated from the last node by RK4 steps
//!   on the curve (slower, still allocation-free).
//! * **Closed curves.** Parallel transport around the loop returns the normals rotated
//!   by the holonomy Q ∈ SO(P−1) (R_end = R_start Q in the coefficients of the starting
//!   normals). With Q = exp(S), S skew, the frame R̃(λ) = R(λ) exp(−t(λ) S), where
//!   t = s/L is the arclength fraction, closes continuously with its derivatives
//!   (t' = ‖σ'‖/L is the same at both ends). It twists uniformly in arclength about e_1
//!   by the closing angle(s), and its derivatives are exact:
//!   R̃' = −e_1 e_1'ᵀR̃ − t' R̃S and
//!   R̃'' = −e_1'e_1'ᵀR̃ − e_1 e_1''ᵀR̃ + 2t' e_1 e_1'ᵀR̃S − t''R̃S + t'²R̃S².
//!
//! Accuracy (tests): 2e-14 against the analytic Bishop frame of a helix over two turns;
//! closure error ~1e-15; the holonomy of a trefoil equals its total torsion mod 2π.
//!
//! # Automatic choice and thresholds
//!
//! ℓ is the diagonal of the path's bounding box. Planar if the largest out-of-plane
//! component of a sampled unit tangent or point offset/ℓ is ≤ [`PLANAR_TOLERANCE`];
//! else Frenet if min χ_i·ℓ (i ≤ P−2, refined local minima of a dense sampling) is
//! ≥ [`AUTO_FRENET_MIN_CURVATURE`]; else rotation-minimizing. The [`FrameReport`]
//! states the numbers, the thresholds and the locations (segment, λ).

mod analysis;
mod frenet;
mod jet;
mod planar;
mod rmf;

use std::fmt;

use serde::{Deserialize, Serialize};

use super::curve::{Curve, MAX_DERIVATIVE, Vector};
use super::error::PathError;
use analysis::Analysis;
use jet::VJet;
use planar::{PLANAR_DERIVATIVES, Plane};
use rmf::{RMF_DERIVATIVES, Rmf};

pub use rmf::RMF_TOLERANCE;

/// A curve counts as planar when every sampled unit tangent and every point offset
/// (divided by the path size ℓ) leaves the best-fit 2-plane by at most this much. The
/// planar frame's e_3 … e_P are constant, so its orthonormality error is bounded by this
/// residual; splines through coplanar waypoints are planar to rounding (~1e-15).
pub const PLANAR_TOLERANCE: f64 = 1e-10;

/// Below this relative curvature min χ_i·ℓ (i ≤ P−2, ℓ the path size) the Frenet frame
/// is taken not to exist: an explicit [`FrameChoice::Frenet`] is refused there.
pub const FRENET_MIN_CURVATURE: f64 = 1e-6;

/// [`FrameChoice::Auto`] uses the Frenet frame only if min χ_i·ℓ ≥ this. Near a zero of
/// χ_i the Frenet normals spin at a rate ~ 1/χ_i (the next curvature blows up), which
/// the transversal states (4.10) would inherit; below 1 % of the path's own scale the
/// rotation-minimizing frame is the better-conditioned choice.
pub const AUTO_FRENET_MIN_CURVATURE: f64 = 1e-2;

/// The frame and its λ-derivatives at one point, with the curvatures of (4.11).
///
/// `curvature[i]` is χ_{i+1} = ⟨e_{i+1}', e_{i+2}⟩/‖σ'‖ (1-based as in (4.11)) for
/// i in 0..P−1; the last entry is 0. For the Frenet and planar frames (4.11) holds,
/// so `de` is tridiagonal in the frame; for the rotation-minimizing frame the normals'
/// derivatives are along e_1 only (plus the closing twist), and `de` is authoritative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameJet<const P: usize> {
    /// e_1 … e_P (index 0 is e_1 = σ'/‖σ'‖).
    pub e: [Vector<P>; P],
    /// de_j/dλ.
    pub de: [Vector<P>; P],
    /// d²e_j/dλ².
    pub dde: [Vector<P>; P],
    /// χ_1 … χ_{P−1} in entries 0..P−1; the last entry is 0.
    pub curvature: [f64; P],
}

impl<const P: usize> FrameJet<P> {
    fn from_jets(e: &[VJet<P>; P]) -> Self {
        let mut out = Self {
            e: [Vector::zeros(); P],
            de: [Vector::zeros(); P],
            dde: [Vector::zeros(); P],
            curvature: [0.0; P],
        };
        for (j, x) in e.iter().enumerate() {
            out.e[j] = x.v;
            out.de[j] = x.d;
            out.dde[j] = x.dd;
        }
        out
    }

    /// χ_i = ⟨e_i', e_{i+1}⟩/‖σ'‖ (4.11).
    #[inline]
    fn set_curvatures(&mut self, speed: f64) {
        let inv = 1.0 / speed;
        for i in 0..P - 1 {
            self.curvature[i] = self.de[i].dot(&self.e[i + 1]) * inv;
        }
        self.curvature[P - 1] = 0.0;
    }
}

/// Which construction a [`Frame`] uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrameKind {
    /// Gram–Schmidt (4.8) with the last vector completed for orientation (E3).
    Frenet,
    /// The frame of Remark 4.1.2 for curves in a 2-plane.
    Planar,
    /// Parallel transport of the normals (E3).
    RotationMinimizing,
}

impl FrameKind {
    /// A short name (used in errors).
    pub fn name(self) -> &'static str {
        match self {
            Self::Frenet => "Frenet",
            Self::Planar => "planar",
            Self::RotationMinimizing => "rotation-minimizing",
        }
    }
}

impl fmt::Display for FrameKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What frame to build: a specific one, or the best one for the curve.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum FrameChoice {
    /// Chosen and explained by the frame module: planar if the curve lies in a 2-plane;
    /// else Frenet if min χ_i·ℓ ≥ [`AUTO_FRENET_MIN_CURVATURE`] (i ≤ P−2); else
    /// rotation-minimizing.
    #[default]
    Auto,
    /// Frenet-Serret with orientation completion (E3); refused where χ_i·ℓ <
    /// [`FRENET_MIN_CURVATURE`].
    Frenet,
    /// Planar (Remark 4.1.2); refused unless the planarity residual is ≤
    /// [`PLANAR_TOLERANCE`].
    Planar,
    /// Rotation-minimizing; exists on every regular curve.
    RotationMinimizing,
}

/// A value found on the curve and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Located {
    /// The value.
    pub value: f64,
    /// Segment index (0-based).
    pub segment: usize,
    /// Parameter λ in that segment.
    pub lambda: f64,
}

/// The smallest Frenet curvature among χ_1 … χ_{P−2} (the ones E3 needs non-zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvatureMin {
    /// Which χ_i (1-based, as in (4.11)).
    pub index: usize,
    /// χ_i (1/length).
    pub value: f64,
    /// χ_i·ℓ with ℓ the path size (dimensionless; compared with the thresholds).
    pub relative: f64,
    /// Segment index.
    pub segment: usize,
    /// Parameter λ.
    pub lambda: f64,
}

/// Numbers about a rotation-minimizing frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RmfReport {
    /// Stored nodes (all segments, margins included).
    pub nodes: usize,
    /// Estimated largest error of the interpolated normals (target [`RMF_TOLERANCE`]).
    pub interpolation_error: f64,
    /// Largest rotation angle of the holonomy of a closed curve (0 when open), radians;
    /// it is distributed uniformly in arclength.
    pub holonomy_angle: f64,
    /// How far the twisted frame misses closing (0 when open).
    pub closure_error: f64,
}

/// Why a frame was chosen, and the numbers behind the choice.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameReport {
    /// The frame built.
    pub kind: FrameKind,
    /// One or two sentences a person can read, with thresholds and locations.
    pub reason: String,
    /// ℓ, the diagonal of the path's bounding box.
    pub reference_length: f64,
    /// The smallest speed ‖σ'‖ found.
    pub min_speed: Located,
    /// The largest out-of-plane component (of a unit tangent, or of a point offset / ℓ)
    /// relative to the best-fit 2-plane, and where.
    pub planarity: Located,
    /// The smallest of χ_1 … χ_{P−2}, where (`None` for P = 2).
    pub min_curvature: Option<CurvatureMin>,
    /// Rotation-minimizing frame numbers (`None` for the other kinds).
    pub rotation_minimizing: Option<RmfReport>,
    /// How many λ-derivatives of the frame are continuous across the curve's stitches
    /// (2 = e, e', e''; given the curve's [`Curve::continuity`]); `None` if the frame
    /// itself may jump there.
    pub stitch_continuity: Option<usize>,
}

#[derive(Debug, Clone)]
enum Data<const P: usize> {
    Frenet,
    Planar(Plane<P>),
    Rmf(Box<Rmf<P>>),
}

/// A moving frame along one curve: the kind plus whatever was built once (the plane
/// and its complement, or the rotation-minimizing frame's nodes).
#[derive(Debug, Clone)]
pub struct Frame<const P: usize> {
    data: Data<P>,
}

fn fmt_vec<const P: usize>(v: &Vector<P>) -> String {
    let parts: Vec<String> = v
        .iter()
        .map(|x| format!("{:.4}", if x.abs() < 5e-16 { 0.0 } else { *x }))
        .collect();
    format!("({})", parts.join(", "))
}

impl<const P: usize> Frame<P> {
    /// Analyses `curve` and builds the frame `choice` asks for (see [`FrameChoice`]).
    ///
    /// Errors: [`PathError::NotRegular`] where ‖σ'‖ vanishes (or σ is not finite);
    /// [`PathError::FrameUndefined`] naming segment and λ where an explicitly requested
    /// Frenet frame does not exist (χ_i·ℓ < [`FRENET_MIN_CURVATURE`], e.g. an inflection)
    /// or where a requested planar frame's curve leaves the plane;
    /// [`PathError::InvalidParameter`] for a curve without segments or with an empty
    /// parameter interval.
    pub fn build<C: Curve<P> + ?Sized>(
        curve: &C,
        choice: FrameChoice,
    ) -> Result<(Self, FrameReport), PathError> {
        const { assert!(P >= 2, "frames need P ≥ 2") };
        const {
            assert!(
                frenet::derivatives_needed(P) <= MAX_DERIVATIVE,
                "P too large for MAX_DERIVATIVE"
            )
        };
        let analysis = Analysis::new(curve)?;
        let ell = analysis.reference_length;
        let (plane, residual, planarity) = analysis.fit_plane();
        let planar_ok = residual <= PLANAR_TOLERANCE;
        let min_curvature = analysis.min_curvature(curve);

        let planar_text = if planar_ok {
            format!("the curve lies in an affine 2-plane (residual {residual:.1e} ≤ {PLANAR_TOLERANCE:.0e})")
        } else {
            format!(
                "the curve is not planar (residual {residual:.1e} > {PLANAR_TOLERANCE:.0e} at segment {}, λ = {:.6})",
                planarity.segment, planarity.lambda
            )
        };
        let curvature_text = |m: &CurvatureMin| {
            format!(
                "min χ{} = {:.3e} (χ·ℓ = {:.3e}, ℓ = {ell:.4}) at segment {}, λ = {:.6}",
                m.index, m.value, m.relative, m.segment, m.lambda
            )
        };
        let complement_text = || {
            let mut s = String::new();
            for j in 2..P {
                s.push_str(&format!("; e{} = {}", j + 1, fmt_vec(&plane.constant[j])));
            }
            s
        };

        let kind = match choice {
            FrameChoice::Planar if !planar_ok => {
                return Err(PathError::FrameUndefined {
                    frame: FrameKind::Planar.name(),
                    segment: planarity.segment,
                    lambda: planarity.lambda,
                    reason: format!(
                        "the curve leaves its best-fit 2-plane by {residual:.3e} (relative), above {PLANAR_TOLERANCE:.0e}"
                    ),
                });
            }
            FrameChoice::Frenet => {
                if let Some(m) = min_curvature
                    .as_ref()
                    .filter(|m| m.relative < FRENET_MIN_CURVATURE)
                {
                    return Err(PathError::FrameUndefined {
                        frame: FrameKind::Frenet.name(),
                        segment: m.segment,
                        lambda: m.lambda,
                        reason: format!(
                            "χ{} = {:.3e} (χ·ℓ = {:.3e} < {FRENET_MIN_CURVATURE:.0e}): σ', …, σ^({}) are linearly \
                             dependent there (an inflection for P = 3); use the planar or rotation-minimizing frame",
                            m.index,
                            m.value,
                            m.relative,
                            m.index + 1
                        ),
                    });
                }
                FrameKind::Frenet
            }
            FrameChoice::Planar => FrameKind::Planar,
            FrameChoice::RotationMinimizing => FrameKind::RotationMinimizing,
            FrameChoice::Auto => {
                if planar_ok {
                    FrameKind::Planar
                } else {
                    match &min_curvature {
                        Some(m) if m.relative >= AUTO_FRENET_MIN_CURVATURE => FrameKind::Frenet,
                        _ => FrameKind::RotationMinimizing,
                    }
                }
            }
        };

        let requested = if choice == FrameChoice::Auto {
            "automatic choice"
        } else {
            "requested"
        };
        let (data, rmf_report, reason) = match kind {
            FrameKind::Planar => {
                let reason = format!(
                    "planar frame (Remark 4.1.2), {requested}: {planar_text}; e2 = e1 turned +90° in the plane{}",
                    complement_text()
                );
                (Data::Planar(plane), None, reason)
            }
            FrameKind::Frenet => {
                let detail = match &min_curvature {
                    None => "P = 2: the completed Frenet frame always exists".to_string(),
                    Some(m) => {
                        let cmp = if m.relative >= AUTO_FRENET_MIN_CURVATURE {
                            format!("≥ {AUTO_FRENET_MIN_CURVATURE:.0e}")
                        } else {
                            format!(
                                "below the automatic threshold {AUTO_FRENET_MIN_CURVATURE:.0e}: ill-conditioned there"
                            )
                        };
                        format!("{} {cmp}", curvature_text(m))
                    }
                };
                let reason = format!(
                    "Frenet–Serret frame with orientation completion (4.8), E3, {requested}: {planar_text}; {detail}"
                );
                (Data::Frenet, None, reason)
            }
            FrameKind::RotationMinimizing => {
                let (rmf, report) = Rmf::build(curve, &analysis)?;
                let why = match (&min_curvature, choice) {
                    (Some(m), FrameChoice::Auto) => format!(
                        "{planar_text} and {} is below {AUTO_FRENET_MIN_CURVATURE:.0e} (the Frenet frame {} there)",
                        curvature_text(m),
                        if m.relative < FRENET_MIN_CURVATURE {
                            "does not exist"
                        } else {
                            "is ill-conditioned"
                        }
                    ),
                    (Some(m), _) => format!("{planar_text}; {}", curvature_text(m)),
                    (None, _) => planar_text.clone(),
                };
                let closing = if curve.is_closed() {
                    format!(
                        "; closed: holonomy {:.6} rad distributed uniformly in arclength (closure error {:.1e})",
                        report.holonomy_angle, report.closure_error
                    )
                } else {
                    String::new()
                };
                let reason = format!(
                    "rotation-minimizing frame (E3), {requested}: {why}; {} nodes, interpolation error ≈ {:.1e}{closing}",
                    report.nodes, report.interpolation_error
                );
                (Data::Rmf(Box::new(rmf)), Some(report), reason)
            }
        };
        let frame = Self { data };
        let needed = frame.derivatives_needed();
        let stitched = curve.segment_count() > 1 || curve.is_closed();
        let stitch_continuity = if !stitched {
            Some(2)
        } else {
            curve.continuity().checked_sub(needed - 2).map(|d| d.min(2))
        };
        let report = FrameReport {
            kind,
            reason,
            reference_length: ell,
            min_speed: analysis.min_speed,
            planarity,
            min_curvature,
            rotation_minimizing: rmf_report,
            stitch_continuity,
        };
        Ok((frame, report))
    }

    /// The construction in use.
    pub fn kind(&self) -> FrameKind {
        match self.data {
            Data::Frenet => FrameKind::Frenet,
            Data::Planar(_) => FrameKind::Planar,
            Data::Rmf(_) => FrameKind::RotationMinimizing,
        }
    }

    /// The highest derivative order n of σ that [`Frame::eval`] reads: `sigma` must hold
    /// σ, σ', …, σ^(n), i.e. have length ≥ n + 1. P + 1 for Frenet (e_{P−1}'' needs
    /// σ^(P+1), E3's completion needs nothing more), 3 for planar and rotation-minimizing.
    pub fn derivatives_needed(&self) -> usize {
        match self.data {
            Data::Frenet => frenet::derivatives_needed(P),
            Data::Planar(_) => PLANAR_DERIVATIVES,
            Data::Rmf(_) => RMF_DERIVATIVES,
        }
    }

    /// The frame at segment `k`, parameter `lambda`, from `sigma` = [σ, σ', …] evaluated
    /// there by the caller (at least [`Frame::derivatives_needed`] + 1 entries).
    ///
    /// Allocation-free. `curve` is only read by the rotation-minimizing frame when λ is
    /// beyond the stored margin outside I_k (it then integrates from the last node).
    /// On a curve `build` accepted and for λ in I_k (or moderately outside), the result
    /// is finite.
    ///
    /// # Panics
    /// If `sigma` is shorter than [`Frame::derivatives_needed`] + 1 or `k` is not a
    /// segment of the curve the frame was built for (programming errors).
    #[inline]
    pub fn eval<C: Curve<P> + ?Sized>(
        &self,
        curve: &C,
        k: usize,
        lambda: f64,
        sigma: &[Vector<P>],
    ) -> FrameJet<P> {
        assert!(
            sigma.len() > self.derivatives_needed(),
            "Frame::eval needs σ … σ^({}), got {} entries",
            self.derivatives_needed(),
            sigma.len()
        );
        match &self.data {
            Data::Frenet => frenet::eval(sigma),
            Data::Planar(plane) => plane.eval(sigma),
            Data::Rmf(rmf) => rmf.eval(curve, k, lambda, sigma),
        }
    }

    /// Convenience: evaluates σ … σ^(n) itself (on the stack) and then [`Frame::eval`].
    pub fn eval_at<C: Curve<P> + ?Sized>(&self, curve: &C, k: usize, lambda: f64) -> FrameJet<P> {
        let n = self.derivatives_needed();
        let mut sigma = [Vector::<P>::zeros(); MAX_DERIVATIVE + 1];
        curve.eval(k, lambda, &mut sigma[..=n]);
        self.eval(curve, k, lambda, &sigma[..=n])
    }
}
