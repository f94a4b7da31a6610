//! Scalar implementations of every builtin overload, keyed by [`BuiltinId`]:
//! what the reference evaluator calls. Each does the same IEEE operations in
//! the same order as the IR lowering of that builtin (`ir::lower`), so the
//! evaluator and the VM agree bit for bit in f64.

use super::BuiltinId;
use crate::lanes::{Intrinsic, Real, Scalar, eval_intrinsic, safe_div};

fn f<R: Real>(s: Scalar<R>) -> R {
    match s {
        Scalar::F(x) => x,
        other => panic!("ill-typed builtin argument {other:?}"),
    }
}

fn i<R: Real>(s: Scalar<R>) -> i32 {
    match s {
        Scalar::I(x) => x,
        other => panic!("ill-typed builtin argument {other:?}"),
    }
}

fn dot<R: Real>(a: &[Scalar<R>], b: &[Scalar<R>]) -> R {
    let mut sum = f(a[0]) * f(b[0]);
    for k in 1..a.len() {
        sum = sum + f(a[k]) * f(b[k]);
    }
    sum
}

fn length<R: Real>(v: &[Scalar<R>]) -> R {
    eval_intrinsic(Intrinsic::Sqrt, &[dot(v, v)])
}

/// Evaluate builtin `id` on argument values given as lanes. Explicit octave
/// counts are clamped to [0, 32], as the lowering does.
pub fn eval_builtin<R: Real>(id: BuiltinId, args: &[Vec<Scalar<R>>]) -> Vec<Scalar<R>> {
    use BuiltinId::*;
    let per_lane = |intrinsic: Intrinsic| -> Vec<Scalar<R>> {
        let n = args[0].len();
        (0..n)
            .map(|k| {
                let lane: Vec<R> = args
                    .iter()
                    .map(|a| f(if a.len() == 1 { a[0] } else { a[k] }))
                    .collect();
                Scalar::F(eval_intrinsic(intrinsic, &lane))
            })
            .collect()
    };
    let call =
        |intrinsic: Intrinsic, lanes: Vec<R>| vec![Scalar::F(eval_intrinsic(intrinsic, &lanes))];
    let floats = |a: &[Scalar<R>]| -> Vec<R> { a.iter().map(|&s| f(s)).collect() };
    let octaves = |s: Scalar<R>| i(s).clamp(0, 32) as u32;
    match id {
        Sin => per_lane(Intrinsic::Sin),
        Cos => per_lane(Intrinsic::Cos),
        Tan => per_lane(Intrinsic::Tan),
        Asin => per_lane(Intrinsic::Asin),
        Acos => per_lane(Intrinsic::Acos),
        Atan => per_lane(Intrinsic::Atan),
        Atan2 => per_lane(Intrinsic::Atan2),
        Sqrt => per_lane(Intrinsic::Sqrt),
        Exp => per_lane(Intrinsic::Exp),
        Log => per_lane(Intrinsic::Log),
        Pow => per_lane(Intrinsic::Pow),
        AbsF | AbsV2 | AbsV3 | AbsC => per_lane(Intrinsic::Abs),
        FloorF | FloorV2 | FloorV3 | FloorC => per_lane(Intrinsic::Floor),
        CeilF | CeilV2 | CeilV3 | CeilC => per_lane(Intrinsic::Ceil),
        FractF | FractV2 | FractV3 | FractC => per_lane(Intrinsic::Fract),
        SignF | SignV2 | SignV3 | SignC => per_lane(Intrinsic::Sign),
        ModF | ModV2 | ModV3 | ModC => per_lane(Intrinsic::Mod),
        MinF | MinV2 | MinV3 | MinC => per_lane(Intrinsic::Min),
        MaxF | MaxV2 | MaxV3 | MaxC => per_lane(Intrinsic::Max),
        ClampF | ClampV2 | ClampV3 | ClampC => per_lane(Intrinsic::Clamp),
        MixF | MixV2 | MixV3 | MixC => per_lane(Intrinsic::Mix),
        Step => per_lane(Intrinsic::Step),
        Smoothstep => per_lane(Intrinsic::Smoothstep),
        AbsI => {
            let x = i(args[0][0]);
            vec![Scalar::I(if x < 0 { x.wrapping_neg() } else { x })]
        }
        MinI => {
            let (x, y) = (i(args[0][0]), i(args[1][0]));
            vec![Scalar::I(if y < x { y } else { x })]
        }
        MaxI => {
            let (x, y) = (i(args[0][0]), i(args[1][0]));
            vec![Scalar::I(if y > x { y } else { x })]
        }
        IntFromFloat => vec![Scalar::I(f(args[0][0]).to_i32_saturating())],
        DotV2 | DotV3 => vec![Scalar::F(dot(&args[0], &args[1]))],
        Cross => {
            let (u, v) = (floats(&args[0]), floats(&args[1]));
            [(1, 2), (2, 0), (0, 1)]
                .iter()
                .map(|&(a, b)| Scalar::F(u[a] * v[b] - u[b] * v[a]))
                .collect()
        }
        LengthV2 | LengthV3 => vec![Scalar::F(length(&args[0]))],
        NormalizeV2 | NormalizeV3 => {
            let len = length(&args[0]);
            args[0]
                .iter()
                .map(|&c| Scalar::F(safe_div(f(c), len)))
                .collect()
        }
        DistanceV2 | DistanceV3 => {
            let d: Vec<Scalar<R>> = args[0]
                .iter()
                .zip(&args[1])
                .map(|(&a, &b)| Scalar::F(f(a) - f(b)))
                .collect();
            vec![Scalar::F(length(&d))]
        }
        Reflect => {
            let d = dot(&args[1], &args[0]);
            let twice = R::from_f64(2.0) * d;
            args[0]
                .iter()
                .zip(&args[1])
                .map(|(&ik, &nk)| Scalar::F(f(ik) - twice * f(nk)))
                .collect()
        }
        Vec2 | Vec3 | Rgb => args.iter().map(|a| a[0]).collect(),
        Vec3FromColor | ColorFromVec3 => args[0].clone(),
        Luminance => {
            let w = crate::texture::REC709_LUMA.map(|x| Scalar::F(R::from_f64(x)));
            vec![Scalar::F(dot(&w, &args[0]))]
        }
        Noise2 => call(
            Intrinsic::Noise3,
            vec![f(args[0][0]), f(args[0][1]), R::ZERO],
        ),
        ValueNoise2 => call(
            Intrinsic::ValueNoise3Cubic,
            vec![f(args[0][0]), f(args[0][1]), R::ZERO],
        ),
        Noise3 => call(Intrinsic::Noise3, floats(&args[0])),
        ValueNoise3 => call(Intrinsic::ValueNoise3Cubic, floats(&args[0])),
        Noise4 | ValueNoise4 => {
            let mut lanes = floats(&args[0]);
            lanes.push(f(args[1][0]));
            let intrinsic = if id == Noise4 {
                Intrinsic::Noise4
            } else {
                Intrinsic::ValueNoise4Linear
            };
            call(intrinsic, lanes)
        }
        // The band-limited forms need the point's footprint, which only the
        // evaluator knows (it tracks footprints); see `eval::Evaluator`.
        Turbulence3 | Fbm3 | Turbulence4 | Fbm4 => {
            panic!("band-limited builtins are evaluated with their footprint by eval/")
        }
        Turbulence3Octaves | Fbm3Octaves => {
            let n = octaves(args[1][0]);
            let intrinsic = if id == Turbulence3Octaves {
                Intrinsic::Turbulence3 { octaves: n }
            } else {
                Intrinsic::Fbm3 { octaves: n }
            };
            call(intrinsic, floats(&args[0]))
        }
        Turbulence4Octaves | Fbm4Octaves => {
            let n = octaves(args[2][0]);
            let intrinsic = if id == Turbulence4Octaves {
                Intrinsic::Turbulence4 { octaves: n }
            } else {
                Intrinsic::Fbm4 { octaves: n }
            };
            let mut lanes = floats(&args[0]);
            lanes.push(f(args[1][0]));
            call(intrinsic, lanes)
        }
        SplineFloat | LinearSplineFloat => {
            let mut lanes = vec![f(args[0][0])];
            lanes.extend(floats(&args[1]));
            let knots = args[1].len() as u32;
            let intrinsic = if id == SplineFloat {
                Intrinsic::Spline { knots }
            } else {
                Intrinsic::SplineLinear { knots }
            };
            call(intrinsic, lanes)
        }
        SplineColor | LinearSplineColor => {
            let knots = args[1].len() / 3;
            let intrinsic = if id == SplineColor {
                Intrinsic::Spline {
                    knots: knots as u32,
                }
            } else {
                Intrinsic::SplineLinear {
                    knots: knots as u32,
                }
            };
            (0..3)
                .map(|channel| {
                    let mut lanes = vec![f(args[0][0])];
                    lanes.extend((0..knots).map(|k| f(args[1][3 * k + channel])));
                    Scalar::F(eval_intrinsic(intrinsic, &lanes))
                })
                .collect()
        }
    }
}
