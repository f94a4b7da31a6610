//! The quality flags, shared: `NoiseQualityArgs` by `eval` and `disasm`
//! (what changes the bytecode), `QualityArgs` (those plus precision, bump,
//! mip-mapping and the presets) by `render` and `animate`. Each struct is
//! flattened into its subcommands with `#[command(flatten)]`, so the flags
//! are spelt and documented once.

use clap::{Args, ValueEnum};
use texl::ir::quality::NoiseQuality;
use texl::noise::{NoiseBasis, NoiseLattice};
use texl::render::studies::quality::{QualityPreset, RenderQuality};
use texl::render::texturing::bump::BumpMethod;
use texl::render::texturing::texl::{Precision, TextureQuality};

/// `--noise-basis`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum NoiseBasisArg {
    /// Value lattice noise, trilinear: cheapest, axis-aligned artefacts.
    ValueLinear,
    /// Value lattice noise, tricubic (64 lattice values per sample).
    ValueCubic,
    /// Gradient noise with Perlin's 1985 cubic fade 3t²−2t³.
    GradientCubic,
    /// Perlin's 2002 improved noise, quintic fade (the language's default).
    GradientQuintic,
}

impl NoiseBasisArg {
    fn basis(self) -> NoiseBasis {
        match self {
            NoiseBasisArg::ValueLinear => NoiseBasis::ValueLinear,
            NoiseBasisArg::ValueCubic => NoiseBasis::ValueCubic,
            NoiseBasisArg::GradientCubic => NoiseBasis::GradientCubicFade,
            NoiseBasisArg::GradientQuintic => NoiseBasis::GradientQuintic,
        }
    }
}

/// `--noise-lattice`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum NoiseLatticeArg {
    /// Perlin's permutation, the reference (the default): the pattern
    /// repeats every 256 units of texture space along each axis.
    Perlin,
    /// The integer cell hashed: repeats only every 2^32 units, so a
    /// world-space texture on a large terrain shows no repeat.
    Long,
}

impl NoiseLatticeArg {
    pub fn lattice(self) -> NoiseLattice {
        match self {
            NoiseLatticeArg::Perlin => NoiseLattice::Perlin,
            NoiseLatticeArg::Long => NoiseLattice::Long,
        }
    }
}

/// `--precision`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PrecisionArg {
    /// Single precision (the default): f32 fractions on an exact lattice —
    /// a batch whose texture-space points are an f64 origin plus f32
    /// offsets takes noise's lattice cell from the origin.
    F32,
    /// Double precision: everything in f64 (a batch's origin plus offset
    /// widened to f64); slower.
    F64,
}

/// `--bump-method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BumpMethodArg {
    /// Finite differences: two extra texture evaluations per batch.
    Fd,
    /// Automatic differentiation in the VM (falls back to finite
    /// differences, counted, where the texture cannot provide it).
    Ad,
}

/// `--quality`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum QualityPresetArg {
    /// Fast previews: 4 spp, finite-difference bump (3.2–3.9× faster than
    /// good; docs/TRADEOFFS.md).
    Draft,
    /// 16 spp with the language's defaults.
    Good,
    /// 64 spp, f64 textures, AD bump, mip-mapped images (≈ 4× good's time).
    Best,
}

impl QualityPresetArg {
    fn preset(self) -> QualityPreset {
        match self {
            QualityPresetArg::Draft => QualityPreset::Draft,
            QualityPresetArg::Good => QualityPreset::Good,
            QualityPresetArg::Best => QualityPreset::Best,
        }
    }
}

/// The compile-time noise knobs.
#[derive(Args, Debug, Clone, Default)]
pub struct NoiseQualityArgs {
    /// The lattice noise behind noise(), turbulence() and fbm(); a script's
    /// explicit vnoise() (value noise) calls keep their own meaning.
    #[arg(long, value_enum, value_name = "BASIS")]
    pub noise_basis: Option<NoiseBasisArg>,
    /// The integer lattice noise(), turbulence() and fbm() are hashed on
    /// (a scene texture's own `lattice` key wins for that texture).
    #[arg(long, value_enum, value_name = "LATTICE")]
    pub noise_lattice: Option<NoiseLatticeArg>,
    /// Sum every octave of turbulence(p)/fbm(p) unfiltered instead of
    /// dropping those finer than the sample's footprint.
    #[arg(long)]
    pub no_band_limit: bool,
    /// At most N octaves in every turbulence/fbm call (N >= 1).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=64))]
    pub max_octaves: Option<u32>,
}

