//! The scenario part of a sweep: what is asked ([`SweepSettings`]), checked and prepared
//! into a [`Sweep`] that runs sample i with its seed — on all cores into a directory
//! ([`Sweep::run`]), or a batch of indices for another driver ([`Sweep::run_batch`]).
//!
//! Sample i runs the scenario with the plant drawn with seed
//! [`sample_seed`]`(S, i)` and records the SPEC-NOTES §5 measures. A sample succeeds when
//! its run finished, its cross-track RMS after convergence (t ≥ `outputs.settle_time`) is
//! below the criterion (default 2 mm) and no joint limit is violated after convergence.
//!
//! The mass and motor ranges turn a `perfect` or `explicit` plant into ranges (or override
//! a `ranges` plant's): the mass range applies to the link masses and the rotational
//! inertias (each drawn per body), the motor range to the motor constants K of (2.5)
//! (drawn per transmission). The other factors of an explicit plant stay as fixed ranges
//! [f, f]; its per-joint effects become ranges [min, max] over the joints, drawn per joint.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;

use pathfollow::experiment::{self, RunHooks};
use pathfollow::scenario::Scenario;
use pathfollow::scenario::built::Departure;
use pathfollow::scenario::spec::{EffectRangesSpec, PlantSpec, ScalingRangesSpec, ScenarioSpec};
use rayon::prelude::*;

use crate::SweepError;
use crate::engine::{self, SampleRecord, SweepHeader, SweepSummary, sample_seed};

/// The most samples of one sweep: ten million records of ~20 measures are a few GB.
pub const MAX_SAMPLES: usize = 10_000_000;

/// The default success threshold on the cross-track RMS after convergence: 2 mm.
pub const DEFAULT_CRITERION_RMS: f64 = 0.002;

/// The default seed S.
pub const DEFAULT_SEED: u64 = 1;

/// What a sweep is asked: `pathfollow sweep`'s arguments, or the Python package's.
#[derive(Debug, Clone)]
pub struct SweepSettings {
    /// The scenario as loaded (before the duration override and the ranges).
    pub scenario: Scenario,
    /// The scenario as named: a built-in name or a scenario file, as given (it heads
    /// [`SweepHeader::scenario`], so a resumed sweep must name it the same way).
    pub scenario_arg: String,
    /// Number of samples N (1 to [`MAX_SAMPLES`]).
    pub samples: usize,
    /// The sweep's seed S.
    pub seed: u64,
    /// Mass (and inertia) factor range [LO, HI], 0 < LO ≤ HI.
    pub mass_range: Option<[f64; 2]>,
    /// Motor-constant factor range [LO, HI], 0 < LO ≤ HI.
    pub motor_range: Option<[f64; 2]>,
    /// Override of `simulation.duration` (s).
    pub duration: Option<f64>,
    /// The transversal law's roots all placed at −a (1/s): `TransversalLaw::with_pole`
    /// (or the velocity law's) instead of the scenario's gains.
    pub transversal_pole: Option<f64>,
    /// Success threshold on the cross-track RMS after convergence (m).
    pub criterion_rms: f64,
}

impl SweepSettings {
    /// `samples` samples of `scenario` (named `scenario_arg`) with the defaults: seed
    /// [`DEFAULT_SEED`], criterion [`DEFAULT_CRITERION_RMS`], no ranges, no override.
    pub fn new(scenario: Scenario, scenario_arg: impl Into<String>, samples: usize) -> Self {
        Self {
            scenario,
            scenario_arg: scenario_arg.into(),
            samples,
            seed: DEFAULT_SEED,
            mass_range: None,
            motor_range: None,
            duration: None,
            transversal_pole: None,
            criterion_rms: DEFAULT_CRITERION_RMS,
        }
    }

