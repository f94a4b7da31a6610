//! A plain scalar interpreter of the IR, one sample at a time: the oracle
//! the batched VM and every pass are checked against at the IR level (the
//! tree-walking evaluator in `eval/` is the oracle one level up, for the
//! lowering). It uses the same operator and intrinsic semantics
//! (`crate::lanes`) as everything else.

use super::{
    BinaryOp, Constant, Function, GlobalLane, MAX_LOOP_TRIPS, Op, SourceSpan, Stmt, StmtKind,
    UnaryOp,
};
use crate::lanes::{
    Real, Scalar, div_int, eval_intrinsic, rem_int, safe_div, shift_left, shift_right,
};

/// A loop bound over [`MAX_LOOP_TRIPS`], with the loop's span.
#[derive(Clone, Debug, PartialEq)]
pub struct TripLimitExceeded {
    pub span: SourceSpan,
}

/// Evaluate `function` at one sample; `globals[lane.index()]` gives each
/// global and `params[p][lane]` each parameter lane. Returns the output
/// lanes in order.
pub fn interpret<R: Real>(
    function: &Function,
    globals: &[R; GlobalLane::COUNT],
    params: &[Vec<Constant>],
) -> Result<Vec<R>, TripLimitExceeded> {
    let values = interpret_values(function, globals, params)?;
    Ok(function
        .outputs
        .iter()
        .flat_map(|o| o.lanes.iter().map(|&v| values[v.index()].as_real()))
        .collect())
}

/// [`interpret`], returning every value of the function, indexed by
/// `ValueId`, as the run left it (a value defined in a loop holds its last
/// iteration's), for tools that inspect intermediate results.
pub fn interpret_values<R: Real>(
    function: &Function,
    globals: &[R; GlobalLane::COUNT],
    params: &[Vec<Constant>],
) -> Result<Vec<Scalar<R>>, TripLimitExceeded> {
    let mut values: Vec<Scalar<R>> = function
        .values
        .iter()
        .map(|info| match info.ty {
            super::ScalarType::Float => Scalar::F(R::ZERO),
            super::ScalarType::Int => Scalar::I(0),
            super::ScalarType::Bool => Scalar::B(false),
        })
        .collect();
    run_region(&function.body, globals, params, &mut values)?;
    Ok(values)
}

fn constant<R: Real>(c: Constant) -> Scalar<R> {
    match c {
        Constant::Float(x) => Scalar::F(R::from_f64(x)),
        Constant::Int(i) => Scalar::I(i),
        Constant::Bool(b) => Scalar::B(b),
    }
}

fn run_region<R: Real>(
    body: &[Stmt],
    globals: &[R; GlobalLane::COUNT],
    params: &[Vec<Constant>],
    values: &mut Vec<Scalar<R>>,
) -> Result<(), TripLimitExceeded> {
    for stmt in body {
        match &stmt.kind {
            StmtKind::Def { dst, op } => {
                let value = eval_op(op, globals, params, values);
                values[dst.index()] = value;
            }
            StmtKind::If {
                cond,
                then_body,
                else_body,
            } => {
                let Scalar::B(c) = values[cond.index()] else {
                    panic!("ill-typed condition")
                };
                let body = if c { then_body } else { else_body };
                run_region(body, globals, params, values)?;
            }
            StmtKind::For {
                counter,
                start,
                end,
                weight: _,
                body,
            } => {
                let (Scalar::I(s), Scalar::I(e)) = (values[start.index()], values[end.index()])
                else {
                    panic!("ill-typed loop bounds")
                };
                if e as i64 - s as i64 > MAX_LOOP_TRIPS {
                    return Err(TripLimitExceeded { span: stmt.span });
                }
                values[counter.index()] = Scalar::I(s);
                while let Scalar::I(i) = values[counter.index()]
                    && i < e
                {
                    run_region(body, globals, params, values)?;
                    values[counter.index()] = Scalar::I(i.wrapping_add(1));
                }
            }
        }
    }
    Ok(())
}

