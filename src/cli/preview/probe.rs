//! `GET /api/probe?x=X&y=Y`: what the VM computed at an image pixel, as a
//! JSON object the page shows as a key/value table. The pixel probe itself
//! is not part of the library yet, so this answers 501 with the reason;
//! it is one function so the probe plugs in here.

use super::state::Shared;
use serde_json::{Value, json};

/// The probe's HTTP status and JSON body for pixel (`x`, `y`) of the
/// preview's full-size image.
pub fn probe(_shared: &Shared, x: u32, y: u32) -> (u16, Value) {
    (
        501,
        json!({ "error": format!("the pixel probe is not available in this build (pixel {x}, {y})") }),
    )
}
