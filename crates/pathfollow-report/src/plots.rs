//! The thesis's figures for one run, drawn with plotters into PNG (bitmap backend, PNG
//! encoding by the `png` crate) and SVG.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::font::FAMILY;
use crate::{ReportError, ReportOptions, RunRecord, SceneFrame};

/// One figure of a report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Figure {
    /// Output position y against the path in 3D (Figure 4.9; base snapshots as in
    /// Figures 5.3 and 5.10).
    Output3d,
    /// The same from above (x–y plane).
    TopView,
    /// η and ξ of (4.11) (Figure 4.11).
    TransformedStates,
    /// Joint coordinates x_c with their limits and preferred ranges (Figure 4.12).
    JointAngles,
    /// Applied and commanded inputs with their limits (Figure 4.13).
    Inputs,
    /// k*, λ* and the iterations of Algorithm 1 (Figure 4.10).
    Algorithm1,
    /// A pose path's orientation error (issue 17): the tool's angle from the commanded
    /// orientation (or axis) at the nearest path point, and the held orientation
    /// components of ξ1.
    OrientationError,
}

impl Figure {
    /// Every figure, in report order.
    pub const ALL: &'static [Figure] = &[
        Figure::Output3d,
        Figure::TopView,
        Figure::TransformedStates,
        Figure::JointAngles,
        Figure::Inputs,
        Figure::Algorithm1,
        Figure::OrientationError,
    ];

    /// The file stem (`output_3d` → `output_3d.png`, `output_3d.svg`).
    pub fn stem(self) -> &'static str {
        match self {
            Figure::Output3d => "output_3d",
            Figure::TopView => "top_view",
            Figure::TransformedStates => "transformed_states",
            Figure::JointAngles => "joint_angles",
            Figure::Inputs => "inputs",
            Figure::Algorithm1 => "algorithm1",
            Figure::OrientationError => "orientation_error",
        }
    }

    /// The figure's title.
    pub fn title(self) -> &'static str {
        match self {
            Figure::Output3d => "Output position against the path (cf. Fig. 4.9, 5.3, 5.10)",
            Figure::TopView => "Top view (x–y plane)",
            Figure::TransformedStates => "Transformed states η and ξ (cf. Fig. 4.11)",
            Figure::JointAngles => "Joint angles with their limits (cf. Fig. 4.12)",
            Figure::Inputs => "Control effort with its limits (cf. Fig. 4.13)",
            Figure::Algorithm1 => "Algorithm 1: k*, λ* and iterations (cf. Fig. 4.10)",
            Figure::OrientationError => "Orientation error of the tool (pose paths)",
        }
    }

    /// Whether the record has what the figure needs.
    pub fn applies(self, r: &RunRecord) -> bool {
        let s = &r.series;
        match self {
            Figure::Output3d | Figure::TopView => s.get("y0").is_some() || !r.path.is_empty(),
            Figure::TransformedStates => s.get("eta1").is_some(),
            Figure::JointAngles => !r.joints.is_empty(),
            Figure::Inputs => !r.inputs.is_empty(),
            Figure::Algorithm1 => s.get_any(&["segment", "k_star"]).is_some(),
            Figure::OrientationError => s.get("orientation_error").is_some(),
        }
    }

    /// Pixel size of the PNG (and of the SVG's view box).
    pub fn size(self, r: &RunRecord) -> (u32, u32) {
        let panels = |n: usize| (1000, 60 + 230 * n.max(1) as u32);
        match self {
            Figure::Output3d => (1000, 850),
            Figure::TopView => (900, 900),
            Figure::TransformedStates => panels(4),
            Figure::JointAngles => panels(r.joints.len()),
            Figure::Inputs => panels(r.inputs.len()),
            Figure::Algorithm1 => panels(3),
            Figure::OrientationError => panels(2),
        }
    }
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn plot_err(figure: Figure) -> impl FnOnce(Box<dyn std::error::Error>) -> ReportError {
    move |e| ReportError::Plot {
        figure: figure.stem(),
        message: e.to_string(),
    }
}

