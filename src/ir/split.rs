//! Split texture coordinates: which noise calls can take their point as an
//! exact per-batch origin plus a per-lane offset.
//!
//! A renderer far from the origin hands the VM `P = O + o`: `O` exact
//! (f64, one per batch) and `o` small (the lanes). The VM then runs the
//! program on the offsets `o`, so every value computed from P lacks its
//! share of `O`. For a value affine in P with constant coefficients,
//! `v = a · P + w` (`w` independent of P), that share is `a · O`, one f64
//! dot product per batch; a noise call whose coordinates are all such
//! values takes the lattice cell from `a · O` and the fraction from the
//! lanes (`noise::split`). This pass finds, for each value, its row `a`
//! (through `+`, `−`, negation, multiplication and division by constants,
//! copies, swizzles — the IR is scalar lanes, so a swizzle is a copy — and
//! selects whose arms agree) and lists the noise calls with their rows.
//!
//! Any other use of a P-dependent value (a comparison, `sin(P.x)`, an
//! output, a product of two P-dependent values, an automatic-
//! differentiation partial) needs the full point, which f32 offsets do not
//! give: the plan then says why ([`SplitPlan::Promote`]), and the texture
//! is evaluated with P promoted to f64 (`O + o` widened) instead. With a
//! zero origin none of this runs: the program is the plain one.

use std::collections::HashMap;

use super::function::{
    BinaryOp, Constant, Function, GlobalLane, Op, SourceSpan, Stmt, StmtKind, UnaryOp, ValueId,
};
use crate::lanes::Intrinsic;
use crate::lanes::noise_calls::SplitForm;

/// The coefficients of a value on `(P.x, P.y, P.z)`.
pub type Row = [f64; 3];

/// One noise call that takes a split point.
#[derive(Clone, Debug, PartialEq)]
pub struct SplitCall {
    /// The value the call defines.
    pub call: ValueId,
    /// The row of each coordinate argument (x, y, z, t; zero rows for the
    /// arguments not there or independent of P).
    pub rows: [Row; 4],
}

/// What a far origin does to a function.
#[derive(Clone, Debug, PartialEq)]
pub enum SplitPlan {
    /// P reaches only affine arithmetic and noise coordinates: these calls
    /// take split points (none when P reaches no noise).
    Split(Vec<SplitCall>),
    /// P is used otherwise, first at `span`: evaluate with P in f64.
    Promote { reason: String, span: SourceSpan },
}

/// The split plan of `function` (after the optimiser: parameters folded).
pub fn split_plan(function: &Function) -> SplitPlan {
    let mut analysis = Analysis {
        function,
        shapes: vec![INDEPENDENT; function.values.len()],
        assigned: vec![false; function.values.len()],
        constants: HashMap::new(),
        calls: Vec::new(),
    };
    if let Err(promote) = analysis.region(&function.body) {
        return promote;
    }
    for output in &function.outputs {
        for &lane in &output.lanes {
            if let Err(promote) = analysis.require_independent(lane, "an output") {
                return promote;
            }
        }
    }
    SplitPlan::Split(analysis.calls)
}

/// What the analysis knows of a value: affine in P with coefficients
/// `Row` (zero: independent of P), or a non-affine function of P (`why`,
/// first made at `span`). A non-affine value is harmless until something
/// needs it: it only promotes the function when it reaches an output, a
/// branch, a loop bound or a noise argument, so a footprint term such as
/// `abs(P.x) · 0` costs nothing.
#[derive(Clone, Debug, PartialEq)]
enum Shape {
    Affine(Row),
    NonAffine { why: &'static str, span: SourceSpan },
}

const INDEPENDENT: Shape = Shape::Affine([0.0; 3]);

struct Analysis<'a> {
    function: &'a Function,
    shapes: Vec<Shape>,
    assigned: Vec<bool>,
    constants: HashMap<ValueId, f64>,
    calls: Vec<SplitCall>,
}

fn scale(row: Row, factor: f64) -> Row {
    row.map(|a| a * factor)
}

fn add(a: Row, b: Row, sign: f64) -> Row {
    [a[0] + sign * b[0], a[1] + sign * b[1], a[2] + sign * b[2]]
}

