//! docs/scenarios.md, generated from the JSON Schema of [`super::spec`] (so from the
//! doc comments of the spec types, which state every unit and default). A test
//! (tests/scenario_files.rs) checks that the file in the repository is up to date;
//! `UPDATE_SCENARIO_DOCS=1 cargo test -p pathfollow --test scenario_files` rewrites it.

use serde_json::Value;

use super::spec::json_schema;

const INTRO: &str = "# Scenario files

A scenario is a TOML file that `pathfollow run FILE.toml` runs; `pathfollow scenario show
NAME` prints any built-in (`pathfollow list`) as such a file, and `pathfollow scenario
schema` prints the JSON Schema this page is generated from (`crates/pathfollow/src/scenario/docs.rs`;
do not edit by hand).

Units are SI: metres, seconds, kilograms, newtons; **every angle is in radians** (joint
limits, preferred ranges, initial joint angles); CPM inputs are in % duty cycle. Unknown
keys are errors that name the nearest valid key; every error gives the file, line, column
and key. Tables whose rows show `kind`, `model`, `law`, `profile` or `method` are
alternatives chosen by that key. An `[analysis]` file (S4, S6) has no other table but
`[scenario]`.

Robots: the built-in CPM-like arm, the planar arm, the two blocks, or any arm from URDF
(`model = \"urdf\"`: a shipped `urdf = \"panda\"` or `\"ur5\"`, or `file` relative to the
scenario file; tip link and offset, locked joints, per-joint torque or geared DC voltage
drives). A `[vehicle]` table mounts the CPM (tool point) or a URDF arm on a wheeled base
(unicycle, car-like, omnidirectional, two-steering; Chapter 5): the dynamic extension's
ρ (5.1), p, the mounting; its real-base effects go in `[plant.base]`, odometry noise in
`[simulation.sensors]` (N + 3 + δ_s readings), the start in `[simulation.initial]` with
`kind = \"base_near_path\"` (S7's) or `\"mobile\"` (explicit).

Gains of the controller follow the thesis: tangential PI (3.17) `speed_pi` or PD
`position_pd`; transversal `pd` or robust (3.20) `robust`, with P − 1 entries per gain
list; redundancy (4.17)–(4.19) with the bias (4.18).
";

fn resolve<'a>(root: &'a Value, v: &'a Value) -> &'a Value {
    match v.get("$ref").and_then(Value::as_str) {
        Some(r) => {
            let name = r.rsplit('/').next().unwrap_or(r);
            root.get("$defs").and_then(|d| d.get(name)).unwrap_or(v)
        }
        None => v,
    }
}

/// The non-null alternative of an `Option` (anyOf [X, null]), else `v`.
fn strip_null<'a>(root: &'a Value, v: &'a Value) -> &'a Value {
    if let Some(any) = v.get("anyOf").and_then(Value::as_array) {
        let non_null: Vec<&Value> = any
            .iter()
            .filter(|a| a.get("type").and_then(Value::as_str) != Some("null"))
            .collect();
        if non_null.len() == 1 {
            return resolve(root, non_null[0]);
        }
    }
    resolve(root, v)
}

fn consts(root: &Value, v: &Value) -> Option<Vec<String>> {
    let v = strip_null(root, v);
    if let Some(e) = v.get("enum").and_then(Value::as_array) {
        return Some(e.iter().map(|x| x.to_string()).collect());
    }
    let alts = v.get("oneOf").and_then(Value::as_array)?;
    alts.iter()
        .map(|a| a.get("const").map(|c| c.to_string()))
        .collect::<Option<Vec<_>>>()
}

fn type_name(root: &Value, v: &Value) -> String {
    if let Some(c) = consts(root, v) {
        return c.join(" \\| ");
    }
    let v = strip_null(root, v);
    if let Some(c) = v.get("const") {
        return c.to_string();
    }
    let t = match v.get("type") {
        Some(Value::String(s)) => s.clone(),
        Some(Value::Array(a)) => a
            .iter()
            .filter_map(Value::as_str)
            .filter(|s| *s != "null")
            .collect::<Vec<_>>()
            .join(" or "),
        _ => {
            if v.get("oneOf").is_some() {
                "table (see below)".into()
            } else {
                "value".into()
            }
        }
    };
    if t == "object" {
        return "table".into();
    }
    if t == "array" {
        let item = v
            .get("items")
            .map(|i| type_name(root, i))
            .or_else(|| {
                v.get("prefixItems").and_then(Value::as_array).map(|p| {
                    format!(
                        "({})",
                        p.iter()
                            .map(|i| type_name(root, i))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })
            })
            .unwrap_or_else(|| "value".into());
        let n = match (v.get("minItems"), v.get("maxItems")) {
            (Some(a), Some(b)) if a == b => format!("{a} × "),
            _ => String::new(),
        };
        return format!("array of {n}{item}");
    }
    t
}

fn one_line(s: &str) -> String {
    s.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .replace('|', "\\|")
}

fn is_table(root: &Value, v: &Value) -> bool {
    let v = strip_null(root, v);
    v.get("properties").is_some()
        || v.get("oneOf")
            .and_then(Value::as_array)
            .is_some_and(|a| a.iter().any(|x| x.get("properties").is_some()))
}

/// Writes the rows of one object schema under `heading`, then its sub-tables.
fn section(root: &Value, heading: &str, v: &Value, out: &mut String) {
    let v = strip_null(root, v);
    if let Some(alts) = v.get("oneOf").and_then(Value::as_array)
        && alts.iter().any(|a| a.get("properties").is_some())
    {
        if let Some(d) = v.get("description").and_then(Value::as_str) {
            out.push_str(&format!("## `{heading}`\n\n{}\n\n", one_line(d)));
        }
        for a in alts {
            let a = resolve(root, a);
            let tag = a
                .get("properties")
                .and_then(Value::as_object)
                .and_then(|p| p.iter().find(|(_, s)| s.get("const").is_some()))
                .map(|(k, s)| format!("{k} = {}", s["const"]));
            let h = match tag {
                Some(t) => format!("{heading}` with `{t}"),
                None => heading.to_string(),
            };
            section(root, &h, a, out);
        }
        return;
    }
    let Some(props) = v.get("properties").and_then(Value::as_object) else {
        return;
    };
    let required: Vec<&str> = v
        .get("required")
        .and_then(Value::as_array)
        .map(|r| r.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    out.push_str(&format!("## `{heading}`\n\n"));
    if let Some(d) = v.get("description").and_then(Value::as_str) {
        out.push_str(&format!("{}\n\n", one_line(d)));
    }
    out.push_str("| key | type | default | description |\n|---|---|---|---|\n");
    let mut subs = Vec::new();
    for (k, p) in props {
        let desc = p
            .get("description")
            .or_else(|| strip_null(root, p).get("description"))
            .and_then(Value::as_str)
            .unwrap_or("");
        let default = if required.contains(&k.as_str()) {
            "required".to_string()
        } else {
            match p.get("default") {
                Some(Value::Null) | None => "unset".into(),
                Some(d) => format!("`{d}`"),
            }
        };
        out.push_str(&format!(
            "| `{k}` | {} | {default} | {} |\n",
            type_name(root, p),
            one_line(desc)
        ));
        if is_table(root, p) {
            subs.push((k.clone(), p));
        } else if let Some(items) = strip_null(root, p).get("items")
            && is_table(root, items)
        {
            // An array of tables ([[robot.drives]]): one section for its entries.
            subs.push((format!("{k}[]"), items));
        }
    }
    out.push('\n');
    for (k, p) in subs {
        let h = if heading.is_empty() {
            k
        } else {
            format!("{}.{k}", heading.split('`').next().unwrap_or(heading))
        };
        section(root, &h, p, out);
    }
}

/// The Markdown of docs/scenarios.md.
pub fn markdown() -> String {
    let root = json_schema();
    let mut out = String::from(INTRO);
    out.push('\n');
    if let Some(props) = root.get("properties").and_then(Value::as_object) {
        for (k, p) in props {
            section(&root, k, p, &mut out);
        }
    }
    while out.ends_with("\n\n") {
        out.pop();
    }
    out
}
