//! The built-in scenarios: TOML files embedded in the library
//! (`crates/pathfollow/scenarios/*.toml`). Running a built-in parses its embedded text
//! exactly as `pathfollow run FILE.toml` parses a file, so a built-in and the file
//! `pathfollow scenario show NAME` prints are the same scenario by construction.

use super::load::{Scenario, SpecError, parse};

/// A built-in scenario: its name and embedded file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Builtin {
    /// The name `pathfollow run NAME` takes.
    pub name: &'static str,
    /// The TOML text (what `scenario show` prints).
    pub text: &'static str,
}

/// Every built-in, in the order `pathfollow list` prints them.
pub const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "S1",
        text: include_str!("../../scenarios/s1.toml"),
    },
    Builtin {
        name: "S1-pd",
        text: include_str!("../../scenarios/s1-pd.toml"),
    },
    Builtin {
        name: "S2",
        text: include_str!("../../scenarios/s2.toml"),
    },
    Builtin {
        name: "S2-pid",
        text: include_str!("../../scenarios/s2-pid.toml"),
    },
    Builtin {
        name: "S3",
        text: include_str!("../../scenarios/s3.toml"),
    },
    Builtin {
        name: "S3-high",
        text: include_str!("../../scenarios/s3-high.toml"),
    },
    Builtin {
        name: "S4",
        text: include_str!("../../scenarios/s4.toml"),
    },
    Builtin {
        name: "S5",
        text: include_str!("../../scenarios/s5.toml"),
    },
    Builtin {
        name: "S6",
        text: include_str!("../../scenarios/s6.toml"),
    },
    Builtin {
        name: "S7",
        text: include_str!("../../scenarios/s7.toml"),
    },
    Builtin {
        name: "S7-rho0",
        text: include_str!("../../scenarios/s7-rho0.toml"),
    },
    Builtin {
        name: "S7-error",
        text: include_str!("../../scenarios/s7-error.toml"),
    },
    Builtin {
        name: "S8",
        text: include_str!("../../scenarios/s8.toml"),
    },
    Builtin {
        name: "S8-error",
        text: include_str!("../../scenarios/s8-error.toml"),
    },
    Builtin {
        name: "S9-90",
        text: include_str!("../../scenarios/s9-90.toml"),
    },
    Builtin {
        name: "S9-160",
        text: include_str!("../../scenarios/s9-160.toml"),
    },
    Builtin {
        name: "Panda",
        text: include_str!("../../scenarios/panda.toml"),
    },
    Builtin {
        name: "UR5",
        text: include_str!("../../scenarios/ur5.toml"),
    },
    Builtin {
        name: "UR5-husky",
        text: include_str!("../../scenarios/ur5-husky.toml"),
    },
];

/// The default scenario of `pathfollow run`.
pub const DEFAULT: &str = "S3";

/// The built-in called `name` (exact match).
pub fn find(name: &str) -> Option<&'static Builtin> {
    BUILTINS.iter().find(|b| b.name == name)
}

impl Builtin {
    /// Parses and checks the embedded file (source `builtin:NAME`).
    pub fn load(&self) -> Result<Scenario, SpecError> {
        parse(&format!("builtin:{}", self.name), self.text, None)
    }
}

/// Loads a built-in by name; an unknown name is a [`super::ScenarioError::Setup`] that
/// lists the built-ins.
pub fn load(name: &str) -> Result<Scenario, super::ScenarioError> {
    let b = find(name).ok_or_else(|| {
        let names: Vec<&str> = BUILTINS.iter().map(|b| b.name).collect();
        super::ScenarioError::Setup(format!(
            "unknown scenario `{name}`: built in are {}",
            names.join(", ")
        ))
    })?;
    b.load().map_err(|e| super::ScenarioError::Setup(e.to_string()))
}
