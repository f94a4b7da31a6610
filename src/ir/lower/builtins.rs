//! Lowering of builtin calls: an overload with a lane intrinsic (the
//! builtin table's `lane_intrinsic` column) is that intrinsic per lane;
//! every other overload has a rule here, grouped by the table's families.

use super::{LowerError, Lowerer};
use crate::builtins::cellular::{
    CellForm, cell_hash_intrinsic, cellular_form, cellular_intrinsics, controlled_fractal_kind,
};
use crate::builtins::periodic::periodic_form;
use crate::builtins::{BAND_LIMITED_MAX_OCTAVES, BuiltinId, MAX_EXPLICIT_OCTAVES};
use crate::check::typed::Expr;
use crate::ir::footprint::point_footprint;
use crate::ir::{
    BinaryOp as IrBinary, Constant, Op, ScalarType, ScreenAxis, SourceSpan, UnaryOp as IrUnary,
    ValueId,
};
use crate::lanes::Intrinsic;
use crate::noise::CellMetric;

impl Lowerer<'_, '_> {
    /// The lanes of builtin `id` applied to the argument lanes `a` (`args`
    /// are the argument expressions, for the spans of octave counts).
    pub(super) fn builtin(
        &mut self,
        id: BuiltinId,
        a: &[Vec<ValueId>],
        args: &[Expr],
    ) -> Result<Vec<ValueId>, LowerError> {
        use BuiltinId::*;
        if let Some(intrinsic) = id.info().lane_intrinsic {
            return Ok(self.lane_wise(intrinsic, a));
        }
        if let Some(form) = cellular_form(id) {
            return self.cellular_builtin(form, a, args);
        }
        if let Some(intrinsic) = cell_hash_intrinsic(id) {
            let lanes = a.iter().flatten().copied().collect();
            return Ok(vec![self.call(intrinsic, lanes)]);
        }
        if let Some(kind) = controlled_fractal_kind(id) {
            // (x, y, z, octaves, lacunarity, gain, offset, footprint of p).
            let mut lanes = a[0].clone();
            lanes.extend(a[1..].iter().map(|arg| arg[0]));
            if lanes.len() == 6 {
                lanes.push(self.constant(Constant::Float(0.0)));
            }
            lanes.push(point_footprint(&mut self.b, &a[0]));
            return Ok(vec![
                self.call(Intrinsic::ControlledFractal { kind }, lanes),
            ]);
        }
        if let Some(form) = periodic_form(id) {
            // (coordinates, periods[, footprint of p]); see builtins::periodic.
            let octaves = match form.octaves_argument() {
                Some(k) => self.octaves(a[k][0], self.span_of(args[k].span))?,
                None => BAND_LIMITED_MAX_OCTAVES,
            };
            let zero = self.constant(Constant::Float(0.0));
            let footprint = form
                .band_limited()
                .then(|| point_footprint(&mut self.b, &a[0]));
            let lanes = form.lanes(a, zero, footprint);
            return Ok(vec![self.call(form.intrinsic(octaves), lanes)]);
        }
        Ok(match id {
            AbsI | MinI | MaxI | ClampI | IntFromFloat => self.integer_builtin(id, a),
            DotV2 | DotV3 | Cross | LengthV2 | LengthV3 | NormalizeV2 | NormalizeV3
            | DistanceV2 | DistanceV3 | Reflect => self.geometry_builtin(id, a),
            Vec2 | Vec3 | Rgb | Vec3FromFloat | RgbFromFloat | Vec3FromColor | ColorFromVec3
            | Luminance => self.constructor_builtin(id, a),
            Noise1 | Noise2 | Noise3 | Noise4 | ValueNoise2 | ValueNoise3 | ValueNoise4 => {
                self.noise_builtin(id, a)
            }
            UnsignedNoise1 | UnsignedNoise2 | UnsignedNoise3 | UnsignedNoise4 => {
                let signed_id = id
                    .signed_noise()
                    .expect("an unsigned noise has a signed form");
                let signed = self.noise_builtin(signed_id, a)[0];
                // 0.5 + 0.5 n: [-1, 1] onto [0, 1].
                let half = self.constant(Constant::Float(0.5));
                let scaled = self.bin(IrBinary::MulF, half, signed);
                vec![self.bin(IrBinary::AddF, half, scaled)]
            }
            Turbulence3 | Turbulence4 | Turbulence3Octaves | Turbulence4Octaves | Fbm3 | Fbm4
            | Fbm3Octaves | Fbm4Octaves => self.fractal_builtin(id, a, args)?,
            SplineFloat | SplineColor | LinearSplineFloat | LinearSplineColor => {
                self.spline_builtin(id, a)
            }
            // The footprint slice (`ir::footprint`) fills it in.
            FilterWidthF | FilterWidthV3 => vec![point_footprint(&mut self.b, &a[0])],
            // `autodiff::screen_derivatives` fills them in, lane by lane.
            DxF | DxV2 | DxV3 | DxC | DyF | DyV2 | DyV3 | DyC => {
                let axis = if matches!(id, DxF | DxV2 | DxV3 | DxC) {
                    ScreenAxis::X
                } else {
                    ScreenAxis::Y
                };
                a[0].iter()
                    .map(|&v| self.b.def(ScalarType::Float, Op::ScreenDerivative(axis, v)))
                    .collect()
            }
            // Every other overload is one intrinsic per lane (handled above).
            _ => unreachable!("{id:?} has a lane intrinsic in the builtin table"),
        })
    }

