//! The embedded font: DejaVu Sans (Bitstream Vera license, `fonts/LICENSE_DEJAVU`), registered
//! with plotters as "sans-serif", the family every text style of this crate uses.

use plotters::style::{register_font, FontStyle};
use std::sync::OnceLock;

static DEJAVU_SANS: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// Font family name used for all text.
pub(crate) const FAMILY: &str = "sans-serif";

/// Register the embedded font once per process; later calls return the first outcome.
pub(crate) fn register() -> Result<(), String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok());
    if ok {
        Ok(())
    } else {
        Err("the embedded font DejaVuSans.ttf cannot be parsed".to_string())
    }
}