/// Renders `figure` as a PNG file's bytes.
pub fn render_png(figure: Figure, r: &RunRecord, o: &ReportOptions) -> Result<Vec<u8>, ReportError> {
    crate::font::register()?;
    let (w, h) = figure.size(r);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(figure, r, o, &root).map_err(plot_err(figure))?;
        root.present().map_err(|e| plot_err(figure)(e.into()))?;
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| plot_err(figure)(e.into()))?;
        writer
            .write_image_data(&buf)
            .map_err(|e| plot_err(figure)(e.into()))?;
    }
    Ok(out)
}

/// Renders `figure` as an SVG document.
pub fn render_svg(figure: Figure, r: &RunRecord, o: &ReportOptions) -> Result<String, ReportError> {
    crate::font::register()?;
    let size = figure.size(r);
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        draw(figure, r, o, &root).map_err(plot_err(figure))?;
        root.present().map_err(|e| plot_err(figure)(e.into()))?;
    }
    Ok(s)
}

fn draw<DB: DrawingBackend>(
    f: Figure,
    r: &RunRecord,
    o: &ReportOptions,
    root: &DrawingArea<DB, Shift>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    match f {
        Figure::Output3d => draw_3d(r, o, root),
        Figure::TopView => draw_top(r, o, root),
        Figure::TransformedStates => {
            let p = transformed_panels(r, o);
            draw_panels(root, &format!("{}: transformed states", r.scenario), &p)
        }
        Figure::JointAngles => {
            let p = limited_panels(r, o, true);
            draw_panels(root, &format!("{}: joint angles", r.scenario), &p)
        }
        Figure::Inputs => {
            let p = limited_panels(r, o, false);
            draw_panels(root, &format!("{}: control effort", r.scenario), &p)
        }
        Figure::Algorithm1 => {
            let p = algorithm1_panels(r, o);
            draw_panels(root, &format!("{}: Algorithm 1", r.scenario), &p)
        }
        Figure::OrientationError => {
            let p = orientation_panels(r, o);
            draw_panels(root, &format!("{}: orientation error", r.scenario), &p)
        }
    }
}

// ---------------------------------------------------------------------------------------
// Data helpers.

/// Indices 0, s, 2s, …, n − 1 with at most about `max` of them.
pub(crate) fn decimate(n: usize, max: usize) -> Vec<usize> {
    if n == 0 {
        return Vec::new();
    }
    let stride = n.div_ceil(max.max(2) - 1).max(1);
    let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
    if idx.last() != Some(&(n - 1)) {
        idx.push(n - 1);
    }
    idx
}

/// The finite range of `values`, padded by 5 % (a constant gets ±1 % or ±1e-3).
fn padded_range(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 1e-12 * (lo.abs() + hi.abs()).max(1e-300) && span > 0.0 {
        0.05 * span
    } else {
        (0.01 * lo.abs()).max(1e-3)
    };
    (lo - pad, hi + pad)
}

const PATH_COLOR: RGBColor = RGBColor(40, 40, 40);
const TRACE_COLOR: RGBColor = RGBColor(31, 119, 180);
const ROBOT_COLOR: RGBColor = RGBColor(120, 120, 120);
const BASE_COLOR: RGBColor = RGBColor(44, 160, 44);
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// A tick label with two decimals and no negative zero.
fn tick(v: f64) -> String {
    let s = format!("{v:.2}");
    if s == "-0.00" { "0.00".into() } else { s }
}

fn font(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().into()
}

struct Trace {
    label: String,
    xs: Vec<f64>,
    ys: Vec<f64>,
    color: RGBColor,
    width: u32,
    dashed: bool,
    step: bool,
}

struct Panel {
    y_label: String,
    traces: Vec<Trace>,
    limits: Option<(f64, f64)>,
    band: Option<(f64, f64)>,
}

fn series_trace(
    r: &RunRecord,
    o: &ReportOptions,
    column: &[f64],
    scale: f64,
    label: String,
    color: RGBColor,
) -> Option<Trace> {
    let t = r.series.time()?;
    let idx = decimate(t.len(), o.max_plot_points);
    Some(Trace {
        label,
        xs: idx.iter().map(|&k| t[k]).collect(),
        ys: idx.iter().map(|&k| column[k] * scale).collect(),
        color,
        width: 1,
        dashed: false,
        step: false,
    })
}

