//! The value types of texl and compile-time constant values.
//!
//! Every typed expression carries a [`Type`]; it is `Copy` so passes can pass
//! it around freely. Arrays are constant tables (spline knots, `const`
//! lookup tables, indexed with `a[i]`), and the record type exists only as
//! the result of a function with named outputs (see [`Type::Record`]).

use std::fmt;

/// The type of the elements of a constant array (spline knots, lookup
/// tables): every value type but `bool`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ArrayElement {
    Int,
    Float,
    Vec2,
    Vec3,
    Color,
}

impl ArrayElement {
    /// The value type of one element.
    pub fn ty(self) -> Type {
        match self {
            ArrayElement::Int => Type::Int,
            ArrayElement::Float => Type::Float,
            ArrayElement::Vec2 => Type::Vec2,
            ArrayElement::Vec3 => Type::Vec3,
            ArrayElement::Color => Type::Color,
        }
    }

    /// The element kind of a value type (`None` for `bool` and the
    /// non-value types).
    pub fn of(ty: Type) -> Option<ArrayElement> {
        Some(match ty {
            Type::Int => ArrayElement::Int,
            Type::Float => ArrayElement::Float,
            Type::Vec2 => ArrayElement::Vec2,
            Type::Vec3 => ArrayElement::Vec3,
            Type::Color => ArrayElement::Color,
            _ => return None,
        })
    }
}

/// A texl value type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Type {
    Bool,
    /// 64-bit signed integer (the VM may use 32 bits; loop counters and octave counts).
    Int,
    /// Floating point (f32 or f64, chosen by the VM at run time).
    Float,
    Vec2,
    Vec3,
    /// Linear RGB colour; distinct from `vec3`, converted only explicitly.
    Color,
    /// An array of constants of one element kind, with its length.
    Array(ArrayElement, u32),
    /// The record of named outputs of the enclosing texture. Only a texture
    /// whose declared result is `-> { name: type, ... }` produces it; the
    /// field names and types are the function's `Output` in the typed AST.
    Record,
    /// The type of statements-as-expressions: an `if` without `else`, a block
    /// without a tail expression, a `for` loop.
    Unit,
}

impl Type {
    /// The number of float components of a numeric vector-like type
    /// (`float` 1, `vec2` 2, `vec3` and `color` 3); `None` otherwise.
    pub fn float_components(self) -> Option<usize> {
        match self {
            Type::Float => Some(1),
            Type::Vec2 => Some(2),
            Type::Vec3 | Type::Color => Some(3),
            _ => None,
        }
    }

    /// True for `vec2`, `vec3` and `color`: the types a float broadcasts to.
    pub fn is_vector_like(self) -> bool {
        matches!(self, Type::Vec2 | Type::Vec3 | Type::Color)
    }

    /// True for the types arithmetic operators accept.
    pub fn is_numeric(self) -> bool {
        matches!(
            self,
            Type::Int | Type::Float | Type::Vec2 | Type::Vec3 | Type::Color
        )
    }

    /// The name as written in source (`float`, `vec3`, …).
    pub fn name(self) -> String {
        self.to_string()
    }
}

impl fmt::Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Type::Bool => write!(f, "bool"),
            Type::Int => write!(f, "int"),
            Type::Float => write!(f, "float"),
            Type::Vec2 => write!(f, "vec2"),
            Type::Vec3 => write!(f, "vec3"),
            Type::Color => write!(f, "color"),
            Type::Array(element, n) => write!(f, "[{}; {n}]", element.ty()),
            Type::Record => write!(f, "record"),
            Type::Unit => write!(f, "()"),
        }
    }
}

/// A value known at compile time: literals, parameter defaults and spline knots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConstValue {
    Bool(bool),
    Int(i64),
    Float(f64),
    Vec2([f64; 2]),
    Vec3([f64; 3]),
    Color([f64; 3]),
}

impl ConstValue {
    pub fn ty(&self) -> Type {
        match self {
            ConstValue::Bool(_) => Type::Bool,
            ConstValue::Int(_) => Type::Int,
            ConstValue::Float(_) => Type::Float,
            ConstValue::Vec2(_) => Type::Vec2,
            ConstValue::Vec3(_) => Type::Vec3,
            ConstValue::Color(_) => Type::Color,
        }
    }
}

impl fmt::Display for ConstValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConstValue::Bool(b) => write!(f, "{b}"),
            ConstValue::Int(i) => write!(f, "{i}"),
            ConstValue::Float(x) => write!(f, "{x:?}"),
            ConstValue::Vec2([x, y]) => write!(f, "vec2({x:?}, {y:?})"),
            ConstValue::Vec3([x, y, z]) => write!(f, "vec3({x:?}, {y:?}, {z:?})"),
            ConstValue::Color([r, g, b]) => write!(f, "rgb({r:?}, {g:?}, {b:?})"),
        }
    }
}
