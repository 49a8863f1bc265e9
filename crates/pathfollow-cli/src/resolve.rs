//! What the scenario-running subcommands share: resolving a built-in name or a scenario
//! file to a built [`Scenario`], the `--duration` override, and the SIGINT flag.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};
use pathfollow::scenario::load::load_file;
use pathfollow::scenario::{Scenario, builtin};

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

/// Resolves the argument: a built-in name (default S3), else a scenario file.
pub fn resolve(arg: Option<&str>) -> Result<Scenario> {
    let name = arg.unwrap_or(builtin::DEFAULT);
    if let Some(b) = builtin::find(name) {
        return Ok(b.load()?);
    }
    let file = Path::new(name);
    if file.is_file() {
        return Ok(load_file(file)?);
    }
    if file.exists() {
        bail!("{name} is not a scenario file: it is a directory or another kind of file");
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

/// `scenario` with `--duration d` ([`Scenario::with_duration`]), or unchanged.
pub fn with_duration(scenario: Scenario, duration: Option<f64>) -> Result<Scenario> {
    let Some(d) = duration else {
        return Ok(scenario);
    };
    if scenario.spec.simulation.is_none() {
        bail!(
            "--duration applies to simulations; `{}` is an analysis",
            scenario.name()
        );
    }
    scenario
        .with_duration(d)
        .with_context(|| format!("--duration {d}"))
}

/// Resolves a simulation scenario and applies `--duration`; an analysis is refused.
pub fn resolve_simulation(arg: &str, duration: Option<f64>) -> Result<Scenario> {
    let scenario = resolve(Some(arg))?;
    scenario.simulation()?;
    with_duration(scenario, duration)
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
