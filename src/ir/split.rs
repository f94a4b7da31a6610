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
        rows: vec![[0.0; 3]; function.values.len()],
        assigned: vec![false; function.values.len()],
        constants: HashMap::new(),
        calls: Vec::new(),
    };
    if let Err(promote) = analysis.region(&function.body) {
        return promote;
    }
    for output in &function.outputs {
        for &lane in &output.lanes {
            if analysis.depends(lane) {
                return SplitPlan::Promote {
                    reason: "an output depends on P directly".to_string(),
                    span: SourceSpan::default(),
                };
            }
        }
    }
    SplitPlan::Split(analysis.calls)
}

struct Analysis<'a> {
    function: &'a Function,
    rows: Vec<Row>,
    assigned: Vec<bool>,
    constants: HashMap<ValueId, f64>,
    calls: Vec<SplitCall>,
}

const ZERO: Row = [0.0; 3];

fn scale(row: Row, factor: f64) -> Row {
    row.map(|a| a * factor)
}

impl Analysis<'_> {
    fn depends(&self, value: ValueId) -> bool {
        self.rows[value.index()] != ZERO
    }

    fn row(&self, value: ValueId) -> Row {
        self.rows[value.index()]
    }

    fn region(&mut self, body: &[Stmt]) -> Result<(), SplitPlan> {
        for stmt in body {
            match &stmt.kind {
                StmtKind::Def { dst, op } => {
                    let row = self.op_row(op, *dst, stmt.span)?;
                    let index = dst.index();
                    if self.function.is_mutable(*dst) {
                        if self.assigned[index] && self.rows[index] != row {
                            return Err(promote(
                                "a variable holds P with different coefficients",
                                stmt.span,
                            ));
                        }
                        self.assigned[index] = true;
                    } else if let Op::Const(Constant::Float(c)) = op {
                        self.constants.insert(*dst, *c);
                    }
                    self.rows[index] = row;
                }
                StmtKind::If {
                    then_body,
                    else_body,
                    ..
                } => {
                    self.region(then_body)?;
                    self.region(else_body)?;
                }
                StmtKind::For { body, .. } => self.region(body)?,
            }
        }
        Ok(())
    }

    fn op_row(&mut self, op: &Op, dst: ValueId, span: SourceSpan) -> Result<Row, SplitPlan> {
        Ok(match op {
            Op::Const(_) | Op::Param { .. } => ZERO,
            Op::Global(GlobalLane::Px) => [1.0, 0.0, 0.0],
            Op::Global(GlobalLane::Py) => [0.0, 1.0, 0.0],
            Op::Global(GlobalLane::Pz) => [0.0, 0.0, 1.0],
            Op::Global(_) => ZERO,
            Op::Copy(a) => self.row(*a),
            Op::Unary(UnaryOp::NegF, a) => scale(self.row(*a), -1.0),
            Op::Unary(_, a) => self.independent(&[*a], "a conversion of P", span)?,
            Op::Binary(BinaryOp::AddF, a, b) => add(self.row(*a), self.row(*b), 1.0),
            Op::Binary(BinaryOp::SubF, a, b) => add(self.row(*a), self.row(*b), -1.0),
            Op::Binary(BinaryOp::MulF, a, b) => match (self.depends(*a), self.depends(*b)) {
                (false, false) => ZERO,
                (true, false) => match self.constants.get(b) {
                    Some(&c) => scale(self.row(*a), c),
                    None => return Err(promote("P times a non-constant", span)),
                },
                (false, true) => match self.constants.get(a) {
                    Some(&c) => scale(self.row(*b), c),
                    None => return Err(promote("P times a non-constant", span)),
                },
                (true, true) => return Err(promote("a product of P with itself", span)),
            },
            Op::Binary(BinaryOp::DivF, a, b) => {
                if self.depends(*b) {
                    return Err(promote("a division by P", span));
                }
                match (self.depends(*a), self.constants.get(b)) {
                    (false, _) => ZERO,
                    // `x / 0 = 0` in the language: independent of P.
                    (true, Some(0.0)) => ZERO,
                    (true, Some(&c)) => self.row(*a).map(|x| x / c),
                    (true, None) => return Err(promote("P divided by a non-constant", span)),
                }
            }
            Op::Binary(_, a, b) => self.independent(&[*a, *b], "a comparison of P", span)?,
            Op::Select(c, a, b) => {
                self.independent(&[*c], "a condition on P", span)?;
                if self.row(*a) != self.row(*b) {
                    return Err(promote("a select between different uses of P", span));
                }
                self.row(*a)
            }
            Op::Call(intrinsic, args) => self.call(*intrinsic, args, dst, span)?,
            Op::FootprintOf(a) => self.independent(&[*a], "a footprint of P", span)?,
        })
    }

    /// Zero when none of `values` depends on P, else a promotion.
    fn independent(
        &self,
        values: &[ValueId],
        what: &str,
        span: SourceSpan,
    ) -> Result<Row, SplitPlan> {
        if values.iter().any(|&v| self.depends(v)) {
            Err(promote(what, span))
        } else {
            Ok(ZERO)
        }
    }

    fn call(
        &mut self,
        intrinsic: Intrinsic,
        args: &[ValueId],
        dst: ValueId,
        span: SourceSpan,
    ) -> Result<Row, SplitPlan> {
        let Some(form) = SplitForm::of(intrinsic) else {
            let what = match intrinsic {
                Intrinsic::Partial { .. } => "a derivative of noise of P (bump)",
                _ => "a function of P other than noise",
            };
            return self.independent(args, what, span);
        };
        let coordinates = &args[..form.dimensions];
        self.independent(&args[form.dimensions..], "a footprint of P", span)?;
        if coordinates.iter().any(|&a| self.depends(a)) {
            let mut rows = [ZERO; 4];
            for (row, &arg) in rows.iter_mut().zip(coordinates) {
                *row = self.row(arg);
            }
            self.calls.push(SplitCall { call: dst, rows });
        }
        // The split call's value is exact: nothing of it is missing.
        Ok(ZERO)
    }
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
