//! Common-subexpression elimination by scoped value numbering.
//!
//! Two SSA definitions with the same operation on the same operands compute
//! the same lanes (every IR operation is pure), so the second is replaced by
//! the first. Commutative operators are keyed with sorted operands, constants
//! by their bit patterns (`0.0` and `-0.0` stay apart). A definition in a
//! nested body is only visible inside that body, so the table is scoped: an
//! entry made inside an `if` or `for` body is forgotten when the body ends.
//!
//! Operations reading a mutable variable are never merged (the variable may
//! change between them). Copies of SSA values are forwarded (`b = copy a`
//! makes every read of `b` read `a`); copies of mutable variables are kept,
//! because they snapshot the variable's current value.

use std::collections::HashMap;

use super::{Constant, Function, Op, Stmt, StmtKind, ValueId};

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Key {
    Const(u64, u8),
    Other(String),
}

fn key_of(function: &Function, op: &Op) -> Option<Key> {
    if op.operands().iter().any(|&v| function.is_mutable(v)) {
        return None;
    }
    match op {
        Op::Const(Constant::Float(x)) => Some(Key::Const(x.to_bits(), 0)),
        Op::Const(Constant::Int(x)) => Some(Key::Const(*x as u32 as u64, 1)),
        Op::Const(Constant::Bool(x)) => Some(Key::Const(*x as u64, 2)),
        Op::Binary(binary, a, b) if binary.is_commutative() && b < a => {
            Some(Key::Other(format!("{:?}", Op::Binary(*binary, *b, *a))))
        }
        Op::Copy(_) => None,
        // A table by its identity, not its (possibly long) contents.
        Op::Gather { table, index } => Some(Key::Other(format!(
            "gather {:p} {index:?}",
            std::sync::Arc::as_ptr(table)
        ))),
        _ => Some(Key::Other(format!("{op:?}"))),
    }
}

pub fn eliminate_common_subexpressions(function: &mut Function) {
    let mut renames: HashMap<ValueId, ValueId> = HashMap::new();
    let mut scopes: Vec<HashMap<Key, ValueId>> = vec![HashMap::new()];
    let body = std::mem::take(&mut function.body);
    function.body = cse_region(function, body, &mut scopes, &mut renames);
    for output in &mut function.outputs {
        for lane in &mut output.lanes {
            if let Some(&renamed) = renames.get(lane) {
                *lane = renamed;
            }
        }
    }
}

fn lookup(scopes: &[HashMap<Key, ValueId>], key: &Key) -> Option<ValueId> {
    scopes
        .iter()
        .rev()
        .find_map(|scope| scope.get(key).copied())
}

