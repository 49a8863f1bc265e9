//! Reading scenario files: TOML → [`ScenarioSpec`] → a checked, built [`Scenario`].
//!
//! Every error is a [`SpecError`] with the file, line, column and the dotted key it is
//! about (`controller.transversal`, `path.waypoints[3]`, `simulation.initial.q[3]`).
//! Unknown keys and variants name the nearest valid one. Building goes table by table,
//! each in its file and each checking what the types cannot say (dimensions against the
//! robot's P, N and m, ranges and units, Hurwitz gains, reachability of the start):
//! `robot` → `plant` → `path` → `simulation` → `initial` → `controller` (one file
//! each, with its table's schema).

use std::path::Path;

use super::ScenarioError;
use super::analysis::AnalysisSpec;
use super::built::{Analysis, Content, Robot, Scenario, Simulation};
use super::controller::TubeKind;
use super::spec::ScenarioSpec;
use super::{checks, controller, initial, path, plant, robot, simulation, speed_plan};
use crate::control::baseline::PidSettings;
use crate::control::redundancy::Metric;
use crate::experiment::speed_plan::PlanObjective;
use crate::source::{Issue, Source, SpecError, issue};

/// Reads and builds a scenario file (paths in it are relative to its directory).
pub fn load_file(file: &Path) -> Result<Scenario, SpecError> {
    let name = file.display().to_string();
    let src = std::fs::read_to_string(file).map_err(|e| SpecError::unreadable(&name, &e))?;
    let base = file.parent().map(Path::to_path_buf).unwrap_or_default();
    parse(&name, &src, Some(&base))
}

/// Parses and builds scenario text; `file` names it in errors, `base` resolves the files
/// it names (the current directory when `None`).
pub fn parse(file: &str, src: &str, base: Option<&Path>) -> Result<Scenario, SpecError> {
    let source = Source::parse(file, src)?;
    let spec: ScenarioSpec = source.deserialize()?;
    let content = build(&spec, base).map_err(|i| source.error(i))?;
    Ok(Scenario {
        spec,
        source: file.to_string(),
        base: base.map(Path::to_path_buf),
        content,
    })
}

/// Builds a spec made or edited in code; an error's position refers to the spec's TOML
/// rendering.
pub fn from_spec(spec: &ScenarioSpec, base: Option<&Path>) -> Result<Scenario, SpecError> {
    match build(spec, base) {
        Ok(content) => Ok(Scenario {
            spec: spec.clone(),
            source: "<spec>".into(),
            base: base.map(Path::to_path_buf),
            content,
        }),
        Err(i) => {
            let text = toml::to_string(spec).unwrap_or_default();
            Err(match Source::parse("<spec>", &text) {
                Ok(source) => source.error(i),
                Err(e) => e,
            })
        }
    }
}

/// The most characters of a scenario name (it names the output folder).
const MAX_NAME_CHARS: usize = 100;

/// A scenario's name is the default output folder's name (`out/NAME/`) and a label in
/// tables: one plain folder name, so that no name can put outputs outside `out/`.
fn check_name(name: &str) -> Result<(), Issue> {
    let refuse = |why: &str| Err(issue("scenario.name", why.to_string()));
    if name.trim().is_empty() {
        return refuse("must not be empty");
    }
    if name.chars().count() > MAX_NAME_CHARS {
        return refuse(&format!("is longer than {MAX_NAME_CHARS} characters"));
    }
    if name.contains(['/', '\\']) {
        return refuse("names the output folder out/NAME/ and must not contain `/` or `\\`");
    }
    if name.starts_with('.') {
        return refuse(
            "names the output folder out/NAME/ and must not start with `.` (`..` would leave out/)",
        );
    }
    if name.chars().any(|c| c.is_control() || c == ':') {
        return refuse("must not contain control characters or `:`");
    }
    if name != name.trim() {
        return refuse("must not start or end with spaces");
    }
    Ok(())
}

