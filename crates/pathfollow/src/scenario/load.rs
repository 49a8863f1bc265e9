//! Reading scenario files: TOML → [`ScenarioSpec`] → checked [`Scenario`].
//!
//! Every error is a [`SpecError`] with the file, line, column and the dotted key it is
//! about (`controller.transversal`, `path.waypoints`, `simulation.initial.q[3]`). Unknown
//! keys and variants name the nearest valid one ([`nearest`]). The
//! checks after parsing ([`check`]) cover what the types cannot say: dimensions against
//! the robot's P, N and m, ranges and units, Hurwitz gains, reachability of the start.

use std::ops::Range;
use std::path::{Path, PathBuf};

use thiserror::Error;
use toml::de::{DeTable, DeValue};

use super::models;
use super::spec::{
    ControllerKind, CpmOutputName, InitialSpec, IntegratorSpec, PathKind, PlantSpec, RobotSpec, ScenarioSpec,
    SensorModel, TubeKind, VelocityName,
};
use crate::control::redundancy::BiasSettings;
use crate::path::file::{CurveByDimension, FrameName, LoadedPath};
use crate::system::mobile::{MobileLayout, MobileSettings};
use crate::system::params::{BlocksParams, CpmParams, PlanarParams};
use crate::system::urdf::UrdfArm;
use crate::system::{CpmArm, CpmOutput, MechanicalModel, TwoBlocks, planar_arm};

/// A scenario-file error: where, which key, what.
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "{file}:{line}:{column}: {}{message}",
    if .key.is_empty() { String::new() } else { format!("`{}`: ", .key) }
)]
pub struct SpecError {
    /// The file (or `builtin:NAME`).
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column (characters).
    pub column: usize,
    /// The dotted key path.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

/// A problem found by [`check`], before it is given a position.
#[derive(Debug, Clone, PartialEq)]
pub struct Issue {
    /// Dotted key path, e.g. `controller.redundancy.bias.ranges[0]`.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

/// An [`Issue`] at `key`.
pub(crate) fn issue(key: impl Into<String>, message: impl Into<String>) -> Issue {
    Issue {
        key: key.into(),
        message: message.into(),
    }
}

/// A checked scenario: the spec and what checking it built (the path, the start).
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The spec as read.
    pub spec: ScenarioSpec,
    /// Where it came from (a file name or `builtin:NAME`).
    pub source: String,
    /// The path (none for analyses and the axis).
    pub path: Option<LoadedPath>,
    /// The initial state x(0) = (q, q̇) (empty for analyses); for a mobile manipulator
    /// the model state (q, x_b, θ, σ | q̇, γ_b, 0) of `pathfollow::system::mobile`.
    pub x0: Vec<f64>,
    /// The URDF arm of `model = "urdf"`, loaded (and checked) once.
    pub urdf: Option<UrdfArm>,
    /// Warnings of the model (ρ ≥ 0 in the dynamic extension (5.1)).
    pub warnings: Vec<String>,
}

/// Reads and checks a scenario file (paths in it are relative to its directory).
pub fn load_file(file: &Path) -> Result<Scenario, SpecError> {
    let name = file.display().to_string();
    let src = std::fs::read_to_string(file).map_err(|e| SpecError {
        file: name.clone(),
        line: 0,
        column: 0,
        key: String::new(),
        message: format!("cannot read: {e}"),
    })?;
    let base = file.parent().map(Path::to_path_buf).unwrap_or_default();
    parse(&name, &src, Some(&base))
}

/// Parses and checks scenario text; `file` names it in errors, `base` resolves
/// `path.file` (the current directory when `None`).
pub fn parse(file: &str, src: &str, base: Option<&Path>) -> Result<Scenario, SpecError> {
    let doc = DeTable::parse(src).map_err(|e| {
        // Name the key the syntax error is in, from what parses around it.
        let (partial, _) = DeTable::parse_recoverable(src);
        let mut key = e.span().map(|s| key_at(&partial, &s).0).unwrap_or_default();
        // A duplicate key's span is the second occurrence, which the partial table does
        // not hold: name it from the text, in the table of the key before it.
        if let Some(name) = e.span().and_then(|s| src.get(s)).filter(|t| {
            e.message().contains("duplicate key")
                && !t.is_empty()
                && t.chars().all(|c| c.is_alphanumeric() || c == '_' || c == '-')
        }) {
            key = match key.rsplit_once('.') {
                Some((table, _)) => format!("{table}.{name}"),
                None => name.to_string(),
            };
        }
        let (line, column) = line_col(src, e.span());
        SpecError {
            file: file.to_string(),
            line,
            column,
            key,
            message: e.message().trim().to_string(),
        }
    })?;
    let at = |key: &str, message: String, span: Option<Range<usize>>| {
        let span = span.or_else(|| span_of(&doc, key));
        let (line, column) = line_col(src, span);
        SpecError {
            file: file.to_string(),
            line,
            column,
            key: key.to_string(),
            message,
        }
    };
    let spec: ScenarioSpec = toml::from_str(src).map_err(|e| {
        let (key, message, span) = explain(&doc, e.span(), e.message().trim());
        at(&key, message, span)
    })?;
    check(spec, file, base).map_err(|i| at(&i.key, i.message, None))
}

/// Checks a spec built in code (positions then refer to its TOML rendering).
pub fn from_spec(spec: &ScenarioSpec, base: Option<&Path>) -> Result<Scenario, SpecError> {
    let text = toml::to_string(spec).map_err(|e| SpecError {
        file: "<spec>".into(),
        line: 0,
        column: 0,
        key: String::new(),
        message: format!("cannot render as TOML: {e}"),
    })?;
    parse("<spec>", &text, base)
}

fn line_col(src: &str, span: Option<Range<usize>>) -> (usize, usize) {
    match span {
        Some(r) => {
            let before = &src[..r.start.min(src.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            (line, column)
        }
        None => (1, 1),
    }
}

/// The span of the value at a dotted key path (with `[i]` indices); the deepest
/// existing prefix if the full path is absent.
fn span_of(doc: &toml::Spanned<DeTable>, key: &str) -> Option<Range<usize>> {
    let mut segments = Vec::new();
    for part in key.split('.') {
        let mut rest = part;
        if let Some(i) = rest.find('[') {
            segments.push(Seg::Key(&rest[..i]));
            rest = &rest[i..];
            while let Some(end) = rest.find(']') {
                if let Ok(n) = rest[1..end].parse() {
                    segments.push(Seg::Index(n));
                }
                rest = &rest[end + 1..];
            }
        } else {
            segments.push(Seg::Key(rest));
        }
    }
    let mut best = None;
    let mut table = Some(doc.get_ref());
    let mut array: Option<&[toml::Spanned<DeValue>]> = None;
    for seg in segments {
        let found = match seg {
            Seg::Key(k) => table
                .and_then(|t| t.iter().find(|(name, _)| name.get_ref() == k))
                .map(|(name, v)| {
                    // Point at the key itself (its line), not the value's table body.
                    best = Some(name.span());
                    v
                }),
            Seg::Index(i) => array.and_then(|a| a.get(i)).inspect(|v| best = Some(v.span())),
        };
        let Some(v) = found else { break };
        table = v.get_ref().as_table();
        array = v.get_ref().as_array().map(|a| &a[..]);
    }
    best
}

enum Seg<'a> {
    Key(&'a str),
    Index(usize),
}

/// Every entry of the document: (dotted path, key span, value span, string value).
type Entry = (String, Range<usize>, Range<usize>, Option<String>);

fn entries(doc: &toml::Spanned<DeTable>) -> Vec<Entry> {
    fn walk(table: &DeTable, prefix: &str, out: &mut Vec<Entry>) {
        for (k, v) in table.iter() {
            let path = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            let text = v.get_ref().as_str().map(str::to_string);
            out.push((path.clone(), k.span(), v.span(), text));
            if let Some(t) = v.get_ref().as_table() {
                walk(t, &path, out);
            }
        }
    }
    let mut out = Vec::new();
    walk(doc.get_ref(), "", &mut out);
    out
}

/// The key path of the deepest key whose key or value contains `span` (else the nearest
/// key before it), with that key's span.
fn key_at(doc: &toml::Spanned<DeTable>, span: &Range<usize>) -> (String, Option<Range<usize>>) {
    let all = entries(doc);
    let contains = |r: &Range<usize>| r.start < r.end && r.start <= span.start && span.end <= r.end;
    let inside = all
        .iter()
        .filter(|(_, ks, vs, _)| contains(ks) || contains(vs))
        .max_by_key(|(p, _, _, _)| p.len());
    let before = || {
        all.iter()
            .filter(|(_, ks, _, _)| ks.start <= span.start)
            .max_by_key(|(_, ks, _, _)| ks.start)
    };
    match inside.or_else(before) {
        Some((p, ks, _, _)) => (p.clone(), Some(ks.clone())),
        None => (String::new(), None),
    }
}

/// Finds the key named `name` that an unknown-field error at `within` is about: inside
/// the span if one is, else the first one after its start, else any.
fn find_key(
    doc: &toml::Spanned<DeTable>,
    within: &Range<usize>,
    name: &str,
) -> Option<(String, Range<usize>)> {
    let all: Vec<_> = entries(doc)
        .into_iter()
        .filter(|(p, _, _, _)| p.rsplit('.').next() == Some(name))
        .collect();
    pick(&all, within)
}

/// Of `all`, the entry inside `within`, else the first after its start, else any.
fn pick(all: &[Entry], within: &Range<usize>) -> Option<(String, Range<usize>)> {
    let inside = all
        .iter()
        .find(|(_, ks, _, _)| within.start <= ks.start && ks.end <= within.end);
    let after = || {
        all.iter()
            .filter(|(_, ks, _, _)| ks.start >= within.start)
            .min_by_key(|(_, ks, _, _)| ks.start)
    };
    inside
        .or_else(after)
        .or(all.first())
        .map(|(p, ks, _, _)| (p.clone(), ks.clone()))
}

/// Finds the string value `value` an unknown-variant error at `within` is about.
fn find_value(
    doc: &toml::Spanned<DeTable>,
    within: &Range<usize>,
    value: &str,
) -> Option<(String, Range<usize>)> {
    let all: Vec<_> = entries(doc)
        .into_iter()
        .filter(|(_, _, _, v)| v.as_deref() == Some(value))
        .collect();
    pick(&all, within)
}

/// Backticked words of a serde message: the first is the offending name, the rest the
/// valid ones.
fn backticked(message: &str) -> Vec<&str> {
    message.split('`').skip(1).step_by(2).collect()
}

/// The nearest of `candidates` to `word`, if near enough to be a likely typo: the
/// fewest edits (Damerau-Levenshtein, at most max(2, |word|/3)) or a Jaro-Winkler
/// similarity ≥ 0.8.
pub fn nearest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let limit = 2.max(word.chars().count() / 3);
    candidates
        .iter()
        .map(|c| {
            (
                strsim::damerau_levenshtein(word, c),
                strsim::jaro_winkler(word, c),
                *c,
            )
        })
        .filter(|(d, jw, _)| *d <= limit || *jw >= 0.8)
        .min_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)))
        .map(|(_, _, c)| c)
}

