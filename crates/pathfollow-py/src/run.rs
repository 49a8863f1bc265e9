//! Runs: `run(scenario)` — the library's own simulation of a scenario, as `pathfollow
//! run` does it, with the time series as numpy arrays — and `measure_log(...)` — a run
//! made elsewhere (the MuJoCo loop of `pathfollow.mujoco`), measured against the
//! scenario by the same code (`pathfollow::experiment::outcome_of_log`) and written into
//! a folder in the same format.

use std::path::PathBuf;

use numpy::{AllowTypeChange, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use pathfollow::experiment::{self, Outcome, RunHooks};
use pathfollow::scenario::Scenario;
use pathfollow::scenario::built::Simulation;
use pathfollow::sim::Log;
use pathfollow_report::from_log::series_from_log;
use pathfollow_report::run_files;

use crate::arrays::{any_vector, rows};
use crate::errors;
use crate::json::to_python;
use crate::scenario::PyScenario;

/// The time series of a log as a dict of arrays, named as `timeseries.csv`'s columns.
fn series<'py>(py: Python<'py>, log: &Log) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for c in series_from_log(log).columns {
        d.set_item(c.name, numpy::PyArray1::from_vec(py, c.values))?;
    }
    Ok(d)
}

/// The summary as `summary.json` holds it; with `out`, the folder written (the earlier
/// run's files removed first, this run's recorded in the folder's manifest).
fn summarize<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    sim: &Simulation,
    outcome: &Outcome,
    extra: Option<(&str, serde_json::Value)>,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut summary = run_files::simulation_summary(sim, outcome);
    run_files::echo_scenario(&mut summary, scenario).map_err(errors::run)?;
    if let (Some((key, value)), serde_json::Value::Object(map)) = (extra, &mut summary) {
        map.insert(key.to_string(), value);
    }
    if let Some(dir) = out {
        let before = run_files::files_in(&dir);
        let written = run_files::write_simulation(scenario, sim, outcome, &summary, &dir);
        run_files::record_run(&dir, &before).map_err(errors::run)?;
        written.map_err(errors::run)?;
    }
    to_python(py, &summary)
}

/// A `Scenario`, a built-in name or a scenario file, loaded ([`PyScenario::of`]).
fn resolve(scenario: &Bound<'_, PyAny>) -> PyResult<Scenario> {
    PyScenario::of(scenario).map(|(s, _)| s)
}

/// Runs a scenario (a `Scenario`, a built-in name or a file) in the library's simulator,
/// as `pathfollow run` does, the interpreter released meanwhile. Returns (time series,
/// summary): a dict of arrays named as `timeseries.csv`'s columns, and the summary as
/// `summary.json` holds it. With `out`, writes the folder as `pathfollow run --out`.
#[pyfunction]
#[pyo3(signature = (scenario, *, out=None))]
pub fn run<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    out: Option<PathBuf>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>)> {
    let scenario = resolve(scenario)?;
    let sim = scenario.simulation().map_err(errors::spec)?;
    if let Some(dir) = &out {
        run_files::clear_earlier_run(dir).map_err(errors::run)?;
    }
    let outcome = py
        .detach(|| experiment::run(&scenario, RunHooks::default()))
        .map_err(|e| errors::run(format!("running {}: {e}", scenario.name())))?;
    let summary = summarize(py, &scenario, sim, &outcome, None, out)?;
    Ok((series(py, &outcome.log)?, summary))
}

