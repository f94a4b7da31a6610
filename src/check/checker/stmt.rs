//! Blocks and statements: scopes, `let`, assignment, `for`, `return`, and
//! whether a block diverges (every path returns).

use crate::check::size::MAX_LOOP_TRIPS;
use crate::check::typed::*;
use crate::syntax::ast;
use crate::types::{ConstValue, Type};
use std::collections::HashMap;

use super::Checker;
use super::const_eval::const_eval;
use super::scope::{BodyContext, Checked, Reported};
use super::suggest::closest_name;

/// Does control never reach the end of this block (every path returns)?
pub(super) fn block_diverges(block: &Block) -> bool {
    block.stmts.iter().any(|stmt| match &stmt.kind {
        StmtKind::Return(_) => true,
        StmtKind::Expr(e)
        | StmtKind::Let { value: e, .. }
        | StmtKind::LetRecord { value: e, .. }
        | StmtKind::Assign { value: e, .. } => expr_diverges(e),
        // A branch that leaves its loop has no value either, but `if` as
        // a value needs one from each branch that reaches its end.
        StmtKind::For { .. } | StmtKind::Break | StmtKind::Continue => false,
    }) || block.tail.as_deref().is_some_and(expr_diverges)
}

fn expr_diverges(expr: &Expr) -> bool {
    match &expr.kind {
        ExprKind::If {
            then_branch,
            else_branch: Some(else_branch),
            ..
        } => block_diverges(then_branch) && block_diverges(else_branch),
        ExprKind::Block(block) => block_diverges(block),
        _ => false,
    }
}

impl<'a> Checker<'a> {
    pub(super) fn check_block(
        &mut self,
        context: &mut BodyContext,
        block: &ast::Block,
        expected: Option<Type>,
    ) -> Checked<Block> {
        context.scopes.push(HashMap::new());
        let result = self.check_block_inner(context, block, expected);
        context.scopes.pop();
        result
    }

    pub(super) fn check_block_inner(
        &mut self,
        context: &mut BodyContext,
        block: &ast::Block,
        expected: Option<Type>,
    ) -> Checked<Block> {
        let mut stmts = Vec::with_capacity(block.stmts.len());
        let mut failed = false;
        for stmt in &block.stmts {
            match self.check_stmt(context, stmt) {
                Ok(Some(stmt)) => stmts.push(stmt),
                Ok(None) => {}
                Err(Reported) => failed = true,
            }
        }
        let tail = match &block.tail {
            Some(tail) => match self.check_expr(context, tail, expected) {
                Ok(tail) => Some(Box::new(tail)),
                Err(Reported) => return Err(Reported),
            },
            None => None,
        };
        if failed {
            return Err(Reported);
        }
        let ty = tail.as_ref().map_or(Type::Unit, |t| t.ty);
        Ok(Block {
            stmts,
            tail,
            ty,
            span: block.span,
        })
    }

