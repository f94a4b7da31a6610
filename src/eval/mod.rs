//! The reference evaluator: a plain tree-walking interpreter of the typed
//! AST, one sample at a time, sharing the builtin semantics
//! ([`crate::builtins::scalar`]) with the VM. It is the oracle the VM is
//! tested against: the VM must agree with it bit for bit in f64.
//!
//! Values are lists of scalar lanes, exactly as the IR lowers them, so the
//! arithmetic happens in the same order as in the VM.
//!
//! Band-limited builtins (`turbulence(p)`, `fbm(p)` without an octave
//! count) use the footprint of their point. The evaluator does not track
//! footprints through arithmetic (the VM does, see `ir::footprint`); it
//! uses the sample's `footprint` global unchanged. The two agree exactly at
//! footprint 0 (every octave) — what `texl eval` uses unless asked — and
//! differ only in the octave count otherwise. `filterwidth(x)` is likewise
//! the sample's `footprint` here, so `aastep` and the filtered patterns
//! agree exactly at footprint 0, where they are their unfiltered selves.

pub mod agree;

use std::cell::Cell;
use std::collections::HashMap;

use crate::builtins::cellular::controlled_fractal_kind;
use crate::builtins::periodic::periodic_form;
use crate::builtins::scalar::eval_builtin;
use crate::builtins::{BAND_LIMITED_MAX_OCTAVES, BuiltinId};
use crate::check::size::{charge_loop, loop_weight, over_work_budget_message};
use crate::check::typed::{
    BinaryOp, Block, Conversion, Expr, ExprKind, Function, Global, LocalId, Output, Program,
    StmtKind, UnaryOp,
};
use crate::ir::{Constant, MAX_LOOP_TRIPS, SourceSpan, const_lanes, lane_types};
use crate::lanes::{
    Intrinsic, Real, Scalar, div_int, eval_intrinsic, gather_index, rem_int, safe_div, shift_left,
    shift_right,
};
use crate::syntax::source::FileId;

/// The per-sample inputs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample<R> {
    pub p: [R; 3],
    pub n: [R; 3],
    pub i: [R; 3],
    pub uv: [R; 2],
    pub time: R,
    pub footprint: R,
    /// The screen differentials of P (`dPdx`, `dPdy`).
    pub dpdx: [R; 3],
    pub dpdy: [R; 3],
}

/// A runtime error (a loop over the trip limit) with its span.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalError {
    pub message: String,
    pub span: SourceSpan,
}

enum Flow<R> {
    Return(Vec<Scalar<R>>),
    /// `break` and `continue`, caught by the innermost loop.
    Break,
    Continue,
    Error(EvalError),
}

type Lanes<R> = Vec<Scalar<R>>;

struct Evaluator<'p, R> {
    program: &'p Program,
    sample: Sample<R>,
    /// The file of the function being evaluated, for the spans of errors.
    file: FileId,
    /// The sample's work so far, charged at loop entry like the VM's
    /// (`check::size::charge_loop`).
    work: &'p Cell<u64>,
}

/// Evaluate `texture` at one sample with the given parameter values (one
/// list of lanes per parameter; `None` uses the defaults). Returns the
/// output lanes in order (record fields concatenated).
pub fn evaluate<R: Real>(
    program: &Program,
    texture: &Function,
    params: &[Option<Vec<Constant>>],
    sample: Sample<R>,
) -> Result<Vec<R>, EvalError> {
    let work = Cell::new(0);
    let evaluator = Evaluator {
        program,
        sample,
        file: texture.file,
        work: &work,
    };
    let mut locals: HashMap<LocalId, Lanes<R>> = HashMap::new();
    for (index, param) in texture.params.iter().enumerate() {
        let lanes = match params.get(index).cloned().flatten() {
            Some(lanes) => lanes,
            None => param.default.as_ref().map(const_lanes).unwrap_or_default(),
        };
        locals.insert(param.local, lanes.into_iter().map(constant).collect());
    }
    let lanes = evaluator.call(texture, locals)?;
    let _ = &texture.output as &Output;
    Ok(lanes.into_iter().map(Scalar::as_real).collect())
}

fn constant<R: Real>(c: Constant) -> Scalar<R> {
    match c {
        Constant::Float(x) => Scalar::F(R::from_f64(x)),
        Constant::Int(i) => Scalar::I(i),
        Constant::Bool(b) => Scalar::B(b),
    }
}

