//! `pathfollow.Scenario`: a built-in or a scenario file, loaded and checked once by the
//! library's scenario layer (`pathfollow::scenario`), with what a Python front end needs
//! of it: the robot's URDF and tool point (for MuJoCo), the initial state, the timing,
//! and edited copies (duration, push).

use std::path::PathBuf;

use numpy::PyArray1;
use pyo3::prelude::*;

use pathfollow::scenario::built::{Content, Simulation};
use pathfollow::scenario::load::load_file;
use pathfollow::scenario::spec::RobotSpec;
use pathfollow::scenario::{Scenario, ScenarioError, builtin};
use pathfollow::system::push::PushSettings;

use crate::errors;
use crate::json::to_python;
use crate::path::PyPath;

/// A scenario: a built-in by name or a scenario file (TOML).
#[pyclass(name = "Scenario", module = "pathfollow._native", frozen)]
pub struct PyScenario {
    pub scenario: Scenario,
}

impl PyScenario {
    /// The simulation, or a SpecError for an analysis (S4, S6).
    pub fn simulation(&self) -> PyResult<&Simulation> {
        self.scenario.simulation().map_err(errors::spec)
    }

    /// A built-in name or a file, as `pathfollow run` takes it.
    pub fn resolve(name_or_file: &str) -> PyResult<Scenario> {
        if let Some(b) = builtin::find(name_or_file) {
            return b.load().map_err(errors::spec);
        }
        let file = std::path::Path::new(name_or_file);
        if file.is_file() || name_or_file.ends_with(".toml") {
            errors::check_exists(file)?;
            return load_file(file).map_err(errors::spec);
        }
        builtin::load(name_or_file).map_err(errors::spec)
    }

    /// A scenario argument — a `Scenario`, a built-in name or a scenario file — loaded,
    /// with the text it was named by (the name or file as given; a `Scenario`'s name).
    pub fn of(scenario: &Bound<'_, PyAny>) -> PyResult<(Scenario, String)> {
        if let Ok(s) = scenario.cast::<PyScenario>() {
            let s = s.get().scenario.clone();
            let name = s.name().to_string();
            return Ok((s, name));
        }
        if let Ok(name) = scenario.extract::<PathBuf>() {
            let text = name.to_string_lossy().into_owned();
            return Ok((Self::resolve(&text)?, text));
        }
        Err(errors::type_error(
            "scenario: give a Scenario, a built-in name or a scenario file",
        ))
    }

    fn urdf_spec(&self) -> PyResult<UrdfRobot<'_>> {
        match &self.scenario.spec.robot {
            Some(RobotSpec::Urdf {
                urdf,
                file,
                tip_link,
                tip_offset,
                locked,
                gravity,
                ..
            }) => Ok(UrdfRobot {
                shipped: *urdf,
                file: file.as_deref(),
                tip_link: tip_link.as_deref(),
                tip_offset: tip_offset.unwrap_or([0.0; 3]),
                locked,
                gravity: gravity.unwrap_or(pathfollow::system::params::STANDARD_GRAVITY),
            }),
            _ => Err(errors::spec(format!(
                "{}: the robot is not a URDF arm (`[robot] model = \"urdf\"`)",
                self.scenario.name()
            ))),
        }
    }
}

/// What `[robot] model = "urdf"` says.
struct UrdfRobot<'a> {
    shipped: Option<pathfollow::system::urdf::ShippedUrdf>,
    file: Option<&'a str>,
    tip_link: Option<&'a str>,
    tip_offset: [f64; 3],
    locked: &'a std::collections::BTreeMap<String, f64>,
    gravity: f64,
}

#[pymethods]
impl PyScenario {
    /// A built-in name (`pathfollow list`) or a scenario file.
    #[new]
    fn new(name_or_file: PathBuf) -> PyResult<Self> {
        let text = name_or_file.to_string_lossy().into_owned();
        Ok(PyScenario {
            scenario: Self::resolve(&text)?,
        })
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.scenario.name().to_string()
    }

    /// The one-line description.
    #[getter]
    fn description(&self) -> String {
        self.scenario.spec.scenario.description.clone()
    }

    /// Where it came from: a file name or `builtin:NAME`.
    #[getter]
    fn source(&self) -> String {
        self.scenario.source.clone()
    }

    /// Whether it is a closed-loop simulation (not an analysis such as S4 or S6).
    #[getter]
    fn is_simulation(&self) -> bool {
        matches!(self.scenario.content, Content::Simulation(_))
    }

    /// `simulation.duration` (s).
    #[getter]
    fn duration(&self) -> PyResult<f64> {
        Ok(self.simulation()?.duration)
    }

