//! Forward-mode automatic differentiation of one float output with respect
//! to the object-space point `P`, for `bump_method = "ad"`; and, by the same
//! rules with other seeds, the screen-axis derivatives `Dx`/`Dy` of any
//! value ([`screen_derivatives`]: `P` seeded by the sample's `dPdx`/`dPdy`,
//! uv by its differentials, two axes instead of three).
//!
//! [`differentiate`] takes a (specialised, optimised) function and the name
//! of a float output B and appends three float outputs, ∂B/∂P.x, ∂B/∂P.y,
//! ∂B/∂P.z. It is the signed, three-partial sibling of [`super::footprint`]:
//! "dual numbers carried only through the instructions the height depends
//! on". A value gets derivative values only when it is both in B's
//! backward slice and forward-dependent on `P`; every other value has
//! derivative 0, which is never materialised (a term multiplied by a zero
//! derivative is not emitted at all), so a material pays only for the
//! instructions between `P` and B.
//!
//! Control flow is mirrored, not unrolled: each definition of an active
//! value is followed (SSA) or preceded (mutable variables: the rule reads
//! the operands *before* the assignment) by its derivative definitions in
//! the same region, so `if` bodies give the derivative of the taken side
//! under the same lane mask and a loop carries the derivatives of its
//! loop-carried variables as three more loop-carried variables each.
//!
//! # The rules (`d` is the derivative along one axis)
//!
//! | definition | derivative |
//! |---|---|
//! | `P.x`, `P.y`, `P.z` | 1 along its own axis, 0 along the others |
//! | constant, parameter, `int → float`, other globals | 0 (`N`, `I`, `time`, `footprint` are held fixed, as the FD offsets hold them) |
//! | `copy a`, `-a` | `da`, `-da` |
//! | `a ± b`, `a * b` | `da ± db`, `a db + b da` |
//! | `a / b` | `(da − (a/b) db) / b`, 0 where b = 0 (the IR's `a/0 = 0`) |
//! | `select(c, a, b)`, `if` | the derivative of the taken side |
//! | `sin`, `cos`, `tan` | `cos a da`, `−sin a da`, `(1 + tan² a) da` |
//! | `asin`, `acos`, `atan` | `±da / sqrt(1 − a²)` (0 where that is 0), `da / (1 + a²)` |
//! | `atan2(y, x)` | `(x dy − y dx) / (x² + y²)`, 0 at the origin |
//! | `sqrt a` | `da / (2 sqrt a)`, **0 at a = 0** (the kink: the one-sided slope is ∞) |
//! | `exp a`, `log a`, `log2 a` | `exp a da`, `da / a`, `da / (a ln 2)` (0 at a = 0) |
//! | `pow(x, y)` | `y pow(x, y−1) dx + pow(x, y) log(x) dy`, the `dy` term 0 where x ≤ 0 |
//! | `abs a` | `sign(a) da` (0 at a = 0) |
//! | `floor`, `ceil`, `sign`, `step` | 0 (piecewise constant; the jumps are not differentiated) |
//! | `fract a` | `da` (the jump at integers is ignored) |
//! | `mod(x, y)`, `fmod(x, y)` | `dx − floor(x/y) dy`, `dx − trunc(x/y) dy` |
//! | `min(a, b)`, `max(a, b)` | the derivative of the argument chosen; at a tie, of `a` (the first) |
//! | `clamp(x, lo, hi)` | as `min(max(x, lo), hi)`: `dx` inside, `dlo`/`dhi` where clamped (at a tie, `dx`) |
//! | `mix(a, b, t)` | `(1 − t) da + t db + (b − a) dt` |
//! | `smoothstep(e0, e1, x)` | `6 s (1 − s) dr`, `s = clamp(r, 0, 1)`, `r = (x − e0)/(e1 − e0)` (0 when e0 = e1) |
//! | `spline(t, k…)` | `S'(t) dt + spline(t, dk…)` (a spline is linear in its knots); `S'` is 0 where t is clamped |
//! | noise, value noise, 4D noise | `Σ ∂n/∂argᵢ · d argᵢ`, the partials from `noise::analytic_gradient` |
//! | `turbulence`, `fbm` (3D, 4D) | the same; turbulence is `Σ gⁱ sign(nᵢ) ∇nᵢ` (0 at a zero crossing) |
//! | band-limited `turbulence`, `fbm` | the same with the **footprint held locally constant** (its derivative is ignored: the octave count does not move with P) |
//!
//! The partials of a noise-family call are [`Intrinsic::Partial`](crate::lanes::Intrinsic::Partial) calls
//! placed right after the value call, so the VM's emitter fuses value and
//! partials into one lattice pass (`Inst::ValueAndPartials`) instead of
//! four.
//!
//! # What is refused
//!
//! [`differentiate`] fails (and the renderer falls back to finite
//! differences, counted in `ad_fallback_batches`) when B depends on `uv`
//! (a parametric texture: ∂B/∂P alone would miss how uv moves over the
//! surface, which FD captures), or when B's slice holds an intrinsic
//! without a rule (added to the language after this pass).

