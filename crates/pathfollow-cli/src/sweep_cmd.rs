//! `pathfollow sweep SCENARIO --samples N [--seed S] [--out DIR] [--duration S]
//! [--criterion-rms METRES] [--mass-range LO,HI] [--motor-range LO,HI]`: Monte Carlo over
//! the scenario's plant uncertainty ranges (`[plant] kind = "ranges"`, SPEC-NOTES §3) on
//! all cores, through the engine in [`crate::sweep`].
//!
//! Sample i runs the scenario with the plant drawn with seed
//! [`sweep::sample_seed`]`(S, i)` and records the SPEC-NOTES §5 measures. A sample succeeds
//! when its run finished, its cross-track RMS after convergence (t ≥ `outputs.settle_time`)
//! is below the criterion (default 2 mm) and no joint limit is violated after convergence.
//!
//! `--mass-range` / `--motor-range` turn a `perfect` or `explicit` plant into ranges (or
//! override a `ranges` plant's): the mass range applies to the link masses and the
//! rotational inertias (each drawn per body), the motor range to the motor constants K of
//! (2.5) (drawn per transmission). The other factors of an explicit plant stay as fixed
//! ranges [f, f]; its per-joint effects become ranges [min, max] over the joints, drawn
//! per joint.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use pathfollow::experiment::{self, RunHooks};
use pathfollow::scenario::built::Departure;
use pathfollow::scenario::spec::{EffectRangesSpec, PlantSpec, ScalingRangesSpec, ScenarioSpec};
use pathfollow_report::histogram::{self, Histogram};

use crate::resolve::{CANCEL, Interrupted, install_sigint, resolve_simulation};
use crate::sweep::{self, SampleRecord, SweepHeader, SweepSummary};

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

/// [min, max] of per-joint values; none: [0, 0] (no effect).
fn span(v: &[f64]) -> [f64; 2] {
    if v.is_empty() {
        return [0.0, 0.0];
    }
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    [lo, hi]
}

/// Makes the spec's plant a `ranges` plant with the overrides; fails when it is not one
/// and no override is given. Returns a line describing the ranges.
fn apply_ranges(spec: &mut ScenarioSpec, mass: Option<[f64; 2]>, motor: Option<[f64; 2]>) -> Result<String> {
    let name = spec.scenario.name.clone();
    let overridden = mass.is_some() || motor.is_some();
    if matches!(spec.plant, Some(PlantSpec::Kinematic { .. })) {
        bail!(
            "scenario `{name}` has a kinematic plant (velocity or position commands): it has no masses or motor \
             constants for a sweep to draw"
        );
    }
    let (mut scaling, effects, seed, base, note) = match spec.plant.take() {
        Some(PlantSpec::Ranges {
            scaling,
            effects,
            seed,
            base,
        }) => (scaling, effects, seed, base, String::new()),
        other if !overridden => {
            let kind = match other {
                Some(PlantSpec::Explicit { .. }) => "explicit",
                _ => "perfect",
            };
            bail!(
                "scenario `{name}` has plant kind `{kind}`, not `ranges`: a sweep draws its plants from \
                 [plant] kind = \"ranges\"; give --mass-range LO,HI and/or --motor-range LO,HI to sweep \
                 around it, or write a scenario file with ranges"
            );
        }
        None | Some(PlantSpec::Perfect) | Some(PlantSpec::Kinematic { .. }) => (
            ScalingRangesSpec::default(),
            EffectRangesSpec::default(),
            0,
            None,
            String::from(" (the perfect plant otherwise)"),
        ),
        Some(PlantSpec::Explicit {
            scaling,
            effects,
            base,
        }) => {
            if scaling.alternating_error.is_some() {
                bail!(
                    "scenario `{name}` has an alternating inertial error (plant.scaling.alternating_error), \
                     which ranges cannot express: write a scenario file with [plant] kind = \"ranges\""
                );
            }
            let f = |x: f64| [x, x];
            (
                ScalingRangesSpec {
                    mass: f(scaling.mass),
                    inertia: f(scaling.inertia),
                    com: f(scaling.com),
                    motor_gain: f(scaling.motor_gain),
                    motor_inertia: f(scaling.motor_inertia),
                    damping: f(scaling.damping),
                },
                EffectRangesSpec {
                    viscous: span(&effects.viscous),
                    coulomb: span(&effects.coulomb),
                    deadband: span(&effects.deadband),
                    lag: effects.lag.as_deref().map(span),
                },
                0,
                base,
                String::from(
                    " (the explicit plant's other factors fixed; its per-joint effects drawn per joint \
                     from [min, max] over the joints)",
                ),
            )
        }
    };
    if let Some(m) = mass {
        scaling.mass = m;
        scaling.inertia = m;
    }
    if let Some(k) = motor {
        scaling.motor_gain = k;
    }
    let r = |v: [f64; 2]| format!("[{}, {}]", v[0], v[1]);
    let line = format!(
        "plant ranges: mass {}, inertia {}, com {}, motor gain {}, motor inertia {}, damping {}; \
         viscous {}, coulomb {}, deadband {}{note}",
        r(scaling.mass),
        r(scaling.inertia),
        r(scaling.com),
        r(scaling.motor_gain),
        r(scaling.motor_inertia),
        r(scaling.damping),
        r(effects.viscous),
        r(effects.coulomb),
        r(effects.deadband),
    );
    spec.plant = Some(PlantSpec::Ranges {
        scaling,
        effects,
        seed,
        base,
    });
    Ok(line)
}

