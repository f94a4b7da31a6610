//! Texture space (Watt §8.7): where a material's texture sees the surface.
//!
//! A solid texture T(x, y, z) is, by default, evaluated at the hit point in
//! the **object space** of the surface, so a marble vase carries its veins
//! when it moves or rotates. A material can instead ask for **world space**
//! (`space = "world"`), so that several objects sharing the material look
//! "carved from one block", and either space can be moved, turned and
//! scaled by a per-material **texture transform**
//! (`texture_transform = { scale = .., rotate = .., translate = .. }`):
//!
//! ```text
//! P_texture = texture_from_space · P_space          (space = object or world)
//! N_texture = normalize(texture_from_spaceᵀ⁻¹ · N_space)      (inverse transpose)
//! dP_texture/dx = linear(texture_from_space) · dP_space/dx    (likewise y)
//! footprint_texture = ½ (|dP_texture/dx| + |dP_texture/dy|)
//! ```
//!
//! This is done in ONE place, [`TextureSpace`]: a [`SurfaceTexture`] that
//! rewrites a batch's surface-space fields into texture space and delegates
//! to the texture it wraps. Everything that evaluates a material's texture
//! (both integrators, the bump stage's finite-difference offset batches)
//! therefore sees texture space without knowing about it.
//!
//! # Which fields change
//!
//! The fields the [`ShadingBatch`] documents as object space become texture
//! space: `p_object`, `n_object`, `dpdx_object`, `dpdy_object`,
//! `centroid_object` and `footprint`. Every world-space field (`p_world`,
//! `n_world`, `ng_world`, `incident`, `dpdu`, `dpdv`) and `uv` are passed
//! through untouched, so an image texture's two-part mapping placed with
//! `mapping.space = "world"` — which the reflected-ray O mapping needs,
//! because the view direction is carried in world space only — and the
//! environment lookups of escaped rays (always world space,
//! `texturing::environment`) are not affected by a material's texture space.
//!
//! A `.texl` script reads `P`, `N` and `footprint` from the texture-space
//! fields and `I` from `incident` (world space). With `space = "world"` and
//! no rotation in the texture transform, `P`, `N` and `I` are all world
//! space, so a script that reflects `I` about `N` gets a world-space mirror
//! direction; in object space `I` is still world space (as it was before
//! texture spaces existed).
//!
//! # Automatic differentiation
//!
//! [`SurfaceTexture::height_gradient`] is defined with respect to the
//! batch's `p_object`. The inner texture answers with respect to P_texture;
//! with `P_texture = M · P_object + t`, the chain rule gives
//! `∇_object B = Mᵀ ∇_texture B` (for world space `M = T · W`, the texture
//! transform after the object's `world_from_object`).

use crate::render::geometry::frame::relative_to;
use crate::render::geometry::shape::SceneObject;
use crate::render::shading::{
    OutputDesc, ShadingBatch, SurfaceTexture, TextureOutputs, footprint_of_differentials,
};
use glam::{Affine3A, DAffine3, DVec3, Mat3A, Vec3, Vec3A};
use std::sync::{Arc, Mutex};

/// The space a material's texture is evaluated in, before its texture
/// transform.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SurfaceSpace {
    /// The hit object's own space: the texture moves with the object.
    #[default]
    Object,
    /// The scene's space: objects sharing the material are cut from one
    /// block, and a moving object slides through its texture.
    World,
}

/// A material's texture space, as the scene file gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureSpaceSettings {
    pub space: SurfaceSpace,
    /// `P_texture = texture_from_space · P_space`.
    pub texture_from_space: Affine3A,
}

impl Default for TextureSpaceSettings {
    fn default() -> Self {
        Self {
            space: SurfaceSpace::Object,
            texture_from_space: Affine3A::IDENTITY,
        }
    }
}

impl TextureSpaceSettings {
    /// Object space with no transform: the texture sees the batch as the
    /// integrators built it, and no wrapper is needed.
    pub fn is_plain_object_space(&self) -> bool {
        self.space == SurfaceSpace::Object && self.texture_from_space == Affine3A::IDENTITY
    }
}