    pub(super) fn check_stmt(
        &mut self,
        context: &mut BodyContext,
        stmt: &ast::Stmt,
    ) -> Checked<Option<Stmt>> {
        let file = context.file;
        let kind = match &stmt.kind {
            ast::StmtKind::Let {
                mutable,
                name,
                ty,
                value,
            } => self.check_let(context, *mutable, name, ty.as_ref(), value)?,
            ast::StmtKind::LetRecord { fields, value } => {
                self.check_let_record(context, fields, value)?
            }
            ast::StmtKind::Assign { target, op, value } => {
                self.check_assign(context, target, *op, value, stmt.span)?
            }
            ast::StmtKind::For {
                var,
                start,
                end,
                body,
            } => {
                // A bad bound does not hide the errors in the body.
                let start = self.check_loop_bound(context, start);
                let end = self.check_loop_bound(context, end);
                if let (Ok(start), Ok(end)) = (&start, &end) {
                    self.check_constant_trips(context, start, end, stmt.span);
                }
                context.scopes.push(HashMap::new());
                let var_id = context.declare(&var.name, Type::Int, false, var.span);
                context.loop_depth += 1;
                let body = self.check_block(context, body, None);
                context.loop_depth -= 1;
                context.scopes.pop();
                StmtKind::For {
                    var: var_id,
                    start: start?,
                    end: end?,
                    body: body?,
                }
            }
            ast::StmtKind::Return(value) => {
                let expected = context.output.value_type();
                let Some(value) = value else {
                    self.error(
                        file,
                        stmt.span,
                        format!("`return` needs a value of type `{expected}`"),
                    );
                    return Err(Reported);
                };
                let value = self.check_expr(context, value, Some(expected))?;
                StmtKind::Return(self.coerce(file, value, expected, false)?)
            }
            ast::StmtKind::Break | ast::StmtKind::Continue => {
                let (word, kind) = match stmt.kind {
                    ast::StmtKind::Break => ("break", StmtKind::Break),
                    _ => ("continue", StmtKind::Continue),
                };
                if context.loop_depth == 0 {
                    self.error(file, stmt.span, format!("`{word}` outside a loop"))
                        .hint = Some(format!(
                        "`{word}` works only inside the body of a `for` loop of the same \
                         function; to leave a function early, write `return value;`"
                    ));
                    return Err(Reported);
                }
                kind
            }
            ast::StmtKind::Expr(expr) => StmtKind::Expr(self.check_expr(context, expr, None)?),
            ast::StmtKind::Error => return Ok(None),
        };
        Ok(Some(Stmt {
            kind,
            span: stmt.span,
        }))
    }

    /// `let [mut] name [: type] = value;`. A failed `let` still declares
    /// its name (poisoned), so later uses are not reported again.
    fn check_let(
        &mut self,
        context: &mut BodyContext,
        mutable: bool,
        name: &ast::Ident,
        ty: Option<&ast::TypeExpr>,
        value: &ast::Expr,
    ) -> Checked<StmtKind> {
        let file = context.file;
        let annotated = match ty {
            Some(ty) => match self.resolve_type(file, ty) {
                Some(t) => Some(t),
                None => {
                    let id = context.declare(&name.name, Type::Unit, mutable, name.span);
                    context.poisoned.insert(id);
                    return Err(Reported);
                }
            },
            None => None,
        };
        let checked =
            self.check_expr(context, value, annotated)
                .and_then(|value| match annotated {
                    Some(target) => self.coerce(file, value, target, false),
                    None => Ok(value),
                });
        let value = match checked {
            Ok(value) => value,
            Err(Reported) => {
                let id = context.declare(
                    &name.name,
                    annotated.unwrap_or(Type::Unit),
                    mutable,
                    name.span,
                );
                context.poisoned.insert(id);
                return Err(Reported);
            }
        };
        if let (Type::Array(..), ExprKind::Array(values), false) = (value.ty, &value.kind, mutable)
        {
            // A constant table: each read of the local is the table itself.
            let values = values.clone();
            let local = context.declare(&name.name, value.ty, false, name.span);
            context.array_locals.insert(local, values);
            return Ok(StmtKind::Let { local, value });
        }
        if matches!(value.ty, Type::Unit | Type::Record | Type::Array(..)) {
            let message = match value.ty {
                Type::Unit => "this expression has no value to bind".to_string(),
                Type::Record => "a record of outputs cannot be bound to a variable".to_string(),
                _ if mutable => "an array is a constant table and cannot be `let mut`".to_string(),
                _ => "an array `let` must be a constant array".to_string(),
            };
            let hint = match value.ty {
                Type::Record => Some("take it apart: `let { a, b } = f(...);`".to_string()),
                Type::Array(..) => Some("write `let a = [...];` or declare a `const`".to_string()),
                _ => None,
            };
            self.error(file, value.span, message).hint = hint;
            return Err(Reported);
        }
        let local = context.declare(&name.name, value.ty, mutable, name.span);
        if let (true, None, ExprKind::Const(ConstValue::Int(i))) = (mutable, annotated, &value.kind)
        {
            context.int_literal_inits.insert(local, (value.span, *i));
        }
        Ok(StmtKind::Let { local, value })
    }

