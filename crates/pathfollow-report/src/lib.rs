//! Reports of a path-following run: the thesis's figures as PNG and SVG, and one
//! self-contained `report.html` with the summary, the figures and an interactive 3D
//! playback (three.js, bundled into the page).
//!
//! The input is a [`RunRecord`], plain data independent of the robot;
//! [`from_log`] builds one from a simulator [`pathfollow::sim::Log`].
//!
//! Figures (file stems in [`Figure::stem`]):
//! * `output_3d` — output y against the path in 3D (Figure 4.9; with base snapshots for
//!   mobile manipulators, Figures 5.3 and 5.10);
//! * `top_view` — the same seen from above;
//! * `transformed_states` — η and ξ of (4.11) (Figure 4.11);
//! * `joint_angles` — x_c with the limits and the preferred range of (4.18) (Figure 4.12);
//! * `inputs` — u with its limits (Figure 4.13);
//! * `algorithm1` — k*, λ* and the iterations of Algorithm 1 (Figure 4.10).
//!
//! The page and `pathfollow run` open with the [`headline`]: the measures a person looks
//! at first, in mm, mm/s, µs and % of steps.
//!
//! Text is drawn with the embedded DejaVu Sans ([`font`]), never a system font. Every file
//! is written under a temporary name in its directory and renamed when complete.

#![warn(missing_docs)]

pub mod atomic;
pub mod font;
pub mod from_log;
pub mod from_scenario;
pub mod headline;
pub mod heatmap;
pub mod histogram;
mod html;
pub mod overlay;
mod plots;
mod record;
pub mod run_files;

use std::path::{Path, PathBuf};

pub use html::render_html;
pub use plots::{Figure, render_png, render_svg};
pub use record::{BasePose, Column, LimitedChannel, RunRecord, Scene, SceneFrame, TimeSeries};

/// What can go wrong making a report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The record is inconsistent.
    #[error("invalid run record: {0}")]
    Invalid(String),
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Plotting failed.
    #[error("plot `{figure}`: {message}")]
    Plot {
        /// The figure's stem.
        figure: &'static str,
        /// The backend's message.
        message: String,
    },
    /// The embedded font could not be registered.
    #[error("embedded font: {0}")]
    Font(String),
}

/// Options of a report.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportOptions {
    /// The most frames the 3D playback carries (the scene is decimated evenly).
    pub max_frames: usize,
    /// Seconds between snapshots of the robot in the 3D and top-view figures (the thesis
    /// takes one every 1.5 s).
    pub snapshot_period: f64,
    /// The most points per line in a plot (lines are decimated evenly).
    pub max_plot_points: usize,
}

impl Default for ReportOptions {
    fn default() -> Self {
        ReportOptions {
            max_frames: 2000,
            snapshot_period: 1.5,
            max_plot_points: 2000,
        }
    }
}

/// The files a report wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportFiles {
    /// The figures, PNG and SVG of each.
    pub plots: Vec<PathBuf>,
    /// `report.html`.
    pub html: PathBuf,
}

/// Writes every figure as `DIR/<stem>.png` and `DIR/<stem>.svg`, then `DIR/report.html`
/// (last), each atomically.
pub fn write_report(
    record: &RunRecord,
    dir: &Path,
    options: &ReportOptions,
) -> Result<ReportFiles, ReportError> {
    record.validate()?;
    font::register()?;
    let mut plots = Vec::new();
    let mut svgs = Vec::new();
    for &figure in Figure::ALL {
        if !figure.applies(record) {
            continue;
        }
        let png_path = dir.join(format!("{}.png", figure.stem()));
        let png = render_png(figure, record, options)?;
        atomic::write_atomic(&png_path, &png)?;
        plots.push(png_path);
        let svg = render_svg(figure, record, options)?;
        let svg_path = dir.join(format!("{}.svg", figure.stem()));
        atomic::write_atomic(&svg_path, svg.as_bytes())?;
        plots.push(svg_path);
        svgs.push((figure, svg));
    }
    let html = render_html(record, &svgs, options);
    let html_path = dir.join("report.html");
    atomic::write_atomic(&html_path, html.as_bytes())?;
    Ok(ReportFiles {
        plots,
        html: html_path,
    })
}
