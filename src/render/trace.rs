//! The Whitted ray tracer (Watt §10.3.1) and the `render_scene` entry point.
//!
//! The image is cut into bands of rows, rendered in parallel (rayon). Inside
//! a band the tracer works a *wavefront* at a time: all camera samples of
//! the band are intersected, the hits grouped by material and shaded in
//! batches of `SHADING_BATCH_SIZE` (one texture call per batch, so a
//! batched VM runs each instruction across the whole batch), and the
//! reflected, refracted and see-through rays they spawn form the next
//! wavefront, until none are left or the depth limit is reached.
//!
//! Samples are splatted through the reconstruction filter into per-band
//! accumulators that reach one row beyond the band; the bands are summed
//! in band order afterwards, so the bytes never depend on the thread count.

use super::film::{
    Filter, Image, ImageSettingsError, SampleRng, mix64, stratified_offset, validate_image_settings,
};
use super::geometry::camera::{Camera, RayDifferential};
use super::geometry::light::{Light, LightSample};
use super::geometry::shape::{LocalSurface, ObjectHit, Ray, SceneObject, ShapePart};
use super::reflection::fresnel_dielectric;
use super::scene::description::Scene;
use super::scene::material::Material;
use super::shading::{
    SHADING_BATCH_SIZE, ShadingBatch, ShadingSample, TextureOutputs, footprint_of_differentials,
};
use super::texturing::bump::{BumpScratch, BumpStats, bump_batch_normals};
use super::texturing::environment::differential_cone;
use glam::{Vec2, Vec3, Vec3A, Vec4};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Rows per parallel work item. Four rows of 512 pixels at 16 spp is a
/// 32 k-ray wavefront: big enough for full texture batches per material,
/// small enough that 2 threads get 128 items to balance.
pub(crate) const BAND_ROWS: u32 = 4;

/// Paths whose remaining weight is below this are not continued (the
/// adaptive depth control of Hall & Greenberg 1983).
const MIN_PATH_WEIGHT: f32 = 1e-3;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RenderMode {
    #[default]
    Trace,
    Raster,
}

/// Overrides of the scene's own settings, and how to run.
#[derive(Clone, Default)]
pub struct RenderOptions {
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub samples_per_pixel: Option<u32>,
    pub max_depth: Option<u32>,
    pub mode: RenderMode,
    /// Worker threads; `None` uses rayon's default (one per core).
    pub threads: Option<usize>,
    pub time: Option<f32>,
    /// Called with the number of image rows just finished, from any thread.
    pub progress: Option<Arc<dyn Fn(u32) + Send + Sync>>,
    /// Raster mode: render every light's shadow Z-buffer, even those
    /// `raster::shadow_map_needed` proves unnecessary (for testing that
    /// skipping them changes nothing).
    pub build_every_shadow_map: bool,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderStats {
    pub width: u32,
    pub height: u32,
    pub samples_per_pixel: u32,
    pub camera_samples: u64,
    /// Camera, reflected, refracted and see-through rays.
    pub rays: u64,
    pub shadow_rays: u64,
    pub texture_batches: u64,
    /// Samples whose radiance came out NaN or infinite; they were replaced
    /// by black and must be reported to the user.
    pub nan_samples: u64,
    pub infinite_samples: u64,
    /// The bump stage (Watt §8.4): batches bumped, extra FD evaluations,
    /// and AD requests that fell back to finite differences.
    pub bump: super::texturing::bump::BumpStats,
    /// Raster mode's shadow Z-buffers, built and skipped (zero when tracing).
    pub shadow_maps: super::stats::ShadowMapStats,
    pub elapsed: Duration,
}

impl RenderStats {
    pub fn samples_per_second(&self) -> f64 {
        self.camera_samples as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

#[derive(Clone, Debug)]
pub struct RenderOutput {
    pub image: Image,
    pub stats: RenderStats,
}

#[derive(Clone, Debug, PartialEq)]
pub enum RenderError {
    /// The image size or sample count is outside the film's limits.
    Settings(ImageSettingsError),
    ThreadPool(String),
}

impl std::fmt::Display for RenderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RenderError::Settings(error) => write!(f, "{error}"),
            RenderError::ThreadPool(message) => write!(f, "cannot start worker threads: {message}"),
        }
    }
}

impl std::error::Error for RenderError {}

/// The size and sample count a render will use, validated.
pub fn resolve_settings(
    scene: &Scene,
    options: &RenderOptions,
) -> Result<(u32, u32, u32), RenderError> {
    let width = options.width.unwrap_or(scene.settings.width);
    let height = options.height.unwrap_or(scene.settings.height);
    let spp = options
        .samples_per_pixel
        .unwrap_or(scene.settings.samples_per_pixel);
    validate_image_settings(width, height, spp).map_err(RenderError::Settings)?;
    Ok((width, height, spp))
}

