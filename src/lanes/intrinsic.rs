//! The lane-level builtins (intrinsics): what the IR calls, the VM's
//! instructions carry and constant folding evaluates.
//!
//! The front end's builtin table names source-level overloads (`dot(vec3,
//! vec3)`, `noise(vec3)`, ...); the lowering turns each into IR arithmetic
//! plus these lane-level intrinsics. This file names them and their shapes
//! (arity, family); what each computes is `eval_intrinsic`, in `semantics.rs`.

use crate::noise::{CellFeature, CellMetric, FractalKind, NoiseBasis, NoiseLattice};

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
    /// Base-2 logarithm (IEEE: -inf at 0, NaN below).
    Log2,
    /// IEEE `pow(x, y)`.
    Pow,
    Abs,
    Floor,
    Ceil,
    /// `x - floor(x)`.
    Fract,
    /// GLSL `mod(x, y) = x - y * floor(x / y)` (NaN when y = 0).
    Mod,
    /// C `fmod(x, y)`: the exact remainder of truncated division, the sign
    /// of x (NaN when y = 0).
    Fmod,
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
    /// `noise(x, y, z)` under a non-default lattice basis or lattice: what
    /// the quality pass (`ir::quality`) turns `Noise3` into. Never written
    /// by lowering, so a script's `vnoise(...)` keeps its own intrinsic.
    BasisNoise3 {
        basis: NoiseBasis,
        lattice: NoiseLattice,
    },
    /// `noise(x, y, z, t)` under a non-default basis or lattice (see
    /// `BasisNoise3`).
    BasisNoise4 {
        basis: NoiseBasis,
        lattice: NoiseLattice,
    },
    /// A fractal sum (Watt §8.7.2) under a non-default basis or lattice,
    /// inserted by the quality pass. Arguments: (x, y, z), then t when `four_d`, then
    /// the footprint when `band_limited`; `turbulence` sums |noise|, else
    /// signed noise (fBm). `octaves` is the count, or the cap when
    /// band-limited.
    BasisFractal {
        basis: NoiseBasis,
        lattice: NoiseLattice,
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
    /// Cellular noise (`noise::cellular`): arguments the point's `dims`
    /// coordinates (2, 3 or 4), then, when `periodic`, the `dims` periods
    /// (`noise::periodic_cellular`), then the jitter.
    Cellular {
        dims: u8,
        metric: CellMetric,
        feature: CellFeature,
        periodic: bool,
    },
    /// `cellnoise`: the id of the integer cell of the point's `dims`
    /// coordinates (`noise::cell_noise`).
    CellNoise {
        dims: u8,
    },
    /// `hash`: white noise of the point's `dims` coordinates
    /// (`noise::point_hash`).
    PointHash {
        dims: u8,
    },
    /// A fractal sum with per-sample controls
    /// (`noise::controlled_fractal3`): arguments (x, y, z, octaves,
    /// lacunarity, gain, offset, footprint).
    ControlledFractal {
        kind: FractalKind,
    },
    /// Periodic improved noise (`pnoise`, `noise::periodic_noise3/4`):
    /// arguments the point's `dims` coordinates (3 or 4), then one period
    /// per coordinate.
    PeriodicNoise {
        dims: u8,
    },
    /// A periodic fractal sum (`pturbulence` when `turbulence`, else
    /// `pfbm`): coordinates, periods, then the footprint when
    /// `band_limited`; `octaves` is the count, or the cap when band-limited.
    PeriodicFractal {
        dims: u8,
        turbulence: bool,
        band_limited: bool,
        octaves: u32,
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
        lattice: NoiseLattice,
    },
    BasisNoise4 {
        basis: NoiseBasis,
        lattice: NoiseLattice,
    },
    BasisFractal {
        basis: NoiseBasis,
        lattice: NoiseLattice,
        turbulence: bool,
        four_d: bool,
        band_limited: bool,
        octaves: u32,
    },
    /// A cellular distance (F1, F2 or F2 − F1; see `Intrinsic::Cellular`).
    Cellular {
        dims: u8,
        metric: CellMetric,
        feature: CellFeature,
        periodic: bool,
    },
    ControlledFractal {
        kind: FractalKind,
    },
    PeriodicNoise {
        dims: u8,
    },
    PeriodicFractal {
        dims: u8,
        turbulence: bool,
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
            I::BasisNoise3 { basis, lattice } => GradientKernel::BasisNoise3 { basis, lattice },
            I::BasisNoise4 { basis, lattice } => GradientKernel::BasisNoise4 { basis, lattice },
            I::BasisFractal {
                basis,
                lattice,
                turbulence,
                four_d,
                band_limited,
                octaves,
            } => GradientKernel::BasisFractal {
                basis,
                lattice,
                turbulence,
                four_d,
                band_limited,
                octaves,
            },
            I::Cellular {
                dims,
                metric,
                feature,
                periodic,
            } if feature.is_distance() => GradientKernel::Cellular {
                dims,
                metric,
                feature,
                periodic,
            },
            I::ControlledFractal { kind } => GradientKernel::ControlledFractal { kind },
            I::PeriodicNoise { dims } => GradientKernel::PeriodicNoise { dims },
            I::PeriodicFractal {
                dims,
                turbulence,
                band_limited,
                octaves,
            } => GradientKernel::PeriodicFractal {
                dims,
                turbulence,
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
            G::BasisNoise3 { basis, lattice } => Intrinsic::BasisNoise3 { basis, lattice },
            G::BasisNoise4 { basis, lattice } => Intrinsic::BasisNoise4 { basis, lattice },
            G::BasisFractal {
                basis,
                lattice,
                turbulence,
                four_d,
                band_limited,
                octaves,
            } => Intrinsic::BasisFractal {
                basis,
                lattice,
                turbulence,
                four_d,
                band_limited,
                octaves,
            },
            G::Cellular {
                dims,
                metric,
                feature,
                periodic,
            } => Intrinsic::Cellular {
                dims,
                metric,
                feature,
                periodic,
            },
            G::ControlledFractal { kind } => Intrinsic::ControlledFractal { kind },
            G::PeriodicNoise { dims } => Intrinsic::PeriodicNoise { dims },
            G::PeriodicFractal {
                dims,
                turbulence,
                band_limited,
                octaves,
            } => Intrinsic::PeriodicFractal {
                dims,
                turbulence,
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
            G::Cellular { dims, .. } => usize::from(dims),
            G::ControlledFractal { .. } => 3,
            // The periods are integers in effect: piecewise constant.
            G::PeriodicNoise { dims } | G::PeriodicFractal { dims, .. } => usize::from(dims),
        }
    }
}

impl Intrinsic {
    /// The number of float arguments.
    pub fn arity(self) -> usize {
        use Intrinsic::*;
        match self {
            Sin | Cos | Tan | Asin | Acos | Atan | Sqrt | Exp | Log | Log2 | Abs | Floor | Ceil
            | Fract | Sign => 1,
            Atan2 | Pow | Mod | Fmod | Min | Max | Step => 2,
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
            Cellular { dims, periodic, .. } => usize::from(dims) * (1 + usize::from(periodic)) + 1,
            CellNoise { dims } | PointHash { dims } => usize::from(dims),
            ControlledFractal { .. } => 8,
            PeriodicNoise { dims } => 2 * usize::from(dims),
            PeriodicFractal {
                dims, band_limited, ..
            } => 2 * usize::from(dims) + usize::from(band_limited),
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
                | Cellular { .. }
                | CellNoise { .. }
                | PointHash { .. }
                | ControlledFractal { .. }
                | PeriodicNoise { .. }
                | PeriodicFractal { .. }
        )
    }

    /// The pattern vocabulary of `lanes::pattern_calls` (the cellular
    /// family and the controlled fractals): the VM runs them through its
    /// batch form (`Inst::NoiseBatch`).
    pub fn is_pattern(self) -> bool {
        matches!(
            self,
            Intrinsic::Cellular { .. }
                | Intrinsic::CellNoise { .. }
                | Intrinsic::PointHash { .. }
                | Intrinsic::ControlledFractal { .. }
        )
    }

    /// Noise intrinsics under a non-default basis (inserted by
    /// `ir::quality`), and the periodic forms: the VM runs them through
    /// the noise library's batch forms (`Inst::NoiseBatch`,
    /// `noise_calls::basis_intrinsic_batch`).
    pub fn is_basis_noise(self) -> bool {
        matches!(
            self,
            Intrinsic::BasisNoise3 { .. }
                | Intrinsic::BasisNoise4 { .. }
                | Intrinsic::BasisFractal { .. }
                | Intrinsic::PeriodicNoise { .. }
                | Intrinsic::PeriodicFractal { .. }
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
                | Cellular { dims: 4, .. }
                | CellNoise { dims: 4 }
                | PointHash { dims: 4 }
                | PeriodicNoise { dims: 4 }
                | PeriodicFractal { dims: 4, .. }
        ) || matches!(self, Partial { of, .. } if of.intrinsic().is_4d())
    }

    /// The variant name in lower case, for disassembly (`turbulence3band`).
    /// Basis variants are named after the intrinsic they replace, with the
    /// basis in brackets (`turbulence3band[value-cubic]`).
    pub fn lowercase_name(self) -> String {
        use Intrinsic::*;
        // The lattice is named only when it is not Perlin's.
        let basis_suffix = |basis: NoiseBasis, lattice: NoiseLattice| match lattice {
            NoiseLattice::Perlin => basis.name().to_string(),
            _ => format!("{} {}", basis.name(), lattice.name()),
        };
        match self {
            BasisNoise3 { basis, lattice } => {
                return format!("noise3[{}]", basis_suffix(basis, lattice));
            }
            BasisNoise4 { basis, lattice } => {
                return format!("noise4[{}]", basis_suffix(basis, lattice));
            }
            BasisFractal {
                basis,
                lattice,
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
                    basis_suffix(basis, lattice)
                );
            }
            Cellular {
                dims,
                metric,
                feature,
                periodic,
            } => {
                let p = if periodic { "p" } else { "" };
                return format!("{p}cellular{dims}[{} {}]", metric.name(), feature.name());
            }
            CellNoise { dims } => return format!("cellnoise{dims}"),
            PointHash { dims } => return format!("hash{dims}"),
            ControlledFractal { kind } => return format!("{}3controlled", kind.name()),
            PeriodicNoise { dims } => return format!("pnoise{dims}"),
            PeriodicFractal {
                dims,
                turbulence,
                band_limited,
                ..
            } => {
                return format!(
                    "p{}{dims}{}",
                    if turbulence { "turbulence" } else { "fbm" },
                    if band_limited { "band" } else { "" }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arity_matches_spline_knot_count() {
        assert_eq!(Intrinsic::Spline { knots: 4 }.arity(), 5);
        assert_eq!(Intrinsic::Turbulence4Band { max_octaves: 8 }.arity(), 5);
    }
}
