//! `GET /api/probe?x=X&y=Y`: what the VM computed at a pixel of the last
//! lit frame (the library's pixel probe, as `texl render --probe` prints
//! it), as a JSON object the page shows as a key/value table.

use super::state::Shared;
use serde_json::{Value, json};
use texl::render::integrate::probe::probe_pixel;

/// The probe's HTTP status and JSON body for pixel (`x`, `y`) of the
/// preview's full-size image.
pub fn probe(shared: &Shared, x: u32, y: u32) -> (u16, Value) {
    let target = shared
        .probe_target
        .lock()
        .ok()
        .and_then(|target| target.clone());
    let Some(target) = target else {
        return (
            409,
            json!({ "error": "nothing to probe yet: the probe needs a finished lit frame (not the slice view)" }),
        );
    };
    match probe_pixel(&target.scene, &target.options, x, y) {
        Ok(report) => match serde_json::to_value(&report) {
            Ok(value) => (200, value),
            Err(error) => (500, json!({ "error": error.to_string() })),
        },
        Err(error) => (400, json!({ "error": error.to_string() })),
    }
}
