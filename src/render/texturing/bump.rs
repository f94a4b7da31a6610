//! Bump perturbation in the renderer (Watt §8.4, after Blinn 1978): the
//! material's `bump` binding names a float output B of its texture, and
//! the shading normal of every lane of a batch is tilted by B's derivatives
//! before lighting.
//!
//! **Finite differences** (`bump_method = "fd"`, the default) go through the
//! ordinary [`SurfaceTexture`] interface: the whole batch is evaluated twice
//! more, once with every lane moved a step along its first tangent and once
//! along its second, so a batched VM still runs each instruction across the
//! batch. The step is pbrt's (`½(|∂u/∂x| + |∂u/∂y|)` from the ray
//! differentials, [`FALLBACK_BUMP_STEP`] when the footprint is zero).
//!
//! * Where the surface has a usable parametrization (`P_u × P_v` not
//!   degenerate) the tangents are P_u and P_v, uv moves with P, and Blinn's
//!   `N' = N + B_u (N × P_v) − B_v (N × P_u)` is applied
//!   ([`blinn_bump_normal`]).
//! * Elsewhere (a sphere's pole, a mesh without uv) B is treated as a solid
//!   height field: the differences are taken along an orthonormal tangent
//!   frame (t₁, t₂) of N, giving the tangent-plane part of ∇B, and
//!   `N' = N − s ∇B_tangent` ([`gradient_bump_normal`]).
//!
//! **Automatic differentiation** (`bump_method = "ad"`) asks the texture for
//! ∇B through [`SurfaceTexture::height_gradient`]; a texture that cannot
//! (every native one, and the VM until it carries dual numbers) answers
//! `false`, the batch falls back to finite differences, and the fallback is
//! counted in [`BumpStats::ad_fallback_batches`] so the user is told.
//!
//! The texture library's functions guarantee a unit, finite normal that is
//! never below the geometric surface, whatever B does (NaN, ∞, huge).

use crate::render::geometry::shape::SceneObject;
use crate::render::shading::{ShadingBatch, ShadingSample, SurfaceTexture, TextureOutputs};
use crate::texture::bump::FALLBACK_BUMP_STEP;
use crate::texture::{blinn_bump_normal, bump_finite_difference_step, gradient_bump_normal};
use glam::{Vec2, Vec3};

/// How a material's bump height is differentiated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BumpMethod {
    /// Two extra texture evaluations per batch at offset points.
    #[default]
    FiniteDifference,
    /// The texture's own ∇B ([`SurfaceTexture::height_gradient`]); falls
    /// back to finite differences when the texture cannot provide it.
    AutomaticDifferentiation,
}

/// A material's bump parameters (the output to use is in its bindings).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BumpSettings {
    /// Multiplies B (and so its derivatives); 0 disables the bump.
    pub scale: f32,
    pub method: BumpMethod,
}

impl Default for BumpSettings {
    fn default() -> Self {
        Self {
            scale: 1.0,
            method: BumpMethod::FiniteDifference,
        }
    }
}

/// What the bump stage did, summed into the render statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BumpStats {
    /// Batches whose normals were bumped.
    pub batches: u64,
    /// Extra texture evaluations (batches) spent on finite differences.
    pub extra_evaluations: u64,
    /// Batches that asked for AD but got finite differences because the
    /// texture has no gradient.
    pub ad_fallback_batches: u64,
}

/// Reusable buffers for [`bump_batch_normals`], so that a band allocates
/// them once.
#[derive(Default)]
pub struct BumpScratch {
    offset_u: ShadingBatch,
    offset_v: ShadingBatch,
    outputs_u: Option<TextureOutputs>,
    outputs_v: Option<TextureOutputs>,
    steps: Vec<(f32, f32)>,
    tangents: Vec<(Vec3, Vec3, bool)>,
    gradients: Vec<Vec3>,
}

/// The lane is parametric when `P_u × P_v` is not degenerate relative to
/// the lengths of P_u and P_v (a sphere's pole has P_u = 0).
fn parametrization_usable(dpdu: Vec3, dpdv: Vec3) -> bool {
    let cross = dpdu.cross(dpdv).length();
    let scale = dpdu.length() * dpdv.length();
    cross.is_finite() && scale.is_finite() && cross > 1e-6 * scale && cross > 0.0
}

