//! What the scene is made of, without materials or textures: the analytic
//! shapes and placed objects with their ray tests and surface frames
//! (`shape`), triangle meshes and their BVH (`mesh`), the pinhole camera
//! with ray differentials (`camera`), the lights (`light`), the render
//! frame the f64 scene is rounded into, relative to the camera (`frame`),
//! and packets of rays tested against the objects together (`packet`).

pub mod camera;
pub mod frame;
pub mod light;
pub mod mesh;
pub mod packet;
pub mod shape;
