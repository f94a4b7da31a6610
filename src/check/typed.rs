//! The typed AST: the checker's output and the input of the IR lowering and
//! the reference evaluator.
//!
//! **Invariant:** a `Program` is well typed. Every expression carries its
//! [`Type`] and [`Span`]; every name is resolved (locals and parameters to a
//! [`LocalId`] unique within a function, user functions to a [`FunctionId`],
//! globals to [`Global`], builtin calls to one [`BuiltinId`] overload); every
//! implicit conversion is an explicit [`ExprKind::Convert`] node, so the
//! operands of a binary operator always have equal types (comparisons give
//! `bool`). There are no error nodes: a program with errors never gets here.
//! The call graph is acyclic (no recursion), so evaluation terminates given
//! the VM's loop-bound limit.

use crate::builtins::BuiltinId;
pub use crate::syntax::ast::{FunctionKind, Span};
pub use crate::syntax::source::{FileId, SourceFile};
use crate::types::{ConstValue, Type};
use std::sync::Arc;

/// Index of a function in [`Program::functions`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FunctionId(pub u32);

/// Index of a local in its function's [`Function::locals`]. Parameters come
/// first (`LocalId(0)` is the first parameter), then `let` bindings and loop
/// variables in source order. A shadowing `let` gets a fresh id.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LocalId(pub u32);

/// The per-sample inputs a renderer provides (SPEC.md, "Globals").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Global {
    /// `P: vec3` — the shading point in texture space (object space by default).
    P,
    /// `N: vec3` — the unit shading normal, in the same space as `P`.
    N,
    /// `I: vec3` — the unit incident direction, from the eye towards `P`.
    I,
    /// `uv: vec2` — the surface parameterisation (2D texture coordinates).
    Uv,
    /// `time: float` — seconds since the start of the animation.
    Time,
    /// `footprint: float` — the sample's width in texture space (0 = a point).
    Footprint,
    /// `dPdx: vec3`, `dPdy: vec3` — the change of P to the neighbouring
    /// sample along the screen's x and y (0 where unknown, as in `eval`).
    DPdx,
    DPdy,
}

impl Global {
    pub const ALL: [Global; 8] = [
        Global::P,
        Global::N,
        Global::I,
        Global::Uv,
        Global::Time,
        Global::Footprint,
        Global::DPdx,
        Global::DPdy,
    ];

    /// The name a script uses.
    pub fn name(self) -> &'static str {
        match self {
            Global::P => "P",
            Global::N => "N",
            Global::I => "I",
            Global::Uv => "uv",
            Global::Time => "time",
            Global::Footprint => "footprint",
            Global::DPdx => "dPdx",
            Global::DPdy => "dPdy",
        }
    }

    pub fn ty(self) -> Type {
        match self {
            Global::P | Global::N | Global::I | Global::DPdx | Global::DPdy => Type::Vec3,
            Global::Uv => Type::Vec2,
            Global::Time | Global::Footprint => Type::Float,
        }
    }

    pub fn from_name(name: &str) -> Option<Global> {
        Global::ALL.into_iter().find(|g| g.name() == name)
    }
}

/// A checked program: every function reachable from the source file and its
/// imports (including the prelude functions it calls).
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    pub files: Vec<SourceFile>,
    /// Indexed by [`FunctionId`].
    pub functions: Vec<Function>,
    /// The textures declared in the checked file itself (not its imports),
    /// in source order.
    pub textures: Vec<FunctionId>,
    /// Indexed by [`FunctionId`]: the size of each function with every call
    /// inlined, in operations ([`crate::check::size`]).
    pub inlined_sizes: Vec<u64>,
}

impl Program {
    pub fn function(&self, id: FunctionId) -> &Function {
        &self.functions[id.0 as usize]
    }

    /// The texture of that name declared in the checked file.
    pub fn texture(&self, name: &str) -> Option<&Function> {
        self.textures
            .iter()
            .map(|&id| self.function(id))
            .find(|f| f.name == name)
    }

    pub fn file(&self, id: FileId) -> &SourceFile {
        &self.files[id.0 as usize]
    }
}

/// What a function returns.
#[derive(Clone, Debug, PartialEq)]
pub enum Output {
    /// `-> type`
    Single(Type),
    /// `-> { name: type, ... }`, fields in declaration order: a texture's
    /// named outputs, or a helper's record (taken apart by `LetRecord`).
    Record(Vec<OutputField>),
}

