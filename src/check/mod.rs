//! AST → typed AST: name resolution, types, overloads and the checks that
//! make every script terminate (no recursion, integer loop bounds).
//!
//! The entry point is [`check_source`]; imports are read through a
//! [`SourceLoader`] and the embedded prelude is always loaded as `FileId(0)`.

mod checker;
pub mod interface;
pub mod lint;
pub mod size;
pub mod typed;

pub use crate::syntax::source::{FileSystemLoader, MemoryLoader, SourceLoader};
pub use crate::syntax::{Diagnostic, Diagnostics};

use crate::syntax::ast::{ItemKind, Module, Span};
use crate::syntax::parser::parse;
use crate::syntax::source::{FileId, PRELUDE_NAME, PRELUDE_SOURCE, SourceFile, resolve_import};
use checker::{Checker, ParsedFile};

/// The stack the checker runs on. Parsing and checking recurse over the
/// tree; the parser bounds its depth, and a dedicated thread with this much
/// (lazily committed) stack makes the bound safe on any caller's thread,
/// including 2 MiB test threads.
const CHECK_STACK_BYTES: usize = 256 * 1024 * 1024;

/// Sources larger than this are rejected before lexing (SPEC.md §1); files
/// are not even read past it ([`crate::files::InputKind::Script`]).
pub const MAX_SOURCE_BYTES: usize = crate::files::InputKind::Script.max_bytes() as usize;

/// Lex, parse and check `source` (named `file_name` in diagnostics and for
/// resolving its imports), with the prelude available.
///
/// Returns the typed program, or every diagnostic found. Never panics.
pub fn check_source(
    file_name: &str,
    source: &str,
    loader: &dyn SourceLoader,
) -> Result<typed::Program, Box<Diagnostics>> {
    std::thread::scope(|scope| {
        let worker = std::thread::Builder::new()
            .name("texl-check".to_string())
            .stack_size(CHECK_STACK_BYTES)
            .spawn_scoped(scope, || check_on_this_thread(file_name, source, loader));
        match worker {
            Ok(handle) => handle
                .join()
                .unwrap_or_else(|_| Err(internal_error(file_name, source))),
            // No thread could be made: check here, with the parser's depth limits.
            Err(_) => check_on_this_thread(file_name, source, loader),
        }
    })
}

/// A diagnostic for a bug in the checker itself (a panic caught at the
/// thread boundary), so callers still never see a panic.
fn internal_error(file_name: &str, source: &str) -> Box<Diagnostics> {
    Box::new(Diagnostics {
        files: vec![SourceFile {
            name: file_name.to_string(),
            text: source.to_string(),
        }],
        items: vec![Diagnostic::error(
            FileId(0),
            Span::new(0, 0),
            "internal error in the texl checker (please report this script)",
        )],
    })
}

fn check_on_this_thread(
    file_name: &str,
    source: &str,
    loader: &dyn SourceLoader,
) -> Result<typed::Program, Box<Diagnostics>> {
    let mut sources = vec![
        SourceFile {
            name: PRELUDE_NAME.to_string(),
            text: PRELUDE_SOURCE.to_string(),
        },
        SourceFile {
            name: file_name.to_string(),
            text: source.to_string(),
        },
    ];
    let mut diagnostics: Vec<Diagnostic> = Vec::new();
    let mut modules: Vec<Module> = Vec::new();
    let main_file = FileId(1);
    // Breadth-first over imports; each file is parsed once, even when two
    // files import it (or import each other).
    let mut index = 0;
    while index < sources.len() {
        let file = FileId(index as u32);
        let text = sources[index].text.clone();
        let module = if text.len() > MAX_SOURCE_BYTES {
            diagnostics.push(
                Diagnostic::error(
                    file,
                    Span::new(MAX_SOURCE_BYTES, MAX_SOURCE_BYTES),
                    format!(
                        "the file is too large ({} bytes; the limit is {} MiB)",
                        text.len(),
                        MAX_SOURCE_BYTES / (1024 * 1024)
                    ),
                )
                .with_label("the limit is reached here"),
            );
            Module::default()
        } else {
            let (module, errors) = parse(&text);
            for error in errors {
                let mut diagnostic =
                    Diagnostic::error(file, error.span, error.message).with_label(error.label);
                diagnostic.hint = error.hint;
                diagnostic.notes = error
                    .notes
                    .into_iter()
                    .map(|(span, note)| (file, span, note))
                    .collect();
                diagnostics.push(diagnostic);
            }
            module
        };
        if file == main_file
            && !module
                .items
                .iter()
                .any(|i| matches!(i.kind, ItemKind::Function(_)))
            && diagnostics.is_empty()
        {
            diagnostics.push(
                Diagnostic::error(
                    file,
                    Span::new(0, 0),
                    "the file declares no texture or function",
                )
                .with_hint("a script declares at least one `texture NAME(...) -> type { ... }`"),
            );
        }
        for item in &module.items {
            if let ItemKind::Import { path, path_span } = &item.kind {
                let importer = sources[index].name.clone();
                let resolved = resolve_import(&importer, path);
                if sources.iter().any(|s| s.name == resolved) {
                    continue;
                }
                // Only scripts are imported: whatever else a path names
                // (`/etc/passwd`, a device) would be parsed and its first
                // line echoed in the diagnostics.
                if !resolved.ends_with(".texl") {
                    diagnostics.push(
                        Diagnostic::error(
                            file,
                            *path_span,
                            format!("cannot import \"{path}\": only `.texl` files can be imported"),
                        )
                        .with_label("not a `.texl` file"),
                    );
                    continue;
                }
                match loader.load(&resolved) {
                    Ok(text) => sources.push(SourceFile {
                        name: resolved,
                        text,
                    }),
                    Err(reason) => diagnostics.push(
                        Diagnostic::error(
                            file,
                            *path_span,
                            format!("cannot import \"{path}\" ({resolved}): {reason}"),
                        )
                        .with_label("imported here"),
                    ),
                }
            }
        }
        modules.push(module);
        index += 1;
    }
    if !diagnostics.is_empty() {
        // Lexical and syntax errors were collected in two passes per file:
        // report them in source order.
        diagnostics.sort_by_key(|d| (d.file, d.span.start));
        return Err(Box::new(Diagnostics {
            files: sources,
            items: diagnostics,
        }));
    }
    let parsed: Vec<ParsedFile<'_>> = modules
        .iter()
        .enumerate()
        .map(|(i, module)| ParsedFile {
            id: FileId(i as u32),
            module,
        })
        .collect();
    let (program, diagnostics) = Checker::new(parsed, main_file).check(sources.clone());
    match program {
        Some(program) => Ok(program),
        None => Err(Box::new(Diagnostics {
            files: sources,
            items: diagnostics,
        })),
    }
}
