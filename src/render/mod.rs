//! The renderer, in layers; a folder imports only from the layers above it
//! in this list, and nothing imports `studies`:
//!
//! - leaves: [`shading`] (the texture interface: `ShadingBatch`,
//!   `SurfaceTexture`, `TextureOutputs`, what a texture reports for
//!   `--stats`), [`film`] (filters, sample positions, images, image
//!   limits), [`reflection`] (Phong, Blinn–Phong, Cook–Torrance);
//! - [`geometry`]: shapes, meshes and their BVH, camera, lights;
//! - [`texturing`]: everything behind `SurfaceTexture` (the `.texl` VM
//!   texture and its factory, image and native textures, texture spaces,
//!   bump, environment maps);
//! - [`scene`]: the scene, its materials, the built-in scene, the scene file;
//! - [`integrate`]: `render_scene`, the shared shading core, and the two
//!   integrators (Whitted tracer, z-buffer rasterizer);
//! - [`studies`]: quality knobs and presets, `--stats`, metrics, animation,
//!   slices, `texl tradeoff`.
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
pub use integrate::probe::{ProbeError, ProbeReport, probe_pixel};
pub use integrate::{render_film, render_scene};
pub use scene::description::{RenderSettings, Scene};
pub use scene::file::error::SceneError;
pub use scene::file::{load_scene, parse_scene};
pub use scene::material::{Material, MaterialBindings};
pub use shading::{OutputDesc, OutputKind, ShadingBatch, SurfaceTexture, TextureOutputs};
pub use texturing::factory::{NoTextureFactory, ParameterValue, TextureFactory, TextureRequest};
