//! The derivative rules of the module table: what each definition's
//! partials are, emitted as IR after it.

use std::collections::HashMap;

use crate::ir::{
    BinaryOp, Constant, Function, GlobalLane, Op, ScalarType, ScreenAxis, SourceSpan, Stmt,
    StmtKind, UnaryOp, ValueId,
};
use crate::lanes::{GradientKernel, Intrinsic};

/// Derivatives of one value along the three axes; `None` is a known zero.
pub(super) type Partials = [Option<ValueId>; 3];

/// What the axes of [`Partials`] differentiate along: the seeds the
/// globals start from. Every other rule is linear in the seeds, so the
/// same table serves both.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Seeds {
    /// ∂/∂P.x, ∂/∂P.y, ∂/∂P.z (AD bump): P's lanes are the unit vectors.
    ObjectAxes,
    /// Along the screen's x and y (`Dx`, `Dy`): P's lanes start from the
    /// sample's `dPdx`/`dPdy` lanes and uv's from its uv differentials;
    /// the third axis is unused and stays a known zero.
    Screen,
}

impl Seeds {
    /// How many of the three axes carry derivatives.
    pub(super) fn axes(self) -> usize {
        match self {
            Seeds::ObjectAxes => 3,
            Seeds::Screen => 2,
        }
    }

    /// Whether a global's derivative is seeded (non-zero).
    pub(super) fn is_source(self, lane: GlobalLane) -> bool {
        use GlobalLane as G;
        match self {
            Seeds::ObjectAxes => matches!(lane, G::Px | G::Py | G::Pz),
            Seeds::Screen => matches!(lane, G::Px | G::Py | G::Pz | G::U | G::V),
        }
    }

    /// The name of a mutable variable's derivative variable along `axis`.
    pub(super) fn variable_name(self, variable: &str, axis: usize) -> String {
        match self {
            Seeds::ObjectAxes => format!("d{variable}/dP{axis}"),
            Seeds::Screen => format!("D{}({variable})", ["x", "y", "z"][axis]),
        }
    }

    /// A global's derivatives along the axes.
    fn of_global(self, e: &mut Emitter, lane: GlobalLane) -> Partials {
        use GlobalLane as G;
        match self {
            Seeds::ObjectAxes => {
                let axis = match lane {
                    G::Px => 0,
                    G::Py => 1,
                    G::Pz => 2,
                    _ => return [None; 3],
                };
                let one = e.constant(1.0);
                std::array::from_fn(|k| (k == axis).then_some(one))
            }
            Seeds::Screen => {
                let (x, y) = match lane {
                    G::Px => (G::DPdxX, G::DPdyX),
                    G::Py => (G::DPdxY, G::DPdyY),
                    G::Pz => (G::DPdxZ, G::DPdyZ),
                    G::U => (G::DuDx, G::DuDy),
                    G::V => (G::DvDx, G::DvDy),
                    _ => return [None; 3],
                };
                [Some(e.def(Op::Global(x))), Some(e.def(Op::Global(y))), None]
            }
        }
    }
}

/// Which rule differentiates an intrinsic.
enum RuleFamily {
    /// Trigonometric, exponential and power functions.
    Elementary,
    /// The component-wise functions: rounding, selections and blends.
    Componentwise,
    /// Noise, fractals and splines, through `noise::analytic_gradient`.
    Kernel(GradientKernel),
}

fn rule_family(intrinsic: Intrinsic) -> Option<RuleFamily> {
    use Intrinsic::*;
    match intrinsic {
        Sin | Cos | Tan | Asin | Acos | Atan | Atan2 | Sqrt | Exp | Log | Log2 | Pow => {
            Some(RuleFamily::Elementary)
        }
        Abs | Floor | Ceil | Fract | Mod | Fmod | Sign | Min | Max | Clamp | Mix | Step
        | Smoothstep => Some(RuleFamily::Componentwise),
        other => GradientKernel::of(other).map(RuleFamily::Kernel),
    }
}

/// Whether the pass has a rule for `intrinsic` (see the module table).
pub(super) fn has_rule(intrinsic: Intrinsic) -> bool {
    rule_family(intrinsic).is_some()
}