    /// `let { a, b } = f(...);`: `f` returns a record; each name is one of
    /// its fields (any subset, any order) and becomes an immutable local.
    fn check_let_record(
        &mut self,
        context: &mut BodyContext,
        fields: &[ast::Ident],
        value: &ast::Expr,
    ) -> Checked<StmtKind> {
        let file = context.file;
        if fields.is_empty() {
            self.error(file, value.span, "`let { }` binds no field")
                .hint = Some("name the fields to bind: `let { a, b } = f(x);`".to_string());
            return Err(Reported);
        }
        let poison = |context: &mut BodyContext| {
            for field in fields {
                let id = context.declare(&field.name, Type::Unit, false, field.span);
                context.poisoned.insert(id);
            }
        };
        let callee = match &value.kind {
            ast::ExprKind::Call { callee, .. } => self.function_names.get(&callee.name).copied(),
            _ => None,
        };
        let Some(function) = callee else {
            // An unknown function is reported by the call; a builtin or any
            // other expression has no record to take apart.
            let checked = self.check_expr(context, value, None);
            if let Ok(other) = checked {
                self.error(
                    file,
                    value.span,
                    format!("this is `{}`, not a record", other.ty),
                )
                .hint = Some(
                    "`let { a, b } = f(x);` takes apart the record a function declared \
                     `-> { name: type, ... }` returns"
                        .to_string(),
                );
            }
            poison(context);
            return Err(Reported);
        };
        let signature = &self.signatures[function.0 as usize];
        let Output::Record(outputs) = signature.output.clone() else {
            let (name, ty) = (signature.name.clone(), signature.output.value_type());
            self.error(
                file,
                value.span,
                format!("`{name}` returns `{ty}`, not a record"),
            )
            .hint = Some(format!("bind it to one name: `let x = {name}(...);`"));
            poison(context);
            return Err(Reported);
        };
        context.record_call_allowed = true;
        let checked = self.check_expr(context, value, None);
        context.record_call_allowed = false;
        let mut bindings = Vec::with_capacity(fields.len());
        let mut failed = checked.is_err();
        let mut seen: HashMap<&str, Span> = HashMap::new();
        for field in fields {
            let index = outputs.iter().position(|o| o.name == field.name);
            if let Some(&first) = seen.get(field.name.as_str()) {
                self.error(file, field.span, format!("`{}` is bound twice", field.name))
                    .notes
                    .push((file, first, "first bound here".to_string()));
                failed = true;
            } else if index.is_none() {
                let names: Vec<&str> = outputs.iter().map(|o| o.name.as_str()).collect();
                let suggestion = closest_name(&field.name, names.iter().copied());
                let diagnostic = self.error(
                    file,
                    field.span,
                    format!("the record has no field `{}`", field.name),
                );
                diagnostic.label = Some("not a field".to_string());
                diagnostic.hint = Some(match suggestion {
                    Some(s) => format!("did you mean `{s}`? The fields are: {}", names.join(", ")),
                    None => format!("the fields are: {}", names.join(", ")),
                });
                failed = true;
            }
            seen.insert(&field.name, field.span);
            let ty = index.map_or(Type::Unit, |i| outputs[i].ty);
            let local = context.declare(&field.name, ty, false, field.span);
            match index {
                Some(i) if !failed => bindings.push((i, local)),
                _ => {
                    context.poisoned.insert(local);
                }
            }
        }
        if failed {
            for (_, local) in &bindings {
                context.poisoned.insert(*local);
            }
            return Err(Reported);
        }
        Ok(StmtKind::LetRecord {
            bindings,
            value: checked?,
        })
    }

