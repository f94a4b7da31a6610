//! The scene as the integrators use it: camera, lights, materials (with
//! their bound textures), objects, render settings and environment. Built
//! by the TOML loader (`scene::file`) or in code (`scene::default_scene`).

use super::material::Material;
use crate::render::film::Filter;
use crate::render::geometry::camera::CameraDesc;
use crate::render::geometry::light::LightDesc;
use crate::render::geometry::shape::SceneObject;
use crate::render::shading::RuntimeErrorReport;
use crate::render::texturing::environment::SceneEnvironment;
use glam::Vec3;
use std::sync::Arc;

/// The deepest Whitted recursion a scene or render may ask for: each
/// bounce can double the rays (reflection and refraction), and no image
/// needs more than a few dozen.
pub const MAX_DEPTH: u32 = 64;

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

/// Positions (the camera, light positions, object placements) are exact
/// f64 world coordinates; a render rounds them into its frame near the
/// camera (`geometry::frame`).
#[derive(Clone, Debug)]
pub struct Scene {
    pub camera: CameraDesc,
    pub lights: Vec<LightDesc>,
    pub materials: Vec<Material>,
    pub objects: Vec<SceneObject>,
    pub settings: RenderSettings,
    /// What escaped rays see instead of `settings.background` (Watt §8.6).
    pub environment: Option<Arc<SceneEnvironment>>,
}

impl Scene {
    /// The runtime errors the materials' textures hit in the renders so far:
    /// the samples summed over the textures, and the first error of the
    /// first material that had one. A texture shared by several materials
    /// is counted once.
    pub fn runtime_error(&self) -> Option<RuntimeErrorReport> {
        let mut seen: Vec<*const ()> = Vec::new();
        let mut total: Option<RuntimeErrorReport> = None;
        for texture in self.materials.iter().filter_map(|m| m.texture.as_ref()) {
            let pointer = Arc::as_ptr(texture) as *const ();
            if seen.contains(&pointer) {
                continue;
            }
            seen.push(pointer);
            let Some(report) = texture.runtime_error() else {
                continue;
            };
            match &mut total {
                None => total = Some(report),
                Some(total) => total.samples += report.samples,
            }
        }
        total
    }
}