/// Renders `scene` with `options`: the library entry point behind `texl render`.
pub fn render_scene(scene: &Scene, options: &RenderOptions) -> Result<RenderOutput, RenderError> {
    let (width, height, spp) = resolve_settings(scene, options)?;
    let start = Instant::now();
    let pool = {
        let mut builder = rayon::ThreadPoolBuilder::new();
        if let Some(threads) = options.threads {
            builder = builder.num_threads(threads.max(1));
        }
        builder
            .build()
            .map_err(|error| RenderError::ThreadPool(error.to_string()))?
    };
    let context = TraceContext {
        scene,
        camera: Camera::new(&scene.camera, width, height),
        width,
        height,
        samples_per_pixel: spp,
        differential_scale: 1.0 / (spp as f32).sqrt(),
        filter: scene.settings.filter,
        seed: scene.settings.seed,
        max_depth: options.max_depth.unwrap_or(scene.settings.max_depth),
        time: options.time.unwrap_or(scene.settings.time),
        build_every_shadow_map: options.build_every_shadow_map,
    };
    let (image, mut stats) = match options.mode {
        RenderMode::Trace => {
            let band_starts: Vec<u32> = (0..height).step_by(BAND_ROWS as usize).collect();
            let bands: Vec<BandResult> = pool.install(|| {
                use rayon::prelude::*;
                band_starts
                    .par_iter()
                    .map_init(
                        || BandWorkspace::new(scene),
                        |workspace, &first_row| {
                            let last_row = (first_row + BAND_ROWS).min(height);
                            let band = render_band(&context, workspace, first_row, last_row);
                            if let Some(progress) = &options.progress {
                                progress(last_row - first_row);
                            }
                            band
                        },
                    )
                    .collect()
            });
            resolve_film(&context, bands)
        }
        RenderMode::Raster => {
            pool.install(|| super::raster::render_raster(&context, options.progress.as_deref()))
        }
    };
    stats.width = width;
    stats.height = height;
    stats.samples_per_pixel = spp;
    stats.elapsed = start.elapsed();
    Ok(RenderOutput { image, stats })
}

/// Everything fixed for one render.
pub(crate) struct TraceContext<'a> {
    pub scene: &'a Scene,
    pub camera: Camera,
    pub width: u32,
    pub height: u32,
    pub samples_per_pixel: u32,
    pub differential_scale: f32,
    pub filter: Filter,
    pub seed: u64,
    pub max_depth: u32,
    pub time: f32,
    /// See [`RenderOptions::build_every_shadow_map`].
    pub build_every_shadow_map: bool,
}

/// One ray of a wavefront, and whose sample it adds to.
#[derive(Clone, Copy, Debug)]
struct PathRay {
    ray: Ray,
    differential: RayDifferential,
    /// The product of the kr / kt / (1 − opacity) factors along the path.
    weight: Vec3,
    /// Index of the camera sample within the band.
    sample_index: u32,
    depth: u32,
    /// Distinguishes the paths of one camera sample, for their random streams.
    path_key: u64,
}

/// A camera sample: where it lies on the film and what it has gathered.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CameraSample {
    pub film_x: f32,
    pub film_y: f32,
    pub radiance: Vec3,
}

pub(crate) struct BandResult {
    /// First image row the accumulators cover (may be -radius).
    first_row: i64,
    rows: u32,
    /// Per pixel (Σ w·r, Σ w·g, Σ w·b, Σ w): one SIMD multiply-add per
    /// target pixel; lane for lane the same f32 operations as separate
    /// colour and weight sums.
    weighted_sums: Vec<Vec4>,
    stats: RenderStats,
}

/// The differential geometry at a hit, in the forms shading needs.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Interaction {
    pub sample: ShadingSample,
    /// The change of the world normal along dP/dx and dP/dy (facing side).
    pub dndx: Vec3A,
    pub dndy: Vec3A,
    pub dpdx: Vec3A,
    pub dpdy: Vec3A,
    /// True when the ray arrived on the outside of the surface.
    pub front_face: bool,
    /// How far secondary rays start off the surface along `ng_world`: the
    /// f32 error bound of P ([`super::geometry::shape::SceneObject::ray_offset`]).
    pub ray_offset: f32,
}

impl Interaction {
    /// The origin of a secondary ray leaving P along `direction`: P moved
    /// by `ray_offset` along the geometric normal, to the side the ray goes
    /// (pbrt-v3 §3.9.5), so neither a bumped shading normal nor rounding
    /// lets it start on the wrong side and hit its own surface.
    pub fn spawn_origin(&self, direction: Vec3A) -> Vec3A {
        let ng: Vec3A = self.sample.ng_world.into();
        let p: Vec3A = self.sample.p_world.into();
        let offset = ng * self.ray_offset;
        if ng.dot(direction) < 0.0 {
            p - offset
        } else {
            p + offset
        }
    }
}

impl TraceContext<'_> {
    fn closest_hit(&self, ray: &Ray) -> Option<(usize, ObjectHit)> {
        let mut t_max = f32::INFINITY;
        let mut best = None;
        for (object_index, object) in self.scene.objects.iter().enumerate() {
            if let Some(hit) = object.intersect(ray, 0.0, t_max) {
                t_max = hit.t;
                best = Some((object_index, hit));
            }
        }
        best
    }

    fn occluded(&self, ray: &Ray, t_max: f32) -> bool {
        self.scene
            .objects
            .iter()
            .any(|object| object.occludes(ray, 0.0, t_max))
    }
}

/// Where a shading sample's footprint comes from.
#[derive(Clone, Copy, Debug)]
pub(crate) enum FootprintSource<'a> {
    /// The tracer: differential rays meet the tangent plane at P
    /// (pbrt-v3 §10.1.1).
    RayDifferential(&'a RayDifferential),
    /// The rasterizer: differences across a 2×2 pixel quad, already scaled
    /// to one sample spacing. P in object space, uv as the surface maps it.
    ScreenDerivatives {
        dpdx_object: Vec3A,
        dpdy_object: Vec3A,
        duvdx: Vec2,
        duvdy: Vec2,
    },
    /// No footprint (zero filter width).
    Unknown,
}

