//! Expressions: literals, names, operators, swizzles, arrays, records,
//! `if`, and the implicit conversions (`coerce`).

use crate::builtins;
use crate::check::typed::*;
use crate::syntax::ast;
use crate::types::{ArrayElement, ConstValue, Type};

use super::Checker;
use super::const_eval::const_eval;
use super::scope::{BodyContext, Checked, Reported};
use super::stmt::block_diverges;
use super::suggest::{closest_name, conversion_hint};

fn convert_binary_op(op: ast::BinaryOp) -> BinaryOp {
    match op {
        ast::BinaryOp::Add => BinaryOp::Add,
        ast::BinaryOp::Sub => BinaryOp::Sub,
        ast::BinaryOp::Mul => BinaryOp::Mul,
        ast::BinaryOp::Div => BinaryOp::Div,
        ast::BinaryOp::Rem => BinaryOp::Rem,
        ast::BinaryOp::Eq => BinaryOp::Eq,
        ast::BinaryOp::Ne => BinaryOp::Ne,
        ast::BinaryOp::Lt => BinaryOp::Lt,
        ast::BinaryOp::Le => BinaryOp::Le,
        ast::BinaryOp::Gt => BinaryOp::Gt,
        ast::BinaryOp::Ge => BinaryOp::Ge,
        ast::BinaryOp::And => BinaryOp::And,
        ast::BinaryOp::Or => BinaryOp::Or,
        ast::BinaryOp::BitAnd => BinaryOp::BitAnd,
        ast::BinaryOp::BitOr => BinaryOp::BitOr,
        ast::BinaryOp::BitXor => BinaryOp::BitXor,
        ast::BinaryOp::Shl => BinaryOp::Shl,
        ast::BinaryOp::Shr => BinaryOp::Shr,
    }
}

impl<'a> Checker<'a> {
    /// Convert `expr` to `target` if allowed (int→float; broadcast when
    /// `allow_broadcast`), else report "expected X, found Y".
    pub(super) fn coerce(
        &mut self,
        file: FileId,
        expr: Expr,
        target: Type,
        allow_broadcast: bool,
    ) -> Checked<Expr> {
        if expr.ty == target {
            return Ok(expr);
        }
        let span = expr.span;
        match (expr.ty, target) {
            (Type::Int, Type::Float) => Ok(Expr {
                kind: ExprKind::Convert(Conversion::IntToFloat, Box::new(expr)),
                ty: Type::Float,
                span,
            }),
            (Type::Float, t) if allow_broadcast && t.is_vector_like() => Ok(Expr {
                kind: ExprKind::Convert(Conversion::Broadcast, Box::new(expr)),
                ty: t,
                span,
            }),
            (Type::Int, t) if allow_broadcast && t.is_vector_like() => {
                let float = self.coerce(file, expr, Type::Float, false)?;
                self.coerce(file, float, t, true)
            }
            (found, expected) => {
                let message = format!("expected `{expected}`, found `{found}`");
                let diagnostic = self.error(file, span, message);
                diagnostic.label = Some(format!("this is `{found}`"));
                diagnostic.hint = conversion_hint(expected, found);
                Err(Reported)
            }
        }
    }

