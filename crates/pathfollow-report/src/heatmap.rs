//! Heat maps of a grid study (`pathfollow.sweep.grid`): one cell per grid point, its
//! success rate as colour and as text, columns one parameter's values and rows the
//! combinations of the others. Drawn with plotters into PNG and SVG with the embedded
//! font, as the histograms are.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::ReportError;
use crate::histogram::{DrawResult, png_with, svg_with, text, write_png_svg};

/// One heat map: `values[row][column]` in [0, 1] (None: no value, drawn grey).
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// The caption.
    pub title: String,
    /// What the columns are (e.g. `transversal pole a (1/s)`).
    pub column_label: String,
    /// Each column's value as text.
    pub columns: Vec<String>,
    /// Each row's label (the other parameters of its points).
    pub rows: Vec<String>,
    /// Fractions in [0, 1] per row and column.
    pub values: Vec<Vec<Option<f64>>>,
    /// Text written in each cell (e.g. `98 %`); empty: the value as a percentage.
    pub cell_text: Vec<Vec<String>>,
}

/// Red (0) through yellow to green (1).
pub fn colour(v: f64) -> RGBColor {
    let v = v.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
    if v < 0.5 {
        let t = v / 0.5;
        RGBColor(lerp(215.0, 254.0, t), lerp(48.0, 224.0, t), lerp(39.0, 139.0, t))
    } else {
        let t = (v - 0.5) / 0.5;
        RGBColor(lerp(254.0, 26.0, t), lerp(224.0, 152.0, t), lerp(139.0, 80.0, t))
    }
}

fn size(h: &Heatmap) -> (u32, u32) {
    let label = h.rows.iter().map(|r| r.chars().count()).max().unwrap_or(4) as u32;
    let w = (8 * label + 40).clamp(120, 480) + 110 * h.columns.len().max(1) as u32 + 60;
    let hgt = 140 + 56 * h.rows.len().max(1) as u32;
    // The caption at 20 px needs ~10 px a character.
    (w.max(420).max(10 * h.title.chars().count() as u32 + 40), hgt)
}

fn draw<DB: DrawingBackend>(h: &Heatmap, root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (w, _) = size(h);
    let label = h.rows.iter().map(|r| r.chars().count()).max().unwrap_or(4) as u32;
    let left = (8 * label + 40).clamp(120, 480);
    let (nc, nr) = (h.columns.len().max(1) as i32, h.rows.len().max(1) as i32);
    // Segmented axes: cell k spans [k, k + 1], its label sits at its centre.
    let mut chart = ChartBuilder::on(root)
        .caption(h.title.as_str(), text(20))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(left.min(w / 2))
        .build_cartesian_2d((0..nc - 1).into_segmented(), (0..nr - 1).into_segmented())?;
    let name = |labels: &[String], k: &SegmentValue<i32>, flip: bool| match k {
        SegmentValue::CenterOf(k) => {
            let k = if flip { nr - 1 - k } else { *k };
            usize::try_from(k)
                .ok()
                .and_then(|k| labels.get(k))
                .cloned()
                .unwrap_or_default()
        }
        _ => String::new(),
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(nc as usize)
        .y_labels(nr as usize)
        .x_label_formatter(&|k| name(&h.columns, k, false))
        // Row 0 at the top.
        .y_label_formatter(&|k| name(&h.rows, k, true))
        .x_desc(h.column_label.as_str())
        .label_style(text(14))
        .axis_desc_style(text(15))
        .draw()?;
    let centred = text(15).pos(Pos::new(HPos::Center, VPos::Center));
    for (r, row) in h.values.iter().enumerate() {
        let y = nr - 1 - r as i32;
        for (c, v) in row.iter().enumerate() {
            let c = c as i32;
            let cell = [
                (SegmentValue::Exact(c), SegmentValue::Exact(y)),
                (SegmentValue::Exact(c + 1), SegmentValue::Exact(y + 1)),
            ];
            let fill = v.map_or(RGBColor(200, 200, 200), colour);
            chart.draw_series(std::iter::once(Rectangle::new(cell.clone(), fill.filled())))?;
            chart.draw_series(std::iter::once(Rectangle::new(cell, WHITE.stroke_width(2))))?;
            let label = h
                .cell_text
                .get(r)
                .and_then(|t| t.get(c as usize))
                .filter(|t| !t.is_empty())
                .cloned()
                .unwrap_or_else(|| v.map_or("—".into(), |v| format!("{:.0} %", 100.0 * v)));
            chart.draw_series(std::iter::once(Text::new(
                label,
                (SegmentValue::CenterOf(c), SegmentValue::CenterOf(y)),
                centred.clone(),
            )))?;
        }
    }
    Ok(())
}

/// Renders `h` as a PNG file's bytes.
pub fn render_png(h: &Heatmap) -> Result<Vec<u8>, ReportError> {
    png_with("heat map", size(h), |root| draw(h, root))
}

/// Renders `h` as an SVG document.
pub fn render_svg(h: &Heatmap) -> Result<String, ReportError> {
    svg_with("heat map", size(h), |root| draw(h, root))
}

/// Writes `DIR/STEM.png` and `DIR/STEM.svg`, each atomically; returns their paths.
pub fn write(h: &Heatmap, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, ReportError> {
    write_png_svg(dir, stem, &render_png(h)?, &render_svg(h)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_scale_runs_from_red_through_yellow_to_green() {
        let (RGBColor(r0, g0, _), RGBColor(r1, g1, _)) = (colour(0.0), colour(1.0));
        assert!(r0 > 200 && g0 < 60, "0 is red");
        assert!(g1 > 140 && r1 < 40, "1 is green");
        assert_eq!(colour(0.5), RGBColor(254, 224, 139), "0.5 is the yellow midpoint");
        assert_eq!(colour(2.0), colour(1.0), "clamped");
    }

    #[test]
    fn renders_every_cell_with_its_rate_and_the_labels() {
        let h = Heatmap {
            title: "success rate".into(),
            column_label: "transversal pole a (1/s)".into(),
            columns: vec!["8".into(), "12".into(), "16".into()],
            rows: vec!["S3, mass 0.7–1.3".into(), "S3, mass 0.5–1.5".into()],
            values: vec![
                vec![Some(1.0), Some(0.5), None],
                vec![Some(0.25), Some(0.0), Some(1.0)],
            ],
            cell_text: Vec::new(),
        };
        let svg = render_svg(&h).expect("svg");
        let texts: Vec<&str> = svg.lines().map(str::trim).collect();
        for t in [
            "100 %",
            "50 %",
            "25 %",
            "0 %",
            "—",
            "S3, mass 0.5–1.5",
            "transversal pole a (1/s)",
            "8",
            "12",
            "16",
        ] {
            assert!(texts.contains(&t), "{t} missing");
        }
        let png = render_png(&h).expect("png");
        let reader = png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .expect("png header");
        assert_eq!((reader.info().width, reader.info().height), size(&h));
    }
}
