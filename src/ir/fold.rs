//! Constant folding: an SSA definition whose operands are all constants
//! becomes a constant, builtins ([`Intrinsic`](crate::lanes::Intrinsic)s)
//! of constant arguments included, plus the algebraic identities that are
//! exact in IEEE arithmetic (`x * 1`, `x - 0`, `x / 1`, `x + -0`, `select`
//! on a constant condition). `x * 0` and `x + 0` are *not* folded: they
//! differ for NaN, infinities and `-0`.
//!
//! Folding always computes in f64, with [`eval_unary`], [`eval_binary`] and
//! [`eval_intrinsic`], the same functions the VM and the evaluator use, so
//! an f64 VM run of the folded program is bit-identical to the unfolded one.
//! (In f32, a folded constant is the f64 result rounded once, which is at
//! least as accurate as computing it in f32.)
//!
//! Mutable variables are never treated as constants here; [`super::promote`]
//! turns the straight-line ones into SSA values first.

use std::collections::HashMap;

use super::{BinaryOp, Constant, Function, Op, Stmt, StmtKind, UnaryOp, ValueId, gather_index};
use crate::lanes::{Real, div_int, eval_intrinsic, rem_int, safe_div, shift_left, shift_right};

/// Fold every foldable definition of `function` in place.
pub fn fold_constants(function: &mut Function) {
    let mut constants: HashMap<ValueId, Constant> = HashMap::new();
    let mut body = std::mem::take(&mut function.body);
    fold_region(function, &mut body, &mut constants);
    function.body = body;
}

fn fold_region(function: &Function, body: &mut [Stmt], constants: &mut HashMap<ValueId, Constant>) {
    for stmt in body.iter_mut() {
        match &mut stmt.kind {
            StmtKind::Def { dst, op } => {
                if function.is_mutable(*dst) {
                    continue;
                }
                if let Some(folded) = fold_op(function, op, constants) {
                    *op = folded;
                }
                if let Op::Const(constant) = op {
                    constants.insert(*dst, *constant);
                }
            }
            StmtKind::If {
                then_body,
                else_body,
                ..
            } => {
                fold_region(function, then_body, constants);
                fold_region(function, else_body, constants);
            }
            StmtKind::For { body, .. } => fold_region(function, body, constants),
        }
    }
}

/// The simplified form of `op`, if it has one.
fn fold_op(function: &Function, op: &Op, constants: &HashMap<ValueId, Constant>) -> Option<Op> {
    let constant = |value: ValueId| -> Option<Constant> {
        if function.is_mutable(value) {
            None
        } else {
            constants.get(&value).copied()
        }
    };
    let float = |value: ValueId| match constant(value) {
        Some(Constant::Float(x)) => Some(x),
        _ => None,
    };
    match op {
        Op::Copy(a) => constant(*a).map(Op::Const),
        Op::Unary(unary, a) => constant(*a).map(|a| Op::Const(eval_unary(*unary, a))),
        Op::Binary(binary, a, b) => {
            if let (Some(ca), Some(cb)) = (constant(*a), constant(*b)) {
                return Some(Op::Const(eval_binary(*binary, ca, cb)));
            }
            // Identities exact for every float, NaN, infinity and -0 included.
            let (fa, fb) = (float(*a), float(*b));
            let is = |x: Option<f64>, bits: f64| x.is_some_and(|x| x.to_bits() == bits.to_bits());
            match binary {
                BinaryOp::MulF if is(fb, 1.0) => Some(Op::Copy(*a)),
                BinaryOp::MulF if is(fa, 1.0) => Some(Op::Copy(*b)),
                BinaryOp::DivF if is(fb, 1.0) => Some(Op::Copy(*a)),
                BinaryOp::SubF if is(fb, 0.0) => Some(Op::Copy(*a)),
                BinaryOp::AddF if is(fb, -0.0) => Some(Op::Copy(*a)),
                BinaryOp::AddF if is(fa, -0.0) => Some(Op::Copy(*b)),
                _ => None,
            }
        }
        Op::Select(cond, a, b) => match constant(*cond) {
            Some(Constant::Bool(true)) => Some(constant(*a).map_or(Op::Copy(*a), Op::Const)),
            Some(Constant::Bool(false)) => Some(constant(*b).map_or(Op::Copy(*b), Op::Const)),
            _ => None,
        },
        Op::Call(intrinsic, args) => {
            let values: Option<Vec<f64>> = args.iter().map(|&arg| float(arg)).collect();
            values.map(|values| Op::Const(Constant::Float(eval_intrinsic(*intrinsic, &values))))
        }
        Op::Gather { table, index } => match constant(*index) {
            Some(Constant::Int(i)) => Some(Op::Const(table[gather_index(i, table.len())])),
            _ => None,
        },
        Op::Const(_)
        | Op::Global(_)
        | Op::Param { .. }
        | Op::FootprintOf(_)
        | Op::ScreenDerivative(..) => None,
    }
}