    pub(super) fn check_expr(
        &mut self,
        context: &mut BodyContext,
        expr: &ast::Expr,
        expected: Option<Type>,
    ) -> Checked<Expr> {
        let file = context.file;
        let span = expr.span;
        let (kind, ty) = match &expr.kind {
            ast::ExprKind::Float(x) => (ExprKind::Const(ConstValue::Float(*x)), Type::Float),
            ast::ExprKind::Int(i) => {
                // `int` is 32-bit: a wider literal would wrap silently
                // (`-2147483648` is read whole, below).
                if *i > i64::from(i32::MAX) {
                    self.error(
                        file,
                        span,
                        format!("the integer {i} does not fit a 32-bit `int`"),
                    )
                    .hint = Some(format!(
                        "`int` holds {} ..= {}; write a float (`{i}.0`) for larger values",
                        i32::MIN,
                        i32::MAX
                    ));
                    return Err(Reported);
                }
                (ExprKind::Const(ConstValue::Int(*i)), Type::Int)
            }
            ast::ExprKind::Bool(b) => (ExprKind::Const(ConstValue::Bool(*b)), Type::Bool),
            ast::ExprKind::Color(c) => (ExprKind::Const(ConstValue::Color(*c)), Type::Color),
            ast::ExprKind::Name(name) => {
                if let Some(local) = context.lookup(name) {
                    if context.poisoned.contains(&local) {
                        return Err(Reported);
                    }
                    let ty = context.locals[local.0 as usize].ty;
                    if let Some(choices) = context.modes.get(&local) {
                        let diagnostic = self.error(
                            file,
                            span,
                            format!(
                                "the mode `{name}` can only be compared with one of its choices"
                            ),
                        );
                        diagnostic.label = Some("a mode, not a number".to_string());
                        diagnostic.hint = Some(format!(
                            "write `{name} == {}` (or `!=`); the choices are: {}",
                            choices[0],
                            choices.join(", ")
                        ));
                        return Err(Reported);
                    }
                    match context.array_locals.get(&local) {
                        Some(values) => (ExprKind::Array(values.clone()), ty),
                        None => (ExprKind::Local(local), ty),
                    }
                } else if let Some((value, ty)) = self.named_constant(name) {
                    (value, ty)
                } else if let Some(global) = Global::from_name(name) {
                    (ExprKind::Global(global), global.ty())
                } else {
                    if self.function_names.contains_key(name)
                        || builtins::overloads(name).next().is_some()
                    {
                        self.error(
                            file,
                            span,
                            format!("`{name}` is a function; call it with `{name}(...)`"),
                        );
                    } else {
                        self.unknown_name(context, name, span);
                    }
                    return Err(Reported);
                }
            }
            ast::ExprKind::Paren(inner) => return self.check_expr(context, inner, expected),
            ast::ExprKind::Unary(ast::UnaryOp::Neg, operand) if matches!(operand.kind, ast::ExprKind::Int(i) if i == 1 << 31) =>
            {
                // i32::MIN: its magnitude alone does not fit.
                (ExprKind::Const(ConstValue::Int(-(1 << 31))), Type::Int)
            }
            ast::ExprKind::Unary(op, operand) => {
                let operand = self.check_expr(context, operand, None)?;
                match op {
                    ast::UnaryOp::Neg if operand.ty.is_numeric() => {
                        let ty = operand.ty;
                        (ExprKind::Unary(UnaryOp::Neg, Box::new(operand)), ty)
                    }
                    ast::UnaryOp::Not if operand.ty == Type::Bool => {
                        (ExprKind::Unary(UnaryOp::Not, Box::new(operand)), Type::Bool)
                    }
                    ast::UnaryOp::BitNot if operand.ty == Type::Int => (
                        ExprKind::Unary(UnaryOp::BitNot, Box::new(operand)),
                        Type::Int,
                    ),
                    _ => {
                        let (symbol, wants) = match op {
                            ast::UnaryOp::Neg => ("-", "a number or vector"),
                            ast::UnaryOp::Not => ("!", "`bool`"),
                            ast::UnaryOp::BitNot => ("~", "`int`"),
                        };
                        let hint = match (op, operand.ty) {
                            (ast::UnaryOp::Not, Type::Int) => {
                                Some("the bitwise complement of an `int` is `~x`".to_string())
                            }
                            (ast::UnaryOp::BitNot, Type::Bool) => {
                                Some("the logical not of a `bool` is `!x`".to_string())
                            }
                            (ast::UnaryOp::BitNot, Type::Float) => Some(
                                "bit operators work on `int` only; convert with `int(x)` first"
                                    .to_string(),
                            ),
                            _ => None,
                        };
                        self.error(
                            file,
                            operand.span,
                            format!("`{symbol}` needs {wants}, found `{}`", operand.ty),
                        )
                        .hint = hint;
                        return Err(Reported);
                    }
                }
            }
            ast::ExprKind::Binary(op @ (ast::BinaryOp::Eq | ast::BinaryOp::Ne), a, b)
                if self.mode_operand(context, a).is_some()
                    || self.mode_operand(context, b).is_some() =>
            {
                return self.mode_comparison(context, *op, a, b, span);
            }
            ast::ExprKind::Binary(op, a, b) => {
                let a = self.check_expr(context, a, None);
                let b = self.check_expr(context, b, None);
                let (a, b) = (a?, b?);
                return self.binary(file, *op, a, b, span);
            }
            ast::ExprKind::Field { base, field } => {
                let base = self.check_expr(context, base, None)?;
                return self.swizzle(file, base, field, span);
            }
            ast::ExprKind::Call { callee, args } => {
                return self.call(context, callee, args, span);
            }
            ast::ExprKind::Array(items) => return self.array(context, items, expected, span),
            ast::ExprKind::Index { base, index } => {
                return self.index(context, base, index, span);
            }
            ast::ExprKind::Record(fields) => return self.record(context, fields, expected, span),
            ast::ExprKind::If {
                cond,
                then_branch,
                else_branch,
            } => {
                return self.if_expr(
                    context,
                    cond,
                    then_branch,
                    else_branch.as_deref(),
                    expected,
                    span,
                );
            }
            ast::ExprKind::Block(block) => {
                let block = self.check_block(context, block, expected)?;
                let ty = block.ty;
                (ExprKind::Block(Box::new(block)), ty)
            }
            ast::ExprKind::Error => return Err(Reported),
        };
        Ok(Expr { kind, ty, span })
    }