/// The sign that turns the facing shading normal into the outward one:
/// `P_u × P_v` is outward (the `ShadingBatch` convention).
fn outward_sign(sample_normal: Vec3, dpdu: Vec3, dpdv: Vec3) -> f32 {
    if sample_normal.dot(dpdu.cross(dpdv)) < 0.0 {
        -1.0
    } else {
        1.0
    }
}

/// Moves one lane of `batch` by `offset_world` on the surface (and uv by
/// `offset_uv`) into `into`.
fn push_offset_lane(
    batch: &ShadingBatch,
    lane: usize,
    objects: &[SceneObject],
    offset_world: Vec3,
    offset_uv: Vec2,
    into: &mut ShadingBatch,
) {
    let object_from_world = objects
        .get(batch.object_index[lane] as usize)
        .map(|object| object.object_from_world.matrix3);
    let offset_object = object_from_world.map_or(offset_world, |m| m.mul_vec3(offset_world));
    into.push(&ShadingSample {
        p_object: batch.p_object[lane] + offset_object,
        p_world: batch.p_world[lane] + offset_world,
        n_world: batch.n_world[lane],
        n_object: batch.n_object[lane],
        ng_world: batch.ng_world[lane],
        incident: batch.incident[lane],
        uv: batch.uv[lane] + offset_uv,
        dpdu: batch.dpdu[lane],
        dpdv: batch.dpdv[lane],
        dpdx_object: batch.dpdx_object[lane],
        dpdy_object: batch.dpdy_object[lane],
        duvdx: batch.duvdx[lane],
        duvdy: batch.duvdy[lane],
        time: batch.time[lane],
        footprint: batch.footprint[lane],
        centroid_object: batch.centroid_object[lane],
        object_index: batch.object_index[lane],
    });
}

/// The world-space step along a unit tangent `t` from the footprint:
/// pbrt's `½(|dP/dx·t| + |dP/dy·t|)`, with the fallback for zero. The
/// object-space differentials are mapped to world space with the object's
/// transform.
fn solid_step(batch: &ShadingBatch, lane: usize, objects: &[SceneObject], t: Vec3) -> f32 {
    let Some(object) = objects.get(batch.object_index[lane] as usize) else {
        return FALLBACK_BUMP_STEP;
    };
    let to_world = |d: Vec3| -> Vec3 { object.world_from_object.matrix3.mul_vec3(d) };
    let dx = to_world(batch.dpdx_object[lane]).dot(t);
    let dy = to_world(batch.dpdy_object[lane]).dot(t);
    bump_finite_difference_step(dx, dy)
}

