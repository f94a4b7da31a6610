//! `--mode raster`: a z-buffer rasterizer (Watt §6.6) with shadow Z-buffers
//! (Williams 1978; Watt §9.3.4) filtered by percentage-closer filtering
//! (Reeves, Salesin and Cook 1987).
//!
//! The pipeline, per render:
//!
//! 1. **Tessellate.** Every object becomes triangles in its own object
//!    space: analytic shapes through the mesh module's tessellators (turned
//!    from their z-up convention to the scene's y-up) at an angular
//!    resolution chosen from the object's size on screen; meshes as they
//!    are; the infinite plane as a grid of rings growing eightfold out to
//!    ~10⁴ units, so f32 interpolation stays accurate near the camera.
//! 2. **Shadow Z-buffers.** Each light renders the distance to the nearest
//!    surface into depth maps: a cube of six 90° faces for point and
//!    spherical lights (from the sphere's centre), one orthographic map
//!    over the finite objects for a directional light.
//! 3. **Visibility.** Bands of rows are rasterized in parallel. Every
//!    camera sample (the film's own stratified positions, so the sample
//!    sequence is the tracer's) keeps the nearest triangle by 1/w, which is
//!    linear in screen space.
//! 4. **Shading.** Visible samples are grouped by material into
//!    [`ShadingBatch`]es and shaded through the tracer's own code
//!    (`interaction_from_surface`, the texture's `evaluate`,
//!    `modulated_inputs`, `direct_lighting`); only the visibility of a light
//!    differs: a PCF lookup in its shadow map instead of a shadow ray.
//!
//! Attributes are interpolated perspective-correctly (Watt §8.1.1): the
//! barycentrics b_i/w and 1/w are linear in screen space, so
//! b_i = (Σ λ_j b_ij/w_j) / (Σ λ_j /w_j) for screen-space weights λ_j. On an
//! analytic shape the interpolated object-space point is then handed to the
//! shape's own surface function, which puts it back on the true surface
//! and gives the same uv, normal and dP/du, dP/dv as the tracer; on a mesh
//! the barycentrics go to `TriangleMesh::surface_at` as a ray hit would.
//!
//! Screen-space derivatives come from 2×2 pixel quads, as a GPU takes them:
//! the quad's other pixels evaluate the *same* triangle's interpolants at
//! the same sub-pixel offset (GPU "helper" lanes), and dP/dx, dP/dy, du/dx,
//! ... are the differences across the quad's columns and rows, scaled by
//! 1/sqrt(spp) as the tracer's ray differentials are.
//!
//! Not in raster mode: mirror reflection, refraction and see-through
//! opacity (a partly opaque surface is shaded as the tracer shades its
//! first hit, and nothing behind it is seen).

use super::film::{Image, SampleRng, stratified_offset};
use super::light::LightSample;
use super::mesh::MeshHit;
use super::shading::{SHADING_BATCH_SIZE, ShadingBatch, TextureOutputs};
use super::shape::Shape;
use super::stats::ShadowMapStats;
use super::trace::{
    BAND_ROWS, BandResult, CameraSample, FootprintSource, Interaction, RenderStats, TraceContext,
    direct_lighting, interaction_from_surface, modulated_inputs, resolve_film, splat_band,
};
use glam::{Vec2, Vec3, Vec3A};

mod shadow_map;
mod shadow_needed;
mod tessellate;
mod view;

use shadow_map::{BlockerCache, ShadowMap};
pub(crate) use shadow_needed::shadow_map_needed;
use tessellate::RasterMesh;
use view::{ScreenTriangle, View, camera_triangles, floor_exact};

/// Side of every shadow Z-buffer (each cube face, and the orthographic map).
/// 1024² keeps a 512-pixel image's shadow edges to about a pixel for the
/// default scene's key light, at 4 MB a face.
pub const SHADOW_MAP_RESOLUTION: u32 = 1024;

