//! The embedded font: DejaVu Sans (Debian's fonts-dejavu-core, Bitstream Vera license,
//! `assets/DejaVu-LICENSE`), registered with plotters' ab_glyph text backend as the
//! `sans-serif` family. The crate does not enable plotters' `ttf` feature, so no system
//! font (font-kit, fontconfig) is ever looked up.

use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::ReportError;

/// DejaVu Sans 2.37, as shipped by Debian.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The family name figures use.
pub const FAMILY: &str = "sans-serif";

static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();

/// Registers the embedded font for every style (idempotent, thread-safe).
pub fn register() -> Result<(), ReportError> {
    REGISTERED
        .get_or_init(|| {
            for style in [
                FontStyle::Normal,
                FontStyle::Bold,
                FontStyle::Italic,
                FontStyle::Oblique,
            ] {
                plotters::style::register_font(FAMILY, style, DEJAVU_SANS)
                    .map_err(|_| "DejaVu Sans could not be parsed".to_string())?;
            }
            Ok(())
        })
        .clone()
        .map_err(ReportError::Font)
}
