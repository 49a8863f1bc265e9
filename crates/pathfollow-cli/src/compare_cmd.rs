//! `pathfollow compare A B [...] [--out DIR] [--duration S] [--log] [--push F…,T0,D]`:
//! runs several scenarios (built-in names or files, e.g. controller variants of one
//! scenario) on all cores and overlays them as the thesis's Figures 3.2, 3.3 and 3.5 do:
//! the cross-track distance against time on one axes, and the output traces against the
//! path from above; with a table of their SPEC-NOTES §5 measures (`compare.csv`,
//! `compare.json`, and a markdown table on stdout). The numbers are the same as each
//! run's own `summary.json`.
//!
//! `--push FX,FY,FZ,T0,DURATION` gives every scenario the same `[simulation.push]` (a
//! force in N on the tool, world frame, from t0 for a duration in s) through the
//! scenario layer, which refuses it where a push does not apply; the table then gains
//! the push measures (`pathfollow::sim::disturbance`): the distance from the path in the
//! second before it, the largest distance from the path from its start on, and the time
//! until the tool is back within 0.1 mm of the path (for 0.2 s), and the overlays mark it.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use pathfollow::experiment::{self, Outcome, RunHooks};
use pathfollow::path::file::{AnyPath, PathVisitor};
use pathfollow::scenario::{Scenario, ScenarioError};
use pathfollow::sim::Log;
use pathfollow::sim::disturbance::{PushMeasures, RecoverySettings};
use pathfollow::sim::metrics::{Measures, cross_track_distances};
use pathfollow::system::PushSettings;
use pathfollow_report::from_log::path_polyline;
use pathfollow_report::overlay::{self, OverlayRun, PushMark};
use rayon::prelude::*;

use crate::output::{clear_earlier_run, files_in, record_run, write_atomic};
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
    /// The same push on every scenario (`--push`).
    pub push: Option<PushSettings>,
}

/// Parses `--push FX,FY,FZ,T0,DURATION`: the force (N, world frame; one entry per output
/// coordinate, three for a tool point), then its start t0 and duration (s). The count
/// of force entries is checked against each scenario's output when it is applied.
pub fn parse_push(text: &str) -> Result<PushSettings, String> {
    const FORM: &str = "FX,FY,FZ,T0,DURATION (force in N, world frame, then start and duration in s)";
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() < 3 {
        return Err(format!(
            "expected {FORM}, got {} comma-separated value{}",
            parts.len(),
            if parts.len() == 1 { "" } else { "s" }
        ));
    }
    let mut v = Vec::with_capacity(parts.len());
    for (i, p) in parts.iter().enumerate() {
        match p.parse::<f64>() {
            Ok(x) if x.is_finite() => v.push(x),
            _ => {
                return Err(format!(
                    "value {} `{p}` is not a finite number; expected {FORM}",
                    i + 1
                ));
            }
        }
    }
    let (duration, start) = (v[v.len() - 1], v[v.len() - 2]);
    v.truncate(v.len() - 2);
    if start < 0.0 {
        return Err(format!("the start T0 = {start} s is negative; expected {FORM}"));
    }
    if duration <= 0.0 {
        return Err(format!(
            "the DURATION {duration} s must be positive; expected {FORM}"
        ));
    }
    Ok(PushSettings {
        force: v,
        start,
        duration,
    })
}

/// `scenario` with `push` as its `[simulation.push]`, built again: the scenario layer
/// checks it (and refuses it where a push does not apply).
fn with_push(scenario: Scenario, push: &PushSettings) -> Result<Scenario> {
    scenario
        .edited(|spec| {
            if let Some(sim) = spec.simulation.as_mut() {
                sim.push = Some(push.clone());
            }
        })
        .with_context(|| {
            format!(
                "--push {},{},{}",
                push.force
                    .iter()
                    .map(|f| f.to_string())
                    .collect::<Vec<_>>()
                    .join(","),
                push.start,
                push.duration
            )
        })
}

