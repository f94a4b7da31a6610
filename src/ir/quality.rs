//! The noise quality pass: the speed/accuracy knobs of the noise family,
//! applied to a lowered texture before anything is folded or emitted.
//!
//! Four knobs, each a rewrite of `Op::Call` intrinsics, so that the
//! renderer's quality presets (`render::studies::quality`) can trade the accuracy of
//! a script's noise for speed without editing the script:
//!
//! - **Basis** (Watt §8.7.1): `Noise3`, `Noise4` and every fractal sum are
//!   evaluated over [`NoiseQuality::basis`] instead of Perlin's 2002
//!   improved noise: value noise with linear or cubic interpolation, or
//!   gradient noise with the 1985 cubic fade `3t² − 2t³`. They become the
//!   `Basis*` intrinsics (the default basis leaves the IR untouched, so the
//!   default path keeps its AVX kernels). A script's explicit
//!   `vnoise(...)` (value noise) lowers to its own `ValueNoise*` intrinsic, which
//!   this pass never touches: the knob changes what `noise` means, not
//!   what a script asked for by name.
//! - **Lattice**: `Noise3`, `Noise4` and every fractal sum hashed on
//!   [`NoiseQuality::lattice`] instead of Perlin's permutation: the long
//!   lattice (`noise::NoiseLattice::Long`, period 2^32 cells per axis)
//!   does not repeat every 256 units. Like a basis, a non-default lattice
//!   makes them `Basis*` intrinsics; explicit `vnoise`, the periodic
//!   forms, cellular noise and the controlled fractals keep Perlin's
//!   lattice (their own definitions).
//! - **Band-limiting off**: a band-limited fractal `(p, footprint)` becomes
//!   the plain fixed-octave sum of `p` with its cap as the octave count
//!   (Watt's unfiltered `Σ |noise(2^i p)| / 2^i`). The footprint argument
//!   loses its last use, so dead-code elimination removes the footprint
//!   slice (`ir::footprint`): it costs nothing.
//! - **Octave cap**: every fractal call sums at most N octaves (the count
//!   of a fixed sum, the cap of a band-limited one).
//!
//! Run it on lowered IR, before `ir::optimise` (constant folding
//! evaluates noise of constants, and must see the chosen basis):
//! `CompiledTexture::from_ir_with_quality` does exactly that.

use super::{Function, Op, Stmt, StmtKind};
use crate::lanes::Intrinsic;
use crate::noise::{NoiseBasis, NoiseLattice};

/// The noise knobs a texture is compiled under.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct NoiseQuality {
    /// The lattice noise behind `noise`, `turbulence` and `fbm`.
    pub basis: NoiseBasis,
    /// The integer lattice they are hashed on.
    pub lattice: NoiseLattice,
    /// Whether `turbulence(p)` / `fbm(p)` drop octaves finer than the
    /// sample's footprint (Watt §8.7.2); off sums all of them.
    pub band_limit: bool,
    /// At most this many octaves in any fractal sum (`None`: as written).
    pub octave_cap: Option<u32>,
}

impl NoiseQuality {
    /// The language's own meaning: improved noise, band-limited, uncapped.
    pub const DEFAULT: NoiseQuality = NoiseQuality {
        basis: NoiseBasis::GradientQuintic,
        lattice: NoiseLattice::Perlin,
        band_limit: true,
        octave_cap: None,
    };

    /// Whether the pass changes nothing.
    pub fn is_default(&self) -> bool {
        *self == Self::DEFAULT
    }
}