    /// The control period (s).
    #[getter]
    fn period(&self) -> PyResult<f64> {
        Ok(self.simulation()?.config.control_period)
    }

    /// `outputs.settle_time` (s): where "after convergence" starts.
    #[getter]
    fn settle_time(&self) -> PyResult<f64> {
        Ok(self.simulation()?.measures.settle_time)
    }

    /// The initial joint positions q(0) (the scenario's `[simulation.initial]`, solved).
    #[getter]
    fn initial_q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x0 = &self.simulation()?.x0;
        Ok(PyArray1::from_slice(py, &x0[..x0.len() / 2]))
    }

    /// The initial joint velocities q̇(0).
    #[getter]
    fn initial_qd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x0 = &self.simulation()?.x0;
        Ok(PyArray1::from_slice(py, &x0[x0.len() / 2..]))
    }

    /// The robot's joint names, in the model's order.
    #[getter]
    fn joint_names(&self) -> PyResult<Vec<String>> {
        Ok(self.simulation()?.robot.joint_names())
    }

    /// The path.
    #[getter]
    fn path(&self) -> PyResult<PyPath> {
        match self.simulation()?.path.loaded() {
            Some(loaded) => Ok(PyPath {
                loaded: loaded.clone(),
            }),
            None => Err(errors::spec(format!(
                "{}: the path is not a curve",
                self.scenario.name()
            ))),
        }
    }

    /// The URDF text of the robot (the embedded file of a shipped robot, or the file the
    /// scenario names).
    #[getter]
    fn urdf_text(&self) -> PyResult<String> {
        let robot = self.urdf_spec()?;
        if let Some(s) = robot.shipped {
            return Ok(s.text().to_string());
        }
        let Some(file) = robot.file else {
            return Err(errors::spec("the robot names neither `urdf` nor `file`"));
        };
        let path = self.scenario.base.clone().unwrap_or_default().join(file);
        errors::check_exists(&path)?;
        std::fs::read_to_string(&path).map_err(|e| errors::spec(format!("{}: {e}", path.display())))
    }

    /// The link carrying the tool point (None: the tip of the last movable body).
    #[getter]
    fn tip_link(&self) -> PyResult<Option<String>> {
        Ok(self.urdf_spec()?.tip_link.map(str::to_string))
    }

    /// The tool point in the tip link's frame (m).
    #[getter]
    fn tip_offset(&self) -> PyResult<[f64; 3]> {
        Ok(self.urdf_spec()?.tip_offset)
    }

    /// Joints locked at a value (rad or m), by URDF name.
    #[getter]
    fn locked(&self) -> PyResult<std::collections::BTreeMap<String, f64>> {
        Ok(self.urdf_spec()?.locked.clone())
    }

    /// Gravity (m/s², along −z of the root link).
    #[getter]
    fn gravity(&self) -> PyResult<f64> {
        Ok(self.urdf_spec()?.gravity)
    }

    /// A push on the tool, if the scenario has one: (force (N), start (s), duration (s)).
    #[getter]
    fn push(&self) -> PyResult<Option<(Vec<f64>, f64, f64)>> {
        Ok(self
            .simulation()?
            .push
            .as_ref()
            .map(|p| (p.force.clone(), p.start, p.duration)))
    }

    /// The scenario as its file says it (a dict, as `summary.json`'s `spec`).
    #[getter]
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(&self.scenario.spec).map_err(errors::run)?;
        to_python(py, &v)
    }

    /// A copy with `simulation.duration` = `duration` (s), checked again.
    fn with_duration(&self, duration: f64) -> PyResult<Self> {
        let s = self.scenario.with_duration(duration).map_err(|e| match e {
            ScenarioError::DurationBeforeSettle { .. } => errors::value(e.to_string()),
            e => errors::spec(e),
        })?;
        Ok(PyScenario { scenario: s })
    }

    /// A copy with a push on the tool (`[simulation.push]`): `force` (N, world frame),
    /// from `start` for `duration` (s), checked again.
    fn with_push(&self, force: Vec<f64>, start: f64, duration: f64) -> PyResult<Self> {
        let push = PushSettings {
            force,
            start,
            duration,
        };
        let s = self
            .scenario
            .edited(|spec| {
                if let Some(sim) = spec.simulation.as_mut() {
                    sim.push = Some(push);
                }
            })
            .map_err(errors::spec)?;
        Ok(PyScenario { scenario: s })
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, source={:?})",
            self.scenario.name(),
            self.scenario.source
        )
    }
}