/// One row of the table.
struct Row {
    label: String,
    source: String,
    measures: Measures,
    push: Option<PushMeasures>,
}

/// The push columns of `compare.csv`: name and how to read it (lengths in m, times in s).
/// A push column: its name and how to read it from the push measures.
type PushColumn = (&'static str, fn(&PushMeasures) -> f64);

const PUSH_COLUMNS: &[PushColumn] = &[
    ("push_start", |p| p.start),
    ("push_end", |p| p.end),
    ("push_before", |p| p.path.before),
    ("push_max", |p| p.path.max),
    ("push_max_time", |p| p.path.max_time),
    ("push_at_end", |p| p.path.at_push_end),
    ("push_max_after_end", |p| p.path.max_after_push),
    ("push_max_after_end_time", |p| p.path.max_after_push_time),
];

/// The recovery time as the table gives it: seconds, or `not recovered`.
fn recovery(p: &PushMeasures, format: impl Fn(f64) -> String) -> String {
    p.path
        .recovery_time
        .map_or_else(|| "not recovered".to_string(), format)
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
    ("iterations_mean", |m| m.iterations_mean.unwrap_or(f64::NAN)),
    ("iterations_max", |m| m.iterations_max.unwrap_or(f64::NAN)),
    ("segment_switches", |m| m.segment_switches.unwrap_or(f64::NAN)),
    ("damped_steps", |m| m.damped_steps as f64),
    ("settle_time", |m| m.settle_time),
];

/// A measure for the markdown table at `decimals`, "—" when the run has none (a speed
/// error without a speed reference, Algorithm 1 iterations of a timed tracker).
fn readable(v: Option<f64>, decimals: usize) -> String {
    v.filter(|v| v.is_finite())
        .map_or_else(|| "—".to_string(), |v| format!("{v:.decimals$}"))
}

/// Shortest text that parses back to the same `f64` (as serde_json writes it); empty
/// for NaN.
fn exact(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

/// `compare.csv`: one row per run, the measures with full precision; with a push, its
/// columns after them (`push_recovery_time` in s or `not recovered`).
fn table_csv(rows: &[Row]) -> String {
    let pushed = rows.iter().any(|r| r.push.is_some());
    let mut out = String::from("scenario,source");
    for (c, _) in COLUMNS {
        out.push(',');
        out.push_str(c);
    }
    if pushed {
        for (c, _) in PUSH_COLUMNS {
            out.push(',');
            out.push_str(c);
        }
        out.push_str(",push_recovery_time");
    }
    out.push('\n');
    for r in rows {
        out.push_str(&format!("{},\"{}\"", r.label, r.source.replace('"', "'")));
        for (_, get) in COLUMNS {
            out.push(',');
            out.push_str(&exact(get(&r.measures)));
        }
        if pushed {
            for (_, get) in PUSH_COLUMNS {
                out.push(',');
                out.push_str(&r.push.as_ref().map_or(String::new(), |p| exact(get(p))));
            }
            out.push(',');
            out.push_str(&r.push.as_ref().map_or(String::new(), |p| recovery(p, exact)));
        }
        out.push('\n');
    }
    out
}

/// The markdown table on stdout: the main measures in readable units; with a push, the
/// distance from the path before it, the largest from its start on and the recovery.
fn table_markdown(rows: &[Row]) -> String {
    let pushed = rows.iter().any(|r| r.push.is_some());
    let mut out = String::from(
        "| scenario | cross-track max (mm) | RMS after (mm) | max after (mm) | speed error RMS (m/s) | laps | \
         saturated (%) | joint-limit steps (after) | Alg. 1 iterations mean |",
    );
    if pushed {
        out.push_str(" before push (mm) | max from path after push (mm) | back within 0.1 mm (s) |");
    }
    out.push_str("\n|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    if pushed {
        out.push_str("---:|---:|---:|");
    }
    out.push('\n');
    for r in rows {
        let (label, m) = (&r.label, &r.measures);
        out.push_str(&format!(
            "| {label} | {:.3} | {:.4} | {:.4} | {} | {:.3} | {:.1} | {} ({}) | {} |",
            m.cross_track.max * 1e3,
            m.cross_track.rms_after * 1e3,
            m.cross_track.max_after * 1e3,
            readable(m.speed_error.map(|s| s.rms_after), 5),
            m.laps,
            m.saturated_fraction * 100.0,
            m.joint_limit_violations,
            m.joint_limit_violations_after,
            readable(m.iterations_mean, 2),
        ));
        if pushed {
            match &r.push {
                Some(p) => out.push_str(&format!(
                    " {:.4} | {:.3} | {} |",
                    p.path.before * 1e3,
                    p.path.max * 1e3,
                    recovery(p, |t| format!("{t:.3}"))
                )),
                None => out.push_str(" | | |"),
            }
        }
        out.push('\n');
    }
    out
}

/// What the overlays draw of one run.
fn overlay_run(label: &str, scenario: &Scenario, o: &Outcome) -> OverlayRun {
    let log = &o.log;
    let trace: Vec<[f64; 3]> = (0..log.len())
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
    let push = o.extras.push.as_ref().and_then(|m| {
        let settings = scenario.simulation().ok()?.push.as_ref()?;
        let k = log.time.iter().position(|t| *t >= m.start)?;
        let f = |i: usize| settings.force.get(i).copied().unwrap_or(0.0);
        Some(PushMark {
            start: m.start,
            end: m.end,
            force: [f(0), f(1), f(2)],
            at: trace[k],
        })
    });
    OverlayRun {
        label: label.to_string(),
        t: log.time.clone(),
        cross_track,
        trace,
        path,
        path_closed: closed,
        push,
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
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join("compare"));
    // The earlier comparison's files go first, also when this one is then refused.
    clear_earlier_run(&dir)?;
    let before = files_in(&dir);
    let result = compare_into(args, &dir);
    record_run(&dir, &before)?;
    result
}

/// [`compare`] into `dir`, cleared.
fn compare_into(args: &CompareArgs, dir: &Path) -> Result<()> {
    if args.scenarios.len() < 2 {
        bail!("compare needs at least two scenarios (names or files)");
    }
    let mut runs = Vec::new();
    for arg in &args.scenarios {
        let s = resolve_simulation(arg, args.duration).with_context(|| format!("scenario `{arg}`"))?;
        let s = match &args.push {
            Some(p) => with_push(s, p).with_context(|| format!("scenario `{arg}`"))?,
            None => s,
        };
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
    let dir = dir.to_path_buf();
    eprintln!(
        "comparing {} on {} threads …",
        labels.join(", "),
        rayon::current_num_threads()
    );
    if let Some(p) = &args.push {
        let r = RecoverySettings::default();
        // Times to the nanosecond: t0 + d without the float noise of the sum.
        let ns = |t: f64| (t * 1e9).round() / 1e9;
        eprintln!(
            "pushing every run: F = {:?} N ({:.3} N) over [{}, {}) s; back = within {} mm of the path for {} s",
            p.force,
            p.magnitude(),
            ns(p.start),
            ns(p.end()),
            r.tolerance * 1e3,
            r.hold
        );
    }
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
        rows.push(Row {
            label: label.clone(),
            source: s.source.clone(),
            measures: m,
            push: o.extras.push,
        });
    }
    let plots =
        overlay::write_overlays(&overlays, &dir, args.log_scale).context("writing the overlay plots")?;
    write_atomic(
        &dir.join("compare.json"),
        (serde_json::to_string_pretty(&serde_json::json!({
            "runs": measures_json,
            "push": args.push,
            "recovery": args.push.as_ref().map(|_| RecoverySettings::default()),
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
