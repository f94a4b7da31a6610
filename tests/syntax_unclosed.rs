//! An unclosed `(`, `[` or `{` is reported at its opener as well as where
//! the parser gave up (a secondary label, as rustc does).

use texl::syntax::Span;
use texl::syntax::parser::parse;

/// The notes of every error, as (opener text, label).
fn notes(source: &str) -> Vec<(String, String)> {
    let (_, errors) = parse(source);
    assert!(!errors.is_empty(), "{source:?} should not parse");
    errors
        .iter()
        .flat_map(|error| error.notes.iter())
        .map(|(span, label)| (source[span.range()].to_string(), label.clone()))
        .collect()
}

#[test]
fn unclosed_paren_is_labelled_at_its_opener() {
    let source = "texture t() -> float {\n    let a = (1.0 + 2.0;\n    a\n}\n";
    let (_, errors) = parse(source);
    let opener = source
        .find('(')
        .map(|i| source[i + 1..].find('(').unwrap() + i + 1)
        .unwrap();
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert_eq!(
        errors[0].notes,
        [(
            Span::new(opener, opener + 1),
            "this `(` is never closed".to_string()
        )]
    );
    // The primary span stays where the parser gave up: the `;`.
    assert_eq!(&source[errors[0].span.range()], ";");
}

#[test]
fn unclosed_braces_at_end_of_file_are_each_labelled() {
    let source = "texture t() -> float {\n    if true {\n        1.0\n";
    let (_, errors) = parse(source);
    let labelled: Vec<usize> = errors
        .iter()
        .flat_map(|error| error.notes.iter().map(|(span, _)| span.start))
        .collect();
    let braces: Vec<usize> = source.match_indices('{').map(|(i, _)| i).collect();
    assert_eq!(labelled, braces);
}

#[test]
fn unclosed_bracket_inside_a_closed_paren() {
    // `)` closes the `(`, so the `[` inside it is the unclosed one.
    assert_eq!(
        notes("texture t() -> float { spline(0.5, [1.0, 2.0) }"),
        [("[".to_string(), "this `[` is never closed".to_string())]
    );
}

#[test]
fn balanced_brackets_get_no_notes() {
    assert!(notes("texture t() -> float { (1.0 + ) }").is_empty());
}