    pub(super) fn binary(
        &mut self,
        file: FileId,
        op: ast::BinaryOp,
        a: Expr,
        b: Expr,
        span: Span,
    ) -> Checked<Expr> {
        use ast::BinaryOp as B;
        let typed_op = convert_binary_op(op);
        let mismatch = |checker: &mut Self, a: &Expr, b: &Expr, hint: Option<String>| {
            let diagnostic = checker.error(
                file,
                span,
                format!("`{}` cannot combine `{}` and `{}`", op.symbol(), a.ty, b.ty),
            );
            diagnostic.label = Some(format!("`{}` {} `{}`", a.ty, op.symbol(), b.ty));
            diagnostic.hint = hint;
            Err(Reported)
        };
        match op {
            B::And | B::Or => {
                if a.ty != Type::Bool || b.ty != Type::Bool {
                    return mismatch(
                        self,
                        &a,
                        &b,
                        Some(format!("`{}` needs `bool` on both sides", op.symbol())),
                    );
                }
                Ok(Expr {
                    kind: ExprKind::Binary(typed_op, Box::new(a), Box::new(b)),
                    ty: Type::Bool,
                    span,
                })
            }
            B::Eq | B::Ne | B::Lt | B::Le | B::Gt | B::Ge => {
                let ordered = !matches!(op, B::Eq | B::Ne);
                let operand_ty = match (a.ty, b.ty) {
                    (Type::Bool, Type::Bool) if !ordered => Type::Bool,
                    (Type::Int, Type::Int) => Type::Int,
                    (Type::Int | Type::Float, Type::Int | Type::Float) => Type::Float,
                    _ => {
                        let hint = if a.ty.is_vector_like() || b.ty.is_vector_like() {
                            Some("compare components (`.x`) or lengths (`length(v)`)".to_string())
                        } else {
                            None
                        };
                        return mismatch(self, &a, &b, hint);
                    }
                };
                let a = self.coerce(file, a, operand_ty, false)?;
                let b = self.coerce(file, b, operand_ty, false)?;
                Ok(Expr {
                    kind: ExprKind::Binary(typed_op, Box::new(a), Box::new(b)),
                    ty: Type::Bool,
                    span,
                })
            }
            B::BitAnd | B::BitOr | B::BitXor | B::Shl | B::Shr => {
                if a.ty != Type::Int || b.ty != Type::Int {
                    let both_bool = a.ty == Type::Bool && b.ty == Type::Bool;
                    let hint = match op {
                        B::BitAnd if both_bool => "the logical and of two `bool`s is `&&`",
                        B::BitOr if both_bool => "the logical or of two `bool`s is `||`",
                        B::BitXor if both_bool => "the logical xor of two `bool`s is `a != b`",
                        B::Shl => {
                            "bit operators work on `int` only; convert a float with `int(x)` \
                             (truncates), or scale it by a power of two with `x * pow(2.0, n)`"
                        }
                        B::Shr => {
                            "bit operators work on `int` only; convert a float with `int(x)` \
                             (truncates), or scale it by a power of two with `x / pow(2.0, n)`"
                        }
                        _ => {
                            "bit operators work on `int` only; convert a float with `int(x)` \
                             (truncates)"
                        }
                    };
                    return mismatch(self, &a, &b, Some(hint.to_string()));
                }
                Ok(Expr {
                    kind: ExprKind::Binary(typed_op, Box::new(a), Box::new(b)),
                    ty: Type::Int,
                    span,
                })
            }
            B::Rem => {
                if a.ty != Type::Int || b.ty != Type::Int {
                    return mismatch(
                        self,
                        &a,
                        &b,
                        Some(
                            "`%` is for `int`; for floats and vectors use `fmod(x, y)` (truncated, the sign of x, as C's `%` and `fmod`) or `mod(x, y)` (floored, the sign of y, as GLSL's `mod`)".to_string(),
                        ),
                    );
                }
                Ok(Expr {
                    kind: ExprKind::Binary(typed_op, Box::new(a), Box::new(b)),
                    ty: Type::Int,
                    span,
                })
            }
            B::Add | B::Sub | B::Mul | B::Div => {
                let result_ty = match (a.ty, b.ty) {
                    (x, y) if x == y && x.is_numeric() => x,
                    (Type::Int, Type::Float) | (Type::Float, Type::Int) => Type::Float,
                    (Type::Int | Type::Float, v) if v.is_vector_like() => v,
                    (v, Type::Int | Type::Float) if v.is_vector_like() => v,
                    (Type::Vec3, Type::Color) | (Type::Color, Type::Vec3) => {
                        return mismatch(self, &a, &b, Some("`color` and `vec3` do not mix implicitly; convert with `rgb(v)` or `vec3(c)`".to_string()));
                    }
                    _ => return mismatch(self, &a, &b, None),
                };
                let a = self.coerce(file, a, result_ty, true)?;
                let b = self.coerce(file, b, result_ty, true)?;
                Ok(Expr {
                    kind: ExprKind::Binary(typed_op, Box::new(a), Box::new(b)),
                    ty: result_ty,
                    span,
                })
            }
        }
    }

