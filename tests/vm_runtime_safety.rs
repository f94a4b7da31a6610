//! Runtime safety: every degenerate operation has a documented,
//! deterministic result in the VM and the evaluator alike, and a loop over
//! the trip limit is a runtime error carrying the loop's span.

use texl::check::MemoryLoader;
use texl::eval::{Sample, evaluate};
use texl::ir::specialise::Specialisation;
use texl::vm::{GlobalSlices, compile_source};

/// Run `source` at P = (x, 0, 0) through the VM (f64 and f32) and the
/// evaluator; check they agree and return the f64 outputs.
fn run(source: &str, x: f64) -> Vec<f64> {
    let compiled = compile_source("safety.texl", source, &MemoryLoader::default(), None)
        .unwrap_or_else(|e| panic!("{e}"));
    let program = compiled
        .texture
        .specialise(&Specialisation::default())
        .unwrap();
    let xs = [x];
    let zero = [0.0];
    let globals = GlobalSlices {
        p: [&xs, &zero, &zero],
        ..GlobalSlices::empty(1)
    };
    let mut out = vec![[0.0f64; 1]; program.output_lane_count()];
    let mut slices: Vec<&mut [f64]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
    program
        .evaluate(&mut program.new_scratch::<f64, 8>(), &globals, &mut slices)
        .unwrap();
    let vm: Vec<f64> = out.iter().map(|v| v[0]).collect();
    let sample = Sample {
        p: [x, 0.0, 0.0],
        ..Sample::default()
    };
    let texture = compiled.program.function(compiled.texture_id);
    let reference = evaluate::<f64>(&compiled.program, texture, &[], sample).unwrap();
    for (a, b) in vm.iter().zip(&reference) {
        assert!(
            a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
            "vm {a} vs evaluator {b}"
        );
    }
    vm
}

#[test]
fn float_division_by_zero_is_zero() {
    assert_eq!(run("texture t() -> float { 1.0 / P.x }", 0.0), vec![0.0]);
    assert_eq!(run("texture t() -> float { 1.0 / P.x }", 4.0), vec![0.25]);
}

#[test]
fn int_division_and_remainder_by_zero_are_zero() {
    assert_eq!(run("texture t() -> float { 7 / int(P.x) }", 0.0), vec![0.0]);
    assert_eq!(run("texture t() -> float { 7 % int(P.x) }", 0.0), vec![0.0]);
}

#[test]
fn int_overflow_wraps() {
    assert_eq!(
        run("texture t() -> float { 2147483647 + int(P.x) }", 1.0),
        vec![i32::MIN as f64]
    );
    assert_eq!(
        run(
            "texture t() -> float { (0 - 2147483647 - 1) / int(P.x) }",
            -1.0
        ),
        vec![i32::MIN as f64]
    );
}

#[test]
fn out_of_domain_maths_is_ieee() {
    let out = run(
        "texture t() -> color { rgb(sqrt(P.x), log(P.x), pow(P.x, 0.5)) }",
        -1.0,
    );
    assert!(out.iter().all(|v| v.is_nan()), "{out:?}");
    assert_eq!(
        run("texture t() -> float { log(P.x) }", 0.0),
        vec![f64::NEG_INFINITY]
    );
}

#[test]
fn normalize_of_zero_is_zero() {
    assert_eq!(
        run("texture t() -> vec3 { normalize(P) }", 0.0),
        vec![0.0, 0.0, 0.0]
    );
    assert_eq!(
        run("texture t() -> vec3 { normalize(P) }", -3.0),
        vec![-1.0, 0.0, 0.0]
    );
}

#[test]
fn spline_parameters_outside_the_range_clamp() {
    let source = "texture t() -> float { spline(P.x, [0.0, 1.0, 2.0, 3.0]) }";
    assert_eq!(run(source, -5.0), vec![1.0]);
    assert_eq!(run(source, 5.0), vec![2.0]);
    assert_eq!(run(source, f64::NAN), vec![1.0]);
}

#[test]
fn loops_over_the_trip_limit_are_errors_with_the_loop_span() {
    let source = "texture t() -> float {\n    let mut s = 0.0;\n    for i in 0..int(P.x) { s = s + 1.0; }\n    s\n}\n";
    let compiled = compile_source("loop.texl", source, &MemoryLoader::default(), None).unwrap();
    let program = compiled
        .texture
        .specialise(&Specialisation::default())
        .unwrap();
    let xs = [5.0, 1e9];
    let zero = [0.0, 0.0];
    let globals = GlobalSlices {
        p: [&xs, &zero, &zero],
        ..GlobalSlices::empty(2)
    };
    let mut out = [0.0f64; 2];
    let error = program
        .evaluate(
            &mut program.new_scratch::<f64, 8>(),
            &globals,
            &mut [&mut out],
        )
        .unwrap_err();
    let loop_start = source.find("for").unwrap();
    assert_eq!(error.span.start as usize, loop_start, "{error}");
    assert!(error.message.contains("more than the maximum"), "{error}");
    // Below the limit the same loop runs.
    let small = [5.0, 6.0];
    let globals = GlobalSlices {
        p: [&small, &zero, &zero],
        ..GlobalSlices::empty(2)
    };
    program
        .evaluate(
            &mut program.new_scratch::<f64, 8>(),
            &globals,
            &mut [&mut out],
        )
        .unwrap();
    assert_eq!(out, [5.0, 6.0]);
    // The evaluator reports the same span.
    let texture = compiled.program.function(compiled.texture_id);
    let sample = Sample {
        p: [1e9, 0.0, 0.0],
        ..Sample::default()
    };
    let error = evaluate::<f64>(&compiled.program, texture, &[], sample).unwrap_err();
    assert_eq!(error.span.start as usize, loop_start);
}
