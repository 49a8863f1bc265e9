//! The figures and `report.html` of a simulated run (issue 6): the record of
//! `pathfollow_report::from_scenario` (the scenario's robot, mounted on its base for a
//! mobile manipulator, its path and the run's log), drawn by `pathfollow-report`.

use std::path::Path;

use anyhow::{Context, Result};
use pathfollow::experiment::Outcome;
use pathfollow::scenario::Scenario;
use pathfollow_report::from_scenario::record;
use pathfollow_report::{ReportFiles, ReportOptions, write_report};

/// Writes the figures (PNG, SVG) and last `report.html` into `dir`, or returns `None`
/// when the scenario has no arm or no path to draw.
pub fn write(
    scenario: &Scenario,
    outcome: &Outcome,
    summary: &serde_json::Value,
    dir: &Path,
) -> Result<Option<ReportFiles>> {
    let options = ReportOptions::default();
    let Some(record) =
        record(scenario, outcome, summary, options.max_frames).context("the report's record")?
    else {
        return Ok(None);
    };
    let files = write_report(&record, dir, &options)
        .with_context(|| format!("writing the report into {}", dir.display()))?;
    Ok(Some(files))
}