impl NoiseQualityArgs {
    /// These flags over `base` (a preset's, or the defaults).
    pub fn apply_to(&self, base: NoiseQuality) -> NoiseQuality {
        NoiseQuality {
            basis: self.noise_basis.map_or(base.basis, NoiseBasisArg::basis),
            lattice: self
                .noise_lattice
                .map_or(base.lattice, NoiseLatticeArg::lattice),
            band_limit: base.band_limit && !self.no_band_limit,
            octave_cap: self.max_octaves.or(base.octave_cap),
        }
    }

    /// The flags over the language's defaults.
    pub fn noise_quality(&self) -> NoiseQuality {
        self.apply_to(NoiseQuality::DEFAULT)
    }
}

/// Every quality knob of `render` and `animate`.
#[derive(Args, Debug, Clone, Default)]
pub struct QualityArgs {
    /// A preset of samples per pixel and knobs; the flags below and --spp
    /// override its parts.
    #[arg(long, value_enum, value_name = "PRESET")]
    pub quality: Option<QualityPresetArg>,
    #[command(flatten)]
    pub noise: NoiseQualityArgs,
    /// The floating-point type textures are evaluated in.
    #[arg(long, value_enum)]
    pub precision: Option<PrecisionArg>,
    /// Bump derivatives for every material, overriding the scene's
    /// bump_method.
    #[arg(long, value_enum, value_name = "METHOD")]
    pub bump_method: Option<BumpMethodArg>,
    /// Sample image textures bilinearly at full resolution instead of
    /// mip-mapping them (trilinear).
    #[arg(long)]
    pub no_mip: bool,
}

impl QualityArgs {
    /// The knobs, and the preset's samples per pixel when a preset is given
    /// (an explicit --spp wins over it, at the caller).
    pub fn resolve(&self) -> (RenderQuality, Option<u32>) {
        let (base, preset_spp) = match self.quality {
            Some(preset) => {
                let settings = preset.preset().settings();
                (settings.quality, Some(settings.samples_per_pixel))
            }
            None => (RenderQuality::DEFAULT, None),
        };
        let noise = self.noise.apply_to(base.texture.noise_quality());
        let quality = RenderQuality {
            texture: TextureQuality {
                noise_basis: noise.basis,
                noise_lattice: noise.lattice,
                band_limit: noise.band_limit,
                octave_cap: noise.octave_cap,
                precision: match self.precision {
                    Some(PrecisionArg::F32) => Precision::F32,
                    Some(PrecisionArg::F64) => Precision::F64,
                    None => base.texture.precision,
                },
            },
            bump_method: match self.bump_method {
                Some(BumpMethodArg::Fd) => Some(BumpMethod::FiniteDifference),
                Some(BumpMethodArg::Ad) => Some(BumpMethod::AutomaticDifferentiation),
                None => base.bump_method,
            },
            mip_mapping: base.mip_mapping && !self.no_mip,
        };
        (quality, preset_spp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn explicit_flags_override_the_preset() {
        let args = QualityArgs {
            quality: Some(QualityPresetArg::Best),
            precision: Some(PrecisionArg::F32),
            noise: NoiseQualityArgs {
                max_octaves: Some(2),
                ..NoiseQualityArgs::default()
            },
            ..QualityArgs::default()
        };
        let (quality, spp) = args.resolve();
        let best = QualityPreset::Best.settings();
        assert_eq!(spp, Some(best.samples_per_pixel));
        assert_eq!(quality.texture.precision, Precision::F32);
        assert_eq!(quality.texture.octave_cap, Some(2));
        assert_eq!(quality.bump_method, best.quality.bump_method);
    }

    #[test]
    fn no_flags_are_the_defaults() {
        let (quality, spp) = QualityArgs::default().resolve();
        assert_eq!(quality, RenderQuality::DEFAULT);
        assert_eq!(spp, None);
    }
}