use std::collections::{HashMap, HashSet};

mod rules;

use crate::ir::{
    Constant, Function, GlobalLane, Op, OutputInfo, ScalarType, ScreenAxis, SourceSpan, Stmt,
    StmtKind, ValueId,
};
use rules::{Emitter, Partials, Seeds, has_rule, is_piecewise_constant, rule};

/// The names of the three appended outputs, for height output `height`.
pub fn partial_output_names(height: &str) -> [String; 3] {
    ["x", "y", "z"].map(|axis| format!("d({height})/dP.{axis}"))
}

/// Why a height output cannot be differentiated.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AutodiffError {
    /// No output of that name.
    UnknownOutput { name: String, known: Vec<String> },
    /// The output is not a single float lane.
    NotAFloat { name: String, type_name: String },
    /// B reads `uv`, which AD with respect to P cannot follow.
    DependsOnUv,
    /// An intrinsic on the path from P to B has no derivative rule.
    NotDifferentiable { intrinsic: String },
}

impl std::fmt::Display for AutodiffError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AutodiffError::UnknownOutput { name, known } => write!(
                f,
                "no output `{name}` to differentiate; the outputs are: {}",
                known.join(", ")
            ),
            AutodiffError::NotAFloat { name, type_name } => {
                write!(
                    f,
                    "output `{name}` is a {type_name}; AD needs a float height"
                )
            }
            AutodiffError::DependsOnUv => write!(
                f,
                "the height reads uv; automatic differentiation is with respect to P only"
            ),
            AutodiffError::NotDifferentiable { intrinsic } => {
                write!(f, "`{intrinsic}` has no derivative rule")
            }
        }
    }
}

impl std::error::Error for AutodiffError {}

/// Append ∂B/∂P.{x,y,z} outputs (named by [`partial_output_names`]) for the
/// float output `height` of `function`. The function should be optimised
/// first (constant loops unrolled, dead code gone); run
/// [`super::optimise::optimise`] afterwards to fold, CSE and prune the new code.
pub fn differentiate(function: &mut Function, height: &str) -> Result<(), AutodiffError> {
    let Some(output) = function.outputs.iter().find(|o| o.name == height) else {
        return Err(AutodiffError::UnknownOutput {
            name: height.to_string(),
            known: function.outputs.iter().map(|o| o.name.clone()).collect(),
        });
    };
    if output.lanes.len() != 1 || function.ty(output.lanes[0]) != ScalarType::Float {
        return Err(AutodiffError::NotAFloat {
            name: height.to_string(),
            type_name: output.type_name.clone(),
        });
    }
    let target = output.lanes[0];

    let mut defs: HashMap<ValueId, Vec<Op>> = HashMap::new();
    collect_defs(&function.body, &mut defs);
    let slice = backward_slice(function, &defs, target);
    for v in &slice {
        for op in defs.get(v).into_iter().flatten() {
            if matches!(op, Op::Global(GlobalLane::U | GlobalLane::V)) {
                return Err(AutodiffError::DependsOnUv);
            }
        }
    }
    let forward = forward_dependent(function, &defs, Seeds::ObjectAxes);
    let active: HashSet<ValueId> = slice.intersection(&forward).copied().collect();
    for v in &active {
        for op in defs.get(v).into_iter().flatten() {
            if let Op::Call(intrinsic, _) = op
                && !has_rule(*intrinsic)
            {
                return Err(AutodiffError::NotDifferentiable {
                    intrinsic: intrinsic.lowercase_name(),
                });
            }
        }
    }

    let partials = mutable_partials(function, &active, Seeds::ObjectAxes);
    let body = std::mem::take(&mut function.body);
    let mut pass = Pass {
        function,
        active: &active,
        partials,
        seeds: Seeds::ObjectAxes,
    };
    let mut body = pass.rewrite(body);
    let result = pass.partials.get(&target).copied().unwrap_or([None; 3]);
    let span = body.last().map_or(SourceSpan::default(), |s| s.span);
    let mut e = Emitter {
        function: pass.function,
        out: Vec::new(),
        span,
    };
    let lanes = result.map(|d| d.unwrap_or_else(|| e.constant(0.0)));
    // Snapshot mutable derivative variables at the end of the body.
    let lanes = lanes.map(|lane| {
        if e.function.is_mutable(lane) {
            e.def(Op::Copy(lane))
        } else {
            lane
        }
    });
    body.extend(std::mem::take(&mut e.out));
    function.body = body;
    for (name, lane) in partial_output_names(height).into_iter().zip(lanes) {
        function.outputs.push(OutputInfo {
            name,
            type_name: "float".into(),
            lanes: vec![lane],
        });
    }
    Ok(())
}