/// Renders the image with the rasterizer; called by `render_scene` inside
/// its thread pool.
pub(crate) fn render_raster(
    context: &TraceContext,
    progress: Option<&(dyn Fn(u32) + Send + Sync)>,
) -> (Image, RenderStats) {
    use rayon::prelude::*;
    let scene = context.scene;
    let camera_view = View::camera(&scene.camera, context.width, context.height);
    let meshes: Vec<RasterMesh> = scene
        .objects
        .iter()
        .map(|object| RasterMesh::tessellate(object, &scene.camera, context.height))
        .collect();
    let aspect = context.width as f32 / context.height.max(1) as f32;
    let needed: Vec<bool> = scene
        .lights
        .iter()
        .map(|light| context.build_every_shadow_map || shadow_map_needed(light, scene, aspect))
        .collect();
    let shadow_maps: Vec<ShadowMap> = scene
        .lights
        .par_iter()
        .zip(&needed)
        .map(|(light, &needed)| {
            if needed {
                ShadowMap::render(light, &scene.objects, &meshes)
            } else {
                ShadowMap::Unshadowed
            }
        })
        .collect();
    // A light counts as skipped whether the selection skipped it or its map
    // came out empty (a directional light over no finite object).
    let mut shadow_map_stats = ShadowMapStats::default();
    for map in &shadow_maps {
        match map {
            ShadowMap::Cube(faces) => {
                shadow_map_stats.built += 1;
                shadow_map_stats.depth_maps += faces.len() as u32;
            }
            ShadowMap::Orthographic(_) => {
                shadow_map_stats.built += 1;
                shadow_map_stats.depth_maps += 1;
            }
            ShadowMap::Unshadowed => shadow_map_stats.skipped += 1,
        }
    }

    // Screen triangles of the camera pass, binned by band.
    let screen_triangles = camera_triangles(&camera_view, &meshes);
    let band_count = context.height.div_ceil(BAND_ROWS) as usize;
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); band_count];
    for (triangle_index, triangle) in screen_triangles.iter().enumerate() {
        let (_, _, min_y, max_y) = triangle.pixel_bounds(context.width, context.height);
        if min_y > max_y {
            continue;
        }
        for band in (min_y as u32 / BAND_ROWS)..=(max_y as u32 / BAND_ROWS) {
            bins[band as usize].push(triangle_index as u32);
        }
    }

    let raster = RasterScene {
        context,
        camera_view,
        meshes,
        shadow_maps,
        screen_triangles,
    };
    let bands: Vec<BandResult> = (0..band_count)
        .into_par_iter()
        .map(|band_index| {
            let first_row = band_index as u32 * BAND_ROWS;
            let last_row = (first_row + BAND_ROWS).min(context.height);
            let band = raster.render_band(first_row, last_row, &bins[band_index]);
            if let Some(progress) = progress {
                progress(last_row - first_row);
            }
            band
        })
        .collect();
    let (image, mut stats) = resolve_film(context, bands);
    stats.shadow_maps = shadow_map_stats;
    (image, stats)
}

struct RasterScene<'a, 'b> {
    context: &'a TraceContext<'b>,
    camera_view: View,
    meshes: Vec<RasterMesh>,
    shadow_maps: Vec<ShadowMap>,
    screen_triangles: Vec<ScreenTriangle>,
}

/// No triangle covers the sample.
const EMPTY: u32 = u32::MAX;