impl Default for NoiseQuality {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Rewrite every noise-family call of `function` under `quality`.
pub fn apply_noise_quality(function: &mut Function, quality: &NoiseQuality) {
    if quality.is_default() {
        return;
    }
    rewrite_body(&mut function.body, quality);
}

fn rewrite_body(body: &mut [Stmt], quality: &NoiseQuality) {
    for stmt in body {
        match &mut stmt.kind {
            StmtKind::Def { op, .. } => {
                if let Op::Call(intrinsic, args) = op {
                    if let Some((rewritten, arity)) = rewrite_intrinsic(*intrinsic, quality) {
                        // Dropping the footprint drops the last argument.
                        args.truncate(arity);
                        *intrinsic = rewritten;
                    }
                }
            }
            StmtKind::If {
                then_body,
                else_body,
                ..
            } => {
                rewrite_body(then_body, quality);
                rewrite_body(else_body, quality);
            }
            StmtKind::For { body, .. } => rewrite_body(body, quality),
        }
    }
}

/// The shape of a fractal intrinsic, basis aside.
#[derive(Clone, Copy, Debug)]
struct FractalShape {
    turbulence: bool,
    four_d: bool,
    band_limited: bool,
    octaves: u32,
}

fn fractal_shape(intrinsic: Intrinsic) -> Option<(FractalShape, NoiseBasis)> {
    use Intrinsic::*;
    let default = NoiseBasis::GradientQuintic;
    // (A written `BasisFractal`'s lattice is replaced by the knob's, as its
    // basis is.)
    let shape = |turbulence, four_d, band_limited, octaves| FractalShape {
        turbulence,
        four_d,
        band_limited,
        octaves,
    };
    Some(match intrinsic {
        Turbulence3 { octaves } => (shape(true, false, false, octaves), default),
        Fbm3 { octaves } => (shape(false, false, false, octaves), default),
        Turbulence4 { octaves } => (shape(true, true, false, octaves), default),
        Fbm4 { octaves } => (shape(false, true, false, octaves), default),
        Turbulence3Band { max_octaves } => (shape(true, false, true, max_octaves), default),
        Fbm3Band { max_octaves } => (shape(false, false, true, max_octaves), default),
        Turbulence4Band { max_octaves } => (shape(true, true, true, max_octaves), default),
        Fbm4Band { max_octaves } => (shape(false, true, true, max_octaves), default),
        BasisFractal {
            basis,
            turbulence,
            four_d,
            band_limited,
            octaves,
            ..
        } => (shape(turbulence, four_d, band_limited, octaves), basis),
        _ => return None,
    })
}

/// The intrinsic of a fractal shape, basis and lattice: the original
/// variants for the default basis on Perlin's lattice (their batch
/// kernels), `BasisFractal` otherwise.
fn fractal_intrinsic(shape: FractalShape, basis: NoiseBasis, lattice: NoiseLattice) -> Intrinsic {
    use Intrinsic::*;
    let octaves = shape.octaves;
    let max_octaves = octaves;
    if basis != NoiseBasis::GradientQuintic || lattice != NoiseLattice::Perlin {
        return BasisFractal {
            basis,
            lattice,
            turbulence: shape.turbulence,
            four_d: shape.four_d,
            band_limited: shape.band_limited,
            octaves,
        };
    }
    match (shape.turbulence, shape.four_d, shape.band_limited) {
        (true, false, false) => Turbulence3 { octaves },
        (false, false, false) => Fbm3 { octaves },
        (true, true, false) => Turbulence4 { octaves },
        (false, true, false) => Fbm4 { octaves },
        (true, false, true) => Turbulence3Band { max_octaves },
        (false, false, true) => Fbm3Band { max_octaves },
        (true, true, true) => Turbulence4Band { max_octaves },
        (false, true, true) => Fbm4Band { max_octaves },
    }
}

/// The replacement of one intrinsic and its new arity, or `None` when the
/// knobs do not touch it.
fn rewrite_intrinsic(intrinsic: Intrinsic, quality: &NoiseQuality) -> Option<(Intrinsic, usize)> {
    let plain_noise =
        quality.basis == NoiseBasis::GradientQuintic && quality.lattice == NoiseLattice::Perlin;
    let rewritten = match intrinsic {
        Intrinsic::Noise3 if !plain_noise => Intrinsic::BasisNoise3 {
            basis: quality.basis,
            lattice: quality.lattice,
        },
        Intrinsic::Noise4 if !plain_noise => Intrinsic::BasisNoise4 {
            basis: quality.basis,
            lattice: quality.lattice,
        },
        _ => {
            let (mut shape, _written_basis) = fractal_shape(intrinsic)?;
            if !quality.band_limit {
                shape.band_limited = false;
            }
            if let Some(cap) = quality.octave_cap {
                shape.octaves = shape.octaves.min(cap);
            }
            // The knob's basis and lattice replace the improved noise on
            // Perlin's lattice the language's fractals are defined over.
            fractal_intrinsic(shape, quality.basis, quality.lattice)
        }
    };
    (rewritten != intrinsic).then(|| (rewritten, rewritten.arity()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{Builder, GlobalLane, OutputInfo};

    /// `turbulence_band(P, footprint) + noise(P) + value_noise(P)`.
    fn texture_with_every_kind() -> Function {
        let mut function = Function::new("knobs");
        let mut b = Builder::new(&mut function);
        let x = b.global(GlobalLane::Px);
        let y = b.global(GlobalLane::Py);
        let z = b.global(GlobalLane::Pz);
        let fp = b.global(GlobalLane::Footprint);
        let turbulence = b.call(
            Intrinsic::Turbulence3Band { max_octaves: 8 },
            vec![x, y, z, fp],
        );
        let noise = b.call(Intrinsic::Noise3, vec![x, y, z]);
        let value = b.call(Intrinsic::ValueNoise3Cubic, vec![x, y, z]);
        let sum = b.binary(crate::ir::BinaryOp::AddF, turbulence, noise);
        let sum = b.binary(crate::ir::BinaryOp::AddF, sum, value);
        b.finish();
        function.outputs.push(OutputInfo {
            name: String::new(),
            type_name: "float".into(),
            lanes: vec![sum],
        });
        function
    }

    fn calls(function: &Function, wanted: impl Fn(Intrinsic) -> bool) -> usize {
        function.count_calls(wanted)
    }

    #[test]
    fn the_default_quality_changes_nothing() {
        let mut function = texture_with_every_kind();
        let before = function.clone();
        apply_noise_quality(&mut function, &NoiseQuality::default());
        assert_eq!(function, before);
    }

    #[test]
    fn a_basis_rewrites_noise_and_fractals_but_not_explicit_value_noise() {
        let mut function = texture_with_every_kind();
        let quality = NoiseQuality {
            basis: NoiseBasis::ValueLinear,
            ..NoiseQuality::DEFAULT
        };
        apply_noise_quality(&mut function, &quality);
        let basis = NoiseBasis::ValueLinear;
        assert_eq!(calls(&function, |i| i == Intrinsic::Noise3), 0);
        let lattice = NoiseLattice::Perlin;
        assert_eq!(
            calls(&function, |i| i
                == Intrinsic::BasisNoise3 { basis, lattice }),
            1
        );
        assert_eq!(
            calls(&function, |i| i
                == Intrinsic::BasisFractal {
                    basis,
                    lattice,
                    turbulence: true,
                    four_d: false,
                    band_limited: true,
                    octaves: 8
                }),
            1
        );
        assert_eq!(calls(&function, |i| i == Intrinsic::ValueNoise3Cubic), 1);
    }

    #[test]
    fn the_long_lattice_rewrites_noise_and_fractals_with_the_default_basis() {
        let mut function = texture_with_every_kind();
        let quality = NoiseQuality {
            lattice: NoiseLattice::Long,
            ..NoiseQuality::DEFAULT
        };
        apply_noise_quality(&mut function, &quality);
        let basis = NoiseBasis::GradientQuintic;
        let lattice = NoiseLattice::Long;
        assert_eq!(calls(&function, |i| i == Intrinsic::Noise3), 0);
        assert_eq!(
            calls(&function, |i| i
                == Intrinsic::BasisNoise3 { basis, lattice }),
            1
        );
        assert_eq!(
            calls(&function, |i| i
                == Intrinsic::BasisFractal {
                    basis,
                    lattice,
                    turbulence: true,
                    four_d: false,
                    band_limited: true,
                    octaves: 8
                }),
            1
        );
        // A script's explicit value noise keeps Perlin's lattice.
        assert_eq!(calls(&function, |i| i == Intrinsic::ValueNoise3Cubic), 1);
    }

    #[test]
    fn band_limit_off_drops_the_footprint_and_the_cap_bounds_octaves() {
        let mut function = texture_with_every_kind();
        let quality = NoiseQuality {
            band_limit: false,
            octave_cap: Some(3),
            ..NoiseQuality::DEFAULT
        };
        apply_noise_quality(&mut function, &quality);
        let mut found = Vec::new();
        for stmt in &function.body {
            if let StmtKind::Def {
                op: Op::Call(intrinsic, args),
                ..
            } = &stmt.kind
            {
                if intrinsic.is_noise() {
                    found.push((*intrinsic, args.len()));
                }
            }
        }
        assert!(found.contains(&(Intrinsic::Turbulence3 { octaves: 3 }, 3)));
        assert!(found.contains(&(Intrinsic::Noise3, 3)));
        assert!(
            !found
                .iter()
                .any(|(i, _)| matches!(i, Intrinsic::Turbulence3Band { .. }))
        );
    }
}
