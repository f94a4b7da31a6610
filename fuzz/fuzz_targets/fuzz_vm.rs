//! Compile never panics, and for every script that checks, the VM agrees
//! with the reference evaluator at a few points, one sample per call:
//! where both run, bit for bit in f64 (NaN matching NaN); a runtime error
//! (loop trip limit, work budget) from the VM must be one from the
//! evaluator too. The evaluator may stop where the VM does not: a loop the
//! optimiser removed as dead raises nothing in the VM.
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
    for p in points {
        let sample = [Sample {
            p,
            ..Sample::default()
        }];
        let Ok(comparison) = compare_with_vm::<8>(&compiled, &sample) else {
            return;
        };
        if let (Err(vm), Ok(evaluator)) = (&comparison.vm, &comparison.evaluator[0]) {
            panic!("at {p:?}: the VM stopped ({vm}) but the evaluator gave {evaluator:?}");
        }
        if let Some(mismatch) = comparison.mismatches().first() {
            panic!("at {p:?}: {mismatch}");
        }
    }
});