/// Ops whose derivative is identically zero whatever their operands.
pub(super) fn is_piecewise_constant(op: &Op) -> bool {
    matches!(
        op,
        Op::Const(_)
            | Op::Param { .. }
            | Op::FootprintOf(_)
            | Op::Gather { .. }
            | Op::ScreenDerivative(..)
            | Op::Unary(UnaryOp::IntToFloat, _)
            | Op::Call(
                Intrinsic::Floor | Intrinsic::Ceil | Intrinsic::Sign | Intrinsic::Step,
                _
            )
    ) || matches!(op, Op::Call(intrinsic, _) if is_cell_constant(*intrinsic))
}

/// The cellular family's piecewise-constant outputs: cell ids, feature
/// points, `cellnoise` and `hash`.
fn is_cell_constant(intrinsic: Intrinsic) -> bool {
    match intrinsic {
        Intrinsic::Cellular { feature, .. } => !feature.is_distance(),
        Intrinsic::CellNoise { .. } | Intrinsic::PointHash { .. } => true,
        _ => false,
    }
}

/// Appends derivative definitions; every helper treats `None` as a known
/// zero and emits nothing for terms it kills.
pub(super) struct Emitter<'a> {
    pub(super) function: &'a mut Function,
    pub(super) out: Vec<Stmt>,
    pub(super) span: SourceSpan,
}

impl Emitter<'_> {
    fn def_typed(&mut self, ty: ScalarType, op: Op) -> ValueId {
        let dst = self.function.new_value(ty);
        self.out.push(Stmt {
            kind: StmtKind::Def { dst, op },
            span: self.span,
        });
        dst
    }
    pub(super) fn def(&mut self, op: Op) -> ValueId {
        self.def_typed(ScalarType::Float, op)
    }
    pub(super) fn constant(&mut self, x: f64) -> ValueId {
        self.def(Op::Const(Constant::Float(x)))
    }
    fn binary(&mut self, op: BinaryOp, a: ValueId, b: ValueId) -> ValueId {
        self.def_typed(op.result_type(), Op::Binary(op, a, b))
    }
    fn call(&mut self, intrinsic: Intrinsic, args: Vec<ValueId>) -> ValueId {
        self.def(Op::Call(intrinsic, args))
    }
    fn mul(&mut self, a: ValueId, b: ValueId) -> ValueId {
        self.binary(BinaryOp::MulF, a, b)
    }
    fn sub(&mut self, a: ValueId, b: ValueId) -> ValueId {
        self.binary(BinaryOp::SubF, a, b)
    }
    fn add(&mut self, a: ValueId, b: ValueId) -> ValueId {
        self.binary(BinaryOp::AddF, a, b)
    }
    fn div(&mut self, a: ValueId, b: ValueId) -> ValueId {
        self.binary(BinaryOp::DivF, a, b)
    }
    fn neg(&mut self, a: ValueId) -> ValueId {
        self.def(Op::Unary(UnaryOp::NegF, a))
    }
    /// Whether every screen seed along `axis` (dP and duv) is zero.
    pub(super) fn screen_seeds_are_zero(&mut self, axis: ScreenAxis) -> ValueId {
        use GlobalLane as G;
        let lanes = match axis {
            ScreenAxis::X => [G::DPdxX, G::DPdxY, G::DPdxZ, G::DuDx, G::DvDx],
            ScreenAxis::Y => [G::DPdyX, G::DPdyY, G::DPdyZ, G::DuDy, G::DvDy],
        };
        let zero = self.constant(0.0);
        let mut all: Option<ValueId> = None;
        for lane in lanes {
            let seed = self.def(Op::Global(lane));
            let is_zero = self.binary(BinaryOp::EqF, seed, zero);
            all = Some(match all {
                Some(all) => self.binary(BinaryOp::And, all, is_zero),
                None => is_zero,
            });
        }
        all.expect("five seeds")
    }
    /// `da + db` with zeros.
    fn add_d(&mut self, a: Option<ValueId>, b: Option<ValueId>) -> Option<ValueId> {
        match (a, b) {
            (Some(a), Some(b)) => Some(self.add(a, b)),
            (a, None) => a,
            (None, b) => b,
        }
    }
    /// `da - db` with zeros.
    fn sub_d(&mut self, a: Option<ValueId>, b: Option<ValueId>) -> Option<ValueId> {
        match (a, b) {
            (Some(a), Some(b)) => Some(self.sub(a, b)),
            (a, None) => a,
            (None, Some(b)) => Some(self.neg(b)),
        }
    }
    /// `coefficient * d` with zeros.
    fn scale_d(&mut self, coefficient: ValueId, d: Option<ValueId>) -> Option<ValueId> {
        d.map(|d| self.mul(coefficient, d))
    }
    /// `d / divisor` (0 where the divisor is 0).
    fn div_d(&mut self, d: Option<ValueId>, divisor: ValueId) -> Option<ValueId> {
        d.map(|d| self.div(d, divisor))
    }
    /// `select(cond, da, db)` with zeros.
    fn select_d(
        &mut self,
        cond: ValueId,
        a: Option<ValueId>,
        b: Option<ValueId>,
    ) -> Option<ValueId> {
        if a.is_none() && b.is_none() {
            return None;
        }
        let a = a.unwrap_or_else(|| self.constant(0.0));
        let b = b.unwrap_or_else(|| self.constant(0.0));
        Some(self.def(Op::Select(cond, a, b)))
    }
}

