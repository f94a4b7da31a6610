//! Lowering: typed AST → IR [`Function`], one texture at a time.
//!
//! - Every value becomes its scalar lanes (`vec3` and `color` three floats,
//!   `vec2` two, records the concatenation of their fields in declaration
//!   order, constant knot arrays their knots' lanes).
//! - User functions are inlined at each call (the call graph is acyclic).
//! - `let` binds the lanes; `let mut` locals become mutable variables; a read
//!   of a mutable local is snapshotted (`copy`) so later assignments do not
//!   change values already read.
//! - `if` with a value assigns mutable result variables in each branch.
//! - `return`: a function containing one gets mutable result variables and a
//!   `done` flag; every statement after one that may return runs under
//!   `if !done`, and a loop body that may return runs under `if !done`.
//! - Band-limited builtins get the footprint of their point argument through
//!   [`super::footprint::point_footprint`].
//! - Ints are 32-bit in the IR (wrapping); integer literals wrap to 32 bits.
//! - Explicit octave counts must be compile-time constants after lowering
//!   (a literal or constant arithmetic); they are clamped to
//!   [0, `MAX_EXPLICIT_OCTAVES`].
//!
//! Builtin calls are lowered in `builtins.rs`, one method per family of the
//! builtin table.

mod builtins;

use std::collections::HashMap;
use std::sync::Arc;

use super::fold::{eval_binary, eval_unary};
use super::{
    BinaryOp as IrBinary, Builder, Constant, Function, GlobalLane, Op, OutputInfo, ParamInfo,
    ScalarType, SourceSpan, UnaryOp as IrUnary, ValueId, const_lanes, gather_index, lane_types,
};
use crate::check::size::loop_weight;
use crate::check::typed::{
    self, BinaryOp, Block, Conversion, Expr, ExprKind, Global, LocalId, Output, StmtKind, UnaryOp,
};
use crate::syntax::source::FileId;
use crate::types::{ConstValue, Type};

/// A lowering failure (a construct the IR cannot express), with its span.
#[derive(Clone, Debug, PartialEq)]
pub struct LowerError {
    pub message: String,
    pub span: SourceSpan,
}

impl std::fmt::Display for LowerError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for LowerError {}

struct Frame {
    /// The file the function being lowered was written in: the spans of an
    /// inlined callee point into its own file.
    file: FileId,
    locals: HashMap<LocalId, Vec<ValueId>>,
    /// `mutable[local]`: declared `let mut`.
    mutable: Vec<bool>,
    /// Result variables and the `done` flag, when the function returns early.
    early_return: Option<(Vec<ValueId>, ValueId)>,
    /// The flags of each enclosing loop of this function, innermost last
    /// (`None` for a loop without `break` or `continue`).
    loops: Vec<Option<LoopFlags>>,
    /// The lanes of this function's result: what a `Type::Record` value in
    /// its body holds (the type itself does not carry its fields).
    result_lanes: Vec<ScalarType>,
}

/// A loop's `break` and `continue`: `skip` is set where this trip is over
/// (statements after one that may leave run under `if !skip`), `broken`
/// where the loop is (each trip starts with `skip = broken`). The loop still
/// runs its trips, as lanes of a batch must, with nothing left to do.
#[derive(Clone, Copy)]
struct LoopFlags {
    skip: ValueId,
    broken: Option<ValueId>,
}

struct Lowerer<'p, 'f> {
    program: &'p typed::Program,
    b: Builder<'f>,
    constants: HashMap<ValueId, Constant>,
    frames: Vec<Frame>,
    /// Per table of the typed program (by the address of its shared list),
    /// the lanes' columns every `Op::Gather` of it shares.
    table_columns: HashMap<usize, Vec<Arc<[Constant]>>>,
}

