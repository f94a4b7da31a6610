//! Diagnostics: what went wrong, where, and a hint; rendered with ariadne to
//! a `String` (colour on or off) so the CLI and the snapshot tests share one
//! rendering path.

use crate::syntax::ast::Span;
use crate::syntax::source::{FileId, SourceFile};

/// One problem in the user's input.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub file: FileId,
    /// The primary location: what the message is about.
    pub span: Span,
    pub message: String,
    /// The text beside the primary underline (defaults to the message).
    pub label: Option<String>,
    /// Secondary locations, e.g. "first declared here".
    pub notes: Vec<(FileId, Span, String)>,
    /// A suggestion: "did you mean `turbulence`?".
    pub hint: Option<String>,
}

impl Diagnostic {
    pub fn error(file: FileId, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            file,
            span,
            message: message.into(),
            label: None,
            notes: Vec::new(),
            hint: None,
        }
    }

    pub fn with_label(mut self, label: impl Into<String>) -> Diagnostic {
        self.label = Some(label.into());
        self
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Diagnostic {
        self.hint = Some(hint.into());
        self
    }
}

/// The diagnostics of one run, with the source files they point into.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Diagnostics {
    pub files: Vec<SourceFile>,
    pub items: Vec<Diagnostic>,
}

impl Diagnostics {
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// (1-based line, 1-based column in characters) of a byte offset.
    pub fn line_col(&self, file: FileId, offset: usize) -> (usize, usize) {
        let text = &self.files[file.0 as usize].text;
        line_col(text, offset)
    }

    /// Every diagnostic, rendered as ariadne reports headed by
    /// `error: message` and `--> file:line:col`.
    pub fn render(&self, colour: bool) -> String {
        let mut out = String::new();
        for diagnostic in &self.items {
            out.push_str(&self.render_one(diagnostic, colour));
        }
        out
    }

    fn render_one(&self, diagnostic: &Diagnostic, colour: bool) -> String {
        use ariadne::{Color, Config, Label, Report, ReportKind};
        let file = &self.files[diagnostic.file.0 as usize];
        let config = Config::default()
            .with_color(colour)
            .with_index_type(ariadne::IndexType::Byte);
        let primary = Label::new((file.name.clone(), clamp(diagnostic.span, &file.text)))
            .with_message(
                diagnostic
                    .label
                    .clone()
                    .unwrap_or_else(|| diagnostic.message.clone()),
            )
            .with_color(Color::Red);
        let mut report = Report::build(
            ReportKind::Error,
            (file.name.clone(), clamp(diagnostic.span, &file.text)),
        )
        .with_config(config)
        .with_message(&diagnostic.message)
        .with_label(primary);
        for (note_file, note_span, note) in &diagnostic.notes {
            let note_text = &self.files[note_file.0 as usize].text;
            report = report.with_label(
                Label::new((
                    self.files[note_file.0 as usize].name.clone(),
                    clamp(*note_span, note_text),
                ))
                .with_message(note.clone())
                .with_color(Color::Blue),
            );
        }
        if let Some(hint) = &diagnostic.hint {
            report = report.with_help(hint.clone());
        }
        let cache = ariadne::sources(
            self.files
                .iter()
                .map(|f| (f.name.clone(), display_text(&f.text))),
        );
        let mut bytes = Vec::new();
        if report.finish().write(cache, &mut bytes).is_err() {
            return format!("error: {}\n", diagnostic.message);
        }
        String::from_utf8_lossy(&bytes).into_owned()
    }
}

/// ariadne prints a NUL or other ASCII control byte verbatim; show it as
/// `?` so the terminal and the snapshots stay readable. Only one-byte
/// characters are replaced (by a one-byte `?`), so every byte offset of a
/// span stays valid (found by the fuzzer: replacing a two-byte C1 control
/// shifted later spans into the middle of a character).
fn display_text(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_control() && c != '\n' && c != '\t' && c != '\r' {
                '?'
            } else {
                c
            }
        })
        .collect()
}

/// Keep a span inside the text and on char boundaries (ariadne indexes bytes).
fn clamp(span: Span, text: &str) -> std::ops::Range<usize> {
    let mut start = span.start.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let mut end = span.end.clamp(start, text.len());
    while !text.is_char_boundary(end) {
        end += 1;
    }
    start..end
}

/// (1-based line, 1-based column in characters) of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let column = text[line_start..offset].chars().count() + 1;
    (line, column)
}