/// Apply one per-axis rule to all three axes.
fn per_axis(
    e: &mut Emitter,
    operands: &[Partials],
    mut f: impl FnMut(&mut Emitter, &[Option<ValueId>]) -> Option<ValueId>,
) -> Partials {
    std::array::from_fn(|axis| {
        let ds: Vec<Option<ValueId>> = operands.iter().map(|p| p[axis]).collect();
        f(e, &ds)
    })
}

/// The derivatives of a value defined by `op`, per the module table.
pub(super) fn rule(
    e: &mut Emitter,
    op: &Op,
    partials: &HashMap<ValueId, Partials>,
    seeds: Seeds,
) -> Partials {
    let of = |v: ValueId| partials.get(&v).copied().unwrap_or([None; 3]);
    match op {
        Op::Global(lane) => seeds.of_global(e, *lane),
        op if is_piecewise_constant(op) => [None; 3],
        // Only the screen pass reaches an intrinsic without a rule (the
        // bump pass refuses it first): held locally constant.
        Op::Call(intrinsic, _) if !has_rule(*intrinsic) => [None; 3],
        Op::Copy(a) => of(*a),
        Op::Unary(UnaryOp::NegF, a) => {
            let da = of(*a);
            da.map(|d| d.map(|d| e.neg(d)))
        }
        Op::Unary(..) => [None; 3],
        Op::Binary(BinaryOp::AddF, a, b) => {
            per_axis(e, &[of(*a), of(*b)], |e, d| e.add_d(d[0], d[1]))
        }
        Op::Binary(BinaryOp::SubF, a, b) => {
            per_axis(e, &[of(*a), of(*b)], |e, d| e.sub_d(d[0], d[1]))
        }
        Op::Binary(BinaryOp::MulF, a, b) => {
            let (a, b) = (*a, *b);
            per_axis(e, &[of(a), of(b)], |e, d| {
                let left = e.scale_d(b, d[0]);
                let right = e.scale_d(a, d[1]);
                e.add_d(left, right)
            })
        }
        Op::Binary(BinaryOp::DivF, a, b) => {
            // d(a/b) = (da − q db) / b with q = a/b (CSE merges q with the
            // primal); DivF makes it 0 where b = 0, like the value.
            let (a, b) = (*a, *b);
            let (da, db) = (of(a), of(b));
            let q = db.iter().any(Option::is_some).then(|| e.div(a, b));
            per_axis(e, &[da, db], |e, d| {
                let q_db = d[1].map(|db| e.mul(q.expect("q exists when db does"), db));
                let numerator = e.sub_d(d[0], q_db);
                e.div_d(numerator, b)
            })
        }
        Op::Binary(..) => [None; 3],
        Op::Select(c, a, b) => {
            let c = *c;
            per_axis(e, &[of(*a), of(*b)], |e, d| e.select_d(c, d[0], d[1]))
        }
        Op::Call(intrinsic, args) => call_rule(e, *intrinsic, args, &of),
        Op::Const(_)
        | Op::Param { .. }
        | Op::FootprintOf(_)
        | Op::Gather { .. }
        | Op::ScreenDerivative(..) => [None; 3],
    }
}

