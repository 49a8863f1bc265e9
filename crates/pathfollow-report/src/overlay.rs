//! Overlays of several runs (`pathfollow compare`), in the style of the thesis's
//! Figures 3.2, 3.3 and 3.5: the cross-track distance ‖ξ‖ (the distance from the output to
//! the path, (3.8)) against time for every run on one axes, optionally on a log scale, and
//! every run's output trace against its path in the plane the motion spans (seen from
//! above, x–y, unless the path is vertical, as Chapter 3's circle in x–z). A push on the
//! tool (`pathfollow compare --push`) is marked on both: its time window on the distance
//! plot, and on the top view where each run's tool was when it began, with the force's
//! direction.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::ReportError;
use crate::histogram::{DrawResult, png_with, svg_with, text};

/// One run of an overlay.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OverlayRun {
    /// The legend label (scenario name).
    pub label: String,
    /// Time of each control step (s).
    pub t: Vec<f64>,
    /// Distance from the output to the path at each step (m).
    pub cross_track: Vec<f64>,
    /// The output's position (first three coordinates; z = 0 for a planar output) at
    /// each step (m).
    pub trace: Vec<[f64; 3]>,
    /// The run's path as a polyline, first three coordinates (m).
    pub path: Vec<[f64; 3]>,
    /// Whether the path is closed (the polyline is then drawn back to its start).
    pub path_closed: bool,
    /// A push on the tool during the run, if any.
    pub push: Option<PushMark>,
}

/// Where and when a run was pushed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PushMark {
    /// When the force starts (s).
    pub start: f64,
    /// When it ends (s).
    pub end: f64,
    /// The force (N, world frame, first three coordinates).
    pub force: [f64; 3],
    /// The output's position when the force starts (m).
    pub at: [f64; 3],
}

const SIZE: (u32, u32) = (1000, 620);
const TOP_SIZE: (u32, u32) = (820, 820);
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];
const PATH_COLOR: RGBColor = RGBColor(40, 40, 40);
const PUSH_COLOR: RGBColor = RGBColor(230, 120, 0);
/// Floor of the log-scale axis (m): a distance of exactly 0 is drawn there.
const LOG_FLOOR: f64 = 1e-7;
const MAX_POINTS: usize = 3000;

fn color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// Every `stride`-th index and the last, at most about [`MAX_POINTS`].
fn decimated(n: usize) -> impl Iterator<Item = usize> {
    let stride = n.div_ceil(MAX_POINTS).max(1);
    (0..n)
        .step_by(stride)
        .chain((n > 0 && (n - 1) % stride != 0).then(|| n - 1))
}

fn finite_range(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    (lo <= hi).then_some((lo, hi))
}

/// Draws the series labels of `$chart` in the upper right.
macro_rules! legend {
    ($chart:expr) => {{
        $chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .label_font(text(15))
            .draw()?;
        Ok(())
    }};
}

/// The first run's push (every run of a compare gets the same one).
fn first_push(runs: &[OverlayRun]) -> Option<&PushMark> {
    runs.iter().find_map(|r| r.push.as_ref())
}

