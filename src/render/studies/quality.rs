//! Quality settings: every speed/accuracy knob of a render in one place, so
//! that a user (or `texl tradeoff`) can trade time for accuracy knowingly,
//! and the `--quality draft|good|best` presets.
//!
//! | knob | where it acts | default |
//! |---|---|---|
//! | noise basis | compile time: `ir::quality` rewrites `noise`, `turbulence`, `fbm` | gradient, quintic fade (Perlin 2002) |
//! | band-limiting | compile time: band-limited fractals become fixed sums, the footprint slice dead code | on |
//! | octave cap | compile time: every fractal sums at most N octaves | none |
//! | precision | compile time: the VM's lane type in [`VmTexture`](crate::render::texturing::texl::VmTexture) | f32 |
//! | bump method | load time: overrides every material's `bump_method` | the scene's |
//! | mip-mapping | load time: trilinear image textures sample bilinearly at level 0 | on |
//!
//! Samples per pixel belong to the render options; a preset carries them
//! beside its [`RenderQuality`] ([`QualitySettings`]).

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use crate::render::scene::default_scene::{DefaultObject, default_scene};
use crate::render::scene::description::Scene;
use crate::render::scene::file::error::SceneError;
use crate::render::scene::file::load_scene;
use crate::render::shading::SurfaceTexture;
use crate::render::texturing::bump::BumpMethod;
use crate::render::texturing::factory::{ParameterValue, TextureFactory, TextureRequest};
use crate::render::texturing::texl::{Precision, TextureQuality, VmTextureFactory};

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

    /// The `.texl` texture factory for these settings.
    pub fn texture_factory(&self) -> VmTextureFactory {
        VmTextureFactory::with_quality(self.texture)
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

/// A [`TextureFactory`] that forwards to `inner` and carries the load-time
/// image override (mip-mapping off) to the scene loader.
struct QualityTextureFactory<'a> {
    inner: &'a dyn TextureFactory,
    mip_mapping: bool,
}

impl TextureFactory for QualityTextureFactory<'_> {
    fn compile(&self, request: &TextureRequest) -> Result<Arc<dyn SurfaceTexture>, String> {
        self.inner.compile(request)
    }

    fn image_mip_mapping(&self) -> bool {
        self.mip_mapping && self.inner.image_mip_mapping()
    }
}

/// Load a scene file under `quality`: `.texl` textures go through
/// `factory` (pass `quality.texture_factory()` for the compile-time
/// knobs), image textures obey `quality.mip_mapping`, and every material
/// takes `quality.bump_method` when it is set.
pub fn load_scene_with_quality(
    path: &Path,
    factory: &dyn TextureFactory,
    quality: &RenderQuality,
) -> Result<Scene, SceneError> {
    let overriding = QualityTextureFactory {
        inner: factory,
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
    default_scene_with_factory(
        &quality.texture_factory(),
        texture_path,
        texture_name,
        parameters,
        object,
        quality,
    )
}

/// [`default_scene_with_quality`] with the texture built by `factory`
/// (which should compile under `quality.texture`), as
/// [`load_scene_with_quality`] takes one.
pub fn default_scene_with_factory(
    factory: &dyn TextureFactory,
    texture_path: &Path,
    texture_name: Option<&str>,
    parameters: &BTreeMap<String, ParameterValue>,
    object: DefaultObject,
    quality: &RenderQuality,
) -> Result<Scene, String> {
    let texture = factory.compile(&TextureRequest {
        source_path: texture_path,
        texture_name,
        parameters,
        lattice: None,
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
