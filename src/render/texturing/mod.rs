//! How a material's texture is evaluated: everything behind the
//! `SurfaceTexture` interface of `render::shading`.
//!
//! `factory` is the hook through which scenes ask for `.texl` textures and
//! `texl` the VM behind it; `image` and `native` are the textures built in
//! Rust, `space` the wrapper that moves a texture into its texture space,
//! `bump` the stage that tilts normals by a height output, `environment`
//! what escaped rays see. Each builds itself from its scene keys; none
//! knows scenes, materials or integrators.

pub mod bump;
pub mod environment;
pub mod factory;
pub mod image;
pub mod image_cache;
pub mod native;
pub mod space;
pub mod texl;
