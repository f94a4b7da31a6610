//! Constant control flow: an `if` on a constant condition becomes the branch
//! it takes, and a `for` loop is **unrolled** when its bounds are constants,
//! its trip count is at most [`MAX_UNROLL_TRIPS`] and the unrolled body
//! stays under [`MAX_UNROLLED_STATEMENTS`] definitions. Unrolling turns each
//! iteration's counter into a constant, so folding can then specialise the
//! body per iteration (octave loops: `2^i` becomes a constant).
//!
//! A loop with zero (or negative) trips disappears. Every other loop is kept
//! and runs under lane masks in the VM, with the [`super::MAX_LOOP_TRIPS`]
//! guard.

use std::collections::HashMap;

use super::{Constant, Function, Op, Stmt, StmtKind, ValueId};

/// Loops with more iterations than this stay loops.
pub const MAX_UNROLL_TRIPS: i64 = 16;

/// Loops whose unrolled size (trips × definitions in the body) exceeds this
/// stay loops, so unrolling never blows up code size more than ~a page.
pub const MAX_UNROLLED_STATEMENTS: usize = 512;

/// Resolve constant `if`s and unroll small constant loops, in place.
pub fn unroll(function: &mut Function) {
    let constants = collect_constants(function);
    let body = std::mem::take(&mut function.body);
    function.body = unroll_region(function, body, &constants);
}

fn collect_constants(function: &Function) -> HashMap<ValueId, Constant> {
    fn walk(function: &Function, body: &[Stmt], out: &mut HashMap<ValueId, Constant>) {
        for stmt in body {
            match &stmt.kind {
                StmtKind::Def {
                    dst,
                    op: Op::Const(c),
                } if !function.is_mutable(*dst) => {
                    out.insert(*dst, *c);
                }
                StmtKind::Def { .. } => {}
                StmtKind::If {
                    then_body,
                    else_body,
                    ..
                } => {
                    walk(function, then_body, out);
                    walk(function, else_body, out);
                }
                StmtKind::For { body, .. } => walk(function, body, out),
            }
        }
    }
    let mut out = HashMap::new();
    walk(function, &function.body, &mut out);
    out
}

fn count_defs(body: &[Stmt]) -> usize {
    body.iter()
        .map(|stmt| match &stmt.kind {
            StmtKind::Def { .. } => 1,
            StmtKind::If {
                then_body,
                else_body,
                ..
            } => 1 + count_defs(then_body) + count_defs(else_body),
            StmtKind::For { body, .. } => 1 + count_defs(body),
        })
        .sum()
}

fn unroll_region(
    function: &mut Function,
    body: Vec<Stmt>,
    constants: &HashMap<ValueId, Constant>,
) -> Vec<Stmt> {
    let mut out = Vec::with_capacity(body.len());
    for stmt in body {
        let span = stmt.span;
        match stmt.kind {
            StmtKind::Def { .. } => out.push(stmt),
            StmtKind::If {
                cond,
                then_body,
                else_body,
            } => match constants.get(&cond) {
                Some(Constant::Bool(true)) => {
                    out.extend(unroll_region(function, then_body, constants))
                }
                Some(Constant::Bool(false)) => {
                    out.extend(unroll_region(function, else_body, constants))
                }
                _ => {
                    let then_body = unroll_region(function, then_body, constants);
                    let else_body = unroll_region(function, else_body, constants);
                    out.push(Stmt {
                        kind: StmtKind::If {
                            cond,
                            then_body,
                            else_body,
                        },
                        span,
                    });
                }
            },
            StmtKind::For {
                counter,
                start,
                end,
                weight,
                body,
            } => {
                let body = unroll_region(function, body, constants);
                let bounds = match (constants.get(&start), constants.get(&end)) {
                    (Some(Constant::Int(s)), Some(Constant::Int(e))) => Some((*s, *e)),
                    _ => None,
                };
                let fits = |s: i32, e: i32| {
                    let trips = (e as i64 - s as i64).max(0);
                    trips <= MAX_UNROLL_TRIPS
                        && (trips as usize) * count_defs(&body) <= MAX_UNROLLED_STATEMENTS
                };
                match bounds {
                    Some((s, e)) if fits(s, e) => {
                        for iteration in s..e {
                            out.push(Stmt {
                                kind: StmtKind::Def {
                                    dst: counter,
                                    op: Op::Const(Constant::Int(iteration)),
                                },
                                span,
                            });
                            let mut renames = HashMap::new();
                            out.extend(clone_with_fresh_values(function, &body, &mut renames));
                        }
                    }
                    _ => out.push(Stmt {
                        kind: StmtKind::For {
                            counter,
                            start,
                            end,
                            weight,
                            body,
                        },
                        span,
                    }),
                }
            }
        }
    }
    out
}

