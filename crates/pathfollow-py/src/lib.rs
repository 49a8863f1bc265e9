//! `pathfollow._native`: the Python bindings of the `pathfollow` library (PyO3 and
//! rust-numpy). The Python package `pathfollow` (python/pathfollow) re-exports these and
//! adds the MuJoCo plant (`pathfollow.mujoco`).
//!
//! * `Path` (path.rs) — paths through waypoints and analytic curves: sample, project, info;
//! * `Scenario` (scenario.rs) — built-ins and scenario files, loaded and checked;
//! * `Controller` (controller.rs, follow.rs) — `step(t, q, qd) -> u` for the user's loop;
//! * `Arm` (arm.rs) — a URDF arm's M, bias, J, J̇q̇ as the controller sees them;
//! * `run`, `measure_log` (run.rs) — the library's simulation, and a run made elsewhere
//!   measured and written in the same format;
//! * `sweep` (sweep.rs) — the Monte Carlo sweep of `pathfollow sweep`, the same files;
//!   `GridPlan` (grid.rs) — grid studies, each point such a sweep.
//!
//! Errors are Python exceptions of `pathfollow.errors` carrying the library's message.

use pyo3::prelude::*;

mod arm;
mod arrays;
mod controller;
mod errors;
mod follow;
mod grid;
mod json;
mod path;
mod run;
mod scenario;
mod sweep;

/// The built-in scenarios' names (`pathfollow list`).
#[pyfunction]
fn builtins() -> Vec<&'static str> {
    pathfollow::scenario::builtin::BUILTINS
        .iter()
        .map(|b| b.name)
        .collect()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<path::PyPath>()?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<controller::PyController>()?;
    m.add_class::<arm::PyArm>()?;
    m.add_function(wrap_pyfunction!(arm::robot_urdf, m)?)?;
    m.add_function(wrap_pyfunction!(builtins, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(run::measure_log, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_class::<sweep::PySweepPlan>()?;
    m.add_class::<grid::PyGridPlan>()?;
    Ok(())
}