/// `coefficient(args) * da` for a one-argument function, the coefficient
/// emitted only when `a` has a derivative.
fn chain1(
    e: &mut Emitter,
    da: Partials,
    coefficient: impl FnOnce(&mut Emitter) -> ValueId,
) -> Partials {
    if da.iter().all(Option::is_none) {
        return [None; 3];
    }
    let c = coefficient(e);
    da.map(|d| e.scale_d(c, d))
}

/// The derivatives of an intrinsic call, by family (`has_rule` was checked
/// for every active call before the rewrite).
fn call_rule(
    e: &mut Emitter,
    intrinsic: Intrinsic,
    args: &[ValueId],
    of: &dyn Fn(ValueId) -> Partials,
) -> Partials {
    match rule_family(intrinsic) {
        Some(RuleFamily::Elementary) => elementary_rule(e, intrinsic, args, of),
        Some(RuleFamily::Componentwise) => componentwise_rule(e, intrinsic, args, of),
        Some(RuleFamily::Kernel(kernel)) => kernel_rule(e, kernel, args, of),
        None => unreachable!("has_rule checked every active intrinsic"),
    }
}

/// Trigonometric, exponential and power functions: the chain rule through
/// the textbook derivative.
fn elementary_rule(
    e: &mut Emitter,
    intrinsic: Intrinsic,
    args: &[ValueId],
    of: &dyn Fn(ValueId) -> Partials,
) -> Partials {
    use Intrinsic::*;
    let a = args[0];
    let da = of(a);
    match intrinsic {
        Sin => chain1(e, da, |e| e.call(Cos, vec![a])),
        Cos => chain1(e, da, |e| {
            let s = e.call(Sin, vec![a]);
            e.neg(s)
        }),
        Tan => chain1(e, da, |e| {
            let t = e.call(Tan, vec![a]);
            let t2 = e.mul(t, t);
            let one = e.constant(1.0);
            e.add(one, t2)
        }),
        Asin | Acos => chain1(e, da, |e| {
            // ±1 / sqrt(1 − a²), 0 where the root is 0 (DivF).
            let a2 = e.mul(a, a);
            let one = e.constant(1.0);
            let inside = e.sub(one, a2);
            let root = e.call(Sqrt, vec![inside]);
            let sign = e.constant(if intrinsic == Asin { 1.0 } else { -1.0 });
            e.div(sign, root)
        }),
        Atan => chain1(e, da, |e| {
            let a2 = e.mul(a, a);
            let one = e.constant(1.0);
            let denominator = e.add(one, a2);
            e.div(one, denominator)
        }),
        Atan2 => {
            // atan2(y, x): (x dy − y dx) / (x² + y²).
            let (y, x) = (args[0], args[1]);
            let (dy, dx) = (of(y), of(x));
            if dy.iter().chain(&dx).all(Option::is_none) {
                return [None; 3];
            }
            let x2 = e.mul(x, x);
            let y2 = e.mul(y, y);
            let r2 = e.add(x2, y2);
            per_axis(e, &[dy, dx], |e, d| {
                let x_dy = e.scale_d(x, d[0]);
                let y_dx = e.scale_d(y, d[1]);
                let numerator = e.sub_d(x_dy, y_dx);
                e.div_d(numerator, r2)
            })
        }
        Sqrt => chain1(e, da, |e| {
            // 1 / (2 sqrt a): DivF gives 0 at a = 0 (the documented kink).
            let root = e.call(Sqrt, vec![a]);
            let twice = e.add(root, root);
            let one = e.constant(1.0);
            e.div(one, twice)
        }),
        Exp => chain1(e, da, |e| e.call(Exp, vec![a])),
        Log => chain1(e, da, |e| {
            let one = e.constant(1.0);
            e.div(one, a)
        }),
        Log2 => chain1(e, da, |e| {
            // 1 / (a ln 2), 0 at a = 0 (DivF).
            let ln2 = e.constant(std::f64::consts::LN_2);
            let denominator = e.mul(ln2, a);
            let one = e.constant(1.0);
            e.div(one, denominator)
        }),
        Pow => {
            let (x, y) = (args[0], args[1]);
            let (dx, dy) = (of(x), of(y));
            let x_coefficient = dx.iter().any(Option::is_some).then(|| {
                // y x^(y−1)
                let one = e.constant(1.0);
                let y_minus_one = e.sub(y, one);
                let power = e.call(Pow, vec![x, y_minus_one]);
                e.mul(y, power)
            });
            let y_coefficient = dy.iter().any(Option::is_some).then(|| {
                // x^y ln x where x > 0, else 0 (no real log).
                let power = e.call(Pow, vec![x, y]);
                let log = e.call(Log, vec![x]);
                let product = e.mul(power, log);
                let zero = e.constant(0.0);
                let positive = e.binary(BinaryOp::GtF, x, zero);
                e.def(Op::Select(positive, product, zero))
            });
            per_axis(e, &[dx, dy], |e, d| {
                let left = x_coefficient.and_then(|c| e.scale_d(c, d[0]));
                let right = y_coefficient.and_then(|c| e.scale_d(c, d[1]));
                e.add_d(left, right)
            })
        }
        other => unreachable!("{other:?} is not an elementary function"),
    }
}

