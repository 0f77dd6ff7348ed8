//! The embedded font and its registration with plotters' pure-Rust
//! `ab_glyph` text renderer.
//!
//! PNG text is rasterised from [`DEJAVU_SANS`] compiled into the binary, so
//! plots render on machines without fontconfig, freetype or any installed
//! font. SVG output only names the family; the viewer supplies the glyphs.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Once;

use plotters::style::FontStyle;

use super::DrawError;

/// DejaVu Sans 2.37 (Debian `fonts-dejavu-core`), Bitstream Vera licence with
/// public-domain DejaVu changes; see `assets/fonts/DejaVuSans-LICENSE.txt`.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Font family name every plot uses. Registered as plotters' generic
/// `sans-serif` family, so plotters' own defaults pick the embedded font too.
pub const FAMILY: &str = "sans-serif";

static REGISTER: Once = Once::new();
static REGISTERED: AtomicBool = AtomicBool::new(false);

/// Registers [`DEJAVU_SANS`] as [`FAMILY`] (all styles fall back to it).
/// Runs once per process; later calls only report the first outcome.
pub fn ensure_registered() -> Result<(), DrawError> {
    REGISTER.call_once(|| {
        let ok = plotters::style::register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok();
        REGISTERED.store(ok, Ordering::Release);
    });
    if REGISTERED.load(Ordering::Acquire) {
        Ok(())
    } else {
        Err(DrawError::Font(
            "embedded DejaVu Sans could not be parsed".to_string(),
        ))
    }
}