    /// Checks the numbers: N, the criterion and the ranges (not the scenario: that is
    /// [`SweepSettings::prepare`]'s).
    pub fn validate(&self) -> Result<(), SweepError> {
        check_counts(self.samples, self.criterion_rms)?;
        for (flag, range) in [("mass-range", self.mass_range), ("motor-range", self.motor_range)] {
            if let Some([lo, hi]) = range
                && !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi)
            {
                return Err(SweepError::BadRange { flag, lo, hi });
            }
        }
        if let Some(a) = self.transversal_pole
            && !(a.is_finite() && a > 0.0)
        {
            return Err(SweepError::BadPole { pole: a });
        }
        Ok(())
    }

    /// Checks the settings and prepares the sweep: the scenario must be a simulation; the
    /// duration override and the ranges are applied to it and it is built again; the
    /// header and the criterion are fixed.
    pub fn prepare(&self) -> Result<Sweep, SweepError> {
        self.validate()?;
        self.scenario.simulation()?;
        let scenario = with_duration(self.scenario.clone(), self.duration)?;
        let mut spec = scenario.spec.clone();
        let ranges = apply_ranges(&mut spec, self.mass_range, self.motor_range)?;
        if let Some(a) = self.transversal_pole {
            place_transversal_pole(&mut spec, a)?;
        }
        let scenario = scenario.edited(|s| *s = spec).map_err(SweepError::Ranges)?;
        let settle = scenario.simulation()?.measures.settle_time;
        let mut what = self.scenario_arg.clone();
        if let Some([lo, hi]) = self.mass_range {
            what.push_str(&format!(" --mass-range {lo},{hi}"));
        }
        if let Some([lo, hi]) = self.motor_range {
            what.push_str(&format!(" --motor-range {lo},{hi}"));
        }
        if let Some(d) = self.duration {
            what.push_str(&format!(" --duration {d}"));
        }
        if let Some(a) = self.transversal_pole {
            what.push_str(&format!(" --transversal-pole {a}"));
        }
        let criterion = format!(
            "success = the run finished, the cross-track RMS after convergence (t ≥ settle_time = {settle} s) \
             is below {} mm, and no joint limit is violated after convergence",
            self.criterion_rms * 1e3
        );
        let header = SweepHeader {
            scenario: what,
            samples: self.samples,
            seed: self.seed,
            criterion,
            version: env!("CARGO_PKG_VERSION").to_string(),
        };
        Ok(Sweep {
            scenario,
            header,
            ranges,
            criterion_rms: self.criterion_rms,
        })
    }
}

/// Checks N (1 to [`MAX_SAMPLES`]) and the criterion (a positive length) alone: what a
/// front end can refuse before it loads the scenario.
pub fn check_counts(samples: usize, criterion_rms: f64) -> Result<(), SweepError> {
    if samples == 0 {
        return Err(SweepError::NoSamples);
    }
    if samples > MAX_SAMPLES {
        return Err(SweepError::TooManySamples { samples });
    }
    if !(criterion_rms.is_finite() && criterion_rms > 0.0) {
        return Err(SweepError::BadCriterion);
    }
    Ok(())
}

/// A checked sweep, ready to run: the scenario with its plant ranges, the header and the
/// criterion.
#[derive(Debug, Clone)]
pub struct Sweep {
    scenario: Scenario,
    header: SweepHeader,
    ranges: String,
    criterion_rms: f64,
}

impl Sweep {
    /// The scenario as swept: the duration override and the plant ranges applied.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// What the sweep is (`sweep.json`, and the head of `sweep_summary.json`).
    pub fn header(&self) -> &SweepHeader {
        &self.header
    }

    /// A line describing the plant ranges drawn from (`plant ranges: mass [0.7, 1.3], …`).
    pub fn ranges(&self) -> &str {
        &self.ranges
    }

    /// Number of samples N.
    pub fn samples(&self) -> usize {
        self.header.samples
    }

    /// The success threshold on the cross-track RMS after convergence (m).
    pub fn criterion_rms(&self) -> f64 {
        self.criterion_rms
    }

    /// The seed sample `index` is drawn with, [`sample_seed`]`(S, index)`.
    pub fn seed_of(&self, index: usize) -> u64 {
        sample_seed(self.header.seed, index)
    }

    /// Runs sample `index` with the plant drawn with `seed` and measures it. A failed
    /// run, and a panic in it (a bug), are that sample's failure; the other samples go on.
    fn run_sample_with_seed(&self, index: usize, seed: u64) -> SampleRecord {
        let mut s = self.scenario.clone();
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
        // A panic in one sample is a bug, recorded as that sample's failure (the process's
        // panic hook has printed it); the other samples go on.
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
                        m.cross_track.rms_after < self.criterion_rms && m.joint_limit_violations_after == 0;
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
    }

    /// Runs sample `index` of 0..N with its seed ([`Sweep::seed_of`]).
    pub fn run_sample(&self, index: usize) -> Result<SampleRecord, SweepError> {
        self.check_index(index)?;
        Ok(self.run_sample_with_seed(index, self.seed_of(index)))
    }

    /// Runs the samples `indices` (each in 0..N) on rayon's pool and returns their records
    /// in the order of `indices`, touching no file: a batch of a driver of its own, which
    /// appends them ([`crate::append_records`]) and writes the results
    /// ([`crate::write_results`]) itself. The records are those [`Sweep::run`] writes.
    pub fn run_batch(&self, indices: &[usize]) -> Result<Vec<SampleRecord>, SweepError> {
        for &i in indices {
            self.check_index(i)?;
        }
        Ok(indices
            .par_iter()
            .map(|&i| self.run_sample_with_seed(i, self.seed_of(i)))
            .collect())
    }

