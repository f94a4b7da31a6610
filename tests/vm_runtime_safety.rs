//! Runtime safety: a loop over the trip limit is a runtime error carrying
//! the loop's span, in the VM and the evaluator alike.
//!
//! The documented results of degenerate operations (division by zero,
//! wrapping, out-of-domain maths, normalize of zero, spline clamping) are
//! annotated programs under `tests/lang/run/`, as is the loop error at line
//! precision. What stays here cannot be written as an annotation: the
//! error's exact byte offset (the `for` keyword, not just its line), and a
//! batch of several samples of which one is over the limit.

use texl::check::MemoryLoader;
use texl::eval::Sample;
use texl::eval::agree::compare_with_vm;
use texl::vm::compile_source;

#[test]
fn loops_over_the_trip_limit_are_errors_with_the_loop_span() {
    let source = "texture t() -> float {\n    let mut s = 0.0;\n    for i in 0..int(P.x) { s = s + 1.0; }\n    s\n}\n";
    let compiled = compile_source("loop.texl", source, &MemoryLoader::default(), None).unwrap();
    let at_x = |xs: [f64; 2]| {
        xs.map(|x| Sample {
            p: [x, 0.0, 0.0],
            ..Sample::default()
        })
    };
    let loop_start = source.find("for").unwrap();
    let over = compare_with_vm::<8>(&compiled, &at_x([5.0, 1e9])).unwrap();
    let error = over.vm.unwrap_err();
    assert_eq!(error.span.start as usize, loop_start, "{error}");
    assert!(error.message.contains("more than the maximum"), "{error}");
    // The evaluator reports the same span.
    let error = over.evaluator[1].clone().unwrap_err();
    assert_eq!(error.span.start as usize, loop_start);
    // Below the limit the same loop runs.
    let below = compare_with_vm::<8>(&compiled, &at_x([5.0, 6.0])).unwrap();
    assert!(below.mismatches().is_empty(), "{:?}", below.mismatches());
    assert_eq!(below.vm.unwrap(), [[5.0], [6.0]]);
}