/// Checks and builds a parsed spec.
fn build(spec: &ScenarioSpec, base: Option<&Path>) -> Result<Content, Issue> {
    check_name(&spec.scenario.name)?;
    if let Some(a) = &spec.analysis {
        return analysis(spec, a, base).map(Content::Analysis);
    }
    let (robot, warnings) = robot::build(spec.robot.as_ref(), spec.vehicle.as_ref(), base)?;
    let plant = plant::build(spec.plant.as_ref(), &robot, spec.vehicle.as_ref())?;
    let tube = spec.controller.as_ref().map_or(TubeKind::Frame, |c| c.tube);
    if tube == TubeKind::LevelSet && robot.mobile_layout().is_some() {
        return Err(issue(
            "controller.tube",
            "a mobile manipulator follows the path's frame (tube = \"frame\")",
        ));
    }
    let path = path::build(spec.path.as_ref(), spec.robot.as_ref(), base, &robot, tube)?;
    let (robot, free) = path::with_pose_output(robot, &path)?;
    let sim = simulation::build(
        spec.simulation.as_ref(),
        spec.outputs.as_ref(),
        spec.controller.as_ref(),
        &robot,
    )?;
    let x0 = initial::build(spec.simulation.as_ref(), spec.path.as_ref(), &robot, &path)?;
    let controller = controller::build(spec.controller.as_ref(), &robot, free, || {
        default_pid(&robot, &x0)
    })?;
    let closed = path.loaded().is_some_and(|p| p.path.is_closed());
    let feeds = path.loaded().and_then(|p| p.feeds.as_ref());
    let speed_plan = speed_plan::build(spec.controller.as_ref(), &robot, &controller, closed, feeds)?;
    // A velocity-commanded arm is a kinematic plant under the velocity-level law, and has
    // no torque drives.
    let kinematic = matches!(plant.departure, super::built::Departure::Kinematic(_));
    let velocity = matches!(controller, super::built::ControllerChoice::VelocityFollowing(_));
    if kinematic != velocity {
        return Err(if kinematic {
            issue(
                "controller.kind",
                "a kinematic plant (velocity or position commands) is driven by kind = \"velocity_following\"",
            )
        } else {
            issue(
                "plant.kind",
                "velocity following commands joint velocities: give [plant] kind = \"kinematic\"",
            )
        });
    }
    if kinematic {
        if let Some(super::spec::RobotSpec::Urdf { drives, .. }) = &spec.robot
            && !drives.is_empty()
        {
            return Err(issue(
                "robot.drives",
                "a velocity-commanded arm has no torque or voltage drives (the robot's own servo takes the velocities)",
            ));
        }
        if sim.push.is_some() {
            return Err(issue(
                "simulation.push",
                "pushes a torque- or voltage-driven arm, not a kinematic plant",
            ));
        }
    }
    let mut warnings = warnings;
    if feeds.is_some()
        && speed_plan
            .as_ref()
            .is_none_or(|p| p.objective != PlanObjective::Feed)
    {
        warnings.push(
            "the program's feeds (F) set the speed only under [controller.speed_plan] objective = \"feed\"; \
             this run follows [controller.tangential]'s reference"
                .to_string(),
        );
    }
    if let super::built::ControllerChoice::PathFollowing(s) = &controller
        && robot.torque_driven()
        && s.redundancy.metric == Metric::Weights
    {
        warnings.push(
            "the arm is torque-driven and [controller.redundancy] keeps the diagonal weights: their \
             instantaneous torque minimization leaves the redundant joints undamped and can drive \
             them through their limits; set metric = \"inertia\" and damping = { kind = \"inertial\", \
             rate = 10.0 }"
                .to_string(),
        );
    }
    Ok(Content::Simulation(Box::new(Simulation {
        robot,
        path,
        plant,
        controller,
        speed_plan,
        config: sim.config,
        duration: sim.duration,
        sensors: sim.sensors,
        x0,
        measures: sim.measures,
        outputs: sim.outputs,
        warnings,
        push: sim.push,
    })))
}