    pub(super) fn swizzle(
        &mut self,
        file: FileId,
        base: Expr,
        field: &ast::Ident,
        span: Span,
    ) -> Checked<Expr> {
        let Some(n_components) = base
            .ty
            .float_components()
            .filter(|_| base.ty.is_vector_like())
        else {
            self.error(
                file,
                field.span,
                format!(
                    "`{}` has no components; `.{}` needs a vec2, vec3 or color",
                    base.ty, field.name
                ),
            );
            return Err(Reported);
        };
        let letters: Vec<char> = field.name.chars().collect();
        let index_of = |c: char| match c {
            'x' | 'r' => Some(0u8),
            'y' | 'g' => Some(1u8),
            'z' | 'b' => Some(2u8),
            _ => None,
        };
        let uses_xyz = letters.iter().all(|c| "xyz".contains(*c));
        let uses_rgb = letters.iter().all(|c| "rgb".contains(*c));
        let components: Option<Vec<u8>> = letters.iter().map(|c| index_of(*c)).collect();
        let valid_letters = (uses_xyz || uses_rgb) && (1..=3).contains(&letters.len());
        let components = match components {
            Some(components) if valid_letters => components,
            _ => {
                let diagnostic = self.error(
                    file,
                    field.span,
                    format!("`.{}` is not a swizzle", field.name),
                );
                diagnostic.hint = Some(
                    "a swizzle is 1 to 3 letters from `xyz` or from `rgb`, e.g. `.x`, `.xz`, `.rgb`".to_string(),
                );
                return Err(Reported);
            }
        };
        if let Some(&too_far) = components.iter().find(|&&c| usize::from(c) >= n_components) {
            let letter = letters[components.iter().position(|&c| c == too_far).unwrap_or(0)];
            self.error(
                file,
                field.span,
                format!(
                    "`{}` has {n_components} components; `.{letter}` is out of range",
                    base.ty
                ),
            );
            return Err(Reported);
        }
        let ty = match components.len() {
            1 => Type::Float,
            2 => Type::Vec2,
            _ if base.ty == Type::Color => Type::Color,
            _ => Type::Vec3,
        };
        Ok(Expr {
            kind: ExprKind::Swizzle {
                base: Box::new(base),
                components,
            },
            ty,
            span,
        })
    }

