//! `pathfollow.Controller`: the path follower in the user's own loop
//! (`pathfollow::embed`): `step(t, q, qd) -> u` every control period, with the status,
//! the distance to the path and the controller's channels (η, ξ, Algorithm 1, …) for
//! logging. Joint torques from the torque follower (Figure 4.1: decoupling (4.16), the
//! speed PI (3.17), the robust law (3.20), the redundancy resolution (4.17)–(4.19)), or
//! joint velocities / streamed positions from the kinematic follower.
//!
//! A step copies q and q̇ into buffers made once and writes u into `out` when given, so
//! that the cost over the Rust step is the call and the argument checks.

use std::collections::BTreeMap;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

use pathfollow::control::osc::OperationalSpaceTracker;
use pathfollow::control::{ControllerSettings, PathFollower};
use pathfollow::embed::{
    BuildError, Finish, Interface, KinematicFollower, Options, Status, StatusOptions, TorqueFollower,
};
use pathfollow::path::file::{AnyPath, LoadedPath, PathByDimension, PathVisitor};
use pathfollow::scenario::Scenario;
use pathfollow::scenario::built::{ControllerChoice, Robot, SimPath};
use pathfollow::sim::Controller as SimController;
use pathfollow::system::{CpmArm, EulerLagrange, MechanicalModel};

use crate::arm::PyArm;
use crate::arrays::{any_vector, arg1, arg2, array1, array2, check_out, read_vector, rows};
use crate::errors;
use crate::follow::{Driven, Follow, Reading};
use crate::path::PyPath;
use crate::scenario::PyScenario;

/// What `replay` returns: the commands (k × m) and the step times (k).
type Replayed<'py> = (Bound<'py, numpy::PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// A path follower for the user's loop.
#[pyclass(name = "Controller", module = "pathfollow._native")]
pub struct PyController {
    inner: Box<dyn Follow>,
    q: Vec<f64>,
    qd: Vec<f64>,
    u: Vec<f64>,
    channel_names: Vec<String>,
    joint_names: Vec<String>,
}

fn build_error(e: BuildError) -> PyErr {
    match e {
        BuildError::Urdf(e) => errors::urdf(e),
        BuildError::PathSpec { .. } | BuildError::PathDimension { .. } => errors::path(e),
        BuildError::InvalidOption { .. } => errors::value(e.to_string()),
        e => errors::spec(e),
    }
}

/// The timed operational-space tracker of a scenario (`[controller] kind =
/// "operational_space"`).
fn tracker(s: &Scenario, on_path: f64) -> PyResult<Box<dyn Follow>> {
    let sim = s.simulation().map_err(errors::spec)?;
    let (ControllerChoice::OperationalSpace(settings), Robot::Urdf(arm), SimPath::Frame(loaded)) =
        (&sim.controller, &sim.robot, &sim.path)
    else {
        return Err(errors::spec("the tracker runs a URDF arm on a framed path"));
    };
    let PathByDimension::P3(path) = &loaded.path else {
        return Err(errors::path("a URDF arm's tool point follows a path in R^3"));
    };
    let inner =
        OperationalSpaceTracker::new(arm.model.clone(), path.clone(), settings).map_err(errors::spec)?;
    let (n, m) = (arm.model.dof(), arm.model.input_dim());
    Ok(Box::new(Driven::new(
        inner,
        "tracker",
        Reading::Tracker,
        n,
        m,
        on_path,
    )))
}

/// The path follower of the CPM-like arm of a scenario (S1–S3), on the path's frame.
fn cpm_follower(s: &Scenario, on_path: f64) -> PyResult<Box<dyn Follow>> {
    struct Build<'a> {
        arm: &'a CpmArm,
        settings: &'a ControllerSettings,
        on_path: f64,
    }
    impl PathVisitor for Build<'_> {
        type Output = PyResult<Box<dyn Follow>>;
        fn visit<const P: usize>(self, path: &AnyPath<P>) -> Self::Output {
            let (n, m) = (self.arm.dof(), self.arm.input_dim());
            let inner = PathFollower::new(
                EulerLagrange::new(self.arm.clone()),
                path.clone(),
                self.settings,
                self.arm.limits(),
                n,
            )
            .map_err(errors::spec)?;
            let names = inner.channels();
            let find = |name: &str| names.iter().position(|c| c == name);
            let (Some(distance), Some(eta1)) = (find("distance"), find("eta1")) else {
                return Err(errors::run("the path follower logs no distance or eta1 channel"));
            };
            Ok(Box::new(Driven::new(
                inner,
                "torque",
                Reading::PathFollower { distance, eta1 },
                n,
                m,
                self.on_path,
            )))
        }
    }
    let sim = s.simulation().map_err(errors::spec)?;
    let (ControllerChoice::PathFollowing(settings), Robot::Cpm(arm), SimPath::Frame(loaded)) =
        (&sim.controller, &sim.robot, &sim.path)
    else {
        return Err(errors::spec("the CPM's follower runs on a framed path"));
    };
    loaded.path.visit(Build {
        arm,
        settings,
        on_path,
    })
}