fn eval_op<R: Real>(
    op: &Op,
    globals: &[R; GlobalLane::COUNT],
    params: &[Vec<Constant>],
    values: &[Scalar<R>],
) -> Scalar<R> {
    let v = |id: super::ValueId| values[id.index()];
    let f = |id: super::ValueId| match values[id.index()] {
        Scalar::F(x) => x,
        other => panic!("expected float, found {other:?}"),
    };
    let i = |id: super::ValueId| match values[id.index()] {
        Scalar::I(x) => x,
        other => panic!("expected int, found {other:?}"),
    };
    let b = |id: super::ValueId| match values[id.index()] {
        Scalar::B(x) => x,
        other => panic!("expected bool, found {other:?}"),
    };
    match op {
        Op::Const(c) => constant(*c),
        Op::Global(lane) => Scalar::F(globals[lane.index()]),
        Op::Param { param, lane } => constant(params[*param as usize][*lane as usize]),
        Op::Copy(a) => v(*a),
        Op::Unary(unary, a) => match unary {
            UnaryOp::NegF => Scalar::F(-f(*a)),
            UnaryOp::NegI => Scalar::I(i(*a).wrapping_neg()),
            UnaryOp::NotI => Scalar::I(!i(*a)),
            UnaryOp::Not => Scalar::B(!b(*a)),
            UnaryOp::IntToFloat => Scalar::F(R::from_i32(i(*a))),
            UnaryOp::FloatToInt => Scalar::I(f(*a).to_i32_saturating()),
        },
        Op::Binary(binary, x, y) => {
            use BinaryOp::*;
            match binary {
                AddF => Scalar::F(f(*x) + f(*y)),
                SubF => Scalar::F(f(*x) - f(*y)),
                MulF => Scalar::F(f(*x) * f(*y)),
                DivF => Scalar::F(safe_div(f(*x), f(*y))),
                AddI => Scalar::I(i(*x).wrapping_add(i(*y))),
                SubI => Scalar::I(i(*x).wrapping_sub(i(*y))),
                MulI => Scalar::I(i(*x).wrapping_mul(i(*y))),
                DivI => Scalar::I(div_int(i(*x), i(*y))),
                RemI => Scalar::I(rem_int(i(*x), i(*y))),
                AndI => Scalar::I(i(*x) & i(*y)),
                OrI => Scalar::I(i(*x) | i(*y)),
                XorI => Scalar::I(i(*x) ^ i(*y)),
                ShlI => Scalar::I(shift_left(i(*x), i(*y))),
                ShrI => Scalar::I(shift_right(i(*x), i(*y))),
                LtF => Scalar::B(f(*x) < f(*y)),
                LeF => Scalar::B(f(*x) <= f(*y)),
                GtF => Scalar::B(f(*x) > f(*y)),
                GeF => Scalar::B(f(*x) >= f(*y)),
                EqF => Scalar::B(f(*x) == f(*y)),
                NeF => Scalar::B(f(*x) != f(*y)),
                LtI => Scalar::B(i(*x) < i(*y)),
                LeI => Scalar::B(i(*x) <= i(*y)),
                GtI => Scalar::B(i(*x) > i(*y)),
                GeI => Scalar::B(i(*x) >= i(*y)),
                EqI => Scalar::B(i(*x) == i(*y)),
                NeI => Scalar::B(i(*x) != i(*y)),
                And => Scalar::B(b(*x) && b(*y)),
                Or => Scalar::B(b(*x) || b(*y)),
                EqB => Scalar::B(b(*x) == b(*y)),
                NeB => Scalar::B(b(*x) != b(*y)),
            }
        }
        Op::Select(c, x, y) => {
            if b(*c) {
                v(*x)
            } else {
                v(*y)
            }
        }
        Op::Call(intrinsic, args) => {
            let mut buffer = [R::ZERO; 32];
            let mut heap;
            let arguments: &mut [R] = if args.len() <= buffer.len() {
                &mut buffer[..args.len()]
            } else {
                heap = vec![R::ZERO; args.len()];
                &mut heap[..]
            };
            for (slot, &arg) in arguments.iter_mut().zip(args) {
                *slot = f(arg);
            }
            Scalar::F(eval_intrinsic(*intrinsic, arguments))
        }
        Op::Gather { table, index } => {
            constant(table[super::function::gather_index(i(*index), table.len())])
        }
        Op::FootprintOf(_) => panic!("FootprintOf must be propagated before interpretation"),
        Op::ScreenDerivative(..) => {
            panic!("ScreenDerivative must be expanded before interpretation")
        }
    }
}

/// The globals array for [`interpret`] from named lanes (others zero).
pub fn globals_from<R: Real>(pairs: &[(GlobalLane, R)]) -> [R; GlobalLane::COUNT] {
    let mut globals = [R::ZERO; GlobalLane::COUNT];
    for &(lane, value) in pairs {
        globals[lane.index()] = value;
    }
    globals
}