    /// `[a, b, ...]`: constant elements of one type. Integer literals are
    /// floats (spline knots) unless an `[int; N]` is expected.
    pub(super) fn array(
        &mut self,
        context: &mut BodyContext,
        items: &[ast::Expr],
        expected: Option<Type>,
        span: Span,
    ) -> Checked<Expr> {
        let file = context.file;
        let wanted = match expected {
            Some(Type::Array(element, _)) => Some(element),
            _ => None,
        };
        if items.len() as i64 > super::items::MAX_ARRAY_LENGTH {
            self.error(
                file,
                span,
                format!(
                    "an array has at most {} elements, this one {}",
                    super::items::MAX_ARRAY_LENGTH,
                    items.len()
                ),
            );
            return Err(Reported);
        }
        let mut values = Vec::with_capacity(items.len());
        let mut element: Option<ArrayElement> = wanted;
        let mut failed = false;
        for item in items {
            let Ok(typed) = self.check_expr(context, item, wanted.map(ArrayElement::ty)) else {
                failed = true;
                continue;
            };
            let Some(value) = const_eval(&typed) else {
                self.error(file, item.span, "array elements must be constants")
                    .hint = Some(
                    "use literals, constants, arithmetic on them, or vec2/vec3/rgb of them"
                        .to_string(),
                );
                failed = true;
                continue;
            };
            let value = match (value, element.unwrap_or(ArrayElement::Float)) {
                (ConstValue::Int(i), ArrayElement::Float) => ConstValue::Float(i as f64),
                (value, _) => value,
            };
            let Some(kind) = ArrayElement::of(value.ty()) else {
                self.error(
                    file,
                    item.span,
                    format!("an array cannot hold `{}`s", value.ty()),
                )
                .hint = Some("store `int`s 0 and 1 and compare with `== 1`".to_string());
                failed = true;
                continue;
            };
            match element {
                Some(existing) if existing != kind => {
                    let diagnostic = self.error(
                        file,
                        item.span,
                        format!(
                            "array elements must all be `{}`, found `{}`",
                            existing.ty(),
                            kind.ty()
                        ),
                    );
                    diagnostic.label = Some(format!("this is `{}`", kind.ty()));
                    diagnostic.hint = conversion_hint(existing.ty(), kind.ty());
                    failed = true;
                    continue;
                }
                _ => element = Some(kind),
            }
            values.push(value);
        }
        if failed {
            return Err(Reported);
        }
        let (Some(element), false) = (element, values.is_empty()) else {
            self.error(file, span, "an array needs at least one element");
            return Err(Reported);
        };
        let ty = Type::Array(element, values.len() as u32);
        Ok(Expr {
            kind: ExprKind::Array(values.into()),
            ty,
            span,
        })
    }

    /// `base[index]`: `base` a constant array, `index` an `int`. A literal
    /// index outside the array is an error; a computed one is clamped.
    pub(super) fn index(
        &mut self,
        context: &mut BodyContext,
        base: &ast::Expr,
        index: &ast::Expr,
        span: Span,
    ) -> Checked<Expr> {
        let file = context.file;
        let base = self.check_expr(context, base, None);
        let index = self.check_expr(context, index, Some(Type::Int));
        let base = base?;
        let (table, element) = match (base.kind, base.ty) {
            (ExprKind::Array(table), Type::Array(element, _)) => (table, element),
            (_, ty) => {
                let diagnostic = self.error(
                    file,
                    base.span,
                    format!("`{ty}` cannot be indexed: only constant arrays can"),
                );
                diagnostic.label = Some(format!("this is `{ty}`"));
                diagnostic.hint = Some(if ty.is_vector_like() {
                    "write a component, `.x`, `.y` or `.z` (`v[0]` is `v.x`, `c[0]` is `c.r`)"
                        .to_string()
                } else {
                    "declare a table with `const NAME: [T; N] = [...];` and index that".to_string()
                });
                return Err(Reported);
            }
        };
        let index = index?;
        if index.ty != Type::Int {
            let diagnostic = self.error(
                file,
                index.span,
                format!("an array index is an `int`, found `{}`", index.ty),
            );
            diagnostic.label = Some(format!("this is `{}`", index.ty));
            diagnostic.hint = Some(
                "convert with `int(x)` (truncates) or `int(floor(x))` (rounds down)".to_string(),
            );
            return Err(Reported);
        }
        if let Some(ConstValue::Int(i)) = const_eval(&index) {
            if !(0..table.len() as i64).contains(&i) {
                let diagnostic = self.error(
                    file,
                    index.span,
                    format!(
                        "index {i} is out of range for `{}` (0 to {})",
                        base.ty,
                        table.len() - 1
                    ),
                );
                diagnostic.label = Some("out of range".to_string());
                diagnostic.hint = Some(
                    "a computed index is clamped into the array; a constant one must be inside it"
                        .to_string(),
                );
                return Err(Reported);
            }
        }
        Ok(Expr {
            kind: ExprKind::Index {
                table,
                index: Box::new(index),
            },
            ty: element.ty(),
            span,
        })
    }

