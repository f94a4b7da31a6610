//! Dead-code elimination: keep only what the outputs depend on.
//!
//! Liveness is computed to a fixed point: the output lanes are live; a live
//! value makes every definition of it live (a mutable variable may have
//! several) and so the operands of those definitions; a live definition
//! inside an `if` makes its condition live, and inside a `for` the loop's
//! counter and bounds. Dead definitions are removed, then `if`s and `for`s
//! left with empty bodies.
//!
//! A loop removed as dead no longer raises its trip-count error: dead code
//! has no observable effect, errors included.

use std::collections::HashSet;

use super::{Function, Stmt, StmtKind, ValueId};

pub fn eliminate_dead_code(function: &mut Function) {
    let mut live: HashSet<ValueId> = function
        .outputs
        .iter()
        .flat_map(|output| output.lanes.iter().copied())
        .collect();
    loop {
        let before = live.len();
        mark(&function.body, &mut live);
        if live.len() == before {
            break;
        }
    }
    let body = std::mem::take(&mut function.body);
    function.body = sweep(body, &live);
}

/// One marking sweep; returns whether the region holds a live definition.
/// It walks the region backwards, so a straight-line chain of definitions
/// is marked in one sweep (forwards, each sweep marked one more link and a
/// chain of n took n sweeps); only loops need further sweeps.
fn mark(body: &[Stmt], live: &mut HashSet<ValueId>) -> bool {
    let mut any_live = false;
    for stmt in body.iter().rev() {
        match &stmt.kind {
            StmtKind::Def { dst, op } => {
                if live.contains(dst) {
                    any_live = true;
                    live.extend(op.operands());
                }
            }
            StmtKind::If {
                cond,
                then_body,
                else_body,
            } => {
                let then_live = mark(then_body, live);
                let else_live = mark(else_body, live);
                if then_live || else_live {
                    any_live = true;
                    live.insert(*cond);
                }
            }
            StmtKind::For {
                counter,
                start,
                end,
                weight: _,
                body,
            } => {
                if mark(body, live) {
                    any_live = true;
                    live.insert(*counter);
                    live.insert(*start);
                    live.insert(*end);
                }
            }
        }
    }
    any_live
}

fn sweep(body: Vec<Stmt>, live: &HashSet<ValueId>) -> Vec<Stmt> {
    let mut out = Vec::with_capacity(body.len());
    for stmt in body {
        let span = stmt.span;
        match stmt.kind {
            StmtKind::Def { dst, .. } => {
                if live.contains(&dst) {
                    out.push(stmt);
                }
            }
            StmtKind::If {
                cond,
                then_body,
                else_body,
            } => {
                let then_body = sweep(then_body, live);
                let else_body = sweep(else_body, live);
                if !then_body.is_empty() || !else_body.is_empty() {
                    out.push(Stmt {
                        kind: StmtKind::If {
                            cond,
                            then_body,
                            else_body,
                        },
                        span,
                    });
                }
            }
            StmtKind::For {
                counter,
                start,
                end,
                weight,
                body,
            } => {
                let body = sweep(body, live);
                if !body.is_empty() {
                    out.push(Stmt {
                        kind: StmtKind::For {
                            counter,
                            start,
                            end,
                            weight,
                            body,
                        },
                        span,
                    });
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{BinaryOp, Builder, GlobalLane, Op, OutputInfo, ScalarType};
    use crate::lanes::Intrinsic;

    #[test]
    fn values_no_output_needs_are_removed() {
        let mut function = Function::new("t");
        let mut b = Builder::new(&mut function);
        let x = b.global(GlobalLane::Px);
        let _unused_noise = b.call(Intrinsic::Noise3, vec![x, x, x]);
        let kept = b.call(Intrinsic::Sin, vec![x]);
        b.finish();
        function.outputs.push(OutputInfo {
            name: String::new(),
            type_name: "float".into(),
            lanes: vec![kept],
        });
        eliminate_dead_code(&mut function);
        assert_eq!(function.count_defs(), 2);
        assert_eq!(function.count_calls(|i| i.is_noise()), 0);
    }

    #[test]
    fn a_long_let_chain_is_marked_in_one_sweep() {
        // A 20,000-line `let` chain once took a sweep per link (quadratic).
        let mut function = Function::new("t");
        let mut b = Builder::new(&mut function);
        let mut v = b.global(GlobalLane::Px);
        let y = b.global(GlobalLane::Py);
        for _ in 0..1000 {
            v = b.binary(BinaryOp::AddF, v, y);
        }
        b.finish();
        let mut live = HashSet::from([v]);
        assert!(mark(&function.body, &mut live));
        assert_eq!(live.len(), 1002, "every link and both globals in one sweep");
    }

    #[test]
    fn loops_feeding_outputs_keep_their_counter_and_bounds() {
        let mut function = Function::new("t");
        let acc = function.new_variable(ScalarType::Float, None);
        let counter = function.new_variable(ScalarType::Int, None);
        let dead = function.new_variable(ScalarType::Float, None);
        let mut b = Builder::new(&mut function);
        let x = b.global(GlobalLane::Px);
        b.assign(acc, Op::Copy(x));
        b.assign(dead, Op::Copy(x));
        let start = b.const_i(0);
        let end = b.const_i(100);
        b.begin_region();
        let doubled = b.binary(BinaryOp::AddF, acc, acc);
        b.assign(acc, Op::Copy(doubled));
        let dead_sum = b.binary(BinaryOp::AddF, dead, x);
        b.assign(dead, Op::Copy(dead_sum));
        b.end_for(counter, start, end, 1);
        b.finish();
        function.outputs.push(OutputInfo {
            name: String::new(),
            type_name: "float".into(),
            lanes: vec![acc],
        });
        eliminate_dead_code(&mut function);
        // x, acc = x, start, end, the loop, and its two-definition body.
        assert_eq!(function.count_defs(), 7);
        crate::ir::validate::validate(&function).expect("valid");
    }
}
