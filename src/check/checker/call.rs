//! Calls: user functions (recorded for the recursion check) and builtin
//! overload resolution.

use crate::builtins::{self, BuiltinId, BuiltinInfo, ParamType};
use crate::check::typed::*;
use crate::syntax::ast;
use crate::types::{ArrayElement, Type};

use super::Checker;
use super::scope::{BodyContext, Checked, Reported};
use super::suggest::closest_name;

/// The cost of converting an argument to a parameter type in overload
/// resolution: exact matches win over int→float, which wins over broadcast.
fn conversion_cost(from: Type, to: Type, allow_broadcast: bool) -> Option<u32> {
    if from == to {
        return Some(0);
    }
    match (from, to) {
        (Type::Int, Type::Float) => Some(1),
        (Type::Float, t) if allow_broadcast && t.is_vector_like() => Some(2),
        (Type::Int, t) if allow_broadcast && t.is_vector_like() => Some(3),
        _ => None,
    }
}

impl<'a> Checker<'a> {
    pub(super) fn call(
        &mut self,
        context: &mut BodyContext,
        callee: &ast::Ident,
        args: &[ast::Expr],
        span: Span,
    ) -> Checked<Expr> {
        let file = context.file;
        let name = callee.name.as_str();
        // Only this call may return a record, not those in its arguments.
        let record_allowed = std::mem::replace(&mut context.record_call_allowed, false);
        if context.lookup(name).is_some() || Global::from_name(name).is_some() {
            self.error(
                file,
                callee.span,
                format!("`{name}` is a variable, not a function"),
            );
            return Err(Reported);
        }
        let mut typed_args = Vec::with_capacity(args.len());
        let mut failed = false;
        for arg in args {
            match self.check_expr(context, arg, None) {
                Ok(a) => typed_args.push(a),
                Err(Reported) => failed = true,
            }
        }
        if failed {
            return Err(Reported);
        }
        if builtins::overloads(name).next().is_some() {
            return self.builtin_call(file, callee, typed_args, span);
        }
        let Some(&function) = self.function_names.get(name) else {
            let mut candidates: Vec<&str> = builtins::names();
            let user: Vec<String> = self.function_names.keys().cloned().collect();
            candidates.extend(user.iter().map(String::as_str));
            let suggestion = closest_name(name, candidates).map(str::to_string);
            let diagnostic = self.error(file, callee.span, format!("unknown function `{name}`"));
            diagnostic.label = Some("no builtin or function of this name".to_string());
            diagnostic.hint = foreign_function_hint(name)
                .map(str::to_string)
                .or_else(|| suggestion.map(|s| format!("did you mean `{s}`?")));
            return Err(Reported);
        };
        let signature = &self.signatures[function.0 as usize];
        let params: Vec<(String, Type)> = signature
            .params
            .iter()
            .map(|p| (p.name.clone(), p.ty))
            .collect();
        let output = signature.output.clone();
        let (callee_file, callee_span) = (signature.file, signature.name_span);
        if let (Output::Record(_), false) = (&output, record_allowed) {
            self.error(
                file,
                callee.span,
                format!("`{name}` returns a record; take it apart where you call it"),
            )
            .hint = Some(format!("write `let {{ ... }} = {name}(...);`"));
            return Err(Reported);
        }
        if params.len() != typed_args.len() {
            let diagnostic = self.error(
                file,
                span,
                format!(
                    "`{name}` takes {} argument{}, found {}",
                    params.len(),
                    if params.len() == 1 { "" } else { "s" },
                    typed_args.len()
                ),
            );
            diagnostic
                .notes
                .push((callee_file, callee_span, "defined here".to_string()));
            return Err(Reported);
        }
        let mut converted = Vec::with_capacity(typed_args.len());
        for (arg, (_, ty)) in typed_args.into_iter().zip(&params) {
            converted.push(self.coerce(file, arg, *ty, false)?);
        }
        if context.function.0 != u32::MAX {
            self.calls[context.function.0 as usize].push((function, callee.span));
        }
        Ok(Expr {
            kind: ExprKind::Call {
                function,
                args: converted,
            },
            ty: output.value_type(),
            span,
        })
    }