/// Replace every `ScreenDerivative(axis, v)` (`Dx`, `Dy`) by the
/// derivative of `v` along that screen axis: the rules above with the
/// screen seeds, `Dx(P.x) = dPdx.x` and `Dx(uv.x)` the sample's du/dx, so
/// `Dx(e) = ∂e/∂P · dPdx + ∂e/∂uv · duv/dx` is computed over the backward
/// slice of the targets only (a texture that never calls `Dx` or `Dy`
/// pays nothing, and its program reads no differential lane). The third
/// axis of [`Partials`] is a known zero throughout, so no code is emitted
/// for it. Where this differs from [`differentiate`]: uv is followed
/// (seeded by its own differentials) instead of refused, and an intrinsic
/// without a rule — none today — counts as locally constant instead of
/// failing, since this runs on every compile.
pub fn screen_derivatives(function: &mut Function) {
    let mut targets = Vec::new();
    collect_screen_targets(&function.body, &mut targets);
    if targets.is_empty() {
        return;
    }
    let mut defs: HashMap<ValueId, Vec<Op>> = HashMap::new();
    collect_defs(&function.body, &mut defs);
    let mut slice = HashSet::new();
    for &target in &targets {
        slice.extend(backward_slice(function, &defs, target));
    }
    let forward = forward_dependent(function, &defs, Seeds::Screen);
    let active: HashSet<ValueId> = slice.intersection(&forward).copied().collect();
    let partials = mutable_partials(function, &active, Seeds::Screen);
    let body = std::mem::take(&mut function.body);
    let mut pass = Pass {
        function,
        active: &active,
        partials,
        seeds: Seeds::Screen,
    };
    let body = pass.rewrite(body);
    function.body = body;
}

fn collect_screen_targets(body: &[Stmt], out: &mut Vec<ValueId>) {
    for stmt in body {
        match &stmt.kind {
            StmtKind::Def {
                op: Op::ScreenDerivative(_, v),
                ..
            } => out.push(*v),
            StmtKind::Def { .. } => {}
            StmtKind::If {
                then_body,
                else_body,
                ..
            } => {
                collect_screen_targets(then_body, out);
                collect_screen_targets(else_body, out);
            }
            StmtKind::For { body, .. } => collect_screen_targets(body, out),
        }
    }
}

