//! The CSV reader of sample points (`texl eval --points`) never panics,
//! and what it accepts has one value per row in every column.
#![no_main]

use libfuzzer_sys::fuzz_target;
use texl::vm::points::Points;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(points) = Points::parse_csv(&text) {
        for column in &points.columns {
            assert_eq!(column.len(), points.rows.len());
        }
    }
});
