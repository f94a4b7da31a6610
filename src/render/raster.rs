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

use super::camera::CameraDesc;
use super::film::{Image, SampleRng, stratified_offset};
use super::light::{Light, LightSample, orthonormal_basis};
use super::mesh::{MeshHit, TriangleMesh};
use super::scene::Scene;
use super::shading::{SHADING_BATCH_SIZE, ShadingBatch, TextureOutputs};
use super::shape::{LocalSurface, SceneObject, Shape, ShapePart};
use super::stats::ShadowMapStats;
use super::trace::{
    BAND_ROWS, BandResult, CameraSample, FootprintSource, Interaction, RenderStats, TraceContext,
    direct_lighting, interaction_from_surface, modulated_inputs, resolve_film, splat_band,
};
use glam::{Vec2, Vec3, Vec3A};
use std::f32::consts::PI;

/// Side of every shadow Z-buffer (each cube face, and the orthographic map).
/// 1024² keeps a 512-pixel image's shadow edges to about a pixel for the
/// default scene's key light, at 4 MB a face.
pub const SHADOW_MAP_RESOLUTION: u32 = 1024;

/// The camera's near clipping distance, in scene units. 1/w depth keeps its
/// precision however small this is; it only has to exclude w ≤ 0.
const CAMERA_NEAR: f32 = 1e-3;

/// The shadow maps' near distance from the light (scene units).
const SHADOW_NEAR: f32 = 1e-2;

/// Clipping against |x| ≤ GUARD_BAND·w (and y) instead of the viewport
/// keeps screen coordinates small for the edge functions; what lies in the
/// guard band is rejected by the pixel loops.
const GUARD_BAND: f32 = 1.25;

/// Largest PCF kernel radius in texels (the penumbra of an area light is
/// clamped to it); the cube faces are widened by this much so a kernel
/// near a face's edge stays inside the face.
const MAX_FILTER_RADIUS_TEXELS: f32 = 24.0;

/// Constant part of the depth bias, in texels of world size at the
/// receiver: the depth a texel-sized step can add on a surface facing the
/// light, plus the quantisation of the stored depth. The slope part comes
/// from the receiver plane (below), not from a constant.
const DEPTH_BIAS_TEXELS: f32 = 1.5;

