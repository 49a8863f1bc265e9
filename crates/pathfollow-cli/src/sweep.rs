//! The Monte Carlo engine of `pathfollow sweep`: N samples of a scenario's uncertainty
//! ranges, run on all cores, each result appended to `samples.jsonl` as it finishes, so
//! that a rerun after an interruption runs only what is missing and ends with the same
//! table as an uninterrupted sweep.
//!
//! The engine knows nothing of scenarios: it calls a function `sample(index, seed)` that
//! runs one sample and returns its measures. Sample `i` is drawn with the seed
//! [`sample_seed`]`(seed, i)`, so a sample's plant depends on (seed, i) only — not on
//! which thread ran it, nor on whether the sweep was interrupted.
//!
//! Files in the output directory:
//! * `sweep.json` — what the sweep is (scenario, samples, seed, criterion); written first.
//!   A rerun with other settings into the same directory is refused.
//! * `samples.jsonl` — one JSON object per finished sample, in completion order. A line
//!   cut by an interruption is dropped on resume.
//! * `table.csv`, `sweep_summary.json` — written last, each atomically, in index order;
//!   removed when a sweep (re)starts, so they exist only for a complete sweep.

use std::collections::BTreeMap;
use std::fs::OpenOptions;
use std::io::Write as _;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::output::write_atomic;

/// What a sweep is; a resumed sweep must match it exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepHeader {
    /// Scenario name or file.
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
#[derive(Debug, Clone, PartialEq, Serialize)]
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
#[derive(Debug, Clone, Serialize)]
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
pub struct SweepFiles<'a> {
    dir: &'a Path,
}

impl<'a> SweepFiles<'a> {
    /// The sweep in `dir`.
    pub fn new(dir: &'a Path) -> Self {
        Self { dir }
    }
    fn header(&self) -> std::path::PathBuf {
        self.dir.join("sweep.json")
    }
    fn samples(&self) -> std::path::PathBuf {
        self.dir.join("samples.jsonl")
    }
    /// `table.csv`.
    pub fn table(&self) -> std::path::PathBuf {
        self.dir.join("table.csv")
    }
    /// `sweep_summary.json`.
    pub fn summary(&self) -> std::path::PathBuf {
        self.dir.join("sweep_summary.json")
    }
}

/// Reads the finished samples of an earlier (possibly interrupted) run of the same sweep;
/// a trailing line cut by the interruption is truncated away so appends stay well formed.
fn read_done(files: &SweepFiles, samples: usize) -> Result<BTreeMap<usize, SampleRecord>> {
    let path = files.samples();
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(BTreeMap::new()),
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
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
            Ok(r) => bail!(
                "{}: sample {} is outside this sweep's 0..{samples}",
                path.display(),
                r.index
            ),
            Err(e) => bail!(
                "{}: line {} is not a sample record ({e}); move the file away to restart the sweep",
                path.display(),
                done.len() + 1
            ),
        }
        good_len += line.len();
    }
    if good_len < text.len() {
        let f = OpenOptions::new()
            .write(true)
            .open(&path)
            .with_context(|| format!("opening {}", path.display()))?;
        f.set_len(good_len as u64)
            .with_context(|| format!("truncating the cut last line of {}", path.display()))?;
    }
    Ok(done)
}

/// Starts or resumes the sweep `header` in `dir`: runs every sample not yet in
/// `samples.jsonl` with `sample(index, seed)` on rayon's pool, appending each result as it
/// finishes, then writes `table.csv` and `sweep_summary.json`. `progress` is told of each
/// finished sample (the CLI's progress bar). Stops early, without the final files, when
/// `stop` becomes true (SIGINT); returns `Ok(None)` then.
pub fn run_sweep<F, P>(
    dir: &Path,
    header: &SweepHeader,
    sample: F,
    progress: P,
    stop: &AtomicBool,
) -> Result<Option<(Vec<SampleRecord>, SweepSummary)>>
where
    F: Fn(usize, u64) -> SampleRecord + Sync,
    P: Fn(&SampleRecord, usize) + Sync,
{
    let files = SweepFiles::new(dir);
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    match std::fs::read_to_string(files.header()) {
        Ok(text) => {
            let old: SweepHeader = serde_json::from_str(&text)
                .with_context(|| format!("reading {}", files.header().display()))?;
            if old.scenario != header.scenario
                || old.samples != header.samples
                || old.seed != header.seed
                || old.criterion != header.criterion
            {
                bail!(
                    "{} holds another sweep ({} with {} samples, seed {}); use another --out or remove it",
                    dir.display(),
                    old.scenario,
                    old.samples,
                    old.seed
                );
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            write_atomic(&files.header(), serde_json::to_string_pretty(header)?.as_bytes())?;
        }
        Err(e) => return Err(e).with_context(|| format!("reading {}", files.header().display())),
    }
    for stale in [files.table(), files.summary()] {
        match std::fs::remove_file(&stale) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(e).with_context(|| format!("removing the old {}", stale.display()));
            }
            _ => {}
        }
    }
    let mut done = read_done(&files, header.samples)?;
    let todo: Vec<usize> = (0..header.samples).filter(|i| !done.contains_key(i)).collect();
    let log = Mutex::new(
        OpenOptions::new()
            .create(true)
            .append(true)
            .open(files.samples())
            .with_context(|| format!("opening {}", files.samples().display()))?,
    );
    let finished = Mutex::new(Vec::with_capacity(todo.len()));
    let already = done.len();
    let write_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    todo.par_iter().for_each(|&i| {
        if stop.load(Ordering::Relaxed) {
            return;
        }
        let record = sample(i, sample_seed(header.seed, i));
        // One write per line, so an interruption cuts at most the line being written.
        let line = match serde_json::to_string(&record) {
            Ok(l) => l + "\n",
            Err(e) => {
                *write_error.lock().unwrap_or_else(|p| p.into_inner()) = Some(e.into());
                return;
            }
        };
        {
            let mut f = log.lock().unwrap_or_else(|p| p.into_inner());
            if let Err(e) = f.write_all(line.as_bytes()).and_then(|()| f.flush()) {
                *write_error.lock().unwrap_or_else(|p| p.into_inner()) =
                    Some(anyhow::Error::new(e).context("appending to samples.jsonl"));
                return;
            }
        }
        let mut fin = finished.lock().unwrap_or_else(|p| p.into_inner());
        fin.push(record);
        progress(fin.last().expect("just pushed"), already + fin.len());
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
    let summary = summarize(header, &records);
    write_atomic(&files.table(), table_csv(&records).as_bytes())?;
    write_atomic(
        &files.summary(),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    Ok(Some((records, summary)))
}

/// The column names of the table: every measure any sample has, sorted.
fn measure_names(records: &[SampleRecord]) -> Vec<String> {
    let mut names: Vec<String> = records.iter().flat_map(|r| r.values.keys().cloned()).collect();
    names.sort();
    names.dedup();
    names
}

/// `table.csv`: index, seed, success, every measure, error — one row per sample in index
/// order, numbers with 17 significant digits so a resumed sweep's table is byte-identical.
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
}