/// Turns a deserialization error into (key path, message, span).
fn explain(
    doc: &toml::Spanned<DeTable>,
    span: Option<Range<usize>>,
    message: &str,
) -> (String, String, Option<Range<usize>>) {
    let span = span.unwrap_or(0..0);
    let (table_key, table_span) = key_at(doc, &span);
    let words = backticked(message);
    if (message.starts_with("unknown field") || message.starts_with("unknown variant")) && !words.is_empty() {
        let word = words[0];
        let valid = &words[1..];
        let hint = match nearest(word, valid) {
            Some(n) => format!("; did you mean `{n}`?"),
            None => String::new(),
        };
        let msg = format!("{message}{hint}");
        let found = if message.starts_with("unknown field") {
            find_key(doc, &span, word)
        } else {
            find_value(doc, &span, word)
        };
        if let Some((key, ks)) = found {
            return (key, msg, Some(ks));
        }
        return (table_key, msg, table_span.or(Some(span)));
    }
    if message.starts_with("missing field") && !words.is_empty() {
        let key = if table_key.is_empty() {
            words[0].to_string()
        } else {
            format!("{table_key}.{}", words[0])
        };
        return (key, message.to_string(), table_span.or(Some(span)));
    }
    (table_key, message.to_string(), Some(span))
}

/// The pieces of the robot the checks need. For a mobile manipulator `p`, `dof`,
/// `inputs` and the limits are the whole system's (configuration block of
/// N + 3 + δ_s coordinates; u = (u_arm, u_b, γ_s)), `arm_dof` and `arm_inputs` the arm's.
struct RobotFacts {
    p: usize,
    dof: usize,
    inputs: usize,
    q_min: Vec<f64>,
    q_max: Vec<f64>,
    cpm: Option<CpmArm>,
    urdf: Option<UrdfArm>,
    arm_dof: usize,
    arm_inputs: usize,
    mobile: Option<MobileFacts>,
}

/// What mounting the arm on the vehicle gave.
struct MobileFacts {
    layout: MobileLayout,
    settings: MobileSettings,
    warnings: Vec<String>,
}

/// `p.f = *f` for each named `Option` field `f` of the spec that is set: the file's
/// overrides of a built-in model's defaults.
macro_rules! override_set {
    ($p:ident: $($f:ident),* $(,)?) => { $( if let Some(v) = $f { $p.$f = *v; } )* };
}

/// The CPM's parameters with the file's overrides.
pub fn cpm_params(robot: &RobotSpec) -> Option<(CpmParams, CpmOutput)> {
    match robot {
        RobotSpec::Cpm {
            output,
            q_min,
            q_max,
            input_limit,
            gravity,
        } => {
            let mut p = CpmParams::default();
            override_set!(p: q_min, q_max, input_limit, gravity);
            let out = match output {
                CpmOutputName::ToolPoint => CpmOutput::ToolPoint,
                CpmOutputName::WristPose => CpmOutput::WristPose,
            };
            Some((p, out))
        }
        _ => None,
    }
}

