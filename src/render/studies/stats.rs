//! What a render computed and what it skipped: the data behind
//! `texl render --stats`, so a user can check that a render computes only
//! what the scene requires.
//!
//! The library gathers it ([`SceneStats::collect`]); the CLI only formats
//! it. Per material: the texture's instruction counts before and after
//! specialisation (parameters folded, outputs no input binds removed), the
//! shading globals the specialised program reads, and whether it carries a
//! footprint slice (band-limited noise) or a gradient program (AD bump).
//! Per scene: image pyramids actually built, BVHs and their triangles,
//! shadow maps built and skipped, the bump stage's extra work, and the
//! NaN / ∞ samples the film replaced.

use crate::render::geometry::shape::Shape;
use crate::render::integrate::options::{RenderStats, ShadowMapStats};
use crate::render::scene::description::Scene;
use crate::render::shading::TextureStats;
use crate::render::texturing::bump::{BumpMethod, BumpStats};

/// One material of the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialStats {
    pub name: String,
    /// Objects that use the material.
    pub objects: usize,
    /// The bump method when the material binds a bump output.
    pub bump_method: Option<BumpMethod>,
    pub texture: Option<TextureStats>,
}

/// Image textures of the scene (environment maps not included).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ImageStats {
    /// Image textures bound by some material.
    pub textures: usize,
    /// Of those, the ones whose pyramid was built (something was shaded with them).
    pub loaded: usize,
    /// Pyramid levels over the loaded images.
    pub pyramid_levels: usize,
}

/// Triangle meshes and their BVHs; analytic shapes need none.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MeshStats {
    /// Distinct meshes (objects sharing a mesh count once).
    pub meshes: usize,
    /// BVHs built over them (on the first ray query; raster mode builds none).
    pub bvhs_built: usize,
    /// Triangles over all the distinct meshes.
    pub triangles: usize,
    /// Objects with an analytic shape (no BVH, no tessellation in trace mode).
    pub analytic_objects: usize,
}

/// Everything `--stats` prints, gathered after a render.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneStats {
    pub materials: Vec<MaterialStats>,
    pub images: ImageStats,
    pub meshes: MeshStats,
    pub shadow_maps: ShadowMapStats,
    pub bump: BumpStats,
    pub nan_samples: u64,
    pub infinite_samples: u64,
}

impl SceneStats {
    /// Gathers the statistics of `scene` after `render` (image pyramids are
    /// counted as loaded only once the render has shaded with them).
    pub fn collect(scene: &Scene, render: &RenderStats) -> SceneStats {
        let mut images = ImageStats::default();
        let materials = scene
            .materials
            .iter()
            .enumerate()
            .map(|(index, material)| {
                let texture = material.texture.as_ref().map(|texture| texture.stats());
                if let Some(TextureStats::Image { pyramid, .. }) = &texture {
                    images.textures += 1;
                    if let Some(pyramid) = pyramid {
                        images.loaded += 1;
                        images.pyramid_levels += pyramid.levels;
                    }
                }
                MaterialStats {
                    name: material.name.clone(),
                    objects: scene
                        .objects
                        .iter()
                        .filter(|object| object.material_index == index)
                        .count(),
                    bump_method: material.bindings.bump.map(|_| material.bump.method),
                    texture,
                }
            })
            .collect();
        let mut meshes = MeshStats::default();
        let mut seen: Vec<*const crate::render::geometry::shape::MeshShape> = Vec::new();
        for object in &scene.objects {
            match &object.shape {
                Shape::Mesh(mesh_shape) => {
                    let pointer = std::sync::Arc::as_ptr(mesh_shape);
                    if !seen.contains(&pointer) {
                        seen.push(pointer);
                        meshes.meshes += 1;
                        meshes.bvhs_built += usize::from(mesh_shape.bvh_built());
                        meshes.triangles += mesh_shape.mesh.triangle_count();
                    }
                }
                _ => meshes.analytic_objects += 1,
            }
        }
        SceneStats {
            materials,
            images,
            meshes,
            shadow_maps: render.shadow_maps,
            bump: render.bump,
            nan_samples: render.nan_samples,
            infinite_samples: render.infinite_samples,
        }
    }
}
