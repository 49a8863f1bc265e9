//! The built-in scenarios: TOML files embedded in the library
//! (`crates/pathfollow/scenarios/*.toml`). Running a built-in parses its embedded text
//! exactly as `pathfollow run FILE.toml` parses a file, so a built-in and the file
//! `pathfollow scenario show NAME` prints are the same scenario by construction. Adding
//! one is its file and one line in [`BUILTINS`].

use super::ScenarioError;
use super::built::Scenario;
use super::load::parse;
use super::spec::ScenarioSpec;
use crate::source::SpecError;

/// A built-in scenario: its name and embedded file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Builtin {
    /// The name `pathfollow run NAME` takes.
    pub name: &'static str,
    /// The TOML text (what `scenario show` prints).
    pub text: &'static str,
}

/// `NAME => "file.toml"`, one line each, in the order `pathfollow list` prints them.
macro_rules! builtins {
    ($($name:literal => $file:literal),* $(,)?) => {
        /// Every built-in, in the order `pathfollow list` prints them.
        pub const BUILTINS: &[Builtin] = &[
            $(Builtin { name: $name, text: include_str!(concat!("../../scenarios/", $file)) }),*
        ];
    };
}

builtins! {
    "S1" => "s1.toml",
    "S1-pd" => "s1-pd.toml",
    "S2" => "s2.toml",
    "S2-pid" => "s2-pid.toml",
    "S3" => "s3.toml",
    "S3-high" => "s3-high.toml",
    "S4" => "s4.toml",
    "S5" => "s5.toml",
    "S6" => "s6.toml",
    "S7" => "s7.toml",
    "S7-rho0" => "s7-rho0.toml",
    "S7-error" => "s7-error.toml",
    "S8" => "s8.toml",
    "S8-error" => "s8-error.toml",
    "S9-90" => "s9-90.toml",
    "S9-160" => "s9-160.toml",
    "Panda" => "panda.toml",
    "Panda-reach" => "panda-reach.toml",
    "Panda-voltage" => "panda-voltage.toml",
    "Panda-osc" => "panda-osc.toml",
    "Panda-fast" => "panda-fast.toml",
    "Panda-glue" => "panda-glue.toml",
    "UR5" => "ur5.toml",
    "UR5-voltage" => "ur5-voltage.toml",
    "UR5-velocity" => "ur5-velocity.toml",
    "UR5-glue" => "ur5-glue.toml",
    "Kinova" => "kinova.toml",
    "UR5-husky" => "ur5-husky.toml",
}

/// The default scenario of `pathfollow run`.
pub const DEFAULT: &str = "S3";

/// The built-in called `name` (exact match).
pub fn find(name: &str) -> Option<&'static Builtin> {
    BUILTINS.iter().find(|b| b.name == name)
}

impl Builtin {
    /// Parses and builds the embedded file (source `builtin:NAME`).
    pub fn load(&self) -> Result<Scenario, SpecError> {
        parse(&format!("builtin:{}", self.name), self.text, None)
    }
}

/// The built-in called `name`, or the error that lists the built-ins.
pub fn get(name: &str) -> Result<&'static Builtin, ScenarioError> {
    find(name).ok_or_else(|| ScenarioError::UnknownBuiltin {
        name: name.to_string(),
        known: BUILTINS.iter().map(|b| b.name).collect::<Vec<_>>().join(", "),
    })
}

/// Loads and builds a built-in by name.
pub fn load(name: &str) -> Result<Scenario, ScenarioError> {
    Ok(get(name)?.load()?)
}

/// The spec of a built-in, to edit and build with [`super::load::from_spec`] (or use
/// [`Scenario::edited`] on the loaded built-in).
pub fn spec(name: &str) -> Result<ScenarioSpec, ScenarioError> {
    Ok(load(name)?.spec)
}