/// Builds the shading sample for a hit: P in both spaces, facing normals,
/// dP/du, dP/dv, and the footprint from the ray differentials (the
/// differential rays meet the tangent plane at P; pbrt-v3 §10.1.1).
pub(crate) fn interaction_at(
    context: &TraceContext,
    ray: &Ray,
    differential: Option<&RayDifferential>,
    object_index: usize,
    hit: &ObjectHit,
) -> Interaction {
    let local = context.scene.objects[object_index].surface_at(hit);
    let footprint = match differential {
        Some(differential) => FootprintSource::RayDifferential(differential),
        None => FootprintSource::Unknown,
    };
    interaction_from_surface(
        context,
        object_index,
        hit.part,
        hit.mesh_hit.as_ref(),
        &local,
        ray.direction,
        footprint,
    )
}

/// A shading sample and what the tracer's secondary rays also need of its
/// frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SurfaceSample {
    pub sample: ShadingSample,
    /// World-space change of P to the neighbouring sample in x and y.
    pub dpdx: Vec3A,
    pub dpdy: Vec3A,
    /// True when the ray arrived on the outside of the surface.
    pub front_face: bool,
}

/// The shading sample of a known surface point, shared by both integrators
/// so that a texture sees the same P, N, I, uv and footprint whichever one
/// found the point. `incident` need not be unit length.
#[inline(always)]
pub(crate) fn shading_sample_from_surface(
    context: &TraceContext,
    object_index: usize,
    local: &LocalSurface,
    incident: Vec3A,
    footprint: FootprintSource,
) -> SurfaceSample {
    let object = &context.scene.objects[object_index];
    let p_world = object.world_from_object.transform_point3a(local.p);
    let outward_normal = (object.normal_from_object * local.ng).normalize_or(Vec3A::Y);
    let front_face = outward_normal.dot(incident) < 0.0;
    let facing_sign = if front_face { 1.0 } else { -1.0 };
    let ng_world = outward_normal * facing_sign;
    let n_world = (object.normal_from_object * local.ns).normalize_or(outward_normal) * facing_sign;
    let n_object = local.ns.normalize_or(Vec3A::Y) * facing_sign;
    let dpdu = object.world_from_object.matrix3 * local.dpdu;
    let dpdv = object.world_from_object.matrix3 * local.dpdv;

    let (dpdx, dpdy, dpdx_object, dpdy_object, duvdx, duvdy) = match footprint {
        FootprintSource::RayDifferential(differential) => {
            let offset_on_plane = |origin: Vec3A, direction: Vec3A| -> Vec3A {
                let denominator = ng_world.dot(direction);
                if denominator.abs() < 1e-8 {
                    return Vec3A::ZERO;
                }
                let t = ng_world.dot(p_world - origin) / denominator;
                let offset = origin + direction * t - p_world;
                if offset.is_finite() {
                    offset
                } else {
                    Vec3A::ZERO
                }
            };
            let dpdx = offset_on_plane(differential.x_origin, differential.x_direction);
            let dpdy = offset_on_plane(differential.y_origin, differential.y_direction);
            (
                dpdx,
                dpdy,
                object.object_from_world.matrix3 * dpdx,
                object.object_from_world.matrix3 * dpdy,
                uv_differential(dpdu, dpdv, ng_world, dpdx),
                uv_differential(dpdu, dpdv, ng_world, dpdy),
            )
        }
        FootprintSource::ScreenDerivatives {
            dpdx_object,
            dpdy_object,
            duvdx,
            duvdy,
        } => (
            object.world_from_object.matrix3 * dpdx_object,
            object.world_from_object.matrix3 * dpdy_object,
            dpdx_object,
            dpdy_object,
            duvdx,
            duvdy,
        ),
        FootprintSource::Unknown => (
            Vec3A::ZERO,
            Vec3A::ZERO,
            Vec3A::ZERO,
            Vec3A::ZERO,
            Vec2::ZERO,
            Vec2::ZERO,
        ),
    };
    SurfaceSample {
        sample: ShadingSample {
            p_object: local.p.into(),
            p_world: p_world.into(),
            n_world: n_world.into(),
            n_object: n_object.into(),
            ng_world: ng_world.into(),
            incident: incident.normalize_or_zero().into(),
            uv: local.uv,
            dpdu: dpdu.into(),
            dpdv: dpdv.into(),
            dpdx_object: dpdx_object.into(),
            dpdy_object: dpdy_object.into(),
            duvdx,
            duvdy,
            time: context.time,
            footprint: footprint_of_differentials(dpdx_object, dpdy_object),
            centroid_object: object.centroid_object.into(),
            object_index: object_index as u32,
        },
        dpdx,
        dpdy,
        front_face,
    }
}