/// Mutable active values get their mutable derivative variables up front
/// (a loop body may read them before their first assignment); SSA values
/// get theirs when they are defined.
fn mutable_partials(
    function: &mut Function,
    active: &HashSet<ValueId>,
    seeds: Seeds,
) -> HashMap<ValueId, Partials> {
    let mut partials: HashMap<ValueId, Partials> = HashMap::new();
    let mut sorted: Vec<ValueId> = active.iter().copied().collect();
    sorted.sort();
    for &v in &sorted {
        if function.is_mutable(v) {
            let name = function.values[v.index()].name.clone();
            let vars = std::array::from_fn(|axis| {
                (axis < seeds.axes()).then(|| {
                    let name = name.as_ref().map(|n| seeds.variable_name(n, axis));
                    function.new_variable(ScalarType::Float, name)
                })
            });
            partials.insert(v, vars);
        }
    }
    partials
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

/// The float values B's value is computed from (through every definition
/// of a mutable variable).
fn backward_slice(
    function: &Function,
    defs: &HashMap<ValueId, Vec<Op>>,
    target: ValueId,
) -> HashSet<ValueId> {
    let mut slice = HashSet::new();
    let mut work = vec![target];
    while let Some(v) = work.pop() {
        if function.ty(v) != ScalarType::Float || !slice.insert(v) {
            continue;
        }
        for op in defs.get(&v).into_iter().flatten() {
            work.extend(op.operands());
        }
    }
    slice
}

/// The float values whose derivative with respect to P may be non-zero: a
/// fixpoint over the definitions, since loop-carried variables feed
/// themselves.
fn forward_dependent(
    function: &Function,
    defs: &HashMap<ValueId, Vec<Op>>,
    seeds: Seeds,
) -> HashSet<ValueId> {
    let mut forward: HashSet<ValueId> = HashSet::new();
    let mut sorted: Vec<(&ValueId, &Vec<Op>)> = defs.iter().collect();
    sorted.sort_by_key(|(v, _)| **v);
    loop {
        let before = forward.len();
        for &(&v, ops) in &sorted {
            if function.ty(v) != ScalarType::Float || forward.contains(&v) {
                continue;
            }
            let depends = ops.iter().any(|op| match op {
                Op::Global(lane) => seeds.is_source(*lane),
                op if is_piecewise_constant(op) => false,
                Op::Call(intrinsic, _) if seeds == Seeds::Screen && !has_rule(*intrinsic) => false,
                op => op.operands().iter().any(|a| forward.contains(a)),
            });
            if depends {
                forward.insert(v);
            }
        }
        if forward.len() == before {
            return forward;
        }
    }
}

struct Pass<'a> {
    function: &'a mut Function,
    active: &'a HashSet<ValueId>,
    partials: HashMap<ValueId, Partials>,
    seeds: Seeds,
}