fn superscript(j: usize) -> String {
    const S: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    j.to_string()
        .chars()
        .map(|c| c.to_digit(10).map_or(c, |d| S[d as usize]))
        .collect()
}

fn transformed_panels(r: &RunRecord, o: &ReportOptions) -> Vec<Panel> {
    let s = &r.series;
    let mut panels = Vec::new();
    let mut one = |name: &str, scale: f64, label: &str, y_label: &str, extra: Option<(&str, &str)>| {
        let Some(c) = s.get(name) else { return };
        let mut traces: Vec<Trace> = series_trace(r, o, c, scale, label.into(), PALETTE[0])
            .into_iter()
            .collect();
        if let Some((col, lab)) = extra
            && let Some(c) = s.get(col)
            && let Some(mut t) = series_trace(r, o, c, scale, lab.into(), PALETTE[1])
        {
            t.dashed = true;
            traces.push(t);
        }
        panels.push(Panel {
            y_label: y_label.into(),
            traces,
            limits: None,
            band: None,
        });
    };
    one("eta1", 1.0, "η₁ (arc length)", "η₁ (m)", None::<(&str, &str)>);
    one("eta2", 1.0, "η₂", "η₂ (m/s)", Some(("eta2_ref", "η₂ reference")));
    for (prefix, y_label, sym) in [("xi1_", "ξ₁ (mm)", "ξ₁"), ("xi2_", "ξ₂ (mm/s)", "ξ₂")] {
        let cols = s.indexed(prefix, 1);
        if cols.is_empty() {
            continue;
        }
        let traces = cols
            .iter()
            .enumerate()
            .filter_map(|(i, (_, c))| {
                series_trace(
                    r,
                    o,
                    c,
                    1e3,
                    format!("{sym}{}", superscript(i + 1)),
                    PALETTE[i % PALETTE.len()],
                )
            })
            .collect();
        panels.push(Panel {
            y_label: y_label.into(),
            traces,
            limits: None,
            band: None,
        });
    }
    panels
}

fn limited_panels(r: &RunRecord, o: &ReportOptions, joints: bool) -> Vec<Panel> {
    let channels = if joints { &r.joints } else { &r.inputs };
    channels
        .iter()
        .filter_map(|c| {
            let values = r.series.get(&c.column)?;
            let (scale, unit) = if c.unit == "rad" {
                (180.0 / std::f64::consts::PI, "deg".to_string())
            } else {
                (1.0, c.unit.clone())
            };
            let mut traces = Vec::new();
            if !joints {
                let cmd_name = c.column.replacen('u', "u_cmd", 1);
                if let Some(cmd) = r.series.get(&cmd_name)
                    && let Some(t) = series_trace(r, o, cmd, scale, "commanded".into(), PALETTE[4])
                {
                    traces.push(t);
                }
            }
            let label = if joints {
                c.label.clone()
            } else {
                "applied".to_string()
            };
            traces.extend(series_trace(r, o, values, scale, label, PALETTE[0]));
            Some(Panel {
                y_label: if unit.is_empty() {
                    c.label.clone()
                } else {
                    format!("{} ({unit})", c.label)
                },
                traces,
                limits: Some((c.min * scale, c.max * scale)),
                band: c.preferred.map(|(a, b)| (a * scale, b * scale)),
            })
        })
        .collect()
}

fn algorithm1_panels(r: &RunRecord, o: &ReportOptions) -> Vec<Panel> {
    let s = &r.series;
    let mut panels = Vec::new();
    for (names, label, y_label, step) in [
        (&["segment", "k_star"][..], "k* (segment)", "k*", true),
        (
            &["lambda", "lambda_star"][..],
            "λ* (segment parameter)",
            "λ*",
            false,
        ),
        (&["iterations"][..], "iterations", "iterations", true),
    ] {
        if let Some(c) = s.get_any(names)
            && let Some(mut t) = series_trace(r, o, c, 1.0, label.into(), PALETTE[0])
        {
            t.step = step;
            panels.push(Panel {
                y_label: y_label.into(),
                traces: vec![t],
                limits: None,
                band: None,
            });
        }
    }
    panels
}

