//! The exact scalar meaning of every lane operation the evaluators share:
//! each intrinsic ([`eval_intrinsic`]), the IR's float division
//! ([`safe_div`]) and integer division and remainder ([`div_int`],
//! [`rem_int`]).
//!
//! [`eval_intrinsic`] is the one definition of what each intrinsic
//! computes: constant folding calls it in f64, the VM calls it lane by lane
//! (or the batch forms in [`super::noise_calls`] for noise), and the
//! reference evaluator calls it too, so all three agree bit for bit at the
//! same precision.
//!
//! # Out-of-domain arguments (deterministic, never a panic or a trap)
//!
//! The rules are the builtin table's (`src/builtins`, the `domain` column):
//! IEEE 754 results, so `sqrt(-1)`, `log(-1)`, `asin(2)`, `pow(-2, 0.5)` and
//! `mod(x, 0)` and `fmod(x, 0)` are NaN and `log(0)` is -inf; `min`/`max` return the other
//! argument when one is NaN (IEEE minNum/maxNum, Rust's `f64::min`);
//! `sign(NaN) = 0`; `smoothstep(e, e, x) = step(e, x)`. The one non-IEEE
//! rule is the IR's float division (`DivF`): `a / 0 = 0`, so `normalize` of
//! the zero vector is the zero vector.

use super::intrinsic::Intrinsic;
use super::noise_calls;
use super::pattern_calls;
use super::real::Real;
use crate::noise;

/// Evaluate `intrinsic` on scalar `args` (length [`Intrinsic::arity`]).
///
/// Always inlined: the VM calls it with a literal intrinsic inside lane
/// loops, where inlining folds the `match` down to one formula.
#[inline(always)]
pub fn eval_intrinsic<R: Real>(intrinsic: Intrinsic, args: &[R]) -> R {
    use Intrinsic::*;
    debug_assert_eq!(args.len(), intrinsic.arity());
    let zero = R::ZERO;
    let one = R::ONE;
    match intrinsic {
        Sin => args[0].sin(),
        Cos => args[0].cos(),
        Tan => args[0].tan(),
        Asin => args[0].asin(),
        Acos => args[0].acos(),
        Atan => args[0].atan(),
        Atan2 => args[0].atan2(args[1]),
        Sqrt => args[0].sqrt(),
        Exp => args[0].exp(),
        Log => args[0].ln(),
        Log2 => args[0].log2(),
        Pow => args[0].powf(args[1]),
        Abs => args[0].abs(),
        Floor => args[0].floor(),
        Ceil => args[0].ceil(),
        Fract => args[0] - args[0].floor(),
        Mod => {
            let (x, y) = (args[0], args[1]);
            x - y * (x / y).floor()
        }
        Fmod => args[0].fmod(args[1]),
        Sign => {
            let x = args[0];
            if x > zero {
                one
            } else if x < zero {
                -one
            } else {
                // ±0 and NaN.
                zero
            }
        }
        Min => min(args[0], args[1]),
        Max => max(args[0], args[1]),
        Clamp => clamp(args[0], args[1], args[2]),
        Mix => args[0] * (one - args[2]) + args[1] * args[2],
        Step => {
            if args[1] < args[0] {
                zero
            } else {
                one
            }
        }
        Smoothstep => {
            let (e0, e1, x) = (args[0], args[1], args[2]);
            if e0 == e1 {
                return if x < e0 { zero } else { one };
            }
            let t = clamp((x - e0) / (e1 - e0), zero, one);
            t * t * (R::from_f64(3.0) - R::from_f64(2.0) * t)
        }
        Noise3 => noise_calls::noise3(args[0], args[1], args[2]),
        Noise4 => noise_calls::noise4(args[0], args[1], args[2], args[3]),
        ValueNoise3Linear => noise_calls::value_noise3_linear(args[0], args[1], args[2]),
        ValueNoise3Cubic => noise_calls::value_noise3_cubic(args[0], args[1], args[2]),
        ValueNoise4Linear => noise_calls::value_noise4_linear(args[0], args[1], args[2], args[3]),
        Turbulence3 { octaves } => noise_calls::turbulence3(args[0], args[1], args[2], octaves),
        Fbm3 { octaves } => noise_calls::fbm3(args[0], args[1], args[2], octaves),
        Turbulence4 { octaves } => {
            noise_calls::turbulence4(args[0], args[1], args[2], args[3], octaves)
        }
        Fbm4 { octaves } => noise_calls::fbm4(args[0], args[1], args[2], args[3], octaves),
        Turbulence3Band { max_octaves } => {
            noise_calls::turbulence3_band(args[0], args[1], args[2], args[3], max_octaves)
        }
        Fbm3Band { max_octaves } => {
            noise_calls::fbm3_band(args[0], args[1], args[2], args[3], max_octaves)
        }
        Turbulence4Band { max_octaves } => {
            noise_calls::turbulence4_band(args[0], args[1], args[2], args[3], args[4], max_octaves)
        }
        Fbm4Band { max_octaves } => {
            noise_calls::fbm4_band(args[0], args[1], args[2], args[3], args[4], max_octaves)
        }
        Spline { .. } => noise::spline_catmull_rom(args[0], &args[1..]),
        SplineLinear { .. } => noise::spline_linear(args[0], &args[1..]),
        Partial { of, axis } => noise_calls::value_and_partials(of, args).1[axis as usize],
        BasisNoise3 { .. }
        | BasisNoise4 { .. }
        | BasisFractal { .. }
        | PeriodicNoise { .. }
        | PeriodicFractal { .. } => noise_calls::basis_intrinsic(intrinsic, args),
        Cellular { .. } | CellNoise { .. } | PointHash { .. } | ControlledFractal { .. } => {
            pattern_calls::pattern_intrinsic(intrinsic, args)
        }
    }
}

