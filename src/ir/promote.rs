//! Promotion of straight-line mutable variables to SSA values.
//!
//! A mutable variable that is assigned only at the top level of the function
//! (never inside an `if` or `for` body — typically after [`super::unroll`]
//! removed the loop that accumulated into it) has one known value at every
//! point. Each assignment `v = op` becomes a fresh SSA definition `v_k = op`
//! and every later read of `v` (at any depth) reads `v_k`, so folding and CSE
//! can see through it. A variable read before its first assignment, or
//! assigned inside a nested body, is left alone.

use std::collections::{HashMap, HashSet};

use super::{Function, Stmt, StmtKind, ValueId};

pub fn promote_variables(function: &mut Function) {
    let mut nested_assigned = HashSet::new();
    for stmt in &function.body {
        match &stmt.kind {
            StmtKind::Def { .. } => {}
            StmtKind::If {
                then_body,
                else_body,
                ..
            } => {
                collect_assigned(function, then_body, &mut nested_assigned);
                collect_assigned(function, else_body, &mut nested_assigned);
            }
            StmtKind::For { counter, body, .. } => {
                nested_assigned.insert(*counter);
                collect_assigned(function, body, &mut nested_assigned);
            }
        }
    }
    let mut current: HashMap<ValueId, ValueId> = HashMap::new();
    // Variables read before any assignment keep their storage.
    let mut read_unassigned = HashSet::new();
    let body = std::mem::take(&mut function.body);
    let mut out = Vec::with_capacity(body.len());
    for mut stmt in body {
        let mut reads = Vec::new();
        collect_reads(&stmt, &mut reads);
        for v in reads {
            if function.is_mutable(v) && !current.contains_key(&v) {
                read_unassigned.insert(v);
            }
        }
        rename_reads(&mut stmt, &current);
        if let StmtKind::Def { dst, op } = &stmt.kind
            && function.is_mutable(*dst)
            && !nested_assigned.contains(dst)
            && !read_unassigned.contains(dst)
        {
            let fresh = function.new_value(function.ty(*dst));
            function.values[fresh.index()].name = function.values[dst.index()].name.clone();
            current.insert(*dst, fresh);
            stmt.kind = StmtKind::Def {
                dst: fresh,
                op: op.clone(),
            };
        }
        out.push(stmt);
    }
    function.body = out;
    for output in &mut function.outputs {
        for lane in &mut output.lanes {
            if let Some(&renamed) = current.get(lane) {
                *lane = renamed;
            }
        }
    }
}

fn collect_assigned(function: &Function, body: &[Stmt], out: &mut HashSet<ValueId>) {
    for stmt in body {
        match &stmt.kind {
            StmtKind::Def { dst, .. } => {
                if function.is_mutable(*dst) {
                    out.insert(*dst);
                }
            }
            StmtKind::If {
                then_body,
                else_body,
                ..
            } => {
                collect_assigned(function, then_body, out);
                collect_assigned(function, else_body, out);
            }
            StmtKind::For { counter, body, .. } => {
                out.insert(*counter);
                collect_assigned(function, body, out);
            }
        }
    }
}

/// Every value read by `stmt`, through nested bodies.
pub fn collect_reads(stmt: &Stmt, out: &mut Vec<ValueId>) {
    match &stmt.kind {
        StmtKind::Def { op, .. } => out.extend(op.operands()),
        StmtKind::If {
            cond,
            then_body,
            else_body,
        } => {
            out.push(*cond);
            then_body.iter().for_each(|s| collect_reads(s, out));
            else_body.iter().for_each(|s| collect_reads(s, out));
        }
        StmtKind::For {
            start, end, body, ..
        } => {
            out.push(*start);
            out.push(*end);
            body.iter().for_each(|s| collect_reads(s, out));
        }
    }
}

/// Rewrite every read in `stmt` (through nested bodies) via `renames`.
pub fn rename_reads(stmt: &mut Stmt, renames: &HashMap<ValueId, ValueId>) {
    if renames.is_empty() {
        return;
    }
    let rename = |v: ValueId| *renames.get(&v).unwrap_or(&v);
    match &mut stmt.kind {
        StmtKind::Def { op, .. } => op.map_operands(rename),
        StmtKind::If {
            cond,
            then_body,
            else_body,
        } => {
            *cond = rename(*cond);
            then_body.iter_mut().for_each(|s| rename_reads(s, renames));
            else_body.iter_mut().for_each(|s| rename_reads(s, renames));
        }
        StmtKind::For {
            start, end, body, ..
        } => {
            *start = rename(*start);
            *end = rename(*end);
            body.iter_mut().for_each(|s| rename_reads(s, renames));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{BinaryOp, Builder, Constant, GlobalLane, Op, OutputInfo, ScalarType};

    #[test]
    fn straight_line_variables_become_ssa() {
        let mut function = Function::new("t");
        let v = function.new_variable(ScalarType::Float, Some("v".into()));
        let mut b = Builder::new(&mut function);
        b.assign(v, Op::Const(Constant::Float(1.0)));
        let x = b.global(GlobalLane::Px);
        let first = b.binary(BinaryOp::AddF, v, x);
        b.assign(v, Op::Const(Constant::Float(5.0)));
        let second = b.binary(BinaryOp::AddF, v, x);
        b.finish();
        function.outputs.push(OutputInfo {
            name: String::new(),
            type_name: "float".into(),
            lanes: vec![first, second, v],
        });
        promote_variables(&mut function);
        let reads: Vec<Op> = function
            .body
            .iter()
            .filter_map(|s| match &s.kind {
                StmtKind::Def { dst, op } if *dst == first || *dst == second => Some(op.clone()),
                _ => None,
            })
            .collect();
        let (Op::Binary(_, a, _), Op::Binary(_, b, _)) = (&reads[0], &reads[1]) else {
            panic!("unexpected ops {reads:?}");
        };
        // Each read sees the assignment before it, through distinct values.
        assert_ne!(a, b);
        assert!(!function.is_mutable(*a) && !function.is_mutable(*b));
        assert_eq!(function.outputs[0].lanes[2], *b);
        crate::ir::validate::validate(&function).expect("valid");
    }

    #[test]
    fn variables_assigned_in_branches_stay_mutable() {
        let mut function = Function::new("t");
        let v = function.new_variable(ScalarType::Float, None);
        let mut b = Builder::new(&mut function);
        b.assign(v, Op::Const(Constant::Float(1.0)));
        let x = b.global(GlobalLane::Px);
        let zero = b.const_f(0.0);
        let cond = b.binary(BinaryOp::LtF, x, zero);
        b.begin_region();
        b.assign(v, Op::Copy(x));
        b.begin_region();
        b.end_if(cond);
        b.finish();
        function.outputs.push(OutputInfo {
            name: String::new(),
            type_name: "float".into(),
            lanes: vec![v],
        });
        let before = function.clone();
        promote_variables(&mut function);
        assert_eq!(function, before);
    }
}