    /// The choices of `expr` when it names a mode parameter.
    pub(super) fn mode_operand(&self, context: &BodyContext, expr: &ast::Expr) -> Option<LocalId> {
        let ast::ExprKind::Name(name) = &expr.kind else {
            return None;
        };
        context
            .lookup(name)
            .filter(|local| context.modes.contains_key(local))
    }

    /// `mode == choice` (either order, or `!=`): the mode's int against the
    /// choice's index. A name that is not a choice is an error listing them.
    fn mode_comparison(
        &mut self,
        context: &mut BodyContext,
        op: ast::BinaryOp,
        a: &ast::Expr,
        b: &ast::Expr,
        span: Span,
    ) -> Checked<Expr> {
        let file = context.file;
        let (mode, other) = match self.mode_operand(context, a) {
            Some(mode) => (mode, b),
            None => (self.mode_operand(context, b).ok_or(Reported)?, a),
        };
        let choices = context.modes[&mode].clone();
        let mode_name = context.locals[mode.0 as usize].name.clone();
        let listed = choices.join(", ");
        let choice = match &other.kind {
            ast::ExprKind::Name(name) => choices.iter().position(|c| c == name),
            _ => None,
        };
        let Some(choice) = choice else {
            let message = match &other.kind {
                ast::ExprKind::Name(name) => {
                    format!("`{name}` is not a choice of the mode `{mode_name}`")
                }
                _ => format!("the mode `{mode_name}` can only be compared with one of its choices"),
            };
            let suggestion = match &other.kind {
                ast::ExprKind::Name(name) => closest_name(name, choices.iter().map(String::as_str)),
                _ => None,
            };
            let diagnostic = self.error(file, other.span, message);
            diagnostic.label = Some("not a choice".to_string());
            diagnostic.hint = Some(match suggestion {
                Some(s) => format!("did you mean `{s}`? The choices are: {listed}"),
                None => format!("the choices are: {listed}"),
            });
            return Err(Reported);
        };
        let local = Expr {
            kind: ExprKind::Local(mode),
            ty: Type::Int,
            span: if std::ptr::eq(other, b) {
                a.span
            } else {
                b.span
            },
        };
        let value = Expr {
            kind: ExprKind::Const(ConstValue::Int(choice as i64)),
            ty: Type::Int,
            span: other.span,
        };
        self.binary(file, op, local, value, span)
    }

    pub(super) fn record(
        &mut self,
        context: &mut BodyContext,
        fields: &[(ast::Ident, ast::Expr)],
        expected: Option<Type>,
        span: Span,
    ) -> Checked<Expr> {
        let file = context.file;
        let Output::Record(outputs) = context.output.clone() else {
            self.error(
                file,
                span,
                "a record literal is only the result of a function with named outputs",
            )
            .hint = Some("declare the result as `-> { name: type, ... }`".to_string());
            return Err(Reported);
        };
        if expected != Some(Type::Record) {
            self.error(
                file,
                span,
                "a record literal can only be the function's result",
            )
            .hint = Some("put it last in the body, or after `return`".to_string());
            return Err(Reported);
        }
        let mut given: Vec<Option<Expr>> = vec![None; outputs.len()];
        let mut failed = false;
        for (name, value) in fields {
            let Some(index) = outputs.iter().position(|o| o.name == name.name) else {
                let suggestion = closest_name(&name.name, outputs.iter().map(|o| o.name.as_str()));
                let declared: Vec<&str> = outputs.iter().map(|o| o.name.as_str()).collect();
                let what = match self.signatures.get(context.function.0 as usize) {
                    Some(s) if s.kind == FunctionKind::Helper => "function",
                    _ => "texture",
                };
                self.error(
                    file,
                    name.span,
                    format!("the {what} has no output `{}`", name.name),
                )
                .hint = Some(match suggestion {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => format!("the outputs are: {}", declared.join(", ")),
                });
                failed = true;
                continue;
            };
            if given[index].is_some() {
                self.error(
                    file,
                    name.span,
                    format!("output `{}` is given twice", name.name),
                );
                failed = true;
                continue;
            }
            let target = outputs[index].ty;
            match self
                .check_expr(context, value, Some(target))
                .and_then(|v| self.coerce(file, v, target, false))
            {
                Ok(v) => given[index] = Some(v),
                Err(Reported) => failed = true,
            }
        }
        if failed {
            return Err(Reported);
        }
        let missing: Vec<&str> = outputs
            .iter()
            .zip(&given)
            .filter(|(_, g)| g.is_none())
            .map(|(o, _)| o.name.as_str())
            .collect();
        if !missing.is_empty() {
            self.error(
                file,
                span,
                format!(
                    "missing output{} `{}`",
                    if missing.len() > 1 { "s" } else { "" },
                    missing.join("`, `")
                ),
            );
            return Err(Reported);
        }
        Ok(Expr {
            kind: ExprKind::Record(given.into_iter().flatten().collect()),
            ty: Type::Record,
            span,
        })
    }