/// The bumped world shading normals (facing the incident ray, unit, never
/// below the geometric surface) for every lane of `batch`, written into
/// `normals`. `outputs` is the texture's evaluation at the batch itself;
/// `height_channel` is the bound float output B.
#[allow(clippy::too_many_arguments)]
pub fn bump_batch_normals(
    objects: &[SceneObject],
    settings: &BumpSettings,
    height_channel: usize,
    texture: &dyn SurfaceTexture,
    batch: &ShadingBatch,
    outputs: &TextureOutputs,
    scratch: &mut BumpScratch,
    normals: &mut Vec<Vec3>,
    stats: &mut BumpStats,
) {
    let lanes = batch.len();
    normals.clear();
    normals.extend_from_slice(&batch.n_world);
    if lanes == 0 || settings.scale == 0.0 {
        return;
    }
    stats.batches += 1;

    if settings.method == BumpMethod::AutomaticDifferentiation {
        scratch.gradients.clear();
        scratch.gradients.resize(lanes, Vec3::ZERO);
        if texture.height_gradient(height_channel, batch, &mut scratch.gradients) {
            for (lane, normal) in normals.iter_mut().enumerate() {
                // ∇B comes in object space (B is a function of P_object);
                // with P_object = M P_world, ∇_world B = Mᵀ ∇_object B.
                let gradient_world = objects.get(batch.object_index[lane] as usize).map_or(
                    scratch.gradients[lane],
                    |object| {
                        object
                            .object_from_world
                            .matrix3
                            .transpose()
                            .mul_vec3(scratch.gradients[lane])
                    },
                );
                *normal = bumped_from_gradient(batch, lane, gradient_world, settings.scale);
            }
            return;
        }
        stats.ad_fallback_batches += 1;
    }

    // Finite differences: build the two offset batches.
    scratch.offset_u.clear();
    scratch.offset_v.clear();
    // The offset points are measured from the batch's own origins.
    for offset_batch in [&mut scratch.offset_u, &mut scratch.offset_v] {
        offset_batch.p_world_origin = batch.p_world_origin;
        offset_batch.p_object_origin = batch.p_object_origin;
    }
    scratch.steps.clear();
    scratch.tangents.clear();
    for lane in 0..lanes {
        let (dpdu, dpdv) = (batch.dpdu[lane], batch.dpdv[lane]);
        if parametrization_usable(dpdu, dpdv) {
            // pbrt-v3 BumpMapping: du = ½(|∂u/∂x| + |∂u/∂y|), fallback 0.0005.
            let step_u = bump_finite_difference_step(batch.duvdx[lane].x, batch.duvdy[lane].x);
            let step_v = bump_finite_difference_step(batch.duvdx[lane].y, batch.duvdy[lane].y);
            push_offset_lane(
                batch,
                lane,
                objects,
                dpdu * step_u,
                Vec2::new(step_u, 0.0),
                &mut scratch.offset_u,
            );
            push_offset_lane(
                batch,
                lane,
                objects,
                dpdv * step_v,
                Vec2::new(0.0, step_v),
                &mut scratch.offset_v,
            );
            scratch.steps.push((step_u, step_v));
            scratch.tangents.push((dpdu, dpdv, true));
        } else {
            // Solid height field: an orthonormal frame of the outward normal,
            // t₁ × t₂ = N, so the tangent gradient is B_t1 t₁ + B_t2 t₂.
            let n = batch.n_world[lane].normalize_or(Vec3::Y);
            let t1 = n.any_orthonormal_vector();
            let t2 = n.cross(t1);
            let step_1 = solid_step(batch, lane, objects, t1);
            let step_2 = solid_step(batch, lane, objects, t2);
            push_offset_lane(
                batch,
                lane,
                objects,
                t1 * step_1,
                Vec2::ZERO,
                &mut scratch.offset_u,
            );
            push_offset_lane(
                batch,
                lane,
                objects,
                t2 * step_2,
                Vec2::ZERO,
                &mut scratch.offset_v,
            );
            scratch.steps.push((step_1, step_2));
            scratch.tangents.push((t1, t2, false));
        }
    }
    let descs = texture.outputs();
    let outputs_u = scratch
        .outputs_u
        .get_or_insert_with(|| TextureOutputs::new(descs, lanes));
    outputs_u.resize(lanes);
    texture.evaluate(&scratch.offset_u, outputs_u);
    let outputs_v = scratch
        .outputs_v
        .get_or_insert_with(|| TextureOutputs::new(descs, lanes));
    outputs_v.resize(lanes);
    texture.evaluate(&scratch.offset_v, outputs_v);
    stats.extra_evaluations += 2;

    for (lane, normal) in normals.iter_mut().enumerate() {
        let height = outputs.float_at(height_channel, lane);
        let (step_1, step_2) = scratch.steps[lane];
        // Forward differences: B_u ≈ (B(P + h P_u) − B(P)) / h.
        let derivative_1 = (outputs_u.float_at(height_channel, lane) - height) / step_1;
        let derivative_2 = (outputs_v.float_at(height_channel, lane) - height) / step_2;
        let (tangent_1, tangent_2, parametric) = scratch.tangents[lane];
        *normal = if parametric {
            let sign = outward_sign(batch.n_world[lane], tangent_1, tangent_2);
            // Blinn on the outward normal (P_u × P_v side), then back to
            // the facing side, so that a back face sees the same bumps.
            sign * blinn_bump_normal(
                sign * batch.n_world[lane],
                sign * batch.ng_world[lane],
                tangent_1,
                tangent_2,
                derivative_1,
                derivative_2,
                settings.scale,
            )
        } else {
            let gradient = derivative_1 * tangent_1 + derivative_2 * tangent_2;
            bumped_from_gradient(batch, lane, gradient, settings.scale)
        };
    }
}

/// `N' = N − s ∇B_tangent` on the outward side, returned facing the ray.
fn bumped_from_gradient(batch: &ShadingBatch, lane: usize, gradient: Vec3, scale: f32) -> Vec3 {
    let (dpdu, dpdv) = (batch.dpdu[lane], batch.dpdv[lane]);
    let sign = if parametrization_usable(dpdu, dpdv) {
        outward_sign(batch.n_world[lane], dpdu, dpdv)
    } else {
        1.0
    };
    sign * gradient_bump_normal(
        sign * batch.n_world[lane],
        sign * batch.ng_world[lane],
        gradient,
        scale,
    )
}
