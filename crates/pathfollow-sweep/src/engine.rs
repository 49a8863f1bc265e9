//! The Monte Carlo engine: N samples run on all cores, each result appended to
//! `samples.jsonl` as it finishes, so that a rerun after an interruption runs only what is
//! missing and ends with the same table as an uninterrupted sweep.
//!
//! The engine knows nothing of scenarios: it calls a function `sample(index, seed)` that
//! runs one sample and returns its measures ([`crate::Sweep`] is the scenario's). Sample
//! `i` is drawn with the seed [`sample_seed`]`(seed, i)`, so a sample's plant depends on
//! (seed, i) only — not on which thread or machine ran it, nor on whether the sweep was
//! interrupted.
//!
//! Files in the output directory ([`SweepFiles`]):
//! * `sweep.json` — what the sweep is ([`SweepHeader`]); written first. A rerun with other
//!   settings into the same directory is refused.
//! * `samples.jsonl` — one JSON object per finished sample ([`SampleRecord`]), in
//!   completion order. A line cut by an interruption is dropped on resume.
//! * `table.csv`, `sweep_summary.json` — written last, each atomically, in index order;
//!   removed when a sweep (re)starts, so they exist only for a complete sweep.
//!
//! [`run_sweep`] does all of it. A driver of its own (a cluster running batches of
//! samples) uses the parts: [`start_or_resume`] for the directory and what is done,
//! [`append_records`] as batches finish, and [`write_results`] at the end, which writes
//! the same bytes as [`run_sweep`] for the same records in any order.

use std::collections::BTreeMap;
use std::fs::OpenOptions;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::SweepError;

/// What a sweep is; a resumed sweep must match it exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepHeader {
    /// Scenario name or file, with the command line's range and duration flags.
    pub scenario: String,
    /// Number of samples N.
    pub samples: usize,
    /// The sweep's seed S.
    pub seed: u64,
    /// The convergence criterion in words (also in the summary).
    pub criterion: String,
    /// The program version that started the sweep.
    pub version: String,
}

/// One finished sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleRecord {
    /// Index i in 0..N.
    pub index: usize,
    /// The seed its uncertainty was drawn with, [`sample_seed`]`(S, i)`.
    pub seed: u64,
    /// Whether it met the convergence criterion.
    pub success: bool,
    /// Named measures (e.g. the cross-track RMS after convergence); NaN is written as null.
    pub values: BTreeMap<String, Option<f64>>,
    /// Why the run failed, if it did (a failed run is not a success).
    pub error: Option<String>,
}

/// The seed of sample `index` of a sweep with seed `seed`: SplitMix64 of their
/// combination, so that neighbouring samples get unrelated streams.
pub fn sample_seed(seed: u64, index: usize) -> u64 {
    let mut z = seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Summary statistics of one measure over the samples that have it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MeasureSummary {
    /// Samples with a finite value.
    pub count: usize,
    /// Minimum.
    pub min: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Maximum.
    pub max: f64,
    /// Mean.
    pub mean: f64,
}

/// What `sweep_summary.json` holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepSummary {
    /// The sweep.
    pub sweep: SweepHeader,
    /// Samples that met the criterion.
    pub successes: usize,
    /// successes / N.
    pub success_rate: f64,
    /// Samples whose run failed with an error.
    pub errors: usize,
    /// Per measure.
    pub measures: BTreeMap<String, MeasureSummary>,
}

/// The files of a sweep in `dir`.
#[derive(Debug, Clone, Copy)]
pub struct SweepFiles<'a> {
    dir: &'a Path,
}

impl<'a> SweepFiles<'a> {
    /// The sweep in `dir`.
    pub fn new(dir: &'a Path) -> Self {
        Self { dir }
    }
    /// `sweep.json`.
    pub fn header(&self) -> PathBuf {
        self.dir.join("sweep.json")
    }
    /// `samples.jsonl`.
    pub fn samples(&self) -> PathBuf {
        self.dir.join("samples.jsonl")
    }
    /// `table.csv`.
    pub fn table(&self) -> PathBuf {
        self.dir.join("table.csv")
    }
    /// `sweep_summary.json`.
    pub fn summary(&self) -> PathBuf {
        self.dir.join("sweep_summary.json")
    }
}

/// Writes `contents` to `path` atomically (the report crate's rule: temporary file, fsync,
/// rename).
pub(crate) fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), SweepError> {
    pathfollow_report::atomic::write_atomic(path, contents).map_err(|cause| SweepError::Write {
        path: path.to_path_buf(),
        cause,
    })
}

