//! Diagnostics: what went wrong, where, and a hint; rendered with ariadne to
//! a `String` (colour on or off) so the CLI and the snapshot tests share one
//! rendering path.

use crate::syntax::ast::Span;
use crate::syntax::source::{FileId, SourceFile};

/// Whether a diagnostic stops the script (an error) or only points at
/// likely trouble in a script that runs (a warning).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Severity {
    #[default]
    Error,
    Warning,
}

/// One problem in the user's input.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub severity: Severity,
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
            severity: Severity::Error,
            file,
            span,
            message: message.into(),
            label: None,
            notes: Vec::new(),
            hint: None,
        }
    }

    pub fn warning(file: FileId, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(file, span, message)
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
        // Every label's file, shown with its long lines cut to a window
        // around the labels, so a diagnostic's size does not grow with the
        // input's line length.
        let mut labels: Vec<(FileId, Span)> = vec![(diagnostic.file, diagnostic.span)];
        labels.extend(
            diagnostic
                .notes
                .iter()
                .map(|(file, span, _)| (*file, *span)),
        );
        let mut shown: Vec<(FileId, ShownSource)> = Vec::new();
        for &(file, _) in &labels {
            if shown.iter().any(|(id, _)| *id == file) {
                continue;
            }
            let text = &self.files[file.0 as usize].text;
            let points: Vec<usize> = labels
                .iter()
                .filter(|(id, _)| *id == file)
                .flat_map(|(_, span)| {
                    let span = clamp(*span, text);
                    [span.start, span.end.saturating_sub(1).max(span.start)]
                })
                .collect();
            shown.push((file, ShownSource::new(text, &points)));
        }
        let source_of = |file: FileId| {
            &shown
                .iter()
                .find(|(id, _)| *id == file)
                .expect("every label's file is shown")
                .1
        };
        let shown_span = |file: FileId, span: Span| {
            let text = &self.files[file.0 as usize].text;
            let span = clamp(span, text);
            let source = source_of(file);
            source.map(span.start)..source.map(span.end)
        };
        let name = |file: FileId| self.files[file.0 as usize].name.clone();
        let config = Config::default()
            .with_color(colour)
            .with_index_type(ariadne::IndexType::Byte);
        let primary_span = shown_span(diagnostic.file, diagnostic.span);
        let primary = Label::new((name(diagnostic.file), primary_span.clone()))
            .with_message(
                diagnostic
                    .label
                    .clone()
                    .unwrap_or_else(|| diagnostic.message.clone()),
            )
            .with_color(match diagnostic.severity {
                Severity::Error => Color::Red,
                Severity::Warning => Color::Yellow,
            });
        let kind = match diagnostic.severity {
            Severity::Error => ReportKind::Error,
            Severity::Warning => ReportKind::Warning,
        };
        let mut report = Report::build(kind, (name(diagnostic.file), primary_span))
            .with_config(config)
            .with_message(&diagnostic.message)
            .with_label(primary);
        for (note_file, note_span, note) in &diagnostic.notes {
            report = report.with_label(
                Label::new((name(*note_file), shown_span(*note_file, *note_span)))
                    .with_message(note.clone())
                    .with_color(Color::Blue),
            );
        }
        if let Some(hint) = &diagnostic.hint {
            report = report.with_help(hint.clone());
        }
        let cache = ariadne::sources(
            shown
                .iter()
                .map(|(file, source)| (name(*file), display_text(&source.text))),
        );
        let mut bytes = Vec::new();
        if report.finish().write(cache, &mut bytes).is_err() {
            return format!("error: {}\n", diagnostic.message);
        }
        let mut rendered = String::from_utf8_lossy(&bytes).into_owned();
        // ariadne heads each file's snippet with `name:line:col` counted in
        // the text it was given; where a line was cut, put back the column
        // in the real line.
        for &(file, span) in &labels {
            let text = &self.files[file.0 as usize].text;
            let start = clamp(span, text).start;
            let source = source_of(file);
            let (line, shown_column) = line_col(&source.text, source.map(start));
            let (_, column) = line_col(text, start);
            if shown_column != column {
                rendered = rendered.replace(
                    &format!("{}:{line}:{shown_column} ]", name(file)),
                    &format!("{}:{line}:{column} ]", name(file)),
                );
            }
        }
        rendered
    }
}

/// A line longer than this many bytes is shown as a window around the
/// labels on it.
const MAX_SHOWN_LINE_BYTES: usize = 400;

/// The bytes shown either side of the labels on a cut line.
const CUT_LINE_CONTEXT_BYTES: usize = 80;

/// The most bytes of one cut line shown.
const MAX_CUT_LINE_WINDOW_BYTES: usize = 320;

/// A source as a diagnostic shows it: every line kept (so line numbers
/// hold), but a line longer than [`MAX_SHOWN_LINE_BYTES`] cut to a window
/// around the labels on it (marked `…` where cut), or to `…` when none is
/// on it.
struct ShownSource {
    text: String,
    /// Kept pieces: (start in the source, end in the source, start in `text`).
    pieces: Vec<(usize, usize, usize)>,
}

impl ShownSource {
    fn new(source: &str, points: &[usize]) -> ShownSource {
        if !source
            .split('\n')
            .any(|line| line.len() > MAX_SHOWN_LINE_BYTES)
        {
            return ShownSource {
                text: source.to_string(),
                pieces: vec![(0, source.len(), 0)],
            };
        }
        let mut text = String::new();
        let mut pieces = Vec::new();
        let mut line_start = 0;
        for line in source.split_inclusive('\n') {
            let content = line.strip_suffix('\n').unwrap_or(line);
            let line_end = line_start + content.len();
            if content.len() <= MAX_SHOWN_LINE_BYTES {
                pieces.push((line_start, line_start + line.len(), text.len()));
                text.push_str(line);
            } else {
                let on_line: Vec<usize> = points
                    .iter()
                    .copied()
                    .filter(|&p| (line_start..=line_end).contains(&p))
                    .collect();
                let first = on_line.iter().copied().min().unwrap_or(line_start);
                let last = on_line.iter().copied().max().unwrap_or(line_start);
                let mut start = first.saturating_sub(CUT_LINE_CONTEXT_BYTES).max(line_start);
                let mut end = (last + CUT_LINE_CONTEXT_BYTES)
                    .min(start + MAX_CUT_LINE_WINDOW_BYTES)
                    .min(line_end);
                if on_line.is_empty() {
                    end = start;
                }
                while !source.is_char_boundary(start) {
                    start -= 1;
                }
                while !source.is_char_boundary(end) {
                    end += 1;
                }
                if start > line_start {
                    text.push('…');
                }
                pieces.push((start, end, text.len()));
                text.push_str(&source[start..end]);
                if end < line_end {
                    text.push('…');
                }
                if line.len() > content.len() {
                    pieces.push((line_end, line_end + 1, text.len()));
                    text.push('\n');
                }
            }
            line_start += line.len();
        }
        ShownSource { text, pieces }
    }

    /// Where a source offset is in the shown text (clamped into the
    /// nearest kept piece when it was cut away).
    fn map(&self, offset: usize) -> usize {
        let index = self
            .pieces
            .partition_point(|&(start, _, _)| start <= offset)
            .saturating_sub(1);
        match self.pieces.get(index) {
            Some(&(start, end, shown)) => shown + offset.clamp(start, end) - start,
            None => 0,
        }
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
