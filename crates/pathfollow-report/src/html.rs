//! `report.html`: one self-contained page (no network, works from file://) with the
//! summary, the figures inlined as SVG, and the 3D playback (three.js bundled inline).

use std::fmt::Write as _;

use serde::{Serialize, Serializer};

use crate::headline::{headline_with_joints, listing_unit};
use crate::plots::{Figure, decimate};
use crate::{ReportOptions, RunRecord};

/// three.js r187 bundled by `js/` (`npm run build`), MIT license (`assets/three-LICENSE`).
static THREE_JS: &str = include_str!("../assets/three.bundle.min.js");
static VIEWER_JS: &str = include_str!("viewer.js");
static THREE_LICENSE: &str = include_str!("../assets/three-LICENSE");

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Text inside a `<script>` element must not contain `</script`.
fn script_safe(s: &str) -> String {
    s.replace("</", "<\\/")
}

/// A number of the playback data, rounded to a few decimals for a compact page. It
/// serializes as the shortest text that reads back (serde_json's), which for the nearest
/// double to a decimal of at most `dp` places is that decimal, and a whole number as an
/// integer (`2`, not `2.0`: zeros and whole seconds are a third of S3's numbers). A
/// non-finite number serializes as `null`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Compact(f64);

impl Serialize for Compact {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let v = self.0;
        // NaN and ±∞ have a NaN fraction and go to serialize_f64, which writes `null`.
        if v.fract() == 0.0 && v.abs() < 1e15 {
            s.serialize_i64(v as i64)
        } else {
            s.serialize_f64(v)
        }
    }
}

/// `v` rounded to `dp` decimals; −0 becomes 0.
fn round(v: f64, dp: i32) -> Compact {
    let scale = 10f64.powi(dp);
    let r = (v * scale).round() / scale;
    Compact(if r == 0.0 { 0.0 } else { r })
}

fn rounded(values: impl IntoIterator<Item = f64>, dp: i32) -> Vec<Compact> {
    values.into_iter().map(|v| round(v, dp)).collect()
}

/// The playback data viewer.js reads from `<script id="run-data">`. Flat arrays (x, y, z
/// or x, y, θ per entry) keep the page small and the reader simple.
#[derive(Serialize)]
struct SceneData {
    /// Frame times (s), to 1 ms.
    t: Vec<Compact>,
    /// The output at the frame times, 3 per frame (m), to 10 µm.
    trace: Vec<Compact>,
    /// The path's polyline, 3 per point (m).
    path: Vec<Compact>,
    /// Whether the polyline closes.
    closed: bool,
    /// Arm points per frame.
    npts: usize,
    /// The arm's points, `npts` × 3 per frame (m).
    arm: Vec<Compact>,
    /// The base pose, 3 per frame (m, m, rad); `null` for a fixed base.
    base: Option<Vec<Compact>>,
    /// The base's footprint polygon in its own frame (m).
    footprint: Vec<[Compact; 2]>,
    /// A pose output's tool frame per frame: its x- and z-axes (3 + 3, unit vectors);
    /// `null` for a position output.
    tool_axes: Option<Vec<Compact>>,
}

/// The playback data: frame times, the output at those times, the path, the arm's
/// points and the base poses, positions rounded to 10 µm.
fn scene_data(r: &RunRecord, o: &ReportOptions) -> SceneData {
    let t_all = r.series.time().unwrap_or(&[]);
    let trace_all = r.output_trace();
    let nearest = |t: f64| -> usize {
        let i = t_all.partition_point(|&x| x < t);
        if i == 0 {
            0
        } else if i >= t_all.len() {
            t_all.len().saturating_sub(1)
        } else if (t_all[i] - t) < (t - t_all[i - 1]) {
            i
        } else {
            i - 1
        }
    };
    let scene_frames: Vec<&crate::SceneFrame> = match &r.scene {
        Some(s) if !s.frames.is_empty() => decimate(s.frames.len(), o.max_frames)
            .into_iter()
            .map(|k| &s.frames[k])
            .collect(),
        _ => Vec::new(),
    };
    let (times, trace_idx): (Vec<f64>, Vec<usize>) = if scene_frames.is_empty() {
        decimate(t_all.len(), o.max_frames)
            .into_iter()
            .map(|k| (t_all[k], k))
            .unzip()
    } else {
        scene_frames.iter().map(|f| (f.t, nearest(f.t))).unzip()
    };
    let base = scene_frames.iter().any(|f| f.base.is_some()).then(|| {
        rounded(
            scene_frames.iter().flat_map(|f| {
                // A frame without a pose among frames with one: drawn at the origin.
                let b = f.base.unwrap_or(crate::BasePose {
                    x: 0.0,
                    y: 0.0,
                    theta: 0.0,
                });
                [b.x, b.y, b.theta]
            }),
            5,
        )
    });
    let footprint = r.scene.as_ref().map_or(&[][..], |sc| sc.footprint.as_slice());
    let tool_axes = scene_frames.iter().any(|f| f.tool.is_some()).then(|| {
        rounded(
            scene_frames.iter().flat_map(|f| {
                let a = f.tool.unwrap_or([[0.0; 3]; 3]);
                [a[0], a[2]].into_iter().flatten()
            }),
            4,
        )
    });
    SceneData {
        t: rounded(times, 3),
        trace: rounded(
            trace_idx
                .iter()
                .flat_map(|&k| trace_all.get(k).copied().unwrap_or([0.0; 3])),
            5,
        ),
        path: rounded(r.path.iter().flatten().copied(), 5),
        closed: r.path_closed,
        npts: scene_frames.first().map_or(0, |f| f.arm.len()),
        arm: rounded(
            scene_frames.iter().flat_map(|f| f.arm.iter().flatten().copied()),
            5,
        ),
        base,
        footprint: footprint
            .iter()
            .map(|p| [round(p[0], 5), round(p[1], 5)])
            .collect(),
        tool_axes,
    }
}