    pub(super) fn builtin_call(
        &mut self,
        file: FileId,
        callee: &ast::Ident,
        args: Vec<Expr>,
        span: Span,
    ) -> Checked<Expr> {
        let name = callee.name.as_str();
        let overloads: Vec<&'static BuiltinInfo> = builtins::overloads(name).collect();
        let arg_types: Vec<Type> = args.iter().map(|a| a.ty).collect();
        let mut best: Vec<(&'static BuiltinInfo, u32)> = Vec::new();
        for info in &overloads {
            if info.params.len() != args.len() {
                continue;
            }
            let mut total = 0u32;
            let mut fits = true;
            for (param, &arg_ty) in info.params.iter().zip(&arg_types) {
                let cost = match (param.ty, arg_ty) {
                    (ParamType::Value(want), have) => {
                        conversion_cost(have, want, info.componentwise)
                    }
                    (ParamType::FloatArray { .. }, Type::Array(ArrayElement::Float, _)) => Some(0),
                    (ParamType::ColorArray { .. }, Type::Array(ArrayElement::Color, _)) => Some(0),
                    _ => None,
                };
                match cost {
                    Some(c) => total += c,
                    None => {
                        fits = false;
                        break;
                    }
                }
            }
            if fits {
                best.push((info, total));
            }
        }
        let Some(min_cost) = best.iter().map(|(_, c)| *c).min() else {
            let found: Vec<String> = arg_types.iter().map(|t| t.to_string()).collect();
            let signatures: Vec<String> = overloads.iter().map(|o| o.signature()).collect();
            let arities: Vec<usize> = overloads.iter().map(|o| o.params.len()).collect();
            let message = if !arities.contains(&args.len()) {
                let mut counts: Vec<String> = arities.iter().map(|n| n.to_string()).collect();
                counts.dedup();
                format!(
                    "`{name}` takes {} argument{}, found {}",
                    counts.join(" or "),
                    if arities == [1] { "" } else { "s" },
                    args.len()
                )
            } else {
                format!("no overload of `{name}` takes ({})", found.join(", "))
            };
            let diagnostic = self.error(file, span, message);
            diagnostic.hint = Some(format!("available: {}", signatures.join("; ")));
            return Err(Reported);
        };
        let winners: Vec<&'static BuiltinInfo> = best
            .iter()
            .filter(|(_, c)| *c == min_cost)
            .map(|(info, _)| *info)
            .collect();
        if winners.len() > 1 {
            let found: Vec<String> = arg_types.iter().map(|t| t.to_string()).collect();
            let signatures: Vec<String> = winners.iter().map(|o| o.signature()).collect();
            let diagnostic = self.error(
                file,
                span,
                format!("ambiguous call `{name}({})`", found.join(", ")),
            );
            diagnostic.hint = Some(format!(
                "it matches {} equally well; convert an argument explicitly",
                signatures.join(" and ")
            ));
            return Err(Reported);
        }
        let info = winners[0];
        let mut converted = Vec::with_capacity(args.len());
        for (param, arg) in info.params.iter().zip(args) {
            match param.ty {
                ParamType::Value(want) => {
                    converted.push(self.coerce(file, arg, want, info.componentwise)?)
                }
                ParamType::FloatArray { min_len } | ParamType::ColorArray { min_len } => {
                    if let Type::Array(_, len) = arg.ty {
                        if len < min_len {
                            self.error(
                                file,
                                arg.span,
                                format!("`{name}` needs at least {min_len} knots, found {len}"),
                            )
                            .hint = Some(
                                if info.id == BuiltinId::SplineFloat
                                    || info.id == BuiltinId::SplineColor
                                {
                                    "a Catmull-Rom spline uses its first and last knots as tangent controls; repeat the end knots, or use `linear_spline`".to_string()
                                } else {
                                    "give at least two knots".to_string()
                                },
                            );
                            return Err(Reported);
                        }
                    }
                    converted.push(arg);
                }
            }
        }
        Ok(Expr {
            kind: ExprKind::Builtin {
                builtin: info.id,
                args: converted,
            },
            ty: info.result,
            span,
        })
    }
}

/// What to write in texl for a function of another shading language that
/// texl has under another name or form (consulted only when `name` is no
/// builtin or function, so a builtin added later wins).
fn foreign_function_hint(name: &str) -> Option<&'static str> {
    Some(match name {
        "float" => "texl has no `float(x)`: an `int` converts to `float` implicitly, so write `x`",
        "color" => "a colour is made with `rgb(r, g, b)`",
        "lerp" => "texl's linear interpolation is `mix(a, b, t)`",
        "saturate" => "write `clamp(x, 0.0, 1.0)`",
        "frac" => "texl's fractional part is `fract(x)`",
        _ => return None,
    })
}