    /// Starts or resumes the sweep in `dir` on rayon's pool ([`crate::run_sweep`]):
    /// `progress` is told of each finished sample and how many are done; returns
    /// `Ok(None)`, without the final files, when `stop` became true.
    pub fn run<P>(
        &self,
        dir: &Path,
        progress: P,
        stop: &AtomicBool,
    ) -> Result<Option<(Vec<SampleRecord>, SweepSummary)>, SweepError>
    where
        P: Fn(&SampleRecord, usize) + Sync,
    {
        engine::run_sweep(
            dir,
            &self.header,
            |index, seed| self.run_sample_with_seed(index, seed),
            progress,
            stop,
        )
    }

    /// Writes `table.csv` and `sweep_summary.json` into `dir` from the sweep's records in
    /// any order ([`crate::write_results`]).
    pub fn write_results(
        &self,
        dir: &Path,
        records: Vec<SampleRecord>,
    ) -> Result<(Vec<SampleRecord>, SweepSummary), SweepError> {
        engine::write_results(dir, &self.header, records)
    }

    fn check_index(&self, index: usize) -> Result<(), SweepError> {
        if index < self.header.samples {
            Ok(())
        } else {
            Err(SweepError::IndexOutOfRange {
                index,
                samples: self.header.samples,
            })
        }
    }
}

/// `scenario` with the duration override `d` ([`Scenario::with_duration`]), or unchanged.
fn with_duration(scenario: Scenario, duration: Option<f64>) -> Result<Scenario, SweepError> {
    match duration {
        None => Ok(scenario),
        Some(d) => scenario
            .with_duration(d)
            .map_err(|cause| SweepError::Duration { duration: d, cause }),
    }
}

