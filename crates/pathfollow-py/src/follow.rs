//! What `pathfollow.Controller` drives: one interface over the library's followers for
//! the user's loop (`pathfollow::embed`'s torque and kinematic followers) and the timed
//! operational-space tracker (`pathfollow::control::osc`, the comparison of the push
//! tests) and the path follower of the CPM-like arm (S1–S3), so that the Python class and
//! the MuJoCo loop treat them alike.

use pyo3::prelude::*;

use pathfollow::embed::{KinematicFollower, Status, StepError, TorqueFollower};
use pathfollow::sim::{Controller as SimController, Measurement};

use crate::arrays::array1;
use crate::errors;

/// A controller in the user's loop.
pub trait Follow: Send + Sync {
    /// N.
    fn dof(&self) -> usize;
    /// m.
    fn inputs(&self) -> usize;
    /// "torque", "kinematic" or "tracker".
    fn kind(&self) -> &'static str;
    /// The channels' names (as `timeseries.csv` names them).
    fn channels(&self) -> Vec<String>;
    /// The last step's channel values.
    fn report(&self, out: &mut [f64]);
    /// Starts the run at (q, q̇).
    fn initialize(&mut self, q: &[f64], qd: &[f64]) -> PyResult<()>;
    /// One step: u written, the status returned.
    fn step(&mut self, t: f64, q: &[f64], qd: &[f64], u: &mut [f64]) -> PyResult<Status>;
    /// The last step's status.
    fn status(&self) -> Option<Status>;
    /// At rest at the end of the run.
    fn finished(&self) -> bool;
    /// The last step's distance to the path (m) (the tracking error for the tracker).
    fn cross_track(&self) -> f64;
    /// Arclength travelled (m).
    fn travelled(&self) -> f64;
    /// Arclength to go (m).
    fn remaining(&self) -> f64;
    /// A feed-rate override in [0, 1].
    fn set_speed_override(&mut self, scale: f64) -> PyResult<()>;
}

/// A StepError as the Python exception a user expects.
pub fn step_error(e: StepError, u: &[f64]) -> PyErr {
    match e {
        StepError::WrongLength { .. } | StepError::NotFinite { .. } | StepError::TimeNotIncreasing { .. } => {
            errors::value(e.to_string())
        }
        StepError::Singular { .. } => {
            let err = errors::raise("SingularConfiguration", e.to_string());
            // The damped least-squares command, to apply or not.
            Python::attach(|py| {
                let _ = err.value(py).setattr("command", array1(py, u));
            });
            err
        }
        e => errors::raise("StepError", e.to_string()),
    }
}

macro_rules! embedded {
    ($ty:ty, $kind:literal) => {
        impl Follow for $ty {
            fn dof(&self) -> usize {
                <$ty>::dof(self)
            }
            fn inputs(&self) -> usize {
                <$ty>::inputs(self)
            }
            fn kind(&self) -> &'static str {
                $kind
            }
            fn channels(&self) -> Vec<String> {
                self.controller().channels()
            }
            fn report(&self, out: &mut [f64]) {
                self.controller().report(out)
            }
            fn initialize(&mut self, q: &[f64], qd: &[f64]) -> PyResult<()> {
                <$ty>::initialize(self, q, qd).map_err(|e| step_error(e, &[]))
            }
            fn step(&mut self, t: f64, q: &[f64], qd: &[f64], u: &mut [f64]) -> PyResult<Status> {
                <$ty>::step(self, t, q, qd, u).map_err(|e| step_error(e, u))
            }
            fn status(&self) -> Option<Status> {
                <$ty>::status(self)
            }
            fn finished(&self) -> bool {
                self.is_finished()
            }
            fn cross_track(&self) -> f64 {
                <$ty>::cross_track(self)
            }
            fn travelled(&self) -> f64 {
                <$ty>::travelled(self)
            }
            fn remaining(&self) -> f64 {
                <$ty>::remaining(self)
            }
            fn set_speed_override(&mut self, scale: f64) -> PyResult<()> {
                <$ty>::set_speed_override(self, scale);
                Ok(())
            }
        }
    };
}

embedded!(TorqueFollower<2>, "torque");
embedded!(TorqueFollower<3>, "torque");
embedded!(KinematicFollower<3>, "kinematic");