/// The tracer's interaction at a known surface point: the shared shading
/// sample ([`shading_sample_from_surface`]) and what secondary rays need
/// besides (dN/dx, dN/dy, the spawn offset).
pub(crate) fn interaction_from_surface(
    context: &TraceContext,
    object_index: usize,
    part: ShapePart,
    mesh_hit: Option<&super::geometry::mesh::MeshHit>,
    local: &LocalSurface,
    incident: Vec3A,
    footprint: FootprintSource,
) -> Interaction {
    let object = &context.scene.objects[object_index];
    let SurfaceSample {
        sample,
        dpdx,
        dpdy,
        front_face,
    } = shading_sample_from_surface(context, object_index, local, incident, footprint);
    let facing_sign = if front_face { 1.0 } else { -1.0 };
    // dN/dx, dN/dy for the reflected and refracted differentials: the
    // shape's analytic derivative, or on a smooth mesh the derivative of
    // its interpolated vertex normals over the hit triangle.
    let normal_differential = |dp_object: Vec3A| -> Vec3A {
        match (&object.shape, mesh_hit) {
            (super::geometry::shape::Shape::Mesh(mesh_shape), Some(hit)) => mesh_shape
                .mesh
                .shading_normal_differential(hit, dp_object.into())
                .into(),
            _ => object.shape.normal_differential(local.p, part, dp_object),
        }
    };
    let to_world_normal = |dn_object: Vec3A| (object.normal_from_object * dn_object) * facing_sign;
    let dndx = to_world_normal(normal_differential(sample.dpdx_object.into()));
    let dndy = to_world_normal(normal_differential(sample.dpdy_object.into()));
    Interaction {
        sample,
        dndx,
        dndy,
        dpdx,
        dpdy,
        front_face,
        ray_offset: object.ray_offset(local.p, sample.ng_world.into()),
    }
}

/// Solves dP = dpdu du + dpdv dv for (du, dv) in the two coordinates where
/// the normal is smallest (pbrt-v3 §10.1.1, least squares made well-posed).
fn uv_differential(dpdu: Vec3A, dpdv: Vec3A, n: Vec3A, dp: Vec3A) -> Vec2 {
    let abs_n = n.abs();
    let (axis_0, axis_1) = if abs_n.x > abs_n.y && abs_n.x > abs_n.z {
        (1, 2)
    } else if abs_n.y > abs_n.z {
        (0, 2)
    } else {
        (0, 1)
    };
    let (a00, a01, a10, a11) = (dpdu[axis_0], dpdv[axis_0], dpdu[axis_1], dpdv[axis_1]);
    let determinant = a00 * a11 - a01 * a10;
    if determinant.abs() < 1e-12 {
        return Vec2::ZERO;
    }
    let (b0, b1) = (dp[axis_0], dp[axis_1]);
    let du = (a11 * b0 - a01 * b1) / determinant;
    let dv = (a00 * b1 - a10 * b0) / determinant;
    let result = Vec2::new(du, dv);
    if result.is_finite() {
        result
    } else {
        Vec2::ZERO
    }
}

/// The material inputs of one lane after texture modulation.
pub(crate) struct ShadedInputs {
    pub coefficients: super::reflection::SurfaceCoefficients,
    pub opacity: f32,
}

pub(crate) fn modulated_inputs(
    material: &Material,
    outputs: Option<&TextureOutputs>,
    lane: usize,
) -> ShadedInputs {
    let mut coefficients = material.coefficients;
    let mut opacity = material.opacity;
    if let Some(outputs) = outputs {
        let bindings = &material.bindings;
        if let Some(channel) = bindings.diffuse {
            coefficients.diffuse *= outputs.color_at(channel, lane);
        }
        if let Some(channel) = bindings.specular {
            coefficients.specular *= outputs.color_at(channel, lane);
        }
        if let Some(channel) = bindings.roughness {
            coefficients.roughness *= outputs.float_at(channel, lane);
        }
        if let Some(channel) = bindings.opacity {
            opacity *= outputs.float_at(channel, lane);
        }
    }
    ShadedInputs {
        coefficients,
        opacity: opacity.clamp(0.0, 1.0),
    }
}

/// Direct light at a shading point: ambient plus every light sample,
/// through the material's reflection model, times its visibility.
/// `light_visibility(light_index, sample)` says how much of the sample
/// reaches P, in [0, 1]: a shadow ray in the tracer, a filtered shadow
/// Z-buffer lookup in the rasterizer.
///
/// An area light's `samples` are per *pixel*: each of the pixel's camera
/// samples takes ceil(samples / spp) of them, from its own strata, so 16
/// spp with a 16-sample light costs one shadow ray per hit, not sixteen.
#[allow(clippy::too_many_arguments)]
pub(crate) fn direct_lighting(
    context: &TraceContext,
    material: &Material,
    inputs: &ShadedInputs,
    p: Vec3A,
    n: Vec3A,
    to_viewer: Vec3A,
    sample_in_pixel: u32,
    rng: &mut SampleRng,
    light_visibility: &mut dyn FnMut(usize, &LightSample) -> f32,
) -> Vec3 {
    let mut radiance = context.scene.settings.ambient * inputs.coefficients.diffuse;
    for (light_index, light) in context.scene.lights.iter().enumerate() {
        let strata = light.sample_count();
        let samples_here = strata.div_ceil(context.samples_per_pixel).max(1);
        let sample_weight = 1.0 / samples_here as f32;
        for sample_index in 0..samples_here {
            let (u1, u2) = match light {
                Light::Sphere { .. } => (rng.next_f32(), rng.next_f32()),
                _ => (0.0, 0.0),
            };
            let stratum = (sample_in_pixel * samples_here + sample_index) % strata;
            let light_sample = light.sample(p, stratum, strata, u1, u2);
            if n.dot(light_sample.direction) <= 0.0 {
                continue;
            }
            let reflected =
                material
                    .model
                    .evaluate(&inputs.coefficients, n, to_viewer, light_sample.direction);
            if reflected == Vec3::ZERO {
                continue;
            }
            let visibility = light_visibility(light_index, &light_sample);
            if visibility > 0.0 {
                radiance += reflected * light_sample.radiance * (sample_weight * visibility);
            }
        }
    }
    radiance
}

