//! Items: each function's signature (pass 1), parameter defaults, and a
//! function body checked against its signature (pass 2).

use crate::builtins;
use crate::check::typed::*;
use crate::syntax::ast;
use crate::types::{ArrayElement, ConstValue, Type};
use std::collections::HashMap;

use super::Checker;
use super::const_eval::const_eval;
use super::scope::{BodyContext, Signature};
use super::stmt::block_diverges;
use super::suggest::closest_name;

fn type_from_name(name: &str) -> Option<Type> {
    Some(match name {
        "float" => Type::Float,
        "int" => Type::Int,
        "bool" => Type::Bool,
        "vec2" => Type::Vec2,
        "vec3" => Type::Vec3,
        "color" => Type::Color,
        _ => return None,
    })
}

const TYPE_NAMES: [&str; 6] = ["float", "int", "bool", "vec2", "vec3", "color"];

/// The longest constant array: a lookup table is data in the program (a
/// 256-entry permutation is typical), not an image.
pub(super) const MAX_ARRAY_LENGTH: i64 = 65_536;

impl<'a> Checker<'a> {
    /// Every file's module, user files in order and the prelude (file 0)
    /// last, so a user's function or constant of the same name is collected
    /// before the prelude's and takes precedence.
    pub(super) fn modules_prelude_last(&self) -> Vec<(FileId, &'a ast::Module)> {
        let user = self.files.iter().filter(|f| f.id.0 != 0);
        let prelude = self.files.iter().filter(|f| f.id.0 == 0);
        user.chain(prelude).map(|f| (f.id, f.module)).collect()
    }

    pub(super) fn resolve_type(&mut self, file: FileId, ty: &ast::TypeExpr) -> Option<Type> {
        if let (Some(element), Some(length)) = (type_from_name(&ty.name), ty.length) {
            let Some(element) = ArrayElement::of(element) else {
                self.error(file, ty.span, "an array cannot hold `bool`s")
                    .hint = Some("store `int`s 0 and 1 and compare with `== 1`".to_string());
                return None;
            };
            if !(1..=MAX_ARRAY_LENGTH).contains(&length) {
                self.error(
                    file,
                    ty.span,
                    format!("an array has 1 to {MAX_ARRAY_LENGTH} elements, not {length}"),
                );
                return None;
            }
            return Some(Type::Array(element, length as u32));
        }
        if let Some(t) = type_from_name(&ty.name) {
            return Some(t);
        }
        let suggestion = closest_name(&ty.name, TYPE_NAMES);
        let diagnostic = self.error(file, ty.span, format!("unknown type `{}`", ty.name));
        diagnostic.label = Some("not a type".to_string());
        diagnostic.hint = Some(match suggestion {
            Some(s) => {
                format!("did you mean `{s}`? The types are float, int, bool, vec2, vec3 and color")
            }
            None => "the types are float, int, bool, vec2, vec3 and color".to_string(),
        });
        None
    }

