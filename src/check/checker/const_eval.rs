//! Compile-time evaluation of constant expressions: parameter defaults and
//! the elements of array literals (spline knots).

use crate::builtins::BuiltinId;
use crate::check::typed::*;
use crate::lanes::{gather_index, shift_left, shift_right};
use crate::types::{ConstValue, Type};

/// Evaluate a typed expression at compile time, if it is constant
/// (literals, conversions, arithmetic and constructors of constants).
pub(super) fn const_eval(expr: &Expr) -> Option<ConstValue> {
    fn components(value: ConstValue) -> Option<Vec<f64>> {
        match value {
            ConstValue::Float(x) => Some(vec![x]),
            ConstValue::Vec2(v) => Some(v.to_vec()),
            ConstValue::Vec3(v) | ConstValue::Color(v) => Some(v.to_vec()),
            _ => None,
        }
    }
    fn rebuild(ty: Type, c: &[f64]) -> Option<ConstValue> {
        Some(match ty {
            Type::Float => ConstValue::Float(c[0]),
            Type::Vec2 => ConstValue::Vec2([c[0], c[1]]),
            Type::Vec3 => ConstValue::Vec3([c[0], c[1], c[2]]),
            Type::Color => ConstValue::Color([c[0], c[1], c[2]]),
            _ => return None,
        })
    }
    match &expr.kind {
        ExprKind::Const(value) => Some(*value),
        ExprKind::Index { table, index } => match const_eval(index)? {
            ConstValue::Int(i) => Some(table[gather_index(i as i32, table.len())]),
            _ => None,
        },
        ExprKind::Convert(Conversion::IntToFloat, inner) => match const_eval(inner)? {
            ConstValue::Int(i) => Some(ConstValue::Float(i as f64)),
            _ => None,
        },
        ExprKind::Convert(Conversion::Broadcast, inner) => match const_eval(inner)? {
            ConstValue::Float(x) => rebuild(expr.ty, &[x, x, x]),
            _ => None,
        },
        ExprKind::Unary(UnaryOp::Neg, inner) => match const_eval(inner)? {
            ConstValue::Int(i) => Some(ConstValue::Int(i.wrapping_neg())),
            value => {
                let c: Vec<f64> = components(value)?.iter().map(|x| -x).collect();
                rebuild(expr.ty, &c)
            }
        },
        ExprKind::Unary(UnaryOp::BitNot, inner) => match const_eval(inner)? {
            ConstValue::Int(i) => Some(ConstValue::Int(i64::from(!(i as i32)))),
            _ => None,
        },
        ExprKind::Unary(UnaryOp::Not, inner) => match const_eval(inner)? {
            ConstValue::Bool(b) => Some(ConstValue::Bool(!b)),
            _ => None,
        },
        ExprKind::Binary(op, a, b) => {
            let (a, b) = (const_eval(a)?, const_eval(b)?);
            if let (ConstValue::Int(x), ConstValue::Int(y)) = (a, b) {
                // Integer semantics as the VM defines them: wrapping, x / 0 = 0.
                return Some(ConstValue::Int(match op {
                    BinaryOp::Add => x.wrapping_add(y),
                    BinaryOp::Sub => x.wrapping_sub(y),
                    BinaryOp::Mul => x.wrapping_mul(y),
                    BinaryOp::Div => x.checked_div(y).unwrap_or(0),
                    BinaryOp::Rem => x.checked_rem(y).unwrap_or(0),
                    // On the 32-bit values, as the VM computes them.
                    BinaryOp::BitAnd => i64::from(x as i32 & y as i32),
                    BinaryOp::BitOr => i64::from(x as i32 | y as i32),
                    BinaryOp::BitXor => i64::from(x as i32 ^ y as i32),
                    BinaryOp::Shl => i64::from(shift_left(x as i32, y as i32)),
                    BinaryOp::Shr => i64::from(shift_right(x as i32, y as i32)),
                    _ => return None,
                }));
            }
            let (ca, cb) = (components(a)?, components(b)?);
            let c: Vec<f64> = ca
                .iter()
                .zip(&cb)
                .map(|(x, y)| match op {
                    BinaryOp::Add => Some(x + y),
                    BinaryOp::Sub => Some(x - y),
                    BinaryOp::Mul => Some(x * y),
                    BinaryOp::Div => Some(x / y),
                    _ => None,
                })
                .collect::<Option<Vec<f64>>>()?;
            rebuild(expr.ty, &c)
        }
        ExprKind::Builtin { builtin, args } => {
            let values: Vec<ConstValue> = args.iter().map(const_eval).collect::<Option<_>>()?;
            let floats: Vec<f64> = values
                .iter()
                .map(|v| components(*v))
                .collect::<Option<Vec<Vec<f64>>>>()?
                .concat();
            match builtin {
                BuiltinId::Vec2 => Some(ConstValue::Vec2([floats[0], floats[1]])),
                BuiltinId::Vec3 | BuiltinId::Vec3FromColor => {
                    Some(ConstValue::Vec3([floats[0], floats[1], floats[2]]))
                }
                BuiltinId::Rgb | BuiltinId::ColorFromVec3 => {
                    Some(ConstValue::Color([floats[0], floats[1], floats[2]]))
                }
                _ => None,
            }
        }
        _ => None,
    }
}