/// The tracer's visibility: one shadow ray from just off P, on the side
/// of the surface the light is (see [`Interaction::spawn_origin`]).
fn shadow_ray_visibility<'a>(
    context: &'a TraceContext,
    interaction: &'a Interaction,
    shadow_rays: &'a mut u64,
) -> impl FnMut(usize, &LightSample) -> f32 + 'a {
    move |_light_index, light_sample| {
        *shadow_rays += 1;
        // Start on the side the shading normal faces (it decided the light
        // is visible, n·l > 0), even where the geometric normal disagrees
        // (a bumped or interpolated normal near the terminator).
        let n: Vec3A = interaction.sample.n_world.into();
        let shadow_ray = Ray::new(interaction.spawn_origin(n), light_sample.direction);
        // Stop just short of the light: a few ulps of the distance, not a
        // fixed fraction (1e-4 of a 5000-unit shadow ray is half a unit,
        // enough to end it before an occluder wrapped around the light).
        let shadow_distance = if light_sample.distance.is_finite() {
            light_sample.distance * (1.0 - 8.0 * f32::EPSILON) - interaction.ray_offset
        } else {
            f32::INFINITY
        };
        if context.occluded(&shadow_ray, shadow_distance) {
            0.0
        } else {
            1.0
        }
    }
}

fn reflect(direction: Vec3A, n: Vec3A) -> Vec3A {
    direction - n * (2.0 * direction.dot(n))
}

/// The mirror ray and its differentials (pbrt-v3 §10.1.3).
fn reflected_path(
    interaction: &Interaction,
    ray: &Ray,
    differential: &RayDifferential,
) -> (Ray, RayDifferential) {
    let n: Vec3A = interaction.sample.n_world.into();
    let p: Vec3A = interaction.sample.p_world.into();
    let direction = reflect(ray.direction, n);
    let wo = -ray.direction;
    let offset_differential = |aux_direction: Vec3A, dndx: Vec3A| -> Vec3A {
        let dwo = -(aux_direction - ray.direction);
        let d_dn = dwo.dot(n) + wo.dot(dndx);
        (direction - dwo + (dndx * wo.dot(n) + n * d_dn) * 2.0).normalize_or(direction)
    };
    (
        Ray::new(interaction.spawn_origin(direction), direction),
        RayDifferential {
            x_origin: p + interaction.dpdx,
            x_direction: offset_differential(differential.x_direction, interaction.dndx),
            y_origin: p + interaction.dpdy,
            y_direction: offset_differential(differential.y_direction, interaction.dndy),
        },
    )
}

/// The refracted ray for relative index `eta` = n_incident / n_transmitted,
/// or `None` under total internal reflection (Snell; pbrt-v3 §10.1.3 for
/// the differentials).
fn refracted_path(
    interaction: &Interaction,
    ray: &Ray,
    differential: &RayDifferential,
    eta: f32,
) -> Option<(Ray, RayDifferential)> {
    let n: Vec3A = interaction.sample.n_world.into();
    let p: Vec3A = interaction.sample.p_world.into();
    let wo = -ray.direction;
    let cos_incident = wo.dot(n);
    let sin_transmitted_squared = eta * eta * (1.0 - cos_incident * cos_incident).max(0.0);
    if sin_transmitted_squared >= 1.0 {
        return None;
    }
    let cos_transmitted = (1.0 - sin_transmitted_squared).sqrt();
    let direction = (ray.direction * eta + n * (eta * cos_incident - cos_transmitted)).normalize();
    let mu = eta * cos_incident - cos_transmitted;
    let offset_differential = |aux_direction: Vec3A, dndx: Vec3A| -> Vec3A {
        let dwo = -(aux_direction - ray.direction);
        let d_dn = dwo.dot(n) + wo.dot(dndx);
        let dmu = (eta - (eta * eta * cos_incident) / cos_transmitted) * d_dn;
        (direction - dwo * eta + dndx * mu + n * dmu).normalize_or(direction)
    };
    Some((
        Ray::new(interaction.spawn_origin(direction), direction),
        RayDifferential {
            x_origin: p + interaction.dpdx,
            x_direction: offset_differential(differential.x_direction, interaction.dndx),
            y_origin: p + interaction.dpdy,
            y_direction: offset_differential(differential.y_direction, interaction.dndy),
        },
    ))
}

/// The buffers one band needs, kept by a worker thread from band to band
/// (rayon's `map_init`), so rendering a band allocates nothing once the
/// first band has sized them: the wavefronts of a 4-row band at 16 spp
/// are megabytes, and allocating them per band cost page faults and
/// allocator traffic on every band.
pub(crate) struct BandWorkspace {
    samples: Vec<CameraSample>,
    wavefront: Vec<PathRay>,
    next_wavefront: Vec<PathRay>,
    /// The wavefront's hits in ray order: (ray index, object index, hit).
    hits: Vec<(u32, u32, ObjectHit)>,
    /// Indices into `hits`, one list per material, in ray order: a stable
    /// grouping by material (a counting sort), without moving the hits.
    hits_by_material: Vec<Vec<u32>>,
    batch: ShadingBatch,
    interactions: Vec<Interaction>,
    outputs_per_material: Vec<Option<TextureOutputs>>,
    bump_scratch: super::texturing::bump::BumpScratch,
    bumped_normals: Vec<Vec3>,
}

