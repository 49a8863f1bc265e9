//! `pathfollow.Arm`: a URDF arm's model as the controller sees it — M(q), the bias
//! C(q, q̇)q̇ + G(q), G(q), A(q), the tool point h(q), its world-aligned Jacobian J(q) and
//! J̇q̇ of (2.2)–(2.4) — for witnesses against MuJoCo and Pinocchio, and for users' own
//! analyses.

use std::collections::BTreeMap;

use nalgebra::DVector;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

use pathfollow::system::rigid::spatial::Vec3;
use pathfollow::system::urdf::{ShippedUrdf, UrdfArm, UrdfOptions, load_urdf_file, load_urdf_str};
use pathfollow::system::{ArmModel, DynamicsTerms, KinematicsTerms, MechanicalModel};

use crate::arrays::{arg1, array1, matrix, vector};
use crate::errors;

/// A URDF arm's model (ideal torque inputs at every joint).
#[pyclass(name = "Arm", module = "pathfollow._native")]
pub struct PyArm {
    pub arm: UrdfArm,
    ws: <ArmModel as MechanicalModel>::Workspace,
    dynamics: DynamicsTerms,
    kinematics: KinematicsTerms,
}

/// A ModelError if a result overflowed (finite q, q̇ of absurd size).
fn finite(what: &str, v: &[f64]) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(errors::model(format!(
            "{what}[{i}] = {} is not finite: q or q̇ too large for the model",
            v[i]
        ))),
        None => Ok(()),
    }
}

/// The URDF text of a shipped robot ("panda", "ur5", "kinova").
pub fn shipped(name: &str) -> PyResult<ShippedUrdf> {
    serde_json::from_value(serde_json::Value::String(name.to_string())).map_err(|_| {
        errors::value(format!(
            "no shipped robot `{name}`: the shipped URDFs are panda, ur5, kinova"
        ))
    })
}

impl PyArm {
    /// The model of `urdf` (a shipped robot's name, a URDF file, or URDF text).
    pub fn load(
        urdf: &str,
        tip_link: Option<String>,
        tip_offset: [f64; 3],
        locked: BTreeMap<String, f64>,
        gravity: f64,
    ) -> PyResult<UrdfArm> {
        if !(gravity.is_finite() && gravity >= 0.0) {
            return Err(errors::value(format!(
                "gravity = {gravity}: give its magnitude g ≥ 0 (m/s², pointing along −z)"
            )));
        }
        if let Some((i, x)) = tip_offset.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(errors::value(format!("tip_offset[{i}] = {x} is not finite")));
        }
        let options = UrdfOptions {
            output_link: tip_link,
            offset: Vec3::new(tip_offset[0], tip_offset[1], tip_offset[2]),
            locked: locked.into_iter().collect(),
            gravity: Vec3::new(0.0, 0.0, -gravity),
            ..UrdfOptions::default()
        };
        let result = if urdf.trim_start().starts_with('<') {
            load_urdf_str(urdf, &options)
        } else if let Ok(s) = shipped(urdf) {
            load_urdf_str(s.text(), &options)
        } else {
            let file = std::path::Path::new(urdf);
            if !file.exists() {
                return Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!(
                    "{urdf}: no such URDF file, and not a shipped robot (panda, ur5, kinova)"
                )));
            }
            load_urdf_file(file, &options)
        };
        result.map_err(errors::urdf)
    }

    fn wrap(arm: UrdfArm) -> Self {
        let (n, m, p) = (arm.model.dof(), arm.model.input_dim(), arm.model.output_dim());
        PyArm {
            ws: arm.model.workspace(),
            dynamics: DynamicsTerms::zeros(n, m),
            kinematics: KinematicsTerms::zeros(p, n),
            arm,
        }
    }

    fn n(&self) -> usize {
        self.arm.model.dof()
    }

    fn state(&self, q: &Bound<'_, PyAny>, qd: Option<&Bound<'_, PyAny>>) -> PyResult<(Vec<f64>, Vec<f64>)> {
        let q = vector("q", &arg1("q", q)?, self.n())?;
        let qd = match qd {
            Some(v) => vector("qd", &arg1("qd", v)?, self.n())?,
            None => vec![0.0; self.n()],
        };
        Ok((q, qd))
    }

    fn dynamics_at(&mut self, q: &[f64], qd: &[f64]) -> PyResult<()> {
        self.arm
            .model
            .dynamics_terms(&mut self.ws, q, qd, &mut self.dynamics)
            .map_err(errors::model)
    }

    fn kinematics_at(&mut self, q: &[f64], qd: &[f64]) -> PyResult<()> {
        self.arm
            .model
            .kinematics_terms(&mut self.ws, q, qd, &mut self.kinematics)
            .map_err(errors::model)
    }
}