/// Largest chord error (sagitta) allowed in a tessellated silhouette, in
/// pixels; it sets the angular resolution of spheres, cylinders and discs.
const SILHOUETTE_TOLERANCE_PIXELS: f32 = 0.1;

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
                    let mut visibility = |light_index: usize, _sample: &LightSample| -> f32 {
                        let lookup = || {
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

// ---------------------------------------------------------------------------
// Tessellation
// ---------------------------------------------------------------------------

/// An object's triangles in its own object space, and in world space.
struct RasterMesh {
    positions_object: Vec<Vec3A>,
    positions_world: Vec<Vec3A>,
    triangles: Vec<[u32; 3]>,
    /// The analytic shape part each triangle lies on (cuboid face,
    /// cylinder side or cap), for the shape's surface function.
    parts: Vec<ShapePart>,
    /// Each triangle's corner uvs in the shape's own parameterisation, u
    /// unwrapped across a seam, for the quad derivatives.
    corner_uvs: Vec<[Vec2; 3]>,
    periodic_side: bool,
}

/// The mesh module's z-up object space to the scene shapes' y-up one:
/// (x, y, z) ↦ (x, z, −y), a rotation of −90° about x.
fn y_up_from_z_up(p: Vec3) -> Vec3A {
    Vec3A::new(p.x, p.z, -p.y)
}

/// (x, y, z) ↦ (x, −z, y): the +90° rotation about x, which turns a z-up
/// disc facing +z into one facing −y (a cylinder's bottom cap).
fn y_down_from_z_up(p: Vec3) -> Vec3A {
    Vec3A::new(p.x, -p.z, p.y)
}

impl RasterMesh {
    fn tessellate(object: &SceneObject, camera: &CameraDesc, image_height: u32) -> RasterMesh {
        let segments = angular_segments(object, camera, image_height);
        let mut mesh = RasterMesh {
            positions_object: Vec::new(),
            positions_world: Vec::new(),
            triangles: Vec::new(),
            parts: Vec::new(),
            corner_uvs: Vec::new(),
            periodic_side: false,
        };
        match &object.shape {
            Shape::Sphere { radius } => {
                let sphere = TriangleMesh::sphere(segments / 2, segments);
                let radius = radius * area_preserving_scale(segments);
                mesh.append(&sphere, |p| y_up_from_z_up(p) * radius, 0);
                mesh.periodic_side = true;
            }
            Shape::Plane => {
                let camera_object = object
                    .object_from_world
                    .transform_point3a(camera.look_from.into());
                mesh.append_plane_rings(Vec2::new(camera_object.x, camera_object.z));
            }
            Shape::Disc { radius } => {
                let disc =
                    TriangleMesh::disc(radius * area_preserving_scale(segments), segments, 1);
                mesh.append(&disc, y_up_from_z_up, 0);
            }
            Shape::Cuboid { half_size } => {
                let cube = TriangleMesh::cuboid(Vec3::ONE);
                let half_size = Vec3A::from(*half_size);
                mesh.append(&cube, |p| y_up_from_z_up(p) * half_size, 0);
                // Part = face: 0/1/2 for +x/+y/+z, 3/4/5 for −x/−y/−z (shape.rs).
                for (triangle, part) in mesh.triangles.iter().zip(mesh.parts.iter_mut()) {
                    let [a, b, c] = triangle.map(|i| mesh.positions_object[i as usize]);
                    let normal = (b - a).cross(c - a);
                    let axis = normal.abs().max_position();
                    *part = (axis + if normal[axis] > 0.0 { 0 } else { 3 }) as ShapePart;
                }
            }
            Shape::Cylinder {
                radius,
                height,
                capped,
            } => {
                let half_height = height * 0.5;
                let radius = radius * area_preserving_scale(segments);
                let side = TriangleMesh::cylinder(radius, -half_height, half_height, segments, 1);
                mesh.append(&side, y_up_from_z_up, 0);
                if *capped {
                    // Parts 1 and 2 are the top and bottom caps (shape.rs).
                    let cap = TriangleMesh::disc(radius, segments, 1);
                    mesh.append(
                        &cap,
                        |p| y_up_from_z_up(p) + Vec3A::new(0.0, half_height, 0.0),
                        1,
                    );
                    mesh.append(
                        &cap,
                        |p| y_down_from_z_up(p) - Vec3A::new(0.0, half_height, 0.0),
                        2,
                    );
                }
                mesh.periodic_side = true;
            }
            Shape::Mesh(mesh_shape) => {
                mesh.append(&mesh_shape.mesh, Vec3A::from, 0);
            }
        }
        mesh.corner_uvs = (0..mesh.triangles.len())
            .map(|triangle| mesh.corner_uvs_of(object, triangle))
            .collect();
        mesh.positions_world = mesh
            .positions_object
            .iter()
            .map(|&p| object.world_from_object.transform_point3a(p))
            .collect();
        mesh
    }

    fn append(&mut self, source: &TriangleMesh, map: impl Fn(Vec3) -> Vec3A, part: ShapePart) {
        let base = self.positions_object.len() as u32;
        self.positions_object
            .extend(source.positions.iter().map(|&p| map(p)));
        self.triangles
            .extend(source.indices.iter().map(|t| t.map(|i| i + base)));
        self.parts
            .extend(std::iter::repeat_n(part, source.indices.len()));
    }

    /// The plane y = 0 as a 16 × 16 grid of half-extent 16 around `centre`
    /// (the camera's foot), then rings of eight quads out to 8× the previous
    /// extent, to 8192: each vertex is within a factor 8 of the distance of
    /// the points it helps interpolate, so f32 barycentric interpolation
    /// loses no more than a few ulps of the local scale, and the far edge
    /// sits well under a pixel below the horizon.
    fn append_plane_rings(&mut self, centre: Vec2) {
        let quad = |min: Vec2, max: Vec2, mesh: &mut RasterMesh| {
            let base = mesh.positions_object.len() as u32;
            for (x, z) in [
                (min.x, max.y),
                (max.x, max.y),
                (max.x, min.y),
                (min.x, min.y),
            ] {
                mesh.positions_object
                    .push(Vec3A::new(centre.x + x, 0.0, centre.y + z));
            }
            mesh.triangles.push([base, base + 1, base + 2]);
            mesh.triangles.push([base, base + 2, base + 3]);
            mesh.parts.extend([0, 0]);
        };
        let inner_extent = 16.0;
        let inner_cells = 16;
        let cell = 2.0 * inner_extent / inner_cells as f32;
        for row in 0..inner_cells {
            for column in 0..inner_cells {
                let min = Vec2::new(
                    -inner_extent + column as f32 * cell,
                    -inner_extent + row as f32 * cell,
                );
                quad(min, min + Vec2::splat(cell), self);
            }
        }
        let mut extent = inner_extent;
        while extent < 8192.0 {
            let outer = extent * 8.0;
            let edges = [-outer, -extent, extent, outer];
            for row in 0..3 {
                for column in 0..3 {
                    if row == 1 && column == 1 {
                        continue;
                    }
                    quad(
                        Vec2::new(edges[column], edges[row]),
                        Vec2::new(edges[column + 1], edges[row + 1]),
                        self,
                    );
                }
            }
            extent = outer;
        }
    }

    /// The corner uvs of a triangle as the shape parameterises it. On the
    /// side of a sphere or cylinder u is periodic: each corner's u is taken
    /// nearest the triangle centroid's (a corner at a pole, where u is
    /// undefined, takes the centroid's).
    fn corner_uvs_of(&self, object: &SceneObject, triangle: usize) -> [Vec2; 3] {
        let corners = self.triangles[triangle];
        if let Shape::Mesh(mesh_shape) = &object.shape {
            return match &mesh_shape.mesh.uvs {
                Some(uvs) => corners.map(|i| uvs[i as usize]),
                None => [Vec2::ZERO, Vec2::X, Vec2::ONE],
            };
        }
        let part = self.parts[triangle];
        let positions = corners.map(|i| self.positions_object[i as usize]);
        let mut uvs = positions.map(|p| object.shape.surface_at(p, part).uv);
        if self.periodic_side && part == 0 {
            let centroid = (positions[0] + positions[1] + positions[2]) / 3.0;
            let centroid_u = object.shape.surface_at(centroid, part).uv.x;
            for (uv, p) in uvs.iter_mut().zip(positions) {
                if p.x.hypot(p.z) < 1e-6 * p.length().max(1.0) {
                    uv.x = centroid_u;
                } else {
                    uv.x += (centroid_u - uv.x).round();
                }
            }
        }
        uvs
    }

    /// The interpolated (tessellated, not projected) object-space point and
    /// corner uv at barycentrics of a triangle.
    fn point_and_uv(&self, triangle: usize, barycentric: Vec3) -> (Vec3A, Vec2) {
        let [a, b, c] = self.triangles[triangle].map(|i| self.positions_object[i as usize]);
        let [uv_a, uv_b, uv_c] = self.corner_uvs[triangle];
        (
            a * barycentric.x + b * barycentric.y + c * barycentric.z,
            uv_a * barycentric.x + uv_b * barycentric.y + uv_c * barycentric.z,
        )
    }

    /// The local surface at barycentrics (b0, b1, b2) of a triangle.
    fn surface(&self, object: &SceneObject, triangle: usize, barycentric: Vec3) -> LocalSurface {
        if let Shape::Mesh(mesh_shape) = &object.shape {
            let surface = mesh_shape.mesh.surface_at(&MeshHit {
                t: 0.0,
                triangle: triangle as u32,
                b1: barycentric.y,
                b2: barycentric.z,
            });
            return LocalSurface {
                p: surface.p.into(),
                ng: surface.ng.into(),
                ns: surface.ns.into(),
                uv: surface.uv,
                dpdu: surface.dpdu.into(),
                dpdv: surface.dpdv.into(),
            };
        }
        let [a, b, c] = self.triangles[triangle].map(|i| self.positions_object[i as usize]);
        let p = a * barycentric.x + b * barycentric.y + c * barycentric.z;
        // The shape's own surface function projects p back onto the true
        // surface (a sphere's radius, a cylinder's side) and parameterises it.
        object.shape.surface_at(p, self.parts[triangle])
    }
}

/// The radial scale that gives a regular n-gon the area of its circle:
/// the inscribed n-gon has (n / 2π) sin(2π / n) of it, so scaling by the
/// inverse square root makes silhouettes straddle the true outline and the
/// covered area unbiased. Shading is unaffected: the shape's surface
/// function projects every point back onto the true surface.
fn area_preserving_scale(segments: u32) -> f32 {
    let angle = std::f32::consts::TAU / segments as f32;
    (angle / angle.sin()).sqrt()
}

/// Angular segments for a shape of revolution so that its silhouette's
/// chord error stays under SILHOUETTE_TOLERANCE_PIXELS: a chord of a circle
/// of radius r cut into n segments misses it by the sagitta
/// r (1 − cos(π/n)) ≈ r π² / (2 n²), so n ≥ π sqrt(r / (2 tolerance)).
fn angular_segments(object: &SceneObject, camera: &CameraDesc, image_height: u32) -> u32 {
    let Some((low, high)) = object.shape.bounds() else {
        return 64;
    };
    let mut world_low = Vec3A::splat(f32::INFINITY);
    let mut world_high = Vec3A::splat(f32::NEG_INFINITY);
    for corner in 0..8 {
        let p = Vec3A::new(
            if corner & 1 == 0 { low.x } else { high.x },
            if corner & 2 == 0 { low.y } else { high.y },
            if corner & 4 == 0 { low.z } else { high.z },
        );
        let world = object.world_from_object.transform_point3a(p);
        world_low = world_low.min(world);
        world_high = world_high.max(world);
    }
    let centre = (world_low + world_high) * 0.5;
    let radius = (world_high - world_low).length() * 0.5;
    let distance = (centre - Vec3A::from(camera.look_from)).length() - radius;
    let focal_pixels =
        image_height as f32 * 0.5 / (camera.vertical_fov_degrees.to_radians() * 0.5).tan();
    let radius_pixels = radius * focal_pixels / distance.max(radius * 0.05).max(1e-6);
    let segments = PI * (radius_pixels / (2.0 * SILHOUETTE_TOLERANCE_PIXELS)).sqrt();
    if segments.is_finite() {
        (segments.ceil() as u32).clamp(16, 1024)
    } else {
        1024
    }
}

// ---------------------------------------------------------------------------
// Projection, clipping and triangle setup
// ---------------------------------------------------------------------------

/// A view to rasterize from: the camera, a cube-map face or an orthographic
/// light view. Clip space is (x, y, w) with the visible region |x|, |y| ≤ w;
/// `depth` is the distance along `forward` (w itself for a perspective view).
#[derive(Clone, Copy, Debug)]
struct View {
    origin: Vec3A,
    forward: Vec3A,
    /// Scaled so that x_clip = (p − origin)·right (likewise up).
    right: Vec3A,
    up: Vec3A,
    perspective: bool,
    /// Near clipping distance along `forward` (perspective views only).
    near: f32,
    width: u32,
    height: u32,
}

#[derive(Clone, Copy, Debug)]
struct ClipVertex {
    x: f32,
    y: f32,
    w: f32,
    depth: f32,
    /// Barycentrics in the unclipped triangle (linear in clip space).
    barycentric: Vec3,
}

impl ClipVertex {
    fn lerp(self, other: ClipVertex, t: f32) -> ClipVertex {
        ClipVertex {
            x: self.x + (other.x - self.x) * t,
            y: self.y + (other.y - self.y) * t,
            w: self.w + (other.w - self.w) * t,
            depth: self.depth + (other.depth - self.depth) * t,
            barycentric: self.barycentric + (other.barycentric - self.barycentric) * t,
        }
    }
}

impl View {
    /// The same projection as `Camera::generate_ray` inverts: film x right,
    /// y down, the vertical field of view spanning the image height.
    fn camera(desc: &CameraDesc, width: u32, height: u32) -> View {
        let forward = Vec3A::from(desc.look_at - desc.look_from).normalize();
        let right_unit = forward.cross(Vec3A::from(desc.up)).normalize();
        let up_unit = right_unit.cross(forward);
        let half_height = (desc.vertical_fov_degrees.to_radians() * 0.5).tan();
        let half_width = half_height * width as f32 / height as f32;
        View {
            origin: desc.look_from.into(),
            forward,
            right: right_unit / half_width,
            up: up_unit / half_height,
            perspective: true,
            near: CAMERA_NEAR,
            width,
            height,
        }
    }

    fn clip_vertex(&self, p: Vec3A, barycentric: Vec3) -> ClipVertex {
        let relative = p - self.origin;
        let depth = relative.dot(self.forward);
        ClipVertex {
            x: relative.dot(self.right),
            y: relative.dot(self.up),
            w: if self.perspective { depth } else { 1.0 },
            depth,
            barycentric,
        }
    }

    /// Film coordinates (pixels, y down) of a clip-space point.
    fn film(&self, x: f32, y: f32, w: f32) -> (f32, f32) {
        (
            (x / w + 1.0) * 0.5 * self.width as f32,
            (1.0 - y / w) * 0.5 * self.height as f32,
        )
    }

    /// Clips a triangle (Sutherland–Hodgman in homogeneous clip space,
    /// against the near plane and the guard band) and returns it as a fan.
    fn clip_triangle(&self, corners: [Vec3A; 3], out: &mut Vec<ClipVertex>) {
        out.clear();
        let barycentrics = [Vec3::X, Vec3::Y, Vec3::Z];
        let mut polygon: Vec<ClipVertex> = (0..3)
            .map(|i| self.clip_vertex(corners[i], barycentrics[i]))
            .collect();
        let near = if self.perspective {
            self.near
        } else {
            f32::NEG_INFINITY
        };
        let planes: [&dyn Fn(&ClipVertex) -> f32; 5] = [
            &|v| v.w - near,
            &|v| GUARD_BAND * v.w - v.x,
            &|v| GUARD_BAND * v.w + v.x,
            &|v| GUARD_BAND * v.w - v.y,
            &|v| GUARD_BAND * v.w + v.y,
        ];
        let mut next = Vec::with_capacity(8);
        for plane in planes {
            if polygon.is_empty() {
                return;
            }
            next.clear();
            for index in 0..polygon.len() {
                let current = polygon[index];
                let following = polygon[(index + 1) % polygon.len()];
                let (d_current, d_following) = (plane(&current), plane(&following));
                if d_current >= 0.0 {
                    next.push(current);
                }
                if (d_current >= 0.0) != (d_following >= 0.0) {
                    let t = d_current / (d_current - d_following);
                    next.push(current.lerp(following, t));
                }
            }
            std::mem::swap(&mut polygon, &mut next);
        }
        out.extend(polygon);
    }
}

/// A clipped triangle on the film, set up for edge-function tests and
/// perspective-correct interpolation.
#[derive(Clone, Copy, Debug)]
struct ScreenTriangle {
    x0: f32,
    y0: f32,
    /// Screen-space weight gradients: λ1 = dl1.x (x − x0) + dl1.y (y − y0),
    /// likewise λ2; λ0 = 1 − λ1 − λ2.
    dl1: Vec2,
    dl2: Vec2,
    min: Vec2,
    max: Vec2,
    /// 1/w at the three corners (linear in screen space, Watt §8.1.1).
    inverse_w: Vec3,
    /// Each corner's unclipped barycentrics divided by its w.
    barycentric_over_w: [Vec3; 3],
    object: u32,
    triangle: u32,
}

impl ScreenTriangle {
    /// Sets up the screen triangle of three projected corners; `None` when
    /// it has no area.
    fn edge_setup(corners: [(f32, f32); 3]) -> Option<(f32, f32, Vec2, Vec2)> {
        let (x0, y0) = corners[0];
        let (x1, y1) = corners[1];
        let (x2, y2) = corners[2];
        // Edge functions (Pineda 1988) divided by the signed area, so the
        // inside test is the same for either winding.
        let area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
        if area == 0.0 || !area.is_finite() {
            return None;
        }
        let dl1 = Vec2::new(-(y0 - y2), x0 - x2) / area;
        let dl2 = Vec2::new(-(y1 - y0), x1 - x0) / area;
        Some((x0, y0, dl1, dl2))
    }

    /// Screen-space weights (λ0, λ1, λ2) at (x, y) when the point is inside.
    #[inline]
    fn screen_weights(&self, x: f32, y: f32) -> Option<Vec3> {
        let dx = x - self.x0;
        let dy = y - self.y0;
        let l1 = self.dl1.x * dx + self.dl1.y * dy;
        let l2 = self.dl2.x * dx + self.dl2.y * dy;
        let l0 = 1.0 - l1 - l2;
        (l1 >= 0.0 && l2 >= 0.0 && l0 >= 0.0).then_some(Vec3::new(l0, l1, l2))
    }

    /// Perspective-correct barycentrics of the unclipped triangle at any
    /// film point, inside or (for quad neighbours) outside the triangle.
    fn barycentric_at(&self, x: f32, y: f32) -> Option<Vec3> {
        let dx = x - self.x0;
        let dy = y - self.y0;
        let l1 = self.dl1.x * dx + self.dl1.y * dy;
        let l2 = self.dl2.x * dx + self.dl2.y * dy;
        let weights = Vec3::new(1.0 - l1 - l2, l1, l2);
        let inverse_w = self.inverse_w.dot(weights);
        if inverse_w <= 0.0 || !inverse_w.is_finite() {
            return None;
        }
        let over_w = self.barycentric_over_w[0] * weights.x
            + self.barycentric_over_w[1] * weights.y
            + self.barycentric_over_w[2] * weights.z;
        Some(over_w / inverse_w)
    }

    /// The pixel columns (inclusive, within min_x..=max_x) whose part of the
    /// strip y_top ≤ y ≤ y_bottom can meet the triangle: each of the three
    /// half-planes λ_i ≥ 0 bounds x once y is free in the strip (a
    /// conservative scan-line span, so no sample inside is ever skipped).
    fn row_span(&self, y_top: f32, y_bottom: f32, min_x: i32, max_x: i32) -> Option<(u32, u32)> {
        let mut low = min_x as f32;
        let mut high = max_x as f32 + 1.0;
        let half_planes = [
            (self.dl1, 0.0),
            (self.dl2, 0.0),
            (-(self.dl1 + self.dl2), 1.0),
        ];
        for (gradient, at_first_corner) in half_planes {
            let best_y_term =
                (gradient.y * (y_top - self.y0)).max(gradient.y * (y_bottom - self.y0));
            // gradient.x (x − x0) ≥ −at_first_corner − best_y_term
            let needed = -at_first_corner - best_y_term;
            if gradient.x > 0.0 {
                low = low.max(self.x0 + needed / gradient.x);
            } else if gradient.x < 0.0 {
                high = high.min(self.x0 + needed / gradient.x);
            } else if needed > 0.0 {
                return None;
            }
        }
        // A hundredth of a pixel of slack for the rounding of the bounds.
        let first = (floor_exact(low - 0.01) as i32).max(min_x);
        let last = (floor_exact(high + 0.01) as i32).min(max_x);
        (first <= last).then_some((first as u32, last as u32))
    }

    /// Inclusive pixel bounds (min_x, max_x, min_y, max_y) clamped to the
    /// image; empty when min > max.
    fn pixel_bounds(&self, width: u32, height: u32) -> (i32, i32, i32, i32) {
        let clamp_x = |v: f32| (floor_exact(v) as i32).clamp(0, width as i32 - 1);
        let clamp_y = |v: f32| (floor_exact(v) as i32).clamp(0, height as i32 - 1);
        if self.max.x < 0.0
            || self.max.y < 0.0
            || self.min.x >= width as f32
            || self.min.y >= height as f32
        {
            return (0, -1, 0, -1);
        }
        (
            clamp_x(self.min.x),
            clamp_x(self.max.x),
            clamp_y(self.min.y),
            clamp_y(self.max.y),
        )
    }
}

/// Every object's triangles, clipped and projected for the camera.
fn camera_triangles(view: &View, meshes: &[RasterMesh]) -> Vec<ScreenTriangle> {
    let mut triangles = Vec::new();
    let mut polygon = Vec::new();
    for (object_index, mesh) in meshes.iter().enumerate() {
        for (triangle_index, corners) in mesh.triangles.iter().enumerate() {
            let corners = corners.map(|i| mesh.positions_world[i as usize]);
            view.clip_triangle(corners, &mut polygon);
            for fan in 1..polygon.len().saturating_sub(1) {
                let fan_corners = [polygon[0], polygon[fan], polygon[fan + 1]];
                let film = fan_corners.map(|v| view.film(v.x, v.y, v.w));
                let Some((x0, y0, dl1, dl2)) = ScreenTriangle::edge_setup(film) else {
                    continue;
                };
                let xs = film.map(|f| f.0);
                let ys = film.map(|f| f.1);
                triangles.push(ScreenTriangle {
                    x0,
                    y0,
                    dl1,
                    dl2,
                    min: Vec2::new(xs[0].min(xs[1]).min(xs[2]), ys[0].min(ys[1]).min(ys[2])),
                    max: Vec2::new(xs[0].max(xs[1]).max(xs[2]), ys[0].max(ys[1]).max(ys[2])),
                    inverse_w: Vec3::from(fan_corners.map(|v| 1.0 / v.w)),
                    barycentric_over_w: fan_corners.map(|v| v.barycentric / v.w),
                    object: object_index as u32,
                    triangle: triangle_index as u32,
                });
            }
        }
    }
    triangles
}

// ---------------------------------------------------------------------------
// Shadow Z-buffers
// ---------------------------------------------------------------------------

/// One depth map: the distance along the view's forward axis to the nearest
/// surface, per texel (∞ where nothing was drawn).
struct DepthMap {
    view: View,
    depth: Vec<f32>,
    /// `min_levels[k]` holds the least depth over tiles of 2^(k+1) × 2^(k+1)
    /// texels (a min-depth pyramid, as hierarchical-Z keeps), so the
    /// blocker search can prove a whole region blocker-free with at most
    /// four reads instead of its taps.
    min_levels: Vec<MinLevel>,
    /// World size of one texel at unit depth (`texel_world_size`), computed
    /// once: its square root and two divisions were paid per light lookup.
    texel_per_unit_depth: f32,
}

/// One level of [`DepthMap::min_levels`].
struct MinLevel {
    side: usize,
    min_depth: Vec<f32>,
}

/// Coarsest min-pyramid tile, in texels: the widest blocker search
/// (2 · MAX_FILTER_RADIUS_TEXELS + 1 = 49 texels) fits in 2 × 2 such tiles.
const MAX_MIN_TILE_TEXELS: usize = 64;

/// The golden angle 2π (1 − 1/φ): successive taps of a Vogel spiral turn by
/// it, so any N of them spread evenly over the disc (Vogel 1979).
const GOLDEN_ANGLE: f32 = 2.399_963;

impl DepthMap {
    /// Renders every object into a map seen through `view`, sampling at
    /// texel centres.
    fn render(view: View, meshes: &[RasterMesh]) -> DepthMap {
        let resolution = view.width;
        let mut depth = vec![f32::INFINITY; (resolution * view.height) as usize];
        let mut polygon = Vec::new();
        for mesh in meshes {
            for corners in &mesh.triangles {
                let corners = corners.map(|i| mesh.positions_world[i as usize]);
                view.clip_triangle(corners, &mut polygon);
                for fan in 1..polygon.len().saturating_sub(1) {
                    let fan_corners = [polygon[0], polygon[fan], polygon[fan + 1]];
                    let film = fan_corners.map(|v| view.film(v.x, v.y, v.w));
                    let Some((x0, y0, dl1, dl2)) = ScreenTriangle::edge_setup(film) else {
                        continue;
                    };
                    // Linear in screen space: 1/w for a perspective view,
                    // the depth itself for an orthographic one.
                    let key = Vec3::from(
                        fan_corners.map(|v| if view.perspective { 1.0 / v.w } else { v.depth }),
                    );
                    let xs = film.map(|f| f.0);
                    let ys = film.map(|f| f.1);
                    let setup = ScreenTriangle {
                        x0,
                        y0,
                        dl1,
                        dl2,
                        min: Vec2::new(xs[0].min(xs[1]).min(xs[2]), ys[0].min(ys[1]).min(ys[2])),
                        max: Vec2::new(xs[0].max(xs[1]).max(xs[2]), ys[0].max(ys[1]).max(ys[2])),
                        inverse_w: Vec3::ZERO,
                        barycentric_over_w: [Vec3::ZERO; 3],
                        object: 0,
                        triangle: 0,
                    };
                    let (min_x, max_x, min_y, max_y) = setup.pixel_bounds(view.width, view.height);
                    for texel_y in min_y..=max_y {
                        let centre_y = texel_y as f32 + 0.5;
                        let Some((span_start, span_end)) =
                            setup.row_span(centre_y, centre_y, min_x, max_x)
                        else {
                            continue;
                        };
                        for texel_x in span_start as i32..=span_end as i32 {
                            let Some(weights) =
                                setup.screen_weights(texel_x as f32 + 0.5, texel_y as f32 + 0.5)
                            else {
                                continue;
                            };
                            let interpolated = key.dot(weights);
                            let distance = if view.perspective {
                                1.0 / interpolated
                            } else {
                                interpolated
                            };
                            let index = (texel_y as u32 * resolution + texel_x as u32) as usize;
                            if distance < depth[index] {
                                depth[index] = distance;
                            }
                        }
                    }
                }
            }
        }
        let min_levels = min_pyramid(&depth, resolution as usize, view.height as usize);
        let texel_per_unit_depth = 2.0 / view.right.length() / view.width as f32;
        DepthMap {
            view,
            depth,
            min_levels,
            texel_per_unit_depth,
        }
    }

    /// The least stored depth over the texels `[x0, x1] × [y0, y1]`
    /// (inclusive, clamped to the map), or a lower bound of it read from
    /// the coarsest pyramid level whose tiles cover the box in 2 × 2.
    fn min_depth_over(&self, x0: i64, x1: i64, y0: i64, y1: i64) -> f32 {
        let clamp_x = |x: i64| x.clamp(0, self.view.width as i64 - 1) as usize;
        let clamp_y = |y: i64| y.clamp(0, self.view.height as i64 - 1) as usize;
        let (x0, x1, y0, y1) = (clamp_x(x0), clamp_x(x1), clamp_y(y0), clamp_y(y1));
        let extent = (x1 - x0).max(y1 - y0) + 1;
        // Smallest tile side 2^(k+1) ≥ extent: the box then meets at most
        // two tiles per axis.
        let level = (extent.next_power_of_two().trailing_zeros() as usize)
            .saturating_sub(1)
            .min(self.min_levels.len() - 1);
        let min_level = &self.min_levels[level];
        let shift = level + 1;
        let mut least = f32::INFINITY;
        for tile_y in (y0 >> shift)..=(y1 >> shift) {
            for tile_x in (x0 >> shift)..=(x1 >> shift) {
                least = least.min(min_level.min_depth[tile_y * min_level.side + tile_x]);
            }
        }
        least
    }

    /// The map coordinates (texels, continuous) and depth of a world point;
    /// `None` behind a perspective view.
    fn project(&self, p: Vec3A) -> Option<(f32, f32, f32)> {
        let vertex = self.view.clip_vertex(p, Vec3::ZERO);
        if vertex.w <= 0.0 {
            return None;
        }
        let (x, y) = self.view.film(vertex.x, vertex.y, vertex.w);
        Some((x, y, vertex.depth))
    }

    /// The stored depth of the texel containing map point (x, y), clamped
    /// to the map. `x.max(0.0) as usize` is `floor` clamped at zero (NaN
    /// goes to 0 too) without the libm call `floor` is on baseline x86-64.
    #[inline]
    fn depth_at(&self, x: f32, y: f32) -> f32 {
        let texel_x = (x.max(0.0) as usize).min(self.view.width as usize - 1);
        let texel_y = (y.max(0.0) as usize).min(self.view.height as usize - 1);
        self.depth[texel_y * self.view.width as usize + texel_x]
    }

    /// World size of one texel at `depth`.
    fn texel_world_size(&self, depth: f32) -> f32 {
        let per_unit_depth = self.texel_per_unit_depth;
        if self.view.perspective {
            per_unit_depth * depth
        } else {
            per_unit_depth
        }
    }
}

/// `v.floor()` to the bit, without the libm call `floor` is on baseline
/// x86-64 (≈ 40 instructions a call, 42 M of a 1.7 G-instruction raster
/// profile): truncate, then step down when truncation rounded up (v < 0).
/// Values of magnitude 2^23 and above are already integers (and NaN and
/// the infinities are their own floor), so they are returned unchanged.
#[inline]
fn floor_exact(v: f32) -> f32 {
    if v.is_nan() || v.abs() >= 8_388_608.0 {
        return v;
    }
    let truncated = v as i32 as f32;
    if truncated > v {
        truncated - 1.0
    } else {
        truncated
    }
}

/// The min-depth pyramid of a `width` × `height` depth map: level k holds
/// the minimum over tiles of 2^(k+1) texels a side, up to
/// MAX_MIN_TILE_TEXELS. Partial tiles at the edges take the minimum of the
/// texels they have.
fn min_pyramid(depth: &[f32], width: usize, height: usize) -> Vec<MinLevel> {
    let mut levels: Vec<MinLevel> = Vec::new();
    let (mut source, mut source_width, mut source_height) = (depth.to_vec(), width, height);
    let mut tile = 2;
    while tile <= MAX_MIN_TILE_TEXELS {
        let side = source_width.div_ceil(2);
        let rows = source_height.div_ceil(2);
        let mut min_depth = Vec::with_capacity(side * rows);
        for tile_y in 0..rows {
            let row_a = &source[2 * tile_y * source_width..][..source_width];
            let row_b =
                &source[(2 * tile_y + 1).min(source_height - 1) * source_width..][..source_width];
            // Whole 2 × 2 tiles through chunks (no per-texel bounds checks:
            // this loop was 95 M instructions of a 1.6 G raster profile),
            // then the odd last column's 1 × 2 tile (x_a = x_b there, and
            // a.min(a) = a, so the value is the one the general formula gives).
            for (pair_a, pair_b) in row_a.chunks_exact(2).zip(row_b.chunks_exact(2)) {
                min_depth.push(pair_a[0].min(pair_a[1]).min(pair_b[0].min(pair_b[1])));
            }
            if source_width % 2 == 1 {
                min_depth.push(row_a[source_width - 1].min(row_b[source_width - 1]));
            }
        }
        source.clone_from(&min_depth);
        (source_width, source_height) = (side, rows);
        levels.push(MinLevel { side, min_depth });
        tile *= 2;
    }
    levels
}

/// A light's shadow Z-buffer.
enum ShadowMap {
    /// Six 90° faces (widened by the filter margin) around a point or the
    /// centre of a spherical light, in the order +x, −x, +y, −y, +z, −z.
    Cube(Vec<DepthMap>),
    Orthographic(DepthMap),
    /// Nothing can cast a shadow (a directional light over no finite object).
    Unshadowed,
}

impl ShadowMap {
    fn render(light: &Light, objects: &[SceneObject], meshes: &[RasterMesh]) -> ShadowMap {
        match *light {
            Light::Point { position, .. } => Self::cube(position, meshes),
            Light::Sphere { centre, .. } => Self::cube(centre, meshes),
            Light::Directional { direction, .. } => {
                let forward = direction.normalize_or(Vec3A::NEG_Y);
                let (right_unit, up_unit) = orthonormal_basis(forward);
                // The finite objects' world bounds in light space: their
                // shadows fall inside this box's footprint along the light.
                let mut low = Vec3A::splat(f32::INFINITY);
                let mut high = Vec3A::splat(f32::NEG_INFINITY);
                for (object, mesh) in objects.iter().zip(meshes) {
                    if object.shape.bounds().is_none() {
                        continue;
                    }
                    for &p in &mesh.positions_world {
                        let light_space =
                            Vec3A::new(p.dot(right_unit), p.dot(up_unit), p.dot(forward));
                        low = low.min(light_space);
                        high = high.max(light_space);
                    }
                }
                if !low.is_finite() || !high.is_finite() {
                    return ShadowMap::Unshadowed;
                }
                let centre = (low + high) * 0.5;
                let half_extent = ((high.x - low.x).max(high.y - low.y) * 0.5).max(1e-3)
                    * (1.0 + 2.0 * (MAX_FILTER_RADIUS_TEXELS + 2.0) / SHADOW_MAP_RESOLUTION as f32);
                let view = View {
                    origin: right_unit * centre.x + up_unit * centre.y + forward * low.z,
                    forward,
                    right: right_unit / half_extent,
                    up: up_unit / half_extent,
                    perspective: false,
                    near: f32::NEG_INFINITY,
                    width: SHADOW_MAP_RESOLUTION,
                    height: SHADOW_MAP_RESOLUTION,
                };
                ShadowMap::Orthographic(DepthMap::render(view, meshes))
            }
        }
    }

    fn cube(centre: Vec3A, meshes: &[RasterMesh]) -> ShadowMap {
        // Widen each face so a filter kernel near its edge stays on it.
        let half_tangent =
            1.0 + 2.0 * (MAX_FILTER_RADIUS_TEXELS + 2.0) / SHADOW_MAP_RESOLUTION as f32;
        let faces = [
            (Vec3A::X, Vec3A::NEG_Z, Vec3A::Y),
            (Vec3A::NEG_X, Vec3A::Z, Vec3A::Y),
            (Vec3A::Y, Vec3A::X, Vec3A::NEG_Z),
            (Vec3A::NEG_Y, Vec3A::X, Vec3A::Z),
            (Vec3A::Z, Vec3A::X, Vec3A::Y),
            (Vec3A::NEG_Z, Vec3A::NEG_X, Vec3A::Y),
        ];
        // The six faces are independent: render them in parallel (the
        // shadow pass is otherwise serial per light).
        use rayon::prelude::*;
        let maps = faces
            .par_iter()
            .map(|&(forward, right, up)| {
                let view = View {
                    origin: centre,
                    forward,
                    right: right / half_tangent,
                    up: up / half_tangent,
                    perspective: true,
                    near: SHADOW_NEAR,
                    width: SHADOW_MAP_RESOLUTION,
                    height: SHADOW_MAP_RESOLUTION,
                };
                DepthMap::render(view, meshes)
            })
            .collect();
        ShadowMap::Cube(maps)
    }

    /// The fraction of `light` that reaches world point `p` (geometric
    /// normal `ng`, facing the viewer), by percentage-closer filtering:
    /// the *comparisons* with the stored depths are averaged over a filter
    /// region, never the depths themselves (Reeves et al. 1987). The region
    /// is sampled at jittered points, as Reeves did, `taps` of them per
    /// camera sample so a pixel's samples together cover it densely.
    ///
    /// A spherical light's region is its penumbra, estimated the PCSS way
    /// (Fernando 2005): the mean depth d_b of the blockers found in a search
    /// region gives a penumbra width R (d_r − d_b) / d_b at the receiver
    /// (similar triangles between the light of radius R, the blocker and
    /// the receiver at depth d_r).
    ///
    /// Depth bias: a tap at texel offset (Δx, Δy) is compared with the
    /// receiver *plane's* depth there (d_r + ∂d/∂x Δx + ∂d/∂y Δy, the
    /// receiver-plane depth bias of Isidoro 2006, so a tilted receiver does
    /// not shadow itself across a wide kernel) minus DEPTH_BIAS_TEXELS
    /// texels' world size.
    fn visibility(
        &self,
        light: &Light,
        p: Vec3A,
        ng: Vec3A,
        samples_per_pixel: u32,
        filter_rng: impl FnOnce() -> SampleRng,
    ) -> f32 {
        let map = match self {
            ShadowMap::Unshadowed => return 1.0,
            ShadowMap::Orthographic(map) => map,
            ShadowMap::Cube(faces) => {
                let (Light::Point {
                    position: centre, ..
                }
                | Light::Sphere { centre, .. }) = *light
                else {
                    return 1.0;
                };
                let relative = p - centre;
                let axis = relative.abs().max_position();
                &faces[axis * 2 + usize::from(relative[axis] < 0.0)]
            }
        };
        let Some((x, y, depth)) = map.project(p) else {
            return 1.0;
        };
        // The orthographic map covers the finite objects' footprint along
        // the light; a point outside it has no finite occluder between it
        // and the light. Without this test its taps read the clamped edge
        // texels, where the ground plane's own depth shadowed the whole far
        // ground from the directional light (29 levels darker than the
        // tracer across meshes.toml's horizon band).
        let inside_map =
            x >= 0.0 && y >= 0.0 && x < map.view.width as f32 && y < map.view.height as f32;
        if !map.view.perspective && !inside_map {
            return 1.0;
        }
        let texel = map.texel_world_size(depth);
        // The receiver plane's depth gradient in texels, from two tangent steps.
        let (tangent, bitangent) = orthonormal_basis(ng);
        let step = texel.max(1e-6);
        let gradient = match (
            map.project(p + tangent * step),
            map.project(p + bitangent * step),
        ) {
            (Some((xa, ya, da)), Some((xb, yb, db))) => {
                let (ax, ay, ad) = (xa - x, ya - y, da - depth);
                let (bx, by, bd) = (xb - x, yb - y, db - depth);
                let determinant = ax * by - ay * bx;
                if determinant.abs() > 1e-12 {
                    let gradient = Vec2::new(
                        (ad * by - bd * ay) / determinant,
                        (bd * ax - ad * bx) / determinant,
                    );
                    // Grazing receivers: clamp the slope to 8 texels of depth per texel.
                    gradient.clamp_length_max(8.0 * texel)
                } else {
                    Vec2::ZERO
                }
            }
            _ => Vec2::ZERO,
        };
        let bias = DEPTH_BIAS_TEXELS * texel;
        let receiver_at = |offset: Vec2| depth + gradient.dot(offset) - bias;

        let Light::Sphere {
            radius: light_radius,
            ..
        } = *light
        else {
            // A point or directional light has a hard shadow: filter the
            // comparisons of the four texels around (x, y) with bilinear
            // weights (the 2 × 2 PCF of graphics hardware), each texel's
            // receiver depth taken at its own centre. Deterministic, so
            // hard shadow edges carry no tap noise.
            let (base_x, base_y) = (floor_exact(x - 0.5), floor_exact(y - 0.5));
            let (fraction_x, fraction_y) = (x - 0.5 - base_x, y - 0.5 - base_y);
            let mut lit = 0.0;
            for (corner_y, weight_y) in [(0.0, 1.0 - fraction_y), (1.0, fraction_y)] {
                for (corner_x, weight_x) in [(0.0, 1.0 - fraction_x), (1.0, fraction_x)] {
                    let centre = Vec2::new(base_x + corner_x + 0.5, base_y + corner_y + 0.5);
                    let offset = centre - Vec2::new(x, y);
                    if map.depth_at(centre.x, centre.y) >= receiver_at(offset) {
                        lit += weight_x * weight_y;
                    }
                }
            }
            return lit;
        };

        // Blocker search: a blocker at depth d occludes part of the light
        // for taps up to R (d_r − d) / d away (world size at the receiver);
        // searching R covers blockers from halfway to the light down to the
        // receiver.
        let search_texels = (light_radius / texel).clamp(1.0, MAX_FILTER_RADIUS_TEXELS);
        // Early out: no stored depth in the search square is nearer than
        // the receiver plane's nearest point over it, so no tap can find a
        // blocker (the answer the taps would give, with ≤ 4 pyramid reads).
        // The 1e-5 relative slack covers the rounding of the per-tap sums.
        let deepest_receiver = depth + (gradient.x.abs() + gradient.y.abs()) * search_texels - bias;
        let least_stored = map.min_depth_over(
            floor_exact(x - search_texels) as i64,
            floor_exact(x + search_texels) as i64,
            floor_exact(y - search_texels) as i64,
            floor_exact(y + search_texels) as i64,
        );
        if least_stored >= deepest_receiver + deepest_receiver.abs() * 1e-5 {
            return 1.0;
        }
        // A spherical light: PCSS (Fernando 2005) with Reeves' comparisons
        // at the taps of a Vogel spiral (stratified in area over the disc),
        // rotated and radially jittered per camera sample so a pixel's
        // samples together cover the disc densely. About 64 taps per pixel
        // in all, at least 4 per camera sample.
        // The spiral is drawn only past the early out: its random rotation
        // and jitter come from this lookup's own stream, so skipping them
        // for an unshadowed receiver changes no other value.
        let taps = (64 / samples_per_pixel.max(1)).clamp(4, 16);
        let mut rng = filter_rng();
        let rotation_angle = std::f32::consts::TAU * rng.next_f32();
        let radial_jitter = rng.next_f32();
        let (sin_start, cos_start) = rotation_angle.sin_cos();
        let (sin_step, cos_step) = GOLDEN_ANGLE.sin_cos();
        let spiral = |radius: f32| {
            let mut direction = Vec2::new(cos_start, sin_start);
            (0..taps).map(move |tap| {
                let offset =
                    direction * (radius * ((tap as f32 + radial_jitter) / taps as f32).sqrt());
                direction = Vec2::new(
                    direction.x * cos_step - direction.y * sin_step,
                    direction.x * sin_step + direction.y * cos_step,
                );
                offset
            })
        };

        let mut blocker_sum = 0.0;
        let mut blocker_count = 0;
        for offset in spiral(search_texels) {
            let stored = map.depth_at(x + offset.x, y + offset.y);
            if stored < receiver_at(offset) {
                blocker_sum += stored;
                blocker_count += 1;
            }
        }
        if blocker_count == 0 {
            return 1.0;
        }
        let blocker_depth = blocker_sum / blocker_count as f32;
        let penumbra_world = light_radius * (depth - blocker_depth) / blocker_depth.max(1e-6);
        let radius = (penumbra_world / texel).clamp(1.0, MAX_FILTER_RADIUS_TEXELS);
        let lit = spiral(radius)
            .filter(|&offset| map.depth_at(x + offset.x, y + offset.y) >= receiver_at(offset))
            .count();
        lit as f32 / taps as f32
    }
}

// ---------------------------------------------------------------------------
// Which lights need a shadow Z-buffer
// ---------------------------------------------------------------------------

/// Where an object lies in the world, as far as shadows go: a bounding
/// sphere, and for flat shapes (plane, disc) their plane. The infinite
/// plane has no sphere.
struct ShadowExtent {
    sphere: Option<(Vec3A, f32)>,
    /// A point of the plane and its unit normal.
    flat: Option<(Vec3A, Vec3A)>,
}

impl ShadowExtent {
    fn of(object: &SceneObject) -> ShadowExtent {
        let flat_plane = || {
            let point = object.world_from_object.transform_point3a(Vec3A::ZERO);
            let normal = (object.normal_from_object * Vec3A::Y).normalize_or_zero();
            (point, normal)
        };
        let flat = match object.shape {
            Shape::Plane | Shape::Disc { .. } => Some(flat_plane()),
            _ => None,
        };
        let sphere = object.shape.bounds().map(|(low, high)| {
            // The box's eight corners in the world: their centre is the
            // box centre's image, and the farthest corner bounds the shape.
            let centre = object
                .world_from_object
                .transform_point3a((low + high) * 0.5);
            let radius = (0..8)
                .map(|corner| {
                    let pick = |bit: usize, axis: usize| {
                        if corner & bit == 0 {
                            low[axis]
                        } else {
                            high[axis]
                        }
                    };
                    let corner = Vec3A::new(pick(1, 0), pick(2, 1), pick(4, 2));
                    object
                        .world_from_object
                        .transform_point3a(corner)
                        .distance(centre)
                })
                .fold(0.0f32, f32::max);
            // Float slack, so a touching caster counts as touching.
            (centre, radius * (1.0 + 1e-4) + 1e-5)
        });
        ShadowExtent { sphere, flat }
    }
}

/// Signed heights above the plane (`point`, `normal`) that `light` occupies
/// (a sphere light spans its radius), or `None` for a directional light.
fn light_heights(light: &Light, point: Vec3A, normal: Vec3A) -> Option<(f32, f32)> {
    let (centre, radius) = match *light {
        Light::Point { position, .. } => (position, 0.0),
        Light::Sphere { centre, radius, .. } => (centre, radius),
        Light::Directional { .. } => return None,
    };
    let height = (centre - point).dot(normal);
    Some((height - radius, height + radius))
}

/// Whether `caster` (a different object) may block `light` from some point
/// of `receiver`. Conservative: `true` unless the geometry proves otherwise.
fn may_shadow(light: &Light, caster: &ShadowExtent, receiver: &ShadowExtent) -> bool {
    match (caster.sphere, receiver.sphere, receiver.flat) {
        // A bounded caster and a bounded receiver: the blocking segments run
        // from the receiver's sphere to the light (a ball of the light's
        // radius, or a direction at infinity); their union lies in a capsule
        // around the centres' segment (or a half-infinite cylinder along the
        // light), which the caster's sphere must reach.
        (Some((caster_centre, caster_radius)), Some((receiver_centre, receiver_radius)), _) => {
            match *light {
                Light::Directional { direction, .. } => {
                    let towards_light = -direction.normalize_or_zero();
                    let along = (caster_centre - receiver_centre)
                        .dot(towards_light)
                        .max(0.0);
                    let nearest = receiver_centre + towards_light * along;
                    nearest.distance(caster_centre) <= caster_radius + receiver_radius
                }
                Light::Point { position, .. } => {
                    distance_to_segment(caster_centre, receiver_centre, position)
                        <= caster_radius + receiver_radius
                }
                Light::Sphere { centre, radius, .. } => {
                    distance_to_segment(caster_centre, receiver_centre, centre)
                        <= caster_radius + receiver_radius.max(radius)
                }
            }
        }
        // A bounded caster over an infinite plane: the blocking segments
        // run from the plane (height 0) up to the light's heights, so the
        // caster's height interval must meet that range.
        (Some((caster_centre, caster_radius)), None, Some((point, normal))) => {
            let height = (caster_centre - point).dot(normal);
            let (low, high) = (height - caster_radius, height + caster_radius);
            match light_heights(light, point, normal) {
                Some((light_low, light_high)) => {
                    low <= light_high.max(0.0) && high >= light_low.min(0.0)
                }
                None => {
                    let Light::Directional { direction, .. } = *light else {
                        return true;
                    };
                    let light_side = -direction.dot(normal);
                    if light_side > 0.0 {
                        high >= 0.0
                    } else if light_side < 0.0 {
                        low <= 0.0
                    } else {
                        true
                    }
                }
            }
        }
        // An infinite plane as caster: it blocks only points on the other
        // side of it from the light.
        (None, Some((receiver_centre, receiver_radius)), _) => {
            let Some((point, normal)) = caster.flat else {
                return true;
            };
            let height = (receiver_centre - point).dot(normal);
            let (low, high) = (height - receiver_radius, height + receiver_radius);
            let light_side = match light_heights(light, point, normal) {
                Some((light_low, _)) if light_low > 0.0 => 1.0,
                Some((_, light_high)) if light_high < 0.0 => -1.0,
                Some(_) => return true,
                None => match *light {
                    Light::Directional { direction, .. } => -direction.dot(normal),
                    _ => return true,
                },
            };
            !(light_side > 0.0 && low > 0.0 || light_side < 0.0 && high < 0.0)
        }
        // Two infinite planes, or anything unforeseen.
        _ => true,
    }
}

fn distance_to_segment(point: Vec3A, start: Vec3A, end: Vec3A) -> f32 {
    let segment = end - start;
    let length_squared = segment.length_squared();
    let t = if length_squared > 0.0 {
        ((point - start).dot(segment) / length_squared).clamp(0.0, 1.0)
    } else {
        0.0
    };
    point.distance(start + segment * t)
}

/// Whether a shadow Z-buffer of `light` can change the image: `false` only
/// when no object in view that the light can reach could be shadowed from
/// it by any object, itself included (Watt §9.3.4's shadow maps, skipped
/// when there is nothing to shadow). Conservative by construction:
///
/// * a receiver is an object whose bounding sphere meets the camera's view
///   cone (the infinite plane always does), except a flat, unbumped one
///   seen from the side away from the light (its samples face the camera,
///   so the light never reaches them);
/// * a receiver can shadow itself unless it is flat (plane, disc): even a
///   convex solid can, where a silhouette sample's normal is flipped to
///   face the camera;
/// * another object can shadow it unless [`may_shadow`]'s bounds prove that
///   it lies outside every segment from the receiver to the light.
///
/// A skipped light's lookups return exactly 1 (no tap taken); the taps of
/// the other lights are unchanged, each light having its own stream.
pub(crate) fn shadow_map_needed(light: &Light, scene: &Scene, aspect: f32) -> bool {
    let extents: Vec<ShadowExtent> = scene.objects.iter().map(ShadowExtent::of).collect();
    let camera = &scene.camera;
    let eye: Vec3A = camera.look_from.into();
    let forward = (Vec3A::from(camera.look_at) - eye).normalize_or_zero();
    // Half the view's diagonal angle: the cone around `forward` that holds
    // the whole frustum.
    let half_tan = (camera.vertical_fov_degrees.to_radians() * 0.5).tan();
    let half_diagonal = (half_tan * (1.0 + aspect * aspect).sqrt()).atan();
    let in_view = |extent: &ShadowExtent| -> bool {
        let Some((centre, radius)) = extent.sphere else {
            return true;
        };
        let to_centre = centre - eye;
        let distance = to_centre.length();
        if distance <= radius || forward == Vec3A::ZERO {
            return true;
        }
        let angle = (to_centre.dot(forward) / distance).clamp(-1.0, 1.0).acos();
        angle - (radius / distance).min(1.0).asin() <= half_diagonal
    };
    for (receiver_index, (receiver, extent)) in scene.objects.iter().zip(&extents).enumerate() {
        if !in_view(extent) {
            continue;
        }
        let material = scene.materials.get(receiver.material_index);
        let bumped = material.is_some_and(|material| {
            material.texture.is_some()
                && material.bindings.bump.is_some()
                && material.bump.scale != 0.0
        });
        if let Some((point, normal)) = extent.flat
            && !bumped
        {
            let eye_height = (eye - point).dot(normal);
            let light_away = match light_heights(light, point, normal) {
                Some((low, high)) => {
                    eye_height > 0.0 && high < 0.0 || eye_height < 0.0 && low > 0.0
                }
                None => match *light {
                    Light::Directional { direction, .. } => {
                        let light_side = -direction.dot(normal);
                        eye_height * light_side < 0.0
                    }
                    _ => false,
                },
            };
            if light_away {
                continue;
            }
        }
        // Only a flat receiver cannot shadow itself. A convex solid could
        // not either if its normals always faced out, but a shading normal
        // faces the incident ray: at a tessellated silhouette the camera
        // can reach the analytic surface from behind, the flipped normal
        // faces the light through the body, and the map rightly shadows it.
        let can_shadow_itself = !matches!(receiver.shape, Shape::Plane | Shape::Disc { .. });
        if can_shadow_itself {
            return true;
        }
        for (caster_index, caster) in extents.iter().enumerate() {
            if caster_index != receiver_index && may_shadow(light, caster, extent) {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::floor_exact;

    /// `floor_exact` must agree with libm's `floor` to the bit (the raster
    /// images are unchanged by it only then): integers, halves, values just
    /// below and above integers of either sign, the 2^23 boundary, the
    /// infinities and NaN, and a sweep of film-sized coordinates.
    #[test]
    fn floor_exact_matches_std_floor_to_the_bit() {
        let mut values = vec![
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            0.999_999_94,
            -0.999_999_94,
            1.000_000_1,
            -1.000_000_1,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
            -8_388_608.0,
            1.0e20,
            -1.0e20,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
        ];
        for step in -40_000..40_000 {
            values.push(step as f32 * 0.037_5 + 0.001);
        }
        for v in values {
            let expected = v.floor();
            let got = floor_exact(v);
            // -0.0 and 0.0 are one value for every use here (a texel index,
            // a float base subtracted from a coordinate), so compare by value
            // for zeros and by bits otherwise.
            if expected == 0.0 {
                assert_eq!(got, 0.0, "floor_exact({v}) = {got}");
            } else {
                assert_eq!(got.to_bits(), expected.to_bits(), "floor_exact({v})");
            }
        }
        assert!(floor_exact(f32::NAN).is_nan());
    }
}
