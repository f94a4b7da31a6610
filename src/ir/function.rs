//! The IR's data: a [`Function`] of structured statements over typed
//! scalar lanes (the shape is described in the `ir` module documentation),
//! and how a source type and a constant map onto lanes.

use crate::lanes::Intrinsic;
use crate::syntax::ast::Span;
use crate::syntax::source::FileId;
use crate::types::{ConstValue, Type};

pub use crate::check::size::MAX_LOOP_TRIPS;

/// A byte range in one of the program's source files, carried by every
/// statement so runtime problems (a loop bound over [`MAX_LOOP_TRIPS`]) point
/// at the line. The file is the one the statement was written in: a user
/// function inlined from an import or the prelude keeps its own file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SourceSpan {
    /// A [`FileId`], as a bare `u32` so the span stays `Default` (the
    /// synthetic statements of the passes have no source).
    pub file: u32,
    pub start: u32,
    pub end: u32,
}

impl SourceSpan {
    pub fn new(file: FileId, span: Span) -> Self {
        SourceSpan {
            file: file.0,
            start: span.start as u32,
            end: span.end as u32,
        }
    }

    pub fn file(self) -> FileId {
        FileId(self.file)
    }

    /// The byte range in [`Self::file`], as diagnostics take it.
    pub fn bytes(self) -> Span {
        Span {
            start: self.start as usize,
            end: self.end as usize,
        }
    }
}

/// A value in a [`Function`]; an index into [`Function::values`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ValueId(pub u32);

impl ValueId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The type of one scalar lane. Vectors and colours are lowered to several
/// `Float` values before they reach the IR.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ScalarType {
    Float,
    Int,
    Bool,
}

/// The scalar type of each lane of a value type.
pub fn lane_types(ty: Type) -> Vec<ScalarType> {
    match ty {
        Type::Bool => vec![ScalarType::Bool],
        Type::Int => vec![ScalarType::Int],
        Type::Float => vec![ScalarType::Float],
        Type::Vec2 => vec![ScalarType::Float; 2],
        Type::Vec3 | Type::Color => vec![ScalarType::Float; 3],
        Type::Array(element, n) => {
            let one = lane_types(element.ty());
            (0..n).flat_map(|_| one.iter().copied()).collect()
        }
        Type::Record | Type::Unit => Vec::new(),
    }
}

/// What the IR knows about one value.
#[derive(Clone, Debug, PartialEq)]
pub struct ValueInfo {
    pub ty: ScalarType,
    /// Assigned possibly more than once (a `let mut`, an `if` result, a loop
    /// counter); see the module documentation.
    pub mutable: bool,
    /// A human-readable name for disassembly (`p.x`, `octave_idx`), if any.
    pub name: Option<String>,
}

/// A compile-time constant of one lane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Constant {
    Float(f64),
    Int(i32),
    Bool(bool),
}

impl Constant {
    pub fn ty(self) -> ScalarType {
        match self {
            Constant::Float(_) => ScalarType::Float,
            Constant::Int(_) => ScalarType::Int,
            Constant::Bool(_) => ScalarType::Bool,
        }
    }
}

/// The lanes of a constant.
pub fn const_lanes(value: &ConstValue) -> Vec<Constant> {
    match *value {
        ConstValue::Bool(b) => vec![Constant::Bool(b)],
        ConstValue::Int(i) => vec![Constant::Int(i as i32)],
        ConstValue::Float(x) => vec![Constant::Float(x)],
        ConstValue::Vec2(v) => v.iter().map(|&x| Constant::Float(x)).collect(),
        ConstValue::Vec3(v) | ConstValue::Color(v) => {
            v.iter().map(|&x| Constant::Float(x)).collect()
        }
    }
}

/// One scalar lane of a shading global, as the renderer provides it per
/// sample. `Footprint` is the sample's size in texture space (the width of
/// the region of P the sample covers), used to band-limit noise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GlobalLane {
    Px,
    Py,
    Pz,
    Nx,
    Ny,
    Nz,
    Ix,
    Iy,
    Iz,
    U,
    V,
    Time,
    Footprint,
    /// The screen-space differentials of P (the change of P to the next
    /// sample in x and in y) and of uv, read only by the code
    /// `autodiff::screen_derivatives` emits for `Dx`/`Dy` and by the
    /// `dPdx`/`dPdy` globals; a renderer fills them only when the program
    /// reads them.
    DPdxX,
    DPdxY,
    DPdxZ,
    DPdyX,
    DPdyY,
    DPdyZ,
    DuDx,
    DvDx,
    DuDy,
    DvDy,
}