impl BandWorkspace {
    pub(crate) fn new(scene: &Scene) -> Self {
        Self {
            samples: Vec::new(),
            wavefront: Vec::new(),
            next_wavefront: Vec::new(),
            hits: Vec::new(),
            hits_by_material: vec![Vec::new(); scene.materials.len()],
            batch: ShadingBatch::with_capacity(SHADING_BATCH_SIZE),
            interactions: Vec::with_capacity(SHADING_BATCH_SIZE),
            outputs_per_material: texture_outputs_per_material(scene),
            bump_scratch: super::texturing::bump::BumpScratch::default(),
            bumped_normals: Vec::with_capacity(SHADING_BATCH_SIZE),
        }
    }
}

/// Runs `material`'s texture (if it has one) over `batch` into its
/// per-material output buffer, counting the batch; the outputs the shading
/// loops read, or `None` for an untextured material. Both integrators'
/// shading loops call it.
pub(crate) fn evaluate_material_texture<'a>(
    material: &Material,
    batch: &ShadingBatch,
    outputs: &'a mut Option<TextureOutputs>,
    stats: &mut RenderStats,
) -> Option<&'a TextureOutputs> {
    match (&material.texture, outputs) {
        (Some(texture), Some(outputs)) => {
            outputs.resize(batch.len());
            texture.evaluate(batch, outputs);
            stats.texture_batches += 1;
            Some(&*outputs)
        }
        _ => None,
    }
}

/// One batch's output buffers per material (`None` for an untextured
/// one), for a band workspace of either integrator.
pub(crate) fn texture_outputs_per_material(scene: &Scene) -> Vec<Option<TextureOutputs>> {
    scene
        .materials
        .iter()
        .map(|material| {
            material
                .texture
                .as_ref()
                .map(|texture| TextureOutputs::new(texture.outputs(), SHADING_BATCH_SIZE))
        })
        .collect()
}

/// The bump stage for one material's batch, or `None` when the material
/// has no bump: the normals to shade with.
#[allow(clippy::too_many_arguments)]
pub fn bump_material_batch(
    objects: &[SceneObject],
    material: &Material,
    batch: &ShadingBatch,
    outputs: Option<&TextureOutputs>,
    scratch: &mut BumpScratch,
    normals: &mut Vec<Vec3>,
    stats: &mut BumpStats,
) -> bool {
    let (Some(channel), Some(texture), Some(outputs)) =
        (material.bindings.bump, material.texture.as_ref(), outputs)
    else {
        return false;
    };
    bump_batch_normals(
        objects,
        &material.bump,
        channel,
        texture.as_ref(),
        batch,
        outputs,
        scratch,
        normals,
        stats,
    );
    true
}

/// What an escaped ray sees: the environment, or the scene's background.
pub(crate) fn escaped_radiance(scene: &Scene, ray: &Ray, differential: &RayDifferential) -> Vec3 {
    match &scene.environment {
        Some(environment) => {
            environment.radiance(ray.direction.into(), differential_cone(ray, differential))
        }
        None => scene.settings.background,
    }
}

/// Fills `samples` with the band's camera samples, pixel-major then
/// sample-minor (the order both integrators and the splat rely on).
pub(crate) fn band_camera_samples(
    context: &TraceContext,
    first_row: u32,
    last_row: u32,
    samples: &mut Vec<CameraSample>,
) {
    let width = context.width;
    let spp = context.samples_per_pixel;
    samples.clear();
    samples.reserve(((last_row - first_row) * width * spp) as usize);
    for pixel_y in first_row..last_row {
        for pixel_x in 0..width {
            for sample_in_pixel in 0..spp {
                let (offset_x, offset_y) =
                    stratified_offset((context.seed, pixel_x, pixel_y), sample_in_pixel, spp);
                samples.push(CameraSample {
                    film_x: pixel_x as f32 + offset_x,
                    film_y: pixel_y as f32 + offset_y,
                    radiance: Vec3::ZERO,
                });
            }
        }
    }
}

