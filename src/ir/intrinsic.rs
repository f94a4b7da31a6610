//! Lane-level builtin functions of the IR, and their exact scalar meaning.
//!
//! The front end's builtin table names source-level overloads (`dot(vec3,
//! vec3)`, `noise(vec3)`, ...); the lowering turns each into IR arithmetic
//! plus these lane-level intrinsics. [`eval_intrinsic`] is the one
//! definition of what each intrinsic computes: constant folding calls it in
//! f64, the VM calls it lane by lane (or the batch forms of [`Real`] for
//! noise), and the reference evaluator calls it too, so all three agree bit
//! for bit at the same precision.
//!
//! # Out-of-domain arguments (deterministic, never a panic or a trap)
//!
//! The rules are the builtin table's (`src/builtins`, the `domain` column):
//! IEEE 754 results, so `sqrt(-1)`, `log(-1)`, `asin(2)`, `pow(-2, 0.5)` and
//! `mod(x, 0)` are NaN and `log(0)` is -inf; `min`/`max` return the other
//! argument when one is NaN (IEEE minNum/maxNum, Rust's `f64::min`);
//! `sign(NaN) = 0`; `smoothstep(e, e, x) = step(e, x)`. The one non-IEEE
//! rule is the IR's float division (`DivF`): `a / 0 = 0`, so `normalize` of
//! the zero vector is the zero vector.

use crate::ir::semantics_real::Real;
use crate::noise::NoiseBasis;

/// A lane-level builtin. Arguments and result are floats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Intrinsic {
    Sin,
    Cos,
    Tan,
    /// IEEE `asin` (NaN outside [-1, 1]).
    Asin,
    /// IEEE `acos` (NaN outside [-1, 1]).
    Acos,
    Atan,
    /// `atan2(y, x)`, arguments in that order.
    Atan2,
    /// IEEE `sqrt` (NaN for x < 0).
    Sqrt,
    Exp,
    /// Natural log (IEEE: -inf at 0, NaN below).
    Log,
    /// IEEE `pow(x, y)`.
    Pow,
    Abs,
    Floor,
    Ceil,
    /// `x - floor(x)`.
    Fract,
    /// GLSL `mod(x, y) = x - y * floor(x / y)` (NaN when y = 0).
    Mod,
    /// `-1`, `0` or `1`; `sign(±0) = sign(NaN) = 0`.
    Sign,
    /// IEEE minNum (the other argument when one is NaN).
    Min,
    /// IEEE maxNum (the other argument when one is NaN).
    Max,
    /// `min(max(x, lo), hi)` with the formulas above.
    Clamp,
    /// `a * (1 - t) + b * t`.
    Mix,
    /// `step(edge, x) = if x < edge { 0 } else { 1 }`.
    Step,
    /// `smoothstep(e0, e1, x)`: `t = clamp((x - e0) / (e1 - e0), 0, 1)`,
    /// `t * t * (3 - 2 t)`; `step(e0, x)` when e0 = e1.
    Smoothstep,
    /// Perlin's 2002 improved noise at (x, y, z).
    Noise3,
    /// Its 4D extension at (x, y, z, t).
    Noise4,
    /// Value lattice noise, trilinear interpolation.
    ValueNoise3Linear,
    /// Value lattice noise, cubic (smoothstep-weighted) interpolation.
    ValueNoise3Cubic,
    /// 4D value lattice noise over (x, y, z, t), linear interpolation.
    ValueNoise4Linear,
    /// `sum_{i < octaves} |noise(2^i p)| / 2^i` (Watt §8.7.2), unfiltered.
    Turbulence3 {
        octaves: u32,
    },
    /// Signed sibling of `Turbulence3`.
    Fbm3 {
        octaves: u32,
    },
    /// 4D turbulence over (x, y, z, t).
    Turbulence4 {
        octaves: u32,
    },
    /// 4D fBm over (x, y, z, t).
    Fbm4 {
        octaves: u32,
    },
    /// Band-limited turbulence: arguments (x, y, z, footprint); octaves
    /// finer than the footprint are dropped and faded in smoothly.
    Turbulence3Band {
        max_octaves: u32,
    },
    /// Band-limited fBm, arguments (x, y, z, footprint).
    Fbm3Band {
        max_octaves: u32,
    },
    /// Band-limited 4D turbulence, arguments (x, y, z, t, footprint).
    Turbulence4Band {
        max_octaves: u32,
    },
    /// Band-limited 4D fBm, arguments (x, y, z, t, footprint).
    Fbm4Band {
        max_octaves: u32,
    },
    /// Catmull-Rom spline through `knots` values: arguments (t, k_0 .. k_{n-1}).
    Spline {
        knots: u32,
    },
    /// Piecewise-linear spline through `knots` values: (t, k_0 .. k_{n-1}).
    SplineLinear {
        knots: u32,
    },
    /// `noise(x, y, z)` under a non-default lattice basis: what the quality
    /// pass (`ir::quality`) turns `Noise3` into. Never written by lowering,
    /// so a script's `vnoise(...)` keeps its own intrinsic.
    BasisNoise3 {
        basis: NoiseBasis,
    },
    /// `noise(x, y, z, t)` under a non-default basis (see `BasisNoise3`).
    BasisNoise4 {
        basis: NoiseBasis,
    },
    /// A fractal sum (Watt §8.7.2) under a non-default basis, inserted by
    /// the quality pass. Arguments: (x, y, z), then t when `four_d`, then
    /// the footprint when `band_limited`; `turbulence` sums |noise|, else
    /// signed noise (fBm). `octaves` is the count, or the cap when
    /// band-limited.
    BasisFractal {
        basis: NoiseBasis,
        turbulence: bool,
        four_d: bool,
        band_limited: bool,
        octaves: u32,
    },
    /// The partial derivative of intrinsic `of` with respect to its
    /// argument `axis`, at the same arguments as `of` (added by
    /// `ir::autodiff`; for splines only `axis = 0`, the parameter `t`).
    /// The VM fuses a run of these with the value into one lattice pass.
    Partial {
        of: GradientKernel,
        axis: u32,
    },
}