/// Reads the finished samples of an earlier (possibly interrupted) run of the same sweep;
/// a trailing line cut by the interruption is truncated away so appends stay well formed.
fn read_done(files: &SweepFiles, samples: usize) -> Result<BTreeMap<usize, SampleRecord>, SweepError> {
    let path = files.samples();
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(BTreeMap::new()),
        Err(e) => return Err(SweepError::io("reading", &path)(e)),
    };
    let mut done = BTreeMap::new();
    let mut good_len = 0usize;
    for line in text.split_inclusive('\n') {
        if !line.ends_with('\n') {
            break; // cut by an interruption
        }
        match serde_json::from_str::<SampleRecord>(line.trim_end()) {
            Ok(r) if r.index < samples => {
                done.insert(r.index, r);
            }
            Ok(r) => {
                return Err(SweepError::RecordOutOfRange {
                    path,
                    index: r.index,
                    samples,
                });
            }
            Err(cause) => {
                return Err(SweepError::BadRecord {
                    path,
                    line: done.len() + 1,
                    cause,
                });
            }
        }
        good_len += line.len();
    }
    if good_len < text.len() {
        let f = OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(SweepError::io("opening", &path))?;
        f.set_len(good_len as u64)
            .map_err(SweepError::io("truncating the cut last line of", &path))?;
    }
    Ok(done)
}

/// Starts or resumes the sweep `header` in `dir`: creates `dir`, writes `sweep.json` (or
/// refuses a directory holding another sweep), removes a stale `table.csv` and
/// `sweep_summary.json`, and returns the samples `samples.jsonl` already holds, by index
/// (a line cut by an interruption is truncated away).
pub fn start_or_resume(
    dir: &Path,
    header: &SweepHeader,
) -> Result<BTreeMap<usize, SampleRecord>, SweepError> {
    let files = SweepFiles::new(dir);
    std::fs::create_dir_all(dir).map_err(SweepError::io("creating", dir))?;
    let header_path = files.header();
    match std::fs::read_to_string(&header_path) {
        Ok(text) => {
            let old: SweepHeader = serde_json::from_str(&text).map_err(|cause| SweepError::BadHeader {
                path: header_path.clone(),
                cause,
            })?;
            if old.scenario != header.scenario
                || old.samples != header.samples
                || old.seed != header.seed
                || old.criterion != header.criterion
            {
                return Err(SweepError::OtherSweep {
                    dir: dir.to_path_buf(),
                    scenario: old.scenario,
                    samples: old.samples,
                    seed: old.seed,
                });
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            let text = serde_json::to_string_pretty(header).map_err(SweepError::Json)?;
            write_atomic(&header_path, text.as_bytes())?;
        }
        Err(e) => return Err(SweepError::io("reading", &header_path)(e)),
    }
    remove_stale(&[files.table(), files.summary()])?;
    read_done(&files, header.samples)
}

/// Removes the final files of an earlier run (absent ones are fine), so that a resumed or
/// restarted study never leaves complete-looking results behind.
pub(crate) fn remove_stale(paths: &[PathBuf]) -> Result<(), SweepError> {
    for stale in paths {
        match std::fs::remove_file(stale) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(SweepError::io("removing the old", stale)(e));
            }
            _ => {}
        }
    }
    Ok(())
}

/// A record as its line of `samples.jsonl` (compact JSON and a newline).
pub fn record_line(record: &SampleRecord) -> Result<String, SweepError> {
    serde_json::to_string(record)
        .map(|l| l + "\n")
        .map_err(SweepError::Json)
}

/// `dir`'s `samples.jsonl`, opened for appending (created if absent).
fn open_samples(dir: &Path) -> Result<std::fs::File, SweepError> {
    let path = SweepFiles::new(dir).samples();
    OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(SweepError::io("opening", &path))
}

/// Appends `records` to `dir`'s `samples.jsonl`, one write per record so that an
/// interruption cuts at most the line being written.
pub fn append_records(dir: &Path, records: &[SampleRecord]) -> Result<(), SweepError> {
    let mut f = open_samples(dir)?;
    for r in records {
        f.write_all(record_line(r)?.as_bytes())
            .map_err(SweepError::Append)?;
    }
    f.flush().map_err(SweepError::Append)
}

