//! `sweep(...)`: the Monte Carlo sweep of `pathfollow sweep` (`pathfollow_sweep`), from
//! Python: the same samples, seeds, criterion and files, so that `table.csv` and
//! `sweep_summary.json` are byte-identical to the command line's for the same arguments.
//! Ctrl-C stops it at the next finished sample (KeyboardInterrupt); a rerun into the same
//! folder resumes.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use pyo3::prelude::*;
use pyo3::types::PyDict;

use pathfollow_sweep::{SampleRecord, SweepError, SweepSettings, summarize};

use crate::errors;
use crate::json::to_python;
use crate::scenario::PyScenario;

pub(crate) fn sweep_error(e: SweepError) -> PyErr {
    match e {
        SweepError::NoSamples
        | SweepError::TooManySamples { .. }
        | SweepError::BadCriterion
        | SweepError::BadRange { .. }
        | SweepError::BadPole { .. }
        | SweepError::BadGrid(_) => errors::value(e.to_string()),
        SweepError::Io { .. } | SweepError::Append(_) | SweepError::Write { .. } => errors::run(e),
        e => errors::spec(e),
    }
}

/// The records as columns: index, seed, success, error (None or the message) and one
/// array per measure (NaN where a sample has none).
fn columns<'py>(py: Python<'py>, records: &[SampleRecord]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("index", records.iter().map(|r| r.index).collect::<Vec<_>>())?;
    d.set_item("seed", records.iter().map(|r| r.seed).collect::<Vec<_>>())?;
    d.set_item("success", records.iter().map(|r| r.success).collect::<Vec<_>>())?;
    d.set_item(
        "error",
        records.iter().map(|r| r.error.clone()).collect::<Vec<_>>(),
    )?;
    let mut names: Vec<&String> = records.iter().flat_map(|r| r.values.keys()).collect();
    names.sort();
    names.dedup();
    for name in names {
        let v: Vec<f64> = records
            .iter()
            .map(|r| r.values.get(name).copied().flatten().unwrap_or(f64::NAN))
            .collect();
        d.set_item(name, numpy::PyArray1::from_vec(py, v))?;
    }
    Ok(d)
}

/// The sweep of `pathfollow sweep SCENARIO --samples N …`, checked: what `sweep` runs
/// and a `SweepPlan` holds. The header names the scenario as the caller did.
#[allow(clippy::too_many_arguments)]
fn prepare(
    scenario: &Bound<'_, PyAny>,
    samples: usize,
    seed: u64,
    mass_range: Option<[f64; 2]>,
    motor_range: Option<[f64; 2]>,
    duration: Option<f64>,
    transversal_pole: Option<f64>,
    criterion_rms: f64,
) -> PyResult<pathfollow_sweep::Sweep> {
    let (loaded, arg) = PyScenario::of(scenario)?;
    let mut settings = SweepSettings::new(loaded, arg, samples);
    settings.seed = seed;
    settings.mass_range = mass_range;
    settings.motor_range = motor_range;
    settings.duration = duration;
    settings.transversal_pole = transversal_pole;
    settings.criterion_rms = criterion_rms;
    settings.prepare().map_err(sweep_error)
}

/// Runs the Monte Carlo sweep of `pathfollow sweep SCENARIO --samples N [--seed S]
/// [--mass-range LO,HI] [--motor-range LO,HI] [--duration D] [--criterion-rms R]
/// [--transversal-pole A]` on all
/// cores. With `out`, writes (and resumes) the sweep's folder as the command line does —
/// `sweep.json`, `samples.jsonl`, then `table.csv` and `sweep_summary.json`,
/// byte-identical to its; without, touches no file. `progress(done, total)` is called as
/// samples finish. Returns (records as columns, the summary as `sweep_summary.json`).
#[pyfunction]
#[pyo3(signature = (scenario, samples, *, seed=pathfollow_sweep::DEFAULT_SEED, mass_range=None, motor_range=None,
    duration=None, criterion_rms=pathfollow_sweep::DEFAULT_CRITERION_RMS, out=None, progress=None, transversal_pole=None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    samples: usize,
    seed: u64,
    mass_range: Option<[f64; 2]>,
    motor_range: Option<[f64; 2]>,
    duration: Option<f64>,
    criterion_rms: f64,
    out: Option<PathBuf>,
    progress: Option<Bound<'py, PyAny>>,
    transversal_pole: Option<f64>,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>)> {
    let sweep = prepare(
        scenario,
        samples,
        seed,
        mass_range,
        motor_range,
        duration,
        transversal_pole,
        criterion_rms,
    )?;
    let stop = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let total = sweep.samples();
    // The samples run on rayon's pool with the interpreter released; this thread waits,
    // reports progress and checks for Ctrl-C every 100 ms.
    let (result, interrupted) = std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            let tick = |_: &SampleRecord, _: usize| {
                done.fetch_add(1, Ordering::Relaxed);
            };
            let r = match &out {
                Some(dir) => sweep.run(dir, tick, &stop).map(|r| r.map(|(records, _)| records)),
                None => sweep.run_batch(&(0..total).collect::<Vec<_>>()).map(Some),
            };
            stop.store(true, Ordering::Relaxed);
            r
        });
        let mut interrupted = None;
        let mut reported = usize::MAX;
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(100)));
            if let Err(e) = py.check_signals() {
                stop.store(true, Ordering::Relaxed);
                interrupted = Some(e);
            }
            let now = done.load(Ordering::Relaxed);
            if let Some(cb) = &progress
                && now != reported
            {
                reported = now;
                if let Err(e) = cb.call1((now, total)) {
                    stop.store(true, Ordering::Relaxed);
                    interrupted.get_or_insert(e);
                }
            }
        }
        (worker.join(), interrupted)
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    let records = match result {
        Ok(r) => r.map_err(sweep_error)?,
        Err(_) => return Err(errors::run("the sweep's worker panicked")),
    };
    let Some(records) = records else {
        return Err(errors::run(
            "the sweep stopped before its end; run it again into the same folder to resume",
        ));
    };
    let summary = summarize(sweep.header(), &records);
    let value = serde_json::to_value(&summary).map_err(errors::run)?;
    Ok((columns(py, &records)?, to_python(py, &value)?))
}

