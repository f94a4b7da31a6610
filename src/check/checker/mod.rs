//! The `Checker`: resolves names, types every expression, picks builtin
//! overloads and turns the AST of every loaded file into one typed
//! [`Program`]. Errors are collected (many per run) as [`Diagnostic`]s.
//!
//! The phases, one file each: `items` (signatures, then bodies), `stmt`,
//! `expr` and `call` (typing), `const_eval`, `recursion`, `budget` (the
//! compile budget on inlined size), and `suggest` (hints); `scope` holds
//! the state they share.

mod budget;
mod call;
mod const_eval;
mod constants;
mod expr;
mod items;
mod recursion;
mod scope;
mod stmt;
mod suggest;

use crate::check::typed::*;
use crate::syntax::ast;
use crate::syntax::diagnostic::Diagnostic;
use scope::{NamedConstant, Signature};
use std::collections::HashMap;

/// One loaded, parsed file.
pub(crate) struct ParsedFile<'a> {
    pub id: FileId,
    pub module: &'a ast::Module,
}

pub(crate) struct Checker<'a> {
    files: Vec<ParsedFile<'a>>,
    /// The file whose textures become [`Program::textures`].
    main_file: FileId,
    pub diagnostics: Vec<Diagnostic>,
    signatures: Vec<Signature>,
    declarations: Vec<&'a ast::FunctionDecl>,
    function_names: HashMap<String, FunctionId>,
    /// Call sites per function (caller → [(callee, span)]), for the recursion check.
    calls: Vec<Vec<(FunctionId, Span)>>,
    /// The top-level `const`s of every file, by name.
    constants: HashMap<String, NamedConstant>,
}

impl<'a> Checker<'a> {
    pub(crate) fn new(files: Vec<ParsedFile<'a>>, main_file: FileId) -> Checker<'a> {
        Checker {
            files,
            main_file,
            diagnostics: Vec::new(),
            signatures: Vec::new(),
            declarations: Vec::new(),
            function_names: HashMap::new(),
            calls: Vec::new(),
            constants: Default::default(),
        }
    }

    fn error(&mut self, file: FileId, span: Span, message: impl Into<String>) -> &mut Diagnostic {
        self.diagnostics
            .push(Diagnostic::error(file, span, message));
        self.diagnostics.last_mut().expect("just pushed")
    }

    /// Check everything; `None` when any diagnostic was reported.
    pub(crate) fn check(mut self, sources: Vec<SourceFile>) -> (Option<Program>, Vec<Diagnostic>) {
        self.collect_constants();
        self.collect_signatures();
        let mut functions = Vec::with_capacity(self.declarations.len());
        for index in 0..self.declarations.len() {
            if let Some(function) = self.check_function(FunctionId(index as u32)) {
                functions.push(function);
            }
        }
        self.check_recursion();
        if !self.diagnostics.is_empty() {
            return (None, self.diagnostics);
        }
        let textures: Vec<FunctionId> = self
            .signatures
            .iter()
            .enumerate()
            .filter(|(_, s)| s.kind == FunctionKind::Texture && s.file == self.main_file)
            .map(|(i, _)| FunctionId(i as u32))
            .collect();
        let inlined_sizes = crate::check::size::inlined_sizes(&functions);
        self.check_inlined_size(&functions, &inlined_sizes, &textures);
        if !self.diagnostics.is_empty() {
            return (None, self.diagnostics);
        }
        (
            Some(Program {
                files: sources,
                functions,
                textures,
                inlined_sizes,
            }),
            self.diagnostics,
        )
    }
}