/// The planar arm's parameters with the file's overrides.
pub fn planar_params(robot: &RobotSpec) -> Option<PlanarParams> {
    match robot {
        RobotSpec::Planar {
            links,
            length,
            mass,
            inertia,
            gravity,
            viscous_friction,
            torque_limit,
            q_min,
            q_max,
        } => {
            let mut p = PlanarParams::default();
            override_set!(
                p: links,
                length,
                mass,
                inertia,
                gravity,
                viscous_friction,
                torque_limit,
                q_min,
                q_max
            );
            Some(p)
        }
        _ => None,
    }
}

/// The blocks' parameters with the file's overrides (block 1's limits from `x1_limits`,
/// the plant's input bound max |u| of `input_limits`).
pub fn blocks_params(robot: &RobotSpec) -> Option<BlocksParams> {
    match robot {
        RobotSpec::TwoBlocks {
            mass,
            friction,
            gain,
            x1_limits,
            input_limits,
        } => {
            let mut p = BlocksParams::default();
            override_set!(p: mass, friction, gain);
            p.q_min = x1_limits[0];
            p.q_max = x1_limits[1];
            p.force_limit = input_limits[0].abs().max(input_limits[1].abs());
            Some(p)
        }
        _ => None,
    }
}

fn finite_all(key: &str, v: &[f64]) -> Result<(), Issue> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(issue(
            format!("{key}[{i}]"),
            format!("must be a finite number, got {}", v[i]),
        )),
        None => Ok(()),
    }
}

fn robot_facts(spec: &ScenarioSpec, base: Option<&Path>) -> Result<RobotFacts, Issue> {
    let Some(robot) = &spec.robot else {
        return Err(issue(
            "robot",
            "missing: a simulation needs a [robot] table (or give [analysis])",
        ));
    };
    let mut facts = arm_facts(robot, base)?;
    let Some(v) = &spec.vehicle else {
        return Ok(facts);
    };
    fn mounted<A: MechanicalModel>(
        arm: A,
        v: &super::spec::VehicleSpec,
        facts: &mut RobotFacts,
    ) -> Result<(), Issue> {
        let sys = models::mount(arm, v)?;
        let limits = sys.limits().clone();
        facts.p = v.p;
        facts.dof = sys.layout().config_dim();
        facts.inputs = limits.u_min.len();
        facts.q_min = limits.q_min;
        facts.q_max = limits.q_max;
        facts.mobile = Some(MobileFacts {
            layout: sys.layout(),
            settings: sys.settings().clone(),
            warnings: sys.warnings().iter().map(|w| w.to_string()).collect(),
        });
        Ok(())
    }
    match (&facts.cpm, &facts.urdf) {
        (Some(arm), _) => {
            if facts.p != 3 {
                return Err(issue(
                    "vehicle",
                    "mounts the CPM with output = \"tool_point\" (P = 3) or a URDF arm",
                ));
            }
            let arm = arm.clone();
            mounted(arm, v, &mut facts)?;
        }
        (None, Some(u)) => {
            let model = u.model.clone();
            mounted(model, v, &mut facts)?;
        }
        (None, None) => {
            return Err(issue(
                "vehicle",
                format!(
                    "mounts the CPM (tool_point) or a URDF arm, not `{}`",
                    robot.model_name()
                ),
            ));
        }
    }
    Ok(facts)
}

fn arm_facts(robot: &RobotSpec, base: Option<&Path>) -> Result<RobotFacts, Issue> {
    let unit_hint = |lo: f64, hi: f64| {
        if lo.abs() > std::f64::consts::TAU || hi.abs() > std::f64::consts::TAU {
            " (angles are in radians: did you give degrees?)"
        } else {
            ""
        }
    };
    match robot {
        RobotSpec::Cpm { .. } => {
            let Some((params, output)) = cpm_params(robot) else {
                return Err(issue("robot", "not a cpm robot"));
            };
            finite_all("robot.q_min", &params.q_min)?;
            finite_all("robot.q_max", &params.q_max)?;
            for i in 0..4 {
                let (lo, hi) = (params.q_min[i], params.q_max[i]);
                if lo >= hi {
                    return Err(issue(
                        format!("robot.q_max[{i}]"),
                        format!("joint {i}: q_max = {hi} must exceed q_min = {lo} (rad)"),
                    ));
                }
                if hi - lo > std::f64::consts::TAU {
                    return Err(issue(
                        format!("robot.q_max[{i}]"),
                        format!(
                            "joint {i}: range [{lo}, {hi}] is wider than a full turn{}",
                            unit_hint(lo, hi)
                        ),
                    ));
                }
            }
            if !(params.input_limit.is_finite() && params.input_limit > 0.0 && params.input_limit <= 100.0) {
                return Err(issue(
                    "robot.input_limit",
                    format!("must be in (0, 100] % duty cycle, got {}", params.input_limit),
                ));
            }
            if !(params.gravity.is_finite() && params.gravity >= 0.0) {
                return Err(issue(
                    "robot.gravity",
                    format!("must be ≥ 0 m/s², got {}", params.gravity),
                ));
            }
            let arm = CpmArm::new(params, output).map_err(|e| issue("robot", e.to_string()))?;
            let limits = arm.limits().clone();
            Ok(RobotFacts {
                p: robot.output_dim(),
                dof: 4,
                inputs: 4,
                q_min: limits.q_min,
                q_max: limits.q_max,
                cpm: Some(arm),
                urdf: None,
                arm_dof: 4,
                arm_inputs: 4,
                mobile: None,
            })
        }
        RobotSpec::Planar { .. } => {
            let Some(p) = planar_params(robot) else {
                return Err(issue("robot", "not a planar robot"));
            };
            if !(1..=8).contains(&p.links) {
                return Err(issue("robot.links", format!("must be 1 to 8, got {}", p.links)));
            }
            if p.q_min.partial_cmp(&p.q_max) != Some(std::cmp::Ordering::Less) {
                return Err(issue(
                    "robot.q_max",
                    format!("must exceed q_min: [{}, {}] rad", p.q_min, p.q_max),
                ));
            }
            let arm = planar_arm(&p).map_err(|e| issue("robot", e.to_string()))?;
            let limits = arm.limits().clone();
            Ok(RobotFacts {
                p: 2,
                dof: p.links,
                inputs: p.links,
                q_min: limits.q_min,
                q_max: limits.q_max,
                cpm: None,
                urdf: None,
                arm_dof: p.links,
                arm_inputs: p.links,
                mobile: None,
            })
        }
        RobotSpec::TwoBlocks {
            x1_limits,
            input_limits,
            ..
        } => {
            finite_all("robot.x1_limits", x1_limits)?;
            finite_all("robot.input_limits", input_limits)?;
            if x1_limits[0] >= x1_limits[1] {
                return Err(issue(
                    "robot.x1_limits",
                    format!("needs min < max, got {x1_limits:?} m"),
                ));
            }
            if !(input_limits[0] < 0.0 && input_limits[1] > 0.0) {
                return Err(issue(
                    "robot.input_limits",
                    format!("needs u_min < 0 < u_max, got {input_limits:?} N"),
                ));
            }
            let Some(p) = blocks_params(robot) else {
                return Err(issue("robot", "not two blocks"));
            };
            TwoBlocks::new(p).map_err(|e| issue("robot", e.to_string()))?;
            Ok(RobotFacts {
                p: 1,
                dof: 2,
                inputs: 2,
                q_min: vec![x1_limits[0], f64::NEG_INFINITY],
                q_max: vec![x1_limits[1], f64::INFINITY],
                cpm: None,
                urdf: None,
                arm_dof: 2,
                arm_inputs: 2,
                mobile: None,
            })
        }
        RobotSpec::Urdf { .. } => {
            let arm = models::load_urdf(robot, base)?;
            let limits = arm.model.limits().clone();
            let (n, m) = (arm.model.dof(), arm.model.input_dim());
            if arm.model.output_dim() != 3 {
                return Err(issue(
                    "robot",
                    format!(
                        "the URDF arm's output has {} coordinates, not 3",
                        arm.model.output_dim()
                    ),
                ));
            }
            Ok(RobotFacts {
                p: 3,
                dof: n,
                inputs: m,
                q_min: limits.q_min,
                q_max: limits.q_max,
                cpm: None,
                urdf: Some(arm),
                arm_dof: n,
                arm_inputs: m,
                mobile: None,
            })
        }
    }
}