    pub(super) fn if_expr(
        &mut self,
        context: &mut BodyContext,
        cond: &ast::Expr,
        then_branch: &ast::Block,
        else_branch: Option<&ast::Expr>,
        expected: Option<Type>,
        span: Span,
    ) -> Checked<Expr> {
        let file = context.file;
        let cond = self
            .check_expr(context, cond, Some(Type::Bool))
            .and_then(|c| {
                if c.ty == Type::Bool {
                    Ok(c)
                } else {
                    let diagnostic = self.error(
                        file,
                        c.span,
                        format!("the condition must be `bool`, found `{}`", c.ty),
                    );
                    diagnostic.hint = conversion_hint(Type::Bool, c.ty);
                    Err(Reported)
                }
            });
        let then_block = self.check_block(context, then_branch, expected);
        let Some(else_expr) = else_branch else {
            let (cond, then_block) = (cond?, then_block?);
            if let Some(want) = expected.filter(|t| *t != Type::Unit) {
                if !block_diverges(&then_block) {
                    self.error(
                        file,
                        span,
                        format!(
                            "`if` without `else` has no value, but a `{want}` is expected here"
                        ),
                    )
                    .hint = Some("add an `else` branch".to_string());
                    return Err(Reported);
                }
            }
            return Ok(Expr {
                kind: ExprKind::If {
                    cond: Box::new(cond),
                    then_branch: Box::new(then_block),
                    else_branch: None,
                },
                ty: Type::Unit,
                span,
            });
        };
        let else_block = match &else_expr.kind {
            ast::ExprKind::Block(block) => self.check_block(context, block, expected),
            _ => self
                .check_expr(context, else_expr, expected)
                .map(|e| Block {
                    ty: e.ty,
                    span: e.span,
                    stmts: Vec::new(),
                    tail: Some(Box::new(e)),
                }),
        };
        let (cond, mut then_block, mut else_block) = (cond?, then_block?, else_block?);
        let then_diverges = block_diverges(&then_block);
        let else_diverges = block_diverges(&else_block);
        let ty = if then_diverges {
            else_block.ty
        } else if else_diverges || then_block.ty == else_block.ty {
            then_block.ty
        } else {
            match (then_block.ty, else_block.ty) {
                (Type::Int, Type::Float) | (Type::Float, Type::Int) => Type::Float,
                (a, b) => {
                    let diagnostic = self.error(
                        file,
                        span,
                        format!("the branches of `if` have different types: `{a}` and `{b}`"),
                    );
                    diagnostic.hint = conversion_hint(a, b);
                    return Err(Reported);
                }
            }
        };
        for block in [&mut then_block, &mut else_block] {
            if block.ty != ty && !block_diverges(block) {
                if let Some(tail) = block.tail.take() {
                    let converted = self.coerce(file, *tail, ty, false)?;
                    block.ty = converted.ty;
                    block.tail = Some(Box::new(converted));
                }
            }
        }
        Ok(Expr {
            kind: ExprKind::If {
                cond: Box::new(cond),
                then_branch: Box::new(then_block),
                else_branch: Some(Box::new(else_block)),
            },
            ty,
            span,
        })
    }
}
