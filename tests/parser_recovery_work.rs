//! Error recovery does work linear in the input: the parser's token reads
//! (re-reads after backtracking included, `ParseWork`) stay within a fixed
//! multiple of the tokens, and doubling an input about doubles its work.
//! Measured in token reads, not time, so the bound holds on any machine.
//! The inputs are the fuzzer's slow findings (2 KB of mangled text with
//! many unclosed `{` and `(`, which took seconds to minutes to check) and
//! generated nests of unclosed blocks, calls and parentheses.

use std::path::Path;
use texl::syntax::parser::{ParseWork, parse_counting_work};

/// Token reads allowed per token: recovery may rescan, but only a bounded
/// number of times. (Measured: 5–6 on the fuzz findings, 3–10 on the
/// generated nests; before recovery was bounded, 22 000–280 000 on the
/// findings and 4 700 on twelve unclosed loops, doubling with each.)
const READS_PER_TOKEN: usize = 16;

fn work(source: &str) -> ParseWork {
    parse_counting_work(source).2
}

/// Within [`READS_PER_TOKEN`] at one, two, four and eight copies of the
/// input, and from two copies on, doubling the input at most 2.5 times the
/// work (the first copy stands alone at the file's top level; later ones
/// may nest inside its unclosed brackets).
fn assert_linear(name: &str, source: &str) {
    let mut previous: Option<ParseWork> = None;
    for copies in [1, 2, 4, 8] {
        let work = work(&source.repeat(copies));
        assert!(work.tokens > 0, "{name}: no tokens");
        if work.token_reads == 0 {
            // Nested too deeply to parse at all: rejected before parsing
            // (the fourth finding holds 200 unclosed `{`, so from two copies).
            assert!(copies > 1, "{name} ×{copies}: nothing parsed");
            break;
        }
        assert!(
            work.token_reads <= READS_PER_TOKEN * work.tokens,
            "{name} ×{copies}: {} token reads for {} tokens",
            work.token_reads,
            work.tokens
        );
        if let Some(previous) = previous.filter(|_| copies > 2) {
            assert!(
                work.token_reads * 2 <= previous.token_reads * 5,
                "{name} ×{copies}: {} token reads, {} for half as many copies",
                work.token_reads,
                previous.token_reads
            );
        }
        previous = Some(work);
    }
}

fn fuzz_findings() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions");
    let mut inputs: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("fuzz/regressions")
        .map(|entry| entry.expect("entry").path())
        .filter(|path| {
            path.file_name()
                .is_some_and(|name| name.to_string_lossy().starts_with("parser-recovery-slow-"))
        })
        .map(|path| {
            let bytes = std::fs::read(&path).expect("finding");
            // As the fuzz targets read them.
            let text = String::from_utf8_lossy(&bytes).into_owned();
            (path.display().to_string(), text)
        })
        .collect();
    inputs.sort();
    inputs
}

#[test]
fn slow_recovery_fuzz_findings_parse_in_linear_work() {
    let inputs = fuzz_findings();
    assert_eq!(inputs.len(), 4, "the four parser-recovery findings");
    for (name, text) in inputs {
        assert_linear(&name, &text);
    }
}

#[test]
fn nested_unclosed_loop_bodies_parse_in_linear_work() {
    for depth in [4, 8, 16, 24] {
        let body = "    for i in 0..n {\n        let x = 1.0;\n".repeat(depth);
        let source = format!("fn f(n: int) -> float {{\n{body}");
        assert_linear(&format!("{depth} unclosed loops"), &source);
    }
}

#[test]
fn nested_unclosed_calls_and_blocks_parse_in_linear_work() {
    for depth in [4, 8, 16, 24] {
        let body = "    let a = f(x, { g(1.0, ".repeat(depth);
        let source = format!("texture t() -> float {{\n{body}\n}}\n");
        assert_linear(&format!("{depth} unclosed calls"), &source);
    }
}

#[test]
fn unclosed_parentheses_each_stopped_by_a_semicolon_parse_in_linear_work() {
    let source = "texture t() -> float {\n    let a = octaves(p = 1.0;\n    a\n}\n";
    assert_linear("unclosed calls in statements", &source.repeat(8));
}

#[test]
fn a_good_program_is_read_about_once() {
    let source =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("lang/prelude.texl"))
            .expect("prelude");
    let once = work(&source);
    assert!(
        once.token_reads <= 6 * once.tokens,
        "{} token reads for {} tokens",
        once.token_reads,
        once.tokens
    );
}

#[test]
fn a_lone_semicolon_after_unclosed_blocks_with_stray_closers_parses_in_linear_work() {
    // The fourth fuzz finding's shape: each `{ s *= x ];` leaves a block
    // open whose recovery scan stops at the `]`; the lone `;` at the end
    // made the innermost block fail, then each block around it, each
    // re-parsing all inside it (`{ x ];` ×16: 8.9 million token reads for
    // 72 tokens; now 1 151).
    for depth in [4, 8, 16, 24] {
        let body = "    { s *= x ];\n".repeat(depth);
        let source = format!("fn f() -> float {{\n{body};\n");
        assert_linear(
            &format!("{depth} unclosed blocks before a lone `;`"),
            &source,
        );
    }
}
