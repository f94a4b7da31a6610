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