/// The component-wise functions: piecewise constant, the identity's slope,
/// or the derivative of the argument a selection or blend takes.
fn componentwise_rule(
    e: &mut Emitter,
    intrinsic: Intrinsic,
    args: &[ValueId],
    of: &dyn Fn(ValueId) -> Partials,
) -> Partials {
    use Intrinsic::*;
    let a = args[0];
    let da = of(a);
    match intrinsic {
        Abs => chain1(e, da, |e| e.call(Sign, vec![a])),
        Floor | Ceil | Sign | Step => [None; 3],
        Fract => da,
        Mod => {
            // mod(x, y) = x − y floor(x/y): dx − floor(x/y) dy.
            let (x, y) = (args[0], args[1]);
            let (dx, dy) = (of(x), of(y));
            let k = dy.iter().any(Option::is_some).then(|| {
                let ratio = e.div(x, y);
                e.call(Floor, vec![ratio])
            });
            per_axis(e, &[dx, dy], |e, d| {
                let k_dy = k.and_then(|k| e.scale_d(k, d[1]));
                e.sub_d(d[0], k_dy)
            })
        }
        Fmod => {
            // fmod(x, y) = x − y trunc(x/y): dx − trunc(x/y) dy, trunc
            // as floor for a non-negative quotient and ceil below.
            let (x, y) = (args[0], args[1]);
            let (dx, dy) = (of(x), of(y));
            let k = dy.iter().any(Option::is_some).then(|| {
                let ratio = e.div(x, y);
                let down = e.call(Floor, vec![ratio]);
                let up = e.call(Ceil, vec![ratio]);
                let zero = e.constant(0.0);
                let negative = e.binary(BinaryOp::LtF, ratio, zero);
                e.def(Op::Select(negative, up, down))
            });
            per_axis(e, &[dx, dy], |e, d| {
                let k_dy = k.and_then(|k| e.scale_d(k, d[1]));
                e.sub_d(d[0], k_dy)
            })
        }
        Min | Max => {
            // min picks b when b < a, max when b > a; otherwise a (ties too).
            let (a, b) = (args[0], args[1]);
            let (da, db) = (of(a), of(b));
            if da.iter().chain(&db).all(Option::is_none) {
                return [None; 3];
            }
            let picks_b = if intrinsic == Min {
                e.binary(BinaryOp::LtF, b, a)
            } else {
                e.binary(BinaryOp::GtF, b, a)
            };
            per_axis(e, &[da, db], |e, d| e.select_d(picks_b, d[1], d[0]))
        }
        Clamp => {
            // clamp(x, lo, hi) = min(max(x, lo), hi).
            let (x, lo, hi) = (args[0], args[1], args[2]);
            let (dx, dlo, dhi) = (of(x), of(lo), of(hi));
            if dx.iter().chain(&dlo).chain(&dhi).all(Option::is_none) {
                return [None; 3];
            }
            let raised = e.call(Max, vec![x, lo]);
            let picks_lo = e.binary(BinaryOp::GtF, lo, x);
            let picks_hi = e.binary(BinaryOp::LtF, hi, raised);
            per_axis(e, &[dx, dlo, dhi], |e, d| {
                let d_raised = e.select_d(picks_lo, d[1], d[0]);
                e.select_d(picks_hi, d[2], d_raised)
            })
        }
        Mix => {
            // a (1 − t) + b t: (1 − t) da + t db + (b − a) dt.
            let (a, b, t) = (args[0], args[1], args[2]);
            let (da, db, dt) = (of(a), of(b), of(t));
            let one_minus_t = da.iter().any(Option::is_some).then(|| {
                let one = e.constant(1.0);
                e.sub(one, t)
            });
            let b_minus_a = dt.iter().any(Option::is_some).then(|| e.sub(b, a));
            per_axis(e, &[da, db, dt], |e, d| {
                let from_a = one_minus_t.and_then(|c| e.scale_d(c, d[0]));
                let from_b = e.scale_d(t, d[1]);
                let from_t = b_minus_a.and_then(|c| e.scale_d(c, d[2]));
                let sum = e.add_d(from_a, from_b);
                e.add_d(sum, from_t)
            })
        }
        Smoothstep => {
            let (e0, e1, x) = (args[0], args[1], args[2]);
            let (de0, de1, dx) = (of(e0), of(e1), of(x));
            if de0.iter().chain(&de1).chain(&dx).all(Option::is_none) {
                return [None; 3];
            }
            // r = (x − e0)/w, s = clamp(r, 0, 1), ds = 6 s (1 − s) dr with
            // dr = ((dx − de0) − r (de1 − de0)) / w; w = 0 gives 0.
            let width = e.sub(e1, e0);
            let offset = e.sub(x, e0);
            let r = e.div(offset, width);
            let zero = e.constant(0.0);
            let one = e.constant(1.0);
            let s = e.call(Clamp, vec![r, zero, one]);
            let one_minus_s = e.sub(one, s);
            let six = e.constant(6.0);
            let six_s = e.mul(six, s);
            let slope = e.mul(six_s, one_minus_s);
            per_axis(e, &[de0, de1, dx], |e, d| {
                let numerator = e.sub_d(d[2], d[0]);
                let d_width = e.sub_d(d[1], d[0]);
                let r_d_width = e.scale_d(r, d_width);
                let numerator = e.sub_d(numerator, r_d_width);
                let dr = e.div_d(numerator, width);
                e.scale_d(slope, dr)
            })
        }
        other => unreachable!("{other:?} is not a component-wise function"),
    }
}

