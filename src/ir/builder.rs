//! [`Builder`]: appends statements to a [`Function`], one region at a time.

use super::function::{
    BinaryOp, Constant, Function, GlobalLane, Op, ScalarType, SourceSpan, Stmt, StmtKind, UnaryOp,
    ValueId,
};
use crate::lanes::Intrinsic;

/// Appends statements to a [`Function`], one region at a time. Used by the
/// lowering and by tests that build IR directly.
pub struct Builder<'f> {
    pub function: &'f mut Function,
    regions: Vec<Vec<Stmt>>,
    pub span: SourceSpan,
}

impl<'f> Builder<'f> {
    pub fn new(function: &'f mut Function) -> Self {
        Builder {
            function,
            regions: vec![Vec::new()],
            span: SourceSpan::default(),
        }
    }

    fn push(&mut self, kind: StmtKind) {
        let span = self.span;
        self.regions
            .last_mut()
            .expect("a builder always has an open region")
            .push(Stmt { kind, span });
    }

    /// Define a fresh SSA value of type `ty` as `op`.
    pub fn def(&mut self, ty: ScalarType, op: Op) -> ValueId {
        let dst = self.function.new_value(ty);
        self.push(StmtKind::Def { dst, op });
        dst
    }

    /// Assign `op` to an existing mutable variable.
    pub fn assign(&mut self, variable: ValueId, op: Op) {
        debug_assert!(self.function.is_mutable(variable));
        self.push(StmtKind::Def { dst: variable, op });
    }

    pub fn const_f(&mut self, value: f64) -> ValueId {
        self.def(ScalarType::Float, Op::Const(Constant::Float(value)))
    }

    pub fn const_i(&mut self, value: i32) -> ValueId {
        self.def(ScalarType::Int, Op::Const(Constant::Int(value)))
    }

    pub fn const_b(&mut self, value: bool) -> ValueId {
        self.def(ScalarType::Bool, Op::Const(Constant::Bool(value)))
    }

    pub fn global(&mut self, lane: GlobalLane) -> ValueId {
        self.def(ScalarType::Float, Op::Global(lane))
    }

    pub fn unary(&mut self, op: UnaryOp, a: ValueId) -> ValueId {
        let ty = match op {
            UnaryOp::NegF | UnaryOp::IntToFloat => ScalarType::Float,
            UnaryOp::NegI | UnaryOp::NotI | UnaryOp::FloatToInt => ScalarType::Int,
            UnaryOp::Not => ScalarType::Bool,
        };
        self.def(ty, Op::Unary(op, a))
    }

    pub fn binary(&mut self, op: BinaryOp, a: ValueId, b: ValueId) -> ValueId {
        self.def(op.result_type(), Op::Binary(op, a, b))
    }

    pub fn select(&mut self, cond: ValueId, a: ValueId, b: ValueId) -> ValueId {
        let ty = self.function.ty(a);
        self.def(ty, Op::Select(cond, a, b))
    }

    pub fn call(&mut self, intrinsic: Intrinsic, args: Vec<ValueId>) -> ValueId {
        self.def(ScalarType::Float, Op::Call(intrinsic, args))
    }

    /// Open a nested region; close it with one of the `end_*` methods.
    pub fn begin_region(&mut self) {
        self.regions.push(Vec::new());
    }

    fn pop_region(&mut self) -> Vec<Stmt> {
        assert!(self.regions.len() > 1, "end_* without begin_region");
        self.regions.pop().expect("checked above")
    }

    /// Close the two regions opened since the condition (then, else) and
    /// emit the `if`.
    pub fn end_if(&mut self, cond: ValueId) {
        let else_body = self.pop_region();
        let then_body = self.pop_region();
        self.push(StmtKind::If {
            cond,
            then_body,
            else_body,
        });
    }

    /// Close the region opened for the loop body and emit the `for`.
    pub fn end_for(&mut self, counter: ValueId, start: ValueId, end: ValueId, weight: u64) {
        let body = self.pop_region();
        self.push(StmtKind::For {
            counter,
            start,
            end,
            weight,
            body,
        });
    }

    /// Finish building: the top-level region becomes the function body.
    pub fn finish(mut self) {
        assert_eq!(self.regions.len(), 1, "unclosed region");
        let body = self.regions.pop().expect("checked above");
        self.function.body.extend(body);
    }
}