fn nonnegative(key: &str, v: f64) -> Result<(), Issue> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(issue(key, format!("must be finite and ≥ 0, got {v}")))
    }
}

fn positive(key: &str, v: f64) -> Result<(), Issue> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(issue(key, format!("must be finite and > 0, got {v}")))
    }
}

fn check_base_effects(base: Option<&super::spec::BaseEffectsSpec>, r: &RobotFacts) -> Result<(), Issue> {
    let Some(b) = base else { return Ok(()) };
    let Some(m) = &r.mobile else {
        return Err(issue(
            "plant.base",
            "applies to mobile manipulators only (give a [vehicle] table)",
        ));
    };
    if let Some(lag) = &b.lag {
        if lag.len() != m.layout.mobility {
            return Err(issue(
                "plant.base.lag",
                format!(
                    "has {} entries, the vehicle has δ_b = {} base velocities",
                    lag.len(),
                    m.layout.mobility
                ),
            ));
        }
        for (i, x) in lag.iter().enumerate() {
            positive(&format!("plant.base.lag[{i}]"), *x)?;
        }
    }
    Ok(())
}

fn check_plant(plant: &PlantSpec, r: &RobotFacts) -> Result<(), Issue> {
    match plant {
        PlantSpec::Perfect => Ok(()),
        PlantSpec::Explicit {
            scaling,
            effects,
            base,
        } => {
            check_base_effects(base.as_ref(), r)?;
            if let Some(e) = scaling.alternating_error {
                if !(e.is_finite() && (0.0..1.0).contains(&e)) {
                    return Err(issue(
                        "plant.scaling.alternating_error",
                        format!("must be in [0, 1) (a relative error), got {e}"),
                    ));
                }
                if scaling.mass != 1.0 || scaling.inertia != 1.0 {
                    return Err(issue(
                        "plant.scaling.alternating_error",
                        "replaces the mass and inertia factors: leave `mass` and `inertia` at 1",
                    ));
                }
            }
            for (k, v) in [
                ("mass", scaling.mass),
                ("inertia", scaling.inertia),
                ("com", scaling.com),
                ("motor_gain", scaling.motor_gain),
                ("motor_inertia", scaling.motor_inertia),
                ("damping", scaling.damping),
            ] {
                nonnegative(&format!("plant.scaling.{k}"), v)?;
            }
            let arm = if r.mobile.is_some() { "arm" } else { "robot" };
            for (k, v, n, what) in [
                ("viscous", &effects.viscous, r.arm_dof, "joints"),
                ("coulomb", &effects.coulomb, r.arm_dof, "joints"),
                ("deadband", &effects.deadband, r.arm_inputs, "inputs"),
            ] {
                if !v.is_empty() && v.len() != n {
                    return Err(issue(
                        format!("plant.effects.{k}"),
                        format!("has {} entries, the {arm} has {n} {what}", v.len()),
                    ));
                }
                for (i, x) in v.iter().enumerate() {
                    nonnegative(&format!("plant.effects.{k}[{i}]"), *x)?;
                }
            }
            if let Some(lag) = &effects.lag {
                if lag.len() != r.arm_inputs {
                    return Err(issue(
                        "plant.effects.lag",
                        format!("has {} entries, the {arm} has {} inputs", lag.len(), r.arm_inputs),
                    ));
                }
                for (i, x) in lag.iter().enumerate() {
                    positive(&format!("plant.effects.lag[{i}]"), *x)?;
                }
            }
            if let Some(s) = effects.coulomb_smoothing {
                positive("plant.effects.coulomb_smoothing", s)?;
            }
            Ok(())
        }
        PlantSpec::Ranges {
            scaling,
            effects,
            base,
            ..
        } => {
            check_base_effects(base.as_ref(), r)?;
            let mut all = vec![
                ("scaling.mass", scaling.mass),
                ("scaling.inertia", scaling.inertia),
                ("scaling.com", scaling.com),
                ("scaling.motor_gain", scaling.motor_gain),
                ("scaling.motor_inertia", scaling.motor_inertia),
                ("scaling.damping", scaling.damping),
                ("effects.viscous", effects.viscous),
                ("effects.coulomb", effects.coulomb),
                ("effects.deadband", effects.deadband),
            ];
            if let Some(l) = effects.lag {
                all.push(("effects.lag", l));
            }
            for (k, [lo, hi]) in all {
                nonnegative(&format!("plant.{k}[0]"), lo)?;
                nonnegative(&format!("plant.{k}[1]"), hi)?;
                if lo > hi {
                    return Err(issue(
                        format!("plant.{k}"),
                        format!("range [{lo}, {hi}] has lo > hi"),
                    ));
                }
            }
            Ok(())
        }
    }
}

/// Keys of the path table that are set, in file order of [`super::spec::PathTable`].
fn path_keys(t: &super::spec::PathTable) -> Vec<&'static str> {
    let mut keys = Vec::new();
    macro_rules! check {
        ($($k:ident),*) => { $( if t.$k.is_some() { keys.push(stringify!($k)); } )* };
    }
    check!(
        closed,
        degree,
        ends,
        start_tangent,
        end_tangent,
        frame,
        center,
        radius,
        axis1,
        axis2,
        u,
        w,
        start,
        end,
        waypoints
    );
    keys
}

