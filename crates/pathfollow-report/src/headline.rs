//! The headline of a run: the few numbers a person looks at first, in the units they
//! think in (mm, mm/s, µs, % of steps), read from `summary.json`'s `measures` (see
//! `pathfollow::sim::metrics::Measures`). `report.html` opens with it and `pathfollow run`
//! prints it ([`render_text`]); the full flattened listing follows in the report, with the
//! unit of each key where it is known ([`listing_unit`]).
//!
//! Everything is read from the JSON, never from the Rust types, so that a `summary.json`
//! written by an older version (without some measure) still gives a headline: a missing
//! row is left out, a `null` value (a measure that does not apply) shows as "—".

use serde_json::Value;

use crate::LimitedChannel;

/// One line of the headline.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct HeadlineRow {
    /// What is measured (`cross-track error, RMS after convergence`).
    pub label: String,
    /// The number(s) as shown, already in `unit`.
    pub value: String,
    /// The unit of `value` (`mm`, `µs`, `% of steps`), empty for a plain count.
    pub unit: String,
    /// Where and when, if it needs saying: the window (`t ≥ 8 s`), the joint and the time
    /// of the smallest margin. Often empty.
    pub note: String,
}

impl HeadlineRow {
    fn new(label: impl Into<String>, value: impl Into<String>, unit: impl Into<String>) -> Self {
        HeadlineRow {
            label: label.into(),
            value: value.into(),
            unit: unit.into(),
            note: String::new(),
        }
    }

    fn note(mut self, note: impl Into<String>) -> Self {
        self.note = note.into();
        self
    }
}

/// The dash shown for a measure that is `null` (does not apply, or was not finite).
const NONE: &str = "—";

/// `v` with three significant digits (all integer digits from 1000 on), fixed-point
/// between 10⁻³ and 10⁶ (no exponent for the usual sizes), scientific outside; "—" when
/// not a finite number.
pub fn format_number(v: f64) -> String {
    if !v.is_finite() {
        return NONE.into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.2e}");
    }
    // Digits after the point for three significant ones (0.207, 2.07, 20.7, 207); none from
    // 100 on, so 2066 keeps its four.
    let decimals = (2 - a.log10().floor() as i32).clamp(0, 5) as usize;
    format!("{v:.decimals$}")
}

/// A count (steps, iterations): no decimals when it is whole.
fn format_count(v: f64) -> String {
    if v.is_finite() && v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{v:.0}")
    } else {
        format_number(v)
    }
}

fn number(v: Option<&Value>) -> Option<f64> {
    v.and_then(Value::as_f64)
}

/// The value at `path` (`/cross_track/rms_after`) of `measures`, scaled, as text: "—" when
/// it is `null`, `None` (no row) when the key is missing.
fn scaled(measures: &Value, path: &str, scale: f64) -> Option<String> {
    let v = measures.pointer(path)?;
    Some(number(Some(v)).map_or_else(|| NONE.into(), |x| format_number(x * scale)))
}

/// The headline of `summary` (the contents of `summary.json`), without joint names: the
/// joint nearest its limit is named by its column in `timeseries.csv` and its margin is
/// given in "rad or m". Empty when the summary has no `measures` (the analyses S4, S6, the
/// two blocks of S5).
pub fn headline(summary: &Value) -> Vec<HeadlineRow> {
    headline_with_joints(summary, &[])
}