fn status_options(on_path: f64, finish: Option<(&str, f64)>) -> PyResult<StatusOptions> {
    let mut s = StatusOptions {
        on_path,
        ..StatusOptions::default()
    };
    s.finish = match finish {
        None => Finish::PathEnd,
        Some(("distance", d)) => Finish::Distance(d),
        Some(("laps", n)) => Finish::Laps(n),
        Some((other, _)) => {
            return Err(errors::value(format!(
                "finish = ({other:?}, …): expected (\"distance\", metres) or (\"laps\", count)"
            )));
        }
    };
    Ok(s)
}

impl PyController {
    fn wrap(inner: Box<dyn Follow>, joint_names: Vec<String>) -> Self {
        let (n, m, channel_names) = (inner.dof(), inner.inputs(), inner.channels());
        PyController {
            inner,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            u: vec![0.0; m],
            channel_names,
            joint_names,
        }
    }
}

#[pymethods]
impl PyController {
    /// The controller of a scenario (a `Scenario`, a built-in name or a scenario file):
    /// its robot, path and controller settings; its plant and simulation tables are not
    /// used. `on_path` (m) is the distance beyond which the status is "approaching";
    /// `finish` ends the run: None (the end of an open path), ("distance", metres) or
    /// ("laps", count).
    #[new]
    #[pyo3(signature = (scenario, *, on_path=1e-3, finish=None))]
    fn new(scenario: &Bound<'_, PyAny>, on_path: f64, finish: Option<(String, f64)>) -> PyResult<Self> {
        let (owned, _) = PyScenario::of(scenario)?;
        let s = &owned;
        let status = status_options(on_path, finish.as_ref().map(|(k, v)| (k.as_str(), *v)))?;
        let sim = s.simulation().map_err(errors::spec)?;
        let joint_names = sim.robot.joint_names();
        let dimension = sim.path.loaded().map(|p| p.path.dimension());
        let inner: Box<dyn Follow> = match (&sim.controller, dimension) {
            (ControllerChoice::VelocityFollowing(_), _) => {
                Box::new(KinematicFollower::<3>::from_scenario(s, &status).map_err(build_error)?)
            }
            (ControllerChoice::OperationalSpace(_), _) => tracker(s, on_path)?,
            (ControllerChoice::PathFollowing(_), _) if matches!(sim.robot, Robot::Cpm(_)) => {
                cpm_follower(s, on_path)?
            }
            (_, Some(2)) => Box::new(TorqueFollower::<2>::from_scenario(s, &status).map_err(build_error)?),
            (_, Some(3)) => Box::new(TorqueFollower::<3>::from_scenario(s, &status).map_err(build_error)?),
            _ => {
                return Err(errors::spec(format!(
                    "{}: a Controller runs a fixed-base arm on a path in R² or R³",
                    s.name()
                )));
            }
        };
        Ok(Self::wrap(inner, joint_names))
    }