/// Appends lines of `samples.jsonl` as one text (a batch's [`record_line`]s joined, as a
/// driver received them) in one write, unparsed: the driver's cost per record is then a
/// copy, not a JSON parse (a cut last line is truncated away by the resume, as ever).
pub fn append_text(dir: &Path, text: &str) -> Result<(), SweepError> {
    if text.is_empty() {
        return Ok(());
    }
    if !text.ends_with('\n') {
        return Err(SweepError::Incomplete(
            "a batch's records must end with a newline (lines of samples.jsonl)".into(),
        ));
    }
    let mut f = open_samples(dir)?;
    f.write_all(text.as_bytes()).map_err(SweepError::Append)?;
    f.flush().map_err(SweepError::Append)
}

/// Starts or resumes the sweep `header` in `dir`: runs every sample not yet in
/// `samples.jsonl` with `sample(index, seed)` on rayon's pool, appending each result as it
/// finishes, then writes `table.csv` and `sweep_summary.json`. `progress` is told of each
/// finished sample and how many are done (the CLI's progress bar). Stops early, without
/// the final files, when `stop` becomes true (SIGINT); returns `Ok(None)` then.
pub fn run_sweep<F, P>(
    dir: &Path,
    header: &SweepHeader,
    sample: F,
    progress: P,
    stop: &AtomicBool,
) -> Result<Option<(Vec<SampleRecord>, SweepSummary)>, SweepError>
where
    F: Fn(usize, u64) -> SampleRecord + Sync,
    P: Fn(&SampleRecord, usize) + Sync,
{
    let files = SweepFiles::new(dir);
    let mut done = start_or_resume(dir, header)?;
    let todo: Vec<usize> = (0..header.samples).filter(|i| !done.contains_key(i)).collect();
    let log_path = files.samples();
    let log = Mutex::new(
        OpenOptions::new()
            .create(true)
            .append(true)
            .open(&log_path)
            .map_err(SweepError::io("opening", &log_path))?,
    );
    let finished = Mutex::new(Vec::with_capacity(todo.len()));
    let already = done.len();
    let write_error: Mutex<Option<SweepError>> = Mutex::new(None);
    todo.par_iter().for_each(|&i| {
        if stop.load(Ordering::Relaxed) {
            return;
        }
        let record = sample(i, sample_seed(header.seed, i));
        // One write per line, so an interruption cuts at most the line being written.
        let line = match record_line(&record) {
            Ok(l) => l,
            Err(e) => {
                *write_error.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                return;
            }
        };
        {
            let mut f = log.lock().unwrap_or_else(|p| p.into_inner());
            if let Err(e) = f.write_all(line.as_bytes()).and_then(|()| f.flush()) {
                *write_error.lock().unwrap_or_else(|p| p.into_inner()) = Some(SweepError::Append(e));
                return;
            }
        }
        let mut fin = finished.lock().unwrap_or_else(|p| p.into_inner());
        fin.push(record);
        if let Some(last) = fin.last() {
            progress(last, already + fin.len());
        }
    });
    if let Some(e) = write_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    for r in finished.into_inner().unwrap_or_else(|p| p.into_inner()) {
        done.insert(r.index, r);
    }
    if done.len() < header.samples {
        return Ok(None);
    }
    let records: Vec<SampleRecord> = done.into_values().collect();
    let summary = write_files(&files, header, &records)?;
    Ok(Some((records, summary)))
}

/// `records` as the complete sweep `header`, in index order: each index of 0..N once. A
/// sample recorded twice (a batch retried) counts once if both records are equal, as the
/// same (seed, index) gives; different records of one index are refused.
pub fn complete_records(
    header: &SweepHeader,
    mut records: Vec<SampleRecord>,
) -> Result<Vec<SampleRecord>, SweepError> {
    records.sort_by_key(|r| r.index);
    let mut out: Vec<SampleRecord> = Vec::with_capacity(header.samples);
    for r in records {
        if r.index >= header.samples {
            return Err(SweepError::IndexOutOfRange {
                index: r.index,
                samples: header.samples,
            });
        }
        match out.last() {
            Some(last) if last.index == r.index => {
                if *last != r {
                    return Err(SweepError::Incomplete(format!(
                        "sample {} is recorded twice with different results",
                        r.index
                    )));
                }
            }
            _ => out.push(r),
        }
    }
    if out.len() < header.samples {
        let mut missing = Vec::new();
        let mut at = out.iter().map(|r| r.index).peekable();
        for i in 0..header.samples {
            if at.peek() == Some(&i) {
                at.next();
            } else {
                missing.push(i);
            }
        }
        let shown: Vec<String> = missing.iter().take(10).map(usize::to_string).collect();
        return Err(SweepError::Incomplete(format!(
            "{} of {} samples missing (sample {}{})",
            missing.len(),
            header.samples,
            shown.join(", "),
            if missing.len() > shown.len() { ", …" } else { "" }
        )));
    }
    Ok(out)
}