    /// `intrinsic` on each lane; a one-lane argument is broadcast.
    fn lane_wise(&mut self, intrinsic: Intrinsic, a: &[Vec<ValueId>]) -> Vec<ValueId> {
        let n = a[0].len();
        (0..n)
            .map(|k| {
                let lane_args = a
                    .iter()
                    .map(|arg| if arg.len() == 1 { arg[0] } else { arg[k] })
                    .collect();
                self.call(intrinsic, lane_args)
            })
            .collect()
    }

    /// `abs`, `min`, `max`, `clamp` of ints and `int(x)`: integer IR
    /// arithmetic.
    fn integer_builtin(&mut self, id: BuiltinId, a: &[Vec<ValueId>]) -> Vec<ValueId> {
        use BuiltinId::*;
        match id {
            AbsI => {
                let x = a[0][0];
                let zero = self.constant(Constant::Int(0));
                let negative = self.bin(IrBinary::LtI, x, zero);
                let negated = self.b.unary(IrUnary::NegI, x);
                vec![self.b.select(negative, negated, x)]
            }
            MinI | MaxI => {
                let (x, y) = (a[0][0], a[1][0]);
                let y_first = if id == MinI {
                    self.bin(IrBinary::LtI, y, x)
                } else {
                    self.bin(IrBinary::GtI, y, x)
                };
                vec![self.b.select(y_first, y, x)]
            }
            ClampI => {
                // min(max(x, lo), hi), as the float clamp: hi when lo > hi.
                let (x, lo, hi) = (a[0][0], a[1][0], a[2][0]);
                let below = self.bin(IrBinary::GtI, lo, x);
                let at_least_lo = self.b.select(below, lo, x);
                let above = self.bin(IrBinary::LtI, hi, at_least_lo);
                vec![self.b.select(above, hi, at_least_lo)]
            }
            IntFromFloat => vec![self.b.unary(IrUnary::FloatToInt, a[0][0])],
            _ => unreachable!("{id:?} is lowered by another family"),
        }
    }

    /// Dot and cross products, lengths, normalisation, distances, reflection.
    fn geometry_builtin(&mut self, id: BuiltinId, a: &[Vec<ValueId>]) -> Vec<ValueId> {
        use BuiltinId::*;
        match id {
            DotV2 | DotV3 => vec![self.dot(&a[0], &a[1])],
            Cross => {
                let (u, v) = (&a[0], &a[1]);
                // (u.y v.z - u.z v.y, u.z v.x - u.x v.z, u.x v.y - u.y v.x)
                let mut out = Vec::new();
                for (i, j) in [(1, 2), (2, 0), (0, 1)] {
                    let l = self.bin(IrBinary::MulF, u[i], v[j]);
                    let r = self.bin(IrBinary::MulF, u[j], v[i]);
                    out.push(self.bin(IrBinary::SubF, l, r));
                }
                out
            }
            LengthV2 | LengthV3 => vec![self.length(&a[0])],
            NormalizeV2 | NormalizeV3 => {
                // DivF gives 0 for a zero length: normalize(0) = 0.
                let length = self.length(&a[0]);
                a[0].iter()
                    .map(|&c| self.bin(IrBinary::DivF, c, length))
                    .collect()
            }
            DistanceV2 | DistanceV3 => {
                let difference: Vec<ValueId> = a[0]
                    .iter()
                    .zip(&a[1])
                    .map(|(&x, &y)| self.bin(IrBinary::SubF, x, y))
                    .collect();
                vec![self.length(&difference)]
            }
            Reflect => {
                // Watt §7.1: i - 2 dot(n, i) n.
                let (i, n) = (&a[0], &a[1]);
                let d = self.dot(n, i);
                let two = self.constant(Constant::Float(2.0));
                let twice = self.bin(IrBinary::MulF, two, d);
                i.iter()
                    .zip(n)
                    .map(|(&ik, &nk)| {
                        let t = self.bin(IrBinary::MulF, twice, nk);
                        self.bin(IrBinary::SubF, ik, t)
                    })
                    .collect()
            }
            _ => unreachable!("{id:?} is lowered by another family"),
        }
    }

