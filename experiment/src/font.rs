//! The figures' font: DejaVu Sans (Debian's `fonts-dejavu-core`), registered at run time as
//! "sans-serif" for plotters' `ab_glyph` renderer. Without the font file the figures are
//! still drawn, without text, and [`init_font`] says so for the caller to warn.

use plotters::style::FontStyle;

/// The family every figure's text is drawn in.
pub const FONT: &str = "sans-serif";
const FONT_FILES: [&str; 2] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

/// What a figure without its font file lacks, and how to get the font.
pub const NO_FONT: &str =
    "no DejaVuSans.ttf found (apt install fonts-dejavu-core): figures without text";

/// Registers DejaVu Sans as [`FONT`] (once); [`NO_FONT`] when no font file is found (the
/// figures are then drawn without text).
pub fn init_font() -> Result<(), &'static str> {
    static FOUND: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let found = *FOUND.get_or_init(|| {
        FONT_FILES.iter().any(|f| match std::fs::read(f) {
            Ok(bytes) => {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_ok()
            }
            Err(_) => false,
        })
    });
    if found {
        Ok(())
    } else {
        Err(NO_FONT)
    }
}