/// Writes `table.csv` and `sweep_summary.json` of the complete sweep `header` into `dir`
/// from its records in any order ([`complete_records`]): the same bytes as [`run_sweep`]
/// writes, whichever driver ran the samples. Returns the records in index order and the
/// summary.
pub fn write_results(
    dir: &Path,
    header: &SweepHeader,
    records: Vec<SampleRecord>,
) -> Result<(Vec<SampleRecord>, SweepSummary), SweepError> {
    let records = complete_records(header, records)?;
    let summary = write_files(&SweepFiles::new(dir), header, &records)?;
    Ok((records, summary))
}

/// The final files of complete records in index order.
fn write_files(
    files: &SweepFiles,
    header: &SweepHeader,
    records: &[SampleRecord],
) -> Result<SweepSummary, SweepError> {
    let summary = summarize(header, records);
    write_atomic(&files.table(), table_csv(records).as_bytes())?;
    let text = serde_json::to_string_pretty(&summary).map_err(SweepError::Json)?;
    write_atomic(&files.summary(), text.as_bytes())?;
    Ok(summary)
}

/// The column names of the table: every measure any sample has, sorted.
fn measure_names(records: &[SampleRecord]) -> Vec<String> {
    let mut names: Vec<String> = records.iter().flat_map(|r| r.values.keys().cloned()).collect();
    names.sort();
    names.dedup();
    names
}

/// `table.csv`: index, seed, success, every measure, error — one row per record, in the
/// order given (index order for a sweep), numbers with 17 significant digits so a resumed
/// sweep's table is byte-identical.
pub fn table_csv(records: &[SampleRecord]) -> String {
    let names = measure_names(records);
    let mut out = String::from("index,seed,success");
    for n in &names {
        out.push(',');
        out.push_str(n);
    }
    out.push_str(",error\n");
    for r in records {
        out.push_str(&format!("{},{},{}", r.index, r.seed, r.success));
        for n in &names {
            out.push(',');
            if let Some(Some(v)) = r.values.get(n) {
                out.push_str(&format!("{v:.17e}"));
            }
        }
        out.push(',');
        if let Some(e) = &r.error {
            out.push('"');
            out.push_str(&e.replace('"', "'").replace('\n', " "));
            out.push('"');
        }
        out.push('\n');
    }
    out
}

