//! Bad input of every kind gives diagnostics with positions, never a panic,
//! a hang or a stack overflow; random strings and random token sequences
//! too (proptest).

use proptest::prelude::*;
use texl::check::{Diagnostics, MemoryLoader, check_source};

/// Check and return the diagnostics, failing on success or on an internal
/// error (a caught panic).
fn diagnostics_of(source: &str) -> Box<Diagnostics> {
    match check_source("input.texl", source, &MemoryLoader::new()) {
        Ok(_) => panic!("expected diagnostics for the input"),
        Err(diagnostics) => {
            assert_no_internal_error(&diagnostics);
            diagnostics
        }
    }
}

fn assert_no_internal_error(diagnostics: &Diagnostics) {
    assert!(
        !diagnostics.items.is_empty(),
        "an error result must carry a diagnostic"
    );
    for d in &diagnostics.items {
        assert!(
            !d.message.contains("internal error"),
            "the checker panicked: {}",
            d.message
        );
    }
    // Rendering must not panic either, and names the file and position.
    let rendered = diagnostics.render(false);
    assert!(rendered.contains("input.texl:"), "{rendered}");
}

fn messages(diagnostics: &Diagnostics) -> Vec<String> {
    diagnostics
        .items
        .iter()
        .map(|d| d.message.clone())
        .collect()
}

#[test]
fn ten_thousand_nested_parentheses_are_an_error_not_a_stack_overflow() {
    let source = format!(
        "texture t() -> float {{ {}1.0{} }}",
        "(".repeat(10_000),
        ")".repeat(10_000)
    );
    let diagnostics = diagnostics_of(&source);
    assert_eq!(diagnostics.len(), 1, "{:?}", messages(&diagnostics));
    assert!(diagnostics.items[0].message.contains("nested too deeply"));
}

#[test]
fn a_very_long_operator_chain_is_an_error_not_a_stack_overflow() {
    let chain = vec!["1.0"; 200_000].join(" + ");
    let diagnostics = diagnostics_of(&format!("texture t() -> float {{ {chain} }}"));
    assert!(messages(&diagnostics)[0].contains("expression nested too deeply"));
    // Spaced: `--` is C's decrement, an error in texl, not two negations.
    let negations = format!("texture t() -> float {{ {}1.0 }}", "- ".repeat(200_000));
    let diagnostics = diagnostics_of(&negations);
    assert!(messages(&diagnostics)[0].contains("expression nested too deeply"));
}

#[test]
fn a_chain_below_the_limit_checks() {
    let chain = vec!["1.0"; 400].join(" + ");
    let source = format!("texture t() -> float {{ {chain} }}");
    assert!(check_source("input.texl", &source, &MemoryLoader::new()).is_ok());
}

#[test]
fn the_empty_file_and_a_nul_byte() {
    let diagnostics = diagnostics_of("");
    assert!(messages(&diagnostics)[0].contains("declares no texture"));
    let diagnostics = diagnostics_of("texture t() -> float { 1.0 \0 }");
    assert_eq!(messages(&diagnostics), ["NUL byte in source"]);
    assert_eq!(
        diagnostics.line_col(diagnostics.items[0].file, diagnostics.items[0].span.start),
        (1, 28)
    );
}

#[test]
fn a_ten_megabyte_file_is_checked() {
    // 10 MB of valid helper functions with one error at the very end.
    let function = "fn helper(x: float) -> float { let y = x * 2.0 + 1.0; y }\n";
    let mut source = String::with_capacity(10 * 1024 * 1024 + 100);
    let mut count = 0;
    while source.len() < 10 * 1024 * 1024 {
        source.push_str(&function.replace("helper", &format!("helper_{count}")));
        count += 1;
    }
    source.push_str("texture t() -> float { nosuch }\n");
    let diagnostics = diagnostics_of(&source);
    assert_eq!(messages(&diagnostics), ["unknown name `nosuch`"]);
    let (line, _) =
        diagnostics.line_col(diagnostics.items[0].file, diagnostics.items[0].span.start);
    assert_eq!(line, count + 1);
}