/// Lower the texture `texture` of `program`.
pub fn lower_texture(
    program: &typed::Program,
    texture: &typed::Function,
) -> Result<Function, LowerError> {
    let mut function = Function::new(texture.name.clone());
    for param in &texture.params {
        let default = param
            .default
            .as_ref()
            .map(const_lanes)
            .unwrap_or_else(|| zero_lanes(param.ty));
        function.params.push(ParamInfo {
            name: param.name.clone(),
            type_name: param.ty.name(),
            lane_types: lane_types(param.ty),
            default,
            range: param
                .range
                .map(|(low, high)| [const_lanes(&low)[0], const_lanes(&high)[0]]),
            choices: param.choices.clone(),
        });
    }
    let outputs: Vec<(String, Type)> = match &texture.output {
        Output::Single(ty) => vec![(String::new(), *ty)],
        Output::Record(fields) => fields.iter().map(|f| (f.name.clone(), f.ty)).collect(),
    };
    let lanes = {
        let mut lowerer = Lowerer {
            program,
            b: Builder::new(&mut function),
            constants: HashMap::new(),
            frames: Vec::new(),
            table_columns: HashMap::new(),
        };
        lowerer.b.span = SourceSpan::new(texture.file, texture.span);
        let mut locals = HashMap::new();
        for (index, param) in texture.params.iter().enumerate() {
            let lanes = lane_types(param.ty)
                .into_iter()
                .enumerate()
                .map(|(lane, ty)| {
                    lowerer.b.def(
                        ty,
                        Op::Param {
                            param: index as u32,
                            lane: lane as u32,
                        },
                    )
                })
                .collect();
            locals.insert(param.local, lanes);
        }
        let lanes = lowerer.function_body(texture, locals)?;
        lowerer.b.finish();
        lanes
    };
    let mut offset = 0;
    for (name, ty) in outputs {
        let n = lane_types(ty).len();
        function.outputs.push(OutputInfo {
            name,
            type_name: ty.name(),
            lanes: lanes[offset..offset + n].to_vec(),
        });
        offset += n;
    }
    Ok(function)
}

fn zero_lanes(ty: Type) -> Vec<Constant> {
    lane_types(ty)
        .into_iter()
        .map(|t| match t {
            ScalarType::Float => Constant::Float(0.0),
            ScalarType::Int => Constant::Int(0),
            ScalarType::Bool => Constant::Bool(false),
        })
        .collect()
}

/// A way out of the straight line of statements: what the flags of the
/// lowering stand for.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Exit {
    /// `return`, anywhere in the function (loops included).
    Return,
    /// `break` of the innermost loop (not inside a nested loop's body).
    Break,
    /// `break` or `continue` of the innermost loop.
    EndOfTrip,
}

impl Exit {
    fn is(self, stmt: &StmtKind) -> bool {
        match self {
            Exit::Return => matches!(stmt, StmtKind::Return(_)),
            Exit::Break => matches!(stmt, StmtKind::Break),
            Exit::EndOfTrip => matches!(stmt, StmtKind::Break | StmtKind::Continue),
        }
    }
}

fn block_may_return(block: &Block) -> bool {
    block_may(block, Exit::Return)
}

fn stmt_may_return(stmt: &typed::Stmt) -> bool {
    stmt_may(stmt, Exit::Return)
}

fn block_may(block: &Block, exit: Exit) -> bool {
    block.stmts.iter().any(|stmt| stmt_may(stmt, exit))
        || block
            .tail
            .as_deref()
            .is_some_and(|tail| expr_may(tail, exit))
}

fn stmt_may(stmt: &typed::Stmt, exit: Exit) -> bool {
    match &stmt.kind {
        kind if exit.is(kind) => true,
        StmtKind::Return(value)
        | StmtKind::Let { value, .. }
        | StmtKind::LetRecord { value, .. }
        | StmtKind::Assign { value, .. }
        | StmtKind::Expr(value) => expr_may(value, exit),
        StmtKind::Break | StmtKind::Continue => false,
        // A nested loop's `break` and `continue` are its own.
        StmtKind::For {
            start, end, body, ..
        } => {
            expr_may(start, exit)
                || expr_may(end, exit)
                || (exit == Exit::Return && block_may(body, exit))
        }
    }
}