impl RasterScene<'_, '_> {
    fn render_band(&self, first_row: u32, last_row: u32, bin: &[u32]) -> BandResult {
        let context = self.context;
        let width = context.width;
        let spp = context.samples_per_pixel;

        // Camera samples, pixel-major then sample-minor, exactly as the tracer
        // lays them out (same positions, same order, same splat).
        let sample_count = ((last_row - first_row) * width * spp) as usize;
        let mut samples = Vec::with_capacity(sample_count);
        for pixel_y in first_row..last_row {
            for pixel_x in 0..width {
                for sample_in_pixel in 0..spp {
                    let (offset_x, offset_y) =
                        stratified_offset((context.seed, pixel_x, pixel_y), sample_in_pixel, spp);
                    samples.push(CameraSample {
                        film_x: pixel_x as f32 + offset_x,
                        film_y: pixel_y as f32 + offset_y,
                        radiance: glam::Vec3::ZERO,
                    });
                }
            }
        }

        // The z-buffer: nearest 1/w and its triangle, per camera sample.
        let mut nearness = vec![0.0f32; sample_count];
        let mut visible_triangle = vec![EMPTY; sample_count];
        for &triangle_index in bin {
            let triangle = &self.screen_triangles[triangle_index as usize];
            let (min_x, max_x, min_y, max_y) = triangle.pixel_bounds(width, context.height);
            let row_start = (min_y as u32).max(first_row);
            let row_end = (max_y as u32).min(last_row - 1);
            for pixel_y in row_start..=row_end {
                let Some((span_start, span_end)) =
                    triangle.row_span(pixel_y as f32, pixel_y as f32 + 1.0, min_x, max_x)
                else {
                    continue;
                };
                for pixel_x in span_start..=span_end {
                    let base = (((pixel_y - first_row) * width + pixel_x) * spp) as usize;
                    for index in base..base + spp as usize {
                        let sample = &samples[index];
                        let Some(weights) = triangle.screen_weights(sample.film_x, sample.film_y)
                        else {
                            continue;
                        };
                        let inverse_w = triangle.inverse_w.dot(weights);
                        if inverse_w > nearness[index] {
                            nearness[index] = inverse_w;
                            visible_triangle[index] = triangle_index;
                        }
                    }
                }
            }
        }

        // Visible samples grouped by material (stable: sample order inside a
        // material, so the result is deterministic).
        let mut stats = RenderStats {
            camera_samples: sample_count as u64,
            ..RenderStats::default()
        };
        let mut visible: Vec<(u32, u32)> = Vec::with_capacity(sample_count);
        for (index, &triangle_index) in visible_triangle.iter().enumerate() {
            if triangle_index == EMPTY {
                samples[index].radiance = context.scene.settings.background;
            } else {
                let object = self.screen_triangles[triangle_index as usize].object as usize;
                let material = context.scene.objects[object].material_index as u32;
                visible.push((material, index as u32));
            }
        }
        visible.sort_by_key(|&(material, _)| material);

        let scene = context.scene;
        let mut batch = ShadingBatch::with_capacity(SHADING_BATCH_SIZE);
        let mut interactions: Vec<Interaction> = Vec::with_capacity(SHADING_BATCH_SIZE);
        let mut bump_scratch = super::bump::BumpScratch::default();
        let mut bumped_normals: Vec<Vec3> = Vec::with_capacity(SHADING_BATCH_SIZE);
        let mut blocker_caches = vec![BlockerCache::default(); scene.lights.len()];
        let mut outputs_per_material: Vec<Option<TextureOutputs>> = scene
            .materials
            .iter()
            .map(|material| {
                material
                    .texture
                    .as_ref()
                    .map(|texture| TextureOutputs::new(texture.outputs(), SHADING_BATCH_SIZE))
            })
            .collect();
        for group in visible.chunk_by(|a, b| a.0 == b.0) {
            let material_index = group[0].0 as usize;
            let material = &scene.materials[material_index];
            for chunk in group.chunks(SHADING_BATCH_SIZE) {
                batch.clear();
                interactions.clear();
                for &(_, sample_index) in chunk {
                    let sample = &samples[sample_index as usize];
                    let triangle =
                        &self.screen_triangles[visible_triangle[sample_index as usize] as usize];
                    let interaction = self.interaction(triangle, sample.film_x, sample.film_y);
                    batch.push(&interaction.sample);
                    interactions.push(interaction);
                }
                let outputs = match (&material.texture, &mut outputs_per_material[material_index]) {
                    (Some(texture), Some(outputs)) => {
                        outputs.resize(batch.len());
                        texture.evaluate(&batch, outputs);
                        stats.texture_batches += 1;
                        Some(&*outputs)
                    }
                    _ => None,
                };
                // Bump (Watt §8.4): the tracer's bump stage, so both
                // integrators shade the same perturbed normals.
                if super::bump::bump_material_batch(
                    &scene.objects,
                    material,
                    &batch,
                    outputs,
                    &mut bump_scratch,
                    &mut bumped_normals,
                    &mut stats.bump,
                ) {
                    for (interaction, &normal) in interactions.iter_mut().zip(bumped_normals.iter())
                    {
                        interaction.sample.n_world = normal;
                    }
                }
                for (lane, &(_, sample_index)) in chunk.iter().enumerate() {
                    let interaction = &interactions[lane];
                    let inputs = modulated_inputs(material, outputs, lane);
                    let p: Vec3A = interaction.sample.p_world.into();
                    let n: Vec3A = interaction.sample.n_world.into();
                    let ng: Vec3A = interaction.sample.ng_world.into();
                    let incident: Vec3A = interaction.sample.incident.into();
                    let sample_in_pixel = sample_index % spp;
                    // The tracer's stream for a camera ray's first hit (path
                    // key 1, depth 0), so area-light samples agree too.
                    let mut rng =
                        SampleRng::new(context.seed ^ 1, sample_index / spp, 0, sample_in_pixel, 1);
                    // One filtered lookup per light per sample, however many
                    // light samples direct_lighting takes; each light's taps
                    // from its own stream, so one light's early-out, or a
                    // light whose map is skipped (`shadow_map_needed`),
                    // leaves another's taps unchanged.
                    let mut cached = [f32::NAN; 8];
                    // The pixel (band-local) and the object it sees: the
                    // samples sharing a key share a spherical light's
                    // blocker search (`BlockerCache`).
                    let object = self.screen_triangles
                        [visible_triangle[sample_index as usize] as usize]
                        .object;
                    let pixel_key = u64::from(sample_index / spp) | (u64::from(object) << 32);
                    let mut visibility = |light_index: usize, _sample: &LightSample| -> f32 {
                        let mut lookup = || {
                            // Keyed only when the taps need it (most
                            // receivers take an early out first).
                            let filter_rng = || {
                                SampleRng::new(
                                    context.seed,
                                    sample_index / spp,
                                    first_row,
                                    sample_in_pixel,
                                    2 + light_index as u32,
                                )
                            };
                            self.shadow_maps[light_index].visibility(
                                &scene.lights[light_index],
                                p,
                                ng,
                                spp,
                                filter_rng,
                                &mut blocker_caches[light_index],
                                pixel_key,
                            )
                        };
                        match cached.get_mut(light_index) {
                            Some(slot) if !slot.is_nan() => *slot,
                            Some(slot) => {
                                *slot = lookup();
                                *slot
                            }
                            None => lookup(),
                        }
                    };
                    let local = direct_lighting(
                        context,
                        material,
                        &inputs,
                        p,
                        n,
                        -incident,
                        sample_in_pixel,
                        &mut rng,
                        &mut visibility,
                    );
                    samples[sample_index as usize].radiance += inputs.opacity * local;
                }
            }
        }
        splat_band(context, first_row, last_row, &mut samples, stats)
    }