fn render_band(
    context: &TraceContext,
    workspace: &mut BandWorkspace,
    first_row: u32,
    last_row: u32,
) -> BandResult {
    let mut stats = RenderStats::default();
    let BandWorkspace {
        samples,
        wavefront,
        next_wavefront,
        hits,
        hits_by_material,
        batch,
        interactions,
        outputs_per_material,
        bump_scratch,
        bumped_normals,
    } = workspace;

    band_camera_samples(context, first_row, last_row, samples);
    wavefront.clear();
    wavefront.extend(samples.iter().enumerate().map(|(sample_index, sample)| {
        let (ray, differential) =
            context
                .camera
                .generate_ray(sample.film_x, sample.film_y, context.differential_scale);
        PathRay {
            ray,
            differential,
            weight: Vec3::ONE,
            sample_index: sample_index as u32,
            depth: 0,
            path_key: 1,
        }
    }));
    stats.camera_samples = samples.len() as u64;

    let scene = context.scene;
    while !wavefront.is_empty() {
        stats.rays += wavefront.len() as u64;
        hits.clear();
        for list in hits_by_material.iter_mut() {
            list.clear();
        }
        for (ray_index, path) in wavefront.iter().enumerate() {
            match context.closest_hit(&path.ray) {
                Some((object_index, hit)) => {
                    hits_by_material[scene.objects[object_index].material_index]
                        .push(hits.len() as u32);
                    hits.push((ray_index as u32, object_index as u32, hit));
                }
                None => {
                    samples[path.sample_index as usize].radiance +=
                        path.weight * escaped_radiance(scene, &path.ray, &path.differential);
                }
            }
        }

        // Materials in index order, each material's hits in ray order:
        // the order a stable sort by material gives, so the result is
        // deterministic.
        for (material_index, group) in hits_by_material.iter().enumerate() {
            let material = &scene.materials[material_index];
            for chunk in group.chunks(SHADING_BATCH_SIZE) {
                batch.clear();
                interactions.clear();
                for &hit_index in chunk {
                    let (ray_index, object_index, hit) = &hits[hit_index as usize];
                    let path = &wavefront[*ray_index as usize];
                    let interaction = interaction_at(
                        context,
                        &path.ray,
                        Some(&path.differential),
                        *object_index as usize,
                        hit,
                    );
                    batch.push(&interaction.sample);
                    interactions.push(interaction);
                }
                let outputs = evaluate_material_texture(
                    material,
                    batch,
                    &mut outputs_per_material[material_index],
                    &mut stats,
                );
                // Bump (Watt §8.4): perturb the shading normals before lighting.
                if bump_material_batch(
                    &scene.objects,
                    material,
                    batch,
                    outputs,
                    bump_scratch,
                    bumped_normals,
                    &mut stats.bump,
                ) {
                    for (interaction, &normal) in interactions.iter_mut().zip(bumped_normals.iter())
                    {
                        interaction.sample.n_world = normal;
                    }
                }
                for (lane, &hit_index) in chunk.iter().enumerate() {
                    let path = &wavefront[hits[hit_index as usize].0 as usize];
                    shade_lane(
                        context,
                        material,
                        outputs,
                        lane,
                        path,
                        &interactions[lane],
                        samples,
                        next_wavefront,
                        &mut stats,
                    );
                }
            }
        }
        std::mem::swap(wavefront, next_wavefront);
        next_wavefront.clear();
    }

    splat_band(context, first_row, last_row, samples, stats)
}

#[allow(clippy::too_many_arguments)]
fn shade_lane(
    context: &TraceContext,
    material: &Material,
    outputs: Option<&TextureOutputs>,
    lane: usize,
    path: &PathRay,
    interaction: &Interaction,
    samples: &mut [CameraSample],
    next_wavefront: &mut Vec<PathRay>,
    stats: &mut RenderStats,
) {
    let inputs = modulated_inputs(material, outputs, lane);
    let p: Vec3A = interaction.sample.p_world.into();
    let n: Vec3A = interaction.sample.n_world.into();
    let samples_per_pixel = context.samples_per_pixel;
    let sample_index = path.sample_index;
    let pixel_index = sample_index / samples_per_pixel;
    let mut rng = SampleRng::new(
        context.seed ^ path.path_key,
        pixel_index,
        path.depth,
        sample_index % samples_per_pixel,
        1,
    );
    let local = direct_lighting(
        context,
        material,
        &inputs,
        p,
        n,
        -path.ray.direction,
        sample_index % samples_per_pixel,
        &mut rng,
        &mut shadow_ray_visibility(context, interaction, &mut stats.shadow_rays),
    );
    let environment_light = context
        .scene
        .environment
        .as_ref()
        .map_or(Vec3::ZERO, |env| {
            env.prefiltered_lighting(
                inputs.coefficients.diffuse,
                inputs.coefficients.specular,
                n.into(),
                (-path.ray.direction).into(),
            )
        });
    samples[sample_index as usize].radiance +=
        path.weight * inputs.opacity * (local + environment_light);

    if path.depth >= context.max_depth {
        return;
    }
    let mut spawn = |ray: Ray, differential: RayDifferential, weight: Vec3, kind: u64| {
        if weight.max_element() >= MIN_PATH_WEIGHT {
            next_wavefront.push(PathRay {
                ray,
                differential,
                weight,
                sample_index,
                depth: path.depth + 1,
                path_key: mix64(path.path_key.wrapping_mul(4) + kind),
            });
        }
    };
    // See-through part of a partly opaque surface: continue unchanged.
    if inputs.opacity < 1.0 {
        let through = Ray::new(
            interaction.spawn_origin(path.ray.direction),
            path.ray.direction,
        );
        spawn(
            through,
            path.differential,
            path.weight * (1.0 - inputs.opacity),
            1,
        );
    }
    let opaque_weight = path.weight * inputs.opacity;
    // Whitted: I = local + kr R + kt T, with Fresnel dividing a
    // transmissive surface's kt between its reflection and refraction.
    let mut reflection_weight = material.mirror;
    if material.transmission != Vec3::ZERO {
        let (eta, relative_ior) = if interaction.front_face {
            (1.0 / material.ior, material.ior)
        } else {
            (material.ior, 1.0 / material.ior)
        };
        let cos_incident = (-path.ray.direction).dot(n);
        let reflectance = fresnel_dielectric(cos_incident, relative_ior);
        reflection_weight += material.transmission * reflectance;
        if let Some((ray, differential)) =
            refracted_path(interaction, &path.ray, &path.differential, eta)
        {
            spawn(
                ray,
                differential,
                opaque_weight * material.transmission * (1.0 - reflectance),
                2,
            );
        }
    }
    if reflection_weight != Vec3::ZERO {
        let (ray, differential) = reflected_path(interaction, &path.ray, &path.differential);
        spawn(ray, differential, opaque_weight * reflection_weight, 3);
    }
}