/// The orientation error (mrad) and the held orientation components of ξ1 (mrad): the
/// pose tube's ŷ rows after the position's (`xi1_3` on; the free one, the last, left out).
fn orientation_panels(r: &RunRecord, o: &ReportOptions) -> Vec<Panel> {
    let s = &r.series;
    let mut panels = Vec::new();
    if let Some(c) = s.get("orientation_error")
        && let Some(t) = series_trace(
            r,
            o,
            c,
            1e3,
            "angle to the commanded orientation".into(),
            PALETTE[0],
        )
    {
        panels.push(Panel {
            y_label: "error (mrad)".into(),
            traces: vec![t],
            limits: None,
            band: None,
        });
    }
    let held = r.held_orientation_components;
    let traces: Vec<Trace> = (0..held)
        .filter_map(|i| {
            let c = s.get(&format!("xi1_{}", i + 3))?;
            series_trace(
                r,
                o,
                c,
                1e3,
                format!("ξ₁{}", superscript(i + 3)),
                PALETTE[i % PALETTE.len()],
            )
        })
        .collect();
    if !traces.is_empty() {
        panels.push(Panel {
            y_label: "held components (mrad)".into(),
            traces,
            limits: None,
            band: None,
        });
    }
    panels
}

// ---------------------------------------------------------------------------------------
// Stacked time panels.

fn draw_panels<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str, panels: &[Panel]) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let body = root.titled(title, font(24))?;
    if panels.is_empty() {
        return Ok(());
    }
    let areas = body.split_evenly((panels.len(), 1));
    let (mut t0, mut t1) = (f64::INFINITY, f64::NEG_INFINITY);
    for t in panels.iter().flat_map(|p| &p.traces) {
        if let (Some(a), Some(b)) = (t.xs.first(), t.xs.last()) {
            t0 = t0.min(*a);
            t1 = t1.max(*b);
        }
    }
    if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
        (t0, t1) = (t0.min(0.0), t0.max(0.0) + 1.0);
    }
    for (i, (area, p)) in areas.iter().zip(panels).enumerate() {
        let last = i + 1 == panels.len();
        let data = p.traces.iter().flat_map(|t| t.ys.iter().copied());
        let (mut lo, mut hi) = padded_range(data);
        if let Some((a, b)) = p.band {
            (lo, hi) = padded_range([lo, hi, a, b]);
        }
        // Show a limit if it is within half the data span of the data.
        if let Some((a, b)) = p.limits {
            let span = hi - lo;
            let near = |v: f64| v.is_finite() && v > lo - 0.5 * span && v < hi + 0.5 * span;
            let mut vals = vec![lo, hi];
            vals.extend([a, b].into_iter().filter(|&v| near(v)));
            (lo, hi) = padded_range(vals);
        }
        let mut chart = ChartBuilder::on(area)
            .margin_left(10)
            .margin_right(20)
            .margin_top(8)
            .margin_bottom(4)
            .x_label_area_size(if last { 45 } else { 22 })
            .y_label_area_size(85)
            .build_cartesian_2d(t0..t1, lo..hi)?;
        chart
            .configure_mesh()
            .x_desc(if last { "t (s)" } else { "" })
            .y_desc(p.y_label.as_str())
            .label_style(font(14))
            .axis_desc_style(font(16))
            .light_line_style(WHITE)
            .bold_line_style(BLACK.mix(0.12))
            .y_labels(6)
            .draw()?;
        if let Some((a, b)) = p.band {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(t0, a), (t1, b)],
                    BASE_COLOR.mix(0.15).filled(),
                )))?
                .label("preferred range")
                .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], BASE_COLOR.mix(0.3).filled()));
        }
        if let Some((a, b)) = p.limits {
            let mut labelled = false;
            for (v, outside) in [(a, (lo, a)), (b, (b, hi))] {
                if !(v.is_finite() && v > lo && v < hi) {
                    continue;
                }
                let red = RGBColor(214, 39, 40);
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(t0, outside.0), (t1, outside.1)],
                    red.mix(0.10).filled(),
                )))?;
                let line = chart.draw_series(DashedLineSeries::new(
                    [(t0, v), (t1, v)],
                    8,
                    5,
                    red.stroke_width(2),
                ))?;
                if !labelled {
                    line.label("limit").legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2))
                    });
                    labelled = true;
                }
            }
        }
        for t in &p.traces {
            let style = t.color.stroke_width(t.width);
            let pts: Vec<(f64, f64)> = if t.step {
                let mut v = Vec::with_capacity(2 * t.xs.len());
                for k in 0..t.xs.len() {
                    if k > 0 {
                        v.push((t.xs[k], t.ys[k - 1]));
                    }
                    v.push((t.xs[k], t.ys[k]));
                }
                v
            } else {
                t.xs.iter().copied().zip(t.ys.iter().copied()).collect()
            };
            let pts: Vec<(f64, f64)> = pts.into_iter().filter(|(_, y)| y.is_finite()).collect();
            let anno = if t.dashed {
                chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))?
            } else {
                chart.draw_series(LineSeries::new(pts, style))?
            };
            anno.label(t.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .label_font(font(14))
            .draw()?;
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// The path, the trace and the robot.

/// The frames shown as snapshots: for a mobile base one every `period` seconds (as the
/// thesis's figures), for a fixed base the first and the last.
fn snapshots<'a>(r: &'a RunRecord, o: &ReportOptions) -> Vec<&'a SceneFrame> {
    let Some(scene) = &r.scene else { return Vec::new() };
    let frames = &scene.frames;
    let (Some(first), Some(last)) = (frames.first(), frames.last()) else {
        return Vec::new();
    };
    let mobile = frames.iter().any(|f| f.base.is_some());
    if !mobile || o.snapshot_period.is_nan() || o.snapshot_period <= 0.0 {
        return if frames.len() > 1 {
            vec![first, last]
        } else {
            vec![first]
        };
    }
    let mut out = Vec::new();
    let mut next = first.t;
    for f in frames {
        if f.t >= next {
            out.push(f);
            next +=
                o.snapshot_period * ((f.t - next) / o.snapshot_period).floor().max(0.0) + o.snapshot_period;
        }
    }
    out
}