#[pymethods]
impl PyArm {
    /// The model of `urdf` — a shipped robot ("panda", "ur5", "kinova"), a URDF file, or
    /// URDF text — with the tool point on `tip_link` at `tip_offset` (link frame, m),
    /// `locked` joints fixed at their values, gravity g along −z (m/s²).
    #[new]
    #[pyo3(signature = (urdf, *, tip_link=None, tip_offset=[0.0, 0.0, 0.0], locked=BTreeMap::new(), gravity=pathfollow::system::params::STANDARD_GRAVITY))]
    fn new(
        urdf: &str,
        tip_link: Option<String>,
        tip_offset: [f64; 3],
        locked: BTreeMap<String, f64>,
        gravity: f64,
    ) -> PyResult<Self> {
        Ok(Self::wrap(Self::load(
            urdf, tip_link, tip_offset, locked, gravity,
        )?))
    }

    /// N, the joints of the model.
    #[getter]
    fn dof(&self) -> usize {
        self.n()
    }

    /// The moving joints' URDF names, in the model's order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.arm.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Position limits (lower, upper), rad or m (±inf where none).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let l = self.arm.model.limits();
        (array1(py, &l.q_min), array1(py, &l.q_max))
    }

    /// Velocity limits from the URDF (rad/s or m/s; inf where none).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.arm.joints.iter().map(|j| j.velocity).collect();
        array1(py, &v)
    }

    /// Input bounds (u_min, u_max): the URDF's effort limits.
    #[getter]
    fn input_limits<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let l = self.arm.model.limits();
        (array1(py, &l.u_min), array1(py, &l.u_max))
    }

    /// M(q) (N × N) of (2.2).
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (q, qd) = self.state(q, None)?;
        self.dynamics_at(&q, &qd)?;
        finite("M(q)", self.dynamics.mass.as_slice())?;
        matrix(py, &self.dynamics.mass)
    }

    /// The bias C(q, q̇)q̇ + G(q) (N) of (2.2): what the inputs must supply at q̈ = 0.
    fn bias<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = self.state(q, Some(qd))?;
        self.dynamics_at(&q, &qd)?;
        finite("the bias", self.dynamics.bias.as_slice())?;
        Ok(array1(py, self.dynamics.bias.as_slice()))
    }

    /// G(q) (N), the gravity torques.
    fn gravity_torques<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, _) = self.state(q, None)?;
        let mut g = DVector::zeros(self.n());
        self.arm
            .model
            .gravity(&mut self.ws, &q, &mut g)
            .map_err(errors::model)?;
        Ok(array1(py, g.as_slice()))
    }

    /// The tool point h(q) in the world (3).
    fn tool_position<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = self.state(q, None)?;
        self.kinematics_at(&q, &qd)?;
        Ok(array1(py, self.kinematics.y.as_slice()))
    }

    /// J(q) = ∂h/∂q (3 × N), world-aligned, of (2.4).
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (q, qd) = self.state(q, None)?;
        self.kinematics_at(&q, &qd)?;
        matrix(py, &self.kinematics.jacobian)
    }

    /// J̇(q, q̇)q̇ (3): the tool point's acceleration at q̈ = 0, of (2.4).
    fn jdot_qdot<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'_, PyAny>,
        qd: &Bound<'_, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qd) = self.state(q, Some(qd))?;
        self.kinematics_at(&q, &qd)?;
        finite("J̇q̇", self.kinematics.jdot_qdot.as_slice())?;
        Ok(array1(py, self.kinematics.jdot_qdot.as_slice()))
    }

    /// What the loader took on trust (limits of 0 read as unbounded, …).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.arm.warnings.clone()
    }

    fn __repr__(&self) -> String {
        format!("Arm({:?}, {} joints)", self.arm.name, self.n())
    }
}

/// The URDF text of a shipped robot: "panda", "ur5" or "kinova" (what the built-ins use).
#[pyfunction]
pub fn robot_urdf(name: &str) -> PyResult<&'static str> {
    Ok(shipped(name)?.text())
}
