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
//!    linear in screen space. Each pixel of a triangle's row span is first
//!    classified from its centre (`CameraTriangle::pixel_coverage`, with
//!    margins that bound the rounding): wholly outside, its samples are
//!    skipped; wholly inside, they take the depth test without inside
//!    tests; only pixels on an edge test each sample, so the same samples
//!    pass as when every one is tested.
//! 4. **Shading.** Visible samples are grouped by material (a counting
//!    sort, sample order within a material) into [`ShadingBatch`]es,
//!    written in place, and shaded through the core the tracer shades with
//!    too (`integrate::shade`: `shading_sample_from_surface`, the texture's
//!    `evaluate`, the bump stage, `modulated_inputs`, `direct_lighting`),
//!    with the tracer's camera samples, splat and film (`integrate::band`);
//!    only the visibility of a light differs: a PCF lookup in its shadow
//!    map instead of a shadow ray. A spherical light's blocker search is
//!    made once per pixel and surface and shared by its samples
//!    (`shadow_map::BlockerCache`). A worker keeps its band buffers from
//!    band to band (`RasterWorkspace`).
//!
//! Attributes are interpolated perspective-correctly (Watt §8.1.1): the
//! barycentrics over w, N = b/w, and D = 1/w are affine in screen space, so
//! a triangle stores them at its first corner with their x and y gradients
//! and a sample's barycentrics are b = N/D. On an analytic shape the
//! interpolated object-space point is then handed to the shape's own
//! surface function, which puts it back on the true surface and gives the
//! same uv, normal and dP/du, dP/dv as the tracer; on a mesh the
//! barycentrics go to `TriangleMesh::surface_at` as a ray hit would.
//!
//! Screen-space derivatives come from 2×2 pixel quads, as a GPU takes them:
//! the quad's other pixels evaluate the *same* triangle's interpolants at
//! the same sub-pixel offset (GPU "helper" lanes), and dP/dx, dP/dy, du/dx,
//! ... are the differences across the quad's columns and rows, scaled by
//! 1/sqrt(spp) as the tracer's ray differentials are. They are taken in
//! closed form, not by evaluating the partner pixel: one pixel along x, N
//! and D change by their gradients N_x and D_x, so the barycentric
//! difference to the partner is (N_x − b D_x) / D(partner) (exact in real
//! arithmetic; `CameraTriangle::sample_barycentrics`), and the corner
//! positions and uvs, being interpolated linearly, change by the same
//! combination of corners.
//!
//! Not in raster mode: mirror reflection, refraction and see-through
//! opacity (a partly opaque surface is shaded as the tracer shades its
//! first hit, and nothing behind it is seen).

use super::band::{
    BAND_ROWS, BandResult, CameraSample, Film, band_camera_samples, resolve_film, selected_bands,
    splat_band,
};
use super::options::{RenderStats, ShadowMapStats};
use super::shade::{
    FootprintSource, RenderContext, bump_material_batch, direct_lighting,
    evaluate_material_texture, modulated_inputs, shading_sample_from_surface,
    texture_outputs_per_material,
};
use super::trace::HitNeeds;
use crate::render::film::SampleRng;
use crate::render::geometry::light::LightSample;
use crate::render::scene::description::Scene;
use crate::render::shading::{SHADING_BATCH_SIZE, ShadingBatch, ShadingSample, TextureOutputs};
use crate::render::texturing::bump::BumpScratch;
use glam::{Vec2, Vec3, Vec3A, Vec4};

mod shadow_map;
mod shadow_needed;
mod tessellate;
mod view;

use shadow_map::{BlockerCache, ShadowMap};
use shadow_needed::shadow_map_needed;
use tessellate::RasterMesh;
use view::{CameraTriangle, PixelCoverage, View, camera_triangles, weights_inside};

