//! Footprint lanes for band-limited noise.
//!
//! A band-limited builtin (`turbulence(p)` with no octave count) needs the
//! footprint *of its point argument*: the width of the region of `p` the
//! sample covers. The renderer gives the footprint of `P`; this pass carries
//! it through the arithmetic that computes `p`, and only through that: the
//! lowering emits `FootprintOf(v)` where a footprint is needed, and
//! [`propagate`] computes footprint values for exactly the backward slice
//! of those `v`, nothing else (a texture without band-limited noise pays
//! nothing).
//!
//! # The rule (first-order, on magnitudes)
//!
//! Each float value `v` in the slice gets `fp(v) ≈ |dv|` over the sample,
//! forward-mode differentiation on absolute values:
//!
//! | definition | footprint |
//! |---|---|
//! | constant, parameter, `int → float` | 0 |
//! | `P.x`, `P.y`, `P.z` | the `footprint` global |
//! | other globals (`N`, `I`, `uv`, `time`) | 0 (they are not in P's space) |
//! | `copy a`, `-a`, `abs a`, `fract a`, `clamp(a, ..)` | `fp(a)` |
//! | `a ± b` | `fp(a) + fp(b)` |
//! | `a * b` | `abs(a) fp(b) + abs(b) fp(a)` |
//! | `a / b` | `(abs(b) fp(a) + abs(a) fp(b)) / b²` (0 when b = 0) |
//! | `sin a` / `cos a` | `abs(cos a) fp(a)` / `abs(sin a) fp(a)` |
//! | `sqrt a` | `fp(a) / (2 sqrt a)` (0 when a ≤ 0) |
//! | `exp a` | `exp(a) fp(a)` |
//! | `floor`, `ceil`, `step`, `sign` | 0 (piecewise constant) |
//! | `select(c, a, b)` | `select(c, fp(a), fp(b))` |
//! | anything else (noise, splines, `pow`, ...) | `sum fp(argument)` |
//!
//! A point's footprint (for a vector argument, given per lane) is the
//! largest lane footprint: for `P * 4` that is `4 · footprint`, and for a
//! rotated point it overestimates by at most √3, which band-limits slightly
//! early rather than aliasing.

use std::collections::{HashMap, HashSet};

use super::{
    BinaryOp, Constant, Function, GlobalLane, Op, ScalarType, Stmt, StmtKind, UnaryOp, ValueId,
};
use crate::lanes::Intrinsic;

/// Replace every `FootprintOf(v)` by computed footprint values.
pub fn propagate(function: &mut Function) {
    let mut targets = Vec::new();
    collect_targets(&function.body, &mut targets);
    if targets.is_empty() {
        return;
    }
    let mut defs: HashMap<ValueId, Vec<Op>> = HashMap::new();
    collect_defs(&function.body, &mut defs);
    // The backward slice of the targets.
    let mut slice: HashSet<ValueId> = HashSet::new();
    let mut work = targets.clone();
    while let Some(v) = work.pop() {
        if function.ty(v) != ScalarType::Float || !slice.insert(v) {
            continue;
        }
        for op in defs.get(&v).into_iter().flatten() {
            work.extend(op.operands());
        }
    }
    let mut footprint_of: HashMap<ValueId, ValueId> = HashMap::new();
    let mut slice_sorted: Vec<ValueId> = slice.iter().copied().collect();
    slice_sorted.sort();
    for v in slice_sorted {
        let fp = if function.is_mutable(v) {
            let name = function.values[v.index()]
                .name
                .as_ref()
                .map(|n| format!("fp({n})"));
            function.new_variable(ScalarType::Float, name)
        } else {
            function.new_value(ScalarType::Float)
        };
        footprint_of.insert(v, fp);
    }
    let body = std::mem::take(&mut function.body);
    function.body = rewrite(function, body, &footprint_of);
}

fn collect_targets(body: &[Stmt], out: &mut Vec<ValueId>) {
    for stmt in body {
        match &stmt.kind {
            StmtKind::Def {
                op: Op::FootprintOf(v),
                ..
            } => out.push(*v),
            StmtKind::Def { .. } => {}
            StmtKind::If {
                then_body,
                else_body,
                ..
            } => {
                collect_targets(then_body, out);
                collect_targets(else_body, out);
            }
            StmtKind::For { body, .. } => collect_targets(body, out),
        }
    }
}

fn collect_defs(body: &[Stmt], out: &mut HashMap<ValueId, Vec<Op>>) {
    for stmt in body {
        match &stmt.kind {
            StmtKind::Def { dst, op } => out.entry(*dst).or_default().push(op.clone()),
            StmtKind::If {
                then_body,
                else_body,
                ..
            } => {
                collect_defs(then_body, out);
                collect_defs(else_body, out);
            }
            StmtKind::For { body, .. } => collect_defs(body, out),
        }
    }
}

