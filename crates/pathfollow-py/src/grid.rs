//! `GridPlan`: a grid study (`pathfollow_sweep::grid`) for the Python drivers
//! (`pathfollow.sweep.grid`, local or on Ray): the points and their folders, the start or
//! resume of the grid's folder, and its files (`grid.csv`, `grid_summary.json`, the heat
//! map) from the points' sweeps. Each point is a sweep the driver runs as `sweep` or a
//! `SweepPlan` with the point's arguments.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use pathfollow_sweep::GridSettings;

use crate::json::to_python;
use crate::sweep::sweep_error;

/// The grid of `scenarios` × `transversal_poles` × `mass_ranges` × `motor_ranges` (an
/// empty list: the scenario's own), `samples` per point, checked.
#[pyclass(name = "GridPlan", module = "pathfollow._native", frozen)]
pub struct PyGridPlan {
    grid: GridSettings,
}

#[pymethods]
impl PyGridPlan {
    #[new]
    #[pyo3(signature = (scenarios, samples, *, transversal_poles=Vec::new(), mass_ranges=Vec::new(),
        motor_ranges=Vec::new(), seed=pathfollow_sweep::DEFAULT_SEED, duration=None,
        criterion_rms=pathfollow_sweep::DEFAULT_CRITERION_RMS))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenarios: Vec<String>,
        samples: usize,
        transversal_poles: Vec<f64>,
        mass_ranges: Vec<[f64; 2]>,
        motor_ranges: Vec<[f64; 2]>,
        seed: u64,
        duration: Option<f64>,
        criterion_rms: f64,
    ) -> PyResult<Self> {
        let grid = GridSettings {
            scenarios,
            transversal_poles,
            mass_ranges,
            motor_ranges,
            samples,
            seed,
            duration,
            criterion_rms,
        };
        grid.validate().map_err(sweep_error)?;
        Ok(Self { grid })
    }

    /// The points in grid order, each a dict: index, scenario, transversal_pole,
    /// mass_range, motor_range (None where the grid has no list), folder (under the
    /// grid's `points/`) and flags (the point's `pathfollow sweep` arguments).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.grid
            .points()
            .into_iter()
            .map(|p| {
                let d = PyDict::new(py);
                d.set_item("index", p.index)?;
                d.set_item("scenario", &p.scenario)?;
                d.set_item("transversal_pole", p.transversal_pole)?;
                d.set_item("mass_range", p.mass_range)?;
                d.set_item("motor_range", p.motor_range)?;
                d.set_item("folder", p.folder())?;
                d.set_item("flags", p.flags())?;
                Ok(d)
            })
            .collect()
    }

    /// Samples per point.
    #[getter]
    fn samples(&self) -> usize {
        self.grid.samples
    }

    /// Starts or resumes the grid in `dir` (`grid.json`; a folder of another grid is
    /// refused).
    fn start(&self, dir: PathBuf) -> PyResult<()> {
        pathfollow_sweep::start_grid(&dir, &self.grid).map_err(sweep_error)
    }

    /// Writes `grid.csv`, `grid_summary.json` and `heatmap_success.{png,svg}` from the
    /// points' sweeps (refusing a grid with a point not complete); returns the summary.
    fn finish<'py>(&self, py: Python<'py>, dir: PathBuf) -> PyResult<Bound<'py, PyAny>> {
        let summary = pathfollow_sweep::write_grid(&dir, &self.grid).map_err(sweep_error)?;
        let value = serde_json::to_value(&summary).map_err(crate::errors::run)?;
        to_python(py, &value)
    }
}