/// Success rate and per-measure statistics.
pub fn summarize(header: &SweepHeader, records: &[SampleRecord]) -> SweepSummary {
    let successes = records.iter().filter(|r| r.success).count();
    let errors = records.iter().filter(|r| r.error.is_some()).count();
    let mut measures = BTreeMap::new();
    for name in measure_names(records) {
        let mut v: Vec<f64> = records
            .iter()
            .filter_map(|r| r.values.get(&name).copied().flatten())
            .filter(|v| v.is_finite())
            .collect();
        if v.is_empty() {
            continue;
        }
        v.sort_by(f64::total_cmp);
        let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
        measures.insert(
            name,
            MeasureSummary {
                count: v.len(),
                min: v[0],
                median: at(0.5),
                p95: at(0.95),
                max: v[v.len() - 1],
                mean: v.iter().sum::<f64>() / v.len() as f64,
            },
        );
    }
    SweepSummary {
        sweep: header.clone(),
        successes,
        success_rate: if records.is_empty() {
            0.0
        } else {
            successes as f64 / records.len() as f64
        },
        errors,
        measures,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(n: usize) -> SweepHeader {
        SweepHeader {
            scenario: "fake".into(),
            samples: n,
            seed: 7,
            criterion: "value below 0.5".into(),
            version: "test".into(),
        }
    }

    fn fake(index: usize, seed: u64) -> SampleRecord {
        let v = (seed % 1000) as f64 / 1000.0;
        SampleRecord {
            index,
            seed,
            success: v < 0.5,
            values: BTreeMap::from([("value".to_string(), Some(v)), ("nan".to_string(), None)]),
            error: None,
        }
    }

    #[test]
    fn seeds_depend_on_index_and_seed_only() {
        assert_eq!(sample_seed(7, 3), sample_seed(7, 3));
        assert_ne!(sample_seed(7, 3), sample_seed(7, 4));
        assert_ne!(sample_seed(7, 3), sample_seed(8, 3));
    }

    #[test]
    fn an_interrupted_sweep_resumes_to_the_same_table() {
        let full = tempfile::tempdir().expect("tempdir");
        let never = AtomicBool::new(false);
        let (records, summary) = run_sweep(full.path(), &header(40), fake, |_, _| {}, &never)
            .expect("sweep")
            .expect("complete");
        assert_eq!(records.len(), 40);
        assert!(
            summary.successes > 0 && summary.successes < 40,
            "{}",
            summary.successes
        );
        let reference = std::fs::read_to_string(full.path().join("table.csv")).expect("table");

        // Interrupt after about half the samples, and cut the last line in the middle.
        let cut = tempfile::tempdir().expect("tempdir");
        let stop = AtomicBool::new(false);
        let partial = run_sweep(
            cut.path(),
            &header(40),
            fake,
            |_, n| {
                if n >= 20 {
                    stop.store(true, Ordering::Relaxed)
                }
            },
            &stop,
        )
        .expect("sweep");
        assert!(
            partial.is_none(),
            "an interrupted sweep must not report completion"
        );
        assert!(!cut.path().join("table.csv").exists());
        assert!(!cut.path().join("sweep_summary.json").exists());
        let log = cut.path().join("samples.jsonl");
        let mut text = std::fs::read_to_string(&log).expect("log");
        let lines = text.lines().count();
        assert!((20..40).contains(&lines), "{lines} lines after the interruption");
        text.push_str("{\"index\":3");
        std::fs::write(&log, &text).expect("cut line");

        let ran = AtomicBool::new(false);
        let counted = Mutex::new(0usize);
        let resumed = run_sweep(
            cut.path(),
            &header(40),
            |i, s| {
                ran.store(true, Ordering::Relaxed);
                *counted.lock().unwrap() += 1;
                fake(i, s)
            },
            |_, _| {},
            &never,
        )
        .expect("resume")
        .expect("complete");
        assert!(ran.load(Ordering::Relaxed));
        assert_eq!(
            *counted.lock().unwrap(),
            40 - lines,
            "only the missing samples rerun"
        );
        assert_eq!(resumed.0, records);
        let table = std::fs::read_to_string(cut.path().join("table.csv")).expect("table");
        assert_eq!(table, reference);
    }

    #[test]
    fn another_sweep_in_the_same_directory_is_refused() {
        let dir = tempfile::tempdir().expect("tempdir");
        let never = AtomicBool::new(false);
        run_sweep(dir.path(), &header(4), fake, |_, _| {}, &never).expect("sweep");
        let err = run_sweep(dir.path(), &header(5), fake, |_, _| {}, &never).expect_err("refused");
        assert!(err.to_string().contains("holds another sweep"), "{err}");
    }

    #[test]
    fn a_driver_of_its_own_writes_the_same_bytes() {
        let never = AtomicBool::new(false);
        let reference = tempfile::tempdir().expect("tempdir");
        run_sweep(reference.path(), &header(12), fake, |_, _| {}, &never)
            .expect("sweep")
            .expect("complete");

        // Batches out of order, one of them run twice (a retried task).
        let dir = tempfile::tempdir().expect("tempdir");
        let h = header(12);
        assert!(start_or_resume(dir.path(), &h).expect("start").is_empty());
        let mut collected = Vec::new();
        for batch in [[8, 9, 10, 11], [0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 2, 3]] {
            let records: Vec<SampleRecord> = batch.iter().map(|&i| fake(i, sample_seed(h.seed, i))).collect();
            append_records(dir.path(), &records).expect("append");
            collected.extend(records);
        }
        assert_eq!(start_or_resume(dir.path(), &h).expect("resume").len(), 12);
        write_results(dir.path(), &h, collected.clone()).expect("write");
        for f in ["table.csv", "sweep_summary.json"] {
            assert_eq!(
                std::fs::read(dir.path().join(f)).expect(f),
                std::fs::read(reference.path().join(f)).expect(f),
                "{f}"
            );
        }

        let mut missing = collected.clone();
        missing.retain(|r| r.index != 5);
        let err = write_results(dir.path(), &h, missing).expect_err("incomplete");
        assert!(
            err.to_string().contains("1 of 12 samples missing (sample 5)"),
            "{err}"
        );
        let mut outside = collected.clone();
        outside.push(fake(12, 0));
        let err = write_results(dir.path(), &h, outside).expect_err("outside");
        assert!(err.to_string().contains("outside this sweep's 0..12"), "{err}");
        let mut differing = collected;
        differing.push(fake(3, 1));
        let err = write_results(dir.path(), &h, differing).expect_err("differing");
        assert!(err.to_string().contains("twice with different results"), "{err}");
    }
}