/// The footprint of the base at `pose` in world coordinates (closed).
fn footprint_world(r: &RunRecord, f: &SceneFrame) -> Vec<[f64; 2]> {
    let (Some(scene), Some(b)) = (&r.scene, f.base) else {
        return Vec::new();
    };
    let (s, c) = b.theta.sin_cos();
    let mut pts: Vec<[f64; 2]> = scene
        .footprint
        .iter()
        .map(|p| [b.x + c * p[0] - s * p[1], b.y + s * p[0] + c * p[1]])
        .collect();
    if let Some(&p) = pts.first() {
        pts.push(p);
    }
    pts
}

fn decimated_trace(r: &RunRecord, o: &ReportOptions) -> Vec<[f64; 3]> {
    let trace = r.output_trace();
    decimate(trace.len(), o.max_plot_points)
        .into_iter()
        .map(|k| trace[k])
        .collect()
}

fn all_points(r: &RunRecord, trace: &[[f64; 3]], snaps: &[&SceneFrame]) -> Vec<[f64; 3]> {
    let mut pts: Vec<[f64; 3]> = r.path.iter().chain(trace).copied().collect();
    for f in snaps {
        pts.extend(&f.arm);
        pts.extend(footprint_world(r, f).iter().map(|p| [p[0], p[1], 0.0]));
    }
    pts.retain(|p| p.iter().all(|v| v.is_finite()));
    pts
}