fn check_path(
    spec: &ScenarioSpec,
    file: &str,
    base: Option<&Path>,
    r: &RobotFacts,
) -> Result<Option<LoadedPath>, Issue> {
    let Some(table) = &spec.path else {
        return Err(issue("path", "missing: a simulation needs a [path] table"));
    };
    let robot = spec.robot.as_ref().map_or("", RobotSpec::model_name);
    let loaded = if let Some(f) = &table.file {
        if let Some(k) = path_keys(table).first().copied().or(table.kind.map(|_| "kind")) {
            return Err(issue(
                format!("path.{k}"),
                "with `file`, the path table takes no other key (put them in the path file)",
            ));
        }
        let resolved: PathBuf = base.map_or_else(|| PathBuf::from(f), |b| b.join(f));
        if !resolved.is_file() {
            return Err(issue(
                "path.file",
                format!(
                    "path file {} not found (relative to the scenario file)",
                    resolved.display()
                ),
            ));
        }
        crate::path::file::load(&resolved).map_err(|e| issue("path.file", e.to_string()))?
    } else {
        let Some(kind) = table.kind else {
            return Err(issue("path.kind", "missing: give `kind` (or `file`)"));
        };
        if kind == PathKind::Axis {
            if let Some(k) = path_keys(table).first() {
                return Err(issue(format!("path.{k}"), "the axis takes no other key"));
            }
            if r.p != 1 {
                return Err(issue(
                    "path.kind",
                    format!(
                        "the axis is the path of a robot with one output (two_blocks); `{robot}` has P = {}",
                        r.p
                    ),
                ));
            }
            return Ok(None);
        }
        if r.p == 1 {
            return Err(issue(
                "path.kind",
                "a robot with one output (two_blocks) follows the axis: use kind = \"axis\"",
            ));
        }
        #[derive(serde::Serialize)]
        struct Wrapper<'a> {
            path: &'a super::spec::PathTable,
        }
        let text = toml::to_string(&Wrapper { path: table })
            .map_err(|e| issue("path", format!("cannot render the path table: {e}")))?;
        crate::path::file::parse(file, &text).map_err(|e| {
            let m = e.to_string();
            // "FILE: L:C: `path.key`: message" → key and message.
            let key = backticked(&m)
                .first()
                .map_or("path".to_string(), |k| k.to_string());
            let message = m
                .split_once("`: ")
                .map_or(m.clone(), |(_, rest)| rest.to_string());
            issue(key, message)
        })?
    };
    let d = loaded.curve.dimension();
    if d != r.p {
        let key = match &table.kind {
            None => "path.file",
            Some(PathKind::Spline) => "path.waypoints",
            Some(PathKind::Line) => "path.start",
            Some(_) => "path.center",
        };
        return Err(issue(
            key,
            format!(
                "the path is in R^{d} but the robot `{robot}` has P = {} outputs{}",
                r.p,
                match spec.robot {
                    Some(RobotSpec::Cpm { output, .. }) => format!(" (output {output:?})"),
                    _ => String::new(),
                }
            ),
        ));
    }
    Ok(Some(loaded))
}

fn check_controller(spec: &ScenarioSpec, r: &RobotFacts, path: Option<&LoadedPath>) -> Result<(), Issue> {
    let Some(c) = &spec.controller else {
        return Err(issue(
            "controller",
            "missing: a simulation needs a [controller] table",
        ));
    };
    match c.kind {
        ControllerKind::PathFollowing => {
            for (k, set) in [("pid", c.pid.is_some()), ("lambda_rate", c.lambda_rate.is_some())] {
                if set {
                    return Err(issue(
                        format!("controller.{k}"),
                        "applies to kind = \"trajectory_pid\" only",
                    ));
                }
            }
            let Some(t) = &c.tangential else {
                return Err(issue(
                    "controller.tangential",
                    "missing: path following needs a tangential law",
                ));
            };
            t.validate()
                .map_err(|e| issue("controller.tangential", e.to_string()))?;
            let Some(x) = &c.transversal else {
                return Err(issue(
                    "controller.transversal",
                    "missing: path following needs a transversal law",
                ));
            };
            x.build(r.p - 1).map_err(|e| {
                issue(
                    "controller.transversal",
                    format!("{e} (P − 1 = {} transversal axes for this robot)", r.p - 1),
                )
            })?;
        }
        ControllerKind::TrajectoryPid => {
            if !(r.cpm.is_some() && r.p == 4) {
                return Err(issue(
                    "controller.kind",
                    "trajectory_pid tracks IK references of the CPM with output wrist_pose (P = 4)",
                ));
            }
            for (k, set) in [
                ("tangential", c.tangential.is_some()),
                ("transversal", c.transversal.is_some()),
            ] {
                if set {
                    return Err(issue(
                        format!("controller.{k}"),
                        "applies to kind = \"path_following\" only",
                    ));
                }
            }
            match c.lambda_rate {
                Some(v) if v.is_finite() => {}
                Some(v) => {
                    return Err(issue(
                        "controller.lambda_rate",
                        format!("must be finite, got {v}"),
                    ));
                }
                None => {
                    return Err(issue(
                        "controller.lambda_rate",
                        "missing: trajectory_pid needs dλ/dt",
                    ));
                }
            }
            if !c.lambda0.is_finite() {
                return Err(issue("controller.lambda0", "must be finite"));
            }
            if let Some(pid) = &c.pid {
                for (k, v) in [("kp", &pid.kp), ("kd", &pid.kd), ("ki", &pid.ki)] {
                    if v.len() != r.dof {
                        return Err(issue(
                            format!("controller.pid.{k}"),
                            format!("has {} gains, the robot has {} joints", v.len(), r.dof),
                        ));
                    }
                    for (i, g) in v.iter().enumerate() {
                        nonnegative(&format!("controller.pid.{k}[{i}]"), *g)?;
                    }
                }
            }
        }
    }
    if c.tube == TubeKind::LevelSet {
        let circle = spec
            .path
            .as_ref()
            .is_some_and(|p| p.kind == Some(PathKind::Circle));
        if !circle || r.p < 3 {
            return Err(issue(
                "controller.tube",
                "the level set (3.11)-(3.12) needs an inline circle path (kind = \"circle\") and P ≥ 3",
            ));
        }
    }
    let red = &c.redundancy;
    if !red.weights.is_empty() && red.weights.len() != r.inputs {
        return Err(issue(
            "controller.redundancy.weights",
            format!(
                "has {} weights, the robot has {} inputs (one weight per input)",
                red.weights.len(),
                r.inputs
            ),
        ));
    }
    for (i, w) in red.weights.iter().enumerate() {
        positive(&format!("controller.redundancy.weights[{i}]"), *w)?;
    }
    positive("controller.redundancy.singular_threshold", red.singular_threshold)?;
    if let BiasSettings::PreferredRanges { ranges } = &red.bias {
        for (i, &(j, lo, hi)) in ranges.iter().enumerate() {
            let key = format!("controller.redundancy.bias.ranges[{i}]");
            if j >= r.dof {
                return Err(issue(
                    key,
                    format!("joint {j} does not exist (the robot has {} joints)", r.dof),
                ));
            }
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(issue(key, format!("needs finite min < max, got [{lo}, {hi}]")));
            }
            let (qlo, qhi) = (r.q_min[j], r.q_max[j]);
            if lo < qlo || hi > qhi {
                let hint = if lo.abs() > std::f64::consts::TAU || hi.abs() > std::f64::consts::TAU {
                    " (angles are in radians: did you give degrees?)"
                } else {
                    ""
                };
                return Err(issue(
                    key,
                    format!(
                        "preferred range [{lo}, {hi}] of joint {j} is outside its limits [{qlo:.4}, {qhi:.4}] rad{hint}"
                    ),
                ));
            }
        }
    }
    if red.constrained && c.kind == ControllerKind::TrajectoryPid {
        return Err(issue(
            "controller.redundancy.constrained",
            "applies to path following only",
        ));
    }
    let _ = path;
    Ok(())
}