impl GlobalLane {
    /// How many global lanes a sample has: the length of every globals array.
    pub const COUNT: usize = 23;

    pub const ALL: [GlobalLane; GlobalLane::COUNT] = [
        GlobalLane::Px,
        GlobalLane::Py,
        GlobalLane::Pz,
        GlobalLane::Nx,
        GlobalLane::Ny,
        GlobalLane::Nz,
        GlobalLane::Ix,
        GlobalLane::Iy,
        GlobalLane::Iz,
        GlobalLane::U,
        GlobalLane::V,
        GlobalLane::Time,
        GlobalLane::Footprint,
        GlobalLane::DPdxX,
        GlobalLane::DPdxY,
        GlobalLane::DPdxZ,
        GlobalLane::DPdyX,
        GlobalLane::DPdyY,
        GlobalLane::DPdyZ,
        GlobalLane::DuDx,
        GlobalLane::DvDx,
        GlobalLane::DuDy,
        GlobalLane::DvDy,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        match self {
            GlobalLane::Px => "P.x",
            GlobalLane::Py => "P.y",
            GlobalLane::Pz => "P.z",
            GlobalLane::Nx => "N.x",
            GlobalLane::Ny => "N.y",
            GlobalLane::Nz => "N.z",
            GlobalLane::Ix => "I.x",
            GlobalLane::Iy => "I.y",
            GlobalLane::Iz => "I.z",
            GlobalLane::U => "uv.x",
            GlobalLane::V => "uv.y",
            GlobalLane::Time => "time",
            GlobalLane::Footprint => "footprint",
            GlobalLane::DPdxX => "dPdx.x",
            GlobalLane::DPdxY => "dPdx.y",
            GlobalLane::DPdxZ => "dPdx.z",
            GlobalLane::DPdyX => "dPdy.x",
            GlobalLane::DPdyY => "dPdy.y",
            GlobalLane::DPdyZ => "dPdy.z",
            GlobalLane::DuDx => "Dx(uv).x",
            GlobalLane::DvDx => "Dx(uv).y",
            GlobalLane::DuDy => "Dy(uv).x",
            GlobalLane::DvDy => "Dy(uv).y",
        }
    }
}

/// Operators with one operand. The suffix names the operand type.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `-a` on floats.
    NegF,
    /// `-a` on ints, wrapping (`-i32::MIN == i32::MIN`).
    NegI,
    /// `!a`.
    Not,
    /// `~a`: the bitwise complement of an int.
    NotI,
    /// int → float, exact for |a| < 2^24 in f32 and always in f64.
    IntToFloat,
    /// float → int, truncating toward zero and saturating; NaN → 0
    /// (Rust's `as` semantics, deterministic on every platform).
    FloatToInt,
}

/// Operators with two operands. Float arithmetic is IEEE except division,
/// and int arithmetic wraps; see `fold::eval_binary` for the exact rules.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    AddF,
    SubF,
    MulF,
    /// `a / b`, and 0 when `b == 0` (OSL's rule: a texture never produces
    /// infinities from a degenerate division).
    DivF,
    AddI,
    SubI,
    MulI,
    /// `a / b` truncating, 0 when `b == 0`, wrapping for `i32::MIN / -1`.
    DivI,
    /// `a % b` with the sign of `a`, 0 when `b == 0`.
    RemI,
    /// Bitwise and, or, xor of ints.
    AndI,
    OrI,
    XorI,
    /// `a << b` and `a >> b` (arithmetic), the count taken modulo 32
    /// (`lanes::shift_left`, `lanes::shift_right`).
    ShlI,
    ShrI,
    LtF,
    LeF,
    GtF,
    GeF,
    EqF,
    NeF,
    LtI,
    LeI,
    GtI,
    GeI,
    EqI,
    NeI,
    And,
    Or,
    EqB,
    NeB,
}

