//! A material: a reflection model and its coefficients, Whitted's mirror
//! and transmission weights, and the texture that modulates them with the
//! bindings that say which texture output drives which input.

use crate::render::reflection::{ReflectionModel, SurfaceCoefficients};
use crate::render::shading::{OutputKind, SurfaceTexture};
use crate::render::texturing::bump::BumpSettings;
use crate::render::texturing::space::TextureSpaceSettings;
use glam::Vec3;
use std::sync::Arc;

/// Which texture output drives which material input. Each is an index into
/// the texture's `outputs()`; the output *multiplies* the material's own
/// value, so an unbound input keeps the scene's constant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MaterialBindings {
    pub diffuse: Option<usize>,
    pub specular: Option<usize>,
    pub roughness: Option<usize>,
    pub opacity: Option<usize>,
    /// Bump height B (a float output), applied by `texturing::bump` before
    /// lighting.
    pub bump: Option<usize>,
}

#[derive(Clone)]
pub struct Material {
    pub name: String,
    pub model: ReflectionModel,
    pub coefficients: SurfaceCoefficients,
    /// Whitted's kr: the weight of the mirror-reflected ray.
    pub mirror: Vec3,
    /// Whitted's kt: the weight of the refracted ray (Fresnel splits the
    /// energy between reflection and refraction when this is non-zero).
    pub transmission: Vec3,
    /// Index of refraction of the inside of a transmissive solid.
    pub ior: f32,
    pub opacity: f32,
    pub texture: Option<Arc<dyn SurfaceTexture>>,
    pub bindings: MaterialBindings,
    /// Scale and derivative method of the bump bound in `bindings.bump`.
    pub bump: BumpSettings,
    /// Where the texture sees the surface (object or world space, and the
    /// texture transform). Applied by wrapping `texture` in a
    /// `texturing::space::TextureSpace` (`bind_texture_spaces`, which the
    /// scene loader calls once the objects are placed).
    pub texture_space: TextureSpaceSettings,
}

impl std::fmt::Debug for Material {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Material")
            .field("name", &self.name)
            .field("model", &self.model)
            .field("coefficients", &self.coefficients)
            .field("has_texture", &self.texture.is_some())
            .field("bindings", &self.bindings)
            .field("texture_space", &self.texture_space)
            .finish()
    }
}

impl Material {
    /// A matte material of one colour (Phong with no specular part).
    pub fn matte(name: &str, diffuse: Vec3) -> Self {
        Self {
            name: name.into(),
            model: ReflectionModel::Phong,
            coefficients: SurfaceCoefficients {
                diffuse,
                specular: Vec3::ZERO,
                shininess: 1.0,
                roughness: 0.3,
            },
            mirror: Vec3::ZERO,
            transmission: Vec3::ZERO,
            ior: 1.5,
            opacity: 1.0,
            texture: None,
            bindings: MaterialBindings::default(),
            bump: BumpSettings::default(),
            texture_space: TextureSpaceSettings::default(),
        }
    }

    /// Attaches a texture, binding by output name: `color` (the first colour
    /// output) to diffuse, and outputs named `specular`, `roughness`,
    /// `opacity` / `alpha`, `height` / `bump` to those inputs.
    pub fn with_texture_by_convention(mut self, texture: Arc<dyn SurfaceTexture>) -> Self {
        let outputs = texture.outputs();
        let find = |names: &[&str]| {
            outputs
                .iter()
                .position(|o| names.contains(&o.name.as_str()))
        };
        self.bindings = MaterialBindings {
            diffuse: find(&["color", "colour", "diffuse"]).or_else(|| {
                if outputs.len() == 1 {
                    Some(0)
                } else {
                    outputs.iter().position(|o| o.kind == OutputKind::Color)
                }
            }),
            specular: find(&["specular"]),
            roughness: find(&["roughness"]),
            opacity: find(&["opacity", "alpha"]),
            bump: find(&["height", "bump"]).filter(|&i| outputs[i].kind == OutputKind::Float),
        };
        self.texture = Some(texture);
        // The bindings were just found among the texture's own outputs, so
        // narrowing cannot ask for an output it lacks; an error would be a
        // bug in the texture's re-specialisation. The material is then left
        // as it was, with the full texture, which computes every bound
        // output correctly (only more slowly), so the render goes on.
        let narrowed = self.specialise_texture_to_bindings();
        debug_assert!(
            narrowed.is_ok(),
            "narrowing to the conventional bindings failed: {narrowed:?}"
        );
        self
    }

    /// The bind stage's last step: re-specialise the texture on the outputs
    /// this material binds (diffuse, specular, roughness, opacity, bump), so
    /// that whatever only the unbound outputs needed is dead code
    /// (`ir::specialise`), and point the bindings at the narrowed texture's
    /// outputs, by name. Each material owns its texture (a script bound by
    /// two materials is compiled for each, with that material's parameters
    /// and outputs), so no union is needed. A texture that cannot drop
    /// outputs (native, image) is kept as it is. On an error the material
    /// is unchanged.
    pub fn specialise_texture_to_bindings(&mut self) -> Result<(), String> {
        let Some(texture) = &self.texture else {
            return Ok(());
        };
        let outputs = texture.outputs();
        let bindings = self.bindings;
        let slots = [
            bindings.diffuse,
            bindings.specular,
            bindings.roughness,
            bindings.opacity,
            bindings.bump,
        ];
        let used: Vec<&str> = outputs
            .iter()
            .enumerate()
            .filter(|(index, _)| slots.contains(&Some(*index)))
            .map(|(_, output)| output.name.as_str())
            .collect();
        let Some(narrowed) = texture.with_only_outputs(&used) else {
            return Ok(());
        };
        let narrowed = narrowed?;
        let remap = |slot: Option<usize>| -> Result<Option<usize>, String> {
            let Some(index) = slot else {
                return Ok(None);
            };
            let name = &outputs[index].name;
            narrowed
                .outputs()
                .iter()
                .position(|output| &output.name == name)
                .map(Some)
                .ok_or_else(|| format!("the specialised texture lost output `{name}`"))
        };
        self.bindings = MaterialBindings {
            diffuse: remap(bindings.diffuse)?,
            specular: remap(bindings.specular)?,
            roughness: remap(bindings.roughness)?,
            opacity: remap(bindings.opacity)?,
            bump: remap(bindings.bump)?,
        };
        self.texture = Some(narrowed);
        Ok(())
    }
}
