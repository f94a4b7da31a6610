//! The lexer, tested as exact (token, slice, span) triples.

use texl::syntax::lexer::{LexError, Token, lex};

/// Lex `source` and return (token, slice, start..end) for each token.
fn triples(source: &str) -> Vec<(Token<'_>, &str, std::ops::Range<usize>)> {
    lex(source)
        .into_iter()
        .map(|(token, span)| (token, &source[span.range()], span.range()))
        .collect()
}

#[test]
fn numbers_in_every_written_form() {
    let source = "1 1.5 .5 1e-3 2. 3E+2 0";
    assert_eq!(
        triples(source),
        vec![
            (Token::Int(1), "1", 0..1),
            (Token::Float(1.5), "1.5", 2..5),
            (Token::Float(0.5), ".5", 6..8),
            (Token::Float(1e-3), "1e-3", 9..13),
            (Token::Float(2.0), "2.", 14..16),
            (Token::Float(300.0), "3E+2", 17..21),
            (Token::Int(0), "0", 22..23),
        ]
    );
}

#[test]
fn a_range_is_not_a_float() {
    assert_eq!(
        triples("0..10"),
        vec![
            (Token::Int(0), "0", 0..1),
            (Token::DotDot, "..", 1..3),
            (Token::Int(10), "10", 3..5),
        ]
    );
}

#[test]
fn a_swizzle_after_a_name_and_after_an_integer() {
    assert_eq!(
        triples("p.xy 1.x"),
        vec![
            (Token::Ident("p"), "p", 0..1),
            (Token::Dot, ".", 1..2),
            (Token::Ident("xy"), "xy", 2..4),
            (Token::Int(1), "1", 5..6),
            (Token::Dot, ".", 6..7),
            (Token::Ident("x"), "x", 7..8),
        ]
    );
}

#[test]
fn invalid_numbers_are_error_tokens_and_lexing_goes_on() {
    assert_eq!(
        triples("1e + 0x1f 2.5e- 99999999999999999999 7"),
        vec![
            (Token::Error(LexError::MissingExponentDigits), "1e", 0..2),
            (Token::Plus, "+", 3..4),
            (Token::Error(LexError::UnsupportedRadix), "0x1f", 5..9),
            (
                Token::Error(LexError::MissingExponentDigits),
                "2.5e-",
                10..15
            ),
            (
                Token::Error(LexError::IntegerTooLarge),
                "99999999999999999999",
                16..36
            ),
            (Token::Int(7), "7", 37..38),
        ]
    );
}

#[test]
fn keywords_identifiers_and_operators() {
    let source = "texture fn import let mut if else for in return true false name_1 _x";
    let kinds: Vec<Token<'_>> = lex(source).into_iter().map(|(t, _)| t).collect();
    assert_eq!(
        kinds,
        vec![
            Token::Texture,
            Token::Fn,
            Token::Import,
            Token::Let,
            Token::Mut,
            Token::If,
            Token::Else,
            Token::For,
            Token::In,
            Token::Return,
            Token::True,
            Token::False,
            Token::Ident("name_1"),
            Token::Ident("_x"),
        ]
    );
    assert_eq!(
        triples("+= -> <= == != && || ! % /= *= -= >= ; : , ( ) [ ] { } < > = - * /"),
        vec![
            (Token::PlusAssign, "+=", 0..2),
            (Token::Arrow, "->", 3..5),
            (Token::Le, "<=", 6..8),
            (Token::EqEq, "==", 9..11),
            (Token::NotEq, "!=", 12..14),
            (Token::AndAnd, "&&", 15..17),
            (Token::OrOr, "||", 18..20),
            (Token::Bang, "!", 21..22),
            (Token::Percent, "%", 23..24),
            (Token::SlashAssign, "/=", 25..27),
            (Token::StarAssign, "*=", 28..30),
            (Token::MinusAssign, "-=", 31..33),
            (Token::Ge, ">=", 34..36),
            (Token::Semi, ";", 37..38),
            (Token::Colon, ":", 39..40),
            (Token::Comma, ",", 41..42),
            (Token::LParen, "(", 43..44),
            (Token::RParen, ")", 45..46),
            (Token::LBracket, "[", 47..48),
            (Token::RBracket, "]", 49..50),
            (Token::LBrace, "{", 51..52),
            (Token::RBrace, "}", 53..54),
            (Token::Lt, "<", 55..56),
            (Token::Gt, ">", 57..58),
            (Token::Assign, "=", 59..60),
            (Token::Minus, "-", 61..62),
            (Token::Star, "*", 63..64),
            (Token::Slash, "/", 65..66),
        ]
    );
}

#[test]
fn comments_nest_and_are_skipped() {
    let source = "a // line\n/* outer /* inner */ still comment */ b";
    assert_eq!(
        triples(source),
        vec![
            (Token::Ident("a"), "a", 0..1),
            (Token::Ident("b"), "b", 48..49),
        ]
    );
}

#[test]
fn an_unterminated_comment_runs_to_the_end_and_is_one_error() {
    let source = "x /* open /* nested */ never closed";
    assert_eq!(
        triples(source),
        vec![
            (Token::Ident("x"), "x", 0..1),
            (
                Token::Error(LexError::UnterminatedComment),
                "/* open /* nested */ never closed",
                2..35
            ),
        ]
    );
}

#[test]
fn strings_colours_and_bad_characters() {
    let source = "import \"lib/a.texl\"; #ff8000 #12 \"open\n@ \0 é";
    assert_eq!(
        triples(source),
        vec![
            (Token::Import, "import", 0..6),
            (Token::Str("lib/a.texl"), "\"lib/a.texl\"", 7..19),
            (Token::Semi, ";", 19..20),
            (Token::Color([1.0, 128.0 / 255.0, 0.0]), "#ff8000", 21..28),
            (Token::Error(LexError::InvalidColor), "#12", 29..32),
            (Token::Error(LexError::UnterminatedString), "\"open", 33..38),
            (Token::Error(LexError::UnexpectedCharacter), "@", 39..40),
            (Token::Error(LexError::NulByte), "\0", 41..42),
            (Token::Error(LexError::UnexpectedCharacter), "é", 43..45),
        ]
    );
}

#[test]
fn the_empty_source_has_no_tokens() {
    assert!(lex("").is_empty());
    assert!(lex("  \n\t // only a comment").is_empty());
}