/// A sweep prepared for a driver of its own (`pathfollow.sweep` on Ray): the same samples,
/// seeds and files as `sweep`, run in batches the driver schedules. A batch's records
/// depend only on the sweep and the indices, so a retried or duplicated batch cannot
/// change the table.
#[pyclass(name = "SweepPlan", module = "pathfollow._native", frozen)]
pub struct PySweepPlan {
    sweep: pathfollow_sweep::Sweep,
}

fn record_of(line: &str) -> PyResult<SampleRecord> {
    serde_json::from_str(line).map_err(|e| errors::value(format!("not a sample record: {e}")))
}

#[pymethods]
impl PySweepPlan {
    /// The sweep of `pathfollow sweep SCENARIO --samples N …` (as for `sweep`), checked.
    #[new]
    #[pyo3(signature = (scenario, samples, *, seed=pathfollow_sweep::DEFAULT_SEED, mass_range=None, motor_range=None,
        duration=None, criterion_rms=pathfollow_sweep::DEFAULT_CRITERION_RMS, transversal_pole=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: &Bound<'_, PyAny>,
        samples: usize,
        seed: u64,
        mass_range: Option<[f64; 2]>,
        motor_range: Option<[f64; 2]>,
        duration: Option<f64>,
        criterion_rms: f64,
        transversal_pole: Option<f64>,
    ) -> PyResult<Self> {
        Ok(PySweepPlan {
            sweep: prepare(
                scenario,
                samples,
                seed,
                mass_range,
                motor_range,
                duration,
                transversal_pole,
                criterion_rms,
            )?,
        })
    }

    /// N.
    #[getter]
    fn samples(&self) -> usize {
        self.sweep.samples()
    }

    /// What `sweep.json` holds (a dict).
    #[getter]
    fn header<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = serde_json::to_value(self.sweep.header()).map_err(errors::run)?;
        to_python(py, &v)
    }

    /// Starts or resumes the sweep in `dir` (refusing a folder of another sweep): the
    /// indices `samples.jsonl` already holds.
    fn start(&self, dir: PathBuf) -> PyResult<Vec<usize>> {
        let done = pathfollow_sweep::start_or_resume(&dir, self.sweep.header()).map_err(sweep_error)?;
        Ok(done.into_keys().collect())
    }

    /// Runs the samples `indices` (on all cores, the interpreter released): their records
    /// as lines of `samples.jsonl`. Touches no file.
    fn run_batch(&self, py: Python<'_>, indices: Vec<usize>) -> PyResult<Vec<String>> {
        let records = py
            .detach(|| self.sweep.run_batch(&indices))
            .map_err(sweep_error)?;
        records
            .iter()
            .map(|r| pathfollow_sweep::record_line(r).map_err(sweep_error))
            .collect()
    }

    /// Appends records (lines from `run_batch`) to `dir`'s `samples.jsonl`.
    fn append(&self, dir: PathBuf, lines: Vec<String>) -> PyResult<()> {
        let records = lines.iter().map(|l| record_of(l)).collect::<PyResult<Vec<_>>>()?;
        pathfollow_sweep::append_records(&dir, &records).map_err(sweep_error)
    }

    /// Appends a batch's records as one text (its `run_batch` lines joined) to `dir`'s
    /// `samples.jsonl`, unparsed: the Ray driver's path, a copy per record.
    fn append_text(&self, py: Python<'_>, dir: PathBuf, text: &str) -> PyResult<()> {
        py.detach(|| pathfollow_sweep::append_text(&dir, text))
            .map_err(sweep_error)
    }

    /// Writes `table.csv` and `sweep_summary.json` from every record in `dir`'s
    /// `samples.jsonl` (refusing a sweep with samples missing): the bytes `pathfollow
    /// sweep` writes. Returns (records as columns, the summary).
    fn finish<'py>(
        &self,
        py: Python<'py>,
        dir: PathBuf,
    ) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>)> {
        let done = pathfollow_sweep::start_or_resume(&dir, self.sweep.header()).map_err(sweep_error)?;
        let (records, summary) = self
            .sweep
            .write_results(&dir, done.into_values().collect())
            .map_err(sweep_error)?;
        let value = serde_json::to_value(&summary).map_err(errors::run)?;
        Ok((columns(py, &records)?, to_python(py, &value)?))
    }
}
