//! [`SweepError`]: what can go wrong asking for, preparing, running or writing a sweep.
//!
//! Every message is whole in its `Display` (the cause included, none chained as a
//! `source` to be printed twice), so that the command line's `error: …` and a Python
//! exception's text read the same. The flags named (`--samples`, `--out`, …) are the
//! command line's; [`crate::SweepSettings`] has a field of the same name for each.

use std::path::PathBuf;

use pathfollow::scenario::ScenarioError;
use pathfollow_report::ReportError;

use crate::settings::MAX_SAMPLES;

/// What can go wrong with a sweep.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// No samples asked for.
    #[error("--samples must be at least 1")]
    NoSamples,
    /// More samples than one machine's sweep keeps in memory.
    #[error(
        "--samples {samples}: more than the {MAX_SAMPLES} one machine's sweep takes (its table is kept in \
         memory); split it by --seed"
    )]
    TooManySamples {
        /// The number asked for.
        samples: usize,
    },
    /// The success threshold is not a positive length.
    #[error("--criterion-rms must be a positive length in metres (e.g. 0.002)")]
    BadCriterion,
    /// A factor range that is not 0 < LO ≤ HI.
    #[error("--{flag} {lo},{hi}: need 0 < LO ≤ HI")]
    BadRange {
        /// `mass-range` or `motor-range`.
        flag: &'static str,
        /// The lower factor.
        lo: f64,
        /// The upper factor.
        hi: f64,
    },
    /// A transversal pole that is not a positive rate.
    #[error("--transversal-pole {pole}: need a positive rate a (1/s), the roots placed at −a")]
    BadPole {
        /// The value given.
        pole: f64,
    },
    /// The scenario's controller has no transversal law whose roots a pole could place.
    #[error(
        "scenario `{name}` has no transversal law ([controller.transversal] or [controller.velocity]) for          --transversal-pole to place: it is a trajectory tracker"
    )]
    NoTransversalLaw {
        /// The scenario.
        name: String,
    },
    /// The scenario cannot be swept or run (an analysis, an unsupported combination).
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The scenario with the `--duration` override does not build.
    #[error("--duration {duration}: {cause}")]
    Duration {
        /// The override (s).
        duration: f64,
        /// Why it does not build.
        cause: ScenarioError,
    },
    /// The scenario's plant is kinematic: it has nothing for a sweep to draw.
    #[error(
        "scenario `{name}` has a kinematic plant (velocity or position commands): it has no masses or motor \
         constants for a sweep to draw"
    )]
    KinematicPlant {
        /// The scenario.
        name: String,
    },
    /// The scenario's plant is not `ranges` and no range was given.
    #[error(
        "scenario `{name}` has plant kind `{kind}`, not `ranges`: a sweep draws its plants from \
         [plant] kind = \"ranges\"; give --mass-range LO,HI and/or --motor-range LO,HI to sweep \
         around it, or write a scenario file with ranges"
    )]
    NotRanges {
        /// The scenario.
        name: String,
        /// Its plant kind (`perfect` or `explicit`).
        kind: &'static str,
    },
    /// An explicit plant's alternating inertial error has no ranges form.
    #[error(
        "scenario `{name}` has an alternating inertial error (plant.scaling.alternating_error), \
         which ranges cannot express: give --mass-range LO,HI to draw the masses and inertias instead, or \
         write a scenario file with [plant] kind = \"ranges\""
    )]
    AlternatingError {
        /// The scenario.
        name: String,
    },
    /// The scenario with the sweep's plant ranges does not build.
    #[error("the sweep's plant ranges: {0}")]
    Ranges(ScenarioError),
    /// A sample index outside the sweep's 0..N.
    #[error("sample {index} is outside this sweep's 0..{samples}")]
    IndexOutOfRange {
        /// The index.
        index: usize,
        /// The sweep's N.
        samples: usize,
    },
    /// The output directory holds the files of another sweep.
    #[error(
        "{} holds another sweep ({scenario} with {samples} samples, seed {seed}); use another --out or remove it",
        dir.display()
    )]
    OtherSweep {
        /// The directory.
        dir: PathBuf,
        /// The other sweep's scenario text.
        scenario: String,
        /// Its N.
        samples: usize,
        /// Its seed.
        seed: u64,
    },
    /// A grid study's lists or counts cannot make a grid.
    #[error("grid study: {0}")]
    BadGrid(String),
    /// The output directory holds another grid study.
    #[error(
        "{} holds another grid study ({points} points of {samples} samples); use another --out or remove it",
        dir.display()
    )]
    OtherGrid {
        /// The directory.
        dir: PathBuf,
        /// The other grid's number of points.
        points: usize,
        /// Its samples per point.
        samples: usize,
    },
    /// A line of `samples.jsonl` is not a sample record.
    #[error(
        "{}: line {line} is not a sample record ({cause}); move the file away to restart the sweep",
        path.display()
    )]
    BadRecord {
        /// `samples.jsonl`.
        path: PathBuf,
        /// The line (1-based).
        line: usize,
        /// Why it does not parse.
        cause: serde_json::Error,
    },
    /// A record of `samples.jsonl` lies outside the sweep.
    #[error("{}: sample {index} is outside this sweep's 0..{samples}", path.display())]
    RecordOutOfRange {
        /// `samples.jsonl`.
        path: PathBuf,
        /// The record's index.
        index: usize,
        /// The sweep's N.
        samples: usize,
    },
    /// The records handed to [`crate::write_results`] are not one per sample of 0..N.
    #[error("the records are not a complete sweep: {0}")]
    Incomplete(String),
    /// `sweep.json` is not a sweep header.
    #[error("reading {}: {cause}", path.display())]
    BadHeader {
        /// `sweep.json`.
        path: PathBuf,
        /// Why it does not parse.
        cause: serde_json::Error,
    },
    /// A file or directory operation failed.
    #[error("{what} {}: {cause}", path.display())]
    Io {
        /// What was being done (`reading`, `opening`, `creating`, …).
        what: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
    /// Appending a finished sample to `samples.jsonl` failed.
    #[error("appending to samples.jsonl: {0}")]
    Append(std::io::Error),
    /// A file could not be written (atomically).
    #[error("writing {}: {cause}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        cause: ReportError,
    },
    /// A record or summary could not be turned into JSON.
    #[error("{0}")]
    Json(serde_json::Error),
}

impl SweepError {
    /// An [`SweepError::Io`] maker for `map_err`.
    pub(crate) fn io<'a>(
        what: &'static str,
        path: &'a std::path::Path,
    ) -> impl FnOnce(std::io::Error) -> Self + 'a {
        move |cause| Self::Io {
            what,
            path: path.to_path_buf(),
            cause,
        }
    }
}
