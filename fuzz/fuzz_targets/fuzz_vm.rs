//! Compile never panics, and for every script that checks, the VM agrees
//! with the reference evaluator (bit for bit in f64, NaN matching NaN) at a
//! few points where neither reports a loop-limit error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use texl::check::MemoryLoader;
use texl::eval::Sample;
use texl::eval::agree::compare_with_vm;
use texl::vm::compile_source;

fuzz_target!(|data: &[u8]| {
    let source = String::from_utf8_lossy(data);
    let Ok(compiled) = compile_source("fuzz.texl", &source, &MemoryLoader::new(), None) else {
        return;
    };
    let points = [[0.25, -1.5, 3.0], [1e9, 0.0, -0.0], [f64::NAN, 2.0, 7.5]];
    let samples = points.map(|p| Sample {
        p,
        ..Sample::default()
    });
    let Ok(comparison) = compare_with_vm::<8>(&compiled, &samples) else {
        return;
    };
    // The VM stops the whole batch on the first lane over the loop limit,
    // so samples where either side reports that error are not compared.
    if let Some(mismatch) = comparison.mismatches().first() {
        panic!("{mismatch}");
    }
});
