//! What a scene contains that a knob acts on ([`SceneFeatures`]), and what
//! each knob needs of it ([`SceneNeed`]), so that a knob which cannot change
//! the picture is skipped with the reason.
//!
//! The `.texl` features are read from the textures the scene load compiled,
//! through `FeatureRecorder`, the texture factory the study loads with:
//! each compiled texture carries its optimised IR, so nothing is compiled
//! twice and the renderer still reaches `.texl` files only through its
//! texture factory.

use crate::lanes::Intrinsic;
use crate::render::scene::description::Scene;
use crate::render::shading::SurfaceTexture;
use crate::render::texturing::factory::{TextureFactory, TextureRequest};
use crate::render::texturing::texl::{VmTexture, VmTextureFactory};
use std::path::Path;
use std::sync::{Arc, Mutex};

/// The scene feature a knob needs to make a difference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneNeed {
    /// Every scene (samples per pixel, integrator).
    Nothing,
    /// A `.texl` texture (evaluated by the VM).
    VmTexture,
    /// A `.texl` texture calling a noise-family builtin.
    Noise,
    /// A `.texl` texture calling band-limited `turbulence` / `fbm`.
    BandLimitedNoise,
    /// A `.texl` texture calling `turbulence` / `fbm` (octaves to cap).
    FractalNoise,
    /// A material with a bump binding.
    Bump,
    /// A material reading an image texture.
    ImageTexture,
}

/// What the loaded scene contains, for deciding which knobs apply.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SceneFeatures {
    /// `.texl` textures compiled for the scene.
    pub vm_textures: usize,
    /// Noise-family calls in their IR (after optimisation).
    pub noise_calls: usize,
    pub band_limited_calls: usize,
    /// turbulence / fBm calls, band-limited or not.
    pub fractal_calls: usize,
    /// Materials bound to an object whose bump binding is active.
    pub bumped_materials: usize,
    /// Materials bound to an object with an `image` texture.
    pub image_materials: usize,
}

impl SceneNeed {
    /// `None` when the scene has what the knob needs, else why not.
    pub fn unmet(self, features: &SceneFeatures) -> Option<&'static str> {
        let (has, reason) = match self {
            SceneNeed::Nothing => (true, ""),
            SceneNeed::VmTexture => (
                features.vm_textures > 0,
                "no .texl texture in the scene (native textures always run in f32)",
            ),
            SceneNeed::Noise => (
                features.noise_calls > 0,
                "no .texl texture in the scene calls a noise function",
            ),
            SceneNeed::BandLimitedNoise => (
                features.band_limited_calls > 0,
                "no band-limited turbulence or fBm in the scene's .texl textures",
            ),
            SceneNeed::FractalNoise => (
                features.fractal_calls > 0,
                "no turbulence or fBm in the scene's .texl textures",
            ),
            SceneNeed::Bump => (features.bumped_materials > 0, "no material has a bump"),
            SceneNeed::ImageTexture => (
                features.image_materials > 0,
                "no material reads an image texture",
            ),
        };
        (!has).then_some(reason)
    }
}

/// The texture factory a study loads its scene with: it compiles `.texl`
/// textures as `factory` does and counts, in each compiled texture's
/// optimised IR, the calls the knobs act on.
pub(super) struct FeatureRecorder {
    factory: VmTextureFactory,
    /// Only the `.texl` counts are filled in here; the materials' are added
    /// by [`FeatureRecorder::scene_features`].
    texl_features: Mutex<SceneFeatures>,
}

impl FeatureRecorder {
    pub(super) fn new(factory: VmTextureFactory) -> Self {
        Self {
            factory,
            texl_features: Mutex::new(SceneFeatures::default()),
        }
    }

    fn record(&self, texture: &VmTexture) {
        let Ok(mut features) = self.texl_features.lock() else {
            return;
        };
        features.vm_textures += 1;
        let Some(compiled) = texture.compiled() else {
            return;
        };
        let ir = compiled.ir();
        features.noise_calls += ir.count_calls(Intrinsic::is_noise);
        features.band_limited_calls += ir.count_calls(|intrinsic| {
            matches!(
                intrinsic,
                Intrinsic::Turbulence3Band { .. }
                    | Intrinsic::Fbm3Band { .. }
                    | Intrinsic::Turbulence4Band { .. }
                    | Intrinsic::Fbm4Band { .. }
            )
        });
        features.fractal_calls += ir.count_calls(|intrinsic| {
            matches!(
                intrinsic,
                Intrinsic::Turbulence3 { .. }
                    | Intrinsic::Fbm3 { .. }
                    | Intrinsic::Turbulence4 { .. }
                    | Intrinsic::Fbm4 { .. }
                    | Intrinsic::Turbulence3Band { .. }
                    | Intrinsic::Fbm3Band { .. }
                    | Intrinsic::Turbulence4Band { .. }
                    | Intrinsic::Fbm4Band { .. }
            )
        });
    }

    /// The features of `scene`, loaded through this recorder:
    /// the `.texl` counts it recorded, and the used materials with a bump
    /// or an image texture (`image_material_names`, from the scene file).
    pub(super) fn scene_features(
        self,
        scene: &Scene,
        image_material_names: &[String],
    ) -> SceneFeatures {
        let mut features = self
            .texl_features
            .into_inner()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let mut used_materials: Vec<usize> = scene
            .objects
            .iter()
            .map(|object| object.material_index)
            .collect();
        used_materials.sort_unstable();
        used_materials.dedup();
        for &material_index in &used_materials {
            let Some(material) = scene.materials.get(material_index) else {
                continue;
            };
            if material.texture.is_some()
                && material.bindings.bump.is_some()
                && material.bump.scale != 0.0
            {
                features.bumped_materials += 1;
            }
            if material.texture.is_some() && image_material_names.contains(&material.name) {
                features.image_materials += 1;
            }
        }
        features
    }
}

impl TextureFactory for FeatureRecorder {
    fn compile(&self, request: &TextureRequest) -> Result<Arc<dyn SurfaceTexture>, String> {
        let texture = self.factory.compile_vm_texture(request)?;
        self.record(&texture);
        Ok(Arc::new(texture))
    }

    fn image_mip_mapping(&self) -> bool {
        self.factory.image_mip_mapping()
    }
}

/// Names of the materials whose texture is an `image`, read from the scene
/// file's TOML (the loaded scene holds them as opaque `SurfaceTexture`s).
pub(super) fn image_materials_in_scene_file(path: &Path) -> Vec<String> {
    let Ok(text) = crate::files::read_text_bounded(path, crate::files::InputKind::Scene) else {
        return Vec::new();
    };
    let Ok(table) = text.parse::<toml::Table>() else {
        return Vec::new();
    };
    let Some(materials) = table.get("materials").and_then(toml::Value::as_table) else {
        return Vec::new();
    };
    materials
        .iter()
        .filter(|(_, material)| {
            material
                .get("texture")
                .and_then(|texture| texture.get("image"))
                .is_some()
        })
        .map(|(name, _)| name.clone())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn needs_are_met_only_by_the_matching_feature() {
        let none = SceneFeatures::default();
        assert_eq!(SceneNeed::Nothing.unmet(&none), None);
        assert!(SceneNeed::Bump.unmet(&none).is_some());
        let bumped = SceneFeatures {
            bumped_materials: 1,
            ..SceneFeatures::default()
        };
        assert_eq!(SceneNeed::Bump.unmet(&bumped), None);
        assert!(SceneNeed::ImageTexture.unmet(&bumped).is_some());
    }
}