/// The measures of one sample, flattened (SPEC-NOTES §5; lengths in m). Nothing that
/// depends on wall time, so that a resumed sweep's table is byte-identical.
fn sample_values(m: &pathfollow::sim::metrics::Measures) -> BTreeMap<String, Option<f64>> {
    let fin = |v: f64| v.is_finite().then_some(v);
    let mut v = BTreeMap::new();
    let mut put = |k: &str, x: f64| {
        v.insert(k.to_string(), fin(x));
    };
    put("cross_track_rms_after", m.cross_track.rms_after);
    put("cross_track_max_after", m.cross_track.max_after);
    put("cross_track_rms", m.cross_track.rms);
    put("cross_track_max", m.cross_track.max);
    put(
        "speed_error_rms_after",
        m.speed_error.map_or(f64::NAN, |s| s.rms_after),
    );
    put("laps", m.laps);
    put("joint_limit_violations", m.joint_limit_violations as f64);
    put(
        "joint_limit_violations_after",
        m.joint_limit_violations_after as f64,
    );
    put("worst_joint_excess", m.worst_joint_excess);
    put("saturated_fraction", m.saturated_fraction);
    put("iterations_mean", m.iterations_mean.unwrap_or(f64::NAN));
    put("iterations_max", m.iterations_max.unwrap_or(f64::NAN));
    put("damped_steps", m.damped_steps as f64);
    v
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
/// The most samples of one sweep: ten million records of ~20 measures are a few GB.
const MAX_SAMPLES: usize = 10_000_000;

pub fn sweep(args: &SweepArgs) -> Result<()> {
    if args.samples == 0 {
        bail!("--samples must be at least 1");
    }
    if args.samples > MAX_SAMPLES {
        bail!(
            "--samples {}: more than the {MAX_SAMPLES} one machine's sweep takes (its table is kept in \
             memory); split it by --seed",
            args.samples
        );
    }
    if !(args.criterion_rms.is_finite() && args.criterion_rms > 0.0) {
        bail!("--criterion-rms must be a positive length in metres (e.g. 0.002)");
    }
    let scenario = resolve_simulation(&args.scenario, args.duration)?;
    let mut spec = scenario.spec.clone();
    let ranges = apply_ranges(&mut spec, args.mass_range, args.motor_range)?;
    let scenario = scenario
        .edited(|s| *s = spec)
        .context("the sweep's plant ranges")?;
    let name = scenario.name().to_string();
    let sim = scenario.simulation()?;
    let settle = sim.measures.settle_time;
    let mut what = args.scenario.clone();
    if let Some([lo, hi]) = args.mass_range {
        what.push_str(&format!(" --mass-range {lo},{hi}"));
    }
    if let Some([lo, hi]) = args.motor_range {
        what.push_str(&format!(" --motor-range {lo},{hi}"));
    }
    if let Some(d) = args.duration {
        what.push_str(&format!(" --duration {d}"));
    }
    let criterion = format!(
        "success = the run finished, the cross-track RMS after convergence (t ≥ settle_time = {settle} s) \
         is below {} mm, and no joint limit is violated after convergence",
        args.criterion_rms * 1e3
    );
    let header = SweepHeader {
        scenario: what,
        samples: args.samples,
        seed: args.seed,
        criterion,
        version: env!("CARGO_PKG_VERSION").to_string(),
    };
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("sweep-{name}")));
    eprintln!(
        "sweep {name}: {} samples, seed {}, {} s each, on {} threads; {ranges}",
        args.samples,
        args.seed,
        sim.duration,
        rayon::current_num_threads()
    );
    install_sigint();
    let before = lines_done(&dir);
    let pb = progress_bar(args.samples, before.min(args.samples), &name);
    let reached = AtomicUsize::new(0);
    let criterion_rms = args.criterion_rms;
    let started = Instant::now();
    let sample = |index: usize, seed: u64| -> SampleRecord {
        let mut s = scenario.clone();
        if let Ok(sim) = s.simulation_mut()
            && let Departure::Ranges { seed: at, .. } = &mut sim.plant.departure
        {
            *at = seed;
        }
        let failed = |e: String| SampleRecord {
            index,
            seed,
            success: false,
            values: BTreeMap::new(),
            error: Some(e),
        };
        // A panic in one sample is a bug, recorded as that sample's failure (the hook in
        // main has printed it); the other samples go on.
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            experiment::run(&s, RunHooks::default())
        }));
        let Ok(run) = run else {
            return failed("internal error: the run panicked".into());
        };
        match run {
            Ok(outcome) => match outcome.measures {
                Some(m) => {
                    let success =
                        m.cross_track.rms_after < criterion_rms && m.joint_limit_violations_after == 0;
                    SampleRecord {
                        index,
                        seed,
                        success,
                        values: sample_values(&m),
                        error: None,
                    }
                }
                None => failed("the run has no SPEC-NOTES §5 measures".into()),
            },
            Err(e) => failed(e.to_string()),
        }
    };
    let result = sweep::run_sweep(
        &dir,
        &header,
        sample,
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

    #[test]
    fn an_explicit_plant_becomes_ranges_around_it() {
        let mut spec = pathfollow::scenario::builtin::find("S3")
            .expect("S3")
            .load()
            .expect("loads")
            .spec;
        let err = apply_ranges(&mut spec.clone(), None, None).expect_err("explicit without flags");
        assert!(err.to_string().contains("plant kind `explicit`"), "{err}");
        apply_ranges(&mut spec, Some([0.7, 1.3]), Some([0.8, 1.2])).expect("override");
        let Some(PlantSpec::Ranges { scaling, effects, .. }) = spec.plant else {
            panic!("not ranges: {:?}", spec.plant);
        };
        assert_eq!(scaling.mass, [0.7, 1.3]);
        assert_eq!(scaling.inertia, [0.7, 1.3]);
        assert_eq!(scaling.motor_gain, [0.8, 1.2]);
        assert_eq!(scaling.damping, [1.2, 1.2], "S3's fixed damping factor kept");
        assert_eq!(
            effects.viscous,
            [0.2, 0.5],
            "S3's per-joint viscous friction spans 0.2–0.5"
        );
        assert_eq!(effects.deadband, [1.0, 1.0]);
    }
}