/// The legend entry of a push: its force and window.
fn push_label(p: &PushMark) -> String {
    let f = p.force;
    format!(
        "push ({:.0} N) {:.2}–{:.2} s",
        (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt(),
        p.start,
        p.end
    )
}

/// The push's time window over the distance axis from `lo` to `hi`: a shaded band with
/// its edges drawn, so that a short push stays visible on a long run.
fn push_window(p: &PushMark, lo: f64, hi: f64) -> Vec<Rectangle<(f64, f64)>> {
    vec![
        Rectangle::new([(p.start, lo), (p.end, hi)], PUSH_COLOR.mix(0.25).filled()),
        Rectangle::new([(p.start, lo), (p.end, hi)], PUSH_COLOR.stroke_width(1)),
    ]
}

fn draw_cross_track<DB: DrawingBackend>(
    runs: &[OverlayRun],
    log: bool,
    root: &DrawingArea<DB, Shift>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (t0, t1) = finite_range(runs.iter().flat_map(|r| r.t.iter().copied())).unwrap_or((0.0, 1.0));
    let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
    let mm = |d: f64| d * 1e3;
    let caption = "cross-track distance";
    if log {
        let (_, hi) =
            finite_range(runs.iter().flat_map(|r| r.cross_track.iter().copied())).unwrap_or((LOG_FLOOR, 1.0));
        let hi = mm(hi.max(10.0 * LOG_FLOOR) * 2.0);
        let mut chart = ChartBuilder::on(root)
            .caption(format!("{caption} (log scale)"), text(24))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, (mm(LOG_FLOOR)..hi).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc("distance to the path (mm)")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .label_style(text(14))
            .axis_desc_style(text(16))
            .light_line_style(WHITE)
            .bold_line_style(BLACK.mix(0.12))
            .draw()?;
        if let Some(p) = first_push(runs) {
            let (lo, hi) = (mm(LOG_FLOOR), hi);
            chart
                .draw_series(push_window(p, lo, hi))?
                .label(push_label(p))
                .legend(|(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 20, y + 6)], PUSH_COLOR.mix(0.35).filled())
                });
        }
        for (k, r) in runs.iter().enumerate() {
            let c = color(k);
            chart
                .draw_series(LineSeries::new(
                    decimated(r.t.len().min(r.cross_track.len()))
                        .map(|i| (r.t[i], mm(r.cross_track[i].max(LOG_FLOOR)))),
                    c.stroke_width(2),
                ))?
                .label(r.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        legend!(chart)
    } else {
        let (_, hi) =
            finite_range(runs.iter().flat_map(|r| r.cross_track.iter().copied())).unwrap_or((0.0, 1e-3));
        let hi = mm(if hi > 0.0 { hi * 1.05 } else { 1e-3 });
        let mut chart = ChartBuilder::on(root)
            .caption(caption, text(24))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, 0.0..hi)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc("distance to the path (mm)")
            .label_style(text(14))
            .axis_desc_style(text(16))
            .light_line_style(WHITE)
            .bold_line_style(BLACK.mix(0.12))
            .draw()?;
        if let Some(p) = first_push(runs) {
            chart
                .draw_series(push_window(p, 0.0, hi))?
                .label(push_label(p))
                .legend(|(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 20, y + 6)], PUSH_COLOR.mix(0.35).filled())
                });
        }
        for (k, r) in runs.iter().enumerate() {
            let c = color(k);
            chart
                .draw_series(LineSeries::new(
                    decimated(r.t.len().min(r.cross_track.len())).map(|i| (r.t[i], mm(r.cross_track[i]))),
                    c.stroke_width(2),
                ))?
                .label(r.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        }
        legend!(chart)
    }
}