/// Renders the image with the rasterizer; called by `render_scene` inside
/// its thread pool. `None` when the render was cancelled.
pub(crate) fn render_raster(
    context: &RenderContext,
    progress: Option<&(dyn Fn(u32) + Send + Sync)>,
) -> Option<(Film, RenderStats)> {
    use rayon::prelude::*;
    let scene = context.scene;
    let camera_view = View::camera(&scene.camera, context.origin, context.width, context.height);
    let meshes: Vec<RasterMesh> = context
        .objects
        .iter()
        .map(|object| RasterMesh::tessellate(object, &scene.camera, context.origin, context.height))
        .collect();
    let aspect = context.width as f32 / context.height.max(1) as f32;
    let needed: Vec<bool> = context
        .lights
        .iter()
        .map(|light| context.build_every_shadow_map || shadow_map_needed(light, context, aspect))
        .collect();
    let shadow_maps: Vec<ShadowMap> = context
        .lights
        .par_iter()
        .zip(&needed)
        .map(|(light, &needed)| {
            if needed {
                ShadowMap::render(light, &context.objects, &meshes)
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
        let (_, _, min_y, max_y) = triangle.screen.pixel_bounds(context.width, context.height);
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
        needs_by_material: scene.materials.iter().map(HitNeeds::of).collect(),
    };
    let bands: Vec<BandResult> = selected_bands(context)
        .into_par_iter()
        .map_init(
            || RasterWorkspace::new(scene),
            |workspace, band_index| {
                let band_index = band_index as usize;
                if context.cancelled() {
                    return None;
                }
                let first_row = band_index as u32 * BAND_ROWS;
                let last_row = (first_row + BAND_ROWS).min(context.height);
                let band = raster.render_band(workspace, first_row, last_row, &bins[band_index]);
                if let Some(progress) = progress {
                    progress(last_row - first_row);
                }
                Some(band)
            },
        )
        .collect::<Option<_>>()?;
    let (film, mut stats) = resolve_film(context, bands);
    stats.shadow_maps = shadow_map_stats;
    Some((film, stats))
}

struct RasterScene<'a, 'b> {
    context: &'a RenderContext<'b>,
    camera_view: View,
    meshes: Vec<RasterMesh>,
    shadow_maps: Vec<ShadowMap>,
    screen_triangles: Vec<CameraTriangle>,
    /// Per material, what its samples need (the tracer's [`HitNeeds`]; a
    /// rasterizer spawns no secondary rays, so only the texture's lanes).
    needs_by_material: Vec<HitNeeds>,
}

/// What lighting reads of a visible sample: world P, the shading normal
/// (bumped, for a bumped material), the geometric normal and the unit
/// direction to the eye.
#[derive(Clone, Copy, Debug)]
struct LitSurface {
    p: Vec3A,
    n: Vec3A,
    ng: Vec3A,
    to_viewer: Vec3A,
}

/// No triangle covers the sample.
const EMPTY: u32 = u32::MAX;

/// The buffers one band needs, kept by a worker thread from band to band
/// (rayon's `map_init`, as the tracer's `BandWorkspace`), so rendering a
/// band allocates nothing once the first band has sized them.
struct RasterWorkspace {
    samples: Vec<CameraSample>,
    /// The z-buffer: the nearest 1/w per camera sample and its screen
    /// triangle (`EMPTY` where none covers it).
    nearness: Vec<f32>,
    visible_triangle: Vec<u32>,
    /// Visible sample indices, one list per material, in sample order: a
    /// stable grouping by material (a counting sort).
    samples_by_material: Vec<Vec<u32>>,
    batch: ShadingBatch,
    outputs_per_material: Vec<Option<TextureOutputs>>,
    bump_scratch: BumpScratch,
    bumped_normals: Vec<Vec3>,
    /// The lit surface of each lane of the batch being shaded.
    surfaces: Vec<LitSurface>,
    /// One per light, reset for every band.
    blocker_caches: Vec<BlockerCache>,
}

impl RasterWorkspace {
    fn new(scene: &Scene) -> Self {
        Self {
            samples: Vec::new(),
            nearness: Vec::new(),
            visible_triangle: Vec::new(),
            samples_by_material: vec![Vec::new(); scene.materials.len()],
            batch: ShadingBatch::with_capacity(SHADING_BATCH_SIZE),
            outputs_per_material: texture_outputs_per_material(scene),
            bump_scratch: BumpScratch::default(),
            bumped_normals: Vec::with_capacity(SHADING_BATCH_SIZE),
            surfaces: Vec::with_capacity(SHADING_BATCH_SIZE),
            blocker_caches: Vec::with_capacity(scene.lights.len()),
        }
    }
}

impl RasterScene<'_, '_> {
    fn render_band(
        &self,
        workspace: &mut RasterWorkspace,
        first_row: u32,
        last_row: u32,
        bin: &[u32],
    ) -> BandResult {
        let context = self.context;
        let spp = context.samples_per_pixel;
        let RasterWorkspace {
            samples,
            nearness,
            visible_triangle,
            samples_by_material,
            batch,
            outputs_per_material,
            bump_scratch,
            bumped_normals,
            surfaces,
            blocker_caches,
        } = workspace;

        // Camera samples, pixel-major then sample-minor, exactly as the
        // tracer lays them out (same positions, same order, same splat).
        band_camera_samples(context, first_row, last_row, samples);
        let sample_count = samples.len();

        // The z-buffer: nearest 1/w and its triangle, per camera sample.
        self.depth_test(
            first_row,
            last_row,
            bin,
            samples,
            nearness,
            visible_triangle,
        );

        // Visible samples grouped by material, in sample order inside a
        // material, so the result is deterministic.
        let mut stats = RenderStats {
            camera_samples: sample_count as u64,
            ..RenderStats::default()
        };
        for list in samples_by_material.iter_mut() {
            list.clear();
        }
        let scene = context.scene;
        for (index, &triangle_index) in visible_triangle.iter().enumerate() {
            if triangle_index == EMPTY {
                samples[index].radiance = scene.settings.background;
            } else {
                let object = self.screen_triangles[triangle_index as usize].screen.object as usize;
                samples_by_material[context.objects[object].material_index].push(index as u32);
            }
        }

        // Each band starts with empty blocker searches (bands run in any
        // order on any thread; the bytes must not depend on it).
        blocker_caches.clear();
        blocker_caches.resize(context.lights.len(), BlockerCache::default());
        for (material_index, group) in samples_by_material.iter().enumerate() {
            let material = &scene.materials[material_index];
            let needs = self.needs_by_material[material_index];
            for chunk in group.chunks(SHADING_BATCH_SIZE) {
                surfaces.clear();
                // Only a textured material reads the batch (the texture,
                // then the bump stage); its lanes are written in place.
                if needs.texture {
                    batch.p_world_origin = context.origin;
                    let mut lanes = batch.lanes_mut(chunk.len());
                    for (lane, &sample_index) in chunk.iter().enumerate() {
                        let sample = self.shading_sample(
                            &samples[sample_index as usize],
                            visible_triangle[sample_index as usize],
                            needs,
                        );
                        lanes.set(lane, &sample);
                        surfaces.push(LitSurface {
                            p: sample.p_world.into(),
                            n: sample.n_world.into(),
                            ng: sample.ng_world.into(),
                            to_viewer: -Vec3A::from(sample.incident),
                        });
                    }
                } else {
                    batch.clear();
                    surfaces.extend(chunk.iter().map(|&sample_index| {
                        let sample = self.shading_sample(
                            &samples[sample_index as usize],
                            visible_triangle[sample_index as usize],
                            needs,
                        );
                        // The direction `shading_sample_from_surface` stores
                        // as the incident lane, from the same P.
                        let p: Vec3A = sample.p_world.into();
                        LitSurface {
                            p,
                            n: sample.n_world.into(),
                            ng: sample.ng_world.into(),
                            to_viewer: -(p - self.camera_view.origin).normalize_or_zero(),
                        }
                    }));
                }
                let outputs = evaluate_material_texture(
                    material,
                    batch,
                    &mut outputs_per_material[material_index],
                    &mut stats,
                );
                // Bump (Watt §8.4): the shared bump stage, so both
                // integrators shade the same perturbed normals.
                if bump_material_batch(
                    &context.objects,
                    material,
                    batch,
                    outputs,
                    bump_scratch,
                    bumped_normals,
                    &mut stats.bump,
                ) {
                    for (surface, &normal) in surfaces.iter_mut().zip(bumped_normals.iter()) {
                        surface.n = normal.into();
                    }
                }
                for (lane, (surface, &sample_index)) in surfaces.iter().zip(chunk).enumerate() {
                    let inputs = modulated_inputs(material, outputs, lane);
                    let sample_in_pixel = sample_index % spp;
                    // The tracer's stream for a camera ray's first hit (path
                    // key 1, depth 0), so area-light samples agree too;
                    // keying it is three hashes, skipped when no light draws.
                    let mut rng = if context.lights_draw_random {
                        SampleRng::new(context.seed ^ 1, sample_index / spp, 0, sample_in_pixel, 1)
                    } else {
                        SampleRng::unkeyed()
                    };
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
                        .screen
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
                                &context.lights[light_index],
                                surface.p,
                                surface.ng,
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
                        surface.p,
                        surface.n,
                        surface.to_viewer,
                        sample_in_pixel,
                        &mut rng,
                        &mut visibility,
                    );
                    samples[sample_index as usize].radiance += inputs.opacity * local;
                }
            }
        }
        splat_band(context, first_row, last_row, samples, stats)
    }

    /// The z-buffer of one band: for each camera sample, the nearest 1/w
    /// of the band's triangles that cover it and that triangle (`EMPTY`
    /// where none does).
    fn depth_test(
        &self,
        first_row: u32,
        last_row: u32,
        bin: &[u32],
        samples: &[CameraSample],
        nearness: &mut Vec<f32>,
        visible_triangle: &mut Vec<u32>,
    ) {
        let width = self.context.width;
        let spp = self.context.samples_per_pixel;
        let sample_count = samples.len();
        nearness.clear();
        nearness.resize(sample_count, 0.0);
        visible_triangle.clear();
        visible_triangle.resize(sample_count, EMPTY);
        for &triangle_index in bin {
            let camera_triangle = &self.screen_triangles[triangle_index as usize];
            let triangle = &camera_triangle.screen;
            let (min_x, max_x, min_y, max_y) = triangle.pixel_bounds(width, self.context.height);
            let row_start = (min_y as u32).max(first_row);
            let row_end = (max_y as u32).min(last_row - 1);
            for pixel_y in row_start..=row_end {
                let Some((span_start, span_end)) =
                    triangle.row_span(pixel_y as f32, pixel_y as f32 + 1.0, min_x, max_x)
                else {
                    continue;
                };
                for pixel_x in span_start..=span_end {
                    // Most pixels of a span are wholly inside or outside:
                    // their samples need no inside tests (the same samples
                    // pass as when each is tested).
                    let coverage = camera_triangle.pixel_coverage(pixel_x as f32, pixel_y as f32);
                    if coverage == PixelCoverage::Outside {
                        continue;
                    }
                    let base = (((pixel_y - first_row) * width + pixel_x) * spp) as usize;
                    let pixel = base..base + spp as usize;
                    let partial = coverage == PixelCoverage::Partial;
                    let pixel_samples = &samples[pixel.clone()];
                    let nearest = &mut nearness[pixel.clone()];
                    let visible = &mut visible_triangle[pixel];
                    // Four samples at a time (`ScreenTriangle::depth_lanes`:
                    // each lane the scalar test's own operations), then the
                    // rest one by one.
                    let fours = pixel_samples.len() / 4 * 4;
                    for start in (0..fours).step_by(4) {
                        let four = &pixel_samples[start..start + 4];
                        let (inside, inverse_w) = triangle.depth_lanes(
                            Vec4::new(
                                four[0].film_x,
                                four[1].film_x,
                                four[2].film_x,
                                four[3].film_x,
                            ),
                            Vec4::new(
                                four[0].film_y,
                                four[1].film_y,
                                four[2].film_y,
                                four[3].film_y,
                            ),
                        );
                        let stored = &mut nearest[start..start + 4];
                        let current = Vec4::from_slice(stored);
                        let mut nearer = inverse_w.cmpgt(current);
                        if partial {
                            nearer &= inside;
                        }
                        Vec4::select(nearer, inverse_w, current).write_to_slice(stored);
                        let mask = nearer.bitmask();
                        for (lane, visible) in visible[start..start + 4].iter_mut().enumerate() {
                            if mask & (1 << lane) != 0 {
                                *visible = triangle_index;
                            }
                        }
                    }
                    for index in fours..pixel_samples.len() {
                        let sample = &pixel_samples[index];
                        let weights = triangle.weights_at(sample.film_x, sample.film_y);
                        if partial && !weights_inside(weights) {
                            continue;
                        }
                        let inverse_w = triangle.inverse_w.dot(weights);
                        if inverse_w > nearest[index] {
                            nearest[index] = inverse_w;
                            visible[index] = triangle_index;
                        }
                    }
                }
            }
        }
    }

    /// The shading sample of a camera sample on its visible screen
    /// triangle, as far as `needs` asks: the surface's uv and dP/du, dP/dv
    /// only with `needs.uv`, the footprint (the differences across the
    /// sample's 2×2 pixel quad) only with `needs.footprint`, the lanes only
    /// a texture reads only with `needs.texture`; what is skipped is zero.
    #[inline(always)]
    fn shading_sample(
        &self,
        sample: &CameraSample,
        triangle_index: u32,
        needs: HitNeeds,
    ) -> ShadingSample {
        let triangle = &self.screen_triangles[triangle_index as usize];
        let (film_x, film_y) = (sample.film_x, sample.film_y);
        let object_index = triangle.screen.object as usize;
        let object = &self.context.objects[object_index];
        let mesh = &self.meshes[object_index];
        let triangle_index = triangle.screen.triangle as usize;
        let corners = mesh.corners(triangle_index);
        // The 2×2 quad this pixel belongs to, at this sample's own sub-pixel
        // offset: the other pixel of its column pair is one to the right
        // from an even column, one to the left from an odd one (film
        // coordinates are non-negative, so truncation is the floor); rows
        // likewise. The differences interpolate the triangle's corner
        // positions and uvs (what a GPU quad differences), not the exact
        // surface.
        let partner = needs.footprint.then(|| {
            Vec2::new(
                if film_x as i32 & 1 == 0 { 1.0 } else { -1.0 },
                if film_y as i32 & 1 == 0 { 1.0 } else { -1.0 },
            )
        });
        // Only a sample on a degenerate edge has no barycentrics: use the
        // centroid, with no footprint.
        let barycentrics = triangle.sample_barycentrics(film_x, film_y, partner);
        let barycentric = barycentrics.map_or(Vec3A::splat(1.0 / 3.0), |b| b.barycentric);
        let point = corners.point(barycentric);
        let local = mesh.surface(object, triangle_index, barycentric, point, needs.uv);
        let footprint = if needs.footprint {
            let scale = self.context.differential_scale;
            let difference = |barycentric_difference: Vec3A| {
                let (dp, duv) = corners.point_and_uv(barycentric_difference);
                let (dp, duv) = (dp * scale, duv * scale);
                if dp.is_finite() && duv.is_finite() {
                    (dp, duv)
                } else {
                    (Vec3A::ZERO, Vec2::ZERO)
                }
            };
            let [db_dx, db_dy] = barycentrics.map_or([Vec3A::ZERO; 2], |b| b.quad_differences);
            let (dpdx_object, duvdx) = difference(db_dx);
            let (dpdy_object, duvdy) = difference(db_dy);
            FootprintSource::ScreenDerivatives {
                dpdx_object,
                dpdy_object,
                duvdx,
                duvdy,
            }
        } else {
            FootprintSource::Unknown
        };
        let p_world = object.world_from_object.transform_point3a(local.p);
        shading_sample_from_surface(
            self.context,
            object_index,
            &local,
            p_world - self.camera_view.origin,
            footprint,
            needs.texture,
        )
        .sample
    }
}
