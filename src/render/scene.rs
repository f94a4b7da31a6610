//! The scene as the integrators use it: camera, lights, materials (with
//! their bound textures) and objects. Built by the TOML loader
//! (`scene_file`) or in code (`default_scene`).

use super::film::Filter;
use super::geometry::camera::CameraDesc;
use super::geometry::light::Light;
use super::geometry::shape::SceneObject;
use super::reflection::{ReflectionModel, SurfaceCoefficients};
use super::shading::{OutputKind, SurfaceTexture};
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
    /// Bump height B (a float output), applied by `render::bump` before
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
    pub bump: super::texturing::bump::BumpSettings,
    /// Where the texture sees the surface (object or world space, and the
    /// texture transform). Applied by wrapping `texture` in a
    /// `texturing::space::TextureSpace` (`bind_texture_spaces`, which the
    /// scene loader calls once the objects are placed).
    pub texture_space: super::texturing::space::TextureSpaceSettings,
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
            bump: super::texturing::bump::BumpSettings::default(),
            texture_space: super::texturing::space::TextureSpaceSettings::default(),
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
        // A texture that cannot be narrowed keeps every output; the only
        // error possible here is a bug, and the full texture still works.
        let _ = self.specialise_texture_to_bindings();
        self
    }

    /// The bind stage's last step: re-specialise the texture on the outputs
    /// this material binds (diffuse, specular, roughness, opacity, bump), so
    /// that whatever only the unbound outputs needed is dead code
    /// (`ir::specialise`), and point the bindings at the narrowed texture's
    /// outputs, by name. Each material owns its texture (a script bound by
    /// two materials is compiled for each, with that material's parameters
    /// and outputs), so no union is needed. A texture that cannot drop
    /// outputs (native, image) is kept as it is.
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

/// Scene-level render settings; the CLI may override any of them.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    pub samples_per_pixel: u32,
    /// Whitted recursion limit: rays beyond this many bounces are not traced.
    pub max_depth: u32,
    pub filter: Filter,
    pub background: Vec3,
    /// Ambient light intensity (Watt's I_a); multiplied by the diffuse colour.
    pub ambient: Vec3,
    pub time: f32,
    pub seed: u64,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            samples_per_pixel: 4,
            max_depth: 5,
            filter: Filter::Tent,
            background: Vec3::new(0.05, 0.06, 0.08),
            ambient: Vec3::splat(0.05),
            time: 0.0,
            seed: 0,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub camera: CameraDesc,
    pub lights: Vec<Light>,
    pub materials: Vec<Material>,
    pub objects: Vec<SceneObject>,
    pub settings: RenderSettings,
    /// What escaped rays see instead of `settings.background` (Watt §8.6).
    pub environment: Option<Arc<super::texturing::environment::SceneEnvironment>>,
}