/// How a [`Driven`] controller's distance to the path is read from its channels.
#[derive(Debug, Clone, Copy)]
pub enum Reading {
    /// A path follower: its `distance` channel (‖ξ1‖) and its `eta1`.
    PathFollower { distance: usize, eta1: usize },
    /// The timed operational-space tracker: ‖e‖ of its channels e0..e2 and s_ref (at 9).
    Tracker,
}

/// A library controller driven through its simulator interface (`pathfollow::sim::
/// Controller`) for the models and controllers `pathfollow::embed` does not cover: the
/// path follower of the CPM-like arm (S1–S3) and the timed operational-space tracker
/// (`Panda-osc`). The time, q and q̇ are checked as the embedded followers check them;
/// the status is "approaching" beyond `on_path` from the path, else "on path".
pub struct Driven<C> {
    pub inner: C,
    pub kind: &'static str,
    pub reading: Reading,
    pub meas: Measurement,
    pub n: usize,
    pub m: usize,
    pub on_path: f64,
    pub clock: Option<f64>,
    pub previous: Option<f64>,
    pub status: Option<Status>,
    pub distance: f64,
    pub start: Option<f64>,
    pub along: f64,
    pub report: Vec<f64>,
}

impl<C: SimController> Driven<C> {
    /// `inner` with `n` joints and `m` inputs.
    pub fn new(inner: C, kind: &'static str, reading: Reading, n: usize, m: usize, on_path: f64) -> Self {
        let width = inner.channels().len();
        Driven {
            inner,
            kind,
            reading,
            meas: Measurement::zeros(n),
            n,
            m,
            on_path,
            clock: None,
            previous: None,
            status: None,
            distance: 0.0,
            start: None,
            along: 0.0,
            report: vec![0.0; width],
        }
    }
}

impl<C: SimController + Send + Sync> Follow for Driven<C> {
    fn dof(&self) -> usize {
        self.n
    }
    fn inputs(&self) -> usize {
        self.m
    }
    fn kind(&self) -> &'static str {
        self.kind
    }
    fn channels(&self) -> Vec<String> {
        self.inner.channels()
    }
    fn report(&self, out: &mut [f64]) {
        self.inner.report(out)
    }
    fn initialize(&mut self, _q: &[f64], _qd: &[f64]) -> PyResult<()> {
        self.clock = None;
        self.previous = None;
        self.status = None;
        self.start = None;
        Ok(())
    }
    fn step(&mut self, t: f64, q: &[f64], qd: &[f64], u: &mut [f64]) -> PyResult<Status> {
        if let Some(p) = self.previous
            && t <= p
        {
            return Err(errors::value(format!(
                "time does not increase: t = {t} s after {p} s"
            )));
        }
        let t0 = *self.clock.get_or_insert(t);
        self.previous = Some(t);
        self.meas.t = t - t0;
        self.meas.q.as_mut_slice().copy_from_slice(q);
        self.meas.qdot.as_mut_slice().copy_from_slice(qd);
        self.inner
            .step(t - t0, &self.meas, u)
            .map_err(|e| errors::raise("StepError", e.to_string()))?;
        self.inner.report(&mut self.report);
        let (distance, position) = match self.reading {
            Reading::PathFollower { distance, eta1 } => (self.report[distance], self.report[eta1]),
            Reading::Tracker => (
                self.report[..3].iter().map(|e| e * e).sum::<f64>().sqrt(),
                self.report[9],
            ),
        };
        self.distance = distance;
        self.along = position - *self.start.get_or_insert(position);
        let status = if distance > self.on_path {
            Status::Approaching
        } else {
            Status::OnPath
        };
        self.status = Some(status);
        Ok(status)
    }
    fn status(&self) -> Option<Status> {
        self.status
    }
    fn finished(&self) -> bool {
        false
    }
    fn cross_track(&self) -> f64 {
        self.distance
    }
    fn travelled(&self) -> f64 {
        self.along
    }
    fn remaining(&self) -> f64 {
        f64::INFINITY
    }
    fn set_speed_override(&mut self, _scale: f64) -> PyResult<()> {
        Err(errors::value(format!(
            "a {} controller driven through the simulator interface takes no speed override",
            self.kind
        )))
    }
}