impl Output {
    /// The type of the function body's value and of `return` values:
    /// the single type, or [`Type::Record`].
    pub fn value_type(&self) -> Type {
        match self {
            Output::Single(ty) => *ty,
            Output::Record(_) => Type::Record,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct OutputField {
    pub name: String,
    pub ty: Type,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Function {
    pub id: FunctionId,
    pub name: String,
    pub kind: FunctionKind,
    pub file: FileId,
    /// The span of the whole declaration.
    pub span: Span,
    pub params: Vec<Param>,
    pub output: Output,
    /// Every local of the body, indexed by [`LocalId`]; parameters first.
    pub locals: Vec<Local>,
    /// The body; its value (the tail expression) is the result unless a
    /// `return` runs first. Its type is `output.value_type()`, or
    /// [`Type::Unit`] when every path ends in `return`.
    pub body: Block,
}

impl Function {
    pub fn local(&self, id: LocalId) -> &Local {
        &self.locals[id.0 as usize]
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub local: LocalId,
    pub name: String,
    pub ty: Type,
    /// The default, already converted to `ty` (textures only; a helper's
    /// parameters have none).
    pub default: Option<ConstValue>,
    /// `in low..high`: the values the parameter may be bound to, both ends
    /// included, of the parameter's type (`int` or `float` textures only).
    pub range: Option<(ConstValue, ConstValue)>,
    /// A mode parameter's choices, in declaration order: the parameter is an
    /// `int`, the index of the choice (`range` is `0..=choices - 1`).
    pub choices: Option<Vec<String>>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Local {
    pub name: String,
    pub ty: Type,
    /// `let mut` (and loop variables are not mutable by the script).
    pub mutable: bool,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub stmts: Vec<Stmt>,
    /// The block's value; `None` gives [`Type::Unit`].
    pub tail: Option<Box<Expr>>,
    pub ty: Type,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    pub kind: StmtKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    /// Bind a fresh local (its type is `value.ty`).
    Let { local: LocalId, value: Expr },
    /// `let { a, b } = f(...)`: `value` is a [`ExprKind::Call`] of a
    /// function whose output is a record; each binding is the index of a
    /// field of that record (declaration order) and the fresh local it binds.
    LetRecord {
        bindings: Vec<(usize, LocalId)>,
        value: Expr,
    },
    /// Overwrite a mutable local; compound assignments (`+=`) are already
    /// expanded to `local = local + value` with conversions explicit.
    Assign { local: LocalId, value: Expr },
    /// `for var in start..end { body }`: `start` and `end` are `int`, each
    /// evaluated once before the loop; `var` takes start, start+1, …, end-1;
    /// an empty range runs nothing. `body.ty` is `Unit` (its tail, if any, is
    /// evaluated and discarded).
    For {
        var: LocalId,
        start: Expr,
        end: Expr,
        body: Block,
    },
    /// Leave the function with this value (type `output.value_type()`).
    Return(Expr),
    /// Leave the innermost enclosing `for` loop of the same function.
    Break,
    /// End this trip of the innermost enclosing `for` loop of the same
    /// function; the loop goes on with the next.
    Continue,
    /// Evaluate and discard.
    Expr(Expr),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// Arithmetic negation of int, float, vec2, vec3 or color (component-wise).
    Neg,
    /// Logical not of bool.
    Not,
    /// Bitwise complement of int.
    BitNot,
}

/// Binary operators. Both operands have the same type after conversion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `+` `-` `*` `/` on int (wrapping; `/` truncates, `x / 0 = 0`), float,
    /// or component-wise on vec2, vec3, color. Result: the operand type.
    Add,
    Sub,
    Mul,
    Div,
    /// `%` on int only: truncated remainder, `x % 0 = 0`.
    Rem,
    /// `==` `!=` on bool, int or float. Result: bool.
    Eq,
    Ne,
    /// `<` `<=` `>` `>=` on int or float. Result: bool.
    Lt,
    Le,
    Gt,
    Ge,
    /// Short-circuit `&&` and `||` on bool: the right operand is evaluated
    /// only when needed (it has no side effects, so lanes may evaluate it).
    And,
    Or,
    /// `&` `|` `^` on int, bitwise on the two's-complement bits.
    BitAnd,
    BitOr,
    BitXor,
    /// `<<` `>>` on int: the count is taken modulo 32 (`lanes::shift_left`,
    /// `lanes::shift_right`); `>>` is arithmetic.
    Shl,
    Shr,
}

/// An implicit conversion made explicit by the checker.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Conversion {
    /// int → float (exact for |i| < 2^53).
    IntToFloat,
    /// float → vec2, vec3 or color (the target is the node's `ty`): every
    /// component equals the scalar.
    Broadcast,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub ty: Type,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A literal (its type is the value's type).
    Const(ConstValue),
    Local(LocalId),
    Global(Global),
    Unary(UnaryOp, Box<Expr>),
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// The operand converted to this node's `ty`.
    Convert(Conversion, Box<Expr>),
    /// Components of a vec2/vec3/color by index (x=r=0, y=g=1, z=b=2); one
    /// index gives float, two vec2, three vec3 — or color when the base is a
    /// color (SPEC.md §3). Indices are below the base's component count.
    Swizzle {
        base: Box<Expr>,
        components: Vec<u8>,
    },
    /// A user function call; arguments already converted to the parameter types.
    Call {
        function: FunctionId,
        args: Vec<Expr>,
    },
    /// A builtin call; arguments converted to the overload's parameter types.
    Builtin {
        builtin: BuiltinId,
        args: Vec<Expr>,
    },
    /// A constant array: spline knots, or a table (`const`, `let`), every
    /// element of the array's element type. Shared: every use of a named
    /// table holds the one list, so a program's size never multiplies a
    /// table's length by its uses.
    Array(Arc<[ConstValue]>),
    /// `table[index]`: the element at the int `index` clamped into
    /// `0..table.len()` (`ir::gather_index`); the node's type is the
    /// elements'. The table is always constant (the checker resolves the
    /// array being indexed to its elements).
    Index {
        table: Arc<[ConstValue]>,
        index: Box<Expr>,
    },
    /// The outputs of a record texture, in the order of its `Output::Record`
    /// fields (not source order), each converted to its field type.
    Record(Vec<Expr>),
    /// `if` as an expression. Without `else` the type is `Unit`. With `else`
    /// both branches have this node's type, except that a branch which ends
    /// in `return` on every path (it never yields a value) may have any type,
    /// typically `Unit`.
    If {
        cond: Box<Expr>,
        then_branch: Box<Block>,
        else_branch: Option<Box<Block>>,
    },
    Block(Box<Block>),
}

impl Program {
    /// The names of every user and prelude function, for tools.
    pub fn function_names(&self) -> impl Iterator<Item = &str> {
        self.functions.iter().map(|f| f.name.as_str())
    }
}
