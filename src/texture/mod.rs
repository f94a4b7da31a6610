//! The texture library: the numeric parts of Watt chapter 8 that are not
//! procedural noise.
//!
//! * [`mapping`]: two-part S/O mapping onto a plane, cylinder, cube or
//!   sphere (§8.1.2), with uv derivatives.
//! * [`mipmap`]: image textures, sRGB decoding, mip pyramids, Williams' D,
//!   point / bilinear / trilinear sampling, wrap modes (§8.8).
//! * [`environment`]: cube, latitude–longitude and sphere environment maps,
//!   cone-filtered lookup, Miller–Hoffman prefiltering (§8.6).
//! * [`bump`]: Blinn's bump and the solid-gradient bump as pure functions
//!   (§8.4).
//! * [`procedural`]: a checkerboard generator and a side-by-side writer.
//!
//! **Invariant:** this module knows nothing of the language, the VM or the
//! renderer; it depends only on `glam` and `image`. Every public function
//! returns finite values for every input (documented per function) and
//! never panics.

/// Rec. 709 luma weights (ITU-R BT.709 §3.2): `Y = 0.2126 R + 0.7152 G + 0.0722 B`.
/// One definition for the language's `luminance`, the renderer's float view of a
/// colour and the SSIM luma; f64 so the language's f64 path keeps every digit.
pub const REC709_LUMA: [f64; 3] = [0.2126, 0.7152, 0.0722];

/// [`REC709_LUMA`] as the renderer's f32 vector.
pub const REC709_LUMA_F32: glam::Vec3 = glam::Vec3::new(
    REC709_LUMA[0] as f32,
    REC709_LUMA[1] as f32,
    REC709_LUMA[2] as f32,
);

pub mod bump;
pub mod environment;
pub mod frame;
pub mod mapping;
pub mod mipmap;
pub mod procedural;

pub use bump::{blinn_bump_normal, bump_finite_difference_step, gradient_bump_normal};
pub use environment::{
    CubeEnvironmentMap, LatLongEnvironmentMap, LatLongProjection, PrefilterSettings,
    PrefilteredEnvironment, SphereEnvironmentMap, prefilter_miller_hoffman,
    reflected_view_direction,
};
pub use frame::Frame;
pub use mapping::{
    CubeFace, CubeSurface, CylinderSurface, IntermediateSurface, MappedUv, MappedUvDerivatives,
    MappingDifferentials, MappingInput, OMapping, PlaneSurface, SphereSurface, two_part_map,
    two_part_map_with_derivatives,
};
pub use mipmap::{
    ColourSpace, FilterMode, ImageTexture, MipLevel, MipMap, MipMapCache, SamplerSettings,
    TextureError, WrapMode,
};

#[cfg(test)]
mod tests {
    #[test]
    fn rec709_f32_weights_round_like_the_f32_literals() {
        // The f32 view is narrowed from the f64 table; it must be the same
        // bits the renderer used as f32 literals, or golden images move.
        assert_eq!(
            super::REC709_LUMA_F32.to_array(),
            [0.2126f32, 0.7152f32, 0.0722f32]
        );
    }
}
