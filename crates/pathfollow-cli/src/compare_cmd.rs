//! `pathfollow compare A B [...] [--out DIR] [--duration S] [--log]`: runs several
//! scenarios (built-in names or files, e.g. controller variants of one scenario) on all
//! cores and overlays them as the thesis's Figures 3.2, 3.3 and 3.5 do: the cross-track
//! distance against time on one axes, and the output traces against the path from above;
//! with a table of their SPEC-NOTES §5 measures (`compare.csv`, `compare.json`, and a
//! markdown table on stdout). The numbers are the same as each run's own `summary.json`.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use pathfollow::experiment::{self, Outcome, RunHooks};
use pathfollow::path::file::{AnyPath, PathVisitor};
use pathfollow::scenario::{Scenario, ScenarioError};
use pathfollow::sim::Log;
use pathfollow::sim::metrics::{Measures, cross_track_distances};
use pathfollow_report::from_log::path_polyline;
use pathfollow_report::overlay::{self, OverlayRun};
use rayon::prelude::*;

use crate::output::write_atomic;
use crate::resolve::{CANCEL, Interrupted, install_sigint, resolve_simulation};

/// What `compare` was asked.
#[derive(Debug, Clone)]
pub struct CompareArgs {
    /// Built-in names or scenario files (at least two).
    pub scenarios: Vec<String>,
    /// Output directory (default `out/compare`).
    pub out: Option<PathBuf>,
    /// Override of every scenario's `simulation.duration` (s).
    pub duration: Option<f64>,
    /// Cross-track distance on a log scale.
    pub log_scale: bool,
}

/// The table's columns: name and how to read it from the measures (lengths in m).
type Column = (&'static str, fn(&Measures) -> f64);

const COLUMNS: &[Column] = &[
    ("cross_track_max", |m| m.cross_track.max),
    ("cross_track_rms", |m| m.cross_track.rms),
    ("cross_track_max_after", |m| m.cross_track.max_after),
    ("cross_track_rms_after", |m| m.cross_track.rms_after),
    ("speed_error_rms_after", |m| {
        m.speed_error.map_or(f64::NAN, |s| s.rms_after)
    }),
    ("laps", |m| m.laps),
    ("joint_limit_violations", |m| m.joint_limit_violations as f64),
    ("joint_limit_violations_after", |m| {
        m.joint_limit_violations_after as f64
    }),
    ("worst_joint_excess", |m| m.worst_joint_excess),
    ("saturated_fraction", |m| m.saturated_fraction),
    ("iterations_mean", |m| m.iterations_mean),
    ("iterations_max", |m| m.iterations_max),
    ("segment_switches", |m| m.segment_switches),
    ("damped_steps", |m| m.damped_steps as f64),
    ("settle_time", |m| m.settle_time),
];

/// Shortest text that parses back to the same `f64` (as serde_json writes it); empty
/// for NaN.
fn exact(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

/// `compare.csv`: one row per run, the measures with full precision.
fn table_csv(rows: &[(String, String, Measures)]) -> String {
    let mut out = String::from("scenario,source");
    for (c, _) in COLUMNS {
        out.push(',');
        out.push_str(c);
    }
    out.push('\n');
    for (label, source, m) in rows {
        out.push_str(&format!("{label},\"{}\"", source.replace('"', "'")));
        for (_, get) in COLUMNS {
            out.push(',');
            out.push_str(&exact(get(m)));
        }
        out.push('\n');
    }
    out
}

/// The markdown table on stdout: the main measures in readable units.
fn table_markdown(rows: &[(String, String, Measures)]) -> String {
    let mut out = String::from(
        "| scenario | cross-track max (mm) | RMS after (mm) | max after (mm) | speed error RMS (m/s) | laps | \
         saturated (%) | joint-limit steps (after) | Alg. 1 iterations mean |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for (label, _, m) in rows {
        out.push_str(&format!(
            "| {label} | {:.3} | {:.4} | {:.4} | {:.5} | {:.3} | {:.1} | {} ({}) | {:.2} |\n",
            m.cross_track.max * 1e3,
            m.cross_track.rms_after * 1e3,
            m.cross_track.max_after * 1e3,
            m.speed_error.map_or(f64::NAN, |s| s.rms_after),
            m.laps,
            m.saturated_fraction * 100.0,
            m.joint_limit_violations,
            m.joint_limit_violations_after,
            m.iterations_mean,
        ));
    }
    out
}

/// What the overlays draw of one run.
fn overlay_run(label: &str, scenario: &Scenario, o: &Outcome) -> OverlayRun {
    let log = &o.log;
    let trace = (0..log.len())
        .map(|k| {
            let y = log.output(k);
            let at = |i: usize| y.get(i).copied().unwrap_or(0.0);
            [at(0), at(1), if log.output_dim >= 3 { at(2) } else { 0.0 }]
        })
        .collect();
    let loaded = scenario.simulation().ok().and_then(|sim| sim.path.loaded());
    let (path, closed, cross_track) = match loaded {
        Some(p) => p.path.visit(Traced(log)),
        None => (Vec::new(), false, log.channel("distance").unwrap_or_default()),
    };
    OverlayRun {
        label: label.to_string(),
        t: log.time.clone(),
        cross_track,
        trace,
        path,
        path_closed: closed,
    }
}

/// The path as a polyline and the distance of each logged output to it.
struct Traced<'a>(&'a Log);

impl PathVisitor for Traced<'_> {
    type Output = (Vec<[f64; 3]>, bool, Vec<f64>);
    fn visit<const P: usize>(self, path: &AnyPath<P>) -> Self::Output {
        let (pts, closed) = path_polyline(path.curve(), 64);
        let d = if self.0.output_dim >= P {
            cross_track_distances::<P, _>(self.0, path.curve())
        } else {
            Vec::new()
        };
        (pts, closed, d)
    }
}

