//! The shading core both integrators share, so that a surface point looks
//! the same whichever one found it: `RenderContext` (everything fixed for
//! one render), `shading_sample_from_surface` (P, N, I, uv, dP/du, dP/dv
//! and the footprint of a surface point), texture evaluation per material
//! batch, the bump stage, texture modulation of the material inputs,
//! `direct_lighting` (with the integrator's own light visibility), and
//! what an escaped ray sees.

use super::options::{RenderError, RenderOptions, RenderStats, ShardSelection, resolve_settings};
use crate::render::film::{Filter, SampleRng, mix64};
use crate::render::geometry::camera::{Camera, RayDifferential};
use crate::render::geometry::light::{Light, LightSample};
use crate::render::geometry::shape::{LocalSurface, Ray, SceneObject};
use crate::render::reflection::SurfaceCoefficients;
use crate::render::scene::description::Scene;
use crate::render::scene::material::Material;
use crate::render::shading::{
    SHADING_BATCH_SIZE, ShadingBatch, ShadingSample, TextureOutputs, footprint_of_differentials,
};
use crate::render::texturing::bump::{BumpScratch, BumpStats, bump_batch_normals};
use crate::render::texturing::environment::differential_cone;
use glam::{DVec3, Vec2, Vec3, Vec3A};
use std::sync::atomic::{AtomicBool, Ordering};

/// Everything fixed for one render.
///
/// Geometry is in the render frame (`geometry::frame`): `objects`,
/// `lights` and `camera` are the scene's, rounded to f32 relative to the
/// exact world point `origin` near the camera, and every position the
/// integrators compute (rays, hits, shading points) is relative to it;
/// shading batches carry `origin` as their `p_world_origin`. Read the
/// scene's objects and lights through these, never `scene.objects`.
pub(crate) struct RenderContext<'a> {
    pub scene: &'a Scene,
    pub origin: DVec3,
    pub objects: Vec<SceneObject>,
    pub lights: Vec<Light>,
    pub camera: Camera,
    pub width: u32,
    pub height: u32,
    pub samples_per_pixel: u32,
    pub differential_scale: f32,
    pub filter: Filter,
    pub seed: u64,
    pub max_depth: u32,
    pub time: f32,
    /// Whether a light draws random numbers in [`direct_lighting`] (a
    /// sphere light): otherwise its `rng` is never read, and the tracer
    /// does not key one per hit.
    pub lights_draw_random: bool,
    /// See [`RenderOptions::build_every_shadow_map`].
    pub build_every_shadow_map: bool,
    /// See [`RenderOptions::cancel`].
    pub cancel: Option<&'a AtomicBool>,
    /// See [`RenderOptions::shard`].
    pub shard: Option<ShardSelection>,
    /// An adaptive pass (`integrate::adaptive`); `None` otherwise.
    pub adaptive: Option<AdaptivePass>,
}

/// What an adaptive pass changes (`band` and `integrate::adaptive` say how
/// it is used): which pixels sample, and where their light strata continue.
#[derive(Clone, Debug)]
pub(crate) struct AdaptivePass {
    /// The pixels, row-major, that get `samples_per_pixel` samples: sample
    /// k of a pixel goes to half-image k mod 2.
    pub active: Vec<bool>,
    /// Samples each half-image of a sampling pixel already has.
    pub half_samples_before: u32,
    /// The per-half sample count an area light's strata are spread over
    /// (as a fixed render's spp): each half of a pixel walks the strata
    /// from a keyed start, continuing from round to round.
    pub light_spread: u32,
    /// Keys each pixel's start stratum; the same in every pass of a render.
    pub strata_key: u64,
}

impl AdaptivePass {
    /// The light strata of sample `sample_in_pixel` of pixel (x, y) in this
    /// pass. The start is uniform over the strata, so however many samples
    /// a pixel ends with, every stratum is equally likely to be in its
    /// walk: the light is sampled without bias, one shadow ray per sample
    /// at the default spread.
    pub fn light_strata(&self, pixel_x: u32, pixel_y: u32, sample_in_pixel: u32) -> LightStrata {
        let half = sample_in_pixel % 2;
        let key =
            mix64(self.strata_key ^ ((pixel_y as u64) << 33 | (pixel_x as u64) << 1 | half as u64));
        LightStrata {
            index: (key as u32 & 0xffff) + self.half_samples_before + sample_in_pixel / 2,
            spread: Some(self.light_spread),
        }
    }
}

/// Which strata of an area light a camera sample takes: with `s` strata
/// it takes ceil(s / spread) of them, from `index` times that on. A bare
/// index is sample `index` of the pixel's spp (the fixed renders').
#[derive(Clone, Copy, Debug)]
pub(crate) struct LightStrata {
    pub index: u32,
    /// `None`: the render's samples per pixel.
    pub spread: Option<u32>,
}

