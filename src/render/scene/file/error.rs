//! Scene-file errors: [`SceneError`] names the file, the line and column
//! of the offending key (from a byte span that serde or a builder gives),
//! and what is wrong.

use std::ops::Range;
use std::path::{Path, PathBuf};

/// A scene-file error, positioned in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    pub path: PathBuf,
    /// 1-based; 0 when the error is about the file as a whole.
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.line == 0 {
            write!(f, "{}: {}", self.path.display(), self.message)
        } else {
            write!(
                f,
                "{}:{}:{}: {}",
                self.path.display(),
                self.line,
                self.column,
                self.message
            )
        }
    }
}

impl std::error::Error for SceneError {}

impl SceneError {
    /// The error `message` at byte span `span` of the scene `text` read
    /// from `path` (line and column 0 when there is no span).
    pub fn at(text: &str, path: &Path, span: Option<Range<usize>>, message: String) -> Self {
        let (line, column) = span.map_or((0, 0), |span| line_and_column(text, span.start));
        SceneError {
            path: path.into(),
            line,
            column,
            message,
        }
    }
}

/// How builders report an error at a span of the scene file being read:
/// [`SceneError::at`] with the file's text and path already bound.
pub(super) type ErrorAt<'a> = dyn Fn(Option<Range<usize>>, String) -> SceneError + 'a;

/// 1-based line and column (in characters) of a byte offset.
fn line_and_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |index| index + 1);
    (line, before[line_start..].chars().count() + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_count_characters() {
        assert_eq!(line_and_column("ab\ncé\nx", 6), (2, 3));
        assert_eq!(line_and_column("abc", 0), (1, 1));
    }
}
