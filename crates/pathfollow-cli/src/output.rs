//! Writing results so that an interrupted run never leaves a file that looks complete:
//! everything goes to a temporary name in the same directory and is renamed into place.
//! The mechanism is the report crate's ([`pathfollow_report::atomic`]), shared so that
//! figures, reports and the CLI's own files follow one rule.
//!
//! And so that a folder never mixes two runs: each run lists the files it wrote in the
//! folder's [`MANIFEST`], and the next run into that folder removes them (and only
//! them: a user's own files in `--out .` stay) before it starts — also when it is then
//! refused or fails, so that what is left is never an earlier run's complete-looking
//! output under a new run's name.

use std::collections::BTreeSet;
use std::path::Path;

use anyhow::{Context, Result};

/// The list of the files the last run wrote into its folder, one name per line.
pub const MANIFEST: &str = ".pathfollow-files";

/// What a folder written before manifests existed holds that would look complete.
const UNLISTED: &[&str] = &[
    "summary.json",
    "report.html",
    "PARTIAL",
    "timeseries.csv",
    "path.csv",
    "portrait.csv",
    "compare.csv",
    "compare.json",
];

/// Writes `contents` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    pathfollow_report::atomic::write_atomic(path, contents)
        .with_context(|| format!("writing {}", path.display()))
}

/// Removes what the earlier run wrote into `dir`: the files its manifest lists (plain
/// names only), else the names a run writes; nothing else. A missing `dir` is fine.
pub fn clear_earlier_run(dir: &Path) -> Result<()> {
    let listed = match std::fs::read_to_string(dir.join(MANIFEST)) {
        Ok(text) => text.lines().map(str::to_string).collect::<Vec<_>>(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(e).with_context(|| format!("reading {}", dir.join(MANIFEST).display())),
    };
    let plain = |name: &str| !name.is_empty() && !name.contains(['/', '\\']) && name != "." && name != "..";
    for name in listed
        .iter()
        .map(String::as_str)
        .chain(UNLISTED.iter().copied())
        .filter(|n| plain(n))
        .chain([MANIFEST])
    {
        match std::fs::remove_file(dir.join(name)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(e)
                    .with_context(|| format!("removing the earlier run's {}/{name}", dir.display()));
            }
            _ => {}
        }
    }
    Ok(())
}

/// The plain files in `dir` (empty if it does not exist).
pub fn files_in(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
                .filter_map(|e| e.file_name().into_string().ok())
                .collect()
        })
        .unwrap_or_default()
}

/// Records in `dir`'s manifest the files that are there now and were not in `before`
/// (what this run wrote), so that the next run can remove them.
pub fn record_run(dir: &Path, before: &BTreeSet<String>) -> Result<()> {
    let written: Vec<String> = files_in(dir)
        .into_iter()
        .filter(|f| !before.contains(f) && f != MANIFEST && !f.starts_with('.'))
        .collect();
    if written.is_empty() {
        return Ok(());
    }
    write_atomic(&dir.join(MANIFEST), (written.join("\n") + "\n").as_bytes())
}