/// A texture evaluated in a texture space: rewrites the surface-space fields
/// of each batch (see the module documentation) and delegates to `inner`.
pub struct TextureSpace {
    inner: Arc<dyn SurfaceTexture>,
    space: SurfaceSpace,
    texture_from_space: Affine3A,
    /// Inverse transpose of `texture_from_space`'s linear part, for normals.
    normal_from_space: Mat3A,
    /// World space only: each scene object's `world_from_object`, indexed by
    /// the batch's `object_index`, to carry the object-space differentials
    /// and centroid into the world. An index past the end (a batch built by
    /// hand) is taken to be an object placed at the world's origin.
    world_from_object: Vec<Affine3A>,
    /// World space only: each object's exact placement
    /// (`SceneObject::world_placement`), for centroids in a frame away from
    /// the world origin.
    world_placement: Vec<DAffine3>,
    /// Re-used texture-space batches, one per concurrent caller, so that a
    /// batch allocates nothing once the pool is warm.
    scratch_batches: Mutex<Vec<ShadingBatch>>,
}

impl std::fmt::Debug for TextureSpace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TextureSpace")
            .field("space", &self.space)
            .field("texture_from_space", &self.texture_from_space)
            .finish_non_exhaustive()
    }
}

impl TextureSpace {
    /// `objects` are the scene's objects (their `world_from_object` is used
    /// for world space and ignored for object space).
    pub fn new(
        inner: Arc<dyn SurfaceTexture>,
        settings: TextureSpaceSettings,
        objects: &[SceneObject],
    ) -> Self {
        let linear = settings.texture_from_space.matrix3;
        let normal_from_space = if linear.determinant().abs() > 0.0 {
            linear.inverse().transpose()
        } else {
            // A singular transform is rejected by the scene loader; keep the
            // normal as it is rather than produce NaN.
            Mat3A::IDENTITY
        };
        let (world_from_object, world_placement) = match settings.space {
            SurfaceSpace::Object => (Vec::new(), Vec::new()),
            SurfaceSpace::World => objects
                .iter()
                .map(|object| (object.world_from_object, object.world_placement()))
                .unzip(),
        };
        Self {
            inner,
            space: settings.space,
            texture_from_space: settings.texture_from_space,
            normal_from_space,
            world_from_object,
            world_placement,
            scratch_batches: Mutex::new(Vec::new()),
        }
    }

    /// The texture this one delegates to.
    pub fn inner(&self) -> &Arc<dyn SurfaceTexture> {
        &self.inner
    }

    /// The linear map from the batch's object space to texture space for
    /// an object: `∂P_texture/∂P_object`.
    fn texture_from_object_linear(&self, object_index: u32) -> Mat3A {
        match self.space {
            SurfaceSpace::Object => self.texture_from_space.matrix3,
            SurfaceSpace::World => {
                self.texture_from_space.matrix3 * self.world_from_object_of(object_index).matrix3
            }
        }
    }

    fn world_from_object_of(&self, object_index: u32) -> Affine3A {
        self.world_from_object
            .get(object_index as usize)
            .copied()
            .unwrap_or(Affine3A::IDENTITY)
    }