impl<R: Real> Evaluator<'_, R> {
    fn call(
        &self,
        function: &Function,
        mut locals: HashMap<LocalId, Lanes<R>>,
    ) -> Result<Lanes<R>, EvalError> {
        let body = Evaluator {
            file: function.file,
            ..*self
        };
        match body.block(&function.body, &mut locals) {
            Ok(lanes) => Ok(lanes),
            Err(Flow::Return(lanes)) => Ok(lanes),
            Err(Flow::Error(e)) => Err(e),
            Err(Flow::Break | Flow::Continue) => {
                unreachable!("the checker keeps `break` and `continue` inside loops")
            }
        }
    }

    fn block(
        &self,
        block: &Block,
        locals: &mut HashMap<LocalId, Lanes<R>>,
    ) -> Result<Lanes<R>, Flow<R>> {
        for stmt in &block.stmts {
            match &stmt.kind {
                StmtKind::Let { local, value } | StmtKind::Assign { local, value } => {
                    let v = self.expr(value, locals)?;
                    locals.insert(*local, v);
                }
                StmtKind::LetRecord { bindings, value } => {
                    let lanes = self.expr(value, locals)?;
                    let ExprKind::Call { function, .. } = value.kind else {
                        unreachable!("the checker binds records only from calls")
                    };
                    let Output::Record(fields) = &self.program.function(function).output else {
                        unreachable!("the checker binds records only of record functions")
                    };
                    let mut starts = Vec::with_capacity(fields.len());
                    let mut offset = 0;
                    for field in fields {
                        starts.push(offset);
                        offset += lane_types(field.ty).len();
                    }
                    for &(field, local) in bindings {
                        let n = lane_types(fields[field].ty).len();
                        let start = starts[field];
                        locals.insert(local, lanes[start..start + n].to_vec());
                    }
                }
                StmtKind::For {
                    var,
                    start,
                    end,
                    body,
                } => {
                    let start = int(self.expr(start, locals)?[0]);
                    let end = int(self.expr(end, locals)?[0]);
                    let trips = end as i64 - start as i64;
                    let message = if trips > MAX_LOOP_TRIPS {
                        Some(format!(
                            "loop would run {trips} times, more than the maximum of {MAX_LOOP_TRIPS}"
                        ))
                    } else {
                        let mut work = self.work.get();
                        let weight = loop_weight(body, &self.program.inlined_sizes);
                        let within = charge_loop(&mut work, trips, weight);
                        self.work.set(work);
                        (!within).then(over_work_budget_message)
                    };
                    if let Some(message) = message {
                        return Err(Flow::Error(EvalError {
                            message,
                            span: SourceSpan::new(self.file, stmt.span),
                        }));
                    }
                    let mut i = start;
                    while i < end {
                        locals.insert(*var, vec![Scalar::I(i)]);
                        match self.block(body, locals) {
                            Ok(_) | Err(Flow::Continue) => {}
                            Err(Flow::Break) => break,
                            Err(flow) => return Err(flow),
                        }
                        i += 1;
                    }
                }
                StmtKind::Return(value) => {
                    let v = self.expr(value, locals)?;
                    return Err(Flow::Return(v));
                }
                StmtKind::Break => return Err(Flow::Break),
                StmtKind::Continue => return Err(Flow::Continue),
                StmtKind::Expr(value) => {
                    self.expr(value, locals)?;
                }
            }
        }
        match &block.tail {
            Some(tail) => self.expr(tail, locals),
            None => Ok(Vec::new()),
        }
    }

    fn expr(
        &self,
        expr: &Expr,
        locals: &mut HashMap<LocalId, Lanes<R>>,
    ) -> Result<Lanes<R>, Flow<R>> {
        Ok(match &expr.kind {
            ExprKind::Const(value) => const_lanes(value).into_iter().map(constant).collect(),
            ExprKind::Local(local) => locals.get(local).cloned().unwrap_or_default(),
            ExprKind::Global(global) => {
                let s = &self.sample;
                let lanes: Vec<R> = match global {
                    Global::P => s.p.to_vec(),
                    Global::N => s.n.to_vec(),
                    Global::I => s.i.to_vec(),
                    Global::Uv => s.uv.to_vec(),
                    Global::Time => vec![s.time],
                    Global::Footprint => vec![s.footprint],
                    Global::DPdx => s.dpdx.to_vec(),
                    Global::DPdy => s.dpdy.to_vec(),
                };
                lanes.into_iter().map(Scalar::F).collect()
            }
            ExprKind::Unary(op, a) => {
                let a = self.expr(a, locals)?;
                a.into_iter()
                    .map(|v| match (op, v) {
                        (UnaryOp::Not, Scalar::B(b)) => Scalar::B(!b),
                        (UnaryOp::BitNot, Scalar::I(i)) => Scalar::I(!i),
                        (UnaryOp::Neg, Scalar::I(i)) => Scalar::I(i.wrapping_neg()),
                        (UnaryOp::Neg, Scalar::F(x)) => Scalar::F(-x),
                        (_, other) => panic!("ill-typed unary operand {other:?}"),
                    })
                    .collect()
            }
            ExprKind::Binary(op, a, b) => {
                let a = self.expr(a, locals)?;
                let b = self.expr(b, locals)?;
                a.into_iter()
                    .zip(b)
                    .map(|(x, y)| binary(*op, x, y))
                    .collect()
            }
            ExprKind::Convert(Conversion::IntToFloat, a) => self
                .expr(a, locals)?
                .into_iter()
                .map(|v| Scalar::F(R::from_i32(int(v))))
                .collect(),
            ExprKind::Convert(Conversion::Broadcast, a) => {
                let a = self.expr(a, locals)?;
                let n = lane_types(expr.ty).len();
                vec![a[0]; n]
            }
            ExprKind::Swizzle { base, components } => {
                let base = self.expr(base, locals)?;
                components.iter().map(|&c| base[c as usize]).collect()
            }
            ExprKind::Call { function, args } => {
                let callee = self.program.function(*function);
                let mut callee_locals = HashMap::new();
                for (param, arg) in callee.params.iter().zip(args) {
                    let v = self.expr(arg, locals)?;
                    callee_locals.insert(param.local, v);
                }
                self.call(callee, callee_locals).map_err(Flow::Error)?
            }
            ExprKind::Builtin { builtin, args } => {
                let mut values = Vec::with_capacity(args.len());
                for arg in args {
                    values.push(self.expr(arg, locals)?);
                }
                self.builtin(*builtin, &values)
            }
            ExprKind::Array(values) => values.iter().flat_map(const_lanes).map(constant).collect(),
            ExprKind::Index { table, index } => {
                let i = int(self.expr(index, locals)?[0]);
                const_lanes(&table[gather_index(i, table.len())])
                    .into_iter()
                    .map(constant)
                    .collect()
            }
            ExprKind::Record(fields) => {
                let mut lanes = Vec::new();
                for field in fields {
                    lanes.extend(self.expr(field, locals)?);
                }
                lanes
            }
            ExprKind::If {
                cond,
                then_branch,
                else_branch,
            } => {
                let c = self.expr(cond, locals)?;
                if matches!(c[0], Scalar::B(true)) {
                    self.block(then_branch, locals)?
                } else if let Some(else_branch) = else_branch {
                    self.block(else_branch, locals)?
                } else {
                    Vec::new()
                }
            }
            ExprKind::Block(block) => self.block(block, locals)?,
        })
    }

    fn builtin(&self, id: BuiltinId, args: &[Lanes<R>]) -> Lanes<R> {
        let f = |s: Scalar<R>| s.as_real();
        let footprint = self.sample.footprint;
        let max_octaves = BAND_LIMITED_MAX_OCTAVES;
        match id {
            BuiltinId::Turbulence3 | BuiltinId::Fbm3 => {
                let intrinsic = if id == BuiltinId::Turbulence3 {
                    Intrinsic::Turbulence3Band { max_octaves }
                } else {
                    Intrinsic::Fbm3Band { max_octaves }
                };
                let lanes = [f(args[0][0]), f(args[0][1]), f(args[0][2]), footprint];
                vec![Scalar::F(eval_intrinsic(intrinsic, &lanes))]
            }
            BuiltinId::Turbulence4 | BuiltinId::Fbm4 => {
                let intrinsic = if id == BuiltinId::Turbulence4 {
                    Intrinsic::Turbulence4Band { max_octaves }
                } else {
                    Intrinsic::Fbm4Band { max_octaves }
                };
                let lanes = [
                    f(args[0][0]),
                    f(args[0][1]),
                    f(args[0][2]),
                    f(args[1][0]),
                    footprint,
                ];
                vec![Scalar::F(eval_intrinsic(intrinsic, &lanes))]
            }
            // Like band-limited noise, the footprint of any value is the
            // sample's own here (see the module doc): exact at footprint 0.
            BuiltinId::FilterWidthF | BuiltinId::FilterWidthV3 => vec![Scalar::F(footprint)],
            // Nor derivatives: the VM's `Dx`/`Dy` (`ir::autodiff`) are 0
            // here, exact when the sample's differentials are 0 (`texl eval`
            // without --dx/--dy: the VM then gives +0 too).
            BuiltinId::DxF
            | BuiltinId::DxV2
            | BuiltinId::DxV3
            | BuiltinId::DxC
            | BuiltinId::DyF
            | BuiltinId::DyV2
            | BuiltinId::DyV3
            | BuiltinId::DyC => vec![Scalar::F(R::ZERO); args[0].len()],
            _ if periodic_form(id).is_some_and(|form| form.band_limited()) => {
                let form = periodic_form(id).expect("checked above");
                let source: Vec<Vec<R>> = args
                    .iter()
                    .map(|a| a.iter().map(|&s| f(s)).collect())
                    .collect();
                let lanes = form.lanes(&source, R::ZERO, Some(footprint));
                let intrinsic = form.intrinsic(max_octaves);
                vec![Scalar::F(eval_intrinsic(intrinsic, &lanes))]
            }
            _ => match controlled_fractal_kind(id) {
                Some(kind) => {
                    // (x, y, z, octaves, lacunarity, gain, offset, footprint).
                    let mut lanes: Vec<R> = args.iter().flatten().map(|&s| f(s)).collect();
                    if lanes.len() == 6 {
                        lanes.push(R::ZERO);
                    }
                    lanes.push(footprint);
                    let intrinsic = Intrinsic::ControlledFractal { kind };
                    vec![Scalar::F(eval_intrinsic(intrinsic, &lanes))]
                }
                None => eval_builtin(id, args),
            },
        }
    }
}