    /// The shading sample at film point (x, y) on a visible screen triangle,
    /// with derivatives from its 2×2 pixel quad.
    fn interaction(&self, triangle: &ScreenTriangle, film_x: f32, film_y: f32) -> Interaction {
        let object_index = triangle.object as usize;
        let object = &self.context.scene.objects[object_index];
        let mesh = &self.meshes[object_index];
        let triangle_index = triangle.triangle as usize;
        let part = mesh.parts[triangle_index];
        // Only a sample on a degenerate edge has no barycentrics: use the centroid.
        let sample_barycentric = triangle.barycentric_at(film_x, film_y);
        let barycentric = sample_barycentric.unwrap_or(Vec3::splat(1.0 / 3.0));
        let local = mesh.surface(object, triangle_index, barycentric);

        // The 2×2 quad this pixel belongs to, evaluated at this sample's own
        // sub-pixel offset: column pair (x0, x0 + 1), row pair (y0, y0 + 1).
        // The neighbours interpolate the triangle's corner positions and uvs
        // (what a GPU quad differences), not the exact surface.
        let pixel_x = floor_exact(film_x);
        let pixel_y = floor_exact(film_y);
        let quad_x = pixel_x - (pixel_x as i64 & 1) as f32;
        let quad_y = pixel_y - (pixel_y as i64 & 1) as f32;
        let (offset_x, offset_y) = (film_x - pixel_x, film_y - pixel_y);
        let scale = self.context.differential_scale;
        let attributes_at = |x: f32, y: f32| {
            triangle
                .barycentric_at(x, y)
                .map(|barycentric| mesh.point_and_uv(triangle_index, barycentric))
        };
        // One member of each pair is the sample itself: `film − pixel` is
        // exact (Sterbenz: film ∈ [pixel, 2 pixel] for pixel ≥ 1), so
        // `pixel + offset` is `film` to the bit and its attributes are the
        // sample's own, computed once here instead of twice more.
        let sample_attributes =
            sample_barycentric.map(|barycentric| mesh.point_and_uv(triangle_index, barycentric));
        let difference = |a: Option<(Vec3A, Vec2)>, b: Option<(Vec3A, Vec2)>| match (a, b) {
            (Some((p_a, uv_a)), Some((p_b, uv_b))) => {
                let dp = (p_b - p_a) * scale;
                let duv = (uv_b - uv_a) * scale;
                if dp.is_finite() && duv.is_finite() {
                    (dp, duv)
                } else {
                    (Vec3A::ZERO, Vec2::ZERO)
                }
            }
            _ => (Vec3A::ZERO, Vec2::ZERO),
        };
        let (dpdx_object, duvdx) = if quad_x == pixel_x {
            difference(
                sample_attributes,
                attributes_at(quad_x + 1.0 + offset_x, film_y),
            )
        } else {
            difference(attributes_at(quad_x + offset_x, film_y), sample_attributes)
        };
        let (dpdy_object, duvdy) = if quad_y == pixel_y {
            difference(
                sample_attributes,
                attributes_at(film_x, quad_y + 1.0 + offset_y),
            )
        } else {
            difference(attributes_at(film_x, quad_y + offset_y), sample_attributes)
        };
        let p_world = object.world_from_object.transform_point3a(local.p);
        let mesh_hit = matches!(object.shape, Shape::Mesh(_)).then(|| MeshHit {
            t: 0.0,
            triangle: triangle_index as u32,
            b1: barycentric.y,
            b2: barycentric.z,
        });
        interaction_from_surface(
            self.context,
            object_index,
            part,
            mesh_hit.as_ref(),
            &local,
            p_world - self.camera_view.origin,
            FootprintSource::ScreenDerivatives {
                dpdx_object,
                dpdy_object,
                duvdx,
                duvdy,
            },
        )
    }
}
