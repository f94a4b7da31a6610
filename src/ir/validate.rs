//! A structural check of the IR, run by tests after every pass: each SSA
//! value is defined exactly once and read only where its definition is in
//! scope (earlier in the same region or an enclosing one), operand types
//! match their operators, and outputs read defined values.

use std::collections::HashSet;

use super::{Function, Op, ScalarType, Stmt, StmtKind, UnaryOp, ValueId};

pub fn validate(function: &Function) -> Result<(), String> {
    let mut defined = HashSet::new();
    let mut scope: Vec<ValueId> = Vec::new();
    check_region(function, &function.body, &mut defined, &mut scope, true)?;
    for output in &function.outputs {
        for &lane in &output.lanes {
            if !function.is_mutable(lane) && !scope.contains(&lane) {
                return Err(format!(
                    "output {} reads {lane:?}, not in scope",
                    output.name
                ));
            }
        }
    }
    Ok(())
}

fn check_read(function: &Function, scope: &[ValueId], v: ValueId) -> Result<(), String> {
    if v.index() >= function.values.len() {
        return Err(format!("{v:?} does not exist"));
    }
    if function.is_mutable(v) || scope.contains(&v) {
        Ok(())
    } else {
        Err(format!("{v:?} read out of scope"))
    }
}

fn expect(function: &Function, v: ValueId, ty: ScalarType) -> Result<(), String> {
    if function.ty(v) == ty {
        Ok(())
    } else {
        Err(format!(
            "{v:?} has type {:?}, expected {ty:?}",
            function.ty(v)
        ))
    }
}

fn check_region(
    function: &Function,
    body: &[Stmt],
    defined: &mut HashSet<ValueId>,
    scope: &mut Vec<ValueId>,
    top_level: bool,
) -> Result<(), String> {
    let mark = scope.len();
    for stmt in body {
        match &stmt.kind {
            StmtKind::Def { dst, op } => {
                for v in op.operands() {
                    check_read(function, scope, v)?;
                }
                check_op_types(function, *dst, op)?;
                if !function.is_mutable(*dst) {
                    if !defined.insert(*dst) {
                        return Err(format!("{dst:?} defined twice"));
                    }
                    scope.push(*dst);
                }
            }
            StmtKind::If {
                cond,
                then_body,
                else_body,
            } => {
                check_read(function, scope, *cond)?;
                expect(function, *cond, ScalarType::Bool)?;
                check_region(function, then_body, defined, scope, false)?;
                check_region(function, else_body, defined, scope, false)?;
            }
            StmtKind::For {
                counter,
                start,
                end,
                weight: _,
                body,
            } => {
                check_read(function, scope, *start)?;
                check_read(function, scope, *end)?;
                if !function.is_mutable(*counter) {
                    return Err(format!("loop counter {counter:?} is not mutable"));
                }
                for v in [*counter, *start, *end] {
                    expect(function, v, ScalarType::Int)?;
                }
                check_region(function, body, defined, scope, false)?;
            }
        }
    }
    // Only the top level's definitions stay visible (to the outputs).
    if !top_level {
        scope.truncate(mark);
    }
    Ok(())
}

fn check_op_types(function: &Function, dst: ValueId, op: &Op) -> Result<(), String> {
    let ty = function.ty(dst);
    match op {
        Op::Const(c) => {
            if c.ty() != ty {
                return Err(format!("{dst:?}: constant {c:?} of the wrong type"));
            }
        }
        Op::Global(_) | Op::FootprintOf(_) | Op::ScreenDerivative(..) => {
            expect(function, dst, ScalarType::Float)?
        }
        Op::Param { .. } => {}
        Op::Copy(a) => expect(function, *a, ty)?,
        Op::Unary(unary, a) => {
            let (operand, result) = match unary {
                UnaryOp::NegF => (ScalarType::Float, ScalarType::Float),
                UnaryOp::NegI | UnaryOp::NotI => (ScalarType::Int, ScalarType::Int),
                UnaryOp::Not => (ScalarType::Bool, ScalarType::Bool),
                UnaryOp::IntToFloat => (ScalarType::Int, ScalarType::Float),
                UnaryOp::FloatToInt => (ScalarType::Float, ScalarType::Int),
            };
            expect(function, *a, operand)?;
            expect(function, dst, result)?;
        }
        Op::Binary(binary, a, b) => {
            expect(function, *a, binary.operand_type())?;
            expect(function, *b, binary.operand_type())?;
            expect(function, dst, binary.result_type())?;
        }
        Op::Select(c, a, b) => {
            expect(function, *c, ScalarType::Bool)?;
            expect(function, *a, ty)?;
            expect(function, *b, ty)?;
        }
        Op::Gather { table, index } => {
            expect(function, *index, ScalarType::Int)?;
            if table.is_empty() || table.iter().any(|c| c.ty() != ty) {
                return Err(format!("{dst:?}: gather from a table not all of {ty:?}"));
            }
        }
        Op::Call(intrinsic, args) => {
            if args.len() != intrinsic.arity() {
                return Err(format!("{dst:?}: {intrinsic:?} with {} args", args.len()));
            }
            for &arg in args {
                expect(function, arg, ScalarType::Float)?;
            }
            expect(function, dst, ScalarType::Float)?;
        }
    }
    Ok(())
}