/// The plane of the view: the two axes (of x, y, z) along which the paths and traces
/// extend most, in order; x–y unless the third extends more than one of them.
pub fn view_plane(runs: &[OverlayRun]) -> (usize, usize) {
    let extent = |a: usize| {
        finite_range(
            runs.iter()
                .flat_map(|r| r.trace.iter().chain(r.path.iter()))
                .map(|p| p[a]),
        )
        .map_or(0.0, |(lo, hi)| hi - lo)
    };
    let e = [extent(0), extent(1), extent(2)];
    // The axis left out is the one of least extent (ties keep x–y).
    let drop = if e[2] <= e[0].min(e[1]) {
        2
    } else if e[1] < e[0] {
        1
    } else {
        0
    };
    match drop {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

fn draw_top<DB: DrawingBackend>(runs: &[OverlayRun], root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (a, b) = view_plane(runs);
    let names = ["x", "y", "z"];
    let pts = || runs.iter().flat_map(|r| r.trace.iter().chain(r.path.iter()));
    let (xl, xh) = finite_range(pts().map(|p| p[a])).unwrap_or((-1.0, 1.0));
    let (yl, yh) = finite_range(pts().map(|p| p[b])).unwrap_or((-1.0, 1.0));
    // Equal scales on a square plot: both axes get the larger span, padded by 5 %.
    let half = (0.55 * (xh - xl).max(yh - yl)).max(1e-3);
    let (cx, cy) = (0.5 * (xl + xh), 0.5 * (yl + yh));
    let mut chart = ChartBuilder::on(root)
        .caption(
            if (a, b) == (0, 1) {
                "output against the path, top view".to_string()
            } else {
                format!("output against the path, {}–{} plane", names[a], names[b])
            },
            text(24),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((cx - half)..(cx + half), (cy - half)..(cy + half))?;
    chart
        .configure_mesh()
        .x_desc(format!("{} (m)", names[a]))
        .y_desc(format!("{} (m)", names[b]))
        .label_style(text(14))
        .axis_desc_style(text(16))
        .light_line_style(WHITE)
        .bold_line_style(BLACK.mix(0.12))
        .draw()?;
    let mut drawn: Vec<&[[f64; 3]]> = Vec::new();
    for r in runs {
        if r.path.is_empty() || drawn.contains(&r.path.as_slice()) {
            continue;
        }
        let mut p: Vec<(f64, f64)> = r.path.iter().map(|p| (p[a], p[b])).collect();
        if r.path_closed
            && let Some(&first) = p.first()
        {
            p.push(first);
        }
        let series = chart.draw_series(DashedLineSeries::new(p, 6, 4, PATH_COLOR.stroke_width(2)))?;
        if drawn.is_empty() {
            series
                .label("path")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PATH_COLOR.stroke_width(2)));
        }
        drawn.push(r.path.as_slice());
    }
    for (k, r) in runs.iter().enumerate() {
        let c = color(k);
        chart
            .draw_series(LineSeries::new(
                decimated(r.trace.len()).map(|i| (r.trace[i][a], r.trace[i][b])),
                c.stroke_width(2),
            ))?
            .label(r.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        if let Some(p) = r.trace.first() {
            chart.draw_series(std::iter::once(Circle::new((p[a], p[b]), 5, c.filled())))?;
        }
    }
    // Each run's tool where the push began, and the force's direction in the plane
    // (an arrow of a tenth of the view's width).
    let mut labelled = false;
    for (k, r) in runs.iter().enumerate() {
        let Some(p) = &r.push else { continue };
        let (x, y) = (p.at[a], p.at[b]);
        let (fx, fy) = (p.force[a], p.force[b]);
        let norm = (fx * fx + fy * fy).sqrt();
        let len = 0.2 * half;
        let mut arrow = vec![(x, y)];
        if norm > 0.0 {
            let (ux, uy) = (fx / norm, fy / norm);
            let (tx, ty) = (x + len * ux, y + len * uy);
            // The head: two strokes back from the tip, ±25° off the shaft.
            let (c, s) = (25f64.to_radians().cos(), 25f64.to_radians().sin());
            let h = 0.3 * len;
            arrow.extend([
                (tx, ty),
                (tx - h * (c * ux - s * uy), ty - h * (s * ux + c * uy)),
                (tx, ty),
                (tx - h * (c * ux + s * uy), ty - h * (-s * ux + c * uy)),
            ]);
        }
        let series = chart.draw_series(std::iter::once(PathElement::new(
            arrow,
            PUSH_COLOR.stroke_width(3),
        )))?;
        if !labelled {
            series
                .label(format!("{}, in the view plane", push_label(p)))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PUSH_COLOR.stroke_width(3)));
            labelled = true;
        }
        chart.draw_series(std::iter::once(Cross::new((x, y), 7, color(k).stroke_width(3))))?;
    }
    legend!(chart)
}

/// The cross-track overlay as PNG bytes.
pub fn cross_track_png(runs: &[OverlayRun], log_scale: bool) -> Result<Vec<u8>, ReportError> {
    png_with("cross_track_overlay", SIZE, |root| {
        draw_cross_track(runs, log_scale, root)
    })
}

/// The cross-track overlay as an SVG document.
pub fn cross_track_svg(runs: &[OverlayRun], log_scale: bool) -> Result<String, ReportError> {
    svg_with("cross_track_overlay", SIZE, |root| {
        draw_cross_track(runs, log_scale, root)
    })
}

/// The top-view overlay as PNG bytes.
pub fn top_view_png(runs: &[OverlayRun]) -> Result<Vec<u8>, ReportError> {
    png_with("top_view_overlay", TOP_SIZE, |root| draw_top(runs, root))
}

/// The top-view overlay as an SVG document.
pub fn top_view_svg(runs: &[OverlayRun]) -> Result<String, ReportError> {
    svg_with("top_view_overlay", TOP_SIZE, |root| draw_top(runs, root))
}