    /// Writes the texture-space version of `batch` into `into` (every field
    /// copied, the surface-space ones then rewritten).
    ///
    /// Origins: a batch's positions are f32 offsets from exact f64 origins
    /// (`ShadingBatch::p_world_origin`, `p_object_origin`). The texture-space
    /// point `T · (origin + offset)` is split the same way: the origin
    /// `T · origin` in f64, the offset `linear(T) · offset` in f32, so no
    /// large coordinate is ever rounded to f32 here. A zero origin (the
    /// frame is the world near the origin) keeps the whole of `T`, its
    /// translation included, in the f32 part, exactly as before origins
    /// existed.
    pub fn transform_batch(&self, batch: &ShadingBatch, into: &mut ShadingBatch) {
        copy_batch(batch, into);
        let space_origin = match self.space {
            SurfaceSpace::Object => batch.p_object_origin,
            SurfaceSpace::World => batch.p_world_origin,
        };
        let (texture_origin, offset_transform) = if space_origin == DVec3::ZERO {
            (DVec3::ZERO, self.texture_from_space)
        } else {
            let exact = DAffine3 {
                matrix3: self.texture_from_space.matrix3.as_dmat3(),
                translation: self.texture_from_space.translation.as_dvec3(),
            };
            let origin = match self.space {
                // Object space keeps its origin linear: the texture
                // transform's translation stays with the offsets.
                SurfaceSpace::Object => exact.transform_vector3(space_origin),
                SurfaceSpace::World => exact.transform_point3(space_origin),
            };
            let translation = match self.space {
                SurfaceSpace::Object => self.texture_from_space.translation,
                SurfaceSpace::World => Vec3A::ZERO,
            };
            (
                origin,
                Affine3A {
                    matrix3: self.texture_from_space.matrix3,
                    translation,
                },
            )
        };
        into.p_object_origin = texture_origin;
        for lane in 0..batch.len() {
            let object_index = batch.object_index[lane];
            let (position_space, normal_space, centroid_space) = match self.space {
                SurfaceSpace::Object => (
                    Vec3A::from(batch.p_object[lane]),
                    Vec3A::from(batch.n_object[lane]),
                    Vec3A::from(batch.centroid_object[lane]),
                ),
                SurfaceSpace::World => (
                    Vec3A::from(batch.p_world[lane]),
                    Vec3A::from(batch.n_world[lane]),
                    self.centroid_in_frame(object_index, batch.centroid_object[lane], space_origin),
                ),
            };
            let linear = self.texture_from_object_linear(object_index);
            let dpdx = linear * Vec3A::from(batch.dpdx_object[lane]);
            let dpdy = linear * Vec3A::from(batch.dpdy_object[lane]);
            into.p_object[lane] = offset_transform.transform_point3a(position_space).into();
            into.n_object[lane] = (self.normal_from_space * normal_space)
                .try_normalize()
                .unwrap_or(normal_space)
                .into();
            into.centroid_object[lane] = offset_transform.transform_point3a(centroid_space).into();
            into.dpdx_object[lane] = dpdx.into();
            into.dpdy_object[lane] = dpdy.into();
            into.footprint[lane] = texture_footprint(batch.footprint[lane], dpdx, dpdy, linear);
        }
    }

    /// An object's centroid in world space, as an offset from the frame
    /// origin `origin`: from the exact placement, rounded once, when the
    /// frame is not the world; by the object's f32 transform otherwise (as
    /// before frames existed).
    fn centroid_in_frame(&self, object_index: u32, centroid_object: Vec3, origin: DVec3) -> Vec3A {
        if origin == DVec3::ZERO {
            return self
                .world_from_object_of(object_index)
                .transform_point3a(centroid_object.into());
        }
        let placement = self
            .world_placement
            .get(object_index as usize)
            .copied()
            .unwrap_or(DAffine3::IDENTITY);
        relative_to(
            placement.transform_point3(centroid_object.as_dvec3()),
            origin,
        )
    }

    fn take_scratch(&self) -> ShadingBatch {
        self.scratch_batches
            .lock()
            .ok()
            .and_then(|mut pool| pool.pop())
            .unwrap_or_default()
    }

    fn return_scratch(&self, scratch: ShadingBatch) {
        if let Ok(mut pool) = self.scratch_batches.lock() {
            pool.push(scratch);
        }
    }
}

/// The footprint in texture space, [`footprint_of_differentials`] of the
/// transformed differentials (the rule the integrators'
/// `shading_sample_from_surface` applies in object space). A batch with a
/// footprint but no differentials (built by hand) has its footprint scaled
/// by the longest column of the linear map: exact for rotations and
/// uniform scales, an upper bound within √3 otherwise.
fn texture_footprint(footprint: f32, dpdx: Vec3A, dpdy: Vec3A, linear: Mat3A) -> f32 {
    let from_differentials = footprint_of_differentials(dpdx, dpdy);
    let result = if from_differentials > 0.0 || footprint == 0.0 {
        from_differentials
    } else {
        let longest_column = linear
            .x_axis
            .length()
            .max(linear.y_axis.length())
            .max(linear.z_axis.length());
        footprint * longest_column
    };
    if result.is_finite() { result } else { 0.0 }
}

