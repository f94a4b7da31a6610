//! Scalar implementations of every builtin overload, keyed by [`BuiltinId`]:
//! what the reference evaluator calls. Each does the same IEEE operations in
//! the same order as the IR lowering of that builtin (`ir::lower`), so the
//! evaluator and the VM agree bit for bit in f64.

use super::cellular::{cell_hash_intrinsic, cellular_form, cellular_intrinsics, metric_clamped};
use super::info::{BAND_LIMITED_MAX_OCTAVES, BuiltinId, MAX_EXPLICIT_OCTAVES};
use super::periodic::periodic_form;
use crate::lanes::{Intrinsic, Real, Scalar, eval_intrinsic, safe_div};

fn dot<R: Real>(a: &[Scalar<R>], b: &[Scalar<R>]) -> R {
    let mut sum = a[0].as_float() * b[0].as_float();
    for k in 1..a.len() {
        sum += a[k].as_float() * b[k].as_float();
    }
    sum
}

fn length<R: Real>(v: &[Scalar<R>]) -> R {
    eval_intrinsic(Intrinsic::Sqrt, &[dot(v, v)])
}

/// Evaluate builtin `id` on argument values given as lanes. Explicit octave
/// counts are clamped to [0, [`MAX_EXPLICIT_OCTAVES`]], as the lowering does.
pub fn eval_builtin<R: Real>(id: BuiltinId, args: &[Vec<Scalar<R>>]) -> Vec<Scalar<R>> {
    use BuiltinId::*;
    if let Some(intrinsic) = id.info().lane_intrinsic {
        let n = args[0].len();
        return (0..n)
            .map(|k| {
                let lane: Vec<R> = args
                    .iter()
                    .map(|a| if a.len() == 1 { a[0] } else { a[k] }.as_float())
                    .collect();
                Scalar::F(eval_intrinsic(intrinsic, &lane))
            })
            .collect();
    }
    let call =
        |intrinsic: Intrinsic, lanes: Vec<R>| vec![Scalar::F(eval_intrinsic(intrinsic, &lanes))];
    let floats = |a: &[Scalar<R>]| -> Vec<R> { a.iter().map(|&s| s.as_float()).collect() };
    let octaves = |s: Scalar<R>| s.as_int().clamp(0, MAX_EXPLICIT_OCTAVES) as u32;
    if let Some(form) = cellular_form(id) {
        // (p, [t,] [period, [tperiod,]] jitter, metric): every lane but
        // the metric's.
        let metric = metric_clamped(i64::from(args[args.len() - 1][0].as_int()));
        let lanes: Vec<R> = args[..args.len() - 1]
            .iter()
            .flat_map(|a| floats(a))
            .collect();
        return cellular_intrinsics(form, metric)
            .into_iter()
            .map(|intrinsic| Scalar::F(eval_intrinsic(intrinsic, &lanes)))
            .collect();
    }
    if let Some(intrinsic) = cell_hash_intrinsic(id) {
        let lanes: Vec<R> = args.iter().flat_map(|a| floats(a)).collect();
        return call(intrinsic, lanes);
    }
    if let Some(form) = periodic_form(id) {
        assert!(
            !form.band_limited(),
            "band-limited builtins are evaluated with their footprint by eval/"
        );
        let n = form
            .octaves_argument()
            .map_or(BAND_LIMITED_MAX_OCTAVES, |k| octaves(args[k][0]));
        // The float arguments: all but an explicit (int) octave count.
        let floats_end = form.octaves_argument().unwrap_or(args.len());
        let source: Vec<Vec<R>> = args[..floats_end].iter().map(|a| floats(a)).collect();
        return call(form.intrinsic(n), form.lanes(&source, R::ZERO, None));
    }
    match id {
        AbsI => {
            let x = args[0][0].as_int();
            vec![Scalar::I(if x < 0 { x.wrapping_neg() } else { x })]
        }
        MinI => {
            let (x, y) = (args[0][0].as_int(), args[1][0].as_int());
            vec![Scalar::I(if y < x { y } else { x })]
        }
        MaxI => {
            let (x, y) = (args[0][0].as_int(), args[1][0].as_int());
            vec![Scalar::I(if y > x { y } else { x })]
        }
        ClampI => {
            // min(max(x, lo), hi), as the float clamp: hi when lo > hi.
            let (x, lo, hi) = (
                args[0][0].as_int(),
                args[1][0].as_int(),
                args[2][0].as_int(),
            );
            let at_least_lo = if lo > x { lo } else { x };
            vec![Scalar::I(if hi < at_least_lo { hi } else { at_least_lo })]
        }
        IntFromFloat => vec![Scalar::I(args[0][0].as_float().to_i32_saturating())],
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
                .map(|&c| Scalar::F(safe_div(c.as_float(), len)))
                .collect()
        }
        DistanceV2 | DistanceV3 => {
            let d: Vec<Scalar<R>> = args[0]
                .iter()
                .zip(&args[1])
                .map(|(&a, &b)| Scalar::F(a.as_float() - b.as_float()))
                .collect();
            vec![Scalar::F(length(&d))]
        }
        Reflect => {
            let d = dot(&args[1], &args[0]);
            let twice = R::from_f64(2.0) * d;
            args[0]
                .iter()
                .zip(&args[1])
                .map(|(&ik, &nk)| Scalar::F(ik.as_float() - twice * nk.as_float()))
                .collect()
        }
        Vec2 | Vec3 | Rgb => args.iter().map(|a| a[0]).collect(),
        Vec3FromFloat | RgbFromFloat => vec![args[0][0]; 3],
        Vec3FromColor | ColorFromVec3 => args[0].clone(),
        Luminance => {
            let w = crate::texture::REC709_LUMA.map(|x| Scalar::F(R::from_f64(x)));
            vec![Scalar::F(dot(&w, &args[0]))]
        }
        Noise2 => call(
            Intrinsic::Noise3,
            vec![args[0][0].as_float(), args[0][1].as_float(), R::ZERO],
        ),
        ValueNoise2 => call(
            Intrinsic::ValueNoise3Cubic,
            vec![args[0][0].as_float(), args[0][1].as_float(), R::ZERO],
        ),
        Noise3 => call(Intrinsic::Noise3, floats(&args[0])),
        Noise1 => {
            let half = R::from_f64(0.5);
            call(Intrinsic::Noise3, vec![args[0][0].as_float(), half, half])
        }
        UnsignedNoise1 | UnsignedNoise2 | UnsignedNoise3 | UnsignedNoise4 => {
            let signed_id = id
                .signed_noise()
                .expect("an unsigned noise has a signed form");
            let signed = eval_builtin(signed_id, args)[0].as_float();
            // 0.5 + 0.5 n, in the lowering's order.
            let half = R::from_f64(0.5);
            vec![Scalar::F(half + half * signed)]
        }
        ValueNoise3 => call(Intrinsic::ValueNoise3Cubic, floats(&args[0])),
        Noise4 | ValueNoise4 => {
            let mut lanes = floats(&args[0]);
            lanes.push(args[1][0].as_float());
            let intrinsic = if id == Noise4 {
                Intrinsic::Noise4
            } else {
                Intrinsic::ValueNoise4Linear
            };
            call(intrinsic, lanes)
        }
        // The band-limited forms need the point's footprint, which only the
        // evaluator knows (it tracks footprints); see `eval::Evaluator`.
        Turbulence3
        | Fbm3
        | Turbulence4
        | Fbm4
        | Fbm3Controlled
        | Turbulence3Controlled
        | Ridged3
        | Hybrid3
        | FilterWidthF
        | FilterWidthV3
        | DxF
        | DxV2
        | DxV3
        | DxC
        | DyF
        | DyV2
        | DyV3
        | DyC => {
            panic!(
                "band-limited and footprint builtins are evaluated with their footprint by eval/"
            )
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
            lanes.push(args[1][0].as_float());
            call(intrinsic, lanes)
        }
        SplineFloat | LinearSplineFloat => {
            let mut lanes = vec![args[0][0].as_float()];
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
                    let mut lanes = vec![args[0][0].as_float()];
                    lanes.extend((0..knots).map(|k| args[1][3 * k + channel].as_float()));
                    Scalar::F(eval_intrinsic(intrinsic, &lanes))
                })
                .collect()
        }
        // Every other overload is one intrinsic per lane (handled above).
        _ => unreachable!("{id:?} has a lane intrinsic in the builtin table"),
    }
}
