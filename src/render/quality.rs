//! Quality settings: every speed/accuracy knob of a render in one place
//! (issue #7), and the `--quality draft|good|best` presets.
//!
//! | knob | where it acts | default |
//! |---|---|---|
//! | noise basis | compile time: `ir::quality` rewrites `noise`, `turbulence`, `fbm` | gradient, quintic fade (Perlin 2002) |
//! | band-limiting | compile time: band-limited fractals become fixed sums, the footprint slice dead code | on |
//! | octave cap | compile time: every fractal sums at most N octaves | none |
//! | precision | compile time: the VM's lane type in [`VmTexture`](super::texl_texture::VmTexture) | f32 |
//! | bump method | load time: overrides every material's `bump_method` | the scene's |
//! | mip-mapping | load time: trilinear image textures sample bilinearly at level 0 | on |
//!
//! Samples per pixel belong to the render options; a preset carries them
//! beside its [`RenderQuality`] ([`QualitySettings`]).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use super::bump::BumpMethod;
use super::default_scene::{DefaultObject, default_scene};
use super::scene::Scene;
use super::scene_file::{ParameterValue, SceneError, TextureCompiler, TextureRequest, load_scene};
use super::shading::SurfaceTexture;
use super::texl_texture::VmTextureCompiler;
use crate::ir::quality::NoiseQuality;
use crate::noise::NoiseBasis;

/// The floating-point type textures are evaluated in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Precision {
    /// Single precision: the fast default.
    #[default]
    F32,
    /// Double precision inside the texture: about 1.5× the VM time on
    /// marble (benches/quality.rs). The renderer's shading batch is f32, so
    /// the inputs are still f32-rounded; what f64 removes is the rounding
    /// of the texture's own arithmetic (`P * scale`, the octaves' `2^i p`,
    /// the lattice fractions: in f32 at |p| = 2^k only 24 − k bits of the
    /// fraction remain).
    F64,
}

impl Precision {
    pub const ALL: [Precision; 2] = [Precision::F32, Precision::F64];

    /// `f32` or `f64`.
    pub fn name(self) -> &'static str {
        match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        }
    }

    pub fn from_name(name: &str) -> Option<Precision> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// The knobs fixed when a `.texl` texture is compiled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TextureQuality {
    /// The lattice noise behind `noise`, `turbulence` and `fbm`.
    pub noise_basis: NoiseBasis,
    /// Band-limited `turbulence(p)` / `fbm(p)` (Watt §8.7.2); off sums all
    /// octaves unfiltered.
    pub band_limit: bool,
    /// At most this many octaves in every fractal call.
    pub octave_cap: Option<u32>,
    /// The VM's lane type.
    pub precision: Precision,
}

impl TextureQuality {
    /// The language's meaning: quintic gradient noise, band-limited, no
    /// cap, f32.
    pub const DEFAULT: TextureQuality = TextureQuality {
        noise_basis: NoiseBasis::GradientQuintic,
        band_limit: true,
        octave_cap: None,
        precision: Precision::F32,
    };

    /// The compile-time noise knobs, for `ir::quality`.
    pub fn noise_quality(&self) -> NoiseQuality {
        NoiseQuality {
            basis: self.noise_basis,
            band_limit: self.band_limit,
            octave_cap: self.octave_cap,
        }
    }
}

impl Default for TextureQuality {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Every quality knob of a render except the sample count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderQuality {
    pub texture: TextureQuality,
    /// Overrides every material's `bump_method` (None: the scene's own).
    pub bump_method: Option<BumpMethod>,
    /// Off: image textures that would be mip-mapped (`filter =
    /// "trilinear"`, the default) sample level 0 bilinearly instead (Watt
    /// §8.8 without the pyramid); `point` and `bilinear` stay as they are.
    pub mip_mapping: bool,
}

impl RenderQuality {
    pub const DEFAULT: RenderQuality = RenderQuality {
        texture: TextureQuality::DEFAULT,
        bump_method: None,
        mip_mapping: true,
    };

    /// The `.texl` compiler for these settings.
    pub fn texture_compiler(&self) -> VmTextureCompiler {
        VmTextureCompiler::with_quality(self.texture)
    }

    /// Apply the load-time overrides that act on a built scene (the bump
    /// method of every material).
    pub fn apply_to_scene(&self, scene: &mut Scene) {
        if let Some(method) = self.bump_method {
            for material in &mut scene.materials {
                material.bump.method = method;
            }
        }
    }
}

impl Default for RenderQuality {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A preset: its knobs and its samples per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QualitySettings {
    pub quality: RenderQuality,
    pub samples_per_pixel: u32,
}

/// `--quality draft|good|best`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum QualityPreset {
    Draft,
    Good,
    Best,
}

impl QualityPreset {
    pub const ALL: [QualityPreset; 3] = [
        QualityPreset::Draft,
        QualityPreset::Good,
        QualityPreset::Best,
    ];

    pub fn name(self) -> &'static str {
        match self {
            QualityPreset::Draft => "draft",
            QualityPreset::Good => "good",
            QualityPreset::Best => "best",
        }
    }