/// An intrinsic whose analytic partial derivatives come from a kernel of
/// `noise::analytic_gradient` (one pass giving the value and all partials)
/// rather than from IR arithmetic: the noise family and the splines.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GradientKernel {
    Noise3,
    Noise4,
    ValueNoise3Linear,
    ValueNoise3Cubic,
    ValueNoise4Linear,
    Turbulence3 {
        octaves: u32,
    },
    Fbm3 {
        octaves: u32,
    },
    Turbulence4 {
        octaves: u32,
    },
    Fbm4 {
        octaves: u32,
    },
    Turbulence3Band {
        max_octaves: u32,
    },
    Fbm3Band {
        max_octaves: u32,
    },
    Turbulence4Band {
        max_octaves: u32,
    },
    Fbm4Band {
        max_octaves: u32,
    },
    Spline {
        knots: u32,
    },
    SplineLinear {
        knots: u32,
    },
    BasisNoise3 {
        basis: NoiseBasis,
    },
    BasisNoise4 {
        basis: NoiseBasis,
    },
    BasisFractal {
        basis: NoiseBasis,
        turbulence: bool,
        four_d: bool,
        band_limited: bool,
        octaves: u32,
    },
}

impl GradientKernel {
    /// The kernel of `intrinsic`, if it has one.
    pub fn of(intrinsic: Intrinsic) -> Option<GradientKernel> {
        use Intrinsic as I;
        Some(match intrinsic {
            I::Noise3 => GradientKernel::Noise3,
            I::Noise4 => GradientKernel::Noise4,
            I::ValueNoise3Linear => GradientKernel::ValueNoise3Linear,
            I::ValueNoise3Cubic => GradientKernel::ValueNoise3Cubic,
            I::ValueNoise4Linear => GradientKernel::ValueNoise4Linear,
            I::Turbulence3 { octaves } => GradientKernel::Turbulence3 { octaves },
            I::Fbm3 { octaves } => GradientKernel::Fbm3 { octaves },
            I::Turbulence4 { octaves } => GradientKernel::Turbulence4 { octaves },
            I::Fbm4 { octaves } => GradientKernel::Fbm4 { octaves },
            I::Turbulence3Band { max_octaves } => GradientKernel::Turbulence3Band { max_octaves },
            I::Fbm3Band { max_octaves } => GradientKernel::Fbm3Band { max_octaves },
            I::Turbulence4Band { max_octaves } => GradientKernel::Turbulence4Band { max_octaves },
            I::Fbm4Band { max_octaves } => GradientKernel::Fbm4Band { max_octaves },
            I::Spline { knots } => GradientKernel::Spline { knots },
            I::SplineLinear { knots } => GradientKernel::SplineLinear { knots },
            I::BasisNoise3 { basis } => GradientKernel::BasisNoise3 { basis },
            I::BasisNoise4 { basis } => GradientKernel::BasisNoise4 { basis },
            I::BasisFractal {
                basis,
                turbulence,
                four_d,
                band_limited,
                octaves,
            } => GradientKernel::BasisFractal {
                basis,
                turbulence,
                four_d,
                band_limited,
                octaves,
            },
            _ => return None,
        })
    }

