//! The lexer. The [`Token`] enum is the lexical specification (SPEC.md §1).
//!
//! A lexing error is a token ([`Token::Error`]), not an abort, so one run
//! reports every bad character, number or comment.

use crate::syntax::ast::Span;
use logos::{FilterResult, Logos, Skip};
use std::fmt;

/// What was wrong with a piece of text the lexer could not turn into a token.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LexError {
    /// A character that starts no token.
    #[default]
    UnexpectedCharacter,
    /// A NUL byte in the source.
    NulByte,
    /// `/*` without its matching `*/`.
    UnterminatedComment,
    /// `"` without its closing `"` on the same line.
    UnterminatedString,
    /// An exponent without digits (`1e`, `2.5e+`).
    MissingExponentDigits,
    /// `0x…`, `0b…`, `0o…`: only decimal literals exist.
    UnsupportedRadix,
    /// An integer literal above the `int` range.
    IntegerTooLarge,
    /// A float literal beyond the finite `f64` range (`1e999`).
    FloatTooLarge,
    /// `#` not followed by exactly six hex digits.
    InvalidColor,
    /// `++` or `--`, which texl does not have.
    IncrementOperator,
    /// `?` (of C's `c ? a : b`), which texl does not have.
    ConditionalOperator,
}

impl LexError {
    pub fn message(self) -> &'static str {
        match self {
            LexError::UnexpectedCharacter => "unexpected character",
            LexError::NulByte => "NUL byte in source",
            LexError::UnterminatedComment => "unterminated block comment",
            LexError::UnterminatedString => "unterminated string",
            LexError::MissingExponentDigits => "invalid number: the exponent has no digits",
            LexError::UnsupportedRadix => {
                "invalid number: only decimal literals are supported (no 0x, 0b, 0o)"
            }
            LexError::IntegerTooLarge => "invalid number: integer literal too large for `int`",
            LexError::FloatTooLarge => "invalid number: float literal too large",
            LexError::InvalidColor => {
                "invalid colour literal: expected `#` and six hex digits, e.g. `#ff8800`"
            }
            LexError::IncrementOperator => "texl has no `++` or `--` operator",
            LexError::ConditionalOperator => "texl has no `?:` conditional operator",
        }
    }
}

/// A token of texl source.
#[derive(Logos, Clone, Debug, PartialEq)]
#[logos(error = LexError)]
#[logos(skip r"[ \t\r\n\f]+")]
#[logos(skip(r"//[^\n]*", allow_greedy = true))]
pub enum Token<'src> {
    /// `/* ... */`, nested: `/* a /* b */ c */` is one comment.
    #[token("/*", block_comment)]
    BlockComment,

    /// Digits only: `42`.
    Int(i64),
    /// Digits with a `.` or an exponent: `1.5`, `2.`, `.5`, `1e-3`.
    Float(f64),
    #[regex(r"[0-9]+", number)]
    #[regex(r"\.[0-9]+", number)]
    NumberStart,

    /// `#rrggbb`.
    #[regex(r"#[0-9a-fA-F]{6}", colour)]
    Color([f64; 3]),
    #[regex(r"#[0-9a-zA-Z_]*", invalid_colour)]
    BadColor,

    /// `"path"` (import paths only; no escapes).
    #[regex(r#""[^"\n]*""#, |lex| { let s = lex.slice(); &s[1..s.len() - 1] })]
    Str(&'src str),
    #[regex(r#""[^"\n]*"#, unterminated_string)]
    BadString,

    #[regex(r"[A-Za-z_][A-Za-z0-9_]*")]
    Ident(&'src str),

    #[token("texture")]
    Texture,
    #[token("fn")]
    Fn,
    #[token("import")]
    Import,
    #[token("const")]
    Const,
    #[token("let")]
    Let,
    #[token("mut")]
    Mut,
    #[token("if")]
    If,
    #[token("else")]
    Else,
    #[token("for")]
    For,
    #[token("in")]
    In,
    #[token("return")]
    Return,
    #[token("break")]
    Break,
    #[token("continue")]
    Continue,
    #[token("true")]
    True,
    #[token("false")]
    False,

    #[token("+")]
    Plus,
    #[token("-")]
    Minus,
    #[token("*")]
    Star,
    #[token("/")]
    Slash,
    #[token("%")]
    Percent,
    #[token("=")]
    Assign,
    #[token("+=")]
    PlusAssign,
    #[token("-=")]
    MinusAssign,
    #[token("*=")]
    StarAssign,
    #[token("/=")]
    SlashAssign,
    #[token("==")]
    EqEq,
    #[token("!=")]
    NotEq,
    #[token("<")]
    Lt,
    #[token("<=")]
    Le,
    #[token(">")]
    Gt,
    #[token(">=")]
    Ge,
    #[token("&&")]
    AndAnd,
    #[token("||")]
    OrOr,
    #[token("!")]
    Bang,
    #[token("&")]
    Amp,
    #[token("|")]
    Pipe,
    #[token("^")]
    Caret,
    #[token("~")]
    Tilde,
    #[token("<<")]
    Shl,
    #[token(">>")]
    Shr,
    #[token("->")]
    Arrow,
    #[token("(")]
    LParen,
    #[token(")")]
    RParen,
    #[token("{")]
    LBrace,
    #[token("}")]
    RBrace,
    #[token("[")]
    LBracket,
    #[token("]")]
    RBracket,
    #[token(",")]
    Comma,
    #[token(";")]
    Semi,
    #[token(":")]
    Colon,
    #[token(".")]
    Dot,
    #[token("..")]
    DotDot,

    #[token("\0", nul_byte)]
    Nul,

    /// Other languages' operators, lexed to give an error that names the
    /// texl form.
    #[token("++", foreign_operator)]
    #[token("--", foreign_operator)]
    #[token("?", foreign_operator)]
    ForeignOperator,

    /// Not produced by logos: the lexer maps each error to this token.
    Error(LexError),
}

/// Skip a nested block comment, or fail if it never closes (the error token
/// then spans to the end of the file).
fn block_comment<'src>(lex: &mut logos::Lexer<'src, Token<'src>>) -> Result<Skip, LexError> {
    let rest = lex.remainder().as_bytes();
    let mut depth = 1usize;
    let mut index = 0usize;
    while index < rest.len() {
        if rest[index] == b'/' && rest.get(index + 1) == Some(&b'*') {
            depth += 1;
            index += 2;
        } else if rest[index] == b'*' && rest.get(index + 1) == Some(&b'/') {
            depth -= 1;
            index += 2;
            if depth == 0 {
                lex.bump(index);
                return Ok(Skip);
            }
        } else {
            index += 1;
        }
    }
    lex.bump(rest.len());
    Err(LexError::UnterminatedComment)
}