fn expr_may(expr: &Expr, exit: Exit) -> bool {
    match &expr.kind {
        ExprKind::Const(_) | ExprKind::Local(_) | ExprKind::Global(_) | ExprKind::Array(_) => false,
        ExprKind::Unary(_, a) | ExprKind::Convert(_, a) | ExprKind::Index { index: a, .. } => {
            expr_may(a, exit)
        }
        ExprKind::Swizzle { base, .. } => expr_may(base, exit),
        ExprKind::Binary(_, a, b) => expr_may(a, exit) || expr_may(b, exit),
        // A call's own returns and loops stay inside the inlined callee.
        ExprKind::Call { args, .. } | ExprKind::Builtin { args, .. } | ExprKind::Record(args) => {
            args.iter().any(|arg| expr_may(arg, exit))
        }
        ExprKind::If {
            cond,
            then_branch,
            else_branch,
        } => {
            expr_may(cond, exit)
                || block_may(then_branch, exit)
                || else_branch
                    .as_deref()
                    .is_some_and(|branch| block_may(branch, exit))
        }
        ExprKind::Block(block) => block_may(block, exit),
    }
}

impl Lowerer<'_, '_> {
    fn frame(&mut self) -> &mut Frame {
        self.frames.last_mut().expect("inside a function")
    }

    /// `span` in the file of the function being lowered.
    fn span_of(&self, span: typed::Span) -> SourceSpan {
        let frame = self.frames.last().expect("inside a function");
        SourceSpan::new(frame.file, span)
    }

    /// The lane types of a value of type `ty` in the function being lowered:
    /// a record is the function's own result record.
    fn value_lane_types(&self, ty: Type) -> Vec<ScalarType> {
        match ty {
            Type::Record => self
                .frames
                .last()
                .expect("inside a function")
                .result_lanes
                .clone(),
            _ => lane_types(ty),
        }
    }

    /// Records `value` as constant when all its `operands` are: what an
    /// explicit octave count needs (`-5`, `2 + 2`), folded by the rules
    /// constant folding uses.
    fn record_folded(
        &mut self,
        value: ValueId,
        fold: impl FnOnce(&[Constant]) -> Option<Constant>,
        operands: &[ValueId],
    ) {
        let known: Option<Vec<Constant>> = operands
            .iter()
            .map(|v| self.constants.get(v).copied())
            .collect();
        if let Some(folded) = known.as_deref().and_then(fold) {
            self.constants.insert(value, folded);
        }
    }

    fn constant(&mut self, c: Constant) -> ValueId {
        let v = self.b.def(c.ty(), Op::Const(c));
        self.constants.insert(v, c);
        v
    }

    fn function_body(
        &mut self,
        function: &typed::Function,
        locals: HashMap<LocalId, Vec<ValueId>>,
    ) -> Result<Vec<ValueId>, LowerError> {
        let result_lanes = output_lane_types(&function.output);
        let early_return = if block_may_return(&function.body) {
            let result = result_lanes
                .iter()
                .copied()
                .map(|ty| self.b.function.new_variable(ty, Some("result".into())))
                .collect();
            let done = self
                .b
                .function
                .new_variable(ScalarType::Bool, Some("done".into()));
            self.b.assign(done, Op::Const(Constant::Bool(false)));
            Some((result, done))
        } else {
            None
        };
        self.frames.push(Frame {
            file: function.file,
            locals,
            mutable: function.locals.iter().map(|l| l.mutable).collect(),
            early_return: early_return.clone(),
            loops: Vec::new(),
            result_lanes,
        });
        let lanes = self.block(&function.body)?;
        let out = match early_return {
            None => lanes,
            Some((result, done)) => {
                // The body's own value, in the lanes no `return` finished.
                if !lanes.is_empty() {
                    let not_done = self.b.unary(IrUnary::Not, done);
                    self.b.begin_region();
                    for (&r, &v) in result.iter().zip(&lanes) {
                        self.b.assign(r, Op::Copy(v));
                    }
                    self.b.begin_region();
                    self.b.end_if(not_done);
                }
                self.snapshot(&result)
            }
        };
        self.frames.pop();
        Ok(out)
    }

    /// SSA copies of the current values of `lanes` (mutable or not).
    fn snapshot(&mut self, lanes: &[ValueId]) -> Vec<ValueId> {
        lanes
            .iter()
            .map(|&v| {
                if self.b.function.is_mutable(v) {
                    let ty = self.b.function.ty(v);
                    self.b.def(ty, Op::Copy(v))
                } else {
                    v
                }
            })
            .collect()
    }

    fn block(&mut self, block: &Block) -> Result<Vec<ValueId>, LowerError> {
        self.block_from(block, 0)
    }