/// Places every root of the scenario's transversal law (path following, or the velocity
/// follower's) at −a; a controller without one (a trajectory tracker) is refused.
fn place_transversal_pole(spec: &mut ScenarioSpec, a: f64) -> Result<(), SweepError> {
    let name = spec.scenario.name.clone();
    let controller = spec.controller.as_mut();
    if let Some(law) = controller.as_ref().and_then(|c| c.transversal.as_ref()) {
        let placed = law.with_pole(a);
        if let Some(c) = controller {
            c.transversal = Some(placed);
        }
        return Ok(());
    }
    match controller.and_then(|c| c.velocity.as_mut()) {
        Some(v) => {
            v.transversal = v.transversal.with_pole(a);
            Ok(())
        }
        None => Err(SweepError::NoTransversalLaw { name }),
    }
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
fn apply_ranges(
    spec: &mut ScenarioSpec,
    mass: Option<[f64; 2]>,
    motor: Option<[f64; 2]>,
) -> Result<String, SweepError> {
    let name = spec.scenario.name.clone();
    let overridden = mass.is_some() || motor.is_some();
    if matches!(spec.plant, Some(PlantSpec::Kinematic { .. })) {
        return Err(SweepError::KinematicPlant { name });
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
            return Err(SweepError::NotRanges { name, kind });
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
            // An alternating ±e on the bodies has no ranges form; a mass range replaces it.
            let replaced = match scaling.alternating_error {
                Some(_) if mass.is_none() => return Err(SweepError::AlternatingError { name }),
                Some(e) => format!("; the mass range replaces its alternating ±{e} inertial error"),
                None => String::new(),
            };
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
                format!(
                    " (the explicit plant's other factors fixed; its per-joint effects drawn per joint \
                     from [min, max] over the joints{replaced})"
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

#[cfg(test)]
mod tests {
    use super::*;

    fn s3() -> Scenario {
        pathfollow::scenario::builtin::find("S3")
            .expect("S3")
            .load()
            .expect("loads")
    }

    #[test]
    fn an_explicit_plant_becomes_ranges_around_it() {
        let mut spec = s3().spec;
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

    #[test]
    fn the_header_names_the_sweep_as_the_command_line_does() {
        let mut settings = SweepSettings::new(s3(), "S3", 16);
        settings.mass_range = Some([0.7, 1.3]);
        settings.motor_range = Some([0.8, 1.2]);
        let sweep = settings.prepare().expect("prepares");
        let h = sweep.header();
        assert_eq!(h.scenario, "S3 --mass-range 0.7,1.3 --motor-range 0.8,1.2");
        assert_eq!((h.samples, h.seed), (16, 1));
        assert!(h.criterion.contains("is below 2 mm"), "{}", h.criterion);
        assert!(
            sweep.ranges().starts_with("plant ranges: mass [0.7, 1.3]"),
            "{}",
            sweep.ranges()
        );
        settings.duration = Some(9.0);
        let h = settings.prepare().expect("prepares").header().clone();
        assert_eq!(
            h.scenario,
            "S3 --mass-range 0.7,1.3 --motor-range 0.8,1.2 --duration 9"
        );
    }

    #[test]
    fn a_transversal_pole_places_the_gains_and_names_the_sweep() {
        use pathfollow::control::outer::TransversalLaw;
        let mut settings = SweepSettings::new(s3(), "S3", 4);
        settings.mass_range = Some([0.7, 1.3]);
        settings.transversal_pole = Some(8.0);
        let sweep = settings.prepare().expect("prepares");
        assert_eq!(
            sweep.header().scenario,
            "S3 --mass-range 0.7,1.3 --transversal-pole 8"
        );
        let law = sweep
            .scenario()
            .spec
            .controller
            .as_ref()
            .and_then(|c| c.transversal.clone());
        let Some(TransversalLaw::Robust { kp, kd, ki, rho, .. }) = law else {
            panic!("S3's robust law expected: {law:?}");
        };
        assert_eq!(
            (kp, kd, ki, rho),
            (vec![192.0; 2], vec![24.0; 2], vec![512.0; 2], 1.0)
        );
        let osc = pathfollow::scenario::builtin::find("Panda-osc")
            .expect("Panda-osc")
            .load()
            .expect("loads");
        let mut settings = SweepSettings::new(osc, "Panda-osc", 2);
        settings.mass_range = Some([0.8, 1.2]);
        settings.transversal_pole = Some(8.0);
        let err = settings.prepare().expect_err("a tracker");
        assert!(err.to_string().contains("no transversal law"), "{err}");
    }

    #[test]
    fn a_mass_range_replaces_an_alternating_inertial_error() {
        let panda = pathfollow::scenario::builtin::find("Panda")
            .expect("Panda")
            .load()
            .expect("loads");
        let mut settings = SweepSettings::new(panda, "Panda", 2);
        settings.motor_range = Some([0.9, 1.1]);
        let err = settings.prepare().expect_err("no mass range");
        assert!(err.to_string().contains("give --mass-range LO,HI"), "{err}");
        settings.mass_range = Some([0.8, 1.2]);
        let sweep = settings.prepare().expect("prepares");
        assert!(
            sweep
                .ranges()
                .starts_with("plant ranges: mass [0.8, 1.2], inertia [0.8, 1.2]")
                && sweep
                    .ranges()
                    .contains("replaces its alternating ±0.2 inertial error"),
            "{}",
            sweep.ranges()
        );
    }

    #[test]
    fn bad_settings_are_explained() {
        let base = SweepSettings::new(s3(), "S3", 2);
        let cases: Vec<(SweepSettings, &str)> = vec![
            (base.clone(), "has plant kind `explicit`, not `ranges`"),
            (
                SweepSettings {
                    samples: 0,
                    ..base.clone()
                },
                "--samples must be at least 1",
            ),
            (
                SweepSettings {
                    samples: MAX_SAMPLES + 1,
                    ..base.clone()
                },
                "more than the 10000000",
            ),
            (
                SweepSettings {
                    criterion_rms: -1.0,
                    ..base.clone()
                },
                "--criterion-rms must be a positive length",
            ),
            (
                SweepSettings {
                    mass_range: Some([1.3, 0.7]),
                    ..base.clone()
                },
                "--mass-range 1.3,0.7: need 0 < LO ≤ HI",
            ),
            (
                SweepSettings {
                    motor_range: Some([f64::NAN, 1.0]),
                    ..base.clone()
                },
                "--motor-range NaN,1: need 0 < LO ≤ HI",
            ),
            (
                SweepSettings {
                    mass_range: Some([0.7, 1.3]),
                    duration: Some(0.5),
                    ..base.clone()
                },
                "not after `S3`'s outputs.settle_time",
            ),
            (
                SweepSettings {
                    mass_range: Some([0.7, 1.3]),
                    transversal_pole: Some(0.0),
                    ..base.clone()
                },
                "--transversal-pole 0: need a positive rate",
            ),
        ];
        for (settings, message) in cases {
            let err = settings.prepare().expect_err(message);
            assert!(err.to_string().contains(message), "{message}: {err}");
        }
        let s4 = pathfollow::scenario::builtin::find("S4")
            .expect("S4")
            .load()
            .expect("loads");
        let mut settings = SweepSettings::new(s4, "S4", 2);
        settings.mass_range = Some([0.7, 1.3]);
        let err = settings.prepare().expect_err("an analysis");
        assert!(err.to_string().contains("is an analysis"), "{err}");
    }

    #[test]
    fn indices_outside_the_sweep_are_refused() {
        let mut settings = SweepSettings::new(s3(), "S3", 4);
        settings.mass_range = Some([0.7, 1.3]);
        let sweep = settings.prepare().expect("prepares");
        let err = sweep.run_batch(&[0, 4]).expect_err("outside");
        assert!(
            err.to_string().contains("sample 4 is outside this sweep's 0..4"),
            "{err}"
        );
        assert!(sweep.run_sample(7).is_err());
        assert_eq!(sweep.run_batch(&[]).expect("empty").len(), 0);
    }
}
