//! What to render: the [`description::Scene`] the integrators read, its
//! materials, the built-in scene of `texl render FILE.texl`, and the scene
//! file that builds the rest.

pub mod default_scene;
pub mod description;
pub mod file;
pub mod material;