/// The start target of `near_path`: σ(segment, λ) + offset, with the offset's length and
/// finiteness checked against the output dimension `p`.
fn near_path_target(
    path: Option<&LoadedPath>,
    segment: usize,
    lambda: f64,
    offset: &[f64],
    p: usize,
) -> Result<Vec<f64>, Issue> {
    let Some(path) = path else {
        return Err(issue("simulation.initial.kind", "near_path needs a curve path"));
    };
    if offset.len() != p {
        return Err(issue(
            "simulation.initial.offset",
            format!("has {} entries, the output has P = {p}", offset.len()),
        ));
    }
    finite_all("simulation.initial.offset", offset)?;
    if !lambda.is_finite() {
        return Err(issue("simulation.initial.lambda", "must be finite"));
    }
    let mut y = path_point(path, segment, lambda)?;
    for (y, o) in y.iter_mut().zip(offset) {
        *y += o;
    }
    Ok(y)
}

/// Where the path starts and how far, for the initial state.
fn path_point(path: &LoadedPath, segment: usize, lambda: f64) -> Result<Vec<f64>, Issue> {
    use crate::path::Curve;
    macro_rules! at {
        ($c:expr) => {{
            if segment >= $c.segment_count() {
                return Err(issue(
                    "simulation.initial.segment",
                    format!(
                        "the path has {} segments, got segment {segment}",
                        $c.segment_count()
                    ),
                ));
            }
            Ok($c.point(segment, lambda).as_slice().to_vec())
        }};
    }
    match &path.curve {
        CurveByDimension::P2(c) => at!(c),
        CurveByDimension::P3(c) => at!(c),
        CurveByDimension::P4(c) => at!(c),
        CurveByDimension::P5(c) => at!(c),
        CurveByDimension::P6(c) => at!(c),
    }
}

/// A URDF arm's configuration with its tool at `target` (world frame of the arm's base),
/// by [`super::panda::start_configuration`] from `guess` (default mid-range), inside the
/// joint limits.
fn urdf_ik(r: &RobotFacts, target: &[f64], guess: Option<&[f64]>) -> Result<Vec<f64>, Issue> {
    let Some(arm) = &r.urdf else {
        return Err(issue("simulation.initial.guess", "applies to URDF arms"));
    };
    let n = arm.model.dof();
    let guess = match guess {
        Some(g) => {
            if g.len() != n {
                return Err(issue(
                    "simulation.initial.guess",
                    format!("has {} entries, the arm has {n} joints", g.len()),
                ));
            }
            finite_all("simulation.initial.guess", g)?;
            g.to_vec()
        }
        None => arm.mid_configuration(),
    };
    let q = super::panda::start_configuration(&arm.model, target, &guess).map_err(|e| {
        issue(
            "simulation.initial",
            format!("the start {target:?} is out of the arm's reach: {e}"),
        )
    })?;
    let limits = arm.model.limits();
    for (i, v) in q.iter().enumerate() {
        if *v < limits.q_min[i] || *v > limits.q_max[i] {
            return Err(issue(
                "simulation.initial.guess",
                format!(
                    "the inverse kinematics from this guess ends outside joint {i}'s limits (q[{i}] = {v:.4} ∉ [{:.4}, {:.4}]); give another guess",
                    limits.q_min[i], limits.q_max[i]
                ),
            ));
        }
    }
    Ok(q)
}

/// σ(segment, λ) and dσ/dλ of a path in R³.
fn path_jet3(path: &LoadedPath, segment: usize, lambda: f64) -> Result<[crate::path::Vector<3>; 2], Issue> {
    use crate::path::Curve;
    let CurveByDimension::P3(c) = &path.curve else {
        return Err(issue(
            "simulation.initial.kind",
            "base_near_path needs a path in R³ (vehicle.p = 3)",
        ));
    };
    if segment >= c.segment_count() {
        return Err(issue(
            "simulation.initial.segment",
            format!(
                "the path has {} segments, got segment {segment}",
                c.segment_count()
            ),
        ));
    }
    let mut d = [crate::path::Vector::<3>::zeros(); 2];
    c.eval(segment, lambda, &mut d);
    Ok(d)
}

/// The initial state of a mobile manipulator: the model state (q, x_b, θ, σ | q̇, γ_b, 0).
fn check_initial_mobile(
    spec: &ScenarioSpec,
    r: &RobotFacts,
    m: &MobileFacts,
    path: Option<&LoadedPath>,
) -> Result<Vec<f64>, Issue> {
    let Some(sim) = &spec.simulation else {
        return Err(issue(
            "simulation",
            "missing: a simulation needs a [simulation] table",
        ));
    };
    let l = m.layout;
    let (n, db, ds) = (l.dof, l.mobility, l.steerability);
    let sized = |key: &str, v: &[f64], len: usize, what: &str| -> Result<(), Issue> {
        if v.len() != len {
            return Err(issue(
                format!("simulation.initial.{key}"),
                format!("has {} entries, {what} {len}", v.len()),
            ));
        }
        finite_all(&format!("simulation.initial.{key}"), v)
    };
    let inside = |key: &str, v: &[f64], offset: usize| -> Result<(), Issue> {
        for (i, x) in v.iter().enumerate() {
            let (lo, hi) = (r.q_min[offset + i], r.q_max[offset + i]);
            if *x < lo || *x > hi {
                let hint = if x.abs() > std::f64::consts::TAU {
                    " (angles are in radians: did you give degrees?)"
                } else {
                    ""
                };
                return Err(issue(
                    format!("simulation.initial.{key}[{i}]"),
                    format!("{x} is outside the limits [{lo:.4}, {hi:.4}]{hint}"),
                ));
            }
        }
        Ok(())
    };
    let (q, pose, steer, qd, gamma) = match &sim.initial {
        InitialSpec::Mobile {
            q,
            base,
            steering,
            qdot,
            gamma,
        } => {
            sized("q", q, n, "the arm has N =")?;
            inside("q", q, 0)?;
            finite_all("simulation.initial.base", base)?;
            let steer = steering.clone().unwrap_or_else(|| vec![0.0; ds]);
            sized("steering", &steer, ds, "the vehicle has δ_s =")?;
            inside("steering", &steer, l.steering())?;
            let qd = qdot.clone().unwrap_or_else(|| vec![0.0; n]);
            sized("qdot", &qd, n, "the arm has N =")?;
            let g = gamma.clone().unwrap_or_else(|| vec![0.0; db]);
            sized("gamma", &g, db, "the vehicle has δ_b =")?;
            (q.clone(), *base, steer, qd, g)
        }
        InitialSpec::BaseNearPath {
            segment,
            lambda,
            normal_offset,
            azimuth,
            reach,
            heading,
            wrist,
            guess,
            gamma,
        } => {
            let Some(path) = path else {
                return Err(issue(
                    "simulation.initial.kind",
                    "base_near_path needs a curve path",
                ));
            };
            let heading = heading.unwrap_or(0.0);
            finite_all(
                "simulation.initial",
                &[*lambda, *normal_offset, *azimuth, *reach, heading],
            )?;
            if *reach <= 0.0 {
                return Err(issue(
                    "simulation.initial.reach",
                    format!("must be > 0 m, got {reach}"),
                ));
            }
            let d = path_jet3(path, *segment, *lambda)?;
            let t = d[1].normalize();
            if !t.iter().all(|v| v.is_finite()) || t[0].hypot(t[1]) < 1e-9 {
                return Err(issue(
                    "simulation.initial.lambda",
                    "the path's tangent there is vertical or zero: the base cannot face along it",
                ));
            }
            let normal = crate::path::Vector::<3>::new(-t[1], t[0], 0.0);
            let y0 = d[0] + normal * *normal_offset;
            let h = [reach * azimuth.cos(), reach * azimuth.sin(), y0[2]];
            let q = match (&r.cpm, wrist, guess) {
                (Some(arm), Some(q4), None) => {
                    if *q4 < r.q_min[3] || *q4 > r.q_max[3] {
                        return Err(issue(
                            "simulation.initial.wrist",
                            format!(
                                "q₄ = {q4} is outside the wrist's limits [{:.4}, {:.4}] rad",
                                r.q_min[3], r.q_max[3]
                            ),
                        ));
                    }
                    arm.tool_ik_wrist_joint(&h, *q4, true)
                        .ok_or_else(|| {
                            issue(
                                "simulation.initial.reach",
                                format!("the tool at {h:?} in the arm's frame is out of reach (no inverse kinematics)"),
                            )
                        })?
                        .to_vec()
                }
                (Some(_), None, _) => {
                    return Err(issue(
                        "simulation.initial.wrist",
                        "missing: the CPM's start needs the wrist joint q₄ (rad) for the inverse kinematics",
                    ));
                }
                (Some(_), Some(_), Some(_)) => {
                    return Err(issue("simulation.initial.guess", "applies to URDF arms"));
                }
                (None, Some(_), _) => {
                    return Err(issue("simulation.initial.wrist", "applies to the CPM"));
                }
                (None, None, g) => urdf_ik(r, &h, g.as_deref())?,
            };
            let theta = t[1].atan2(t[0]) + heading;
            let pose = models::base_for_tool(&m.settings, [y0[0], y0[1]], theta, &h);
            let g = gamma.clone().unwrap_or_else(|| vec![0.0; db]);
            sized("gamma", &g, db, "the vehicle has δ_b =")?;
            (q, pose, vec![0.0; ds], vec![0.0; n], g)
        }
        _ => {
            return Err(issue(
                "simulation.initial.kind",
                "a mobile manipulator starts with kind = \"mobile\" (explicit) or \"base_near_path\"",
            ));
        }
    };
    let d = l.config_dim();
    let mut x = vec![0.0; 2 * d];
    x[..n].copy_from_slice(&q);
    x[l.base()..l.base() + 3].copy_from_slice(&pose);
    x[l.steering()..l.steering() + ds].copy_from_slice(&steer);
    x[l.joint_velocity()..l.joint_velocity() + n].copy_from_slice(&qd);
    x[l.base_velocity()..l.base_velocity() + db].copy_from_slice(&gamma);
    Ok(x)
}