impl Pass<'_> {
    fn rewrite(&mut self, body: Vec<Stmt>) -> Vec<Stmt> {
        let mut out = Vec::with_capacity(body.len());
        for stmt in body {
            let span = stmt.span;
            match stmt.kind {
                StmtKind::Def { dst, op } if self.active.contains(&dst) => {
                    let mutable = self.function.is_mutable(dst);
                    let primal = Stmt {
                        kind: StmtKind::Def {
                            dst,
                            op: op.clone(),
                        },
                        span,
                    };
                    if mutable {
                        // The rule reads the operands before the assignment
                        // (the variable may be one of them).
                        let mut e = Emitter {
                            function: self.function,
                            out: Vec::new(),
                            span,
                        };
                        let d = rule(&mut e, &op, &self.partials, self.seeds);
                        let snapshots = d.map(|d| d.unwrap_or_else(|| e.constant(0.0)));
                        let mut extra = std::mem::take(&mut e.out);
                        out.append(&mut extra);
                        out.push(primal);
                        let vars = self.partials[&dst];
                        // Screen seeds allocate no variable for the unused
                        // third axis (its derivative is a known zero).
                        for (var, value) in vars.into_iter().zip(snapshots) {
                            let Some(var) = var else { continue };
                            out.push(Stmt {
                                kind: StmtKind::Def {
                                    dst: var,
                                    op: Op::Copy(value),
                                },
                                span,
                            });
                        }
                    } else {
                        out.push(primal);
                        let mut e = Emitter {
                            function: self.function,
                            out: Vec::new(),
                            span,
                        };
                        let d = rule(&mut e, &op, &self.partials, self.seeds);
                        // A rule may pass an operand's partial through
                        // (`copy`, `+ constant`); an SSA value must not
                        // alias a mutable partial that changes later.
                        let d = d.map(|d| {
                            d.map(|d| {
                                if e.function.is_mutable(d) {
                                    e.def(Op::Copy(d))
                                } else {
                                    d
                                }
                            })
                        });
                        let mut extra = std::mem::take(&mut e.out);
                        out.append(&mut extra);
                        self.partials.insert(dst, d);
                    }
                }
                StmtKind::Def {
                    dst,
                    op: Op::ScreenDerivative(axis, v),
                } => {
                    // Read at this point of the program: a mutable value's
                    // derivative variable holds its latest assignment's.
                    let d = self.partials.get(&v).and_then(|d| match axis {
                        ScreenAxis::X => d[0],
                        ScreenAxis::Y => d[1],
                    });
                    // With no differentials along the axis the derivative
                    // is 0, as `texl eval` and the reference evaluator give
                    // it: the chain rule alone would multiply an infinite or
                    // NaN partial (sqrt at 0, noise at NaN) by the zero
                    // seeds and give NaN.
                    let op = match d {
                        Some(d) => {
                            let mut e = Emitter {
                                function: self.function,
                                out: Vec::new(),
                                span,
                            };
                            let no_differentials = e.screen_seeds_are_zero(axis);
                            let zero = e.constant(0.0);
                            out.append(&mut e.out);
                            Op::Select(no_differentials, zero, d)
                        }
                        None => Op::Const(Constant::Float(0.0)),
                    };
                    out.push(Stmt {
                        kind: StmtKind::Def { dst, op },
                        span,
                    });
                }
                StmtKind::Def { dst, op } => out.push(Stmt {
                    kind: StmtKind::Def { dst, op },
                    span,
                }),
                StmtKind::If {
                    cond,
                    then_body,
                    else_body,
                } => {
                    let then_body = self.rewrite(then_body);
                    let else_body = self.rewrite(else_body);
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
                    let body = self.rewrite(body);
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{BinaryOp, Builder, Constant};
    use crate::lanes::Intrinsic;

    /// `B = sin(3 x) * y + noise(P)`, plus an unrelated output.
    fn sample() -> Function {
        let mut function = Function::new("t");
        let mut b = Builder::new(&mut function);
        let x = b.global(GlobalLane::Px);
        let y = b.global(GlobalLane::Py);
        let z = b.global(GlobalLane::Pz);
        let three = b.const_f(3.0);
        let x3 = b.binary(BinaryOp::MulF, x, three);
        let s = b.call(Intrinsic::Sin, vec![x3]);
        let sy = b.binary(BinaryOp::MulF, s, y);
        let n = b.call(Intrinsic::Noise3, vec![x, y, z]);
        let height = b.binary(BinaryOp::AddF, sy, n);
        let unrelated = b.call(Intrinsic::Cos, vec![z]);
        b.finish();
        for (name, lane) in [("height", height), ("other", unrelated)] {
            function.outputs.push(OutputInfo {
                name: name.into(),
                type_name: "float".into(),
                lanes: vec![lane],
            });
        }
        function
    }

    #[test]
    fn partials_are_appended_and_only_the_slice_pays() {
        let mut function = sample();
        differentiate(&mut function, "height").expect("differentiable");
        crate::ir::optimise::optimise(&mut function);
        crate::ir::validate::validate(&function).expect("valid");
        assert_eq!(function.outputs.len(), 5);
        assert_eq!(function.outputs[2].name, "d(height)/dP.x");
        // `cos(z)` feeds only `other`: no `sin(z)` derivative was made; the
        // one cosine added is the derivative of sin(3x).
        assert_eq!(function.count_calls(|i| i == Intrinsic::Cos), 2);
        assert_eq!(
            function.count_calls(|i| matches!(i, Intrinsic::Partial { .. })),
            3
        );
    }

    #[test]
    fn uv_heights_and_colour_outputs_are_refused() {
        let mut function = Function::new("t");
        let mut b = Builder::new(&mut function);
        let u = b.global(GlobalLane::U);
        let x = b.global(GlobalLane::Px);
        let h = b.binary(BinaryOp::MulF, u, x);
        b.finish();
        function.outputs.push(OutputInfo {
            name: "h".into(),
            type_name: "float".into(),
            lanes: vec![h],
        });
        assert_eq!(
            differentiate(&mut function.clone(), "h"),
            Err(AutodiffError::DependsOnUv)
        );
        assert!(matches!(
            differentiate(&mut function, "nope"),
            Err(AutodiffError::UnknownOutput { .. })
        ));
    }

    #[test]
    fn a_height_independent_of_p_has_zero_partials() {
        let mut function = Function::new("t");
        let mut b = Builder::new(&mut function);
        let t = b.global(GlobalLane::Time);
        let h = b.call(Intrinsic::Sin, vec![t]);
        b.finish();
        function.outputs.push(OutputInfo {
            name: "h".into(),
            type_name: "float".into(),
            lanes: vec![h],
        });
        differentiate(&mut function, "h").expect("differentiable");
        crate::ir::optimise::optimise(&mut function);
        for output in &function.outputs[1..] {
            let lane = output.lanes[0];
            let is_zero = function.body.iter().any(|s| {
                matches!(&s.kind, StmtKind::Def { dst, op: Op::Const(Constant::Float(z)) }
                    if *dst == lane && *z == 0.0)
            });
            assert!(is_zero, "{} is not the constant 0", output.name);
        }
        assert_eq!(function.count_calls(|i| i == Intrinsic::Cos), 0);
    }
}
