//! Files appear only when complete: everything is written to a temporary name in the same
//! directory (`.NAME.partial`, or `.STEM.partial.EXT` where the extension matters), synced
//! and renamed into place, as `pathfollow-cli`'s `output::write_atomic` does.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::ReportError;

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The temporary name `path` is written under: `.NAME.partial` beside it. Nothing that
/// looks for `NAME` (or its extension) finds it.
pub fn partial_name(path: &Path) -> PathBuf {
    let dir = path.parent().unwrap_or(Path::new(""));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    dir.join(format!(".{name}.partial"))
}

/// Writes `contents` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), ReportError> {
    write_atomic_with(path, |f| f.write_all(contents))
}

/// Like [`write_atomic`], with the contents produced by `fill` writing into the open
/// temporary file; if `fill` fails the temporary file is removed and `path` untouched.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> Result<(), ReportError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let tmp = partial_name(path);
    let mut f = std::fs::File::create(&tmp).map_err(io_err(&tmp))?;
    if let Err(e) = fill(&mut f).and_then(|()| f.sync_all()) {
        drop(f);
        let _ = std::fs::remove_file(&tmp);
        return Err(io_err(&tmp)(e));
    }
    drop(f);
    std::fs::rename(&tmp, path).map_err(io_err(path))
}