/// Appends footprint definitions after the statement they follow.
struct Emitter<'a> {
    function: &'a mut Function,
    out: Vec<Stmt>,
    span: super::SourceSpan,
}

impl Emitter<'_> {
    fn def(&mut self, op: Op) -> ValueId {
        let ty = match &op {
            Op::Binary(b, ..) => b.result_type(),
            Op::Const(c) => c.ty(),
            _ => ScalarType::Float,
        };
        let dst = self.function.new_value(ty);
        self.out.push(Stmt {
            kind: StmtKind::Def { dst, op },
            span: self.span,
        });
        dst
    }
    fn zero(&mut self) -> ValueId {
        self.def(Op::Const(Constant::Float(0.0)))
    }
    fn abs(&mut self, a: ValueId) -> ValueId {
        self.def(Op::Call(Intrinsic::Abs, vec![a]))
    }
    fn add(&mut self, a: ValueId, b: ValueId) -> ValueId {
        self.def(Op::Binary(BinaryOp::AddF, a, b))
    }
    fn mul(&mut self, a: ValueId, b: ValueId) -> ValueId {
        self.def(Op::Binary(BinaryOp::MulF, a, b))
    }
    fn div(&mut self, a: ValueId, b: ValueId) -> ValueId {
        self.def(Op::Binary(BinaryOp::DivF, a, b))
    }
    /// `abs(a) * fp`.
    fn scaled(&mut self, a: ValueId, fp: ValueId) -> ValueId {
        let magnitude = self.abs(a);
        self.mul(magnitude, fp)
    }
}

fn rewrite(function: &mut Function, body: Vec<Stmt>, fp: &HashMap<ValueId, ValueId>) -> Vec<Stmt> {
    let mut out = Vec::with_capacity(body.len());
    for stmt in body {
        let span = stmt.span;
        match stmt.kind {
            StmtKind::Def { dst, op } => {
                let op = match op {
                    Op::FootprintOf(v) => match fp.get(&v) {
                        Some(&f) => Op::Copy(f),
                        None => Op::Const(Constant::Float(0.0)),
                    },
                    op => op,
                };
                out.push(Stmt {
                    kind: StmtKind::Def {
                        dst,
                        op: op.clone(),
                    },
                    span,
                });
                if let Some(&fp_dst) = fp.get(&dst) {
                    let mut emitter = Emitter {
                        function,
                        out: Vec::new(),
                        span,
                    };
                    let value = footprint_rule(&mut emitter, &op, fp);
                    let extra = std::mem::take(&mut emitter.out);
                    out.extend(extra);
                    out.push(Stmt {
                        kind: StmtKind::Def {
                            dst: fp_dst,
                            op: Op::Copy(value),
                        },
                        span,
                    });
                }
            }
            StmtKind::If {
                cond,
                then_body,
                else_body,
            } => {
                let then_body = rewrite(function, then_body, fp);
                let else_body = rewrite(function, else_body, fp);
                out.push(Stmt {
                    kind: StmtKind::If {
                        cond,
                        then_body,
                        else_body,
                    },
                    span,
                });
            }
            StmtKind::For {
                counter,
                start,
                end,
                weight,
                body,
            } => {
                let body = rewrite(function, body, fp);
                out.push(Stmt {
                    kind: StmtKind::For {
                        counter,
                        start,
                        end,
                        weight,
                        body,
                    },
                    span,
                });
            }
        }
    }
    out
}

/// The footprint of a value defined by `op`, per the module table.
fn footprint_rule(e: &mut Emitter, op: &Op, fp: &HashMap<ValueId, ValueId>) -> ValueId {
    let of = |e: &mut Emitter, v: ValueId| match fp.get(&v) {
        Some(&f) => f,
        None => e.zero(),
    };
    match op {
        // A table read at an int index is piecewise constant.
        Op::Const(_)
        | Op::Param { .. }
        | Op::FootprintOf(_)
        | Op::Gather { .. }
        | Op::ScreenDerivative(..) => e.zero(),
        Op::Global(GlobalLane::Px | GlobalLane::Py | GlobalLane::Pz) => {
            e.def(Op::Global(GlobalLane::Footprint))
        }
        Op::Global(_) => e.zero(),
        Op::Copy(a) | Op::Unary(UnaryOp::NegF, a) => of(e, *a),
        Op::Unary(..) => e.zero(),
        Op::Binary(BinaryOp::AddF | BinaryOp::SubF, a, b) => {
            let (fa, fb) = (of(e, *a), of(e, *b));
            e.add(fa, fb)
        }
        Op::Binary(BinaryOp::MulF, a, b) => {
            let (fa, fb) = (of(e, *a), of(e, *b));
            let left = e.scaled(*a, fb);
            let right = e.scaled(*b, fa);
            e.add(left, right)
        }
        Op::Binary(BinaryOp::DivF, a, b) => {
            let (fa, fb) = (of(e, *a), of(e, *b));
            let left = e.scaled(*b, fa);
            let right = e.scaled(*a, fb);
            let numerator = e.add(left, right);
            let b_squared = e.mul(*b, *b);
            e.div(numerator, b_squared)
        }
        Op::Binary(..) => e.zero(),
        Op::Select(c, a, b) => {
            let (fa, fb) = (of(e, *a), of(e, *b));
            e.def(Op::Select(*c, fa, fb))
        }
        Op::Call(intrinsic, args) => {
            use Intrinsic::*;
            match intrinsic {
                Sin => {
                    let fa = of(e, args[0]);
                    let slope = e.def(Op::Call(Cos, vec![args[0]]));
                    e.scaled(slope, fa)
                }
                Cos => {
                    let fa = of(e, args[0]);
                    let slope = e.def(Op::Call(Sin, vec![args[0]]));
                    e.scaled(slope, fa)
                }
                Sqrt => {
                    let fa = of(e, args[0]);
                    let root = e.def(Op::Call(Sqrt, vec![args[0]]));
                    let twice = e.add(root, root);
                    e.div(fa, twice)
                }
                Exp => {
                    let fa = of(e, args[0]);
                    let value = e.def(Op::Call(Exp, vec![args[0]]));
                    e.mul(value, fa)
                }
                Abs | Fract | Clamp => of(e, args[0]),
                Floor | Ceil | Step | Sign => e.zero(),
                _ => {
                    let mut sum = of(e, args[0]);
                    for &arg in &args[1..] {
                        let f = of(e, arg);
                        sum = e.add(sum, f);
                    }
                    sum
                }
            }
        }
    }
}