    /// The intrinsic this is the kernel of.
    pub fn intrinsic(self) -> Intrinsic {
        use GradientKernel as G;
        match self {
            G::Noise3 => Intrinsic::Noise3,
            G::Noise4 => Intrinsic::Noise4,
            G::ValueNoise3Linear => Intrinsic::ValueNoise3Linear,
            G::ValueNoise3Cubic => Intrinsic::ValueNoise3Cubic,
            G::ValueNoise4Linear => Intrinsic::ValueNoise4Linear,
            G::Turbulence3 { octaves } => Intrinsic::Turbulence3 { octaves },
            G::Fbm3 { octaves } => Intrinsic::Fbm3 { octaves },
            G::Turbulence4 { octaves } => Intrinsic::Turbulence4 { octaves },
            G::Fbm4 { octaves } => Intrinsic::Fbm4 { octaves },
            G::Turbulence3Band { max_octaves } => Intrinsic::Turbulence3Band { max_octaves },
            G::Fbm3Band { max_octaves } => Intrinsic::Fbm3Band { max_octaves },
            G::Turbulence4Band { max_octaves } => Intrinsic::Turbulence4Band { max_octaves },
            G::Fbm4Band { max_octaves } => Intrinsic::Fbm4Band { max_octaves },
            G::Spline { knots } => Intrinsic::Spline { knots },
            G::SplineLinear { knots } => Intrinsic::SplineLinear { knots },
            G::BasisNoise3 { basis } => Intrinsic::BasisNoise3 { basis },
            G::BasisNoise4 { basis } => Intrinsic::BasisNoise4 { basis },
            G::BasisFractal {
                basis,
                turbulence,
                four_d,
                band_limited,
                octaves,
            } => Intrinsic::BasisFractal {
                basis,
                turbulence,
                four_d,
                band_limited,
                octaves,
            },
        }
    }

