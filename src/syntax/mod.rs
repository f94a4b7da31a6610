//! Source text → AST: the lexer (logos), the parser (chumsky), the AST with
//! spans, source files and imports, and diagnostics (ariadne).

pub mod ast;
pub mod diagnostic;
pub mod lexer;
pub mod parser;
pub mod source;

pub use ast::Span;
pub use diagnostic::{Diagnostic, Diagnostics};
pub use source::{FileId, MemoryLoader, SourceFile, SourceLoader};
