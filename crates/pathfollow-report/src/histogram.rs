//! Histograms of a sweep's measures (`pathfollow sweep`): how a measure of SPEC-NOTES §5
//! (e.g. the cross-track RMS after convergence) spreads over the Monte Carlo samples of
//! the plant uncertainty, with the success threshold marked. Drawn with plotters into
//! PNG and SVG with the embedded font ([`crate::font`]).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::ReportError;
use crate::font::FAMILY;

pub(crate) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// One histogram.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// The caption.
    pub title: String,
    /// The x-axis label (with its unit).
    pub x_label: String,
    /// The samples (non-finite values are left out and counted in the caption).
    pub values: Vec<f64>,
    /// Number of bins.
    pub bins: usize,
    /// A vertical line, e.g. the success criterion, with its label.
    pub threshold: Option<(f64, String)>,
}

/// The bins of `values`: (lower edge, upper edge, counts) over the finite values; equal
/// widths, the last bin closed. A constant sample gets a bin of width ±1 % around it.
pub fn bin_counts(values: &[f64], bins: usize) -> (f64, f64, Vec<usize>) {
    let bins = bins.max(1);
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let (mut lo, mut hi) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if finite.is_empty() {
        return (0.0, 1.0, vec![0; bins]);
    }
    if hi - lo <= 1e-12 * (lo.abs() + hi.abs()) {
        let pad = (0.01 * lo.abs()).max(1e-12);
        lo -= pad;
        hi += pad;
    }
    let mut counts = vec![0usize; bins];
    for v in finite {
        let k = (((v - lo) / (hi - lo)) * bins as f64).floor() as isize;
        counts[k.clamp(0, bins as isize - 1) as usize] += 1;
    }
    (lo, hi, counts)
}

pub(crate) fn text(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().into()
}

pub(crate) fn plot_err(what: &'static str) -> impl Fn(Box<dyn std::error::Error>) -> ReportError {
    move |e| ReportError::Plot {
        figure: what,
        message: e.to_string(),
    }
}

/// Draws with `draw` into a `w`×`h` bitmap and encodes it as PNG.
pub(crate) fn png_with(
    what: &'static str,
    (w, h): (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> DrawResult,
) -> Result<Vec<u8>, ReportError> {
    crate::font::register()?;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw(&root).map_err(plot_err(what))?;
        root.present().map_err(|e| plot_err(what)(e.into()))?;
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(|e| plot_err(what)(e.into()))?;
        writer
            .write_image_data(&buf)
            .map_err(|e| plot_err(what)(e.into()))?;
    }
    Ok(out)
}

/// Draws with `draw` into an SVG document of `size`.
pub(crate) fn svg_with(
    what: &'static str,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> DrawResult,
) -> Result<String, ReportError> {
    crate::font::register()?;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        draw(&root).map_err(plot_err(what))?;
        root.present().map_err(|e| plot_err(what)(e.into()))?;
    }
    Ok(s)
}

const SIZE: (u32, u32) = (900, 560);
const BAR: RGBColor = RGBColor(31, 119, 180);
const LINE: RGBColor = RGBColor(214, 39, 40);

