//! The renderer: scene files, camera, analytic geometry, lights, local
//! reflection models, the Whitted ray tracer, the z-buffer rasterizer and
//! the film.
//!
//! Textures are reached only through [`shading::SurfaceTexture`]; `.texl`
//! scripts come in through the [`texturing::factory::TextureFactory`] hook.

pub mod film;
pub mod geometry;
pub mod integrate;
pub mod reflection;
pub mod scene;
pub mod shading;
pub mod studies;
pub mod texturing;

pub use film::{Filter, Image, write_image};
pub use integrate::options::{RenderError, RenderMode, RenderOptions, RenderOutput, RenderStats};
pub use integrate::render_scene;
pub use scene::description::{RenderSettings, Scene};
pub use scene::file::error::SceneError;
pub use scene::file::{load_scene, parse_scene};
pub use scene::material::{Material, MaterialBindings};
pub use shading::{OutputDesc, OutputKind, ShadingBatch, SurfaceTexture, TextureOutputs};
pub use texturing::factory::{NoTextureFactory, ParameterValue, TextureFactory, TextureRequest};
