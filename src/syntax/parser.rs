//! The parser (chumsky): tokens → [`Module`], with error recovery so bad
//! input yields an error node and parsing goes on.
//!
//! Operator precedence, loosest first (SPEC.md §2 has the same table):
//!
//! | level | operators              | associativity |
//! |-------|------------------------|---------------|
//! | 1     | `\|\|`                 | left          |
//! | 2     | `&&`                   | left          |
//! | 3     | `==` `!=`              | left          |
//! | 4     | `<` `<=` `>` `>=`      | left          |
//! | 5     | `\|`                   | left          |
//! | 6     | `^`                    | left          |
//! | 7     | `&`                    | left          |
//! | 8     | `<<` `>>`              | left          |
//! | 9     | `+` `-`                | left          |
//! | 10    | `*` `/` `%`            | left          |
//! | 11    | unary `-` `!` `~`      | prefix        |
//! | 12    | `.field`, calls        | postfix       |
//!
//! The bit operators bind tighter than the comparisons, as in Rust (in C
//! they are looser, so `n & 1 == 0` reads `n & (1 == 0)` there).

use crate::syntax::ast::*;
use crate::syntax::lexer::{LexError, Token, lex};
use chumsky::input::{Stream, ValueInput};
use chumsky::prelude::*;

/// The deepest bracket nesting (`(`, `[`, `{` together) accepted. Deeper
/// input is an error, found before parsing, so no recursion can overflow.
pub const MAX_NESTING_DEPTH: usize = 256;

/// The deepest expression tree accepted (e.g. a chain of 600 `+`);
/// the checker and the VM recurse over the tree.
pub const MAX_EXPRESSION_DEPTH: usize = 512;

/// At most this many syntax errors are reported per file.
pub const MAX_ERRORS: usize = 100;

/// A syntax error: where, what, secondary locations (an unclosed bracket's
/// opener), and an optional hint.
#[derive(Clone, Debug, PartialEq)]
pub struct SyntaxError {
    pub span: Span,
    pub message: String,
    pub label: String,
    pub notes: Vec<(Span, String)>,
    pub hint: Option<String>,
}

/// Lex and parse one file. The module always comes back (with error nodes
/// where the input was bad) together with every lexical and syntax error.
pub fn parse(source: &str) -> (Module, Vec<SyntaxError>) {
    let (module, errors, _) = parse_counting_work(source);
    (module, errors)
}

/// How much work one parse did, in tokens read by the parser: a token read
/// again after backtracking counts again, so this measures the cost of
/// error recovery independently of the machine.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ParseWork {
    /// Tokens the lexer produced (lexical errors excluded).
    pub tokens: usize,
    /// Token reads by the parser, re-reads included.
    pub token_reads: usize,
}

/// Counts the parser's token reads (chumsky's inspector hook); never rewound.
#[derive(Default)]
struct TokenReads(usize);

impl<'src, I: chumsky::input::Input<'src>> chumsky::inspector::Inspector<'src, I> for TokenReads {
    type Checkpoint = ();
    fn on_token(&mut self, _: &I::Token) {
        self.0 += 1;
    }
    fn on_save<'parse>(&self, _: &chumsky::input::Cursor<'src, 'parse, I>) {}
    fn on_rewind<'parse>(&mut self, _: &chumsky::input::Checkpoint<'src, 'parse, I, ()>) {}
}

/// [`parse`], also returning how much work it did (for the tests that hold
/// error recovery to linear work).
pub fn parse_counting_work(source: &str) -> (Module, Vec<SyntaxError>, ParseWork) {
    let tokens = lex(source);
    let mut errors = Vec::new();
    let mut good_tokens = Vec::with_capacity(tokens.len());
    // Parse errors right after a bad token, or after an unterminated comment
    // or string (which runs to the end of the file), are consequences of
    // the lexical error: they are not reported again.
    let mut suppressed_starts: Vec<usize> = Vec::new();
    let mut suppress_from = usize::MAX;
    let mut after_error = false;
    for (token, span) in tokens {
        match token {
            Token::Error(error) => {
                if matches!(
                    error,
                    LexError::UnterminatedComment | LexError::UnterminatedString
                ) {
                    suppress_from = suppress_from.min(span.start);
                }
                errors.push(lex_error(error, span));
                after_error = true;
            }
            other => {
                if after_error {
                    suppressed_starts.push(span.start);
                    after_error = false;
                }
                good_tokens.push((other, span));
            }
        }
    }
    if after_error {
        suppressed_starts.push(source.len());
    }
    let mut work = ParseWork {
        tokens: good_tokens.len(),
        token_reads: 0,
    };
    if let Some(error) = check_nesting(&good_tokens) {
        errors.push(error);
        return (Module::default(), errors, work);
    }
    // After an unterminated comment or string every bracket is unclosed:
    // the lexical error says why, so the brackets are not labelled too.
    let unclosed = if suppress_from == usize::MAX {
        unclosed_brackets(&good_tokens)
    } else {
        Vec::new()
    };
    let end = source.len();
    let stream = Stream::from_iter(
        good_tokens
            .into_iter()
            .map(|(token, span)| (token, SimpleSpan::from(span.start..span.end))),
    )
    .map(SimpleSpan::from(end..end), |(token, span): (_, _)| {
        (token, span)
    });
    let mut reads = TokenReads::default();
    let (module, parse_errors) = module_parser()
        .parse_with_state(stream, &mut reads)
        .into_output_errors();
    work.token_reads = reads.0;
    // Each bracket still open at the end of the file reports its missing
    // closer there; one error says it, with every opener as a note.
    let mut end_of_file_reported = false;
    errors.extend(
        parse_errors
            .into_iter()
            .map(convert_error)
            .filter(|e| e.span.start < suppress_from && !suppressed_starts.contains(&e.span.start))
            .filter(|e| {
                let at_end = e.span.start >= end;
                let repeated = at_end && end_of_file_reported;
                end_of_file_reported |= at_end;
                !repeated
            }),
    );
    point_at_unclosed_brackets(&unclosed, &mut errors);
    let mut module = module.unwrap_or_default();
    limit_expression_depth(&mut module, &mut errors);
    if errors.len() > MAX_ERRORS {
        let last = errors[MAX_ERRORS].span;
        errors.truncate(MAX_ERRORS);
        errors.push(SyntaxError {
            notes: Vec::new(),
            span: last,
            message: format!("too many errors; stopping after {MAX_ERRORS}"),
            label: "the first error not reported is here".to_string(),
            hint: None,
        });
    }
    (module, errors, work)
}