impl BinaryOp {
    /// The type of both operands.
    pub fn operand_type(self) -> ScalarType {
        use BinaryOp::*;
        match self {
            AddF | SubF | MulF | DivF | LtF | LeF | GtF | GeF | EqF | NeF => ScalarType::Float,
            AddI | SubI | MulI | DivI | RemI | AndI | OrI | XorI | ShlI | ShrI | LtI | LeI
            | GtI | GeI | EqI | NeI => ScalarType::Int,
            And | Or | EqB | NeB => ScalarType::Bool,
        }
    }

    /// The type of the result.
    pub fn result_type(self) -> ScalarType {
        use BinaryOp::*;
        match self {
            AddF | SubF | MulF | DivF => ScalarType::Float,
            AddI | SubI | MulI | DivI | RemI | AndI | OrI | XorI | ShlI | ShrI => ScalarType::Int,
            _ => ScalarType::Bool,
        }
    }

    /// `a op b == b op a`, used by CSE to canonicalise operand order.
    pub fn is_commutative(self) -> bool {
        use BinaryOp::*;
        matches!(
            self,
            AddF | MulF
                | AddI
                | MulI
                | AndI
                | OrI
                | XorI
                | EqF
                | NeF
                | EqI
                | NeI
                | And
                | Or
                | EqB
                | NeB
        )
    }
}

/// The right-hand side of a definition.
#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    Const(Constant),
    Global(GlobalLane),
    /// Lane `lane` of parameter `param` (an index into [`Function::params`]).
    Param {
        param: u32,
        lane: u32,
    },
    Copy(ValueId),
    Unary(UnaryOp, ValueId),
    Binary(BinaryOp, ValueId, ValueId),
    /// `cond ? a : b`, lane by lane.
    Select(ValueId, ValueId, ValueId),
    Call(Intrinsic, Vec<ValueId>),
    /// The footprint (width of the region covered by the sample) of a float
    /// value; replaced by real computations in `footprint::propagate`.
    FootprintOf(ValueId),
    /// `table[gather_index(index, table.len())]`: one lane of a constant
    /// array read at an int index, clamped into the table (`a[i]`). The
    /// elements all have one scalar type, the result's; a `vec3` table is
    /// three of these, one per component.
    Gather {
        /// Shared by every read of the same table (`Arc` identity is what
        /// CSE and the emitter key a table by).
        table: std::sync::Arc<[Constant]>,
        index: ValueId,
    },
    /// The derivative of a float value along a screen axis (`Dx`, `Dy`);
    /// replaced by real computations in `autodiff::screen_derivatives`.
    ScreenDerivative(ScreenAxis, ValueId),
}

/// The two screen axes a sample's differentials are measured along.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ScreenAxis {
    X,
    Y,
}

pub use crate::lanes::gather_index;

impl Op {
    /// Every value this operation reads, in order.
    pub fn operands(&self) -> Vec<ValueId> {
        match self {
            Op::Const(_) | Op::Global(_) | Op::Param { .. } => Vec::new(),
            Op::Copy(a) | Op::Unary(_, a) | Op::FootprintOf(a) | Op::ScreenDerivative(_, a) => {
                vec![*a]
            }
            Op::Gather { index, .. } => vec![*index],
            Op::Binary(_, a, b) => vec![*a, *b],
            Op::Select(c, a, b) => vec![*c, *a, *b],
            Op::Call(_, args) => args.clone(),
        }
    }

    /// Rewrite every operand through `f`.
    pub fn map_operands(&mut self, mut f: impl FnMut(ValueId) -> ValueId) {
        match self {
            Op::Const(_) | Op::Global(_) | Op::Param { .. } => {}
            Op::Copy(a) | Op::Unary(_, a) | Op::FootprintOf(a) | Op::ScreenDerivative(_, a) => {
                *a = f(*a)
            }
            Op::Gather { index, .. } => *index = f(*index),
            Op::Binary(_, a, b) => {
                *a = f(*a);
                *b = f(*b);
            }
            Op::Select(c, a, b) => {
                *c = f(*c);
                *a = f(*a);
                *b = f(*b);
            }
            Op::Call(_, args) => {
                for arg in args.iter_mut() {
                    *arg = f(*arg);
                }
            }
        }
    }
}

/// A statement and the source span it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    pub kind: StmtKind,
    pub span: SourceSpan,
}