fn int<R: Real>(s: Scalar<R>) -> i32 {
    match s {
        Scalar::I(i) => i,
        other => panic!("expected an int, found {other:?}"),
    }
}

fn binary<R: Real>(op: BinaryOp, x: Scalar<R>, y: Scalar<R>) -> Scalar<R> {
    use Scalar::{B, F, I};
    match (op, x, y) {
        (BinaryOp::Add, I(a), I(b)) => I(a.wrapping_add(b)),
        (BinaryOp::Sub, I(a), I(b)) => I(a.wrapping_sub(b)),
        (BinaryOp::Mul, I(a), I(b)) => I(a.wrapping_mul(b)),
        (BinaryOp::Div, I(a), I(b)) => I(div_int(a, b)),
        (BinaryOp::Rem, I(a), I(b)) => I(rem_int(a, b)),
        (BinaryOp::BitAnd, I(a), I(b)) => I(a & b),
        (BinaryOp::BitOr, I(a), I(b)) => I(a | b),
        (BinaryOp::BitXor, I(a), I(b)) => I(a ^ b),
        (BinaryOp::Shl, I(a), I(b)) => I(shift_left(a, b)),
        (BinaryOp::Shr, I(a), I(b)) => I(shift_right(a, b)),
        (BinaryOp::Add, F(a), F(b)) => F(a + b),
        (BinaryOp::Sub, F(a), F(b)) => F(a - b),
        (BinaryOp::Mul, F(a), F(b)) => F(a * b),
        (BinaryOp::Div, F(a), F(b)) => F(safe_div(a, b)),
        (BinaryOp::Eq, a, b) => B(a == b),
        (BinaryOp::Ne, a, b) => B(a != b),
        (BinaryOp::Lt, I(a), I(b)) => B(a < b),
        (BinaryOp::Le, I(a), I(b)) => B(a <= b),
        (BinaryOp::Gt, I(a), I(b)) => B(a > b),
        (BinaryOp::Ge, I(a), I(b)) => B(a >= b),
        (BinaryOp::Lt, F(a), F(b)) => B(a < b),
        (BinaryOp::Le, F(a), F(b)) => B(a <= b),
        (BinaryOp::Gt, F(a), F(b)) => B(a > b),
        (BinaryOp::Ge, F(a), F(b)) => B(a >= b),
        (BinaryOp::And, B(a), B(b)) => B(a && b),
        (BinaryOp::Or, B(a), B(b)) => B(a || b),
        (op, a, b) => panic!("ill-typed binary {op:?} on {a:?}, {b:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::builtins::{BUILTINS, BuiltinInfo, ParamType};
    use crate::check::MemoryLoader;
    use crate::ir::specialise::Specialisation;
    use crate::types::Type;
    use crate::vm::{GlobalSlices, compile_source};

    /// A texture calling `info` once, with arguments that vary with `P`
    /// (octave counts stay literals: the lowering needs them constant).
    fn call_source(info: &BuiltinInfo) -> String {
        let args: Vec<String> = info
            .params
            .iter()
            .enumerate()
            .map(|(k, param)| match param.ty {
                ParamType::Value(Type::Float) => {
                    format!("(P.x * {} + 0.{k})", 0.37 + 0.2 * k as f64)
                }
                ParamType::Value(Type::Int) if param.name == "n_octaves" => "3".to_string(),
                ParamType::Value(Type::Int) if param.name == "metric" => format!("{}", k % 3),
                ParamType::Value(Type::Int) => format!("int(P.y * {}.0)", 5 + k),
                ParamType::Value(Type::Vec2) => format!("vec2(P.x + 0.{k}, P.y)"),
                ParamType::Value(Type::Vec3) => format!("(P * 1.3 + vec3(0.{k}, 0.2, 0.3))"),
                ParamType::Value(Type::Color) => format!("rgb(P.z, P.x + 0.{k}, P.y)"),
                ParamType::FloatArray { min_len } => {
                    let knots: Vec<String> = (0..min_len)
                        .map(|j| format!("{:?}", 0.3 * j as f64))
                        .collect();
                    format!("[{}]", knots.join(", "))
                }
                ParamType::ColorArray { min_len } => {
                    let knots: Vec<String> = (0..min_len)
                        .map(|j| format!("rgb({:?}, 0.5, 0.25)", 0.3 * j as f64))
                        .collect();
                    format!("[{}]", knots.join(", "))
                }
                ParamType::Value(other) => panic!("no test argument of type {other}"),
            })
            .collect();
        let result = match info.result {
            Type::Int => Type::Float,
            other => other,
        };
        format!(
            "texture t() -> {result} {{ {}({}) }}",
            info.name,
            args.join(", ")
        )
    }

    /// Every builtin overload lowers, runs on the VM and agrees bit for bit
    /// with this evaluator in f64 (at footprint 0): the lowering and
    /// `builtins::scalar` read the same table, lane intrinsics included.
    #[test]
    fn every_builtin_agrees_with_the_vm() {
        let points = [[0.3, -1.7, 2.5], [-4.25, 0.6, 0.1], [11.5, 3.0, -0.8]];
        for info in BUILTINS {
            let source = call_source(info);
            let compiled = compile_source("builtin.texl", &source, &MemoryLoader::default(), None)
                .unwrap_or_else(|e| panic!("{source}: {e}"));
            let program = compiled
                .texture
                .specialise(&Specialisation::default())
                .unwrap();
            let lane = |axis: usize| points.map(|p| p[axis]);
            let (xs, ys, zs) = (lane(0), lane(1), lane(2));
            let globals = GlobalSlices {
                p: [&xs, &ys, &zs],
                ..GlobalSlices::empty(points.len())
            };
            let mut out = vec![[0.0f64; 3]; program.output_lane_count()];
            let mut slices: Vec<&mut [f64]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
            program
                .evaluate(&mut program.new_scratch::<f64, 4>(), &globals, &mut slices)
                .unwrap();
            let texture = compiled.program.function(compiled.texture_id);
            for (s, p) in points.iter().enumerate() {
                let sample = Sample {
                    p: *p,
                    ..Sample::default()
                };
                let expected = evaluate::<f64>(&compiled.program, texture, &[], sample).unwrap();
                for (k, want) in expected.iter().enumerate() {
                    let got = out[k][s];
                    assert!(
                        got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                        "{source} at {p:?} lane {k}: vm {got}, evaluator {want}"
                    );
                }
            }
        }
    }
}