    pub fn from_name(name: &str) -> Option<QualityPreset> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The preset's knobs and samples per pixel: the ONE place they live,
    /// chosen from `texl tradeoff` on the example scenes (docs/TRADEOFFS.md,
    /// `docs/tradeoffs.sh`; speed-ups against `good`, PSNR against the
    /// 256-spp f64 reference):
    ///
    /// - draft: 4 spp, otherwise the defaults, finite-difference bump:
    ///   3.2–3.9× faster than good, 4–9 dB below it. A 4-octave cap was
    ///   measured here and dropped: it cost 2–4 dB more and saved no
    ///   measurable time (the VM's band-limited turbulence already skips
    ///   the octaves the footprint cannot show).
    /// - good: 16 spp, the language's defaults: ≈ ¼ of best's time,
    ///   6.5–9 dB below it, SSIM ≥ 0.989.
    /// - best: 64 spp, f64 textures, AD bump, mip-mapped images. f64 and AD
    ///   cost ≤ 5 % of the render on the examples; they remove the
    ///   texture's own f32 rounding and the FD step error, which matters
    ///   for high-frequency bumps rather than for these scenes' PSNR.
    pub fn settings(self) -> QualitySettings {
        let defaults = RenderQuality::DEFAULT;
        match self {
            QualityPreset::Draft => QualitySettings {
                quality: RenderQuality {
                    bump_method: Some(BumpMethod::FiniteDifference),
                    ..defaults
                },
                samples_per_pixel: 4,
            },
            QualityPreset::Good => QualitySettings {
                quality: defaults,
                samples_per_pixel: 16,
            },
            QualityPreset::Best => QualitySettings {
                quality: RenderQuality {
                    texture: TextureQuality {
                        precision: Precision::F64,
                        ..TextureQuality::DEFAULT
                    },
                    bump_method: Some(BumpMethod::AutomaticDifferentiation),
                    mip_mapping: true,
                },
                samples_per_pixel: 64,
            },
        }
    }
}

/// A [`TextureCompiler`] that forwards to `inner` and carries the load-time
/// image override (mip-mapping off) to the scene loader.
struct QualityTextureCompiler<'a> {
    inner: &'a dyn TextureCompiler,
    mip_mapping: bool,
}

impl TextureCompiler for QualityTextureCompiler<'_> {
    fn compile(&self, request: &TextureRequest) -> Result<Arc<dyn SurfaceTexture>, String> {
        self.inner.compile(request)
    }

    fn image_mip_mapping(&self) -> bool {
        self.mip_mapping && self.inner.image_mip_mapping()
    }
}

/// Load a scene file under `quality`: `.texl` textures go through
/// `compiler` (pass `quality.texture_compiler()` for the compile-time
/// knobs), image textures obey `quality.mip_mapping`, and every material
/// takes `quality.bump_method` when it is set.
pub fn load_scene_with_quality(
    path: &Path,
    compiler: &dyn TextureCompiler,
    quality: &RenderQuality,
) -> Result<Scene, SceneError> {
    let overriding = QualityTextureCompiler {
        inner: compiler,
        mip_mapping: quality.mip_mapping,
    };
    let mut scene = load_scene(path, &overriding)?;
    quality.apply_to_scene(&mut scene);
    Ok(scene)
}

/// The scene of `texl render FILE.texl` under `quality`: the file's last
/// texture (or `texture_name`), compiled with `quality.texture`, on the
/// built-in scene around `object`. Errors are rendered diagnostics.
pub fn default_scene_with_quality(
    texture_path: &Path,
    texture_name: Option<&str>,
    parameters: &BTreeMap<String, ParameterValue>,
    object: DefaultObject,
    quality: &RenderQuality,
) -> Result<Scene, String> {
    let texture = quality.texture_compiler().compile(&TextureRequest {
        source_path: texture_path,
        texture_name,
        parameters,
    })?;
    let mut scene = default_scene(texture, object);
    quality.apply_to_scene(&mut scene);
    Ok(scene)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_parse_and_order_samples() {
        for preset in QualityPreset::ALL {
            assert_eq!(QualityPreset::from_name(preset.name()), Some(preset));
        }
        assert_eq!(QualityPreset::from_name("ultra"), None);
        let spp: Vec<u32> = QualityPreset::ALL
            .iter()
            .map(|p| p.settings().samples_per_pixel)
            .collect();
        assert!(spp.windows(2).all(|w| w[0] < w[1]), "{spp:?}");
        assert_eq!(
            QualityPreset::Good.settings().quality,
            RenderQuality::DEFAULT
        );
        assert_eq!(
            QualityPreset::Best.settings().quality.texture.precision,
            Precision::F64
        );
    }

    #[test]
    fn the_default_texture_quality_is_the_default_noise_quality() {
        assert!(TextureQuality::default().noise_quality().is_default());
        for precision in Precision::ALL {
            assert_eq!(Precision::from_name(precision.name()), Some(precision));
        }
    }
}
