//! What lowering cannot express reaches the user as a diagnostic at its
//! `file:line:col` with the source line, like a checker error.

use texl::check::MemoryLoader;
use texl::vm::{CompileError, compile_source};

#[test]
fn an_octave_count_from_a_texture_parameter_is_reported_at_the_argument() {
    // It once failed with only "the octave count must be a constant".
    let source = "texture t(n: int = 4) -> float {\n    turbulence(P, n)\n}\n";
    let Err(CompileError::Diagnostics(diagnostics)) =
        compile_source("octaves.texl", source, &MemoryLoader::new(), None)
    else {
        panic!("a parameter is not a constant octave count");
    };
    let rendered = diagnostics.render(false);
    assert!(
        rendered.contains("octave count must be a constant"),
        "{rendered}"
    );
    assert!(rendered.contains("octaves.texl:2:19"), "{rendered}");
    assert!(rendered.contains("turbulence(P, n)"), "{rendered}");
}

#[test]
fn a_cellular_metric_that_is_not_a_constant_metric_is_reported_at_the_argument() {
    for (source, column) in [
        (
            "texture t(m: int = 1) -> float {\n    cell_f1(P, 1.0, m)\n}\n",
            "2:21",
        ),
        (
            "texture t() -> float {\n    cell_f1(P, 1.0, 3)\n}\n",
            "2:21",
        ),
    ] {
        let Err(CompileError::Diagnostics(diagnostics)) =
            compile_source("metric.texl", source, &MemoryLoader::new(), None)
        else {
            panic!("{source}: not a constant metric");
        };
        let rendered = diagnostics.render(false);
        assert!(
            rendered.contains(
                "the metric must be a constant 0 (Euclidean), 1 (Manhattan) or 2 (Chebyshev)"
            ),
            "{rendered}"
        );
        assert!(
            rendered.contains(&format!("metric.texl:{column}")),
            "{rendered}"
        );
        assert!(rendered.contains("cell_f1(P, 1.0, "), "{rendered}");
    }
}