/// The meaning of a unary operator on a constant (also used by the evaluator).
pub fn eval_unary(op: UnaryOp, a: Constant) -> Constant {
    match (op, a) {
        (UnaryOp::NegF, Constant::Float(x)) => Constant::Float(-x),
        (UnaryOp::NegI, Constant::Int(x)) => Constant::Int(x.wrapping_neg()),
        (UnaryOp::NotI, Constant::Int(x)) => Constant::Int(!x),
        (UnaryOp::Not, Constant::Bool(x)) => Constant::Bool(!x),
        (UnaryOp::IntToFloat, Constant::Int(x)) => Constant::Float(x as f64),
        (UnaryOp::FloatToInt, Constant::Float(x)) => Constant::Int(x as i32),
        (op, a) => panic!("ill-typed IR: {op:?} on {a:?}"),
    }
}

/// `DivF` at any precision: `a / b`, 0 when `b == 0`.
pub fn div_float<R: Real>(a: R, b: R) -> R {
    safe_div(a, b)
}

/// The meaning of a binary operator on constants (also used by the
/// evaluator). Float operations are computed in f64.
pub fn eval_binary(op: BinaryOp, a: Constant, b: Constant) -> Constant {
    use BinaryOp::*;
    use Constant::{Bool, Float, Int};
    match (op, a, b) {
        (AddF, Float(a), Float(b)) => Float(a + b),
        (SubF, Float(a), Float(b)) => Float(a - b),
        (MulF, Float(a), Float(b)) => Float(a * b),
        (DivF, Float(a), Float(b)) => Float(div_float(a, b)),
        (AddI, Int(a), Int(b)) => Int(a.wrapping_add(b)),
        (SubI, Int(a), Int(b)) => Int(a.wrapping_sub(b)),
        (MulI, Int(a), Int(b)) => Int(a.wrapping_mul(b)),
        (DivI, Int(a), Int(b)) => Int(div_int(a, b)),
        (RemI, Int(a), Int(b)) => Int(rem_int(a, b)),
        (AndI, Int(a), Int(b)) => Int(a & b),
        (OrI, Int(a), Int(b)) => Int(a | b),
        (XorI, Int(a), Int(b)) => Int(a ^ b),
        (ShlI, Int(a), Int(b)) => Int(shift_left(a, b)),
        (ShrI, Int(a), Int(b)) => Int(shift_right(a, b)),
        (LtF, Float(a), Float(b)) => Bool(a < b),
        (LeF, Float(a), Float(b)) => Bool(a <= b),
        (GtF, Float(a), Float(b)) => Bool(a > b),
        (GeF, Float(a), Float(b)) => Bool(a >= b),
        (EqF, Float(a), Float(b)) => Bool(a == b),
        (NeF, Float(a), Float(b)) => Bool(a != b),
        (LtI, Int(a), Int(b)) => Bool(a < b),
        (LeI, Int(a), Int(b)) => Bool(a <= b),
        (GtI, Int(a), Int(b)) => Bool(a > b),
        (GeI, Int(a), Int(b)) => Bool(a >= b),
        (EqI, Int(a), Int(b)) => Bool(a == b),
        (NeI, Int(a), Int(b)) => Bool(a != b),
        (And, Bool(a), Bool(b)) => Bool(a && b),
        (Or, Bool(a), Bool(b)) => Bool(a || b),
        (EqB, Bool(a), Bool(b)) => Bool(a == b),
        (NeB, Bool(a), Bool(b)) => Bool(a != b),
        (op, a, b) => panic!("ill-typed IR: {op:?} on {a:?}, {b:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{Builder, GlobalLane, OutputInfo, ScalarType};
    use crate::lanes::Intrinsic;

    fn output(function: &mut Function, lanes: Vec<ValueId>) {
        function.outputs.push(OutputInfo {
            name: String::new(),
            type_name: "float".into(),
            lanes,
        });
    }

    fn def_op(function: &Function, value: ValueId) -> Op {
        fn find(body: &[Stmt], value: ValueId) -> Option<Op> {
            body.iter().find_map(|stmt| match &stmt.kind {
                StmtKind::Def { dst, op } if *dst == value => Some(op.clone()),
                StmtKind::If {
                    then_body,
                    else_body,
                    ..
                } => find(then_body, value).or_else(|| find(else_body, value)),
                StmtKind::For { body, .. } => find(body, value),
                _ => None,
            })
        }
        find(&function.body, value).expect("value is defined")
    }

    #[test]
    fn arithmetic_and_builtins_of_constants_fold() {
        let mut function = Function::new("t");
        let mut b = Builder::new(&mut function);
        let two = b.const_f(2.0);
        let three = b.const_f(3.0);
        let product = b.binary(BinaryOp::MulF, two, three);
        let root = b.call(Intrinsic::Sqrt, vec![product]);
        let noise = b.call(Intrinsic::Noise3, vec![root, two, three]);
        b.finish();
        output(&mut function, vec![noise]);
        fold_constants(&mut function);
        assert_eq!(def_op(&function, product), Op::Const(Constant::Float(6.0)));
        assert_eq!(
            def_op(&function, root),
            Op::Const(Constant::Float(6f64.sqrt()))
        );
        let expected = eval_intrinsic::<f64>(Intrinsic::Noise3, &[6f64.sqrt(), 2.0, 3.0]);
        assert_eq!(
            def_op(&function, noise),
            Op::Const(Constant::Float(expected))
        );
    }

    #[test]
    fn only_exact_identities_fold() {
        let mut function = Function::new("t");
        let mut b = Builder::new(&mut function);
        let x = b.global(GlobalLane::Px);
        let one = b.const_f(1.0);
        let zero = b.const_f(0.0);
        let times_one = b.binary(BinaryOp::MulF, x, one);
        let times_zero = b.binary(BinaryOp::MulF, x, zero);
        let plus_zero = b.binary(BinaryOp::AddF, x, zero);
        let minus_zero = b.binary(BinaryOp::SubF, x, zero);
        b.finish();
        output(
            &mut function,
            vec![times_one, times_zero, plus_zero, minus_zero],
        );
        fold_constants(&mut function);
        assert_eq!(def_op(&function, times_one), Op::Copy(x));
        assert_eq!(def_op(&function, minus_zero), Op::Copy(x));
        // x * 0 is NaN for infinite x, and -0 + 0 is +0: not identities.
        assert_eq!(
            def_op(&function, times_zero),
            Op::Binary(BinaryOp::MulF, x, zero)
        );
        assert_eq!(
            def_op(&function, plus_zero),
            Op::Binary(BinaryOp::AddF, x, zero)
        );
    }

    #[test]
    fn mutable_variables_are_not_constants() {
        let mut function = Function::new("t");
        let variable = function.new_variable(ScalarType::Float, None);
        let mut b = Builder::new(&mut function);
        b.assign(variable, Op::Const(Constant::Float(1.0)));
        let two = b.const_f(2.0);
        let sum = b.binary(BinaryOp::AddF, variable, two);
        b.finish();
        output(&mut function, vec![sum]);
        fold_constants(&mut function);
        assert_eq!(
            def_op(&function, sum),
            Op::Binary(BinaryOp::AddF, variable, two)
        );
    }

    #[test]
    fn integer_arithmetic_wraps_and_division_by_zero_is_zero() {
        use Constant::Int;
        assert_eq!(
            eval_binary(BinaryOp::AddI, Int(i32::MAX), Int(1)),
            Int(i32::MIN)
        );
        assert_eq!(
            eval_binary(BinaryOp::MulI, Int(1 << 16), Int(1 << 16)),
            Int(0)
        );
        assert_eq!(eval_binary(BinaryOp::DivI, Int(7), Int(0)), Int(0));
        assert_eq!(eval_binary(BinaryOp::RemI, Int(7), Int(0)), Int(0));
        assert_eq!(
            eval_binary(BinaryOp::DivI, Int(i32::MIN), Int(-1)),
            Int(i32::MIN)
        );
        assert_eq!(eval_binary(BinaryOp::RemI, Int(i32::MIN), Int(-1)), Int(0));
        assert_eq!(eval_unary(UnaryOp::NegI, Int(i32::MIN)), Int(i32::MIN));
        assert_eq!(eval_unary(UnaryOp::NotI, Int(0)), Int(-1));
        assert_eq!(eval_binary(BinaryOp::ShlI, Int(1), Int(32)), Int(1));
        assert_eq!(eval_binary(BinaryOp::ShlI, Int(1), Int(-1)), Int(i32::MIN));
        assert_eq!(eval_binary(BinaryOp::ShrI, Int(-8), Int(1)), Int(-4));
        assert_eq!(eval_binary(BinaryOp::ShrI, Int(i32::MIN), Int(63)), Int(-1));
        assert_eq!(eval_binary(BinaryOp::XorI, Int(12), Int(10)), Int(6));
        assert_eq!(
            eval_binary(BinaryOp::DivF, Constant::Float(1.0), Constant::Float(0.0)),
            Constant::Float(0.0)
        );
        assert_eq!(
            eval_unary(UnaryOp::FloatToInt, Constant::Float(f64::NAN)),
            Int(0)
        );
        assert_eq!(
            eval_unary(UnaryOp::FloatToInt, Constant::Float(1e30)),
            Int(i32::MAX)
        );
    }
}