/// Runs the scenarios and writes the table and the overlays.
pub fn compare(args: &CompareArgs) -> Result<()> {
    if args.scenarios.len() < 2 {
        bail!("compare needs at least two scenarios (names or files)");
    }
    let mut runs = Vec::new();
    for arg in &args.scenarios {
        let s = resolve_simulation(arg, args.duration).with_context(|| format!("scenario `{arg}`"))?;
        runs.push(s);
    }
    // Labels: the scenario names, made unique by a suffix when one repeats.
    let mut labels: Vec<String> = Vec::new();
    for s in &runs {
        let name = &s.spec.scenario.name;
        let n = labels
            .iter()
            .filter(|l| *l == name || l.starts_with(&format!("{name}#")))
            .count();
        labels.push(if n == 0 {
            name.clone()
        } else {
            format!("{name}#{}", n + 1)
        });
    }
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join("compare"));
    for old in ["compare.csv", "compare.json"] {
        match std::fs::remove_file(dir.join(old)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(e).with_context(|| format!("removing the old {}/{old}", dir.display()));
            }
            _ => {}
        }
    }
    eprintln!(
        "comparing {} on {} threads …",
        labels.join(", "),
        rayon::current_num_threads()
    );
    install_sigint();
    let outcomes: Vec<Result<Outcome, ScenarioError>> = runs
        .par_iter()
        .map(|s| {
            experiment::run(
                s,
                RunHooks {
                    progress: None,
                    cancel: Some(&CANCEL),
                },
            )
        })
        .collect();
    let mut rows = Vec::new();
    let mut overlays = Vec::new();
    let mut measures_json = Vec::new();
    for ((label, s), o) in labels.iter().zip(&runs).zip(outcomes) {
        let o = match o {
            Ok(o) => o,
            Err(ScenarioError::Interrupted { t }) => {
                eprintln!("interrupted at t = {t:.2} s of {label}: no compare.csv written");
                return Err(Interrupted.into());
            }
            Err(e) => return Err(e).with_context(|| format!("running {label}")),
        };
        let Some(m) = o.measures.clone() else {
            bail!("{label} has no SPEC-NOTES §5 measures (its path is not a curve): nothing to compare");
        };
        overlays.push(overlay_run(label, s, &o));
        measures_json.push(serde_json::json!({
            "scenario": label,
            "source": s.source,
            "measures": m,
            "extras": o.extras,
        }));
        rows.push((label.clone(), s.source.clone(), m));
    }
    let plots =
        overlay::write_overlays(&overlays, &dir, args.log_scale).context("writing the overlay plots")?;
    write_atomic(
        &dir.join("compare.json"),
        (serde_json::to_string_pretty(&serde_json::json!({
            "runs": measures_json,
            "version": env!("CARGO_PKG_VERSION"),
        }))? + "\n")
            .as_bytes(),
    )?;
    write_atomic(&dir.join("compare.csv"), table_csv(&rows).as_bytes())?;
    print!("{}", table_markdown(&rows));
    let names: Vec<String> = plots
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    say!(
        "wrote {}/{{compare.csv, compare.json, {}}}",
        dir.display(),
        names.join(", ")
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_numbers_round_trip() {
        for v in [0.1 + 0.2, 1.0 / 3.0, 2.5e-7, 12345.678901234567, 0.0] {
            assert_eq!(exact(v).parse::<f64>().expect("parses"), v);
        }
        assert_eq!(exact(f64::NAN), "");
    }
}