    /// The controller of a URDF arm (an `Arm`, or `urdf` as `Arm` takes it with
    /// `tip_link`, `tip_offset`, `locked`, `gravity`) on `path`, every gain defaulted
    /// (`pathfollow::embed::Options`):
    ///
    /// * `kind` "torque" (joint torques; gains `speed_pole`, `transversal_pole`, `rho`,
    ///   `mu`, `internal_damping`) or "velocity" / "position" (joint velocities or
    ///   position setpoints streamed every `period` s; gains `velocity_pole`,
    ///   `bias_speed`);
    /// * `speed` (m/s) after a smooth start over `rise_time` (s);
    /// * `preferred_ranges`: {joint name: (min, max)} for the bias (4.18);
    /// * `on_path`, `finish`: as for the constructor.
    #[staticmethod]
    #[pyo3(signature = (urdf, path, *, kind="torque", tip_link=None, tip_offset=[0.0, 0.0, 0.0], locked=BTreeMap::new(),
        gravity=pathfollow::system::params::STANDARD_GRAVITY, speed=None, rise_time=None, preferred_ranges=BTreeMap::new(),
        speed_pole=None, transversal_pole=None, rho=None, mu=None, internal_damping=None,
        velocity_pole=None, bias_speed=None, period=None, on_path=1e-3, finish=None))]
    #[allow(clippy::too_many_arguments)]
    fn for_urdf(
        urdf: &Bound<'_, PyAny>,
        path: &PyPath,
        kind: &str,
        tip_link: Option<String>,
        tip_offset: [f64; 3],
        locked: BTreeMap<String, f64>,
        gravity: f64,
        speed: Option<f64>,
        rise_time: Option<f64>,
        preferred_ranges: BTreeMap<String, (f64, f64)>,
        speed_pole: Option<f64>,
        transversal_pole: Option<f64>,
        rho: Option<f64>,
        mu: Option<f64>,
        internal_damping: Option<f64>,
        velocity_pole: Option<f64>,
        bias_speed: Option<f64>,
        period: Option<f64>,
        on_path: f64,
        finish: Option<(String, f64)>,
    ) -> PyResult<Self> {
        let arm = if let Ok(a) = urdf.cast::<PyArm>() {
            a.borrow().arm.clone()
        } else if let Ok(text) = urdf.extract::<String>() {
            PyArm::load(&text, tip_link, tip_offset, locked, gravity)?
        } else {
            return Err(errors::type_error(
                "urdf: give an Arm, a shipped robot's name, a URDF file or URDF text",
            ));
        };
        let mut o = Options {
            status: status_options(on_path, finish.as_ref().map(|(k, v)| (k.as_str(), *v)))?,
            ..Options::default()
        };
        let set = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        set(&mut o.speed, speed);
        set(&mut o.rise_time, rise_time);
        set(&mut o.torque.speed_pole, speed_pole);
        set(&mut o.torque.transversal_pole, transversal_pole);
        set(&mut o.torque.rho, rho);
        set(&mut o.torque.mu, mu);
        set(&mut o.torque.internal_damping, internal_damping);
        set(&mut o.velocity.transversal_pole, velocity_pole);
        set(&mut o.velocity.bias_speed, bias_speed);
        for (name, (lo, hi)) in &preferred_ranges {
            let Some(j) = arm.joint_index(name) else {
                return Err(errors::value(format!(
                    "preferred_ranges: no joint `{name}` (the joints: {})",
                    arm.joints
                        .iter()
                        .map(|j| j.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            };
            o.preferred_ranges.push((j, *lo, *hi));
        }
        let loaded: &LoadedPath = &path.loaded;
        let joint_names = arm.joints.iter().map(|j| j.name.clone()).collect();
        let inner: Box<dyn Follow> = match kind {
            "torque" => match loaded.path.dimension() {
                3 => Box::new(TorqueFollower::<3>::new(&arm, loaded, &o).map_err(build_error)?),
                d => {
                    return Err(errors::path(format!(
                        "the path is in R^{d}; a URDF arm's tool point follows a path in R^3"
                    )));
                }
            },
            "velocity" | "position" => {
                o.velocity.interface = if kind == "velocity" {
                    Interface::Velocity
                } else {
                    Interface::Position {
                        period: period.ok_or_else(|| {
                            errors::value("kind = \"position\" needs the streaming period (s)")
                        })?,
                    }
                };
                Box::new(KinematicFollower::<3>::new(&arm, loaded, &o).map_err(build_error)?)
            }
            other => {
                return Err(errors::value(format!(
                    "kind = {other:?}: expected \"torque\", \"velocity\" or \"position\""
                )));
            }
        };
        Ok(Self::wrap(inner, joint_names))
    }

    /// Starts (or restarts) the run at the measured (q, q̇): the global search for the
    /// tool's place on the path, so that the first step is as fast as the others.
    fn initialize(&mut self, q: &Bound<'_, PyAny>, qd: &Bound<'_, PyAny>) -> PyResult<()> {
        let (q, qd) = (arg1("q", q)?, arg1("qd", qd)?);
        read_vector("q", &q, self.q.len(), &mut self.q)?;
        read_vector("qd", &qd, self.qd.len(), &mut self.qd)?;
        self.inner.initialize(&self.q, &self.qd)
    }

    /// One control step at time `t` (s, increasing) with the measured joint positions
    /// `q` and velocities `qd` (N each, in `joint_names` order): the command u (torques,
    /// velocities or position setpoints), written into `out` when given (a float64 array
    /// of length `inputs`, returned). The step's status is `status` after it.
    ///
    /// Raises ValueError for wrong lengths, NaN or a time that does not increase (before
    /// anything is computed); `SingularConfiguration` (with the damped command in its
    /// `command`) at a singular configuration; `StepError` if the model or path failed.
    #[pyo3(signature = (t, q, qd, out=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<Bound<'py, PyArray1<f64>>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = (arg1("q", q)?, arg1("qd", qd)?);
        if !t.is_finite() {
            return Err(errors::value(format!("t = {t} is not finite")));
        }
        read_vector("q", &q, self.q.len(), &mut self.q)?;
        read_vector("qd", &qd, self.qd.len(), &mut self.qd)?;
        if let Some(out) = &out {
            check_out(out, self.u.len())?;
        }
        self.inner.step(t, &self.q, &self.qd, &mut self.u)?;
        match out {
            Some(out) => {
                // Checked contiguous and of the right length above.
                let mut w = out.readwrite();
                if let Ok(slice) = w.as_slice_mut() {
                    slice.copy_from_slice(&self.u);
                }
                drop(w);
                Ok(out)
            }
            None => Ok(array1(py, &self.u)),
        }
    }

    /// Steps the controller through recorded measurements in Rust — `t` (k), `q`, `qd`
    /// (k × N) — as `step` would be called with them one by one: returns the commands
    /// (k × m) and each step's compute time (s, by the monotonic clock around the Rust
    /// step alone). For replaying a log offline, and for measuring what a call from
    /// Python costs beyond the step itself (`benches/step_overhead.py`).
    fn replay<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Replayed<'py>> {
        let t = any_vector("t", &arg1("t", t)?)?;
        let n = self.q.len();
        let q = rows("q", &arg2("q", q)?, Some(n))?;
        let qd = rows("qd", &arg2("qd", qd)?, Some(n))?;
        if q.len() != t.len() || qd.len() != t.len() {
            return Err(errors::value(format!(
                "t has {} entries, q {} rows and qd {}: they must agree",
                t.len(),
                q.len(),
                qd.len()
            )));
        }
        let m = self.u.len();
        let mut commands = Vec::with_capacity(t.len() * m);
        let mut seconds = Vec::with_capacity(t.len());
        for (k, &tk) in t.iter().enumerate() {
            let start = std::time::Instant::now();
            self.inner.step(tk, &q[k], &qd[k], &mut self.u)?;
            seconds.push(start.elapsed().as_secs_f64());
            commands.extend_from_slice(&self.u);
        }
        Ok((array2(py, commands, t.len(), m)?, array1(py, &seconds)))
    }

    /// The last step's status: "approaching", "on path", "slowed by a singularity",
    /// "saturated" or "finished" (None before the first step).
    #[getter]
    fn status(&self) -> Option<&'static str> {
        self.inner.status().map(Status::name)
    }

    /// Whether the tool has come to rest at the end of the run.
    #[getter]
    fn finished(&self) -> bool {
        self.inner.finished()
    }

    /// The last step's distance to the path (m), ‖ξ1‖ of (4.9).
    #[getter]
    fn cross_track(&self) -> f64 {
        self.inner.cross_track()
    }

    /// The arclength travelled since the first step (m).
    #[getter]
    fn travelled(&self) -> f64 {
        self.inner.travelled()
    }

    /// The arclength still to go to the end of the run (m; inf on a closed path with no
    /// finish).
    #[getter]
    fn remaining(&self) -> f64 {
        self.inner.remaining()
    }

    /// Scales the speed reference by `scale` ∈ [0, 1] (a feed-rate override).
    fn set_speed_override(&mut self, scale: f64) -> PyResult<()> {
        if !(0.0..=1.0).contains(&scale) {
            return Err(errors::value(format!("scale = {scale}: must be in [0, 1]")));
        }
        self.inner.set_speed_override(scale)
    }

    /// N, the joints.
    #[getter]
    fn dof(&self) -> usize {
        self.q.len()
    }

    /// m, the inputs.
    #[getter]
    fn inputs(&self) -> usize {
        self.u.len()
    }

    /// The joints' names, in the order of q.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.joint_names.clone()
    }

    /// "torque", "kinematic" (velocity or position setpoints) or "tracker" (the timed
    /// operational-space tracker of a scenario such as `Panda-osc`).
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    /// The names of the controller's channels (the columns `pathfollow run` writes after
    /// the inputs: eta1, eta2, xi…, the projection, the margins, …).
    #[getter]
    fn channels(&self) -> Vec<String> {
        self.channel_names.clone()
    }

    /// The last step's channel values, in `channels` order (into `out` when given).
    #[pyo3(signature = (out=None))]
    fn report<'py>(
        &self,
        py: Python<'py>,
        out: Option<Bound<'py, PyArray1<f64>>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let out = match out {
            Some(o) => {
                check_out(&o, self.channel_names.len())?;
                o
            }
            None => PyArray1::zeros(py, self.channel_names.len(), false),
        };
        {
            let mut w = out.readwrite();
            if let Ok(slice) = w.as_slice_mut() {
                self.inner.report(slice);
            }
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller({}, {} joints, {} inputs)",
            self.kind(),
            self.dof(),
            self.inputs()
        )
    }
}