fn draw<DB: DrawingBackend>(h: &Histogram, root: &DrawingArea<DB, Shift>) -> DrawResult
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (blo, bhi, raw) = bin_counts(&h.values, h.bins);
    let bw = (bhi - blo) / raw.len() as f64;
    let (mut lo, mut hi) = (blo, bhi);
    if let Some((t, _)) = &h.threshold
        && t.is_finite()
    {
        lo = lo.min(*t);
        hi = hi.max(*t);
    }
    let pad = 0.03 * (hi - lo).max(bw);
    let top = raw.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.1;
    let left_out = h.values.iter().filter(|v| !v.is_finite()).count();
    let caption = if left_out > 0 {
        format!(
            "{} ({} samples, {left_out} without a value)",
            h.title,
            h.values.len()
        )
    } else {
        format!("{} ({} samples)", h.title, h.values.len())
    };
    let mut chart = ChartBuilder::on(root)
        .caption(caption, text(22))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d((lo - pad)..(hi + pad), 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc(h.x_label.as_str())
        .y_desc("samples")
        .y_label_formatter(&|v| {
            // Counts are whole numbers: no label between them.
            if (v - v.round()).abs() < 1e-9 {
                format!("{v:.0}")
            } else {
                String::new()
            }
        })
        .label_style(text(14))
        .axis_desc_style(text(16))
        .light_line_style(WHITE)
        .bold_line_style(BLACK.mix(0.12))
        .draw()?;
    chart.draw_series(raw.iter().enumerate().filter(|(_, c)| **c > 0).map(|(k, &c)| {
        let x0 = blo + k as f64 * bw;
        Rectangle::new([(x0, 0.0), (x0 + bw, c as f64)], BAR.mix(0.8).filled())
    }))?;
    if let Some((t, label)) = &h.threshold
        && t.is_finite()
    {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(*t, 0.0), (*t, top)],
                LINE.stroke_width(2),
            )))?
            .label(label.as_str())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], LINE.stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .label_font(text(15))
            .draw()?;
    }
    Ok(())
}

/// Renders `h` as a PNG file's bytes.
pub fn render_png(h: &Histogram) -> Result<Vec<u8>, ReportError> {
    png_with("histogram", SIZE, |root| draw(h, root))
}

/// Renders `h` as an SVG document.
pub fn render_svg(h: &Histogram) -> Result<String, ReportError> {
    svg_with("histogram", SIZE, |root| draw(h, root))
}

/// Writes `DIR/STEM.png` and `DIR/STEM.svg`, each atomically; returns their paths.
pub fn write(h: &Histogram, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, ReportError> {
    write_png_svg(dir, stem, &render_png(h)?, &render_svg(h)?)
}

/// Writes a figure's `DIR/STEM.png` and `DIR/STEM.svg`, each atomically (the histograms'
/// and the heat maps'); returns their paths.
pub(crate) fn write_png_svg(
    dir: &Path,
    stem: &str,
    png: &[u8],
    svg: &str,
) -> Result<Vec<PathBuf>, ReportError> {
    let png_path = dir.join(format!("{stem}.png"));
    crate::atomic::write_atomic(&png_path, png)?;
    let svg_path = dir.join(format!("{stem}.svg"));
    crate::atomic::write_atomic(&svg_path, svg.as_bytes())?;
    Ok(vec![png_path, svg_path])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_count_every_finite_value_once() {
        let v = [0.0, 0.1, 0.2, 0.25, 0.9, 1.0, f64::NAN, f64::INFINITY];
        let (lo, hi, c) = bin_counts(&v, 4);
        assert_eq!((lo, hi), (0.0, 1.0));
        assert_eq!(c, vec![3, 1, 0, 2], "[0, .25) [.25, .5) [.5, .75) [.75, 1]");
        let (lo, hi, c) = bin_counts(&[2.0, 2.0], 3);
        assert!(lo < 2.0 && hi > 2.0);
        assert_eq!(c.iter().sum::<usize>(), 2);
    }

    #[test]
    fn renders_png_and_svg_with_the_labels() {
        let h = Histogram {
            title: "cross-track RMS".into(),
            x_label: "RMS (mm)".into(),
            values: (0..50).map(|i| (i as f64 * 0.37).sin().abs()).collect(),
            bins: 10,
            threshold: Some((0.5, "criterion 0.5 mm".into())),
        };
        let svg = render_svg(&h).expect("svg");
        assert!(svg.contains("cross-track RMS (50 samples)"), "caption");
        assert!(svg.contains("criterion 0.5 mm"), "legend");
        assert!(svg.matches("<rect").count() >= 5, "bars");
        let png = render_png(&h).expect("png");
        let decoder = png::Decoder::new(std::io::Cursor::new(png));
        let reader = decoder.read_info().expect("png header");
        assert_eq!((reader.info().width, reader.info().height), SIZE);
    }
}
