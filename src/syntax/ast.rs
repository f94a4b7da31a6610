//! The untyped syntax tree, exactly as written, with a [`Span`] on every node.
//!
//! Parse errors become `Error` nodes (`ItemKind::Error`, `StmtKind::Error`,
//! `ExprKind::Error`) so parsing goes on and one run reports many errors; the
//! checker never sees a tree with error nodes (it refuses to run when the
//! parser reported anything).

/// A byte range `start..end` in one source file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start..self.end
    }
}

impl From<std::ops::Range<usize>> for Span {
    fn from(range: std::ops::Range<usize>) -> Span {
        Span::new(range.start, range.end)
    }
}

/// A name with the span where it is written.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// One source file: its top-level items in order.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Module {
    pub items: Vec<Item>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Item {
    pub kind: ItemKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ItemKind {
    /// `import "path.texl";` — path relative to the importing file.
    Import {
        path: String,
        path_span: Span,
    },
    Function(FunctionDecl),
    /// `const NAME: type = value;`
    Const(ConstDecl),
    Error,
}

/// A named constant: its value is computed when the script is checked.
#[derive(Clone, Debug, PartialEq)]
pub struct ConstDecl {
    pub name: Ident,
    pub ty: TypeExpr,
    pub value: Expr,
}

/// `texture` (an entry point the renderer can call) or `fn` (a helper).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FunctionKind {
    Texture,
    Helper,
}

#[derive(Clone, Debug, PartialEq)]
pub struct FunctionDecl {
    pub kind: FunctionKind,
    pub name: Ident,
    pub params: Vec<Param>,
    pub result: ResultType,
    pub body: Block,
}

/// `name: type = default in low..high` (the default and the range are
/// optional in the grammar; the checker says where each is allowed).
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: Ident,
    pub ty: TypeExpr,
    /// `mode(a, b, c)` in place of a type: the parameter's choices (a mode
    /// parameter; `ty` is then `mode` at the keyword).
    pub choices: Option<Vec<Ident>>,
    pub default: Option<Expr>,
    pub range: Option<ParamRange>,
    pub span: Span,
}

/// `in low..high`: the values a texture parameter may take, both ends
/// included; `span` covers `low..high`.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamRange {
    pub low: Expr,
    pub high: Expr,
    pub span: Span,
}

/// A type as written: a name such as `float` or `vec3` (resolved by the
/// checker), or an array `[name; length]`.
#[derive(Clone, Debug, PartialEq)]
pub struct TypeExpr {
    pub name: String,
    pub span: Span,
    /// `[name; length]`: an array of `length` elements of type `name`.
    pub length: Option<i64>,
}

/// `-> type` or `-> { name: type, ... }`.
#[derive(Clone, Debug, PartialEq)]
pub enum ResultType {
    Single(TypeExpr),
    Record(Vec<(Ident, TypeExpr)>, Span),
}

/// `{ stmt* tail? }`: the tail expression (no `;` after it) is the block's value.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub stmts: Vec<Stmt>,
    pub tail: Option<Box<Expr>>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    pub kind: StmtKind,
    pub span: Span,
}

/// The compound assignment operators; `Set` is plain `=`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AssignOp {
    Set,
    Add,
    Sub,
    Mul,
    Div,
}

#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    /// `let [mut] name [: type] = value;`
    Let {
        mutable: bool,
        name: Ident,
        ty: Option<TypeExpr>,
        value: Expr,
    },
    /// `let { a, b } = f(...);`: the named fields of a function's record
    /// result bound to locals of the same names.
    LetRecord {
        fields: Vec<Ident>,
        value: Expr,
    },
    /// `name op= value;`
    Assign {
        target: Ident,
        op: AssignOp,
        value: Expr,
    },
    /// `for name in start..end { body }` — the half-open integer range.
    For {
        var: Ident,
        start: Expr,
        end: Expr,
        body: Block,
    },
    /// `return [value];`
    Return(Option<Expr>),
    /// `break;`: leave the innermost `for` loop.
    Break,
    /// `continue;`: go on with the innermost `for` loop's next trip.
    Continue,
    /// An expression evaluated for its effects (`expr;`, or a block-like
    /// expression such as `if` standing alone).
    Expr(Expr),
    Error,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `-x`
    Neg,
    /// `!x`
    Not,
    /// `~x`: bitwise complement of an `int`.
    BitNot,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    Add,
    Sub,
    Mul,
    Div,
    /// `%`: integer remainder (truncated, as in Rust).
    Rem,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    /// `&&`, short-circuit.
    And,
    /// `||`, short-circuit.
    Or,
    /// `&` `|` `^` on `int`: bitwise.
    BitAnd,
    BitOr,
    BitXor,
    /// `<<`, `>>` on `int`: the shift count is taken modulo 32; `>>` is
    /// arithmetic (copies the sign bit).
    Shl,
    Shr,
}

impl BinaryOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Add => "+",
            BinaryOp::Sub => "-",
            BinaryOp::Mul => "*",
            BinaryOp::Div => "/",
            BinaryOp::Rem => "%",
            BinaryOp::Eq => "==",
            BinaryOp::Ne => "!=",
            BinaryOp::Lt => "<",
            BinaryOp::Le => "<=",
            BinaryOp::Gt => ">",
            BinaryOp::Ge => ">=",
            BinaryOp::And => "&&",
            BinaryOp::Or => "||",
            BinaryOp::BitAnd => "&",
            BinaryOp::BitOr => "|",
            BinaryOp::BitXor => "^",
            BinaryOp::Shl => "<<",
            BinaryOp::Shr => ">>",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A literal with a `.` or exponent: `1.5`, `.5`, `2.`, `1e-3`.
    Float(f64),
    /// A literal of digits only: `42`.
    Int(i64),
    Bool(bool),
    /// `#rrggbb`, components in [0, 1] (sRGB bytes / 255, taken as linear).
    Color([f64; 3]),
    /// A variable, parameter or global.
    Name(String),
    Unary(UnaryOp, Box<Expr>),
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// `name(args)`: a builtin or a user function.
    Call {
        callee: Ident,
        args: Vec<Expr>,
    },
    /// `base.field`: a swizzle (`.x`, `.xy`, `.rgb`, …).
    Field {
        base: Box<Expr>,
        field: Ident,
    },
    /// `[a, b, ...]`: a constant array (spline knots, lookup tables).
    Array(Vec<Expr>),
    /// `base[index]`: an element of a constant array.
    Index {
        base: Box<Expr>,
        index: Box<Expr>,
    },
    /// `{ name: value, ... }`: the outputs of a record texture.
    Record(Vec<(Ident, Expr)>),
    /// `if cond { ... } else ...`; the else branch is a block or another `if`.
    If {
        cond: Box<Expr>,
        then_branch: Block,
        else_branch: Option<Box<Expr>>,
    },
    Block(Block),
    /// `( expr )`, kept so diagnostics can point at the whole parenthesis.
    Paren(Box<Expr>),
    Error,
}