/// `into = batch`, re-using `into`'s allocations. The destructuring is
/// exhaustive so that a field added to [`ShadingBatch`] fails to compile
/// here instead of being silently dropped.
fn copy_batch(batch: &ShadingBatch, into: &mut ShadingBatch) {
    let ShadingBatch {
        p_object,
        p_world,
        n_world,
        n_object,
        ng_world,
        incident,
        uv,
        dpdu,
        dpdv,
        dpdx_object,
        dpdy_object,
        duvdx,
        duvdy,
        time,
        footprint,
        centroid_object,
        object_index,
        p_world_origin,
        p_object_origin,
    } = batch;
    into.p_object.clone_from(p_object);
    into.p_world.clone_from(p_world);
    into.n_world.clone_from(n_world);
    into.n_object.clone_from(n_object);
    into.ng_world.clone_from(ng_world);
    into.incident.clone_from(incident);
    into.uv.clone_from(uv);
    into.dpdu.clone_from(dpdu);
    into.dpdv.clone_from(dpdv);
    into.dpdx_object.clone_from(dpdx_object);
    into.dpdy_object.clone_from(dpdy_object);
    into.duvdx.clone_from(duvdx);
    into.duvdy.clone_from(duvdy);
    into.time.clone_from(time);
    into.footprint.clone_from(footprint);
    into.centroid_object.clone_from(centroid_object);
    into.object_index.clone_from(object_index);
    into.p_world_origin = *p_world_origin;
    into.p_object_origin = *p_object_origin;
}

impl SurfaceTexture for TextureSpace {
    fn outputs(&self) -> &[OutputDesc] {
        self.inner.outputs()
    }

    fn stats(&self) -> crate::render::shading::TextureStats {
        self.inner.stats()
    }

    fn runtime_error(&self) -> Option<crate::render::shading::RuntimeErrorReport> {
        self.inner.runtime_error()
    }

    fn band_limited_calls(
        &self,
        batch: &ShadingBatch,
    ) -> Vec<crate::render::shading::BandLimitedCall> {
        let mut texture_batch = self.take_scratch();
        self.transform_batch(batch, &mut texture_batch);
        let calls = self.inner.band_limited_calls(&texture_batch);
        self.return_scratch(texture_batch);
        calls
    }

    fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
        let mut texture_batch = self.take_scratch();
        self.transform_batch(batch, &mut texture_batch);
        self.inner.evaluate(&texture_batch, out);
        self.return_scratch(texture_batch);
    }

    fn height_gradient(&self, output: usize, batch: &ShadingBatch, gradients: &mut [Vec3]) -> bool {
        let mut texture_batch = self.take_scratch();
        self.transform_batch(batch, &mut texture_batch);
        let answered = self
            .inner
            .height_gradient(output, &texture_batch, gradients);
        self.return_scratch(texture_batch);
        if !answered {
            return false;
        }
        // Chain rule: P_texture = M P_object + t, so ∇_object B = Mᵀ ∇_texture B.
        for (lane, gradient) in gradients.iter_mut().take(batch.len()).enumerate() {
            let linear = self.texture_from_object_linear(batch.object_index[lane]);
            *gradient = linear.transpose().mul_vec3(*gradient);
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::shading::{OutputKind, ShadingSample};

    /// Outputs P_texture.x as a float and, as its gradient, a fixed vector
    /// (the gradient of B = g · P_texture), so the chain rule can be checked.
    struct LinearHeight {
        gradient: Vec3,
        outputs: Vec<OutputDesc>,
    }

    impl SurfaceTexture for LinearHeight {
        fn outputs(&self) -> &[OutputDesc] {
            &self.outputs
        }
        fn evaluate(&self, batch: &ShadingBatch, out: &mut TextureOutputs) {
            for lane in 0..batch.len() {
                out.float_mut(0)[lane] = self.gradient.dot(batch.p_object[lane]);
            }
        }
        fn height_gradient(&self, _: usize, batch: &ShadingBatch, gradients: &mut [Vec3]) -> bool {
            gradients[..batch.len()].fill(self.gradient);
            true
        }
    }

    fn one_lane(p: Vec3, n: Vec3) -> ShadingBatch {
        let mut batch = ShadingBatch::with_capacity(1);
        batch.push(&ShadingSample {
            p_object: p,
            p_world: p,
            n_object: n,
            n_world: n,
            dpdx_object: Vec3::new(0.01, 0.0, 0.0),
            dpdy_object: Vec3::new(0.0, 0.0, 0.02),
            footprint: 0.02,
            ..Default::default()
        });
        batch
    }

    #[test]
    fn gradient_is_chain_ruled_back_to_object_space() {
        let gradient_texture = Vec3::new(1.0, 2.0, 3.0);
        let inner = Arc::new(LinearHeight {
            gradient: gradient_texture,
            outputs: vec![OutputDesc::new("height", OutputKind::Float)],
        });
        let texture_from_space = Affine3A::from_scale_rotation_translation(
            Vec3::new(2.0, 0.5, 3.0),
            glam::Quat::from_rotation_y(0.7),
            Vec3::new(1.0, -2.0, 0.5),
        );
        let wrapped = TextureSpace::new(
            inner,
            TextureSpaceSettings {
                space: SurfaceSpace::Object,
                texture_from_space,
            },
            &[],
        );
        let p = Vec3::new(0.3, -0.2, 0.9);
        let batch = one_lane(p, Vec3::Y);
        let mut gradients = vec![Vec3::ZERO; 1];
        assert!(wrapped.height_gradient(0, &batch, &mut gradients));
        // Check against central differences of the wrapped evaluation in
        // object space: B(P) = g · (M P + t) is linear, so they are exact
        // up to rounding.
        let height_at = |q: Vec3| {
            let mut out = TextureOutputs::new(wrapped.outputs(), 1);
            wrapped.evaluate(&one_lane(q, Vec3::Y), &mut out);
            out.float_at(0, 0)
        };
        let h = 1e-2;
        let numeric = Vec3::new(
            (height_at(p + Vec3::X * h) - height_at(p - Vec3::X * h)) / (2.0 * h),
            (height_at(p + Vec3::Y * h) - height_at(p - Vec3::Y * h)) / (2.0 * h),
            (height_at(p + Vec3::Z * h) - height_at(p - Vec3::Z * h)) / (2.0 * h),
        );
        assert!(
            (gradients[0] - numeric).length() < 1e-3 * numeric.length(),
            "{} vs {numeric}",
            gradients[0]
        );
    }

    #[test]
    fn gradient_declined_by_the_inner_texture_stays_declined() {
        let inner = Arc::new(crate::render::texturing::native::ConstantTexture::new(
            Vec3::ONE,
        ));
        let wrapped = TextureSpace::new(
            inner,
            TextureSpaceSettings {
                space: SurfaceSpace::World,
                texture_from_space: Affine3A::from_scale(Vec3::splat(2.0)),
            },
            &[],
        );
        let mut gradients = vec![Vec3::ZERO; 1];
        assert!(!wrapped.height_gradient(0, &one_lane(Vec3::ONE, Vec3::Y), &mut gradients));
    }

    #[test]
    fn footprint_without_differentials_is_scaled_by_the_transform() {
        let linear = Mat3A::from_diagonal(Vec3::new(3.0, 1.0, 1.0));
        assert_eq!(
            texture_footprint(0.5, Vec3A::ZERO, Vec3A::ZERO, linear),
            1.5
        );
        assert_eq!(
            texture_footprint(0.0, Vec3A::ZERO, Vec3A::ZERO, linear),
            0.0
        );
        assert_eq!(
            texture_footprint(0.5, Vec3A::new(0.0, 2.0, 0.0), Vec3A::X, linear),
            1.5
        );
    }
}