fn check_initial(spec: &ScenarioSpec, r: &RobotFacts, path: Option<&LoadedPath>) -> Result<Vec<f64>, Issue> {
    let Some(sim) = &spec.simulation else {
        return Err(issue(
            "simulation",
            "missing: a simulation needs a [simulation] table",
        ));
    };
    let not_cpm = |kind: &str| {
        issue(
            "simulation.initial.kind",
            format!(
                "`{kind}` uses the CPM's closed-form inverse kinematics; give kind = \"joints\" for this robot"
            ),
        )
    };
    let unit_hint = |v: f64| {
        if v.abs() > std::f64::consts::TAU {
            " (angles are in radians: did you give degrees?)"
        } else {
            ""
        }
    };
    let (q, qd) = match &sim.initial {
        InitialSpec::Joints { q, qdot } => {
            if q.len() != r.dof {
                return Err(issue(
                    "simulation.initial.q",
                    format!("has {} entries, the robot has {} joints", q.len(), r.dof),
                ));
            }
            finite_all("simulation.initial.q", q)?;
            for (i, v) in q.iter().enumerate() {
                if *v < r.q_min[i] || *v > r.q_max[i] {
                    return Err(issue(
                        format!("simulation.initial.q[{i}]"),
                        format!(
                            "q[{i}] = {v} is outside joint {i}'s limits [{:.4}, {:.4}]{}",
                            r.q_min[i],
                            r.q_max[i],
                            unit_hint(*v)
                        ),
                    ));
                }
            }
            let qd = qdot.clone().unwrap_or_else(|| vec![0.0; r.dof]);
            if qd.len() != r.dof {
                return Err(issue(
                    "simulation.initial.qdot",
                    format!("has {} entries, the robot has {} joints", qd.len(), r.dof),
                ));
            }
            finite_all("simulation.initial.qdot", &qd)?;
            (q.clone(), qd)
        }
        InitialSpec::BaseNearPath { .. } | InitialSpec::Mobile { .. } => {
            return Err(issue(
                "simulation.initial.kind",
                "starts a mobile manipulator: give a [vehicle] table, or kind = \"joints\" or \"near_path\"",
            ));
        }
        InitialSpec::NearPath {
            segment,
            lambda,
            offset,
            guess,
            ..
        } if r.urdf.is_some() => {
            let y = near_path_target(path, *segment, *lambda, offset, r.p)?;
            let q = urdf_ik(r, &y, guess.as_deref())?;
            (q, vec![0.0; r.dof])
        }
        InitialSpec::NearPath {
            segment,
            lambda,
            offset,
            wrist,
            guess,
        } => {
            let Some(arm) = &r.cpm else {
                return Err(not_cpm("near_path"));
            };
            if guess.is_some() {
                return Err(issue(
                    "simulation.initial.guess",
                    "applies to URDF arms (the CPM's inverse kinematics is closed-form)",
                ));
            }
            let y = near_path_target(path, *segment, *lambda, offset, r.p)?;
            let q = if r.p == 3 {
                let Some(q4) = wrist else {
                    return Err(issue(
                        "simulation.initial.wrist",
                        "missing: the tool-point output needs the wrist joint q₄ (rad) for the inverse kinematics",
                    ));
                };
                if *q4 < r.q_min[3] || *q4 > r.q_max[3] {
                    return Err(issue(
                        "simulation.initial.wrist",
                        format!(
                            "q₄ = {q4} is outside the wrist's limits [{:.4}, {:.4}] rad{}",
                            r.q_min[3],
                            r.q_max[3],
                            unit_hint(*q4)
                        ),
                    ));
                }
                arm.tool_ik_wrist_joint(&[y[0], y[1], y[2]], *q4, true)
            } else {
                if wrist.is_some() {
                    return Err(issue(
                        "simulation.initial.wrist",
                        "applies to the tool-point output only (wrist_pose fixes q₄ by ψ)",
                    ));
                }
                arm.pose_ik(&[y[0], y[1], y[2]], y[3], true)
            };
            let q = q.ok_or_else(|| {
                issue(
                    "simulation.initial",
                    format!("the start {y:?} is out of the arm's reach (no inverse kinematics)"),
                )
            })?;
            (q.to_vec(), vec![0.0; 4])
        }
        InitialSpec::CircleOffset {
            lambda,
            radial,
            normal,
        } => {
            let Some(arm) = &r.cpm else {
                return Err(not_cpm("circle_offset"));
            };
            let table = spec.path.as_ref();
            let circle = table.is_some_and(|p| p.kind == Some(PathKind::Circle));
            if !circle || r.p != 4 {
                return Err(issue(
                    "simulation.initial.kind",
                    "circle_offset needs an inline circle path and the wrist_pose output (P = 4)",
                ));
            }
            finite_all("simulation.initial", &[*lambda, *radial, *normal])?;
            let t = table.ok_or_else(|| issue("path", "missing"))?;
            let (Some(c), Some(rad), Some(a), Some(b)) = (&t.center, t.radius, &t.axis1, &t.axis2) else {
                return Err(issue("path", "a circle needs center, radius, axis1, axis2"));
            };
            if c.len() < 4 || a.len() < 3 || b.len() < 3 {
                return Err(issue("path.center", "a circle in R^4 needs 4 coordinates"));
            }
            let (s, co) = lambda.sin_cos();
            let mut o = [0.0; 4];
            for i in 0..3 {
                o[i] = radial * (co * a[i] + s * b[i]);
            }
            let n = [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ];
            for i in 0..3 {
                o[i] += normal * n[i];
            }
            let mut y = [0.0; 4];
            for i in 0..3 {
                y[i] = c[i] + rad * (co * a[i] + s * b[i]) + o[i];
            }
            y[3] = c[3] + o[3];
            let q = arm.pose_ik(&[y[0], y[1], y[2]], y[3], true).ok_or_else(|| {
                issue(
                    "simulation.initial",
                    format!("the start {y:?} is out of the arm's reach (no inverse kinematics)"),
                )
            })?;
            (q.to_vec(), vec![0.0; 4])
        }
    };
    let mut x0 = q;
    x0.extend(qd);
    Ok(x0)
}

