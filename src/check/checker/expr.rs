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
                    (ExprKind::Local(local), context.locals[local.0 as usize].ty)
                } else if let Some((value, ty)) = self.named_constant(name) {
                    (ExprKind::Const(value), ty)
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
            ast::ExprKind::Array(items) => return self.array(context, items, span),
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

    pub(super) fn array(
        &mut self,
        context: &mut BodyContext,
        items: &[ast::Expr],
        span: Span,
    ) -> Checked<Expr> {
        let file = context.file;
        let mut values = Vec::with_capacity(items.len());
        let mut element: Option<ArrayElement> = None;
        for item in items {
            let typed = self.check_expr(context, item, None)?;
            let Some(value) = const_eval(&typed) else {
                self.error(
                    file,
                    item.span,
                    "array elements (spline knots) must be constants",
                )
                .hint = Some("use literals, or rgb/vec3 of literals".to_string());
                return Err(Reported);
            };
            let (kind, value) = match value {
                ConstValue::Int(i) => (ArrayElement::Float, ConstValue::Float(i as f64)),
                ConstValue::Float(_) => (ArrayElement::Float, value),
                ConstValue::Color(_) => (ArrayElement::Color, value),
                other => {
                    self.error(
                        file,
                        item.span,
                        format!(
                            "array elements must be `float` or `color`, found `{}`",
                            other.ty()
                        ),
                    );
                    return Err(Reported);
                }
            };
            match element {
                Some(existing) if existing != kind => {
                    self.error(
                        file,
                        item.span,
                        "array elements must all be floats or all colours",
                    );
                    return Err(Reported);
                }
                _ => element = Some(kind),
            }
            values.push(value);
        }
        let Some(element) = element else {
            self.error(file, span, "an empty array has no knots");
            return Err(Reported);
        };
        let ty = Type::Array(element, values.len() as u32);
        Ok(Expr {
            kind: ExprKind::Array(values),
            ty,
            span,
        })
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
                "a record literal is only the result of a texture with named outputs",
            )
            .hint = Some("declare the texture as `-> { name: type, ... }`".to_string());
            return Err(Reported);
        };
        if expected != Some(Type::Record) {
            self.error(
                file,
                span,
                "a record literal can only be the texture's result",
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
                self.error(
                    file,
                    name.span,
                    format!("the texture has no output `{}`", name.name),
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