/// Finish a number started by `[0-9]+` or `.[0-9]+`: an optional fraction
/// (`2.` but not the `..` of a range, nor `1.x`), an optional exponent.
fn number<'src>(lex: &mut logos::Lexer<'src, Token<'src>>) -> FilterResult<Token<'src>, LexError> {
    let started_with_dot = lex.slice().starts_with('.');
    let rest = lex.remainder().as_bytes();
    let mut index = 0usize;
    let mut is_float = started_with_dot;
    // `0x1f` and friends: consume the whole alphanumeric run so one error covers it.
    if lex.slice() == "0" && matches!(rest.first(), Some(b'x' | b'X' | b'b' | b'B' | b'o' | b'O')) {
        while index < rest.len() && (rest[index].is_ascii_alphanumeric() || rest[index] == b'_') {
            index += 1;
        }
        lex.bump(index);
        return FilterResult::Error(LexError::UnsupportedRadix);
    }
    if !started_with_dot && rest.first() == Some(&b'.') {
        let after = rest.get(1).copied();
        let starts_range_or_field =
            after == Some(b'.') || after.is_some_and(|c| c.is_ascii_alphabetic() || c == b'_');
        if !starts_range_or_field {
            is_float = true;
            index = 1;
            while index < rest.len() && rest[index].is_ascii_digit() {
                index += 1;
            }
        }
    }
    if matches!(rest.get(index), Some(b'e' | b'E')) {
        let mut exponent_index = index + 1;
        if matches!(rest.get(exponent_index), Some(b'+' | b'-')) {
            exponent_index += 1;
        }
        let digits_start = exponent_index;
        while exponent_index < rest.len() && rest[exponent_index].is_ascii_digit() {
            exponent_index += 1;
        }
        if exponent_index == digits_start {
            lex.bump(exponent_index);
            return FilterResult::Error(LexError::MissingExponentDigits);
        }
        is_float = true;
        index = exponent_index;
    }
    lex.bump(index);
    let text = lex.slice();
    if is_float {
        match text.parse::<f64>() {
            Ok(value) if value.is_finite() => FilterResult::Emit(Token::Float(value)),
            Ok(_) => FilterResult::Error(LexError::FloatTooLarge),
            Err(_) => FilterResult::Error(LexError::UnexpectedCharacter),
        }
    } else {
        match text.parse::<i64>() {
            Ok(value) => FilterResult::Emit(Token::Int(value)),
            Err(_) => FilterResult::Error(LexError::IntegerTooLarge),
        }
    }
}

fn invalid_colour<'src>(_: &mut logos::Lexer<'src, Token<'src>>) -> Result<Skip, LexError> {
    Err(LexError::InvalidColor)
}