#[test]
fn a_one_megabyte_line_is_checked() {
    let junk = "x ".repeat(512 * 1024);
    let source = format!("texture t() -> float {{ let a = 1.0; {junk}; a }}");
    let diagnostics = diagnostics_of(&source);
    assert_eq!(diagnostics.len(), 1, "{:?}", messages(&diagnostics));
    let start = diagnostics.items[0].span.start;
    assert_eq!(
        diagnostics.line_col(diagnostics.items[0].file, start),
        (1, start + 1)
    );
}

#[test]
fn unbalanced_brackets_of_every_kind() {
    for source in [
        "texture t() -> float { (1.0 }",
        "texture t() -> float { 1.0 ) }",
        "texture t() -> float { [1.0 }",
        "texture t() -> float { 1.0 ",
        "texture t() -> float } 1.0 {",
        ")))",
        "{{{",
    ] {
        let diagnostics = diagnostics_of(source);
        assert!(!diagnostics.is_empty(), "{source}");
    }
}

/// A fragment of texl source for building random token sequences.
fn token_strategy() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![
        "texture",
        "fn",
        "import",
        "let",
        "mut",
        "if",
        "else",
        "for",
        "in",
        "return",
        "true",
        "false",
        "P",
        "N",
        "uv",
        "time",
        "x",
        "t",
        "float",
        "vec3",
        "color",
        "int",
        "noise",
        "turbulence",
        "spline",
        "rgb",
        "vec2",
        "marble_colour",
        "1",
        "2.5",
        ".5",
        "1e3",
        "#ff0000",
        "\"a.texl\"",
        "+",
        "-",
        "*",
        "/",
        "%",
        "=",
        "+=",
        "==",
        "!=",
        "<",
        "<=",
        "&&",
        "||",
        "!",
        "->",
        "(",
        ")",
        "{",
        "}",
        "[",
        "]",
        ",",
        ";",
        ":",
        ".",
        "..",
        ".x",
        ".rgb",
        "/*",
        "*/",
        "//",
        "\n",
        " ",
    ])
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    #[test]
    fn random_strings_never_panic(source in "\\PC{0,200}") {
        if let Err(d) = check_source("input.texl", &source, &MemoryLoader::new()) {
            assert_no_internal_error(&d);
        }
    }

    #[test]
    fn random_token_sequences_never_panic(tokens in prop::collection::vec(token_strategy(), 0..120)) {
        let source = tokens.join(" ");
        if let Err(d) = check_source("input.texl", &source, &MemoryLoader::new()) {
            assert_no_internal_error(&d);
        }
    }

    #[test]
    fn mutated_valid_programs_never_panic(cut in 0usize..400, insert in token_strategy()) {
        let valid = include_str!("../examples/marble.texl");
        let mut cut = cut.min(valid.len());
        while !valid.is_char_boundary(cut) {
            cut -= 1;
        }
        let source = format!("{}{}{}", &valid[..cut], insert, &valid[cut..]);
        if let Err(d) = check_source("input.texl", &source, &MemoryLoader::new()) {
            assert_no_internal_error(&d);
        }
    }
}

#[test]
fn regression_a_two_byte_control_character_before_an_error_renders() {
    // Found by the fuzzer: a C1 control character (two bytes in UTF-8)
    // before a diagnostic made the renderer slice inside a character.
    let source = "fn f(a: float) -> float { a }\ntexture t() -> float {\n    le\u{96}\u{7df}n;\n    1.0\n}\n";
    let diagnostics = diagnostics_of(source);
    assert!(diagnostics.render(false).contains("input.texl:3:"));
    let source = "texture t() -> float { \u{85} nosuch \u{9f} }";
    diagnostics_of(source);
}

#[test]
fn fuzz_regressions_check_without_panicking() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions");
    let mut replayed = 0;
    for entry in std::fs::read_dir(&dir).expect("fuzz/regressions") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            continue; // inputs of other targets (`obj/`)
        }
        let bytes = std::fs::read(path).expect("read");
        let source = String::from_utf8_lossy(&bytes);
        if let Err(d) = check_source("input.texl", &source, &MemoryLoader::new()) {
            assert_no_internal_error(&d);
        }
        replayed += 1;
    }
    // An emptied (or moved) directory must not pass silently.
    assert!(replayed >= 1, "no fuzz regressions in {}", dir.display());
}