/// [`headline`], naming the joint nearest its limit by `joints[i].label` and giving its
/// margin in `joints[i].unit` when `joints` has it (a report's [`crate::RunRecord::joints`]).
pub fn headline_with_joints(summary: &Value, joints: &[LimitedChannel]) -> Vec<HeadlineRow> {
    let Some(m) = summary.get("measures").filter(|m| m.is_object()) else {
        return Vec::new();
    };
    // The window of the "after convergence" rows, on each of them so that a row read
    // alone (or copied) still says it.
    let window = number(m.get("settle_time")).map_or_else(String::new, |s| format!("t ≥ {s} s"));
    let mut rows = Vec::new();
    let mut push = |label: &str, value: Option<String>, unit: &str, note: &str| {
        if let Some(value) = value {
            rows.push(HeadlineRow::new(label, value, unit).note(note));
        }
    };
    push(
        "cross-track error, RMS after convergence",
        scaled(m, "/cross_track/rms_after", 1e3),
        "mm",
        &window,
    );
    push(
        "cross-track error, max after convergence",
        scaled(m, "/cross_track/max_after", 1e3),
        "mm",
        &window,
    );
    // No row when the tangential law tracks no constant speed (`speed_error` is null).
    if m.get("speed_error").is_some_and(Value::is_object) {
        push(
            "speed error, RMS after convergence",
            scaled(m, "/speed_error/rms_after", 1e3),
            "mm/s",
            &window,
        );
    }
    if let Some(row) = margin_row(m.get("min_joint_margin"), joints) {
        push(&row.label, Some(row.value), &row.unit, &row.note);
    }
    push(
        "inputs saturated",
        scaled(m, "/saturated_fraction", 100.0),
        "% of steps",
        "",
    );
    if m.get("step_time").is_some_and(Value::is_object) {
        push(
            "control step time, median",
            scaled(m, "/step_time/median", 1e6),
            "µs",
            "",
        );
        push(
            "control step time, max",
            scaled(m, "/step_time/max", 1e6),
            "µs",
            "",
        );
    }
    push(
        "laps",
        number(m.get("laps")).map(format_number),
        "",
        "arclength travelled / path length",
    );
    if let (Some(mean), Some(max)) = (number(m.get("iterations_mean")), number(m.get("iterations_max"))) {
        push(
            "Algorithm 1 iterations per step, mean / max",
            Some(format!("{} / {}", format_number(mean), format_count(max))),
            "",
            "",
        );
    }
    if let Some(all) = number(m.get("joint_limit_violations")) {
        match number(m.get("joint_limit_violations_after")) {
            Some(after) => push(
                "joint-limit steps, all / after convergence",
                Some(format!("{} / {}", format_count(all), format_count(after))),
                "steps",
                &window,
            ),
            None => push("joint-limit steps", Some(format_count(all)), "steps", ""),
        }
    }
    // The singularity slow-down, when it acted.
    if let Some(time) = number(m.pointer("/slowdown/time_slowed")).filter(|t| *t > 0.0) {
        let lowest = number(m.pointer("/slowdown/lowest_scale")).map_or_else(String::new, |s| {
            let at = number(m.pointer("/slowdown/lowest_at"))
                .map_or_else(String::new, |t| format!(" at t = {t:.2} s"));
            format!("lowest speed scale {}{at}", format_number(s))
        });
        push(
            "slowed near a singularity",
            Some(format_number(time)),
            "s",
            &lowest,
        );
    }
    rows
}

/// The row of `min_joint_margin` (`{joint, margin, limit, t}`): `None` for an older summary
/// without the key, "—" when no joint has a finite limit (`null`).
fn margin_row(v: Option<&Value>, joints: &[LimitedChannel]) -> Option<HeadlineRow> {
    let v = v?;
    let label = "smallest joint-limit margin";
    let (Some(joint), Some(margin)) = (v.get("joint").and_then(Value::as_u64), number(v.get("margin")))
    else {
        return Some(HeadlineRow::new(label, NONE, "").note("no joint has a finite limit"));
    };
    let channel = usize::try_from(joint).ok().and_then(|i| joints.get(i));
    let mut note = match channel {
        Some(c) => format!("{} (column q{joint})", c.label),
        None => format!("column q{joint} of timeseries.csv"),
    };
    match v.get("limit").and_then(Value::as_str) {
        Some(side) if margin < 0.0 => note.push_str(&format!(", beyond its {side} limit")),
        Some(side) => note.push_str(&format!(", to its {side} limit")),
        None => {}
    }
    if let Some(t) = number(v.get("t")) {
        note.push_str(&format!(", t = {t:.2} s"));
    }
    let unit = channel.map_or("rad or m", |c| c.unit.as_str());
    Some(HeadlineRow::new(label, format_number(margin), unit).note(note))
}