    /// Lower `block.stmts[first..]` and the tail.
    fn block_from(&mut self, block: &Block, first: usize) -> Result<Vec<ValueId>, LowerError> {
        for (index, stmt) in block.stmts.iter().enumerate().skip(first) {
            self.b.span = self.span_of(stmt.span);
            self.stmt(stmt)?;
            let rest_exists = index + 1 < block.stmts.len() || block.tail.is_some();
            if rest_exists && let Some(stop) = self.stop_after(stmt) {
                // The rest of the block runs only where no `return`, `break`
                // or `continue` ran.
                let not_done = self.b.unary(IrUnary::Not, stop);
                self.b.begin_region();
                let lanes = self.block_from(block, index + 1)?;
                let carried: Vec<ValueId> = lanes
                    .iter()
                    .map(|&v| {
                        let ty = self.b.function.ty(v);
                        self.b.function.new_variable(ty, None)
                    })
                    .collect();
                for (&c, &v) in carried.iter().zip(&lanes) {
                    self.b.assign(c, Op::Copy(v));
                }
                self.b.begin_region();
                self.b.end_if(not_done);
                return Ok(self.snapshot(&carried));
            }
        }
        match &block.tail {
            Some(tail) => self.expr(tail),
            None => Ok(Vec::new()),
        }
    }

    /// The flag that is set where the statements after `stmt` must not run
    /// (a `return` ran, or a `break` or `continue` of the innermost loop),
    /// if `stmt` may set one.
    fn stop_after(&mut self, stmt: &typed::Stmt) -> Option<ValueId> {
        let done = self
            .frame()
            .early_return
            .as_ref()
            .map(|(_, done)| *done)
            .filter(|_| stmt_may_return(stmt));
        let skip = self
            .frame()
            .loops
            .last()
            .copied()
            .flatten()
            .map(|flags| flags.skip)
            .filter(|_| stmt_may(stmt, Exit::EndOfTrip));
        match (done, skip) {
            (Some(done), Some(skip)) => Some(self.b.binary(IrBinary::Or, done, skip)),
            (one, other) => one.or(other),
        }
    }