    /// Vector and colour constructors and conversions, and luminance.
    fn constructor_builtin(&mut self, id: BuiltinId, a: &[Vec<ValueId>]) -> Vec<ValueId> {
        use BuiltinId::*;
        match id {
            Vec2 | Vec3 | Rgb => a.iter().map(|arg| arg[0]).collect(),
            Vec3FromFloat | RgbFromFloat => vec![a[0][0]; 3],
            Vec3FromColor | ColorFromVec3 => a[0].clone(),
            Luminance => {
                let weights = crate::texture::REC709_LUMA;
                let w: Vec<ValueId> = weights
                    .iter()
                    .map(|&x| self.constant(Constant::Float(x)))
                    .collect();
                vec![self.dot(&w, &a[0])]
            }
            _ => unreachable!("{id:?} is lowered by another family"),
        }
    }

    /// Gradient noise in 1D (at y = z = 0.5), gradient and value noise in
    /// 2D (at z = 0), 3D and 4D.
    fn noise_builtin(&mut self, id: BuiltinId, a: &[Vec<ValueId>]) -> Vec<ValueId> {
        use BuiltinId::*;
        match id {
            Noise1 => {
                let half = self.constant(Constant::Float(0.5));
                vec![self.call(Intrinsic::Noise3, vec![a[0][0], half, half])]
            }
            Noise2 | ValueNoise2 => {
                let zero = self.constant(Constant::Float(0.0));
                let f = if id == Noise2 {
                    Intrinsic::Noise3
                } else {
                    Intrinsic::ValueNoise3Cubic
                };
                vec![self.call(f, vec![a[0][0], a[0][1], zero])]
            }
            Noise3 => vec![self.call(Intrinsic::Noise3, a[0].clone())],
            ValueNoise3 => vec![self.call(Intrinsic::ValueNoise3Cubic, a[0].clone())],
            Noise4 | ValueNoise4 => {
                let mut lanes = a[0].clone();
                lanes.push(a[1][0]);
                let f = if id == Noise4 {
                    Intrinsic::Noise4
                } else {
                    Intrinsic::ValueNoise4Linear
                };
                vec![self.call(f, lanes)]
            }
            _ => unreachable!("{id:?} is lowered by another family"),
        }
    }

    /// Turbulence and fBm: band-limited by the point's footprint, or an exact
    /// sum of a constant number of octaves.
    fn fractal_builtin(
        &mut self,
        id: BuiltinId,
        a: &[Vec<ValueId>],
        args: &[Expr],
    ) -> Result<Vec<ValueId>, LowerError> {
        use BuiltinId::*;
        let max_octaves = BAND_LIMITED_MAX_OCTAVES;
        Ok(match id {
            Turbulence3 | Fbm3 => {
                let fp = point_footprint(&mut self.b, &a[0]);
                let mut lanes = a[0].clone();
                lanes.push(fp);
                let f = if id == Turbulence3 {
                    Intrinsic::Turbulence3Band { max_octaves }
                } else {
                    Intrinsic::Fbm3Band { max_octaves }
                };
                vec![self.call(f, lanes)]
            }
            Turbulence4 | Fbm4 => {
                let fp = point_footprint(&mut self.b, &a[0]);
                let mut lanes = a[0].clone();
                lanes.push(a[1][0]);
                lanes.push(fp);
                let f = if id == Turbulence4 {
                    Intrinsic::Turbulence4Band { max_octaves }
                } else {
                    Intrinsic::Fbm4Band { max_octaves }
                };
                vec![self.call(f, lanes)]
            }
            Turbulence3Octaves | Fbm3Octaves => {
                let octaves = self.octaves(a[1][0], self.span_of(args[1].span))?;
                let f = if id == Turbulence3Octaves {
                    Intrinsic::Turbulence3 { octaves }
                } else {
                    Intrinsic::Fbm3 { octaves }
                };
                vec![self.call(f, a[0].clone())]
            }
            Turbulence4Octaves | Fbm4Octaves => {
                let octaves = self.octaves(a[2][0], self.span_of(args[2].span))?;
                let f = if id == Turbulence4Octaves {
                    Intrinsic::Turbulence4 { octaves }
                } else {
                    Intrinsic::Fbm4 { octaves }
                };
                let mut lanes = a[0].clone();
                lanes.push(a[1][0]);
                vec![self.call(f, lanes)]
            }
            _ => unreachable!("{id:?} is lowered by another family"),
        })
    }

