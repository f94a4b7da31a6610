//! AST → typed AST: name resolution, types, overloads and the checks that
//! make every script terminate (no recursion, integer loop bounds).

pub mod typed;
pub mod types;

pub use crate::syntax::source::{FileSystemLoader, MemoryLoader, SourceLoader};
pub use crate::syntax::{Diagnostic, Diagnostics};
