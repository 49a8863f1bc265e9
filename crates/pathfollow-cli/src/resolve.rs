//! What the scenario-running subcommands share: resolving a built-in name or a scenario
//! file to a checked [`Scenario`], the `--duration` override, and the SIGINT flag.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Result, anyhow, bail};
use pathfollow::scenario::builtin;
use pathfollow::scenario::load::{Scenario, check, load_file};

/// Set by the SIGINT handler ([`install_sigint`]).
pub static CANCEL: AtomicBool = AtomicBool::new(false);

/// The error `main` turns into exit code 130 (the message has been printed already).
#[derive(Debug)]
pub struct Interrupted;

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "interrupted")
    }
}

impl std::error::Error for Interrupted {}

/// Resolves the argument: a built-in name (default S3), else a scenario file. Returns the
/// scenario and the directory its relative paths are resolved against (files only).
pub fn resolve(arg: Option<&str>) -> Result<(Scenario, Option<PathBuf>)> {
    let name = arg.unwrap_or(builtin::DEFAULT);
    if let Some(b) = builtin::find(name) {
        return Ok((b.load()?, None));
    }
    let file = Path::new(name);
    if file.is_file() {
        let base = file.parent().map(Path::to_path_buf).unwrap_or_default();
        return Ok((load_file(file)?, Some(base)));
    }
    let list: Vec<&str> = builtin::BUILTINS.iter().map(|b| b.name).collect();
    if name.ends_with(".toml") {
        bail!("scenario file {name} not found");
    }
    bail!(
        "unknown scenario `{name}`: built in are {}, or give a scenario file (FILE.toml)",
        list.join(", ")
    )
}

/// Re-checks `scenario` after its spec was changed (e.g. by a command-line override).
pub fn recheck(scenario: &Scenario, base: Option<&Path>, what: &str) -> Result<Scenario> {
    check(scenario.spec.clone(), &scenario.source, base)
        .map_err(|i| anyhow!("{what}: `{}`: {}", i.key, i.message))
}

/// Resolves a simulation scenario and applies `--duration`; an analysis is refused.
/// Returns the scenario and its file's directory (as [`resolve`]).
pub fn resolve_simulation(arg: &str, duration: Option<f64>) -> Result<(Scenario, Option<PathBuf>)> {
    let (mut scenario, base) = resolve(Some(arg))?;
    let Some(sim) = scenario.spec.simulation.as_mut() else {
        bail!(
            "`{}` is an analysis, not a simulation: it has no run to measure",
            scenario.spec.scenario.name
        );
    };
    if let Some(d) = duration {
        sim.duration = d;
        scenario = recheck(&scenario, base.as_deref(), &format!("--duration {d}"))?;
    }
    Ok((scenario, base))
}

/// Installs the SIGINT handler: the first SIGINT sets [`CANCEL`], a second ends the
/// process at once (exit code 130).
pub fn install_sigint() {
    let _ = ctrlc::set_handler(|| {
        if CANCEL.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
}
