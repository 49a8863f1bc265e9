//! The malformed corpus of the fuzzing harness (`crates/pathfollow/tests/fuzz/corpus/`)
//! through the command line, as a user would run it: every file ends with exit code 0
//! or 1 — never a panic (101) or an abort — within a bound, with an error that is one
//! line of text, and nothing is written outside the `--out` folder.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../pathfollow/tests/fuzz/corpus");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("the corpus")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    files.sort();
    assert!(files.len() >= 5, "corpus of {} files", files.len());
    files
}

#[test]
fn the_malformed_corpus_is_refused_cleanly_through_the_cli() {
    for file in corpus() {
        let name = file
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("?")
            .to_string();
        let tmp = tempfile::tempdir().expect("tempdir");
        let out = tmp.path().join("out");
        let args: Vec<String> = if name.ends_with(".urdf") {
            continue; // URDFs are read through a scenario's robot.file (the harness loads them).
        } else if name.starts_with("path_") {
            vec!["path".into(), "info".into(), file.display().to_string()]
        } else {
            vec![
                "run".into(),
                file.display().to_string(),
                "--out".into(),
                out.display().to_string(),
            ]
        };
        let started = Instant::now();
        let o = Command::new(env!("CARGO_BIN_EXE_pathfollow"))
            .args(&args)
            .current_dir(tmp.path())
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "{name}: took {:?}",
            started.elapsed()
        );
        assert!(
            matches!(o.status.code(), Some(0) | Some(1)),
            "{name}: exit {:?}: {err}",
            o.status.code()
        );
        assert!(
            !err.contains("internal error") && !err.contains("panicked"),
            "{name}: {err}"
        );
        if o.status.code() == Some(1) {
            let line = err.lines().find(|l| l.starts_with("error: ")).unwrap_or("");
            assert!(!line.is_empty() && line.len() < 400, "{name}: {err}");
            // No clause of 20 characters or more said twice (a message wrapped in itself).
            let clauses: Vec<&str> = line
                .split(": ")
                .flat_map(|c| c.split("; "))
                .filter(|c| c.chars().count() >= 20)
                .collect();
            for (i, c) in clauses.iter().enumerate() {
                assert!(!clauses[i + 1..].contains(c), "{name}: repeats {c:?}: {line}");
            }
        }
        // Nothing but the output folder (if any) in the working folder.
        let stray: Vec<String> = std::fs::read_dir(tmp.path())
            .expect("dir")
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n != "out")
            .collect();
        assert!(stray.is_empty(), "{name}: wrote {stray:?} outside --out");
    }
}