    /// `name op= value;`: the target must be a mutable local; a compound
    /// operator reads it first.
    fn check_assign(
        &mut self,
        context: &mut BodyContext,
        target: &ast::Ident,
        op: ast::AssignOp,
        value: &ast::Expr,
        span: Span,
    ) -> Checked<StmtKind> {
        let file = context.file;
        let Some(local) = context.lookup(&target.name) else {
            if Global::from_name(&target.name).is_some() {
                self.error(
                    file,
                    target.span,
                    format!("cannot assign to the global `{}`", target.name),
                )
                .hint = Some(format!("copy it first: `let mut p = {};`", target.name));
            } else {
                self.unknown_name(context, &target.name, target.span);
            }
            return Err(Reported);
        };
        if context.poisoned.contains(&local) {
            return Err(Reported);
        }
        let info = context.locals[local.0 as usize].clone();
        if !info.mutable {
            let is_param = (local.0 as usize) < context.n_params;
            let diagnostic = self.error(
                file,
                target.span,
                format!(
                    "cannot assign to `{}`: it is {}",
                    target.name,
                    if is_param {
                        "a parameter"
                    } else {
                        "not mutable"
                    }
                ),
            );
            diagnostic.hint = Some(if is_param {
                format!("copy it into a variable: `let mut {0} = {0};`", target.name)
            } else {
                format!("declare it with `let mut {}`", target.name)
            });
            diagnostic
                .notes
                .push((file, info.span, "declared here".to_string()));
            return Err(Reported);
        }
        let value = match op {
            ast::AssignOp::Set => self.check_expr(context, value, Some(info.ty))?,
            compound => {
                let binary_op = match compound {
                    ast::AssignOp::Add => ast::BinaryOp::Add,
                    ast::AssignOp::Sub => ast::BinaryOp::Sub,
                    ast::AssignOp::Mul => ast::BinaryOp::Mul,
                    _ => ast::BinaryOp::Div,
                };
                let current = Expr {
                    kind: ExprKind::Local(local),
                    ty: info.ty,
                    span: target.span,
                };
                let rhs = self.check_expr(context, value, None)?;
                self.binary(file, binary_op, current, rhs, span)?
            }
        };
        if let (Type::Int, Type::Float, Some(&(literal, i))) =
            (info.ty, value.ty, context.int_literal_inits.get(&local))
        {
            let name = &target.name;
            let diagnostic = self.error(
                file,
                literal,
                format!("`{name}` is an `int` (its initial value `{i}` is), but is assigned a `float` later"),
            );
            diagnostic.label = Some(format!("write `{i}.0` to make `{name}` a `float`"));
            diagnostic.hint = Some(format!("write `let mut {name} = {i}.0;`"));
            diagnostic
                .notes
                .push((file, value.span, "a `float` is assigned here".to_string()));
            return Err(Reported);
        }
        let value = self.coerce(file, value, info.ty, false)?;
        Ok(StmtKind::Assign { local, value })
    }

    pub(super) fn check_loop_bound(
        &mut self,
        context: &mut BodyContext,
        bound: &ast::Expr,
    ) -> Checked<Expr> {
        let typed = self.check_expr(context, bound, Some(Type::Int))?;
        if typed.ty != Type::Int {
            let diagnostic = self.error(
                context.file,
                typed.span,
                format!("loop bounds must be `int`, found `{}`", typed.ty),
            );
            diagnostic.hint =
                Some("truncate with `int(x)`, or write an integer literal such as `8`".to_string());
            return Err(Reported);
        }
        Ok(typed)
    }

    /// Constant bounds over the trip limit would fail on every sample at
    /// run time: say so now, at the loop.
    fn check_constant_trips(
        &mut self,
        context: &BodyContext,
        start: &Expr,
        end: &Expr,
        span: Span,
    ) {
        let (Some(ConstValue::Int(s)), Some(ConstValue::Int(e))) =
            (const_eval(start), const_eval(end))
        else {
            return;
        };
        let trips = e.saturating_sub(s);
        if trips > MAX_LOOP_TRIPS {
            self.error(
                context.file,
                span,
                format!(
                    "this loop would run {trips} times, more than the maximum of {MAX_LOOP_TRIPS}"
                ),
            )
            .hint = Some("every loop must finish within the trip limit on every sample".into());
        }
    }
}