    /// How many leading arguments have a partial (x, y, z[, t]); the rest
    /// (a band-limited footprint, spline knots) are handled otherwise.
    pub fn differentiable_arguments(self) -> usize {
        use GradientKernel as G;
        match self {
            G::Noise3
            | G::ValueNoise3Linear
            | G::ValueNoise3Cubic
            | G::Turbulence3 { .. }
            | G::Fbm3 { .. }
            | G::Turbulence3Band { .. }
            | G::Fbm3Band { .. } => 3,
            G::Noise4
            | G::ValueNoise4Linear
            | G::Turbulence4 { .. }
            | G::Fbm4 { .. }
            | G::Turbulence4Band { .. }
            | G::Fbm4Band { .. } => 4,
            G::BasisNoise3 { .. } | G::BasisFractal { four_d: false, .. } => 3,
            G::BasisNoise4 { .. } | G::BasisFractal { four_d: true, .. } => 4,
            G::Spline { .. } | G::SplineLinear { .. } => 1,
        }
    }
}

impl Intrinsic {
    /// The number of float arguments.
    pub fn arity(self) -> usize {
        use Intrinsic::*;
        match self {
            Sin | Cos | Tan | Asin | Acos | Atan | Sqrt | Exp | Log | Abs | Floor | Ceil
            | Fract | Sign => 1,
            Atan2 | Pow | Mod | Min | Max | Step => 2,
            Clamp | Mix | Smoothstep => 3,
            Noise3 | ValueNoise3Linear | ValueNoise3Cubic => 3,
            Turbulence3 { .. } | Fbm3 { .. } => 3,
            Noise4 | ValueNoise4Linear | Turbulence4 { .. } | Fbm4 { .. } => 4,
            Turbulence3Band { .. } | Fbm3Band { .. } => 4,
            Turbulence4Band { .. } | Fbm4Band { .. } => 5,
            Spline { knots } | SplineLinear { knots } => 1 + knots as usize,
            Partial { of, .. } => of.intrinsic().arity(),
            BasisNoise3 { .. } => 3,
            BasisNoise4 { .. } => 4,
            BasisFractal {
                four_d,
                band_limited,
                ..
            } => 3 + usize::from(four_d) + usize::from(band_limited),
        }
    }

    /// Noise-family intrinsics: expensive, and evaluated batch-wide by the
    /// VM through the noise library's batch forms.
    pub fn is_noise(self) -> bool {
        use Intrinsic::*;
        matches!(
            self,
            Noise3
                | Noise4
                | ValueNoise3Linear
                | ValueNoise3Cubic
                | ValueNoise4Linear
                | Turbulence3 { .. }
                | Fbm3 { .. }
                | Turbulence4 { .. }
                | Fbm4 { .. }
                | Turbulence3Band { .. }
                | Fbm3Band { .. }
                | Turbulence4Band { .. }
                | Fbm4Band { .. }
                | Partial { .. }
                | BasisNoise3 { .. }
                | BasisNoise4 { .. }
                | BasisFractal { .. }
        )
    }

    /// Noise intrinsics under a non-default basis (inserted by
    /// `ir::quality`): the VM runs them through the noise library's
    /// portable batch forms (`Inst::NoiseBatch`).
    pub fn is_basis_noise(self) -> bool {
        matches!(
            self,
            Intrinsic::BasisNoise3 { .. }
                | Intrinsic::BasisNoise4 { .. }
                | Intrinsic::BasisFractal { .. }
        )
    }

    /// Intrinsics over four dimensions (x, y, z, t): what a texture that
    /// never reads `time` must not pay for after specialisation.
    pub fn is_4d(self) -> bool {
        use Intrinsic::*;
        matches!(
            self,
            Noise4
                | ValueNoise4Linear
                | Turbulence4 { .. }
                | Fbm4 { .. }
                | Turbulence4Band { .. }
                | Fbm4Band { .. }
                | BasisNoise4 { .. }
                | BasisFractal { four_d: true, .. }
        ) || matches!(self, Partial { of, .. } if of.intrinsic().is_4d())
    }

