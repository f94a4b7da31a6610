//! What the scene is made of, without materials or textures: the analytic
//! shapes and placed objects with their ray tests and surface frames
//! (`shape`), triangle meshes and their BVH (`mesh`), the pinhole camera
//! with ray differentials (`camera`), and the lights (`light`).

pub mod camera;
pub mod light;
pub mod mesh;
pub mod shape;
