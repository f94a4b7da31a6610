//! Lexer + parser + checker never panic, for any bytes: invalid UTF-8 is
//! checked lossily, and every diagnostic must render.
#![no_main]

use libfuzzer_sys::fuzz_target;
use texl::check::{MemoryLoader, check_source};

fuzz_target!(|data: &[u8]| {
    let source = String::from_utf8_lossy(data);
    let loader = MemoryLoader::new().with("lib.texl", "fn lib_helper(x: float) -> float { x * 2.0 }");
    if let Err(diagnostics) = check_source("fuzz.texl", &source, &loader) {
        for diagnostic in &diagnostics.items {
            assert!(
                !diagnostic.message.contains("internal error"),
                "the checker panicked on this input"
            );
        }
        let _ = diagnostics.render(false);
    }
});
