//! The embedded font, registered with plotters once per process.
//!
//! Figures must render the same on every machine, CI included, which may have no system fonts
//! at all; so plotters' `ab_glyph` font backend is fed DejaVu Sans from the crate itself
//! (`fonts/DejaVuSans.ttf`, licence in `fonts/LICENSE-DejaVu`).

use std::sync::OnceLock;

use plotters::style::FontStyle;

use crate::error::{Error, Result};

/// The family name every figure uses; also what the SVG files name in `font-family`, so a
/// viewer without DejaVu Sans falls back to its own sans-serif face.
pub(crate) const FAMILY: &str = "sans-serif";

const FILE: &str = "DejaVuSans.ttf";
static DEJAVU_SANS: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// Registers the embedded font under [`FAMILY`] (idempotent, thread-safe).
pub(crate) fn ensure_registered() -> Result<()> {
    static DONE: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS)
            .map_err(|_| "not a valid TrueType font".to_string())
    })
    .clone()
    .map_err(|message| Error::Font {
        name: FILE,
        message,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn font_registers_and_lays_out_text() {
        ensure_registered().unwrap();
        let font: plotters::style::FontDesc = (FAMILY, 20.0).into();
        let (w, h) = font.box_size("RMSE R²").unwrap();
        assert!(w > 40 && h > 5, "{w}×{h}");
    }
}