/// `a / b`, and 0 when `b == 0`: the IR's `DivF` rule.
pub fn safe_div<R: Real>(a: R, b: R) -> R {
    if b == R::ZERO { R::ZERO } else { a / b }
}

/// `DivI`: truncating, 0 when `b == 0`, `i32::MIN / -1 == i32::MIN`.
pub fn div_int(a: i32, b: i32) -> i32 {
    if b == 0 { 0 } else { a.wrapping_div(b) }
}

/// `RemI`: the sign of `a`, 0 when `b == 0`, `i32::MIN % -1 == 0`.
pub fn rem_int(a: i32, b: i32) -> i32 {
    if b == 0 { 0 } else { a.wrapping_rem(b) }
}

/// The element `a[index]` reads of a table of `len` elements (`len > 0`):
/// the index clamped into `0..len`, so every index is defined (SPEC §3,
/// "Arrays"). The one definition constant folding, the VM and both
/// evaluators use (`Op::Gather`).
pub fn gather_index(index: i32, len: usize) -> usize {
    (index.max(0) as usize).min(len - 1)
}

/// `ShlI`: `a << b` with the count taken modulo 32 (so every count is
/// defined, as C's and Rust's unchecked shifts are not); bits shifted out
/// are lost, as in wrapping arithmetic.
pub fn shift_left(a: i32, b: i32) -> i32 {
    a.wrapping_shl(b as u32)
}

/// `ShrI`: `a >> b`, arithmetic (the sign bit is copied in), the count
/// taken modulo 32.
pub fn shift_right(a: i32, b: i32) -> i32 {
    a.wrapping_shr(b as u32)
}

/// IEEE minNum: the smaller, or the other argument when one is NaN.
#[inline(always)]
fn min<R: Real>(a: R, b: R) -> R {
    if a.is_nan() || b < a { b } else { a }
}

/// IEEE maxNum: the larger, or the other argument when one is NaN.
#[inline(always)]
fn max<R: Real>(a: R, b: R) -> R {
    if a.is_nan() || b > a { b } else { a }
}