/// Writes `cross_track.{png,svg}` and `top_view.{png,svg}` into `dir`, each atomically;
/// returns their paths.
pub fn write_overlays(runs: &[OverlayRun], dir: &Path, log_scale: bool) -> Result<Vec<PathBuf>, ReportError> {
    let mut out = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), ReportError> {
        let p = dir.join(name);
        crate::atomic::write_atomic(&p, bytes)?;
        out.push(p);
        Ok(())
    };
    put("cross_track.png", &cross_track_png(runs, log_scale)?)?;
    put("cross_track.svg", cross_track_svg(runs, log_scale)?.as_bytes())?;
    put("top_view.png", &top_view_png(runs)?)?;
    put("top_view.svg", top_view_svg(runs)?.as_bytes())?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(label: &str, decay: f64) -> OverlayRun {
        let t: Vec<f64> = (0..500).map(|k| k as f64 * 0.02).collect();
        let path: Vec<[f64; 3]> = (0..64)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 64.0;
                [a.cos(), a.sin(), 0.3]
            })
            .collect();
        OverlayRun {
            label: label.into(),
            cross_track: t.iter().map(|t| 0.02 * (-decay * t).exp()).collect(),
            trace: t
                .iter()
                .map(|t| {
                    let r = 1.0 + 0.02 * (-decay * t).exp();
                    [r * t.cos(), r * t.sin(), 0.3]
                })
                .collect(),
            t,
            path,
            path_closed: true,
            push: None,
        }
    }

    #[test]
    fn a_vertical_path_is_drawn_in_its_plane() {
        let mut r = run("vertical", 1.0);
        assert_eq!(view_plane(std::slice::from_ref(&r)), (0, 1));
        for p in r.path.iter_mut().chain(r.trace.iter_mut()) {
            *p = [p[0], 0.0, p[1]];
        }
        assert_eq!(view_plane(std::slice::from_ref(&r)), (0, 2), "x–z");
        for p in r.path.iter_mut().chain(r.trace.iter_mut()) {
            *p = [0.5, p[0], p[2]];
        }
        assert_eq!(view_plane(std::slice::from_ref(&r)), (1, 2), "y–z");
        let svg = top_view_svg(&[r]).expect("svg");
        assert!(svg.contains("y–z plane"), "caption names the plane");
    }

    #[test]
    fn a_push_is_marked_on_both_overlays() {
        let mut runs = [run("pushed", 2.0), run("quiet", 0.5)];
        for r in &mut runs {
            let k = r.t.iter().position(|t| *t >= 4.0).expect("t = 4 s");
            r.push = Some(PushMark {
                start: 4.0,
                end: 4.2,
                force: [0.0, 12.0, 16.0],
                at: r.trace[k],
            });
        }
        for log in [false, true] {
            let svg = cross_track_svg(&runs, log).expect("svg");
            assert_eq!(
                svg.matches("push (20 N) 4.00–4.20 s").count(),
                1,
                "one legend entry"
            );
            assert!(svg.contains("fill=\"#E67800\""), "the shaded window");
        }
        let top = top_view_svg(&runs).expect("svg");
        assert_eq!(
            top.matches("push (20 N) 4.00–4.20 s, in the view plane").count(),
            1
        );
        assert!(top.contains("stroke=\"#E67800\""), "the arrows");
        let plain = cross_track_svg(&[run("quiet", 0.5)], false).expect("svg");
        assert!(!plain.contains("push"), "no push, no mark");
    }

    #[test]
    fn decimation_keeps_the_ends() {
        let idx: Vec<usize> = decimated(10_001).collect();
        assert_eq!(idx.first(), Some(&0));
        assert_eq!(idx.last(), Some(&10_000));
        assert!(idx.len() <= MAX_POINTS + 1, "{}", idx.len());
        assert_eq!(decimated(5).collect::<Vec<_>>(), vec![0, 1, 2, 3, 4]);
    }

    #[test]
    fn overlays_carry_every_run_and_one_shared_path() {
        let runs = [run("fast", 2.0), run("slow", 0.5)];
        for log in [false, true] {
            let svg = cross_track_svg(&runs, log).expect("svg");
            assert!(
                svg.contains("\nfast\n") && svg.contains("\nslow\n"),
                "legend of both runs"
            );
            // Each run's line in its colour.
            assert!(svg.contains("stroke=\"#1F77B4\""), "first colour");
            assert!(svg.contains("stroke=\"#D62728\""), "second colour");
        }
        let top = top_view_svg(&runs).expect("svg");
        assert!(top.contains("top view"), "a horizontal path is seen from above");
        assert_eq!(
            top.matches("\npath\n").count(),
            1,
            "an identical path is drawn once"
        );
        let dir = tempfile::tempdir().expect("tempdir");
        let files = write_overlays(&runs, dir.path(), true).expect("write");
        assert_eq!(files.len(), 4);
        for f in files {
            assert!(
                std::fs::metadata(&f).expect("written").len() > 1000,
                "{}",
                f.display()
            );
        }
    }
}
