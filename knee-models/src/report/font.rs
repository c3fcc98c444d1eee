//! The figures' font, built into the library so that text never depends on the
//! fonts installed where a run happens (a fresh CI machine may have none).

use std::sync::OnceLock;

use plotters::style::{FontStyle, register_font};

/// DejaVu Sans cut down to the characters figures use; provenance and licence
/// are in `assets/fonts/` beside the file.
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// The family name the font is registered under. plotters writes it verbatim
/// as the SVG `font-family`, so it is a CSS list: viewers without DejaVu Sans
/// fall back to their sans-serif instead of a serif default. Being distinct
/// from plain `sans-serif`, it leaves alone whatever other plots register
/// under that name.
pub(super) const FAMILY: &str = "DejaVu Sans, sans-serif";

/// Registers the font once per process; `false` only if the embedded file
/// does not parse, which the tests would have caught.
pub(super) fn registered() -> bool {
    static DONE: OnceLock<bool> = OnceLock::new();
    *DONE.get_or_init(|| register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok())
}
