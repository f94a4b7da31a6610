//! The checker's state shared by every phase: a function's signature, the
//! scopes of one body, and the "already reported" marker.

use crate::check::typed::*;
use crate::types::Type;
use std::collections::HashMap;

/// A user function's signature, known before any body is checked.
pub(super) struct Signature {
    pub(super) name: String,
    pub(super) kind: FunctionKind,
    pub(super) file: FileId,
    pub(super) name_span: Span,
    pub(super) params: Vec<Param>,
    pub(super) output: Output,
    /// The signature itself had errors: its body is not checked, so a
    /// wrong parameter type gives one diagnostic, not one per use.
    pub(super) poisoned: bool,
}

/// The value of a named constant: one value, or a constant array (its
/// type and elements).
#[derive(Clone, Debug)]
pub(super) enum ConstantValue {
    Scalar(crate::types::ConstValue),
    Array(Type, std::sync::Arc<[crate::types::ConstValue]>),
}

/// A top-level `const`: its value and where it is declared.
pub(super) struct NamedConstant {
    pub(super) value: ConstantValue,
    pub(super) file: FileId,
    pub(super) span: Span,
}

/// The state of checking one function body.
pub(super) struct BodyContext {
    pub(super) file: FileId,
    pub(super) function: FunctionId,
    pub(super) output: Output,
    pub(super) locals: Vec<Local>,
    pub(super) scopes: Vec<HashMap<String, LocalId>>,
    /// Params are read-only: remembered to give a precise error.
    pub(super) n_params: usize,
    /// Locals whose `let` failed to check: uses of them are not reported
    /// again (the first error explains them).
    pub(super) poisoned: std::collections::HashSet<LocalId>,
    /// How many `for` bodies enclose the statement being checked (`break`
    /// and `continue` need one).
    pub(super) loop_depth: usize,
    /// `let mut` locals whose type came from an integer literal (`let mut
    /// x = 0;`), with the literal's span and value: assigning one a float
    /// later is reported at the literal, where the fix is.
    pub(super) int_literal_inits: HashMap<LocalId, (Span, i64)>,
    /// Locals bound to a constant array (`let a = [...]`), with its
    /// elements: a read of one is the array itself, so every array the
    /// typed program indexes is a constant table.
    pub(super) array_locals: HashMap<LocalId, std::sync::Arc<[crate::types::ConstValue]>>,
    /// Mode parameters (`profile: mode(sine, saw)`), with their choices:
    /// such a local may only be compared with one of them.
    pub(super) modes: HashMap<LocalId, Vec<String>>,
    /// Set while checking the value of `let { a, b } = f(...)`: the one
    /// place a call of a function returning a record is allowed.
    pub(super) record_call_allowed: bool,
}

impl BodyContext {
    /// The context of a function body (or, with `FunctionId(u32::MAX)`,
    /// of a constant expression outside any function).
    pub(super) fn new(file: FileId, function: FunctionId, output: Output, n_params: usize) -> Self {
        BodyContext {
            file,
            function,
            output,
            locals: Vec::new(),
            scopes: vec![HashMap::new()],
            n_params,
            poisoned: Default::default(),
            loop_depth: 0,
            int_literal_inits: HashMap::new(),
            array_locals: HashMap::new(),
            modes: HashMap::new(),
            record_call_allowed: false,
        }
    }
}

impl BodyContext {
    pub(super) fn lookup(&self, name: &str) -> Option<LocalId> {
        self.scopes
            .iter()
            .rev()
            .find_map(|scope| scope.get(name).copied())
    }

    pub(super) fn declare(&mut self, name: &str, ty: Type, mutable: bool, span: Span) -> LocalId {
        let id = LocalId(self.locals.len() as u32);
        self.locals.push(Local {
            name: name.to_string(),
            ty,
            mutable,
            span,
        });
        if let Some(scope) = self.scopes.last_mut() {
            scope.insert(name.to_string(), id);
        }
        id
    }

    pub(super) fn visible_names(&self) -> Vec<String> {
        self.scopes
            .iter()
            .flat_map(|scope| scope.keys().cloned())
            .collect()
    }
}

/// Marker for "an error was already reported for this expression": the
/// caller stops checking the enclosing construct, so one mistake gives one
/// diagnostic rather than a cascade.
#[derive(Debug)]
pub(super) struct Reported;

pub(super) type Checked<T> = Result<T, Reported>;