/// [`scene_data`] as JSON. Serializing numbers, booleans and arrays into a string cannot
/// fail (non-finite numbers become `null`); should it ever, the page still opens, with no
/// frames to play (viewer.js says so for an empty `t`).
fn scene_json(r: &RunRecord, o: &ReportOptions) -> String {
    serde_json::to_string(&scene_data(r, o)).unwrap_or_else(|_| r#"{"t":[]}"#.into())
}

fn fmt_value(v: &serde_json::Value) -> String {
    use serde_json::Value;
    match v {
        Value::Null => "—".into(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => match n.as_f64() {
            Some(f) if n.is_f64() => {
                if f == 0.0 || (f.abs() >= 1e-3 && f.abs() < 1e6) {
                    let s = format!("{f:.6}");
                    s.trim_end_matches('0').trim_end_matches('.').to_string()
                } else {
                    format!("{f:.4e}")
                }
            }
            _ => n.to_string(),
        },
        Value::String(s) => s.clone(),
        Value::Array(a) if a.len() <= 8 && a.iter().all(|x| !x.is_object() && !x.is_array()) => {
            format!("[{}]", a.iter().map(fmt_value).collect::<Vec<_>>().join(", "))
        }
        Value::Array(a) => format!("[{} values]", a.len()),
        Value::Object(_) => String::new(),
    }
}

/// Nested keys joined with dots; short arrays inline.
fn flatten(prefix: &str, v: &serde_json::Value, rows: &mut Vec<(String, String)>) {
    match v {
        serde_json::Value::Object(map) => {
            for (k, x) in map {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, rows);
            }
        }
        serde_json::Value::Array(a) if a.len() <= 8 && a.iter().any(|x| x.is_object() || x.is_array()) => {
            for (i, x) in a.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), x, rows);
            }
        }
        other => rows.push((prefix.to_string(), fmt_value(other))),
    }
}

/// The headline table ([`crate::headline`]) of the run's summary, with the record's joint
/// names and units; empty when the summary has no measures.
fn headline_html(r: &RunRecord) -> String {
    let rows = headline_with_joints(&r.summary, &r.joints);
    if rows.is_empty() {
        return String::new();
    }
    let mut h = String::from("<table id=\"headline\">\n");
    for row in rows {
        let _ = writeln!(
            h,
            "<tr><th>{}</th><td class=\"v\">{}</td><td>{}</td><td class=\"note\">{}</td></tr>",
            esc(&row.label),
            esc(&row.value),
            esc(&row.unit),
            esc(&row.note)
        );
    }
    h.push_str("</table>\n");
    h
}