/// The footprint of a point: the largest lane footprint (see the module
/// documentation). Emitted by the lowering before a band-limited call.
pub fn point_footprint(builder: &mut super::Builder, lanes: &[ValueId]) -> ValueId {
    let mut widest = builder.def(ScalarType::Float, Op::FootprintOf(lanes[0]));
    for &lane in &lanes[1..] {
        let fp = builder.def(ScalarType::Float, Op::FootprintOf(lane));
        widest = builder.call(Intrinsic::Max, vec![widest, fp]);
    }
    widest
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{Builder, OutputInfo};

    #[test]
    fn scaled_points_scale_their_footprint_and_nothing_else_pays() {
        let mut function = Function::new("t");
        let mut b = Builder::new(&mut function);
        let x = b.global(GlobalLane::Px);
        let y = b.global(GlobalLane::Py);
        let z = b.global(GlobalLane::Pz);
        let four = b.const_f(4.0);
        let px = b.binary(BinaryOp::MulF, x, four);
        let py = b.binary(BinaryOp::MulF, y, four);
        let pz = b.binary(BinaryOp::MulF, z, four);
        let unrelated = b.call(Intrinsic::Sin, vec![x]);
        let fp = point_footprint(&mut b, &[px, py, pz]);
        let t = b.call(
            Intrinsic::Turbulence3Band { max_octaves: 8 },
            vec![px, py, pz, fp],
        );
        let sum = b.binary(BinaryOp::AddF, t, unrelated);
        b.finish();
        function.outputs.push(OutputInfo {
            name: String::new(),
            type_name: "float".into(),
            lanes: vec![sum, fp],
        });
        propagate(&mut function);
        crate::ir::validate::validate(&function).expect("valid");
        // `sin(x)` is not in the slice: no cosine was emitted for it.
        assert_eq!(function.count_calls(|i| i == Intrinsic::Cos), 0);
        // Evaluate with the VM-independent constant folder: bind the globals.
        let mut folded = function.clone();
        let globals = [
            (GlobalLane::Px, 0.3),
            (GlobalLane::Py, -2.0),
            (GlobalLane::Pz, 5.0),
        ];
        bind_globals(&mut folded.body, &globals, 0.01);
        crate::ir::fold::fold_constants(&mut folded);
        crate::ir::cse::eliminate_common_subexpressions(&mut folded);
        let fp_lane = folded.outputs[0].lanes[1];
        let value = find_const(&folded.body, fp_lane).expect("footprint folds to a constant");
        assert!((value - 0.04).abs() < 1e-15, "fp = {value}");
    }

    fn bind_globals(body: &mut [Stmt], globals: &[(GlobalLane, f64)], footprint: f64) {
        for stmt in body {
            if let StmtKind::Def { op, .. } = &mut stmt.kind
                && let Op::Global(lane) = *op
            {
                let value = if lane == GlobalLane::Footprint {
                    footprint
                } else {
                    globals.iter().find(|g| g.0 == lane).map_or(0.0, |g| g.1)
                };
                *op = Op::Const(Constant::Float(value));
            }
        }
    }

    fn find_const(body: &[Stmt], v: ValueId) -> Option<f64> {
        body.iter().find_map(|s| match &s.kind {
            StmtKind::Def {
                dst,
                op: Op::Const(Constant::Float(x)),
            } if *dst == v => Some(*x),
            _ => None,
        })
    }
}