fn unterminated_string<'src>(_: &mut logos::Lexer<'src, Token<'src>>) -> Result<Skip, LexError> {
    Err(LexError::UnterminatedString)
}

fn nul_byte<'src>(_: &mut logos::Lexer<'src, Token<'src>>) -> Result<Skip, LexError> {
    Err(LexError::NulByte)
}

fn foreign_operator<'src>(lex: &mut logos::Lexer<'src, Token<'src>>) -> Result<Skip, LexError> {
    Err(match lex.slice() {
        "?" => LexError::ConditionalOperator,
        _ => LexError::IncrementOperator,
    })
}

/// `#rrggbb` → components in [0, 1] (byte / 255).
fn colour<'src>(lex: &mut logos::Lexer<'src, Token<'src>>) -> [f64; 3] {
    let hex = &lex.slice()[1..];
    let component = |i: usize| {
        let byte = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).unwrap_or(0);
        f64::from(byte) / 255.0
    };
    [component(0), component(1), component(2)]
}

/// U+FEFF as UTF-8.
const BYTE_ORDER_MARK: &str = "\u{feff}";

/// Lex a whole source: every token with its span, errors included as
/// [`Token::Error`]. Comments and whitespace are dropped.
pub fn lex(source: &str) -> Vec<(Token<'_>, Span)> {
    // A UTF-8 byte-order mark at the very start (as some Windows editors
    // write) is not part of the text; spans stay offsets into `source`.
    let skipped = if source.starts_with(BYTE_ORDER_MARK) {
        BYTE_ORDER_MARK.len()
    } else {
        0
    };
    Token::lexer(&source[skipped..])
        .spanned()
        .map(|(result, range)| (result, range.start + skipped..range.end + skipped))
        .map(|(result, range)| match result {
            Ok(token) => (token, Span::from(range)),
            Err(error) => {
                // logos reports an unexpected character one byte at a time;
                // widen it to the whole UTF-8 character so spans stay on
                // char boundaries.
                let mut end = range.end;
                while end < source.len() && !source.is_char_boundary(end) {
                    end += 1;
                }
                (Token::Error(error), Span::new(range.start, end))
            }
        })
        .collect()
}

impl fmt::Display for Token<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = match self {
            Token::Int(i) => return write!(f, "`{i}`"),
            Token::Float(x) => return write!(f, "`{x:?}`"),
            Token::Color(_) => "colour literal",
            Token::Str(s) => return write!(f, "string \"{s}\""),
            Token::Ident(name) => return write!(f, "`{name}`"),
            Token::Error(_) | Token::BlockComment | Token::NumberStart | Token::BadColor => {
                "invalid token"
            }
            Token::BadString | Token::Nul | Token::ForeignOperator => "invalid token",
            Token::Texture => "`texture`",
            Token::Fn => "`fn`",
            Token::Import => "`import`",
            Token::Const => "`const`",
            Token::Let => "`let`",
            Token::Mut => "`mut`",
            Token::If => "`if`",
            Token::Else => "`else`",
            Token::For => "`for`",
            Token::In => "`in`",
            Token::Return => "`return`",
            Token::Break => "`break`",
            Token::Continue => "`continue`",
            Token::True => "`true`",
            Token::False => "`false`",
            Token::Plus => "`+`",
            Token::Minus => "`-`",
            Token::Star => "`*`",
            Token::Slash => "`/`",
            Token::Percent => "`%`",
            Token::Assign => "`=`",
            Token::PlusAssign => "`+=`",
            Token::MinusAssign => "`-=`",
            Token::StarAssign => "`*=`",
            Token::SlashAssign => "`/=`",
            Token::EqEq => "`==`",
            Token::NotEq => "`!=`",
            Token::Lt => "`<`",
            Token::Le => "`<=`",
            Token::Gt => "`>`",
            Token::Ge => "`>=`",
            Token::AndAnd => "`&&`",
            Token::OrOr => "`||`",
            Token::Bang => "`!`",
            Token::Amp => "`&`",
            Token::Pipe => "`|`",
            Token::Caret => "`^`",
            Token::Tilde => "`~`",
            Token::Shl => "`<<`",
            Token::Shr => "`>>`",
            Token::Arrow => "`->`",
            Token::LParen => "`(`",
            Token::RParen => "`)`",
            Token::LBrace => "`{`",
            Token::RBrace => "`}`",
            Token::LBracket => "`[`",
            Token::RBracket => "`]`",
            Token::Comma => "`,`",
            Token::Semi => "`;`",
            Token::Colon => "`:`",
            Token::Dot => "`.`",
            Token::DotDot => "`..`",
        };
        f.write_str(text)
    }
}