/// The page for `record` with the figures' SVG documents `svgs`.
pub fn render_html(r: &RunRecord, svgs: &[(Figure, String)], o: &ReportOptions) -> String {
    let mut rows = Vec::new();
    flatten("", &r.summary, &mut rows);
    let mut h = String::with_capacity(THREE_JS.len() + 200_000);
    let title = format!("pathfollow report: {}", r.scenario);
    let _ = write!(
        h,
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>
body {{ font-family: "DejaVu Sans", sans-serif; margin: 0 auto; max-width: 1100px; padding: 1em 1.5em; color: #222; }}
h1 {{ font-size: 1.5em; margin-bottom: 0.2em; }}
h2 {{ font-size: 1.2em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }}
table {{ border-collapse: collapse; font-size: 0.9em; }}
td, th {{ border-bottom: 1px solid #e4e4e4; padding: 0.15em 0.8em 0.15em 0; text-align: left; vertical-align: top; }}
td.v {{ font-family: "DejaVu Sans Mono", monospace; }}
#headline td.v {{ text-align: right; }}
#headline {{ font-size: 1em; margin: 0.6em 0 0.4em; }}
td.note, td.u {{ color: #666; }}
#viewer {{ width: 100%; height: 560px; border: 1px solid #ccc; position: relative; }}
#controls {{ display: flex; gap: 0.8em; align-items: center; margin: 0.4em 0; }}
#slider {{ flex: 1; }}
#time {{ font-family: monospace; min-width: 8em; }}
figure.plot {{ margin: 1em 0; }}
figure.plot svg {{ max-width: 100%; height: auto; display: block; }}
figcaption {{ font-weight: bold; margin-bottom: 0.3em; }}
.legend span {{ margin-right: 1.2em; }}
footer {{ margin-top: 2em; font-size: 0.8em; color: #666; }}
</style>
</head>
<body>
<h1>{title}</h1>
<p>{desc}</p>
{headline}<h2>3D playback</h2>
<div id="viewer"></div>
<div id="controls"><button id="play" type="button">Play</button>
<input id="slider" type="range" min="0" max="0" step="1" value="0" aria-label="time">
<span id="time">t = 0.00 s</span>
<label>speed <select id="speed"><option value="0.5">0.5×</option><option value="1" selected>1×</option><option value="2">2×</option><option value="5">5×</option></select></label></div>
<p class="legend"><span style="color:#282828">━ path</span><span style="color:#1f77b4">━ output trace</span><span style="color:#555">━ arm</span><span style="color:#ff7f0e">● joints</span><span style="color:#2ca02c">━ base</span><span style="color:#d62728">━ tool x</span><span style="color:#141478">━ tool z</span> Drag to rotate, scroll to zoom, right-drag to pan.</p>
<h2>Summary</h2>
<table id="summary">
"#,
        title = esc(&title),
        desc = esc(&r.description),
        headline = headline_html(r),
    );
    for (k, v) in &rows {
        let _ = writeln!(
            h,
            "<tr><th>{}</th><td class=\"v\">{}</td><td class=\"u\">{}</td></tr>",
            esc(k),
            esc(v),
            esc(listing_unit(k))
        );
    }
    h.push_str("</table>\n<h2>Figures</h2>\n");
    for (f, svg) in svgs {
        let body = svg.find("<svg").map_or(svg.as_str(), |i| &svg[i..]);
        let stem = f.stem();
        let _ = writeln!(
            h,
            "<figure class=\"plot\" id=\"fig-{stem}\"><figcaption>{} \
             <small>(<a href=\"{stem}.png\">PNG</a>, <a href=\"{stem}.svg\">SVG</a>)</small></figcaption>\n{body}\n</figure>",
            esc(f.title())
        );
    }
    let _ = write!(
        h,
        "<footer>pathfollow-report {}. 3D view: three.js r187 (MIT license), inlined.</footer>\n\
         <script type=\"application/json\" id=\"run-data\">{}</script>\n\
         <!-- three.js license:\n{}-->\n<script>\n{}\n</script>\n<script>\n{}\n</script>\n</body>\n</html>\n",
        env!("CARGO_PKG_VERSION"),
        script_safe(&scene_json(r, o)),
        THREE_LICENSE.replace("--", "- -"),
        script_safe(THREE_JS),
        script_safe(VIEWER_JS),
    );
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_compact_and_scripts_safe() {
        let v = rounded([1.23000, -0.000001, f64::NAN, 2.0, 0.123456789, -1.000004], 5);
        assert_eq!(
            serde_json::to_string(&[Compact(f64::INFINITY), Compact(1e15), Compact(-3.0)]).unwrap(),
            "[null,1000000000000000.0,-3]"
        );
        assert_eq!(serde_json::to_string(&v).unwrap(), "[1.23,0,null,2,0.12346,-1]");
        assert_eq!(script_safe("a</script>b"), "a<\\/script>b");
        assert_eq!(esc("<a & \"b\">"), "&lt;a &amp; &quot;b&quot;&gt;");
    }

    #[test]
    fn the_scene_data_has_the_keys_viewer_js_reads() {
        let r = RunRecord {
            scenario: "x".into(),
            description: String::new(),
            summary: serde_json::Value::Null,
            series: {
                let mut s = crate::TimeSeries::default();
                s.push("t", vec![0.0, 0.02, 0.04]);
                s.push("y0", vec![0.1, 0.2, 0.3]);
                s
            },
            path: vec![[0.0, 0.0, 0.0], [1.0, 0.5, 0.0]],
            path_closed: false,
            joints: Vec::new(),
            inputs: Vec::new(),
            scene: None,
            held_orientation_components: 0,
        };
        assert_eq!(
            scene_json(&r, &ReportOptions::default()),
            "{\"t\":[0,0.02,0.04],\"trace\":[0.1,0,0,0.2,0,0,0.3,0,0],\"path\":[0,0,0,1,0.5,0],\
             \"closed\":false,\"npts\":0,\"arm\":[],\"base\":null,\"footprint\":[],\"tool_axes\":null}"
        );
    }

    #[test]
    fn summary_flattens_nested_objects() {
        let v = serde_json::json!({"measures": {"cross_track": {"max": 0.0123, "rms": 1.5e-7}}, "laps": 2, "name": "S3"});
        let mut rows = Vec::new();
        flatten("", &v, &mut rows);
        assert!(rows.contains(&("measures.cross_track.max".into(), "0.0123".into())));
        assert!(rows.contains(&("measures.cross_track.rms".into(), "1.5000e-7".into())));
        assert!(rows.contains(&("laps".into(), "2".into())));
        assert!(rows.contains(&("name".into(), "S3".into())));
    }
}
