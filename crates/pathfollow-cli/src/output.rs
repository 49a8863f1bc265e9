//! Writing results so that an interrupted run never leaves a file that looks complete:
//! everything goes to a temporary name in the same directory and is renamed into place.
//! The mechanism is the report crate's ([`pathfollow_report::atomic`]), shared so that
//! figures, reports and the CLI's own files follow one rule.

use std::path::Path;

use anyhow::{Context, Result};

/// Writes `contents` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    pathfollow_report::atomic::write_atomic(path, contents)
        .with_context(|| format!("writing {}", path.display()))
}