/// The chain rule through a gradient kernel: `Σᵢ ∂f/∂argᵢ · d argᵢ` over
/// the differentiable arguments (the `Partial` calls come first, together,
/// so the VM fuses them with the value call before them), plus, for
/// splines, `spline(t, dk…)`.
fn kernel_rule(
    e: &mut Emitter,
    kernel: GradientKernel,
    args: &[ValueId],
    of: &dyn Fn(ValueId) -> Partials,
) -> Partials {
    let n = kernel.differentiable_arguments();
    let arg_partials: Vec<Partials> = args[..n].iter().map(|&a| of(a)).collect();
    let coefficients: Vec<Option<ValueId>> = (0..n)
        .map(|axis| {
            arg_partials[axis].iter().any(Option::is_some).then(|| {
                e.call(
                    Intrinsic::Partial {
                        of: kernel,
                        axis: axis as u32,
                    },
                    args.to_vec(),
                )
            })
        })
        .collect();
    let mut result = per_axis(e, &arg_partials, |e, d| {
        let mut sum = None;
        for (coefficient, d) in coefficients.iter().zip(d) {
            let term = coefficient.and_then(|c| e.scale_d(c, *d));
            sum = e.add_d(sum, term);
        }
        sum
    });
    if let GradientKernel::Spline { .. } | GradientKernel::SplineLinear { .. } = kernel {
        // A spline is linear in its knots: Σ wⱼ(t) dkⱼ = spline(t, dk).
        let knot_partials: Vec<Partials> = args[1..].iter().map(|&k| of(k)).collect();
        for axis in 0..3 {
            if knot_partials.iter().all(|p| p[axis].is_none()) {
                continue;
            }
            let mut spline_args = vec![args[0]];
            for p in &knot_partials {
                let dk = p[axis].unwrap_or_else(|| e.constant(0.0));
                spline_args.push(dk);
            }
            let from_knots = e.call(kernel.intrinsic(), spline_args);
            result[axis] = e.add_d(result[axis], Some(from_knots));
        }
    }
    result
}
