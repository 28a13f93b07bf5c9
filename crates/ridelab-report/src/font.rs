//! The font shipped with the crate (DejaVu Sans, Bitstream Vera licence; see
//! `assets/DejaVuSans-LICENSE.txt`), compiled into the binary so that no system
//! font library or font file is needed at build or run time.

use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::ReportError;

/// The bytes of `assets/DejaVuSans.ttf`.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// The font family name used in every figure. In SVG files it is the CSS
/// generic family, so browsers use their own sans-serif font; in PNG files it
/// is rendered with [`DEJAVU_SANS`].
pub const FAMILY: &str = "sans-serif";

/// Registers [`DEJAVU_SANS`] with plotters under [`FAMILY`] (normal style; bold
/// and italic fall back to it). Idempotent and thread-safe; must run before
/// any drawing, since plotters lays text out with it for both SVG and PNG.
///
/// # Errors
/// [`ReportError::Font`] if the font bytes cannot be parsed.
pub fn ensure_registered() -> Result<(), ReportError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok());
    if ok {
        Ok(())
    } else {
        Err(ReportError::Font)
    }
}
