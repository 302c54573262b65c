//! The bundled DejaVu Sans, registered once with plotters' `ab_glyph` text backend, so text
//! renders the same on every machine without fontconfig or system fonts.

use std::sync::OnceLock;

use plotters::style::FontStyle;

/// DejaVu Sans 2.37 (Bitstream Vera licence, see `assets/fonts/`).
static DEJAVU_SANS: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

static REGISTERED: OnceLock<bool> = OnceLock::new();

/// Registers the font as `sans-serif` (all styles fall back to it) on first use.
pub(crate) fn ensure_registered() -> Result<(), crate::PlotError> {
    let ok = *REGISTERED
        .get_or_init(|| plotters::style::register_font("sans-serif", FontStyle::Normal, DEJAVU_SANS).is_ok());
    if ok { Ok(()) } else { Err(crate::PlotError::Font) }
}