fn check_simulation(spec: &ScenarioSpec, r: &RobotFacts) -> Result<(), Issue> {
    let Some(sim) = &spec.simulation else {
        return Err(issue(
            "simulation",
            "missing: a simulation needs a [simulation] table",
        ));
    };
    nonnegative("simulation.duration", sim.duration)?;
    if sim.duration > 1e6 {
        return Err(issue(
            "simulation.duration",
            format!("{} s is beyond any run (max 1e6 s)", sim.duration),
        ));
    }
    positive("simulation.period", sim.period)?;
    if sim.period > 1.0 {
        return Err(issue(
            "simulation.period",
            format!(
                "a control period of {} s is out of range (seconds, ≤ 1; did you give ms?)",
                sim.period
            ),
        ));
    }
    match sim.integrator {
        IntegratorSpec::Rk4 { max_step } => positive("simulation.integrator.max_step", max_step)?,
        IntegratorSpec::DormandPrince { rtol, atol, max_step } => {
            positive("simulation.integrator.rtol", rtol)?;
            positive("simulation.integrator.atol", atol)?;
            if let Some(m) = max_step {
                positive("simulation.integrator.max_step", m)?;
            }
        }
    }
    if sim.sensors.model == SensorModel::CpmEncoders && r.cpm.is_none() {
        return Err(issue(
            "simulation.sensors.model",
            "cpm_encoders are the CPM's; use \"exact\" for this robot",
        ));
    }
    let noise = &sim.sensors.position_noise;
    for (i, s) in noise.iter().enumerate() {
        nonnegative(&format!("simulation.sensors.position_noise[{i}]"), *s)?;
    }
    let what = if r.mobile.is_some() {
        "the mobile manipulator has N + 3 + δ_s ="
    } else {
        "the robot has"
    };
    if !noise.is_empty() && noise.len() != r.dof {
        return Err(issue(
            "simulation.sensors.position_noise",
            format!("has {} entries, {what} {} coordinates", noise.len(), r.dof),
        ));
    }
    let vnoise = &sim.sensors.velocity_noise;
    if !vnoise.is_empty() {
        if vnoise.len() != r.dof {
            return Err(issue(
                "simulation.sensors.velocity_noise",
                format!("has {} entries, {what} {} coordinates", vnoise.len(), r.dof),
            ));
        }
        let exact = match sim.sensors.velocity {
            Some(v) => v == VelocityName::Exact,
            None => sim.sensors.model == SensorModel::Exact,
        };
        if !exact {
            return Err(issue(
                "simulation.sensors.velocity_noise",
                "applies to exact velocities (velocity = \"exact\"), not first-order differences",
            ));
        }
        for (i, s) in vnoise.iter().enumerate() {
            nonnegative(&format!("simulation.sensors.velocity_noise[{i}]"), *s)?;
        }
    }
    if let Some(o) = &spec.outputs {
        nonnegative("outputs.settle_time", o.settle_time)?;
        if o.settle_time > sim.duration {
            return Err(issue(
                "outputs.settle_time",
                format!(
                    "{} s is after the end of the run ({} s)",
                    o.settle_time, sim.duration
                ),
            ));
        }
        if let Some(v) = o.speed_reference
            && !v.is_finite()
        {
            return Err(issue("outputs.speed_reference", "must be finite"));
        }
    }
    Ok(())
}

/// Checks a parsed spec: dimensions, ranges, units, gains, the path and the start.
pub fn check(spec: ScenarioSpec, file: &str, base: Option<&Path>) -> Result<Scenario, Issue> {
    if spec.scenario.name.trim().is_empty() {
        return Err(issue("scenario.name", "must not be empty"));
    }
    if spec.analysis.is_some() {
        for (k, set) in [
            ("robot", spec.robot.is_some()),
            ("vehicle", spec.vehicle.is_some()),
            ("plant", spec.plant.is_some()),
            ("path", spec.path.is_some()),
            ("controller", spec.controller.is_some()),
            ("simulation", spec.simulation.is_some()),
            ("outputs", spec.outputs.is_some()),
        ] {
            if set {
                return Err(issue(k, format!("an [analysis] file takes no [{k}] table")));
            }
        }
        return Ok(Scenario {
            spec,
            source: file.to_string(),
            path: None,
            x0: Vec::new(),
            urdf: None,
            warnings: Vec::new(),
        });
    }
    let facts = robot_facts(&spec, base)?;
    if let Some(p) = &spec.plant {
        check_plant(p, &facts)?;
    }
    let path = check_path(&spec, file, base, &facts)?;
    check_controller(&spec, &facts, path.as_ref())?;
    check_simulation(&spec, &facts)?;
    let x0 = match &facts.mobile {
        Some(m) => check_initial_mobile(&spec, &facts, m, path.as_ref())?,
        None => check_initial(&spec, &facts, path.as_ref())?,
    };
    let warnings = facts
        .mobile
        .as_ref()
        .map(|m| m.warnings.clone())
        .unwrap_or_default();
    Ok(Scenario {
        spec,
        source: file.to_string(),
        path,
        x0,
        urdf: facts.urdf,
        warnings,
    })
}

/// The frame of a loaded path (auto for none).
pub fn frame_of(path: Option<&LoadedPath>) -> FrameName {
    path.map_or(FrameName::Auto, |p| p.frame)
}