fn draw_3d<DB: DrawingBackend>(r: &RunRecord, o: &ReportOptions, root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let trace = decimated_trace(r, o);
    let snaps = snapshots(r, o);
    let pts = all_points(r, &trace, &snaps);
    // A cube around everything, so that the path keeps its shape.
    let mut c = [0.0; 3];
    let mut half: f64 = 1e-3;
    for a in 0..3 {
        let (lo, hi) = padded_range(pts.iter().map(|p| p[a]));
        c[a] = 0.5 * (lo + hi);
        half = half.max(0.5 * (hi - lo));
    }
    let rng = |a: usize| (c[a] - half)..(c[a] + half);
    let mobile = snaps.iter().any(|f| f.base.is_some());
    let caption = format!("{}: output y against the path (x, y, z in m; z up)", r.scenario);
    // plotters' 3D y axis is vertical: world (x, y, z) is drawn at (x, z, y).
    let mut chart = ChartBuilder::on(root)
        .caption(caption, font(24))
        .margin(20)
        .build_cartesian_3d(rng(0), rng(2), rng(1))?;
    chart.with_projection(|mut p| {
        p.yaw = 0.75;
        p.pitch = 0.4;
        p.scale = 0.8;
        p.into_matrix()
    });
    chart
        .configure_axes()
        .label_style(font(13))
        .light_grid_style(BLACK.mix(0.08))
        .bold_grid_style(BLACK.mix(0.15))
        .max_light_lines(1)
        .x_formatter(&|v| tick(*v))
        .y_formatter(&|v| tick(*v))
        .z_formatter(&|v| tick(*v))
        .draw()?;
    let w = |p: &[f64; 3]| (p[0], p[2], p[1]);
    let (x1, z0, y0) = (c[0] + half, c[2] - half, c[1] - half);
    chart.draw_series([
        Text::new("x", (x1, z0, y0), font(18)),
        Text::new("y", (c[0] - half, z0, c[1] + half), font(18)),
        Text::new("z", (c[0] - half, c[2] + half, y0), font(18)),
    ])?;
    for (k, f) in snaps.iter().enumerate() {
        let arm = chart.draw_series(LineSeries::new(f.arm.iter().map(w), ROBOT_COLOR.stroke_width(2)))?;
        if k == 0 {
            arm.label(if mobile {
                "arm (snapshots)"
            } else {
                "arm at start and end"
            })
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], ROBOT_COLOR.stroke_width(2)));
        }
        chart.draw_series(f.arm.iter().map(|p| Circle::new(w(p), 3, ROBOT_COLOR.filled())))?;
        let fp = footprint_world(r, f);
        if !fp.is_empty() {
            let base = chart.draw_series(LineSeries::new(
                fp.iter().map(|p| (p[0], 0.0, p[1])),
                BASE_COLOR.stroke_width(2),
            ))?;
            if k == 0 {
                base.label(format!("base every {} s", o.snapshot_period))
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BASE_COLOR.stroke_width(2)));
            }
        }
    }
    let mut path: Vec<(f64, f64, f64)> = r.path.iter().map(w).collect();
    if r.path_closed
        && let Some(&p) = path.first()
    {
        path.push(p);
    }
    chart
        .draw_series(DashedLineSeries::new(path, 6, 4, PATH_COLOR.stroke_width(2)))?
        .label("path")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PATH_COLOR.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(trace.iter().map(w), TRACE_COLOR.stroke_width(2)))?
        .label("output y")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], TRACE_COLOR.stroke_width(2)));
    // A pose output: the tool's x (red) and z (navy; the trace is blue) axes at about 24
    // instants along the trace, from the plant's own orientation.
    if let Some(scene) = &r.scene {
        let with_tool: Vec<&SceneFrame> = scene.frames.iter().filter(|f| f.tool.is_some()).collect();
        let length = 0.08 * half;
        let red = RGBColor(214, 39, 40);
        let navy = RGBColor(20, 20, 120);
        for (i, k) in decimate(with_tool.len(), 24).into_iter().enumerate() {
            let f = with_tool[k];
            let (Some(axes), Some(p)) = (f.tool, f.arm.last()) else {
                continue;
            };
            for (axis, color, name) in [(0, red, "tool x-axis"), (2, navy, "tool z-axis")] {
                let tip = [0, 1, 2].map(|a| p[a] + length * axes[axis][a]);
                let s = chart.draw_series(LineSeries::new([w(p), w(&tip)], color.stroke_width(2)))?;
                if i == 0 {
                    s.label(name).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
                }
            }
        }
    }
    if let Some(p) = trace.first() {
        let green = RGBColor(44, 160, 44);
        chart
            .draw_series(std::iter::once(Circle::new(w(p), 6, green.filled())))?
            .label("start")
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, green.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .label_font(font(15))
        .draw()?;
    Ok(())
}

