//! Writing results so that an interrupted run never leaves a file that looks complete:
//! everything goes to a temporary name in the same directory and is renamed into place.
//! The mechanism is the report crate's ([`pathfollow_report::atomic`]), shared so that
//! figures, reports and the CLI's own files follow one rule.
//!
//! And so that a folder never mixes two runs: the folder's manifest
//! ([`pathfollow_report::run_files::MANIFEST`]) lists the files a run wrote, and the next
//! run into that folder removes them (and only them) before it starts — also when it is
//! then refused or fails. The rule lives in [`pathfollow_report::run_files`], shared
//! with the Python package's runs.

use std::collections::BTreeSet;
use std::path::Path;

use anyhow::{Context, Result};
use pathfollow_report::run_files;

/// Writes `contents` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    pathfollow_report::atomic::write_atomic(path, contents)
        .with_context(|| format!("writing {}", path.display()))
}

/// Removes what the earlier run wrote into `dir` ([`run_files::clear_earlier_run`]).
pub fn clear_earlier_run(dir: &Path) -> Result<()> {
    run_files::clear_earlier_run(dir).context("removing the earlier run's files")
}

/// The plain files in `dir` (empty if it does not exist).
pub fn files_in(dir: &Path) -> BTreeSet<String> {
    run_files::files_in(dir)
}

/// Records in `dir`'s manifest the files this run wrote ([`run_files::record_run`]).
pub fn record_run(dir: &Path, before: &BTreeSet<String>) -> Result<()> {
    run_files::record_run(dir, before).context("recording the files this run wrote")
}
