//! # pathfollow
//!
//! Robust spline path following for redundant mechanical systems, after the thesis
//! *Robust Spline Path Following for Redundant Mechanical Systems* (cited as "the thesis",
//! equations as (4.19)) with the errata of the project's `SPEC-NOTES.md` (cited as E1–E9).
//!
//! The crate is split as the block diagram of the method (SPEC-NOTES §1):
//!
//! * [`path`] — curves, splines through waypoints, moving frames, arclength, the
//!   warm-started projection (Algorithm 1) and the tube coordinates (η1, ξ1) with their
//!   derivatives. Pure geometry: it knows nothing of robots.
//!
//! Geometry is generic over the output dimension `P` (a const generic), so that every
//! per-step computation lives on the stack and allocates nothing.

pub mod control;
pub mod path;
pub mod scenario;
pub mod sim;
pub mod system;