    /// Pass 1: every function's name, parameters and output, so bodies can
    /// call functions declared later or in other files.
    pub(super) fn collect_signatures(&mut self) {
        let mut pending: Vec<(FileId, &'a ast::FunctionDecl)> = Vec::new();
        for (file, module) in self.modules_prelude_last() {
            for item in &module.items {
                if let ast::ItemKind::Function(decl) = &item.kind {
                    pending.push((file, decl));
                }
            }
        }
        for (file, decl) in pending {
            let name = decl.name.name.clone();
            if builtins::overloads(&name).next().is_some() {
                self.error(
                    file,
                    decl.name.span,
                    format!("`{name}` is a builtin function and cannot be redefined"),
                )
                .hint = Some("choose another name".to_string());
                continue;
            }
            if let Some(&existing) = self.function_names.get(&name) {
                let previous = &self.signatures[existing.0 as usize];
                if file.0 == 0 && previous.file.0 != 0 {
                    // A user function hides the prelude function of that name.
                    continue;
                }
                let (previous_file, previous_span) = (previous.file, previous.name_span);
                self.error(
                    file,
                    decl.name.span,
                    format!("the function `{name}` is defined twice"),
                )
                .notes
                .push((
                    previous_file,
                    previous_span,
                    "first defined here".to_string(),
                ));
                continue;
            }
            let signature = self.check_signature(file, decl);
            let id = FunctionId(self.signatures.len() as u32);
            self.function_names.insert(name, id);
            self.signatures.push(signature);
            self.declarations.push(decl);
            self.calls.push(Vec::new());
        }
    }

    pub(super) fn check_signature(&mut self, file: FileId, decl: &ast::FunctionDecl) -> Signature {
        let errors_before = self.diagnostics.len();
        // Errors in a parameter's default or range leave its type known:
        // they do not poison the signature, so the body is still checked.
        let mut value_errors = 0;
        let mut params = Vec::new();
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for (index, param) in decl.params.iter().enumerate() {
            if let Some(&first) = seen.get(param.name.name.as_str()) {
                self.error(
                    file,
                    param.name.span,
                    format!("duplicate parameter `{}`", param.name.name),
                )
                .notes
                .push((file, first, "first declared here".to_string()));
            }
            seen.insert(&param.name.name, param.name.span);
            if let Some(choices) = &param.choices {
                let errors_before = self.diagnostics.len();
                let default = self.check_mode_param(file, decl.kind, param, choices);
                value_errors += self.diagnostics.len() - errors_before;
                // A bad default keeps the choices: the body's comparisons
                // are still checked against them.
                let n = choices.len() as i64;
                let range = (n > 0).then_some((ConstValue::Int(0), ConstValue::Int(n - 1)));
                let choices = Some(choices.iter().map(|c| c.name.clone()).collect());
                let default = default.map(ConstValue::Int);
                params.push(Param {
                    local: LocalId(index as u32),
                    name: param.name.name.clone(),
                    ty: Type::Int,
                    default,
                    range,
                    choices,
                    span: param.span,
                });
                continue;
            }
            let ty = self.resolve_type(file, &param.ty).unwrap_or(Type::Float);
            if let Type::Array(..) = ty {
                self.error(
                    file,
                    param.ty.span,
                    format!("parameter `{}` cannot be an array", param.name.name),
                )
                .hint = Some(
                    "arrays are constant tables: declare it `const NAME: [T; N] = [...];` and \
                     index it in the body"
                        .to_string(),
                );
            }
            let value_errors_before = self.diagnostics.len();
            let default = match (&param.default, decl.kind) {
                (Some(default), FunctionKind::Texture) => self.check_default(file, default, ty),
                (Some(default), FunctionKind::Helper) => {
                    let diagnostic = self.error(
                        file,
                        default.span,
                        format!(
                            "helper parameter `{}` cannot have a default value",
                            param.name.name
                        ),
                    );
                    diagnostic.label = Some("remove this default".to_string());
                    diagnostic.hint = Some(
                        "only `texture` parameters have defaults; every call of a `fn` passes every argument"
                            .to_string(),
                    );
                    None
                }
                (None, FunctionKind::Texture) => {
                    self.error(
                        file,
                        param.span,
                        format!(
                            "texture parameter `{}` needs a default value",
                            param.name.name
                        ),
                    )
                    .hint = Some(format!(
                        "write `{}: {} = ...`; a renderer calls a texture without arguments unless a scene sets them",
                        param.name.name, ty
                    ));
                    None
                }
                (None, FunctionKind::Helper) => None,
            };
            let range = match &param.range {
                Some(range) => self.check_range(file, decl.kind, param, range, ty, default),
                None => None,
            };
            value_errors += self.diagnostics.len() - value_errors_before;
            params.push(Param {
                local: LocalId(index as u32),
                name: param.name.name.clone(),
                ty,
                default,
                range,
                choices: None,
                span: param.span,
            });
        }
        let result_type = |checker: &mut Self, ty: &ast::TypeExpr| {
            let resolved = checker.resolve_type(file, ty).unwrap_or(Type::Float);
            if let Type::Array(..) = resolved {
                checker
                    .error(file, ty.span, "a function cannot return an array")
                    .hint = Some(
                    "arrays are constant tables: declare a `const` and index it where needed"
                        .to_string(),
                );
            }
            resolved
        };
        let output = match &decl.result {
            ast::ResultType::Single(ty) => Output::Single(result_type(self, ty)),
            ast::ResultType::Record(fields, span) => {
                if fields.is_empty() {
                    self.error(file, *span, "a record of outputs needs at least one field");
                }
                let mut out = Vec::new();
                let mut seen: HashMap<&str, Span> = HashMap::new();
                for (name, ty) in fields {
                    if let Some(&first) = seen.get(name.name.as_str()) {
                        self.error(file, name.span, format!("duplicate output `{}`", name.name))
                            .notes
                            .push((file, first, "first declared here".to_string()));
                    }
                    seen.insert(&name.name, name.span);
                    out.push(OutputField {
                        name: name.name.clone(),
                        ty: result_type(self, ty),
                        span: name.span,
                    });
                }
                Output::Record(out)
            }
        };
        Signature {
            name: decl.name.name.clone(),
            kind: decl.kind,
            file,
            name_span: decl.name.span,
            params,
            output,
            poisoned: self.diagnostics.len() - errors_before > value_errors,
        }
    }

    /// A mode parameter `name: mode(a, b, c) = b`: a texture's, with
    /// distinct choices and a default among them. Returns the default's
    /// index.
    fn check_mode_param(
        &mut self,
        file: FileId,
        kind: FunctionKind,
        param: &ast::Param,
        choices: &[ast::Ident],
    ) -> Option<i64> {
        let name = &param.name.name;
        if kind == FunctionKind::Helper {
            self.error(
                file,
                param.ty.span,
                format!("helper parameter `{name}` cannot be a mode"),
            )
            .hint = Some(
                "only `texture` parameters are modes; pass the comparison's result as a `bool`"
                    .to_string(),
            );
            return None;
        }
        if choices.is_empty() {
            self.error(file, param.ty.span, format!("mode `{name}` has no choices"))
                .hint = Some(format!("list them: `{name}: mode(first, second) = first`"));
            return None;
        }
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for choice in choices {
            if let Some(&first) = seen.get(choice.name.as_str()) {
                self.error(
                    file,
                    choice.span,
                    format!("the choice `{}` is listed twice", choice.name),
                )
                .notes
                .push((file, first, "first listed here".to_string()));
                return None;
            }
            seen.insert(&choice.name, choice.span);
        }
        if param.range.is_some() {
            self.error(
                file,
                param.range.as_ref().map_or(param.span, |r| r.span),
                format!("mode `{name}` cannot have a range: its choices are its values"),
            );
            return None;
        }
        let listed = choices
            .iter()
            .map(|c| c.name.as_str())
            .collect::<Vec<_>>()
            .join(", ");
        let Some(default) = &param.default else {
            self.error(
                file,
                param.span,
                format!("texture parameter `{name}` needs a default value"),
            )
            .hint = Some(format!("write `= {}`, one of: {listed}", choices[0].name));
            return None;
        };
        let default_name = match &default.kind {
            ast::ExprKind::Name(n) => Some(n.as_str()),
            _ => None,
        };
        match default_name.and_then(|n| choices.iter().position(|c| c.name == n)) {
            Some(index) => Some(index as i64),
            None => {
                let diagnostic = self.error(
                    file,
                    default.span,
                    format!("the default of mode `{name}` is not one of its choices"),
                );
                diagnostic.label = Some("not a choice".to_string());
                diagnostic.hint = Some(format!("the choices are: {listed}"));
                None
            }
        }
    }

    /// A parameter default: a constant expression of the parameter's type.
    pub(super) fn check_default(
        &mut self,
        file: FileId,
        default: &ast::Expr,
        ty: Type,
    ) -> Option<ConstValue> {
        self.check_constant_value(file, default, ty, "a parameter default")
    }

    /// A value computed when the script is checked (a parameter default,
    /// a `const`): an expression of type `ty` that `const_eval` folds.
    pub(super) fn check_constant_value(
        &mut self,
        file: FileId,
        default: &ast::Expr,
        ty: Type,
        what: &str,
    ) -> Option<ConstValue> {
        let mut context = BodyContext::new(file, FunctionId(u32::MAX), Output::Single(ty), 0);
        let typed = self.check_expr(&mut context, default, Some(ty)).ok()?;
        let typed = self.coerce(file, typed, ty, false).ok()?;
        match const_eval(&typed) {
            Some(value) => Some(value),
            None => {
                self.error(file, default.span, format!("{what} must be a constant"))
                    .hint = Some(
                    "use literals, constants, arithmetic on them, or vec2/vec3/rgb of them"
                        .to_string(),
                );
                None
            }
        }
    }

    /// A parameter range `in low..high`: texture parameters of type `int` or
    /// `float` only (a control for it is a slider), with constant bounds of
    /// the parameter's type, `low < high`, and the default inside.
    fn check_range(
        &mut self,
        file: FileId,
        kind: FunctionKind,
        param: &ast::Param,
        range: &ast::ParamRange,
        ty: Type,
        default: Option<ConstValue>,
    ) -> Option<(ConstValue, ConstValue)> {
        if kind == FunctionKind::Helper {
            self.error(
                file,
                range.span,
                format!("helper parameter `{}` cannot have a range", param.name.name),
            )
            .hint = Some("only `texture` parameters have ranges".to_string());
            return None;
        }
        if !matches!(ty, Type::Int | Type::Float) {
            let diagnostic = self.error(
                file,
                range.span,
                format!(
                    "parameter `{}` of type `{ty}` cannot have a range",
                    param.name.name
                ),
            );
            diagnostic.label = Some("only `int` and `float` parameters have ranges".to_string());
            diagnostic.hint = Some(
                "a range bounds one number; clamp the components in the body instead".to_string(),
            );
            return None;
        }
        let low = self.check_default(file, &range.low, ty);
        let high = self.check_default(file, &range.high, ty);
        let (low, high) = (low?, high?);
        let as_f64 = |value: ConstValue| match value {
            ConstValue::Int(i) => i as f64,
            ConstValue::Float(x) => x,
            _ => f64::NAN,
        };
        if as_f64(low).partial_cmp(&as_f64(high)) != Some(std::cmp::Ordering::Less) {
            let diagnostic = self.error(
                file,
                range.span,
                format!("the range of `{}` is empty: {low}..{high}", param.name.name),
            );
            diagnostic.label = Some("the low end must be below the high end".to_string());
            return None;
        }
        if let Some(value) = default {
            let x = as_f64(value);
            if !(as_f64(low)..=as_f64(high)).contains(&x) {
                let span = param.default.as_ref().map_or(param.span, |d| d.span);
                let diagnostic = self.error(
                    file,
                    span,
                    format!(
                        "the default of `{}` ({value}) is outside its range {low}..{high}",
                        param.name.name
                    ),
                );
                diagnostic.label = Some("not in the range".to_string());
                diagnostic
                    .notes
                    .push((file, range.span, "the range is declared here".to_string()));
                return None;
            }
        }
        Some((low, high))
    }

    pub(super) fn check_function(&mut self, id: FunctionId) -> Option<Function> {
        let decl = self.declarations[id.0 as usize];
        let signature = &self.signatures[id.0 as usize];
        if signature.poisoned {
            return None;
        }
        let file = signature.file;
        let output = signature.output.clone();
        let params = signature.params.clone();
        let name = signature.name.clone();
        let kind = signature.kind;
        let mut context = BodyContext::new(file, id, output.clone(), params.len());
        for param in &params {
            let local = context.declare(&param.name, param.ty, false, param.span);
            if let Some(choices) = &param.choices {
                context.modes.insert(local, choices.clone());
            }
        }
        let expected = output.value_type();
        let body = self
            .check_block(&mut context, &decl.body, Some(expected))
            .ok()?;
        let body = self.finish_body(&context, body, expected, &name)?;
        Some(Function {
            id,
            name,
            kind,
            file,
            span: decl.body.span.to(decl.name.span),
            params,
            output,
            locals: context.locals,
            body,
        })
    }

    /// The body's value must have the declared type unless every path returns.
    pub(super) fn finish_body(
        &mut self,
        context: &BodyContext,
        mut body: Block,
        expected: Type,
        name: &str,
    ) -> Option<Block> {
        if block_diverges(&body) {
            return Some(body);
        }
        match body.tail.take() {
            Some(tail) => {
                let tail = self.coerce(context.file, *tail, expected, false).ok()?;
                body.ty = tail.ty;
                body.tail = Some(Box::new(tail));
                Some(body)
            }
            None => {
                let end = Span::new(body.span.end.saturating_sub(1), body.span.end);
                let diagnostic = self.error(
                    context.file,
                    end,
                    format!("`{name}` must return a value of type `{expected}`, but its body ends without one"),
                );
                diagnostic.label = Some("the body ends here without a value".to_string());
                diagnostic.hint = Some(
                    "end the body with an expression (no `;` after it), or `return` a value"
                        .to_string(),
                );
                None
            }
        }
    }
}
