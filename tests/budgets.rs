//! The compile budget and the per-sample work budget (`texl::check::size`):
//! programs that would blow up are refused with their line, quickly, and
//! programs under the budgets run.

use texl::check::MemoryLoader;
use texl::check::size::{MAX_INLINED_SIZE, MAX_SAMPLE_WORK};
use texl::ir::specialise::Specialisation;
use texl::syntax::diagnostic::line_col;
use texl::vm::{CompileError, GlobalSlices, compile_source};

/// `g_i` calls `g_{i-1}` twice, `levels` deep, and the texture calls the top.
fn exponential_inlining(levels: usize) -> String {
    let mut source = String::from("fn g0(x: float) -> float { x * 1.5 }\n");
    for i in 1..=levels {
        source += &format!(
            "fn g{i}(x: float) -> float {{ g{}(x) + g{}(x * 2.0) }}\n",
            i - 1,
            i - 1
        );
    }
    source + &format!("texture t() -> float {{ g{levels}(P.x) }}\n")
}

#[test]
fn exponential_inlining_is_refused_at_check_time_instead_of_aborting_in_lowering() {
    // 2^40 inlined calls once aborted on a 4 GiB allocation in lowering.
    let source = exponential_inlining(40);
    let Err(CompileError::Diagnostics(diagnostics)) =
        compile_source("exp.texl", &source, &MemoryLoader::new(), None)
    else {
        panic!("40 levels of doubling must not compile");
    };
    assert_eq!(diagnostics.items.len(), 1, "{}", diagnostics.render(false));
    let diagnostic = &diagnostics.items[0];
    assert!(
        diagnostic.message.contains("compile budget"),
        "{}",
        diagnostic.message
    );
    // The call that blew it: in the lowest function over the budget, whose
    // callee alone is under it.
    let (line, _) = line_col(&source, diagnostic.span.start);
    let blamed = source.lines().nth(line - 1).unwrap();
    assert!(blamed.starts_with("fn g"), "{blamed}");
    assert!(diagnostic.label.as_deref().unwrap().contains("takes"));
}

#[test]
fn inlining_under_the_compile_budget_still_compiles_and_runs() {
    // 2^12 inlined calls: about 20k operations, well under the budget.
    const { assert!(MAX_INLINED_SIZE > 1 << 15) };
    let compiled = compile_source(
        "exp.texl",
        &exponential_inlining(12),
        &MemoryLoader::new(),
        None,
    )
    .expect("12 levels fit the budget");
    let program = compiled
        .texture
        .specialise(&Specialisation::default())
        .unwrap();
    let x = [1.0f64];
    let mut out = [0.0f64];
    let globals = GlobalSlices {
        p: [&x, &x, &x],
        ..GlobalSlices::empty(1)
    };
    program
        .evaluate(
            &mut program.new_scratch::<f64, 8>(),
            &globals,
            &mut [&mut out],
        )
        .unwrap();
    // g_i(x) = g_{i-1}(x) + g_{i-1}(2x) = 1.5 x (1 + 2)^i.
    assert_eq!(out[0], 1.5 * 3f64.powi(12));
}

/// The texture's result at P = (x, 0, 0) through the VM, or its runtime error
/// as (message, line).
fn run_at(source: &str, x: f64) -> Result<f64, (String, usize)> {
    let compiled = compile_source("loops.texl", source, &MemoryLoader::new(), None).unwrap();
    let program = compiled
        .texture
        .specialise(&Specialisation::default())
        .unwrap();
    let (px, zero) = ([x], [0.0f64]);
    let globals = GlobalSlices {
        p: [&px, &zero, &zero],
        ..GlobalSlices::empty(1)
    };
    let mut out = [0.0f64];
    program
        .evaluate(
            &mut program.new_scratch::<f64, 8>(),
            &globals,
            &mut [&mut out],
        )
        .map(|()| out[0])
        .map_err(|error| (error.message, line_col(source, error.span.start as usize).0))
}

#[test]
fn nested_loops_each_under_the_trip_limit_stop_at_the_work_budget() {
    // Runtime bounds (the checker cannot know them): 10^6 × 10^6 trips once
    // ran for hours; now the VM stops at the budget, at the inner loop.
    let source = "texture t() -> float {\n\
                  \x20   let mut s = 0.0;\n\
                  \x20   for i in 0..int(P.x) {\n\
                  \x20       for j in 0..int(P.x) { s = s + 1.0; }\n\
                  \x20   }\n\
                  \x20   s\n\
                  }\n";
    let (message, line) = run_at(source, 1e6).unwrap_err();
    assert!(
        message.contains(&format!("more than {MAX_SAMPLE_WORK} operations")),
        "{message}"
    );
    assert_eq!(line, 4, "{message}");
    // Small bounds run as before.
    assert_eq!(run_at(source, 30.0), Ok(900.0));
}

#[test]
fn one_loop_at_the_trip_limit_fits_the_work_budget() {
    let source = "texture t() -> float {\n\
                  \x20   let mut s = 0.0;\n\
                  \x20   for i in 0..int(P.x) { s = s + 1.0; }\n\
                  \x20   s\n\
                  }\n";
    let trips = (1 << 20) as f64;
    assert_eq!(run_at(source, trips), Ok(trips));
}
