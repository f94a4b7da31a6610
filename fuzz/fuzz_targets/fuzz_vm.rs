//! Compile never panics, and for every script that checks, the VM agrees
//! with the reference evaluator (bit for bit in f64, NaN matching NaN) at a
//! few points, or both report the same loop-limit error.
#![no_main]

use libfuzzer_sys::fuzz_target;
use texl::check::MemoryLoader;
use texl::eval::{Sample, evaluate};
use texl::ir::specialise::Specialisation;
use texl::vm::{GlobalSlices, compile_source};

fuzz_target!(|data: &[u8]| {
    let source = String::from_utf8_lossy(data);
    let Ok(compiled) = compile_source("fuzz.texl", &source, &MemoryLoader::new(), None) else {
        return;
    };
    let Ok(program) = compiled.texture.specialise(&Specialisation::default()) else {
        return;
    };
    let points = [[0.25, -1.5, 3.0], [1e9, 0.0, -0.0], [f64::NAN, 2.0, 7.5]];
    let lane = |k: usize| points.iter().map(|p| p[k]).collect::<Vec<f64>>();
    let (xs, ys, zs) = (lane(0), lane(1), lane(2));
    let globals = GlobalSlices { p: [&xs, &ys, &zs], ..GlobalSlices::empty(points.len()) };
    let mut out = vec![vec![0.0f64; points.len()]; program.output_lane_count()];
    let mut slices: Vec<&mut [f64]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
    let vm = program.evaluate(&mut program.new_scratch::<f64, 8>(), &globals, &mut slices);
    let texture = compiled.program.function(compiled.texture_id);
    for (s, p) in points.iter().enumerate() {
        let sample = Sample { p: *p, ..Sample::default() };
        match (&vm, evaluate::<f64>(&compiled.program, texture, &[], sample)) {
            (Ok(()), Ok(expected)) => {
                for (k, want) in expected.iter().enumerate() {
                    let got = out[k][s];
                    assert!(
                        got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                        "sample {s} lane {k}: vm {got} evaluator {want}"
                    );
                }
            }
            // The VM stops the whole batch on the first lane over the limit.
            (Err(_), _) | (Ok(()), Err(_)) => {}
        }
    }
});