/// `x.floor() as i64` without the libm call for the film's non-negative
/// coordinates: truncation is the floor there (baseline x86-64 has no
/// SSE4.1 `roundss`, so `floor` is a function call per sample).
#[inline]
fn floor_to_i64(x: f32) -> i64 {
    if x >= 0.0 { x as i64 } else { x.floor() as i64 }
}

/// Widest filter footprint, in pixels per axis, `splat_band` handles.
const MAX_SPLAT_DIAMETER: usize = 7;

pub(crate) fn splat_band(
    context: &TraceContext,
    first_row: u32,
    last_row: u32,
    samples: &mut [CameraSample],
    mut stats: RenderStats,
) -> BandResult {
    let width = context.width as i64;
    let radius = context.filter.pixel_radius() as i64;
    let accumulator_first_row = first_row as i64 - radius;
    let accumulator_rows = (last_row - first_row) + 2 * radius as u32;
    let mut weighted_sums = vec![Vec4::ZERO; (accumulator_rows as i64 * width) as usize];
    let diameter = (2 * radius + 1) as usize;
    assert!(diameter <= MAX_SPLAT_DIAMETER, "filter radius {radius}");
    let filter = context.filter;
    for sample in samples.iter_mut() {
        // Never let a NaN or ∞ reach the film silently: count, then drop to black.
        if sample.radiance.is_nan() {
            stats.nan_samples += 1;
            sample.radiance = Vec3::ZERO;
        } else if !sample.radiance.is_finite() {
            stats.infinite_samples += 1;
            sample.radiance = Vec3::ZERO;
        }
        let radiance_and_one = sample.radiance.extend(1.0);
        let pixel_x = floor_to_i64(sample.film_x);
        let pixel_y = floor_to_i64(sample.film_y);
        // Both filters are separable, w(dx, dy) = w_x(dx) w_y(dy): the
        // 2r + 1 factors of each axis are computed once per sample and
        // their products are exactly `Filter::weight`'s, so the film is
        // the same as with the 2D weight per target pixel. A zero factor
        // makes the product zero, which the 2D loop skipped too.
        let mut weights_x = [0.0f32; MAX_SPLAT_DIAMETER];
        let mut weights_y = [0.0f32; MAX_SPLAT_DIAMETER];
        for offset in 0..diameter {
            let delta = offset as i64 - radius;
            weights_x[offset] =
                filter.axis_weight(sample.film_x - ((pixel_x + delta) as f32 + 0.5));
            weights_y[offset] =
                filter.axis_weight(sample.film_y - ((pixel_y + delta) as f32 + 0.5));
        }
        // Columns clipped to the image (rows always fit the accumulator).
        let first_x = (pixel_x - radius).max(0);
        let last_x = (pixel_x + radius).min(width - 1);
        if first_x > last_x {
            continue;
        }
        let columns = (last_x - first_x + 1) as usize;
        let first_column_offset = (first_x - (pixel_x - radius)) as usize;
        let weights_x = &weights_x[first_column_offset..first_column_offset + columns];
        for (row_offset, &weight_y) in weights_y[..diameter].iter().enumerate() {
            if weight_y <= 0.0 {
                continue;
            }
            let target_y = pixel_y - radius + row_offset as i64;
            let row_start = ((target_y - accumulator_first_row) * width + first_x) as usize;
            let sum_row = &mut weighted_sums[row_start..row_start + columns];
            for (sum, &weight_x) in sum_row.iter_mut().zip(weights_x) {
                let weight = weight_x * weight_y;
                if weight <= 0.0 {
                    continue;
                }
                *sum += radiance_and_one * weight;
            }
        }
    }
    BandResult {
        first_row: accumulator_first_row,
        rows: accumulator_rows,
        weighted_sums,
        stats,
    }
}

/// Sums the bands in band order (fixed, whatever the thread count) and
/// normalises by the filter weights.
pub(crate) fn resolve_film(context: &TraceContext, bands: Vec<BandResult>) -> (Image, RenderStats) {
    let width = context.width as usize;
    let height = context.height as i64;
    let mut weighted_sums = vec![Vec4::ZERO; width * context.height as usize];
    let mut stats = RenderStats::default();
    for band in bands {
        for row in 0..band.rows as i64 {
            let image_row = band.first_row + row;
            if image_row < 0 || image_row >= height {
                continue;
            }
            let source = row as usize * width;
            let target = image_row as usize * width;
            for x in 0..width {
                weighted_sums[target + x] += band.weighted_sums[source + x];
            }
        }
        stats.camera_samples += band.stats.camera_samples;
        stats.rays += band.stats.rays;
        stats.shadow_rays += band.stats.shadow_rays;
        stats.texture_batches += band.stats.texture_batches;
        stats.nan_samples += band.stats.nan_samples;
        stats.infinite_samples += band.stats.infinite_samples;
        stats.bump.batches += band.stats.bump.batches;
        stats.bump.extra_evaluations += band.stats.bump.extra_evaluations;
        stats.bump.ad_fallback_batches += band.stats.bump.ad_fallback_batches;
    }
    let pixels = weighted_sums
        .iter()
        .map(|&sum| {
            let weight = sum.w;
            if weight > 0.0 {
                sum.truncate() / weight
            } else {
                Vec3::ZERO
            }
        })
        .collect();
    (
        Image {
            width: context.width,
            height: context.height,
            pixels,
        },
        stats,
    )
}
