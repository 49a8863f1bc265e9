//! Monte Carlo sweeps of a scenario's plant uncertainty (`[plant] kind = "ranges"`,
//! SPEC-NOTES §3): N samples, sample i with its plant drawn with a seed made of the
//! sweep's seed S and i, each measured by SPEC-NOTES §5 and judged by a criterion.
//!
//! The library behind `pathfollow sweep`, the Python package and any other driver, so
//! that all of them write byte-identical `table.csv` and `sweep_summary.json` for the
//! same sweep:
//! * [`SweepSettings`] — what is asked (the scenario, N, S, the mass and motor ranges, the
//!   duration, the criterion); [`SweepSettings::prepare`] checks it and gives a [`Sweep`]:
//!   the scenario with its plant ranges, its [`SweepHeader`], and the runs of samples —
//!   [`Sweep::run`] into a directory on all cores, resumable, or [`Sweep::run_batch`] for
//!   a batch of indices, touching no file;
//! * [`engine`] — the scenario-blind part: the seeds, the files of a sweep's directory
//!   (`sweep.json`, `samples.jsonl`, `table.csv`, `sweep_summary.json`), the resume, the
//!   table and the summary ([`write_results`] from any driver's records);
//! * [`grid`] — grid studies: the Cartesian product of scenarios, transversal poles, mass
//!   and motor ranges, each point a sweep in its own folder, with `grid.csv`, a summary
//!   and a success-rate heat map;
//! * [`SweepError`] — every refusal and failure, with the command line's messages.
//!
//! ```no_run
//! use std::sync::atomic::AtomicBool;
//! use pathfollow_sweep::SweepSettings;
//!
//! let s3 = pathfollow::scenario::builtin::find("S3").expect("built in").load()?;
//! let mut settings = SweepSettings::new(s3, "S3", 200);
//! settings.mass_range = Some([0.7, 1.3]);
//! settings.motor_range = Some([0.8, 1.2]);
//! let sweep = settings.prepare()?;
//! // All at once, resumable:
//! let done = sweep.run("out/sweep-S3".as_ref(), |_, _| {}, &AtomicBool::new(false))?;
//! // Or in batches, the records collected by the caller:
//! let mut records = sweep.run_batch(&[0, 1, 2, 3])?;
//! records.extend(sweep.run_batch(&(4..200).collect::<Vec<_>>())?);
//! sweep.write_results("out/sweep-S3-batches".as_ref(), records)?;
//! # let _ = done;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod engine;
mod error;
pub mod grid;
mod settings;

pub use engine::{
    MeasureSummary, SampleRecord, SweepFiles, SweepHeader, SweepSummary, append_records, append_text,
    complete_records, record_line, run_sweep, sample_seed, start_or_resume, summarize, table_csv,
    write_results,
};
pub use error::SweepError;
pub use grid::{GridPoint, GridSettings, GridSummary, start_grid, write_grid};
pub use settings::{DEFAULT_CRITERION_RMS, DEFAULT_SEED, MAX_SAMPLES, Sweep, SweepSettings, check_counts};
