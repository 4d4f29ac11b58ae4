//! The embedded font and its one-time registration with plotters.

use plotters::style::FontStyle;
use std::sync::Once;

/// The font family every piece of text uses.
///
/// It names the embedded DejaVu Sans for rendering and doubles as the SVG
/// `font-family` list, so an SVG viewer without DejaVu Sans falls back to
/// its own sans-serif face.
pub const FONT_FAMILY: &str = "DejaVu Sans, sans-serif";

static REGULAR: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static BOLD: &[u8] = include_bytes!("../assets/DejaVuSans-Bold.ttf");

static REGISTER: Once = Once::new();

/// Registers the embedded fonts with plotters (once per process). Every
/// entry point that draws or measures text calls this first.
pub(crate) fn ensure_fonts() {
    REGISTER.call_once(|| {
        // The bytes are a known-good TrueType file, so these cannot fail; if
        // they ever did, text would be skipped rather than the program stop.
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, REGULAR);
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Bold, BOLD);
    });
}

/// The parsed embedded faces, for measuring and for drawing bitmap text.
pub(crate) fn face(bold: bool) -> &'static ab_glyph::FontRef<'static> {
    static FACES: std::sync::OnceLock<[ab_glyph::FontRef<'static>; 2]> = std::sync::OnceLock::new();
    let faces = FACES.get_or_init(|| {
        [
            ab_glyph::FontRef::try_from_slice(REGULAR).expect("embedded font is valid"),
            ab_glyph::FontRef::try_from_slice(BOLD).expect("embedded font is valid"),
        ]
    });
    &faces[usize::from(bold)]
}