/// Measures a run made elsewhere against `scenario` (a fixed-base arm on a framed path)
/// with the library's measures — the distance of the plant's tool positions `y` to the
/// path by the global projection, the speed, the joint margins, the push — and returns
/// the summary; with `out`, writes the folder as `pathfollow run` does (timeseries.csv
/// with the same columns, path.csv, the report, summary.json last).
///
/// Arrays, one row per control step: `t` (s), `q`, `qd` (N), `y` (the plant's tool
/// point, P), `u_cmd` (the controller's command, m), `u` (what the plant applied, m),
/// `channels` (the controller's `report()` per step, with their `channel_names`).
/// `step_times` (s) are the controller's compute times, when measured; `plant` (a dict)
/// is stored in the summary under "plant".
#[pyfunction]
#[pyo3(signature = (scenario, *, t, q, qd, y, u_cmd, u, channels, channel_names, step_times=None, plant=None, out=None))]
#[allow(clippy::too_many_arguments)]
pub fn measure_log<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    t: PyArrayLike1<'py, f64, AllowTypeChange>,
    q: PyArrayLike2<'py, f64, AllowTypeChange>,
    qd: PyArrayLike2<'py, f64, AllowTypeChange>,
    y: PyArrayLike2<'py, f64, AllowTypeChange>,
    u_cmd: PyArrayLike2<'py, f64, AllowTypeChange>,
    u: PyArrayLike2<'py, f64, AllowTypeChange>,
    channels: PyArrayLike2<'py, f64, AllowTypeChange>,
    channel_names: Vec<String>,
    step_times: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    plant: Option<&Bound<'py, PyAny>>,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let scenario = resolve(scenario)?;
    let sim = scenario.simulation().map_err(errors::spec)?;
    let time = any_vector("t", &t)?;
    let steps = time.len();
    let table = |name: &str, x: &PyArrayLike2<'py, f64, AllowTypeChange>| -> PyResult<(Vec<f64>, usize)> {
        let r = rows(name, x, None)?;
        if r.len() != steps {
            return Err(errors::value(format!(
                "{name} has {} rows, t has {steps}",
                r.len()
            )));
        }
        let width = r.first().map_or(0, Vec::len);
        Ok((r.concat(), width))
    };
    let (q, n) = table("q", &q)?;
    let (qd, n2) = table("qd", &qd)?;
    let (y, p) = table("y", &y)?;
    let (command, m) = table("u_cmd", &u_cmd)?;
    let (input, m2) = table("u", &u)?;
    let (report, c) = table("channels", &channels)?;
    if n2 != n || m2 != m {
        return Err(errors::value(format!(
            "q has {n} columns and qd {n2}; u_cmd {m} and u {m2}: they must agree"
        )));
    }
    if c != channel_names.len() && steps > 0 {
        return Err(errors::value(format!(
            "channels has {c} columns for {} channel_names",
            channel_names.len()
        )));
    }
    if steps == 0 {
        return Err(errors::value("the log is empty: no control steps"));
    }
    let mut state = Vec::with_capacity(steps * 2 * n);
    for k in 0..steps {
        state.extend_from_slice(&q[k * n..(k + 1) * n]);
        state.extend_from_slice(&qd[k * n..(k + 1) * n]);
    }
    let mut saturated_count = vec![0; m];
    let mut saturated_steps = 0;
    for k in 0..steps {
        let mut any = false;
        for i in 0..m {
            let (a, b) = (command[k * m + i], input[k * m + i]);
            if (a - b).abs() > 1e-9 * a.abs().max(1.0) {
                saturated_count[i] += 1;
                any = true;
            }
        }
        saturated_steps += usize::from(any);
    }
    let final_state = state[(steps - 1) * 2 * n..].to_vec();
    let log = Log {
        state_dim: 2 * n,
        dof: n,
        output_dim: p,
        input_dim: m,
        channels: channel_names,
        final_time: time[steps - 1],
        time,
        measured_q: q,
        measured_qdot: qd,
        state,
        output: y,
        command,
        input,
        report,
        saturated_count,
        saturated_steps,
        final_state,
        integrator: Default::default(),
    };
    let times = step_times.map(|s| any_vector("step_times", &s)).transpose()?;
    if let Some(ts) = &times
        && ts.len() != steps
    {
        return Err(errors::value(format!(
            "step_times has {} entries, t has {steps}",
            ts.len()
        )));
    }
    let outcome = experiment::outcome_of_log(&scenario, log, times.as_deref()).map_err(errors::spec)?;
    let plant = match plant {
        Some(obj) => {
            let text: String = py.import("json")?.call_method1("dumps", (obj,))?.extract()?;
            Some((
                "plant",
                serde_json::from_str(&text).map_err(|e| errors::value(e.to_string()))?,
            ))
        }
        None => None,
    };
    if let Some(dir) = &out {
        run_files::clear_earlier_run(dir).map_err(errors::run)?;
    }
    summarize(py, &scenario, sim, &outcome, plant, out)
}