    fn stmt(&mut self, stmt: &typed::Stmt) -> Result<(), LowerError> {
        match &stmt.kind {
            StmtKind::Let { local, value } => {
                let lanes = self.expr(value)?;
                let info = self.current_function_local_mutable(*local);
                let lanes = if info {
                    let vars: Vec<ValueId> = lanes
                        .iter()
                        .map(|&v| {
                            let ty = self.b.function.ty(v);
                            let var = self.b.function.new_variable(ty, None);
                            self.b.assign(var, Op::Copy(v));
                            var
                        })
                        .collect();
                    vars
                } else {
                    lanes
                };
                self.frame().locals.insert(*local, lanes);
            }
            StmtKind::LetRecord { bindings, value } => {
                let lanes = self.expr(value)?;
                let ExprKind::Call { function, .. } = value.kind else {
                    return Err(LowerError {
                        message: "a record binding of something other than a call".into(),
                        span: self.span_of(stmt.span),
                    });
                };
                let Output::Record(fields) = &self.program.function(function).output else {
                    return Err(LowerError {
                        message: "a record binding of a function without a record".into(),
                        span: self.span_of(stmt.span),
                    });
                };
                // Each field's lanes, at its offset in the concatenation.
                let mut offsets = Vec::with_capacity(fields.len());
                let mut offset = 0;
                for field in fields {
                    let n = lane_types(field.ty).len();
                    offsets.push(offset..offset + n);
                    offset += n;
                }
                for &(field, local) in bindings {
                    let field_lanes = lanes[offsets[field].clone()].to_vec();
                    self.frame().locals.insert(local, field_lanes);
                }
            }
            StmtKind::Assign { local, value } => {
                let lanes = self.expr(value)?;
                let vars = self
                    .frame()
                    .locals
                    .get(local)
                    .cloned()
                    .ok_or_else(|| LowerError {
                        message: "assignment to an unbound local".into(),
                        span: self.span_of(stmt.span),
                    })?;
                for (&var, &v) in vars.iter().zip(&lanes) {
                    if self.b.function.is_mutable(var) {
                        self.b.assign(var, Op::Copy(v));
                    }
                }
            }
            StmtKind::For {
                var,
                start,
                end,
                body,
            } => {
                let start = self.expr(start)?[0];
                let end = self.expr(end)?[0];
                let counter = self
                    .b
                    .function
                    .new_variable(ScalarType::Int, Some("i".into()));
                self.frame().locals.insert(*var, vec![counter]);
                self.b.span = self.span_of(stmt.span);
                let flags = block_may(body, Exit::EndOfTrip).then(|| {
                    let broken = block_may(body, Exit::Break).then(|| {
                        let broken = self
                            .b
                            .function
                            .new_variable(ScalarType::Bool, Some("broken".into()));
                        self.b.assign(broken, Op::Const(Constant::Bool(false)));
                        broken
                    });
                    let skip = self
                        .b
                        .function
                        .new_variable(ScalarType::Bool, Some("skip".into()));
                    LoopFlags { skip, broken }
                });
                self.b.begin_region();
                if let Some(flags) = flags {
                    let start_of_trip = match flags.broken {
                        Some(broken) => Op::Copy(broken),
                        None => Op::Const(Constant::Bool(false)),
                    };
                    self.b.assign(flags.skip, start_of_trip);
                }
                // The body runs where no `return` finished the function and
                // no `break` the loop.
                let done = self
                    .frame()
                    .early_return
                    .as_ref()
                    .map(|(_, done)| *done)
                    .filter(|_| block_may_return(body));
                let broken = flags.and_then(|flags| flags.broken);
                let stop = match (done, broken) {
                    (Some(done), Some(broken)) => Some(self.b.binary(IrBinary::Or, done, broken)),
                    (one, other) => one.or(other),
                };
                self.frame().loops.push(flags);
                let lowered = match stop {
                    Some(stop) => {
                        let go = self.b.unary(IrUnary::Not, stop);
                        self.b.begin_region();
                        let lowered = self.block(body);
                        self.b.begin_region();
                        self.b.end_if(go);
                        lowered
                    }
                    None => self.block(body),
                };
                self.frame().loops.pop();
                lowered?;
                self.b.span = self.span_of(stmt.span);
                let weight = loop_weight(body, &self.program.inlined_sizes);
                self.b.end_for(counter, start, end, weight);
            }
            StmtKind::Return(value) => {
                let lanes = self.expr(value)?;
                let (result, done) =
                    self.frame()
                        .early_return
                        .clone()
                        .ok_or_else(|| LowerError {
                            message: "return outside a function".into(),
                            span: self.span_of(stmt.span),
                        })?;
                for (&r, &v) in result.iter().zip(&lanes) {
                    self.b.assign(r, Op::Copy(v));
                }
                self.b.assign(done, Op::Const(Constant::Bool(true)));
            }
            StmtKind::Break | StmtKind::Continue => {
                let flags = self
                    .frame()
                    .loops
                    .last()
                    .copied()
                    .flatten()
                    .ok_or_else(|| LowerError {
                        message: "`break` or `continue` outside a loop".into(),
                        span: self.span_of(stmt.span),
                    })?;
                if let (StmtKind::Break, Some(broken)) = (&stmt.kind, flags.broken) {
                    self.b.assign(broken, Op::Const(Constant::Bool(true)));
                }
                self.b.assign(flags.skip, Op::Const(Constant::Bool(true)));
            }
            StmtKind::Expr(value) => {
                self.expr(value)?;
            }
        }
        Ok(())
    }

    fn current_function_local_mutable(&self, local: LocalId) -> bool {
        self.frames
            .last()
            .is_some_and(|f| f.mutable.get(local.0 as usize).copied().unwrap_or(false))
    }
}

/// The lane types of a function's result (a record's fields concatenated).
pub fn output_lane_types(output: &Output) -> Vec<ScalarType> {
    match output {
        Output::Single(ty) => lane_types(*ty),
        Output::Record(fields) => fields.iter().flat_map(|f| lane_types(f.ty)).collect(),
    }
}

