//! Path geometry: curves σ_k: I_k → R^P, their frames, arclength, the projection
//! (Algorithm 1) and the tube coordinates of §4.2.1 (with E1–E4).
//!
//! The pieces, in the order the control step uses them:
//!
//! * [`curve`] — the [`Curve`] trait: σ_k and its λ-derivatives per segment.
//! * [`spline`] — odd-degree C^{d−1} splines through waypoints (§4.1, §4.3.2).
//! * [`analytic`] — circle (3.9)–(3.10), ellipse (Example 2), straight line.
//! * [`polyline`] — straight legs between waypoints with C⁰ corners (Remark 4.2.4);
//!   [`blend`] — the corners replaced by polynomial blends within a tolerance (C⁴);
//!   [`gcode`] — a G-code-like program (G0/G1 moves) read into a polyline.
//! * [`arclength`] — s_k(λ) by Gauss–Legendre quadrature, offsets (4.4), inverse map.
//! * [`frame`] — Frenet–Serret with orientation completion (E3), planar (Remark 4.1.2),
//!   rotation-minimizing frames; e_j, e_j', e_j'' and the curvatures (4.11).
//! * [`bounds`] — bounding boxes of the segments and a tree over them for the searches.
//! * [`projection`] — Algorithm 1 (with E2) and the global search of Assumption 4.2.1.
//! * [`tube`] — y, ẏ ↦ (η1, ξ1), (η2, ξ2), the Jacobian and the second-order term (E1).
//! * [`level_set`] — Chapter 3's circle as a level set (3.11)–(3.12), same interface.
//! * [`convexity`] — the test (4.7), its squared-distance form (E4) and the safe speed.
//! * [`orientation`] — keyframe rotations at the waypoints interpolated C² on SO(3) along
//!   the segments' λ, with the body angular velocity and acceleration.
//! * [`so3`] — exp, log, the right Jacobian, its inverse and their derivatives.
//! * [`stops`] — a polyline as its legs, followed with a stop at each corner (Remark 4.2.4).

pub mod analytic;
pub mod any;
pub mod arclength;
pub mod axis;
pub mod blend;
pub mod bounds;
pub mod bspline;
pub mod convexity;
pub mod curve;
pub mod error;
pub mod feed;
pub mod file;
pub mod frame;
pub mod gcode;
pub mod info;
pub mod level_set;
pub mod orientation;
pub mod orientation_spec;
pub mod polyline;
pub mod pose;
pub mod projection;
pub mod quadrature;
pub mod so3;
pub mod spline;
pub mod stops;
pub mod tube;

pub use curve::{Curve, MAX_DERIVATIVE, Vector};
pub use error::PathError;
pub use tube::{FramedPath, TubeCoordinates, TubeMap};