#[inline(always)]
fn clamp<R: Real>(x: R, lo: R, hi: R) -> R {
    min(max(x, lo), hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval1(intrinsic: Intrinsic, x: f64) -> f64 {
        eval_intrinsic::<f64>(intrinsic, &[x])
    }

    #[test]
    fn out_of_domain_arguments_follow_ieee() {
        assert!(eval1(Intrinsic::Sqrt, -4.0).is_nan());
        assert_eq!(eval1(Intrinsic::Log, 0.0), f64::NEG_INFINITY);
        assert!(eval1(Intrinsic::Log, -1.0).is_nan());
        assert!(eval_intrinsic::<f64>(Intrinsic::Pow, &[-2.0, 0.5]).is_nan());
        assert!(eval_intrinsic::<f64>(Intrinsic::Mod, &[5.0, 0.0]).is_nan());
        assert!(eval_intrinsic::<f64>(Intrinsic::Fmod, &[5.0, 0.0]).is_nan());
        assert_eq!(eval1(Intrinsic::Log2, 0.0), f64::NEG_INFINITY);
        assert!(eval1(Intrinsic::Log2, -1.0).is_nan());
        assert!(eval1(Intrinsic::Asin, 2.0).is_nan());
        assert_eq!(eval_intrinsic::<f64>(Intrinsic::Min, &[f64::NAN, 2.0]), 2.0);
        assert_eq!(eval_intrinsic::<f64>(Intrinsic::Max, &[3.0, f64::NAN]), 3.0);
    }

    #[test]
    fn in_domain_arguments_follow_the_textbook_formulas() {
        assert_eq!(eval1(Intrinsic::Sqrt, 9.0), 3.0);
        assert_eq!(eval_intrinsic::<f64>(Intrinsic::Pow, &[-2.0, 3.0]), -8.0);
        // GLSL mod takes the sign of the divisor: -1 mod 3 = 2.
        assert_eq!(eval_intrinsic::<f64>(Intrinsic::Mod, &[-1.0, 3.0]), 2.0);
        assert_eq!(eval1(Intrinsic::Fract, -0.25), 0.75);
        // C fmod takes the sign of the dividend: fmod(-1, 3) = -1.
        assert_eq!(eval_intrinsic::<f64>(Intrinsic::Fmod, &[-1.0, 3.0]), -1.0);
        assert_eq!(eval_intrinsic::<f64>(Intrinsic::Fmod, &[7.5, -2.0]), 1.5);
        assert_eq!(eval1(Intrinsic::Log2, 8.0), 3.0);
        assert_eq!(eval_intrinsic::<f64>(Intrinsic::Step, &[0.5, 0.4]), 0.0);
        assert_eq!(eval_intrinsic::<f64>(Intrinsic::Step, &[0.5, 0.5]), 1.0);
        assert_eq!(
            eval_intrinsic::<f64>(Intrinsic::Smoothstep, &[0.0, 2.0, 1.0]),
            0.5
        );
        // Degenerate edges: a step at the edge.
        assert_eq!(
            eval_intrinsic::<f64>(Intrinsic::Smoothstep, &[1.0, 1.0, 5.0]),
            1.0
        );
        assert_eq!(
            eval_intrinsic::<f64>(Intrinsic::Smoothstep, &[1.0, 1.0, 0.5]),
            0.0
        );
        assert_eq!(
            eval_intrinsic::<f64>(Intrinsic::Mix, &[2.0, 4.0, 0.25]),
            2.5
        );
    }

    #[test]
    fn sign_distinguishes_nan_and_zero() {
        assert_eq!(eval1(Intrinsic::Sign, -3.0), -1.0);
        assert_eq!(eval1(Intrinsic::Sign, 0.0), 0.0);
        assert_eq!(eval1(Intrinsic::Sign, f64::NAN), 0.0);
    }
}