impl Lowerer<'_, '_> {
    fn expr(&mut self, expr: &Expr) -> Result<Vec<ValueId>, LowerError> {
        self.b.span = self.span_of(expr.span);
        let lanes = match &expr.kind {
            ExprKind::Const(value) => const_lanes(value)
                .into_iter()
                .map(|c| self.constant(c))
                .collect(),
            ExprKind::Local(local) => {
                let lanes = self
                    .frame()
                    .locals
                    .get(local)
                    .cloned()
                    .ok_or_else(|| LowerError {
                        message: "read of an unbound local".into(),
                        span: self.span_of(expr.span),
                    })?;
                self.snapshot(&lanes)
            }
            ExprKind::Global(global) => {
                let lanes: &[GlobalLane] = match global {
                    Global::P => &[GlobalLane::Px, GlobalLane::Py, GlobalLane::Pz],
                    Global::N => &[GlobalLane::Nx, GlobalLane::Ny, GlobalLane::Nz],
                    Global::I => &[GlobalLane::Ix, GlobalLane::Iy, GlobalLane::Iz],
                    Global::Uv => &[GlobalLane::U, GlobalLane::V],
                    Global::Time => &[GlobalLane::Time],
                    Global::Footprint => &[GlobalLane::Footprint],
                    Global::DPdx => &[GlobalLane::DPdxX, GlobalLane::DPdxY, GlobalLane::DPdxZ],
                    Global::DPdy => &[GlobalLane::DPdyX, GlobalLane::DPdyY, GlobalLane::DPdyZ],
                };
                lanes.iter().map(|&g| self.b.global(g)).collect()
            }
            ExprKind::Unary(op, a) => {
                let a = self.expr(a)?;
                a.into_iter()
                    .map(|v| {
                        let op = match (op, self.b.function.ty(v)) {
                            (UnaryOp::Not, _) => IrUnary::Not,
                            (UnaryOp::Neg, ScalarType::Int) => IrUnary::NegI,
                            (UnaryOp::Neg, _) => IrUnary::NegF,
                            (UnaryOp::BitNot, _) => IrUnary::NotI,
                        };
                        let value = self.b.unary(op, v);
                        self.record_folded(value, |c| c.first().map(|&a| eval_unary(op, a)), &[v]);
                        value
                    })
                    .collect()
            }
            ExprKind::Binary(op, a, b) => {
                let operand_type = a.ty;
                let a = self.expr(a)?;
                let b = self.expr(b)?;
                let int = operand_type == Type::Int;
                let boolean = operand_type == Type::Bool;
                let ir = match op {
                    BinaryOp::Add if int => IrBinary::AddI,
                    BinaryOp::Sub if int => IrBinary::SubI,
                    BinaryOp::Mul if int => IrBinary::MulI,
                    BinaryOp::Div if int => IrBinary::DivI,
                    BinaryOp::Rem => IrBinary::RemI,
                    BinaryOp::Add => IrBinary::AddF,
                    BinaryOp::Sub => IrBinary::SubF,
                    BinaryOp::Mul => IrBinary::MulF,
                    BinaryOp::Div => IrBinary::DivF,
                    BinaryOp::Eq if boolean => IrBinary::EqB,
                    BinaryOp::Ne if boolean => IrBinary::NeB,
                    BinaryOp::Eq if int => IrBinary::EqI,
                    BinaryOp::Ne if int => IrBinary::NeI,
                    BinaryOp::Lt if int => IrBinary::LtI,
                    BinaryOp::Le if int => IrBinary::LeI,
                    BinaryOp::Gt if int => IrBinary::GtI,
                    BinaryOp::Ge if int => IrBinary::GeI,
                    BinaryOp::Eq => IrBinary::EqF,
                    BinaryOp::Ne => IrBinary::NeF,
                    BinaryOp::Lt => IrBinary::LtF,
                    BinaryOp::Le => IrBinary::LeF,
                    BinaryOp::Gt => IrBinary::GtF,
                    BinaryOp::Ge => IrBinary::GeF,
                    // No side effects, so both operands may be evaluated.
                    BinaryOp::And => IrBinary::And,
                    BinaryOp::Or => IrBinary::Or,
                    BinaryOp::BitAnd => IrBinary::AndI,
                    BinaryOp::BitOr => IrBinary::OrI,
                    BinaryOp::BitXor => IrBinary::XorI,
                    BinaryOp::Shl => IrBinary::ShlI,
                    BinaryOp::Shr => IrBinary::ShrI,
                };
                a.iter()
                    .zip(&b)
                    .map(|(&x, &y)| {
                        let value = self.b.binary(ir, x, y);
                        self.record_folded(value, |c| Some(eval_binary(ir, c[0], c[1])), &[x, y]);
                        value
                    })
                    .collect()
            }
            ExprKind::Convert(Conversion::IntToFloat, a) => {
                let a = self.expr(a)?;
                a.into_iter()
                    .map(|v| self.b.unary(IrUnary::IntToFloat, v))
                    .collect()
            }
            ExprKind::Convert(Conversion::Broadcast, a) => {
                let a = self.expr(a)?;
                vec![a[0]; lane_types(expr.ty).len()]
            }
            ExprKind::Swizzle { base, components } => {
                let base = self.expr(base)?;
                components.iter().map(|&c| base[c as usize]).collect()
            }
            ExprKind::Call { function, args } => {
                let mut arg_lanes = Vec::new();
                for arg in args {
                    arg_lanes.push(self.expr(arg)?);
                }
                let callee = self.program.function(*function);
                let mut locals = HashMap::new();
                for (param, lanes) in callee.params.iter().zip(arg_lanes) {
                    let lanes = if callee.local(param.local).mutable {
                        lanes
                            .iter()
                            .map(|&v| {
                                let ty = self.b.function.ty(v);
                                let var = self.b.function.new_variable(ty, None);
                                self.b.assign(var, Op::Copy(v));
                                var
                            })
                            .collect()
                    } else {
                        lanes
                    };
                    locals.insert(param.local, lanes);
                }
                self.function_body(callee, locals)?
            }
            ExprKind::Builtin { builtin, args } => {
                let mut arg_lanes = Vec::new();
                for arg in args {
                    arg_lanes.push(self.expr(arg)?);
                }
                self.b.span = self.span_of(expr.span);
                self.builtin(*builtin, &arg_lanes, args)?
            }
            ExprKind::Array(values) => values
                .iter()
                .flat_map(const_lanes)
                .collect::<Vec<_>>()
                .into_iter()
                .map(|c| self.constant(c))
                .collect(),
            ExprKind::Record(fields) => {
                let mut lanes = Vec::new();
                for field in fields {
                    lanes.extend(self.expr(field)?);
                }
                lanes
            }
            ExprKind::Index { table, index } => {
                let index = self.expr(index)?[0];
                // One gather per lane of the element, from that lane's
                // column; the columns of a table are built once, shared by
                // all its reads.
                let columns = self
                    .table_columns
                    .entry(Arc::as_ptr(table) as *const ConstValue as usize)
                    .or_insert_with(|| {
                        let rows: Vec<Vec<Constant>> = table.iter().map(const_lanes).collect();
                        let width = rows.first().map_or(0, Vec::len);
                        (0..width)
                            .map(|lane| rows.iter().map(|row| row[lane]).collect())
                            .collect()
                    })
                    .clone();
                columns
                    .into_iter()
                    .map(|column| {
                        let ty = column[0].ty();
                        let value = self.b.def(
                            ty,
                            Op::Gather {
                                table: column.clone(),
                                index,
                            },
                        );
                        // A constant index gives a constant (an octave count).
                        self.record_folded(
                            value,
                            |c| match c[0] {
                                Constant::Int(i) => Some(column[gather_index(i, column.len())]),
                                _ => None,
                            },
                            &[index],
                        );
                        value
                    })
                    .collect()
            }
            ExprKind::If {
                cond,
                then_branch,
                else_branch,
            } => {
                let cond = self.expr(cond)?[0];
                let result: Vec<ValueId> = self
                    .value_lane_types(expr.ty)
                    .into_iter()
                    .map(|ty| self.b.function.new_variable(ty, None))
                    .collect();
                self.b.begin_region();
                let then_lanes = self.block(then_branch)?;
                for (&r, &v) in result.iter().zip(&then_lanes) {
                    self.b.assign(r, Op::Copy(v));
                }
                self.b.begin_region();
                if let Some(else_branch) = else_branch {
                    let else_lanes = self.block(else_branch)?;
                    for (&r, &v) in result.iter().zip(&else_lanes) {
                        self.b.assign(r, Op::Copy(v));
                    }
                }
                self.b.span = self.span_of(expr.span);
                self.b.end_if(cond);
                self.snapshot(&result)
            }
            ExprKind::Block(block) => self.block(block)?,
        };
        Ok(lanes)
    }
}