impl From<u32> for LightStrata {
    fn from(index: u32) -> Self {
        LightStrata {
            index,
            spread: None,
        }
    }
}

impl<'a> RenderContext<'a> {
    /// The context of a render of `scene` as `options` ask (the settings
    /// validated): what `render_scene` and the pixel probe both use.
    pub(crate) fn new(
        scene: &'a Scene,
        options: &'a RenderOptions,
    ) -> Result<RenderContext<'a>, RenderError> {
        let (width, height, spp) = resolve_settings(scene, options)?;
        let origin = scene.camera.frame_origin();
        Ok(RenderContext {
            scene,
            origin,
            objects: scene
                .objects
                .iter()
                .map(|object| object.in_frame(origin))
                .collect(),
            lights: scene
                .lights
                .iter()
                .map(|light| light.in_frame(origin))
                .collect(),
            lights_draw_random: scene
                .lights
                .iter()
                .any(|light| matches!(light, Light::Sphere { .. })),
            camera: Camera::new(&scene.camera, origin, width, height),
            width,
            height,
            samples_per_pixel: spp,
            differential_scale: 1.0 / (spp as f32).sqrt(),
            filter: scene.settings.filter,
            seed: scene.settings.seed,
            max_depth: options.max_depth.unwrap_or(scene.settings.max_depth),
            time: options.time.unwrap_or(scene.settings.time),
            build_every_shadow_map: options.build_every_shadow_map,
            cancel: options.cancel.as_deref(),
            shard: options.shard,
            adaptive: None,
        })
    }

    /// Whether the caller has asked the render to stop; the integrators
    /// check it once per band, so a band in flight finishes.
    pub fn cancelled(&self) -> bool {
        self.cancel.is_some_and(|flag| flag.load(Ordering::Relaxed))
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
/// found the point. `incident` need not be unit length. Without
/// `texture_lanes` only what lighting and secondary rays read is filled
/// (P in both spaces, the facing normals, dP/dx, dP/dy and their object-space
/// forms when `footprint` gives them); the lanes only a texture reads
/// (N and I in object space, uv and its derivatives, dP/du, dP/dv, the
/// scalar footprint, the centroid) are left zero.
#[inline(always)]
pub(crate) fn shading_sample_from_surface(
    context: &RenderContext,
    object_index: usize,
    local: &LocalSurface,
    incident: Vec3A,
    footprint: FootprintSource,
    texture_lanes: bool,
) -> SurfaceSample {
    let object = &context.objects[object_index];
    let p_world = object.world_from_object.transform_point3a(local.p);
    let outward_normal = (object.normal_from_object * local.ng).normalize_or(Vec3A::Y);
    let front_face = outward_normal.dot(incident) < 0.0;
    let facing_sign = if front_face { 1.0 } else { -1.0 };
    let ng_world = outward_normal * facing_sign;
    // Most shapes shade with their geometric normal (the same bits): its
    // world form is the one just computed.
    let same_bits = |a: f32, b: f32| a.to_bits() == b.to_bits();
    let shading_is_geometric = same_bits(local.ns.x, local.ng.x)
        && same_bits(local.ns.y, local.ng.y)
        && same_bits(local.ns.z, local.ng.z);
    let n_world = if shading_is_geometric {
        ng_world
    } else {
        (object.normal_from_object * local.ns).normalize_or(outward_normal) * facing_sign
    };

    let (dpdx, dpdy, dpdx_object, dpdy_object) = match footprint {
        FootprintSource::RayDifferential(differential) => {
            let dpdx = offset_on_tangent_plane(
                p_world,
                ng_world,
                differential.x_origin,
                differential.x_direction,
            );
            let dpdy = offset_on_tangent_plane(
                p_world,
                ng_world,
                differential.y_origin,
                differential.y_direction,
            );
            (
                dpdx,
                dpdy,
                object.object_from_world.matrix3 * dpdx,
                object.object_from_world.matrix3 * dpdy,
            )
        }
        FootprintSource::ScreenDerivatives {
            dpdx_object,
            dpdy_object,
            ..
        } => (
            object.world_from_object.matrix3 * dpdx_object,
            object.world_from_object.matrix3 * dpdy_object,
            dpdx_object,
            dpdy_object,
        ),
        FootprintSource::Unknown => (Vec3A::ZERO, Vec3A::ZERO, Vec3A::ZERO, Vec3A::ZERO),
    };
    let sample = ShadingSample {
        p_object: local.p.into(),
        p_world: p_world.into(),
        n_world: n_world.into(),
        ng_world: ng_world.into(),
        dpdx_object: dpdx_object.into(),
        dpdy_object: dpdy_object.into(),
        time: context.time,
        object_index: object_index as u32,
        ..ShadingSample::default()
    };
    if !texture_lanes {
        return SurfaceSample {
            sample,
            dpdx,
            dpdy,
            front_face,
        };
    }

    let n_object = local.ns.normalize_or(Vec3A::Y) * facing_sign;
    let dpdu = object.world_from_object.matrix3 * local.dpdu;
    let dpdv = object.world_from_object.matrix3 * local.dpdv;
    let (duvdx, duvdy) = match footprint {
        FootprintSource::RayDifferential(_) => (
            uv_differential(dpdu, dpdv, ng_world, dpdx),
            uv_differential(dpdu, dpdv, ng_world, dpdy),
        ),
        FootprintSource::ScreenDerivatives { duvdx, duvdy, .. } => (duvdx, duvdy),
        FootprintSource::Unknown => (Vec2::ZERO, Vec2::ZERO),
    };
    SurfaceSample {
        sample: ShadingSample {
            n_object: n_object.into(),
            incident: incident.normalize_or_zero().into(),
            uv: local.uv,
            dpdu: dpdu.into(),
            dpdv: dpdv.into(),
            duvdx,
            duvdy,
            // No differentials: both are zero and so is their mean length.
            footprint: match footprint {
                FootprintSource::Unknown => 0.0,
                _ => footprint_of_differentials(dpdx_object, dpdy_object),
            },
            centroid_object: object.centroid_object.into(),
            ..sample
        },
        dpdx,
        dpdy,
        front_face,
    }
}

/// Where the differential ray (origin, direction) meets the tangent plane
/// at P (normal `ng`), as an offset from P; zero for a ray along the plane
/// (pbrt-v3 §10.1.1).
#[inline(always)]
fn offset_on_tangent_plane(p: Vec3A, ng: Vec3A, origin: Vec3A, direction: Vec3A) -> Vec3A {
    let denominator = ng.dot(direction);
    if denominator.abs() < 1e-8 {
        return Vec3A::ZERO;
    }
    let t = ng.dot(p - origin) / denominator;
    let offset = origin + direction * t - p;
    if offset.is_finite() {
        offset
    } else {
        Vec3A::ZERO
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
    pub coefficients: SurfaceCoefficients,
    pub opacity: f32,
}

#[inline]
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
/// Only such a light (it draws random numbers) reads `sample_in_pixel`
/// and `rng`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn direct_lighting(
    context: &RenderContext,
    material: &Material,
    inputs: &ShadedInputs,
    p: Vec3A,
    n: Vec3A,
    to_viewer: Vec3A,
    light_strata: impl Into<LightStrata>,
    rng: &mut SampleRng,
    mut light_visibility: impl FnMut(usize, &LightSample) -> f32,
) -> Vec3 {
    let light_strata = light_strata.into();
    let spread = light_strata.spread.unwrap_or(context.samples_per_pixel);
    let mut radiance = context.scene.settings.ambient * inputs.coefficients.diffuse;
    let mut add = |light_index: usize, light_sample: &LightSample, sample_weight: f32| {
        if n.dot(light_sample.direction) <= 0.0 {
            return;
        }
        let reflected =
            material
                .model
                .evaluate(&inputs.coefficients, n, to_viewer, light_sample.direction);
        if reflected == Vec3::ZERO {
            return;
        }
        let visibility = light_visibility(light_index, light_sample);
        if visibility > 0.0 {
            radiance += reflected * light_sample.radiance * (sample_weight * visibility);
        }
    };
    for (light_index, light) in context.lights.iter().enumerate() {
        // Keep `RenderContext::lights_draw_random` in step with this.
        if !matches!(light, Light::Sphere { .. }) {
            // A point or directional light: one sample, stratum 0 of 1,
            // no random numbers, weight 1 (what the loop below computes
            // for one stratum, without its divisions).
            add(light_index, &light.sample(p, 0, 1, 0.0, 0.0), 1.0);
            continue;
        }
        let strata = light.sample_count();
        let samples_here = strata.div_ceil(spread).max(1);
        let sample_weight = 1.0 / samples_here as f32;
        for sample_index in 0..samples_here {
            let (u1, u2) = (rng.next_f32(), rng.next_f32());
            let stratum = (light_strata.index * samples_here + sample_index) % strata;
            add(
                light_index,
                &light.sample(p, stratum, strata, u1, u2),
                sample_weight,
            );
        }
    }
    radiance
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
pub(crate) fn bump_material_batch(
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
