//! Named constants: the built-in `PI`, `TAU` and `E`, and a script's
//! top-level `const NAME: type = value;`, each computed once when checked
//! and substituted at every use.

use crate::check::typed::*;
use crate::syntax::ast;
use crate::types::{ConstValue, Type};

use super::Checker;
use super::scope::{BodyContext, ConstantValue, NamedConstant};

/// The built-in constants, as f64 (the VM rounds each once to f32).
pub(super) const BUILTIN_CONSTANTS: [(&str, f64); 3] = [
    ("PI", std::f64::consts::PI),
    ("TAU", std::f64::consts::TAU),
    ("E", std::f64::consts::E),
];

/// The value of a built-in or declared constant named `name`.
pub(super) fn builtin_constant(name: &str) -> Option<ConstValue> {
    BUILTIN_CONSTANTS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|&(_, value)| ConstValue::Float(value))
}

impl<'a> Checker<'a> {
    /// Pass 0: every file's `const` items, in file order (the prelude
    /// last), so parameter defaults and bodies can use them; a constant may
    /// use the constants declared before it.
    pub(super) fn collect_constants(&mut self) {
        let mut pending: Vec<(FileId, &'a ast::ConstDecl)> = Vec::new();
        for (file, module) in self.modules_prelude_last() {
            for item in &module.items {
                if let ast::ItemKind::Const(decl) = &item.kind {
                    pending.push((file, decl));
                }
            }
        }
        for (file, decl) in pending {
            let name = &decl.name.name;
            if builtin_constant(name).is_some() || Global::from_name(name).is_some() {
                self.error(
                    file,
                    decl.name.span,
                    format!("`{name}` is built in and cannot be redefined"),
                )
                .hint = Some("choose another name".to_string());
                continue;
            }
            if let Some(previous) = self.constants.get(name) {
                let (previous_file, previous_span) = (previous.file, previous.span);
                self.error(
                    file,
                    decl.name.span,
                    format!("the constant `{name}` is defined twice"),
                )
                .notes
                .push((
                    previous_file,
                    previous_span,
                    "first defined here".to_string(),
                ));
                continue;
            }
            let Some(ty) = self.resolve_type(file, &decl.ty) else {
                continue;
            };
            let value = match ty {
                Type::Array(..) => self
                    .check_constant_array(file, &decl.value, ty)
                    .map(|values| ConstantValue::Array(ty, values)),
                _ => self
                    .check_constant_value(file, &decl.value, ty, "a `const`")
                    .map(ConstantValue::Scalar),
            };
            if let Some(value) = value {
                self.constants.insert(
                    name.clone(),
                    NamedConstant {
                        value,
                        file,
                        span: decl.name.span,
                    },
                );
            }
        }
    }

    /// The value of `const NAME: [T; N] = [...]`: an array literal of that
    /// type (its elements constants, ints converted where T is float).
    fn check_constant_array(
        &mut self,
        file: FileId,
        value: &ast::Expr,
        ty: Type,
    ) -> Option<std::sync::Arc<[ConstValue]>> {
        let mut context = BodyContext::new(file, FunctionId(u32::MAX), Output::Single(ty), 0);
        let typed = self.check_expr(&mut context, value, Some(ty)).ok()?;
        let typed = self.coerce(file, typed, ty, false).ok()?;
        match typed.kind {
            ExprKind::Array(values) => Some(values),
            _ => {
                self.error(
                    file,
                    value.span,
                    "an array `const` must be an array literal",
                )
                .hint = Some("write its elements: `[1.0, 2.0, 3.0]`".to_string());
                None
            }
        }
    }

    /// The constant a name stands for, if it names one: its typed value
    /// (a literal or a constant array) and type.
    pub(super) fn named_constant(&self, name: &str) -> Option<(ExprKind, Type)> {
        match self.constants.get(name).map(|c| &c.value) {
            Some(ConstantValue::Scalar(value)) => Some((ExprKind::Const(*value), value.ty())),
            Some(ConstantValue::Array(ty, values)) => Some((ExprKind::Array(values.clone()), *ty)),
            None => builtin_constant(name).map(|value| (ExprKind::Const(value), value.ty())),
        }
    }
}
