//! `pathfollow sweep SCENARIO --samples N [--seed S] [--out DIR] [--duration S]
//! [--criterion-rms METRES] [--mass-range LO,HI] [--motor-range LO,HI]`: Monte Carlo over
//! the scenario's plant uncertainty ranges (`[plant] kind = "ranges"`, SPEC-NOTES §3) on
//! all cores, through the library [`pathfollow_sweep`]: the arguments become its
//! [`SweepSettings`], and it checks them, applies the ranges, runs (or resumes) the samples
//! and writes `sweep.json`, `samples.jsonl`, `table.csv` and `sweep_summary.json`.
//!
//! What stays here is the command's: the arguments, the SIGINT flag, the progress bar,
//! the printed summary and the histograms of the cross-track measures.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{Context, Result};
use pathfollow_report::histogram::{self, Histogram};
use pathfollow_sweep::{SweepSettings, SweepSummary};

use crate::resolve::{CANCEL, Interrupted, install_sigint, resolve};

/// What `sweep` was asked.
#[derive(Debug, Clone)]
pub struct SweepArgs {
    /// A built-in name or a scenario file.
    pub scenario: String,
    /// Number of samples N.
    pub samples: usize,
    /// The sweep's seed S.
    pub seed: u64,
    /// Output directory (default `out/sweep-<name>`).
    pub out: Option<PathBuf>,
    /// Override of `simulation.duration` (s).
    pub duration: Option<f64>,
    /// Success threshold on the cross-track RMS after convergence (m).
    pub criterion_rms: f64,
    /// Mass (and inertia) factor range.
    pub mass_range: Option<[f64; 2]>,
    /// Motor-constant factor range.
    pub motor_range: Option<[f64; 2]>,
    /// The transversal law's roots placed at −a (1/s).
    pub transversal_pole: Option<f64>,
}

/// Parses `LO,HI` (two numbers, LO ≤ HI) for `--mass-range` and `--motor-range`.
pub fn parse_range(s: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let [lo, hi] = parts.as_slice() else {
        return Err(format!("`{s}`: expected LO,HI (two factors, e.g. 0.7,1.3)"));
    };
    let num = |t: &str| {
        t.parse::<f64>()
            .map_err(|_| format!("`{t}` is not a number (expected LO,HI, e.g. 0.7,1.3)"))
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
        return Err(format!("`{s}`: need 0 < LO ≤ HI"));
    }
    Ok([lo, hi])
}

fn progress_bar(n: usize, done: usize, name: &str) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(n as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} samples, {elapsed} (ETA {eta})")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(format!("sweep {name}"));
    pb.set_position(done as u64);
    pb.reset_eta();
    pb
}

/// Complete lines of an earlier run's `samples.jsonl` (for the progress bar only; the
/// engine decides what is done).
fn lines_done(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("samples.jsonl")).map_or(0, |t| t.matches('\n').count())
}

fn mm(v: f64) -> String {
    format!("{:.3} mm", v * 1e3)
}

fn print_summary(s: &SweepSummary, n: usize, secs: f64) {
    say!(
        "{}: {} samples, success rate {:.1} % ({} of {n}; {} failed with an error) in {secs:.1} s on {} threads",
        s.sweep.scenario,
        n,
        100.0 * s.success_rate,
        s.successes,
        s.errors,
        rayon::current_num_threads()
    );
    say!("criterion: {}", s.sweep.criterion);
    for (key, what) in [
        ("cross_track_rms_after", "cross-track RMS after convergence"),
        ("cross_track_max_after", "cross-track max after convergence"),
        ("cross_track_max", "cross-track max"),
    ] {
        if let Some(m) = s.measures.get(key) {
            say!(
                "{what}: median {}, p95 {}, max {} ({} samples)",
                mm(m.median),
                mm(m.p95),
                mm(m.max),
                m.count
            );
        }
    }
}

/// Runs the sweep and writes its files.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    // The numbers first, before the scenario is loaded, as before the engine moved.
    pathfollow_sweep::check_counts(args.samples, args.criterion_rms)?;
    let settings = SweepSettings {
        scenario: resolve(Some(&args.scenario))?,
        scenario_arg: args.scenario.clone(),
        samples: args.samples,
        seed: args.seed,
        mass_range: args.mass_range,
        motor_range: args.motor_range,
        duration: args.duration,
        transversal_pole: args.transversal_pole,
        criterion_rms: args.criterion_rms,
    };
    let sweep = settings.prepare()?;
    let name = sweep.scenario().name().to_string();
    let sim = sweep.scenario().simulation()?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("sweep-{name}")));
    eprintln!(
        "sweep {name}: {} samples, seed {}, {} s each, on {} threads; {}",
        args.samples,
        args.seed,
        sim.duration,
        rayon::current_num_threads(),
        sweep.ranges()
    );
    install_sigint();
    let before = lines_done(&dir);
    let pb = progress_bar(args.samples, before.min(args.samples), &name);
    let reached = AtomicUsize::new(0);
    let criterion_rms = args.criterion_rms;
    let started = Instant::now();
    let result = sweep.run(
        &dir,
        |_, count| {
            reached.fetch_max(count, Ordering::Relaxed);
            pb.set_position(count as u64);
        },
        &CANCEL,
    );
    pb.finish_and_clear();
    let Some((records, summary)) = result? else {
        let k = reached.load(Ordering::Relaxed).max(before.min(args.samples));
        eprintln!(
            "interrupted after {k} of {} samples; rerun the same command to resume",
            args.samples
        );
        return Err(Interrupted.into());
    };
    let secs = started.elapsed().as_secs_f64();
    let mut written = vec!["table.csv".to_string(), "sweep_summary.json".to_string()];
    for (key, stem, title, threshold) in [
        (
            "cross_track_rms_after",
            "hist_cross_track_rms_after",
            "cross-track RMS after convergence",
            Some((
                criterion_rms * 1e3,
                format!("criterion {} mm", criterion_rms * 1e3),
            )),
        ),
        (
            "cross_track_max_after",
            "hist_cross_track_max_after",
            "cross-track max after convergence",
            None,
        ),
    ] {
        let values: Vec<f64> = records
            .iter()
            .map(|r| r.values.get(key).copied().flatten().map_or(f64::NAN, |v| v * 1e3))
            .collect();
        let h = Histogram {
            title: format!("{name}: {title}"),
            x_label: format!("{title} (mm)"),
            bins: (records.len() as f64).sqrt().ceil().clamp(5.0, 40.0) as usize,
            values,
            threshold,
        };
        histogram::write(&h, &dir, stem).with_context(|| format!("writing the histogram {stem}"))?;
        written.push(format!("{stem}.{{png,svg}}"));
    }
    print_summary(&summary, records.len(), secs);
    say!("wrote {}/{{{}}}", dir.display(), written.join(", "));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_and_bad_ones_are_explained() {
        assert_eq!(parse_range("0.7,1.3"), Ok([0.7, 1.3]));
        assert_eq!(parse_range(" 0.8 , 1.2 "), Ok([0.8, 1.2]));
        assert!(parse_range("1.3,0.7").unwrap_err().contains("LO ≤ HI"));
        assert!(parse_range("0.7").unwrap_err().contains("expected LO,HI"));
        assert!(parse_range("a,1").unwrap_err().contains("not a number"));
        assert!(parse_range("-1,1").is_err());
    }
}