fn draw_top<DB: DrawingBackend>(r: &RunRecord, o: &ReportOptions, root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let trace = decimated_trace(r, o);
    let snaps = snapshots(r, o);
    let pts = all_points(r, &trace, &snaps);
    let (xl, xh) = padded_range(pts.iter().map(|p| p[0]));
    let (yl, yh) = padded_range(pts.iter().map(|p| p[1]));
    // Equal scales: the plot area is square, so give both axes the same span.
    let half = 0.5 * (xh - xl).max(yh - yl);
    let (cx, cy) = (0.5 * (xl + xh), 0.5 * (yl + yh));
    let mut chart = ChartBuilder::on(root)
        .caption(format!("{}: top view", r.scenario), font(24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((cx - half)..(cx + half), (cy - half)..(cy + half))?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style(font(14))
        .axis_desc_style(font(16))
        .light_line_style(WHITE)
        .bold_line_style(BLACK.mix(0.12))
        .draw()?;
    let mobile = snaps.iter().any(|f| f.base.is_some());
    for (k, f) in snaps.iter().enumerate() {
        let arm = chart.draw_series(LineSeries::new(
            f.arm.iter().map(|p| (p[0], p[1])),
            ROBOT_COLOR.stroke_width(2),
        ))?;
        if k == 0 {
            arm.label(if mobile {
                "arm (snapshots)"
            } else {
                "arm at start and end"
            })
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], ROBOT_COLOR.stroke_width(2)));
        }
        let fp = footprint_world(r, f);
        if let (false, Some(b)) = (fp.is_empty(), f.base) {
            let base = chart.draw_series(LineSeries::new(
                fp.iter().map(|p| (p[0], p[1])),
                BASE_COLOR.stroke_width(2),
            ))?;
            if k == 0 {
                base.label(format!("base every {} s", o.snapshot_period))
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BASE_COLOR.stroke_width(2)));
            }
            // Heading: a line from the centre towards the front of the footprint.
            let reach = scene_reach(r);
            chart.draw_series(std::iter::once(PathElement::new(
                vec![
                    (b.x, b.y),
                    (b.x + reach * b.theta.cos(), b.y + reach * b.theta.sin()),
                ],
                BASE_COLOR.stroke_width(2),
            )))?;
        }
    }
    let mut path: Vec<(f64, f64)> = r.path.iter().map(|p| (p[0], p[1])).collect();
    if r.path_closed
        && let Some(&p) = path.first()
    {
        path.push(p);
    }
    chart
        .draw_series(DashedLineSeries::new(path, 6, 4, PATH_COLOR.stroke_width(2)))?
        .label("path")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PATH_COLOR.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            trace.iter().map(|p| (p[0], p[1])),
            TRACE_COLOR.stroke_width(2),
        ))?
        .label("output y")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], TRACE_COLOR.stroke_width(2)));
    if let Some(p) = trace.first() {
        let green = RGBColor(44, 160, 44);
        chart
            .draw_series(std::iter::once(Circle::new((p[0], p[1]), 6, green.filled())))?
            .label("start")
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, green.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .label_font(font(15))
        .draw()?;
    Ok(())
}

/// Half the largest extent of the footprint (the heading line's length).
fn scene_reach(r: &RunRecord) -> f64 {
    r.scene
        .as_ref()
        .map(|s| s.footprint.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max))
        .unwrap_or(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimate_keeps_ends_and_bounds_the_count() {
        for n in [1, 2, 10, 1999, 2000, 2001, 15001] {
            let idx = decimate(n, 2000);
            assert_eq!(idx[0], 0);
            assert_eq!(*idx.last().unwrap(), n - 1);
            assert!(idx.len() <= 2001, "n = {n}: {}", idx.len());
            assert!(idx.windows(2).all(|w| w[1] > w[0]));
            if n <= 1999 {
                assert_eq!(idx.len(), n);
            }
        }
        assert!(decimate(0, 10).is_empty());
    }

    #[test]
    fn padded_range_covers_the_data() {
        let (lo, hi) = padded_range([1.0, 3.0, f64::NAN, 2.0]);
        assert!(lo < 1.0 && hi > 3.0 && (hi - lo) < 2.5);
        let (lo, hi) = padded_range([5.0, 5.0]);
        assert!(lo < 5.0 && hi > 5.0);
        assert_eq!(padded_range([f64::NAN]), (-1.0, 1.0));
    }
}