#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    /// `dst = op`. For SSA temporaries this is the only definition.
    Def { dst: ValueId, op: Op },
    /// Run `then_body` in the lanes where `cond` holds and `else_body` in the
    /// others. Only mutable variables carry values out of either body.
    If {
        cond: ValueId,
        then_body: Vec<Stmt>,
        else_body: Vec<Stmt>,
    },
    /// `for counter in start..end { body }`: `counter` is a mutable int set
    /// to `start`, the body runs while `counter < end` and `counter` then
    /// increases by one. `start` and `end` are evaluated once, before the
    /// loop. A trip count above [`MAX_LOOP_TRIPS`] is a runtime error, and
    /// each lane entering the loop is charged its trips × `weight` against
    /// the per-sample work budget (`check::size`).
    For {
        counter: ValueId,
        start: ValueId,
        end: ValueId,
        /// The loop body's size in the typed program (`check::size::loop_weight`).
        weight: u64,
        body: Vec<Stmt>,
    },
}

/// The type and lanes of a texture parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamInfo {
    pub name: String,
    /// The source type name (`float`, `int`, `bool`, `vec3`, `color`, ...).
    pub type_name: String,
    /// The scalar type of each lane (1 for scalars, 2–3 for vectors).
    pub lane_types: Vec<ScalarType>,
    /// The default value, one constant per lane.
    pub default: Vec<Constant>,
    /// The declared `in low..high` (both included) of an `int` or `float`
    /// parameter; binding a value outside it is an error.
    pub range: Option<[Constant; 2]>,
    /// A mode parameter's choices: its one `int` lane is the index of one,
    /// and a scene or `--set` names it (`profile = "saw"`).
    pub choices: Option<Vec<String>>,
}

/// One output of a texture: the unnamed result (`name` empty) or a record
/// field, with the values holding its lanes at the end of the function.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputInfo {
    pub name: String,
    /// The source type name (`float`, `color`, ...).
    pub type_name: String,
    pub lanes: Vec<ValueId>,
}

/// A lowered texture: the unit the passes and the emitter work on.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Function {
    pub name: String,
    pub values: Vec<ValueInfo>,
    pub params: Vec<ParamInfo>,
    pub body: Vec<Stmt>,
    pub outputs: Vec<OutputInfo>,
}

impl Function {
    pub fn new(name: impl Into<String>) -> Self {
        Function {
            name: name.into(),
            ..Function::default()
        }
    }

    pub fn ty(&self, value: ValueId) -> ScalarType {
        self.values[value.index()].ty
    }

    pub fn is_mutable(&self, value: ValueId) -> bool {
        self.values[value.index()].mutable
    }

    /// A fresh SSA temporary.
    pub fn new_value(&mut self, ty: ScalarType) -> ValueId {
        self.values.push(ValueInfo {
            ty,
            mutable: false,
            name: None,
        });
        ValueId(self.values.len() as u32 - 1)
    }

    /// A fresh mutable variable (assign it with `Builder::assign`).
    pub fn new_variable(&mut self, ty: ScalarType, name: Option<String>) -> ValueId {
        self.values.push(ValueInfo {
            ty,
            mutable: true,
            name,
        });
        ValueId(self.values.len() as u32 - 1)
    }

    /// The number of definitions, counted through every nested body: the
    /// "instruction count" `texl disasm` reports before and after passes.
    pub fn count_defs(&self) -> usize {
        fn count(body: &[Stmt]) -> usize {
            body.iter()
                .map(|stmt| match &stmt.kind {
                    StmtKind::Def { .. } => 1,
                    StmtKind::If {
                        then_body,
                        else_body,
                        ..
                    } => 1 + count(then_body) + count(else_body),
                    StmtKind::For { body, .. } => 1 + count(body),
                })
                .sum()
        }
        count(&self.body)
    }

    /// How many calls of each intrinsic the function makes (statically).
    pub fn count_calls(&self, pred: impl Fn(Intrinsic) -> bool) -> usize {
        fn count(body: &[Stmt], pred: &dyn Fn(Intrinsic) -> bool) -> usize {
            body.iter()
                .map(|stmt| match &stmt.kind {
                    StmtKind::Def {
                        op: Op::Call(intrinsic, _),
                        ..
                    } => usize::from(pred(*intrinsic)),
                    StmtKind::Def { .. } => 0,
                    StmtKind::If {
                        then_body,
                        else_body,
                        ..
                    } => count(then_body, pred) + count(else_body, pred),
                    StmtKind::For { body, .. } => count(body, pred),
                })
                .sum()
        }
        count(&self.body, &pred)
    }
}