/// The trajectory-tracking baseline's gains when the file gives none: the CPM's at the
/// start ([`PidSettings::cpm`]).
fn default_pid(robot: &Robot, x0: &[f64]) -> Option<PidSettings> {
    match robot {
        Robot::Cpm(arm) => Some(PidSettings::cpm(arm, &[x0[0], x0[1], x0[2], x0[3]])),
        _ => None,
    }
}

/// An `[analysis]` file: only the tables the analysis reads.
fn analysis(spec: &ScenarioSpec, a: &AnalysisSpec, base: Option<&Path>) -> Result<Analysis, Issue> {
    let allowed = a.tables();
    for (k, set) in [
        ("robot", spec.robot.is_some()),
        ("vehicle", spec.vehicle.is_some()),
        ("plant", spec.plant.is_some()),
        ("path", spec.path.is_some()),
        ("controller", spec.controller.is_some()),
        ("simulation", spec.simulation.is_some()),
        ("outputs", spec.outputs.is_some()),
    ] {
        if set && !allowed.contains(&k) {
            return Err(issue(k, format!("this [analysis] takes no [{k}] table")));
        }
    }
    match a {
        AnalysisSpec::ConvexityWindow { period, samples } => {
            checks::positive("analysis.period", *period)?;
            if !(1..=100_000).contains(samples) {
                return Err(issue(
                    "analysis.samples",
                    format!("must be 1 to 100000 per segment, got {samples}"),
                ));
            }
            let Some(table) = &spec.path else {
                return Err(issue(
                    "path",
                    "missing: the convexity window is computed on a [path]",
                ));
            };
            if table.file.is_some() {
                return Err(issue("path.file", "give the path inline in an [analysis] file"));
            }
            Ok(Analysis::ConvexityWindow {
                path: table.build_in(base)?,
                period: *period,
                samples: *samples,
            })
        }
        AnalysisSpec::ZeroDynamicsPortrait { model, portrait } => {
            model
                .validate()
                .map_err(|(k, m)| issue(format!("analysis.model.{k}"), m))?;
            portrait
                .validate()
                .map_err(|(k, m)| issue(format!("analysis.portrait.{k}"), m))?;
            Ok(Analysis::ZeroDynamics {
                config: model.clone(),
                portrait: portrait.clone(),
            })
        }
    }
}

impl Scenario {
    /// The scenario with `simulation.duration = duration` (s), built again; refused at or
    /// before `outputs.settle_time` (the measures after convergence would have no
    /// samples) and for an analysis. What `--duration` of `run`, `compare`, `sweep` and
    /// the Python package's `with_duration` do.
    pub fn with_duration(&self, duration: f64) -> Result<Scenario, ScenarioError> {
        if self.spec.simulation.is_none() {
            return Err(ScenarioError::NotASimulation {
                name: self.name().to_string(),
            });
        }
        let settle = self.spec.outputs.as_ref().map_or(0.0, |o| o.settle_time);
        if duration.is_finite() && duration <= settle {
            return Err(ScenarioError::DurationBeforeSettle {
                duration,
                name: self.name().to_string(),
                settle,
            });
        }
        self.edited(|spec| {
            if let Some(sim) = spec.simulation.as_mut() {
                sim.duration = duration;
            }
        })
    }

    /// The scenario with its spec changed by `edit` and built again (errors refer to the
    /// edited spec's TOML rendering).
    pub fn edited(&self, edit: impl FnOnce(&mut ScenarioSpec)) -> Result<Scenario, ScenarioError> {
        let mut spec = self.spec.clone();
        edit(&mut spec);
        let mut s = from_spec(&spec, self.base.as_deref())?;
        s.source = self.source.clone();
        Ok(s)
    }
}