fn lex_error(error: LexError, span: Span) -> SyntaxError {
    let hint = match error {
        LexError::UnterminatedComment => Some("block comments nest: every `/*` needs its own `*/`"),
        LexError::MissingExponentDigits => Some("write the exponent's digits, e.g. `1e-3`"),
        LexError::UnsupportedRadix => Some("write the value in decimal"),
        LexError::UnterminatedString => Some("strings end with `\"` on the same line"),
        LexError::IncrementOperator => Some("write `i += 1;` or `i -= 1;`"),
        LexError::ConditionalOperator => {
            Some("`if` is an expression: write `if c { a } else { b }`")
        }
        _ => None,
    };
    SyntaxError {
        notes: Vec::new(),
        span,
        message: error.message().to_string(),
        label: error.message().to_string(),
        hint: hint.map(str::to_string),
    }
}

/// The opening brackets that are never closed, with their text: matched
/// as rustc does, so a closer that matches a bracket further out closes it
/// and leaves the ones inside it unclosed, and a closer that matches
/// nothing open is left to the parser to report.
fn unclosed_brackets(tokens: &[(Token<'_>, Span)]) -> Vec<(Span, &'static str)> {
    let mut open: Vec<(Span, &'static str, Token<'_>)> = Vec::new();
    let mut unclosed = Vec::new();
    for (token, span) in tokens {
        if let Some(closer) = closer_of(token) {
            let text = match token {
                Token::LParen => "(",
                Token::LBracket => "[",
                _ => "{",
            };
            open.push((*span, text, closer));
        } else if matches!(token, Token::RParen | Token::RBracket | Token::RBrace)
            && let Some(depth) = open.iter().rposition(|(_, _, closer)| closer == token)
        {
            for (span, text, _) in open.drain(depth..).skip(1) {
                unclosed.push((span, text));
            }
        }
    }
    unclosed.extend(open.into_iter().map(|(span, text, _)| (span, text)));
    unclosed.sort_by_key(|(span, _)| span.start);
    unclosed
}

/// Point at each unclosed bracket from the first error after it (where the
/// parser gave up), as a secondary label; a bracket no error follows gets
/// its own error.
fn point_at_unclosed_brackets(unclosed: &[(Span, &'static str)], errors: &mut Vec<SyntaxError>) {
    for &(opener, text) in unclosed {
        let label = format!("this `{text}` is never closed");
        match errors
            .iter_mut()
            .filter(|error| error.span.start >= opener.end)
            .min_by_key(|error| error.span.start)
        {
            Some(error) => error.notes.push((opener, label)),
            None => errors.push(SyntaxError {
                span: opener,
                message: format!("unclosed `{text}`"),
                label,
                notes: Vec::new(),
                hint: None,
            }),
        }
    }
}

/// Reject bracket nesting deeper than [`MAX_NESTING_DEPTH`] before the
/// recursive-descent parser sees it.
fn check_nesting(tokens: &[(Token<'_>, Span)]) -> Option<SyntaxError> {
    let mut depth = 0usize;
    for (token, span) in tokens {
        match token {
            Token::LParen | Token::LBracket | Token::LBrace => {
                depth += 1;
                if depth > MAX_NESTING_DEPTH {
                    return Some(SyntaxError {
                        notes: Vec::new(),
                        span: *span,
                        message: format!(
                            "brackets nested too deeply (more than {MAX_NESTING_DEPTH} levels)"
                        ),
                        label: "this bracket is too deep".to_string(),
                        hint: Some("split the expression with `let` bindings".to_string()),
                    });
                }
            }
            Token::RParen | Token::RBracket | Token::RBrace => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    None
}

/// Replace any expression deeper than [`MAX_EXPRESSION_DEPTH`] by an error
/// node, walking with an explicit stack (never recursion), and take the deep
/// tree apart iteratively so dropping it cannot overflow the stack either.
fn limit_expression_depth(module: &mut Module, errors: &mut Vec<SyntaxError>) {
    let mut roots: Vec<&mut Expr> = Vec::new();
    for item in &mut module.items {
        match &mut item.kind {
            ItemKind::Const(constant) => roots.push(&mut constant.value),
            ItemKind::Function(function) => {
                for param in &mut function.params {
                    if let Some(default) = &mut param.default {
                        roots.push(default);
                    }
                    if let Some(range) = &mut param.range {
                        roots.push(&mut range.low);
                        roots.push(&mut range.high);
                    }
                }
                collect_block_roots(&mut function.body, &mut roots);
            }
            ItemKind::Import { .. } | ItemKind::Error => {}
        }
    }
    // The blocks inside expressions are visited as part of their expression.
    for root in roots {
        if let Some(span) = find_too_deep(root) {
            errors.push(SyntaxError {
                notes: Vec::new(),
                span,
                message: format!(
                    "expression nested too deeply (more than {MAX_EXPRESSION_DEPTH} levels)"
                ),
                label: "this expression is too deep".to_string(),
                hint: Some("split it into several `let` bindings".to_string()),
            });
            let deep = std::mem::replace(
                root,
                Expr {
                    kind: ExprKind::Error,
                    span,
                },
            );
            dismantle(deep);
        }
    }
}

fn collect_block_roots<'a>(block: &'a mut Block, roots: &mut Vec<&'a mut Expr>) {
    for stmt in &mut block.stmts {
        match &mut stmt.kind {
            StmtKind::Let { value, .. }
            | StmtKind::LetRecord { value, .. }
            | StmtKind::Assign { value, .. } => roots.push(value),
            StmtKind::For {
                start, end, body, ..
            } => {
                roots.push(start);
                roots.push(end);
                collect_block_roots(body, roots);
            }
            StmtKind::Return(Some(value)) | StmtKind::Expr(value) => roots.push(value),
            StmtKind::Return(None) | StmtKind::Break | StmtKind::Continue | StmtKind::Error => {}
        }
    }
    if let Some(tail) = &mut block.tail {
        roots.push(tail);
    }
}

/// The immediate sub-expressions of an expression (statements inside blocks
/// included), for the iterative walks.
fn children(expr: &Expr) -> Vec<&Expr> {
    let mut out: Vec<&Expr> = Vec::new();
    fn block_children<'a>(block: &'a Block, out: &mut Vec<&'a Expr>) {
        for stmt in &block.stmts {
            match &stmt.kind {
                StmtKind::Let { value, .. }
                | StmtKind::LetRecord { value, .. }
                | StmtKind::Assign { value, .. } => out.push(value),
                StmtKind::For {
                    start, end, body, ..
                } => {
                    out.push(start);
                    out.push(end);
                    block_children(body, out);
                }
                StmtKind::Return(Some(value)) | StmtKind::Expr(value) => out.push(value),
                StmtKind::Return(None) | StmtKind::Break | StmtKind::Continue | StmtKind::Error => {
                }
            }
        }
        if let Some(tail) = &block.tail {
            out.push(tail);
        }
    }
    match &expr.kind {
        ExprKind::Unary(_, a) | ExprKind::Paren(a) | ExprKind::Field { base: a, .. } => {
            out.push(a.as_ref())
        }
        ExprKind::Binary(_, a, b)
        | ExprKind::Index {
            base: a, index: b, ..
        } => {
            out.push(a.as_ref());
            out.push(b.as_ref());
        }
        ExprKind::Call { args, .. } | ExprKind::Array(args) => out.extend(args.iter()),
        ExprKind::Record(fields) => out.extend(fields.iter().map(|(_, e)| e)),
        ExprKind::If {
            cond,
            then_branch,
            else_branch,
        } => {
            out.push(cond.as_ref());
            block_children(then_branch, &mut out);
            if let Some(e) = else_branch {
                out.push(e.as_ref());
            }
        }
        ExprKind::Block(block) => block_children(block, &mut out),
        _ => {}
    }
    out
}

/// The span of the first node found below depth [`MAX_EXPRESSION_DEPTH`].
fn find_too_deep(root: &Expr) -> Option<Span> {
    let mut stack: Vec<(&Expr, usize)> = vec![(root, 1)];
    while let Some((expr, depth)) = stack.pop() {
        if depth > MAX_EXPRESSION_DEPTH {
            return Some(root.span);
        }
        for child in children(expr) {
            stack.push((child, depth + 1));
        }
    }
    None
}

/// Drop a deep tree without recursion: move every child out into a work list.
fn dismantle(root: Expr) {
    let mut work = vec![root];
    while let Some(mut expr) = work.pop() {
        let kind = std::mem::replace(&mut expr.kind, ExprKind::Error);
        match kind {
            ExprKind::Unary(_, a) | ExprKind::Paren(a) | ExprKind::Field { base: a, .. } => {
                work.push(*a)
            }
            ExprKind::Binary(_, a, b) | ExprKind::Index { base: a, index: b } => {
                work.push(*a);
                work.push(*b);
            }
            ExprKind::Call { args, .. } | ExprKind::Array(args) => work.extend(args),
            ExprKind::Record(fields) => work.extend(fields.into_iter().map(|(_, e)| e)),
            ExprKind::If {
                cond,
                then_branch,
                else_branch,
            } => {
                work.push(*cond);
                work.push(Expr {
                    kind: ExprKind::Block(then_branch),
                    span: expr.span,
                });
                if let Some(e) = else_branch {
                    work.push(*e);
                }
            }
            ExprKind::Block(block) => {
                for stmt in block.stmts {
                    match stmt.kind {
                        StmtKind::Let { value, .. }
                        | StmtKind::LetRecord { value, .. }
                        | StmtKind::Assign { value, .. } => work.push(value),
                        StmtKind::For {
                            start, end, body, ..
                        } => {
                            work.push(start);
                            work.push(end);
                            work.push(Expr {
                                kind: ExprKind::Block(body),
                                span: expr.span,
                            });
                        }
                        StmtKind::Return(Some(value)) | StmtKind::Expr(value) => work.push(value),
                        StmtKind::Return(None)
                        | StmtKind::Break
                        | StmtKind::Continue
                        | StmtKind::Error => {}
                    }
                }
                if let Some(tail) = block.tail {
                    work.push(*tail);
                }
            }
            _ => {}
        }
    }
}

fn describe_pattern(pattern: &chumsky::error::RichPattern<'_, Token<'_>>) -> String {
    use chumsky::error::RichPattern;
    match pattern {
        RichPattern::Token(token) => token.to_string(),
        RichPattern::Label(label) => label.to_string(),
        RichPattern::Identifier(identifier) => format!("`{identifier}`"),
        RichPattern::Any => "any token".to_string(),
        RichPattern::SomethingElse => "something else".to_string(),
        RichPattern::EndOfInput => "end of file".to_string(),
    }
}

fn convert_error(error: Rich<'_, Token<'_>, SimpleSpan>) -> SyntaxError {
    let span = Span::new(error.span().start, error.span().end);
    match error.reason() {
        chumsky::error::RichReason::Custom(message) => SyntaxError {
            notes: Vec::new(),
            span,
            message: message.clone(),
            label: message.clone(),
            hint: None,
        },
        chumsky::error::RichReason::ExpectedFound { expected, found } => {
            let found_text = match found {
                Some(token) => token.to_string(),
                None => "end of file".to_string(),
            };
            let mut expected_texts: Vec<String> = expected
                .iter()
                .filter(|p| !matches!(p, chumsky::error::RichPattern::SomethingElse))
                .map(describe_pattern)
                .collect();
            expected_texts.sort();
            expected_texts.dedup();
            let expected_text = match expected_texts.len() {
                0 => "something else".to_string(),
                1 => expected_texts[0].clone(),
                _ => {
                    let last = expected_texts.pop().unwrap_or_default();
                    format!("{} or {}", expected_texts.join(", "), last)
                }
            };
            let hint = if found.is_none() {
                Some("is a closing bracket missing?".to_string())
            } else {
                None
            };
            SyntaxError {
                notes: Vec::new(),
                span,
                message: format!("unexpected {found_text}, expected {expected_text}"),
                label: format!("unexpected {found_text}"),
                hint,
            }
        }
    }
}

fn sp(span: SimpleSpan) -> Span {
    Span::new(span.start, span.end)
}

type Extra<'src> = extra::Full<Rich<'src, Token<'src>, SimpleSpan>, TokenReads, ()>;

/// A statement while parsing a block, before the tail is split off:
/// whether a `;` followed it decides if it may be the block's value.
#[derive(Clone)]
struct RawStmt {
    stmt: Stmt,
    has_semicolon: bool,
}

fn is_block_like(expr: &Expr) -> bool {
    matches!(expr.kind, ExprKind::If { .. } | ExprKind::Block(_))
}

fn ident_parser<'src, I>() -> impl Parser<'src, I, Ident, Extra<'src>> + Clone
where
    I: ValueInput<'src, Token = Token<'src>, Span = SimpleSpan>,
{
    select! { Token::Ident(name) => name }
        .map_with(|name: &str, e| Ident {
            name: name.to_string(),
            span: sp(e.span()),
        })
        .labelled("name")
}

fn type_parser<'src, I>() -> impl Parser<'src, I, TypeExpr, Extra<'src>> + Clone
where
    I: ValueInput<'src, Token = Token<'src>, Span = SimpleSpan>,
{
    let name = select! { Token::Ident(name) => name };
    let single = name.map_with(|name: &str, e| TypeExpr {
        name: name.to_string(),
        span: sp(e.span()),
        length: None,
    });
    // `[T; N]`: an array type (of `const` tables and `let` annotations).
    let array = name
        .then_ignore(just(Token::Semi))
        .then(select! { Token::Int(n) => n })
        .delimited_by(just(Token::LBracket), just(Token::RBracket))
        .map_with(|(name, length): (&str, i64), e| TypeExpr {
            name: name.to_string(),
            span: sp(e.span()),
            length: Some(length),
        });
    single.or(array).labelled("type")
}

/// A closing bracket, or the end of the file (the bracket is reported
/// missing). An expression or block still open at the end of the file ends
/// there: were it to fail instead, everything around it would fail too and
/// be parsed again by the recovery of the statement around it, doubling the
/// work per level of unclosed nesting.
fn closing<'src, I>(closer: Token<'src>) -> impl Parser<'src, I, (), Extra<'src>> + Clone
where
    I: ValueInput<'src, Token = Token<'src>, Span = SimpleSpan>,
{
    just(closer).ignored().recover_with(via_parser(end()))
}

/// The closing bracket of an opening one.
fn closer_of(token: &Token<'_>) -> Option<Token<'static>> {
    match token {
        Token::LParen => Some(Token::RParen),
        Token::LBracket => Some(Token::RBracket),
        Token::LBrace => Some(Token::RBrace),
        _ => None,
    }
}

/// Recovery for a bracketed group that failed to parse: skip from its
/// opener to the matching closer (consumed), and stop early — before the
/// token — at a closer of a bracket opened outside the group, at a `;` not
/// inside a `{` of the group (a `(` or `[` group cannot hold one), at the
/// start of an item (`texture`, `fn`, `import`), or at the end of the file. One scan, bounded by the statement, never a re-parse:
/// chumsky's `nested_delimiters` fails on an unclosed group after scanning
/// to the end of the file, once per failing group.
fn skip_group<'src, I, O>(
    opener: Token<'src>,
    fallback: impl Fn(SimpleSpan) -> O + Clone,
) -> impl Parser<'src, I, O, Extra<'src>> + Clone
where
    I: ValueInput<'src, Token = Token<'src>, Span = SimpleSpan>,
{
    custom(move |inp| {
        let start = inp.cursor();
        match inp.next() {
            Some(token) if token == opener => {}
            found => {
                let span = inp.span_since(&start);
                return Err(Rich::custom(
                    span,
                    format!("expected {opener}, found {found:?}"),
                ));
            }
        }
        let mut open: Vec<Token<'static>> = closer_of(&opener).into_iter().collect();
        while !open.is_empty() {
            let before = inp.save();
            let Some(token) = inp.next() else { break };
            if let Some(closer) = closer_of(&token) {
                open.push(closer);
            } else if matches!(token, Token::RParen | Token::RBracket | Token::RBrace) {
                match open.iter().rposition(|closer| *closer == token) {
                    Some(depth) => open.truncate(depth),
                    None => {
                        inp.rewind(before);
                        break;
                    }
                }
            } else if (token == Token::Semi && !open.contains(&Token::RBrace))
                || matches!(
                    token,
                    Token::Texture | Token::Fn | Token::Import | Token::Const
                )
            {
                inp.rewind(before);
                break;
            }
        }
        Ok(fallback(inp.span_since(&start)))
    })
}

fn error_expr(span: SimpleSpan) -> Expr {
    Expr {
        kind: ExprKind::Error,
        span: sp(span),
    }
}

/// The block and expression parsers, mutually recursive. Both are built
/// with `recursive`, whose handle inside a definition is weak:
/// `Recursive::declare`/`define` make a parser own itself through a
/// reference cycle, so every parser built (one per parse) would leak.
fn block_and_expr_parsers<'src, I>() -> (
    impl Parser<'src, I, Block, Extra<'src>> + Clone,
    impl Parser<'src, I, Expr, Extra<'src>> + Clone,
)
where
    I: ValueInput<'src, Token = Token<'src>, Span = SimpleSpan>,
{
    let mut strong_block = None;
    let expr = recursive(|expr| {
        let block = recursive(|block| block_parser(expr.clone(), block));
        strong_block = Some(block.clone());
        expr_parser(expr, block)
    });
    let block = strong_block.expect("the expression's definition builds the block parser");
    (block, expr)
}

/// Expressions, given the parsers of the expressions and blocks inside them.
fn expr_parser<'src, I, E, B>(expr: E, block: B) -> impl Parser<'src, I, Expr, Extra<'src>> + Clone
where
    I: ValueInput<'src, Token = Token<'src>, Span = SimpleSpan>,
    E: Parser<'src, I, Expr, Extra<'src>> + Clone + 'src,
    B: Parser<'src, I, Block, Extra<'src>> + Clone + 'src,
{
    let ident = ident_parser();

    let literal = select! {
        Token::Float(x) => ExprKind::Float(x),
        Token::Int(i) => ExprKind::Int(i),
        Token::True => ExprKind::Bool(true),
        Token::False => ExprKind::Bool(false),
        Token::Color(c) => ExprKind::Color(c),
    }
    .map_with(|kind, e| Expr {
        kind,
        span: sp(e.span()),
    });

    let comma_list = expr
        .clone()
        .separated_by(just(Token::Comma))
        .allow_trailing()
        .collect::<Vec<Expr>>();

    let name_or_call = ident
        .clone()
        .then(
            comma_list
                .clone()
                .delimited_by(just(Token::LParen), closing(Token::RParen))
                .or_not(),
        )
        .map_with(|(callee, args), e| Expr {
            kind: match args {
                Some(args) => ExprKind::Call { callee, args },
                None => ExprKind::Name(callee.name),
            },
            span: sp(e.span()),
        });

    let paren = expr
        .clone()
        .delimited_by(just(Token::LParen), closing(Token::RParen))
        .map_with(|inner, e| Expr {
            kind: ExprKind::Paren(Box::new(inner)),
            span: sp(e.span()),
        });

    let array = comma_list
        .delimited_by(just(Token::LBracket), closing(Token::RBracket))
        .map_with(|items, e| Expr {
            kind: ExprKind::Array(items),
            span: sp(e.span()),
        });

    let record = ident
        .clone()
        .then_ignore(just(Token::Colon))
        .then(expr.clone())
        .separated_by(just(Token::Comma))
        .at_least(1)
        .allow_trailing()
        .collect::<Vec<(Ident, Expr)>>()
        .delimited_by(just(Token::LBrace), closing(Token::RBrace))
        .map_with(|fields, e| Expr {
            kind: ExprKind::Record(fields),
            span: sp(e.span()),
        });

    let block_expr = block.clone().map_with(|b, e| Expr {
        kind: ExprKind::Block(b),
        span: sp(e.span()),
    });

    let if_expr = recursive(|if_expr| {
        just(Token::If)
            .ignore_then(expr.clone())
            .then(block.clone())
            .then(
                just(Token::Else)
                    .ignore_then(block_expr.clone().or(if_expr))
                    .or_not(),
            )
            .map_with(|((cond, then_branch), else_branch), e| Expr {
                kind: ExprKind::If {
                    cond: Box::new(cond),
                    then_branch,
                    else_branch: else_branch.map(Box::new),
                },
                span: sp(e.span()),
            })
    });

    let atom = choice((
        literal,
        name_or_call,
        paren,
        array,
        record,
        block_expr,
        if_expr,
    ))
    .recover_with(via_parser(skip_group(Token::LParen, error_expr)))
    .recover_with(via_parser(skip_group(Token::LBracket, error_expr)))
    .labelled("expression")
    .boxed();

    // `a[i]`: the checker says what to write when `a` is a vector.
    let index = expr
        .clone()
        .delimited_by(just(Token::LBracket), closing(Token::RBracket))
        .map(Err);
    let postfix = atom.foldl_with(
        just(Token::Dot)
            .ignore_then(ident.clone())
            .map(Ok)
            .or(index)
            .repeated(),
        |base, field, e| Expr {
            kind: match field {
                Ok(field) => ExprKind::Field {
                    base: Box::new(base),
                    field,
                },
                Err(index) => ExprKind::Index {
                    base: Box::new(base),
                    index: Box::new(index),
                },
            },
            span: sp(e.span()),
        },
    );

    let unary_op = select! {
        Token::Minus => UnaryOp::Neg,
        Token::Bang => UnaryOp::Not,
        Token::Tilde => UnaryOp::BitNot,
    }
    .map_with(|op, e| (op, sp(e.span())));
    let unary = unary_op
        .repeated()
        .foldr_with(postfix, |(op, op_span), operand: Expr, _| {
            let span = op_span.to(operand.span);
            Expr {
                kind: ExprKind::Unary(op, Box::new(operand)),
                span,
            }
        })
        .boxed();

    fn binary_level<'src, I, P, O>(
        operand: P,
        op: O,
    ) -> impl Parser<'src, I, Expr, Extra<'src>> + Clone
    where
        I: ValueInput<'src, Token = Token<'src>, Span = SimpleSpan>,
        P: Parser<'src, I, Expr, Extra<'src>> + Clone,
        O: Parser<'src, I, BinaryOp, Extra<'src>> + Clone,
    {
        operand.clone().foldl_with(
            op.then(operand).repeated(),
            |a: Expr, (op, b): (BinaryOp, Expr), _| {
                let span = a.span.to(b.span);
                Expr {
                    kind: ExprKind::Binary(op, Box::new(a), Box::new(b)),
                    span,
                }
            },
        )
    }

    let product = binary_level(
        unary,
        select! { Token::Star => BinaryOp::Mul, Token::Slash => BinaryOp::Div, Token::Percent => BinaryOp::Rem },
    )
    .boxed();
    let sum = binary_level(
        product,
        select! { Token::Plus => BinaryOp::Add, Token::Minus => BinaryOp::Sub },
    )
    .boxed();
    let shift = binary_level(
        sum,
        select! { Token::Shl => BinaryOp::Shl, Token::Shr => BinaryOp::Shr },
    )
    .boxed();
    let bit_and = binary_level(shift, just(Token::Amp).to(BinaryOp::BitAnd)).boxed();
    let bit_xor = binary_level(bit_and, just(Token::Caret).to(BinaryOp::BitXor)).boxed();
    let bit_or = binary_level(bit_xor, just(Token::Pipe).to(BinaryOp::BitOr)).boxed();
    let comparison = binary_level(
        bit_or,
        select! { Token::Lt => BinaryOp::Lt, Token::Le => BinaryOp::Le, Token::Gt => BinaryOp::Gt, Token::Ge => BinaryOp::Ge },
    )
    .boxed();
    let equality = binary_level(
        comparison,
        select! { Token::EqEq => BinaryOp::Eq, Token::NotEq => BinaryOp::Ne },
    )
    .boxed();
    let and = binary_level(equality, just(Token::AndAnd).to(BinaryOp::And)).boxed();
    let or = binary_level(and, just(Token::OrOr).to(BinaryOp::Or)).boxed();
    or.labelled("expression")
}

/// Blocks and their statements, given the parsers of the expressions and
/// blocks inside them.
fn block_parser<'src, I, E, B>(
    expr: E,
    block: B,
) -> impl Parser<'src, I, Block, Extra<'src>> + Clone
where
    I: ValueInput<'src, Token = Token<'src>, Span = SimpleSpan>,
    E: Parser<'src, I, Expr, Extra<'src>> + Clone + 'src,
    B: Parser<'src, I, Block, Extra<'src>> + Clone + 'src,
{
    let ident = ident_parser();
    // Statements.
    let semicolon = just(Token::Semi).or_not().map(|s| s.is_some());
    let let_stmt = just(Token::Let)
        .ignore_then(just(Token::Mut).or_not().map(|m| m.is_some()))
        .then(ident.clone())
        .then(just(Token::Colon).ignore_then(type_parser()).or_not())
        .then_ignore(just(Token::Assign))
        .then(expr.clone())
        .then_ignore(just(Token::Semi))
        .map_with(|(((mutable, name), ty), value), e| RawStmt {
            stmt: Stmt {
                kind: StmtKind::Let {
                    mutable,
                    name,
                    ty,
                    value,
                },
                span: sp(e.span()),
            },
            has_semicolon: true,
        });
    // `let { a, b } = f(...);` (an empty list is the checker's error, so a
    // `}` here never ends the block early).
    let let_record_stmt = just(Token::Let)
        .ignore_then(
            ident
                .clone()
                .separated_by(just(Token::Comma))
                .allow_trailing()
                .collect::<Vec<Ident>>()
                .delimited_by(just(Token::LBrace), just(Token::RBrace))
                // A bad list is skipped to its `}`, not taken for the block's.
                .recover_with(via_parser(skip_group(Token::LBrace, |_| Vec::new()))),
        )
        .then_ignore(just(Token::Assign))
        .then(expr.clone())
        .then_ignore(just(Token::Semi))
        .map_with(|(fields, value), e| RawStmt {
            stmt: Stmt {
                kind: StmtKind::LetRecord { fields, value },
                span: sp(e.span()),
            },
            has_semicolon: true,
        });
    let assign_op = select! {
        Token::Assign => AssignOp::Set,
        Token::PlusAssign => AssignOp::Add,
        Token::MinusAssign => AssignOp::Sub,
        Token::StarAssign => AssignOp::Mul,
        Token::SlashAssign => AssignOp::Div,
    };
    let assign_stmt = ident
        .clone()
        .then(assign_op)
        .then(expr.clone())
        .then(semicolon.clone())
        .map_with(|(((target, op), value), has_semicolon), e| RawStmt {
            stmt: Stmt {
                kind: StmtKind::Assign { target, op, value },
                span: sp(e.span()),
            },
            has_semicolon,
        });
    let for_stmt = just(Token::For)
        .ignore_then(ident.clone())
        .then_ignore(just(Token::In))
        .then(expr.clone())
        .then_ignore(just(Token::DotDot))
        .then(expr.clone())
        .then(block.clone())
        .then(semicolon.clone())
        .map_with(|((((var, start), end), body), _), e| RawStmt {
            stmt: Stmt {
                kind: StmtKind::For {
                    var,
                    start,
                    end,
                    body,
                },
                span: sp(e.span()),
            },
            // A loop is block-like: it may stand without `;` anywhere.
            has_semicolon: true,
        });
    let return_stmt = just(Token::Return)
        .ignore_then(expr.clone().or_not())
        .then(semicolon.clone())
        .map_with(|(value, _), e| RawStmt {
            stmt: Stmt {
                kind: StmtKind::Return(value),
                span: sp(e.span()),
            },
            // `return x` ends its block with or without `;`.
            has_semicolon: true,
        });
    // Other languages' statements, parsed to say what texl has instead.
    let while_stmt = select! { Token::Ident(name) if name == "while" => () }
        .ignore_then(expr.clone())
        .then(block.clone())
        .validate(|_, e, emitter| {
            emitter.emit(Rich::custom(
                e.span(),
                "texl has no `while` loop (every loop is bounded): write \
                 `for i in 0..LIMIT { if !(condition) { break; } ... }`",
            ));
            RawStmt {
                stmt: Stmt {
                    kind: StmtKind::Error,
                    span: sp(e.span()),
                },
                has_semicolon: true,
            }
        });
    let component_assign_stmt = ident
        .clone()
        .then(
            just(Token::Dot)
                .ignore_then(ident.clone())
                .repeated()
                .at_least(1),
        )
        .then(assign_op)
        .then(expr.clone())
        .then(semicolon.clone())
        .validate(|_, e, emitter| {
            emitter.emit(Rich::custom(
                e.span(),
                "texl cannot assign to a component: build the whole value again, e.g. \
                 `p = vec3(p.x, p.y, 0.0);` for `p.z = 0.0;`",
            ));
            RawStmt {
                stmt: Stmt {
                    kind: StmtKind::Error,
                    span: sp(e.span()),
                },
                has_semicolon: true,
            }
        });
    // `break` and `continue` end their block with or without `;`, as `return`.
    let loop_exit_stmt = select! {
        Token::Break => StmtKind::Break,
        Token::Continue => StmtKind::Continue,
    }
    .then(semicolon.clone())
    .map_with(|(kind, _), e| RawStmt {
        stmt: Stmt {
            kind,
            span: sp(e.span()),
        },
        has_semicolon: true,
    });
    let expr_stmt = expr
        .clone()
        .then(semicolon)
        .map_with(|(value, has_semicolon), e| RawStmt {
            stmt: Stmt {
                kind: StmtKind::Expr(value),
                span: sp(e.span()),
            },
            has_semicolon,
        });
    // Skip a bad statement up to its `;` (consumed) or the block's `}` (not
    // consumed), so the statements after it are still parsed. A lone `;` is
    // a bad statement too: were the block to fail on it, every block around
    // it would fail and be parsed again by its own recovery, once per level
    // of nesting (exponential in the unclosed `{` before a stray `]` or `fn`
    // that stops `skip_group` early).
    let stmt_recovery = any()
        .and_is(just(Token::Semi).or(just(Token::RBrace)).not())
        .repeated()
        .at_least(1)
        .then(just(Token::Semi).or_not())
        .ignored()
        .or(just(Token::Semi).ignored())
        .map_with(|_, e| RawStmt {
            stmt: Stmt {
                kind: StmtKind::Error,
                span: sp(e.span()),
            },
            has_semicolon: true,
        });
    let stmt = choice((
        let_stmt,
        let_record_stmt,
        for_stmt,
        return_stmt,
        loop_exit_stmt,
        while_stmt,
        component_assign_stmt,
        assign_stmt,
        expr_stmt,
    ))
    .labelled("statement")
    .recover_with(via_parser(stmt_recovery))
    .boxed();

    stmt.repeated()
        .collect::<Vec<RawStmt>>()
        .delimited_by(just(Token::LBrace), closing(Token::RBrace))
        .validate(|raw: Vec<RawStmt>, e, emitter| {
            let count = raw.len();
            let mut stmts = Vec::with_capacity(count);
            let mut tail = None;
            // Only the first missing `;` of a block is reported: after it
            // the reader knows what is wrong, and a line of 100 000 bare
            // names must not give 100 000 errors.
            let mut reported_missing_semicolon = false;
            for (index, raw_stmt) in raw.into_iter().enumerate() {
                let is_last = index + 1 == count;
                let missing_semicolon = !raw_stmt.has_semicolon
                    && match &raw_stmt.stmt.kind {
                        StmtKind::Expr(value) => !is_last && !is_block_like(value),
                        StmtKind::Assign { .. } => true,
                        _ => false,
                    };
                if missing_semicolon && !reported_missing_semicolon {
                    reported_missing_semicolon = true;
                    let end = raw_stmt.stmt.span.end;
                    emitter.emit(Rich::custom(
                        SimpleSpan::from(end..end),
                        "expected `;` after this statement",
                    ));
                }
                match raw_stmt.stmt.kind {
                    StmtKind::Expr(value) if !raw_stmt.has_semicolon && is_last => {
                        tail = Some(Box::new(value));
                    }
                    _ => stmts.push(raw_stmt.stmt),
                }
            }
            Block {
                stmts,
                tail,
                span: sp(e.span()),
            }
        })
        .recover_with(via_parser(skip_group(Token::LBrace, |span| Block {
            stmts: vec![Stmt {
                kind: StmtKind::Error,
                span: sp(span),
            }],
            tail: None,
            span: sp(span),
        })))
        .labelled("block")
}

fn module_parser<'src, I>() -> impl Parser<'src, I, Module, Extra<'src>>
where
    I: ValueInput<'src, Token = Token<'src>, Span = SimpleSpan>,
{
    let (block, expr) = block_and_expr_parsers();
    let ident = ident_parser();
    let const_value = expr.clone();

    // `mode(a, b, c)`: the choices of a mode parameter, in place of its type.
    let mode = select! { Token::Ident(name) if name == "mode" => name }
        .map_with(|name: &str, e| TypeExpr {
            name: name.to_string(),
            span: sp(e.span()),
            length: None,
        })
        .then(
            ident
                .clone()
                .separated_by(just(Token::Comma))
                .allow_trailing()
                .collect::<Vec<Ident>>()
                .delimited_by(just(Token::LParen), just(Token::RParen)),
        )
        .map(|(ty, choices)| (ty, Some(choices)));
    let param = ident
        .clone()
        .then_ignore(just(Token::Colon))
        .then(mode.or(type_parser().map(|ty| (ty, None))))
        .then(just(Token::Assign).ignore_then(expr.clone()).or_not())
        .then(
            just(Token::In)
                .ignore_then(
                    expr.clone()
                        .then_ignore(just(Token::DotDot))
                        .then(expr)
                        .map_with(|(low, high), e| ParamRange {
                            low,
                            high,
                            span: sp(e.span()),
                        }),
                )
                .or_not(),
        )
        .map_with(|(((name, (ty, choices)), default), range), e| Param {
            name,
            ty,
            choices,
            default,
            range,
            span: sp(e.span()),
        })
        .labelled("parameter");
    let params = param
        .separated_by(just(Token::Comma))
        .allow_trailing()
        .collect::<Vec<Param>>()
        .delimited_by(just(Token::LParen), just(Token::RParen));

    let record_result = ident
        .clone()
        .then_ignore(just(Token::Colon))
        .then(type_parser())
        .separated_by(just(Token::Comma))
        .allow_trailing()
        .collect::<Vec<(Ident, TypeExpr)>>()
        .delimited_by(just(Token::LBrace), just(Token::RBrace))
        .map_with(|fields, e| ResultType::Record(fields, sp(e.span())));
    let result = just(Token::Arrow)
        .ignore_then(type_parser().map(ResultType::Single).or(record_result))
        .labelled("`->` and the result type");

    let kind = select! {
        Token::Texture => FunctionKind::Texture,
        Token::Fn => FunctionKind::Helper,
    };
    let function = kind
        .then(ident)
        .then(params)
        .then(result)
        .then(block)
        .map_with(|((((kind, name), params), result), body), e| Item {
            kind: ItemKind::Function(FunctionDecl {
                kind,
                name,
                params,
                result,
                body,
            }),
            span: sp(e.span()),
        });

    let constant = just(Token::Const)
        .ignore_then(ident_parser())
        .then_ignore(just(Token::Colon))
        .then(type_parser())
        .then_ignore(just(Token::Assign))
        .then(const_value)
        .then_ignore(just(Token::Semi))
        .map_with(|((name, ty), value), e| Item {
            kind: ItemKind::Const(ConstDecl { name, ty, value }),
            span: sp(e.span()),
        });

    let import = just(Token::Import)
        .ignore_then(
            select! { Token::Str(path) => path }
                .map_with(|path: &str, e| (path.to_string(), sp(e.span()))),
        )
        .then_ignore(just(Token::Semi))
        .map_with(|(path, path_span), e| Item {
            kind: ItemKind::Import { path, path_span },
            span: sp(e.span()),
        });

    // Skip to the next `texture`, `fn`, `const` or `import` after a bad item.
    let item_start = choice((
        just(Token::Texture),
        just(Token::Fn),
        just(Token::Import),
        just(Token::Const),
    ));
    let item_recovery = any()
        .then(any().and_is(item_start.not()).repeated())
        .map_with(|_, e| Item {
            kind: ItemKind::Error,
            span: sp(e.span()),
        });
    let item = choice((function, constant, import))
        .labelled("`texture`, `fn`, `const` or `import`")
        .recover_with(via_parser(item_recovery));

    item.repeated()
        .collect::<Vec<Item>>()
        .map(|items| Module { items })
}