    /// Catmull-Rom and linear splines of float and colour knots.
    fn spline_builtin(&mut self, id: BuiltinId, a: &[Vec<ValueId>]) -> Vec<ValueId> {
        use BuiltinId::*;
        match id {
            SplineFloat | LinearSplineFloat => {
                let knots = a[1].len() as u32;
                let f = if id == SplineFloat {
                    Intrinsic::Spline { knots }
                } else {
                    Intrinsic::SplineLinear { knots }
                };
                let mut lanes = vec![a[0][0]];
                lanes.extend(&a[1]);
                vec![self.call(f, lanes)]
            }
            SplineColor | LinearSplineColor => {
                let knots = (a[1].len() / 3) as u32;
                let f = if id == SplineColor {
                    Intrinsic::Spline { knots }
                } else {
                    Intrinsic::SplineLinear { knots }
                };
                (0..3)
                    .map(|channel| {
                        let mut lanes = vec![a[0][0]];
                        lanes.extend((0..knots as usize).map(|k| a[1][3 * k + channel]));
                        self.call(f, lanes)
                    })
                    .collect()
            }
            _ => unreachable!("{id:?} is lowered by another family"),
        }
    }

    fn call(&mut self, f: Intrinsic, args: Vec<ValueId>) -> ValueId {
        self.b.call(f, args)
    }

    fn bin(&mut self, op: IrBinary, a: ValueId, b: ValueId) -> ValueId {
        self.b.binary(op, a, b)
    }

    fn dot(&mut self, a: &[ValueId], b: &[ValueId]) -> ValueId {
        let mut sum = self.bin(IrBinary::MulF, a[0], b[0]);
        for k in 1..a.len() {
            let term = self.bin(IrBinary::MulF, a[k], b[k]);
            sum = self.bin(IrBinary::AddF, sum, term);
        }
        sum
    }

    fn length(&mut self, v: &[ValueId]) -> ValueId {
        let squared = self.dot(v, v);
        self.call(Intrinsic::Sqrt, vec![squared])
    }

    /// `cell_*(p, [t,] jitter, metric)` and `pcell_*(p, [t,] period,
    /// [tperiod,] jitter, metric)`: one cellular intrinsic per result lane
    /// over every lane but the metric's; `metric` must be a constant
    /// naming a metric.
    fn cellular_builtin(
        &mut self,
        form: CellForm,
        a: &[Vec<ValueId>],
        args: &[Expr],
    ) -> Result<Vec<ValueId>, LowerError> {
        let last = a.len() - 1;
        let span = self.span_of(args[last].span);
        let metric = match self.constants.get(&a[last][0]) {
            Some(Constant::Int(n)) => CellMetric::from_index(i64::from(*n)),
            _ => None,
        }
        .ok_or_else(|| LowerError {
            message: "the metric must be a constant 0 (Euclidean), 1 (Manhattan) or 2 (Chebyshev)"
                .into(),
            span,
        })?;
        let lanes: Vec<ValueId> = a[..last].iter().flatten().copied().collect();
        Ok(cellular_intrinsics(form, metric)
            .into_iter()
            .map(|intrinsic| self.call(intrinsic, lanes.clone()))
            .collect())
    }

    fn octaves(&self, value: ValueId, span: SourceSpan) -> Result<u32, LowerError> {
        match self.constants.get(&value) {
            Some(Constant::Int(n)) => Ok((*n).clamp(0, MAX_EXPLICIT_OCTAVES) as u32),
            _ => Err(LowerError {
                message: "the octave count must be a constant (a literal, or arithmetic on literals and constant `let`s)".into(),
                span,
            }),
        }
    }
}