fn cse_region(
    function: &Function,
    body: Vec<Stmt>,
    scopes: &mut Vec<HashMap<Key, ValueId>>,
    renames: &mut HashMap<ValueId, ValueId>,
) -> Vec<Stmt> {
    let mut out = Vec::with_capacity(body.len());
    for mut stmt in body {
        // Rewrite only this statement's own operands here; nested bodies
        // are rewritten as they are visited (renames only grow).
        match &mut stmt.kind {
            StmtKind::Def { op, .. } => op.map_operands(|v| *renames.get(&v).unwrap_or(&v)),
            StmtKind::If { cond, .. } => *cond = *renames.get(cond).unwrap_or(cond),
            StmtKind::For { start, end, .. } => {
                *start = *renames.get(start).unwrap_or(start);
                *end = *renames.get(end).unwrap_or(end);
            }
        }
        match stmt.kind {
            StmtKind::Def { dst, op } => {
                if function.is_mutable(dst) {
                    out.push(Stmt {
                        kind: StmtKind::Def { dst, op },
                        span: stmt.span,
                    });
                    continue;
                }
                if let Op::Copy(src) = op
                    && !function.is_mutable(src)
                {
                    renames.insert(dst, src);
                    continue;
                }
                match key_of(function, &op) {
                    Some(key) => {
                        if let Some(existing) = lookup(scopes, &key) {
                            renames.insert(dst, existing);
                        } else {
                            scopes.last_mut().expect("scope").insert(key, dst);
                            out.push(Stmt {
                                kind: StmtKind::Def { dst, op },
                                span: stmt.span,
                            });
                        }
                    }
                    None => out.push(Stmt {
                        kind: StmtKind::Def { dst, op },
                        span: stmt.span,
                    }),
                }
            }
            StmtKind::If {
                cond,
                then_body,
                else_body,
            } => {
                scopes.push(HashMap::new());
                let then_body = cse_region(function, then_body, scopes, renames);
                scopes.pop();
                scopes.push(HashMap::new());
                let else_body = cse_region(function, else_body, scopes, renames);
                scopes.pop();
                out.push(Stmt {
                    kind: StmtKind::If {
                        cond,
                        then_body,
                        else_body,
                    },
                    span: stmt.span,
                });
            }
            StmtKind::For {
                counter,
                start,
                end,
                weight,
                body,
            } => {
                scopes.push(HashMap::new());
                let body = cse_region(function, body, scopes, renames);
                scopes.pop();
                out.push(Stmt {
                    kind: StmtKind::For {
                        counter,
                        start,
                        end,
                        weight,
                        body,
                    },
                    span: stmt.span,
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{BinaryOp, Builder, GlobalLane, OutputInfo, ScalarType};
    use crate::lanes::Intrinsic;

    fn float_output(function: &mut Function, lanes: Vec<ValueId>) {
        function.outputs.push(OutputInfo {
            name: String::new(),
            type_name: "float".into(),
            lanes,
        });
    }

    #[test]
    fn repeated_pure_expressions_merge_commutatively() {
        let mut function = Function::new("t");
        let mut b = Builder::new(&mut function);
        let x = b.global(GlobalLane::Px);
        let y = b.global(GlobalLane::Py);
        let x_again = b.global(GlobalLane::Px);
        let xy = b.binary(BinaryOp::MulF, x, y);
        let yx = b.binary(BinaryOp::MulF, y, x_again);
        let n1 = b.call(Intrinsic::Noise3, vec![xy, y, x]);
        let n2 = b.call(Intrinsic::Noise3, vec![yx, y, x_again]);
        let sum = b.binary(BinaryOp::AddF, n1, n2);
        b.finish();
        float_output(&mut function, vec![sum]);
        eliminate_common_subexpressions(&mut function);
        // P.x, P.y, one product, one noise call and the sum remain.
        assert_eq!(function.count_defs(), 5);
        assert_eq!(function.count_calls(|i| i == Intrinsic::Noise3), 1);
        crate::ir::validate::validate(&function).expect("valid");
    }

    #[test]
    fn signed_zeros_and_mutable_reads_are_kept_apart() {
        let mut function = Function::new("t");
        let v = function.new_variable(ScalarType::Float, None);
        let mut b = Builder::new(&mut function);
        let plus = b.const_f(0.0);
        let minus = b.const_f(-0.0);
        b.assign(v, Op::Copy(plus));
        let first = b.binary(BinaryOp::AddF, v, plus);
        b.assign(v, Op::Copy(minus));
        let second = b.binary(BinaryOp::AddF, v, plus);
        b.finish();
        float_output(&mut function, vec![first, second, minus]);
        let before = function.count_defs();
        eliminate_common_subexpressions(&mut function);
        assert_eq!(function.count_defs(), before);
    }

    #[test]
    fn definitions_inside_a_branch_are_not_reused_after_it() {
        let mut function = Function::new("t");
        let v = function.new_variable(ScalarType::Float, None);
        let mut b = Builder::new(&mut function);
        let x = b.global(GlobalLane::Px);
        let zero = b.const_f(0.0);
        let cond = b.binary(BinaryOp::LtF, x, zero);
        b.begin_region();
        let inner = b.call(Intrinsic::Sin, vec![x]);
        b.assign(v, Op::Copy(inner));
        b.begin_region();
        b.assign(v, Op::Copy(zero));
        b.end_if(cond);
        let outer = b.call(Intrinsic::Sin, vec![x]);
        let sum = b.binary(BinaryOp::AddF, outer, v);
        b.finish();
        float_output(&mut function, vec![sum]);
        eliminate_common_subexpressions(&mut function);
        assert_eq!(function.count_calls(|i| i == Intrinsic::Sin), 2);
        crate::ir::validate::validate(&function).expect("valid");
    }
}