/// The rows as a plain-text table, one per line, each indented by `indent`: the labels
/// left-aligned, the values right-aligned in one column, then the units and the notes.
pub fn render_text(rows: &[HeadlineRow], indent: &str) -> String {
    let width = |s: &str| s.chars().count();
    let pad = |s: &str, w: usize| " ".repeat(w.saturating_sub(width(s)));
    let wl = rows.iter().map(|r| width(&r.label)).max().unwrap_or(0);
    let wv = rows.iter().map(|r| width(&r.value)).max().unwrap_or(0);
    let wu = rows.iter().map(|r| width(&r.unit)).max().unwrap_or(0);
    let mut out = String::new();
    for r in rows {
        let line = format!(
            "{indent}{}{}  {}{} {}{}  {}",
            r.label,
            pad(&r.label, wl),
            pad(&r.value, wv),
            r.value,
            r.unit,
            pad(&r.unit, wu),
            r.note
        );
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// The unit of a key of the flattened summary (`measures.cross_track.rms_after`,
/// `measures.xi[1].max`, `extras.mobile.per_lap[0].heading`) when it is known, as stored
/// (SI: m, s, rad), or "" when it is not or the value has none.
pub fn listing_unit(key: &str) -> &'static str {
    // Array indices do not change the unit: `xi[1].max` is `xi.max`.
    let mut plain = String::with_capacity(key.len());
    let mut depth = 0usize;
    for c in key.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth = depth.saturating_sub(1),
            _ if depth == 0 => plain.push(c),
            _ => {}
        }
    }
    let plain = plain.as_str();
    // Exact keys first, then the last two components, then the last one.
    let exact: &[(&str, &str)] = &[
        ("path_length", "m"),
        ("control_steps", "steps"),
        ("measures.settle_time", "s"),
        ("measures.laps", "laps"),
        ("measures.saturated_fraction", "fraction of steps"),
        ("measures.joint_limit_violations", "steps"),
        ("measures.joint_limit_violations_after", "steps"),
        ("measures.worst_joint_excess", "rad or m"),
        ("measures.min_joint_margin.margin", "rad or m"),
        ("measures.min_joint_margin.t", "s"),
        ("measures.iterations_mean", "iterations"),
        ("measures.iterations_max", "iterations"),
        ("measures.segment_switches", "switches"),
        ("measures.damped_steps", "steps"),
        ("measures.input_chatter_after", "input units"),
        ("extras.initial_cross_track", "m"),
        ("extras.mobile.heading_change", "rad"),
        ("extras.mobile.steering_max", "rad"),
        ("extras.mobile.steering_saturated_steps", "steps"),
        ("extras.mobile.reversal_times", "s"),
        ("extras.mobile.backing_time", "s"),
        ("extras.mobile.waist_within_10deg", "fraction of steps"),
        ("extras.mobile.waist_median_deviation", "rad"),
        ("extras.mobile.per_lap.heading", "rad"),
        ("extras.mobile.per_lap.base_distance", "m"),
        ("spec.simulation.duration", "s"),
        ("spec.simulation.period", "s"),
        ("spec.outputs.settle_time", "s"),
    ];
    if let Some((_, u)) = exact.iter().find(|(k, _)| *k == plain) {
        return u;
    }
    let parent: &[(&str, &str)] = &[
        ("measures.cross_track.", "m"),
        ("measures.speed_error.", "m/s"),
        ("measures.step_time.", "s"),
        ("extras.position_cross_track.", "m"),
        ("extras.blocks.", "m"),
    ];
    parent
        .iter()
        .find(|(p, _)| plain.strip_prefix(p).is_some_and(|rest| !rest.contains('.')))
        .map_or("", |(_, u)| u)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s3_like() -> Value {
        serde_json::json!({
            "measures": {
                "settle_time": 5.0,
                "cross_track": {"max": 0.012, "rms": 0.003, "max_after": 6.1234e-4, "rms_after": 2.0661e-4},
                "speed_error": {"max": 0.1, "rms": 0.01, "max_after": 0.003, "rms_after": 1.25e-3},
                "laps": 1.5234,
                "joint_limit_violations": 0,
                "joint_limit_violations_after": 0,
                "min_joint_margin": {"joint": 2, "margin": 0.0834, "limit": "upper", "t": 12.3456},
                "saturated_fraction": 0.125,
                "iterations_mean": 1.04,
                "iterations_max": 3.0,
                "step_time": {"median": 1.23e-5, "p99": 2e-5, "max": 8.5e-5},
            }
        })
    }

    fn row<'a>(rows: &'a [HeadlineRow], start: &str) -> &'a HeadlineRow {
        rows.iter()
            .find(|r| r.label.starts_with(start))
            .unwrap_or_else(|| panic!("no row `{start}` in {rows:?}"))
    }

    #[test]
    fn numbers_have_three_significant_digits() {
        let cases = [
            (0.20661, "0.207"),
            (2.0661, "2.07"),
            (20.661, "20.7"),
            (206.61, "207"),
            (2066.1, "2066"),
            (0.0, "0"),
            (-0.0834, "-0.0834"),
            (1.5e-5, "1.50e-5"),
            (f64::NAN, "—"),
        ];
        for (v, want) in cases {
            assert_eq!(format_number(v), want, "{v}");
        }
        assert_eq!(format_count(3.0), "3");
        assert_eq!(format_count(2.5), "2.50");
    }

    #[test]
    fn the_headline_is_in_mm_mm_per_s_microseconds_and_percent() {
        let rows = headline(&s3_like());
        let rms = row(&rows, "cross-track error, RMS");
        assert_eq!(rms.label, "cross-track error, RMS after convergence");
        assert_eq!(
            (rms.value.as_str(), rms.unit.as_str(), rms.note.as_str()),
            ("0.207", "mm", "t ≥ 5 s")
        );
        let max = row(&rows, "cross-track error, max");
        assert_eq!((max.value.as_str(), max.unit.as_str()), ("0.612", "mm"));
        let speed = row(&rows, "speed error");
        assert_eq!((speed.value.as_str(), speed.unit.as_str()), ("1.25", "mm/s"));
        let sat = row(&rows, "inputs saturated");
        assert_eq!((sat.value.as_str(), sat.unit.as_str()), ("12.5", "% of steps"));
        let med = row(&rows, "control step time, median");
        assert_eq!((med.value.as_str(), med.unit.as_str()), ("12.3", "µs"));
        assert_eq!(row(&rows, "control step time, max").value, "85.0");
        assert_eq!(row(&rows, "laps").value, "1.52");
        assert_eq!(row(&rows, "Algorithm 1").value, "1.04 / 3");
        let steps = row(&rows, "joint-limit steps");
        assert_eq!((steps.value.as_str(), steps.unit.as_str()), ("0 / 0", "steps"));
        let margin = row(&rows, "smallest joint-limit margin");
        assert_eq!(
            margin.note,
            "column q2 of timeseries.csv, to its upper limit, t = 12.35 s"
        );
        assert_eq!(
            (margin.value.as_str(), margin.unit.as_str()),
            ("0.0834", "rad or m")
        );
        // The order a person reads: accuracy first, then limits, effort and cost.
        let order: Vec<&str> = rows
            .iter()
            .map(|r| r.label.split([',', ' ']).next().unwrap_or(""))
            .collect();
        assert_eq!(
            order,
            [
                "cross-track",
                "cross-track",
                "speed",
                "smallest",
                "inputs",
                "control",
                "control",
                "laps",
                "Algorithm",
                "joint-limit"
            ]
        );
    }

    #[test]
    fn joint_names_and_units_come_from_the_record_and_violations_say_so() {
        let mut s = s3_like();
        s["measures"]["min_joint_margin"] =
            serde_json::json!({"joint": 1, "margin": -0.012, "limit": "lower", "t": 3.0});
        let joints: Vec<LimitedChannel> = ["waist q1", "slide d2"]
            .iter()
            .zip(["rad", "m"])
            .enumerate()
            .map(|(i, (label, unit))| LimitedChannel {
                column: format!("q{i}"),
                label: label.to_string(),
                unit: unit.into(),
                min: -1.0,
                max: 1.0,
                preferred: None,
            })
            .collect();
        let rows = headline_with_joints(&s, &joints);
        let margin = row(&rows, "smallest joint-limit margin");
        assert_eq!(
            margin.note,
            "slide d2 (column q1), beyond its lower limit, t = 3.00 s"
        );
        assert_eq!((margin.value.as_str(), margin.unit.as_str()), ("-0.0120", "m"));
    }

    #[test]
    fn missing_and_null_measures_are_left_out_or_dashed() {
        assert!(headline(&serde_json::json!({"window_at_0": {"squared": 2.0}})).is_empty());
        assert!(headline(&serde_json::json!({"measures": null})).is_empty());
        let s = serde_json::json!({"measures": {
            "settle_time": 5.0,
            "cross_track": {"max": 0.01, "rms": 0.001, "max_after": null, "rms_after": null},
            "speed_error": null,
            "step_time": null,
            "min_joint_margin": null,
        }});
        let rows = headline(&s);
        assert_eq!(row(&rows, "cross-track error, RMS").value, "—");
        let margin = row(&rows, "smallest joint-limit margin");
        assert_eq!(
            (margin.value.as_str(), margin.note.as_str()),
            ("—", "no joint has a finite limit")
        );
        for absent in [
            "speed error",
            "control step",
            "laps",
            "Algorithm 1",
            "joint-limit",
            "inputs",
        ] {
            assert!(
                !rows.iter().any(|r| r.label.starts_with(absent)),
                "{absent}: {rows:?}"
            );
        }
    }

    #[test]
    fn the_text_table_aligns_values_and_units() {
        let rows = vec![
            HeadlineRow::new("a long label", "0.207", "mm").note("t ≥ 8 s"),
            HeadlineRow::new("µs ≥ é", "12.3", "% of steps").note("n"),
            HeadlineRow::new("count", "3", ""),
        ];
        let text = render_text(&rows, "  ");
        assert_eq!(
            text,
            "  a long label  0.207 mm          t ≥ 8 s\n\
             \x20 µs ≥ é         12.3 % of steps  n\n\
             \x20 count             3\n"
        );
    }

    #[test]
    fn listing_units_follow_the_key() {
        for (key, unit) in [
            ("measures.cross_track.rms_after", "m"),
            ("measures.speed_error.max", "m/s"),
            ("measures.step_time.p99", "s"),
            ("measures.settle_time", "s"),
            ("measures.saturated_fraction", "fraction of steps"),
            ("measures.min_joint_margin.margin", "rad or m"),
            ("measures.min_joint_margin.joint", ""),
            ("extras.mobile.per_lap[2].heading", "rad"),
            ("extras.position_cross_track.max", "m"),
            ("path_length", "m"),
            ("measures.xi[0].max", ""),
            ("spec.controller.gains.kp", ""),
            ("measures.cross_track", ""),
        ] {
            assert_eq!(listing_unit(key), unit, "{key}");
        }
    }
}