fn promote(what: &str, span: SourceSpan) -> SplitPlan {
    SplitPlan::Promote {
        reason: what.to_string(),
        span,
    }
}

impl Analysis<'_> {
    fn shape(&self, value: ValueId) -> &Shape {
        &self.shapes[value.index()]
    }

    fn is_independent(&self, value: ValueId) -> bool {
        *self.shape(value) == INDEPENDENT
    }

    /// Fails with the reason when `value` depends on P at all: what a
    /// branch, a loop bound, an output or a footprint needs.
    fn require_independent(&self, value: ValueId, use_: &str) -> Result<(), SplitPlan> {
        match self.shape(value) {
            Shape::Affine(row) if *row == [0.0; 3] => Ok(()),
            Shape::Affine(_) => Err(promote(
                &format!("{use_} depends on P"),
                SourceSpan::default(),
            )),
            Shape::NonAffine { why, span } => Err(promote(why, *span)),
        }
    }

    /// Fails when `value` is not affine in P (a noise coordinate).
    fn require_affine(&self, value: ValueId) -> Result<Row, SplitPlan> {
        match self.shape(value) {
            Shape::Affine(row) => Ok(*row),
            Shape::NonAffine { why, span } => Err(promote(why, *span)),
        }
    }

    fn region(&mut self, body: &[Stmt]) -> Result<(), SplitPlan> {
        for stmt in body {
            match &stmt.kind {
                StmtKind::Def { dst, op } => {
                    let shape = self.op_shape(op, *dst, stmt.span)?;
                    let index = dst.index();
                    if self.function.is_mutable(*dst) {
                        if self.assigned[index] && self.shapes[index] != shape {
                            let mixed = Shape::NonAffine {
                                why: "a variable holds P with different coefficients",
                                span: stmt.span,
                            };
                            self.shapes[index] = mixed;
                            continue;
                        }
                        self.assigned[index] = true;
                    } else if let Op::Const(Constant::Float(c)) = op {
                        self.constants.insert(*dst, *c);
                    }
                    self.shapes[index] = shape;
                }
                StmtKind::If {
                    cond,
                    then_body,
                    else_body,
                } => {
                    self.require_independent(*cond, "a branch")?;
                    self.region(then_body)?;
                    self.region(else_body)?;
                }
                StmtKind::For {
                    start, end, body, ..
                } => {
                    self.require_independent(*start, "a loop bound")?;
                    self.require_independent(*end, "a loop bound")?;
                    self.region(body)?;
                }
            }
        }
        Ok(())
    }

    /// The shape of `op`'s result; non-affine when an operand is and the
    /// operation does not cancel P.
    fn op_shape(&mut self, op: &Op, dst: ValueId, span: SourceSpan) -> Result<Shape, SplitPlan> {
        let non_affine = |why| Shape::NonAffine { why, span };
        // The first non-affine operand, if any, makes the result so (it
        // keeps the first reason).
        let tainted = op.operands().into_iter().find_map(|v| match self.shape(v) {
            Shape::NonAffine { .. } => Some(self.shape(v).clone()),
            Shape::Affine(_) => None,
        });
        let row = |v: ValueId| match self.shape(v) {
            Shape::Affine(row) => *row,
            Shape::NonAffine { .. } => [0.0; 3],
        };
        Ok(match op {
            Op::Const(_) | Op::Param { .. } => INDEPENDENT,
            Op::Global(GlobalLane::Px) => Shape::Affine([1.0, 0.0, 0.0]),
            Op::Global(GlobalLane::Py) => Shape::Affine([0.0, 1.0, 0.0]),
            Op::Global(GlobalLane::Pz) => Shape::Affine([0.0, 0.0, 1.0]),
            Op::Global(_) => INDEPENDENT,
            // A product with the constant 0 is 0 whatever P is (for the
            // finite points a renderer shades).
            Op::Binary(BinaryOp::MulF, a, b)
                if self.constants.get(a) == Some(&0.0) || self.constants.get(b) == Some(&0.0) =>
            {
                INDEPENDENT
            }
            Op::Call(intrinsic, args) => self.call(*intrinsic, args, dst, span)?,
            _ if tainted.is_some() => tainted.unwrap_or(INDEPENDENT),
            Op::Copy(a) => Shape::Affine(row(*a)),
            Op::Unary(UnaryOp::NegF, a) => Shape::Affine(scale(row(*a), -1.0)),
            Op::Unary(_, a) if self.is_independent(*a) => INDEPENDENT,
            Op::Unary(..) => non_affine("a conversion of P"),
            Op::Binary(BinaryOp::AddF, a, b) => Shape::Affine(add(row(*a), row(*b), 1.0)),
            Op::Binary(BinaryOp::SubF, a, b) => Shape::Affine(add(row(*a), row(*b), -1.0)),
            Op::Binary(BinaryOp::MulF, a, b) => {
                match (self.is_independent(*a), self.is_independent(*b)) {
                    (true, true) => INDEPENDENT,
                    (false, true) => match self.constants.get(b) {
                        Some(&c) => Shape::Affine(scale(row(*a), c)),
                        None => non_affine("P times a non-constant"),
                    },
                    (true, false) => match self.constants.get(a) {
                        Some(&c) => Shape::Affine(scale(row(*b), c)),
                        None => non_affine("P times a non-constant"),
                    },
                    (false, false) => non_affine("a product of P with itself"),
                }
            }
            Op::Binary(BinaryOp::DivF, a, b) => {
                if !self.is_independent(*b) {
                    non_affine("a division by P")
                } else if self.is_independent(*a) {
                    INDEPENDENT
                } else {
                    match self.constants.get(b) {
                        // `x / 0 = 0` in the language: independent of P.
                        Some(0.0) => INDEPENDENT,
                        Some(&c) => Shape::Affine(row(*a).map(|x| x / c)),
                        None => non_affine("P divided by a non-constant"),
                    }
                }
            }
            Op::Binary(_, a, b) if self.is_independent(*a) && self.is_independent(*b) => {
                INDEPENDENT
            }
            Op::Binary(..) => non_affine("a comparison of P"),
            Op::Select(c, a, b) => {
                if !self.is_independent(*c) {
                    non_affine("a condition on P")
                } else if row(*a) == row(*b) {
                    Shape::Affine(row(*a))
                } else {
                    non_affine("a select between different uses of P")
                }
            }
            Op::Gather { index, .. } if self.is_independent(*index) => INDEPENDENT,
            Op::Gather { .. } => non_affine("a table read at an index computed from P"),
            Op::FootprintOf(a) if self.is_independent(*a) => INDEPENDENT,
            Op::FootprintOf(_) => non_affine("a footprint of P"),
            Op::ScreenDerivative(_, a) if self.is_independent(*a) => INDEPENDENT,
            Op::ScreenDerivative(..) => non_affine("a screen derivative of P"),
        })
    }

    fn call(
        &mut self,
        intrinsic: Intrinsic,
        args: &[ValueId],
        dst: ValueId,
        span: SourceSpan,
    ) -> Result<Shape, SplitPlan> {
        let Some(form) = SplitForm::of(intrinsic) else {
            if args.iter().all(|&a| self.is_independent(a)) {
                return Ok(INDEPENDENT);
            }
            let why = match intrinsic {
                Intrinsic::Partial { .. } => "a derivative of noise of P (bump)",
                _ => "a function of P other than noise",
            };
            return Ok(args
                .iter()
                .find_map(|&a| match self.shape(a) {
                    Shape::NonAffine { .. } => Some(self.shape(a).clone()),
                    Shape::Affine(_) => None,
                })
                .unwrap_or(Shape::NonAffine { why, span }));
        };
        for &footprint in &args[form.dimensions..] {
            self.require_independent(footprint, "a footprint")?;
        }
        let mut rows = [[0.0; 3]; 4];
        for (row, &arg) in rows.iter_mut().zip(&args[..form.dimensions]) {
            *row = self.require_affine(arg)?;
        }
        if rows.iter().any(|row| *row != [0.0; 3]) {
            self.calls.push(SplitCall { call: dst, rows });
        }
        // The split call's value is exact: nothing of it is missing.
        Ok(INDEPENDENT)
    }
}