/// A copy of `body` in which every SSA value it defines is replaced by a
/// fresh one (mutable variables keep their identity: they are shared state).
pub fn clone_with_fresh_values(
    function: &mut Function,
    body: &[Stmt],
    renames: &mut HashMap<ValueId, ValueId>,
) -> Vec<Stmt> {
    let rename = |renames: &HashMap<ValueId, ValueId>, v: ValueId| *renames.get(&v).unwrap_or(&v);
    let mut out = Vec::with_capacity(body.len());
    for stmt in body {
        let kind = match &stmt.kind {
            StmtKind::Def { dst, op } => {
                let mut op = op.clone();
                op.map_operands(|v| rename(renames, v));
                let dst = if function.is_mutable(*dst) {
                    *dst
                } else {
                    let fresh = function.new_value(function.ty(*dst));
                    function.values[fresh.index()].name = function.values[dst.index()].name.clone();
                    renames.insert(*dst, fresh);
                    fresh
                };
                StmtKind::Def { dst, op }
            }
            StmtKind::If {
                cond,
                then_body,
                else_body,
            } => StmtKind::If {
                cond: rename(renames, *cond),
                then_body: clone_with_fresh_values(function, then_body, renames),
                else_body: clone_with_fresh_values(function, else_body, renames),
            },
            StmtKind::For {
                counter,
                start,
                end,
                weight,
                body,
            } => StmtKind::For {
                counter: *counter,
                start: rename(renames, *start),
                end: rename(renames, *end),
                weight: *weight,
                body: clone_with_fresh_values(function, body, renames),
            },
        };
        out.push(Stmt {
            kind,
            span: stmt.span,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{BinaryOp, Builder, GlobalLane, OutputInfo, ScalarType, UnaryOp};

    /// `acc = 0; for i in 0..trips { acc = acc + float(i) * P.x }`.
    fn accumulate_loop(trips: i32) -> (Function, ValueId) {
        let mut function = Function::new("t");
        let acc = function.new_variable(ScalarType::Float, Some("acc".into()));
        let counter = function.new_variable(ScalarType::Int, Some("i".into()));
        let mut b = Builder::new(&mut function);
        b.assign(acc, Op::Const(Constant::Float(0.0)));
        let start = b.const_i(0);
        let end = b.const_i(trips);
        b.begin_region();
        let i_float = b.unary(UnaryOp::IntToFloat, counter);
        let x = b.global(GlobalLane::Px);
        let term = b.binary(BinaryOp::MulF, i_float, x);
        let sum = b.binary(BinaryOp::AddF, acc, term);
        b.assign(acc, Op::Copy(sum));
        b.end_for(counter, start, end, 1);
        let result = b.def(ScalarType::Float, Op::Copy(acc));
        b.finish();
        function.outputs.push(OutputInfo {
            name: String::new(),
            type_name: "float".into(),
            lanes: vec![result],
        });
        (function, result)
    }

    fn has_loop(body: &[Stmt]) -> bool {
        body.iter()
            .any(|stmt| matches!(stmt.kind, StmtKind::For { .. }))
    }

    #[test]
    fn small_constant_loops_unroll_with_fresh_values() {
        let (mut function, _) = accumulate_loop(3);
        let defs_before = function.count_defs();
        unroll(&mut function);
        assert!(!has_loop(&function.body));
        // Three copies of the 5-definition body, each after a counter
        // constant, replace the loop statement and its body.
        assert_eq!(function.count_defs(), defs_before - 1 - 5 + 3 * (1 + 5));
        crate::ir::validate::validate(&function).expect("unrolled IR is valid");
    }

    #[test]
    fn large_loops_stay_loops() {
        let (mut function, _) = accumulate_loop(MAX_UNROLL_TRIPS as i32 + 1);
        unroll(&mut function);
        assert!(has_loop(&function.body));
    }

    #[test]
    fn constant_conditions_pick_their_branch() {
        let mut function = Function::new("t");
        let result = function.new_variable(ScalarType::Float, None);
        let mut b = Builder::new(&mut function);
        let cond = b.const_b(false);
        b.begin_region();
        b.assign(result, Op::Const(Constant::Float(1.0)));
        b.begin_region();
        b.assign(result, Op::Const(Constant::Float(2.0)));
        b.end_if(cond);
        b.finish();
        unroll(&mut function);
        assert_eq!(
            function.body.last().map(|s| s.kind.clone()),
            Some(StmtKind::Def {
                dst: result,
                op: Op::Const(Constant::Float(2.0))
            })
        );
    }
}
