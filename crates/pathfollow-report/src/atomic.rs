//! Files appear only when complete: everything is written to a temporary file in the same
//! directory, synced and renamed into place ([`tempfile::NamedTempFile::persist`]), as
//! `pathfollow-cli`'s `output::write_atomic` does.
//!
//! The temporary file is `.NAME.XXXXXX.partial` beside `NAME` (`XXXXXX` random): hidden,
//! and with no extension a reader of `NAME`'s kind would pick up (`.inputs.png.…partial`
//! is not a PNG to a file browser). Being unique, two writers of one target never write
//! into the same temporary file; the last rename wins with a complete file. It is created
//! with mode 0o666 less the umask, as `File::create` makes it, not `tempfile`'s default
//! 0o600: a report written by `pathfollow run` stays readable by whoever could read the
//! previous one.
//!
//! If the write fails, or panics, the temporary file is removed and `NAME` is untouched.
//! A process killed while writing (SIGKILL, or `pathfollow`'s second Ctrl-C, which exits
//! at once) leaves its `.NAME.XXXXXX.partial` behind, as no code runs then; unlike the
//! fixed `.NAME.partial` of before, the next write does not reuse it, so such leftovers
//! stay until removed by hand. They never look like `NAME`.

use std::io::Write;
use std::path::Path;

use tempfile::{Builder, NamedTempFile};

use crate::ReportError;

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// An empty temporary file for `name` in `dir`: `.NAME.XXXXXX.partial`, mode 0o666 less the
/// umask.
fn temporary(dir: &Path, name: &str) -> std::io::Result<NamedTempFile> {
    let prefix = format!(".{name}.");
    let mut builder = Builder::new();
    builder.prefix(&prefix).suffix(".partial");
    #[cfg(unix)]
    let permissions = {
        use std::os::unix::fs::PermissionsExt;
        std::fs::Permissions::from_mode(0o666)
    };
    #[cfg(unix)]
    builder.permissions(permissions);
    builder.tempfile_in(dir)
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
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    let mut tmp = temporary(dir, &name).map_err(io_err(dir))?;
    // On error `tmp` is dropped, which removes the temporary file.
    fill(tmp.as_file_mut())
        .and_then(|()| tmp.as_file().sync_all())
        .map_err(io_err(path))?;
    // A failed rename hands the file back in the error; dropping that removes it too.
    tmp.persist(path).map_err(|e| io_err(path)(e.error))?;
    Ok(())
}