    /// The variant name in lower case, for disassembly (`turbulence3band`).
    /// Basis variants are named after the intrinsic they replace, with the
    /// basis in brackets (`turbulence3band[value-cubic]`).
    pub fn lowercase_name(self) -> String {
        use Intrinsic::*;
        let basis_suffix = |basis: NoiseBasis| crate::ir::quality::basis_name(basis);
        match self {
            BasisNoise3 { basis } => return format!("noise3[{}]", basis_suffix(basis)),
            BasisNoise4 { basis } => return format!("noise4[{}]", basis_suffix(basis)),
            BasisFractal {
                basis,
                turbulence,
                four_d,
                band_limited,
                ..
            } => {
                return format!(
                    "{}{}{}[{}]",
                    if turbulence { "turbulence" } else { "fbm" },
                    if four_d { "4" } else { "3" },
                    if band_limited { "band" } else { "" },
                    basis_suffix(basis)
                );
            }
            _ => {}
        }
        format!("{self:?}")
            .split([' ', '{'])
            .next()
            .unwrap_or_default()
            .to_lowercase()
    }
}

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
        Pow => args[0].powf(args[1]),
        Abs => args[0].abs(),
        Floor => args[0].floor(),
        Ceil => args[0].ceil(),
        Fract => args[0] - args[0].floor(),
        Mod => {
            let (x, y) = (args[0], args[1]);
            x - y * (x / y).floor()
        }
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
        Noise3 => R::noise3(args[0], args[1], args[2]),
        Noise4 => R::noise4(args[0], args[1], args[2], args[3]),
        ValueNoise3Linear => R::value_noise3_linear(args[0], args[1], args[2]),
        ValueNoise3Cubic => R::value_noise3_cubic(args[0], args[1], args[2]),
        ValueNoise4Linear => R::value_noise4_linear(args[0], args[1], args[2], args[3]),
        Turbulence3 { octaves } => R::turbulence3(args[0], args[1], args[2], octaves),
        Fbm3 { octaves } => R::fbm3(args[0], args[1], args[2], octaves),
        Turbulence4 { octaves } => R::turbulence4(args[0], args[1], args[2], args[3], octaves),
        Fbm4 { octaves } => R::fbm4(args[0], args[1], args[2], args[3], octaves),
        Turbulence3Band { max_octaves } => {
            R::turbulence3_band(args[0], args[1], args[2], args[3], max_octaves)
        }
        Fbm3Band { max_octaves } => R::fbm3_band(args[0], args[1], args[2], args[3], max_octaves),
        Turbulence4Band { max_octaves } => {
            R::turbulence4_band(args[0], args[1], args[2], args[3], args[4], max_octaves)
        }
        Fbm4Band { max_octaves } => {
            R::fbm4_band(args[0], args[1], args[2], args[3], args[4], max_octaves)
        }
        Spline { .. } => R::spline_catmull_rom(args[0], &args[1..]),
        SplineLinear { .. } => R::spline_linear(args[0], &args[1..]),
        Partial { of, axis } => R::value_and_partials(of, args).1[axis as usize],
        BasisNoise3 { .. } | BasisNoise4 { .. } | BasisFractal { .. } => {
            R::basis_intrinsic(intrinsic, args)
        }
    }
}

/// `a / b`, and 0 when `b == 0`: the IR's `DivF` rule.
pub fn safe_div<R: Real>(a: R, b: R) -> R {
    if b == R::ZERO { R::ZERO } else { a / b }
}

/// IEEE minNum: the smaller, or the other argument when one is NaN.
fn min<R: Real>(a: R, b: R) -> R {
    if a.is_nan() || b < a { b } else { a }
}

/// IEEE maxNum: the larger, or the other argument when one is NaN.
fn max<R: Real>(a: R, b: R) -> R {
    if a.is_nan() || b > a { b } else { a }
}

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

    #[test]
    fn arity_matches_spline_knot_count() {
        assert_eq!(Intrinsic::Spline { knots: 4 }.arity(), 5);
        assert_eq!(Intrinsic::Turbulence4Band { max_octaves: 8 }.arity(), 5);
    }
}
